"""Encounter models: the stated distributions, a user's spec, and pure draws."""

from __future__ import annotations

import numpy as np
import pytest

from fovca_verify.model.law import PaperLaw
from fovca_verify.search.encounters import (
    EncounterModelError,
    ModelDraw,
    default_model,
    model_from_spec,
    to_standard,
    to_unit,
)
from fovca_verify.search.evaluate import Evaluator
from fovca_verify.search.spaces import make_space
from fovca_verify.search.tasks import Task

FIG5 = make_space("fig5", steps=10)
PAIR = make_space("pair", steps=10)


def _sample(model, n=4000, seed=0):
    z = np.random.default_rng(seed).standard_normal((n, model.space.dim))
    return to_unit(model, z)


def test_fig5_model_is_sec_vi_independent_uniforms():
    model = default_model(FIG5)
    x = _sample(model)
    assert model.describe()["source"].startswith("Sec. VI")
    assert model.spec["marginals"] == {label: {"uniform": [0.0, 1.0]} for label in FIG5.labels}
    assert x.min() >= 0 and x.max() <= 1
    assert np.allclose(x.mean(axis=0), 0.5, atol=0.02)
    assert np.allclose(x.var(axis=0), 1 / 12, atol=0.005)  # uniform, not a bell
    assert abs(np.corrcoef(x.T)[0, 1]) < 0.05


def test_pair_model_states_its_marginals_and_covers_every_coordinate():
    model = default_model(PAIR)
    assert model.distribution.getDimension() == PAIR.dim == 9
    assert list(model.spec["marginals"]) == list(PAIR.labels)
    assert "stated" in model.describe()["source"]


def test_a_spec_changes_the_law_and_is_recorded():
    spec = {
        "marginals": {"e": {"beta": [2, 2]}, "h": {"triangular": [0.2, 0.5, 0.8]}},
        "copula": {"normal": [[1, 0.8, 0], [0.8, 1, 0], [0, 0, 1]]},
    }
    model = model_from_spec(FIG5, spec, "mine")
    x = _sample(model)
    assert x[:, 2].min() >= 0.2 and x[:, 2].max() <= 0.8
    assert x[:, 0].var() < 1 / 12 - 0.02  # beta(2, 2) is narrower than the uniform
    assert np.corrcoef(x[:, 0], x[:, 1])[0, 1] > 0.6
    assert model.describe()["marginals"]["e"] == {"beta": [2.0, 2.0]}
    assert np.allclose(to_unit(model, to_standard(model, x[:5])), x[:5], atol=1e-8)


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ({"marginals": {"nope": {"uniform": [0, 1]}}}, "marginals.nope"),
        ({"marginals": {"e": {"gamma": [1, 1]}}}, "kind 'gamma'"),
        ({"marginals": {"e": {"uniform": [0.5, 2]}}}, "0 <= LO < HI <= 1"),
        ({"marginals": {"e": {"beta": [1]}}}, "needs 2 finite numbers"),
        ({"copula": {"normal": [[1, 2, 0], [2, 1, 0], [0, 0, 1]]}}, "positive definite"),
        ({"copula": "clayton"}, "'copula'"),
        ({"space": "pair"}, "'space'"),
        ({"extra": 1}, "'extra'"),
    ],
)
def test_a_bad_spec_is_one_line_naming_the_field(spec, words):
    with pytest.raises(EncounterModelError) as info:
        model_from_spec(FIG5, spec)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_model_draws_are_pure_in_seed_and_index():
    draw = ModelDraw(default_model(FIG5))
    evaluator = Evaluator(FIG5, PaperLaw(), "separation")
    whole, _ = draw.evaluate(evaluator, Task(0, 6, seed=3, draw=draw))
    tail, _ = draw.evaluate(evaluator, Task(3, 6, seed=3, draw=draw))
    other, _ = draw.evaluate(evaluator, Task(3, 6, seed=4, draw=draw))
    assert np.array_equal(whole[3:], tail)
    assert not np.allclose(tail, other)


def test_an_openturns_distribution_from_python_is_a_model_if_it_fits_the_cube():
    import openturns as ot

    from fovca_verify.search.encounters import EncounterModel

    beta = ot.JointDistribution([ot.Beta(2.0, 5.0, 0.0, 1.0)] * 3)
    model = EncounterModel("mine", FIG5, beta, {"note": "from Python"})
    assert model.describe()["note"] == "from Python" and _sample(model)[:, 0].mean() < 0.4
    with pytest.raises(EncounterModelError, match="dimension 2"):
        EncounterModel("two", FIG5, ot.JointDistribution([ot.Uniform(0, 1)] * 2))
    with pytest.raises(EncounterModelError, match="leaves the unit cube"):
        EncounterModel("wide", FIG5, ot.JointDistribution([ot.Uniform(-1, 1)] * 3))
