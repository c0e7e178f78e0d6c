"""Proposition 1: two aircraft that do not see each other do not close their range.

Geometry (Fig. 2). Let ``n`` be the unit vector from j to i, ``h_i = [cos th_i, sin th_i, 0]``
and ``c = h_i . n``. With the faithful bearing (Fig. 1), ``lambda_ij = angle(h_i, -n)``, so i is
blind to j iff ``lambda_ij > alpha_s`` iff ``c > s := sin(alpha_s - pi/2) = -cos(alpha_s)``.
When neither aircraft sees the other every weight ``beta_a beta_d`` is 0, so (eqs. 11, 14)
``v = v_plus`` and ``l = clamp(K_z z_t, +-l_sat)`` with ``z_t`` from the navigation field alone,
which reaches any value in ``[-l_sat, l_sat]`` by the choice of destination. The range rate is

    d/dt ||q_i - q_j|| = n . qdot_i + (-n) . qdot_j,

and i's share is ``v c + l n_z``. Writing ``n_z = sin e``, ``c = cos e cos az``:

    v c + l sin e >= v c - L sqrt(1 - c^2) =: phi(c),      L = l_sat,

with equality at ``az = 0``, ``l = -L sign(e)``. ``phi`` is convex and, for ``c >= 0``,
increasing, so the infimum over the (open) blind set is
``m* = phi(s) = v sin a - L cos a`` with ``a = alpha_s - pi/2`` — not attained. Prop. 1 holds
iff ``m* >= 0`` iff ``L <= v tan a``; the paper's chain (eqs. 16–19) asks for the stronger
``L < v sin a``.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import numpy as np
import sympy as sp
from flint import arb, ctx

from ..controller import PaperLaw
from ..geometry import angle_between, in_field_of_view, sensing_weights
from ..params import HALF_PI, Params
from . import symbols as sym
from .certify import Enclosure, certify_sign, lower_float, minimize
from .obligation import Evidence, Obligation, Status
from .tools import (
    ProofError,
    SignFact,
    clamp_steps,
    cross_check,
    exact,
    exact_sign,
    open_interval_of,
    require_identity,
    require_sign,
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


def sine_ball(x: float) -> arb:
    """``sin(x)`` as an arb ball (x is an exact binary float)."""
    return arb(x).sin()


def reachable_climb(params: Params) -> float:
    """``L / v`` that the model can command on the blind set (``Params.climb_sine``).

    The vertical command is ``clamp(K_z z_t, +-l_sat)`` with ``z_t = -2 K_nav (z - z_dest)``:
    every value in ``[-l_sat, l_sat]`` is reachable iff ``K_z K_nav > 0``, else ``l = 0``.
    """
    return params.climb_sine if params.K_z > 0 and params.K_nav > 0 else 0.0


def _sigma_ball(params: Params) -> arb:
    if reachable_climb(params) == 0.0:
        return arb(0)
    sine = sine_ball(params.alpha_s - HALF_PI - params.rho)
    if sine > 0:
        return sine
    if sine < 0:
        return arb(0)
    return arb(0).union(sine)


def margin_ball(params: Params) -> arb:
    """``phi(s) / v = -(cos alpha_s + sigma sin alpha_s)``: its sign is the sign of Prop. 1."""
    alpha = arb(params.alpha_s)
    return -(alpha.cos() + _sigma_ball(params) * alpha.sin())


def margin_sign(params: Params) -> int:
    """Certified sign of ``m*`` (+1: Prop. 1 holds, -1: fails, 0: undecided at 2048 bits)."""
    return certify_sign(lambda _prec: margin_ball(params))


def infimum_per_speed(params: Params) -> float:
    """The exact infimum of i's share over the blind set, divided by ``v`` (float).

    ``phi`` is convex with its minimum ``-sqrt(1 + sigma^2)`` at ``c = -1/sqrt(1 + sigma^2)``;
    over ``c in (s, 1]`` the infimum is ``phi(s)`` if ``s`` lies right of that point.
    """
    sigma = reachable_climb(params)
    s = -math.cos(params.alpha_s)
    if s >= -1.0 / math.sqrt(1.0 + sigma * sigma):
        return s - sigma * math.sqrt(max(1.0 - s * s, 0.0))
    return -math.sqrt(1.0 + sigma * sigma)


def rho_boundary(alpha_s: float) -> tuple[float, float] | None:
    """``(low, high)``: Prop. 1 fails exactly for ``high < rho < low`` (radians).

    ``low = a - asin(tan a)``, ``high = a - pi + asin(tan a)``; ``None`` when ``tan a >= 1``
    (``alpha_s >= 135 deg``: every ``rho`` works) or ``a <= 0``.
    """
    a = alpha_s - HALF_PI
    if a <= 0 or math.tan(a) >= 1.0:
        return None
    root = math.asin(math.tan(a))
    return a - root, a - math.pi + root


# -- branch-and-bound over the whole blind set --------------------------------------------


def certify_blind_set(params: Params, max_boxes: int = 60_000) -> Enclosure:
    """Enclose ``inf (n . qdot_i) / v`` over the closure of the blind set, by arb B&B.

    The state of the pair enters i's share only through ``c = h_i . n``, the elevation ``e``
    of ``n`` and ``lam = l / l_sat``; every ``(c, e)`` with ``cos e >= c`` is realised by an
    azimuth ``az = acos(c / cos e)``. So the blind set (closure) is the box
    ``c in [s, 1]``, ``e in [-pi/2, pi/2]``, ``lam in [-1, 1]`` cut by ``cos e - c >= 0``, and
    the share is ``c + lam sigma sin e`` (``sigma = l_sat / v``). ``lam`` is carried whole
    (the share is linear in it). No use is made of the reduction to ``phi`` (P1-reduction):
    this is an independent route to the same infimum.
    """
    s_ball = -arb(params.alpha_s).cos()
    sigma = _sigma_ball(params)

    def share(x: Any) -> arb:
        cc, el, lam = x
        return cc + lam * sigma * el.sin()

    def realisable(x: Any) -> arb:
        cc, el, _ = x
        return el.cos() - cc

    s_low = max(lower_float(s_ball), -1.0)
    box = ((s_low, 1.0), (-HALF_PI, HALF_PI), (-1.0, 1.0))
    return minimize(
        share, box, constraint=realisable, split=(0, 1), abs_tol=1e-15, rel_tol=0.25,
        stop_below=0.0, target=0.0, max_boxes=max_boxes,
    )  # fmt: skip


# -- witnesses, re-checked with the package's controller ---------------------------------------


def recheck_state(
    q: np.ndarray, theta: np.ndarray, dest: np.ndarray, params: Params, law: PaperLaw
) -> dict[str, Any]:
    """Both aircraft blind to each other? and the range rate of the law's commands."""
    weights, lam, gaps = sensing_weights(q, theta, params, law.bearing)
    cmd = law(q, theta, dest, params)
    qdot = np.stack([cmd.v * np.cos(theta), cmd.v * np.sin(theta), cmd.l], axis=-1)
    n = (q[0] - q[1]) / np.linalg.norm(q[0] - q[1])
    seen = in_field_of_view(lam, params)
    return {
        "both_blind": bool(not seen[0, 1] and not seen[1, 0] and np.all(weights == 0.0)),
        "range_rate": float(n @ (qdot[0] - qdot[1])),
        "gap": float(gaps[0, 1]),
        "bearings_deg": [float(np.degrees(lam[0, 1])), float(np.degrees(lam[1, 0]))],
        "commands": {"v": cmd.v.tolist(), "l": cmd.l.tolist(), "u": cmd.u.tolist()},
    }


