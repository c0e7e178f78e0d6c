"""Quality: the search really finds planted faults (and does not cry wolf on the paper's law).

A kill counts per tier: *as simulated* (what the search sees), and *confirmed real* in sampled
data or continuous time (:func:`fovca_verify.findings.triage.confirm`). A mutant whose kills
are only time-step artefacts (``Mutant.real`` false) is held to that too, and one whose kills
are mixed (``None``) to confirmations in sampled data only, so neither count can drift.
"""

import numpy as np
import pytest

from fovca_verify import PaperLaw
from fovca_verify.engines.kernel import kernel_commands
from fovca_verify.model.law import heading_error
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.model.params import Params
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.falsifiers import DEFAULT_FALSIFIER, run_falsifier
from fovca_verify.search.spaces import PairSpace
from fovca_verify.studies.selftest import hunt

QUALITY_BUDGET = 5000
"""The default falsifier kills every killable mutant within this many simulations (seeds 0-2).
Measured medians (``fovca mutants``) are far below it; see the mutants table in docs/fuzzing.md."""

KILLABLE = [name for name, m in MUTANTS.items() if m.killable]


@pytest.mark.parametrize("name", KILLABLE)
# one seed per mutant by default; the other two with -m slow
@pytest.mark.parametrize("seed", [0, *(pytest.param(s, marks=pytest.mark.slow) for s in (1, 2))])
def test_default_falsifier_kills_each_killable_mutant_in_the_tiers_it_claims(name, seed):
    kill = hunt(MUTANTS[name], DEFAULT_FALSIFIER, QUALITY_BUDGET, seed)
    assert kill.first is not None, f"{DEFAULT_FALSIFIER} missed {name} in {QUALITY_BUDGET} sims"
    real = MUTANTS[name].real
    if real:
        assert kill.real_in in ("sampled_data", "continuous"), f"{name}: not confirmed real"
    elif real is False:
        assert kill.real_in is None, f"{name}: now confirmed in {kill.real_in}; update Mutant"
    else:  # mixed: a confirmation is in sampled data, never in continuous time
        assert kill.real_in in (None, "sampled_data"), f"{name}: confirmed in {kill.real_in}"


@pytest.mark.parametrize("name", ["printed-eq3", "no-saturation-blind", "yaw-gain-pi"])
def test_hypothesis_falsifier_kills_mutants(name):
    kill = hunt(MUTANTS[name], "hypothesis", 2000, seed=0)
    assert kill.first is not None and kill.real_in is not None


@pytest.mark.parametrize("method", ["de", "random"])
def test_other_falsifiers_kill_an_easy_mutant(method):
    kill = hunt(MUTANTS["printed-eq3"], method, 3000, seed=0)
    assert kill.first is not None and kill.real_in is not None


def test_the_surviving_mutant_is_not_equivalent():
    """``no-heading-wrap`` survives the searches, but it is not an equivalent mutant: where the
    raw heading error passes -pi its yaw command turns the long way."""
    m = MUTANTS["no-heading-wrap"]
    assert not m.killable and "not an equivalent mutant" in m.why
    q = np.array([[0.0, 0.0, 0.0], [200.0, 0.0, 0.0]])  # 200 apart: nothing sensed
    theta = np.array([3.0, 0.0])
    dest = np.array([[-100.0, -1.0, 0.0], [300.0, 0.0, 0.0]])  # target heading about -pi
    assert abs(heading_error(-(q - dest), theta, wrap=False)[0]) > np.pi
    paper = kernel_commands(q, theta, dest, Params(), PaperLaw())
    mutant = kernel_commands(q, theta, dest, Params(), m.law)
    assert paper.u[0] > 0 > mutant.u[0]  # the short way left, the long way right


def test_no_false_alarm_on_the_paper_law():
    for prop in ["separation", "blind-approach", "turn-bound", "input-bounds"]:
        evaluator = Evaluator(PairSpace(), PaperLaw(), prop)
        outcome = run_falsifier(DEFAULT_FALSIFIER, evaluator, 2000, seed=0)
        assert not outcome.found, (prop, outcome.best_margin)


def test_searches_are_pure_functions_of_seed():
    a = run_falsifier("cem", Evaluator(PairSpace(), PaperLaw(), "separation"), 600, seed=3)
    b = run_falsifier("cem", Evaluator(PairSpace(), PaperLaw(), "separation"), 600, seed=3)
    assert a.best_margin == b.best_margin and a.history == b.history
