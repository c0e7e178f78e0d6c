"""The small trusted checker of branch-and-bound certificates (arb only, no floats).

A certificate states ``function > 0`` on ``root ∩ {domain >= 0}``. The checker trusts nothing
the producer computed: it rebuilds ``function`` and ``domain`` from their sympy ``srepr``
(parsed by :mod:`ast` into a whitelist of node types, built under ``sympy.evaluate(False)``, so
sympy simplifies nothing), evaluates them in arb balls by walking the tree itself, checks that
the tree's leaves tile the root box exactly, that every ``lower`` leaf's bound holds and is
positive, and that every ``infeasible`` leaf has ``domain < 0`` on its whole box. Every number
is an exact decimal or rational string; a float anywhere is rejected.
"""

from __future__ import annotations

import ast
import itertools
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import sympy as sp
from flint import arb, ctx

PRECISION = 128
"""Working precision (bits) of every check; a producer that shares it gets the same balls."""

_EXACT = re.compile(r"-?[0-9]+(\.[0-9]+|/[0-9]+)?")
_NODES: dict[str, Callable[..., Any]] = {
    "Add": sp.Add, "Mul": sp.Mul, "Pow": sp.Pow, "sin": sp.sin, "cos": sp.cos,
    "Min": sp.Min, "Max": sp.Max, "Symbol": sp.Symbol, "Integer": sp.Integer,
    "Rational": sp.Rational,
}  # fmt: skip
Ball = Callable[[dict[str, arb]], arb]


class CertificateError(ValueError):
    """The certificate breaks a rule; the message is the reason (one line)."""


@dataclass(frozen=True)
class CheckResult:
    """``valid``, or the reason of the first failure; counts of what was checked."""

    valid: bool
    reason: str
    leaves: int = 0


def exact(text: Any, what: str) -> Fraction:
    """The exact rational of a decimal (``-0.25``) or rational (``3/8``) string; else an error."""
    if not isinstance(text, str) or not _EXACT.fullmatch(text):
        raise CertificateError(f"{what} = {text!r}: not an exact decimal or rational string")
    value = Fraction(text)
    return value


def exact_ball(value: Fraction) -> arb:
    """An arb ball that contains the rational ``value`` (exact for dyadic ones)."""
    return arb(value.numerator) / arb(value.denominator)


@contextmanager
def working_precision() -> Iterator[None]:
    saved = ctx.prec
    ctx.prec = PRECISION
    try:
        yield
    finally:
        ctx.prec = saved


def parse_srepr(text: Any, what: str) -> sp.Expr:
    """Rebuild a sympy expression from ``srepr`` text without ``eval`` and without simplifying."""
    if not isinstance(text, str):
        raise CertificateError(f"{what}: not an srepr string")
    try:
        tree = ast.parse(text, mode="eval").body
    except (SyntaxError, RecursionError, ValueError):
        raise CertificateError(f"{what} = {text[:60]!r}: not valid srepr") from None

    def build(node: ast.expr) -> Any:
        if isinstance(node, ast.Name) and node.id == "pi":
            return sp.pi
        call = (
            node.func.id if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) else ""
        )
        if call in ("Symbol", "Integer", "Rational"):
            assert isinstance(node, ast.Call)
            args = [_literal(a, str if call == "Symbol" else int) for a in node.args]
            kwargs = {k.arg: _literal(k.value, bool) for k in node.keywords if k.arg}
            return _NODES[call](*args, **kwargs)
        if call in _NODES and isinstance(node, ast.Call) and not node.keywords:
            return _NODES[call](*[build(a) for a in node.args])
        raise CertificateError(f"{what}: node {call or ast.dump(node)[:40]!r} is not allowed")

    def _literal(node: ast.expr, kind: type) -> Any:
        sign = 1
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub) and kind is int:
            sign, node = -1, node.operand
        value = node.value if isinstance(node, ast.Constant) else None
        if isinstance(value, int) and not isinstance(value, bool):
            value = sign * value
        if type(value) is not kind:
            raise CertificateError(f"{what}: {ast.dump(node)[:40]} is not a {kind.__name__}")
        return value

    try:
        with sp.evaluate(False):
            return build(tree)
    except (TypeError, ValueError, RecursionError) as exc:
        if isinstance(exc, CertificateError):
            raise
        raise CertificateError(f"{what}: cannot be rebuilt ({type(exc).__name__})") from None


