"""Fast batched kernel: the law of :mod:`fovca_verify.controller` for B encounters of N aircraft.

Compiled with numba (``cache=True``, so a fresh process loads the machine code from disk
instead of compiling again). This is the deliberate second copy of the law (DESIGN.md): it is
written as scalar loops for speed, and a differential test holds it to the readable reference
to 1e-9. It knows the built-in laws (:class:`~fovca_verify.controller.PaperLaw` with every
combination of its fields); any other controller runs on the generic engine of
:mod:`fovca_verify.simulate`.

Per run it returns the minimum surface gap ``||q_i - q_j|| - 2r`` over the whole run, taken
along each step's straight segment (not only at the samples), with its time and pair, the RMS
yaw-rate command, the final state, and a status:

* ``STATUS_OK`` — all steps ran;
* ``STATUS_CONTACT`` — a sampled state had two collision spheres touching or overlapping; the
  law is undefined there (eq. 5 is singular), so the run stopped;
* ``STATUS_NONFINITE`` — a command or state became NaN or infinite; the run stopped and the
  non-finite value is reported, never hidden.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from .controller import Commands, PaperLaw
from .geometry import Array
from .params import Params

STATUS_OK = 0
STATUS_CONTACT = 1
STATUS_NONFINITE = 2
STATUS_NAMES = {STATUS_OK: "ok", STATUS_CONTACT: "contact", STATUS_NONFINITE: "nonfinite"}

# Column order of the per-run parameter matrix handed to the compiled code.
PARAM_COLUMNS = (
    "v_plus", "v_minus", "alpha_s", "r", "R_a", "R_s", "K_a", "K_z", "K_nav", "K_avoid",
    "rho", "dt", "k_yaw",
)  # fmt: skip
(_VP, _VM, _ALPHA, _R, _RA, _RS, _KA, _KZ, _KNAV, _KAVOID, _RHO, _DT, _KYAW) = range(13)

# Law flags: [kind (0 paper, 1 baseline2d), printed bearing, saturate vertical, wrap error].
_KIND, _PRINTED, _SATURATE, _WRAP = range(4)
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


def param_matrix(params: Params | Sequence[Params], batch: int) -> np.ndarray:
    """Per-run parameter rows, shape ``(batch, len(PARAM_COLUMNS))``."""
    rows = [params] * batch if isinstance(params, Params) else list(params)
    if len(rows) != batch:
        raise ValueError(f"params: {len(rows)} parameter sets for a batch of {batch} runs")
    return np.array([[getattr(p, c) for c in PARAM_COLUMNS] for p in rows], dtype=np.float64)


@njit(cache=True, error_model="numpy")
def _wrap(a: float) -> float:
    # Same convention as geometry.wrap_angle: (-pi, pi], +-pi -> +pi, inside left unchanged.
    if -math.pi < a <= math.pi:
        return a
    m = (math.pi - a) % _TWO_PI
    if m >= _TWO_PI:
        m = 0.0
    return math.pi - m


@njit(cache=True, error_model="numpy")
def _barrier(a: float) -> float:
    if a < 0.0:
        return 0.0
    if a < 1.0:
        return a * a * (3.0 - 2.0 * a)
    if a >= 1.0:
        return 1.0
    return a  # NaN


@njit(cache=True, error_model="numpy")
def _commands(q, theta, dest, p, flags, cos_th, sin_th, u, l, v):
    """Write the commands of every aircraft into u, l, v (eqs. 3–15)."""
    n = theta.shape[0]
    paper = flags[_KIND] == 0
    sign = -1.0 if flags[_PRINTED] == 1 else 1.0
    alpha = p[_ALPHA]
    width = alpha - _HALF_PI
    two_r = 2.0 * p[_R]
    climb = max(math.sin(alpha - _HALF_PI - p[_RHO]), 0.0)
    l_max = p[_VP] * climb
    if paper:
        k_pi_vmax = p[_KYAW] * math.pi * math.sqrt(p[_VP] * p[_VP] + l_max * l_max)
    else:
        k_pi_vmax = math.pi * p[_VP]
    for i in range(n):
        c = cos_th[i]
        s = sin_th[i]
        w_max = 0.0
        ax = 0.0
        ay = 0.0
        az = 0.0
        yaw_sum = 0.0
        for j in range(n):
            if j == i:
                continue
            dx = q[j, 0] - q[i, 0]
            dy = q[j, 1] - q[i, 1]
            dz = q[j, 2] - q[i, 2]
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            gap = dist - two_r
            beta_d = _barrier((p[_RS] - gap) / (p[_RS] - p[_RA]))  # eq. 7
            if beta_d == 0.0:
                continue
            dot = sign * (c * dx + s * dy)
            if width > 0.0:  # eq. 8
                if dot >= 0.0:
                    beta_a = 1.0  # lambda <= pi/2: the ramp argument is >= 1
                else:
                    cx = s * dz
                    cy = -c * dz
                    cz = c * dy - s * dx
                    lam = math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), dot)
                    beta_a = _barrier((alpha - lam) / width)
            else:
                cx = s * dz
                cy = -c * dz
                cz = c * dy - s * dx
                lam = math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), dot)
                beta_a = 1.0 if lam < alpha else 0.0
            w = beta_a * beta_d
            if w == 0.0:
                continue
            if w > w_max:
                w_max = w
            if paper:
                scale = w * p[_KAVOID] / (gap * gap * dist)  # w * grad of eq. 5
                ax += scale * dx
                ay += scale * dy
                az += scale * dz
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


@njit(cache=True, error_model="numpy")
def _run_batch(
    q0, theta0, dest, steps, params, flags,
    final_q, final_theta, min_gap, min_time, pair, rms_u, status, steps_done,
):  # fmt: skip
    batch, n = theta0.shape
    q = np.empty((n, 3))
    theta = np.empty(n)
    cos_th = np.empty(n)
    sin_th = np.empty(n)
    u = np.empty(n)
    l = np.empty(n)
    v = np.empty(n)
    prev = np.empty((n, 3))
    for b in range(batch):
        p = params[b]
        dt = p[_DT]
        two_r = 2.0 * p[_R]
        q[:, :] = q0[b]
        theta[:] = theta0[b]
        best = np.inf
        best_t = 0.0
        best_i = 0
        best_j = 1
        sum_u2 = 0.0
        code = STATUS_OK
        for i in range(n):  # gap at t = 0
            for j in range(i + 1, n):
                g = math.sqrt(np.sum((q[j] - q[i]) ** 2)) - two_r
                if g < best:
                    best, best_i, best_j = g, i, j
        if best <= 0.0:
            code = STATUS_CONTACT
        k = 0
        while k < steps and code == STATUS_OK:
            for i in range(n):
                cos_th[i] = math.cos(theta[i])
                sin_th[i] = math.sin(theta[i])
            _commands(q, theta, dest[b], p, flags, cos_th, sin_th, u, l, v)
            finite = True
            for i in range(n):
                if not (math.isfinite(u[i]) and math.isfinite(l[i]) and math.isfinite(v[i])):
                    finite = False
            if not finite:
                code = STATUS_NONFINITE
                break
            prev[:, :] = q
            for i in range(n):  # forward Euler on eq. 1
                q[i, 0] += dt * v[i] * cos_th[i]
                q[i, 1] += dt * v[i] * sin_th[i]
                q[i, 2] += dt * l[i]
                theta[i] = _wrap(theta[i] + dt * u[i])
                sum_u2 += u[i] * u[i]
            touching = False
            for i in range(n):  # closest approach along each step's segment
                for j in range(i + 1, n):
                    p0x = prev[j, 0] - prev[i, 0]
                    p0y = prev[j, 1] - prev[i, 1]
                    p0z = prev[j, 2] - prev[i, 2]
                    ex = (q[j, 0] - q[i, 0]) - p0x
                    ey = (q[j, 1] - q[i, 1]) - p0y
                    ez = (q[j, 2] - q[i, 2]) - p0z
                    ee = ex * ex + ey * ey + ez * ez
                    frac = 0.0
                    if ee > 0.0:
                        frac = min(max(-(p0x * ex + p0y * ey + p0z * ez) / ee, 0.0), 1.0)
                    mx = p0x + frac * ex
                    my = p0y + frac * ey
                    mz = p0z + frac * ez
                    g = math.sqrt(mx * mx + my * my + mz * mz) - two_r
                    if g < best:
                        best, best_t, best_i, best_j = g, (k + frac) * dt, i, j
                    end = math.sqrt((ex + p0x) ** 2 + (ey + p0y) ** 2 + (ez + p0z) ** 2)
                    if end - two_r <= 0.0:
                        touching = True
            k += 1
            if touching:
                code = STATUS_CONTACT
        final_q[b] = q
        final_theta[b] = theta
        min_gap[b] = best
        min_time[b] = best_t
        pair[b, 0] = best_i
        pair[b, 1] = best_j
        rms_u[b] = math.sqrt(sum_u2 / (n * k)) if k > 0 else 0.0
        status[b] = code
        steps_done[b] = k


@dataclass(frozen=True)
class BatchResult:
    """Per-run summaries of a batch; every array has the batch as its first axis."""

    min_gap: Array
    """Minimum of ``||q_i - q_j|| - 2r`` over the run and all pairs (negative: collision)."""
    min_time: Array
    """Time of that minimum (inside a step, not only at samples)."""
    pair: np.ndarray
    """The pair ``(i, j)``, ``i < j``, of that minimum, shape ``(B, 2)``."""
    rms_u: Array
    """RMS of the yaw-rate command over all aircraft and steps run."""
    status: np.ndarray
    """``STATUS_OK``, ``STATUS_CONTACT`` or ``STATUS_NONFINITE`` per run."""
    steps_done: np.ndarray
    final_q: Array
    final_theta: Array


def simulate_batch(
    q0: Array,
    theta0: Array,
    dest: Array,
    steps: int,
    params: Params | Sequence[Params] = Params(),
    law: PaperLaw = PaperLaw(),
) -> BatchResult:
    """Run B encounters of N aircraft with a built-in law; shapes (B,N,3), (B,N), (B,N,3).

    ``params`` is one :class:`Params` for every run or one per run.
    """
    q0 = np.ascontiguousarray(q0, dtype=np.float64)
    theta0 = np.ascontiguousarray(theta0, dtype=np.float64)
    dest = np.ascontiguousarray(dest, dtype=np.float64)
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
    result = BatchResult(
        min_gap=np.empty(batch),
        min_time=np.empty(batch),
        pair=np.empty((batch, 2), dtype=np.int64),
        rms_u=np.empty(batch),
        status=np.empty(batch, dtype=np.int64),
        steps_done=np.empty(batch, dtype=np.int64),
        final_q=np.empty((batch, n, 3)),
        final_theta=np.empty((batch, n)),
    )
    _run_batch(
        q0, theta0, dest, int(steps), param_matrix(params, batch), law_flags(law),
        result.final_q, result.final_theta, result.min_gap, result.min_time, result.pair,
        result.rms_u, result.status, result.steps_done,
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
        law_flags(law), np.cos(theta), np.sin(theta), u, l, v,
    )  # fmt: skip
    return Commands(u=u, l=l, v=v)
