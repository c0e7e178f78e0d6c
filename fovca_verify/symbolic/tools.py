"""Small sympy helpers shared by the obligation modules: identities and sign facts.

Steps (:class:`~.obligation.Step`) are built here so that each carries the status its
method earns: :func:`sympy_step` (proved, or inconclusive when sympy does not go through),
:func:`numeric_step` (checked, or refuted by the counter-evidence), :func:`informal_step`.

A *sign fact* is a claim ``g(x) > 0`` (or ``>= 0``) for one real variable ``x`` on an
interval, decided by :func:`sympy.solveset` (the set where it fails must be empty). The
interval of an argument that is linear in the parameters is found from the vertices of the
hypothesis polytope (:func:`linear_range`): a non-constant linear map sends the open
polytope onto the open interval between its extreme vertex values.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import sympy as sp

from ..libraries import LibraryFailure, calling
from .obligation import Status, Step

__all__ = [
    "ProofError",
    "SignFact",
    "clamp_expr",
    "clamp_steps",
    "cross_check",
    "exact",
    "exact_sign",
    "informal_step",
    "is_identity",
    "linear_range",
    "numeric_step",
    "open_interval_of",
    "require_identity",
    "require_sign",
    "require_true",
    "sympy_step",
]


class ProofError(AssertionError):
    """A step of a symbolic proof did not go through."""


def is_identity(lhs: sp.Expr, rhs: sp.Expr | int = 0) -> bool:
    """Whether ``lhs - rhs`` simplifies to 0 (trig expanded first)."""
    diff = sp.expand_trig(sp.expand(lhs - rhs))
    return bool(sp.simplify(diff) == 0)


def require_identity(lhs: sp.Expr, rhs: sp.Expr | int, what: str) -> str:
    if not is_identity(lhs, rhs):
        raise ProofError(f"{what}: {lhs} - ({rhs}) does not simplify to 0")
    return f"{what}: {sp.sstr(lhs)} = {sp.sstr(rhs)}"


@dataclass(frozen=True)
class SignFact:
    """``func(x) > 0`` (``strict``) or ``>= 0`` for ``x`` in the interval ``domain``."""

    func: sp.Lambda
    domain: sp.Interval
    strict: bool = True

    def holds(self) -> bool:
        x = self.func.variables[0]
        body = self.func.expr
        failing = sp.solveset(body <= 0 if self.strict else body < 0, x, self.domain)
        return bool(failing is sp.S.EmptySet)

    def __str__(self) -> str:
        x = self.func.variables[0]
        op = ">" if self.strict else ">="
        return f"{sp.sstr(self.func.expr)} {op} 0 for {x} in {sp.sstr(self.domain)}"


def require_sign(fact: SignFact) -> str:
    if not fact.holds():
        raise ProofError(f"sign fact fails: {fact}")
    return str(fact)


def linear_range(
    expr: sp.Expr, vertices: Sequence[Mapping[sp.Symbol, sp.Expr]]
) -> tuple[sp.Expr, sp.Expr]:
    """Min and max of a linear ``expr`` over the polytope with these vertices."""
    values = [sp.nsimplify(expr.subs(v)) for v in vertices]
    return sp.Min(*values), sp.Max(*values)


def open_interval_of(expr: sp.Expr, vertices: Sequence[Mapping[sp.Symbol, sp.Expr]]) -> sp.Interval:
    lo, hi = linear_range(expr, vertices)
    return sp.Interval.open(lo, hi)


def sympy_step(name: str, *checks: Callable[[], str], hence: str = "") -> Step:
    """A machine-checked step: each ``check`` is a ``require_*`` call (a thunk).

    Parameters
    ----------
    name
        The step's name (shown as ``<obligation id>/<name>``).
    *checks
        Thunks that return their statement or raise :class:`ProofError`.
    hence
        The conclusion drawn from the checked facts by one elementary inference (a monotone
        function, a product of signs), written out so that a reader can check it.

    Returns
    -------
    Step
        ``proved`` with the statements, or ``inconclusive`` naming the first that failed
        (sympy not simplifying is no refutation).
    """
    texts = []
    for check in checks:
        try:
            with calling("sympy", name):
                texts.append(check())
        except ProofError as exc:
            return Step(name, Status.INCONCLUSIVE, f"sympy did not establish it: {exc}")
        except LibraryFailure as failure:
            # sympy failing to decide (or to accept the form) is no refutation
            return Step(name, Status.INCONCLUSIVE, f"sympy did not establish it: {failure.line}")
    return Step(name, Status.PROVED, "; ".join(texts) + (f"; hence {hence}" if hence else ""))


def numeric_step(
    name: str, text: str, ok: bool, details: Mapping[str, Any] | None = None, rests: bool = True
) -> Step:
    """Numeric evidence (sampling, float comparisons, runs): ``checked``, or ``refuted``."""
    return Step(name, Status.CHECKED if ok else Status.REFUTED, text, dict(details or {}), rests)


def cross_check(name: str, text: str, ok: bool, details: Mapping[str, Any] | None = None) -> Step:
    """Code against a formula: shown, not rested on; drops the statement if it fails."""
    return numeric_step(name, text, ok, details, rests=False)


def informal_step(name: str, text: str, details: Mapping[str, Any] | None = None) -> Step:
    """A step that is prose, not a formal consequence."""
    return Step(name, Status.INFORMAL, text, dict(details or {}))


def require_true(value: Any, what: str) -> str:
    """``what`` when sympy decides ``value`` is True (an assumption query or relation)."""
    if value is not True and value is not sp.true:
        raise ProofError(f"{what}: sympy gives {value}")
    return what


def exact(value: float) -> sp.Rational:
    """The exact binary value of a float parameter, as a sympy rational."""
    return sp.Rational(value)


def exact_sign(expr: sp.Expr) -> int | None:
    """Sign of a closed numeric sympy expression (+1, -1, 0), or None if sympy cannot tell."""
    if expr.is_zero:
        return 0
    if expr.is_positive:
        return 1
    if expr.is_negative:
        return -1
    return None


def clamp_expr(arg: sp.Expr, bound: sp.Expr) -> sp.Piecewise:
    """The saturation of eq. (14): ``clamp(arg, -bound, bound)``."""
    return sp.Piecewise((-bound, arg < -bound), (bound, arg > bound), (arg, True))


def clamp_steps() -> Step:
    """Eq. (14)'s saturation ``l = clamp(x, -L, L)``, ``L > 0``: ``|l| <= L`` and ``x l >= 0``.

    Written ``x = L y``; on each piece of the Piecewise (its region minus the earlier pieces)
    solveset finds no ``y`` where the fact fails.
    """
    y = sp.Symbol("y", real=True)
    bound = sp.Symbol("L", positive=True)
    pieces = clamp_expr(bound * y, bound).args

    def holds(relation: Callable[[sp.Expr], Any], what: str) -> str:
        earlier: sp.Set = sp.S.EmptySet
        for value, cond in pieces:
            region = sp.solveset(cond, y, sp.S.Reals) if cond is not sp.true else sp.S.Reals
            region = region - earlier
            earlier = earlier | region
            failing = sp.solveset(sp.Not(relation(value / bound)), y, region)
            if failing is not sp.S.EmptySet:
                raise ProofError(f"{what} fails for y in {failing} (piece {value})")
        return what

    return sympy_step(
        "saturation",
        lambda: holds(lambda val: sp.Abs(val) <= 1, "|clamp(x, -L, L)| <= L"),
        lambda: holds(lambda val: y * val >= 0, "x clamp(x, -L, L) >= 0 (keeps the sign)"),
    )
