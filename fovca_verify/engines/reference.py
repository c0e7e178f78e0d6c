"""Rollouts: the generic engine (any controller -> full :class:`Trace`) and batch dispatch.

Integration is forward Euler at the scenario's ``dt`` (Sec. VI simulated with 0.05 s), on
eq. (1) with the commands of the current state:
``q += dt (v cos th, v sin th, l)``, ``th += dt u``, then ``th`` is wrapped to ``(-pi, pi]``.
Within a step every aircraft moves on a straight segment, so the closest approach of a pair
inside a step is exact for the integrated trajectory (:func:`closest_approach`).

A run stops early when a sampled state has touching collision spheres (``status="contact"``;
the law is singular there). Every controller call goes through the checked adapter
(:mod:`fovca_verify.engines.adapter`): a controller that raises or returns the wrong shapes is at
fault (:class:`ControllerError`, with the state that caused it); a NaN/inf command stops the
run with ``status="nonfinite"`` and the adapter's message in ``Trace.fault``, as the compiled
kernel does for the built-in laws — a numerical fault, never a pass.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.batched_law import is_batched
from ..model.disturbance import DisturbancePoints
from ..model.geometry import (
    Array,
    angle_between,
    angle_weight,
    heading_vectors,
    range_weight,
    velocities,
    wrap_angle,
)  # fmt: skip
from ..model.law import Commands, Controller, PaperLaw
from ..model.params import Params
from ..model.scenarios import Scenario
from ..model.world import IDEAL, World
from .adapter import (
    ControllerError,
    NonFiniteCommandError,
    checked_commands,
    controller_name,
)
from .batched import simulate_batched
from .compiled import runs_on_kernel
from .kernel import STATUS_NAMES, BatchResult, simulate_batch
from .perception import actuate, perceived_blind, world_commands

__all__ = [
    "ControllerError", "RunSummary", "Trace", "batch_run", "batch_summaries", "build_trace",
    "closest_approach", "controller_name", "runs_batched", "simulate", "summarize_scenarios",
]  # fmt: skip


@dataclass(frozen=True)
class RunSummary:
    """What one run came to: the closest approach, the turn-rate effort and the status."""

    min_gap: float
    """Minimum of ``||q_i - q_j|| - 2r`` (negative: the collision spheres overlapped)."""
    min_separation: float
    """Minimum centre-to-centre distance ``||q_i - q_j||`` (collision below ``2r``)."""
    min_separation_time: float
    pair: tuple[int, int]
    rms_turn_rate: float
    status: str
    steps_done: int

    def to_dict(self) -> dict[str, Any]:
        return {
            "min_separation": self.min_separation,
            "min_gap": self.min_gap,
            "min_separation_time": self.min_separation_time,
            "pair": list(self.pair),
            "rms_turn_rate": self.rms_turn_rate,
            "status": self.status,
            "steps_done": self.steps_done,
        }


def closest_approach(q: Array) -> tuple[Array, Array]:
    r"""Closest centre distance of each pair along each step's segment.

    .. math::

        s^* = \operatorname{clip}\left(-\frac{p_0 \cdot e}{e \cdot e}, 0, 1\right), \quad
        e = p_1 - p_0, \qquad D = \lVert p_0 + s^* e \rVert

    ``q`` has shape ``(T+1, N, 3)``. Returns ``(distance, fraction)`` of shape ``(T, P)`` for
    the ``P = N(N-1)/2`` pairs ``i < j`` in ``np.triu_indices`` order; ``fraction`` in
    ``[0, 1]`` places the minimum inside the step. The relative motion within a step is linear,
    so the minimum of ``|p0 + s (p1 - p0)|`` over ``s in [0, 1]`` is exact.

    Examples
    --------
    Two aircraft passing 2 apart: the ends of the step are 2.83 apart, the middle 2.

    >>> q = np.array([[[0.0, 0.0, 0.0], [-2.0, 2.0, 0.0]], [[0.0, 0.0, 0.0], [2.0, 2.0, 0.0]]])
    >>> distance, fraction = closest_approach(q)
    >>> distance.tolist(), fraction.tolist()
    ([[2.0]], [[0.5]])
    """
    i, j = np.triu_indices(q.shape[1], k=1)
    rel = q[:, j, :] - q[:, i, :]  # (T+1, P, 3)
    start, step = rel[:-1], rel[1:] - rel[:-1]
    length2 = np.sum(step * step, axis=-1)
    along = -np.sum(start * step, axis=-1)
    safe = np.where(length2 > 0.0, length2, 1.0)
    fraction = np.where(length2 > 0.0, np.clip(along / safe, 0.0, 1.0), 0.0)
    nearest = start + fraction[..., None] * step
    return np.linalg.norm(nearest, axis=-1), fraction


@dataclass(frozen=True)
class Trace:
    """A full rollout: states at ``T+1`` times, commands and sensing at the ``T`` steps.

    ``weights[k, i, j]`` is ``beta_a * beta_d`` (eqs. 7–8) and ``bearings[k, i, j]`` the
    faithful ``lambda_ij`` (eq. 3, angle to j from i's heading), both from the physical sensor
    model, whatever the controller does with them.
    """

    times: Array
    q: Array
    theta: Array
    u: Array
    l: Array
    v: Array
    weights: Array
    bearings: Array
    params: Params
    status: str
    controller: str
    fault: str | None = None
    """Why a ``nonfinite`` run stopped (the adapter's message), else None."""
    wind: Array | None = None
    """Each aircraft's wind, added to its velocity in eq. (1): ``(N, 3)`` when constant,
    ``(T, N, 3)`` per step under an adversarial wind signal; None: no wind."""
    sensed_blind: Array | None = None
    """``[k, i, j]``: observer ``i`` perceived ``j`` outside its field of view at step ``k``
    (:func:`~fovca_verify.engines.perception.perceived_blind`), ``(T, N, N)``, in a world with a
    sensing knob on; None: perception is exact (the faithful bearings decide)."""

    @property
    def steps_done(self) -> int:
        return int(self.u.shape[0])

    def pair_gaps(self) -> tuple[Array, Array]:
        """Per-step closest gap ``distance - 2r`` and its time, shape ``(T, P)`` each."""
        distance, fraction = closest_approach(self.q)
        times = (np.arange(distance.shape[0])[:, None] + fraction) * self.params.dt
        return distance - 2.0 * self.params.r, times

    def summary(self) -> RunSummary:
        i, j = np.triu_indices(self.q.shape[1], k=1)
        start = np.linalg.norm(self.q[0, j] - self.q[0, i], axis=-1) - 2.0 * self.params.r
        best_pair = int(np.argmin(start))
        best, best_time = float(start[best_pair]), 0.0
        if self.steps_done:
            gaps, times = self.pair_gaps()
            k, pair = np.unravel_index(np.argmin(gaps), gaps.shape)
            if gaps[k, pair] < best:
                best, best_time, best_pair = float(gaps[k, pair]), float(times[k, pair]), int(pair)
        rms = float(np.sqrt(np.mean(self.u**2))) if self.steps_done else 0.0
        return RunSummary(
            min_gap=best,
            min_separation=best + 2.0 * self.params.r,
            min_separation_time=best_time,
            pair=(int(i[best_pair]), int(j[best_pair])),
            rms_turn_rate=rms,
            status=self.status,
            steps_done=self.steps_done,
        )


def _sensing(q: Array, theta: Array, params: Params) -> tuple[Array, Array]:
    """Physical weights ``beta_a beta_d`` (eqs. 7–8) and faithful bearings (eq. 3) of many
    states at once: ``q`` (M, N, 3), ``theta`` (M, N) -> two (M, N, N) arrays."""
    offsets = q[:, None, :, :] - q[:, :, None, :]  # [m, i, j] = q_j - q_i
    gap = np.linalg.norm(offsets, axis=-1) - 2.0 * params.r
    lam = angle_between(heading_vectors(theta)[:, :, None, :], offsets)
    weights = angle_weight(lam, params) * range_weight(gap, params)
    diagonal = np.arange(q.shape[1])
    lam[:, diagonal, diagonal] = 0.0
    weights[:, diagonal, diagonal] = 0.0
    return weights, lam


def build_trace(
    q: Array,
    theta: Array,
    commands: Sequence[Any],
    params: Params,
    status: str,
    controller: str,
    fault: str | None = None,
    repeat: int = 1,
    wind: Array | None = None,
    sensed_blind: Array | None = None,
) -> Trace:
    """The :class:`Trace` of sampled states and the commands that drove them.

    The one trace builder: the engine's Euler run (:func:`simulate`) and triage's sampled-data
    and continuous tiers all end here, so their sensing and command arrays agree by
    construction.

    Parameters
    ----------
    q, theta : Array
        States at ``T+1`` times spaced ``params.dt``: shapes ``(T+1, N, 3)`` and ``(T+1, N)``.
    commands : sequence of Commands
        ``(u, l, v)`` per command; each applies to ``repeat`` consecutive samples (a command
        held over ``repeat`` sub-samples), cut to ``T``.
    params : Params
        Parameters, with ``dt`` the sample spacing.
    status, controller, fault : str
        As in :class:`Trace`.
    repeat : int, optional
        Samples per command (default 1).
    wind : Array, optional
        Each aircraft's wind, ``(N, 3)`` or ``(T, N, 3)`` (:mod:`fovca_verify.model.world`); None:
        no wind.
    sensed_blind : Array, optional
        What each observer perceived outside its field of view, ``(C, N, N)`` per command
        (held over ``repeat`` samples like the commands); None: exact perception.
    """
    n, steps = q.shape[1], q.shape[0] - 1
    held = [np.repeat(np.array([c[k] for c in commands]).reshape(-1, n), repeat, axis=0)[:steps]
            for k in range(3)]  # fmt: skip
    weights, lam = _sensing(q[:steps], theta[:steps], params)
    if sensed_blind is not None:
        sensed_blind = np.repeat(np.asarray(sensed_blind, dtype=bool).reshape(-1, n, n), repeat,
                                 axis=0)[:steps]  # fmt: skip
    return Trace(
        times=np.arange(steps + 1, dtype=np.float64) * params.dt, q=q, theta=theta,
        u=held[0], l=held[1], v=held[2], weights=weights, bearings=lam, params=params,
        status=status, controller=controller, fault=fault, wind=wind, sensed_blind=sensed_blind,
    )  # fmt: skip


def simulate(scenario: Scenario, controller: Controller = PaperLaw()) -> Trace:
    r"""Roll out ``scenario`` with any controller on the generic engine (forward Euler).

    Eq. (1) stepped by ``dt`` with the commands held over the step:

    .. math::

        q_i^{k+1} = q_i^k + \Delta t\, (v_i \cos\theta_i^k,\; v_i \sin\theta_i^k,\; l_i),
        \qquad \theta_i^{k+1} = \operatorname{wrap}\big(\theta_i^k + \Delta t\, u_i\big)

    In a non-ideal :attr:`Scenario.world` the commands come from
    :func:`~fovca_verify.engines.perception.world_commands` (perception, mixed fleets), the turn
    rate
    is actuated (:func:`~fovca_verify.engines.perception.actuate`) and the wind is added to eq. (1);
    the ideal world takes the original path, unchanged.
    """
    params, dt, n, world = scenario.params, scenario.params.dt, scenario.n_aircraft, scenario.world
    q = scenario.q0.astype(np.float64).copy()
    theta = scenario.theta0.astype(np.float64).copy()
    qs, thetas, commands = [q.copy()], [theta.copy()], []
    status, fault = "ok", None
    i, j = np.triu_indices(n, k=1)
    ideal, delay = world.is_ideal, world.delay_steps(dt)
    wind = world.wind_matrix(n) if world.has_wind else None
    gusts = []  # the wind of each step, under an adversarial wind signal
    sensed = []  # what each observer perceived outside its field of view, per step
    u_applied = np.zeros(n)
    for k in range(scenario.steps):
        try:
            if ideal:
                cmd = checked_commands(controller, q, theta, scenario.dest, params)
            else:
                past = max(k - delay, 0)
                cmd = world_commands(controller, q, theta, qs[past], thetas[past],
                                     scenario.dest, params, world, k)  # fmt: skip
                u_applied = actuate(cmd.u, u_applied, world, dt)
                cmd = Commands(u_applied, cmd.l, cmd.v)
                if world.perceives:
                    sensed.append(perceived_blind(q, theta, qs[past], params, world, k))
        except NonFiniteCommandError as exc:
            status, fault = "nonfinite", str(exc)
            break
        if world.wind_points:
            wind = world.wind_at(k * dt, n)
            gusts.append(wind)
        if wind is None:
            q = q + dt * velocities(theta, cmd.v, cmd.l)
        else:
            q = q + dt * (velocities(theta, cmd.v, cmd.l) + wind)
        theta = wrap_angle(theta + dt * cmd.u)
        qs.append(q.copy())
        thetas.append(theta.copy())
        commands.append(cmd)
        if np.any(np.linalg.norm(q[j] - q[i], axis=-1) - 2.0 * params.r <= 0.0):
            status = "contact"
            break
    name = controller_name(controller)
    if gusts:
        wind = np.array(gusts[: len(commands)]).reshape(len(commands), n, 3)
    blind = np.array(sensed[: len(commands)]).reshape(len(commands), n, n) if sensed else None
    if world.perceives and not commands:
        blind = np.zeros((0, n, n), dtype=bool)
    return build_trace(np.array(qs), np.array(thetas), commands, params, status, name, fault,
                       wind=wind, sensed_blind=blind)  # fmt: skip


def batch_summaries(result: BatchResult, params: Sequence[Params]) -> list[RunSummary]:
    """:class:`RunSummary` per run of a kernel batch."""
    return [
        RunSummary(
            min_gap=float(result.min_gap[b]),
            min_separation=float(result.min_gap[b] + 2.0 * params[b].r),
            min_separation_time=float(result.min_time[b]),
            pair=(int(result.pair[b, 0]), int(result.pair[b, 1])),
            rms_turn_rate=float(result.rms_u[b]),
            status=STATUS_NAMES[int(result.status[b])],
            steps_done=int(result.steps_done[b]),
        )
        for b in range(len(params))
    ]


def runs_batched(controller: Controller, world: World = IDEAL) -> bool:
    """Whether ``controller`` runs a batch at once in ``world`` (a built-in or ``@compiled``
    law on the kernel, or ``@batched`` in the ideal world: the batched engine models none)."""
    return runs_on_kernel(controller) or (is_batched(controller) and world.is_ideal)


def batch_run(
    q0: Array,
    theta0: Array,
    dest: Array,
    steps: int,
    params: Params | Sequence[Params],
    controller: Controller,
    monitor: bool = True,
    world: World = IDEAL,
    signals: DisturbancePoints = (None, None, None),
) -> BatchResult:
    """A batch of encounters on the engine of its controller kind (see :func:`runs_batched`).

    Built-in and ``@compiled`` laws run on the kernel, ``@batched`` controllers on the batched
    engine; both return a :class:`~fovca_verify.engines.kernel.BatchResult`. Arguments as
    :func:`~fovca_verify.engines.kernel.simulate_batch`; a non-ideal ``world`` (or per-run
    ``signals``)
    runs on the kernel only.
    """
    if runs_on_kernel(controller):
        return simulate_batch(q0, theta0, dest, steps, params, controller, monitor, world,
                              signals)  # fmt: skip
    if is_batched(controller) and world.is_ideal:
        return simulate_batched(q0, theta0, dest, steps, params, controller, monitor)
    raise TypeError(f"controller {controller_name(controller)} does not run in batches")


def summarize_scenarios(
    scenarios: Sequence[Scenario], controller: Controller = PaperLaw()
) -> list[RunSummary]:
    """Summaries of many scenarios: batched for built-in and ``@compiled`` laws and
    ``@batched`` controllers (:func:`batch_run`), else on the generic engine.

    The batched path groups scenarios that share their aircraft count, step count and world;
    a world the batched engine does not model runs on the generic engine.
    """
    out: list[RunSummary | None] = [None] * len(scenarios)
    groups: dict[tuple[int, int, World], list[int]] = {}
    for index, s in enumerate(scenarios):
        if runs_batched(controller, s.world):
            groups.setdefault((s.n_aircraft, s.steps, s.world), []).append(index)
        else:
            out[index] = simulate(s, controller).summary()
    for (_, steps, world), members in groups.items():
        chosen = [scenarios[m] for m in members]
        result = batch_run(
            np.array([s.q0 for s in chosen]),
            np.array([s.theta0 for s in chosen]),
            np.array([s.dest for s in chosen]),
            steps,
            [s.params for s in chosen],
            controller,
            world=world,
        )
        for m, summary in zip(
            members, batch_summaries(result, [s.params for s in chosen]), strict=True
        ):
            out[m] = summary
    return [s for s in out if s is not None]
