"""Tolerances the proofs absorb beyond the paper's ideal world, derived exactly.

The paper's guarantee assumes exact bearings, no wind and an unbounded turn rate. Three
derived statements say how much of each the proofs themselves absorb (what the search
measures with the disturbance knobs is a separate question):

``T-bearing``
    Prop. 1 under a bearing error ``|lam_sensed - lam| <= delta``: an aircraft that *sees*
    the other outside its field of view has ``lam > alpha_s - delta``, so ``c > sin(a - delta)``
    (``a = alpha_s - pi/2``) and i's share of the range rate is at least
    ``m*(delta) = v sin(a - delta) - L cos(a - delta)`` (P1-reduction with the blind set
    widened; ``L = l_sat`` of eq. 12 does not depend on sensing). It is ``>= 0`` iff
    ``delta <= delta* = a - atan(L / v)``.
    The property ``sensed-blind-approach`` (:mod:`fovca_verify.engines.properties`) monitors this
    statement along a run.
``T-wind``
    A wind adds ``w(q, t)`` to every ground velocity (eq. 1). Uniform in space (any time
    profile), it cancels in ``n . (qdot_i - qdot_j)``: Prop. 1 holds unchanged. A wind field
    whose values at the two aircraft differ by ``Delta w`` costs at most ``|Delta w|`` of the
    range rate, so Prop. 1 holds while ``|Delta w| < 2 m*``.
``T-wind-tight``
    The toolkit's adversarial wind (:mod:`fovca_verify.model.disturbance`) keeps each horizontal
    component of each aircraft's wind within ``+-b``, so ``Delta w`` has components within
    ``+-2b`` and ``n . Delta w >= -2 b (|n_x| + |n_y|) >= -2 sqrt(2) b cos e`` (``e`` the
    elevation of ``n``). T-wind spends ``|Delta w| <= 2 sqrt(2) b`` against the infimum of
    the kinematic part, reached at ``|sin e| = cos a``; the two are not reached together. The
    exact boundary is the smallest ``b`` at which some elevation closes the range:
    ``b* = v_plus / sqrt(2) min_s (sin a - sigma s) / sqrt(1 - s^2)`` over ``s = |sin e| in
    [0, cos a]``, at ``s = min(sigma / sin a, cos a)``: ``b* = v_plus sqrt(sin^2 a -
    sigma^2) / sqrt(2)`` when ``sigma <= sin a cos a``. Certified on its safe side (a
    certificate at ``b*`` less a relative ``1e-3``) and refuted just beyond it (a witness at
    ``b*`` plus ``1e-3``, run through the kernel).
``T-umax``
    With ``|u| <= u_max`` the turn over ``Delta t = R / v_max`` (eq. 20) is at most
    ``u_max R / v_max``: eq. 23's turn of ``pi`` needs ``R >= pi v_max / u_max``, and fails
    for every finite ``u_max`` as ``R -> 0``. Started where both aircraft are fully sensed
    (a gap ``2R = R_a``, eq. 7), the turn of ``pi`` needs ``u_max >= 2 pi v_max / R_a``.
"""

from __future__ import annotations

import math
from fractions import Fraction
from functools import cache
from typing import Any

import numpy as np
import sympy as sp

from ..engines.kernel import simulate_batch
from ..model.geometry import wrap_angle
from ..model.params import HALF_PI, Params
from ..model.scenarios import Scenario
from ..model.world import IDEAL
from . import symbols as sym
from .certificate import Attempt, attempt
from .obligation import Evidence, Obligation, Status
from .prop1 import (
    P1_HYPOTHESES,
    E,
    blind_domain_expr,
    blind_exact_params,
    blind_root,
    blind_state,
    infimum_per_speed,
    reachable_climb,
    share_per_speed_expr,
)
from .tools import (
    SignFact,
    cross_check,
    require_identity,
    require_sign,
    require_true,
    sympy_step,
)

