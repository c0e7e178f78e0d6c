"""``fovca fuzz``: search a space for violations of a property; write replayable reports."""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from ..campaigns.checkpoint import CHECKPOINT, stored_controller
from ..campaigns.fuzz import FuzzConfig, expected_bytes, findings_heading, fuzz
from ..campaigns.runner import Pool
from ..campaigns.timebudget import budget_for_time, campaign_probe, estimate_time
from ..engines.adapter import controller_name
from ..engines.properties import PROPERTIES
from ..files import free_bytes
from ..findings.counterexample import replay_command
from ..model.disturbance import parse_disturbance
from ..model.law import Controller, PaperLaw
from ..model.loading import (
    BUILTIN_CONTROLLERS,
    Consent,
    controller_from_spec,
    controller_spec,
)
from ..model.mutants import MUTANTS
from ..model.params import Params
from ..model.world import World
from ..requirements.property import RequirementProperty
from ..search.falsifiers import DEFAULT_FALSIFIER, FALSIFIERS
from ..search.spaces import SPACES, ParamRange, SearchSpace, make_space
from .common import (
    MAX_BUDGET,
    MAX_STEPS,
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
    add_world_option,
    budget_or_time,
    chosen_requirement,
    count,
    load_controller,
    make_pool,
    plain_callable,
    print_json,
    resolve_params,
    resolve_world,
    say_estimate,
)

__all__ = [
    "BUDGET_HELP",
    "DEFAULT_BUDGET",
    "HELP",
    "MUTANT_HELP",
    "NAME",
    "PROPERTY_HELP",
    "TRUST_HELP",
    "add_arguments",
    "add_gap_options",
    "add_resume_option",
    "add_steps_option",
    "add_trust_option",
    "campaign_problem",
    "chosen_controller",
    "chosen_property",
    "output_dir",
    "run",
    "timed_budget",
    "warn_if_short",
    "writable_dir",
]

NAME = "fuzz"
DEFAULT_BUDGET = 10_000
HELP = "search for counterexamples to a property; write them as replayable reports"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_choice_option(parser, "--property", list(PROPERTIES), "separation", PROPERTY_HELP)
    add_requirement_options(parser, "searched for its violations instead of --property")
    add_choice_option(parser, "--space", list(SPACES), "pair", "the search space")
    add_choice_option(parser, "--method", list(FALSIFIERS), DEFAULT_FALSIFIER, "the falsifier")
    parser.add_argument(
        "--budget", type=count(MAX_BUDGET), metavar="N",
        help=f"{BUDGET_HELP} (default: {DEFAULT_BUDGET}, or what --time fits)",
    )  # fmt: skip
    add_time_option(parser)
    add_seed_option(parser)
    add_gap_options(parser)
    parser.add_argument(
        "--fleet", type=int, metavar="N", help="the swarm space's number of aircraft (default: 4)"
    )
    parser.add_argument(
        "--shared-destination",
        action="store_true",
        help="the swarm space's aircraft all bound for one point",
    )
    add_steps_option(parser)
    who = parser.add_mutually_exclusive_group()
    add_controller_option(who, None, "the checkpoint's")
    add_choice_option(who, "--mutant", list(MUTANTS), help=MUTANT_HELP, unset="none")
    add_param_option(parser)
    add_world_option(parser)
    parser.add_argument(
        "--search-param",
        action="append",
        default=[],
        metavar="NAME=LO:HI",
        help="also search a parameter over [LO, HI]; repeatable (default: none)",
    )
    parser.add_argument(
        "--disturbance",
        action="append",
        default=[],
        metavar="SIGNAL=BOUND",
        help="also search an adversarial signal over the horizon: wind=B (each horizontal "
        "component of each aircraft's wind within +-B, L/s) or bearing=B (each observer's "
        "azimuth error within +-B rad, or Bdeg) or miss=B in [0, 1] (each observer blind, "
        "missing every other aircraft, over the control intervals whose coordinate exceeds "
        "1 - B); repeatable (default: none)",
    )
    add_control_points_option(parser, 10, "the --disturbance signals")
    add_choice_option(parser, "--interpolation", ["linear", "constant"], "linear",
                      "interpolation of a --disturbance signal between its control "
                      "points")  # fmt: skip
    parser.add_argument(
        "--max-reports", type=count(1000), default=3, metavar="N", help="findings written"
    )
    parser.add_argument("--no-triage", action="store_true", help="skip the triage re-runs")
    add_out_option(parser)
    add_resume_option(parser, "a fuzz campaign")
    add_trust_option(parser)
    add_executor_options(parser)
    add_json_option(parser, "summary.json")


