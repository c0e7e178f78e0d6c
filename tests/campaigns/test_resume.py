"""A campaign killed with SIGKILL resumes to the summary of an uninterrupted run; the lock."""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import sys
import time

import pytest

from fovca_verify.campaigns.fuzz import TIMING_FIELDS

CAMPAIGNS: dict[str, list[str | int]] = {
    "random": ["--method", "random", "--budget", 40_000, "--steps", 300, "--seed", 5],
    "cem": ["--method", "cem", "--mutant", "yaw-gain-tenth", "--budget", 12_000, "--steps", 400,
            "--seed", 1, "--max-reports", 1, "--no-triage"],
    "auto": ["--mutant", "yaw-gain-tenth", "--budget", 12_000, "--steps", 400, "--seed", 1,
             "--max-reports", 1, "--no-triage"],  # the default method
    "hypothesis": ["--method", "hypothesis", "--budget", 5000, "--steps", 300, "--seed", 2],
}  # fmt: skip


def summary_of(folder) -> dict:
    summary = json.loads((folder / "summary.json").read_text())
    for key in TIMING_FIELDS:
        summary.pop(key)
    return summary


def _simulations(checkpoint) -> int:
    """Simulations folded into a campaign's checkpoint so far (0 if none yet)."""
    try:
        return int(json.loads(checkpoint.read_text())["outcome"]["simulations"])
    except (OSError, ValueError):
        return 0


def start_and_kill(folder, argv) -> int:
    """Start ``fovca fuzz`` in a process, SIGKILL it once it has checkpointed; its progress."""
    cmd = [sys.executable, "-m", "fovca_verify", "fuzz", *map(str, argv), "--workers", "1"]
    process = subprocess.Popen([*cmd, "--out", str(folder)], stderr=subprocess.PIPE)
    assert process.stderr is not None
    checkpoint = folder / "checkpoint.json"
    deadline = time.monotonic() + 60
    while not _simulations(checkpoint) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL, process.stderr.read().decode()
    data = json.loads(checkpoint.read_text())
    assert not data["complete"]
    assert (folder / ".lock").exists(), "kill -9 leaves the lock file (not its flock) behind"
    return int(data["outcome"]["simulations"])


# cem by default, every method with -m slow
@pytest.mark.parametrize(
    "method", [m if m == "cem" else pytest.param(m, marks=pytest.mark.slow) for m in CAMPAIGNS]
)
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


HOLDER = """
import fcntl, os, sys, time
fd = os.open(sys.argv[1], os.O_CREAT | os.O_RDWR)
fcntl.flock(fd, fcntl.LOCK_EX)
os.write(fd, f"{os.getpid()}\\n".encode())
print("held", flush=True)
time.sleep(60)
"""


def hold_lock(folder) -> subprocess.Popen:
    """Another process that holds ``folder``'s lock (kill it to let go)."""
    holder = subprocess.Popen([sys.executable, "-c", HOLDER, str(folder / ".lock")],
                              stdout=subprocess.PIPE, text=True)  # fmt: skip
    assert holder.stdout is not None
    assert holder.stdout.readline().strip() == "held"
    return holder


@pytest.mark.parametrize(
    "argv",
    [
        ["verify", "--budget-per-campaign", 10, "--no-figures"],
        ["envelope", "--x", "dt=0.5:1", "--grid", 2, "--budget-per-cell", 5],
        ["reproduce", "envelopes", "--grid", "2x2", "--budget-per-cell", 5],
    ],
    ids=["verify", "envelope", "reproduce"],
)
def test_every_long_command_refuses_a_directory_in_use(cli, tmp_path, argv):
    sleeper = hold_lock(tmp_path)
    try:
        code, _, err = cli(*argv, "--out", tmp_path, "--workers", 1)
        assert code == 2 and f"another campaign (pid {sleeper.pid})" in err, err
        assert len(err.strip().splitlines()) == 1
        assert sorted(p.name for p in tmp_path.iterdir()) == [".lock"], "nothing written"
    finally:
        sleeper.kill()
        sleeper.wait()


def test_a_live_lock_refuses_and_a_stale_lock_is_taken_over(cli, tmp_path):
    argv = ["fuzz", "--method", "random", "--budget", 300, "--steps", 100, "--out", tmp_path]
    sleeper = hold_lock(tmp_path)
    try:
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
    (tmp_path / ".lock").mkdir()  # not a file at all
    code, _, err = cli(*argv)
    assert code == 2 and "cannot be locked" in err and len(err.strip().splitlines()) == 1, err


