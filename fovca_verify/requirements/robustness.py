"""Discrete-time quantitative semantics of STL over a batch of runs, as rtamt's offline monitor.

:func:`robustness_signal` evaluates a formula (:class:`~.stl.Node`) on arrays ``(B, T)``, one
row per run, every operator over the whole batch at once: numpy for the pointwise and the
unbounded operators, compiled loops for the windowed ones (a sliding minimum or maximum by the
van Herk / Gil-Werman scheme, three passes whatever the window's length) and for ``until``
and ``since``. The
value at a sample is exactly what rtamt's discrete-time offline interpreter
(``rtamt.semantics.stl.discrete_time.offline``) gives — the same minima, maxima and
differences, so equal to rounding (a differential test holds the two together):

* a predicate ``x >= c`` is ``x - c`` (``>`` too), ``x <= c`` is ``c - x`` (``<`` too),
  ``x == c`` is ``-|x - c|``, ``x !== c`` is ``|x - c|``; ``not`` negates, ``and``/``or`` are
  min/max, ``implies`` is ``max(-a, b)``, ``iff`` ``-|a - b|``, ``xor`` ``|a - b|``;
* ``always``/``eventually`` (``[a:b]``: over samples ``t+a .. t+b``) look forward to the end
  of the run, past which ``always`` sees ``+inf`` and ``eventually`` ``-inf``;
  ``historically``/``once`` look back (``t-b .. t-a``) and see the same before the start;
* ``phi until[a:b] psi`` is the max over ``d`` in ``[a, b]`` of ``min(psi(t+d),
  min phi(t .. t+d-1))``; ``since`` the same backwards;
* ``prev``/``next`` shift by one sample (``+inf`` at the edge; ``-inf`` for the strong
  forms); ``rise`` is ``min(-phi(t-1), phi(t))``, ``fall`` ``min(phi(t-1), -phi(t))``.

Runs of different lengths share a batch: run ``b`` has ``lengths[b]`` samples, and before a
forward-looking operator its operand is set to that operator's neutral value past the run's
end, so each row is evaluated as a trace of its own length. The spec's robustness is the
value at time 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np
from numba import njit

from ..engines.reference import Trace
from ..model.geometry import Array
from .signals import Signals, signals_from_trace
from .stl import Node, Spec, SpecError, steps_of

__all__ = ["robustness", "robustness_signal", "trace_robustness"]

_INF = np.inf
_BLOCK_BYTES = 256 * 1024
"""The size of one signal of a block of runs evaluated together (its temporaries stay in the
cache, and a batch's many do not churn the allocator)."""


def _shift(x: Array, by: int, fill: float) -> Array:
    """``y[t] = x[t - by]`` (``by > 0``: later; ``by < 0``: earlier), ``fill`` off the edge."""
    out = np.full_like(x, fill)
    if by > 0:
        out[:, by:] = x[:, :-by]
    elif by < 0:
        out[:, :by] = x[:, -by:]
    else:
        out[:] = x
    return out


@njit(cache=True, inline="always")
def _worse(a: float, b: float, minimum: bool) -> float:  # pragma: no cover - compiled
    """``numpy.minimum(a, b)`` (``minimum``) or ``numpy.maximum``: a NaN wins, as in numpy."""
    if minimum:
        return a if a <= b or a != a else b
    return a if a >= b or a != a else b


@njit(cache=True)
def _sliding(
    x: Array, offset: int, width: int, minimum: bool, identity: float
) -> Array:  # pragma: no cover - compiled
    """``y[t] = min`` (``minimum``, else ``max``) ``of x[t + offset : t + offset + width]``,
    ``identity`` off the edges.

    van Herk / Gil-Werman: prefix and suffix reductions inside blocks of ``width`` samples
    of the shifted row ``z[s] = x[s + offset]``; a window covers the end of one block and the
    start of the next, so three passes whatever the window's length.
    """
    batch, length = x.shape
    blocks = -(-(length + width - 1) // width)
    z = np.empty(blocks * width)
    prefix, suffix = np.empty_like(z), np.empty_like(z)
    out = np.empty_like(x)
    for r in range(batch):
        for s in range(z.shape[0]):
            k = s + offset
            z[s] = x[r, k] if 0 <= k < length else identity
        for start in range(0, z.shape[0], width):
            prefix[start] = z[start]
            for s in range(start + 1, start + width):
                prefix[s] = _worse(prefix[s - 1], z[s], minimum)
            last = start + width - 1
            suffix[last] = z[last]
            for s in range(last - 1, start - 1, -1):
                suffix[s] = _worse(suffix[s + 1], z[s], minimum)
        for t in range(length):
            out[r, t] = _worse(suffix[t], prefix[t + width - 1], minimum)
    return out


@njit(cache=True)
def _until(
    left: Array, right: Array, a: int, b: int, bounded: bool, forward: bool
) -> Array:  # pragma: no cover - compiled
    """``until`` (``forward``) or ``since`` over rows, bounded to ``[a, b]`` or not."""
    batch, length = left.shape
    out = np.empty_like(left)
    for r in range(batch):
        if not bounded:
            carry = -np.inf
            for s in range(length):
                t = length - 1 - s if forward else s
                carry = max(min(left[r, t], carry), right[r, t])
                out[r, t] = carry
            continue
        for t in range(length):
            run, best = np.inf, -np.inf
            for d in range(b + 1):
                k = t + d if forward else t - d
                if k >= length or k < 0:
                    break
                if d >= a:
                    best = max(best, min(run, right[r, k]))
                run = min(run, left[r, k])
            out[r, t] = best
    return out


_POINTWISE: dict[str, Callable[..., Array]] = {
    "abs": np.abs, "sqrt": np.sqrt, "exp": np.exp, "not": np.negative,
    "add": np.add, "sub": np.subtract, "mul": np.multiply, "div": np.divide, "pow": np.power,
    "and": np.minimum, "or": np.maximum,
    "implies": lambda x, y: np.maximum(-x, y),
    "iff": lambda x, y: -np.abs(x - y),
    "xor": lambda x, y: np.abs(x - y),
}  # fmt: skip
_PREDICATES: dict[str, Callable[[Array | float, Array | float], Array | float]] = {
    ">=": lambda x, c: x - c, ">": lambda x, c: x - c,
    "<=": lambda x, c: c - x, "<": lambda x, c: c - x,
    "==": lambda x, c: -np.abs(x - c), "!==": lambda x, c: np.abs(x - c),
}  # fmt: skip


class _Evaluator:
    def __init__(self, values: Mapping[str, Array], lengths: Array, dt: float, text: str):
        self.values, self.dt, self.text = values, dt, text
        first = next(iter(values.values()), None)
        width = int(np.max(lengths)) if first is None else int(np.shape(first)[1])
        self.shape = (len(lengths), width)
        self.beyond = np.arange(width)[None, :] >= np.asarray(lengths)[:, None]
        self.ragged = bool(self.beyond.any())

    def past_end(self, x: Array, fill: float) -> Array:
        """``x`` with every sample past its run's end set to ``fill`` (``x`` itself if every
        run fills the batch's width)."""
        return np.where(self.beyond, fill, x) if self.ragged else x

    def operand(self, node: Node) -> Array | float:
        """A predicate's operand: a constant as a number (numpy broadcasts it), else its
        signal."""
        return float(node.value or 0.0) if node.op == "const" else self(node)

    def at_start(self, node: Node) -> Array:
        """The robustness at time 0 only, ``(B,)``: of an ``always`` or ``eventually`` the
        minimum or maximum of its operand over its window, one reduction (the same values as
        the whole signal's first column)."""
        if node.op not in ("always", "eventually"):
            return self(node)[:, 0]
        minimum = node.op == "always"
        identity = _INF if minimum else -_INF
        x = self.past_end(self(node.children[0]), identity)
        span = self.window(node)
        a, b = (0, x.shape[1] - 1) if span is None else span
        window = x[:, a : b + 1]
        if window.shape[1] == 0:  # the window lies past every run's end
            return np.full(x.shape[0], identity)
        out: Array = (np.min if minimum else np.max)(window, axis=1)
        return out

    def __call__(self, node: Node) -> Array:
        op, kids = node.op, node.children
        if op == "var":
            if node.name not in self.values:
                raise SpecError(f"spec {self.text!r:.120}: signal {node.name!r} not given")
            return np.asarray(self.values[str(node.name)], dtype=np.float64)
        if op == "const":
            return np.full(self.shape, float(node.value or 0.0))
        if op == "pred":
            left, right = kids  # a constant as a number, unless both are (then one array)
            x = self(left) if right.op == "const" else self.operand(left)
            return np.asarray(_PREDICATES[str(node.comparison)](x, self.operand(right)))
        if op in _POINTWISE:
            return _POINTWISE[op](*(self(k) for k in kids))
        if op in ("until", "since"):
            return self.binary_temporal(node)
        return self.unary_temporal(node)

    def window(self, node: Node) -> tuple[int, int] | None:
        return None if node.bounds is None else steps_of(node.bounds, self.dt, self.text)

    def unary_temporal(self, node: Node) -> Array:
        op, x = node.op, self(node.children[0])
        if op in ("prev", "sprev"):
            return _shift(x, 1, _INF if op == "prev" else -_INF)
        if op in ("rise", "fall"):
            before = _shift(x, 1, -_INF if op == "rise" else _INF)
            return np.minimum(-before, x) if op == "rise" else np.minimum(before, -x)
        if op in ("next", "snext"):
            fill = _INF if op == "next" else -_INF
            return _shift(self.past_end(x, fill), -1, fill)
        minimum = op in ("always", "historically")
        ufunc, identity = (np.minimum, _INF) if minimum else (np.maximum, -_INF)
        future = op in ("always", "eventually")
        if future:
            x = self.past_end(x, identity)
        span = self.window(node)
        if span is None:
            if future:
                return ufunc.accumulate(x[:, ::-1], axis=1)[:, ::-1]
            return ufunc.accumulate(x, axis=1)
        a, b = span
        return _sliding(np.ascontiguousarray(x), a if future else -b, b - a + 1, minimum,
                        identity)  # fmt: skip

    def binary_temporal(self, node: Node) -> Array:
        left, right = self(node.children[0]), self(node.children[1])
        forward = node.op == "until"
        if forward:
            left, right = self.past_end(left, _INF), self.past_end(right, -_INF)
        span = self.window(node)
        a, b = (0, 0) if span is None else span
        return _until(np.ascontiguousarray(left), np.ascontiguousarray(right), a, b,
                      span is not None, forward)  # fmt: skip


def robustness_signal(
    formula: Node, values: Mapping[str, Array], lengths: Array, dt: float, text: str = ""
) -> Array:
    """The robustness of ``formula`` at every sample, ``(B, T)``.

    Parameters
    ----------
    formula : Node
        The formula (:attr:`~.stl.Spec.formula`).
    values : mapping of str to Array
        Each signal the formula reads, ``(B, T)``.
    lengths : Array
        Samples of each run, ``(B,)``, at most ``T``; values past them are ignored.
    dt : float
        The sampling period in seconds (the time bounds' unit of count).
    """
    with np.errstate(all="ignore"):
        return _Evaluator(values, np.asarray(lengths), dt, text)(formula)


def robustness(spec: Spec, signals: Signals, rows: int | None = None) -> Array:
    """The robustness of ``spec`` for every run of ``signals`` (its value at time 0), ``(B,)``.

    Negative: the run violates the spec. A bound that is not a whole number of samples, or a
    signal that names an aircraft outside the fleet, is a :class:`~.stl.SpecError`. The runs
    are evaluated ``rows`` at a time (default: as many as keep one signal within 256 KiB);
    the values do not depend on it.
    """
    spec.check_dt(signals.dt)
    spec.check_fleet(signals.n_aircraft)
    values = {name: signals[name] for name in spec.signals}
    lengths = np.asarray(signals.lengths)
    out = np.empty(len(lengths))
    rows = max(1, _BLOCK_BYTES // (8 * signals.width)) if rows is None else rows
    with np.errstate(all="ignore"):
        for start in range(0, len(lengths), rows):  # rows are independent: a block at a time
            block = slice(start, start + rows)
            evaluator = _Evaluator({name: x[block] for name, x in values.items()},
                                   lengths[block], signals.dt, spec.text)  # fmt: skip
            out[block] = evaluator.at_start(spec.formula)
    return out


def trace_robustness(spec: Spec, trace: Trace) -> float:
    """The robustness of ``spec`` on one generic-engine trace; NaN for a non-finite run (its
    margins are undefined, a numerical fault, as for the built-in properties)."""
    if trace.status == "nonfinite":
        return math.nan
    return float(robustness(spec, signals_from_trace(trace, spec.signals))[0])
