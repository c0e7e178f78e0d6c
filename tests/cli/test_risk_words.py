"""``fovca risk`` in the one vocabulary: the pair space's ``--min-gap``, ``--max-gap`` and
``--steps`` as in fuzz, the closest-approach event ``closest-gap<X`` (``min-gap<X`` its old
spelling), and crude Monte Carlo without OpenTURNS (scipy's Clopper-Pearson interval)."""

from __future__ import annotations

import json
import sys

import pytest

CRUDE = ("risk", "--estimator", "crude", "--workers", 1, "--json")


def _json(out: str) -> dict:
    return json.loads(out)


@pytest.fixture
def no_openturns(monkeypatch):
    """``import openturns`` fails, as on a machine without the ``risk`` extra."""
    monkeypatch.setitem(sys.modules, "openturns", None)
    with pytest.raises(ImportError):
        import openturns  # noqa: F401


def test_the_pair_space_gaps_reach_the_encounters(cli):
    close = ("--space", "pair", "--event", "closest-gap<0.5", "--budget", 40)
    code, out, _ = cli(*CRUDE, *close, "--min-gap", 0.05, "--max-gap", 0.1, "--steps", 50)
    assert code == 1
    near = _json(out)
    assert near["estimate"]["failures"] == 40  # every encounter starts closer than 0.5
    assert near["model"]["space"]["steps"] == 50
    code, out, _ = cli(*CRUDE, *close, "--min-gap", 15, "--max-gap", 20, "--steps", 50)
    assert code == 0 and _json(out)["estimate"]["failures"] == 0


def test_a_gap_flag_on_a_space_without_gaps_is_one_line(cli):
    code, _, err = cli(*CRUDE, "--space", "fig5", "--min-gap", 3, "--budget", 10)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "--min-gap" in err and "'fig5' space has no such option" in err


def test_the_old_event_spelling_still_runs_and_says_so(cli):
    argv = (*CRUDE, "--mutant", "weak-avoidance", "--budget", 60)
    code_new, out_new, err_new = cli(*argv, "--event", "closest-gap<0.5")
    code_old, out_old, err_old = cli(*argv, "--event", "min-gap<0.5")
    assert code_new == code_old
    assert err_new == ""
    assert "fovca: --event min-gap<X is deprecated; use --event closest-gap<X" in err_old
    new, old = _json(out_new), _json(out_old)
    assert new["estimate"] == old["estimate"]
    assert old["event"] == "min-gap<0.5"  # recorded as typed: a study resumes


def test_help_names_the_closest_gap_event_not_the_old_one(cli):
    out = " ".join(cli("risk", "--help")[1].split())
    assert "closest-gap" in out and "min-gap<" not in out
    assert "--min-gap M" in out and "--max-gap M" in out and "--steps N" in out


def test_crude_runs_without_openturns(cli, no_openturns):
    code, out, err = cli(*CRUDE, "--budget", 300)
    assert code == 0, err
    estimate = _json(out)["estimate"]
    assert estimate["failures"] == 0 and estimate["upper_bound"] == pytest.approx(0.01)


def test_crude_without_openturns_matches_with_it(cli, monkeypatch):
    argv = (*CRUDE, "--mutant", "weak-avoidance", "--event", "closest-gap<0.5", "--budget", 200)
    code, out, _ = cli(*argv)
    with_ot = _json(out)
    monkeypatch.setitem(sys.modules, "openturns", None)
    code_without, out_without, err = cli(*argv)
    assert code_without == code, err
    without = _json(out_without)
    for key in ("failures", "probability", "interval", "simulations", "upper_bound"):
        assert without["estimate"][key] == with_ot["estimate"][key], key
    assert without["model"] == with_ot["model"]


@pytest.mark.parametrize("argv", [("--estimator", "subset"), ("--sobol", 10)])
def test_what_needs_openturns_says_so_in_one_line(cli, no_openturns, argv):
    code, _, err = cli("risk", "--budget", 10, "--workers", 1, *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "openturns is not installed" in err
