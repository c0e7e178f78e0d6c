"""A fuzzing campaign: search, then shrink, triage and write every finding.

``fuzz`` runs one falsifier over one space against one property and writes into ``out``:
``summary.json`` (``best_margin``, ``simulations``, ``first_counterexample_at`` and
``found_by``, the method whose points held it,
``counterexamples``: file names, ``findings``: per file its ``kind`` — ``violation`` or
``numerical-fault`` — and the triage tiers it is real in, ``numerical_faults``: simulations
that went non-finite, ...), ``summary.md``, and per finding a counterexample JSON
and PNG (see :mod:`fovca_verify.findings.counterexample`).

The search runs on a :class:`~fovca_verify.campaigns.runner.Pool` (serial, local processes or
Dask); while it runs, ``out`` is locked, raw findings are written as they arrive and the
search is checkpointed (:mod:`fovca_verify.campaigns.checkpoint`), so ``fuzz(..., resume=True)``
continues a killed campaign and ends with the same summary. Only the timing fields
(:data:`TIMING_FIELDS`) depend on the executor.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..engines.compiled import runs_on_kernel
from ..engines.properties import PROPERTIES, Margin
from ..errors import EnvironmentFault, InputError
from ..files import JSONObject, atomic_write_text, make_dir, write_json
from ..findings.counterexample import Counterexample
from ..findings.fingerprint import fingerprint as finding_fingerprint
from ..findings.triage import triage
from ..model.law import Controller
from ..model.scenarios import Scenario
from ..requirements.property import RequirementProperty
from ..search.evaluate import Evaluator, finite, scenario_margins
from ..search.falsifiers import DEFAULT_FALSIFIER
from ..search.outcome import Resume, SearchOutcome
from ..search.protocol import FALSIFIERS, get_falsifier, run_falsifier
from ..search.shrink import shrink
from ..search.spaces import SearchSpace
from .checkpoint import CampaignDir
from .memory import campaign_bytes, check_memory
from .runner import EvalSpec, Pool, Runner
from .summary import (
    CampaignSummary,
    FindingRecord,
    finding_record,
    findings_heading,
    summary_markdown,
)

__all__ = [
    "BOOK_BYTES",
    "REPORT_BYTES",
    "SAME_ENCOUNTER_TOL",
    "TIMING_FIELDS",
    "CampaignSummary",
    "ConfigError",
    "FindingRecord",
    "FuzzConfig",
    "Rule",
    "check_rules",
    "expected_bytes",
    "finding_record",
    "finding_run",
    "findings_heading",
    "fingerprint",
    "fuzz",
    "make_counterexample",
    "property_key",
    "property_margin",
    "same_encounter",
    "summary_markdown",
    "truncated",
    "whole",
]

TIMING_FIELDS = (
    "search_seconds", "simulations_per_second", "total_seconds", "execution", "time_budget",
)  # fmt: skip
"""Summary fields that depend on the machine and the executor (all others never do)."""


class ConfigError(InputError):
    """A campaign or verify setting breaks a rule; the message names field, value and rule."""


Rule = tuple[str, bool, str]
"""``(field, holds, rule)``: one check of a configuration's field."""


def check_rules(config: object, rules: list[Rule]) -> None:
    """Raise :class:`ConfigError` for the first rule that does not hold.

    Parameters
    ----------
    config : object
        The (dataclass) configuration the rules are about; its field values go in the message.
    rules : list of (field, holds, rule)
        The checks, in the order they are reported.
    """
    for name, ok, rule in rules:
        if not ok:
            value = getattr(config, name)
            raise ConfigError(f"{type(config).__name__} field {name}={value!r:.80}: {rule}")


def whole(value: object, low: int) -> bool:
    """Whether ``value`` is an ``int`` (not a bool) ``>= low``."""
    return isinstance(value, int) and not isinstance(value, bool) and value >= low


