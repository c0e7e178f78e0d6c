"""The small trusted checker of branch-and-bound certificates (arb only, no floats).

A certificate states ``function > 0`` on ``root ∩ {domain >= 0}``. The checker trusts nothing
the producer computed: it rebuilds ``function`` and ``domain`` from their sympy ``srepr``
(parsed with :mod:`ast` into a whitelist of node types and built under
``sympy.evaluate(False)``: no ``eval``, no simplification), evaluates them in arb balls by
walking the tree itself, and checks that the leaves tile the root box exactly, that every
``lower`` leaf's bound holds and is positive, and that every ``infeasible`` leaf has
``domain < 0`` on its whole box. Every number is an exact decimal or rational string.
"""

from __future__ import annotations

import ast
import itertools
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from functools import reduce
from typing import Any, cast

import sympy as sp
from flint import arb, ctx

from ..errors import InputError

__all__ = [
    "PRECISION",
    "Ball",
    "Box",
    "CertificateError",
    "CheckResult",
    "affine_in",
    "box_balls",
    "check",
    "compile_ball",
    "corner_values",
    "exact",
    "exact_ball",
    "names",
    "parse_srepr",
    "working_precision",
]

PRECISION = 128
"""Working precision (bits) of every check; a producer that shares it gets the same balls."""

_EXACT = re.compile(r"-?[0-9]+(\.[0-9]+|/[0-9]*[1-9][0-9]*)?")
_NODES = {"Add": sp.Add, "Mul": sp.Mul, "Pow": sp.Pow, "sin": sp.sin, "cos": sp.cos,
          "Min": sp.Min, "Max": sp.Max}  # fmt: skip
_LEAVES = {"Symbol": (sp.Symbol, str), "Integer": (sp.Integer, int), "Rational": (sp.Rational, int)}
Ball = Callable[[dict[str, arb]], arb]
Box = list[tuple[Fraction, Fraction]]


def _hull(pick: Callable[[arb, arb], arb]) -> Callable[[arb, arb], arb]:
    """``min``/``max`` of two balls as the hull of the picks of their ends (arb's own can be
    far wider); NaN stays NaN."""
    return lambda a, b: (
        pick(a.lower(), b.lower()).union(pick(a.upper(), b.upper()))
        if a.is_finite() and b.is_finite() else a + b
    )  # fmt: skip


_OPS: dict[type, Callable[[arb, arb], arb]] = {
    sp.Add: lambda a, b: a + b, sp.Mul: lambda a, b: a * b, sp.Min: _hull(min),
    sp.Max: _hull(max), sp.sin: lambda a, _: a.sin(), sp.cos: lambda a, _: a.cos(),
}  # fmt: skip


class CertificateError(InputError):
    """The certificate breaks a rule; the message is the reason (one line)."""


@dataclass(frozen=True)
class CheckResult:
    """``valid``, or the reason of the first failure; the number of leaves checked."""

    valid: bool
    reason: str
    leaves: int = 0


def exact(text: Any, what: str) -> Fraction:
    """The rational of an exact decimal (``-0.25``) or rational (``3/8``) string; else an error."""
    if not isinstance(text, str) or not _EXACT.fullmatch(text):
        raise CertificateError(f"{what} = {text!r}: not an exact decimal or rational string")
    return Fraction(text)


def exact_ball(value: Fraction) -> arb:
    """An arb ball that contains the rational ``value`` (exact for dyadic ones)."""
    return arb(value.numerator) / arb(value.denominator)


@contextmanager
def working_precision() -> Iterator[None]:
    saved, ctx.prec = ctx.prec, PRECISION
    try:
        yield
    finally:
        ctx.prec = saved


