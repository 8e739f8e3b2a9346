"""Chattering and reaching measures of sampled responses (dissertation section 5.4:
"the energy of the states after both states converge to the sliding manifold").

Each measure takes one run, or a batch of runs along a leading run axis (the Monte Carlo of
:func:`~slidingmode.sim.simulate_batch`); a batch gives every run the value its single-run
form gives (the same formula, vectorised over runs).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import prange

from slidingmode.jit import njit
from slidingmode.metrics._metrics import chattering_energy, total_variation, total_variations

__all__ = ["CHATTERING_MEASURES", "SMOOTH_SAMPLES", "first_crossing", "band_reaching_time",
           "chattering_measures", "percentile_band"]

#: the chattering measures of :func:`chattering_measures`: key -> definition
CHATTERING_MEASURES = {
    "L2": "L2 norm of x_i over [t_c, T]",
    "L2hp": "L2 norm of x_i minus its 50-sample moving average over [t_c, T] (the fast part "
            "only; the slow convergence along the surface removed)",
    "TV": "total variation of x_i per second over [t_c, T] (sum |x_i[k+1] - x_i[k]| / time)",
}
#: length of the moving average removed by the L2hp measure (as chattering_energy's 'smooth')
SMOOTH_SAMPLES = 50


def _time(t: Any) -> np.ndarray:
    t = np.asarray(t, float).reshape(-1)
    if t.size < 2:
        raise ValueError(f"`t` must hold at least two sample times, got {t.size}.")
    return t


def _runs_by_time(name: str, s: Any, t: np.ndarray) -> np.ndarray:
    """A batch of one-channel series, (R, N) or (R, N, 1), as an (R, N) array."""
    s = np.asarray(s, float)
    if s.ndim == 3 and s.shape[2] == 1:
        s = s[:, :, 0]
    if s.ndim != 2 or s.shape[1] != t.size:
        raise ValueError(f"`{name}` must be one run of {t.size} samples or a batch of shape "
                         f"(runs, {t.size}) or (runs, {t.size}, 1), got shape {s.shape}.")
    return s


def first_crossing(t: Any, s: Any) -> float | np.ndarray:
    """First time the scalar series `s` changes sign relative to s[0] (the state reaches
    s = 0, the reaching time of a sliding variable); nan if it never does.

    Parameters
    ----------
    t : sample times, 1-D (N,).
    s : the sliding variable at `t`: one run (N,) or (N, 1), or a batch (R, N) or (R, N, 1).

    Returns
    -------
    float for one run, (R,) array for a batch.
    """
    t = np.asarray(t, float).reshape(-1)
    s = np.asarray(s, float)
    if s.size == t.size:
        s = s.reshape(-1)
        hit = np.flatnonzero(s * np.sign(s[0]) <= 0.0)
        return float(t[hit[0]]) if hit.size else float("nan")
    s = np.ascontiguousarray(_runs_by_time("s", s, t))
    out = np.empty(s.shape[0])
    _first_crossings(t, s, out)
    return out


@njit(parallel=True)
def _first_crossings(t, s, out):
    """Per run r, t at the first k with s[r, k] sgn(s[r, 0]) <= 0, nan if none (the test
    of the single-run form, scanned until it first holds; runs over the cores)."""
    for r in prange(s.shape[0]):
        g = np.sign(s[r, 0])
        out[r] = np.nan
        for k in range(s.shape[1]):
            if s[r, k] * g <= 0.0:
                out[r] = t[k]
                break


def band_reaching_time(t: Any, s: Any, band: float) -> np.ndarray:
    """Per run, the first time after which |s| stays within `band`: the batch form of
    :func:`~slidingmode.metrics.reaching_time` (t[0] if |s| never leaves the band, nan if it
    is outside at the last sample).

    Parameters
    ----------
    t : sample times (N,).
    s : (R, N) or (R, N, 1) one-channel series of R runs.
    band : the half-width of the band.
    """
    t = _time(t)
    s = np.ascontiguousarray(_runs_by_time("s", s, t))
    out = np.empty(s.shape[0])
    _band_reaching_times(t, s, float(band), out)
    return out


@njit(parallel=True)
def _band_reaching_times(t, s, band, out):
    """Per run r, t just after the last sample with |s| > band: t[0] if there is none, nan
    if it is the last sample (scanned from the end; runs over the cores)."""
    N = s.shape[1]
    for r in prange(s.shape[0]):
        out[r] = t[0]
        for k in range(N - 1, -1, -1):
            if abs(s[r, k]) > band:
                out[r] = np.nan if k == N - 1 else t[k + 1]
                break


def chattering_measures(t: Any, x: Any, t_from: Any) -> dict[str, Any]:
    """The measures of :data:`CHATTERING_MEASURES` of every column of `x` after `t_from`.

    Parameters
    ----------
    t : sample times, 1-D (N,), uniformly spaced.
    x : samples of one run (N, n), or of a batch of runs (R, N, n).
    t_from : start of the window (the reaching time): a float for one run; a float or (R,)
        array (each run's own window) for a batch.

    Returns
    -------
    dict with keys ``"{measure}_x{i}"`` (measure in L2, L2hp, TV; i = 1..n): floats for one
    run, (R,) arrays for a batch.
    """
    t = np.asarray(t, float).reshape(-1)
    xa = np.asarray(x, float)
    if xa.ndim == 3:
        return _chattering_batch(_time(t), xa, t_from)
    x = xa.reshape(t.size, -1)
    out = {}
    sel = t >= t_from
    for i in range(x.shape[1]):
        xi = x[:, i]
        out[f"L2_x{i + 1}"] = chattering_energy(t, xi, t_from)
        out[f"L2hp_x{i + 1}"] = chattering_energy(t, xi, t_from, detrend="smooth")
        out[f"TV_x{i + 1}"] = total_variation(xi[sel], t[sel])
    return out


def _chattering_batch(t: np.ndarray, x: np.ndarray, t_from: Any) -> dict[str, np.ndarray]:
    """:func:`chattering_measures` of a batch (R, N, n), each run over its own window
    x[start_r:], compiled (:func:`_window_measures`): every run gets the numbers of its
    single-run form (up to the order of the sums)."""
    R, N, n = x.shape
    if N != t.size:
        raise ValueError(f"`x` must have {t.size} samples along axis 1 (one per time in `t`), "
                         f"got shape {x.shape}.")
    t_from = np.broadcast_to(np.asarray(t_from, float), (R,))
    start = np.searchsorted(t, t_from, side="left")          # first t >= t_from
    length = N - start
    if np.any(length < 2):
        r = int(np.argmax(length < 2))
        raise ValueError(f"fewer than two samples after t_from = {t_from[r]} (run {r}).")
    x = np.ascontiguousarray(x, dtype=float)
    start = start.astype(np.int64)
    out = np.empty((R, n, 2))
    _window_measures(x, start, float(t[1] - t[0]), SMOOTH_SAMPLES, out)
    tv = np.empty((R, n))
    total_variations(x, start, tv)
    span = t[-1] - t[start]
    res = {}
    for i in range(n):
        res[f"L2_x{i + 1}"] = out[:, i, 0]
        res[f"TV_x{i + 1}"] = tv[:, i] / span
        res[f"L2hp_x{i + 1}"] = out[:, i, 1]
    return res


@njit(parallel=True)
def _window_measures(x, start, dt, smooth, out):
    """For run r and channel i of x (R, N, n), over the window x[start_r:, i]: out[r, i] =
    (L2 norm, L2 norm less its moving average of min(smooth, window) samples). The moving
    average is scipy's ``uniform_filter1d(mode='nearest')``, computed the same way (a
    running sum, the window extended by its end samples), so it gives its numbers to the
    last bit. Runs are spread over the cores (each run's sums in the same order)."""
    R, N, n = x.shape
    for r in prange(R):
        s0 = start[r]
        length = N - s0
        k = min(smooth, length)
        s1 = k // 2
        for i in range(n):
            sq = 0.0
            for j in range(s0, N):
                v = x[r, j, i]
                sq += v * v
            # the running sum over the extended window ext[m] = window[clip(m - s1)]
            tmp = 0.0
            for m in range(k):
                tmp += x[r, s0 + min(max(m - s1, 0), length - 1), i]
            d = x[r, s0, i] - tmp / k
            hp = d * d
            for ll in range(1, length):
                tmp += x[r, s0 + min(max(ll + k - 1 - s1, 0), length - 1), i] \
                    - x[r, s0 + min(max(ll - 1 - s1, 0), length - 1), i]
                d = x[r, s0 + ll, i] - tmp / k
                hp += d * d
            out[r, i, 0] = math.sqrt(sq * dt)
            out[r, i, 1] = math.sqrt(hp * dt)


def percentile_band(values: Any, lo: float = 5.0, hi: float = 95.0) -> tuple[float, float, float]:
    """Mean and the `lo`-`hi` percentile band of the finite entries of `values` (a Monte
    Carlo sample); nans if none is finite.

    Returns
    -------
    (mean, lower percentile, upper percentile)
    """
    v = np.asarray(values, float).reshape(-1)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan"), float("nan")
    return float(v.mean()), float(np.percentile(v, lo)), float(np.percentile(v, hi))
