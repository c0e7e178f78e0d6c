"""``fovca envelope``, ``fovca risk`` and ``fovca reproduce robustness`` judged by a user's
requirement (issue 25): a strict spec flips the verdict a loose one gives, the files record
the spec's text and sha256, and a faulty requirement is one line, exit 2, nothing written."""

from __future__ import annotations

import hashlib
import json

import pytest

from fovca_verify.requirements.property import RequirementProperty
from fovca_verify.requirements.stl import parse_spec
from fovca_verify.studies.robustness.study import KnobRow, reproduce_robustness

LOOSE, STRICT = "always(gap >= 0.5)", "always(gap >= 20)"
"""The pair and fig5 spaces start at a gap of 2 or more and keep at least 1.5 on the paper's
law; no encounter keeps 20 throughout."""
MODULE = "tests.requirements.user_requirements"
ENVELOPE = ["envelope", "--x", "k_yaw=0.5:2", "--grid", "2", "--budget-per-cell", "16",
            "--steps", "200", "--workers", "1", "--json"]  # fmt: skip
RISK = ["risk", "--estimator", "crude", "--budget", "64", "--workers", "1", "--json"]


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


@pytest.mark.parametrize(("spec", "code", "violated"), [(LOOSE, 0, 0), (STRICT, 1, 2)])
def test_envelope_cells_are_judged_by_the_spec(cli, tmp_path, spec, code, violated) -> None:
    got, out, _ = cli(*ENVELOPE, "--spec", spec, "--out", tmp_path)
    data = json.loads(out)
    assert got == code and data["cells_violated"] == violated and data["property"] == "spec"
    stored = json.loads((tmp_path / "envelope.json").read_text())
    assert stored["requirement"] == {"spec": spec, "sha256": _sha(spec)}
    assert (data["worst_margin"] < 0) == bool(violated)
    report = (tmp_path / "envelope.md").read_text()
    assert f"spec `{spec}` (sha256 `{_sha(spec)}`)" in report
    journal = json.loads((tmp_path / "envelope.cells.json").read_text())
    assert journal["config"]["requirement"]["sha256"] == _sha(spec)


def test_envelope_takes_a_python_requirement(cli, tmp_path) -> None:
    """gap - 1.25 in Python: the same cells as the spec ``always(gap >= 1.25)``."""
    code, out, _ = cli(*ENVELOPE, "--requirement", f"{MODULE}:keeps_apart_batch",
                       "--out", tmp_path / "py")  # fmt: skip
    _, same, _ = cli(*ENVELOPE, "--spec", "always(gap >= 1.25)", "--out", tmp_path / "stl")
    python, spec = json.loads(out), json.loads(same)
    assert python["requirement"] == {"import": f"{MODULE}:keeps_apart_batch"}
    assert python["property"] == "requirement" and python["margins"] == spec["margins"]
    assert code == (1 if python["cells_violated"] else 0)


@pytest.mark.parametrize(("spec", "code"), [(LOOSE, 0), (STRICT, 1)])
def test_risk_estimates_the_probability_the_spec_is_violated(cli, spec, code) -> None:
    got, out, _ = cli(*RISK, "--spec", spec)
    data = json.loads(out)
    assert got == code and data["event"] == "spec<0"
    assert data["requirement"] == {"spec": spec, "sha256": _sha(spec)}
    estimate = data["estimate"]
    if code:  # every encounter violates it
        assert estimate["probability"] == 1.0 and estimate["failures"] == 64
    else:  # none does: no estimate of zero, the 95% bound
        assert estimate["probability"] == 0.0 and estimate["upper_bound"] is not None


