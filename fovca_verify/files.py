"""Safe file output: every file the toolkit writes appears whole or not at all."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder, then rename.

    A reader (or a crash) never sees a half-written file, and an existing file is replaced
    only once the new one is complete.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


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
