"""Proof obligations, their statuses and evidence, and the ledger that runs them.

An :class:`Obligation` restates one step of the paper: an id, the equations it restates, a
sympy statement whose symbols carry their assumptions, the hypotheses of the paper it needs
(names of :meth:`fovca_verify.model.params.Params.hypotheses_violated`), the obligations or steps it
rests on, and a ``check()`` that *computes* its :class:`Evidence`: its own verdict and its
sub-steps (:class:`Step`: a prose step is ``informal``, numeric evidence ``checked``, a sympy
step ``proved``). The status a statement gets is never typed: :func:`weakest_link` computes it
from the verdict, the steps and what it rests on (order: :data:`STRENGTH`). Nothing here knows
a result in advance: every status comes from a check that could fail.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..libraries import LibraryFailure, calling
from ..model.params import Params

__all__ = [
    "PROOF_LIBRARIES",
    "STRENGTH",
    "Evidence",
    "LedgerEntry",
    "Obligation",
    "Resolver",
    "Status",
    "Step",
    "any_refuted",
    "checked",
    "count_statuses",
    "evaluate",
    "resolver",
    "run_ledger",
    "weakest_link",
]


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
    """The equation as printed is wrong (a witness); the corrected form is stated and shown.

    Kept only while the corrected form is at least ``checked``; what rests on an erratum
    rests on its corrected form (:attr:`LedgerEntry.support`).
    """
    INFORMAL = "informal"
    """A step that is not a formal consequence; the reason and any evidence are attached."""
    HYPOTHESIS_VIOLATED = "hypothesis-violated"
    """The parameter values break a hypothesis the obligation needs."""
    INCONCLUSIVE = "inconclusive"
    """The method ran out of budget or precision; the bounds it reached are attached."""


STRENGTH: dict[Status, int] = {
    Status.PROVED: 4,
    Status.CERTIFIED: 3,
    Status.CHECKED: 2,
    Status.INFORMAL: 1,
    Status.INCONCLUSIVE: 0,
}
"""The order of evidence: proved > certified > checked > informal > inconclusive.