PROPERTY_HELP = "the property to falsify"
"""The meaning of ``--property``."""
BUDGET_HELP = "simulations in all"
"""The meaning of ``--budget`` (the command's total; per-unit budgets are ``--budget-per-*``)."""
MUTANT_HELP = "a planted fault of the paper's law"
"""The meaning of ``--mutant``."""


def add_gap_options(parser: argparse.ArgumentParser) -> None:
    """``--min-gap M`` and ``--max-gap M``: the range of the pair space's initial gap."""
    for name, end, default in (("--min-gap", "smallest", 2), ("--max-gap", "largest", 20)):
        parser.add_argument(
            name,
            type=float,
            metavar="M",
            help=f"the pair space's {end} initial gap (default: {default})",
        )


def add_steps_option(parser: argparse.ArgumentParser, detail: str = "") -> None:
    """``--steps N``: the steps of each simulation (the space's horizon)."""
    parser.add_argument("--steps", type=count(MAX_STEPS), metavar="N",
                        help="steps per simulation" + (f"; {detail}" if detail else "")
                        + " (default: the space's)")  # fmt: skip


def add_resume_option(parser: argparse.ArgumentParser, what: str) -> None:
    parser.add_argument(
        "--resume",
        metavar="DIR",
        help=f"continue the interrupted run in DIR: {what} (repeat its options; --out is DIR; "
        "default: a fresh start)",
    )


TRUST_HELP = "allow importing any module a stored file names (never from the current directory)"
"""The meaning of ``--trust-file``."""


def add_trust_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--trust-file",
        action="store_true",
        help=f"{TRUST_HELP}; here the checkpoint's, on --resume without --controller",
    )


def chosen_controller(args: argparse.Namespace, checkpoints: list[Path]) -> tuple[Controller, dict]:
    """The controller and its spec: ``--controller``'s (default ``paper``); on ``--resume``
    without it, the one the first of ``checkpoints`` records, rebuilt only with consent (a
    module needs ``--trust-file``)."""
    stored = stored_controller(checkpoints) if args.resume and args.controller is None else None
    if stored is not None:
        file, spec = stored
        consent = Consent(trust_file=args.trust_file)
        controller = controller_from_spec(spec, consent, f"checkpoint {str(file)!r}")
        return controller, controller_spec(controller, spec.get("import"))
    name = args.controller or "paper"
    controller = load_controller(name)
    return controller, controller_spec(controller, None if name in BUILTIN_CONTROLLERS else name)


def timed_budget(
    args: argparse.Namespace,
    space: SearchSpace,
    controller: Controller,
    spec: dict,
    pool: Pool,
    prop: str | RequirementProperty | None = None,
) -> tuple[int, dict | None]:
    """``--budget`` (default :data:`DEFAULT_BUDGET`), or the count that ``--time`` fits,
    measured by a probe of this campaign on ``pool`` (:mod:`~fovca_verify.campaigns.timebudget`).
    """
    budget_or_time(args)
    if args.time is None:
        return args.budget or DEFAULT_BUDGET, None
    if args.resume:
        raise InputError(
            f"--time {args.time:g} and --resume: resume with --budget N, the budget the "
            "interrupted run chose (its summary or checkpoint records it)"
        )
    chosen = args.property if prop is None else prop
    measure = campaign_probe(space, controller, spec, chosen, args.method, args.seed, pool)
    timed = budget_for_time(args.time, measure, maximum=MAX_BUDGET)
    return timed.budget, timed.to_dict()


def writable_dir(path: str) -> Path:
    """``path`` as a directory that can be written (created if need be), else InputError.

    A file is created and removed there first (a read-only mount is caught before the run).
    """
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {path!r}: cannot be created ({exc.strerror})") from None
    if not out.is_dir() or not os.access(out, os.W_OK):
        raise InputError(f"--out {path!r}: is not a writable directory")
    try:
        tempfile.TemporaryFile(dir=out).close()
    except OSError as exc:
        raise InputError(f"--out {path!r}: is not a writable directory ({exc.strerror})") from None
    return out


def warn_if_short(out: Path, expect: int, command: str = "fuzz") -> None:
    """A warning line on stderr when ``out``'s disk has less free than the ``expect`` bytes
    the run is expected to write."""
    free = free_bytes(out)
    if free < expect:
        sys.stderr.write(
            f"fovca {command}: warning: --out {str(out)!r} has {free // 1024} KB free, less "
            f"than the {expect // 1024} KB this run is expected to write; a full disk stops it "
            "(exit 3) and --resume continues it once space is freed\n"
        )


