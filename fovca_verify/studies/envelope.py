"""Safety envelopes: the worst margin a falsifier finds, over a grid of parameters.

Each cell of the grid is one search space with one parameter set (the paper's Sec. VI values
with the cell's coordinates applied); a falsifier spends ``budget_per_cell`` simulations on it
and the cell records the lowest margin found. A negative margin means the falsifier found a
violation there; where the map crosses zero is where the guarantee ends (as far as the search
can tell: a positive cell is "nothing found", not a proof).

An axis is ``NAME=LO:HI``: ``NAME`` is a :class:`~fovca_verify.params.Params` field (``dt``,
``K_avoid``, ``alpha_s``, ``rho``, ``v_plus``, ``k_yaw``, ...; ``deg`` suffix allowed) or a
space knob: ``min-gap`` (smallest initial surface gap, pair and swarm spaces) or ``fleet``
(number of aircraft, swarm space; integer-valued). Every cell's falsifier seed is a pure
function of ``(seed, cell index)``.

The horizon is held in *time*, not in steps: when ``dt`` changes, a cell runs
``ceil(steps * 0.05 / dt)`` steps (``steps`` being the space's default at the paper's 0.05 s),
so a coarse step does not buy a longer run and a fine one is not cut short.
"""

from __future__ import annotations

import csv
import io
import math
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .. import signals
from ..campaigns.checkpoint import CellJournal
from ..campaigns.runner import Pool
from ..controller import Controller, PaperLaw
from ..files import atomic_write_text, write_json
from ..loading import ControllerLoadError, controller_spec
from ..params import ParamError, Params, field_names, parse_assignment
from ..properties import PROPERTIES
from ..search.evaluate import Evaluator
from ..search.falsifiers import FALSIFIERS, SearchOutcome, run_falsifier
from ..search.spaces import SPACES, SearchSpace, make_space

KNOBS = {"min-gap": "min_gap", "min_gap": "min_gap", "fleet": "fleet"}
"""Space knobs an axis can name (both spellings of the gap), mapped to the space option."""

PAPER_DT = Params().dt


class EnvelopeError(ValueError):
    """A bad axis, grid or option: one line naming the option, the value and the rule."""


@dataclass(frozen=True)
class Axis:
    """One axis of an envelope: a parameter or a space knob over ``[low, high]``."""

    name: str
    """Canonical name: a Params field, ``min_gap`` or ``fleet``."""
    low: float
    high: float
    text: str = ""
    """The text it was parsed from (for messages and labels)."""
    option: str = "--x"
    """The option it came from (for messages)."""

    @property
    def is_param(self) -> bool:
        return self.name in field_names()

    @property
    def is_integer(self) -> bool:
        return self.name == "fleet"

    @property
    def label(self) -> str:
        return {"min_gap": "min-gap (initial surface gap)", "fleet": "fleet size"}.get(
            self.name, self.name
        )

    def values(self, n: int) -> np.ndarray:
        """``n`` evenly spaced values (integer axes: the distinct rounded ones)."""
        if self.is_integer:
            return np.unique(np.round(np.linspace(self.low, self.high, n))).astype(float)
        return np.linspace(self.low, self.high, n)


