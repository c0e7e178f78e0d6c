"""Who sees whom over a run: the sensing timeline a plot draws, as plain arrays.

At every sample ``k`` of a :class:`~fovca_verify.engines.reference.Trace` (the ``T + 1``
sampled states, as the requirement signals have them) aircraft ``i`` has ``j`` in its field of
view when the faithful bearing of eq. (3) is within the half-angle, ``lambda_ij <= alpha_s``;
the pair ``i < j`` is mutually blind when the requirement signal ``blind_i_j`` is 1 (both
outside each other's field of view while approaching). The worst moment is the one a finding
records (a built-in property's), else the sample of the smallest gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..engines.reference import Trace
from ..model.geometry import Array, angle_between, heading_vectors, in_field_of_view
from ..requirements.signals import signals_from_trace

__all__ = [
    "Interval",
    "SensingTimeline",
    "fov_bearings",
    "intervals",
    "sensing_timeline",
    "worst_sample",
]

Interval = tuple[int, int]
"""The first and last sample (inclusive) of a stretch where a condition holds."""


def intervals(mask: NDArray[np.bool_]) -> tuple[Interval, ...]:
    """The stretches of consecutive True samples of a 1-D mask, as ``(first, last)``.

    Examples
    --------
    >>> intervals(np.array([False, True, True, False, True]))
    ((1, 2), (4, 4))
    """
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(m[1:] != m[:-1])
    return tuple((int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True))


def fov_bearings(q: Array, theta: Array) -> Array:
    r"""The faithful bearings of eq. (3) at every sample, ``[k, i, j]``, ``(T, N, N)``.

    .. math::

        \lambda_{ij}(k) = \angle\big(h_i(k),\; q_j(k) - q_i(k)\big), \qquad
        h_i = (\cos\theta_i, \sin\theta_i, 0)

    :func:`~fovca_verify.model.geometry.bearing` for one sample, over a whole run at once;
    the diagonal is 0.
    """
    offsets = q[:, None, :, :] - q[:, :, None, :]  # [k, i, j] = q_j - q_i
    lam = angle_between(heading_vectors(theta)[:, :, None, :], offsets)
    n = q.shape[1]
    lam[:, np.arange(n), np.arange(n)] = 0.0
    return lam


@dataclass(frozen=True)
class SensingTimeline:
    """Who has whom in view at each sample of one run, and when pairs are mutually blind."""

    times: Array
    """The sample times ``k dt``, ``(T,)``."""
    bearings: Array
    """The faithful ``lambda_ij`` of eq. (3), ``[k, i, j]``, ``(T, N, N)``."""
    in_view: NDArray[np.bool_]
    """``[k, i, j]``: ``j`` inside ``i``'s field of view, ``lambda_ij <= alpha_s``; the
    diagonal False."""
    in_range: NDArray[np.bool_]
    """``[k, i, j]``: the gap ``||q_i - q_j|| - 2r`` below the sensing range ``R_s``."""
    blind: dict[tuple[int, int], Array]
    """Per pair ``i < j``: the signal ``blind_i_j`` (1 or 0), ``(T,)``."""
    gaps: dict[tuple[int, int], Array]
    """Per pair ``i < j``: the signal ``gap_i_j``, ``(T,)``."""
    worst: int
    """The sample drawn as the worst moment."""
    worst_reason: str
    """Why that sample: ``smallest gap`` or the finding's property."""

    @property
    def n_aircraft(self) -> int:
        return int(self.in_view.shape[1])

    def sees(self, i: int, j: int) -> tuple[Interval, ...]:
        """The stretches of samples where ``i`` has ``j`` in its field of view."""
        return intervals(self.in_view[:, i, j])

    def mutually_blind(self, i: int, j: int) -> tuple[Interval, ...]:
        """The stretches where the pair of ``i`` and ``j`` is mutually blind (either order)."""
        return intervals(self.blind[min(i, j), max(i, j)] >= 0.5)


def worst_sample(trace: Trace, worst_time: float | None = None) -> int:
    """The sample nearest ``worst_time`` (a finding's worst moment), else that of the
    smallest sampled gap over pairs; within the run's samples."""
    samples = trace.steps_done + 1
    if worst_time is not None and math.isfinite(worst_time):
        return int(min(max(round(worst_time / trace.params.dt), 0), samples - 1))
    n = trace.q.shape[1]
    if n < 2:
        return 0
    i, j = np.triu_indices(n, k=1)
    q = trace.q[:samples]
    distance = np.linalg.norm(q[:, j] - q[:, i], axis=-1)
    per_sample = np.where(np.isfinite(distance), distance, np.inf).min(axis=1)
    return int(np.argmin(per_sample))


def sensing_timeline(
    trace: Trace, worst_time: float | None = None, worst_reason: str = "smallest gap"
) -> SensingTimeline:
    """The sensing timeline of ``trace`` (see :class:`SensingTimeline`).

    ``worst_time`` is a finding's worst moment (``worst_reason`` says whose); without it the
    sample of the smallest gap is the worst.
    """
    samples = trace.steps_done + 1
    q, theta, params = trace.q[:samples], trace.theta[:samples], trace.params
    n = q.shape[1]
    with np.errstate(invalid="ignore"):
        lam = fov_bearings(q, theta)
        in_view = in_field_of_view(lam, params)
        gap = np.linalg.norm(q[:, None] - q[:, :, None], axis=-1) - 2.0 * params.r
        in_range = gap < params.R_s
    diagonal = np.arange(n)
    in_view[:, diagonal, diagonal] = False
    in_range[:, diagonal, diagonal] = False
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    names = [f"{kind}_{i}_{j}" for i, j in pairs for kind in ("blind", "gap")]
    signals = signals_from_trace(trace, names) if pairs else None
    blind = {p: signals[f"blind_{p[0]}_{p[1]}"][0] for p in pairs} if signals else {}
    gaps = {p: signals[f"gap_{p[0]}_{p[1]}"][0] for p in pairs} if signals else {}
    reason = worst_reason if worst_time is not None else "smallest gap"
    return SensingTimeline(
        times=np.arange(samples, dtype=np.float64) * params.dt, bearings=lam, in_view=in_view,
        in_range=in_range, blind=blind, gaps=gaps, worst=worst_sample(trace, worst_time),
        worst_reason=reason,
    )  # fmt: skip
