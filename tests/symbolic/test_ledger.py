"""Every obligation of the ledger, in general and with a broken hypothesis."""

from __future__ import annotations

import math

import pytest
from narrow import present

from fovca_verify import Params
from fovca_verify.symbolic import REQUIRED_IDS, Status, evaluate, ledger, obligation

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
    "P2-eq24-N": Status.PROVED,
    "P2-limit": Status.INFORMAL,
    "P2-turn-away": Status.INFORMAL,
    "E-eq3": Status.ERRATUM,
    "T-bearing": Status.PROVED,
    "T-wind": Status.CERTIFIED,
    "T-wind-tight": Status.CERTIFIED,
    "T-umax": Status.PROVED,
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
    assert bnb["complete"] and bnb["lower"] <= expected <= bnb["upper"] and bnb["boxes"] >= 1
    assert len(details["grid"]) >= 20


def test_p1n_pair_infimum_is_at_v_minus(default_ledger):
    """Among N >= 3 a sensed third aircraft slows a blind pair to v_minus (eq. 11)."""
    details = default_ledger["P1-N"].details
    expected = 2 * Params().v_minus * details["exact_infimum_per_speed"]
    assert details["pair_range_rate_infimum"] == pytest.approx(expected, rel=1e-12)
    assert details["pair_range_rate_infimum"] == pytest.approx(0.0791, abs=1e-4)
    assert default_ledger["P1"].details["pair_range_rate_infimum"] == pytest.approx(
        0.0988, abs=1e-4
    )


def test_wind_component_bound_is_exact_and_beyond_t_wind(default_ledger):
    """T-wind-tight: b* = v_plus sqrt(sin^2 a - sigma^2) / sqrt 2 at Sec. VI, above T-wind's
    per-component value; certified just below, a witness violating just above."""
    details = default_ledger["T-wind-tight"].details
    a, sigma = math.radians(20), math.sin(math.radians(15))
    star = 0.5 * math.sqrt(math.sin(a) ** 2 - sigma**2) / math.sqrt(2)
    assert details["wind_component_bound"] == pytest.approx(star, rel=1e-12)
    assert details["t_wind_per_component"] < details["certified_at"] < star < details["witness_at"]
    assert details["witness_margin"] < -1e-9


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

    rho_star = present(rho_boundary(Params().alpha_s))[0]
    inside = evaluate(obligation("P1"), Params(rho=rho_star + offset))
    outside = evaluate(obligation("P1"), Params(rho=rho_star - offset))
    assert inside.status is Status.CERTIFIED
    assert outside.status is Status.REFUTED
    assert outside.details["witness"]["range_rate"] < 0


def test_p1_other_rho_window():
    """Below the second boundary a - pi + asin(tan a) the sine is small again: P1 holds."""
    from fovca_verify.symbolic.prop1 import rho_boundary

    high = present(rho_boundary(Params().alpha_s))[1]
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


# -- sub-obligations, rests_on, and the output of fovca prove ----------------------------------


def test_prop2_informal_steps_are_visible(default_ledger):
    informal = [f"{e.id}/{s.name}" for e in default_ledger.values() if e.id.startswith("P2")
                for s in e.steps if s.status is Status.INFORMAL]  # fmt: skip
    assert {"P2-integral/weight-throughout", "P2-limit/substitution",
            "P2-turn-away/half-turn"} <= set(informal)  # fmt: skip
    assert default_ledger["P2-turn-away"].rests_on["P2-integral"] == "informal"


def test_no_proved_statement_rests_on_less(default_ledger):
    for entry in default_ledger.values():
        if entry.status is Status.PROVED:
            assert all(s.status is Status.PROVED for s in entry.steps if s.rests), entry.id
            assert all(v == "proved" for v in entry.rests_on.values()), entry.id


def test_prove_json_carries_steps_and_rests_on(capsys):
    import json

    from fovca_verify.cli import main

    assert main(["prove", "--json"]) == 0
    rows = {r["id"]: r for r in json.loads(capsys.readouterr().out)}
    chain = rows["P1-chain"]
    assert chain["rests_on"] == {"L-lsat": "proved", "P1-angles/corrected": "proved"}
    assert {s["id"] for s in chain["steps"]} >= {"P1-chain/eq17", "P1-chain/saturation"}
    assert rows["P2-integral"]["status"] == "informal"
    assert rows["P2-integral"]["own_status"] == "proved"


def test_prove_table_shows_sub_obligations_and_counts(capsys):
    from fovca_verify.cli import main

    assert main(["prove"]) == 0
    out = capsys.readouterr().out
    assert any(line.split()[0] == "P2-limit/substitution" for line in out.splitlines() if line)
    summary = out.strip().splitlines()[-1]
    assert summary.startswith("summary: ") and "sub-obligations: " in summary
    assert "informal" in summary.split("sub-obligations: ")[1]


def test_prove_weak_gain_refutes_p2_gain(capsys):
    import json

    from fovca_verify.cli import main

    assert main(["prove", "--json", "--param", "k_yaw=1"]) == 1
    rows = {r["id"]: r for r in json.loads(capsys.readouterr().out)}
    assert rows["P2-gain"]["status"] == "refuted"
    assert rows["P2-integral"]["status"] == "hypothesis-violated"


def test_parameter_free_statement_rests_on_general_steps():
    """P1-alpha quantifies over alpha_s: at alpha_s = 1.5 it rests on the general steps."""
    entry = evaluate(obligation("P1-alpha"), Params(alpha_s=1.5))
    assert entry.status is Status.PROVED and entry.rests_on["P1-reduction/tight"] == "proved"
    assert evaluate(obligation("P1-reduction"), Params(alpha_s=1.5)).status is (
        Status.HYPOTHESIS_VIOLATED
    )
