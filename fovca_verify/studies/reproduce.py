"""The paper's simulations (Sec. VI, Figs. 3, 4 and 6) and its guarantee mapped against its limits.

One function per figure; each writes PNG(s), the raw data as CSV, a claims table
``claims.md`` ("paper claims | we measured") and ``summary.json`` into its own folder, and
returns a small result dataclass with the measured numbers and the file paths:

* :func:`reproduce_fig3` — three two-aircraft encounters, 3D law (top row) and the 2D baseline
  of [12] (bottom row) from the same initial conditions;
* :func:`reproduce_fig4` — four aircraft;
* :func:`reproduce_fig6` — the randomised Fig. 5 study: RMS turn-rate command and minimum
  distance per run, for both laws, as boxplots;
* :func:`reproduce_envelopes` — the guarantee as envelope maps (time step x initial gap, yaw
  coefficient x initial gap, alpha_s x rho with Prop. 1's analytic boundary, fleet size).

Our readings of what the paper leaves open are stated in each claims table's notes.
"""

from __future__ import annotations

import csv
import io
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..campaigns.checkpoint import CellJournal, DirLock, check_journals
from ..campaigns.runner import Pool
from ..controller import Controller, baseline_2d, paper_law
from ..files import atomic_write_text, write_json
from ..kernel import STATUS_NAMES, simulate_batch
from ..params import Params, rho_boundary
from ..scenarios import (
    FIG5_HALF_LENGTH,
    FIG5_STEPS,
    Scenario,
    crossing,
    fig5_draw,
    fig5_encounter,
    head_on,
    ring,
)
from ..scenarios import above as above_scenario
from ..simulate import Trace, simulate
from .envelope import Axis, EnvelopeResult, parse_axis, progress_bar, run_envelope, write_envelope

FIGURES = ("fig3", "fig4", "fig6", "envelopes")


@dataclass(frozen=True)
class Claim:
    """One row of a claims table: what the paper says, what we measured, whether it agrees."""

    claim: str
    paper: str
    measured: str
    agrees: bool | None
    """True / False; None when the paper gives no number to compare with."""


def claims_markdown(title: str, claims: Sequence[Claim], notes: Sequence[str]) -> str:
    """The "paper claims | we measured" table with its notes."""
    verdict = {True: "yes", False: "**no**", None: "—"}
    lines = [
        f"# {title}",
        "",
        "| claim | paper claims | we measured | agrees |",
        "|---|---|---|---|",
        *[f"| {c.claim} | {c.paper} | {c.measured} | {verdict[c.agrees]} |" for c in claims],
        "",
        "Notes (our reading of what the paper leaves open, and why results may differ):",
        "",
        *[f"- {n}" for n in notes],
    ]
    return "\n".join(lines) + "\n"


