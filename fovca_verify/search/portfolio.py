"""The ``auto`` falsifier: a space-filling first batch, then a portfolio sharing the budget.

``auto`` spends its budget in rounds, each one fold of simulations ``[k, k + n)``:

1. **A space-filling first batch**: a Latin hypercube (one point in each of ``n`` equal strata
   of every coordinate, the strata paired at random and jittered, from ``rng_for(seed, 2**62)``)
   carried through the cross-entropy method's opening Gaussian (mean 0.5, spread
   :attr:`Portfolio.spread`) and clipped to the cube, so part of it lies on the cube's faces;
   every other point then starts at the space's closest start (its gap coordinates at 0, see
   :attr:`~.spaces.SearchSpace.closest`), where a pair has the least room to turn away.
   It is drawn with numpy and the standard library, not ``scipy.stats.qmc``: importing
   ``scipy.stats`` costs more than a whole ``cem`` campaign of 3000 simulations
   (docs/fuzzing.md has the figures).
2. **Rounds of one member each**, chosen by a bandit on how fast each member has been improving
   the best margin per simulation (an exponentially smoothed gain, plus an exploration bonus for
   the members tried least): ``cem`` (its Gaussian, refitted as :class:`CrossEntropy` refits
   it), ``de`` (differential evolution, rand/1/bin, its population the shared archive of the
   best points found so far, so every member's best points are the others' parents) and
   ``random`` (uniform points, the baseline that keeps the search honest on a flat landscape).
3. **Restarts on a stall**: when :attr:`Portfolio.stall` rounds in a row improve nothing, the
   Gaussian restarts, alternately around the best point found (narrow) and over the whole
   cube (wide).

The ``hypothesis`` falsifier is not a member: its engine alone makes about a fourteenth of the
points per CPU second that the kernel evaluates in one batch (``benchmarks/hypothesis_speed.py``;
docs/fuzzing.md has the figures), so any share of the budget given to it would cost more time
than the rest of the search.

Every point is a pure function of ``(seed, index)`` and of the folds before it, folded in
index order, so the outcome does not depend on the pool; the state (the Gaussian, the archive,
the bandit's scores) is checkpointed after each fold and a campaign resumes from it. The
driver sends each round's source (the Gaussian, ``de``'s archive) and the workers draw its
points. The outcome's :attr:`~.outcome.SearchOutcome.found_by` names the member (or
``first-batch``) whose round held the first counterexample.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from statistics import NormalDist

import numpy as np

from ..errors import InputError
from ..files import JSONObject
from ..model.geometry import Array
from ..model.scenarios import rng_for
from .evaluate import Evaluator, ranked
from .falsifiers import CrossEntropy, Normal, run_points
from .outcome import SearchOutcome
from .protocol import SearchContext, register
from .tasks import UNIFORM, PointSource, Task, TaskRunner, margins_of, split

MEMBERS = ("cem", "de", "random")
"""The portfolio's members, in the order of their first rounds (and of ties)."""

FIRST = "first-batch"
"""The name the first batch's findings are credited to."""

DESIGN_STREAM = 2**62
"""The ``rng_for`` index the first batch's design is drawn from (beyond any budget: no
simulation has it)."""


def latin_hypercube(dim: int, n: int, seed: int) -> Array:
    """``n`` points of a Latin hypercube in ``[0, 1)^dim``, drawn from ``rng_for(seed, 2**62)``.

    Coordinate ``j`` of point ``i`` lies in stratum ``pi_j(i)`` of ``n`` equal strata, the
    permutations ``pi_j`` independent and uniform, the position in the stratum uniform:

    .. math::

        u_{ij} = \\frac{\\pi_j(i) + v_{ij}}{n}, \\qquad v_{ij} \\sim U[0, 1)
    """
    rng = rng_for(seed, DESIGN_STREAM)
    jitter = rng.random((n, dim))
    strata = np.argsort(rng.random((n, dim)), axis=0, kind="stable")
    return (strata + jitter) / n


