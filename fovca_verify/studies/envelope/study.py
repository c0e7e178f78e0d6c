"""Safety envelopes: the worst margin a falsifier finds, over a grid of parameters.

Each cell of the grid is one search space with one parameter set (the paper's Sec. VI values
with the cell's coordinates applied); a falsifier spends ``budget_per_cell`` simulations on it
and the cell records the lowest margin found. A negative margin means the falsifier found a
violation there; where the map crosses zero is where the guarantee ends (as far as the search
can tell: a positive cell is "nothing found", not a proof).

The axes are :class:`~fovca_verify.studies.envelope.axes.Axis` (``NAME=LO:HI``: a parameter,
a space knob, a world knob or an adversarial signal's bound). A world knob sets the
:class:`~fovca_verify.model.world.World` of every encounter in the cell; a signal's bound sets a
:class:`~fovca_verify.model.disturbance.Disturbance` with ``control_points`` points, whose shape the
falsifier chooses with the initial state (as ``fovca fuzz --disturbance`` does). Every cell's
falsifier seed is a pure function of ``(seed, cell index)``.

The horizon is held in *time*, not in steps: when ``dt`` changes, a cell runs
``ceil(steps * 0.05 / dt)`` steps (``steps`` being the space's default at the paper's 0.05 s),
so a coarse step does not buy a longer run and a fine one is not cut short.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from contextlib import closing, suppress
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ... import interrupts as signals
from ...campaigns.checkpoint import CellJournal
from ...campaigns.runner import Pool
from ...campaigns.timebudget import Estimate, budget_for_time, estimate_time
from ...engines.properties import PROPERTIES
from ...errors import EnvironmentFault
from ...files import JSONObject
from ...model.disturbance import SIGNALS, Disturbance
from ...model.law import Controller, PaperLaw
from ...model.loading import ControllerLoadError, controller_spec
from ...model.params import ParamError, Params, field_names
from ...model.world import IDEAL, WorldError
from ...requirements.property import RequirementProperty
from ...search.evaluate import Evaluator
from ...search.outcome import SearchOutcome
from ...search.protocol import FALSIFIERS, run_falsifier
from ...search.spaces import SPACES, SearchSpace, make_space
from .axes import WORLD_KNOBS, Axis, EnvelopeError, Ref

__all__ = [
    "PAPER_DT",
    "BoundaryRow",
    "CellProgress",
    "EnvelopeError",
    "EnvelopeResult",
    "MapCells",
    "cell_seed",
    "cell_space",
    "keeping",
    "map_cells",
    "progress_bar",
    "rerun_cell",
    "run_envelope",
    "search_cell",
]

PAPER_DT = Params().dt


def cell_seed(seed: int, index: int) -> int:
    """The falsifier seed of cell ``index`` under ``seed`` (a pure function of the two)."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1)[0])


@dataclass(frozen=True)
class BoundaryRow:
    """Where safety ends along x in one row of an envelope: the row's ``y`` (None: a 1D
    sweep), the x of each sign change of the margin, the x range found violated (None:
    none)."""

    y: float | None
    crossings_x: tuple[float, ...]
    violated_x: tuple[float, float] | None

    def to_dict(self) -> JSONObject:
        """The JSON form, a row of the envelope's ``boundary`` (key order fixed)."""
        return {
            "y": self.y,
            "crossings_x": list(self.crossings_x),
            "violated_x": None if self.violated_x is None else list(self.violated_x),
        }


