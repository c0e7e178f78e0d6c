"""The checkpoint of a crude ``fovca risk`` study, so that ``--resume DIR`` continues it.

Crude Monte Carlo is the one estimator that resumes: its draws are pure functions of
``(seed, k)`` and its fold (:class:`~fovca_verify.studies.risk.estimators.CrudeFold`) is all
it keeps, so a resumed study ends with the uninterrupted result on any executor. The adaptive
ones (subset, nais, ce-is, form) keep their state inside OpenTURNS and cannot.

The directory is a :class:`~fovca_verify.campaigns.checkpoint.CampaignDir` (its lock, and
``checkpoint.json`` with the study's configuration and each run's fold: the study's own
controller, then each ``--compare`` comparator); beside it, ``crude-<run>.f64`` holds the
run's margins folded so far (raw float64, written atomically before the checkpoint that
counts them, so it never holds fewer).
"""

from __future__ import annotations

import json
import re
import time
from pathlib import Path
from typing import Any

import numpy as np

from ...campaigns.checkpoint import CampaignDir, CampaignDirError
from ...errors import EnvironmentFault, InputError, Ref
from ...files import JSONObject, atomic_write_bytes
from ...search.outcome import SearchOutcome
from .estimators import CrudeFold

__all__ = [
    "EVERY",
    "MAIN",
    "RESUMABLE",
    "RiskBook",
    "check_resumable",
]

RESUMABLE = ("crude",)
"""The estimators whose study resumes."""

EVERY = 1.0
"""Seconds between two checkpoints within a run, at most (a run's end is always written)."""

MAIN = "main"
"""The run of the study's own controller (the comparators are keyed by their names)."""


def check_resumable(estimator: str, folder: str) -> None:
    """One line (exit 2) when ``--resume`` is asked of an estimator that cannot resume."""
    if estimator not in RESUMABLE:
        raise InputError(
            Ref("resume"),
            f" {folder!r} with estimator {estimator!r}: only crude Monte Carlo resumes "
            "(estimator crude); subset, nais, ce-is and form keep their state inside OpenTURNS",
        )


class RiskBook:
    """The folds of a crude study's runs in ``folder``, checkpointed (a context manager).

    Parameters
    ----------
    folder : Path
        The study's ``--out`` directory.
    config : dict
        Everything that decides the result (a resume must repeat it exactly).
    resume : bool
        Continue the checkpoint there (else start afresh; an interrupted one is refused).
    every : float, optional
        Seconds between two checkpoints within a run (default :data:`EVERY`).
    """

    def __init__(self, folder: Path, config: JSONObject, resume: bool, every: float | None = None):
        self.folder = Path(folder)
        self.config = json.loads(json.dumps(config, default=str))
        self.resume = resume
        self.every = EVERY if every is None else every
        self.dir = CampaignDir(self.folder, self.config, 0.0)
        self.folds: dict[str, CrudeFold] = {}
        self._stored: JSONObject = {}
        self._last = 0.0

    def __enter__(self) -> RiskBook:
        self.dir.acquire()
        try:
            resumed = self.dir.start(self.resume)
        except BaseException:
            self.dir.release()
            raise
        self._stored = dict((resumed[1] if resumed else {}).get("runs") or {})
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 *_: object) -> None:  # fmt: skip
        if isinstance(exc, Exception) and not isinstance(exc, EnvironmentFault):
            self.dir.discard_if_empty()  # a controller's fault at once, say: no stale study
        self.dir.release()
        if isinstance(exc, EnvironmentFault):  # tell what was kept and how to continue
            raise exc.keeping(self.dir.kept(), self.dir.resumable()) from None

    def _file(self, run: str) -> Path:
        return self.folder / f"crude-{re.sub(r'[^A-Za-z0-9_.-]+', '_', run)}.f64"

    def fold(self, run: str, budget: int) -> CrudeFold:
        """The fold to continue for ``run`` (empty unless the checkpoint has one)."""
        state = self._stored.get(run)
        if state is None:
            self.folds[run] = CrudeFold.empty(budget)
            return self.folds[run]
        try:
            margins = np.frombuffer(self._file(run).read_bytes(), dtype=np.float64)
            self.folds[run] = CrudeFold.from_state(state, margins, budget)
        except (OSError, KeyError, TypeError, ValueError) as exc:
            raise CampaignDirError(
                f"{self._file(run)}: damaged or missing for run {run!r} ({exc})"
            ) from None
        return self.folds[run]

    def on_fold(self, run: str) -> Any:
        """The callback that checkpoints ``run`` after a task: at once when the run is done,
        else at most once per ``every`` seconds."""

        def save(fold: CrudeFold) -> None:
            self.folds[run] = fold
            now = time.monotonic()
            if fold.folded < len(fold.margins) and now - self._last < self.every:
                return
            self._last = now
            self.save()

        return save

    def save(self, complete: bool = False) -> None:
        """The margins of every run, then the checkpoint that counts them."""
        for run, fold in self.folds.items():
            if self._stored.get(run, {}).get("folded") != fold.folded:
                atomic_write_bytes(self._file(run), fold.margins[: fold.folded].tobytes())
        runs = {**self._stored, **{run: fold.state() for run, fold in self.folds.items()}}
        total = sum(int(state["folded"]) for state in runs.values())
        seed = int(self.config.get("seed", 0))
        outcome = SearchOutcome("risk-crude", seed, simulations=total)
        self.dir.save(outcome, {"runs": runs}, complete=complete, every=0.0)
        self._stored = runs
