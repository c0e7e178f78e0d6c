"""The signal vocabulary of a run and Python requirements over it (issue 25)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fovca_verify.engines.properties import trace_margins
from fovca_verify.engines.reference import simulate
from fovca_verify.model.geometry import angle_between, heading_vectors, velocities
from fovca_verify.model.loading import Consent, ConsentError
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import example
from fovca_verify.requirements.law_signals import directed_signals
from fovca_verify.requirements.python import (
    RequirementError,
    load_requirement,
    requirement_from_record,
)
from fovca_verify.requirements.robustness import trace_robustness
from fovca_verify.requirements.signals import (
    SignalError,
    check_signal_names,
    signal_names,
    signals_from_states,
    signals_from_trace,
)
from fovca_verify.requirements.stl import SpecError, parse_spec

MODULE = "tests.requirements.user_requirements"


@pytest.fixture(scope="module")
def trace():
    return simulate(example("head-on"))


def test_vocabulary_agrees_with_the_trace_and_the_properties(trace) -> None:
    s = signals_from_trace(trace).run(0)
    assert next(iter(s)) == "time" and len(s["time"]) == trace.steps_done + 1
    assert set(s) == {"time", *signal_names(2)}
    gap = np.linalg.norm(trace.q[:, 0] - trace.q[:, 1], axis=-1) - 2 * trace.params.r
    np.testing.assert_array_equal(s["gap"], gap)
    np.testing.assert_array_equal(s["gap_0_1"], gap)
    np.testing.assert_array_equal(s["u_1"][:-1], trace.u[:, 1])
    assert s["u_1"][-1] == trace.u[-1, 1]  # the last command held at the final sample
    np.testing.assert_array_equal(s["u"][:-1], np.abs(trace.u).max(axis=1))
    np.testing.assert_array_equal(s["z_dev_0"], trace.q[:, 0, 2] - trace.q[0, 0, 2])
    # sampled gaps never undercut the property's within-step closest approach
    assert s["gap"].min() >= trace_margins(trace)["separation"].value
    # blind moments close in, and a closing rate is negative
    assert np.all(s["range_rate"][s["blind"] == 1.0] < 0.0)
    rate = np.gradient(np.linalg.norm(trace.q[:, 0] - trace.q[:, 1], axis=-1), trace.params.dt)
    np.testing.assert_allclose(s["range_rate"][1:-1], rate[1:-1], atol=0.05)


def test_runs_past_their_end_hold_their_last_sample() -> None:
    rng = np.random.default_rng(1)
    q = rng.normal(size=(2, 5, 3, 3)) * 10
    theta, u, l, v = (rng.normal(size=(2, 5, 3)) for _ in range(4))
    sig = signals_from_states(q, theta, u, l, v, Params(), lengths=np.array([5, 2]))
    assert np.all(sig["gap"][1, 2:] == sig["gap"][1, 1])
    assert len(sig.run(1)["gap"]) == 2


def numpy_signals(q, theta, u, l, v, params) -> dict[str, np.ndarray]:
    """The vocabulary restated in numpy, pair by pair (an oracle for the compiled channels)."""
    n = q.shape[2]
    out: dict[str, np.ndarray] = {}
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    vel = velocities(theta, v, l)
    heading = heading_vectors(theta)
    for i, j in pairs:
        rel = q[:, :, i] - q[:, :, j]
        dist = np.linalg.norm(rel, axis=-1)
        out[f"gap_{i}_{j}"] = dist - 2 * params.r
        rate = np.sum(rel * (vel[:, :, i] - vel[:, :, j]), axis=-1) / dist
        out[f"range_rate_{i}_{j}"] = rate
        outside = (angle_between(heading[:, :, i], -rel) > params.alpha_s) & (
            angle_between(heading[:, :, j], rel) > params.alpha_s
        )
        out[f"blind_{i}_{j}"] = (outside & (rate < 0)) * 1.0
    gaps = np.stack([out[f"gap_{i}_{j}"] for i, j in pairs], axis=-1)
    closest = np.argmin(gaps, axis=-1)[..., None]
    out["gap"] = gaps.min(axis=-1)
    rates = np.stack([out[f"range_rate_{i}_{j}"] for i, j in pairs], axis=-1)
    out["range_rate"] = np.take_along_axis(rates, closest, -1)[..., 0]
    out["blind"] = np.stack([out[f"blind_{i}_{j}"] for i, j in pairs], axis=-1).max(axis=-1)
    for name, x in {"u": u, "l": l, "v": v, "z_dev": q[..., 2] - q[:, :1, :, 2]}.items():
        out[name] = np.abs(x).max(axis=-1)
        out |= {f"{name}_{i}": x[..., i] for i in range(n)}
    return out


def test_every_signal_of_a_fleet_of_four_matches_numpy() -> None:
    rng = np.random.default_rng(4)
    q = rng.normal(size=(3, 6, 4, 3)) * 10
    theta, u, l, v = (rng.normal(size=(3, 6, 4)) for _ in range(4))
    params = Params()
    sig = signals_from_states(q, theta, u, l, v, params)
    expected = numpy_signals(q, theta, u, l, v, params)
    directed = directed_signals(q, theta, l, params, signal_names(4))  # the law's (their test)
    assert set(sig.values) == set(expected) | set(directed) == set(signal_names(4))
    assert expected["blind"].any() and not expected["blind"].all()  # both cases drawn
    for name, values in expected.items():
        np.testing.assert_allclose(sig[name], values, rtol=0, atol=1e-12, err_msg=name)
    for name, values in directed.items():  # computed from the recorded states: the same
        np.testing.assert_array_equal(sig[name], values, err_msg=name)
    only = signals_from_states(q, theta, u, l, v, params, names=["blind_1_3", "u_2", "gap"])
    assert list(only.values) == ["blind_1_3", "u_2", "gap"]
    np.testing.assert_array_equal(only["blind_1_3"], sig["blind_1_3"])


def test_a_nan_command_is_the_largest_magnitude() -> None:
    q = np.zeros((1, 2, 3, 3))
    q[0, :, 1, 0], q[0, :, 2, 0] = 5.0, 10.0
    u = np.array([[[0.1, np.nan, -0.3], [0.1, 0.2, -0.3]]])
    zeros = np.zeros((1, 2, 3))
    sig = signals_from_states(q, zeros, u, zeros, zeros + 0.4, Params(), names=["u", "v"])
    assert np.isnan(sig["u"][0, 0]) and sig["u"][0, 1] == 0.3 and np.all(sig["v"] == 0.4)


def test_names_are_checked_against_the_fleet() -> None:
    check_signal_names(["gap", "gap_0_2", "u_2"], 3)
    for bad, n in [("gapp", 3), ("gap_1_0", 3), ("gap_0_3", 3), ("u_3", 3)]:
        with pytest.raises(SignalError, match=bad):
            check_signal_names([bad], n)
    spec = parse_spec("always(u_2 <= 1)")
    with pytest.raises(SpecError, match="u_2"):
        spec.check_fleet(2)


@pytest.mark.parametrize(
    "text, problem",
    [
        ("always(gap >= ", "does not parse"),
        ("always(gapp >= 1)", "unknown signal 'gapp'"),
        ("always(gap)", "bare expression"),
        ("", "empty"),
    ],
)
def test_bad_specs_name_the_problem(text: str, problem: str) -> None:
    with pytest.raises(SpecError, match=problem):
        parse_spec(text)


def test_a_bound_off_the_grid_is_refused() -> None:
    with pytest.raises(SpecError, match="not a whole multiple"):
        parse_spec("eventually[0:0.03](gap >= 1)").check_dt(0.05)


def test_python_requirements_single_and_batched_agree(trace) -> None:
    sig = signals_from_trace(trace)
    single = load_requirement(f"{MODULE}:keeps_apart").margins(sig)
    batched = load_requirement(f"{MODULE}:keeps_apart_batch").margins(sig)
    spec = trace_robustness(parse_spec("always(gap >= 1.25)"), trace)
    assert single[0] == batched[0] == spec
    assert math.isfinite(spec)


@pytest.mark.parametrize(
    "name, problem",
    [
        ("raises", "raised ZeroDivisionError: no margin here"),
        ("says_yes", "returned 'yes', not a number"),
        ("too_few", "not 1 numbers"),
    ],
)
def test_a_faulty_requirement_is_one_line(trace, name: str, problem: str) -> None:
    with pytest.raises(RequirementError, match=problem) as info:
        load_requirement(f"{MODULE}:{name}").margins(signals_from_trace(trace))
    assert "\n" not in str(info.value)


def test_loading_needs_the_mark_and_consent() -> None:
    with pytest.raises(RequirementError, match="not marked"):
        load_requirement(f"{MODULE}:unmarked")
    with pytest.raises(RequirementError, match=r"package\.module:name"):
        load_requirement("nocolon")
    record = {"import": f"{MODULE}:keeps_apart"}
    with pytest.raises(ConsentError, match="nothing imported"):
        requirement_from_record(record, Consent(), "cx.json")
    typed = Consent(requirement=f"{MODULE}:keeps_apart")
    assert requirement_from_record(record, typed, "cx.json")
    assert requirement_from_record(record, Consent(trust_file=True), "cx.json")
