"""Search spaces: the unit cube mapped onto encounters, purely and within their bounds."""

from __future__ import annotations

import numpy as np
import pytest

from fovca_verify.model.mutants import MUTANTS
from fovca_verify.model.params import ParamError, Params
from fovca_verify.search.spaces import (
    SPACES,
    Fig5Space,
    PairSpace,
    ParamRange,
    SqueezeSpace,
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
    with pytest.raises(
        ParamError, match=r"^space 'ring': unknown; choose from pair, fig5, swarm, squeeze"
    ):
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


def test_squeeze_puts_aircraft_0_between_two_intruders_bound_past_it():
    space = SqueezeSpace(min_gap=0.5, max_gap=4.0, spread=0.3)
    x = np.random.default_rng(3).random((200, space.dim))
    enc = space.decode(x)
    assert enc.q0.shape == (200, 3, 3) and enc.theta0.shape == (200, 3)
    r = space.base.r
    gaps = np.linalg.norm(enc.q0[:, 1:], axis=-1) - 2.0 * r
    assert np.all((gaps >= 0.5 - 1e-12) & (gaps <= 4.0 + 1e-12))
    n1 = enc.q0[:, 1] / np.linalg.norm(enc.q0[:, 1], axis=-1, keepdims=True)
    n2 = enc.q0[:, 2] / np.linalg.norm(enc.q0[:, 2], axis=-1, keepdims=True)
    # far side: within the spread (0.3 rad in azimuth and in elevation) of -n1
    assert np.all(np.sum(n1 * n2, axis=-1) <= -np.cos(0.3 * np.sqrt(2.0)) + 1e-9)
    for k in (1, 2):  # each intruder heads for a point beyond 0 on its own line
        towards = enc.dest[:, k] - enc.q0[:, k]
        assert np.allclose(np.cross(towards, enc.q0[:, k]), 0.0, atol=1e-9)
        assert np.all(np.sum(towards * enc.q0[:, k], axis=-1) < 0.0)


def test_squeeze_vertical_corner_is_reachable_and_spread_is_validated():
    space = SqueezeSpace(spread=0.0)
    x = np.full((1, space.dim), 0.5)
    x[0, 3] = 1.0  # intruder 1 straight above, so intruder 2 straight below
    q0 = space.decode(x).q0[0]
    assert q0[1, 2] > 0 and q0[2, 2] < 0
    assert np.allclose(q0[1:, :2], 0.0, atol=1e-9)
    with pytest.raises(ParamError, match=r"^spread 4\.0: must be in \[0, pi\]"):
        SqueezeSpace(spread=4.0)


def test_squeeze_vertical_corner_flips_the_sign_of_eq_24():
    """Eq. (24) says l_i (z_i - z_j) >= 0 for two aircraft. With intruders above (closer) and
    below, aircraft 0's vertical command points towards the one below: the two-aircraft
    argument does not carry over (the squeeze space is built to reach such states)."""
    from fovca_verify.model.geometry import sensing_weights
    from fovca_verify.model.law import paper_law

    space = SqueezeSpace(min_gap=0.5, max_gap=4.0, spread=0.0)
    x = np.full((1, space.dim), 0.5)
    x[0, 0], x[0, 1], x[0, 3] = 0.0, 1.0, 1.0  # 1 just above (gap 0.5), 2 below (gap 4)
    s = space.decode(x).scenario(0)
    weights, _, _ = sensing_weights(s.q0, s.theta0, s.params)
    assert weights[0, 1] == weights[0, 2] == 1.0  # both fully sensed by aircraft 0
    l0 = paper_law(s.q0, s.theta0, s.dest, s.params).l[0]
    assert l0 * (s.q0[0, 2] - s.q0[2, 2]) < 0.0  # towards intruder 2: eq. 24 fails for N = 3
