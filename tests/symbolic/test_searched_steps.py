"""Prop. 2's informal steps about runs, searched as STL specs (issue 25, item 6).

The ledger reads recorded searches (``fovca_verify/symbolic/prop2/searched/``); a step is
always ``informal`` and says ``refuted by witness W`` only when W re-simulates to a negative
robustness, ``not refuted in N simulations (spec S)`` when the search found nothing, and
``not searched`` when the record is missing, stale or its witness does not re-check.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import pytest

from fovca_verify.campaigns.informal_steps import attack, record_all
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.model.params import Params
from fovca_verify.symbolic import Status
from fovca_verify.symbolic.prop2.searched import (
    RECORDS,
    STATEMENTS,
    SearchRecord,
    load_record,
    searched_step,
    statement,
)
from fovca_verify.symbolic.prop2.turn import check_integral
from fovca_verify.symbolic.prop2.turn_away import turn_away_instance
from fovca_verify.symbolic.prop2.vertical import check_limit

WEIGHT = statement("P2-integral/weight-throughout")


@pytest.fixture
def records(tmp_path: Path) -> Path:
    """A copy of the recorded searches, to break."""
    for path in RECORDS.glob("*.json"):
        shutil.copy(path, tmp_path / path.name)
    return tmp_path


def test_every_searched_step_is_in_the_ledger_and_stays_informal() -> None:
    steps = {
        "P2-integral/weight-throughout": check_integral().steps,
        "P2-limit/substitution": check_limit().steps,
    }
    for s in STATEMENTS:
        step = searched_step(s, load_record(s))
        assert step.status is Status.INFORMAL
        assert step.text.startswith(("informal; refuted by witness", "informal; not refuted in"))
        if s.step in steps:
            (listed,) = [x for x in steps[s.step] if x.name == step.name]
            assert listed.status is Status.INFORMAL and listed.text == step.text
        if "refuted by witness" in step.text:
            assert step.details["witness_margin"] < 0
            assert (RECORDS.parent.parent.parent.parent / step.details["witness"]).is_file()


def test_a_witness_that_no_longer_violates_is_not_believed(records: Path) -> None:
    record = load_record(WEIGHT, records)
    assert isinstance(record, SearchRecord) and record.witness is not None
    assert "refuted by witness" in searched_step(WEIGHT, record, records).text
    path = records / record.witness
    data = json.loads(path.read_text())
    data["scenario"]["q0"][1] = [150.0, 150.0, 0.0]  # j far away: the premise never holds
    path.write_text(json.dumps(data))
    step = searched_step(WEIGHT, record, records)
    assert step.status is Status.INFORMAL
    assert "refuted" not in step.text and "does not re-check" in step.text
    data["requirement"]["spec"] = "always(gap >= 0)"
    path.write_text(json.dumps(data))
    assert "records another spec" in searched_step(WEIGHT, record, records).text


@pytest.mark.parametrize(
    "change, words",
    [
        ({"budget": 10}, "the record's budget is not the statement's"),
        ({"spec": "always(gap >= 0)"}, "the record's spec is not the statement's"),
        ({"controller": {"law": {"kind": "baseline2d"}}}, "the record's controller"),
    ],
)
def test_a_record_of_another_search_is_not_taken(records: Path, change, words) -> None:
    path = records / f"{WEIGHT.stem}.json"
    path.write_text(json.dumps({**json.loads(path.read_text()), **change}))
    step = searched_step(WEIGHT, load_record(WEIGHT, records), records)
    assert step.text.startswith("informal; not searched") and words in step.text


def test_a_missing_or_broken_record_says_not_searched(records: Path) -> None:
    path = records / f"{WEIGHT.stem}.json"
    path.write_text("{not json")
    assert "unreadable" in searched_step(WEIGHT, load_record(WEIGHT, records), records).text
    path.unlink()
    assert "no record" in searched_step(WEIGHT, load_record(WEIGHT, records), records).text


def test_at_other_parameters_the_record_does_not_count() -> None:
    entry = turn_away_instance(Params(k_yaw=1.0), steps=50)
    (step,) = [s for s in entry.steps if s.name == "half-turn"]
    assert step.status is Status.INFORMAL and "the record's params" in step.text


def test_a_small_search_that_finds_nothing_says_not_refuted_in_n(tmp_path: Path) -> None:
    short = dataclasses.replace(WEIGHT, method="random", budget=5)
    record = attack(short, tmp_path)
    assert record.witness is None and record.simulations == 5
    step = searched_step(short, record, tmp_path)
    assert step.status is Status.INFORMAL
    assert step.text.startswith(f"informal; not refuted in 5 simulations (spec {WEIGHT.spec}")


@pytest.mark.slow
def test_a_planted_fault_refutes_the_vertical_step(tmp_path: Path) -> None:
    """Under ``weak-avoidance`` (K_avoid cut to 8%) eq. 25's vertical claim fails quickly;
    the ledger's step says ``refuted by witness`` for that law only."""
    mutant = MUTANTS["weak-avoidance"]
    s = dataclasses.replace(statement("P2-limit/substitution"), method="cem", budget=40)
    record = attack(s, tmp_path, mutant.law, mutant.params())
    assert record.witness is not None
    step = searched_step(s, record, tmp_path, mutant.law, mutant.params())
    assert step.status is Status.INFORMAL and step.text.startswith("informal; refuted by witness")
    assert "not searched" in searched_step(s, record, tmp_path).text  # not the paper's law


@pytest.mark.slow
def test_the_recorded_searches_are_reproduced(tmp_path: Path) -> None:
    """Re-runs every campaign (about a minute) and compares with the records the ledger
    reads: the result depends on the statement, its seed and budget only."""
    for fresh in record_all(tmp_path):
        stored = load_record(statement(fresh.step))
        assert isinstance(stored, SearchRecord)
        assert fresh.to_dict() == stored.to_dict()
        if fresh.witness is not None:
            a, b = (json.loads((d / fresh.witness).read_text()) for d in (tmp_path, RECORDS))
            assert a["scenario"] == b["scenario"] and a["margin"] == b["margin"]
