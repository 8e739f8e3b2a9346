"""Batch simulation: many runs of one loop, each with its own parameters, initial state and
noise, reduced in the loop (peaks, RMS, energies, time above a threshold, final state,
decimated trajectories) so thousands of long runs fit in memory."""
from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from slidingmode.control import Controller
from slidingmode.jit import JIT_ENABLED, compiled
from slidingmode.plants import DiscretePlant, LTIPlant, Plant
from slidingmode.sim import _batch_kernels, _kernels, _lanes
from slidingmode.sim._signals import Signal, as_sampled
from slidingmode.sim._simulate import (control_instants, measure_mode, plant_sizes, progress,
                                       reference_width, simulate)

__all__ = ["simulate_batch", "BatchResult", "BandLimitedNoise"]

_GROUPS = ("x", "y", "u")


@dataclass(frozen=True)
class BandLimitedNoise:
    r"""Band-limited white noise generated inside the batch loop, one realisation per run.

    Samples held over `sample_time`, each normal with variance ``power / sample_time``
    (Simulink's block, as :func:`~slidingmode.sim.band_limited_white_noise`), optionally
    clipped to [-bound, bound]. Run r uses stream ``seeds[r]`` of a counter-based generator
    (splitmix64 hashes, Box-Muller), so no noise array is materialised per run and
    :meth:`signal` gives the same samples in Python.

    Parameters
    ----------
    power : float or (q,) array
        Noise power (PSD height) per channel.
    sample_time : float
        Hold time of each sample [s].
    seeds : sequence of int
        One stream per run (its length is the number of runs).
    width : int
        Number of channels q.
    bound : float, optional
        Clip level.
    """

    power: Any
    sample_time: float
    seeds: Sequence[int]
    width: int = 1
    bound: float | None = None

    def __post_init__(self):
        if not self.sample_time > 0:
            raise ValueError(f"`sample_time` must be > 0, got {self.sample_time}.")
        pw = np.broadcast_to(np.asarray(self.power, float), (self.width,))
        if np.any(pw < 0) or not np.all(np.isfinite(pw)):
            raise ValueError(f"`power` must be finite and >= 0, got {self.power}.")
        if self.bound is not None and not self.bound > 0:
            raise ValueError(f"`bound` must be > 0, got {self.bound}.")
        if len(self.seeds) == 0 or any(int(s) != s or s < 0 for s in self.seeds):
            raise ValueError("`seeds` must be one or more non-negative integers.")

    @property
    def sigma(self) -> np.ndarray:
        return np.sqrt(np.broadcast_to(np.asarray(self.power, float), (self.width,))
                       / self.sample_time)

    def generator_rows(self) -> np.ndarray:
        """(R, 3 + q) rows [sample_time, bound, seed, sigma...] read by the loops."""
        rows = np.empty((len(self.seeds), _kernels.NOISE_HEADER + self.width))
        rows[:, 0] = self.sample_time
        rows[:, 1] = 0.0 if self.bound is None else self.bound
        rows[:, 2] = np.asarray(self.seeds, float)
        rows[:, _kernels.NOISE_HEADER:] = self.sigma
        return rows

    def signal(self, run: int, t_final: float) -> Signal:
        """The realisation of run `run` as a :class:`~slidingmode.sim.Signal`."""
        n = int(np.ceil(t_final / self.sample_time)) + 1
        vals = np.asarray(_kernels.noise_block(int(self.seeds[run]), n, self.width)) * self.sigma
        if self.bound is not None:
            vals = np.clip(vals, -self.bound, self.bound)
        return Signal(t=np.arange(n) * self.sample_time, values=vals, kind="zoh")


