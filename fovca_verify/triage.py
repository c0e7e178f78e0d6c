"""Triage of a finding: real in continuous time, or an artefact of the time step?

Three checks, all on the finding's own scenario and controller:

* **finer steps** — the same horizon re-run at ``dt/2``, ``dt/4``, ``dt/8``: a time-step
  artefact fades as ``dt`` shrinks;
* **continuous time** — the closed loop integrated by scipy's adaptive ``solve_ivp`` (RK45,
  tight tolerances, a terminal event at contact), then the property read off dense samples;
* **hypotheses** — whether the parameters meet the paper's (``Params.hypotheses_violated``).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from . import signals
from .controller import Controller
from .geometry import sensing_weights, wrap_angle
from .params import Params
from .properties import PROPERTIES
from .scenarios import Scenario
from .search.evaluate import finite, scenario_margins
from .simulate import Trace, controller_name

DT_FACTORS = (2, 4, 8)


class StalledError(RuntimeError):
    """The adaptive integrator needed too many evaluations (discontinuous dynamics?)."""


def _rhs(controller: Controller, scenario: Scenario, n: int, max_evaluations: int) -> Any:
    calls = [0]

    def f(t: float, y: np.ndarray) -> np.ndarray:
        signals.check()
        calls[0] += 1
        if calls[0] > max_evaluations:
            raise StalledError(f"more than {max_evaluations} evaluations, stuck at t = {t:.6g}")
        q, theta = y[: 3 * n].reshape(n, 3), wrap_angle(y[3 * n :])
        cmd = controller(q, theta, scenario.dest, scenario.params)
        vel = np.stack([cmd.v * np.cos(theta), cmd.v * np.sin(theta), cmd.l], axis=-1)
        return np.concatenate([vel.ravel(), np.asarray(cmd.u, dtype=float)])

    return f


def continuous_trace(
    scenario: Scenario,
    controller: Controller,
    samples_per_step: int = 4,
    rtol: float = 1e-8,
    atol: float = 1e-10,
) -> Trace:
    """The closed loop of eq. (1) integrated adaptively (RK45), sampled ``samples_per_step``
    times per original step; stops at contact. The trace's ``params.dt`` is the sample
    spacing, so property times read off it are in seconds.

    A controller with discontinuous commands can make the step size collapse; after
    ``40 * steps`` right-hand-side evaluations (at least 20,000) :class:`StalledError` is
    raised instead of running on.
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
    y0 = np.concatenate([scenario.q0.ravel(), scenario.theta0])
    with np.errstate(divide="ignore", invalid="ignore"):  # the law is singular at contact
        sol = solve_ivp(
            _rhs(controller, scenario, n, max(20_000, 40 * scenario.steps)),
            (0.0, horizon),
            y0,
            method="RK45",
            t_eval=grid,
            events=contact,
            rtol=rtol,
            atol=atol,
            max_step=p.dt,
        )
    q = sol.y[: 3 * n].T.reshape(-1, n, 3)
    theta = wrap_angle(sol.y[3 * n :].T)
    status = "contact" if sol.status == 1 else ("ok" if sol.success else "nonfinite")
    if sol.status == 1 and sol.t_events[0].size:  # append the contact state itself
        q = np.concatenate([q, sol.y_events[0][:, : 3 * n].reshape(-1, n, 3)[:1]])
        theta = np.concatenate([theta, wrap_angle(sol.y_events[0][:1, 3 * n :])])
    with np.errstate(divide="ignore", invalid="ignore"):  # the contact state itself is singular
        commands = [controller(q[k], theta[k], scenario.dest, p) for k in range(len(q) - 1)]
    sensed = [sensing_weights(q[k], theta[k], p) for k in range(len(q) - 1)]
    steps = len(commands)
    return Trace(
        times=np.arange(len(q), dtype=np.float64) * fine,
        q=q,
        theta=theta,
        u=np.array([c.u for c in commands]).reshape(steps, n),
        l=np.array([c.l for c in commands]).reshape(steps, n),
        v=np.array([c.v for c in commands]).reshape(steps, n),
        weights=np.array([s[0] for s in sensed]).reshape(steps, n, n),
        bearings=np.array([s[1] for s in sensed]).reshape(steps, n, n),
        params=p.replace(dt=fine),
        status=status,
        controller=controller_name(controller) + " (RK45)",
    )


def refined(scenario: Scenario, factor: int) -> Scenario:
    """The same horizon at ``dt / factor``."""
    p: Params = scenario.params
    return replace(
        scenario,
        steps=scenario.steps * factor,
        params=p.replace(dt=p.dt / factor),
        name=f"{scenario.name} dt/{factor}",
    )


def triage(
    scenario: Scenario, controller: Controller, property_name: str, continuous: bool = True
) -> dict[str, Any]:
    """Re-run a finding at finer steps and in continuous time; check the hypotheses."""
    tolerance = PROPERTIES[property_name].tolerance
    base = scenario_margins(scenario, controller)[property_name].value
    finer = []
    for factor in DT_FACTORS:
        m = scenario_margins(refined(scenario, factor), controller)[property_name].value
        finer.append(
            {"dt": scenario.params.dt / factor, "margin": finite(m), "violated": m < -tolerance}
        )
    result: dict[str, Any] = {
        "dt": scenario.params.dt,
        "margin": finite(base),
        "finer_steps": finer,
        "persists_at_finer_steps": all(f["violated"] for f in finer),
    }
    if continuous:
        try:
            trace = continuous_trace(scenario, controller)
        except StalledError as exc:
            result["continuous"] = {"method": "scipy solve_ivp RK45", "stalled": str(exc),
                                    "margin": None, "violated": None}  # fmt: skip
            return _finish(result, scenario)
        m = PROPERTIES[property_name].on_trace(trace).value
        # Reaching contact is a collision even at a gap of exactly 0 (the event stops there).
        hit = property_name == "separation" and trace.status == "contact"
        result["continuous"] = {
            "method": "scipy solve_ivp RK45, rtol 1e-8, contact event",
            "margin": finite(m),
            "contact": trace.status == "contact",
            "violated": m < -tolerance or hit,
        }
    return _finish(result, scenario)


def _finish(result: dict[str, Any], scenario: Scenario) -> dict[str, Any]:
    violated = [h.name for h in scenario.params.hypotheses_violated()]
    result["hypotheses_violated"] = violated
    result["inside_hypotheses"] = not violated
    result["verdict"] = _verdict(result)
    return result


def _verdict(result: dict[str, Any]) -> str:
    continuous = result.get("continuous")
    if continuous is not None and continuous["violated"] is None:
        persists = "persists" if result["persists_at_finer_steps"] else "fades"
        return f"inconclusive: the continuous-time integration stalled; {persists} at finer steps"
    if continuous is not None:
        if continuous["violated"]:
            return "real: persists in continuous time"
        if not result["finer_steps"][-1]["violated"]:
            return "time-step artefact: gone at finer steps and in continuous time"
        return "inconclusive: gone in continuous time but not at the finest step"
    if result["persists_at_finer_steps"]:
        return "persists at finer steps (continuous time not checked)"
    return "time-step artefact: gone at finer steps"


def fmt_margin(value: float | None) -> str:
    return "n/a" if value is None or not math.isfinite(value) else f"{value:+.4g}"
