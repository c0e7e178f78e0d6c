"""How ``auto``'s design was chosen: variants of its first batch and round size, on held-out seeds.

Not part of the test run. Every variant is the ``auto`` portfolio with one change, run on the
targets of ``benchmarks/falsification.py`` (same evaluator, budget and metric) over seeds that
the benchmark's table does not use (100 onwards), so the table's seeds stay a fresh test of the
choice. Two measurements:

* **the first batch alone** on target (d) (``--mutant printed-eq3``, where the first
  counterexample comes from the first batch): simulations to its first counterexample within the
  64 points, over ``--first-seeds`` seeds (65: none in the batch);
* **whole searches** of 3000 on every target, over ``--seeds`` seeds;
* **where the counterexamples start** (``--starts N``, alone): ``N`` points of the first batch's
  Gaussian (independent draws, clipped to the cube) per target; the share of counterexamples
  among the points at the smallest gap and among the others, and the share of counterexamples
  that start there.

Variants: ``former`` is the design before the change (a scrambled Sobol' sequence from
``scipy.stats.qmc``, rounds of 50); ``lhs`` the package's design without the closest start;
``lhs-closest-50`` and ``lhs-closest-100`` the package's design with rounds of 50 and 100;
``default`` the package's own.
Cells: median [95 % bootstrap interval].

Usage::

    nice -n 10 python benchmarks/portfolio_design.py --out design.json
    python benchmarks/portfolio_design.py --out design.json --starts 6000
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import falsification as bench

from fovca_verify.model.scenarios import rng_for
from fovca_verify.search import portfolio
from fovca_verify.search.protocol import SearchContext

Design = Callable[[int, int, int, float, tuple[int, ...]], np.ndarray]
DEFAULT_DESIGN: Design = portfolio.first_batch


def former_design(
    dim: int, n: int, seed: int, spread: float, closest: tuple[int, ...] = ()
) -> np.ndarray:
    """The first batch before the change: scrambled Sobol' through the same Gaussian."""
    from scipy.stats import norm, qmc

    sobol = qmc.Sobol(dim, scramble=True, seed=rng_for(seed, portfolio.DESIGN_STREAM))
    return np.clip(0.5 + spread * norm.ppf(sobol.random(n)), 0.0, 1.0)


def no_closest(
    dim: int, n: int, seed: int, spread: float, closest: tuple[int, ...] = ()
) -> np.ndarray:
    """The package's design without the closest start."""
    return DEFAULT_DESIGN(dim, n, seed, spread, ())


VARIANTS: dict[str, tuple[Design, int]] = {
    "former": (former_design, 50),
    "lhs": (no_closest, portfolio.Portfolio().batch),
    "lhs-closest-50": (DEFAULT_DESIGN, 50),
    "lhs-closest-100": (DEFAULT_DESIGN, 100),
    "default": (DEFAULT_DESIGN, portfolio.Portfolio().batch),
}


@contextlib.contextmanager
def design(first_batch: Design) -> Iterator[None]:
    """Run the portfolio with ``first_batch`` as its first batch's design."""
    saved = portfolio.first_batch
    portfolio.first_batch = first_batch  # type: ignore[assignment]
    try:
        yield
    finally:
        portfolio.first_batch = saved  # type: ignore[assignment]


def cell(values: list[float], metric: str) -> dict[str, Any]:
    """Median and its 95 % bootstrap interval (the benchmark's resampling)."""
    boots = bench.bootstrap_median(np.array(values), np.random.default_rng(20261221))
    lo, hi = np.quantile(boots, [0.025, 0.975])
    return {"median": float(np.median(values)), "ci": [float(lo), float(hi)], "metric": metric}


def first_batch_only(first_batch: Design, seeds: range) -> dict[str, Any]:
    """Simulations to the first counterexample within target (d)'s first batch of 64."""
    target = next(t for t in bench.TARGETS if t.key == "d")
    evaluator = bench.evaluator_for(target)
    auto = portfolio.Portfolio()
    found = []
    for seed in seeds:
        x = first_batch(evaluator.dim, 64, seed, auto.spread, evaluator.space.closest)
        bad = np.flatnonzero(evaluator.violated_mask(evaluator(x)))
        found.append(float(bad[0] + 1) if len(bad) else 65.0)
    return {**cell(found, "first"), "within_20": float(np.mean(np.array(found) <= 20))}