@dataclass(frozen=True)
class BatchResult:
    """The recorded outcome of :func:`simulate_batch`.

    Attributes
    ----------
    t : (Nd,) times of the decimated samples (empty when no trajectories were kept)
    x, y, u, s : (R, Nd, .) decimated trajectories, or None
    reducers : (R, n + p + m, 4) streaming reducers per channel (x..., y..., u...), columns
        :data:`REDUCER_COLUMNS` ('peak' |v|, 'sum_sq' of v over all samples, 'time_above'
        the threshold [s], 'final' v at the last sample)
    dt : control sample time [s]; n_samples : samples per run
    state_names, output_names, input_names : channel labels
    run_coords : name -> (R,) or (R, k) values varied per run (x0, parameters, seeds)
    info : how it ran ('path': 'cores' / 'lanes' / 'python', 'method', ...)
    """

    t: np.ndarray
    x: np.ndarray | None
    y: np.ndarray | None
    u: np.ndarray | None
    s: np.ndarray | None
    reducers: np.ndarray
    dt: float
    n_samples: int
    state_names: tuple[str, ...]
    output_names: tuple[str, ...]
    input_names: tuple[str, ...]
    run_coords: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    REDUCER_COLUMNS = _kernels.REDUCER_COLUMNS

    @property
    def runs(self) -> int:
        return self.reducers.shape[0]

    def _slice(self, group: str) -> slice:
        n, p = len(self.state_names), len(self.output_names)
        if group == "x":
            return slice(0, n)
        if group == "y":
            return slice(n, n + p)
        if group == "u":
            return slice(n + p, n + p + len(self.input_names))
        raise ValueError(f"signal group must be 'x', 'y' or 'u', got {group!r}.")

    def peak(self, group: str = "x") -> np.ndarray:
        """(R, channels) max |v| over the run."""
        return self.reducers[:, self._slice(group), 0].copy()

    def rms(self, group: str = "x") -> np.ndarray:
        """(R, channels) root mean square over the run's samples."""
        return np.sqrt(self.reducers[:, self._slice(group), 1] / self.n_samples)

    def energy(self, group: str = "u") -> np.ndarray:
        """(R, channels) L2 energy, the sum of v_k^2 dt."""
        return self.reducers[:, self._slice(group), 1] * self.dt

    def time_above(self, group: str = "x") -> np.ndarray:
        """(R, channels) time [s] with |v| above the threshold given to simulate_batch."""
        return self.reducers[:, self._slice(group), 2].copy()

    def final(self, group: str = "x") -> np.ndarray:
        """(R, channels) value at the last sample."""
        return self.reducers[:, self._slice(group), 3].copy()

    def to_xarray(self) -> "xarray.Dataset":  # noqa: F821 - xarray imported on use
        """An ``xarray.Dataset`` with dimensions run, time, state, output, input; the run
        parameters as coordinates along run."""
        import xarray as xr

        names = {"x": ("state", self.state_names), "y": ("output", self.output_names),
                 "u": ("input", self.input_names)}
        data = {}
        for g, (dim, _labels) in names.items():
            data[f"peak_{g}"] = (("run", dim), self.peak(g))
            data[f"rms_{g}"] = (("run", dim), self.rms(g))
            data[f"energy_{g}"] = (("run", dim), self.energy(g))
            data[f"time_above_{g}"] = (("run", dim), self.time_above(g))
            data[f"final_{g}"] = (("run", dim), self.final(g))
            traj = getattr(self, g)
            if traj is not None:
                data[g] = (("run", "time", dim), traj)
        coords: dict = {"run": np.arange(self.runs), "state": list(self.state_names),
                        "output": list(self.output_names), "input": list(self.input_names)}
        if self.t.size and any(getattr(self, g) is not None for g in names):
            coords["time"] = self.t
        for k, v in self.run_coords.items():
            v = np.asarray(v)
            coords[k] = ("run", v) if v.ndim == 1 else (("run", f"{k}_dim"), v)
        return xr.Dataset(data, coords=coords, attrs={"dt": self.dt,
                                                      "n_samples": self.n_samples,
                                                      **{k: str(v) for k, v in self.info.items()}})


def _runs_of(name: str, a: Any, R: int | None) -> int | None:
    n = np.asarray(a).shape[0]
    if R is not None and n != R:
        raise ValueError(f"`{name}` has {n} runs along its first axis but the batch has {R}.")
    return n


def _per_run_params(base: np.ndarray, layout: Any, values: Mapping[str, Any] | None, R: int,
                    who: str) -> tuple[np.ndarray, dict]:
    """(R, k) parameter rows: `base` with the named fields replaced per run."""
    rows = np.repeat(base[None, :], R, axis=0)
    if not values:
        return rows, {}
    if layout is None:
        raise ValueError(f"the {who}'s kernel declares no parameter layout, so "
                         f"`{who}_params` cannot name its parameters.")
    coords = {}
    for name, v in values.items():
        v = np.asarray(v, dtype=float)
        if v.shape[0] != R:
            raise ValueError(f"`{who}_params[{name!r}]` has {v.shape[0]} runs; the batch has {R}.")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"`{who}_params[{name!r}]` contains NaN or inf.")
        for r in range(R):
            rows[r] = layout.replace(rows[r], {name: v[r]})
        coords[name] = v
    return np.ascontiguousarray(rows), coords


