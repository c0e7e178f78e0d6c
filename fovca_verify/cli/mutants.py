"""``fovca mutants``: the self-test table — simulations each falsifier needs per planted fault."""

from __future__ import annotations

import argparse

from ..mutants import MUTANTS
from ..search.falsifiers import FALSIFIERS
from ..studies.selftest import mutant_table, table_markdown
from .common import MAX_BUDGET, InputError, count, print_json

NAME = "mutants"
HELP = (
    "self-test: median simulations to kill each planted fault, per falsifier; kills as "
    "simulated and confirmed real (sampled data or continuous time)"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--methods",
        default=",".join(FALSIFIERS),
        help="comma-separated falsifiers (default: all)",
    )
    parser.add_argument("--mutants", default=",".join(MUTANTS), help="comma-separated names")
    parser.add_argument("--runs", type=count(1000), default=5, help="seeds per cell (default 5)")
    parser.add_argument(
        "--budget", type=count(MAX_BUDGET), default=20_000, help="simulations per search"
    )
    parser.add_argument("--json", action="store_true")


def run(args: argparse.Namespace) -> int:
    methods = [m for m in args.methods.split(",") if m]
    names = [m for m in args.mutants.split(",") if m]
    for m in methods:
        if m not in FALSIFIERS:
            raise InputError(f"--methods {m!r}: unknown; choose from {', '.join(FALSIFIERS)}")
    for name in names:
        if name not in MUTANTS:
            raise InputError(f"--mutants {name!r}: unknown; choose from {', '.join(MUTANTS)}")
    rows = mutant_table(methods, args.runs, args.budget, names)
    if args.json:
        print_json([r.to_dict() for r in rows])
    else:
        print(table_markdown(rows), end="")
    return 0
