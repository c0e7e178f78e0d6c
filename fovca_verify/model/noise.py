"""Seeded perception noise: a counter-based hash, so a draw is a pure function of its key.

Every draw of the sensing model of :mod:`fovca_verify.model.world` is keyed by ``(seed, step,
observer, target)``: the same key gives the same numbers in any order, on any worker, in the
kernel and in the reference alike (both call these compiled functions). The hash is
splitmix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", OOPSLA
2014) chained over the key's words; uniforms take its top 53 bits and normals come from the
Box-Muller transform.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "PERCEIVED_GAP_FLOOR",
    "key_hash",
    "perceived_offset",
    "perception_draw",
    "splitmix64",
    "uniform",
]

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_UNIT = 1.0 / 9007199254740992.0  # 2**-53
PERCEIVED_GAP_FLOOR = 0.01
"""The smallest perceived surface gap under range noise, a fraction of ``2r``
(:func:`perceived_offset`)."""


@njit(cache=True, inline="always")
def splitmix64(z: np.uint64) -> np.uint64:
    """One splitmix64 output for the state ``z`` (the state is advanced by the golden ratio)."""
    z = z + _GOLDEN
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return z ^ (z >> _S31)


@njit(cache=True)
def key_hash(seed: int, step: int, observer: int, target: int) -> np.uint64:
    """The hash of the key ``(seed, step, observer, target)``: each word mixed in turn."""
    h = splitmix64(np.uint64(seed))
    h = splitmix64(h ^ np.uint64(step))
    h = splitmix64(h ^ np.uint64(observer))
    return splitmix64(h ^ np.uint64(target))


@njit(cache=True)
def uniform(key: np.uint64, counter: int) -> float:
    """The ``counter``-th uniform in ``[0, 1)`` of ``key`` (53 random bits)."""
    return float(splitmix64(key ^ np.uint64(counter)) >> _S11) * _UNIT


@njit(cache=True)
def perception_draw(seed: int, step: int, observer: int, target: int) -> tuple[float, ...]:
    """``(n_azimuth, n_elevation, n_range, u_miss)``: three standard normals and a uniform.

    The normals are Box-Muller of the uniforms 0–3 of the key (``1 - u`` keeps the logarithm
    finite), the uniform is its uniform 4.
    """
    key = key_hash(seed, step, observer, target)
    r1 = math.sqrt(-2.0 * math.log(1.0 - uniform(key, 0)))
    a1 = 2.0 * math.pi * uniform(key, 1)
    r2 = math.sqrt(-2.0 * math.log(1.0 - uniform(key, 2)))
    a2 = 2.0 * math.pi * uniform(key, 3)
    return r1 * math.cos(a1), r1 * math.sin(a1), r2 * math.cos(a2), uniform(key, 4)


@njit(cache=True)
def perceived_offset(
    dx: float, dy: float, dz: float, two_r: float, seed: int, step: int, observer: int,
    target: int, bearing_noise: float, range_noise: float, detection_range: float,
    p_miss: float, bearing_bias: float,
) -> tuple[bool, float, float, float]:  # fmt: skip
    r"""What ``observer`` perceives of ``target`` at offset ``(dx, dy, dz) = q_t - q_o``.

    Returns ``(seen, px, py, pz)``. The target is not seen when its surface gap exceeds
    ``detection_range`` or when the key's uniform falls below ``p_miss`` (a missed detection).
    A seen target's offset has its azimuth and elevation each shifted by ``bearing_noise``
    times a standard normal (the azimuth also by ``bearing_bias``, an adversarial signal's
    error), and its range scaled by ``1 + range_noise`` times another; with both noises and
    the bias 0 the offset is returned exactly.

    With range noise the perceived range is floored at ``2r (1 + PERCEIVED_GAP_FLOOR)``, a
    perceived surface gap of ``0.01 (2r)``:

    .. math:: \hat d = \max\left(d\,(1 + \sigma_r n),\; 2r\,(1 + 0.01)\right)

    Unfloored, a draw ``1 + sigma_r n <= 2r / d`` gives a perceived gap ``<= 0``, where the
    law's ``1/d_ij`` terms of eqs. (5) and (15) change sign (a repulsion turned into an
    attraction: ``u = -32.5`` at a perceived gap of ``+0.1`` became ``+32.5`` at ``-0.1``) and
    a negative range also flips the direction. No sensor reports the other inside the own
    collision sphere; the nearest physical reading is "about to touch", so the floor keeps the
    repulsion at its strongest and its sign and direction as perceived. Without range noise
    nothing is floored (the true range exceeds ``2r`` while the run goes on).
    """
    distance = math.sqrt(dx * dx + dy * dy + dz * dz)
    if distance - two_r > detection_range:
        return False, dx, dy, dz
    exact = bearing_noise == 0.0 and range_noise == 0.0 and bearing_bias == 0.0
    if exact and p_miss == 0.0:
        return True, dx, dy, dz
    n_az, n_el, n_range, u_miss = perception_draw(seed, step, observer, target)
    if u_miss < p_miss:
        return False, dx, dy, dz
    if exact:
        return True, dx, dy, dz
    azimuth = math.atan2(dy, dx) + bearing_bias + bearing_noise * n_az
    elevation = math.atan2(dz, math.sqrt(dx * dx + dy * dy)) + bearing_noise * n_el
    rng = distance * (1.0 + range_noise * n_range)
    if range_noise > 0.0:  # eq. (5) needs a perceived gap > 0: floored, never reversed
        rng = max(rng, two_r * (1.0 + PERCEIVED_GAP_FLOOR))
    flat = rng * math.cos(elevation)
    return True, flat * math.cos(azimuth), flat * math.sin(azimuth), rng * math.sin(elevation)
