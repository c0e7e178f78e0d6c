"""P1-boundary and P1-alpha: where Prop. 1 stops being true (eqs. 12-13, Sec. II)."""

from __future__ import annotations

import math
from functools import cache

import sympy as sp
from flint import ctx

from ...model.params import HALF_PI, Params, rho_boundary
from .. import symbols as sym
from ..obligation import Evidence, Status
from ..tools import (
    SignFact,
    cross_check,
    exact,
    exact_sign,
    require_identity,
    require_sign,
    sympy_step,
)
from .blind_pair import p1_instance
from .numbers import margin_sign
from .statements import margin_expr, rho_boundary_expr

__all__ = ["boundary_instance", "check_alpha", "check_boundary"]

# -- P1-boundary: where Prop. 1 stops being true ---------------------------------------------------


@cache
def check_boundary() -> Evidence:
    """Derive ``rho* = a - asin(tan a)`` (Prop. 1 fails for ``rho`` just below it) and test it.

    Symbolic: ``m*(rho) = v (sin a - sin(a - rho) cos a)`` vanishes at ``rho*`` and increases
    with ``rho`` while ``a - rho in (-pi/2, pi/2)``; for ``tan a >= 1`` it never goes negative.
    Cross-checks for the Sec. VI ``alpha_s``: a certified bisection on the arb sign of ``m*``
    finds the same root; just inside it P1 is certified, just outside it is refuted by a
    re-checked witness. (``alpha_s <= pi/2``: see P1-alpha.)
    """
    a, rho, x = sym.a, sym.rho, sym.x
    m = sym.v * (sp.sin(a) - sp.sin(a - rho) * sp.cos(a))
    params = Params()
    low, high = rho_boundary(params.alpha_s) or (math.nan, math.nan)
    bis = _bisect_boundary(params)
    eps = 1e-6
    inside = p1_instance(params.replace(rho=low + eps))
    outside = p1_instance(params.replace(rho=low - eps))
    either_side = inside.status is Status.CERTIFIED and outside.status is Status.REFUTED
    steps = (
        sympy_step("root", lambda: require_identity(m.subs(rho, rho_boundary_expr()), 0,
                                                    "m*(rho*) = 0")),
        sympy_step(
            "monotone",
            lambda: require_identity(sp.diff(m, rho), sym.v * sp.cos(a - rho) * sp.cos(a),
                                     "dm*/drho"),
            lambda: require_sign(SignFact(sp.Lambda(x, sp.cos(x)),
                                          sp.Interval.open(-sp.pi / 2, sp.pi / 2))),
            hence="dm*/drho > 0 while a - rho in (-pi/2, pi/2) (cos a > 0 too): m* < 0 just "
            "below rho*, > 0 just above",
        ),
        sympy_step(
            "wide-fov",
            lambda: require_identity(sp.sin(a) - sp.cos(a), sp.cos(a) * (sp.tan(a) - 1),
                                     "sin a - cos a = cos a (tan a - 1)"),
            lambda: require_sign(SignFact(sp.Lambda(x, 1 - sp.sin(x)), sp.S.Reals,
                                          strict=False)),
            hence="m*/v = sin a - sin(a - rho) cos a >= sin a - cos a >= 0 when tan a >= 1 "
            "(alpha_s >= 135 deg)",
        ),
        cross_check("bisection", f"arb-sign bisection root {bis:.15g} vs rho* {low:.15g}",
                    abs(bis - low) <= 1e-12, {"bisection": bis}),
        cross_check("either-side", f"P1 at rho* + 1e-6: {inside.status}, at rho* - 1e-6: "
                    f"{outside.status}", either_side),
    )  # fmt: skip
    table = {f"{deg:g}": (math.degrees(b[0]) if (b := rho_boundary(math.radians(deg))) else None)
             for deg in (91, 95, 100, 110, 120, 130, 135)}  # fmt: skip
    return Evidence(
        Status.PROVED,
        f"P1 holds iff l_sat <= v tan(alpha_s - pi/2); rho* = a - asin(tan a) = "
        f"{math.degrees(low):.6g} deg = {low:.12g} rad for alpha_s = 110 deg (paper's rho > 0 "
        f"not tight; also holds for rho <= {math.degrees(high):.5g} deg); at rho* +- 1e-6: "
        f"{inside.status} / {outside.status}; no boundary for alpha_s >= 135 deg",
        {"rho_star": low, "rho_star_high": high, "bisection": bis,
         "rho_star_deg_by_alpha_deg": table, "inside": inside.details,
         "outside": outside.details},
        steps,
    )  # fmt: skip


def _bisect_boundary(params: Params, iterations: int = 80) -> float:
    """The root of ``m*(rho)`` by bisection on its certified arb sign, in ``[a - pi/2, 0]``."""
    lo, hi = params.alpha_s - HALF_PI - HALF_PI, 0.0
    saved = ctx.prec
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if margin_sign(params.replace(rho=mid)) > 0:
            hi = mid
        else:
            lo = mid
    ctx.prec = saved
    return hi


