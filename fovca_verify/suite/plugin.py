"""pytest plugin (registered by the package's ``pytest11`` entry point): the suite's options,
and a corpus of known counterexamples as a regression suite.

``pytest --fovca-corpus DIR`` adds one test per ``DIR/*.json``: it replays the file (see
:mod:`fovca_verify.findings.replay`) and fails when the counterexample no longer violates its
property (fixed, or drifted?) or when its margin ``differs`` from the stored one; ``identical``
and ``equal within tolerance`` pass. A file naming a module is replayed only if
``--fovca-controller`` names the same import path or ``--fovca-trust-corpus`` is given; else
its test fails with the one-line refusal and nothing is imported.

``--fovca-spec FORMULA``, ``--fovca-spec-file FILE`` or ``--fovca-requirement MOD:NAME``
adds a user's requirement as one more property (:mod:`fovca_verify.suite.requirement`).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ..engines.reference import ControllerError
from ..findings.counterexample import CounterexampleError
from ..findings.replay import REPLAY_TOLERANCE, check_replay, load_for_replay
from ..findings.triage import fmt_margin
from ..model.loading import Consent, ControllerLoadError
from .requirement import REQUIREMENT, add_requirement_options, suite_requirement
from .strength import CAP, DEFAULT_SECONDS, FLOOR

__all__ = [
    "RESULTS",
    "CorpusFile",
    "CorpusItem",
    "CorpusReplayError",
    "pytest_addoption",
    "pytest_collection_modifyitems",
    "pytest_configure",
    "pytest_terminal_summary",
]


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
        type=_count,
        default=None,
        metavar="N",
        help="simulations per property, searched as fovca fuzz searches (default: what "
        f"{DEFAULT_SECONDS:g} s fit at the throughput a probe measures, {FLOOR} to {CAP})",
    )
    group.addoption(
        "--fovca-time",
        type=_seconds,
        default=None,
        metavar="SECONDS",
        help="instead of --fovca-examples: as many simulations as fit this time (a short probe "
        "measures the rate; the summary names the --fovca-examples N that replays the run)",
    )
    group.addoption(
        "--fovca-steps",
        type=int,
        default=None,
        metavar="N",
        help="steps per simulation (default: the pair space's, as fovca fuzz)",
    )
    group.addoption(
        "--fovca-out",
        default=None,
        metavar="DIR",
        help="directory for counterexample files (default: a temporary one)",
    )
    group.addoption(
        "--fovca-corpus",
        default=None,
        metavar="DIR",
        help="also replay every counterexample DIR/*.json: fail if one stops failing or differs",
    )
    group.addoption(
        "--fovca-trust-corpus",
        action="store_true",
        help="let corpus files import the modules they name (never from the current directory)",
    )
    add_requirement_options(group)


RESULTS = pytest.StashKey[dict[str, Any]]()
"""The suite's strength and each property's search, for the terminal summary."""


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text}: must be a whole number of simulations >= 1")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"{text}: must be a number of seconds > 0")
    return value


def pytest_configure(config: Any) -> None:
    if config.getoption("--fovca-time") is not None and config.getoption("--fovca-examples"):
        raise pytest.UsageError(
            f"--fovca-examples {config.getoption('--fovca-examples')} and --fovca-time "
            f"{config.getoption('--fovca-time'):g}: give one or the other"
        )
    config.stash[REQUIREMENT] = suite_requirement(config)


def pytest_terminal_summary(terminalreporter: Any, exitstatus: int, config: Any) -> None:
    results = config.stash.get(RESULTS, None)
    if results is None:
        return
    terminalreporter.write_sep("-", "fovca: search strength per property")
    terminalreporter.write_line(f"fovca: {results['strength']}")
    for line in results["properties"]:
        terminalreporter.write_line(f"fovca: {line}")


class CorpusReplayError(AssertionError):
    """A corpus file stopped failing, differs, or cannot be replayed: one line."""


class CorpusFile(pytest.File):
    """One counterexample file of the corpus, holding its one replay test."""

    def collect(self) -> Iterator[pytest.Item]:
        yield CorpusItem.from_parent(self, name="replay")


class CorpusItem(pytest.Item):
    """Replay one corpus file; it must still fail, with its stored margin (within tolerance)."""

    def runtest(self) -> None:
        options = self.config.option
        consent = Consent(
            controller=options.fovca_controller,
            trust_file=options.fovca_trust_corpus,
            options=("--fovca-controller", "--fovca-trust-corpus"),
        )
        try:
            cx = load_for_replay(self.path, consent)
            check = check_replay(cx, str(self.path), consent, tolerance=REPLAY_TOLERANCE)
        except (CounterexampleError, ControllerLoadError, ControllerError) as exc:
            raise CorpusReplayError(str(exc)) from None
        margins = f"margin now {fmt_margin(check.margin.value)}, stored {fmt_margin(cx.margin)}"
        if not check.violated:
            raise CorpusReplayError(
                f"{self.path.name}: stopped failing ({check.outcome}): {margins}; "
                f"changed: {check.changed_text()}"
            )
        if check.verdict == "differs":
            raise CorpusReplayError(
                f"{self.path.name}: still fails but differs: {margins}; "
                f"changed: {check.changed_text()}"
            )

    def repr_failure(self, excinfo: Any, style: Any = None) -> Any:
        if isinstance(excinfo.value, CorpusReplayError):
            return str(excinfo.value)
        return super().repr_failure(excinfo)

    def reportinfo(self) -> tuple[Path, int | None, str]:
        return self.path, None, f"fovca replay {self.path}"


@pytest.hookimpl(tryfirst=True)  # before -k / -m deselect, so that they apply to these too
def pytest_collection_modifyitems(session: Any, config: Any, items: list[Any]) -> None:
    folder = config.getoption("--fovca-corpus")
    if folder is None:
        return
    files = sorted(Path(folder).glob("*.json"))
    if not files:
        raise pytest.UsageError(f"--fovca-corpus {folder!r}: no counterexample files (*.json)")
    for file in files:
        items.extend(CorpusFile.from_parent(session, path=file.resolve()).collect())
