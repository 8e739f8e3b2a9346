"""Compiled batch drivers: the single-run loops of :mod:`slidingmode.sim._kernels`, one run
per thread (``prange``), each run with its own parameters, initial state and noise."""
from __future__ import annotations

from numba import prange

from slidingmode.jit import njit
from slidingmode.sim._kernels import run_plant

__all__ = ["batch_plant"]


@njit(parallel=True)
def batch_plant(step, CP, Z0, rhs, pstep, use_step, out, PP, X0, W, WG, V, VG, RF,
                measure_state, nv, ns, nu, p, t0, dt, N, substeps, XS, YS, US, SS, dec, RED,
                thr, KBAD):
    """:func:`run_plant` for every run r (row r of CP, Z0, X0, WG, VG, XS.., RED; PP, W, V
    and the reference RF shared when they have one row)."""
    R = X0.shape[0]
    for r in prange(R):
        z = Z0[r].copy()
        KBAD[r] = run_plant(step, CP[r], z, rhs, pstep, use_step, out, PP[r % PP.shape[0]],
                            X0[r],
                            W[r % W.shape[0]], WG[r], V[r % V.shape[0]], VG[r],
                            RF[r % RF.shape[0]], measure_state, nv, ns, nu, p, t0, dt, N,
                            substeps, XS[r], YS[r], US[r], SS[r], dec, RED[r], thr)
