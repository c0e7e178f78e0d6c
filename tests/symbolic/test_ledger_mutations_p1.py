"""Break what P1, P1-closed-form and P1-N rest on, and see each status drop.

Each test fails under the status logic these obligations had before (a closed-form sign that
decided P1, no certificate, the two-aircraft climb rule for every N).
"""

from __future__ import annotations

import numpy as np
import pytest
from flint import arb

from fovca_verify import PaperLaw, Params
from fovca_verify.symbolic import Status, certificate, obligation, prop1
from fovca_verify.symbolic.obligation import evaluate

RHO_STAR = prop1.rho_boundary(Params().alpha_s)[0]
BELOW = Params(rho=RHO_STAR - 1e-3)  # Prop. 1 false here
NEAR = Params(rho=RHO_STAR + 1e-9)  # true, by a margin of about 1e-9
NO_NAV = Params().replace(**prop1.OLD_RULE_PROBE)  # K_nav = 0, rho = -0.1


class LevelLaw(PaperLaw):
    """The paper's law with the vertical command held at 0: a perturbed controller."""

    __slots__ = ()

    def __call__(self, q, theta, dest, params):
        cmd = PaperLaw.__call__(self, q, theta, dest, params)
        return cmd._replace(l=np.zeros_like(cmd.l))


def status(identifier, params):
    return evaluate(obligation(identifier), params).status


@pytest.fixture
def sign_says_positive(monkeypatch):
    """The closed-form sign forced to "Prop. 1 holds", wherever it is asked."""
    monkeypatch.setattr(prop1, "margin_sign", lambda *args, **kwargs: 1)
    monkeypatch.setattr(prop1, "margin_ball", lambda *args, **kwargs: arb(1))


@pytest.fixture
def float_endpoints(monkeypatch):
    monkeypatch.setattr(certificate, "_box", lambda box: [[float(a), float(b)] for a, b in box])


@pytest.fixture
def float_params(monkeypatch):
    monkeypatch.setattr(certificate, "exact_text", lambda value: float(value))


# -- P1 -----------------------------------------------------------------------------------------


def test_p1_a_positive_sign_does_not_override_the_negative_point(sign_says_positive):
    entry = evaluate(obligation("P1"), BELOW)
    assert entry.status is Status.REFUTED
    assert entry.details["witness"]["both_blind"] and entry.details["witness"]["range_rate"] < 0


def test_p1_out_of_budget_is_inconclusive():
    ev = prop1.p1_instance(NEAR, max_boxes=50)
    assert ev.status is Status.INCONCLUSIVE
    assert ev.details["bnb"]["outcome"] == "exhausted" and ev.details["bnb"]["boxes"] >= 50
    assert ev.details["bnb"]["lower"] < 0 < ev.details["bnb"]["upper"]  # the bounds reached


def test_p1_near_the_boundary_is_certified_only_by_its_checked_certificate():
    ev = prop1.p1_instance(NEAR)
    assert ev.status is Status.CERTIFIED and ev.details["bnb"]["checker"] == "valid"
    assert ev.details["bnb"]["leaves"] > 50


def test_p1_a_perturbed_controller_cannot_confirm_the_refutation():
    assert prop1.p1_instance(BELOW, law=LevelLaw()).status is Status.INCONCLUSIVE


def test_p1_a_float_endpoint_in_its_certificate_drops_it(float_endpoints):
    ev = prop1.p1_instance(Params())
    assert ev.status is Status.INCONCLUSIVE and "not an exact" in ev.summary


def test_p1_a_float_param_in_its_certificate_drops_it(float_params):
    assert status("P1", Params()) is Status.INCONCLUSIVE


# -- P1-closed-form ----------------------------------------------------------------------------


def test_closed_form_is_its_own_obligation_with_a_certificate():
    entry = evaluate(obligation("P1-closed-form"), Params())
    assert entry.status is Status.CERTIFIED
    assert entry.details["certificate"].obligation == "P1-closed-form"


def test_closed_form_sign_function_forced_positive_changes_nothing(sign_says_positive):
    entry = evaluate(obligation("P1-closed-form"), BELOW)
    assert entry.status is Status.REFUTED and entry.details["witness"]["range_rate"] < 0


def test_closed_form_a_float_param_drops_it(float_params):
    assert status("P1-closed-form", Params()) is Status.INCONCLUSIVE


def test_closed_form_a_perturbed_controller_cannot_confirm_the_refutation():
    assert prop1.closed_form_instance(BELOW, law=LevelLaw()).status is Status.INCONCLUSIVE


def test_closed_form_a_wrong_formula_is_refuted_where_p1_holds(monkeypatch):
    # the margin with the vertical term counted three times: negative at Sec. VI
    wrong = prop1.closed_form_expr() - 2 * prop1._sigma_expr() * prop1.sp.sin(prop1._ALPHA)
    monkeypatch.setattr(prop1, "closed_form_expr", lambda: wrong)
    assert status("P1-closed-form", Params()) is not Status.CERTIFIED


# -- P1-N ---------------------------------------------------------------------------------------


def test_p1n_refuted_at_k_nav_0_by_three_aircraft():
    """The old rule (l = 0 when K_nav = 0) certified this; a third aircraft drives l."""
    entry = evaluate(obligation("P1-N"), NO_NAV)
    assert entry.status is Status.REFUTED
    witness = entry.details["witness"]
    assert witness["aircraft"] == 3 and witness["both_blind"] and witness["share_i"] < 0
    assert witness["i_senses"][0] > 0 and witness["commands"]["l"][0] != 0
    assert status("P1", NO_NAV) is Status.CERTIFIED  # two aircraft: no vertical drive at all
    assert status("P1-N", NO_NAV.replace(K_avoid=0.0)) is Status.CERTIFIED  # nothing drives l


def test_p1n_reverting_to_the_two_aircraft_climb_rule_is_caught(monkeypatch):
    old = prop1.vertical_drive
    monkeypatch.setattr(prop1, "vertical_drive", lambda p, aircraft=2: old(p, 2))
    assert status("P1-N", NO_NAV) is Status.CERTIFIED  # the rule the brief calls wrong...
    monkeypatch.undo()
    assert status("P1-N", NO_NAV) is Status.REFUTED  # ...and the one the ledger uses


def test_p1n_a_positive_sign_does_not_override(sign_says_positive):
    assert status("P1-N", NO_NAV) is Status.REFUTED


def test_p1n_out_of_budget_is_inconclusive():
    assert prop1.p1n_instance(NEAR, max_boxes=50).status is Status.INCONCLUSIVE


def test_p1n_a_perturbed_controller_cannot_confirm_the_refutation():
    assert prop1.p1n_instance(NO_NAV, law=LevelLaw()).status is Status.INCONCLUSIVE


def test_p1n_a_float_endpoint_drops_it(float_endpoints):
    assert status("P1-N", Params()) is Status.INCONCLUSIVE


def test_p1n_evidence_says_what_changes_from_two():
    entry = evaluate(obligation("P1-N"), Params())
    assert entry.status is Status.CERTIFIED
    assert "v_minus" in entry.evidence
    assert prop1.check_p1n().details["K_nav_0"]["n_aircraft"] == "refuted"