def _held_input(name: str, spec: Any, t: np.ndarray, width: int, R: int):
    """(array (Ra, N, width), generator rows (R, 3 + width)) for a disturbance or noise."""
    N = t.size
    off = np.zeros((R, _kernels.NOISE_HEADER + max(width, 0)))
    if isinstance(spec, BandLimitedNoise):
        if spec.width != width:
            raise ValueError(f"`{name}` generates {spec.width} channels; the loop needs {width}.")
        if len(spec.seeds) != R:
            raise ValueError(f"`{name}` has {len(spec.seeds)} seeds; the batch has {R} runs.")
        return np.zeros((1, 1, max(width, 1))), np.ascontiguousarray(spec.generator_rows())
    a = np.asarray(spec, dtype=float) if isinstance(spec, np.ndarray) else None
    if a is not None and a.ndim == 3:
        if a.shape[0] != R:
            raise ValueError(f"`{name}` has {a.shape[0]} runs along its first axis; the batch "
                             f"has {R}.")
        arr = np.stack([as_sampled(a[r], t, width, name) for r in range(R)])
        return np.ascontiguousarray(arr.reshape(R, N, width)), off
    return as_sampled(spec, t, width, name)[None, :, :].copy(), off


#: the trajectories a batch can keep, in the order of the recorder's arrays
_TRAJECTORIES = ("x", "y", "u", "s")


