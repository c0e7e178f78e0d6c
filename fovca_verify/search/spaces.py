"""Search spaces: the unit cube ``[0, 1]^D`` mapped onto encounters.

Every falsifier works in the unit cube, so one space serves random search, the optimisers and
hypothesis alike, and a point ``x`` in a counterexample file is enough to rebuild its state.

* ``pair`` — aircraft i at the origin, aircraft j anywhere on the sphere of surface gap
  ``[min_gap, max_gap]`` around it, both headings free, destinations 200 away in any
  horizontal direction with a climb slope in ``[-0.5, 0.5]``.
* ``fig5`` — the randomised two tracks of Fig. 5 (``e``, ``psi``, ``h`` over their ranges).
* ``swarm`` — N aircraft in a box, free headings, each bound for its own point in the box or
  all for one shared point.

Any space can also search parameters: ``ParamRange("K_avoid", 10, 100)`` adds a coordinate,
and adversarial disturbance signals: a :class:`~fovca_verify.model.disturbance.Disturbance` adds
their control points as the last coordinates.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError, Ref
from ..model.disturbance import Disturbance, DisturbancePoints
from ..model.geometry import Array
from ..model.mutants import Mutant
from ..model.params import HALF_PI, ParamError, Params, field_names, parse_assignment
from ..model.scenarios import Scenario, fig5_encounter
from ..model.world import IDEAL, World

__all__ = [
    "MAX_FLEET",
    "SEARCH_PARAM",
    "SPACES",
    "TWO_PI",
    "Encounters",
    "Fig5Space",
    "PairSpace",
    "ParamRange",
    "SearchSpace",
    "SqueezeSpace",
    "SwarmSpace",
    "make_space",
    "mutant_space",
]

TWO_PI = 2.0 * math.pi
SEARCH_PARAM = Ref("search_param")
"""The argument a :class:`ParamRange` comes from (``--search-param`` on the command line)."""

MAX_FLEET = 1000
"""Largest swarm (the kernel's work grows as the square of the fleet)."""


@dataclass(frozen=True)
class ParamRange:
    """A parameter searched over ``[low, high]`` (``--search-param NAME=LO:HI``)."""

    name: str
    low: float
    high: float

    @classmethod
    def parse(cls, text: str, base: Params) -> ParamRange:
        name, sep, bounds = text.partition("=")
        low_text, colon, high_text = bounds.partition(":")
        if not sep or not colon:
            raise ParamError(SEARCH_PARAM, f" {text!r}: expected NAME=LO:HI, e.g. K_avoid=10:100")
        _, low = parse_assignment(f"{name}={low_text}", SEARCH_PARAM.argument)
        _, high = parse_assignment(f"{name}={high_text}", SEARCH_PARAM.argument)
        found = cls(name.strip(), low, high)
        found.validate(base)
        return found

    def validate(self, base: Params) -> None:
        if self.name not in field_names():
            raise ParamError(SEARCH_PARAM, f" {self.name!r}: unknown parameter")
        if not self.low < self.high:
            raise ParamError(
                SEARCH_PARAM, f" {self.name}={self.low!r}:{self.high!r}: needs LO < HI"
            )
        for value in (self.low, self.high):  # the rules are intervals: both ends suffice
            try:
                base.replace(**{self.name: value})
            except ParamError as exc:
                raise ParamError(SEARCH_PARAM, f" {self.name}: {exc}") from None

    def value(self, unit: float) -> float:
        return self.low + unit * (self.high - self.low)


@dataclass(frozen=True)
class Encounters:
    """A decoded batch: B encounters of N aircraft, ready for the kernel or the engine."""

    q0: Array
    theta0: Array
    dest: Array
    params: list[Params]
    steps: int
    name: str
    world: World = IDEAL
    wind_points: Array | None = None
    """Per-run control points of an adversarial wind, ``(B, K, N, 3)`` (None: no signal)."""
    bearing_points: Array | None = None
    """Per-run control points of an adversarial bearing error, ``(B, K, N)``."""
    miss_points: Array | None = None
    """Per-run missed-detection patterns (0 sees, 1 blind), ``(B, K, N)``."""

    def __len__(self) -> int:
        return int(self.q0.shape[0])

    @property
    def signals(self) -> DisturbancePoints:
        return self.wind_points, self.bearing_points, self.miss_points

    def scenario(self, b: int) -> Scenario:
        world = self.world
        if self.wind_points is not None:
            world = world.replace(wind_points=self.wind_points[b])
        if self.bearing_points is not None:
            world = world.replace(bearing_points=self.bearing_points[b])
        if self.miss_points is not None:
            world = world.replace(miss_points=self.miss_points[b])
        return Scenario(
            self.q0[b],
            self.theta0[b],
            self.dest[b],
            self.steps,
            self.params[b],
            f"{self.name}[{b}]",
            world,
        )


@dataclass(frozen=True)
class SearchSpace(ABC):
    """A map from ``[0, 1]^dim`` to encounters; the last coordinates are parameters.

    ``world`` (:mod:`fovca_verify.model.world`) holds for every encounter: the knobs are fixed for
    a whole campaign. ``disturbance`` adds adversarial signals over the whole horizon
    (``steps`` of the base ``dt``) to the coordinates, after the parameters.
    """

    base: Params = field(default_factory=Params)
    search_params: tuple[ParamRange, ...] = ()
    steps: int = 1000
    world: World = IDEAL
    disturbance: Disturbance | None = None

    name = "space"

    @property
    @abstractmethod
    def state_labels(self) -> tuple[str, ...]: ...

    @property
    def labels(self) -> tuple[str, ...]:
        return self.state_labels + tuple(p.name for p in self.search_params) + self.signal_labels

    @property
    def closest(self) -> tuple[int, ...]:
        """The coordinates that are initial surface gaps, at their smallest at 0 (none here).

        ``(0, ..., 0)`` on them is the space's *closest start*, where a pair has the least room
        to turn away; the ``auto`` falsifier's first batch starts half its points there
        (:func:`~fovca_verify.search.portfolio.first_batch`).
        """
        return ()

    @property
    def signal_labels(self) -> tuple[str, ...]:
        """The coordinates of the disturbance's control points (empty without one)."""
        if self.disturbance is None or not self.disturbance.active:
            return ()
        return self.disturbance.labels(self.n_aircraft)

    @property
    def n_aircraft(self) -> int:
        """The aircraft per encounter (of the centre of the state cube)."""
        centre = np.full((1, len(self.state_labels)), 0.5)
        return int(self._states(centre, [self.base])[0].shape[1])

    @property
    def dim(self) -> int:
        return len(self.labels)

    def params_for(self, x: Array) -> list[Params]:
        start = len(self.state_labels)
        tail = x[:, start : start + len(self.search_params)]
        if not self.search_params:
            return [self.base] * len(x)
        return [
            self.base.replace(
                **{p.name: p.value(float(u)) for p, u in zip(self.search_params, row, strict=True)}
            )
            for row in tail
        ]

    def decode(self, x: Array) -> Encounters:
        x = np.clip(np.atleast_2d(np.asarray(x, dtype=np.float64)), 0.0, 1.0)
        if x.shape[1] != self.dim:
            raise InputError(
                f"space {self.name}: points have {x.shape[1]} coordinates, need {self.dim}"
            )
        params = self.params_for(x)
        q0, theta0, dest = self._states(x[:, : len(self.state_labels)], params)
        labels = self.signal_labels
        if not labels or self.disturbance is None:
            return Encounters(q0, theta0, dest, params, self.steps, self.name, self.world)
        signals = self.disturbance.decode(x[:, self.dim - len(labels) :], q0.shape[1])
        world = self.world.replace(
            signal_horizon=self.steps * self.base.dt,
            signal_interpolation=self.disturbance.interpolation,
        )
        return Encounters(q0, theta0, dest, params, self.steps, self.name, world, *signals)

    @abstractmethod
    def _states(self, x: Array, params: list[Params]) -> tuple[Array, Array, Array]: ...

    def describe(self) -> dict[str, object]:
        out: dict[str, object] = {
            "space": self.name,
            "steps": self.steps,
            "labels": list(self.labels),
            "search_params": [[p.name, p.low, p.high] for p in self.search_params],
        }
        if not self.world.is_ideal:  # old descriptions unchanged
            out["world"] = self.world.to_dict()
        if self.disturbance is not None and self.disturbance.active:
            out["disturbance"] = self.disturbance.describe()
        return out


@dataclass(frozen=True)
class PairSpace(SearchSpace):
    """Two aircraft, j anywhere on the sphere of surface gap ``[min_gap, max_gap]`` around i."""

    min_gap: float = 2.0
    max_gap: float = 20.0
    destination_distance: float = 200.0
    max_slope: float = 0.5

    name = "pair"
    closest = (0,)  # the gap

    def __post_init__(self) -> None:
        if not 0.0 < self.min_gap <= self.max_gap < math.inf:
            raise ParamError(Ref("min_gap"), f" {self.min_gap!r} / ", Ref("max_gap"),
                             f" {self.max_gap!r}: need 0 < min <= max, finite")  # fmt: skip

    @property
    def state_labels(self) -> tuple[str, ...]:
        return (
            "gap",
            "azimuth_j",
            "sin_elevation_j",
            "heading_i",
            "heading_j",
            "dest_azimuth_i",
            "dest_azimuth_j",
            "slope_i",
            "slope_j",
        )

    def _states(self, x: Array, params: list[Params]) -> tuple[Array, Array, Array]:
        r = np.array([p.r for p in params])
        distance = 2.0 * r + self.min_gap + x[:, 0] * (self.max_gap - self.min_gap)
        azimuth, sin_el = TWO_PI * x[:, 1], 2.0 * x[:, 2] - 1.0
        cos_el = np.sqrt(1.0 - sin_el**2)
        qj = distance[:, None] * np.stack(
            [cos_el * np.cos(azimuth), cos_el * np.sin(azimuth), sin_el], axis=-1
        )
        q0 = np.stack([np.zeros_like(qj), qj], axis=1)
        theta0 = TWO_PI * x[:, 3:5] - math.pi
        dest_az = TWO_PI * x[:, 5:7]
        slope = self.max_slope * (2.0 * x[:, 7:9] - 1.0)
        offset = self.destination_distance * np.stack(
            [np.cos(dest_az), np.sin(dest_az), slope], axis=-1
        )
        return q0, theta0, q0 + offset


@dataclass(frozen=True)
class Fig5Space(SearchSpace):
    """The paper's randomised Fig. 5 two-track encounters (offset, track angle, height)."""

    steps: int = 3600

    name = "fig5"

    @property
    def state_labels(self) -> tuple[str, ...]:
        return ("e", "psi", "h")

    def _states(self, x: Array, params: list[Params]) -> tuple[Array, Array, Array]:
        scenarios = [
            fig5_encounter(12.0 * (a - 0.5), 1.6 * math.pi * (b - 0.5), 8.0 * p.r * (c - 0.5), p)
            for (a, b, c), p in zip(x, params, strict=True)
        ]
        return (
            np.array([s.q0 for s in scenarios]),
            np.array([s.theta0 for s in scenarios]),
            np.array([s.dest for s in scenarios]),
        )


@dataclass(frozen=True)
class SwarmSpace(SearchSpace):
    """``fleet`` aircraft anywhere in a box, any heading, each (or all) bound for a point in it."""

    fleet: int = 4
    box: float = 40.0
    height: float = 8.0
    shared_destination: bool = False
    min_gap: float = 1.0

    name = "swarm"

    def __post_init__(self) -> None:
        if not 2 <= self.fleet <= MAX_FLEET:
            raise ParamError(Ref("fleet"), f" {self.fleet}: must be between 2 and {MAX_FLEET}")

    @property
    def state_labels(self) -> tuple[str, ...]:
        per = [f"{c}_{k}" for k in range(self.fleet) for c in ("x", "y", "z", "heading")]
        dest = (
            ["dest_x", "dest_y", "dest_z"]
            if self.shared_destination
            else [f"dest_{c}_{k}" for k in range(self.fleet) for c in ("x", "y", "z")]
        )
        return tuple(per + dest)

    def _states(self, x: Array, params: list[Params]) -> tuple[Array, Array, Array]:
        n = self.fleet
        half = np.array([self.box / 2, self.box / 2, self.height / 2])
        per = x[:, : 4 * n].reshape(len(x), n, 4)
        q0 = (2.0 * per[:, :, :3] - 1.0) * half
        for b, p in enumerate(params):  # deterministic repair: stack overlapping aircraft up
            step = 2.0 * p.r + self.min_gap
            for k in range(1, n):
                while np.min(np.linalg.norm(q0[b, :k] - q0[b, k], axis=1)) < step:
                    q0[b, k, 2] += step
        theta0 = TWO_PI * per[:, :, 3] - math.pi
        rest = x[:, 4 * n :]
        if self.shared_destination:
            dest = np.repeat(((2.0 * rest - 1.0) * half)[:, None, :], n, axis=1)
        else:
            dest = (2.0 * rest.reshape(len(x), n, 3) - 1.0) * half
        return q0, theta0, dest


@dataclass(frozen=True)
class SqueezeSpace(SearchSpace):
    """Three aircraft built to break Prop. 2's two-aircraft argument (eqs. 21-24).

    Aircraft 0 starts between two intruders: intruder 1 at surface gap ``gap_1`` in a direction
    ``n`` anywhere on the sphere, intruder 2 at ``gap_2`` on the far side, along ``-n`` turned
    by at most ``spread`` radians in azimuth and in elevation. Each intruder is bound for the
    point ``destination_distance`` beyond aircraft 0's start on its line (both converge on 0),
    aircraft 0 for a point in any direction. With ``n`` horizontal the intruders squeeze 0
    between avoidance terms that cancel; with ``n`` vertical they sit above and below it, where
    the closer one sets the sign of 0's vertical command: eq. (24) (``l_i (z_i - z_j) >= 0``)
    holds for two aircraft only.
    """

    min_gap: float = 0.5
    max_gap: float = 10.0
    spread: float = 0.5
    destination_distance: float = 200.0
    max_slope: float = 0.5

    name = "squeeze"
    closest = (0, 1)  # gap_1 and gap_2

    def __post_init__(self) -> None:
        if not 0.0 < self.min_gap <= self.max_gap < math.inf:
            raise ParamError(Ref("min_gap"), f" {self.min_gap!r} / ", Ref("max_gap"),
                             f" {self.max_gap!r}: need 0 < min <= max, finite")  # fmt: skip
        if not 0.0 <= self.spread <= math.pi:
            raise ParamError(Ref("spread"), f" {self.spread!r}: must be in [0, pi]")

    @property
    def state_labels(self) -> tuple[str, ...]:
        return ("gap_1", "gap_2", "azimuth_1", "sin_elevation_1", "spread_azimuth",
                "spread_elevation", "heading_0", "heading_1", "heading_2", "dest_azimuth_0",
                "slope_0")  # fmt: skip

    def _states(self, x: Array, params: list[Params]) -> tuple[Array, Array, Array]:
        r = np.array([p.r for p in params])
        gaps = self.min_gap + x[:, 0:2] * (self.max_gap - self.min_gap)
        distance = 2.0 * r[:, None] + gaps
        azimuth_1 = TWO_PI * x[:, 2]
        elevation_1 = np.arcsin(2.0 * x[:, 3] - 1.0)
        azimuth_2 = azimuth_1 + math.pi + self.spread * (2.0 * x[:, 4] - 1.0)
        elevation_2 = np.clip(-elevation_1 + self.spread * (2.0 * x[:, 5] - 1.0),
                              -HALF_PI, HALF_PI)  # fmt: skip
        unit = np.stack([_direction(azimuth_1, elevation_1), _direction(azimuth_2, elevation_2)],
                        axis=1)  # fmt: skip
        intruders = distance[:, :, None] * unit
        q0 = np.concatenate([np.zeros((len(x), 1, 3)), intruders], axis=1)
        theta0 = TWO_PI * x[:, 6:9] - math.pi
        dest_az, slope = TWO_PI * x[:, 9], self.max_slope * (2.0 * x[:, 10] - 1.0)
        dest_0 = self.destination_distance * np.stack(
            [np.cos(dest_az), np.sin(dest_az), slope], axis=-1
        )
        dest = np.concatenate([dest_0[:, None, :], -self.destination_distance * unit], axis=1)
        return q0, theta0, dest


def _direction(azimuth: Array, elevation: Array) -> Array:
    """Unit vectors of ``azimuth`` and ``elevation`` (radians), shape ``(B, 3)``."""
    cos_el = np.cos(elevation)
    return np.stack([cos_el * np.cos(azimuth), cos_el * np.sin(azimuth), np.sin(elevation)],
                    axis=-1)  # fmt: skip


def mutant_space(m: Mutant, base: Params = Params(), **options: object) -> PairSpace:
    """The ``pair`` space mutant ``m`` is hunted in: its parameters on ``base``, its
    ``space_options`` under ``options``."""
    return PairSpace(base=m.params(base), **{**m.space_options, **options})


SPACES: dict[str, type[SearchSpace]] = {
    "pair": PairSpace,
    "fig5": Fig5Space,
    "swarm": SwarmSpace,
    "squeeze": SqueezeSpace,
}


def make_space(name: str, **options: object) -> SearchSpace:
    """A space by name with its options; ``None`` means the space's default.

    An option that the space does not have (``--fleet`` for ``pair``, say) is an error, not
    silently ignored.
    """
    if name not in SPACES:
        raise ParamError(Ref("space"), f" {name!r}: unknown; choose from {', '.join(SPACES)}")
    cls = SPACES[name]
    known = set(cls.__dataclass_fields__)
    given = {k: v for k, v in options.items() if v is not None}
    for key in given:
        if key not in known:
            raise ParamError(Ref(key), f" {given[key]!r}: the {name!r} space has no such option")
    return cls(**given)  # type: ignore[arg-type]
