"""P1-reduction: the exact infimum of i's share, proved symbolically (eq. 16, Fig. 2)."""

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
from ..obligation import Evidence, Status
from ..tools import (
    SignFact,
    cross_check,
    require_identity,
    require_sign,
    sympy_step,
)
from .numbers import infimum_per_speed
from .statements import contribution_expr, margin_expr, phi_expr

__all__ = ["ShareGap", "check_reduction"]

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


class ShareGap(TypedDict):
    """Blind states run through the law: i's least share per speed against ``m*/v``."""

    samples: int
    min_share: float
    margin: float
    below_margin: int
    max_model_mismatch: float


def _sampled_share_gap(params: Params, samples: int = 400) -> ShareGap:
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
