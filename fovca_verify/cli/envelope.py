"""``fovca envelope``: the worst margin a falsifier finds over a grid of parameters."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from typing import Any

from ..campaigns.checkpoint import CellJournal, DirLock, check_journals
from ..engines.adapter import controller_name
from ..engines.properties import PROPERTIES
from ..errors import EnvironmentFault
from ..model.law import Controller, PaperLaw
from ..model.params import Params
from ..search.falsifiers import FALSIFIERS
from ..search.spaces import SPACES, SearchSpace
from ..studies.envelope.axes import parse_axis
from ..studies.envelope.render import write_envelope
from ..studies.envelope.study import keeping, map_cells, progress_bar, run_envelope
from .common import (
    MAX_BUDGET,
    InputError,
    add_choice_option,
    add_control_points_option,
    add_controller_option,
    add_executor_options,
    add_json_option,
    add_out_option,
    add_param_option,
    add_requirement_options,
    add_seed_option,
    add_time_option,
    budget_or_time,
    chosen_requirement,
    count,
    load_controller,
    make_pool,
    plain_callable,
    print_json,
    resolve_params,
    say_estimate,
)
from .fuzz import PROPERTY_HELP, add_resume_option, add_steps_option, output_dir, writable_dir

__all__ = [
    "BUDGET_PER_CELL_HELP",
    "HELP",
    "NAME",
    "SPACE_HELP",
    "add_arguments",
    "add_grid_option",
    "parse_grid",
    "run",
]

NAME = "envelope"
HELP = "map the worst margin found over one or two parameters; heatmap with the zero contour"


SPACE_HELP = "the search space"
"""The meaning of ``--space``."""
BUDGET_PER_CELL_HELP = "simulations per cell of a map"
"""The meaning of ``--budget-per-cell``."""


def add_grid_option(parser: argparse.ArgumentParser, default: str | None, unset: str = "") -> None:
    """``--grid NXxNY``: the cells of a map (``N`` for ``N x N``; see :func:`parse_grid`)."""
    parser.add_argument("--grid", default=default, metavar="NXxNY",
                        help="cells of a map: NXxNY, e.g. 20x20, or N for N x N (a 1D sweep: N)"
                        + (f" (default: {unset})" if unset else ""))  # fmt: skip


def parse_grid(text: str, two_d: bool) -> tuple[int, int]:
    """``--grid NXxNY`` (or ``N`` for both / for a 1D sweep): each between 2 and 200."""
    parts = text.lower().split("x")
    try:
        sizes = [int(p) for p in parts]
    except ValueError:
        raise InputError(f"--grid {text!r}: expected NX x NY, e.g. 20x20, or N") from None
    if len(sizes) == 1:
        sizes = sizes * 2
    if len(sizes) != 2 or not all(2 <= s <= 200 for s in sizes):
        raise InputError(f"--grid {text!r}: expected NXxNY with each between 2 and 200")
    return (sizes[0], sizes[1] if two_d else 1)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--x", required=True, metavar="NAME=LO:HI",
                        help="the map's first axis: a parameter (dt, K_avoid, alpha_s, rho, "
                             "v_plus, k_yaw, ...; deg suffix allowed), a space knob (min-gap, "
                             "fleet), a world knob (latency, bearing_noise, range_noise, "
                             "detection_range, p_miss, u_max, actuator_lag) or an adversarial "
                             "signal's bound (wind, bearing: the falsifier shapes the signal "
                             "in each cell)")  # fmt: skip
    parser.add_argument(
        "--y",
        metavar="NAME=LO:HI",
        help="the map's second axis, as --x (default: none, a 1D sweep)",
    )
    add_grid_option(parser, "20x20")
    add_choice_option(parser, "--space", list(SPACES), help=SPACE_HELP,
                      unset="pair; swarm when an axis is fleet")  # fmt: skip
    add_choice_option(parser, "--property", list(PROPERTIES), "separation", PROPERTY_HELP)
    add_requirement_options(parser, "each cell's margin is its robustness, instead of --property")
    add_choice_option(parser, "--method", list(FALSIFIERS), "cem", "the falsifier")
    parser.add_argument("--budget-per-cell", type=count(MAX_BUDGET), metavar="N",
                        help=f"{BUDGET_PER_CELL_HELP} (default: 200; or --time)")  # fmt: skip
    add_time_option(parser, "--budget-per-cell")
    add_seed_option(parser)
    add_steps_option(parser, "at dt = 0.05")
    add_control_points_option(parser, 2, "the wind and bearing axes")
    add_controller_option(parser)
    add_param_option(parser)
    add_executor_options(parser)
    add_out_option(parser)
    add_resume_option(parser, "an envelope")
    add_json_option(parser, "envelope.json")


def _announcer(args: argparse.Namespace, controller: Controller) -> Any:
    """What prints the probe's estimate: for a count on a user's controller, not resuming."""
    if args.time is not None or args.resume is not None or isinstance(controller, PaperLaw):
        return None
    name, batched = controller_name(controller), not plain_callable(controller)
    return lambda guess: say_estimate("envelope", guess, name, "the map", batched, "its files")


def run(args: argparse.Namespace) -> int:
    budget_or_time(args, "--budget-per-cell")
    if args.time is not None and args.resume is not None:
        raise InputError(
            f"--time {args.time:g} and --resume: resume with --budget-per-cell N, the budget "
            "the interrupted run chose"
        )
    budget = args.budget_per_cell or 200
    base = resolve_params(Params(), args.param)
    controller = load_controller(args.controller)
    x = parse_axis(args.x, "x", base)
    y = parse_axis(args.y, "y", base) if args.y else None
    grid = parse_grid(args.grid, two_d=y is not None)
    options = {"steps": args.steps}

    def cells() -> Iterator[SearchSpace]:  # built only when a requirement is to be checked
        yield from map_cells(x, y, grid, args.space, base, options, args.control_points).spaces

    prop = chosen_requirement(args, cells(), controller) or args.property  # before --out
    out = writable_dir(output_dir(args))
    if args.resume is not None:
        check_journals(out, ["envelope"], resume=True)
    pool = make_pool(args)
    journal = CellJournal(out, "envelope", resume=args.resume is not None)
    update, close = progress_bar(grid[0] * grid[1])
    try:
        with pool, DirLock(out):
            result = run_envelope(
                x, y, grid, space=args.space, property_name=prop,
                method=args.method, budget_per_cell=budget, seed=args.seed,
                base=base, controller=controller, space_options=options,
                progress=update, pool=pool, journal=journal,
                controller_key=args.controller, time_s=args.time,
                control_points=args.control_points, announce=_announcer(args, controller),
            )  # fmt: skip
            try:
                result = write_envelope(result, out, "envelope")
            except EnvironmentFault as exc:  # the map's files: the journal holds every cell
                raise keeping(exc, [journal]) from None
    finally:
        close()
    d = result.to_dict()
    if args.json:
        print_json(d)
    else:
        own = result.requirement
        label = args.property if own is None else f"{own.name} {own.label!r}"
        print(
            f"{label} on {result.space}: {d['cells']} cells x {result.budget_per_cell} "
            f"simulations ({args.method}), {d['cells_violated']} cells violated, worst margin "
            f"{d['worst_margin']:.4g} ({result.seconds:.1f} s)"
        )
        print(f"map in {out / 'envelope.png'}, report in {out / 'envelope.md'}")
        if result.time_budget is not None:
            print(f"--time {args.time:g}: --budget-per-cell {result.budget_per_cell} replays it")
    return 1 if d["cells_violated"] else 0
