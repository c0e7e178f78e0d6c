"""fovca-verify: proofs and attacks on limited-field-of-view collision avoidance for UAVs.

The public facade; see the README for the command line.
"""

import warnings
from typing import Any

from .engines.compiled import compiled
from .engines.kernel import BatchResult, simulate_batch
from .engines.reference import (
    ControllerError,
    RunSummary,
    Trace,
    simulate,
    summarize_scenarios,
)
from .errors import EnvironmentFault, FovcaError
from .model.batched_law import batched
from .model.law import Commands, Controller, PaperLaw, baseline_2d, paper_law
from .model.params import PaperHypothesis, ParamError, Params
from .model.scenarios import Scenario, ScenarioError, example
from .requirements.python import requirement
from .version import __version__

__all__ = [
    "BatchResult",
    "Commands",
    "Controller",
    "ControllerError",
    "EnvironmentFault",
    "FovcaError",
    "PaperHypothesis",
    "PaperLaw",
    "ParamError",
    "Params",
    "RunSummary",
    "Scenario",
    "ScenarioError",
    "Trace",
    "__version__",
    "baseline_2d",
    "batched",
    "compiled",
    "example",
    "paper_law",
    "requirement",
    "simulate",
    "simulate_batch",
    "summarize_scenarios",
]

_RENAMED = {"Hypothesis": "PaperHypothesis"}
"""Old public names kept for one release, each with a deprecation warning."""


def __getattr__(name: str) -> Any:
    """The renamed public names of :data:`_RENAMED`, with a :class:`DeprecationWarning`."""
    if name in _RENAMED:
        new = _RENAMED[name]
        warnings.warn(
            f"fovca_verify.{name} is deprecated; use fovca_verify.{new}",
            DeprecationWarning,
            stacklevel=2,
        )
        return globals()[new]
    raise AttributeError(f"module 'fovca_verify' has no attribute {name!r}")
