"""Every proof notebook runs top to bottom, and its paired .ipynb is not stale."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import jupytext
import pytest

PROOFS = Path(__file__).resolve().parents[2] / "proofs"
NAMES = sorted(p.stem for p in PROOFS.glob("*.py") if p.stem != "execute")


def _executor():
    spec = importlib.util.spec_from_file_location("proofs_execute", PROOFS / "execute.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_three_notebooks_exist():
    assert {"prop1", "prop2", "errata"} <= set(NAMES)


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_notebook_executes(name):
    notebook = _executor().execute(name, write=False)
    errors = [o for c in notebook.cells if c.cell_type == "code"
              for o in c.get("outputs", []) if o.get("output_type") == "error"]  # fmt: skip
    assert not errors
    assert any(o.get("output_type") == "display_data" and "image/png" in o.get("data", {})
               for c in notebook.cells for o in c.get("outputs", [])), "no figure"  # fmt: skip


@pytest.mark.parametrize("name", NAMES)
def test_paired_ipynb_matches_source(name):
    paired = PROOFS / f"{name}.ipynb"
    assert paired.exists(), f"run python proofs/execute.py {name}"
    source = [c.source for c in jupytext.read(PROOFS / f"{name}.py").cells]
    executed = jupytext.read(paired)
    assert [c.source for c in executed.cells] == source
    assert all(c.get("execution_count") for c in executed.cells if c.cell_type == "code")
