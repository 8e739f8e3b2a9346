"""Performance measures used by the seeds."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.signal
from numba import prange

from slidingmode.jit import njit

__all__ = ["StepInfo", "step_info", "energy", "energy_ratio", "total_variation", "rms", "peak",
           "reduction_percent", "reaching_time", "chattering_energy", "psd",
           "psd_reduction_db", "log_decrement_damping", "decay_time"]


def _series(name: str, x: Any) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim == 0 or a.size == 0:
        raise ValueError(f"`{name}` must be a non-empty series.")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"`{name}` contains NaN or inf.")
    return a


def _dt(t: Any, n: int) -> np.ndarray:
    t = _series("t", t)
    if t.ndim != 1 or t.size != n:
        raise ValueError(f"`t` must be 1-D with {n} samples, got shape {t.shape}.")
    if np.any(np.diff(t) <= 0):
        raise ValueError("`t` must be strictly increasing.")
    return t


@dataclass(frozen=True)
class StepInfo:
    """Step-response figures (python-control's ``step_info`` names where they exist).

    rise_time : 10-90 % rise time [s]; settling_time : time after which the response
    stays within `band` of its final value [s]; overshoot : percent; peak, peak_time;
    final_value : mean over the settled window; steady_state_error : setpoint - final;
    std_after_settling : standard deviation over the settled window.
    """

    rise_time: float
    settling_time: float
    overshoot: float
    peak: float
    peak_time: float
    final_value: float
    steady_state_error: float
    std_after_settling: float


def step_info(t: Any, y: Any, *, setpoint: float | None = None, y0: float | None = None,
              band: float = 0.05, rise: tuple[float, float] = (0.1, 0.9),
              final_samples: int | None = None) -> StepInfo:
    """Rise time, settling time into a band, overshoot and steady-state statistics.

    Parameters
    ----------
    t, y : the response.
    setpoint : the commanded final value (default: the measured final value).
    y0 : initial value (default y[0]).
    band : settling band as a fraction of the step size (0.05 for "5 % settling").
    final_samples : number of trailing samples defining the final value and the
        standard deviation (default: the last 10 % of the record). The pneumatic
        paper uses 900 samples after settling.
    """
    y = _series("y", y).reshape(-1)
    t = _dt(t, y.size)
    y0 = float(y[0]) if y0 is None else float(y0)
    nf = max(1, y.size // 10) if final_samples is None else int(final_samples)
    tail = y[-nf:]
    yf = float(tail.mean())
    target = yf if setpoint is None else float(setpoint)
    step = target - y0
    if step == 0:
        raise ValueError("the step size is zero (setpoint equals the initial value).")
    frac = (y - y0) / step
    i_lo = np.argmax(frac >= rise[0]) if np.any(frac >= rise[0]) else None
    i_hi = np.argmax(frac >= rise[1]) if np.any(frac >= rise[1]) else None
    tr = float(t[i_hi] - t[i_lo]) if i_lo is not None and i_hi is not None else float("nan")
    err = np.abs(y - target) > band * abs(step)
    if not err.any():
        ts = 0.0
    elif err[-1]:
        ts = float("nan")
    else:
        ts = float(t[np.flatnonzero(err)[-1] + 1] - t[0])
    ip = int(np.argmax((y - y0) * np.sign(step)))
    over = max(0.0, float((y[ip] - target) / step * 100.0))
    return StepInfo(rise_time=tr, settling_time=ts, overshoot=over, peak=float(y[ip]),
                    peak_time=float(t[ip] - t[0]), final_value=yf,
                    steady_state_error=float(target - yf), std_after_settling=float(tail.std()))


def energy(x: Any, dt: float | None = None, *, t: Any = None) -> float:
    r"""L2 norm :math:`\|x\|_2 = (\int \sum_i x_i^2 dt)^{1/2}` by the rectangle rule
    (samples held over `dt`, as the zero-order hold applies them)."""
    x = _series("x", x)
    if t is not None:
        t = _dt(t, x.shape[0])
        w = np.diff(np.append(t, t[-1] + (t[-1] - t[-2] if t.size > 1 else 1.0)))
    elif dt is not None:
        w = np.full(x.shape[0], float(dt))
    else:
        raise ValueError("give `dt` or `t`.")
    sq = x.reshape(x.shape[0], -1) ** 2
    return float(np.sqrt(np.sum(sq.sum(axis=1) * w)))


def energy_ratio(proposed: Any, reference: Any, dt: float) -> float:
    r"""Percentage output energy ratio :math:`100\,\|y_o\|_2 / \|y_c\|_2`
    (dissertation eqs 5-54, 6-31)."""
    e_ref = energy(reference, dt)
    if e_ref == 0:
        raise ValueError("the reference signal has zero energy.")
    return 100.0 * energy(proposed, dt) / e_ref


def total_variation(u: Any, t: Any = None, *, per_second: bool = True) -> float | np.ndarray:
    """Total variation sum |u_{k+1} - u_k| (summed over channels), per second of record
    when `per_second` (a chattering / smoothness measure).

    `u` is one run, (N,) or (N, c), or a batch of runs along a leading axis, (R, N, c):
    then an (R,) array of each run's value. Both go through one compiled sum
    (:func:`total_variations`)."""
    u = _series("u", u)
    batch = u.ndim == 3
    runs = np.ascontiguousarray(u if batch else u.reshape(1, u.shape[0], -1))
    if runs.shape[1] < 2:
        raise ValueError(f"`u` must have at least two samples per run, got shape {u.shape}.")
    per_channel = np.empty((runs.shape[0], runs.shape[2]))
    total_variations(runs, np.zeros(runs.shape[0], dtype=np.int64), per_channel)
    out = per_channel.sum(axis=1)
    tv = out if batch else float(out[0])
    if not per_second:
        return tv
    if t is None:
        raise ValueError("`t` is needed for the total variation per second; pass `t`, or "
                         "per_second=False for the plain total variation.")
    t = _dt(t, runs.shape[1])
    return tv / float(t[-1] - t[0])


@njit(parallel=True)
def total_variations(u, start, out):
    """The compiled total variation: out[r, i] = sum over k > start[r] of
    |u[r, k, i] - u[r, k-1, i]| for runs r and channels i of u (R, N, c), in four
    interleaved partial sums (independent additions: four times the speed of one chain);
    runs over the cores. :func:`total_variation` and the batch chattering measures (each
    run's window from its own start) both call it."""
    R, N, m = u.shape
    for r in prange(R):
        for i in range(m):
            a0 = 0.0; a1 = 0.0; a2 = 0.0; a3 = 0.0
            k = start[r] + 1
            while k + 3 < N:
                a0 += abs(u[r, k, i] - u[r, k - 1, i])
                a1 += abs(u[r, k + 1, i] - u[r, k, i])
                a2 += abs(u[r, k + 2, i] - u[r, k + 1, i])
                a3 += abs(u[r, k + 3, i] - u[r, k + 2, i])
                k += 4
            while k < N:
                a0 += abs(u[r, k, i] - u[r, k - 1, i])
                k += 1
            out[r, i] = (a0 + a1) + (a2 + a3)


def rms(x: Any) -> float:
    """Root mean square over all samples (and channels)."""
    x = _series("x", x)
    return float(np.sqrt(np.mean(x ** 2)))


def peak(x: Any) -> float:
    """max |x|."""
    return float(np.max(np.abs(_series("x", x))))


def reduction_percent(controlled: float, reference: float) -> float:
    """100 (1 - controlled / reference): how much smaller `controlled` is."""
    if reference == 0:
        raise ValueError("the reference value is zero.")
    return 100.0 * (1.0 - controlled / reference)


def reaching_time(t: Any, s: Any, band: float) -> float:
    """First time after which |s| stays within `band` (all channels); nan if never."""
    s = _series("s", s)
    t = _dt(t, s.shape[0])
    out = np.abs(s.reshape(s.shape[0], -1)).max(axis=1) > band
    if not out.any():
        return float(t[0])
    last = np.flatnonzero(out)[-1]
    return float("nan") if last == out.size - 1 else float(t[last + 1])


def chattering_energy(t: Any, x: Any, t_from: float, *, detrend: str | None = None) -> float:
    """Energy (L2 norm) of `x` after `t_from` (the reaching time), optionally of its
    high-pass part: `detrend='mean'` removes the mean, 'linear' a fitted line,
    'smooth' a 50-sample moving average, leaving only the fast (chattering) part."""
    x = _series("x", x)
    t = _dt(t, x.shape[0])
    sel = t >= t_from
    if sel.sum() < 2:
        raise ValueError(f"fewer than two samples after t_from = {t_from}.")
    seg = x[sel].reshape(sel.sum(), -1).copy()
    if detrend == "mean":
        seg -= seg.mean(axis=0)
    elif detrend == "linear":
        seg = scipy.signal.detrend(seg, axis=0, type="linear")
    elif detrend == "smooth":
        import scipy.ndimage
        k = min(50, seg.shape[0])
        seg -= scipy.ndimage.uniform_filter1d(seg, size=k, axis=0, mode="nearest")
    elif detrend is not None:
        raise ValueError(f"`detrend` must be None, 'mean', 'linear' or 'smooth', got {detrend!r}.")
    return energy(seg, float(t[1] - t[0]))


def psd(x: Any, fs: float, *, nperseg: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Welch power spectral density (:func:`scipy.signal.welch`, Hann window)."""
    x = _series("x", x).reshape(-1)
    if nperseg is None:
        nperseg = min(x.size, max(256, int(fs * 4)))
    return scipy.signal.welch(x, fs=fs, nperseg=min(nperseg, x.size))


def psd_reduction_db(reference: Any, controlled: Any, fs: float, f0: float, *,
                     nperseg: int | None = None, halfwidth: float | None = None) -> float:
    """dB reduction of the PSD peak near `f0`: 10 log10(P_ref / P_ctl), each taken as
    the maximum over f0 +/- halfwidth (default: two frequency bins)."""
    f, pr = psd(reference, fs, nperseg=nperseg)
    _, pc = psd(controlled, fs, nperseg=nperseg)
    hw = 2 * (f[1] - f[0]) if halfwidth is None else halfwidth
    sel = np.abs(f - f0) <= hw
    if not sel.any():
        raise ValueError(f"no PSD bin near f0 = {f0} Hz.")
    return float(10.0 * np.log10(pr[sel].max() / max(pc[sel].max(), 1e-300)))


def log_decrement_damping(t: Any, x: Any, *, n_cycles: int | None = None,
                          t_from: float | None = None,
                          frequency: float | None = None) -> float:
    r"""Damping ratio from the logarithmic decrement (dissertation eq 4-19).

    :math:`\delta = \frac{1}{n}\ln(x_0/x_n)`, :math:`\zeta = \delta/\sqrt{4\pi^2+\delta^2}`,
    with x_0, x_n positive peaks n cycles apart (default: all peaks found, fitted by
    least squares on ln(peak) against peak index, which is robust to noise).
    `frequency` [Hz], if given, keeps one peak per cycle (peaks at least 0.7 periods
    apart), so ripple of higher modes does not count as cycles.
    """
    x = _series("x", x).reshape(-1)
    t = _dt(t, x.size)
    if t_from is not None:
        sel = t >= t_from
        t, x = t[sel], x[sel]
    dist = None
    if frequency is not None:
        if not frequency > 0:
            raise ValueError(f"`frequency` must be > 0, got {frequency}.")
        dist = max(1, int(0.7 / (frequency * (t[1] - t[0]))))
    pk, _ = scipy.signal.find_peaks(x, distance=dist)
    pk = pk[x[pk] > 0]
    if pk.size < 2:
        raise ValueError("fewer than two positive peaks: cannot take a log decrement.")
    if n_cycles is not None:
        if n_cycles >= pk.size:
            raise ValueError(f"only {pk.size} peaks; n_cycles must be below that.")
        delta = np.log(x[pk[0]] / x[pk[n_cycles]]) / n_cycles
    else:
        slope = np.polyfit(np.arange(pk.size), np.log(x[pk]), 1)[0]
        delta = -slope
    return float(delta / np.sqrt(4 * np.pi ** 2 + delta ** 2))


def decay_time(t: Any, x: Any, t_start: float, *, fraction: float = 0.05,
               window: float | None = None) -> float:
    """Time after `t_start` until the envelope of |x| falls, for good, below `fraction`
    of its level at `t_start` (level: max |x| over one `window` before t_start,
    default 1 s). Returns nan if it never does within the record."""
    x = _series("x", x).reshape(-1)
    t = _dt(t, x.size)
    w = 1.0 if window is None else window
    before = (t >= t_start - w) & (t < t_start)
    if not before.any():
        raise ValueError("no samples before t_start to set the reference level.")
    level = np.abs(x[before]).max()
    after = t >= t_start
    above = np.abs(x[after]) > fraction * level
    if not above.any():
        return 0.0
    last = np.flatnonzero(above)[-1]
    if last == above.size - 1:
        return float("nan")
    return float(t[after][last + 1] - t_start)
