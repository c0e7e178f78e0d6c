"""The house's shape (issue 24): small folders and modules, no private name across modules.

At most 10 modules directly in ``fovca_verify/`` and 12 in any other folder (``cli/`` holds one
module per command and is exempt), no module above 600 lines, ``dict[str, Any]`` at most 40
times (a JSON object is spelled ``files.JSONObject``), and no module importing another's
underscore name: what a sibling needs is public where it is defined.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import fovca_verify

PACKAGE = Path(fovca_verify.__file__).parent
MODULES = sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _folders(package: Path) -> dict[Path, int]:
    counts: dict[Path, int] = {}
    for path in package.rglob("*.py"):
        if "__pycache__" not in path.parts:
            counts[path.parent] = counts.get(path.parent, 0) + 1
    return counts


def crowded(package: Path) -> list[str]:
    """The folders over their limit, as ``folder: count``."""
    return [
        f"{folder.relative_to(package.parent)}: {count}"
        for folder, count in sorted(_folders(package).items())
        if folder.name != "cli" and count > (10 if folder == package else 12)
    ]


def private_imports(paths: list[Path], package: Path) -> list[str]:
    """Every ``from <package module> import _name`` in ``paths``, as ``file:line name``."""
    found = []
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            ours = isinstance(node, ast.ImportFrom) and (
                node.level > 0 or (node.module or "").startswith(package.name)
            )
            if ours:
                assert isinstance(node, ast.ImportFrom)
                found += [
                    f"{path.relative_to(package.parent)}:{node.lineno} {alias.name}"
                    for alias in node.names
                    if alias.name.startswith("_") and not alias.name.startswith("__")
                ]
    return found


def test_no_folder_is_crowded():
    assert crowded(PACKAGE) == []


@pytest.mark.parametrize("path", MODULES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_is_above_600_lines(path):
    assert len(path.read_text(encoding="utf-8").splitlines()) <= 600


def test_no_module_imports_a_private_name_of_another():
    assert private_imports(MODULES, PACKAGE) == []


def test_loose_records_stay_rare():
    uses = sum(p.read_text(encoding="utf-8").count("dict[str, Any]") for p in MODULES)
    assert uses <= 40


def test_the_checks_see_a_crowded_folder_and_a_private_import(tmp_path):
    package = tmp_path / "fovca_verify"
    (package / "many").mkdir(parents=True)
    for k in range(13):
        (package / "many" / f"m{k}.py").write_text("")
    (package / "a.py").write_text("from .b import _hidden, shown\n")
    assert crowded(package) == ["fovca_verify/many: 13"]
    assert private_imports([package / "a.py"], package) == ["fovca_verify/a.py:1 _hidden"]
