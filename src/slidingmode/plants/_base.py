"""The plant interface: LTI plants and nonlinear plants share one set of methods."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import scipy.linalg

from slidingmode.jit import (BLOCK_OUTPUT_SIG, BLOCK_STEP_SIG, JIT_ENABLED, LANE_BLOCK, OUTPUT_SIG,
                            STEP_SIG, Layout, carray, cfunc, compiled, njit)
from slidingmode.validation import as_matrix, as_system, as_vector

__all__ = ["Plant", "LTIPlant", "CallablePlant", "BlockPlantKernel", "LTI_ZOH_LAYOUT", "NonlinearPlant", "DiscretePlant",
           "affine_map",
           "PlantKernel", "DiscretePlantKernel"]


@dataclass(frozen=True)
class PlantKernel:
    """A compiled plant: ``rhs`` and ``output`` are numba cfuncs with the signatures
    of :data:`slidingmode.jit.RHS_SIG` / ``OUTPUT_SIG``; ``params`` is their data."""

    rhs: Any
    output: Any
    params: np.ndarray
    #: the :class:`~slidingmode.jit.Layout` of `params`, if declared: lets
    #: :func:`~slidingmode.sim.simulate_batch` override parameters by name per run
    layout: Any = None

    def __post_init__(self):
        object.__setattr__(self, "rhs", compiled(self.rhs))
        object.__setattr__(self, "output", compiled(self.output))


@dataclass(frozen=True)
class DiscretePlantKernel:
    """A compiled discrete plant: ``step`` is a numba cfunc with the signature
    :data:`slidingmode.jit.STEP_SIG` (it advances the state over one hold), ``output`` one
    with ``OUTPUT_SIG``; ``params`` is their data."""

    step: Any
    output: Any
    params: np.ndarray
    #: the :class:`~slidingmode.jit.Layout` of `params`, if declared
    layout: Any = None

    def __post_init__(self):
        object.__setattr__(self, "step", compiled(self.step))
        object.__setattr__(self, "output", compiled(self.output))


@dataclass(frozen=True)
class BlockPlantKernel:
    """A plant over a block of lanes (runs as SIMD lanes in
    :func:`~slidingmode.sim.simulate_batch`): cfuncs on (channels, lanes) arrays, either
    ``step`` (signature :data:`~slidingmode.jit.BLOCK_STEP_SIG`: the plant advances one hold
    itself, e.g. the exact LTI step) or ``rhs`` (``BLOCK_RHS_SIG``: the simulator integrates
    it by RK4 with the run's substeps), and ``output`` (``BLOCK_OUTPUT_SIG``), always called
    with :data:`~slidingmode.jit.LANE_BLOCK` lanes. The parameter pointer is a
    (k + 1, lanes) block: column l is lane l's packed vector (``params`` packed by
    ``layout``, varied per run by name), then the block's shared flag (1.0 when every lane
    has the same array fields)."""

    step: Any
    output: Any
    params: np.ndarray
    layout: Any = None
    rhs: Any = None

    def __post_init__(self):
        if (self.step is None) == (self.rhs is None):
            raise ValueError("a BlockPlantKernel has either a `step` or an `rhs`.")
        for name in ("step", "output", "rhs"):
            object.__setattr__(self, name, compiled(getattr(self, name)))


#: parameters of the exact zero-order-hold block kernel of an LTI plant
LTI_ZOH_LAYOUT = Layout(scalars=("n", "m", "q", "p"), arrays=("Phi", "Gu", "Gw", "C", "D"))
_ZN, _ZM, _ZQ, _ZP = (LTI_ZOH_LAYOUT.slot(k) for k in ("n", "m", "q", "p"))
_ZPHI, _ZGU, _ZGW, _ZC, _ZD = (LTI_ZOH_LAYOUT.slot(k) for k in ("Phi", "Gu", "Gw", "C", "D"))


@njit(inline="always")
def affine_map(P: np.ndarray, rows: int, o1: int, n1: int, v1: np.ndarray, o2: int, n2: int,
               v2: np.ndarray, o3: int, n3: int, v3: np.ndarray, out: np.ndarray) -> None:
    """out[i] = M1[i] v1 + M2[i] v2 + M3[i] v3 for i < rows, the matrices packed row-major in
    the parameter vector P at offsets o1, o2, o3 with n1, n2, n3 columns, summed in that
    order: the one formula of the LTI kernels (x' = A x + B u + E w, the exact ZOH step
    x+ = Phi x + Gu u + Gw w, and y = C x + D u with n3 = 0)."""
    for i in range(rows):
        acc = 0.0
        for c in range(n1):
            acc += P[o1 + i * n1 + c] * v1[c]
        for c in range(n2):
            acc += P[o2 + i * n2 + c] * v2[c]
        for c in range(n3):
            acc += P[o3 + i * n3 + c] * v3[c]
        out[i] = acc


@cfunc(STEP_SIG)
def lti_zoh_step_cfunc(t, dt, x_ptr, u_ptr, w_ptr, p_ptr, xn_ptr):
    """x_{k+1} = Phi x_k + Gu u_k + Gw w_k, the exact zero-order-hold step of an LTI plant
    (parameters :data:`LTI_ZOH_LAYOUT`)."""
    h = carray(p_ptr, (1,))
    P = carray(p_ptr, (int(h[0]),))
    n = int(P[_ZN]); m = int(P[_ZM]); q = int(P[_ZQ])
    affine_map(P, n, int(P[_ZPHI]), n, carray(x_ptr, (n,)), int(P[_ZGU]), m,
               carray(u_ptr, (max(m, 1),)), int(P[_ZGW]), q, carray(w_ptr, (max(q, 1),)),
               carray(xn_ptr, (n,)))


@cfunc(OUTPUT_SIG)
def lti_zoh_output_cfunc(t, x_ptr, u_ptr, p_ptr, y_ptr):
    """y = C x + D u of an LTI plant (parameters :data:`LTI_ZOH_LAYOUT`)."""
    h = carray(p_ptr, (1,))
    P = carray(p_ptr, (int(h[0]),))
    n = int(P[_ZN]); m = int(P[_ZM]); pp = int(P[_ZP])
    u = carray(u_ptr, (max(m, 1),))
    affine_map(P, pp, int(P[_ZC]), n, carray(x_ptr, (n,)), int(P[_ZD]), m, u, 0, 0, u,
               carray(y_ptr, (pp,)))


@njit(inline="always")
def affine_map_lanes(P, rows, o1, n1, V1, o2, n2, V2, o3, n3, V3, OUT):
    """:func:`affine_map` for every lane of a block: OUT[i, l] = M1[i] V1[:, l] +
    M2[i] V2[:, l] + M3[i] V3[:, l], lane l's matrices in column l of P, summed in the same
    order (lanes innermost, so the loops vectorise)."""
    L = OUT.shape[1]
    for i in range(rows):
        for l in range(L):
            OUT[i, l] = 0.0
        for o, nc, V in ((o1, n1, V1), (o2, n2, V2), (o3, n3, V3)):
            for c in range(nc):
                g = P[o + i * nc + c]
                for l in range(L):
                    OUT[i, l] += g[l] * V[c, l]


@njit
def lti_zoh_block_step(t, dt, X, U, W, P, XN):
    """x_{k+1} = Phi x_k + Gu u_k + Gw w_k for every lane (the exact ZOH step); P holds the
    packed parameters of each lane in its columns (k, L)."""
    n = int(P[_ZN, 0]); m = int(P[_ZM, 0]); q = int(P[_ZQ, 0])
    affine_map_lanes(P, n, int(P[_ZPHI, 0]), n, X, int(P[_ZGU, 0]), m, U, int(P[_ZGW, 0]), q,
                     W, XN)


@njit
def lti_block_output(t, X, U, P, Y):
    """y = C x + D u for every lane (P as in :func:`lti_zoh_block_step`)."""
    n = int(P[_ZN, 0]); m = int(P[_ZM, 0]); pp = int(P[_ZP, 0])
    affine_map_lanes(P, pp, int(P[_ZC, 0]), n, X, int(P[_ZD, 0]), m, U, 0, 0, U, Y)


@cfunc(BLOCK_STEP_SIG)
def lti_zoh_block_cfunc(t, dt, x_ptr, u_ptr, w_ptr, p_ptr, xn_ptr, L):
    """The compiled form of :func:`lti_zoh_block_step`."""
    h = carray(p_ptr, (1, LANE_BLOCK))
    P = carray(p_ptr, (int(h[0, 0]), LANE_BLOCK))
    n = int(P[_ZN, 0]); m = int(P[_ZM, 0]); q = int(P[_ZQ, 0])
    lti_zoh_block_step(t, dt, carray(x_ptr, (n, LANE_BLOCK)),
                       carray(u_ptr, (max(m, 1), LANE_BLOCK)),
                       carray(w_ptr, (max(q, 1), LANE_BLOCK)), P,
                       carray(xn_ptr, (n, LANE_BLOCK)))


@cfunc(BLOCK_OUTPUT_SIG)
def lti_block_output_cfunc(t, x_ptr, u_ptr, p_ptr, y_ptr, L):
    """The compiled form of :func:`lti_block_output`."""
    h = carray(p_ptr, (1, LANE_BLOCK))
    P = carray(p_ptr, (int(h[0, 0]), LANE_BLOCK))
    n = int(P[_ZN, 0]); m = int(P[_ZM, 0]); pp = int(P[_ZP, 0])
    lti_block_output(t, carray(x_ptr, (n, LANE_BLOCK)), carray(u_ptr, (max(m, 1), LANE_BLOCK)),
                     P, carray(y_ptr, (pp, LANE_BLOCK)))


class Plant:
    """Interface every plant provides.

    Attributes
    ----------
    n_states, n_inputs, n_outputs, n_disturbances : int
    x0 : (n_states,) default initial state

    Methods
    -------
    rhs(t, x, u, w) -> dx/dt
    output(t, x, u) -> y
    kernel() -> PlantKernel or None (compiled fast path)
    """

    n_states: int
    n_inputs: int
    n_outputs: int
    n_disturbances: int
    x0: np.ndarray
    #: names of the states / outputs, for tables, CSV headers and plots
    state_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def output(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def kernel(self) -> PlantKernel | None:
        return None

    def block_kernel(self, dt: float) -> BlockPlantKernel | None:
        """The plant over a block of lanes for holds of `dt`, if it has one."""
        return None

    def to_iosys(self, **kwargs: Any) -> Any:
        """This plant as a python-control ``NonlinearIOSystem`` (continuous time; discrete
        time with ``dt=``, which a :class:`DiscretePlant` requires and an :class:`LTIPlant`
        accepts for its exact ZOH); see :func:`slidingmode.plants.plant_to_iosys`."""
        from slidingmode.plants._iosys import plant_to_iosys
        return plant_to_iosys(self, **kwargs)


class LTIPlant(Plant):
    r"""Linear time-invariant plant

    .. math:: \dot x = A x + B u + E w, \qquad y = C x + D u.

    Parameters
    ----------
    A, B, C, D : array_like, or a python-control ``StateSpace`` as `A`
    E : (n, q) array_like, optional
        Disturbance input matrix (default: B, a matched disturbance).
    x0 : (n,) array_like, optional
    """

    def __init__(self, A: Any, B: Any = None, C: Any = None, D: Any = None, *,
                 E: Any = None, x0: Any = None, state_names=(), output_names=()):
        A, B, C, D = as_system(A, B, C, D)
        n, m = B.shape
        if C is None:
            C = np.eye(n)
        p = C.shape[0]
        D = np.zeros((p, m)) if D is None else as_matrix("D", D, (p, m))
        E = B.copy() if E is None else as_matrix("E", E, (n, None), allow_vector="col")
        self.A, self.B, self.C, self.D, self.E = A, B, C, D, E
        self.n_states, self.n_inputs, self.n_outputs = n, m, p
        self.n_disturbances = E.shape[1]
        self.x0 = np.zeros(n) if x0 is None else _vec("x0", x0, n)
        self.state_names = tuple(state_names) or tuple(f"x{i + 1}" for i in range(n))
        self.output_names = tuple(output_names) or tuple(f"y{i + 1}" for i in range(p))
        self._disc: dict[float, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def rhs(self, t, x, u, w):
        return self.A @ x + self.B @ u + self.E @ w

    def output(self, t, x, u):
        return self.C @ x + self.D @ u

    def discretize(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact zero-order-hold discretisation (Phi, Gamma_u, Gamma_w) over `dt`.

        One matrix exponential of the augmented matrix [[A, B, E], [0, 0, 0]] dt,
        computed once per `dt` and cached.
        """
        if dt not in self._disc:
            n, m, q = self.n_states, self.n_inputs, self.n_disturbances
            Maug = np.zeros((n + m + q, n + m + q))
            Maug[:n, :n] = self.A
            Maug[:n, n:n + m] = self.B
            Maug[:n, n + m:] = self.E
            F = scipy.linalg.expm(Maug * dt)
            self._disc[dt] = (F[:n, :n].copy(), F[:n, n:n + m].copy(), F[:n, n + m:].copy())
        return self._disc[dt]

    def zoh_params(self, dt: float) -> np.ndarray:
        """The packed parameters (:data:`LTI_ZOH_LAYOUT`) of the exact ZOH step over `dt`."""
        Phi, Gu, Gw = self.discretize(dt)
        return LTI_ZOH_LAYOUT.pack(n=self.n_states, m=self.n_inputs, q=self.n_disturbances,
                                   p=self.n_outputs, Phi=Phi, Gu=Gu, Gw=Gw, C=self.C, D=self.D)

    def zoh_kernel(self, dt: float) -> DiscretePlantKernel | None:
        """The exact ZOH step over holds of `dt` as a compiled discrete plant (what
        :func:`~slidingmode.sim.simulate` runs for ``method='exact'``)."""
        if not JIT_ENABLED:
            return None
        return DiscretePlantKernel(lti_zoh_step_cfunc, lti_zoh_output_cfunc,
                                   self.zoh_params(dt), LTI_ZOH_LAYOUT)

    def block_kernel(self, dt: float) -> BlockPlantKernel | None:
        """The exact ZOH step over a block of lanes (see :class:`BlockPlantKernel`)."""
        if not JIT_ENABLED:
            return None
        return BlockPlantKernel(lti_zoh_block_cfunc, lti_block_output_cfunc,
                                self.zoh_params(dt), LTI_ZOH_LAYOUT)

    def with_x0(self, x0: Any) -> "LTIPlant":
        """A copy with another initial state."""
        return LTIPlant(self.A, self.B, self.C, self.D, E=self.E, x0=x0,
                        state_names=self.state_names, output_names=self.output_names)

    def to_statespace(self):
        """The python-control ``StateSpace`` (u and w as inputs)."""
        import control
        return control.ss(self.A, np.hstack([self.B, self.E]), self.C,
                          np.hstack([self.D, np.zeros((self.n_outputs, self.n_disturbances))]))


