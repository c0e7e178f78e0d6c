"""The built-in properties restated as STL specs over the signal vocabulary (issue 25;
the table in docs/requirements.md).

``separation`` is ``always(gap >= 0)`` up to the in-step closest approach. Within one Euler
step each aircraft moves on a straight segment, so the relative position is
``p(s) = p_k + s w`` for ``s`` in ``[0, dt]`` with ``w`` the (constant) relative velocity.
If the closest distance ``D`` of the step is inside it, at ``s*``, then ``p(s*)`` is
orthogonal to ``w`` and ``|p(s)|^2 = D^2 + (s - s*)^2 |w|^2``; one end of the step is at most
``dt / 2`` from ``s*``, so the nearer sample is at most ``sqrt(D^2 + (|w| dt / 2)^2)`` away.
Hence, with ``W`` a bound on the relative speed (``|qdot_i| = sqrt(v^2 + l^2)
<= v_plus sqrt(1 + climb_sine^2)`` within the input bounds, so ``W = 2 v_plus
sqrt(1 + climb_sine^2)``):

    0 <= spec margin - separation margin <= sqrt(D^2 + (W dt / 2)^2) - D
                                         <= min(W dt / 2, (W dt)^2 / (8 D)),

``D = separation margin + 2r`` (the closest centre distance). The verdicts can differ only
when the separation margin lies in ``[-bound, 0)``: a collision inside a step that no sample
shows. The bound is attained (a symmetric pass at full relative speed).

``input-bounds`` less its heading clause is ``always(v_i >= v_minus and v_i <= v_plus and
abs(l_i) <= climb_sine * v_i)`` for each aircraft: the same slacks, the same margin whenever
the heading's slack ``pi - |theta|`` is not the smallest (the heading is not a signal).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from fovca_verify.engines.reference import closest_approach, simulate
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.model.params import Params
from fovca_verify.requirements.property import RequirementProperty
from fovca_verify.requirements.stl import parse_spec
from fovca_verify.search.evaluate import scenario_margins
from fovca_verify.search.spaces import make_space, mutant_space

SEPARATION = RequirementProperty(spec=parse_spec("always(gap >= 0)"))

BATCHES: dict[str, dict[str, Any]] = {  # planted faults; seeded batches hold violations
    "printed-eq3": {"min_gap": 0.5, "max_gap": 4.0, "steps": 200},
    "coarse-dt": {"min_gap": 0.1, "max_gap": 1.5},  # dt = 1 s: large in-step dips
}


def dip_bound(distance: float, speed: float, dt: float) -> float:
    """The largest amount the sampled distance can exceed the in-step closest ``distance``."""
    return math.sqrt(distance**2 + (speed * dt / 2.0) ** 2) - distance


def test_the_dip_bound_is_attained_by_a_symmetric_pass() -> None:
    q = np.array([[[0.0, 0.0, 0.0], [-2.0, 2.0, 0.0]], [[0.0, 0.0, 0.0], [2.0, 2.0, 0.0]]])
    distance, _ = closest_approach(q)  # ends 2 sqrt 2 apart, 2 in the middle; |w| = 4, dt = 1
    sampled = float(np.linalg.norm(q[0, 1] - q[0, 0]))
    assert sampled - distance[0, 0] == pytest.approx(dip_bound(2.0, 4.0, 1.0), abs=1e-15)
    assert dip_bound(2.0, 4.0, 1.0) <= min(4.0 / 2, 4.0**2 / (8 * 2.0))


@pytest.fixture(scope="module", params=list(BATCHES))
def batch(request: pytest.FixtureRequest):
    mutant = MUTANTS[request.param]
    space = mutant_space(mutant, **BATCHES[request.param])
    encounters = space.decode(np.random.default_rng(7).random((24, space.dim)))
    return mutant, encounters


def test_separation_is_always_gap_at_least_0_within_the_in_step_dip(batch) -> None:
    mutant, encounters = batch
    params = encounters.params[0]
    speed = 2.0 * params.v_plus * math.sqrt(1.0 + params.climb_sine**2)
    spec = SEPARATION.batch_margins(encounters, mutant.law)  # as a --spec campaign evaluates
    built_in = np.array([scenario_margins(encounters.scenario(b), mutant.law)["separation"].value
                         for b in range(len(encounters))])  # fmt: skip
    bound = np.array([dip_bound(m + 2.0 * params.r, speed, params.dt) for m in built_in])
    assert np.all(spec >= built_in - 1e-9)
    assert np.all(spec - built_in <= bound + 1e-9)
    assert np.all((spec < 0) <= (built_in < 0))  # a sampled collision is a collision
    assert np.all((built_in < -bound - 1e-9) <= (spec < 0))  # deeper than a dip: both see it
    assert np.any(built_in < 0), "the batch holds no violation"
    assert np.mean((spec < 0) == (built_in < 0)) >= 0.9


def test_input_bounds_less_the_heading_is_a_spec() -> None:
    mutant = MUTANTS["no-saturation"]
    space = mutant_space(mutant, min_gap=0.5, max_gap=4.0, steps=200)
    encounters = space.decode(np.random.default_rng(3).random((12, space.dim)))
    p = encounters.params[0]
    clauses = [f"(v_{i} >= {p.v_minus!r}) and (v_{i} <= {p.v_plus!r}) and "
               f"(abs(l_{i}) <= {p.climb_sine!r} * v_{i})" for i in (0, 1)]  # fmt: skip
    prop = RequirementProperty(spec=parse_spec(f"always({' and '.join(clauses)})"))
    spec = prop.batch_margins(encounters, mutant.law)
    for b in range(len(encounters)):
        scenario = encounters.scenario(b)
        built_in = scenario_margins(scenario, mutant.law)["input-bounds"].value
        trace = simulate(scenario, mutant.law)
        heading = float(np.min(math.pi - np.abs(trace.theta[: trace.steps_done])))
        assert spec[b] >= built_in - 1e-9
        assert spec[b] == pytest.approx(built_in, abs=1e-9) or built_in == pytest.approx(heading)
        assert (spec[b] < 0) == (built_in < -1e-9) or heading < 0
    assert np.any(spec < 0), "the batch holds no violation"


def test_blind_approach_is_a_spec_up_to_its_premise_offset() -> None:
    """``always[0:H-dt]((blind_0_1 >= 0.5) implies (range_rate_0_1 >= 0))``: ``blind_0_1`` is 1
    only in the property's cells that close in, so a violated property has the same margin
    down to -0.5 (the premise's offset: ``max(-(1 - 0.5), rate)`` clips a deeper one at
    -0.5), and a property that holds gives a spec margin of at least 0.5. The planted fault:
    ``no-saturation-blind``'s law with a gentle vertical gain (``K_z = 0.05``), so that the
    batch holds violations on both sides of -0.5."""
    law = MUTANTS["no-saturation-blind"].law
    space = make_space("pair", base=Params(K_z=0.05), min_gap=0.5, max_gap=6.0, steps=200)
    encounters = space.decode(np.random.default_rng(11).random((96, space.dim)))
    horizon = (encounters.steps - 1) * encounters.params[0].dt  # the property's steps 0..T-1
    text = f"always[0:{horizon:.2f}]((blind_0_1 >= 0.5) implies (range_rate_0_1 >= 0))"
    spec = RequirementProperty(spec=parse_spec(text)).batch_margins(encounters, law)
    built_in = np.array([scenario_margins(encounters.scenario(b), law)["blind-approach"].value
                         for b in range(len(encounters))])  # fmt: skip
    violated = built_in < 0
    np.testing.assert_allclose(spec[violated], np.maximum(built_in[violated], -0.5), atol=1e-9)
    assert np.all(spec[~violated] >= 0.5)
    assert np.all((spec < 0) == violated)  # the same verdicts
    assert np.any((built_in > -0.5) & violated) and np.any(built_in < -0.5), "both regimes"