def blind_state(c: float, params: Params, gap: float = 1.0) -> tuple[np.ndarray, ...]:
    """A mutual-blind pair with ``h_i . n = h_j . (-n) = c``; i descends, j climbs.

    ``q_j = 0``, ``q_i = (2r + gap) n`` with ``n = (c, 0, sqrt(1 - c^2))``; ``th_i = 0``,
    ``th_j = pi``; destinations far below i and far above j saturate ``l`` at ``-+l_sat``.
    """
    n = np.array([c, 0.0, math.sqrt(max(1.0 - c * c, 0.0))])
    q = np.array([(2.0 * params.r + gap) * n, np.zeros(3)])
    theta = np.array([0.0, math.pi])
    gain = 2.0 * params.K_z * params.K_nav
    drop = 2.0 * params.l_sat(params.v_plus) / gain + 1.0 if gain > 0 else 1.0
    dest = q + np.array([[0.0, 0.0, -drop], [0.0, 0.0, drop]])
    return q, theta, dest


def find_witness(params: Params, law: PaperLaw = PaperLaw()) -> dict[str, Any] | None:
    """A mutual-blind state whose commanded range rate is negative, re-checked; or None."""
    sigma = reachable_climb(params)
    s = -math.cos(params.alpha_s)
    start = max(s, -1.0 / math.sqrt(1.0 + sigma * sigma))
    delta = 0.25 * (1.0 - start)
    gap = min(1.0, 0.5 * params.R_s) if params.R_s > 0 else 1.0
    while delta > 1e-13:
        c = start + delta
        if c < 1.0 and c - sigma * math.sqrt(1.0 - c * c) < 0.0:
            q, theta, dest = blind_state(c, params, gap)
            check = recheck_state(q, theta, dest, params, law)
            if check["both_blind"] and check["range_rate"] < 0.0:
                return {"c": c, "q": q.tolist(), "theta": theta.tolist(), "dest": dest.tolist(),
                        **check}  # fmt: skip
        delta *= 0.5
    return None


