"""The paper's claims, each with a verdict in words computed from the evidence of a verify run.

:func:`paper_claims` reads plain JSON data — the ledger rows (``LedgerEntry.to_dict()``), the
campaign summaries, the counterexamples they wrote and the Fig. 6 study — and returns one
:class:`ClaimVerdict` per claim: Proposition 1, Proposition 2 (and with a third aircraft), the
rho boundary of Prop. 1, Fig. 6's "about 3x", "no run below 2r", and every ledger entry marked
erratum or refuted. A
verdict claims what its evidence shows and no more: a proposition is ``proved`` or
``certified`` only when every step it rests on is; simulations never prove, they only fail to
refute. ``tone`` is the colour class: ``holds`` (green) only for a claim fully proved or
certified.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

from ..files import JSONObject
from ..findings.triage import fmt_margin
from .ledger_verdict import (
    ERRATUM,
    HOLDS,
    NOT_RUN,
    OPEN,
    REFUTED,
    TOP,
    Ledger,
    first_clause,
    plural,
    proof_verdict,
    rank,
)

__all__ = [
    "ERRATUM",
    "HOLDS",
    "NOT_RUN",
    "OPEN",
    "REAL_TIERS",
    "REFUTED",
    "SQUEEZE",
    "ClaimVerdict",
    "boundary_claim",
    "errata_claims",
    "failures",
    "fig6_claim",
    "headline",
    "headline_tone",
    "paper_claims",
    "separation_claim",
    "third_aircraft_claim",
    "with_simulations",
]

REAL_TIERS = ("sampled_data", "continuous")
"""A finding is real when it is violated in one of these tiers (the triage contract)."""


@dataclass(frozen=True)
class ClaimVerdict:
    """One row of the claims table.

    ``evidence`` is a link into the report: an anchor (``#ledger-P1``) or a path relative to
    the report directory; ``headline`` the short form the report's first line uses (None: the
    row is not named there on its own).
    """

    claim: str
    verdict: str
    tone: str
    evidence: str
    evidence_label: str
    headline: str | None = None

    def to_dict(self) -> JSONObject:
        return asdict(self)


def _headline(name: str, verdict: str) -> str:
    lead, sep, rest = verdict.partition(": ")
    return f"{name} {lead} ({rest})" if sep and len(rest) <= 60 else f"{name} {lead}"


def _proposition(ledger: Ledger, name: str, label: str, roots: list[str]) -> ClaimVerdict:
    verdict, tone = proof_verdict(ledger, roots)
    weak = [i for i in ledger.closure(roots) if rank(ledger.status(i)) < TOP]
    weak = [i for i in ledger.entries if i in weak]  # rows the report's ledger table has
    anchor = roots[0] if len(roots) == 1 else (weak or roots or [name])[0]
    return ClaimVerdict(label, verdict, tone, f"#ledger-{anchor}", f"ledger {anchor}",
                        _headline(name, verdict))  # fmt: skip


def _p2_roots(ledger: Ledger) -> list[str]:
    """``P2`` when the ledger has that statement, else every ``P2-*`` step."""
    return ["P2"] if "P2" in ledger.rows else [k for k in ledger.entries if k.startswith("P2-")]


def boundary_claim(ledger: Ledger) -> list[ClaimVerdict]:
    """The rho boundary of Prop. 1 (``P1-boundary``), with rho* when the ledger gives it."""
    if "P1-boundary" not in ledger.rows:
        return []
    verdict, tone = proof_verdict(ledger, ["P1-boundary"])
    rho_star = (ledger.rows["P1-boundary"].get("details") or {}).get("rho_star")
    if isinstance(rho_star, int | float) and tone != REFUTED:
        verdict += f"; Prop. 1 holds down to rho* = {math.degrees(rho_star):.3f} deg"
    label = "the rho boundary of Prop. 1 (the paper asks rho > 0)"
    return [ClaimVerdict(label, verdict, tone, "#ledger-P1-boundary", "ledger P1-boundary")]


def errata_claims(ledger: Ledger, covered: Iterable[str]) -> list[ClaimVerdict]:
    """One row per ledger entry marked erratum or refuted, but those ``covered`` by a row."""
    rows, skip = [], set(covered)
    for ident in ledger.entries:
        row = ledger.rows[ident]
        status = str(row["status"])
        if status in ("erratum", "refuted") and ident not in skip:
            rows.append(ClaimVerdict(
                f"{row.get('equations', '')}: {row.get('title', ident)}",
                f"{status}: {first_clause(str(row['evidence']), ('; ', ': '))}",
                ERRATUM if status == "erratum" else REFUTED, f"#ledger-{ident}", f"ledger {ident}",
            ))  # fmt: skip
    return rows


def fig6_claim(fig6: Mapping[str, Any] | None) -> ClaimVerdict:
    """Fig. 6's "3 times smaller median" turn rate, from the Fig. 6 study's own judgement."""
    label = 'Fig. 6: the 3D law\'s median RMS turn rate "about 3 times" smaller than 2D'
    if fig6 is None:
        return ClaimVerdict(label, "not run", NOT_RUN, "#figures", "figures", "Fig. 6 not run")
    ratio = float(fig6["ratio_2d_over_3d"])
    agrees = [c.get("agrees") for c in fig6.get("claims", [])
              if str(c.get("claim", "")).startswith("ratio of medians")]  # fmt: skip
    others = [float(v["ratio_2d_over_3d"]) for v in (fig6.get("readings") or {}).values()]
    spread = (f" ({min(others):.2f} to {max(others):.2f} under {len(others)} other readings)"
              if others else "")  # fmt: skip
    word, tone = {(True,): ("reproduced", HOLDS), (False,): ("not reproduced", OPEN)}.get(
        tuple(agrees), ("not judged", OPEN)
    )
    verdict = f"{word}: {ratio:.2f} vs about 3 in {fig6['runs']} runs{spread}"
    link = str(fig6.get("claims_md", "figures/fig6/claims.md"))
    return ClaimVerdict(label, verdict, tone, link, link, f'Fig. 6 "about 3x" {word} ({ratio:.2f})')


def _tier_words(triages: Sequence[Mapping[str, Any]]) -> str:
    """The statuses the confirming tiers reached, e.g. ``sampled_data not violated``."""
    said = []
    for tier in REAL_TIERS:
        states = {str((tr["tiers"].get(tier) or {}).get("status", "not run")) for tr in triages}
        said.append(f"{tier} {' / '.join(sorted(states))}")
    return ", ".join(said)


def _finding_words(findings: Sequence[Mapping[str, Any]]) -> tuple[str, str]:
    """What the counterexamples of one claim show, tier by tier (the triage contract)."""
    faults = [f for f in findings if f.get("kind") == "numerical-fault"]
    if faults:
        runs = plural(len(faults), "run", "runs")
        return f"numerical fault: {runs} went non-finite", str(faults[0]["file"])
    triages = [f.get("triage") or {} for f in findings]
    worst = fmt_margin(min((f["margin"] for f in findings if f.get("margin") is not None),
                           default=None))  # fmt: skip
    real = sorted({t for tr in triages for t in tr.get("real_in") or [] if t in REAL_TIERS})
    count = plural(len(findings), "counterexample", "counterexamples")
    if real:
        words = f"refuted: {count}, real in {' and '.join(real)}, worst margin {worst}"
    elif all(isinstance(tr.get("tiers"), Mapping) for tr in triages):
        words = f"violated as simulated only: {count}, worst margin {worst}; {_tier_words(triages)}"
    else:  # records from before the tiers: their own verdict line, tiers unknown
        said = "; ".join(dict.fromkeys(str(tr.get("verdict", "not triaged")) for tr in triages))
        words = f"violated as simulated: {count}, worst margin {worst} (triage: {said})"
    return words, str(findings[0]["file"])


def separation_claim(
    campaigns: Sequence[Mapping[str, Any]],
    findings: Sequence[Mapping[str, Any]],
    fig6: Mapping[str, Any] | None,
    two_r: float,
    subject: str | None = None,
) -> ClaimVerdict:
    """The claim "no run below 2r", from the separation campaigns and Fig. 6 (never proof);
    the campaigns' runs are of ``subject`` when given (then Fig. 6, of the paper's law, is
    left out)."""
    label = "no run comes closer than 2r (separation, Sec. II; Fig. 6)"
    if subject is not None:
        label, fig6 = f"no run of {subject} comes closer than 2r (separation, Sec. II)", None
    mine = [c for c in campaigns if c["property"] == "separation"]
    searched = sum(int(c["simulations"]) for c in mine)
    margins = [float(c["best_margin"]) for c in mine if c.get("best_margin") is not None]
    random_runs = int(fig6["runs"]) if fig6 is not None else 0
    if fig6 is not None:
        margins.append(float(fig6["min_distance_3d"]) - two_r)
    bad = [f for f in findings if f.get("property") == "separation"]
    if bad:
        words, link = _finding_words(bad)
        return ClaimVerdict(label, words, REFUTED, link, link)
    faults = sum(int(c.get("numerical_faults") or 0) for c in mine)  # counted, none written
    if faults:
        words = f"numerical fault: {plural(faults, 'simulation', 'simulations')} went non-finite"
        return ClaimVerdict(label, words, REFUTED, "#campaigns", "campaigns")
    if fig6 is not None:
        link = str(fig6.get("claims_md", "figures/fig6/claims.md"))
        below, unfinished = int(fig6.get("below_2r_3d", 0)), int(fig6.get("not_ok_3d", 0))
        if below:
            words = f"refuted: {below} of {random_runs} Fig. 6 runs below 2r"
            return ClaimVerdict(label, words, REFUTED, link, link)
        if unfinished:  # stopped without contact: went non-finite
            words = f"numerical fault: {unfinished} of {random_runs} Fig. 6 runs went non-finite"
            return ClaimVerdict(label, words, REFUTED, link, link)
    if searched + random_runs == 0:
        return ClaimVerdict(label, "not tested", NOT_RUN, "#campaigns", "campaigns")
    parts = [f"{searched} searched"] * bool(mine) + [f"{random_runs} of Fig. 6"] * bool(fig6)
    verdict = (f"not refuted in {searched + random_runs} simulations ({', '.join(parts)}), "
               f"best margin {fmt_margin(min(margins, default=None))}")  # fmt: skip
    return ClaimVerdict(label, verdict, OPEN, "#campaigns", "campaigns")


SQUEEZE = "squeeze"
"""The search space of three aircraft built to break Prop. 2's two-aircraft argument."""


