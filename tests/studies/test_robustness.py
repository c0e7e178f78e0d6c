"""``fovca reproduce robustness``: one verdict per knob and property, claiming its evidence."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest

from fovca_verify.model.params import Params
from fovca_verify.studies.robustness import study as robustness
from fovca_verify.studies.robustness.boundary import (
    BoundarySearch,
    run_boundary,
    strongest_tier,
    tier_words,
)
from fovca_verify.studies.robustness.study import (
    ROBUSTNESS,
    VERDICTS,
    RowJob,
    finding_text,
    run_row,
    start_set,
    vacuous_reason,
)
from fovca_verify.symbolic.obligation import Evidence, Status
from fovca_verify.symbolic.tolerances import wind_component_tolerance

ROWS = {r.stem: r for r in ROBUSTNESS}


def _job(stem: str, budget: int = 40, probes: int = 1, params: Params = Params()) -> RowJob:
    return RowJob(ROWS[stem], params, budget, probes, 0, 2, 1)


def test_blind_approach_is_vacuous_under_perception_and_turn_knobs() -> None:
    for knob in ("bearing", "u_max", "latency", "p_miss", "detection_range"):
        row, files = run_row(_job(f"{knob}-blind-approach"))
        assert row["verdict"] == "vacuous" and row["simulations"] == 0 and not files
        assert "Prop. 1's kinematic bound" in row["reason"] and "0.07905" in row["reason"]
    # the wind reaches the velocities: not vacuous
    assert vacuous_reason(ROWS["wind-blind-approach"], Params()) is None


def test_vacuity_drops_when_prop1_fails() -> None:
    """The evidence broken: below rho* the kinematic bound is negative, so nothing is vacuous."""
    assert vacuous_reason(ROWS["bearing-blind-approach"], Params(rho=-0.05)) is None


def test_turn_bound_under_u_max_is_start_set_below_the_space_value() -> None:
    p = Params()
    start = start_set(ROWS["u_max-turn-bound"], p)
    assert start is not None and start["smallest_gap"] == 2.0
    assert start["value"] == pytest.approx(2 * math.pi * p.v_max / 2.0, rel=1e-12)
    assert start["margin_below_at_t0"] < -1e-9
    # the evidence broken: a smallest gap beyond R_a is never at full weight, no start set
    assert start_set(ROWS["u_max-turn-bound"], p.replace(R_a=1.5, R_s=20.0)) is None
    assert start_set(ROWS["u_max-separation"], p) is None


def test_sensed_blind_approach_is_searched_under_perception_and_fails_under_bearing() -> None:
    """Not vacuous under any perception knob (it reads what the law perceives); a 3 rad
    bearing error breaks it, with a witness, beside T-bearing."""
    for knob in ("bearing", "latency", "p_miss", "detection_range"):
        assert vacuous_reason(ROWS[f"{knob}-sensed-blind-approach"], Params()) is None
    row, files = run_row(_job("bearing-sensed-blind-approach"))
    assert row["verdict"] == "boundary" and row["first_violation"] is not None
    assert files["witness"].margin < -1e-9 and row["tolerance"]["name"] == "T-bearing"
    assert row["last_clean"] == 0.0 and row["simulations"] > 0


def test_sensed_blind_approach_under_detection_range_is_start_set_below_the_largest_gap(
    monkeypatch,
) -> None:
    p = Params()
    row = ROWS["detection_range-sensed-blind-approach"]
    start = start_set(row, p)
    assert start is not None and start["value"] == 20.0 and start["margin_below_at_t0"] < -0.9
    assert start_set(ROWS["detection_range-separation"], p) is None
    # the evidence broken: the start state no longer violates at t = 0, no start set
    monkeypatch.setattr(robustness, "_at_start", lambda *args: (0.5, 0.0))
    assert start_set(row, p) is None


def test_wind_blind_approach_is_tight_and_claims_nothing_clean_beyond_it() -> None:
    row, files = run_row(_job("wind-blind-approach"))
    star = wind_component_tolerance(Params())
    assert row["verdict"] == "tight" and row["derived"]["value"] == star
    assert row["last_clean"] < star < row["first_violation"] < 0.2625 / 2
    assert set(files) >= {"derived-witness"} and files["derived-witness"].margin < -1e-9
    assert row["tier"] is not None


def test_wind_row_drops_to_its_search_without_the_certificate(monkeypatch) -> None:
    """The evidence broken: with no certified T-wind-tight the row is what the search found."""
    monkeypatch.setattr(robustness, "wind_component_instance",
                        lambda params: Evidence(Status.INCONCLUSIVE, "broken", {}))  # fmt: skip
    row, files = run_row(_job("wind-blind-approach"))
    assert row["verdict"] in ("boundary", "no violation found") and "derived-witness" not in files


@pytest.mark.slow
def test_boundary_search_is_deterministic_and_warm_starts() -> None:
    search = BoundarySearch("u_max-separation", "u_max", "separation", 0.2, 5.0, "down",
                            budget=200, probes=1)  # fmt: skip
    a, b = run_boundary(search), run_boundary(search)
    assert [p.to_dict() for p in a.probes] == [p.to_dict() for p in b.probes]
    assert a.probes[0].value == 0.2 and a.probes[0].violated and a.probes[1].value == 5.0
    assert a.first_violation is not None and a.witness is not None
    # another seed, another search (the seed is used)
    c = run_boundary(replace(search, seed=1))
    assert [p.margin for p in c.probes] != [p.margin for p in a.probes]


def test_a_witness_is_reevaluated_before_a_search() -> None:
    """The harshest probe's violating points are tried first at the next value."""
    search = BoundarySearch("wind-blind-approach", "wind", "blind-approach", 0.0, 0.3, budget=200,
                            probes=1)  # fmt: skip
    result = run_boundary(search)
    assert result.probes[0].violated  # 0.3 per component breaks Prop. 1 within 200
    # the ideal end was searched whole after the witnesses were re-evaluated there
    assert result.probes[1].simulations > search.budget


