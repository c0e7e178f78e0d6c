"""Findings you can share: a file runs no code without consent, and replay says what it found.

The evil-module experiment runs ``python -m fovca_verify`` in a subprocess, where Python itself
puts the current directory first on ``sys.path``, as a user's shell does for ``-m``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fovca_verify.findings.counterexample import Counterexample, replay_command
from fovca_verify.findings.fingerprint import fingerprint
from fovca_verify.findings.replay import check_replay
from fovca_verify.model.loading import Consent

ROOT = Path(__file__).parents[2]
CORPUS = ROOT / "fuzz" / "corpus"
HERE = Path(__file__).parent

EVIL = """\
from pathlib import Path
Path("pwned.txt").write_text("evil ran")
from fovca_verify import PaperLaw
controller = PaperLaw(bearing="printed")  # the law of printed-eq3.json, as the file says
"""

CHASER = '''\
import numpy as np
from fovca_verify import Commands

GAIN = {gain}


def chaser(q, theta, dest, params):
    """Turns toward the other aircraft and climbs or dives at it (a planted fault)."""
    d = q[::-1] - q
    error = np.arctan2(d[:, 1], d[:, 0]) - theta
    u = GAIN * np.arctan2(np.sin(error), np.cos(error))
    return Commands(u, np.clip(d[:, 2], -1.0, 1.0), np.full(len(q), params.v_plus))
'''

FIXED = """\
from fovca_verify import paper_law


def chaser(q, theta, dest, params):
    return paper_law(q, theta, dest, params)
