"""Envelope axes over the world's knobs and the adversarial signals' bounds (issue 15)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fovca_verify.model.params import Params
from fovca_verify.model.world import IDEAL
from fovca_verify.studies.envelope.axes import EnvelopeError, parse_axis
from fovca_verify.studies.envelope.study import cell_space, run_envelope
from fovca_verify.symbolic.tolerances import wind_tolerance


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("wnd=0:1", "known are"),
        ("p_miss=0:2", "probability"),
        ("wind=-1:2", "bound >= 0"),
        ("u_max=0:5", "> 0"),
        ("detection_range=1:inf", "finite"),
        ("latency=0:0.01", "whole steps"),
        ("bearing=0:x", "numbers"),
    ],
)
def test_bad_world_axes_are_refused_in_one_line(text: str, words: str) -> None:
    with pytest.raises(EnvelopeError) as info:
        parse_axis(text)
    message = str(info.value)
    assert words in message and "\n" not in message and repr(text) in message


def test_unknown_name_lists_the_world_knobs_and_signals() -> None:
    with pytest.raises(EnvelopeError) as info:
        parse_axis("wnd=0:1")
    for name in ("latency", "p_miss", "u_max", "actuator_lag", "wind", "bearing", "min-gap"):
        assert name in str(info.value)


def test_latency_values_are_whole_steps_and_degrees_convert() -> None:
    axis = parse_axis("latency=0:0.5")
    values = axis.values(7)
    assert np.allclose(values / Params().dt, np.round(values / Params().dt))
    assert values[0] == 0.0 and math.isclose(values[-1], 0.5)
    assert math.isclose(parse_axis("bearing=0:10deg").high, math.radians(10))


def test_a_cell_carries_its_world_and_its_disturbance() -> None:
    cell = cell_space("pair", Params(), {"p_miss": 0.5, "wind": 0.1, "min_gap": 1.0}, {}, 3)
    assert cell.world == IDEAL.replace(p_miss=0.5)
    assert cell.disturbance is not None
    assert (cell.disturbance.wind, cell.disturbance.control_points) == (0.1, 3)
    assert cell == cell_space("pair", Params(), {"p_miss": 0.5, "wind": 0.1, "min_gap": 1.0},
                               {}, 3)  # fmt: skip
    ideal = cell_space("pair", Params(), {"min_gap": 1.0}, {})
    assert ideal.world.is_ideal and ideal.disturbance is None


def test_a_lag_below_dt_is_refused_for_its_cell() -> None:
    with pytest.raises(EnvelopeError, match="actuator_lag"):
        run_envelope(parse_axis("actuator_lag=0:0.1"), grid=(5, 1), budget_per_cell=1)


def test_missed_detections_near_one_give_a_collision() -> None:
    r = run_envelope(parse_axis("p_miss=0:1"), grid=(3, 1), budget_per_cell=100)
    assert list(r.violated[0]) == [False, False, True]


def test_differential_wind_above_t_wind_breaks_prop1_and_below_it_does_not() -> None:
    # each component of each aircraft's wind within +-b: |w_i - w_j| <= 2 sqrt(2) b
    safe = 0.9 * wind_tolerance(Params()) / (2.0 * math.sqrt(2.0))
    axis = parse_axis(f"wind={safe}:0.3")
    r = run_envelope(axis, grid=(2, 1), property_name="blind-approach", budget_per_cell=400,
                     control_points=1)  # fmt: skip
    assert list(r.violated[0]) == [False, True]
    assert r.to_dict()["control_points"] == 1