@dataclass(frozen=True, kw_only=True)
class FuzzConfig:
    """One campaign: a falsifier ``method`` with ``budget`` simulations over ``space``.

    Validated on construction: a bad value is one :class:`ConfigError` line naming the field,
    the value and the rule.
    """

    space: SearchSpace
    controller: Controller
    controller_spec: JSONObject
    property: str | RequirementProperty = "separation"
    """A built-in property's name, or a user's requirement (an STL spec, a Python one)."""
    method: str = DEFAULT_FALSIFIER
    budget: int = 10_000
    seed: int = 0
    mutant: str | None = None
    max_reports: int = 3
    triage: bool = True
    time_budget: JSONObject | None = None
    """How ``--time`` chose ``budget`` (:class:`~fovca_verify.campaigns.timebudget.TimedBudget`
    as a dict), or None; a record only: the result depends on ``budget`` alone."""

    def __post_init__(self) -> None:
        check_rules(self, [
            ("space", isinstance(self.space, SearchSpace), "must be a SearchSpace"),
            ("controller", callable(self.controller), "must be a controller (a callable)"),
            ("controller_spec", isinstance(self.controller_spec, dict), "must be a dict"),
            ("property", isinstance(self.property, RequirementProperty)
             or self.property in PROPERTIES, f"must be one of {', '.join(PROPERTIES)}"),
            ("method", self.method in FALSIFIERS, f"must be one of {', '.join(FALSIFIERS)}"),
            ("budget", whole(self.budget, 1), "must be a whole number >= 1 (simulations)"),
            ("seed", whole(self.seed, 0), "must be a whole number >= 0 (numpy seeds)"),
            ("mutant", self.mutant is None or isinstance(self.mutant, str), "must be a name"),
            ("max_reports", whole(self.max_reports, 0), "must be a whole number >= 0"),
            ("triage", isinstance(self.triage, bool), "must be True or False"),
        ])  # fmt: skip


def truncated(scenario: Scenario, worst_time: float | None) -> Scenario:
    """The scenario cut just after its worst moment (a shorter, equally failing replay)."""
    if worst_time is None:
        return scenario
    steps = min(scenario.steps, math.floor(worst_time / scenario.params.dt) + 2)
    return Scenario(
        scenario.q0, scenario.theta0, scenario.dest, steps, scenario.params, scenario.name,
        scenario.world,
    )  # fmt: skip


def property_key(config: FuzzConfig) -> str:
    """The campaign's property as files name it: a built-in's name, ``spec`` or
    ``requirement``."""
    prop = config.property
    return prop.name if isinstance(prop, RequirementProperty) else prop


def property_margin(config: FuzzConfig, scenario: Scenario) -> Margin:
    """The campaign's property's margin of one scenario."""
    if isinstance(config.property, RequirementProperty):
        return config.property.scenario_margin(scenario, config.controller)
    return scenario_margins(scenario, config.controller)[config.property]


def finding_run(config: FuzzConfig, x: np.ndarray) -> tuple[Scenario, Margin]:
    """The encounter of a (shrunk) finding cut just after its worst moment, and its margin
    (a requirement has no worst moment: its encounter is kept whole)."""
    scenario = config.space.decode(x[None]).scenario(0)
    worst = property_margin(config, scenario)
    cut = truncated(scenario, worst.time)
    margin = property_margin(config, cut)
    if not margin.violated:  # cutting never removes the worst moment; keep the full run if so
        return scenario, worst
    return cut, margin


SAME_ENCOUNTER_TOL = 1e-9
"""Relative tolerance under which two findings are the same encounter (:func:`same_encounter`)."""


def same_encounter(a: tuple[Scenario, Margin], b: tuple[Scenario, Margin]) -> bool:
    """Whether two findings are one encounter: the same initial state (positions, headings),
    steps, parameters and world, and the same margin, worst moment and pair, within
    :data:`SAME_ENCOUNTER_TOL` (their destinations may differ where the run never felt them:
    the same collision, drawn twice). Two numerical faults compare on the state alone."""
    (sa, ma), (sb, mb) = a, b
    if (sa.steps, sa.params, sa.world, ma.where) != (sb.steps, sb.params, sb.world, mb.where):
        return False
    close = all(
        np.allclose(u, v, rtol=SAME_ENCOUNTER_TOL, atol=SAME_ENCOUNTER_TOL)
        for u, v in ((sa.q0, sb.q0), (sa.theta0, sb.theta0))
    )
    if not close or ma.kind != mb.kind:
        return False
    if ma.kind == "numerical-fault":
        return True
    scale = max(1.0, abs(ma.value))
    if ma.time is None or mb.time is None:
        times = ma.time is None and mb.time is None
    else:
        times = abs(ma.time - mb.time) <= SAME_ENCOUNTER_TOL * max(1.0, ma.time)
    return bool(times and abs(ma.value - mb.value) <= SAME_ENCOUNTER_TOL * scale)


