"""``fovca risk``: the probability of an event per encounter under an encounter model.

One study: an estimator (:mod:`fovca_verify.studies.risk.estimators`) on the limit state of
:mod:`fovca_verify.studies.risk.events`, the risk curve when the event is a gap
(:mod:`fovca_verify.studies.risk.curve`), the design point written as a replayable
counterexample file, and the risk ratio against comparison controllers run on the same
encounters (the same ``(seed, k)`` draws for crude Monte Carlo: common random numbers; the same
OpenTURNS seed for the others, which share only their first, unadapted sample).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ...errors import InputError, Ref
from ...files import JSONObject
from ...findings.counterexample import Counterexample
from ...findings.fingerprint import fingerprint
from ...model.law import Controller, PaperLaw
from ...model.loading import controller_spec
from ...search.encounters import EncounterModel, to_unit
from ...search.evaluate import scenario_margins
from ...search.tasks import TaskRunner
from ..tables import requirement_words
from . import curve as risk_curve
from .estimators import Estimate, adaptive, crude, form
from .events import Event, LimitState
from .resume import MAIN, RESUMABLE, RiskBook
from .sobol import sobol_lines

__all__ = [
    "COMPARATORS",
    "NO_AVOIDANCE",
    "RiskConfig",
    "RiskResult",
    "RunnerFactory",
    "comparator",
    "counterexample",
    "estimate",
    "fmt_probability",
    "markdown",
    "risk_ratio",
    "with_ratios",
    "write",
]

NO_AVOIDANCE = {"R_a": 0.0, "R_s": 1e-9}
"""The navigation field alone: nothing is sensed beyond a surface gap of 1e-9, so every
weight of eqs. 7-8 is zero and eq. 6 is ``grad V_nav``; run on the same kernel."""

COMPARATORS = ("baseline2d", "none")


@dataclass(frozen=True)
class RiskConfig:
    """One risk study: what is sampled, what fails, how it is estimated."""

    model: EncounterModel
    controller: Controller
    controller_spec: JSONObject
    event: Event
    estimator: str = "subset"
    budget: int = 20_000
    seed: int = 0
    mutant: str | None = None
    label: str = "paper"

    def describe(self) -> JSONObject:
        own = self.event.requirement()
        return {
            "model": self.model.describe(),
            "controller": self.controller_spec,
            "label": self.label,
            "mutant": self.mutant,
            "params": self.model.space.base.to_dict(),
            "event": str(self.event),
            **({} if own is None else {"requirement": own.record()}),  # its text and sha256
            "estimator": self.estimator,
            "budget": self.budget,
            "seed": self.seed,
        }


@dataclass(frozen=True)
class RiskResult:
    """An estimate with its curve and its design point (unit cube) under ``config``."""

    config: RiskConfig
    estimate: Estimate
    curve: risk_curve.RiskCurve | None
    design_x: list[float] | None
    ratios: dict[str, JSONObject] = field(default_factory=dict)
    sobol: JSONObject | None = None
    """Sobol' indices of the minimum gap (:mod:`.risk_sobol`), if asked for."""

    def to_dict(self) -> JSONObject:
        return {
            **self.config.describe(),
            "estimate": self.estimate.to_dict(),
            "resumable": self.config.estimator in RESUMABLE,
            "design_point_x": self.design_x,
            "curve": self.curve.to_dict() if self.curve else None,
            "risk_ratio": self.ratios,
            "sobol": self.sobol,
        }


RunnerFactory = Callable[["RiskConfig"], TaskRunner]
"""Makes the runner of crude Monte Carlo's tasks for a study (its space and controller)."""


