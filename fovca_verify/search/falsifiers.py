"""Falsifiers: search the unit cube of a space for the point of lowest margin.

All are driven by the margin and counted in simulations:

* ``random`` — the baseline: point ``k`` is drawn from ``rng_for(seed, k)``.
* ``cem`` — the cross-entropy method: a Gaussian over the cube, refitted each generation to
  its best tenth; the standard normals of simulation ``k`` come from ``rng_for(seed, k)``.
* ``de`` — scipy's differential evolution, vectorised over each generation (deterministic
  for a seed; its draws are scipy's own).
* ``hypothesis`` — hypothesis strategies over the cube with ``target()`` steering toward low
  margins and shrinking of the first failure (deterministic for a seed).

Every falsifier stops at its budget; with ``stop_at_first`` at its first counterexample.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..geometry import Array
from ..scenarios import rng_for
from .evaluate import BIG, Evaluator


@dataclass
class SearchOutcome:
    """What a search found: its best point, and every counterexample (up to a cap)."""

    method: str
    seed: int
    simulations: int = 0
    best_margin: float = np.inf
    best_x: Array | None = None
    best_index: int | None = None
    first_counterexample_at: int | None = None
    counterexamples: list[tuple[int, Array, float]] = field(default_factory=list)
    history: list[tuple[int, float]] = field(default_factory=list)
    elapsed: float = 0.0

    def record(self, evaluator: Evaluator, x: Array, margins: Array, cap: int = 5) -> None:
        """Fold a batch whose first index is ``self.simulations`` (before this batch)."""
        start = self.simulations
        self.simulations += len(x)
        k = int(np.argmin(margins))
        if margins[k] < self.best_margin:
            self.best_margin, self.best_x, self.best_index = (
                float(margins[k]),
                x[k].copy(),
                start + k,
            )
        for offset in np.flatnonzero(margins < -evaluator.tolerance):
            if self.first_counterexample_at is None:
                self.first_counterexample_at = start + int(offset)
            if len(self.counterexamples) < cap:
                self.counterexamples.append(
                    (start + int(offset), x[offset].copy(), float(margins[offset]))
                )
        self.history.append((self.simulations, self.best_margin))

    @property
    def found(self) -> bool:
        return self.first_counterexample_at is not None


Progress = Callable[[SearchOutcome, int], None]


def _noop(outcome: SearchOutcome, budget: int) -> None:
    pass


def random_search(
    evaluator: Evaluator,
    budget: int,
    seed: int,
    batch: int = 256,
    stop_at_first: bool = False,
    progress: Progress = _noop,
) -> SearchOutcome:
    out = SearchOutcome("random", seed)
    while out.simulations < budget and not (stop_at_first and out.found):
        indices = range(out.simulations, min(budget, out.simulations + batch))
        x = np.array([rng_for(seed, k).random(evaluator.dim) for k in indices])
        out.record(evaluator, x, evaluator(x))
        progress(out, budget)
    return out


def cross_entropy(
    evaluator: Evaluator,
    budget: int,
    seed: int,
    batch: int = 200,
    stop_at_first: bool = False,
    progress: Progress = _noop,
    elite_fraction: float = 0.1,
    smoothing: float = 0.7,
    min_sigma: float = 0.02,
) -> SearchOutcome:
    """The cross-entropy method on the unit cube (points clipped to it)."""
    out = SearchOutcome("cem", seed)
    batch = min(batch, max(20, budget // 10))  # at least ten generations, even on small budgets
    mean = np.full(evaluator.dim, 0.5)
    sigma = np.full(evaluator.dim, 0.35)
    while out.simulations < budget and not (stop_at_first and out.found):
        indices = range(out.simulations, min(budget, out.simulations + batch))
        z = np.array([rng_for(seed, k).standard_normal(evaluator.dim) for k in indices])
        x = np.clip(mean + sigma * z, 0.0, 1.0)
        margins = evaluator(x)
        out.record(evaluator, x, margins)
        elite = x[
            np.argsort(np.minimum(margins, BIG), kind="stable")[
                : max(2, int(len(x) * elite_fraction))
            ]
        ]
        mean = smoothing * elite.mean(axis=0) + (1 - smoothing) * mean
        sigma = np.maximum(smoothing * elite.std(axis=0) + (1 - smoothing) * sigma, min_sigma)
        progress(out, budget)
    return out


class _BudgetSpentError(Exception):
    pass


def differential_evolution(
    evaluator: Evaluator,
    budget: int,
    seed: int,
    batch: int = 0,
    stop_at_first: bool = False,
    progress: Progress = _noop,
) -> SearchOutcome:
    """scipy's differential evolution, one vectorised call per generation."""
    from scipy.optimize import differential_evolution as scipy_de

    out = SearchOutcome("de", seed)
    popsize = max(5, batch // max(evaluator.dim, 1)) if batch else 15

    def objective(xt: Array) -> Array:
        x = np.atleast_2d(xt.T)
        if out.simulations >= budget or (stop_at_first and out.found):
            raise _BudgetSpentError
        x = x[: budget - out.simulations]
        margins = evaluator(x)
        out.record(evaluator, x, margins)
        progress(out, budget)
        full = np.full(xt.shape[1] if xt.ndim == 2 else 1, BIG)
        full[: len(margins)] = np.minimum(margins, BIG)
        return full

    with contextlib.suppress(_BudgetSpentError):
        scipy_de(
            objective,
            [(0.0, 1.0)] * evaluator.dim,
            seed=seed,
            popsize=popsize,
            maxiter=budget,
            tol=0.0,
            atol=0.0,
            polish=False,
            vectorized=True,
            updating="deferred",
            init="latinhypercube",
        )
    return out


def hypothesis_search(
    evaluator: Evaluator,
    budget: int,
    seed: int,
    batch: int = 1,
    stop_at_first: bool = False,
    progress: Progress = _noop,
) -> SearchOutcome:
    """hypothesis over the cube: ``target(-margin)`` steers, the first failure is shrunk."""
    from hypothesis import HealthCheck, Phase, given, settings, target
    from hypothesis import seed as hypothesis_seed
    from hypothesis import strategies as st

    out = SearchOutcome("hypothesis", seed)
    unit = st.floats(0.0, 1.0, allow_nan=False)
    failures: list[tuple[Array, float]] = []

    @settings(
        max_examples=budget,
        database=None,
        deadline=None,
        derandomize=False,
        phases=[Phase.generate, Phase.target, Phase.shrink],
        suppress_health_check=list(HealthCheck),
        report_multiple_bugs=False,
    )
    @hypothesis_seed(seed)
    @given(st.lists(unit, min_size=evaluator.dim, max_size=evaluator.dim))
    def check(point: list[float]) -> None:
        x = np.array([point])
        margin = float(evaluator(x)[0])
        if not failures:  # shrinking calls are not part of the search proper
            out.record(evaluator, x, np.array([margin]))
            progress(out, budget)
        target(-min(margin, BIG), label="margin")
        if evaluator.violated(margin):
            failures.append((x[0], margin))
            raise AssertionError(f"margin {margin}")

    with contextlib.suppress(AssertionError):
        check()
    if failures:  # hypothesis replays the shrunk example last
        x, margin = failures[-1]
        out.best_x, out.best_margin = x, margin
        out.counterexamples[0:0] = [(out.first_counterexample_at or 0, x, margin)]
        out.simulations = evaluator.simulations
    return out


FALSIFIERS: dict[str, Callable[..., SearchOutcome]] = {
    "cem": cross_entropy,
    "hypothesis": hypothesis_search,
    "de": differential_evolution,
    "random": random_search,
}
DEFAULT_FALSIFIER = "cem"


def run_falsifier(
    method: str,
    evaluator: Evaluator,
    budget: int,
    seed: int,
    stop_at_first: bool = False,
    progress: Progress = _noop,
) -> SearchOutcome:
    """Run a falsifier by name, timing it."""
    if method not in FALSIFIERS:
        raise ValueError(f"--method {method!r}: choose from {', '.join(FALSIFIERS)}")
    start = time.perf_counter()
    outcome = FALSIFIERS[method](
        evaluator, budget, seed, stop_at_first=stop_at_first, progress=progress
    )
    outcome.elapsed = time.perf_counter() - start
    return outcome
