"""The arb branch-and-bound and the certified sign."""

from __future__ import annotations

import math

import pytest
from narrow import present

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


def test_minimize_undefined_part_gives_no_bound():
    """sqrt(x) - 5 is undefined on [-1, 0): no lower bound, never complete (it was -4.5)."""
    res = minimize(lambda b: b[0].sqrt() - 5, ((-1.0, 4.0),))
    assert not res.complete and res.lower == -math.inf
    assert not res.certifies_at_least(-10.0)


def test_minimize_defined_part_still_certifies():
    res = minimize(lambda b: b[0].sqrt() - 5, ((1.0, 4.0),), rel_tol=1e-6)
    assert res.complete and res.lower <= -4.0 <= res.upper


def test_prove_positive_never_proves_where_undefined():
    from fractions import Fraction

    from fovca_verify.symbolic.certify import prove_positive

    box = ((Fraction(-1), Fraction(4)),)
    res = prove_positive(lambda b: b[0].sqrt() + 5, box, max_boxes=500)
    assert res.outcome == "undefined" and res.lower == -math.inf and present(res.point)[0] < 0
    res = prove_positive(lambda b: 1 / b[0], box, max_boxes=500)  # unbounded, never a leaf
    assert res.outcome in ("undefined", "exhausted", "refuted") and res.lower == -math.inf
    res = prove_positive(lambda b: b[0].sqrt() + 5, ((Fraction(1), Fraction(4)),))
    assert res.outcome == "proved" and res.lower >= 5.0


def test_prove_positive_refutes_with_a_point():
    from fractions import Fraction

    from fovca_verify.symbolic.certify import prove_positive

    res = prove_positive(lambda b: b[0] - arb_third(), ((Fraction(0), Fraction(1)),))
    assert res.outcome == "refuted" and res.point is not None and res.point[0] <= Fraction(1, 3)


def arb_third():
    from flint import arb

    return arb(1) / 3


@pytest.mark.parametrize("offset", [0.5, 1e-3, 1e-9])
def test_blind_set_bounds_contain_exact_infimum(offset):
    from fovca_verify import Params
    from fovca_verify.symbolic.prop1 import certify_blind_set, infimum_per_speed, rho_boundary

    p = Params(rho=present(rho_boundary(Params().alpha_s))[0] + offset)
    res = certify_blind_set(p)
    assert res.certified and res.proof.outcome == "proved"
    assert 0 < res.proof.lower <= infimum_per_speed(p) <= res.proof.upper


def test_blind_set_refuted_just_outside_the_boundary():
    from fovca_verify import Params
    from fovca_verify.symbolic.prop1 import certify_blind_set, rho_boundary

    res = certify_blind_set(Params(rho=present(rho_boundary(Params().alpha_s))[0] - 1e-9))
    assert res.proof.outcome == "refuted" and not res.certified and res.certificate is None
