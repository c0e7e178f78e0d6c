"""The World dataclass: validation, files, --world parsing; scenarios, spaces, counterexample
files and the CLI carry it (the ideal world leaves every old file and output unchanged)."""

import json
import math
import re

import numpy as np
import pytest

from fovca_verify import paper_law
from fovca_verify.findings.counterexample import Counterexample, replay
from fovca_verify.findings.replay import check_replay
from fovca_verify.model.loading import Consent, controller_spec
from fovca_verify.model.scenarios import Scenario, ScenarioError, head_on
from fovca_verify.model.world import IDEAL, World, WorldError, parse_knob, world_with
from fovca_verify.search.evaluate import Evaluator, scenario_margins
from fovca_verify.search.spaces import PairSpace

NOISY = World(latency=0.1, bearing_noise=0.02, range_noise=0.05, p_miss=0.1, u_max=1.0,
              actuator_lag=0.2, wind=(0.05, 0.0, 0.0), seed=9)  # fmt: skip


@pytest.mark.parametrize(
    ("knobs", "message"),
    [
        ({"latency": -0.1}, "world latency=-0.1: must be finite and >= 0"),
        ({"bearing_noise": math.nan}, "world bearing_noise=nan: must not be NaN"),
        ({"detection_range": 0.0}, "world detection_range=0.0: must be > 0"),
        ({"u_max": -1.0}, "world u_max=-1.0: must be > 0"),
        ({"p_miss": 1.5}, "world p_miss=1.5: must be a probability in [0, 1]"),
        ({"wind": (1.0, 2.0)}, "world wind=(1.0, 2.0): must be 3 numbers"),
        ({"modes": ("avoid", "loiter")}, "world modes=('avoid', 'loiter'): each must be one of"),
        ({"seed": -1}, "world seed=-1: must be a whole number"),
        ({"range_noise": "x"}, "world range_noise='x': must be a real number"),
    ],
)
def test_bad_knobs_are_one_line(knobs, message):
    with pytest.raises(WorldError, match=re.escape(message)) as info:
        World(**knobs)
    assert "\n" not in str(info.value)


def test_ideal_and_round_trip():
    assert IDEAL.is_ideal and World().is_ideal and IDEAL.to_dict() == {}
    assert not NOISY.is_ideal and NOISY.perceives and NOISY.has_wind
    assert not World(u_max=1.0).perceives
    data = json.loads(json.dumps(NOISY.to_dict()))
    assert World.from_dict(data) == NOISY
    with pytest.raises(WorldError, match="unknown world knob 'gust'"):
        World.from_dict({"gust": 1})


def test_world_fits_its_scenario():
    with pytest.raises(
        WorldError, match=re.escape("latency=0.07: must be a whole number of steps dt=0.05")
    ):
        World(latency=0.07).check(2, 0.05)
    with pytest.raises(WorldError, match=re.escape("actuator_lag=0.01: must be 0 or >= dt=0.05")):
        World(actuator_lag=0.01).check(2, 0.05)
    with pytest.raises(WorldError, match="aircraft_wind: 1 entries for 2 aircraft"):
        World(aircraft_wind=((0, 0, 0),)).check(2, 0.05)
    assert World(latency=0.15).delay_steps(0.05) == 3
    winds = World(wind=(1, 0, 0), aircraft_wind=((0, 1, 0), (0, 0, 1))).wind_matrix(2)
    assert winds.tolist() == [[1, 1, 0], [1, 0, 1]]
    assert World(modes=("straight", "baseline2d")).mode_codes(2).tolist() == [1, 2]


def test_parse_knob():
    assert parse_knob("latency=0.1") == ("latency", 0.1)
    assert parse_knob("bearing_noise=2deg")[1] == pytest.approx(math.radians(2))
    assert parse_knob("wind=0.1,0,-0.02") == ("wind", (0.1, 0.0, -0.02))
    assert parse_knob("aircraft_wind=0,0,0/0.1,0,0")[1] == ((0, 0, 0), (0.1, 0, 0))
    assert parse_knob("modes=avoid,straight") == ("modes", ("avoid", "straight"))
    assert parse_knob("seed=4") == ("seed", 4)
    assert parse_knob("u_max=inf") == ("u_max", math.inf)
    for text, message in [("latency", "expected NAME=VALUE"), ("gust=1", "unknown knob 'gust'"),
                          ("latency=abc", "'abc' is not a number"),
                          ("seed=1.5", "'1.5' is not a whole number"),
                          ("wind_points=1", "come from a scenario or counterexample")]:  # fmt: skip
        with pytest.raises(WorldError, match=message):
            parse_knob(text)
    with pytest.raises(WorldError, match=r"^world: world p_miss=2.0: must be a probability"):
        world_with(IDEAL, ["p_miss=2"])
    assert world_with(IDEAL, []) is IDEAL


