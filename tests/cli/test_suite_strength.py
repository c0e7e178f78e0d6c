"""The pytest suite searches as ``fovca fuzz`` does, with a default strength from measured
throughput: the planted turn-rate clip of ``examples.clipped_turn_law`` (found by ``fovca
fuzz`` within 150 simulations on the pair space) fails on separation with its defaults, with a
replayable counterexample file, and the same wrapper without the fault passes."""

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from fovca_verify.suite.strength import CAP, FLOOR, Strength

ROOT = Path(__file__).parent.parent.parent
BUGGY = "examples.clipped_turn_law:batched_buggy"
CORRECT = "examples.clipped_turn_law:batched_correct"


def _run(*argv: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *map(str, argv)], cwd=ROOT, capture_output=True, text=True, check=False
    )


def _suite(law: str, out: Path, *extra: object) -> subprocess.CompletedProcess[str]:
    return _run("-m", "pytest", "--pyargs", "fovca_verify.suite", "-q", "-p", "no:cacheprovider",
                "--fovca-controller", law, "--fovca-out", out, "-k", "separation",
                *extra)  # fmt: skip


def _strength(stdout: str) -> int:
    line = next(s for s in stdout.splitlines() if s.startswith("fovca: by default:"))
    found = re.search(r"-> (\d+) simulations per property", line)
    assert found is not None, line
    return int(found.group(1))


@pytest.mark.slow
def test_the_planted_fault_fails_with_the_defaults_and_replays(tmp_path):
    run = _suite(BUGGY, tmp_path)
    assert run.returncode == 1, run.stdout
    budget = _strength(run.stdout)
    assert FLOOR <= budget <= CAP
    assert f"fovca: separation: {budget} simulations by auto on pair, best margin -" in run.stdout
    line = next(s for s in run.stdout.splitlines() if s.startswith("separation violated by"))
    assert "triage: real" in line
    command = shlex.split(line.split("replay: ", 1)[1])
    replay = _run("-m", "fovca_verify", *command[1:], "--json")
    assert replay.returncode == 1, replay.stderr
    assert json.loads(replay.stdout)["reproduced"] is True


@pytest.mark.slow
def test_the_wrapper_without_the_fault_passes_with_the_defaults(tmp_path):
    run = _suite(CORRECT, tmp_path)
    assert run.returncode == 0, run.stdout
    budget = _strength(run.stdout)
    assert f"separation: {budget} simulations by auto on pair" in run.stdout
    assert f": not refuted in {budget}" in run.stdout


def test_a_count_is_the_strength_and_a_bad_one_is_refused(tmp_path):
    run = _suite(BUGGY, tmp_path, "--fovca-examples", 0)
    assert run.returncode != 0 and "--fovca-examples: 0: must be a whole number" in run.stderr


@pytest.mark.parametrize(
    ("strength", "text"),
    [
        (Strength(40, "count"), "--fovca-examples 40: 40 simulations per property"),
        (Strength(900, "time", 60.0, 61.2), "--fovca-time 60 s at 61.2 simulations/s measured"),
        (Strength(300, "default", 240.0, 2.5), f"within [{FLOOR}, {CAP}] -> 300 simulations"),
    ],
)
def test_the_strength_says_how_it_was_chosen(strength, text):
    assert text in strength.describe()
    assert strength.how == "count" or "--fovca-examples" in strength.describe()
