"""Compiled zero-order-hold simulation loops (cached on disk by numba).

One loop, :func:`run_plant`, advances the plant over each hold by RK4 on its right-hand side
or by its own step (an LTI plant's exact ZOH step, a discrete plant's step) and records
through one recorder, so a single run (every sample kept) and a batch run (streaming
reducers, decimated trajectories) execute the same code. Disturbance and
measurement noise come from an array or from a counter-based generator evaluated in the
loop (:func:`noise_normal`), so a batch never materialises one noise array per run.

A reference r_k (array ``Rf`` (N, nr), nr = 0 when the law reads none) is appended to the
measurement at each sampling instant: the law receives [y_k + v_k ; r_k] through the usual
controller signature.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

from slidingmode.jit import JIT_ENABLED, OUTPUT_SIG, RHS_SIG, STEP_SIG, Layout, carray, cfunc, njit
from slidingmode.plants import affine_map

if not JIT_ENABLED:   # the hash wraps around 2**64 on purpose; numpy scalars warn about it
    warnings.filterwarnings("ignore", message="overflow encountered", category=RuntimeWarning,
                            module=__name__)

__all__ = ["run_plant", "NO_RHS", "NO_STEP", "lti_rhs", "lti_output", "lti_params",
           "LTI_LAYOUT", "REDUCER_COLUMNS", "NO_SAMPLE", "noise_normal", "noise_block", "NOISE_HEADER",
           "no_reference"]

def no_reference(N: int = 1) -> np.ndarray:
    """The reference array of a loop whose law reads none: (N, 0)."""
    return np.zeros((max(int(N), 1), 0))


#: a noise sample index no instant has (the generators' "nothing drawn yet")
NO_SAMPLE = -(2 ** 62)
#: columns of the reducer array (one row per recorded channel: x..., y..., u...)
REDUCER_COLUMNS = ("peak", "sum_sq", "time_above", "final")
#: a noise generator row: [sample_time, bound, seed, sigma_0, ..., sigma_{q-1}];
#: sample_time <= 0 means "read the noise array instead"
NOISE_HEADER = 3


@njit
def _mix64(z):
    """splitmix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit hash."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