def _space(record: Mapping[str, Any]) -> str:
    return str((record.get("space") or {}).get("space", ""))


def third_aircraft_claim(
    ledger: Ledger, campaigns: Sequence[Mapping[str, Any]], findings: Sequence[Mapping[str, Any]]
) -> list[ClaimVerdict]:
    """Prop. 2 with a third aircraft: the paper proves two. The ledger's ``P2-eq24-N`` says
    whether eq. (24) carries over; the ``squeeze`` campaigns whether a collision or a turn
    violation follows (their counterexamples, or the simulations spent and the best margins:
    never a proof, so never green)."""
    mine = [c for c in campaigns if _space(c) == SQUEEZE]
    if "P2-eq24-N" not in ledger.rows and not mine:
        return []
    label = "Proposition 2 with a third aircraft (the paper argues for two; eq. (24), N = 3)"
    status = ledger.status("P2-eq24-N") if "P2-eq24-N" in ledger.rows else None
    said = {
        "proved": "eq. (24) fails with a third aircraft (P2-eq24-N proved)",
        None: "eq. (24) with three aircraft not in the ledger",
    }.get(status, f"P2-eq24-N {status}")
    bad = [f for f in findings if str(f.get("where", "")).startswith(f"{SQUEEZE} /")]
    if bad:
        words, link = _finding_words(bad)
        tone = OPEN if words.startswith("violated as simulated only") else REFUTED
        return [ClaimVerdict(label, f"{words} in the squeeze space; {said}", tone, link, link)]
    if not mine:
        return [ClaimVerdict(label, f"not searched (no squeeze campaign); {said}", OPEN,
                             "#ledger-P2-eq24-N", "ledger P2-eq24-N")]  # fmt: skip
    searched = sum(int(c["simulations"]) for c in mine)
    best = ", ".join(f"{c['property']} {fmt_margin(c.get('best_margin'))}" for c in mine)
    verdict = (f"{said}; no violation found in {searched} simulations of the squeeze space "
               f"(best margins: {best})")  # fmt: skip
    return [ClaimVerdict(label, verdict, OPEN, "#campaigns", "campaigns")]