class CallablePlant(Plant):
    """Shared part of the plants given by Python callables: sizes, x0, names, the output
    map ``h(t, x, u, params)`` (default y = x) and an optional compiled kernel."""

    def __init__(self, n_states: int, n_inputs: int, *, h: Callable | None = None,
                 n_outputs: int | None = None, n_disturbances: int = 0, x0: Any = None,
                 params: Any = None, kernel: Any = None, state_names=(), output_names=()):
        self._h, self.params = h, params
        self.n_states, self.n_inputs = int(n_states), int(n_inputs)
        self.n_disturbances = int(n_disturbances)
        self.n_outputs = int(n_outputs if n_outputs is not None else
                             (n_states if h is None else len(h(0.0, np.zeros(n_states),
                                                             np.zeros(n_inputs), params))))
        self.x0 = np.zeros(self.n_states) if x0 is None else _vec("x0", x0, self.n_states)
        self._kernel = kernel
        self.state_names = tuple(state_names) or tuple(f"x{i + 1}" for i in range(self.n_states))
        self.output_names = tuple(output_names) or tuple(f"y{i + 1}" for i in range(self.n_outputs))

    @property
    def output_is_state(self) -> bool:
        """True when the plant has no output map (y = x)."""
        return self._h is None

    def output(self, t, x, u):
        if self._h is None:
            return np.array(x, dtype=float)
        return np.asarray(self._h(t, x, u, self.params), dtype=float)

    def kernel(self):
        return self._kernel


