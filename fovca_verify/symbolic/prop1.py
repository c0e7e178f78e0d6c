"""Proposition 1: two aircraft that do not see each other do not close their range.

Geometry (Fig. 2). Let ``n`` be the unit vector from j to i, ``h_i = [cos th_i, sin th_i, 0]``
and ``c = h_i . n``. With the faithful bearing (Fig. 1), ``lambda_ij = angle(h_i, -n)``, so i is
blind to j iff ``lambda_ij > alpha_s`` iff ``c > s := sin(alpha_s - pi/2) = -cos(alpha_s)``.
When neither aircraft sees the other every weight ``beta_a beta_d`` is 0, so (eqs. 11, 14)
``v = v_plus`` and ``l = clamp(K_z z_t, +-l_sat)`` with ``z_t`` from the navigation field alone,
which reaches any value in ``[-l_sat, l_sat]`` by the choice of destination (``P1-model``
proves these model facts by sympy, eq. by eq.; P1, P1-N and P1-closed-form rest on it). The
range rate is

    d/dt ||q_i - q_j|| = n . qdot_i + (-n) . qdot_j,

and i's share is ``v c + l n_z``. Writing ``n_z = sin e``, ``c = cos e cos az``:

    v c + l sin e >= v c - L sqrt(1 - c^2) =: phi(c),      L = l_sat,

with equality at ``az = 0``, ``l = -L sign(e)``. ``phi`` is convex and, for ``c >= 0``,
increasing, so the infimum over the (open) blind set is
``m* = phi(s) = v sin a - L cos a`` with ``a = alpha_s - pi/2`` — not attained. Prop. 1 holds
iff ``m* >= 0`` iff ``L <= v tan a``; the paper's chain (eqs. 16–19) asks for the stronger
``L < v sin a``.

Statuses come from certificates (:mod:`.certificate`, re-checked by :mod:`.checker`): ``P1``
(two aircraft) and ``P1-N`` (a blind pair among ``N >= 3``) prove ``c + lam sigma sin e > 0``
on the closure of the blind set by arb bisection, or hold a negative point that a state run
through the controller confirms; ``P1-closed-form`` is the sign of ``m*`` alone. From two
aircraft to many: others that i senses set ``v`` anywhere in ``[v_minus, v_plus]`` and, by
their avoidance terms, drive ``l`` to ``+-l_sat`` even with ``K_nav = 0``.
"""

from __future__ import annotations

import math
from fractions import Fraction
from functools import cache
from typing import Any

import numpy as np
import sympy as sp
from flint import arb, ctx

from ..model.geometry import angle_between, in_field_of_view, sensing_weights, velocities
from ..model.law import PaperLaw
from ..model.params import HALF_PI, Params, rho_boundary
from . import symbols as sym
from .certificate import Attempt, attempt, exact_params
from .certify import ExactBox, certify_sign, lower_float, upper_float
from .lemmas import beta_expr
from .obligation import Evidence, Obligation, Status, Step
from .tools import (
    ProofError,
    SignFact,
    clamp_expr,
    clamp_steps,
    cross_check,
    exact,
    exact_sign,
    is_identity,
    open_interval_of,
    require_identity,
    require_sign,
    require_true,
    sympy_step,
)

# -- the statements ------------------------------------------------------------------------


def contribution_expr() -> sp.Expr:
    """i's share of the range rate on the blind set, ``v cos e cos az + lam L sin e``.

    Eq. (16) compares its two parts: ``v_{h,n} = v c`` and ``v_{z,n} = l n_z``, ``l = lam L``.
    """
    return sym.v * sp.cos(sym.e) * sp.cos(sym.az) + sym.lam * sym.L * sp.sin(sym.e)


def phi_expr(arg: sp.Expr = sym.c) -> sp.Expr:
    """The worst case over the vertical command at fixed ``c``: ``v c - L sqrt(1 - c^2)``."""
    return sym.v * arg - sym.L * sp.sqrt(1 - arg**2)


def margin_expr() -> sp.Expr:
    """The exact infimum ``m* = v sin a - L cos a`` (``a = alpha_s - pi/2``), Prop. 1."""
    return sym.v * sp.sin(sym.a) - sym.L * sp.cos(sym.a)


def rho_boundary_expr() -> sp.Expr:
    """``rho* = a - asin(tan a)``: below it (and for ``tan a < 1``) Prop. 1 fails."""
    return sym.a - sp.asin(sp.tan(sym.a))


def p1_statement() -> sp.Expr:
    """Prop. 1: on the mutual-blind set the commanded velocities do not reduce the range."""
    return sp.Ge(sp.Symbol("range_rate_on_blind_set", real=True), 0)


def p1n_statement() -> sp.Expr:
    """Prop. 1 for N aircraft: ``n . qdot_i >= 0`` and ``-n . qdot_j >= 0`` on the blind set."""
    return sp.Ge(sp.Symbol("own_share_on_blind_set", real=True), 0)


def reduction_statement() -> sp.Expr:
    """``inf_{blind} (n . qdot_i) = v sin a - L cos a`` (Prop. 1, eqs. 16–19 made exact)."""
    return sp.Eq(sp.Symbol("inf_blind_share", real=True), margin_expr())


def chain_statement() -> sp.Expr:
    """Eq. (19): ``v sin mu >= v sin a > v sin(a - rho) = l_sat >= |l| cos gamma``."""
    mu, gamma = sp.symbols("mu gamma", positive=True)
    return sp.And(
        sym.v * sp.sin(mu) >= sym.v * sp.sin(sym.a),
        sym.v * sp.sin(sym.a) > sym.v * sp.sin(sym.a - sym.rho_pos),
        sym.v * sp.sin(sym.a - sym.rho_pos) >= sym.L * sp.cos(gamma),
    )


# -- numbers: the model's vertical bound and the exact margin in arb -------------------------


def sine_ball(x: float | arb) -> arb:
    """``sin(x)`` as an arb ball (a float ``x`` is taken as the exact binary number it is)."""
    return arb(x).sin()


def margin_angle_ball(params: Params) -> arb:
    """``alpha_s - pi/2 - rho`` in arb from the exact parameters (no float ``pi/2``)."""
    return arb(params.alpha_s) - arb.pi() / 2 - arb(params.rho)


