"""How hard the pytest suite searches: simulations per property, by count, by time or by default.

The suite's result must be a function of its count (so that a run can be replayed), so a
time is turned into a count before the first property runs, as ``fovca fuzz --time`` does
(:func:`~fovca_verify.campaigns.timebudget.budget_for_time`: a short probe of the campaign's
own falsifier on the controller under test). With neither ``--fovca-examples`` nor
``--fovca-time`` the suite fills :data:`DEFAULT_SECONDS` at the measured throughput, never
fewer than :data:`FLOOR` simulations per property (a search about as long as the shortest
``fovca fuzz`` campaign that finds the planted faults of the examples) nor more than
:data:`CAP`, fuzz's default budget.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..campaigns.runner import Pool
from ..campaigns.timebudget import budget_for_time, campaign_probe
from ..engines.properties import PROPERTIES
from ..model.law import Controller
from ..search.spaces import SearchSpace

__all__ = [
    "CAP",
    "DEFAULT_SECONDS",
    "FLOOR",
    "Strength",
    "suite_strength",
]

DEFAULT_SECONDS = 240.0
"""The whole suite's search time by default (the probe included; shrinking, triage and the
reports of findings come on top)."""
FLOOR = 300
"""Simulations per property at the least, by default (``--fovca-examples`` may ask fewer)."""
CAP = 10_000
"""Simulations per property at the most, by default: ``fovca fuzz``'s default budget."""


@dataclass(frozen=True)
class Strength:
    """Simulations per property and how they were chosen.

    Attributes
    ----------
    budget
        Simulations per property.
    how
        ``"count"`` (``--fovca-examples``), ``"time"`` (``--fovca-time``) or ``"default"``.
    seconds
        The time the count was chosen to fill (None for a count).
    rate
        Simulations per second the probe measured (None for a count).
    """

    budget: int
    how: str
    seconds: float | None = None
    rate: float | None = None

    def describe(self) -> str:
        """One line for the terminal summary: the strength and how to replay it."""
        if self.how == "count":
            return f"--fovca-examples {self.budget}: {self.budget} simulations per property"
        assert self.rate is not None and self.seconds is not None
        chosen = "--fovca-time" if self.how == "time" else "by default:"
        bounds = f", within [{FLOOR}, {CAP}]" if self.how == "default" else ""
        return (
            f"{chosen} {self.seconds:g} s at {self.rate:.3g} simulations/s measured{bounds} -> "
            f"{self.budget} simulations per property (--fovca-examples {self.budget} replays it)"
        )


def suite_strength(
    space: SearchSpace,
    controller: Controller,
    spec: dict[str, Any],
    method: str,
    examples: int | None = None,
    seconds: float | None = None,
    campaigns: int = len(PROPERTIES),
) -> Strength:
    """The suite's :class:`Strength`: ``examples`` if given, else what ``seconds`` (default
    :data:`DEFAULT_SECONDS`, then within ``[FLOOR, CAP]``) fits for all properties at the
    throughput of a probe of ``method`` on ``controller`` over ``space``, shared by
    ``campaigns`` campaigns (one per property; one more for a user's requirement)."""
    if examples is not None:
        return Strength(int(examples), "count")
    how = "default" if seconds is None else "time"
    total = DEFAULT_SECONDS if seconds is None else seconds
    measure = campaign_probe(space, controller, spec, "separation", method, 0, Pool())
    if how == "default":
        timed = budget_for_time(total, measure, 1.0 / campaigns, FLOOR, CAP)
    else:
        timed = budget_for_time(total, measure, 1.0 / campaigns)
    return Strength(timed.budget, how, total, timed.rate)
