"""Controllers by name: built-in laws, mutants and users' import paths, and their specs.

A *spec* is the JSON form of a controller in a counterexample file: ``{"law": {...}}`` for
a built-in law (its :class:`~fovca_verify.model.law.PaperLaw` fields) or
``{"import": "package.module:name"}`` for a user's callable.

Consent. A file (counterexample, checkpoint, journal) is data that travels; importing the
module it names runs that module's code. So every reader of a file goes through
:func:`controller_from_spec` with the user's :class:`Consent`: a built-in law is rebuilt from
its fields, but a module is imported only if the user named the same import path on the
command line (``--controller``) or trusted the file (``--trust-file``). The current
directory is importable only for an import path the user typed, never for one a file names.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import os
import sys
from collections.abc import Iterator, Mapping
from typing import Any

from ..errors import InputError, Ref
from .law import Controller, PaperLaw, baseline_2d, paper_law

__all__ = [
    "BUILTIN_CONTROLLERS",
    "Consent",
    "ConsentError",
    "ControllerLoadError",
    "check_consent",
    "controller_from_spec",
    "controller_spec",
    "import_callable",
    "load_controller",
]

BUILTIN_CONTROLLERS: dict[str, PaperLaw] = {"paper": paper_law, "baseline2d": baseline_2d}


class ControllerLoadError(InputError):
    """A controller cannot be found or built; the message says which and why."""


class ConsentError(ControllerLoadError):
    """A file names a module the user did not allow: one line, nothing imported."""


@dataclasses.dataclass(frozen=True)
class Consent:
    """What the user allowed, on the command line, of the modules that files name.

    ``controller`` is the ``--controller SPEC`` the user typed (None if none): a file naming
    that import path may have it imported, from the current directory too. ``trust_file``
    (``--trust-file``) allows any module a file names, but never from the current directory.
    ``options`` are the two options' names in the message (the pytest plugin has its own).
    """

    controller: str | None = None
    trust_file: bool = False
    options: tuple[str, str] = ("--controller", "--trust-file")
    requirement: str | None = None
    """The ``--requirement`` import path the user typed (None if none): a file naming that
    requirement may have it imported, as ``controller`` for a controller."""


def load_controller(spec: str, from_cwd: bool = True) -> Controller:
    """A controller from ``paper``, ``baseline2d`` or an import path ``package.module:name``.

    Parameters
    ----------
    spec
        The name or import path.
    from_cwd
        The current directory is importable, as a user running ``fovca`` next to their own
        module expects, when the user typed ``spec``; with False (a path a file names) it is
        taken off ``sys.path`` for the import.
    """
    if spec in BUILTIN_CONTROLLERS:
        return BUILTIN_CONTROLLERS[spec]
    controller: Controller = import_callable(
        spec, "controller", from_cwd, f" or one of {', '.join(BUILTIN_CONTROLLERS)}"
    )
    return controller


def import_callable(spec: str, what: str, from_cwd: bool = True, alternatives: str = "") -> Any:
    """The callable at the import path ``package.module:name``, for a ``what`` (its argument).

    For :func:`load_controller`, a user's controller (the current directory importable
    only with ``from_cwd``), and for other callables a user names: a requirement.
    ``alternatives`` ends the message of a malformed path (the names allowed instead).

    Raises
    ------
    ControllerLoadError
        A malformed path, a module that does not import, a missing or uncallable attribute.
    """
    who = (Ref(what), f" {spec!r}") if from_cwd else (f"the file's {what} {spec!r}",)
    module_name, sep, attr = spec.partition(":")
    if not sep or not module_name or not attr:
        raise ControllerLoadError(*who, f": expected 'package.module:name'{alternatives}")
    try:
        with _import_path(from_cwd):
            module = importlib.import_module(module_name)
    except Exception as exc:  # an import error or an error inside the user's module
        raise ControllerLoadError(
            *who, f": cannot import {module_name!r} ({type(exc).__name__}: {exc})"
        ) from None
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise ControllerLoadError(*who, f": module {module_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    if not callable(obj):
        raise ControllerLoadError(*who, f": {attr!r} is not callable")
    return obj


@contextlib.contextmanager
def _import_path(from_cwd: bool) -> Iterator[None]:
    """``sys.path`` with the current directory first, or without it, for one import."""
    cwd = os.getcwd()
    if from_cwd:
        if cwd not in sys.path:
            sys.path.insert(0, cwd)
        yield
        return
    saved = list(sys.path)
    # '' and '.' are the current directory too (python -m and python -c put '' first)
    sys.path[:] = [p for p in saved if os.path.abspath(p or ".") != cwd]
    try:
        yield
    finally:
        sys.path[:] = saved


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


def controller_from_spec(
    spec: Mapping[str, Any], consent: Consent | None = None, source: str = "controller spec"
) -> Controller:
    """Rebuild a controller from its JSON spec, importing only what ``consent`` allows.

    Parameters
    ----------
    spec
        ``{"law": {...}}`` (rebuilt from its fields, no consent needed) or
        ``{"import": "package.module:name"}``.
    consent
        What the user allowed (default: nothing but built-in laws).
    source
        Where the spec comes from (a file's path), for the message.

    Raises
    ------
    ConsentError
        The spec names a module the user did not allow; nothing was imported.
    ControllerLoadError
        The spec is malformed, or the module cannot be imported.
    """
    consent = consent or Consent()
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
    path = check_consent(spec, consent, source)
    if path is None:
        raise ControllerLoadError(f"controller spec {dict(spec)!r:.80}: needs 'law' or 'import'")
    return load_controller(path, from_cwd=consent.controller == path)


def check_consent(spec: Any, consent: Consent, source: str) -> str | None:
    """The import path ``spec`` names if ``consent`` allows it (None for no import path).

    Imports nothing, so that a reader of many files can check them all before running any.

    Raises
    ------
    ConsentError
        ``spec`` names a module the user allowed neither by ``--controller`` nor by
        ``--trust-file``.
    """
    if not isinstance(spec, Mapping) or "law" in spec or not isinstance(spec.get("import"), str):
        return None
    path: str = spec["import"]
    if consent.controller == path or consent.trust_file:
        return path
    named, trust = consent.options
    module = path.partition(":")[0]
    raise ConsentError(
        f"{source}: wants to import module {module[:80]!r} (controller {path[:120]!r}); "
        f"nothing imported: to allow it, pass {named} {path[:120]} (or {trust} to import "
        "whatever a file names, never from the current directory)"
    )
