"""The paper's law (eqs. 3-15) as a compiled controller: the ``@fovca_verify.compiled`` form.

Run it with any command that takes ``--controller``::

    fovca fuzz --controller examples.compiled_paper_law:controller --out runs/compiled

It runs inside the batched kernel, so a campaign on it costs about what one on the built-in
law costs (``fovca bench``: ``compiled_example_aircraft_steps_per_s``). A test holds its
margins equal to the built-in kernel's. ``p`` holds the parameters in the order of
``Params.FIELDS``; the index names come from :mod:`fovca_verify.engines.compiled`.
"""

from __future__ import annotations

import math

import numba

import fovca_verify
from fovca_verify.engines.compiled import (
    ALPHA_S,
    K_A,
    K_AVOID,
    K_NAV,
    K_YAW,
    K_Z,
    R_A,
    R_S,
    RHO,
    V_MINUS,
    V_PLUS,
    R,
)


@numba.njit(cache=True, error_model="numpy")
def _ramp(a):
    """The smooth step ``3a^2 - 2a^3`` on ``[0, 1]``, 0 below, 1 above (eqs. 7-8)."""
    if a < 0.0:
        return 0.0
    if a < 1.0:
        return a * a * (3.0 - 2.0 * a)
    if a >= 1.0:
        return 1.0
    return a  # NaN stays NaN: the kernel reports a nonfinite run


@numba.njit(cache=True, error_model="numpy")
def _weight(dx, dy, dz, gap, c, s, sign, p):
    """``beta_a beta_d`` of j seen from i (eqs. 3, 7-8); ``(dx, dy, dz) = q_j - q_i``.

    ``sign = 1`` is the bearing of the physical camera; ``-1`` reads eq. (3) as printed.
    """
    beta_d = _ramp((p[R_S] - gap) / (p[R_S] - p[R_A]))  # eq. 7
    if beta_d == 0.0:
        return 0.0
    alpha = p[ALPHA_S]
    width = alpha - 0.5 * math.pi
    dot = sign * (c * dx + s * dy)  # |h_i| |q_j - q_i| cos(lambda), eq. 3
    if width > 0.0 and dot >= 0.0:
        return beta_d  # lambda <= pi/2: inside the full-weight cone
    cz = c * dy - s * dx
    lam = math.atan2(math.sqrt((s * dz) ** 2 + (c * dz) ** 2 + cz * cz), dot)
    if width > 0.0:
        return _ramp((alpha - lam) / width) * beta_d  # eq. 8
    return beta_d if lam < alpha else 0.0


@numba.njit(cache=True, error_model="numpy")
def _wrap(a):
    """``a`` wrapped to ``(-pi, pi]``."""
    if -math.pi < a <= math.pi:
        return a
    m = (math.pi - a) % (2.0 * math.pi)
    if m >= 2.0 * math.pi:
        m = 0.0
    return math.pi - m


@numba.njit(cache=True, error_model="numpy")
def paper_commands(q, theta, dest, p, u, l, v, sign):
    """The commands of eqs. (4)-(15) for every aircraft; ``sign``: the bearing of eq. (3)."""
    n = theta.shape[0]
    two_r = 2.0 * p[R]
    climb = max(math.sin(p[ALPHA_S] - 0.5 * math.pi - p[RHO]), 0.0)  # eqs. 12-13
    l_max = p[V_PLUS] * climb
    k_pi_vmax = p[K_YAW] * math.pi * math.sqrt(p[V_PLUS] * p[V_PLUS] + l_max * l_max)
    for i in range(n):
        c, s = math.nan, math.nan  # the heading, computed only if someone is in range
        w_max, ax, ay, az, yaw_sum = 0.0, 0.0, 0.0, 0.0, 0.0
        for j in range(n):
            if j == i:
                continue
            dx, dy, dz = q[j, 0] - q[i, 0], q[j, 1] - q[i, 1], q[j, 2] - q[i, 2]
            gap = math.sqrt(dx * dx + dy * dy + dz * dz) - two_r  # d_ij
            if gap >= p[R_S]:
                continue  # beta_d = 0 (eq. 7): j is not sensed
            if math.isnan(c):
                c, s = math.cos(theta[i]), math.sin(theta[i])
            w = _weight(dx, dy, dz, gap, c, s, sign, p)
            if w == 0.0:
                continue
            w_max = max(w_max, w)
            scale = w * p[K_AVOID] / (gap * gap * (gap + two_r))  # w grad V_avoid, eq. 5
            ax += scale * dx
            ay += scale * dy
            az += scale * dz
            yaw_sum += w / gap
        nav = 2.0 * p[K_NAV] * (1.0 - w_max)  # eqs. 4 and 6
        tx = -(nav * (q[i, 0] - dest[i, 0]) + ax)
        ty = -(nav * (q[i, 1] - dest[i, 1]) + ay)
        tz = -(nav * (q[i, 2] - dest[i, 2]) + az)
        v[i] = p[V_PLUS] - w_max * (p[V_PLUS] - p[V_MINUS])  # eq. 11
        l_sat = v[i] * climb  # eq. 12
        l[i] = min(max(p[K_Z] * tz, -l_sat), l_sat)  # eq. 14
        err = 0.0  # no horizontal target: hold the heading
        if tx != 0.0 or ty != 0.0:
            err = _wrap(math.atan2(ty + 0.0, tx) - theta[i])
        u[i] = p[K_A] * (1.0 - w_max) * err - k_pi_vmax * yaw_sum  # eq. 15


@fovca_verify.compiled
@numba.njit(cache=True, error_model="numpy")
def controller(q, theta, dest, p, u, l, v):
    """The paper's law, faithful reading of eq. (3)."""
    paper_commands(q, theta, dest, p, u, l, v, 1.0)
