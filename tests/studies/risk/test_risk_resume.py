"""A crude ``fovca risk`` study resumes to the uninterrupted result; the others say they cannot."""

from __future__ import annotations

import errno
import json
import os
import shlex
import signal
import subprocess
import sys
import time

import pytest

from fovca_verify.campaigns.runner import Runner
from fovca_verify.errors import EnvironmentFault
from fovca_verify.files import fault
from fovca_verify.studies.risk import resume as risk_resume

# 6 tasks of 500 per run, the study's own law then no avoidance: 12 tasks in all
ARGV = ["risk", "--estimator", "crude", "--event", "closest-gap<6.6", "--budget", 3000,
        "--seed", 3, "--compare", "none"]  # fmt: skip


def result_of(folder) -> dict:
    return json.loads((folder / "risk.json").read_text())


@pytest.fixture
def tasks(monkeypatch):
    """Counts the tasks received; ``tasks.fail_at = k`` makes the k-th an environment fault."""

    class Count:
        received = 0
        fail_at: int | None = None

    received = Runner._received

    def counting(self, result):
        Count.received += 1
        if Count.received == Count.fail_at:
            raise EnvironmentFault("the disk went away (planted)")
        return received(self, result)

    monkeypatch.setattr(Runner, "_received", counting)
    monkeypatch.setattr(risk_resume, "EVERY", 0.0)  # a checkpoint after every task
    return Count


@pytest.mark.slow
@pytest.mark.parametrize("fail_at", [4, 9])  # in the study's own run; in the comparator's
def test_an_interrupted_crude_study_resumes_to_the_uninterrupted_result(
    cli, tmp_path, tasks, fail_at
):
    killed, straight = tmp_path / "killed", tmp_path / "straight"
    tasks.fail_at = fail_at
    code, _, err = cli(*ARGV, "--workers", 1, "--out", killed)
    (line,) = err.strip().splitlines()
    assert code == 3 and "the disk went away (planted)" in line, err
    assert f"checkpoint.json at {(fail_at - 1) * 500} simulations" in line  # what was kept
    again = shlex.join(["fovca", *map(str, ARGV), "--workers", "1", "--resume", str(killed)])
    assert line.endswith(f"continue with: {again}")
    assert not (killed / "risk.json").exists()
    code, _, err = cli(*ARGV, "--out", killed, "--workers", 1)
    assert code == 2 and "--resume" in err and "interrupted" in err, err
    tasks.fail_at, tasks.received = None, 0
    code, _, err = cli(*ARGV, "--workers", 2, "--resume", killed)
    assert code == 1, err
    assert tasks.received == 12 - (fail_at - 1)  # only the tasks not folded ran again
    code, _, err = cli(*ARGV, "--workers", 1, "--out", straight)
    assert code == 1, err
    resumed = result_of(killed)
    assert resumed == result_of(straight)
    assert resumed["estimate"]["failures"] > 0 and resumed["design_point_x"] is not None
    assert resumed["risk_ratio"]["none"]["reference"]["simulations"] == 3000
    assert resumed["resumable"] is True
    assert json.loads((killed / "checkpoint.json").read_text())["complete"]


@pytest.mark.slow
def test_one_or_two_workers_give_the_same_study(cli, tmp_path):
    code, _, err = cli(*ARGV, "--workers", 1, "--out", tmp_path / "one")
    assert code == 1, err
    code, _, err = cli(*ARGV, "--workers", 2, "--out", tmp_path / "two")
    assert code == 1, err
    assert result_of(tmp_path / "one") == result_of(tmp_path / "two")


def test_a_resume_must_repeat_the_study(cli, tmp_path, tasks):
    tasks.fail_at = 3
    assert cli(*ARGV, "--workers", 1, "--out", tmp_path)[0] == 3
    code, out, err = cli(*[a if a != 3 else 4 for a in ARGV], "--resume", tmp_path)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "the campaign there has seed=3, this one 4; repeat the original command" in err


@pytest.mark.parametrize("estimator", ["subset", "nais", "ce-is", "form"])
def test_resuming_an_adaptive_estimator_is_one_line_naming_those_that_resume(
    cli, tmp_path, estimator
):
    code, out, err = cli("risk", "--estimator", estimator, "--resume", tmp_path)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"--resume '{tmp_path}' with estimator '{estimator}': only crude" in err
    assert "keep their state inside OpenTURNS" in err


@pytest.mark.slow
def test_sigterm_stops_a_crude_study_and_resume_finishes_it(cli, tmp_path):
    argv = [*ARGV[:6], 12_000, *ARGV[7:]]  # long enough to be stopped mid-run
    command = [sys.executable, "-m", "fovca_verify", *map(str, argv), "--workers", "1",
               "--out", str(tmp_path)]  # fmt: skip
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    checkpoint = tmp_path / "checkpoint.json"
    deadline = time.monotonic() + 120

    def folded() -> int:
        try:
            return int(json.loads(checkpoint.read_text())["outcome"]["simulations"])
        except (OSError, ValueError):
            return 0

    while not folded() and process.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.05)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 143, err.decode()
    said = err.decode().strip()
    assert said.startswith("fovca risk: terminated; continue with: fovca risk "), said
    assert said.endswith(f" --resume {tmp_path}") and " --out " not in said  # the actual path
    stopped = json.loads(checkpoint.read_text())
    assert not stopped["complete"] and 0 < stopped["outcome"]["simulations"] < 24_000
    assert not (tmp_path / ".lock").exists()
    code, _, err = cli(*argv, "--workers", 1, "--resume", tmp_path)
    assert code == 1, err
    data = result_of(tmp_path)
    assert data["estimate"]["simulations"] == 12_000
    assert data["risk_ratio"]["none"]["reference"]["simulations"] == 12_000


@pytest.mark.slow
def test_a_full_disk_under_a_crude_study_is_exit_3_and_its_command_continues(
    cli, tmp_path, monkeypatch
):
    """The margins' file fails to write at the 3rd checkpoint (ENOSPC): one line, exit 3,
    the checkpoint before it kept; the command it names ends with the uninterrupted result."""
    monkeypatch.setattr(risk_resume, "EVERY", 0.0)
    writes, real = [], risk_resume.atomic_write_bytes

    def filling(path, data):
        writes.append(path)
        if len(writes) == 3:
            raise fault(OSError(errno.ENOSPC, os.strerror(errno.ENOSPC)), path)
        real(path, data)

    monkeypatch.setattr(risk_resume, "atomic_write_bytes", filling)
    code, _, err = cli(*ARGV, "--workers", 1, "--out", tmp_path / "full")
    (line,) = err.strip().splitlines()
    assert code == 3 and f"disk full writing {tmp_path / 'full' / 'crude-main.f64'}" in line
    assert "checkpoint.json at 1000 simulations" in line and "; continue with: " in line
    monkeypatch.setattr(risk_resume, "atomic_write_bytes", real)  # space freed
    code, _, err = cli(*shlex.split(line.split("; continue with: ")[1])[1:])
    assert code == 1, err
    assert cli(*ARGV, "--workers", 1, "--out", tmp_path / "straight")[0] == 1
    assert result_of(tmp_path / "full") == result_of(tmp_path / "straight")
