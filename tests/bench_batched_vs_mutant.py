"""The batched planted fault against the built-in mutant of the same fault, in one run.

``examples/batched_faulty_law.py`` is the paper's law without eq. (14)'s saturation, the
fault of the built-in mutants ``no-saturation`` (input-bounds) and ``no-saturation-blind``
(blind-approach). For each property this runs ``fovca fuzz`` on the mutant and on the batched
controller with the same options and seed, and prints the simulations to the first
counterexample (which must be equal: same points, margins equal to 1e-9) and the wall times
of the two whole commands. Not a test (it times things); run from the repository root::

    PYTHONPATH=$PWD python tests/bench_batched_vs_mutant.py [--budget N] [--workers K]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASES = {"input-bounds": "no-saturation", "blind-approach": "no-saturation-blind"}
BATCHED = "examples.batched_faulty_law:controller"


def fuzz(subject: list[str], prop: str, budget: int, workers: int) -> tuple[dict, float]:
    """One ``fovca fuzz`` command: its summary and its wall time."""
    with tempfile.TemporaryDirectory() as out:
        argv = [sys.executable, "-m", "fovca_verify", "fuzz", *subject, "--property", prop,
                "--method", "random", "--budget", str(budget), "--workers", str(workers),
                "--max-reports", "1", "--no-triage", "--out", out]  # fmt: skip
        start = time.perf_counter()
        run = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - start
        if run.returncode not in (0, 1):
            raise SystemExit(f"{' '.join(argv)} failed: {run.stderr.strip()}")
        return json.loads((Path(out) / "summary.json").read_text()), wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=2000)
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args()
    rows = []
    for prop, mutant in CASES.items():
        builtin, t_builtin = fuzz(["--mutant", mutant], prop, args.budget, args.workers)
        batched, t_batched = fuzz(["--controller", BATCHED], prop, args.budget, args.workers)
        rows.append({
            "property": prop,
            "mutant": mutant,
            "first_counterexample_at": [builtin["first_counterexample_at"],
                                        batched["first_counterexample_at"]],
            "best_margin": [builtin["best_margin"], batched["best_margin"]],
            "wall_s": [t_builtin, t_batched],
            "wall_ratio": t_batched / t_builtin,
            "search_ratio": batched["search_seconds"] / builtin["search_seconds"],
        })  # fmt: skip
    print(json.dumps({"budget": args.budget, "workers": args.workers, "cases": rows}, indent=2))


if __name__ == "__main__":
    main()
