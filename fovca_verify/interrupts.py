"""SIGTERM for the long commands: finish the current task, then unwind like Ctrl-C.

A handler that raised at once could land inside a fork hook or a finaliser, where Python
drops the exception ("Exception ignored in ...") and may leave a lock held. So the first
SIGTERM only sets a flag, which the search checks between tasks and simulations
(:func:`check`, a fraction of a second apart): :class:`Terminated` then unwinds the command,
releasing its locks, with its checkpoint in place. A second SIGTERM raises at once.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

__all__ = [
    "Terminated",
    "check",
    "sigterm_unwinds",
]


class Terminated(BaseException):
    """SIGTERM. Not an ``Exception``: nothing on the way (hypothesis included) may mistake
    it for a failure."""


_requested = False


def _on_sigterm(signum: int, frame: FrameType | None) -> None:
    global _requested
    if _requested:
        raise Terminated
    _requested = True


def check() -> None:
    """Raise :class:`Terminated` if a SIGTERM has come (a no-op everywhere else)."""
    if _requested:
        raise Terminated


@contextmanager
def sigterm_unwinds() -> Iterator[None]:
    """While a long command runs, SIGTERM ends it at its next :func:`check`."""
    global _requested
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _requested = False
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        _requested = False