@pytest.mark.slow
def test_risk_files_record_the_spec_and_its_design_point_replays(cli, tmp_path) -> None:
    """risk.md names the spec and its hash; the design point (the reference engine: seconds)
    is a counterexample of the spec, the whole run, which replay re-evaluates."""
    assert cli(*RISK, "--spec", STRICT, "--out", tmp_path)[0] == 1
    report = (tmp_path / "risk.md").read_text()
    assert report.startswith("# Risk: P(spec violated)") and _sha(STRICT) in report
    design = json.loads((tmp_path / "design-point.json").read_text())
    assert design["property"] == "spec" and design["requirement"]["spec"] == STRICT
    assert design["margin"] < 0 and design["worst"]["time"] is None
    code, text, _ = cli("replay", tmp_path / "design-point.json")
    assert code == 1 and "identical" in text and "spec margin" in text


def test_risk_md_names_the_spec(cli, tmp_path) -> None:
    """The loose spec: no failure, so no design point to simulate; the report still says what
    was judged."""
    assert cli(*RISK, "--spec", LOOSE, "--out", tmp_path)[0] == 0
    report = (tmp_path / "risk.md").read_text()
    assert report.startswith("# Risk: P(spec violated)") and _sha(LOOSE) in report
    assert json.loads((tmp_path / "risk.json").read_text())["requirement"]["spec"] == LOOSE
    assert not (tmp_path / "design-point.json").exists()


def test_risk_refuses_an_event_beside_a_spec(cli, tmp_path) -> None:
    code, out, err = cli(*RISK, "--spec", LOOSE, "--event", "closest-gap<1",
                         "--out", tmp_path / "o")  # fmt: skip
    assert code == 2 and out == "" and "--event closest-gap<1 and --spec" in err
    assert err.count("\n") == 1 and not (tmp_path / "o").exists()


def _robustness_rows(kind: str) -> list[KnobRow]:
    """A row on a parameter (the kernel's speed; every world knob runs a requirement on the
    reference engine, seconds per simulation)."""
    return [KnobRow("k_yaw", kind, 0.5, 2.0, "down")]


@pytest.mark.parametrize(("spec", "verdict"), [(LOOSE, "no violation found"),
                                               (STRICT, "boundary")])  # fmt: skip
def test_a_boundary_search_on_the_spec(tmp_path, spec, verdict) -> None:
    own = RequirementProperty(spec=parse_spec(spec))
    result = reproduce_robustness(tmp_path, budget_per_probe=16, probes=1,
                                  rows=_robustness_rows("spec"), requirement=own)  # fmt: skip
    (row,) = result.rows
    assert row.verdict == verdict and row.property_name == "spec"
    assert row.tier is None and row.triaged == 0  # this study does not triage a requirement
    data = json.loads((tmp_path / "robustness.json").read_text())
    assert data["settings"]["requirement"] == {"spec": spec, "sha256": _sha(spec)}
    assert _sha(spec) in (tmp_path / "robustness.md").read_text()
    if verdict == "boundary":  # violated at both ends: the witness is the whole run
        assert row.first_violation == 2.0 and row.last_clean is None
        assert row.witness is not None
        witness = json.loads((tmp_path / "k_yaw-spec.witness.json").read_text())
        assert witness["requirement"]["spec"] == spec and witness["margin"] < 0
        assert witness["worst"]["time"] is None and witness["steps"] == 1000
    else:
        assert row.first_violation is None and row.last_clean == 0.5 and row.witness is None


def test_another_spec_does_not_resume_a_robustness_journal(tmp_path) -> None:
    first = RequirementProperty(spec=parse_spec(LOOSE))
    reproduce_robustness(tmp_path, budget_per_probe=16, probes=1,
                         rows=_robustness_rows("spec"), requirement=first)  # fmt: skip
    journal = json.loads((tmp_path / "robustness.rows.json").read_text())
    journal["complete"] = False  # as if interrupted
    (tmp_path / "robustness.rows.json").write_text(json.dumps(journal))
    other = RequirementProperty(spec=parse_spec(STRICT))
    with pytest.raises(Exception, match="other settings"):
        reproduce_robustness(tmp_path, budget_per_probe=16, probes=1, resume=True,
                             rows=_robustness_rows("spec"), requirement=other)  # fmt: skip


