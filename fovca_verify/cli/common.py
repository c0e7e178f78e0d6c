"""Pieces shared by the ``fovca`` subcommands: input errors, controllers, ``--param``."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from typing import Any

from ..campaigns.runner import ExecutorChoice, Pool
from ..loading import load_controller
from ..params import Params, params_with

__all__ = ["MAX_BUDGET", "MAX_RUNS", "MAX_STEPS", "InputError", "add_controller_option",
           "add_executor_options", "add_param_option", "count", "load_controller", "make_pool",
           "print_json", "resolve_params", "seed"]  # fmt: skip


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


def seed(text: str) -> int:
    """An argparse type: a whole number >= 0 (numpy's seed sequences take no negatives)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"invalid seed {text!r}: expected a whole number"
        ) from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"invalid seed {value}: must be >= 0")
    return value


MAX_BUDGET = 10**12
"""Simulations one search may be given (years on one core; a bigger study is several seeds)."""
MAX_STEPS = 10**6
"""Steps per simulation (14 hours of flight at the paper's dt; a trace is kept per finding)."""
MAX_RUNS = 10**6
"""Fig. 6 encounters (held in memory at once)."""


def count(limit: int) -> Callable[[str], int]:
    """An argparse type: a whole number in ``[1, limit]``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
        if value < 1:
            raise argparse.ArgumentTypeError(f"{value}: must be >= 1")
        if value > limit:
            raise argparse.ArgumentTypeError(f"{value}: must be <= {limit:,}")
        return value

    return parse


def add_executor_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--workers",
        type=int,
        metavar="K",
        help="local worker processes (default: one per CPU; 1 runs in this process)",
    )
    parser.add_argument(
        "--executor",
        metavar="SPEC",
        help="dask-local:K (start a local Dask cluster of K workers) or dask://HOST:PORT",
    )


def make_pool(args: argparse.Namespace) -> Pool:
    """The pool of ``--workers`` / ``--executor`` (ExecutorError on a bad value)."""
    return Pool(ExecutorChoice.parse(args.executor, args.workers))


def resolve_params(base: Params, assignments: list[str]) -> Params:
    """``base`` with the ``--param`` assignments applied."""
    return params_with(base, assignments)


def print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, allow_nan=False, default=str)
    sys.stdout.write("\n")