def estimate(
    config: RiskConfig,
    runners: RunnerFactory | None = None,
    book: RiskBook | None = None,
    run: str = MAIN,
) -> RiskResult:
    """Run the configured estimator.

    Parameters
    ----------
    config : RiskConfig
        Model, controller, event, estimator, budget and seed.
    runners : callable, optional
        The runner of crude Monte Carlo's tasks for a config (default: in this process); the
        other estimators always run in this process.
    book : RiskBook, optional
        Where crude Monte Carlo checkpoints its fold as ``run`` (and continues it from).
    run : str, optional
        The run's name in ``book`` (:data:`~.risk_resume.MAIN`, or a comparator's name).
    """
    curve: risk_curve.RiskCurve | None = None
    gap_event = config.event.property == "separation"
    if config.estimator == "crude":
        from ...search.evaluate import Evaluator
        from ...search.tasks import InProcessRunner

        tasks = (
            runners(config)
            if runners
            else InProcessRunner(
                Evaluator(config.model.space, config.controller, config.event.property)
            )
        )
        fold = book.fold(run, config.budget) if book is not None else None
        on_fold = book.on_fold(run) if book is not None else None
        found, margins = crude(config.model, config.event, tasks, config.budget, config.seed,
                               fold, on_fold)  # fmt: skip
        if gap_event:
            curve = risk_curve.from_margins(margins, config.event.threshold)
    else:
        g = LimitState(config.model, config.controller, config.event)
        if config.estimator == "form":
            found = form(g, config.budget, config.seed)
        else:
            found = adaptive(config.estimator, g, config.budget, config.seed)
        if gap_event and config.estimator == "subset":
            curve = risk_curve.from_levels(found.levels, config.event.threshold)
    design = None
    if found.design_z is not None:
        design = to_unit(config.model, np.array([found.design_z]))[0].tolist()
    return RiskResult(config, found, curve, design)


def comparator(config: RiskConfig, name: str, law: Controller | None = None) -> RiskConfig:
    """``config`` with another controller on the same encounter model.

    ``name`` is ``baseline2d`` (the 2D baseline of [12]), ``none`` (no avoidance at all:
    :data:`NO_AVOIDANCE`), or a user's controller ``law`` whose import path is ``name``.
    """
    space = config.model.space
    model = config.model
    spec: JSONObject
    if law is not None:
        spec = controller_spec(law, name)
    elif name == "baseline2d":
        law = PaperLaw(kind="baseline2d")
        spec = controller_spec(law)
    elif name == "none":
        law = PaperLaw()
        spec = controller_spec(law)
        base = space.base.replace(**NO_AVOIDANCE)
        model = replace(config.model, space=replace(space, base=base))
    else:
        raise InputError(Ref("comparator"), f" {name!r}: must be one of "
                         f"{', '.join(COMPARATORS)}, or a controller given as law")  # fmt: skip
    return replace(config, model=model, controller=law, controller_spec=spec,
                   mutant=None, label=name)  # fmt: skip


def risk_ratio(system: Estimate, reference: Estimate) -> JSONObject:
    """``P(system) / P(reference)``, or a bound on it when the system saw no failure."""
    p_ref = reference.probability
    ratio: JSONObject = {"reference_probability": p_ref,
                             "reference_upper_bound": reference.upper_bound}  # fmt: skip
    if p_ref is None or p_ref <= 0:
        return {**ratio, "ratio": None, "note": "not estimable: the reference saw no failure"}
    if system.probability:
        return {**ratio, "ratio": system.probability / p_ref, "note": "ratio of estimates"}
    if system.upper_bound is not None:
        return {
            **ratio,
            "ratio": None,
            "ratio_upper_bound": system.upper_bound / p_ref,
            "note": "the system saw no failure: its 95% bound over the reference estimate",
        }
    return {**ratio, "ratio": None, "note": "not estimable: the system's estimate is missing"}


def with_ratios(
    result: RiskResult,
    compare: Mapping[str, Controller | None],
    runners: RunnerFactory | None = None,
    book: RiskBook | None = None,
) -> RiskResult:
    """``result`` with the risk ratio against each comparator run on the same encounters.

    Parameters
    ----------
    result : RiskResult
        The study's own estimate.
    compare : mapping
        Comparator name -> None for ``baseline2d`` and ``none``, or a user's controller
        (the name its import path); see :func:`comparator`.
    runners, book : optional
        As for :func:`estimate`; each comparator is its own run in ``book``.
    """
    ratios = {}
    for name, law in compare.items():
        other = estimate(comparator(result.config, name, law), runners, book, name)
        ratios[name] = {**risk_ratio(result.estimate, other.estimate),
                        "reference": other.estimate.to_dict()}  # fmt: skip
    return replace(result, ratios=ratios)


