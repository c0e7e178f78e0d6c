"""``fovca reproduce robustness``: one sweep per world knob, the ledger's tolerances on them."""

from __future__ import annotations

import json
import math

import numpy as np

from fovca_verify.params import Params
from fovca_verify.studies.envelope import EnvelopeResult
from fovca_verify.studies.envelope_axes import parse_axis
from fovca_verify.studies.envelope_render import envelope_figure
from fovca_verify.studies.robustness import (
    ROBUSTNESS,
    T_UMAX,
    T_WIND,
    finding_text,
    knob_boundary,
    tier_words,
)
from fovca_verify.symbolic.tolerances import turn_rate_needed, wind_tolerance


def _sweep(text: str, margins: list[float]) -> EnvelopeResult:
    axis = parse_axis(text)
    xs = axis.values(len(margins))
    n = len(margins)
    return EnvelopeResult(axis, None, xs, np.array([math.nan]), np.array([margins]),
                          np.full((1, n), 10), np.zeros((1, n), dtype=np.int64), "pair",
                          "separation", "cem", 10, 0)  # fmt: skip


def test_boundary_is_read_from_the_ideal_end() -> None:
    up = knob_boundary(_sweep("p_miss=0:0.9", [1.0, 0.5, -0.1, 0.2]))
    assert (up["no_violation_up_to"], up["first_violation"]) == (0.3, 0.6)
    assert up["clean_simulations"] == 20 and up["tier"] == "simulated"
    down = knob_boundary(_sweep("u_max=1:4", [-1.0, -0.5, 0.1, 0.2]), "down")
    assert (down["no_violation_up_to"], down["first_violation"]) == (3.0, 2.0)
    # the evidence broken: a violation at the ideal end leaves nothing clean
    bad = knob_boundary(_sweep("p_miss=0:0.9", [-1.0, 0.5, 0.5, 0.5]))
    assert bad["no_violation_up_to"] is None and bad["first_violation"] == 0.0
    clean = knob_boundary(_sweep("p_miss=0:0.9", [1.0, 0.5, 0.5, 0.5]))
    assert clean["first_violation"] is None and clean["tier"] is None


def test_wording_claims_only_what_was_found() -> None:
    row = {"worse": "up", "no_violation_up_to": 0.3, "clean_simulations": 20,
           "first_violation": 0.6, "tier": "simulated"}  # fmt: skip
    assert (
        finding_text(row)
        == "no violation in 20 simulations up to 0.3; violation at 0.6 (simulated)"
    )
    row.update(first_violation=None, tier=None)
    assert finding_text(row) == "no violation in 20 simulations up to 0.3"


def test_the_tier_says_where_the_triage_found_it_real() -> None:
    assert tier_words(["as_simulated", "sampled_data"]) == "real: sampled data"
    assert tier_words(["continuous"]) == "real: continuous"
    assert tier_words(["sampled_data", "continuous"]) == "real: sampled data and continuous"
    assert tier_words(["as_simulated"]) == tier_words([]) == "as simulated only"


def test_tolerances_come_from_the_ledger() -> None:
    p = Params()
    assert T_UMAX.value(p) == turn_rate_needed(p)
    assert T_WIND.value(p) == wind_tolerance(p) / (2 * math.sqrt(2))
    assert T_UMAX.value(p.replace(R_a=8.0)) < T_UMAX.value(p)  # moves with the parameters
    knobs = {s.knob for s in ROBUSTNESS}
    assert {"bearing", "wind", "u_max", "latency", "p_miss", "detection_range"} <= knobs
    assert {s.property_name for s in ROBUSTNESS if s.knob == "u_max"} >= {"turn-bound"}


def test_the_tolerance_line_is_drawn_where_the_ledger_puts_it() -> None:
    spec = next(s for s in ROBUSTNESS if s.stem == "u_max-turn-bound").spec(Params())
    fig = envelope_figure(_sweep("u_max=0.2:5", [-1.0, 0.1, 0.2]), overlay=spec.overlay)
    lines = [ln for ln in fig.axes[0].lines if "T-umax" in str(ln.get_label())]
    assert len(lines) == 1 and lines[0].get_xdata()[0] == turn_rate_needed(Params())


def test_reproduce_robustness_small_and_resumes(cli, tmp_path) -> None:
    argv = ["reproduce", "robustness", "--knob", "u_max", "--grid", 3, "--budget-per-cell", 16,
            "--out", tmp_path]  # fmt: skip
    code, out, err = cli(*argv)
    assert code == 0, (out, err)
    data = json.loads((tmp_path / "robustness.json").read_text())
    rows = {row["stem"]: row for row in data["knobs"]}
    assert set(rows) == {"u_max-turn-bound", "u_max-separation", "u_max-blind-approach"}
    turn = rows["u_max-turn-bound"]
    # a saturated turn rate cannot turn 2 pi v_max / d at full weight: violated at 0.2, and
    # the cell's worst point, run again and triaged, is real in both tiers (u_max is continuous)
    assert turn["first_violation"] == 0.2 and turn["tier"] == "real: sampled data and continuous"
    assert turn["triage"]["rerun_matches_cell"] and len(turn["worst_point"]) > 0
    assert "(real: sampled data and continuous)" in turn["found"]
    assert turn["tolerance"]["name"] == "T-umax"
    assert turn["tolerance"]["value"] == turn_rate_needed(Params())
    for stem in rows:
        for ext in ("png", "csv", "md", "json", "cells.json"):
            assert (tmp_path / f"{stem}.{ext}").exists()
    assert "| u_max | turn-bound |" in (tmp_path / "robustness.md").read_text()
    assert "u_max" in out and "T-umax = 0.8113" in out
    code, out, err = cli(*argv[:-2], "--resume", tmp_path)
    assert code == 0, (out, err)
    again = json.loads((tmp_path / "robustness.json").read_text())
    assert [r["first_violation"] for r in again["knobs"]] == [
        r["first_violation"] for r in data["knobs"]
    ]


def test_bad_knob_is_one_line_exit_2(cli, tmp_path) -> None:
    code, _, err = cli("reproduce", "robustness", "--knob", "gust", "--out", tmp_path)
    assert code == 2 and "gust" in err
