import math

import numpy as np
import pytest

from fovca_verify.engines.kernel import simulate_batch
from fovca_verify.engines.reference import (
    ControllerError,
    closest_approach,
    simulate,
    summarize_scenarios,
)
from fovca_verify.model.law import Commands, PaperLaw, paper_law
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import Scenario, example, fig5_scenario


def straight(q, theta, dest, params):
    """Flies straight at top speed: no avoidance at all."""
    n = len(theta)
    return Commands(np.zeros(n), np.zeros(n), np.full(n, params.v_plus))


def test_closest_approach_inside_a_step():
    # relative position goes from (-1, 0.5, 0) to (1, 0.5, 0) in one step: the samples are
    # sqrt(1.25) = 1.118 apart, but at mid-step the distance is 0.5
    q = np.array([[[0, 0, 0], [-1, 0.5, 0]], [[0, 0, 0], [1, 0.5, 0]]], dtype=float)
    distance, fraction = closest_approach(q)
    np.testing.assert_allclose(distance, [[0.5]])
    np.testing.assert_allclose(fraction, [[0.5]])


def test_euler_step_is_eq1():
    s = Scenario(
        np.array([[0, 0, 0], [50, 0, 0]]),
        np.array([0.3, 0.0]),
        np.array([[100, 0, 0], [200, 0, 0]]),
        1,
    )
    trace = simulate(s, straight)
    # q += dt (v cos th, v sin th, l): 0.05 * 0.5 * (cos 0.3, sin 0.3, 0)
    np.testing.assert_allclose(trace.q[1, 0], [0.025 * math.cos(0.3), 0.025 * math.sin(0.3), 0])
    assert trace.theta[1].tolist() == [0.3, 0.0]


def test_collision_course_is_caught_between_samples():
    # head-on, closing at 1 unit/s, dt = 5: samples at separation 22.5, 17.5, ..., 2.5, then
    # 2.5 on the other side; no sample is in contact, but mid-step they pass through each other
    p = Params(dt=5.0)
    s = Scenario(
        np.array([[-11.25, 0, 0], [11.25, 0, 0]]),
        np.array([0.0, math.pi]),
        np.array([[99, 0, 0], [-99, 0, 0]]),
        6,
        p,
    )
    summary = simulate(s, straight).summary()
    assert summary.min_gap == pytest.approx(-2.0, abs=1e-9)
    assert summary.min_separation_time == pytest.approx(22.5, abs=1e-9)
    assert summary.status == "ok"


def test_contact_stops_the_run():
    s = Scenario(
        np.array([[-5, 0, 0], [5, 0, 0]]),
        np.array([0.0, math.pi]),
        np.array([[100, 0, 0], [-100, 0, 0]]),
        400,
    )
    trace = simulate(s, straight)
    assert trace.status == "contact"
    assert trace.steps_done < 400
    assert trace.summary().min_gap < 0


def test_nonfinite_commands_stop_the_run_as_a_numerical_fault_with_the_state():
    def nan_law(q, theta, dest, params):
        cmd = paper_law(q, theta, dest, params)
        return Commands(cmd.u * np.nan, cmd.l, cmd.v)

    trace = simulate(example("head-on"), nan_law)
    assert trace.status == "nonfinite" and trace.steps_done == 0 and trace.fault is not None
    assert "non-finite u=[nan, nan] at q=[[" in trace.fault
    assert "nan_law" in trace.fault  # the adapter names the controller


def test_controller_faults_are_reported_with_the_state():
    def raising(q, theta, dest, params):
        raise RuntimeError("boom")

    def wrong_shape(q, theta, dest, params):
        return Commands(np.zeros(3), np.zeros(2), np.zeros(2))

    with pytest.raises(ControllerError, match="boom at q="):
        simulate(example("head-on"), raising)
    with pytest.raises(ControllerError, match=r"u of shape \(3,\), expected \(2,\)"):
        simulate(example("head-on"), wrong_shape)


def test_trace_records_sensing():
    trace = simulate(example("head-on"), paper_law)
    assert trace.weights.shape == (trace.steps_done, 2, 2)
    assert trace.bearings.shape == (trace.steps_done, 2, 2)
    # at the start the aircraft are 60 apart: nothing sensed
    assert trace.weights[0].max() == 0.0
    assert 0.5 < trace.weights.max() < 1.0  # closest gap 7.7 > R_a = 4: beta_d < 1


@pytest.mark.parametrize("name", ["head-on", "crossing", "overtaking", "above", "ring4"])
@pytest.mark.parametrize("law", [PaperLaw(), PaperLaw(kind="baseline2d")])
def test_kernel_matches_engine_on_full_examples(name, law):
    scenario = example(name)
    engine = simulate(scenario, law).summary()
    [kernel] = summarize_scenarios([scenario], law)
    assert kernel.status == engine.status
    if not name.startswith("ring"):  # a ring is symmetric: its pairs tie to rounding
        assert kernel.pair == engine.pair
    assert kernel.min_gap == pytest.approx(engine.min_gap, rel=1e-8, abs=1e-8)
    assert kernel.rms_turn_rate == pytest.approx(engine.rms_turn_rate, rel=1e-8)


def test_paper_law_avoids_the_canonical_encounters():
    for name in ["head-on", "crossing", "overtaking", "above", "ring4", "ring8", "swarm10"]:
        [summary] = summarize_scenarios([example(name)])
        assert summary.status == "ok" and summary.min_gap > 0, name


def test_kernel_reports_nonfinite_status():
    s = fig5_scenario(0, 0)
    dest = np.array(s.dest)[None].copy()
    dest[0, 0, 0] = np.nan  # the navigation field becomes NaN
    result = simulate_batch(s.q0[None], s.theta0[None], dest, 10)
    assert result.status[0] == 2 and result.steps_done[0] == 0


def test_kernel_input_validation():
    with pytest.raises(ValueError, match="expected"):
        simulate_batch(np.zeros((1, 2, 2)), np.zeros((1, 2)), np.zeros((1, 2, 3)), 1)
    with pytest.raises(ValueError, match="parameter sets"):
        simulate_batch(np.zeros((2, 2, 3)), np.zeros((2, 2)), np.zeros((2, 2, 3)), 1, [Params()])
