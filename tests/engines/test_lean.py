"""The lean engine (fovca_verify.engines.lean) folds the margins the full trace gives, exactly."""

from __future__ import annotations

import importlib
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import fovca_verify
from fovca_verify.engines.adapter import ControllerError
from fovca_verify.engines.lean import LeanRun, lean_margins, lockstep_margins
from fovca_verify.engines.properties import trace_margins
from fovca_verify.engines.reference import simulate
from fovca_verify.model.law import Commands, PaperLaw
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.model.scenarios import Scenario, example
from fovca_verify.search import strategies
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.spaces import PairSpace

sys.path.insert(0, str(Path(__file__).parent))
import user_laws


def plain(law):
    """``law`` as a plain callable (not a PaperLaw: so no engine takes it to the kernel)."""

    def controller(q, theta, dest, params):
        return law(q, theta, dest, params)

    return controller


def assert_run_same(scenario: Scenario, controller, run: LeanRun) -> None:
    """``run`` folds the full trace's margins: value, time and pair, bit for bit."""
    trace = simulate(scenario, controller)
    assert (run.status, run.steps_done, run.fault) == (trace.status, trace.steps_done, trace.fault)
    for name, want in trace_margins(trace).items():
        got = run.margins[name]
        same = got.value == want.value or (math.isnan(got.value) and math.isnan(want.value))
        assert same and (got.time, got.where) == (want.time, want.where), (name, got, want)
        assert got.tolerance == want.tolerance


def assert_same(scenario: Scenario, controller) -> None:
    """The lean engine's margins are the full trace's."""
    assert_run_same(scenario, controller, lean_margins(scenario, controller))


def assert_batch_same(scenarios: list[Scenario], controller) -> list[LeanRun]:
    """Each encounter stepped in lockstep with the others folds its own full trace's margins."""
    runs = lockstep_margins(scenarios, controller)
    assert len(runs) == len(scenarios)
    for scenario, run in zip(scenarios, runs, strict=True):
        assert_run_same(scenario, controller, run)
    return runs


def pair_batch(steps: int, max_gap: float, seed: int, size: int = 6) -> list[Scenario]:
    space = PairSpace(steps=steps, max_gap=max_gap)
    encounters = space.decode(np.random.default_rng(seed).random((size, space.dim)))
    return [encounters.scenario(b) for b in range(size)]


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


def scribbler():
    """A controller that keeps every array it gets and scribbles on all of them each call."""
    kept = []

    def vandal(q, theta, dest, params):
        kept.append(q)
        for old in kept:
            old[:] = 1e6
        theta[:] = 0.0
        n = len(theta)
        return Commands(np.zeros(n), np.zeros(n), np.full(n, params.v_plus))

    return vandal


def test_the_controller_gets_fresh_copies_each_step():
    """A controller that keeps and scribbles on what it gets changes nothing of the run."""
    vandal = scribbler()

    scenario = example("head-on")
    straight = lean_margins(scenario, plain(lambda q, t, d, p: vandal(q.copy(), t.copy(), d, p)))
    assert lean_margins(scenario, vandal).margins == straight.margins


def test_the_evaluator_runs_plain_callables_on_the_lean_engine(monkeypatch):
    """Same margins as the full trace, with no trace and no paper sensing weights computed."""
    # the module, not the function of the same name in the facade
    engine = importlib.import_module("fovca_verify.engines.reference")
    engine = importlib.import_module("fovca_verify.engines.reference")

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


fleet_batches = st.integers(2, 4).flatmap(
    lambda n: st.lists(strategies.scenarios(min_size=n, max_size=n, max_steps=150), max_size=4)
)


@settings(max_examples=30)
@given(fleet_batches, laws)
def test_lockstep_runs_equal_their_traces_on_random_fleets_and_mutant_laws(scenarios, law):
    """Batches of fleets of one size, each with its own parameters and horizon."""
    assert_batch_same(scenarios, plain(law))


@pytest.mark.parametrize("name", sorted(MUTANTS))
def test_lockstep_runs_equal_their_traces_for_every_mutant(name):
    mutant = MUTANTS[name]
    batch = [s.with_params(mutant.params()) for s in pair_batch(300, 10.0, 7)]
    assert_batch_same(batch, plain(mutant.law))


