"""Compiled controllers: a user's ``@numba.njit`` law run inside the batched kernel.

A controller marked :func:`compiled` wraps an ``@numba.njit`` function::

    @fovca_verify.compiled
    @numba.njit(cache=True)
    def controller(q, theta, dest, p, u, l, v):
        ...  # write the commands of eq. (1) for aircraft i into u[i], l[i], v[i]

for one fleet at one step: ``q`` ``(N, 3)``, ``theta`` ``(N,)``, ``dest`` ``(N, 3)``, ``p`` the
float64 vector of the parameters in the order of :attr:`Params.FIELDS
<fovca_verify.model.params.Params.FIELDS>` (index names below: ``p[ALPHA_S]``), and ``u, l, v``
``(N,)`` arrays to fill. All arrays are C-contiguous float64; the law gets copies of the state.

The kernel (:mod:`fovca_verify.engines.kernel`) calls the law at every step of every run, with its
own
margins, statuses and determinism: a command that is NaN, infinite or left unwritten makes the
run ``nonfinite`` (a finding of kind ``numerical-fault``), never a silent pass. Campaigns,
``fovca verify`` and the pytest suite route such a controller to the kernel; the paths that
need a full trace (triage, plots, replay) call the same law on one fleet as a plain controller
(:meth:`CompiledController.__call__`, through
:func:`fovca_verify.engines.adapter.checked_commands`).

The kernel's stepping is compiled once for every compiled law (the law is a first-class
function argument) and cached by numba; with ``cache=True`` on the law as well, a new process
(a campaign worker) loads both from disk instead of compiling.
"""

from __future__ import annotations

from typing import Any, TypeGuard

import numpy as np
from numba.core.errors import NumbaError
from numba.extending import is_jitted

from ..errors import ControllerError, InputError
from ..model.geometry import Array
from ..model.law import Commands, Controller, PaperLaw
from ..model.params import Params
from .kernel import LAW_SIGNATURE

__all__ = [
    "ALPHA_S",
    "DT",
    "K_A",
    "K_AVOID",
    "K_NAV",
    "K_YAW",
    "K_Z",
    "RHO",
    "R_A",
    "R_S",
    "V_MINUS",
    "V_PLUS",
    "CompiledController",
    "R",
    "compiled",
    "parameter_vector",
    "runs_on_kernel",
]  # fmt: skip

# Indices into p, in the order of Params.FIELDS (a test holds the two equal).
V_PLUS, V_MINUS, ALPHA_S, R, R_A, R_S, K_A, K_Z, K_NAV, K_AVOID, RHO, DT, K_YAW = range(13)


def parameter_vector(params: Params) -> Array:
    """The ``p`` of a compiled law: ``p[k] = getattr(params, Params.FIELDS[k])``."""
    return np.array([getattr(params, name) for name in Params.FIELDS], dtype=np.float64)


class CompiledController:
    """A compiled law (see the module) usable both in the kernel and as a plain controller.

    Parameters
    ----------
    law : numba dispatcher
        The ``@numba.njit`` function ``law(q, theta, dest, p, u, l, v)``.
    """

    def __init__(self, law: Any) -> None:
        if not is_jitted(law):
            raise InputError(
                f"@fovca_verify.compiled: {getattr(law, '__qualname__', law)!r} is not a "
                "numba.njit function; decorate it with @numba.njit first (below @compiled)"
            )
        self.law = law
        # the law's import path names this wrapper (controller_name, controller_spec)
        self.__module__ = law.py_func.__module__
        self.__qualname__ = law.py_func.__qualname__
        self.__doc__ = law.py_func.__doc__
        self._function: Any = None

    def kernel_law(self) -> Any:
        """The law as the kernel's first-class function (compiled on first use).

        Raises
        ------
        ControllerError
            The law does not compile for the signature of the module docstring.
        """
        if self._function is None:
            try:
                self.law.compile(LAW_SIGNATURE.args)
            except (NumbaError, TypeError) as exc:  # a typing error, or the wrong arity
                first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc)
                raise ControllerError(
                    f"compiled controller {self.__module__}:{self.__qualname__} does not compile "
                    f"as law(q (N,3), theta (N,), dest (N,3), p, u, l, v) of float64 arrays: "
                    f"{first}"
                ) from None
            self._function = self.law
        return self._function

    def __call__(self, q: Array, theta: Array, dest: Array, params: Params) -> Commands:
        """The commands of one state (the plain-controller form, for traces and replays)."""
        self.kernel_law()
        n = len(theta)
        u, l, v = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
        self.law(
            np.array(q, dtype=np.float64), np.array(theta, dtype=np.float64),
            np.array(dest, dtype=np.float64), parameter_vector(params), u, l, v,
        )  # fmt: skip
        return Commands(u=u, l=l, v=v)

    def __repr__(self) -> str:
        return f"compiled({self.__module__}:{self.__qualname__})"


def compiled(law: Any) -> CompiledController:
    """Mark an ``@numba.njit`` law as a compiled controller (a decorator; see the module).

    Parameters
    ----------
    law : numba dispatcher
        ``law(q (N,3), theta (N,), dest (N,3), p, u, l, v)`` writing the commands ``u, l, v``
        of eq. (1) for every aircraft.

    Returns
    -------
    CompiledController
        Runs inside the batched kernel, and is callable as ``controller(q, theta, dest,
        params) -> Commands``.
    """
    return CompiledController(law)


def runs_on_kernel(controller: Controller) -> TypeGuard[PaperLaw | CompiledController]:
    """Whether ``controller`` runs on the batched kernel (a built-in or a compiled law)."""
    return isinstance(controller, PaperLaw | CompiledController)
