"""The per-claim verdicts of ``fovca verify``: each rule from synthetic evidence."""

import math

import pytest

from fovca_verify.studies.claims import (
    ERRATUM,
    HOLDS,
    NOT_RUN,
    OPEN,
    REFUTED,
    failures,
    fig6_claim,
    headline,
    headline_tone,
    paper_claims,
    separation_claim,
)

RHO_STAR = -0.023461115453795367


def row(ident, status, evidence="evidence; more", rests_on=None, where="top", **details):
    entry = {"id": ident, "equations": f"eq. of {ident}", "title": f"title of {ident}",
             "status": status, "evidence": evidence, "details": dict(details)}  # fmt: skip
    if rests_on is not None:
        (entry if where == "top" else entry["details"])["rests_on"] = rests_on
    return entry


def paper_ledger(**status):
    """Today's ledger in miniature: P1 certified, two informal P2 steps, three errata."""
    s = {"P1": "certified", "P1-angles": "erratum", "P1-boundary": "proved", "P2-eq20": "proved",
         "P2-eq21": "erratum", "P2-gain": "proved", "P2-limit": "informal",
         "P2-turn-away": "informal", "E-eq3": "erratum", **status}  # fmt: skip
    rows = [row(i, st) for i, st in s.items() if st is not None]
    for r in rows:
        if r["id"] == "P1-boundary":
            r["details"]["rho_star"] = RHO_STAR
    return rows


FIG6 = {"runs": 1000, "ratio_2d_over_3d": 1.0981, "min_distance_3d": 8.4, "below_2r_3d": 0,
        "claims": [{"claim": "ratio of medians 2D / 3D", "agrees": False}],
        "readings": {"a": {"ratio_2d_over_3d": 1.06}, "b": {"ratio_2d_over_3d": 1.12}},
        "claims_md": "figures/fig6/claims.md"}  # fmt: skip
CAMPAIGNS = [
    {"property": "separation", "simulations": 200, "best_margin": 1.59},
    {"property": "separation", "simulations": 50, "best_margin": 1.02},
    {"property": "blind-approach", "simulations": 200, "best_margin": 0.1},
]


def claims(ledger=None, campaigns=CAMPAIGNS, findings=(), fig6=FIG6):
    got = paper_claims(ledger or paper_ledger(), campaigns, list(findings), fig6, 2.0)
    return {c.claim.split(":")[0]: c for c in got}


def test_the_paper_today():
    c = claims()
    assert (c["Proposition 1"].verdict, c["Proposition 1"].tone) == ("certified", HOLDS)
    assert c["Proposition 1"].evidence == "#ledger-P1"
    p2 = c["Proposition 2"]
    assert (p2.verdict, p2.tone) == ("proof incomplete: 2 informal steps", OPEN)
    assert p2.evidence == "#ledger-P2-limit"  # the first weak step
    boundary = c["the rho boundary of Prop. 1 (the paper asks rho > 0)"]
    assert boundary.verdict == "proved; Prop. 1 holds down to rho* = -1.344 deg"
    errata = [x for x in c.values() if x.tone == ERRATUM]
    assert {x.evidence for x in errata} == {"#ledger-P1-angles", "#ledger-P2-eq21", "#ledger-E-eq3"}
    assert list(c)[:2] == ["Proposition 1", "Proposition 2"]


@pytest.mark.parametrize(
    ("status", "verdict", "tone"),
    [
        ("proved", "proved", HOLDS),
        ("refuted", "refuted: P1 (evidence)", REFUTED),
        ("checked", "checked numerically only", OPEN),
        ("inconclusive", "inconclusive: evidence", OPEN),
        ("informal", "proof incomplete: 1 informal step", OPEN),
        ("hypothesis-violated", "not established at these parameters: evidence", OPEN),
        ("no-such-status", "not established at these parameters: evidence", OPEN),
    ],
)
def test_p1_verdict_follows_its_status(status, verdict, tone):
    p1 = claims(paper_ledger(P1=status))["Proposition 1"]
    assert (p1.verdict, p1.tone) == (verdict, tone)


