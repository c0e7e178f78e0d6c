"""Falsifiers: search the unit cube of a space for the point of lowest margin.

All are driven by the margin and counted in simulations:

* ``random`` — the baseline: point ``k`` is drawn from ``rng_for(seed, k)``.
* ``cem`` — the cross-entropy method: a Gaussian over the cube, refitted each generation to
  its best tenth; the standard normals of simulation ``k`` come from ``rng_for(seed, k)``.
* ``de`` — scipy's differential evolution, vectorised over each generation (deterministic
  for a seed; its draws are scipy's own).
* ``hypothesis`` — hypothesis's generation with ``target()`` steering toward low margins; each
  task of :data:`~fovca_verify.campaigns.runner.TASK_SIZE` simulations is a hypothesis run of its
  own (see :mod:`~fovca_verify.search.hypothesis_run` for why), seeded from ``(seed, k)``.

Every falsifier stops at its budget; with ``stop_at_first`` at its first counterexample.
Findings are shrunk afterwards by :mod:`~fovca_verify.search.shrink`, whatever the falsifier.

On a :class:`~fovca_verify.campaigns.runner.Runner` with a pool of workers: ``random`` and
``hypothesis`` hand out tasks whose points the workers make; ``cem`` keeps its Gaussian in the
driver and splits each generation into one task per worker (ask, then tell); ``de`` farms out
each generation's points, chosen by scipy in the driver.
Results are folded in simulation-index order, so the outcome does not depend on the pool.
``random``, ``hypothesis`` and ``cem`` call ``checkpoint(outcome, state)`` after each fold and
continue from ``resume=(outcome, state)``; ``de`` keeps its state inside scipy, so a resumed
campaign runs it again from the start (same result).
"""

from __future__ import annotations

