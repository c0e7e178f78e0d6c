"""STL specifications: rtamt's discrete-time syntax parsed into a small AST of our own.

rtamt (:mod:`rtamt`) is the parser: a spec is one formula of its discrete-time STL, over the
signals of :mod:`fovca_verify.requirements.signals`, e.g.
``always((gap >= 0.5) and (blind >= 0.5 implies eventually[0:2] (blind < 0.5)))``. Time
bounds are in seconds (``[0:2]``; rtamt's units ``s``, ``ms``, ``us``, ``ns`` may follow a
bound) and must be whole multiples of the run's ``dt``, checked by :meth:`Spec.check_dt`.

The AST (:class:`Node`) is what :mod:`fovca_verify.requirements.robustness` evaluates: rtamt's
node kinds with their children, constants, variable names and interval bounds (kept as exact
fractions of a second, as rtamt keeps them). Operators rtamt parses but whose discrete-time
offline semantics it does not give (``precedes``) are refused at parse time.
"""

from __future__ import annotations

import contextlib
import hashlib
import logging
import re
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from ..errors import InputError
from .signals import FLEET_SIGNALS, check_signal_names, is_signal_name

__all__ = [
    "Node",
    "Spec",
    "SpecError",
    "parse_spec",
    "rtamt_spec",
    "steps_of",
]

_UNITS = {"s": 1_000_000_000, "ms": 1_000_000, "us": 1_000, "ns": 1}  # rtamt's, in ns

_KINDS = {
    "Variable": "var", "Constant": "const", "Abs": "abs", "Sqrt": "sqrt", "Exp": "exp",
    "Pow": "pow", "Addition": "add", "Subtraction": "sub", "Multiplication": "mul",
    "Division": "div", "Predicate": "pred", "Neg": "not", "Conjunction": "and",
    "Disjunction": "or", "Implies": "implies", "Iff": "iff", "Xor": "xor", "Always": "always",
    "Eventually": "eventually", "Once": "once", "Historically": "historically",
    "Until": "until", "Since": "since", "Rise": "rise", "Fall": "fall", "Previous": "prev",
    "StrongPrevious": "sprev", "Next": "next", "StrongNext": "snext",
    "TimedAlways": "always", "TimedEventually": "eventually", "TimedOnce": "once",
    "TimedHistorically": "historically", "TimedUntil": "until", "TimedSince": "since",
}  # fmt: skip
"""rtamt's node class names -> our operator names (a timed one carries its bounds)."""
_ARITY = {"not": 1, "abs": 1, "sqrt": 1, "exp": 1, "always": 1, "eventually": 1, "once": 1,
          "historically": 1, "rise": 1, "fall": 1, "prev": 1, "sprev": 1, "next": 1,
          "snext": 1}  # fmt: skip
_COMPARISONS = {0: "<", 1: "<=", 2: "==", 3: "!==", 4: ">", 5: ">="}
"""rtamt's comparison operators by their enumeration value (what its interpreter compares)."""


class SpecError(InputError):
    """A spec that does not parse, names an unknown signal or has a bound off the time grid."""


@dataclass(frozen=True)
class Node:
    """One node of a formula.

    ``op`` is one of the operators of :data:`_KINDS` (``var``, ``const``, ``pred``, ``and``,
    ``always`` ...); ``name`` is a variable's signal, ``value`` a constant's value,
    ``comparison`` a predicate's (``<``, ``<=``, ``>=``, ``>``, ``==``, ``!==``) and
    ``bounds`` a timed operator's interval ``[a, b]`` in seconds (None: unbounded).
    """

    op: str
    children: tuple[Node, ...] = ()
    name: str | None = None
    value: float | None = None
    comparison: str | None = None
    bounds: tuple[Fraction, Fraction] | None = None

    def walk(self) -> Iterator[Node]:
        """This node and every node below it, depth first."""
        yield self
        for child in self.children:
            yield from child.walk()


@dataclass(frozen=True)
class Spec:
    """A parsed spec: its text, its formula and the signals it reads."""

    text: str
    formula: Node
    signals: tuple[str, ...]

    @property
    def digest(self) -> str:
        """``sha256`` of the text (UTF-8), in hex: what a counterexample file records."""
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()

    def check_dt(self, dt: float) -> None:
        """Raise :class:`SpecError` unless every bound is a whole number of samples of ``dt``."""
        for node in self.formula.walk():
            if node.bounds is not None:
                steps_of(node.bounds, dt, self.text)

    def check_fleet(self, n_aircraft: int) -> None:
        """Raise :class:`SpecError` if a signal names an aircraft or pair not in the fleet."""
        try:
            check_signal_names(self.signals, n_aircraft)
        except InputError as exc:
            raise SpecError(f"spec {self.text!r:.120}: {exc}") from None


def steps_of(bounds: tuple[Fraction, Fraction], dt: float, text: str = "") -> tuple[int, int]:
    """An interval in seconds as whole samples of ``dt``, as rtamt's discrete time counts it.

    rtamt divides the bound in nanoseconds by ``Fraction(dt * 1e9)`` and refuses a remainder;
    so does this.
    """
    period = Fraction(dt * _UNITS["s"])
    out = []
    for bound in bounds:
        steps = bound * _UNITS["s"] / period
        if steps.denominator != 1:
            raise SpecError(
                f"spec {text!r:.120}: the bound {float(bound):g} s is not a whole multiple of "
                f"the sampling period dt = {dt:g} s"
            )
        out.append(int(steps))
    return out[0], out[1]