def parse_axis(text: str, option: str = "--x", base: Params = Params()) -> Axis:
    """Parse ``NAME=LO:HI`` into a validated :class:`Axis`.

    Parameters take ``deg`` suffixes and must be valid (physical rules of :class:`Params`) at
    both ends; ``min-gap`` must be ``> 0``; ``fleet`` must be whole numbers ``>= 2``.
    """
    name, sep, bounds = text.partition("=")
    name = name.strip()
    low_text, colon, high_text = bounds.partition(":")
    if not sep or not colon or not name:
        raise EnvelopeError(f"{option} {text!r}: expected NAME=LO:HI, e.g. dt=0.02:0.5")
    if name in KNOBS:
        canonical = KNOBS[name]
        try:
            low, high = float(low_text), float(high_text)
        except ValueError:
            raise EnvelopeError(f"{option} {text!r}: LO and HI must be numbers") from None
        if not (math.isfinite(low) and math.isfinite(high)):
            raise EnvelopeError(f"{option} {text!r}: LO and HI must be finite")
        if canonical == "min_gap" and low <= 0:
            raise EnvelopeError(f"{option} {text!r}: min-gap must be > 0")
        if canonical == "fleet" and (low < 2 or low != int(low) or high != int(high)):
            raise EnvelopeError(f"{option} {text!r}: fleet must be whole numbers >= 2")
    elif name in field_names():
        canonical = name
        try:
            _, low = parse_assignment(f"{name}={low_text}")
            _, high = parse_assignment(f"{name}={high_text}")
        except ParamError:
            raise EnvelopeError(
                f"{option} {text!r}: LO and HI must be numbers (optionally with deg)"
            ) from None
        for value in (low, high):  # every physical rule is an interval: both ends suffice
            try:
                base.replace(**{name: value})
            except ParamError as exc:
                raise EnvelopeError(f"{option} {text!r}: {exc}") from None
    else:
        known = ", ".join([*field_names(), "min-gap", "fleet"])
        raise EnvelopeError(f"{option} {text!r}: unknown name {name!r}; known are {known}")
    if not low < high:
        raise EnvelopeError(f"{option} {text!r}: needs LO < HI")
    return Axis(canonical, low, high, text, option)


def parse_grid(text: str, two_d: bool) -> tuple[int, int]:
    """``--grid NXxNY`` (or ``N`` for both / for a 1D sweep): each between 2 and 200."""
    parts = text.lower().split("x")
    try:
        sizes = [int(p) for p in parts]
    except ValueError:
        raise EnvelopeError(f"--grid {text!r}: expected NX x NY, e.g. 20x20, or N") from None
    if len(sizes) == 1:
        sizes = sizes * 2
    if len(sizes) != 2 or not all(2 <= s <= 200 for s in sizes):
        raise EnvelopeError(f"--grid {text!r}: expected NXxNY with each between 2 and 200")
    return (sizes[0], sizes[1] if two_d else 1)


def cell_seed(seed: int, index: int) -> int:
    """The falsifier seed of cell ``index`` under ``seed`` (a pure function of the two)."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1)[0])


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

    @property
    def tolerance(self) -> float:
        return PROPERTIES[self.property_name].tolerance

    @property
    def violated(self) -> np.ndarray:
        return np.asarray(~(self.margins >= -self.tolerance))  # NaN (non-finite run): violated

    @property
    def crosses_zero(self) -> bool:
        finite = self.margins[np.isfinite(self.margins)]
        return bool(finite.size and finite.min() < 0.0 < self.margins.max())

    def boundary(self) -> list[dict[str, Any]]:
        """Where safety ends along x, per row: the x of each sign change of the margin.

        Linear interpolation between the two cells of a sign change (``inf`` cells count as
        safe). One entry per row: ``y``, the crossings, and the x range found violated.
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
                {
                    "y": None if self.y is None else float(y),
                    "crossings_x": crossings,
                    "violated_x": [float(bad.min()), float(bad.max())] if bad.size else None,
                }
            )
        return rows

    def to_dict(self) -> dict[str, Any]:
        def clean(a: np.ndarray) -> list[Any]:
            return [[float(v) if math.isfinite(v) else None for v in row] for row in a]

        return {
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
            "boundary": self.boundary(),
            "seconds": self.seconds,
            "files": dict(self.files),
        }  # fmt: skip


CellProgress = Callable[[int, int], None]


def _cell_space(
    space_name: str,
    base: Params,
    assignment: dict[str, float],
    space_options: dict[str, Any],
) -> SearchSpace:
    """The search space of one cell: the axes applied to the parameters and the knobs."""
    params = base.replace(**{k: v for k, v in assignment.items() if k in field_names()})
    options = dict(space_options)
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


