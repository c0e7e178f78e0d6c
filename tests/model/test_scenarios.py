import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import (
    EXAMPLES,
    Scenario,
    ScenarioError,
    example,
    fig5_draw,
    fig5_encounter,
    fig5_scenario,
    ring,
    swarm,
)


def test_json_round_trip(tmp_path):
    s = example("crossing", Params(alpha_s=2.0))
    path = tmp_path / "s.json"
    s.save(path)
    back = Scenario.load(path)
    assert back.params == s.params and back.steps == s.steps and back.name == s.name
    np.testing.assert_array_equal(back.q0, s.q0)
    np.testing.assert_array_equal(back.dest, s.dest)


def test_hand_written_file_with_partial_params(tmp_path):
    path = tmp_path / "s.json"
    path.write_text(json.dumps({
        "q0": [[0, 0, 0], [30, 0, 0]], "theta0": [0, 3.14159], "dest": [[60, 0, 0], [-30, 0, 0]],
        "steps": 100, "params": {"dt": 0.1, "K_avoid": 40},
    }))  # fmt: skip
    s = Scenario.load(path)
    assert s.params.dt == 0.1 and s.params.K_avoid == 40 and s.params.v_plus == 0.5


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", "not valid JSON"),
        ("[1, 2]", "expected a JSON object"),
        ('{"q0": [[0,0,0]], "theta0": [0], "dest": [[1,1,1]]}', "missing field 'steps'"),
        ('{"q0": [[0,0]], "theta0": [0], "dest": [[1,1,1]], "steps": 1}', "'q0': shape (1, 2)"),
        ('{"q0": [[0,0,0]], "theta0": [0, 1], "dest": [[1,1,1]], "steps": 1}', "'theta0'"),
        ('{"q0": [[0,0,"x"]], "theta0": [0], "dest": [[1,1,1]], "steps": 1}', "'q0': expected"),
        ('{"q0": [[0,0,NaN]], "theta0": [0], "dest": [[1,1,1]], "steps": 1}', "NaN"),
        ('{"q0": [[0,0,0]], "theta0": [0], "dest": [[1,1,1]], "steps": 1.5}', "'steps'"),
        ('{"q0": [[0,0,0]], "theta0": [0], "dest": [[1,1,1]], "steps": -1}', "'steps'"),
        ('{"q0": [[0,0,0]], "theta0": [0], "dest": [[1,1,1]], "steps": 1, "params": {"r": -1}}',
         "parameter r=-1.0"),
        ('{"q0": [[0,0,0]], "theta0": [0], "dest": [[1,1,1]], "steps": 1, "params": {"x": 1}}',
         "unknown parameter 'x'"),
        ('{"q0": [[0,0,0], [1.5,0,0]], "theta0": [0, 0], "dest": [[1,1,1], [2,2,2]], "steps": 1}',
         "aircraft 0 and 1 overlap at t=0"),
    ],
)  # fmt: skip
def test_bad_files_give_one_clear_line(tmp_path, content, message):
    path = tmp_path / "bad.json"
    path.write_text(content)
    with pytest.raises(ScenarioError) as info:
        Scenario.load(path)
    assert message in str(info.value) and "\n" not in str(info.value)
    assert str(path) in str(info.value)


def test_missing_file():
    with pytest.raises(ScenarioError, match="cannot be read"):
        Scenario.load("/nonexistent/scenario.json")


def test_fig5_draw_ranges_and_purity():
    draws = np.array([fig5_draw(7, i) for i in range(2000)])
    assert np.all(np.abs(draws[:, 0]) <= 6) and np.all(np.abs(draws[:, 1]) <= 0.8 * math.pi)
    assert np.all(np.abs(draws[:, 2]) <= 4)
    # a pure function of (seed, index): the same whatever was drawn before
    assert fig5_draw(7, 1234) == tuple(draws[1234])
    assert fig5_draw(8, 1234) != tuple(draws[1234])


def test_fig5_undisturbed_tracks_pass_at_e_h_distance():
    e, psi, h = 3.0, 0.7, -2.0
    s = fig5_encounter(e, psi, h)
    # both reach their reference point after half_length / v = 45 / 0.5 = 90 s; then apart by
    # |(0, 0, 0) - (0, e, h)| = sqrt(9 + 4)
    direction = np.stack([np.cos(s.theta0), np.sin(s.theta0), np.zeros(2)], axis=-1)
    at_ref = s.q0 + 45.0 * direction
    assert np.linalg.norm(at_ref[1] - at_ref[0]) == pytest.approx(math.sqrt(13))
    assert s.dest[:, 2].tolist() == [0.0, h]  # each keeps its height
    assert s.theta0[1] == pytest.approx(math.pi + psi - 2 * math.pi)
    assert fig5_scenario(1, 2).steps == 3600


def test_ring_and_swarm():
    r = ring(6)
    assert r.n_aircraft == 6
    np.testing.assert_allclose(np.linalg.norm(r.q0, axis=1), 30.0)
    a, b = swarm(10, 3, 5), swarm(10, 3, 5)
    np.testing.assert_array_equal(a.q0, b.q0)
    assert not np.array_equal(swarm(10, 3, 6).q0, a.q0)
    shared = swarm(5, 0, 0, shared_destination=True)
    assert np.all(shared.dest == shared.dest[0])
    with pytest.raises(ScenarioError, match="cannot place"):
        swarm(50, 0, 0, box=5.0, height=2.0)


def test_every_example_builds():
    for name in EXAMPLES:
        assert example(name).n_aircraft >= 2
    with pytest.raises(ScenarioError, match="unknown"):
        example("loop-the-loop")


@settings(max_examples=30)
@given(st.data())
def test_space_strategies_draw_valid_scenarios(data):
    from fovca_verify.search.spaces import Fig5Space, PairSpace, ParamRange, SwarmSpace
    from fovca_verify.search.strategies import space_scenarios

    base = Params()
    pair = PairSpace(min_gap=2.0, max_gap=5.0, search_params=(ParamRange("K_avoid", 10, 90),))
    for space in (pair, Fig5Space(), SwarmSpace(fleet=3)):
        scenario = data.draw(space_scenarios(space))
        assert scenario.n_aircraft == (3 if space.name == "swarm" else 2)
        if space.name == "pair":
            gap = np.linalg.norm(scenario.q0[1] - scenario.q0[0]) - 2 * base.r
            assert 2.0 - 1e-9 <= gap <= 5.0 + 1e-9
            assert 10 <= scenario.params.K_avoid <= 90
