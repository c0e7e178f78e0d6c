"""The checked controller adapter, and every path that calls a user controller through it."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fovca_verify import paper_law
from fovca_verify.engines.adapter import (
    ControllerError,
    NonFiniteCommandError,
    checked_commands,
)
from fovca_verify.findings.triage import triage
from fovca_verify.model.law import Commands
from fovca_verify.model.params import Params
from fovca_verify.model.scenarios import example

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))
import user_laws  # noqa: E402

Q = np.array([[0.0, 0.0, 0.0], [10.0, 1.0, 0.5]])
THETA = np.array([0.0, np.pi])
DEST = np.array([[100.0, 0.0, 0.0], [-100.0, 0.0, 0.0]])


def _call(law):
    return checked_commands(law, Q, THETA, DEST, Params())


@pytest.mark.parametrize("law", [user_laws.tuple_law, user_laws.list_law, paper_law])
def test_commands_tuples_and_sequences_are_accepted_alike(law):
    out = _call(law)
    expected = paper_law(Q, THETA, DEST, Params())
    assert isinstance(out, Commands)
    for got, want in zip(out, expected, strict=True):
        assert got.dtype == np.float64 and np.array_equal(got, want)


@pytest.mark.parametrize(
    ("answer", "message"),
    [
        (None, "returned NoneType, expected Commands"),
        ("ulv", "returned str"),
        ((np.zeros(2), np.zeros(2)), "returned 2 items, expected three"),
        ((np.zeros(2), np.zeros(2), np.zeros(3)), "v of shape (3,), expected (2,)"),
        ((np.zeros(2), np.zeros((2, 1)), np.zeros(2)), "l of shape (2, 1)"),
        ((np.zeros(2), ["a", "b"], np.zeros(2)), "non-numeric"),
    ],
)
def test_wrong_answers_are_one_clear_error_naming_the_controller(answer, message):
    def law(q, theta, dest, params):
        return answer

    with pytest.raises(ControllerError, match="controller") as info:
        _call(law)
    assert message in str(info.value) and "law" in str(info.value)
    assert " at q=[[" in str(info.value) and "theta=[" in str(info.value)  # the state
    assert not isinstance(info.value, NonFiniteCommandError)


def test_a_raising_controller_is_named_with_the_state():
    with pytest.raises(ControllerError, match=r"user_laws:raising_law raised RuntimeError: "
                       r"sensor offline at q=\[\[0\.0"):  # fmt: skip
        _call(user_laws.raising_law)


def test_nonfinite_commands_are_their_own_error():
    def law(q, theta, dest, params):
        return (np.zeros(2), np.array([0.0, np.inf]), np.ones(2))

    with pytest.raises(NonFiniteCommandError, match=r"non-finite l=\[0\.0, inf\] at q="):
        _call(law)


def test_the_controller_gets_copies_of_the_state():
    def vandal(q, theta, dest, params):
        q[:] = 0.0
        theta[:] = 0.0
        return Commands(np.zeros(2), np.zeros(2), np.ones(2))

    q, theta = Q.copy(), THETA.copy()
    checked_commands(vandal, q, theta, DEST, Params())
    assert np.array_equal(q, Q) and np.array_equal(theta, THETA)


def _calls_a_controller(path: Path) -> bool:
    """Whether the module calls something named ``controller`` (or ``*.controller``)."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call):
            f = node.func
            if (isinstance(f, ast.Name) and f.id == "controller") or (
                isinstance(f, ast.Attribute) and f.attr == "controller"
            ):
                return True
    return False


def test_no_module_calls_a_controller_but_the_adapter():
    """symbolic/ is outside the rule: it calls the built-in PaperLaw only. studies/bench.py
    times the bare call on purpose: the controller's own time, the denominator of the
    engine-overhead figures (it runs the bench's own two controllers, never a user's)."""
    package = HERE.parents[1] / "fovca_verify"
    callers = [
        str(path.relative_to(package))
        for path in sorted(package.rglob("*.py"))
        if "symbolic" not in path.parts and _calls_a_controller(path)
    ]
    assert callers == ["engines/adapter.py", "studies/bench.py"]


ADAPTER_CALLS = {"checked_commands", "CheckedController", "BatchedCall", "LockstepCall"}


