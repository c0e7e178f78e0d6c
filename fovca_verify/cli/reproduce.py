"""``fovca reproduce``: the paper's simulations (Sec. VI), its guarantee as envelope maps, and
where it ends beyond the ideal world (one sweep per world knob)."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from typing import Any

from ..campaigns.checkpoint import check_journals
from ..model.law import PaperLaw
from ..model.params import Params
from ..search.spaces import SearchSpace
from ..studies.envelope.maps import ENVELOPES, reproduce_envelopes
from ..studies.envelope.study import cell_space
from ..studies.fig6 import reproduce_fig6
from ..studies.fig34 import reproduce_fig3, reproduce_fig4
from ..studies.robustness.study import ROBUSTNESS, reproduce_robustness
from .common import (
    MAX_BUDGET,
    MAX_RUNS,
    InputError,
    add_control_points_option,
    add_deprecated,
    add_executor_options,
    add_json_option,
    add_out_option,
    add_requirement_options,
    add_seed_option,
    chosen_requirement,
    count,
    make_pool,
    print_json,
)
from .envelope import BUDGET_PER_CELL_HELP, add_grid_option, parse_grid
from .fuzz import add_resume_option, output_dir, writable_dir
from .verify import BUDGET_PER_PROBE_HELP

__all__ = [
    "CHOICES",
    "HELP",
    "NAME",
    "RESUMABLE",
    "add_arguments",
    "run",
]

NAME = "reproduce"
HELP = (
    "re-run the paper's Figs. 3, 4 and 6, the envelope maps and the robustness verdicts; write "
    "PNG, CSV and claims"
)

CHOICES = ("fig3", "fig4", "fig6", "envelopes", "robustness", "all")
RESUMABLE = ("envelopes", "robustness", "all")

_WHAT = {
    "fig3": "Fig. 3: head-on and crossing trajectories, 3D law and 2D baseline",
    "fig4": "Fig. 4: the four-aircraft encounter",
    "fig6": "Fig. 6: random encounters, the turn-rate ratio 2D/3D and the closest distances",
    "envelopes": "the guarantee as envelope maps (resumable)",
    "robustness": "where the guarantee ends: a verdict per world knob and property (boundary, "
    "tight, vacuous, start-set or no violation found), a boundary search where it is searched "
    "(resumable)",
    "all": "fig3, fig4, fig6 and envelopes, each in its own folder of --out (robustness runs "
    "on its own)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    figures = parser.add_subparsers(dest="figure", required=True, metavar="FIGURE")
    for name in CHOICES:
        figure = figures.add_parser(name, help=_WHAT[name], description=_WHAT[name],
                                    formatter_class=parser.formatter_class)  # fmt: skip
        _add_figure_arguments(figure, name)


def _add_figure_arguments(parser: argparse.ArgumentParser, figure: str) -> None:
    """The options of one figure (``run`` reads only those of the figures it makes)."""
    resumes = figure in RESUMABLE
    add_out_option(parser, resumes=resumes)
    if resumes:
        add_resume_option(
            parser, "the robustness verdicts" if figure == "robustness" else "the envelope maps"
        )
    else:  # taken only to say that this figure does not resume
        parser.add_argument("--resume", metavar="DIR", help=argparse.SUPPRESS)
    if figure in ("fig6", "all"):
        parser.add_argument("--encounters", type=count(MAX_RUNS), default=1000, metavar="N",
                            help="random encounters; Fig. 6's")  # fmt: skip
        add_deprecated(parser, "--runs", "--encounters", "encounters", type=count(MAX_RUNS))
    if figure in ("fig6", *RESUMABLE):
        add_seed_option(parser)
    if figure == "robustness":
        parser.add_argument("--budget-per-probe", type=count(MAX_BUDGET), default=2000,
                            metavar="N", help=f"{BUDGET_PER_PROBE_HELP} (after the witnesses "
                            "of harsher values)")  # fmt: skip
        for flag, most, default, metavar, text in (
            ("--probes", 30, 6, "N", "halvings of each boundary search after its two ends"),
            ("--triage", 20, 2, "K", "violations triaged per row (the worst first)"),
        ):
            parser.add_argument(flag, type=count(most), default=default, metavar=metavar,
                                help=text)  # fmt: skip
        add_control_points_option(parser, 2)
        add_requirement_options(parser, "each knob's boundary search is on its robustness, "
                                "instead of the built-in properties' rows")  # fmt: skip
        knobs = sorted({s.knob for s in ROBUSTNESS})
        parser.add_argument("--knob", action="append", choices=knobs, metavar="KNOB",
                            help=f"only this world knob; one of {', '.join(knobs)}; "
                                 "repeatable (default: every knob)")  # fmt: skip
    elif resumes:
        add_grid_option(parser, None, "per map, about 12x10; a grid given is every map's")
    if resumes and figure != "robustness":
        parser.add_argument("--budget-per-cell", type=count(MAX_BUDGET), default=200,
                            metavar="N", help=BUDGET_PER_CELL_HELP)  # fmt: skip
    if resumes:
        add_executor_options(parser)
    else:
        parser.set_defaults(grid=None)
    add_json_option(parser, "the summaries")


def run(args: argparse.Namespace) -> int:
    if args.figure == "robustness":
        return _robustness(args)
    grid = parse_grid(args.grid, two_d=True) if args.grid else None
    out = writable_dir(output_dir(args))
    if args.resume is not None and args.figure not in RESUMABLE:
        raise InputError(
            f"--resume: only envelopes and robustness resume ({args.figure} takes seconds)"
        )
    if args.figure in ("envelopes", "all"):  # before anything is written
        folder = out / "envelopes" if args.figure == "all" else out
        check_journals(folder, [spec.stem for spec in ENVELOPES], args.resume is not None)
    wanted = ("fig3", "fig4", "fig6", "envelopes") if args.figure == "all" else (args.figure,)
    summaries: dict[str, Any] = {}
    safe = True
    for figure in wanted:
        folder = out / figure if args.figure == "all" else out
        if figure in ("fig3", "fig4"):
            trajectories = (reproduce_fig3 if figure == "fig3" else reproduce_fig4)(folder)
            safe &= trajectories.safe
            summaries[figure] = trajectories.to_dict()
            lines = [f"  {row.encounter:10s} {row.law:10s} min distance {row.min_distance:.3f}"
                     f"  RMS u {row.rms_turn_rate:.4f}" for row in trajectories.rows]  # fmt: skip
            _say(figure, trajectories.files["claims"], lines, args.json)
        elif figure == "fig6":
            r6 = reproduce_fig6(folder, runs=args.encounters, seed=args.seed)
            safe &= r6.safe
            summaries[figure] = r6.to_dict()
            n = r6.numbers
            lines = [
                f"  median RMS turn rate: 3D {n['median_rms_3d']:.4g}, 2D {n['median_rms_2d']:.4g}"
                f" -> ratio 2D/3D {n['ratio_2d_over_3d']:.3g} (paper: about 3)",
                f"  runs below 2r: 3D {n['below_2r_3d']}, 2D {n['below_2r_2d']} (paper: none);"
                f" smallest distance 3D {n['min_distance_3d']:.3g}, 2D {n['min_distance_2d']:.3g}",
                f"  {args.encounters} runs in {r6.seconds:.1f} s",
            ]
            _say(figure, r6.files["claims"], lines, args.json)
        else:
            with make_pool(args) as pool:
                re = reproduce_envelopes(folder, grid=grid, budget_per_cell=args.budget_per_cell,
                                         seed=args.seed, pool=pool,
                                         resume=args.resume is not None)  # fmt: skip
            summaries[figure] = re.to_dict()
            lines = []
            for stem, m in re.maps.items():
                d = m.to_dict()
                lines.append(f"  {stem:26s} {d['cells_violated']:4d}/{d['cells']} cells violated,"
                             f" worst margin {d['worst_margin']:.3g}")  # fmt: skip
            lines.append(f"  in {re.seconds:.1f} s")
            _say(figure, re.files["summary_md"], lines, args.json)
    if args.json:
        print_json(summaries)
    return 0 if safe else 1


def _knob_spaces() -> Iterator[SearchSpace]:
    """The pair space at both ends of every knob a requirement's rows search (built only when
    a requirement is to be checked)."""
    for row in ROBUSTNESS:
        if row.property_name == "separation":
            for value in (row.low, row.high):
                yield cell_space("pair", Params(), {row.knob: value}, {})


def _robustness(args: argparse.Namespace) -> int:
    """``reproduce robustness``: a verdict per knob and property (exit 0: ran)."""
    own = chosen_requirement(args, _knob_spaces(), PaperLaw())  # before anything is written
    out = writable_dir(output_dir(args))
    with make_pool(args) as pool:
        r = reproduce_robustness(out, budget_per_probe=args.budget_per_probe,
                                 probes=args.probes, seed=args.seed,
                                 control_points=args.control_points, only=args.knob, pool=pool,
                                 resume=args.resume is not None,
                                 triage_k=args.triage, requirement=own)  # fmt: skip
    lines = [f"  {row.knob:15s} {row.property_name:14s} {row.verdict:18s} {row.found}"
             for row in r.rows]  # fmt: skip
    lines.append(f"  in {r.seconds:.1f} s")
    if args.json:
        print_json(r.to_dict())
    _say("robustness", r.files["md"], lines, args.json)
    return 0


def _say(figure: str, table: str, lines: list[str], quiet: bool) -> None:
    if quiet:
        return
    print(f"{figure}: claims in {table}")
    for line in lines:
        print(line)
