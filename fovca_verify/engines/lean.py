"""The lean engine: the property margins of one encounter for any controller, with no trace.

It steps the encounter exactly as :func:`~fovca_verify.engines.reference.simulate` does — forward
Euler on eq. (1), ``q += dt (v cos th, v sin th, l)``, ``th = wrap(th + dt u)``, a stop at the
first sample with touching spheres (``contact``) or at a non-finite command (``nonfinite``),
every call through the checked adapter — but folds the five margins of
:mod:`fovca_verify.engines.properties` as it goes instead of keeping states, commands and the
paper's
sensing weights for every step. A search needs the margins only; the full
:class:`~fovca_verify.engines.reference.Trace` stays for replay, reports and plots.

Encounters run in lockstep (:func:`lockstep_margins`, what a search's batch of points runs
as): per step one copy of the state of the runs still going, one controller call per run on
its rows of that copy, all answers checked together by the adapter, and one compiled call
that folds and advances every run, so the Python and numba overheads of a step are shared by
the batch. :func:`lean_margins` is a batch of one.

Per step it computes only what the margins need, in one compiled call: the closest approach
of each pair inside the step (separation), the faithful bearings of eq. (3) of a pair
(blind-approach, Prop. 1), the slack of eqs. (2) and (12) (input-bounds), and the physical
weight ``beta_a beta_d`` of eqs. (7)–(8) only where ``beta_d = 1`` could make it 1
(turn-bound, eq. 21); in the ideal world perception is exact, so sensed-blind-approach folds
the blind-approach range rates. The arithmetic follows :mod:`fovca_verify.engines.properties`
operation by
operation, so margins, times and pairs agree with ``trace_margins(simulate(...))`` (a
differential test holds them together).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import InputError
from ..model.geometry import HALF_PI, Array
from ..model.law import Controller
from ..model.scenarios import Scenario
from .adapter import ControllerError, LockstepCall, NonFiniteCommandError
from .kernel_steps import KERNEL_PROPERTIES, segment_gap
from .kernel_steps import wrap_angle as wrap_scalar
from .properties import PROPERTIES, Margin

__all__ = ["LeanRun", "lean_margins", "lockstep_margins"]

OK, CONTACT = 0, 1
# Layout of the one work buffer the compiled step reads and writes (one argument is cheaper
# to hand to numba than a dozen): constants, then margins, times, pairs, then the state
# (q, theta) and the scratch of a step.
_K, _DT, _TWO_R, _ALPHA, _RS, _RA, _VM, _VP, _CLIMB, _TWO_PI_VMAX, _WIDTH = range(11)
_MARGINS = 11
_TIMES = _MARGINS + 5
_WHERE = _TIMES + 5
_STATE = _WHERE + 10
_SEP, _BLIND, _INPUT, _TURN, _SENSED = range(5)


@njit(cache=True, error_model="numpy", inline="always")
def _worse(
    s: Array, prop: int, value: float, t: float, i: int, j: int
) -> None:  # pragma: no cover - compiled
    if value < s[_MARGINS + prop]:
        s[_MARGINS + prop] = value
        s[_TIMES + prop] = t
        s[_WHERE + 2 * prop] = i
        s[_WHERE + 2 * prop + 1] = j


@njit(cache=True, error_model="numpy", inline="always")
def _barrier(a: float) -> float:  # pragma: no cover - compiled
    # geometry.barrier, same operations
    if a < 0.0:
        return 0.0
    if a < 1.0:
        return a * a * (3.0 - 2.0 * a)
    return 1.0


@njit(cache=True, error_model="numpy", inline="always")
def _bearing(
    c: float, s: float, dx: float, dy: float, dz: float
) -> float:  # pragma: no cover - compiled
    # geometry.angle_between([c, s, 0], d): atan2(|h x d|, h . d), np.cross's operation order
    cx = s * dz - 0.0 * dy
    cy = 0.0 * dx - c * dz
    cz = c * dy - s * dx
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz), c * dx + s * dy + 0.0 * dz)


@njit(cache=True, error_model="numpy")
def _start(s: Array, n: int) -> None:  # pragma: no cover - compiled
    """Fold the separation margin of the initial state (time 0)."""
    q = s[_STATE : _STATE + 3 * n]
    for i in range(n):
        for j in range(i + 1, n):
            dx = q[3 * j] - q[3 * i]
            dy = q[3 * j + 1] - q[3 * i + 1]
            dz = q[3 * j + 2] - q[3 * i + 2]
            _worse(s, _SEP, math.sqrt(dx * dx + dy * dy + dz * dz) - s[_TWO_R], 0.0, i, j)


@njit(cache=True, error_model="numpy", inline="always")
def _fold_monitored(
    s: Array, t: float, q: Array, theta: Array, cos_th: Array, sin_th: Array,
    u: Array, l: Array, v: Array,
) -> None:  # fmt: skip  # pragma: no cover - compiled
    """Fold input-bounds, turn-bound and (sensed-)blind-approach at the state and commands."""
    n = u.shape[0]
    two_r, alpha = s[_TWO_R], s[_ALPHA]
    for i in range(n):  # input-bounds (eqs. 2, 12), in properties' order of the four slacks
        low = min(
            min(min(v[i] - s[_VM], s[_VP] - v[i]), v[i] * s[_CLIMB] - abs(l[i])),
            math.pi - abs(theta[i]),
        )
        _worse(s, _INPUT, low, t, i, i)
    for i in range(n):  # turn-bound (eq. 21): only where beta_a beta_d == 1 (eqs. 7-8)
        for j in range(n):
            if j == i:
                continue
            dx = q[3 * j] - q[3 * i]
            dy = q[3 * j + 1] - q[3 * i + 1]
            dz = q[3 * j + 2] - q[3 * i + 2]
            gap = math.sqrt(dx * dx + dy * dy + dz * dz) - two_r
            if _barrier((s[_RS] - gap) / (s[_RS] - s[_RA])) != 1.0:
                continue
            lam = _bearing(cos_th[i], sin_th[i], dx, dy, dz)
            wide = s[_WIDTH] > 0.0  # eq. 8's ramp, or a step when alpha_s <= pi/2
            if (wide and _barrier((alpha - lam) / s[_WIDTH]) == 1.0) or (not wide and lam < alpha):
                _worse(s, _TURN, -u[i] * gap / s[_TWO_PI_VMAX] - 1.0, t, i, j)
    for i in range(n):  # blind-approach (Prop. 1): neither sees the other, faithful eq. (3)
        for j in range(i + 1, n):
            dx = q[3 * j] - q[3 * i]
            dy = q[3 * j + 1] - q[3 * i + 1]
            dz = q[3 * j + 2] - q[3 * i + 2]
            if _bearing(cos_th[i], sin_th[i], dx, dy, dz) <= alpha:
                continue
            if _bearing(cos_th[j], sin_th[j], -dx, -dy, -dz) <= alpha:
                continue
            rx, ry, rz = -dx, -dy, -dz  # q_i - q_j
            norm = math.sqrt(rx * rx + ry * ry + rz * rz)
            rate = (
                (rx / norm) * (v[i] * cos_th[i] - v[j] * cos_th[j])
                + (ry / norm) * (v[i] * sin_th[i] - v[j] * sin_th[j])
                + (rz / norm) * (l[i] - l[j])
            )
            _worse(s, _BLIND, rate, t, i, j)
            _worse(s, _SENSED, rate, t, i, j)  # the ideal world: perceived as it is


@njit(cache=True, error_model="numpy")
def _step(
    s: Array, u: Array, l: Array, v: Array, monitor: bool
) -> int:  # pragma: no cover - compiled
    """Fold the margins of the current state and its commands (separation only unless
    ``monitor``), advance one Euler step.

    Returns ``CONTACT`` when the new sample has touching spheres, else ``OK``.
    """
    n = u.shape[0]
    k = s[_K]
    t = k * s[_DT]
    dt, two_r = s[_DT], s[_TWO_R]
    q = s[_STATE : _STATE + 3 * n]
    theta = s[_STATE + 3 * n : _STATE + 4 * n]
    # scratch after the state (no allocation per step): cos, sin, the step's start positions
    cos_th = s[_STATE + 4 * n : _STATE + 5 * n]
    sin_th = s[_STATE + 5 * n : _STATE + 6 * n]
    start = s[_STATE + 6 * n : _STATE + 9 * n]
    for i in range(n):
        cos_th[i] = math.cos(theta[i])
        sin_th[i] = math.sin(theta[i])
    if monitor:
        _fold_monitored(s, t, q, theta, cos_th, sin_th, u, l, v)
    for i in range(n):  # forward Euler on eq. (1)
        start[3 * i] = q[3 * i]
        start[3 * i + 1] = q[3 * i + 1]
        start[3 * i + 2] = q[3 * i + 2]
        q[3 * i] = q[3 * i] + dt * (v[i] * cos_th[i])
        q[3 * i + 1] = q[3 * i + 1] + dt * (v[i] * sin_th[i])
        q[3 * i + 2] = q[3 * i + 2] + dt * l[i]
        theta[i] = wrap_scalar(theta[i] + dt * u[i])
    code = OK
    for i in range(n):  # closest approach inside the step (simulate.closest_approach)
        for j in range(i + 1, n):
            g, frac, end = segment_gap(
                start[3 * j] - start[3 * i], start[3 * j + 1] - start[3 * i + 1],
                start[3 * j + 2] - start[3 * i + 2],
                q[3 * j] - q[3 * i], q[3 * j + 1] - q[3 * i + 1], q[3 * j + 2] - q[3 * i + 2],
                two_r,
            )  # fmt: skip
            _worse(s, _SEP, g, (k + frac) * dt, i, j)
            if end <= 0.0:
                code = CONTACT
    s[_K] = k + 1
    return code


@njit(cache=True, error_model="numpy")
def _advance(
    buffers: Array, go: np.ndarray, commands: Array, codes: np.ndarray, monitor: bool
) -> int:  # pragma: no cover - compiled
    """:func:`_step` for each run ``go[a]`` (skipped where -1) with its ``commands[a]`` (u, l, v):
    one compiled call per step for the whole lockstep batch. Writes each run's code into
    ``codes`` and returns how many touched (an int: cheaper to test than the codes)."""
    contacts = 0
    for a in range(go.shape[0]):
        codes[a] = OK
        if go[a] >= 0:
            u, l, v = commands[a, 0], commands[a, 1], commands[a, 2]
            codes[a] = _step(buffers[go[a]], u, l, v, monitor)
            contacts += codes[a] == CONTACT
    return contacts


@dataclass(frozen=True)
class LeanRun:
    """What the lean engine returns for one encounter: margins, status, steps, fault."""

    margins: dict[str, Margin]
    status: str
    steps_done: int
    fault: str | None = None


def _buffer(scenario: Scenario) -> Array:
    p, n = scenario.params, scenario.n_aircraft
    s = np.zeros(_STATE + 9 * n)  # the state (4n), then the step's scratch (5n)
    s[_DT], s[_TWO_R], s[_ALPHA], s[_RS], s[_RA] = p.dt, 2.0 * p.r, p.alpha_s, p.R_s, p.R_a
    s[_VM], s[_VP], s[_CLIMB] = p.v_minus, p.v_plus, p.climb_sine
    s[_TWO_PI_VMAX], s[_WIDTH] = 2.0 * math.pi * p.v_max, p.alpha_s - HALF_PI
    s[_MARGINS : _MARGINS + 5] = np.inf
    s[_STATE : _STATE + 3 * n] = scenario.q0.ravel()
    s[_STATE + 3 * n : _STATE + 4 * n] = scenario.theta0
    return s


def _margins(
    s: Array, status: str, steps: int, scenario: Scenario, monitor: bool
) -> dict[str, Margin]:
    out = {}
    for k, name in enumerate(KERNEL_PROPERTIES if monitor else KERNEL_PROPERTIES[:1]):
        tolerance = PROPERTIES[name].tolerance
        value = float(s[_MARGINS + k])
        if status == "nonfinite":  # as properties.trace_margin: undefined past a NaN
            out[name] = Margin(name, math.nan, steps * scenario.params.dt, None, tolerance)
        elif value == math.inf:
            out[name] = Margin(name, math.inf, tolerance=tolerance)
        else:
            where = (int(s[_WHERE + 2 * k]), int(s[_WHERE + 2 * k + 1]))
            out[name] = Margin(name, value, float(s[_TIMES + k]), where, tolerance)
    return out


def lean_margins(scenario: Scenario, controller: Controller) -> LeanRun:
    """Run ``scenario`` with any controller and fold every property's margin, no trace.

    Parameters
    ----------
    scenario : Scenario
        The encounter (its ``steps`` and ``params.dt`` set the horizon).
    controller : Controller
        Any callable ``controller(q, theta, dest, params)``, called through the checked
        adapter (:class:`~fovca_verify.engines.adapter.LockstepCall`).

    Returns
    -------
    LeanRun
        The margins (as ``trace_margins(simulate(scenario, controller))``), the status
        ``ok``, ``contact`` or ``nonfinite``, the steps run and the adapter's message of a
        ``nonfinite`` run.

    Raises
    ------
    ControllerError
        The controller raised or answered the wrong shapes (with the state).
    """
    return lockstep_margins([scenario], controller)[0]


def lockstep_margins(
    scenarios: Sequence[Scenario], controller: Controller, monitor: bool = True
) -> list[LeanRun]:
    """:func:`lean_margins` of each scenario, the encounters stepped together (in lockstep).

    Per step: one copy of the state of the runs still going, the controller called on each
    run's rows of it, all answers checked at once by the adapter
    (:class:`~fovca_verify.engines.adapter.LockstepCall`), and one compiled call that folds the
    margins and advances every run. A run leaves the batch at its horizon, a contact or a
    non-finite command. Each result equals ``lean_margins`` of that scenario alone, bit for
    bit: the runs share nothing but the controller (one that keeps state between calls sees
    the runs' calls interleaved, step by step).

    Parameters
    ----------
    scenarios : sequence of Scenario
        The encounters, all of one fleet size ``N`` (horizons and parameters may differ).
    controller : Controller
        Any callable ``controller(q, theta, dest, params)``.
    monitor : bool
        Fold all five margins; False folds separation only (its margins have that one
        property: a search of separation needs no more, as the kernel's ``monitor``).

    Returns
    -------
    list of LeanRun
        One per scenario, in order.

    Raises
    ------
    ControllerError
        As :func:`lean_margins` run on the scenarios one after another would: the fault of
        the first scenario (in order) whose controller raised or answered the wrong shapes.
    ValueError
        The scenarios have different fleet sizes, or one is in a non-ideal world (the lean
        engine models the paper's ideal world only: those run on the reference engine).
    """
    sizes = {s.n_aircraft for s in scenarios}
    if len(sizes) > 1:
        raise InputError(f"scenarios: fleet sizes {sorted(sizes)}, expected one size per batch")
    if not all(s.world.is_ideal for s in scenarios):
        raise InputError("scenarios: the lean engine runs the ideal world only (world knobs set)")
    if not scenarios:
        return []
    n = sizes.pop()
    buffers = np.stack([_buffer(s) for s in scenarios])
    for s in buffers:
        _start(s, n)
    horizon = np.array([s.steps for s in scenarios])
    call = LockstepCall(controller, [s.dest for s in scenarios], [s.params for s in scenarios])
    status = ["ok"] * len(scenarios)
    faults: list[str | None] = [None] * len(scenarios)
    error: ControllerError | None = None
    rows = np.flatnonzero(horizon > 0)
    done, last = 0, int(horizon[rows].min()) if rows.size else 0
    states, codes = buffers[:, _STATE : _STATE + 4 * n], np.empty(len(rows), dtype=np.int64)
    while rows.size:
        # fresh each step: the controller may keep or change what it gets
        state = states.copy() if len(rows) == len(buffers) else states[rows]  # both copy
        commands, stops = call(rows, state[:, : 3 * n].reshape(-1, n, 3), state[:, 3 * n :])
        go = rows
        if stops:
            go = rows.copy()
            for a, exc in stops:
                if not isinstance(exc, NonFiniteCommandError):  # the runs after it never ran
                    error, go[a:] = exc, -1
                    break
                status[rows[a]], faults[rows[a]], go[a] = "nonfinite", str(exc), -1
        contacts = _advance(buffers, go, commands, codes, monitor)
        done += 1
        if stops or contacts or done == last:
            for k in go[codes == CONTACT]:
                status[k] = "contact"
            rows = go[(go >= 0) & (codes != CONTACT) & (horizon[go] > done)]
            last = int(horizon[rows].min()) if rows.size else 0
            codes = np.empty(len(rows), dtype=np.int64)
    if error is not None:
        raise error
    steps = buffers[:, _K].astype(int)
    return [
        LeanRun(_margins(s, st, int(k), sc, monitor), st, int(k), fault)
        for s, st, k, sc, fault in zip(buffers, status, steps, scenarios, faults, strict=True)
    ]
