"""The memory a campaign will need, estimated up front and compared with what the machine has.

The search itself holds little: the kernel folds each run's margins as it goes, so a task of
``TASK_SIZE`` runs keeps ``O(TASK_SIZE x N)`` numbers, whatever the step count. What grows
with the steps is *trace recording*: a controller that is not built in runs on the generic
engine, which keeps every state of the run (``steps + 1`` samples), and triage's sampled-data
tier keeps :data:`~fovca_verify.findings.triage.SUBSTEPS` samples per step of each finding.
A sample of ``N`` aircraft holds the states (``4N`` numbers), the sensing weights and
bearings (``2N^2``) and the per-pair gaps (``P = N(N-1)/2``, a few each), and a step its
command and that command's Python objects. Measured with ``tracemalloc`` (after a first run,
so that imports are not counted), a recorded run costs at most :func:`trace_bytes`: at
``N = 2``, triage of 400 steps peaks at 16.4 MB (21.9 MB estimated) and the generic engine's
run at 0.6 MB (1.0 MB); at ``N = 6``, 200 steps, 53.0 MB (71.6 MB) and 1.0 MB (1.4 MB).
"""

from __future__ import annotations

import os
import resource
from pathlib import Path

from ..errors import EnvironmentFault
from ..findings.triage import SUBSTEPS
from ..search.tasks import TASK_SIZE

__all__ = [
    "STEP_BYTES",
    "available_bytes",
    "campaign_bytes",
    "check_memory",
    "trace_bytes",
]

STEP_BYTES = 2048
"""A recorded step's command: three arrays and the Python objects around them."""


def trace_bytes(n: int, steps: int, per_step: int = 1) -> int:
    """Bytes a recorded run of ``n`` aircraft and ``steps`` steps, ``per_step`` samples per
    step, costs at most (the module's measured bound)."""
    pairs = n * (n - 1) // 2
    sample = 8 * 4 * (7 * n + 2 * n * n + 4 * pairs)
    return steps * STEP_BYTES + (steps * per_step + 1) * sample


def campaign_bytes(
    n: int, steps: int, *, kernel: bool, triaged: bool, reports: int, workers: int
) -> tuple[int, str]:
    """The peak bytes of a campaign on this machine, and how they were counted.

    Parameters
    ----------
    n, steps : int
        Aircraft per encounter and steps per simulation.
    kernel : bool
        Whether the controller runs on the compiled kernel (no trace) or the generic engine.
    triaged : bool
        Whether findings are triaged (:data:`~fovca_verify.findings.triage.SUBSTEPS` samples
        per step).
    reports : int
        Findings written at most (``max_reports``).
    workers : int
        Tasks run at once on this machine (a remote cluster's memory is its own).

    Notes
    -----
    The search phase runs ``workers`` tasks at once; the driver then shrinks, triages and
    plots each finding one at a time. The peak is the larger of the two phases.
    """
    # the kernel keeps a few arrays per run and no trace; the generic engine the whole run
    per_task = TASK_SIZE * 8 * (20 * n + 64) if kernel else trace_bytes(n, steps)
    post = trace_bytes(n, steps, SUBSTEPS if triaged else 1) if reports else 0
    how = (
        f"fleet {n} x {steps} steps: {workers} worker(s) x {_size(per_task)} per task, "
        f"then {_size(post)} to record a finding's trace"
        + (f" ({SUBSTEPS} samples per step for triage)" if triaged else "")
    )
    return max(workers * per_task, post), how


def available_bytes() -> tuple[int, str]:
    """The memory a run may still take, and where the figure comes from.

    The smallest of ``MemAvailable`` (``/proc/meminfo``, else free pages from ``sysconf``),
    a cgroup's ``memory.max`` less its ``memory.current``, and ``RLIMIT_AS``.
    """
    limits: list[tuple[int, str]] = []
    meminfo = _meminfo_available()
    if meminfo is not None:
        limits.append((meminfo, "MemAvailable in /proc/meminfo"))
    else:
        try:
            pages = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
            limits.append((pages, "free physical pages (sysconf)"))
        except (ValueError, OSError):
            pass
    cgroup = Path("/sys/fs/cgroup")
    try:
        top = (cgroup / "memory.max").read_text().strip()
        if top != "max":
            used = int((cgroup / "memory.current").read_text())
            limits.append((int(top) - used, "the cgroup's memory.max"))
    except (OSError, ValueError):
        pass
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        limits.append((soft, "RLIMIT_AS (ulimit -v)"))
    return min(limits) if limits else (2**63, "no limit known")


def _meminfo_available() -> int | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def check_memory(estimate: tuple[int, str], what: str) -> None:
    """Refuse up front (:class:`~fovca_verify.errors.EnvironmentFault`) a request whose
    arrays would not fit, with the estimate and the limit, rather than be killed halfway.

    Parameters
    ----------
    estimate : (int, str)
        The bytes needed and how they were counted (:func:`campaign_bytes`).
    what : str
        What is refused, for the message (``"this campaign"``).
    """
    need, how = estimate
    limit, source = available_bytes()
    if need > limit:
        raise EnvironmentFault(
            f"memory: {what} needs an estimated {_size(need)} ({how}) but {_size(limit)} is "
            f"available ({source})",
            kept="nothing; it was refused before it started (fewer steps, a smaller fleet, "
            "fewer workers or no triage need less)",
            resumable=False,
            retry=False,
        )


def _size(count: int) -> str:
    for unit, scale in (("GB", 1 << 30), ("MB", 1 << 20), ("KB", 1 << 10)):
        if count >= scale:
            return f"{count / scale:.1f} {unit}"
    return f"{count} B"
