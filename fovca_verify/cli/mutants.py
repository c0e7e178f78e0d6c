"""``fovca mutants``: the self-test table — simulations each falsifier needs per planted fault."""

from __future__ import annotations

import argparse

from ..files import atomic_write_text, write_json
from ..model.mutants import MUTANTS
from ..search.falsifiers import FALSIFIERS
from ..studies.envelope.study import progress_bar
from ..studies.selftest import mutant_table, table_markdown
from .common import (
    MAX_BUDGET,
    add_choice_option,
    add_deprecated,
    add_executor_options,
    add_json_option,
    add_seed_option,
    count,
    make_pool,
    print_json,
    split_names,
)
from .fuzz import MUTANT_HELP, writable_dir

__all__ = [
    "HELP",
    "NAME",
    "add_arguments",
    "run",
]

NAME = "mutants"
HELP = (
    "self-test: median simulations to kill each planted fault, per falsifier; kills as "
    "simulated and confirmed real (sampled data or continuous time)"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_choice_option(parser, "--method", list(FALSIFIERS), help="the falsifier",
                      repeatable=True, unset="all")  # fmt: skip
    add_choice_option(parser, "--mutant", list(MUTANTS), help=MUTANT_HELP, repeatable=True,
                      unset="all")  # fmt: skip
    # the comma-separated forms of old (README), kept working but not shown
    parser.add_argument("--methods", action="append", default=[], help=argparse.SUPPRESS)
    parser.add_argument("--mutants", action="append", default=[], help=argparse.SUPPRESS)
    parser.add_argument("--seeds-per-cell", type=count(1000), default=5, metavar="N",
                        help="searches per cell of the table, one per seed")  # fmt: skip
    add_deprecated(parser, "--runs", "--seeds-per-cell", "seeds_per_cell", type=count(1000))
    add_seed_option(parser, "the first of a cell's seeds SEED, SEED+1, ...")
    parser.add_argument(
        "--budget-per-search",
        type=count(MAX_BUDGET),
        default=20_000,
        metavar="N",
        help="simulations per search (the most a search may spend to kill its fault)",
    )
    add_deprecated(parser, "--budget", "--budget-per-search", "budget_per_search",
                   type=count(MAX_BUDGET))  # fmt: skip
    add_executor_options(parser)
    parser.add_argument(
        "--out", metavar="DIR",
        help="output directory: DIR/mutants.md and DIR/mutants.json (default: print only)",
    )  # fmt: skip
    add_json_option(parser)


def run(args: argparse.Namespace) -> int:
    methods = (args.method or []) + split_names("--methods", args.methods, FALSIFIERS)
    names = (args.mutant or []) + split_names("--mutants", args.mutants, MUTANTS)
    out = writable_dir(args.out) if args.out is not None else None  # before the long work
    pool = make_pool(args)
    update, close = progress_bar(0, unit="hunt")
    try:
        with pool:
            rows = mutant_table(list(dict.fromkeys(methods or FALSIFIERS)), args.seeds_per_cell,
                                args.budget_per_search, list(dict.fromkeys(names or MUTANTS)),
                                seed=args.seed, pool=pool, progress=update)  # fmt: skip
    finally:
        close()
    table = table_markdown(rows)
    data = [r.to_dict() for r in rows]
    if out is not None:
        atomic_write_text(out / "mutants.md", table)
        write_json(out / "mutants.json", data, default=str)
    if args.json:
        print_json(data)
    else:
        print(table, end="")
    return 0
