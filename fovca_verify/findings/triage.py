"""Triage of a finding: in which time models is it real?

Every finding is re-checked in three tiers, all on its own scenario and controller and all on
the closed loop of eq. (1), ``x' = v cos(theta)``, ``y' = v sin(theta)``, ``z' = l``,
``theta' = u``:

* **as simulated** — forward Euler at ``dt``, the search's own model;
* **sampled data** — a digital controller at ``1/dt`` Hz: the commands are computed at
  ``k dt`` and held for ``dt``, and the plant is integrated *exactly* over each step (constant
  ``u, v, l`` give a circular arc and a linear climb, :func:`held_step`), sampled
  :data:`SUBSTEPS` times per step, so the closest approach inside steps is kept;
* **continuous time** — the commands re-evaluated along the trajectory by scipy's adaptive
  ``solve_ivp`` (RK45, tight tolerances, a terminal event at contact).

Each tier has a status ``violated``, ``not violated`` or ``inconclusive`` (a failed, truncated
or stalled integration, or a non-finite run — with the horizon it covered). A finding is
*real* when it is violated in the sampled-data or the continuous tier. The same horizon at
``dt/2, dt/4, dt/8`` (``finer_steps``) is kept as supporting evidence, and the hypotheses of
the paper are checked (``Params.hypotheses_violated``).

A user's requirement (an STL spec or a Python requirement,
:class:`~fovca_verify.requirements.property.RequirementProperty`) is triaged by the same rule:
its margin is re-evaluated on each tier's run and on the finer steps, read on that run's own
samples (``dt/64`` in sampled data, ``dt/4`` in continuous time, ``dt/f`` at a finer step;
a bound in seconds is a whole number of samples on each, since ``dt`` is divided by a power of
two). Its verdict in a tier is the sign of that margin; a run that stopped at contact before
the horizon without violating it, or a requirement that raised on the refined run, leaves the
tier ``inconclusive`` (what was flown shows no violation, not the whole horizon).

In a non-ideal world (:mod:`fovca_verify.model.world`) the sampled-data tier runs the world's
commands at ``k dt`` (perception, latency, mixed fleets, ``u_max``) with a continuous lag and
wind (:mod:`.triage_world`), and the continuous tier models the knobs that exist in continuous
time; a knob defined only at sample instants leaves it ``inconclusive``, the reason naming it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from .. import interrupts as signals
from ..engines.adapter import NonFiniteCommandError, checked_commands, controller_name
from ..engines.perception import perceived_blind
from ..engines.properties import PROPERTIES, Margin, is_violated, trace_margin
from ..engines.reference import Trace, build_trace
from ..libraries import LibraryFailure, calling, own_callback
from ..model.geometry import velocities, wrap_angle
from ..model.law import Controller
from ..model.params import Params
from ..model.scenarios import Scenario
from ..requirements.property import RequirementProperty
from ..requirements.python import RequirementError
from ..search.evaluate import finite, scenario_margins
from .triage_record import (
    REAL_TIERS,
    FinerStep,
    TierStatus,
    Triage,
    TriageTier,
)
from .triage_record import TIERS as TIERS  # the tiers and the verdict, where they always were
from .triage_record import verdict as verdict
from .triage_world import (
    SAMPLED_METHOD_QUADRATURE,
    SAMPLED_METHOD_SMOOTH,
    WorldODE,
    held_step,
    kept_until_contact,
    sample_only_knobs,
    world_sampled_trace,
)

__all__ = [
    "CONTINUOUS_SAMPLES",
    "DT_FACTORS",
    "NOT_RUN",
    "SUBSTEPS",
    "TIERS",
    "StalledError",
    "TriagedProperty",
    "as_simulated_tier",
    "confirm",
    "continuous_tier",
    "continuous_trace",
    "finer_step",
    "fmt_best_margin",
    "fmt_margin",
    "held_step",
    "is_real",
    "refined",
    "run_margin",
    "sampled_data_tier",
    "sampled_data_trace",
    "triage",
    "verdict",
]

DT_FACTORS = (2, 4, 8)
SUBSTEPS = 64
"""Samples per held step in the sampled-data tier (the plant itself is integrated exactly)."""
CONTINUOUS_SAMPLES = 4
"""Samples per original step of the continuous tier's run (what a requirement reads)."""

TriagedProperty = str | RequirementProperty
"""What is triaged: a built-in property's name, or a user's requirement."""


