"""The risk section of ``fovca verify``: the bound and the ratios; it never skips (core dep)."""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import pytest

from fovca_verify.errors import InputError
from fovca_verify.model.params import Params
from fovca_verify.studies.risk.verify import RiskSection, risk_section
from fovca_verify.studies.verify_report import risk_html, risk_lines


def test_the_section_gives_the_bound_and_both_ratios(tmp_path):
    typed = risk_section(Params(), seed=0, budget=150, out=tmp_path)
    section = typed.to_dict()
    assert RiskSection.from_dict(section) == typed
    assert section["estimate"]["failures"] == 0 and section["estimate"]["upper_bound"] == 0.02
    assert set(section["risk_ratio"]) == {"baseline2d", "none"}
    assert section["risk_ratio"]["none"]["reference"]["failures"] > 0  # no avoidance collides
    lines = "\n".join(risk_lines(typed))
    assert "no failure in 150 simulations: P <= 0.02" in lines
    assert "risk ratio against `none`: <= " in lines
    assert (tmp_path / "risk" / "risk.json").exists()
    assert "<li>" in risk_html(typed, tmp_path)


def test_the_section_never_skips_without_openturns_it_fails_in_one_line(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "openturns", None)  # import openturns raises ImportError
    with pytest.raises(InputError, match=r"dependency of fovca-verify") as caught:
        risk_section(Params(), seed=0, budget=10, out=tmp_path)
    assert "openturns>=1.27" in str(caught.value) and "\n" not in str(caught.value)
    assert not (tmp_path / "risk").exists()


def test_openturns_is_a_core_dependency_so_a_plain_install_runs_the_section():
    pyproject = Path(__file__).resolve().parents[3] / "pyproject.toml"
    project = tomllib.loads(pyproject.read_text())["project"]
    assert "openturns>=1.27" in project["dependencies"]
    assert project["optional-dependencies"]["risk"] == []  # an alias kept for old commands
