"""Proof obligations, their statuses and evidence, and the ledger that runs them.

An :class:`Obligation` restates one step of the paper: an id, the equations it restates, a
sympy statement whose symbols carry their assumptions, the hypotheses of the paper it needs
(names of :meth:`fovca_verify.params.Params.hypotheses_violated`), and a ``check()`` that
*computes* a status and its :class:`Evidence`. Nothing here knows a result in advance: every
status comes from a check that could fail.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..params import Params


class Status(enum.StrEnum):
    """What a check established."""

    PROVED = "proved"
    """Symbolically, for symbolic parameters under the stated hypotheses."""
    CERTIFIED = "certified"
    """A certificate (arb branch-and-bound tree) that the independent checker accepts."""
    CHECKED = "checked"
    """Numeric evidence only (sampling, float comparisons, closed-loop runs): never a proof."""
    REFUTED = "refuted"
    """A concrete witness, re-checked numerically with the package's own code."""
    ERRATUM = "erratum"
    """The equation as printed is wrong; the corrected form is stated and proved."""
    INFORMAL = "informal"
    """A step that is not a formal consequence; the reason and any evidence are attached."""
    HYPOTHESIS_VIOLATED = "hypothesis-violated"
    """The parameter values break a hypothesis the obligation needs."""
    INCONCLUSIVE = "inconclusive"
    """The method ran out of budget or precision; the bounds it reached are attached."""


@dataclass(frozen=True)
class Evidence:
    """A status with a one-line summary and machine-readable details (JSON-ready)."""

    status: Status
    summary: str
    details: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Obligation:
    """One proof obligation of the ledger.

    ``check`` proves the statement in general (symbolic parameters, or the Sec. VI values for
    the certified statements). ``instance``, when given, checks the statement directly for one
    parameter set. ``direct=True`` marks a statement of a proposition: with ``--param`` its
    status is whatever ``instance`` finds (certified or refuted), whatever the hypotheses.
    """

    id: str
    equations: str
    title: str
    statement: Callable[[], Any]
    hypotheses: tuple[str, ...]
    check: Callable[[], Evidence]
    instance: Callable[[Params], Evidence] | None = None
    direct: bool = False


@dataclass(frozen=True)
class LedgerEntry:
    """The outcome of one obligation, as printed by ``fovca prove``."""

    id: str
    equations: str
    title: str
    status: Status
    evidence: str
    hypotheses: tuple[str, ...]
    violated: tuple[str, ...]
    statement: str
    details: dict[str, Any]

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "equations": self.equations,
            "title": self.title,
            "status": str(self.status),
            "evidence": self.evidence,
            "hypotheses": list(self.hypotheses),
            "hypotheses_violated": list(self.violated),
            "statement": self.statement,
            "details": _json_ready(self.details),
        }


def _json_ready(value: Any) -> Any:
    """Plain JSON types; non-finite floats become strings ("inf", "nan")."""
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_ready(v) for v in value]
    if isinstance(value, bool | int | str) or value is None:
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else str(value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    return number if math.isfinite(number) else str(number)


def evaluate(ob: Obligation, params: Params | None = None) -> LedgerEntry:
    """Run one obligation, in general (``params=None``) or for one parameter set."""
    violated: tuple[str, ...] = ()
    if params is None:
        evidence = ob.check()
    else:
        broken = {h.name: str(h) for h in params.hypotheses_violated()}
        violated = tuple(h for h in ob.hypotheses if h in broken)
        if ob.direct and ob.instance is not None:
            evidence = ob.instance(params)
        elif violated:
            at_values = ob.instance(params) if ob.instance is not None else None
            summary = "breaks " + "; ".join(broken[h] for h in violated)
            details: dict[str, Any] = {"violated": [broken[h] for h in violated]}
            if at_values is not None:
                summary += f" | at these values: {at_values.summary}"
                details["at_values"] = {"status": str(at_values.status), **at_values.details}
            evidence = Evidence(Status.HYPOTHESIS_VIOLATED, summary, details)
        else:
            general = ob.check()
            evidence = general
            if ob.instance is not None:
                at_values = ob.instance(params)
                if at_values.summary == general.summary:
                    return _entry(ob, general, violated)
                evidence = Evidence(
                    general.status,
                    f"{general.summary} | at these values: {at_values.summary}",
                    {**general.details, "at_values": at_values.details},
                )
    return _entry(ob, evidence, violated)


def _entry(ob: Obligation, evidence: Evidence, violated: tuple[str, ...]) -> LedgerEntry:
    return LedgerEntry(
        id=ob.id,
        equations=ob.equations,
        title=ob.title,
        status=evidence.status,
        evidence=evidence.summary,
        hypotheses=ob.hypotheses,
        violated=violated,
        statement=str(ob.statement()),
        details=evidence.details,
    )


def run_ledger(
    obligations: Iterable[Obligation], params: Params | None = None
) -> list[LedgerEntry]:
    """Evaluate every obligation (see :func:`evaluate`)."""
    return [evaluate(ob, params) for ob in obligations]


def any_refuted(entries: Sequence[LedgerEntry]) -> bool:
    """Whether any entry is refuted (an erratum alone is not a refutation)."""
    return any(e.status is Status.REFUTED for e in entries)
