"""Properties of a run, each as a signed margin (negative: violated), with where and when.

* ``separation`` — ``min ||q_i - q_j|| - 2r`` over time (inside each step) and pairs; a
  collision is a distance below ``2r`` (Sec. II), so it is violated below 0.
* ``blind-approach`` — Proposition 1 along a run: whenever neither aircraft's field of view
  contains the other (``lambda_ij > alpha_s`` and ``lambda_ji > alpha_s``, faithful eq. 3),
  their range must not shrink; the margin is the worst range rate ``d/dt ||q_i - q_j||`` of
  the commanded velocities in such moments.
* ``sensed-blind-approach`` — Proposition 1 from the controller's side: whenever each aircraft
  *perceives* the other outside its field of view (no detection, or a perceived bearing
  beyond ``alpha_s``, through latency, bearing error, range noise, misses and detection
  range: :func:`~fovca_verify.engines.perception.perceived_blind`), their true range must not
  shrink; the margin is the worst true range rate in such moments. With exact perception
  it is ``blind-approach``. It is the statement the ledger's ``T-bearing`` bounds: a bearing
  error up to ``delta*`` keeps it.
* ``input-bounds`` — ``v`` in ``[v_minus, v_plus]`` (eq. 2), ``|l| <= l_sat(v)`` (eq. 12),
  heading in ``[-pi, pi]``: the smallest slack.
* ``turn-bound`` — Proposition 2 locally (eq. 21 with eq. 15's ``2 pi``): where
  ``beta_a beta_d = 1`` for a pair, ``u_i <= -2 pi v_max / d_ij``; the margin is the relative
  slack ``-u_i d_ij / (2 pi v_max) - 1``.

A property that never applied in a run (no blind moment, no full weight) has margin ``inf``.
A run that went non-finite (``status="nonfinite"``) has margin NaN for every property: its
margins are undefined, and a NaN margin is never "not violated" — it is a finding of kind
``numerical-fault`` (:attr:`Margin.kind`).
These functions read a :class:`~fovca_verify.engines.reference.Trace` from the generic engine; the
kernel folds the same margins while it runs (a differential test holds the two together).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.geometry import velocities
from ..model.world import World
from .kernel import KERNEL_PROPERTIES, BatchResult
from .reference import Trace

__all__ = [
    "PROPERTIES",
    "Margin",
    "Property",
    "batch_margins",
    "blind_approach_margin",
    "campaign_properties",
    "finding_kind",
    "input_bounds_margin",
    "is_violated",
    "sensed_blind_approach_margin",
    "separation_margin",
    "trace_margin",
    "trace_margins",
    "turn_bound_margin",
]


@dataclass(frozen=True)
class Margin:
    """A property's margin over one run: negative beyond ``tolerance`` is a violation.

    NaN (a non-finite run) is violated too, of kind ``numerical-fault``.
    """

    property_name: str
    value: float
    time: float | None = None
    where: tuple[int, int] | None = None
    tolerance: float = 0.0

    @property
    def violated(self) -> bool:
        """``not (value >= -tolerance)``: a NaN margin is violated, never a pass."""
        return is_violated(self.value, self.tolerance)

    @property
    def kind(self) -> str:
        """``"numerical-fault"`` for a NaN margin (a non-finite run), else ``"violation"``."""
        return finding_kind(self.value)

    @property
    def applied(self) -> bool:
        """False when the property's condition never arose in the run (margin ``inf``)."""
        return self.value != math.inf

    def to_dict(self) -> dict[str, Any]:
        return {
            "property": self.property_name,
            "margin": self.value if math.isfinite(self.value) else None,
            "applied": self.applied,
            "violated": self.violated,
            "kind": self.kind,
            "time": self.time if self.applied else None,
            "where": list(self.where) if self.where and self.applied else None,
            "tolerance": self.tolerance,
        }


def is_violated(value: float, tolerance: float) -> bool:
    """Whether a margin breaks its property: below ``-tolerance``, or NaN."""
    return not value >= -tolerance


def finding_kind(value: float) -> str:
    """The kind of a finding with this margin: ``numerical-fault`` when NaN."""
    return "numerical-fault" if math.isnan(value) else "violation"


