"""The mutant table: how many simulations each falsifier needs to kill each planted fault.

For every mutant and falsifier, ``runs`` independent searches (on any executor: each is a
pure function of its seed) (seeds ``seed..seed+runs-1``,
by default ``0..runs-1``) stop at
their first counterexample or at ``budget``; the table gives the median number of simulations
to the first counterexample (a search that found nothing counts as more than the budget).

A kill is counted per tier (:mod:`fovca_verify.findings.triage`): *killed as simulated*
(forward Euler at ``dt``, what the search sees) and *confirmed real* when the same encounter is
violated in sampled data or in continuous time (:func:`~fovca_verify.findings.triage.confirm`).
A kill that is not confirmed is a time-step artefact of the search's model, not a detected
fault.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import closing
from dataclasses import dataclass

import numpy as np

from ..campaigns.runner import Pool
from ..files import JSONObject
from ..findings.triage import confirm
from ..model.mutants import MUTANTS, Mutant
from ..search.evaluate import Evaluator
from ..search.falsifiers import DEFAULT_FALSIFIER, run_falsifier
from ..search.spaces import mutant_space

__all__ = [
    "Kill",
    "MutantRow",
    "hunt",
    "hunt_named",
    "mutant_table",
    "table_markdown",
]


@dataclass(frozen=True)
class Kill:
    """One search's first counterexample: when, and in which tier it was confirmed real."""

    first: int | None
    """Simulations before the first counterexample (None: none within the budget)."""
    real_in: str | None = None
    """``"sampled_data"`` or ``"continuous"`` when confirmed real, else None."""


@dataclass(frozen=True)
class MutantRow:
    """One row of the mutant table: the hunts of one falsifier for one planted fault."""

    mutant: str
    property_name: str
    method: str
    runs: int
    budget: int
    hunts: tuple[Kill, ...]

    @property
    def first(self) -> tuple[int | None, ...]:
        return tuple(k.first for k in self.hunts)

    @property
    def kills(self) -> int:
        """Searches that found a counterexample as simulated."""
        return sum(k.first is not None for k in self.hunts)

    @property
    def confirmed(self) -> int:
        """Of those, the counterexamples confirmed real in sampled data or continuous time."""
        return sum(k.real_in is not None for k in self.hunts)

    @property
    def median(self) -> float | None:
        """Median simulations to a first counterexample; None when most runs found none."""
        values = sorted(np.inf if f is None else f + 1 for f in self.first)
        median = float(np.median(values))
        return None if not np.isfinite(median) else median

    def to_dict(self) -> JSONObject:
        return {
            "mutant": self.mutant,
            "property": self.property_name,
            "method": self.method,
            "kills": self.kills,
            "confirmed_real": self.confirmed,
            "runs": self.runs,
            "budget": self.budget,
            "median_simulations_to_first": self.median,
            "first_counterexample_at": list(self.first),
            "real_in": [k.real_in for k in self.hunts],
        }


def hunt(m: Mutant, method: str, budget: int, seed: int, confirm_kill: bool = True) -> Kill:
    """The first counterexample to ``m`` within ``budget`` and, with ``confirm_kill``, the
    tier in which it is real (:func:`~fovca_verify.findings.triage.confirm`)."""
    evaluator = Evaluator(mutant_space(m), m.law, m.breaks)
    outcome = run_falsifier(method, evaluator, budget, seed, stop_at_first=True)
    if outcome.first_counterexample_at is None or not confirm_kill:
        return Kill(outcome.first_counterexample_at)
    _, x, _ = outcome.counterexamples[0]
    scenario = evaluator.space.decode(x[None]).scenario(0)
    return Kill(outcome.first_counterexample_at, confirm(scenario, m.law, m.breaks))


def hunt_named(name: str, method: str, budget: int, seed: int) -> Kill:
    """:func:`hunt` of the mutant called ``name`` (what a worker runs: a name pickles small)."""
    return hunt(MUTANTS[name], method, budget, seed)


def mutant_table(
    methods: list[str],
    runs: int,
    budget: int,
    names: list[str] | None = None,
    seed: int = 0,
    pool: Pool | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[MutantRow]:
    """The table's rows: ``runs`` hunts (seeds ``seed..``) per mutant and falsifier.

    Each hunt is a pure function of (mutant, falsifier, budget, seed), so the hunts run on
    ``pool`` (default: this process) in any order and the table is the same on any executor.
    ``progress(done, total)`` is told after every hunt.
    """
    cells = [(name, method) for name in names or list(MUTANTS) for method in methods]
    calls = [(name, method, budget, s) for name, method in cells for s in range(seed, seed + runs)]
    kills: list[Kill] = []
    with closing((pool or Pool()).map(hunt_named, calls)) as results:
        for kill in results:
            kills.append(kill)
            if progress is not None:
                progress(len(kills), len(calls))
    return [
        MutantRow(name, MUTANTS[name].breaks, method, runs, budget,
                  tuple(kills[c * runs : (c + 1) * runs]))
        for c, (name, method) in enumerate(cells)
    ]  # fmt: skip


def table_markdown(rows: list[MutantRow], default: str = DEFAULT_FALSIFIER) -> str:
    methods = list(dict.fromkeys(r.method for r in rows))
    by = {(r.mutant, r.method): r for r in rows}
    head = ["mutant", "property", *[f"{m} (median sims, kills, real)" for m in methods]]
    if "random" in methods and default in methods:
        head.append(f"random / {default}")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for mutant in dict.fromkeys(r.mutant for r in rows):
        cells = [mutant, by[(mutant, methods[0])].property_name]
        for method in methods:
            r = by[(mutant, method)]
            median = f"{r.median:.0f}" if r.median is not None else f"> {r.budget}"
            cells.append(f"{median} ({r.kills}/{r.runs}, real {r.confirmed}/{r.runs})")
        if "random" in methods and default in methods:
            rand, best = by[(mutant, "random")].median, by[(mutant, default)].median
            if best is None:
                cells.append("—")
            elif rand is None:
                cells.append(f"> {by[(mutant, 'random')].budget / best:.0f}x")
            else:
                cells.append(f"{rand / best:.1f}x")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
