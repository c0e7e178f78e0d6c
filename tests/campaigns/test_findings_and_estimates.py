"""Findings written once per encounter (counted), headings that match their findings, best
margins in words, and the time estimate a probe gives before a long command."""

import numpy as np
import pytest

from fovca_verify.campaigns import fuzz as fuzz_module
from fovca_verify.campaigns import timebudget
from fovca_verify.campaigns.fuzz import (
    FindingRecord,
    FuzzConfig,
    findings_heading,
    fuzz,
    same_encounter,
)
from fovca_verify.campaigns.timebudget import Estimate, duration, estimate_time
from fovca_verify.cli.common import say_estimate
from fovca_verify.engines.properties import Margin
from fovca_verify.findings.triage import fmt_best_margin
from fovca_verify.model.loading import controller_spec
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.model.scenarios import example


def _run(scenario=None, value=-0.0127, time=3.65, where=(0, 1)):
    return scenario or example("head-on"), Margin("separation", value, time, where, 1e-9)


def test_the_same_encounter_with_another_destination_is_one_finding():
    a = _run()
    s = a[0]
    moved = type(s)(s.q0, s.theta0, s.dest + 5.0, s.steps, s.params, s.name, s.world)
    assert same_encounter(a, _run(moved))
    shifted = type(s)(s.q0 + 1e-3, s.theta0, s.dest, s.steps, s.params, s.name, s.world)
    assert not same_encounter(a, _run(shifted))
    assert not same_encounter(a, _run(value=-0.0128))
    assert not same_encounter(a, _run(time=3.7))
    assert not same_encounter(a, _run(where=(1, 0)))
    nan = _run(value=float("nan"), time=None, where=None)
    assert same_encounter(nan, _run(value=float("nan"), time=None, where=None))
    assert not same_encounter(nan, a)


def test_findings_that_shrink_to_one_encounter_are_written_once_and_counted(tmp_path, monkeypatch):
    mutant = MUTANTS["no-saturation"]
    law = mutant.law
    from fovca_verify.search.spaces import make_space

    space = make_space("pair", base=mutant.params(), steps=200)
    config = FuzzConfig(space=space, controller=law, controller_spec=controller_spec(law),
                        property="input-bounds", method="random", budget=60, max_reports=3,
                        triage=False)  # fmt: skip
    straight = fuzz(config, tmp_path / "straight")
    assert len(straight.counterexamples) == 3  # three different encounters
    one = np.array(fuzz_module.Counterexample.load(
        tmp_path / "straight" / straight.counterexamples[0]).search["x"])  # fmt: skip
    monkeypatch.setattr(fuzz_module, "shrink", lambda evaluator, x, max_simulations: (one, 0.0))
    twice = fuzz(config, tmp_path / "twice")
    assert len(twice.counterexamples) == 1 and twice.findings[0].duplicates == 2
    md = (tmp_path / "twice" / "summary.md").read_text()
    assert "found 2 more times (the same encounter)" in md
    assert all(f.duplicates == 0 for f in straight.findings)


def _found(kind: str) -> FindingRecord:
    return FindingRecord("cx.json", kind, None, None, None, "not triaged")


def test_headings_match_the_findings():
    assert findings_heading([]) == "nothing found"
    assert findings_heading([_found("violation")]) == "COUNTEREXAMPLES"
    faults = findings_heading([_found("numerical-fault")])
    assert faults.startswith("NUMERICAL FAULTS") and "COUNTEREXAMPLE" not in faults
    both = findings_heading([_found("violation"), _found("numerical-fault")])
    assert both == "COUNTEREXAMPLES AND NUMERICAL FAULTS"


def test_a_missing_best_margin_says_why():
    assert fmt_best_margin(0.25, "separation") == "+0.25"
    assert "never applied" in fmt_best_margin(None, "separation")
    assert fmt_best_margin(None, "separation", 4) == "none finite (4 simulations went non-finite)"
    assert "n/a" not in fmt_best_margin(None, "separation")


def test_the_estimate_is_the_probed_rate_times_the_work(monkeypatch):
    clock = [0.0]
    monkeypatch.setattr(timebudget.time, "perf_counter", lambda: clock[0])

    def measure(n):  # 0.5 s per simulation, plus 10 s the first time (compiling)
        clock[0] += 0.5 * n + (10.0 if clock[0] == 0.0 else 0.0)

    got = estimate_time(measure, 400)
    assert got.rate == pytest.approx(2.0) and got.seconds == pytest.approx(200.0)
    assert got.probe_seconds > 10.0 and not got.long
    twice = estimate_time(measure, 400, probed=2000)  # longer runs: their cost in probe runs
    assert twice.seconds == pytest.approx(1000.0) and twice.long


def test_a_long_estimate_suggests_time_and_the_batched_form(capsys):
    long = Estimate(simulations=80_000, rate=2.2, probe_seconds=6.0, seconds=36_000.0)
    say_estimate("verify", long, "my_law:buggy", "16 campaigns", batched=False)
    err = capsys.readouterr().err
    assert err.startswith("fovca verify: a 6.0 s probe ran my_law:buggy at 2.2 simulations/s: "
                          "16 campaigns (80000 simulations) will take about 10.0 h")  # fmt: skip
    assert "--time SECONDS" in err and "@fovca_verify.batched" in err
    say_estimate("fuzz", long, "my_law:batched", "the campaign", batched=True)
    err = capsys.readouterr().err
    assert "--time SECONDS" in err and "batched" not in err.split("my_law:batched")[1]
    short = Estimate(simulations=100, rate=50.0, probe_seconds=1.0, seconds=2.0)
    say_estimate("fuzz", short, "x:y", "the campaign", batched=False)
    assert "--time" not in capsys.readouterr().err
    assert [duration(s) for s in (45, 720, 9000)] == ["45 s", "12 min", "2.5 h"]


@pytest.mark.slow
def test_envelope_on_a_users_controller_prints_its_estimate_first(cli, tmp_path, monkeypatch):
    from pathlib import Path

    monkeypatch.chdir(Path(__file__).parent.parent / "cli")  # broken_controllers.py
    argv = ["envelope", "--controller", "broken_controllers:chaser", "--x", "dt=0.05:0.2",
            "--grid", 3, "--steps", 100, "--budget-per-cell", 10, "--workers", 1]  # fmt: skip
    code, out, err = cli(*argv, "--out", tmp_path / "a")
    assert code == 1 and "3 cells violated" in out
    assert err.startswith("fovca envelope: a ") and "the map (30 simulations) will take" in err
    assert "its files on top" in err
    code, _, err = cli(*argv[:-4], "--time", 1, "--workers", 1, "--out", tmp_path / "b")
    assert "probe ran" not in err  # a time is its own estimate


@pytest.mark.slow
def test_risk_on_a_users_controller_prints_its_estimate_first(cli, monkeypatch):
    from pathlib import Path

    monkeypatch.chdir(Path(__file__).parent.parent.parent)  # examples/
    code, _, err = cli("risk", "--controller", "examples.batched_paper_law:controller",
                       "--estimator", "crude", "--budget", 40, "--workers", 1)  # fmt: skip
    assert code == 0, err
    assert err.startswith("fovca risk: a ") and "the crude estimate (40 simulations)" in err