def test_scenario_files_carry_the_world(tmp_path):
    plain = head_on(steps=100)
    assert "world" not in plain.to_dict()  # old files and outputs unchanged
    old = tmp_path / "old.json"
    old.write_text(json.dumps(plain.to_dict()))
    assert Scenario.load(old).world == IDEAL
    noisy = plain.with_world(NOISY)
    path = tmp_path / "noisy.json"
    noisy.save(path)
    assert json.loads(path.read_text())["world"]["latency"] == 0.1
    loaded = Scenario.load(path)
    assert loaded.world == NOISY
    assert loaded.with_params(loaded.params.replace(K_a=2.0)).world == NOISY
    path.write_text(json.dumps({**plain.to_dict(), "world": {"latency": 0.07}}))
    with pytest.raises(
        ScenarioError, match=re.escape("scenario field 'world': world latency=0.07")
    ):
        Scenario.load(path)
    path.write_text(json.dumps({**plain.to_dict(), "world": [1]}))
    with pytest.raises(ScenarioError, match="scenario field 'world': world: expected an object"):
        Scenario.load(path)


def test_spaces_accept_a_world():
    space = PairSpace(steps=200, world=NOISY)
    x = np.full((3, space.dim), 0.4)
    assert space.decode(x).scenario(0).world == NOISY
    assert space.describe()["world"] == NOISY.to_dict()
    assert "world" not in PairSpace(steps=200).describe()
    evaluator = Evaluator(space, paper_law, "separation")
    values = evaluator(x)
    assert values[0] == scenario_margins(space.decode(x).scenario(0),
                                         evaluator.controller)["separation"].value  # fmt: skip
    ideal = Evaluator(PairSpace(steps=200), evaluator.controller, "separation")(x)
    assert values[0] != ideal[0]  # the world is applied


def test_a_python_controller_in_a_world_runs_on_the_reference():
    """The lean engine models no world: a non-ideal world goes to the reference simulate."""
    from fovca_verify.engines.properties import trace_margins
    from fovca_verify.engines.reference import simulate
    from fovca_verify.model.law import PaperLaw

    def python_law(q, theta, dest, params):
        return PaperLaw()(q, theta, dest, params)

    scenario = head_on(steps=300).with_world(NOISY)
    margins = scenario_margins(scenario, python_law)
    assert (
        margins["separation"].value
        == trace_margins(simulate(scenario, python_law))["separation"].value
    )
    on_kernel = scenario_margins(scenario, PaperLaw())["separation"].value
    assert margins["separation"].value == pytest.approx(on_kernel, abs=1e-9)


def test_counterexample_files_carry_the_world_and_replay_it(tmp_path):
    scenario = head_on(steps=1500).with_world(World(p_miss=1.0, seed=2))
    margin = scenario_margins(scenario, paper_law)["separation"]
    assert margin.violated  # blind to each other, they collide
    cx = Counterexample(
        property_name="separation", margin=margin.value, scenario=scenario,
        controller=controller_spec(paper_law), worst_time=margin.time, worst_where=margin.where,
    )  # fmt: skip
    path = tmp_path / "cx.json"
    cx.save(path, plot=False)
    loaded = Counterexample.load(path)
    assert loaded.scenario.world == scenario.world
    assert replay(loaded).value == cx.margin  # bit for bit
    check = check_replay(loaded, str(path), Consent())
    assert check.verdict == "identical"
    what_if = check_replay(loaded, str(path), Consent(), world=IDEAL)
    assert what_if.verdict is None and not what_if.violated  # seeing, they avoid


def test_cli_world_option(cli, tmp_path):
    code, out, _ = cli("simulate", "--example", "head-on", "--world", "p_miss=1", "--json")
    data = json.loads(out)
    assert code == 1 and data["collision"] and data["world"] == {"p_miss": 1.0}
    code, out, _ = cli("simulate", "--example", "head-on", "--json")
    assert code == 0 and "world" not in json.loads(out)
    code, _, err = cli("simulate", "--example", "head-on", "--world", "p_miss=2")
    assert code == 2 and err.startswith("fovca simulate: error: --world")
    assert len(err.strip().splitlines()) == 1
    code, _, err = cli("simulate", "--example", "head-on", "--world", "latency=0.07")
    assert code == 2 and "latency=0.07: must be a whole number of steps" in err
    out_dir = tmp_path / "fz"
    code, out, err = cli(
        "fuzz", "--space", "pair", "--budget", "64", "--property", "separation", "--world",
        "p_miss=1", "--steps", "300", "--min-gap", "2", "--max-gap", "6", "--out", out_dir,
        "--workers", "1", "--json",
    )  # fmt: skip
    summary = json.loads(out)
    assert summary["space"]["world"] == {"p_miss": 1.0}
    assert summary["counterexamples"], summary  # blind aircraft collide
    file = out_dir / summary["counterexamples"][0]
    assert Counterexample.load(file).scenario.world == World(p_miss=1.0)
    code, out, _ = cli("replay", file, "--json")
    assert code == 1 and json.loads(out)["verdict"] == "identical"
    code, out, _ = cli("replay", file, "--world", "p_miss=0", "--json")
    assert json.loads(out)["verdict"] is None


def test_verify_runs_its_campaigns_in_the_world(cli):
    from fovca_verify.studies.verify import VerifyConfig

    config = VerifyConfig(controller=paper_law, controller_spec={}, world=NOISY)
    assert {s.name for s in config.spaces()} == {"pair", "fig5", "swarm", "squeeze"}
    assert all(s.world == NOISY for s in config.spaces())
    assert all(s.world == IDEAL for s in VerifyConfig(controller=paper_law,
                                                      controller_spec={}).spaces())  # fmt: skip
    code, _, err = cli("verify", "--world", "u_max=-1", "--out", "/nonexistent/x")
    assert code == 2 and err.startswith("fovca verify: error: --world")