``refuted``, ``erratum`` and ``hypothesis-violated`` are not ranks but verdicts about the
statement itself; :func:`weakest_link` handles them explicitly.
"""


@dataclass(frozen=True)
class Step:
    """One sub-obligation of a statement's evidence, shown as ``<id>/<name>``.

    A step that is prose is :attr:`Status.INFORMAL`; numeric evidence is
    :attr:`Status.CHECKED`; a sympy step that went through is :attr:`Status.PROVED`, one that
    did not is :attr:`Status.INCONCLUSIVE`. ``rests=False`` marks a cross-check (say, of the
    package's code against the formula): shown, not part of the argument, so it cannot lift
    the statement, but when it fails the statement drops (see :func:`weakest_link`).
    """

    name: str
    status: Status
    text: str
    details: dict[str, Any] = field(default_factory=dict)
    rests: bool = True

    def link(self) -> Status | None:
        """The status this step lends the statement it belongs to (None: lends nothing)."""
        if self.rests or self.status in (Status.REFUTED, Status.INCONCLUSIVE):
            return self.status
        return None


@dataclass(frozen=True)
class Evidence:
    """A check's own verdict, a one-line summary, details (JSON-ready) and its sub-steps.

    ``status`` is what the check itself found: a verdict (``refuted``, ``erratum``,
    ``inconclusive``) or, when the statement follows from its steps, the strongest its method
    can give (``proved`` for a sympy derivation). The status a statement gets is computed from
    it and from ``steps`` and ``rests_on`` by :func:`weakest_link`, never taken from
    ``status`` alone.
    """

    status: Status
    summary: str
    details: dict[str, Any] = field(default_factory=dict)
    steps: tuple[Step, ...] = ()


@dataclass(frozen=True)
class Obligation:
    """One proof obligation of the ledger.

    ``check`` proves the statement in general (symbolic parameters, or the Sec. VI values for
    the certified statements). ``instance``, when given, checks the statement directly for one
    parameter set, and with ``--param`` its verdict replaces the general one (the general
    steps and ``rests_on`` still count). ``direct=True`` marks a statement of a proposition:
    with ``--param`` its status is whatever ``instance`` finds, whatever the hypotheses.
    ``rests_on`` names the obligations (``"L-lsat"``) or steps (``"P2-eq21/corrected"``) the
    argument uses; their computed statuses enter the weakest link.
    """

    id: str
    equations: str
    title: str
    statement: Callable[[], Any]
    hypotheses: tuple[str, ...]
    check: Callable[[], Evidence]
    instance: Callable[[Params], Evidence] | None = None
    direct: bool = False
    rests_on: tuple[str, ...] = ()


def weakest_link(own: Status, links: Iterable[Status]) -> Status:
    """The status of a statement from its own verdict and the statuses it rests on.

    Parameters
    ----------
    own
        The verdict of the statement's own check.
    links
        The statuses of its steps and of the statements it rests on (an erratum enters as
        the status of its corrected form, see :attr:`LedgerEntry.support`).

    Returns
    -------
    Status
        In this order of precedence: ``refuted`` if ``own`` is (a re-checked witness stands
        whatever the argument); ``hypothesis-violated`` if ``own`` or any link is (the
        argument needs that hypothesis too); ``inconclusive`` if a link is refuted or
        inconclusive (the argument is broken: the statement is not established; an
        ``erratum`` link not resolved to its corrected form counts as broken too);
        ``erratum`` if ``own`` is and every link is at least ``checked`` (else the weakest
        link); otherwise the weakest of ``own`` and the links in :data:`STRENGTH` order.
    """
    links = list(links)
    if own is Status.REFUTED:
        return own
    if own is Status.HYPOTHESIS_VIOLATED or Status.HYPOTHESIS_VIOLATED in links:
        return Status.HYPOTHESIS_VIOLATED
    if any(s in (Status.REFUTED, Status.INCONCLUSIVE, Status.ERRATUM) for s in links):
        return Status.INCONCLUSIVE
    weakest = min(links, key=STRENGTH.__getitem__, default=Status.PROVED)
    if own is Status.ERRATUM:
        return own if STRENGTH[weakest] >= STRENGTH[Status.CHECKED] else weakest
    return min(own, weakest, key=STRENGTH.__getitem__)


@dataclass(frozen=True)
class LedgerEntry:
    """The outcome of one obligation, as printed by ``fovca prove``.

    ``status`` is computed (:func:`weakest_link`); ``own_status`` is the check's own verdict;
    ``rests_on`` maps each id the obligation rests on to the status it lent; ``steps`` are the
    sub-obligations ``<id>/<name>``.
    """

    id: str
    equations: str
    title: str
    status: Status
    evidence: str
    hypotheses: tuple[str, ...]
    violated: tuple[str, ...]
    statement: str
    details: dict[str, Any]
    own_status: Status | None = None
    steps: tuple[Step, ...] = ()
    rests_on: dict[str, str] = field(default_factory=dict)

    @property
    def support(self) -> Status:
        """The status this entry lends what rests on it (an erratum: its corrected form)."""
        if self.status is not Status.ERRATUM:
            return self.status
        lent = [s.link() for s in self.steps] + [Status(v) for v in self.rests_on.values()]
        return weakest_link(Status.PROVED, [s for s in lent if s is not None])

    def step(self, name: str) -> Step:
        """The sub-obligation ``name`` (KeyError names the known steps)."""
        for s in self.steps:
            if s.name == name:
                return s
        known = ", ".join(s.name for s in self.steps)
        raise KeyError(f"{self.id} has no step {name!r}; known: {known}")

    def to_dict(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "equations": self.equations,
            "title": self.title,
            "status": str(self.status),
            "own_status": str(self.own_status or self.status),
            "evidence": self.evidence,
            "hypotheses": list(self.hypotheses),
            "hypotheses_violated": list(self.violated),
            "statement": self.statement,
            "rests_on": dict(self.rests_on),
            "steps": [
                {
                    "id": f"{self.id}/{s.name}",
                    "status": str(s.status),
                    "text": s.text,
                    "rests": s.rests,
                    "details": _json_ready(s.details),
                }
                for s in self.steps
            ],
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


Resolver = Callable[[str], Status]
"""Maps an id the obligation rests on (``"X"`` or ``"X/step"``) to the status it lends."""


PROOF_LIBRARIES = ("sympy", "flint")
"""The libraries a check calls: a failure of theirs is no verdict on the statement."""


def checked(check: Callable[..., Evidence], *args: Any) -> Evidence:
    """``check(*args)``; a failure of sympy or python-flint inside it is ``inconclusive``.

    A solver that raises (``NotImplementedError`` from ``solveset``, a ``PolynomialError``,
    an arb ball that cannot be evaluated) has decided nothing: the evidence says which
    library failed, in its own words, and never lends the statement a status.
    """
    try:
        with calling(PROOF_LIBRARIES, getattr(check, "__name__", "check")):
            return check(*args)
    except LibraryFailure as failure:
        return Evidence(Status.INCONCLUSIVE, f"not established: {failure.line}",
                        {"library_failure": failure.line})  # fmt: skip


def evaluate(ob: Obligation, params: Params | None, resolve: Resolver) -> LedgerEntry:
    """Run one obligation, in general (``params=None``) or for one parameter set.

    Parameters
    ----------
    ob
        The obligation.
    params
        ``None`` for the general statement; otherwise its hypotheses are checked for these
        values and, when they hold, ``ob.instance`` (if any) gives the verdict.
    resolve
        Status of each id in ``ob.rests_on`` (:func:`resolver`; the package's
        :func:`fovca_verify.symbolic.evaluate` resolves them from the whole ledger).

    Returns
    -------
    LedgerEntry
        With the status computed by :func:`weakest_link`.
    """
    general = checked(ob.check)
    violated: tuple[str, ...] = ()
    evidence, steps = general, general.steps
    if params is not None:
        broken = {h.name: str(h) for h in params.hypotheses_violated()}
        violated = tuple(h for h in ob.hypotheses if h in broken)
        if ob.direct and ob.instance is not None:
            evidence = checked(ob.instance, params)
            steps = evidence.steps
        elif violated:
            at_values = checked(ob.instance, params) if ob.instance is not None else None
            summary = "breaks " + "; ".join(broken[h] for h in violated)
            details: dict[str, Any] = {"violated": [broken[h] for h in violated]}
            if at_values is not None:
                summary += f" | at these values: {at_values.summary}"
                details["at_values"] = {"status": str(at_values.status), **at_values.details}
            evidence = Evidence(Status.HYPOTHESIS_VIOLATED, summary, details)
        elif ob.instance is not None:
            at_values = checked(ob.instance, params)
            steps = _merge_steps(general.steps, at_values.steps)
            summary = general.summary
            if at_values.summary != general.summary:
                summary = f"{general.summary} | at these values: {at_values.summary}"
            evidence = Evidence(
                at_values.status, summary, {**general.details, "at_values": at_values.details}
            )
    lent = {identifier: resolve(identifier) for identifier in ob.rests_on}
    links = [s.link() for s in steps] + list(lent.values())
    status = weakest_link(evidence.status, [s for s in links if s is not None])
    return LedgerEntry(
        id=ob.id,
        equations=ob.equations,
        title=ob.title,
        status=status,
        evidence=evidence.summary + _weakened(evidence.status, status, steps, lent),
        hypotheses=ob.hypotheses,
        violated=violated,
        statement=str(ob.statement()),
        details=evidence.details,
        own_status=evidence.status,
        steps=steps,
        rests_on={k: str(v) for k, v in lent.items()},
    )


def _merge_steps(general: Sequence[Step], at_values: Sequence[Step]) -> tuple[Step, ...]:
    """The general steps, each replaced by the instance's step of the same name if any."""
    names = {s.name for s in general}
    override = {s.name: s for s in at_values}
    return tuple(override.get(s.name, s) for s in general) + tuple(
        s for s in at_values if s.name not in names
    )


def _weakened(own: Status, status: Status, steps: Sequence[Step], lent: dict[str, Status]) -> str:
    """`` [<status>: rests on ...]`` when the links, not the check, set the status."""
    if status is own:
        return ""

    def weak(link: Status | None) -> bool:
        return link is not None and (link is status or link not in STRENGTH)

    culprits = [f"{s.name} {s.status}" for s in steps if weak(s.link())] + [
        f"{k} {v}" for k, v in lent.items() if weak(v)
    ]
    return f" [{status}: rests on {', '.join(culprits) or 'a weaker link'}]"


class _Resolver:
    """Evaluates the obligations an obligation rests on, each once, with the same params."""

    def __init__(self, obligations: Iterable[Obligation], params: Params | None) -> None:
        self.by_id = {ob.id: ob for ob in obligations}
        self.params = params
        self.done: dict[str, LedgerEntry] = {}
        self.running: list[str] = []

    def entry(self, identifier: str) -> LedgerEntry:
        if identifier not in self.done:
            if identifier in self.running:
                raise ValueError(f"obligations rest on each other: {' -> '.join(self.running)}")
            if identifier not in self.by_id:
                raise KeyError(f"rests on unknown obligation {identifier!r}")
            self.running.append(identifier)
            try:
                self.done[identifier] = evaluate(self.by_id[identifier], self.params, self.status)
            finally:
                self.running.pop()
        return self.done[identifier]

    def status(self, identifier: str) -> Status:
        head, _, step = identifier.partition("/")
        entry = self.entry(head)
        # a step is a general fact (its status does not depend on params); a whole statement
        # at these values lends its own status (hypothesis-violated included)
        return entry.step(step).status if step else entry.support


def resolver(obligations: Iterable[Obligation], params: Params | None) -> Resolver:
    """The status each of ``obligations`` lends at ``params``, each evaluated once on demand."""
    return _Resolver(obligations, params).status


def run_ledger(
    obligations: Iterable[Obligation], params: Params | None = None
) -> list[LedgerEntry]:
    """Evaluate every obligation (see :func:`evaluate`); each is evaluated once."""
    obligations = tuple(obligations)
    resolver = _Resolver(obligations, params)
    return [resolver.entry(ob.id) for ob in obligations]


def any_refuted(entries: Sequence[LedgerEntry]) -> bool:
    """Whether any entry is refuted (an erratum alone is not a refutation)."""
    return any(e.status is Status.REFUTED for e in entries)


def count_statuses(entries: Sequence[LedgerEntry], steps: bool = False) -> dict[str, int]:
    """How many entries (``steps=True``: how many of their sub-steps) have each status."""
    if steps:
        statuses = [s.status for e in entries for s in e.steps]
    else:
        statuses = [e.status for e in entries]
    counts: dict[str, int] = {}
    for status in statuses:
        counts[str(status)] = counts.get(str(status), 0) + 1
    return counts
