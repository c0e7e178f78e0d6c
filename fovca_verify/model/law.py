"""Reference implementation of the control law, eqs. (4)–(15), and the 2D baseline of [12].

Readable rather than fast: one small function per equation, vectorised over the N aircraft.
The batched numba kernel (:mod:`fovca_verify.engines.kernel`) computes the same law; a differential
test holds the two together.

The controller interface (docs/controller.md) is any callable
``controller(q (N,3), theta (N,), dest (N,3), params) -> Commands(u, l, v)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple, Protocol

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InputError
from .geometry import (
    BEARING_MODES,
    Array,
    BearingMode,
    pair_offsets,
    sensing_weights,
    wrap_angle,
)
from .params import Params

__all__ = [
    "LAW_KINDS",
    "Commands",
    "Controller",
    "LawKind",
    "PaperLaw",
    "avoidance_gradients",
    "baseline_2d",
    "heading_error",
    "navigation_gradient",
    "paper_law",
    "speed_command",
    "total_gradient",
    "vertical_command",
    "yaw_command",
]

LawKind = Literal["paper", "baseline2d"]
LAW_KINDS: tuple[LawKind, ...] = ("paper", "baseline2d")


class Commands(NamedTuple):
    """Inputs of eq. (1), each of shape ``(N,)``: yaw rate, vertical speed, forward speed."""

    u: Array
    l: Array
    v: Array


class Controller(Protocol):
    """The controller interface (docs/controller.md)."""

    def __call__(self, q: Array, theta: Array, dest: Array, params: Params) -> Commands: ...


def navigation_gradient(q: ArrayLike, dest: ArrayLike, params: Params) -> Array:
    r"""Gradient of ``V_nav = K_nav ||q_i - q_d_i||^2`` (eq. 4): ``2 K_nav (q_i - q_d_i)``.

    .. math::

        V_i^{nav} = K_{nav} \lVert q_i - q_{d_i} \rVert^2, \qquad
        \nabla V_i^{nav} = 2 K_{nav} (q_i - q_{d_i})

    Examples
    --------
    >>> navigation_gradient([[0.0, 0.0, 0.0]], [[10.0, 0.0, 5.0]], Params()).tolist()
    [[-4.0, 0.0, -2.0]]
    """
    return 2.0 * params.K_nav * (np.asarray(q, float) - np.asarray(dest, float))


def avoidance_gradients(q: ArrayLike, params: Params) -> Array:
    r"""Gradients w.r.t. ``q_i`` of ``V_avoid_ij = K_avoid / (||q_i - q_j|| - 2r)`` (eq. 5).

    .. math::

        V_{ij}^{avoid} = \frac{K_{avoid}}{\lVert q_i - q_j \rVert - 2r}, \qquad
        \nabla_{q_i} V_{ij}^{avoid} = -\frac{K_{avoid}}{(\lVert q_i - q_j \rVert - 2r)^2}
            \frac{q_i - q_j}{\lVert q_i - q_j \rVert}

    Returned as shape ``(N, N, 3)``; the diagonal is zero. The gradient points *towards* j,
    so ``-grad V_tot`` pushes i away.

    Examples
    --------
    Two aircraft 10 apart on the x axis (gap 8, ``K_avoid = 80``): ``80 / 64 = 1.25``.

    >>> avoidance_gradients([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]], Params())[0].tolist()
    [[0.0, 0.0, 0.0], [1.25, 0.0, 0.0]]
    """
    offsets, distance = pair_offsets(q)  # offsets[i, j] = q_j - q_i
    n = distance.shape[0]
    off_diag = ~np.eye(n, dtype=bool)
    scale = np.zeros_like(distance)
    gap = distance[off_diag] - 2.0 * params.r
    scale[off_diag] = params.K_avoid / (gap * gap * distance[off_diag])
    # -(q_i - q_j) = offsets, so grad = scale * offsets.
    return np.asarray(scale[:, :, None] * offsets, dtype=np.float64)


def total_gradient(
    nav_gradient: Array, avoid_gradients: Array, weights: Array, include_avoidance: bool = True
) -> Array:
    r"""``grad V_tot = (1 - max_j w_ij) grad V_nav + sum_j w_ij grad V_avoid_ij`` (eq. 6).

    .. math::

        \nabla V_i^{tot} = \Big(1 - \max_j \beta_{a_j}\beta_{d_j}\Big) \nabla V_i^{nav}
            + \sum_j \beta_{a_j}\beta_{d_j} \nabla V_{ij}^{avoid}

    The law's target direction is ``-grad V_tot = (x_t, y_t, z_t)`` (the paper writes
    ``-V_tot``, a typo for the gradient).

    ``w_ij = beta_a_j * beta_d_j``. ``include_avoidance=False`` drops the sum, as in the
    2D baseline of [12], whose potential field has no avoidance term.
    """
    grad = (1.0 - weights.max(axis=1))[:, None] * nav_gradient
    if include_avoidance:
        grad = grad + np.einsum("ij,ijk->ik", weights, avoid_gradients)
    return np.asarray(grad, dtype=np.float64)


def speed_command(weights: Array, params: Params) -> Array:
    r"""``v_i = v_plus - max_j(beta_a_j beta_d_j) Delta v`` (eq. 11).

    .. math::

        v_i = v_+ - \max_j \big(\beta_{a_j}\beta_{d_j}\big)\, \Delta v

    Examples
    --------
    >>> speed_command(np.array([[0.0, 0.5], [0.0, 0.0]]), Params()).round(12).tolist()
    [0.45, 0.5]
    """
    return params.v_plus - weights.max(axis=1) * params.dv


def vertical_command(target: Array, speed: Array, params: Params, saturate: bool = True) -> Array:
    r"""``l_i = min(max(K_z z_t_i, -l_sat), l_sat)`` with ``l_sat = v_i sin(alpha_s-pi/2-rho)``.

    Eqs. (12) and (14):

    .. math::

        l_i = \min\big(\max(K_z z_{t,i}, -l_{sat}), l_{sat}\big), \qquad
        l_{sat} = v_i \sin\left(\alpha_s - \frac{\pi}{2} - \rho\right)

    ``z_t_i`` is the vertical component of ``-grad V_tot`` (eq. 6). Outside the paper's
    hypothesis on ``rho`` the sine is clipped at 0 (:attr:`Params.climb_sine`).
    ``saturate=False`` drops the saturation (a planted fault, not the paper's law).

    Examples
    --------
    >>> target = np.array([[0.0, 0.0, 5.0], [0.0, 0.0, 0.01]])
    >>> vertical_command(target, np.array([0.5, 0.5]), Params()).round(4).tolist()
    [0.1294, 0.01]
    """
    raw = params.K_z * target[:, 2]
    if not saturate:
        return np.asarray(raw, dtype=np.float64)
    l_sat = speed * params.climb_sine
    return np.minimum(np.maximum(raw, -l_sat), l_sat)


def heading_error(target: Array, theta: Array, wrap: bool = True) -> Array:
    r"""``theta_t - theta_i`` with ``theta_t = atan2(y_t_i, x_t_i)`` (Sec. IV-C), wrapped.

    .. math::

        e_i = \operatorname{wrap}\big(\theta_t - \theta_i\big), \qquad
        \theta_t = \operatorname{atan2}(y_{t,i}, x_{t,i})

    Wrapped to ``(-pi, pi]`` by :func:`~fovca_verify.model.geometry.wrap_angle` (the paper keeps
    every angle in ``[-pi, pi]``); ``wrap=False`` leaves the raw difference (a planted fault).
    Where the horizontal target is exactly zero (no navigation pull, nothing sensed) the
    target heading is undefined (``atan2(+-0, +-0)`` depends on the signs of zeros); the
    aircraft then holds its heading: error 0. For the same reason ``y_t = -0.0`` is read as
    ``+0.0``: a target exactly behind has ``theta_t = +pi``.

    Examples
    --------
    >>> target = np.array([[0.0, 1.0, 0.0], [-1.0, -0.0, 0.0], [0.0, 0.0, 1.0]])
    >>> heading_error(target, np.zeros(3)).round(4).tolist()
    [1.5708, 3.1416, 0.0]
    """
    theta = np.asarray(theta, float)
    x, y = target[:, 0], target[:, 1] + 0.0  # + 0.0 turns -0.0 into +0.0
    error = np.arctan2(y, x) - theta
    error = wrap_angle(error) if wrap else error
    return np.asarray(np.where((x == 0.0) & (y == 0.0), 0.0, error), dtype=np.float64)


def yaw_command(
    error: Array, weights: Array, gap: Array, params: Params, coefficient: float, v_max: float
) -> Array:
    r"""``u_i = K_a (1 - max_j w_ij)(theta_t - theta_i) + sum_j w_ij (-k pi v_max / d_ij)``.

    Eq. (15) with ``k = coefficient`` (the paper prints ``2 pi``, i.e. ``k = 2``):

    .. math::

        u_i = K_a \Big(1 - \max_j \beta_{a_j}\beta_{d_j}\Big)(\theta_t - \theta_i)
            + \sum_j \beta_{a_j}\beta_{d_j} \frac{-k\pi v_{max}}{d_{ij}}

    The paper's law passes ``k = Params.k_yaw`` (default 2) and ``v_max = Params.v_max``; the
    2D baseline ``k = 1`` and ``v_plus``. Eq. (21) of the paper prints ``-pi v_max / d``, half
    of this (erratum ``P2-eq21``).

    Examples
    --------
    One aircraft fully weighted on a neighbour at gap 2: the turn is all avoidance.

    >>> weights, gap = np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0, 2.0], [2.0, 0.0]])
    >>> p = Params()
    >>> u = yaw_command(np.array([0.3, 0.3]), weights, gap, p, 2.0, p.v_max)
    >>> u.round(4).tolist()
    [-1.6226, 0.3]
    """
    n = gap.shape[0]
    off_diag = ~np.eye(n, dtype=bool)
    avoid = np.zeros_like(gap)
    avoid[off_diag] = -coefficient * math.pi * v_max / gap[off_diag]
    w_max = weights.max(axis=1)
    return np.asarray(params.K_a * (1.0 - w_max) * error + np.sum(weights * avoid, axis=1))


@dataclass(frozen=True, slots=True)
class PaperLaw:
    r"""The control law as a controller callable, with the paper's law as the default.

    ``kind="paper"`` is the 3D law of eqs. (4)–(15). ``kind="baseline2d"`` is the earlier
    work [12] as this paper describes it: the navigation field alone steers (eq. 6 without the
    avoidance sum), the yaw-avoidance term is ``-pi v_plus / d_ij`` (``k = 1``, "as published";
    the aircraft is planar so its top speed is ``v_plus``), the speed law is eq. (11) and the
    height is held (``l = 0``). Sensing is the same 3D camera model (eqs. 3, 7–8). The
    baseline's commands:

    .. math::

        u_i = K_a \Big(1 - \max_j w_{ij}\Big)(\theta_t - \theta_i)
            + \sum_j w_{ij} \frac{-\pi v_+}{d_{ij}}, \qquad
        \theta_t = \operatorname{atan2}\big(-\partial_y V_i^{nav}, -\partial_x V_i^{nav}\big),
        \qquad l_i = 0, \qquad v_i = v_+ - \max_j w_{ij}\, \Delta v

    The other fields select the faithful reading (default) or a planted fault:
    ``bearing="printed"`` uses eq. (3) as printed; ``saturate_vertical=False`` drops eq. (14)'s
    saturation; ``wrap_heading_error=False`` leaves ``theta_t - theta_i`` unwrapped.

    Examples
    --------
    >>> PaperLaw().name, PaperLaw(bearing="printed").name, baseline_2d.name
    ('paper', 'paper[bearing=printed]', 'baseline2d')
    >>> q = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    >>> commands = paper_law(q, np.array([0.0, math.pi]), q[::-1], Params())
    >>> commands.u.round(4).tolist(), commands.v.round(4).tolist()
    ([0.1486, 0.1486], [0.4156, 0.4156])
    """

    kind: LawKind = "paper"
    bearing: BearingMode = "faithful"
    saturate_vertical: bool = True
    wrap_heading_error: bool = True

    def __post_init__(self) -> None:
        if self.kind not in LAW_KINDS:
            raise InputError(f"law kind {self.kind!r}: must be one of {LAW_KINDS}")
        if self.bearing not in BEARING_MODES:
            raise InputError(f"bearing {self.bearing!r}: must be one of {BEARING_MODES}")

    @property
    def name(self) -> str:
        faults = [
            f"bearing={self.bearing}" if self.bearing != "faithful" else "",
            "" if self.saturate_vertical else "no-saturation",
            "" if self.wrap_heading_error else "no-wrap",
        ]
        suffix = ",".join(f for f in faults if f)
        return f"{self.kind}[{suffix}]" if suffix else self.kind

    def __call__(self, q: Array, theta: Array, dest: Array, params: Params) -> Commands:
        q = np.asarray(q, dtype=np.float64)
        theta = np.asarray(theta, dtype=np.float64)
        weights, _, gap = sensing_weights(q, theta, params, self.bearing)
        is_paper = self.kind == "paper"
        target = -total_gradient(
            navigation_gradient(q, dest, params),
            avoidance_gradients(q, params) if is_paper else np.zeros((*weights.shape, 3)),
            weights,
            include_avoidance=is_paper,
        )
        v = speed_command(weights, params)
        if is_paper:
            l = vertical_command(target, v, params, self.saturate_vertical)
            coefficient, v_max = params.k_yaw, params.v_max
        else:
            l = np.zeros(len(q))
            coefficient, v_max = 1.0, params.v_plus
        error = heading_error(target, theta, self.wrap_heading_error)
        u = yaw_command(error, weights, gap, params, coefficient, v_max)
        return Commands(u=u, l=l, v=v)


paper_law = PaperLaw()
"""The paper's 3D law, eqs. (4)–(15), faithful reading."""

baseline_2d = PaperLaw(kind="baseline2d")
"""The 2D baseline of the earlier work [12], as described in this paper."""
