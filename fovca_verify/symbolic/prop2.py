"""Proposition 2: two aircraft that sense each other turn away (eqs. 20–28).

The yaw-avoidance term of eq. (15) is ``-k pi v_max / d_ij`` with ``k = 2`` as printed
(``Params.k_yaw``). The proof bounds the turn over the last ``Delta t = R / v_max`` before a
collision (eqs. 20–23), argues that more than half a turn moves the aircraft away (informal),
and that the vertical command points away from j (eq. 24) or dominates the navigation term
near contact (eqs. 25–28).
"""

from __future__ import annotations

import itertools
import math
from functools import cache
from typing import Any

import numpy as np
import sympy as sp

from ..engines.kernel import simulate_batch
from ..model.geometry import sensing_weights
from ..model.law import PaperLaw
from ..model.params import Params
from . import symbols as sym
from .obligation import Evidence, Obligation, Status
from .tools import (
    clamp_steps,
    cross_check,
    exact,
    exact_sign,
    informal_step,
    numeric_step,
    require_identity,
    require_true,
    sympy_step,
)

# -- P2-eq20 -------------------------------------------------------------------------------


def eq20_statement() -> sp.Expr:
    """Eq. (20): ``Delta t = R / v_max`` bounds the time for a gap of ``2R`` to close."""
    return sp.Eq(sp.Symbol("Delta_t", positive=True), sym.R / sym.v_max)


def _speed_check(params: Params, samples: int = 300) -> float:
    """Max of ``||qdot|| / v_max`` over random states run through ``PaperLaw`` (seeded)."""
    rng = np.random.default_rng(5)
    law, worst = PaperLaw(), 0.0
    for _ in range(samples):
        q = rng.uniform(-8, 8, size=(3, 3))
        if min(np.linalg.norm(q[i] - q[j]) for i, j in ((0, 1), (0, 2), (1, 2))) <= 2.2 * params.r:
            continue
        theta = rng.uniform(-math.pi, math.pi, 3)
        dest = rng.uniform(-100, 100, size=(3, 3))
        cmd = law(q, theta, dest, params)
        worst = max(worst, float(np.max(np.hypot(cmd.v, cmd.l)) / params.v_max))
    return worst


