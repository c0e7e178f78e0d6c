"""``fovca verify``: the one-stop job — the proof ledger, then a campaign on every property and
search space, written up as ``report.md`` and a self-contained ``report.html``.

The report opens with the paper's claims, each with its verdict in words (:mod:`.claims`), and
a headline that says what was shown. ``verdict`` in ``verify.json`` is the exit code's:
``FAIL`` (exit 1) when an obligation or a claim is refuted or a campaign found a
counterexample, ``PASS`` (exit 0) otherwise, which says only that nothing was refuted, not that
anything was proved. Budgets are per campaign and scaled by space (a ``fig5`` run is 3.6 times
longer than a ``pair`` run). The built-in laws default to :data:`KERNEL_BUDGET`; any other
controller (plain Python on the generic engine can be a thousand times slower than the kernel;
a compiled one is about as fast) defaults to what fits :data:`USER_DEFAULT_SECONDS` at its
measured throughput (:mod:`fovca_verify.campaigns.timebudget`), as ``--time`` does for any.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..campaigns.checkpoint import CHECKPOINT, DirLock, refuse_interrupted
from ..campaigns.fuzz import CampaignSummary, FuzzConfig, check_rules, fuzz, whole
from ..campaigns.runner import Pool
from ..campaigns.timebudget import Estimate, budget_for_time, campaign_probe, estimate_time
from ..engines.compiled import runs_on_kernel
from ..engines.properties import PROPERTIES
from ..engines.reference import controller_name
from ..files import JSONObject, write_json
from ..model.law import Controller, PaperLaw
from ..model.params import Params
from ..model.world import IDEAL, World
from ..search.falsifiers import FALSIFIERS
from ..search.spaces import Fig5Space, PairSpace, SearchSpace, SqueezeSpace, SwarmSpace
from .claims import failures, headline, headline_tone, paper_claims
from .controller_verdict import subject_claims, subject_headline
from .risk.verify import RiskSection
from .verify_records import (
    Fig6Section,
    Figures,
    RobustnessSection,
    VerifyCampaign,
    VerifyResult,
    campaign_summary_from_dict,
)

__all__ = [
    "BUDGET_FILE",
    "KERNEL_BUDGET",
    "MIN_TIMED_BUDGET",
    "ROBUSTNESS_BUDGET",
    "ROBUSTNESS_GRID",
    "SPACE_NAMES",
    "SPACE_SHARE",
    "USER_DEFAULT_SECONDS",
    "Progress",
    "VerifyConfig",
    "VerifyResult",
    "choose_budget",
    "estimate",
    "run_verify",
]

KERNEL_BUDGET = 50_000
"""Default simulations per ``pair`` campaign for the built-in laws (about 2 min on 2 cores);
also the most that the default time gives any controller."""
USER_DEFAULT_SECONDS = 120.0
"""Default time of all campaigns together for any other controller (about the built-in's)."""
MIN_TIMED_BUDGET = 10
"""The least a time budget gives a ``pair`` campaign (a very slow controller still gets tried)."""
BUDGET_FILE = "budget.json"
"""Where a chosen-by-time budget is kept, so that ``--resume`` continues with the same count."""
SPACE_SHARE = {"pair": 1.0, "fig5": 0.2, "swarm": 0.25, "squeeze": 0.25}
"""Each space's budget as a share of the ``pair`` budget (its runs are longer). ``squeeze``
(three aircraft, one between two intruders) asks whether Prop. 2 survives a third aircraft,
where its eq. (24) does not (ledger ``P2-eq24-N``)."""
SPACE_NAMES = tuple(SPACE_SHARE)
"""The spaces ``fovca verify`` searches by default: all of them."""
ROBUSTNESS_BUDGET = 30
"""Default simulations per probe of the report's boundary searches (a few seconds in all)."""
Progress = Callable[[VerifyCampaign], None]
"""What :func:`run_verify` calls after each campaign, with the campaign (its summary)."""
ROBUSTNESS_GRID = 2
"""Halvings per boundary search in the report, after its two ends (``fovca reproduce
robustness``: 6)."""


@dataclass(frozen=True, kw_only=True)
class VerifyConfig:
    """What ``fovca verify`` runs: the ledger at ``params``, then every property x space.

    Validated on construction: a bad value is one
    :class:`~fovca_verify.campaigns.fuzz.ConfigError` line naming the field, the value and
    the rule.
    """

    controller: Controller
    controller_spec: JSONObject
    params: Params = field(default_factory=Params)
    budget: int | None = None
    seconds: float | None = None
    """``--time``: the campaigns' time, turned into ``budget`` by a probe (None: the default)."""
    seed: int = 0
    method: str = "cem"
    properties: tuple[str, ...] = tuple(PROPERTIES)
    space_names: tuple[str, ...] = SPACE_NAMES
    figures: bool = True
    """Reproduce Fig. 6 (the paper's randomised study) into the report (built-in laws only)."""
    world: World = IDEAL
    """The world of every campaign (:mod:`fovca_verify.model.world`); the ledger, Fig. 6 and the
    risk section stay in the paper's ideal world."""
    robustness_budget: int = ROBUSTNESS_BUDGET
    """Simulations per cell of the robustness sweeps (:mod:`.robustness`; built-in paper law
    only); 0 skips them."""

    def __post_init__(self) -> None:
        check_rules(self, [
            ("controller", callable(self.controller), "must be a controller (a callable)"),
            ("controller_spec", isinstance(self.controller_spec, dict), "must be a dict"),
            ("params", isinstance(self.params, Params), "must be a Params"),
            ("budget", self.budget is None or whole(self.budget, 1),
             "must be None (the default) or a whole number >= 1 (simulations per pair campaign)"),
            ("seconds", self.seconds is None or (
                isinstance(self.seconds, int | float) and math.isfinite(self.seconds)
                and self.seconds > 0 and self.budget is None),
             "must be None or a time > 0, and not given with budget (one or the other)"),
            ("seed", whole(self.seed, 0), "must be a whole number >= 0 (numpy seeds)"),
            ("method", self.method in FALSIFIERS, f"must be one of {', '.join(FALSIFIERS)}"),
            ("properties", isinstance(self.properties, tuple)
             and all(p in PROPERTIES for p in self.properties),
             f"must be a tuple of {', '.join(PROPERTIES)}"),
            ("space_names", isinstance(self.space_names, tuple)
             and all(n in SPACE_SHARE for n in self.space_names),
             f"must be a tuple of {', '.join(SPACE_SHARE)}"),
            ("figures", isinstance(self.figures, bool), "must be True or False"),
            ("world", isinstance(self.world, World), "must be a World"),
            ("robustness_budget", whole(self.robustness_budget, 0),
             "must be a whole number >= 0 (simulations per cell; 0 skips the sweeps)"),
        ])  # fmt: skip

    @property
    def timed(self) -> bool:
        """Whether the budget is to be chosen by time (``--time``, or the default for any
        controller but a built-in law)."""
        return self.budget is None and (
            self.seconds is not None or not isinstance(self.controller, PaperLaw)
        )

    @property
    def pair_budget(self) -> int:
        """Simulations per ``pair`` campaign (once :func:`choose_budget` has set a timed one)."""
        if self.budget is not None:
            return self.budget
        if self.timed:
            raise ValueError("a budget by time: choose_budget() measures it first")
        return KERNEL_BUDGET

    def spaces(self) -> list[SearchSpace]:
        short = not runs_on_kernel(self.controller)  # keep engine runs affordable
        spaces: list[SearchSpace] = [
            PairSpace(
                base=self.params, min_gap=2.0, steps=400 if short else 1000, world=self.world
            ),
            Fig5Space(base=self.params, steps=900 if short else 3600, world=self.world),
            SwarmSpace(base=self.params, fleet=4, steps=400 if short else 1000, world=self.world),
            SqueezeSpace(base=self.params, steps=400 if short else 1000, world=self.world),
        ]
        return [s for s in spaces if s.name in self.space_names]


def choose_budget(
    config: VerifyConfig, out: Path, pool: Pool, resume: bool
) -> tuple[VerifyConfig, JSONObject | None]:
    """``config`` with its ``pair`` budget set, and how time chose it (None: a count).

    A timed budget is measured by a probe of the first campaign (its space, property and
    falsifier, on ``pool``) and split evenly over the campaigns (the space shares make their
    runs cost about the same); it is kept in ``out/budget.json``, which ``resume`` reads back
    so that a continued verify runs the same counts.
    """
    if not config.timed:
        return config, None
    stored = out / BUDGET_FILE
    if resume and stored.exists():
        record: JSONObject = json.loads(stored.read_text())
        return dataclasses.replace(config, budget=int(record["budget"]), seconds=None), record
    spaces = config.spaces()
    if not spaces or not config.properties:
        return dataclasses.replace(config, budget=KERNEL_BUDGET, seconds=None), None
    first = next((s for s in spaces if s.name == "pair"), spaces[0])
    share = SPACE_SHARE[first.name]
    measure = campaign_probe(first, config.controller, config.controller_spec,
                             config.properties[0], config.method, config.seed, pool)  # fmt: skip
    seconds = config.seconds if config.seconds is not None else USER_DEFAULT_SECONDS
    timed = budget_for_time(
        seconds, measure, share=1.0 / (len(spaces) * len(config.properties)),
        minimum=MIN_TIMED_BUDGET,
        maximum=KERNEL_BUDGET if config.seconds is None else 10**12,
    )  # fmt: skip
    record = {**timed.to_dict(), "budget": max(MIN_TIMED_BUDGET, int(timed.budget / share))}
    write_json(stored, record)
    return dataclasses.replace(config, budget=record["budget"], seconds=None), record


def estimate(config: VerifyConfig, pool: Pool) -> Estimate:
    """How long the campaigns of ``config`` (a count budget) will take, by a short probe of
    the first campaign (its space, property and falsifier, on ``pool``). The space shares
    make every campaign cost about a ``pair`` campaign, so the campaigns cost as much as
    ``pair_budget`` probe simulations each."""
    spaces = config.spaces()
    first = next((s for s in spaces if s.name == "pair"), spaces[0])
    measure = campaign_probe(first, config.controller, config.controller_spec,
                             config.properties[0], config.method, config.seed, pool)  # fmt: skip
    n = len(config.properties)
    total = n * sum(_budget(config, s) for s in spaces)
    equivalent = n * len(spaces) * int(_budget(config, first) / SPACE_SHARE[first.name])
    return estimate_time(measure, total, equivalent)


def _budget(config: VerifyConfig, space: SearchSpace) -> int:
    return max(10, int(config.pair_budget * SPACE_SHARE[space.name]))


def _finished_summary(folder: Path) -> CampaignSummary | None:
    """The summary of a campaign that ran to its end in ``folder`` (None if it did not)."""
    try:
        checkpoint = json.loads((folder / CHECKPOINT).read_text())
        summary: JSONObject = json.loads((folder / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if not (isinstance(checkpoint, dict) and checkpoint.get("complete")):
        return None
    return campaign_summary_from_dict(summary)


def run_verify(
    config: VerifyConfig,
    out: Path,
    progress: Progress | None = None,
    pool: Pool | None = None,
    resume: bool = False,
) -> VerifyResult:
    """Run the ledger and every campaign; write ``report.md``, ``report.html``, ``verify.json``.

    The campaigns run on ``pool`` (default serial; see :mod:`fovca_verify.campaigns.runner`).
    With ``resume``, a campaign that finished in ``out`` is read back, an interrupted one is
    continued from its checkpoint, and the others run; the ledger and Fig. 6 (seconds) run
    again. The result is the one an uninterrupted run gives. A budget by time
    (:func:`choose_budget`) is measured first. ``out`` is locked meanwhile (each
    campaign folder in it has its own lock too), so two verifies never write one report.
    """
    out.mkdir(parents=True, exist_ok=True)
    with DirLock(out):
        if not resume:  # before the ledger and the first campaigns run again
            folders = [_folder(out, s, p) for s in config.spaces() for p in config.properties]
            refuse_interrupted(out, [folder / CHECKPOINT for folder in folders])
        pool = pool or Pool()
        config, time_budget = choose_budget(config, out, pool, resume)
        return _run_verify(config, out, progress, pool, resume, time_budget)


def _subject(config: VerifyConfig) -> str:
    """The controller under test by name: its import path, else its law's name."""
    path = config.controller_spec.get("import")
    return path if isinstance(path, str) else controller_name(config.controller)


def _folder(out: Path, space: SearchSpace, prop: str) -> Path:
    return out / "campaigns" / f"{space.name}-{prop}"


def _campaign(
    config: VerifyConfig,
    space: SearchSpace,
    prop: str,
    folder: Path,
    pool: Pool | None,
    resume: bool,
) -> CampaignSummary:
    """Run (or, with ``resume``, continue) one campaign; its summary."""
    campaign = FuzzConfig(
        space=space,
        controller=config.controller,
        controller_spec=config.controller_spec,
        property=prop,
        method=config.method,
        budget=_budget(config, space),
        seed=config.seed,
        max_reports=2 if isinstance(config.controller, PaperLaw) else 1,
    )
    resuming = resume and (folder / CHECKPOINT).exists()
    return fuzz(campaign, folder, pool, resume=resuming)


def _risk(config: VerifyConfig, out: Path) -> RiskSection:
    """The collision estimate or bound under the Fig. 5 model, with the risk ratios."""
    from .risk.verify import risk_section

    return risk_section(config.params, config.seed, _budget(config, Fig5Space()), out)


def _robustness(config: VerifyConfig, folder: Path, resume: bool) -> RobustnessSection:
    """A verdict per world knob and property (:func:`~.robustness.reproduce_robustness`:
    vacuous and derived rows cost no simulation, the others a short boundary search),
    journalled in ``folder`` and resumed from it (its time is in the timings, not here: a
    resumed run's section equals an uninterrupted one's)."""
    from .robustness.study import JOURNAL, reproduce_robustness

    resuming = resume and (folder / JOURNAL).exists()
    r = reproduce_robustness(folder, budget_per_probe=config.robustness_budget,
                             probes=ROBUSTNESS_GRID, seed=config.seed, params=config.params,
                             resume=resuming, triage_k=1)  # fmt: skip
    return RobustnessSection(
        rows=r.rows, probes=ROBUSTNESS_GRID, budget_per_probe=config.robustness_budget,
        md="robustness/robustness.md",
        command="fovca reproduce robustness --budget-per-probe N --out DIR",
    )  # fmt: skip


def _run_verify(
    config: VerifyConfig,
    out: Path,
    progress: Progress | None,
    pool: Pool | None,
    resume: bool,
    time_budget: JSONObject | None = None,
) -> VerifyResult:
    from ..symbolic import ledger
    from .verify_report import load_findings, margin_overview, write_reports

    timings: dict[str, float] = {}
    start = time.perf_counter()
    entries = ledger(config.params if config.params != Params() else None)
    timings["proof ledger"] = time.perf_counter() - start
    campaigns: list[VerifyCampaign] = []
    for space in config.spaces():
        for prop in config.properties:
            tick = time.perf_counter()
            folder = _folder(out, space, prop)
            finished = _finished_summary(folder) if resume else None
            summary = finished or _campaign(config, space, prop, folder, pool, resume)
            campaign = VerifyCampaign(summary, str(folder.relative_to(out)))
            campaigns.append(campaign)
            timings[f"fuzz {space.name} {prop}"] = time.perf_counter() - tick
            if progress is not None:
                progress(campaign)
    fig6_section = risk_section = robustness_section = None
    if config.figures and isinstance(config.controller, PaperLaw):
        from .fig6 import reproduce_fig6

        tick = time.perf_counter()
        fig6 = reproduce_fig6(
            out / "figures" / "fig6", runs=1000, seed=config.seed, params=config.params
        )
        fig6_section = Fig6Section(fig6, "figures/fig6/fig6.png", "figures/fig6/claims.md")
        timings["reproduce fig6 (1000 runs)"] = time.perf_counter() - tick
        tick = time.perf_counter()
        risk_section = _risk(config, out)
        timings["risk under the Fig. 5 model"] = time.perf_counter() - tick
    if config.robustness_budget and isinstance(config.controller, PaperLaw):
        tick = time.perf_counter()
        robustness_section = _robustness(config, out / "robustness", resume)
        timings["robustness sweeps"] = time.perf_counter() - tick
    refuted = [e.id for e in entries if str(e.status) == "refuted"]
    found = [f"{c.space_name}/{c.summary.property_name}" for c in campaigns
             if c.summary.counterexamples]  # fmt: skip
    simulations = sum(c.summary.simulations for c in campaigns)
    # the claims read the JSON forms (the ones verify.json keeps)
    ledger_rows = [e.to_dict() for e in entries]
    campaign_rows = [c.to_dict() for c in campaigns]
    subject = None if config.controller == PaperLaw() else _subject(config)
    findings = load_findings(campaigns, out)
    if subject is None:
        fig6_row = None if fig6_section is None else fig6_section.to_dict()
        claims = paper_claims(ledger_rows, campaign_rows, findings, fig6_row,
                              2 * config.params.r)  # fmt: skip
        failed = failures(refuted, found, claims)
        first = headline(claims, simulations, failed)
    else:  # the verdict about the controller under test first, the ledger's as the paper's
        own, paper = subject_claims(ledger_rows, campaign_rows, findings, 2 * config.params.r,
                                    subject, config.properties)  # fmt: skip
        claims = own + paper
        failed = failures(refuted, found, claims)
        first = subject_headline(subject, own, paper, refuted)
    result = VerifyResult(
        verdict="FAIL" if failed else "PASS",
        headline=first,
        headline_tone=headline_tone(claims, bool(failed)),
        claims=tuple(claims),
        refuted=tuple(refuted),
        campaigns_with_counterexamples=tuple(found),
        controller=config.controller_spec,
        params=config.params.to_dict(),
        hypotheses_violated=tuple(h.name for h in config.params.hypotheses_violated()),
        seed=config.seed,
        method=config.method,
        ledger=tuple(entries),
        campaigns=tuple(campaigns),
        figures=Figures(fig6_section, risk_section, robustness_section),
        simulations=simulations,
        timings_s=timings,
        total_s=time.perf_counter() - start,
        time_budget=time_budget,
    )
    overview = out / "margins.png"

    margin_overview(campaigns, overview)
    write_json(out / "verify.json", result.to_dict())
    write_reports(result, out)
    return result
