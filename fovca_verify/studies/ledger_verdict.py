"""A statement's verdict from the proof ledger: what it rests on and its weakest links.

:class:`Ledger` reads the ledger rows (``LedgerEntry.to_dict()``) as a graph of what each row
rests on; :func:`proof_verdict` words the verdict of a statement from the weakest steps under
it. A statement is ``proved`` or ``certified`` only when every step it rests on is. The tones
are the colour classes of the claims table (:mod:`fovca_verify.studies.claims`).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = [
    "ERRATUM",
    "HOLDS",
    "NOT_RUN",
    "OPEN",
    "RANK",
    "REFUTED",
    "STEP_WORDS",
    "TOP",
    "Ledger",
    "first_clause",
    "plural",
    "proof_verdict",
    "rank",
    "steps_words",
]

HOLDS, OPEN, ERRATUM, REFUTED, NOT_RUN = "holds", "open", "erratum", "refuted", "not-run"
"""Tones: fully proved or certified; shown in part only; the paper as printed is wrong;
refuted (a witness, a counterexample or a numerical fault); no evidence gathered."""

RANK = {
    "refuted": 0, "hypothesis-violated": 1, "inconclusive": 2, "informal": 3, "checked": 4,
    "certified": 5, "erratum": 6, "proved": 6,
}  # fmt: skip
"""Weakest link first. An erratum step counts as its corrected form, which the ledger proves;
a status this module does not know ranks as inconclusive."""
TOP = RANK["certified"]
STEP_WORDS = {
    "informal": "informal step",
    "inconclusive": "inconclusive step",
    "checked": "step checked numerically only",
    "hypothesis-violated": "step whose hypotheses the parameters break",
}
"""How a weak step is counted (``step`` becomes ``steps`` for more than one)."""


def rank(status: str) -> int:
    """The strength of a status in :data:`RANK` (an unknown one ranks as inconclusive)."""
    return RANK.get(status, RANK["inconclusive"])


def first_clause(text: str, cuts: Sequence[str] = ("; ", " | "), limit: int = 140) -> str:
    """The lead of an evidence line (the report links to the rest)."""
    for cut in cuts:
        text = text.split(cut)[0]
    return text if len(text) <= limit else text[: limit - 3] + "..."


def plural(n: int, one: str, many: str) -> str:
    """``n`` and the word for it: ``1 step``, ``2 steps``."""
    return f"{n} {one if n == 1 else many}"


def steps_words(n: int, words: str) -> str:
    """:func:`plural` for a :data:`STEP_WORDS` phrase (its first ``step`` made plural)."""
    return plural(n, words, words.replace("step", "steps", 1))


class Ledger:
    """The ledger rows by id and what each rests on.

    A row rests on the ids of its ``rests_on`` (a list, or a mapping id -> status lent, at the
    top level or in ``details``) and on its ``steps`` (``<id>/<name>`` sub-obligations, each a
    row of its own here) whose ``rests`` is not false: a cross-check that cannot move the
    status is not a link. An id known only from a ``rests_on`` mapping is a row with the
    status lent. Rows with neither rest on nothing.
    """

    def __init__(self, rows: Iterable[Mapping[str, Any]]) -> None:
        self.rows: dict[str, Mapping[str, Any]] = {}
        self.links: dict[str, list[str]] = {}
        self.entries: list[str] = []
        """The ids of the ledger's own rows (not their steps), in order."""
        for row in rows:
            self.entries.append(str(row["id"]))
            self._add(row)
        for ident, row in list(self.rows.items()):
            lent = self._rests_on(row)
            for k, v in lent.items() if isinstance(lent, Mapping) else ():
                self.rows.setdefault(str(k), {"id": str(k), "status": str(v),
                                              "evidence": f"status lent to {ident}"})  # fmt: skip

    def _add(self, row: Mapping[str, Any]) -> None:
        ident = str(row["id"])
        steps = [st for st in row.get("steps") or [] if isinstance(st, Mapping) and "id" in st]
        self.rows[ident] = row
        listed = self._rests_on(row)
        self.links[ident] = [str(x.get("id") if isinstance(x, Mapping) else x) for x in listed]
        self.links[ident] += [str(st["id"]) for st in steps if st.get("rests", True)]
        for st in steps:
            self._add({"evidence": st.get("text", ""), **st})

    @staticmethod
    def _rests_on(row: Mapping[str, Any]) -> Any:
        return row.get("rests_on") or (row.get("details") or {}).get("rests_on") or []

    def children(self, ident: str) -> list[str]:
        """What ``ident`` rests on: its links, and ``ident/...`` rows given flat."""
        ids = self.links.get(ident, []) + [k for k in self.entries if k.startswith(ident + "/")]
        return [k for k in dict.fromkeys(ids) if k in self.rows and k != ident]

    def closure(self, roots: Sequence[str]) -> list[str]:
        """``roots`` and everything they rest on, transitively (cycles visited once)."""
        seen: list[str] = []
        todo = [r for r in roots if r in self.rows]
        while todo:
            ident = todo.pop(0)
            if ident not in seen:
                seen.append(ident)
                todo += self.children(ident)
        return seen

    def status(self, ident: str) -> str:
        return str(self.rows[ident]["status"])

    def sources(self, ids: Sequence[str]) -> list[str]:
        """The steps whose weakness is their own: weaker than everything they rest on (a
        statement whose status is inherited from a weak step is not counted again)."""
        out = []
        for ident in ids:
            below = [rank(self.status(c)) for c in self.children(ident)]
            own = rank(self.status(ident))
            if own < TOP and (not below or own < min(below)):
                out.append(ident)
        return out


