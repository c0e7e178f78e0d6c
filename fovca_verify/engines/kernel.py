"""Fast batched kernel: the law of :mod:`fovca_verify.model.law` for B encounters of N aircraft.

Compiled with numba (``cache=True``, so a fresh process loads the machine code from disk
instead of compiling again). This is the deliberate second copy of the law (docs/model.md): it is
written as scalar loops for speed, and a differential test holds it to the readable reference
to 1e-9. It knows the built-in laws (:class:`~fovca_verify.model.law.PaperLaw` with every
combination of its fields) and runs a user's compiled law (:mod:`fovca_verify.engines.compiled`) in
the same stepping code; any other controller runs on the generic engine of
:mod:`fovca_verify.engines.reference`.

Per run it returns the minimum surface gap ``||q_i - q_j|| - 2r`` over the whole run, taken
along each step's straight segment (not only at the samples), with its time and pair, the RMS
yaw-rate command, the final state, and a status:

* ``STATUS_OK`` — all steps ran;
* ``STATUS_CONTACT`` — a sampled state had two collision spheres touching or overlapping; the
  law is undefined there (eq. 5 is singular), so the run stopped;
* ``STATUS_NONFINITE`` — a command or state became NaN or infinite; the run stopped, and
  every margin of the run is NaN (at the time it stopped): a finding of kind
  ``numerical-fault``, never hidden and never a pass.

The same stepping loop records a requirement's signals at every sample when asked
(:func:`record_channels`, the signals of :mod:`fovca_verify.engines.channels`): a requirement's
search steps its runs here, with no second copy of the step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numba import njit, types

from ..errors import InputError
from ..model.disturbance import DisturbancePoints, signal_at
from ..model.geometry import Array
from ..model.law import Commands, PaperLaw, baseline_2d
from ..model.params import Params
from ..model.world import IDEAL, World, WorldError
from .channels import hold_last, sample_channels
from .kernel_steps import (
    COL_ALPHA,
    COL_DT,
    COL_R,
    COL_RHO,
    COL_VP,
    F1D,
    F2D,
    F3D,
    FLAG_PRINTED,
    HALF_PI,
    I1D,
    KERNEL_PROPERTIES,
    LAW_SIGNATURE,
    PARAM_COLUMNS,
    PROP_SEPARATION,
    STATUS_CONTACT,
    STATUS_NAMES,
    STATUS_NONFINITE,
    STATUS_OK,
    W_HORIZON,
    W_LAG,
    W_LINEAR,
    W_PERCEIVES,
    W_TAU,
    W_UMAX,
    W_WIND,
    WORLD_COLUMNS,
    check_state,
    check_state_wind,
    fold_worse,
    law_commands,
    no_law,
    perceived_blind,
    segment_gap,
    sense,
    world_commands,
    wrap_angle,
)

__all__ = [
    "KERNEL_PROPERTIES",
    "LAW_SIGNATURE",
    "PARAM_COLUMNS",
    "STATUS_CONTACT",
    "STATUS_NAMES",
    "STATUS_NONFINITE",
    "STATUS_OK",
    "WORLD_COLUMNS",
    "BatchResult",
    "KernelLaw",
    "kernel_commands",
    "law_flags",
    "param_matrix",
    "record_channels",
    "simulate_batch",
    "world_vector",
]


class KernelLaw(Protocol):
    """What the kernel needs of a compiled controller (:mod:`fovca_verify.engines.compiled`)."""

    def kernel_law(self) -> Any:
        """The law, a numba dispatcher of :data:`LAW_SIGNATURE`."""
        ...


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


def _signal_points(
    world: World, signals: DisturbancePoints, batch: int, n: int
) -> list[np.ndarray]:
    """Per-run control points as the kernel takes them: wind (B, K, 3N), bearing and miss
    (B, K, N)."""
    out = []
    given_all = (*signals, None, None, None)[:3]
    for given, own, width in zip(given_all, world.signal_arrays(n), (3 * n, n, n), strict=True):
        points = given if given is not None else np.broadcast_to(own, (batch, *own.shape))
        out.append(np.require(np.reshape(points, (batch, -1, width)), np.float64, ["C", "W"]))
    return out


def world_vector(world: World, signals: DisturbancePoints = (None, None, None)) -> np.ndarray:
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
        raise InputError(f"params: {len(rows)} parameter sets for a batch of {batch} runs")
    return np.array([[getattr(p, c) for c in PARAM_COLUMNS] for p in rows], dtype=np.float64)


@njit(
    types.void(
        types.FunctionType(LAW_SIGNATURE), types.boolean, F3D, F2D, F3D, types.int64, F2D, I1D,
        types.boolean, F3D, F2D, F1D, I1D, I1D, F2D, F2D, types.int64[:, :, ::1],
        types.boolean, F1D, types.int64, I1D, F2D, I1D, F3D, F3D, F3D, types.int64[:, ::1], F3D,
    ),
    cache=True,
    error_model="numpy",
)  # fmt: skip
def _run_batch(
    law, builtin, q0, theta0, dest, steps, params, flags, monitor,
    final_q, final_theta, rms_u, status, steps_done, margins, times, where,
    ideal, world, seed, modes, base_wind, base_flags, wind_points, bearing_points, miss_points,
    channels, recorded,
):  # fmt: skip
    """Step the batch with a built-in law (``builtin``, selected by ``flags``) or ``law``.

    One stepping and margin code for both: the law is the only difference. ``law`` is a
    first-class function, so this compiles (and caches) once for every compiled controller;
    it sees copies of the state, and commands it leaves unwritten stay NaN (a nonfinite run).
    Unless ``ideal``, the commands come from :func:`world_commands` (the world vector
    ``world``, per-aircraft ``modes`` and ``base_wind``, noise ``seed``, each run's signal
    control points ``wind_points`` (B, K, 3N), ``bearing_points`` and ``miss_points``
    (B, K, N), K = 0 for none), the turn rate is saturated and lagged and the wind is added
    to eq. (1); ``ideal`` is the original path. With a non-empty channel table ``channels``
    (:mod:`~fovca_verify.engines.channels`) each sample's channels go to ``recorded``
    (C, B, T+1), the last sample's with the last commands held, the samples past a run's end
    holding it.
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
    perceives = not ideal and world[W_PERCEIVES] == 1.0
    prev = np.empty((n, 3))
    printed = flags[FLAG_PRINTED] == 1
    consts = np.empty(3)
    has_wind = world[W_WIND] == 1.0
    u_max = world[W_UMAX]
    linear = world[W_LINEAR] == 1.0
    wind = base_wind.copy()
    gust = np.zeros(3 * n)
    bias = np.zeros(n)
    blind = np.zeros(n)
    u_applied = np.zeros(n)
    recording = channels.shape[0] > 0
    held = np.empty((3, n))  # the last finite commands, held at a recorded run's last sample
    run_margins = np.empty(margins.shape[1])  # this run's, folded locally then stored
    run_times = np.empty(margins.shape[1])
    run_where = np.empty((margins.shape[1], 2), dtype=np.int64)
    for b in range(batch):
        p = params[b]
        dt = p[COL_DT]
        two_r = 2.0 * p[COL_R]
        consts[0] = math.cos(p[COL_ALPHA])
        consts[1] = max(math.sin(p[COL_ALPHA] - HALF_PI - p[COL_RHO]), 0.0)
        consts[2] = 2.0 * math.pi * math.sqrt(p[COL_VP] ** 2 + (p[COL_VP] * consts[1]) ** 2)
        q[:, :] = q0[b]
        theta[:] = theta0[b]
        run_margins[:] = np.inf
        run_times[:] = 0.0
        run_where[:, :] = 0
        run_where[PROP_SEPARATION, 1] = 1
        sum_u2 = 0.0
        code = STATUS_OK
        for i in range(n):  # gap at t = 0
            for j in range(i + 1, n):
                g = math.sqrt(np.sum((q[j] - q[i]) ** 2)) - two_r
                fold_worse(run_margins, run_times, run_where, PROP_SEPARATION, g, 0.0, i, j)
        best = run_margins[PROP_SEPARATION]
        best_t = run_times[PROP_SEPARATION]
        best_i = run_where[PROP_SEPARATION, 0]
        best_j = run_where[PROP_SEPARATION, 1]
        if best <= 0.0:
            code = STATUS_CONTACT
        delay = 0 if ideal else round(world[W_TAU] / dt)
        lag = 0.0 if ideal or world[W_LAG] == 0.0 else dt / world[W_LAG]
        past_q = np.empty((delay + 1, n, 3))  # ring buffer of the last delay + 1 states
        past_theta = np.empty((delay + 1, n))
        for s in range(delay + 1):  # before t = tau the initial state stands for the past
            past_q[s] = q
            past_theta[s] = theta
        u_applied[:] = 0.0
        held[:, :] = np.nan
        oldest = 0
        k = 0
        while k < steps and code == STATUS_OK:
            for i in range(n):
                cos_th[i] = math.cos(theta[i])
                sin_th[i] = math.sin(theta[i])
            if wind_points.shape[1] > 0:  # the adversarial wind now (disturbance.signal_at)
                signal_at(wind_points[b], k * dt, world[W_HORIZON], linear, gust)
                for i in range(n):
                    for c in range(3):
                        wind[i, c] = base_wind[i, c] + gust[3 * i + c]
            if bearing_points.shape[1] > 0:
                signal_at(bearing_points[b], k * dt, world[W_HORIZON], linear, bias)
            if miss_points.shape[1] > 0:  # always piecewise-constant: missed or not
                signal_at(miss_points[b], k * dt, world[W_HORIZON], False, blind)
            if not ideal:
                past_q[k % (delay + 1)] = q
                past_theta[k % (delay + 1)] = theta
                oldest = (k + 1) % (delay + 1)  # the state of step max(k - delay, 0)
                world_commands(law, builtin, q, theta, past_q[oldest], past_theta[oldest],
                                dest[b], p, flags, base_flags, modes, world, seed, k, bias,
                                blind, u, l, v)  # fmt: skip
                for i in range(n):  # actuation: saturation, then the first-order lag
                    command = min(max(u[i], -u_max), u_max)
                    if lag > 0.0:
                        command = u_applied[i] + lag * (command - u_applied[i])
                    u_applied[i] = command
                    u[i] = command
            elif builtin:
                law_commands(q, theta, dest[b], p, flags, cos_th, sin_th, weights, gaps, u, l, v)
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
            if recording:
                sample_channels(q, q0[b], theta, cos_th, sin_th, u, l, v, wind, consts[0], two_r,
                                channels, recorded, b, k)  # fmt: skip
                for i in range(n):
                    held[0, i], held[1, i], held[2, i] = u[i], l[i], v[i]
            if monitor:
                sensed = weights
                if printed or not builtin or not ideal:  # the properties: the physical sensor
                    sense(q, cos_th, sin_th, p, 1.0, physical, gaps)
                    sensed = physical
                if perceives:  # what each observer perceived this step (sensed-blind-approach)
                    perceived_blind(q, cos_th, sin_th, past_q[oldest], p, world, seed, k,
                                     bias, blind, sensed_blind)  # fmt: skip
                if has_wind:
                    check_state_wind(k * dt, q, theta, cos_th, sin_th, u, l, v, sensed, gaps,
                                      p, consts, run_margins, run_times, run_where,
                                      sensed_blind, perceives, wind)  # fmt: skip
                else:
                    check_state(k * dt, q, theta, cos_th, sin_th, u, l, v, sensed, gaps, p,
                                 consts, run_margins, run_times, run_where, sensed_blind,
                                 perceives)  # fmt: skip
            prev[:, :] = q
            for i in range(n):  # forward Euler on eq. 1
                q[i, 0] += dt * v[i] * cos_th[i]
                q[i, 1] += dt * v[i] * sin_th[i]
                q[i, 2] += dt * l[i]
                theta[i] = wrap_angle(theta[i] + dt * u[i])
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
                    if g < best:  # locals, not fold_worse: array stores here halve the speed
                        best, best_t, best_i, best_j = g, (k + frac) * dt, i, j
                    if end <= 0.0:
                        touching = True
            k += 1
            if touching:
                code = STATUS_CONTACT
        fold_worse(run_margins, run_times, run_where, PROP_SEPARATION, best, best_t, best_i, best_j)
        if recording:  # the last sample: its state, the last commands held
            for i in range(n):
                cos_th[i] = math.cos(theta[i])
                sin_th[i] = math.sin(theta[i])
            sample_channels(q, q0[b], theta, cos_th, sin_th, held[0], held[1], held[2], wind,
                            consts[0], two_r, channels, recorded, b, k)  # fmt: skip
            hold_last(recorded, b, k)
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
        return self.margins[:, PROP_SEPARATION]

    @property
    def min_time(self) -> Array:
        return self.times[:, PROP_SEPARATION]

    @property
    def pair(self) -> np.ndarray:
        return self.where[:, PROP_SEPARATION]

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
    signals: DisturbancePoints = (None, None, None),
) -> BatchResult:
    """Run B encounters of N aircraft; shapes (B,N,3), (B,N), (B,N,3).

    ``law`` is a built-in law or a compiled controller (:mod:`fovca_verify.engines.compiled`).
    ``params`` is one :class:`Params` for every run or one per run. With ``monitor=False``
    only the separation margin is computed (the others stay ``inf``), which is faster.
    ``world`` (:mod:`fovca_verify.model.world`) applies to every run; it is checked against each
    run's ``dt`` (a :class:`~fovca_verify.model.world.WorldError` if it does not fit). ``signals``
    are per-run control points of adversarial signals, wind ``(B, K, N, 3)``, bearing and
    miss ``(B, K, N)`` (:mod:`fovca_verify.model.disturbance`; None: the world's own, if any, for
    every
    run), over the world's ``signal_horizon`` and interpolation.
    """
    return _simulate(q0, theta0, dest, steps, params, law, monitor, world, signals)[0]