def first_batch(dim: int, n: int, seed: int, spread: float, closest: tuple[int, ...] = ()) -> Array:
    """The first ``n`` points: a Latin hypercube through the Gaussian ``N(0.5, spread^2)``,
    every other point at the closest start.

    .. math::

        x_{ij} = \\begin{cases} 0 & i \\text{ odd and } j \\in C \\\\
        \\operatorname{clip}_{[0, 1]}\\left(0.5 + s\\,\\Phi^{-1}(u_{ij})\\right) & \\text{else}
        \\end{cases}

    with :math:`u` the :func:`latin_hypercube` of ``(dim, n, seed)``, :math:`s` ``spread`` and
    :math:`C` ``closest``.

    Parameters
    ----------
    dim, n
        The cube's dimension and the number of points.
    seed
        The search's seed: the design is drawn from ``rng_for(seed, 2**62)``.
    spread
        The Gaussian's standard deviation per coordinate (points are clipped to the cube).
    closest
        The coordinates of the space's initial gaps (:attr:`~.spaces.SearchSpace.closest`):
        0 on the odd points.
    """
    # bounded away from 0 and 1 so that the inverse is finite (u is 0 with probability 2**-53)
    u = np.clip(latin_hypercube(dim, n, seed), 2**-60, 1 - 2**-53)
    # the standard library's inverse normal (Wichura's AS241): no scipy.stats import
    inverse = NormalDist().inv_cdf
    z = np.array([inverse(float(v)) for v in u.ravel()]).reshape(u.shape)
    x = np.clip(0.5 + spread * z, 0.0, 1.0)
    x[1::2, list(closest)] = 0.0
    return x