__all__ = [
    "OBLIGATIONS",
    "WIND_SLACK",
    "bearing_instance",
    "bearing_margin_expr",
    "bearing_statement",
    "bearing_tolerance",
    "bearing_tolerance_expr",
    "certify_wind_component",
    "check_bearing",
    "check_turn_rate",
    "check_wind",
    "check_wind_component",
    "delta",
    "sigma",
    "turn_rate_instance",
    "turn_rate_needed",
    "turn_rate_statement",
    "u_max",
    "wind_component_instance",
    "wind_component_point",
    "wind_component_statement",
    "wind_component_tolerance",
    "wind_instance",
    "wind_share_expr",
    "wind_statement",
    "wind_tolerance",
    "wind_witness",
    "witness_margin",
]

delta = sp.Symbol("delta", nonnegative=True)
"""A bound on the bearing error, radians."""
sigma = sp.Symbol("sigma", nonnegative=True)
"""``L / v = sin(a - rho)``, the vertical-speed bound per unit speed (eq. 12)."""
u_max = sp.Symbol("u_max", positive=True)
"""A bound on the turn rate ``|u|``, rad/s."""


# -- T-bearing -----------------------------------------------------------------------------------


def bearing_margin_expr() -> sp.Expr:
    """``m*(delta) / v = sin(a - delta) - sigma cos(a - delta)``: Prop. 1's infimum per unit
    speed when the blind set is widened by a bearing error ``delta``."""
    return sp.sin(sym.a - delta) - sigma * sp.cos(sym.a - delta)


def bearing_tolerance_expr() -> sp.Expr:
    """``delta* = a - atan(sigma)``: the largest bearing error Prop. 1 absorbs."""
    return sym.a - sp.atan(sigma)


def bearing_statement() -> sp.Expr:
    """``m*(delta) >= 0  <=>  delta <= a - atan(sigma)`` (for ``0 <= delta <= a``)."""
    return sp.Equivalent(sp.Ge(bearing_margin_expr(), 0), sp.Le(delta, bearing_tolerance_expr()))


def bearing_tolerance(params: Params) -> float:
    """``delta*`` at ``params`` (radians; <= 0 when Prop. 1 fails even without error)."""
    return params.alpha_s - HALF_PI - math.atan(reachable_climb(params, 2))


