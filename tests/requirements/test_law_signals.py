"""The directed pair signals of the law's sensing (bearing, weights, sees, climb_away)
against an independent computation on a hand-built scenario (issue 25, item 6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fovca_verify.engines.reference import simulate
from fovca_verify.model.geometry import sensing_weights
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import head_on
from fovca_verify.requirements.property import RequirementProperty
from fovca_verify.requirements.signals import (
    SignalError,
    check_signal_names,
    signal_names,
    signals_from_states,
    signals_from_trace,
)
from fovca_verify.requirements.stl import SpecError, parse_spec

P = Params()


def smoothstep(a: float) -> float:
    """Eqs. (9)-(10) written out again: 0 below 0, 3a^2 - 2a^3 on [0, 1), 1 above."""
    return 0.0 if a < 0 else (1.0 if a >= 1 else 3 * a * a - 2 * a**3)


def hand_built() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three aircraft over two samples: j dead ahead, j abeam and behind, k above and far."""
    q = np.array(
        [
            [[0.0, 0.0, 0.0], [5.0, 0.0, 1.0], [-3.0, -4.0, -2.0]],
            [[1.0, 0.0, 0.0], [5.0, 3.0, 0.0], [-30.0, 0.0, 0.0]],
        ]
    )[None]  # (1, 2, 3, 3)
    theta = np.array([[0.0, math.pi, math.pi / 2], [0.0, math.radians(110.0), 0.0]])[None]
    l = np.array([[0.1, -0.2, 0.0], [-0.05, 0.3, 0.1]])[None]
    return q, theta, l


def test_directed_signals_match_a_hand_computation_and_the_law() -> None:
    q, theta, l = hand_built()
    zeros = np.zeros_like(theta)
    sig = signals_from_states(q, theta, zeros, l, zeros + 0.5, P)
    for k in range(2):
        weights, lam, gaps = sensing_weights(q[0, k], theta[0, k], P)  # the law's own function
        for i in range(3):
            for j in range(3):
                if i == j:
                    continue
                offset = q[0, k, j] - q[0, k, i]
                heading = np.array([math.cos(theta[0, k, i]), math.sin(theta[0, k, i]), 0.0])
                cos = heading @ offset / np.linalg.norm(offset)
                bearing = math.acos(max(-1.0, min(1.0, cos)))
                gap = float(np.linalg.norm(offset)) - 2 * P.r
                beta_a = smoothstep((P.alpha_s - bearing) / (P.alpha_s - math.pi / 2))
                beta_d = smoothstep((P.R_s - gap) / (P.R_s - P.R_a))
                sees = float(bearing <= P.alpha_s and gap < P.R_s)
                away = l[0, k, i] * np.sign(q[0, k, i, 2] - q[0, k, j, 2])
                name = f"_{i}_{j}"
                assert gaps[i, j] == pytest.approx(gap, abs=1e-12)
                assert sig["bearing" + name][0, k] == pytest.approx(bearing, abs=1e-12)
                assert sig["bearing" + name][0, k] == pytest.approx(lam[i, j], abs=1e-15)
                assert sig["beta_a" + name][0, k] == pytest.approx(beta_a, abs=1e-12)
                assert sig["beta_d" + name][0, k] == pytest.approx(beta_d, abs=1e-12)
                assert sig["weight" + name][0, k] == pytest.approx(weights[i, j], abs=1e-15)
                assert sig["weight" + name][0, k] == pytest.approx(beta_a * beta_d, abs=1e-12)
                assert sig["sees" + name][0, k] == sees
                assert sig["climb_away" + name][0, k] == away
    # the scenario covers the cases: full weight, a ramp, unseen, out of range, equal heights
    assert sig["weight_0_1"][0, 0] == 1.0 and sig["sees_1_0"][0, 0] == 1.0
    assert 0.0 < sig["beta_a_1_0"][0, 1] < 1.0
    assert sig["sees_0_2"][0, 0] == 0.0 and sig["beta_a_0_2"][0, 0] == 0.0
    assert sig["beta_d_0_2"][0, 1] == 0.0 and sig["sees_0_2"][0, 1] == 0.0
    assert sig["climb_away_0_2"][0, 1] == 0.0


def test_directed_names_are_registered_and_checked() -> None:
    names = signal_names(2)
    for kind in ("bearing", "beta_a", "beta_d", "weight", "sees", "climb_away"):
        assert f"{kind}_0_1" in names and f"{kind}_1_0" in names
    check_signal_names(["bearing_2_0", "weight_1_2"], 3)
    for bad in ("bearing_1_1", "weight_0_3", "sees_3_0"):
        with pytest.raises(SignalError, match=bad):
            check_signal_names([bad], 3)
    with pytest.raises(SpecError, match="weight_0_2"):
        parse_spec("always(weight_0_2 <= 1)").check_fleet(2)


def test_a_trace_and_a_spec_read_the_directed_signals() -> None:
    scenario = head_on(distance=16.0, steps=400)
    trace = simulate(scenario)
    run = signals_from_trace(trace).run(0)
    assert {"bearing_0_1", "climb_away_1_0"} <= set(run)
    prop = RequirementProperty(spec=parse_spec("always(weight_0_1 <= 1)"))
    margin = prop.scenario_margin(scenario, PaperLaw()).value
    assert margin == pytest.approx(1.0 - run["weight_0_1"].max(), abs=1e-15)
    assert 0.0 < run["weight_0_1"].min() < run["weight_0_1"].max() < 1.0  # turned away early