@dataclass(frozen=True)
class EnvelopeResult:
    """The worst margin per cell; ``margins[iy, ix]`` (a 1D sweep has one row).

    :meth:`to_dict` is the envelope JSON (less the ``title`` and ``notes`` the writer adds);
    ``files`` is filled in by :func:`write_envelope`, which returns the result with them.
    """

    x: Axis
    y: Axis | None
    xs: np.ndarray
    ys: np.ndarray
    margins: np.ndarray
    simulations: np.ndarray
    seeds: np.ndarray
    space: str
    property_name: str
    method: str
    budget_per_cell: int
    seed: int
    seconds: float = 0.0
    files: dict[str, str] = field(default_factory=dict)
    time_budget: JSONObject | None = None
    """How ``--time`` chose ``budget_per_cell`` (None: a count)."""
    control_points: int = 0
    """Control points per adversarial signal (0: no signal axis)."""
    requirement: RequirementProperty | None = None
    """The user's requirement the cells were judged by (``property_name`` is then its kind,
    ``spec`` or ``requirement``); None: the built-in property ``property_name``."""

    @property
    def judged(self) -> str | RequirementProperty:
        """What each cell's margin is of: the requirement, else the built-in's name."""
        return self.property_name if self.requirement is None else self.requirement

    @property
    def tolerance(self) -> float:
        if self.requirement is not None:
            return self.requirement.tolerance
        return PROPERTIES[self.property_name].tolerance

    @property
    def violated(self) -> np.ndarray:
        return np.asarray(~(self.margins >= -self.tolerance))  # NaN (non-finite run): violated

    @property
    def crosses_zero(self) -> bool:
        finite = self.margins[np.isfinite(self.margins)]
        return bool(finite.size and finite.min() < 0.0 < self.margins.max())

    def boundary(self) -> list[BoundaryRow]:
        """Where safety ends along x, per row: the x of each sign change of the margin.

        Linear interpolation between the two cells of a sign change (``inf`` cells count as
        safe). One :class:`BoundaryRow` per row: ``y``, the crossings, and the x range found
        violated.
        """
        rows = []
        for iy, y in enumerate(self.ys):
            m = np.where(np.isfinite(self.margins[iy]), self.margins[iy], 1e9)
            crossings = []
            for k in range(len(self.xs) - 1):
                a, b = m[k], m[k + 1]
                if (a < 0) != (b < 0):
                    t = a / (a - b) if a != b else 0.5
                    crossings.append(float(self.xs[k] + t * (self.xs[k + 1] - self.xs[k])))
            bad = self.xs[~(m >= -self.tolerance)]
            rows.append(
                BoundaryRow(
                    y=None if self.y is None else float(y),
                    crossings_x=tuple(crossings),
                    violated_x=(float(bad.min()), float(bad.max())) if bad.size else None,
                )
            )
        return rows

    def to_dict(self) -> JSONObject:
        def clean(a: np.ndarray) -> list[Any]:
            return [[float(v) if math.isfinite(v) else None for v in row] for row in a]

        out: JSONObject = {
            "schema": "fovca-verify/envelope",
            "version": 1,
            "x": {"name": self.x.name, "low": self.x.low, "high": self.x.high,
                  "values": [float(v) for v in self.xs]},
            "y": None if self.y is None else {
                "name": self.y.name, "low": self.y.low, "high": self.y.high,
                "values": [float(v) for v in self.ys]},
            "space": self.space,
            "property": self.property_name,
            "method": self.method,
            "budget_per_cell": self.budget_per_cell,
            "seed": self.seed,
            "margins": clean(self.margins),
            "worst_margin": float(np.min(self.margins)),
            "cells": int(self.margins.size),
            "cells_violated": int(self.violated.sum()),
            "simulations": int(self.simulations.sum()),
            "crosses_zero": self.crosses_zero,
            "boundary": [row.to_dict() for row in self.boundary()],
            "seconds": self.seconds,
            "time_budget": self.time_budget,
            "files": dict(self.files),
        }  # fmt: skip
        if self.control_points:
            out["control_points"] = self.control_points
        if self.requirement is not None:  # what was judged: the spec's text and sha256
            out["requirement"] = self.requirement.record()
        return out


CellProgress = Callable[[int, int], None]


def cell_space(
    space_name: str,
    base: Params,
    assignment: dict[str, float],
    space_options: dict[str, Any],
    control_points: int = 2,
) -> SearchSpace:
    """The search space of one cell: the axes applied to the parameters, the space's knobs,
    its world and its disturbance (``control_points`` per signal)."""
    params = base.replace(**{k: v for k, v in assignment.items() if k in field_names()})
    options = dict(space_options)
    knobs = {k: v for k, v in assignment.items() if k in WORLD_KNOBS}
    if knobs:
        world = IDEAL.replace(**knobs)
        world.check(2, params.dt)
        options["world"] = world
    bounds = {k: v for k, v in assignment.items() if k in SIGNALS}
    if bounds:
        options["disturbance"] = Disturbance(
            wind=bounds.get("wind", 0.0),
            bearing=bounds.get("bearing", 0.0),
            miss=bounds.get("miss", 0.0),
            control_points=control_points,
        )
    if "min_gap" in assignment:
        options["min_gap"] = assignment["min_gap"]
        if space_name == "pair":
            options["max_gap"] = max(float(options.get("max_gap") or 20.0), assignment["min_gap"])
    if "fleet" in assignment:
        options["fleet"] = int(assignment["fleet"])
    default_steps = options.get("steps") or _default_steps(space_name)
    options["steps"] = max(1, math.ceil(int(default_steps) * PAPER_DT / params.dt - 1e-9))
    return make_space(space_name, base=params, **options)