@pytest.mark.parametrize(
    "law",
    [user_laws.tuple_law, user_laws.list_law, user_laws.tuple_chaser, user_laws.nan_when_close],
)
def test_lockstep_runs_equal_their_traces_for_tuple_list_and_nan_controllers(law):
    assert_batch_same(pair_batch(400, 8.0, 3, size=8), law)


def test_runs_that_stop_early_leave_the_batch_and_the_others_go_on():
    """A chaser collides in the encounters it has time to, a NaN law goes non-finite in some:
    the rest run to their own horizons, each equal to its own trace."""
    batch = [
        replace(s, steps=3 if b % 3 == 0 else s.steps)
        for b, s in enumerate(pair_batch(400, 8.0, 4, size=8))
    ]
    chase = assert_batch_same(batch, user_laws.tuple_chaser)
    assert {r.status for r in chase} == {"contact", "ok"}, [r.status for r in chase]
    nan = assert_batch_same(batch, user_laws.nan_when_close)
    assert {r.status for r in nan} == {"nonfinite", "ok"}, [r.status for r in nan]
    assert len({r.steps_done for r in nan}) > 2


class Answer(NamedTuple):
    """Not a Commands nor a tuple: an answer the adapter's fast path leaves to the one-by-one
    checks."""

    u: np.ndarray
    l: np.ndarray
    v: np.ndarray


def mixed_answers(q, theta, dest, params):
    """The paper's law, answered in turn as Commands, a list, a (3, N) array and a NamedTuple,
    and NaN once the aircraft are close (non-finite runs found on both paths)."""
    cmd = user_laws.nan_when_close(q, theta, dest, params)
    kind = int(abs(q[0, 0]) * 10) % 4
    return [Commands(*cmd), list(cmd), np.array(cmd), Answer(*cmd)][kind]


def test_lockstep_runs_equal_their_traces_for_mixed_answers_on_both_paths():
    runs = assert_batch_same(pair_batch(400, 8.0, 11, size=8), mixed_answers)
    assert {r.status for r in runs} == {"nonfinite", "ok"}


def raising_when_close(q, theta, dest, params):
    if np.linalg.norm(q[1] - q[0]) < 6.0:
        raise RuntimeError("sensor offline")
    return Commands(*plain(PaperLaw())(q, theta, dest, params))


def misshapen_when_close(q, theta, dest, params):
    cmd = plain(PaperLaw())(q, theta, dest, params)
    return (cmd.u, cmd.l) if np.linalg.norm(q[1] - q[0]) < 6.0 else cmd


def scalar_when_close(q, theta, dest, params):
    cmd = plain(PaperLaw())(q, theta, dest, params)
    return (0.0, 0.0, 0.0) if np.linalg.norm(q[1] - q[0]) < 6.0 else cmd


@pytest.mark.parametrize("law", [raising_when_close, misshapen_when_close, scalar_when_close])
def test_a_controller_error_in_a_batch_is_the_first_encounters_as_one_at_a_time(law):
    """The error raised is the one the encounters run one after another would raise first,
    with the same message (state included), though later encounters reach theirs sooner."""
    # the laws fail where nan_when_close goes non-finite; order the encounters by when
    # (latest first) so that the first to fail in order fails last in time
    batch = pair_batch(400, 8.0, 4, size=8)
    runs = lockstep_margins(batch, user_laws.nan_when_close)
    when = [r.steps_done if r.status == "nonfinite" else -1 for r in runs]
    batch = [batch[b] for b in np.argsort(when, kind="stable")[::-1]]
    assert sorted(when)[-1] > sorted(when)[-2] >= 0  # two fail, at different steps
    expected = None
    for scenario in batch:
        try:
            simulate(scenario, law)
        except ControllerError as exc:
            expected = str(exc)
            break
    assert expected is not None
    with pytest.raises(ControllerError) as got:
        lockstep_margins(batch, law)
    assert str(got.value) == expected
    ok = [s for s in batch if not _errors(s, law)]
    assert ok, "some encounters never error"
    assert_batch_same(ok, law)


def _errors(scenario: Scenario, law) -> bool:
    try:
        simulate(scenario, law)
    except ControllerError:
        return True
    return False


def test_lockstep_keeps_the_controllers_fresh_copies_per_encounter():
    """A controller scribbling on every array it ever got changes nothing of any run."""
    vandal = scribbler()

    batch = pair_batch(200, 8.0, 2, size=4)
    runs = lockstep_margins(batch, vandal)
    straight = [lean_margins(s, lambda q, t, d, p: vandal(q.copy(), t.copy(), d, p)) for s in batch]
    assert [r.margins for r in runs] == [r.margins for r in straight]


