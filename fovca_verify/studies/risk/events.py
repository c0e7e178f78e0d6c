"""The events of ``fovca risk`` and the limit-state function that OpenTURNS samples.

An event is ``g(x) < T`` where ``g`` is a property margin of the encounter ``x``:
``separation<0`` (a collision: the minimum surface gap ``||q_i - q_j|| - 2r`` below zero),
``closest-gap<X`` (the same margin below ``X``; ``min-gap<X`` is its old spelling),
``blind-approach<0`` (Prop. 1's property); and a user's requirement violated
(:meth:`Event.violated`: its margin, the robustness of an STL spec or a Python requirement's
value over the whole run, below zero).
The estimators work in the encounter model's standard-normal space ``z`` (NAIS needs an
unbounded input, and the design point of FORM is defined there); ``g`` is evaluated on the
batched kernel through one vectorised call per sample (``func_sample``), never point by point.
A run that went non-finite counts as a failure (its margin NaN is ranked as ``-BIG``, as in
every search), so a numerical fault can never hide as a pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import InputError, Ref
from ...model.geometry import Array
from ...model.law import Controller
from ...requirements.property import RequirementProperty
from ...search.encounters import EncounterModel, openturns, to_unit
from ...search.evaluate import Evaluator, ranked

__all__ = [
    "DEPRECATED_EVENTS",
    "EVENT_PROPERTIES",
    "Event",
    "LimitState",
    "design_point",
]

EVENT_PROPERTIES = {"separation": "separation", "closest-gap": "separation",
                    "blind-approach": "blind-approach", "min-gap": "separation"}  # fmt: skip
"""Event names and the kernel property whose margin each one compares."""
DEPRECATED_EVENTS = {"min-gap": "closest-gap"}
"""Old event names and the new ones (``min-gap`` is also the pair space's initial gap)."""


@dataclass(frozen=True)
class Event:
    """``margin(property) < threshold`` per encounter; ``property`` a built-in property's
    name or a user's requirement (:meth:`violated`)."""

    name: str
    property: str | RequirementProperty
    threshold: float

    @classmethod
    def violated(cls, requirement: RequirementProperty) -> Event:
        """The event that ``requirement`` is violated: its margin below 0 (named ``spec`` or
        ``requirement``, as a counterexample file names the property)."""
        return cls(requirement.name, requirement, 0.0)

    def requirement(self) -> RequirementProperty | None:
        """The user's requirement of the event (None: a built-in property's)."""
        return self.property if isinstance(self.property, RequirementProperty) else None

    def words(self) -> str:
        """The event as a report's title names it: ``closest-gap<0.5``, ``spec violated``."""
        return str(self) if self.requirement() is None else f"{self.name} violated"

    @classmethod
    def parse(cls, text: str) -> Event:
        """``NAME<X`` with NAME one of :data:`EVENT_PROPERTIES` and X a finite number."""
        name, sep, value = text.replace(" ", "").partition("<")
        if not sep or name not in EVENT_PROPERTIES:
            raise InputError(
                Ref("event"),
                f" {text!r}: expected NAME<X with NAME one of "
                f"{', '.join(n for n in EVENT_PROPERTIES if n not in DEPRECATED_EVENTS)}, "
                "e.g. separation<0 or closest-gap<0.5",
            )
        try:
            threshold = float(value)
        except ValueError:
            threshold = math.nan
        if not math.isfinite(threshold):
            raise InputError(
                Ref("event"), f" {text!r}: the threshold {value!r} is not a finite number"
            )
        return cls(name, EVENT_PROPERTIES[name], threshold)

    def __str__(self) -> str:
        return f"{self.name}<{self.threshold:g}"


@dataclass(eq=False)
class LimitState:
    """``g(z)``: the event's margin of the encounter at standard-normal point ``z``.

    Records every point it evaluates (``z`` and ``g``), so the simulations spent are counted
    exactly and the design point can be picked from what was simulated.
    """

    model: EncounterModel
    controller: Controller
    event: Event
    evaluator: Evaluator = field(init=False)
    z: list[Array] = field(default_factory=list)
    g: list[Array] = field(default_factory=list)
    raised: BaseException | None = None
    """What the last call from OpenTURNS raised (a controller's fault, say): OpenTURNS 1.27
    wraps it in its own error, 1.28 raises it again; :meth:`reraise` restores it."""

    def __post_init__(self) -> None:
        self.evaluator = Evaluator(self.model.space, self.controller, self.event.property)

    @property
    def simulations(self) -> int:
        return self.evaluator.simulations

    def __call__(self, z: Array) -> Array:
        z = np.atleast_2d(np.asarray(z, dtype=np.float64))
        values = ranked(self.evaluator(to_unit(self.model, z)))
        self.z.append(z)
        self.g.append(values)
        return values

    def _from_openturns(self, sample: Any) -> Array:
        """``g`` of an OpenTURNS sample, recording what it raises (see :attr:`raised`)."""
        try:
            return self(np.asarray(sample))[:, None]
        except BaseException as exc:
            self.raised = exc
            raise

    def reraise(self) -> None:
        """Raise again what a call from OpenTURNS raised, if anything: a controller's fault
        inside the callback is the controller's, never OpenTURNS' (whatever it wrapped it in)."""
        if self.raised is not None:
            raise self.raised

    def points(self) -> tuple[Array, Array]:
        """Every ``z`` evaluated so far (B, D) and its ``g`` (B,)."""
        if not self.z:
            return np.zeros((0, self.model.space.dim)), np.zeros(0)
        return np.concatenate(self.z), np.concatenate(self.g)

    def ot_event(self) -> Any:
        """The OpenTURNS event ``g(Z) < threshold`` with ``Z ~ N(0, I)``."""
        ot = openturns()
        dim = self.model.space.dim
        function = ot.PythonFunction(dim, 1, func_sample=self._from_openturns)
        output = ot.CompositeRandomVector(function, ot.RandomVector(ot.Normal(dim)))
        return ot.ThresholdEvent(output, ot.Less(), self.event.threshold)


def design_point(z: Array, g: Array, threshold: float) -> int | None:
    """Index of the most probable failing point: the one of ``g < threshold`` nearest the
    origin of the standard space (FORM's design point, among the points simulated)."""
    failing = np.flatnonzero(g < threshold)
    if not len(failing):
        return None
    return int(failing[np.argmin(np.linalg.norm(z[failing], axis=1))])
