"""Batched controllers: ParamsBatch, the adapter's batch check, the batched engine, B = 1 paths."""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import fovca_verify
from fovca_verify.engines.adapter import (
    BatchedCall,
    ControllerError,
    NonFiniteCommandError,
    checked_commands,
)
from fovca_verify.engines.batched import simulate_batched
from fovca_verify.engines.kernel import STATUS_CONTACT, STATUS_NONFINITE, STATUS_OK
from fovca_verify.engines.properties import trace_margins
from fovca_verify.engines.reference import simulate, summarize_scenarios
from fovca_verify.findings.triage import triage
from fovca_verify.model.batched_law import ParamsBatch, is_batched
from fovca_verify.model.geometry import Array
from fovca_verify.model.law import Commands, PaperLaw
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import example
from fovca_verify.search.evaluate import Evaluator, scenario_margins
from fovca_verify.search.spaces import PairSpace

ROOT = Path(__file__).parents[2]
sys.path.insert(0, str(ROOT))
from examples import batched_paper_law  # noqa: E402

PARAMS = [Params(), Params(alpha_s=1.5, rho=-0.1, v_minus=0.2), Params(dt=0.1, k_yaw=1.0)]


def test_params_batch_has_every_field_and_derived_quantity_per_run():
    batch = ParamsBatch(PARAMS)
    for name in (*Params.FIELDS, "dv", "climb_sine", "l_max", "v_max"):
        column = getattr(batch, name)
        assert column.shape == (3, 1) and column.dtype == np.float64
        assert column[:, 0].tolist() == pytest.approx([getattr(p, name) for p in PARAMS])
    v = np.array([[0.4, 0.5]] * 3)
    assert batch.l_sat(v)[:, 1].tolist() == pytest.approx([p.l_sat(0.5) for p in PARAMS])
    assert batch.take(np.array([2])).k_yaw.tolist() == [[1.0]]


def test_the_decorator_marks_and_returns_the_function():
    assert is_batched(batched_paper_law.controller)
    assert fovca_verify.batched is not None and not is_batched(PaperLaw())


def _call(answer, batch=3):
    def law(q, theta, dest, params):
        return answer(batch)

    law = fovca_verify.batched(law)
    q = np.random.default_rng(0).random((batch, 2, 3)) * 50
    return BatchedCall(law, np.zeros((batch, 2, 3)), [Params()] * batch)(q, np.zeros((batch, 2)))


@pytest.mark.parametrize(
    "form",
    [lambda b: Commands(*np.ones((3, b, 2))), lambda b: tuple(np.ones((3, b, 2))),
     lambda b: [np.ones((b, 2)).tolist()] * 3],
)  # fmt: skip
def test_the_batch_check_accepts_commands_tuples_and_sequences(form):
    commands, finite = _call(form)
    assert all(c.shape == (3, 2) and c.dtype == np.float64 for c in commands)
    assert finite.tolist() == [True, True, True]


def test_a_nonfinite_entry_marks_only_its_run():
    def answer(b):
        u = np.zeros((b, 2))
        u[1, 0] = np.nan
        return u, np.zeros((b, 2)), np.ones((b, 2))

    _, finite = _call(answer)
    assert finite.tolist() == [True, False, True]


@pytest.mark.parametrize(
    ("answer", "message"),
    [(lambda b: (np.zeros((b, 2)),) * 2, "returned 2 items"),
     (lambda b: (np.zeros((b, 2)), np.zeros((b, 3)), np.zeros((b, 2))), "l of shape (3, 3)"),
     (lambda b: (np.zeros(2),) * 3, "u of shape (2,), expected (3, 2)")],
)  # fmt: skip
def test_wrong_shapes_are_a_controller_error(answer, message):
    with pytest.raises(ControllerError, match="controller") as info:
        _call(answer)
    assert message in str(info.value)


def test_a_raise_is_a_controller_error_naming_the_state():
    def answer(b):
        raise RuntimeError("sensor offline")

    with pytest.raises(ControllerError, match=r"raised RuntimeError: sensor offline at q=\[\["):
        _call(answer)


