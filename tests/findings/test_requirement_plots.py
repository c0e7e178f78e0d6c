"""The robustness-over-time and sensing-timeline figures (issue 25, item 4): the arrays they
draw, checked on hand-built straight-line runs, and the PNGs written."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from fovca_verify.campaigns.summary import CampaignSummary, finding_record, summary_markdown
from fovca_verify.engines.reference import Trace, build_trace
from fovca_verify.findings.counterexample import Counterexample
from fovca_verify.findings.plots import save_figure
from fovca_verify.findings.requirement_plots import (
    MAX_PAIR_ROWS,
    companion_paths,
    python_requirement_figure,
    robustness_series,
    sensing_figure,
    write_run_figures,
)
from fovca_verify.findings.sensing import intervals, sensing_timeline, worst_sample
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import Scenario
from fovca_verify.requirements.robustness import robustness_signal, trace_robustness
from fovca_verify.requirements.signals import signals_from_trace
from fovca_verify.requirements.stl import parse_spec, rtamt_spec

PNG = b"\x89PNG\r\n\x1a\n"


def straight(
    start: list[tuple[float, float]], headings: list[float], speeds: list[float],
    steps: int, params: Params = Params(),
) -> Trace:  # fmt: skip
    """Aircraft flying straight and level at constant speed (commands u = l = 0, v held)."""
    q0 = np.array([[x, y, 0.0] for x, y in start])
    h = np.array([[math.cos(t), math.sin(t), 0.0] for t in headings])
    time = np.arange(steps + 1)[:, None, None] * params.dt
    q = q0[None] + time * np.array(speeds)[None, :, None] * h[None]
    theta = np.tile(np.array(headings), (steps + 1, 1))
    n = len(start)
    command = (np.zeros(n), np.zeros(n), np.array(speeds, dtype=float))
    return build_trace(q, theta, [command] * steps, params, "ok", "straight")


def bearing_by_hand(trace: Trace, k: int, i: int, j: int) -> float:
    """The angle between i's heading and the direction to j, with plain floats."""
    dx, dy = trace.q[k, j, :2] - trace.q[k, i, :2]
    hx, hy = math.cos(trace.theta[k, i]), math.sin(trace.theta[k, i])
    return math.atan2(abs(hx * dy - hy * dx), hx * dx + hy * dy)


def sees_by_hand(trace: Trace, i: int, j: int) -> tuple[tuple[int, int], ...]:
    seen = [bearing_by_hand(trace, k, i, j) <= trace.params.alpha_s
            for k in range(trace.q.shape[0])]  # fmt: skip
    return intervals(np.array(seen))


def test_intervals_of_a_mask() -> None:
    assert intervals(np.array([], dtype=bool)) == ()
    assert intervals(np.array([True, True])) == ((0, 1),)
    assert intervals(np.array([False, True, False, True, True])) == ((1, 1), (3, 4))


def test_head_on_both_see_each_other_until_they_pass() -> None:
    trace = straight([(-30.0, 0.0), (30.0, 3.0)], [0.0, math.pi], [1.0, 1.0], 800)
    timeline = sensing_timeline(trace)
    passed = int(np.argmax(trace.q[:, 0, 0] > trace.q[:, 1, 0]))  # first sample past
    assert timeline.sees(0, 1) == sees_by_hand(trace, 0, 1)
    assert timeline.sees(1, 0) == sees_by_hand(trace, 1, 0)
    (first, last), = timeline.sees(0, 1)  # fmt: skip
    assert first == 0 and passed <= last < trace.steps_done  # a little past abeam, then behind
    assert timeline.mutually_blind(0, 1) == ()  # never blind while approaching
    engine = trace.bearings <= trace.params.alpha_s  # the engine's own bearings, at the steps
    off = ~np.eye(2, dtype=bool)
    assert np.array_equal(timeline.in_view[: trace.steps_done][:, off], engine[:, off])


def test_tail_chase_the_leader_does_not_see_the_follower() -> None:
    trace = straight([(0.0, 0.0), (10.0, 0.0)], [0.0, 0.0], [1.0, 0.5], 200)
    timeline = sensing_timeline(trace)
    assert timeline.sees(0, 1) == ((0, 200),)  # the follower has the leader dead ahead
    assert timeline.sees(1, 0) == ()  # lambda = pi behind the leader
    assert timeline.mutually_blind(0, 1) == ()  # one of them sees: not blind
    assert timeline.worst == 200  # closing all along


