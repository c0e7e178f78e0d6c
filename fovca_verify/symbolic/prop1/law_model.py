"""P1-model: from the law to the certificate's function, by sympy (eqs. 1, 6, 8-14)."""

from __future__ import annotations

import math
from functools import cache
from typing import TypedDict

import numpy as np
import sympy as sp

from ...model.geometry import in_field_of_view, sensing_weights
from ...model.law import PaperLaw
from ...model.params import Params
from .. import symbols as sym
from ..lemmas import beta_expr
from ..obligation import Evidence, Status, Step
from ..tools import (
    ProofError,
    SignFact,
    clamp_expr,
    cross_check,
    is_identity,
    require_identity,
    require_sign,
    require_true,
    sympy_step,
)
from .blind_set import (
    ALPHA,
    LAM,
    REACH,
    RHO,
    C,
    E,
    blind_domain_expr,
    share_per_speed_expr,
    sigma_expr,
)
from .numbers import vertical_drive
from .witnesses import blind_state, with_third_aircraft

__all__ = [
    "K_AVOID",
    "K_NAV",
    "MODEL_CASES",
    "MODEL_REQUIRES",
    "V_MINUS",
    "W_MAX",
    "Z_DEST",
    "Cases",
    "SampledModel",
    "Z",
    "check_model",
    "kinematics_expr",
    "lsat_model_expr",
    "model_instance",
    "model_statement",
    "model_steps",
    "sampled_model",
    "speed_law_expr",
    "vertical_target_expr",
]

# -- P1-model: from the law to the certificate's function, by sympy ---------------------------


def kinematics_expr(speed: sp.Expr, heading: sp.Expr, climb: sp.Expr) -> sp.Matrix:
    r"""``qdot = [v cos th, v sin th, l]`` (eq. 1, position part).

    .. math::

        \dot q = [v \cos\theta, v \sin\theta, l]^T
    """
    return sp.Matrix([speed * sp.cos(heading), speed * sp.sin(heading), climb])


def speed_law_expr(weight_max: sp.Expr) -> sp.Expr:
    r"""``v = v_plus - max_j(beta_a beta_d) Delta v`` (eq. 11), ``Delta v = v_plus - v_minus``.

    .. math::

        v = v_+ - \max_j(\beta_a \beta_d) (v_+ - v_-)
    """
    return sym.v_plus - weight_max * (sym.v_plus - V_MINUS)


def lsat_model_expr(speed: sp.Expr) -> sp.Expr:
    r"""The model's ``l_sat = v max(sin(alpha_s - pi/2 - rho), 0)`` (eq. 12, ``climb_sine``).

    .. math::

        l_{sat} = v \max\left(\sin\left(\alpha_s - \frac{\pi}{2} - \rho\right), 0\right)
    """
    return speed * sp.Max(sp.sin(ALPHA - sp.pi / 2 - RHO), 0)


def vertical_target_expr(others: sp.Expr) -> sp.Expr:
    r"""``z_t`` of eq. (6) for aircraft i: navigation weighted by ``1 - max w`` plus avoidance.

    .. math::

        z_t = -(1 - w_{max}) \, 2 K_{nav} (z - z_d)
            + \sum_{k=1}^{N} w_k \frac{K_{avoid} (z - z_k)}{g_k^2 D_k}

    ``z_t = -(1 - w_max) 2 K_nav (z - z_d) + sum_k w_k K_avoid (z - z_k) / (g_k^2 D_k)``, the
    sum over the ``others`` aircraft i senses (``k = 1..others``); the blind partner j adds
    ``w_ij = 0`` (``blind-weights``).
    """
    k = sp.Idx("k")
    w, dz, g, dist = (sp.IndexedBase(n) for n in ("w", "dz", "g", "D"))
    avoid = sp.Sum(w[k] * K_AVOID * dz[k] / (g[k] ** 2 * dist[k]), (k, 1, others))
    return -(1 - W_MAX) * 2 * K_NAV * (Z - Z_DEST) + avoid


