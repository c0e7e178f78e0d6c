"""Print a pip constraints file pinning each direct dependency to its lowest allowed version.

Read from ``pyproject.toml``: every requirement of ``[project] dependencies`` and of the
extras named on the command line (default: ``risk``), each pinned ``name==LOWER`` where
``LOWER`` is its ``>=`` bound. A requirement without a lower bound is an error: a version
that nobody has run is not one the project may accept. Used by ``.ci/lowest-versions``.

Usage: ``python .ci/lowest_constraints.py [pyproject.toml] [extra ...]``
"""

from __future__ import annotations

import re
import sys
import tomllib
from pathlib import Path

REQUIREMENT = re.compile(r"^\s*([A-Za-z0-9][A-Za-z0-9._-]*)\s*(\[[^\]]*\])?\s*(.*)$")


def lower_bound(requirement: str) -> tuple[str, str]:
    """``(name, lowest version)`` of one PEP 508 requirement with a ``>=`` clause."""
    match = REQUIREMENT.match(requirement.split(";")[0])
    if match is None:
        raise ValueError(f"requirement {requirement!r}: not of the form 'name[extras]>=X'")
    name, _, spec = match.groups()
    bounds = [c.strip()[2:].strip() for c in spec.split(",") if c.strip().startswith(">=")]
    if len(bounds) != 1:
        raise ValueError(f"requirement {requirement!r}: needs exactly one '>=' lower bound")
    return name, bounds[0]


def constraints(pyproject: Path, extras: list[str]) -> list[str]:
    """The ``name==LOWER`` lines for the dependencies and the given extras, in file order."""
    project = tomllib.loads(pyproject.read_text())["project"]
    requirements = list(project["dependencies"])
    for extra in extras:
        requirements += project["optional-dependencies"][extra]
    return [f"{name}=={low}" for name, low in map(lower_bound, requirements)]


def main(argv: list[str]) -> int:
    path = Path(argv[0]) if argv else Path(__file__).resolve().parents[1] / "pyproject.toml"
    for line in constraints(path, argv[1:] or ["risk"]):
        print(line)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