def _random_batch(n_runs=60, steps=500, seed=3):
    space = PairSpace(steps=steps, max_gap=12.0)
    return space.decode(np.random.default_rng(seed).random((n_runs, space.dim)))


def _assert_like_kernel(got, want, states=True, exact_where=("separation", "blind-approach")):
    np.testing.assert_array_equal(got.status, want.status)
    np.testing.assert_array_equal(got.steps_done, want.steps_done)
    np.testing.assert_allclose(got.margins, want.margins, rtol=0, atol=1e-9)
    for k, name in enumerate(fovca_verify.engines.kernel.KERNEL_PROPERTIES):
        if name in exact_where:  # turn-bound and input-bounds tie at 0 on many steps
            np.testing.assert_array_equal(got.where[:, k], want.where[:, k])
            np.testing.assert_allclose(got.times[:, k], want.times[:, k], atol=1e-9)
    if states:  # rollouts of a fleet may part after their margins are settled (see below)
        np.testing.assert_allclose(got.rms_u, want.rms_u, atol=1e-9)
        np.testing.assert_allclose(got.final_q, want.final_q, atol=1e-6)


@pytest.mark.parametrize("monitor", [True, False])
def test_the_batched_paper_law_matches_the_kernel_on_pair_encounters(monitor):
    e = _random_batch()
    want = fovca_verify.simulate_batch(e.q0, e.theta0, e.dest, e.steps, e.params, PaperLaw(),
                                       monitor)  # fmt: skip
    got = simulate_batched(e.q0, e.theta0, e.dest, e.steps, e.params,
                           batched_paper_law.controller, monitor)  # fmt: skip
    assert set(want.status.tolist()) >= {STATUS_OK}
    _assert_like_kernel(got, want)


def _fleets(n: int, count: int = 30, seed: int = 2) -> tuple[Array, Array, Array]:
    """``q0, theta0, dest`` of ``count`` swarms of ``n``, stacked: (B,N,3), (B,N), (B,N,3)."""
    from fovca_verify.model.scenarios import swarm

    fleets = [swarm(n, seed, i) for i in range(count)]
    return (np.array([s.q0 for s in fleets]), np.array([s.theta0 for s in fleets]),
            np.array([s.dest for s in fleets]))  # fmt: skip


def test_the_batched_paper_law_matches_the_kernel_on_fleets_of_three():
    args = _fleets(3)
    want = fovca_verify.simulate_batch(*args, 600, Params(), PaperLaw())
    got = simulate_batched(*args, 600, Params(), batched_paper_law.controller)
    _assert_like_kernel(got, want, states=False)


@pytest.mark.parametrize("n", [3, 4, 6])
def test_the_batched_paper_law_commands_match_the_law_along_fleet_rollouts(n):
    """Larger fleets over long horizons amplify rounding until rollouts part (as the kernel
    and the reference do, see test_kernel_vs_reference); step by step the law is the same."""
    from fovca_verify.engines.kernel import kernel_commands

    q0, theta0, dest = _fleets(n, count=4)
    params = ParamsBatch([Params()])
    for b in range(len(q0)):
        q, theta = q0[b], theta0[b]
        for _ in range(300):
            want = kernel_commands(q, theta, dest[b])
            got = batched_paper_law.paper_law(q[None], theta[None], dest[b][None], params)
            for g, w in zip(got, want, strict=True):
                np.testing.assert_allclose(g[0], w, rtol=1e-9, atol=1e-9)
            q = q + 0.05 * np.stack([want.v * np.cos(theta), want.v * np.sin(theta), want.l], -1)
            theta = theta + 0.05 * want.u


def test_the_batched_engine_is_the_kernel_bit_for_bit_given_the_kernels_commands():
    """Driven by the kernel's own law, the batched engine returns the kernel's result."""
    from fovca_verify.engines.kernel import kernel_commands

    @fovca_verify.batched
    def kernel_law(q, theta, dest, params):
        rows = [kernel_commands(q[b], theta[b], dest[b]) for b in range(len(theta))]
        return tuple(np.array([r[k] for r in rows]) for k in range(3))

    args = _fleets(5, count=6)
    want = fovca_verify.simulate_batch(*args, 300, Params(), PaperLaw())
    got = simulate_batched(*args, 300, Params(), kernel_law)
    for field in ("margins", "times", "where", "status", "steps_done", "final_q", "final_theta"):
        np.testing.assert_array_equal(getattr(got, field), getattr(want, field), err_msg=field)