def test_lockstep_refuses_mixed_fleet_sizes_and_takes_an_empty_batch():
    with pytest.raises(ValueError, match=r"fleet sizes \[2, 4\]"):
        lockstep_margins([example("head-on"), example("ring4")], user_laws.tuple_law)
    assert lockstep_margins([], user_laws.tuple_law) == []


def test_separation_only_folds_the_same_separation_and_claims_no_other_property():
    batch = pair_batch(300, 8.0, 4, size=6)
    full = lockstep_margins(batch, user_laws.nan_when_close)
    lean = lockstep_margins(batch, user_laws.nan_when_close, monitor=False)
    assert [list(r.margins) for r in lean] == [["separation"]] * len(batch)
    for a, b in zip(full, lean, strict=True):
        assert (a.status, a.steps_done, a.fault) == (b.status, b.steps_done, b.fault)
        want, got = a.margins["separation"], b.margins["separation"]
        assert (got.value, got.time, got.where) == (want.value, want.time, want.where) or (
            math.isnan(got.value) and math.isnan(want.value)
        )


def test_the_evaluator_runs_a_batch_in_lockstep_once(monkeypatch):
    """One lockstep call per batch, monitoring all margins only for another property."""
    engine = importlib.import_module("fovca_verify.search.evaluate")
    calls = []
    real = engine.lockstep_margins

    def spy(scenarios, controller, monitor=True):
        calls.append((len(scenarios), monitor))
        return real(scenarios, controller, monitor)

    monkeypatch.setattr(engine, "lockstep_margins", spy)
    space = PairSpace(steps=100)
    x = np.random.default_rng(1).random((5, space.dim))
    law = plain(PaperLaw())
    for name in ("separation", "turn-bound"):
        want = [lean_margins(space.decode(x).scenario(b), law).margins[name].value
                for b in range(5)]  # fmt: skip
        assert Evaluator(space, law, name)(x).tolist() == want
    assert calls == [(5, False), (5, True)]


@fovca_verify.batched
def batched_straight(q, theta, dest, params):
    """Straight and level at v_plus; NaN yaw rate once a pair is within 6 (a batched law)."""
    close = np.linalg.norm(q[:, 1] - q[:, 0], axis=-1) < 6.0
    u = np.where(close[:, None], np.nan, np.zeros(theta.shape))
    return u, np.zeros(theta.shape), np.broadcast_to(params.v_plus, theta.shape)


def test_a_batched_controller_runs_in_lockstep_one_encounter_at_a_time():
    runs = assert_batch_same(pair_batch(300, 8.0, 4, size=6), batched_straight)
    assert {r.status for r in runs} >= {"nonfinite"}


class ReusedBuffers:
    """A controller that writes every answer into the same three arrays (a common speed
    habit): read after all of a step's calls, every encounter would see the last answer."""

    def __init__(self, law):
        self.law = law
        self.out: tuple[np.ndarray, ...] | None = None

    def __call__(self, q, theta, dest, params):
        answer = self.law(q, theta, dest, params)
        if self.out is None:
            self.out = tuple(np.empty_like(np.asarray(c, dtype=np.float64)) for c in answer)
        for buffer, command in zip(self.out, answer, strict=True):
            buffer[:] = command
        return self.out


def test_a_controller_reusing_its_output_arrays_gets_the_margins_of_one_at_a_time():
    """The first step's probe sees the answers change after they were returned and keeps this
    controller on the one-by-one path: each run equals its own trace (without the probe all
    runs of a step would share the last run's commands)."""
    batch = pair_batch(300, 8.0, 5, size=6)
    law = ReusedBuffers(PaperLaw())
    assert_batch_same(batch, law)
    fresh = lockstep_margins(batch, plain(PaperLaw()))
    assert [r.margins for r in lockstep_margins(batch, law)] == [r.margins for r in fresh]


def test_the_lean_engine_refuses_a_world_it_does_not_model():
    from fovca_verify.model.world import World

    scenario = replace(example("head-on"), world=World(u_max=0.5))
    with pytest.raises(ValueError, match="ideal world only"):
        lockstep_margins([scenario], user_laws.tuple_law)