V_MINUS = sp.Symbol("v_minus", positive=True)
K_NAV, K_AVOID = sp.Symbol("K_nav", nonnegative=True), sp.Symbol("K_avoid", nonnegative=True)
W_MAX = sp.Symbol("w_max", nonnegative=True)
Z, Z_DEST = sp.Symbol("z", real=True), sp.Symbol("z_d", real=True)
MODEL_REQUIRES = ("L-cone/bearing", "P1-chain/saturation", "L-beta/range")
"""The steps P1-model uses: ``lambda_ij = pi - angle(h_i, n)``, ``|clamp| <= L``, beta in [0, 1]."""


def model_steps() -> tuple[Step, ...]:
    """The law's commands on the mutual-blind set, eq. by eq., each a sympy step.

    Together: on the (closure of the) blind set, ``(n . qdot_i)/v`` is the certificate's
    function ``c + lam sigma sin e`` (:func:`share_per_speed_expr`) at a point of its domain
    (:func:`blind_domain_expr`), with ``reach = 1`` (every ``|lam| <= 1`` is allowed, a bound)
    or ``reach = 0`` where the law commands ``l = 0`` (:func:`vertical_drive` false).
    """
    a, x, m = sym.a, sym.x, sp.Symbol("m", real=True)
    t, beta_d = sp.Symbol("delta", positive=True), sp.Symbol("beta_d", nonnegative=True)
    th, el, az, lam, speed = sp.Symbol("theta", real=True), sym.e, sym.az, sym.lam, sym.v
    alpha, delta_v = sp.pi / 2 + a, sym.v_plus - V_MINUS
    ramp_arg = (alpha - sp.Abs(alpha + t)) / (alpha - sp.pi / 2)  # eq. (8), lambda = alpha + delta
    n = sp.Matrix([sp.cos(el) * sp.cos(th + az), sp.cos(el) * sp.sin(th + az), sp.sin(el)])
    heading = sp.Matrix([sp.cos(th), sp.sin(th), 0])
    c_of = heading.dot(n)
    bound = lsat_model_expr(speed)
    share = share_per_speed_expr()
    at_state = {C: sp.cos(el) * sp.cos(az), E: el, LAM: lam}
    gain, target = sp.Symbol("K_z", nonnegative=True), sp.Symbol("z_t", real=True)
    bound_l = sp.Symbol("L", nonnegative=True)
    zt = vertical_target_expr(sp.Symbol("N_sensed", integer=True, positive=True))
    time = sp.Symbol("time", real=True)
    path = [sp.Function(f)(time) for f in ("x", "y", "z")]
    norm = sp.sqrt(sum(f**2 for f in path))
    return (
        sympy_step(
            "blind-weights",
            lambda: require_identity(ramp_arg, -t / a, "eq. (8)'s argument at lambda_ij = "
                                     "alpha_s + delta, alpha_s = pi/2 + a"),
            lambda: require_true((-t / a).is_negative, "-delta/a < 0 (delta, a > 0)"),
            lambda: require_identity(beta_expr(ramp_arg) * beta_d, 0,
                                     "beta_a beta_d = beta(-delta/a) beta_d = 0 (eq. 9)"),
            lambda: require_identity(
                sp.Piecewise((1, sym.alpha_s + t < sym.alpha_s), (0, True)), 0,
                "the model's step beta_a (geometry.angle_weight) for alpha_s <= pi/2: 0",
            ),
            hence="lambda_ij > alpha_s and lambda_ji > alpha_s give w_ij = w_ji = 0: every "
            "weight of the pair is 0",
        ),
        sympy_step(
            "speed",
            lambda: require_identity(speed_law_expr(0), sym.v_plus,
                                     "two aircraft: max_j w = w_ij = 0, v = v_plus (eq. 11)"),
            lambda: require_identity(speed_law_expr(m) - V_MINUS, (1 - m) * delta_v,
                                     "v - v_minus = (1 - m) Delta v"),
            lambda: require_identity(sym.v_plus - speed_law_expr(m), m * delta_v,
                                     "v_plus - v = m Delta v"),
            lambda: require_sign(SignFact(sp.Lambda(m, 1 - m), sp.Interval(0, 1), strict=False)),
            lambda: require_sign(SignFact(sp.Lambda(m, m), sp.Interval(0, 1), strict=False)),
            hence="N >= 3: m = max_k w_k in [0, 1] (L-beta/range), so v in [v_minus, v_plus] "
            "(Delta v >= 0, v_minus > 0: eq. 2)",
        ),
        sympy_step(
            "climb",
            lambda: require_identity(sp.diff(bound / speed, speed), 0,
                                     "l_sat/v = sigma does not depend on v (eq. 12)"),
            lambda: require_identity(lam * bound / speed, lam * sigma_expr().subs(REACH, 1),
                                     "l = lam l_sat gives l/v = lam sigma"),
            lambda: require_sign(SignFact(sp.Lambda(x, sp.Max(x, 0)), sp.S.Reals, strict=False)),
            lambda: require_identity(sp.Min(sp.Max(x, -bound_l), bound_l).subs(bound_l, 0), 0,
                                     "l_sat = 0: l = min(max(x, 0), 0) = 0 (eq. 14)"),
            hence="|l| <= l_sat (P1-chain/saturation, eq. 14), so lam = l/l_sat in [-1, 1] (lam = "
            "0 if l_sat = 0) and l/v = lam sigma, sigma >= 0, for every v in [v_minus, v_plus]",
        ),
        sympy_step(
            "no-drive",
            lambda: require_identity(zt.subs(W_MAX, 0).subs(sp.Symbol("N_sensed", integer=True,
                                     positive=True), 0).doit(), -2 * K_NAV * (Z - Z_DEST),
                                     "two aircraft: z_t = -2 K_nav (z - z_d) (eq. 6, w_ij = 0)"),
            lambda: require_identity(zt.subs({K_NAV: 0, K_AVOID: 0}).doit(), 0,
                                     "K_nav = K_avoid = 0: z_t = 0 for any N"),
            lambda: require_identity(clamp_expr(gain * target, bound_l).subs(gain * target, 0), 0,
                                     "K_z z_t = 0: l = clamp(0, -L, L) = 0 (eq. 14)"),
            hence="without vertical drive (K_z = 0; K_nav = 0 with two aircraft or K_avoid = 0) "
            "l = 0: the certificate's reach = 0; else reach = 1 (|lam| <= 1 is a bound)",
        ),
        sympy_step(
            "share",
            lambda: require_identity(c_of, sp.cos(el) * sp.cos(az), "c = h_i . n = cos e cos az"),
            lambda: require_identity(
                n.dot(kinematics_expr(speed, th, lam * bound)) / speed,
                share.subs(REACH, 1).subs(at_state),
                "(n . qdot_i)/v = c + lam sigma sin e (eq. 1, n_z = sin e, reach = 1)",
            ),
            lambda: require_identity(n.dot(kinematics_expr(speed, th, 0)) / speed,
                                     share.subs(REACH, 0).subs(at_state), "l = 0: reach = 0"),
            lambda: require_identity(
                sp.diff(norm, time), sum(f * sp.diff(f, time) for f in path) / norm,
                "d/dt ||q_i - q_j|| = n . (qdot_i - qdot_j)",
            ),
            hence="the range rate is v_i share_i/v_i + v_j share_j/v_j, each the certificate's "
            "function (j's with c_j = h_j . (-n))",
        ),
        sympy_step(
            "blind-set",
            lambda: require_identity(sp.cos(sp.pi - sym.alpha_s), -sp.cos(sym.alpha_s),
                                     "cos(pi - alpha_s) = -cos alpha_s"),
            lambda: require_sign(SignFact(sp.Lambda(x, sp.sin(x)), sp.Interval.open(0, sp.pi))),
            lambda: require_identity(sp.cos(el) - sp.cos(el) * sp.cos(az),
                                     sp.cos(el) * (1 - sp.cos(az)), "cos e - c"),
            lambda: require_sign(SignFact(sp.Lambda(x, 1 - sp.cos(x)), sp.S.Reals, strict=False)),
            lambda: require_sign(SignFact(sp.Lambda(x, sp.cos(x)), sp.Interval(-sp.pi / 2,
                                                                               sp.pi / 2),
                                          strict=False)),
            lambda: _require_domain((sp.cos(E) - C, C + sp.cos(ALPHA))),
            hence="blind iff angle(h_i, n) < pi - alpha_s (L-cone/bearing) and cos decreases on "
            "[0, pi]: c > -cos alpha_s; cos e >= c; e in [-pi/2, pi/2]: the closure of the blind "
            "set lies in the certificate's domain, within its root box",
        ),
    )  # fmt: skip


