"""The package's layers (issue 12): a module imports only from its own layer or a lower one.

Bottom to top: the infrastructure (the modules directly in ``fovca_verify/``: errors, files,
libraries, interrupts, the version; importable by all), ``model`` (the world model), ``engines``
(the simulators), ``requirements`` (users' STL and Python requirements), the facade
``fovca_verify/__init__.py`` (re-exports of the model and the engines), ``symbolic`` (the
proof ledger), ``search``, ``findings``, ``campaigns``, ``studies``, and the interfaces
(``cli``, ``suite``, ``__main__``). Every import in a module's syntax tree counts, also one
inside a function or under ``TYPE_CHECKING``: deferring an import hides a dependency, it
does not remove it. The import graph has no cycle either.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

import fovca_verify

PACKAGE = Path(fovca_verify.__file__).parent
ROOT = "fovca_verify"

LAYERS = ["infrastructure", "model", "engines", "requirements", "facade", "symbolic", "search",
          "findings", "campaigns", "studies", "interfaces"]  # fmt: skip
"""Bottom to top."""
SUBPACKAGES = {"model", "engines", "requirements", "symbolic", "search", "findings", "campaigns",
               "studies"}  # fmt: skip
INTERFACES = {"cli", "suite", "__main__"}

KNOWN_UPWARD: set[tuple[str, str]] = set()
"""Upward imports tolerated for now, as (importer, imported) module pairs: none."""


def module_name(path: Path, package: Path = PACKAGE) -> str:
    """``fovca_verify/a/b.py`` -> ``fovca_verify.a.b``; a package's ``__init__`` is the package."""
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def all_modules(package: Path = PACKAGE) -> dict[str, Path]:
    """Every module of the package by dotted name."""
    return {module_name(p, package): p for p in sorted(package.rglob("*.py"))}


def layer(module: str) -> str:
    """The layer of a dotted module name of the package."""
    top = ([*module.split("."), ""])[1]  # "" for the facade
    if top in INTERFACES:
        return "interfaces"
    if top in SUBPACKAGES:
        return top
    return "facade" if top == "" else "infrastructure"


def imports(module: str, path: Path, known: set[str]) -> Iterator[tuple[str, int]]:
    """The package modules ``module`` imports, with the line of each import.

    ``from X import name`` names the module ``X.name`` when that is a module, else ``X``.
    """
    is_package = path.name == "__init__.py"
    here = module.split(".") if is_package else module.split(".")[:-1]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == ROOT or alias.name.startswith(ROOT + "."):
                    yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target != ROOT and not target.startswith(ROOT + "."):
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                yield (sub if sub in known else target), node.lineno


def import_graph(package: Path = PACKAGE) -> dict[str, dict[str, int]]:
    """Importer -> {imported module: line}, over the package's own modules."""
    modules = all_modules(package)
    known = set(modules)
    graph: dict[str, dict[str, int]] = {}
    for name, path in modules.items():
        edges = graph.setdefault(name, {})
        for target, line in imports(name, path, known):
            if target != name:
                edges.setdefault(target, line)
    return graph


def upward_imports(graph: dict[str, dict[str, int]]) -> list[str]:
    """Every import of a higher layer than the importer's, as ``importer:line -> imported``."""
    rank = {name: i for i, name in enumerate(LAYERS)}
    return [
        f"{src}:{line} ({layer(src)}) -> {dst} ({layer(dst)})"
        for src, edges in graph.items()
        for dst, line in edges.items()
        if rank[layer(dst)] > rank[layer(src)] and (src, dst) not in KNOWN_UPWARD
    ]


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The import cycles (each as the modules around it), found by depth-first search."""
    found: list[list[str]] = []
    state: dict[str, int] = {}  # 1 on the current path, 2 finished
    path: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        path.append(node)
        for nxt in graph.get(node, {}):
            if state.get(nxt) == 1:
                found.append([*path[path.index(nxt) :], nxt])
            elif nxt not in state:
                visit(nxt)
        path.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)
    return found


def test_every_module_has_a_known_layer():
    names = all_modules()
    assert "fovca_verify.studies.fig6" in names and "fovca_verify.model.params" in names
    assert {layer(n) for n in names} == set(LAYERS)
    assert layer(ROOT) == "facade" and layer("fovca_verify.cli.envelope") == "interfaces"
    assert layer("fovca_verify.files") == "infrastructure"


def test_no_module_imports_from_a_higher_layer():
    assert upward_imports(import_graph()) == []


def test_the_known_exceptions_are_still_there():
    """An exception that no longer applies is deleted, not kept (it would hide a new one)."""
    graph = import_graph()
    assert [pair for pair in KNOWN_UPWARD if pair[1] not in graph.get(pair[0], {})] == []


def test_no_import_cycle():
    assert cycles(import_graph()) == []


def _copy_with(tmp_path: Path, relative: str, line: str) -> Path:
    """A copy of the package with ``line`` appended to one of its modules."""
    import shutil

    copy = tmp_path / ROOT
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    target = copy / relative
    target.write_text(target.read_text(encoding="utf-8") + f"\n{line}\n", encoding="utf-8")
    return copy


@pytest.mark.parametrize(
    ("relative", "line", "expected"),
    [
        ("model/params.py", "from ..studies import fig6", "fovca_verify.model.params:"),
        ("model/world.py", "from ..engines import kernel", "fovca_verify.model.world:"),
        ("search/spaces.py", "from ..findings.triage import fmt_margin",
         "fovca_verify.search.spaces:"),
        ("studies/fig6.py", "    from fovca_verify.cli import envelope",
         "fovca_verify.studies.fig6:"),
        ("files.py", "import fovca_verify.engines.kernel", "fovca_verify.files:"),
    ],
)  # fmt: skip
def test_a_planted_upward_import_is_caught(tmp_path, relative, line, expected):
    if line.startswith(" "):  # a deferred import counts too
        line = "def _planted():\n" + line
    graph = import_graph(_copy_with(tmp_path, relative, line))
    found = upward_imports(graph)
    assert len(found) == 1 and found[0].startswith(expected), found


def test_a_planted_cycle_is_caught(tmp_path):
    graph = import_graph(_copy_with(tmp_path, "model/geometry.py", "from . import scenarios"))
    assert any("fovca_verify.model.geometry" in c and "fovca_verify.model.scenarios" in c
               for c in cycles(graph))  # fmt: skip