def record_channels(
    q0: Array, theta0: Array, dest: Array, steps: int, params: Params | Sequence[Params],
    law: PaperLaw | KernelLaw, channels: np.ndarray, world: World = IDEAL,
    signals: DisturbancePoints = (None, None, None),
) -> tuple[BatchResult, Array]:  # fmt: skip
    """Run a batch as :func:`simulate_batch` (separation only; in ``world``, with the
    adversarial ``signals``) and record the ``channels`` (a table of
    :mod:`~fovca_verify.engines.channels`) at every sample.

    Returns the batch's result and the channels ``(C, B, steps + 1)``: sample ``k`` of run
    ``b`` is its state after ``k`` steps with the commands applied from it; its last sample
    (``steps_done[b]``) holds the last finite commands (NaN if none) and the samples past it
    hold the last one.
    """
    table = np.require(channels, np.int64, ["C"]).reshape(-1, 2)
    return _simulate(q0, theta0, dest, steps, params, law, False, world, signals, table)


def _simulate(
    q0: Array, theta0: Array, dest: Array, steps: int, params: Params | Sequence[Params],
    law: PaperLaw | KernelLaw, monitor: bool, world: World, signals: DisturbancePoints,
    channels: np.ndarray | None = None,
) -> tuple[BatchResult, Array]:  # fmt: skip
    """:func:`simulate_batch`, recording ``channels`` (None: none) as it runs."""
    if channels is None:
        channels = np.empty((0, 2), dtype=np.int64)
    # C-contiguous and writeable: the types of _run_batch's signature (a copy only if need be)
    q0 = np.require(q0, np.float64, ["C", "W"])
    theta0 = np.require(theta0, np.float64, ["C", "W"])
    dest = np.require(dest, np.float64, ["C", "W"])
    if q0.ndim != 3 or q0.shape[2] != 3 or q0.shape[1] < 2:
        raise InputError(f"q0: shape {q0.shape}, expected (B, N, 3) with N >= 2")
    batch, n, _ = q0.shape
    if theta0.shape != (batch, n) or dest.shape != (batch, n, 3):
        raise InputError(
            f"theta0 {theta0.shape} and dest {dest.shape}: expected ({batch}, {n}) and "
            f"({batch}, {n}, 3)"
        )
    if steps < 0:
        raise InputError(f"steps={steps}: must be >= 0")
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
    recorded = np.empty((len(channels), batch if len(channels) else 0, int(steps) + 1))
    matrix = param_matrix(params, batch)
    for dt in sorted(set(matrix[:, COL_DT].tolist())):
        world.check(n, dt)
    searched = any(s is not None for s in signals)
    if searched and not world.signal_horizon > 0.0:
        raise WorldError(
            f"world signal_horizon={world.signal_horizon!r}: must be > 0 with a signal"
        )
    if isinstance(law, PaperLaw):
        function, builtin, flags = no_law, True, law_flags(law)
    else:
        function, builtin, flags = law.kernel_law(), False, law_flags(PaperLaw())
    wind_points, bearing_points, miss_points = _signal_points(world, signals, batch, n)
    _run_batch(
        function, builtin, q0, theta0, dest, int(steps), matrix, flags, monitor,
        result.final_q, result.final_theta, result.rms_u, result.status, result.steps_done,
        result.margins, result.times, result.where,
        world.is_ideal and not searched, world_vector(world, signals), world.seed,
        world.mode_codes(n), world.wind_matrix(n), law_flags(baseline_2d),
        wind_points, bearing_points, miss_points, channels, recorded,
    )  # fmt: skip
    return result, recorded


def kernel_commands(
    q: Array, theta: Array, dest: Array, params: Params = Params(), law: PaperLaw = PaperLaw()
) -> Commands:
    """One evaluation of the compiled law (for the differential test against the reference)."""
    q = np.ascontiguousarray(q, dtype=np.float64)
    theta = np.ascontiguousarray(theta, dtype=np.float64)
    n = theta.shape[0]
    u, l, v = np.empty(n), np.empty(n), np.empty(n)
    law_commands(
        q, theta, np.ascontiguousarray(dest, dtype=np.float64), param_matrix(params, 1)[0],
        law_flags(law), np.cos(theta), np.sin(theta), np.empty((n, n)), np.empty((n, n)),
        u, l, v,
    )  # fmt: skip
    return Commands(u=u, l=l, v=v)