def with_simulations(
    claim: ClaimVerdict, name: str, prop: str, findings: Sequence[Mapping[str, Any]]
) -> ClaimVerdict:
    """A proposition's verdict with the counterexamples of its property: one real in
    sampled-data or continuous time (or of unknown tiers) refutes it in simulation, whatever
    the ledger says (a model mismatch worth reading); one violated only as simulated is
    reported, amber."""
    bad = [f for f in findings if f.get("property") == prop]
    if not bad:
        return claim
    words, link = _finding_words(bad)
    lead = words.split(":")[0]  # refuted / violated as simulated (only) / numerical fault
    # The propositions speak of continuous time: a step-size artefact does not refute them.
    tone = OPEN if lead == "violated as simulated only" else REFUTED
    return ClaimVerdict(claim.claim, f"{words} in {prop} campaigns (ledger: {claim.verdict})",
                        tone, link, link, f"{name} {lead} ({prop} campaigns)")  # fmt: skip


def paper_claims(
    ledger: Sequence[Mapping[str, Any]],
    campaigns: Sequence[Mapping[str, Any]],
    findings: Sequence[Mapping[str, Any]],
    fig6: Mapping[str, Any] | None,
    two_r: float,
    subject: str | None = None,
) -> list[ClaimVerdict]:
    """Every claim of the paper with its verdict, Proposition 1 first.

    Parameters
    ----------
    ledger
        The ledger rows, as ``LedgerEntry.to_dict()`` gives them.
    campaigns
        The campaign summaries (``property``, ``simulations``, ``best_margin``).
    findings
        One mapping per counterexample written: ``property``, ``file`` (relative to the
        report), ``margin``, ``kind`` and ``triage`` (with or without ``tiers``).
    fig6
        The Fig. 6 study (``Fig6Result.to_dict()`` plus ``claims_md``), or None if not run.
    two_r
        The collision distance ``2r``.
    subject
        The controller the campaigns ran, when it is not the paper's law: its runs say
        nothing about the paper's propositions, only about "no run below 2r" for it.

    Returns
    -------
    list of ClaimVerdict
        Props. 1 and 2, Prop. 2 with a third aircraft (the paper's law only), the rho
        boundary, Fig. 6, "no run below 2r", then each erratum.
    """
    book = Ledger(ledger)
    p1 = _proposition(book, "Prop. 1", "Proposition 1: mutually blind aircraft never close in",
                      ["P1"])  # fmt: skip
    p2_roots = _p2_roots(book)
    p2 = _proposition(book, "Prop. 2", "Proposition 2: an encounter at full avoidance weight "
                      "turns away", p2_roots)  # fmt: skip
    if subject is None:
        p1 = with_simulations(p1, "Prop. 1", "blind-approach", findings)
        p2 = with_simulations(p2, "Prop. 2", "turn-bound", findings)
    return [
        p1,
        p2,
        *(third_aircraft_claim(book, campaigns, findings) if subject is None else []),
        *boundary_claim(book),
        fig6_claim(fig6),
        separation_claim(campaigns, findings, fig6, two_r, subject),
        *errata_claims(book, {"P1", "P1-boundary", "P2"}),
    ]