def simulate_batch(plant: Plant, controller: Controller, t_final: float, dt_control: float, *,
                   runs: int | None = None, x0: Any = None,
                   plant_params: Mapping[str, Any] | None = None,
                   controller_params: Mapping[str, Any] | None = None,
                   disturbance: Any = None, measurement_noise: Any = None,
                   decimate: int | None = None,
                   trajectories: Collection[str] = ("x", "y", "u", "s"),
                   threshold: Mapping[str, Any] | None = None,
                   method: Literal["auto", "exact", "rk4", "discrete"] = "auto",
                   substeps: int = 1, measure: Literal["auto", "state", "output"] = "auto",
                   backend: Literal["auto", "numba", "python"] = "auto",
                   parallel: Literal["auto", "cores", "lanes"] = "auto",
                   progress_bar: bool = False, t0: float = 0.0,
                   reference: Any = None) -> BatchResult:
    r"""Simulate R runs of one sampled-data loop, each with its own variation.

    The loop is the one :func:`~slidingmode.sim.simulate` runs (controller at its rate,
    zero-order hold, exact / RK4 / the plant's own step); runs are spread over the cores.

    Parameters
    ----------
    plant, controller, t_final, dt_control, method, substeps, measure, t0
        As for :func:`~slidingmode.sim.simulate`.
    runs : int, optional
        Number of runs R (default: the leading axis of the per-run inputs).
    x0 : (n,) or (R, n) array_like, optional
        Initial states (default ``plant.x0`` for every run).
    plant_params, controller_params : mapping name -> (R,) or (R, k), optional
        Per-run values of named kernel parameters (the kernel's
        :class:`~slidingmode.jit.Layout` names them), e.g. ``plant_params={"c0": c0s}``.
        For an :class:`~slidingmode.plants.LTIPlant`: 'A', 'B', 'E' (each run discretised).
    disturbance, measurement_noise : optional
        Shared by every run (a Signal, callable or (N, q) array), per run as an (R, N, q)
        array, or generated in the loop by a :class:`BandLimitedNoise` (one seed per run).
    decimate : int, optional
        Keep every k-th sample of x, y, u, s (1: full trajectories; None: none, reducers only).
    trajectories : collection of {'x', 'y', 'u', 's'}
        Which trajectories `decimate` keeps (default all four); the others are None in the
        result and cost no memory (the reducers still cover x, y and u).
    threshold : mapping 'x' / 'y' / 'u' -> (channels,) levels, optional
        For the time each |channel| spends above its level.
    reference : optional
        The reference a tracking law reads (see :func:`~slidingmode.sim.simulate`): shared
        by every run (a Signal, callable or (N, nr) array) or per run as an (R, N, nr)
        array.
    backend : {'auto', 'numba', 'python'}
        'python' (or no compiled kernels, or SLIDINGMODE_DISABLE_JIT=1): a loop of
        :func:`~slidingmode.sim.simulate` calls reduced in numpy, with the same results.
    parallel : {'auto', 'cores', 'lanes'}
        'cores': one run per thread, any compiled plant and law. 'lanes': runs as SIMD lanes
        (blocks of runs stepped together, the lane loop innermost), for plants and laws that
        provide block kernels (``plant.block_kernel(dt)``, ``controller.block_kernel()``) with
        parameters shared by the runs. 'auto': lanes where possible.
    progress_bar : bool
        A progress bar over runs (Python path only; the compiled path runs at once).

    Returns
    -------
    BatchResult

    Raises
    ------
    ValueError
        Inconsistent run counts or widths, unknown parameter names, NaN inputs.
    FloatingPointError
        If a run becomes non-finite (the message names the run and the time).
    """
    if not (np.isfinite(t_final) and np.isfinite(dt_control)) or dt_control <= 0 \
            or t_final <= t0:
        raise ValueError(f"need finite t_final > t0 and dt_control > 0, got t_final={t_final}, "
                         f"t0={t0}, dt_control={dt_control}.")
    if decimate is not None and (int(decimate) != decimate or decimate < 1):
        raise ValueError(f"`decimate` must be a positive integer or None, got {decimate!r}.")
    dec = 0 if decimate is None else int(decimate)
    if isinstance(trajectories, str) or not set(trajectories) <= set(_TRAJECTORIES):
        raise ValueError(f"`trajectories` must be a collection of {_TRAJECTORIES}, got "
                         f"{trajectories!r}.")
    kept = tuple(k for k in _TRAJECTORIES if k in set(trajectories))
    t = control_instants(t_final, dt_control, t0)
    N = t.size
    n, m, p, q = plant_sizes(plant, controller)
    # how many runs
    R = runs
    if x0 is not None and np.ndim(x0) == 2:
        R = _runs_of("x0", x0, R)
    for name, d in (("plant_params", plant_params), ("controller_params", controller_params)):
        for k, v in (d or {}).items():
            R = _runs_of(f"{name}[{k!r}]", v, R)
    for name, spec in (("disturbance", disturbance), ("measurement_noise", measurement_noise)):
        if isinstance(spec, BandLimitedNoise):
            R = _runs_of(f"{name}.seeds", spec.seeds, R)
        elif isinstance(spec, np.ndarray) and spec.ndim == 3:
            R = _runs_of(name, spec, R)
    if isinstance(reference, np.ndarray) and reference.ndim == 3:
        R = _runs_of("reference", reference, R)
    if R is None:
        raise ValueError("give `runs`, or per-run inputs with a leading run axis.")
    if int(R) != R or R < 1:
        raise ValueError(f"`runs` must be a positive integer, got {R!r}.")
    R = int(R)
    X0 = np.array(plant.x0 if x0 is None else x0, dtype=float)
    X0 = np.ascontiguousarray(np.broadcast_to(X0.reshape(-1, n) if X0.ndim == 2 else X0, (R, n)))
    if not np.all(np.isfinite(X0)):
        raise ValueError("`x0` contains NaN or inf.")
    measure_state = measure_mode(plant, controller, measure)
    nv = n if measure_state else p
    W, WG = _held_input("disturbance", disturbance, t, q, R)
    V, VG = _held_input("measurement_noise", measurement_noise, t, nv, R)
    nr = reference_width(controller, reference)
    RF, _ = _held_input("reference", reference, t, nr, R)
    thr = np.full(n + p + m, np.inf)
    for g, levels in (threshold or {}).items():
        sl = {"x": slice(0, n), "y": slice(n, n + p), "u": slice(n + p, n + p + m)}.get(g)
        if sl is None:
            raise ValueError(f"`threshold` keys are 'x', 'y', 'u'; got {g!r}.")
        thr[sl] = np.broadcast_to(np.asarray(levels, float), (sl.stop - sl.start,))
    if method == "auto":
        method = ("exact" if isinstance(plant, LTIPlant) else
                  "discrete" if isinstance(plant, DiscretePlant) else "rk4")
    if method not in ("exact", "rk4", "discrete"):
        raise ValueError(f"`method` must be 'auto', 'exact', 'rk4' or 'discrete', got {method!r}.")

    ck = controller.kernel()
    pk = None if isinstance(plant, LTIPlant) else plant.kernel()
    use_jit = (backend == "numba" or (backend == "auto" and JIT_ENABLED)) and ck is not None \
        and (isinstance(plant, LTIPlant) or pk is not None)
    if backend == "numba" and not use_jit:
        raise ValueError("backend='numba' needs a controller and a plant with compiled kernels.")
    run_coords: dict = {}
    if x0 is not None and np.ndim(x0) == 2:
        run_coords["x0"] = X0
    for name, spec in (("disturbance_seed", disturbance), ("noise_seed", measurement_noise)):
        if isinstance(spec, BandLimitedNoise):
            run_coords[name] = np.asarray(spec.seeds)

    names = dict(state_names=tuple(plant.state_names), output_names=tuple(plant.output_names),
                 input_names=tuple(f"u{i + 1}" for i in range(m)))
    if not use_jit:
        if plant_params or controller_params:
            raise ValueError("per-run `plant_params` / `controller_params` need compiled "
                             "kernels (the Python path cannot re-pack a Python plant).")
        return _python_batch(plant, controller, t, X0, W, WG, V, VG, disturbance,
                             measurement_noise, dec, thr, method, substeps, measure_state,
                             R, progress_bar, names, run_coords, t0, dt_control,
                             RF if nr else None, kept)
    if measurement_noise is None:
        V = np.zeros((1, 1, 0))       # the compiled loops read no noise when it has no columns

    if parallel not in ("auto", "cores", "lanes"):
        raise ValueError(f"`parallel` must be 'auto', 'cores' or 'lanes', got {parallel!r}.")
    pb = plant.block_kernel(dt_control) if method in ("exact", "discrete") or \
        not isinstance(plant, LTIPlant) else None
    cb = controller.block_kernel()
    # a block step advances one hold its own way (the exact LTI step): it has no substeps;
    # a block right-hand side is integrated by RK4 with the run's substeps
    one_step = pb is None or pb.rhs is not None or int(substeps) == 1 or \
        (isinstance(plant, LTIPlant) and method == "exact")
    lanes_ok = pb is not None and cb is not None and one_step and nr == 0
    if parallel == "lanes" and not lanes_ok:
        raise ValueError("parallel='lanes' needs a plant and a law with block kernels "
                         "(plant.block_kernel(dt), controller.block_kernel()), no "
                         f"reference and substeps=1 (got substeps={substeps}); use "
                         "parallel='cores'.")
    CP, ccoords = _per_run_params(ck.params, ck.layout, controller_params, R, "controller")
    run_coords.update(ccoords)
    if lanes_ok and parallel != "cores":
        if isinstance(plant, LTIPlant) and plant_params:
            PP, pcoords = _lti_per_run(plant, plant_params, R, dt_control, "exact")
        else:
            PP, pcoords = _per_run_params(np.ascontiguousarray(pb.params, float), pb.layout,
                                          plant_params, R, "plant")
        run_coords.update(pcoords)
        return _lanes_batch(pb, cb, PP, CP, X0, W, WG, V, VG, measure_state, N, dec, thr, t,
                            t0, dt_control, names, run_coords, method, R, n, p, m, q,
                            int(substeps), kept)

    Z0 = np.ascontiguousarray(np.repeat(ck.z0[None, :].astype(float), R, axis=0))
    ns = ck.n_s
    XS, YS, US, SS, RED, KBAD = _recorder(R, N, dec, n, p, m, ns, kept)
    if isinstance(plant, LTIPlant):
        PP, pcoords = _lti_per_run(plant, plant_params, R, dt_control, method)
        run_coords.update(pcoords)
        exact = method == "exact"
        # the exact ZOH step is the plant's own step; RK4 integrates lti_rhs
        zk = plant.zoh_kernel(dt_control) if exact else None
        _batch_kernels.batch_plant(
            ck.step, CP, Z0,
            compiled(_kernels.NO_RHS) if exact else compiled(_kernels.lti_rhs),
            zk.step if exact else compiled(_kernels.NO_STEP), exact,
            zk.output if exact else compiled(_kernels.lti_output), PP, X0,
            W, WG, V, VG, RF, measure_state, nv, ns, m, p, float(t0), float(dt_control), N,
            1 if exact else int(substeps), XS, YS, US, SS, dec, RED, thr, KBAD)
    else:
        PP, pcoords = _per_run_params(np.ascontiguousarray(pk.params, float),
                                      getattr(pk, "layout", None), plant_params, R, "plant")
        run_coords.update(pcoords)
        use_step = method == "discrete"
        _batch_kernels.batch_plant(ck.step, CP, Z0,
                                   compiled(_kernels.NO_RHS) if use_step else pk.rhs,
                                   pk.step if use_step else compiled(_kernels.NO_STEP), use_step,
                                   pk.output, PP, X0, W, WG, V, VG, RF, measure_state, nv, ns, m,
                                   p, float(t0), float(dt_control), N,
                                   1 if use_step else int(substeps), XS, YS, US, SS, dec, RED,
                                   thr, KBAD)
    return _batch_result(t, dec, XS, YS, US, SS, RED, dt_control, N, names, run_coords,
                         {"path": "cores", "method": method, "substeps": substeps,
                          "measured": "state" if measure_state else "output"}, kept, KBAD,
                         "{n_bad} of " + f"{R} runs diverged")


