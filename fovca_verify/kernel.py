"""Fast batched kernel: the law of :mod:`fovca_verify.controller` for B encounters of N aircraft.

Compiled with numba (``cache=True``, so a fresh process loads the machine code from disk
instead of compiling again). This is the deliberate second copy of the law (DESIGN.md): it is
written as scalar loops for speed, and a differential test holds it to the readable reference
to 1e-9. It knows the built-in laws (:class:`~fovca_verify.controller.PaperLaw` with every
combination of its fields) and runs a user's compiled law (:mod:`fovca_verify.compiled`) in
the same stepping code; any other controller runs on the generic engine of
:mod:`fovca_verify.simulate`.

Per run it returns the minimum surface gap ``||q_i - q_j|| - 2r`` over the whole run, taken
along each step's straight segment (not only at the samples), with its time and pair, the RMS
yaw-rate command, the final state, and a status:

* ``STATUS_OK`` — all steps ran;
* ``STATUS_CONTACT`` — a sampled state had two collision spheres touching or overlapping; the
  law is undefined there (eq. 5 is singular), so the run stopped;
* ``STATUS_NONFINITE`` — a command or state became NaN or infinite; the run stopped, and
  every margin of the run is NaN (at the time it stopped): a finding of kind
  ``numerical-fault``, never hidden and never a pass.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numba import njit, types

from .controller import Commands, PaperLaw, baseline_2d
from .disturbance import Signals, signal_at
from .geometry import Array
from .noise import perceived_offset
from .params import Params
from .world import IDEAL, MODE_AVOID, MODE_BASELINE, World, WorldError


class KernelLaw(Protocol):
    """What the kernel needs of a compiled controller (:mod:`fovca_verify.compiled`)."""

    def kernel_law(self) -> Any:
        """The law, a numba dispatcher of :data:`LAW_SIGNATURE`."""
        ...


STATUS_OK = 0
STATUS_CONTACT = 1
STATUS_NONFINITE = 2
STATUS_NAMES = {STATUS_OK: "ok", STATUS_CONTACT: "contact", STATUS_NONFINITE: "nonfinite"}

# Column order of the per-run parameter matrix handed to the compiled code.
PARAM_COLUMNS = Params.FIELDS
(_VP, _VM, _ALPHA, _R, _RA, _RS, _KA, _KZ, _KNAV, _KAVOID, _RHO, _DT, _KYAW) = range(13)

# Properties whose margins the kernel folds, in this column order (see properties.py).
KERNEL_PROPERTIES = (
    "separation", "blind-approach", "input-bounds", "turn-bound", "sensed-blind-approach",
)  # fmt: skip
_P_SEPARATION, _P_BLIND, _P_INPUT, _P_TURN, _P_SENSED = range(5)

# Law flags: [kind (0 paper, 1 baseline2d), printed bearing, saturate vertical, wrap error].
_KIND, _PRINTED, _SATURATE, _WRAP = range(4)
# World vector (see world_vector): the knobs of fovca_verify.world as floats.
WORLD_COLUMNS = ("latency", "bearing_noise", "range_noise", "detection_range", "p_miss", "u_max",
                 "actuator_lag", "perceives", "has_wind", "signal_horizon", "linear")  # fmt: skip
(_W_TAU, _W_BEARING, _W_RANGE, _W_DETECT, _W_MISS, _W_UMAX, _W_LAG, _W_PERCEIVES,
 _W_WIND, _W_HORIZON, _W_LINEAR) = range(11)  # fmt: skip
_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi


def law_flags(law: PaperLaw) -> np.ndarray:
    """The integer flags that select ``law`` inside the compiled code."""
    return np.array(
        [
            0 if law.kind == "paper" else 1,
            1 if law.bearing == "printed" else 0,
            1 if law.saturate_vertical else 0,
            1 if law.wrap_heading_error else 0,
        ],
        dtype=np.int64,
    )


def _signal_points(world: World, signals: Signals, batch: int, n: int) -> list[np.ndarray]:
    """Per-run control points as the kernel takes them: wind (B, K, 3N), bearing and miss
    (B, K, N)."""
    out = []
    given_all = (*signals, None, None, None)[:3]
    for given, own, width in zip(given_all, world.signal_arrays(n), (3 * n, n, n), strict=True):
        points = given if given is not None else np.broadcast_to(own, (batch, *own.shape))
        out.append(np.require(np.reshape(points, (batch, -1, width)), np.float64, ["C", "W"]))
    return out


def world_vector(world: World, signals: Signals = (None, None, None)) -> np.ndarray:
    """The world's knobs in :data:`WORLD_COLUMNS` order (the flags as 0/1); per-run
    ``signals`` turn on the wind and the perception they drive."""
    values = {**{c: getattr(world, c) for c in WORLD_COLUMNS[:7]},
              "perceives": world.perceives or any(s is not None for s in signals[1:]),
              "has_wind": world.has_wind or signals[0] is not None,
              "signal_horizon": world.signal_horizon,
              "linear": world.signal_interpolation == "linear"}  # fmt: skip
    return np.array([float(values[c]) for c in WORLD_COLUMNS], dtype=np.float64)


def param_matrix(params: Params | Sequence[Params], batch: int) -> np.ndarray:
    """Per-run parameter rows, shape ``(batch, len(PARAM_COLUMNS))``."""
    rows = [params] * batch if isinstance(params, Params) else list(params)
    if len(rows) != batch:
        raise ValueError(f"params: {len(rows)} parameter sets for a batch of {batch} runs")
    return np.array([[getattr(p, c) for c in PARAM_COLUMNS] for p in rows], dtype=np.float64)


@njit(cache=True, error_model="numpy", inline="always")
def segment_gap(p0x, p0y, p0z, p1x, p1y, p1z, two_r):
    r"""The closest approach inside one Euler step of eq. (1), where relative motion is linear.

    ``p0`` and ``p1`` are ``q_j - q_i`` at the step's start and end. Returns the surface gap at
    the closest point of the segment, the fraction of the step where it lies, and the surface
    gap at the end (the kernel, the lean and the batched engine share this; the reference is
    :func:`fovca_verify.simulate.closest_approach`).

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
def _wrap(a: float) -> float:
    # Same convention as geometry.wrap_angle: (-pi, pi], +-pi -> +pi, inside left unchanged.
    if -math.pi < a <= math.pi:
        return a
    m = (math.pi - a) % _TWO_PI
    if m >= _TWO_PI:
        m = 0.0
    return math.pi - m


