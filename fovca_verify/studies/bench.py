"""Throughput measurements (``fovca bench``): kernel, reference engine and campaigns, in one run.

Figures are aircraft-steps per second (one aircraft advanced by one time step). The kernel
is single-threaded, so its figures are per core. Compilation (or loading numba's on-disk
cache) is timed separately and excluded from the throughput.

Campaign throughput is simulations per second of a ``random`` and of a ``hypothesis`` campaign
on the pair space, serial, on 2 local processes and on a local Dask cluster of 2 workers;
starting the pool is timed separately (``campaign_startup_s``). The overhead per task is the
round trip of an empty task through each executor.
"""

from __future__ import annotations

import functools
import importlib
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..campaigns.fuzz import FuzzConfig, fuzz
from ..campaigns.runner import TASK_SIZE, EvalSpec, ExecutorChoice, Pool, Runner, Task
from ..engines.batched import simulate_batched
from ..engines.compiled import CompiledController
from ..engines.kernel import simulate_batch
from ..engines.lean import lockstep_margins
from ..engines.reference import simulate
from ..files import JSONObject
from ..model.geometry import Array
from ..model.law import Commands, Controller, paper_law
from ..model.loading import controller_spec
from ..model.mutants import MUTANTS
from ..model.params import Params
from ..model.scenarios import Scenario, fig5_scenario, swarm
from ..requirements.property import RequirementProperty
from ..requirements.record import batch_signals
from ..requirements.robustness import robustness
from ..requirements.stl import parse_spec, rtamt_spec
from ..search.evaluate import Evaluator
from ..search.protocol import run_falsifier
from ..search.spaces import PairSpace

__all__ = [
    "BENCH_SPEC",
    "CAMPAIGN_EXECUTORS",
    "CAMPAIGN_METHODS",
    "COMPILED_EXAMPLES",
    "FAULTY_COMPILED",
    "OVERHEAD_BATCH",
    "SEARCH_SPEC",
    "campaign_benchmarks",
    "compiled_benchmarks",
    "controller_benchmarks",
    "engine_overhead",
    "run_benchmarks",
    "spec_benchmarks",
]


