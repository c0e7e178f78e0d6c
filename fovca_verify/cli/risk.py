"""``fovca risk``: P(event) per encounter under an encounter model, with rare-event estimators."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import sys

from ..campaigns.runner import EvalSpec, Runner
from ..campaigns.timebudget import campaign_probe, estimate_time
from ..engines.adapter import controller_name
from ..errors import FovcaError, InputError, Ref
from ..model.law import Controller, PaperLaw
from ..model.loading import BUILTIN_CONTROLLERS, ControllerLoadError, controller_spec
from ..model.mutants import MUTANTS
from ..model.params import ParamError, Params
from ..search.encounters import default_model, load_model, openturns
from ..search.spaces import SEARCH_PARAM, ParamRange, make_space
from ..studies.risk import study as risk
from ..studies.risk.estimators import ESTIMATORS
from ..studies.risk.events import DEPRECATED_EVENTS, EVENT_PROPERTIES, Event
from ..studies.risk.resume import RESUMABLE, RiskBook, check_resumable
from ..studies.risk.sobol import check_inputs, sobol_indices, with_params
from .common import (
    MAX_BUDGET,
    add_choice_option,
    add_controller_option,
    add_executor_options,
    add_json_option,
    add_param_option,
    add_requirement_options,
    add_seed_option,
    chosen_requirement,
    count,
    load_controller,
    make_pool,
    plain_callable,
    print_json,
    resolve_params,
    say_estimate,
)
from .envelope import SPACE_HELP
from .fuzz import (
    BUDGET_HELP,
    MUTANT_HELP,
    add_gap_options,
    add_resume_option,
    add_steps_option,
    output_dir,
    writable_dir,
)

__all__ = [
    "EVENTS",
    "HELP",
    "NAME",
    "add_arguments",
    "comparators",
    "fingerprint",
    "respelled",
    "run",
    "sobol_ranges",
]

NAME = "risk"
EVENTS = [name for name in EVENT_PROPERTIES if name not in DEPRECATED_EVENTS]
"""The event names ``--help`` lists (an old spelling still parses)."""
HELP = (
    "estimate P(event) per encounter under an encounter model (crude, subset, nais, ce-is, "
    "form): the estimate, its cv and interval or bound, the design point, the risk curve"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--event",
        metavar="NAME<X",
        help=f"the failure event, NAME one of {', '.join(EVENTS)} (e.g. closest-gap<0.5, the "
        "closest approach's gap below 0.5; default: separation<0, or with --spec, --spec-file "
        "or --requirement that requirement violated)",
    )
    add_requirement_options(parser, "the event is its violation (robustness < 0), instead of "
                            "--event")  # fmt: skip
    add_choice_option(parser, "--estimator", list(ESTIMATORS), "subset", "the estimator")
    add_choice_option(parser, "--space", ["fig5", "pair"], "fig5", SPACE_HELP)
    add_gap_options(parser)
    add_steps_option(parser)
    parser.add_argument(
        "--model",
        metavar="FILE",
        help="a JSON encounter model (marginals and copula on the space's unit coordinates; "
        "default: the space's stated model, Sec. VI's for fig5)",
    )
    parser.add_argument("--budget", type=count(MAX_BUDGET), default=20_000, metavar="N",
                        help=f"{BUDGET_HELP}: the estimator's (--compare and --sobol run "
                        "theirs on top)")  # fmt: skip
    add_seed_option(parser)
    who = parser.add_mutually_exclusive_group()
    add_controller_option(who, None)
    add_choice_option(who, "--mutant", list(MUTANTS), help=MUTANT_HELP, unset="none")
    add_param_option(parser)
    parser.add_argument(
        "--compare", action="append", default=[], metavar="NAME",
        help="also the risk ratio against baseline2d (the 2D baseline), none (no avoidance) "
        "or a controller package.module:name, on the same encounters; repeatable "
        "(default: none)",
    )  # fmt: skip
    parser.add_argument(
        "--sobol",
        type=count(MAX_BUDGET),
        metavar="N",
        help="also Sobol' indices of the minimum gap over the model's inputs, from a base "
        "sample of N (N (D + 2) simulations; default: none)",
    )
    parser.add_argument(
        "--sobol-param", action="append", default=[], metavar="NAME=LO:HI",
        help="also a parameter as an input of --sobol, uniform on [LO, HI]; repeatable "
        "(default: none)",
    )  # fmt: skip
    parser.add_argument("--out", metavar="DIR", help="output directory: risk.json, risk.md, "
                        "the curve and the design point; crude also checkpoints there "
                        "(default: print only)")  # fmt: skip
    add_resume_option(parser, "a crude study, the one estimator that resumes")
    add_executor_options(parser)
    add_json_option(parser, "risk.json")


def respelled(exc: FovcaError, ref: Ref, option: str) -> InputError:
    """``exc`` (a library error naming ``ref``) naming the CLI's ``option`` instead."""
    return InputError(*(option if part == ref else part for part in exc.parts))


def comparators(names: list[str]) -> dict[str, Controller | None]:
    """``--compare``: name -> None for baseline2d and none, else the controller it imports."""
    chosen: dict[str, Controller | None] = {}
    for name in dict.fromkeys(names):
        if name in risk.COMPARATORS:
            chosen[name] = None
            continue
        try:
            chosen[name] = load_controller(name)
        except ControllerLoadError as exc:
            raise respelled(exc, Ref("controller"), "--compare") from None
    return chosen


