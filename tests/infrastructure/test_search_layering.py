"""search/ sits below campaigns, findings, studies and the interfaces; the model below search."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import fovca_verify

PACKAGE = Path(fovca_verify.__file__).parent
ABOVE_SEARCH = ("campaigns", "findings", "studies", "cli", "suite")


def _imports(path: Path, text: str | None = None) -> set[str]:
    """The modules of ``fovca_verify`` that ``path`` (or ``text`` as if at ``path``) imports,
    relative imports resolved."""
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    package = parts[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text() if text is None else text)):
        if isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join([*base, *(node.module.split(".") if node.module else [])])
            found |= {module} | {f"{module}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
    return {m for m in found if m.startswith("fovca_verify")}


@pytest.mark.parametrize("path", sorted((PACKAGE / "search").glob("*.py")), ids=lambda p: p.name)
def test_search_imports_nothing_above_it(path):
    above = {m for m in _imports(path) if m.split(".")[1:2] and m.split(".")[1] in ABOVE_SEARCH}
    assert not above, f"{path.name} imports {sorted(above)}"


def test_the_model_imports_no_search():
    for path in [*PACKAGE.glob("*.py"), *PACKAGE.glob("model/*.py"), *PACKAGE.glob("engines/*.py")]:
        assert not {m for m in _imports(path) if m.startswith("fovca_verify.search")}, path.name


def test_the_layering_check_sees_an_upward_import():
    probe = PACKAGE / "search" / "probe.py"
    assert "fovca_verify.campaigns.runner" in _imports(probe, "from ..campaigns.runner import R")
    assert "fovca_verify.search.spaces" in _imports(
        PACKAGE / "probe.py", "from .search import spaces"
    )
