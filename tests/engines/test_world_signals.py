"""Adversarial disturbance signals (item 2 of issue 15): interpolation, the kernel's per-run
signals, the search-space extension, and a counterexample with a searched wind that replays
bit for bit."""

import json
import math
import re

import numpy as np
import pytest

from fovca_verify import paper_law
from fovca_verify.engines.kernel import simulate_batch
from fovca_verify.engines.properties import trace_margins
from fovca_verify.engines.reference import simulate
from fovca_verify.findings.counterexample import Counterexample
from fovca_verify.findings.triage_world import sample_only_knobs
from fovca_verify.model.disturbance import (
    Disturbance,
    DisturbanceError,
    parse_disturbance,
    signal_at,
)
from fovca_verify.model.scenarios import head_on
from fovca_verify.model.world import IDEAL, World, WorldError, world_with
from fovca_verify.search.evaluate import Evaluator, scenario_margins
from fovca_verify.search.spaces import PairSpace, SwarmSpace


def value(points, t, horizon=10.0, linear=True):
    points = np.asarray(points, dtype=float).reshape(len(points), -1)
    out = np.empty(points.shape[1])
    signal_at(points, t, horizon, linear, out)
    return out.tolist()


def test_interpolation():
    points = [[0.0], [1.0], [3.0]]
    assert value(points, 0.0) == [0.0]
    assert value(points, 2.5) == [0.5]  # linear: points at 0, 5, 10
    assert value(points, 7.5) == [2.0]
    assert value(points, 10.0) == [3.0] and value(points, 50.0) == [3.0]  # held after H
    assert value(points, 3.0, linear=False) == [0.0]  # constant: thirds of the horizon
    assert value(points, 3.4, linear=False) == [1.0]
    assert value(points, 9.99, linear=False) == [3.0] and value(points, 11.0, linear=False) == [3.0]
    assert value([[2.0, -1.0]], 4.0) == [2.0, -1.0]  # one point: a constant


def test_signals_change_the_run_and_agree_with_the_reference():
    scenario = head_on(steps=1500)
    rng = np.random.default_rng(1)
    world = World(wind_points=rng.uniform(-0.1, 0.1, (5, 2, 3)).tolist(),
                  bearing_points=rng.uniform(-0.1, 0.1, (5, 2)).tolist(),
                  signal_horizon=75.0)  # fmt: skip
    trace = simulate(scenario.with_world(world))
    assert trace.wind is not None and trace.wind.shape == (1500, 2, 3)
    assert not np.allclose(trace.wind[0], trace.wind[-1])  # it varies
    fast = simulate_batch(scenario.q0[None], scenario.theta0[None], scenario.dest[None],
                          scenario.steps, scenario.params, world=world)  # fmt: skip
    ref = trace_margins(trace)
    assert fast.margin("separation")[0] == pytest.approx(ref["separation"].value, abs=1e-9)
    assert fast.margin("blind-approach")[0] == pytest.approx(ref["blind-approach"].value, abs=1e-9)
    plain = simulate(scenario)
    assert trace_margins(plain)["separation"].value != ref["separation"].value
    # the same points handed per run give the same batch
    wind, bearing, _ = world.signal_arrays(2)
    bare = world.replace(wind_points=(), bearing_points=())
    per_run = simulate_batch(scenario.q0[None], scenario.theta0[None], scenario.dest[None],
                             scenario.steps, scenario.params, world=bare,
                             signals=(wind[None], bearing[None]))  # fmt: skip
    assert np.array_equal(per_run.margins, fast.margins)
    with pytest.raises(
        WorldError, match=re.escape("signal_horizon=0.0: must be > 0 with a signal")
    ):
        simulate_batch(scenario.q0[None], scenario.theta0[None], scenario.dest[None], 10,
                       scenario.params, signals=(wind[None], None))  # fmt: skip