def _default_steps(space_name: str) -> int:
    """The space's own default step count (at the paper's dt)."""
    default = SPACES[space_name].__dataclass_fields__["steps"].default
    return int(default) if isinstance(default, int) else 1000


def search_cell(method: str, evaluator: Evaluator, budget: int, seed: int) -> SearchOutcome:
    """One cell's falsifier run: cem and random in generations of ``budget // 8`` points.

    ``run_falsifier``'s default cem generation is 200 points, so a budget of 200 would be a
    single (random) generation; smaller generations let it adapt inside a cell's budget.
    """
    batch = max(16, budget // 8) if method in ("cem", "random") else None
    return run_falsifier(method, evaluator, budget, seed, batch=batch)


def _cell_job(job: tuple[SearchSpace, Controller, str, str, int, int]) -> tuple[float, int]:
    """One cell, a pure function of its job (picklable: runs on any executor's worker)."""
    space, controller, property_name, method, budget, seed = job
    outcome = search_cell(method, Evaluator(space, controller, property_name), budget, seed)
    return outcome.best_margin, outcome.simulations


def rerun_cell(
    result: EnvelopeResult,
    ix: int,
    iy: int = 0,
    base: Params = Params(),
    controller: Controller = PaperLaw(),
    space_options: dict[str, Any] | None = None,
) -> tuple[SearchSpace, SearchOutcome]:
    """Cell ``(iy, ix)``'s search space and its falsifier run again, with its best point.

    A cell journal keeps each cell's margin and count, not its point; a cell is a pure function
    of its job (space, controller, property, method, budget, seed), so running it again gives
    the same search. ``base``, ``controller`` and ``space_options`` must be the ones the map
    ran with (the caller compares the margin with ``result.margins[iy, ix]``).
    """
    assignment = {result.x.name: float(result.xs[ix])}
    if result.y is not None:
        assignment[result.y.name] = float(result.ys[iy])
    cell = cell_space(result.space, base, assignment, dict(space_options or {}),
                       result.control_points or 2)  # fmt: skip
    evaluator = Evaluator(cell, controller, result.judged)
    seed = int(result.seeds[iy, ix])
    return cell, search_cell(result.method, evaluator, result.budget_per_cell, seed)


def keeping(fault: EnvironmentFault, journals: Sequence[CellJournal]) -> EnvironmentFault:
    """``fault`` told what is kept: the cell journals on disk, which ``--resume`` takes."""
    kept = [text for text in (journal.kept() for journal in journals) if text]
    nothing = f"no cell journal in {journals[0].path}" if journals else "nothing"
    return fault.keeping(", ".join(kept) or nothing, bool(kept))


def _controller_key(controller: Controller) -> Any:
    """What identifies the controller in a journal (its spec, else its repr)."""
    try:
        return controller_spec(controller)
    except ControllerLoadError:
        return repr(controller)


@dataclass(frozen=True)
class MapCells:
    """The cells of a map: the space's name, the axes' values and each cell's search space,
    row by row (cell ``iy * len(xs) + ix``)."""

    space: str
    xs: np.ndarray
    ys: np.ndarray
    spaces: tuple[SearchSpace, ...]


def map_cells(
    x: Axis,
    y: Axis | None,
    grid: tuple[int, int],
    space: str | None = None,
    base: Params = Params(),
    space_options: dict[str, Any] | None = None,
    control_points: int = 2,
) -> MapCells:
    """The cells of :func:`run_envelope`'s map, the axes and the space checked (an
    :class:`EnvelopeError` names the argument); ``space`` None: ``swarm`` when an axis is
    ``fleet``, else ``pair``."""
    axes = [a for a in (x, y) if a is not None]
    if y is not None and y.name == x.name:
        raise EnvelopeError(y.argument, f"{y.text!r}: names the same quantity as ", Ref(x.argument))
    if space is None:
        space = "swarm" if any(a.name == "fleet" for a in axes) else "pair"
    if space not in SPACES:
        raise EnvelopeError("space", f"{space!r}: unknown; choose from {', '.join(SPACES)}")
    for a in axes:
        if a.name == "fleet" and space != "swarm":
            raise EnvelopeError(
                a.argument, f"{a.text!r}: fleet is a knob of ", Ref("space"), f" swarm, not {space}"
            )
        if a.name == "min_gap" and space == "fig5":
            raise EnvelopeError(a.argument, f"{a.text!r}: the fig5 space has no min-gap knob")
    xs = x.values(grid[0])
    ys = y.values(grid[1]) if y is not None else np.array([math.nan])
    spaces = []
    for yv in ys:
        for xv in xs:
            assignment = {x.name: float(xv)}
            if y is not None:
                assignment[y.name] = float(yv)
            try:
                spaces.append(cell_space(space, base, assignment, dict(space_options or {}),
                                         control_points))  # fmt: skip
            except (ParamError, WorldError) as exc:
                raise EnvelopeError("cell", f"{assignment}: {exc}") from None
    return MapCells(space, xs, ys, tuple(spaces))


def run_envelope(
    x: Axis,
    y: Axis | None = None,
    grid: tuple[int, int] = (20, 20),
    space: str | None = None,
    property_name: str | RequirementProperty = "separation",
    method: str = "cem",
    budget_per_cell: int = 200,
    seed: int = 0,
    base: Params = Params(),
    controller: Controller = PaperLaw(),
    space_options: dict[str, Any] | None = None,
    progress: CellProgress | None = None,
    pool: Pool | None = None,
    journal: CellJournal | None = None,
    controller_key: Any = None,
    time_s: float | None = None,
    control_points: int = 2,
    announce: Callable[[Estimate], None] | None = None,
) -> EnvelopeResult:
    """Evaluate the envelope: for each cell the lowest margin the falsifier finds.

    ``property_name`` is a built-in property's name or a user's
    :class:`~fovca_verify.requirements.property.RequirementProperty` (an STL spec or a Python
    requirement), whose margin a cell records the same way (the map reads margins only, so a
    requirement's lack of a worst moment changes nothing here); the result records its text
    and ``sha256``.

    ``space`` defaults to ``swarm`` when an axis is ``fleet``, else ``pair``. Cells are
    independent (each a pure function of ``(seed, cell index)``), so on a parallel ``pool``
    they are handed out whole and folded back in cell order: the map is the same on any
    executor. With a ``journal``, finished cells are recorded as they arrive and, when it
    resumes, taken from it instead of being run again; ``controller_key`` is what identifies
    the controller there (default: its spec, else its ``repr``). With ``time_s``, a probe of
    the middle cell's search picks ``budget_per_cell`` so that all cells fill about that time
    on ``pool`` (:mod:`~fovca_verify.campaigns.timebudget`); the result records it. A signal
    axis (``wind``, ``bearing``) gives each cell a disturbance of ``control_points`` points.
    With ``announce`` and a count, a short probe of the same corner cells estimates the map's
    time first, and ``announce`` is given the :class:`~fovca_verify.campaigns.timebudget.Estimate`
    before any cell runs.
    """
    axes = [a for a in (x, y) if a is not None]
    options = dict(space_options or {})
    cells = map_cells(x, y, grid, space, base, options, control_points)
    requirement = property_name if isinstance(property_name, RequirementProperty) else None
    kind = property_name.name if isinstance(property_name, RequirementProperty) else property_name
    if requirement is None and kind not in PROPERTIES:
        raise EnvelopeError(
            "property_name", f"{property_name!r}: choose from {', '.join(PROPERTIES)}"
        )
    if method not in FALSIFIERS:
        raise EnvelopeError("method", f"{method!r}: choose from {', '.join(FALSIFIERS)}")
    if budget_per_cell < 1:
        raise EnvelopeError("budget_per_cell", f"{budget_per_cell}: must be >= 1")
    space, xs, ys = cells.space, cells.xs, cells.ys
    shape = (len(ys), len(xs))
    margins = np.full(shape, math.inf)
    sims = np.zeros(shape, dtype=np.int64)
    seeds = np.zeros(shape, dtype=np.int64)
    start = time.perf_counter()
    total = margins.size
    jobs = []
    for index, cell in enumerate(cells.spaces):
        seeds.flat[index] = cell_seed(seed, index)
        jobs.append((cell, controller, property_name, method, budget_per_cell,
                     int(seeds.flat[index])))  # fmt: skip
    timed = None
    nx, ny = len(xs), len(ys)
    corners = sorted({0, nx - 1, (ny - 1) * nx, ny * nx - 1})  # the costs' extremes
    workers = pool.workers if pool is not None and pool.parallel else 1

    def measure(n: int) -> None:  # n simulations in each corner cell
        for k in corners:
            job = jobs[k]
            search_cell(method, Evaluator(job[0], controller, property_name), n, int(job[5]))

    if time_s is None and announce is not None:  # measure(1) is len(corners) simulations
        units = max(1, math.ceil(total * budget_per_cell / len(corners) / workers))
        guess = estimate_time(measure, total * budget_per_cell, units)
        announce(replace(guess, rate=guess.rate * len(corners) * workers))
    if time_s is not None:
        timed = budget_for_time(time_s, measure, share=min(1.0, workers / len(jobs)))
        # measure(n) ran n simulations len(corners) times over
        timed = replace(timed, rate=timed.rate * len(corners),
                        budget=timed.budget * len(corners),
                        probe_simulations=timed.probe_simulations * len(corners))  # fmt: skip
        budget_per_cell = timed.budget
        jobs = [(*job[:4], budget_per_cell, job[5]) for job in jobs]
    done: dict[int, list[Any]] = {}
    if journal is not None:
        config = {
            "job": "envelope", "axes": [[a.name, a.low, a.high] for a in axes],
            "grid": list(grid), "space": space, "property": kind, "method": method,
            "budget_per_cell": budget_per_cell, "seed": seed, "params": base.to_dict(),
            "controller": controller_key or _controller_key(controller), "space_options": options,
        }  # fmt: skip
        if any(a.is_signal for a in axes):  # old journals (no signal axis) keep their config
            config["control_points"] = control_points
        if requirement is not None:  # another spec's journal does not resume
            config["requirement"] = requirement.record()
        try:
            done = journal.start(config, total)
        except EnvironmentFault as exc:  # its first write
            raise keeping(exc, [journal]) from None
    todo = [job for index, job in enumerate(jobs) if index not in done]
    # the pool's in-order window: a lost scheduler or a dead worker is a fault, never a hang
    results = (pool or Pool()).map(_cell_job, ((job,) for job in todo))
    faulted = False  # then the journal was saved already, as far as the machine let it
    try:
        with closing(results):  # a stop cancels the cells not started
            for index in range(total):  # in cell order, whatever the executor
                if index in done:
                    margin, count = done[index]
                else:
                    margin, count = next(results)
                    if journal is not None:
                        journal.record(index, [margin, count])
                    signals.check()
                margins.flat[index] = margin
                sims.flat[index] = count
                if progress is not None:
                    progress(index + 1, total)
    except EnvironmentFault as exc:
        if journal is None:
            raise
        faulted = True
        with suppress(EnvironmentFault):  # keep what can be kept; the first fault is told
            journal.save()
        raise keeping(exc, [journal]) from None
    except Exception:
        if journal is not None and not journal.cells:
            journal.discard()  # failed before its first cell (a controller fault): no trace
            journal = None
        raise
    finally:
        if journal is not None and not faulted:
            try:
                journal.save(complete=len(journal.cells) == total)
            except EnvironmentFault as exc:
                raise keeping(exc, [journal]) from None
    return EnvelopeResult(
        x=x, y=y, xs=xs, ys=ys, margins=margins, simulations=sims, seeds=seeds, space=space,
        property_name=kind, method=method, budget_per_cell=budget_per_cell, seed=seed,
        seconds=time.perf_counter() - start,
        time_budget=None if timed is None else timed.to_dict(),
        control_points=control_points if any(a.is_signal for a in axes) else 0,
        requirement=requirement,
    )  # fmt: skip


def progress_bar(total: int, unit: str = "cell") -> tuple[CellProgress | None, Callable[[], None]]:
    """A tqdm bar on stderr when it is a terminal: ``(update(done, total), close())``."""
    if not sys.stderr.isatty():
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, unit=unit, file=sys.stderr, leave=False)

    def update(done: int, total_now: int) -> None:
        bar.total, bar.n = total_now, done
        bar.refresh()

    return update, bar.close
