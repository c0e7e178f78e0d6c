"""The verdict about the controller under test, when it is not the paper's law.

``fovca verify --controller MOD:NAME`` runs the ledger (about the paper's law) and campaigns
(about the user's controller). This module says what the campaigns show about *their*
controller, property by property (:func:`property_claims`):

* ``refuted`` — a counterexample, with its witness file, the tiers it is real in and the
  simulation that found it;
* ``not refuted in N simulations by M`` — the searched runs and the best margin (never a
  proof);
* ``vacuous`` — the property never applied in the N runs searched (no blind moment, no full
  avoidance weight): nothing was tested, as in the robustness verdicts.

and which ledger statements cover any controller within the paper's bounds
(:func:`covering_claims`). Prop. 1's kinematic bound (ledger ``P1-reduction``, eq. 16 made
exact) is one: for any aircraft flying at speed ``v`` with vertical speed ``|l| <= L``, its
share of the range rate of a mutually blind pair is at least ``v sin a - L cos a``
(``a = alpha_s - pi/2``), which with ``L = l_sat(v) = v sin(a - rho)`` (eq. 12) is positive.
It covers the user's controller on two hypotheses, the speed bounds ``v_minus <= v <= v_plus``
(eq. 2) and the vertical speed bound ``|l| <= l_sat(v)`` (eq. 12): the ``input-bounds``
campaigns check them on the controller's runs. A check on runs is not a proof, so the row
never says more than the ledger statement's status *and* "checked on N runs".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

from ..findings.triage import fmt_margin
from .claims import ClaimVerdict, failures, paper_claims
from .ledger_verdict import ERRATUM, NOT_RUN, OPEN, REFUTED, Ledger, plural

__all__ = [
    "HYPOTHESES",
    "KINEMATIC_BOUND",
    "PAPERS_LAW",
    "REAL_TIERS",
    "covering_claims",
    "hypotheses_check",
    "papers_law",
    "property_claim",
    "property_claims",
    "subject_claims",
    "subject_headline",
]

PAPERS_LAW = "the paper's law (not your controller)"
"""How the ledger's verdicts are labelled when the campaigns ran another controller."""
REAL_TIERS = ("sampled_data", "continuous")

KINEMATIC_BOUND = "P1-reduction"
"""The ledger statement of Prop. 1 that holds for any controller within the bounds."""
HYPOTHESES = "speed within [v_minus, v_plus] (eq. 2) and vertical speed |l| <= l_sat(v) (eq. 12)"
"""The hypotheses on which the kinematic bound covers a controller (the input-bounds check)."""


def _witness(campaign: Mapping[str, Any], finding: Mapping[str, Any]) -> str:
    """The refutation of one property: margin, tiers, the file and where the search found it."""
    if finding.get("kind") == "numerical-fault":
        lead = "refuted: a run went non-finite (a numerical fault)"
    else:
        triage = finding.get("triage") or {}
        real = [t for t in triage.get("real_in") or [] if t in REAL_TIERS]
        tier = (
            f"real in {' and '.join(real)}"
            if real
            else ("violated as simulated only" if triage else "not triaged")
        )
        lead = f"refuted: margin {fmt_margin(finding.get('margin'))}, {tier}"
    at = campaign.get("first_counterexample_at")
    return (
        f"{lead}; witness {finding['file']} (simulation {at} of {campaign['simulations']} by "
        f"{campaign['method']} in {campaign['space']['space']})"
    )


def property_claim(
    prop: str,
    campaigns: Sequence[Mapping[str, Any]],
    findings: Sequence[Mapping[str, Any]],
    subject: str,
) -> ClaimVerdict:
    """The verdict about ``subject`` on one property, from its campaigns (see the module)."""
    mine = [c for c in campaigns if c["property"] == prop]
    label = f"{prop} of {subject} (its campaigns)"
    if not mine:
        return ClaimVerdict(label, "not searched", NOT_RUN, "#campaigns", "campaigns",
                            f"{prop} not searched")  # fmt: skip
    searched = sum(int(c["simulations"]) for c in mine)
    methods = ", ".join(dict.fromkeys(str(c["method"]) for c in mine))
    bad = [f for f in findings if f.get("property") == prop]
    if bad:
        where = str(bad[0].get("where", "")).split(" / ")[0]
        campaign = next((c for c in mine if c["space"]["space"] == where), mine[0])
        words = _witness(campaign, bad[0])
        short = words.split("; witness")[0]
        return ClaimVerdict(label, words, REFUTED, str(bad[0]["file"]), str(bad[0]["file"]),
                            f"{prop} {short}")  # fmt: skip
    faults = sum(int(c.get("numerical_faults") or 0) for c in mine)
    if faults:
        words = f"refuted: {plural(faults, 'simulation', 'simulations')} went non-finite"
        return ClaimVerdict(label, words, REFUTED, "#campaigns", "campaigns", f"{prop} {words}")
    margins = [float(c["best_margin"]) for c in mine if c.get("best_margin") is not None]
    if not margins:
        words = (
            f"vacuous: the property never applied in {searched} simulations by {methods} "
            "(no moment it speaks of was reached)"
        )
        return ClaimVerdict(label, words, NOT_RUN, "#campaigns", "campaigns",
                            f"{prop} vacuous in {searched}")  # fmt: skip
    words = (
        f"not refuted in {searched} simulations by {methods}, "
        f"best margin {fmt_margin(min(margins))}"
    )
    return ClaimVerdict(label, words, OPEN, "#campaigns", "campaigns",
                        f"{prop} not refuted in {searched} by {methods}")  # fmt: skip


