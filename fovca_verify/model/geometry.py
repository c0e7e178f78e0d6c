"""Sensing geometry: range, bearing (eq. 3), barrier weights (eqs. 7–10), angle wrapping, and
the position rates of eq. (1).

All functions are vectorised with numpy. Pairwise arrays are indexed ``[i, j]`` = "as seen by
aircraft i, about aircraft j"; the diagonal ``i == j`` carries no meaning and gets weight 0.
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .params import HALF_PI, Params

__all__ = [
    "BEARING_MODES",
    "HALF_PI",
    "TWO_PI",
    "Array",
    "BearingMode",
    "angle_between",
    "angle_weight",
    "barrier",
    "bearing",
    "heading_vectors",
    "in_field_of_view",
    "pair_offsets",
    "range_weight",
    "sensing_weights",
    "surface_gap",
    "velocities",
    "wrap_angle",
]

Array = NDArray[np.float64]
BearingMode = Literal["faithful", "printed"]
BEARING_MODES: tuple[BearingMode, ...] = ("faithful", "printed")
TWO_PI = 2.0 * math.pi


def wrap_angle(angle: ArrayLike) -> Array:
    r"""Wrap angles to ``(-pi, pi]``; the tie-break sends ``+-pi`` to ``+pi``.

    .. math::

        \operatorname{wrap}(a) = \begin{cases} a & -\pi < a \le \pi \\
            \pi - \big((\pi - a) \bmod 2\pi\big) & \text{otherwise} \end{cases}

    The paper (Sec. II) keeps every angle in ``[-pi, pi]`` without saying where ``+-pi`` goes.
    ``(a + pi) % 2pi - pi`` would send ``+pi`` to ``-pi``; a head-on encounter sits exactly
    there, so the choice is fixed here: ``pi - ((pi - a) mod 2pi)``, which maps both ``pi`` and
    ``-pi`` to ``+pi`` (a heading error of exactly half a turn turns left, ``u > 0``).
    Angles already in ``(-pi, pi]`` are returned unchanged (no rounding).

    Examples
    --------
    >>> wrap_angle([3.5, -math.pi, math.pi, 0.25]).round(4).tolist()
    [-2.7832, 3.1416, 3.1416, 0.25]
    """
    a = np.asarray(angle, dtype=np.float64)
    m = np.mod(math.pi - a, TWO_PI)
    # np.mod of a tiny negative number rounds up to exactly 2 pi: that is 0 (mod 2 pi).
    m = np.where(m >= TWO_PI, 0.0, m)
    inside = (a > -math.pi) & (a <= math.pi)
    return np.asarray(np.where(inside, a, math.pi - m), dtype=np.float64)


def heading_vectors(theta: ArrayLike) -> Array:
    r"""Unit horizontal heading ``[cos theta, sin theta, 0]`` per aircraft, shape ``(N, 3)``.

    The vector eq. (3) projects the offset on:

    .. math::

        h_i = (\cos\theta_i,\; \sin\theta_i,\; 0)
    """
    t = np.asarray(theta, dtype=np.float64)
    return np.stack([np.cos(t), np.sin(t), np.zeros_like(t)], axis=-1)


def velocities(theta: ArrayLike, v: ArrayLike, l: ArrayLike) -> Array:
    r"""Position rates of eq. (1), ``(v cos theta, v sin theta, l)``, stacked on a last axis of 3.

    .. math::

        \dot q_i = (\dot x_i, \dot y_i, \dot z_i) = (v_i \cos\theta_i,\; v_i \sin\theta_i,\; l_i)

    The heading rate ``dtheta_i/dt = u_i``, the fourth row of eq. (1), is the engines' business.

    The one reference form used by the engine, the triage tiers, the properties and the
    proof's re-checks (the numba kernel keeps its own compiled copy, held to this one by a
    differential test).

    Parameters
    ----------
    theta, v, l : array_like
        Headings, forward speeds and vertical speeds, all of one shape (``(N,)`` or ``(T, N)``).

    Returns
    -------
    Array
        ``qdot``, of shape ``theta.shape + (3,)``.

    Examples
    --------
    >>> velocities([0.0, math.pi / 2], [0.5, 0.4], [0.1, -0.2]).round(12).tolist()
    [[0.5, 0.0, 0.1], [0.0, 0.4, -0.2]]
    """
    theta = np.asarray(theta, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    return np.stack(
        [v * np.cos(theta), v * np.sin(theta), np.asarray(l, dtype=np.float64)], axis=-1
    )


def angle_between(a: ArrayLike, b: ArrayLike) -> Array:
    r"""Angle in ``[0, pi]`` between vectors along the last axis: ``atan2(|a x b|, a . b)``.

    .. math::

        \angle(a, b) = \operatorname{atan2}\big(\lVert a \times b \rVert,\; a \cdot b\big)

    Unlike ``arccos`` of a normalised dot product, this stays accurate for nearly parallel
    and nearly opposite vectors and needs no clipping.

    Examples
    --------
    >>> float(angle_between([1.0, 0.0, 0.0], [0.0, 2.0, 0.0])) == math.pi / 2
    True
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    return np.asarray(np.arctan2(cross, np.sum(a * b, axis=-1)), dtype=np.float64)


