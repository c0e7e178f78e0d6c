"""Tasks and their point sources: pure functions of the task, whoever runs them."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from fovca_verify.campaigns.runner import EvalSpec, Runner
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.scenarios import rng_for
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.falsifiers import Normal
from fovca_verify.search.hypothesis_run import HYPOTHESIS_RUN
from fovca_verify.search.spaces import PairSpace
from fovca_verify.search.tasks import UNIFORM, Given, InProcessRunner, Task, split

SPACE = PairSpace(steps=40)


def test_uniform_point_k_comes_from_rng_for_seed_k(planted):
    x, margins = UNIFORM.evaluate(planted(), Task(5, 8, 11))
    assert np.array_equal(x[1], rng_for(11, 6).random(9))
    assert np.array_equal(margins, planted()(x))


def test_normal_points_are_clipped_to_the_cube(planted):
    source = Normal(np.full(9, 0.5), np.full(9, 5.0))
    x, _ = source.evaluate(planted(), Task(0, 50, 1))
    assert x.min() == 0.0 and x.max() == 1.0
    z = rng_for(1, 3).standard_normal(9)
    assert np.array_equal(x[3], np.clip(0.5 + 5.0 * z, 0.0, 1.0))


def test_given_points_are_evaluated_as_given(planted):
    points = np.array([[0.7] * 9, [0.1] * 9])
    x, margins = Given(points).evaluate(planted(), Task(0, 2, 0))
    assert np.array_equal(x, points) and margins.tolist() == pytest.approx([-0.3, 0.3])


def test_an_empty_task_runs_no_simulation(planted):
    evaluator = planted()
    x, margins = UNIFORM.evaluate(evaluator, Task(3, 3, 0))
    assert x.shape == (0, 9) and margins.shape == (0,) and evaluator.simulations == 0


@pytest.mark.parametrize(
    "source",
    [
        UNIFORM,
        Normal(np.full(9, 0.3), np.full(9, 0.1)),
        Given(np.full((4, 9), 0.6)),
        HYPOTHESIS_RUN,
    ],
)
def test_every_source_pickles_and_gives_the_same_points_in_and_out_of_process(source):
    task = Task(10, 14, 7, source)
    again = pickle.loads(pickle.dumps(task))
    here = next(InProcessRunner(Evaluator(SPACE, PaperLaw(), "separation")).run([task]))
    there = next(Runner(EvalSpec(SPACE, PaperLaw(), "separation")).run([again]))
    assert here.start == there.start == 10
    assert np.array_equal(here.x, there.x) and np.array_equal(here.margins, there.margins)
    assert len(here.x) == 4


def test_the_in_process_runner_evaluates_on_an_evaluator_of_its_own():
    evaluator = Evaluator(SPACE, PaperLaw(), "separation")
    results = list(InProcessRunner(evaluator).run([Task(0, 3, 0), Task(3, 5, 0)]))
    assert [r.start for r in results] == [0, 3] and evaluator.simulations == 0


@pytest.mark.parametrize("start, stop, parts", [(0, 10, 3), (5, 7, 4), (3, 3, 2), (0, 1000, 7)])
def test_split_cuts_a_range_into_nearly_equal_consecutive_parts(start, stop, parts):
    pieces = split(start, stop, parts)
    assert len(pieces) <= parts
    assert [a for a, _ in pieces[1:]] == [b for _, b in pieces[:-1]]
    if stop > start:
        assert pieces[0][0] == start and pieces[-1][1] == stop
        sizes = [b - a for a, b in pieces]
        assert max(sizes) - min(sizes) <= 1
    else:
        assert pieces == []
