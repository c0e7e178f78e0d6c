"""The third-party libraries the toolkit stands on: their versions, and their failures.

A library call that fails is not a finding and not the user's input: :func:`calling` turns
each exception type a library documents for its calls into a :class:`LibraryFailure` that
names the library, the call and the library's own first line, so that the caller can record
an ``inconclusive`` verdict (or an estimator's "no estimate") instead of a traceback. A
failure that escapes every caller is the environment's (exit code 3): the installed
library, not the command, failed.

What is *not* turned into a library failure: the toolkit's own errors (the
:class:`~fovca_verify.errors.FovcaError` family, say a user's controller raising inside an
OpenTURNS callback, which OpenTURNS raises again unchanged) and any exception raised inside
a function the toolkit hands to the library and wraps with :func:`own_callback`.

:func:`versions` lists the installed version of every library the toolkit imports, for
``fovca --version --verbose``, reports and counterexample fingerprints.
"""

from __future__ import annotations

import platform
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from functools import cache, wraps
from importlib import metadata
from typing import ParamSpec, TypeVar

from .errors import EnvironmentFault, FovcaError

__all__ = [
    "DISTRIBUTIONS",
    "OPENTURNS_ERRORS",
    "LibraryFailure",
    "P",
    "R",
    "calling",
    "errors_of",
    "own_callback",
    "versions",
]

P = ParamSpec("P")
R = TypeVar("R")

DISTRIBUTIONS: dict[str, str] = {
    "numpy": "numpy",
    "scipy": "scipy",
    "sympy": "sympy",
    "mpmath": "mpmath",
    "hypothesis": "hypothesis",
    "pytest": "pytest",
    "numba": "numba",
    "llvmlite": "llvmlite",
    "matplotlib": "matplotlib",
    "flint": "python-flint",
    "tqdm": "tqdm",
    "dask": "dask",
    "distributed": "distributed",
    "openturns": "openturns",
    "rtamt": "rtamt",
}
"""Every third-party module the package imports, by the distribution that provides it."""


def _sympy_errors() -> tuple[type[BaseException], ...]:
    from sympy.core.function import PoleError
    from sympy.polys.polyerrors import BasePolynomialError

    # solveset/solve/limit/integrate raise NotImplementedError when they cannot decide,
    # ValueError/TypeError on a form they do not accept, PolynomialError and its family from
    # the polys module, PoleError from series and limits; deep trees exhaust the recursion.
    return (NotImplementedError, ValueError, TypeError, ZeroDivisionError, RecursionError,
            BasePolynomialError, PoleError)  # fmt: skip


def _scipy_errors() -> tuple[type[BaseException], ...]:
    from numpy.linalg import LinAlgError

    # differential_evolution and solve_ivp: ValueError for arguments they refuse,
    # RuntimeError/FloatingPointError from their internals, LinAlgError from a singular step.
    return (ValueError, RuntimeError, TypeError, FloatingPointError, LinAlgError)


def _distributed_errors() -> tuple[type[BaseException], ...]:
    from asyncio import CancelledError as AsyncCancelled
    from concurrent.futures import CancelledError

    # LocalCluster/Client start-up: OSError for ports and comms (CommClosedError is one),
    # TimeoutError, RuntimeError/ValueError from a bad configuration, cancelled futures.
    return (OSError, TimeoutError, RuntimeError, ValueError, CancelledError, AsyncCancelled)


OPENTURNS_ERRORS = (
    RuntimeError,
    TypeError,
    IndexError,
    ValueError,
    NotImplementedError,
    MemoryError,
)
"""SWIG maps OT::InvalidArgumentException to TypeError, OutOfBoundException to IndexError and
every other OT::Exception to RuntimeError (OpenTURNS' OTexceptions.i); not-implemented and
memory errors keep their Python types."""

_ERRORS: dict[str, Callable[[], tuple[type[BaseException], ...]]] = {
    "openturns": lambda: OPENTURNS_ERRORS,
    "scipy": _scipy_errors,
    "sympy": _sympy_errors,
    # arb: ValueError for an undefined value (a ball over a branch cut), ZeroDivisionError,
    # TypeError for an operand it cannot convert, OverflowError for an exponent, ArithmeticError.
    "flint": lambda: (ValueError, ZeroDivisionError, TypeError, OverflowError, ArithmeticError),
    "distributed": _distributed_errors,
}