def _stack(scenarios: list[Scenario]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (
        np.array([s.q0 for s in scenarios]),
        np.array([s.theta0 for s in scenarios]),
        np.array([s.dest for s in scenarios]),
    )


def _best_of_each(repeats: int, works: dict[str, Callable[[], object]]) -> dict[str, float]:
    """:func:`_best_of` for several works, run in turn (so that a busy spell hits them all)."""
    times: dict[str, list[float]] = {name: [] for name in works}
    for _ in range(repeats):
        for name, work in works.items():
            start = time.perf_counter()
            work()
            times[name].append(time.perf_counter() - start)
    return {name: min(t) for name, t in times.items()}


def _best_of(repeats: int, work: Callable[[], object]) -> float:
    """Shortest wall time of ``repeats`` runs (the least disturbed by a shared machine)."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


CAMPAIGN_EXECUTORS = {
    "serial": ExecutorChoice(),
    "2_workers": ExecutorChoice("processes", 2),
    "dask_local_2": ExecutorChoice("dask-local", 2),
}


CAMPAIGN_METHODS: dict[str, tuple[Callable[..., Any], int]] = {
    "random": (functools.partial(run_falsifier, "random"), 1),
    # hypothesis's engine costs about a simulation per point
    "hypothesis": (functools.partial(run_falsifier, "hypothesis"), 5),
}
"""Falsifiers timed per executor, with the share of the campaign budget each is given."""


def _campaign_budget(simulations: int, share: int) -> int:
    """A falsifier's share of the campaign budget: at least two tasks, so a pool has work."""
    return max(simulations // share, 2 * TASK_SIZE)


def campaign_benchmarks(simulations: int, steps: int = 1000) -> JSONObject:
    """Simulations/s of a ``random`` and a ``hypothesis`` campaign per executor; the overhead
    per task."""
    space = PairSpace(steps=steps)
    spec = EvalSpec(space, paper_law, "separation")
    rates, startup, overhead = {}, {}, {}
    for name, choice in CAMPAIGN_EXECUTORS.items():
        with Pool(choice) as pool:
            runner = Runner(spec, pool)
            tick = time.perf_counter()
            list(runner.run([Task(0, 1, 0), Task(1, 2, 0)] * pool.workers))  # start, warm up
            startup[name] = time.perf_counter() - tick
            empty = [Task(0, 0, 0)] * 200
            tick = time.perf_counter()
            list(runner.run(empty))
            overhead[name] = (time.perf_counter() - tick) / len(empty) * 1e3
            for method, (search, share) in CAMPAIGN_METHODS.items():
                evaluator = Evaluator(space, paper_law, "separation")
                budget = _campaign_budget(simulations, share)
                tick = time.perf_counter()
                search(evaluator, budget, 0, runner=runner)
                rates[method, name] = budget / (time.perf_counter() - tick)
    result: JSONObject = {}
    for method, (_, share) in CAMPAIGN_METHODS.items():
        prefix = "campaign" if method == "random" else f"campaign_{method}"
        serial = rates[method, "serial"]
        result |= {f"{prefix}_{name}_sims_per_s": rates[method, name] for name in startup}
        result[f"{prefix}_speedup_over_serial"] = {
            name: rates[method, name] / serial for name in startup if name != "serial"
        }
        result[f"{prefix}_workload"] = (
            f"{method} search, {_campaign_budget(simulations, share)} pair encounters x "
            f"{steps} steps, "
            f"tasks of {TASK_SIZE}"
        )
    return {**result, "overhead_per_task_ms": overhead, "campaign_startup_s": startup}


def _returns_zeros(q: np.ndarray, theta: np.ndarray, dest: np.ndarray, params: Params) -> Commands:
    """The trivial controller of the overhead figure: every command 0."""
    n = len(theta)
    return Commands(np.zeros(n), np.zeros(n), np.zeros(n))


def _python_law(q: np.ndarray, theta: np.ndarray, dest: np.ndarray, params: Params) -> Commands:
    """The paper's law in plain Python: a callable, so no engine hands it to the kernel."""
    return paper_law(q, theta, dest, params)


OVERHEAD_BATCH = 100
"""Encounters stepped together in the engine-overhead figures (the first Fig. 5 draws): what a
campaign's batch of points runs as on the lean engine (:class:`~.search.evaluate.Evaluator`)."""


def engine_overhead(
    controller: Controller, steps: int, repeats: int, batch: int = OVERHEAD_BATCH
) -> dict[str, float]:
    """Lean-engine time per encounter-step over the controller's own time per call.

    The engine's time is the wall time of :func:`~fovca_verify.engines.lean.lockstep_margins` on
    ``batch`` Fig. 5 encounters of ``steps`` steps, all four margins folded (a campaign's
    batch of points), its controller calls included, over the encounter-steps it ran. The
    controller's own time is, as before the lockstep engine, ``steps`` direct calls collected
    in a list, here on ``steps`` states the engine visited (evenly spread over the run: a
    law's cost depends on the state); ``controller_dropped_us`` is the same calls with each
    answer dropped at once (numpy's allocator then recycles the arrays: the stricter
    denominator, ``ratio_dropped``). ``ratio_separation_only`` is the engine folding
    separation only, as a campaign of that property runs. Timed in turn, best of
    ``repeats`` each (so a busy spell of a shared machine hits them all).
    """
    scenarios = [fig5_scenario(0, i, steps=steps) for i in range(batch)]
    visited: list[tuple[Any, ...]] = []
    count = [0]

    def recording(q: Array, theta: Array, dest: Array, params: Params) -> Commands:
        if count[0] % batch == count[0] // batch % batch:  # one run per step, in turn
            visited.append((q.copy(), theta.copy(), dest, params))
        count[0] += 1
        return controller(q, theta, dest, params)

    done = sum(run.steps_done for run in lockstep_margins(scenarios, recording))
    turns = [visited[i * len(visited) // steps] for i in range(steps)]

    def dropped() -> None:
        for state in turns:
            controller(*state)

    best = _best_of_each(repeats, {
        "own": lambda: [controller(*state) for state in turns],
        "dropped": dropped,
        "engine": lambda: lockstep_margins(scenarios, controller),
        "separation": lambda: lockstep_margins(scenarios, controller, monitor=False),
    })  # fmt: skip
    own, own_dropped = best["own"] / steps, best["dropped"] / steps
    engine, separation = best["engine"] / done, best["separation"] / done
    return {
        "controller_us": own * 1e6,
        "controller_dropped_us": own_dropped * 1e6,
        "engine_per_step_us": engine * 1e6,
        "ratio": engine / own,
        "ratio_dropped": engine / own_dropped,
        "separation_only_per_step_us": separation * 1e6,
        "ratio_separation_only": separation / own,
        "batch": batch,
        "encounter_steps": done,
    }


def _example(module: str) -> Any:
    """A controller of the repository's ``examples/``: in the current directory (a checkout
    where ``fovca bench`` runs, the package installed or not), else next to the package
    (an editable install); None when neither has it."""
    roots = [Path.cwd(), Path(__file__).resolve().parents[2]]
    found = [r for r in roots if (r / "examples" / f"{module}.py").is_file()]
    if not found:
        return None
    root = str(found[0])
    sys.path.insert(0, root)
    try:
        return importlib.import_module(f"examples.{module}").controller
    finally:
        sys.path.remove(root)


def controller_benchmarks(quick: bool, repeats: int) -> JSONObject:
    """The user-controller figures: lean-engine overhead, batched example throughput."""
    steps = 300 if quick else 2400
    trivial = engine_overhead(_returns_zeros, steps, repeats)
    python_law = engine_overhead(_python_law, steps // 4, repeats)
    out: JSONObject = {
        "engine_overhead_trivial": trivial["ratio"],
        "engine_overhead_python_law": python_law["ratio"],
        "engine_overhead_detail": {"trivial": trivial, "python_law": python_law},
    }
    law = _example("batched_paper_law")
    if law is None:
        return out
    runs, batch_steps = (1000, 50) if quick else (1000, 500)
    fig5 = _stack([fig5_scenario(0, i) for i in range(runs)])
    q0, theta0, dest = fig5
    simulate_batched(q0[:2], theta0[:2], dest[:2], 2, Params(), law)  # compile or load
    t = _best_of(repeats, lambda: simulate_batched(*fig5, batch_steps, Params(), law, False))
    t_monitored = _best_of(repeats, lambda: simulate_batched(*fig5, batch_steps, Params(), law))
    return out | {
        "batched_example_aircraft_steps_per_s": runs * batch_steps * 2 / t,
        "batched_example_monitored_aircraft_steps_per_s": runs * batch_steps * 2 / t_monitored,
    }


COMPILED_EXAMPLES = ("compiled_paper_law", "compiled_faulty_law")
FAULTY_COMPILED = f"examples.{COMPILED_EXAMPLES[1]}:controller"
"""The import path of the compiled faulty law (what ``fovca fuzz --controller`` is given)."""
"""The compiled examples of the source tree (the paper's law, the ``printed-eq3`` fault)."""


def _compiled_examples() -> list[CompiledController] | None:
    """The compiled examples, imported from the source tree next to the package (None if
    this is an installed copy without ``examples/``)."""
    found = [_example(name) for name in COMPILED_EXAMPLES]
    if any(law is None for law in found):
        return None
    return [law for law in found if isinstance(law, CompiledController)]


def compiled_benchmarks(
    examples: list[CompiledController] | None,
    first_call: float,
    law_seconds: float | None,
    workload_steps: int,
    budget: int,
) -> JSONObject:
    """The compiled example's figures and a ``fuzz`` race of the compiled faulty law against
    the built-in mutant of its fault (``printed-eq3``).

    ``workload_steps`` are the aircraft-steps the example ran in ``law_seconds`` (timed in
    turn with the built-in kernel, by :func:`run_benchmarks`); ``first_call`` is numba
    compiling the law or loading it from its cache. The race runs each campaign in full
    (search, shrink, triage, report), twice in turn, and keeps each one's shorter wall time.
    """
    if examples is None or len(examples) != 2 or law_seconds is None:
        return {"compiled_example": "not measured: no examples/ next to the package"}
    faulty = examples[1]
    mutant = MUTANTS["printed-eq3"]
    race: dict[str, JSONObject] = {}
    with tempfile.TemporaryDirectory(prefix="fovca-bench-") as tmp:
        for turn in range(2):
            for name, controller, spec, mutant_name in (
                ("mutant", mutant.law, controller_spec(mutant.law), mutant.name),
                ("compiled", faulty, {"import": FAULTY_COMPILED}, None),
            ):
                config = FuzzConfig(
                    space=PairSpace(), controller=controller, controller_spec=spec,
                    budget=budget, mutant=mutant_name, max_reports=1,
                )  # fmt: skip
                tick = time.perf_counter()
                summary = fuzz(config, Path(tmp) / f"{name}-{turn}")
                wall = time.perf_counter() - tick
                best = race.get(name, {}).get("wall_s", float("inf"))
                race[name] = {
                    "first_counterexample_at": summary.first_counterexample_at,
                    "simulations": summary.simulations,
                    "wall_s": min(best, wall),
                }
    return {
        "compiled_example_aircraft_steps_per_s": workload_steps / law_seconds,
        "compiled_example_first_call_s": first_call,
        "compiled_fuzz_race": {
            **race,
            "same_first_counterexample": race["mutant"]["first_counterexample_at"]
            == race["compiled"]["first_counterexample_at"],
            "wall_ratio": race["compiled"]["wall_s"] / race["mutant"]["wall_s"],
            "workload": f"fovca fuzz --budget {budget} on the pair space (cem, seed 0), "
            f"--mutant printed-eq3 against --controller {FAULTY_COMPILED}, serial, best of 2 each",
        },
    }


BENCH_SPEC = "always((gap >= 0.5) and (blind >= 0.5 implies eventually[0:2] (blind < 0.5)))"
"""The spec of the requirement figures: the issue's, with a nested bounded operator."""


SEARCH_SPEC = "always(gap >= 1.25)"
"""The spec of the issue's fuzz campaign: a search figure beside ``--property separation``."""


def spec_benchmarks(quick: bool, repeats: int) -> JSONObject:
    """Traces per second of the vectorised STL evaluator and of rtamt's offline monitor, on
    the same recorded traces (pair space, 1200 samples each), and their largest difference."""
    traces = 16 if quick else 64
    space = PairSpace(steps=1199)
    encounters = space.decode(np.random.default_rng(0).random((traces, space.dim)))
    spec = parse_spec(BENCH_SPEC)
    signals, _ = batch_signals(encounters.q0, encounters.theta0, encounters.dest,
                               encounters.steps, encounters.params[0], paper_law,
                               spec.signals)  # fmt: skip
    ours: list[Array] = []
    t_ours = _best_of(repeats, lambda: ours.append(robustness(spec, signals)))
    runs = [signals.run(b) for b in range(traces)]
    data = [{k: v.tolist() for k, v in run.items()} for run in runs]
    monitor = rtamt_spec(BENCH_SPEC, signals.dt)
    theirs: list[float] = []
    t_rtamt = _best_of(1, lambda: theirs.extend(monitor.evaluate(d)[0][1] for d in data))
    points = np.random.default_rng(1).random((64 if quick else 256, PairSpace().dim))
    space = PairSpace(steps=1000)
    evaluators = {
        "gap": Evaluator(space, paper_law, RequirementProperty(spec=parse_spec(SEARCH_SPEC))),
        "nested": Evaluator(space, paper_law, RequirementProperty(spec=spec)),
        "separation": Evaluator(space, paper_law, "separation"),
    }
    for evaluator in evaluators.values():
        evaluator(points[:2])  # compile the recorder (or load numba's cache)
    searched = _best_of_each(
        repeats, {name: functools.partial(ev, points) for name, ev in evaluators.items()}
    )
    return {
        "spec_search_sims_per_s": len(points) / searched["gap"],
        "nested_spec_search_sims_per_s": len(points) / searched["nested"],
        "separation_search_sims_per_s": len(points) / searched["separation"],
        # the target is a ratio: both rates from this one run, timed in turn
        "spec_vs_separation_ratio": searched["separation"] / searched["gap"],
        "nested_spec_vs_separation_ratio": searched["separation"] / searched["nested"],
        "spec_traces_per_s": traces / t_ours,
        "rtamt_traces_per_s": traces / t_rtamt,
        "spec_speedup_over_rtamt": t_rtamt / t_ours,
        "spec_max_abs_difference": float(np.max(np.abs(ours[-1] - np.array(theirs)))),
        "spec_workload": f"{BENCH_SPEC!r} on {traces} recorded pair-space traces of "
        f"{signals.width} samples: the vectorised evaluator (one batch, best of {repeats}) and "
        "rtamt's discrete-time offline monitor (trace by trace, once), same traces",
        "spec_search_workload": f"the search's evaluator on {len(points)} pair-space points "
        f"of 1000 steps, best of {repeats}, in turn: {SEARCH_SPEC!r} and the spec above "
        "(recorded batches) and --property separation (the kernel)",
    }


def run_benchmarks(quick: bool = False, repeats: int = 3, campaigns: bool = True) -> JSONObject:
    """Measure kernel throughput for N = 2 (Fig. 5 workload) and N = 10, and the reference."""
    params = Params()
    n2_runs, n2_steps = (100, 360) if quick else (1000, 3600)
    n10_runs, n10_steps = (10, 100) if quick else (100, 1000)
    ref_steps = 200 if quick else 3600

    start = time.perf_counter()
    simulate_batch(*_stack([fig5_scenario(0, 0)]), 2, params, paper_law)
    first_call = time.perf_counter() - start

    fig5 = _stack([fig5_scenario(0, i) for i in range(n2_runs)])
    compiled_laws = _compiled_examples()
    works: dict[str, Callable[[], object]] = {
        "kernel": lambda: simulate_batch(*fig5, n2_steps, params, paper_law, False)
    }
    compiled_first_call = 0.0
    if compiled_laws:
        tick = time.perf_counter()
        simulate_batch(*_stack([fig5_scenario(0, 0)]), 2, params, compiled_laws[0])
        compiled_first_call = time.perf_counter() - tick
        works["compiled"] = lambda: simulate_batch(*fig5, n2_steps, params, compiled_laws[0], False)
    n2_times = _best_of_each(repeats, works)  # the built-in and the compiled law in turn
    t_n2 = n2_times["kernel"]
    t_n2_monitored = _best_of(repeats, lambda: simulate_batch(*fig5, n2_steps, params, paper_law))
    swarms = _stack([swarm(10, 0, i, params) for i in range(n10_runs)])
    t_n10 = _best_of(repeats, lambda: simulate_batch(*swarms, n10_steps, params, paper_law, False))
    reference = fig5_scenario(0, 0, steps=ref_steps)
    t_ref = _best_of(1, lambda: simulate(reference, paper_law))
    examples = 100 if quick else 2000
    evaluator = Evaluator(PairSpace(steps=1000), paper_law, "separation")
    t_hyp = _best_of(1, lambda: run_falsifier("hypothesis", evaluator, examples, seed=0))

    n2_rate = n2_runs * n2_steps * 2 / t_n2
    ref_rate = ref_steps * 2 / t_ref
    campaign = campaign_benchmarks(2000 if quick else 20_000) if campaigns else {}
    controllers = controller_benchmarks(quick, repeats)
    compiled = compiled_benchmarks(
        compiled_laws, compiled_first_call, n2_times.get("compiled"), n2_runs * n2_steps * 2,
        1000 if quick else 10_000,
    )  # fmt: skip
    requirement = spec_benchmarks(quick, repeats)
    return {
        **campaign,
        **controllers,
        **requirement,
        **compiled,
        "kernel_n2_aircraft_steps_per_s": n2_rate,
        "kernel_n2_monitored_aircraft_steps_per_s": n2_runs * n2_steps * 2 / t_n2_monitored,
        "kernel_n10_aircraft_steps_per_s": n10_runs * n10_steps * 10 / t_n10,
        "hypothesis_examples_per_s": examples / t_hyp,
        "reference_n2_aircraft_steps_per_s": ref_rate,
        "kernel_speedup_over_reference": n2_rate / ref_rate,
        "kernel_first_call_s": first_call,
        "workloads": {
            "kernel_n2": f"{n2_runs} Fig. 5 encounters x {n2_steps} steps, best of {repeats}, "
            "separation only",
            "kernel_n2_monitored": "the same, folding all four property margins",
            "hypothesis": f"{examples} hypothesis examples, pair space, 2 aircraft x 1000 steps",
            "kernel_n10": f"{n10_runs} swarms of 10 x {n10_steps} steps, best of {repeats}, "
            "separation only",
            "reference_n2": f"1 Fig. 5 encounter x {ref_steps} steps on the generic engine",
            "engine_overhead": "lean engine time per encounter-step over the controller's own "
            f"time per call: {OVERHEAD_BATCH} Fig. 5 encounters stepped in lockstep (as a "
            "campaign's batch), all four margins folded (separation_only: as a campaign of "
            "separation); own time: direct calls on states the "
            "engine visited (dropped: each answer freed at once); a controller returning "
            "zeros and the paper's law as a plain callable",
            "batched_example": "examples/batched_paper_law.py on the batched engine, 1000 "
            "Fig. 5 encounters (B=1000, N=2), separation only (monitored: all four margins)",
            "compiled_example": "examples/compiled_paper_law.py on the kernel_n2 workload",
        },
        "threads": 1,
        "quick": quick,
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "processor": platform.machine(),
        },
    }
