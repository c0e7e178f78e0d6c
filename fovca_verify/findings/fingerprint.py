"""What produced a finding: the controller's identity and the numeric environment.

A counterexample records, beside its margin, a *fingerprint*:

* ``controller`` — a built-in law by its fields; an import path by the module's source file
  (its SHA-256 and its path relative to the folder that holds its top-level package);
* ``versions`` — fovca-verify, Python and every library the toolkit imports
  (:func:`fovca_verify.libraries.versions`);
* ``cpu`` — the machine, the CPU features numpy was built for (``baseline``) and the ones it
  dispatches to here (``dispatch``: the dispatch targets this CPU has), and the CPU numba
  compiles the kernel for. numpy's SIMD paths may differ from the scalar ones by an ulp in
  ``arccos``/``atan2``, which a closed loop can amplify.

:func:`changes` lists the items that differ between a stored fingerprint and the current one,
so that a replay can say what changed when its margin did.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import platform
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..files import JSONObject
from ..libraries import versions as library_versions

__all__ = [
    "Change",
    "changes",
    "controller_changed",
    "controller_identity",
    "cpu",
    "fingerprint",
    "versions",
]


def controller_identity(spec: Mapping[str, Any]) -> JSONObject:
    """The identity of the controller of ``spec`` (a spec of :mod:`fovca_verify.model.loading`).

    A built-in law is its spec (its fields). An import path adds ``module``, ``path`` (the
    source file relative to its package's folder) and ``sha256`` of the file's bytes; both are
    None when the module is not loaded or has no source file.
    """
    identity = dict(spec)
    path = spec.get("import")
    if "law" in spec or not isinstance(path, str):
        return identity
    name = path.partition(":")[0]
    module = sys.modules.get(name)
    file = getattr(module, "__file__", None)
    identity.update(module=name, path=None, sha256=None)
    if file:
        source = Path(file)
        # pkg/sub/mod.py for pkg.sub.mod; pkg/sub/__init__.py for the package pkg.sub
        depth = len(name.split(".")) + (source.name == "__init__.py")
        identity["path"] = "/".join(source.parts[-depth:])
        with contextlib.suppress(OSError):  # a module loaded, then deleted: no hash
            identity["sha256"] = hashlib.sha256(source.read_bytes()).hexdigest()
    return identity


def versions() -> dict[str, str]:
    """The versions of fovca-verify, Python and every library in use in this process."""
    return dict(library_versions())


def cpu() -> JSONObject:
    """The machine, numpy's baseline and dispatched CPU features, and numba's target CPU."""
    # numpy's private module, which np.show_runtime() reads too (numpy.core before numpy 2)
    try:
        umath: Any = importlib.import_module("numpy._core._multiarray_umath")
    except ImportError:  # pragma: no cover - numpy 1
        umath = importlib.import_module("numpy.core._multiarray_umath")
    features = getattr(umath, "__cpu_features__", {})
    try:
        binding: Any = importlib.import_module("llvmlite.binding")
        numba_cpu: str | None = str(binding.get_host_cpu_name())
    except Exception:  # pragma: no cover - an llvmlite without it: record that we do not know
        numba_cpu = None
    return {
        "machine": platform.machine(),
        "numpy_baseline": list(getattr(umath, "__cpu_baseline__", [])),
        "numpy_dispatch": [f for f in getattr(umath, "__cpu_dispatch__", []) if features.get(f)],
        "numba_cpu": numba_cpu,
    }


def fingerprint(spec: Mapping[str, Any]) -> JSONObject:
    """The fingerprint of a finding made now by the controller of ``spec``."""
    return {"controller": controller_identity(spec), "versions": versions(), "cpu": cpu()}


def _flat(data: Mapping[str, Any], prefix: str = "") -> JSONObject:
    flat: JSONObject = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and key != "law":  # a law's fields are one item
            flat.update(_flat(value, f"{name}."))
        else:
            flat[name] = value
    return flat


@dataclass(frozen=True)
class Change:
    """One item of a fingerprint that differs: its dotted name, its stored and its new value."""

    item: str
    stored: Any
    now: Any

    def to_dict(self) -> JSONObject:
        """The item as a replay's JSON lists it: ``{"item", "stored", "now"}``."""
        return {"item": self.item, "stored": self.stored, "now": self.now}


def changes(stored: Mapping[str, Any], now: Mapping[str, Any]) -> list[Change]:
    """The items of two fingerprints that differ, as :class:`Change` records.

    Items are dotted names (``controller.sha256``, ``versions.numpy``, ``cpu.numpy_dispatch``).
    An item the stored fingerprint does not have (a file written by an older version, which
    recorded fewer libraries) is unknown, not changed, and is left out.
    """
    old, new = _flat(stored), _flat(now)
    return [
        Change(key, old.get(key), new.get(key))
        for key in sorted(old)
        if old.get(key) != new.get(key)
    ]


def controller_changed(stored: Mapping[str, Any], items: Sequence[Change]) -> bool:
    """Whether the controller's code changed among ``items`` (:func:`changes` of ``stored``).

    A user's controller is its source file; a built-in law's code is fovca-verify's own, so
    for a law a new fovca-verify version counts too.
    """
    names = {item.item for item in items}
    law = "law" in (stored.get("controller") or {})
    return any(n.startswith("controller.") for n in names) or (
        law and "versions.fovca-verify" in names
    )
