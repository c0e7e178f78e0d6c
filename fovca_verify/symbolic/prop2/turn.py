"""The turn bound of Prop. 2: eqs. (20)-(23) and the smallest yaw gain (P2-eq20, P2-eq21,
P2-integral, P2-gain)."""

from __future__ import annotations

import math
from functools import cache
from typing import TypedDict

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
    exact,
    exact_sign,
    require_identity,
    require_true,
    sympy_step,
)
from .searched import load_record, searched_step, statement

__all__ = [
    "EQ15_COEFFICIENT",
    "EQ21_COEFFICIENT",
    "YawSamples",
    "check_eq20",
    "check_eq21",
    "check_gain",
    "check_integral",
    "eq15_yaw",
    "eq20_statement",
    "eq21_statement",
    "gain_instance",
    "gain_statement",
    "integral_instance",
    "integral_statement",
    "turn_bound_expr",
]

# -- P2-eq20 -------------------------------------------------------------------------------


def eq20_statement() -> sp.Expr:
    r"""Eq. (20): ``Delta t = R / v_max`` bounds the time for a gap of ``2R`` to close.

    .. math::

        \Delta t = \frac{R}{v_{max}}
    """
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
    r"""Eq. (21) corrected: ``u_i <= -2 pi v_max / d_ij < 0`` when ``beta_a beta_d = 1``.

    .. math::

        u_i \le -\frac{2 \pi v_{max}}{d_{ij}} < 0
    """
    return sp.Le(sp.Symbol("u_i", real=True), -EQ15_COEFFICIENT * sym.v_max / sym.d)


class YawSamples(TypedDict):
    """Face-to-face pairs run through the law: ``u`` against eq. (15), relative."""

    samples: int
    max_rel_diff: float


def _two_aircraft_seen(params: Params, samples: int = 200) -> YawSamples:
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
    r"""Eq. (15) for i with two others j, k: ``(1 - max w) u_nav + sum w (-2 pi v_max / d)``.

    .. math::

        u_i = (1 - \max(w_j, w_k)) u_{nav}
            - w_j \frac{2 \pi v_{max}}{d_{ij}} - w_k \frac{2 \pi v_{max}}{d_{ik}}
    """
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
        return Evidence(Status.PROVED, "eq. (21) agrees with eq. (15)", dict(code), steps)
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
    r"""Eqs. (22)–(23): ``int_{t_c - R/v_max}^{t_c} k pi v_max / (2R) dt`` (with ``d <= 2R``).

    .. math::

        |\Delta\theta| \ge \int_{t_c - R/v_{max}}^{t_c} \frac{k \pi v_{max}}{2R} \, dt
            = \frac{k \pi}{2}
    """
    interval = (sym.t, sym.t_c - sym.R / sym.v_max, sym.t_c)
    return sp.integrate(coefficient * sp.pi * sym.v_max / (2 * sym.R), interval)


def integral_statement() -> sp.Expr:
    """Eq. (23): the turn over ``Delta t`` is at least ``pi``."""
    return sp.Ge(sp.Abs(sp.Symbol("Delta_theta", real=True)), turn_bound_expr(sp.Integer(2)))


@cache
def check_integral() -> Evidence:
    """Prove eqs. (22)–(23): ``|Delta theta| >= int 2 pi v_max / (2R) dt = pi`` exactly.

    The integral is machine-checked; that ``beta_a beta_d = 1`` holds on the whole interval
    is assumed by the paper, not shown (an informal step, searched as a spec:
    :mod:`.searched`).
    """
    weight = statement("P2-integral/weight-throughout")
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
        searched_step(weight, load_record(weight)),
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
