"""The risk section of ``fovca verify``: the bound and the ratios, or why it was skipped."""

from __future__ import annotations

import sys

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


def test_without_openturns_the_section_says_it_was_skipped(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "openturns", None)
    section = risk_section(Params(), seed=0, budget=10, out=tmp_path)
    assert section.skipped is not None and "fovca-verify[risk]" in section.skipped
    assert section.to_dict() == {"skipped": section.skipped}
    assert "Skipped: openturns is not installed" in "\n".join(risk_lines(section))
