"""fovca-verify: proofs and attacks on limited-field-of-view collision avoidance for UAVs.

The public facade; see the README for the command line.
"""

from .batched import batched
from .compiled import compiled
from .controller import Commands, Controller, PaperLaw, baseline_2d, paper_law
from .kernel import BatchResult, simulate_batch
from .params import Hypothesis, ParamError, Params
from .scenarios import Scenario, ScenarioError, example
from .simulate import ControllerError, RunSummary, Trace, simulate, summarize_scenarios

__version__ = "0.1.0"

__all__ = [
    "BatchResult",
    "Commands",
    "Controller",
    "ControllerError",
    "Hypothesis",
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
    "simulate",
    "simulate_batch",
    "summarize_scenarios",
]
