"""Falsification benchmark: the toolkit's falsifiers against PSY-TaLiRo on the same function.

Not part of the test run; needs the ``bench`` extra (``pip install -e .[bench]``: psy-taliro).

Every method searches the decision vector of a ``fovca fuzz`` campaign's space (decoded by
``SearchSpace.decode``) for a low ``separation`` margin from the toolkit's own ``Evaluator``;
PSY-TaLiRo sees that margin as its cost (:func:`~fovca_verify.search.evaluate.ranked`: NaN and
``inf`` made finite), its static inputs ``x0..x{D-1}`` over ``[0, 1]``. A target is the
argument list of ``fovca fuzz --space SPACE --steps 400 --budget 3000 --seed S ... --no-triage``
(the ``pair`` space unless the target names another; ``first_counterexample_at + 1``, or
``best_margin`` for a target with no counterexample).

Checks before the table is trusted:

* **held equal**: every point PSY-TaLiRo evaluated in the first seed of each target is
  evaluated again by the toolkit in one batch, and the margins must agree bit for bit;
* **the command**: for the first seed of each target the ``auto`` result is compared with the
  ``summary.json`` of ``fovca fuzz`` itself (run in-process with the target's arguments).

Statistics: per method and target the median over the seeds, its 95 % percentile-bootstrap
interval (2000 resamples, fixed generator) and the interquartile range; a method is called
*ahead* of another only where the bootstrap interval of the difference of their medians lies
wholly below zero. A search that found nothing counts as ``budget + 1`` (shown ``>3000``).

Usage::

    nice -n 10 python benchmarks/falsification.py --seeds 10 --out bench-falsification.json \
        --write-docs docs/fuzzing.md
    nice -n 10 python benchmarks/falsification.py --out bench-falsification.json --wall 3
    python benchmarks/falsification.py --out bench-falsification.json --table-from  # re-render
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import shlex
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fovca_verify.cli import build_parser
from fovca_verify.cli import fuzz as fuzz_cli
from fovca_verify.cli import main as fovca_main
from fovca_verify.search.evaluate import Evaluator, ranked
from fovca_verify.search.falsifiers import run_falsifier

BUDGET, STEPS = 3000, 400
FOVCA_METHODS = ("auto", "cem", "de", "hypothesis", "random")
PEER_METHODS = ("psy-uniform", "psy-annealing")
PEER_LABELS = {"psy-uniform": "PSY UniformRandom", "psy-annealing": "PSY DualAnnealing"}
BEGIN, END = "<!-- falsification-benchmark:begin -->", "<!-- falsification-benchmark:end -->"


@dataclass(frozen=True)
class Target:
    """A campaign to falsify: ``fovca fuzz`` arguments, and what is measured."""

    key: str
    title: str
    args: tuple[str, ...]
    metric: str  # "first" (simulations to the first counterexample) or "margin" (best margin)
    goal: float | None = None
    """The issue's bar for the default (at most), or None."""
    space: str = "pair"


TARGETS = (
    Target("b", "(b) `--param k_yaw=0.1`, gaps 1-10",
           ("--param", "k_yaw=0.1", "--min-gap", "1", "--max-gap", "10"), "first", 192),
    Target("d", "(d) `--mutant printed-eq3`, gaps 2-20",
           ("--mutant", "printed-eq3", "--min-gap", "2", "--max-gap", "20"), "first", 20),
    Target("a", "(a) `--param k_yaw=0.5`, gaps 0.1-10",
           ("--param", "k_yaw=0.5", "--min-gap", "0.1", "--max-gap", "10"), "first", 1005),
    Target("e", "(e) unmodified law, gaps 0.1-10: best margin",
           ("--min-gap", "0.1", "--max-gap", "10"), "margin", 0.0451),
    Target("w", "(w) `--mutant yaw-gain-tenth` in wind 0.3, gaps 1-10",
           ("--mutant", "yaw-gain-tenth", "--disturbance", "wind=0.3", "--control-points", "4",
            "--min-gap", "1", "--max-gap", "10"), "first"),
    Target("s", "(s) 3-aircraft `squeeze`, `--param k_yaw=0.3`, gaps 0.5-10",
           ("--param", "k_yaw=0.3"), "first", space="squeeze"),
)  # fmt: skip


