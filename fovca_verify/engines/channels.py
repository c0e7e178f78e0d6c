"""A run's signals at each sample, in compiled code: the one computation of the signal vocabulary.

The signals a requirement reads (:mod:`fovca_verify.requirements.signals` names them and
documents their units) are computed here, sample by sample, from a state and the commands
applied from it: inside the kernel's stepping loop when it records a batch
(:func:`~fovca_verify.engines.kernel.record_channels`), and over stored states for a trace of
the generic engine (:func:`channels_of_states`). A *channel* is one signal, a row
``(kind, index)`` of a channel table: ``kind`` one of :data:`CHANNEL_KINDS`, ``index`` -1 for
the fleet-level signal, else the pair's index (pairs ``i < j`` in row-major order, as
``numpy.triu_indices(N, 1)``) or the aircraft's. Only the channels asked for are computed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .kernel_steps import range_rate

__all__ = [
    "CHANNEL_KINDS",
    "CH_BLIND",
    "CH_GAP",
    "CH_HEADING",
    "CH_L",
    "CH_RANGE_RATE",
    "CH_U",
    "CH_V",
    "CH_X",
    "CH_Y",
    "CH_Z",
    "CH_Z_DEV",
    "FLEET",
    "PAIR_KINDS",
    "STATE_KINDS",
    "channels_of_states",
    "hold_last",
    "sample_channels",
]

CHANNEL_KINDS = ("gap", "range_rate", "blind", "u", "l", "v", "z_dev", "x", "y", "z", "heading")
"""The kinds of channel, in code order: three of pairs, four of aircraft, then an aircraft's
sampled state (position and heading: :data:`STATE_KINDS`)."""
CH_GAP, CH_RANGE_RATE, CH_BLIND, CH_U, CH_L, CH_V, CH_Z_DEV = range(7)
CH_X, CH_Y, CH_Z, CH_HEADING = range(7, 11)
STATE_KINDS = CHANNEL_KINDS[CH_X:]
"""An aircraft's state at the sample, recorded for the signals computed from states outside
compiled code (:mod:`fovca_verify.requirements.law_signals`); not signals themselves."""
PAIR_KINDS = CHANNEL_KINDS[:3]
"""The kinds computed per pair (the fleet-level one from the pairs)."""
FLEET = -1
"""The index of a fleet-level channel."""


@njit(cache=True, error_model="numpy", inline="always")
def _largest(x, index):
    """``x[index]``, or ``max_i |x_i|`` for :data:`FLEET` (a NaN wins, as in ``numpy.max``)."""
    if index != FLEET:
        return x[index]
    out = 0.0
    for i in range(x.shape[0]):
        if math.isnan(x[i]):
            return x[i]
        out = max(out, abs(x[i]))
    return out


@njit(cache=True, error_model="numpy", inline="always")
def _climbed(q, start, index):
    """``z_i - z_i(0)`` of aircraft ``index``, or its largest magnitude for :data:`FLEET`."""
    if index != FLEET:
        return q[index, 2] - start[index, 2]
    out = 0.0
    for i in range(q.shape[0]):
        a = abs(q[i, 2] - start[i, 2])
        if math.isnan(a):
            return a
        out = max(out, a)
    return out


@njit(cache=True, error_model="numpy", inline="always")
def sample_channels(
    q, start, theta, cos_th, sin_th, u, l, v, wind, cos_alpha, two_r, channels, out, b, k
):  # fmt: skip
    r"""Write the channels of one sample into ``out[:, b, k]``.

    ``q`` (N, 3) and ``theta`` (N) are the state at the sample, ``cos_th``, ``sin_th`` its
    headings' cosines and sines, ``u``,
    ``l``, ``v`` the commands applied from it, ``wind`` (N, 3) each aircraft's wind (zeros:
    none), ``start`` the run's first state. Per pair ``i < j``:

    .. math::

        \mathrm{gap}_{ij} &= \lVert q_i - q_j \rVert - 2r, \qquad
        \mathrm{range\_rate}_{ij} = \frac{(q_i - q_j) \cdot (\dot q_i - \dot q_j)}
            {\lVert q_i - q_j \rVert} \\
        \mathrm{blind}_{ij} &= [\lambda_{ij} > \alpha_s \wedge \lambda_{ji} > \alpha_s
            \wedge \mathrm{range\_rate}_{ij} < 0], \qquad
            \cos\lambda_{ij} = \frac{h_i \cdot (q_j - q_i)}{\lVert q_j - q_i \rVert}

    with eq. (1)'s velocities plus the wind and eq. (3)'s bearing ``lambda`` (faithful: the
    angle between the heading ``h_i`` and the offset, compared through its cosine as the
    kernel's ``blind-approach`` check does). The fleet's ``gap`` is the smallest pair gap
    (the first pair on a tie), its ``range_rate`` that pair's, its ``blind`` the largest
    pair's; the commands' and ``z_dev`` (``z_i - z_i(0)``) fleet values are the largest
    magnitudes over aircraft. With fewer than two aircraft the fleet's ``gap`` and
    ``range_rate`` are ``inf`` and ``blind`` 0.
    """
    n = q.shape[0]
    best_gap, best_rate, any_blind = np.inf, np.inf, 0.0
    for c in range(channels.shape[0]):
        kind, index = channels[c, 0], channels[c, 1]
        if kind >= CH_X:  # an aircraft's state, as it is
            out[c, b, k] = theta[index] if kind == CH_HEADING else q[index, kind - CH_X]
            continue
        if kind > CH_BLIND:  # one aircraft's, or the largest magnitude over aircraft
            if kind == CH_Z_DEV:
                out[c, b, k] = _climbed(q, start, index)
            else:
                out[c, b, k] = _largest(u if kind == CH_U else l if kind == CH_L else v, index)
            continue
        found, p = False, 0
        for i in range(n):  # the pairs in triu order; a pair channel stops at its own
            for j in range(i + 1, n):
                if index in (FLEET, p):
                    dx = q[j, 0] - q[i, 0]
                    dy = q[j, 1] - q[i, 1]
                    dz = q[j, 2] - q[i, 2]
                    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
                    gap = dist - two_r
                    value = gap
                    if kind != CH_GAP:
                        value = range_rate(dx, dy, dz, dist, i, j, cos_th, sin_th, l, v, wind)
                    if kind == CH_BLIND:
                        i_blind = cos_th[i] * dx + sin_th[i] * dy < cos_alpha * dist
                        j_blind = -(cos_th[j] * dx + sin_th[j] * dy) < cos_alpha * dist
                        value = 1.0 if i_blind and j_blind and value < 0.0 else 0.0
                        any_blind = max(any_blind, value)
                    elif p == 0 or (not math.isnan(best_gap) and not gap >= best_gap):
                        best_gap, best_rate = gap, value  # as numpy's argmin: the first NaN wins
                    if index == p:
                        out[c, b, k] = value
                        found = True
                        break
                p += 1
            if found:
                break
        if index == FLEET:
            fleet = best_gap if kind == CH_GAP else best_rate
            out[c, b, k] = any_blind if kind == CH_BLIND else fleet


@njit(cache=True, error_model="numpy")
def hold_last(out, b, last):
    """Every sample of run ``b`` past ``last`` holds sample ``last`` (``out`` (C, B, T))."""
    for c in range(out.shape[0]):
        for k in range(last + 1, out.shape[2]):
            out[c, b, k] = out[c, b, last]


@njit(cache=True, error_model="numpy")
def channels_of_states(q, theta, u, l, v, wind, lengths, cos_alpha, two_r, channels, out):
    """:func:`sample_channels` over stored runs: ``q`` (B, T, N, 3), ``theta``, ``u``, ``l``,
    ``v`` (B, T, N), ``wind`` (B, T, N, 3); run ``b``'s first ``lengths[b]`` samples, the
    rest holding its last (:func:`hold_last`)."""
    batch, width = theta.shape[0], theta.shape[1]
    n = theta.shape[2]
    cos_th, sin_th = np.empty(n), np.empty(n)
    for b in range(batch):
        last = min(max(lengths[b], 1), width) - 1
        for k in range(last + 1):
            for i in range(n):
                cos_th[i] = math.cos(theta[b, k, i])
                sin_th[i] = math.sin(theta[b, k, i])
            sample_channels(q[b, k], q[b, 0], theta[b, k], cos_th, sin_th, u[b, k], l[b, k],
                            v[b, k], wind[b, k], cos_alpha, two_r, channels, out, b, k)  # fmt: skip
        hold_last(out, b, last)
