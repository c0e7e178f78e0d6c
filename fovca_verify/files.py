"""Safe file output: every file the toolkit writes appears whole or not at all.

A write the machine refuses (disk full, read-only filesystem, a vanished directory) is an
:class:`~fovca_verify.errors.EnvironmentFault` naming the file and the cause, made here, by
:func:`writing`, for every writer of the toolkit (exit code 3, never a traceback).
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from .errors import EnvironmentFault

__all__ = [
    "ENVIRONMENT_ERRNOS",
    "JSONObject",
    "T",
    "atomic_write_bytes",
    "atomic_write_text",
    "fault",
    "free_bytes",
    "load_json_file",
    "make_dir",
    "write_json",
    "writing",
]

T = TypeVar("T")

JSONObject = dict[str, Any]
"""A JSON object as read from or written to a file: the one loose record of the toolkit, kept
only at the JSON boundary (the typed records convert with ``to_dict``/``from_dict``)."""

ENVIRONMENT_ERRNOS = {
    errno.ENOSPC: "disk full",
    errno.EDQUOT: "disk quota exceeded",
    errno.EROFS: "read-only filesystem",
    errno.ENOENT: "directory vanished",
    errno.EIO: "input/output error",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.EFBIG: "file too large",
}
"""The errnos that mean the machine failed under a run, and how the message calls them."""


def fault(exc: OSError, path: Path | str, doing: str = "writing") -> EnvironmentFault:
    """The :class:`~fovca_verify.errors.EnvironmentFault` of ``exc`` met ``doing`` ``path``."""
    cause = ENVIRONMENT_ERRNOS.get(exc.errno or 0, exc.strerror or type(exc).__name__)
    return EnvironmentFault(f"{cause} {doing} {path}")


@contextmanager
def writing(path: Path | str, doing: str = "writing") -> Iterator[None]:
    """Turn an ``OSError`` raised inside the block into :func:`fault` (the one place)."""
    try:
        yield
    except OSError as exc:
        raise fault(exc, path, doing) from None


def make_dir(path: Path) -> Path:
    """``mkdir -p path``; a refusal is an :class:`~fovca_verify.errors.EnvironmentFault`."""
    with writing(path, "creating"):
        Path(path).mkdir(parents=True, exist_ok=True)
    return Path(path)


def free_bytes(path: Path) -> int:
    """Bytes free for a user on the filesystem of ``path`` (an existing directory)."""
    return shutil.disk_usage(path).free


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, then rename.

    A reader (or a crash) never sees a half-written file, and an existing file is replaced
    only once the new one is complete. A refused write (disk full, say) leaves ``path`` as
    it was and raises :class:`~fovca_verify.errors.EnvironmentFault`.
    """
    path = Path(path)
    with writing(path):
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            _write_file(fd, data)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


def _write_file(fd: int, data: bytes) -> None:
    """Write ``data`` to the new file ``fd`` and flush it to the disk (closing ``fd``)."""
    with os.fdopen(fd, "wb") as handle:
        handle.write(data)
        handle.flush()
        os.fsync(handle.fileno())


def atomic_write_text(path: Path, text: str) -> None:
    """:func:`atomic_write_bytes` for UTF-8 text."""
    atomic_write_bytes(path, text.encode("utf-8"))


def write_json(
    path: Path,
    data: Any,
    *,
    indent: int | None = 2,
    allow_nan: bool = False,
    default: Callable[[Any], Any] | None = None,
) -> None:
    """Write ``data`` as JSON to ``path`` atomically, with a trailing newline.

    Parameters
    ----------
    path : Path
        The file to (re)place.
    data : Any
        A JSON-serialisable value.
    indent : int or None, optional
        Indentation (default 2); ``None`` writes one compact line (checkpoints).
    allow_nan : bool, optional
        Default False: a NaN or infinity is an error, never the non-standard ``NaN`` token.
        Checkpoints pass True, as they hold the search's raw floats and read them back.
    default : callable, optional
        Passed to :func:`json.dumps` for values it cannot serialise.
    """
    text = json.dumps(data, indent=indent, allow_nan=allow_nan, default=default)
    atomic_write_text(Path(path), text + "\n")


def load_json_file(path: Path, what: str, error: type[ValueError], parse: Callable[[Any], T]) -> T:
    """Read ``path`` as JSON and ``parse`` it; any problem is one line of ``error``.

    The message names the ``what`` (``"scenario file"``) and the path: unreadable, not JSON
    (with line and column), or whatever ``parse`` rejects (raising ``error``).
    """
    where = f"{what} {str(path)!r}"
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{where}: cannot be read ({exc})") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(
            f"{where}: not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})"
        ) from None
    try:
        return parse(data)
    except error as exc:
        raise error(f"{where}: {exc}") from None