def _recorder(R: int, N: int, dec: int, n: int, p: int, m: int, ns: int,
              kept: tuple[str, ...]):
    """The arrays the compiled batch loops fill: decimated trajectories (XS, YS, US, SS;
    no channels for one not in `kept`), the reducers RED and the first non-finite step of
    each run KBAD (-1: none)."""
    Nd = 0 if dec == 0 else (N + dec - 1) // dec
    XS, YS, US, SS = (np.empty((R, Nd, w if k in kept else 0))
                      for k, w in zip(_TRAJECTORIES, (n, p, m, ns)))
    return (XS, YS, US, SS, np.zeros((R, n + p + m, len(_kernels.REDUCER_COLUMNS))),
            np.full(R, -1, dtype=np.int64))


def _batch_result(t, dec, XS, YS, US, SS, RED, dt, N, names, run_coords, info, kept,
                  KBAD=None, why=""):
    """The BatchResult of a batch (trajectories only when decimated); FloatingPointError
    naming the first run that became non-finite (`why` says where it was run)."""
    if KBAD is not None:
        bad = np.flatnonzero(KBAD >= 0)
        if bad.size:
            r = int(bad[0])
            raise FloatingPointError(f"run {r} became non-finite at t = {t[KBAD[r]]:.6g} s "
                                     f"({why.format(n_bad=bad.size)}).")
    keep = dec > 0
    tr = {k: a if keep and k in kept else None
          for k, a in zip(_TRAJECTORIES, (XS, YS, US, SS))}
    return BatchResult(t=t[::dec] if keep else np.zeros(0), **tr,
                       reducers=RED, dt=float(dt), n_samples=N, run_coords=run_coords,
                       info=info, **names)


