"""Figs. 3 and 4 (Sec. VI): two and four aircraft, the 3D law against the 2D baseline.

Each function writes the top views (PNG, path coloured by height), a side figure (separation
and height over time), the rows as CSV, a claims table ``claims.md`` ("paper claims | we
measured") and ``summary.json`` into its folder, and returns a :class:`TrajectoryResult`:

* :func:`reproduce_fig3` — three two-aircraft encounters, 3D law (top row) and the 2D baseline
  of [12] (bottom row) from the same initial conditions;
* :func:`reproduce_fig4` — four aircraft.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..engines.reference import Trace, simulate
from ..files import JSONObject, atomic_write_text
from ..model.law import Controller, baseline_2d, paper_law
from ..model.params import Params
from ..model.scenarios import Scenario, crossing, head_on, ring
from ..model.scenarios import above as above_scenario
from .tables import Claim, claims_markdown, csv_text, write_json

__all__ = [
    "TRAJECTORY_NOTES",
    "RunRow",
    "TrajectoryResult",
    "fig3_encounters",
    "fig4_encounter",
    "reproduce_fig3",
    "reproduce_fig4",
]


@dataclass
class RunRow:
    """One rollout of a trajectory figure."""

    encounter: str
    law: str
    min_distance: float
    min_distance_time: float
    rms_turn_rate: float
    max_abs_turn_rate: float
    max_abs_height_change: float
    status: str


@dataclass
class TrajectoryResult:
    """Fig. 3 or Fig. 4: one row per (encounter, law), the claims and the files written."""

    figure: str
    rows: list[RunRow]
    claims: list[Claim]
    seconds: float
    files: dict[str, str] = field(default_factory=dict)

    @property
    def safe(self) -> bool:
        """No rollout of the 3D law came below 2r."""
        return all(c.agrees is not False for c in self.claims)

    def to_dict(self) -> JSONObject:
        return {
            "figure": self.figure,
            "rows": [asdict(r) for r in self.rows],
            "claims": [asdict(c) for c in self.claims],
            "seconds": self.seconds,
            "files": dict(self.files),
        }


def fig3_encounters(params: Params = Params()) -> list[Scenario]:
    """The three encounters we draw for Fig. 3 (the paper does not give its initial states).

    (a) head-on at one height, 60 apart; (b) tracks crossing at right angles, both 30 from the
    crossing; (c) head-on with aircraft 1 one unit higher (less than 2r: a collision course
    that the 3D law can resolve vertically). 2400 steps (120 s) each.
    """
    return [head_on(params), crossing(params), above_scenario(params)]


def fig4_encounter(params: Params = Params()) -> Scenario:
    """Fig. 4's four aircraft, our choice: ``ring(4)``, each bound for the opposite point of a
    circle of radius 30, so all four meet in the centre at once (2400 steps)."""
    return ring(4, params)


def _row(trace: Trace, encounter: str, law: str) -> RunRow:
    s = trace.summary()
    dz = np.abs(trace.q[:, :, 2] - trace.q[0, :, 2])
    return RunRow(
        encounter=encounter,
        law=law,
        min_distance=s.min_separation,
        min_distance_time=s.min_separation_time,
        rms_turn_rate=s.rms_turn_rate,
        max_abs_turn_rate=float(np.max(np.abs(trace.u))) if trace.u.size else 0.0,
        max_abs_height_change=float(dz.max()),
        status=s.status,
    )


def _draw_top(ax: Any, trace: Trace, title: str, norm: Any) -> Any:
    """Top view, the path coloured by height; start dots, closest approach marked."""
    s = trace.summary()
    k = min(round(s.min_separation_time / trace.params.dt), trace.q.shape[0] - 1)
    mappable = None
    for a in range(trace.q.shape[1]):
        path = trace.q[:, a]
        ax.plot(path[:, 0], path[:, 1], color="0.8", lw=0.6, zorder=1)
        mappable = ax.scatter(path[::10, 0], path[::10, 1], c=path[::10, 2], cmap="viridis",
                              norm=norm, s=3, zorder=2)  # fmt: skip
        ax.plot(*path[0, :2], "o", color=f"C{a}", ms=5, zorder=3)
        ax.annotate(str(a), path[0, :2], textcoords="offset points", xytext=(4, 4), fontsize=8)
    for a in s.pair:
        ax.plot(*trace.q[k, a, :2], "x", color="k", ms=7, zorder=4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"{title}\nmin distance {s.min_separation:.3g} (2r = {2 * trace.params.r:g}), "
                 f"RMS u {s.rms_turn_rate:.3g}", fontsize=9)  # fmt: skip
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return mappable


def _trajectory_figure(traces: list[list[Trace]], titles: list[list[str]], suptitle: str) -> Any:
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    from ..findings import plots  # noqa: F401  (Agg backend)

    heights = np.concatenate([t.q[:, :, 2].ravel() for row in traces for t in row])
    low, high = float(heights.min()), float(heights.max())
    if high - low < 1e-6:
        low, high = low - 1.0, high + 1.0
    norm = Normalize(low, high)
    rows, cols = len(traces), len(traces[0])
    fig, axes = plt.subplots(rows, cols, figsize=(5 * cols + 1, 4.6 * rows), squeeze=False,
                             constrained_layout=True)  # fmt: skip
    mappable = None
    for r, row in enumerate(traces):
        for c, trace in enumerate(row):
            mappable = _draw_top(axes[r][c], trace, titles[r][c], norm)
    if mappable is not None:
        fig.colorbar(mappable, ax=axes, label="height z", shrink=0.8)
    fig.suptitle(suptitle)
    return fig


def _side_figure(traces: list[Trace], titles: list[str]) -> Any:
    """Separation over time and height over time for each trace (the 3D side information)."""
    import matplotlib.pyplot as plt

    from ..findings import plots  # noqa: F401

    fig, axes = plt.subplots(2, len(traces), figsize=(5 * len(traces), 6.5), squeeze=False,
                             constrained_layout=True)  # fmt: skip
    for c, trace in enumerate(traces):
        i, j = np.triu_indices(trace.q.shape[1], k=1)
        distance = np.linalg.norm(trace.q[:, j] - trace.q[:, i], axis=-1)
        axes[0][c].plot(trace.times, distance, lw=1)
        axes[0][c].axhline(2 * trace.params.r, color="red", ls="--", label="2r")
        axes[0][c].set(title=titles[c], xlabel="time", ylabel="centre distance", ylim=(0, None))
        axes[0][c].legend(fontsize=8)
        axes[1][c].plot(trace.times, trace.q[:, :, 2], lw=1)
        axes[1][c].set(xlabel="time", ylabel="height z")
    return fig


def _trajectory_claims(rows: list[RunRow], two_r: float, what: str) -> list[Claim]:
    claims = []
    for law in ("paper", "baseline2d"):
        mine = [r for r in rows if r.law == law]
        if not mine:
            continue
        worst = min(mine, key=lambda r: r.min_distance)
        label = "3D law" if law == "paper" else "2D baseline [12]"
        claims.append(
            Claim(
                f"{label}: no collision in {what}",
                "trajectories drawn without collision" if law == "paper" else "(drawn)",
                f"min distance {worst.min_distance:.3g} ({worst.encounter}); 2r = {two_r:g}",
                worst.min_distance > two_r if law == "paper" else None,
            )
        )
    return claims


def _trajectory_csv(rows: list[RunRow]) -> str:
    header = list(RunRow.__dataclass_fields__)
    return csv_text(header, [[getattr(r, h) for h in header] for r in rows])


TRAJECTORY_NOTES = [
    "The paper gives neither the initial states nor the track lengths of Figs. 3 and 4; the "
    "encounters drawn are ours (named in each row and in `fig3_encounters` / `fig4_encounter` "
    "of `fovca_verify.studies.fig34`).",
    "The 2D baseline of [12] is read as: navigation field alone steers (eq. 6 without the "
    "avoidance sum), yaw-avoidance term `-pi v_plus / d_ij` as published (k = 1), eq. 11 for "
    "the speed, height held (l = 0), and the same 3D camera model for sensing.",
    "All runs at the Sec. VI parameters, dt = 0.05 s, on the generic engine (forward Euler, "
    "closest approach taken along each step).",
]


def reproduce_fig3(out: Path, params: Params = Params()) -> TrajectoryResult:
    """Fig. 3 (Sec. VI): three two-aircraft encounters, 3D law (top) and 2D baseline (bottom)."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    encounters = fig3_encounters(params)
    laws: list[tuple[str, Controller]] = [("paper", paper_law), ("baseline2d", baseline_2d)]
    traces = [[simulate(s, law) for s in encounters] for _, law in laws]
    rows = [_row(t, s.name, name) for (name, _), row in zip(laws, traces, strict=True)
            for t, s in zip(row, encounters, strict=True)]  # fmt: skip
    titles = [[f"({chr(97 + 3 * r + c)}) {s.name}, {label}" for c, s in enumerate(encounters)]
              for r, label in enumerate(["3D law", "2D baseline [12]"])]  # fmt: skip
    from ..findings.plots import save_figure

    files = {"png": str(out / "fig3.png"), "side_png": str(out / "fig3-side.png"),
             "csv": str(out / "fig3.csv"), "claims": str(out / "claims.md"),
             "json": str(out / "summary.json")}  # fmt: skip
    save_figure(_trajectory_figure(traces, titles, "Fig. 3: top views, colour = height"),
                files["png"])  # fmt: skip
    save_figure(_side_figure([t for row in traces for t in row],
                             [t for row in titles for t in row]), files["side_png"])  # fmt: skip
    claims = _trajectory_claims(rows, 2 * params.r, "the three encounters")
    for enc in encounters:
        p3 = next(r for r in rows if r.encounter == enc.name and r.law == "paper")
        p2 = next(r for r in rows if r.encounter == enc.name and r.law == "baseline2d")
        claims.append(Claim(
            f"{enc.name}: RMS turn rate 3D vs 2D",
            "3D turns less on average (Sec. VI)",
            f"{p3.rms_turn_rate:.3g} vs {p2.rms_turn_rate:.3g}; 3D climbs up to "
            f"{p3.max_abs_height_change:.3g}",
            None,
        ))  # fmt: skip
    result = TrajectoryResult("fig3", rows, claims, time.perf_counter() - start, files)
    atomic_write_text(Path(files["csv"]), _trajectory_csv(rows))
    atomic_write_text(
        Path(files["claims"]),
        claims_markdown("Fig. 3: two-aircraft encounters", claims, TRAJECTORY_NOTES),
    )
    write_json(Path(files["json"]), result.to_dict())
    return result