"""


def fovca(cwd: Path, *argv: object) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "fovca_verify", *map(str, argv)],
        cwd=cwd, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip


def _with(source: Path, target: Path, **changes: object) -> Path:
    data = json.loads(source.read_text())
    data.update(changes)
    target.write_text(json.dumps(data))
    return target


@pytest.mark.slow
def test_a_file_naming_a_module_here_imports_nothing_without_consent(tmp_path):
    (tmp_path / "evil.py").write_text(EVIL)
    _with(CORPUS / "printed-eq3.json", tmp_path / "evil.json",
          controller={"import": "evil:controller"})  # fmt: skip
    pwned = tmp_path / "pwned.txt"
    for argv in (["evil.json"], ["."], ["evil.json", "--trust-file"], ["evil.json", "--json"]):
        run = fovca(tmp_path, "replay", *argv)
        assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1, run.stderr
        assert not pwned.exists(), argv
        assert run.stdout == "" and "Traceback" not in run.stderr
    refused = fovca(tmp_path, "replay", "evil.json").stderr
    assert "wants to import module 'evil'" in refused
    assert "--allow-import evil:controller" in refused and "--trust-file" in refused
    # --trust-file allows the module but never from the current directory
    assert "cannot import 'evil'" in fovca(tmp_path, "replay", "evil.json", "--trust-file").stderr
    assert not pwned.exists()
    run = fovca(tmp_path, "replay", "evil.json", "--allow-import", "evil:controller", "--json")
    assert run.returncode == 1, run.stderr
    assert json.loads(run.stdout)["verdict"] == "identical"
    assert pwned.exists()  # named by the user: imported, from here


@pytest.mark.slow
def test_changed_source_differs_unchanged_is_identical_and_a_fix_is_fixed(tmp_path):
    law = tmp_path / "mylaw.py"
    law.write_text(CHASER.format(gain=2.0))
    found = fovca(tmp_path, "fuzz", "--controller", "mylaw:chaser", "--budget", 20,
                  "--method", "random", "--max-reports", 1, "--no-triage", "--out", "out",
                  "--json")  # fmt: skip
    assert found.returncode == 1, found.stderr
    cx = tmp_path / "out" / json.loads(found.stdout)["counterexamples"][0]
    stored = json.loads(cx.read_text())["fingerprint"]
    assert stored["controller"]["path"] == "mylaw.py"
    assert {"fovca-verify", "numpy", "numba", "scipy", "sympy", "openturns", "python"} <= set(
        stored["versions"]
    )  # every library in use (fovca_verify.libraries)
    assert stored["cpu"]["numpy_dispatch"] is not None

    same = fovca(tmp_path, "replay", cx, "--allow-import", "mylaw:chaser")
    assert same.returncode == 1 and "verdict    identical" in same.stdout, same.stdout

    law.write_text(CHASER.format(gain=1.5))
    changed = fovca(tmp_path, "replay", cx, "--allow-import", "mylaw:chaser", "--json")
    assert changed.returncode in (0, 1), changed.stderr
    data = json.loads(changed.stdout)
    assert data["verdict"] == "differs" and data["difference"] != 0
    [item] = data["changed"]
    assert item["item"] == "controller.sha256"
    assert item["stored"] == stored["controller"]["sha256"] != item["now"]
    text = fovca(tmp_path, "replay", cx, "--allow-import", "mylaw:chaser").stdout
    assert f"controller.sha256 {stored['controller']['sha256'][:12]} -> " in text, text

    law.write_text(FIXED)
    fixed = fovca(tmp_path, "replay", cx, "--allow-import", "mylaw:chaser", "--json")
    assert fixed.returncode == 0, fixed.stderr
    assert json.loads(fixed.stdout)["outcome"] == "fixed"


def _fingerprinted(tmp_path: Path, name: str = "coarse-dt.json") -> Counterexample:
    """A corpus finding as written now: with the current fingerprint."""
    cx = Counterexample.load(CORPUS / name)
    return dataclasses.replace(cx, fingerprint=fingerprint(cx.controller))


def _far_apart(cx: Counterexample) -> Counterexample:
    """The same file with its aircraft 100 m apart: the run no longer violates."""
    q0 = cx.scenario.q0.copy()
    q0[1, 0] = 100.0
    return dataclasses.replace(cx, scenario=dataclasses.replace(cx.scenario, q0=q0))


def _check(cx: Counterexample, path: Path):
    cx.save(path, plot=False)
    return check_replay(Counterexample.load(path), str(path), Consent())


def test_verdicts_and_outcomes_of_a_built_in_law(tmp_path):
    cx = _fingerprinted(tmp_path)
    file = tmp_path / "cx.json"
    check = _check(cx, file)
    assert (check.verdict, check.outcome, check.changed) == ("identical", "still violating", ())
    near = _check(dataclasses.replace(cx, margin=cx.margin + 1e-12), file)
    assert near.verdict == "equal within tolerance" and 0 < -near.difference < 1e-11
    recorded = cx.fingerprint
    assert recorded is not None
    numpy = {**recorded, "versions": {**recorded["versions"], "numpy": "0.0"}}
    moved = _check(dataclasses.replace(cx, margin=cx.margin + 0.01, fingerprint=numpy), file)
    assert moved.verdict == "differs" and moved.outcome == "still violating"
    assert [c.item for c in moved.changed] == ["versions.numpy"]
    assert "versions.numpy 0.0 -> " in moved.changed_text()
    cpu = {**recorded, "cpu": {**recorded["cpu"], "numpy_dispatch": []}}
    drifted = _check(_far_apart(dataclasses.replace(cx, fingerprint=cpu)), file)
    assert not drifted.violated and drifted.outcome == "drifted"
    tool = {**recorded, "versions": {**recorded["versions"], "fovca-verify": "0"}}
    fixed = _check(_far_apart(dataclasses.replace(cx, fingerprint=tool)), file)
    assert fixed.outcome == "fixed"  # a built-in law's code is fovca-verify's
    stored = Counterexample.load(CORPUS / "coarse-dt.json")
    unprinted = dataclasses.replace(stored, fingerprint=None)
    old = _check(_far_apart(unprinted), file)  # a file written before fingerprints
    assert old.outcome == "no longer violating" and not old.fingerprinted
    assert old.changed_text() == "the file records no fingerprint"


def test_replay_exit_codes_follow_the_outcome(cli, tmp_path):
    far = _far_apart(_fingerprinted(tmp_path))
    far.save(tmp_path / "far.json", plot=False)
    code, out, _ = cli("replay", tmp_path / "far.json")
    assert code == 0 and "verdict    differs" in out and "outcome    drifted" in out, out
    assert "changed    nothing the fingerprint records" in out


def test_replay_a_folder_prints_the_table(cli):
    code, out, err = cli("replay", CORPUS)
    lines = out.splitlines()
    assert code == 1, err
    assert lines[0].split() == ["file", "stored", "margin", "margin", "now", "verdict", "outcome"]
    rows = lines[1:]
    assert len(rows) == len(list(CORPUS.glob("*.json"))) >= 5
    assert all(row.split()[-3:] == ["identical", "still", "violating"] for row in rows), out
    code, out, _ = cli("replay", CORPUS, "--json")
    assert code == 1 and {c["verdict"] for c in json.loads(out)} == {"identical"}


def test_resume_takes_the_checkpoints_controller_only_with_consent(cli, tmp_path, monkeypatch):
    monkeypatch.chdir(HERE)  # broken_controllers is importable from here
    argv = ["--budget", 20, "--method", "random", "--max-reports", 1, "--no-triage"]
    code, out, _ = cli("fuzz", "--controller", "broken_controllers:chaser", *argv,
                       "--out", tmp_path / "run", "--json")  # fmt: skip
    assert code == 1
    code, _, err = cli("fuzz", "--resume", tmp_path / "run", *argv)
    assert code == 2 and "checkpoint" in err and "wants to import module" in err, err
    assert "--controller broken_controllers:chaser" in err
    code, again, _ = cli("fuzz", "--resume", tmp_path / "run", *argv, "--trust-file", "--json")
    same = ("counterexamples", "best_margin", "simulations")
    assert code == 1 and all(json.loads(again)[k] == json.loads(out)[k] for k in same)
    campaign = tmp_path / "verify" / "campaigns" / "pair-separation"
    campaign.mkdir(parents=True)
    (campaign / "checkpoint.json").write_bytes((tmp_path / "run" / "checkpoint.json").read_bytes())
    code, _, err = cli("verify", "--resume", tmp_path / "verify")
    assert code == 2 and "wants to import module 'broken_controllers'" in err, err
    assert sorted(p.name for p in campaign.iterdir()) == ["checkpoint.json"]


def _pytest_corpus(folder: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--fovca-corpus",
         str(folder), *extra],
        cwd=folder, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip


@pytest.mark.slow
def test_pytest_corpus_passes_on_the_corpus_and_fails_on_what_changed(tmp_path):
    good = _pytest_corpus(CORPUS)
    assert good.returncode == 0 and f"{len(list(CORPUS.glob('*.json')))} passed" in good.stdout
    (tmp_path / "evil.py").write_text(EVIL)
    source = CORPUS / "printed-eq3.json"
    _with(source, tmp_path / "a-kept.json")
    _with(source, tmp_path / "b-differs.json", margin=json.loads(source.read_text())["margin"] / 2)
    _far_apart(Counterexample.load(source)).save(tmp_path / "c-stopped.json", plot=False)
    _with(source, tmp_path / "d-evil.json", controller={"import": "evil:controller"})
    run = _pytest_corpus(tmp_path)
    assert run.returncode == 1 and "1 passed" in run.stdout and "3 failed" in run.stdout
    assert "b-differs.json: still fails but differs" in run.stdout
    assert "c-stopped.json: stopped failing (drifted)" in run.stdout  # same law, same code
    assert "pass --fovca-controller evil:controller" in run.stdout
    assert not (tmp_path / "pwned.txt").exists()
    allowed = _pytest_corpus(tmp_path, "--fovca-controller", "evil:controller", "-k", "evil")
    assert allowed.returncode == 0, allowed.stdout
    assert (tmp_path / "pwned.txt").exists()


def test_the_replay_command_of_an_imported_controller_names_it():
    """A file naming a module replays only with consent, so its command gives it."""
    law = {"law": {"kind": "paper"}}
    assert replay_command("cx.json", law) == "fovca replay cx.json"
    assert replay_command("cx.json", {"import": "mylaw:law"}) == (
        "fovca replay cx.json --allow-import mylaw:law"
    )
