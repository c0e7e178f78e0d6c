"""Lemmas: the barrier (eqs. 9–10), the blind cone (Prop. 1), the climb bound (eq. 12)."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import sympy as sp

from ..model.geometry import angle_between, barrier, in_field_of_view
from ..model.params import HALF_PI, Params
from . import symbols as sym
from .obligation import Evidence, Obligation, Status
from .tools import (
    SignFact,
    cross_check,
    exact,
    exact_sign,
    open_interval_of,
    require_identity,
    require_sign,
    sympy_step,
)

__all__ = [
    "LSAT_VERTICES",
    "OBLIGATIONS",
    "beta_expr",
    "beta_statement",
    "check_beta",
    "check_cone",
    "check_lsat",
    "cone_instance",
    "cone_statement",
    "f_ramp",
    "lsat_expr",
    "lsat_instance",
    "lsat_statement",
]

# -- L-beta ------------------------------------------------------------------------------------


def f_ramp(arg: sp.Expr) -> sp.Expr:
    r"""The ramp ``f(a) = 3 a^2 - 2 a^3`` (eq. 10).

    .. math::

        f(a) = 3 a^2 - 2 a^3
    """
    return 3 * arg**2 - 2 * arg**3


def beta_expr(arg: sp.Expr) -> sp.Piecewise:
    r"""The barrier ``beta(a)`` (eq. 9): 0 below 0, ``f(a)`` on ``[0, 1)``, 1 above.

    .. math::

        \beta(a) = \begin{cases} 0 & a < 0 \\ f(a) & 0 \le a < 1 \\ 1 & a \ge 1 \end{cases}
    """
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
    second = sp.diff(f, x, 2).subs(x, 0)
    drift = _barrier_matches_code()
    steps = (
        sympy_step(
            "continuity",
            lambda: require_identity(f.subs(x, 0), 0, "f(0) = 0 = beta(0-)"),
            lambda: require_identity(f.subs(x, 1), 1, "f(1) = 1 = beta(1+)"),
        ),
        sympy_step(
            "c1",
            lambda: require_identity(df.subs(x, 0), 0, "f'(0) = 0"),
            lambda: require_identity(df.subs(x, 1), 0, "f'(1) = 0"),
        ),
        sympy_step(
            "monotone",
            lambda: require_identity(df, 6 * x * (1 - x), "f' factors"),
            lambda: require_sign(SignFact(sp.Lambda(x, 6 * x * (1 - x)), sp.Interval.open(0, 1))),
        ),
        sympy_step(
            "range",
            lambda: require_identity(f, x**2 * (3 - 2 * x), "f factors"),
            lambda: require_sign(SignFact(sp.Lambda(x, 3 - 2 * x), sp.Interval(0, 1))),
            lambda: require_identity(1 - f, (1 - x) ** 2 * (1 + 2 * x), "1 - f factors"),
            lambda: require_sign(SignFact(sp.Lambda(x, 1 + 2 * x), sp.Interval(0, 1))),
        ),
        cross_check(
            "code", f"geometry.barrier = eqs. 9-10 on 405 points (max diff {drift:.1e})",
            drift <= 1e-12, {"code_max_diff": drift},
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        f"f(0)=0, f(1)=1, f'(0)=f'(1)=0, f'=6a(1-a)>0 on (0,1), f=a^2(3-2a), "
        f"1-f=(1-a)^2(1+2a): continuous, C^1, increasing, in [0,1]; not C^2 "
        f"(f''(0)={second}); code matches (max diff {drift:.1e})",
        {"second_derivative_at_0": int(second), "code_max_diff": drift},
        steps,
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
    aperture = sp.Lambda(sym.x, sp.pi - 2 * (sym.x - sp.pi / 2))
    mismatches = _cone_matches_code(Params())
    steps = (
        sympy_step(
            "bearing",
            lambda: require_identity(
                sp.diff(sp.acos(-y) + sp.acos(y), y), 0, "d/dy (acos(-y) + acos(y)) = 0 on (-1, 1)"
            ),
            lambda: require_identity(
                (sp.acos(-y) + sp.acos(y)).subs(y, 0), sp.pi, "so angle(h, -n) = pi - angle(h, n)"
            ),
        ),
        sympy_step(
            "aperture",
            lambda: require_identity(
                2 * (sp.pi - sym.alpha_s), sp.pi - 2 * (sym.alpha_s - sp.pi / 2), "aperture"
            ),
            # Aperture in (0, pi) exactly when pi/2 < alpha_s < pi.
            lambda: require_sign(SignFact(aperture, sp.Interval.open(sp.pi / 2, sp.pi))),
        ),
        cross_check(
            "code", f"geometry.in_field_of_view agrees with the cone on 2000 samples "
            f"({mismatches} mismatches)", mismatches == 0, {"code_mismatches": mismatches},
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "lambda_ij = pi - angle(h_i, n): blind iff angle(h_i, n) < pi - alpha_s; aperture "
        "2(pi - alpha_s) = pi - 2(alpha_s - pi/2), in (0, pi) for alpha_s in (pi/2, pi); "
        "in_field_of_view agrees on 2000 samples",
        {"code_mismatches": mismatches},
        steps,
    )


def cone_instance(params: Params) -> Evidence:
    """The aperture at ``params``, decided exactly by sympy; the code cross-checked."""
    aperture = sp.pi - 2 * (exact(params.alpha_s) - sp.pi / 2)
    signs = (exact_sign(aperture), exact_sign(sp.pi - aperture))
    ok = signs == (1, 1)
    mismatches = _cone_matches_code(params)
    status = Status.PROVED if ok else (Status.INCONCLUSIVE if None in signs else Status.REFUTED)
    return Evidence(
        status,
        f"aperture {math.degrees(float(aperture)):.4g} deg "
        + ("(a cone behind the aircraft)" if ok else "(not a cone of blind directions behind)"),
        {"aperture": float(aperture), "code_mismatches": mismatches},
        (cross_check("code-at-values", f"{mismatches} mismatches on 2000 samples",
                     mismatches == 0),),
    )  # fmt: skip


# -- L-lsat ------------------------------------------------------------------------------------


def lsat_expr(speed: sp.Expr = sym.v) -> sp.Expr:
    r"""``l_sat = v sin(alpha_s - pi/2 - rho)`` (eq. 12), written with ``a = alpha_s - pi/2``.

    .. math::

        l_{sat} = v \sin(a - \rho), \qquad a = \alpha_s - \frac{\pi}{2}
    """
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
    drift = _lsat_matches_code()
    steps = (
        sympy_step(
            "positive",
            lambda: f"a - rho in {open_interval_of(a - rho, LSAT_VERTICES)}",
            lambda: require_sign(
                SignFact(sp.Lambda(x, sp.sin(x)), open_interval_of(a - rho, LSAT_VERTICES))
            ),
        ),
        sympy_step(
            "below-sin-a",
            lambda: require_identity(
                sp.sin(a) - sp.sin(a - rho), 2 * sp.cos(a - rho / 2) * sp.sin(rho / 2),
                "difference",
            ),
            lambda: require_sign(
                SignFact(sp.Lambda(x, sp.cos(x)), open_interval_of(a - rho / 2, LSAT_VERTICES))
            ),
            lambda: require_sign(
                SignFact(sp.Lambda(x, sp.sin(x)), open_interval_of(rho / 2, LSAT_VERTICES))
            ),
        ),
        cross_check(
            "code", f"Params.l_sat = eq. 12 on 300 random (alpha_s, rho, v) (max diff "
            f"{drift:.1e})", drift <= 1e-12, {"code_max_diff": drift},
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "sin(a-rho) > 0 on a-rho in (0,pi/2); sin a - sin(a-rho) = 2cos(a-rho/2)sin(rho/2) > 0 "
        f"(a = alpha_s - pi/2, alpha_s = pi by continuity); Params.l_sat matches "
        f"(max diff {drift:.1e})",
        {"code_max_diff": drift},
        steps,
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
    """Eq. (12) at one parameter set, decided exactly by sympy; the model's ``l_sat`` too."""
    a, rho = exact(params.alpha_s) - sp.pi / 2, exact(params.rho)
    lower = exact_sign(sp.sin(a - rho))
    upper = exact_sign(sp.sin(a) - sp.sin(a - rho))
    ratio = params.l_sat(1.0)
    lower_ok, upper_ok = lower == 1, upper == 1
    holds = lower_ok and upper_ok
    undecided = None in (lower, upper)
    status = Status.PROVED if holds else (Status.INCONCLUSIVE if undecided else Status.REFUTED)
    return Evidence(
        status,
        f"l_sat/v = {float(sp.sin(a - rho)):.6g} vs sin(alpha_s - pi/2) = {float(sp.sin(a)):.6g}: "
        + ("0 < l_sat < v sin(alpha_s - pi/2)" if holds else "eq. 12 fails"),
        {"l_sat_over_v": ratio, "sin_a": float(sp.sin(a)), "lower_holds": lower_ok,
         "upper_holds": upper_ok},
        (cross_check("code-at-values", f"Params.l_sat(1) = {ratio:.6g}",
                     abs(ratio - max(float(sp.sin(a - rho)), 0.0)) <= 1e-12),),
    )  # fmt: skip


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
