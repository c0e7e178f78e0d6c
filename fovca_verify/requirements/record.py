"""Recorded runs of a batch: the states and commands of every step, for a requirement's signals.

A built-in property is folded while the kernel runs; a requirement reads whole signals, so
its search needs each run's states. :func:`record_batch` steps a batch of encounters in the
ideal world for the laws the kernel runs (the built-in laws and ``@compiled`` controllers),
the kernel's ideal path operation by operation — the built-in law of
:func:`~fovca_verify.engines.kernel_steps.law_commands`, or the compiled one on a copy of the
state, forward
Euler ``q += dt v cos(theta)`` ..., the wrap, a stop at a sample with touching spheres or at a
non-finite command — and keeps every sampled state and command. :func:`batch_signals` turns
that into :class:`~.signals.Signals`; other controllers and worlds run on the generic engine,
one :class:`~fovca_verify.engines.reference.Trace` each (:func:`scenario_signals`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit, types

from ..engines.compiled import runs_on_kernel
from ..engines.kernel import law_flags, param_matrix
from ..engines.kernel_steps import (
    COL_DT,
    COL_R,
    LAW_SIGNATURE,
    STATUS_CONTACT,
    STATUS_NONFINITE,
    STATUS_OK,
    law_commands,
    no_law,
    segment_gap,
    wrap_angle,
)
from ..engines.reference import simulate
from ..model.geometry import Array
from ..model.law import Controller, PaperLaw
from ..model.params import Params
from ..model.scenarios import Scenario
from ..model.world import IDEAL, World
from .signals import Signals, signals_from_states, signals_from_trace

__all__ = ["Recorded", "batch_signals", "record_batch", "records_on_kernel", "scenario_signals"]

_F2, _F3, _F4 = types.float64[:, ::1], types.float64[:, :, ::1], types.float64[:, :, :, ::1]
_I1 = types.int64[::1]


@njit(
    types.void(
        types.FunctionType(LAW_SIGNATURE), types.boolean, _F3, _F2, _F3, types.int64, _F2, _I1,
        _F4, _F3, _F3, _F3, _F3, _I1, _I1,
    ),
    cache=True,
    error_model="numpy",
)  # fmt: skip
def _record(
    law, builtin, q0, theta0, dest, steps, params, flags, qs, thetas, us, ls, vs, status, done
):  # pragma: no cover - compiled
    batch, n = theta0.shape
    u, l, v = np.empty(n), np.empty(n), np.empty(n)
    cos_th, sin_th = np.empty(n), np.empty(n)
    prev = np.empty((n, 3))
    q_in, theta_in, dest_in = np.empty((n, 3)), np.empty(n), np.empty((n, 3))
    weights, gaps = np.empty((n, n)), np.empty((n, n))
    for b in range(batch):
        p = params[b]
        dt, two_r = p[COL_DT], 2.0 * p[COL_R]
        q = q0[b].copy()
        theta = theta0[b].copy()
        qs[b, 0] = q
        thetas[b, 0] = theta
        code = STATUS_OK
        for i in range(n):  # the kernel's contact at t = 0
            for j in range(i + 1, n):
                if math.sqrt(np.sum((q[j] - q[i]) ** 2)) - two_r <= 0.0:
                    code = STATUS_CONTACT
        k = 0
        while k < steps and code == STATUS_OK:
            for i in range(n):
                cos_th[i] = math.cos(theta[i])
                sin_th[i] = math.sin(theta[i])
            if builtin:  # the kernel's two calls, on buffers kept across steps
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
            us[b, k] = u
            ls[b, k] = l
            vs[b, k] = v
            prev[:, :] = q
            for i in range(n):  # forward Euler on eq. 1, as the kernel
                q[i, 0] += dt * v[i] * cos_th[i]
                q[i, 1] += dt * v[i] * sin_th[i]
                q[i, 2] += dt * l[i]
                theta[i] = wrap_angle(theta[i] + dt * u[i])
            k += 1
            qs[b, k] = q
            thetas[b, k] = theta
            for i in range(n):
                for j in range(i + 1, n):
                    end = segment_gap(
                        prev[j, 0] - prev[i, 0], prev[j, 1] - prev[i, 1],
                        prev[j, 2] - prev[i, 2], q[j, 0] - q[i, 0], q[j, 1] - q[i, 1],
                        q[j, 2] - q[i, 2], two_r,
                    )[2]  # fmt: skip
                    if end <= 0.0:
                        code = STATUS_CONTACT
        status[b] = code
        done[b] = k


@dataclass(frozen=True)
class Recorded:
    """A recorded batch: ``q`` (B, T+1, N, 3), ``theta`` (B, T+1, N), the commands ``u``,
    ``l``, ``v`` (B, T+1, N) with each run's last command held to its last sample, and per
    run its status (the kernel's codes) and steps done."""

    q: Array
    theta: Array
    u: Array
    l: Array
    v: Array
    status: np.ndarray
    steps_done: np.ndarray


def records_on_kernel(controller: Controller, world: World = IDEAL) -> bool:
    """Whether :func:`record_batch` runs ``controller`` in ``world`` (a kernel law, ideal)."""
    return runs_on_kernel(controller) and world.is_ideal


def record_batch(
    q0: Array, theta0: Array, dest: Array, steps: int, params: Params | Sequence[Params],
    controller: Controller,
) -> Recorded:  # fmt: skip
    """Run and record a batch of encounters (a kernel law, the ideal world); shapes as
    :func:`~fovca_verify.engines.kernel.simulate_batch`."""
    if not runs_on_kernel(controller):
        raise TypeError("record_batch runs the built-in laws and @compiled controllers")
    q0 = np.require(q0, np.float64, ["C", "W"])
    theta0 = np.require(theta0, np.float64, ["C", "W"])
    dest = np.require(dest, np.float64, ["C", "W"])
    batch, n = theta0.shape
    if isinstance(controller, PaperLaw):
        function, builtin, flags = no_law, True, law_flags(controller)
    else:
        function, builtin, flags = controller.kernel_law(), False, law_flags(PaperLaw())
    qs = np.zeros((batch, steps + 1, n, 3))
    thetas = np.zeros((batch, steps + 1, n))
    us, ls, vs = (np.full((batch, steps + 1, n), np.nan) for _ in range(3))
    status = np.empty(batch, dtype=np.int64)
    done = np.empty(batch, dtype=np.int64)
    _record(function, builtin, q0, theta0, dest, int(steps), param_matrix(params, batch), flags,
            qs, thetas, us, ls, vs, status, done)  # fmt: skip
    rows = np.arange(batch)
    last = np.maximum(done - 1, 0)
    for a in (us, ls, vs):  # the last command held at the final sample
        a[rows, done] = a[rows, last]
    return Recorded(qs, thetas, us, ls, vs, status, done)


def batch_signals(
    q0: Array, theta0: Array, dest: Array, steps: int, params: Params,
    controller: Controller, names: Iterable[str] | None = None,
) -> tuple[Signals, np.ndarray]:  # fmt: skip
    """The signals of a recorded batch (:func:`record_batch`) and which runs went non-finite."""
    run = record_batch(q0, theta0, dest, steps, params, controller)
    signals = signals_from_states(run.q, run.theta, run.u, run.l, run.v, params,
                                  run.steps_done + 1, None, names)  # fmt: skip
    return signals, run.status == STATUS_NONFINITE


def scenario_signals(
    scenario: Scenario, controller: Controller, names: Iterable[str] | None = None
) -> tuple[Signals, bool]:
    """One scenario's signals on the generic engine (any controller, any world), and whether
    the run went non-finite."""
    trace = simulate(scenario, controller)
    return signals_from_trace(trace, names), trace.status == "nonfinite"
