"""Adversarial search: search spaces, the margin evaluator, falsifiers and shrinking."""

from .evaluate import Evaluator
from .falsifiers import FALSIFIERS, SearchOutcome, run_falsifier
from .spaces import SPACES, Encounters, ParamRange, SearchSpace, make_space

__all__ = [
    "FALSIFIERS",
    "SPACES",
    "Encounters",
    "Evaluator",
    "ParamRange",
    "SearchOutcome",
    "SearchSpace",
    "make_space",
    "run_falsifier",
]
