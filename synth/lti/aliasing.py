"""Exact average power of sampled-data loops: the alias sum of a held input in closed form.

Setting
-------
A continuous plant ``x' = A x + B u``, ``z = C x + D u`` driven by a piecewise-constant input (zero-order
hold at ``Ts``): ``u(t) = u_k`` on ``[k Ts, (k+1) Ts)``.  For a sample sequence ``u_k = β e^{jν k Ts}`` the
held input is ``u(t) = β Σ_m h(ν + m ω_s) e^{j(ν + m ω_s) t}`` with ``ω_s = 2π/Ts`` and the
dimensionless hold ``h(ω) = (1 - e^{-jωTs})/(jωTs)``; the output has the harmonics
``F_m = G(j(ν + m ω_s)) h(ν + m ω_s) β`` and its time-averaged power is

    P(ν) = |β|² Σ_m |G h|²(ν + m ω_s) = |β|² (1/Ts) v^H L v,      v = [(e^{jνTs} I - Φ)^{-1} Γ; 1],

with ``Φ = e^{A Ts}``, ``Γ = ∫_0^Ts e^{Aτ} B dτ`` and the **intersample Gramian**
``L = ∫_0^Ts E(τ)^T [C, D]^T [C, D] E(τ) dτ``, ``E(τ) = exp([[A, B], [0, 0]] τ)`` (Van Loan).  The right
side is the power of the exact intersample response ``z(k Ts + τ) = C(e^{Aτ} x_k + Γ(τ) u_k) + D u_k``
averaged over one period, so the alias sum over **all** ``m`` is exact: no truncation.  For two outputs
``a, b`` the cross power ``Σ_m (G_a h)(G_b h)^*`` is ``(1/Ts) v^H L_ba v`` with the cross Gramian
``L_ba = ∫ E^T c_b^T c_a E dτ``.

The part the fundamental-only frequency model leaves out is the **alias factor**

    γ_ab(ν) = (1/Ts) v^H L_ba v - G_a(jν) h(ν) (G_b(jν) h(ν))^*         (γ_aa ≥ 0),

so that for any sampled-data loop in which the applied sample sequence is ``β(ν)`` per unit of a
stationary disturbance component at ``ν`` (disturbance with a continuous spectrum, including its
folding into the samples through ``β``, or discrete white noise on the samples), the exact
time-averaged cross-covariance of the cyclostationary outputs is

    E[z_a z_b] = ∫ S(ν) [ F0_a F0_b^* + |β|² γ_ab(ν) ] dν / 2π

with ``F0`` the fundamental (the continuous disturbance response plus ``G h β``).  Different ``ν`` are
uncorrelated for a stationary disturbance, so their harmonics add in power.  γ depends on the plant and
``Ts`` only, not on the controller: computed once, it prices any batch of controllers.  The one
approximation left is the quadrature of the ``ν`` integral on the caller's grid (and its tail), which
the fundamental-only model has as well.

Weighted outputs (e.g. a comfort filter ``W``) must be put in series inside the plant given here: the
harmonics are weighted at ``ν + m ω_s``, not at ``ν``.

Functions
---------
:func:`hold_gramians` (the Gramians of a plant at ``Ts``), :func:`alias_factor` (γ on a grid),
:func:`alias_sum` (the closed-form sum ``Σ_m (G_a h)(G_b h)^*``), :func:`truncated_alias_sum` (the
brute-force ``Σ_{|m|≤M}``, for checks), :func:`zoh_factor` (``h``); :class:`AntiAliasFilter` and
:func:`filter_outputs` (an analog Butterworth low-pass in front of the samplers, in series with a
plant's measurement outputs).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from synth.exceptions import DimensionError, ParameterError
from synth.lti.plant import ssdata

__all__ = [
    "HoldGramians",
    "hold_gramians",
    "zoh_factor",
    "alias_sum",
    "alias_factor",
    "truncated_alias_sum",
    "AntiAliasFilter",
    "filter_outputs",
]


@dataclass(frozen=True)
class HoldGramians:
    """Intersample Gramians of a held-input plant over one sample (see the module docstring).

    Attributes
    ----------
    Ts : float
        Sample time, s.
    Phi : numpy.ndarray
        ``(n, n)`` state transition over ``Ts``.
    Gamma : numpy.ndarray
        ``(n,)`` held-input response over ``Ts``.
    pairs : tuple of (int, int)
        Output index pairs ``(a, b)``; ``L[i]`` belongs to ``pairs[i]``.
    L : numpy.ndarray
        ``(len(pairs), n + 1, n + 1)`` Gramians ``L_ba = ∫_0^Ts E^T c_b^T c_a E dτ``, units of the outputs
        squared (per unit input squared) times s.
    C : numpy.ndarray
        ``(p, n)`` output matrix; ``D`` ``(p,)`` feedthrough of the input.
    D : numpy.ndarray
    A : numpy.ndarray
        ``(n, n)`` continuous dynamics; ``B`` ``(n,)`` input column.
    B : numpy.ndarray
    """

    Ts: float
    Phi: np.ndarray
    Gamma: np.ndarray
    pairs: tuple[tuple[int, int], ...]
    L: np.ndarray
    C: np.ndarray
    D: np.ndarray
    A: np.ndarray
    B: np.ndarray


def _as_plant(sys: control.StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    if not isinstance(sys, control.StateSpace):
        raise ParameterError(f"sys must be a control.StateSpace, got {type(sys).__name__}")
    if not sys.isctime(strict=True):
        raise ParameterError(f"sys must be continuous-time (dt = 0), got dt = {sys.dt}")
    if sys.ninputs != 1:
        raise DimensionError(f"sys must have one (held) input, got {sys.ninputs} inputs")
    A, B, C, D = ssdata(sys)
    return A, B[:, 0], C, D[:, 0]


def hold_gramians(sys: control.StateSpace, Ts: float,
                  pairs: Sequence[tuple[int, int]] | None = None) -> HoldGramians:
    """Intersample Gramians of `sys` under a zero-order hold at `Ts` (Van Loan, exact).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous plant from the held input (one input) to the outputs.  Weighting filters of an
        output must be in series inside `sys`.
    Ts : float
        Hold period, s (> 0).
    pairs : sequence of (int, int), optional
        Output pairs ``(a, b)`` whose cross power is needed (default: every ``(a, a)``).

    Returns
    -------
    HoldGramians

    Raises
    ------
    ParameterError
        If `Ts` is not a positive finite time, `sys` is not continuous, or a pair index is out of range.
    DimensionError
        If `sys` has more than one input.
    """
    A, B, C, D = _as_plant(sys)
    Ts = float(Ts)
    if not (np.isfinite(Ts) and Ts > 0):
        raise ParameterError(f"Ts must be a positive finite time, got {Ts}")
    n, p = A.shape[0], C.shape[0]
    if pairs is None:
        pairs = [(a, a) for a in range(p)]
    pairs = tuple((int(a), int(b)) for a, b in pairs)
    for a, b in pairs:
        if not (0 <= a < p and 0 <= b < p):
            raise ParameterError(f"pairs must index the {p} outputs of sys (0..{p - 1}), got {(a, b)}")
    m = n + 1
    Abar = np.zeros((m, m))
    Abar[:n, :n], Abar[:n, n] = A, B
    Cbar = np.hstack([C, D[:, None]])  # (p, m)
    E = sla.expm(Abar * Ts)
    Phi, Gam = E[:n, :n], E[:n, n]
    L = np.empty((len(pairs), m, m))
    Z = np.zeros((2 * m, 2 * m))
    Z[:m, :m], Z[m:, m:] = -Abar.T * Ts, Abar * Ts
    for i, (a, b) in enumerate(pairs):
        Q = np.outer(Cbar[b], Cbar[a])
        Z[:m, m:] = Q * Ts
        F = sla.expm(Z)
        L[i] = F[m:, m:].T @ F[:m, m:]  # ∫_0^Ts e^{Ā'τ} Q e^{Āτ} dτ (Van Loan 1978)
    return HoldGramians(Ts=Ts, Phi=Phi, Gamma=Gam, pairs=pairs, L=L, C=C, D=D, A=A, B=B)


def zoh_factor(omega: np.ndarray, Ts: float) -> np.ndarray:
    """Dimensionless zero-order hold ``h(ω) = (1 - e^{-jωTs})/(jωTs)`` (``h(0) = 1``)."""
    x = np.asarray(omega, dtype=float) * float(Ts)
    small = np.abs(x) < 1e-8
    xs = np.where(small, 1.0, x)
    return np.where(small, 1.0 - 0.5j * x, (1.0 - np.exp(-1j * xs)) / (1j * xs))


def _v(g: HoldGramians, omega: np.ndarray) -> np.ndarray:
    n = g.Phi.shape[0]
    z = np.exp(1j * np.asarray(omega, dtype=float) * g.Ts)
    M = z[:, None, None] * np.eye(n)[None] - g.Phi[None]
    x = np.linalg.solve(M, np.broadcast_to(g.Gamma.astype(complex), (z.size, n))[..., None])[..., 0]
    return np.concatenate([x, np.ones((z.size, 1), dtype=complex)], axis=1)  # (N, n+1)


def alias_sum(g: HoldGramians, omega: np.ndarray) -> np.ndarray:
    """Closed form of ``Σ_{m∈ℤ} G_a h (G_b h)^*`` at ``ν + m ω_s`` for every pair, shape ``(N, len(pairs))``.

    ``= (1/Ts) v^H L_ba v`` (module docstring): the time-averaged cross power of the outputs for the
    held sample sequence ``e^{jν k Ts}``.  Exact (no truncation).
    """
    v = _v(g, omega)
    return np.einsum("ni,kij,nj->nk", v.conj(), g.L, v) / g.Ts


def _fundamental(g: HoldGramians, omega: np.ndarray) -> np.ndarray:
    """``G(jω) h(ω)`` for every output, shape ``(N, p)``."""
    omega = np.asarray(omega, dtype=float)
    n = g.A.shape[0]
    M = 1j * omega[:, None, None] * np.eye(n)[None] - g.A[None]
    x = np.linalg.solve(M, np.broadcast_to(g.B.astype(complex), (omega.size, n))[..., None])[..., 0]
    G = x @ g.C.T + g.D[None, :]
    return G * zoh_factor(omega, g.Ts)[:, None]


def alias_factor(g: HoldGramians, omega: np.ndarray) -> np.ndarray:
    """``γ_ab(ν)``: the alias power the fundamental-only model leaves out, shape ``(N, len(pairs))``.

    ``γ_ab = Σ_{m≠0} G_a h (G_b h)^*(ν + m ω_s) = alias_sum - G_a h (G_b h)^*``, per unit applied
    sample amplitude squared.  Diagonal pairs are real and ``≥ 0``: their tiny negative rounding
    residue (the difference of two nearly equal numbers where the harmonics are negligible) is set to 0.
    Multiply by ``|β(ν)|²`` (the applied sample sequence per disturbance component) and by the
    disturbance spectrum, and add to the fundamental-only power (module docstring).
    """
    omega = np.asarray(omega, dtype=float)
    F = _fundamental(g, omega)
    out = alias_sum(g, omega)
    for i, (a, b) in enumerate(g.pairs):
        out[:, i] -= F[:, a] * np.conj(F[:, b])
        if a == b:
            out[:, i] = np.maximum(out[:, i].real, 0.0)
    return out


def truncated_alias_sum(sys: control.StateSpace, Ts: float, omega: np.ndarray, harmonics: int,
                        pairs: Sequence[tuple[int, int]] | None = None) -> np.ndarray:
    """Brute-force ``Σ_{|m| ≤ harmonics} G_a h (G_b h)^*(ν + m ω_s)``, shape ``(N, len(pairs))``.

    An independent check of :func:`alias_sum` (direct frequency responses, no Gramian); the sum
    converges as ``harmonics`` grows (the terms fall at least as ``m^-2``).
    """
    A, B, C, D = _as_plant(sys)
    if isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer)) or harmonics < 0:
        raise ParameterError(f"harmonics must be an integer >= 0, got {harmonics!r}")
    p = C.shape[0]
    pairs = tuple((a, a) for a in range(p)) if pairs is None else tuple(pairs)
    ws = 2.0 * np.pi / float(Ts)
    omega = np.asarray(omega, dtype=float)
    n = A.shape[0]
    out = np.zeros((omega.size, len(pairs)), dtype=complex)
    for m in range(-harmonics, harmonics + 1):
        w = omega + m * ws
        M = 1j * w[:, None, None] * np.eye(n)[None] - A[None]
        x = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (w.size, n))[..., None])[..., 0]
        F = (x @ C.T + D[None, :]) * zoh_factor(w, Ts)[:, None]
        for i, (a, b) in enumerate(pairs):
            out[:, i] += F[:, a] * np.conj(F[:, b])
    return out


# ============================================================================================
# analog anti-alias filters in front of the samplers
# ============================================================================================
@dataclass(frozen=True)
class AntiAliasFilter:
    """Analog Butterworth low-pass in front of each sampler (unit DC gain, its phase lag included).

    Attributes
    ----------
    order : int
        Filter order, 1..8.
    corner_hz : float
        -3 dB corner frequency, Hz (> 0).
    """

    order: int
    corner_hz: float

    def __post_init__(self) -> None:
        if isinstance(self.order, bool) or not isinstance(self.order, (int, np.integer)) or not 1 <= self.order <= 8:
            raise ParameterError(f"anti_alias.order must be an integer in 1..8, got {self.order!r}")
        c = self.corner_hz
        if isinstance(c, bool) or not isinstance(c, (int, float, np.floating)) or not (np.isfinite(c) and c > 0):
            raise ParameterError(f"anti_alias.corner_hz must be a positive finite frequency in Hz, got {c!r}")

    def system(self) -> control.StateSpace:
        """The filter as a continuous ``StateSpace`` (one input, one output)."""
        import scipy.signal

        num, den = scipy.signal.butter(int(self.order), 2.0 * np.pi * float(self.corner_hz), analog=True)
        return control.ss(control.tf(num, den))


def filter_outputs(G: control.StateSpace, filt: AntiAliasFilter, outputs: Sequence[str]) -> control.StateSpace:
    """`G` with the named outputs passed through `filt` (same names; the filter states appended).

    ``x_f' = A_f x_f + B_f (C_i x + D_i u)``, ``y_i = C_f x_f + D_f (C_i x + D_i u)`` per output.

    Raises
    ------
    ParameterError
        If `G` is not continuous or an output name is unknown.
    """
    if not isinstance(G, control.StateSpace) or not G.isctime(strict=True):
        raise ParameterError("G must be a continuous control.StateSpace")
    names = list(G.output_labels)
    unknown = [o for o in outputs if o not in names]
    if unknown:
        raise ParameterError(f"outputs {unknown} are not outputs of G; outputs are {names}")
    F = filt.system()
    Af, Bf, Cf, Df = ssdata(F)
    A, B, C, D = ssdata(G)
    n, k = A.shape[0], Af.shape[0]
    blocks_A = [A]
    rows_A, rows_B = [], []
    C2, D2 = C.copy(), D.copy()
    for j, o in enumerate(outputs):
        i = names.index(o)
        top = np.zeros((k, n + k * len(outputs)))
        top[:, :n] = Bf @ C[i : i + 1]
        top[:, n + j * k : n + (j + 1) * k] = Af
        rows_A.append(top)
        rows_B.append(Bf @ D[i : i + 1])
    N = n + k * len(outputs)
    Abig = np.zeros((N, N))
    Abig[:n, :n] = A
    for j, r in enumerate(rows_A):
        Abig[n + j * k : n + (j + 1) * k] = r
    Bbig = np.vstack([B, *rows_B])
    Cbig = np.hstack([C2, np.zeros((C.shape[0], k * len(outputs)))])
    for j, o in enumerate(outputs):
        i = names.index(o)
        Cbig[i] = 0.0
        Cbig[i, :n] = Df[0, 0] * C[i]
        Cbig[i, n + j * k : n + (j + 1) * k] = Cf[0]
        D2[i] = Df[0, 0] * D[i]
    states = [*G.state_labels, *[f"aa_{o}_{q}" for o in outputs for q in range(k)]]
    return control.ss(Abig, Bbig, Cbig, D2, inputs=list(G.input_labels), outputs=names, states=states,
                      name=G.name)