def command(target: Target, seed: int, out: str = "DIR", method: str | None = None) -> list[str]:
    """The ``fovca fuzz`` arguments of ``target`` for ``seed``."""
    chosen = ["--method", method] if method else []
    return ["fuzz", "--space", target.space, "--steps", str(STEPS), "--budget", str(BUDGET),
            "--seed", str(seed), *target.args, *chosen, "--no-triage", "--out", out]  # fmt: skip


def evaluator_for(target: Target) -> Evaluator:
    """The campaign's evaluator, built from its arguments as ``fovca fuzz`` builds it."""
    args = build_parser().parse_args(command(target, 0))
    space, controller, _ = fuzz_cli.campaign_problem(args)
    return Evaluator(space, controller, args.property)


def run_fovca(target: Target, method: str, seed: int) -> dict[str, Any]:
    """One toolkit search, the whole budget (as ``fovca fuzz`` runs it)."""
    start = time.process_time()
    outcome = run_falsifier(method, evaluator_for(target), BUDGET, seed)
    first = outcome.first_counterexample_at
    return {"first": None if first is None else first + 1, "best_margin": outcome.best_margin,
            "found_by": outcome.found_by, "cpu_seconds": time.process_time() - start,
            "simulations": outcome.simulations}  # fmt: skip


def run_peer(target: Target, method: str, seed: int, keep: bool = False) -> dict[str, Any]:
    """One PSY-TaLiRo search on the toolkit's margin; ``keep``: also its points and margins."""
    import staliro
    from staliro.optimizers import DualAnnealing, UniformRandom

    evaluator = evaluator_for(target)
    names = [f"x{i}" for i in range(evaluator.dim)]

    @staliro.costfunc
    def cost(inputs: staliro.Inputs) -> staliro.Result[float, float]:
        x = np.array([[inputs.static[n] for n in names]])
        margin = float(evaluator(x)[0])
        return staliro.Result(float(ranked(np.array([margin]))[0]), margin)

    optimizer = UniformRandom() if method == "psy-uniform" else DualAnnealing()
    options = staliro.TestOptions(
        runs=1, iterations=BUDGET, seed=seed + 1,  # psy-taliro's seeds are > 0
        static_inputs={n: (0.0, 1.0) for n in names},
    )  # fmt: skip
    start = time.process_time()
    (run,) = staliro.staliro(cost, optimizer, options)
    seconds = time.process_time() - start
    margins = np.array([e.extra for e in run.evaluations[:BUDGET]])
    bad = np.flatnonzero(evaluator.violated_mask(margins))
    result: dict[str, Any] = {
        "first": int(bad[0]) + 1 if len(bad) else None,
        "best_margin": float(margins[np.argmin(ranked(margins))]),
        "cpu_seconds": seconds, "simulations": len(margins),
    }  # fmt: skip
    if keep:
        result["points"] = [[e.inputs.static[n] for n in names] for e in run.evaluations]
        result["margins"] = margins
    return result


def held_equal(target: Target, peer: dict[str, Any]) -> dict[str, Any]:
    """The toolkit's margins of every point the peer evaluated, in one batch: equal bits?"""
    x = np.array(peer["points"][:BUDGET], dtype=np.float64)
    ours = evaluator_for(target)(x)
    theirs = np.asarray(peer["margins"], dtype=np.float64)
    same = np.array_equal(ours.view(np.uint64), theirs.view(np.uint64))
    return {"points": len(x), "bit_for_bit": bool(same)}


def cli_agrees(target: Target, seed: int, result: dict[str, Any]) -> dict[str, Any]:
    """``fovca fuzz`` itself (the default method) against the benchmark's ``auto`` result."""
    with tempfile.TemporaryDirectory() as folder:
        argv = command(target, seed, out=folder)
        with contextlib.redirect_stdout(io.StringIO()):
            code = fovca_main(argv)
        summary = json.loads((Path(folder) / "summary.json").read_text())
    first = summary["first_counterexample_at"]
    same = (None if first is None else first + 1) == result["first"] and (
        summary["best_margin"] == result["best_margin"]
    )
    return {"command": "fovca " + shlex.join(command(target, seed)), "exit": code,
            "agrees": bool(same), "found_by": summary.get("found_by")}  # fmt: skip


