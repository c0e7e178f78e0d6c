"""A campaign's directory: its lock, its checkpoint and its raw findings; a journal of cells.

* ``DIR/.lock`` — an exclusive ``flock`` held by the owner (whose pid the file holds): two
  campaigns never write into one directory at once. The kernel drops the lock of a killed
  campaign, so the next one takes it.
* ``DIR/checkpoint.json`` — rewritten atomically: the campaign's configuration, whether the
  search is complete, and the falsifier's outcome and state so far.
* ``DIR/findings/raw-<first index>.json`` — every violating simulation of a task
  (``[index, x, margin]``), written atomically the moment the task's result arrives.
* ``DIR/<name>.cells.json`` — for a job of independent cells (``envelope``, ``reproduce
  envelopes``): the configuration and every finished cell's result, rewritten atomically
  with the first cell, then at most once a second, and when the job ends.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import math
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Self

import numpy as np

from ..errors import CampaignStateError, EnvironmentFault, Ref
from ..files import ENVIRONMENT_ERRNOS, JSONObject, fault, make_dir, write_json, writing
from ..search.outcome import Resume, SearchOutcome
from .runner import TaskResult

__all__ = [
    "CELLS_SCHEMA",
    "CHECKPOINT",
    "CHECKPOINT_SCHEMA",
    "FINDINGS",
    "LOCK",
    "RESUME",
    "CampaignDir",
    "CampaignDirError",
    "CellJournal",
    "DirLock",
    "check_journals",
    "holds_progress",
    "refuse_interrupted",
    "stored_controller",
]

CHECKPOINT = "checkpoint.json"
CHECKPOINT_SCHEMA = "fovca-verify/checkpoint"
CELLS_SCHEMA = "fovca-verify/cells"
LOCK = ".lock"
FINDINGS = "findings"
RESUME, OUT = Ref("resume"), Ref("out")
"""The arguments a campaign directory comes from (``--resume DIR``, ``--out DIR``)."""


class CampaignDirError(CampaignStateError):
    """The directory is locked, holds another campaign, or has no checkpoint: one line."""


_HELD: set[int] = set()
"""Descriptors of the locks this process holds (closed in forked children: see below)."""


def _close_inherited_locks() -> None:
    """In a forked child (a pool worker): close, never unlock, the parent's lock descriptors,
    so that a worker outliving its driver does not keep the directory locked."""
    for fd in list(_HELD):
        with contextlib.suppress(OSError):
            os.close(fd)
    _HELD.clear()


os.register_at_fork(after_in_child=_close_inherited_locks)


class DirLock:
    """``DIR/.lock``: one writer per directory (a context manager).

    An exclusive ``flock`` on the file, held while the lock is: the kernel drops it when its
    owner dies (``kill -9`` included), so a stale lock is no lock, and taking it is one
    atomic step. The file holds the owner's pid, for the message.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._fd: int | None = None

    def acquire(self) -> None:
        for _ in range(3):
            try:
                fd = os.open(self.path / LOCK, os.O_CREAT | os.O_RDWR | os.O_CLOEXEC, 0o644)
            except OSError as exc:
                raise self._refused(exc) from None
            try:
                if self._take(fd):
                    self._fd = fd
                    _HELD.add(fd)
                    return
            except BaseException:
                os.close(fd)
                raise
            os.close(fd)
        raise CampaignDirError(f"{self.path}: cannot take the lock {self.path / LOCK}")

    def _take(self, fd: int) -> bool:
        """Lock the open file ``fd``; False if it is no longer the one at the path."""
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            owner = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise CampaignDirError(
                f"{self.path}: another campaign (pid {owner}) is writing into this "
                "directory; wait for it or choose another ",
                OUT,
            ) from None
        except OSError as exc:
            raise self._refused(exc) from None
        try:
            if os.fstat(fd).st_ino != os.stat(self.path / LOCK).st_ino:
                return False  # its owner unlinked it as we opened it: take the new file
        except FileNotFoundError:
            return False
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError as exc:
            raise self._refused(exc) from None
        return True

    def _refused(self, exc: OSError) -> CampaignDirError | EnvironmentFault:
        """A failed machine (disk full, read-only, gone) is a fault; a ``.lock`` that is no
        file, say, is the directory's problem (one line, exit 2)."""
        if exc.errno in ENVIRONMENT_ERRNOS:
            return fault(exc, self.path / LOCK, "locking")
        return CampaignDirError(f"{self.path}: cannot be locked ({exc.strerror})")

    def release(self) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):  # gone, or a read-only disk: the flock goes
                (self.path / LOCK).unlink()  # before the unlock: a waiter sees a new file
            _HELD.discard(self._fd)
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> Self:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _read_checkpoint(path: Path, schema: str, keys: tuple[str, ...]) -> JSONObject | None:
    """A stored checkpoint of ``schema`` holding ``keys``, or None if there is none."""
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise CampaignDirError(f"{path}: unreadable checkpoint ({exc})") from None
    if not isinstance(data, dict) or data.get("schema", schema) != schema:
        raise CampaignDirError(f"{path}: not a fovca checkpoint")
    if any(key not in data for key in keys) or not isinstance(data["config"], dict):
        raise CampaignDirError(f"{path}: not a fovca checkpoint")
    return data


