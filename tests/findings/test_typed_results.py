"""Typed configs and results, the one JSON writer, eq. (1)'s velocities and the Prop. 1 boundary."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from fovca_verify.campaigns.fuzz import CampaignSummary, ConfigError, FuzzConfig, fuzz
from fovca_verify.files import write_json
from fovca_verify.model.geometry import velocities
from fovca_verify.model.law import PaperLaw
from fovca_verify.model.loading import controller_spec
from fovca_verify.model.params import Params, rho_boundary
from fovca_verify.search.spaces import PairSpace
from fovca_verify.studies.verify import VerifyConfig, VerifyResult
from fovca_verify.studies.verify_records import Figures


def _fuzz_config(**changes) -> FuzzConfig:
    law = PaperLaw()
    base = {
        "space": PairSpace(steps=50),
        "controller": law,
        "controller_spec": controller_spec(law),
    }
    return FuzzConfig(**{**base, **changes})


def test_configs_are_frozen_and_keyword_only():
    config = _fuzz_config()
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.budget = 5  # type: ignore[misc]
    with pytest.raises(TypeError):
        FuzzConfig(PairSpace(), PaperLaw(), {})  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        VerifyConfig(PaperLaw(), {})  # type: ignore[call-arg]


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        ({"budget": 0}, "budget=0", ">= 1"),
        ({"budget": True}, "budget=True", "whole number"),
        ({"budget": 2.5}, "budget=2.5", "whole number"),
        ({"seed": -1}, "seed=-1", ">= 0"),
        ({"property": "speed"}, "property='speed'", "separation"),
        ({"method": "annealing"}, "method='annealing'", "cem"),
        ({"max_reports": -1}, "max_reports=-1", ">= 0"),
        ({"triage": "yes"}, "triage='yes'", "True or False"),
        ({"space": "pair"}, "space='pair'", "SearchSpace"),
        ({"controller_spec": "paper"}, "controller_spec='paper'", "dict"),
    ],
)
def test_fuzz_config_names_field_value_and_rule(changes, field, rule):
    with pytest.raises(ConfigError) as info:
        _fuzz_config(**changes)
    message = str(info.value)
    assert message.startswith(f"FuzzConfig field {field}: ") and rule in message
    assert "\n" not in message


@pytest.mark.parametrize(
    ("changes", "field", "rule"),
    [
        ({"budget": 0}, "budget=0", ">= 1"),
        ({"seed": -3}, "seed=-3", ">= 0"),
        ({"method": "grid"}, "method='grid'", "cem"),
        ({"properties": ("separation", "speed")}, "properties=('separation', 'speed')", "tuple of"),
        ({"properties": ["separation"]}, "properties=['separation']", "tuple of"),
        ({"space_names": ("ring",)}, "space_names=('ring',)", "pair"),
        ({"params": {"dt": 0.1}}, "params={'dt': 0.1}", "Params"),
        ({"figures": 1}, "figures=1", "True or False"),
    ],
)
def test_verify_config_names_field_value_and_rule(changes, field, rule):
    law = PaperLaw()
    with pytest.raises(ConfigError) as info:
        VerifyConfig(controller=law, controller_spec=controller_spec(law), **changes)
    assert str(info.value).startswith(f"VerifyConfig field {field}: ") and rule in str(info.value)


def test_valid_configs_are_accepted():
    law = PaperLaw()
    assert _fuzz_config(budget=1, seed=0, max_reports=0, mutant="printed-eq3").budget == 1
    config = VerifyConfig(controller=law, controller_spec={}, budget=None, properties=())
    assert config.pair_budget > 0


def test_campaign_summary_is_summary_json(tmp_path):
    summary = fuzz(_fuzz_config(method="random", budget=20, triage=False), tmp_path)
    assert isinstance(summary, CampaignSummary)
    written = json.loads((tmp_path / "summary.json").read_text())
    assert summary.to_dict() == written and list(summary.to_dict()) == list(written)
    assert written["property"] == summary.property_name == "separation"
    assert written["execution"] == {"executor": "serial", "tasks": summary.tasks, "retried": 0,
                                    "resumed_at": None}  # fmt: skip
    with pytest.raises(dataclasses.FrozenInstanceError):
        summary.simulations = 0  # type: ignore[misc]


def test_verify_result_keys_are_verify_json_in_order():
    names = [f.name for f in dataclasses.fields(VerifyResult)]
    blank = VerifyResult(**{**{name: () for name in names}, "figures": Figures()})  # type: ignore[arg-type]
    assert list(blank.to_dict()) == names  # verify.json's keys, in its order
    assert list(VerifyResult.from_dict(blank.to_dict()).to_dict()) == names


def test_write_json_is_indented_ends_in_newline_and_refuses_nan(tmp_path):
    path = tmp_path / "a.json"
    write_json(path, {"x": [1, 2]})
    assert path.read_text() == '{\n  "x": [\n    1,\n    2\n  ]\n}\n'
    with pytest.raises(ValueError):
        write_json(path, {"x": math.nan})
    assert json.loads(path.read_text()) == {"x": [1, 2]}  # the old file stays whole
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind
    write_json(path, {"x": math.inf}, indent=None, allow_nan=True)
    assert path.read_text() == '{"x": Infinity}\n'


def test_velocities_are_eq1():
    theta, v, l = np.array([0.0, math.pi / 2, math.pi]), np.array([1.0, 2.0, 0.5]), np.ones(3)
    expected = [[1.0, 0.0, 1.0], [0.0, 2.0, 1.0], [-0.5, 0.0, 1.0]]
    assert np.allclose(velocities(theta, v, l), expected, atol=1e-15)
    assert velocities(np.zeros((4, 2)), np.ones((4, 2)), np.zeros((4, 2))).shape == (4, 2, 3)


def test_rho_boundary_is_where_l_sat_meets_v_tan_a():
    alpha_s = Params().alpha_s
    boundary = rho_boundary(alpha_s)
    assert boundary is not None
    low, high = boundary
    a = alpha_s - math.pi / 2
    for rho in (low, high):  # l_sat / v = sin(a - rho) = tan a on the boundary (eq. 12)
        assert math.sin(a - rho) == pytest.approx(math.tan(a), abs=1e-12)
    assert rho_boundary(math.radians(135.5)) is None and rho_boundary(math.radians(90)) is None
