"""Each registered falsifier: deterministic, within its budget, and it finds a planted fault."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

from fovca_verify.model.law import PaperLaw
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.falsifiers import FALSIFIERS, run_falsifier
from fovca_verify.search.outcome import SearchOutcome
from fovca_verify.search.spaces import PairSpace

METHODS = ["cem", "hypothesis", "de", "random", "auto"]


def test_the_registry_lists_the_five_falsifiers_in_cli_order():
    assert list(FALSIFIERS) == METHODS
    assert {name: f.resumable for name, f in FALSIFIERS.items()} == {
        "cem": True,
        "hypothesis": True,
        "de": False,
        "random": True,
        "auto": True,
    }


@pytest.mark.parametrize("method", METHODS)
def test_same_seed_same_outcome_on_the_kernel(method):
    def run(seed: int) -> dict:
        evaluator = Evaluator(PairSpace(steps=60), PaperLaw(), "separation")
        outcome = run_falsifier(method, evaluator, 120, seed)
        assert evaluator.simulations == outcome.simulations
        return outcome.to_dict()

    first = run(4)
    assert first == run(4)
    assert first["method"] == method
    assert first["best_x"] != run(5)["best_x"]  # the seed matters


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("budget", [37, 300])
def test_the_budget_is_spent_and_never_exceeded(method, budget, planted, planted_runner):
    evaluator = planted()
    outcome = run_falsifier(method, evaluator, budget, 0, runner=planted_runner(workers=3))
    assert outcome.simulations <= budget
    assert evaluator.simulations == outcome.simulations
    if method != "de":  # scipy ends on its own terms (a whole generation that fits no more)
        assert outcome.simulations == budget
    assert outcome.history[-1][0] == outcome.simulations


@pytest.mark.parametrize("method", METHODS)
def test_finds_the_planted_fault_and_stops_at_the_first(method, planted, planted_runner):
    evaluator = planted()
    outcome = run_falsifier(method, evaluator, 4000, 1, stop_at_first=True, runner=planted_runner())
    assert outcome.found, f"{method} missed a fault of 1 % of the cube"
    assert outcome.best_x is not None
    assert outcome.best_margin < 0 and evaluator(outcome.best_x[None])[0] == outcome.best_margin
    first = outcome.first_counterexample_at
    assert first == outcome.counterexamples[0][0] and first < outcome.simulations < 4000
    assert outcome.violations >= len(outcome.counterexamples) >= 1
    assert all(m < 0 for _, _, m in outcome.counterexamples)


class Safe(Evaluator):
    """Every point passes with margin 1."""

    def __init__(self) -> None:
        super().__init__(PairSpace(), PaperLaw(), "separation")

    def __call__(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        self.simulations += len(x)
        return np.ones(len(x))


@pytest.mark.parametrize("method", METHODS)
def test_a_search_on_a_safe_problem_reports_nothing(method, planted_runner):
    outcome = run_falsifier(method, Safe(), 60, 0, runner=planted_runner(evaluator=Safe))
    assert not outcome.found and outcome.first_counterexample_at is None
    assert outcome.best_margin == 1.0 and outcome.counterexamples == []
    assert outcome.violations == 0


@pytest.mark.parametrize("method", METHODS)
def test_the_outcome_does_not_depend_on_the_workers(method, planted, planted_runner):
    one, three = planted_runner(workers=1), planted_runner(workers=3)
    a = run_falsifier(method, planted(), 700, 2, runner=one)
    b = run_falsifier(method, planted(), 700, 2, runner=three)
    assert a.to_dict() == b.to_dict()
    if method in ("cem", "de", "auto"):  # the driver's generations: one task per worker
        assert len(three.tasks) > len(one.tasks)


@pytest.mark.parametrize("method", [m for m in METHODS if FALSIFIERS[m].resumable])
def test_a_resumed_search_ends_where_an_uninterrupted_one_does(method, planted, planted_runner):
    whole = run_falsifier(method, planted(), 1500, 6, batch=100, runner=planted_runner())
    saved: list[str] = []

    class KilledError(Exception):
        pass

    def checkpoint(outcome: SearchOutcome, state: dict) -> None:
        saved.append(json.dumps([outcome.to_dict(), state]))
        if len(saved) == 3:
            raise KilledError

    with pytest.raises(KilledError):
        run_falsifier(
            method, planted(), 1500, 6, batch=100, runner=planted_runner(), checkpoint=checkpoint
        )
    data, state = json.loads(saved[-1])
    assert 0 < data["simulations"] < 1500
    resume = (SearchOutcome.from_dict(data), state)
    runner = planted_runner()
    resumed = run_falsifier(method, planted(), 1500, 6, batch=100, runner=runner, resume=resume)
    assert runner.tasks[0].start == data["simulations"]  # nothing run twice
    assert resumed.to_dict() == whole.to_dict()


def test_a_falsifier_that_is_not_resumable_gets_no_checkpoint(planted, planted_runner):
    calls: list[int] = []
    stale = SearchOutcome("de", 0, simulations=999)
    outcome = run_falsifier(
        "de",
        planted(),
        200,
        0,
        runner=planted_runner(),
        checkpoint=lambda o, s: calls.append(o.simulations),
        resume=(stale, {}),
    )
    assert calls == [] and outcome is not stale and 0 < outcome.simulations <= 200


@pytest.mark.parametrize("method", ["cem", "de", "auto"])
def test_the_optimisers_descend_to_a_fault_random_search_cannot_find(
    method, planted, planted_runner
):
    Planted: Any = planted  # the fixture's class: mypy takes no variable as a base class

    class Small(Planted):
        half_width = 0.12  # the fault is 3e-6 of the cube: out of reach of 4000 random points

    def hunt(m: str) -> SearchOutcome:
        runner = planted_runner(evaluator=Small)
        return run_falsifier(m, Small(), 4000, 0, stop_at_first=True, runner=runner)

    assert not hunt("random").found
    found = hunt(method)
    assert found.found and found.first_counterexample_at is not None
    assert found.first_counterexample_at < 2000
