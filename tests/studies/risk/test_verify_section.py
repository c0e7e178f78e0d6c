"""The risk section of ``fovca verify``: the bound and the ratios, or why it was skipped."""

from __future__ import annotations

import sys

from fovca_verify.findings.verify_report import _risk_html, _risk_lines
from fovca_verify.model.params import Params
from fovca_verify.studies.risk.verify import risk_section


def test_the_section_gives_the_bound_and_both_ratios(tmp_path):
    section = risk_section(Params(), seed=0, budget=150, out=tmp_path)
    assert section["estimate"]["failures"] == 0 and section["estimate"]["upper_bound"] == 0.02
    assert set(section["risk_ratio"]) == {"baseline2d", "none"}
    assert section["risk_ratio"]["none"]["reference"]["failures"] > 0  # no avoidance collides
    lines = "\n".join(_risk_lines({"figures": {"risk": section}}))
    assert "no failure in 150 simulations: P <= 0.02" in lines
    assert "risk ratio against `none`: <= " in lines
    assert (tmp_path / "risk" / "risk.json").exists()
    assert "<li>" in _risk_html({"figures": {"risk": section}}, tmp_path)


def test_without_openturns_the_section_says_it_was_skipped(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "openturns", None)
    section = risk_section(Params(), seed=0, budget=10, out=tmp_path)
    assert "fovca-verify[risk]" in section["skipped"]
    assert "Skipped: openturns is not installed" in "\n".join(
        _risk_lines({"figures": {"risk": section}})
    )
