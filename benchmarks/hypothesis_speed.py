"""Why the ``hypothesis`` falsifier cannot reach the batched falsifiers' speed: a measurement.

Points per CPU second on target (b) of ``benchmarks/falsification.py`` (``--param k_yaw=0.1``,
gaps 1-10, 400 steps):

* hypothesis's engine alone (``hypothesis_points`` with a margin that costs nothing: its
  generation and ``target()`` phases, the ceiling of any batching of its evaluations);
* the ``hypothesis`` falsifier as it runs (one simulation per example);
* the kernel on one point per call, and on one batch of all the points (what ``cem``, ``de``,
  ``random`` and ``auto`` pay per point).

Usage: ``nice -n 10 python benchmarks/hypothesis_speed.py [--points N]``.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.hypothesis_run import hypothesis_points

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from falsification import TARGETS, evaluator_for


class FreeMargin(Evaluator):
    """The target's evaluator with a margin that costs nothing (no simulation)."""

    def __init__(self, like: Evaluator) -> None:
        super().__init__(like.space, like.controller, like.property)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        self.simulations += len(x)
        return np.abs(x - 0.3).max(axis=1)


def rate(call, n: int) -> float:
    """``n`` divided by the CPU seconds of ``call()``."""
    start = time.process_time()
    call()
    return n / (time.process_time() - start)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=1000)
    n = parser.parse_args().points
    evaluator = evaluator_for(TARGETS[0])
    free = FreeMargin(evaluator)
    hypothesis_points(free, 50, 9, 0)  # warm up hypothesis and the kernel
    evaluator(np.full((2, evaluator.dim), 0.5))
    x = np.random.default_rng(0).random((n, evaluator.dim))
    rows = {
        "hypothesis engine alone (free margin)": rate(lambda: hypothesis_points(free, n, 0, 0), n),
        "hypothesis falsifier (one simulation per example)": rate(
            lambda: hypothesis_points(evaluator, n, 0, 0), n
        ),
        "kernel, one point per call": rate(lambda: [evaluator(p[None]) for p in x], n),
        "kernel, one batch": rate(lambda: evaluator(x), n),
    }
    for name, value in rows.items():
        print(f"{name}: {value:.0f} points per CPU second")
    return 0


if __name__ == "__main__":
    sys.exit(main())