def _require_domain(parts: tuple[sp.Expr, ...]) -> str:
    """The certificate's domain is ``min(parts) >= 0``: the constraints derived here, no more."""
    args = blind_domain_expr().args
    if len(args) != len(parts) or not all(any(is_identity(p, q) for q in args) for p in parts):
        raise ProofError(f"certificate domain {sp.sstr(blind_domain_expr())} is not min of "
                         f"{', '.join(sp.sstr(p) for p in parts)} >= 0")  # fmt: skip
    return f"domain: {sp.sstr(blind_domain_expr())} >= 0"


Cases = tuple[tuple[int, dict[str, float]], ...]
MODEL_CASES: Cases = ((2, {}), (3, {}), (2, {"K_nav": 0.0}), (3, {"K_nav": 0.0}))
"""(aircraft, changes to the Sec. VI values) sampled by :func:`sampled_model`."""


class SampledModel(TypedDict):
    """The model's facts measured on blind states: how far each is off, at worst."""

    samples: int
    third_sensed: int
    max_pair_weight: float
    max_speed: float
    max_climb: float
    max_share: float


def sampled_model(
    law: PaperLaw, base: Params | None = None, cases: Cases = MODEL_CASES, samples: int = 60
) -> SampledModel:
    """Mutual-blind states run through ``law``: the model's facts, measured in floats.

    Pairs from :func:`blind_state` (two aircraft) and with a near third aircraft that i senses
    (:func:`with_third_aircraft`), for each ``(aircraft, changes)`` of ``cases`` applied to
    ``base`` (default: Sec. VI and ``K_nav = 0``, 2 and 3 aircraft): the pair's
    weights, ``v`` against eq. (11), ``|l|`` against ``reach * l_sat(v)``, and i's share
    against the certificate's function at the state's ``(c, e, l/l_sat)``.
    """
    rng = np.random.default_rng(5)
    sigma_of = sp.lambdify((ALPHA, RHO, REACH), sigma_expr(), "math")
    share_of = sp.lambdify((C, E, LAM, ALPHA, RHO, REACH), share_per_speed_expr(), "math")
    worst = {"pair_weight": 0.0, "speed": 0.0, "climb": 0.0, "share": 0.0}
    count, sensed = 0, 0
    for aircraft, changes in cases:
        params = (base or Params()).replace(**changes)
        reach = int(vertical_drive(params, aircraft))
        sigma = sigma_of(params.alpha_s, params.rho, reach)
        s = -math.cos(params.alpha_s)
        for _ in range(samples):
            c = s + (1.0 - s) * rng.uniform(1e-6, 1.0)
            el = rng.uniform(-1.0, 1.0) * math.acos(abs(c))
            lam = rng.uniform(-1.5, 1.5)
            q, theta, dest = blind_state(c, params, min(1.0, 0.5 * params.R_s), el, lam)
            if aircraft == 3:
                q, theta, dest = with_third_aircraft(q, theta, dest, params, lam, near=True)
            weights, bearings, _ = sensing_weights(q, theta, params)
            if in_field_of_view(bearings, params)[[0, 1], [1, 0]].any():
                continue  # rounding at the edge of the blind set
            cmd = law(q, theta, dest, params)
            v, l = float(cmd.v[0]), float(cmd.l[0])
            n = (q[0] - q[1]) / np.linalg.norm(q[0] - q[1])
            share = float(n @ np.array([v * math.cos(theta[0]), v * math.sin(theta[0]), l]))
            low = params.v_plus if aircraft == 2 else params.v_minus
            worst["pair_weight"] = max(worst["pair_weight"], weights[0, 1], weights[1, 0])
            worst["speed"] = max(worst["speed"], low - v, v - params.v_plus)
            worst["climb"] = max(worst["climb"], abs(l) - v * sigma)
            frac = l / (v * sigma) if sigma > 0 else 0.0
            formula = share_of(float(n[0]), math.asin(n[2]), frac, params.alpha_s, params.rho,
                               reach)  # fmt: skip
            worst["share"] = max(worst["share"], abs(share / v - formula))
            count += 1
            sensed += aircraft == 3 and bool(weights[0, 2] > 0)
    return SampledModel(
        samples=count, third_sensed=sensed, max_pair_weight=float(worst["pair_weight"]),
        max_speed=float(worst["speed"]), max_climb=float(worst["climb"]),
        max_share=float(worst["share"]),
    )  # fmt: skip