@njit(cache=True, error_model="numpy", inline="always")
def _barrier(a: float) -> float:
    if a < 0.0:
        return 0.0
    if a < 1.0:
        return a * a * (3.0 - 2.0 * a)
    if a >= 1.0:
        return 1.0
    return a  # NaN


@njit(cache=True, error_model="numpy", inline="always")
def _weight(dx, dy, dz, gap, c, s, sign, p):
    """``beta_a * beta_d`` of j seen from i (eqs. 7–8); (dx, dy, dz) = q_j - q_i."""
    beta_d = _barrier((p[_RS] - gap) / (p[_RS] - p[_RA]))  # eq. 7
    if beta_d == 0.0:
        return 0.0
    alpha = p[_ALPHA]
    width = alpha - _HALF_PI
    dot = sign * (c * dx + s * dy)  # |h_i| |q_j - q_i| cos(lambda), eq. 3
    if width > 0.0 and dot >= 0.0:
        return beta_d  # lambda <= pi/2: the ramp argument of eq. 8 is >= 1
    cz = c * dy - s * dx  # |h_i x (q_j - q_i)|^2 = dz^2 + cz^2 (h_i is a horizontal unit vector)
    lam = math.atan2(math.sqrt((s * dz) ** 2 + (c * dz) ** 2 + cz * cz), dot)
    if width > 0.0:
        return _barrier((alpha - lam) / width) * beta_d  # eq. 8
    return beta_d if lam < alpha else 0.0  # alpha_s <= pi/2: a step (see geometry)


@njit(cache=True, error_model="numpy")
def _sense(q, cos_th, sin_th, p, sign, weights, gaps):
    """Fill the pairwise weights (eqs. 7–8) and surface gaps ``d_ij`` of one state."""
    n = q.shape[0]
    two_r = 2.0 * p[_R]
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
                weights[i, j] = _weight(dx, dy, dz, gap, cos_th[i], sin_th[i], sign, p)