def test_mutually_blind_stretches_are_the_blind_signal() -> None:
    """A crossing with a narrow field of view: blind while neither sees and the range closes."""
    params = Params(alpha_s=math.radians(30.0))
    trace = straight([(-30.0, 0.0), (0.0, -20.0)], [0.0, math.pi / 2], [1.0, 1.0], 900, params)
    timeline = sensing_timeline(trace)
    rel = trace.q[:, 0] - trace.q[:, 1]
    closing = np.sum(rel * (trace.v[0, 0] * np.array([1.0, 0, 0]) -
                            trace.v[0, 1] * np.array([0, 1.0, 0])), axis=1) < 0  # fmt: skip
    seen = [[bearing_by_hand(trace, k, i, j) <= params.alpha_s for i, j in ((0, 1), (1, 0))]
            for k in range(901)]  # fmt: skip
    neither = ~np.array(seen).any(axis=1)
    expected = intervals(neither & closing)
    assert expected and expected[0][0] == 0  # blind from the start: the test can fail
    assert timeline.mutually_blind(0, 1) == timeline.mutually_blind(1, 0) == expected
    blind = signals_from_trace(trace, ["blind"])["blind"][0]
    assert intervals(blind >= 0.5) == expected


def test_the_worst_moment() -> None:
    trace = straight([(-30.0, 0.0), (30.0, 3.0)], [0.0, math.pi], [1.0, 1.0], 800)
    distance = np.linalg.norm(trace.q[:, 0] - trace.q[:, 1], axis=1)
    assert worst_sample(trace) == int(np.argmin(distance))
    assert worst_sample(trace, 10.02) == 200 and worst_sample(trace, 1e9) == 800
    timeline = sensing_timeline(trace, 10.0, "worst separation")
    assert (timeline.worst, timeline.worst_reason) == (200, "worst separation")


@pytest.mark.parametrize("c", [5.0, 1.0])
def test_always_gap_series_is_the_future_minimum(c: float) -> None:
    trace = straight([(-30.0, 0.0), (30.0, 3.0)], [0.0, math.pi], [1.0, 1.0], 800)
    series = robustness_series(parse_spec(f"always(gap >= {c})"), trace)
    gap = np.linalg.norm(trace.q[:, 0] - trace.q[:, 1], axis=1) - 2.0 * trace.params.r
    by_hand = np.minimum.accumulate((gap - c)[::-1])[::-1]
    assert np.allclose(series.robustness, by_hand, atol=1e-12)
    assert series.operand is not None and np.allclose(series.operand, gap - c, atol=1e-12)
    assert series.robustness[0] == trace_robustness(parse_spec(f"always(gap >= {c})"), trace)
    assert series.violated == intervals(by_hand < 0)
    assert bool(series.violated) == (c > gap.min())  # violated iff the closest gap is below c
    assert series.thresholds == {"gap": (c,)}
    assert np.array_equal(series.times, trace.times)


def test_nested_series_equals_robustness_signal_and_rtamt() -> None:
    text = (
        "always((gap >= 0.5) and (blind >= 0.5 implies eventually[0:2] (blind < 0.5))) "
        "or eventually[0:3](historically[0:1](range_rate >= 0.2) until[0:2] (gap <= 4))"
    )
    spec = parse_spec(text)
    params = Params(alpha_s=math.radians(30.0))
    trace = straight([(-30.0, 0.0), (0.0, -20.0)], [0.0, math.pi / 2], [1.0, 1.0], 300, params)
    series = robustness_series(spec, trace)
    signals = signals_from_trace(trace, spec.signals)
    values = {name: signals[name] for name in spec.signals}
    direct = robustness_signal(spec.formula, values, signals.lengths, signals.dt, text)[0]
    assert np.array_equal(series.robustness, direct)
    assert series.operand is None  # the outermost operator is `or`
    data = {"time": list(series.times), **{k: list(v) for k, v in series.signals.items()}}
    reference = np.array([value for _, value in rtamt_spec(text, params.dt).evaluate(data)])
    assert np.allclose(series.robustness, reference, rtol=0, atol=1e-9)


def test_figures_are_written_as_png(tmp_path) -> None:
    trace = straight([(-10.0, 0.0), (10.0, 1.0), (0.0, -8.0)], [0.0, math.pi, 1.5],
                     [1.0, 1.0, 0.8], 120)  # fmt: skip
    run = tmp_path / "run.png"
    written = write_run_figures(trace, run, spec=parse_spec("always(gap >= 2)"),
                                worst=(3.0, "worst separation"))  # fmt: skip
    paths = companion_paths(run)
    assert written == [paths["robustness"], paths["sensing"]]
    assert paths["sensing"].name == "run.sensing.png"
    for path in written:
        assert path.read_bytes().startswith(PNG) and path.stat().st_size > 5000


def test_a_python_requirement_gets_its_one_number_and_no_curve(tmp_path) -> None:
    trace = straight([(-10.0, 0.0), (10.0, 1.0)], [0.0, math.pi], [1.0, 1.0], 40)
    figure = python_requirement_figure("m:f", -0.25)
    (text,) = figure.axes[0].texts
    assert "-0.25" in text.get_text() and "no robustness over time" in text.get_text()
    assert not figure.axes[0].lines  # no invented time series
    save_figure(figure, tmp_path / "unused.png")
    written = write_run_figures(trace, tmp_path / "py.png", requirement=("m:f", -0.25))
    assert [p.name for p in written] == ["py.robustness.png", "py.sensing.png"]
    assert companion_paths(tmp_path / "plain.png")["sensing"] == tmp_path / "plain.sensing.png"