def sobol_ranges(texts: list[str], base: Params, size: int | None) -> tuple[ParamRange, ...]:
    """``--sobol-param NAME=LO:HI`` (each a field of Params, validated at both ends)."""
    if texts and size is None:
        raise InputError(f"--sobol-param {texts[0]!r}: needs --sobol N")
    try:
        ranges = tuple(ParamRange.parse(text, base) for text in texts)
    except ParamError as exc:
        raise respelled(exc, SEARCH_PARAM, "--sobol-param") from None
    names = [r.name for r in ranges]
    for name in names:
        if names.count(name) > 1:
            raise InputError(f"--sobol-param {name}: given twice")
    return ranges


def fingerprint(
    config: risk.RiskConfig, compare: dict[str, Controller | None], gaps: dict | None = None
) -> dict:
    """Everything that decides a crude study's result (what ``--resume`` must repeat);
    ``gaps``: ``--min-gap`` / ``--max-gap`` when given (the space's record leaves them out)."""
    specs = {name: risk.comparator(config, name, law).controller_spec
             for name, law in compare.items()}  # fmt: skip
    return {**config.describe(), "method": "risk-crude", "compare": specs, **(gaps or {})}


def run(args: argparse.Namespace) -> int:
    if args.estimator != "crude" or args.model or args.sobol is not None:
        openturns()  # one clear line if the extra is missing, before any work (crude: scipy)
    if args.resume is not None:
        check_resumable(args.estimator, args.resume)
    event = Event.parse(args.event or "separation<0")
    if event.name in DEPRECATED_EVENTS:  # recorded as typed: a study resumes as it began
        new = DEPRECATED_EVENTS[event.name]
        print(f"fovca: --event {event.name}<X is deprecated; use --event {new}<X",
              file=sys.stderr)  # fmt: skip
    mutant = MUTANTS[args.mutant] if args.mutant else None
    base = resolve_params(mutant.params() if mutant else Params(), args.param)
    ranges = sobol_ranges(args.sobol_param, base, args.sobol)
    controller: Controller
    if mutant:
        controller, spec, label = mutant.law, controller_spec(mutant.law), mutant.name
    else:
        name = args.controller or "paper"
        controller = load_controller(name)
        spec = controller_spec(controller, None if name in BUILTIN_CONTROLLERS else name)
        label = name
    compare = comparators(args.compare)
    space = make_space(args.space, base=base, steps=args.steps, min_gap=args.min_gap,
                       max_gap=args.max_gap)  # fmt: skip
    model = load_model(space, args.model) if args.model else default_model(space)
    own = chosen_requirement(args, [space], controller)  # before anything is written
    if own is not None:
        if args.event is not None:
            given = next(f for f in ("--spec", "--spec-file", "--requirement")
                         if getattr(args, f[2:].replace("-", "_")) is not None)  # fmt: skip
            raise InputError(
                f"--event {args.event} and {given}: the event of a requirement is its "
                "violation (margin < 0); give one or the other"
            )
        event = Event.violated(own)
    where = args.out if args.resume is None else output_dir(args)
    out = writable_dir(where) if where is not None else None  # before the long work
    config = risk.RiskConfig(model, controller, spec, event, args.estimator, args.budget,
                             args.seed, args.mutant, label)  # fmt: skip
    inputs = with_params(model, ranges) if args.sobol is not None else None
    if inputs is not None:
        check_inputs(inputs, args.sobol)  # before the long work
    book = None  # crude checkpoints into --out; the others cannot resume
    if out is not None and args.estimator in RESUMABLE:
        gaps = {k: v for k, v in (("min_gap", args.min_gap), ("max_gap", args.max_gap))
                if v is not None}  # fmt: skip
        book = RiskBook(out, fingerprint(config, compare, gaps), args.resume is not None)
    with make_pool(args) as pool, book or contextlib.nullcontext():
        if args.resume is None and not isinstance(controller, PaperLaw):
            measure = campaign_probe(space, controller, spec, event.property, "random",
                                     args.seed, pool)  # fmt: skip
            say_estimate("risk", estimate_time(measure, args.budget), controller_name(controller),
                         f"the {args.estimator} estimate", not plain_callable(controller),
                         "--compare's runs, Sobol indices and the files")  # fmt: skip

        def runners(c: risk.RiskConfig) -> Runner:
            return Runner(EvalSpec(c.model.space, c.controller, c.event.property,
                                   c.controller_spec), pool)  # fmt: skip

        result = risk.estimate(config, runners, book)
        result = risk.with_ratios(result, compare, runners, book)
        if inputs is not None:
            indices = sobol_indices(inputs, controller, args.sobol, args.seed)
            result = dataclasses.replace(result, sobol=indices)
        files = risk.write(result, out) if out is not None else {}
        if book is not None:
            book.save(complete=True)
    if args.json:
        print_json({**result.to_dict(), "files": files})
    else:
        print(risk.markdown(result), end="")
        if out is not None:
            print(f"written to {out}/: {', '.join(files.values())}")
    failed = result.estimate.probability
    return 1 if failed else 0
