"""Budgets by time: a probe turns seconds into a count, which then replays bit for bit."""

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from fovca_verify.campaigns import timebudget
from fovca_verify.campaigns.fuzz import TIMING_FIELDS
from fovca_verify.campaigns.runner import Pool
from fovca_verify.campaigns.timebudget import budget_for_time, check_seconds
from fovca_verify.errors import InputError
from fovca_verify.model.loading import controller_spec, load_controller
from fovca_verify.studies.verify import BUDGET_FILE, VerifyConfig, choose_budget

HERE = Path(__file__).parent
CLI_DIR = HERE.parent / "cli"  # broken_controllers.py


class FakeClock:
    """``time.perf_counter`` for the probe: each simulation costs ``per_sim`` seconds, each
    call ``fixed`` more."""

    def __init__(self, fixed: float, per_sim: float) -> None:
        self.now, self.fixed, self.per_sim = 0.0, fixed, per_sim
        self.calls: list[int] = []

    def __call__(self) -> float:
        return self.now

    def measure(self, n: int) -> None:
        self.calls.append(n)
        self.now += self.fixed + self.per_sim * n


@pytest.mark.parametrize("fixed", [0.0, 0.05])
def test_the_probe_measures_the_rate_and_fills_the_rest_of_the_time(monkeypatch, fixed):
    clock = FakeClock(fixed, per_sim=1e-3)  # 1000 simulations/s
    monkeypatch.setattr(timebudget.time, "perf_counter", clock)
    timed = budget_for_time(10.0, clock.measure)
    assert clock.calls == [2**k for k in range(len(clock.calls))]  # 1, 2, 4, ... doubling
    assert clock.calls[-1] * 1e-3 + fixed >= timebudget.PROBE_SHARE * 10.0  # long enough
    assert timed.rate == pytest.approx(1000.0)  # the slope leaves the fixed cost out
    assert timed.probe_simulations == sum(clock.calls)
    assert abs(timed.budget - 1000.0 * (10.0 - timed.probe_seconds)) <= 1
    clock = FakeClock(fixed, per_sim=1e-3)
    monkeypatch.setattr(timebudget.time, "perf_counter", clock)
    half = budget_for_time(10.0, clock.measure, share=0.5)
    assert abs(half.budget - timed.budget / 2) <= 1


def test_bounds_and_bad_times(monkeypatch):
    clock = FakeClock(0.0, per_sim=10.0)  # a very slow controller
    monkeypatch.setattr(timebudget.time, "perf_counter", clock)
    assert budget_for_time(1.0, clock.measure, minimum=10).budget == 10
    assert clock.calls == [1]  # one simulation already spent the time
    bads: tuple[Any, ...] = (0, -1.0, float("nan"), float("inf"), "5")  # "5": past the types
    for bad in bads:
        with pytest.raises(InputError, match="--time"):
            check_seconds(bad)


def _strip(summary: dict) -> dict:
    return {k: v for k, v in summary.items() if k not in TIMING_FIELDS}


def test_fuzz_time_records_a_budget_that_replays_bit_for_bit(cli, tmp_path):
    common = ["--method", "random", "--max-reports", 1, "--json", "--steps", 200]
    code, out, _ = cli("fuzz", "--time", 1.5, "--workers", 2, "--out", tmp_path / "t", *common)
    timed = json.loads(out)
    budget = timed["time_budget"]["budget"]
    assert timed["budget"] == timed["simulations"] == budget > 0
    assert timed["time_budget"]["seconds"] == 1.5 and timed["time_budget"]["probe_simulations"]
    code2, out2, _ = cli("fuzz", "--budget", budget, "--workers", 1, "--out", tmp_path / "b",
                         *common)  # fmt: skip
    replay = json.loads(out2)
    assert code2 == code and replay["time_budget"] is None
    assert _strip(replay) == _strip(timed)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["fuzz", "--time", 5, "--budget", 10], "--budget 10 and --time 5: give one or the other"),
        (["verify", "--time", 5, "--budget-per-campaign", 10],
         "--budget-per-campaign 10 and --time 5: give one"),
        (["envelope", "--x", "dt=0.05:0.5", "--time", 5, "--budget-per-cell", 10],
         "--budget-per-cell 10 and --time 5: give one or the other"),
        (["fuzz", "--time", 0], "--time: 0: must be a number of seconds > 0"),
        (["fuzz", "--time", 5, "--resume", "."], "resume with --budget N"),
    ],
)  # fmt: skip
def test_counts_and_times_are_one_or_the_other(cli, tmp_path, argv, message):
    code, _, err = cli(*argv, *(["--out", tmp_path] if "--resume" not in argv else []))
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_verify_chooses_a_user_controllers_budget_by_time_and_resumes_with_it(
    tmp_path, monkeypatch
):
    monkeypatch.chdir(CLI_DIR)
    monkeypatch.syspath_prepend(str(CLI_DIR))
    chaser = load_controller("broken_controllers:chaser")
    spec = controller_spec(chaser, "broken_controllers:chaser")
    config = VerifyConfig(controller=chaser, controller_spec=spec, properties=("separation",),
                          space_names=("pair",), seconds=1.0)  # fmt: skip
    assert config.timed
    with pytest.raises(ValueError, match="choose_budget"):
        _ = config.pair_budget
    chosen, record = choose_budget(config, tmp_path, Pool(), resume=False)
    assert record is not None and chosen.budget == record["budget"] >= 10
    assert json.loads((tmp_path / BUDGET_FILE).read_text()) == record
    again, _ = choose_budget(config, tmp_path, Pool(), resume=True)
    assert again.budget == chosen.budget  # read back, not measured again
    default = VerifyConfig(controller=chaser, controller_spec=spec)
    assert default.timed  # a user's controller: by time, not a fixed count
    builtin = VerifyConfig(controller=load_controller("paper"), controller_spec={})
    assert not builtin.timed and builtin.pair_budget == 50_000


def test_envelope_time_records_its_budget_per_cell(cli, tmp_path):
    argv = ["envelope", "--x", "dt=0.05:0.2", "--grid", 2, "--steps", 100, "--workers", 1,
            "--json"]  # fmt: skip
    code, out, _ = cli(*argv, "--time", 1.0, "--out", tmp_path / "t")
    timed = json.loads(out)
    n = timed["budget_per_cell"]
    assert timed["time_budget"]["budget"] == n
    code2, out2, _ = cli(*argv, "--budget-per-cell", n, "--out", tmp_path / "b")
    replay = json.loads(out2)
    assert code2 == code and replay["margins"] == timed["margins"]
    assert replay["simulations"] == timed["simulations"] == 2 * n


def test_the_suite_refuses_examples_and_time_together(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "--pyargs", "fovca_verify.suite", "-q",
         "-p", "no:cacheprovider", "--fovca-time", "5", "--fovca-examples", "3"],
        cwd=tmp_path, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert run.returncode != 0
    assert "--fovca-examples 3 and --fovca-time 5: give one or the other" in run.stderr
