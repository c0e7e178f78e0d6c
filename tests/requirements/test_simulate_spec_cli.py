"""``fovca simulate --spec/--signals`` (issue 25): rtamt on the written CSV agrees."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from fovca_verify.requirements.stl import rtamt_spec

NESTED = (
    "always((gap >= 0.5) and (blind >= 0.5 implies eventually[0:2] (blind < 0.5))) and "
    "eventually[0:30](historically[0:1.5](u <= 0.2) until[0:4] (range_rate >= 0.5))"
)


@pytest.mark.parametrize("text", [NESTED, "always(gap >= 8)", "always[10:50](z_dev <= 0.1)"])
def test_robustness_equals_rtamt_on_the_written_signals(cli, tmp_path, text: str) -> None:
    path = tmp_path / "s.csv"
    code, out, _ = cli("simulate", "--example", "head-on", "--spec", text, "--signals", path,
                       "--json")  # fmt: skip
    report = json.loads(out)["spec"]
    assert code == (1 if report["violated"] else 0)
    with open(path) as f:
        rows = list(csv.reader(f))
    header, table = rows[0], np.array(rows[1:], dtype=np.float64)
    assert header[0] == "time"
    data = {name: list(map(float, table[:, k])) for k, name in enumerate(header)}
    rtamt = rtamt_spec(text, 0.05).evaluate(data)[0][1]
    assert abs(report["robustness"] - rtamt) <= 1e-9


def test_always_gap_on_head_on_is_its_sampled_minimum(cli) -> None:
    code, out, _ = cli("simulate", "--example", "head-on", "--spec", "always(gap >= 8)", "--json")
    report = json.loads(out)
    assert report["spec"]["violated"] and code == 1
    assert report["spec"]["robustness"] == pytest.approx(report["min_gap"] - 8, abs=1e-3)


@pytest.mark.parametrize(
    "text, problem",
    [("always(gap >= ", "does not parse"), ("always(nope >= 1)", "unknown signal 'nope'"),
     ("always[0:0.03](gap >= 1)", "whole multiple"), ("always(u_5 <= 1)", "u_5")],
)  # fmt: skip
def test_bad_spec_exit_2_nothing_written(cli, tmp_path, text: str, problem: str) -> None:
    path = tmp_path / "s.csv"
    code, out, err = cli("simulate", "--example", "head-on", "--spec", text, "--signals", path)
    assert code == 2 and problem in err and len(err.strip().splitlines()) == 1
    assert not path.exists() and out == ""
