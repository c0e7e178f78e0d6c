"""``fovca replay --against``, ``fovca replay DIR`` on a fuzz output folder, and ``fovca
simulate`` on a counterexample file, with the planted fault of ``examples.clipped_turn_law``
(the paper's law, its turn rate clipped to 0.15 rad/s instead of 1.5)."""

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent.parent
BUGGY = "examples.clipped_turn_law:batched_buggy"
CORRECT = "examples.clipped_turn_law:batched_correct"


@pytest.fixture(scope="module")
def fuzzed(tmp_path_factory):
    """A fuzz output folder of the planted fault: one counterexample, a summary, a checkpoint."""
    import os

    from fovca_verify.cli import main

    out = tmp_path_factory.mktemp("fuzzed")
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        code = main(["fuzz", "--controller", BUGGY, "--budget", "150", "--no-triage",
                     "--max-reports", "1", "--out", str(out)])  # fmt: skip
    finally:
        os.chdir(cwd)
    assert code == 1
    return out


@pytest.fixture
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def _cx(folder: Path) -> Path:
    return folder / json.loads((folder / "summary.json").read_text())["counterexamples"][0]


def test_against_the_fix_says_fixed(cli, fuzzed, at_root):
    code, out, err = cli("replay", _cx(fuzzed), "--against", CORRECT)
    assert code == 0, err
    assert "outcome    fixed" in out and "moved by +" in out and "1000 steps" in out, out
    code, out, _ = cli("replay", _cx(fuzzed), "--against", CORRECT, "--json")
    data = json.loads(out)
    assert data["outcome"] == "fixed" and data["against"] == CORRECT
    assert data["margin"] > 0 > data["stored_margin"] and data["difference"] > 0


def test_against_the_same_law_is_still_violating(cli, fuzzed, at_root):
    code, out, _ = cli("replay", _cx(fuzzed), "--against", BUGGY, "--json")
    data = json.loads(out)
    assert code == 1 and data["outcome"] == "still violating" and data["margin"] < 0


def test_against_imports_nothing_the_file_names(cli, fuzzed, at_root, tmp_path):
    """The file names a module nobody allowed; --against runs the built-in law instead."""
    data = json.loads(_cx(fuzzed).read_text())
    data["controller"] = {"import": "evil_nowhere:controller"}
    evil = tmp_path / "evil.json"
    evil.write_text(json.dumps(data))
    code, out, err = cli("replay", evil, "--against", "paper", "--json")
    assert code == 0 and json.loads(out)["outcome"] == "fixed", err
    code, _, err = cli("replay", evil)  # without --against the consent rule holds as before
    assert code == 2 and "nothing imported" in err


def test_replay_a_fuzz_folder_skips_its_books(cli, fuzzed, at_root):
    code, out, err = cli("replay", fuzzed, "--allow-import", BUGGY)
    assert code == 1, err
    assert "still violating" in out and "skipped    checkpoint.json, summary.json" in out, out
    code, out, _ = cli("replay", fuzzed, "--against", CORRECT)
    assert code == 0 and "fixed" in out and "margin moved by +" in out


def test_a_folder_of_books_only_is_refused(cli, tmp_path):
    (tmp_path / "summary.json").write_text("{}")
    code, _, err = cli("replay", tmp_path)
    assert code == 2 and "without counterexample files" in err and "summary.json" in err


def test_simulate_runs_a_counterexample_file(cli, fuzzed, at_root):
    code, out, err = cli("simulate", _cx(fuzzed), "--controller", BUGGY, "--json")
    assert code == 1 and json.loads(out)["collision"], err
    code, out, _ = cli("simulate", _cx(fuzzed), "--json")  # the paper's law, same encounter
    assert code == 0 and not json.loads(out)["collision"]


def test_bad_against_is_one_line(cli, fuzzed, at_root):
    code, _, err = cli("replay", _cx(fuzzed), "--against", "no_such_module:law")
    assert code == 2 and "cannot import" in err and len(err.strip().splitlines()) == 1
