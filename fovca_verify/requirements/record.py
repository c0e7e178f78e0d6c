"""The signals of a batch of runs, for a requirement: recorded by the kernel, or traced.

A built-in property is folded while the kernel runs; a requirement reads whole signals. For
the laws the kernel runs (the built-in laws and ``@compiled`` controllers), in any world,
:func:`batch_signals` has the kernel record the signals a requirement names at every sample
as it steps the batch (:func:`~fovca_verify.engines.kernel.record_channels`: the kernel's own
step, no second copy of it), as the built-in properties' margins are; other controllers run
on the generic engine, one :class:`~fovca_verify.engines.reference.Trace` each.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..engines.compiled import runs_on_kernel
from ..engines.kernel import STATUS_NONFINITE, record_channels
from ..model.disturbance import DisturbancePoints
from ..model.geometry import Array
from ..model.law import Controller
from ..model.params import Params
from ..model.world import IDEAL, World
from .signals import Signals, channel_table, signal_names, signals_from_channels

__all__ = ["batch_signals"]


def batch_signals(
    q0: Array, theta0: Array, dest: Array, steps: int, params: Params,
    controller: Controller, names: Iterable[str] | None = None, world: World = IDEAL,
    disturbances: DisturbancePoints = (None, None, None),
) -> tuple[Signals, np.ndarray]:  # fmt: skip
    """The signals ``names`` (default: all) of a batch recorded by the kernel (a kernel law,
    in ``world`` with the adversarial ``disturbances``; shapes as
    :func:`~fovca_verify.engines.kernel.simulate_batch`), and which runs went non-finite."""
    if not runs_on_kernel(controller):
        raise TypeError("batch_signals runs the built-in laws and @compiled controllers")
    n = np.shape(theta0)[1]
    wanted = signal_names(n) if names is None else list(dict.fromkeys(names))
    result, values = record_channels(q0, theta0, dest, steps, params, controller,
                                     channel_table(wanted, n), world, disturbances)  # fmt: skip
    signals = signals_from_channels(values, wanted, result.steps_done + 1, params, n)
    return signals, result.status == STATUS_NONFINITE