def _lanes_batch(pb, cb, PP, CP, X0, W, WG, V, VG, measure_state, N, dec, thr, t, t0, dt,
                 names, run_coords, method, R, n, p, m, q, substeps, kept):
    for G in (WG, VG):
        if np.unique(G[:, 0]).size > 1:
            raise ValueError("as lanes, every run's noise must share one sample time.")
    ns = cb.n_s
    XS, YS, US, SS, RED, KBAD = _recorder(R, N, dec, n, p, m, ns, kept)
    z0 = np.asarray(cb.z0, float).reshape(-1)
    Z0 = np.ascontiguousarray(np.repeat(z0[None, :], R, axis=0))
    use_rhs = pb.rhs is not None
    # the unused one of (step, rhs) is a placeholder of the right type, never called
    step = pb.step if not use_rhs else _lanes.NO_BLOCK_STEP.compile()
    rhs = pb.rhs if use_rhs else _lanes.NO_BLOCK_RHS.compile()
    # the rows compared for each block's shared flag: the array fields, when declared
    pshared = pb.layout.header if pb.layout is not None else 0
    cshared = cb.layout.header if getattr(cb, "layout", None) is not None else 0
    _lanes.run_lanes(step, rhs, use_rhs, pb.output, cb.control, PP, CP, pshared, cshared,
                     z0.size, ns, X0, Z0,
                     W, WG, V, VG, measure_state, p, m, q, float(t0), float(dt), N, substeps,
                     dec, XS, YS, US, SS, RED, thr, KBAD)
    return _batch_result(t, dec, XS, YS, US, SS, RED, dt, N, names, run_coords,
                         {"path": "lanes", "method": method, "substeps": substeps,
                          "lane_block": _lanes.LANE_BLOCK,
                          "measured": "state" if measure_state else "output"}, kept, KBAD,
                         "{n_bad} of " + f"{R} runs diverged (run as SIMD lanes)")


