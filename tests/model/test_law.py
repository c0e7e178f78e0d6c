import math

import numpy as np
import pytest

from fovca_verify.model.law import (
    PaperLaw,
    avoidance_gradients,
    baseline_2d,
    heading_error,
    navigation_gradient,
    paper_law,
    speed_command,
    total_gradient,
    vertical_command,
    yaw_command,
)
from fovca_verify.model.params import Params

P = Params()
SIN15 = math.sin(math.radians(15))
V_MAX = math.hypot(0.5, 0.5 * SIN15)  # 0.5164754


def test_eq4_navigation_gradient():
    # 2 K_nav (q - q_d) = 0.4 * ((0,0,0) - (10,0,2)) = (-4, 0, -0.8)
    grad = navigation_gradient([[0.0, 0, 0]], [[10.0, 0, 2]], P)
    np.testing.assert_allclose(grad, [[-4.0, 0.0, -0.8]])


def test_eq5_avoidance_gradient():
    # i at origin, j at (6,0,0): gap 4; grad_i = -80 / 4^2 * (q_i - q_j)/|.| = -5 * (-1,0,0)
    grad = avoidance_gradients(np.array([[0.0, 0, 0], [6.0, 0, 0]]), P)
    assert grad[0, 1].tolist() == pytest.approx([5.0, 0.0, 0.0])
    assert grad[1, 0].tolist() == pytest.approx([-5.0, 0.0, 0.0])
    assert grad[0, 0].tolist() == [0.0, 0.0, 0.0]


def test_eq6_total_gradient_mixes_by_max_weight():
    nav = np.array([[1.0, 0, 0], [0.0, 1, 0]])
    avoid = np.zeros((2, 2, 3))
    avoid[0, 1] = [0.0, 0.0, 2.0]
    w = np.array([[0.0, 0.25], [0.0, 0.0]])
    # row 0: (1 - 0.25)(1,0,0) + 0.25 (0,0,2) = (0.75, 0, 0.5); row 1 unchanged
    out = total_gradient(nav, avoid, w)
    np.testing.assert_allclose(out, [[0.75, 0.0, 0.5], [0.0, 1.0, 0.0]])
    assert total_gradient(nav, avoid, w, include_avoidance=False)[0].tolist() == pytest.approx(
        [0.75, 0, 0]
    )


def test_eq11_speed():
    # v = 0.5 - max_j w * 0.1: w = 0.5 -> 0.45
    assert speed_command(np.array([[0.0, 0.5], [0.2, 0.0]]), P).tolist() == pytest.approx(
        [0.45, 0.48]
    )


def test_eq12_14_vertical_saturation():
    target = np.array([[0, 0, 0.8], [0, 0, -0.05], [0, 0, -3.0]])
    v = np.array([0.5, 0.5, 0.4])
    # l_sat = v sin 15 deg: 0.1294 (v=0.5), 0.1035 (v=0.4); -0.05 is inside the band
    out = vertical_command(target, v, P)
    assert out.tolist() == pytest.approx([0.5 * SIN15, -0.05, -0.4 * SIN15])
    assert vertical_command(target, v, P, saturate=False).tolist() == pytest.approx(
        [0.8, -0.05, -3.0]
    )


def test_heading_error_wrap():
    # target behind: atan2(0, -1) = pi; pi - 0 = pi stays +pi (tie-break)
    target = np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    err = heading_error(target, np.array([0.0, -3.0]))
    # second: pi/2 - (-3) = 4.5708 -> wrapped 4.5708 - 2 pi = -1.7124
    assert err.tolist() == pytest.approx([math.pi, math.pi / 2 + 3 - 2 * math.pi])
    assert heading_error(target, np.array([0.0, -3.0]), wrap=False)[1] == pytest.approx(
        math.pi / 2 + 3
    )


