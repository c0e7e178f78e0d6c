"""Adversarial search: search spaces, the margin evaluator, falsifiers and shrinking.

The names below are loaded on first use (PEP 562), so that importing a submodule, as a Dask
worker does when it unpickles a task of :mod:`fovca_verify.campaigns.runner`, never runs the
package's imports in an order that closes a circle.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "Evaluator": "evaluate",
    "FALSIFIERS": "falsifiers",
    "SearchOutcome": "falsifiers",
    "run_falsifier": "falsifiers",
    "SPACES": "spaces",
    "Encounters": "spaces",
    "ParamRange": "spaces",
    "SearchSpace": "spaces",
    "make_space": "spaces",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