def _csv(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([repr(v) if isinstance(v, float) else v for v in row])
    return buffer.getvalue()


def _write_json(path: Path, data: dict[str, Any]) -> None:
    write_json(path, data, default=str)


# -- Figs. 3 and 4: trajectories ---------------------------------------------------------------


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

    def to_dict(self) -> dict[str, Any]:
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
    return _csv(header, [[getattr(r, h) for h in header] for r in rows])


TRAJECTORY_NOTES = [
    "The paper gives neither the initial states nor the track lengths of Figs. 3 and 4; the "
    "encounters drawn are ours (named in each row and in `reproduce.fig3_encounters` / "
    "`fig4_encounter`).",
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
    _write_json(Path(files["json"]), result.to_dict())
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
    _write_json(Path(files["json"]), result.to_dict())
    return result


# -- Fig. 6: the randomised study ---------------------------------------------------------------


@dataclass
class StudyRun:
    """Both laws over the same Fig. 5 encounters: per-run RMS turn rate and min distance."""

    rms_3d: np.ndarray
    rms_2d: np.ndarray
    dist_3d: np.ndarray
    dist_2d: np.ndarray
    status_3d: np.ndarray
    status_2d: np.ndarray

    def numbers(self, two_r: float) -> dict[str, Any]:
        m3, m2 = float(np.median(self.rms_3d)), float(np.median(self.rms_2d))
        return {
            "median_rms_3d": m3,
            "median_rms_2d": m2,
            "ratio_2d_over_3d": m2 / m3 if m3 > 0 else math.inf,
            "mean_rms_3d": float(np.mean(self.rms_3d)),
            "mean_rms_2d": float(np.mean(self.rms_2d)),
            "runs_3d_turns_more": int(np.sum(self.rms_3d > self.rms_2d)),
            "below_2r_3d": int(np.sum(self.dist_3d < two_r)),
            "below_2r_2d": int(np.sum(self.dist_2d < two_r)),
            "min_distance_3d": float(np.min(self.dist_3d)),
            "min_distance_2d": float(np.min(self.dist_2d)),
            "not_ok_3d": int(np.sum(self.status_3d != 0)),
            "not_ok_2d": int(np.sum(self.status_2d != 0)),
        }


def _study(draws: np.ndarray, params: Params, reading: str = "ours") -> StudyRun:
    """Run the Fig. 5 encounters of ``draws`` (rows e, psi, h) with both laws on the kernel.

    ``reading``: ``ours`` (README / ``scenarios.fig5_encounter``); ``planar-2d`` — the 2D
    baseline senses in the plane (heights ignored: its horizontal motion is then that of the
    ``h = 0`` encounter, and its 3D distance ``sqrt(d_xy^2 + h^2)`` since it holds height);
    ``far-destination`` — each destination 1000 further along its track (no arrival).
    """

    def batch(h_zero: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        scs = [fig5_encounter(e, psi, 0.0 if h_zero else h, params) for e, psi, h in draws]
        q0 = np.array([s.q0 for s in scs])
        dest = np.array([s.dest for s in scs])
        if reading == "far-destination":
            along = dest - q0
            along /= np.linalg.norm(along, axis=-1, keepdims=True)
            dest = dest + 1000.0 * along
        return q0, np.array([s.theta0 for s in scs]), dest

    q0, theta0, dest = batch(False)
    r3 = simulate_batch(q0, theta0, dest, FIG5_STEPS, params, paper_law, monitor=False)
    if reading == "planar-2d":
        q0, theta0, dest = batch(True)
    r2 = simulate_batch(q0, theta0, dest, FIG5_STEPS, params, baseline_2d, monitor=False)
    d2 = r2.min_gap + 2 * params.r
    if reading == "planar-2d":
        d2 = np.sqrt(d2**2 + draws[:, 2] ** 2)
    return StudyRun(r3.rms_u, r2.rms_u, r3.min_gap + 2 * params.r, d2, r3.status, r2.status)


@dataclass
class Fig6Result:
    """Fig. 6 (Sec. VI): the measured numbers of the randomised study and the files written."""

    runs: int
    seed: int
    numbers: dict[str, Any]
    readings: dict[str, dict[str, Any]]
    """The same numbers under other readings of the paper (sensitivity; see notes)."""
    claims: list[Claim]
    notes: list[str]
    seconds: float
    files: dict[str, str] = field(default_factory=dict)

    @property
    def safe(self) -> bool:
        return self.numbers["below_2r_3d"] == 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "figure": "fig6",
            "runs": self.runs,
            "seed": self.seed,
            **self.numbers,
            "readings": self.readings,
            "claims": [asdict(c) for c in self.claims],
            "notes": self.notes,
            "seconds": self.seconds,
            "files": dict(self.files),
        }


def _fig6_figure(study: StudyRun, two_r: float, runs: int) -> Any:
    import matplotlib.pyplot as plt

    from ..findings import plots  # noqa: F401

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 5), constrained_layout=True)
    left.boxplot([study.rms_2d, study.rms_3d], tick_labels=["2D [12]", "3D"])
    left.set(title="RMS turn-rate command per run", ylabel="RMS u (rad/s)")
    right.boxplot([study.dist_2d, study.dist_3d], tick_labels=["2D [12]", "3D"])
    right.axhline(two_r, color="red", ls="--", label=f"2r = {two_r:g} (collision)")
    right.set(title="minimum centre distance per run", ylabel="distance", ylim=(0, None))
    right.legend(loc="lower right", fontsize=8)
    fig.suptitle(f"Fig. 6: {runs} randomised Fig. 5 encounters")
    return fig