@cache
def check_eq20() -> Evidence:
    """Prove eq. (20) as a lower bound: ``||qdot|| <= v_max`` so a gap ``2R`` needs ``>= R/v_max``.

    ``v^2 + l^2 <= v^2 (1 + sigma^2) <= v_plus^2 (1 + sigma^2) = v_max^2`` (eqs. 2, 12–14); the
    range closes at most at ``2 v_max``; hence also ``d(t) <= 2 v_max (t_c - t) <= 2R`` on
    ``[t_c - Delta t, t_c]``, the bound eq. (23) uses.
    """
    sigma = sp.Symbol("sigma", nonnegative=True)
    w = sp.Symbol("w", nonnegative=True)  # v_plus^2 - v^2 >= 0 (eq. 2)
    vmax2 = sym.v_plus**2 * (1 + sigma**2)
    slack = vmax2 - (sym.v_plus**2 - w) * (1 + sigma**2)
    worst = _speed_check(Params())
    steps = (
        clamp_steps(),
        sympy_step(
            "speed-bound",
            lambda: require_identity(slack, w * (1 + sigma**2), "v_max^2 - v^2 (1 + sigma^2)"),
            lambda: require_true((w * (1 + sigma**2)).is_nonnegative, "w (1 + sigma^2) >= 0"),
        ),
        sympy_step(
            "closing-time",
            lambda: require_identity(
                2 * sym.R / (2 * sym.v_max), sym.R / sym.v_max, "gap 2R at closing speed 2 v_max"
            ),
        ),
        cross_check(
            "code", f"PaperLaw on 300 random 3-aircraft states: max ||qdot||/v_max = {worst:.6f}",
            worst <= 1 + 1e-12, {"max_speed_ratio": worst},
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "||qdot|| = sqrt(v^2 + l^2) <= v_max, closing speed <= 2 v_max: Delta t >= R/v_max "
        f"(a lower bound) and d(t) <= 2R on [t_c - Delta t, t_c]; controller: max "
        f"||qdot||/v_max = {worst:.6f}",
        {"max_speed_ratio": worst},
        steps,
    )


# -- P2-eq21 -------------------------------------------------------------------------------

EQ15_COEFFICIENT = 2 * sp.pi
"""The yaw-avoidance coefficient of eq. (15) as printed: ``-2 pi v_max / d``."""
EQ21_COEFFICIENT = sp.pi
"""The coefficient of eq. (21) as printed: ``-pi v_max / d``."""


def eq21_statement() -> sp.Expr:
    """Eq. (21) corrected: ``u_i <= -2 pi v_max / d_ij < 0`` when ``beta_a beta_d = 1``."""
    return sp.Le(sp.Symbol("u_i", real=True), -EQ15_COEFFICIENT * sym.v_max / sym.d)


def _two_aircraft_seen(params: Params, samples: int = 200) -> dict[str, Any]:
    """Pairs face to face inside ``R_a``: PaperLaw's ``u`` vs ``-k pi v_max / d`` (seeded)."""
    rng = np.random.default_rng(6)
    worst, count = 0.0, 0
    law = PaperLaw()
    for _ in range(samples):
        gap = rng.uniform(0.05, params.R_a) if params.R_a > 0 else 0.05
        q = np.array([[0.0, 0.0, 0.0], [2 * params.r + gap, rng.uniform(-0.2, 0.2), 0.0]])
        theta = np.array([math.atan2(q[1, 1], q[1, 0]), math.atan2(-q[1, 1], -q[1, 0])])
        weights, _, gaps = sensing_weights(q, theta, params)
        if weights[0, 1] != 1.0:
            continue
        cmd = law(q, theta, rng.uniform(-50, 50, size=(2, 3)), params)
        expected = -params.k_yaw * math.pi * params.v_max / gaps[0, 1]
        worst = max(worst, abs(cmd.u[0] - expected) / abs(expected))
        count += 1
    return {"samples": count, "max_rel_diff": worst}


def eq15_yaw(w_j: sp.Expr, w_k: sp.Expr, u_nav: sp.Expr, d_k: sp.Expr) -> sp.Expr:
    """Eq. (15) for i with two others j, k: ``(1 - max w) u_nav + sum w (-2 pi v_max / d)``."""
    avoid = -EQ15_COEFFICIENT * sym.v_max
    return (1 - sp.Max(w_j, w_k)) * u_nav + w_j * avoid / sym.d + w_k * avoid / d_k


@cache
def check_eq21() -> Evidence:
    """Eq. (21) against eq. (15): the printed coefficient is ``pi``, eq. (15) has ``2 pi``.

    Corrected form: with ``w_ij = 1`` the navigation term vanishes (``1 - max w = 0``) and
    ``u_i = -2 pi v_max / d_ij + sum_{k != j} w_ik (-2 pi v_max / d_ik) <= -2 pi v_max / d_ij``
    — with equality for two aircraft, so the strict ``<`` of eq. (21) fails too.
    """
    d_k, u_nav = sp.Symbol("d_k", positive=True), sp.Symbol("u_nav", real=True)
    w_free = sp.Symbol("w", nonnegative=True)
    w_k = w_free / (1 + w_free)  # any weight in [0, 1) of another aircraft k
    other = w_k * (-EQ15_COEFFICIENT * sym.v_max / d_k)
    u_eq15 = eq15_yaw(sp.Integer(1), w_k, u_nav, d_k)
    printed_differs = exact_sign(EQ15_COEFFICIENT - EQ21_COEFFICIENT) != 0
    code = _two_aircraft_seen(Params())
    steps = (
        sympy_step(
            "corrected",
            lambda: require_identity(
                u_eq15 - (-EQ15_COEFFICIENT * sym.v_max / sym.d), other,
                "eq. 15 with w_ij = 1: u_i = -2 pi v_max/d_ij + w_k(-2 pi v_max/d_k)",
            ),
            lambda: require_true(other.is_nonpositive, "w_k (-2 pi v_max/d_k) <= 0"),
        ),
        cross_check(
            "code", f"PaperLaw u = -k pi v_max/d on {code['samples']} face-to-face pairs "
            f"(max rel diff {code['max_rel_diff']:.1e})",
            code["samples"] > 0 and code["max_rel_diff"] <= 1e-12, code,
        ),
    )  # fmt: skip
    if not printed_differs:
        return Evidence(Status.PROVED, "eq. (21) agrees with eq. (15)", code, steps)
    return Evidence(
        Status.ERRATUM,
        "eq. 21 prints -pi v_max/d where eq. 15 has -2 pi v_max/d (a factor 2); and '<' is "
        "'=' for two aircraft; corrected: u_i <= -2 pi v_max/d_ij < 0 (other terms "
        f"w(-2 pi v_max/d) <= 0); controller u = -k pi v_max/d on {code['samples']} states "
        f"(max rel diff {code['max_rel_diff']:.1e})",
        {"printed": str(EQ21_COEFFICIENT), "eq15": str(EQ15_COEFFICIENT), "code": code},
        steps,
    )


# -- P2-integral and P2-gain ------------------------------------------------------------------


def turn_bound_expr(coefficient: sp.Expr = sym.k) -> sp.Expr:
    """Eqs. (22)–(23): ``int_{t_c - R/v_max}^{t_c} k pi v_max / (2R) dt`` (with ``d <= 2R``)."""
    interval = (sym.t, sym.t_c - sym.R / sym.v_max, sym.t_c)
    return sp.integrate(coefficient * sp.pi * sym.v_max / (2 * sym.R), interval)


def integral_statement() -> sp.Expr:
    """Eq. (23): the turn over ``Delta t`` is at least ``pi``."""
    return sp.Ge(sp.Abs(sp.Symbol("Delta_theta", real=True)), turn_bound_expr(sp.Integer(2)))


@cache
def check_integral() -> Evidence:
    """Prove eqs. (22)–(23): ``|Delta theta| >= int 2 pi v_max / (2R) dt = pi`` exactly.

    The integral is machine-checked; that ``beta_a beta_d = 1`` holds on the whole interval
    is assumed by the paper, not shown (an informal step).
    """
    tau = sp.Symbol("tau", positive=True)  # time to contact, t_c - t
    divergent = sp.integrate(sp.pi / tau, (tau, 0, sym.R / sym.v_max))
    value = sp.simplify(turn_bound_expr(sp.Integer(2)))
    steps = (
        sympy_step(
            "bound",
            lambda: require_identity(
                turn_bound_expr(), sym.k * sp.pi / 2, "int k pi v_max/(2R) dt over R/v_max"
            ),
            lambda: require_identity(value, sp.pi, "with k = 2 (eq. 15): pi"),
        ),
        informal_step(
            "weight-throughout",
            "beta_a beta_d = 1 on the whole [t_c - Delta t, t_c] is assumed, not shown: as i "
            "turns, j can leave its field of view and the bound of eq. 21 then no longer holds",
        ),
        sympy_step(
            "not-sharp",
            lambda: require_true(
                divergent == sp.oo, "with d <= 2 v_max (t_c - t) the turn bound diverges"
            ),
        ),
    )
    return Evidence(
        Status.PROVED,
        f"int_(t_c - R/v_max)^t_c 2 pi v_max/(2R) dt = {value} exactly (assumes "
        f"beta_a beta_d = 1 throughout); with d <= 2 v_max (t_c - t) the turn is even {divergent}",
        {"value": str(value), "sharper": str(divergent)},
        steps,
    )


def _turn_bound_at(k_yaw: float) -> tuple[sp.Expr, int | None]:
    """The exact turn bound ``k pi / 2`` at ``k_yaw`` and the sign of ``bound - pi``."""
    bound = sp.simplify(turn_bound_expr().subs(sym.k, exact(k_yaw)))
    return bound, exact_sign(bound - sp.pi)


def _instance_verdict(sign: int | None) -> Status:
    if sign is None:
        return Status.INCONCLUSIVE
    return Status.PROVED if sign >= 0 else Status.REFUTED


def integral_instance(params: Params) -> Evidence:
    """Eq. (23) at ``k_yaw``: the exact bound ``k pi / 2`` against ``pi``."""
    bound, sign = _turn_bound_at(params.k_yaw)
    return Evidence(
        _instance_verdict(sign),
        f"with k_yaw = {params.k_yaw:g} the bound is {float(bound) / math.pi:.4g} pi",
        {"turn_bound": float(bound)},
    )


def gain_statement() -> sp.Expr:
    """The smallest ``k`` with ``k pi / 2 >= pi`` (eqs. 15, 23; the footnote)."""
    return sp.Eq(sp.Symbol("k_min", positive=True), 2)


@cache
def check_gain() -> Evidence:
    """The smallest coefficient ``k`` for which eq. (23) still reaches ``pi`` is ``k = 2``.

    The bound is ``k pi / 2`` (increasing in ``k``), so the earlier work's ``k = 1`` gives
    ``pi / 2``: half of what the proof needs, as the footnote says.
    """
    bound = sp.simplify(turn_bound_expr())
    roots = sp.solve(sp.Eq(bound, sp.pi), sym.k)
    slope = sp.diff(bound, sym.k)
    earlier = bound.subs(sym.k, 1)
    confirmed = sp.simplify(earlier / sp.pi - sp.Rational(1, 2)) == 0
    steps = (
        sympy_step(
            "k-min",
            lambda: require_true(roots == [2], f"k pi/2 = pi iff k = 2 (roots {roots})"),
            lambda: require_true(slope.is_positive, f"d/dk bound = {slope} > 0"),
        ),
        sympy_step(
            "footnote", lambda: require_true(confirmed, f"k = 1 gives {earlier}: half of pi")
        ),
    )
    k_min = roots[0] if len(roots) == 1 else None
    return Evidence(
        Status.PROVED,
        f"turn bound = {bound}, increasing in k: reaches pi iff k >= {k_min}; [12]'s k = 1 "
        f"gives {earlier}: footnote {'confirmed' if confirmed else 'refuted'} (half)",
        {"bound": str(bound), "k_min": None if k_min is None else int(k_min),
         "k1_bound": str(earlier), "footnote_confirmed": bool(confirmed)},
        steps,
    )  # fmt: skip


def gain_instance(params: Params) -> Evidence:
    """The gain in use against ``k_min = 2``: the exact bound ``k_yaw pi / 2`` vs ``pi``."""
    bound, sign = _turn_bound_at(params.k_yaw)
    ok = sign is not None and sign >= 0
    return Evidence(
        _instance_verdict(sign),
        f"k_yaw = {params.k_yaw:g} {'>=' if ok else '<'} 2: the turn bound is "
        f"{float(bound) / math.pi:.4g} pi" + ("" if ok else ", short of the pi the proof needs"),
        {"k_yaw": params.k_yaw, "turn_bound": float(bound)},
    )


# -- P2-eq24 -------------------------------------------------------------------------------------


def vertical_target_expr() -> sp.Expr:
    """``z_t = -d/dz_i V_avoid_ij`` (eqs. 5–6 with ``beta_a beta_d = 1``)."""
    xi, yi, zi, xj, yj, zj = sp.symbols("x_i y_i z_i x_j y_j z_j", real=True)
    dist = sp.sqrt((xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2)
    potential = sym.K_avoid / (dist - 2 * sym.r)
    return -sp.diff(potential, zi)


def eq24_statement() -> sp.Expr:
    """Eq. (24): ``sign(l_i (z_i - z_j)) >= 0`` when ``beta_a beta_d = 1``."""
    zi, zj = sp.symbols("z_i z_j", real=True)
    return sp.Ge(sym.K_z * vertical_target_expr() * (zi - zj), 0)


def _eq24_code(params: Params, samples: int = 300) -> dict[str, Any]:
    rng = np.random.default_rng(7)
    law = PaperLaw()
    symbols = sp.symbols("x_i y_i z_i x_j y_j z_j", real=True)
    numeric = sp.lambdify((*symbols, sym.K_avoid, sym.r), vertical_target_expr(), "math")
    wrong, mismatch, count = 0, 0.0, 0
    for _ in range(samples):
        gap = rng.uniform(0.01, params.R_a)
        direction = rng.normal(size=3)
        direction[2] *= 0.3
        direction /= np.linalg.norm(direction)
        q = np.array([np.zeros(3), (2 * params.r + gap) * direction])
        theta = np.array([math.atan2(direction[1], direction[0]),
                          math.atan2(-direction[1], -direction[0])])  # fmt: skip
        weights, _, _ = sensing_weights(q, theta, params)
        if weights[0, 1] != 1.0:
            continue
        cmd = law(q, theta, rng.uniform(-50, 50, size=(2, 3)), params)
        z_t = numeric(*q[0], *q[1], params.K_avoid, params.r)
        l_sat = params.l_sat(cmd.v[0])
        expected = min(max(params.K_z * z_t, -l_sat), l_sat)
        mismatch = max(mismatch, abs(expected - cmd.l[0]))
        wrong += cmd.l[0] * (q[0, 2] - q[1, 2]) < 0
        count += 1
    return {"samples": count, "wrong_sign": int(wrong), "max_mismatch": mismatch}


@cache
def check_eq24() -> Evidence:
    """Prove eq. (24): with ``w_ij = 1`` the vertical command never points from i towards j.

    ``z_t = K_avoid (z_i - z_j) / ((D - 2r)^2 D)`` with ``D = ||q_i - q_j||``, so
    ``K_z z_t (z_i - z_j) = K_z K_avoid (z_i - z_j)^2 / ((D - 2r)^2 D) >= 0``; the saturation of
    eq. (14) is monotone and odd, so it keeps the sign. Two aircraft only: with a third of
    positive weight its gradient enters ``z_t`` and the sign can flip.
    """
    zi, zj = sp.symbols("z_i z_j", real=True)
    D = sp.Symbol("D", positive=True)
    xi, yi, _, xj, yj, _ = sp.symbols("x_i y_i z_i x_j y_j z_j", real=True)
    dist = sp.sqrt((xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2)
    z_t = vertical_target_expr().subs(dist, D)
    product = sp.simplify((sym.K_z * z_t * (zi - zj)).subs(D, sym.gap + 2 * sym.r))
    code = _eq24_code(Params())
    steps = (
        sympy_step(
            "target",
            lambda: require_identity(
                z_t, sym.K_avoid * (zi - zj) / ((D - 2 * sym.r) ** 2 * D), "z_t"
            ),
            lambda: require_true(
                product.is_nonnegative,
                f"K_z z_t (z_i - z_j) = {sp.sstr(product)} >= 0 (D = g + 2r, g > 0)",
            ),
        ),
        clamp_steps(),
        cross_check(
            "code", f"PaperLaw on {code['samples']} sensed pairs: l = clamp(K_z z_t), "
            f"{code['wrong_sign']} of wrong sign (max mismatch {code['max_mismatch']:.1e})",
            code["samples"] > 0 and not code["wrong_sign"] and code["max_mismatch"] <= 1e-12,
            code,
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "K_z z_t (z_i - z_j) = K_z K_avoid (z_i-z_j)^2/((D-2r)^2 D) >= 0, saturation keeps the "
        f"sign (two aircraft; a third sensed aircraft can flip it); controller: "
        f"{code['samples']} states, l matches clamp(K_z z_t), no wrong sign",
        {"code": code},
        steps,
    )


# -- P2-eq24-N: eq. (24) with a third aircraft ----------------------------------------------------


def eq24_third_statement() -> sp.Expr:
    """With k sensed above i at gap ``g_k`` and j below at ``g_j = g_k + h`` (``h > 0``):
    ``K_z z_t (z_i - z_j) < 0`` — i's vertical command points towards j."""
    g_k, h = sp.symbols("g_k h", positive=True)
    return sp.Lt(sym.K_z * stacked_target_expr(g_k, g_k + h) * (g_k + h + 2 * sym.r), 0)


def stacked_target_expr(g_k: sp.Expr, g_j: sp.Expr) -> sp.Expr:
    """``z_t`` of eq. (6) for i at the origin, k straight above at gap ``g_k`` and j straight
    below at gap ``g_j``, both with ``beta_a beta_d = 1`` (the navigation term's weight
    ``1 - max w`` is 0): the sum of the two pairs' ``-d/dz_i V_avoid``."""
    xi, yi, zi, xj, yj, zj = sp.symbols("x_i y_i z_i x_j y_j z_j", real=True)
    pair = vertical_target_expr()
    at = {xi: 0, yi: 0, zi: 0, xj: 0, yj: 0}
    return pair.subs({**at, zj: g_k + 2 * sym.r}) + pair.subs({**at, zj: -(g_j + 2 * sym.r)})


def stacked_state(params: Params, g_k: float = 0.5, g_j: float = 1.5) -> tuple[Any, Any, Any]:
    """The witness state of P2-eq24-N: i heading along x, k above at ``g_k``, j below at
    ``g_j`` (both within ``R_a`` and at bearing pi/2 < alpha_s, so fully sensed by i)."""
    d_k, d_j = 2 * params.r + g_k, 2 * params.r + g_j
    q = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -d_j], [0.0, 0.0, d_k]])
    theta = np.zeros(3)
    dest = np.array([[100.0, 0.0, 0.0], [100.0, 0.0, -d_j], [100.0, 0.0, d_k]])
    return q, theta, dest


def _eq24_third_code(params: Params) -> dict[str, Any]:
    q, theta, dest = stacked_state(params)
    weights, _, _ = sensing_weights(q, theta, params)
    l_i = float(PaperLaw()(q, theta, dest, params).l[0])
    return {"w_ij": float(weights[0, 1]), "w_ik": float(weights[0, 2]), "l_i": l_i,
            "sign": l_i * float(q[0, 2] - q[1, 2])}  # fmt: skip


@cache
def check_eq24_third() -> Evidence:
    """Prove that eq. (24) does not carry over to three aircraft.

    With k sensed above i at gap ``g_k`` and j below at ``g_j = g_k + h``,
    ``z_t = K_avoid (1/g_j^2 - 1/g_k^2)`` and ``K_z z_t (z_i - z_j) < 0``; the saturation of
    eq. (14) keeps the sign, so ``l_i`` drives i towards j. The controller gives the same
    sign at one such state (the cross-check). Whether such states end in a collision is the
    search's question (``fovca fuzz --space squeeze``).
    """
    g_k, h = sp.symbols("g_k h", positive=True)
    z_t = stacked_target_expr(g_k, g_k + h)
    product = sp.factor(sp.together(sym.K_z * z_t * (g_k + h + 2 * sym.r)))
    code = _eq24_third_code(Params())
    steps = (
        sympy_step(
            "stack",
            lambda: require_identity(z_t, sym.K_avoid * (1 / (g_k + h) ** 2 - 1 / g_k**2), "z_t"),
            lambda: require_true(
                product.is_negative,
                f"K_z z_t (z_i - z_j) = {sp.sstr(product)} < 0 (g_j = g_k + h, h > 0)",
            ),
        ),
        clamp_steps(),
        cross_check(
            "code", f"PaperLaw at k 0.5 above, j 1.5 below (weights {code['w_ik']:g}, "
            f"{code['w_ij']:g}): l_i (z_i - z_j) = {code['sign']:.3g} < 0",
            code["w_ij"] == code["w_ik"] == 1.0 and code["sign"] < 0.0, code,
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "k sensed above i at gap g_k, j below at g_j > g_k (both weights 1: no navigation "
        "term): K_z z_t (z_i - z_j) = K_z K_avoid (1/g_j^2 - 1/g_k^2) D_j < 0, saturation keeps "
        "the sign: i's vertical command points towards j, so eq. (24) and Prop. 2's vertical "
        f"argument hold for two aircraft only; controller: l_i (z_i - z_j) = {code['sign']:.3g}",
        {"code": code},
        steps,
    )


# -- P2-limit ------------------------------------------------------------------------------------


def limit_statement() -> sp.Expr:
    """Eq. (28): ``lim_{phi -> pi/2} K_avoid K_z sin(pi/2 - phi) / (pi/2 - phi)^2 = oo``."""
    expr = sym.K_avoid * sym.K_z * sp.sin(sp.pi / 2 - sym.phi) / (sp.pi / 2 - sym.phi) ** 2
    return sp.Eq(sp.Limit(expr, sym.phi, sp.pi / 2, "-"), sp.oo)


@cache
def check_limit() -> Evidence:
    """Eqs. (27)–(28): the limit is right, the step ``R = pi/2 - phi`` is not a formal one.

    ``R`` (a length: the gap) and ``phi`` (an angle) are independent state quantities; along
    the path where the vertical offset shrinks like ``g^3``, the vertical avoidance term
    ``K_avoid dz / (g^2 D)`` tends to 0, so eq. (25) is not a consequence.
    """
    expr = sym.K_avoid * sym.K_z * sp.sin(sp.pi / 2 - sym.phi) / (sp.pi / 2 - sym.phi) ** 2
    from_left = sp.limit(expr, sym.phi, sp.pi / 2, "-")
    from_right = sp.limit(expr, sym.phi, sp.pi / 2, "+")
    g = sym.gap
    along_cubic = sp.limit(sym.K_avoid * g**3 / (g**2 * (g + 2 * sym.r)), g, 0, "+")
    steps = (
        sympy_step("limit", lambda: require_true(from_left == sp.oo, f"eq. 28: {from_left}")),
        informal_step(
            "substitution",
            "R = pi/2 - phi sets a length (the gap) equal to an angle: not a formal step",
        ),
        sympy_step(
            "counter-path",
            lambda: require_true(
                along_cubic == 0, f"with dz = g^3, K_avoid dz/(g^2 D) -> {along_cubic}"
            ),
        ),
    )
    return Evidence(
        Status.PROVED,
        f"eq. 28's limit is {from_left} (from phi > pi/2: {from_right}), but R = pi/2 - phi sets "
        "a length equal to an angle: not a formal step; with dz = g^3 the vertical avoidance "
        f"term K_avoid dz/(g^2 D) -> {along_cubic}, so eq. 25 need not hold near contact",
        {"limit_left": str(from_left), "limit_right": str(from_right),
         "along_dz_g_cubed": str(along_cubic)},
        steps,
    )  # fmt: skip


# -- P2-turn-away: numerical evidence ---------------------------------------------------------


def worst_case_encounters(params: Params) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[Any]]:
    """Head-on and near-head-on pairs started close (gap down to 0.5), offsets small."""
    rows = []
    for dist, y, z, psi in itertools.product(
        (2 * params.r + 0.5, 2 * params.r + 1, 2 * params.r + 2, 6.0, 10.0, 20.0),
        (0.0, 0.01, 0.5, 1.5), (0.0, 0.01, 0.5, 1.5), (0.0, 0.05, 0.3),
    ):  # fmt: skip
        q0 = np.array([[-dist / 2, 0.0, 0.0], [dist / 2, y, z]])
        theta = np.array([0.0, math.pi + psi])
        heading = np.array([[1.0, 0.0, 0.0], [math.cos(theta[1]), math.sin(theta[1]), 0.0]])
        rows.append((q0, theta, q0 + 80.0 * heading, (dist, y, z, psi)))
    return (np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
            np.array([r[2] for r in rows]), [r[3] for r in rows])  # fmt: skip


def turn_away_instance(params: Params, steps: int = 1200) -> Evidence:
    """Closed-loop runs of the worst encounters with the fast kernel; min gaps found."""
    q0, theta0, dest, labels = worst_case_encounters(params)
    result = simulate_batch(q0, theta0, dest, steps, params, PaperLaw())
    weak = simulate_batch(q0, theta0, dest, steps, params.replace(k_yaw=1.0), PaperLaw())
    worst = int(np.argmin(result.min_gap))
    collisions = int(np.sum(result.min_gap < 0))
    dist, y, z, psi = labels[worst]
    verdict = "for" if collisions == 0 else "against"
    sub_steps = (
        informal_step(
            "half-turn",
            "'more than half a turn, thus moving away from the collision point': a turn of pi "
            "does not by itself increase the range",
        ),
        numeric_step(
            "closed-loop",
            f"{len(labels)} worst-case runs, {collisions} collisions, min gap "
            f"{result.min_gap[worst]:.4g}",
            collisions == 0 and bool(np.all(np.isfinite(result.min_gap))),
        ),
    )
    return Evidence(
        Status.PROVED,
        f"'more than half a turn, thus moving away' is not a formal consequence (a turn of pi "
        f"does not by itself increase the range); evidence {verdict}: {len(labels)} worst-case "
        f"runs (head-on, gap from 0.5, dt={params.dt:g}), {collisions} collisions, min gap "
        f"{result.min_gap[worst]:.4g} (start {dist:g} apart, offsets y={y:g}, z={z:g}, "
        f"psi={psi:g}); with k=1 min gap {weak.min_gap.min():.4g}",
        {"runs": len(labels), "collisions": collisions,
         "min_gap": float(result.min_gap[worst]),
         "worst_start": {"distance": dist, "y": y, "z": z, "psi": psi},
         "k1_min_gap": float(weak.min_gap.min()),
         "k1_collisions": int(np.sum(weak.min_gap < 0))},
        sub_steps,
    )  # fmt: skip


@cache
def check_turn_away() -> Evidence:
    return turn_away_instance(Params())


def turn_away_statement() -> sp.Expr:
    """Prop. 2 proof: '|Delta theta| > pi, thus moving away from the collision point'."""
    return sp.Implies(
        sp.Gt(sp.Symbol("abs_Delta_theta", positive=True), sp.pi),
        sp.Gt(sp.Symbol("range_rate", real=True), 0),
    )


ALL_HYPOTHESES = (
    "fov-wider-than-hemisphere", "margin-angle-positive", "margin-angle-below-fov",
    "vertical-gain-positive", "yaw-coefficient-2pi",
)  # fmt: skip

OBLIGATIONS = (
    Obligation(
        "P2-eq20",
        "eq. (20)",
        "Delta t = R / v_max before a gap 2R closes",
        eq20_statement,
        (),
        check_eq20,
    ),
    Obligation(
        "P2-eq21",
        "eqs. (15), (21)",
        "u_i bound when beta_a beta_d = 1",
        eq21_statement,
        (),
        check_eq21,
    ),
    Obligation(
        "P2-integral",
        "eqs. (22)-(23)",
        "the turn over Delta t is at least pi",
        integral_statement,
        ("yaw-coefficient-2pi",),
        check_integral,
        integral_instance,
        rests_on=("P2-eq20", "P2-eq21/corrected"),
    ),
    Obligation(
        "P2-gain",
        "eqs. (15), (23), footnote 1",
        "smallest k in u = -k pi v_max/d with a turn of pi",
        gain_statement,
        (),
        check_gain,
        gain_instance,
        rests_on=("P2-integral/bound",),
    ),
    Obligation(
        "P2-eq24",
        "eq. (24)",
        "vertical command never drives i towards j (w = 1)",
        eq24_statement,
        ("vertical-gain-positive",),
        check_eq24,
    ),
    Obligation(
        "P2-eq24-N",
        "eq. (24), N >= 3",
        "a third sensed aircraft can turn i's vertical command towards j",
        eq24_third_statement,
        ("vertical-gain-positive",),
        check_eq24_third,
    ),
    Obligation(
        "P2-limit",
        "eqs. (25), (27)-(28)",
        "the near-contact limit",
        limit_statement,
        (),
        check_limit,
    ),
    Obligation(
        "P2-turn-away",
        "Prop. 2 proof, after eq. (23)",
        "more than half a turn, thus moving away from the collision point",
        turn_away_statement,
        ALL_HYPOTHESES,
        check_turn_away,
        turn_away_instance,
        rests_on=("P2-integral", "P2-eq24", "P2-limit"),
    ),
)
