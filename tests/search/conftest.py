"""A planted fault for the search tests: a margin known in closed form, no simulation.

``PlantedEvaluator`` is the evaluator of the ``pair`` space whose margin is
``max_i |x_i - 0.7| - 0.3``: negative exactly inside the box ``(0.4, 1.0]^9`` (1 % of the
cube), smooth enough for the optimisers to descend. ``PlantedRunner`` runs a search's tasks on
it, with any number of ``workers`` (which splits a generation's tasks differently).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

import numpy as np
import pytest

from fovca_verify.model.law import PaperLaw
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.spaces import PairSpace
from fovca_verify.search.tasks import Task, TaskResult

CENTRE, HALF_WIDTH = 0.7, 0.3


class PlantedEvaluator(Evaluator):
    half_width = HALF_WIDTH

    def __init__(self) -> None:
        super().__init__(PairSpace(), PaperLaw(), "separation")

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        self.simulations += len(x)
        return np.max(np.abs(x - CENTRE), axis=1) - self.half_width


class PlantedRunner:
    """A :class:`~fovca_verify.search.tasks.TaskRunner` on a fresh ``evaluator()`` per task."""

    def __init__(
        self, workers: int = 1, evaluator: Callable[[], Evaluator] = PlantedEvaluator
    ) -> None:
        self.workers = workers
        self.evaluator = evaluator
        self.tasks: list[Task] = []

    def run(self, tasks: Iterable[Task]) -> Iterator[TaskResult]:
        for task in tasks:
            self.tasks.append(task)
            x, margins = task.draw.evaluate(self.evaluator(), task)
            yield TaskResult(task.start, x, margins)


@pytest.fixture
def planted() -> type[PlantedEvaluator]:
    return PlantedEvaluator


@pytest.fixture
def planted_runner() -> type[PlantedRunner]:
    return PlantedRunner