def test_a_statement_that_is_an_erratum():
    p1 = claims(paper_ledger(P1="erratum"))["Proposition 1"]
    assert (p1.verdict, p1.tone) == ("erratum: evidence", ERRATUM)


def test_p1_missing_from_the_ledger():
    p1 = claims(paper_ledger(P1=None))["Proposition 1"]
    assert (p1.verdict, p1.tone) == ("not in the ledger", NOT_RUN)


@pytest.mark.parametrize("where", ["top", "details"])
def test_p1_rests_on_a_weak_step(where):
    ledger = [r for r in paper_ledger() if r["id"] != "P1"]
    ledger += [row("P1", "certified", rests_on=["P1-closed", "P1-grid"], where=where),
               row("P1-closed", "certified"), row("P1-grid", "checked")]  # fmt: skip
    p1 = claims(ledger)["Proposition 1"]
    assert (p1.verdict, p1.tone) == ("proof incomplete: 1 step checked numerically only", OPEN)
    ledger[-1]["status"] = "refuted"  # a broken proof, not a refuted statement
    p1 = claims(ledger)["Proposition 1"]
    assert p1.verdict == "not established: rests on refuted P1-grid (evidence)"
    assert p1.tone == OPEN


def test_p2_counts_its_informal_steps_from_the_ledger():
    assert claims(paper_ledger(**{"P2-gain": "informal"}))["Proposition 2"].verdict == (
        "proof incomplete: 3 informal steps"
    )
    mixed = claims(paper_ledger(**{"P2-gain": "checked", "P2-limit": "proved"}))["Proposition 2"]
    assert mixed.verdict == "proof incomplete: 1 informal step, 1 step checked numerically only"
    done = claims(paper_ledger(**{"P2-limit": "proved", "P2-turn-away": "proved"}))
    assert (done["Proposition 2"].verdict, done["Proposition 2"].tone) == (
        "proved (with P2-eq21 corrected)", HOLDS)  # fmt: skip
    refuted = claims(paper_ledger(**{"P2-gain": "refuted"}))
    assert refuted["Proposition 2"].verdict.startswith("not established: rests on refuted P2-gain")
    assert refuted["eq. of P2-gain"].tone == REFUTED  # the refuted step has its own row


def test_p2_statement_with_rests_on_counts_each_weak_source_once():
    ledger = [r for r in paper_ledger() if not r["id"].startswith("P2-")]
    ledger += [
        row("P2", "informal", rests_on=["P2-eq21", "P2-turn-away", "P2-limit"]),
        row("P2-eq21", "erratum"), row("P2-limit", "proved"),
        row("P2-turn-away", "informal"), row("P2-turn-away/prose", "informal"),
        row("P2-unrelated", "informal"),  # not something P2 rests on
    ]  # fmt: skip
    c = claims(ledger)
    assert c["Proposition 2"].verdict == "proof incomplete: 1 informal step"
    assert c["Proposition 2"].evidence == "#ledger-P2"
    assert "eq. of P2-eq21" in c  # the erratum P2 rests on keeps its row


def _step(ident, status, rests=True):
    return {"id": ident, "status": status, "text": f"text of {ident}", "rests": rests}


