"""What a search found: its best point and its counterexamples, folded in index order."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..files import JSONObject
from ..model.geometry import Array
from .evaluate import Evaluator, ranked

__all__ = [
    "Checkpoint",
    "Progress",
    "Resume",
    "SearchOutcome",
]


@dataclass
class SearchOutcome:
    """What a search found: its best point, and every counterexample (up to a cap)."""

    method: str
    seed: int
    simulations: int = 0
    best_margin: float = np.inf
    best_x: Array | None = None
    best_index: int | None = None
    first_counterexample_at: int | None = None
    counterexamples: list[tuple[int, Array, float]] = field(default_factory=list)
    history: list[tuple[int, float]] = field(default_factory=list)
    elapsed: float = 0.0
    violations: int = 0
    """Simulations whose margin broke the property (all of them, beyond the cap)."""
    numerical_faults: int = 0
    """Of those, the simulations that went non-finite (margin NaN)."""
    stopped: str | None = None
    """Why the search ended before its budget, when a library it drives failed (the
    library's own line): what it found stands, the rest of the budget is inconclusive."""
    found_by: str | None = None
    """The method whose batch held the first counterexample (a portfolio's member; else the
    falsifier's own name); None while nothing is found."""

    def record(
        self, evaluator: Evaluator, x: Array, margins: Array, cap: int = 5, by: str | None = None
    ) -> None:
        """Fold a batch whose first index is ``self.simulations`` (before this batch), made by
        the method ``by`` (default: :attr:`method`)."""
        start = self.simulations
        self.simulations += len(x)
        order = ranked(margins)  # a NaN margin (numerical fault) ranks below every other
        k = int(np.argmin(order))
        if order[k] < ranked(np.array([self.best_margin]))[0]:
            self.best_margin, self.best_x, self.best_index = (
                float(margins[k]),
                x[k].copy(),
                start + k,
            )
        violated = np.flatnonzero(evaluator.violated_mask(margins))
        self.violations += len(violated)
        self.numerical_faults += int(np.count_nonzero(np.isnan(margins)))
        for offset in violated:
            if self.first_counterexample_at is None:
                self.first_counterexample_at = start + int(offset)
                self.found_by = by or self.method
            if len(self.counterexamples) < cap:
                self.counterexamples.append(
                    (start + int(offset), x[offset].copy(), float(margins[offset]))
                )
        self.history.append((self.simulations, self.best_margin))

    @property
    def found(self) -> bool:
        return self.first_counterexample_at is not None

    def to_dict(self) -> JSONObject:
        """Everything needed to continue the fold (a checkpoint; floats round-trip exactly)."""
        return {
            "method": self.method,
            "seed": self.seed,
            "simulations": self.simulations,
            "best_margin": self.best_margin,
            "best_x": None if self.best_x is None else self.best_x.tolist(),
            "best_index": self.best_index,
            "first_counterexample_at": self.first_counterexample_at,
            "counterexamples": [[i, x.tolist(), m] for i, x, m in self.counterexamples],
            "history": [list(h) for h in self.history],
            "violations": self.violations,
            "numerical_faults": self.numerical_faults,
            "stopped": self.stopped,
            "found_by": self.found_by,
        }

    @classmethod
    def from_dict(cls, data: JSONObject) -> SearchOutcome:
        best_x = data["best_x"]
        return cls(
            method=data["method"],
            seed=data["seed"],
            simulations=data["simulations"],
            best_margin=float(data["best_margin"]),
            best_x=None if best_x is None else np.array(best_x, dtype=np.float64),
            best_index=data["best_index"],
            first_counterexample_at=data["first_counterexample_at"],
            counterexamples=[
                (int(i), np.array(x, dtype=np.float64), float(m))
                for i, x, m in data["counterexamples"]
            ],
            history=[(int(n), float(m)) for n, m in data["history"]],
            violations=data["violations"],
            numerical_faults=data.get("numerical_faults", 0),
            stopped=data.get("stopped"),
            found_by=data.get(
                "found_by", data["method"] if data["first_counterexample_at"] is not None else None
            ),  # a checkpoint from before found_by
        )


Progress = Callable[[SearchOutcome, int], None]
Checkpoint = Callable[[SearchOutcome, JSONObject], None]
"""Called after each fold with the outcome and the falsifier state to resume from."""
Resume = tuple[SearchOutcome, JSONObject]
