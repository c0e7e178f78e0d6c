"""P1-chain and P1-angles: eqs. (16)-(19) as printed, and the ranges of mu and gamma."""

from __future__ import annotations

import math
from functools import cache
from typing import Any, TypedDict

import numpy as np
import sympy as sp

from ...model.geometry import angle_between
from ...model.law import PaperLaw
from ...model.params import HALF_PI, Params
from .. import symbols as sym
from ..obligation import Evidence, Status
from ..tools import (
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
from .numbers import infimum_per_speed
from .witnesses import blind_state, recheck_state

__all__ = [
    "CHAIN_VERTICES",
    "ChainNumbers",
    "angle_range_steps",
    "chain_instance",
    "chain_numbers",
    "check_angles",
    "check_chain",
]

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
    numeric = chain_numbers(Params())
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


class ChainNumbers(TypedDict):
    """mu and gamma sampled on blind directions, and the chain's and the exact slack."""

    blind_samples: int
    mu_below_a: int
    gamma_below_a: int
    max_mu_deg: float
    max_gamma_deg: float
    chain_slack: float
    exact_slack: float


def chain_numbers(params: Params, samples: int = 2000) -> ChainNumbers:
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
    numbers = chain_numbers(params)
    a = exact(params.alpha_s) - sp.pi / 2
    sign = exact_sign(sp.sin(a) - sp.sin(a - exact(params.rho)))
    status = {1: Status.PROVED, None: Status.INCONCLUSIVE}.get(sign, Status.REFUTED)
    return Evidence(
        status,
        f"chain slack {numbers['chain_slack']:.4g}, exact {numbers['exact_slack']:.4g}",
        dict(numbers),
    )


# -- P1-angles: the ranges of mu and gamma as printed --------------------------------------------


def angle_range_steps() -> tuple[Any, ...]:
    """The corrected ranges ``mu, gamma in (a, pi/2]`` on the blind set ``c > sin a``, by sympy.

    ``sin mu = c`` with ``mu in [-pi/2, pi/2]`` where sin increases, so ``mu > a``;
    ``cos gamma = |n_z| <= sqrt(1 - c^2) < sqrt(1 - sin^2 a) = cos a`` with
    ``gamma in [0, pi/2]`` where cos decreases, so ``gamma > a``. Sampling is a cross-check.
    """
    x, e, az = sym.x, sym.e, sym.az
    numbers = chain_numbers(Params())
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
