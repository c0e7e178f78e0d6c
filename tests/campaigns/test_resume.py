"""A campaign killed with SIGKILL resumes to the summary of an uninterrupted run; the lock."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from fovca_verify.search.campaign import TIMING_FIELDS

CAMPAIGNS = {
    "random": ["--method", "random", "--budget", 40_000, "--steps", 300, "--seed", 5],
    "cem": ["--mutant", "yaw-gain-tenth", "--budget", 12_000, "--steps", 400, "--seed", 1,
            "--max-reports", 1, "--no-triage"],
}  # fmt: skip


def summary_of(folder) -> dict:
    summary = json.loads((folder / "summary.json").read_text())
    for key in TIMING_FIELDS:
        summary.pop(key)
    return summary


def start_and_kill(folder, argv) -> int:
    """Start ``fovca fuzz`` in a process, SIGKILL it once it has checkpointed; its progress."""
    cmd = [sys.executable, "-m", "fovca_verify", "fuzz", *map(str, argv), "--workers", "1"]
    process = subprocess.Popen([*cmd, "--out", str(folder)], stderr=subprocess.PIPE)
    checkpoint = folder / "checkpoint.json"
    deadline = time.monotonic() + 60
    while not checkpoint.exists() and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL, process.stderr.read().decode()
    data = json.loads(checkpoint.read_text())
    assert not data["complete"]
    assert (folder / ".lock").exists(), "kill -9 leaves the lock behind"
    return int(data["outcome"]["simulations"])


@pytest.mark.parametrize("method", list(CAMPAIGNS))
def test_resume_after_kill_9_ends_with_the_uninterrupted_summary(cli, tmp_path, method):
    argv = CAMPAIGNS[method]
    budget = int(argv[argv.index("--budget") + 1])
    killed = tmp_path / "killed"
    done = start_and_kill(killed, argv)
    assert 0 < done < budget
    code, _, err = cli("fuzz", *argv, "--out", killed)
    assert code == 2 and "--resume" in err and len(err.strip().splitlines()) == 1, err
    code, _, err = cli("fuzz", *argv, "--resume", killed, "--workers", 2)
    assert code in (0, 1), err
    resumed = json.loads((killed / "summary.json").read_text())
    assert resumed["execution"]["resumed_at"] == done
    code, _, err = cli("fuzz", *argv, "--out", tmp_path / "straight", "--workers", 1)
    assert code in (0, 1), err
    assert summary_of(killed) == summary_of(tmp_path / "straight")
    assert not (killed / ".lock").exists()


def test_resume_refuses_another_configuration(cli, tmp_path):
    argv = ["--method", "random", "--budget", 600, "--steps", 100]
    assert cli("fuzz", *argv, "--out", tmp_path, "--workers", 1)[0] == 0
    code, _, err = cli("fuzz", *argv[:-1], 200, "--resume", tmp_path)
    assert code == 2 and "the campaign there has space=" in err, err
    assert len(err.strip().splitlines()) == 1
    code, _, err = cli("fuzz", *argv, "--resume", tmp_path / "nowhere")
    assert code == 2 and "no such directory" in err, err
    (tmp_path / "empty").mkdir()
    code, _, err = cli("fuzz", *argv, "--resume", tmp_path / "empty")
    assert code == 2 and "no checkpoint.json there" in err, err


def test_a_live_lock_refuses_and_a_stale_lock_is_taken_over(cli, tmp_path):
    argv = ["fuzz", "--method", "random", "--budget", 300, "--steps", 100, "--out", tmp_path]
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (tmp_path / ".lock").write_text(f"{sleeper.pid}\n")
        code, _, err = cli(*argv)
        assert code == 2 and f"another campaign (pid {sleeper.pid})" in err, err
        assert len(err.strip().splitlines()) == 1
        assert not (tmp_path / "summary.json").exists()
    finally:
        sleeper.kill()
        sleeper.wait()
    code, _, err = cli(*argv)  # the owner is gone: a stale lock
    assert code == 0, err
    assert not (tmp_path / ".lock").exists()
    assert os.path.exists(tmp_path / "summary.json")


def _verify_result(folder) -> dict:
    """verify.json without what depends on the clock or on which run did the work."""
    result = json.loads((folder / "verify.json").read_text())
    for key in ("timings_s", "total_s"):
        result.pop(key)
    for campaign in result["campaigns"]:
        for key in TIMING_FIELDS:
            campaign.pop(key, None)
    return result


def test_verify_resumes_after_kill_9(cli, tmp_path):
    argv = ["verify", "--budget", 4000, "--no-figures", "--space", "pair", "--seed", 2]
    killed = tmp_path / "killed"
    cmd = [sys.executable, "-m", "fovca_verify", *map(str, argv), "--workers", "1"]
    process = subprocess.Popen([*cmd, "--out", str(killed)], stdout=subprocess.DEVNULL)
    first = killed / "campaigns" / "pair-separation" / "summary.json"
    second = killed / "campaigns" / "pair-blind-approach" / "checkpoint.json"
    deadline = time.monotonic() + 120
    while not (first.exists() and second.exists()) and process.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL, "verify finished before it could be killed"
    assert not (killed / "verify.json").exists()
    code, _, err = cli(*argv, "--resume", killed, "--workers", 1)
    assert code == 0, err
    code, _, err = cli(*argv, "--out", tmp_path / "straight", "--workers", 1)
    assert code == 0, err
    assert _verify_result(killed) == _verify_result(tmp_path / "straight")
    assert (killed / "report.html").exists()