class StalledError(RuntimeError):
    """The adaptive integrator needed too many evaluations (discontinuous dynamics?)."""

    def __init__(self, message: str, t: float) -> None:
        super().__init__(message)
        self.t = t


def sampled_data_trace(
    scenario: Scenario, controller: Controller, substeps: int = SUBSTEPS
) -> Trace:
    """The closed loop as a digital controller at ``1/dt`` Hz runs it (zero-order hold).

    Commands from the adapter at each ``k dt``, held for ``dt``; the plant of eq. (1) solved
    exactly over the step (:func:`held_step`) and sampled ``substeps`` times in it. Stops at
    contact (a sample with touching spheres) or at a non-finite command (``nonfinite``).
    The trace's ``params.dt`` is the sample spacing ``dt / substeps``. A non-ideal world runs
    :func:`~.triage_world.world_sampled_trace`.
    """
    if not scenario.world.is_ideal:
        return world_sampled_trace(scenario, controller, substeps)
    p, n = scenario.params, scenario.n_aircraft
    q, theta = scenario.q0.astype(np.float64), scenario.theta0.astype(np.float64)
    tau = np.arange(1, substeps + 1, dtype=np.float64) * (p.dt / substeps)
    i, j = np.triu_indices(n, k=1)
    qs, thetas, commands = [q[None]], [theta[None]], []
    status, fault = "ok", None
    for _ in range(scenario.steps):
        signals.check()
        try:
            cmd = checked_commands(controller, q, theta, scenario.dest, p)
        except NonFiniteCommandError as exc:
            status, fault = "nonfinite", str(exc)
            break
        fine_q = held_step(q, theta, cmd.u, cmd.l, cmd.v, tau)
        fine_theta = wrap_angle(theta + cmd.u * tau[:, None])
        commands.append(cmd)
        if kept_until_contact(qs, thetas, fine_q, fine_theta, (i, j), 2.0 * p.r):
            status = "contact"
            break
        q, theta = fine_q[-1], fine_theta[-1]
    fine = p.replace(dt=p.dt / substeps)
    name = controller_name(controller) + f" (held, exact arcs, dt/{substeps} samples)"
    return build_trace(np.concatenate(qs), np.concatenate(thetas), commands, fine, status, name,
                  fault, substeps)  # fmt: skip


def _ideal_derivative(controller: Controller, scenario: Scenario, n: int) -> Any:
    def f(t: float, y: np.ndarray) -> np.ndarray:
        q, theta = y[: 3 * n].reshape(n, 3), wrap_angle(y[3 * n :])
        cmd = checked_commands(controller, q, theta, scenario.dest, scenario.params)
        return np.concatenate([velocities(theta, cmd.v, cmd.l).ravel(), cmd.u])

    return f


def _rhs(derivative: Any, max_evaluations: int) -> Any:
    """``derivative`` counted (:class:`StalledError` past ``max_evaluations``)."""
    calls = [0]

    @own_callback  # the controller's and the run's own errors are not scipy's
    def f(t: float, y: np.ndarray) -> np.ndarray:
        signals.check()
        calls[0] += 1
        if calls[0] > max_evaluations:
            raise StalledError(f"more than {max_evaluations} evaluations, stuck at t = {t:.6g}", t)
        try:
            return np.asarray(derivative(t, y))
        except NonFiniteCommandError as exc:
            raise StalledError(f"non-finite command at t = {t:.6g}: {exc}", t) from None

    return f


