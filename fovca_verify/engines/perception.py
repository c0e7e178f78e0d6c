"""The reference's world step (:mod:`fovca_verify.model.world`): perception, mixed fleets,
actuation.

Readable rather than fast, for any controller; the kernel computes the same for the built-in
and compiled laws, and a differential test holds the two together.

Perception: with a sensing knob on, each observer ``i`` calls its law on its own perceived
fleet: itself as it is now (navigation is not delayed), and every other aircraft ``j`` it
detects, at ``q_i(t - tau) + o`` where ``o`` is the perceived offset of the measured offset
``q_j(t - tau) - q_i(t - tau)`` (:func:`fovca_verify.model.noise.perceived_offset`: detection
range, missed detection, bearing and range noise; an observer blinded by the ``miss`` signal
misses all), with heading ``theta_j(t - tau)``. Before
``t = tau`` the initial state stands for the past. Undetected aircraft are left out of the
call; the fleet keeps the original order, and ``i`` takes its own row of the answer. With
every sensing knob off the law is called once on the true fleet.

What an observer perceives also decides the ``sensed-blind-approach`` property
(:func:`perceived_blind`): ``i`` perceives ``j`` outside its field of view when the same
perception gives no detection of ``j`` or a detection at a bearing beyond ``alpha_s``.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.geometry import Array
from ..model.law import Commands, Controller, baseline_2d
from ..model.noise import perceived_offset
from ..model.params import Params
from ..model.world import MODE_AVOID, MODE_BASELINE, World
from .adapter import checked_commands

__all__ = [
    "actuate",
    "perceived_blind",
    "perceived_fleet",
    "world_commands",
]


def _perceive(
    past_q: Array, i: int, j: int, params: Params, world: World, step: int, bias: Array,
    blind: Array,
) -> tuple[bool, float, float, float]:  # fmt: skip
    """What observer ``i`` perceives of ``j`` at ``step`` (``perceived_offset`` of the delayed
    offset, ``i``'s azimuth error ``bias[i]``, its miss signal ``blind[i]`` a sure miss at 1)."""
    dx, dy, dz = past_q[j] - past_q[i]
    return perceived_offset(
        dx, dy, dz, 2.0 * params.r, world.seed, step, i, j, world.bearing_noise,
        world.range_noise, world.detection_range, max(world.p_miss, blind[i]), bias[i],
    )  # fmt: skip


def perceived_fleet(
    i: int, q: Array, theta: Array, past_q: Array, past_theta: Array, params: Params,
    world: World, step: int,
) -> tuple[list[int], Array, Array]:  # fmt: skip
    """Observer ``i``'s view at ``step``: the members (indices, ``i`` included), their
    perceived positions ``(M, 3)`` and headings ``(M,)``."""
    members, positions, headings = [], [], []
    bias = world.bearing_at(step * params.dt, len(theta))
    blind = world.blind_at(step * params.dt, len(theta))  # 1: a sure miss, as p_miss = 1
    for j in range(len(theta)):
        if j == i:
            members.append(i)
            positions.append(q[i])
            headings.append(theta[i])
            continue
        seen, px, py, pz = _perceive(past_q, i, j, params, world, step, bias, blind)
        if seen:
            members.append(j)
            positions.append(past_q[i] + np.array([px, py, pz]))
            headings.append(past_theta[j])
    return members, np.array(positions), np.array(headings)


def perceived_blind(
    q: Array, theta: Array, past_q: Array, params: Params, world: World, step: int
) -> Array:
    r"""Whether each observer perceives each other aircraft outside its field of view, ``(N, N)``.

    ``out[i, j]`` is True when observer ``i``'s perception of ``j`` at ``step`` (the same draw
    as :func:`perceived_fleet`: delayed offset, detection range, missed detection, bearing
    error) is no detection, or a detection at the perceived offset ``o`` whose bearing from
    ``i``'s own (true, undelayed) heading ``h_i`` exceeds ``alpha_s`` (eq. 3 on the perceived
    offset):

    .. math:: \hat\lambda_{ij} > \alpha_s \iff h_i \cdot o < \cos(\alpha_s)\, \lVert o \rVert

    Either way the law gives ``j`` no angle weight (eq. 8): the controller sees what Prop. 1's
    blind set is from its side. The diagonal is False. The kernel computes the same
    (``kernel_steps.perceived_blind``), operation by operation.
    """
    n = len(theta)
    out = np.zeros((n, n), dtype=bool)
    bias = world.bearing_at(step * params.dt, n)
    blind = world.blind_at(step * params.dt, n)
    cos_alpha = math.cos(params.alpha_s)
    for i in range(n):
        c, s = math.cos(theta[i]), math.sin(theta[i])
        for j in range(n):
            if j == i:
                continue
            seen, px, py, pz = _perceive(past_q, i, j, params, world, step, bias, blind)
            norm = math.sqrt(px * px + py * py + pz * pz)
            out[i, j] = not seen or c * px + s * py < cos_alpha * norm
    return out


def world_commands(
    controller: Controller, q: Array, theta: Array, past_q: Array, past_theta: Array,
    dest: Array, params: Params, world: World, step: int,
) -> Commands:  # fmt: skip
    """The commands of every aircraft in ``world`` (before actuation), each by its mode.

    ``avoid`` aircraft run ``controller``, ``baseline2d`` ones the 2D baseline, ``straight``
    ones hold heading and height at ``v_plus``. Raises as
    :func:`~fovca_verify.engines.adapter.checked_commands`.
    """
    n = len(theta)
    modes = world.mode_codes(n)
    # straight aircraft keep these: heading and height held at v_plus
    u, l, v = np.zeros(n), np.zeros(n), np.full(n, params.v_plus)
    laws = {MODE_AVOID: controller, MODE_BASELINE: baseline_2d}
    for mode, law in laws.items():
        rows = np.flatnonzero(modes == mode)
        if not rows.size:
            continue
        if not world.perceives:
            cmd = checked_commands(law, q, theta, dest, params)
            u[rows], l[rows], v[rows] = cmd.u[rows], cmd.l[rows], cmd.v[rows]
            continue
        for i in rows:
            members, q_seen, theta_seen = perceived_fleet(
                int(i), q, theta, past_q, past_theta, params, world, step
            )
            cmd = checked_commands(law, q_seen, theta_seen, dest[members], params)
            own = members.index(int(i))
            u[i], l[i], v[i] = cmd.u[own], cmd.l[own], cmd.v[own]
    return Commands(u=u, l=l, v=v)


def actuate(u_cmd: Array, u_applied: Array, world: World, dt: float) -> Array:
    """The applied turn rate: ``u_cmd`` saturated at ``u_max``, then the first-order lag
    ``u_applied + dt / lag (u_sat - u_applied)`` (none when ``actuator_lag`` is 0)."""
    u = u_cmd
    if math.isfinite(world.u_max):
        u = np.minimum(np.maximum(u, -world.u_max), world.u_max)
    if world.actuator_lag > 0.0:
        u = u_applied + dt / world.actuator_lag * (u - u_applied)
    return np.asarray(u, dtype=np.float64)
