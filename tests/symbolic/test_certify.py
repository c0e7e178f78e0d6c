"""The arb branch-and-bound and the certified sign."""

from __future__ import annotations

import math

import pytest

from fovca_verify.symbolic.certify import ball, certify_sign, minimize


def test_ball_contains_interval():
    b = ball(0.1, 0.3)
    assert b.contains(0.1) and b.contains(0.3) and b.contains(0.2)


def test_minimize_encloses_known_minimum():
    # (x - 0.3)^2 + (y + 0.2)^2 + 1 over [-1, 1]^2: min 1 at (0.3, -0.2)
    res = minimize(lambda b: (b[0] - 0.3) ** 2 + (b[1] + 0.2) ** 2 + 1, ((-1, 1), (-1, 1)),
                   rel_tol=1e-6)  # fmt: skip
    assert res.complete and res.lower <= 1.0 <= res.upper and res.upper - res.lower < 1e-5
    assert res.boxes > 10


def test_minimize_respects_constraint():
    # min x on the disk x^2 + y^2 <= 1 is -1
    res = minimize(lambda b: b[0], ((-2, 2), (-2, 2)),
                   constraint=lambda b: 1 - b[0] ** 2 - b[1] ** 2, rel_tol=1e-4)  # fmt: skip
    assert res.complete and res.lower <= -1.0 <= res.upper and res.discarded > 0


def test_minimize_stops_on_counterexample():
    res = minimize(lambda b: b[0], ((-1, 1),), stop_below=0.0)
    assert not res.complete and res.upper < 0


def test_minimize_budget():
    res = minimize(lambda b: (b[0] - 0.3) ** 2, ((-1, 1),), abs_tol=0, rel_tol=0, max_boxes=50)
    assert not res.complete and res.lower == -math.inf and res.boxes >= 50


def test_certify_sign():
    from flint import arb

    assert certify_sign(lambda _: arb(2).sqrt() - arb("1.414")) == 1
    assert certify_sign(lambda _: arb.pi() - arb(3.2)) == -1


@pytest.mark.parametrize("offset", [0.5, 1e-3])
def test_blind_set_enclosure_contains_exact_infimum(offset):
    from fovca_verify import Params
    from fovca_verify.symbolic.prop1 import certify_blind_set, infimum_per_speed, rho_boundary

    p = Params(rho=rho_boundary(Params().alpha_s)[0] + offset)
    res = certify_blind_set(p)
    assert res.complete and res.lower <= infimum_per_speed(p) <= res.upper
