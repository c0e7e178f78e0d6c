"""``fovca fuzz --spec`` triages its findings; ``fovca replay --against`` judges a fix by the
file's own requirement (a spec, or a Python one imported with ``--allow-requirement``)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fovca_verify.findings.counterexample import Counterexample
from fovca_verify.model.loading import Consent, controller_from_spec
from fovca_verify.model.scenarios import Scenario
from fovca_verify.requirements.property import RequirementProperty
from fovca_verify.requirements.python import load_requirement
from fovca_verify.requirements.stl import parse_spec

ROOT = Path(__file__).parent.parent.parent
BUGGY = "examples.clipped_turn_law:buggy"
CORRECT = "examples.clipped_turn_law:correct"
KEEPS_APART = "tests.requirements.user_requirements:keeps_apart"
HEAD_ON = Scenario(np.array([[-3.0, 0, 0], [3.0, 0, 0]]), np.array([0.0, math.pi]),
                   np.array([[100.0, 0, 0], [-100.0, 0, 0]]), 200)  # fmt: skip
"""Head-on from 6 m: the clipped turn rate (0.15 rad/s) comes within 1.25 m, the fix does not."""


@pytest.fixture
def at_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def _finding(tmp_path: Path, prop: RequirementProperty) -> Path:
    """The head-on encounter under the buggy law, written as a finding of ``prop``."""
    buggy = controller_from_spec({"import": BUGGY}, Consent(controller=BUGGY))
    margin = prop.scenario_margin(HEAD_ON, buggy)
    assert margin.violated
    cx = Counterexample(property_name=prop.name, margin=margin.value, scenario=HEAD_ON,
                        controller={"import": BUGGY}, requirement=prop.record(),
                        search={"steps": HEAD_ON.steps})  # fmt: skip
    return cx.save(tmp_path / f"cx-{prop.name}.json", plot=False)


def test_replay_against_a_fix_with_a_python_requirement(cli, tmp_path, at_root):
    path = _finding(tmp_path, RequirementProperty(python=load_requirement(KEEPS_APART)))
    code, out, err = cli("replay", path, "--against", CORRECT, "--allow-requirement",
                         KEEPS_APART, "--json")  # fmt: skip
    data = json.loads(out)
    assert code == 0 and data["outcome"] == "fixed" and data["margin"] > 0, err
    assert data["property"] == "requirement" and data["stored_margin"] < 0
    code, out, _ = cli("replay", path, "--against", BUGGY, "--allow-requirement", KEEPS_APART)
    assert code == 1 and "outcome    still violating" in out and "identical" in out
    code, _, err = cli("replay", path, "--against", CORRECT)  # the requirement not allowed
    assert code == 2 and "nothing imported" in err and f"--allow-requirement {KEEPS_APART}" in err


def test_replay_against_a_fix_with_a_spec(cli, tmp_path, at_root):
    path = _finding(tmp_path, RequirementProperty(spec=parse_spec("always(gap >= 1.25)")))
    code, out, _ = cli("replay", path, "--against", CORRECT, "--json")
    assert code == 0 and json.loads(out)["outcome"] == "fixed"
    code, out, _ = cli("replay", path, "--against", BUGGY)
    assert code == 1 and "still violating" in out


@pytest.mark.slow  # about a minute: the continuous tier of the paper's law stalls (20,000 calls)
def test_fuzz_spec_triages_on_the_papers_law(cli, tmp_path):
    out = tmp_path / "spec"
    code, text, err = cli("fuzz", "--spec", "always(gap >= 1.25)", "--steps", "200", "--param",
                          "k_yaw=0.1", "--min-gap", "2", "--max-gap", "6", "--budget", "100",
                          "--max-reports", "1", "--out", out)  # fmt: skip
    assert code == 1, err
    summary = json.loads((out / "summary.json").read_text())
    (finding,) = summary["findings"]
    assert finding["real"] is True and "sampled_data" in finding["real_in"]
    md = (out / "summary.md").read_text()
    assert "triage: real: violated in sampled data" in md and "of the whole run (spec" in md
    cx = json.loads((out / finding["file"]).read_text())
    tiers = cx["triage"]["tiers"]
    assert tiers["sampled_data"]["status"] == "violated" and tiers["sampled_data"]["margin"] < 0
    assert "spec read on its samples every dt/64" in tiers["sampled_data"]["method"]
    code, text, _ = cli("replay", out / finding["file"])
    assert code == 1 and "identical" in text
