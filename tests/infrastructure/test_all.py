"""Every module states its public API in ``__all__`` (issue 24), and the statement is true.

``__all__`` names only what the module has, every public function and class it defines, and
every name another module of the package (or a test) imports from it: a sibling that needs a
name the module does not declare reaches into its insides.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

import fovca_verify

PACKAGE = Path(fovca_verify.__file__).parent
REPO = PACKAGE.parent


def import_targets(root: Path, known: set[str]) -> list[tuple[str, str, str]]:
    """``(file:line, module, name)`` for every ``from module import name`` under ``root``
    whose module is in ``known`` and whose name is public and not itself a module."""
    found = []
    for path in sorted(root.rglob("*.py")):
        if {".venv", "build", "__pycache__", ".git"} & set(path.parts):
            continue
        inside = path.is_relative_to(PACKAGE)
        here = _module_name(path).split(".") if inside else []
        if inside and path.name != "__init__.py":
            here = here[:-1]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ImportFrom):
                continue
            if node.level:
                base = here[: len(here) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                module_name = f"{target}.{alias.name}"
                public = not alias.name.startswith("_") and alias.name != "*"
                if target in known and module_name not in known and public:
                    found.append((f"{path}:{node.lineno}", target, alias.name))
    return found


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = sorted(
    _module_name(p) for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts
    and p.name != "__main__.py"
)  # fmt: skip


def _defined_public(module: str) -> set[str]:
    """The public functions and classes defined at the top of ``module``'s source."""
    path = Path(importlib.import_module(module).__file__ or "")
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {
        n.name
        for n in tree.body
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef)
        and not n.name.startswith("_")
    }


@pytest.mark.parametrize("module", MODULES)
def test_the_module_declares_what_it_has(module):
    loaded = importlib.import_module(module)
    declared = getattr(loaded, "__all__", None)
    assert declared is not None, f"{module} has no __all__"
    assert len(set(declared)) == len(declared), f"{module}.__all__ repeats a name"
    missing = [n for n in declared if not hasattr(loaded, n)]
    assert not missing, f"{module}.__all__ names what it does not have: {missing}"
    undeclared = sorted(_defined_public(module) - set(declared))
    assert not undeclared, f"{module} defines public {undeclared} outside __all__"


def test_every_imported_name_is_declared_by_its_module():
    known = set(MODULES) | {"fovca_verify"}
    wrong = [
        f"{where} imports {name} from {target}"
        for where, target, name in import_targets(REPO, known)
        if name not in getattr(importlib.import_module(target), "__all__", [name])
    ]
    assert not wrong, wrong


def test_the_check_sees_an_undeclared_import(tmp_path):
    probe = tmp_path / "probe.py"
    probe.write_text("from fovca_verify.model.geometry import wrap_angle, not_declared\n")
    found = {name for _, _, name in import_targets(tmp_path, {"fovca_verify.model.geometry"})}
    assert found == {"wrap_angle", "not_declared"}
    geometry = importlib.import_module("fovca_verify.model.geometry")
    assert "not_declared" not in geometry.__all__
