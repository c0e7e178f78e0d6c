"""Quality: the search really finds planted faults (and does not cry wolf on the paper's law)."""

import pytest

from fovca_verify import PaperLaw
from fovca_verify.mutants import MUTANTS
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.falsifiers import DEFAULT_FALSIFIER, run_falsifier
from fovca_verify.search.spaces import PairSpace
from fovca_verify.selftest import hunt

QUALITY_BUDGET = 5000
"""The default falsifier kills every killable mutant within this many simulations (seeds 0-2).
Measured medians (``fovca mutants``) are far below it; see the README's mutant table."""

KILLABLE = [name for name, m in MUTANTS.items() if m.killable]


@pytest.mark.parametrize("name", KILLABLE)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_default_falsifier_kills_each_killable_mutant(name, seed):
    first = hunt(MUTANTS[name], DEFAULT_FALSIFIER, QUALITY_BUDGET, seed)
    assert first is not None, f"{DEFAULT_FALSIFIER} missed {name} in {QUALITY_BUDGET} simulations"


@pytest.mark.parametrize("name", ["printed-eq3", "no-saturation-blind", "yaw-gain-pi"])
def test_hypothesis_falsifier_kills_mutants(name):
    assert hunt(MUTANTS[name], "hypothesis", 2000, seed=0) is not None


@pytest.mark.parametrize("method", ["de", "random"])
def test_other_falsifiers_kill_an_easy_mutant(method):
    assert hunt(MUTANTS["printed-eq3"], method, 3000, seed=0) is not None


def test_no_false_alarm_on_the_paper_law():
    for prop in ["separation", "blind-approach", "turn-bound", "input-bounds"]:
        evaluator = Evaluator(PairSpace(), PaperLaw(), prop)
        outcome = run_falsifier(DEFAULT_FALSIFIER, evaluator, 2000, seed=0)
        assert not outcome.found, (prop, outcome.best_margin)


def test_searches_are_pure_functions_of_seed():
    a = run_falsifier("cem", Evaluator(PairSpace(), PaperLaw(), "separation"), 600, seed=3)
    b = run_falsifier("cem", Evaluator(PairSpace(), PaperLaw(), "separation"), 600, seed=3)
    assert a.best_margin == b.best_margin and a.history == b.history
