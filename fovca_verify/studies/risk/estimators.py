"""Estimators of ``P(event)`` per encounter: crude Monte Carlo and OpenTURNS' rare-event ones.

* ``crude`` — ``n`` pure draws ``(seed, k)`` of the encounter model (:class:`ModelDraw`) run
  as campaign tasks on any executor, folded in index order: the same result on one process,
  a pool or a Dask cluster. ``k`` failures: ``p = k/n``, ``cv = sqrt((1-p)/(n p))``, the
  exact Clopper–Pearson 95% interval; no failure: the one-sided 95% bound ``3/n`` (the rule
  of three, ``(1 - p)^n = 0.05``).
* ``subset`` — subset simulation (``ot.SubsetSampling``, conditional probability 0.1 per
  level): ``budget / LEVELS`` simulations per level, so at most :data:`LEVELS` levels fit.
* ``nais`` — non-parametric adaptive importance sampling (``ot.NAIS``, quantile 0.1).
* ``ce-is`` — cross-entropy importance sampling in the standard space
  (``ot.StandardSpaceCrossEntropyImportanceSampling``, quantile 0.1).
* ``form`` — FORM (``ot.FORM`` with Cobyla from the origin): ``Phi(-beta)``, an
  approximation with no interval (the margin is not smooth, so FORM is only a guide).

The OpenTURNS estimators draw from ``ot.RandomGenerator.SetSeed(seed)`` and run in this
process (their samples depend on the previous step's: they are not resumable); only crude is
cut into independent tasks.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ...files import JSONObject
from ...libraries import LibraryFailure, calling
from ...search.encounters import EncounterModel, ModelDraw, openturns, to_standard
from ...search.evaluate import ranked
from ...search.tasks import TASK_SIZE, Task, TaskRunner, split
from .events import Event, LimitState, design_point

__all__ = [
    "ESTIMATORS",
    "LEVELS",
    "QUANTILE",
    "Z95",
    "CrudeFold",
    "Estimate",
    "adaptive",
    "clopper_pearson",
    "crude",
    "form",
]

LEVELS = 5
"""Levels (subset) or adaptation steps (nais, ce-is) a budget is planned for: with a
conditional probability of 0.1 per level, probabilities down to about ``1e-5``."""

QUANTILE = 0.1
"""Conditional probability per level / intermediate quantile level."""

Z95 = 1.959963984540054
"""The two-sided 95% normal quantile."""

ESTIMATORS = ("crude", "subset", "nais", "ce-is", "form")


@dataclass(frozen=True)
class Estimate:
    """What an estimator found.

    ``probability`` is None when the estimator did not reach the event within its budget
    (then ``levels`` still shows how far it got); ``upper_bound`` is set by crude Monte Carlo
    when nothing failed.
    """

    estimator: str
    probability: float | None
    cv: float | None
    interval: tuple[float, float] | None
    simulations: int
    design_z: list[float] | None = None
    """The design point in the standard space (None: no failing point simulated)."""
    design_margin: float | None = None
    failures: int | None = None
    upper_bound: float | None = None
    levels: list[tuple[float, float]] = field(default_factory=list)
    """``(x, P(g < x))`` per level (subset) or the thresholds reached per step (``P`` NaN)."""
    note: str = ""

    def to_dict(self) -> JSONObject:
        data = asdict(self)
        data["levels"] = [[x, None if math.isnan(p) else p] for x, p in self.levels]
        data["interval"] = list(self.interval) if self.interval else None
        return data


def clopper_pearson(failures: int, n: int) -> tuple[float, float]:
    """The exact two-sided 95% interval of a binomial proportion."""
    from scipy.stats import beta

    low = 0.0 if failures == 0 else float(beta.ppf(0.025, failures, n - failures + 1))
    high = 1.0 if failures == n else float(beta.ppf(0.975, failures + 1, n - failures))
    return low, high


@dataclass
class CrudeFold:
    """Crude Monte Carlo folded in index order up to ``folded``: what a checkpoint keeps.

    ``margins[:folded]`` are the event margins of draws ``0 .. folded - 1`` (for the count
    and the risk curve); ``best`` is ``(|z|, z, g)`` of the most probable failure so far
    (the one nearest the standard space's origin; the first of a tie). Floats round-trip
    exactly through :meth:`state`, so a resumed fold ends as an uninterrupted one.
    """

    margins: np.ndarray
    folded: int = 0
    best: tuple[float, list[float], float] | None = None

    @classmethod
    def empty(cls, budget: int) -> CrudeFold:
        return cls(np.empty(budget))

    def add(self, model: EncounterModel, event: Event, start: int, x: np.ndarray,
            margins: np.ndarray) -> None:  # fmt: skip
        """Fold one task's result, whose first index must be ``folded``."""
        if start != self.folded:
            raise ValueError(f"crude fold: task at {start}, expected {self.folded}")
        g = ranked(margins)
        self.margins[start : start + len(g)] = g
        self.folded += len(g)
        failing = np.flatnonzero(g < event.threshold)
        if len(failing):
            z = to_standard(model, x[failing])
            norms = np.linalg.norm(z, axis=1)
            k = int(np.argmin(norms))
            if self.best is None or norms[k] < self.best[0]:
                self.best = (float(norms[k]), z[k].tolist(), float(g[failing[k]]))

    def state(self) -> JSONObject:
        """The JSON part of the fold (the margins are kept beside it, in binary)."""
        return {"folded": self.folded, "best": None if self.best is None else list(self.best)}

    @classmethod
    def from_state(cls, state: JSONObject, margins: np.ndarray, budget: int) -> CrudeFold:
        """The fold of :meth:`state` over the first ``state["folded"]`` of ``margins``."""
        folded = int(state["folded"])
        if not 0 <= folded <= min(budget, len(margins)):
            raise ValueError(f"{folded} draws folded, {len(margins)} margins kept, budget {budget}")
        fold = cls(np.empty(budget), folded)
        fold.margins[:folded] = margins[:folded]
        best = state.get("best")
        if best is not None:
            norm, z, g = best
            fold.best = (float(norm), [float(v) for v in z], float(g))
        return fold


def crude(
    model: EncounterModel,
    event: Event,
    runner: TaskRunner,
    budget: int,
    seed: int,
    fold: CrudeFold | None = None,
    on_fold: Callable[[CrudeFold], None] | None = None,
) -> tuple[Estimate, np.ndarray]:
    """Crude Monte Carlo over ``budget`` pure draws; also returns every margin (for curves).

    Parameters
    ----------
    model, event : EncounterModel, Event
        What is sampled and what counts as a failure.
    runner : TaskRunner
        Runs the tasks (in this process, on a pool or on Dask); results come in index order.
    budget, seed : int
        Simulations, and the seed of the draws ``rng_for(seed, k)``, ``k < budget``.
    fold : CrudeFold, optional
        A fold to continue (a resumed run): only the tasks after its ``folded`` draws run.
    on_fold : callable, optional
        Called with the fold after each task is folded (where a checkpoint is written).
    """
    draw = ModelDraw(model)
    fold = fold or CrudeFold.empty(budget)
    tasks = [Task(a, b, seed, draw) for a, b in split(0, budget, max(1, budget // TASK_SIZE))]
    todo = [t for t in tasks if t.start >= fold.folded]
    if todo and todo[0].start != fold.folded:
        raise ValueError(f"crude fold: {fold.folded} draws folded, not a task boundary")
    for result in runner.run(todo):
        fold.add(model, event, result.start, result.x, result.margins)
        if on_fold is not None:
            on_fold(fold)
    margins = fold.margins
    failures = int(np.sum(margins < event.threshold))
    p = failures / budget
    best = fold.best
    estimate = Estimate(
        "crude",
        probability=p,
        cv=math.sqrt((1 - p) / (budget * p)) if failures else None,
        interval=clopper_pearson(failures, budget),
        simulations=budget,
        design_z=best[1] if best is not None else None,
        design_margin=best[2] if best is not None else None,
        failures=failures,
        upper_bound=None if failures else 3.0 / budget,
        note="exact Clopper-Pearson 95% interval"
        + ("" if failures else "; no failure: one-sided 95% bound 3/n"),
    )
    return estimate, margins


def _sampling_estimate(name: str, result: Any, g: LimitState) -> Estimate:
    p = float(result.getProbabilityEstimate())
    sd = math.sqrt(max(float(result.getVarianceEstimate()), 0.0))
    z, values = g.points()
    k = design_point(z, values, g.event.threshold)
    return Estimate(
        name,
        probability=p,
        cv=sd / p if p > 0 else None,
        interval=(max(0.0, p - Z95 * sd), p + Z95 * sd),
        simulations=g.simulations,
        design_z=z[k].tolist() if k is not None else None,
        design_margin=float(values[k]) if k is not None else None,
        note="95% interval: p +- 1.96 sd (OpenTURNS' variance estimate)",
    )


def adaptive(name: str, g: LimitState, budget: int, seed: int) -> Estimate:
    """``subset``, ``nais`` or ``ce-is`` on ``g`` with at most ``budget`` simulations.

    OpenTURNS stops a run that the budget's callback ends, or that falls below the smallest
    probability, by raising; that and every other failure of OpenTURNS is "no estimate" with
    the library's own line, never a traceback.
    """
    ot = openturns()
    per_step = max(budget // LEVELS, 10)

    def out_of_budget() -> int:  # the next step would overspend
        return int(g.simulations + per_step > budget)

    try:
        with calling("openturns", f"{name} set-up"):
            ot.RandomGenerator.SetSeed(int(seed))
            algorithm = _algorithm(ot, name, g.ot_event())
            algorithm.setMaximumOuterSampling(per_step)
            algorithm.setBlockSize(1)  # one call of g per step: the whole step in one batch
            algorithm.setStopCallback(out_of_budget)
            if name == "subset":
                algorithm.setConditionalProbability(QUANTILE)
                algorithm.setMinimumProbability(QUANTILE**LEVELS)
    except LibraryFailure as failure:
        return Estimate(name, None, None, None, g.simulations, note=failure.line)
    try:
        with calling("openturns", f"{type(algorithm).__name__}.run"):
            algorithm.run()
            estimate = _sampling_estimate(name, algorithm.getResult(), g)
    except LibraryFailure as failure:  # stopped by the budget, or any failure of OpenTURNS
        g.reraise()
        levels = _levels(name, algorithm)
        reached = f"{levels[-1][0]:.4g}" if levels else "none"
        return Estimate(
            name, None, None, None, g.simulations, levels=levels,
            note=f"event not reached within the budget (lowest level {reached}; "
            f"{failure.line})",
        )  # fmt: skip
    return Estimate(**{**asdict(estimate), "levels": _levels(name, algorithm)})


def _algorithm(ot: Any, name: str, event: Any) -> Any:
    """The OpenTURNS algorithm of estimator ``name`` on ``event``."""
    if name == "subset":
        return ot.SubsetSampling(event)
    if name == "nais":
        return ot.NAIS(event, QUANTILE)
    return ot.StandardSpaceCrossEntropyImportanceSampling(event, QUANTILE)


def _levels(name: str, algorithm: Any) -> list[tuple[float, float]]:
    """``(threshold, P(g < threshold))`` per step; ``P`` is known per level for subset only
    (none when OpenTURNS cannot say: a run that failed before its first step)."""
    try:
        with calling("openturns", "getThresholdPerStep"):
            return _levels_of(name, algorithm)
    except LibraryFailure:
        return []


def _levels_of(name: str, algorithm: Any) -> list[tuple[float, float]]:
    thresholds = [float(x) for x in algorithm.getThresholdPerStep()]
    ps = [float(p) for p in algorithm.getProbabilityEstimatePerStep()] if name == "subset" else []
    return [(x, ps[i] if i < len(ps) else math.nan) for i, x in enumerate(thresholds)]


def form(g: LimitState, budget: int, seed: int) -> Estimate:
    """FORM from the origin of the standard space, Cobyla with at most ``budget`` calls.

    When OpenTURNS fails (OpenTURNS 1.28 raises "No feasible point found during optimization"
    where 1.27 returned a point off the limit state), "no estimate" with its line.
    """
    ot = openturns()
    try:
        with calling("openturns", "FORM.run"):
            ot.RandomGenerator.SetSeed(int(seed))
            solver = ot.Cobyla()
            solver.setMaximumCallsNumber(budget)
            solver.setStartingPoint(ot.Point(g.model.space.dim, 0.0))  # the origin
            algorithm = ot.FORM(solver, g.ot_event())
            algorithm.run()
            result = algorithm.getResult()
            u = np.asarray(result.getStandardSpaceDesignPoint(), dtype=np.float64)
            probability = float(result.getEventProbability())
            beta = float(result.getHasoferReliabilityIndex())
    except LibraryFailure as failure:  # e.g. "No feasible point found during optimization"
        g.reraise()
        return Estimate("form", None, None, None, g.simulations,
                        note=f"FORM failed: {failure.line}")  # fmt: skip
    margin = float(g(u[None])[0])
    return Estimate(
        "form",
        probability=probability,
        cv=None,
        interval=None,
        simulations=g.simulations,
        design_z=u.tolist(),
        design_margin=margin,
        note=f"FORM approximation Phi(-beta), beta = {beta:.4g}; "
        "no interval (the margin is not smooth: a guide, not an estimate)",
    )