def _verify_result(folder) -> dict:
    """verify.json without what depends on the clock or on which run did the work (and with
    the output folder, which the robustness rows' files are named in, written ``<out>``)."""
    text = (folder / "verify.json").read_text()
    result = json.loads(text.replace(json.dumps(str(folder))[1:-1], "<out>"))
    for key in ("timings_s", "total_s"):
        result.pop(key)
    for campaign in result["campaigns"]:
        for key in TIMING_FIELDS:
            campaign.pop(key, None)
    return result


@pytest.mark.slow
def test_verify_resumes_after_kill_9(cli, tmp_path):
    argv = ["verify", "--budget-per-campaign", 4000, "--no-figures", "--space", "pair", "--seed", 2]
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
    first_summary = first.read_bytes()
    code, _, err = cli(*argv, "--out", killed, "--workers", 1)  # a fresh run is refused at once
    assert code == 2 and f"--resume {killed}" in err and len(err.strip().splitlines()) == 1, err
    assert first.read_bytes() == first_summary, "the finished campaign was not run again"
    code, _, err = cli(*argv, "--resume", killed, "--workers", 1)
    assert code == 0, err
    code, _, err = cli(*argv, "--out", tmp_path / "straight", "--workers", 1)
    assert code == 0, err
    assert _verify_result(killed) == _verify_result(tmp_path / "straight")
    assert (killed / "report.html").exists()


def _kill_when(cmd, ready, deadline_s=120) -> None:
    """Run ``cmd``, SIGKILL it once ``ready()`` holds (it must not finish first)."""
    process = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    assert process.stderr is not None
    deadline = time.monotonic() + deadline_s
    while not ready() and process.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    process.send_signal(signal.SIGKILL)
    process.wait()
    assert process.returncode == -signal.SIGKILL, process.stderr.read().decode()


def _cells_done(folder) -> int:
    """Cells in the journals of ``folder`` that are not complete yet (0 if none)."""
    done = 0
    for journal in folder.glob("*.cells.json"):
        try:
            data = json.loads(journal.read_text())
        except (OSError, ValueError):
            continue
        done += 0 if data["complete"] else len(data["cells"])
    return done


def _without_seconds(path) -> dict:
    """An envelope's (or reproduce's) JSON without its timing and its own file paths."""
    data = json.loads(path.read_text())
    for part in (data, *data.get("maps", {}).values()):
        part.pop("seconds", None)
        part.pop("files", None)
    return data


def test_envelope_resumes_after_kill_9(cli, tmp_path):
    argv = ["envelope", "--x", "dt=0.4:1.0", "--y", "min-gap=0.25:1", "--grid", "5x4",
            "--budget-per-cell", 400, "--steps", 1000, "--seed", 4]  # fmt: skip
    killed = tmp_path / "killed"
    cmd = [sys.executable, "-m", "fovca_verify", *map(str, argv), "--workers", "1"]
    _kill_when([*cmd, "--out", str(killed)], lambda: _cells_done(killed) >= 1)
    assert (killed / ".lock").exists() and not (killed / "envelope.json").exists()
    code, _, err = cli(*argv, "--out", killed)
    assert code == 2 and "--resume" in err and len(err.strip().splitlines()) == 1, err
    code, _, err = cli(*argv[:-1], 5, "--resume", killed)
    assert code == 2 and "the map there has seed=" in err, err
    code, _, err = cli(*argv, "--resume", killed, "--workers", 2)
    assert code in (0, 1), err
    code, _, err = cli(*argv, "--out", tmp_path / "straight", "--workers", 1)
    assert code in (0, 1), err
    straight = _without_seconds(tmp_path / "straight" / "envelope.json")
    assert _without_seconds(killed / "envelope.json") == straight
    assert straight["cells_violated"] > 0  # the map crosses zero: the comparison means something
    assert not (killed / ".lock").exists()
    (tmp_path / "empty").mkdir()
    code, _, err = cli(*argv, "--resume", tmp_path / "empty")
    assert code == 2 and "no envelope.cells.json there" in err, err


@pytest.mark.slow
def test_reproduce_envelopes_resumes_after_kill_9(cli, tmp_path):
    argv = ["reproduce", "envelopes", "--grid", "3x2", "--budget-per-cell", 40, "--seed", 1]
    killed = tmp_path / "killed"
    cmd = [sys.executable, "-m", "fovca_verify", *map(str, argv), "--workers", "1"]
    _kill_when([*cmd, "--out", str(killed)], lambda: _cells_done(killed) >= 1, 300)
    code, _, err = cli(*argv, "--resume", killed, "--workers", 1)
    assert code in (0, 1), err
    code, _, err = cli(*argv, "--out", tmp_path / "straight", "--workers", 1)
    assert code in (0, 1), err
    assert _without_seconds(killed / "summary.json") == _without_seconds(
        tmp_path / "straight" / "summary.json"
    )
    code, _, err = cli("reproduce", "fig6", "--resume", killed)
    assert code == 2 and "only envelopes and robustness resume" in err, err


