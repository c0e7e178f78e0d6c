"""Triage of a user's requirement (an STL spec, a Python requirement): the same three tiers and
the same rule for ``real`` as the built-in properties, the requirement re-evaluated on each
tier's own samples (issue 25)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from triage_runs import HEAD_ON, straight, straight_then_nan

from fovca_verify.campaigns.fuzz import FuzzConfig, make_counterexample
from fovca_verify.findings.counterexample import Counterexample
from fovca_verify.findings.triage import is_real, triage
from fovca_verify.findings.triage_record import TierStatus, Triage
from fovca_verify.model.loading import controller_from_spec
from fovca_verify.requirements.property import RequirementProperty
from fovca_verify.requirements.python import PythonRequirement, requirement
from fovca_verify.requirements.stl import parse_spec
from fovca_verify.search.spaces import PairSpace

CORPUS = Path(__file__).parents[2] / "fuzz" / "corpus"
CLOSE = replace(HEAD_ON, q0=np.array([[-5.0, 0, 0], [5.0, 0, 0]]), steps=200)
"""Flown straight, the pair touches at t = (10 - 2) / (2 * 0.5) = 8 s of a 10 s horizon."""


def spec(text: str) -> RequirementProperty:
    return RequirementProperty(spec=parse_spec(text))


def python(function, name: str = "tests.findings:req") -> RequirementProperty:
    return RequirementProperty(python=PythonRequirement(function, name))


@requirement
def keeps_apart(signals):
    """``always(gap >= 1.25)`` in Python."""
    return float(np.min(signals["gap"]) - 1.25)


@requirement
def counts_samples(signals):
    """A user's slip: "the second sample comes before 0.04 s" reads the sampling, not the run
    (violated at dt = 0.05, holds on any grid finer than 0.04 s)."""
    return float(0.04 - signals["time"][1])


@requirement
def breaks_on_long_runs(signals):
    """Fine on the search's runs (at most 201 samples), raises on a refined one."""
    if len(signals["gap"]) > 201:
        raise IndexError("expected at most 201 samples")
    return float(np.min(signals["gap"]) - 1.25)


@requirement
def nan_on_long_runs(signals):
    return float(np.min(signals["gap"]) - 1.25) if len(signals["gap"]) <= 201 else math.nan


def test_a_spec_collision_is_real_and_a_python_twin_gives_the_same_tiers():
    result = triage(CLOSE, straight, spec("always(gap >= 1.25)"))
    assert result.real_in == ["as_simulated", "sampled_data", "continuous"]
    assert result.verdict == "real: violated in sampled data and in continuous time"
    assert result.persists_at_finer_steps and is_real(result)
    assert "spec read on its samples every dt/64" in str(result.sampled_data.method)
    assert result.sampled_data.closest_approach is None  # a spec reads samples only
    twin = triage(CLOSE, straight, python(keeps_apart))
    for name, tier in result.tiers.items():  # the same margin, so the same tiers
        assert twin.tiers[name].status == tier.status
        assert twin.tiers[name].margin == pytest.approx(tier.margin, abs=1e-12), name
    assert Triage.from_dict(result.to_dict()) == result


def test_the_coarse_dt_artefact_is_no_longer_real_when_the_spec_asks_for_less():
    """The corpus's ``dt = 1 s`` finding: ``gap >= 0.5`` fails in every tier (real), ``gap >= 0``
    only at the coarse samples (a time-step artefact); the finer steps drift with dt."""
    cx = Counterexample.load(CORPUS / "coarse-dt.json")
    law = controller_from_spec(cx.controller)
    strict = triage(cx.scenario, law, spec("always(gap >= 0.5)"))
    assert strict.is_real and strict.verdict.startswith("real: violated in sampled data")
    loose = triage(cx.scenario, law, spec("always(gap >= 0)"))
    assert loose.as_simulated.status is TierStatus.VIOLATED
    assert loose.sampled_data.status is loose.continuous.status is TierStatus.NOT_VIOLATED
    assert not loose.is_real and loose.verdict.startswith("time-step artefact")
    first = loose.finer_steps[0]
    assert first.violated is False and first.margin is not None and first.margin > 0
    # the margins per tier are those of the looser spec shifted by 0.5: the same samples
    for name in ("sampled_data", "continuous"):
        a, b = strict.tiers[name].margin, loose.tiers[name].margin
        assert a is not None and b is not None and b - a == pytest.approx(0.5)


def test_a_requirement_that_reads_the_sampling_is_not_shown_real():
    full = triage(CLOSE, straight, python(counts_samples))
    assert full.as_simulated.status is TierStatus.VIOLATED
    # both refined runs end at contact (8 s) holding it: what was flown is not the horizon
    for tier in (full.sampled_data, full.continuous):
        assert tier.status is TierStatus.INCONCLUSIVE and "stopped at contact" in str(tier.reason)
    assert not full.is_real and full.verdict.startswith("inconclusive: violated as simulated")
    assert not any(f.violated for f in full.finer_steps)
    early = triage(replace(CLOSE, steps=100), straight, python(counts_samples))  # 5 s: no contact
    assert early.verdict.startswith("time-step artefact") and not early.is_real


@pytest.mark.parametrize("function, said", [(breaks_on_long_runs, "raised IndexError"),
                                            (nan_on_long_runs, "margin is NaN")])  # fmt: skip
def test_a_requirement_failing_on_the_refined_runs_leaves_them_inconclusive(function, said):
    result = triage(CLOSE, straight, python(function))
    assert result.as_simulated.status is TierStatus.VIOLATED
    for tier in (result.sampled_data, result.continuous):
        assert tier.status is TierStatus.INCONCLUSIVE and said in str(tier.reason), tier
    assert not result.is_real
    if function is breaks_on_long_runs:  # no margin at a finer step: not shown violated
        assert all(f.margin is None and not f.violated for f in result.finer_steps)
        assert "raised IndexError" in str(result.finer_steps[0].reason)
    assert Triage.from_dict(result.to_dict()) == result


def test_a_non_finite_run_is_a_numerical_fault_of_the_requirement_too():
    result = triage(CLOSE, straight_then_nan, python(keeps_apart))
    assert result.kind == "numerical-fault" and not result.is_real
    assert result.verdict.startswith("numerical fault: the margin is NaN")
    assert result.as_simulated.status is TierStatus.INCONCLUSIVE


def test_a_requirement_campaign_config_triages_its_findings():
    """What ``fovca fuzz --spec`` now builds: triage on, the finding's record triaged."""
    prop = spec("always(gap >= 1.25)")
    config = FuzzConfig(
        space=PairSpace(steps=400), controller=straight,
        controller_spec={"import": "tests.findings.test_triage:straight"}, property=prop,
    )  # fmt: skip
    assert config.triage
    x = np.full(config.space.dim, 0.5)
    cx = make_counterexample(config, 7, x, (CLOSE, prop.scenario_margin(CLOSE, straight)))
    assert cx.property_name == "spec" and cx.triage is not None
    assert cx.triage["verdict"] == "real: violated in sampled data and in continuous time"
    assert is_real(cx.triage) is True