def make_counterexample(
    config: FuzzConfig,
    index: int,
    x: np.ndarray,
    measured: tuple[Scenario, Margin] | None = None,
) -> Counterexample:
    """Cut, re-measure and triage one (shrunk) finding (``measured``: its
    :func:`finding_run`, if already run)."""
    scenario, margin = measured or finding_run(config, x)
    prop = config.property
    verdict = triage(scenario, config.controller, prop).to_dict() if config.triage else None
    return Counterexample(
        property_name=property_key(config),
        margin=margin.value,
        scenario=scenario,
        controller=config.controller_spec,
        worst_time=margin.time,
        worst_where=margin.where,
        mutant=config.mutant,
        triage=verdict,
        fingerprint=finding_fingerprint(config.controller_spec),
        requirement=prop.record() if isinstance(prop, RequirementProperty) else None,
        search={
            **config.space.describe(),
            "method": config.method,
            "seed": config.seed,
            "simulation_index": index,
            "x": x.tolist(),
            "shrunk": True,
        },
    )


def _progress_bar(budget: int) -> Any:
    if not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=budget, unit="sim", file=sys.stderr, leave=False)


def fingerprint(config: FuzzConfig) -> JSONObject:
    """The JSON form of everything that decides a campaign's result (for ``--resume``)."""
    prop = config.property
    data = {
        "property": property_key(config),
        **({"requirement": prop.record()} if isinstance(prop, RequirementProperty) else {}),
        "method": config.method,
        "seed": config.seed,
        "budget": config.budget,
        "space": config.space.describe(),
        "params": config.space.base.to_dict(),
        "controller": config.controller_spec,
        "mutant": config.mutant,
        "max_reports": config.max_reports,
        "triage": config.triage,
    }
    normal: JSONObject = json.loads(json.dumps(data, default=str))
    return normal


REPORT_BYTES = 160 * 1024
"""A finding's files, at most: its JSON (scenario, triage; a few KB) and its PNG (about 95 KB)."""
BOOK_BYTES = 64 * 1024
"""The checkpoint (rewritten beside itself), the summaries and some raw findings."""


def expected_bytes(config: FuzzConfig) -> int:
    """What a campaign is expected to write: its books, and each finding it may report."""
    return BOOK_BYTES + config.max_reports * REPORT_BYTES


def fuzz(
    config: FuzzConfig, out: Path, pool: Pool | None = None, resume: bool = False
) -> CampaignSummary:
    """Run the campaign on ``pool`` (default serial), write its files into ``out``.

    With ``resume``, continue the interrupted campaign checkpointed in ``out`` (its
    configuration must be ``config``'s). Returns the summary.
    """
    pool = pool or Pool()
    check_memory(_peak_bytes(config, pool), "this campaign")
    make_dir(out)
    evaluator = Evaluator(config.space, config.controller, config.property)
    folder = CampaignDir(out, fingerprint(config), evaluator.tolerance)
    try:
        with folder:
            resumed = folder.start(resume)
            try:
                return _fuzz(config, out, evaluator, folder, pool, resumed)
            except EnvironmentFault:
                raise  # the checkpoint so far is valid: resumable
            except Exception:  # a controller fault, say: leave no empty checkpoint behind
                folder.discard_if_empty()
                raise
    except EnvironmentFault as exc:
        raise exc.keeping(folder.kept(), folder.resumable()) from None


