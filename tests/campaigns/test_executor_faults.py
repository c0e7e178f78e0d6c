"""A lost scheduler, an unreachable one, a cluster without workers, a broken process pool.

Each is detected within a bounded time (``--lost-after``), never a hang, and ends with exit 3
(:class:`~fovca_verify.errors.EnvironmentFault`) and a checkpoint that resumes on any executor
to the uninterrupted result.
"""

from __future__ import annotations

import json
import os
import shlex
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from fault_tools import local_cluster

from fovca_verify.campaigns.fuzz import TIMING_FIELDS, FuzzConfig, fuzz
from fovca_verify.campaigns.runner import ExecutorChoice, Pool
from fovca_verify.cli import main
from fovca_verify.errors import EnvironmentFault
from fovca_verify.model.law import PaperLaw
from fovca_verify.search.spaces import make_space

ARGV = ["fuzz", "--method", "random", "--budget", "6000", "--steps", "200", "--seed", "3"]


def config(budget: int = 6000) -> FuzzConfig:
    space = make_space("pair", steps=200)
    return FuzzConfig(space=space, controller=PaperLaw(), controller_spec={"builtin": "paper"},
                      method="random", budget=budget, seed=3)  # fmt: skip


def summary(result) -> dict:
    data = result.to_dict() if hasattr(result, "to_dict") else json.loads(result.read_text())
    for key in TIMING_FIELDS:
        data.pop(key)
    return data


def when_checkpointed(folder, then) -> threading.Thread:
    """Call ``then()`` (in a thread) once ``folder``'s checkpoint holds a simulation."""

    def wait() -> None:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            try:
                if json.loads((folder / "checkpoint.json").read_text())["outcome"]["simulations"]:
                    break
            except (OSError, ValueError, KeyError):
                pass
            time.sleep(0.02)
        then()

    thread = threading.Thread(target=wait, daemon=True)
    thread.start()
    return thread


def test_an_unreachable_scheduler_is_exit_3_within_the_bound_and_resumes_elsewhere(cli, tmp_path):
    start = time.monotonic()
    code, _, err = cli(*ARGV, "--executor", "dask://127.0.0.1:9", "--lost-after", "2",
                       "--out", tmp_path / "run")  # fmt: skip
    assert time.monotonic() - start < 20
    (line,) = err.strip().splitlines()
    assert code == 3, err
    assert line.startswith("fovca fuzz: environment failed: dask tcp://127.0.0.1:9: cannot start "
                           "or reach the cluster within 2 s")  # fmt: skip
    words = shlex.split(line.split("; continue with: ")[1])
    assert words[0] == "fovca" and words[-2:] == ["--resume", str(tmp_path / "run")]
    at = words.index("--executor")  # resume on local processes instead
    code, _, err = cli(*words[1:at], *words[at + 2 :], "--workers", "2")
    assert code == 0, err
    assert cli(*ARGV, "--workers", "1", "--out", tmp_path / "straight")[0] == 0
    assert summary(tmp_path / "run" / "summary.json") == summary(
        tmp_path / "straight" / "summary.json"
    )


@pytest.mark.slow
def test_a_scheduler_closed_mid_campaign_is_a_fault_within_the_bound(tmp_path):
    cluster = local_cluster(1)
    try:
        when_checkpointed(tmp_path, lambda: cluster.sync(cluster.scheduler.close))
        start = time.monotonic()
        pool = Pool(ExecutorChoice("dask", 0, cluster.scheduler_address), lost_after=3)
        with pytest.raises(EnvironmentFault) as caught, pool:
            fuzz(config(), tmp_path, pool)
        assert time.monotonic() - start < 60
    finally:
        cluster.close()
    fault = caught.value
    assert "the scheduler of dask tcp://" in fault.failed and fault.resumable, str(fault)
    assert f"{tmp_path / 'checkpoint.json'} at " in str(fault)
    checkpoint = json.loads((tmp_path / "checkpoint.json").read_text())
    assert not checkpoint["complete"] and checkpoint["outcome"]["simulations"] < 6000
    with Pool(ExecutorChoice("processes", 2)) as pool:
        resumed = fuzz(config(), tmp_path, pool, resume=True)
    assert summary(resumed) == summary(fuzz(config(), tmp_path / "straight"))


def test_a_cluster_without_live_workers_is_a_fault_after_lost_after(tmp_path):
    cluster = local_cluster(0)
    try:
        start = time.monotonic()
        pool = Pool(ExecutorChoice("dask", 0, cluster.scheduler_address), lost_after=2)
        with pytest.raises(EnvironmentFault, match="has no live worker"), pool:
            fuzz(config(), tmp_path, pool)
        assert 2 <= time.monotonic() - start < 30
    finally:
        cluster.close()
    assert json.loads((tmp_path / "checkpoint.json").read_text())["outcome"]["simulations"] == 0


def children(pid: int) -> list[int]:
    """The live child processes of ``pid`` (from /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            found.append(int(stat.parent.name))
    return found


@pytest.mark.slow
def test_a_killed_process_pool_worker_is_exit_3_and_resumes_exactly(tmp_path):
    # In a fresh process: forking workers in a test process where Dask threads have run can
    # deadlock a child at birth (fork copies held locks), which is not the fault under test.
    argv = [arg if arg != "6000" else "40000" for arg in ARGV]
    command = [sys.executable, "-m", "fovca_verify", *argv, "--workers", "2", "--out", tmp_path]
    process = subprocess.Popen([str(a) for a in command], stderr=subprocess.PIPE, text=True)
    try:
        when_checkpointed(tmp_path, lambda: None).join(timeout=120)
        workers = [pid for pid in children(process.pid) if pid != process.pid]
        assert workers, "the campaign started no worker process"
        os.kill(workers[-1], signal.SIGKILL)
        _, err = process.communicate(timeout=120)
    finally:
        process.kill()
    assert process.returncode == 3, err
    (line,) = err.strip().splitlines()
    assert "a worker process died" in line and "--resume" in line, line
    straight = tmp_path / "straight"
    assert main([*map(str, argv), "--workers", "1", "--resume", str(tmp_path)]) in (0, 1)
    assert main([*map(str, argv), "--workers", "1", "--out", str(straight)]) in (0, 1)
    assert summary(tmp_path / "summary.json") == summary(straight / "summary.json")


@pytest.mark.slow
def test_a_dask_worker_killed_and_restarted_changes_nothing_but_the_retry_count(tmp_path):
    with Pool(ExecutorChoice("dask-local", 2)) as pool:
        pool.executor()
        client = pool._client
        pids = client.run(os.getpid)

        def kill_a_worker() -> None:
            time.sleep(0.5)
            os.kill(next(iter(pids.values())), signal.SIGKILL)

        when_checkpointed(tmp_path, kill_a_worker)
        result = fuzz(config(60_000), tmp_path, pool)
    assert result.retried >= 1, "the killed worker's task ran again"
    assert summary(result) == summary(fuzz(config(60_000), tmp_path / "straight"))