def reproduce_fig6(out: Path, runs: int = 1000, seed: int = 0, params: Params = Params(),
                   readings: bool = True) -> Fig6Result:  # fmt: skip
    """Fig. 6 (Sec. VI): ``runs`` randomised Fig. 5 encounters with both laws.

    Encounter ``i`` is ``fig5_draw(seed, i)`` (``e ~ 12(U-0.5)``, ``psi ~ 1.6 pi (U-0.5)``,
    ``h ~ 8r(U-0.5)``). Per run: the RMS turn-rate command over the whole run and both
    aircraft, and the minimum centre distance (taken along each step). ``readings`` adds the
    same numbers under two other readings of the paper (see :func:`_study`).
    """
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    two_r = 2 * params.r
    draws = np.array([fig5_draw(seed, i, params) for i in range(runs)]).reshape(runs, 3)
    study = _study(draws, params)
    numbers = study.numbers(two_r)
    other: dict[str, dict[str, Any]] = {}
    if readings:
        for name in ("planar-2d", "far-destination"):
            other[name] = _study(draws, params, name).numbers(two_r)
        k1 = params.replace(k_yaw=1.0)
        alt = _study(draws, k1)
        other["3d-k_yaw=1"] = alt.numbers(two_r)
    ratio = numbers["ratio_2d_over_3d"]
    claims = [
        Claim("median RMS turn rate, 3D / 2D", "-", f"{numbers['median_rms_3d']:.4g} / "
              f"{numbers['median_rms_2d']:.4g} rad/s", None),
        Claim("ratio of medians 2D / 3D", "about 3 (\"3 times smaller median\")",
              f"{ratio:.3g}", bool(2.0 <= ratio <= 4.0)),
        Claim("3D sometimes turns more than 2D", "sometimes",
              f"{numbers['runs_3d_turns_more']} of {runs} runs", numbers["runs_3d_turns_more"] > 0),
        Claim("runs below 2r, 3D law", "none", str(numbers["below_2r_3d"]),
              numbers["below_2r_3d"] == 0),
        Claim("runs below 2r, 2D baseline", "(not stated)", str(numbers["below_2r_2d"]), None),
        Claim("smallest min distance, 3D / 2D", f"above 2r = {two_r:g}",
              f"{numbers['min_distance_3d']:.4g} / {numbers['min_distance_2d']:.4g}",
              numbers["min_distance_3d"] > two_r),
    ]  # fmt: skip
    for name, nums in other.items():
        claims.append(Claim(
            f"ratio 2D / 3D under reading `{name}`", "about 3",
            f"{nums['ratio_2d_over_3d']:.3g} (medians {nums['median_rms_3d']:.4g} / "
            f"{nums['median_rms_2d']:.4g}; below 2r: 3D {nums['below_2r_3d']}, "
            f"2D {nums['below_2r_2d']})",
            bool(2.0 <= nums["ratio_2d_over_3d"] <= 4.0),
        ))  # fmt: skip
    all_ratios = [ratio] + [v["ratio_2d_over_3d"] for v in other.values()]
    notes = [
        f"Encounters: `fig5_draw(seed={seed}, i)` for i < {runs}; geometry as in "
        "`scenarios.fig5_encounter`: aircraft 0 on the x axis, aircraft 1 the opposite way on a "
        "track turned by psi about (0, e, h); both start "
        f"{FIG5_HALF_LENGTH:g} before their reference point and aim at a destination "
        f'{FIG5_HALF_LENGTH:g} beyond it at their own height ("stay at their initial height '
        'and follow their track" read as a destination point on the track, not a '
        f"track-following field); {FIG5_STEPS} steps of {params.dt:g} s "
        f"({FIG5_STEPS * params.dt:g} s). The paper gives neither track length nor duration.",
        "RMS turn rate: over all steps and both aircraft of a run (kernel `rms_u`); the "
        "minimum distance is the centre distance, taken along each step's segment.",
        "2D baseline [12]: navigation field alone steers, yaw-avoidance `-pi v_plus / d_ij` "
        "(k = 1, as published), eq. 11 speed, height held (l = 0), same 3D camera sensing "
        "(3D range d_ij). The paper does not say how its 2D runs handle height; reading "
        "`planar-2d` lets the baseline ignore height altogether.",
        "Readings checked for sensitivity: `planar-2d` (baseline senses horizontal range only), "
        "`far-destination` (destinations 1000 further: no arrival manoeuvre inside the run), "
        "`3d-k_yaw=1` (3D law with the earlier work's yaw coefficient, to see whether eq. 15's "
        "factor 2 drives the comparison).",
        "Why the ratio can differ from the paper's 3: both laws share eq. 15's structure, and "
        "during an encounter the commanded turn is the difference of two large opposing terms, "
        "the yaw-avoidance sum (same weights beta_a beta_d and 1/d_ij in both laws; the 3D law "
        "with twice the coefficient) and the heading term K_a (1 - w)(theta_t - theta) pulling "
        "back toward the destination. The 3D law differs only in theta_t (eq. 6 adds the "
        "avoidance gradient) and in a climb of at most l_sat = v sin(alpha_s - pi/2 - rho) "
        f"= {params.l_max:.3g} at full speed, i.e. a few units of vertical separation over an "
        "encounter, which shortens but does not remove the time at full avoidance weight "
        "(R_a = 4, R_s = 20 are 3D ranges). A 3x smaller median would need a different "
        "baseline (other gains or ranges in [12], or planar collision spheres) or another "
        f"scenario than the one we read; across the readings checked the ratio ranges "
        f"{min(all_ratios):.3g} to {max(all_ratios):.3g}.",
        "Not tuned: every number above is at the Sec. VI parameters.",
    ]
    files = {"png": str(out / "fig6.png"), "csv": str(out / "fig6.csv"),
             "claims": str(out / "claims.md"), "json": str(out / "summary.json")}  # fmt: skip
    rows = [
        [i, float(e), float(psi), float(h), float(study.rms_3d[i]), float(study.rms_2d[i]),
         float(study.dist_3d[i]), float(study.dist_2d[i]),
         STATUS_NAMES[int(study.status_3d[i])], STATUS_NAMES[int(study.status_2d[i])]]
        for i, (e, psi, h) in enumerate(draws)
    ]  # fmt: skip
    from ..findings.plots import save_figure

    atomic_write_text(Path(files["csv"]), _csv(FIG6_COLUMNS, rows))
    save_figure(_fig6_figure(study, two_r, runs), files["png"])
    result = Fig6Result(runs, seed, numbers, other, claims, notes, 0.0, files)
    result.seconds = time.perf_counter() - start
    atomic_write_text(Path(files["claims"]), claims_markdown(
        f"Fig. 6: {runs} randomised encounters (seed {seed}), {result.seconds:.1f} s",
        claims, notes))  # fmt: skip
    _write_json(Path(files["json"]), result.to_dict())
    return result


