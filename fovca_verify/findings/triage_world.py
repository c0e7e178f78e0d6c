"""Triage's sampled-data and continuous tiers in a non-ideal world
(:mod:`fovca_verify.model.world`).

* **sampled data** — the digital controller at ``1/dt`` Hz is exactly what the world's sampled
  knobs describe: at each ``k dt`` the commands come from
  :func:`~fovca_verify.engines.perception.world_commands` (latency in steps, noise and ``p_miss``
  keyed
  by ``k``, mixed fleets) as in the reference (:func:`fovca_verify.engines.reference.simulate`),
  the turn
  rate is saturated at ``u_max``, and the plant of eq. (1) is integrated with the commands held.
  With no lag and no wind signal that is the exact arc (:func:`held_step`) plus the
  constant wind times ``tau``; with a first-order lag (continuous: ``u(t) = u_sat + (u_a -
  u_sat) exp(-t/lag)``, the heading in closed form) or a wind signal ``w(t)`` (continuous in
  ``t``: :func:`~fovca_verify.model.disturbance.signal_at`), the positions are integrated by
  Simpson's rule on each of the :data:`~.triage.SUBSTEPS` sub-intervals (RK4 on a right-hand
  side that depends on ``t`` only).
* **continuous time** — RK45 on eq. (1) with the knobs that exist in continuous time:
  ``u_max``, the actuator lag (``u_applied`` joins the ODE state: ``u_a' = (u_sat - u_a) /
  lag``), constant wind and wind signals, modes, and ``detection_range`` (a range test at ``t``).
  Knobs defined only at sample instants (:func:`sample_only_knobs`) leave the tier
  ``inconclusive`` with the reason naming them.
"""

from __future__ import annotations

import math

import numpy as np

from .. import interrupts as signals
from ..engines.adapter import NonFiniteCommandError, controller_name
from ..engines.perception import perceived_blind, world_commands
from ..engines.reference import Trace, build_trace
from ..model.geometry import Array, wrap_angle
from ..model.law import Commands, Controller
from ..model.scenarios import Scenario
from ..model.world import World

__all__ = [
    "SAMPLED_METHOD_QUADRATURE",
    "SAMPLED_METHOD_SMOOTH",
    "WorldODE",
    "held_step",
    "kept_until_contact",
    "lagged_step",
    "sample_only_knobs",
    "world_sampled_trace",
]

SAMPLED_METHOD_SMOOTH = "commands held for dt, eq. (1) solved exactly (arcs + wind tau)"
SAMPLED_METHOD_QUADRATURE = (
    "commands held for dt, heading in closed form (lag exp(-t/lag)), positions by Simpson's rule "
    "(RK4 in t) on dt/{substeps} sub-intervals: error h^5/2880 max|f''''| per sub-interval "
    "(h = dt/{substeps}) where the integrand is smooth, O(h^2) at a wind signal's kink "
    "(linear) or O(h) at its jump (constant)"
)


def held_step(q: Array, theta: Array, u: Array, l: Array, v: Array, tau: Array) -> Array:
    """Exact solution of eq. (1) with ``u, l, v`` held, at times ``tau`` after the start.

    .. math:: \\theta(\\tau) = \\theta + u\\tau,\\quad
              x(\\tau) = x + v\\tau\\cos(\\theta + u\\tau/2)\\,\\mathrm{sinc}(u\\tau/2),

    likewise ``y`` with ``sin``, and ``z(tau) = z + l tau`` (a circular arc of radius
    ``v/u`` and a linear climb; the sinc form holds at ``u = 0`` too). Returns the positions,
    shape ``(len(tau), N, 3)``; the headings are ``theta + u tau``.
    """
    t = tau[:, None]
    half = u * t / 2.0
    chord = v * t * np.sinc(half / math.pi)  # np.sinc(x) = sin(pi x) / (pi x)
    mid = theta + half
    step = np.stack([chord * np.cos(mid), chord * np.sin(mid), l * t], axis=-1)
    return np.asarray(q[None] + step, dtype=np.float64)


def sample_only_knobs(world: World) -> list[str]:
    """Why the continuous tier cannot model ``world``: one reason per knob that exists only at
    sample instants (empty: the world is defined in continuous time)."""
    out = []
    if world.latency > 0.0:
        out.append("latency is defined in steps: no continuous-time model")
    for knob in ("bearing_noise", "range_noise", "p_miss"):
        if getattr(world, knob) > 0.0:
            out.append(f"{knob} is drawn per step k from (seed, k, i, j): no continuous-time model")
    for knob in ("bearing_points", "miss_points"):
        if getattr(world, knob):
            out.append(
                f"{knob} is read per step at k dt by the perception model: no continuous-time model"
            )
    return out