def test_nested_steps_and_lent_statuses():
    """The ledger as ``LedgerEntry.to_dict`` gives it with sub-obligations: ``steps`` nested,
    ``rests`` false for cross-checks, ``rests_on`` a mapping id -> status lent."""
    ledger = [r for r in paper_ledger() if not r["id"].startswith("P2-")]
    ledger += [
        {**row("P2-eq21", "erratum"), "steps": [_step("P2-eq21/corrected", "proved"),
                                                _step("P2-eq21/code", "checked", False)]},
        {**row("P2-integral", "informal", rests_on={"P2-eq21/corrected": "proved"}),
         "steps": [_step("P2-integral/bound", "proved"),
                   _step("P2-integral/weight-throughout", "informal")]},
        {**row("P2-limit", "informal"), "steps": [_step("P2-limit/substitution", "informal")]},
        {**row("P2-turn-away", "informal",
               rests_on={"P2-integral": "informal", "P2-limit": "informal",
                         "P2-elsewhere": "proved"}),
         "steps": [_step("P2-turn-away/half-turn", "informal"),
                   _step("P2-turn-away/closed-loop", "checked")]},
    ]  # fmt: skip
    p2 = claims(ledger)["Proposition 2"]
    assert p2.verdict == "proof incomplete: 3 informal steps, 1 step checked numerically only"
    assert p2.evidence == "#ledger-P2-integral"
    ledger[-3]["steps"][1]["status"] = "proved"  # the weight shown throughout ...
    assert claims(ledger)["Proposition 2"].verdict.startswith("proof incomplete: 3 informal")
    ledger[-3]["status"] = "proved"  # ... and the ledger's weakest link recomputed
    assert claims(ledger)["Proposition 2"].verdict.startswith("proof incomplete: 2 informal")
    ledger[-4]["steps"][1]["status"] = "refuted"  # a cross-check is not a link
    assert claims(ledger)["Proposition 2"].verdict.startswith("proof incomplete: 2 informal")


def test_rests_on_cycles_end():
    ledger = [r for r in paper_ledger() if r["id"] != "P1"]
    ledger += [row("P1", "certified", rests_on=["P1-x"]), row("P1-x", "proved", rests_on=["P1"])]
    assert claims(ledger)["Proposition 1"].verdict == "certified"


def test_fig6_verdicts():
    assert fig6_claim(FIG6).verdict == (
        "not reproduced: 1.10 vs about 3 in 1000 runs (1.06 to 1.12 under 2 other readings)"
    )
    assert fig6_claim(FIG6).tone == OPEN
    agreeing = {**FIG6, "ratio_2d_over_3d": 2.9, "readings": {},
                "claims": [{"claim": "ratio of medians 2D / 3D", "agrees": True}]}  # fmt: skip
    good = fig6_claim(agreeing)
    assert (good.verdict, good.tone) == ("reproduced: 2.90 vs about 3 in 1000 runs", HOLDS)
    assert fig6_claim(None).tone == NOT_RUN
    unjudged = fig6_claim({**FIG6, "claims": []})
    assert unjudged.verdict.startswith("not judged: 1.10") and unjudged.tone == OPEN


def _finding(prop="separation", **triage):
    return {"property": prop, "file": f"campaigns/pair-{prop}/cx-0.json", "margin": -0.3,
            "kind": "violation", "triage": triage}  # fmt: skip


def sep(findings=(), fig6=FIG6, campaigns=CAMPAIGNS):
    return separation_claim(campaigns, list(findings), fig6, 2.0)


def test_no_run_below_2r_is_never_more_than_not_refuted():
    c = sep()
    assert c.verdict == (
        "not refuted in 1250 simulations (250 searched, 1000 of Fig. 6), best margin +1.02"
    )
    assert c.tone == OPEN
    assert sep(fig6={**FIG6, "min_distance_3d": 2.5}).verdict.endswith("best margin +0.5")
    assert sep(campaigns=[], fig6=None).tone == NOT_RUN