def test_sigterm_releases_the_lock_and_resume_continues(cli, tmp_path):
    argv = CAMPAIGNS["random"]
    cmd = [sys.executable, "-m", "fovca_verify", "fuzz", *map(str, argv), "--workers", "2"]
    process = subprocess.Popen([*cmd, "--out", str(tmp_path)], stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not (tmp_path / "checkpoint.json").exists() and process.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    lines = err.decode().strip().splitlines()
    resume = shlex.join(["fovca", "fuzz", *map(str, argv), "--workers", "2", "--resume",
                         str(tmp_path)])  # fmt: skip
    assert process.returncode == 143 and lines == [
        f"fovca fuzz: terminated; continue with: {resume}"
    ], err
    assert not (tmp_path / ".lock").exists()
    assert not list(tmp_path.glob(".*.tmp")), "no half-written file"
    code, _, err = cli("fuzz", *argv, "--resume", tmp_path, "--workers", 1)
    assert code == 0, err
    assert json.loads((tmp_path / "summary.json").read_text())["simulations"] == 40_000


def test_sigterm_ends_an_envelope_without_running_the_rest_of_the_map(tmp_path):
    argv = ["envelope", "--x", "dt=0.1:1", "--y", "min-gap=0.25:4", "--grid", "30x30",
            "--budget-per-cell", 200, "--out", tmp_path, "--workers", 2]  # fmt: skip
    cmd = [sys.executable, "-m", "fovca_verify", *map(str, argv)]
    process = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not _cells_done(tmp_path) and process.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    process.send_signal(signal.SIGTERM)
    tick = time.monotonic()
    _, err = process.communicate(timeout=60)
    assert process.returncode == 143, err.decode()
    assert time.monotonic() - tick < 10, "the pool's queued cells were not cancelled"
    assert not (tmp_path / ".lock").exists()
    journal = json.loads((tmp_path / "envelope.cells.json").read_text())
    assert not journal["complete"] and 0 < len(journal["cells"]) < 900


@pytest.mark.parametrize(
    "damage",
    [
        lambda d: d["cells"].update({"0": "ab"}),
        lambda d: d["cells"].update({"0": [None, None]}),
        lambda d: d["cells"].update({"0": [1.0, 2.5]}),
        lambda d: d["cells"].update({"99": [1.0, 3]}),
        lambda d: d.update({"config": 5}),
        lambda d: d.update({"cells": [1, 2]}),
    ],
    ids=["string", "nulls", "fractional-count", "index-out-of-range", "config", "cells-list"],
)
def test_a_damaged_journal_is_one_line(cli, tmp_path, damage):
    argv = ["envelope", "--x", "dt=0.5:1", "--grid", 3, "--budget-per-cell", 10, "--steps", 50]
    assert cli(*argv, "--out", tmp_path)[0] in (0, 1)
    journal = tmp_path / "envelope.cells.json"
    data = json.loads(journal.read_text())
    damage(data)
    journal.write_text(json.dumps(data))
    code, _, err = cli(*argv, "--resume", tmp_path)
    assert code == 2 and str(journal) in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / ".lock").exists()


def _children(pid) -> list[int]:
    """The child processes of ``pid`` (Linux /proc)."""
    path = f"/proc/{pid}/task/{pid}/children"
    try:
        with open(path) as handle:
            return [int(c) for c in handle.read().split()]
    except OSError:
        return []


def _gone(pid) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


@pytest.mark.slow
@pytest.mark.skipif(not os.path.exists("/proc/self/task"), reason="needs Linux /proc")
def test_workers_die_with_a_killed_driver_and_free_the_directory(cli, tmp_path):
    argv = CAMPAIGNS["random"]
    cmd = [sys.executable, "-m", "fovca_verify", "fuzz", *map(str, argv), "--workers", "2"]
    process = subprocess.Popen([*cmd, "--out", str(tmp_path)], stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 60
    while not (_simulations(tmp_path / "checkpoint.json") and _children(process.pid)):
        assert process.poll() is None and time.monotonic() < deadline
        time.sleep(0.01)
    workers = _children(process.pid)
    process.send_signal(signal.SIGKILL)
    process.wait()
    deadline = time.monotonic() + 10
    while not all(_gone(w) for w in workers):
        assert time.monotonic() < deadline, f"workers {workers} outlived their driver"
        time.sleep(0.05)
    code, _, err = cli("fuzz", *argv, "--resume", tmp_path, "--workers", 1)
    assert code == 0, err
