"""Scalar switching functions, compiled: the one implementation of every switching function.

Every compiled law and plant kernel calls these; the numpy functions of
:mod:`slidingmode.switching` evaluate them elementwise. With ``SLIDINGMODE_DISABLE_JIT=1``
they are plain Python functions.
"""
from __future__ import annotations

import math

from slidingmode.jit import njit

__all__ = ["SWITCH_CODES", "sgn", "sat", "tanh_switch", "sign_j", "sign_j_ratio",
           "sign_j_from_power", "switch"]

#: codes of the switching functions known to :func:`switch` (and the compiled laws)
SWITCH_CODES = {"none": 0, "sgn": 1, "sat": 2, "tanh": 3, "sign_j": 4}


@njit(inline="always")
def sgn(z):
    """Discontinuous signum with sgn(0) = 0 (dissertation eq 3-18, eq 6-27)."""
    if z > 0.0:
        return 1.0
    if z < 0.0:
        return -1.0
    return 0.0 * z          # 0 for 0, NaN for NaN


@njit(inline="always")
def sat(z, phi):
    """Saturation z/phi inside the boundary layer |z| <= phi, sgn(z) outside."""
    v = z / phi
    if v > 1.0:
        return 1.0
    if v < -1.0:
        return -1.0
    return v


@njit(inline="always")
def tanh_switch(z, k):
    """tanh(k z) (dissertation eq 3-28)."""
    return math.tanh(k * z)


@njit(inline="always")
def sign_j_ratio(z):
    """The first half of :func:`sign_j`: (q, small), q = (1 - z)/(1 + z) when
    ``small`` (|1 - z| <= |1 + z|), else its reciprocal, so |q| <= 1."""
    a = 1.0 + z
    b = 1.0 - z
    small = abs(b) <= abs(a)
    q = b / a if small else a / b
    return q, small


@njit(inline="always")
def sign_j_from_power(r, small):
    """The second half of :func:`sign_j`, from r = q^j and the flag of
    :func:`sign_j_ratio`."""
    return (1.0 - r) / (1.0 + r) if small else (r - 1.0) / (r + 1.0)


@njit(inline="always")
def sign_j(z, j):
    r"""Continuous sign function sign_j (dissertation eq 3-24), overflow-free.

    With r = (1 - z)/(1 + z), sign_j(z) = (1 - r^j)/(1 + r^j); for |r| > 1 the reciprocal
    form (r^-j - 1)/(r^-j + 1) is used, so |z| = 1e6 and j = 50 stay finite. r^j is taken
    by repeated squaring (j a positive integer). The two halves,
    :func:`sign_j_ratio` and :func:`sign_j_from_power`, are public so that a kernel over a
    block of lanes can take the power for all lanes at once.
    """
    q, small = sign_j_ratio(z)
    n = int(j)
    r = 1.0
    while n > 0:
        if n & 1:
            r *= q
        q *= q
        n >>= 1
    return sign_j_from_power(r, small)


@njit(inline="always")
def switch(code, param, z):
    """The switching function of `code` (:data:`SWITCH_CODES`) with its parameter:
    boundary layer (sat), slope (tanh) or order j (sign_j); code 0 gives 0."""
    if code == 1:
        return sgn(z)
    if code == 2:
        return sat(z, param)
    if code == 3:
        return tanh_switch(z, param)
    if code == 4:
        return sign_j(z, param)
    return 0.0
