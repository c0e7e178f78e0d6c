"""The documentation: the README's contract, the runnable examples of the docs, the CLI page.

The Sphinx build itself (``sphinx-build -W``) runs in ``.ci/run``; these tests keep what the
pages promise true without building them.
"""

from __future__ import annotations

import doctest
from pathlib import Path

import fovca_verify
from fovca_verify.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

COMMANDS = (
    "python3 -m venv .venv && .venv/bin/pip install . && .venv/bin/fovca verify",
    "python3 -m venv .venv && .venv/bin/pip install '.[test]' && .venv/bin/pytest",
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
