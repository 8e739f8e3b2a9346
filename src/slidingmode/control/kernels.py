"""Compiled scalar cores of the generic laws, public so that a system's own law can build
on them (the MR voltage law of chapter 7 calls :func:`linear_switching_step`).

Each core has the controller-core signature ``(t, y, z, p, u, s)`` of
:class:`~slidingmode.control.KernelController`; its parameters are packed by the module's
:class:`~slidingmode.jit.Layout`.
"""
from __future__ import annotations

from slidingmode.jit import (BLOCK_CONTROLLER_SIG, CONTROLLER_SIG, LANE_BLOCK, Layout, carray, cfunc,
                            njit)
from slidingmode.switching.kernels import sign_j_from_power, sign_j_ratio, switch

__all__ = ["LINEAR_SWITCHING_LAYOUT", "linear_switching_step", "linear_switching_cfunc",
           "linear_switching_state_cfunc",
           "linear_switching_block", "linear_switching_block_cfunc",
           "LINEAR_SWITCHING_BLOCK_STATE"]

#: parameters of :func:`linear_switching_step`: sizes, switching code and parameter,
#: actuator-limit and observer flags; limits, gains, surface and the observer matrices
LINEAR_SWITCHING_LAYOUT = Layout(
    scalars=("nx", "m", "ns", "code", "param", "clip", "has_obs", "ny"),
    arrays=("u_min", "u_max", "K", "E", "Cs", "Ad", "Bd", "L", "Cm"))
_L = LINEAR_SWITCHING_LAYOUT
_NX, _M, _NS, _CODE, _PARAM = _L.slot("nx"), _L.slot("m"), _L.slot("ns"), _L.slot("code"), _L.slot("param")
_CLIP, _HAS_OBS, _NY = _L.slot("clip"), _L.slot("has_obs"), _L.slot("ny")
_LO, _HI, _K, _E, _CS = _L.slot("u_min"), _L.slot("u_max"), _L.slot("K"), _L.slot("E"), _L.slot("Cs")
_AD, _BD, _LG, _CM = _L.slot("Ad"), _L.slot("Bd"), _L.slot("L"), _L.slot("Cm")


@njit(inline="always")
def _linear_switching(t, y, z, p, u, s, has_obs):
    """:func:`linear_switching_step` with the observer flag given (a literal False lets the
    compiler drop the observer's code)."""
    nx = int(p[_NX]); m = int(p[_M]); ns = int(p[_NS]); code = int(p[_CODE]); param = p[_PARAM]
    clip = p[_CLIP] != 0.0; ny = int(p[_NY])
    oLo = int(p[_LO]); oHi = int(p[_HI]); oK = int(p[_K]); oE = int(p[_E]); oC = int(p[_CS])
    oA = int(p[_AD]); oB = int(p[_BD]); oL = int(p[_LG]); oM = int(p[_CM])
    xo = nx                                           # x_hat lives in z[nx:2nx]
    if has_obs:
        for i in range(nx):                          # correct: x = z + L (y - Cm z)
            z[xo + i] = z[i]
        for r in range(ny):
            innov = y[r]
            for c in range(nx):
                innov -= p[oM + r * nx + c] * z[c]
            for i in range(nx):
                z[xo + i] += p[oL + i * ny + r] * innov
    else:
        for i in range(nx):
            z[xo + i] = y[i]
    # the state the law acts on: the estimate, or the measurement itself (the same values;
    # read from y, so the compiler need not reload it after every store to z)
    xh = z[xo:xo + nx] if has_obs else y
    for r in range(ns):
        acc = 0.0
        for c in range(nx):
            acc += p[oC + r * nx + c] * xh[c]
        s[r] = acc
    for i in range(m):
        acc = 0.0
        for c in range(nx):
            acc -= p[oK + i * nx + c] * xh[c]
        if code != 0:
            for r in range(ns):
                acc += p[oE + i * ns + r] * switch(code, param, s[r])
        if clip:
            acc = min(p[oHi + i], max(p[oLo + i], acc))
        u[i] = acc
    if has_obs:                                      # predict: z = Ad x + Bd u
        for i in range(nx):
            acc = 0.0
            for c in range(nx):
                acc += p[oA + i * nx + c] * z[xo + c]
            for c in range(m):
                acc += p[oB + i * m + c] * u[c]
            z[i] = acc


@njit(inline="always")
def linear_switching_step(t, y, z, p, u, s):
    r"""u = clip(-K x + E sw(Cs x)), x = y or a discrete Kalman estimate.

    Dissertation eq 5-37 (sw = sign_j), eq 6-10 (robust optimal SMC), eqs 5-53 / 6-27
    (conventional SMC: sgn, sat, tanh), plain state feedback (code 0). With an observer,
    z = [x_prior (nx), x_hat (nx)]: x_hat = x_prior + L (y - Cm x_prior), then
    x_prior <- Ad x_hat + Bd u. Without one, x_hat = y.
    """
    _linear_switching(t, y, z, p, u, s, p[_HAS_OBS] != 0.0)