def _peak_bytes(config: FuzzConfig, pool: Pool) -> tuple[int, str]:
    """:func:`~fovca_verify.campaigns.memory.campaign_bytes` of ``config`` on ``pool``."""
    encounters = config.space.decode(np.full((1, config.space.dim), 0.5))
    local = pool.choice.kind in ("processes", "dask-local")
    return campaign_bytes(
        int(encounters.q0.shape[1]), int(encounters.steps),
        kernel=True, triaged=config.triage,  # every engine searches without a trace
        reports=config.max_reports, workers=pool.choice.workers if local else 1,
    )  # fmt: skip


def _fuzz(
    config: FuzzConfig,
    out: Path,
    evaluator: Evaluator,
    folder: CampaignDir,
    pool: Pool,
    resumed: Resume | None,
) -> CampaignSummary:
    resuming = resumed is not None
    if resumed is not None and (
        not get_falsifier(config.method).resumable or not resumed[0].simulations
    ):
        resumed = None  # de, or killed before its first fold: run from the start (same result)
    spec = EvalSpec(config.space, config.controller, config.property, config.controller_spec)
    runner = Runner(spec, pool, on_result=folder.write_findings)
    bar = _progress_bar(config.budget)

    def progress(outcome: SearchOutcome, budget: int) -> None:
        if bar is not None:
            bar.n = min(outcome.simulations, budget)
            bar.set_postfix(best=f"{outcome.best_margin:.4g}", refresh=False)
            bar.refresh()

    start = time.perf_counter()
    already = resumed[0].simulations if resumed else 0
    if resumed is not None and folder.ended:
        outcome = resumed[0]  # stopped after its search (a fault, a kill): only reports left
    else:
        outcome = run_falsifier(
            config.method, evaluator, config.budget, config.seed, progress=progress,
            runner=runner, checkpoint=folder.save, resume=resumed,
        )  # fmt: skip
    if bar is not None:
        bar.close()
    folder.save(outcome, {}, complete=True)
    search_seconds = time.perf_counter() - start
    chosen = sorted(outcome.counterexamples, key=lambda c: c[2])[: config.max_reports]
    files: list[str] = []
    findings: list[FindingRecord] = []
    seen: list[tuple[Scenario, Margin]] = []
    on_kernel = runs_on_kernel(config.controller)
    for index, x, _ in chosen:
        x, _ = shrink(evaluator, x, max_simulations=600 if on_kernel else 40)
        run = finding_run(config, x)
        twin = next((k for k, other in enumerate(seen) if same_encounter(run, other)), None)
        if twin is not None:  # the same encounter again: written once, counted
            findings[twin] = replace(findings[twin], duplicates=findings[twin].duplicates + 1)
            continue
        seen.append(run)
        cx = make_counterexample(config, index, x, run)
        name = f"cx-{property_key(config)}-{config.method}-s{config.seed}-{len(files)}.json"
        cx.save(out / name, controller=config.controller)
        files.append(name)
        findings.append(finding_record(name, cx))
    summary = CampaignSummary(
        property_name=property_key(config),
        method=config.method,
        seed=config.seed,
        budget=config.budget,
        space=config.space.describe(),
        controller=config.controller_spec,
        mutant=config.mutant,
        params=config.space.base.to_dict(),
        hypotheses_violated=tuple(h.name for h in config.space.base.hypotheses_violated()),
        simulations=outcome.simulations,
        best_margin=finite(outcome.best_margin),
        best_x=tuple(outcome.best_x.tolist()) if outcome.best_x is not None else None,
        first_counterexample_at=outcome.first_counterexample_at,
        found_by=outcome.found_by,
        counterexamples=tuple(files),
        findings=tuple(findings),
        violations=outcome.violations,
        numerical_faults=outcome.numerical_faults,
        search_seconds=search_seconds,
        simulations_per_second=(
            (outcome.simulations - already) / search_seconds if search_seconds else None
        ),
        total_seconds=time.perf_counter() - start,
        executor=pool.choice.describe(),
        tasks=runner.tasks_run,
        resumed_at=already if resuming else None,
        time_budget=config.time_budget,
        retried=runner.tasks_retried,
        stopped=outcome.stopped,
    )
    write_json(out / "summary.json", summary.to_dict())
    atomic_write_text(out / "summary.md", summary_markdown(summary, out))
    return summary
