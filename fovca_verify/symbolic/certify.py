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
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TypeVar

from flint import arb

from .checker import exact_ball

__all__ = [
    "BallFunction",
    "Box",
    "Enclosure",
    "ExactBox",
    "Node",
    "Proof",
    "T",
    "ball",
    "certify_sign",
    "end_boxes",
    "exact_lower",
    "lower_float",
    "minimize",
    "probe_points",
    "prove_positive",
    "upper_float",
]

T = TypeVar("T", float, Fraction)
Box = tuple[tuple[float, float], ...]
ExactBox = tuple[tuple[Fraction, Fraction], ...]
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


def probe_points(box: Sequence[tuple[T, T]], whole: Sequence[int]) -> Iterator[list[T]]:
    """The midpoint in the split dimensions, each end of the ``whole`` ones (where a function
    linear in them takes its extremes)."""
    for corner in itertools.product(*[(0, 1)] * len(whole)):
        point = [(lo + hi) / 2 for lo, hi in box]
        for d, end in zip(whole, corner, strict=True):
            point[d] = box[d][end]
        yield point


def end_boxes(box: ExactBox, whole: Sequence[int]) -> Iterator[ExactBox]:
    """``box`` with each ``whole`` dimension collapsed to one of its ends, every way."""
    for corner in itertools.product(*[(0, 1)] * len(whole)):
        out = list(box)
        for d, end in zip(whole, corner, strict=True):
            out[d] = (box[d][end], box[d][end])
        yield tuple(out)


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
        value = f(balls)
        # Undefined (NaN) or unbounded on part of the box: no bound at all, so split it.
        low = lower_float(value) if value.is_finite() else -math.inf
        heapq.heappush(heap, (low, counter, b))

    whole = [d for d in range(len(box)) if d not in dims]

    def probe(b: Box) -> bool:
        """Probe the :func:`probe_points`; False if ``f`` is undefined at a feasible one."""
        nonlocal best_upper, best_point
        for point in probe_points(b, whole):
            balls = [arb(x) for x in point]
            if constraint is not None and not constraint(balls) >= 0:
                continue
            ball_value = f(balls)
            if not ball_value.is_finite():
                return False
            value = upper_float(ball_value)
            if value < best_upper:
                best_upper, best_point = value, tuple(point)
        return True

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
        tiny = all(b[d][1] - b[d][0] <= 1e-12 * widths[d] for d in dims)
        if boxes >= max_boxes or (low == -math.inf and tiny):
            return Enclosure(-math.inf, best_upper, best_point, boxes, discarded, False)
        heapq.heappop(heap)
        if not probe(b):  # undefined at a point of the domain: nothing to certify
            return Enclosure(-math.inf, best_upper, best_point, boxes, discarded, False)
        for child in _split(b, dims, widths):
            push(child)
    # Every box was discarded: the constrained set is empty.
    return Enclosure(math.inf, best_upper, best_point, boxes, discarded, True)


# -- proving positivity, with the tree as a certificate ------------------------------------------


def exact_lower(value: arb) -> Fraction:
    """The exact rational of the lower end of a finite ball."""
    mantissa, exponent = value.lower().man_exp()
    return Fraction(int(mantissa)) * Fraction(2) ** int(exponent)


@dataclass
class Node:
    """A box of the bisection tree: a leaf (``lower`` or ``infeasible``), open, or split."""

    box: ExactBox
    lower: Fraction | None = None
    infeasible: bool = False
    split: tuple[int, Fraction] | None = None
    children: list[Node] = field(default_factory=list)


@dataclass(frozen=True)
class Proof:
    """Result of :func:`prove_positive`.

    ``outcome`` is ``"proved"`` (every leaf has a bound ``> 0`` or is infeasible),
    ``"refuted"`` (``point`` is feasible and ``f(point) <= 0``, both certain in arb),
    ``"undefined"`` (``f`` is NaN or infinite at the feasible ``point``) or ``"exhausted"``
    (the budget ran out; ``lower`` is the least bound of the boxes reached).
    """

    outcome: str
    tree: Node
    lower: float
    upper: float
    point: tuple[Fraction, ...] | None
    boxes: int


def prove_positive(
    f: BallFunction,
    box: ExactBox,
    *,
    constraint: BallFunction | None = None,
    split: Sequence[int] | None = None,
    max_boxes: int = 20_000,
) -> Proof:
    """Bisect ``box`` until ``f > 0`` holds on every box that meets ``{constraint >= 0}``.

    Best first (least lower bound first), so a point with ``f <= 0`` is met early. Endpoints
    are exact rationals and every split is at the exact midpoint, so the leaves tile ``box``.
    A ball that is NaN or unbounded (``f`` undefined on part of the box) gives no bound: the
    box is split, and a probe point where ``f`` is undefined is never a leaf.
    """
    dims = list(range(len(box))) if split is None else list(split)
    whole = [d for d in range(len(box)) if d not in dims]
    widths = [hi - lo or Fraction(1) for lo, hi in box]
    root = Node(box)
    heap: list[tuple[float, int, Node]] = []
    boxes, best_upper, least = 0, math.inf, math.inf

    def balls(b: Sequence[tuple[Fraction, Fraction]]) -> list[arb]:
        return [exact_ball(lo).union(exact_ball(hi)) for lo, hi in b]

    def push(node: Node) -> None:
        nonlocal boxes, least
        boxes += 1
        if constraint is not None and constraint(balls(node.box)) < 0:
            node.infeasible = True
            return
        # f is affine in the whole dimensions (the caller's promise, checked by the checker):
        # its bound is the least over their ends, as tight as the split dimensions allow.
        values = [f(balls(b)) for b in end_boxes(node.box, whole)]
        finite = all(v.is_finite() for v in values)
        low = min(exact_lower(v) for v in values) if finite else None
        if low is not None and low > 0:
            node.lower = low
            least = min(least, float(low))
            return
        heapq.heappush(heap, (-math.inf if low is None else float(low), boxes, node))

    def probe(node: Node) -> tuple[str, tuple[Fraction, ...]] | None:
        """A feasible probe point where ``f <= 0`` or ``f`` is undefined; records the least
        value found."""
        nonlocal best_upper
        for point in probe_points(node.box, whole):
            x = balls([(p, p) for p in point])
            if constraint is not None and not constraint(x) >= 0:
                continue
            value = f(x)
            if not value.is_finite():
                return "undefined", tuple(point)
            best_upper = min(best_upper, upper_float(value))
            if value <= 0:
                return "refuted", tuple(point)
        return None

    push(root)
    if not root.infeasible and (found := probe(root)) is not None:  # also an upper bound
        return Proof(found[0], root, -math.inf, best_upper, found[1], boxes)
    while heap:
        if boxes >= max_boxes:
            low = min(least, heap[0][0])
            return Proof("exhausted", root, low, best_upper, None, boxes)
        _, _, node = heapq.heappop(heap)
        found = probe(node)
        if found is not None:
            return Proof(found[0], root, -math.inf, best_upper, found[1], boxes)
        if not dims:  # nothing left to split
            return Proof("exhausted", root, -math.inf, best_upper, None, boxes)
        k = max(dims, key=lambda d: (node.box[d][1] - node.box[d][0]) / widths[d])
        lo, hi = node.box[k]
        at = (lo + hi) / 2
        node.split = (k, at)
        for half in ((lo, at), (at, hi)):
            child = Node((*node.box[:k], half, *node.box[k + 1 :]))
            node.children.append(child)
            push(child)
    return Proof("proved", root, least, best_upper, None, boxes)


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
