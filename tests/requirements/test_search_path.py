"""A requirement on the search path (issue 25): recorded batches against the generic engine."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fovca_verify.engines.kernel import record_channels, simulate_batch
from fovca_verify.engines.reference import simulate
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import Scenario, example
from fovca_verify.requirements.property import RequirementProperty
from fovca_verify.requirements.python import load_requirement
from fovca_verify.requirements.record import batch_signals
from fovca_verify.requirements.signals import channel_table, signals_from_trace
from fovca_verify.requirements.stl import parse_spec
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.spaces import make_space

sys.path.insert(0, str(Path(__file__).parents[1] / "engines"))  # the compiled test laws
from compiled_laws import nan_after_ten_seconds, straight
from test_world_kernel import generic_fleet, worlds

SPEC = "always((gap >= 1.25) and (blind >= 0.5 implies eventually[0:2] (blind < 0.5)))"


@pytest.mark.parametrize("law", [PaperLaw(), straight, nan_after_ten_seconds])
def test_recorded_signals_equal_the_generic_engine(law) -> None:
    space = make_space("pair")
    encounters = space.decode(np.random.default_rng(3).random((6, space.dim)))
    signals, nonfinite = batch_signals(encounters.q0, encounters.theta0, encounters.dest,
                                       encounters.steps, encounters.params[0], law)  # fmt: skip
    for b in range(len(encounters)):
        trace = simulate(encounters.scenario(b), law)
        assert nonfinite[b] == (trace.status == "nonfinite")
        if nonfinite[b]:
            continue
        ours, theirs = signals.run(b), signals_from_trace(trace).run(0)
        assert list(ours) == list(theirs)
        for name in theirs:
            np.testing.assert_allclose(ours[name], theirs[name], rtol=0, atol=1e-9)


@pytest.mark.parametrize("law", [PaperLaw(), straight, nan_after_ten_seconds])
def test_recording_leaves_the_kernel_run_as_it_was(law) -> None:
    space = make_space("pair")
    e = space.decode(np.random.default_rng(8).random((5, space.dim)))
    q0, theta0, dest = e.q0.copy(), e.theta0.copy(), e.dest.copy()
    e.q0[1, 1] = e.q0[1, 0]  # a run in contact at t = 0: one sample, no command
    plain = simulate_batch(e.q0, e.theta0, e.dest, 300, e.params[0], law, monitor=False)
    table = channel_table(["gap", "u_1", "z_dev"], 2)
    recorded, values = record_channels(e.q0, e.theta0, e.dest, 300, e.params[0], law, table)
    for field in ("margins", "times", "where", "rms_u", "status", "steps_done", "final_q"):
        np.testing.assert_array_equal(getattr(recorded, field), getattr(plain, field))
    assert values.shape == (3, 5, 301) and recorded.steps_done[1] == 0
    assert np.isnan(values[1, 1]).all() and np.all(values[0, 1] == values[0, 1, 0])
    for b in range(5):  # past its last sample a run holds it
        last = recorded.steps_done[b]
        held = np.broadcast_to(values[:, b, last : last + 1], values[:, b, last:].shape)
        np.testing.assert_array_equal(values[:, b, last:], held)
    np.testing.assert_array_equal(e.q0[0], q0[0])  # the inputs are not written
    np.testing.assert_array_equal(e.theta0, theta0)
    np.testing.assert_array_equal(e.dest, dest)


def test_straight_flights_collide_and_stop_at_contact() -> None:
    s = example("head-on")
    signals, _ = batch_signals(s.q0[None], s.theta0[None], s.dest[None], s.steps, s.params,
                               straight)  # fmt: skip
    trace = simulate(s, straight)
    assert trace.status == "contact"
    assert signals.lengths[0] == trace.steps_done + 1 < s.steps + 1
    np.testing.assert_allclose(signals.run(0)["gap"], signals_from_trace(trace).run(0)["gap"],
                               rtol=0, atol=1e-9)  # fmt: skip


def test_evaluator_spec_python_and_scenario_margins_agree() -> None:
    space = make_space("pair")
    x = np.random.default_rng(5).random((12, space.dim))
    spec = RequirementProperty(spec=parse_spec("always(gap >= 1.25)"))
    python = RequirementProperty(
        python=load_requirement("tests.requirements.user_requirements:keeps_apart_batch")
    )
    by_spec, by_python = Evaluator(space, PaperLaw(), spec), Evaluator(space, PaperLaw(), python)
    a, b = by_spec(x), by_python(x)
    np.testing.assert_array_equal(a, b)
    assert by_spec.simulations == 12
    for k in range(3):
        alone = spec.scenario_margin(space.decode(x[k : k + 1]).scenario(0), PaperLaw())
        assert alone.property_name == "spec" and alone.value == pytest.approx(a[k], abs=1e-9)
    nested = Evaluator(space, PaperLaw(), RequirementProperty(spec=parse_spec(SPEC)))
    assert np.all(nested(x) <= a)  # a conjunction with the gap clause: never above it


def test_a_nonfinite_run_has_margin_nan() -> None:
    space = make_space("pair")
    spec = RequirementProperty(spec=parse_spec("always(gap >= 0)"))
    margins = Evaluator(space, nan_after_ten_seconds, spec)(np.full((2, space.dim), 0.3))
    assert all(math.isnan(m) for m in margins)


def test_bench_figures_come_from_the_same_traces() -> None:
    from fovca_verify.studies.bench import spec_benchmarks

    figures = spec_benchmarks(quick=True, repeats=1)
    assert figures["spec_traces_per_s"] > 0 and figures["rtamt_traces_per_s"] > 0
    for prefix in ("spec", "nested_spec"):  # the ratio of the rates of one run
        assert figures[f"{prefix}_vs_separation_ratio"] == pytest.approx(
            figures[f"{prefix}_search_sims_per_s"] / figures["separation_search_sims_per_s"]
        )
    assert figures["spec_max_abs_difference"] <= 1e-9
    assert "16 recorded pair-space traces of 1200 samples" in figures["spec_workload"]


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32), st.integers(2, 4), st.data())
def test_recorded_signals_equal_the_generic_engine_in_any_world(seed, n, data) -> None:
    """The kernel records a requirement's signals in a world as the generic engine traces them
    (short runs: over long ones the closed loop amplifies rounding, test_world_kernel.py)."""
    q, theta, dest = generic_fleet(seed, n)
    world = data.draw(worlds(n))
    scenario = Scenario(q, theta, dest, data.draw(st.integers(0, 120)), Params(), "w", world)
    signals, nonfinite = batch_signals(scenario.q0[None], scenario.theta0[None],
                                       scenario.dest[None], scenario.steps, scenario.params,
                                       PaperLaw(), None, world)  # fmt: skip
    trace = simulate(scenario, PaperLaw())
    assert nonfinite[0] == (trace.status == "nonfinite") and not nonfinite[0]
    ours, theirs = signals.run(0), signals_from_trace(trace).run(0)
    assert list(ours) == list(theirs)
    for name in theirs:
        np.testing.assert_allclose(ours[name], theirs[name], rtol=0, atol=1e-9, err_msg=name)
    prop = RequirementProperty(spec=parse_spec("always(gap >= 1) and always(range_rate >= -2)"))
    kernel_margin = prop.scenario_margin(scenario, PaperLaw()).value
    np.testing.assert_allclose(kernel_margin, prop.trace_margin(trace).value, rtol=0, atol=1e-9)
