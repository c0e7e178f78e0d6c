"""The verdict about a controller under test that is not the paper's law (``fovca verify
--controller MOD:NAME``): its own verdict per property, the ledger statements covering it with
their hypotheses checked on its runs, and the ledger's verdicts labelled as the paper's law's."""

import re

from fovca_verify.studies.claims import NOT_RUN, OPEN, REFUTED
from fovca_verify.studies.controller_verdict import (
    KINEMATIC_BOUND,
    PAPERS_LAW,
    subject_claims,
    subject_headline,
)

SUBJECT = "my_law:buggy"


def row(ident, status):
    return {"id": ident, "equations": f"eq. of {ident}", "title": f"title of {ident}",
            "status": status, "evidence": "evidence; more", "details": {}}  # fmt: skip


def ledger(**status):
    s = {"P1": "certified", KINEMATIC_BOUND: "proved", "P2-eq20": "proved",
         "P2-limit": "informal", "E-eq3": "erratum", **status}  # fmt: skip
    return [row(i, st) for i, st in s.items() if st is not None]


def campaign(prop, best=0.5, sims=300, found=(), first=None, space="pair", faults=0):
    return {"property": prop, "simulations": sims, "best_margin": best, "method": "cem",
            "space": {"space": space}, "counterexamples": list(found),
            "first_counterexample_at": first, "numerical_faults": faults}  # fmt: skip


def finding(prop, real_in=("as_simulated", "sampled_data", "continuous"), margin=-0.0128):
    return {"property": prop, "where": f"pair / {prop}", "kind": "violation", "margin": margin,
            "file": f"campaigns/pair-{prop}/cx-0.json",
            "triage": {"real_in": list(real_in), "tiers": {}}}  # fmt: skip


PROPS = ("separation", "blind-approach", "input-bounds", "turn-bound")


def run(campaigns, findings=(), book=None, props=PROPS):
    own, paper = subject_claims(book or ledger(), campaigns, list(findings), 2.0, SUBJECT, props)
    refuted = [r["id"] for r in (book or ledger()) if r["status"] == "refuted"]
    return own, paper, subject_headline(SUBJECT, own, paper, refuted)


def clean():
    return [campaign(p) for p in PROPS]


def test_a_refuted_property_names_witness_tier_and_simulation():
    found = [campaign("separation", -0.02, found=["cx-0.json"], first=59), *clean()[1:]]
    own, _, line = run(found, [finding("separation")])
    sep = own[0]
    assert sep.tone == REFUTED and sep.claim == f"separation of {SUBJECT} (its campaigns)"
    assert sep.verdict == ("refuted: margin -0.0128, real in sampled_data and continuous; "
                           "witness campaigns/pair-separation/cx-0.json (simulation 59 of 300 "
                           "by cem in pair)")  # fmt: skip
    assert line.startswith(f"{SUBJECT}: separation refuted: margin -0.0128, real in ")
    assert "blind-approach not refuted in 300 by cem" in line


def test_a_clean_property_is_not_refuted_in_n_and_a_vacuous_one_says_so():
    own, _, _ = run([campaign("separation", 1.0, 200), campaign("separation", 2.0, 100),
                     campaign("turn-bound", None)], props=("separation", "turn-bound"))  # fmt: skip
    assert own[0].verdict == "not refuted in 300 simulations by cem, best margin +1"
    assert own[0].tone == OPEN
    assert own[1].verdict.startswith("vacuous: the property never applied in 300 simulations")
    assert own[1].tone == NOT_RUN


def test_the_ledger_is_the_papers_law_and_certified_only_there():
    own, paper, line = run(clean())
    assert all(c.claim.startswith(f"{PAPERS_LAW}: ") for c in paper)
    assert not any(c.claim.startswith("no run") for c in paper)  # its runs are its own rows
    mine, _, theirs = line.partition(f" | {PAPERS_LAW}: ")
    assert mine.startswith(f"{SUBJECT}: ") and "Prop. 1 certified" in theirs
    assert "certified" not in mine  # the kinematic bound is proved, not certified
    assert not any("certified" in c.verdict for c in own)


def test_the_kinematic_bound_covers_it_on_its_checked_hypotheses():
    own, _, line = run(clean())
    cover = own[-1]
    assert cover.claim.startswith(f"Prop. 1's kinematic bound for {SUBJECT}")
    assert "speed within [v_minus, v_plus]" in cover.claim and "l_sat(v)" in cover.claim
    assert cover.verdict.startswith(
        f"proved for any controller within the bounds ({KINEMATIC_BOUND})"
    )
    assert (
        "held on every step of its 300 input-bounds simulations (checked on runs" in cover.verdict
    )
    assert cover.tone == OPEN  # hypotheses checked on runs: never green
    assert "covered by Prop. 1's proved kinematic bound if its bounds hold" in line
    certified, _, _ = run(clean(), book=ledger(**{KINEMATIC_BOUND: "certified"}))
    assert certified[-1].verdict.startswith("certified for any controller within the bounds")


def test_broken_hypotheses_or_a_weak_bound_drop_the_cover():
    bounds = [*clean()[:2], campaign("input-bounds", -0.3, found=["cx-0.json"], first=3),
              clean()[3]]  # fmt: skip
    own, _, line = run(bounds, [finding("input-bounds")])
    assert own[-1].verdict.startswith("does not cover it: the hypotheses are violated on its runs")
    assert "does not cover it (hypotheses violated)" in line
    weak, _, _ = run(clean(), book=ledger(**{KINEMATIC_BOUND: "inconclusive"}))
    assert weak[-1].verdict.startswith("the bound is inconclusive in the ledger")
    unchecked, _, _ = run(clean()[:1], props=("separation",))
    assert "not checked (no input-bounds campaign ran)" in unchecked[-1].verdict
    assert not re.search(r"\bproved for any controller within the bounds\b", unchecked[-1].verdict)
    gone, _, _ = run(clean(), book=ledger(**{KINEMATIC_BOUND: None}))
    assert not any("kinematic" in c.claim for c in gone)


def test_numerical_faults_refute_and_refuted_ledger_rows_lead_the_papers_part():
    own, _, line = run([campaign("separation", None, faults=2)], props=("separation",),
                       book=ledger(P1="refuted"))  # fmt: skip
    assert own[0].tone == REFUTED and own[0].verdict == "refuted: 2 simulations went non-finite"
    assert f"| {PAPERS_LAW}: refuted: P1" in line
