"""The vertical command of Prop. 2: eq. (24), with a third aircraft, and the near-contact
limit of eqs. (25)-(28) (P2-eq24, P2-eq24-N, P2-limit)."""

from __future__ import annotations

import math
from functools import cache
from typing import Any, TypedDict

import numpy as np
import sympy as sp

from ...model.geometry import sensing_weights
from ...model.law import PaperLaw
from ...model.params import Params
from .. import symbols as sym
from ..obligation import Evidence, Status
from ..tools import (
    clamp_steps,
    cross_check,
    require_identity,
    require_true,
    sympy_step,
)
from .searched import load_record, searched_step, statement

__all__ = [
    "StackedCommand",
    "VerticalSamples",
    "check_eq24",
    "check_eq24_third",
    "check_limit",
    "eq24_statement",
    "eq24_third_statement",
    "limit_statement",
    "stacked_state",
    "stacked_target_expr",
    "vertical_target_expr",
]

# -- P2-eq24 -------------------------------------------------------------------------------------


def vertical_target_expr() -> sp.Expr:
    r"""``z_t = -d/dz_i V_avoid_ij`` (eqs. 5–6 with ``beta_a beta_d = 1``).

    .. math::

        z_t = -\frac{\partial}{\partial z_i} \frac{K_{avoid}}{\|q_i - q_j\| - 2r}
    """
    xi, yi, zi, xj, yj, zj = sp.symbols("x_i y_i z_i x_j y_j z_j", real=True)
    dist = sp.sqrt((xi - xj) ** 2 + (yi - yj) ** 2 + (zi - zj) ** 2)
    potential = sym.K_avoid / (dist - 2 * sym.r)
    return -sp.diff(potential, zi)


def eq24_statement() -> sp.Expr:
    r"""Eq. (24): ``sign(l_i (z_i - z_j)) >= 0`` when ``beta_a beta_d = 1``.

    .. math::

        \operatorname{sign}\left(l_i (z_i - z_j)\right) \ge 0
    """
    zi, zj = sp.symbols("z_i z_j", real=True)
    return sp.Ge(sym.K_z * vertical_target_expr() * (zi - zj), 0)


class VerticalSamples(TypedDict):
    """Sensed pairs run through the law: ``l_i`` against eq. (24)."""

    samples: int
    wrong_sign: int
    max_mismatch: float


def _eq24_code(params: Params, samples: int = 300) -> VerticalSamples:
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


class StackedCommand(TypedDict):
    """i between k above and j below: the weights and i's vertical command."""

    w_ij: float
    w_ik: float
    l_i: float
    sign: float


def _eq24_third_code(params: Params) -> StackedCommand:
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
    r"""Eq. (28): ``lim_{phi -> pi/2} K_avoid K_z sin(pi/2 - phi) / (pi/2 - phi)^2 = oo``.

    .. math::

        \lim_{\phi \to \pi/2^-} \frac{K_{avoid} K_z \sin(\pi/2 - \phi)}{(\pi/2 - \phi)^2} = \infty
    """
    expr = sym.K_avoid * sym.K_z * sp.sin(sp.pi / 2 - sym.phi) / (sp.pi / 2 - sym.phi) ** 2
    return sp.Eq(sp.Limit(expr, sym.phi, sp.pi / 2, "-"), sp.oo)


@cache
def check_limit() -> Evidence:
    """Eqs. (27)–(28): the limit is right, the step ``R = pi/2 - phi`` is not a formal one.

    ``R`` (a length: the gap) and ``phi`` (an angle) are independent state quantities; along
    the path where the vertical offset shrinks like ``g^3``, the vertical avoidance term
    ``K_avoid dz / (g^2 D)`` tends to 0, so eq. (25) is not a consequence. What the
    substitution is used to conclude, eq. (25) near contact, is a statement about runs:
    searched as a spec (:mod:`.searched`).
    """
    expr = sym.K_avoid * sym.K_z * sp.sin(sp.pi / 2 - sym.phi) / (sp.pi / 2 - sym.phi) ** 2
    from_left = sp.limit(expr, sym.phi, sp.pi / 2, "-")
    from_right = sp.limit(expr, sym.phi, sp.pi / 2, "+")
    g = sym.gap
    along_cubic = sp.limit(sym.K_avoid * g**3 / (g**2 * (g + 2 * sym.r)), g, 0, "+")
    substitution = statement("P2-limit/substitution")
    steps = (
        sympy_step("limit", lambda: require_true(from_left == sp.oo, f"eq. 28: {from_left}")),
        searched_step(substitution, load_record(substitution)),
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
