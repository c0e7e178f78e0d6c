"""Mutation tests of the ledger: break what an obligation rests on and see its status drop.

Each case monkeypatches one piece of evidence (a sign fact, an identity, the controller, a
sampling check, a sub-step, a statement it rests on) and asserts that the computed status is
weaker than the default one. The checks are cached, so every case clears the caches of the
obligations it can reach before and after it runs (``P1``'s own check is left alone: it is not
part of these obligations' logic).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
import sympy as sp
from narrow import present

from fovca_verify import Params
from fovca_verify.model.law import PaperLaw
from fovca_verify.symbolic import (
    OBLIGATIONS,
    Status,
    errata,
    evaluate,
    lemmas,
    obligation,
    prop1,
    prop2,
    tolerances,
    tools,
)
from fovca_verify.symbolic import symbols as sym
from fovca_verify.symbolic.obligation import STRENGTH, Evidence, Step, weakest_link

OWNED = (
    "L-beta", "L-cone", "L-lsat", "P1-chain", "P1-angles", "P1-reduction", "P1-boundary",
    "P1-alpha", "P2-eq20", "P2-eq21", "P2-integral", "P2-gain", "P2-eq24", "P2-eq24-N",
    "P2-limit", "P2-turn-away", "E-eq3", "T-bearing", "T-wind", "T-wind-tight", "T-umax",
)  # fmt: skip
DEFAULT = {
    "L-beta": Status.PROVED, "L-cone": Status.PROVED, "L-lsat": Status.PROVED,
    "P1-chain": Status.PROVED, "P1-angles": Status.ERRATUM, "P1-reduction": Status.PROVED,
    "P1-boundary": Status.PROVED, "P1-alpha": Status.PROVED, "P2-eq20": Status.PROVED,
    "P2-eq21": Status.ERRATUM, "P2-integral": Status.INFORMAL, "P2-gain": Status.PROVED,
    "P2-eq24": Status.PROVED, "P2-eq24-N": Status.PROVED, "P2-limit": Status.INFORMAL,
    "P2-turn-away": Status.INFORMAL,
    "E-eq3": Status.ERRATUM, "T-bearing": Status.PROVED, "T-wind": Status.CERTIFIED,
    "T-wind-tight": Status.CERTIFIED, "T-umax": Status.PROVED,
}  # fmt: skip


def _clear() -> None:
    for ob in OBLIGATIONS:
        if ob.id != "P1" and hasattr(ob.check, "cache_clear"):
            ob.check.cache_clear()


@pytest.fixture(autouse=True)
def fresh_checks(monkeypatch):
    _clear()
    yield
    _clear()


def status(identifier: str, params: Params | None = None) -> Status:
    return evaluate(obligation(identifier), params).status


def weaker(got: Status, before: Status) -> bool:
    """``got`` claims less than ``before`` (an erratum's claim is that of its corrected form)."""
    rank = {**STRENGTH, Status.ERRATUM: STRENGTH[Status.CHECKED], Status.REFUTED: -1}
    return got is not before and rank.get(got, -1) <= rank[before]


# -- perturbed controllers -------------------------------------------------------------------


class _Perturbed(PaperLaw):
    """PaperLaw with one command scaled (a mutant controller)."""

    def __init__(self, field: str, factor: float, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        object.__setattr__(self, "_mutation", (field, factor))

    def __call__(self, q, theta, dest, params):
        cmd = super().__call__(q, theta, dest, params)
        field, factor = self.__dict__["_mutation"]
        return cmd._replace(**{field: getattr(cmd, field) * factor})


def _law(field: str, factor: float) -> Callable[..., PaperLaw]:
    return lambda *args, **kwargs: _Perturbed(field, factor, **kwargs)


def _informal(name: str) -> Callable[..., Step]:
    return lambda *args, **kwargs: Step(name, Status.INFORMAL, "replaced by prose")


def _fake_batch(min_gap: float) -> Callable[..., Any]:
    def run(q0, *args, **kwargs):
        gaps = np.full(len(q0), 1.0)
        gaps[0] = min_gap
        return type("Result", (), {"min_gap": gaps})()

    return run


# Each mutation: (obligation id, what it breaks, a function of monkeypatch that breaks it).
MUTATIONS: list[tuple[str, str, Callable[[pytest.MonkeyPatch], None]]] = [
    ("L-beta", "wrong ramp (identities fail)",
     lambda mp: mp.setattr(lemmas, "f_ramp", lambda x: 3 * x**2 - 2 * x**3 + x * (1 - x) / 10)),
    ("L-beta", "code barrier perturbed",
     lambda mp: mp.setattr(lemmas, "barrier", lambda xs: np.clip(np.asarray(xs), 0, 1))),
    ("L-cone", "field of view flipped in the code",
     lambda mp: mp.setattr(lemmas, "in_field_of_view", lambda lam, p: lam > p.alpha_s)),
    ("L-cone", "wrong aperture identity",
     lambda mp: mp.setattr(lemmas, "require_identity", _failing_identity)),
    ("L-lsat", "eq. 12 formula differs from Params.l_sat",
     lambda mp: mp.setattr(lemmas, "lsat_expr", lambda speed=lemmas.sym.v:
                           speed * sp.sin(lemmas.sym.a - lemmas.sym.rho_pos / 2))),
    ("P1-chain", "angle ranges become prose (rests on P1-angles/corrected)",
     lambda mp: mp.setattr(prop1.chain, "angle_range_steps", lambda: (_informal("corrected")(),))),
    ("P1-chain", "saturation step missing (prose)",
     lambda mp: mp.setattr(prop1.chain, "clamp_steps", _informal("saturation"))),
    ("P1-angles", "witness no longer on the edge",
     lambda mp: mp.setattr(prop1.chain, "blind_state", _shifted_blind_state)),
    ("P1-angles", "sampled ranges fail",
     lambda mp: mp.setattr(prop1.chain, "chain_numbers", _bad_chain_numbers)),
    ("P1-reduction", "perturbed controller (climb x1.5)",
     lambda mp: mp.setattr(prop1.reduction, "PaperLaw", _law("l", 1.5))),
    ("P1-reduction", "wrong share formula",
     lambda mp: mp.setattr(prop1.reduction, "contribution_expr", _half_climb_share)),
    ("P1-boundary", "wrong rho* expression",
     lambda mp: mp.setattr(prop1.boundary, "rho_boundary_expr", _shifted_rho_star)),
    ("P1-boundary", "P1 no longer refuted below rho*",
     lambda mp: mp.setattr(prop1.boundary, "p1_instance", _always_certified)),
    ("P1-alpha", "P1 no longer refuted below pi/2",
     lambda mp: mp.setattr(prop1.boundary, "p1_instance", _always_certified)),
    ("P1-alpha", "wrong margin expression",
     lambda mp: mp.setattr(prop1.boundary, "margin_expr", lambda: sym.v * sp.cos(sym.a))),
    ("P2-eq20", "perturbed controller (speed x1.1)",
     lambda mp: mp.setattr(prop2.turn, "PaperLaw", _law("v", 1.1))),
    ("P2-eq20", "saturation step missing (prose)",
     lambda mp: mp.setattr(prop2.turn, "clamp_steps", _informal("saturation"))),
    ("P2-eq21", "other aircraft's term of the wrong sign",
     lambda mp: mp.setattr(prop2.turn, "EQ15_COEFFICIENT", -2 * sp.pi)),
    ("P2-eq21", "perturbed controller (yaw x0.5)",
     lambda mp: mp.setattr(prop2.turn, "PaperLaw", _law("u", 0.5))),
    ("P2-integral", "wrong turn bound",
     lambda mp: mp.setattr(prop2.turn, "turn_bound_expr", _quarter_bound)),
    ("P2-gain", "wrong turn bound (rests on P2-integral/bound)",
     lambda mp: mp.setattr(prop2.turn, "turn_bound_expr", _quarter_bound)),
    ("P2-eq24", "perturbed controller (vertical sign flipped)",
     lambda mp: mp.setattr(prop2.vertical, "PaperLaw", _law("l", -1.0))),
    ("P2-eq24", "saturation no longer keeps the sign",
     lambda mp: mp.setattr(tools, "clamp_expr", _broken_clamp)),
    ("P2-eq24-N", "perturbed controller (vertical sign flipped)",
     lambda mp: mp.setattr(prop2.vertical, "PaperLaw", _law("l", -1.0))),
    ("P2-eq24-N", "saturation no longer keeps the sign",
     lambda mp: mp.setattr(tools, "clamp_expr", _broken_clamp)),
    ("P2-eq24-N", "the closer aircraft below instead of above",
     lambda mp: mp.setattr(prop2.vertical, "stacked_target_expr", _swapped_stack)),
    ("P2-limit", "a sympy step that does not go through",
     lambda mp: mp.setattr(prop2.vertical, "require_true", _failing_true)),
    ("P2-turn-away", "a closed-loop run collides",
     lambda mp: mp.setattr(prop2.turn_away, "simulate_batch", _fake_batch(-0.1))),
    ("P2-turn-away", "a closed-loop run goes non-finite",
     lambda mp: mp.setattr(prop2.turn_away, "simulate_batch", _fake_batch(math.nan))),
    ("E-eq3", "printed reading's witness no longer blind",
     lambda mp: mp.setattr(errata, "recheck_state", _not_blind)),
    ("T-bearing", "wrong tolerance formula (atan halved)",
     lambda mp: mp.setattr(tolerances, "bearing_tolerance_expr",
                           lambda: tolerances.sym.a - sp.atan(tolerances.sigma) / 2)),
    ("T-bearing", "the code's tolerance off by 0.01 rad",
     lambda mp: mp.setattr(tolerances, "bearing_tolerance", _shifted(_REAL_BEARING, 0.01))),
    ("T-wind", "a sympy identity that does not go through",
     lambda mp: mp.setattr(tolerances, "require_identity", _failing_identity)),
    ("T-wind", "the code's wind tolerance not positive",
     lambda mp: mp.setattr(tolerances, "wind_tolerance", lambda params: -1.0)),
    ("T-wind-tight", "the witness beyond b* no longer closes the range",
     lambda mp: mp.setattr(tolerances, "witness_margin", lambda params, bound: 1e-3)),
    ("T-wind-tight", "b* overstated by 1%: the certificate at it fails",
     lambda mp: mp.setattr(tolerances, "wind_component_tolerance",
                           _scaled(tolerances.wind_component_tolerance, 1.01))),
    ("T-wind-tight", "a sympy identity that does not go through",
     lambda mp: mp.setattr(tolerances, "require_identity", _failing_identity)),
    ("T-umax", "a sympy identity that does not go through",
     lambda mp: mp.setattr(tolerances, "require_identity", _failing_identity)),
    ("T-umax", "the code's turn rate not finite",
     lambda mp: mp.setattr(tolerances, "turn_rate_needed", lambda params: math.inf)),
]  # fmt: skip


def _scaled(function, factor):
    return lambda params: function(params) * factor


def _shifted(function, offset):
    return lambda params: function(params) + offset


def _swapped_stack(g_k, g_j):
    return _REAL_STACKED_TARGET(g_j, g_k)


def _half_climb_share():
    return sym.v * sp.cos(sym.e) * sp.cos(sym.az) + sym.lam * sym.L * sp.sin(sym.e) / 2


def _shifted_rho_star():
    return sym.a - sp.asin(sp.tan(sym.a)) + sp.Rational(1, 100)


def _always_certified(params, *args, **kwargs):
    return Evidence(Status.CERTIFIED, "mutated: certified everywhere")


def _failing_identity(lhs, rhs, what):
    raise tools.ProofError(f"{what}: mutated")


def _failing_true(value, what):
    raise tools.ProofError(f"{what}: mutated")


def _quarter_bound(coefficient=sym.k):
    interval = (sym.t, sym.t_c - sym.R / sym.v_max, sym.t_c)
    return sp.integrate(coefficient * sp.pi * sym.v_max / (4 * sym.R), interval)


def _broken_clamp(arg, bound):
    return sp.Piecewise((bound, arg < -bound), (bound, arg > bound), (arg, True))


def _shifted_blind_state(c, params, gap=1.0):
    return _REAL_BLIND_STATE(0.99, params, gap)


def _bad_chain_numbers(params, samples=2000):
    return {**_REAL_CHAIN_NUMBERS(params, samples), "mu_below_a": 3}


def _not_blind(q, theta, dest, params, law):
    return {**prop1.recheck_state(q, theta, dest, params, law), "both_blind": False}


_REAL_CHAIN_NUMBERS = prop1.chain.chain_numbers
_REAL_BEARING: Callable[..., float] = tolerances.bearing_tolerance
_REAL_STACKED_TARGET = prop2.vertical.stacked_target_expr
_REAL_BLIND_STATE = prop1.witnesses.blind_state


@pytest.mark.parametrize(
    "identifier, what, mutate", MUTATIONS, ids=[f"{m[0]}: {m[1]}" for m in MUTATIONS]
)
def test_status_drops(monkeypatch, identifier, what, mutate):
    before = DEFAULT[identifier]
    mutate(monkeypatch)
    got = status(identifier)
    assert weaker(got, before), f"{identifier} stays {got} with {what}"


def test_every_owned_obligation_has_a_mutation():
    assert set(OWNED) <= {m[0] for m in MUTATIONS}
    assert set(OWNED) <= {ob.id for ob in OBLIGATIONS}


@pytest.mark.parametrize(
    "identifier",
    ["L-beta", "L-cone", "L-lsat", "P1-chain", "P1-angles", "P1-reduction", "P1-boundary",
     "P1-alpha"],
)  # fmt: skip
def test_wrong_sign_fact_drops(monkeypatch, identifier):
    monkeypatch.setattr(tools.SignFact, "holds", lambda self: False)
    assert status(identifier) is Status.INCONCLUSIVE


@pytest.mark.parametrize(
    "identifier", ["L-beta", "L-lsat", "P1-reduction", "P1-boundary", "P2-eq20", "P2-eq24"]
)
def test_wrong_identity_drops(monkeypatch, identifier):
    monkeypatch.setattr(tools, "is_identity", lambda lhs, rhs=0: False)
    assert status(identifier) is Status.INCONCLUSIVE


# -- what an obligation rests on -------------------------------------------------------------


@pytest.mark.parametrize(
    "identifier, link, lent, expected",
    [
        ("P1-chain", "L-lsat", Status.REFUTED, Status.INCONCLUSIVE),
        ("P1-chain", "P1-angles/corrected", Status.CHECKED, Status.CHECKED),
        ("P1-boundary", "P1-reduction", Status.INFORMAL, Status.INFORMAL),
        ("P1-alpha", "L-lsat/below-sin-a", Status.INCONCLUSIVE, Status.INCONCLUSIVE),
        ("P1-alpha", "P1-reduction/tight", Status.INFORMAL, Status.INFORMAL),
        ("P2-integral", "P2-eq21/corrected", Status.REFUTED, Status.INCONCLUSIVE),
        ("P2-gain", "P2-integral/bound", Status.CHECKED, Status.CHECKED),
        ("P2-turn-away", "P2-eq24", Status.INCONCLUSIVE, Status.INCONCLUSIVE),
        ("E-eq3", "P1", Status.REFUTED, Status.INCONCLUSIVE),
        ("E-eq3", "P1", Status.INFORMAL, Status.INFORMAL),
    ],
)
def test_weak_link_lowers_the_statement(identifier, link, lent, expected):
    ob = obligation(identifier)
    assert link in ob.rests_on
    entry = evaluate(ob, resolve=lambda i: lent if i == link else Status.PROVED)
    assert entry.status is expected
    assert entry.rests_on[link] == str(lent)


def test_erratum_of_a_corrected_form_lends_its_support():
    entry = evaluate(obligation("P2-eq21"))
    assert entry.status is Status.ERRATUM and entry.support is Status.PROVED
    assert entry.step("corrected").status is Status.PROVED


# -- --param: an instance's verdict wins -----------------------------------------------------


def test_gain_refuted_at_weak_yaw_gain():
    entry = evaluate(obligation("P2-gain"), Params(k_yaw=1.0))
    assert entry.status is Status.REFUTED and "short of the pi" in entry.evidence
    assert evaluate(obligation("P2-gain"), Params(k_yaw=2.0)).status is Status.PROVED


def test_instance_refutation_wins_over_the_general_proof(monkeypatch):
    monkeypatch.setattr(prop1.chain, "exact_sign", lambda expr: -1)
    assert status("P1-chain", Params(rho=0.1)) is Status.REFUTED


@pytest.mark.parametrize(
    "identifier, module",
    [("L-cone", lemmas), ("L-lsat", lemmas), ("P1-chain", prop1.chain),
     ("P1-boundary", prop1.boundary), ("P2-integral", prop2.turn), ("P2-gain", prop2.turn)],
)  # fmt: skip
def test_instance_sign_wrong_refutes_at_values(monkeypatch, identifier, module):
    """Every exact instance check decides the entry with --param (hypotheses holding)."""
    params = Params(rho=0.1)
    before = status(identifier, params)
    monkeypatch.setattr(module, "exact_sign", lambda expr: -1)
    assert status(identifier, params) is Status.REFUTED and before is not Status.REFUTED
    monkeypatch.setattr(module, "exact_sign", lambda expr: None)
    assert status(identifier, params) is Status.INCONCLUSIVE


def test_instance_checked_lowers_the_entry():
    ob = obligation("L-lsat")
    checked = dataclasses.replace(ob, instance=lambda p: Evidence(Status.CHECKED, "float"))
    assert evaluate(checked, Params(rho=0.1)).status is Status.CHECKED
    assert evaluate(ob, Params(rho=0.1)).status is Status.PROVED


def test_boundary_outside_says_so_without_certifying():
    rho_star = present(prop1.rho_boundary(Params().alpha_s))[0]
    entry = evaluate(obligation("P1-boundary"), Params(rho=rho_star - 1e-9))
    assert "outside" in entry.evidence and "P1 fails" in entry.evidence
    assert entry.status is Status.PROVED  # the boundary holds here; P1 is what fails


def test_boundary_instance_refuted_when_the_sign_disagrees(monkeypatch):
    rho = present(prop1.rho_boundary(Params().alpha_s))[0] + 1e-3
    # every sign negative: m* < 0, yet rho* places rho inside the region where P1 holds
    monkeypatch.setattr(prop1.boundary, "exact_sign", lambda expr: -1)
    assert prop1.boundary_instance(Params(rho=rho)).status is Status.REFUTED


# -- the rule itself ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "own, links, expected",
    [
        (Status.PROVED, [Status.PROVED, Status.CHECKED], Status.CHECKED),
        (Status.PROVED, [Status.CERTIFIED], Status.CERTIFIED),
        (Status.PROVED, [Status.INFORMAL, Status.CHECKED], Status.INFORMAL),
        (Status.CERTIFIED, [Status.PROVED], Status.CERTIFIED),
        (Status.PROVED, [Status.REFUTED], Status.INCONCLUSIVE),
        (Status.REFUTED, [Status.INFORMAL], Status.REFUTED),
        (Status.PROVED, [Status.HYPOTHESIS_VIOLATED], Status.HYPOTHESIS_VIOLATED),
        (Status.ERRATUM, [Status.PROVED, Status.CHECKED], Status.ERRATUM),
        (Status.ERRATUM, [Status.INFORMAL], Status.INFORMAL),
        (Status.ERRATUM, [Status.ERRATUM], Status.INCONCLUSIVE),
        (Status.INFORMAL, [], Status.INFORMAL),
    ],
)
def test_weakest_link(own, links, expected):
    assert weakest_link(own, links) is expected


def test_cross_check_cannot_lift_but_can_drop():
    ok = tools.cross_check("code", "fine", True)
    bad = tools.cross_check("code", "broken", False)
    assert ok.link() is None and bad.link() is Status.REFUTED
    assert tools.numeric_step("sampled", "ok", True).link() is Status.CHECKED