def test_a_search_space_with_a_disturbance():
    disturbance = Disturbance(wind=0.2, bearing=0.05, control_points=3)
    space = PairSpace(steps=300, disturbance=disturbance)
    plain = PairSpace(steps=300)
    assert space.dim == plain.dim + 3 * 2 * 2 + 3 * 2
    described = space.describe()["disturbance"]
    assert isinstance(described, dict) and described["wind"] == 0.2
    rng = np.random.default_rng(0)
    x = rng.random((6, space.dim))
    encounters = space.decode(x)
    assert encounters.wind_points is not None and encounters.bearing_points is not None
    assert encounters.wind_points.shape == (6, 3, 2, 3)
    assert np.all(np.abs(encounters.wind_points) <= 0.2) and np.all(
        encounters.wind_points[..., 2] == 0
    )
    assert np.all(np.abs(encounters.bearing_points) <= 0.05)
    np.testing.assert_array_equal(encounters.q0, plain.decode(x[:, : plain.dim]).q0)
    scenario = encounters.scenario(2)
    assert scenario.world.signal_horizon == 300 * 0.05
    np.testing.assert_array_equal(scenario.world.signal_arrays(2)[0], encounters.wind_points[2])
    evaluator = Evaluator(space, paper_law, "separation")
    batch = evaluator(x)
    one = [
        scenario_margins(encounters.scenario(b), paper_law)["separation"].value for b in range(6)
    ]
    assert batch.tolist() == one  # the batch with per-run signals == each run on its own
    assert SwarmSpace(
        fleet=3, steps=50, disturbance=Disturbance(bearing=0.1, control_points=2)
    ).dim == (SwarmSpace(fleet=3, steps=50).dim + 2 * 3)


def test_disturbance_options_are_one_line():
    assert parse_disturbance([]) is None
    d = parse_disturbance(["wind=0.1", "bearing=2deg"], 5, "constant")
    assert d == Disturbance(
        wind=0.1, bearing=math.radians(2), control_points=5, interpolation="constant"
    )
    bad = [(["gust=1"], "expected SIGNAL=BOUND"), (["wind=x"], "'x' is not a number"),
           (["wind=-1"], "wind=-1.0: must be a finite bound >= 0")]  # fmt: skip
    for args, message in bad:
        with pytest.raises(DisturbanceError, match=re.escape(message)):
            parse_disturbance(args)
    with pytest.raises(DisturbanceError, match="control_points 0: must be a whole number"):
        Disturbance(wind=0.1, control_points=0)


def fuzz_finding_replayed(cli, tmp_path, field, *args):
    """``fovca fuzz ARGS`` must find a counterexample whose file carries the signal ``field``
    and replays identical; returns the summary, the counterexample and the margin its file
    replays to with the signal removed (an old file, without the field, loads)."""
    out = tmp_path / "fz"
    code, text, _ = cli("fuzz", *args, "--out", out, "--workers", "1", "--json", "--no-triage")
    summary = json.loads(text)
    assert summary["counterexamples"], summary["best_margin"]
    path = out / summary["counterexamples"][0]
    cx = Counterexample.load(path)
    assert cx.margin < 0 and getattr(cx.scenario.world, field)
    code, text, _ = cli("replay", path, "--json")
    assert code == 1 and json.loads(text)["verdict"] == "identical"
    without = json.loads(path.read_text())
    del without["scenario"]["world"][field]
    without_path = tmp_path / "without.json"
    without_path.write_text(json.dumps(without))
    code, text, _ = cli("replay", without_path, "--json")
    return summary, cx, json.loads(text)["margin"]


def test_fuzz_finds_an_adversarial_wind_that_replays_bit_for_bit(cli, tmp_path):
    """A differential wind beyond the ledger's T-wind bound (|dw| < 2 m* = 0.0988) breaks
    Prop. 1: the falsifier finds the wind, the file carries it, replay is identical."""
    summary, cx, calm = fuzz_finding_replayed(
        cli, tmp_path, "wind_points",
        "--space", "pair", "--property", "blind-approach", "--budget", "3000",
        "--disturbance", "wind=0.3", "--control-points", "2", "--interpolation", "constant",
        "--steps", "400",
    )  # fmt: skip
    assert summary["space"]["disturbance"]["control_points"] == 2
    assert calm != cx.margin  # the signal is what the margin rests on
    code, _, err = cli("fuzz", "--disturbance", "gust=1", "--budget", "10", "--out", tmp_path / "x")
    assert code == 2 and err.startswith("fovca fuzz: error: --disturbance 'gust=1'")


