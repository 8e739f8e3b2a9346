"""Sampled-data simulation: a controller at its own rate, zero-order hold, exact or RK4
plant integration, disturbances and measurement noise."""
from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import replace
from typing import Any, Literal

import numpy as np

from slidingmode.jit import JIT_ENABLED, compiled
from slidingmode.control import Controller
from slidingmode.plants import CallablePlant, DiscretePlant, LTIPlant, Plant
from slidingmode.sim import _kernels
from slidingmode.sim._result import SimResult
from slidingmode.sim._signals import as_sampled

__all__ = ["simulate", "monte_carlo", "progress", "measure_mode", "control_instants",
           "plant_sizes", "reference_width",
           "with_reference"]


def reference_width(controller: Controller, reference: Any) -> int:
    """The number of reference entries the controller reads (its ``n_reference``), checked
    against `reference`: both given or both absent."""
    nr = int(getattr(controller, "n_reference", 0) or 0)
    if reference is None and nr > 0:
        raise ValueError(f"the controller reads a reference of {nr} entries appended to its "
                         f"measurement (n_reference = {nr}): pass `reference`.")
    if reference is not None and nr == 0:
        raise ValueError("`reference` was given but the controller reads none "
                         "(n_reference = 0): wrap the law in "
                         "slidingmode.control.Tracking, or build it to read a reference.")
    if nr > 0 and controller.n_measurements is None:
        raise ValueError("a controller reading a reference must declare `n_measurements` "
                         "(its reference is appended after that many entries).")
    return nr


def with_reference(res: SimResult, r: np.ndarray) -> SimResult:
    """`res` with the held reference samples ``r`` (N, nr) recorded as ``res.r``."""
    return replace(res, r=r)


def progress(iterable: Iterable, *, total: int | None = None, desc: str = "",
             enabled: bool = True) -> Iterable:
    """A tqdm progress bar on stderr (silent when `enabled` is False)."""
    if not enabled:
        return iterable
    from tqdm.auto import tqdm
    return tqdm(iterable, total=total, desc=desc, leave=False, dynamic_ncols=True)


def control_instants(t_final: float, dt_control: float, t0: float = 0.0) -> np.ndarray:
    """The controller's sample instants t_k = t0 + k dt_control up to t_final (inclusive,
    to 1e-9 of a step)."""
    N = int(np.floor((t_final - t0) / dt_control + 1e-9)) + 1
    return t0 + np.arange(N) * dt_control


def plant_sizes(plant: Plant, controller: Controller) -> tuple[int, int, int, int]:
    """(n, m, p, q) of the plant, checking that the controller drives its m inputs."""
    n, m, p, q = plant.n_states, plant.n_inputs, plant.n_outputs, plant.n_disturbances
    if controller.n_inputs != m:
        raise ValueError(f"the controller produces {controller.n_inputs} inputs but the "
                         f"plant takes {m}.")
    return n, m, p, q


def measure_mode(plant: Plant, controller: Controller, measure: str) -> bool:
    """True when the controller is fed the state, False when the plant output
    (`measure` 'state', 'output', or 'auto': decided from the controller's expected length)."""
    nm = controller.n_measurements
    if measure == "state":
        return True
    if measure == "output":
        return False
    if measure != "auto":
        raise ValueError(f"`measure` must be 'auto', 'state' or 'output', got {measure!r}.")
    if nm is not None and nm == plant.n_outputs == plant.n_states:
        # ambiguous unless the output is the state itself
        if isinstance(plant, LTIPlant) and np.array_equal(plant.C, np.eye(plant.n_states)) \
                and not np.any(plant.D):
            return False
        if isinstance(plant, CallablePlant) and plant.output_is_state:
            return False
        raise ValueError(f"the controller expects {nm} measurements and the plant has {nm} "
                         "states and outputs, but its output is not the state: pass "
                         "measure='state' or measure='output'.")
    if nm is None or nm == plant.n_outputs:
        return False
    if nm == plant.n_states:
        return True
    raise ValueError(f"the controller expects {nm} measurements but the plant has "
                     f"{plant.n_outputs} outputs and {plant.n_states} states.")


