"""Runs as SIMD lanes: the time loop outside, the loop over a block of runs inside.

A plant or a law that provides a *block kernel* (a structure-of-arrays step over a block of
lanes, arrays shaped (channels, lanes)) is run here: the compiler vectorises the lane loop
inside the block kernel, and blocks of lanes are spread over the cores. Block kernels are
cfuncs with the signatures of :mod:`slidingmode.jit` (one call per block and step):

- plant: ``step(t, dt, X*, U*, W*, p*, XN*, L)`` (advance every lane one hold) and
  ``output(t, X*, U*, p*, Y*, L)``;
- law: ``control(t, Y*, Z*, p*, U*, S*, L)`` (Z the law's state, (nz, L)).

L is always :data:`~slidingmode.jit.LANE_BLOCK` (the last block is padded), so kernels
may size their views with that constant. The parameter pointer is a (k + 1, L) block whose
column l is lane l's packed parameter vector (so runs may differ in any named parameter),
followed by one *shared* row: 1.0 in every lane when all lanes of the block have the same
array fields (the rows from the layout's header on), so a kernel may then read those from
lane 0 and hold them in registers. Like the single-run loop, this driver takes the kernels
as first-class functions, so it is cached on disk.
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from slidingmode.jit import BLOCK_RHS_SIG, BLOCK_STEP_SIG, LANE_BLOCK, cfunc, njit
from slidingmode.sim._kernels import NO_SAMPLE, held_noise

__all__ = ["run_lanes", "LANE_BLOCK", "NO_BLOCK_STEP", "NO_BLOCK_RHS"]


@cfunc(BLOCK_STEP_SIG)
def NO_BLOCK_STEP(t, dt, x_ptr, u_ptr, w_ptr, p_ptr, xn_ptr, L):  # noqa: N802
    """Placeholder block step (never called: the plant gives a right-hand side)."""


@cfunc(BLOCK_RHS_SIG)
def NO_BLOCK_RHS(t, x_ptr, u_ptr, w_ptr, p_ptr, dx_ptr, L):  # noqa: N802
    """Placeholder block right-hand side (never called: the plant gives a step)."""


#: recorded samples staged per block before they are copied to the runs' trajectories
STAGE = 64


@njit
def _flush(TB, XS, YS, US, SS, r0, nl, kk0, count):
    """Copy `count` staged samples (TB (STAGE, channels, lanes): the recorded channels of
    x, y, u, s, each as wide as its trajectory array, 0 when it is not kept) to the
    trajectories of runs r0 .. r0 + nl - 1, samples kk0 .. kk0 + count - 1."""
    n = XS.shape[2]; p = YS.shape[2]; nu = US.shape[2]; nss = SS.shape[2]
    for l in range(nl):
        r = r0 + l
        for j in range(count):
            kk = kk0 + j
            for i in range(n):
                XS[r, kk, i] = TB[j, i, l]
            for i in range(p):
                YS[r, kk, i] = TB[j, n + i, l]
            for i in range(nu):
                US[r, kk, i] = TB[j, n + p + i, l]
            for i in range(nss):
                SS[r, kk, i] = TB[j, n + p + nu + i, l]


@njit(parallel=True)
def run_lanes(pstep, prhs, use_rhs, pout, control, PP, CP, pshared, cshared, nz, ns, X0, Z0,
              W, WG, V, VG, measure_state, p, nu, nw, t0, dt, N, substeps, dec, XS, YS, US,
              SS, RED, thr, KBAD):
    """All runs, as lanes of blocks of exactly :data:`~slidingmode.jit.LANE_BLOCK` runs
    (PP, CP: per-run parameter rows; a last, partial block is padded with copies of the
    last run, whose results are dropped); records as the single-run loop. The plant
    advances by its block step `pstep`, or, with `use_rhs`, by classical RK4 over its block
    right-hand side `prhs` with `substeps` steps per hold (the same arithmetic as
    :func:`~slidingmode.sim._kernels.run_plant`).

    Each kernel's parameter block has one row more than the packed vectors: its *shared*
    flag, 1.0 when every lane of the block has the same values in rows ``pshared:`` (the
    plant's) or ``cshared:`` (the law's), typically their array fields, so that a kernel can
    hold those in registers.

    Every loop over lanes here has a constant trip count and touches few arrays, so it
    vectorises; as in the single-run loop, the sampling body is written out rather than
    inlined from helpers."""
    L = LANE_BLOCK
    R, n = X0.shape
    nv = n if measure_state else p
    nblocks = (R + L - 1) // L
    nc = RED.shape[1]
    kp = PP.shape[1]
    kc = CP.shape[1]
    for b in prange(nblocks):
        r0 = b * L
        nl = min(L, R - r0)                  # real lanes; the others repeat run R - 1
        RI = np.empty(L, dtype=np.int64)
        for l in range(L):
            RI[l] = min(r0 + l, R - 1)
        # x, y and u are rows of one buffer: the reducers run over it as one flat loop
        XYU = np.zeros((nc, L))
        X = XYU[:n]; Y = XYU[n:n + p]; U = XYU[n + p:]
        XYUf = XYU.reshape(nc * L)
        XN = np.empty((n, L))
        K1 = np.empty((n, L)); K2 = np.empty((n, L)); K3 = np.empty((n, L))
        K4 = np.empty((n, L)); XT = np.empty((n, L))
        S = np.zeros((max(ns, 1), L)); Z = np.empty((max(nz, 1), L))
        YM = np.empty((nv, L)); VN = np.zeros((max(nv, 1), L)); WL = np.zeros((max(nw, 1), L))
        YMf = YM.reshape(nv * L); VNf = VN.reshape(VN.size)
        MSf = (X if measure_state else Y).reshape(nv * L)       # the measured rows
        # the recorded channels: a trajectory that is not kept has none
        nxr = XS.shape[2]; npr = YS.shape[2]; nur = US.shape[2]; nss = SS.shape[2]
        # recorded samples are staged lanes-innermost, then copied run by run, so each
        # copy writes a run's samples contiguously
        TB = np.empty((STAGE if dec > 0 else 0, nxr + npr + nur + nss, L))
        RB = np.zeros((3, nc * L)); FIN = np.zeros(nc * L); ACC = np.zeros(L)
        PKf = RB[0]; SQf = RB[1]; TAf = RB[2]
        any_thr = False
        THf = np.empty(nc * L)
        for row in range(nc):
            any_thr = any_thr or thr[row] < math.inf
            for l in range(L):
                THf[row * L + l] = thr[row]
        BADK = np.full(L, -1, dtype=np.int64)
        PB = np.empty((kp + 1, L)); CB = np.empty((kc + 1, L))
        for l in range(L):
            r = RI[l]
            for i in range(kp):
                PB[i, l] = PP[r, i]
            for i in range(kc):
                CB[i, l] = CP[r, i]
            for i in range(n):
                X[i, l] = X0[r, i]
            for i in range(nz):
                Z[i, l] = Z0[r, i]
        for B, k0, k1 in ((PB, pshared, kp), (CB, cshared, kc)):
            differ = 0
            for i in range(k0, k1):
                for l in range(L):
                    differ += B[i, l] != B[i, 0]
            for l in range(L):
                B[k1, l] = 1.0 if differ == 0 else 0.0
        # flat views of the integrator's buffers: one long loop per RK4 stage
        nL = n * L
        Xf = X.reshape(nL); XTf = XT.reshape(nL); XNf = XN.reshape(nL)
        K1f = K1.reshape(nL); K2f = K2.reshape(nL); K3f = K3.reshape(nL); K4f = K4.reshape(nL)
        pX = X.ctypes; pXN = XN.ctypes; pY = Y.ctypes; pU = U.ctypes; pS = S.ctypes
        pK1 = K1.ctypes; pK2 = K2.ctypes; pK3 = K3.ctypes; pK4 = K4.ctypes; pXT = XT.ctypes
        pZ = Z.ctypes; pYM = YM.ctypes; pWL = WL.ctypes; ppp = PB.ctypes; pcp = CB.ctypes
        # every run of a batch shares the generators' sample times (checked by the caller)
        vts = VG[r0, 0]; wts = WG[r0, 0]
        v_one = V.shape[0] == 1; w_one = W.shape[0] == 1
        jv = jw = NO_SAMPLE
        k_rec = 0 if dec > 0 else -1
        kk = 0
        h = dt / substeps
        for k in range(N):
            t = t0 + k * dt
            pout(t, pX, pU, ppp, pY, L)
            # measurement noise v_k: a generator (drawn when its sample index changes),
            # one shared row or one row per run
            if vts > 0.0:
                j = int(math.floor(t / vts + 1e-9))
                if j != jv:
                    jv = j
                    for l in range(L):
                        g = VG[RI[l]]
                        for c in range(nv):
                            VN[c, l] = held_noise(g, j, nv, c)
            elif V.shape[2] == 0:
                pass                           # no measurement noise: VN stays zero
            elif v_one:
                for c in range(nv):
                    vc = V[0, k, c]
                    for l in range(L):
                        VN[c, l] = vc
            else:
                for c in range(nv):
                    for l in range(L):
                        VN[c, l] = V[RI[l], k, c]
            # the measurement y_k (or x_k) plus v_k, as the single-run loop adds them
            for e in range(nv * L):
                YMf[e] = MSf[e] + VNf[e]
            control(t, pYM, pZ, pcp, pU, pS, L)
            if k == k_rec:
                j = kk % STAGE
                if j == 0 and kk > 0:
                    _flush(TB, XS, YS, US, SS, r0, nl, kk - STAGE, STAGE)
                for i in range(nxr):
                    for l in range(L):
                        TB[j, i, l] = X[i, l]
                for i in range(npr):
                    for l in range(L):
                        TB[j, nxr + i, l] = Y[i, l]
                for i in range(nur):
                    for l in range(L):
                        TB[j, nxr + npr + i, l] = U[i, l]
                for i in range(nss):
                    for l in range(L):
                        TB[j, nxr + npr + nur + i, l] = S[i, l]
                kk += 1
                k_rec += dec
            # streaming reducers of x, y, u (peak, sum of squares, time above a set
            # threshold) over the one buffer; a NaN or inf in the state or input of a lane
            # makes its ACC NaN
            for e in range(nc * L):
                v = XYUf[e]
                a = abs(v)
                pk = PKf[e]
                PKf[e] = a if a > pk else pk
                SQf[e] += v * v
            if any_thr:
                for e in range(nc * L):
                    TAf[e] += dt if abs(XYUf[e]) > THf[e] else 0.0
            for l in range(L):
                ACC[l] = 0.0
            for i in range(n):
                for l in range(L):
                    ACC[l] += X[i, l] * 0.0
            for i in range(nu):
                for l in range(L):
                    ACC[l] += U[i, l] * 0.0
            nbad = 0
            for l in range(L):
                nbad += ACC[l] != 0.0
            if k == N - 1 or nbad > 0:
                for e in range(nc * L):
                    FIN[e] = XYUf[e]
            if nbad > 0:
                for l in range(L):
                    if ACC[l] != 0.0:
                        BADK[l] = k
                break
            # the disturbance w_k, held over the step
            if wts > 0.0:
                j = int(math.floor(t / wts + 1e-9))
                if j != jw:
                    jw = j
                    for l in range(L):
                        g = WG[RI[l]]
                        for c in range(nw):
                            WL[c, l] = held_noise(g, j, nw, c)
            elif w_one:
                for c in range(nw):
                    wc = W[0, k, c]
                    for l in range(L):
                        WL[c, l] = wc
            else:
                for c in range(nw):
                    for l in range(L):
                        WL[c, l] = W[RI[l], k, c]
            if use_rhs:
                ts = t
                for _ in range(substeps):
                    prhs(ts, pX, pU, pWL, ppp, pK1, L)
                    for e in range(nL):
                        XTf[e] = Xf[e] + 0.5 * h * K1f[e]
                    prhs(ts + 0.5 * h, pXT, pU, pWL, ppp, pK2, L)
                    for e in range(nL):
                        XTf[e] = Xf[e] + 0.5 * h * K2f[e]
                    prhs(ts + 0.5 * h, pXT, pU, pWL, ppp, pK3, L)
                    for e in range(nL):
                        XTf[e] = Xf[e] + h * K3f[e]
                    prhs(ts + h, pXT, pU, pWL, ppp, pK4, L)
                    for e in range(nL):
                        Xf[e] += h / 6.0 * (K1f[e] + 2.0 * K2f[e] + 2.0 * K3f[e] + K4f[e])
                    ts += h
            else:
                pstep(t, dt, pX, pU, pWL, ppp, pXN, L)
                for e in range(nL):
                    Xf[e] = XNf[e]
        if kk > 0:
            done = (kk - 1) // STAGE * STAGE
            _flush(TB, XS, YS, US, SS, r0, nl, done, kk - done)
        for l in range(nl):
            r = r0 + l
            KBAD[r] = BADK[l]
            for c in range(nc):
                RED[r, c, 0] = PKf[c * L + l]
                RED[r, c, 1] = SQf[c * L + l]
                RED[r, c, 2] = TAf[c * L + l]
                RED[r, c, 3] = FIN[c * L + l]
