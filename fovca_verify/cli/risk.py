"""``fovca risk``: P(event) per encounter under an encounter model, with rare-event estimators."""

from __future__ import annotations

import argparse
import dataclasses

from ..campaigns.runner import EvalSpec, Runner
from ..controller import Controller
from ..loading import BUILTIN_CONTROLLERS, controller_spec
from ..mutants import MUTANTS
from ..params import Params
from ..search.encounters import default_model, load_model, openturns
from ..search.spaces import make_space
from ..studies import risk
from ..studies.risk_estimators import ESTIMATORS
from ..studies.risk_events import EVENT_PROPERTIES, Event
from ..studies.risk_sobol import sobol_indices
from .common import (
    MAX_BUDGET,
    add_choice_option,
    add_executor_options,
    add_json_option,
    add_param_option,
    add_seed_option,
    count,
    load_controller,
    make_pool,
    print_json,
    resolve_params,
)
from .fuzz import writable_dir

NAME = "risk"
HELP = (
    "estimate P(event) per encounter under an encounter model (crude, subset, nais, ce-is, "
    "form): the estimate, its cv and interval or bound, the design point, the risk curve"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--event",
        default="separation<0",
        metavar="NAME<X",
        help=f"the failure event, NAME one of {', '.join(EVENT_PROPERTIES)} (e.g. min-gap<0.5)",
    )
    add_choice_option(parser, "--estimator", list(ESTIMATORS), "subset")
    add_choice_option(parser, "--space", ["fig5", "pair"], "fig5", "the encounter space")
    parser.add_argument(
        "--model",
        metavar="FILE",
        help="a JSON encounter model (marginals and copula on the space's unit coordinates; "
        "default: the space's stated model, Sec. VI's for fig5)",
    )
    parser.add_argument(
        "--budget", type=count(MAX_BUDGET), default=20_000, metavar="N", help="simulations"
    )
    add_seed_option(parser)
    who = parser.add_mutually_exclusive_group()
    who.add_argument(
        "--controller", metavar="SPEC", help="paper, baseline2d, or package.module:name "
        "(default: paper)",
    )  # fmt: skip
    add_choice_option(who, "--mutant", list(MUTANTS), help="a planted fault", unset="none")
    add_param_option(parser)
    add_choice_option(
        parser, "--compare", list(risk.COMPARATORS), repeatable=True, unset="none",
        help="also the risk ratio against the 2D baseline or no avoidance, same encounters",
    )  # fmt: skip
    parser.add_argument(
        "--sobol",
        type=count(MAX_BUDGET),
        metavar="N",
        help="also Sobol' indices of the minimum gap over the model's inputs, from a base "
        "sample of N (N (D + 2) simulations; default: none)",
    )
    parser.add_argument("--out", metavar="DIR", help="write risk.json, risk.md, the curve "
                        "and the design point there (default: print only)")  # fmt: skip
    add_executor_options(parser)
    add_json_option(parser, "print risk.json")


def run(args: argparse.Namespace) -> int:
    openturns()  # one clear line if the extra is missing, before any work
    event = Event.parse(args.event)
    mutant = MUTANTS[args.mutant] if args.mutant else None
    base = resolve_params(mutant.params() if mutant else Params(), args.param)
    controller: Controller
    if mutant:
        controller, spec, label = mutant.law, controller_spec(mutant.law), mutant.name
    else:
        name = args.controller or "paper"
        controller = load_controller(name)
        spec = controller_spec(controller, None if name in BUILTIN_CONTROLLERS else name)
        label = name
    space = make_space(args.space, base=base)
    model = load_model(space, args.model) if args.model else default_model(space)
    out = writable_dir(args.out) if args.out is not None else None  # before the long work
    config = risk.RiskConfig(model, controller, spec, event, args.estimator, args.budget,
                             args.seed, args.mutant, label)  # fmt: skip
    with make_pool(args) as pool:

        def runners(c: risk.RiskConfig) -> Runner:
            return Runner(EvalSpec(c.model.space, c.controller, c.event.property,
                                   c.controller_spec), pool)  # fmt: skip

        result = risk.estimate(config, runners)
        result = risk.with_ratios(result, list(dict.fromkeys(args.compare or [])), runners)
    if args.sobol is not None:
        indices = sobol_indices(model, controller, args.sobol, args.seed)
        result = dataclasses.replace(result, sobol=indices)
    files = risk.write(result, out) if out is not None else {}
    if args.json:
        print_json({**result.to_dict(), "files": files})
    else:
        print(risk.markdown(result), end="")
        if out is not None:
            print(f"written to {out}/: {', '.join(files.values())}")
    failed = result.estimate.probability
    return 1 if failed else 0
