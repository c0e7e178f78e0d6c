"""Small sympy helpers shared by the obligation modules: identities and sign facts.

A *sign fact* is a claim ``g(x) > 0`` (or ``>= 0``) for one real variable ``x`` on an
interval, decided by :func:`sympy.solveset` (the set where it fails must be empty). The
interval of an argument that is linear in the parameters is found from the vertices of the
hypothesis polytope (:func:`linear_range`): a non-constant linear map sends the open
polytope onto the open interval between its extreme vertex values.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import sympy as sp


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
