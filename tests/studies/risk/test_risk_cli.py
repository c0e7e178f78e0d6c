"""``fovca risk``: the command, its one-line errors, and the message when openturns is missing."""

from __future__ import annotations

import json
import sys
import time

import pytest


def test_risk_prints_the_estimate_and_writes_its_files(cli, tmp_path):
    code, out, err = cli("risk", "--mutant", "weak-avoidance", "--event", "closest-gap<0.5",
                         "--estimator", "crude", "--budget", 600, "--workers", 1,
                         "--out", tmp_path, "--json")  # fmt: skip
    data = json.loads(out)
    assert code == 1 and err == ""  # failures seen: exit 1, like a counterexample
    assert data["estimate"]["estimator"] == "crude" and data["estimate"]["simulations"] == 600
    assert data["model"]["space"]["space"] == "fig5" and data["event"] == "closest-gap<0.5"
    assert (tmp_path / "risk.md").read_text().startswith("# Risk: P(closest-gap<0.5)")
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
    assert code == 2 and "pip install 'openturns>=1.27'" in err and err.count("\n") == 1


def test_sobol_indices_are_recorded_and_printed(cli):
    code, out, _ = cli("risk", "--estimator", "crude", "--budget", 50, "--sobol", 60,
                       "--workers", 1, "--json")  # fmt: skip
    data = json.loads(out)
    assert code == 0 and set(data["sobol"]["inputs"]) == {"e", "psi", "h"}
    assert data["sobol"]["simulations"] == 60 * 5


def test_sobol_over_chosen_parameters_sees_which_ones_enter_the_margin(cli):
    """Under weak avoidance the avoidance gain K_avoid drives the minimum gap; the time step
    dt (a numerical choice, 0.045 to 0.055) barely enters it: its total index is about 0."""
    code, out, err = cli("risk", "--mutant", "weak-avoidance", "--estimator", "crude",
                         "--budget", 10, "--workers", 1, "--sobol", 300,
                         "--sobol-param", "K_avoid=2:80", "--sobol-param", "dt=0.045:0.055",
                         "--json")  # fmt: skip
    assert code in (0, 1), err
    sobol = json.loads(out)["sobol"]
    assert list(sobol["inputs"]) == ["e", "psi", "h", "K_avoid", "dt"]
    assert sobol["parameters"] == {"K_avoid": [2.0, 80.0], "dt": [0.045, 0.055]}
    assert sobol["simulations"] == 300 * 7
    k_avoid, dt = sobol["inputs"]["K_avoid"], sobol["inputs"]["dt"]
    assert k_avoid["total"] > 0.1 and k_avoid["total_95"][0] > 0
    assert abs(dt["total"]) < 0.02 < k_avoid["total"] / 5


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["--sobol-param", "nope=1:2"], "--sobol-param 'nope=1': unknown parameter 'nope'"),
        (["--sobol-param", "K_avoid=9:2"], "--sobol-param K_avoid=9.0:2.0: needs LO < HI"),
        (["--sobol-param", "K_avoid=1"], "--sobol-param 'K_avoid=1': expected NAME=LO:HI"),
        (["--sobol-param", "r=-1:2"], "--sobol-param r:"),
        (["--sobol-param", "r=1:2", "--sobol-param", "r=1:3"], "--sobol-param r: given twice"),
        (["--compare", "nomodule:law"], "--compare 'nomodule:law': cannot import 'nomodule'"),
        (["--compare", "paperish"], "--compare 'paperish': expected 'package.module:name'"),
    ],
)
def test_bad_sobol_params_and_comparators_are_one_line(cli, argv, words):
    code, out, err = cli("risk", "--budget", 10, "--sobol", 10, *argv)
    assert code == 2 and out == "" and words in err and err.count("\n") == 1, err


def test_sobol_params_need_sobol(cli):
    code, _, err = cli("risk", "--budget", 10, "--sobol-param", "K_avoid=2:80")
    assert code == 2 and "--sobol-param 'K_avoid=2:80': needs --sobol N" in err


def test_a_users_controller_is_compared_on_the_same_encounters(cli):
    """The batched example reimplements the paper's law: on common random numbers it fails
    on exactly the draws the paper's law fails on (ratio 1); on other draws it would not."""
    user = "examples.batched_paper_law:controller"
    code, out, err = cli("risk", "--estimator", "crude", "--event", "closest-gap<6.6",
                         "--budget", 500, "--workers", 1, "--compare", user,
                         "--compare", "none", "--json")  # fmt: skip
    assert code == 1, err
    data = json.loads(out)
    mine, theirs = data["estimate"], data["risk_ratio"][user]["reference"]
    assert mine["failures"] > 0 and theirs["failures"] == mine["failures"]
    assert theirs["design_z"] == pytest.approx(mine["design_z"])
    assert data["risk_ratio"][user]["ratio"] == 1.0
    assert data["risk_ratio"]["none"]["ratio"] < 0.1  # a different controller, another ratio
    other = ("risk", "--estimator", "crude", "--event", "closest-gap<6.6", "--budget", 500,
             "--workers", 1, "--seed", 1, "--json")  # fmt: skip
    shifted = json.loads(cli(*other)[1])
    assert shifted["estimate"]["failures"] != theirs["failures"]  # other draws, other count


def test_sobol_on_dependent_inputs_is_refused_before_the_long_work(cli, tmp_path):
    spec = tmp_path / "model.json"
    spec.write_text(json.dumps({"copula": {"normal": [[1, 0.5, 0], [0.5, 1, 0], [0, 0, 1]]}}))
    start = time.monotonic()
    code, out, err = cli("risk", "--model", spec, "--estimator", "crude", "--budget", 10**6,
                         "--sobol", 10, "--workers", 1, "--out", tmp_path / "out")  # fmt: skip
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "--sobol: model" in err and "independent inputs" in err
    assert time.monotonic() - start < 10 and not (tmp_path / "out" / "checkpoint.json").exists()
