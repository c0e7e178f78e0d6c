"""``fovca bench``: kernel throughput (aircraft-steps/s) on the paper's workloads."""

from __future__ import annotations

import argparse

from ..studies.bench import run_benchmarks
from .common import add_json_option, count, print_json

__all__ = [
    "HELP",
    "NAME",
    "add_arguments",
    "run",
]

NAME = "bench"
HELP = "measure throughput: kernel (N=2, N=10), hypothesis, campaigns on 1/2 workers and Dask"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_json_option(parser)
    parser.add_argument("--quick", action="store_true", help="a small workload (a smoke test)")
    parser.add_argument(
        "--repeats", type=count(100), default=3, metavar="N", help="best of this many runs"
    )
    parser.add_argument(
        "--no-campaigns", action="store_true", help="skip the campaign (executor) figures"
    )


def run(args: argparse.Namespace) -> int:
    result = run_benchmarks(quick=args.quick, repeats=args.repeats, campaigns=not args.no_campaigns)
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
    print(
        f"spec         {result['spec_traces_per_s']:.3e} traces/s, rtamt "
        f"{result['rtamt_traces_per_s']:.3e} traces/s ({result['spec_speedup_over_rtamt']:.0f}x; "
        f"largest difference {result['spec_max_abs_difference']:.1e}; {result['spec_workload']})"
    )
    print(
        f"  searched   {result['spec_search_sims_per_s']:.0f} and "
        f"{result['nested_spec_search_sims_per_s']:.0f} simulations/s, separation "
        f"{result['separation_search_sims_per_s']:.0f} "
        f"({result['spec_vs_separation_ratio']:.2f}x and "
        f"{result['nested_spec_vs_separation_ratio']:.2f}x; {result['spec_search_workload']})"
    )
    _print_compiled(result)
    print(f"first call   {result['kernel_first_call_s']:.2f} s (compile, or load numba's cache)")
    for prefix in ("campaign", "campaign_hypothesis"):
        if f"{prefix}_serial_sims_per_s" not in result:
            continue
        print(f"campaigns    ({result[f'{prefix}_workload']})")
        for name in ("serial", "2_workers", "dask_local_2"):
            speedup = result[f"{prefix}_speedup_over_serial"].get(name, 1.0)
            print(
                f"  {name:12s} {result[f'{prefix}_{name}_sims_per_s']:8.0f} simulations/s "
                f"({speedup:.2f}x serial), {result['overhead_per_task_ms'][name]:.2f} ms/task, "
                f"start {result['campaign_startup_s'][name]:.1f} s"
            )
    return 0


def _print_compiled(result: dict) -> None:
    """The compiled example's lines (when the source tree's examples/ was there to run)."""
    if "compiled_example_aircraft_steps_per_s" not in result:
        print(f"compiled     {result.get('compiled_example', 'not measured')}")
        return
    rate, kernel = (
        result["compiled_example_aircraft_steps_per_s"],
        result["kernel_n2_aircraft_steps_per_s"],
    )
    print(
        f"compiled     {rate:.3e} aircraft-steps/s ({rate / kernel:.2f}x kernel N=2, same "
        f"workload; first call {result['compiled_example_first_call_s']:.2f} s)"
    )
    race = result["compiled_fuzz_race"]
    print(
        f"  fuzz race  first counterexample at {race['compiled']['first_counterexample_at']} "
        f"(mutant: {race['mutant']['first_counterexample_at']}), wall "
        f"{race['compiled']['wall_s']:.2f} s vs {race['mutant']['wall_s']:.2f} s "
        f"({race['wall_ratio']:.2f}x; {race['workload']})"
    )
