"""Break what P1, P1-closed-form and P1-N rest on, and see each status drop.

Each test fails under the status logic these obligations had before (a closed-form sign that
decided P1, no certificate, the two-aircraft climb rule for every N). The P1-model tests break
the step from the law to the certificate's function (a sub-step turned into prose, a wrong
sympy identity, a controller that fails the cross-check) and check that P1, P1-N and
P1-closed-form drop through their ``rests_on``, and stay certified without it.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp
from flint import arb
from narrow import present

from fovca_verify import PaperLaw, Params
from fovca_verify.symbolic import Status, certificate, evaluate, obligation, prop1, tools
from fovca_verify.symbolic import symbols as sym

RHO_STAR = present(prop1.rho_boundary(Params().alpha_s))[0]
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
    for module in (prop1.numbers, prop1.boundary):  # numbers: margin_sign asks margin_ball
        monkeypatch.setattr(module, "margin_sign", lambda *args, **kwargs: 1)
    monkeypatch.setattr(prop1.numbers, "margin_ball", lambda *args, **kwargs: arb(1))


@pytest.fixture
def float_endpoints(monkeypatch):
    monkeypatch.setattr(certificate, "box_text", lambda box: [[float(a), float(b)] for a, b in box])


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
    wrong = prop1.closed_form_expr() - 2 * prop1.sigma_expr() * sp.sin(prop1.ALPHA)
    monkeypatch.setattr(prop1.blind_pair, "closed_form_expr", lambda: wrong)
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
    for module in (prop1.numbers, prop1.blind_set, prop1.law_model):  # everywhere it is asked
        monkeypatch.setattr(module, "vertical_drive", lambda p, aircraft=2: old(p, 2))
    # the rule the brief calls wrong: its certificate alone would pass (reach = 0)...
    assert prop1.p1n_instance(NO_NAV).status is Status.CERTIFIED
    # ...but the controller, sampled at these values, commands l beyond reach * l_sat = 0
    entry = evaluate(obligation("P1-N"), NO_NAV)
    assert entry.status is Status.INCONCLUSIVE and entry.rests_on["P1-model"] == "inconclusive"
    assert evaluate(obligation("P1-model"), NO_NAV).step("code-at-values").status is (
        Status.REFUTED
    )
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


# -- P1-model: the step from the law to the certificate's function -------------------------------

RESTING = ("P1", "P1-N", "P1-closed-form")
SEC_VI = Params()
MODEL_STEPS = ("blind-weights", "speed", "climb", "no-drive", "share", "blind-set")


@pytest.fixture
def fresh_model():
    prop1.check_model.cache_clear()
    yield
    prop1.check_model.cache_clear()


def unwired(identifier):
    """The obligation with its rests_on removed: what the status would be without the wiring."""
    return dataclasses.replace(obligation(identifier), rests_on=())


def assert_drops(params=SEC_VI):
    """P1, P1-N, P1-closed-form fall below certified, and only through their rests_on."""
    for identifier in RESTING:
        entry = evaluate(obligation(identifier), params)
        assert entry.status not in (Status.CERTIFIED, Status.PROVED), identifier
        assert entry.rests_on["P1-model"] == str(entry.status), identifier
        assert evaluate(unwired(identifier), params).status is Status.CERTIFIED, identifier


def test_model_is_proved_and_p1_rests_on_it(fresh_model):
    model = evaluate(obligation("P1-model"))
    assert model.status is Status.PROVED
    assert [s.name for s in model.steps if s.rests] == list(MODEL_STEPS)
    assert all(model.step(name).status is Status.PROVED for name in MODEL_STEPS)
    assert set(model.rests_on) == {"L-cone/bearing", "P1-chain/saturation", "L-beta/range"}
    for identifier in RESTING:
        for params in (None, Params()):
            entry = evaluate(obligation(identifier), params)
            assert entry.status is Status.CERTIFIED and entry.rests_on["P1-model"] == "proved"
    assert "rests_on" not in prop1.p1_instance(Params()).details  # no prose list left


@pytest.mark.parametrize("name", MODEL_STEPS)
def test_a_model_step_turned_into_prose_drops_p1(fresh_model, monkeypatch, name):
    real = prop1.model_steps

    def prose():
        return tuple(tools.informal_step(s.name, "prose") if s.name == name else s
                     for s in real())  # fmt: skip

    monkeypatch.setattr(prop1.law_model, "model_steps", prose)
    assert evaluate(obligation("P1-model")).status is Status.INFORMAL
    assert_drops()
    assert evaluate(obligation("P1"), None).status is Status.INFORMAL  # the general run too


def _wrong_barrier(arg):
    return sp.Piecewise((1, arg < 0), (1, True))  # beta_a = 1 behind the camera


def _wrong_speed(weight_max):
    return sym.v_plus + weight_max * (sym.v_plus - prop1.V_MINUS)


def _wrong_lsat(speed):
    return speed * sp.Max(sp.sin(prop1.ALPHA - sp.pi / 2 + prop1.RHO), 0)  # + rho


def _wrong_kinematics(speed, heading, climb):
    return sp.Matrix([speed * sp.cos(heading), speed * sp.sin(heading), 2 * climb])


def _wrong_domain():
    with sp.evaluate(False):
        return sp.Min(sp.cos(prop1.E) - prop1.C, prop1.C + sp.cos(prop1.ALPHA) / 2)


WRONG = {
    "blind-weights": ("beta_expr", _wrong_barrier, (prop1.law_model,)),
    "speed": ("speed_law_expr", _wrong_speed, (prop1.law_model,)),
    "climb": ("lsat_model_expr", _wrong_lsat, (prop1.law_model,)),
    "share": ("kinematics_expr", _wrong_kinematics, (prop1.law_model,)),
    # the model step's domain and the certificate's: both where blind_domain_expr is asked
    "blind-set": ("blind_domain_expr", _wrong_domain, (prop1.law_model, prop1.blind_set)),
}


@pytest.mark.parametrize("step", sorted(WRONG))
def test_a_wrong_model_identity_drops_p1(fresh_model, monkeypatch, step):
    attribute, wrong, modules = WRONG[step]
    for module in modules:
        monkeypatch.setattr(module, attribute, wrong)
    model = evaluate(obligation("P1-model"))
    assert model.step(step).status is Status.INCONCLUSIVE
    assert model.status is Status.INCONCLUSIVE
    assert_drops()


def test_a_wrong_vertical_target_drops_p1(fresh_model, monkeypatch):
    real = prop1.vertical_target_expr
    monkeypatch.setattr(prop1.law_model, "vertical_target_expr", lambda others: 1 + real(others))
    assert evaluate(obligation("P1-model")).step("no-drive").status is Status.INCONCLUSIVE
    assert_drops()


class ClimbLaw(PaperLaw):
    """The paper's law with the vertical command doubled: beyond l_sat on the blind set."""

    __slots__ = ()

    def __call__(self, q, theta, dest, params):
        cmd = PaperLaw.__call__(self, q, theta, dest, params)
        return cmd._replace(l=2.0 * cmd.l)


def test_a_failing_controller_cross_check_drops_p1(fresh_model, monkeypatch):
    for module in (prop1.law_model, prop1.reduction, prop1.chain):  # every PaperLaw() asked
        monkeypatch.setattr(module, "PaperLaw", ClimbLaw)
    model = evaluate(obligation("P1-model"), Params())
    assert model.step("code").status is Status.REFUTED and not model.step("code").rests
    assert model.step("code-at-values").status is Status.REFUTED
    assert model.status is Status.INCONCLUSIVE
    assert_drops()
    assert_drops(None)


def test_the_cross_check_sees_the_third_aircraft(fresh_model):
    sampled = prop1.check_model().details["code_check"]
    assert sampled["samples"] >= 200 and sampled["third_sensed"] > 0
    assert sampled["max_pair_weight"] == 0.0 and sampled["max_climb"] <= 1e-12
