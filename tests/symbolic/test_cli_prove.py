"""``fovca prove``: table, JSON, exit codes, --param."""

from __future__ import annotations

import json
import math

import pytest
from narrow import present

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
    rho = present(rho_boundary(math.radians(110)))[0] + offset
    got, rows = _json(capsys, "--param", f"rho={rho!r}")
    assert got == code and rows["P1"]["status"] == status


def test_bad_param_exit_2(capsys):
    assert main(["prove", "--param", "r=-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "r=-1" in err


def test_unknown_param_exit_2(capsys):
    assert main(["prove", "--param", "nope=1"]) == 2


# -- certificates: prove --out DIR, check-certificate FILE ------------------------------


@pytest.fixture(scope="module")
def certificates(tmp_path_factory):
    """The certificates of a run near the rho boundary (a tree of many leaves)."""
    directory = tmp_path_factory.mktemp("certs")
    rho = present(rho_boundary(math.radians(110)))[0] + 1e-6
    assert main(["prove", "--param", f"rho={rho!r}", "--out", str(directory)]) == 0
    return directory


def test_prove_writes_a_certificate_per_certified_obligation(certificates, capsys):
    names = sorted(p.name for p in certificates.iterdir())
    assert {"P1.json", "P1-N.json", "P1-closed-form.json"} <= set(names)
    assert not [n for n in names if n.startswith(".")]  # no temporary file left behind
    data = json.loads((certificates / "P1.json").read_text())
    assert data["obligation"] == "P1" and data["variables"] == ["c", "e", "lam"]
    assert all(isinstance(x, str) for pair in data["root"] for x in pair)
    assert all(isinstance(x, str) for x in data["params"].values())
    for name in names:
        assert main(["check-certificate", str(certificates / name)]) == 0
        assert capsys.readouterr().out.startswith("valid: ")


def test_check_certificate_invalid_exit_1(certificates, tmp_path, capsys):
    data = json.loads((certificates / "P1.json").read_text())
    leaf = data["tree"]
    while "children" in leaf:
        leaf = leaf["children"][0]
    leaf["lower"] = "1"
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(data))
    assert main(["check-certificate", str(path)]) == 1
    out = capsys.readouterr().out
    assert out.startswith("invalid: P1: ") and out.count("\n") == 1


@pytest.mark.parametrize(
    "content, words",
    [("{not json", "not valid JSON"), ("[1, 2]", "not a JSON object"),
     ('{"obligation": "P1"}', "missing field 'function'"), (None, "cannot be read")],
)  # fmt: skip
def test_check_certificate_unreadable_exit_2(tmp_path, capsys, content, words):
    path = tmp_path / "cert.json"
    if content is not None:
        path.write_text(content)
    assert main(["check-certificate", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err and "cert.json" in err


def test_prove_certificates_dir_is_a_file_exit_2(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("")
    assert main(["prove", "--param", "rho=0.1", "--out", str(target)]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_prove_certificates_removes_a_stale_one(tmp_path, capsys):
    (tmp_path / "P1-N.json").write_text("{}")  # from a run where P1-N was certified
    (tmp_path / "mine.json").write_text("{}")  # not an obligation's: left alone
    assert main(["prove", "--param", "K_nav=0", "--param", "rho=-0.1", "--out",
                 str(tmp_path)]) == 1  # fmt: skip
    assert not (tmp_path / "P1-N.json").exists() and (tmp_path / "mine.json").exists()
    assert (tmp_path / "P1.json").exists()
    assert "removed stale P1-N.json" in capsys.readouterr().err