@njit(cache=True, error_model="numpy")
def _commands(q, theta, dest, p, flags, cos_th, sin_th, weights, gaps, u, l, v):
    """Write the commands of every aircraft into u, l, v (eqs. 3–15).

    Also leaves the law's own weights and the gaps in ``weights`` and ``gaps``.
    """
    n = theta.shape[0]
    paper = flags[_KIND] == 0
    _sense(q, cos_th, sin_th, p, -1.0 if flags[_PRINTED] == 1 else 1.0, weights, gaps)
    two_r = 2.0 * p[_R]
    climb = max(math.sin(p[_ALPHA] - _HALF_PI - p[_RHO]), 0.0)
    l_max = p[_VP] * climb
    if paper:
        k_pi_vmax = p[_KYAW] * math.pi * math.sqrt(p[_VP] * p[_VP] + l_max * l_max)
    else:
        k_pi_vmax = math.pi * p[_VP]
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
                scale = w * p[_KAVOID] / (gap * gap * dist)  # w * grad of eq. 5
                ax += scale * (q[j, 0] - q[i, 0])
                ay += scale * (q[j, 1] - q[i, 1])
                az += scale * (q[j, 2] - q[i, 2])
            yaw_sum += w / gap
        nav = 2.0 * p[_KNAV] * (1.0 - w_max)  # eqs. 4 and 6
        tx = -(nav * (q[i, 0] - dest[i, 0]) + ax)
        ty = -(nav * (q[i, 1] - dest[i, 1]) + ay)
        tz = -(nav * (q[i, 2] - dest[i, 2]) + az)
        v[i] = p[_VP] - w_max * (p[_VP] - p[_VM])  # eq. 11
        if paper:
            lz = p[_KZ] * tz  # eq. 14
            if flags[_SATURATE] == 1:
                l_sat = v[i] * climb  # eq. 12
                lz = min(max(lz, -l_sat), l_sat)
            l[i] = lz
        else:
            l[i] = 0.0
        err = 0.0  # no horizontal target: hold the heading (see controller.heading_error)
        if tx != 0.0 or ty != 0.0:
            err = math.atan2(ty + 0.0, tx) - theta[i]
            if flags[_WRAP] == 1:
                err = _wrap(err)
        u[i] = p[_KA] * (1.0 - w_max) * err - k_pi_vmax * yaw_sum  # eq. 15


@njit(cache=True, error_model="numpy", inline="always")
def _worse(margins, times, where, prop, value, t, i, j):
    if value < margins[prop]:
        margins[prop] = value
        times[prop] = t
        where[prop, 0] = i
        where[prop, 1] = j


@njit(cache=True, error_model="numpy", inline="always")
def _range_rate(dx, dy, dz, dist, i, j, cos_th, sin_th, l, v, wind=None):
    """``n . (qdot_i - qdot_j)``, ``n = (q_i - q_j) / dist``; (dx, dy, dz) = q_j - q_i."""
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
def _perceive(past_q, i, j, two_r, world, seed, step, bias, blind):
    """What observer ``i`` perceives of ``j`` (:func:`fovca_verify.noise.perceived_offset` of
    the delayed offset, ``i``'s azimuth error ``bias[i]``, its miss signal ``blind[i]``)."""
    return perceived_offset(
        past_q[j, 0] - past_q[i, 0], past_q[j, 1] - past_q[i, 1], past_q[j, 2] - past_q[i, 2],
        two_r, seed, step, i, j, world[_W_BEARING], world[_W_RANGE], world[_W_DETECT],
        max(world[_W_MISS], blind[i]), bias[i],
    )  # fmt: skip