def test_no_run_below_2r_refuted():
    tiers = {"as_simulated": {"status": "violated"}, "sampled_data": {"status": "violated"},
             "continuous": {"status": "inconclusive"}}  # fmt: skip
    real = sep([_finding(tiers=tiers, real_in=["as_simulated", "sampled_data"])])
    assert (real.tone, real.evidence) == (REFUTED, "campaigns/pair-separation/cx-0.json")
    assert real.verdict == "refuted: 1 counterexample, real in sampled_data, worst margin -0.3"
    artefact = {**tiers, "sampled_data": {"status": "not violated"}}
    only = sep([_finding(tiers=artefact, real_in=["as_simulated"])]).verdict
    assert only.startswith("violated as simulated only: 1 counterexample")
    assert "sampled_data not violated, continuous inconclusive" in only
    old = sep([_finding(verdict="time-step artefact: gone at finer steps")]).verdict
    assert old.endswith("(triage: time-step artefact: gone at finer steps)")
    fault = sep([{**_finding(), "kind": "numerical-fault"}])
    assert (fault.verdict, fault.tone) == ("numerical fault: 1 run went non-finite", REFUTED)
    below = sep(fig6={**FIG6, "below_2r_3d": 3, "not_ok_3d": 3})
    assert (below.verdict, below.tone) == ("refuted: 3 of 1000 Fig. 6 runs below 2r", REFUTED)
    nan = sep(fig6={**FIG6, "not_ok_3d": 2})
    assert (nan.verdict, nan.tone) == ("numerical fault: 2 of 1000 Fig. 6 runs went non-finite",
                                       REFUTED)  # fmt: skip
    counted = sep(campaigns=[{**CAMPAIGNS[0], "numerical_faults": 4}])
    assert (counted.verdict, counted.tone) == ("numerical fault: 4 simulations went non-finite",
                                               REFUTED)  # fmt: skip
    other_property = sep([_finding("input-bounds")])
    assert other_property.tone == OPEN


def test_a_counterexample_refutes_its_proposition_in_simulation():
    c = claims(findings=[_finding("blind-approach", verdict="real")])
    p1 = c["Proposition 1"]
    assert p1.tone == REFUTED and p1.verdict.endswith(
        "in blind-approach campaigns (ledger: certified)"
    )
    assert p1.headline == "Prop. 1 violated as simulated (blind-approach campaigns)"
    fault = claims(findings=[{**_finding("blind-approach"), "kind": "numerical-fault"}])
    assert fault["Proposition 1"].headline == "Prop. 1 numerical fault (blind-approach campaigns)"
    assert claims(findings=[_finding("turn-bound")])["Proposition 2"].tone == REFUTED
    tiers = {"sampled_data": {"status": "not violated"}, "continuous": {"status": "not violated"}}
    artefact = claims(findings=[_finding("blind-approach", tiers=tiers, real_in=[])])
    assert artefact["Proposition 1"].tone == OPEN
    assert artefact["Proposition 1"].verdict.startswith("violated as simulated only: ")


def test_headline_words_and_colour():
    got = paper_claims(paper_ledger(), CAMPAIGNS, [], FIG6, 2.0)
    line = headline(got, 450, [])
    assert line == (
        "no counterexample found in 450 campaign simulations; Prop. 1 certified; Prop. 2 proof "
        'incomplete (2 informal steps); Fig. 6 "about 3x" not reproduced (1.10); 3 errata'
    )
    assert headline_tone(got, failed=False) == OPEN  # never green with an incomplete proof
    assert headline_tone(got, failed=True) == REFUTED
    assert headline(got, 450, ["counterexamples in pair/separation"]).startswith(
        "counterexamples in pair/separation; Prop. 1 certified"
    )


def test_green_only_when_every_claim_holds():
    from fovca_verify.studies.claims import ClaimVerdict

    shown = [ClaimVerdict("a", "proved", HOLDS, "#a", "a")]
    assert headline_tone(shown, failed=False) == HOLDS
    assert headline_tone([*shown, ClaimVerdict("b", "x", NOT_RUN, "#b", "b")], False) == OPEN
    assert headline_tone([], failed=False) == OPEN


