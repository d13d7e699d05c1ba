"""Convex Youla refinement of a stabilizing controller: every objective exact for the closed loop.

The LMIs of :mod:`synth.synthesis.lmi` share one Lyapunov matrix among all objectives, so the
bounds of a mixed problem (e.g. min H2 s.t. H∞ ≤ b) are upper bounds, often far above the values
the controller achieves.  Around a stabilizing controller ``K0`` every stabilizing controller is

    u = K0 y + v,   v = Q e,   e = y − H_yv v,

with ``H_yv`` the nominal closed-loop map from ``v`` (added to ``u``) to ``y`` and ``Q`` any stable
system (Youla parametrization relative to the nominal loop).  Then ``e = T_yw w`` does not depend
on ``Q`` and the closed loop is affine in ``Q``:

    T(Q) = T_zw + T_zv Q T_yw.

``Q`` is restricted to a finite basis with fixed real poles: per measurement ``j`` the orthonormal
Takenaka–Malmquist functions ``q_k = φ_k`` (``k = 1..m``) and a feedthrough, ``Q = Θ₀ + Σ_k Θ_k q_k(s)``
(``Θ_k`` of size ``nu × ny``).  Since ``q_k`` is scalar, ``T_zv Q T_yw = Σ_ij Σ_k Θ_k,ij q_k T_zv[:, i] T_yw[j, :]``
has a realization whose ``A`` and ``B`` do not depend on ``Θ`` and whose ``C`` and ``D`` are affine in
``Θ`` (states: the nominal loop, one copy of it per pair ``(i, j)`` and the output filters).  On that
realization every objective is an exact convex function of ``Θ`` with its own certificate:

- H2: ``‖C(Θ) L‖_F`` with ``L Lᵀ`` the controllability Gramian (fixed: ``A``, ``B`` do not move), a
  second-order cone; ``D(Θ) = 0`` as an equality;
- generalized H2: ``σ_max(C(Θ) L)`` (or the largest row norm per output);
- H∞: the KYP lemma with a Lyapunov matrix of its own, ``[[AᵀX + XA, XB, C(Θ)ᵀ], [BᵀX, −γI, D(Θ)ᵀ],
  [C(Θ), D(Θ), −γI]] ⪯ 0`` (``A`` Hurwitz, so feasibility means ``‖T‖∞ ≤ γ``), on realizations of at
  most :data:`YOULA_KYP_MAX_STATES` controllable states; on larger ones (the truck: 300+ states, where the
  KYP LMI's N² variables are out of reach) the **frequency form with exact cuts**:
  ``σ_max(T(jω; Θ)) ≤ γ`` at the frequencies of a set ``Ω`` (second-order cones, or small LMIs for
  matrix channels; ``T(jω; Θ)`` is affine in Θ and evaluated exactly from the nominal loop and the
  scalar basis functions, without the large realization), then the certified H∞ norm of the step's
  realization at the optimal Θ; where it exceeds the level, the local maxima of ``σ_max`` above it
  (imaginary-axis eigenvalues of the Hamiltonian) join ``Ω`` and the step is re-solved (Kelley's
  cutting planes for the semi-infinite constraint).  The relaxed optimum on ``Ω`` is a lower bound of the
  step's exact optimum; the claim is always the certified value of the returned loop, never the grid's.

So the claimed bound of each objective is its value on the loop up to the solver tolerance, and
``Θ = 0`` (the controller ``K0``) is feasible: a step never worsens the cost.  The attaining
controller ``K = K0 + (I + Q H_yv)⁻¹ Q`` has order ``2 n_K0 + n + ny·m``; :func:`youla_refine`
iterates (the next step around the previous controller) while the cost improves, keeping the order
within ``max_order`` by stopping before it would exceed it.

Reference: Boyd & Barratt, *Linear Controller Design: Limits of Performance* (1991), ch. 7 and 15;
Hindi, Hassibi, Boyd, "Multiobjective H2/H∞-optimal control via finite dimensional
Q-parametrization and linear matrix inequalities", ACC 1998.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import control
import cvxpy as cp
import numpy as np
import scipy.linalg as sla

from synth.exceptions import ParameterError, SolverError
from synth.lti.plant import GeneralizedPlant, resolve_signals
from synth.synthesis.objectives import ChannelObjective, GenH2, H2, Hinf
from synth.youla.basis import OrthonormalBasis

__all__ = ["HINF_CUT_ROUNDS", "HINF_CUT_RTOL", "HINF_GRID_PER_DECADE", "YOULA_BOUND_MARGIN", "YOULA_KYP_MAX_STATES",
           "YOULA_MAX_STATES", "YOULA_POLES", "YOULA_SOLVER_OPTIONS", "YoulaStep", "YoulaResult", "youla_basis_poles", "youla_controller", "youla_step",
           "youla_refine"]

#: number of basis poles per measurement of the Youla parameter
YOULA_POLES = 6
#: solver options of the Youla step (merged under the caller's): Clarabel's equilibration made the
#: KYP LMI fail or end inaccurate on SGC 1997 Ex. 7 (b = 15: solver error; without it: optimal, the
#: claimed H∞ bound 15.0000 against 14.99999 verified)
YOULA_SOLVER_OPTIONS: dict[str, dict[str, Any]] = {
    "CLARABEL": {"equilibrate_enable": False, "tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8,
                 "max_iter": 300},
}
#: steps after the first are not taken when their realization would exceed this many states
#: (measured on the 29-state truck: the second step's 748-state Lyapunov solves took ~20 s of 25 s
#: and gained < 0.4 %; on the 16-state truck its 488 states take ~1 s)
YOULA_MAX_STATES = 600
#: Clarabel options of the retries after a failed step (static regularization 1e-6 solved SGC 1997
#: Ex. 7 at b = 16.05 where the default 1e-8 failed with 6 poles)
_RETRY = {"static_regularization_constant": 1e-6}
#: relative design margin of the bounds in the Youla step (the verified value may exceed the
#: claimed one by the solver tolerance; the margin keeps it below the required bound)
YOULA_BOUND_MARGIN = 1e-4
#: strictness margin of the KYP LMI
KYP_EPS = 1e-8
#: largest controllable realization (states) of an H∞ channel whose Youla step uses the KYP LMI; above it
#: the frequency form with exact cuts (docs/synthesis.md "H∞ in the Youla step": measured on SGC 1997
#: Ex. 7 and the truck)
YOULA_KYP_MAX_STATES = 60
#: points per decade of the frequency form's initial log grid (over the loop's and the basis' poles,
#: a decade beyond each end), besides ω = 0, ω = ∞ (the feedthrough) and the lightly damped poles
HINF_GRID_PER_DECADE = 12
#: rounds of cuts of the frequency form: a step whose certified H∞ norm still exceeds its level after
#: them is returned with that (exact) claim, and :func:`youla_refine` refuses it if a bound is broken
HINF_CUT_ROUNDS = 12
#: relative excess of the certified norm over the level of the frequency form that ends the cuts
#: (a minimized H∞ objective: over the relaxed γ; a bounded one: over its bound, then times
#: 1 + :data:`YOULA_BOUND_MARGIN` as in the step's acceptance)
HINF_CUT_RTOL = 1e-4
#: states whose controllability Gramian eigenvalue is below this times the largest are dropped
#: from the H∞ realization (uncontrollable up to rounding; the result is verified independently)
CONTROLLABLE_RTOL = 1e-11


@dataclass(frozen=True)
class YoulaStep:
    """One convex Youla step.

    Attributes
    ----------
    controller : control.StateSpace
        ``K0 + (I + Q H_yv)⁻¹ Q`` (inputs ``P.y``, outputs ``P.u``).
    claimed : tuple of float
        Value of each channel objective on the step's own realization of ``T(Q)`` at the optimal
        ``Θ`` (H∞ by AB13DD, H2 / generalized H2 by its Gramian); the convex program's certificate
        ``γ`` is at least this (an active bound: equal up to the solver tolerance).
    cost : float
        ``Σ weightᵢ · claimedᵢ``.
    start_cost : float
        The same cost of ``K0`` (Θ = 0) on the same realization.
    start_values : tuple of float
        Each objective's value for ``K0`` (Θ = 0); a start above a bound is infeasible.
    poles : tuple of float
        Basis poles ``p_k`` (rad/s).
    status : str
        cvxpy status.
    solve_time : float
        Wall time of the conic solve (s).
    setup_time : float
        Time to form the realizations and the problem (s).
    states : int
        Largest realization order of a channel (the size of the H∞ Lyapunov matrices).
    hinf_form : str
        ``"kyp"``, ``"frequency"`` or ``""`` (no H∞ objective).
    frequencies : int
        Frequencies of the frequency form at its last solve (0 otherwise).
    cut_rounds : int
        Solves of the frequency form (1: the initial grid sufficed).
    relaxed_cost : float
        The last solve's optimal cost (frequency form: a lower bound of the step's exact optimum on
        its basis, up to the solver tolerance; ``nan`` otherwise).
    """

    controller: control.StateSpace
    claimed: tuple[float, ...]
    cost: float
    start_cost: float
    start_values: tuple[float, ...]
    poles: tuple[float, ...]
    status: str
    solve_time: float
    setup_time: float
    states: int
    hinf_form: str = ""
    frequencies: int = 0
    cut_rounds: int = 0
    relaxed_cost: float = math.nan


@dataclass(frozen=True)
class YoulaResult:
    """Outcome of :func:`youla_refine`.

    Attributes
    ----------
    controller : control.StateSpace
        The controller of the last accepted step (K0 itself when no step helped).
    claimed : tuple of float
        Bounds of the last accepted step (empty when no step was accepted).
    cost : float
        Its cost (``nan`` when no step was accepted).
    steps : tuple of YoulaStep
        Every step taken, accepted or not.
    events : tuple of str
        What happened, in order.
    """

    controller: control.StateSpace
    claimed: tuple[float, ...]
    cost: float
    steps: tuple[YoulaStep, ...]
    events: tuple[str, ...]

    @property
    def accepted(self) -> bool:
        """Whether at least one step improved on K0."""
        return bool(self.claimed)

    @property
    def order(self) -> int:
        """Order of the returned controller."""
        return int(self.controller.nstates)


def _extended_loop(P: GeneralizedPlant, K0: control.StateSpace) -> tuple[np.ndarray, ...]:
    """State matrices of the nominal loop with inputs ``[w, v]`` (v added to u), outputs ``[z, y]``."""
    n, nw, nu, nz, ny = P.nx, P.nw, P.nu, P.nz, P.ny
    Pe = GeneralizedPlant.from_matrices(
        P.A, np.hstack([P.B1, P.B2]), P.B2, np.vstack([P.C1, P.C2]), P.C2,
        np.block([[P.D11, P.D12], [P.D21, P.D22]]), np.vstack([P.D12, P.D22]), np.hstack([P.D21, P.D22]), P.D22,
        w=[f"w{i}" for i in range(nw + nu)], u=list(P.u), z=[f"z{i}" for i in range(nz + ny)], y=list(P.y),
    )
    K = control.ss(K0.A, K0.B, K0.C, K0.D, inputs=list(P.y), outputs=list(P.u))
    cl = Pe.lft(K)
    return tuple(np.asarray(M, dtype=float) for M in (cl.A, cl.B, cl.C, cl.D)) + (n,)


def youla_basis_poles(loop_poles: np.ndarray, m: int, plant_radius: float) -> tuple[float, ...]:
    """Basis poles: ``m`` values spread geometrically over the nominal loop's pole magnitudes.

    Parameters
    ----------
    loop_poles : ndarray
        Poles of the nominal closed loop.
    m : int
        Number of poles (>= 1).
    plant_radius : float
        Spectral radius of the plant (rad/s); the poles stay within ``[1e-3, 10]`` times it.

    Returns
    -------
    tuple of float
        Positive pole magnitudes ``p_k`` (rad/s), ascending.
    """
    if m < 1:
        raise ParameterError(f"m must be >= 1 basis poles, got {m}")
    mags = np.abs(np.asarray(loop_poles)) if np.size(loop_poles) else np.array([plant_radius])
    cap = max(plant_radius, 1e-9)
    mags = np.clip(mags, 1e-3 * cap, 10 * cap)
    lo, hi = float(np.min(mags)), float(np.max(mags))
    if m == 1:
        return (math.sqrt(lo * hi),)
    if hi < 4 * lo:
        lo, hi = lo / 2, hi * 2
    return tuple(float(p) for p in np.geomspace(lo, hi, m))


def _tm_basis(poles: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """``(A_b, b)`` whose states are the Takenaka–Malmquist functions of real poles ``p_k``.

    ``φ_k(s) = √(2p_k)/(s + p_k) · Π_{i<k} (p_i − s)/(s + p_i)``: orthonormal in H2, so the
    controllability Gramian of ``(A_b, b)`` is the identity.
    """
    # the one Takenaka–Malmquist realization of the toolkit (synth.youla.basis, all-pass factors
    # (p_i - s)/(s + p_i): the sign of φ_k is immaterial here, Θ_k is free), in coordinates x_k = φ_k e
    A, B, C = OrthonormalBasis(tuple(float(x) for x in poles)).state_space()
    c = np.diag(C)
    return (c[:, None] * A) / c[None, :], c * B[:, 0]


def _q_system(theta0: np.ndarray, thetas: np.ndarray, poles: Sequence[float]) -> control.StateSpace:
    """``Q = Θ₀ + Σ_k Θ_k φ_k(s)`` (Takenaka–Malmquist φ_k) as a state space (states ordered (j, k))."""
    nu, ny = theta0.shape
    m = len(poles)
    Ab, bb = _tm_basis(poles)
    Aq = np.kron(np.eye(ny), Ab)
    Bq = np.kron(np.eye(ny), bb[:, None])
    Cq = np.zeros((nu, ny * m))
    for j in range(ny):
        for k in range(m):
            Cq[:, j * m + k] = thetas[k][:, j]
    return control.ss(Aq, Bq, Cq, theta0)


def youla_controller(P: GeneralizedPlant, K0: control.StateSpace, theta0: np.ndarray, thetas: np.ndarray,
                     poles: Sequence[float]) -> control.StateSpace:
    """The controller ``K0 + (I + Q H_yv)⁻¹ Q`` of a Youla parameter (u = K y).

    Parameters
    ----------
    P : GeneralizedPlant
    K0 : control.StateSpace
        Stabilizing controller, ``u = K0 y``.
    theta0 : ndarray, shape (nu, ny)
    thetas : ndarray, shape (m, nu, ny)
    poles : sequence of float
        Basis poles ``p_k`` (rad/s).

    Returns
    -------
    control.StateSpace
        Order ``n_K0 + (n + n_K0) + ny·m``.
    """
    A, B, C, D, _n = _extended_loop(P, K0)
    nw, nz = P.nw, P.nz
    H = control.ss(A, B[:, nw:], C[nz:, :], D[nz:, nw:])  # v → y of the nominal loop
    Q = _q_system(np.asarray(theta0, float), np.asarray(thetas, float), poles)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        Kq = control.feedback(Q, H, sign=-1)  # (I + Q H)⁻¹ Q
        K = control.parallel(control.ss(K0.A, K0.B, K0.C, K0.D), Kq)
    return control.ss(K.A, K.B, K.C, K.D, inputs=list(P.y), outputs=list(P.u), name="K")


@dataclass(frozen=True)
class _Affine:
    """Realization ``(A, B, C0 + Σ θ_r C_r, D0 + Σ θ_r D_r)`` of one channel of ``T(Q)``."""

    A: np.ndarray
    B: np.ndarray
    C0: np.ndarray
    D0: np.ndarray
    Cr: np.ndarray  # (R, nz, N)
    Dr: np.ndarray  # (R, nz, nw)


def _affine_channel(loop: tuple[np.ndarray, ...], P: GeneralizedPlant, wi, zi, poles) -> _Affine:
    A, B, C, D, _n = loop
    nw, nu, nz, ny = P.nw, P.nu, P.nz, P.ny
    wl, zl = list(wi), list(zi)
    nc = A.shape[0]
    Bw, Bv = B[:, wl], B[:, nw:]
    Cz, Cy = C[zl, :], C[nz:, :]
    Dzw, Dzv = D[np.ix_(zl, wl)], D[np.ix_(zl, list(range(nw, nw + nu)))]
    Dyw = D[np.ix_(list(range(nz, nz + ny)), wl)]
    m, mz, mw = len(poles), len(zl), len(wl)
    pairs = [(i, j) for i in range(nu) for j in range(ny)]
    npair = len(pairs)
    N = nc * (1 + npair) + npair * m * mz
    Ab = np.zeros((N, N))
    Bb = np.zeros((N, mw))
    Ab[:nc, :nc] = A
    Bb[:nc] = Bw
    R = npair * (m + 1)
    Cr = np.zeros((R, mz, N))
    Dr = np.zeros((R, mz, mw))
    fbase = nc * (1 + npair)
    for q, (i, j) in enumerate(pairs):
        s = slice(nc * (1 + q), nc * (2 + q))
        # copy of the loop driven by e_j = Cy[j] x_a + Dyw[j] w through input v_i
        Ab[s, s] = A
        Ab[s, :nc] = np.outer(Bv[:, i], Cy[j])
        Bb[s] = np.outer(Bv[:, i], Dyw[j])
        # s_ij = Cz x_ij + Dzv[:, i] e_j
        Cs = np.zeros((mz, N))
        Cs[:, s] = Cz
        Cs[:, :nc] += np.outer(Dzv[:, i], Cy[j])
        Ds = np.outer(Dzv[:, i], Dyw[j])
        r0 = q * (m + 1)
        Cr[r0], Dr[r0] = Cs, Ds
        # output filters: ξ = (A_tm ⊗ I_mz) ξ + (b_tm ⊗ I_mz) s_ij, state block k is φ_k s_ij
        Atm, btm = _tm_basis(poles)
        f = slice(fbase + q * m * mz, fbase + (q + 1) * m * mz)
        Ab[f, f] = np.kron(Atm, np.eye(mz))
        Ab[f, :] += np.kron(btm[:, None], Cs)
        Bb[f] += np.kron(btm[:, None], Ds)
        for k in range(m):
            fk = slice(fbase + (q * m + k) * mz, fbase + (q * m + k + 1) * mz)
            Cr[r0 + 1 + k][:, fk] = np.eye(mz)
    C0 = np.zeros((mz, N))
    C0[:, :nc] = Cz
    return _Affine(Ab, Bb, C0, Dzw, Cr, Dr)


def _theta_split(th: np.ndarray, nu: int, ny: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """``(Θ₀, Θ)`` of shapes ``(nu, ny)`` and ``(m, nu, ny)`` from the parameter vector of the step."""
    theta0 = np.zeros((nu, ny))
    thetas = np.zeros((m, nu, ny))
    for r, (k, i, j) in enumerate(_theta_index(nu, ny, m)):
        if k == 0:
            theta0[i, j] = th[r]
        else:
            thetas[k - 1, i, j] = th[r]
    return theta0, thetas


def _theta_index(nu: int, ny: int, m: int) -> list[tuple[int, int, int]]:
    """(k, i, j) of each scalar parameter r in the order of :func:`_affine_channel` (k = 0: Θ₀)."""
    return [(k, i, j) for i in range(nu) for j in range(ny) for k in range(m + 1)]


def _output_gram_factor(af: _Affine) -> tuple[np.ndarray, np.ndarray]:
    """Factors ``(F0, Fr)`` with ``C(θ) W C(θ)ᵀ = (F0 + Σ θ_r Fr_r)(F0 + Σ θ_r Fr_r)ᵀ`` exactly.

    ``W`` is the controllability Gramian of ``(A, B)``.  With ``U = [C0; C1; …; C_R]`` stacked and
    ``U W Uᵀ = F Fᵀ`` (a small eigendecomposition of size ``(R + 1)·nz``), ``C(θ) W C(θ)ᵀ =
    E(θ) F Fᵀ E(θ)ᵀ`` for ``E(θ) = [1, θ] ⊗ I``: every norm that depends on ``C W Cᵀ`` (H2,
    generalized H2) is a norm of ``E(θ) F``, affine in θ, without factoring the large ``W``.
    """
    W = sla.solve_continuous_lyapunov(af.A, -af.B @ af.B.T)
    W = 0.5 * (W + W.T)
    U = np.concatenate([af.C0[None], af.Cr], axis=0)  # (R + 1, nz, N)
    R1, nz, N = U.shape
    Uf = U.reshape(R1 * nz, N)
    G = Uf @ W @ Uf.T
    lam, V = np.linalg.eigh(0.5 * (G + G.T))
    keep = lam > 1e-15 * max(float(lam[-1]), 1e-300)
    F = (V[:, keep] * np.sqrt(lam[keep])[None, :]).reshape(R1, nz, -1)
    return F[0], F[1:]


def _controllable_basis(A: np.ndarray, B: np.ndarray, rtol: float = CONTROLLABLE_RTOL) -> np.ndarray:
    """Orthonormal basis of the controllable subspace: Gramian eigenvectors above ``rtol·λ_max``."""
    _, (tb, _) = sla.matrix_balance(A, permute=False, separate=True)
    ti = 1.0 / tb
    Ab = ti[:, None] * A * tb[None, :]
    W = sla.solve_continuous_lyapunov(Ab, -(ti[:, None] * B) @ (ti[:, None] * B).T)
    lam, V = np.linalg.eigh(0.5 * (W + W.T))
    keep = lam > rtol * max(float(lam[-1]), 1e-300)
    # back to the original coordinates and orthonormalize there
    Q, _ = np.linalg.qr(tb[:, None] * V[:, keep])
    return Q



def _channel_response(loop: tuple[np.ndarray, ...], P: GeneralizedPlant, wi, zi, poles: Sequence[float],
                      omegas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``T(jω; θ) = T0(ω) + Σ_r θ_r T_r(ω)`` of the channel of :func:`_affine_channel`, at each ``ω``.

    Computed from the nominal loop (its order, not the channel realization's) and the scalar basis
    functions: ``T0 = T_zw``, ``T_r = φ_k(jω) T_zv[:, i] T_yw[j, :]`` (``φ_0 = 1``), ``r`` in the order of
    :func:`_theta_index`.  Returns ``T0`` of shape ``(F, mz, mw)`` and ``T_r`` of shape ``(F, R, mz, mw)``.
    """
    A, B, C, D, _n = loop
    nw, nu, nz = P.nw, P.nu, P.nz
    wl, zl = list(wi), list(zi)
    m = len(poles)
    Atm, btm = _tm_basis(poles)
    nc = A.shape[0]
    F = len(omegas)
    pairs = [(i, j) for i in range(nu) for j in range(P.ny)]
    T0 = np.empty((F, len(zl), len(wl)), complex)
    Tr = np.empty((F, len(pairs) * (m + 1), len(zl), len(wl)), complex)
    for f, w in enumerate(omegas):
        L = C @ np.linalg.solve(1j * w * np.eye(nc) - A, B) + D if nc else D.astype(complex)
        phi = np.concatenate([[1.0], np.linalg.solve(1j * w * np.eye(m) - Atm, btm)])
        T0[f] = L[np.ix_(zl, wl)]
        for q, (i, j) in enumerate(pairs):
            base = np.outer(L[zl, nw + i], L[nz + j, wl])
            Tr[f, q * (m + 1):(q + 1) * (m + 1)] = phi[:, None, None] * base[None]
    return T0, Tr