def property_claims(
    properties: Sequence[str],
    campaigns: Sequence[Mapping[str, Any]],
    findings: Sequence[Mapping[str, Any]],
    subject: str,
) -> list[ClaimVerdict]:
    """:func:`property_claim` for every property searched, in order."""
    return [property_claim(p, campaigns, findings, subject) for p in properties]


def hypotheses_check(
    campaigns: Sequence[Mapping[str, Any]], findings: Sequence[Mapping[str, Any]]
) -> tuple[bool | None, str]:
    """Whether the kinematic bound's hypotheses held on the controller's runs, in words.

    True: no input-bounds violation found (checked, not proved); False: one was found; None:
    no input-bounds campaign ran.
    """
    mine = [c for c in campaigns if c["property"] == "input-bounds"]
    if not mine:
        return None, "not checked (no input-bounds campaign ran)"
    searched = sum(int(c["simulations"]) for c in mine)
    bad = [f for f in findings if f.get("property") == "input-bounds"]
    faults = sum(int(c.get("numerical_faults") or 0) for c in mine)
    if bad or faults:
        where = f"witness {bad[0]['file']}" if bad else f"{faults} runs went non-finite"
        return False, f"violated on its runs ({where})"
    margins = [float(c["best_margin"]) for c in mine if c.get("best_margin") is not None]
    return True, (
        f"held on every step of its {searched} input-bounds simulations (checked on runs, not "
        f"proved; smallest slack {fmt_margin(min(margins, default=None))})"
    )


def covering_claims(
    ledger: Ledger, checked: tuple[bool | None, str], subject: str
) -> list[ClaimVerdict]:
    """The ledger statements that cover any controller within the paper's bounds, for
    ``subject``: Prop. 1's kinematic bound, with its hypotheses as ``checked`` on the runs
    (:func:`hypotheses_check`)."""
    if KINEMATIC_BOUND not in ledger.rows:
        return []
    status = str(ledger.status(KINEMATIC_BOUND))
    held, said = checked
    label = (
        f"Prop. 1's kinematic bound for {subject}: a mutually blind pair never closes in, for "
        f"any controller with {HYPOTHESES}"
    )
    anchor = f"#ledger-{KINEMATIC_BOUND}"
    strong = status in ("proved", "certified")
    if held is False:
        verdict = f"does not cover it: the hypotheses are {said}"
        tone = OPEN  # nothing is refuted: the statement does not apply
        short = "Prop. 1's bound does not cover it (hypotheses violated)"
    elif not strong:
        verdict = f"the bound is {status} in the ledger ({KINEMATIC_BOUND}); hypotheses {said}"
        tone, short = OPEN, f"Prop. 1's bound {status}"
    elif held is None:
        verdict = f"{status} for any controller ({KINEMATIC_BOUND}); its hypotheses {said}"
        tone, short = OPEN, f"Prop. 1's bound {status} for any controller, hypotheses not checked"
    else:
        verdict = (
            f"{status} for any controller within the bounds ({KINEMATIC_BOUND}), so it covers "
            f"{subject} if its hypotheses hold; they {said}"
        )
        tone = OPEN  # the hypotheses are checked on runs, not proved: never green
        short = f"covered by Prop. 1's {status} kinematic bound if its bounds hold (held on runs)"
    return [ClaimVerdict(label, verdict, tone, anchor, f"ledger {KINEMATIC_BOUND}", short)]


def papers_law(claim: ClaimVerdict) -> ClaimVerdict:
    """A claim of the paper relabelled as being about the paper's law (not the controller)."""
    return replace(claim, claim=f"{PAPERS_LAW}: {claim.claim}")


def subject_claims(
    ledger: Sequence[Mapping[str, Any]],
    campaigns: Sequence[Mapping[str, Any]],
    findings: Sequence[Mapping[str, Any]],
    two_r: float,
    subject: str,
    properties: Sequence[str],
) -> tuple[list[ClaimVerdict], list[ClaimVerdict]]:
    """The claims of a verify run of ``subject``: its own (per property, then the ledger
    statements covering it) and the paper's, relabelled :data:`PAPERS_LAW`.

    Parameters are those of :func:`~fovca_verify.studies.claims.paper_claims`, and the
    ``properties`` searched.
    """
    own = property_claims(properties, campaigns, findings, subject)
    own += covering_claims(Ledger(ledger), hypotheses_check(campaigns, findings), subject)
    paper = [
        c
        for c in paper_claims(ledger, campaigns, findings, None, two_r, subject)
        if not c.claim.startswith(("no run", "Fig. 6"))  # its runs are in the rows above
    ]
    return own, [papers_law(c) for c in paper]


def subject_headline(
    subject: str,
    own: Sequence[ClaimVerdict],
    paper: Sequence[ClaimVerdict],
    refuted: Sequence[str],
) -> str:
    """The report's first line for ``subject``: its verdict per property and the covering
    statements, then the ledger's verdicts as the paper's law's (``refuted``: ledger ids)."""
    mine = "; ".join(c.headline for c in own if c.headline) or "nothing searched"
    ledger = failures(refuted, [], []) + [c.headline for c in paper if c.headline]
    errata = sum(c.tone == ERRATUM for c in paper)
    ledger += [plural(errata, "erratum", "errata")] * bool(errata)
    return f"{subject}: {mine} | {PAPERS_LAW}: {'; '.join(ledger) or 'no statement'}"
