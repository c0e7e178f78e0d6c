"""``fovca prove``: table, JSON, exit codes, --param."""

from __future__ import annotations

import json
import math

import pytest

from fovca_verify.cli import main
from fovca_verify.symbolic import REQUIRED_IDS
from fovca_verify.symbolic.prop1 import rho_boundary


def _json(capsys, *args):
    code = main(["prove", "--json", *args])
    return code, {row["id"]: row for row in json.loads(capsys.readouterr().out)}


def test_table_on_defaults(capsys):
    assert main(["prove"]) == 0
    out = capsys.readouterr().out
    for identifier in REQUIRED_IDS:
        assert any(line.split()[0] == identifier for line in out.splitlines()[1:] if line)
    assert "erratum" in out and "refuted" not in out.split("summary")[1]


def test_json_on_defaults(capsys):
    code, rows = _json(capsys)
    assert code == 0
    assert set(REQUIRED_IDS) <= set(rows)
    for row in rows.values():
        assert {"id", "equations", "status", "evidence"} <= set(row)
    assert rows["P2-eq21"]["status"] == "erratum" and rows["E-eq3"]["status"] == "erratum"
    assert rows["P1"]["status"] == "certified"


def test_alpha_below_hemisphere_refutes(capsys):
    code, rows = _json(capsys, "--param", "alpha_s=1.5")
    assert code == 1
    assert rows["P1"]["status"] == "refuted"
    assert rows["P1"]["details"]["witness"]["range_rate"] < 0
    assert rows["L-lsat"]["status"] == "hypothesis-violated"


@pytest.mark.parametrize("offset, status, code", [(1e-7, "certified", 0), (-1e-7, "refuted", 1)])
def test_rho_boundary(capsys, offset, status, code):
    rho = rho_boundary(math.radians(110))[0] + offset
    got, rows = _json(capsys, "--param", f"rho={rho!r}")
    assert got == code and rows["P1"]["status"] == status


def test_bad_param_exit_2(capsys):
    assert main(["prove", "--param", "r=-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "r=-1" in err


def test_unknown_param_exit_2(capsys):
    assert main(["prove", "--param", "nope=1"]) == 2
