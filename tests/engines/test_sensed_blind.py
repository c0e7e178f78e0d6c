"""``sensed-blind-approach`` (Prop. 1 from the controller's side) and the range-noise floor.

The property reads what each observer *perceives* (``perception.perceived_blind`` in the
reference, ``kernel._perceived_blind`` in the kernel); with exact perception it is
``blind-approach``. These tests break its evidence: a bearing error far beyond ``T-bearing``
or a sure miss makes two aircraft that see each other ahead believe they are blind, and the
range shrinks, while ``blind-approach`` (true bearings) still holds.
"""

import dataclasses
import math

import numpy as np
import pytest

from fovca_verify.engines.kernel import simulate_batch
from fovca_verify.engines.lean import lean_margins
from fovca_verify.engines.perception import perceived_blind, world_commands
from fovca_verify.engines.properties import trace_margins
from fovca_verify.engines.reference import simulate
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.noise import PERCEIVED_GAP_FLOOR, perceived_offset
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import Scenario, crossing, head_on
from fovca_verify.model.world import World


def _kernel(scenario: Scenario):
    return simulate_batch(
        scenario.q0[None], scenario.theta0[None], scenario.dest[None], scenario.steps,
        scenario.params, PaperLaw(), True, scenario.world,
    )  # fmt: skip


def _both(scenario: Scenario) -> tuple[float, float, float]:
    """(kernel sensed, reference sensed, reference blind) margins of ``scenario``."""
    ref = trace_margins(simulate(scenario))
    fast = _kernel(scenario).margin("sensed-blind-approach")[0]
    return float(fast), ref["sensed-blind-approach"].value, ref["blind-approach"].value


@pytest.mark.parametrize("make", [head_on, crossing])
def test_with_exact_perception_it_is_blind_approach_on_every_engine(make):
    scenario = make()
    ref = trace_margins(simulate(scenario))
    fast = _kernel(scenario)
    lean = lean_margins(scenario, PaperLaw()).margins
    for margins in (ref, lean):
        assert margins["sensed-blind-approach"].value == margins["blind-approach"].value
        assert margins["sensed-blind-approach"].time == margins["blind-approach"].time
    assert fast.margin("sensed-blind-approach")[0] == fast.margin("blind-approach")[0]


def _facing(steps: int = 200, **knobs) -> Scenario:
    """Two aircraft nose to nose, 10 apart: each sees the other dead ahead."""
    q = np.array([[0.0, 0.0, 0.0], [12.0, 0.0, 0.0]])
    theta = np.array([0.0, math.pi])
    dest = np.array([[200.0, 0.0, 0.0], [-200.0, 0.0, 0.0]])
    return Scenario(q, theta, dest, steps, Params(), "facing", World(**knobs))


@pytest.mark.parametrize(
    "knobs",
    [
        {"bearing_points": ((3.0, 3.0),), "signal_horizon": 10.0},  # 3 rad: ahead looks behind
        {"miss_points": ((1.0, 1.0),), "signal_horizon": 10.0},  # both blinded
        {"p_miss": 1.0},
    ],
)
def test_a_perception_fault_breaks_it_and_only_it(knobs):
    fast, ref, true_blind = _both(_facing(**knobs))
    assert ref < -0.9  # closing at about 2 v_plus while each believes the other behind
    assert fast == pytest.approx(ref, abs=1e-12)
    assert true_blind == math.inf  # never truly blind: blind-approach cannot see it


def test_a_bearing_error_inside_t_bearing_keeps_it():
    """A 1 degree azimuth error (below T-bearing's 5.489 deg) on a head-on encounter: the
    property applies (the aircraft turn away until they perceive each other behind) and holds."""
    world = World(bearing_points=((0.0175, 0.0175),), signal_horizon=10.0)
    fast, ref, _ = _both(dataclasses.replace(head_on(), world=world))
    assert 0.0 <= ref < math.inf and fast == pytest.approx(ref, abs=1e-12)


