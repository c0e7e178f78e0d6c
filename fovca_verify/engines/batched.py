"""The batched engine: ``B`` encounters stepped at once for a ``@batched`` controller.

Each step makes one call of the controller for every run still going, through the checked
adapter (:class:`~fovca_verify.engines.adapter.BatchedCall`); then one compiled pass over the runs
folds the property margins of the sampled state with the kernel's own per-state check
(``kernel_steps.check_state``, physical sensing by ``kernel_steps.sense``), advances forward
Euler on eq. (1) and folds the closest approach inside the step. So it computes what
:func:`~fovca_verify.engines.kernel.simulate_batch` computes for a built-in law — the same
definitions, fold order and stops (contact, including at ``t = 0``) — and returns the same
:class:`~fovca_verify.engines.kernel.BatchResult`: every caller of the kernel takes either. A run
that
stopped (contact, or a non-finite command: ``nonfinite``, margins NaN) leaves the batch the
controller sees; the others go on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numba import njit

from ..model.geometry import Array
from ..model.law import Controller
from ..model.params import Params
from .adapter import BatchedCall
from .kernel import (
    KERNEL_PROPERTIES,
    PARAM_COLUMNS,
    STATUS_CONTACT,
    STATUS_NONFINITE,
    STATUS_OK,
    BatchResult,
    param_matrix,
)
from .kernel_steps import check_state, segment_gap, sense
from .kernel_steps import wrap_angle as wrap_scalar

__all__ = ["simulate_batched"]

_SEP = KERNEL_PROPERTIES.index("separation")
_ALPHA, _R, _RHO, _VP, _DT = (
    PARAM_COLUMNS.index(c) for c in ("alpha_s", "r", "rho", "v_plus", "dt")
)


@njit(cache=True, error_model="numpy")
def _advance(  # pragma: no cover - compiled
    rows: np.ndarray,
    q: Array,
    theta: Array,
    u: Array,
    l: Array,
    v: Array,
    params: Array,
    k: int,
    monitor: bool,
    margins: Array,
    times: Array,
    where: np.ndarray,
    sum_u2: Array,
    touching: np.ndarray,
) -> None:
    """One step of the runs still going (row ``a`` of the compacted arrays is run ``rows[a]``).

    Folds the margins of the state and its commands with the kernel's own ``check_state``
    (physical sensing by the kernel's ``sense``), advances forward Euler on eq. (1) in place,
    folds the closest approach inside the step and flags runs whose new sample touches.
    """
    active, n = theta.shape
    cos_th = np.empty(n)
    sin_th = np.empty(n)
    weights = np.empty((n, n))
    gaps = np.empty((n, n))
    consts = np.empty(3)
    prev = np.empty((n, 3))
    for a in range(active):
        b = rows[a]
        p = params[b]
        dt = p[_DT]
        two_r = 2.0 * p[_R]
        for i in range(n):
            cos_th[i] = math.cos(theta[a, i])
            sin_th[i] = math.sin(theta[a, i])
        if monitor:
            consts[0] = math.cos(p[_ALPHA])
            consts[1] = max(math.sin(p[_ALPHA] - 0.5 * math.pi - p[_RHO]), 0.0)
            consts[2] = 2.0 * math.pi * math.sqrt(p[_VP] ** 2 + (p[_VP] * consts[1]) ** 2)
            sense(q[a], cos_th, sin_th, p, 1.0, weights, gaps)
            check_state(k * dt, q[a], theta[a], cos_th, sin_th, u[a], l[a], v[a], weights,
                         gaps, p, consts, margins[b], times[b], where[b], weights,
                         False)  # fmt: skip  # exact perception: sensed-blind is blind
        prev[:, :] = q[a]
        for i in range(n):  # forward Euler on eq. (1)
            q[a, i, 0] += dt * v[a, i] * cos_th[i]
            q[a, i, 1] += dt * v[a, i] * sin_th[i]
            q[a, i, 2] += dt * l[a, i]
            theta[a, i] = wrap_scalar(theta[a, i] + dt * u[a, i])
            sum_u2[b] += u[a, i] * u[a, i]
        touching[a] = False
        for i in range(n):  # closest approach along the step's segment (as the kernel)
            for j in range(i + 1, n):
                g, frac, end = segment_gap(
                    prev[j, 0] - prev[i, 0], prev[j, 1] - prev[i, 1], prev[j, 2] - prev[i, 2],
                    q[a, j, 0] - q[a, i, 0], q[a, j, 1] - q[a, i, 1], q[a, j, 2] - q[a, i, 2],
                    two_r,
                )  # fmt: skip
                if g < margins[b, _SEP]:
                    margins[b, _SEP] = g
                    times[b, _SEP] = (k + frac) * dt
                    where[b, _SEP, 0] = i
                    where[b, _SEP, 1] = j
                if end <= 0.0:
                    touching[a] = True


@njit(cache=True, error_model="numpy")
def _start(
    q: Array, params: Array, margins: Array, times: Array, where: np.ndarray
) -> None:  # pragma: no cover - compiled
    """Fold the gap at ``t = 0`` of every run (as the kernel does)."""
    batch, n, _ = q.shape
    for b in range(batch):
        margins[b, :] = np.inf
        times[b, :] = 0.0
        where[b, :, :] = 0
        where[b, _SEP, 1] = 1
        two_r = 2.0 * params[b, _R]
        for i in range(n):
            for j in range(i + 1, n):
                g = math.sqrt(np.sum((q[b, j] - q[b, i]) ** 2)) - two_r
                if g < margins[b, _SEP]:
                    margins[b, _SEP] = g
                    where[b, _SEP, 0] = i
                    where[b, _SEP, 1] = j


def simulate_batched(
    q0: Array,
    theta0: Array,
    dest: Array,
    steps: int,
    params: Params | Sequence[Params],
    controller: Controller,
    monitor: bool = True,
) -> BatchResult:
    """Run ``B`` encounters of ``N`` aircraft with a ``@batched`` controller.

    Parameters
    ----------
    q0, theta0, dest : array
        Initial positions ``(B, N, 3)``, headings ``(B, N)``, destinations ``(B, N, 3)``.
    steps : int
        Euler steps at most.
    params : Params or sequence of Params
        One for every run, or one per run.
    controller : Controller
        A controller marked ``@fovca_verify.batched``.
    monitor : bool, optional
        With False only the separation margin is folded (the others stay ``inf``).

    Returns
    -------
    BatchResult
        As :func:`~fovca_verify.engines.kernel.simulate_batch` returns for a built-in law.

    Raises
    ------
    ControllerError
        The controller raised or answered the wrong shapes (the batch cannot go on).
    """
    final_q = np.array(q0, dtype=np.float64)
    final_theta = np.array(theta0, dtype=np.float64)
    batch, n = final_theta.shape
    rows_params = [params] * batch if isinstance(params, Params) else list(params)
    matrix = param_matrix(rows_params, batch)
    k_props = len(KERNEL_PROPERTIES)
    margins, times = np.empty((batch, k_props)), np.empty((batch, k_props))
    where = np.empty((batch, k_props, 2), dtype=np.int64)
    _start(final_q, matrix, margins, times, where)
    status = np.where(margins[:, _SEP] <= 0.0, STATUS_CONTACT, STATUS_OK).astype(np.int64)
    done = np.zeros(batch, dtype=np.int64)
    sum_u2 = np.zeros(batch)
    rows = np.flatnonzero(status == STATUS_OK)
    # the runs still going, compacted: gathered again only when some stop
    q, theta = final_q[rows], final_theta[rows]
    call = BatchedCall(controller, np.asarray(dest)[rows], [rows_params[r] for r in rows])

    def stop(keep: np.ndarray, code: int, k: int) -> None:
        nonlocal rows, q, theta
        gone = np.ones(len(rows), dtype=bool)
        gone[keep] = False
        final_q[rows], final_theta[rows] = q, theta
        done[rows[gone]] = k
        status[rows[gone]] = code
        rows, q, theta = rows[keep], q[keep], theta[keep]
        call.take(keep)

    k = 0
    while k < steps and rows.size:
        commands, finite = call(q, theta)
        u, l, v = commands
        if not finite.all():  # those runs stop here, before their state moves
            keep = np.flatnonzero(finite)
            u, l, v = u[keep], l[keep], v[keep]
            stop(keep, STATUS_NONFINITE, k)
            if rows.size == 0:
                break
        touching = np.empty(len(rows), dtype=np.bool_)
        _advance(rows, q, theta, np.ascontiguousarray(u), np.ascontiguousarray(l),
                 np.ascontiguousarray(v), matrix, k, monitor, margins, times, where, sum_u2,
                 touching)  # fmt: skip
        k += 1
        if touching.any():
            stop(np.flatnonzero(~touching), STATUS_CONTACT, k)
    stop(np.arange(0), STATUS_OK, k)  # the runs that ran every step
    bad = status == STATUS_NONFINITE
    margins[bad] = np.nan
    times[bad] = (done[bad] * matrix[bad, _DT])[:, None]
    rms = np.where(done > 0, np.sqrt(sum_u2 / (n * np.maximum(done, 1))), 0.0)
    return BatchResult(
        margins=margins, times=times, where=where, rms_u=rms,
        status=status, steps_done=done, final_q=final_q, final_theta=final_theta,
    )  # fmt: skip