@pytest.mark.slow
def test_a_boundary_witness_replays_the_spec(cli, tmp_path) -> None:
    """The witness of a boundary search re-evaluates the spec it records (the reference
    engine: seconds)."""
    own = RequirementProperty(spec=parse_spec(STRICT))
    reproduce_robustness(tmp_path, budget_per_probe=16, probes=1,
                         rows=_robustness_rows("spec"), requirement=own)  # fmt: skip
    code, text, _ = cli("replay", tmp_path / "k_yaw-spec.witness.json")
    assert code == 1 and "identical" in text and "spec margin" in text


@pytest.mark.slow
def test_reproduce_robustness_takes_a_spec_on_a_world_knob(cli, tmp_path) -> None:
    """The command end to end on one world knob (the reference engine: about 3 to 5 s per
    simulation for a requirement, so a probe is one simulation)."""
    code, out, _ = cli("reproduce", "robustness", "--knob", "latency", "--spec", STRICT,
                       "--budget-per-probe", "1", "--probes", "1", "--workers", "1",
                       "--out", tmp_path, "--json")  # fmt: skip
    assert code == 0
    (row,) = json.loads(out)["rows"]
    assert row["property"] == "spec" and row["verdict"] == "boundary"
    assert row["stem"] == "latency-spec" and row["tolerance"] is None
    assert json.loads(out)["settings"]["requirement"]["spec"] == STRICT


COMMANDS = {
    "envelope": ENVELOPE,
    "risk": RISK,
    "reproduce robustness": ["reproduce", "robustness", "--knob", "latency",
                             "--budget-per-probe", "1", "--probes", "1", "--workers", "1"],
}  # fmt: skip
BAD = [
    (["--spec", "always(gap >= "], "does not parse"),
    (["--spec", "always(gapp >= 1)"], "unknown signal 'gapp'"),
    (["--spec", "always(gap_0_2 >= 0)"], "gap_0_2"),
    (["--spec-file", "/nonexistent/spec.stl"], "cannot be read"),
    (["--requirement", f"{MODULE}:raises"], "raised ZeroDivisionError"),
    (["--requirement", f"{MODULE}:says_yes"], "not a number"),
]


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize(("flags", "problem"), BAD)
def test_a_faulty_requirement_is_one_line_exit_2_nothing_written(
    cli, tmp_path, command, flags, problem
) -> None:
    out = tmp_path / "out"
    code, text, err = cli(*COMMANDS[command], *flags, "--out", out)
    assert code == 2 and text == "" and problem in err and err.count("\n") == 1, err
    assert not out.exists()


def test_every_cell_is_checked_before_the_map(cli, tmp_path) -> None:
    """A spec that fits some cells only: a fleet of 2 has no aircraft 2; a bound of 0.1 s is
    no whole number of samples of dt = 0.3."""
    code, _, err = cli("envelope", "--x", "fleet=2:3", "--grid", "2", "--spec",
                       "always(gap_0_2 >= 0)", "--out", tmp_path / "a")  # fmt: skip
    assert code == 2 and "gap_0_2" in err and not (tmp_path / "a").exists()
    code, _, err = cli("envelope", "--x", "dt=0.05:0.3", "--grid", "2", "--spec",
                       "always(eventually[0:0.1](gap >= 0))", "--out", tmp_path / "b")  # fmt: skip
    assert code == 2 and "dt = 0.3" in err and not (tmp_path / "b").exists()


def test_another_spec_does_not_resume_an_envelope(cli, tmp_path) -> None:
    assert cli(*ENVELOPE, "--spec", LOOSE, "--out", tmp_path)[0] == 0
    journal = tmp_path / "envelope.cells.json"
    data = json.loads(journal.read_text())
    data["complete"] = False  # as if interrupted
    journal.write_text(json.dumps(data))
    code, _, err = cli(*ENVELOPE, "--spec", STRICT, "--resume", tmp_path)
    assert code == 2 and err.count("\n") == 1 and "the map there has requirement=" in err, err
    assert json.loads(journal.read_text()) == data  # the journal kept as it was