def vertical_drive(params: Params, aircraft: int = 2) -> bool:
    """Whether the law can command a member of a mutually blind pair any ``l`` in
    ``[-l_sat, l_sat]`` (else ``l = 0``).

    The vertical command is ``clamp(K_z z_t, +-l_sat)`` (eq. 14), ``z_t`` the vertical part
    of ``-grad V_tot`` (eq. 6). Blind to each other, the pair contributes no avoidance term.
    With two aircraft ``z_t = -2 K_nav (z - z_dest)`` alone: every ``l`` in ``[-l_sat, l_sat]``
    is reachable iff ``K_z K_nav > 0``, else ``l = 0``. With ``aircraft >= 3`` a third aircraft
    that i senses adds ``beta_a beta_d K_avoid (z_i - z_k) / (d^2 D)``, unbounded as it comes
    close: ``l`` reaches ``+-l_sat`` also when ``K_nav = 0``, as soon as ``K_avoid > 0``.
    """
    drive = params.K_nav > 0 or (aircraft >= 3 and params.K_avoid > 0)
    return params.K_z > 0 and drive


def reachable_climb(params: Params, aircraft: int = 2) -> float:
    """``L / v`` that the model can command on the blind set (see :func:`vertical_drive`)."""
    return params.climb_sine if vertical_drive(params, aircraft) else 0.0


def _sigma_ball(params: Params, aircraft: int = 2) -> arb:
    """``max(sin(alpha_s - pi/2 - rho), 0)`` in arb, or 0 when no climb is reachable."""
    if not vertical_drive(params, aircraft):
        return arb(0)
    return sine_ball(margin_angle_ball(params)).max(arb(0))


def margin_ball(params: Params, aircraft: int = 2) -> arb:
    """``m*/v = -(cos alpha_s + sigma sin alpha_s)``: its sign is the sign of Prop. 1."""
    alpha = arb(params.alpha_s)
    return -(alpha.cos() + _sigma_ball(params, aircraft) * alpha.sin())


def margin_sign(params: Params, aircraft: int = 2) -> int:
    """Certified sign of ``m*`` (+1: Prop. 1 holds, -1: fails, 0: undecided at 2048 bits)."""
    return certify_sign(lambda _prec: margin_ball(params, aircraft))


def infimum_per_speed(params: Params, aircraft: int = 2, widen: float = 0.0) -> float:
    """The exact infimum of i's share over the blind set, divided by ``v`` (float).

    ``phi`` is convex with its minimum ``-sqrt(1 + sigma^2)`` at ``c = -1/sqrt(1 + sigma^2)``;
    over ``c in (s, 1]`` the infimum is ``phi(s)`` if ``s`` lies right of that point. With
    ``widen`` (a bearing error, radians) the blind set is ``lam > alpha_s - widen``.
    """
    sigma = reachable_climb(params, aircraft)
    s = -math.cos(params.alpha_s - widen)
    if s >= -1.0 / math.sqrt(1.0 + sigma * sigma):
        return s - sigma * math.sqrt(max(1.0 - s * s, 0.0))
    return -math.sqrt(1.0 + sigma * sigma)


# -- the certified statements: share per speed on the blind set, and the closed form -----------

_C, _E, _LAM = sp.Symbol("c"), sp.Symbol("e"), sp.Symbol("lam")
_ALPHA, _RHO, _REACH = sp.Symbol("alpha_s"), sp.Symbol("rho"), sp.Symbol("reach")
BLIND_NOTE = (
    "i's share of the range rate per unit speed, (n . qdot_i)/v = c + lam sigma sin e, on the "
    "closure of the mutual-blind set: c = h_i . n >= -cos(alpha_s) (i blind to j), e the "
    "elevation of n, cos e >= c (an azimuth realises c), lam = l/l_sat in [-1, 1]; "
    "sigma = reach * max(sin(alpha_s - pi/2 - rho), 0) (eq. 12), reach = 1 iff the model can "
    "command any l in [-l_sat, l_sat] there"
)


def _sigma_expr() -> sp.Expr:
    return _REACH * sp.Max(sp.sin(_ALPHA - sp.pi / 2 - _RHO), 0)


def share_per_speed_expr() -> sp.Expr:
    """``c + lam sigma sin e``: i's share of the range rate over ``v`` (eq. 16, Fig. 2)."""
    with sp.evaluate(False):
        return _C + _LAM * _sigma_expr() * sp.sin(_E)


def blind_domain_expr() -> sp.Expr:
    """``min(cos e - c, c + cos alpha_s) >= 0``: realisable, and i blind to j (L-cone)."""
    with sp.evaluate(False):
        return sp.Min(sp.cos(_E) - _C, _C + sp.cos(_ALPHA))


def closed_form_expr() -> sp.Expr:
    """``m*/v = sin a - sigma cos a = -cos alpha_s - sigma sin alpha_s`` (P1-reduction)."""
    with sp.evaluate(False):
        return -sp.cos(_ALPHA) - _sigma_expr() * sp.sin(_ALPHA)


def _exact_params(params: Params, aircraft: int) -> dict[str, Fraction]:
    reach = int(vertical_drive(params, aircraft))
    return exact_params({"alpha_s": params.alpha_s, "rho": params.rho, "reach": reach})


def blind_root(params: Params) -> ExactBox:
    """``c in [s-, 1]``, ``e in [-E, E]``, ``lam in [-1, 1]``: exact, around the blind set.

    ``s- <= -cos(alpha_s)`` and ``E > pi/2`` are binary floats rounded outward from arb balls;
    the domain constraint cuts the box down to the blind set exactly.
    """
    s_low = max(lower_float(-arb(params.alpha_s).cos()), -1.0)
    half_pi = upper_float(arb.pi() / 2)
    return ((Fraction(s_low), Fraction(1)), (-Fraction(half_pi), Fraction(half_pi)),
            (Fraction(-1), Fraction(1)))  # fmt: skip


def certify_blind_set(
    params: Params, aircraft: int = 2, max_boxes: int = 20_000, obligation: str = "P1"
) -> Attempt:
    """Prove ``c + lam sigma sin e > 0`` on the closure of the blind set by arb bisection.

    Every ``(c, e)`` with ``cos e >= c`` is realised by an azimuth ``az = acos(c / cos e)``,
    so the closure of the blind set is the box cut by ``min(cos e - c, c + cos alpha_s) >= 0``.
    ``lam`` is carried whole (the share is linear in it). No use is made of the reduction to
    ``phi`` (P1-reduction): this is an independent route to the sign of the infimum.
    """
    return attempt(
        obligation, share_per_speed_expr(), ("c", "e", "lam"), blind_root(params),
        _exact_params(params, aircraft), domain=blind_domain_expr(), split=(0, 1),
        max_boxes=max_boxes, note=BLIND_NOTE,
    )  # fmt: skip


# -- witnesses, re-checked with the package's controller ---------------------------------------