def pair_offsets(q: ArrayLike) -> tuple[Array, Array]:
    r"""Offsets ``q_j - q_i`` (shape ``(N, N, 3)``) and centre distances ``||q_i - q_j||``.

    .. math::

        o_{ij} = q_j - q_i, \qquad D_{ij} = \lVert q_i - q_j \rVert
    """
    q = np.asarray(q, dtype=np.float64)
    offsets = q[None, :, :] - q[:, None, :]
    return offsets, np.linalg.norm(offsets, axis=-1)


def surface_gap(distance: ArrayLike, params: Params) -> Array:
    r"""Range ``d_ij = ||q_i - q_j|| - 2r`` (Sec. II): the gap between the collision spheres.

    .. math::

        d_{ij} = \lVert q_i - q_j \rVert - 2r

    Examples
    --------
    >>> surface_gap([10.0, 2.0], Params()).tolist()
    [8.0, 0.0]
    """
    return np.asarray(distance, dtype=np.float64) - 2.0 * params.r


def bearing(q: ArrayLike, theta: ArrayLike, mode: BearingMode = "faithful") -> Array:
    r"""Bearing ``lambda_ij`` of aircraft j from aircraft i (eq. 3), shape ``(N, N)``.

    The faithful reading (default) and eq. (3) as printed:

    .. math::

        \lambda_{ij} = \angle\big(h_i,\; q_j - q_i\big), \qquad
        \lambda_{ij}^{\text{printed}} = \arccos\left(
            \frac{[\cos\theta_i, \sin\theta_i, 0]^T \cdot (q_i - q_j)}
                 {\lVert q_i - q_j \rVert}\right) = \pi - \lambda_{ij}

    Eq. (3) as printed is ``arccos([cos th_i, sin th_i, 0] . (q_i - q_j) / ||q_i - q_j||)``,
    which measures the angle to the point *behind* aircraft i: it is ``pi`` minus the angle of
    Fig. 1. The faithful reading (default, ``mode="faithful"``) is the angle between i's
    heading and the direction *to* j, ``q_j - q_i``, as drawn in Fig. 1; ``mode="printed"``
    gives the literal formula. Both use the atan2 form of :func:`angle_between` rather than
    the paper's ``arccos`` (the same angle, accurate near ``0`` and ``pi``).

    Examples
    --------
    Aircraft 1 dead ahead of aircraft 0, both heading along ``+x``:

    >>> q = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]]
    >>> bearing(q, [0.0, 0.0]).round(4).tolist()
    [[0.0, 0.0], [3.1416, 0.0]]
    >>> bearing(q, [0.0, 0.0], mode="printed").round(4).tolist()
    [[0.0, 3.1416], [0.0, 0.0]]
    """
    offsets, _ = pair_offsets(q)
    if mode == "printed":
        offsets = -offsets
    elif mode != "faithful":
        raise InputError(f"bearing mode {mode!r}: must be one of {BEARING_MODES}")
    headings = heading_vectors(theta)
    lam = angle_between(headings[:, None, :], offsets)
    np.fill_diagonal(lam, 0.0)
    return lam


