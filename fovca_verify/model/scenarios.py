"""Scenarios: initial states, destinations and parameters; JSON files; generators.

A scenario file is JSON with ``q0`` (N x 3), ``theta0`` (N), ``dest`` (N x 3), ``steps`` and
optional ``params`` (an object of :class:`~fovca_verify.model.params.Params` field names, angles in
radians), ``name`` and ``world`` (an object of :class:`~fovca_verify.model.world.World` knobs;
absent:
the paper's ideal world). Generators: the randomised two-track encounter of Fig. 5, canonical
pair encounters, rings and random swarms. Every random generator is a pure function of
``(seed, index)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..files import load_json_file, write_json
from .geometry import Array
from .params import ParamError, Params
from .world import IDEAL, World, WorldError

__all__ = [
    "EXAMPLES",
    "FIG5_HALF_LENGTH",
    "FIG5_STEPS",
    "Scenario",
    "ScenarioError",
    "above",
    "crossing",
    "example",
    "fig5_draw",
    "fig5_encounter",
    "fig5_scenario",
    "head_on",
    "overtaking",
    "ring",
    "rng_for",
    "swarm",
]


class ScenarioError(InputError):
    """A scenario is malformed; the message names the field, the value and the rule."""


def rng_for(seed: int, index: int) -> np.random.Generator:
    """The random generator of draw ``index`` under ``seed``: independent of order and workers."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(index)]))


def _as_array(name: str, value: Any, shape: tuple[int | None, ...]) -> Array:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ScenarioError(
            f"scenario field {name!r}: expected numbers, got {value!r:.80}"
        ) from None
    if arr.ndim != len(shape) or any(
        s is not None and s != d for s, d in zip(shape, arr.shape, strict=True)
    ):
        want = " x ".join("N" if s is None else str(s) for s in shape)
        raise ScenarioError(f"scenario field {name!r}: shape {arr.shape}, expected {want}")
    if not np.all(np.isfinite(arr)):
        raise ScenarioError(f"scenario field {name!r}: contains NaN or infinity")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True)