def _cascade(loop: tuple[np.ndarray, ...], P: GeneralizedPlant, wi, zi, Q: control.StateSpace | None
             ) -> tuple[np.ndarray, ...]:
    """A realization of ``T_zw + T_zv Q T_yw`` of order ``2 n_loop + n_Q`` (``n_loop`` for ``Q = None``).

    The nominal loop driven by ``w`` gives ``z₀`` and ``e = T_yw w``; ``Q`` maps ``e`` to ``v``; a second
    copy of the loop driven by ``v`` alone gives ``T_zv v``.  The same transfer function as
    :func:`_affine_channel`'s realization at Θ (whose ``A`` is fixed: one loop copy per (u, y) pair), with
    far fewer states: 88 instead of 208 on the 16-state truck, where the certified H∞ norm's cost (~N³)
    dominated the step.  Used for the claims and the cuts, at a fixed Θ.
    """
    A, B, C, D, _n = loop
    nw, nz = P.nw, P.nz
    wl, zl = list(wi), list(zi)
    Bw, Bv = B[:, wl], B[:, nw:]
    Cz, Cy = C[zl, :], C[nz:, :]
    Dzw, Dzv = D[np.ix_(zl, wl)], D[zl, nw:]
    Dyw = D[nz:, :][:, wl]
    nc = A.shape[0]
    if Q is None:
        return A, Bw, Cz, Dzw
    Aq, Bq, Cq, Dq = (np.asarray(M, dtype=float) for M in (Q.A, Q.B, Q.C, Q.D))
    nq = Aq.shape[0]
    Ac = np.zeros((2 * nc + nq, 2 * nc + nq))
    Ac[:nc, :nc] = A
    Ac[nc:nc + nq, :nc] = Bq @ Cy
    Ac[nc:nc + nq, nc:nc + nq] = Aq
    Ac[nc + nq:, :nc] = Bv @ Dq @ Cy
    Ac[nc + nq:, nc:nc + nq] = Bv @ Cq
    Ac[nc + nq:, nc + nq:] = A
    Bc = np.vstack([Bw, Bq @ Dyw, Bv @ Dq @ Dyw])
    Cc = np.hstack([Cz + Dzv @ Dq @ Cy, Dzv @ Cq, Cz])
    Dc = Dzw + Dzv @ Dq @ Dyw
    return Ac, Bc, Cc, Dc


