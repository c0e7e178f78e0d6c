"""Search spaces: the unit cube mapped onto encounters, purely and within their bounds."""

from __future__ import annotations

import numpy as np
import pytest

from fovca_verify.mutants import MUTANTS
from fovca_verify.params import ParamError, Params
from fovca_verify.search.spaces import (
    SPACES,
    Fig5Space,
    PairSpace,
    ParamRange,
    SwarmSpace,
    make_space,
    mutant_space,
)

rng = np.random.default_rng(0)


@pytest.mark.parametrize("name", list(SPACES))
def test_decode_is_pure_and_finite_with_one_label_per_coordinate(name):
    space = make_space(name, steps=10)
    x = rng.random((6, space.dim))
    a, b = space.decode(x), space.decode(x.copy())
    assert len(space.labels) == space.dim and len(a) == 6 and a.steps == 10
    for field in ("q0", "theta0", "dest"):
        assert np.array_equal(getattr(a, field), getattr(b, field))
        assert np.all(np.isfinite(getattr(a, field)))
    assert a.scenario(3).name == f"{name}[3]"


@pytest.mark.parametrize("name", list(SPACES))
def test_points_outside_the_cube_are_clipped_to_it(name):
    space = make_space(name)
    x = rng.random((1, space.dim))
    outside, edge = x.copy(), x.copy()
    outside[0, 0], edge[0, 0] = 1.7, 1.0
    assert np.array_equal(space.decode(outside).q0, space.decode(edge).q0)


def test_a_point_of_the_wrong_length_is_refused():
    with pytest.raises(ValueError, match="space pair: points have 3 coordinates, need 9"):
        PairSpace().decode(np.zeros((1, 3)))


@pytest.mark.parametrize("corner", [0.0, 1.0])
def test_pair_gaps_span_min_to_max_gap(corner):
    space = PairSpace(min_gap=3.0, max_gap=11.0)
    x = np.full((1, space.dim), 0.5)
    x[0, 0] = corner
    enc = space.decode(x)
    gap = np.linalg.norm(enc.q0[0, 1] - enc.q0[0, 0]) - 2.0 * Params().r
    assert gap == pytest.approx(3.0 if corner == 0.0 else 11.0)


def test_pair_headings_and_slopes_map_to_their_ranges():
    space = PairSpace()
    low, high = space.decode(np.zeros((1, 9))), space.decode(np.ones((1, 9)))
    assert np.allclose(low.theta0, -np.pi) and np.allclose(high.theta0, np.pi)
    climb = (high.dest - high.q0)[0, :, 2] / space.destination_distance
    assert np.allclose(climb, space.max_slope)


def test_swarm_aircraft_never_start_overlapping():
    space = SwarmSpace(fleet=6, box=4.0, height=1.0)
    enc = space.decode(rng.random((5, space.dim)))
    step = 2.0 * Params().r + space.min_gap
    for q in enc.q0:
        d = np.linalg.norm(q[:, None] - q[None], axis=-1)
        assert np.all(d[np.triu_indices(6, 1)] >= step - 1e-9)


def test_swarm_shared_destination_is_one_point():
    space = SwarmSpace(fleet=3, shared_destination=True)
    assert space.dim == 3 * 4 + 3
    dest = space.decode(rng.random((2, space.dim))).dest
    assert np.array_equal(dest[:, 0], dest[:, 2])


def test_search_params_are_the_last_coordinates():
    space = Fig5Space(search_params=(ParamRange("K_avoid", 10.0, 100.0),))
    assert space.labels == ("e", "psi", "h", "K_avoid")
    x = np.array([[0.5, 0.5, 0.5, 0.0], [0.5, 0.5, 0.5, 1.0], [0.5, 0.5, 0.5, 0.25]])
    assert [p.K_avoid for p in space.decode(x).params] == [10.0, 100.0, 32.5]


@pytest.mark.parametrize(
    "text, message",
    [
        ("K_avoid", "expected NAME=LO:HI"),
        ("nope=1:2", "unknown parameter 'nope'"),
        ("K_avoid=5:5", "needs LO < HI"),
    ],
)
def test_bad_search_params_are_one_line(text, message):
    with pytest.raises(ParamError, match=message):
        ParamRange.parse(text, Params())


def test_make_space_names_the_unknown_space_and_option():
    with pytest.raises(ParamError, match=r"^space 'ring': unknown; choose from pair, fig5, swarm"):
        make_space("ring")
    with pytest.raises(ParamError, match=r"^fleet 3: the 'pair' space has no such option"):
        make_space("pair", fleet=3)
    assert make_space("swarm", fleet=None) == SwarmSpace()  # None: the space's default


def test_a_mutant_is_hunted_in_its_own_space():
    m = MUTANTS["coarse-dt"]
    space = mutant_space(m)
    assert space.base.dt == 1.0 and (space.min_gap, space.steps) == (0.5, 100)
    assert mutant_space(m, steps=7).steps == 7  # the caller's options override the mutant's
    assert mutant_space(MUTANTS["printed-eq3"]) == PairSpace()