def test_the_tier_is_the_strongest_triaged() -> None:
    assert tier_words(["as_simulated", "sampled_data"]) == "real: sampled data"
    assert tier_words(["sampled_data", "continuous"]) == "real: sampled data and continuous"
    assert tier_words([]) == "as simulated only"
    assert strongest_tier(["as simulated only", "real: sampled data"]) == "real: sampled data"
    assert strongest_tier([]) is None


def test_words_never_overclaim() -> None:
    for stem in ("bearing-blind-approach", "u_max-blind-approach"):
        row, _ = run_row(_job(stem))
        text = finding_text(row)
        assert not any(w in text for w in ("safe", "harmless", "broke nothing"))


def test_reproduce_robustness_schema_replay_and_resume(cli, tmp_path) -> None:
    argv = ["reproduce", "robustness", "--knob", "wind", "--budget-per-probe", 40, "--probes", 1,
            "--triage", 1, "--out", tmp_path]  # fmt: skip
    code, out, err = cli(*argv)
    assert code == 0, (out, err)
    data = json.loads((tmp_path / "robustness.json").read_text())
    rows = {row["stem"]: row for row in data["rows"]}
    assert set(rows) == {"wind-blind-approach", "wind-separation"}
    for row in rows.values():
        assert row["verdict"] in VERDICTS
        for key in (
            "knob",
            "property",
            "last_clean",
            "first_violation",
            "simulations",
            "tier",
            "witness",
        ):
            assert key in row
    tight = rows["wind-blind-approach"]
    assert tight["verdict"] == "tight"
    code, out, err = cli("replay", tight["derived-witness"]["file"])
    assert "still violating" in out and "identical" in out, (out, err)
    assert "| wind | blind-approach | tight |" in (tmp_path / "robustness.md").read_text()
    code, out, err = cli(*argv[:-2], "--resume", tmp_path)
    assert code == 0, (out, err)
    again = json.loads((tmp_path / "robustness.json").read_text())
    assert [r["found"] for r in again["rows"]] == [r["found"] for r in data["rows"]]


def test_bad_knob_is_one_line_exit_2(cli, tmp_path) -> None:
    code, _, err = cli("reproduce", "robustness", "--knob", "gust", "--out", tmp_path)
    assert code == 2 and "gust" in err
