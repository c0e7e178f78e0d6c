"""Rigorous interval branch-and-bound with python-flint's arb balls.

:func:`minimize` encloses the infimum of a function over a box, optionally restricted to the
subset where a constraint is ``>= 0``. Every bound is computed with arb balls, whose radius
accounts for every rounding, so the returned ``lower`` is a certified lower bound of the
infimum over the whole (constrained) box; ``upper`` is the certified upper end of ``f`` at a
point certified to satisfy the constraint. Boxes are split by bisection, best first (smallest
lower bound first), and counted.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from flint import arb

Box = tuple[tuple[float, float], ...]
BallFunction = Callable[[Sequence[arb]], arb]


def ball(lo: float, hi: float) -> arb:
    """An arb ball that certainly contains the closed interval ``[lo, hi]``."""
    return arb(lo) if lo == hi else arb(lo).union(arb(hi))


def lower_float(x: arb) -> float:
    """A float ``<=`` every point of the ball (rounded down)."""
    return math.nextafter(float(x.lower()), -math.inf)


def upper_float(x: arb) -> float:
    """A float ``>=`` every point of the ball (rounded up)."""
    return math.nextafter(float(x.upper()), math.inf)


@dataclass(frozen=True)
class Enclosure:
    """Result of :func:`minimize`: ``lower <= inf f <= upper`` over the constrained box."""

    lower: float
    """Certified lower bound of the infimum (``-inf`` if the budget ran out first)."""
    upper: float
    """Certified upper bound: ``f`` at ``point``, a point that satisfies the constraint."""
    point: tuple[float, ...] | None
    boxes: int
    """Boxes evaluated (including those discarded as outside the constraint)."""
    discarded: int
    complete: bool
    """False when ``max_boxes`` ran out or a point below ``stop_below`` was found first."""

    def certifies_at_least(self, threshold: float) -> bool:
        return self.complete and self.lower >= threshold


def _split(box: Box, dims: Sequence[int], widths: Sequence[float]) -> tuple[Box, Box]:
    k = max(dims, key=lambda d: (box[d][1] - box[d][0]) / widths[d])
    lo, hi = box[k]
    mid = 0.5 * (lo + hi)
    left = (*box[:k], (lo, mid), *box[k + 1 :])
    right = (*box[:k], (mid, hi), *box[k + 1 :])
    return left, right


def minimize(
    f: BallFunction,
    box: Box,
    *,
    constraint: BallFunction | None = None,
    split: Sequence[int] | None = None,
    abs_tol: float = 1e-9,
    rel_tol: float = 1e-3,
    stop_below: float | None = None,
    target: float | None = None,
    max_boxes: int = 200_000,
) -> Enclosure:
    """Enclose ``inf { f(x) : x in box, constraint(x) >= 0 }`` by best-first branch-and-bound.

    ``split`` lists the dimensions that may be bisected (default: all); an unsplit dimension
    is carried as a whole interval, which is exact when ``f`` is monotone or linear in it, and
    feasible points are probed at both of its ends.
    Stops when the lowest open box cannot improve the best point by more than
    ``max(abs_tol, rel_tol |upper|)``, when a feasible point with ``f < stop_below`` is found,
    or after ``max_boxes`` evaluations. With ``target``, it also stops (complete) once every
    open box is certainly ``>= target`` and a quarter of the budget is spent (a twentieth if
    no feasible point has been found yet: a thin constrained set): the enclosure is then
    ``[lower, upper]`` with ``lower >= target`` but not tight.
    """
    dims = list(range(len(box))) if split is None else list(split)
    widths = [max(hi - lo, 1e-300) for lo, hi in box]
    counter = 0
    boxes = discarded = 0
    best_upper, best_point = math.inf, None
    heap: list[tuple[float, int, Box]] = []

    def push(b: Box) -> None:
        nonlocal boxes, discarded, counter
        boxes += 1
        balls = [ball(lo, hi) for lo, hi in b]
        if constraint is not None and constraint(balls) < 0:
            discarded += 1
            return
        counter += 1
        heapq.heappush(heap, (lower_float(f(balls)), counter, b))

    whole = [d for d in range(len(box)) if d not in dims]

    def probe(b: Box) -> None:
        # The midpoint in the split dimensions, each end of the whole ones (where a function
        # linear in them takes its extremes).
        nonlocal best_upper, best_point
        for corner in itertools.product(*[(0, 1)] * len(whole)):
            point = [0.5 * (lo + hi) for lo, hi in b]
            for d, end in zip(whole, corner, strict=True):
                point[d] = b[d][end]
            balls = [arb(x) for x in point]
            if constraint is not None and not constraint(balls) >= 0:
                continue
            value = upper_float(f(balls))
            if value < best_upper:
                best_upper, best_point = value, tuple(point)

    push(box)
    while heap:
        low, _, b = heap[0]
        gap = max(abs_tol, rel_tol * abs(best_upper)) if math.isfinite(best_upper) else 0.0
        if math.isfinite(best_upper) and low >= best_upper - gap:
            return Enclosure(low, best_upper, best_point, boxes, discarded, True)
        if (
            target is not None
            and low >= target
            and boxes >= max_boxes // (4 if math.isfinite(best_upper) else 20)
        ):
            return Enclosure(low, best_upper, best_point, boxes, discarded, True)
        if stop_below is not None and best_upper < stop_below:
            return Enclosure(low, best_upper, best_point, boxes, discarded, False)
        if boxes >= max_boxes:
            return Enclosure(-math.inf, best_upper, best_point, boxes, discarded, False)
        heapq.heappop(heap)
        probe(b)
        for child in _split(b, dims, widths):
            push(child)
    # Every box was discarded: the constrained set is empty.
    return Enclosure(math.inf, best_upper, best_point, boxes, discarded, True)


def certify_sign(expr: Callable[[int], arb], *, max_prec: int = 2048) -> int:
    """The certain sign (-1, 0 never, +1) of a number computed by ``expr(prec)`` in arb.

    Raises the working precision until the ball excludes 0; returns 0 only if it never does.
    """
    from flint import ctx

    saved = ctx.prec
    try:
        prec = 64
        while prec <= max_prec:
            ctx.prec = prec
            value = expr(prec)
            if value > 0:
                return 1
            if value < 0:
                return -1
            prec *= 2
        return 0
    finally:
        ctx.prec = saved