def simulate(plant: Plant, controller: Controller, t_final: float, dt_control: float, *,
             x0: Any = None, method: Literal["auto", "exact", "rk4", "discrete"] = "auto",
             substeps: int = 1, disturbance: Any = None, measurement_noise: Any = None,
             measure: Literal["auto", "state", "output"] = "auto",
             backend: Literal["auto", "numba", "python"] = "auto", t0: float = 0.0,
             reference: Any = None) -> SimResult:
    r"""Simulate a sampled-data closed loop.

    At each instant t_k = t0 + k dt_control the controller receives the measurement
    (plant output, or state, plus measurement noise) and returns u_k, held constant
    (zero-order hold) until t_{k+1}; the disturbance w_k is held likewise. With a
    `reference`, r_k (sampled at t_k and held like the measurement) is appended to it:
    the controller receives [y_k + v_k ; r_k].

    Parameters
    ----------
    plant : :class:`~slidingmode.plants.Plant`
    controller : :class:`~slidingmode.control.Controller`
    t_final : float
        End time [s]; the result has floor((t_final - t0)/dt_control) + 1 samples.
    dt_control : float
        Controller sample time [s].
    x0 : initial state (default ``plant.x0``).
    method : {'auto', 'exact', 'rk4', 'discrete'}
        'exact': exact discretisation of an LTI plant over each hold (one matrix
        exponential of [[A, B, E], [0, 0, 0]] dt, computed once). 'rk4': classical
        Runge-Kutta with `substeps` steps per hold. 'discrete': the plant's own step
        (a :class:`~slidingmode.plants.DiscretePlant`). 'auto': exact for LTI plants,
        discrete for discrete plants, rk4 otherwise.
    disturbance : Signal, callable ``w(t)``, or (N, q) array, optional
        Enters through the plant's disturbance input (E for LTI plants).
    measurement_noise : Signal, callable or (N, p) array, optional
        Added to the measurement the controller sees.
    measure : {'auto', 'state', 'output'}
        What the controller sees; 'auto' decides from the controller's expected length.
    backend : {'auto', 'numba', 'python'}
        'auto' uses the compiled kernel when both plant and controller provide one.
    reference : Signal, callable ``r(t)``, or (N, nr) array, optional
        The reference r(t) a tracking law reads (a state or an output command, see
        :class:`~slidingmode.control.Tracking`); the controller declares its length as
        ``n_reference`` (a law without one has ``n_reference = 0`` and takes none).

    Returns
    -------
    SimResult
        With ``r`` (N, nr) the reference samples the controller saw ((N, 0) without one).

    Notes
    -----
    The recorded output y_k = C x_k + D u_{k-1} is taken when the controller samples, with
    the input then still held from the previous step (u_{-1} = 0); it is the measurement
    the controller saw, less noise.

    Raises
    ------
    ValueError
        Inconsistent sizes (controller inputs or measurements against the plant, x0,
        disturbance or noise samples), non-finite input, or a controller designed for
        another sample time.
    FloatingPointError
        If the loop becomes non-finite.
    """
    if not (np.isfinite(t_final) and np.isfinite(dt_control)):
        raise ValueError("`t_final` and `dt_control` must be finite.")
    if dt_control <= 0:
        raise ValueError(f"`dt_control` must be > 0, got {dt_control}.")
    if t_final <= t0:
        raise ValueError(f"`t_final` ({t_final}) must exceed `t0` ({t0}).")
    if int(substeps) != substeps or substeps < 1:
        raise ValueError(f"`substeps` must be a positive integer, got {substeps}.")
    substeps = int(substeps)
    t = control_instants(t_final, dt_control, t0)
    N = t.size
    n, m, p, q = plant_sizes(plant, controller)
    x_init = np.array(plant.x0 if x0 is None else x0, dtype=float).reshape(-1)
    if x_init.size != n or not np.all(np.isfinite(x_init)):
        raise ValueError(f"`x0` must be {n} finite numbers, got {x_init}.")
    measure_state = measure_mode(plant, controller, measure)
    n_meas = n if measure_state else p
    need = controller.n_measurements if controller.n_measurements is not None \
        else getattr(controller, "min_measurements", 0)
    if (controller.n_measurements is not None and n_meas != need) or n_meas < need:
        raise ValueError(f"the controller reads {need} measurements but gets {n_meas} "
                         f"(the plant's {'state' if measure_state else 'output'}).")
    cdt = getattr(controller, "dt", None)
    if cdt is not None and abs(cdt - dt_control) > 1e-9 * dt_control:
        raise ValueError(f"the controller was designed for a sample time of {cdt} s but "
                         f"dt_control = {dt_control} s.")
    W = as_sampled(disturbance, t, q, "disturbance")
    V = as_sampled(measurement_noise, t, n if measure_state else p, "measurement_noise")
    nr = reference_width(controller, reference)
    Rr = as_sampled(reference, t, nr, "reference")
    if method == "auto":
        method = ("exact" if isinstance(plant, LTIPlant) else
                  "discrete" if isinstance(plant, DiscretePlant) else "rk4")
    if method not in ("exact", "rk4", "discrete"):
        raise ValueError(f"`method` must be 'auto', 'exact', 'rk4' or 'discrete', got {method!r}.")
    if method == "exact" and not isinstance(plant, LTIPlant):
        raise ValueError("method='exact' needs an LTIPlant; use method='rk4'.")
    if (method == "discrete") != isinstance(plant, DiscretePlant):
        raise ValueError("a DiscretePlant advances with its own step (method='discrete'), "
                         "and only a DiscretePlant can.")

    ck = controller.kernel()
    if isinstance(plant, LTIPlant) and method == "exact":
        k = plant.zoh_kernel(dt_control)
        pk = None if k is None else (k.step, k.output, k.params)
    elif isinstance(plant, LTIPlant):
        pk = (compiled(_kernels.lti_rhs), compiled(_kernels.lti_output),
              _kernels.lti_params(plant.A, plant.B, plant.C, plant.D, plant.E))
    else:
        k = plant.kernel()
        pk = None if k is None else (k.step if isinstance(plant, DiscretePlant) else k.rhs,
                                     k.output, np.ascontiguousarray(k.params, float))
    use_jit = (backend == "numba" or (backend == "auto" and JIT_ENABLED)) and ck is not None \
        and pk is not None
    if backend == "numba" and not use_jit:
        raise ValueError("backend='numba' needs a controller and a plant with compiled kernels.")
    if backend not in ("auto", "numba", "python"):
        raise ValueError(f"`backend` must be 'auto', 'numba' or 'python', got {backend!r}.")

    controller.reset()
    if use_jit:
        z = ck.z0.astype(float).copy()
        ns = ck.n_s
        X = np.empty((N, n)); Y = np.empty((N, p)); U = np.empty((N, m)); S = np.empty((N, ns))
        red = np.zeros((0, len(_kernels.REDUCER_COLUMNS)))     # full record, no reducers
        thr = np.full(n + p + m, np.inf)
        nv = V.shape[1]
        # no measurement noise: the loop reads none (a zero array would cost page faults)
        Vk = V if measurement_noise is not None else np.zeros((1, 0))
        array_mode = np.zeros(_kernels.NOISE_HEADER)
        fn, out, pp = pk
        use_step = method in ("exact", "discrete")
        rhs = compiled(_kernels.NO_RHS) if use_step else fn
        pstep = fn if use_step else compiled(_kernels.NO_STEP)
        k_bad = _kernels.run_plant(ck.step, ck.params, z, rhs, pstep, use_step, out, pp,
                                   x_init, W, array_mode, Vk, array_mode, Rr, measure_state,
                                   nv, ns, m, p, float(t0), float(dt_control), N,
                                   1 if use_step else substeps, X, Y, U, S, 1, red, thr)
        backend_used = "numba"
        if k_bad >= 0:
            raise FloatingPointError(f"the simulation became non-finite at t = {t[k_bad]:.6g} s "
                                     "(an unstable loop, or a controller returning NaN).")
    else:
        X, Y, U, S = _python_loop(plant, controller, t, x_init, W, V, Rr, measure_state,
                                  method, substeps, dt_control)
        backend_used = "python"
    res = SimResult(t=t, x=X, y=Y, u=U, s=S, w=W, state_names=tuple(plant.state_names),
                    output_names=tuple(plant.output_names),
                    info={"method": method, "substeps": substeps, "backend": backend_used,
                          "dt_control": dt_control,
                          "measured": "state" if measure_state else "output"})
    return with_reference(res, Rr)