def stored_controller(files: Sequence[Path]) -> tuple[Path, Any] | None:
    """The controller spec the first existing checkpoint of ``files`` records, and its path.

    Only read, never built: :func:`~fovca_verify.model.loading.controller_from_spec` decides, with
    the user's consent, whether a module it names may be imported.
    """
    for file in files:
        data = _read_checkpoint(file, CHECKPOINT_SCHEMA, ("config", "outcome"))
        if data is not None and "controller" in data["config"]:
            return file, data["config"]["controller"]
    return None


def _check_start(folder: Path, data: JSONObject | None, config: JSONObject,
                 resume: bool, name: str, what: str = "campaign") -> None:  # fmt: skip
    """Refuse a fresh run over an interrupted one, a resume of nothing or of another job."""
    if not resume:
        if data is not None and not data.get("complete"):
            raise CampaignDirError(
                f"{folder}: holds an interrupted {what}; continue it with ",
                RESUME,
                f" {folder}, or choose another ",
                OUT,
            )
        return
    if data is None:
        raise CampaignDirError(RESUME, f" {folder}: no {name} there to resume")
    if data["config"] != config:
        stored = data["config"]
        keys = sorted(set(stored) | set(config))
        differ = next(k for k in keys if stored.get(k) != config.get(k))
        raise CampaignDirError(
            RESUME,
            f" {folder}: the {what} there has {differ}="
            f"{json.dumps(stored.get(differ))[:60]}, this one "
            f"{json.dumps(config.get(differ))[:60]}; repeat the original command",
        )


