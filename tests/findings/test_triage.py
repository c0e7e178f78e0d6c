"""Triage in three tiers: as simulated, sampled data (held commands, exact arcs), continuous."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.integrate
from triage_runs import HEAD_ON, straight, straight_then_nan

from fovca_verify.findings.triage import (
    continuous_tier,
    held_step,
    is_real,
    sampled_data_trace,
    triage,
    verdict,
)
from fovca_verify.findings.triage_record import TierStatus, Triage, TriageTier
from fovca_verify.model.law import Commands


def turning(q, theta, dest, params):
    n = len(theta)
    return Commands(np.full(n, 0.7), np.full(n, 0.1), np.full(n, params.v_plus))


@pytest.mark.parametrize("u", [0.7, -2.0, 1e-12, 0.0])
def test_held_step_is_the_exact_solution_of_eq_1(u):
    q, theta = np.array([[1.0, -2.0, 3.0]]), np.array([0.4])
    uu, l, v = np.array([u]), np.array([0.1]), np.array([0.5])
    tau = np.array([0.01, 0.05, 1.0])

    def rhs(t, y):
        return [v[0] * math.cos(y[3]), v[0] * math.sin(y[3]), l[0], uu[0]]

    sol = scipy.integrate.solve_ivp(rhs, (0, 1.0), [*q[0], theta[0]], t_eval=tau,
                                    rtol=1e-12, atol=1e-13)  # fmt: skip
    assert np.allclose(held_step(q, theta, uu, l, v, tau)[:, 0], sol.y[:3].T, atol=1e-10)


def test_sampled_data_holds_each_command_for_a_whole_step():
    trace = sampled_data_trace(replace(HEAD_ON, steps=10), turning)
    assert trace.params.dt == HEAD_ON.params.dt / 64 and trace.q.shape[0] == 10 * 64 + 1
    radius = HEAD_ON.params.v_plus / 0.7  # constant u, v: a circle of radius v / u
    centre = trace.q[0, 0, :2] + radius * np.array([0.0, 1.0])
    assert np.allclose(np.linalg.norm(trace.q[:, 0, :2] - centre, axis=-1), radius)
    assert np.allclose(trace.q[:, 0, 2], 0.1 * trace.times)  # the linear climb


def test_a_real_collision_is_real_in_every_tier():
    result = triage(HEAD_ON, straight, "separation")
    assert result.real_in == ["as_simulated", "sampled_data", "continuous"]
    assert result.verdict == "real: violated in sampled data and in continuous time"
    assert is_real(result) is True and result.kind == "violation"
    assert result.to_dict()["continuous"]["violated"] is True  # the older shape, still there
    assert Triage.from_dict(result.to_dict()) == result


def _truncating(monkeypatch, fraction, events=True):
    """solve_ivp as if it failed after ``fraction`` of the horizon (``sol.success`` false);
    without ``events`` it integrates on through contact (the straight law is defined there)."""
    real = scipy.integrate.solve_ivp

    def failing(fun, span, y0, t_eval=None, **kw):
        if not events:
            kw.pop("events")
        end = span[0] + fraction * (span[1] - span[0])
        sol = real(fun, (span[0], end), y0, t_eval=t_eval[t_eval <= end], **kw)
        sol.status, sol.success, sol.message = -1, False, "Required step size is too small"
        return sol

    monkeypatch.setattr(scipy.integrate, "solve_ivp", failing)


def test_a_truncated_integration_is_inconclusive_with_the_horizon_it_covered(monkeypatch):
    _truncating(monkeypatch, 0.3)  # stops at 6 s; the pair collides at 18 s
    tier = continuous_tier(HEAD_ON, straight, "separation")
    assert tier.status == "inconclusive", tier  # before: "not violated"
    assert tier.horizon_covered == pytest.approx(6.0)
    assert "failed at t = 6 of 20 s" in str(tier.reason)


def test_a_violation_before_the_integration_failed_is_still_violated(monkeypatch):
    _truncating(monkeypatch, 0.95, events=False)  # overlapping from 18 s, failed at 19 s
    tier = continuous_tier(HEAD_ON, straight, "separation")
    assert tier.status == "violated" and tier.margin is not None and tier.margin < 0
    assert not tier.contact


def test_a_controller_going_nan_leaves_the_continuous_tier_inconclusive():
    tier = continuous_tier(HEAD_ON, straight_then_nan, "separation")
    assert tier.status == "inconclusive" and "non-finite command" in str(tier.reason)
    assert tier.horizon_covered == pytest.approx(14.0, abs=0.1)  # distance 6 at t = 14 s


def _record(reason: str | None = None, **statuses: str) -> dict[str, TriageTier]:
    return {name: TriageTier(name, TierStatus(s), None, reason=reason if name == "continuous"
                             else None) for name, s in statuses.items()}  # fmt: skip


def test_the_verdict_says_which_tiers_show_the_finding():
    artefact = _record(as_simulated="violated", sampled_data="not violated",
                       continuous="not violated")  # fmt: skip
    said = verdict("violation", artefact)
    assert said.startswith("time-step artefact: violated only as simulated")
    held = _record(as_simulated="violated", sampled_data="violated", continuous="inconclusive")
    assert verdict("violation", held) == "real: violated in sampled data"
    open_ = _record(as_simulated="violated", sampled_data="not violated",
                    continuous="inconclusive", reason="stalled")  # fmt: skip
    assert verdict("violation", open_) == (
        "inconclusive: violated as simulated; in sampled data not violated; "
        "in continuous time inconclusive (stalled)"
    )


def test_old_records_without_tiers_are_unknown():
    assert is_real(None) is None
    assert is_real({"verdict": "real: persists in continuous time"}) is None
