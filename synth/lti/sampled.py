"""The sampled-data kernel: a continuous plant behind a zero-order hold, a computation delay and a
discrete controller.  Every digital-loop time-domain figure of synth is computed here.

The loop
--------
A continuous plant ``ẋ = A x + B_w w + B_u u``, ``y = C_y x + D_yw w + D_yu u`` (measurements),
``z = C_z x + D_zw w + D_zu u`` (other outputs), with named disturbance inputs ``w`` and one or more
held inputs ``u``.  The discrete controller ``x_c[k+1] = A_c x_c[k] + B_c y[k]``,
``c[k] = C_c x_c[k] + D_c y[k]`` (``u = K y``, positive feedback, as ``StateSpace.lft``) runs at the
sampling instants ``t_k = k Ts``.

**One step** ``k`` (the single convention of this module):

1. the converter reads ``y_k = C_y x(t_k) + D_yw w(t_k) + D_yu u_{k-1}``: the measurement is taken
   *just before the hold switches*, so its feedthrough sees the input held on ``[t_{k-1}, t_k)``;
2. the controller computes ``c_k`` from ``y_k`` (optionally quantized);
3. with ``d`` samples of computation delay the command ``c_k`` is applied on
   ``[t_{k+d}, t_{k+d+1})``: the held input is ``u_k = c_{k-d}`` (``u_k = c_k`` for ``d = 0``);
4. the plant moves exactly under the held ``u_k`` (ZOH) and the disturbance.

The discrete plant the controller sees (:func:`discrete_plant`) has the states
``[x, c_{k-1}, ..., c_{k-d-1}]`` and is strictly proper from the command; its closed loop with the
controller has the transition matrix :func:`loop_matrix`; the loop is stable iff its spectral radius
is below 1 (for non-pathological sampling this is the stability of the sampled-data system).

Between the samples the outputs are reconstructed exactly at ``substeps`` fine steps per sample
(:func:`hold_substeps`); an output with feedthrough from ``u`` jumps at ``t_k``, and the fine grid
reports its value just *after* the switch (``u_k``), while the measurement ``y_k`` is the value just
before it (``u_{k-1}``).

The disturbance is given either as samples on the fine grid (linear between them: exact for a
piecewise-linear ``w``, otherwise an ``O(h²)`` interpolation, ``h = Ts/substeps``) or as the
plant's precomputed response to it with ``u = 0`` (superposition).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import control
import numpy as np
import numpy.typing as npt
import scipy.linalg as sla

from synth.exceptions import DimensionError, ParameterError, SignalError, UnstableError
from synth.lti.plant import resolve_signals, ssdata

__all__ = [
    "SampledLoop",
    "sampled_loop",
    "ControllerBatch",
    "discrete_plant",
    "sampled_plant",
    "loop_matrix",
    "spectral_radius",
    "closed_loop",
    "hold_substeps",
    "hold_response",
    "Reducer",
    "RatioMax",
    "SampledResponse",
    "simulate",
]

Signals = Sequence[str | int] | None


# =============================================================================================
# the hold
# =============================================================================================
def _zoh_step(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * h, B * h
    E = sla.expm(M)
    return E[:n, :n], E[:n, n:]


def hold_substeps(A: np.ndarray, Bu: np.ndarray, Ts: float, substeps: int) -> tuple[np.ndarray, np.ndarray]:
    """State transition and held-input response at the fine steps of one sample.

    ``x(t_k + j h) = Φ_j x_k + Γ_j u_k`` for ``j = 0..substeps`` with ``h = Ts/substeps`` and ``u``
    held over the sample (exact ZOH).

    Parameters
    ----------
    A : numpy.ndarray
        ``(n, n)`` continuous state matrix, 1/s.
    Bu : numpy.ndarray
        ``(n, m)`` input matrix of the held inputs.
    Ts : float
        Sample time, s.
    substeps : int
        Fine steps per sample (>= 1).

    Returns
    -------
    Phis : numpy.ndarray
        ``(substeps + 1, n, n)``, ``Phis[0] = I``.
    Gams : numpy.ndarray
        ``(substeps + 1, n, m)``, ``Gams[0] = 0``.
    """
    substeps = _check_substeps(substeps)
    Ts = _check_ts(Ts)
    A = np.atleast_2d(np.asarray(A, float))
    Bu = np.asarray(Bu, float).reshape(A.shape[0], -1)
    n, m = Bu.shape
    Phi1, G1 = _zoh_step(A, Bu, Ts / substeps)
    Phis = np.empty((substeps + 1, n, n))
    Gams = np.empty((substeps + 1, n, m))
    Phis[0], Gams[0] = np.eye(n), np.zeros((n, m))
    for j in range(substeps):
        Phis[j + 1] = Phi1 @ Phis[j]
        Gams[j + 1] = Phi1 @ Gams[j] + G1
    return Phis, Gams


def hold_response(omega: npt.ArrayLike, Ts: float, delay_samples: int) -> np.ndarray:
    """``e^{-jωTs d} (1 - e^{-jωTs})/(jωTs)``: the fundamental of the hold with ``d`` samples of delay.

    Parameters
    ----------
    omega : array_like
        Frequencies, rad/s (>= 0).
    Ts : float
        Sample time, s.
    delay_samples : int
        Computation delay ``d``, samples.

    Returns
    -------
    numpy.ndarray
        Complex response, same shape as `omega`.
    """
    omega = np.asarray(omega, dtype=float)
    x = omega * Ts
    zoh = np.where(x > 1e-12, (1.0 - np.exp(-1j * x)) / (1j * np.where(x > 1e-12, x, 1.0)), 1.0)
    return np.exp(-1j * x * delay_samples) * zoh


# =============================================================================================
# the loop definition
# =============================================================================================
def _check_ts(Ts: float) -> float:
    try:
        Ts = float(Ts)
    except (TypeError, ValueError):
        raise ParameterError(f"Ts must be a positive finite time in s, got {Ts!r}") from None
    if not np.isfinite(Ts) or Ts <= 0:
        raise ParameterError(f"Ts must be a positive finite time in s, got {Ts}")
    return Ts


def _check_substeps(substeps: int) -> int:
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise ParameterError(f"substeps must be an integer >= 1, got {substeps!r}")
    return int(substeps)


def _check_delay(d: int) -> int:
    if isinstance(d, bool) or not isinstance(d, (int, np.integer)) or d < 0:
        raise ParameterError(f"delay_samples must be an integer >= 0, got {d!r}")
    return int(d)


def _indices(labels: list[str], sel: Signals, what: str, default: Sequence[str | int]) -> list[int]:
    """Indices of the selected signals (`default` when `sel` is None), by :func:`synth.lti.plant.resolve_signals`
    (a list: it indexes arrays)."""
    chosen = default if sel is None else sel
    if sel is None and not list(default):
        return []
    return list(resolve_signals(chosen, labels, what))


@dataclass(frozen=True)
class SampledLoop:
    """A continuous plant with a ZOH at ``Ts`` and ``d`` samples of computation delay (module doc).

    Build it with :func:`sampled_loop`.

    Attributes
    ----------
    A, B, C, D : numpy.ndarray
        Continuous plant, all inputs and outputs (SI units).
    Ts : float
        Sample time, s.
    delay_samples : int
        Computation delay ``d``, samples.
    iw, iu : tuple of int
        Plant inputs that are disturbances / held inputs.
    iy : tuple of int
        Plant outputs the converter reads, in the controller's input order.
    inputs, outputs, states : tuple of str
        Plant signal names.
    Phi, Gam_u, Gam_w : numpy.ndarray
        ``exp(A Ts)`` and the ZOH input matrices over one sample.
    name : str
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Ts: float
    delay_samples: int
    iw: tuple[int, ...]
    iu: tuple[int, ...]
    iy: tuple[int, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    states: tuple[str, ...]
    Phi: np.ndarray
    Gam_u: np.ndarray
    Gam_w: np.ndarray
    name: str = "loop"

    @property
    def n(self) -> int:
        """Plant order."""
        return int(self.A.shape[0])

    @property
    def nu(self) -> int:
        """Number of held inputs."""
        return len(self.iu)

    @property
    def ny(self) -> int:
        """Number of measurements."""
        return len(self.iy)

    @property
    def nw(self) -> int:
        """Number of disturbance inputs."""
        return len(self.iw)

    def output_index(self, sel: Signals) -> tuple[int, ...]:
        """Plant output indices of names or indices `sel` (None: all outputs)."""
        return _indices(list(self.outputs), sel, "output", list(range(len(self.outputs))))


def sampled_loop(
    plant: control.StateSpace,
    Ts: float,
    *,
    y: Signals = None,
    u: Signals = None,
    w: Signals = None,
    delay_samples: int = 1,
) -> SampledLoop:
    """Define the sampled-data loop of a continuous plant.

    Parameters
    ----------
    plant : control.StateSpace
        Continuous plant (``dt = 0``), named signals.
    Ts : float
        Sample time, s (> 0).
    y : list of str or int, optional
        Measured outputs, in the controller's input order (default: every output).
    u : list of str or int, optional
        Held inputs, in the controller's output order (default: the last input).
    w : list of str or int, optional
        Disturbance inputs (default: every other input).
    delay_samples : int
        Computation delay ``d`` (>= 0): the command computed at ``t_k`` is applied on
        ``[t_{k+d}, t_{k+d+1})``.

    Returns
    -------
    SampledLoop

    Raises
    ------
    ParameterError
        A discrete plant, a bad ``Ts`` or delay.
    SignalError
        A signal that is not found, repeated, or both a disturbance and a held input.
    """
    if not isinstance(plant, control.StateSpace):
        raise ParameterError(f"plant must be a control.StateSpace, got {type(plant).__name__}")
    if not plant.isctime(strict=True):
        raise ParameterError(f"plant must be continuous-time (dt = 0), got dt = {plant.dt}")
    Ts = _check_ts(Ts)
    d = _check_delay(delay_samples)
    gin, gout = list(plant.input_labels), list(plant.output_labels)
    iu = _indices(gin, u, "u", [len(gin) - 1])
    iw = _indices(gin, w, "w", [i for i in range(len(gin)) if i not in iu])
    iy = _indices(gout, y, "y", list(range(len(gout))))
    if set(iu) & set(iw):
        raise SignalError(f"w {[gin[i] for i in iw]} and u {[gin[i] for i in iu]} overlap")
    A, B, C, D = (m.copy() for m in ssdata(plant))
    n = A.shape[0]
    Phi, Gam = _zoh_step(A, B, Ts) if n else (np.zeros((0, 0)), np.zeros((0, B.shape[1])))
    arrays = [A, B, C, D, Phi, Gam]
    for a in arrays:
        a.setflags(write=False)
    Gu, Gw = Gam[:, list(iu)], Gam[:, list(iw)]
    Gu.setflags(write=False)
    Gw.setflags(write=False)
    return SampledLoop(
        A=A, B=B, C=C, D=D, Ts=Ts, delay_samples=d, iw=iw, iu=iu, iy=iy,
        inputs=tuple(gin), outputs=tuple(gout), states=tuple(plant.state_labels),
        Phi=Phi, Gam_u=Gu, Gam_w=Gw, name=str(plant.name),
    )


# =============================================================================================
# controllers, one or a batch
# =============================================================================================
@dataclass(frozen=True)
class ControllerBatch:
    """``nb`` discrete controllers of one order, stacked: ``c = K y`` per member.

    Attributes
    ----------
    A : numpy.ndarray
        ``(nb, nc, nc)``.
    B : numpy.ndarray
        ``(nb, nc, ny)``.
    C : numpy.ndarray
        ``(nb, nu, nc)``.
    D : numpy.ndarray
        ``(nb, nu, ny)``.
    Ts : float or None
        Sample time, s (None: not stated; the loop's is assumed).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    Ts: float | None = None

    @property
    def size(self) -> int:
        """Number of controllers ``nb``."""
        return int(self.A.shape[0])

    @classmethod
    def of(cls, K: control.StateSpace | Sequence[control.StateSpace] | ControllerBatch) -> ControllerBatch:
        """A batch from one discrete ``StateSpace``, a sequence of them (same order), or a batch."""
        if isinstance(K, ControllerBatch):
            return K
        Ks = [K] if isinstance(K, control.StateSpace) else list(K)
        if not Ks:
            raise ParameterError("controllers must hold at least one controller")
        Ts = None
        for Ki in Ks:
            if not isinstance(Ki, control.StateSpace):
                raise ParameterError(f"controller must be a control.StateSpace, got {type(Ki).__name__}")
            dt = Ki.dt
            if dt is None or isinstance(dt, bool) or not float(dt) > 0:
                raise ParameterError(f"controller must be discrete with a numeric Ts > 0, got dt={dt!r}")
            Ts = float(dt)
        shapes = {(Ki.nstates, Ki.ninputs, Ki.noutputs) for Ki in Ks}
        if len(shapes) != 1:
            raise DimensionError(f"controllers of a batch must share order and size, got {sorted(shapes)}")
        st = [np.stack([np.asarray(getattr(Ki, m), dtype=float) for Ki in Ks]) for m in "ABCD"]
        nc, ny, nu = shapes.pop()
        return cls(st[0].reshape(len(Ks), nc, nc), st[1].reshape(len(Ks), nc, ny),
                   st[2].reshape(len(Ks), nu, nc), st[3].reshape(len(Ks), nu, ny), Ts)


def _batch_for(loop: SampledLoop, K: Any) -> ControllerBatch:
    Kb = ControllerBatch.of(K)
    _, nc, ny = Kb.B.shape
    nu = Kb.C.shape[1]
    if ny != loop.ny or nu != loop.nu:
        raise DimensionError(
            f"controller must map the {loop.ny} measurements to the {loop.nu} held inputs, got "
            f"{ny} inputs and {nu} outputs"
        )
    if Kb.Ts is not None and abs(Kb.Ts - loop.Ts) > 1e-9 * loop.Ts:
        raise ParameterError(f"controller has Ts = {Kb.Ts} s, the loop Ts = {loop.Ts} s")
    return Kb


# =============================================================================================
# the discrete plant and the loop matrix
# =============================================================================================
def _plant_matrices(loop: SampledLoop) -> tuple[np.ndarray, ...]:
    """``Ap, Bp_c, Bp_w, Cp, Dp_w, S`` of the discrete plant; ``S`` selects ``u_k`` from the state
    (``u_k = S x_p`` for ``d >= 1``; for ``d = 0`` it is the command ``c_k`` itself)."""
    n, nu, d = loop.n, loop.nu, loop.delay_samples
    L = d + 1
    N = n + nu * L
    Ap = np.zeros((N, N))
    Bc = np.zeros((N, nu))
    Bw = np.zeros((N, loop.nw))
    Ap[:n, :n] = loop.Phi
    Bw[:n] = loop.Gam_w
    S = np.zeros((nu, N))
    if d == 0:
        Bc[:n] = loop.Gam_u
    else:
        S[:, n + nu * (d - 1): n + nu * d] = np.eye(nu)
        Ap[:n] += loop.Gam_u @ S
    Bc[n: n + nu] = np.eye(nu)
    for j in range(1, L):
        Ap[n + nu * j: n + nu * (j + 1), n + nu * (j - 1): n + nu * j] = np.eye(nu)
    C, D = loop.C, loop.D
    Cp = np.zeros((C.shape[0], N))
    Cp[:, :n] = C
    Cp[:, n + nu * d:] = D[:, list(loop.iu)]  # the input held on [t_{k-1}, t_k): c_{k-d-1}
    Dw = D[:, list(loop.iw)]
    return Ap, Bc, Bw, Cp, Dw, S


def discrete_plant(loop: SampledLoop) -> control.StateSpace:
    """The plant as the digital controller sees it: ZOH at ``Ts`` and the command buffer.

    States ``[x, c_{k-1}, ..., c_{k-d-1}]``, inputs in the plant's order (the held inputs now the
    commands ``c``, the disturbances ZOH-held: exact for a piecewise-constant ``w``, otherwise an
    approximation), outputs every plant output sampled just before the hold switches.  Strictly
    proper from the commands.

    Returns
    -------
    control.StateSpace
        Discrete (``dt = Ts``), the plant's input and output names.
    """
    Ap, Bc, Bw, Cp, Dw, _ = _plant_matrices(loop)
    m = len(loop.inputs)
    B = np.zeros((Ap.shape[0], m))
    B[:, list(loop.iu)] = Bc
    B[:, list(loop.iw)] = Bw
    D = np.zeros((Cp.shape[0], m))
    D[:, list(loop.iw)] = Dw
    L = loop.delay_samples + 1
    if loop.nu == 1:
        buf = [f"c_past_{j + 1}" for j in range(L)]
    else:
        buf = [f"c_past_{j + 1}[{i}]" for j in range(L) for i in range(loop.nu)]
    return control.ss(Ap, B, Cp, D, loop.Ts, inputs=list(loop.inputs), outputs=list(loop.outputs),
                      states=[*loop.states, *buf], name=f"{loop.name}_sampled")


def sampled_plant(G: control.StateSpace, Ts: float, delay_samples: int, *, u: Signals = None) -> control.StateSpace:
    """:func:`discrete_plant` of ``sampled_loop(G, Ts, u=u, delay_samples=delay_samples)``.

    Parameters
    ----------
    G : control.StateSpace
        Continuous plant; `u` its held inputs (default: the last input), the others disturbances.
    Ts : float
        Sample time, s.
    delay_samples : int
        Computation delay ``d`` in samples (>= 0).
    u : list of str or int, optional

    Returns
    -------
    control.StateSpace
    """
    if isinstance(G, control.StateSpace) and G.isdtime(strict=True):
        raise ParameterError("G must be continuous-time")
    return discrete_plant(sampled_loop(G, Ts, u=u, delay_samples=delay_samples))


def _closed_parts(loop: SampledLoop, Kb: ControllerBatch) -> tuple[np.ndarray, ...]:
    Ap, Bc, _, Cp, _, _ = _plant_matrices(loop)
    Cy = Cp[list(loop.iy)]
    Ak, Bk, Ck, Dk = Kb.A, Kb.B, Kb.C, Kb.D
    nb = Kb.size
    top = np.concatenate([Ap[None] + np.einsum("ij,bjk,kl->bil", Bc, Dk, Cy), np.einsum("ij,bjk->bik", Bc, Ck)], axis=2)
    bot = np.concatenate([np.einsum("bij,jk->bik", Bk, Cy), Ak], axis=2)
    return np.concatenate([top, bot], axis=1).reshape(nb, Ap.shape[0] + Ak.shape[1], -1), Cy


def loop_matrix(loop: SampledLoop, K: Any) -> np.ndarray:
    """Transition matrix of the closed sampled-data loop, state ``[x, c_{k-1..k-d-1}, x_c]``.

    Parameters
    ----------
    loop : SampledLoop
    K : control.StateSpace, sequence of them, or ControllerBatch
        Discrete controller(s) ``c = K y``.

    Returns
    -------
    numpy.ndarray
        ``(N, N)`` for one ``StateSpace``, ``(nb, N, N)`` for a sequence or batch;
        ``N = n + nu (d + 1) + n_c``.
    """
    Kb = _batch_for(loop, K)
    T, _ = _closed_parts(loop, Kb)
    return T[0] if isinstance(K, control.StateSpace) else T


def spectral_radius(loop: SampledLoop, K: Any) -> float | np.ndarray:
    """Spectral radius of :func:`loop_matrix` (< 1: the sampled-data loop is stable).

    Returns
    -------
    float or numpy.ndarray
        A float for one ``StateSpace``, ``(nb,)`` for a sequence or batch.
    """
    T = loop_matrix(loop, K)
    if T.shape[-1] == 0:
        return 0.0 if T.ndim == 2 else np.zeros(T.shape[0])
    rho = np.max(np.abs(np.linalg.eigvals(T)), axis=-1)
    return float(rho) if T.ndim == 2 else rho


def closed_loop(loop: SampledLoop, K: control.StateSpace) -> control.StateSpace:
    """The closed sampled-data loop at the samples, for one controller.

    State ``[x, c_{k-1..k-d-1}, x_c]`` (:func:`loop_matrix`).  Inputs: the disturbances ``w``
    (ZOH-held over the sample), ``n`` additive state increments ``x_noise[i]`` (``x_{k+1} += ξ_k``)
    and ``ny`` additive measurement errors ``y_noise[i]`` (``y_k += v_k``, before the controller).
    Outputs: every plant output at ``t_k`` just *after* the hold switches (``u_k`` in the
    feedthrough), as the fine grid of :func:`simulate` reports it.

    Returns
    -------
    control.StateSpace
        Discrete, ``dt = Ts``.
    """
    Kb = _batch_for(loop, K)
    T, Cy = _closed_parts(loop, Kb)
    Ap, Bc, Bw, Cp, Dw, S = _plant_matrices(loop)
    n, ny, nw, nu = loop.n, loop.ny, loop.nw, loop.nu
    Np = Ap.shape[0]
    Ak, Bk, Ck, Dk = Kb.A[0], Kb.B[0], Kb.C[0], Kb.D[0]
    nc = Ak.shape[0]
    Dyw = Dw[list(loop.iy)]
    # c_k = Ck xc + Dk (Cy xp + Dyw w + v)
    E = np.zeros((Np, n))
    E[:n] = np.eye(n)
    B = np.block([
        [Bw + Bc @ Dk @ Dyw, E, Bc @ Dk],
        [Bk @ Dyw, np.zeros((nc, n)), Bk],
    ])
    # outputs after the switch: C x + D_w w + D_u u_k, u_k = S xp (d >= 1) or c_k (d = 0)
    C, D = loop.C, loop.D
    Du = D[:, list(loop.iu)]
    Cx = np.hstack([C, np.zeros((C.shape[0], Np - n))])
    if loop.delay_samples == 0:
        Cc = np.hstack([Cx + Du @ Dk @ Cy, Du @ Ck])
        Dc = np.hstack([Dw + Du @ Dk @ Dyw, np.zeros((C.shape[0], n)), Du @ Dk])
    else:
        Cc = np.hstack([Cx + Du @ S, np.zeros((C.shape[0], nc))])
        Dc = np.hstack([Dw, np.zeros((C.shape[0], n)), np.zeros((C.shape[0], ny))])
    inputs = [loop.inputs[i] for i in loop.iw] + [f"x_noise[{i}]" for i in range(n)] + \
        [f"y_noise[{i}]" for i in range(ny)]
    return control.ss(T[0], B, Cc, Dc, loop.Ts, inputs=inputs, outputs=list(loop.outputs),
                      name=f"{loop.name}_closed")


# =============================================================================================
# time simulation
# =============================================================================================
class Reducer(Protocol):
    """A per-sample reduction of the fine-grid outputs (so a batch stores no trajectories).

    ``start(batch, n_out)`` returns the initial accumulator; ``step(acc, z)`` takes the outputs of
    one sample, ``z`` of shape ``(substeps, n_out, batch)``, and returns the new accumulator;
    ``finish(acc, diverged)`` returns the result (``diverged``: ``(batch,)`` bool).
    """

    def start(self, batch: int, n_out: int) -> Any: ...

    def step(self, acc: Any, z: np.ndarray) -> Any: ...

    def finish(self, acc: Any, diverged: np.ndarray) -> Any: ...


@dataclass(frozen=True)
class RatioMax:
    """Running maximum of ``z / upper`` and ``z / lower`` per output over the whole run.

    Attributes
    ----------
    upper, lower : numpy.ndarray
        ``(n_out,)`` limits (``upper > 0``, ``lower < 0`` for a two-sided limit on each output).

    The result is ``(batch, n_out, 2)``: ``[..., 0]`` the largest ``z/upper``, ``[..., 1]`` the
    largest ``z/lower``; ``inf`` for a diverged member.
    """

    upper: np.ndarray
    lower: np.ndarray

    def start(self, batch: int, n_out: int) -> np.ndarray:
        if np.shape(self.upper) != (n_out,) or np.shape(self.lower) != (n_out,):
            raise DimensionError(f"upper and lower must have shape ({n_out},), got "
                                 f"{np.shape(self.upper)} and {np.shape(self.lower)}")
        return np.full((batch, n_out, 2), -np.inf)

    def step(self, acc: np.ndarray, z: np.ndarray) -> np.ndarray:
        up = (z / np.asarray(self.upper)[None, :, None]).max(axis=0).T
        lo = (z / np.asarray(self.lower)[None, :, None]).max(axis=0).T
        acc[:, :, 0] = np.maximum(acc[:, :, 0], up)
        acc[:, :, 1] = np.maximum(acc[:, :, 1], lo)
        return acc

    def finish(self, acc: np.ndarray, diverged: np.ndarray) -> np.ndarray:
        acc[diverged] = np.inf
        return acc


@dataclass(frozen=True)
class SampledResponse:
    """Result of :func:`simulate`, signals by name: ``resp["defl_susp_rear"]``.

    Arrays carry a trailing batch axis of length ``batch`` (runs × controllers broadcast);
    indexing by name drops it when ``batch == 1``.

    Attributes
    ----------
    t : numpy.ndarray
        Fine time grid, s, ``(N,)``, ``N = n_samples · substeps``.
    outputs : tuple of str
        Names of the reconstructed outputs.
    y : numpy.ndarray or None
        Outputs on the fine grid (value just after a switch at ``t_k``), ``(N, n_out, batch)``;
        None when a reducer was given.
    u : numpy.ndarray
        Held inputs per sample (applied on ``[t_k, t_{k+1})``), ``(n_samples, nu, batch)``.
    y_sampled : numpy.ndarray
        Measurements at ``t_k`` before quantization, ``(n_samples, ny, batch)``.
    measurements : tuple of str
    inputs : tuple of str
        Held input names.
    Ts : float
        Sample time, s.
    substeps : int
    n_clipped : tuple of (int or None)
        Saturated samples per measurement over the batch (None without a reporting quantizer).
    diverged : numpy.ndarray
        ``(batch,)`` bool: a measurement became non-finite.
    diverged_at : numpy.ndarray
        ``(batch,)`` time of the divergence, s (NaN where none).
    reduced : object or None
        The reducer's result.
    """

    t: np.ndarray
    outputs: tuple[str, ...]
    y: np.ndarray | None
    u: np.ndarray
    y_sampled: np.ndarray
    measurements: tuple[str, ...]
    inputs: tuple[str, ...]
    Ts: float
    substeps: int
    n_clipped: tuple[int | None, ...]
    diverged: np.ndarray
    diverged_at: np.ndarray
    reduced: Any = None

    @property
    def batch(self) -> int:
        """Batch size."""
        return int(self.u.shape[2])

    @property
    def u_fine(self) -> np.ndarray:
        """Held inputs on the fine grid, ``(N, nu, batch)``."""
        return np.repeat(self.u, self.substeps, axis=0)

    def _sq(self, a: np.ndarray) -> np.ndarray:
        return a[..., 0] if self.batch == 1 else a

    def __getitem__(self, name: str) -> np.ndarray:
        """A signal on the fine grid: an output, or a held input (staircase)."""
        if name in self.outputs:
            if self.y is None:
                raise SignalError("the outputs were reduced, not stored (a reducer was given)")
            return self._sq(self.y[:, self.outputs.index(name)])
        if name in self.inputs:
            return self._sq(self.u_fine[:, self.inputs.index(name)])
        raise SignalError(f"no signal {name!r}; outputs are {list(self.outputs)}, held inputs {list(self.inputs)}")

    def sampled(self, name: str) -> np.ndarray:
        """A measurement at the sampling instants (before quantization)."""
        if name not in self.measurements:
            raise SignalError(f"no measurement {name!r}; measurements are {list(self.measurements)}")
        return self._sq(self.y_sampled[:, self.measurements.index(name)])


def _vector_quantizer(qs: Sequence[Callable[[Any], Any]]) -> Callable[[np.ndarray], np.ndarray]:
    """Apply one quantizer per measurement to ``(ny, batch)`` samples.

    :class:`synth.realize.quantize.Quantizer` (12-bit mid-tread with clipping) is applied vectorized with
    its own rule (``floor((y - lo)/lsb + 1/2)`` clipped to the codes); any other callable sample by
    sample.
    """
    from synth.realize.quantize import Quantizer

    if all(type(q) is Quantizer for q in qs):
        lo = np.array([q.lo for q in qs])[:, None]
        lsb = np.array([q.lsb for q in qs])[:, None]
        top = np.array([q.n_levels - 1 for q in qs], dtype=float)[:, None]

        def apply(y: np.ndarray) -> np.ndarray:
            if np.isnan(y).any():
                raise ParameterError("x must not contain NaN (a converter has no code for it)")
            return lo + np.clip(np.floor((y - lo) / lsb + 0.5), 0.0, top) * lsb

        return apply

    def apply_each(y: np.ndarray) -> np.ndarray:
        return np.array([[float(np.asarray(q(float(v)))) for v in row] for q, row in zip(qs, y)])

    return apply_each


def _as_batch3(a: np.ndarray, name: str, shape2: tuple[int, int]) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[:2] != shape2:
        raise DimensionError(f"{name} must have shape {shape2} or {shape2 + ('runs',)}, got {np.shape(a)}")
    return a


def simulate(
    loop: SampledLoop,
    K: Any,
    substeps: int,
    *,
    w: npt.ArrayLike | None = None,
    road: npt.ArrayLike | None = None,
    command: npt.ArrayLike | None = None,
    n_samples: int | None = None,
    outputs: Signals = None,
    quantizers: Sequence[Callable[[Any], Any]] | None = None,
    reducer: Reducer | None = None,
    on_divergence: Literal["raise", "mark"] = "raise",
) -> SampledResponse:
    """Exact time simulation of the sampled-data loop from rest, batched over runs and controllers.

    Parameters
    ----------
    loop : SampledLoop
    K : control.StateSpace, sequence of them, or ControllerBatch
        Discrete controller(s) ``c = K y`` (``nb`` members).
    substeps : int
        Fine steps per sample (>= 1); the fine step is ``h = Ts / substeps``.
    w : array_like, optional
        Disturbances on the fine grid ``t = j h``, ``(N, nw)`` or ``(N, nw, runs)``, linear between
        fine samples (an ``O(h²)`` interpolation of a smooth disturbance).
    road : array_like, optional
        Instead of `w`: the plant's response to the disturbance with ``u = 0`` on the fine grid,
        every plant output, ``(N, p)`` or ``(N, p, runs)``.
    command : array_like, optional
        Additive command at the samples, ``c_k = C_c x_c + D_c y_k + v_k``,
        ``(n_samples, nu)`` or ``(n_samples, nu, runs)``.
    n_samples : int, optional
        Number of samples (only needed when neither `w`, `road` nor `command` gives it).
    outputs : list of str or int, optional
        Outputs to reconstruct on the fine grid (default: all).
    quantizers : sequence of callables, optional
        One per measurement (e.g. :class:`synth.realize.quantize.Quantizer`), applied to each sample before
        the controller.
    reducer : Reducer, optional
        Per-sample reduction of the fine outputs (e.g. :class:`RatioMax`); the outputs are then not
        stored (``y = None``).
    on_divergence : {"raise", "mark"}
        A non-finite measurement raises :class:`~synth.exceptions.UnstableError` naming the time,
        or marks the member in ``diverged`` (its values are then meaningless).

    Returns
    -------
    SampledResponse
        Batch size ``max(nb, runs)`` (``nb`` and ``runs`` must be equal or 1).

    Raises
    ------
    DimensionError
        Inconsistent shapes.
    UnstableError
        A diverging loop with ``on_divergence="raise"``.
    """
    M = _check_substeps(substeps)
    if on_divergence not in ("raise", "mark"):
        raise ParameterError(f"on_divergence must be 'raise' or 'mark', got {on_divergence!r}")
    if w is not None and road is not None:
        raise ParameterError("give the disturbance as w or as its road response, not both")
    Kb = _batch_for(loop, K)
    p = len(loop.outputs)
    io = list(loop.output_index(outputs))
    iy = list(loop.iy)
    # the number of samples
    lengths = []
    if w is not None:
        w = np.asarray(w, dtype=float)
        if w.ndim == 1 and loop.nw == 1:
            w = w[:, None]
        lengths.append(("w", w.shape[0], True))
    if road is not None:
        road = np.asarray(road, dtype=float)
        lengths.append(("road", road.shape[0], True))
    if command is not None:
        command = np.asarray(command, dtype=float)
        lengths.append(("command", command.shape[0], False))
    if n_samples is not None:
        if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 1:
            raise ParameterError(f"n_samples must be an integer >= 1, got {n_samples!r}")
        lengths.append(("n_samples", int(n_samples), False))
    if not lengths:
        raise ParameterError("give w, road, command or n_samples: the length of the run is not known")
    ns_set = set()
    for what, L, fine in lengths:
        if fine and L % M:
            raise DimensionError(f"{what} must have a multiple of substeps={M} rows, got {L}")
        ns_set.add(L // M if fine else L)
    if len(ns_set) != 1:
        raise DimensionError(f"w/road/command/n_samples disagree on the number of samples: {lengths}")
    n_s = ns_set.pop()
    N = n_s * M
    t = np.arange(N) * (loop.Ts / M)
    # the road response
    if w is not None:
        w = _as_batch3(w, "w", (N, loop.nw))
        from synth.lti.response import simulate_lti

        Pw = control.ss(loop.A, loop.B[:, list(loop.iw)], loop.C, loop.D[:, list(loop.iw)])
        road = np.stack([simulate_lti(Pw, t, w[:, :, r]) for r in range(w.shape[2])], axis=2)
    if road is not None:
        road = _as_batch3(road, "road", (N, p))
    if command is not None:
        command = _as_batch3(command, "command", (n_s, loop.nu))
    runs = {a.shape[2] for a in (road, command) if a is not None} - {1}
    if len(runs) > 1:
        raise DimensionError(f"road/w and command have different numbers of runs: {sorted(runs)}")
    nb = Kb.size
    R = runs.pop() if runs else 1
    if nb != 1 and R != 1 and nb != R:
        raise DimensionError(f"{nb} controllers and {R} runs: they must be equal or one of them 1")
    Bt = max(nb, R)

    n, nu, d = loop.n, loop.nu, loop.delay_samples
    Phis, Gams = hold_substeps(loop.A, loop.B[:, list(loop.iu)], loop.Ts, M) if n else (
        np.zeros((M + 1, 0, 0)), np.zeros((M + 1, 0, nu)))
    PhiS, GamS = loop.Phi, loop.Gam_u
    C, D = loop.C, loop.D
    Co, Duo = C[io], D[np.ix_(io, list(loop.iu))]
    CoPhi = np.einsum("sn,jnk->jsk", Co, Phis[:M])  # (M, n_out, n)
    CoGam = np.einsum("sn,jnu->jsu", Co, Gams[:M]) + Duo[None]  # (M, n_out, nu)
    Cy, Dyu = C[iy], D[np.ix_(iy, list(loop.iu))]
    road_y = road[::M][:, iy] if road is not None else None  # (n_s, ny, R)
    road_o = road[:, io].reshape(n_s, M, len(io), -1) if road is not None else None

    single = nb == 1
    Ak, Bk, Ck, Dk = (Kb.A[0], Kb.B[0], Kb.C[0], Kb.D[0]) if single else (Kb.A, Kb.B, Kb.C, Kb.D)
    nc = Kb.A.shape[1]
    qf = None
    if quantizers is not None:
        qs = list(quantizers)
        if len(qs) != loop.ny:
            raise DimensionError(f"quantizers must have {loop.ny} entries (one per measurement), got {len(qs)}")
        if not all(callable(q) for q in qs):
            raise ParameterError("quantizers must be callables (e.g. synth.realize.quantize.Quantizer)")
        qf = _vector_quantizer(qs)

    x = np.zeros((n, Bt))
    xc = np.zeros((nc, Bt))
    buf = np.zeros((d + 1, nu, Bt))  # c_{k-1}, ..., c_{k-d-1}
    U = np.empty((n_s, nu, Bt))
    YS = np.empty((n_s, loop.ny, Bt))
    store = reducer is None
    X = np.empty((n_s, n, Bt)) if store else None
    acc = None if store else reducer.start(Bt, len(io))
    diverged = np.zeros(Bt, dtype=bool)
    div_at = np.full(Bt, np.nan)
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(n_s):
            y = Cy @ x + np.einsum("yu,ub->yb", Dyu, buf[-1])
            if road_y is not None:
                y = y + road_y[k]
            bad = ~np.all(np.isfinite(y), axis=0)
            if bad.any():
                if on_divergence == "raise":
                    raise UnstableError(
                        f"sampled-data simulation diverged at t = {k * loop.Ts:.6g} s (sample {k}): the "
                        "loop is unstable (with clipping converters, an unstable controller winds up)"
                    )
                new = bad & ~diverged
                div_at[new] = k * loop.Ts
                diverged |= bad
                y = np.where(np.isfinite(y), y, 0.0)
            YS[k] = y
            yq = y if qf is None else qf(y)
            if single:
                c = Ck @ xc + Dk @ yq
                xc = Ak @ xc + Bk @ yq
            else:
                c = np.einsum("bun,nb->ub", Ck, xc) + np.einsum("buy,yb->ub", Dk, yq)
                xc = np.einsum("bij,jb->ib", Ak, xc) + np.einsum("biy,yb->ib", Bk, yq)
            if command is not None:
                c = c + command[k]
            u = c if d == 0 else buf[d - 1]
            U[k] = u
            if store:
                X[k] = x
            else:
                z = np.einsum("jsn,nb->jsb", CoPhi, x) + np.einsum("jsu,ub->jsb", CoGam, u)
                if road_o is not None:
                    z = z + road_o[k]
                acc = reducer.step(acc, z)
            x = PhiS @ x + GamS @ u
            buf = np.concatenate([c[None], buf[:-1]], axis=0)
    if store:
        Y = np.einsum("jsn,knb->kjsb", CoPhi, X) + np.einsum("jsu,kub->kjsb", CoGam, U)
        if road_o is not None:
            Y = Y + road_o
        Y = Y.reshape(N, len(io), Bt)
        reduced = None
    else:
        Y = None
        reduced = reducer.finish(acc, diverged)
    clipped: list[int | None] = []
    for i in range(loop.ny):
        q = qs[i] if quantizers is not None else None
        if q is not None and hasattr(q, "report"):
            clipped.append(int(q.report(YS[:, i].ravel()).n_clipped))
        else:
            clipped.append(None)
    return SampledResponse(
        t=t, outputs=tuple(loop.outputs[i] for i in io), y=Y, u=U, y_sampled=YS,
        measurements=tuple(loop.outputs[i] for i in iy), inputs=tuple(loop.inputs[i] for i in loop.iu),
        Ts=loop.Ts, substeps=M, n_clipped=tuple(clipped), diverged=diverged, diverged_at=div_at,
        reduced=reduced,
    )