def test_boundary_without_rho_star():
    ledger = paper_ledger()
    next(r for r in ledger if r["id"] == "P1-boundary")["details"].clear()
    boundary = claims(ledger)["the rho boundary of Prop. 1 (the paper asks rho > 0)"]
    assert boundary.verdict == "proved"
    assert math.isclose(math.degrees(RHO_STAR), -1.3442, abs_tol=1e-4)


def test_runs_of_another_controller_say_nothing_about_the_paper():
    found = [_finding("blind-approach"), _finding("separation", verdict="real")]
    got = paper_claims(paper_ledger(), CAMPAIGNS, found, FIG6, 2.0, subject="my:law")
    c = {x.claim.split(":")[0]: x for x in got}
    assert c["Proposition 1"].verdict == "certified"
    sep_row = next(x for x in got if x.claim.startswith("no run"))
    assert sep_row.claim == "no run of my:law comes closer than 2r (separation, Sec. II)"
    assert sep_row.tone == REFUTED
    clean = separation_claim(CAMPAIGNS, [], FIG6, 2.0, subject="my:law").verdict
    assert clean == "not refuted in 250 simulations (250 searched), best margin +1.02"


def test_exit_reasons():
    today = paper_claims(paper_ledger(), CAMPAIGNS, [], FIG6, 2.0)
    assert failures([], [], today) == []
    assert failures(["P1"], ["pair/separation"], today) == [
        "refuted: P1", "counterexamples in pair/separation"]  # fmt: skip
    below = paper_claims(paper_ledger(), CAMPAIGNS, [], {**FIG6, "below_2r_3d": 1}, 2.0)
    assert failures([], [], below) == [
        "refuted: no run comes closer than 2r (separation, Sec. II; Fig. 6)"]  # fmt: skip


SQUEEZE = [
    {
        "property": "separation",
        "simulations": 300,
        "best_margin": 0.3,
        "space": {"space": "squeeze"},
    },
    {
        "property": "turn-bound",
        "simulations": 300,
        "best_margin": 0.0,
        "space": {"space": "squeeze"},
    },
]
THIRD = "Proposition 2 with a third aircraft (the paper argues for two; eq. (24), N = 3)"


def test_a_third_aircraft_is_stated_from_the_ledger_and_the_squeeze_campaigns():
    ledger = paper_ledger(**{"P2-eq24-N": "proved"})
    got = {c.claim: c for c in paper_claims(ledger, CAMPAIGNS + SQUEEZE, [], FIG6, 2.0)}
    row = got[THIRD]
    assert row.tone == OPEN  # never green: the search does not prove
    assert row.verdict == (
        "eq. (24) fails with a third aircraft (P2-eq24-N proved); no violation found in 600 "
        "simulations of the squeeze space (best margins: separation +0.3, turn-bound +0)"
    )
    # a counterexample in the squeeze space refutes it; one elsewhere does not
    cx = {**_finding("separation", verdict="real"), "where": "squeeze / separation"}
    hit = {c.claim: c for c in paper_claims(ledger, CAMPAIGNS + SQUEEZE, [cx], FIG6, 2.0)}
    assert hit[THIRD].tone == REFUTED and "in the squeeze space" in hit[THIRD].verdict
    elsewhere = {**cx, "where": "pair / separation"}
    got = {c.claim: c for c in paper_claims(ledger, CAMPAIGNS + SQUEEZE, [elsewhere], FIG6, 2.0)}
    assert got[THIRD].tone == OPEN
    # without the ledger's step and the campaigns there is no row; a weak step is named
    assert THIRD not in {c.claim for c in paper_claims(paper_ledger(), CAMPAIGNS, [], FIG6, 2.0)}
    weak = paper_ledger(**{"P2-eq24-N": "checked"})
    row = {c.claim: c for c in paper_claims(weak, CAMPAIGNS, [], FIG6, 2.0)}[THIRD]
    assert row.verdict.startswith("not searched (no squeeze campaign); P2-eq24-N checked")