def counterexample(result: RiskResult) -> Counterexample | None:
    """The design point as a replayable counterexample file.

    None without a failing point, and None when the design point does not violate the
    property itself (an event such as ``min-gap<0.5`` fails above a gap of zero: a file
    would claim a violation its replay does not show; ``risk.json`` still has the point).
    """
    if result.design_x is None:
        return None
    cfg = result.config
    x = np.array(result.design_x)
    scenario = cfg.model.space.decode(x[None]).scenario(0)
    own = cfg.event.requirement()
    if own is not None:  # no worst moment: the file keeps the whole run
        margin = own.scenario_margin(scenario, cfg.controller)
    else:
        margin = scenario_margins(scenario, cfg.controller)[str(cfg.event.property)]
    if not margin.violated:
        return None
    return Counterexample(
        property_name=cfg.event.name if own is not None else str(cfg.event.property),
        margin=margin.value,
        scenario=scenario,
        controller=cfg.controller_spec,
        worst_time=margin.time,
        worst_where=margin.where,
        mutant=cfg.mutant,
        fingerprint=fingerprint(cfg.controller_spec),
        requirement=None if own is None else own.record(),
        search={
            **cfg.model.space.describe(),
            "method": f"risk-{cfg.estimator}",
            "seed": cfg.seed,
            "x": x.tolist(),
            "event": str(cfg.event),
            "encounter_model": cfg.model.name,
            "design_point": "the most probable failing encounter simulated",
        },
    )


def fmt_probability(e: Estimate) -> str:
    """One line: the estimate, its cv and interval, or the bound, and the simulations."""
    if e.probability is None:
        return f"{e.estimator}: no estimate ({e.note}); {e.simulations} simulations"
    if e.upper_bound is not None:
        return (f"{e.estimator}: no failure in {e.simulations} simulations: "
                f"P <= {e.upper_bound:.3g} (95%, one-sided)")  # fmt: skip
    text = f"{e.estimator}: P = {e.probability:.3g}"
    if e.cv is not None:
        text += f", cv {e.cv:.2f}"
    if e.interval is not None:
        text += f", 95% [{e.interval[0]:.3g}, {e.interval[1]:.3g}]"
    return text + f"; {e.simulations} simulations"


def markdown(result: RiskResult) -> str:
    """A short report of one study (risk.md)."""
    cfg = result.config
    own = cfg.event.requirement()
    lines = [
        f"# Risk: P({cfg.event.words()}) per encounter",
        "",
        *(
            []
            if own is None
            else [
                f"- event: the {requirement_words(own.record())} violated "
                "(its margin over the whole run below 0)"
            ]
        ),
        f"- encounter model: `{cfg.model.name}` ({cfg.model.spec.get('source', 'user spec')})",
        f"- controller: `{cfg.label}`" + (f" (mutant `{cfg.mutant}`)" if cfg.mutant else ""),
        f"- {fmt_probability(result.estimate)}",
        f"- seed {cfg.seed}, budget {cfg.budget}; "
        + (
            "resumable: yes (--resume DIR; each draw is a pure function of (seed, index))"
            if cfg.estimator in RESUMABLE
            else "resumable: no (OpenTURNS keeps the estimator's state)"
        ),
    ]
    if result.curve is not None and result.curve.extrapolated is not None:
        lines.append(
            f"- risk curve extrapolated to x = {result.curve.threshold:g}: "
            f"{result.curve.extrapolated:.3g} (an extrapolation, not an estimate)"
        )
    for name, r in result.ratios.items():
        value = r.get("ratio")
        bound = r.get("ratio_upper_bound")
        shown = f"{value:.3g}" if value is not None else (
            f"<= {bound:.3g}" if bound is not None else "n/a")  # fmt: skip
        lines.append(f"- risk ratio against `{name}`: {shown} ({r['note']})")
    if result.sobol is not None:
        lines += sobol_lines(result.sobol)
    return "\n".join(lines) + "\n"


def write(result: RiskResult, out: Path) -> dict[str, str]:
    """risk.json, risk.md, the curve PNG and the design point's counterexample into ``out``."""
    from ...files import atomic_write_text, write_json

    files = {"json": "risk.json", "markdown": "risk.md"}
    cx = counterexample(result)
    if cx is not None:
        cx.save(out / "design-point.json", controller=result.config.controller)
        files["design_point"] = "design-point.json"
    if result.curve is not None and result.curve.points:
        risk_curve.plot(result.curve, out / "risk-curve.png", f"{result.config.label}: "
                        f"{result.config.model.name} model")  # fmt: skip
        files["curve"] = "risk-curve.png"
    write_json(out / "risk.json", {**result.to_dict(), "files": files})
    atomic_write_text(out / "risk.md", markdown(result))
    return files