def de_points(archive: Array, start: int, n: int, seed: int, cr: float = 0.9) -> Array:
    """``n`` trial points of differential evolution (rand/1/bin) on the ``archive``.

    Point ``k`` (the simulation index ``start + i``) takes its target ``archive[k % P]``; its
    three distinct parents ``a, b, c``, dithered weight ``F`` in [0.5, 1), forced coordinate
    ``j0`` and crossover draws ``r`` come from one ``rng_for(seed, k).random(D + 5)``: a pure
    function of ``(seed, k)`` and the archive (of ``P >= 3`` points). Trials are clipped to the
    cube.

    .. math::

        v = a + F\\,(b - c), \\qquad
        u_j = \\begin{cases} v_j & r_j < CR \\text{ or } j = j_0 \\\\ t_j & \\text{else}
        \\end{cases}
    """
    pop, dim = archive.shape
    k = np.arange(start, start + n)
    u = np.array([rng_for(seed, int(i)).random(dim + 5) for i in k]).reshape(n, dim + 5)
    # three distinct indices of the archive: each draw skips the ones drawn before it
    a = np.floor(u[:, 0] * pop).astype(int)
    b = np.floor(u[:, 1] * (pop - 1)).astype(int)
    b += b >= a
    c = np.floor(u[:, 2] * (pop - 2)).astype(int)
    low, high = np.minimum(a, b), np.maximum(a, b)
    c += c >= low
    c += c >= high
    weight = 0.5 + 0.5 * u[:, 3:4]
    mask = u[:, 5:] < cr
    mask[np.arange(n), np.floor(u[:, 4] * dim).astype(int)] = True
    trial = archive[a] + weight * (archive[b] - archive[c])
    return np.clip(np.where(mask, trial, archive[k % pop]), 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class Trials:
    """Point ``k`` is ``de``'s trial :func:`de_points` of ``(archive, seed, k)``, drawn by
    whoever evaluates it: the driver sends the archive, and the draws run in the workers."""

    archive: Array

    def evaluate(self, evaluator: Evaluator, task: Task) -> tuple[Array, Array]:
        x = de_points(self.archive, task.start, len(task), task.seed)
        return x, margins_of(evaluator, x)


@dataclass
class _State:
    """What a portfolio carries from one round to the next (its checkpoint, as JSON)."""

    mean: Array
    sigma: Array
    archive_x: Array
    archive_m: Array
    score: dict[str, float]
    pulls: dict[str, int]
    simulations_by: dict[str, int]
    stalled: int = 0
    restarts: int = 0

    def to_dict(self) -> JSONObject:
        return {
            "mean": self.mean.tolist(),
            "sigma": self.sigma.tolist(),
            "archive_x": self.archive_x.tolist(),
            "archive_m": self.archive_m.tolist(),
            "score": dict(self.score),
            "pulls": dict(self.pulls),
            "simulations_by": dict(self.simulations_by),
            "stalled": self.stalled,
            "restarts": self.restarts,
        }

    @classmethod
    def from_dict(cls, data: JSONObject, dim: int) -> _State:
        return cls(
            mean=np.array(data["mean"], dtype=np.float64),
            sigma=np.array(data["sigma"], dtype=np.float64),
            archive_x=np.array(data["archive_x"], dtype=np.float64).reshape(-1, dim),
            archive_m=np.array(data["archive_m"], dtype=np.float64),
            score={k: float(v) for k, v in data["score"].items()},
            pulls={k: int(v) for k, v in data["pulls"].items()},
            simulations_by={k: int(v) for k, v in data["simulations_by"].items()},
            stalled=int(data["stalled"]),
            restarts=int(data["restarts"]),
        )


@dataclass(frozen=True)
class Portfolio:
    """``auto``: a Latin hypercube first batch, then ``cem``, ``de`` and ``random`` sharing it.

    Attributes
    ----------
    first
        Points of the first batch (at most; at least 16 and at most an eighth of the budget,
        a power of two).
    batch
        Points per round (at most; at least 10 and at most a twentieth of the budget).
    spread
        The standard deviation of the first batch's Gaussian.
    archive
        The best points kept and shared (the parents of ``de``, the centre of a narrow restart).
    decay
        The weight of a member's past gains in its smoothed score.
    explore
        The weight of the bandit's exploration bonus.
    stall
        Rounds without an improvement that restart the Gaussian.
    """

    name: str = "auto"
    first: int = 64
    batch: int = 150
    spread: float = 0.5
    archive: int = 24
    decay: float = 0.5
    explore: float = 0.3
    stall: int = 4
    resumable: bool = True
    cem: CrossEntropy = field(default_factory=CrossEntropy)

    def __post_init__(self) -> None:
        rules = [
            ("first", self.first >= 16, "must be at least 16 (points of the first batch)"),
            ("batch", self.batch >= 1, "must be at least 1 (points per round)"),
            ("spread", 0 < self.spread < np.inf, "must be positive and finite"),
            ("archive", self.archive >= 3, "must be at least 3 (de's three parents)"),
            ("decay", 0 <= self.decay < 1, "must be in [0, 1)"),
            ("explore", 0 <= self.explore < np.inf, "must be >= 0 and finite"),
            ("stall", self.stall >= 1, "must be at least 1 (rounds)"),
        ]
        for name, holds, rule in rules:
            if not holds:
                raise InputError(f"Portfolio field {name}={getattr(self, name)!r}: {rule}")

    def sizes(self, budget: int, batch: int | None) -> tuple[int, int]:
        """The first batch's and a round's points for ``budget`` (``batch`` overrides)."""
        first = 2 ** int(np.log2(max(16, min(self.first, budget // 8))))
        per_round = max(10, min(batch or self.batch, budget // 20))
        return min(first, budget), per_round

    def run(self, evaluator: Evaluator, context: SearchContext) -> SearchOutcome:
        runner, budget, seed = context.task_runner(evaluator), context.budget, context.seed
        first, per_round = self.sizes(budget, context.batch)
        if context.resume:
            out, saved = context.resume
            state = _State.from_dict(saved, evaluator.dim)
        else:
            out = SearchOutcome(self.name, seed)
            x = first_batch(evaluator.dim, first, seed, self.spread, evaluator.space.closest)
            margins = run_points(evaluator, runner, out, x, by=FIRST)
            mean, sigma = np.full(evaluator.dim, 0.5), np.full(evaluator.dim, self.spread)
            mean, sigma = self.cem.refit(mean, sigma, x, margins)
            state = _State(mean, sigma, np.zeros((0, evaluator.dim)), np.zeros(0),
                           dict.fromkeys(MEMBERS, 0.0), dict.fromkeys(MEMBERS, 0),
                           {FIRST: len(x)})  # fmt: skip
            self._keep(state, x, margins)
            context.checkpoint(out, state.to_dict())
            context.progress(out, budget)
        while not context.done(out):
            member = self.choose(state)
            n = min(per_round, budget - out.simulations)
            before = float(ranked(np.array([out.best_margin]))[0])
            x, margins = self._round(member, state, evaluator, runner, out, n)
            self._learn(
                member, state, x, margins, before, float(ranked(np.array([out.best_margin]))[0])
            )
            context.checkpoint(out, state.to_dict())
            context.progress(out, budget)
        return out

    def choose(self, state: _State) -> str:
        """The member of the next round: each once in turn, then the best smoothed gain per
        simulation plus an exploration bonus (ties to the earlier member).

        .. math::

            a^* = \\arg\\max_a \\; \\frac{s_a}{\\max_b s_b} + c \\sqrt{\\frac{\\ln N}{n_a}}

        with :math:`s_a` the member's smoothed gain, :math:`n_a` its rounds, :math:`N` all
        rounds and :math:`c` :attr:`explore` (the first term is 0 while nothing improved).
        """
        for member in MEMBERS:
            if state.pulls[member] == 0:
                return member
        top = max(state.score.values())
        rounds = sum(state.pulls.values())

        def value(member: str) -> float:
            gain = state.score[member] / top if top > 0 else 0.0
            return gain + self.explore * float(np.sqrt(np.log(rounds) / state.pulls[member]))

        return max(MEMBERS, key=value)

    def _round(
        self,
        member: str,
        state: _State,
        evaluator: Evaluator,
        runner: TaskRunner,
        out: SearchOutcome,
        n: int,
    ) -> tuple[Array, Array]:
        """Evaluate ``n`` points of ``member`` as the next simulations, folded."""
        source: PointSource = Normal(state.mean, state.sigma)
        if member == "random":
            source = UNIFORM
        elif member == "de" and len(state.archive_x) >= 3:
            source = Trials(state.archive_x)
        start = out.simulations
        parts = split(start, start + n, runner.workers)
        results = list(runner.run([Task(a, b, out.seed, source) for a, b in parts]))
        x = np.concatenate([r.x for r in results])
        margins = np.concatenate([r.margins for r in results])
        evaluator.simulations += len(x)
        out.record(evaluator, x, margins, by=member)
        return x, margins

    def _keep(self, state: _State, x: Array, margins: Array) -> None:
        """Merge a round's points into the archive of the best (ties to the earlier point)."""
        all_x = np.concatenate([state.archive_x, x])
        all_m = np.concatenate([state.archive_m, ranked(margins)])
        best = np.argsort(all_m, kind="stable")[: self.archive]
        state.archive_x, state.archive_m = all_x[best], all_m[best]

    def _learn(
        self, member: str, state: _State, x: Array, margins: Array, before: float, after: float
    ) -> None:
        """Credit ``member`` with its gain per simulation; refit, keep, restart on a stall."""
        gain = max(0.0, before - after) / max(len(x), 1)
        state.score[member] = self.decay * state.score[member] + (1 - self.decay) * gain
        state.pulls[member] += 1
        state.simulations_by[member] = state.simulations_by.get(member, 0) + len(x)
        if member == "cem":
            state.mean, state.sigma = self.cem.refit(state.mean, state.sigma, x, margins)
        self._keep(state, x, margins)
        state.stalled = 0 if after < before else state.stalled + 1
        if state.stalled >= self.stall:
            state.stalled, state.restarts = 0, state.restarts + 1
            narrow = state.restarts % 2 == 1
            state.mean = state.archive_x[0].copy() if narrow else np.full(len(state.mean), 0.5)
            state.sigma = np.full(len(state.mean), 0.1 if narrow else self.spread)


register(Portfolio())

__all__ = [
    "DESIGN_STREAM",
    "FIRST",
    "MEMBERS",
    "Portfolio",
    "Trials",
    "_State",
    "de_points",
    "first_batch",
    "latin_hypercube",
]
