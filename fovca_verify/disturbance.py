"""Adversarial disturbance signals: bounded time-varying wind and bearing error, searched.

A signal is ``K`` control points spread evenly over a horizon ``[0, H]``, interpolated
piecewise-constant (point ``k`` holds over ``[k H/K, (k+1) H/K)``) or piecewise-linear (point
``k`` at time ``k H/(K-1)``), and held at its last value after ``H`` — the signal
parameterisation of the falsification tools (S-TaLiRo, Breach). The world
(:mod:`fovca_verify.world`) carries the points of one encounter; a :class:`Disturbance` adds
them to a search space's coordinates, so a falsifier chooses the worst disturbance along with
the worst initial state (``fovca fuzz --disturbance wind=0.1 --control-points 10``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .errors import InputError, Ref
from .geometry import Array

INTERPOLATIONS = ("linear", "constant")
SIGNALS = ("wind", "bearing")
"""``wind``: a horizontal wind ``(wx, wy)`` per aircraft, each component within ``+-bound``
(units of ``L/s``); ``bearing``: an azimuth error per observer within ``+-bound`` (rad)."""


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

    ``wind`` (units of ``L/s``) and ``bearing`` (rad) are bounds, 0 for no such signal;
    ``control_points`` per signal; ``interpolation`` ``linear`` or ``constant``.
    """

    wind: float = 0.0
    bearing: float = 0.0
    control_points: int = 10
    interpolation: str = "linear"

    def __post_init__(self) -> None:
        for name in ("wind", "bearing"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise DisturbanceError(
                    Ref("disturbance"), f" {name}={value!r}: must be a finite bound >= 0"
                )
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
        return self.wind > 0.0 or self.bearing > 0.0

    def labels(self, n_aircraft: int) -> tuple[str, ...]:
        """The coordinates' names: per control point, wind ``(wx, wy)`` per aircraft, then
        bearing per observer."""
        out: list[str] = []
        if self.wind > 0.0:
            out += [f"wind{c}[{k}][{a}]" for k in range(self.control_points)
                    for a in range(n_aircraft) for c in "xy"]  # fmt: skip
        if self.bearing > 0.0:
            out += [f"bearing[{k}][{a}]" for k in range(self.control_points)
                    for a in range(n_aircraft)]  # fmt: skip
        return tuple(out)

    def decode(self, x: Array, n_aircraft: int) -> tuple[Array | None, Array | None]:
        """Unit-cube coordinates ``x`` (B, len(labels)) -> wind points (B, K, N, 3) and
        bearing points (B, K, N), each None when its signal is off."""
        k, n, batch = self.control_points, n_aircraft, x.shape[0]
        wind = bearing = None
        used = 0
        if self.wind > 0.0:
            flat = self.wind * (2.0 * x[:, : k * n * 2] - 1.0)
            wind = np.zeros((batch, k, n, 3))
            wind[..., :2] = flat.reshape(batch, k, n, 2)
            used = k * n * 2
        if self.bearing > 0.0:
            bearing = (self.bearing * (2.0 * x[:, used : used + k * n] - 1.0)).reshape(batch, k, n)
        return wind, bearing

    def describe(self) -> dict[str, object]:
        return {
            "wind": self.wind,
            "bearing": self.bearing,
            "control_points": self.control_points,
            "interpolation": self.interpolation,
        }


def parse_disturbance(
    assignments: list[str], control_points: int = 10, interpolation: str = "linear"
) -> Disturbance | None:
    """``--disturbance wind=0.1 --disturbance bearing=2deg`` into a :class:`Disturbance`
    (None when none is given)."""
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
