"""Shared by the fault tests of several layers: a disk that fills, a local Dask cluster.

Importable by name from any test folder: ``tests/conftest.py`` puts ``tests/support`` on the path.
"""

from __future__ import annotations

import errno
import json
import logging
import os
import shlex
from typing import Any

import pytest

import fovca_verify.files as files
from fovca_verify.campaigns.fuzz import TIMING_FIELDS


class FullDisk:
    """``files._write_file`` that fails at its ``k``-th call (0: never) and every later one
    if ``stays``; ``calls`` counts them and ``names`` holds the files they were for."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch, k: int, stays: bool = False) -> None:
        self.k, self.stays, self.calls = k, stays, 0
        self.names: list[str] = []
        self.real = files._write_file
        monkeypatch.setattr(files, "_write_file", self)

    def __call__(self, fd: int, data: bytes) -> None:
        self.calls += 1
        self.names.append(os.readlink(f"/proc/self/fd/{fd}"))
        if self.k and (self.calls == self.k or (self.stays and self.calls > self.k)):
            os.write(fd, data[: len(data) // 2])  # half of it, as a filling disk does
            os.close(fd)
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        self.real(fd, data)


def summary_of(folder) -> dict:
    summary = json.loads((folder / "summary.json").read_text())
    for key in TIMING_FIELDS:
        summary.pop(key)
    return summary


def assert_nothing_half_written(folder) -> None:
    """No temporary file left, every JSON file whole, the lock released."""
    names = [p for p in folder.rglob("*") if p.is_file()]
    assert not [p for p in names if p.name.endswith(".tmp")], names
    for path in names:
        if path.suffix == ".json":
            json.loads(path.read_text())
    assert not (folder / ".lock").exists()


def fault_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("fovca fuzz: environment failed: "), err
    return lines[0]


def continuation(line: str) -> list[str]:
    """The command the fault's line names, without its leading ``fovca``."""
    for marker in ("; continue with: ", "; once fixed, run again: "):
        if marker in line:
            words = shlex.split(line.split(marker, 1)[1])
            assert words[0] == "fovca"
            return words[1:]
    raise AssertionError(f"no command in {line!r}")


def local_cluster(workers: int) -> Any:
    """A local Dask cluster of ``workers`` single-threaded processes, quiet."""
    from distributed import LocalCluster

    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                        dashboard_address=":0", silence_logs=logging.CRITICAL)  # fmt: skip