@contextlib.contextmanager
def _quiet_rtamt() -> Iterator[None]:
    """rtamt logs a warning on the root logger for each variable it declares implicitly."""
    root = logging.getLogger()

    def drop(record: logging.LogRecord) -> bool:
        return "explicitely declared" not in record.getMessage()

    root.addFilter(drop)
    try:
        yield
    finally:
        root.removeFilter(drop)


def _rtamt() -> Any:
    """The rtamt module; its antlr 4.7 runtime imports ``typing.io``, deprecated in 3.11."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import rtamt
    return rtamt


def _identifiers(text: str) -> list[str]:
    return [w for w in dict.fromkeys(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", text))
            if is_signal_name(w)]  # fmt: skip


def rtamt_spec(text: str, dt: float = 1.0) -> Any:
    """rtamt's own discrete-time spec of ``text`` (signals declared as floats), parsed.

    The reference semantics: its ``evaluate({"time": [...], name: [...]})`` is what
    :func:`~fovca_verify.requirements.robustness.robustness` matches.

    Raises
    ------
    SpecError
        rtamt does not parse ``text``, or ``text`` names something that is not a signal.
    """
    spec = _rtamt().StlDiscreteTimeSpecification()
    for name in _identifiers(text):
        spec.declare_var(name, "float")
    spec.spec = text
    spec.set_sampling_period(dt, "s", 0.1)
    try:
        with _quiet_rtamt():
            spec.parse()
    except KeyError as exc:  # rtamt's parser meets a name nobody declared
        name = str(exc.args[0]) if exc.args else "?"
        raise SpecError(
            f"spec {text!r:.120}: unknown signal {name!r:.60} (the signals: "
            f"{', '.join(FLEET_SIGNALS)}, gap_i_j, range_rate_i_j, blind_i_j, u_i, l_i, v_i, "
            "z_dev_i)"
        ) from None
    except Exception as exc:  # rtamt raises RTAMTException, or antlr's errors
        message = " ".join(str(exc).replace("RTAMT Exception:", "").split())
        raise SpecError(f"spec {text!r:.120}: does not parse: {message:.200}") from None
    return spec


def parse_spec(text: str) -> Spec:
    """Parse ``text`` with rtamt into a :class:`Spec`.

    Raises
    ------
    SpecError
        A syntax error, a name that is not a signal (:mod:`~.signals`), several formulas, a
        bare expression where a formula belongs, or an operator without offline
        discrete-time semantics; the message names the problem.
    """
    if not isinstance(text, str) or not text.strip():
        raise SpecError(f"spec {text!r:.60}: empty; expected an STL formula over the signals")
    parsed = rtamt_spec(text)
    specs = parsed.ast.specs
    if len(specs) != 1:
        raise SpecError(f"spec {text!r:.120}: expected one formula, found {len(specs)}")
    formula = _convert(specs[0], text)
    _check_formula(formula, text)
    names = tuple(dict.fromkeys(n.name for n in formula.walk() if n.op == "var" and n.name))
    try:
        check_signal_names(names)
    except InputError as exc:
        raise SpecError(f"spec {text!r:.120}: {exc}") from None
    return Spec(text, formula, names)


_EXPRESSIONS = {"var", "const", "abs", "sqrt", "exp", "pow", "add", "sub", "mul", "div"}


def _check_formula(node: Node, text: str) -> None:
    """Operands of logical and temporal operators are formulas; expressions sit in predicates."""
    if node.op in _EXPRESSIONS:
        raise SpecError(
            f"spec {text!r:.120}: a formula compares signals (e.g. gap >= 0.5); a bare "
            "expression is not a formula"
        )
    if node.op != "pred":
        for child in node.children:
            _check_formula(child, text)


def _convert(node: object, text: str) -> Node:
    kind = type(node).__name__
    if kind not in _KINDS:
        raise SpecError(f"spec {text!r:.120}: the operator {kind} is not supported offline")
    op = _KINDS[kind]
    if op == "var":
        field = getattr(node, "field", "")
        if field:
            raise SpecError(f"spec {text!r:.120}: signals have no fields ({node.var}.{field})")  # type: ignore[attr-defined]
        return Node("var", name=str(node.var))  # type: ignore[attr-defined]
    if op == "const":
        return Node("const", value=float(node.val))  # type: ignore[attr-defined]
    raw = list(node.children)  # type: ignore[attr-defined]
    raw = raw[: _ARITY.get(op, 2)]  # rtamt's Neg lists its operand twice
    children = tuple(_convert(c, text) for c in raw)
    comparison = None
    if op == "pred":
        comparison = _COMPARISONS[node.operator.value]  # type: ignore[attr-defined]
    bounds = None
    if kind.startswith("Timed"):
        begin_unit, end_unit = node.begin_unit, node.end_unit  # type: ignore[attr-defined]
        if not begin_unit:
            begin_unit = end_unit or "s"
            end_unit = end_unit or "s"
        begin = Fraction(node.begin) * _UNITS[begin_unit] / _UNITS["s"]  # type: ignore[attr-defined]
        end = Fraction(node.end) * _UNITS[end_unit] / _UNITS["s"]  # type: ignore[attr-defined]
        if begin > end or begin < 0:
            raise SpecError(
                f"spec {text!r:.120}: the interval [{float(begin):g}, {float(end):g}] s needs "
                "0 <= a <= b"
            )
        bounds = (begin, end)
    return Node(op, children, comparison=comparison, bounds=bounds)