def _search(method: str, evaluator: Evaluator, budget: int, seed: int) -> SearchOutcome:
    """One cell's falsifier run: cem and random in generations of ``budget // 8`` points.

    ``run_falsifier``'s default cem generation is 200 points, so a budget of 200 would be a
    single (random) generation; smaller generations let it adapt inside a cell's budget.
    """
    if method in ("cem", "random"):
        batch = max(16, budget // 8)
        return FALSIFIERS[method](evaluator, budget, seed, batch=batch)
    return run_falsifier(method, evaluator, budget, seed)


def _cell_job(job: tuple[SearchSpace, Controller, str, str, int, int]) -> tuple[float, int]:
    """One cell, a pure function of its job (picklable: runs on any executor's worker)."""
    space, controller, property_name, method, budget, seed = job
    outcome = _search(method, Evaluator(space, controller, property_name), budget, seed)
    return outcome.best_margin, outcome.simulations


def _controller_key(controller: Controller) -> Any:
    """What identifies the controller in a journal (its spec, else its repr)."""
    try:
        return controller_spec(controller)
    except ControllerLoadError:
        return repr(controller)


def run_envelope(
    x: Axis,
    y: Axis | None = None,
    grid: tuple[int, int] = (20, 20),
    space: str | None = None,
    property_name: str = "separation",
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
) -> EnvelopeResult:
    """Evaluate the envelope: for each cell the lowest margin the falsifier finds.

    ``space`` defaults to ``swarm`` when an axis is ``fleet``, else ``pair``. Cells are
    independent (each a pure function of ``(seed, cell index)``), so on a parallel ``pool``
    they are handed out whole and folded back in cell order: the map is the same on any
    executor. With a ``journal``, finished cells are recorded as they arrive and, when it
    resumes, taken from it instead of being run again; ``controller_key`` is what identifies
    the controller there (default: its spec, else its ``repr``).
    """
    axes = [a for a in (x, y) if a is not None]
    if y is not None and y.name == x.name:
        raise EnvelopeError(f"{y.option} {y.text!r}: names the same quantity as --x")
    if space is None:
        space = "swarm" if any(a.name == "fleet" for a in axes) else "pair"
    if space not in SPACES:
        raise EnvelopeError(f"--space {space!r}: unknown; choose from {', '.join(SPACES)}")
    for a in axes:
        if a.name == "fleet" and space != "swarm":
            raise EnvelopeError(
                f"{a.option} {a.text!r}: fleet is a knob of --space swarm, not {space}"
            )
        if a.name == "min_gap" and space == "fig5":
            raise EnvelopeError(f"{a.option} {a.text!r}: the fig5 space has no min-gap knob")
    if property_name not in PROPERTIES:
        raise EnvelopeError(f"--property {property_name!r}: choose from {', '.join(PROPERTIES)}")
    if method not in FALSIFIERS:
        raise EnvelopeError(f"--method {method!r}: choose from {', '.join(FALSIFIERS)}")
    if budget_per_cell < 1:
        raise EnvelopeError(f"--budget-per-cell {budget_per_cell}: must be >= 1")
    xs = x.values(grid[0])
    ys = y.values(grid[1]) if y is not None else np.array([math.nan])
    shape = (len(ys), len(xs))
    margins = np.full(shape, math.inf)
    sims = np.zeros(shape, dtype=np.int64)
    seeds = np.zeros(shape, dtype=np.int64)
    options = dict(space_options or {})
    start = time.perf_counter()
    total = margins.size
    jobs = []
    for iy, yv in enumerate(ys):
        for ix, xv in enumerate(xs):
            index = iy * len(xs) + ix
            assignment = {x.name: float(xv)}
            if y is not None:
                assignment[y.name] = float(yv)
            try:
                cell = _cell_space(space, base, assignment, options)
            except ParamError as exc:
                raise EnvelopeError(f"cell {assignment}: {exc}") from None
            seeds[iy, ix] = cell_seed(seed, index)
            jobs.append((cell, controller, property_name, method, budget_per_cell,
                         int(seeds[iy, ix])))  # fmt: skip
    done: dict[int, list[Any]] = {}
    if journal is not None:
        done = journal.start({
            "job": "envelope", "axes": [[a.name, a.low, a.high] for a in axes],
            "grid": list(grid), "space": space, "property": property_name, "method": method,
            "budget_per_cell": budget_per_cell, "seed": seed, "params": base.to_dict(),
            "controller": controller_key or _controller_key(controller), "space_options": options,
        }, total)  # fmt: skip
    todo = [job for index, job in enumerate(jobs) if index not in done]
    results: Iterator[tuple[float, int]] = map(_cell_job, todo)
    if pool is not None and pool.parallel and len(todo) > 1:
        results = pool.executor().map(_cell_job, todo)
    try:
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
    except Exception:
        if journal is not None and not journal.cells:
            journal.discard()  # failed before its first cell (a controller fault): no trace
            journal = None
        raise
    finally:
        if hasattr(results, "close"):
            results.close()  # an executor's map: cancel the cells not started
        if journal is not None:
            journal.save(complete=len(journal.cells) == total)
    return EnvelopeResult(
        x=x, y=y, xs=xs, ys=ys, margins=margins, simulations=sims, seeds=seeds, space=space,
        property_name=property_name, method=method, budget_per_cell=budget_per_cell, seed=seed,
        seconds=time.perf_counter() - start,
    )  # fmt: skip


# -- output ------------------------------------------------------------------------------------


def _display(a: Axis, values: np.ndarray) -> tuple[np.ndarray, str]:
    """Angles are shown in degrees."""
    if a.name in ("alpha_s", "rho"):
        return np.degrees(values), f"{a.name} (deg)"
    return values, a.label


Overlay = Callable[[Any, EnvelopeResult], None]
"""Draws extra curves on a heatmap axes (e.g. an analytic boundary), in display units."""


def envelope_figure(result: EnvelopeResult, title: str = "", overlay: Overlay | None = None) -> Any:
    """Heatmap of the worst margin with the zero contour (2D), or margin against x (1D)."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    from ..findings import plots  # noqa: F401  (selects the Agg backend)

    xs, xlabel = _display(result.x, result.xs)
    finite = result.margins[np.isfinite(result.margins)]
    top = float(finite.max()) if finite.size else 1.0
    shown = np.where(np.isfinite(result.margins), result.margins, top)
    fig, ax = plt.subplots(figsize=(7.5, 5.5), constrained_layout=True)
    if result.y is None:
        ax.plot(xs, shown[0], "o-", color="tab:blue", label=f"worst {result.property_name} margin")
        ax.axhline(0.0, color="red", ls="--", label="0 (violation below)")
        bad = result.violated[0]
        if bad.any():
            ax.plot(xs[bad], shown[0][bad], "x", color="red", ms=9, label="violation found")
        ax.set(xlabel=xlabel, ylabel="worst margin found")
        ax.legend(loc="best", fontsize=8)
    else:
        ys, ylabel = _display(result.y, result.ys)
        low, high = float(np.min(shown)), float(np.max(shown))
        if low < 0.0 < high:
            norm: Any = TwoSlopeNorm(vmin=low, vcenter=0.0, vmax=high)
        else:
            norm = None
        mesh = ax.pcolormesh(xs, ys, shown, cmap="RdBu", norm=norm, shading="nearest")
        fig.colorbar(mesh, ax=ax, label=f"worst {result.property_name} margin (<0: violated)")
        if result.crosses_zero:
            ax.contour(xs, ys, shown, levels=[0.0], colors="k", linewidths=2)
            ax.plot([], [], "k-", lw=2, label="margin 0 (where safety ends)")
        bad = result.violated
        if bad.any():
            gx, gy = np.meshgrid(xs, ys)
            ax.plot(gx[bad], gy[bad], "x", color="k", ms=4, alpha=0.6, label="violation found")
        if overlay is not None:
            overlay(ax, result)
        ax.set(xlabel=xlabel, ylabel=ylabel, xlim=(xs.min(), xs.max()), ylim=(ys.min(), ys.max()))
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize=8)
    ax.set_title(
        title
        or f"{result.property_name} on {result.space}: {result.method}, "
        f"{result.budget_per_cell} simulations per cell"
    )
    return fig


def envelope_csv(result: EnvelopeResult) -> str:
    """One row per cell: x, y, margin (``inf``: never applied), violated, simulations, seed."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    header = [result.x.name] + ([result.y.name] if result.y is not None else [])
    writer.writerow([*header, "margin", "violated", "simulations", "seed"])
    for iy, yv in enumerate(result.ys):
        for ix, xv in enumerate(result.xs):
            coords = [repr(float(xv))] + ([repr(float(yv))] if result.y is not None else [])
            m = float(result.margins[iy, ix])
            writer.writerow(
                [*coords, repr(m) if math.isfinite(m) else "inf", int(result.violated[iy, ix]),
                 int(result.simulations[iy, ix]), int(result.seeds[iy, ix])]
            )  # fmt: skip
    return buffer.getvalue()


def _fmt(v: float | None, a: Axis | None = None) -> str:
    """A coordinate for the report; angles also in degrees."""
    if v is None:
        return "—"
    if a is not None and a.name in ("alpha_s", "rho"):
        return f"{v:.4g} ({math.degrees(v):.3g} deg)"
    return f"{v:.4g}"


def envelope_markdown(result: EnvelopeResult, title: str = "", notes: Sequence[str] = ()) -> str:
    """A short report: the setting, the worst margin, and the boundary row by row."""
    d = result.to_dict()
    lines = [
        f"# {title or 'Envelope'}",
        "",
        f"- x: `{result.x.name}` in [{result.x.low:.4g}, {result.x.high:.4g}] "
        f"({len(result.xs)} values)",
    ]
    if result.y is not None:
        lines.append(
            f"- y: `{result.y.name}` in [{result.y.low:.4g}, {result.y.high:.4g}] "
            f"({len(result.ys)} values)"
        )
    lines += [
        f"- space `{result.space}`, property `{result.property_name}`, falsifier "
        f"`{result.method}`, {result.budget_per_cell} simulations per cell, seed {result.seed} "
        f"(cell seeds derived from (seed, cell index))",
        f"- {d['cells_violated']} of {d['cells']} cells violated; worst margin "
        f"{d['worst_margin']:.4g}; {d['simulations']} simulations in {result.seconds:.1f} s",
        "- a positive cell means the falsifier found nothing there, not that it is proven safe",
        *[f"- {n}" for n in notes],
        "",
    ]
    if result.y is None:
        lines += [f"| {result.x.name} | worst margin | violated |", "|---|---|---|"]
        for ix, xv in enumerate(result.xs):
            m = float(result.margins[0, ix])
            lines.append(
                f"| {_fmt(xv, result.x)} | {m:.4g} | {'yes' if result.violated[0, ix] else 'no'} |"
            )
    else:
        lines += [
            f"| {result.y.name} | safety ends at {result.x.name} ≈ (sign changes) | "
            f"{result.x.name} range violated |",
            "|---|---|---|",
        ]
        for row in result.boundary():
            crossings = ", ".join(_fmt(c, result.x) for c in row["crossings_x"]) or "none"
            bad = row["violated_x"]
            span = "none" if bad is None else f"{_fmt(bad[0], result.x)} … {_fmt(bad[1], result.x)}"
            lines.append(f"| {_fmt(row['y'], result.y)} | {crossings} | {span} |")
    return "\n".join(lines) + "\n"


def write_envelope(
    result: EnvelopeResult,
    out: Path,
    stem: str = "envelope",
    title: str = "",
    notes: Sequence[str] = (),
    overlay: Overlay | None = None,
) -> EnvelopeResult:
    """Write ``STEM.png``, ``STEM.csv``, ``STEM.md`` and ``STEM.json`` into ``out``.

    Returns ``result`` with those files (``files``: kind -> path).
    """
    from ..findings.plots import save_figure

    out.mkdir(parents=True, exist_ok=True)
    files = {kind: str(out / f"{stem}.{kind}") for kind in ("png", "csv", "md", "json")}
    result = replace(result, files=files)
    save_figure(envelope_figure(result, title, overlay), files["png"])
    atomic_write_text(Path(files["csv"]), envelope_csv(result))
    atomic_write_text(Path(files["md"]), envelope_markdown(result, title, notes))
    data = result.to_dict()
    data["title"], data["notes"] = title, list(notes)
    write_json(Path(files["json"]), data)
    return result


def progress_bar(total: int, unit: str = "cell") -> tuple[CellProgress | None, Callable[[], None]]:
    """A tqdm bar on stderr when it is a terminal: ``(update(done, total), close())``."""
    if not sys.stderr.isatty():
        return None, lambda: None
    from tqdm import tqdm

    bar = tqdm(total=total, unit=unit, file=sys.stderr, leave=False)

    def update(done: int, _total: int) -> None:
        bar.n = done
        bar.refresh()

    return update, bar.close