@pytest.mark.parametrize(
    "module",
    ["engines/reference.py", "engines/lean.py", "engines/batched.py", "findings/triage.py"],
)
def test_every_engine_reaches_the_controller_through_the_adapter(module):
    """The generic, lean and batched engines and triage's tiers import a checked call."""
    tree = ast.parse((HERE.parents[1] / "fovca_verify" / module).read_text())
    imported = {
        alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and (node.module or "").endswith("adapter")
        for alias in node.names
    }
    assert imported & ADAPTER_CALLS, module


def test_triage_runs_a_tuple_controller_in_every_tier():
    result = triage(replace(example("head-on"), steps=300), user_laws.tuple_law, "separation")
    assert set(result.tiers) == {"as_simulated", "sampled_data", "continuous"}
    assert all(t.status == "not violated" for t in result.tiers.values()), result
    assert result.real_in == []


def _fovca(*argv: object, cwd: Path = HERE) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "fovca_verify", *map(str, argv)],
        cwd=cwd, capture_output=True, text=True, check=False,
    )  # fmt: skip


def test_fuzz_and_triage_of_a_tuple_controller_write_a_real_finding(tmp_path):
    run = _fovca("fuzz", "--controller", "user_laws:tuple_chaser", "--budget", 20,
                 "--max-gap", 8, "--max-reports", 1, "--out", tmp_path)  # fmt: skip
    assert run.returncode == 1, run.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    [finding] = summary["findings"]
    assert finding["kind"] == "violation" and finding["real"] is True
    assert "sampled_data" in finding["real_in"]
    assert "AttributeError" not in run.stderr


def test_fuzz_of_a_raising_controller_is_exit_2_and_one_line(tmp_path):
    run = _fovca("fuzz", "--controller", "user_laws:raising_law", "--budget", 2,
                 "--out", tmp_path)  # fmt: skip
    assert run.returncode == 2
    assert "user_laws:raising_law raised RuntimeError: sensor offline" in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1, run.stderr


@pytest.mark.slow
def test_fuzz_of_a_controller_going_nan_writes_numerical_faults(tmp_path):
    run = _fovca("fuzz", "--controller", "user_laws:nan_when_close", "--budget", 20,
                 "--max-gap", 8, "--max-reports", 1, "--out", tmp_path)  # fmt: skip
    assert run.returncode == 1, run.stderr
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["numerical_faults"] > 0
    [finding] = summary["findings"]
    assert finding["kind"] == "numerical-fault" and finding["margin"] is None
    stored = json.loads((tmp_path / finding["file"]).read_text())
    assert stored["kind"] == "numerical-fault" and stored["margin"] is None
    tiers = stored["triage"]["tiers"]
    assert tiers["as_simulated"]["status"] == "inconclusive"
    assert "returned a non-finite u=[nan, nan]" in tiers["sampled_data"]["reason"]
    replay = _fovca("replay", "--json", tmp_path / finding["file"],
                    "--controller", "user_laws:nan_when_close")  # fmt: skip
    assert replay.returncode == 1 and json.loads(replay.stdout)["reproduced"] is True


def _suite(law: str, out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "pytest", "--pyargs", "fovca_verify.suite", "-q",
         "-p", "no:cacheprovider", "--fovca-controller", law, "--fovca-examples", "8",
         "--fovca-steps", "200", "--fovca-out", str(out), *extra],
        cwd=HERE, capture_output=True, text=True, check=False,
    )  # fmt: skip


@pytest.mark.slow
def test_the_pytest_suite_reports_a_counterexample_of_a_tuple_controller(tmp_path):
    broken = _suite("user_laws:tuple_chaser", tmp_path)
    assert broken.returncode == 1, broken.stdout
    assert "AttributeError" not in broken.stdout
    assert "separation violated by user_laws:tuple_chaser" in broken.stdout
    assert "triage: real" in broken.stdout


@pytest.mark.slow
def test_the_pytest_suite_passes_the_paper_law_as_a_tuple(tmp_path):
    run = _suite("user_laws:tuple_law", tmp_path)
    assert run.returncode == 0, run.stdout


@pytest.mark.slow
def test_the_pytest_suite_reports_a_numerical_fault_of_a_controller_going_nan(tmp_path):
    # the search as fuzz's: cem's first 8 runs keep their distance; 60 come within 6
    run = _suite("user_laws:nan_when_close", tmp_path, "--fovca-examples", "60", "-k", "separation")
    assert run.returncode == 1, run.stdout
    assert "violated by user_laws:nan_when_close: a numerical fault" in run.stdout
    assert "triage: numerical fault: the run went non-finite" in run.stdout
