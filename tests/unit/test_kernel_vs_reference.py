"""Differential test: the numba kernel and the readable reference are one law (to 1e-9)."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from fovca_verify import strategies
from fovca_verify.controller import PaperLaw
from fovca_verify.kernel import STATUS_NAMES, kernel_commands, simulate_batch
from fovca_verify.simulate import simulate

laws = st.builds(
    PaperLaw,
    kind=st.sampled_from(["paper", "baseline2d"]),
    bearing=st.sampled_from(["faithful", "printed"]),
    saturate_vertical=st.booleans(),
    wrap_heading_error=st.booleans(),
)


@given(strategies.params(), st.data(), laws)
def test_one_step_commands_agree(params, data, law):
    q, theta, dest = data.draw(strategies.fleets(r=params.r))
    reference = law(q, theta, dest, params)
    compiled = kernel_commands(q, theta, dest, params, law)
    for ref, fast in zip(reference, compiled, strict=True):
        np.testing.assert_allclose(fast, ref, rtol=1e-9, atol=1e-9)


@given(strategies.scenarios(max_steps=40), laws)
def test_rollouts_agree(scenario, law):
    trace = simulate(scenario, law)
    summary = trace.summary()
    batch = simulate_batch(
        scenario.q0[None], scenario.theta0[None], scenario.dest[None], scenario.steps,
        scenario.params, law,
    )  # fmt: skip
    assert STATUS_NAMES[int(batch.status[0])] == trace.status
    assert int(batch.steps_done[0]) == trace.steps_done
    np.testing.assert_allclose(batch.final_q[0], trace.q[-1], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(batch.final_theta[0], trace.theta[-1], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(batch.min_gap[0], summary.min_gap, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(batch.rms_u[0], summary.rms_turn_rate, rtol=1e-9, atol=1e-9)
    if summary.min_gap < np.inf:
        np.testing.assert_allclose(
            batch.min_time[0], summary.min_separation_time, rtol=1e-9, atol=1e-9
        )
        assert tuple(batch.pair[0]) == summary.pair


@given(strategies.scenarios(max_steps=40), laws)
def test_property_margins_agree(scenario, law):
    from fovca_verify.properties import batch_margins, trace_margins

    reference = trace_margins(simulate(scenario, law))
    batch = simulate_batch(
        scenario.q0[None], scenario.theta0[None], scenario.dest[None], scenario.steps,
        scenario.params, law,
    )  # fmt: skip
    compiled = batch_margins(batch, 0)
    for name, ref in reference.items():
        fast = compiled[name]
        assert ref.applied == fast.applied, name
        if ref.applied:
            np.testing.assert_allclose(fast.value, ref.value, rtol=1e-9, atol=1e-9)
            assert fast.violated == ref.violated or abs(ref.value + ref.tolerance) < 1e-9
