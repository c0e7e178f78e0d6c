"""Numbers: the model's vertical bound and the exact margin ``m*`` in arb."""

from __future__ import annotations

import math

from flint import arb

from ...model.params import Params
from ..certify import certify_sign

__all__ = [
    "infimum_per_speed",
    "margin_angle_ball",
    "margin_ball",
    "margin_sign",
    "reachable_climb",
    "sine_ball",
    "vertical_drive",
]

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
    r"""``m*/v = -(cos alpha_s + sigma sin alpha_s)``: its sign is the sign of Prop. 1.

    .. math::

        \frac{m^*}{v} = -(\cos\alpha_s + \sigma \sin\alpha_s)
    """
    alpha = arb(params.alpha_s)
    return -(alpha.cos() + _sigma_ball(params, aircraft) * alpha.sin())


def margin_sign(params: Params, aircraft: int = 2) -> int:
    """Certified sign of ``m*`` (+1: Prop. 1 holds, -1: fails, 0: undecided at 2048 bits)."""
    return certify_sign(lambda _prec: margin_ball(params, aircraft))


def infimum_per_speed(params: Params, aircraft: int = 2, widen: float = 0.0) -> float:
    r"""The exact infimum of i's share over the blind set, divided by ``v`` (float).

    .. math::

        \inf_{c \in (s, 1]} \frac{\phi(c)}{v} = \begin{cases}
            s - \sigma \sqrt{1 - s^2} & s \ge -1/\sqrt{1 + \sigma^2} \\
            -\sqrt{1 + \sigma^2} & \text{else}
        \end{cases}, \qquad s = -\cos(\alpha_s - \delta)

    ``phi`` is convex with its minimum ``-sqrt(1 + sigma^2)`` at ``c = -1/sqrt(1 + sigma^2)``;
    over ``c in (s, 1]`` the infimum is ``phi(s)`` if ``s`` lies right of that point. With
    ``widen`` (a bearing error, radians) the blind set is ``lam > alpha_s - widen``.
    """
    sigma = reachable_climb(params, aircraft)
    s = -math.cos(params.alpha_s - widen)
    if s >= -1.0 / math.sqrt(1.0 + sigma * sigma):
        return s - sigma * math.sqrt(max(1.0 - s * s, 0.0))
    return -math.sqrt(1.0 + sigma * sigma)