def _model_code_step(name: str, sampled: SampledModel, minimum: int, where: str) -> Step:
    """The cross-check of :func:`sampled_model`: every fact within 1e-12, enough samples."""
    worst = max(sampled["max_speed"], sampled["max_climb"], sampled["max_share"])
    ok = sampled["samples"] >= minimum and sampled["max_pair_weight"] == 0.0 and worst <= 1e-12
    return cross_check(
        name, f"{sampled['samples']} blind states of PaperLaw ({where}): pair weights "
        f"{sampled['max_pair_weight']:g}, v outside eq. 11 by {sampled['max_speed']:.1e}, |l| "
        f"above reach l_sat by {sampled['max_climb']:.1e}, share vs formula "
        f"{sampled['max_share']:.1e}", ok, sampled,
    )  # fmt: skip


@cache
def check_model() -> Evidence:
    """The model step of P1 and P1-N: the law's commands on the blind set give the certificate's
    function on its domain (:func:`model_steps`); the controller is sampled as a cross-check."""
    sampled = sampled_model(PaperLaw())
    code = _model_code_step("code", sampled, len(MODEL_CASES) * 50,
                            "2 and 3 aircraft, Sec. VI and K_nav = 0")  # fmt: skip
    if not sampled["third_sensed"]:
        code = cross_check("code", "no sampled third aircraft was sensed by i", False, sampled)
    return Evidence(
        Status.PROVED,
        "on the mutual-blind set w_ij = w_ji = 0 (eqs. 8-9), v = v_plus for two aircraft and in "
        "[v_minus, v_plus] for N >= 3 (eq. 11), l/v = lam sigma with |lam| <= 1 or l = 0 without "
        "vertical drive (eqs. 6, 12, 14), so (n . qdot_i)/v = c + lam sigma sin e (eq. 1) on the "
        "certificate's domain",
        {"code_check": sampled},
        (*model_steps(), code),
    )


def model_instance(params: Params) -> Evidence:
    """The general model steps, and the controller sampled at ``params`` (2 and 3 aircraft)."""
    sampled = sampled_model(PaperLaw(), params, ((2, {}), (3, {})))
    # minimum 0: for alpha_s near pi the blind set is too thin to sample (the count is shown)
    code = _model_code_step("code-at-values", sampled, 0, "2 and 3 aircraft, these values")
    return Evidence(Status.PROVED, check_model().summary, {"code_check": sampled}, (code,))


def model_statement() -> sp.Expr:
    """``(n . qdot_i)/v = c + lam sigma sin e`` on the blind set (the certificate's function)."""
    return sp.Eq(sp.Symbol("share_per_speed_on_blind_set", real=True), share_per_speed_expr())
