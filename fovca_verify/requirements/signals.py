"""The signal vocabulary of a run: what a requirement (an STL spec or a Python function) reads.

Every signal has one value per sample of the run, at times ``k dt`` for ``k = 0 .. T`` (the
``T + 1`` sampled states of a run of ``T`` steps; time in seconds). The commands ``u``,
``l``, ``v`` at sample ``k`` are those applied over ``[k dt, (k+1) dt]``; the last sample,
which no command follows, holds the last command (the commands are held between samples).
Fleet-level signals:

* ``gap`` (m) — the smallest ``||q_i - q_j|| - 2r`` over pairs (negative: the collision
  spheres overlap), at the sample (not inside the step, unlike the ``separation`` property);
* ``range_rate`` (m/s) — ``d/dt ||q_i - q_j||`` of the pair with the smallest gap, from the
  commanded velocities plus the world's wind (negative: closing in);
* ``blind`` (1 or 0) — 1 when both aircraft of some approaching pair (range rate below 0) are
  outside each other's field of view (faithful bearings, ``lambda_ij > alpha_s`` and
  ``lambda_ji > alpha_s``, eq. 3), else 0;
* ``u`` (rad/s), ``l`` (m/s), ``v`` (m/s) — the largest magnitude over aircraft of the turn
  rate, climb rate and speed commands;
* ``z_dev`` (m) — the largest altitude change from the start over aircraft.

Per pair ``i < j`` (aircraft indices from 0): ``gap_i_j``, ``range_rate_i_j``,
``blind_i_j``; per aircraft ``i``: ``u_i``, ``l_i``, ``v_i`` (the command itself, signed),
``z_dev_i`` (signed altitude change). Directed pair signals ``NAME_i_j`` (``i != j``: i's
view of j; ``bearing``, ``beta_a``, ``beta_d``, ``weight``, ``sees``, ``climb_away``) are those
of :mod:`.law_signals`, computed from the sampled states the kernel records beside the others.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..engines.channels import CH_L, CH_X, CHANNEL_KINDS, FLEET, STATE_KINDS, channels_of_states
from ..engines.reference import Trace
from ..errors import InputError
from ..model.geometry import Array
from ..model.params import Params
from .law_signals import directed_name_problem, directed_names, directed_signals, is_directed_name

__all__ = [
    "AIRCRAFT_SIGNALS",
    "FLEET_SIGNALS",
    "PAIR_SIGNALS",
    "SignalError",
    "Signals",
    "channel_table",
    "check_signal_names",
    "is_signal_name",
    "signal_names",
    "signals_csv",
    "signals_from_channels",
    "signals_from_states",
    "signals_from_trace",
]

FLEET_SIGNALS: dict[str, str] = {
    "gap": "m, smallest ||q_i - q_j|| - 2r over pairs",
    "range_rate": "m/s, d/dt ||q_i - q_j|| of the closest pair",
    "blind": "1 when both aircraft of some approaching pair are outside each other's field "
    "of view, else 0",
    "u": "rad/s, largest |u_i| over aircraft",
    "l": "m/s, largest |l_i| over aircraft",
    "v": "m/s, largest |v_i| over aircraft",
    "z_dev": "m, largest |z_i - z_i(0)| over aircraft",
}
"""The fleet-level signals, with their units and meanings."""
PAIR_SIGNALS: dict[str, str] = {
    "gap": "m, ||q_i - q_j|| - 2r",
    "range_rate": "m/s, d/dt ||q_i - q_j||",
    "blind": "1 when the pair approaches and each is outside the other's field of view",
}
"""Per-pair signals, named ``NAME_i_j`` with ``i < j``."""
AIRCRAFT_SIGNALS: dict[str, str] = {
    "u": "rad/s, turn-rate command",
    "l": "m/s, climb-rate command",
    "v": "m/s, speed command",
    "z_dev": "m, z_i - z_i(0)",
}
"""Per-aircraft signals, named ``NAME_i``."""

_PAIR = re.compile(r"^(gap|range_rate|blind)_(\d+)_(\d+)$")
_AIRCRAFT = re.compile(r"^(u|l|v|z_dev)_(\d+)$")


class SignalError(InputError):
    """A requirement names a signal the vocabulary does not have (for this fleet)."""


def signal_names(n_aircraft: int) -> list[str]:
    """Every signal of a fleet of ``n_aircraft``: fleet-level, per pair, per aircraft."""
    pairs = [(i, j) for i in range(n_aircraft) for j in range(i + 1, n_aircraft)]
    return [
        *FLEET_SIGNALS,
        *(f"{name}_{i}_{j}" for name in PAIR_SIGNALS for i, j in pairs),
        *(f"{name}_{i}" for name in AIRCRAFT_SIGNALS for i in range(n_aircraft)),
        *directed_names(n_aircraft),
    ]


def is_signal_name(name: str) -> bool:
    """Whether ``name`` has the form of a signal of some fleet (indices not checked)."""
    pattern = bool(_PAIR.match(name) or _AIRCRAFT.match(name)) or is_directed_name(name)
    return name in FLEET_SIGNALS or pattern


def check_signal_names(names: Iterable[str], n_aircraft: int | None = None) -> None:
    """Raise :class:`SignalError` for the first name that is not a signal (of this fleet).

    With ``n_aircraft`` None only the form is checked (``gap_0_1``, ``u_3``); with a count
    the indices must name aircraft of the fleet and a pair must have ``i < j``.
    """
    for name in names:
        pair, one = _PAIR.match(name), _AIRCRAFT.match(name)
        if name in FLEET_SIGNALS:
            continue
        if is_directed_name(name):
            problem = directed_name_problem(name, n_aircraft)
            if problem is not None:
                raise SignalError(problem)
            continue
        if pair is None and one is None:
            raise SignalError(
                f"signal {name!r:.60}: unknown; the signals are {', '.join(FLEET_SIGNALS)}, "
                "per pair gap_i_j, range_rate_i_j, blind_i_j (i < j) and per aircraft "
                "u_i, l_i, v_i, z_dev_i, per ordered pair bearing_i_j, beta_a_i_j, beta_d_i_j, "
                "weight_i_j, sees_i_j, climb_away_i_j (i != j)"
            )
        if pair is not None:
            i, j = int(pair.group(2)), int(pair.group(3))
            if not i < j or (n_aircraft is not None and j >= n_aircraft):
                raise SignalError(
                    f"signal {name!r}: a pair signal needs aircraft i < j"
                    + ("" if n_aircraft is None else f" < {n_aircraft} (the fleet's size)")
                )
        if one is not None and n_aircraft is not None and int(one.group(2)) >= n_aircraft:
            raise SignalError(
                f"signal {name!r}: aircraft {one.group(2)} is not in a fleet of {n_aircraft}"
            )


@dataclass(frozen=True)
class Signals:
    """The signals of a batch of ``B`` runs, each an array ``(B, T)`` (``T`` samples at most).

    Run ``b`` has ``lengths[b]`` samples; past them its arrays hold its last sample (so a
    function that reads whole rows, such as a minimum, sees the run's own values only).
    ``time`` is ``k dt`` for every row.
    """

    dt: float
    n_aircraft: int
    lengths: np.ndarray
    values: Mapping[str, np.ndarray] = field(repr=False)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return np.broadcast_to(np.arange(self.width) * self.dt, (len(self), self.width))
        if name not in self.values:
            check_signal_names([name], self.n_aircraft)
            raise SignalError(f"signal {name!r}: not computed for this batch")
        return self.values[name]

    def __len__(self) -> int:
        return int(self.lengths.shape[0])

    @property
    def width(self) -> int:
        """``T``, the number of columns (the longest run's samples)."""
        return int(max(self.lengths.max(initial=1), 1))

    def run(self, b: int) -> dict[str, np.ndarray]:
        """Run ``b``'s signals as 1-D arrays of its own length, with ``time`` first."""
        n = int(self.lengths[b])
        return {"time": np.arange(n) * self.dt, **{k: v[b, :n] for k, v in self.values.items()}}


def channel_table(names: Iterable[str], n_aircraft: int) -> np.ndarray:
    """The channel table (:mod:`~fovca_verify.engines.channels`) of the signals ``names``:
    one row ``(kind, index)`` per name, in order (the names are checked first), a directed
    signal of :mod:`.law_signals` excepted; if there is one, the rows of every aircraft's
    state and climb command follow (:data:`~fovca_verify.engines.channels.STATE_KINDS`, then
    ``l``), from which :func:`signals_from_channels` computes it."""
    names = list(names)
    check_signal_names(names, n_aircraft)
    rows = []
    for name in (name for name in names if not is_directed_name(name)):
        pair, one = _PAIR.match(name), _AIRCRAFT.match(name)
        if pair is not None:
            i, j = int(pair.group(2)), int(pair.group(3))  # its index in triu order
            rows.append((CHANNEL_KINDS.index(pair.group(1)),
                         i * (2 * n_aircraft - i - 1) // 2 + j - i - 1))  # fmt: skip
        elif one is not None:
            rows.append((CHANNEL_KINDS.index(one.group(1)), int(one.group(2))))
        else:
            rows.append((CHANNEL_KINDS.index(name), FLEET))
    if any(is_directed_name(name) for name in names):
        kinds = [CH_X + k for k in range(len(STATE_KINDS))] + [CH_L]
        rows += [(kind, i) for kind in kinds for i in range(n_aircraft)]
    return np.array(rows, dtype=np.int64).reshape(-1, 2)


def signals_from_channels(
    values: Array, names: Iterable[str], lengths: Array, params: Params, n_aircraft: int
) -> Signals:
    """:class:`Signals` of recorded channels ``values`` (C, B, T) of the table
    :func:`channel_table` gives for ``names``; the directed signals computed from the
    recorded states (:func:`~.law_signals.directed_signals`)."""
    names = list(names)
    lengths = np.asarray(lengths, dtype=np.int64)
    plain = [name for name in names if not is_directed_name(name)]
    out = dict(zip(plain, values[: len(plain)], strict=True))
    if len(plain) < len(names):  # the states follow: x, y, z, heading, then l, per aircraft
        recorded = values[len(plain) :].reshape(-1, n_aircraft, *values.shape[1:])
        per_aircraft = np.moveaxis(recorded, 1, -1)  # (kinds, B, T, N)
        q = np.ascontiguousarray(np.moveaxis(per_aircraft[:3], 0, -1))  # (B, T, N, 3)
        theta, l = (np.ascontiguousarray(a) for a in per_aircraft[3:5])  # as stored states
        out |= directed_signals(q, theta, l, params, names)
    return Signals(params.dt, n_aircraft, lengths, {name: out[name] for name in names})


def signals_from_states(
    q: Array,
    theta: Array,
    u: Array,
    l: Array,
    v: Array,
    params: Params,
    lengths: Array | None = None,
    wind: Array | None = None,
    names: Iterable[str] | None = None,
) -> Signals:
    """The signals of a batch of recorded runs (computed by
    :func:`~fovca_verify.engines.channels.channels_of_states`, as the kernel records them).

    Parameters
    ----------
    q, theta : Array
        Sampled states, ``(B, T, N, 3)`` and ``(B, T, N)``.
    u, l, v : Array
        The commands at each sample, ``(B, T, N)`` each (the last sample's held).
    params : Params
        The runs' parameters (``r``, ``alpha_s``, ``dt``).
    lengths : Array, optional
        Samples of each run, ``(B,)``; default ``T`` for all.
    wind : Array, optional
        Each aircraft's wind, broadcastable to ``(B, T, N, 3)``; None: no wind.
    names : iterable of str, optional
        The signals wanted (default: all of :func:`signal_names`).
    """
    q = np.ascontiguousarray(q, dtype=np.float64)
    batch, width, n = q.shape[:3]
    lengths = np.full(batch, width) if lengths is None else np.asarray(lengths, dtype=np.int64)
    wanted = signal_names(n) if names is None else list(dict.fromkeys(names))
    table = channel_table(wanted, n)
    theta, u, l, v = (
        np.ascontiguousarray(np.broadcast_to(a, (batch, width, n)), dtype=np.float64)
        for a in (theta, u, l, v)
    )
    winds = np.zeros(q.shape) if wind is None else np.broadcast_to(wind, q.shape)
    values = np.empty((len(table), batch, width))
    channels_of_states(q, theta, u, l, v, np.ascontiguousarray(winds, dtype=np.float64),
                       np.ascontiguousarray(lengths), math.cos(params.alpha_s), 2.0 * params.r,
                       table, values)  # fmt: skip
    return signals_from_channels(values, wanted, lengths, params, n)


def signals_from_trace(trace: Trace, names: Iterable[str] | None = None) -> Signals:
    """The signals of one :class:`~fovca_verify.engines.reference.Trace`, a batch of one.

    The ``T + 1`` sampled states of a run of ``T`` steps, the commands of each step, the last
    held at the final sample; the trace's wind (constant or per step) is in the range rates.
    """
    steps = trace.steps_done
    samples = steps + 1
    held = np.minimum(np.arange(samples), max(steps - 1, 0))

    def commands(a: Array) -> Array:
        if steps == 0:
            return np.full((1, trace.q.shape[1]), np.nan)
        return np.asarray(a)[held]

    wind = trace.wind
    if wind is not None and np.ndim(wind) == 3:
        wind = np.asarray(wind)[held][None]
    return signals_from_states(
        trace.q[None, :samples], trace.theta[None, :samples], commands(trace.u)[None],
        commands(trace.l)[None], commands(trace.v)[None], trace.params, None, wind, names,
    )  # fmt: skip


def signals_csv(signals: Signals, run: int = 0) -> str:
    """One run's signals as CSV: a header, then one row per sample; ``time`` first.

    Values are written with 17 significant digits, so a reader gets the same floats back.
    """
    columns = signals.run(run)
    lines = [",".join(columns)]
    table = np.column_stack(list(columns.values()))
    lines += [",".join(f"{x:.17g}" for x in row) for row in table]
    return "\n".join(lines) + "\n"
