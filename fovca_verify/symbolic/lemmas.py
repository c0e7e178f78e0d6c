"""Lemmas: the barrier (eqs. 9–10), the blind cone (Prop. 1), the climb bound (eq. 12)."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import sympy as sp

from ..geometry import angle_between, barrier, in_field_of_view
from ..params import HALF_PI, Params
from . import symbols as sym
from .obligation import Evidence, Obligation, Status
from .tools import ProofError, SignFact, open_interval_of, require_identity, require_sign

# -- L-beta ------------------------------------------------------------------------------------


def f_ramp(arg: sp.Expr) -> sp.Expr:
    """The ramp ``f(a) = 3 a^2 - 2 a^3`` (eq. 10)."""
    return 3 * arg**2 - 2 * arg**3


def beta_expr(arg: sp.Expr) -> sp.Piecewise:
    """The barrier ``beta(a)`` (eq. 9): 0 below 0, ``f(a)`` on ``[0, 1)``, 1 above."""
    return sp.Piecewise((0, arg < 0), (f_ramp(arg), arg < 1), (1, True))


def beta_statement() -> sp.Expr:
    """beta is continuous and C^1, nondecreasing and in [0, 1] (eqs. 9–10)."""
    x = sym.x
    return sp.And(
        sp.Eq(f_ramp(sp.Integer(0)), 0),
        sp.Eq(f_ramp(sp.Integer(1)), 1),
        sp.Eq(sp.diff(f_ramp(x), x).subs(x, 0), 0),
        sp.Eq(sp.diff(f_ramp(x), x).subs(x, 1), 0),
    )


def _barrier_matches_code(samples: int = 400) -> float:
    """Max difference between the lambdified eq. (9)–(10) and ``geometry.barrier``."""
    numeric = sp.lambdify(sym.x, beta_expr(sym.x), "numpy")
    xs = np.concatenate([np.linspace(-0.5, 1.5, samples), [0.0, 1.0, 0.5, -1e-12, 1 - 1e-12]])
    return float(np.max(np.abs(np.array([numeric(x) for x in xs]) - barrier(xs))))


@cache
def check_beta() -> Evidence:
    """Prove eqs. (9)–(10): beta continuous, C^1, monotone, with values in [0, 1]."""
    x = sym.x
    f = f_ramp(x)
    df = sp.diff(f, x)
    steps = [
        require_identity(f.subs(x, 0), 0, "f(0) = 0 = beta(0-): continuous at 0"),
        require_identity(f.subs(x, 1), 1, "f(1) = 1 = beta(1+): continuous at 1"),
        require_identity(df.subs(x, 0), 0, "f'(0) = 0: C^1 at 0"),
        require_identity(df.subs(x, 1), 0, "f'(1) = 0: C^1 at 1"),
        require_identity(df, 6 * x * (1 - x), "f' factors"),
        require_sign(SignFact(sp.Lambda(x, 6 * x * (1 - x)), sp.Interval.open(0, 1))),
        require_identity(f, x**2 * (3 - 2 * x), "f factors"),
        require_sign(SignFact(sp.Lambda(x, 3 - 2 * x), sp.Interval(0, 1))),
        require_identity(1 - f, (1 - x) ** 2 * (1 + 2 * x), "1 - f factors"),
        require_sign(SignFact(sp.Lambda(x, 1 + 2 * x), sp.Interval(0, 1))),
    ]
    second = sp.diff(f, x, 2).subs(x, 0)
    drift = _barrier_matches_code()
    if drift > 1e-12:
        raise ProofError(f"geometry.barrier differs from eqs. 9-10 by {drift}")
    return Evidence(
        Status.PROVED,
        f"f(0)=0, f(1)=1, f'(0)=f'(1)=0, f'=6a(1-a)>0 on (0,1), f=a^2(3-2a), "
        f"1-f=(1-a)^2(1+2a): continuous, C^1, increasing, in [0,1]; not C^2 "
        f"(f''(0)={second}); code matches (max diff {drift:.1e})",
        {"steps": steps, "second_derivative_at_0": int(second), "code_max_diff": drift},
    )


# -- L-cone ------------------------------------------------------------------------------------


def cone_statement() -> sp.Expr:
    """The blind cone (Prop. 1 proof): aperture ``2 (pi - alpha_s) = pi - 2 (alpha_s - pi/2)``.

    With ``n`` the unit vector from j to i, ``lambda_ij = angle(h_i, -n) = pi - angle(h_i, n)``,
    so ``lambda_ij > alpha_s`` iff ``angle(h_i, n) < pi - alpha_s``: a right circular cone
    about ``n`` with half-angle ``pi - alpha_s``.
    """
    return sp.Eq(2 * (sp.pi - sym.alpha_s), sp.pi - 2 * (sym.alpha_s - sp.pi / 2))


def _cone_matches_code(params: Params, samples: int = 2000) -> int:
    """Disagreements between the cone test and ``geometry.in_field_of_view`` (seeded)."""
    rng = np.random.default_rng(1)
    n = rng.normal(size=(samples, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    th = rng.uniform(-math.pi, math.pi, samples)
    h = np.stack([np.cos(th), np.sin(th), np.zeros(samples)], axis=1)
    lam = angle_between(h, -n)  # bearing of j seen from i: direction q_j - q_i = -n
    blind_code = ~in_field_of_view(lam, params)
    in_cone = angle_between(h, n) < math.pi - params.alpha_s
    tie = np.abs(angle_between(h, n) - (math.pi - params.alpha_s)) < 1e-9
    return int(np.sum((blind_code != in_cone) & ~tie))


@cache
def check_cone() -> Evidence:
    """Prove the aperture of the blind cone ``pi - 2 (alpha_s - pi/2)`` (Prop. 1)."""
    y = sp.Symbol("y", real=True)
    steps = [
        require_identity(
            sp.diff(sp.acos(-y) + sp.acos(y), y), 0, "d/dy (acos(-y) + acos(y)) = 0 on (-1, 1)"
        ),
        require_identity(
            (sp.acos(-y) + sp.acos(y)).subs(y, 0), sp.pi, "so angle(h, -n) = pi - angle(h, n)"
        ),
        require_identity(
            2 * (sp.pi - sym.alpha_s), sp.pi - 2 * (sym.alpha_s - sp.pi / 2), "aperture"
        ),
    ]
    # Aperture in (0, pi) exactly when pi/2 < alpha_s < pi.
    aperture = sp.Lambda(sym.x, sp.pi - 2 * (sym.x - sp.pi / 2))
    steps.append(require_sign(SignFact(aperture, sp.Interval.open(sp.pi / 2, sp.pi))))
    mismatches = _cone_matches_code(Params())
    if mismatches:
        raise ProofError(f"in_field_of_view disagrees with the cone on {mismatches} samples")
    return Evidence(
        Status.PROVED,
        "lambda_ij = pi - angle(h_i, n): blind iff angle(h_i, n) < pi - alpha_s; aperture "
        "2(pi - alpha_s) = pi - 2(alpha_s - pi/2), in (0, pi) for alpha_s in (pi/2, pi); "
        "in_field_of_view agrees on 2000 samples",
        {"steps": steps, "code_mismatches": mismatches},
    )


def cone_instance(params: Params) -> Evidence:
    aperture = math.pi - 2 * (params.alpha_s - HALF_PI)
    ok = 0 < aperture < math.pi
    mismatches = _cone_matches_code(params)
    return Evidence(
        Status.CERTIFIED if ok and not mismatches else Status.REFUTED,
        f"aperture {math.degrees(aperture):.4g} deg "
        + ("(a cone behind the aircraft)" if ok else "(not a cone of blind directions behind)"),
        {"aperture": aperture, "code_mismatches": mismatches},
    )


# -- L-lsat ------------------------------------------------------------------------------------


def lsat_expr(speed: sp.Expr = sym.v) -> sp.Expr:
    """``l_sat = v sin(alpha_s - pi/2 - rho)`` (eq. 12), written with ``a = alpha_s - pi/2``."""
    return speed * sp.sin(sym.a - sym.rho_pos)


def lsat_statement() -> sp.Expr:
    """``0 < l_sat < v sin(alpha_s - pi/2)`` under ``0 < rho < alpha_s - pi/2`` (eq. 12)."""
    return sp.And(lsat_expr() > 0, lsat_expr() < sym.v * sp.sin(sym.a))


# The hypothesis polytope 0 < rho < a < pi/2 (alpha_s < pi), by its vertices.
LSAT_VERTICES = (
    {sym.a: 0, sym.rho_pos: 0},
    {sym.a: sp.pi / 2, sym.rho_pos: 0},
    {sym.a: sp.pi / 2, sym.rho_pos: sp.pi / 2},
)


@cache
def check_lsat() -> Evidence:
    """Prove eq. (12): ``0 < l_sat < v sin(alpha_s - pi/2)`` for ``0 < rho < alpha_s - pi/2``.

    ``sin(a - rho) > 0`` as ``a - rho`` lies in ``(0, pi/2)``, and
    ``sin a - sin(a - rho) = 2 cos(a - rho/2) sin(rho/2)`` with both factors positive.
    """
    a, rho = sym.a, sym.rho_pos
    x = sym.x
    steps = [
        f"a - rho in {open_interval_of(a - rho, LSAT_VERTICES)}",
        require_sign(SignFact(sp.Lambda(x, sp.sin(x)), open_interval_of(a - rho, LSAT_VERTICES))),
        require_identity(
            sp.sin(a) - sp.sin(a - rho), 2 * sp.cos(a - rho / 2) * sp.sin(rho / 2), "difference"
        ),
        f"a - rho/2 in {open_interval_of(a - rho / 2, LSAT_VERTICES)}",
        require_sign(
            SignFact(sp.Lambda(x, sp.cos(x)), open_interval_of(a - rho / 2, LSAT_VERTICES))
        ),
        require_sign(SignFact(sp.Lambda(x, sp.sin(x)), open_interval_of(rho / 2, LSAT_VERTICES))),
    ]
    drift = _lsat_matches_code()
    if drift > 1e-12:
        raise ProofError(f"Params.l_sat differs from eq. 12 by {drift}")
    return Evidence(
        Status.PROVED,
        "sin(a-rho) > 0 on a-rho in (0,pi/2); sin a - sin(a-rho) = 2cos(a-rho/2)sin(rho/2) > 0 "
        f"(a = alpha_s - pi/2, alpha_s = pi by continuity); Params.l_sat matches "
        f"(max diff {drift:.1e})",
        {"steps": steps, "code_max_diff": drift},
    )


def _lsat_matches_code(samples: int = 300) -> float:
    numeric = sp.lambdify((sym.v, sym.a, sym.rho_pos), lsat_expr(), "math")
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(samples):
        alpha = rng.uniform(HALF_PI + 1e-3, math.pi)
        rho = rng.uniform(1e-4, alpha - HALF_PI)
        speed = rng.uniform(0.1, 2.0)
        p = Params(alpha_s=alpha, rho=rho)
        worst = max(worst, abs(p.l_sat(speed) - numeric(speed, alpha - HALF_PI, rho)))
    return worst


def lsat_instance(params: Params) -> Evidence:
    """Eq. (12) at one parameter set, with the model's ``l_sat`` (``Params.l_sat``)."""
    from .prop1 import sine_ball

    ratio = params.l_sat(1.0)
    upper = math.sin(params.alpha_s - HALF_PI)
    a_rho = sine_ball(params.alpha_s - HALF_PI - params.rho)
    lower_ok = ratio > 0 and a_rho > 0
    upper_ok = bool(sine_ball(params.alpha_s - HALF_PI) - a_rho > 0)
    holds = lower_ok and upper_ok
    return Evidence(
        Status.CERTIFIED if holds else Status.REFUTED,
        f"l_sat/v = {ratio:.6g} vs sin(alpha_s - pi/2) = {upper:.6g}: "
        + ("0 < l_sat < v sin(alpha_s - pi/2)" if holds else "eq. 12 fails"),
        {"l_sat_over_v": ratio, "sin_a": upper, "lower_holds": lower_ok, "upper_holds": upper_ok},
    )


OBLIGATIONS = (
    Obligation(
        "L-beta", "eqs. (9)-(10)",
        "beta from f(a)=3a^2-2a^3 is continuous, C^1, monotone, in [0,1]",
        beta_statement, (), check_beta,
    ),
    Obligation(
        "L-cone", "Prop. 1 proof, eq. (3)", "blind cone of j has aperture pi - 2(alpha_s - pi/2)",
        cone_statement, ("fov-wider-than-hemisphere",), check_cone, cone_instance,
    ),
    Obligation(
        "L-lsat", "eq. (12)", "0 < l_sat < v sin(alpha_s - pi/2) under 0 < rho < alpha_s - pi/2",
        lsat_statement,
        ("fov-wider-than-hemisphere", "margin-angle-positive", "margin-angle-below-fov"),
        check_lsat, lsat_instance,
    ),
)  # fmt: skip
