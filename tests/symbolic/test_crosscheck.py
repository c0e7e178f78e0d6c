"""Symbolic statements lambdified and compared with the controller on hypothesis inputs."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import sympy as sp
from hypothesis import assume, given
from hypothesis import strategies as st

from fovca_verify import PaperLaw, Params
from fovca_verify.model.geometry import barrier, bearing, in_field_of_view, sensing_weights
from fovca_verify.model.params import HALF_PI
from fovca_verify.symbolic import symbols as sym
from fovca_verify.symbolic.lemmas import beta_expr, lsat_expr
from fovca_verify.symbolic.prop1 import (
    contribution_expr,
    infimum_per_speed,
    margin_expr,
    reachable_climb,
)
from fovca_verify.symbolic.prop2 import vertical_target_expr

finite: dict[str, Any] = {"allow_nan": False, "allow_infinity": False}
BETA = sp.lambdify(sym.x, beta_expr(sym.x), "math")
LSAT = sp.lambdify((sym.v, sym.a, sym.rho_pos), lsat_expr(), "math")
SHARE = sp.lambdify((sym.v, sym.L, sym.e, sym.az, sym.lam), contribution_expr(), "math")
MARGIN = sp.lambdify((sym.v, sym.L, sym.a), margin_expr(), "math")
ZT = sp.lambdify((*sp.symbols("x_i y_i z_i x_j y_j z_j", real=True), sym.K_avoid, sym.r),
                 vertical_target_expr(), "math")  # fmt: skip


@given(st.floats(-2, 3, **finite))
def test_barrier_matches_eq_9_10(x):
    assert abs(BETA(x) - float(barrier(x))) <= 1e-15


@given(st.floats(HALF_PI + 1e-3, math.pi, **finite), st.floats(0, 1, **finite),
       st.floats(0.1, 3, **finite))  # fmt: skip
def test_lsat_matches_params(alpha, frac, v):
    rho = frac * (alpha - HALF_PI)
    assume(rho > 0)
    assert abs(Params(alpha_s=alpha, rho=rho).l_sat(v) - LSAT(v, alpha - HALF_PI, rho)) < 1e-15


def _direction(el, azi):
    return np.array([math.cos(el) * math.cos(azi), math.cos(el) * math.sin(azi), math.sin(el)])


@given(st.floats(-HALF_PI, HALF_PI, **finite), st.floats(-math.pi, math.pi, **finite),
       st.floats(-math.pi, math.pi, **finite))  # fmt: skip
def test_cone_matches_bearing(el, azi, th):
    """i blind to j iff angle(h_i, n) < pi - alpha_s (L-cone), with the code's bearing."""
    p = Params()
    n = _direction(el, azi)
    q = np.array([3.0 * n, np.zeros(3)])
    lam = bearing(q, np.array([th, 0.0]))
    h = np.array([math.cos(th), math.sin(th), 0.0])
    angle = math.atan2(np.linalg.norm(np.cross(h, n)), h @ n)
    assume(abs(angle - (math.pi - p.alpha_s)) > 1e-9)
    assert (not in_field_of_view(lam, p)[0, 1]) == (angle < math.pi - p.alpha_s)


@given(
    st.floats(-HALF_PI, HALF_PI, **finite),
    st.floats(-math.pi, math.pi, **finite),
    st.floats(-80, 80, **finite),
    st.floats(-80, 80, **finite),
    st.floats(HALF_PI + 0.05, math.pi - 0.05, **finite),
    st.floats(-0.3, 0.3, **finite),
)
def test_share_matches_controller_and_bound(el, azi, drop, side, alpha, rho):  # fmt: skip
    """i's share of the range rate from PaperLaw equals the formula and is >= m* (blind)."""
    p = Params(alpha_s=alpha, rho=rho)
    n = _direction(el, azi)
    q = np.array([3.0 * n, np.zeros(3)])
    theta = np.array([0.0, math.atan2(-n[1], -n[0])])
    weights, lam, _ = sensing_weights(q, theta, p)
    seen = in_field_of_view(lam, p)
    assume(not seen[0, 1] and not seen[1, 0])
    dest = q + np.array([[side, 0.0, drop], [1.0, 0.0, 0.0]])
    cmd = PaperLaw()(q, theta, dest, p)
    assert np.all(weights == 0) and cmd.v[0] == p.v_plus
    share = float(n @ np.array([cmd.v[0], 0.0, cmd.l[0]]))
    l_sat = p.l_sat(cmd.v[0])
    frac = cmd.l[0] / l_sat if l_sat > 0 else 0.0
    assert abs(SHARE(cmd.v[0], l_sat, el, azi, frac) - share) < 1e-12
    assert share >= p.v_plus * infimum_per_speed(p) - 1e-12
    sigma = reachable_climb(p)
    assert abs(MARGIN(p.v_plus, p.v_plus * sigma, alpha - HALF_PI)
               - p.v_plus * infimum_per_speed(p)) < 1e-12  # fmt: skip


@given(st.floats(0.01, 3.9, **finite), st.floats(-0.25, 0.25, **finite),
       st.floats(-100, 100, **finite))  # fmt: skip
def test_eq21_and_eq24_match_controller(gap, tilt, dest_z):
    p = Params()
    direction = np.array([math.cos(tilt), 0.0, math.sin(tilt)])
    q = np.array([np.zeros(3), (2 * p.r + gap) * direction])
    theta = np.array([0.0, math.pi])
    weights, _, gaps = sensing_weights(q, theta, p)
    assume(weights[0, 1] == 1.0)
    cmd = PaperLaw()(q, theta, np.array([[50.0, 0.0, dest_z], [-50.0, 0.0, 0.0]]), p)
    expected_u = -p.k_yaw * math.pi * p.v_max / gaps[0, 1]
    assert math.isclose(cmd.u[0], expected_u, rel_tol=1e-12)
    z_t = ZT(*q[0], *q[1], p.K_avoid, p.r)
    l_sat = p.l_sat(cmd.v[0])
    assert abs(min(max(p.K_z * z_t, -l_sat), l_sat) - cmd.l[0]) < 1e-12
    assert cmd.l[0] * (q[0, 2] - q[1, 2]) >= 0
    assert math.hypot(cmd.v[0], cmd.l[0]) <= p.v_max + 1e-12
