"""Shrinking a finding to a simpler point that still fails.

Coordinate by coordinate, each unit-cube value is replaced by the simplest candidate that keeps
the violation: the middle of its range first, then its ends and quarters (in the ``pair``
space: a heading of exactly 0, then +-pi, ...), then the value rounded to one or two decimals.
Passes repeat until nothing changes. A simpler point is kept only while it fails by at least
half as much as the original (``keep``), so that shrinking does not trade a deep violation
for a grazing one; a numerical fault (margin NaN) shrinks only to points that also go
non-finite. Hypothesis's findings arrive already shrunk by hypothesis.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..model.geometry import Array
from .evaluate import Evaluator

__all__ = [
    "SIMPLE_VALUES",
    "shrink",
]

SIMPLE_VALUES = (0.5, 0.0, 0.25, 0.75, 1.0)


def shrink(evaluator: Evaluator, x: Array, max_passes: int = 3, keep: float = 0.5,
           max_simulations: int = 600) -> tuple[Array, float]:  # fmt: skip
    """A simpler point than ``x`` that still violates the property, and its margin.

    Stops after about ``max_simulations`` evaluations (the generic engine is slow).
    """
    spent_before = evaluator.simulations
    best = np.asarray(x, dtype=np.float64).copy()
    margin = float(evaluator(best[None])[0])
    if not evaluator.violated(margin):
        raise InputError(f"shrink: the point does not fail (margin {margin}); x must violate")
    fault = math.isnan(margin)  # a numerical fault shrinks to points that also go non-finite
    threshold = -evaluator.tolerance if fault else min(-evaluator.tolerance, keep * margin)
    for _ in range(max_passes):
        changed = False
        for d in range(len(best)):
            if evaluator.simulations - spent_before >= max_simulations:
                return best, margin
            options = [c for c in (*SIMPLE_VALUES, round(best[d], 1), round(best[d], 2))
                       if c != best[d]]  # fmt: skip
            options = list(dict.fromkeys(options))
            if not options:
                continue
            trial = np.repeat(best[None], len(options), axis=0)
            trial[:, d] = options
            margins = evaluator(trial)
            failing = np.flatnonzero(np.isnan(margins) if fault else margins < threshold)
            if failing.size:  # the first failing option is the simplest
                k = int(failing[0])
                best, margin, changed = trial[k], float(margins[k]), True
        if not changed:
            break
    return best, margin