class CampaignDir(DirLock):
    """The lock, checkpoint and findings of one campaign in ``path`` (a context manager)."""

    def __init__(self, path: Path, config: JSONObject, tolerance: float) -> None:
        super().__init__(path)
        self.config = config
        self.tolerance = tolerance
        self._last_save = 0.0
        self.saved: int | None = None
        """Simulations in the last checkpoint this run wrote (None: none written yet)."""
        self.ended = False
        """Whether the resumed checkpoint's search had ended (only its reports were left)."""

    def kept(self) -> str:
        """What a fault leaves valid in the directory, in words (for its message)."""
        raw = len(list((self.path / FINDINGS).glob("raw-*.json")))
        reports = len(list(self.path.glob("cx-*.json")))
        stored = self.saved if self.saved is not None else self._stored_simulations()
        if stored is None:
            return f"nothing in {self.path} (no checkpoint was written)"
        also = f" and {reports} counterexample files" if reports else ""
        return f"{self.path / CHECKPOINT} at {stored} simulations, {raw} raw findings files{also}"

    def resumable(self) -> bool:
        """Whether ``--resume`` can continue this campaign (its checkpoint is there)."""
        try:
            data = self.read()
        except CampaignDirError:
            return False
        return data is not None and data["config"] == self.config

    def _stored_simulations(self) -> int | None:
        try:
            return int(json.loads((self.path / CHECKPOINT).read_text())["outcome"]["simulations"])
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def discard_if_empty(self) -> None:
        """Remove this run's checkpoint if it holds no simulation (it failed at once)."""
        if self._stored_simulations() == 0:
            (self.path / CHECKPOINT).unlink(missing_ok=True)

    # -- the checkpoint ---------------------------------------------------------------------
    def read(self) -> JSONObject | None:
        """The stored checkpoint, or None if there is none."""
        return _read_checkpoint(self.path / CHECKPOINT, CHECKPOINT_SCHEMA, ("config", "outcome"))

    def start(self, resume: bool) -> Resume | None:
        """Check the directory against this campaign; the state to resume from, if any."""
        data = self.read()
        _check_start(self.path, data, self.config, resume, CHECKPOINT)
        if not resume:
            self._clear_findings()
            # a checkpoint from the start, so that a kill at any moment can be resumed
            self.save(SearchOutcome(str(self.config.get("method")), int(self.config["seed"])), {})
            self._last_save = 0.0  # the first fold is saved at once all the same
            return None
        assert data is not None
        self.ended = bool(data.get("complete"))
        try:
            return SearchOutcome.from_dict(data["outcome"]), dict(data.get("state") or {})
        except (KeyError, TypeError, ValueError) as exc:
            raise CampaignDirError(f"{self.path / CHECKPOINT}: damaged ({exc})") from None

    def save(
        self,
        outcome: SearchOutcome,
        state: JSONObject,
        complete: bool = False,
        every: float = 1.0,
    ) -> None:
        """Rewrite the checkpoint (at most once per ``every`` seconds, unless complete)."""
        now = time.monotonic()
        if not complete and self._last_save and now - self._last_save < every:
            return
        self._last_save = now
        data = {
            "schema": CHECKPOINT_SCHEMA,
            "config": self.config,
            "complete": complete,
            "outcome": outcome.to_dict(),
            "state": state,
        }
        write_json(self.path / CHECKPOINT, data, indent=None, allow_nan=True)
        self.saved = outcome.simulations

    # -- the findings -----------------------------------------------------------------------
    def write_findings(self, result: TaskResult) -> None:
        """Write the violating simulations of one task's result, if any, atomically."""
        bad = np.flatnonzero(~(result.margins >= -self.tolerance))  # NaN: a numerical fault
        if not len(bad):
            return
        folder = make_dir(self.path / FINDINGS)
        rows = [
            [result.start + int(k), result.x[k].tolist(), float(result.margins[k])] for k in bad
        ]
        data = {"property": self.config.get("property"), "findings": rows}
        write_json(folder / f"raw-{result.start:010d}.json", data, indent=None, allow_nan=True)

    def _clear_findings(self) -> None:
        folder = self.path / FINDINGS
        if folder.is_dir():
            for old in folder.glob("raw-*.json"):
                with writing(old, "removing"):
                    old.unlink()