@njit
def _uniform(seed, i):
    """A uniform number in (0, 1) for counter i of stream `seed` (53 random bits)."""
    h = _mix64(np.uint64(seed) * np.uint64(0x9E3779B97F4A7C15) + np.uint64(i)
               + np.uint64(0x632BE59BD9B4E019))
    return ((h >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@njit
def noise_normal(seed, i):
    """Standard normal sample i of stream `seed` (Box-Muller on two hashed uniforms).

    Counter-based: any sample can be drawn in any order, so the batch loops, run in parallel,
    and :class:`~slidingmode.sim.BandLimitedNoise` in Python give the same numbers."""
    u1 = _uniform(seed, 2 * i)
    u2 = _uniform(seed, 2 * i + 1)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit
def noise_block(seed, n, width):
    """The (n, width) standard normals of stream `seed`, in the order the loops draw them."""
    out = np.empty((n, width))
    for j in range(n):
        for c in range(width):
            out[j, c] = noise_normal(seed, j * width + c)
    return out


@njit(inline="always")
def held_noise(G, j, q, c):
    """Channel c of sample j of the band-limited white noise of generator row G (q channels):
    sigma_c times a standard normal of stream seed, clipped to the bound if one is set."""
    v = G[NOISE_HEADER + c] * noise_normal(int(G[2]), j * q + c)
    bound = G[1]
    if bound > 0.0:
        v = min(bound, max(-bound, v))
    return v


@njit(inline="always")
def _reduce(row, v, red, thr, dt):
    """Streaming reducers of one channel: peak |v|, sum of v^2, time above thr, last v."""
    a = abs(v)
    pk = red[row, 0]
    red[row, 0] = a if a > pk else pk        # selects, not branches: this runs every step
    red[row, 1] += v * v
    red[row, 2] += dt if a > thr[row] else 0.0
    red[row, 3] = v


@njit
def run_plant(step, cp, z, rhs, pstep, use_step, out, pp, x0, W, WG, V, VG, Rf, measure_state,
              nv, ns, nu, p, t0, dt, N, substeps, X, Y, U, S, dec, red, thr):
    """The sampled-data loop: at each t_k the output kernel `out` gives y_k, the law `step`
    gets [y_k + v_k ; r_k] (or the state x_k plus noise with `measure_state`) and sets u_k;
    then the plant advances over the hold (u_k and w_k held) by classical RK4 on `rhs` with
    `substeps` steps, or, with `use_step`, by its own step x_{k+1} = pstep(t_k, dt, x_k,
    u_k, w_k) (an LTI plant's exact ZOH step, a discrete plant's step); the other of rhs /
    pstep is a placeholder.

    The held signals w_k (q channels) and v_k (nv channels) are rows of W / V, or, when
    the generator row WG / VG has a sample time, its band-limited white noise (drawn again
    only when the noise's sample index changes). Records x_k, y_k, u_k, s_k every `dec`-th
    sample into X, Y, U, S (dec = 0: none; each array's width says how many channels it
    keeps, 0 for a trajectory not kept) and the streaming reducers into `red` (none when
    it has no rows); returns k_bad, the first step with a non-finite state or input
    (recording stops there), or -1.

    The sampling body is written out in the loop, not in an inlined helper: numba's
    IR-level inlining of a helper this size doubles the cost of a step.
    """
    n = x0.size
    nr = Rf.shape[1]
    w_gen = WG[0] > 0.0
    v_gen = VG[0] > 0.0
    nw = WG.size - NOISE_HEADER if w_gen else W.shape[1]
    x = x0.copy(); u = np.zeros(nu); s = np.zeros(max(ns, 1)); ym = np.empty(nv + nr)
    y = np.empty(p); w = np.zeros(max(nw, 1)); v = np.zeros(max(nv, 1))
    k1 = np.empty(n); k2 = np.empty(n); k3 = np.empty(n); k4 = np.empty(n); xt = np.empty(n)
    h = dt / substeps
    # raw pointers, taken once: the buffers are reused for the whole run
    px = x.ctypes; pu = u.ctypes; pw = w.ctypes; pP = pp.ctypes; py = y.ctypes
    pxt = xt.ctypes; pk1 = k1.ctypes; pk2 = k2.ctypes; pk3 = k3.ctypes; pk4 = k4.ctypes
    pym = ym.ctypes; pz = z.ctypes; pc = cp.ctypes; ps = s.ctypes
    has_red = red.shape[0] > 0
    # the recorded channels: a trajectory that is not kept has none (an (Nd, 0) array)
    nxr = X.shape[1]; npr = Y.shape[1]; nur = U.shape[1]; nsr = S.shape[1]
    k_rec = 0 if dec > 0 else -1             # the next recorded step (-1: none)
    kk = 0
    jv = jw = NO_SAMPLE                       # the generators' current sample indices
    for k in range(N):
        t = t0 + k * dt
        out(t, px, pu, pP, py)
        # measurement: y_k (or x_k) plus v_k, then the reference r_k; v_k and w_k are
        # written out one after the other (a loop over the two signals costs 30 % more)
        if v_gen:
            j = int(math.floor(t / VG[0] + 1e-9))
            if j != jv:
                jv = j
                for c in range(nv):
                    v[c] = held_noise(VG, j, nv, c)
        elif V.shape[1] > 0:                  # (no columns: no noise, v stays zero)
            for c in range(nv):
                v[c] = V[k, c]
        if measure_state:
            for i in range(n):
                ym[i] = x[i] + v[i]
        else:
            for r in range(p):
                ym[r] = y[r] + v[r]
        for c in range(nr):
            ym[nv + c] = Rf[k, c]
        step(t, pym, pz, pc, pu, ps)
        bad = 0.0                              # NaN or inf anywhere makes bad NaN
        for i in range(nu):
            bad += u[i] * 0.0
        for i in range(n):
            bad += x[i] * 0.0
        if k == k_rec:
            for i in range(nxr):
                X[kk, i] = x[i]
            for r in range(npr):
                Y[kk, r] = y[r]
            for i in range(nur):
                U[kk, i] = u[i]
            for i in range(nsr):
                S[kk, i] = s[i]
            kk += 1
            k_rec += dec
        if has_red:
            for i in range(n):
                _reduce(i, x[i], red, thr, dt)
            for r in range(p):
                _reduce(n + r, y[r], red, thr, dt)
            for i in range(nu):
                _reduce(n + p + i, u[i], red, thr, dt)
        if bad != 0.0:
            return k
        # the disturbance w_k, held over the step
        if w_gen:
            j = int(math.floor(t / WG[0] + 1e-9))
            if j != jw:
                jw = j
                for c in range(nw):
                    w[c] = held_noise(WG, j, nw, c)
        else:
            for c in range(nw):
                w[c] = W[k, c]
        if use_step:
            pstep(t, dt, px, pu, pw, pP, pxt)
            for i in range(n):
                x[i] = xt[i]
            continue
        ts = t
        for _ in range(substeps):
            rhs(ts, px, pu, pw, pP, pk1)
            for i in range(n):
                xt[i] = x[i] + 0.5 * h * k1[i]
            rhs(ts + 0.5 * h, pxt, pu, pw, pP, pk2)
            for i in range(n):
                xt[i] = x[i] + 0.5 * h * k2[i]
            rhs(ts + 0.5 * h, pxt, pu, pw, pP, pk3)
            for i in range(n):
                xt[i] = x[i] + h * k3[i]
            rhs(ts + h, pxt, pu, pw, pP, pk4)
            for i in range(n):
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            ts += h
    return -1


@cfunc(RHS_SIG)
def NO_RHS(t, x_ptr, u_ptr, w_ptr, p_ptr, dx_ptr):  # noqa: N802
    """Placeholder right-hand side of :func:`run_plant` (never called: the plant steps)."""


@cfunc(STEP_SIG)
def NO_STEP(t, dt, x_ptr, u_ptr, w_ptr, p_ptr, xn_ptr):  # noqa: N802
    """Placeholder step of :func:`run_plant` (never called: RK4 on the right-hand side)."""


#: parameters of :func:`lti_rhs` / :func:`lti_output`
LTI_LAYOUT = Layout(scalars=("n", "m", "q", "p"), arrays=("A", "B", "E", "C", "D"))
_N, _M, _Q, _P = (LTI_LAYOUT.slot(k) for k in ("n", "m", "q", "p"))
_A, _B, _E, _C, _D = (LTI_LAYOUT.slot(k) for k in ("A", "B", "E", "C", "D"))


def lti_params(A, B, C, D, E) -> np.ndarray:
    """Parameter vector of :func:`lti_rhs` / :func:`lti_output`."""
    n, m = B.shape
    return LTI_LAYOUT.pack(n=n, m=m, q=E.shape[1], p=C.shape[0], A=A, B=B, E=E, C=C, D=D)


@cfunc(RHS_SIG)
def lti_rhs(t, x_ptr, u_ptr, w_ptr, p_ptr, dx_ptr):
    """x' = A x + B u + E w of an LTI plant integrated by RK4 (parameters :data:`LTI_LAYOUT`)."""
    P = carray(p_ptr, (1,))
    P = carray(p_ptr, (int(P[0]),))
    n = int(P[_N]); m = int(P[_M]); q = int(P[_Q])
    affine_map(P, n, int(P[_A]), n, carray(x_ptr, (n,)), int(P[_B]), m,
               carray(u_ptr, (max(m, 1),)), int(P[_E]), q, carray(w_ptr, (max(q, 1),)),
               carray(dx_ptr, (n,)))


@cfunc(OUTPUT_SIG)
def lti_output(t, x_ptr, u_ptr, p_ptr, y_ptr):
    """y = C x + D u of an LTI plant (parameters :data:`LTI_LAYOUT`)."""
    P = carray(p_ptr, (1,))
    P = carray(p_ptr, (int(P[0]),))
    n = int(P[_N]); m = int(P[_M]); p = int(P[_P])
    u = carray(u_ptr, (max(m, 1),))
    affine_map(P, p, int(P[_C]), n, carray(x_ptr, (n,)), int(P[_D]), m, u, 0, 0, u,
               carray(y_ptr, (p,)))