@njit(cache=True, error_model="numpy")
def _perceived_blind(q, cos_th, sin_th, past_q, p, world, seed, step, bias, blind, out):
    """``out[i, j] = 1`` where observer ``i`` perceives ``j`` outside its field of view.

    The kernel's copy of :func:`fovca_verify.perception.perceived_blind`: no detection, or a
    detection whose perceived offset ``o`` has ``h_i . o < cos(alpha_s) |o|`` (eq. 3 on the
    perceived offset, ``h_i`` the own true heading), from the same draws as the law's view.
    """
    n = q.shape[0]
    two_r = 2.0 * p[_R]
    cos_alpha = math.cos(p[_ALPHA])
    for i in range(n):
        out[i, i] = 0.0
        for j in range(n):
            if j == i:
                continue
            seen, px, py, pz = _perceive(past_q, i, j, two_r, world, seed, step, bias, blind)
            norm = math.sqrt(px * px + py * py + pz * pz)
            outside = cos_th[i] * px + sin_th[i] * py < cos_alpha * norm
            out[i, j] = 1.0 if not seen or outside else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _check_state(
    t, q, theta, cos_th, sin_th, u, l, v, weights, gaps, p, consts, margins, times, where,
    sensed, perceived, wind=None,
):  # fmt: skip
    """Fold the property margins of one sampled state and its commands into run b.

    blind-approach: for each pair where neither field of view holds the other
    (``lambda > alpha_s`` both ways, faithful eq. 3), the range rate
    ``n . (qdot_i - qdot_j)``, ``n = (q_i - q_j) / |q_i - q_j|``, must be >= 0 (Prop. 1).
    sensed-blind-approach: the same range rate where each perceives the other outside its
    field of view, ``sensed[i, j] = sensed[j, i] = 1`` (:func:`_perceived_blind`) when
    ``perceived``, else where both are truly blind (exact perception).
    input-bounds: ``v - v_minus``, ``v_plus - v``, ``l_sat(v) - |l|`` (eqs. 2, 12) and
    ``pi - |theta|``. turn-bound: where ``beta_a beta_d = 1`` (physical sensor),
    ``-u_i d_ij / (2 pi v_max) - 1 >= 0`` (eq. 21 with eq. 15's 2 pi). With ``wind``
    the velocities include each aircraft's ``wind`` (N, 3) when given (eq. 1 with wind).
    """
    n = q.shape[0]
    cos_alpha, climb, two_pi_vmax = consts[0], consts[1], consts[2]
    two_r = 2.0 * p[_R]
    for i in range(n):
        low = min(v[i] - p[_VM], p[_VP] - v[i], v[i] * climb - abs(l[i]), math.pi - abs(theta[i]))
        _worse(margins, times, where, _P_INPUT, low, t, i, i)
        for j in range(n):
            if j == i:
                continue
            if weights[i, j] == 1.0:
                rel = -u[i] * gaps[i, j] / two_pi_vmax - 1.0
                _worse(margins, times, where, _P_TURN, rel, t, i, j)
            if j > i:
                dx = q[j, 0] - q[i, 0]
                dy = q[j, 1] - q[i, 1]
                dz = q[j, 2] - q[i, 2]
                dist = gaps[i, j] + two_r
                i_blind = cos_th[i] * dx + sin_th[i] * dy < cos_alpha * dist
                j_blind = -(cos_th[j] * dx + sin_th[j] * dy) < cos_alpha * dist
                if i_blind and j_blind:
                    rate = _range_rate(dx, dy, dz, dist, i, j, cos_th, sin_th, l, v, wind)
                    _worse(margins, times, where, _P_BLIND, rate, t, i, j)
                    if not perceived:
                        _worse(margins, times, where, _P_SENSED, rate, t, i, j)
                if perceived and sensed[i, j] != 0.0 and sensed[j, i] != 0.0:
                    rate = _range_rate(dx, dy, dz, dist, i, j, cos_th, sin_th, l, v, wind)
                    _worse(margins, times, where, _P_SENSED, rate, t, i, j)


@njit(cache=True, error_model="numpy")
def _check_state_wind(
    t, q, theta, cos_th, sin_th, u, l, v, weights, gaps, p, consts, margins, times, where,
    sensed, perceived, wind,
):  # fmt: skip
    # not inlined: one copy of _check_state in the stepping loop keeps the ideal path fast
    _check_state(t, q, theta, cos_th, sin_th, u, l, v, weights, gaps, p, consts, margins,
                 times, where, sensed, perceived, wind)  # fmt: skip


_F1 = types.float64[::1]
_F2 = types.float64[:, ::1]
_F3 = types.float64[:, :, ::1]
_I1 = types.int64[::1]
LAW_SIGNATURE = types.void(_F2, _F1, _F2, _F1, _F1, _F1, _F1)
"""``law(q (N,3), theta (N,), dest (N,3), p, u, l, v)`` of a compiled controller (C arrays)."""


@njit(LAW_SIGNATURE, cache=True, error_model="numpy")
def _no_law(q, theta, dest, p, u, l, v):  # the law argument of a built-in run (never called)
    pass


