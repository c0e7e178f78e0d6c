"""A compiled faulty law is found like the built-in mutant of its fault, on two workers too."""

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]  # examples/ is importable from here


@pytest.mark.parametrize("workers", [1, 2])
def test_compiled_faulty_law_is_found_like_its_mutant(cli, tmp_path, monkeypatch, workers):
    monkeypatch.chdir(ROOT)
    common = ["--budget", 400, "--max-reports", 1, "--workers", workers, "--json"]
    code_m, out_m, _ = cli("fuzz", "--mutant", "printed-eq3", "--out", tmp_path / "m", *common)
    path = "examples.compiled_faulty_law:controller"
    code_c, out_c, _ = cli("fuzz", "--controller", path, "--out", tmp_path / "c", *common)
    mutant, user = json.loads(out_m), json.loads(out_c)
    assert code_m == code_c == 1
    assert user["first_counterexample_at"] == mutant["first_counterexample_at"]
    assert user["best_margin"] == mutant["best_margin"]
    assert user["simulations"] == mutant["simulations"] == 400
    cx = tmp_path / "c" / user["counterexamples"][0]
    stored = json.loads(cx.read_text())
    assert stored["controller"] == {"import": path}
    code, out, _ = cli("replay", cx, "--allow-import", path, "--json")
    replayed = json.loads(out)
    assert code == 1 and replayed["reproduced"] and replayed["margin"] == stored["margin"]
