"""The one checked adapter between the toolkit and a controller: every call goes through it.

A controller (docs/controller.md) returns the inputs of eq. (1) — yaw rate ``u``, vertical
speed ``l``
and forward speed ``v`` — as a :class:`~fovca_verify.model.law.Commands`, a plain tuple or
any sequence of three arrays. :class:`CheckedController` (and :func:`checked_commands`, one
call of it) calls it on copies of the state, converts the answer to ``Commands`` of float
arrays and checks each has shape ``(N,)`` and is finite. A controller that raises or answers
the wrong thing is a :class:`ControllerError` (an interface fault: the run cannot go on); one
that answers a NaN or an infinity is a :class:`NonFiniteCommandError`, which the engines turn
into a ``nonfinite`` run, a finding of kind ``numerical-fault``.

The lockstep lean engine steps many encounters together through :class:`LockstepCall`: one
call per encounter, then all answers checked at once (one conversion when all are plain, else
each as :class:`CheckedController` checks it, with the same messages).

A ``@batched`` controller (:mod:`fovca_verify.model.batched_law`) is called through
:class:`BatchedCall` for a batch — the same answers accepted, shapes ``(B, N)``, a non-finite
entry marking only its own run — and, on a path that runs one encounter, by
:class:`CheckedController` as a batch of one. So every path (simulation, triage, plots,
replay) runs every form of controller through this module.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from itertools import chain
from typing import Any

import numpy as np
from numba import njit

from ..errors import ControllerError
from ..model.batched_law import ParamsBatch, is_batched
from ..model.geometry import Array
from ..model.law import Commands, Controller, PaperLaw
from ..model.params import Params

__all__ = [
    "BatchedCall",
    "CheckedController",
    "ControllerError",
    "LockstepCall",
    "NonFiniteCommandError",
    "Stop",
    "checked_commands",
    "controller_name",
]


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


@njit(cache=True)
def _all_finite(u: Array, l: Array, v: Array) -> bool:  # pragma: no cover - compiled
    # one compiled pass over the three commands: much cheaper per step than np.isfinite x3
    for k in range(u.shape[0]):
        if not (math.isfinite(u[k]) and math.isfinite(l[k]) and math.isfinite(v[k])):
            return False
    return True


_F64 = np.dtype(np.float64)
_ND = np.ndarray


def _plain(out: Any, shape: tuple[int, ...]) -> Commands | None:
    """``out`` as Commands when it already is three float64 arrays of ``shape`` (the common
    answer: nothing to convert, checked in a few attribute reads), else None."""
    if (type(out) is Commands or type(out) is tuple) and len(out) == 3:
        u, l, v = out
        if (
            type(u) is _ND and type(l) is _ND and type(v) is _ND
            and u.dtype is _F64 and l.dtype is _F64 and v.dtype is _F64
            and u.shape == shape and l.shape == shape and v.shape == shape
        ):  # fmt: skip
            return out if type(out) is Commands else Commands(u, l, v)
    return None


def _as_commands(name: str, out: object, shape: tuple[int, ...]) -> Commands:
    """The controller's answer as float ``Commands`` of ``shape`` each, or a ControllerError."""
    plain = _plain(out, shape)
    if plain is not None:
        return plain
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
        if value.shape != shape:
            expected = f"({shape[0]},)" if len(shape) == 1 else str(shape)
            raise ControllerError(
                f"controller {name} returned {field} of shape {value.shape}, expected {expected}"
            )
    return commands


def _raised(name: str, exc: Exception, q: Array, theta: Array) -> ControllerError:
    return ControllerError(
        f"controller {name} raised {type(exc).__name__}: {exc} {_state(q, theta)}"
    )


def _nonfinite(name: str, commands: Commands, where: str) -> NonFiniteCommandError:
    for field, value in zip(Commands._fields, commands, strict=True):
        if not np.all(np.isfinite(value)):
            return NonFiniteCommandError(
                f"controller {name} returned a non-finite {field}={value.tolist()} {where}"
            )
    raise AssertionError("no non-finite command")  # pragma: no cover - callers checked