class Scenario:
    """N aircraft: positions ``q0`` (N,3), headings ``theta0`` (N,), destinations ``dest``."""

    q0: Array
    theta0: Array
    dest: Array
    steps: int
    params: Params = field(default_factory=Params)
    name: str = ""
    world: World = IDEAL
    """Disturbances and imperfections (:mod:`fovca_verify.model.world`); the ideal world by
    default."""

    def __post_init__(self) -> None:
        q0 = _as_array("q0", self.q0, (None, 3))
        n = q0.shape[0]
        if n < 1:
            raise ScenarioError("scenario field 'q0': needs at least one aircraft")
        object.__setattr__(self, "q0", q0)
        object.__setattr__(self, "theta0", _as_array("theta0", self.theta0, (n,)))
        object.__setattr__(self, "dest", _as_array("dest", self.dest, (n, 3)))
        steps = self.steps
        if isinstance(steps, bool) or not isinstance(steps, int | np.integer) or steps < 0:
            raise ScenarioError(f"scenario field 'steps': {steps!r} must be a whole number >= 0")
        object.__setattr__(self, "steps", int(steps))
        if not isinstance(self.params, Params):
            raise ScenarioError(f"scenario field 'params': {self.params!r} is not a Params")
        if not isinstance(self.world, World):
            raise ScenarioError(f"scenario field 'world': {self.world!r} is not a World")
        try:
            self.world.check(n, self.params.dt)
        except WorldError as exc:
            raise ScenarioError(f"scenario field 'world': {exc}") from None
        self._reject_overlap()

    def _reject_overlap(self) -> None:
        two_r = 2.0 * self.params.r
        for i in range(self.n_aircraft):
            for j in range(i + 1, self.n_aircraft):
                dist = float(np.linalg.norm(self.q0[j] - self.q0[i]))
                if dist <= two_r:
                    raise ScenarioError(
                        f"scenario: aircraft {i} and {j} overlap at t=0 (centre distance "
                        f"{dist:.6g} <= 2r = {two_r:.6g})"
                    )

    @property
    def n_aircraft(self) -> int:
        return int(self.q0.shape[0])

    def with_params(self, params: Params) -> Scenario:
        return Scenario(self.q0, self.theta0, self.dest, self.steps, params, self.name, self.world)

    def with_world(self, world: World) -> Scenario:
        return Scenario(self.q0, self.theta0, self.dest, self.steps, self.params, self.name, world)

    def to_dict(self) -> dict[str, Any]:
        """The scenario as JSON; ``world`` only when it is not ideal (old files unchanged)."""
        out = {
            "name": self.name,
            "q0": self.q0.tolist(),
            "theta0": self.theta0.tolist(),
            "dest": self.dest.tolist(),
            "steps": self.steps,
            "params": self.params.to_dict(),
        }
        if not self.world.is_ideal:
            out["world"] = self.world.to_dict()
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        if not isinstance(data, Mapping):
            raise ScenarioError(f"scenario: expected a JSON object, got {type(data).__name__}")
        missing = [k for k in ("q0", "theta0", "dest", "steps") if k not in data]
        if missing:
            raise ScenarioError(f"scenario: missing field {missing[0]!r}")
        raw_params = data.get("params", {})
        if not isinstance(raw_params, Mapping):
            raise ScenarioError(
                f"scenario field 'params': expected an object, got {raw_params!r:.80}"
            )
        try:
            params = Params.from_dict(raw_params)
        except ParamError as exc:
            raise ScenarioError(f"scenario field 'params': {exc}") from None
        try:
            world = World.from_dict(data.get("world", {}))
        except WorldError as exc:
            raise ScenarioError(f"scenario field 'world': {exc}") from None
        name = data.get("name", "")
        return cls(
            data["q0"], data["theta0"], data["dest"], data["steps"], params, str(name), world
        )

    def save(self, path: str | Path) -> None:
        """Write the scenario as JSON, atomically."""
        write_json(Path(path), self.to_dict())

    @classmethod
    def load(cls, path: str | Path) -> Scenario:
        """Read a scenario file; any problem is a one-line :class:`ScenarioError`."""
        return load_json_file(Path(path), "scenario file", ScenarioError, cls.from_dict)


# -- Fig. 5: randomised two-track encounters ---------------------------------------------------

FIG5_HALF_LENGTH = 45.0
FIG5_STEPS = 3600


def fig5_encounter(
    e: float,
    psi: float,
    h: float,
    params: Params = Params(),
    half_length: float = FIG5_HALF_LENGTH,
    steps: int = FIG5_STEPS,
) -> Scenario:
    """The two-track encounter of Fig. 5: track offset ``e``, track angle ``psi``, height ``h``.

    Our reading of a figure the text only sketches: aircraft 0 flies along the x axis through
    the origin; aircraft 1 flies the opposite way (``psi = 0`` is head-on) on a track turned by
    ``psi`` about the point ``(0, e, h)``. Both start ``half_length`` before their track's
    reference point, so undisturbed they would pass it at the same time, ``sqrt(e^2 + h^2)``
    apart. "The aircraft aim to stay at their initial height and to follow their track": each
    destination lies ``half_length`` beyond the reference point on its own track, at its own
    height. 3600 steps of 0.05 s (180 s at 0.5) cover the 90 units of track.

    Examples
    --------
    >>> s = fig5_encounter(e=2.0, psi=0.0, h=1.0)
    >>> s.q0.round(9).tolist(), s.theta0.round(4).tolist(), s.steps
    ([[-45.0, 0.0, 0.0], [45.0, 2.0, 1.0]], [0.0, 3.1416], 3600)
    """
    heading1 = math.pi + psi
    ref1 = np.array([0.0, e, h])
    dir1 = np.array([math.cos(heading1), math.sin(heading1), 0.0])
    q0 = np.array([[-half_length, 0.0, 0.0], ref1 - half_length * dir1])
    dest = np.array([[half_length, 0.0, 0.0], ref1 + half_length * dir1])
    theta0 = np.array([0.0, math.atan2(dir1[1], dir1[0])])
    name = f"fig5(e={e:.4g}, psi={psi:.4g}, h={h:.4g})"
    return Scenario(q0, theta0, dest, steps, params, name)


