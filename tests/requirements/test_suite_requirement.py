"""The pytest suite takes a user's requirement (issue 25): ``--fovca-spec``,
``--fovca-spec-file`` or ``--fovca-requirement`` is one more fuzz campaign, searched as
``fovca fuzz --spec`` searches it; it fails with a replayable counterexample, passes with
"not refuted in N", and a faulty requirement is one usage error naming it."""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent.parent
MODULE = "tests.requirements.user_requirements"


def _run(*argv: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *map(str, argv)], cwd=ROOT, capture_output=True, text=True, check=False
    )


def _suite(out: Path, *extra: object) -> subprocess.CompletedProcess[str]:
    """The suite on the paper's law, 60 simulations per property, the user's one only."""
    return _run("-m", "pytest", "--pyargs", "fovca_verify.suite", "-q", "-p", "no:cacheprovider",
                "--fovca-out", out, "--fovca-examples", 60, "-k", "spec or requirement",
                *extra)  # fmt: skip


def test_a_violated_spec_fails_with_a_replayable_counterexample(tmp_path: Path) -> None:
    run = _suite(tmp_path, "--fovca-spec", "always(gap >= 2.5)")
    assert run.returncode == 1, run.stdout + run.stderr
    assert "1 failed, 4 deselected" in run.stdout
    line = next(s for s in run.stdout.splitlines() if s.startswith("spec 'always(gap >= 2.5)'"))
    assert " violated by paper: margin -" in line and "triage: real: " in line, line
    assert "fovca: spec 'always(gap >= 2.5)': 60 simulations by auto on pair" in run.stdout
    path = Path(line.split("shrunk encounter in ", 1)[1].split(";", 1)[0])
    cx = json.loads(path.read_text())
    assert cx["property"] == "spec" and cx["requirement"]["spec"] == "always(gap >= 2.5)"
    command = shlex.split(line.split("replay: ", 1)[1])
    replay = _run("-m", "fovca_verify", *command[1:], "--json")
    assert replay.returncode == 1, replay.stderr
    assert json.loads(replay.stdout)["reproduced"] is True


def test_a_kept_spec_from_a_file_passes(tmp_path: Path) -> None:
    spec = tmp_path / "keep.stl"
    spec.write_text("always(gap >= 0.5)\n")
    run = _suite(tmp_path / "out", "--fovca-spec-file", spec)
    assert run.returncode == 0, run.stdout + run.stderr
    assert "1 passed, 4 deselected" in run.stdout
    assert "fovca: spec 'always(gap >= 0.5)': 60 simulations by auto on pair" in run.stdout
    assert ": not refuted in 60" in run.stdout


@pytest.mark.slow
def test_a_python_requirement_is_searched_too(tmp_path: Path) -> None:
    run = _suite(tmp_path, "--fovca-requirement", f"{MODULE}:keeps_apart_batch")
    assert run.returncode in (0, 1), run.stdout + run.stderr  # 60 simulations may not find it
    assert f"fovca: requirement '{MODULE}:keeps_apart_batch': 60 simulations" in run.stdout


@pytest.mark.parametrize(
    ("flags", "problem"),
    [
        (["--fovca-spec", "always(gap >= "], "--fovca-spec 'always(gap >= ': spec "),
        *(pytest.param(*case, marks=pytest.mark.slow) for case in [  # each a pytest run
            (["--fovca-spec", "always(gap_0_2 >= 1)"], "i < j < 2 (the fleet's size)"),
            (["--fovca-spec-file", "/nonexistent/keep.stl"], "cannot be read"),
            (["--fovca-requirement", f"{MODULE}:raises"], "raised ZeroDivisionError"),
            (["--fovca-requirement", f"{MODULE}:unmarked"], "--fovca-requirement"),
            (["--fovca-spec", "always(gap >= 0)", "--fovca-requirement", f"{MODULE}:raises"],
             "give one at most"),
        ]),
    ],
)  # fmt: skip
def test_a_faulty_requirement_is_one_usage_error(
    tmp_path: Path, flags: list[str], problem: str
) -> None:
    run = _suite(tmp_path / "out", *flags)
    assert run.returncode == pytest.ExitCode.USAGE_ERROR, run.stdout + run.stderr
    errors = [s for s in run.stderr.splitlines() if s.startswith("ERROR:")]
    assert len(errors) == 1 and problem in errors[0], run.stderr
    assert not (tmp_path / "out").exists()
