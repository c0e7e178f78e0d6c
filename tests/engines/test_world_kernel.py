"""The world's knobs in the kernel and the reference: one model (differential), each knob has
its effect, the ideal world is today's path bit for bit, and the ledger's T-wind holds.

Over 2000 steps the kernel and the reference are compared in the ideal world and under the
perception knobs and signals. Some long runs at dt = 0.125 drift apart by 0.2-0.3 (the ideal
world at fleet seed 3103; latency, lag, mixed modes and a detection range at fleet seed 0,
agreeing to 2e-12 for 1000 steps first), far more than one ulp on the start state moves
either: that is open (reported with issue 22), marked on the ``slow`` variant, not hidden by a
tolerance."""

import dataclasses
import math
import re

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from fovca_verify.engines.kernel import KERNEL_PROPERTIES, simulate_batch
from fovca_verify.engines.properties import trace_margins
from fovca_verify.engines.reference import simulate
from fovca_verify.model.law import PaperLaw, baseline_2d
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import Scenario, above, crossing, head_on, ring
from fovca_verify.model.world import IDEAL, World, WorldError


def kernel(scenario: Scenario, law=PaperLaw(), world=None, monitor=True):
    return simulate_batch(
        scenario.q0[None], scenario.theta0[None], scenario.dest[None], scenario.steps,
        scenario.params, law, monitor, scenario.world if world is None else world,
    )  # fmt: skip


def reference_margins(scenario: Scenario, law=PaperLaw()) -> np.ndarray:
    margins = trace_margins(simulate(scenario, law))
    return np.array([margins[name].value for name in KERNEL_PROPERTIES])


def assert_margins_agree(fast: np.ndarray, ref: np.ndarray, tol: float = 1e-9) -> None:
    assert np.array_equal(np.isinf(fast), np.isinf(ref)), (fast, ref)
    assert np.array_equal(np.isnan(fast), np.isnan(ref)), (fast, ref)
    finite = np.isfinite(ref)
    diff = np.abs(fast[finite] - ref[finite])
    assert np.all(diff <= tol * (1.0 + np.abs(ref[finite]))), (fast, ref)


_vector = st.tuples(*[st.floats(-0.2, 0.2, allow_nan=False)] * 3)


@st.composite
def worlds(draw: st.DrawFn, n: int, dt: float = 0.05) -> World:
    """A world with any subset of knobs on, at values a small UAV could meet (the latency a
    whole number of steps ``dt``)."""
    knobs: dict = {}
    if draw(st.booleans()):
        knobs["latency"] = dt * draw(st.integers(0, 10))
    if draw(st.booleans()):
        knobs["bearing_noise"] = draw(st.floats(0.0, 0.2))
    if draw(st.booleans()):
        knobs["range_noise"] = draw(st.floats(0.0, 0.3))
    if draw(st.booleans()):
        knobs["detection_range"] = draw(st.floats(0.5, 25.0))
    if draw(st.booleans()):
        knobs["p_miss"] = draw(st.floats(0.0, 1.0))
    if draw(st.booleans()):
        knobs["u_max"] = draw(st.floats(0.05, 5.0))
    if draw(st.booleans()):
        knobs["actuator_lag"] = draw(st.floats(max(0.05, dt), 2.0))
    if draw(st.booleans()):
        knobs["wind"] = draw(_vector)
    if draw(st.booleans()):
        knobs["aircraft_wind"] = tuple(draw(_vector) for _ in range(n))
    if draw(st.booleans()):
        knobs["modes"] = tuple(draw(st.sampled_from(["avoid", "straight", "baseline2d"]))
                               for _ in range(n))  # fmt: skip
    if draw(st.booleans()):  # adversarial signals (fovca_verify.model.disturbance)
        k = draw(st.integers(1, 4))
        coord = st.floats(-0.2, 0.2, allow_nan=False)
        if draw(st.booleans()):
            knobs["wind_points"] = draw(st.lists(coord, min_size=3 * k * n, max_size=3 * k * n)
                                        .map(lambda v: np.reshape(v, (k, n, 3))))  # fmt: skip
        if draw(st.booleans()):  # up to 3 rad: far beyond T-bearing (sensed-blind-approach)
            scale = draw(st.sampled_from([1.0, 15.0]))
            knobs["bearing_points"] = draw(
                st.lists(coord, min_size=k * n, max_size=k * n).map(
                    lambda v: scale * np.reshape(v, (k, n))
                )
            )
        if draw(st.booleans()):
            knobs["miss_points"] = draw(st.lists(st.sampled_from([0.0, 1.0]), min_size=k * n,
                                                 max_size=k * n)
                                        .map(lambda v: np.reshape(v, (k, n))))  # fmt: skip
        knobs["signal_horizon"] = draw(st.floats(0.5, 8.0))
        knobs["signal_interpolation"] = draw(st.sampled_from(["linear", "constant"]))
    knobs["seed"] = draw(st.integers(0, 2**40))
    return World(**knobs)