def barrier(a: ArrayLike) -> Array:
    r"""Barrier ``beta(a)`` (eq. 9) with ``f(a) = 3a^2 - 2a^3`` (eq. 10).

    .. math::

        \beta(a) = \begin{cases} 0 & a < 0 \\ f(a) & 0 \le a < 1 \\ 1 & \text{otherwise}
        \end{cases}, \qquad f(a) = 3a^2 - 2a^3

    ``f`` is computed as ``a^2 (3 - 2a)``. NaN stays NaN (the paper's "otherwise" would give 1).

    Examples
    --------
    >>> barrier([-1.0, 0.25, 0.5, 1.0, 2.0]).tolist()
    [0.0, 0.15625, 0.5, 1.0, 1.0]
    """
    a = np.asarray(a, dtype=np.float64)
    ramp = a * a * (3.0 - 2.0 * a)
    out = np.where(a < 0.0, 0.0, np.where(a < 1.0, ramp, 1.0))
    return np.asarray(np.where(np.isnan(a), np.nan, out), dtype=np.float64)


def range_weight(gap: ArrayLike, params: Params) -> Array:
    r"""``beta_d = beta((R_s - d_ij) / (R_s - R_a))`` (eq. 7).

    .. math::

        \beta_{d_j} = \beta\left(\frac{R_s - d_{ij}}{R_s - R_a}\right)

    Examples
    --------
    With ``R_s = 20`` and ``R_a = 4`` (the defaults): full weight inside ``R_a``, half way
    between at a gap of 12, none beyond ``R_s``.

    >>> range_weight([2.0, 12.0, 25.0], Params()).tolist()
    [1.0, 0.5, 0.0]
    """
    gap = np.asarray(gap, dtype=np.float64)
    return barrier((params.R_s - gap) / (params.R_s - params.R_a))


def angle_weight(lam: ArrayLike, params: Params) -> Array:
    r"""``beta_a = beta((alpha_s - |lambda_ij|) / (alpha_s - pi/2))`` (eq. 8).

    .. math::

        \beta_{a_j} = \beta\left(\frac{\alpha_s - |\lambda_{ij}|}{\alpha_s - \frac{\pi}{2}}\right)
        \quad (\alpha_s > \tfrac{\pi}{2}), \qquad
        \beta_{a_j} = \mathbb{1}\left[|\lambda_{ij}| < \alpha_s\right] \quad \text{otherwise}

    Eq. (8) needs ``alpha_s > pi/2`` (its denominator is the width of the ramp). Beyond that
    hypothesis the printed formula would weigh targets *outside* the field of view; the model
    keeps the sensor's meaning instead, taking the limit of a vanishing ramp: a step,
    ``beta_a = 1`` for ``|lambda| < alpha_s`` and ``0`` otherwise.

    Examples
    --------
    With ``alpha_s = 110 deg`` (the default): full weight up to ``pi/2``, a ramp to ``alpha_s``.

    >>> angle_weight([0.0, math.pi / 2, 1.8, math.pi], Params()).round(4).tolist()
    [1.0, 1.0, 0.2728, 0.0]
    """
    lam = np.abs(np.asarray(lam, dtype=np.float64))
    width = params.alpha_s - HALF_PI
    if width > 0.0:
        return barrier((params.alpha_s - lam) / width)
    return np.where(lam < params.alpha_s, 1.0, 0.0)


def sensing_weights(
    q: ArrayLike, theta: ArrayLike, params: Params, mode: BearingMode = "faithful"
) -> tuple[Array, Array, Array]:
    r"""Pairwise weights ``beta_a * beta_d`` (eqs. 7–8), bearings and gaps, each ``(N, N)``.

    .. math::

        w_{ij} = \beta_{a_j} \beta_{d_j} \quad (i \ne j), \qquad w_{ii} = 0

    The diagonal weight is 0: an aircraft does not avoid itself.
    """
    _, distance = pair_offsets(q)
    gap = surface_gap(distance, params)
    lam = bearing(q, theta, mode)
    weights = angle_weight(lam, params) * range_weight(gap, params)
    np.fill_diagonal(weights, 0.0)
    return weights, lam, gap


def in_field_of_view(lam: ArrayLike, params: Params) -> NDArray[np.bool_]:
    r"""Whether j lies inside i's field of view, ``|lambda_ij| <= alpha_s`` (Sec. II).

    .. math::

        |\lambda_{ij}| \le \alpha_s

    The paper's sensing also needs ``d_ij < R_s``; this is the angular condition alone.
    """
    return np.asarray(np.abs(np.asarray(lam, dtype=np.float64)) <= params.alpha_s)
