"""Falsifiers: search the unit cube of a space for the point of lowest margin.

All are driven by the margin and counted in simulations:

* ``random`` — the baseline: point ``k`` is drawn from ``rng_for(seed, k)``.
* ``cem`` — the cross-entropy method: a Gaussian over the cube, refitted each generation to
  its best tenth; the standard normals of simulation ``k`` come from ``rng_for(seed, k)``.
* ``de`` — scipy's differential evolution, vectorised over each generation (deterministic
  for a seed; its draws are scipy's own).
* ``hypothesis`` — hypothesis's generation with ``target()`` steering toward low margins; each
  task of :data:`~fovca_verify.search.tasks.TASK_SIZE` simulations is a hypothesis run of its
  own (see :mod:`~fovca_verify.search.hypothesis_run` for why), seeded from ``(seed, k)``.

Each is a :class:`~fovca_verify.search.protocol.Falsifier`, registered in the order listed at
the end of this module: a new falsifier is a class here and a line in that list. Every falsifier
stops at its budget; with ``stop_at_first`` at its first counterexample.
Findings are shrunk afterwards by :mod:`~fovca_verify.search.shrink`, whatever the falsifier.

On a :class:`~fovca_verify.search.tasks.TaskRunner` with a pool of workers: ``random`` and
``hypothesis`` hand out tasks whose points the workers make; ``cem`` keeps its Gaussian in the
driver and splits each generation into one task per worker (ask, then tell); ``de`` farms out
each generation's points, chosen by scipy in the driver.
Results are folded in simulation-index order, so the outcome does not depend on the pool.
``random``, ``hypothesis`` and ``cem`` are resumable: they call ``checkpoint(outcome, state)``
after each fold and continue from ``resume=(outcome, state)``; ``de`` keeps its state inside
scipy, so a resumed campaign runs it again from the start (same result).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np

from ..libraries import LibraryFailure, calling, own_callback
from ..model.geometry import Array
from ..model.scenarios import rng_for
from .evaluate import BIG, Evaluator, ranked
from .hypothesis_run import HYPOTHESIS_RUN
from .outcome import SearchOutcome
from .protocol import FALSIFIERS, SearchContext, register, run_falsifier
from .tasks import (
    TASK_SIZE,
    UNIFORM,
    Given,
    PointSource,
    Task,
    TaskRunner,
    margins_of,
    split,
)


@dataclass(frozen=True)
class IndependentTasks:
    """A search cut into tasks ``[k, k + batch)`` whose points the workers make with ``draw``;
    folded in order and checkpointed after each task."""

    name: str
    draw: PointSource
    batch: int = TASK_SIZE
    resumable: bool = True

    def run(self, evaluator: Evaluator, context: SearchContext) -> SearchOutcome:
        runner = context.task_runner(evaluator)
        out = context.resume[0] if context.resume else SearchOutcome(self.name, context.seed)
        batch, budget, seed = context.batch or self.batch, context.budget, context.seed
        starts = range(out.simulations, budget, batch)
        tasks = (Task(k, min(budget, k + batch), seed, self.draw) for k in starts)
        if context.stop_at_first and out.found:
            return out
        for result in runner.run(tasks):
            evaluator.simulations += len(result.x)
            out.record(evaluator, result.x, result.margins)
            context.checkpoint(out, {})
            context.progress(out, budget)
            if context.stop_at_first and out.found:
                break
        return out


@dataclass(frozen=True, eq=False)
class Normal:
    """Point ``k`` is ``clip(mean + sigma * z)``, ``z`` the standard normals of
    ``rng_for(seed, k)`` (a cross-entropy generation)."""

    mean: Array
    sigma: Array

    def evaluate(self, evaluator: Evaluator, task: Task) -> tuple[Array, Array]:
        dim = evaluator.space.dim
        indices = range(task.start, task.stop)
        z = np.array([rng_for(task.seed, k).standard_normal(dim) for k in indices])
        x = np.clip(self.mean + self.sigma * z.reshape(-1, dim), 0.0, 1.0)
        return x, margins_of(evaluator, x)


@dataclass(frozen=True)
class CrossEntropy:
    """The cross-entropy method on the unit cube (points clipped to it).

    The Gaussian lives in the driver; each generation is split into one task per worker
    (the workers draw the normals of their indices) and told back in index order.
    """

    name: str = "cem"
    batch: int = 200
    elite_fraction: float = 0.1
    smoothing: float = 0.7
    min_sigma: float = 0.02
    resumable: bool = True

    def run(self, evaluator: Evaluator, context: SearchContext) -> SearchOutcome:
        runner, budget, seed = context.task_runner(evaluator), context.budget, context.seed
        # at least ten generations, even on small budgets
        batch = min(context.batch or self.batch, max(20, budget // 10))
        if context.resume:
            out, state = context.resume
            mean, sigma = np.array(state["mean"]), np.array(state["sigma"])
        else:
            out = SearchOutcome(self.name, seed)
            mean = np.full(evaluator.dim, 0.5)
            sigma = np.full(evaluator.dim, 0.35)
        while not context.done(out):
            parts = split(out.simulations, min(budget, out.simulations + batch), runner.workers)
            tasks = [Task(a, b, seed, Normal(mean, sigma)) for a, b in parts]
            results = list(runner.run(tasks))
            x = np.concatenate([r.x for r in results])
            margins = np.concatenate([r.margins for r in results])
            evaluator.simulations += len(x)
            out.record(evaluator, x, margins)
            mean, sigma = self.refit(mean, sigma, x, margins)
            context.checkpoint(out, {"mean": mean.tolist(), "sigma": sigma.tolist()})
            context.progress(out, budget)
        return out

    def refit(self, mean: Array, sigma: Array, x: Array, margins: Array) -> tuple[Array, Array]:
        """The Gaussian refitted to the best ``elite_fraction`` of a generation, smoothed."""
        n_elite = max(2, int(len(x) * self.elite_fraction))
        elite = x[np.argsort(ranked(margins), kind="stable")[:n_elite]]
        keep = 1 - self.smoothing
        mean = self.smoothing * elite.mean(axis=0) + keep * mean
        sigma = np.maximum(self.smoothing * elite.std(axis=0) + keep * sigma, self.min_sigma)
        return mean, sigma


class _BudgetSpentError(Exception):
    pass


def run_points(
    evaluator: Evaluator, runner: TaskRunner, out: SearchOutcome, x: Array, by: str | None = None
) -> Array:
    """Evaluate the driver's points ``x`` as the next simulations, one task per worker; fold.

    Returns their margins."""
    start = out.simulations
    parts = split(start, start + len(x), runner.workers)
    tasks = [Task(a, b, out.seed, Given(x[a - start : b - start])) for a, b in parts]
    margins = np.concatenate([r.margins for r in runner.run(tasks)])
    evaluator.simulations += len(x)
    out.record(evaluator, x, margins, by=by)
    return margins


@dataclass(frozen=True)
class DifferentialEvolution:
    """scipy's differential evolution, one vectorised call per generation.

    scipy chooses each generation's points in the driver; the runner evaluates them.
    ``batch`` (points per generation, 0: scipy's default population) sets the population.
    Not resumable: its state lives inside scipy.
    """

    name: str = "de"
    batch: int = 0
    resumable: bool = False

    def run(self, evaluator: Evaluator, context: SearchContext) -> SearchOutcome:
        from scipy.optimize import differential_evolution as scipy_de

        runner, budget = context.task_runner(evaluator), context.budget
        out = SearchOutcome(self.name, context.seed)
        batch = context.batch or self.batch
        popsize = max(5, batch // max(evaluator.dim, 1)) if batch else 15

        @own_callback  # the simulations' faults are the controller's, not scipy's
        def objective(xt: Array) -> Array:
            x = np.atleast_2d(xt.T)
            if context.done(out):
                raise _BudgetSpentError
            x = x[: budget - out.simulations]
            margins = run_points(evaluator, runner, out, x)
            context.progress(out, budget)
            full = np.full(xt.shape[1] if xt.ndim == 2 else 1, BIG)
            full[: len(margins)] = ranked(margins)
            return full

        try:
            with calling("scipy", "differential_evolution"), contextlib.suppress(_BudgetSpentError):
                scipy_de(
                    objective,
                    [(0.0, 1.0)] * evaluator.dim,
                    seed=context.seed,
                    popsize=popsize,
                    maxiter=budget,
                    tol=0.0,
                    atol=0.0,
                    polish=False,
                    vectorized=True,
                    updating="deferred",
                    init="latinhypercube",
                )
        except LibraryFailure as failure:  # what was found stands; the rest is inconclusive
            out.stopped = failure.line
        return out


for _falsifier in (
    CrossEntropy(),
    # hypothesis's generation and target(-margin): task [k, k + batch) is one hypothesis run
    # seeded from (seed, k) (see hypothesis_run)
    IndependentTasks("hypothesis", HYPOTHESIS_RUN),
    DifferentialEvolution(),
    IndependentTasks("random", UNIFORM),  # uniform points, point i from rng_for(seed, i)
):
    register(_falsifier)

DEFAULT_FALSIFIER = "auto"
"""The default falsifier: the portfolio of :mod:`~fovca_verify.search.portfolio`."""

__all__ = [
    "DEFAULT_FALSIFIER",
    "FALSIFIERS",
    "CrossEntropy",
    "DifferentialEvolution",
    "IndependentTasks",
    "Normal",
    "SearchOutcome",
    "run_falsifier",
    "run_points",
]