FIG6_COLUMNS = ("run", "e", "psi", "h", "rms_u_3d", "rms_u_2d", "min_distance_3d",
                "min_distance_2d", "status_3d", "status_2d")  # fmt: skip


# -- the guarantee against its limits: envelope maps --------------------------------------------


def prop1_boundary(alpha_s: np.ndarray) -> np.ndarray:
    """Prop. 1's exact boundary ``rho* = a - asin(tan a)``, ``a = alpha_s - pi/2`` (radians).

    Below ``rho*`` a mutually blind pair can close in (``l_sat > v tan a``); defined for
    ``0 < a <= pi/4``, beyond which every ``rho`` is safe (NaN there and for ``a <= 0``).
    """
    alpha = np.asarray(alpha_s, dtype=float)
    lows = [b[0] if (b := rho_boundary(float(x))) else np.nan for x in alpha.ravel()]
    return np.asarray(lows, dtype=float).reshape(alpha.shape)


def _prop1_overlay(ax: Any, result: EnvelopeResult) -> None:
    alpha = np.linspace(result.x.low, result.x.high, 400)
    rho = prop1_boundary(alpha)
    ax.plot(np.degrees(alpha), np.degrees(rho), "m--", lw=2,
            label="Prop. 1 exact: rho* = a - asin(tan a)")  # fmt: skip
    ax.plot(np.degrees(alpha), np.degrees(alpha - math.pi / 2), "g:", lw=1.5,
            label="rho = alpha_s - pi/2 (l_sat = 0)")  # fmt: skip
    ax.axhline(0.0, color="orange", ls=":", lw=1.5, label="rho = 0 (paper's hypothesis)")
    ax.axvline(90.0, color="grey", ls=":", lw=1)


