"""Every obligation of the ledger, in general and with a broken hypothesis."""

from __future__ import annotations

import math

import pytest

from fovca_verify import Params
from fovca_verify.symbolic import REQUIRED_IDS, Status, ledger, obligation
from fovca_verify.symbolic.obligation import evaluate

EXPECTED_DEFAULT = {
    "L-beta": Status.PROVED,
    "L-cone": Status.PROVED,
    "L-lsat": Status.PROVED,
    "P1-chain": Status.PROVED,
    "P1-angles": Status.ERRATUM,
    "P1-reduction": Status.PROVED,
    "P1": Status.CERTIFIED,
    "P1-boundary": Status.PROVED,
    "P1-alpha": Status.PROVED,
    "P2-eq20": Status.PROVED,
    "P2-eq21": Status.ERRATUM,
    "P2-integral": Status.INFORMAL,
    "P2-gain": Status.PROVED,
    "P2-eq24": Status.PROVED,
    "P2-limit": Status.INFORMAL,
    "P2-turn-away": Status.INFORMAL,
    "E-eq3": Status.ERRATUM,
}


@pytest.fixture(scope="module")
def default_ledger():
    return {e.id: e for e in ledger()}


def test_required_ids_present(default_ledger):
    assert set(REQUIRED_IDS) <= set(default_ledger)


@pytest.mark.parametrize("identifier", sorted(EXPECTED_DEFAULT))
def test_default_status(default_ledger, identifier):
    entry = default_ledger[identifier]
    assert entry.status is EXPECTED_DEFAULT[identifier], entry.evidence
    assert entry.evidence and "\n" not in entry.evidence
    assert entry.statement


def test_p1_margin_matches_closed_form(default_ledger):
    details = default_ledger["P1"].details
    a, rho = math.radians(20), math.radians(5)
    expected = math.sin(a) - math.sin(a - rho) * math.cos(a)
    assert details["exact_infimum_per_speed"] == pytest.approx(expected, rel=1e-12)
    assert details["exact_infimum_per_speed"] == pytest.approx(0.0988, abs=1e-4)
    bnb = details["bnb"]
    assert bnb["complete"] and bnb["lower"] <= expected <= bnb["upper"] and bnb["boxes"] > 1
    assert len(details["grid"]) >= 20


def test_p1_boundary_value(default_ledger):
    rho_star = default_ledger["P1-boundary"].details["rho_star"]
    a = math.radians(20)
    assert rho_star == pytest.approx(a - math.asin(math.tan(a)), abs=1e-15)
    assert math.degrees(rho_star) == pytest.approx(-1.3442, abs=1e-3)
    assert default_ledger["P1-boundary"].details["bisection"] == pytest.approx(rho_star, abs=1e-12)


def test_gain_footnote(default_ledger):
    details = default_ledger["P2-gain"].details
    assert details["k_min"] == 2 and details["footnote_confirmed"]


def test_integral_is_exactly_pi(default_ledger):
    assert default_ledger["P2-integral"].details["value"] == "pi"


def test_turn_away_evidence_is_numeric(default_ledger):
    details = default_ledger["P2-turn-away"].details
    assert details["runs"] >= 100 and details["collisions"] == 0 and details["min_gap"] > 0


def test_eq3_printed_reading_witness(default_ledger):
    witness = default_ledger["E-eq3"].details["printed_witness"]
    assert witness["both_blind"] and witness["range_rate"] < 0


# -- breaking hypotheses ------------------------------------------------------------------


def test_p1_refuted_when_fov_below_hemisphere():
    entry = evaluate(obligation("P1"), Params(alpha_s=1.5))
    assert entry.status is Status.REFUTED
    witness = entry.details["witness"]
    assert witness["both_blind"] and witness["range_rate"] < 0


def test_lsat_hypothesis_violated_and_check_fails():
    entry = evaluate(obligation("L-lsat"), Params(rho=-0.01))
    assert entry.status is Status.HYPOTHESIS_VIOLATED
    assert "margin-angle-positive" in entry.violated
    assert entry.details["at_values"]["status"] == "refuted"
    assert entry.details["at_values"]["upper_holds"] is False


def test_integral_hypothesis_violated_with_weak_gain():
    entry = evaluate(obligation("P2-integral"), Params(k_yaw=1.0))
    assert entry.status is Status.HYPOTHESIS_VIOLATED
    assert entry.details["at_values"]["turn_bound"] == pytest.approx(math.pi / 2)


def test_eq24_hypothesis_violated_without_vertical_gain():
    entry = evaluate(obligation("P2-eq24"), Params(K_z=0.0))
    assert entry.status is Status.HYPOTHESIS_VIOLATED


def test_hypotheses_hold_keeps_general_status():
    entry = evaluate(obligation("L-lsat"), Params(rho=0.1))
    assert entry.status is Status.PROVED and not entry.violated


@pytest.mark.parametrize("offset", [1e-3, 1e-6, 1e-9])
def test_p1_certified_inside_refuted_outside_boundary(offset):
    from fovca_verify.symbolic.prop1 import rho_boundary

    rho_star = rho_boundary(Params().alpha_s)[0]
    inside = evaluate(obligation("P1"), Params(rho=rho_star + offset))
    outside = evaluate(obligation("P1"), Params(rho=rho_star - offset))
    assert inside.status is Status.CERTIFIED
    assert outside.status is Status.REFUTED
    assert outside.details["witness"]["range_rate"] < 0


def test_p1_other_rho_window():
    """Below the second boundary a - pi + asin(tan a) the sine is small again: P1 holds."""
    from fovca_verify.symbolic.prop1 import rho_boundary

    high = rho_boundary(Params().alpha_s)[1]
    assert evaluate(obligation("P1"), Params(rho=high - 1e-3)).status is Status.CERTIFIED
    assert evaluate(obligation("P1"), Params(rho=high + 1e-3)).status is Status.REFUTED


def test_p1_holds_for_every_rho_beyond_135_degrees():
    for rho in (-2.5, -1.0, -0.3, 0.0, 0.5):
        p = Params(alpha_s=math.radians(140), rho=rho)
        assert evaluate(obligation("P1"), p).status is Status.CERTIFIED


def test_p1_without_vertical_gain_has_horizontal_margin():
    entry = evaluate(obligation("P1"), Params(K_z=0.0, rho=-0.5))
    assert entry.status is Status.CERTIFIED
    assert entry.details["exact_infimum_per_speed"] == pytest.approx(math.sin(math.radians(20)))


def test_eq3_printed_reading_with_faithful_failing():
    entry = evaluate(obligation("E-eq3"), Params(alpha_s=1.5))
    assert entry.status is Status.HYPOTHESIS_VIOLATED


def test_unknown_obligation():
    with pytest.raises(KeyError, match="known"):
        obligation("P9")
