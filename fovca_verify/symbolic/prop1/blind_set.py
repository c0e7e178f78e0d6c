"""The certified statement: i's share per speed on the blind set, and the closed form."""

from __future__ import annotations

from fractions import Fraction

import sympy as sp
from flint import arb

from ...model.params import Params
from ..certificate import Attempt, attempt, exact_params
from ..certify import ExactBox, lower_float, upper_float
from .numbers import vertical_drive

__all__ = [
    "ALPHA",
    "BLIND_NOTE",
    "LAM",
    "REACH",
    "RHO",
    "C",
    "E",
    "blind_domain_expr",
    "blind_exact_params",
    "blind_root",
    "certify_blind_set",
    "closed_form_expr",
    "share_per_speed_expr",
    "sigma_expr",
]

# -- the certified statements: share per speed on the blind set, and the closed form -----------

C, E, LAM = sp.Symbol("c"), sp.Symbol("e"), sp.Symbol("lam")
ALPHA, RHO, REACH = sp.Symbol("alpha_s"), sp.Symbol("rho"), sp.Symbol("reach")
BLIND_NOTE = (
    "i's share of the range rate per unit speed, (n . qdot_i)/v = c + lam sigma sin e, on the "
    "closure of the mutual-blind set: c = h_i . n >= -cos(alpha_s) (i blind to j), e the "
    "elevation of n, cos e >= c (an azimuth realises c), lam = l/l_sat in [-1, 1]; "
    "sigma = reach * max(sin(alpha_s - pi/2 - rho), 0) (eq. 12), reach = 1 iff the model can "
    "command any l in [-l_sat, l_sat] there"
)


def sigma_expr() -> sp.Expr:
    r"""The climb per speed the model can command on the blind set (eq. 12), symbolic.

    .. math::

        \sigma = \mathrm{reach} \,
            \max\left(\sin\left(\alpha_s - \frac{\pi}{2} - \rho\right), 0\right)
    """
    return REACH * sp.Max(sp.sin(ALPHA - sp.pi / 2 - RHO), 0)


def share_per_speed_expr() -> sp.Expr:
    r"""``c + lam sigma sin e``: i's share of the range rate over ``v`` (eq. 16, Fig. 2).

    .. math::

        \frac{n \cdot \dot q_i}{v} = c + \lambda \sigma \sin e
    """
    with sp.evaluate(False):
        return C + LAM * sigma_expr() * sp.sin(E)


def blind_domain_expr() -> sp.Expr:
    """``min(cos e - c, c + cos alpha_s) >= 0``: realisable, and i blind to j (L-cone)."""
    with sp.evaluate(False):
        return sp.Min(sp.cos(E) - C, C + sp.cos(ALPHA))


def closed_form_expr() -> sp.Expr:
    r"""``m*/v = sin a - sigma cos a = -cos alpha_s - sigma sin alpha_s`` (P1-reduction).

    .. math::

        \frac{m^*}{v} = \sin a - \sigma \cos a = -\cos\alpha_s - \sigma \sin\alpha_s
    """
    with sp.evaluate(False):
        return -sp.cos(ALPHA) - sigma_expr() * sp.sin(ALPHA)


def blind_exact_params(params: Params, aircraft: int) -> dict[str, Fraction]:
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
        blind_exact_params(params, aircraft), domain=blind_domain_expr(), split=(0, 1),
        max_boxes=max_boxes, note=BLIND_NOTE,
    )  # fmt: skip
