"""The error family: every error fovca-verify raises for a user to read.

The ``fovca`` command catches :class:`FovcaError` and prints its message as one line, exit
code 2 — or exit code 3 for an :class:`EnvironmentFault` (the machine failed, not the user).
A message names the library's arguments (``param``, ``workers``); each mention is a
:class:`Ref`, so an interface can name them in its own spelling with :meth:`FovcaError.render`
(the CLI names its flags: ``--param``, ``--workers``). Each class keeps the builtin base its
callers have always caught (``ValueError`` for bad values, ``RuntimeError`` for a controller's
fault), so ``except ValueError`` still works.

Three exceptions stay outside the family on purpose, because none is the user's doing and
none may turn into an exit 2: ``symbolic.tools.ProofError`` (a proof step that did not go
through; the ledger records it as inconclusive), ``findings.triage.StalledError`` (the
integrator gave up; triage records it) and ``suite.plugin.CorpusReplayError`` (a failed
corpus test, shown by pytest).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = [
    "CampaignStateError",
    "ControllerError",
    "EnvironmentFault",
    "ExecutorError",
    "FovcaError",
    "InputError",
    "Ref",
]


@dataclass(frozen=True)
class Ref:
    """A mention of an argument inside an error's message, by its name in the library."""

    argument: str


class FovcaError(Exception):
    """The base of the family: a message of one line naming what is wrong and why.

    The message is ``parts``: text and :class:`Ref` mentions of arguments. ``str()`` names
    each argument as the library does; :meth:`render` names them in an interface's spelling.

    Examples
    --------
    >>> error = FovcaError(Ref("workers"), " 0: must be between 1 and 512")
    >>> str(error)
    'workers 0: must be between 1 and 512'
    >>> error.render(lambda name: "--" + name)
    '--workers 0: must be between 1 and 512'
    """

    def __init__(self, *parts: str | Ref) -> None:
        self.parts = parts
        super().__init__(self.render(lambda name: name))

    def __reduce__(self) -> tuple[type[FovcaError], tuple[str | Ref, ...]]:
        return (type(self), self.parts)  # picklable with its parts (a worker's error)

    def render(self, spell: Callable[[str], str]) -> str:
        """The message with each argument named by ``spell(name)``."""
        return "".join(spell(p.argument) if isinstance(p, Ref) else str(p) for p in self.parts)


class InputError(FovcaError, ValueError):
    """Bad usage or bad input: the message names the field (or flag), the value and the rule."""


class ControllerError(FovcaError, RuntimeError):
    """A controller raised or returned something that is not a valid ``Commands``."""


class CampaignStateError(FovcaError, ValueError):
    """A campaign's directory forbids the request: locked, another campaign's, no checkpoint."""


class ExecutorError(FovcaError, ValueError):
    """An executor cannot be parsed, started or reached, or lost a worker: one line, exit 2."""


class EnvironmentFault(FovcaError):  # noqa: N818 - the machine's fault, not an error of use
    """The environment failed under a run: disk full, output directory read-only or gone,
    scheduler or every worker lost, memory refused. One line, exit code 3.

    Not the user's input (so not a ``ValueError``): the same command succeeds once the
    machine is fixed. The message says what failed, what was kept and how to continue.

    Parameters
    ----------
    failed : str
        What failed, e.g. ``"disk full writing DIR/checkpoint.json"``.
    kept : str, optional
        What stays valid, e.g. ``"DIR/checkpoint.json at 1500 simulations"``.
    resumable : bool, optional
        Whether ``--resume DIR`` can continue (a checkpoint was written); None: not known
        where the fault was raised (the command decides).
    retry : bool, optional
        Whether the same command can succeed once the machine is fixed (default True); False
        for a request that can never fit (too much memory), so no command is suggested.
    """

    def __init__(
        self,
        failed: str,
        kept: str | None = None,
        resumable: bool | None = None,
        retry: bool = True,
    ) -> None:
        super().__init__(failed)
        self.failed = failed
        self.kept = kept
        self.resumable = resumable
        self.retry = retry

    def __reduce__(self) -> tuple[type[EnvironmentFault], tuple[Any, ...]]:
        return (type(self), (self.failed, self.kept, self.resumable, self.retry))

    def keeping(self, kept: str, resumable: bool) -> EnvironmentFault:
        """This fault, told what its campaign kept and whether it can be resumed."""
        return EnvironmentFault(self.failed, kept, resumable, self.retry)

    def __str__(self) -> str:
        return self.failed + (f"; kept: {self.kept}" if self.kept else "")