def test_replay_plot_of_a_spec_file_writes_the_figures(cli, tmp_path) -> None:
    text = "always(gap >= 58)"
    spec = parse_spec(text)
    cx = Counterexample("spec", -1.0, short_head_on(), {"law": {"kind": "paper"}},
                        requirement={"spec": text, "sha256": spec.digest})  # fmt: skip
    path = cx.save(tmp_path / "cx.json", plot=False)
    code, out, err = cli("replay", path, "--plot", tmp_path / "p.png", "--json")
    assert code == 1, err  # still violated
    margin = json.loads(out)["margin"]
    assert margin < 0
    for name in ("p.png", "p.robustness.png", "p.sensing.png"):
        assert (tmp_path / name).read_bytes().startswith(PNG), name


def short_head_on() -> Scenario:
    q0 = np.array([[-30.0, 0.0, 0.0], [30.0, 0.0, 0.0]])
    return Scenario(q0, np.array([0.0, math.pi]), -q0, 60, Params(), "head-on, short")


def test_simulate_plot_with_a_spec_writes_the_figures(cli, tmp_path) -> None:
    short_head_on().save(tmp_path / "scenario.json")
    code, out, err = cli("simulate", tmp_path / "scenario.json", "--spec", "always(gap >= 0.5)",
                         "--plot", tmp_path / "s.png")  # fmt: skip
    assert code == 0, err
    assert "s.robustness.png" in out and "s.sensing.png" in out
    for name in ("s.png", "s.robustness.png", "s.sensing.png"):
        assert (tmp_path / name).read_bytes().startswith(PNG), name


def test_the_campaign_report_embeds_the_figures_written(tmp_path) -> None:
    text = "always(gap >= 58)"
    cx = Counterexample("spec", -1.0, short_head_on(), {"law": {"kind": "paper"}},
                        requirement={"spec": text, "sha256": parse_spec(text).digest})  # fmt: skip
    names = ["cx-0.json", "cx-1.json"]
    for name in names:
        cx.save(tmp_path / name, plot=False)
    for path in companion_paths(tmp_path / "cx-0.png").values():  # as cx.save(plot=True) does
        path.write_bytes(PNG)
    summary = CampaignSummary(
        property_name="spec", method="random", seed=0, budget=2, space={"space": "pair"},
        controller={"law": {"kind": "paper"}}, mutant=None, params={}, hypotheses_violated=(),
        simulations=2, best_margin=-1.0, best_x=None, first_counterexample_at=0,
        found_by="random", counterexamples=tuple(names),
        findings=tuple(finding_record(n, cx) for n in names), violations=2,
        numerical_faults=0, search_seconds=0.0, simulations_per_second=None,
        total_seconds=0.0, executor="serial", tasks=1, resumed_at=None,
    )  # fmt: skip
    markdown = summary_markdown(summary, tmp_path)
    assert "(cx-0.robustness.png)" in markdown and "(cx-0.sensing.png)" in markdown
    assert "(cx-1.png)" in markdown and "cx-1.sensing" not in markdown  # only what exists


def test_a_large_fleet_draws_its_closest_pairs_only() -> None:
    angles = np.linspace(0.0, 2 * math.pi, 6, endpoint=False)
    start = [(30.0 * math.cos(a), 30.0 * math.sin(a)) for a in angles]
    trace = straight(start, list(angles + math.pi), [1.0] * 6, 20)
    figure = sensing_figure(sensing_timeline(trace), trace)
    timeline_axes = figure.axes[0]
    assert len(timeline_axes.get_yticklabels()) == MAX_PAIR_ROWS < 30
    assert "20 of 30 ordered pairs" in timeline_axes.get_title()


def test_a_run_that_went_non_finite_still_draws(tmp_path) -> None:
    trace = straight([(-10.0, 0.0), (10.0, 1.0)], [0.0, math.pi], [1.0, 1.0], 40)
    q = trace.q.copy()
    q[25:] = np.nan
    broken = dataclasses.replace(trace, q=q, status="nonfinite")
    timeline = sensing_timeline(broken)
    assert not timeline.in_view[25:].any() and timeline.in_view[:25, 0, 1].all()
    assert timeline.worst < 25
    series = robustness_series(parse_spec("always(gap >= 1)"), broken)
    assert np.isnan(series.robustness[25:]).all()
    written = write_run_figures(broken, tmp_path / "nan.png", spec=parse_spec("always(gap >= 1)"))
    assert all(p.read_bytes().startswith(PNG) for p in written)