def _lti_per_run(plant: LTIPlant, plant_params, R, dt, method):
    """The packed plant parameter rows of an LTI plant (one row when nothing varies): the
    exact ZOH step's (:data:`~slidingmode.plants.LTI_ZOH_LAYOUT`) for ``method='exact'``,
    lti_rhs's for RK4; and the run coordinates of the varied matrices."""
    def row(pl: LTIPlant) -> np.ndarray:
        if method == "exact":
            return pl.zoh_params(dt)
        return _kernels.lti_params(pl.A, pl.B, pl.C, pl.D, pl.E)

    if not plant_params:
        return np.ascontiguousarray(row(plant)[None]), {}
    unknown = set(plant_params) - {"A", "B", "E"}
    if unknown:
        raise ValueError(f"an LTIPlant varies only 'A', 'B', 'E' per run; got {sorted(unknown)}.")
    rows = []
    for r in range(R):
        A = np.asarray(plant_params.get("A", [plant.A] * R)[r], float).reshape(plant.A.shape)
        B = np.asarray(plant_params.get("B", [plant.B] * R)[r], float).reshape(plant.B.shape)
        E = np.asarray(plant_params.get("E", [plant.E] * R)[r], float).reshape(plant.E.shape)
        rows.append(row(LTIPlant(A, B, plant.C, plant.D, E=E)))
    coords = {k: np.asarray(plant_params[k], float).reshape(R, -1) for k in plant_params}
    return np.ascontiguousarray(np.stack(rows)), coords


def _python_batch(plant, controller, t, X0, W, WG, V, VG, disturbance, noise, dec, thr, method,
                  substeps, measure_state, R, progress_bar, names, run_coords, t0, dt, RF=None,
                  kept=_TRAJECTORIES):
    """A loop of simulate() calls reduced in numpy: the reference the compiled path is
    tested against, and the path for plants or laws without kernels."""
    N = t.size
    n, p, m = plant.n_states, plant.n_outputs, plant.n_inputs
    red = np.zeros((R, n + p + m, len(_kernels.REDUCER_COLUMNS)))
    keep = dec > 0
    XS, YS, US, SS = [], [], [], []
    t_final = float(t[-1]) + 0.5 * dt
    for r in progress(range(R), total=R, desc="batch", enabled=progress_bar):
        dist = disturbance.signal(r, t_final) if isinstance(disturbance, BandLimitedNoise) \
            else W[r % W.shape[0]]
        vn = noise.signal(r, t_final) if isinstance(noise, BandLimitedNoise) else V[r % V.shape[0]]
        res = simulate(plant, controller, t_final, dt, x0=X0[r], method=method,
                       substeps=substeps, disturbance=dist, measurement_noise=vn,
                       measure="state" if measure_state else "output", backend="python", t0=t0,
                       reference=None if RF is None else RF[r % RF.shape[0]])
        sig = np.hstack([res.x, res.y, res.u])[:N]
        a = np.abs(sig)
        red[r, :, 0] = a.max(axis=0)
        red[r, :, 1] = (sig ** 2).sum(axis=0)
        red[r, :, 2] = (a > thr).sum(axis=0) * dt
        red[r, :, 3] = sig[-1]
        if keep:
            for lst, k, a in zip((XS, YS, US, SS), _TRAJECTORIES, (res.x, res.y, res.u, res.s)):
                if k in kept:
                    lst.append(a[::dec])
    stacked = [np.stack(a) if keep and k in kept else None
               for k, a in zip(_TRAJECTORIES, (XS, YS, US, SS))]
    return _batch_result(t, dec, *stacked, red, dt, N, names, run_coords,
                         {"path": "python", "method": method, "substeps": substeps,
                          "measured": "state" if measure_state else "output"}, kept)