class CheckedController:
    """The adapter bound to one controller and one run: ``checked(q, theta) -> Commands``.

    Computes the controller's name once (for messages) and keeps the checks per call to the
    few that cannot be skipped: the controller gets copies of the state (or arrays the caller
    owns no longer, with ``copy=False``), its answer is converted only if it is not already
    three float arrays of shape ``(N,)``, and one compiled pass checks finiteness.

    Parameters
    ----------
    controller : Controller
        Any callable ``controller(q, theta, dest, params)``.
    dest : array
        Destinations, shape ``(N, 3)``.
    params : Params
        The parameters of the run.
    """

    def __init__(self, controller: Controller, dest: Array, params: Params) -> None:
        self.controller = controller
        self.dest = dest
        self.params = params
        self.shape = (len(dest),)
        self._name: str | None = None
        self._one: BatchedCall | None = None
        if is_batched(controller):  # one encounter of a batched controller: a batch of one
            self._one = BatchedCall(controller, np.asarray(dest)[None], [params])

    @property
    def name(self) -> str:
        if self._name is None:
            self._name = controller_name(self.controller)
        return self._name

    def __call__(self, q: Array, theta: Array, copy: bool = True) -> Commands:
        """The checked commands at state ``(q, theta)``; see :func:`checked_commands`.

        ``copy=False`` hands ``q`` and ``theta`` to the controller as they are: for a caller
        that made them fresh for this call and keeps no reference it relies on.
        """
        if copy:
            q, theta = np.array(q, dtype=np.float64), np.array(theta, dtype=np.float64)
        if self._one is not None:
            commands, finite = self._one(q[None], theta[None])
            if not finite[0]:
                raise _nonfinite(self.name, Commands(*(c[0] for c in commands)),
                                 _state(q, theta))  # fmt: skip
            return Commands(*(c[0] for c in commands))
        try:
            out = self.controller(q, theta, self.dest, self.params)
        except Exception as exc:
            raise _raised(self.name, exc, q, theta) from exc
        return self.answer(out, q, theta)

    def answer(self, out: object, q: Array, theta: Array) -> Commands:
        """The controller's answer ``out`` at state ``(q, theta)`` as checked ``Commands``.

        Raises
        ------
        ControllerError
            ``out`` is not three arrays of shape ``(N,)`` (the message names the state).
        NonFiniteCommandError
            A command is NaN or infinite (the message names the state).
        """
        commands = _plain(out, self.shape)
        if commands is None:
            try:
                commands = _as_commands(self.name, out, self.shape)
            except ControllerError as exc:  # a wrong answer names the state that caused it
                raise ControllerError(f"{exc} {_state(q, theta)}") from None
        if not _all_finite(commands[0], commands[1], commands[2]):
            raise _nonfinite(self.name, commands, _state(q, theta))
        return commands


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
        ``u, l, v`` of eq. (1), float arrays of shape ``(N,)``, the caller's own: a
        controller that writes its answers into the same arrays each call (one output buffer
        reused) cannot change commands a trace already holds.

    Raises
    ------
    ControllerError
        The controller raised, or its answer is not three arrays of shape ``(N,)``.
    NonFiniteCommandError
        A command is NaN or infinite.
    """
    checked = CheckedController(controller, dest, params)
    checked.shape = (len(theta),)
    commands = checked(q, theta)
    return Commands(commands.u.copy(), commands.l.copy(), commands.v.copy())


class BatchedCall:
    """The adapter bound to a batched controller and a batch of runs (:mod:`.batched`).

    ``call(q (B,N,3), theta (B,N)) -> (Commands of (B,N) arrays, finite (B,))``: the answer
    may be ``Commands``, a tuple or any sequence of three arrays; each is converted to float
    and must have shape ``(B, N)``. A non-finite entry is not an error of the batch: it
    marks its run in ``finite`` (the engines stop that run as ``nonfinite``).

    Parameters
    ----------
    controller : Controller
        A controller marked ``@batched``.
    dest : array
        Destinations, shape ``(B, N, 3)``.
    params : sequence of Params
        One per run.
    """

    def __init__(self, controller: Controller, dest: Array, params: Sequence[Params]) -> None:
        self.controller = controller
        self.dest = np.asarray(dest, dtype=np.float64)
        self.params = ParamsBatch(params)
        self.name = controller_name(controller)

    def take(self, rows: np.ndarray) -> None:
        """Keep only the runs ``rows`` (the others stopped)."""
        self.dest = self.dest[rows]
        self.params = self.params.take(rows)

    def __call__(self, q: Array, theta: Array) -> tuple[Commands, np.ndarray]:
        """The checked commands of the batch at ``(q, theta)`` (the controller gets copies).

        Raises
        ------
        ControllerError
            The controller raised or answered the wrong shapes; the message names the first
            state of the batch.
        """
        shape = theta.shape
        try:
            out = self.controller(np.array(q, dtype=np.float64),
                                  np.array(theta, dtype=np.float64), self.dest.copy(),
                                  self.params)  # type: ignore[arg-type]  # fmt: skip
        except Exception as exc:
            raise ControllerError(
                f"controller {self.name} raised {type(exc).__name__}: {exc} "
                f"{_state(q[0], theta[0])} (run 0 of a batch of {shape[0]})"
            ) from exc
        commands = _as_commands(self.name, out, shape)
        finite = np.isfinite(commands.u) & np.isfinite(commands.l) & np.isfinite(commands.v)
        return commands, np.all(finite, axis=1)


@njit(cache=True)
def _nonfinite_runs(commands: Array, finite: np.ndarray) -> int:  # pragma: no cover - compiled
    # commands (M, 3, N): finite[a] = all three commands of run a are finite; returns how
    # many are not (an int: cheaper to test than the mask)
    bad = 0
    for a in range(commands.shape[0]):
        finite[a] = True
        for c in range(3):
            for i in range(commands.shape[2]):
                if not math.isfinite(commands[a, c, i]):
                    finite[a] = False
        bad += not finite[a]
    return bad


_ANSWERS = frozenset({Commands, tuple, list, np.ndarray})
"""The answer types the lockstep fast path takes as they are (all sequences of three)."""

Stop = tuple[int, ControllerError]
"""A run of a lockstep call that cannot go on: its position in ``rows`` and its fault."""


class LockstepCall:
    """The adapter bound to one controller and K runs stepped together (the lockstep engine).

    ``call(rows, q (M,N,3), theta (M,N)) -> (commands (M,3,N), stops)`` calls the controller
    once per run ``rows[a]`` on the row views ``q[a]``, ``theta[a]`` (the caller's fresh copy:
    each row is the run's own) and checks all answers together: when every answer is a
    sequence of three arrays of shape ``(N,)``, one ``np.asarray`` converts them (the common
    case); otherwise each answer goes through :meth:`CheckedController.answer`, so messages,
    conversions and faults are exactly those of one call at a time. ``stops`` lists, in order,
    each run that cannot go on: a :class:`NonFiniteCommandError` (that run only), or a
    :class:`ControllerError` — then the runs after it in ``rows`` are not called or not
    checked (a one-at-a-time engine would not have reached them). Answers are read after all
    the step's calls; the first step of two runs or more is read both ways, and a controller
    that changes an array after returning it (a reused output buffer) is then called one
    answer at a time, each copied as it comes (:meth:`_probe`).

    Parameters
    ----------
    controller : Controller
        Any callable ``controller(q, theta, dest, params)`` (a ``@batched`` one is called as
        a batch of one per run).
    dests : sequence of array
        Each run's destinations, shape ``(N, 3)``; handed to the controller as they are.
    params : sequence of Params
        Each run's parameters.
    """

    def __init__(
        self, controller: Controller, dests: Sequence[Array], params: Sequence[Params]
    ) -> None:
        self.controller = controller
        self.runs = [
            CheckedController(controller, d, p) for d, p in zip(dests, params, strict=True)
        ]
        self.fast = not is_batched(controller)
        self._rows: np.ndarray | None = None
        self._args: tuple[list[Array], list[Params]] = ([], [])
        self._finite = np.empty(0, dtype=np.bool_)
        self._probed = False

    def _bound(self, rows: np.ndarray) -> tuple[list[Array], list[Params]]:
        if rows is not self._rows:  # the engine hands the same rows until a run stops
            self._rows = rows
            self._args = ([self.runs[k].dest for k in rows], [self.runs[k].params for k in rows])
            self._finite = np.empty(len(rows), dtype=np.bool_)
        return self._args

    def __call__(self, rows: np.ndarray, q: Array, theta: Array) -> tuple[Array, list[Stop]]:
        """The checked commands of runs ``rows`` at ``(q, theta)``, and the runs that stop.

        ``commands`` has a row per run called (fewer than ``rows`` after a raise); the row of
        a run in ``stops`` is undefined.
        """
        n = theta.shape[1]
        if not self.fast:
            return self._one_by_one(rows, q, theta)
        if not self._probed and len(rows) > 1:
            return self._probe(rows, q, theta)
        dests, params = self._bound(rows)
        outs: list[Any] = []
        raised: list[Stop] = []
        try:  # extend keeps the answers before a raise: they are the runs that go on
            outs.extend(map(self.controller, q, theta, dests, params))
        except Exception as exc:
            a = len(outs)
            fault = _raised(self.runs[rows[a]].name, exc, q[a], theta[a])
            fault.__cause__ = exc
            raised.append((a, fault))
        commands = _stacked(outs, n)
        if commands is None:
            commands, stops = self._each(rows, q, theta, outs)
            if stops and not isinstance(stops[-1][1], NonFiniteCommandError):
                return commands, stops  # an interface fault: the runs after it never count
            return commands, stops + raised
        finite = self._finite[: len(outs)]
        stops = []
        if _nonfinite_runs(commands, finite):
            stops = [
                (int(a), _nonfinite(self.runs[rows[a]].name, Commands(*commands[a]),
                                    _state(q[a], theta[a])))
                for a in np.flatnonzero(~finite)
            ]  # fmt: skip
        return commands, stops + raised  # the raise is after every answered run

    def _each(
        self, rows: np.ndarray, q: Array, theta: Array, outs: list[Any]
    ) -> tuple[Array, list[Stop]]:
        """Each answer checked as one call of :class:`CheckedController` checks it."""
        return _in_turn(len(outs), theta.shape[1],
                        lambda a: self.runs[rows[a]].answer(outs[a], q[a], theta[a]))  # fmt: skip

    def _probe(self, rows: np.ndarray, q: Array, theta: Array) -> tuple[Array, list[Stop]]:
        """The first step of two runs or more: each answer copied as it comes, then all read
        again. A controller that writes into arrays it returned before (one output buffer
        reused) would make the batched read, after all of a step's calls, see only its last
        answer: if any answer changed, this controller takes the one-by-one path for good."""
        dests, params = self._bound(rows)
        answered: dict[int, Any] = {}

        def checked(a: int) -> Commands:
            run = self.runs[rows[a]]
            try:
                out = self.controller(q[a], theta[a], dests[a], params[a])
            except Exception as exc:
                raise _raised(run.name, exc, q[a], theta[a]) from exc
            commands = run.answer(out, q[a], theta[a])
            answered[a] = out  # only answers that passed the checks fill a row
            return commands

        commands, stops = _in_turn(len(rows), theta.shape[1], checked)
        self._probed = True
        again = _stacked(list(answered.values()), theta.shape[1])
        if again is None or not np.array_equal(again, commands[list(answered)], equal_nan=True):
            self.fast = False
        return commands, stops

    def _one_by_one(self, rows: np.ndarray, q: Array, theta: Array) -> tuple[Array, list[Stop]]:
        return _in_turn(len(rows), theta.shape[1],
                        lambda a: self.runs[rows[a]](q[a], theta[a], copy=False))  # fmt: skip


def _in_turn(m: int, n: int, checked: Callable[[int], Commands]) -> tuple[Array, list[Stop]]:
    """``checked(a)`` for a = 0, 1, ...: the commands and the stops, up to an interface fault."""
    commands = np.empty((m, 3, n))
    stops: list[Stop] = []
    for a in range(m):
        try:
            commands[a] = checked(a)
        except NonFiniteCommandError as exc:
            stops.append((a, exc))
        except ControllerError as exc:
            stops.append((a, exc))
            break
    return commands, stops


def _stacked(outs: list[Any], n: int) -> Array | None:
    """The answers as one ``(M, 3, N)`` float array when each is a sequence of three arrays of
    shape ``(N,)`` (converted as :func:`_as_commands` converts them), else None."""
    m = len(outs)
    if m == 0:
        return np.empty((0, 3, n))
    try:
        types = set(map(type, outs))
        if not types <= _ANSWERS or (types != {Commands} and set(map(len, outs)) != {3}):
            return None  # (a Commands always has three)
        flat = np.asarray(list(chain.from_iterable(outs)), dtype=np.float64)
    except (TypeError, ValueError):
        return None
    return flat.reshape(m, 3, n) if flat.shape == (3 * m, n) else None