def proof_verdict(ledger: Ledger, roots: Sequence[str]) -> tuple[str, str]:
    """The verdict and tone of a statement from the weakest links of what it rests on."""
    ids = ledger.closure(roots)
    if not ids:
        return "not in the ledger", NOT_RUN
    weak = ledger.sources(ids)
    if len(roots) == 1 and ledger.status(ids[0]) == "refuted":  # a witness against it
        return f"refuted: {ids[0]} ({first_clause(str(ledger.rows[ids[0]]['evidence']))})", REFUTED
    refuted = [i for i in weak if ledger.status(i) == "refuted"]
    if refuted:  # a step refuted: the proof is broken, the statement not refuted
        evidence = first_clause(str(ledger.rows[refuted[0]]["evidence"]))
        return f"not established: rests on refuted {', '.join(refuted)} ({evidence})", OPEN
    if len(roots) == 1 and ledger.status(ids[0]) == "erratum":  # the statement as printed
        return f"erratum: {first_clause(str(ledger.rows[ids[0]]['evidence']))}", ERRATUM
    if not weak:
        statuses = {ledger.status(i) for i in ids}
        errata = [i for i in ids if ledger.status(i) == "erratum"]
        word = "certified" if "certified" in statuses else "proved"
        return word + (f" (with {', '.join(errata)} corrected)" if errata else ""), HOLDS
    if weak == [ids[0]] and len(roots) == 1:  # the statement alone is weak
        status, evidence = ledger.status(ids[0]), str(ledger.rows[ids[0]]["evidence"])
        if status == "checked":
            return "checked numerically only", OPEN
        if status in ("inconclusive", "hypothesis-violated") or status not in STEP_WORDS:
            lead = "not established at these parameters" if status != "inconclusive" else status
            return f"{lead}: {first_clause(evidence)}", OPEN
    counts = sorted(Counter(ledger.status(i) for i in weak).items(), key=lambda sn: rank(sn[0]))
    parts = [steps_words(n, STEP_WORDS.get(s, f"step '{s}'")) for s, n in counts]
    return "proof incomplete: " + ", ".join(parts), OPEN