def _faithful(Ab: np.ndarray, Bb: np.ndarray, C0: np.ndarray, Cr: np.ndarray, D0: np.ndarray, Dr: np.ndarray,
              loop: tuple[np.ndarray, ...], P: GeneralizedPlant, wi, zi, poles: Sequence[float],
              omegas: np.ndarray, rtol: float = 1e-6) -> bool:
    """Whether the projected realization ``(Ab, Bb, C0 + Σ θ_r Cr, D0 + Σ θ_r Dr)`` is the channel.

    A KYP certificate on it bounds the channel only if it is: ``Ab`` Hurwitz and, for ``T0`` and every
    ``T_r``, the frequency response on ``omegas`` equal to :func:`_channel_response`'s (from the nominal
    loop, exact) within ``rtol`` of the largest (1e-6: far below :data:`YOULA_BOUND_MARGIN`, which the
    claim on the full realization then checks; SGC 1997 Ex. 7: 3e-10 from the H2 start, 3.7e-7 from the
    LMI start, the Gramian's 1e-11 cut).  Measured on the 16-state truck (problems/fast.yaml):
    the Gramian-range projection of a 208-state channel kept 53 states with an eigenvalue at +3.25 and
    1 % errors below 1 rad/s; there the KYP LMI failed in Clarabel or certified another system.
    """
    if Ab.size and float(np.max(np.linalg.eigvals(Ab).real)) >= 0:
        return False
    sel = omegas[:: max(len(omegas) // 24, 1)]
    T0, Tr = _channel_response(loop, P, wi, zi, poles, sel)
    n = Ab.shape[0]
    for f, w in enumerate(sel):
        G = np.linalg.solve(1j * w * np.eye(n) - Ab, Bb)
        E0 = C0 @ G + D0 - T0[f]
        Er = np.einsum("rzn,nw->rzw", Cr, G) + Dr - Tr[f]
        scale = max(float(np.max(np.abs(T0[f]))), float(np.max(np.abs(Tr[f]))), 1e-300)
        if max(float(np.max(np.abs(E0))), float(np.max(np.abs(Er)))) > rtol * scale:
            return False
    return True


def _initial_frequencies(loop_poles: np.ndarray, poles: Sequence[float]) -> np.ndarray:
    """The frequency form's first set ``Ω``: ω = 0, a log grid of :data:`HINF_GRID_PER_DECADE` points per
    decade from a decade below the slowest to a decade above the fastest loop or basis pole, and the
    natural and damped frequencies of the loop's lightly damped poles (damping < 0.3)."""
    lp = np.asarray(loop_poles)
    mags = np.concatenate([np.abs(lp), np.asarray(poles, float)])
    mags = mags[mags > 0]
    lo, hi = (float(mags.min()) / 10.0, float(mags.max()) * 10.0) if mags.size else (1e-2, 1e2)
    n = max(int(math.ceil(HINF_GRID_PER_DECADE * math.log10(hi / lo))), 2)
    light = lp[(np.abs(lp) > 0) & (-lp.real < 0.3 * np.abs(lp))]
    extra = np.concatenate([np.abs(light), np.abs(light.imag)])
    return np.unique(np.concatenate([[0.0], np.geomspace(lo, hi, n), extra[extra > 0]]))


def _peaks_above(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, level: float) -> np.ndarray:
    """Frequencies of the local maxima of ``σ_max(C (jωI − A)⁻¹ B + D)`` above ``level`` (stable ``A``).

    The band where ``σ_max ≥ level`` is bounded by the imaginary-axis eigenvalues of the Hamiltonian of
    ``level`` (:func:`synth.lti.analysis._crossings`); in each interval between consecutive crossings whose
    midpoint is above the level, the maximum of ``σ_max`` on 9 geometric points, refined by golden-section
    search on its neighbours.  Empty when no frequency exceeds the level (or ``σ_max(D) ≥ level``: the
    band reaches ω = ∞, and the feedthrough constraint already holds it).
    """
    from synth.lti import analysis

    if D.size and float(np.linalg.norm(D, 2)) >= level:
        return np.zeros(0)
    w = analysis._crossings(A, B, C, D, level)
    w = np.concatenate([[0.0], w[w > 0]])
    sig = lambda x: float(analysis._sigma_max(A, B, C, D, np.array([x]))[0])  # noqa: E731
    out = []
    bands = list(zip(w[:-1], w[1:])) + [(w[-1], 10.0 * max(w[-1], 1e-6))]
    for a, b in bands:
        pts = np.geomspace(max(a, b * 1e-6), b, 9) if a == 0 else np.geomspace(a, b, 9)
        vals = np.array([sig(x) for x in pts])
        k = int(np.argmax(vals))
        if vals[k] <= level:
            continue
        lo, hi = pts[max(k - 1, 0)], pts[min(k + 1, len(pts) - 1)]
        g = (math.sqrt(5) - 1) / 2
        for _ in range(30):  # golden section on log ω
            x1 = math.exp(math.log(hi) - g * (math.log(hi) - math.log(lo)))
            x2 = math.exp(math.log(lo) + g * (math.log(hi) - math.log(lo)))
            if sig(x1) >= sig(x2):
                hi = x2
            else:
                lo = x1
        out.append(math.sqrt(lo * hi))
        out.append(float(pts[k]))
    return np.unique(np.array(out))


def youla_step(
    P: GeneralizedPlant,
    objectives: Sequence[ChannelObjective],
    K0: control.StateSpace,
    *,
    weights: Sequence[float] | None = None,
    bounds: Sequence[float | None] | None = None,
    poles: Sequence[float] | None = None,
    n_poles: int = YOULA_POLES,
    solver: str = "CLARABEL",
    solver_options: Mapping[str, Any] | None = None,
    hinf: str = "auto",
) -> YoulaStep:
    """One convex Youla step around ``K0``: minimize ``Σ wᵢ ‖Tᵢ(Q)‖`` s.t. ``‖Tᵢ(Q)‖ ≤ bᵢ``.

    Parameters
    ----------
    P : GeneralizedPlant
        The plant (``D22`` allowed).
    objectives : sequence of Hinf, H2, GenH2
        Channel objectives; weights and bounds default to theirs.
    K0 : control.StateSpace
        A stabilizing controller, ``u = K0 y``.
    weights, bounds : sequence, optional
        One entry per objective (bounds: None = unbounded).
    poles : sequence of float, optional
        Basis poles (rad/s); default :func:`youla_basis_poles` with ``n_poles``.
    n_poles : int
        Number of basis poles per measurement when ``poles`` is None.
    solver, solver_options
        cvxpy SDP solver and its options.
    hinf : {"auto", "kyp", "frequency"}
        Form of the H∞ constraints: the KYP LMI, or the frequency form with exact cuts (module
        docstring); ``"auto"``: the KYP LMI up to :data:`YOULA_KYP_MAX_STATES` controllable states.

    Returns
    -------
    YoulaStep

    Raises
    ------
    ParameterError
        For an unsupported objective, mismatched lengths or an unstable nominal loop.
    SolverError
        When the conic solver fails or reports the (always feasible) problem infeasible.
    """
    t0 = time.perf_counter()
    if hinf not in ("auto", "kyp", "frequency"):
        raise ParameterError(f"hinf must be 'auto', 'kyp' or 'frequency', got {hinf!r}")
    objectives = tuple(objectives)
    for o in objectives:
        if not isinstance(o, (H2, GenH2, Hinf)):
            raise ParameterError(f"objectives of a Youla step must be H2, GenH2 or Hinf, got {o!r}")
    W = [o.effective_weight for o in objectives] if weights is None else [float(x) for x in weights]
    Bd = [o.bound for o in objectives] if bounds is None else list(bounds)
    if len(W) != len(objectives) or len(Bd) != len(objectives):
        raise ParameterError(f"weights and bounds need one entry per objective ({len(objectives)}), got "
                             f"{len(W)} and {len(Bd)}")
    loop = _extended_loop(P, K0)
    Acl = loop[0]
    eig = np.linalg.eigvals(Acl) if Acl.size else np.zeros(0)
    if eig.size and np.max(eig.real) >= 0:
        raise ParameterError("K0 must stabilize the plant (rule: the Youla step is taken around a stabilizing "
                             f"controller), but the loop has spectral abscissa {np.max(eig.real):.4g}")
    rho = float(np.max(np.abs(np.linalg.eigvals(P.A)))) if P.nx else 1.0
    poles = tuple(float(p) for p in poles) if poles is not None else youla_basis_poles(eig, n_poles, rho)
    if any(not (math.isfinite(p) and p > 0) for p in poles):
        raise ParameterError(f"poles must be finite and > 0 (rad/s), got {poles}")
    nu, ny, m = P.nu, P.ny, len(poles)
    R = nu * ny * (m + 1)
    theta = cp.Variable(R, name="theta")
    gammas, cons, cost, start, states = [], [], 0.0, 0.0, 0
    eq_rows: list[np.ndarray] = []
    eq_rhs: list[np.ndarray] = []
    starts: list[float] = []
    factors: list[Any] = []
    # H∞ channels in the frequency form: objective index, signals, frequency set Ω, bound and (after a solve)
    # the certified norm at θ; their σ-constraints are rebuilt from Ω at every round of cuts
    freq: list[dict[str, Any]] = []
    from synth.lti import analysis

    for o, w_, b_ in zip(objectives, W, Bd):
        wi = resolve_signals(o.w, P.w, "w")
        zi = resolve_signals(o.z, P.z, "z")
        af = _affine_channel(loop, P, wi, zi, poles)
        mz, N = af.C0.shape
        mw = af.B.shape[1]
        Dstack = af.Dr.reshape(R, -1).T  # vec (row-major) of D_r as columns
        Dth = af.D0.reshape(-1) + Dstack @ theta
        g = cp.Variable(nonneg=True, name=f"gamma_{o.kind}")
        if isinstance(o, (H2, GenH2)):
            states = max(states, N)
            if np.any(Dstack != 0) or np.any(af.D0 != 0):
                eq_rows.append(Dstack)
                eq_rhs.append(-af.D0.reshape(-1))
            M0, G = _output_gram_factor(af)  # C(θ) W C(θ)ᵀ = M(θ) M(θ)ᵀ, M(θ) = M0 + Σ θ_r G_r
            factors.append((M0, G))
            Mth = M0.reshape(-1) + G.reshape(R, -1).T @ theta  # row-major vec of M(θ)
            if isinstance(o, H2):
                cons.append(cp.norm(Mth, 2) <= g)
                v0 = float(np.linalg.norm(M0))
            else:
                Mmat = cp.reshape(Mth, (mz, M0.shape[1]), order="C")
                if o.per_output:
                    cons.append(cp.max(cp.norm(Mmat, 2, axis=1)) <= g)
                    v0 = float(np.max(np.linalg.norm(M0, axis=1)))
                else:
                    cons.append(cp.sigma_max(Mmat) <= g)
                    v0 = float(np.linalg.norm(M0, 2))
        else:
            # the realization is not minimal (loop copies): keep its controllable part (the range of
            # the controllability Gramian; C(θ) stays affine), in which the KYP LMI is well posed
            Vc = _controllable_basis(af.A, af.B)
            N = Vc.shape[1]
            states = max(states, N)
            Ab = Vc.T @ af.A @ Vc
            Bb = Vc.T @ af.B
            Cc0, Ccr = af.C0 @ Vc, af.Cr @ Vc
            omegas0 = _initial_frequencies(eig, poles)
            form = hinf
            if hinf == "auto":
                form = "kyp" if N <= YOULA_KYP_MAX_STATES and _faithful(Ab, Bb, Cc0, Ccr, af.D0, af.Dr,
                                                                         loop, P, wi, zi, poles, omegas0) else "frequency"
            factors.append(form)
            if form == "kyp":
                Cstack = Ccr.reshape(R, -1).T
                Cth = cp.reshape(Cc0.reshape(-1) + Cstack @ theta, (mz, N), order="C")
                Dmat = cp.reshape(Dth, (mz, mw), order="C")
                X = cp.Variable((N, N), symmetric=True, name="X_kyp")
                Mk = cp.bmat([[Ab.T @ X + X @ Ab, X @ Bb, Cth.T], [Bb.T @ X, -g * np.eye(mw), Dmat.T],
                              [Cth, Dmat, -g * np.eye(mz)]])
                cons.append(0.5 * (Mk + Mk.T) << -KYP_EPS * np.eye(N + mw + mz))
            else:
                # ω = ∞: the feedthrough; the finite frequencies join at every round of cuts
                Dmat = cp.reshape(Dth, (mz, mw), order="C")
                cons.append((cp.norm(Dth, 2) if min(mz, mw) == 1 else cp.sigma_max(Dmat)) <= g)
                freq.append({"index": len(gammas), "wi": wi, "zi": zi, "omegas": omegas0, "bound": b_})
            v0 = float(analysis.hinfnorm(control.ss(*_cascade(loop, P, wi, zi, None))))
        if b_ is not None:
            cons.append(g <= float(b_))
        gammas.append(g)
        cost = cost + w_ * g
        start += w_ * v0
        starts.append(v0)
    # zero feedthrough of H2-type channels: linear in Θ₀; pinned structurally to Θ₀ = 0 when that is
    # the only solution (the verified H2 norm is infinite for any D ≠ 0, however small)
    idx0 = [r for r, (k, _i, _j) in enumerate(_theta_index(nu, ny, m)) if k == 0]
    pinned = False
    if eq_rows:
        Aeq, beq = np.vstack(eq_rows), np.concatenate(eq_rhs)
        if np.linalg.matrix_rank(Aeq[:, idx0]) == len(idx0) and not np.any(beq != 0):
            pinned = True
            cons.append(theta[idx0] == 0)
        else:
            cons.append(Aeq @ theta == beq)
    opts = dict(YOULA_SOLVER_OPTIONS.get(solver.upper(), {}))
    opts.update(solver_options or {})
    setup = time.perf_counter() - t0
    solve_time, rounds, relaxed = 0.0, 0, math.nan
    while True:
        rounds += 1
        fcons = []
        for fr in freq:  # σ_max(T(jω; θ)) ≤ γ on Ω: T affine in θ, in the real embedding [[Re, −Im], [Im, Re]]
            t2 = time.perf_counter()
            T0, Tr = _channel_response(loop, P, fr["wi"], fr["zi"], poles, fr["omegas"])
            F, _R, mz, mw = Tr.shape
            g = gammas[fr["index"]]
            if min(mz, mw) == 1:  # a vector: σ_max is its 2-norm, one second-order cone per frequency
                V0 = np.concatenate([T0.real.reshape(F, -1), T0.imag.reshape(F, -1)], axis=1)
                Vr = np.concatenate([Tr.real.reshape(F, R, -1), Tr.imag.reshape(F, R, -1)], axis=2)
                Vmat = Vr.transpose(0, 2, 1).reshape(F * V0.shape[1], R)
                expr = cp.reshape(V0.reshape(-1) + Vmat @ theta, (F, V0.shape[1]), order="C")
                fcons.append(cp.norm(expr, 2, axis=1) <= g)
            else:
                for f in range(F):
                    Re = T0[f].real + cp.reshape(Tr[f].real.reshape(R, -1).T @ theta, (mz, mw), order="C")
                    Im = T0[f].imag + cp.reshape(Tr[f].imag.reshape(R, -1).T @ theta, (mz, mw), order="C")
                    fcons.append(cp.sigma_max(cp.bmat([[Re, -Im], [Im, Re]])) <= g)
            setup += time.perf_counter() - t2
        prob = cp.Problem(cp.Minimize(cost if isinstance(cost, cp.Expression) else cp.Constant(0.0)), cons + fcons)
        t1 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prob.solve(solver=solver, **opts)
        except cp.error.SolverError as exc:
            raise SolverError(f"Youla step: solver {solver} failed: {exc}", status="solver_error") from exc
        solve_time += time.perf_counter() - t1
        if prob.status not in ("optimal", "optimal_inaccurate") or theta.value is None:
            raise SolverError(f"Youla step: solver {solver} returned status {prob.status!r}", status=str(prob.status))
        th = np.asarray(theta.value, dtype=float)
        if pinned:
            th[idx0] = 0.0
        elif eq_rows:  # project onto the equalities (solver residuals)
            th = th - np.linalg.pinv(Aeq) @ (Aeq @ th - beq)
        theta0, thetas = _theta_split(th, nu, ny, m)
        Qth = _q_system(theta0, thetas, poles)
        if not freq:
            break
        relaxed = float(prob.value)
        # the exact (certified) H∞ norm of each frequency-form channel at θ; where it exceeds its level
        # (the bound, or the relaxed γ of a minimized objective), the local maxima above it are cuts
        t2 = time.perf_counter()
        more = False
        for fr in freq:  # on an exact realization at θ (a projection need not be faithful)
            Ah, Bh, Ch, Dh = _cascade(loop, P, fr["wi"], fr["zi"], Qth)
            exact = float(analysis.hinfnorm(control.ss(Ah, Bh, Ch, Dh)))
            fr["exact"] = exact
            level = float(fr["bound"]) if fr["bound"] is not None else float(gammas[fr["index"]].value)
            if exact <= level * (1 + HINF_CUT_RTOL) or rounds >= HINF_CUT_ROUNDS:
                continue
            cuts = _peaks_above(Ah, Bh, Ch, Dh, level * (1 + 0.5 * HINF_CUT_RTOL))
            cuts = cuts[~np.isin(cuts, fr["omegas"])]
            if cuts.size:
                fr["omegas"] = np.unique(np.concatenate([fr["omegas"], cuts]))
                more = True
        setup += time.perf_counter() - t2
        if not more:
            break
    K = youla_controller(P, K0, theta0, thetas, poles)
    # the claim: the exact value of the step's own affine realization at Θ (the solver's γ of an
    # inactive bound is anywhere between it and the bound); the caller verifies on P.lft(K)
    claimed_l = []
    certified = {fr["index"]: fr["exact"] for fr in freq}  # on the exact realization at this θ, above
    for idx, (o, fac) in enumerate(zip(objectives, factors)):
        if isinstance(o, Hinf):
            if idx in certified:
                exact = certified[idx]
            else:
                wi = resolve_signals(o.w, P.w, "w")
                zi = resolve_signals(o.z, P.z, "z")
                exact = float(analysis.hinfnorm(control.ss(*_cascade(loop, P, wi, zi, Qth))))
        else:  # the exact Gram factor at Θ (the Gramian W is exact for the fixed A, B)
            Mv = fac[0] + np.tensordot(th, fac[1], axes=1)
            if isinstance(o, H2):
                exact = float(np.linalg.norm(Mv))
            elif o.per_output:
                exact = float(np.max(np.linalg.norm(Mv, axis=1)))
            else:
                exact = float(np.linalg.norm(Mv, 2))
        claimed_l.append(exact)
    claimed = tuple(claimed_l)
    forms = {fac for fac, o in zip(factors, objectives) if isinstance(o, Hinf)}
    return YoulaStep(K, claimed, float(sum(w_ * c for w_, c in zip(W, claimed))), float(start), tuple(starts), poles,
                     str(prob.status), solve_time, setup, states, hinf_form="/".join(sorted(forms)),
                     frequencies=int(sum(len(fr["omegas"]) for fr in freq)), cut_rounds=rounds if freq else 0,
                     relaxed_cost=relaxed)

def youla_refine(
    P: GeneralizedPlant,
    objectives: Sequence[ChannelObjective],
    K0: control.StateSpace,
    *,
    weights: Sequence[float] | None = None,
    bounds: Sequence[float | None] | None = None,
    n_poles: int = YOULA_POLES,
    max_steps: int = 2,
    max_order: int | None = None,
    max_states: int | None = YOULA_MAX_STATES,
    improve: float = 1e-2,
    solver: str = "CLARABEL",
    solver_options: Mapping[str, Any] | None = None,
) -> YoulaResult:
    """Convex Youla steps from ``K0`` while the cost improves by more than ``improve`` (relative).

    Parameters
    ----------
    P, objectives, K0, weights, bounds, n_poles, solver, solver_options
        See :func:`youla_step`.
    max_steps : int
        Largest number of steps (>= 1); each step around the previous controller.
    max_order : int, optional
        No step is taken whose controller would exceed this order
        (``2 n_K + n + ny·n_poles``); None: no limit.
    max_states : int, optional
        No step after the first whose channel realization would exceed this many states (its
        Lyapunov solves cost ~states³; None: no limit).
    improve : float
        Relative improvement of the cost below which the iteration stops.

    Returns
    -------
    YoulaResult
    """
    if max_steps < 1:
        raise ParameterError(f"max_steps must be >= 1, got {max_steps}")
    if max_order is not None and max_order < 0:
        raise ParameterError(f"max_order must be None or >= 0, got {max_order}")
    K, claimed, cost = K0, (), math.nan
    steps: list[YoulaStep] = []
    events: list[str] = []
    nz_max = max(len(resolve_signals(o.z, P.z, "z")) for o in objectives)
    for it in range(max_steps):
        nxt = 2 * K.nstates + P.nx + P.ny * n_poles
        if max_order is not None and nxt > max_order:
            events.append(f"Youla step {it + 1} not taken: the controller order would be {nxt} > {max_order}")
            break
        npair = P.nu * P.ny
        states = (P.nx + K.nstates) * (1 + npair) + npair * n_poles * nz_max
        if it > 0 and max_states is not None and states > max_states:
            events.append(f"Youla step {it + 1} not taken: its realization would have {states} > {max_states} states")
            break
        st = None
        Bd = [o.bound for o in objectives] if bounds is None else list(bounds)
        has_hinf = any(isinstance(o, Hinf) for o in objectives)
        tries = [(None, n_poles, "auto"), (_RETRY, n_poles, "auto"), (_RETRY, n_poles + 2, "auto"),
                 (_RETRY, max(n_poles - 2, 1), "auto")] + ([(None, n_poles, "frequency")] if has_hinf else [])
        for extra, npol, form in tries:
            opts = dict(solver_options or {})
            if extra and solver.upper() == "CLARABEL":
                opts.update(extra)
            elif extra:
                continue
            label = f"{npol} poles{', regularized' if extra else ''}{', H∞ frequency form' if form != 'auto' else ''}"
            try:
                cand = youla_step(P, objectives, K, weights=weights, bounds=bounds, n_poles=npol, solver=solver,
                                  solver_options=opts, hinf=form)
            except SolverError as exc:
                events.append(f"Youla step {it + 1} ({label}) failed: {exc}")
                continue
            over = [i for i, (c, b) in enumerate(zip(cand.claimed, Bd))
                    if b is not None and not c <= b * (1 + YOULA_BOUND_MARGIN)]
            if over:
                events.append(f"Youla step {it + 1} ({label}): bound(s) {over} not met by the exact value of "
                              f"the step's loop ({[cand.claimed[i] for i in over]}); retried")
                continue
            st = cand
            break
        if st is None:
            break
        steps.append(st)
        ref = cost if claimed else st.start_cost
        form = (f", H∞ frequency form: {st.frequencies} frequencies, {st.cut_rounds} solves, relaxed cost "
                f"{st.relaxed_cost:.6g}" if st.hinf_form == "frequency" else "")
        events.append(f"Youla step {it + 1} ({st.states} states, {len(st.poles)} poles{form}): cost {ref:.6g} -> "
                      f"{st.cost:.6g}, controller order {st.controller.nstates}, {st.solve_time:.2f} s")
        if not st.cost < ref * (1 - improve) and claimed:
            break
        start_feasible = all(b is None or v <= b * (1 + YOULA_BOUND_MARGIN)
                             for v, b in zip(st.start_values, Bd))
        K, claimed, cost = st.controller, st.claimed, st.cost
        if start_feasible and not st.cost < ref * (1 - improve):
            break
    return YoulaResult(K, tuple(claimed), float(cost), tuple(steps), tuple(events))
