import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fovca_verify.model.geometry import (
    angle_between,
    angle_weight,
    barrier,
    bearing,
    in_field_of_view,
    range_weight,
    sensing_weights,
    surface_gap,
    wrap_angle,
)
from fovca_verify.model.params import Params

PI = math.pi


@pytest.mark.parametrize(
    ("angle", "wrapped"),
    [(0.0, 0.0), (PI, PI), (-PI, PI), (3 * PI, PI), (-3 * PI, PI), (1.5 * PI, -0.5 * PI),
     (2 * PI, 0.0), (-0.5, -0.5)],
)  # fmt: skip
def test_wrap_angle_tie_break_sends_both_ends_to_plus_pi(angle, wrapped):
    assert float(wrap_angle(angle)) == pytest.approx(wrapped, abs=1e-12)


def test_wrap_angle_just_below_minus_pi_rounding():
    # pi - a just below 0 makes np.mod round up to exactly 2 pi: must wrap to +pi, not -pi
    for a in [PI + 1e-17, np.nextafter(PI, 4.0), -PI]:
        assert -PI < float(wrap_angle(a)) <= PI


@given(st.floats(-1e6, 1e6))
def test_wrap_angle_range_and_congruence(a):
    w = float(wrap_angle(a))
    assert -PI < w <= PI
    assert math.isclose(math.remainder(w - a, 2 * PI), 0.0, abs_tol=1e-9 * max(1.0, abs(a)))


def test_angle_between_is_accurate_for_nearly_parallel_vectors():
    a = np.array([1.0, 0.0, 0.0])
    b = np.array([1.0, 1e-9, 0.0])
    # arccos(a.b / |a||b|) returns 0 here: 1 - 5e-19 rounds to 1; the atan2 form keeps 1e-9
    assert float(angle_between(a, b)) == pytest.approx(1e-9, rel=1e-6)
    assert float(angle_between(a, -b)) == pytest.approx(PI - 1e-9, rel=1e-12)


def test_bearing_faithful_and_printed_eq3():
    q = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 5.0]])
    theta = np.array([0.0, 0.0, 0.0])
    faithful = bearing(q, theta)
    # j=1 at 45 degrees to the left of i's heading (Fig. 1): lambda = pi/4
    assert faithful[0, 1] == pytest.approx(PI / 4)
    # j=2 straight above i: pi/2
    assert faithful[0, 2] == pytest.approx(PI / 2)
    # eq. 3 as printed measures from (q_i - q_j): pi - pi/4 = 3 pi/4
    assert bearing(q, theta, "printed")[0, 1] == pytest.approx(3 * PI / 4)
    with pytest.raises(ValueError, match="bearing mode"):
        bearing(q, theta, "sideways")  # type: ignore[arg-type]


def test_barrier_eqs_9_10_by_hand():
    # f(0.5) = 3/4 - 2/8 = 0.5; f(0.25) = 3/16 - 2/64 = 0.15625; f(0.9) = 2.43 - 1.458 = 0.972
    assert barrier([-1.0, 0.0, 0.25, 0.5, 0.9, 1.0, 7.0]).tolist() == pytest.approx(
        [0.0, 0.0, 0.15625, 0.5, 0.972, 1.0, 1.0]
    )
    assert math.isnan(float(barrier(float("nan"))))


def test_range_weight_eq7_by_hand():
    p = Params()
    # gap 12: (20 - 12) / (20 - 4) = 0.5 -> beta = 0.5; gap 4 -> 1; gap 20 -> 0
    assert range_weight([12.0, 4.0, 20.0, 30.0], p).tolist() == pytest.approx([0.5, 1, 0, 0])
    # d_ij = ||q_i - q_j|| - 2r: centre distance 6 with r = 1 is a gap of 4
    assert float(surface_gap(6.0, p)) == 4.0


def test_angle_weight_eq8_by_hand():
    p = Params()  # alpha_s = 110 deg, ramp width 20 deg
    lam = np.radians([0.0, 90.0, 100.0, 105.0, 110.0, 150.0])
    # 100 deg: (110 - 100) / 20 = 0.5 -> 0.5; 105 deg: 0.25 -> 0.15625
    assert angle_weight(lam, p).tolist() == pytest.approx([1, 1, 0.5, 0.15625, 0, 0])
    assert angle_weight(-lam, p).tolist() == pytest.approx(angle_weight(lam, p).tolist())


def test_angle_weight_beyond_hypothesis_is_a_step_inside_the_fov():
    p = Params(alpha_s=1.5)  # < pi/2: eq. 8's denominator is negative
    assert angle_weight(np.array([0.0, 1.49, 1.51, 3.0]), p).tolist() == [1, 1, 0, 0]


def test_sensing_weights_and_fov():
    p = Params()
    q = np.array([[0.0, 0.0, 0.0], [6.0, 0.0, 0.0]])
    w, lam, gap = sensing_weights(q, np.array([0.0, 0.0]), p)
    # 0 sees 1 dead ahead at gap 4: weight 1; 1 has 0 straight behind (180 > 110 deg): 0
    assert w[0, 1] == 1.0 and w[1, 0] == 0.0 and w[0, 0] == 0.0
    assert gap[0, 1] == 4.0
    assert in_field_of_view(lam, p)[0, 1] and not in_field_of_view(lam, p)[1, 0]
