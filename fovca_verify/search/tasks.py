"""Tasks: what a search hands out, and what it needs of whoever runs them.

A :class:`Task` is a run of consecutive simulation indices ``[start, stop)`` of a search with
``seed``; its :class:`PointSource` says where its points come from and evaluates them. A source
is a small picklable object owned by the falsifier that made it, so whoever runs a task (this
process, a pool of workers, a Dask cluster) never needs to know which falsifier it serves.

A search runs its tasks on a :class:`TaskRunner`; :class:`InProcessRunner` is the default, and
:class:`~fovca_verify.campaigns.runner.Runner` the campaign's one on a pool of workers.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from .. import interrupts as signals
from ..model.geometry import Array
from ..model.law import Controller
from ..model.scenarios import rng_for
from ..requirements.property import RequirementProperty
from .evaluate import Evaluator
from .spaces import SearchSpace

__all__ = [
    "TASK_SIZE",
    "UNIFORM",
    "Given",
    "InProcessRunner",
    "PointSource",
    "Task",
    "TaskResult",
    "TaskRunner",
    "Uniform",
    "evaluate_task",
    "margins_of",
    "split",
]

TASK_SIZE = 500
"""Simulations per task of a random search (a few hundred: the per-task overhead stays small)."""


class PointSource(Protocol):
    """Where a task's points come from: a pure function of the task (picklable)."""

    def evaluate(self, evaluator: Evaluator, task: Task) -> tuple[Array, Array]:
        """The unit-cube points of ``task`` and their margins, in index order."""
        ...


def margins_of(evaluator: Evaluator, x: Array) -> Array:
    """Margins of the points ``x`` (none for an empty task)."""
    return evaluator(x) if len(x) else np.zeros(0)


@dataclass(frozen=True)
class Uniform:
    """Point ``k`` drawn uniformly from ``rng_for(seed, k)``."""

    def evaluate(self, evaluator: Evaluator, task: Task) -> tuple[Array, Array]:
        dim = evaluator.space.dim
        draws = [rng_for(task.seed, k).random(dim) for k in range(task.start, task.stop)]
        x = np.array(draws).reshape(-1, dim)
        return x, margins_of(evaluator, x)


UNIFORM = Uniform()


@dataclass(frozen=True, eq=False)
class Given:
    """Points chosen by the driver, carried with the task."""

    points: Array

    def evaluate(self, evaluator: Evaluator, task: Task) -> tuple[Array, Array]:
        x = np.asarray(self.points, dtype=np.float64)
        return x, margins_of(evaluator, x)


@dataclass(frozen=True)
class Task:
    """Simulations ``[start, stop)`` of a search with ``seed``, drawn by ``draw``."""

    start: int
    stop: int
    seed: int
    draw: PointSource = field(default=UNIFORM)

    def __len__(self) -> int:
        return self.stop - self.start


@dataclass(frozen=True)
class TaskResult:
    """The points of a task and their margins."""

    start: int
    x: Array
    margins: Array


def evaluate_task(
    space: SearchSpace, controller: Controller, property_name: str | RequirementProperty, task: Task
) -> TaskResult:
    """Run one task on an evaluator of its own (whose simulation count is the task's)."""
    x, margins = task.draw.evaluate(Evaluator(space, controller, property_name), task)
    return TaskResult(task.start, x, margins)


class TaskRunner(Protocol):
    """What a search needs of a runner: how many tasks run at once, and their results."""

    @property
    def workers(self) -> int:
        """Tasks that run at once (a search splits a generation into this many)."""
        ...

    def run(self, tasks: Iterable[Task]) -> Iterator[TaskResult]:
        """The results of ``tasks``, in task order."""
        ...


class InProcessRunner:
    """Runs tasks one after another in this process, on the evaluator's problem."""

    workers = 1

    def __init__(self, evaluator: Evaluator) -> None:
        self.evaluator = evaluator

    def run(self, tasks: Iterable[Task]) -> Iterator[TaskResult]:
        ev = self.evaluator
        for task in tasks:
            result = evaluate_task(ev.space, ev.controller, ev.property, task)
            signals.check()  # a SIGTERM during the task ends the search here
            yield result


def split(start: int, stop: int, parts: int) -> list[tuple[int, int]]:
    """``[start, stop)`` cut into at most ``parts`` consecutive, nearly equal ranges."""
    parts = max(1, min(parts, stop - start))
    edges = np.linspace(start, stop, parts + 1).round().astype(int)
    return [(int(a), int(b)) for a, b in itertools.pairwise(edges) if b > a]