def recheck_state(
    q: np.ndarray, theta: np.ndarray, dest: np.ndarray, params: Params, law: PaperLaw
) -> dict[str, Any]:
    """Aircraft 0 and 1 blind to each other? Their shares and range rate under the law."""
    weights, lam, gaps = sensing_weights(q, theta, params, law.bearing)
    cmd = law(q, theta, dest, params)
    qdot = velocities(theta, cmd.v, cmd.l)
    n = (q[0] - q[1]) / np.linalg.norm(q[0] - q[1])
    seen = in_field_of_view(lam, params)
    pair_weights = (weights[0, 1], weights[1, 0])
    return {
        "both_blind": bool(not seen[0, 1] and not seen[1, 0] and pair_weights == (0.0, 0.0)),
        "range_rate": float(n @ (qdot[0] - qdot[1])),
        "share_i": float(n @ qdot[0]),
        "share_j": float(-n @ qdot[1]),
        "gap": float(gaps[0, 1]),
        "bearings_deg": [float(np.degrees(lam[0, 1])), float(np.degrees(lam[1, 0]))],
        "i_senses": [float(w) for w in weights[0, 2:]],
        "commands": {"v": cmd.v.tolist(), "l": cmd.l.tolist(), "u": cmd.u.tolist()},
    }


def blind_state(
    c: float, params: Params, gap: float = 1.0, e: float | None = None, lam: float = -1.0
) -> tuple[np.ndarray, ...]:
    """A mutual-blind pair with ``h_i . n = h_j . (-n) = c``, elevation ``e`` of ``n``.

    ``q_j = 0``, ``q_i = (2r + gap) n``, ``n = (c, sqrt(cos^2 e - c^2), sin e)`` (default
    ``e = acos c``); ``th_i = 0``, ``th_j = pi``. The destinations ask for ``l_i = lam l_sat``
    and ``l_j = -lam l_sat`` through the navigation term (saturated for ``|lam| = 1``).
    """
    el = math.acos(min(max(c, -1.0), 1.0)) if e is None else e
    n = np.array([c, math.sqrt(max(math.cos(el) ** 2 - c * c, 0.0)), math.sin(el)])
    q = np.array([(2.0 * params.r + gap) * n, np.zeros(3)])
    theta = np.array([0.0, math.pi])
    gain = 2.0 * params.K_z * params.K_nav
    drop = (
        lam * params.l_sat(params.v_plus) / gain + (lam if abs(lam) == 1.0 else 0.0)
        if gain > 0
        else 0.0
    )
    dest = q + np.array([[0.0, 0.0, drop], [0.0, 0.0, -drop]])
    return q, theta, dest


def with_third_aircraft(
    q: np.ndarray, theta: np.ndarray, dest: np.ndarray, params: Params, lam: float, near: bool
) -> tuple[np.ndarray, ...]:
    """Add aircraft k ahead of i, 45 deg above (``lam < 0``) or below it; its destination is
    its own position. ``near``: so close that i senses it (``beta_a = beta_d = 1``) and its
    avoidance term drives ``l_i`` towards ``lam l_sat`` even with ``K_nav = 0``; else beyond
    ``R_s``, unsensed (the navigation term drives, as for two aircraft)."""
    up = -1.0 if lam > 0 else 1.0
    gap = min(0.5, 0.5 * params.R_s) if near else params.R_s + 1.0
    k = q[0] + (2.0 * params.r + gap) * np.array([math.sqrt(0.5), 0.0, up * math.sqrt(0.5)])
    return np.vstack([q, k]), np.append(theta, 0.0), np.vstack([dest, k])


def point_witness(
    point: tuple[Fraction, ...], params: Params, aircraft: int, law: PaperLaw
) -> dict[str, Any] | None:
    """The state of a negative point ``(c, e, lam)`` of the prover, re-checked; or None."""
    c, e, lam = (float(x) for x in point)
    gap = min(1.0, 0.5 * params.R_s)
    q, theta, dest = blind_state(c, params, gap, e, lam)
    where = {"c": c, "e": e, "lam": lam}
    if aircraft == 2:
        return _rechecked((q, theta, dest), params, law, aircraft, where)
    for near in (True, False):
        state = with_third_aircraft(q, theta, dest, params, lam, near)
        found = _rechecked(state, params, law, aircraft, where)
        if found is not None:
            return found
    return None


def _rechecked(
    state: tuple[np.ndarray, ...], params: Params, law: PaperLaw, aircraft: int,
    where: dict[str, float],
) -> dict[str, Any] | None:  # fmt: skip
    q, theta, dest = state
    check = recheck_state(q, theta, dest, params, law)
    # two aircraft: the pair's range rate; N >= 3: i's own share (the statement of P1-N)
    closing = check["range_rate"] if aircraft == 2 else check["share_i"]
    if check["both_blind"] and closing < 0.0:
        return {**where, "aircraft": len(q), "q": q.tolist(), "theta": theta.tolist(),
                "dest": dest.tolist(), **check}  # fmt: skip
    return None


def find_witness(
    params: Params, law: PaperLaw = PaperLaw(), aircraft: int = 2
) -> dict[str, Any] | None:
    """A mutual-blind state closing the range, found along ``e = acos c`` and re-checked."""
    sigma = reachable_climb(params, aircraft)
    s = -math.cos(params.alpha_s)
    start = max(s, -1.0 / math.sqrt(1.0 + sigma * sigma))
    delta = 0.25 * (1.0 - start)
    while delta > 1e-13:
        c = start + delta
        if c < 1.0 and c - sigma * math.sqrt(1.0 - c * c) < 0.0:
            found = point_witness((Fraction(c), Fraction(math.acos(c)), Fraction(-1)), params,
                                  aircraft, law)  # fmt: skip
            if found is not None:
                return found
        delta *= 0.5
    return None


# -- P1-model: from the law to the certificate's function, by sympy ---------------------------


def kinematics_expr(speed: sp.Expr, heading: sp.Expr, climb: sp.Expr) -> sp.Matrix:
    """``qdot = [v cos th, v sin th, l]`` (eq. 1, position part)."""
    return sp.Matrix([speed * sp.cos(heading), speed * sp.sin(heading), climb])


def speed_law_expr(weight_max: sp.Expr) -> sp.Expr:
    """``v = v_plus - max_j(beta_a beta_d) Delta v`` (eq. 11), ``Delta v = v_plus - v_minus``."""
    return sym.v_plus - weight_max * (sym.v_plus - _V_MINUS)


def lsat_model_expr(speed: sp.Expr) -> sp.Expr:
    """The model's ``l_sat = v max(sin(alpha_s - pi/2 - rho), 0)`` (eq. 12, ``climb_sine``)."""
    return speed * sp.Max(sp.sin(_ALPHA - sp.pi / 2 - _RHO), 0)


