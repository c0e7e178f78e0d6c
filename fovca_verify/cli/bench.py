"""``fovca bench``: kernel throughput (aircraft-steps/s) on the paper's workloads."""

from __future__ import annotations

import argparse

from ..bench import run_benchmarks
from .common import InputError, print_json

NAME = "bench"
HELP = "measure kernel throughput: Fig. 5 workload (N=2) and swarms (N=10)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="machine-readable output")
    parser.add_argument("--quick", action="store_true", help="a small workload (a smoke test)")
    parser.add_argument("--repeats", type=int, default=3, help="best of this many runs (default 3)")


def run(args: argparse.Namespace) -> int:
    if args.repeats < 1:
        raise InputError(f"--repeats {args.repeats}: must be >= 1")
    result = run_benchmarks(quick=args.quick, repeats=args.repeats)
    if args.json:
        print_json(result)
        return 0
    rows = [
        ("kernel N=2", "kernel_n2_aircraft_steps_per_s", "aircraft-steps/s", "kernel_n2"),
        ("  monitored", "kernel_n2_monitored_aircraft_steps_per_s", "aircraft-steps/s",
         "kernel_n2_monitored"),
        ("kernel N=10", "kernel_n10_aircraft_steps_per_s", "aircraft-steps/s", "kernel_n10"),
        ("reference", "reference_n2_aircraft_steps_per_s", "aircraft-steps/s", "reference_n2"),
        ("hypothesis", "hypothesis_examples_per_s", "examples/s", "hypothesis"),
    ]  # fmt: skip
    for label, key, unit, workload in rows:
        print(f"{label:12s} {result[key]:.3e} {unit:16s} ({result['workloads'][workload]})")
    print(f"kernel/reference {result['kernel_speedup_over_reference']:.0f}x (same run)")
    print(f"first call   {result['kernel_first_call_s']:.2f} s (compile, or load numba's cache)")
    return 0
