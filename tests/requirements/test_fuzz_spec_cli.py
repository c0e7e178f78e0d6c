"""``fovca fuzz --spec/--spec-file/--requirement`` and the replay of what they find (issue 25)."""

from __future__ import annotations

import json

import pytest

MODULE = "tests.requirements.user_requirements"


@pytest.fixture(scope="module")
def found(tmp_path_factory):
    """One --spec campaign and one --requirement campaign with the same margin and seed
    (not triaged: tests/cli/test_requirement_triage_cli.py triages)."""
    from fovca_verify.cli import main

    out = tmp_path_factory.mktemp("fuzz")
    codes = {
        "spec": main(["fuzz", "--spec", "always(gap >= 1.25)", "--budget", "1000",
                      "--no-triage", "--out", str(out / "spec"), "--json"]),
        "python": main(["fuzz", "--requirement", f"{MODULE}:keeps_apart_batch", "--budget",
                        "1000", "--no-triage", "--out", str(out / "python"), "--json"]),
    }  # fmt: skip
    return out, codes


def test_a_spec_finds_what_the_same_python_requirement_finds(found) -> None:
    out, codes = found
    assert codes == {"spec": 1, "python": 1}
    spec = json.loads((out / "spec" / "summary.json").read_text())
    python = json.loads((out / "python" / "summary.json").read_text())
    assert spec["property"] == "spec" and python["property"] == "requirement"
    assert spec["first_counterexample_at"] == python["first_counterexample_at"] is not None
    assert spec["best_margin"] == python["best_margin"] < 0
    cx = json.loads((out / "spec" / spec["counterexamples"][0]).read_text())
    assert cx["requirement"]["spec"] == "always(gap >= 1.25)"
    assert len(cx["requirement"]["sha256"]) == 64 and cx["margin"] < 0


def test_replay_re_evaluates_the_spec(found, cli, tmp_path) -> None:
    out, _ = found
    spec = json.loads((out / "spec" / "summary.json").read_text())
    path = out / "spec" / spec["counterexamples"][0]
    code, text, _ = cli("replay", path)
    assert code == 1 and "identical" in text and "still violating" in text
    tampered = json.loads(path.read_text())
    tampered["requirement"]["spec"] = "always(gap >= 1.5)"  # the text no longer its hash
    (tmp_path / "cx.json").write_text(json.dumps(tampered))
    code, _, err = cli("replay", tmp_path / "cx.json")
    assert code == 2 and "sha256" in err


def test_a_python_requirement_replays_only_with_consent(found, cli) -> None:
    out, _ = found
    python = json.loads((out / "python" / "summary.json").read_text())
    path = out / "python" / python["counterexamples"][0]
    code, _, err = cli("replay", path)
    assert code == 2 and "nothing imported" in err
    code, text, _ = cli("replay", path, "--allow-requirement", f"{MODULE}:keeps_apart_batch")
    assert code == 1 and "identical" in text


@pytest.mark.parametrize(
    "flags, problem",
    [
        (["--spec", "always(gap >= "], "does not parse"),
        (["--spec", "always(gapp >= 1)"], "unknown signal 'gapp'"),
        (["--requirement", f"{MODULE}:raises"], "raised ZeroDivisionError"),
        (["--requirement", f"{MODULE}:says_yes"], "not a number"),
        (["--requirement", f"{MODULE}:unmarked"], "not marked"),
        (["--spec-file", "/nonexistent/spec.stl"], "cannot be read"),
    ],
)
def test_bad_requirements_exit_2_nothing_written(cli, tmp_path, flags, problem) -> None:
    out = tmp_path / "out"
    code, _, err = cli("fuzz", *flags, "--budget", "10", "--out", out)
    assert code == 2 and problem in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_spec_file(cli, tmp_path) -> None:
    spec = tmp_path / "keep.stl"
    spec.write_text("always(gap >= 0.5)\n")
    code, out, _ = cli("fuzz", "--spec-file", spec, "--budget", "64", "--out", tmp_path / "o",
                       "--json")  # fmt: skip
    assert code == 0 and json.loads(out)["property"] == "spec"
