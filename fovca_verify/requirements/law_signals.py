"""Signals of the law's own sensing: what aircraft i makes of aircraft j (eqs. 3, 7–9, 24).

Directed pair signals, named ``NAME_i_j`` with ``i != j`` (aircraft i's view of j), one value
per sample, computed from the sampled states with the functions the paper's law uses
(:func:`~fovca_verify.model.geometry.angle_between` on the heading and the offset to j,
:func:`~fovca_verify.model.geometry.angle_weight`,
:func:`~fovca_verify.model.geometry.range_weight`):

* ``bearing_i_j`` (rad, in ``[0, pi]``) — ``lambda_ij``, the angle between i's heading and the
  direction to j (eq. 3, faithful reading; the controller under test may read it otherwise);
* ``beta_a_i_j``, ``beta_d_i_j`` (1) — the weights of eqs. (8) and (7);
* ``weight_i_j`` (1) — their product ``beta_a beta_d``, the weight of j in i's law (eq. 6);
* ``sees_i_j`` (1 or 0) — 1 when j is inside i's sensing: ``lambda_ij <= alpha_s`` and
  ``d_ij < R_s`` (Sec. II);
* ``climb_away_i_j`` (m/s) — ``l_i sign(z_i - z_j)``, i's climb command along the vertical
  direction away from j (the sign of eq. 24; 0 at equal heights); negative: i climbs or
  descends towards j.

They describe the paper's sensing for the sampled states whatever the controller (which may
be any law); the weights are those the paper's law gives the pair in those states.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

import numpy as np

from ..model.geometry import (
    Array,
    angle_between,
    angle_weight,
    heading_vectors,
    range_weight,
    surface_gap,
)
from ..model.params import Params

__all__ = [
    "DIRECTED_SIGNALS",
    "directed_name_problem",
    "directed_names",
    "directed_signals",
    "is_directed_name",
]

DIRECTED_SIGNALS: dict[str, str] = {
    "bearing": "rad, lambda_ij: angle between i's heading and the direction to j (eq. 3)",
    "beta_a": "1, beta_a of j in i's law (eq. 8)",
    "beta_d": "1, beta_d of j in i's law (eq. 7)",
    "weight": "1, beta_a beta_d: the weight of j in i's law (eq. 6)",
    "sees": "1 when j is in i's sensing (lambda_ij <= alpha_s and d_ij < R_s), else 0",
    "climb_away": "m/s, l_i sign(z_i - z_j): i's climb away from j (eq. 24's sign)",
}
"""Directed pair signals, named ``NAME_i_j`` with ``i != j`` (i's view of j)."""

_DIRECTED = re.compile(r"^(bearing|beta_a|beta_d|weight|sees|climb_away)_(\d+)_(\d+)$")


def directed_names(n_aircraft: int) -> list[str]:
    """Every directed pair signal of a fleet of ``n_aircraft``, kind by kind."""
    pairs = [(i, j) for i in range(n_aircraft) for j in range(n_aircraft) if i != j]
    return [f"{kind}_{i}_{j}" for kind in DIRECTED_SIGNALS for i, j in pairs]


def is_directed_name(name: str) -> bool:
    """Whether ``name`` has the form ``NAME_i_j`` of a directed pair signal."""
    return _DIRECTED.match(name) is not None


def directed_name_problem(name: str, n_aircraft: int | None) -> str | None:
    """What is wrong with the directed signal ``name`` (for this fleet), or None."""
    match = _DIRECTED.match(name)
    if match is None:
        return f"signal {name!r:.60}: not a directed pair signal"
    i, j = int(match.group(2)), int(match.group(3))
    if i == j:
        return f"signal {name!r}: a directed pair signal needs two aircraft i != j"
    if n_aircraft is not None and max(i, j) >= n_aircraft:
        return f"signal {name!r}: aircraft {max(i, j)} is not in a fleet of {n_aircraft}"
    return None


def directed_signals(
    q: Array, theta: Array, l: Array, params: Params, wanted: Iterable[str]
) -> dict[str, np.ndarray]:
    r"""The directed pair signals of ``wanted`` (other names are skipped), each ``(B, T)``.

    Eqs. (3), (7), (8) and the sign of eq. (24), per sample:

    .. math::

        \lambda_{ij} = \angle(h_i,\, q_j - q_i), \quad
        \beta_{a_j} = \beta\Big(\frac{\alpha_s - |\lambda_{ij}|}{\alpha_s - \pi/2}\Big), \quad
        \beta_{d_j} = \beta\Big(\frac{R_s - d_{ij}}{R_s - R_a}\Big), \quad
        \text{climb\_away}_{ij} = l_i \operatorname{sign}(z_i - z_j)

    Parameters
    ----------
    q, theta, l : Array
        Sampled positions ``(B, T, N, 3)``, headings ``(B, T, N)`` and climb commands
        ``(B, T, N)``.
    params : Params
        ``r``, ``alpha_s``, ``R_a``, ``R_s``.
    wanted : iterable of str
        Signal names; those of :data:`DIRECTED_SIGNALS`' form are computed.
    """
    kinds: dict[tuple[int, int], set[str]] = {}
    for name in wanted:
        match = _DIRECTED.match(name)
        if match is not None:
            kinds.setdefault((int(match.group(2)), int(match.group(3))), set()).add(match[1])
    out: dict[str, np.ndarray] = {}
    for (i, j), needed in kinds.items():  # each pair's geometry once, whatever it feeds
        offset = q[:, :, j] - q[:, :, i]  # from i towards j
        per_kind: dict[str, np.ndarray] = {}
        if "climb_away" in needed:
            per_kind["climb_away"] = l[:, :, i] * np.sign(-offset[..., 2])
        if needed - {"climb_away"}:
            lam = angle_between(heading_vectors(theta[:, :, i]), offset)
            gap = surface_gap(np.sqrt(np.einsum("...k,...k->...", offset, offset)), params)
            per_kind["bearing"] = lam
            per_kind["sees"] = ((lam <= params.alpha_s) & (gap < params.R_s)) * 1.0
            if needed & {"beta_a", "beta_d", "weight"}:
                per_kind["beta_a"] = angle_weight(lam, params)
                per_kind["beta_d"] = range_weight(gap, params)
                per_kind["weight"] = per_kind["beta_a"] * per_kind["beta_d"]
        out |= {f"{kind}_{i}_{j}": per_kind[kind] for kind in needed}
    return out
