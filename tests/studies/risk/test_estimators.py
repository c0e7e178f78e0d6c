"""The estimators: budgets kept, honest bounds, determinism, and agreement with a recorded run.

``reference.json`` holds crude Monte Carlo runs of at least 100/p simulations, each with the
command that made it; the rare-event estimates must agree with them within their intervals.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fovca_verify.campaigns.runner import EvalSpec, ExecutorChoice, Pool, Runner
from fovca_verify.findings.counterexample import Counterexample, replay
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.search.encounters import default_model, model_from_spec
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.spaces import make_space
from fovca_verify.search.tasks import InProcessRunner
from fovca_verify.studies.risk import study as risk
from fovca_verify.studies.risk.estimators import clopper_pearson, crude
from fovca_verify.studies.risk.events import Event
from fovca_verify.studies.risk.sobol import sobol_indices

REFERENCE = json.loads((Path(__file__).parent / "reference.json").read_text())
WEAK = MUTANTS["weak-avoidance"]


def test_each_reference_run_has_its_command_and_enough_simulations():
    for ref in REFERENCE.values():
        assert ref["command"].startswith("fovca risk ") and "--estimator crude" in ref["command"]
        assert ref["simulations"] >= 100 / ref["probability"]
        assert ref["failures"] == round(ref["probability"] * ref["simulations"])


@pytest.mark.parametrize("text", ["gap<0", "separation", "closest-gap<abc", "closest-gap<inf"])
def test_a_bad_event_is_refused_in_one_line(text):
    with pytest.raises(ValueError, match=r"^event ") as info:
        Event.parse(text)
    assert "\n" not in str(info.value)


def test_clopper_pearson_and_the_rule_of_three():
    low, high = clopper_pearson(0, 1000)
    assert low == 0 and 0.0036 < high < 0.0037  # two-sided; the one-sided 95% bound is 3/n
    low, high = clopper_pearson(50, 1000)
    assert low < 0.05 < high


def test_crude_is_the_same_in_process_and_on_a_pool(risk_config):
    cfg = risk_config("closest-gap<0.5", "crude", 1200, seed=5)
    space, law = cfg.model.space, cfg.controller
    serial = InProcessRunner(Evaluator(space, law, "separation"))
    here, margins = crude(cfg.model, cfg.event, serial, cfg.budget, cfg.seed)
    with Pool(ExecutorChoice("processes", 2)) as pool:
        runner = Runner(EvalSpec(space, law, "separation"), pool)
        there, margins2 = crude(cfg.model, cfg.event, runner, cfg.budget, cfg.seed)
    assert here == there and np.array_equal(margins, margins2)


def test_crude_without_a_failure_gives_the_bound_not_zero(risk_config):
    result = risk.estimate(risk_config("separation<0", "crude", 600, mutant=None))
    e = result.estimate
    assert e.failures == 0 and e.upper_bound == pytest.approx(3 / 600)
    assert result.design_x is None and risk.counterexample(result) is None
    assert "no failure in 600 simulations: P <= 0.005" in risk.fmt_probability(e)


@pytest.mark.parametrize("estimator", ["subset", "nais", "ce-is"])
def test_an_unreached_event_gives_no_estimate_and_the_budget_holds(estimator, risk_config):
    """On the paper's law nothing under Fig. 5 comes near a collision: no estimate, not a tiny
    one (the evidence of 'rare' is absent, so the status drops)."""
    result = risk.estimate(risk_config("separation<0", estimator, 1500, mutant=None))
    e = result.estimate
    assert e.probability is None and "not reached" in e.note
    assert e.simulations <= 1500
    assert e.levels and min(x for x, _ in e.levels) > 1.0  # it got closer, not there


def test_the_paper_law_curve_is_extrapolated_and_marked_so(risk_config):
    result = risk.estimate(risk_config("closest-gap<0", "subset", 1500, mutant=None))
    curve = result.curve
    assert curve is not None and curve.extrapolated is not None
    assert "not an estimate" in curve.to_dict()["extrapolation_note"]
    assert "extrapolation, not an estimate" in risk.markdown(result)


@pytest.mark.parametrize("seed", [0, 1])
def test_subset_agrees_with_the_reference_on_a_cheap_event(seed, risk_config):
    ref = REFERENCE["min_gap_0.5"]
    result = risk.estimate(risk_config(ref["event"], "subset", 2500, seed))
    e = result.estimate
    assert e.simulations <= 2500 and e.interval is not None and e.probability is not None
    assert e.interval[0] <= ref["probability"] <= e.interval[1]
    assert math.isclose(e.probability, ref["probability"], rel_tol=0.5)


def test_a_fault_that_is_not_planted_breaks_the_agreement(risk_config):
    """The check can fail: the paper's law has no failure of the cheap event at all."""
    ref = REFERENCE["min_gap_0.5"]
    e = risk.estimate(risk_config(ref["event"], "subset", 2500, 0, mutant=None)).estimate
    assert e.probability is None or (
        e.interval is not None and not e.interval[0] <= ref["probability"] <= e.interval[1]
    )