def compile_ball(expr: sp.Expr, params: dict[str, Fraction], variables: list[str]) -> Ball:
    """``expr`` as a function of the variables' balls; parameter-only subtrees are evaluated once.

    Supported: ``Add, Mul, Pow`` (integer or rational exponent), ``sin, cos, Min, Max``,
    ``pi``, integers and rationals. Any other node (a ``Float`` in particular) is an error.
    """
    if isinstance(expr, sp.Symbol):
        name = expr.name
        if name in variables:
            return lambda env: env[name]
        if name not in params:
            raise CertificateError(f"symbol {name!r} is neither a variable nor a param")
        return _constant(exact_ball(params[name]))
    if isinstance(expr, sp.Integer | sp.Rational) and not isinstance(expr, sp.Float):
        return _constant(exact_ball(Fraction(int(expr.p), int(expr.q))))
    if expr is sp.pi:
        return _constant(arb.pi())
    parts = [compile_ball(a, params, variables) for a in expr.args]
    op = _operation(expr)
    if not _names(expr) & set(variables):
        return _constant(op([p({}) for p in parts]))
    return lambda env: op([p(env) for p in parts])


def _names(expr: sp.Expr) -> set[str]:
    return {s.name for s in expr.free_symbols if isinstance(s, sp.Symbol)}


def _constant(value: arb) -> Ball:
    return lambda _env: value


def _operation(expr: sp.Expr) -> Callable[[list[arb]], arb]:
    if isinstance(expr, sp.Add):
        return lambda xs: _fold(xs, lambda a, b: a + b)
    if isinstance(expr, sp.Mul):
        return lambda xs: _fold(xs, lambda a, b: a * b)
    if isinstance(expr, sp.Pow) and isinstance(expr.exp, sp.Integer):
        power = int(expr.exp)
        return lambda xs: xs[0] ** power
    if isinstance(expr, sp.Pow) and isinstance(expr.exp, sp.Rational):
        root = exact_ball(Fraction(int(expr.exp.p), int(expr.exp.q)))
        return lambda xs: xs[0] ** root
    table: dict[type, Callable[[list[arb]], arb]] = {
        sp.sin: lambda xs: xs[0].sin(),
        sp.cos: lambda xs: xs[0].cos(),
        sp.Min: lambda xs: _fold(xs, lambda a, b: _hull(a, b, min)),
        sp.Max: lambda xs: _fold(xs, lambda a, b: _hull(a, b, max)),
    }
    for kind, fn in table.items():
        if isinstance(expr, kind):
            return fn
    raise CertificateError(f"node {type(expr).__name__} is not allowed (no floats, no {expr})")


def _hull(a: arb, b: arb, pick: Callable[[arb, arb], arb]) -> arb:
    """``min``/``max`` of two balls: the hull of the picks of their exact ends (arb's own
    ``min``/``max`` can be far wider); NaN stays NaN."""
    if not (a.is_finite() and b.is_finite()):
        return a + b
    return pick(a.lower(), b.lower()).union(pick(a.upper(), b.upper()))


def _fold(xs: list[arb], fn: Callable[[arb, arb], arb]) -> arb:
    out = xs[0]
    for x in xs[1:]:
        out = fn(out, x)
    return out


def box_balls(box: list[tuple[Fraction, Fraction]], variables: list[str]) -> dict[str, arb]:
    """The variables' arb balls, each containing its closed interval of ``box``."""
    return {
        v: exact_ball(lo).union(exact_ball(hi)) for v, (lo, hi) in zip(variables, box, strict=True)
    }


def affine_in(expr: sp.Expr, name: str) -> bool:
    """Whether ``expr`` is affine in the symbol ``name``, read off its tree (sums and
    products with exactly one factor that holds ``name``), so its extremes over an interval of
    ``name`` are at the ends."""
    if name not in _names(expr) or isinstance(expr, sp.Symbol):
        return True
    if isinstance(expr, sp.Add):
        return all(affine_in(a, name) for a in expr.args)
    if isinstance(expr, sp.Mul):
        holding = [a for a in expr.args if name in _names(a)]
        return len(holding) == 1 and affine_in(holding[0], name)
    return False