import contextlib
import functools
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..campaigns.runner import TASK_SIZE, EvalSpec, Runner, Task, split
from ..geometry import Array
from .evaluate import BIG, Evaluator, ranked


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
    violations: int = 0
    """Simulations whose margin broke the property (all of them, beyond the cap)."""
    numerical_faults: int = 0
    """Of those, the simulations that went non-finite (margin NaN)."""

    def record(self, evaluator: Evaluator, x: Array, margins: Array, cap: int = 5) -> None:
        """Fold a batch whose first index is ``self.simulations`` (before this batch)."""
        start = self.simulations
        self.simulations += len(x)
        order = ranked(margins)  # a NaN margin (numerical fault) ranks below every other
        k = int(np.argmin(order))
        if order[k] < ranked(np.array([self.best_margin]))[0]:
            self.best_margin, self.best_x, self.best_index = (
                float(margins[k]),
                x[k].copy(),
                start + k,
            )
        violated = np.flatnonzero(evaluator.violated_mask(margins))
        self.violations += len(violated)
        self.numerical_faults += int(np.count_nonzero(np.isnan(margins)))
        for offset in violated:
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

    def to_dict(self) -> dict[str, Any]:
        """Everything needed to continue the fold (a checkpoint; floats round-trip exactly)."""
        return {
            "method": self.method,
            "seed": self.seed,
            "simulations": self.simulations,
            "best_margin": self.best_margin,
            "best_x": None if self.best_x is None else self.best_x.tolist(),
            "best_index": self.best_index,
            "first_counterexample_at": self.first_counterexample_at,
            "counterexamples": [[i, x.tolist(), m] for i, x, m in self.counterexamples],
            "history": [list(h) for h in self.history],
            "violations": self.violations,
            "numerical_faults": self.numerical_faults,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SearchOutcome:
        best_x = data["best_x"]
        return cls(
            method=data["method"],
            seed=data["seed"],
            simulations=data["simulations"],
            best_margin=float(data["best_margin"]),
            best_x=None if best_x is None else np.array(best_x, dtype=np.float64),
            best_index=data["best_index"],
            first_counterexample_at=data["first_counterexample_at"],
            counterexamples=[
                (int(i), np.array(x, dtype=np.float64), float(m))
                for i, x, m in data["counterexamples"]
            ],
            history=[(int(n), float(m)) for n, m in data["history"]],
            violations=data["violations"],
            numerical_faults=data.get("numerical_faults", 0),
        )


Progress = Callable[[SearchOutcome, int], None]
Checkpoint = Callable[[SearchOutcome, dict[str, Any]], None]
"""Called after each fold with the outcome and the falsifier state to resume from."""
Resume = tuple[SearchOutcome, dict[str, Any]]


def _noop(outcome: SearchOutcome, budget: int) -> None:
    pass


def _no_checkpoint(outcome: SearchOutcome, state: dict[str, Any]) -> None:
    pass


def default_runner(evaluator: Evaluator) -> Runner:
    """A serial runner on the evaluator's space, controller and property."""
    return Runner(EvalSpec(evaluator.space, evaluator.controller, evaluator.property))


def _independent_tasks(
    method: str,
    evaluator: Evaluator,
    budget: int,
    seed: int,
    batch: int = TASK_SIZE,
    stop_at_first: bool = False,
    progress: Progress = _noop,
    runner: Runner | None = None,
    checkpoint: Checkpoint = _no_checkpoint,
    resume: Resume | None = None,
) -> SearchOutcome:
    """A search cut into tasks ``[k, k + batch)`` whose points the workers make (``method``
    names the task's ``draw``); folded in order and checkpointed after each task."""
    runner = runner or default_runner(evaluator)
    out = resume[0] if resume else SearchOutcome(method, seed)
    draw = "uniform" if method == "random" else method
    starts = range(out.simulations, budget, batch)
    tasks = (Task(k, min(budget, k + batch), seed, draw) for k in starts)
    if stop_at_first and out.found:
        return out
    for result in runner.run(tasks):
        evaluator.simulations += len(result.x)
        out.record(evaluator, result.x, result.margins)
        checkpoint(out, {})
        progress(out, budget)
        if stop_at_first and out.found:
            break
    return out


random_search = functools.partial(_independent_tasks, "random")
"""Uniform points, task ``[k, k + batch)`` drawn by the worker from ``rng_for(seed, i)``."""
hypothesis_search = functools.partial(_independent_tasks, "hypothesis")
"""hypothesis's generation and ``target(-margin)``: task ``[k, k + batch)`` is one hypothesis
run seeded from ``(seed, k)`` (:mod:`~fovca_verify.search.hypothesis_run`)."""


def cross_entropy(
    evaluator: Evaluator,
    budget: int,
    seed: int,
    batch: int = 200,
    stop_at_first: bool = False,
    progress: Progress = _noop,
    runner: Runner | None = None,
    checkpoint: Checkpoint = _no_checkpoint,
    resume: Resume | None = None,
    elite_fraction: float = 0.1,
    smoothing: float = 0.7,
    min_sigma: float = 0.02,
) -> SearchOutcome:
    """The cross-entropy method on the unit cube (points clipped to it).

    The Gaussian lives in the driver; each generation is split into one task per worker
    (the workers draw the normals of their indices) and told back in index order.
    """
    runner = runner or default_runner(evaluator)
    batch = min(batch, max(20, budget // 10))  # at least ten generations, even on small budgets
    if resume:
        out, state = resume[0], resume[1]
        mean, sigma = np.array(state["mean"]), np.array(state["sigma"])
    else:
        out = SearchOutcome("cem", seed)
        mean = np.full(evaluator.dim, 0.5)
        sigma = np.full(evaluator.dim, 0.35)
    while out.simulations < budget and not (stop_at_first and out.found):
        parts = split(out.simulations, min(budget, out.simulations + batch), runner.workers)
        tasks = [Task(a, b, seed, "normal", mean, sigma) for a, b in parts]
        results = list(runner.run(tasks))
        x = np.concatenate([r.x for r in results])
        margins = np.concatenate([r.margins for r in results])
        evaluator.simulations += len(x)
        out.record(evaluator, x, margins)
        elite = x[
            np.argsort(ranked(margins), kind="stable")[: max(2, int(len(x) * elite_fraction))]
        ]
        mean = smoothing * elite.mean(axis=0) + (1 - smoothing) * mean
        sigma = np.maximum(smoothing * elite.std(axis=0) + (1 - smoothing) * sigma, min_sigma)
        checkpoint(out, {"mean": mean.tolist(), "sigma": sigma.tolist()})
        progress(out, budget)
    return out


def _run_points(evaluator: Evaluator, runner: Runner, out: SearchOutcome, x: Array) -> Array:
    """Evaluate the driver's points ``x`` as the next simulations, one task per worker; fold."""
    start = out.simulations
    parts = split(start, start + len(x), runner.workers)
    tasks = [Task(a, b, out.seed, "given", points=x[a - start : b - start]) for a, b in parts]
    margins = np.concatenate([r.margins for r in runner.run(tasks)])
    evaluator.simulations += len(x)
    out.record(evaluator, x, margins)
    return margins


class _BudgetSpentError(Exception):
    pass


def differential_evolution(
    evaluator: Evaluator,
    budget: int,
    seed: int,
    batch: int = 0,
    stop_at_first: bool = False,
    progress: Progress = _noop,
    runner: Runner | None = None,
) -> SearchOutcome:
    """scipy's differential evolution, one vectorised call per generation.

    scipy chooses each generation's points in the driver; the runner evaluates them.
    """
    from scipy.optimize import differential_evolution as scipy_de

    runner = runner or default_runner(evaluator)
    out = SearchOutcome("de", seed)
    popsize = max(5, batch // max(evaluator.dim, 1)) if batch else 15

    def objective(xt: Array) -> Array:
        x = np.atleast_2d(xt.T)
        if out.simulations >= budget or (stop_at_first and out.found):
            raise _BudgetSpentError
        x = x[: budget - out.simulations]
        margins = _run_points(evaluator, runner, out, x)
        progress(out, budget)
        full = np.full(xt.shape[1] if xt.ndim == 2 else 1, BIG)
        full[: len(margins)] = ranked(margins)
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


FALSIFIERS: dict[str, Callable[..., SearchOutcome]] = {
    "cem": cross_entropy,
    "hypothesis": hypothesis_search,
    "de": differential_evolution,
    "random": random_search,
}
DEFAULT_FALSIFIER = "cem"
RESUMABLE = ("cem", "hypothesis", "random")
"""Falsifiers that checkpoint their state (the others run again from the start on resume)."""


def run_falsifier(
    method: str,
    evaluator: Evaluator,
    budget: int,
    seed: int,
    stop_at_first: bool = False,
    progress: Progress = _noop,
    runner: Runner | None = None,
    checkpoint: Checkpoint = _no_checkpoint,
    resume: Resume | None = None,
) -> SearchOutcome:
    """Run a falsifier by name, timing it (``runner``: how tasks run; see the module doc)."""
    if method not in FALSIFIERS:
        raise ValueError(f"--method {method!r}: choose from {', '.join(FALSIFIERS)}")
    extra: dict[str, Any] = {"runner": runner}
    if method in RESUMABLE:
        extra |= {"checkpoint": checkpoint, "resume": resume}
    start = time.perf_counter()
    outcome = FALSIFIERS[method](
        evaluator, budget, seed, stop_at_first=stop_at_first, progress=progress, **extra
    )
    outcome.elapsed = time.perf_counter() - start
    return outcome