def reproduce_fig4(out: Path, params: Params = Params()) -> TrajectoryResult:
    """Fig. 4 (Sec. VI): four aircraft with the 3D law (and the 2D baseline beside it)."""
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    scenario = fig4_encounter(params)
    traces = [simulate(scenario, paper_law), simulate(scenario, baseline_2d)]
    rows = [_row(traces[0], scenario.name, "paper"), _row(traces[1], scenario.name, "baseline2d")]
    titles = [f"{scenario.name}, 3D law", f"{scenario.name}, 2D baseline [12]"]
    from ..findings.plots import save_figure

    files = {"png": str(out / "fig4.png"), "side_png": str(out / "fig4-side.png"),
             "csv": str(out / "fig4.csv"), "claims": str(out / "claims.md"),
             "json": str(out / "summary.json")}  # fmt: skip
    save_figure(_trajectory_figure([traces], [titles], "Fig. 4: four aircraft, colour = height"),
                files["png"])  # fmt: skip
    save_figure(_side_figure(traces, titles), files["side_png"])
    claims = _trajectory_claims(rows, 2 * params.r, "the four-aircraft ring")
    result = TrajectoryResult("fig4", rows, claims, time.perf_counter() - start, files)
    atomic_write_text(Path(files["csv"]), _trajectory_csv(rows))
    notes = [
        *TRAJECTORY_NOTES,
        "ring(4) is perfectly symmetric (same height, same speed); Props. 1-2 are pairwise, "
        "so the paper proves nothing for four aircraft: this figure is an example only.",
    ]
    atomic_write_text(
        Path(files["claims"]), claims_markdown("Fig. 4: four aircraft", claims, notes)
    )
    write_json(Path(files["json"]), result.to_dict())
    return result
