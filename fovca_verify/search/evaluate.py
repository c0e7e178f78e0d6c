"""The margin of one property for points of a search space, counted in simulations."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import interrupts as signals
from ..engines.lean import lean_margins, lockstep_margins
from ..engines.properties import (
    PROPERTIES,
    Margin,
    batch_margins,
    is_violated,
    trace_margins,
)
from ..engines.reference import batch_run, runs_batched, simulate
from ..errors import InputError
from ..model.geometry import Array
from ..model.law import Controller
from ..model.scenarios import Scenario
from ..requirements.property import RequirementProperty
from .spaces import SearchSpace

__all__ = [
    "BIG",
    "Evaluation",
    "Evaluator",
    "finite",
    "ranked",
    "scenario_margins",
]

BIG = 1e9
"""Stands for ``inf`` (the property never applied) where an optimiser needs a finite value;
``-BIG`` stands for NaN (a non-finite run, a numerical fault: as bad as a run gets)."""


def ranked(margins: Array) -> Array:
    """Margins for ordering and optimising: ``inf`` -> :data:`BIG`, NaN -> ``-BIG``."""
    margins = np.asarray(margins, dtype=np.float64)
    return np.where(np.isnan(margins), -BIG, np.minimum(margins, BIG))


@dataclass(frozen=True)
class Evaluation:
    """Everything about one point: its scenario and the margin of every property."""

    x: Array
    scenario: Scenario
    margins: dict[str, Margin]


class Evaluator:
    """``evaluator(x) -> margins`` of ``property`` for a batch of unit-cube points.

    Built-in and ``@compiled`` laws run on the kernel and ``@batched`` controllers on the
    batched engine, in one batch (:func:`~fovca_verify.engines.reference.batch_run`); any other
    controller runs on the lean engine, the batch's encounters in lockstep
    (:func:`~fovca_verify.engines.lean.lockstep_margins`: one controller call per encounter and
    step,
    one compiled call per step). In a non-ideal world (the space's
    :attr:`~.spaces.SearchSpace.world`) a controller off the kernel runs point by point on the
    reference engine (:func:`scenario_margins`). ``simulations`` counts every run. A run that
    went non-finite has margin NaN, which
    :meth:`violated` counts as a finding.
    """

    def __init__(
        self, space: SearchSpace, controller: Controller,
        property_name: str | RequirementProperty,
    ) -> None:  # fmt: skip
        self.requirement = property_name if isinstance(property_name, RequirementProperty) else None
        if self.requirement is None and property_name not in PROPERTIES:
            raise InputError(f"property {property_name!r}: choose from {', '.join(PROPERTIES)}")
        self.space = space
        self.controller = controller
        self.property = property_name
        """A built-in property's name, or a user's requirement (travels as itself to tasks)."""
        self.tolerance = (
            self.requirement.tolerance
            if self.requirement
            else PROPERTIES[str(property_name)].tolerance
        )
        self.simulations = 0

    @property
    def dim(self) -> int:
        return self.space.dim

    def __call__(self, x: Array) -> Array:
        signals.check()  # shrinking and serial searches end here on SIGTERM
        x = np.atleast_2d(x)
        self.simulations += len(x)
        encounters = self.space.decode(x)
        if self.requirement is not None:  # recorded on the kernel, or traced run by run
            return self.requirement.batch_margins(encounters, self.controller)
        name = str(self.property)
        if runs_batched(self.controller, encounters.world):
            result = batch_run(
                encounters.q0, encounters.theta0, encounters.dest, encounters.steps,
                encounters.params, self.controller, monitor=name != "separation",
                world=encounters.world, signals=encounters.signals,
            )  # fmt: skip
            return np.asarray(result.margin(name), dtype=np.float64)
        scenarios = [encounters.scenario(b) for b in range(len(encounters))]
        if not all(s.world.is_ideal for s in scenarios):  # knobs or signals
            return np.array([scenario_margins(s, self.controller)[name].value for s in scenarios])
        runs = lockstep_margins(scenarios, self.controller, name != "separation")
        return np.array([run.margins[name].value for run in runs])

    def objective(self, x: Array) -> Array:
        """The margins, :func:`ranked` (for optimisers)."""
        return ranked(self(x))

    def violated(self, margin: float) -> bool:
        """Below ``-tolerance``, or NaN (a numerical fault)."""
        return is_violated(margin, self.tolerance)

    def violated_mask(self, margins: Array) -> np.ndarray:
        """:meth:`violated` for an array of margins."""
        return np.asarray(~(np.asarray(margins) >= -self.tolerance))

    def evaluate(self, x: Array) -> Evaluation:
        """One point in full: its scenario and all property margins (not counted)."""
        scenario = self.space.decode(np.atleast_2d(x)).scenario(0)
        if self.requirement is not None:
            margin = self.requirement.scenario_margin(scenario, self.controller)
            return Evaluation(
                np.asarray(x, dtype=np.float64), scenario, {margin.property_name: margin}
            )
        return Evaluation(np.asarray(x, dtype=np.float64), scenario,
                          scenario_margins(scenario, self.controller))  # fmt: skip


def scenario_margins(scenario: Scenario, controller: Controller) -> dict[str, Margin]:
    """All property margins of one scenario, on the engine that the controller runs on.

    The kernel for built-in and compiled laws (in any world); else the lean engine in the
    ideal world, and the reference engine (:func:`~fovca_verify.engines.reference.simulate`) in a
    world the lean engine does not model.
    """
    signals.check()  # triage ends here on SIGTERM
    if runs_batched(controller, scenario.world):
        result = batch_run(
            scenario.q0[None], scenario.theta0[None], scenario.dest[None], scenario.steps,
            scenario.params, controller, world=scenario.world,
        )  # fmt: skip
        return batch_margins(result, 0)
    if not scenario.world.is_ideal:
        return trace_margins(simulate(scenario, controller))
    return lean_margins(scenario, controller).margins


def finite(value: float) -> float | None:
    """``value``, or None for the ``inf`` of a property that never applied or the NaN of a
    non-finite run (for JSON)."""
    return value if math.isfinite(value) else None
