"""Shared by the risk tests: a study on the Fig. 5 model, of the weak-avoidance fault."""

from __future__ import annotations

import pytest

from fovca_verify.model.law import PaperLaw
from fovca_verify.model.loading import controller_spec
from fovca_verify.model.mutants import MUTANTS
from fovca_verify.search.encounters import default_model
from fovca_verify.search.spaces import make_space
from fovca_verify.studies.risk import study as risk
from fovca_verify.studies.risk.events import Event

WEAK = MUTANTS["weak-avoidance"]


def config(event: str, estimator: str, budget: int, seed: int = 0, mutant=WEAK):
    law = mutant.law if mutant else PaperLaw()
    space = make_space("fig5", base=mutant.params() if mutant else None)
    return risk.RiskConfig(default_model(space), law, controller_spec(law), Event.parse(event),
                           estimator, budget, seed, mutant.name if mutant else None)  # fmt: skip


@pytest.fixture
def risk_config():
    """``risk_config(event, estimator, budget, seed=0, mutant=WEAK)`` -> a RiskConfig."""
    return config
