"""The compiled pieces of one kernel step (:mod:`fovca_verify.engines.kernel`), as scalar loops.

Sensing (range, bearing eq. 3, the barrier weights of eqs. 7-10), the law's commands (eqs.
4-15 for the built-in laws), the margin checks that fold each property as the run goes, and the
world's perception (latency, noise, missed detections): each a numba function the stepping loop
inlines or calls, and the column layout of the arrays they share. The batched and lean engines
reuse the sensing and the checks, so every engine folds its margins with the same arithmetic.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

from ..model.noise import perceived_offset
from ..model.params import Params
from ..model.world import MODE_AVOID, MODE_BASELINE

__all__ = [
    "COL_ALPHA",
    "COL_DT",
    "COL_R",
    "COL_RHO",
    "COL_VP",
    "F1D",
    "F2D",
    "F3D",
    "FLAG_PRINTED",
    "HALF_PI",
    "I1D",
    "KERNEL_PROPERTIES",
    "LAW_SIGNATURE",
    "PARAM_COLUMNS",
    "PROP_SEPARATION",
    "STATUS_CONTACT",
    "STATUS_NAMES",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "TWO_PI",
    "WORLD_COLUMNS",
    "W_HORIZON",
    "W_LAG",
    "W_LINEAR",
    "W_PERCEIVES",
    "W_TAU",
    "W_UMAX",
    "W_WIND",
    "barrier",
    "check_state",
    "check_state_wind",
    "fleet_commands",
    "fold_worse",
    "law_commands",
    "no_law",
    "pair_weight",
    "perceive",
    "perceived_blind",
    "range_rate",
    "segment_gap",
    "sense",
    "world_commands",
    "wrap_angle",
]

STATUS_OK = 0
STATUS_CONTACT = 1
STATUS_NONFINITE = 2
STATUS_NAMES = {STATUS_OK: "ok", STATUS_CONTACT: "contact", STATUS_NONFINITE: "nonfinite"}

# Column order of the per-run parameter matrix handed to the compiled code.
PARAM_COLUMNS = Params.FIELDS
(
    COL_VP,
    COL_VM,
    COL_ALPHA,
    COL_R,
    COL_RA,
    COL_RS,
    COL_KA,
    COL_KZ,
    COL_KNAV,
    COL_KAVOID,
    COL_RHO,
    COL_DT,
    COL_KYAW,
) = range(13)

# Properties whose margins the kernel folds, in this column order (see properties.py).
KERNEL_PROPERTIES = (
    "separation", "blind-approach", "input-bounds", "turn-bound", "sensed-blind-approach",
)  # fmt: skip
PROP_SEPARATION, PROP_BLIND, PROP_INPUT, PROP_TURN, PROP_SENSED = range(5)

# Law flags: [kind (0 paper, 1 baseline2d), printed bearing, saturate vertical, wrap error].
FLAG_KIND, FLAG_PRINTED, FLAG_SATURATE, FLAG_WRAP = range(4)
# World vector (see world_vector): the knobs of fovca_verify.model.world as floats.
WORLD_COLUMNS = ("latency", "bearing_noise", "range_noise", "detection_range", "p_miss", "u_max",
                 "actuator_lag", "perceives", "has_wind", "signal_horizon", "linear")  # fmt: skip
(W_TAU, W_BEARING, W_RANGE, W_DETECT, W_MISS, W_UMAX, W_LAG, W_PERCEIVES,
 W_WIND, W_HORIZON, W_LINEAR) = range(11)  # fmt: skip
TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi


@njit(cache=True, error_model="numpy", inline="always")
def segment_gap(p0x, p0y, p0z, p1x, p1y, p1z, two_r):
    r"""The closest approach inside one Euler step of eq. (1), where relative motion is linear.

    ``p0`` and ``p1`` are ``q_j - q_i`` at the step's start and end. Returns the surface gap at
    the closest point of the segment, the fraction of the step where it lies, and the surface
    gap at the end (the kernel, the lean and the batched engine share this; the reference is
    :func:`fovca_verify.engines.reference.closest_approach`).

    .. math:: s^* = \operatorname{clip}\left(-\frac{p_0 \cdot e}{e \cdot e}, 0, 1\right),
              \quad e = p_1 - p_0, \qquad g = \lVert p_0 + s^* e \rVert - 2r
    """
    ex, ey, ez = p1x - p0x, p1y - p0y, p1z - p0z
    ee = ex * ex + ey * ey + ez * ez
    frac = 0.0
    if ee > 0.0:
        frac = min(max(-(p0x * ex + p0y * ey + p0z * ez) / ee, 0.0), 1.0)
    mx, my, mz = p0x + frac * ex, p0y + frac * ey, p0z + frac * ez
    closest = math.sqrt(mx * mx + my * my + mz * mz) - two_r
    return closest, frac, math.sqrt(p1x * p1x + p1y * p1y + p1z * p1z) - two_r


@njit(cache=True, error_model="numpy", inline="always")
def wrap_angle(a: float) -> float:
    r"""The kernel's copy of :func:`fovca_verify.model.geometry.wrap_angle`, on one float.

    Same convention: ``(-pi, pi]``, ``+-pi -> +pi``, inside left unchanged.

    .. math::

        \operatorname{wrap}(a) = \begin{cases} a & -\pi < a \le \pi \\
            \pi - \big((\pi - a) \bmod 2\pi\big) & \text{otherwise} \end{cases}
    """
    if -math.pi < a <= math.pi:
        return a
    m = (math.pi - a) % TWO_PI
    if m >= TWO_PI:
        m = 0.0
    return math.pi - m


@njit(cache=True, error_model="numpy", inline="always")
def barrier(a: float) -> float:
    r"""The barrier of eqs. (9)–(10) on one float (:func:`fovca_verify.model.geometry.barrier`).

    .. math::

        \beta(a) = \begin{cases} 0 & a < 0 \\ 3a^2 - 2a^3 & 0 \le a < 1 \\
            1 & \text{otherwise} \end{cases}

    NaN stays NaN (it fails every comparison and falls through).
    """
    if a < 0.0:
        return 0.0
    if a < 1.0:
        return a * a * (3.0 - 2.0 * a)
    if a >= 1.0:
        return 1.0
    return a  # NaN


@njit(cache=True, error_model="numpy", inline="always")
def pair_weight(dx, dy, dz, gap, c, s, sign, p):
    r"""``beta_a * beta_d`` of j seen from i (eqs. 7–8); (dx, dy, dz) = q_j - q_i.

    .. math::

        w_{ij} = \beta\left(\frac{\alpha_s - \lambda_{ij}}{\alpha_s - \frac{\pi}{2}}\right)
            \beta\left(\frac{R_s - d_{ij}}{R_s - R_a}\right), \qquad
        \lambda_{ij} = \operatorname{atan2}\big(\lVert h_i \times \sigma o \rVert,\;
            h_i \cdot \sigma o\big), \quad o = q_j - q_i

    ``sign`` is ``sigma``: ``+1`` the faithful bearing, ``-1`` eq. (3) as printed (the offset
    reversed). Two short cuts, exact: ``beta_d = 0`` skips the bearing, and
    ``h_i . o >= 0`` (``lambda <= pi/2``, so eq. 8's argument is ``>= 1``) gives ``beta_a = 1``.
    With ``alpha_s <= pi/2`` eq. (8) becomes a step (see
    :func:`~fovca_verify.model.geometry.angle_weight`).
    """
    beta_d = barrier((p[COL_RS] - gap) / (p[COL_RS] - p[COL_RA]))  # eq. 7
    if beta_d == 0.0:
        return 0.0
    alpha = p[COL_ALPHA]
    width = alpha - HALF_PI
    dot = sign * (c * dx + s * dy)  # |h_i| |q_j - q_i| cos(lambda), eq. 3
    if width > 0.0 and dot >= 0.0:
        return beta_d  # lambda <= pi/2: the ramp argument of eq. 8 is >= 1
    cz = c * dy - s * dx  # |h_i x (q_j - q_i)|^2 = dz^2 + cz^2 (h_i is a horizontal unit vector)
    lam = math.atan2(math.sqrt((s * dz) ** 2 + (c * dz) ** 2 + cz * cz), dot)
    if width > 0.0:
        return barrier((alpha - lam) / width) * beta_d  # eq. 8
    return beta_d if lam < alpha else 0.0  # alpha_s <= pi/2: a step (see geometry)


@njit(cache=True, error_model="numpy")
def sense(q, cos_th, sin_th, p, sign, weights, gaps):
    r"""Fill the pairwise weights (eqs. 7–8) and surface gaps ``d_ij`` of one state.

    .. math::

        d_{ij} = \lVert q_j - q_i \rVert - 2r, \qquad w_{ij} = \beta_{a_j}\beta_{d_j},
        \qquad w_{ii} = d_{ii} = 0
    """
    n = q.shape[0]
    two_r = 2.0 * p[COL_R]
    for i in range(n):
        weights[i, i] = 0.0
        gaps[i, i] = 0.0
        for j in range(n):
            if j != i:
                dx = q[j, 0] - q[i, 0]
                dy = q[j, 1] - q[i, 1]
                dz = q[j, 2] - q[i, 2]
                gap = math.sqrt(dx * dx + dy * dy + dz * dz) - two_r
                gaps[i, j] = gap
                weights[i, j] = pair_weight(dx, dy, dz, gap, cos_th[i], sin_th[i], sign, p)


@njit(cache=True, error_model="numpy")
def law_commands(q, theta, dest, p, flags, cos_th, sin_th, weights, gaps, u, l, v):
    r"""Write the commands of every aircraft into u, l, v (eqs. 3–15).

    The paper's law (``flags[FLAG_KIND] == 0``), with ``w_ij`` from :func:`sense`:

    .. math::

        (x_t, y_t, z_t) &= -\Big(2K_{nav}\big(1 - \max_j w_{ij}\big)(q_i - q_{d_i})
            + \sum_j w_{ij} K_{avoid} \frac{q_j - q_i}{d_{ij}^2 \lVert q_j - q_i \rVert}\Big) \\
        v_i &= v_+ - \max_j w_{ij}\, (v_+ - v_-) \\
        l_i &= \min\big(\max(K_z z_t, -v_i s), v_i s\big), \quad
            s = \max\big(\sin(\alpha_s - \tfrac{\pi}{2} - \rho), 0\big) \\
        u_i &= K_a\big(1 - \max_j w_{ij}\big)\operatorname{wrap}\big(\operatorname{atan2}(y_t, x_t)
            - \theta_i\big) - k\pi v_{max} \sum_j \frac{w_{ij}}{d_{ij}}

    (eqs. 4–6, 11, 12 and 14, 15; ``k = k_yaw``, ``v_max = sqrt(v_+^2 + (v_+ s)^2)``). The 2D
    baseline drops the avoidance sum of the target, holds ``l_i = 0`` and uses ``k pi v_max =
    pi v_+``. With no horizontal target the heading error is 0. Also leaves the law's own
    weights and the gaps in ``weights`` and ``gaps``.
    """
    n = theta.shape[0]
    paper = flags[FLAG_KIND] == 0
    sense(q, cos_th, sin_th, p, -1.0 if flags[FLAG_PRINTED] == 1 else 1.0, weights, gaps)
    two_r = 2.0 * p[COL_R]
    climb = max(math.sin(p[COL_ALPHA] - HALF_PI - p[COL_RHO]), 0.0)
    l_max = p[COL_VP] * climb
    if paper:
        k_pi_vmax = p[COL_KYAW] * math.pi * math.sqrt(p[COL_VP] * p[COL_VP] + l_max * l_max)
    else:
        k_pi_vmax = math.pi * p[COL_VP]
    for i in range(n):
        w_max = 0.0
        ax = 0.0
        ay = 0.0
        az = 0.0
        yaw_sum = 0.0
        for j in range(n):
            w = weights[i, j]
            if w == 0.0:
                continue
            w_max = max(w_max, w)
            gap = gaps[i, j]
            if paper:
                dist = gap + two_r
                scale = w * p[COL_KAVOID] / (gap * gap * dist)  # w * grad of eq. 5
                ax += scale * (q[j, 0] - q[i, 0])
                ay += scale * (q[j, 1] - q[i, 1])
                az += scale * (q[j, 2] - q[i, 2])
            yaw_sum += w / gap
        nav = 2.0 * p[COL_KNAV] * (1.0 - w_max)  # eqs. 4 and 6
        tx = -(nav * (q[i, 0] - dest[i, 0]) + ax)
        ty = -(nav * (q[i, 1] - dest[i, 1]) + ay)
        tz = -(nav * (q[i, 2] - dest[i, 2]) + az)
        v[i] = p[COL_VP] - w_max * (p[COL_VP] - p[COL_VM])  # eq. 11
        if paper:
            lz = p[COL_KZ] * tz  # eq. 14
            if flags[FLAG_SATURATE] == 1:
                l_sat = v[i] * climb  # eq. 12
                lz = min(max(lz, -l_sat), l_sat)
            l[i] = lz
        else:
            l[i] = 0.0
        err = 0.0  # no horizontal target: hold the heading (see controller.heading_error)
        if tx != 0.0 or ty != 0.0:
            err = math.atan2(ty + 0.0, tx) - theta[i]
            if flags[FLAG_WRAP] == 1:
                err = wrap_angle(err)
        u[i] = p[COL_KA] * (1.0 - w_max) * err - k_pi_vmax * yaw_sum  # eq. 15


@njit(cache=True, error_model="numpy", inline="always")
def fold_worse(margins, times, where, prop, value, t, i, j):
    if value < margins[prop]:
        margins[prop] = value
        times[prop] = t
        where[prop, 0] = i
        where[prop, 1] = j


@njit(cache=True, error_model="numpy", inline="always")
def range_rate(dx, dy, dz, dist, i, j, cos_th, sin_th, l, v, wind=None):
    r"""``n . (qdot_i - qdot_j)``, ``n = (q_i - q_j) / dist``; (dx, dy, dz) = q_j - q_i.

    The range rate of Prop. 1, with eq. (1)'s velocities (plus each aircraft's wind ``w``
    when given):

    .. math::

        \dot D_{ij} = \frac{(q_i - q_j) \cdot (\dot q_i - \dot q_j)}{\lVert q_i - q_j \rVert},
        \qquad \dot q_i = (v_i \cos\theta_i,\; v_i \sin\theta_i,\; l_i) + w_i
    """
    if wind is None:  # pruned at compile time: one specialisation each
        return (
            -(
                dx * (v[i] * cos_th[i] - v[j] * cos_th[j])
                + dy * (v[i] * sin_th[i] - v[j] * sin_th[j])
                + dz * (l[i] - l[j])
            )
            / dist
        )
    wx = (v[i] * cos_th[i] + wind[i, 0]) - (v[j] * cos_th[j] + wind[j, 0])
    wy = (v[i] * sin_th[i] + wind[i, 1]) - (v[j] * sin_th[j] + wind[j, 1])
    wz = (l[i] + wind[i, 2]) - (l[j] + wind[j, 2])
    return -(dx * wx + dy * wy + dz * wz) / dist


@njit(cache=True, error_model="numpy", inline="always")
def perceive(past_q, i, j, two_r, world, seed, step, bias, blind):
    """What observer ``i`` perceives of ``j`` (:func:`fovca_verify.model.noise.perceived_offset` of
    the delayed offset, ``i``'s azimuth error ``bias[i]``, its miss signal ``blind[i]``)."""
    return perceived_offset(
        past_q[j, 0] - past_q[i, 0], past_q[j, 1] - past_q[i, 1], past_q[j, 2] - past_q[i, 2],
        two_r, seed, step, i, j, world[W_BEARING], world[W_RANGE], world[W_DETECT],
        max(world[W_MISS], blind[i]), bias[i],
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def perceived_blind(q, cos_th, sin_th, past_q, p, world, seed, step, bias, blind, out):
    """``out[i, j] = 1`` where observer ``i`` perceives ``j`` outside its field of view.

    The kernel's copy of :func:`fovca_verify.engines.perception.perceived_blind`: no detection, or a
    detection whose perceived offset ``o`` has ``h_i . o < cos(alpha_s) |o|`` (eq. 3 on the
    perceived offset, ``h_i`` the own true heading), from the same draws as the law's view.
    """
    n = q.shape[0]
    two_r = 2.0 * p[COL_R]
    cos_alpha = math.cos(p[COL_ALPHA])
    for i in range(n):
        out[i, i] = 0.0
        for j in range(n):
            if j == i:
                continue
            seen, px, py, pz = perceive(past_q, i, j, two_r, world, seed, step, bias, blind)
            norm = math.sqrt(px * px + py * py + pz * pz)
            outside = cos_th[i] * px + sin_th[i] * py < cos_alpha * norm
            out[i, j] = 1.0 if not seen or outside else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def check_state(
    t, q, theta, cos_th, sin_th, u, l, v, weights, gaps, p, consts, margins, times, where,
    sensed, perceived, wind=None,
):  # fmt: skip
    r"""Fold the property margins of one sampled state and its commands into run b.

    .. math::

        m_{blind} &= \min_{\lambda_{ij} > \alpha_s,\ \lambda_{ji} > \alpha_s} \dot D_{ij}
            \qquad m_{turn} = \min_{w_{ij} = 1} \left(-\frac{u_i d_{ij}}{2\pi v_{max}} - 1\right) \\
        m_{input} &= \min_i \min\big(v_i - v_-,\; v_+ - v_i,\; l_{sat}(v_i) - |l_i|,\;
            \pi - |\theta_i|\big)

    blind-approach: for each pair where neither field of view holds the other
    (``lambda > alpha_s`` both ways, faithful eq. 3), the range rate
    ``n . (qdot_i - qdot_j)``, ``n = (q_i - q_j) / |q_i - q_j|``, must be >= 0 (Prop. 1).
    sensed-blind-approach: the same range rate where each perceives the other outside its
    field of view, ``sensed[i, j] = sensed[j, i] = 1`` (:func:`perceived_blind`) when
    ``perceived``, else where both are truly blind (exact perception).
    input-bounds: ``v - v_minus``, ``v_plus - v``, ``l_sat(v) - |l|`` (eqs. 2, 12) and
    ``pi - |theta|``. turn-bound: where ``beta_a beta_d = 1`` (physical sensor),
    ``-u_i d_ij / (2 pi v_max) - 1 >= 0`` (eq. 21 with eq. 15's 2 pi). With ``wind``
    the velocities include each aircraft's ``wind`` (N, 3) when given (eq. 1 with wind).
    """
    n = q.shape[0]
    cos_alpha, climb, two_pi_vmax = consts[0], consts[1], consts[2]
    two_r = 2.0 * p[COL_R]
    for i in range(n):
        low = min(
            v[i] - p[COL_VM], p[COL_VP] - v[i], v[i] * climb - abs(l[i]), math.pi - abs(theta[i])
        )
        fold_worse(margins, times, where, PROP_INPUT, low, t, i, i)
        for j in range(n):
            if j == i:
                continue
            if weights[i, j] == 1.0:
                rel = -u[i] * gaps[i, j] / two_pi_vmax - 1.0
                fold_worse(margins, times, where, PROP_TURN, rel, t, i, j)
            if j > i:
                dx = q[j, 0] - q[i, 0]
                dy = q[j, 1] - q[i, 1]
                dz = q[j, 2] - q[i, 2]
                dist = gaps[i, j] + two_r
                i_blind = cos_th[i] * dx + sin_th[i] * dy < cos_alpha * dist
                j_blind = -(cos_th[j] * dx + sin_th[j] * dy) < cos_alpha * dist
                if i_blind and j_blind:
                    rate = range_rate(dx, dy, dz, dist, i, j, cos_th, sin_th, l, v, wind)
                    fold_worse(margins, times, where, PROP_BLIND, rate, t, i, j)
                    if not perceived:
                        fold_worse(margins, times, where, PROP_SENSED, rate, t, i, j)
                if perceived and sensed[i, j] != 0.0 and sensed[j, i] != 0.0:
                    rate = range_rate(dx, dy, dz, dist, i, j, cos_th, sin_th, l, v, wind)
                    fold_worse(margins, times, where, PROP_SENSED, rate, t, i, j)


@njit(cache=True, error_model="numpy")
def check_state_wind(
    t, q, theta, cos_th, sin_th, u, l, v, weights, gaps, p, consts, margins, times, where,
    sensed, perceived, wind,
):  # fmt: skip
    # not inlined: one copy of check_state in the stepping loop keeps the ideal path fast
    check_state(t, q, theta, cos_th, sin_th, u, l, v, weights, gaps, p, consts, margins,
                 times, where, sensed, perceived, wind)  # fmt: skip


F1D = types.float64[::1]
F2D = types.float64[:, ::1]
F3D = types.float64[:, :, ::1]
I1D = types.int64[::1]
LAW_SIGNATURE = types.void(F2D, F1D, F2D, F1D, F1D, F1D, F1D)
"""``law(q (N,3), theta (N,), dest (N,3), p, u, l, v)`` of a compiled controller (C arrays)."""


@njit(LAW_SIGNATURE, cache=True, error_model="numpy")
def no_law(q, theta, dest, p, u, l, v):  # the law argument of a built-in run (never called)
    pass


@njit(cache=True, error_model="numpy")
def fleet_commands(law, builtin, q, theta, dest, p, flags, u, l, v):
    """The law on one fleet: a built-in law (``flags``) when ``builtin``, else ``law``."""
    m = theta.shape[0]
    if builtin:
        law_commands(q, theta, dest, p, flags, np.cos(theta), np.sin(theta), np.empty((m, m)),
                  np.empty((m, m)), u, l, v)  # fmt: skip
    else:
        u[:] = np.nan
        l[:] = np.nan
        v[:] = np.nan
        law(q, theta, dest, p, u, l, v)


@njit(cache=True, error_model="numpy")
def world_commands(law, builtin, q, theta, past_q, past_theta, dest, p, flags, base_flags,
                    modes, world, seed, step, bias, blind, u, l, v):  # fmt: skip
    """The commands of every aircraft in a world, each by its mode (before actuation).

    The kernel's copy of :func:`fovca_verify.engines.perception.world_commands`: ``avoid`` aircraft
    run the law, ``baseline2d`` ones the 2D baseline (``base_flags``), ``straight`` ones hold
    heading and height at ``v_plus``; with a sensing knob on, each observer runs on its own
    perceived fleet (:func:`fovca_verify.model.noise.perceived_offset` of the delayed offsets,
    observer ``i``'s azimuth error ``bias[i]``, its miss signal ``blind[i]`` a sure miss at 1).
    """
    n = theta.shape[0]
    two_r = 2.0 * p[COL_R]
    tu = np.empty(n)
    tl = np.empty(n)
    tv = np.empty(n)
    for i in range(n):
        u[i] = 0.0
        l[i] = 0.0
        v[i] = p[COL_VP]
    for mode in (MODE_AVOID, MODE_BASELINE):
        mode_builtin = builtin or mode == MODE_BASELINE
        mode_flags = flags if mode == MODE_AVOID else base_flags
        if world[W_PERCEIVES] == 0.0:
            present = False
            for i in range(n):
                present = present or modes[i] == mode
            if not present:
                continue
            fleet_commands(law, mode_builtin, q.copy(), theta.copy(), dest.copy(), p,
                            mode_flags, tu, tl, tv)  # fmt: skip
            for i in range(n):
                if modes[i] == mode:
                    u[i] = tu[i]
                    l[i] = tl[i]
                    v[i] = tv[i]
            continue
        seen_q = np.empty((n, 3))
        for i in range(n):
            if modes[i] != mode:
                continue
            members = np.empty(n, dtype=np.int64)
            m = 0
            own = 0
            for j in range(n):
                if j == i:
                    seen_q[m, 0] = q[i, 0]
                    seen_q[m, 1] = q[i, 1]
                    seen_q[m, 2] = q[i, 2]
                    own = m
                    members[m] = j
                    m += 1
                    continue
                seen, px, py, pz = perceive(past_q, i, j, two_r, world, seed, step, bias, blind)
                if seen:
                    seen_q[m, 0] = past_q[i, 0] + px
                    seen_q[m, 1] = past_q[i, 1] + py
                    seen_q[m, 2] = past_q[i, 2] + pz
                    members[m] = j
                    m += 1
            fleet_q = np.empty((m, 3))
            fleet_theta = np.empty(m)
            fleet_dest = np.empty((m, 3))
            for a in range(m):
                j = members[a]
                fleet_q[a] = seen_q[a]
                fleet_theta[a] = theta[i] if j == i else past_theta[j]
                fleet_dest[a] = dest[j]
            fu = np.empty(m)
            fl = np.empty(m)
            fv = np.empty(m)
            fleet_commands(law, mode_builtin, fleet_q, fleet_theta, fleet_dest, p, mode_flags,
                            fu, fl, fv)  # fmt: skip
            u[i] = fu[own]
            l[i] = fl[own]
            v[i] = fv[own]
