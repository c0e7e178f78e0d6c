"""The axes of an envelope map and their text ``NAME=LO:HI``; the envelope's one error class.

``NAME`` is a :class:`~fovca_verify.model.params.Params` field (``dt``, ``K_avoid``, ``alpha_s``,
``rho``, ``v_plus``, ``k_yaw``, ...; ``deg`` suffix allowed), a space knob: ``min-gap``
(smallest initial surface gap, pair and swarm spaces) or ``fleet`` (number of aircraft, swarm
space; integer-valued), a world knob of :class:`~fovca_verify.model.world.World` (``latency``,
``bearing_noise``, ``range_noise``, ``detection_range``, ``p_miss``, ``u_max``,
``actuator_lag``), or the bound of an adversarial signal of
:class:`~fovca_verify.model.disturbance.Disturbance` (``wind``, ``bearing``) that the falsifier
shapes in each cell. ``latency`` takes whole steps of ``dt`` only, so its values are rounded
to them (the map shows the latencies it ran). Errors name the argument as the library knows
it (``x``, ``y``, ``space``, ...); an interface renders them in its own spelling (the CLI:
by its flags).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError, Ref
from ...model.disturbance import SIGNALS, Disturbance, DisturbanceError
from ...model.params import ParamError, Params, field_names, parse_assignment
from ...model.world import IDEAL, WorldError

__all__ = [
    "KNOBS",
    "WORLD_KNOBS",
    "Axis",
    "EnvelopeError",
    "Ref",
    "known_names",
    "parse_axis",
]

KNOBS = {"min-gap": "min_gap", "min_gap": "min_gap", "fleet": "fleet"}
"""Space knobs an axis can name (both spellings of the gap), mapped to the space option."""
WORLD_KNOBS = ("latency", "bearing_noise", "range_noise", "detection_range", "p_miss", "u_max",
               "actuator_lag")  # fmt: skip
"""The scalar world knobs an axis can name (the world of every encounter in the cell)."""
_LABELS = {
    "min_gap": "min-gap (initial surface gap)",
    "fleet": "fleet size",
    "latency": "latency (s)",
    "bearing_noise": "bearing noise, std (rad)",
    "range_noise": "range noise, relative std",
    "detection_range": "detection range (surface gap)",
    "p_miss": "probability of a missed detection per step",
    "u_max": "turn-rate saturation u_max (rad/s)",
    "actuator_lag": "actuator lag (s)",
    "wind": "adversarial wind bound per aircraft and component (L/s)",
    "bearing": "adversarial bearing error bound (rad)",
    "miss": "adversarial missed-detection bound B (blind where x > 1 - B)",
}


def known_names() -> str:
    """Every name an axis takes, for the error of an unknown one."""
    return ", ".join([*field_names(), "min-gap", "fleet", *WORLD_KNOBS, *SIGNALS])


class EnvelopeError(InputError):
    """A bad axis or argument: one line naming the argument, the value and the rule.

    ``argument`` is the offending argument's name in this module (``x``, ``y``, ``space``,
    ``property_name``, ...); the rest of the line is ``parts``, text and :class:`Ref` mentions
    of other arguments (see :class:`~fovca_verify.errors.FovcaError`).
    """

    def __init__(self, argument: str, *parts: str | Ref) -> None:
        self.argument = argument
        super().__init__(Ref(argument), *((" ", *parts) if parts else ()))

    def __reduce__(self) -> tuple[type[EnvelopeError], tuple[str | Ref, ...]]:
        return (type(self), (self.argument, *self.parts[2:]))  # picklable with its parts


@dataclass(frozen=True)
class Axis:
    """One axis of an envelope: a parameter or a space knob over ``[low, high]``."""

    name: str
    """Canonical name: a Params field, ``min_gap``, ``fleet``, a world knob or a signal."""
    low: float
    high: float
    text: str = ""
    """The text it was parsed from (for messages and labels)."""
    argument: str = "x"
    """The argument it came from (for messages): ``x`` or ``y``."""
    step: float = 0.0
    """Values are whole multiples of it (``latency``: the time step), 0 for none."""

    @property
    def is_param(self) -> bool:
        return self.name in field_names()

    @property
    def is_world(self) -> bool:
        return self.name in WORLD_KNOBS

    @property
    def is_signal(self) -> bool:
        return self.name in SIGNALS

    @property
    def is_integer(self) -> bool:
        return self.name == "fleet"

    @property
    def label(self) -> str:
        return _LABELS.get(self.name, self.name)

    def values(self, n: int) -> np.ndarray:
        """``n`` evenly spaced values (integer axes and axes with a ``step``: the distinct
        rounded ones)."""
        if self.is_integer:
            return np.unique(np.round(np.linspace(self.low, self.high, n))).astype(float)
        if self.step > 0.0:
            steps = np.unique(np.round(np.linspace(self.low, self.high, n) / self.step))
            return steps * self.step
        return np.linspace(self.low, self.high, n)


def parse_axis(text: str, argument: str = "x", base: Params = Params()) -> Axis:
    """Parse ``NAME=LO:HI`` into a validated :class:`Axis`.

    Parameters take ``deg`` suffixes and must be valid (physical rules of :class:`Params`) at
    both ends; ``min-gap`` must be ``> 0``; ``fleet`` must be whole numbers ``>= 2``; world
    knobs and signal bounds take ``deg`` suffixes and must be valid knobs (rules of
    :class:`~fovca_verify.model.world.World`, :class:`~fovca_verify.model.disturbance.Disturbance`)
    at
    both ends and finite; ``latency`` must reach at least one step ``dt`` of ``base``.

    Parameters
    ----------
    text : str
        ``NAME=LO:HI``.
    argument : str
        The name of the axis (``x`` or ``y``): an :class:`EnvelopeError` names it.
    base : Params
        The parameters the axis varies (each end is checked against their rules).
    """
    name, sep, bounds = text.partition("=")
    name = name.strip()
    low_text, colon, high_text = bounds.partition(":")
    if not sep or not colon or not name:
        raise EnvelopeError(argument, f"{text!r}: expected NAME=LO:HI, e.g. dt=0.02:0.5")
    if name in KNOBS:
        canonical = KNOBS[name]
        try:
            low, high = float(low_text), float(high_text)
        except ValueError:
            raise EnvelopeError(argument, f"{text!r}: LO and HI must be numbers") from None
        if not (math.isfinite(low) and math.isfinite(high)):
            raise EnvelopeError(argument, f"{text!r}: LO and HI must be finite")
        if canonical == "min_gap" and low <= 0:
            raise EnvelopeError(argument, f"{text!r}: min-gap must be > 0")
        if canonical == "fleet" and (low < 2 or low != int(low) or high != int(high)):
            raise EnvelopeError(argument, f"{text!r}: fleet must be whole numbers >= 2")
    elif name in field_names():
        canonical = name
        try:
            _, low = parse_assignment(f"{name}={low_text}")
            _, high = parse_assignment(f"{name}={high_text}")
        except ParamError:
            raise EnvelopeError(
                argument, f"{text!r}: LO and HI must be numbers (optionally with deg)"
            ) from None
        for value in (low, high):  # every physical rule is an interval: both ends suffice
            try:
                base.replace(**{name: value})
            except ParamError as exc:
                raise EnvelopeError(argument, f"{text!r}: {exc}") from None
    elif name in WORLD_KNOBS or name in SIGNALS:
        canonical = name
        low, high = (_knob_value(text, name, part, argument) for part in (low_text, high_text))
    else:
        raise EnvelopeError(argument, f"{text!r}: unknown name {name!r}; known are {known_names()}")
    if not low < high:
        raise EnvelopeError(argument, f"{text!r}: needs LO < HI")
    step = base.dt if canonical == "latency" else 0.0
    if step and high < step:
        raise EnvelopeError(
            argument, f"{text!r}: latency runs in whole steps dt={base.dt:g}; needs HI >= dt"
        )
    return Axis(canonical, low, high, text, argument, step)


def _knob_value(text: str, name: str, part: str, argument: str) -> float:
    """One end of a world-knob or signal axis (``deg`` allowed), checked against the knob's
    own rule."""
    part = part.strip()
    scale = math.pi / 180.0 if part.endswith("deg") else 1.0
    try:
        value = float(part.removesuffix("deg")) * scale
    except ValueError:
        raise EnvelopeError(
            argument, f"{text!r}: LO and HI must be numbers (optionally with deg)"
        ) from None
    if not math.isfinite(value):
        raise EnvelopeError(argument, f"{text!r}: LO and HI must be finite")
    try:
        if name in WORLD_KNOBS:
            IDEAL.replace(**{name: value})
        else:
            Disturbance(wind=value if name == "wind" else 0.0,
                        bearing=value if name == "bearing" else 0.0,
                        miss=value if name == "miss" else 0.0)  # fmt: skip
    except (WorldError, DisturbanceError) as exc:
        raise EnvelopeError(argument, f"{text!r}: {exc}") from None
    return value
