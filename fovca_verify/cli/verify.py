"""``fovca verify``: the main job — proof ledger, every campaign, one report."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from ..campaigns.timebudget import duration
from ..engines.adapter import controller_name
from ..engines.properties import PROPERTIES, campaign_properties
from ..model.law import PaperLaw
from ..model.params import Params
from ..model.world import World
from ..search.falsifiers import FALSIFIERS
from ..studies.verify import (
    KERNEL_BUDGET,
    ROBUSTNESS_BUDGET,
    ROBUSTNESS_GRID,
    SPACE_NAMES,
    USER_DEFAULT_SECONDS,
    VerifyConfig,
    estimate,
    run_verify,
)
from ..studies.verify_records import VerifyCampaign, VerifyResult
from .common import (
    MAX_BUDGET,
    add_choice_option,
    add_controller_option,
    add_deprecated,
    add_executor_options,
    add_json_option,
    add_out_option,
    add_param_option,
    add_seed_option,
    add_time_option,
    add_world_option,
    budget_or_time,
    count,
    make_pool,
    plain_callable,
    print_json,
    resolve_params,
    resolve_world,
    say_estimate,
)
from .envelope import SPACE_HELP
from .fuzz import (
    PROPERTY_HELP,
    add_resume_option,
    add_trust_option,
    chosen_controller,
    output_dir,
    writable_dir,
)

__all__ = [
    "BUDGET_PER_PROBE_HELP",
    "DEFAULT_OUT",
    "HELP",
    "NAME",
    "add_arguments",
    "print_claims",
    "run",
]

NAME = "verify"
DEFAULT_OUT = "fovca-report"
"""The output directory without ``--out`` (in the current directory)."""

BUDGET_PER_PROBE_HELP = "simulations per probe of a boundary search"
"""The meaning of ``--budget-per-probe`` (here and in ``reproduce robustness``)."""

HELP = "the main job: the proof ledger, then every property in every space; one report"


def _cell_budget(text: str) -> int:
    """An argparse type: simulations per cell, a whole number >= 0 (0: skip)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
    if not 0 <= value <= MAX_BUDGET:
        raise argparse.ArgumentTypeError(f"{value}: must be in [0, {MAX_BUDGET:,}] (0 skips)")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_out_option(parser, default=DEFAULT_OUT)
    add_resume_option(parser, "a verify run")
    add_trust_option(parser)
    parser.add_argument(
        "--budget-per-campaign",
        type=count(MAX_BUDGET),
        metavar="N",
        help=f"simulations per campaign; a pair campaign's (default: {KERNEL_BUDGET} for the "
        f"built-in laws; for your own controller what fits {USER_DEFAULT_SECONDS:g} s at its "
        "measured throughput, at most the built-in's)",
    )
    add_deprecated(parser, "--budget", "--budget-per-campaign", "budget_per_campaign",
                   type=count(MAX_BUDGET))  # fmt: skip
    add_time_option(
        parser, "--budget-per-campaign",
        f"a count for the built-in laws, {USER_DEFAULT_SECONDS:g} s for yours",
    )  # fmt: skip
    # paper, or on --resume the checkpoints' controller
    add_controller_option(parser, None, "the checkpoints'")
    add_param_option(parser)
    add_world_option(parser)
    add_executor_options(parser)
    add_seed_option(parser)
    add_choice_option(parser, "--method", list(FALSIFIERS), "cem", "the falsifier")
    add_choice_option(parser, "--property", list(PROPERTIES), help=PROPERTY_HELP,
                      repeatable=True, unset="all")  # fmt: skip
    add_choice_option(parser, "--space", list(SPACE_NAMES), help=SPACE_HELP,
                      repeatable=True, unset="all")  # fmt: skip
    parser.add_argument(
        "--no-figures", action="store_true", help="skip reproducing Fig. 6 in the report"
    )
    parser.add_argument(
        "--budget-per-probe",
        type=_cell_budget,
        default=ROBUSTNESS_BUDGET,
        metavar="N",
        help=f"{BUDGET_PER_PROBE_HELP}; the robustness searches' ({ROBUSTNESS_GRID} "
        "halvings after the two ends; 0 skips them; built-in paper law only)",
    )
    add_deprecated(parser, "--robustness-budget", "--budget-per-probe", "budget_per_probe",
                   type=_cell_budget)  # fmt: skip
    add_json_option(parser, "verify.json")


