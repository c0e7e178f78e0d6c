"""Counterexample files: the versioned, replayable record of one finding.

One JSON document per finding (written atomically, with a PNG beside it): the schema id and
tool version; property, margin and tolerance; the controller (built-in law fields or import
path) and mutant name; every parameter; the full initial state, ``dt`` and steps; the search
method, seed, simulation index and unit-cube point that found it; when and where it was worst;
the triage; the fingerprint of what produced it (controller identity, versions, CPU features:
:mod:`fovca_verify.findings.fingerprint`; files written before it have none and still load); and the
exact ``fovca replay`` command. ``kind`` is ``"violation"`` or ``"numerical-fault"`` (the run
went non-finite; ``margin`` is then null); files without it are violations.

Reading a file imports nothing: :func:`replay` and :meth:`Counterexample.plot` rebuild the
controller through :func:`~fovca_verify.model.loading.controller_from_spec` with the user's consent.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .. import __version__
from ..engines.properties import PROPERTIES, Margin, finding_kind
from ..errors import InputError
from ..files import JSONObject, load_json_file, write_json
from ..model.law import Controller
from ..model.loading import Consent, controller_from_spec
from ..model.scenarios import Scenario, ScenarioError
from ..model.world import World
from ..requirements.property import REQUIREMENT_KINDS, RequirementProperty
from ..requirements.stl import parse_spec
from ..search.evaluate import finite, scenario_margins

__all__ = [
    "SCHEMA",
    "SCHEMA_VERSION",
    "Counterexample",
    "CounterexampleError",
    "json_kind",
    "margin_json",
    "replay",
    "replay_command",
]

SCHEMA = "fovca-verify/counterexample"
SCHEMA_VERSION = 1


class CounterexampleError(InputError):
    """A counterexample file is malformed; one line names the file, the field and the rule."""


@dataclass(frozen=True)
class Counterexample:
    """One finding, as written to and read from a versioned counterexample file."""

    property_name: str
    margin: float
    scenario: Scenario
    controller: JSONObject
    worst_time: float | None = None
    worst_where: tuple[int, int] | None = None
    mutant: str | None = None
    search: JSONObject = field(default_factory=dict)
    triage: JSONObject | None = None
    tool_version: str = __version__
    fingerprint: JSONObject | None = None
    """What produced the finding (:func:`fovca_verify.findings.fingerprint.fingerprint`); None
    if the file records none."""
    requirement: JSONObject | None = None
    """A user's requirement, when ``property_name`` is ``spec`` or ``requirement``: the
    spec's text and ``sha256``, or the Python requirement's import path
    (:meth:`~fovca_verify.requirements.property.RequirementProperty.record`)."""

    @property
    def tolerance(self) -> float:
        if self.requirement is not None:
            return 0.0
        return PROPERTIES[self.property_name].tolerance

    @property
    def kind(self) -> str:
        """``"violation"``, or ``"numerical-fault"`` for a run that went non-finite (margin NaN)."""
        return finding_kind(self.margin)

    def to_dict(self, path: str | None = None) -> JSONObject:
        scenario = self.scenario.to_dict()
        return {
            "schema": SCHEMA,
            "schema_version": SCHEMA_VERSION,
            "tool_version": self.tool_version,
            "property": self.property_name,
            "kind": self.kind,
            "margin": finite(self.margin),
            "tolerance": self.tolerance,
            "worst": {
                "time": self.worst_time,
                "where": list(self.worst_where) if self.worst_where else None,
            },
            "controller": self.controller,
            "mutant": self.mutant,
            "params": scenario.pop("params"),
            "dt": self.scenario.params.dt,
            "steps": self.scenario.steps,
            "scenario": scenario,
            "search": self.search,
            "triage": self.triage,
            "fingerprint": self.fingerprint,
            **({} if self.requirement is None else {"requirement": self.requirement}),
            "replay": replay_command(path or "FILE", self.controller, self.requirement),
        }

    def save(self, path: Path, plot: bool = True, controller: Controller | None = None) -> Path:
        """Write the JSON (atomically) and, with ``plot``, a PNG beside it, drawn with
        ``controller`` (the one that made the finding; default: the file's built-in law)."""
        path = Path(path)
        write_json(path, self.to_dict(str(path)))
        if plot:
            self.plot(path.with_suffix(".png"), controller)
        return path

    def plot(self, png: Path, controller: Controller | None = None) -> None:
        """Draw the run into ``png`` (by default with the file's controller, if a built-in law),
        and beside it its sensing timeline and, for a user's requirement, its robustness
        (:func:`~fovca_verify.findings.requirement_plots.write_run_figures`)."""
        from ..engines.reference import simulate
        from .plots import save_figure, trace_figure
        from .requirement_plots import write_run_figures

        trace = simulate(self.scenario, controller or controller_from_spec(self.controller))
        mark = (
            (self.worst_time, f"worst {self.property_name}")
            if self.worst_time is not None
            else None
        )
        title = f"{self.property_name} margin {self.margin:+.4g} — {trace.controller}"
        save_figure(trace_figure(trace, title=title, mark=mark), png)
        record = self.requirement or {}
        spec = parse_spec(record["spec"]) if isinstance(record.get("spec"), str) else None
        named = record.get("import")
        write_run_figures(trace, png, spec=spec,
                          requirement=(named, self.margin) if isinstance(named, str) else None,
                          worst=mark, title=title)  # fmt: skip

    @classmethod
    def from_dict(cls, data: Any) -> Counterexample:
        if not isinstance(data, Mapping):
            raise CounterexampleError(f"expected a JSON object, got {type(data).__name__}")
        if data.get("schema") != SCHEMA:
            raise CounterexampleError(f"field 'schema': {data.get('schema')!r} is not {SCHEMA!r}")
        if data.get("schema_version") != SCHEMA_VERSION:
            raise CounterexampleError(
                f"field 'schema_version': {data.get('schema_version')!r}, "
                f"this tool reads {SCHEMA_VERSION}"
            )
        for key in ("property", "margin", "controller", "params", "scenario"):
            if key not in data:
                raise CounterexampleError(f"missing field {key!r}")
        requirement = data.get("requirement")
        if requirement is not None and not (
            isinstance(requirement, Mapping) and data["property"] in REQUIREMENT_KINDS
        ):
            raise CounterexampleError(f"field 'requirement': {requirement!r:.60} is not valid")
        if not isinstance(data["property"], str) or (
            data["property"] not in PROPERTIES and requirement is None
        ):
            raise CounterexampleError(f"field 'property': {data['property']!r} is unknown")
        kind, margin = data.get("kind", "violation"), data["margin"]
        if kind not in ("violation", "numerical-fault"):
            raise CounterexampleError(
                f"field 'kind': {kind!r:.60} is not 'violation' or 'numerical-fault'"
            )
        if kind == "numerical-fault" and margin is not None:
            raise CounterexampleError(f"field 'margin': {margin!r} must be null for kind {kind!r}")
        if kind == "violation" and not _finite_number(margin):
            raise CounterexampleError(f"field 'margin': {margin!r} is not a finite number")
        if not isinstance(data["scenario"], Mapping):
            raise CounterexampleError("field 'scenario': expected an object")
        try:
            scenario = Scenario.from_dict({**data["scenario"], "params": data["params"]})
        except ScenarioError as exc:
            raise CounterexampleError(str(exc)) from None
        worst = data.get("worst") or {}
        if not isinstance(worst, Mapping):
            raise CounterexampleError(f"field 'worst': {worst!r:.60} is not an object")
        time, where = worst.get("time"), worst.get("where")
        if time is not None and not _finite_number(time):
            raise CounterexampleError(f"field 'worst.time': {time!r:.60} is not a finite number")
        if where is not None and not (
            isinstance(where, list)
            and len(where) == 2
            and all(isinstance(k, int) and not isinstance(k, bool) and k >= 0 for k in where)
        ):
            raise CounterexampleError(f"field 'worst.where': {where!r:.60} is not a pair")
        for key, kinds in (("mutant", str), ("search", Mapping), ("triage", Mapping)):
            if data.get(key) is not None and not isinstance(data[key], kinds):
                raise CounterexampleError(f"field {key!r}: {data[key]!r:.60} has the wrong type")
        return cls(
            property_name=data["property"],
            margin=math.nan if margin is None else float(margin),
            scenario=scenario,
            controller=data["controller"],
            worst_time=None if time is None else float(time),
            worst_where=None if where is None else (int(where[0]), int(where[1])),
            mutant=data.get("mutant"),
            search=dict(data.get("search") or {}),
            triage=data.get("triage"),
            tool_version=str(data.get("tool_version", "")),
            fingerprint=_fingerprint(data.get("fingerprint")),
            requirement=None if requirement is None else dict(requirement),
        )

    @classmethod
    def load(cls, path: str | Path) -> Counterexample:
        """Read a counterexample file; any problem is a one-line :class:`CounterexampleError`."""
        return load_json_file(Path(path), "counterexample file", CounterexampleError,
                              cls.from_dict)  # fmt: skip


def json_kind(path: str | Path) -> str:
    """What ``path`` holds: ``"counterexample"`` (its ``schema`` is :data:`SCHEMA`),
    ``"other"`` (valid JSON of another kind: a scenario, a ``summary.json``, a
    ``checkpoint.json``) or ``"unreadable"`` (cannot be read, or not JSON: a reader says why)."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return "unreadable"
    if isinstance(data, Mapping) and data.get("schema") == SCHEMA:
        return "counterexample"
    return "other"


def _fingerprint(data: Any) -> JSONObject | None:
    """A stored fingerprint (None if the file has none), its three parts checked to be objects
    (any may be missing: only what a file records is compared)."""
    if data is None:
        return None
    if not isinstance(data, Mapping):
        raise CounterexampleError(f"field 'fingerprint': {data!r:.60} is not an object")
    for part in ("controller", "versions", "cpu"):
        if data.get(part) is not None and not isinstance(data[part], Mapping):
            raise CounterexampleError(
                f"field 'fingerprint.{part}': {data[part]!r:.60} is not an object"
            )
    return dict(data)


def _finite_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def replay(
    counterexample: Counterexample,
    dt: float | None = None,
    controller: Controller | None = None,
    consent: Consent | None = None,
    world: World | None = None,
) -> Margin:
    """Re-run a counterexample and return its property's margin.

    On the same tool version and the same ``dt`` this is bit-for-bit the stored margin: the
    file's scenario carries its world (:mod:`fovca_verify.model.world`), noise seed included. With
    ``dt`` the same horizon is re-run at that time step (``steps`` scaled to match); with
    ``world`` in that world instead of the file's. The
    controller is ``controller``, else the file's, rebuilt only as ``consent`` allows (by
    default a built-in law only: :class:`~fovca_verify.model.loading.ConsentError` otherwise).
    """
    scenario = counterexample.scenario
    if world is not None:
        scenario = scenario.with_world(world)
    if dt is not None:
        p = scenario.params
        steps = max(1, round(scenario.steps * p.dt / dt))
        scenario = Scenario(
            scenario.q0, scenario.theta0, scenario.dest, steps, p.replace(dt=dt), scenario.name,
            scenario.world,
        )  # fmt: skip
    if controller is None:
        controller = controller_from_spec(counterexample.controller, consent)
    if counterexample.requirement is not None:  # re-evaluated: the spec re-parsed
        prop = RequirementProperty.from_record(
            counterexample.requirement, consent or Consent(), "counterexample file"
        )
        return prop.scenario_margin(scenario, controller)
    return scenario_margins(scenario, controller)[counterexample.property_name]


def replay_command(
    path: str | Path,
    controller: Mapping[str, Any] | None = None,
    requirement: Mapping[str, Any] | None = None,
) -> str:
    """The command that replays the file at ``path``.

    A file naming a module replays only with the user's consent (:mod:`fovca_verify.model.loading`),
    so for an import-path controller the command names it with ``--allow-import``.
    """
    named = controller.get("import") if isinstance(controller, Mapping) else None
    wanted = requirement.get("import") if isinstance(requirement, Mapping) else None
    return (
        f"fovca replay {path}"
        + (f" --allow-import {named}" if isinstance(named, str) else "")
        + (f" --allow-requirement {wanted}" if isinstance(wanted, str) else "")
    )


def margin_json(margin: Margin) -> JSONObject:
    return {**margin.to_dict(), "margin": finite(margin.value)}
