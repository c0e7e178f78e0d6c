"""A run that goes non-finite is a finding of kind ``numerical-fault``, never a pass."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fovca_verify.engines.kernel import STATUS_NONFINITE, simulate_batch
from fovca_verify.engines.properties import PROPERTIES, Margin, batch_margins, trace_margins
from fovca_verify.engines.reference import simulate
from fovca_verify.findings.counterexample import Counterexample, CounterexampleError
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import Scenario
from fovca_verify.search.evaluate import BIG, Evaluator, ranked, scenario_margins
from fovca_verify.search.falsifiers import SearchOutcome
from fovca_verify.search.shrink import shrink
from fovca_verify.search.spaces import PairSpace

HERE = Path(__file__).parent
HUGE = Params(K_avoid=1e308)
"""Valid parameters under which the law overflows: ``K_avoid / (d^2 ||q_i - q_j||)`` is inf
at a small gap, and ``inf * 0`` (an aircraft straight above the other) is NaN."""
STACKED = Scenario(np.array([[0, 0, 0], [0, 0, 2.001]]), np.array([0.0, 0.0]),
                   np.array([[100, 0, 0], [100, 0, 2.001]]), 50, HUGE)  # fmt: skip


def test_the_kernel_reports_a_nonfinite_run_with_nan_margins():
    s = STACKED
    result = simulate_batch(s.q0[None], s.theta0[None], s.dest[None], s.steps, s.params)
    assert result.status[0] == STATUS_NONFINITE
    assert np.all(np.isnan(result.margins[0]))  # before the fix: a passing gap of 0.001
    for margin in batch_margins(result, 0).values():
        assert margin.violated and margin.kind == "numerical-fault"


def test_the_generic_engine_agrees_with_the_kernel_on_the_planted_parameters():
    with np.errstate(all="ignore"):
        trace = simulate(STACKED, PaperLaw())
    assert trace.fault is not None
    assert trace.status == "nonfinite" and "non-finite u=[nan, nan]" in trace.fault
    for margin in trace_margins(trace).values():
        assert math.isnan(margin.value) and margin.violated
    assert scenario_margins(STACKED, PaperLaw())["separation"].kind == "numerical-fault"


@pytest.mark.parametrize("tolerance", [0.0, 1e-9])
def test_a_nan_margin_is_never_not_violated(tolerance):
    nan = Margin("separation", math.nan, 0.0, None, tolerance)
    assert nan.violated and nan.applied and nan.kind == "numerical-fault"
    assert nan.to_dict()["margin"] is None and nan.to_dict()["kind"] == "numerical-fault"
    assert not Margin("separation", 0.5, tolerance=tolerance).violated
    assert not Margin("separation", math.inf, tolerance=tolerance).violated


def test_the_evaluator_and_the_search_count_a_nan_as_a_finding():
    evaluator = Evaluator(PairSpace(), PaperLaw(), "separation")
    margins = np.array([3.0, math.nan, -0.5, math.inf])
    assert evaluator.violated_mask(margins).tolist() == [False, True, True, False]
    assert ranked(margins).tolist() == [3.0, -BIG, -0.5, BIG]
    out = SearchOutcome("random", 0)
    out.record(evaluator, np.eye(4), margins)
    assert out.violations == 2 and out.numerical_faults == 1
    assert out.first_counterexample_at == 1 and math.isnan(out.best_margin)
    assert out.best_index == 1  # a numerical fault ranks below every margin
    again = SearchOutcome.from_dict(json.loads(json.dumps(out.to_dict())))
    assert again.numerical_faults == 1 and math.isnan(again.best_margin)


class _FaultyEvaluator(Evaluator):
    """The margin is NaN where x[0] > 0.3 (a planted numerical fault), else x[0]."""

    def __call__(self, x):
        x = np.atleast_2d(x)
        self.simulations += len(x)
        return np.where(x[:, 0] > 0.3, math.nan, x[:, 0])


def test_a_numerical_fault_shrinks_to_points_that_still_go_nonfinite():
    evaluator = _FaultyEvaluator(PairSpace(), PaperLaw(), "separation")
    x, margin = shrink(evaluator, np.full(evaluator.dim, 0.9))
    assert math.isnan(margin) and x[0] > 0.3
    assert x[0] == 0.5 and np.all(x[1:] == 0.5)  # simpler, and still a fault


def test_a_numerical_fault_counterexample_round_trips(tmp_path):
    cx = Counterexample("separation", math.nan, STACKED, {"law": {"kind": "paper"}})
    path = cx.save(tmp_path / "cx.json", plot=False)
    data = json.loads(path.read_text())
    assert data["kind"] == "numerical-fault" and data["margin"] is None
    back = Counterexample.load(path)
    assert back.kind == "numerical-fault" and math.isnan(back.margin)
    data["margin"] = 0.5
    with pytest.raises(CounterexampleError, match=r"'margin': 0\.5 must be null"):
        Counterexample.from_dict(data)
    data["kind"], data["margin"] = "violation", None
    with pytest.raises(CounterexampleError, match="'margin': None is not a finite number"):
        Counterexample.from_dict(data)
    data["kind"] = "glitch"
    with pytest.raises(CounterexampleError, match="field 'kind': 'glitch'"):
        Counterexample.from_dict(data)
    del data["kind"]
    data["margin"] = -0.1  # an old file without a kind is a violation
    assert Counterexample.from_dict(data).kind == "violation"


@pytest.mark.parametrize("prop", list(PROPERTIES))
def test_every_property_of_a_nonfinite_run_is_a_fault(prop):
    margin = scenario_margins(STACKED, PaperLaw())[prop]
    assert margin.violated and margin.kind == "numerical-fault"


def test_fuzz_on_workers_writes_numerical_faults_of_a_controller_going_nan(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "fovca_verify", "fuzz", "--controller",
         "user_laws:nan_when_close", "--budget", "8", "--workers", "2", "--method", "random",
         "--max-gap", "3.5", "--max-reports", "1", "--no-triage", "--out", str(tmp_path)],
        cwd=HERE, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert run.returncode == 1, run.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["numerical_faults"] == summary["violations"] == 8  # every start is close
    assert summary["findings"][0]["kind"] == "numerical-fault"
    assert "numerical faults" in (tmp_path / "summary.md").read_text()