def wall_times(target: Target, seeds: list[int], fresh: bool = False) -> dict[str, Any]:
    """Wall seconds of whole ``fovca fuzz`` campaigns on the default executor
    (``total_seconds``: search, shrinking, reports; and ``search_seconds``, the search alone),
    ``auto`` and ``cem`` seed by seed, and the medians of their ratios. ``fresh``: each campaign
    in a new ``python -m fovca_verify`` process, as a user runs it (its imports inside the
    campaign are its own); otherwise in this process, where a module imported once is imported
    for all."""
    seconds: dict[str, list[float]] = {"auto": [], "cem": []}
    search: dict[str, list[float]] = {"auto": [], "cem": []}
    for seed in seeds:
        for method in seconds:
            with tempfile.TemporaryDirectory() as folder:
                argv = command(target, seed, out=folder, method=method)
                if fresh:
                    subprocess.run(
                        [sys.executable, "-m", "fovca_verify", *argv],
                        check=False,
                        stdout=subprocess.DEVNULL,
                        stderr=subprocess.DEVNULL,
                    )
                else:
                    with contextlib.redirect_stdout(io.StringIO()):
                        fovca_main(argv)
                summary = json.loads((Path(folder) / "summary.json").read_text())
            seconds[method].append(summary["total_seconds"])
            search[method].append(summary["search_seconds"])
    ratios = np.array(seconds["auto"]) / np.array(seconds["cem"])
    searching = np.array(search["auto"]) / np.array(search["cem"])
    return {**seconds, "median_ratio": float(np.median(ratios)), "seeds": seeds, "fresh": fresh,
            "search_seconds": search,
            "search_median_ratio": float(np.median(searching))}  # fmt: skip


def values(target: Target, runs: list[dict[str, Any]]) -> np.ndarray:
    """The measured values of ``runs``: simulations to the first (``budget + 1`` if none), or
    the best margins."""
    if target.metric == "margin":
        return np.array([r["best_margin"] for r in runs], dtype=np.float64)
    return np.array([BUDGET + 1 if r["first"] is None else r["first"] for r in runs], float)


def bootstrap_median(a: np.ndarray, rng: np.random.Generator, n: int = 2000) -> np.ndarray:
    """``n`` bootstrap medians of ``a`` (resampled with replacement)."""
    return np.median(a[rng.integers(len(a), size=(n, len(a)))], axis=1)


def statistics(target: Target, by_method: dict[str, list[dict[str, Any]]]) -> dict[str, Any]:
    """Per method: median, its 95 % bootstrap interval, the IQR; and who is ahead of whom."""
    rng = np.random.default_rng(20261220)
    stats: dict[str, Any] = {}
    boots: dict[str, np.ndarray] = {}
    for method, runs in by_method.items():
        v = values(target, runs)
        boots[method] = bootstrap_median(v, rng)
        lo, hi = np.quantile(boots[method], [0.025, 0.975])
        q1, q3 = np.quantile(v, [0.25, 0.75])
        cpu = float(np.mean([r["cpu_seconds"] for r in runs]))
        stats[method] = {"median": float(np.median(v)), "ci": [float(lo), float(hi)],
                         "iqr": [float(q1), float(q3)], "values": v.tolist(),
                         "cpu_seconds": cpu}  # fmt: skip
    ahead: list[list[str]] = []
    for a in by_method:
        for b in by_method:
            if a != b and np.quantile(boots[a] - boots[b], 0.975) < 0:
                ahead.append([a, b])
    return {"methods": stats, "ahead": ahead}


def fmt(target: Target, value: float) -> str:
    if target.metric == "margin":
        return f"{value:.4f}"
    return f">{BUDGET}" if value > BUDGET else f"{value:g}"


