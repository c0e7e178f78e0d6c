"""Budgets by time (``--time SECONDS``): a short probe measures throughput, then a count.

A campaign's result must be a pure function of its configuration, so a time budget is turned
into a count before the campaign starts: :func:`budget_for_time` runs the campaign's own work
(its falsifier on its evaluator and pool) on a few simulations, doubling them until the probe
has run long enough to be timed, and picks the number of simulations that fits the time at
the measured rate. The campaign then runs exactly that count, records it, and ``--budget N``
replays it bit for bit, on any executor. The probe's own simulations are thrown away; its
time comes out of the budget. Shrinking, triage and the report of any findings come after the
search and on top of the time.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..controller import Controller
from ..errors import InputError
from ..search.evaluate import Evaluator
from ..search.protocol import run_falsifier
from ..search.spaces import SearchSpace
from .runner import EvalSpec, Pool, Runner

PROBE_SHARE = 0.05
"""The probe runs until it has used this share of the time (between the bounds below)."""
PROBE_MIN_S = 0.2
PROBE_MAX_S = 5.0


@dataclass(frozen=True)
class TimedBudget:
    """A time budget and the count it came to.

    Attributes
    ----------
    seconds
        The time asked for.
    budget
        The simulations chosen (what ``--budget`` replays).
    rate
        Simulations per second of the probe's last rounds (the slope of the last two).
    probe_simulations, probe_seconds
        What the probe ran, all rounds together.
    """

    seconds: float
    budget: int
    rate: float
    probe_simulations: int
    probe_seconds: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "seconds": self.seconds,
            "budget": self.budget,
            "simulations_per_second": self.rate,
            "probe_simulations": self.probe_simulations,
            "probe_seconds": self.probe_seconds,
        }


def check_seconds(seconds: float, option: str = "--time") -> float:
    """``seconds`` if it is a finite time > 0, else one :class:`InputError` line."""
    if not (isinstance(seconds, int | float) and math.isfinite(seconds) and seconds > 0):
        raise InputError(f"{option} {seconds!r}: must be a number of seconds > 0")
    return float(seconds)


def budget_for_time(
    seconds: float,
    measure: Callable[[int], object],
    share: float = 1.0,
    minimum: int = 1,
    maximum: int = 10**9,
) -> TimedBudget:
    """The number of simulations ``measure`` runs in ``seconds`` (times ``share``).

    Parameters
    ----------
    seconds
        The time to fill (the probe's time included).
    measure
        ``measure(n)`` runs ``n`` simulations of the real work (a falsifier on the campaign's
        evaluator and pool); it is called with 1, 2, 4, ... until one call has run for at
        least ``PROBE_SHARE * seconds`` (bounded by ``PROBE_MIN_S`` and ``PROBE_MAX_S``).
    share
        The share of the rest of the time that one campaign of several gets.
    minimum, maximum
        Bounds of the answer.
    """
    check_seconds(seconds)
    target = min(max(PROBE_SHARE * seconds, PROBE_MIN_S), PROBE_MAX_S)
    start = time.perf_counter()
    n, ran, previous = 1, 0, 0.0
    while True:
        tick = time.perf_counter()
        measure(n)
        elapsed = time.perf_counter() - tick
        ran += n
        if elapsed >= target or n >= maximum or time.perf_counter() - start >= seconds:
            break
        n, previous = 2 * n, elapsed
    rate = n / max(elapsed, 1e-9)
    if n > 1 and elapsed > previous:
        # the slope of the last two rounds leaves out a fixed cost per run (a pool's round
        # trips, a small first generation); trusted up to 4 times the plain rate
        rate = min((n - n // 2) / (elapsed - previous), 4.0 * rate)
    spent = time.perf_counter() - start
    left = max(seconds - spent, 0.0) * share
    budget = min(max(int(rate * left), minimum), maximum)
    return TimedBudget(seconds, budget, rate, ran, spent)


def campaign_probe(
    space: SearchSpace,
    controller: Controller,
    controller_spec: dict[str, Any] | None,
    property_name: str,
    method: str,
    seed: int,
    pool: Pool,
) -> Callable[[int], object]:
    """``measure(n)`` for :func:`budget_for_time`: the campaign's falsifier on ``n``
    simulations, on the campaign's pool (its outcome is thrown away)."""
    runner = Runner(EvalSpec(space, controller, property_name, controller_spec), pool)

    def measure(n: int) -> object:
        evaluator = Evaluator(space, controller, property_name)
        return run_falsifier(method, evaluator, n, seed, runner=runner)

    return measure
