"""A user's requirement as a property of the search: an STL spec or a Python requirement.

:class:`RequirementProperty` gives what the search's evaluator asks of a property: the margin
of a batch of encounters (negative: violated; NaN for a run that went non-finite, a numerical
fault, as for the built-in properties) and the :class:`~fovca_verify.engines.properties.Margin`
of one scenario. A batch of a kernel law is recorded in one compiled call, in any world
(:func:`~.record.batch_signals`: only the signals it reads), and evaluated for the whole batch
at once (:func:`~.robustness.robustness`, or the Python requirement); any other controller
runs on the generic engine, scenario by scenario.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..engines.compiled import runs_on_kernel
from ..engines.properties import Margin
from ..engines.reference import Trace, simulate
from ..model.geometry import Array
from ..model.law import Controller
from ..model.loading import Consent
from ..model.params import Params
from ..model.scenarios import Scenario
from .python import PythonRequirement, requirement_from_record
from .record import batch_signals
from .robustness import robustness
from .signals import Signals, signal_names, signals_from_trace
from .stl import Spec, SpecError, parse_spec

__all__ = ["REQUIREMENT_KINDS", "RequirementProperty"]

REQUIREMENT_KINDS = ("spec", "requirement")
"""The property names of a user's requirement in files: an STL spec, a Python requirement."""

_CHUNK_BYTES = 64 * 1024 * 1024
"""The recorded signals of one chunk of a batch, at most (a chunk is recorded, then read)."""


@dataclass(frozen=True)
class RequirementProperty:
    """An STL ``spec`` or a ``python`` requirement (exactly one), as a searchable property."""

    spec: Spec | None = None
    python: PythonRequirement | None = None
    tolerance: float = 0.0

    def __post_init__(self) -> None:
        if (self.spec is None) == (self.python is None):
            raise ValueError("a RequirementProperty is a spec or a Python requirement")

    @property
    def name(self) -> str:
        """``spec`` for an STL spec, ``requirement`` for a Python one (a file's property)."""
        return "spec" if self.spec is not None else "requirement"

    @property
    def label(self) -> str:
        """The spec's text or the requirement's import path."""
        return self.spec.text if self.spec is not None else str(self.python and self.python.name)

    def record(self) -> dict[str, Any]:
        """What a counterexample file records: the spec's text and ``sha256``, or the import
        path of the Python requirement."""
        if self.spec is not None:
            return {"spec": self.spec.text, "sha256": self.spec.digest}
        assert self.python is not None
        return self.python.record()

    @classmethod
    def from_record(cls, record: Any, consent: Consent, source: str) -> RequirementProperty:
        """The requirement a file records (:meth:`record`): a spec re-parsed, its ``sha256``
        checked; a Python requirement imported only as ``consent`` allows."""
        if not isinstance(record, dict):
            raise SpecError(f"{source}: field 'requirement': {record!r:.60} is not an object")
        if "spec" in record:
            spec = parse_spec(record["spec"])
            if record.get("sha256") != spec.digest:
                raise SpecError(
                    f"{source}: field 'requirement': the spec's sha256 {record.get('sha256')!r:.70}"
                    f" is not that of its text ({spec.digest})"
                )
            return cls(spec=spec)
        return cls(python=requirement_from_record(record, consent, source))

    def check(self, n_aircraft: int, dt: float) -> None:
        """Raise an :class:`~fovca_verify.errors.InputError` if the spec does not fit the
        fleet (signals) or the sampling period (bounds)."""
        if self.spec is not None:
            self.spec.check_dt(dt)
            self.spec.check_fleet(n_aircraft)

    def _names(self, n_aircraft: int) -> list[str]:
        return list(self.spec.signals) if self.spec is not None else signal_names(n_aircraft)

    def of_signals(self, signals: Signals, nonfinite: Array) -> Array:
        """The margins of a batch's signals; NaN for the runs that went non-finite."""
        if self.spec is not None:
            out = robustness(self.spec, signals)
        else:
            assert self.python is not None
            out = self.python.margins(signals)
        return np.where(np.asarray(nonfinite, dtype=bool), np.nan, out)

    def batch_margins(self, encounters: Any, controller: Controller) -> Array:
        """The margins of a decoded batch of encounters
        (:class:`~fovca_verify.search.encounters.Encounters`) under ``controller``."""
        batch = len(encounters)
        if not runs_on_kernel(controller):
            return np.array([self.scenario_margin(encounters.scenario(b), controller).value
                             for b in range(batch)])  # fmt: skip
        n, steps = encounters.q0.shape[1], int(encounters.steps)
        names = self._names(n)
        chunk = max(1, _CHUNK_BYTES // max(1, (steps + 1) * len(names) * 8))
        groups: dict[Params, list[int]] = {}
        for b, p in enumerate(encounters.params):  # one sampling and geometry per group
            groups.setdefault(p, []).append(b)
        out = np.empty(batch)
        for params, members in groups.items():
            for start in range(0, len(members), chunk):
                rows = np.array(members[start : start + chunk])
                disturbances = tuple(None if s is None else s[rows] for s in encounters.signals)
                signals, nonfinite = batch_signals(
                    encounters.q0[rows], encounters.theta0[rows], encounters.dest[rows], steps,
                    params, controller, names, encounters.world, disturbances,
                )  # fmt: skip
                out[rows] = self.of_signals(signals, nonfinite)
        return out

    def scenario_margin(self, scenario: Scenario, controller: Controller) -> Margin:
        """The margin of one scenario (the robustness at time 0 of the whole run: no worst
        moment or pair, so ``time`` and ``where`` are None), on the engine the search uses: the
        kernel for a kernel law (its world included), else the generic engine."""
        if not runs_on_kernel(controller):
            return self.trace_margin(simulate(scenario, controller))
        signals, nonfinite = batch_signals(
            scenario.q0[None], scenario.theta0[None], scenario.dest[None], scenario.steps,
            scenario.params, controller, self._names(scenario.n_aircraft), scenario.world,
        )  # fmt: skip
        return self._run_margin(signals, nonfinite)

    def trace_margin(self, trace: Trace) -> Margin:
        """The margin of one generic-engine :class:`~fovca_verify.engines.reference.Trace`
        (any sampling: a bound in seconds counts ``trace.params.dt`` samples; NaN for a run
        that went non-finite). Triage's refined runs are read this way."""
        signals = signals_from_trace(trace, self._names(trace.q.shape[1]))
        return self._run_margin(signals, np.array([trace.status == "nonfinite"]))

    def _run_margin(self, signals: Signals, nonfinite: Array) -> Margin:
        """The :class:`Margin` of a batch of one run's signals."""
        value = float(self.of_signals(signals, nonfinite)[0])
        return Margin(self.name, value, None, None, self.tolerance)  # no single worst moment