def table(results: dict[str, Any]) -> str:
    """The Markdown table (and the per-target verdicts) of a benchmark's results."""
    methods = list(results["methods"])
    labels = [PEER_LABELS.get(m, f"fovca {m}") for m in methods]
    lines = ["| target | " + " | ".join(labels) + " |", "|---" * (len(methods) + 1) + "|"]
    notes: list[str] = []
    for target in TARGETS:
        if target.key not in results["targets"]:
            continue
        stats = results["targets"][target.key]
        cells = []
        for m in methods:
            if m not in stats["methods"]:
                cells.append("not run")
                continue
            s = stats["methods"][m]
            lo, hi = s["ci"]
            q1, q3 = s["iqr"]
            cells.append(f"{fmt(target, s['median'])} [{fmt(target, lo)}, {fmt(target, hi)}] "
                         f"IQR {fmt(target, q1)}-{fmt(target, q3)}")  # fmt: skip
        lines.append(f"| {target.title} | " + " | ".join(cells) + " |")
        auto = [b for a, b in stats["ahead"] if a == "auto"]
        behind = [a for a, b in stats["ahead"] if b == "auto"]
        goal = ""
        if target.goal is not None:
            met = stats["methods"]["auto"]["median"] <= target.goal
            goal = f"the issue's bar ({fmt(target, target.goal)}) {'met' if met else 'not met'}; "
        notes.append(
            f"- {target.title}: auto's median {fmt(target, stats['methods']['auto']['median'])}; "
            + goal
            + f"ahead of {', '.join(PEER_LABELS.get(b, b) for b in auto) or 'no method'}; "
            + f"behind {', '.join(PEER_LABELS.get(a, a) for a in behind) or 'no method'} "
            "(95 % bootstrap intervals of the median differences)"
        )
    checks = [
        f"- held equal, {k}: {v['points']} PSY-TaLiRo points, toolkit margins "
        f"{'bit for bit equal' if v['bit_for_bit'] else 'DIFFERENT'}"
        for k, v in results["held_equal"].items()
    ] + [
        f"- `{v['command']}`: summary.json {'agrees' if v['agrees'] else 'DISAGREES'} "
        f"(found by {v['found_by']})"
        for v in results["cli"].values()
    ]
    checks += [
        f"- whole campaigns (`fovca fuzz` on its default executor, "
        f"{'each in a fresh process' if v.get('fresh') else 'in one process'}), "
        f"{k.split('/')[0]}, seeds {v['seeds'][0]}-{v['seeds'][-1]}: auto / cem median ratio "
        f"{v['median_ratio']:.2f} in wall time (`total_seconds`; auto "
        f"{np.median(v['auto']):.2f} s, cem {np.median(v['cem']):.2f} s, medians)"
        + (
            f"; the search alone (`search_seconds`) {v['search_median_ratio']:.2f}"
            if "search_median_ratio" in v
            else ""
        )
        for k, v in results.get("wall", {}).items()
    ]
    cpu = {m: np.mean([results["targets"][t]["methods"][m]["cpu_seconds"]
                       for t in results["targets"] if m in results["targets"][t]["methods"]])
           for m in methods}  # fmt: skip
    speed = ", ".join(f"{PEER_LABELS.get(m, m)} {cpu[m]:.2f}" for m in methods)
    return "\n".join([
        f"Seeds {results['seeds'][0]}-{results['seeds'][-1]}; cells: median "
        "[95 % bootstrap interval] and interquartile range.", "", *lines, "", *notes, "",
        f"CPU seconds per search of {BUDGET} (mean over targets): {speed}.", "", *checks,
    ])  # fmt: skip


def ordered(methods: list[str]) -> dict[str, None]:
    """``methods`` as the table's columns: the toolkit's, then the peer's, each once."""
    return dict.fromkeys(m for m in FOVCA_METHODS + PEER_METHODS if m in methods)


