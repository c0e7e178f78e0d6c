"""The ``auto`` portfolio: its first batch (a Latin hypercube, half of it at the closest start),
its bandit, its restarts, its shared archive and the member it credits with the first
counterexample."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

from fovca_verify.search.falsifiers import DEFAULT_FALSIFIER, run_falsifier
from fovca_verify.search.outcome import SearchOutcome
from fovca_verify.search.portfolio import (
    FIRST,
    MEMBERS,
    Portfolio,
    _State,
    de_points,
    first_batch,
    latin_hypercube,
)
from fovca_verify.search.spaces import PairSpace, SqueezeSpace, SwarmSpace


def test_auto_is_the_default():
    assert DEFAULT_FALSIFIER == "auto"


def test_the_latin_hypercube_puts_one_point_in_each_stratum_of_every_coordinate():
    u = latin_hypercube(9, 64, 3)
    assert u.shape == (64, 9) and np.all((u >= 0) & (u < 1))
    strata = np.sort(np.floor(u * 64).astype(int), axis=0)
    assert np.array_equal(strata, np.repeat(np.arange(64)[:, None], 9, axis=1))
    assert np.array_equal(u, latin_hypercube(9, 64, 3))
    assert not np.array_equal(u, latin_hypercube(9, 64, 4))


def test_the_first_batch_is_the_design_through_the_gaussian_with_odd_points_closest():
    from statistics import NormalDist

    u, x = latin_hypercube(9, 64, 3), first_batch(9, 64, 3, spread=0.4, closest=(0,))
    z = np.array([[NormalDist().inv_cdf(v) for v in row] for row in u])
    mapped = np.clip(0.5 + 0.4 * z, 0.0, 1.0)
    assert np.array_equal(x[0::2], mapped[0::2])  # the even points: the design itself
    assert np.all(x[1::2, 0] == 0.0)  # the odd ones start at the smallest gap,
    assert np.array_equal(x[1::2, 1:], mapped[1::2, 1:])  # the rest of them the design's
    assert np.array_equal(first_batch(9, 64, 3, spread=0.4), mapped)  # no closest: no change


def test_the_closest_start_is_each_space_s_smallest_gaps():
    pair = PairSpace(min_gap=2.0, max_gap=20.0)
    assert pair.closest == (0,) and pair.labels[0] == "gap"
    x = np.full((1, pair.dim), 0.5)
    x[0, list(pair.closest)] = 0.0
    q0 = pair.decode(x).q0[0]
    assert np.linalg.norm(q0[1] - q0[0]) - 2 * pair.base.r == pytest.approx(2.0)
    squeeze = SqueezeSpace()
    assert [squeeze.labels[k] for k in squeeze.closest] == ["gap_1", "gap_2"]
    assert SwarmSpace().closest == ()


def test_the_first_simulations_are_the_first_batch(planted, planted_runner):
    ev, auto, runner = planted(), Portfolio(), planted_runner()
    folds: list[dict] = []
    run_falsifier("auto", ev, 3000, 5, runner=runner,
                  checkpoint=lambda o, s: folds.append(o.to_dict()))  # fmt: skip
    first = folds[0]
    assert first["simulations"] == auto.sizes(3000, None)[0] == 64
    expected = first_batch(ev.dim, 64, 5, auto.spread, ev.space.closest)
    assert np.array_equal(runner.tasks[0].draw.points, expected)  # the pair space's gap at 0
    assert np.all(expected[1::2, 0] == 0)
    assert first["best_x"] == expected[first["best_index"]].tolist()
    assert first["found_by"] == (None if first["first_counterexample_at"] is None else FIRST)


@pytest.mark.parametrize(
    ("changes", "rule"),
    [({"first": 8}, "first=8: must be at least 16"), ({"spread": 0.0}, "spread=0.0: must be"),
     ({"archive": 2}, "archive=2: must be at least 3"), ({"decay": 1.0}, "decay=1.0: must be"),
     ({"stall": 0}, "stall=0: must be at least 1"), ({"batch": 0}, "batch=0: must be")],
)  # fmt: skip
def test_a_bad_setting_is_one_line_naming_field_value_and_rule(changes, rule):
    with pytest.raises(ValueError, match=rule):
        Portfolio(**changes)


def test_sizes_follow_the_budget():
    auto = Portfolio()
    assert auto.sizes(3000, None) == (64, 150)
    assert auto.sizes(200, None) == (16, 10)
    assert auto.sizes(3000, 30) == (64, 30)
    assert auto.sizes(5, None) == (5, 10)


def _state(score: dict[str, float], pulls: dict[str, int]) -> _State:
    return _State(np.zeros(2), np.ones(2), np.zeros((0, 2)), np.zeros(0), score, pulls, {})


def test_the_bandit_tries_each_member_then_follows_the_gain():
    auto = Portfolio()
    zero = dict.fromkeys(MEMBERS, 0.0)
    assert auto.choose(_state(zero, dict.fromkeys(MEMBERS, 0))) == MEMBERS[0]
    assert auto.choose(_state(zero, {"cem": 1, "de": 0, "random": 0})) == "de"
    gains = {"cem": 0.0, "de": 1e-4, "random": 0.0}
    assert auto.choose(_state(gains, dict.fromkeys(MEMBERS, 3))) == "de"
    # a leader far more tried than a near rival gives way to the exploration bonus
    close = {"cem": 0.9e-4, "de": 1e-4, "random": 0.0}
    assert auto.choose(_state(close, {"cem": 1, "de": 50, "random": 50})) == "cem"
    assert auto.choose(_state(close, {"cem": 50, "de": 50, "random": 50})) == "de"


def test_de_points_are_pure_functions_of_seed_and_index():
    archive = np.random.default_rng(1).random((8, 4))
    whole = de_points(archive, 10, 6, seed=2)
    assert np.array_equal(whole[2:], de_points(archive, 12, 4, seed=2))
    assert not np.array_equal(whole, de_points(archive, 10, 6, seed=3))
    assert np.all((whole >= 0) & (whole <= 1))
    # with every coordinate crossed, a + F (b - c) on the unit vectors of three distinct
    # parents is 1 at a, F in [0.5, 1) at b and -F (clipped to 0) at c
    trials = np.sort(de_points(np.eye(3), 0, 500, seed=4, cr=1.0), axis=1)
    assert np.all(trials[:, 0] == 0) and np.all(trials[:, 2] == 1)
    assert np.all((trials[:, 1] >= 0.5) & (trials[:, 1] < 1))
    same = np.tile([0.3, 0.6, 0.1, 0.9], (5, 1))  # a + F (b - c) with b = c is a
    assert np.array_equal(de_points(same, 0, 7, seed=2), np.tile(same[0], (7, 1)))


def test_a_stall_restarts_the_gaussian(planted_runner):
    from tests.search.test_falsifiers import Safe

    states: list[dict] = []
    out = run_falsifier(
        "auto", Safe(), 1000, 0, batch=50, runner=planted_runner(evaluator=Safe),
        checkpoint=lambda o, s: states.append(json.loads(json.dumps(s))),
    )  # fmt: skip
    assert not out.found and out.found_by is None
    restarts = [s["restarts"] for s in states]
    auto = Portfolio()
    rounds = len(states) - 1  # after the first batch
    assert restarts[-1] == rounds // auto.stall  # every `stall` flat rounds
    narrow = next(s for s in states if s["restarts"] == 1)
    assert narrow["sigma"] == [0.1] * 9  # the first restart is narrow, at the best point
    wide = next(s for s in states if s["restarts"] == 2)
    assert wide["mean"] == [0.5] * 9 and wide["sigma"] == [auto.spread] * 9


def test_the_archive_is_shared_and_holds_the_best_points(planted, planted_runner):
    states: list[dict] = []
    out = run_falsifier(
        "auto", planted(), 600, 1, runner=planted_runner(),
        checkpoint=lambda o, s: states.append(s),
    )  # fmt: skip
    archive = np.array(states[-1]["archive_m"])
    assert len(archive) == Portfolio().archive and np.all(np.diff(archive) >= 0)
    assert archive[0] == out.best_margin
    assert sum(states[-1]["simulations_by"].values()) == out.simulations == 600


@pytest.mark.parametrize("half_width", [0.45, 0.3, 0.12])
def test_found_by_names_the_member_whose_round_held_the_first(half_width, planted, planted_runner):
    Planted: Any = planted  # the fixture's class: mypy takes no variable as a base class

    class Fault(Planted):
        pass

    Fault.half_width = half_width
    folds: list[tuple[dict, dict]] = []
    out = run_falsifier(
        "auto", Fault(), 4000, 0, runner=planted_runner(evaluator=Fault),
        checkpoint=lambda o, s: folds.append((o.to_dict(), json.loads(json.dumps(s)))),
    )  # fmt: skip
    assert out.found and out.first_counterexample_at is not None
    k = next(i for i, (o, _) in enumerate(folds) if o["found_by"] is not None)
    before = folds[k - 1][1]["simulations_by"] if k else {}
    grew = [m for m, n in folds[k][1]["simulations_by"].items() if n != before.get(m, 0)]
    assert grew == [out.found_by]
    if half_width == 0.45:  # 7.5 % of the cube: the first batch holds one
        assert out.found_by == FIRST and out.first_counterexample_at < 64
    if half_width == 0.12:  # 3e-6 of the cube: only a descent finds it
        assert out.found_by in ("cem", "de") and out.first_counterexample_at >= 64
    again = SearchOutcome.from_dict(json.loads(json.dumps(out.to_dict())))
    assert again.found_by == out.found_by


def test_a_search_never_imports_scipy_stats():
    """Importing scipy.stats costs more than a whole cem campaign of 3000 (docs/fuzzing.md)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from fovca_verify.model.law import PaperLaw\n"
        "from fovca_verify.search.evaluate import Evaluator\n"
        "from fovca_verify.search.falsifiers import run_falsifier\n"
        "from fovca_verify.search.spaces import PairSpace\n"
        "ev = Evaluator(PairSpace(steps=20), PaperLaw(), 'separation')\n"
        "out = run_falsifier('auto', ev, 300, 0)\n"
        "assert out.simulations == 300\n"
        "print('scipy.stats' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "False"
