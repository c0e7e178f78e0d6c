"""Pieces shared by the ``fovca`` subcommands: input errors, controllers, ``--param``."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..loading import load_controller
from ..params import Params, params_with

__all__ = ["InputError", "add_controller_option", "add_param_option", "load_controller",
           "print_json", "resolve_params"]  # fmt: skip


class InputError(ValueError):
    """Bad usage or bad input: reported as one line, exit code 2."""


def add_param_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="override a parameter (radians, or suffix deg), e.g. alpha_s=100deg; repeatable",
    )


def add_controller_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--controller",
        default="paper",
        metavar="SPEC",
        help="paper (default), baseline2d, or your own: package.module:name",
    )


def resolve_params(base: Params, assignments: list[str]) -> Params:
    """``base`` with the ``--param`` assignments applied."""
    return params_with(base, assignments)


def print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, allow_nan=False, default=str)
    sys.stdout.write("\n")