def boundary_instance(params: Params) -> Evidence:
    """The boundary at ``params``: the side of ``rho*`` against the exact sign of ``m*``.

    Both are decided by sympy on the exact parameter values; they must agree (``m* >= 0``
    exactly outside ``(rho*_high, rho*)``), else the derivation is refuted here. Whether
    Prop. 1 holds at these values is P1's verdict, not this one's.
    """
    a, rho = exact(params.alpha_s) - sp.pi / 2, exact(params.rho)
    sigma = sp.Max(sp.sin(a - rho), 0)
    margin_sign_exact = exact_sign(sp.sin(a) - sigma * sp.cos(a))
    wide = exact_sign(sp.tan(a) - 1)
    if wide is not None and wide >= 0:
        predicted: int | None = 1
        text = "no rho boundary for this alpha_s (tan a >= 1)"
        low = high = None
    else:
        low_x = a - sp.asin(sp.tan(a))
        high_x = a - sp.pi + sp.asin(sp.tan(a))
        between = (exact_sign(rho - high_x), exact_sign(low_x - rho))
        predicted = None if None in between else (-1 if between == (1, 1) else 1)
        low, high = float(low_x), float(high_x)
        side = {1: "inside", -1: "outside", None: "undecided against"}[predicted]
        text = (f"rho* = {low:.12g} rad ({math.degrees(low):.6g} deg) for this alpha_s: rho = "
                f"{params.rho:.12g} is {side} the region where P1 holds")  # fmt: skip
    got = None if margin_sign_exact is None else (1 if margin_sign_exact >= 0 else -1)
    if predicted is None or got is None:
        status = Status.INCONCLUSIVE
    else:
        status = Status.PROVED if predicted == got else Status.REFUTED
    verdict = {1: "m* >= 0, P1 holds", -1: "m* < 0, P1 fails (see P1)", None: "m* undecided"}
    return Evidence(
        status,
        f"{text}; exact sign: {verdict[got]}"
        + ("" if status is not Status.REFUTED else " - disagrees with rho*"),
        {
            "rho_star": low,
            "rho_star_high": high,
            "inside": predicted == 1,
            "margin_sign": margin_sign_exact,
        },
    )


# -- P1-alpha: is alpha_s > pi/2 tight? ------------------------------------------------------


@cache
def check_alpha() -> Evidence:
    """For ``rho >= 0`` Prop. 1 holds iff ``alpha_s >= pi/2``: the paper's bound is tight.

    ``alpha_s < pi/2``: ``s = sin a < 0`` and on the tight states of P1-reduction
    (``c in (s, 0)``) the share ``v c - L sqrt(1 - c^2)`` is negative; ``alpha_s = pi/2``:
    ``l_sat = 0`` and ``m* = 0`` (not attained: the range still grows); ``alpha_s > pi/2``:
    ``sigma = max(sin(a - rho), 0) <= sin a`` (L-lsat; ``Params.climb_sine`` for
    ``rho >= a``) so ``m*/v >= sin a (1 - cos a) > 0``.
    """
    x = sym.x
    base = Params()
    below = p1_instance(base.replace(alpha_s=HALF_PI - 1e-3))
    above = p1_instance(base.replace(alpha_s=HALF_PI + 1e-3))
    either_side = below.status is Status.REFUTED and above.status is Status.CERTIFIED
    climbs = [Params(rho=r).climb_sine for r in (0.0, 0.2, 0.35, 0.5, 1.0, 3.0)]
    model_ok = all(
        abs(cs - max(math.sin(base.alpha_s - HALF_PI - r), 0.0)) <= 1e-15
        for cs, r in zip(climbs, (0.0, 0.2, 0.35, 0.5, 1.0, 3.0), strict=True)
    )
    steps = (
        sympy_step(
            "below",
            lambda: require_sign(SignFact(sp.Lambda(x, -sp.sin(x)),
                                          sp.Interval.open(-sp.pi / 2, 0))),
            lambda: require_sign(SignFact(sp.Lambda(x, -x), sp.Interval.open(-1, 0))),
            hence="a < 0: s = sin a < 0, and for c in (s, 0) the tight share "
            "phi(c) = v c - L sqrt(1-c^2) < 0",
        ),
        sympy_step(
            "at",
            lambda: require_identity(margin_expr().subs({sym.L: 0, sym.a: 0}), 0,
                                     "a = 0, l_sat = 0: m* = 0"),
        ),
        sympy_step(
            "above",
            lambda: require_identity(
                margin_expr().subs(sym.L, sym.v * sp.sin(sym.a)),
                sym.v * sp.sin(sym.a) * (1 - sp.cos(sym.a)), "m* at sigma = sin a",
            ),
            lambda: require_sign(SignFact(sp.Lambda(x, sp.sin(x) * (1 - sp.cos(x))),
                                          sp.Interval.open(0, sp.pi / 2))),
            lambda: require_sign(SignFact(sp.Lambda(x, sp.cos(x)), sp.Interval.open(0, sp.pi / 2))),
            lambda: require_identity(sp.diff(margin_expr(), sym.L), -sp.cos(sym.a), "dm*/dL"),
            hence="m* decreases in L = sigma v (cos a > 0) and sigma <= sin a (L-lsat; 0 for "
            "rho >= a): m* >= v sin a (1 - cos a) > 0",
        ),
        cross_check("model", "Params.climb_sine = max(sin(a - rho), 0) on 6 rho in [0, 3]",
                    model_ok, {"climb_sines": climbs}),
        cross_check("either-side", f"P1 at alpha_s = pi/2 -+ 1e-3, rho = 5 deg: "
                    f"{below.status} / {above.status}", either_side),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        f"alpha_s = pi/2 -+ 1e-3 with rho = 5 deg: {below.status} / {above.status}; "
        "tight (for rho < 0 the alpha_s bound moves up: sin(a - rho) = tan a)",
        {"below": below.details, "above": above.details},
        steps,
    )
