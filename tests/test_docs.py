"""The documentation: the README's contract, the runnable examples of the docs, the CLI page.

The Sphinx build itself (``sphinx-build -W``) runs in ``.ci/run``; these tests keep what the
pages promise true without building them.
"""

from __future__ import annotations

import ast
import doctest
import importlib
import re
from pathlib import Path

import pytest

import fovca_verify
from fovca_verify.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PACKAGE = ROOT / "fovca_verify"
DOCTESTED = ("params", "geometry", "law", "scenarios", "world")

COMMANDS = (
    "python3 -m venv .venv && .venv/bin/pip install . && .venv/bin/fovca verify",
    "python3 -m venv .venv && .venv/bin/pip install '.[test]' && .venv/bin/pytest -n auto",
)


def test_readme_opens_with_the_two_commands_and_stays_short() -> None:
    lines = (ROOT / "README.md").read_text().splitlines()
    assert lines[:6] == ["# fovca-verify", "", "```bash", *COMMANDS, "```"]
    assert len(lines) <= 150


def test_api_page_examples_run() -> None:
    result = doctest.testfile(
        str(DOCS / "api.rst"),
        module_relative=False,
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
    )
    assert result.attempted > 10  # the examples exist, so a pass means something
    assert result.failed == 0


def test_api_page_documents_every_public_export() -> None:
    page = (DOCS / "api.rst").read_text()
    missing = [
        name
        for name in fovca_verify.__all__
        if name != "__version__" and f"fovca_verify.{name}\n" not in page
    ]
    assert missing == []


def test_public_facade_has_docstrings() -> None:
    undocumented = [
        name
        for name in fovca_verify.__all__
        if name != "__version__" and not (getattr(fovca_verify, name).__doc__ or "").strip()
    ]
    assert undocumented == []


def test_cli_page_is_generated_from_the_parser() -> None:
    page = (DOCS / "cli.rst").read_text()
    assert ":module: fovca_verify.cli" in page and ":func: build_parser" in page
    assert build_parser().prog  # the function the page names exists and builds


def test_docs_link_every_page_from_the_index() -> None:
    index = (DOCS / "index.md").read_text()
    pages = {p.stem for p in DOCS.glob("*.md") if p.stem != "index"}
    pages |= {p.stem for p in DOCS.glob("*.rst")}
    assert pages and all(f"\n{page}\n" in index for page in pages)


def test_py_typed_ships_with_the_package() -> None:
    assert (Path(fovca_verify.__file__).parent / "py.typed").is_file()


DOCTEST_MODULES = sorted(
    f"fovca_verify.{folder}.{path.stem}"
    for folder in ("model", "engines")
    for path in (Path(fovca_verify.__file__).parent / folder).glob("*.py")
    if path.stem != "__init__"
)


@pytest.mark.parametrize("name", DOCTEST_MODULES)
def test_the_doctests_of_the_model_and_the_engines_pass(name: str) -> None:
    """Run on the installed package (as CI installs it), not on the source files."""
    module = importlib.import_module(name)
    flags = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
    result = doctest.testmod(module, optionflags=flags, report=False, verbose=False)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"
    if name.rsplit(".", 1)[1] in DOCTESTED:
        assert result.attempted >= 3, name


def test_a_failing_doctest_is_seen(tmp_path, monkeypatch) -> None:
    (tmp_path / "probe_doctest.py").write_text('def f():\n    """\n    >>> 1 + 1\n    3\n    """\n')
    monkeypatch.syspath_prepend(str(tmp_path))
    result = doctest.testmod(importlib.import_module("probe_doctest"), report=False)
    assert (result.failed, result.attempted) == (1, 1)


def _math_docstrings(folder: Path) -> dict[str, str]:
    found = {}
    for path in sorted(folder.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.ClassDef):
                doc = ast.get_docstring(node) or ""
                if ".. math::" in doc:
                    found[f"{path.stem}.{node.name}"] = doc
    return found


def test_the_equations_are_written_as_maths_in_the_model_and_engines() -> None:
    found = _math_docstrings(PACKAGE / "model") | _math_docstrings(PACKAGE / "engines")
    assert len(found) >= 30
    expected = [
        "geometry.velocities", "geometry.bearing", "geometry.barrier", "geometry.range_weight",
        "geometry.angle_weight", "law.navigation_gradient", "law.avoidance_gradients",
        "law.total_gradient", "law.speed_command", "law.vertical_command", "law.yaw_command",
        "law.PaperLaw", "params.l_sat", "params.l_max", "kernel_steps.law_commands",
        "kernel_steps.pair_weight",
    ]  # fmt: skip
    assert [name for name in expected if name not in found] == []
    assert "printed" in found["geometry.bearing"]  # eq. (3) as printed, beside the faithful one


def test_every_test_file_the_tests_page_names_exists() -> None:
    page = (DOCS / "tests.md").read_text()
    named = set(re.findall(r"`((?:tests/)?[\w/]*test_\w+\.py)`", page))
    folders = set(re.findall(r"`(tests/[\w/]+)`", page)) - named
    present = {p.name for p in (ROOT / "tests").rglob("test_*.py")}
    assert len(named) > 20
    assert [n for n in named if Path(n).name not in present and not (ROOT / n).is_file()] == []
    assert [f for f in folders if not (ROOT / f).exists()] == []
    layers = {p.name for p in (ROOT / "tests").iterdir() if p.is_dir() and p.name != "__pycache__"}
    assert all(f"`tests/{layer}`" in page for layer in layers)


def test_the_gallery_runs_every_worked_example() -> None:
    gallery = " ".join(p.read_text() for p in (DOCS / "gallery").glob("*.md"))
    examples = [p.stem for p in (ROOT / "examples").glob("*.py") if p.stem != "__init__"]
    assert examples and [e for e in examples if not re.search(rf"\b{e}\b", gallery)] == []


def test_links_to_the_docs_pages_resolve() -> None:
    links = [
        (ROOT, link) for link in re.findall(r"\]\((docs/[^)#]+)", (ROOT / "README.md").read_text())
    ]
    for page in DOCS.glob("*.md"):
        links += [
            (DOCS, link) for link in re.findall(r"\]\(([\w-]+\.(?:md|rst))", page.read_text())
        ]
    assert links and [link for base, link in links if not (base / link).is_file()] == []