def run(args: argparse.Namespace) -> int:
    budget_or_time(args, "--budget-per-campaign")
    params = resolve_params(Params(), args.param)
    resumed = sorted(Path(args.resume).glob("campaigns/*/checkpoint.json")) if args.resume else []
    controller, spec = chosen_controller(args, resumed)
    pool = make_pool(args)
    if args.resume is None and args.out is None:
        args.out = DEFAULT_OUT  # named: a fault's line then says --resume fovca-report
    out = writable_dir(output_dir(args))
    world = resolve_world(World(), args.world)
    config = VerifyConfig(
        controller=controller,
        controller_spec=spec,
        params=params,
        budget=args.budget_per_campaign,
        seconds=args.time,
        seed=args.seed,
        method=args.method,
        properties=tuple(args.property or campaign_properties(world)),
        space_names=tuple(args.space or SPACE_NAMES),
        figures=not args.no_figures,
        world=world,
        robustness_budget=args.budget_per_probe,
    )
    chatty = not args.json
    total = len(config.spaces()) * len(config.properties)
    started: list[float] = []

    def progress(campaign: VerifyCampaign) -> None:
        started.append(time.perf_counter())
        if chatty:
            summary = campaign.summary
            found = len(summary.counterexamples)
            print(
                f"  {campaign.space_name:6s} {summary.property_name:15s} "
                f"{summary.simulations:7d} sims  best "
                + summary.best_margin_words()
                + (f"  FOUND {found}" if found else "")
                + _eta(started, total),
                flush=True,
            )

    if chatty:
        print(
            f"fovca verify: proof ledger, then {len(config.spaces()) * len(config.properties)} "
            f"campaigns -> {out}/report.html",
            flush=True,
        )
    with pool:
        if (
            args.budget_per_campaign is not None
            and args.resume is None
            and not isinstance(controller, PaperLaw)
        ):
            say_estimate("verify", estimate(config, pool), controller_name(controller),
                         f"{total} campaigns", not plain_callable(controller))  # fmt: skip
        started.append(time.perf_counter())
        result = run_verify(config, out, progress, pool, resume=args.resume is not None)
    if args.json:
        print_json(result.to_dict())
    else:
        print_claims(result)
        print(f"report     {out / 'report.html'} (and report.md)")
        print(
            f"time       {result.total_s:.0f} s, {result.simulations} simulations",
            file=sys.stdout,
        )
        if result.time_budget is not None:
            timed = result.time_budget
            print(
                f"budget     {timed['budget']} per pair campaign, chosen for "
                f"{timed['seconds']:g} s at {timed['simulations_per_second']:.3g} "
                f"simulations/s (--budget-per-campaign {timed['budget']} replays it)"
            )
    return 1 if result.verdict == "FAIL" else 0


def _eta(done_at: list[float], total: int) -> str:
    """``[k/n, about T left]`` after the k-th campaign (the first stamp is the start; the
    ledger's time counts in the first campaign's)."""
    done = len(done_at) - 1
    if done < 1 or done >= total:
        return f"  [{done}/{total}]"
    left = (done_at[-1] - done_at[0]) / done * (total - done)
    return f"  [{done}/{total}, about {duration(left)} left]"


_MARK = {"holds": "shown", "open": "open", "erratum": "erratum", "refuted": "REFUTED",
         "not-run": "not run"}  # fmt: skip
"""The tone of a claim in the terminal, where colour may not show."""


def print_claims(result: VerifyResult) -> None:
    """The headline, then one line per claim of the paper: tone, claim, verdict."""
    print(f"verdict    {result.headline}")
    print("claims")
    for c in result.claims:
        print(f"  {_MARK.get(c.tone, c.tone):8s} {c.claim}\n           {c.verdict}")