def _argmin_margin(name: str, values: np.ndarray, times: np.ndarray, where: np.ndarray) -> Margin:
    tolerance = PROPERTIES[name].tolerance
    if values.size == 0:
        return Margin(name, math.inf, tolerance=tolerance)
    k = int(np.argmin(values))
    return Margin(
        name, float(values[k]), float(times[k]), (int(where[k, 0]), int(where[k, 1])), tolerance
    )


def separation_margin(trace: Trace) -> Margin:
    r"""``min_t min_ij ||q_i - q_j|| - 2r`` along each step's segment.

    .. math::

        m_{sep} = \min_t \min_{i < j} \big(\lVert q_i(t) - q_j(t) \rVert - 2r\big)

    ``t`` runs over each Euler step's segment, not only its ends
    (:func:`~fovca_verify.engines.reference.closest_approach`).
    """
    s = trace.summary()
    return Margin("separation", s.min_gap, s.min_separation_time, s.pair, 0.0)


def _velocities(trace: Trace) -> np.ndarray:
    vel = velocities(trace.theta[: trace.steps_done], trace.v, trace.l)
    return vel if trace.wind is None else vel + trace.wind  # the world's wind, eq. (1)


def _closing_margin(name: str, trace: Trace, blind: np.ndarray) -> Margin:
    r"""Worst range rate ``n . (qdot_i - qdot_j)`` over the (step, pair) cells of ``blind``
    (``(T, P)``, pairs in ``np.triu_indices`` order).

    .. math::

        \min_{(t, ij) \in \text{blind}} \frac{(q_i - q_j) \cdot (\dot q_i - \dot q_j)}
            {\lVert q_i - q_j \rVert}

    with ``qdot`` the velocities of eq. (1), plus the world's wind when there is one.
    """
    steps = trace.steps_done
    i, j = np.triu_indices(trace.q.shape[1], k=1)
    rel = trace.q[:steps, i] - trace.q[:steps, j]  # (T, P, 3), q_i - q_j
    normal = rel / np.linalg.norm(rel, axis=-1, keepdims=True)
    vel = _velocities(trace)
    rate = np.sum(normal * (vel[:, i] - vel[:, j]), axis=-1)
    k, p = np.nonzero(blind)
    return _argmin_margin(name, rate[k, p], k * trace.params.dt, np.stack([i[p], j[p]], axis=-1))


def _truly_blind(trace: Trace) -> np.ndarray:
    i, j = np.triu_indices(trace.q.shape[1], k=1)
    lam = trace.bearings
    return (lam[:, i, j] > trace.params.alpha_s) & (lam[:, j, i] > trace.params.alpha_s)


def blind_approach_margin(trace: Trace) -> Margin:
    r"""Worst range rate while neither aircraft's field of view holds the other (Prop. 1).

    Prop. 1: mutually blind aircraft never close in,

    .. math::

        \lambda_{ij} > \alpha_s \;\wedge\; \lambda_{ji} > \alpha_s \implies
        \frac{d}{dt} \lVert q_i - q_j \rVert \ge 0

    with the faithful bearings of eq. (3) (the ones the paper's Fig. 1 draws).
    """
    return _closing_margin("blind-approach", trace, _truly_blind(trace))


def sensed_blind_approach_margin(trace: Trace) -> Margin:
    """Worst true range rate while each aircraft perceives the other outside its field of view.

    The perceived blindness is the trace's ``sensed_blind`` (what the world's perception gave
    the controller, :func:`~fovca_verify.engines.perception.perceived_blind`); without it (exact
    perception) the faithful bearings decide, as in :func:`blind_approach_margin`.
    """
    if trace.sensed_blind is None:
        return _closing_margin("sensed-blind-approach", trace, _truly_blind(trace))
    i, j = np.triu_indices(trace.q.shape[1], k=1)
    seen = np.asarray(trace.sensed_blind[: trace.steps_done], dtype=bool)
    return _closing_margin("sensed-blind-approach", trace, seen[:, i, j] & seen[:, j, i])


def input_bounds_margin(trace: Trace) -> Margin:
    r"""Smallest slack of ``v_minus <= v <= v_plus``, ``|l| <= l_sat(v)``, ``|theta| <= pi``.

    The input bounds of eqs. (2) and (12) and Sec. II's heading range:

    .. math::

        \min\big(v_i - v_-,\; v_+ - v_i,\; v_i \sin(\alpha_s - \tfrac{\pi}{2} - \rho) - |l_i|,
            \; \pi - |\theta_i|\big)
    """
    p = trace.params
    theta = trace.theta[: trace.steps_done]
    slack = np.minimum.reduce(
        [
            trace.v - p.v_minus,
            p.v_plus - trace.v,
            trace.v * p.climb_sine - np.abs(trace.l),
            math.pi - np.abs(theta),
        ]
    )
    k, a = np.unravel_index(np.arange(slack.size), slack.shape)
    return _argmin_margin("input-bounds", slack.ravel(), k * p.dt, np.stack([a, a], axis=-1))


