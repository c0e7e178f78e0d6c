"""The paper's law, eqs. (4)–(15) with the faithful bearing of eq. (3), as a batched controller.

An example of the batched form (``@fovca_verify.batched``): one call computes the commands
of ``B`` encounters of ``N`` aircraft, every array carrying the batch as its first axis::

    fovca fuzz --controller examples.batched_paper_law:controller --budget 20000

``params`` is a :class:`fovca_verify.model.batched_law.ParamsBatch` (every field ``(B, 1)``), so it
broadcasts against ``(B, N)``. Pairwise quantities are ``(B, N, N - 1)``: entry ``[b, i, m]``
is aircraft i's view of aircraft ``j = others[i, m]``, so there is no diagonal to mask. It is
held to the built-in kernel to 1e-9 on margins (``tests/engines/test_batched.py``).
"""

from __future__ import annotations

import numpy as np

import fovca_verify

HALF_PI = 0.5 * np.pi


def _barrier(a):
    """``beta(a)`` (eq. 9) with ``f(a) = 3a^2 - 2a^3`` (eq. 10)."""
    return np.where(a < 0.0, 0.0, np.where(a < 1.0, a * a * (3.0 - 2.0 * a), 1.0))


def _wrap(angle):
    """Wrap to ``(-pi, pi]`` with ``+-pi -> +pi`` (the toolkit's convention)."""
    m = np.mod(np.pi - angle, 2.0 * np.pi)
    m = np.where(m >= 2.0 * np.pi, 0.0, m)
    return np.where((angle > -np.pi) & (angle <= np.pi), angle, np.pi - m)


def _others(n):
    """``others[i]`` = the ``N - 1`` aircraft other than ``i``: pairwise arrays are
    ``(B, N, N - 1)``, with no diagonal to mask."""
    return np.array([[j for j in range(n) if j != i] for i in range(n)], dtype=np.intp)


def paper_law(q, theta, dest, params, saturate=True):
    """Commands ``(u, l, v)`` of eqs. (4)–(15) for a batch; each ``(B, N)``.

    Parameters
    ----------
    q, theta, dest : ndarray
        Positions ``(B, N, 3)``, headings ``(B, N)``, destinations ``(B, N, 3)``.
    params : ParamsBatch
        The parameters, each ``(B, 1)``.
    saturate : bool, optional
        Saturate the vertical speed (eq. 14); False is a planted fault.
    """
    others = _others(theta.shape[1])
    x, y, z = q[..., 0], q[..., 1], q[..., 2]
    dx = x[:, others] - x[..., None]  # [b, i, m] = q_j - q_i for j = others[i, m]
    dy = y[:, others] - y[..., None]
    dz = z[:, others] - z[..., None]
    dist = np.sqrt(dx * dx + dy * dy + dz * dz)
    gap = dist - 2.0 * params.r[..., None]  # d_ij = ||q_i - q_j|| - 2r (Sec. II)
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    # faithful bearing lambda_ij (eq. 3): the angle between i's heading and q_j - q_i
    cross_z = c * dy - s * dx
    lam = np.arctan2(np.sqrt(dz * dz + cross_z * cross_z), c * dx + s * dy)
    alpha = params.alpha_s[..., None]
    width = alpha - HALF_PI
    beta_a = np.where(  # eq. 8 (a step when alpha_s <= pi/2, as the toolkit reads it)
        width > 0.0,
        _barrier((alpha - lam) / np.where(width > 0.0, width, 1.0)),
        np.where(lam < alpha, 1.0, 0.0),
    )
    beta_d = _barrier((params.R_s[..., None] - gap) / (params.R_s - params.R_a)[..., None])  # eq. 7
    w = beta_a * beta_d
    w_max = w.max(axis=2)
    # eq. 6: (1 - max w) grad V_nav (eq. 4) + sum_j w_ij grad V_avoid_ij (eq. 5)
    pull = 2.0 * params.K_nav * (1.0 - w_max)
    push = w * params.K_avoid[..., None] / (gap * gap * dist)
    tx = -(pull * (x - dest[..., 0]) + np.sum(push * dx, axis=2))
    ty = -(pull * (y - dest[..., 1]) + np.sum(push * dy, axis=2)) + 0.0  # -0.0 -> +0.0
    tz = -(pull * (z - dest[..., 2]) + np.sum(push * dz, axis=2))
    v = params.v_plus - w_max * params.dv  # eq. 11
    l = params.K_z * tz  # eq. 14
    if saturate:
        l_sat = v * params.climb_sine  # eq. 12
        l = np.minimum(np.maximum(l, -l_sat), l_sat)
    error = np.where((tx == 0.0) & (ty == 0.0), 0.0, _wrap(np.arctan2(ty, tx) - theta))
    yaw = np.sum(w / gap, axis=2)  # sum_j w_ij / d_ij
    u = params.K_a * (1.0 - w_max) * error - params.k_yaw * np.pi * params.v_max * yaw  # eq. 15
    return u, l, v


@fovca_verify.batched
def controller(q, theta, dest, params):
    """The paper's law (faithful eq. 3), batched: ``(B,N,3), (B,N), (B,N,3) -> (u, l, v)``."""
    return paper_law(q, theta, dest, params)