@dataclass(frozen=True)
class EnvelopeSpec:
    """One map of :func:`reproduce_envelopes`."""

    stem: str
    title: str
    x: str
    y: str | None
    property_name: str
    notes: tuple[str, ...] = ()
    grid: tuple[int, int] = (10, 10)
    overlay: Callable[[Any, EnvelopeResult], None] | None = None


ENVELOPES: tuple[EnvelopeSpec, ...] = (
    EnvelopeSpec(
        "dt-vs-gap", "Time step against initial gap (pair space, separation)",
        "dt=0.02:1.0", "min-gap=0.25:4", "separation",
        ("The proofs are in continuous time; the paper simulated dt = 0.05 s.",
         "Horizon held at 50 s: a cell runs ceil(1000 * 0.05 / dt) steps.",
         "The separation margin of a cell cannot exceed its min-gap (the run starts there)."),
        grid=(12, 10),
    ),
    EnvelopeSpec(
        "k_yaw-vs-gap", "Yaw-avoidance coefficient k against initial gap (pair, separation)",
        "k_yaw=0:2.5", "min-gap=0.25:4", "separation",
        ("Eq. 15 prints k = 2 (`-2 pi v_max / d_ij`); [12] used k = 1; Prop. 2 needs k >= 2.",
         "At k = 0 a fully weighted encounter does not turn at all (eq. 15's heading term has "
         "weight 1 - max_j beta_a beta_d = 0)."),
        grid=(11, 10),
    ),
    EnvelopeSpec(
        "alpha_s-vs-rho-blind", "alpha_s against rho (pair space, blind-approach = Prop. 1)",
        "alpha_s=85deg:150deg", "rho=-25deg:20deg", "blind-approach",
        ("Dashed magenta: Prop. 1's exact boundary rho* = a - asin(tan a), a = alpha_s - pi/2 "
         "(`fovca prove`, P1-boundary); every rho is safe for alpha_s >= 135 deg.",
         "Paper's hypotheses: alpha_s > 90 deg and 0 < rho < alpha_s - 90 deg (between the "
         "orange and green lines).", "Axes shown in degrees; CSV in radians."),
        grid=(14, 10),
        overlay=_prop1_overlay,
    ),
    EnvelopeSpec(
        "alpha_s-vs-rho-separation", "alpha_s against rho (pair space, separation)",
        "alpha_s=85deg:150deg", "rho=-25deg:20deg", "separation",
        ("Same grid as the blind-approach map; a blind approach need not end in contact.",
         "Axes shown in degrees; CSV in radians."),
        grid=(14, 10),
        overlay=_prop1_overlay,
    ),
    EnvelopeSpec(
        "fleet", "Fleet size (swarm space, separation)", "fleet=2:12", None, "separation",
        ("Props. 1-2 are pairwise: nothing is proven for three or more aircraft.",
         "Swarm space: N aircraft in a 40 x 40 x 8 box, initial gaps >= 1, free headings, "
         "each bound for its own point in the box, 1000 steps."),
        grid=(11, 1),
    ),
)  # fmt: skip


