"""Compiled laws for the tests of fovca_verify.compiled (faults the kernel must report)."""

import math

import numba

from fovca_verify import compiled
from fovca_verify.engines.compiled import V_PLUS


@compiled
@numba.njit(cache=True)
def straight(q, theta, dest, p, u, l, v):
    """Fly straight at full speed."""
    for i in range(theta.shape[0]):
        u[i] = 0.0
        l[i] = 0.0
        v[i] = p[V_PLUS]


@compiled
@numba.njit(cache=True)
def scribbler(q, theta, dest, p, u, l, v):
    """Fly straight, after writing over the state it was given (which must not matter)."""
    for i in range(theta.shape[0]):
        q[i, 0] = 1e6
        theta[i] = 3.0
        dest[i, 1] = -1e6
        u[i] = 0.0
        l[i] = 0.0
        v[i] = p[V_PLUS]


@compiled
@numba.njit(cache=True)
def nan_after_ten_seconds(q, theta, dest, p, u, l, v):
    """Straight, until the first aircraft has flown 5 m: then a NaN yaw rate."""
    for i in range(theta.shape[0]):
        u[i] = math.nan if q[0, 0] > -10.0 + 5.0 else 0.0
        l[i] = 0.0
        v[i] = p[V_PLUS]


@compiled
@numba.njit(cache=True)
def forgets_v(q, theta, dest, p, u, l, v):
    """Writes u and l but never v."""
    for i in range(theta.shape[0]):
        u[i] = 0.0
        l[i] = 0.0


@compiled
@numba.njit(cache=True)
def wrong_arity(q, theta, dest, p):
    """Not a law: too few arguments."""
    q[0, 0] = p[0]
