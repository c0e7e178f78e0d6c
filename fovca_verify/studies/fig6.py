"""Fig. 6 (Sec. VI): the randomised Fig. 5 study, RMS turn rate and minimum distance per run.

:func:`reproduce_fig6` runs both laws over the same randomised encounters on the kernel, under
our reading of the paper and (for sensitivity) under other readings, and writes the boxplots
(PNG), one row per run (CSV), a claims table ``claims.md`` and ``summary.json``. The notes of
the claims table, our reading of what the paper leaves open, are the text template
``templates/fig6_notes.md`` filled with the run's numbers.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..engines.kernel import STATUS_NAMES, simulate_batch
from ..files import JSONObject, atomic_write_text
from ..model.law import baseline_2d, paper_law
from ..model.params import Params
from ..model.scenarios import FIG5_HALF_LENGTH, FIG5_STEPS, fig5_draw, fig5_encounter
from .tables import Claim, claims_markdown, csv_text, write_json

__all__ = [
    "FIG6_COLUMNS",
    "NOTES_TEMPLATE",
    "Fig6Result",
    "StudyRun",
    "fig6_notes",
    "reproduce_fig6",
]

NOTES_TEMPLATE = "templates/fig6_notes.md"
"""The notes of the claims table, relative to this package (package data)."""


def fig6_notes(**values: Any) -> list[str]:
    """The notes of the Fig. 6 claims table: :data:`NOTES_TEMPLATE` filled with ``values``.

    Parameters
    ----------
    **values
        The template's placeholders (named in its header comment), for ``str.format``.

    Returns
    -------
    list of str
        One string per ``- `` item of the template, its continuation lines joined by spaces.
    """
    text = resources.files(__package__).joinpath(NOTES_TEMPLATE).read_text(encoding="utf-8")
    notes: list[list[str]] = []
    for line in text.splitlines():
        if line.startswith("- "):
            notes.append([line[2:]])
        elif line.startswith("  ") and notes:
            notes[-1].append(line.strip())
    return [" ".join(parts).format(**values) for parts in notes]


@dataclass
class StudyRun:
    """Both laws over the same Fig. 5 encounters: per-run RMS turn rate and min distance."""

    rms_3d: np.ndarray
    rms_2d: np.ndarray
    dist_3d: np.ndarray
    dist_2d: np.ndarray
    status_3d: np.ndarray
    status_2d: np.ndarray

    def numbers(self, two_r: float) -> JSONObject:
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
    numbers: JSONObject
    readings: dict[str, JSONObject]
    """The same numbers under other readings of the paper (sensitivity; see notes)."""
    claims: list[Claim]
    notes: list[str]
    seconds: float
    files: dict[str, str] = field(default_factory=dict)

    @property
    def safe(self) -> bool:
        return self.numbers["below_2r_3d"] == 0

    def to_dict(self) -> JSONObject:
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

    @classmethod
    def from_dict(cls, data: JSONObject) -> Fig6Result:
        """The result of its JSON form (:meth:`to_dict`; the keys it does not name are the
        measured numbers)."""
        named = ("figure", "runs", "seed", "readings", "claims", "notes", "seconds", "files")
        return cls(
            runs=data["runs"], seed=data["seed"],
            numbers={k: v for k, v in data.items() if k not in named},
            readings=data["readings"], claims=[Claim(**c) for c in data["claims"]],
            notes=list(data["notes"]), seconds=data["seconds"], files=dict(data["files"]),
        )  # fmt: skip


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
    other: dict[str, JSONObject] = {}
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
    notes = fig6_notes(
        seed=seed, runs=runs, half_length=FIG5_HALF_LENGTH, steps=FIG5_STEPS, dt=params.dt,
        duration=FIG5_STEPS * params.dt, l_max=params.l_max, ratio_low=min(all_ratios),
        ratio_high=max(all_ratios),
    )  # fmt: skip
    files = {"png": str(out / "fig6.png"), "csv": str(out / "fig6.csv"),
             "claims": str(out / "claims.md"), "json": str(out / "summary.json")}  # fmt: skip
    rows = [
        [i, float(e), float(psi), float(h), float(study.rms_3d[i]), float(study.rms_2d[i]),
         float(study.dist_3d[i]), float(study.dist_2d[i]),
         STATUS_NAMES[int(study.status_3d[i])], STATUS_NAMES[int(study.status_2d[i])]]
        for i, (e, psi, h) in enumerate(draws)
    ]  # fmt: skip
    from ..findings.plots import save_figure

    atomic_write_text(Path(files["csv"]), csv_text(FIG6_COLUMNS, rows))
    save_figure(_fig6_figure(study, two_r, runs), files["png"])
    result = Fig6Result(runs, seed, numbers, other, claims, notes, 0.0, files)
    result.seconds = time.perf_counter() - start
    atomic_write_text(Path(files["claims"]), claims_markdown(
        f"Fig. 6: {runs} randomised encounters (seed {seed}), {result.seconds:.1f} s",
        claims, notes))  # fmt: skip
    write_json(Path(files["json"]), result.to_dict())
    return result


FIG6_COLUMNS = ("run", "e", "psi", "h", "rms_u_3d", "rms_u_2d", "min_distance_3d",
                "min_distance_2d", "status_3d", "status_2d")  # fmt: skip