def combine(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """One results file from ``parts`` run on the same seeds (by target or by method, in
    parallel): each target's runs method by method, the statistics computed again."""
    seeds = {tuple(p["seeds"]) for p in parts}
    assert len(seeds) == 1, f"--combine needs results on the same seeds, not {sorted(seeds)}"
    out: dict[str, Any] = {"seeds": parts[0]["seeds"], "budget": BUDGET, "targets": {},
                           "held_equal": {}, "cli": {}, "runs": {}}  # fmt: skip
    for part in parts:
        out["held_equal"].update(part.get("held_equal", {}))
        out["cli"].update(part.get("cli", {}))
        for key, by_method in part.get("runs", {}).items():
            out["runs"].setdefault(key, {}).update(by_method)
    out["methods"] = ordered([m for p in parts for m in p["methods"]])
    for target in TARGETS:
        if target.key in out["runs"]:
            runs = out["runs"][target.key]
            out["runs"][target.key] = {m: runs[m] for m in out["methods"] if m in runs}
            out["targets"][target.key] = statistics(target, out["runs"][target.key])
    return out


def write_docs(path: Path, text: str) -> None:
    """Replace the benchmark's block in ``path`` (between its markers) with ``text``."""
    doc = path.read_text()
    head, _, rest = doc.partition(BEGIN)
    _, _, tail = rest.partition(END)
    path.write_text(f"{head}{BEGIN}\n{text}\n{END}{tail}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--targets", default=",".join(t.key for t in TARGETS))
    parser.add_argument("--methods", default=",".join(FOVCA_METHODS + PEER_METHODS))
    parser.add_argument("--out", type=Path, required=True, help="the results as JSON")
    parser.add_argument("--write-docs", type=Path, help="write the table into this page")
    parser.add_argument(
        "--merge",
        action="store_true",
        help="run --methods only, replacing their runs in the results in --out",
    )
    parser.add_argument("--combine", type=Path, nargs="+", metavar="RESULTS",
                        help="no runs: --out becomes the union of these results (the same "
                        "seeds; each target's runs from the last file that has it)")  # fmt: skip
    parser.add_argument("--table-from", action="store_true",
                        help="no runs: the table of the results already in --out")  # fmt: skip
    parser.add_argument("--wall", type=int, metavar="N",
                        help="no searches: add the wall times of N whole campaigns per target, "
                        "auto and cem, in this process and each in a fresh one, to the results "
                        "in --out")  # fmt: skip
    args = parser.parse_args(argv)
    if args.wall:
        results = json.loads(args.out.read_text())
        seeds = list(range(args.first_seed, args.first_seed + args.wall))
        chosen = [t for t in TARGETS if t.key in args.targets.split(",")]
        results.setdefault("wall", {}).update(  # other targets' wall times are kept
            {f"{t.key}{'/fresh' * fresh}": wall_times(t, seeds, fresh)
             for fresh in (False, True) for t in chosen}
        )  # fmt: skip
        args.out.write_text(json.dumps(results, indent=1, default=str))
        return 0
    if args.combine:
        args.out.write_text(json.dumps(combine([json.loads(f.read_text()) for f in args.combine]),
                                       indent=1, default=str))  # fmt: skip
        return 0
    if args.table_from:
        text = table(json.loads(args.out.read_text()))
        print(text)
        if args.write_docs:
            write_docs(args.write_docs, text)
        return 0
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    methods = args.methods.split(",")
    chosen = [t for t in TARGETS if t.key in args.targets.split(",")]
    results: dict[str, Any] = {"seeds": seeds, "budget": BUDGET, "methods": dict.fromkeys(methods),
                               "targets": {}, "held_equal": {}, "cli": {}, "runs": {}}  # fmt: skip
    if args.merge:  # rerun `methods` only, keeping the other methods' runs in --out
        results = json.loads(args.out.read_text())
        assert results["seeds"] == seeds, "--merge needs the seeds of the results in --out"
        results["methods"] = ordered([*results["methods"], *methods])
    for target in chosen:
        by_method: dict[str, list[dict[str, Any]]] = dict(results["runs"].get(target.key, {}))
        for method in methods:
            runs = []
            for seed in seeds:
                keep = method in PEER_METHODS and seed == seeds[0]
                if method in PEER_METHODS:
                    r = run_peer(target, method, seed, keep=keep)
                else:
                    r = run_fovca(target, method, seed)
                if keep:
                    results["held_equal"][f"{target.key}/{method}"] = held_equal(target, r)
                    r = {k: v for k, v in r.items() if k not in ("points", "margins")}
                if method == "auto" and seed == seeds[0]:
                    results["cli"][target.key] = cli_agrees(target, seed, r)
                runs.append(r)
                print(target.key, method, seed, r["first"], f"{r['best_margin']:.4f}",
                      f"{r['cpu_seconds']:.2f}s", file=sys.stderr, flush=True)  # fmt: skip
            by_method[method] = runs
        results["targets"][target.key] = statistics(target, by_method)
        results["runs"][target.key] = by_method
        args.out.write_text(json.dumps(results, indent=1, default=str))
    text = table(results)
    print(text)
    if args.write_docs:
        write_docs(args.write_docs, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