def parse_srepr(text: Any, what: str) -> sp.Expr:
    """Rebuild a sympy expression from ``srepr`` text, node by whitelisted node."""

    def build(node: ast.expr) -> Any:
        name = (
            node.func.id if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) else ""
        )
        if isinstance(node, ast.Name) and node.id == "pi":
            return sp.pi
        if isinstance(node, ast.Call) and name in _LEAVES:
            kind, literal = _LEAVES[name]
            kwargs = {k.arg: _literal(k.value, bool) for k in node.keywords if k.arg}
            return kind(*[_literal(a, literal) for a in node.args], **kwargs)
        if isinstance(node, ast.Call) and name in _NODES and not node.keywords:
            return _NODES[name](*[build(a) for a in node.args])
        raise CertificateError(f"{what}: node {name or ast.dump(node)[:40]!r} is not allowed")

    def _literal(node: ast.expr, kind: type) -> Any:
        negative = isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub)
        value: Any = getattr(node.operand if isinstance(node, ast.UnaryOp) else node, "value", None)
        if type(value) is not kind or (negative and kind is not int):
            raise CertificateError(f"{what}: {ast.dump(node)[:40]} is not a {kind.__name__}")
        return -cast(int, value) if negative else value

    if not isinstance(text, str):
        raise CertificateError(f"{what}: not an srepr string")
    try:
        with sp.evaluate(False):
            return build(ast.parse(text, mode="eval").body)
    except (SyntaxError, TypeError, RecursionError, ArithmeticError) as exc:
        raise CertificateError(f"{what}: not valid srepr ({type(exc).__name__})") from None


def names(expr: sp.Expr) -> set[str]:
    return {s.name for s in expr.free_symbols if isinstance(s, sp.Symbol)}


def compile_ball(expr: sp.Expr, params: dict[str, Fraction], variables: list[str]) -> Ball:
    """``expr`` as a function of the variables' balls; parameter-only subtrees evaluated once.

    Nodes: ``Add, Mul, Pow`` (rational exponent), ``sin, cos, Min, Max``, ``pi``, integers,
    rationals, symbols (variables or params). Any other node (``Float``) is an error.
    """
    if isinstance(expr, sp.Symbol) and expr.name in variables:
        return _variable(expr.name)
    if isinstance(expr, sp.Symbol) and expr.name not in params:
        raise CertificateError(f"symbol {expr.name!r} is neither a variable nor a param")
    if isinstance(expr, sp.Symbol):
        return _constant(exact_ball(params[expr.name]))
    if isinstance(expr, sp.Rational):
        return _constant(exact_ball(Fraction(int(expr.p), int(expr.q))))
    if expr is sp.pi:
        return _constant(arb.pi())
    if isinstance(expr, sp.Pow) and isinstance(expr.exp, sp.Rational):
        q = expr.exp
        parts = [compile_ball(expr.base, params, variables)]
        op = _power(int(q) if q.q == 1 else exact_ball(Fraction(int(q.p), int(q.q))))
    elif type(expr) in _OPS:
        parts = [compile_ball(a, params, variables) for a in expr.args]
        op = _folded(_OPS[type(expr)])
    else:
        raise CertificateError(f"node {type(expr).__name__} is not allowed ({expr})")
    if not names(expr) & set(variables):
        return _constant(op([p({}) for p in parts]))
    return lambda env: op([p(env) for p in parts])


def _variable(name: str) -> Ball:
    return lambda env: env[name]


def _constant(value: arb) -> Ball:
    return lambda _env: value


def _power(exponent: int | arb) -> Callable[[list[arb]], arb]:
    return lambda xs: xs[0] ** exponent


def _folded(fn: Callable[[arb, arb], arb]) -> Callable[[list[arb]], arb]:
    return lambda xs: reduce(fn, xs) if len(xs) > 1 else fn(xs[0], xs[0])


def affine_in(expr: sp.Expr, name: str) -> bool:
    """Whether ``expr`` is affine in ``name``, read off its tree (sums, and products with one
    factor that holds ``name``): its extremes over an interval of ``name`` are at the ends."""
    if name not in names(expr) or isinstance(expr, sp.Symbol):
        return True
    if isinstance(expr, sp.Add):
        return all(affine_in(a, name) for a in expr.args)
    holding = [a for a in expr.args if name in names(a)]
    return isinstance(expr, sp.Mul) and len(holding) == 1 and affine_in(holding[0], name)


def box_balls(box: Box, variables: list[str]) -> dict[str, arb]:
    """The variables' arb balls, each containing its closed interval of ``box``."""
    return {
        v: exact_ball(lo).union(exact_ball(hi)) for v, (lo, hi) in zip(variables, box, strict=True)
    }