def fig5_draw(seed: int, index: int, params: Params = Params()) -> tuple[float, float, float]:
    r"""Draw ``(e, psi, h)`` as in Sec. VI: ``e ~ 12(U-0.5)``, ``psi ~ 1.6 pi (U-0.5)``,
    ``h ~ 8 r (U-0.5)``.

    .. math::

        e = 12 (U_1 - \tfrac12), \qquad \psi = 1.6\pi (U_2 - \tfrac12), \qquad
        h = 8r (U_3 - \tfrac12), \qquad U_k \sim \mathcal{U}(0, 1)

    The uniforms are the first three draws of :func:`rng_for` ``(seed, index)``.

    Examples
    --------
    >>> [round(float(x), 4) for x in fig5_draw(0, 0)]
    [1.6435, -1.1572, -3.6722]
    """
    u = rng_for(seed, index).random(3)
    return 12.0 * (u[0] - 0.5), 1.6 * math.pi * (u[1] - 0.5), 8.0 * params.r * (u[2] - 0.5)


def fig5_scenario(
    seed: int, index: int, params: Params = Params(), steps: int = FIG5_STEPS
) -> Scenario:
    """The ``index``-th randomised Fig. 5 encounter under ``seed``."""
    e, psi, h = fig5_draw(seed, index, params)
    return fig5_encounter(e, psi, h, params, steps=steps)


# -- canonical encounters -----------------------------------------------------------------------


def _pair(
    start: tuple[tuple[float, float, float], tuple[float, float, float]],
    headings: tuple[float, float],
    name: str,
    params: Params,
    length: float,
    steps: int,
) -> Scenario:
    """Two aircraft flying straight from ``start`` along ``headings`` for ``length`` to go."""
    q0 = np.array(start, dtype=float)
    dirs = np.array([[math.cos(t), math.sin(t), 0.0] for t in headings])
    return Scenario(q0, np.array(headings), q0 + length * dirs, steps, params, name)


def head_on(params: Params = Params(), distance: float = 60.0, steps: int = 2400) -> Scenario:
    """Two aircraft on one line, flying at each other; they meet halfway after ~60 s.

    Examples
    --------
    >>> s = head_on()
    >>> s.q0.tolist(), s.dest.round(9).tolist(), s.theta0.round(4).tolist()
    ([[-30.0, 0.0, 0.0], [30.0, 0.0, 0.0]], [[90.0, 0.0, 0.0], [-90.0, 0.0, 0.0]], [0.0, 3.1416])
    """
    d = distance / 2.0
    return _pair(((-d, 0, 0), (d, 0, 0)), (0.0, math.pi), "head-on", params, 2 * distance, steps)


def crossing(params: Params = Params(), distance: float = 30.0, steps: int = 2400) -> Scenario:
    """Tracks crossing at right angles; both reach the crossing point at the same time."""
    return _pair(
        ((-distance, 0, 0), (0, -distance, 0)), (0.0, math.pi / 2), "crossing", params,
        4 * distance, steps,
    )  # fmt: skip


def overtaking(params: Params = Params(), steps: int = 2400) -> Scenario:
    """Aircraft 0 catches up with aircraft 1, which flies 20 degrees across its track ahead."""
    angle = math.radians(-20.0)
    return _pair(((0, 0, 0), (10.0, 8.0, 0)), (0.0, angle), "overtaking", params, 200.0, steps)


