"""Witnesses: mutual-blind states, re-checked with the package's controller."""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any, TypedDict

import numpy as np

from ...model.geometry import in_field_of_view, sensing_weights, velocities
from ...model.law import PaperLaw
from ...model.params import Params
from .numbers import reachable_climb

__all__ = [
    "RecheckedState",
    "blind_state",
    "find_witness",
    "point_witness",
    "recheck_state",
    "with_third_aircraft",
]

# -- witnesses, re-checked with the package's controller ---------------------------------------


class RecheckedState(TypedDict):
    """A state run through the law: is the pair blind, and its shares and range rate."""

    both_blind: bool
    range_rate: float
    share_i: float
    share_j: float
    gap: float
    bearings_deg: list[float]
    i_senses: list[float]
    commands: dict[str, list[float]]


def recheck_state(
    q: np.ndarray, theta: np.ndarray, dest: np.ndarray, params: Params, law: PaperLaw
) -> RecheckedState:
    """Aircraft 0 and 1 blind to each other? Their shares and range rate under the law."""
    weights, lam, gaps = sensing_weights(q, theta, params, law.bearing)
    cmd = law(q, theta, dest, params)
    qdot = velocities(theta, cmd.v, cmd.l)
    n = (q[0] - q[1]) / np.linalg.norm(q[0] - q[1])
    seen = in_field_of_view(lam, params)
    pair_weights = (weights[0, 1], weights[1, 0])
    return {
        "both_blind": bool(not seen[0, 1] and not seen[1, 0] and pair_weights == (0.0, 0.0)),
        "range_rate": float(n @ (qdot[0] - qdot[1])),
        "share_i": float(n @ qdot[0]),
        "share_j": float(-n @ qdot[1]),
        "gap": float(gaps[0, 1]),
        "bearings_deg": [float(np.degrees(lam[0, 1])), float(np.degrees(lam[1, 0]))],
        "i_senses": [float(w) for w in weights[0, 2:]],
        "commands": {"v": cmd.v.tolist(), "l": cmd.l.tolist(), "u": cmd.u.tolist()},
    }


def blind_state(
    c: float, params: Params, gap: float = 1.0, e: float | None = None, lam: float = -1.0
) -> tuple[np.ndarray, ...]:
    """A mutual-blind pair with ``h_i . n = h_j . (-n) = c``, elevation ``e`` of ``n``.

    ``q_j = 0``, ``q_i = (2r + gap) n``, ``n = (c, sqrt(cos^2 e - c^2), sin e)`` (default
    ``e = acos c``); ``th_i = 0``, ``th_j = pi``. The destinations ask for ``l_i = lam l_sat``
    and ``l_j = -lam l_sat`` through the navigation term (saturated for ``|lam| = 1``).
    """
    el = math.acos(min(max(c, -1.0), 1.0)) if e is None else e
    n = np.array([c, math.sqrt(max(math.cos(el) ** 2 - c * c, 0.0)), math.sin(el)])
    q = np.array([(2.0 * params.r + gap) * n, np.zeros(3)])
    theta = np.array([0.0, math.pi])
    gain = 2.0 * params.K_z * params.K_nav
    drop = (
        lam * params.l_sat(params.v_plus) / gain + (lam if abs(lam) == 1.0 else 0.0)
        if gain > 0
        else 0.0
    )
    dest = q + np.array([[0.0, 0.0, drop], [0.0, 0.0, -drop]])
    return q, theta, dest


def with_third_aircraft(
    q: np.ndarray, theta: np.ndarray, dest: np.ndarray, params: Params, lam: float, near: bool
) -> tuple[np.ndarray, ...]:
    """Add aircraft k ahead of i, 45 deg above (``lam < 0``) or below it; its destination is
    its own position. ``near``: so close that i senses it (``beta_a = beta_d = 1``) and its
    avoidance term drives ``l_i`` towards ``lam l_sat`` even with ``K_nav = 0``; else beyond
    ``R_s``, unsensed (the navigation term drives, as for two aircraft)."""
    up = -1.0 if lam > 0 else 1.0
    gap = min(0.5, 0.5 * params.R_s) if near else params.R_s + 1.0
    k = q[0] + (2.0 * params.r + gap) * np.array([math.sqrt(0.5), 0.0, up * math.sqrt(0.5)])
    return np.vstack([q, k]), np.append(theta, 0.0), np.vstack([dest, k])


def point_witness(
    point: tuple[Fraction, ...], params: Params, aircraft: int, law: PaperLaw
) -> dict[str, Any] | None:
    """The state of a negative point ``(c, e, lam)`` of the prover, re-checked; or None."""
    c, e, lam = (float(x) for x in point)
    gap = min(1.0, 0.5 * params.R_s)
    q, theta, dest = blind_state(c, params, gap, e, lam)
    where = {"c": c, "e": e, "lam": lam}
    if aircraft == 2:
        return _rechecked((q, theta, dest), params, law, aircraft, where)
    for near in (True, False):
        state = with_third_aircraft(q, theta, dest, params, lam, near)
        found = _rechecked(state, params, law, aircraft, where)
        if found is not None:
            return found
    return None


def _rechecked(
    state: tuple[np.ndarray, ...], params: Params, law: PaperLaw, aircraft: int,
    where: dict[str, float],
) -> dict[str, Any] | None:  # fmt: skip
    q, theta, dest = state
    check = recheck_state(q, theta, dest, params, law)
    # two aircraft: the pair's range rate; N >= 3: i's own share (the statement of P1-N)
    closing = check["range_rate"] if aircraft == 2 else check["share_i"]
    if check["both_blind"] and closing < 0.0:
        return {**where, "aircraft": len(q), "q": q.tolist(), "theta": theta.tolist(),
                "dest": dest.tolist(), **check}  # fmt: skip
    return None


def find_witness(
    params: Params, law: PaperLaw = PaperLaw(), aircraft: int = 2
) -> dict[str, Any] | None:
    """A mutual-blind state closing the range, found along ``e = acos c`` and re-checked."""
    sigma = reachable_climb(params, aircraft)
    s = -math.cos(params.alpha_s)
    start = max(s, -1.0 / math.sqrt(1.0 + sigma * sigma))
    delta = 0.25 * (1.0 - start)
    while delta > 1e-13:
        c = start + delta
        if c < 1.0 and c - sigma * math.sqrt(1.0 - c * c) < 0.0:
            found = point_witness((Fraction(c), Fraction(math.acos(c)), Fraction(-1)), params,
                                  aircraft, law)  # fmt: skip
            if found is not None:
                return found
        delta *= 0.5
    return None