@cache
def check_bearing() -> Evidence:
    """Prove ``T-bearing``: Prop. 1 absorbs a bearing error up to ``a - atan(sigma)``."""
    b = sp.Symbol("b", real=True)  # a - delta, in [0, pi/2]
    tan_value = sp.Symbol("t", real=True)  # tan(a - delta), real where cos(a - delta) > 0
    star = bearing_tolerance_expr()
    params = Params()
    tol = bearing_tolerance(params)
    around = [infimum_per_speed(params, 2, tol + s) for s in (-1e-6, 0.0, 1e-6)]
    steps = (
        sympy_step(
            "widened-blind-set",
            lambda: require_identity(-sp.cos(sp.pi / 2 + sym.a - delta), sp.sin(sym.a - delta),
                                     "c > -cos(alpha_s - delta)"),
            hence="lam_sensed >= alpha_s and |lam_sensed - lam| <= delta give lam > alpha_s - "
            "delta, and -cos is increasing on [0, pi]: c > sin(a - delta)",
        ),
        sympy_step(
            "infimum",
            lambda: require_sign(SignFact(sp.Lambda(b, sp.cos(b)), sp.Interval(0, sp.pi / 2),
                                          strict=False)),
            hence="sqrt(1 - sin^2 b) = cos b on [0, pi/2], so phi(sin(a - delta)) = v sin(a - "
            "delta) - L cos(a - delta) (phi increasing on c >= 0: P1-reduction)",
        ),
        sympy_step(
            "threshold",
            lambda: require_identity(
                bearing_margin_expr().subs(sym.a, b + delta), sp.cos(b) * (sp.tan(b) - sigma),
                "m*(delta)/v at a - delta = b",
            ),
            lambda: require_identity(sp.diff(sp.tan(sym.a - delta), delta),
                                     -(1 + sp.tan(sym.a - delta) ** 2), "d/d delta tan(a - delta)"),
            lambda: require_true((-(1 + tan_value**2)).is_negative, "-(1 + tan^2) < 0"),
            lambda: require_identity(sp.tan(sym.a - star), sigma, "tan(a - delta*)"),
            hence="with cos(a - delta) > 0 the sign is that of tan(a - delta) - sigma, "
            "decreasing in delta and 0 at delta* = a - atan(sigma)",
        ),
        cross_check(
            "code", f"Sec. VI: delta* = {math.degrees(tol):.4f} deg; m*/v with the blind set "
            f"widened by delta* -+ 1e-6: {around[0]:.2e}, {around[1]:.1e}, {around[2]:.2e}",
            around[0] > 0.0 > around[2] and abs(around[1]) < 1e-12,
            {"delta_star": tol, "margins_around": around},
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        f"a bearing error up to delta* = a - atan(l_sat/v) keeps Prop. 1 (the blind set widens "
        f"to lam > alpha_s - delta, the infimum becomes v sin(a - delta) - l_sat cos(a - delta)"
        f"); Sec. VI: delta* = {math.degrees(tol):.4f} deg",
        {"delta_star": tol, "delta_star_deg": math.degrees(tol)},
        steps,
    )


def bearing_instance(params: Params) -> Evidence:
    """``delta*`` at ``params``: the formula is general; the value is these parameters'."""
    tol = bearing_tolerance(params)
    if tol <= 0.0:
        return Evidence(Status.PROVED, f"delta* = {math.degrees(tol):.4f} deg <= 0: no bearing "
                        "error is absorbed (Prop. 1 already fails or is tight)",
                        {"delta_star": tol})  # fmt: skip
    return Evidence(Status.PROVED, f"delta* = {math.degrees(tol):.4f} deg", {"delta_star": tol})


# -- T-wind --------------------------------------------------------------------------------------


def wind_statement() -> sp.Expr:
    """``n . ((qdot_i + w) - (qdot_j + w)) = n . (qdot_i - qdot_j)`` for a uniform wind ``w``."""
    n, vi, vj, w = (sp.Matrix(sp.symbols(f"{x}_1:4", real=True)) for x in ("n", "p", "s", "w"))
    return sp.Eq(n.dot((vi + w) - (vj + w)), n.dot(vi - vj))


def wind_tolerance(params: Params) -> float:
    """``2 m*`` at ``params``: the largest wind difference between two aircraft that Prop. 1
    absorbs (two aircraft at ``v = v_plus``; <= 0: none)."""
    return 2.0 * params.v_plus * infimum_per_speed(params, 2)


@cache
def check_wind() -> Evidence:
    """Prove ``T-wind``: a uniform wind changes no range rate; a wind difference ``Delta w``
    between the two aircraft costs at most ``|Delta w|`` of it."""
    n, vi, vj, w, wj = (sp.Matrix(sp.symbols(f"{x}_1:4", real=True))
                        for x in ("n", "p", "s", "w", "m"))  # fmt: skip
    rate = n.dot(vi - vj)
    tol = wind_tolerance(Params())
    steps = (
        sympy_step(
            "uniform",
            lambda: require_identity(n.dot((vi + w) - (vj + w)), rate, "uniform wind"),
            hence="the range rate, hence Prop. 1's statement, is unchanged (any time profile)",
        ),
        sympy_step(
            "field",
            lambda: require_identity(n.dot((vi + w) - (vj + wj)), rate + n.dot(w - wj),
                                     "range rate with w_i, w_j"),
            lambda: require_identity(
                (w - wj).dot(w - wj) - n.dot(w - wj) ** 2,
                (w - wj).dot(w - wj) * (1 - n.dot(n)) + (n.cross(w - wj)).dot(n.cross(w - wj)),
                "Lagrange's identity",
            ),
            hence="with |n| = 1, (n . Delta w)^2 <= |Delta w|^2: the range rate is at least "
            "2 m* - |Delta w| on the blind set (P1), > 0 while |Delta w| < 2 m*",
        ),
        cross_check(
            "code", f"Sec. VI: 2 m* = 2 v_plus m*/v = {tol:.6g} (v_plus = {Params().v_plus:g})",
            tol > 0.0, {"wind_difference_tolerance": tol},
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "a wind uniform in space cancels in the range rate: Prop. 1 holds unchanged; a wind "
        f"field whose values at the two aircraft differ by |Delta w| < 2 m* keeps it; Sec. VI: "
        f"2 m* = {tol:.6g} ({tol / Params().v_plus:.1%} of v_plus)",
        {"wind_difference_tolerance": tol},
        steps,
    )


def wind_instance(params: Params) -> Evidence:
    tol = wind_tolerance(params)
    return Evidence(Status.PROVED, f"2 m* = {tol:.6g}", {"wind_difference_tolerance": tol})


# -- T-wind-tight: the exact bound on the toolkit's per-component wind ---------------------------

WIND_SLACK = Fraction(1, 1000)
"""The relative step each side of ``b*``: certified at ``b* (1 - WIND_SLACK)``, refuted by a
witness at ``b* (1 + WIND_SLACK)``."""
_B, _VP = sp.Symbol("b"), sp.Symbol("v_plus")


def wind_component_point(params: Params) -> tuple[float, float]:
    """``(s*, beta*)``: the worst ``|sin e|`` and ``beta* = sqrt(2) b* / v_plus`` there."""
    a = params.alpha_s - HALF_PI
    sigma_v = reachable_climb(params, 2)
    s_star = min(sigma_v / math.sin(a), math.cos(a)) if math.sin(a) > 0 else 0.0
    return s_star, (math.sin(a) - sigma_v * s_star) / math.sqrt(1.0 - s_star * s_star)


def wind_component_tolerance(params: Params) -> float:
    r"""``b*``: the exact bound per wind component under which Prop. 1 holds (eq. (1), Prop. 1).

    Two aircraft blind to each other fly at ``v_plus`` (eq. 11); each one's share of the range
    rate is at least ``v_plus (sin a - sigma |sin e|)`` on the blind set (P1-reduction with
    the elevation ``e`` of ``n`` kept), and a wind of components within ``+-b`` per aircraft
    costs at most ``2 sqrt(2) b cos e``:

    .. math:: b^* = \frac{v_+}{\sqrt 2} \min_{0 \le s \le \cos a}
              \frac{\sin a - \sigma s}{\sqrt{1 - s^2}}
              = \frac{v_+}{\sqrt 2} \sqrt{\sin^2 a - \sigma^2}
              \quad (\sigma \le \sin a \cos a)

    ``<= 0`` (returned as 0) when Prop. 1 fails without wind.
    """
    if infimum_per_speed(params, 2) <= 0.0:
        return 0.0
    return params.v_plus * wind_component_point(params)[1] / math.sqrt(2.0)


def wind_share_expr() -> sp.Expr:
    """``c + lam sigma sin e - sqrt(2) (b / v_plus) cos e``: i's share per unit speed, less
    its half of the worst per-component wind difference (the certificate's function)."""
    with sp.evaluate(False):
        return share_per_speed_expr() - sp.sqrt(2) * _B * _VP**-1 * sp.cos(E)


def certify_wind_component(params: Params, bound: Fraction, max_boxes: int = 20_000) -> Attempt:
    """Prove ``c + lam sigma sin e - sqrt(2) b cos e / v_plus > 0`` on the blind set's closure
    at the wind bound ``bound`` (exact), by arb bisection; the checker re-checks the tree."""
    exact = {**blind_exact_params(params, 2), "b": bound,
             "v_plus": Fraction(params.v_plus)}  # fmt: skip
    return attempt(
        "T-wind-tight", wind_share_expr(), ("c", "e", "lam"), blind_root(params), exact,
        domain=blind_domain_expr(), split=(0, 1), max_boxes=max_boxes,
        note="i's share per unit speed on the blind set (as P1) less sqrt(2) b cos e / v_plus, "
        "its half of n . (w_i - w_j) >= -2 sqrt(2) b cos e for components within +-b; "
        "decreasing in b, so it holds for every smaller bound",
    )  # fmt: skip


def wind_witness(params: Params, bound: float, steps: int = 2) -> Scenario:
    """A mutually blind pair closing under a per-component wind ``bound`` just above ``b*``.

    :func:`~fovca_verify.symbolic.prop1.blind_state` at ``c`` just above ``sin a`` (both
    blind), elevation ``asin s*``, climb commands ``-+ l_sat`` (saturated by navigation),
    turned about ``z`` so that ``n``'s azimuth is 45 deg; each aircraft's wind holds
    ``(-+bound, -+bound, 0)`` (one control point: a constant signal of bound ``bound``).
    """
    a = params.alpha_s - HALF_PI
    s_star, _ = wind_component_point(params)
    c = math.sin(a) * (1.0 + 1e-9)
    q, theta, dest = blind_state(c, params, min(1.0, 0.5 * params.R_s), math.asin(s_star), -1.0)
    n = q[0] - q[1]
    turn = math.pi / 4 - math.atan2(n[1], n[0])
    rot = np.array([[math.cos(turn), -math.sin(turn), 0.0],
                    [math.sin(turn), math.cos(turn), 0.0], [0.0, 0.0, 1.0]])  # fmt: skip
    wind = ((-bound, -bound, 0.0), (bound, bound, 0.0))
    world = IDEAL.replace(wind_points=(wind,), signal_horizon=steps * params.dt)
    return Scenario(q @ rot.T, np.array([wrap_angle(t + turn) for t in theta]), dest @ rot.T,
                    steps, params, "wind-witness", world)  # fmt: skip


def witness_margin(params: Params, bound: float) -> float:
    """The witness's blind-approach margin on the kernel (as the search runs it)."""
    s = wind_witness(params, bound)
    result = simulate_batch(s.q0[None], s.theta0[None], s.dest[None], s.steps, s.params,
                            world=s.world)  # fmt: skip
    return float(result.margin("blind-approach")[0])


def wind_component_instance(params: Params) -> Evidence:
    """``b*`` at ``params``: certified below it, a witness re-checked beyond it."""
    star = wind_component_tolerance(params)
    if star <= 0.0:
        return Evidence(Status.PROVED, "b* = 0: Prop. 1 fails (or is tight) without wind",
                        {"wind_component_bound": 0.0})  # fmt: skip
    safe = Fraction(star) * (1 - WIND_SLACK)
    beyond = star * (1.0 + float(WIND_SLACK))
    result = certify_wind_component(params, safe)
    margin = witness_margin(params, beyond)
    details: dict[str, Any] = {
        "wind_component_bound": star, "certified_at": float(safe), "witness_at": beyond,
        "witness_margin": margin,
        "t_wind_per_component": wind_tolerance(params) / (2 * math.sqrt(2)),
        "bnb": result.summary(), "elevation_sine": wind_component_point(params)[0],
    }  # fmt: skip
    if not result.certified:
        why = result.summary()["checker"] or result.proof.outcome
        return Evidence(Status.INCONCLUSIVE, f"b* = {star:.6g}: no checked certificate at "
                        f"{float(safe):.6g} ({why})", details)  # fmt: skip
    details["certificate"] = result.certificate
    if not margin < -1e-9:
        return Evidence(Status.INCONCLUSIVE, f"b* = {star:.6g} certified below, but the witness "
                        f"at {beyond:.6g} does not close the range (margin {margin:.3g})",
                        details)  # fmt: skip
    return Evidence(
        Status.CERTIFIED,
        f"b* = {star:.6g} per wind component: certificate at {float(safe):.6g} accepted by the "
        f"checker ({result.check.leaves if result.check else 0} leaves); a witness at "
        f"{beyond:.6g} closes the range of a blind pair (blind-approach margin {margin:.3g})",
        details,
    )


def wind_component_statement() -> sp.Expr:
    """``b* = v_plus sqrt(sin^2 a - sigma^2) / sqrt(2)`` for ``sigma <= sin a cos a``."""
    return sp.Eq(_B, _VP * sp.sqrt(sp.sin(sym.a) ** 2 - sigma**2) / sp.sqrt(2))


@cache
def check_wind_component() -> Evidence:
    """Derive ``b*`` (sympy) and certify it at Sec. VI (``T-wind-tight``)."""
    x, y = sp.symbols("x y", nonnegative=True)
    s = sp.Symbol("s", nonnegative=True)
    sine = sp.Symbol("S", positive=True)  # sin a
    g = (sine - sigma * s) / sp.sqrt(1 - s**2)
    instance = wind_component_instance(Params())
    star = instance.details["wind_component_bound"]
    steps = (
        sympy_step(
            "per-component",
            lambda: require_identity(2 * (x**2 + y**2) - (x + y) ** 2, (x - y) ** 2,
                                     "2(x^2 + y^2) - (x + y)^2"),
            hence="|n_x| + |n_y| <= sqrt(2) |n_h| = sqrt(2) cos e, so n . (w_i - w_j) >= "
            "-2 sqrt(2) b cos e for components within +-b, reached at n's azimuth 45 deg",
        ),
        sympy_step(
            "stationary",
            lambda: require_identity(sp.diff(g, s),
                                     (s * sine - sigma) / (1 - s**2) ** sp.Rational(3, 2),
                                     "d/ds (sin a - sigma s)/sqrt(1 - s^2)"),
            hence="the margin of i per unit speed on the blind set's edge c = sin a is "
            "sin a - sigma s - sqrt(2) (b/v) sqrt(1 - s^2), s = |sin e|; it is >= 0 for all s "
            "iff sqrt(2) b / v <= g(s) = (sin a - sigma s)/sqrt(1 - s^2); g falls then rises, "
            "its minimum at s = sigma / sin a",
        ),
        sympy_step(
            "value",
            lambda: require_identity(g.subs(s, sigma / sine) ** 2, sine**2 - sigma**2,
                                     "g(sigma / sin a)^2"),
            hence="g >= 0 there (sin a > sigma: P1 holds), so g(s*) = sqrt(sin^2 a - sigma^2) "
            "and b* = v_plus sqrt(sin^2 a - sigma^2) / sqrt(2)",
        ),
        cross_check(
            "code", f"Sec. VI: b* = {star:.6g} per component (T-wind gives "
            f"{instance.details['t_wind_per_component']:.6g}); {instance.summary}",
            instance.status is Status.CERTIFIED, {k_: v for k_, v in instance.details.items()
                                                  if k_ != "certificate"},
        ),
    )  # fmt: skip
    return Evidence(
        Status.CERTIFIED if instance.status is Status.CERTIFIED else Status.INCONCLUSIVE,
        f"the exact bound on each wind component is b* = v_plus sqrt(sin^2 a - sigma^2)/sqrt 2, "
        f"not T-wind's 2 m*/(2 sqrt 2); Sec. VI: {instance.summary}",
        instance.details,
        steps,
    )


# -- T-umax --------------------------------------------------------------------------------------


def turn_rate_statement() -> sp.Expr:
    """``u_max R / v_max >= pi  <=>  R >= pi v_max / u_max``."""
    return sp.Equivalent(sp.Ge(u_max * sym.R / sym.v_max, sp.pi),
                         sp.Ge(sym.R, sp.pi * sym.v_max / u_max))  # fmt: skip


def turn_rate_needed(params: Params) -> float:
    """``2 pi v_max / R_a``: the smallest ``u_max`` whose turn of ``pi`` fits in the time a gap
    of ``R_a`` (full sensing, eq. 7) takes to close at ``2 v_max``; ``inf`` when ``R_a = 0``."""
    return 2.0 * math.pi * params.v_max / params.R_a if params.R_a > 0 else math.inf


@cache
def check_turn_rate() -> Evidence:
    """Prove ``T-umax``: a bounded turn rate limits eq. 23's turn to ``u_max R / v_max``."""
    t = sym.t
    turn = sp.integrate(u_max, (t, sym.t_c - sym.R / sym.v_max, sym.t_c))
    needed = turn_rate_needed(Params())
    steps = (
        sympy_step(
            "turn-bound",
            lambda: require_identity(turn, u_max * sym.R / sym.v_max, "int u_max dt over R/v_max"),
            hence="|Delta theta| <= int |u| dt <= u_max R / v_max",
        ),
        sympy_step(
            "needs",
            lambda: require_identity(sp.solve(sp.Eq(turn, sp.pi), sym.R)[0],
                                     sp.pi * sym.v_max / u_max, "R at a turn of pi"),
            lambda: require_true(sp.diff(turn, sym.R).is_positive, "the turn grows with R"),
        ),
        sympy_step(
            "near-contact",
            lambda: require_true(sp.Eq(sp.limit(turn, sym.R, 0), 0), "R -> 0: the turn -> 0"),
            hence="for every finite u_max the turn of pi fails near contact: Prop. 2's argument "
            "needs the unbounded turn rate the paper assumes",
        ),
        cross_check(
            "code", f"Sec. VI: v_max = {Params().v_max:.6g}, R_a = {Params().R_a:g}: "
            f"u_max >= 2 pi v_max / R_a = {needed:.6g} rad/s",
            math.isfinite(needed) and needed > 0.0, {"u_max_needed": needed},
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "with |u| <= u_max the turn over Delta t = R/v_max is at most u_max R/v_max: the turn of "
        "pi needs R >= pi v_max/u_max and fails near contact for every finite u_max; started at "
        f"the fully sensed gap R_a it needs u_max >= 2 pi v_max/R_a = {needed:.4g} rad/s (Sec. VI)",
        {"u_max_needed": needed},
        steps,
    )


def turn_rate_instance(params: Params) -> Evidence:
    needed = turn_rate_needed(params)
    return Evidence(Status.PROVED, f"u_max >= {needed:.6g} rad/s", {"u_max_needed": needed})


OBLIGATIONS: tuple[Obligation, ...] = (
    Obligation(
        "T-bearing", "Prop. 1, eqs. (8), (12)", "the bearing error Prop. 1 absorbs",
        bearing_statement, P1_HYPOTHESES, check_bearing, bearing_instance,
        rests_on=("P1-reduction/increasing",),
    ),
    Obligation(
        "T-wind", "Prop. 1, eq. (1)", "a uniform wind leaves Prop. 1 unchanged; the wind "
        "difference it absorbs", wind_statement, P1_HYPOTHESES, check_wind, wind_instance,
        rests_on=("P1",),
    ),
    Obligation(
        "T-wind-tight", "Prop. 1, eq. (1)", "the exact bound on each component of the "
        "toolkit's adversarial wind under which Prop. 1 holds", wind_component_statement,
        P1_HYPOTHESES, check_wind_component, wind_component_instance, rests_on=("P1",),
    ),
    Obligation(
        "T-umax", "eqs. (20)-(23)", "the turn rate Prop. 2's turn of pi needs",
        turn_rate_statement, (), check_turn_rate, turn_rate_instance,
        rests_on=("P2-eq20",),
    ),
)  # fmt: skip
