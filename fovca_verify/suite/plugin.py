"""pytest plugin (registered by the package's ``pytest11`` entry point): the suite's options."""

from __future__ import annotations

from typing import Any


def pytest_addoption(parser: Any) -> None:
    group = parser.getgroup("fovca", "fovca-verify verification suite")
    group.addoption(
        "--fovca-controller",
        default="paper",
        metavar="SPEC",
        help="controller under test: paper, baseline2d or package.module:name",
    )
    group.addoption(
        "--fovca-examples",
        type=int,
        default=None,
        metavar="N",
        help="hypothesis examples per property (default 200 built-in, 25 yours)",
    )
    group.addoption(
        "--fovca-steps",
        type=int,
        default=400,
        metavar="N",
        help="steps per simulation (default 400, 20 s)",
    )
    group.addoption(
        "--fovca-out",
        default=None,
        metavar="DIR",
        help="directory for counterexample files (default: a temporary one)",
    )