def _python_loop(plant, controller, t, x, W, V, Rr, measure_state, method, substeps, dt):
    N = t.size
    n, m, p = plant.n_states, plant.n_inputs, plant.n_outputs
    X = np.empty((N, n)); Y = np.empty((N, p)); U = np.empty((N, m))
    S = np.empty((N, controller.n_s))
    u = np.zeros(m)
    x = x.copy()
    if method == "exact":
        Phi, Gu, Gw = plant.discretize(dt)
    h = dt / substeps
    for k in range(N):
        tk = t[k]
        X[k] = x
        y = plant.output(tk, x, u)
        Y[k] = y
        ym = (x if measure_state else y) + V[k]
        if Rr.shape[1]:
            ym = np.concatenate([ym, Rr[k]])
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f"the simulation became non-finite at t = {tk:.6g} s "
                                     "(an unstable loop, or a plant returning NaN).")
        u = np.asarray(controller(tk, ym), dtype=float).reshape(m)
        if not np.all(np.isfinite(u)):
            raise FloatingPointError(f"the controller returned a non-finite input at t = {tk:.6g} s.")
        U[k] = u
        S[k] = controller.s
        w = W[k]
        if method == "exact":
            x = Phi @ x + Gu @ u + Gw @ w
        elif method == "discrete":
            x = plant.step(tk, dt, x, u, w)
        else:
            ts = tk
            for _ in range(substeps):
                k1 = plant.rhs(ts, x, u, w)
                k2 = plant.rhs(ts + h / 2, x + h / 2 * k1, u, w)
                k3 = plant.rhs(ts + h / 2, x + h / 2 * k2, u, w)
                k4 = plant.rhs(ts + h, x + h * k3, u, w)
                x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                ts += h
    return X, Y, U, S


def monte_carlo(run: Callable[[int], Any], seeds: Sequence[int] | int, *,
                progress_bar: bool = True, desc: str = "Monte Carlo") -> list:
    """Run ``run(seed)`` for each seed (or ``range(seeds)``) with a progress bar.

    `run` typically builds the noise realisation for its seed and calls
    :func:`simulate`; the compiled kernel makes each run cost milliseconds.
    """
    seeds = list(range(seeds)) if isinstance(seeds, int) else list(seeds)
    return [run(s) for s in progress(seeds, total=len(seeds), desc=desc, enabled=progress_bar)]