@cfunc(CONTROLLER_SIG)
def linear_switching_cfunc(t, y_ptr, z_ptr, p_ptr, u_ptr, s_ptr):
    """The compiled form of :func:`linear_switching_step`."""
    p = carray(p_ptr, (1,))
    p = carray(p_ptr, (int(p[0]),))
    nx = int(p[_NX]); m = int(p[_M]); ns = int(p[_NS]); ny = int(p[_NY])
    y = carray(y_ptr, (ny,))
    z = carray(z_ptr, (2 * nx,))
    u = carray(u_ptr, (m,))
    s = carray(s_ptr, (max(ns, 1),))
    linear_switching_step(t, y, z, p, u, s)


@cfunc(CONTROLLER_SIG)
def linear_switching_state_cfunc(t, y_ptr, z_ptr, p_ptr, u_ptr, s_ptr):
    """The compiled form of :func:`linear_switching_step` for a law without an observer
    (x = y): the observer's code compiled out, a quarter faster per step."""
    p = carray(p_ptr, (1,))
    p = carray(p_ptr, (int(p[0]),))
    nx = int(p[_NX]); m = int(p[_M]); ns = int(p[_NS]); ny = int(p[_NY])
    _linear_switching(t, carray(y_ptr, (ny,)), carray(z_ptr, (2 * nx,)), p,
                      carray(u_ptr, (m,)), carray(s_ptr, (max(ns, 1),)), False)


#: rows of the block law's state: scratch for the lane-wise sign_j power (q, r, flag)
LINEAR_SWITCHING_BLOCK_STATE = 3


@njit
def linear_switching_block(t, Y, Z, P, U, S):
    """:func:`linear_switching_step` over a block of lanes (arrays (channels,
    :data:`~slidingmode.jit.LANE_BLOCK`)), for the law without an observer; P holds each
    lane's packed parameters in its columns. The loop over lanes is innermost, so it
    vectorises; with sign_j of one order j across the block, the power q^j is taken for
    all lanes at once (Z holds the scratch rows q, r and the ratio's flag), which keeps
    the lane loops free of the per-lane squaring loop. Same operations, same order."""
    L = LANE_BLOCK
    nx = int(P[_NX, 0]); m = int(P[_M, 0]); ns = int(P[_NS, 0]); code = int(P[_CODE, 0])
    clip = P[_CLIP, 0] != 0.0
    oLo = int(P[_LO, 0]); oHi = int(P[_HI, 0]); oK = int(P[_K, 0]); oE = int(P[_E, 0])
    oC = int(P[_CS, 0])
    param = P[_PARAM]
    differ = 0
    for l in range(L):
        differ += param[l] != param[0]
    block_sign_j = code == 4 and differ == 0
    Q = Z[0]; R = Z[1]; SM = Z[2]
    for r in range(ns):
        for l in range(L):
            S[r, l] = 0.0
        for c in range(nx):
            g = P[oC + r * nx + c]
            for l in range(L):
                S[r, l] += g[l] * Y[c, l]
    for i in range(m):
        for l in range(L):
            U[i, l] = 0.0
        for c in range(nx):
            g = P[oK + i * nx + c]
            for l in range(L):
                U[i, l] -= g[l] * Y[c, l]
        if code != 0:
            for r in range(ns):
                e = P[oE + i * ns + r]
                if block_sign_j:
                    for l in range(L):
                        q, small = sign_j_ratio(S[r, l])
                        Q[l] = q
                        R[l] = 1.0
                        SM[l] = 1.0 if small else 0.0
                    n = int(param[0])
                    while n > 0:
                        if n & 1:
                            for l in range(L):
                                R[l] *= Q[l]
                        for l in range(L):
                            Q[l] *= Q[l]
                        n >>= 1
                    for l in range(L):
                        U[i, l] += e[l] * sign_j_from_power(R[l], SM[l] != 0.0)
                else:
                    for l in range(L):
                        U[i, l] += e[l] * switch(code, param[l], S[r, l])
        if clip:
            lo = P[oLo + i]; hi = P[oHi + i]
            for l in range(L):
                U[i, l] = min(hi[l], max(lo[l], U[i, l]))


@cfunc(BLOCK_CONTROLLER_SIG)
def linear_switching_block_cfunc(t, y_ptr, z_ptr, p_ptr, u_ptr, s_ptr, L):
    """The compiled form of :func:`linear_switching_block`."""
    h = carray(p_ptr, (1, LANE_BLOCK))
    P = carray(p_ptr, (int(h[0, 0]), LANE_BLOCK))
    nx = int(P[_NX, 0]); m = int(P[_M, 0]); ns = int(P[_NS, 0])
    linear_switching_block(t, carray(y_ptr, (nx, LANE_BLOCK)),
                           carray(z_ptr, (LINEAR_SWITCHING_BLOCK_STATE, LANE_BLOCK)), P,
                           carray(u_ptr, (m, LANE_BLOCK)),
                           carray(s_ptr, (max(ns, 1), LANE_BLOCK)))
