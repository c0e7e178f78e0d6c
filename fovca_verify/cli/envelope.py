"""``fovca envelope``: the worst margin a falsifier finds over a grid of parameters."""

from __future__ import annotations

import argparse

from ..campaigns.checkpoint import CellJournal, DirLock, check_journals
from ..params import Params
from ..properties import PROPERTIES
from ..search.falsifiers import DEFAULT_FALSIFIER, FALSIFIERS
from ..search.spaces import SPACES
from ..studies.envelope import (
    EnvelopeError,
    parse_axis,
    parse_grid,
    progress_bar,
    run_envelope,
    write_envelope,
)
from .common import (
    MAX_BUDGET,
    MAX_STEPS,
    InputError,
    add_executor_options,
    add_param_option,
    count,
    load_controller,
    make_pool,
    print_json,
    resolve_params,
    seed,
)
from .fuzz import add_resume_option, output_dir, writable_dir

NAME = "envelope"
HELP = "map the worst margin found over one or two parameters; heatmap with the zero contour"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--x", required=True, metavar="NAME=LO:HI",
                        help="a parameter (dt, K_avoid, alpha_s, rho, v_plus, k_yaw, ...; deg "
                             "suffix allowed) or a space knob (min-gap, fleet)")  # fmt: skip
    parser.add_argument("--y", metavar="NAME=LO:HI", help="second axis (omit for a 1D sweep)")
    parser.add_argument("--grid", default="20x20", help="cells, NXxNY or N (default 20x20)")
    parser.add_argument(
        "--space",
        choices=list(SPACES),
        help="search space (default pair; swarm when an axis is fleet)",
    )
    parser.add_argument("--property", default="separation", choices=list(PROPERTIES))
    parser.add_argument("--method", default=DEFAULT_FALSIFIER, choices=list(FALSIFIERS))
    parser.add_argument("--budget-per-cell", type=count(MAX_BUDGET), default=200,
                        help="simulations per cell (default 200)")  # fmt: skip
    parser.add_argument("--seed", type=seed, default=0)
    parser.add_argument(
        "--steps", type=count(MAX_STEPS), help="steps per simulation at dt = 0.05 (space default)"
    )
    parser.add_argument(
        "--controller",
        default="paper",
        metavar="SPEC",
        help="paper (default) or baseline2d; others run on the slow engine",
    )
    add_param_option(parser)
    add_executor_options(parser)
    parser.add_argument("--out", metavar="DIR", help="output directory (required)")
    add_resume_option(parser, "envelope")
    parser.add_argument("--json", action="store_true", help="print envelope.json")


def run(args: argparse.Namespace) -> int:
    base = resolve_params(Params(), args.param)
    controller = load_controller(args.controller)
    try:
        x = parse_axis(args.x, "--x", base)
        y = parse_axis(args.y, "--y", base) if args.y else None
        grid = parse_grid(args.grid, two_d=y is not None)
        out = writable_dir(output_dir(args))
        if args.resume is not None:
            check_journals(out, ["envelope"], resume=True)
        pool = make_pool(args)
        update, close = progress_bar(grid[0] * grid[1])
        try:
            with pool, DirLock(out):
                result = run_envelope(
                    x, y, grid, space=args.space, property_name=args.property,
                    method=args.method, budget_per_cell=args.budget_per_cell, seed=args.seed,
                    base=base, controller=controller, space_options={"steps": args.steps},
                    progress=update, pool=pool,
                    journal=CellJournal(out, "envelope", resume=args.resume is not None),
                    controller_key=args.controller,
                )  # fmt: skip
                result = write_envelope(result, out, "envelope")
        finally:
            close()
    except EnvelopeError as exc:
        raise InputError(str(exc)) from None
    d = result.to_dict()
    if args.json:
        print_json(d)
    else:
        print(
            f"{args.property} on {result.space}: {d['cells']} cells x {args.budget_per_cell} "
            f"simulations ({args.method}), {d['cells_violated']} cells violated, worst margin "
            f"{d['worst_margin']:.4g} ({result.seconds:.1f} s)"
        )
        print(f"map in {out / 'envelope.png'}, report in {out / 'envelope.md'}")
    return 1 if d["cells_violated"] else 0
