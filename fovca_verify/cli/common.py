"""Pieces shared by the ``fovca`` subcommands: input errors, controllers, ``--param``."""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from typing import Any

from ..controller import Controller, PaperLaw, baseline_2d, paper_law
from ..params import Params, params_with

BUILTIN_CONTROLLERS: dict[str, PaperLaw] = {"paper": paper_law, "baseline2d": baseline_2d}


class InputError(ValueError):
    """Bad usage or bad input: reported as one line, exit code 2."""


def load_controller(spec: str) -> Controller:
    """A controller from ``paper``, ``baseline2d`` or an import path ``package.module:name``.

    The current directory is importable, as a user running ``fovca`` next to their own module
    expects.
    """
    if spec in BUILTIN_CONTROLLERS:
        return BUILTIN_CONTROLLERS[spec]
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise InputError(
            f"--controller {spec!r}: expected 'package.module:name' or one of "
            f"{', '.join(BUILTIN_CONTROLLERS)}"
        )
    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # an import error or an error inside the user's module
        raise InputError(
            f"--controller {spec!r}: cannot import {module_name!r} ({type(exc).__name__}: {exc})"
        ) from None
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise InputError(
                f"--controller {spec!r}: module {module_name!r} has no attribute {attr!r}"
            )
        obj = getattr(obj, part)
    if not callable(obj):
        raise InputError(f"--controller {spec!r}: {attr!r} is not callable")
    controller: Controller = obj
    return controller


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