def corner_values(f: Ball, box: Box, variables: list[str], affine: list[str]) -> Iterator[arb]:
    """``f`` on ``box`` with each ``affine`` variable at each end of its interval."""
    balls = box_balls(box, variables)
    for corner in itertools.product(*[box[variables.index(v)] for v in affine]):
        yield f({**balls, **{v: exact_ball(end) for v, end in zip(affine, corner, strict=True)}})


def check(cert: Any) -> CheckResult:
    """Check one certificate (a parsed JSON object); bad content is a reason, never a raise."""
    try:
        with working_precision():
            return CheckResult(True, "valid", _check(cert))
    except CertificateError as exc:
        return CheckResult(False, str(exc))
    except (ArithmeticError, ValueError, TypeError, RecursionError) as exc:
        return CheckResult(False, f"cannot be evaluated ({type(exc).__name__}: {exc})")


def _check(cert: Any) -> int:
    if not isinstance(cert, dict) or not isinstance(cert.get("params"), dict):
        raise CertificateError("certificate: not a JSON object with params")
    variables, affine = cert.get("variables"), cert.get("affine", [])
    if not isinstance(variables, list) or not all(isinstance(v, str) for v in variables):
        raise CertificateError("variables: not a list of names")
    params = {str(k): exact(v, f"param {k}") for k, v in cert["params"].items()}
    function = parse_srepr(cert.get("function"), "function")
    f = compile_ball(function, params, variables)
    domain = cert.get("domain")
    g = None if domain is None else compile_ball(parse_srepr(domain, "domain"), params, variables)
    if not isinstance(affine, list) or not all(v in variables and affine_in(function, v)
                                               for v in affine):  # fmt: skip
        raise CertificateError(f"affine = {affine!r}: not variables the function is affine in")
    leaves, stack = 0, [(cert.get("tree"), _box(cert.get("root"), variables, "root"), "tree")]
    while stack:
        node, box, where = stack.pop()
        if not isinstance(node, dict) or _box(node.get("box"), variables, where) != box:
            raise CertificateError(f"{where}: missing, or its box is not its parent's half")
        if "split" in node:
            stack.extend(_children(node, box, variables, where))
        elif "lower" in node:
            lower = exact(node["lower"], f"{where}.lower")
            for value in corner_values(f, box, variables, affine):
                if not (lower > 0 and value.is_finite() and value >= exact_ball(lower)):
                    raise CertificateError(f"{where}: function {value} not >= lower {lower} > 0")
        elif "infeasible" in node:
            if g is None or not g(box_balls(box, variables)) < 0:
                raise CertificateError(f"{where}: marked infeasible, but domain is not < 0 there")
        else:
            raise CertificateError(f"{where}: neither split, lower nor infeasible (truncated)")
        leaves += "split" not in node
    return leaves


def _children(node: dict[str, Any], box: Box, variables: list[str], where: str) -> list[Any]:
    split, children = node["split"], node.get("children")
    if not isinstance(split, dict) or split.get("variable") not in variables:
        raise CertificateError(f"{where}.split: variable not one of {variables}")
    k = variables.index(split["variable"])
    at, (lo, hi) = exact(split.get("at"), f"{where}.split.at"), box[k]
    if not lo < at < hi:
        raise CertificateError(f"{where}.split.at = {at}: not strictly inside [{lo}, {hi}]")
    if not isinstance(children, list) or len(children) != 2:
        raise CertificateError(f"{where}.children: not two halves")
    halves = [[*box[:k], (lo, at), *box[k + 1 :]], [*box[:k], (at, hi), *box[k + 1 :]]]
    return [(children[i], halves[i], f"{where}.{i}") for i in (0, 1)]


def _box(raw: Any, variables: list[str], where: str) -> Box:
    if not isinstance(raw, list) or len(raw) != len(variables):
        raise CertificateError(f"{where}.box: not one [lo, hi] per variable")
    box = []
    for v, pair in zip(variables, raw, strict=True):
        if not isinstance(pair, list) or len(pair) != 2:
            raise CertificateError(f"{where}.box[{v}]: not a [lo, hi] pair")
        lo, hi = exact(pair[0], f"{where}.box[{v}].lo"), exact(pair[1], f"{where}.box[{v}].hi")
        if not lo <= hi:
            raise CertificateError(f"{where}.box[{v}]: lo {lo} > hi {hi}")
        box.append((lo, hi))
    return box
