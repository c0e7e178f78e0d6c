"""Requirements written in Python: ``@requirement`` on a function of a run's signals.

A requirement returns a margin: negative when the run violates it. Two forms::

    @fovca_verify.requirement
    def keeps_apart(signals):  # one run: 1-D arrays, with "time"
        return float(signals["gap"].min() - 1.25)

    @fovca_verify.requirement(batched=True)
    def keeps_apart_batch(signals):  # a batch: (B, T) arrays, lengths in signals.lengths
        return signals["gap"].min(axis=1) - 1.25

The batched form gets a :class:`~.signals.Signals` whose rows past a run's end hold its last
sample. A requirement is named on the command line by its import path
``package.module:name``, like a controller; a file (a counterexample) that names one has it
imported only with the user's consent (:func:`requirement_from_record`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar, overload

import numpy as np

from ..errors import InputError, Ref
from ..model.loading import Consent, ConsentError, import_callable
from .signals import Signals

__all__ = [
    "F",
    "PythonRequirement",
    "RequirementError",
    "is_requirement",
    "load_requirement",
    "requirement",
    "requirement_from_record",
]

_MARK = "__fovca_requirement__"
F = TypeVar("F", bound=Callable[..., Any])


class RequirementError(InputError):
    """A requirement that cannot be loaded, raised, or returned something not a number."""


@overload
def requirement(function: F) -> F: ...
@overload
def requirement(*, batched: bool = False) -> Callable[[F], F]: ...
def requirement(function: Any = None, *, batched: bool = False) -> Any:
    """Mark ``function(signals) -> margin`` as a requirement (negative: violated).

    Parameters
    ----------
    function : callable
        ``f(signals) -> float`` for one run (``signals[name]`` a 1-D array), or with
        ``batched=True`` ``f(signals) -> (B,) array`` for a batch (``(B, T)`` arrays).
    batched : bool
        The batched form.
    """

    def mark(f: F) -> F:
        if not callable(f):
            raise TypeError(f"@requirement needs a function, got {type(f).__name__}")
        setattr(f, _MARK, {"batched": bool(batched)})
        return f

    return mark if function is None else mark(function)


def is_requirement(obj: object) -> bool:
    """Whether ``obj`` carries the ``@requirement`` mark."""
    return isinstance(getattr(obj, _MARK, None), dict)


@dataclass(frozen=True)
class PythonRequirement:
    """A Python requirement, with the import path it was loaded from."""

    function: Callable[..., Any]
    import_path: str

    @property
    def batched(self) -> bool:
        return bool(getattr(self.function, _MARK, {}).get("batched", False))

    @property
    def name(self) -> str:
        return self.import_path

    def margins(self, signals: Signals) -> np.ndarray:
        """The margin of every run of ``signals``, ``(B,)``.

        Raises
        ------
        RequirementError
            The function raised, or returned something that is not a number (a batched one:
            not ``B`` numbers).
        """
        if self.batched:
            value = self._call(signals)
            try:
                out = np.asarray(value, dtype=np.float64).reshape(-1)
            except (TypeError, ValueError):
                out = None
            if out is None or out.shape != (len(signals),):
                raise RequirementError(
                    Ref("requirement"), f" {self.import_path}: returned {value!r:.60}, not "
                    f"{len(signals)} numbers (one per run of the batch)"
                )  # fmt: skip
            return out
        return np.array([self._number(self._call(signals.run(b))) for b in range(len(signals))])

    def _call(self, signals: Signals | Mapping[str, np.ndarray]) -> Any:
        try:
            with np.errstate(all="ignore"):
                return self.function(signals)
        except Exception as exc:
            raise RequirementError(
                Ref("requirement"), f" {self.import_path}: raised {type(exc).__name__}: "
                f"{' '.join(str(exc).split()):.160}"
            ) from None  # fmt: skip

    def _number(self, value: Any) -> float:
        scalar = isinstance(value, int | float | np.integer | np.floating) or (
            isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "iuf"
        )
        if isinstance(value, bool) or not scalar:
            raise RequirementError(
                Ref("requirement"), f" {self.import_path}: returned {value!r:.60}, not a "
                "number (a margin: negative when violated)"
            )  # fmt: skip
        return float(value)

    def record(self) -> dict[str, Any]:
        """The requirement's entry in a counterexample file."""
        return {"import": self.import_path}


def load_requirement(path: str, from_cwd: bool = True) -> PythonRequirement:
    """The requirement at ``package.module:name`` (marked with :func:`requirement`).

    Raises
    ------
    RequirementError
        The path is malformed, the module does not import, or the object is not marked.
    """
    try:
        obj = import_callable(path, "requirement", from_cwd)
    except InputError as exc:
        raise RequirementError(*exc.parts) from None
    if not is_requirement(obj):
        raise RequirementError(
            Ref("requirement"), f" {path!r}: not marked with @fovca_verify.requirement"
        )
    return PythonRequirement(obj, path)


def requirement_from_record(
    record: Mapping[str, Any], consent: Consent, source: str
) -> PythonRequirement:
    """Rebuild the requirement a file names, importing only what the user allowed.

    ``consent.requirement`` is the ``--requirement`` the user typed (None if none): the same
    import path may be imported (from the current directory too); ``consent.trust_file``
    allows any, never from the current directory.

    Raises
    ------
    ConsentError
        The file names a module the user did not allow; nothing was imported.
    """
    path = record.get("import")
    if not isinstance(path, str):
        raise RequirementError(f"{source}: requirement {dict(record)!r:.80}: needs 'import'")
    typed = consent.requirement
    if typed != path and not consent.trust_file:
        module = path.partition(":")[0]
        raise ConsentError(
            f"{source}: wants to import module {module[:80]!r} (requirement {path[:120]!r}); "
            "nothing imported: to allow it, pass ", Ref("requirement"), f" {path[:120]} (or "
            f"{consent.options[1]} to import whatever a file names, never from the current "
            "directory)",
        )  # fmt: skip
    return load_requirement(path, from_cwd=typed == path)