def _saturate(u: Array, world: World) -> Array:
    if math.isfinite(world.u_max):
        return np.minimum(np.maximum(u, -world.u_max), world.u_max)
    return u


def _wind(world: World, times: Array, n: int) -> Array:
    """Each aircraft's wind at each of ``times``: ``(len(times), N, 3)``."""
    if not world.wind_points:
        return np.broadcast_to(world.wind_matrix(n), (len(times), n, 3))
    return np.array([world.wind_at(float(t), n) for t in times])


def lagged_step(
    q: Array, theta: Array, u_sat: Array, u_a: Array, l: Array, v: Array, t0: float,
    dt: float, substeps: int, world: World,
) -> tuple[Array, Array, Array, Array]:  # fmt: skip
    """One held step under a continuous first-order lag and/or a wind signal.

    The applied turn rate relaxes to ``u_sat``: ``u(t) = u_sat + (u_a - u_sat) exp(-t/lag)``
    (``u_sat`` itself without lag), so the heading is ``theta + u_sat t + (u_a - u_sat) lag
    (1 - exp(-t/lag))``; the positions of eq. (1) plus ``w(t0 + t)`` by Simpson's rule on
    each sub-interval. Returns the positions ``(substeps, N, 3)``, headings and applied turn
    rates ``(substeps, N)`` at the sub-interval ends, and ``u`` at their starts.
    """
    n, lag = len(theta), world.actuator_lag
    s = np.arange(2 * substeps + 1, dtype=np.float64) * (dt / (2 * substeps))  # ends and mids
    t = s[:, None]
    if lag > 0.0:
        decay = np.exp(-t / lag)
        u_t = u_sat + (u_a - u_sat) * decay
        heading = theta + u_sat * t + (u_a - u_sat) * lag * (1.0 - decay)
    else:
        u_t = np.broadcast_to(u_sat, (len(s), n))
        heading = theta + u_sat * t
    rate = np.stack([v * np.cos(heading), v * np.sin(heading), np.broadcast_to(l, heading.shape)],
                    axis=-1) + _wind(world, t0 + s, n)  # fmt: skip
    h = dt / substeps
    pieces = h / 6.0 * (rate[0:-1:2] + 4.0 * rate[1::2] + rate[2::2])
    fine_q = q[None] + np.cumsum(pieces, axis=0)
    return fine_q, wrap_angle(heading[2::2]), u_t[2::2], u_t[0:-1:2]


def kept_until_contact(
    qs: list[Array], thetas: list[Array], fine_q: Array, fine_theta: Array,
    pairs: tuple[np.ndarray, np.ndarray], two_r: float,
) -> bool:  # fmt: skip
    """Append one held step's samples to ``qs`` and ``thetas``, up to the first sample with
    touching spheres (``pairs``: the pair indices ``i, j``); True when there is one."""
    i, j = pairs
    gaps = np.linalg.norm(fine_q[:, j] - fine_q[:, i], axis=-1) - two_r
    touching = np.flatnonzero(np.any(gaps <= 0.0, axis=-1))
    cut = int(touching[0]) + 1 if touching.size else len(fine_q)
    qs.append(fine_q[:cut])
    thetas.append(fine_theta[:cut])
    return bool(touching.size)


