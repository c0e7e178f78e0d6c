"""Certificates of ``function > 0`` on a box, written by the prover and re-checked by the checker.

:func:`attempt` runs :func:`~.certify.prove_positive` on a sympy function (evaluated by the
checker's own arb evaluator, at its precision, so a sound tree always checks), turns the tree
into a :class:`Certificate` and has :func:`~.checker.check` re-check its JSON form. The JSON
object (issue 10): ``obligation``, ``function`` (srepr), ``variables``, ``root``, ``params``
(name -> exact string), ``domain`` (srepr of ``g`` in ``g >= 0``, or null) and ``tree``: every
node has its ``box``; an inner node has ``split`` ``{variable, at}`` and two ``children``, a
leaf has ``lower`` (an exact string) or ``infeasible`` (why).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

import sympy as sp

from ..files import write_json
from . import checker
from .certify import ExactBox, Node, Proof, prove_positive

__all__ = [
    "FORMAT",
    "Attempt",
    "Certificate",
    "attempt",
    "box_text",
    "exact_params",
    "exact_text",
    "write_certificate",
]

FORMAT = "fovca-certificate/1"


def exact_text(value: Fraction | float | int) -> str:
    """The exact rational string of a number (a binary float is a dyadic rational)."""
    return str(Fraction(value))


def exact_params(values: Mapping[str, float | Fraction]) -> dict[str, Fraction]:
    """Parameters as exact rationals (each float exactly as stored)."""
    return {name: Fraction(value) for name, value in values.items()}


@dataclass(frozen=True)
class Certificate:
    """A bisection proof that ``function > 0`` on ``root ∩ {domain >= 0}``."""

    obligation: str
    function: sp.Expr
    variables: tuple[str, ...]
    root: ExactBox
    params: Mapping[str, Fraction]
    domain: sp.Expr | None
    tree: Node
    note: str = ""
    affine: tuple[str, ...] = ()
    """Variables the function is affine in: bounded at their interval ends."""

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of the certificate (every number an exact string)."""
        return {
            "format": FORMAT,
            "obligation": self.obligation,
            "statement": "function > 0 for every point of root where domain >= 0",
            "note": self.note,
            "function": sp.srepr(self.function),
            "variables": list(self.variables),
            "affine": list(self.affine),
            "root": box_text(self.root),
            "params": {k: exact_text(v) for k, v in self.params.items()},
            "domain": None if self.domain is None else sp.srepr(self.domain),
            "tree": self._node(self.tree),
        }

    def _node(self, node: Node) -> dict[str, Any]:
        out: dict[str, Any] = {"box": box_text(node.box)}
        if node.split is not None:
            k, at = node.split
            out["split"] = {"variable": self.variables[k], "at": exact_text(at)}
            out["children"] = [self._node(c) for c in node.children]
        elif node.infeasible:
            out["infeasible"] = "domain < 0 on the whole box"
        elif node.lower is not None:
            out["lower"] = exact_text(node.lower)
        return out

    def __str__(self) -> str:
        return f"certificate {self.obligation} ({len(self.variables)} variables)"


def box_text(box: ExactBox) -> list[list[str]]:
    """A box's endpoints as exact text (``exact_text``), the form a certificate stores."""
    return [[exact_text(lo), exact_text(hi)] for lo, hi in box]


@dataclass(frozen=True)
class Attempt:
    """What :func:`attempt` reached: the prover's result, and if it proved, the checked file."""

    proof: Proof
    certificate: Certificate | None
    check: checker.CheckResult | None

    @property
    def certified(self) -> bool:
        """True only when the prover proved it and the checker accepts the certificate."""
        return self.check is not None and self.check.valid

    def summary(self) -> dict[str, Any]:
        """JSON-ready bounds and counts (the tree itself stays in the certificate)."""
        p = self.proof
        return {
            "outcome": p.outcome, "boxes": p.boxes, "lower": p.lower, "upper": p.upper,
            "point": None if p.point is None else [float(x) for x in p.point],
            "checker": None if self.check is None else self.check.reason,
            "leaves": None if self.check is None else self.check.leaves,
        }  # fmt: skip


def attempt(
    obligation: str,
    function: sp.Expr,
    variables: Sequence[str],
    root: ExactBox,
    params: Mapping[str, Fraction],
    *,
    domain: sp.Expr | None = None,
    split: Sequence[int] | None = None,
    max_boxes: int = 20_000,
    note: str = "",
) -> Attempt:
    """Prove ``function > 0`` on ``root ∩ {domain >= 0}`` and re-check the certificate.

    The prover evaluates ``function`` and ``domain`` with the checker's evaluator; the
    certificate goes through JSON text before the checker sees it, as a file would.
    """
    names = list(variables)
    with checker.working_precision():
        f = checker.compile_ball(function, dict(params), names)
        g = None if domain is None else checker.compile_ball(domain, dict(params), names)

        def at(compiled: checker.Ball) -> Any:
            return lambda xs: compiled(dict(zip(names, xs, strict=True)))

        proof = prove_positive(
            at(f), root, constraint=None if g is None else at(g), split=split,
            max_boxes=max_boxes,
        )  # fmt: skip
    if proof.outcome != "proved":
        return Attempt(proof, None, None)
    whole = tuple(v for d, v in enumerate(names) if split is not None and d not in split)
    cert = Certificate(obligation, function, tuple(names), root, params, domain, proof.tree, note,
                       whole)  # fmt: skip
    return Attempt(proof, cert, checker.check(json.loads(json.dumps(cert.to_dict()))))


def write_certificate(cert: Certificate, directory: Path) -> Path:
    """Write ``directory/<obligation>.json`` atomically; returns the path."""
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{cert.obligation}.json"
    write_json(path, cert.to_dict(), indent=1, allow_nan=True)
    return path
