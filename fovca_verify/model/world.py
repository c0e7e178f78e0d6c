"""The world around the law: disturbance and imperfection knobs, the paper's ideal by default.

The paper proves its guarantees for an ideal world: every aircraft within ``R_s`` and the field
of view is seen at once and exactly, the turn rate is unbounded, there is no wind and every
aircraft runs the same law. A :class:`World` relaxes each assumption by one knob (see
docs/model.md for their physical meaning and typical values):

* **sensing** (the perception model, applied per observer and target):
  ``latency`` ``tau`` — the observer sees the others as they were ``tau`` ago (a whole number
  of steps ``dt``; other values are refused, not interpolated); ``bearing_noise`` — the standard
  deviation (rad) of a Gaussian added to the perceived azimuth and, independently, to the
  perceived elevation of each other aircraft; ``range_noise`` — the relative standard deviation
  of the perceived range; ``detection_range`` — a surface gap beyond which the other is not
  seen; ``p_miss`` — the probability per step and per (observer, target) that it is not seen.
  Draws are seeded by :mod:`fovca_verify.model.noise` from ``(seed, step, observer, target)``.
* **actuation**: ``u_max`` — the turn-rate saturation ``|u| <= u_max``; ``actuator_lag`` — the
  time constant of a first-order lag ``u_applied += dt / lag (u_cmd - u_applied)`` (the applied
  turn rate starts at 0, wings level; ``lag`` 0 means none, else it must be at least ``dt``).
  The saturation acts on the command, before the lag.
* **wind**: a constant ``wind`` vector added to every aircraft's velocity in eq. (1), plus an
  optional ``aircraft_wind`` per aircraft (added to ``wind``), so a differential wind is
  possible.
* **adversarial signals** (:mod:`fovca_verify.model.disturbance`): ``wind_points`` (K, N, 3), a
  time-varying wind per aircraft added to the constant one, and ``bearing_points`` (K, N), an
  azimuth error per observer added to every bearing it perceives, and ``miss_points`` (K, N),
  a 0/1 pattern per observer, blind (1: it misses every other aircraft, as with ``p_miss =
  1``) or seeing (0), always piecewise-constant; control points over ``[0, signal_horizon]``
  s, ``signal_interpolation`` ``linear`` or ``constant`` (wind and bearing).
* **mixed fleets**: ``modes`` per aircraft: ``avoid`` (the controller under test),
  ``straight`` (heading held, speed ``v_plus``, no climb) or ``baseline2d`` (the 2D baseline
  of the earlier work, :data:`fovca_verify.model.law.baseline_2d`).

With every knob at its default (:meth:`World.is_ideal`) the engines take the code path they
took before the world existed, so every result is unchanged bit for bit.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError, Ref
from .disturbance import INTERPOLATIONS, signal_at
from .geometry import Array
from .params import number_of, split_assignment

__all__ = [
    "IDEAL",
    "MODES",
    "MODE_AVOID",
    "MODE_BASELINE",
    "World",
    "WorldError",
    "knob_names",
    "parse_knob",
    "world_with",
]

MODES = ("avoid", "straight", "baseline2d")
"""The per-aircraft modes of a mixed fleet (their codes are their indices)."""
MODE_AVOID, MODE_STRAIGHT, MODE_BASELINE = range(3)


class WorldError(InputError):
    """A world knob is out of its domain; the message names the knob, the value and the rule."""


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise WorldError(f"world {name}={value!r}: must be a real number")
    if math.isnan(value):
        raise WorldError(f"world {name}={value!r}: must not be NaN")
    return float(value)


def _vector(name: str, value: object) -> tuple[float, float, float]:
    if not isinstance(value, list | tuple | np.ndarray) or len(value) != 3:
        raise WorldError(f"world {name}={value!r}: must be 3 numbers (wx, wy, wz)")
    out = tuple(_number(name, v) for v in value)
    if not all(math.isfinite(v) for v in out):
        raise WorldError(f"world {name}={value!r}: must be finite")
    return out[0], out[1], out[2]


def _points(name: str, value: object, ndim: int) -> tuple[Any, ...]:
    """Control points as nested tuples of floats: ``(K, N, 3)`` or ``(K, N)``."""
    if isinstance(value, tuple | list) and len(value) == 0:
        return ()
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise WorldError(f"world {name}: expected numbers, got {value!r:.80}") from None
    shape = "K x N x 3" if ndim == 3 else "K x N"
    if arr.ndim != ndim or (ndim == 3 and arr.shape[2] != 3) or 0 in arr.shape:
        raise WorldError(f"world {name}: shape {arr.shape}, expected {shape}")
    if not np.all(np.isfinite(arr)):
        raise WorldError(f"world {name}: contains NaN or infinity")
    return _tuples(arr.tolist())


def _tuples(value: Any) -> Any:
    return tuple(_tuples(v) for v in value) if isinstance(value, list | tuple) else value


def _plain(value: Any) -> Any:
    return [_plain(v) for v in value] if isinstance(value, tuple) else value


@dataclass(frozen=True, kw_only=True, slots=True)
class World:
    """Disturbance and imperfection knobs; every default is the paper's ideal world.

    Examples
    --------
    >>> World().is_ideal, World(latency=0.1).is_ideal, World(latency=0.1).perceives
    (True, False, True)
    >>> World(wind=(0.05, 0.0, 0.0)).has_wind, World(latency=0.12).delay_steps(0.05)
    (True, 2)
    """

    latency: float = 0.0
    bearing_noise: float = 0.0
    range_noise: float = 0.0
    detection_range: float = math.inf
    p_miss: float = 0.0
    u_max: float = math.inf
    actuator_lag: float = 0.0
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0)
    aircraft_wind: tuple[tuple[float, float, float], ...] = ()
    modes: tuple[str, ...] = ()
    seed: int = 0
    wind_points: tuple[tuple[tuple[float, ...], ...], ...] = ()
    bearing_points: tuple[tuple[float, ...], ...] = ()
    miss_points: tuple[tuple[float, ...], ...] = ()
    signal_horizon: float = 0.0
    signal_interpolation: str = "linear"

    def __post_init__(self) -> None:
        for name in ("latency", "bearing_noise", "range_noise", "actuator_lag"):
            value = _number(name, getattr(self, name))
            if not (math.isfinite(value) and value >= 0.0):
                raise WorldError(f"world {name}={value!r}: must be finite and >= 0")
            object.__setattr__(self, name, value)
        for name in ("detection_range", "u_max"):
            value = _number(name, getattr(self, name))
            if not value > 0.0:
                raise WorldError(f"world {name}={value!r}: must be > 0 (inf: no limit)")
            object.__setattr__(self, name, value)
        p_miss = _number("p_miss", self.p_miss)
        if not 0.0 <= p_miss <= 1.0:
            raise WorldError(f"world p_miss={p_miss!r}: must be a probability in [0, 1]")
        object.__setattr__(self, "p_miss", p_miss)
        object.__setattr__(self, "wind", _vector("wind", self.wind))
        if not isinstance(self.aircraft_wind, list | tuple):
            raise WorldError(f"world aircraft_wind={self.aircraft_wind!r}: must be a list")
        winds = tuple(_vector("aircraft_wind", w) for w in self.aircraft_wind)
        object.__setattr__(self, "aircraft_wind", winds)
        if not isinstance(self.modes, list | tuple) or any(m not in MODES for m in self.modes):
            raise WorldError(f"world modes={self.modes!r}: each must be one of {MODES}")
        object.__setattr__(self, "modes", tuple(self.modes))
        seed = self.seed
        if (
            isinstance(seed, bool)
            or not isinstance(seed, int | np.integer)
            or not (0 <= seed < 2**63)
        ):
            raise WorldError(f"world seed={seed!r}: must be a whole number in [0, 2**63)")
        object.__setattr__(self, "seed", int(seed))
        object.__setattr__(self, "wind_points", _points("wind_points", self.wind_points, 3))
        object.__setattr__(
            self, "bearing_points", _points("bearing_points", self.bearing_points, 2)
        )
        object.__setattr__(self, "miss_points", _points("miss_points", self.miss_points, 2))
        if any(v not in (0.0, 1.0) for row in self.miss_points for v in row):
            raise WorldError("world miss_points: each must be 0 (sees) or 1 (blind)")
        horizon = _number("signal_horizon", self.signal_horizon)
        if not (math.isfinite(horizon) and horizon >= 0.0):
            raise WorldError(f"world signal_horizon={horizon!r}: must be finite and >= 0")
        if (self.wind_points or self.bearing_points or self.miss_points) and not horizon > 0.0:
            raise WorldError(f"world signal_horizon={horizon!r}: must be > 0 with a signal")
        object.__setattr__(self, "signal_horizon", horizon)
        if self.signal_interpolation not in INTERPOLATIONS:
            raise WorldError(
                f"world signal_interpolation={self.signal_interpolation!r}: must be one of "
                f"{INTERPOLATIONS}"
            )

    # -- what is on ---------------------------------------------------------------------------

    @property
    def is_ideal(self) -> bool:
        """Every knob at its default: the paper's world (the engines' original code path)."""
        return self == IDEAL

    @property
    def perceives(self) -> bool:
        """A sensing knob is on: each observer runs its law on its own perceived fleet."""
        return (
            self.latency > 0.0
            or self.bearing_noise > 0.0
            or self.range_noise > 0.0
            or self.detection_range < math.inf
            or self.p_miss > 0.0
            or bool(self.bearing_points)
            or bool(self.miss_points)
        )

    @property
    def has_wind(self) -> bool:
        return any(self.wind) or any(any(w) for w in self.aircraft_wind) or bool(self.wind_points)

    def signal_arrays(self, n_aircraft: int) -> tuple[Array, Array, Array]:
        """The control points as arrays: wind ``(K, N, 3)``, bearing and miss ``(K, N)``
        (``K = 0`` when the signal is off)."""
        wind = np.array(self.wind_points, dtype=np.float64).reshape(-1, n_aircraft, 3)
        bearing = np.array(self.bearing_points, dtype=np.float64).reshape(-1, n_aircraft)
        miss = np.array(self.miss_points, dtype=np.float64).reshape(-1, n_aircraft)
        return wind, bearing, miss

    def wind_at(self, t: float, n_aircraft: int) -> Array:
        """Each aircraft's wind at time ``t``: the constant part plus the signal, ``(N, 3)``."""
        winds = self.wind_matrix(n_aircraft)
        if self.wind_points:
            now = np.empty(3 * n_aircraft)
            points = self.signal_arrays(n_aircraft)[0]
            signal_at(points.reshape(len(points), -1), t, self.signal_horizon,
                      self.signal_interpolation == "linear", now)  # fmt: skip
            winds = winds + now.reshape(n_aircraft, 3)
        return winds

    def bearing_at(self, t: float, n_aircraft: int) -> Array:
        """Each observer's azimuth error at time ``t`` (rad), ``(N,)``."""
        now = np.zeros(n_aircraft)
        if self.bearing_points:
            points = self.signal_arrays(n_aircraft)[1]
            signal_at(points, t, self.signal_horizon, self.signal_interpolation == "linear", now)
        return now

    def blind_at(self, t: float, n_aircraft: int) -> Array:
        """Each observer's miss signal at time ``t``, ``(N,)``: 1 blind, 0 seeing
        (piecewise-constant whatever ``signal_interpolation``)."""
        now = np.zeros(n_aircraft)
        if self.miss_points:
            signal_at(self.signal_arrays(n_aircraft)[2], t, self.signal_horizon, False, now)
        return now

    # -- per scenario -------------------------------------------------------------------------

    def check(self, n_aircraft: int, dt: float) -> None:
        """Refuse knobs that do not fit a scenario of ``n_aircraft`` at time step ``dt``."""
        steps = self.latency / dt
        if abs(steps - round(steps)) > 1e-9 * max(1.0, steps):
            raise WorldError(
                f"world latency={self.latency!r}: must be a whole number of steps dt={dt!r} "
                "(not interpolated)"
            )
        if 0.0 < self.actuator_lag < dt:
            raise WorldError(
                f"world actuator_lag={self.actuator_lag!r}: must be 0 or >= dt={dt!r} "
                "(the Euler lag overshoots below dt)"
            )
        sizes = {
            "aircraft_wind": len(self.aircraft_wind),
            "modes": len(self.modes),
            "wind_points": len(self.wind_points[0]) if self.wind_points else 0,
            "bearing_points": len(self.bearing_points[0]) if self.bearing_points else 0,
            "miss_points": len(self.miss_points[0]) if self.miss_points else 0,
        }
        for name, given in sizes.items():
            if given not in (0, n_aircraft):
                raise WorldError(
                    f"world {name}: {given} entries for {n_aircraft} aircraft (give one per "
                    "aircraft, or none)"
                )

    def delay_steps(self, dt: float) -> int:
        """The latency in steps of ``dt``."""
        return round(self.latency / dt)

    def wind_matrix(self, n_aircraft: int) -> Array:
        """Each aircraft's wind, ``wind`` plus its ``aircraft_wind``: shape ``(N, 3)``."""
        winds = np.tile(np.array(self.wind, dtype=np.float64), (n_aircraft, 1))
        if self.aircraft_wind:
            winds = winds + np.array(self.aircraft_wind, dtype=np.float64)
        return winds

    def mode_codes(self, n_aircraft: int) -> np.ndarray:
        """Each aircraft's mode as its index in :data:`MODES` (all ``avoid`` by default)."""
        modes = self.modes or ("avoid",) * n_aircraft
        return np.array([MODES.index(m) for m in modes], dtype=np.int64)

    # -- files --------------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The knobs that differ from their default (empty for the ideal world; JSON-ready)."""
        out: dict[str, Any] = {}
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if value != getattr(IDEAL, field.name):
                out[field.name] = _plain(value)
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> World:
        """A world from a mapping of knob names (unknown names are an error)."""
        if not isinstance(data, Mapping):
            raise WorldError(f"world: expected an object, got {data!r:.80}")
        unknown = sorted(set(data) - set(knob_names()))
        if unknown:
            raise WorldError(
                f"unknown world knob {unknown[0]!r}: known are {', '.join(knob_names())}"
            )
        return cls(**dict(data))

    def replace(self, **changes: Any) -> World:
        """A copy with some knobs changed (validated like the constructor)."""
        return World.from_dict({**{f: getattr(self, f) for f in knob_names()}, **changes})


