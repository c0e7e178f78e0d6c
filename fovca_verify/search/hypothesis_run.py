"""One run of hypothesis's engine over a search space: the work of a ``hypothesis`` task.

hypothesis's engine is sequential (``target()`` needs each margin before it proposes the next
point) and costs about as much per point as a simulation, so an ask/tell driver handing its
points out cannot go faster than the driver. Instead each task of the ``hypothesis``
falsifier is an independent hypothesis run of its own ``n`` simulations, seeded from
``(seed, first index)``: tasks run on any worker and the search scales with the pool.
"""

from __future__ import annotations

import itertools
import threading
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.geometry import Array
from ..model.scenarios import rng_for
from .evaluate import Evaluator, ranked
from .tasks import Task

__all__ = [
    "HYPOTHESIS_RUN",
    "HypothesisRun",
    "hypothesis_points",
]


class _RunOver(BaseException):
    """``n`` points evaluated: ends the hypothesis run from inside its test.

    A ``BaseException`` that is not an ``Exception``, so hypothesis lets it through rather
    than treating it as a failure to shrink.
    """


_PATCH_LOCK = threading.Lock()
_patch_users = 0
_original: Any = None


@contextmanager
def _without_local_constants() -> Iterator[None]:
    """Keep hypothesis from mixing in literals of the modules this process has imported.

    hypothesis draws, now and then, constants found in "local" (non site-packages) modules of
    ``sys.modules``; those differ between the driver and a worker, which would make a search
    depend on where it ran. Its cache of permitted constants is swapped for an empty one too:
    an earlier hypothesis run in this process may have filled it with local ones. Both are
    hypothesis-internal: if they move, the determinism tests
    (``tests/campaigns/test_determinism.py``) say so.
    """
    global _patch_users, _original
    from hypothesis.internal.cache import LRUCache
    from hypothesis.internal.conjecture import providers
    from hypothesis.internal.constants_ast import Constants

    with _PATCH_LOCK:  # a threaded worker may run two tasks at once
        if _patch_users == 0:
            # the cache of permitted constants may hold local ones from an earlier run
            _original = (providers._get_local_constants, providers.CONSTANTS_CACHE)
            providers._get_local_constants = Constants
            providers.CONSTANTS_CACHE = LRUCache(1024)
        _patch_users += 1
    try:
        yield
    finally:
        with _PATCH_LOCK:
            _patch_users -= 1
            if _patch_users == 0:
                providers._get_local_constants, providers.CONSTANTS_CACHE = _original


def hypothesis_points(evaluator: Evaluator, n: int, seed: int, start: int) -> tuple[Array, Array]:
    """``n`` points of the unit cube proposed by hypothesis, and their margins, in order.

    Generation and ``target(-margin)`` phases only (findings are shrunk by the campaign like
    every falsifier's). A run that ends before ``n`` points is followed by another, seeded
    from ``rng_for(seed, start)`` as the first; everything is a pure function of
    ``(seed, start, n)``.
    """
    from hypothesis import HealthCheck, Phase, given, settings, target
    from hypothesis import seed as hypothesis_seed
    from hypothesis import strategies as st

    points: list[Array] = []
    margins: list[float] = []
    seeds = rng_for(seed, start)

    def check(coordinates: list[float]) -> None:
        x = np.array([coordinates], dtype=np.float64)
        margin = float(evaluator(x)[0])
        points.append(x[0])
        margins.append(margin)
        target(-float(ranked(np.array([margin]))[0]), label="margin")
        if len(points) >= n:
            raise _RunOver

    unit = st.floats(0.0, 1.0)
    strategy = st.lists(unit, min_size=evaluator.dim, max_size=evaluator.dim)
    for _ in itertools.count():
        before = len(points)
        run = settings(
            max_examples=n - len(points),
            database=None,
            deadline=None,
            derandomize=False,
            phases=[Phase.generate, Phase.target],
            suppress_health_check=list(HealthCheck),
        )(hypothesis_seed(int(seeds.integers(2**63)))(given(strategy)(check)))
        try:
            with _without_local_constants(), warnings.catch_warnings():
                # on a Dask worker, its event loop's thread draws from `random` meanwhile
                warnings.filterwarnings("ignore", "Do not use the `random` module")
                run()
        except _RunOver:
            break
        if len(points) == before:
            raise RuntimeError("hypothesis proposed no point")  # cannot happen on a cube
    return np.array(points).reshape(-1, evaluator.dim), np.array(margins)


@dataclass(frozen=True)
class HypothesisRun:
    """A task's points: a hypothesis run of its own, seeded from ``(seed, start)``."""

    def evaluate(self, evaluator: Evaluator, task: Task) -> tuple[Array, Array]:
        return hypothesis_points(evaluator, len(task), task.seed, task.start)


HYPOTHESIS_RUN = HypothesisRun()
