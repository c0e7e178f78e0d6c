"""Shrinking: a simpler point that still fails, within its simulation budget."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from fovca_verify.search.shrink import SIMPLE_VALUES, shrink


def _simple(x: np.ndarray) -> int:
    return sum(float(v) in SIMPLE_VALUES for v in x)


def test_shrinks_to_simple_values_that_still_fail_deeply_enough(planted):
    evaluator = planted()
    x = np.array([0.93, 0.71, 0.62, 0.88, 0.49, 0.77, 0.66, 0.83, 0.91])
    before = float(evaluator(x[None])[0])  # -0.09
    shrunk, margin = shrink(evaluator, x)
    assert margin == float(planted()(shrunk[None])[0])
    assert margin <= 0.5 * before < 0  # no trade of a deep violation for a grazing one
    assert _simple(shrunk) > _simple(x)
    assert set(shrunk) <= {*SIMPLE_VALUES, *np.round(x, 1), *np.round(x, 2), *x}


def test_keep_sets_how_deep_a_simpler_point_must_fail(planted):
    x = np.full(9, 0.72)
    strict, _ = shrink(planted(), x, keep=1.0)  # must fail by as much as x (-0.28)
    loose, margin = shrink(planted(), x, keep=0.1)
    assert margin < -0.028 and _simple(loose) > _simple(strict)


def test_the_simulation_budget_is_respected(planted):
    evaluator = planted()
    shrink(evaluator, np.full(9, 0.83), max_simulations=10)
    assert evaluator.simulations <= 10 + 1 + len(SIMPLE_VALUES) + 2  # one batch may straddle it


def test_a_point_that_does_not_fail_is_refused(planted):
    with pytest.raises(ValueError, match=r"shrink: the point does not fail \(margin 0\.19"):
        shrink(planted(), np.full(9, 0.2))


def test_a_numerical_fault_shrinks_only_to_points_that_also_go_non_finite(planted):
    Planted: Any = planted  # the fixture's class: mypy takes no variable as a base class

    class Faulty(Planted):
        def __call__(self, x):
            x = np.atleast_2d(x)
            margins = super().__call__(x)
            return np.where(x[:, 0] > 0.6, np.nan, margins)  # NaN wherever x_0 > 0.6

    shrunk, margin = shrink(Faulty(), np.full(9, 0.9))
    assert np.isnan(margin) and shrunk[0] > 0.6
    assert shrunk[0] == 0.75 and _simple(shrunk) == 9
