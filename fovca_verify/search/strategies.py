"""Hypothesis strategies for users' own tests: parameters, fleets, scenarios, search spaces.

``params()`` draws physically valid parameter sets, either anywhere in their legal range or
only inside the paper's hypotheses; ``fleets()`` draws N aircraft whose collision spheres do
not overlap; ``scenarios()`` combines both; ``space_points(space)`` and
``space_scenarios(space)`` draw from the search spaces of :mod:`fovca_verify.search.spaces`.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st

from ..model.params import HALF_PI, Params
from ..model.scenarios import Scenario
from .spaces import SearchSpace

__all__ = [
    "fleets",
    "params",
    "scenarios",
    "space_points",
    "space_scenarios",
]

_angle = st.floats(-math.pi, math.pi, allow_nan=False)


def _gain(high: float) -> st.SearchStrategy[float]:
    """0, or a gain in ``[1e-3, high]``: tiny gains only probe floating-point underflow."""
    return st.one_of(st.just(0.0), st.floats(1e-3, high))


@st.composite
def params(draw: st.DrawFn, within_hypotheses: bool = False) -> Params:
    """A valid :class:`Params`; with ``within_hypotheses`` one that meets the paper's too."""
    v_plus = draw(st.floats(0.1, 2.0))
    R_a = draw(st.floats(0.0, 10.0))
    if within_hypotheses:
        alpha_s = draw(st.floats(HALF_PI + 0.02, math.pi))
        rho = draw(st.floats(0.01, 0.99)) * (alpha_s - HALF_PI)
        K_z, k_yaw = draw(st.floats(0.05, 5.0)), draw(st.floats(2.0, 4.0))
    else:
        alpha_s = draw(st.floats(0.2, math.pi))
        rho = draw(st.floats(-0.5, 1.0))
        K_z, k_yaw = draw(_gain(5.0)), draw(_gain(4.0))
    return Params(
        v_plus=v_plus,
        v_minus=v_plus * draw(st.floats(0.05, 1.0)),
        alpha_s=alpha_s,
        r=draw(st.floats(0.2, 3.0)),
        R_a=R_a,
        R_s=R_a + draw(st.floats(0.5, 30.0)),
        K_a=draw(_gain(5.0)),
        K_z=K_z,
        K_nav=draw(_gain(1.0)),
        K_avoid=draw(_gain(200.0)),
        rho=rho,
        dt=draw(st.floats(0.001, 0.5)),
        k_yaw=k_yaw,
    )


@st.composite
def fleets(
    draw: st.DrawFn, min_size: int = 2, max_size: int = 8, r: float = 1.0, box: float = 40.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(q, theta, dest)`` for N aircraft in a ``2 box`` cube, spheres of radius ``r`` apart."""
    n = draw(st.integers(min_size, max_size))
    coord = st.floats(-box, box, allow_nan=False, allow_subnormal=False)
    points = st.lists(st.tuples(coord, coord, coord), min_size=n, max_size=n)
    q = np.array(draw(points.filter(lambda pts: _apart(pts, 2.0 * r))), dtype=float)
    theta = np.array(draw(st.lists(_angle, min_size=n, max_size=n)))
    dest = np.array(draw(st.lists(st.tuples(coord, coord, coord), min_size=n, max_size=n)))
    return q, theta, dest


def _apart(points: list[tuple[float, float, float]], distance: float) -> bool:
    q = np.array(points, dtype=float)
    i, j = np.triu_indices(len(q), k=1)
    return bool(np.all(np.linalg.norm(q[i] - q[j], axis=-1) > distance * (1 + 1e-9)))


@st.composite
def scenarios(
    draw: st.DrawFn,
    min_size: int = 2,
    max_size: int = 8,
    max_steps: int = 200,
    within_hypotheses: bool = False,
) -> Scenario:
    """A :class:`Scenario` with drawn parameters and a drawn fleet."""
    p = draw(params(within_hypotheses=within_hypotheses))
    q, theta, dest = draw(fleets(min_size, max_size, r=p.r))
    return Scenario(q, theta, dest, draw(st.integers(0, max_steps)), p, "hypothesis")


def space_points(space: SearchSpace) -> st.SearchStrategy[np.ndarray]:
    """Points of a search space's unit cube (``pair``, ``fig5``, ``swarm``, with parameters)."""
    unit = st.floats(0.0, 1.0, allow_nan=False)
    return st.lists(unit, min_size=space.dim, max_size=space.dim).map(np.array)


def space_scenarios(space: SearchSpace) -> st.SearchStrategy[Scenario]:
    """Scenarios of a search space, e.g. ``space_scenarios(PairSpace(min_gap=2))``.

    Shrinking moves toward the cube's corner 0: the smallest gap, headings of -pi, ...
    """
    return space_points(space).map(lambda x: space.decode(x[None]).scenario(0))
