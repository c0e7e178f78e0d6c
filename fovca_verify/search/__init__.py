"""Adversarial search: search spaces, the margin evaluator, falsifiers and shrinking."""

from .evaluate import Evaluator
from .falsifiers import DEFAULT_FALSIFIER
from .outcome import SearchOutcome
from .portfolio import Portfolio
from .protocol import FALSIFIERS, Falsifier, SearchContext, register, run_falsifier
from .spaces import SPACES, Encounters, ParamRange, SearchSpace, make_space
from .tasks import Task, TaskResult, TaskRunner

__all__ = [
    "DEFAULT_FALSIFIER",
    "FALSIFIERS",
    "SPACES",
    "Encounters",
    "Evaluator",
    "Falsifier",
    "ParamRange",
    "Portfolio",
    "SearchContext",
    "SearchOutcome",
    "SearchSpace",
    "Task",
    "TaskResult",
    "TaskRunner",
    "make_space",
    "register",
    "run_falsifier",
]