def corner_values(
    f: Ball, box: list[tuple[Fraction, Fraction]], variables: list[str], affine: list[str]
) -> list[arb]:
    """``f`` on the box with each ``affine`` variable at each end of its interval."""
    balls = box_balls(box, variables)
    values = []
    for corner in itertools.product(*[box[variables.index(v)] for v in affine]):
        env = {**balls, **{v: exact_ball(end) for v, end in zip(affine, corner, strict=True)}}
        values.append(f(env))
    return values


def check(cert: Any) -> CheckResult:
    """Check one certificate (a parsed JSON object); never raises on bad content."""
    try:
        with working_precision():
            return CheckResult(True, "valid", _check(cert))
    except CertificateError as exc:
        return CheckResult(False, str(exc))


def _check(cert: Any) -> int:
    if not isinstance(cert, dict):
        raise CertificateError("certificate: not a JSON object")
    variables = cert.get("variables")
    if not isinstance(variables, list) or not all(isinstance(v, str) for v in variables):
        raise CertificateError("variables: not a list of names")
    raw = cert.get("params")
    if not isinstance(raw, dict):
        raise CertificateError("params: not an object of name -> exact string")
    params = {str(k): exact(v, f"param {k}") for k, v in raw.items()}
    function = parse_srepr(cert.get("function"), "function")
    f = compile_ball(function, params, variables)
    g = None
    if cert.get("domain") is not None:
        g = compile_ball(parse_srepr(cert["domain"], "domain"), params, variables)
    root = _box(cert.get("root"), variables, "root")
    affine = cert.get("affine", [])
    if not isinstance(affine, list) or not all(
        v in variables and affine_in(function, v) for v in affine
    ):
        raise CertificateError(f"affine = {affine!r}: not variables the function is affine in")
    leaves = 0
    stack = [(cert.get("tree"), root, "tree")]
    while stack:
        node, box, where = stack.pop()
        if not isinstance(node, dict) or _box(node.get("box"), variables, where) != box:
            raise CertificateError(f"{where}: missing, or its box is not its parent's half")
        if "split" in node:
            stack.extend(_children(node, box, variables, where))
            continue
        leaves += 1
        balls = box_balls(box, variables)
        if "lower" in node:
            lower = exact(node["lower"], f"{where}.lower")
            for value in corner_values(f, box, variables, affine):
                if not (lower > 0 and value.is_finite() and value >= exact_ball(lower)):
                    raise CertificateError(f"{where}: function {value} not >= lower {lower} > 0")
        elif "infeasible" in node:
            if g is None or not g(balls) < 0:
                raise CertificateError(f"{where}: marked infeasible, but domain is not < 0 there")
        else:
            raise CertificateError(f"{where}: neither split, lower nor infeasible (truncated)")
    return leaves


def _children(node: dict[str, Any], box: list[tuple[Fraction, Fraction]], variables: list[str],
              where: str) -> list[tuple[Any, list[tuple[Fraction, Fraction]], str]]:  # fmt: skip
    split, children = node["split"], node.get("children")
    if not isinstance(split, dict) or split.get("variable") not in variables:
        raise CertificateError(f"{where}.split: variable not one of {variables}")
    k = variables.index(split["variable"])
    at = exact(split.get("at"), f"{where}.split.at")
    lo, hi = box[k]
    if not lo < at < hi:
        raise CertificateError(f"{where}.split.at = {at}: not strictly inside [{lo}, {hi}]")
    if not isinstance(children, list) or len(children) != 2:
        raise CertificateError(f"{where}.children: not two halves")
    halves = [(lo, at), (at, hi)]
    return [
        (child, [*box[:k], half, *box[k + 1 :]], f"{where}.{i}")
        for i, (child, half) in enumerate(zip(children, halves, strict=True))
    ]


def _box(raw: Any, variables: list[str], where: str) -> list[tuple[Fraction, Fraction]]:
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