def above(params: Params = Params(), distance: float = 60.0, offset: float = 1.0,
          steps: int = 2400) -> Scenario:  # fmt: skip
    """Head-on with aircraft 1 ``offset`` higher (less than 2r: a collision course)."""
    d = distance / 2.0
    return _pair(((-d, 0, 0), (d, 0, offset)), (0.0, math.pi), "above", params, 2 * distance, steps)


def ring(n: int, params: Params = Params(), radius: float = 30.0, steps: int = 2400) -> Scenario:
    """``n`` aircraft on a circle, each bound for the opposite point (all meet in the centre).

    Examples
    --------
    >>> s = ring(4)
    >>> s.n_aircraft, s.q0.round(6).tolist()[1], s.theta0.round(4).tolist()
    (4, [0.0, 30.0, 0.0], [-3.1416, -1.5708, -0.0, 1.5708])
    >>> ring(1)
    Traceback (most recent call last):
    ...
    fovca_verify.model.scenarios.ScenarioError: ring: n=1 must be >= 2
    """
    if n < 2:
        raise ScenarioError(f"ring: n={n} must be >= 2")
    angles = 2.0 * math.pi * np.arange(n) / n
    q0 = radius * np.stack([np.cos(angles), np.sin(angles), np.zeros(n)], axis=-1)
    dest = -2.0 * q0
    theta0 = np.array([math.atan2(-y, -x) for x, y, _ in q0])
    return Scenario(q0, theta0, dest, steps, params, f"ring{n}")


def swarm(
    n: int,
    seed: int,
    index: int,
    params: Params = Params(),
    box: float = 40.0,
    height: float = 8.0,
    steps: int = 2400,
    shared_destination: bool = False,
) -> Scenario:
    """``n`` aircraft drawn in a ``box x box x height`` volume, no two overlapping.

    Headings are uniform; each destination is the start mirrored through the centre (so all
    traffic crosses the middle), or all equal one drawn point with ``shared_destination``.
    Positions are redrawn (deterministically) until the collision spheres are 1 r apart.
    """
    if n < 2:
        raise ScenarioError(f"swarm: n={n} must be >= 2")
    rng = rng_for(seed, index)
    half = np.array([box / 2, box / 2, height / 2])
    q0 = np.empty((n, 3))
    placed = 0
    for _ in range(1000 * n):
        candidate = rng.uniform(-half, half)
        if placed == 0 or np.min(np.linalg.norm(q0[:placed] - candidate, axis=1)) > 3.0 * params.r:
            q0[placed] = candidate
            placed += 1
            if placed == n:
                break
    if placed < n:
        raise ScenarioError(f"swarm: cannot place {n} aircraft in a {box} x {box} x {height} box")
    theta0 = rng.uniform(-math.pi, math.pi, n)
    dest = np.tile(rng.uniform(-half, half), (n, 1)) if shared_destination else -q0
    return Scenario(q0, theta0, dest, steps, params, f"swarm{n}(seed={seed}, index={index})")


EXAMPLES: dict[str, Callable[[Params], Scenario]] = {
    "head-on": head_on,
    "crossing": crossing,
    "overtaking": overtaking,
    "above": above,
    "ring4": lambda p: ring(4, p),
    "ring8": lambda p: ring(8, p),
    "fig5": lambda p: fig5_encounter(1.0, 0.3, 0.5, p),
    "swarm10": lambda p: swarm(10, seed=0, index=0, params=p),
}
"""Built-in scenarios by name (``fovca simulate --example NAME``)."""


def example(name: str, params: Params = Params()) -> Scenario:
    """The built-in scenario ``name`` with ``params``.

    Examples
    --------
    >>> s = example("crossing", Params(dt=0.1))
    >>> s.name, s.n_aircraft, s.steps, s.params.dt
    ('crossing', 2, 2400, 0.1)
    """
    if name not in EXAMPLES:
        raise ScenarioError(f"example {name!r}: unknown; choose from {', '.join(EXAMPLES)}")
    return EXAMPLES[name](params)