def turn_bound_margin(trace: Trace) -> Margin:
    r"""Relative slack of ``u_i <= -2 pi v_max / d_ij`` where ``beta_a beta_d = 1`` (eq. 21).

    .. math::

        \beta_{a_j}\beta_{d_j} = 1 \implies u_i \le -\frac{2\pi v_{max}}{d_{ij}},
        \qquad m = -\frac{u_i d_{ij}}{2\pi v_{max}} - 1

    The bound of eq. (15) with its ``2 pi``; eq. (21) as printed has ``-pi v_max / d`` (half),
    erratum ``P2-eq21``.
    """
    p = trace.params
    k, i, j = np.nonzero(trace.weights == 1.0)
    gap = np.linalg.norm(trace.q[k, j] - trace.q[k, i], axis=-1) - 2.0 * p.r
    slack = -trace.u[k, i] * gap / (2.0 * math.pi * p.v_max) - 1.0
    return _argmin_margin("turn-bound", slack, k * p.dt, np.stack([i, j], axis=-1))


@dataclass(frozen=True)
class Property:
    """A property as a signed margin over a trace (negative: violated), with its tolerance."""

    name: str
    description: str
    equations: str
    tolerance: float
    on_trace: Callable[[Trace], Margin]


PROPERTIES: dict[str, Property] = {
    p.name: p
    for p in [
        Property(
            "separation", "no two collision spheres overlap", "Sec. II", 0.0, separation_margin
        ),
        Property(
            "blind-approach",
            "mutually blind aircraft never close in",
            "Prop. 1, eq. 16",
            1e-9,
            blind_approach_margin,
        ),
        Property(
            "input-bounds",
            "speed, climb rate and heading within their bounds",
            "eqs. 2, 12",
            1e-9,
            input_bounds_margin,
        ),
        Property(
            "turn-bound",
            "full-weight encounters turn at least 2 pi v_max / d",
            "eqs. 15, 21",
            1e-9,
            turn_bound_margin,
        ),
        Property(
            "sensed-blind-approach",
            "aircraft that perceive each other outside their fields of view never close in",
            "Prop. 1, eq. 16; T-bearing",
            1e-9,
            sensed_blind_approach_margin,
        ),
    ]
}
"""The properties by name; every one is also folded by the kernel."""

if tuple(PROPERTIES) != KERNEL_PROPERTIES:  # the kernel's columns follow this order
    raise ImportError("properties and kernel disagree on the property order")


def campaign_properties(world: World) -> tuple[str, ...]:
    """The properties worth a campaign of their own in ``world``: all of them, less
    ``sensed-blind-approach`` when perception is exact (there it is ``blind-approach``,
    margin for margin)."""
    return tuple(n for n in PROPERTIES if world.perceives or n != "sensed-blind-approach")


def trace_margins(trace: Trace) -> dict[str, Margin]:
    """Every property's margin over a generic-engine trace (NaN for a non-finite run)."""
    return {name: trace_margin(trace, name) for name in PROPERTIES}


def trace_margin(trace: Trace, name: str) -> Margin:
    """One property's margin over a trace; NaN, at the time it stopped, if it went non-finite."""
    if trace.status == "nonfinite":
        return Margin(name, math.nan, trace.steps_done * trace.params.dt, None,
                      PROPERTIES[name].tolerance)  # fmt: skip
    return PROPERTIES[name].on_trace(trace)


def batch_margins(result: BatchResult, b: int) -> dict[str, Margin]:
    """Every property's margin for run ``b`` of a kernel batch."""
    out = {}
    for k, name in enumerate(KERNEL_PROPERTIES):
        value = float(result.margins[b, k])
        where = (int(result.where[b, k, 0]), int(result.where[b, k, 1]))
        out[name] = Margin(
            name, value, float(result.times[b, k]), where, PROPERTIES[name].tolerance
        )
    return out
