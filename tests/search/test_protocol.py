"""The falsifier protocol: a falsifier registered in one place runs everywhere by its name."""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

from fovca_verify.campaigns.fuzz import FuzzConfig, fuzz
from fovca_verify.cli import build_parser
from fovca_verify.errors import InputError
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.loading import controller_spec
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.outcome import SearchOutcome
from fovca_verify.search.protocol import (
    FALSIFIERS,
    SearchContext,
    get_falsifier,
    register,
    run_falsifier,
)
from fovca_verify.search.spaces import PairSpace
from fovca_verify.search.tasks import Task, margins_of


@dataclass(frozen=True)
class Diagonal:
    """Point ``k`` of a search of budget ``n``: every coordinate ``(k + 0.5) / n``."""

    n: int

    def evaluate(self, evaluator: Evaluator, task: Task) -> tuple[np.ndarray, np.ndarray]:
        u = (np.arange(task.start, task.stop) + 0.5) / self.n
        x = np.repeat(u[:, None], evaluator.space.dim, axis=1)
        return x, margins_of(evaluator, x)


@dataclass(frozen=True)
class Toy:
    """A toy falsifier: the cube's diagonal in tasks of 16, through whatever runner it is given."""

    name: str = "toy"
    resumable: bool = False
    contexts: list[SearchContext] = field(default_factory=list, compare=False)

    def run(self, evaluator: Evaluator, context: SearchContext) -> SearchOutcome:
        self.contexts.append(context)
        out = SearchOutcome(self.name, context.seed)
        starts = range(0, context.budget, 16)
        tasks = (
            Task(k, min(k + 16, context.budget), context.seed, Diagonal(context.budget))
            for k in starts
        )
        for result in context.task_runner(evaluator).run(tasks):
            evaluator.simulations += len(result.x)
            out.record(evaluator, result.x, result.margins)
            context.progress(out, context.budget)
        return out


@pytest.fixture
def toy() -> Iterator[Toy]:
    falsifier = Toy()
    register(falsifier)  # the one place a falsifier is added
    try:
        yield falsifier
    finally:
        del FALSIFIERS["toy"]


def test_a_registered_toy_falsifier_runs_through_fuzz(toy, tmp_path):
    config = FuzzConfig(
        space=PairSpace(steps=80),
        controller=PaperLaw(),
        controller_spec=controller_spec(PaperLaw()),
        method="toy",
        budget=40,
        seed=2,
        max_reports=1,
    )
    summary = fuzz(config, tmp_path).to_dict()
    assert summary["method"] == "toy" and summary["simulations"] == 40
    assert summary["execution"]["tasks"] == 3  # 16 + 16 + 8: the campaign's runner ran them
    evaluator = Evaluator(config.space, config.controller, "separation")
    diagonal = (np.arange(40) + 0.5) / 40
    margins = evaluator(np.repeat(diagonal[:, None], config.space.dim, axis=1))
    assert summary["best_margin"] == pytest.approx(float(margins.min()), abs=0, rel=0)
    checkpoint = json.loads((tmp_path / "checkpoint.json").read_text())
    assert checkpoint["complete"] and checkpoint["outcome"]["method"] == "toy"


def test_the_cli_choices_read_the_registry(toy, cli):
    parser = build_parser()
    assert parser.parse_args(["fuzz", "--method", "toy", "--out", "x"]).method == "toy"
    assert parser.parse_args(["mutants", "--method", "toy"]).method == ["toy"]
    code, _, err = cli("fuzz", "--method", "nope", "--out", "x")
    assert code == 2 and "'toy'" in err, err


def test_the_cli_choices_without_the_toy(cli):
    code, _, err = cli("fuzz", "--method", "toy", "--out", "x")
    assert code == 2 and "invalid choice: 'toy'" in err, err


def test_a_falsifier_that_is_not_resumable_gets_no_checkpoint_and_no_resume(toy, planted):
    saved: list[int] = []
    stale = (SearchOutcome("toy", 0, simulations=999), {"mean": [0.5]})
    outcome = run_falsifier(
        "toy",
        planted(),
        32,
        0,
        checkpoint=lambda o, s: saved.append(1),
        resume=stale,
        stop_at_first=True,
    )
    context = toy.contexts[-1]
    assert context.resume is None and context.stop_at_first and context.budget == 32
    context.checkpoint(outcome, {})
    assert saved == []  # the campaign's checkpoint was not handed over
    assert outcome.elapsed > 0 and outcome.simulations == 32


def test_a_resumable_falsifier_gets_the_campaign_hooks(toy, planted):
    FALSIFIERS["toy"] = Toy(resumable=True)
    saved: list[int] = []
    stale: tuple[SearchOutcome, dict[str, Any]] = (SearchOutcome("toy", 0), {})
    run_falsifier("toy", planted(), 16, 0, checkpoint=lambda o, s: saved.append(1), resume=stale)
    context = FALSIFIERS["toy"].contexts[-1]  # type: ignore[attr-defined]
    assert context.resume is stale
    context.checkpoint(SearchOutcome("toy", 0), {})
    assert saved == [1]


def test_a_name_is_registered_once(toy):
    with pytest.raises(ValueError, match="falsifier 'toy': already registered"):
        register(Toy())


def test_an_unknown_falsifier_is_one_line_naming_the_choices():
    with pytest.raises(InputError) as info:
        get_falsifier("nope")
    assert str(info.value) == "method 'nope': choose from cem, hypothesis, de, random, auto"
    assert info.value.render(lambda name: "--" + name).startswith("--method 'nope'")


def test_the_context_stop_rules():
    context = SearchContext(100, 0, stop_at_first=True)
    out = SearchOutcome("x", 0, simulations=50)
    assert not context.done(out)
    out.first_counterexample_at = 7
    assert context.done(out) and not SearchContext(100, 0).done(out)
    assert SearchContext(50, 0).done(SearchOutcome("x", 0, simulations=50))
