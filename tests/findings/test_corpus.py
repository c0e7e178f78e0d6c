"""The regression corpus: every kept counterexample still fails, with its stored margin, and
its stored triage is recomputed, not only read."""

from pathlib import Path

import pytest

from fovca_verify.findings.counterexample import Counterexample, replay
from fovca_verify.findings.triage import TIERS, is_real, triage
from fovca_verify.model.loading import controller_from_spec

CORPUS = sorted((Path(__file__).parents[2] / "fuzz" / "corpus").glob("*.json"))

EXPECTED_REAL = {
    "printed-eq3": True,  # eq. (3) as printed: a real fault of the law
    "no-saturation-blind": True,
    "yaw-gain-pi": True,
    "yaw-gain-tenth": False,  # gone in sampled data and in continuous time (a dt artefact)
    "coarse-dt": False,
    "paper-touching-start": False,  # the paper's law started inside one step of contact
}
"""What the recomputed triage must say of each file when the file stores no tiers."""


def test_corpus_is_there():
    assert len(CORPUS) >= 5
    assert {p.stem for p in CORPUS} <= set(EXPECTED_REAL)


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_corpus_replays_exactly(path):
    cx = Counterexample.load(path)
    margin = replay(cx)
    assert margin.violated
    assert margin.value == cx.margin  # bit for bit on the same version
    assert cx.triage and cx.triage["verdict"]


@pytest.mark.parametrize("path", CORPUS, ids=[p.stem for p in CORPUS])
def test_corpus_triage_is_recomputed(path):
    cx = Counterexample.load(path)
    result = triage(cx.scenario, controller_from_spec(cx.controller), cx.property_name)
    assert result.kind == cx.kind
    assert result.as_simulated.status == "violated"
    assert result.as_simulated.margin == cx.margin
    if is_real(cx.triage) is None:  # an older file: check the kind of result
        assert is_real(result) is EXPECTED_REAL[path.stem], result.verdict
        return
    assert cx.triage is not None  # is_real is None for a missing record too
    for name in TIERS:  # a file with tiers: what it stores is what the code says now
        stored, now = cx.triage["tiers"][name], result.to_dict()["tiers"][name]
        assert now["status"] == stored["status"], (name, now, stored)
        if stored["margin"] is None:
            assert now["margin"] is None, name
        else:
            # the refined tiers come from scipy's adaptive RK45 at rtol 1e-8: another scipy
            # (the lowest allowed, 1.11) steps differently, within the integrator's tolerance
            assert now["margin"] == pytest.approx(stored["margin"], rel=1e-6, abs=1e-10), name
    assert result.real_in == cx.triage["real_in"]
    assert result.verdict == cx.triage["verdict"]
