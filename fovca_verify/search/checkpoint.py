"""A campaign's directory: its lock, its checkpoint and its raw findings.

* ``DIR/.lock`` — created with ``O_CREAT | O_EXCL`` and holding the owner's pid: two
  campaigns never write into one directory at once. A lock whose pid is no longer alive
  (a killed campaign) is taken over.
* ``DIR/checkpoint.json`` — rewritten atomically: the campaign's configuration, whether the
  search is complete, and the falsifier's outcome and state so far.
* ``DIR/findings/raw-<first index>.json`` — every violating simulation of a task
  (``[index, x, margin]``), written atomically the moment the task's result arrives.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..files import atomic_write_text
from .falsifiers import Resume, SearchOutcome
from .runner import TaskResult

CHECKPOINT = "checkpoint.json"
LOCK = ".lock"
FINDINGS = "findings"


class CampaignDirError(ValueError):
    """The directory is locked, holds another campaign, or has no checkpoint: one line."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class CampaignDir:
    """The lock, checkpoint and findings of one campaign in ``path`` (a context manager)."""

    def __init__(self, path: Path, config: dict[str, Any], tolerance: float) -> None:
        self.path = Path(path)
        self.config = config
        self.tolerance = tolerance
        self._locked = False
        self._last_save = 0.0

    # -- the lock ---------------------------------------------------------------------------
    def acquire(self) -> None:
        lock = self.path / LOCK
        for _ in range(3):
            try:
                fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    pid = int(lock.read_text().strip() or "0")
                except (OSError, ValueError):
                    pid = 0
                if pid and pid != os.getpid() and _alive(pid):
                    raise CampaignDirError(
                        f"{self.path}: another campaign (pid {pid}) is writing into this "
                        "directory; wait for it or choose another --out"
                    ) from None
                with contextlib.suppress(FileNotFoundError):
                    lock.unlink()  # stale: its owner is gone
                continue
            except OSError as exc:
                raise CampaignDirError(f"{self.path}: cannot be locked ({exc.strerror})") from None
            with os.fdopen(fd, "w") as handle:
                handle.write(f"{os.getpid()}\n")
            self._locked = True
            return
        raise CampaignDirError(f"{self.path}: cannot take the lock {lock}")

    def release(self) -> None:
        if self._locked:
            with contextlib.suppress(FileNotFoundError):
                (self.path / LOCK).unlink()
            self._locked = False

    def __enter__(self) -> CampaignDir:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    # -- the checkpoint ---------------------------------------------------------------------
    def read(self) -> dict[str, Any] | None:
        """The stored checkpoint, or None if there is none."""
        path = self.path / CHECKPOINT
        if not path.exists():
            return None
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise CampaignDirError(f"{path}: unreadable checkpoint ({exc})") from None
        if not isinstance(data, dict) or "config" not in data or "outcome" not in data:
            raise CampaignDirError(f"{path}: not a fovca checkpoint")
        return data

    def start(self, resume: bool) -> Resume | None:
        """Check the directory against this campaign; the state to resume from, if any."""
        data = self.read()
        if not resume:
            if data is not None and not data.get("complete"):
                raise CampaignDirError(
                    f"{self.path}: holds an interrupted campaign; continue it with "
                    f"--resume {self.path}, or choose another --out"
                )
            self._clear_findings()
            (self.path / CHECKPOINT).unlink(missing_ok=True)
            return None
        if data is None:
            raise CampaignDirError(f"--resume {self.path}: no {CHECKPOINT} there to resume")
        if data["config"] != self.config:
            stored = data["config"]
            keys = sorted(set(stored) | set(self.config))
            differ = next(k for k in keys if stored.get(k) != self.config.get(k))
            raise CampaignDirError(
                f"--resume {self.path}: the campaign there has {differ}="
                f"{json.dumps(stored.get(differ))[:60]}, this one "
                f"{json.dumps(self.config.get(differ))[:60]}; repeat the original command"
            )
        try:
            return SearchOutcome.from_dict(data["outcome"]), dict(data.get("state") or {})
        except (KeyError, TypeError, ValueError) as exc:
            raise CampaignDirError(f"{self.path / CHECKPOINT}: damaged ({exc})") from None

    def save(
        self,
        outcome: SearchOutcome,
        state: dict[str, Any],
        complete: bool = False,
        every: float = 1.0,
    ) -> None:
        """Rewrite the checkpoint (at most once per ``every`` seconds, unless complete)."""
        now = time.monotonic()
        if not complete and self._last_save and now - self._last_save < every:
            return
        self._last_save = now
        data = {
            "schema": "fovca-verify/checkpoint",
            "config": self.config,
            "complete": complete,
            "outcome": outcome.to_dict(),
            "state": state,
        }
        atomic_write_text(self.path / CHECKPOINT, json.dumps(data) + "\n")

    # -- the findings -----------------------------------------------------------------------
    def write_findings(self, result: TaskResult) -> None:
        """Write the violating simulations of one task's result, if any, atomically."""
        bad = np.flatnonzero(result.margins < -self.tolerance)
        if not len(bad):
            return
        folder = self.path / FINDINGS
        folder.mkdir(exist_ok=True)
        rows = [
            [result.start + int(k), result.x[k].tolist(), float(result.margins[k])] for k in bad
        ]
        text = json.dumps({"property": self.config.get("property"), "findings": rows}) + "\n"
        atomic_write_text(folder / f"raw-{result.start:010d}.json", text)

    def _clear_findings(self) -> None:
        folder = self.path / FINDINGS
        if folder.is_dir():
            for old in folder.glob("raw-*.json"):
                old.unlink()