def _batch(scenario, world, signals=(None, None, None)):
    s = scenario
    return simulate_batch(s.q0[None], s.theta0[None], s.dest[None], s.steps, s.params,
                          world=world, signals=signals)  # fmt: skip


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_miss_pattern_agrees_kernel_and_reference(seed):
    scenario = head_on(steps=1500)
    rng = np.random.default_rng(seed)
    pattern = (rng.random((6, 2)) < 0.5).astype(float)
    world = World(miss_points=pattern.tolist(), signal_horizon=75.0, signal_interpolation="linear",
                  bearing_noise=0.01 * seed, seed=seed)  # fmt: skip
    fast = _batch(scenario, world)
    ref = trace_margins(simulate(scenario.with_world(world)))
    assert fast.margin("separation")[0] == pytest.approx(ref["separation"].value, abs=1e-9)
    assert fast.margin("blind-approach")[0] == pytest.approx(ref["blind-approach"].value, abs=1e-9)
    per_run = _batch(scenario, world.replace(miss_points=()), (None, None, pattern[None]))
    assert np.array_equal(per_run.margins, fast.margins)
    assert "miss_points is read per step" in sample_only_knobs(world)[-1]  # no continuous tier
    # piecewise-constant whatever the interpolation: a blind interval ends where it ends
    assert World(miss_points=pattern.tolist(), signal_horizon=75.0).blind_at(12.6, 2).tolist() == (
        pattern[1].tolist()
    )


def test_an_all_blind_pattern_flies_as_alone_and_an_all_seeing_one_as_ideal():
    scenario = head_on(steps=1500)
    blind = _batch(scenario, World(miss_points=((1.0, 1.0),) * 4, signal_horizon=75.0))
    alone = _batch(scenario, World(p_miss=1.0))
    assert np.array_equal(blind.margins, alone.margins) and blind.margin("separation")[0] < 0
    seeing = _batch(scenario, World(miss_points=((0.0, 0.0),) * 4, signal_horizon=75.0))
    ideal = _batch(scenario, World())
    assert seeing.margin("separation")[0] == pytest.approx(ideal.margin("separation")[0], abs=1e-9)
    assert seeing.margin("separation")[0] > 0
    # the decoding: B = 1 reaches both ends, B = 0 is off, B outside [0, 1] is refused
    d = Disturbance(miss=1.0, control_points=4)
    ones, zeros = d.decode(np.ones((1, 8)), 2)[2], d.decode(np.zeros((1, 8)), 2)[2]
    assert ones is not None and ones.tolist() == np.ones((1, 4, 2)).tolist()
    assert zeros is not None and zeros.tolist() == np.zeros((1, 4, 2)).tolist()
    half = Disturbance(miss=0.25, control_points=1).decode(np.array([[0.7, 0.8]]), 2)[2]
    assert half is not None and half.tolist() == [[[0.0, 1.0]]]
    assert not Disturbance(miss=0.0).active
    with pytest.raises(DisturbanceError, match=re.escape("miss=1.5: must be in [0, 1]")):
        parse_disturbance(["miss=1.5"])
    with pytest.raises(WorldError, match=re.escape("miss_points: each must be 0 (sees) or 1")):
        World(miss_points=((0.5, 0.0),), signal_horizon=1.0)
    with pytest.raises(WorldError, match="miss_points=1"):
        world_with(IDEAL, ["miss_points=1"])


def test_fuzz_finds_a_blinding_pattern_that_replays_identical(cli, tmp_path):
    summary, _, seeing = fuzz_finding_replayed(
        cli, tmp_path, "miss_points",
        "--space", "pair", "--property", "separation", "--budget", "400",
        "--disturbance", "miss=1", "--control-points", "4", "--steps", "600",
    )  # fmt: skip
    assert summary["space"]["disturbance"]["miss"] == 1.0
    assert seeing > 0  # seeing, they avoid: the pattern broke separation
