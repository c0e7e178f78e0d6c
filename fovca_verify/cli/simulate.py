"""``fovca simulate``: run one scenario, print its closest approach, draw it.

The scenario is a scenario file, a built-in example, or a counterexample file: its stored
encounter (initial state, destinations, parameters, steps, world) is run under
``--controller``, not under the controller the file names (nothing of that is imported).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..engines.reference import simulate
from ..files import atomic_write_text
from ..findings.counterexample import Counterexample, json_kind
from ..model.scenarios import EXAMPLES, Scenario, example
from ..requirements.robustness import trace_robustness
from ..requirements.signals import signals_csv, signals_from_trace
from ..requirements.stl import parse_spec
from .common import (
    InputError,
    add_choice_option,
    add_controller_option,
    add_json_option,
    add_param_option,
    add_world_option,
    load_controller,
    print_json,
    resolve_params,
    resolve_world,
    writable_file,
)

__all__ = [
    "HELP",
    "NAME",
    "add_arguments",
    "run",
]

NAME = "simulate"
HELP = "run one scenario (a JSON file or a built-in example) and report its closest approach"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "scenario", nargs="?", help="scenario JSON file, or a counterexample file (its encounter)"
    )
    add_choice_option(
        source, "--example", sorted(EXAMPLES), help="a built-in scenario (required unless a FILE)"
    )
    add_controller_option(parser)
    add_param_option(parser)
    add_world_option(parser)
    parser.add_argument(
        "--plot",
        metavar="PNG",
        help="draw the run to this PNG file: top view, side view, separation; beside it "
        "STEM.sensing.png (who sees whom) and, with --spec, STEM.robustness.png (default: no "
        "plot)",
    )
    parser.add_argument(
        "--spec", metavar="FORMULA", help="an STL formula over the run's signals (rtamt's "
        "discrete-time syntax, bounds in seconds): print its robustness (default: none)"
    )  # fmt: skip
    parser.add_argument(
        "--signals", metavar="CSV", help="write the run's signals, one column each, the "
        "first 'time' (docs/requirements.md; default: none written)"
    )  # fmt: skip
    add_json_option(parser)


def _scenario(path: str) -> Scenario:
    """The scenario of a scenario file, or the stored encounter of a counterexample file."""
    if json_kind(path) == "counterexample":
        return Counterexample.load(path).scenario
    return Scenario.load(path)


def run(args: argparse.Namespace) -> int:
    base = _scenario(args.scenario) if args.scenario else example(args.example)
    params = resolve_params(base.params, args.param)
    scenario = base.with_params(params) if params != base.params else base
    world = resolve_world(scenario.world, args.world)
    scenario = scenario.with_world(world) if world != scenario.world else scenario
    controller = load_controller(args.controller)
    if args.plot and not args.plot.endswith(".png"):
        raise InputError(f"--plot {args.plot!r}: the file name must end in .png")
    if args.plot:
        writable_file("--plot", args.plot)
    if args.signals and not args.signals.endswith(".csv"):
        raise InputError(f"--signals {args.signals!r}: the file name must end in .csv")
    if args.signals:
        writable_file("--signals", args.signals)
    spec = parse_spec(args.spec) if args.spec is not None else None
    if spec is not None:
        spec.check_dt(params.dt)
        spec.check_fleet(scenario.n_aircraft)
    trace = simulate(scenario, controller)
    rob = trace_robustness(spec, trace) if spec is not None else None
    spec_violated = rob is not None and not rob >= 0.0
    if args.signals:
        atomic_write_text(Path(args.signals), signals_csv(signals_from_trace(trace)))
    summary = trace.summary()
    figures: list[Path] = []
    if args.plot:
        from ..findings.plots import save_figure, trace_figure
        from ..findings.requirement_plots import write_run_figures

        title = f"{scenario.name or 'scenario'} — {trace.controller}"
        save_figure(trace_figure(trace, title=title), args.plot)
        figures = write_run_figures(trace, args.plot, spec=spec, title=title)
    violated = [h.name for h in params.hypotheses_violated()]
    if args.json:
        print_json(
            {
                "scenario": scenario.name,
                "controller": trace.controller,
                "n_aircraft": scenario.n_aircraft,
                "steps": scenario.steps,
                "dt": params.dt,
                **summary.to_dict(),
                "collision": summary.min_gap < 0,
                "hypotheses_violated": violated,
                **({} if world.is_ideal else {"world": world.to_dict()}),
                **(
                    {}
                    if spec is None or rob is None
                    else {
                        "spec": {
                            "text": spec.text,
                            "sha256": spec.digest,
                            "robustness": rob if math.isfinite(rob) else None,
                            "violated": spec_violated,
                        }
                    }
                ),
            }
        )
    else:
        i, j = summary.pair
        print(
            f"scenario   {scenario.name or args.scenario}: {scenario.n_aircraft} aircraft, "
            f"{scenario.steps} steps of {params.dt:g} s, controller {trace.controller}"
        )
        print(
            f"closest    {summary.min_separation:.6g} between aircraft {i} and {j} at "
            f"t = {summary.min_separation_time:.6g} s "
            f"(2r = {2 * params.r:g}; gap {summary.min_gap:+.6g})"
        )
        print(f"turn rate  RMS {summary.rms_turn_rate:.6g} rad/s")
        print(
            f"status     {summary.status} after {summary.steps_done} steps"
            + ("  — COLLISION" if summary.min_gap < 0 else "")
        )
        held = "all of the paper hold" if not violated else "violated: " + ", ".join(violated)
        print(f"hypotheses {held}")
        if not world.is_ideal:
            knobs = ", ".join(f"{k}={v}" for k, v in world.to_dict().items())
            print(f"world      {knobs}")
        if spec is not None:
            verdict = "  — VIOLATED" if spec_violated else ""
            print(f"spec       {spec.text}: robustness {rob:+.9g}{verdict}")
        if args.signals:
            print(f"signals    {args.signals}")
        if args.plot:
            print(f"plot       {args.plot} ({', '.join(str(f) for f in figures)} beside it)")
    bad = summary.min_gap < 0 or summary.status == "nonfinite" or spec_violated
    return 1 if bad else 0
