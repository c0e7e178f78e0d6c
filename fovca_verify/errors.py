"""The error family: every error fovca-verify raises for a user to read.

The ``fovca`` command catches :class:`FovcaError` and prints its message as one line, exit
code 2. Each class keeps the builtin base its callers have always caught (``ValueError`` for
bad values, ``RuntimeError`` for a controller's fault), so ``except ValueError`` still works.

Three exceptions stay outside the family on purpose, because none is the user's doing and
none may turn into an exit 2: ``symbolic.tools.ProofError`` (a proof step that did not go
through; the ledger records it as inconclusive), ``findings.triage.StalledError`` (the
integrator gave up; triage records it) and ``suite.plugin.CorpusReplayError`` (a failed
corpus test, shown by pytest).
"""

from __future__ import annotations

__all__ = ["CampaignStateError", "ControllerError", "ExecutorError", "FovcaError", "InputError"]


class FovcaError(Exception):
    """The base of the family: a message of one line naming what is wrong and why."""


class InputError(FovcaError, ValueError):
    """Bad usage or bad input: the message names the field (or flag), the value and the rule."""


class ControllerError(FovcaError, RuntimeError):
    """A controller raised or returned something that is not a valid ``Commands``."""


class CampaignStateError(FovcaError, ValueError):
    """A campaign's directory forbids the request: locked, another campaign's, no checkpoint."""


class ExecutorError(FovcaError, ValueError):
    """An executor cannot be parsed, started or reached, or lost a worker: one line, exit 2."""