def test_runs_that_stop_leave_the_batch_and_the_others_go_on():
    """A contact and a NaN stop their own runs only; margins of a NaN run are NaN."""
    seen = []

    @fovca_verify.batched
    def law(q, theta, dest, params):
        seen.append(len(theta))
        u, l, v = batched_paper_law.paper_law(q, theta, dest, params)
        u = np.where(np.linalg.norm(q[:, 1] - q[:, 0], axis=-1)[:, None] < 7.0, np.nan, u)
        return u, l, v

    e = _random_batch(n_runs=20, steps=300)
    mixed = simulate_batched(e.q0, e.theta0, e.dest, e.steps, e.params, law)
    assert STATUS_NONFINITE in mixed.status and STATUS_OK in mixed.status
    bad = mixed.status == STATUS_NONFINITE
    assert np.isnan(mixed.margins[bad]).all() and np.isfinite(mixed.margins[~bad, 0]).all()
    assert min(seen) < 20  # the controller saw fewer runs once some had stopped
    head_on = example("head-on")

    @fovca_verify.batched
    def straight(q, theta, dest, params):
        return np.zeros(theta.shape), np.zeros(theta.shape), np.ones(theta.shape) * params.v_plus

    crash = simulate_batched(head_on.q0[None], head_on.theta0[None], head_on.dest[None],
                             head_on.steps, head_on.params, straight)  # fmt: skip
    assert crash.status.tolist() == [STATUS_CONTACT] and crash.min_gap[0] < 0


def test_one_encounter_of_a_batched_controller_runs_with_b_equal_1_everywhere():
    """simulate, summarize_scenarios, scenario_margins, the Evaluator and triage take it."""
    scenario = replace(example("crossing"), steps=600)
    law = batched_paper_law.controller
    checked = checked_commands(law, scenario.q0, scenario.theta0, scenario.dest, scenario.params)
    reference = PaperLaw()(scenario.q0, scenario.theta0, scenario.dest, scenario.params)
    for got, want in zip(checked, reference, strict=True):
        np.testing.assert_allclose(got, want, atol=1e-12)
    trace = simulate(scenario, law)
    assert trace.controller == "examples.batched_paper_law:controller"
    kernel = scenario_margins(scenario, PaperLaw())
    for name, margin in scenario_margins(scenario, law).items():
        assert margin.value == pytest.approx(kernel[name].value, abs=1e-9)
        assert trace_margins(trace)[name].value == pytest.approx(kernel[name].value, abs=1e-9)
    [summary] = summarize_scenarios([scenario], law)
    assert summary.min_gap == pytest.approx(trace.summary().min_gap, abs=1e-9)
    space = PairSpace(steps=200)
    x = np.random.default_rng(1).random((5, space.dim))
    kernel_margins = Evaluator(space, PaperLaw(), "separation")(x)
    np.testing.assert_allclose(Evaluator(space, law, "separation")(x), kernel_margins, atol=1e-9)
    result = triage(replace(scenario, steps=300), law, "separation")
    assert set(result.tiers) == {"as_simulated", "sampled_data", "continuous"}


def test_a_batched_controller_going_nan_on_one_encounter_is_a_nonfinite_error():
    @fovca_verify.batched
    def nan_law(q, theta, dest, params):
        return np.full(theta.shape, np.nan), np.zeros(theta.shape), np.ones(theta.shape)

    s = example("head-on")
    with pytest.raises(NonFiniteCommandError, match=r"non-finite u=\[nan, nan\] at q="):
        checked_commands(nan_law, s.q0, s.theta0, s.dest, s.params)
    assert simulate(s, nan_law).status == "nonfinite"
    assert math.isnan(scenario_margins(s, nan_law)["separation"].value)
