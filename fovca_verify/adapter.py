"""The one checked adapter between the toolkit and a controller: every call goes through it.

A controller (DESIGN.md) returns the inputs of eq. (1) — yaw rate ``u``, vertical speed ``l``
and forward speed ``v`` — as a :class:`~fovca_verify.controller.Commands`, a plain tuple or
any sequence of three arrays. :func:`checked_commands` calls it on copies of the state,
converts the answer to ``Commands`` of float arrays and checks each has shape ``(N,)`` and is
finite. A controller that raises or answers the wrong thing is a :class:`ControllerError`
(an interface fault: the run cannot go on); one that answers a NaN or an infinity is a
:class:`NonFiniteCommandError`, which the engines turn into a ``nonfinite`` run, a finding of
kind ``numerical-fault``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .controller import Commands, Controller, PaperLaw
from .errors import ControllerError
from .geometry import Array
from .params import Params


class NonFiniteCommandError(ControllerError):
    """A controller returned a NaN or infinite command (a numerical fault of the run)."""


def controller_name(controller: object) -> str:
    """A readable name for a controller (the law's name, or the callable's import path)."""
    if isinstance(controller, PaperLaw):
        return controller.name
    module = getattr(controller, "__module__", None) or type(controller).__module__
    qualname = getattr(controller, "__qualname__", None) or type(controller).__qualname__
    return f"{module}:{qualname}"


def _state(q: Array, theta: Array) -> str:
    return f"at q={np.asarray(q).tolist()}, theta={np.asarray(theta).tolist()}"


def checked_commands(
    controller: Controller, q: Array, theta: Array, dest: Array, params: Params
) -> Commands:
    """Call ``controller`` on one state and return its checked :class:`Commands`.

    Parameters
    ----------
    controller : Controller
        Any callable ``controller(q, theta, dest, params)``.
    q, theta, dest : array
        The state, shapes ``(N, 3)``, ``(N,)``, ``(N, 3)``; the controller gets copies.
    params : Params
        The parameters of the run.

    Returns
    -------
    Commands
        ``u, l, v`` of eq. (1), float arrays of shape ``(N,)``.

    Raises
    ------
    ControllerError
        The controller raised, or its answer is not three arrays of shape ``(N,)``.
    NonFiniteCommandError
        A command is NaN or infinite.
    """
    n = len(theta)
    name = controller_name(controller)
    try:
        out = controller(np.array(q, dtype=np.float64), np.array(theta, dtype=np.float64),
                         dest, params)  # fmt: skip
    except Exception as exc:
        raise ControllerError(
            f"controller {name} raised {type(exc).__name__}: {exc} {_state(q, theta)}"
        ) from exc
    if isinstance(out, str | bytes) or not isinstance(out, Sequence | np.ndarray):
        raise ControllerError(
            f"controller {name} returned {type(out).__name__}, expected Commands(u, l, v) "
            "or a sequence of three arrays"
        )
    if len(out) != 3:
        raise ControllerError(
            f"controller {name} returned {len(out)} items, expected three (u, l, v)"
        )
    try:
        commands = Commands(*(np.asarray(x, dtype=np.float64) for x in out))
    except (TypeError, ValueError) as exc:
        raise ControllerError(f"controller {name} returned non-numeric commands: {exc}") from None
    for field, value in zip(Commands._fields, commands, strict=True):
        if value.shape != (n,):
            raise ControllerError(
                f"controller {name} returned {field} of shape {value.shape}, expected ({n},)"
            )
    for field, value in zip(Commands._fields, commands, strict=True):
        if not np.all(np.isfinite(value)):
            raise NonFiniteCommandError(
                f"controller {name} returned a non-finite {field}={value.tolist()} "
                f"{_state(q, theta)}"
            )
    return commands