@dataclass
class EnvelopesResult:
    """The maps of :func:`reproduce_envelopes` by stem, and the files written."""

    maps: dict[str, EnvelopeResult]
    seconds: float
    files: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "figure": "envelopes",
            "maps": {k: v.to_dict() for k, v in self.maps.items()},
            "seconds": self.seconds,
            "files": dict(self.files),
        }


def reproduce_envelopes(
    out: Path,
    grid: tuple[int, int] | None = None,
    budget_per_cell: int = 200,
    seed: int = 0,
    params: Params = Params(),
    only: Sequence[str] | None = None,
    show_progress: bool = True,
    pool: Pool | None = None,
    resume: bool = False,
) -> EnvelopesResult:
    """The paper's guarantee against its own limits (Props. 1-2, Sec. VI), as envelope maps.

    Time step x initial gap, yaw coefficient x initial gap, alpha_s x rho (Prop. 1, with the
    analytic boundary drawn over it; and separation), and a fleet-size sweep. ``grid``
    overrides every map's grid (a 1D sweep uses its first number); ``only`` picks maps by stem.
    The cells run on ``pool`` (see :func:`~fovca_verify.studies.envelope.run_envelope`); ``out`` is
    locked while they run, each map journals its finished cells (``<stem>.cells.json``), and
    ``resume`` takes those instead of running them again.
    """
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    with DirLock(out):
        chosen = [spec for spec in ENVELOPES if only is None or spec.stem in only]
        check_journals(out, [spec.stem for spec in chosen], resume)
        maps: dict[str, EnvelopeResult] = {}
        summary_lines = ["# The guarantee against its limits: envelope maps", ""]
        for spec in chosen:
            x: Axis = parse_axis(spec.x, "--x", params)
            y = parse_axis(spec.y, "--y", params) if spec.y else None
            g = grid if grid is not None else spec.grid
            cells = (g[0], g[1] if y is not None else 1)
            update, close = progress_bar(cells[0] * cells[1]) if show_progress else (None, None)
            try:
                result = run_envelope(x, y, cells, property_name=spec.property_name,
                                      budget_per_cell=budget_per_cell, seed=seed, base=params,
                                      progress=update, pool=pool,
                                      journal=CellJournal(out, spec.stem, resume))  # fmt: skip
            finally:
                if close is not None:
                    close()
            result = write_envelope(result, out, spec.stem, spec.title, spec.notes, spec.overlay)
            maps[spec.stem] = result
            d = result.to_dict()
            summary_lines += [
                f"## {spec.title}",
                "",
                f"`{spec.stem}.png`: {d['cells_violated']} of {d['cells']} cells violated, worst "
                f"margin {d['worst_margin']:.4g}; details in `{spec.stem}.md`.",
                "",
            ]
        files = {"summary_md": str(out / "envelopes.md"), "json": str(out / "summary.json")}
        result_all = EnvelopesResult(maps, time.perf_counter() - start, files)
        atomic_write_text(Path(files["summary_md"]), "\n".join(summary_lines))
        _write_json(Path(files["json"]), result_all.to_dict())
        return result_all
