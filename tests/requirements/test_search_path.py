"""A requirement on the search path (issue 25): recorded batches against the generic engine."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from fovca_verify.engines.reference import simulate
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.scenarios import example
from fovca_verify.requirements.property import RequirementProperty
from fovca_verify.requirements.python import load_requirement
from fovca_verify.requirements.record import batch_signals
from fovca_verify.requirements.signals import signals_from_trace
from fovca_verify.requirements.stl import parse_spec
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.spaces import make_space

sys.path.insert(0, str(Path(__file__).parents[1] / "engines"))  # the compiled test laws
from compiled_laws import nan_after_ten_seconds, straight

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
    assert figures["spec_max_abs_difference"] <= 1e-9
    assert "16 recorded pair-space traces of 1200 samples" in figures["spec_workload"]