class NonlinearPlant(CallablePlant):
    """Nonlinear plant given by Python callables (advanced by RK4 in the simulator).

    Parameters
    ----------
    f : callable ``f(t, x, u, w, params) -> dx``
    h : callable ``h(t, x, u, params) -> y``, optional (default: y = x)
    n_states, n_inputs, n_disturbances : int
    x0 : initial state; params : anything passed to f and h.
    kernel : PlantKernel, optional, a compiled version of f and h for the fast path.
    """

    def __init__(self, f: Callable, n_states: int, n_inputs: int, *, h: Callable | None = None,
                 n_outputs: int | None = None, n_disturbances: int = 0, x0: Any = None,
                 params: Any = None, kernel: PlantKernel | None = None,
                 state_names=(), output_names=()):
        self._f = f
        super().__init__(n_states, n_inputs, h=h, n_outputs=n_outputs,
                         n_disturbances=n_disturbances, x0=x0, params=params, kernel=kernel,
                         state_names=state_names, output_names=output_names)

    def rhs(self, t, x, u, w):
        return np.asarray(self._f(t, x, u, w, self.params), dtype=float)


class DiscretePlant(CallablePlant):
    """A plant that advances itself over each hold: x_{k+1} = step(t_k, dt, x_k, u_k, w_k).

    For devices that need their own integrator (an event-located contact, an implicit
    finite-volume step): the plant provides the step, the simulator's loop drives it.

    Parameters
    ----------
    step : callable ``step(t, dt, x, u, w, params) -> x_next``
    n_states, n_inputs : int
    h : callable ``h(t, x, u, params) -> y``, optional (default: y = x)
    n_outputs, n_disturbances : int, optional
    x0 : initial state; params : anything passed to step and h.
    kernel : DiscretePlantKernel, optional, the compiled step and output.
    """

    def __init__(self, step: Callable, n_states: int, n_inputs: int, *,
                 h: Callable | None = None, n_outputs: int | None = None,
                 n_disturbances: int = 0, x0: Any = None, params: Any = None,
                 kernel: DiscretePlantKernel | None = None, state_names=(), output_names=()):
        self._step = step
        super().__init__(n_states, n_inputs, h=h, n_outputs=n_outputs,
                         n_disturbances=n_disturbances, x0=x0, params=params, kernel=kernel,
                         state_names=state_names, output_names=output_names)

    def step(self, t: float, dt: float, x: np.ndarray, u: np.ndarray,
             w: np.ndarray) -> np.ndarray:
        """The state after one hold of length `dt` from (t, x) with u and w held."""
        return np.asarray(self._step(t, dt, x, u, w, self.params), dtype=float)

    def rhs(self, t, x, u, w):
        raise NotImplementedError("a DiscretePlant has no right-hand side; it advances "
                                  "with step(t, dt, x, u, w).")


def _vec(name: str, v: Any, n: int) -> np.ndarray:
    return as_vector(name, v, n, expected="the plant has {n} states")