def searches(first_batch: Design, batch: int, seeds: range) -> dict[str, Any]:
    """Whole searches of the benchmark's budget on every target."""
    auto = replace(portfolio.Portfolio(), batch=batch)
    out: dict[str, Any] = {}
    with design(first_batch):
        for target in bench.TARGETS:
            evaluator = bench.evaluator_for(target)
            runs = []
            for seed in seeds:
                outcome = auto.run(evaluator, SearchContext(bench.BUDGET, seed))
                first = outcome.first_counterexample_at
                runs.append({"first": None if first is None else first + 1,
                             "best_margin": outcome.best_margin})  # fmt: skip
            out[target.key] = cell(bench.values(target, runs).tolist(), target.metric)
            print(target.key, out[target.key]["median"], file=sys.stderr, flush=True)
    return out


def starts(n: int, seed: int = 7) -> dict[str, Any]:
    """Per target: counterexamples of ``n`` Gaussian points at the smallest gap and elsewhere."""
    out: dict[str, Any] = {}
    spread = portfolio.Portfolio().spread
    for target in bench.TARGETS:
        evaluator = bench.evaluator_for(target)
        z = np.random.default_rng(seed).standard_normal((n, evaluator.dim))
        x = np.clip(0.5 + spread * z, 0.0, 1.0)
        bad = evaluator.violated_mask(evaluator(x))
        closest = np.all(x[:, list(evaluator.space.closest)] == 0.0, axis=1)
        out[target.key] = {
            "points": n, "at_closest": int(closest.sum()),
            "rate_at_closest": float(bad[closest].mean()),
            "rate_elsewhere": float(bad[~closest].mean()),
            "share_starting_there": float(closest[bad].mean()) if bad.any() else None,
        }  # fmt: skip
        print(target.key, out[target.key], file=sys.stderr, flush=True)
    return out


def table(results: dict[str, Any]) -> str:
    """The Markdown table of a run's results."""
    keys = [t.key for t in bench.TARGETS]
    head = "| variant | (d) first batch | within 20 | " + " | ".join(f"({k})" for k in keys) + " |"
    lines = [head, "|---" * (len(keys) + 3) + "|"]
    for name, r in results["variants"].items():
        f = r["first_batch"]
        cells = [f"{f['median']:g} [{f['ci'][0]:g}, {f['ci'][1]:g}]", f"{f['within_20']:.2f}"]
        for k in keys:
            s = r["searches"][k]
            show = (lambda v: f"{v:.4f}") if s["metric"] == "margin" else (lambda v: f"{v:g}")
            cells.append(f"{show(s['median'])} [{show(s['ci'][0])}, {show(s['ci'][1])}]")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    first, searched = results["first_seeds"], results["seeds"]
    return "\n".join([
        f"First batch: seeds {first[0]}-{first[1] - 1}; searches: seeds {searched[0]}-"
        f"{searched[1] - 1}; cells: median [95 % bootstrap interval].", "", *lines,
    ])  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--first-seed", type=int, default=100)
    parser.add_argument("--seeds", type=int, default=30, help="seeds of the whole searches")
    parser.add_argument("--first-seeds", type=int, default=500, help="seeds of the first batch")
    parser.add_argument("--variants", default=",".join(VARIANTS))
    parser.add_argument("--out", type=Path, required=True, help="the results as JSON")
    parser.add_argument("--starts", type=int, metavar="N",
                        help="only: where the counterexamples of N Gaussian points start, "
                        "added to the results in --out")  # fmt: skip
    args = parser.parse_args(argv)
    if args.starts:
        results = json.loads(args.out.read_text()) if args.out.exists() else {}
        results["starts"] = starts(args.starts)
        args.out.write_text(json.dumps(results, indent=1))
        return 0
    start = args.first_seed
    first, searched = range(start, start + args.first_seeds), range(start, start + args.seeds)
    results: dict[str, Any] = {
        "first_seeds": [first.start, first.stop],
        "seeds": [searched.start, searched.stop],
        "variants": {},
    }
    for name in args.variants.split(","):
        made, batch = VARIANTS[name]
        clock = time.process_time()
        results["variants"][name] = {"batch": batch, "first_batch": first_batch_only(made, first),
                                     "searches": searches(made, batch, searched),
                                     "cpu_seconds": time.process_time() - clock}  # fmt: skip
        args.out.write_text(json.dumps(results, indent=1))
    print(table(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