def failures(
    refuted: Sequence[str], found: Sequence[str], claims: Sequence[ClaimVerdict]
) -> list[str]:
    """Why the exit code is 1, in words (empty: it is 0).

    ``refuted`` are the refuted ledger ids, ``found`` the campaigns (``space/property``) with a
    counterexample; a claim refuted by other evidence (Fig. 6's runs) counts too.
    """
    failed = [f"refuted: {', '.join(refuted)}"] * bool(refuted)
    failed += [f"counterexamples in {', '.join(found)}"] * bool(found)
    return failed or [f"refuted: {c.claim}" for c in claims if c.tone == REFUTED]


def headline(claims: Sequence[ClaimVerdict], simulations: int, failed: Sequence[str]) -> str:
    """The report's first line: what was shown, in words (``failed``: why the exit code is 1)."""
    lead = ("; ".join(failed) if failed
            else f"no counterexample found in {simulations} campaign simulations")  # fmt: skip
    named = [c.headline for c in claims if c.headline]
    errata = sum(c.tone == ERRATUM for c in claims)
    return "; ".join([lead, *named] + [plural(errata, "erratum", "errata")] * bool(errata))


def headline_tone(claims: Sequence[ClaimVerdict], failed: bool) -> str:
    """Red when the exit code is 1, green only when every claim holds, amber otherwise."""
    if failed or any(c.tone == REFUTED for c in claims):
        return REFUTED
    return HOLDS if claims and all(c.tone == HOLDS for c in claims) else OPEN