@cache
def errors_of(library: str) -> tuple[type[BaseException], ...]:
    """The exception types ``library``'s calls document (or are seen) to raise."""
    try:
        return _ERRORS[library]()
    except KeyError:
        raise ValueError(f"library {library!r}: not one of {sorted(_ERRORS)}") from None


class LibraryFailure(EnvironmentFault):
    """A third-party library's call failed: ``library``, ``call`` and its own first line.

    An :class:`~fovca_verify.errors.EnvironmentFault` (exit code 3) when nothing catches it:
    the installed library failed, so the same command may succeed with another version.

    Examples
    --------
    >>> str(LibraryFailure("openturns", "FORM.run", TypeError("No feasible point\\nmore")))
    'openturns FORM.run failed: TypeError: No feasible point'
    """

    def __init__(self, library: str, call: str, error: BaseException | str) -> None:
        if isinstance(error, BaseException):
            first = (str(error).strip().splitlines() or [""])[0][:200]
            message = f"{type(error).__name__}: {first}" if first else type(error).__name__
        else:
            message = error
        self.library, self.call, self.message = library, call, message
        super().__init__(f"{library} {call} failed: {message}", retry=False)

    def __reduce__(self) -> tuple[type[LibraryFailure], tuple[str, str, str]]:
        return (type(self), (self.library, self.call, self.message))

    @property
    def line(self) -> str:
        """The failure in one line (the message of ``str()``)."""
        return self.failed


_OWN = "__fovca_own_callback__"


def own_callback(function: Callable[P, R]) -> Callable[P, R]:
    """``function``, whose exceptions a surrounding :func:`calling` lets through unchanged.

    For a function the toolkit hands to a library (an optimiser's
    objective, an integrator's right-hand side): an error inside it is the toolkit's or the
    controller's, never the library's.
    """

    @wraps(function)
    def marked(*args: P.args, **kwargs: P.kwargs) -> R:
        try:
            return function(*args, **kwargs)
        except BaseException as exc:
            with suppress(AttributeError):  # an exception type with __slots__: unmarked
                setattr(exc, _OWN, True)
            raise

    return marked


@contextmanager
def calling(library: str | tuple[str, ...], call: str) -> Iterator[None]:
    """Run a block of calls into ``library`` (or several); their documented failures become
    :class:`LibraryFailure`.

    The toolkit's own errors and those of an :func:`own_callback` pass through unchanged.
    With several libraries, a failure is named after the innermost frame of the traceback
    that belongs to one of them (else after the first whose documented types it has).

    Examples
    --------
    >>> try:
    ...     with calling("scipy", "differential_evolution"):
    ...         raise ValueError("bounds are not finite")
    ... except LibraryFailure as failure:
    ...     print(failure.line)
    scipy differential_evolution failed: ValueError: bounds are not finite
    """
    names = (library,) if isinstance(library, str) else library
    errors = tuple({t: None for name in names for t in errors_of(name)})
    try:
        yield
    except FovcaError:
        raise
    except errors as exc:
        if getattr(exc, _OWN, False):
            raise
        raise LibraryFailure(_origin(exc, names), call, exc) from exc


def _origin(exc: BaseException, names: tuple[str, ...]) -> str:
    """The library of ``names`` whose code raised ``exc`` (innermost frame first)."""
    tops = {name.split(".")[0]: name for name in names}
    frames = []
    tb = exc.__traceback__
    while tb is not None:
        frames.append(str(tb.tb_frame.f_globals.get("__name__", "")).split(".")[0])
        tb = tb.tb_next
    for top in reversed(frames):
        if top in tops:
            return tops[top]
    return next(n for n in names if isinstance(exc, errors_of(n)))


@cache
def versions() -> dict[str, str]:
    """The version of fovca-verify, Python and every library of :data:`DISTRIBUTIONS`.

    Read from each distribution's installed metadata, without importing it: importing every
    library in every process that writes a finding would cost seconds, and importing
    OpenTURNS 1.24 inside a process running a Dask cluster crashed it (seen in the
    lowest-versions run). A library that is not installed is ``"not installed"``. Cached: a
    process's libraries do not change.
    """
    from .version import __version__

    found = {"fovca-verify": __version__, "python": platform.python_version()}
    for distribution in DISTRIBUTIONS.values():
        try:
            found[distribution] = metadata.version(distribution)
        except metadata.PackageNotFoundError:
            found[distribution] = "not installed"
    return found