def vertical_target_expr(others: sp.Expr) -> sp.Expr:
    """``z_t`` of eq. (6) for aircraft i: navigation weighted by ``1 - max w`` plus avoidance.

    ``z_t = -(1 - w_max) 2 K_nav (z - z_d) + sum_k w_k K_avoid (z - z_k) / (g_k^2 D_k)``, the
    sum over the ``others`` aircraft i senses (``k = 1..others``); the blind partner j adds
    ``w_ij = 0`` (``blind-weights``).
    """
    k = sp.Idx("k")
    w, dz, g, dist = (sp.IndexedBase(n) for n in ("w", "dz", "g", "D"))
    avoid = sp.Sum(w[k] * _K_AVOID * dz[k] / (g[k] ** 2 * dist[k]), (k, 1, others))
    return -(1 - _W_MAX) * 2 * _K_NAV * (_Z - _Z_DEST) + avoid


_V_MINUS = sp.Symbol("v_minus", positive=True)
_K_NAV, _K_AVOID = sp.Symbol("K_nav", nonnegative=True), sp.Symbol("K_avoid", nonnegative=True)
_W_MAX = sp.Symbol("w_max", nonnegative=True)
_Z, _Z_DEST = sp.Symbol("z", real=True), sp.Symbol("z_d", real=True)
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
    alpha, delta_v = sp.pi / 2 + a, sym.v_plus - _V_MINUS
    ramp_arg = (alpha - sp.Abs(alpha + t)) / (alpha - sp.pi / 2)  # eq. (8), lambda = alpha + delta
    n = sp.Matrix([sp.cos(el) * sp.cos(th + az), sp.cos(el) * sp.sin(th + az), sp.sin(el)])
    heading = sp.Matrix([sp.cos(th), sp.sin(th), 0])
    c_of = heading.dot(n)
    bound = lsat_model_expr(speed)
    share = share_per_speed_expr()
    at_state = {_C: sp.cos(el) * sp.cos(az), _E: el, _LAM: lam}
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
            lambda: require_identity(speed_law_expr(m) - _V_MINUS, (1 - m) * delta_v,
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
            lambda: require_identity(lam * bound / speed, lam * _sigma_expr().subs(_REACH, 1),
                                     "l = lam l_sat gives l/v = lam sigma"),
            lambda: require_sign(SignFact(sp.Lambda(x, sp.Max(x, 0)), sp.S.Reals, strict=False)),
            lambda: require_identity(sp.Min(sp.Max(x, -bound_l), bound_l).subs(bound_l, 0), 0,
                                     "l_sat = 0: l = min(max(x, 0), 0) = 0 (eq. 14)"),
            hence="|l| <= l_sat (P1-chain/saturation, eq. 14), so lam = l/l_sat in [-1, 1] (lam = "
            "0 if l_sat = 0) and l/v = lam sigma, sigma >= 0, for every v in [v_minus, v_plus]",
        ),
        sympy_step(
            "no-drive",
            lambda: require_identity(zt.subs(_W_MAX, 0).subs(sp.Symbol("N_sensed", integer=True,
                                     positive=True), 0).doit(), -2 * _K_NAV * (_Z - _Z_DEST),
                                     "two aircraft: z_t = -2 K_nav (z - z_d) (eq. 6, w_ij = 0)"),
            lambda: require_identity(zt.subs({_K_NAV: 0, _K_AVOID: 0}).doit(), 0,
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
                share.subs(_REACH, 1).subs(at_state),
                "(n . qdot_i)/v = c + lam sigma sin e (eq. 1, n_z = sin e, reach = 1)",
            ),
            lambda: require_identity(n.dot(kinematics_expr(speed, th, 0)) / speed,
                                     share.subs(_REACH, 0).subs(at_state), "l = 0: reach = 0"),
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
            lambda: _require_domain((sp.cos(_E) - _C, _C + sp.cos(_ALPHA))),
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


def sampled_model(
    law: PaperLaw, base: Params | None = None, cases: Cases = MODEL_CASES, samples: int = 60
) -> dict[str, Any]:
    """Mutual-blind states run through ``law``: the model's facts, measured in floats.

    Pairs from :func:`blind_state` (two aircraft) and with a near third aircraft that i senses
    (:func:`with_third_aircraft`), for each ``(aircraft, changes)`` of ``cases`` applied to
    ``base`` (default: Sec. VI and ``K_nav = 0``, 2 and 3 aircraft): the pair's
    weights, ``v`` against eq. (11), ``|l|`` against ``reach * l_sat(v)``, and i's share
    against the certificate's function at the state's ``(c, e, l/l_sat)``.
    """
    rng = np.random.default_rng(5)
    sigma_of = sp.lambdify((_ALPHA, _RHO, _REACH), _sigma_expr(), "math")
    share_of = sp.lambdify((_C, _E, _LAM, _ALPHA, _RHO, _REACH), share_per_speed_expr(), "math")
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
    return {"samples": count, "third_sensed": sensed, **{f"max_{k}": float(w) for k, w in
                                                          worst.items()}}  # fmt: skip


def _model_code_step(name: str, sampled: dict[str, Any], minimum: int, where: str) -> Step:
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


# -- P1 and P1-N: the statement, by its checked certificate ---------------------------------------


def _bnb_details(result: Attempt, params: Params, aircraft: int) -> dict[str, Any]:
    exact = infimum_per_speed(params, aircraft)
    # two aircraft blind to each other fly at v_plus (eq. 11, nothing sensed); among N >= 3 a
    # third one sensed can slow both to v_minus, so the pair's infimum is at v_minus
    speed = params.v_plus if aircraft == 2 else params.v_minus
    return {
        "aircraft": "2" if aircraft == 2 else ">= 3", "alpha_s": params.alpha_s,
        "rho": params.rho, "climb_sine": reachable_climb(params, aircraft),
        "exact_infimum_per_speed": exact, "pair_range_rate_infimum": 2 * speed * exact,
        "pair_range_rate_speed": "v_plus" if aircraft == 2 else "v_minus",
        "bnb": {**result.summary(), "complete": result.proof.outcome == "proved"},
    }  # fmt: skip


def blind_pair_instance(
    params: Params, aircraft: int = 2, law: PaperLaw = PaperLaw(), max_boxes: int = 20_000
) -> Evidence:
    """P1 (``aircraft=2``) or P1-N at ``params``: the status is the certificate's, or a witness.

    ``certified``: the checker accepts the certificate of ``share/v > 0`` on the blind set.
    ``refuted``: the prover holds a point with ``share/v <= 0`` and its state, run through
    ``law``, closes the range with both blind. ``inconclusive`` otherwise, with the bounds.
    """
    ident = "P1" if aircraft == 2 else "P1-N"
    result = certify_blind_set(params, aircraft, max_boxes, ident)
    details = _bnb_details(result, params, aircraft)
    bounds = f"inf share/v in [{result.proof.lower:.6g}, {result.proof.upper:.6g}]"
    speed = params.v_plus if aircraft == 2 else params.v_minus
    if result.certified:
        assert result.certificate is not None and result.check is not None
        details["certificate"] = result.certificate
        low = result.proof.lower
        name = "v_plus" if aircraft == 2 else "v_minus"
        each = "" if aircraft == 2 else f"each member's share >= {name} x {low:.6g}, "
        return Evidence(
            Status.CERTIFIED,
            f"{each}range rate >= 2 {name} x {low:.6g} = {2 * speed * low:.6g} > 0 on the "
            f"blind set: certificate of {result.check.leaves} leaves ({result.proof.boxes} "
            f"boxes) accepted by the checker; {bounds}",
            details,
        )
    if result.proof.outcome == "refuted" and result.proof.point is not None:
        witness = point_witness(result.proof.point, params, aircraft, law)
        witness = witness or find_witness(params, law, aircraft)
        if witness is not None:
            details["witness"] = witness
            return Evidence(
                Status.REFUTED,
                f"prover's point share/v <= 0 at (c, e, lam) = ({witness['c']:.6g}, "
                f"{witness['e']:.6g}, {witness['lam']:g}); re-checked with {witness['aircraft']} "
                f"aircraft: both blind (bearings {witness['bearings_deg'][0]:.9g}, "
                f"{witness['bearings_deg'][1]:.9g} deg), i's share {witness['share_i']:.3g}, "
                f"range rate {witness['range_rate']:.3g}",
                details,
            )
        return Evidence(
            Status.INCONCLUSIVE,
            "prover's point has share/v <= 0, but no state re-checked by the controller closes "
            f"the range (too near the edge of the blind set); {bounds}",
            details,
        )
    reason = result.check.reason if result.check is not None else f"{result.proof.outcome}"
    return Evidence(
        Status.INCONCLUSIVE,
        f"no checked certificate ({reason} after {result.proof.boxes} boxes); {bounds}",
        details,
    )


def p1_instance(params: Params, law: PaperLaw = PaperLaw(), max_boxes: int = 20_000) -> Evidence:
    """Prop. 1 for two aircraft at ``params`` (see :func:`blind_pair_instance`)."""
    return blind_pair_instance(params, 2, law, max_boxes)


def p1n_instance(params: Params, law: PaperLaw = PaperLaw(), max_boxes: int = 20_000) -> Evidence:
    """Prop. 1 for a blind pair among ``N >= 3`` aircraft (see :func:`blind_pair_instance`)."""
    return blind_pair_instance(params, 3, law, max_boxes)


GRID_ALPHA_DEG = (95.0, 100.0, 110.0, 120.0, 135.0, 160.0, 180.0)
GRID_RHO_FRACTIONS = (0.1, 0.25, 0.5, 0.9)


@cache
def check_p1() -> Evidence:
    """Prop. 1 certified for the Sec. VI values and a grid of ``(alpha_s, rho)``."""
    main = p1_instance(Params())
    if main.status is not Status.CERTIFIED:
        return main
    grid = []
    for alpha_deg in GRID_ALPHA_DEG:
        for frac in GRID_RHO_FRACTIONS:
            alpha = math.radians(alpha_deg)
            p = Params(alpha_s=alpha, rho=frac * (alpha - HALF_PI))
            ev = p1_instance(p)
            grid.append({"alpha_s_deg": alpha_deg, "rho_deg": math.degrees(p.rho),
                         "status": str(ev.status), "boxes": ev.details["bnb"]["boxes"],
                         "lower": ev.details["bnb"]["lower"]})  # fmt: skip
            if ev.status is not Status.CERTIFIED:
                return Evidence(ev.status, f"grid point {alpha_deg} deg: {ev.summary}", ev.details)
    boxes = sum(g["boxes"] for g in grid)
    return Evidence(
        Status.CERTIFIED,
        f"Sec. VI: {main.summary}; also {len(grid)} grid points (alpha_s 95-180 deg, "
        f"0 < rho < alpha_s - pi/2) certified and checked, {boxes} boxes",
        {**main.details, "grid": grid},
    )


CHANGES_FROM_TWO = (
    "from 2 to N >= 3 aircraft: others that i senses make v range over [v_minus, v_plus] "
    "(eq. 11) and, through their avoidance terms, drive l up to +-l_sat(v) even with K_nav = 0 "
    "(eqs. 6, 14); share/v = c + lam sigma sin e is unchanged, so the sign is the same "
    "certificate with reach = 1 whenever K_z > 0 and K_nav + K_avoid > 0, and the bound on each "
    "member's share is v_minus x lower instead of v_plus x lower"
)
OLD_RULE_PROBE = {"K_nav": 0.0, "rho": -0.1}
"""Where the two-aircraft rule (``l = 0`` when ``K_nav = 0``) certifies what N = 3 refutes."""


@cache
def check_p1n() -> Evidence:
    """Prop. 1 for ``N >= 3`` aircraft at the Sec. VI values, and what changes from two.

    The evidence also runs both statements at ``K_nav = 0, rho = -0.1``: two aircraft are
    certified (no vertical drive), N >= 3 is refuted by a re-checked three-aircraft state.
    """
    main = p1n_instance(Params())
    probe = Params().replace(**OLD_RULE_PROBE)
    two, many = p1_instance(probe), p1n_instance(probe)
    details = {
        **main.details, "changes_from_two": CHANGES_FROM_TWO,
        "K_nav_0": {"params": OLD_RULE_PROBE, "two_aircraft": str(two.status),
                    "n_aircraft": str(many.status), "witness": many.details.get("witness")},
    }  # fmt: skip
    return Evidence(
        main.status,
        f"{main.summary}; N >= 3 vs 2: v in [v_minus, v_plus] and l up to +-l_sat through "
        f"others' avoidance terms even at K_nav = 0 (at K_nav = 0, rho = -0.1: two aircraft "
        f"{two.status}, N >= 3 {many.status} by a three-aircraft state)",
        details,
    )


# -- P1-closed-form: the sign of m* = v sin a - l_sat cos a ---------------------------------------


def closed_form_instance(params: Params, law: PaperLaw = PaperLaw()) -> Evidence:
    """The closed form ``m*/v`` is ``> 0`` at ``params``: a certificate with no variables.

    By P1-reduction ``m*`` is the infimum of i's share on the blind set (two aircraft). Its
    sign is certified by the checker; a negative sign is refuted only by a re-checked state.
    """
    result = attempt(
        "P1-closed-form",
        closed_form_expr(),
        (),
        (),
        _exact_params(params, 2),
        note="m*/v = sin a - sigma cos a, a = alpha_s - pi/2 (P1-reduction: the infimum)",
    )
    exact = infimum_per_speed(params)
    details: dict[str, Any] = {"exact_infimum_per_speed": exact, **result.summary()}
    if result.certified:
        details["certificate"] = result.certificate
        return Evidence(Status.CERTIFIED, f"m*/v = {exact:.6g} > 0 (checked certificate)",
                        details)  # fmt: skip
    if result.proof.outcome == "refuted":
        witness = find_witness(params, law)
        if witness is not None:
            details["witness"] = witness
            return Evidence(Status.REFUTED, f"m*/v = {exact:.6g} <= 0; re-checked state with "
                            f"range rate {witness['range_rate']:.3g}", details)  # fmt: skip
    return Evidence(
        Status.INCONCLUSIVE,
        f"m*/v = {exact:.3g}: sign not certified ({result.proof.outcome})",
        details,
    )


@cache
def check_closed_form() -> Evidence:
    return closed_form_instance(Params())


# -- P1-reduction: the exact infimum, proved symbolically ----------------------------------------


@cache
def check_reduction() -> Evidence:
    """Prove the exact infimum ``m* = v sin a - L cos a`` of i's share on the blind set.

    Every step is sympy: ``|n_z| <= sqrt(1 - c^2)``; the share is linear in ``lam`` so its
    minimum over ``|lam| <= 1`` is ``-L |sin e|``; equality is reached; ``phi`` is convex and
    increasing on ``[0, 1)``, so the infimum over ``c in (s, 1]`` is ``phi(s)``, not attained.
    """
    c, e, az, x, lam = sym.c, sym.e, sym.az, sym.x, sym.lam
    share = contribution_expr()
    absolute = sp.Max(x, -x)  # |x|, in the form solveset decides
    sampled = _sampled_share_gap(Params())
    steps = (
        sympy_step(
            "normal-bound",
            lambda: require_identity(
                1 - (sp.cos(e) * sp.cos(az)) ** 2 - sp.sin(e) ** 2,
                sp.cos(e) ** 2 * sp.sin(az) ** 2,
                "1 - c^2 - n_z^2 = cos^2 e sin^2 az >= 0, so |n_z| <= sqrt(1 - c^2)",
            ),
        ),
        sympy_step(
            "vertical-worst",
            lambda: require_identity(sp.diff(share, lam, 2), 0, "share linear in lam"),
            lambda: require_sign(SignFact(sp.Lambda(x, absolute + x), sp.S.Reals, strict=False)),
            lambda: require_sign(SignFact(sp.Lambda(x, absolute - x), sp.S.Reals, strict=False)),
        ),
        sympy_step(
            "tight",
            lambda: require_identity(
                share.subs({sym.az: 0, sym.lam: -1, sym.e: sp.acos(c)}), phi_expr(c),
                "equality at az = 0, lam = -1, e = acos(c) (c in [0, 1])",
            ),
        ),
        sympy_step(
            "convex",
            lambda: require_identity(
                sp.diff(phi_expr(c), c, 2), sym.L * (1 - c**2) ** sp.Rational(-3, 2), "phi''"
            ),
            lambda: require_sign(
                SignFact(sp.Lambda(x, (1 - x**2) ** sp.Rational(-3, 2)), sp.Interval.open(-1, 1))
            ),
        ),
        sympy_step(
            "increasing",
            lambda: require_identity(
                sp.diff(phi_expr(c), c), sym.v + sym.L * c / sp.sqrt(1 - c**2), "phi'"
            ),
            lambda: require_sign(
                SignFact(sp.Lambda(x, x / sp.sqrt(1 - x**2)), sp.Interval.Ropen(0, 1),
                         strict=False)
            ),
        ),
        sympy_step(
            "at-s",
            lambda: require_identity(1 - sp.sin(sym.a) ** 2, sp.cos(sym.a) ** 2, "1 - sin^2 a"),
            lambda: require_sign(
                SignFact(sp.Lambda(x, sp.cos(x)), sp.Interval(0, sp.pi / 2), strict=False)
            ),
            lambda: require_identity(
                phi_expr(sp.sin(sym.a)).subs(sp.sqrt(1 - sp.sin(sym.a) ** 2), sp.cos(sym.a)),
                margin_expr(), "phi(sin a) = m*, with sqrt(cos^2 a) = cos a",
            ),
            lambda: require_identity(
                margin_expr().subs(sym.a, sym.alpha_s - sp.pi / 2),
                -sym.v * sp.cos(sym.alpha_s) - sym.L * sp.sin(sym.alpha_s),
                "m* in terms of alpha_s",
            ),
            lambda: require_identity(
                margin_expr().subs(sym.L, sym.v * sp.tan(sym.a)), 0, "m* = 0 iff L = v tan a"
            ),
        ),
        cross_check(
            "code", f"{sampled['samples']} blind states of PaperLaw: none below m*, formula "
            f"matches (max {sampled['max_model_mismatch']:.1e})",
            not sampled["below_margin"] and sampled["max_model_mismatch"] <= 1e-9, sampled,
        ),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "share >= v c - L sqrt(1-c^2) (tight), convex, increasing for c >= 0: inf = "
        f"v sin a - L cos a; {sampled['samples']} blind states of the controller: none below, "
        f"min/v {sampled['min_share']:.4g} vs m*/v {sampled['margin']:.4g}",
        {"code_check": sampled},
        steps,
    )


def _sampled_share_gap(params: Params, samples: int = 400) -> dict[str, Any]:
    """Random blind states run through ``PaperLaw``: i's share vs ``m*`` and vs the formula."""
    rng = np.random.default_rng(3)
    numeric = sp.lambdify((sym.v, sym.L, sym.e, sym.az, sym.lam), contribution_expr(), "math")
    s = -math.cos(params.alpha_s)
    margin = infimum_per_speed(params)
    worst, mismatch, below, count = math.inf, 0.0, 0, 0
    law = PaperLaw()
    while count < samples:
        # bias towards the edge of the blind set, where the infimum lives
        c = s + (1.0 - s) * rng.random() ** 3
        el = rng.uniform(-1.0, 1.0) * math.acos(c)  # cos el >= c
        azi = math.acos(min(1.0, c / math.cos(el))) * rng.choice([-1.0, 1.0])
        n = np.array([math.cos(el) * math.cos(azi), math.cos(el) * math.sin(azi), math.sin(el)])
        q = np.array([3.0 * params.r * n, np.zeros(3)])
        # i heads along +x (h_i . n = c); j heads along -n horizontally, away from i
        theta = np.array([0.0, math.atan2(-n[1], -n[0])])
        drop = rng.uniform(-50.0, 50.0)
        dest = np.array([q[0] + [5.0, 0.0, drop], q[1] + [0.0, 0.0, 0.0]])
        weights, lam, _ = sensing_weights(q, theta, params)
        if np.any(weights != 0.0) or np.any(in_field_of_view(lam, params)[[0, 1], [1, 0]]):
            continue
        cmd = law(q, theta, dest, params)
        share = float(n @ np.array([cmd.v[0], 0.0, cmd.l[0]]))
        lam_frac = cmd.l[0] / params.l_sat(cmd.v[0]) if params.l_sat(cmd.v[0]) > 0 else 0.0
        formula = numeric(cmd.v[0], params.l_sat(cmd.v[0]), el, azi, lam_frac)
        mismatch = max(mismatch, abs(formula - share))
        worst = min(worst, share / cmd.v[0])
        below += share / cmd.v[0] < margin - 1e-12
        count += 1
    return {"samples": count, "min_share": worst, "margin": margin, "below_margin": int(below),
            "max_model_mismatch": mismatch}  # fmt: skip


# -- P1-chain: eqs. 16-19 as printed, for symbolic alpha_s, rho, v ---------------------------------


CHAIN_VERTICES = (  # a <= mu <= pi/2 with 0 < a < pi/2
    {sym.a: 0, sp.Symbol("mu", positive=True): 0},
    {sym.a: 0, sp.Symbol("mu", positive=True): sp.pi / 2},
    {sym.a: sp.pi / 2, sp.Symbol("mu", positive=True): sp.pi / 2},
)


@cache
def check_chain() -> Evidence:
    """Prove the chain of eqs. (16)–(19) for symbolic ``alpha_s, rho, v``, and measure its slack.

    (17) ``v sin mu >= v sin a`` for ``a <= mu <= pi/2``; (18) ``|l| cos gamma <= |l| <= l_sat``;
    (19) ``v sin a > v sin(a - rho)`` (L-lsat). Their conjunction gives eq. (16) with slack
    ``v (sin a - sin(a - rho))``; the exact slack is ``m* = v sin a - l_sat cos a``. The ranges
    of ``mu`` and ``gamma`` are those of ``P1-angles/corrected``.
    """
    mu, gamma, x = sp.Symbol("mu", positive=True), sp.Symbol("gamma", positive=True), sym.x
    a = sym.a
    numeric = _chain_numbers(Params())
    steps = (
        sympy_step(
            "eq17",
            lambda: require_identity(
                sp.sin(mu) - sp.sin(a), 2 * sp.cos((mu + a) / 2) * sp.sin((mu - a) / 2),
                "sin mu - sin a",
            ),
            lambda: require_sign(
                SignFact(sp.Lambda(x, sp.cos(x)), open_interval_of((mu + a) / 2, CHAIN_VERTICES))
            ),
            lambda: require_sign(
                SignFact(sp.Lambda(x, sp.sin(x)), sp.Interval.Ropen(0, sp.pi / 4), strict=False)
            ),
        ),
        sympy_step(
            "eq18",
            lambda: require_identity(1 - sp.cos(gamma), 2 * sp.sin(gamma / 2) ** 2,
                                     "1 - cos gamma = 2 sin^2(gamma/2) >= 0"),
        ),
        clamp_steps(),
    )  # fmt: skip
    return Evidence(
        Status.PROVED,
        "valid for 0 < rho < alpha_s - pi/2 but loose: chain slack v(sin a - sin(a-rho)) = "
        f"{numeric['chain_slack']:.4g} vs exact m* = {numeric['exact_slack']:.4g} (Sec. VI); "
        "it drops cos gamma <= cos a and needs l_sat < v sin a where l_sat <= v tan a suffices",
        {"numbers": numeric},
        steps,
    )


def _chain_numbers(params: Params, samples: int = 2000) -> dict[str, Any]:
    """mu and gamma on random blind states, and the two slacks at ``params``."""
    rng = np.random.default_rng(4)
    n = rng.normal(size=(samples, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    a = params.alpha_s - HALF_PI
    blind = n[:, 0] > math.sin(a)  # h_i = x axis
    mu = HALF_PI - angle_between(np.array([1.0, 0.0, 0.0]), n[blind])
    gamma = np.arccos(np.abs(n[blind, 2]))
    v = params.v_plus
    return {
        "blind_samples": int(blind.sum()),
        "mu_below_a": int(np.sum(mu < a - 1e-12)),
        "gamma_below_a": int(np.sum(gamma < a - 1e-12)),
        # no blind sample when alpha_s is near pi (the blind cone is thin)
        "max_mu_deg": float(np.degrees(mu.max())) if mu.size else math.nan,
        "max_gamma_deg": float(np.degrees(gamma.max())) if gamma.size else math.nan,
        "chain_slack": v * (math.sin(a) - params.climb_sine),
        "exact_slack": v * infimum_per_speed(params),
    }


def chain_instance(params: Params) -> Evidence:
    """The chain's slack ``sin a - sin(a - rho)`` at ``params``, its sign decided by sympy."""
    numbers = _chain_numbers(params)
    a = exact(params.alpha_s) - sp.pi / 2
    sign = exact_sign(sp.sin(a) - sp.sin(a - exact(params.rho)))
    status = {1: Status.PROVED, None: Status.INCONCLUSIVE}.get(sign, Status.REFUTED)
    return Evidence(
        status,
        f"chain slack {numbers['chain_slack']:.4g}, exact {numbers['exact_slack']:.4g}",
        numbers,
    )


# -- P1-angles: the ranges of mu and gamma as printed --------------------------------------------


def angle_range_steps() -> tuple[Any, ...]:
    """The corrected ranges ``mu, gamma in (a, pi/2]`` on the blind set ``c > sin a``, by sympy.

    ``sin mu = c`` with ``mu in [-pi/2, pi/2]`` where sin increases, so ``mu > a``;
    ``cos gamma = |n_z| <= sqrt(1 - c^2) < sqrt(1 - sin^2 a) = cos a`` with
    ``gamma in [0, pi/2]`` where cos decreases, so ``gamma > a``. Sampling is a cross-check.
    """
    x, e, az = sym.x, sym.e, sym.az
    numbers = _chain_numbers(Params())
    return (
        sympy_step(
            "corrected",
            lambda: require_sign(
                SignFact(sp.Lambda(x, sp.cos(x)), sp.Interval.open(-sp.pi / 2, sp.pi / 2))
            ),
            lambda: require_identity(
                1 - (sp.cos(e) * sp.cos(az)) ** 2 - sp.sin(e) ** 2,
                sp.cos(e) ** 2 * sp.sin(az) ** 2, "|n_z| <= sqrt(1 - c^2)",
            ),
            lambda: require_identity(1 - sp.sin(sym.a) ** 2, sp.cos(sym.a) ** 2,
                                     "sqrt(1 - c^2) < sqrt(1 - sin^2 a) = cos a"),
            lambda: require_sign(
                SignFact(sp.Lambda(x, sp.sin(x)), sp.Interval.open(0, sp.pi / 2))
            ),
            hence="mu in (a, pi/2] (sin increases on [-pi/2, pi/2], sin mu = c > sin a) and "
            "gamma in (a, pi/2] (cos decreases on [0, pi/2], cos gamma < cos a)",
        ),
        cross_check(
            "sampled", f"{numbers['blind_samples']} random blind directions: "
            f"{numbers['mu_below_a']} with mu < a, {numbers['gamma_below_a']} with gamma < a",
            not (numbers["mu_below_a"] or numbers["gamma_below_a"]), numbers,
        ),
    )  # fmt: skip


@cache
def check_angles() -> Evidence:
    """Eqs. (17)–(18) print ``pi/2 > mu >= a`` and ``pi/2 > gamma >= a``: the upper bounds fail.

    Corrected: on the blind set ``mu, gamma in (a, pi/2]``; ``gamma`` must be read as the angle
    between ``v_z`` and the normal line (the angle between ``v_{z,n}`` and ``-n`` is 0 or pi).
    """
    params = Params()
    q, theta, dest = blind_state(1.0, params)  # j straight behind i at the same height
    check = recheck_state(q, theta, dest, params, PaperLaw())
    n = (q[0] - q[1]) / np.linalg.norm(q[0] - q[1])
    mu = HALF_PI - float(angle_between(np.array([1.0, 0.0, 0.0]), n))
    gamma = float(math.acos(abs(n[2])))
    printed_fails = check["both_blind"] and mu == HALF_PI and gamma == HALF_PI
    witness = cross_check(
        "printed-witness", f"j straight behind i at equal height, re-checked with PaperLaw: both "
        f"blind {check['both_blind']}, mu = {math.degrees(mu):.6g}, gamma = "
        f"{math.degrees(gamma):.6g} deg", printed_fails,
    )  # fmt: skip
    steps = (*angle_range_steps(), witness)
    details = {"witness": {"q": q.tolist(), "theta": theta.tolist(), **check}}
    if not printed_fails:
        return Evidence(
            Status.INCONCLUSIVE, "the printed upper bounds pi/2 > mu, gamma are not refuted by "
            "the witness", details, steps,
        )  # fmt: skip
    return Evidence(
        Status.ERRATUM,
        "as printed pi/2 > mu, gamma; but j straight behind i at equal height (both blind, "
        "re-checked) has mu = gamma = pi/2; corrected: mu, gamma in (alpha_s - pi/2, pi/2]; "
        "gamma = angle(v_z, normal line), not angle(v_z,n, -n) (that is 0 or pi)",
        details,
        steps,
    )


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


P1_HYPOTHESES = ("fov-wider-than-hemisphere", "margin-angle-positive", "margin-angle-below-fov")

OBLIGATIONS = (
    Obligation(
        "P1-chain", "eqs. (16)-(19)", "the chain of inequalities of the proof of Prop. 1",
        chain_statement, P1_HYPOTHESES, check_chain, chain_instance,
        rests_on=("L-lsat", "P1-angles/corrected"),
    ),
    Obligation(
        "P1-angles", "eqs. (17)-(18)", "the ranges pi/2 > mu, gamma >= alpha_s - pi/2",
        chain_statement, ("fov-wider-than-hemisphere",), check_angles,
    ),
    Obligation(
        "P1-reduction", "eq. (16), Fig. 2", "exact infimum of i's share of the range rate",
        reduction_statement, ("fov-wider-than-hemisphere",), check_reduction,
    ),
    Obligation(
        "P1-model", "eqs. (1), (6), (8)-(9), (11)-(14)", "on the mutual-blind set the "
        "law's commands give (n . qdot_i)/v = c + lam sigma sin e (the certificate's function)",
        model_statement, (), check_model, model_instance, rests_on=MODEL_REQUIRES,
    ),
    Obligation(
        "P1", "Prop. 1, eqs. (1), (3), (11)-(15)",
        "mutually blind aircraft: commanded velocities never reduce their range",
        p1_statement, P1_HYPOTHESES, check_p1, p1_instance, direct=True, rests_on=("P1-model",),
    ),
    Obligation(
        "P1-closed-form", "Prop. 1, eqs. (12), (16)", "the closed form m* = v sin a - l_sat cos a "
        "is > 0 (two aircraft)", margin_expr, P1_HYPOTHESES, check_closed_form,
        closed_form_instance, direct=True,
        # m* is the infimum by P1-reduction (at these values: alpha_s > pi/2 too), sigma by P1-model
        rests_on=("P1-model", "P1-reduction"),
    ),
    Obligation(
        "P1-N", "Prop. 1, eqs. (6), (11)-(15)", "N >= 3 aircraft: neither member of a mutually "
        "blind pair reduces their range by its own velocity", p1n_statement, P1_HYPOTHESES,
        check_p1n, p1n_instance, direct=True, rests_on=("P1-model",),
    ),
    Obligation(
        "P1-boundary", "Prop. 1, eqs. (12)-(13)", "the exact rho boundary of Prop. 1",
        rho_boundary_expr, ("fov-wider-than-hemisphere",), check_boundary, boundary_instance,
        rests_on=("P1-reduction",),
    ),
    Obligation(
        "P1-alpha", "Prop. 1, Sec. II", "alpha_s > pi/2 is tight for rho >= 0",
        margin_expr, (), check_alpha,
        # general facts (P1-alpha quantifies over alpha_s): the steps, not P1-reduction at values
        rests_on=("P1-reduction/tight", "P1-reduction/increasing", "P1-reduction/at-s",
                  "L-lsat/below-sin-a"),
    ),
)  # fmt: skip