def generic_fleet(seed: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A fleet drawn by numpy (generic values: hypothesis's simple ones, a target straight
    below or exactly behind, make the law amplify rounding, as test_kernel_vs_reference
    shows; here the knobs are what hypothesis explores)."""
    rng = np.random.default_rng(seed)
    while True:
        q = rng.uniform(-12.0, 12.0, (n, 3)) * np.array([1.0, 1.0, 0.3])
        i, j = np.triu_indices(n, k=1)
        if np.all(np.linalg.norm(q[i] - q[j], axis=-1) > 2.5):
            break
    theta = rng.uniform(-math.pi, math.pi, n)
    heading = rng.uniform(-math.pi, math.pi, n)
    dest = q + 80.0 * np.stack([np.cos(heading), np.sin(heading), rng.uniform(-0.1, 0.1, n)], 1)
    return q, theta, dest


@settings(max_examples=40)
@given(st.integers(0, 2**32), st.integers(2, 5), st.data(),
       st.sampled_from([PaperLaw(), baseline_2d, PaperLaw(bearing="printed")]))  # fmt: skip
def test_kernel_and_reference_agree_in_any_world(seed, n, data, law):
    q, theta, dest = generic_fleet(seed, n)
    world = data.draw(worlds(n))
    scenario = Scenario(q, theta, dest, data.draw(st.integers(0, 120)), Params(), "w", world)
    fast = kernel(scenario, law)
    trace = simulate(scenario, law)
    ref = trace_margins(trace)
    assert int(fast.steps_done[0]) == trace.steps_done
    np.testing.assert_allclose(fast.final_q[0], trace.q[-1], rtol=1e-9, atol=1e-9)
    assert_margins_agree(fast.margins[0], np.array([ref[n].value for n in KERNEL_PROPERTIES]))


@st.composite
def perception_worlds(draw: st.DrawFn, n: int, dt: float) -> World:
    """The ideal world, or one with the perception knobs and signals of ``sensed-blind-approach``
    (latency, ``p_miss``, bearing errors up to 3 rad, miss patterns). The other knobs in
    2000-step runs are not held to the reference here: see the module's note."""
    knobs: dict = {"seed": draw(st.integers(0, 2**40))}
    if draw(st.booleans()):
        knobs["latency"] = dt * draw(st.integers(0, 10))
    if draw(st.booleans()):
        knobs["p_miss"] = draw(st.floats(0.0, 1.0))
    k = draw(st.integers(1, 4))
    if draw(st.booleans()):
        knobs["bearing_points"] = np.reshape(draw(st.lists(st.floats(-3.0, 3.0), min_size=k * n,
                                                           max_size=k * n)), (k, n))  # fmt: skip
    if draw(st.booleans()):
        pattern = st.lists(st.sampled_from([0.0, 1.0]), min_size=k * n, max_size=k * n)
        knobs["miss_points"] = np.reshape(draw(pattern), (k, n))
    if "bearing_points" in knobs or "miss_points" in knobs:
        knobs["signal_horizon"] = draw(st.floats(0.5, 8.0))
    return World(**knobs)


def _long_runs_agree(seed: int, dt: float, data: st.DataObject) -> None:
    """Over 2000 steps the closed loop can amplify rounding (a chattering heading grows a
    1e-16 difference about 1.3x per step: seed 140211 at dt = 0.015625 reaches 0.018 in the
    ideal world), so the tolerance is what one ulp on the start positions moves the kernel
    itself (100 times it, at least 1e-9); a run whose stop or applied properties change under
    that ulp is rounding-chaotic there and is not compared."""
    q, theta, dest = generic_fleet(seed, 3)
    world = data.draw(perception_worlds(3, dt))
    scenario = Scenario(q, theta, dest, 2000, Params(dt=dt), "w", world)
    fast = kernel(scenario)
    nudged = kernel(dataclasses.replace(scenario, q0=np.nextafter(q, np.inf)))
    same_shape = int(nudged.steps_done[0]) == int(fast.steps_done[0]) and np.array_equal(
        np.isinf(nudged.margins[0]), np.isinf(fast.margins[0])
    )
    assume(same_shape)
    spread = float(np.max(np.abs(nudged.final_q[0] - fast.final_q[0])))
    tol = max(1e-9, 100.0 * spread)
    trace = simulate(scenario)
    ref = trace_margins(trace)
    assert int(fast.steps_done[0]) == trace.steps_done
    np.testing.assert_allclose(fast.final_q[0], trace.q[-1], rtol=tol, atol=tol)
    both = np.isfinite(fast.margins[0]) & np.isfinite(nudged.margins[0])
    moved = np.abs(nudged.margins[0][both] - fast.margins[0][both])
    margin_tol = max(1e-9, 100.0 * float(np.max(moved, initial=0.0)))
    assert_margins_agree(fast.margins[0], np.array([ref[n].value for n in KERNEL_PROPERTIES]),
                         margin_tol)  # fmt: skip


def test_the_long_run_tolerance_is_tight_where_the_loop_is_calm():
    """The tolerance above cannot hide a fault: on a calm head-on run (no chatter) one ulp
    moves the kernel by far less than 1e-9, and the reference agrees to 1e-9."""
    scenario = dataclasses.replace(head_on(), steps=2000)
    fast = kernel(scenario)
    nudged = kernel(dataclasses.replace(scenario, q0=np.nextafter(scenario.q0, np.inf)))
    assert float(np.max(np.abs(nudged.final_q[0] - fast.final_q[0]))) < 1e-11
    np.testing.assert_allclose(fast.final_q[0], simulate(scenario).q[-1], rtol=1e-9, atol=1e-9)


@settings(max_examples=3, deadline=None, derandomize=True)
@given(st.integers(0, 2**32), st.floats(0.01, 0.2), st.data())
def test_kernel_and_reference_agree_over_2000_steps_at_any_dt(seed, dt, data):
    """N = 3, 2000 steps, dt from 0.01 to 0.2, the perception knobs and signals (miss patterns
    included): the default run draws the same few every time (derandomized: the open drift of
    test_the_open_long_run_drift_reproducer must not make it flaky)."""
    _long_runs_agree(seed, dt, data)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="open (issue 22): over 2000 steps at dt = 0.125 kernel and reference drift apart "
    "beyond what one ulp on the start moves the kernel (fleet seed 3103, ideal world: 0.31); "
    "rounding chaos of a chattering heading, or a fault: not yet known",
)
def test_the_open_long_run_drift_reproducer():
    """The reproducer the 40-example search found, kept deterministic: it fails today
    (strict: when the engines are made to agree here, this test says so)."""
    q, theta, dest = generic_fleet(3103, 3)
    scenario = Scenario(q, theta, dest, 2000, Params(dt=0.125), "w", IDEAL)
    fast = kernel(scenario)
    np.testing.assert_allclose(fast.final_q[0], simulate(scenario).q[-1], rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("make", [head_on, crossing, lambda: ring(4, steps=800)])
def test_the_ideal_world_is_todays_path_bit_for_bit(make):
    """An explicit ideal world is the default; a neutral non-ideal world (every knob at a value
    that changes nothing) runs the world path and lands on the same margins to rounding."""
    scenario = make()
    default = kernel(scenario)
    explicit = kernel(scenario, world=World())
    assert np.array_equal(default.margins, explicit.margins, equal_nan=True)
    assert np.array_equal(default.final_q, explicit.final_q)
    neutral = World(modes=("avoid",) * scenario.n_aircraft, aircraft_wind=())
    assert not neutral.is_ideal
    world_path = kernel(scenario, world=neutral)
    np.testing.assert_allclose(world_path.margins, default.margins, rtol=1e-12, atol=1e-12)
    ref_default = simulate(scenario)
    ref_world = simulate(scenario.with_world(neutral))
    np.testing.assert_allclose(ref_world.q, ref_default.q, rtol=0, atol=1e-12)


def test_noise_is_a_pure_function_of_its_key():
    from fovca_verify.model.noise import perception_draw

    keys = [(s, k, i, j) for s in (0, 7) for k in (0, 5, 999) for i in range(3) for j in range(3)]
    forward = [perception_draw(*key) for key in keys]
    backward = [perception_draw(*key) for key in reversed(keys)][::-1]
    assert forward == backward
    assert len(set(forward)) == len(keys)  # every key its own draw
    scenario = head_on(steps=600).with_world(World(bearing_noise=0.1, range_noise=0.2, seed=3))
    first, again = kernel(scenario), kernel(scenario)
    assert np.array_equal(first.margins, again.margins)
    other = kernel(scenario, world=scenario.world.replace(seed=4))
    assert not np.array_equal(first.final_q, other.final_q)


def test_noise_draws_are_standard():
    from fovca_verify.model.noise import perception_draw

    draws = np.array([perception_draw(11, k, 0, 1) for k in range(20000)])
    normals, uniform = draws[:, :3], draws[:, 3]
    assert np.all(np.abs(normals.mean(axis=0)) < 0.03)
    assert np.all(np.abs(normals.std(axis=0) - 1.0) < 0.03)
    assert abs(uniform.mean() - 0.5) < 0.01 and uniform.min() >= 0.0 and uniform.max() < 1.0


def test_bearing_noise_keeps_the_range_and_range_noise_keeps_the_bearing():
    from fovca_verify.model.noise import perceived_offset

    d = np.array([8.0, -3.0, 1.5])
    dx, dy, dz = d
    _, *bearing_only = perceived_offset(dx, dy, dz, 2.0, 1, 2, 0, 1, 0.1, 0.0, math.inf, 0.0, 0.0)
    assert np.linalg.norm(bearing_only) == pytest.approx(np.linalg.norm(d), rel=1e-12)
    assert not np.allclose(bearing_only, d)
    _, *range_only = perceived_offset(dx, dy, dz, 2.0, 1, 2, 0, 1, 0.0, 0.1, math.inf, 0.0, 0.0)
    assert np.cross(range_only, d) == pytest.approx(np.zeros(3), abs=1e-12)
    seen, *exact = perceived_offset(dx, dy, dz, 2.0, 1, 2, 0, 1, 0.0, 0.0, math.inf, 0.0, 0.0)
    assert seen and exact == list(d)
    far = perceived_offset(dx, dy, dz, 2.0, 1, 2, 0, 1, 0.0, 0.0, 5.0, 0.0, 0.0)
    assert not far[0]  # gap 6.9 > detection range 5


def test_u_max_clips_the_turn_rate():
    scenario = head_on(steps=1500)
    free = simulate(scenario)
    assert np.abs(free.u).max() > 0.2
    clipped = simulate(scenario.with_world(World(u_max=0.1)))
    assert np.abs(clipped.u).max() == 0.1  # reached, never passed
    assert kernel(scenario, world=World(u_max=0.1)).rms_u[0] < kernel(scenario).rms_u[0]


def test_actuator_lag_delays_the_turn():
    """The applied turn rate follows u += dt/lag (clip(u_cmd) - u) from 0, in the reference
    (the commands recorded) and the kernel (the same RMS)."""
    scenario = head_on(steps=1500)
    lag, dt, u_max = 1.0, scenario.params.dt, 0.15
    commanded = []

    def recording(q, theta, dest, params):
        cmd = PaperLaw()(q, theta, dest, params)
        commanded.append(cmd.u.copy())
        return cmd

    world = World(actuator_lag=lag, u_max=u_max)
    lagged = simulate(scenario.with_world(world), recording)
    applied = np.zeros(2)
    for k, u_cmd in enumerate(commanded):
        applied = applied + dt / lag * (np.clip(u_cmd, -u_max, u_max) - applied)
        np.testing.assert_allclose(lagged.u[k], applied, rtol=1e-12, atol=1e-15)
    free = simulate(scenario)
    first = int(np.argmax(np.abs(free.u[:, 0]) > 0.05))  # the first strong command
    assert first > 0 and abs(lagged.u[first, 0]) < abs(free.u[first, 0])  # not there yet
    fast = kernel(scenario, world=world)
    assert fast.rms_u[0] == pytest.approx(float(np.sqrt(np.mean(lagged.u**2))), rel=1e-9)


def test_a_differential_wind_shifts_relative_motion():
    params = Params(K_nav=0.0)  # no pull to a fixed point: only relative motion matters
    scenario = Scenario(np.array([[0.0, 0, 0], [60.0, 40, 0]]), np.array([0.0, 0.0]),
                        np.zeros((2, 3)), 300, params)  # fmt: skip
    calm = simulate(scenario)
    windy = simulate(scenario.with_world(World(aircraft_wind=((0.1, 0, 0), (0, 0, 0)))))
    rel_calm = calm.q[:, 1] - calm.q[:, 0]
    rel_windy = windy.q[:, 1] - windy.q[:, 0]
    t = np.arange(len(rel_calm)) * params.dt
    np.testing.assert_allclose(rel_windy[:, 0], rel_calm[:, 0] - 0.1 * t, atol=1e-9)


def test_a_straight_aircraft_does_not_turn():
    scenario = head_on(steps=1500)
    world = World(modes=("avoid", "straight"))
    trace = simulate(scenario.with_world(world))
    assert np.all(trace.u[:, 1] == 0.0) and np.all(trace.l[:, 1] == 0.0)
    assert np.all(trace.v[:, 1] == scenario.params.v_plus)
    assert np.all(trace.theta[:, 1] == scenario.theta0[1])
    assert np.abs(trace.u[:, 0]).max() > 0.1  # the other still avoids
    result = kernel(scenario, world=world)
    assert result.final_theta[0, 1] == scenario.theta0[1]


def test_a_baseline_aircraft_holds_its_height():
    scenario = above(steps=1500)
    trace = simulate(scenario.with_world(World(modes=("baseline2d", "avoid"))))
    assert np.all(trace.l[:, 0] == 0.0) and np.any(trace.l[:, 1] != 0.0)


def test_missing_every_detection_is_no_avoidance():
    """p_miss = 1 (or a detection range below every gap): each aircraft flies as if alone,
    and the head-on pair collides."""
    scenario = head_on(steps=1500)
    one = [Scenario(scenario.q0[[a]], scenario.theta0[[a]], scenario.dest[[a]], scenario.steps,
                    scenario.params) for a in range(2)]  # fmt: skip
    alone = [simulate(s) for s in one]
    for world in (World(p_miss=1.0), World(detection_range=1e-6)):
        trace = simulate(scenario.with_world(world))
        assert trace.status == "contact"
        for a in range(2):
            # up to the last step, where a gap below 1e-6 is in detection range
            np.testing.assert_array_equal(trace.q[:-1, a], alone[a].q[: len(trace.q) - 1, 0])
        result = kernel(scenario, world=world)
        assert result.min_gap[0] < 0 and result.status[0] == 1  # contact
        assert result.min_gap[0] == pytest.approx(trace.summary().min_gap, abs=1e-9)
    assert kernel(scenario).min_gap[0] > 0  # while the law, seeing, avoids


def test_latency_uses_old_states():
    scenario = head_on(steps=1500)
    late = kernel(scenario, world=World(latency=1.0))
    assert late.min_gap[0] != kernel(scenario).min_gap[0]
    assert_margins_agree(
        late.margins[0], reference_margins(scenario.with_world(World(latency=1.0)))
    )


@pytest.mark.parametrize("wind", [(0.1, 0.0, 0.0), (-0.05, 0.2, 0.03)])
def test_uniform_wind_cancels_in_relative_motion(wind):
    """Ledger T-wind: a wind shared by every aircraft leaves the relative trajectory and the
    blind-approach margin unchanged (with no pull to a fixed point, K_nav = 0, the law reads
    relative states only); the same wind on one aircraft does not."""
    params = Params(K_nav=0.0)
    scenario = Scenario(np.array([[0.0, 0, 0], [3.0, -2.5, 0.4], [-4.0, 3.0, -0.3]]),
                        np.array([math.pi, 0.3, -0.2]), np.zeros((3, 3)), 400, params)  # fmt: skip
    calm = kernel(scenario)
    assert math.isfinite(calm.margin("blind-approach")[0])  # the property applies
    uniform = World(wind=wind)
    windy = kernel(scenario, world=uniform)
    assert windy.margin("blind-approach")[0] == pytest.approx(
        calm.margin("blind-approach")[0], abs=1e-12
    )
    assert windy.min_gap[0] == pytest.approx(calm.min_gap[0], abs=1e-12)
    shift = np.array(wind) * scenario.steps * params.dt
    np.testing.assert_allclose(windy.final_q[0] - shift, calm.final_q[0], atol=1e-9)
    ref_calm, ref_windy = simulate(scenario), simulate(scenario.with_world(uniform))
    rel = ref_calm.q[:, 1:] - ref_calm.q[:, :1]
    np.testing.assert_allclose(ref_windy.q[:, 1:] - ref_windy.q[:, :1], rel, atol=1e-9)
    one = World(aircraft_wind=(wind, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    lopsided = kernel(scenario, world=one)
    assert abs(lopsided.margin("blind-approach")[0] - calm.margin("blind-approach")[0]) > 1e-6


def test_the_kernel_refuses_a_world_that_does_not_fit():
    scenario = head_on(steps=10)
    with pytest.raises(
        WorldError, match=re.escape("latency=0.07: must be a whole number of steps")
    ):
        kernel(scenario, world=World(latency=0.07))
    with pytest.raises(WorldError, match="modes: 3 entries for 2 aircraft"):
        kernel(scenario, world=World(modes=("avoid",) * 3))
    assert IDEAL.is_ideal


@settings(max_examples=15)
@given(st.integers(0, 2**32), st.integers(2, 4), st.data())
def test_a_compiled_law_runs_in_any_world(seed, n, data):
    """The compiled-law path (examples/compiled_paper_law.py) takes the same world step."""
    from examples.compiled_paper_law import controller as compiled_paper

    q, theta, dest = generic_fleet(seed, n)
    world = data.draw(worlds(n))
    scenario = Scenario(q, theta, dest, data.draw(st.integers(0, 80)), Params(), "w", world)
    fast = kernel(scenario, compiled_paper)
    trace = simulate(scenario, compiled_paper)
    ref = trace_margins(trace)
    np.testing.assert_allclose(fast.final_q[0], trace.q[-1], rtol=1e-9, atol=1e-9)
    assert_margins_agree(fast.margins[0], np.array([ref[n].value for n in KERNEL_PROPERTIES]))