@njit(cache=True, error_model="numpy")
def _fleet_commands(law, builtin, q, theta, dest, p, flags, u, l, v):
    """The law on one fleet: a built-in law (``flags``) when ``builtin``, else ``law``."""
    m = theta.shape[0]
    if builtin:
        _commands(q, theta, dest, p, flags, np.cos(theta), np.sin(theta), np.empty((m, m)),
                  np.empty((m, m)), u, l, v)  # fmt: skip
    else:
        u[:] = np.nan
        l[:] = np.nan
        v[:] = np.nan
        law(q, theta, dest, p, u, l, v)


@njit(cache=True, error_model="numpy")
def _world_commands(law, builtin, q, theta, past_q, past_theta, dest, p, flags, base_flags,
                    modes, world, seed, step, bias, blind, u, l, v):  # fmt: skip
    """The commands of every aircraft in a world, each by its mode (before actuation).

    The kernel's copy of :func:`fovca_verify.perception.world_commands`: ``avoid`` aircraft
    run the law, ``baseline2d`` ones the 2D baseline (``base_flags``), ``straight`` ones hold
    heading and height at ``v_plus``; with a sensing knob on, each observer runs on its own
    perceived fleet (:func:`fovca_verify.noise.perceived_offset` of the delayed offsets,
    observer ``i``'s azimuth error ``bias[i]``, its miss signal ``blind[i]`` a sure miss at 1).
    """
    n = theta.shape[0]
    two_r = 2.0 * p[_R]
    tu = np.empty(n)
    tl = np.empty(n)
    tv = np.empty(n)
    for i in range(n):
        u[i] = 0.0
        l[i] = 0.0
        v[i] = p[_VP]
    for mode in (MODE_AVOID, MODE_BASELINE):
        mode_builtin = builtin or mode == MODE_BASELINE
        mode_flags = flags if mode == MODE_AVOID else base_flags
        if world[_W_PERCEIVES] == 0.0:
            present = False
            for i in range(n):
                present = present or modes[i] == mode
            if not present:
                continue
            _fleet_commands(law, mode_builtin, q.copy(), theta.copy(), dest.copy(), p,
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
                seen, px, py, pz = _perceive(past_q, i, j, two_r, world, seed, step, bias, blind)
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
            _fleet_commands(law, mode_builtin, fleet_q, fleet_theta, fleet_dest, p, mode_flags,
                            fu, fl, fv)  # fmt: skip
            u[i] = fu[own]
            l[i] = fl[own]
            v[i] = fv[own]


@njit(
    types.void(
        types.FunctionType(LAW_SIGNATURE), types.boolean, _F3, _F2, _F3, types.int64, _F2, _I1,
        types.boolean, _F3, _F2, _F1, _I1, _I1, _F2, _F2, types.int64[:, :, ::1],
        types.boolean, _F1, types.int64, _I1, _F2, _I1, _F3, _F3, _F3,
    ),
    cache=True,
    error_model="numpy",
)  # fmt: skip
def _run_batch(
    law, builtin, q0, theta0, dest, steps, params, flags, monitor,
    final_q, final_theta, rms_u, status, steps_done, margins, times, where,
    ideal, world, seed, modes, base_wind, base_flags, wind_points, bearing_points, miss_points,
):  # fmt: skip
    """Step the batch with a built-in law (``builtin``, selected by ``flags``) or ``law``.

    One stepping and margin code for both: the law is the only difference. ``law`` is a
    first-class function, so this compiles (and caches) once for every compiled controller;
    it sees copies of the state, and commands it leaves unwritten stay NaN (a nonfinite run).
    Unless ``ideal``, the commands come from :func:`_world_commands` (the world vector
    ``world``, per-aircraft ``modes`` and ``base_wind``, noise ``seed``, each run's signal
    control points ``wind_points`` (B, K, 3N), ``bearing_points`` and ``miss_points``
    (B, K, N), K = 0 for none), the turn rate is saturated and lagged and the wind is added
    to eq. (1); ``ideal`` is the original path.
    """
    batch, n = theta0.shape
    q = np.empty((n, 3))
    theta = np.empty(n)
    q_in = np.empty((n, 3))
    theta_in = np.empty(n)
    dest_in = np.empty((n, 3))
    cos_th = np.empty(n)
    sin_th = np.empty(n)
    u = np.empty(n)
    l = np.empty(n)
    v = np.empty(n)
    weights = np.empty((n, n))
    gaps = np.empty((n, n))
    physical = np.empty((n, n))
    sensed_blind = np.zeros((n, n))
    perceives = not ideal and world[_W_PERCEIVES] == 1.0
    prev = np.empty((n, 3))
    printed = flags[_PRINTED] == 1
    consts = np.empty(3)
    has_wind = world[_W_WIND] == 1.0
    u_max = world[_W_UMAX]
    linear = world[_W_LINEAR] == 1.0
    wind = base_wind.copy()
    gust = np.zeros(3 * n)
    bias = np.zeros(n)
    blind = np.zeros(n)
    u_applied = np.zeros(n)
    run_margins = np.empty(margins.shape[1])  # this run's, folded locally then stored
    run_times = np.empty(margins.shape[1])
    run_where = np.empty((margins.shape[1], 2), dtype=np.int64)
    for b in range(batch):
        p = params[b]
        dt = p[_DT]
        two_r = 2.0 * p[_R]
        consts[0] = math.cos(p[_ALPHA])
        consts[1] = max(math.sin(p[_ALPHA] - _HALF_PI - p[_RHO]), 0.0)
        consts[2] = 2.0 * math.pi * math.sqrt(p[_VP] ** 2 + (p[_VP] * consts[1]) ** 2)
        q[:, :] = q0[b]
        theta[:] = theta0[b]
        run_margins[:] = np.inf
        run_times[:] = 0.0
        run_where[:, :] = 0
        run_where[_P_SEPARATION, 1] = 1
        sum_u2 = 0.0
        code = STATUS_OK
        for i in range(n):  # gap at t = 0
            for j in range(i + 1, n):
                g = math.sqrt(np.sum((q[j] - q[i]) ** 2)) - two_r
                _worse(run_margins, run_times, run_where, _P_SEPARATION, g, 0.0, i, j)
        best = run_margins[_P_SEPARATION]
        best_t = run_times[_P_SEPARATION]
        best_i = run_where[_P_SEPARATION, 0]
        best_j = run_where[_P_SEPARATION, 1]
        if best <= 0.0:
            code = STATUS_CONTACT
        delay = 0 if ideal else round(world[_W_TAU] / dt)
        lag = 0.0 if ideal or world[_W_LAG] == 0.0 else dt / world[_W_LAG]
        past_q = np.empty((delay + 1, n, 3))  # ring buffer of the last delay + 1 states
        past_theta = np.empty((delay + 1, n))
        for s in range(delay + 1):  # before t = tau the initial state stands for the past
            past_q[s] = q
            past_theta[s] = theta
        u_applied[:] = 0.0
        oldest = 0
        k = 0
        while k < steps and code == STATUS_OK:
            for i in range(n):
                cos_th[i] = math.cos(theta[i])
                sin_th[i] = math.sin(theta[i])
            if wind_points.shape[1] > 0:  # the adversarial wind now (disturbance.signal_at)
                signal_at(wind_points[b], k * dt, world[_W_HORIZON], linear, gust)
                for i in range(n):
                    for c in range(3):
                        wind[i, c] = base_wind[i, c] + gust[3 * i + c]
            if bearing_points.shape[1] > 0:
                signal_at(bearing_points[b], k * dt, world[_W_HORIZON], linear, bias)
            if miss_points.shape[1] > 0:  # always piecewise-constant: missed or not
                signal_at(miss_points[b], k * dt, world[_W_HORIZON], False, blind)
            if not ideal:
                past_q[k % (delay + 1)] = q
                past_theta[k % (delay + 1)] = theta
                oldest = (k + 1) % (delay + 1)  # the state of step max(k - delay, 0)
                _world_commands(law, builtin, q, theta, past_q[oldest], past_theta[oldest],
                                dest[b], p, flags, base_flags, modes, world, seed, k, bias,
                                blind, u, l, v)  # fmt: skip
                for i in range(n):  # actuation: saturation, then the first-order lag
                    command = min(max(u[i], -u_max), u_max)
                    if lag > 0.0:
                        command = u_applied[i] + lag * (command - u_applied[i])
                    u_applied[i] = command
                    u[i] = command
            elif builtin:
                _commands(q, theta, dest[b], p, flags, cos_th, sin_th, weights, gaps, u, l, v)
            else:
                q_in[:, :] = q
                theta_in[:] = theta
                dest_in[:, :] = dest[b]
                u[:] = np.nan
                l[:] = np.nan
                v[:] = np.nan
                law(q_in, theta_in, dest_in, p, u, l, v)
            finite = True
            for i in range(n):
                if not (math.isfinite(u[i]) and math.isfinite(l[i]) and math.isfinite(v[i])):
                    finite = False
            if not finite:
                code = STATUS_NONFINITE
                break
            if monitor:
                sensed = weights
                if printed or not builtin or not ideal:  # the properties: the physical sensor
                    _sense(q, cos_th, sin_th, p, 1.0, physical, gaps)
                    sensed = physical
                if perceives:  # what each observer perceived this step (sensed-blind-approach)
                    _perceived_blind(q, cos_th, sin_th, past_q[oldest], p, world, seed, k,
                                     bias, blind, sensed_blind)  # fmt: skip
                if has_wind:
                    _check_state_wind(k * dt, q, theta, cos_th, sin_th, u, l, v, sensed, gaps,
                                      p, consts, run_margins, run_times, run_where,
                                      sensed_blind, perceives, wind)  # fmt: skip
                else:
                    _check_state(k * dt, q, theta, cos_th, sin_th, u, l, v, sensed, gaps, p,
                                 consts, run_margins, run_times, run_where, sensed_blind,
                                 perceives)  # fmt: skip
            prev[:, :] = q
            for i in range(n):  # forward Euler on eq. 1
                q[i, 0] += dt * v[i] * cos_th[i]
                q[i, 1] += dt * v[i] * sin_th[i]
                q[i, 2] += dt * l[i]
                theta[i] = _wrap(theta[i] + dt * u[i])
                sum_u2 += u[i] * u[i]
            if has_wind:  # a loop of its own: the ideal path's loop stays as it was
                for i in range(n):
                    for c in range(3):
                        q[i, c] += dt * wind[i, c]
            touching = False
            for i in range(n):  # closest approach along each step's segment
                for j in range(i + 1, n):
                    g, frac, end = segment_gap(
                        prev[j, 0] - prev[i, 0], prev[j, 1] - prev[i, 1],
                        prev[j, 2] - prev[i, 2], q[j, 0] - q[i, 0], q[j, 1] - q[i, 1],
                        q[j, 2] - q[i, 2], two_r,
                    )  # fmt: skip
                    if g < best:  # locals, not _worse: array stores here halve the speed
                        best, best_t, best_i, best_j = g, (k + frac) * dt, i, j
                    if end <= 0.0:
                        touching = True
            k += 1
            if touching:
                code = STATUS_CONTACT
        _worse(run_margins, run_times, run_where, _P_SEPARATION, best, best_t, best_i, best_j)
        if code == STATUS_NONFINITE:  # no margin is defined past a NaN: never a pass
            run_margins[:] = np.nan
            run_times[:] = k * dt
        margins[b] = run_margins
        times[b] = run_times
        where[b] = run_where
        final_q[b] = q
        final_theta[b] = theta
        rms_u[b] = math.sqrt(sum_u2 / (n * k)) if k > 0 else 0.0
        status[b] = code
        steps_done[b] = k


@dataclass(frozen=True)
class BatchResult:
    """Per-run results of a batch; every array has the batch as its first axis.

    ``margins[:, k]`` is the margin of property ``KERNEL_PROPERTIES[k]`` (negative: violated;
    ``inf``: the property never applied; NaN: the run went non-finite), ``times[:, k]`` when
    it was worst and ``where[:, k]`` the pair ``(i, j)`` (or the aircraft ``(i, i)``).
    """

    margins: Array
    times: Array
    where: np.ndarray
    rms_u: Array
    """RMS of the yaw-rate command over all aircraft and steps run."""
    status: np.ndarray
    """``STATUS_OK``, ``STATUS_CONTACT`` or ``STATUS_NONFINITE`` per run."""
    steps_done: np.ndarray
    final_q: Array
    final_theta: Array

    @property
    def min_gap(self) -> Array:
        """Minimum of ``||q_i - q_j|| - 2r`` over the run and all pairs (inside steps)."""
        return self.margins[:, _P_SEPARATION]

    @property
    def min_time(self) -> Array:
        return self.times[:, _P_SEPARATION]

    @property
    def pair(self) -> np.ndarray:
        return self.where[:, _P_SEPARATION]

    def margin(self, name: str) -> Array:
        """The margins of one property by name (one of ``KERNEL_PROPERTIES``)."""
        return self.margins[:, KERNEL_PROPERTIES.index(name)]


def simulate_batch(
    q0: Array,
    theta0: Array,
    dest: Array,
    steps: int,
    params: Params | Sequence[Params] = Params(),
    law: PaperLaw | KernelLaw = PaperLaw(),
    monitor: bool = True,
    world: World = IDEAL,
    signals: Signals = (None, None, None),
) -> BatchResult:
    """Run B encounters of N aircraft; shapes (B,N,3), (B,N), (B,N,3).

    ``law`` is a built-in law or a compiled controller (:mod:`fovca_verify.compiled`).
    ``params`` is one :class:`Params` for every run or one per run. With ``monitor=False``
    only the separation margin is computed (the others stay ``inf``), which is faster.
    ``world`` (:mod:`fovca_verify.world`) applies to every run; it is checked against each
    run's ``dt`` (a :class:`~fovca_verify.world.WorldError` if it does not fit). ``signals``
    are per-run control points of adversarial signals, wind ``(B, K, N, 3)``, bearing and
    miss ``(B, K, N)`` (:mod:`fovca_verify.disturbance`; None: the world's own, if any, for every
    run), over the world's ``signal_horizon`` and interpolation.
    """
    # C-contiguous and writeable: the types of _run_batch's signature (a copy only if need be)
    q0 = np.require(q0, np.float64, ["C", "W"])
    theta0 = np.require(theta0, np.float64, ["C", "W"])
    dest = np.require(dest, np.float64, ["C", "W"])
    if q0.ndim != 3 or q0.shape[2] != 3 or q0.shape[1] < 2:
        raise ValueError(f"q0: shape {q0.shape}, expected (B, N, 3) with N >= 2")
    batch, n, _ = q0.shape
    if theta0.shape != (batch, n) or dest.shape != (batch, n, 3):
        raise ValueError(
            f"theta0 {theta0.shape} and dest {dest.shape}: expected ({batch}, {n}) and "
            f"({batch}, {n}, 3)"
        )
    if steps < 0:
        raise ValueError(f"steps={steps}: must be >= 0")
    k = len(KERNEL_PROPERTIES)
    result = BatchResult(
        margins=np.empty((batch, k)),
        times=np.empty((batch, k)),
        where=np.empty((batch, k, 2), dtype=np.int64),
        rms_u=np.empty(batch),
        status=np.empty(batch, dtype=np.int64),
        steps_done=np.empty(batch, dtype=np.int64),
        final_q=np.empty((batch, n, 3)),
        final_theta=np.empty((batch, n)),
    )
    matrix = param_matrix(params, batch)
    for dt in sorted(set(matrix[:, _DT].tolist())):
        world.check(n, dt)
    searched = any(s is not None for s in signals)
    if searched and not world.signal_horizon > 0.0:
        raise WorldError(
            f"world signal_horizon={world.signal_horizon!r}: must be > 0 with a signal"
        )
    if isinstance(law, PaperLaw):
        function, builtin, flags = _no_law, True, law_flags(law)
    else:
        function, builtin, flags = law.kernel_law(), False, law_flags(PaperLaw())
    _run_batch(
        function, builtin, q0, theta0, dest, int(steps), matrix, flags, monitor,
        result.final_q, result.final_theta, result.rms_u, result.status, result.steps_done,
        result.margins, result.times, result.where,
        world.is_ideal and not searched, world_vector(world, signals), world.seed,
        world.mode_codes(n), world.wind_matrix(n), law_flags(baseline_2d),
        *_signal_points(world, signals, batch, n),
    )  # fmt: skip
    return result


def kernel_commands(
    q: Array, theta: Array, dest: Array, params: Params = Params(), law: PaperLaw = PaperLaw()
) -> Commands:
    """One evaluation of the compiled law (for the differential test against the reference)."""
    q = np.ascontiguousarray(q, dtype=np.float64)
    theta = np.ascontiguousarray(theta, dtype=np.float64)
    n = theta.shape[0]
    u, l, v = np.empty(n), np.empty(n), np.empty(n)
    _commands(
        q, theta, np.ascontiguousarray(dest, dtype=np.float64), param_matrix(params, 1)[0],
        law_flags(law), np.cos(theta), np.sin(theta), np.empty((n, n)), np.empty((n, n)),
        u, l, v,
    )  # fmt: skip
    return Commands(u=u, l=l, v=v)