def test_perceived_blind_reads_the_perception():
    q = np.array([[0.0, 0.0, 0.0], [12.0, 0.0, 0.0]])
    theta = np.array([0.0, math.pi])
    exact = perceived_blind(q, theta, q, Params(), World(detection_range=100.0), 0)
    assert not exact.any()  # each sees the other dead ahead
    far = perceived_blind(q, theta, q, Params(), World(detection_range=5.0), 0)
    assert far[0, 1] and far[1, 0] and not far[0, 0]  # beyond detection: not in view
    world = World(bearing_points=((3.0, 0.0),), signal_horizon=1.0)
    turned = perceived_blind(q, theta, q, Params(), world, 0)
    assert turned[0, 1] and not turned[1, 0]  # only observer 0's azimuth is off


# -- the range-noise floor (noise.perceived_offset, shared by the kernel and the reference) --


def _close_pair(gap: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    q = np.array([[0.0, 0.0, 0.0], [2.0 + gap, 0.3, 0.0]])  # j just left of i's nose
    theta = np.array([0.0, math.pi])
    dest = np.array([[200.0, 0.0, 0.0], [-200.0, 0.3, 0.0]])
    return q, theta, dest


def test_range_noise_never_perceives_a_gap_at_or_below_zero():
    q, _, _ = _close_pair(1.0)
    d = q[1] - q[0]
    dx, dy, dz = d
    drawn = []
    for seed in range(2000):
        seen, px, py, pz = perceived_offset(
            dx, dy, dz, 2.0, seed, 0, 0, 1, 0.0, 0.3, math.inf, 0.0, 0.0
        )
        assert seen
        perceived = np.array([px, py, pz])
        drawn.append(np.linalg.norm(perceived) - 2.0)
        assert np.dot(perceived, d) > 0.0  # the direction is never reversed
    gaps = np.array(drawn)
    floor = 2.0 * PERCEIVED_GAP_FLOOR
    assert gaps.min() == pytest.approx(floor, rel=1e-12)
    assert 0.05 < np.mean(gaps <= floor * (1 + 1e-9)) < 0.25  # about 13.5% of draws floored


def test_the_yaw_term_never_reverses_under_range_noise_in_kernel_and_reference():
    """At a true gap of 1 with sigma = 0.3 the law turns away (u < 0) on every draw, in the
    reference (``world_commands``) and the kernel (one step: its heading change)."""
    q, theta, dest = _close_pair(1.0)
    params = Params()
    for seed in range(300):
        world = World(range_noise=0.3, seed=seed)
        u_ref = world_commands(PaperLaw(), q, theta, q, theta, dest, params, world, 0).u
        assert u_ref[0] < 0.0
        scenario = Scenario(q, theta, dest, 1, params, "close", world)
        fast = _kernel(scenario)
        ref = simulate(scenario)
        np.testing.assert_allclose(fast.final_theta[0], ref.theta[-1], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ref.u[0], u_ref, rtol=1e-12)


def test_a_best_margin_inside_the_tolerance_says_so():
    from fovca_verify.findings.triage import fmt_best_margin

    assert fmt_best_margin(-1.11e-16, "turn-bound") == (
        "-1.11e-16 (inside the tolerance 1e-09: not a violation)"
    )
    assert fmt_best_margin(-1e-3, "turn-bound") == "-0.001"  # beyond it: a violation, plain
    assert fmt_best_margin(0.5, "turn-bound") == "+0.5"
    assert fmt_best_margin(-1.11e-16, "separation") == "-1.11e-16"  # tolerance 0
    assert "never applied" in fmt_best_margin(None, "turn-bound")  # never a bare "n/a"


def test_a_campaign_of_its_own_only_where_perception_is_not_exact():
    from fovca_verify.engines.properties import PROPERTIES, campaign_properties

    assert "sensed-blind-approach" not in campaign_properties(World())
    assert campaign_properties(World(p_miss=0.1)) == tuple(PROPERTIES)
    assert campaign_properties(World(wind=(0.1, 0.0, 0.0))) == campaign_properties(World())
