"""Batched numpy controllers: the ``@batched`` mark and the parameters of a batch.

A controller marked ``@fovca_verify.batched`` is called once per step for a whole batch of
``B`` encounters of ``N`` aircraft::

    @fovca_verify.batched
    def controller(q, theta, dest, params):  # (B, N, 3), (B, N), (B, N, 3), ParamsBatch
        ...
        return u, l, v  # each (B, N)

``params`` is a :class:`ParamsBatch`: the fields and derived quantities of
:class:`~fovca_verify.model.params.Params`, each a float64 array of shape ``(B, 1)`` so that it
broadcasts against ``(B, N)``. The batched engine (:mod:`fovca_verify.engines.batched`) steps
the batch in numpy; on a path that runs one encounter (triage, plots, replay) the checked
adapter calls the controller with ``B = 1``, so every path runs every form of controller.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

import numpy as np

from ..errors import InputError
from .geometry import Array
from .params import HALF_PI, Params, field_names

__all__ = [
    "BATCHED_MARK",
    "F",
    "ParamsBatch",
    "batched",
    "is_batched",
]

BATCHED_MARK = "__fovca_batched__"
"""The attribute :func:`batched` sets on a controller."""

F = TypeVar("F", bound=Callable[..., object])


def batched(controller: F) -> F:
    """Mark ``controller`` as batched: ``controller(q (B,N,3), theta (B,N), dest (B,N,3),
    params: ParamsBatch) -> (u, l, v)``, each ``(B, N)``.

    The function itself is returned (marked), so its import path ``module:name`` still names
    it and campaign workers re-import it like any controller.

    Parameters
    ----------
    controller : callable
        The batched law.

    Returns
    -------
    callable
        ``controller``, marked.
    """
    setattr(controller, BATCHED_MARK, True)
    return controller


def is_batched(controller: object) -> bool:
    """Whether ``controller`` is marked by :func:`batched`."""
    return getattr(controller, BATCHED_MARK, False) is True


class ParamsBatch:
    """The parameters of ``B`` runs: every :class:`Params` field as a ``(B, 1)`` float array.

    The derived quantities ``dv``, ``climb_sine``, ``l_max``, ``v_max`` and ``l_sat(v)`` are
    those of :class:`Params` (eqs. 2, 12–13, Sec. IV-B), computed per run.

    Parameters
    ----------
    params : sequence of Params
        One per run, in batch order.
    """

    def __init__(self, params: Sequence[Params]) -> None:
        if len(params) == 0:
            raise InputError("params: a batch needs at least one Params")
        self.params = tuple(params)
        for name in field_names():
            column = np.array([[getattr(p, name)] for p in self.params], dtype=np.float64)
            setattr(self, name, column)

    def __len__(self) -> int:
        return len(self.params)

    def take(self, rows: np.ndarray) -> ParamsBatch:
        """The batch of the runs ``rows`` (indices into this batch)."""
        out = object.__new__(ParamsBatch)
        out.params = tuple(self.params[int(r)] for r in rows)
        for name in field_names():
            setattr(out, name, getattr(self, name)[rows])
        return out

    # The fields, for type checkers (set in __init__, one per Params field).
    v_plus: Array
    v_minus: Array
    alpha_s: Array
    r: Array
    R_a: Array
    R_s: Array
    K_a: Array
    K_z: Array
    K_nav: Array
    K_avoid: Array
    rho: Array
    dt: Array
    k_yaw: Array

    @property
    def dv(self) -> Array:
        r"""``Delta v = v_plus - v_minus`` (eq. 2), per row.

        .. math::

            \Delta v = v_+ - v_-
        """
        return self.v_plus - self.v_minus

    @property
    def climb_sine(self) -> Array:
        r"""``max(sin(alpha_s - pi/2 - rho), 0)`` (eqs. 12–13; see ``Params.climb_sine``).

        .. math::

            s = \max\left(\sin\left(\alpha_s - \frac{\pi}{2} - \rho\right), 0\right)
        """
        return np.maximum(np.sin(self.alpha_s - HALF_PI - self.rho), 0.0)

    @property
    def l_max(self) -> Array:
        r"""``l_max = v_plus sin(alpha_s - pi/2 - rho)`` (eq. 13), per row.

        .. math::

            l_{max} = v_+ \sin\left(\alpha_s - \frac{\pi}{2} - \rho\right)
        """
        return self.v_plus * self.climb_sine

    @property
    def v_max(self) -> Array:
        r"""``v_max = sqrt(v_plus^2 + l_max^2)`` (Sec. IV-B), per row.

        .. math::

            v_{max} = \sqrt{v_+^2 + l_{max}^2}
        """
        return np.hypot(self.v_plus, self.l_max)

    def l_sat(self, v: Array) -> Array:
        r"""``l_sat = v sin(alpha_s - pi/2 - rho)`` (eq. 12), broadcast against ``v``.

        .. math::

            l_{sat} = v_i \sin\left(\alpha_s - \frac{\pi}{2} - \rho\right)
        """
        return np.asarray(v, dtype=np.float64) * self.climb_sine
