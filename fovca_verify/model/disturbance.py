"""Adversarial disturbance signals: bounded time-varying wind, bearing error and missed
detections, searched.

A signal is ``K`` control points spread evenly over a horizon ``[0, H]``, interpolated
piecewise-constant (point ``k`` holds over ``[k H/K, (k+1) H/K)``) or piecewise-linear (point
``k`` at time ``k H/(K-1)``), and held at its last value after ``H`` — the signal
parameterisation of the falsification tools (S-TaLiRo, Breach). The world
(:mod:`fovca_verify.model.world`) carries the points of one encounter; a :class:`Disturbance` adds
them to a search space's coordinates, so a falsifier chooses the worst disturbance along with
the worst initial state (``fovca fuzz --disturbance wind=0.1 --control-points 10``).

The missed-detection pattern ``miss`` is piecewise-constant whatever the interpolation (a
detection is missed or not): per observer and control point a value 0 (sees) or 1 (blind: it
misses every other aircraft over that interval, as with ``p_miss = 1``). The bound ``B`` in
``[0, 1]`` of ``--disturbance miss=B`` maps a unit coordinate ``x`` to 1 when ``x > 1 - B``,
so ``B = 0`` never blinds and ``B = 1`` lets the falsifier blind any interval or none (the
strict ``>`` keeps the all-zero pattern, the ideal world, reachable at ``B = 1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import InputError, Ref
from .geometry import Array

__all__ = [
    "INTERPOLATIONS",
    "SIGNALS",
    "Disturbance",
    "DisturbanceError",
    "DisturbancePoints",
    "parse_disturbance",
    "signal_at",
]

INTERPOLATIONS = ("linear", "constant")
SIGNALS = ("wind", "bearing", "miss")
"""``wind``: a horizontal wind ``(wx, wy)`` per aircraft, each component within ``+-bound``
(units of ``L/s``); ``bearing``: an azimuth error per observer within ``+-bound`` (rad);
``miss``: a blind (1) or seeing (0) pattern per observer, blind where ``x > 1 - bound``."""

DisturbancePoints = tuple[Array | None, ...]
"""Per-run control points of the signals in :data:`SIGNALS` order (wind, bearing, miss), each
None for the world's own; a shorter tuple leaves the rest to the world."""


class DisturbanceError(InputError):
    """A disturbance option is out of its domain (field, value and rule named)."""


@njit(cache=True)
def signal_at(points: Array, t: float, horizon: float, linear: bool, out: Array) -> None:
    """The signal of control points ``points`` (K, M) at time ``t`` into ``out`` (M,).

    One compiled function for the kernel and the reference, so both read the same value.
    """
    k = points.shape[0]
    if k == 1:
        out[:] = points[0]
        return
    if linear:
        s = min(max(t / horizon, 0.0), 1.0) * (k - 1)
        low = min(math.floor(s), k - 2)
        frac = s - low
        for m in range(points.shape[1]):
            out[m] = points[low, m] + frac * (points[low + 1, m] - points[low, m])
        return
    index = min(max(math.floor(t / horizon * k), 0), k - 1)
    out[:] = points[index]


@dataclass(frozen=True)
class Disturbance:
    """The signals a search space adds to its coordinates, with their bounds.

    ``wind`` (units of ``L/s``), ``bearing`` (rad) and ``miss`` (in ``[0, 1]``) are bounds, 0
    for no such signal; ``control_points`` per signal; ``interpolation`` ``linear`` or ``constant``.
    """

    wind: float = 0.0
    bearing: float = 0.0
    miss: float = 0.0
    control_points: int = 10
    interpolation: str = "linear"

    def __post_init__(self) -> None:
        for name in SIGNALS:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise DisturbanceError(
                    Ref("disturbance"), f" {name}={value!r}: must be a finite bound >= 0"
                )
        if self.miss > 1.0:
            raise DisturbanceError(Ref("disturbance"), f" miss={self.miss!r}: must be in [0, 1]")
        k = self.control_points
        if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= 1000:
            raise DisturbanceError(
                Ref("control_points"), f" {k!r}: must be a whole number in [1, 1000]"
            )
        if self.interpolation not in INTERPOLATIONS:
            raise DisturbanceError(
                Ref("interpolation"), f" {self.interpolation!r}: must be one of {INTERPOLATIONS}"
            )

    @property
    def active(self) -> bool:
        return self.wind > 0.0 or self.bearing > 0.0 or self.miss > 0.0

    def labels(self, n_aircraft: int) -> tuple[str, ...]:
        """The coordinates' names: per control point, wind ``(wx, wy)`` per aircraft, then
        bearing per observer, then miss per observer."""
        out: list[str] = []
        if self.wind > 0.0:
            out += [f"wind{c}[{k}][{a}]" for k in range(self.control_points)
                    for a in range(n_aircraft) for c in "xy"]  # fmt: skip
        if self.bearing > 0.0:
            out += [f"bearing[{k}][{a}]" for k in range(self.control_points)
                    for a in range(n_aircraft)]  # fmt: skip
        if self.miss > 0.0:
            out += [f"miss[{k}][{a}]" for k in range(self.control_points)
                    for a in range(n_aircraft)]  # fmt: skip
        return tuple(out)

    def decode(self, x: Array, n_aircraft: int) -> tuple[Array | None, Array | None, Array | None]:
        """Unit-cube coordinates ``x`` (B, len(labels)) -> wind points (B, K, N, 3), bearing
        points (B, K, N) and miss points (B, K, N) of 0/1, each None when its signal is off."""
        k, n, batch = self.control_points, n_aircraft, x.shape[0]
        wind = bearing = miss = None
        used = 0
        if self.wind > 0.0:
            flat = self.wind * (2.0 * x[:, : k * n * 2] - 1.0)
            wind = np.zeros((batch, k, n, 3))
            wind[..., :2] = flat.reshape(batch, k, n, 2)
            used = k * n * 2
        if self.bearing > 0.0:
            bearing = (self.bearing * (2.0 * x[:, used : used + k * n] - 1.0)).reshape(batch, k, n)
            used += k * n
        if self.miss > 0.0:
            blind = x[:, used : used + k * n] > 1.0 - self.miss
            miss = blind.astype(np.float64).reshape(batch, k, n)
        return wind, bearing, miss

    def describe(self) -> dict[str, object]:
        return {
            "wind": self.wind,
            "bearing": self.bearing,
            "miss": self.miss,
            "control_points": self.control_points,
            "interpolation": self.interpolation,
        }


def parse_disturbance(
    assignments: list[str], control_points: int = 10, interpolation: str = "linear"
) -> Disturbance | None:
    """``--disturbance wind=0.1 --disturbance bearing=2deg --disturbance miss=0.5`` into a
    :class:`Disturbance` (None when none is given)."""
    if not assignments:
        return None
    bounds: dict[str, float] = {}
    for text in assignments:
        name, sep, raw = text.partition("=")
        name, raw = name.strip(), raw.strip()
        if not sep or name not in SIGNALS:
            raise DisturbanceError(
                Ref("disturbance"), f" {text!r}: expected SIGNAL=BOUND with SIGNAL one of {SIGNALS}"
            )
        scale = math.pi / 180.0 if raw.endswith("deg") else 1.0
        try:
            bounds[name] = float(raw.removesuffix("deg")) * scale
        except ValueError:
            raise DisturbanceError(
                Ref("disturbance"), f" {text!r}: {raw!r} is not a number"
            ) from None
    return Disturbance(control_points=control_points, interpolation=interpolation, **bounds)
