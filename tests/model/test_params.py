import math

import pytest

from fovca_verify.model.params import (
    ParamError,
    Params,
    field_names,
    params_with,
    parse_assignment,
)


def test_defaults_are_section_vi_values():
    p = Params()
    assert (p.v_plus, p.v_minus, p.r, p.R_a, p.R_s) == (0.5, 0.4, 1.0, 4.0, 20.0)
    assert (p.K_a, p.K_z, p.K_nav, p.K_avoid, p.dt) == (1.0, 1.0, 0.2, 80.0, 0.05)
    assert p.alpha_s == pytest.approx(math.radians(110))
    assert p.rho == pytest.approx(math.radians(5))
    assert p.k_yaw == 2.0  # eq. 15 prints 2 pi


def test_derived_quantities_by_hand():
    p = Params()
    assert p.dv == pytest.approx(0.1)
    # eq. 13: l_max = 0.5 sin(110 - 90 - 5 deg) = 0.5 sin 15 deg = 0.5 * 0.258819 = 0.1294095
    assert p.l_max == pytest.approx(0.1294095, abs=1e-7)
    # v_max = sqrt(0.25 + 0.1294095^2) = sqrt(0.2667468) = 0.5164754
    assert p.v_max == pytest.approx(0.5164754, abs=1e-7)
    # eq. 12 at v = 0.4: 0.4 * 0.258819 = 0.1035276
    assert p.l_sat(0.4) == pytest.approx(0.1035276, abs=1e-7)


def test_frozen_and_keyword_only():
    p = Params()
    with pytest.raises((AttributeError, TypeError)):
        p.r = 2.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        Params(0.5)  # type: ignore[call-arg]


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        ({"r": 0.0}, "r", "> 0"),
        ({"r": float("nan")}, "r", "finite"),
        ({"dt": -0.1}, "dt", "> 0"),
        ({"dt": float("inf")}, "dt", "finite"),
        ({"v_minus": 0.6}, "v_minus", "<= v_plus"),
        ({"v_minus": 0.0}, "v_minus", "> 0"),
        ({"R_s": 4.0}, "R_s", "> R_a"),
        ({"alpha_s": 4.0}, "alpha_s", "(0, pi]"),
        ({"alpha_s": 0.0}, "alpha_s", "(0, pi]"),
        ({"K_avoid": -1.0}, "K_avoid", ">= 0"),
        ({"rho": 3.2}, "rho", "(-pi, pi)"),
        ({"k_yaw": -1.0}, "k_yaw", ">= 0"),
        ({"K_a": True}, "K_a", "real number"),
        ({"K_a": "1"}, "K_a", "real number"),
    ],
)
def test_physical_rules_name_field_value_and_rule(changes, field, rule):
    with pytest.raises(ParamError) as info:
        Params(**changes)
    message = str(info.value)
    assert f"parameter {field}=" in message and rule in message
    assert "\n" not in message


def test_hypotheses_hold_for_defaults():
    assert Params().hypotheses_violated() == []


@pytest.mark.parametrize(
    ("changes", "name"),
    [
        ({"alpha_s": 1.5}, "fov-wider-than-hemisphere"),
        ({"rho": 0.0}, "margin-angle-positive"),
        ({"rho": -0.01}, "margin-angle-positive"),
        ({"rho": math.radians(25)}, "margin-angle-below-fov"),
        ({"K_z": 0.0}, "vertical-gain-positive"),
        ({"k_yaw": 1.0}, "yaw-coefficient-2pi"),
    ],
)
def test_hypothesis_violations_are_allowed_and_listed(changes, name):
    p = Params(**changes)
    assert name in [h.name for h in p.hypotheses_violated()]


def test_negative_climb_sine_holds_height():
    # rho = 25 deg > alpha_s - pi/2 = 20 deg: sin(-5 deg) < 0, so the bound is 0
    p = Params(rho=math.radians(25))
    assert p.climb_sine == 0.0 and p.l_max == 0.0 and p.v_max == 0.5


def test_replace_and_dict_round_trip():
    p = Params().replace(alpha_s=2.0)
    assert p.alpha_s == 2.0
    assert Params.from_dict(p.to_dict()) == p
    assert tuple(p.to_dict()) == field_names()
    with pytest.raises(ParamError, match="unknown parameter 'speed'"):
        Params().replace(speed=1.0)


def test_parse_assignment():
    assert parse_assignment("alpha_s=1.5") == ("alpha_s", 1.5)
    name, value = parse_assignment("rho=2deg")
    assert name == "rho" and value == pytest.approx(math.radians(2))
    for bad in ["alpha_s", "=1", "nope=1", "dt=fast"]:
        with pytest.raises(ParamError):
            parse_assignment(bad)
    assert params_with(Params(), ["dt=0.1", "K_z=2"]).dt == 0.1
    with pytest.raises(ParamError, match=r"dt=0\.0"):
        params_with(Params(), ["dt=0"])
