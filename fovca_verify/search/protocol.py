"""The falsifier protocol: what every search algorithm is, and the registry of them by name.

A :class:`Falsifier` has a ``name``, says whether it is ``resumable`` (checkpoints its state and
continues from it) and runs on an evaluator within a :class:`SearchContext`: the stop rules
(budget, first counterexample), the runner its tasks go to, and the progress, checkpoint and
resume hooks of a campaign. :data:`FALSIFIERS` is the one list the CLI's choices, the self-test
and ``verify`` read; a falsifier joins it with :func:`register`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any, Protocol

from ..errors import InputError, Ref
from ..files import JSONObject
from .evaluate import Evaluator
from .outcome import Checkpoint, Progress, Resume, SearchOutcome
from .tasks import InProcessRunner, TaskRunner

__all__ = [
    "FALSIFIERS",
    "Falsifier",
    "SearchContext",
    "get_falsifier",
    "register",
    "run_falsifier",
]


def _no_progress(outcome: SearchOutcome, budget: int) -> None:
    pass


def _no_checkpoint(outcome: SearchOutcome, state: JSONObject) -> None:
    pass


@dataclass(frozen=True)
class SearchContext:
    """How one search runs: its stop rules, its runner and a campaign's hooks.

    Attributes
    ----------
    budget, seed
        Simulations at most, and the seed every draw is a pure function of.
    stop_at_first
        Stop after the fold that found the first counterexample.
    runner
        Where tasks run (default: one after another in this process).
    progress
        Called after each fold with the outcome and the budget.
    checkpoint, resume
        Called after each fold with the outcome and the state to continue from; the
        ``(outcome, state)`` to continue from. Ignored by a falsifier that is not resumable.
    batch
        Points per generation or task, where the falsifier has one (None: its own default).
    """

    budget: int
    seed: int
    stop_at_first: bool = False
    runner: TaskRunner | None = None
    progress: Progress = _no_progress
    checkpoint: Checkpoint = _no_checkpoint
    resume: Resume | None = None
    batch: int | None = None

    def task_runner(self, evaluator: Evaluator) -> TaskRunner:
        """The runner of this search (the in-process one on ``evaluator`` unless given)."""
        return self.runner if self.runner is not None else InProcessRunner(evaluator)

    def done(self, outcome: SearchOutcome) -> bool:
        """Whether a stop rule says the search is over."""
        return outcome.simulations >= self.budget or (self.stop_at_first and outcome.found)


class Falsifier(Protocol):
    """A search for the point of lowest margin in the unit cube of the evaluator's space."""

    @property
    def name(self) -> str:
        """The name it is chosen by (``--method``) and that its outcome carries."""
        ...

    @property
    def resumable(self) -> bool:
        """Whether it checkpoints its state and continues from ``context.resume``."""
        ...

    def run(self, evaluator: Evaluator, context: SearchContext) -> SearchOutcome:
        """Search within ``context``'s budget; return what was found."""
        ...


FALSIFIERS: dict[str, Falsifier] = {}
"""Every falsifier by name, in the order the CLI lists them."""


def register(falsifier: Falsifier) -> Falsifier:
    """Add ``falsifier`` to :data:`FALSIFIERS` (a name may be registered once)."""
    if falsifier.name in FALSIFIERS:
        raise InputError(f"falsifier {falsifier.name!r}: already registered (once per name)")
    FALSIFIERS[falsifier.name] = falsifier
    return falsifier


def get_falsifier(method: str) -> Falsifier:
    """The registered falsifier ``method`` (an unknown name: one line naming the choices)."""
    if method not in FALSIFIERS:
        raise InputError(Ref("method"), f" {method!r}: choose from {', '.join(FALSIFIERS)}")
    return FALSIFIERS[method]


def run_falsifier(
    method: str,
    evaluator: Evaluator,
    budget: int,
    seed: int,
    **context: Any,
) -> SearchOutcome:
    """Run the falsifier ``method`` in ``SearchContext(budget, seed, **context)``, timing it.

    A falsifier that is not resumable is given no checkpoint and no resume: it runs from the
    start (for a seed, with the same result).
    """
    falsifier = get_falsifier(method)
    ctx = SearchContext(budget, seed, **context)
    if not falsifier.resumable:
        ctx = replace(ctx, checkpoint=_no_checkpoint, resume=None)
    start = time.perf_counter()
    outcome = falsifier.run(evaluator, ctx)
    outcome.elapsed = time.perf_counter() - start
    return outcome