@pytest.mark.slow
def test_the_design_point_replays_as_a_collision(tmp_path, risk_config):
    result = risk.estimate(risk_config("separation<0", "subset", 10_000))
    files = risk.write(result, tmp_path)
    cx = Counterexample.load(tmp_path / files["design_point"])
    assert cx.search["method"] == "risk-subset" and cx.mutant == "weak-avoidance"
    design_margin = result.estimate.design_margin
    assert cx.margin < 0 and design_margin is not None and design_margin < 0
    assert replay(cx).value == pytest.approx(cx.margin, abs=1e-9)
    saved = json.loads((tmp_path / "risk.json").read_text())
    assert saved["model"]["name"] == "fig5" and saved["resumable"] is False


def test_a_design_point_that_is_no_violation_writes_no_counterexample(tmp_path, risk_config):
    result = risk.estimate(risk_config("closest-gap<0.5", "subset", 2500))
    design_margin = result.estimate.design_margin
    assert result.design_x is not None and design_margin is not None and 0 <= design_margin < 0.5
    assert "design_point" not in risk.write(result, tmp_path)
    assert json.loads((tmp_path / "risk.json").read_text())["design_point_x"] == result.design_x


def test_the_risk_ratio_uses_the_same_encounters(risk_config):
    cfg = risk_config("closest-gap<0.5", "crude", 1000)
    result = risk.with_ratios(risk.estimate(cfg), {"none": None})
    none = result.ratios["none"]
    failures, probability = result.estimate.failures, result.estimate.probability
    assert failures is not None and probability is not None
    assert none["reference"]["failures"] > failures > 0
    expected = probability / none["reference_probability"]
    assert none["ratio"] == pytest.approx(expected)


def test_sobol_indices_see_which_input_drives_the_gap():
    space = make_space("fig5")
    full = sobol_indices(default_model(space), PaperLaw(), 400, 0)
    assert full["simulations"] == 400 * 5
    assert full["inputs"]["e"]["total"] > 0.4  # the track offset drives the margin
    # pin e down to a sliver: its share must drop (the test can fail)
    pinned = model_from_spec(space, {"marginals": {"e": {"uniform": [0.495, 0.505]}}})
    narrow = sobol_indices(pinned, PaperLaw(), 400, 0)
    assert narrow["inputs"]["e"]["total"] < 0.15 < narrow["inputs"]["h"]["total"]


def test_sobol_refuses_dependent_inputs():
    space = make_space("fig5")
    corr = {"copula": {"normal": [[1, 0.5, 0], [0.5, 1, 0], [0, 0, 1]]}}
    with pytest.raises(ValueError, match=r"^sobol: .*independent inputs"):
        sobol_indices(model_from_spec(space, corr), PaperLaw(), 10, 0)


def test_subset_is_deterministic_for_a_seed(risk_config):
    one = risk.estimate(risk_config("closest-gap<0.5", "subset", 1000, seed=7)).estimate
    two = risk.estimate(risk_config("closest-gap<0.5", "subset", 1000, seed=7)).estimate
    other = risk.estimate(risk_config("closest-gap<0.5", "subset", 1000, seed=8)).estimate
    assert one == two and one.probability != other.probability


def test_form_says_when_its_design_point_is_off_the_limit_state(risk_config):
    """The margin is not smooth: FORM's optimiser ends off the limit state, and says so
    instead of giving Phi(-beta) of a wrong point."""
    e = risk.estimate(risk_config("closest-gap<0.5", "form", 600)).estimate
    assert e.probability is None and e.note.startswith("FORM failed")
    assert e.simulations <= 601  # the budget, and nothing after a failure
