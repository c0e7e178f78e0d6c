"""``fovca replay``: re-run a counterexample file and print its margin."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..report import Counterexample, margin_json, replay
from ..search.evaluate import finite
from ..triage import fmt_margin
from .common import InputError, print_json

NAME = "replay"
HELP = "re-run a counterexample file; its margin matches the stored one on the same version"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="counterexample JSON written by fovca fuzz")
    parser.add_argument("--dt", type=float, help="re-run the same horizon at this time step")
    parser.add_argument("--plot", metavar="PNG", help="draw the replayed run")
    parser.add_argument("--json", action="store_true", help="machine-readable output")


def run(args: argparse.Namespace) -> int:
    cx = Counterexample.load(args.file)
    if args.dt is not None and not args.dt > 0:
        raise InputError(f"--dt {args.dt}: must be > 0")
    if args.plot and not args.plot.endswith(".png"):
        raise InputError(f"--plot {args.plot!r}: the file name must end in .png")
    margin = replay(cx, args.dt)
    same = args.dt is None or args.dt == cx.scenario.params.dt
    # a numerical fault (NaN margin) is reproduced when the re-run goes non-finite too
    reproduced = same and (margin.value == cx.margin or margin.kind == cx.kind == "numerical-fault")
    if args.plot:
        try:
            cx.plot(Path(args.plot))
        except OSError as exc:
            raise InputError(f"--plot {args.plot!r}: cannot be written ({exc.strerror})") from None
    if args.json:
        print_json(
            {
                **margin_json(margin),
                "stored_margin": finite(cx.margin),
                "reproduced": reproduced,
                "dt": args.dt or cx.scenario.params.dt,
            }
        )
    else:
        print(
            f"{cx.property_name} margin {fmt_margin(margin.value)} (stored {fmt_margin(cx.margin)}"
            f"{', reproduced exactly' if reproduced else ''})"
        )
        if margin.time is not None and margin.applied:
            print(f"worst at t = {margin.time:.6g} s, {margin.where}")
        if not same:
            print(f"at dt = {args.dt:g} (stored dt = {cx.scenario.params.dt:g})")
    return 1 if margin.violated else 0
