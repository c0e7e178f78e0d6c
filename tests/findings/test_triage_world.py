"""Triage in a non-ideal world: the sampled-data tier in any world, the continuous tier where
the world is defined in continuous time, and ``inconclusive`` naming the knob elsewhere."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest
from narrow import present

from fovca_verify.findings import triage_world
from fovca_verify.findings.triage import continuous_tier, refined, sampled_data_tier, triage
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.scenarios import Scenario
from fovca_verify.model.world import World
from fovca_verify.search.evaluate import scenario_margins

HEAD_ON = Scenario(
    np.array([[-10, 0, 0], [10, 0, 0]]),
    np.array([0.0, math.pi]),
    np.array([[100, 0, 0], [-100, 0, 0]]),
    400,
)
"""Flown straight, the pair collides at t = (20 - 2) / (2 * 0.5) = 18 s of a 20 s horizon."""
STRAIGHT = ("straight", "straight")
W = 0.3
DRIFT_GAP = 20.0 * W / math.sqrt(1.0 + W * W) - 2.0
"""Straight head-on with aircraft 1 drifting at ``(0, W)``: the relative position is
``(20, 0) + t (-1, W)``, so the closest centre distance is ``20 W / sqrt(1 + W^2)``."""


def in_world(**knobs: object) -> Scenario:
    return replace(HEAD_ON, world=World(**knobs))  # type: ignore[arg-type]


def test_a_straight_fleet_collides_at_the_known_time_in_both_tiers():
    scenario = in_world(modes=STRAIGHT, u_max=0.2)
    result = triage(scenario, PaperLaw(), "separation")
    assert result.real_in == ["as_simulated", "sampled_data", "continuous"]
    assert result.verdict == "real: violated in sampled data and in continuous time"
    for tier in ("sampled_data", "continuous"):
        assert result.tiers[tier].horizon_covered == pytest.approx(18.0, abs=0.0126)


def test_blind_aircraft_are_real_in_sampled_data_and_continuous_names_p_miss():
    result = triage(in_world(p_miss=1.0), PaperLaw(), "separation")
    assert result.sampled_data.status == "violated"
    continuous = result.continuous
    assert continuous.status == "inconclusive" and "p_miss" in str(continuous.reason)
    assert result.verdict.startswith("real: violated in sampled data")


@pytest.mark.parametrize(
    ("knobs", "word"),
    [({"latency": 0.1}, "latency is defined in steps"), ({"bearing_noise": 0.01}, "bearing_noise"),
     ({"range_noise": 0.1}, "range_noise"),
     ({"bearing_points": ((0.1, 0.1),), "signal_horizon": 1.0}, "bearing_points")],
)  # fmt: skip
def test_knobs_defined_only_at_samples_leave_continuous_inconclusive(knobs, word):
    tier = continuous_tier(in_world(**knobs), PaperLaw(), "separation")
    assert tier.status == "inconclusive" and word in str(tier.reason)


@pytest.mark.parametrize(
    "knobs",
    [{"aircraft_wind": ((0, 0, 0), (0, W, 0))},  # constant wind: exact arcs plus w tau
     {"wind_points": (((0, 0, 0), (0, W, 0)),), "signal_horizon": 5.0}],  # a signal: Simpson
)  # fmt: skip
def test_the_wind_moves_the_closest_approach_to_its_known_value(knobs):
    scenario = in_world(modes=STRAIGHT, **knobs)
    for tier in (sampled_data_tier, continuous_tier):
        record = tier(scenario, PaperLaw(), "separation")
        assert record.status == "not violated"
        assert record.margin == pytest.approx(DRIFT_GAP, abs=1e-6)


def test_a_tier_that_ignores_the_wind_fails_the_known_value(monkeypatch):
    """The evidence above breaks: with the wind dropped the pair collides."""
    scenario = in_world(modes=STRAIGHT, wind_points=(((0, 0, 0), (0, W, 0)),), signal_horizon=5.0)
    monkeypatch.setattr(triage_world, "_wind", lambda world, times, n: np.zeros((len(times), n, 3)))
    record = sampled_data_tier(scenario, PaperLaw(), "separation")
    assert record.status == "violated" and record.margin != pytest.approx(DRIFT_GAP)


@pytest.mark.slow
def test_the_lag_worlds_sampled_data_tier_converges_to_the_simulated_margin():
    """Euler's lag and the exact exponential lag agree to first order in dt."""
    scenario = replace(in_world(actuator_lag=0.5), q0=np.array([[-10.0, 0, 0], [10, 1, 0]]))
    gaps = []
    for factor in (1, 2, 4, 8):
        s = refined(scenario, factor) if factor > 1 else scenario
        simulated = scenario_margins(s, PaperLaw())["separation"].value
        gaps.append(abs(present(sampled_data_tier(s, PaperLaw(), "separation").margin) - simulated))
    assert all(0.4 < b / a < 0.6 for a, b in itertools.pairwise(gaps)), gaps
    assert gaps[-1] < 5e-4


def test_the_lag_is_state_in_the_continuous_tier_and_changes_the_margin():
    lagged = continuous_tier(in_world(actuator_lag=2.0), PaperLaw(), "separation")
    free = continuous_tier(in_world(u_max=100.0), PaperLaw(), "separation")
    assert lagged.status == free.status == "not violated"
    assert present(lagged.margin) < present(free.margin) - 0.1
    assert "lag state" in present(lagged.method)


def test_the_sampled_method_names_the_quadrature_and_its_error():
    record = sampled_data_tier(in_world(actuator_lag=0.5), PaperLaw(), "separation")
    method = present(record.method)
    assert "Simpson" in method and "h^5/2880" in method
