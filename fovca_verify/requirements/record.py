"""The signals of a batch of runs, for a requirement: recorded by the kernel, or traced.

A built-in property is folded while the kernel runs; a requirement reads whole signals. For
the laws the kernel runs (the built-in laws and ``@compiled`` controllers) in the ideal world,
:func:`batch_signals` has the kernel record the signals a requirement names at every sample
as it steps the batch (:func:`~fovca_verify.engines.kernel.record_channels`: the kernel's own
step, no second copy of it); other controllers and worlds run on the generic engine, one
:class:`~fovca_verify.engines.reference.Trace` each (:func:`scenario_signals`).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..engines.compiled import runs_on_kernel
from ..engines.kernel import STATUS_NONFINITE, record_channels
from ..engines.reference import simulate
from ..model.geometry import Array
from ..model.law import Controller
from ..model.params import Params
from ..model.scenarios import Scenario
from ..model.world import IDEAL, World
from .signals import Signals, channel_table, signal_names, signals_from_channels, signals_from_trace

__all__ = ["batch_signals", "records_on_kernel", "scenario_signals"]


def records_on_kernel(controller: Controller, world: World = IDEAL) -> bool:
    """Whether :func:`batch_signals` runs ``controller`` in ``world`` (a kernel law, ideal)."""
    return runs_on_kernel(controller) and world.is_ideal


def batch_signals(
    q0: Array, theta0: Array, dest: Array, steps: int, params: Params,
    controller: Controller, names: Iterable[str] | None = None,
) -> tuple[Signals, np.ndarray]:  # fmt: skip
    """The signals ``names`` (default: all) of a batch recorded by the kernel (a kernel law,
    the ideal world; shapes as :func:`~fovca_verify.engines.kernel.simulate_batch`), and which
    runs went non-finite."""
    if not runs_on_kernel(controller):
        raise TypeError("batch_signals runs the built-in laws and @compiled controllers")
    n = np.shape(theta0)[1]
    wanted = signal_names(n) if names is None else list(dict.fromkeys(names))
    result, values = record_channels(q0, theta0, dest, steps, params, controller,
                                     channel_table(wanted, n))  # fmt: skip
    signals = signals_from_channels(values, wanted, result.steps_done + 1, params, n)
    return signals, result.status == STATUS_NONFINITE


def scenario_signals(
    scenario: Scenario, controller: Controller, names: Iterable[str] | None = None
) -> tuple[Signals, bool]:
    """One scenario's signals on the generic engine (any controller, any world), and whether
    the run went non-finite."""
    trace = simulate(scenario, controller)
    return signals_from_trace(trace, names), trace.status == "nonfinite"