IDEAL = World()
"""The paper's world: every knob at its default."""


def knob_names() -> tuple[str, ...]:
    """The knobs of :class:`World`, in declaration order."""
    return tuple(f.name for f in dataclasses.fields(World))


def parse_knob(text: str, argument: str = "world") -> tuple[str, Any]:
    """Parse ``NAME=VALUE`` (as given to ``--world``) into a knob name and value.

    Scalars are floats (``inf`` allowed; a ``deg`` suffix converts degrees to radians, e.g.
    ``bearing_noise=2deg``), ``seed`` a whole number, ``wind=wx,wy,wz``,
    ``aircraft_wind=wx,wy,wz/wx,wy,wz/...`` (one triple per aircraft) and
    ``modes=avoid,straight``. A :class:`WorldError` names ``argument``.

    Examples
    --------
    >>> parse_knob("latency=0.1"), parse_knob("wind=0.1,0,0")
    (('latency', 0.1), ('wind', (0.1, 0.0, 0.0)))
    >>> name, value = parse_knob("bearing_noise=2deg")
    >>> name, round(value, 6)
    ('bearing_noise', 0.034907)
    """
    name, raw = split_assignment(text, argument, knob_names(), "knob", "latency=0.1", WorldError)

    def number(part: str) -> float:
        return number_of(part, text, argument, WorldError)

    if name in ("wind_points", "bearing_points", "miss_points"):
        raise WorldError(
            Ref(argument), f" {text!r}: a signal's control points come from a scenario or "
            "counterexample file, or from fuzz's ", Ref("disturbance"),
        )  # fmt: skip
    if name == "modes":
        return name, tuple(m.strip() for m in raw.split(","))
    if name == "wind":
        return name, tuple(number(p) for p in raw.split(","))
    if name == "aircraft_wind":
        return name, tuple(tuple(number(p) for p in w.split(",")) for w in raw.split("/"))
    if name == "seed":
        try:
            return name, int(raw)
        except ValueError:
            raise WorldError(Ref(argument), f" {text!r}: {raw!r} is not a whole number") from None
    return name, number(raw)


def world_with(base: World, assignments: list[str], argument: str = "world") -> World:
    """``base`` with ``--world NAME=VALUE`` assignments applied and validated.

    Examples
    --------
    >>> w = world_with(IDEAL, ["p_miss=0.2", "u_max=1.5"])
    >>> w.p_miss, w.u_max, w.is_ideal
    (0.2, 1.5, False)
    >>> world_with(IDEAL, []) is IDEAL
    True
    """
    changes = dict(parse_knob(a, argument) for a in assignments)
    if not changes:
        return base
    try:
        return base.replace(**changes)
    except WorldError as exc:
        raise WorldError(Ref(argument), f": {exc}") from None