def continuous_trace(
    scenario: Scenario,
    controller: Controller,
    samples_per_step: int = CONTINUOUS_SAMPLES,
    rtol: float = 1e-8,
    atol: float = 1e-10,
) -> Trace:
    """The closed loop of eq. (1) integrated adaptively (RK45), sampled ``samples_per_step``
    times per original step; stops at contact. The trace's ``params.dt`` is the sample
    spacing, so property times read off it are in seconds.

    Its ``status`` is ``contact`` (the event fired), ``ok`` (the whole horizon), or
    ``failed`` (``sol.success`` false: the trace covers only the horizon reached). In a
    non-ideal world the ODE is :class:`~.triage_world.WorldODE` (the caller checks
    :func:`~.triage_world.sample_only_knobs` first). A
    controller with discontinuous commands can make the step size collapse; after
    ``40 * steps`` right-hand-side evaluations (at least 20,000), or at a non-finite command,
    :class:`StalledError` is raised with the time reached.
    """
    from scipy.integrate import solve_ivp

    n, p = scenario.n_aircraft, scenario.params
    i, j = np.triu_indices(n, k=1)

    def contact(t: float, y: np.ndarray) -> float:
        q = y[: 3 * n].reshape(n, 3)
        return float(np.min(np.linalg.norm(q[j] - q[i], axis=-1)) - 2.0 * p.r)

    contact.terminal = True  # type: ignore[attr-defined]
    horizon = scenario.steps * p.dt
    fine = p.dt / samples_per_step
    grid = np.arange(scenario.steps * samples_per_step + 1) * fine
    ode = None if scenario.world.is_ideal else WorldODE(scenario, controller)
    if ode is None:
        derivative = _ideal_derivative(controller, scenario, n)
        y0 = np.concatenate([scenario.q0.ravel(), scenario.theta0])
    else:
        derivative, y0 = ode.rhs, ode.y0()
    with calling("scipy", "solve_ivp"), np.errstate(divide="ignore", invalid="ignore"):
        sol = solve_ivp(  # the law is singular at contact (errstate)
            _rhs(derivative, max(20_000, 40 * scenario.steps)),
            (0.0, horizon),
            y0,
            method="RK45",
            t_eval=grid,
            events=contact,
            rtol=rtol,
            atol=atol,
            max_step=p.dt,
        )
    ys, ts = sol.y.T, sol.t
    status = "contact" if sol.status == 1 else ("ok" if sol.success else "failed")
    if sol.status == 1 and sol.t_events[0].size:  # append the contact state itself
        ys = np.concatenate([ys, sol.y_events[0][:1]])
        ts = np.concatenate([ts, sol.t_events[0][:1]])
    q = ys[:, : 3 * n].reshape(-1, n, 3)
    theta = wrap_angle(ys[:, 3 * n : 4 * n])
    name = controller_name(controller) + " (RK45)"
    with np.errstate(divide="ignore", invalid="ignore"):  # the contact state itself is singular
        if ode is None:
            commands = [checked_commands(controller, q[k], theta[k], scenario.dest, p)
                        for k in range(len(q) - 1)]  # fmt: skip
            return build_trace(q, theta, commands, p.replace(dt=fine), status, name)
        commands = [ode.commands(float(ts[k]), ys[k])[0] for k in range(len(q) - 1)]
    wind = np.array([scenario.world.wind_at(float(t), n) for t in ts[:-1]]).reshape(-1, n, 3)
    sensed = None
    if scenario.world.perceives:  # detection range only: what each perceives of the state
        sensed = np.array([perceived_blind(q[k], theta[k], q[k], p, scenario.world, 0)
                           for k in range(len(q) - 1)]).reshape(-1, n, n)  # fmt: skip
    return build_trace(q, theta, commands, p.replace(dt=fine), status, name + ", world",
                       wind=wind, sensed_blind=sensed)  # fmt: skip


def refined(scenario: Scenario, factor: int) -> Scenario:
    """The same horizon at ``dt / factor``."""
    p: Params = scenario.params
    return replace(
        scenario,
        steps=scenario.steps * factor,
        params=p.replace(dt=p.dt / factor),
        name=f"{scenario.name} dt/{factor}",
    )


def _status(margin: Margin, complete: bool) -> TierStatus:
    """A tier's status: a violation seen is one; no violation over a partial run proves none."""
    if math.isnan(margin.value):
        return TierStatus.INCONCLUSIVE  # a non-finite run: no margin is defined past it
    if margin.violated:
        return TierStatus.VIOLATED
    return TierStatus.NOT_VIOLATED if complete else TierStatus.INCONCLUSIVE


def run_margin(scenario: Scenario, controller: Controller, prop: TriagedProperty) -> Margin:
    """``prop``'s margin of ``scenario`` on the generic engine (forward Euler at its ``dt``)."""
    if isinstance(prop, RequirementProperty):
        return prop.scenario_margin(scenario, controller)
    return scenario_margins(scenario, controller)[prop]


def _tolerance(prop: TriagedProperty) -> float:
    return prop.tolerance if isinstance(prop, RequirementProperty) else PROPERTIES[prop].tolerance


def _failed(exc: RequirementError) -> str:
    return f"the requirement failed on this run: {exc}"