def output_dir(args: argparse.Namespace) -> str:
    """``--out``, or the directory of ``--resume`` (they must agree if both are given)."""
    if args.resume is None:
        if args.out is None:
            raise InputError("--out DIR is required (or --resume DIR)")
        return str(args.out)
    if args.out is not None and Path(args.out).resolve() != Path(args.resume).resolve():
        raise InputError(f"--out {args.out!r} and --resume {args.resume!r}: name one directory")
    if not Path(args.resume).is_dir():
        raise InputError(f"--resume {args.resume!r}: no such directory")
    return str(args.resume)


def campaign_problem(
    args: argparse.Namespace, out_path: str | None = None
) -> tuple[SearchSpace, Controller, dict]:
    """The space, controller and controller spec that ``fovca fuzz``'s ``args`` search (the
    controller of the checkpoint in ``out_path`` on ``--resume``)."""
    mutant = MUTANTS[args.mutant] if args.mutant else None
    base = resolve_params(mutant.params() if mutant else Params(), args.param)
    controller: Controller
    if mutant:
        controller, spec = mutant.law, controller_spec(mutant.law)
    else:
        checkpoints = [Path(out_path) / CHECKPOINT] if out_path else []
        controller, spec = chosen_controller(args, checkpoints)
    ranges = tuple(ParamRange.parse(text, base) for text in args.search_param)
    space = make_space(
        args.space,
        base=base,
        search_params=ranges,
        steps=args.steps,
        min_gap=args.min_gap,
        max_gap=args.max_gap,
        fleet=args.fleet,
        shared_destination=args.shared_destination or None,
        world=resolve_world(World(), args.world),
        disturbance=parse_disturbance(args.disturbance, args.control_points, args.interpolation),
    )
    return space, controller, spec


def chosen_property(
    args: argparse.Namespace, space: SearchSpace, controller: Controller
) -> str | RequirementProperty:
    """``--property``, or the requirement of ``--spec``, ``--spec-file`` or ``--requirement``,
    checked against the space's fleet and ``dt`` and tried on the space's centre (a faulty
    requirement is one line, exit 2, before anything is written)."""
    prop = chosen_requirement(args, [space], controller)
    return str(args.property) if prop is None else prop


def run(args: argparse.Namespace) -> int:
    out_path = output_dir(args)
    space, controller, spec = campaign_problem(args, out_path)
    prop = chosen_property(args, space, controller)
    label = prop if isinstance(prop, str) else f"{prop.name} {prop.label!r}"
    pool = make_pool(args)
    out = writable_dir(out_path)  # before a --time probe
    budget, timed = timed_budget(args, space, controller, spec, pool, prop)
    if timed is None and args.resume is None and not isinstance(controller, PaperLaw):
        measure = campaign_probe(space, controller, spec, prop, args.method, args.seed, pool)
        say_estimate("fuzz", estimate_time(measure, budget), controller_name(controller),
                     "the campaign", not plain_callable(controller))  # fmt: skip
    config = FuzzConfig(
        space=space,
        controller=controller,
        controller_spec=spec,
        property=prop,
        method=args.method,
        budget=budget,
        seed=args.seed,
        mutant=args.mutant,
        max_reports=args.max_reports,
        triage=not args.no_triage,
        time_budget=timed,
    )
    warn_if_short(out, expected_bytes(config))
    with pool:
        summary = fuzz(config, out, pool, resume=args.resume is not None)
    if args.json:
        print_json(summary.to_dict())
    else:
        found = summary.counterexamples
        print(
            f"{label} on {args.space}: {summary.simulations} simulations "
            f"({args.method}, seed {args.seed}), best margin "
            f"{summary.best_margin_words()}"
        )
        if timed is not None:
            print(
                f"--time {args.time:g}: {timed['simulations_per_second']:.3g} simulations/s "
                f"measured, budget {budget} (--budget {budget} replays this run)"
            )
        if found:
            again = sum(f.duplicates for f in summary.findings)
            print(
                f"{findings_heading(summary.findings)}: first at simulation "
                f"{summary.first_counterexample_at}; {len(found)} written to {out}/"
                + (
                    f" (the same encounter found {again} more time{'s' * (again > 1)}, counted)"
                    if again
                    else ""
                )
            )
            for name in found:
                print(f"  {replay_command(out / name, spec, _record(prop))}")
        else:
            print(f"nothing found; summary in {out}/summary.md")
    return 1 if summary.counterexamples else 0


def _record(prop: str | RequirementProperty) -> dict | None:
    return prop.record() if isinstance(prop, RequirementProperty) else None