class CellJournal:
    """The finished cells of one job of independent cells, in ``DIR/<name>.cells.json``.

    A cell's result is a pure function of the job's configuration and the cell's index, so a
    resumed job takes the finished cells from here and runs the rest: the same result as an
    uninterrupted run. The journal is written when the job starts, with its first cell, then
    at most once a second and whenever the job ends (even by an exception); a ``kill -9``
    loses at most a second of cells. The directory's :class:`DirLock` is the caller's to hold.
    """

    def __init__(self, path: Path, name: str, resume: bool) -> None:
        self.path = Path(path)
        self.file = self.path / f"{name}.cells.json"
        self.resume = resume
        self.config: JSONObject = {}
        self.cells: dict[int, list[Any]] = {}
        self.total = 0
        self._last_save = 0.0

    def start(self, config: JSONObject, total: int) -> dict[int, list[Any]]:
        """Check the directory against this job of ``total`` cells; the finished cells (none
        unless resuming). Resuming a job whose journal was never written starts it afresh (a
        multi-map job interrupted before this map)."""
        self.config = json.loads(json.dumps(config, default=str))
        self.total = total
        data = _read_checkpoint(self.file, CELLS_SCHEMA, ("config", "cells"))
        resume = self.resume and data is not None
        _check_start(self.path, data, self.config, resume, self.file.name, "map")
        if resume:
            assert data is not None
            self.cells = self._parse_cells(data["cells"], total)
        self.save()
        return self.cells

    def _parse_cells(self, cells: Any, total: int) -> dict[int, list[Any]]:
        """``{"index": [margin, simulations]}`` with each index in ``[0, total)``."""
        parsed: dict[int, list[Any]] = {}
        try:
            for key, (margin, count) in cells.items():
                index, margin = int(key), float(margin)
                counted = type(count) is int and count >= 0
                if not (0 <= index < total and counted and not math.isnan(margin)):
                    raise ValueError(f"cell {key!r}: {[margin, count]}")
                parsed[index] = [margin, count]
        except (AttributeError, TypeError, ValueError, OverflowError) as exc:
            raise CampaignDirError(f"{self.file}: damaged ({exc})") from None
        return parsed

    def record(self, index: int, result: list[Any], every: float = 1.0) -> None:
        """Note a finished cell; the journal is rewritten for the first and then once a second."""
        self.cells[index] = result
        if len(self.cells) == 1 or time.monotonic() - self._last_save >= every:
            self.save()

    def discard(self) -> None:
        self.file.unlink(missing_ok=True)

    def kept(self) -> str | None:
        """This job's journal as it is on disk, in words, for a fault's message (None: there
        is none of this job, so ``--resume`` has nothing of it to take)."""
        try:
            data = _read_checkpoint(self.file, CELLS_SCHEMA, ("config", "cells"))
        except CampaignDirError:
            return None
        if data is None or data["config"] != self.config:
            return None
        return f"{self.file} with {len(data['cells'])} of {self.total} cells"

    def save(self, complete: bool = False) -> None:
        self._last_save = time.monotonic()
        data = {"schema": CELLS_SCHEMA, "config": self.config, "complete": complete,
                "cells": {str(k): v for k, v in sorted(self.cells.items())}}  # fmt: skip
        write_json(self.file, data, indent=None, allow_nan=True)


def check_journals(folder: Path, names: Sequence[str], resume: bool) -> None:
    """Before a job of several maps writes anything: ``--resume folder`` needs one of the
    journals ``names`` there; a fresh run is refused if any of them is unfinished."""
    files = [Path(folder) / f"{name}.cells.json" for name in names]
    if resume:
        if not any(file.exists() for file in files):
            raise CampaignDirError(RESUME, f" {folder}: no {files[0].name} there to resume")
        return
    refuse_interrupted(folder, files, CELLS_SCHEMA, "map")


def refuse_interrupted(folder: Path, files: Sequence[Path], schema: str = CHECKPOINT_SCHEMA,
                       what: str = "campaign") -> None:  # fmt: skip
    """A fresh run into ``folder`` is refused if any of its checkpoints ``files`` (of
    ``schema``) is unfinished: it names ``--resume folder`` instead."""
    keys = ("config", "cells") if schema == CELLS_SCHEMA else ("config", "outcome")
    for file in files:
        _check_start(Path(folder), _read_checkpoint(file, schema, keys), {}, False, file.name, what)


def holds_progress(folder: Path) -> bool:
    """Whether ``folder`` holds something ``--resume`` continues from: a checkpoint or a journal
    of cells, its own or one of its campaigns' (``fovca verify`` keeps one per campaign)."""
    folder = Path(folder)
    if not folder.is_dir():
        return False
    return any(next(folder.rglob(name), None) is not None for name in (CHECKPOINT, "*.cells.json"))