def _judged(
    trace: Trace, prop: TriagedProperty, complete: bool
) -> tuple[TierStatus, float | None, str | None]:
    """A refined tier's status, margin and reason (None: none to give) from its run."""
    if not isinstance(prop, RequirementProperty):
        m = trace_margin(trace, prop)
        # Reaching contact is a collision even at a gap of exactly 0 (the run stops there).
        if prop == "separation" and trace.status == "contact":
            return TierStatus.VIOLATED, finite(m.value), None
        return _status(m, complete), finite(m.value), None
    try:
        m = prop.trace_margin(trace)
    except RequirementError as exc:  # on a longer, finer run than the search's: no verdict
        return TierStatus.INCONCLUSIVE, None, _failed(exc)
    status = _status(m, complete)
    if math.isnan(m.value) and trace.status != "nonfinite":
        return status, None, f"the {prop.name}'s margin is NaN on this run"
    if status is TierStatus.NOT_VIOLATED and trace.status == "contact":
        # What was flown holds the requirement, but the run ended before the horizon.
        end = trace.steps_done * trace.params.dt
        return TierStatus.INCONCLUSIVE, finite(m.value), (
            f"the run stopped at contact at t = {end:.6g} s: not violated up to there"
        )  # fmt: skip
    return status, finite(m.value), None


def _read_on(prop: TriagedProperty, spacing: str) -> str:
    """The method's words for how a requirement reads a tier's run (none for a built-in)."""
    if not isinstance(prop, RequirementProperty):
        return ""
    return f"; the {prop.name} read on its samples every {spacing}"


def as_simulated_tier(
    margin: Margin, dt: float, prop: TriagedProperty = "separation"
) -> TriageTier:
    """The search's own model: forward Euler at ``dt`` (``margin`` measured on it)."""
    nonfinite = math.isnan(margin.value)
    requirement = isinstance(prop, RequirementProperty)
    method = "forward Euler at dt" + (_read_on(prop, "dt") if requirement else
                                      ", closest approach along each step's segment")  # fmt: skip
    said = "the margin is NaN (a non-finite run, or the requirement gave NaN)"
    return TriageTier(
        "as_simulated", _status(margin, True), finite(margin.value), dt=dt, method=method,
        horizon_covered=margin.time if nonfinite else None,
        reason=(said if requirement else "the run went non-finite") if nonfinite else None,
    )  # fmt: skip


def sampled_data_tier(
    scenario: Scenario, controller: Controller, prop: TriagedProperty
) -> TriageTier:
    """Commands held for ``dt``, the plant integrated exactly (:func:`sampled_data_trace`)."""
    trace = sampled_data_trace(scenario, controller)
    status, margin, reason = _judged(trace, prop, True)
    world = scenario.world
    if world.is_ideal:
        method = f"commands held for dt, eq. (1) solved exactly, sampled at dt/{SUBSTEPS}"
    elif world.actuator_lag == 0.0 and not world.wind_points:
        method = f"world commands at k dt, {SAMPLED_METHOD_SMOOTH}, sampled at dt/{SUBSTEPS}"
    else:
        method = "world commands at k dt, " + SAMPLED_METHOD_QUADRATURE.format(substeps=SUBSTEPS)
    requirement = isinstance(prop, RequirementProperty)
    return TriageTier(
        "sampled_data", status, margin, method=method + _read_on(prop, f"dt/{SUBSTEPS}"),
        closest_approach=None if requirement else
        "along chords between samples, at most v |u| (dt/64)^2 / 8 off arcs",
        horizon_covered=trace.steps_done * trace.params.dt, reason=reason or trace.fault or None,
    )  # fmt: skip


def _open_continuous(method: str | None, covered: float | None, reason: str) -> TriageTier:
    """An inconclusive continuous tier: no margin, ``reason`` why."""
    return TriageTier("continuous", TierStatus.INCONCLUSIVE, None, method=method,
                      horizon_covered=covered, reason=reason)  # fmt: skip


