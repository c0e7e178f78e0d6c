"""A @batched controller by import path: campaigns on worker processes, replay, pytest suite."""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
FAULTY = "examples.batched_faulty_law:controller"
PAPER = "examples.batched_paper_law:controller"


def _run(*argv: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *map(str, argv)], cwd=ROOT, capture_output=True, text=True, check=False
    )


@pytest.mark.slow
def test_fuzz_on_two_workers_finds_the_batched_fault_and_replay_reproduces_it(tmp_path):
    run = _run("-m", "fovca_verify", "fuzz", "--controller", FAULTY, "--property",
               "input-bounds", "--method", "random", "--budget", 1000, "--workers", 2,
               "--max-reports", 1, "--no-triage", "--out", tmp_path)  # fmt: skip
    assert run.returncode == 1, run.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["execution"]["executor"] == "processes:2"
    assert summary["controller"] == {"import": FAULTY}
    [finding] = summary["findings"]
    assert finding["kind"] == "violation" and finding["margin"] < 0
    replay = _run("-m", "fovca_verify", "replay", "--json", tmp_path / finding["file"],
                  "--controller", FAULTY)  # fmt: skip
    assert replay.returncode == 1 and json.loads(replay.stdout)["reproduced"] is True


def _suite(law: str, out: Path) -> subprocess.CompletedProcess[str]:
    return _run("-m", "pytest", "--pyargs", "fovca_verify.suite", "-q", "-p", "no:cacheprovider",
                "--fovca-controller", law, "--fovca-examples", 8, "--fovca-steps", 200,
                "--fovca-out", out)  # fmt: skip


@pytest.mark.slow
def test_the_pytest_suite_passes_the_batched_paper_law(tmp_path):
    run = _suite(PAPER, tmp_path)
    assert run.returncode == 0, run.stdout


@pytest.mark.slow
def test_the_pytest_suite_fails_the_batched_faulty_law_with_a_replayable_counterexample(tmp_path):
    run = _suite(FAULTY, tmp_path)
    assert run.returncode == 1, run.stdout
    assert f"input-bounds violated by {FAULTY}" in run.stdout
    line = next(s for s in run.stdout.splitlines() if s.startswith("input-bounds violated"))
    command = shlex.split(line.split("replay: ", 1)[1])
    assert command[:2] == ["fovca", "replay"]
    replay = _run("-m", "fovca_verify", *command[1:], "--json")
    assert replay.returncode == 1, replay.stderr
    assert json.loads(replay.stdout)["reproduced"] is True