# -- P1: the geometric statement at one parameter set --------------------------------------------


def p1_instance(params: Params, law: PaperLaw = PaperLaw(), max_boxes: int = 60_000) -> Evidence:
    """Prop. 1 checked directly for ``params``: certified (with margin) or refuted (witness)."""
    sign = margin_sign(params)
    exact = infimum_per_speed(params)
    v = params.v_plus
    details: dict[str, Any] = {
        "alpha_s": params.alpha_s, "rho": params.rho, "climb_sine": reachable_climb(params),
        "exact_infimum_per_speed": exact, "pair_range_rate_infimum": 2 * v * exact,
    }  # fmt: skip
    if sign > 0:
        bb = certify_blind_set(params, max_boxes)
        details["bnb"] = {"lower": bb.lower, "upper": bb.upper, "boxes": bb.boxes,
                          "discarded": bb.discarded, "complete": bb.complete}  # fmt: skip
        if bb.complete and not bb.lower <= exact <= bb.upper + 1e-15:
            raise ProofError(f"B&B enclosure [{bb.lower}, {bb.upper}] misses m*/v = {exact}")
        route = (
            f"B&B {bb.boxes} boxes: inf in [{bb.lower:.6g}, {bb.upper:.6g}]"
            if bb.certifies_at_least(0.0)
            else f"B&B inconclusive after {bb.boxes} boxes; by the exact infimum (P1-reduction)"
        )
        return Evidence(
            Status.CERTIFIED,
            f"range rate >= 2 v_plus m*/v = {2 * v * exact:.6g} > 0 on the blind set "
            f"(m*/v = {exact:.6g}, arb-certified > 0; {route})",
            details,
        )
    if sign < 0:
        witness = find_witness(params, law)
        if witness is not None:
            details["witness"] = witness
            return Evidence(
                Status.REFUTED,
                f"m*/v = {exact:.6g} < 0 (arb-certified); witness: both blind (bearings "
                f"{witness['bearings_deg'][0]:.9g}, {witness['bearings_deg'][1]:.9g} deg > "
                f"alpha_s), gap {witness['gap']:.3g}, range rate {witness['range_rate']:.3g} < 0",
                details,
            )
        return Evidence(
            Status.INFORMAL,
            f"m*/v = {exact:.3g} < 0 certified, but no float witness found (too near the edge)",
            details,
        )
    return Evidence(
        Status.INFORMAL, "m* indistinguishable from 0 at 2048 bits: on the boundary", details
    )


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
            ev = p1_instance(p, max_boxes=20_000)
            grid.append({"alpha_s_deg": alpha_deg, "rho_deg": math.degrees(p.rho),
                         "status": str(ev.status),
                         "infimum_per_speed": ev.details["exact_infimum_per_speed"],
                         "boxes": ev.details.get("bnb", {}).get("boxes")})  # fmt: skip
            if ev.status is not Status.CERTIFIED:
                return Evidence(ev.status, f"grid point {alpha_deg} deg: {ev.summary}", ev.details)
    boxes = sum(g["boxes"] or 0 for g in grid)
    return Evidence(
        Status.CERTIFIED,
        f"Sec. VI: {main.summary}; also {len(grid)} grid points (alpha_s 95-180 deg, "
        f"0 < rho < alpha_s - pi/2), {boxes} boxes",
        {**main.details, "grid": grid},
    )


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
        "max_mu_deg": float(np.degrees(mu.max())),
        "max_gamma_deg": float(np.degrees(gamma.max())),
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
        "P1", "Prop. 1, eqs. (1), (3), (11)-(15)",
        "mutually blind aircraft: commanded velocities never reduce their range",
        p1_statement, P1_HYPOTHESES, check_p1, p1_instance, direct=True,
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