def test_eq15_yaw():
    w = np.array([[0.0, 0.5], [0.0, 0.0]])
    gap = np.array([[0.0, 4.0], [4.0, 0.0]])
    err = np.array([0.2, 0.3])
    # row 0: 1 * (1 - 0.5) * 0.2 + 0.5 * (-2 pi v_max / 4) = 0.1 - 0.4056; row 1: 0.3
    u = yaw_command(err, w, gap, P, 2.0, V_MAX)
    assert u.tolist() == pytest.approx([0.1 - 0.5 * 2 * math.pi * V_MAX / 4, 0.3])


def test_paper_law_dead_ahead_by_hand():
    q = np.array([[0.0, 0, 0], [6.0, 0, 0]])
    theta = np.array([0.0, 0.0])
    dest = np.array([[100.0, 0, 0], [100.0, 0, 0]])
    cmd = paper_law(q, theta, dest, P)
    # aircraft 0 sees 1 dead ahead, gap 4: w = 1, so v = v_minus = 0.4 and the nav term
    # vanishes; target = -grad V_avoid = (-5, 0, 0): theta_t = pi, error +pi (times 0);
    # u = -2 pi v_max / 4 = -0.81127; l = 0 (no vertical component)
    assert cmd.v[0] == pytest.approx(0.4)
    assert cmd.u[0] == pytest.approx(-2 * math.pi * V_MAX / 4)
    assert cmd.l[0] == 0.0
    # aircraft 1 has 0 behind it (lambda = pi > alpha_s): pure navigation, flying on at v+
    assert (cmd.v[1], cmd.u[1], cmd.l[1]) == pytest.approx((0.5, 0.0, 0.0))


def test_paper_law_vertical_avoidance_sign():
    # j ahead and 3 higher: i is pushed down, j (which does not see i) flies on
    q = np.array([[0.0, 0, 0], [6.0, 0, 3.0]])
    cmd = paper_law(q, np.zeros(2), np.array([[100.0, 0, 0], [100.0, 0, 3.0]]), P)
    # gap = sqrt(45) - 2 = 4.7082; beta_d = f((20 - 4.7082)/16 = 0.95574) = 0.99414,
    # lambda = atan(3/6) < pi/2 so beta_a = 1; z_t = -(w * grad_z) < 0: saturates at -l_sat
    assert cmd.l[0] == pytest.approx(-cmd.v[0] * SIN15)
    a = (20 - (math.sqrt(45) - 2)) / 16
    assert cmd.v[0] == pytest.approx(0.5 - (3 * a * a - 2 * a**3) * 0.1)


def test_baseline_2d_by_hand():
    q = np.array([[0.0, 0, 0], [6.0, 0, 0]])
    dest = np.array([[100.0, 0, 0], [100.0, 0, 0]])
    cmd = baseline_2d(q, np.zeros(2), dest, P)
    # no avoidance gradient: target = 0 * nav = 0, atan2(0, 0) = 0; u = -pi v_plus / 4
    assert cmd.u[0] == pytest.approx(-math.pi * 0.5 / 4)
    assert cmd.l.tolist() == [0.0, 0.0] and cmd.v[0] == pytest.approx(0.4)


def test_printed_bearing_is_blind_ahead():
    q = np.array([[0.0, 0, 0], [6.0, 0, 0]])
    dest = np.array([[100.0, 0, 0], [100.0, 0, 0]])
    cmd = PaperLaw(bearing="printed")(q, np.zeros(2), dest, P)
    # printed eq. 3 puts the aircraft dead ahead at lambda = pi: unseen, so no avoidance
    assert cmd.u[0] == 0.0 and cmd.v[0] == 0.5


def test_law_names_and_validation():
    assert paper_law.name == "paper"
    assert PaperLaw(bearing="printed", saturate_vertical=False).name == (
        "paper[bearing=printed,no-saturation]"
    )
    with pytest.raises(ValueError, match="law kind"):
        PaperLaw(kind="4d")  # type: ignore[arg-type]