def world_sampled_trace(scenario: Scenario, controller: Controller, substeps: int) -> Trace:
    """The sampled-data closed loop in ``scenario.world`` (module doc); stops at contact (a
    sample with touching spheres) or at a non-finite command (``nonfinite``). The trace's
    ``params.dt`` is the sample spacing ``dt / substeps``; its wind is per sample."""
    p, n, world = scenario.params, scenario.n_aircraft, scenario.world
    dt, delay = p.dt, world.delay_steps(p.dt)
    smooth = world.actuator_lag == 0.0 and not world.wind_points
    q, theta = scenario.q0.astype(np.float64), scenario.theta0.astype(np.float64)
    tau = np.arange(1, substeps + 1, dtype=np.float64) * (dt / substeps)
    i, j = np.triu_indices(n, k=1)
    step_q, step_theta = [q], [theta]  # the states at k dt, which latency looks back on
    qs, thetas, rates, winds, sensed = [q[None]], [theta[None]], [], [], []
    commands: list[Commands] = []
    u_a = np.zeros(n)
    status, fault = "ok", None
    for k in range(scenario.steps):
        signals.check()
        past = max(k - delay, 0)
        try:
            cmd = world_commands(controller, q, theta, step_q[past], step_theta[past],
                                 scenario.dest, p, world, k)  # fmt: skip
        except NonFiniteCommandError as exc:
            status, fault = "nonfinite", str(exc)
            break
        u_sat = _saturate(cmd.u, world)
        if smooth:
            fine_q = held_step(q, theta, u_sat, cmd.l, cmd.v, tau)
            fine_q = fine_q + tau[:, None, None] * world.wind_matrix(n)[None]
            fine_theta = wrap_angle(theta + u_sat * tau[:, None])
            starts = np.broadcast_to(u_sat, (substeps, n))
        else:
            fine_q, fine_theta, ends, starts = lagged_step(
                q, theta, u_sat, u_a, cmd.l, cmd.v, k * dt, dt, substeps, world
            )
            u_a = ends[-1]
        rates.append(starts)
        if world.perceives:  # the controller's view, held over the step like its command
            sensed.extend([perceived_blind(q, theta, step_q[past], p, world, k)] * substeps)
        commands.append(Commands(u_sat, cmd.l, cmd.v))
        winds.append(_wind(world, k * dt + tau - tau[0], n))
        if kept_until_contact(qs, thetas, fine_q, fine_theta, (i, j), 2.0 * p.r):
            status = "contact"
            break
        q, theta = fine_q[-1], fine_theta[-1]
        step_q.append(q)
        step_theta.append(theta)
    fine = p.replace(dt=dt / substeps)
    name = controller_name(controller) + f" (held, world, dt/{substeps} samples)"
    cut = sum(len(x) for x in qs) - 1
    # the applied turn rate at each sample's start (it varies within a step under a lag)
    per_sample = [Commands(u, c.l, c.v) for c, block in zip(commands, rates, strict=True)
                  for u in block][:cut]  # fmt: skip
    wind = np.concatenate(winds)[:cut] if winds else None
    blind = np.array(sensed[:cut]).reshape(-1, n, n) if world.perceives else None
    return build_trace(np.concatenate(qs), np.concatenate(thetas), per_sample, fine, status,
                       name, fault, 1, wind, blind)  # fmt: skip


class WorldODE:
    """Eq. (1) in ``scenario.world`` as an ODE for RK45: state ``(q, theta[, u_applied])``.

    Commands by :func:`~fovca_verify.engines.perception.world_commands` on the current state (no
    latency, no noise: :func:`sample_only_knobs` must be empty), saturated at ``u_max``; with a
    lag, ``u_a' = (u_sat - u_a) / lag`` and ``theta' = u_a``; the wind ``w(t)`` added.
    """

    def __init__(self, scenario: Scenario, controller: Controller) -> None:
        self.scenario, self.controller = scenario, controller
        self.n, self.world = scenario.n_aircraft, scenario.world
        self.lagged = self.world.actuator_lag > 0.0

    def y0(self) -> Array:
        s = self.scenario
        parts = [s.q0.ravel(), s.theta0] + ([np.zeros(self.n)] if self.lagged else [])
        return np.concatenate(parts).astype(np.float64)

    def commands(self, t: float, y: Array) -> tuple[Commands, Array]:
        """The applied commands at state ``y`` and the saturated command ``u_sat``."""
        n, s = self.n, self.scenario
        q, theta = y[: 3 * n].reshape(n, 3), wrap_angle(y[3 * n : 4 * n])
        cmd = world_commands(self.controller, q, theta, q, theta, s.dest, s.params, self.world,
                             0)  # fmt: skip
        u_sat = _saturate(cmd.u, self.world)
        u = y[4 * n :] if self.lagged else u_sat
        return Commands(u, cmd.l, cmd.v), u_sat

    def rhs(self, t: float, y: Array) -> Array:
        n = self.n
        cmd, u_sat = self.commands(t, y)
        theta = y[3 * n : 4 * n]
        vel = np.stack([cmd.v * np.cos(theta), cmd.v * np.sin(theta), cmd.l], axis=-1)
        vel = vel + self.world.wind_at(t, n)
        parts = [vel.ravel(), cmd.u]
        if self.lagged:
            parts.append((u_sat - cmd.u) / self.world.actuator_lag)
        return np.concatenate(parts)
