"""``fovca risk``: the command, its one-line errors, and the message when openturns is missing."""

from __future__ import annotations

import json
import sys

import pytest


def test_risk_prints_the_estimate_and_writes_its_files(cli, tmp_path):
    code, out, err = cli("risk", "--mutant", "weak-avoidance", "--event", "min-gap<0.5",
                         "--estimator", "crude", "--budget", 600, "--workers", 1,
                         "--out", tmp_path, "--json")  # fmt: skip
    data = json.loads(out)
    assert code == 1 and err == ""  # failures seen: exit 1, like a counterexample
    assert data["estimate"]["estimator"] == "crude" and data["estimate"]["simulations"] == 600
    assert data["model"]["space"]["space"] == "fig5" and data["event"] == "min-gap<0.5"
    assert (tmp_path / "risk.md").read_text().startswith("# Risk: P(min-gap<0.5)")
    assert (tmp_path / "risk-curve.png").stat().st_size > 5000


def test_no_failure_exits_0_with_the_bound(cli):
    code, out, _ = cli("risk", "--estimator", "crude", "--budget", 300, "--workers", 1)
    assert code == 0 and "no failure in 300 simulations: P <= 0.01 (95%" in out


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--event", "gap<1"], "--event 'gap<1'"),
        (["--estimator", "magic"], "--estimator"),
        (["--model", "/nonexistent.json"], "--model '/nonexistent.json': cannot read"),
        (["--param", "r=-1"], "parameter r=-1.0"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(cli, argv, words):
    code, out, err = cli("risk", "--budget", 10, *argv)
    assert code == 2 and out == "" and words in err and err.count("\n") == 1


def test_a_bad_model_file_names_the_field(cli, tmp_path):
    spec = tmp_path / "model.json"
    spec.write_text(json.dumps({"marginals": {"psi": {"beta": [0, 1]}}}))
    code, _, err = cli("risk", "--model", spec, "--budget", 10)
    assert code == 2 and "marginals.psi" in err and "A > 0" in err


def test_without_openturns_one_clear_line_and_exit_2(cli, monkeypatch):
    monkeypatch.setitem(sys.modules, "openturns", None)  # import openturns raises ImportError
    code, _, err = cli("risk", "--budget", 10)
    assert code == 2 and "pip install 'fovca-verify[risk]'" in err and err.count("\n") == 1


def test_sobol_indices_are_recorded_and_printed(cli):
    code, out, _ = cli("risk", "--estimator", "crude", "--budget", 50, "--sobol", 60,
                       "--workers", 1, "--json")  # fmt: skip
    data = json.loads(out)
    assert code == 0 and set(data["sobol"]["inputs"]) == {"e", "psi", "h"}
    assert data["sobol"]["simulations"] == 60 * 5