def continuous_tier(
    scenario: Scenario, controller: Controller, prop: TriagedProperty
) -> TriageTier:
    """The commands re-evaluated along the trajectory (:func:`continuous_trace`)."""
    method = "scipy solve_ivp RK45, rtol 1e-8, contact event"
    if not scenario.world.is_ideal:
        method += ", world knobs in continuous time (u_max, lag state, w(t), modes, range test)"
        gaps = sample_only_knobs(scenario.world)
        if gaps:
            return _open_continuous(None, None, "; ".join(gaps))
    method += _read_on(prop, f"dt/{CONTINUOUS_SAMPLES}")
    try:
        trace = continuous_trace(scenario, controller)
    except StalledError as exc:
        return _open_continuous(method, float(exc.t), str(exc))
    except NonFiniteCommandError as exc:  # at a dense sample the integrator stepped over
        return _open_continuous(method, None, str(exc))
    except LibraryFailure as failure:  # the integrator itself failed
        return _open_continuous(method, None, failure.line)
    status, margin, reason = _judged(trace, prop, trace.status != "failed")
    covered = trace.steps_done * trace.params.dt
    if trace.status == "failed":
        horizon = scenario.steps * scenario.params.dt
        reason = f"the integration failed at t = {covered:.6g} of {horizon:.6g} s"
    return TriageTier(
        "continuous", status, margin, method=method, horizon_covered=covered,
        contact=trace.status == "contact", reason=reason,
    )  # fmt: skip


NOT_RUN = TriageTier("continuous", TierStatus.INCONCLUSIVE, None, reason="not run", ran=False)
"""The continuous tier of a triage run with ``continuous=False``."""


def finer_step(
    scenario: Scenario, controller: Controller, prop: TriagedProperty, factor: int
) -> FinerStep:
    """The same horizon at ``dt / factor`` (:func:`refined`), forward Euler, ``prop`` on it."""
    fine = refined(scenario, factor)
    try:
        m = run_margin(fine, controller, prop).value
    except RequirementError as exc:  # not shown violated there: say why
        return FinerStep(fine.params.dt, None, False, _failed(exc))
    return FinerStep(fine.params.dt, finite(m), is_violated(m, _tolerance(prop)))


def triage(
    scenario: Scenario, controller: Controller, prop: TriagedProperty, continuous: bool = True
) -> Triage:
    """The finding's three tiers (module doc), finer steps and hypotheses, and a verdict.

    ``prop`` is a built-in property's name or a user's requirement, re-evaluated on every
    tier's run. With ``continuous=False`` the continuous tier is skipped (status
    ``inconclusive``, reason ``not run``). :meth:`~.triage_record.Triage.to_dict` is the
    stored record.
    """
    base = run_margin(scenario, controller, prop)
    as_simulated = as_simulated_tier(base, scenario.params.dt, prop)
    sampled = sampled_data_tier(scenario, controller, prop)
    timed = continuous_tier(scenario, controller, prop) if continuous else NOT_RUN
    finer = tuple(finer_step(scenario, controller, prop, factor) for factor in DT_FACTORS)
    return Triage(
        kind=base.kind, as_simulated=as_simulated, sampled_data=sampled, continuous=timed,
        dt=scenario.params.dt, margin=finite(base.value), finer_steps=finer,
        hypotheses_violated=tuple(h.name for h in scenario.params.hypotheses_violated()),
    )  # fmt: skip


def confirm(
    scenario: Scenario, controller: Controller, property_name: TriagedProperty
) -> str | None:
    """The first tier of :data:`REAL_TIERS` in which the finding is violated, or None.

    Cheaper than :func:`triage` (it stops at the first confirmation): for counting kills.
    """
    if sampled_data_tier(scenario, controller, property_name).status is TierStatus.VIOLATED:
        return "sampled_data"
    if continuous_tier(scenario, controller, property_name).status is TierStatus.VIOLATED:
        return "continuous"
    return None


def is_real(triage_record: Triage | Mapping[str, Any] | None) -> bool | None:
    """Whether a triage (or its stored record) shows the finding real (None: an old record
    without tiers)."""
    if isinstance(triage_record, Triage):
        return triage_record.is_real
    if not triage_record or "tiers" not in triage_record:
        return None
    return any(t in triage_record["real_in"] for t in REAL_TIERS)


def fmt_margin(value: float | None) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value:+.4g}"


def fmt_best_margin(value: float | None, property_name: str, numerical_faults: int = 0) -> str:
    """A campaign's best margin in words: a number, saying so when it is below 0 but inside
    the property's tolerance (``-1.11e-16`` on ``turn-bound`` is rounding, not a violation),
    or why there is none (never "n/a" alone)."""
    if value is None:
        if numerical_faults:
            return f"none finite ({numerical_faults} simulations went non-finite)"
        return "none: the property never applied (no run reached a moment it speaks of)"
    text = fmt_margin(value)
    prop = PROPERTIES.get(property_name)
    if value is not None and prop is not None and -prop.tolerance <= value < 0.0:
        text += f" (inside the tolerance {prop.tolerance:g}: not a violation)"
    return text
