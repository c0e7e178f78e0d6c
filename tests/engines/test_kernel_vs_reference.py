"""Differential test: the numba kernel and the readable reference are one law (to 1e-9)."""

import numpy as np
from hypothesis import event, example, given
from hypothesis import strategies as st

from fovca_verify.engines.kernel import STATUS_NAMES, kernel_commands, simulate_batch
from fovca_verify.engines.reference import simulate
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import Scenario
from fovca_verify.search import strategies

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


def _distance(q_a, theta_a, q_b, theta_b) -> float:
    """Largest difference between two states (headings compared on the circle)."""
    turn = np.abs(np.angle(np.exp(1j * (theta_a - theta_b))))
    return float(max(np.abs(q_a - q_b).max(initial=0.0), turn.max(initial=0.0)))


def _close(q_a, theta_a, q_b, theta_b, tol=1e-9) -> bool:
    scale = 1.0 + max(np.abs(q_b).max(initial=0.0), np.abs(theta_b).max(initial=0.0))
    return _distance(q_a, theta_a, q_b, theta_b) <= tol * scale


STEP_TOLERANCE = 1e-12
"""One kernel step from a reference state lands this close (times the state's scale) to the
next reference state: rounding, not drift (the rollout tests' 1e-9 would let a per-step
error of 1e-10 through)."""


def rollouts_part_at_a_discontinuity(scenario, law, trace) -> bool:
    """Shadow the reference rollout with the kernel, one step at a time.

    Every kernel step taken from a reference state must land on the next reference state to
    :data:`STEP_TOLERANCE` (asserted): the two engines are one step map, to rounding. Their
    own rollouts may still part, when the law amplifies rounding (a heading error of exactly
    +-pi, a target straight below, a steep avoidance gradient): True when they do, and the
    caller then compares no rollout-level figure.
    """
    params, dest = scenario.params, scenario.dest[None]
    q_own, theta_own = scenario.q0, scenario.theta0
    parted = False
    for k in range(trace.steps_done):
        step = simulate_batch(trace.q[k][None], trace.theta[k][None], dest, 1, params, law,
                              monitor=False)  # fmt: skip
        assert _close(step.final_q[0], step.final_theta[0], trace.q[k + 1], trace.theta[k + 1],
                      STEP_TOLERANCE), f"step {k}: the kernel's step map differs"  # fmt: skip
        if not parted:
            own = simulate_batch(q_own[None], theta_own[None], dest, 1, params, law, monitor=False)
            q_own, theta_own = own.final_q[0], own.final_theta[0]
            parted = not _close(q_own, theta_own, trace.q[k + 1], trace.theta[k + 1])
    return parted


KNIFE_PARAMS = dict(v_plus=1.0, v_minus=1.0, alpha_s=2.0, r=1.0, R_a=1.0, R_s=19.0, K_a=2.125)
KNIFE_EDGE = Scenario(  # found by hypothesis: aircraft 4 passes 0.05 from its destination,
    # which ends up straight behind it to rounding (heading error +-pi) at step 23
    q0=np.array([[0, 0, 0], [0, 0, 3], [0, 0, -3], [1, 2, 0], [1, 10, 5], [2, 0, 1.0]]),
    theta0=np.zeros(6),
    dest=np.zeros((6, 3)),
    steps=23,
    params=Params(**KNIFE_PARAMS, K_z=0.0, K_nav=1.0, K_avoid=0.0, rho=0.0, dt=0.5, k_yaw=0.0),
)


PARALLEL_TIE = Scenario(  # found by hypothesis: aircraft 1 and 2 fly in parallel 0.5 apart,
    # the same minimum as pair (0, 1) at t = 0 to rounding
    q0=np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]),
    theta0=np.array([0.0, 1.95703125, 1.95703125]),
    dest=np.zeros((3, 3)),
    steps=7,
    params=Params(
        v_plus=0.5066027498501454,
        v_minus=0.5066027498501454,
        alpha_s=1.0,
        r=0.25,
        R_a=0.0,
        R_s=1.0,
        K_a=0.0,
        K_z=0.0,
        K_nav=0.0,
        K_avoid=0.0,
        rho=0.0,
        dt=0.4071672982956804,
        k_yaw=0.0,
    ),
)


@given(strategies.scenarios(max_steps=40), laws)
@example(KNIFE_EDGE, PaperLaw(bearing="printed", saturate_vertical=False))
@example(PARALLEL_TIE, PaperLaw(saturate_vertical=False, wrap_heading_error=False))
def test_rollouts_agree(scenario, law):
    trace = simulate(scenario, law)
    if rollouts_part_at_a_discontinuity(scenario, law, trace):
        event("rollouts part at a discontinuity of the law")
        return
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
    if summary.min_gap < np.inf and not closest_approach_is_a_tie(trace, summary.min_gap):
        np.testing.assert_allclose(
            batch.min_time[0], summary.min_separation_time, rtol=1e-9, atol=1e-9
        )
        assert tuple(batch.pair[0]) == summary.pair


def closest_approach_is_a_tie(trace, min_gap: float, tolerance: float = 1e-9) -> bool:
    """Whether gaps within ``tolerance`` of the minimum occur at two times or pairs (two
    aircraft flying in parallel, say): rounding then decides which one each engine reports."""
    gaps, times = trace.pair_gaps()
    steps, pairs = np.nonzero(gaps <= min_gap + tolerance)
    places = {(round(float(times[k, p]), 9), int(p)) for k, p in zip(steps, pairs, strict=True)}
    if len(places) > 1:
        event("the closest approach is a tie: time and pair are rounding's choice")
    return len(places) > 1


@given(strategies.scenarios(max_steps=40), laws)
def test_property_margins_agree(scenario, law):
    from fovca_verify.engines.properties import batch_margins, trace_margins

    trace = simulate(scenario, law)
    if rollouts_part_at_a_discontinuity(scenario, law, trace):
        event("rollouts part at a discontinuity of the law")
        return
    reference = trace_margins(trace)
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
