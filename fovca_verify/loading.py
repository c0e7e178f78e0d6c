"""Controllers by name: built-in laws, mutants and users' import paths, and their specs.

A *spec* is the JSON form of a controller in a counterexample file: ``{"law": {...}}`` for
a built-in law (its :class:`~fovca_verify.controller.PaperLaw` fields) or
``{"import": "package.module:name"}`` for a user's callable.
"""

from __future__ import annotations

import dataclasses
import importlib
import os
import sys
from collections.abc import Mapping
from typing import Any

from .controller import Controller, PaperLaw, baseline_2d, paper_law

BUILTIN_CONTROLLERS: dict[str, PaperLaw] = {"paper": paper_law, "baseline2d": baseline_2d}


class ControllerLoadError(ValueError):
    """A controller cannot be found or built; the message says which and why."""


def load_controller(spec: str) -> Controller:
    """A controller from ``paper``, ``baseline2d`` or an import path ``package.module:name``.

    The current directory is importable, as a user running ``fovca`` next to their own module
    expects.
    """
    if spec in BUILTIN_CONTROLLERS:
        return BUILTIN_CONTROLLERS[spec]
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise ControllerLoadError(
            f"--controller {spec!r}: expected 'package.module:name' or one of "
            f"{', '.join(BUILTIN_CONTROLLERS)}"
        )
    if os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # an import error or an error inside the user's module
        raise ControllerLoadError(
            f"--controller {spec!r}: cannot import {module_name!r} ({type(exc).__name__}: {exc})"
        ) from None
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ControllerLoadError(
                f"--controller {spec!r}: module {module_name!r} has no attribute {attr!r}"
            )
        obj = getattr(obj, part)
    if not callable(obj):
        raise ControllerLoadError(f"--controller {spec!r}: {attr!r} is not callable")
    controller: Controller = obj
    return controller


def controller_spec(controller: Controller, import_path: str | None = None) -> dict[str, Any]:
    """The JSON spec of a controller (built-in laws by their fields, others by import path)."""
    if isinstance(controller, PaperLaw):
        return {"law": dataclasses.asdict(controller)}
    if import_path is None:
        module = getattr(controller, "__module__", None)
        name = getattr(controller, "__qualname__", None)
        if not module or not name or "<" in name:
            raise ControllerLoadError(
                "a counterexample needs the controller's import path 'package.module:name'"
            )
        import_path = f"{module}:{name}"
    return {"import": import_path}


def controller_from_spec(spec: Mapping[str, Any]) -> Controller:
    """Rebuild a controller from its JSON spec."""
    if not isinstance(spec, Mapping):
        raise ControllerLoadError(f"controller spec {spec!r:.80}: expected an object")
    if "law" in spec:
        fields = spec["law"]
        if not isinstance(fields, Mapping):
            raise ControllerLoadError(f"controller spec 'law': {fields!r:.80} is not an object")
        try:
            return PaperLaw(**dict(fields))
        except (TypeError, ValueError) as exc:
            raise ControllerLoadError(f"controller spec 'law': {exc}") from None
    if "import" in spec and isinstance(spec["import"], str):
        return load_controller(spec["import"])
    raise ControllerLoadError(f"controller spec {dict(spec)!r:.80}: needs 'law' or 'import'")
