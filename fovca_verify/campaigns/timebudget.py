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

from ..errors import InputError
from ..files import JSONObject
from ..model.law import Controller
from ..requirements.property import RequirementProperty
from ..search.evaluate import Evaluator
from ..search.protocol import run_falsifier
from ..search.spaces import SearchSpace
from .runner import EvalSpec, Pool, Runner

__all__ = [
    "ESTIMATE_PROBE_S",
    "LONG_S",
    "PROBE_MAX_S",
    "PROBE_MIN_S",
    "PROBE_SHARE",
    "Estimate",
    "TimedBudget",
    "budget_for_time",
    "campaign_probe",
    "check_seconds",
    "duration",
    "estimate_time",
    "probe_rate",
]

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

    def to_dict(self) -> JSONObject:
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
    rate, ran, spent = probe_rate(measure, target, maximum, seconds)
    left = max(seconds - spent, 0.0) * share
    budget = min(max(int(rate * left), minimum), maximum)
    return TimedBudget(seconds, budget, rate, ran, spent)


def probe_rate(
    measure: Callable[[int], object],
    target: float,
    maximum: int = 10**9,
    deadline: float = math.inf,
    slope: bool = True,
) -> tuple[float, int, float]:
    """Simulations per second of ``measure``: ``(rate, simulations run, seconds spent)``.

    ``measure(n)`` is called with 1, 2, 4, ... until one call has run for ``target`` seconds,
    ``n`` reaches ``maximum`` or the whole probe ``deadline`` seconds. The rate is the slope of
    the last two rounds (it leaves out a fixed cost per run: a pool's round trips, a small
    first generation), trusted up to 4 times the plain rate of the last round; with
    ``slope=False`` the plain rate (a whole campaign pays such costs too: an estimate).
    """
    start = time.perf_counter()
    n, ran, previous = 1, 0, 0.0
    while True:
        tick = time.perf_counter()
        measure(n)
        elapsed = time.perf_counter() - tick
        ran += n
        if elapsed >= target or n >= maximum or time.perf_counter() - start >= deadline:
            break
        n, previous = 2 * n, elapsed
    rate = n / max(elapsed, 1e-9)
    if slope and n > 1 and elapsed > previous:
        rate = min((n - n // 2) / (elapsed - previous), 4.0 * rate)
    return rate, ran, time.perf_counter() - start


ESTIMATE_PROBE_S = 3.0
"""How long the probe behind a time estimate runs, about (one round past it at most)."""
LONG_S = 600.0
"""An estimate above this is called long: the message suggests ``--time`` or the batched form."""


@dataclass(frozen=True)
class Estimate:
    """How long ``simulations`` will take at the ``rate`` a probe measured.

    Attributes
    ----------
    simulations
        The simulations the command will run.
    rate
        Simulations per second of the probe.
    probe_seconds
        What the probe took (its simulations are thrown away).
    """

    simulations: int
    rate: float
    probe_seconds: float
    seconds: float
    """The estimated time of the searches (shrinking, triage and reports come on top)."""

    @property
    def long(self) -> bool:
        return self.seconds > LONG_S


def estimate_time(
    measure: Callable[[int], object], simulations: int, probed: int | None = None
) -> Estimate:
    """:class:`Estimate` of ``simulations`` at the rate of a short probe of ``measure``, after
    one untimed run (a first call pays for compiling and starting workers; the campaign pays
    it once too, on top).

    ``probed`` is the number of the probe's simulations the work costs as much as (default
    ``simulations``: the work is made of runs like the probe's; a study whose longer runs
    have smaller budgets gives their equivalent).
    """
    equivalent = simulations if probed is None else probed
    start = time.perf_counter()
    measure(1)  # untimed: compiling, loading the kernel's cache, starting workers
    rate, _, _ = probe_rate(measure, ESTIMATE_PROBE_S, max(equivalent, 1), slope=False)
    spent = time.perf_counter() - start
    return Estimate(simulations, rate, spent, equivalent / max(rate, 1e-12))


def duration(seconds: float) -> str:
    """``seconds`` in words: ``45 s``, ``12 min``, ``2.5 h``."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def campaign_probe(
    space: SearchSpace,
    controller: Controller,
    controller_spec: JSONObject | None,
    property_name: str | RequirementProperty,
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
