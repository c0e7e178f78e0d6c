"""The lean engine (fovca_verify.engine) folds the margins the full trace gives, exactly."""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fovca_verify.adapter import ControllerError
from fovca_verify.controller import Commands, PaperLaw
from fovca_verify.engine import lean_margins
from fovca_verify.mutants import MUTANTS
from fovca_verify.properties import trace_margins
from fovca_verify.scenarios import Scenario, example
from fovca_verify.search import strategies
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.spaces import PairSpace
from fovca_verify.simulate import simulate

sys.path.insert(0, str(Path(__file__).parent))
import user_laws


def plain(law):
    """``law`` as a plain callable (not a PaperLaw: so no engine takes it to the kernel)."""

    def controller(q, theta, dest, params):
        return law(q, theta, dest, params)

    return controller


def assert_same(scenario: Scenario, controller) -> None:
    """The lean engine's margins are the full trace's: value, time and pair, bit for bit."""
    trace = simulate(scenario, controller)
    run = lean_margins(scenario, controller)
    assert (run.status, run.steps_done, run.fault) == (trace.status, trace.steps_done, trace.fault)
    for name, want in trace_margins(trace).items():
        got = run.margins[name]
        same = got.value == want.value or (math.isnan(got.value) and math.isnan(want.value))
        assert same and (got.time, got.where) == (want.time, want.where), (name, got, want)
        assert got.tolerance == want.tolerance


laws = st.sampled_from(
    [PaperLaw(), PaperLaw(kind="baseline2d")] + [m.law for m in MUTANTS.values()]
)


@settings(max_examples=40)
@given(strategies.scenarios(max_size=4, max_steps=150), laws)
def test_margins_equal_the_traces_on_random_fleets_and_mutant_laws(scenario, law):
    assert_same(scenario, plain(law))


@pytest.mark.parametrize("name", sorted(MUTANTS))
def test_margins_equal_the_traces_for_every_mutant_on_pair_encounters(name):
    mutant = MUTANTS[name]
    space = PairSpace(steps=300, max_gap=10.0)
    x = np.random.default_rng(7).random((6, space.dim))
    encounters = space.decode(x)
    for b in range(len(encounters)):
        scenario = encounters.scenario(b).with_params(mutant.params())
        assert_same(scenario, plain(mutant.law))


@pytest.mark.parametrize(
    "law",
    [user_laws.tuple_law, user_laws.list_law, user_laws.tuple_chaser, user_laws.nan_when_close],
)
def test_margins_equal_the_traces_for_tuple_list_and_nan_controllers(law):
    space = PairSpace(steps=400, max_gap=8.0)
    encounters = space.decode(np.random.default_rng(3).random((4, space.dim)))
    for b in range(len(encounters)):
        assert_same(encounters.scenario(b), law)


def test_a_violation_and_a_numerical_fault_are_seen():
    """The evidence breaks: a chaser collides, a NaN law is a nonfinite run with NaN margins."""
    space = PairSpace(steps=400, max_gap=8.0)
    x = np.full((1, space.dim), 0.5)
    x[0, 0] = 0.0  # the smallest initial gap: within 6 of each other from the start
    scenario = space.decode(x).scenario(0)
    chase = lean_margins(scenario, user_laws.tuple_chaser)
    assert chase.margins["separation"].violated
    nan = lean_margins(scenario, user_laws.nan_when_close)
    assert nan.status == "nonfinite" and "non-finite u=[nan, nan]" in (nan.fault or "")
    assert all(math.isnan(m.value) and m.kind == "numerical-fault" for m in nan.margins.values())


def test_a_raising_or_misshapen_controller_is_a_controller_error():
    with pytest.raises(ControllerError, match="raised RuntimeError: sensor offline at q="):
        lean_margins(example("head-on"), user_laws.raising_law)

    def misshapen(q, theta, dest, params):
        return Commands(np.zeros(3), np.zeros(2), np.ones(2))

    with pytest.raises(ControllerError, match=r"u of shape \(3,\), expected \(2,\)"):
        lean_margins(example("head-on"), misshapen)


def test_the_controller_gets_fresh_copies_each_step():
    """A controller that keeps and scribbles on what it gets changes nothing of the run."""
    kept = []

    def vandal(q, theta, dest, params):
        kept.append(q)
        for old in kept:
            old[:] = 1e6
        theta[:] = 0.0
        n = len(theta)
        return Commands(np.zeros(n), np.zeros(n), np.full(n, params.v_plus))

    scenario = example("head-on")
    straight = lean_margins(scenario, plain(lambda q, t, d, p: vandal(q.copy(), t.copy(), d, p)))
    assert lean_margins(scenario, vandal).margins == straight.margins


def test_the_evaluator_runs_plain_callables_on_the_lean_engine(monkeypatch):
    """Same margins as the full trace, with no trace and no paper sensing weights computed."""
    engine = importlib.import_module("fovca_verify.simulate")  # the module, not the function

    space = PairSpace(steps=200)
    x = np.random.default_rng(0).random((3, space.dim))
    law = plain(PaperLaw())
    want = [
        trace_margins(simulate(space.decode(x).scenario(b), law))["blind-approach"].value
        for b in range(3)
    ]

    def no_trace(*args, **kwargs):
        raise AssertionError("a full trace was built")

    monkeypatch.setattr(engine, "_sensing", no_trace)
    monkeypatch.setattr(engine, "build_trace", no_trace)
    got = Evaluator(space, law, "blind-approach")(x)
    assert got.tolist() == want
