"""Plants that depend on a parameter through an affine mass matrix, and a rigorous first-order
Taylor model of their closed sampled-data loop (the proof behind a scheduled controller's
stability certificate, :func:`synth.synthesis.scheduled.certify_stability`).

The class of plants
-------------------
A mechanical plant ``M(θ) q̈ + B q̇ + K q = g u + …`` whose mass matrix is affine in the parameter,
``M(θ) = M₀ + θ M₁`` (symmetric positive definite on the range), with measurements that are
positions, rates or accelerations.  Written for the state ``x`` (any coordinates), every plant
matrix of the loop is a constant plus one term in ``N(θ) = M(θ)⁻¹``::

    A(θ)   = A_c + J N(θ) H,      b(θ) = b_c + J N(θ) g          (held input)
    C_y(θ) = C_c + L N(θ) H,      d(θ) = d_c + L N(θ) g          (measurements)

(for ``x = [q; q̇]``: ``J = [0; I]``, ``H = [−K, −B]``, ``L`` the kinematic rows of the measured
accelerations).  The truck of the benchmark is of this class in the load fraction (its trailer's
mass and pitch inertia interpolate linearly in ``θ``; :func:`synth.benchmark.schedule.truck_mass_family`).

The Taylor model (:func:`loop_expansion`)
-----------------------------------------
On a cell ``[a, b]`` of width ``h`` and at one of its ends ``θ₀``, the closed-loop transition
matrix (:func:`synth.lti.sampled.loop_matrix`, ZOH at ``Ts``, ``d`` samples of delay, a controller
``K(θ)`` affine on the cell) is written

    ``T(θ₀ + δ) = T₀ + δ T₁ + R(δ)``,  ``‖S R(δ) S⁻¹‖₂ ≤ r δ²`` for ``|δ| ≤ h``,

with ``T₁`` the exact derivative (the Fréchet derivative of the matrix exponential, SciPy's
``expm_frechet``) and ``r`` a proven bound assembled from exact identities and norm inequalities:

* with ``R = M(θ₀)^{1/2}`` and ``Q = R⁻¹M₁R⁻¹``: ``R N(θ₀ + δ) R = (I + δQ)⁻¹ = I − δQ +
  δ²Q(I + δQ)⁻¹Q`` (exact; in a product ``X Ñ Y`` the remainder is bounded by
  ``‖XQ‖ ‖QY‖ δ²/λ``, zero for rows or columns the mass change does not reach), ``‖(I + δQ)⁻¹‖ ≤ 1/λ``, ``λ`` the smaller ``λ_min(R⁻¹M(θ)R⁻¹)`` at the
  cell's ends (``λ_min`` of an affine symmetric matrix is concave); the normalization keeps the
  mass matrix's conditioning out of the bound;
* for ``X = ÃTs`` and a perturbation ``E``: ``e^{X+E} = e^X + L(X, E) + R₂`` with
  ``‖L(X, Y)‖ ≤ ‖Y‖ e^{μ₊}`` and ``‖R₂‖ ≤ ½‖E‖² e^{μ₊ + ‖E‖}`` (Duhamel's formula twice;
  ``μ₊ = max(0, μ(X))``, ``μ`` the logarithmic 2-norm, ``‖e^{Xt}‖ ≤ e^{μ t}``); the same under the
  integral for the ZOH matrix ``∫₀^Ts e^{As} ds``;
* products ``(X₀ + δX₁ + R)(Y₀ + δY₁ + Q)`` and block matrices (the 2-norm of a block matrix is at
  most the Frobenius norm of its blocks' norms).

The plant state is scaled by ``W`` (``S = diag(W, I)``), by default the energy norm
``W = diag(K^{1/2}, M(θ₀)^{1/2})`` of ``x = [q; q̇]``: there ``μ(Ã) ≤ 0`` for ``B ⪰ 0`` (the
undamped part is skew), so the exponential bounds do not grow with ``‖A‖ Ts``.  The bound holds
for any invertible ``W`` (``μ₊`` is computed, not assumed); the scaling only makes it tight.
Floating-point rounding of the computed norms is not bounded (the matrices are of order 30 and the
bounds are used with margins of orders of magnitude larger than ``1e-12``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from synth.exceptions import DimensionError, ParameterError

__all__ = ["TaylorModel", "MassFamily", "LoopExpansion", "loop_expansion"]


def _exp(x: float) -> float:
    return math.exp(x) if x < 700.0 else math.inf


def _n2(X: np.ndarray) -> float:
    return float(np.linalg.norm(X, 2)) if X.size else 0.0


@dataclass(frozen=True)
class TaylorModel:
    """``X(θ₀ + δ) = X0 + δ X1 + R(δ)`` with ``‖R(δ)‖₂ ≤ r δ²`` for ``|δ| ≤ h``."""

    X0: np.ndarray
    X1: np.ndarray
    r: float
    h: float

    @classmethod
    def const(cls, X: np.ndarray, h: float) -> TaylorModel:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        return cls(X, np.zeros_like(X), 0.0, h)

    @classmethod
    def linear(cls, X0: np.ndarray, X1: np.ndarray, h: float) -> TaylorModel:
        return cls(np.atleast_2d(np.asarray(X0, float)), np.atleast_2d(np.asarray(X1, float)), 0.0, h)

    @property
    def shape(self) -> tuple[int, int]:
        return self.X0.shape

    def __add__(self, other: TaylorModel) -> TaylorModel:
        return TaylorModel(self.X0 + other.X0, self.X1 + other.X1, self.r + other.r, max(self.h, other.h))

    def __matmul__(self, other: TaylorModel) -> TaylorModel:
        h = max(self.h, other.h)
        a0, a1, b0, b1 = _n2(self.X0), _n2(self.X1), _n2(other.X0), _n2(other.X1)
        r = a1 * b1 + (a0 + h * a1) * other.r + self.r * (b0 + h * b1) + self.r * other.r * h * h
        return TaylorModel(self.X0 @ other.X0, self.X0 @ other.X1 + self.X1 @ other.X0, r, h)

    def scaled(self, left: np.ndarray, right: np.ndarray) -> TaylorModel:
        """``left X right`` for constant matrices."""
        return TaylorModel(left @ self.X0 @ right, left @ self.X1 @ right, _n2(left) * self.r * _n2(right), self.h)


def _block(rows: Sequence[Sequence[TaylorModel | tuple[int, int]]], h: float) -> TaylorModel:
    """Block matrix of Taylor models; a ``(rows, cols)`` tuple is a zero block of that shape."""
    X0, X1, r2 = [], [], 0.0
    for row in rows:
        r0, r1 = [], []
        for blk in row:
            if isinstance(blk, TaylorModel):
                r0.append(blk.X0)
                r1.append(blk.X1)
                r2 += blk.r ** 2
            else:
                r0.append(np.zeros(blk))
                r1.append(np.zeros(blk))
        X0.append(r0)
        X1.append(r1)
    return TaylorModel(np.block(X0), np.block(X1), math.sqrt(r2), h)


@dataclass(frozen=True)
class MassFamily:
    """A plant of the class of the module doc, sampled at ``Ts`` with ``d`` samples of delay.

    Attributes
    ----------
    A_c, J, H : numpy.ndarray
        ``A(θ) = A_c + J N(θ) H``; ``(n, n)``, ``(n, m)``, ``(m, n)``.
    b_c, g : numpy.ndarray
        ``b(θ) = b_c + J N(θ) g``; ``(n, nu)``, ``(m, nu)``.
    C_c, L, d_c : numpy.ndarray
        ``C_y(θ) = C_c + L N(θ) H``, ``d(θ) = d_c + L N(θ) g``; ``(ny, n)``, ``(ny, m)``, ``(ny, nu)``.
    M0, M1 : numpy.ndarray
        ``M(θ) = M0 + θ M1``, ``(m, m)`` symmetric.
    Ts : float
    delay_samples : int
    stiffness : numpy.ndarray or None
        ``K`` of ``x = [q; q̇]`` (``n = 2m``) for the energy scaling; None: ``W = I``.
    """

    A_c: np.ndarray
    J: np.ndarray
    H: np.ndarray
    b_c: np.ndarray
    g: np.ndarray
    C_c: np.ndarray
    L: np.ndarray
    d_c: np.ndarray
    M0: np.ndarray
    M1: np.ndarray
    Ts: float
    delay_samples: int = 1
    stiffness: np.ndarray | None = None

    def __post_init__(self) -> None:
        n, m = np.shape(self.J)
        shapes = {"A_c": (n, n), "H": (m, n), "C_c": (None, n), "L": (None, m), "M0": (m, m), "M1": (m, m)}
        for name, want in shapes.items():
            got = np.shape(getattr(self, name))
            if len(got) != 2 or any(w is not None and w != s for w, s in zip(want, got)):
                raise DimensionError(f"{name} must have shape {want} (None: any), got {got}")
        nu = np.shape(self.g)[1] if np.ndim(self.g) == 2 else -1
        if np.shape(self.g) != (m, nu) or np.shape(self.b_c) != (n, nu) or np.shape(self.d_c) != (np.shape(self.C_c)[0], nu):
            raise DimensionError(f"g, b_c, d_c must be ({m}, nu), ({n}, nu), (ny, nu); got "
                                 f"{np.shape(self.g)}, {np.shape(self.b_c)}, {np.shape(self.d_c)}")
        if not (math.isfinite(self.Ts) and self.Ts > 0):
            raise ParameterError(f"Ts must be a positive sample time, s, got {self.Ts!r}")
        if isinstance(self.delay_samples, bool) or int(self.delay_samples) != self.delay_samples or self.delay_samples < 0:
            raise ParameterError(f"delay_samples must be an integer >= 0, got {self.delay_samples!r}")
        if self.stiffness is not None and (n != 2 * m or np.shape(self.stiffness) != (m, m)):
            raise DimensionError(f"stiffness needs x = [q; qd] (n = 2m) and shape ({m}, {m}), got n = {n}, "
                                 f"{np.shape(self.stiffness)}")

    @property
    def n(self) -> int:
        return int(np.shape(self.J)[0])

    @property
    def nu(self) -> int:
        return int(np.shape(self.g)[1])

    @property
    def ny(self) -> int:
        return int(np.shape(self.C_c)[0])

    def mass(self, theta: float) -> np.ndarray:
        return np.asarray(self.M0) + float(theta) * np.asarray(self.M1)

    def plant(self, theta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``A, b, C_y, d`` at ``θ`` (continuous)."""
        N = np.linalg.inv(self.mass(theta))
        return (self.A_c + self.J @ N @ self.H, self.b_c + self.J @ N @ self.g,
                self.C_c + self.L @ N @ self.H, self.d_c + self.L @ N @ self.g)

    def scaling(self, theta: float) -> np.ndarray:
        """The plant-state weighting ``W`` at ``θ`` (module doc)."""
        if self.stiffness is None:
            return np.eye(self.n)
        K = np.asarray(self.stiffness, float)
        return sla.block_diag(np.real(sla.sqrtm(0.5 * (K + K.T))), np.real(sla.sqrtm(self.mass(theta))))


@dataclass(frozen=True)
class LoopExpansion:
    """``T(θ₀ + δ) = T0 + δ T1 + R(δ)``, ``‖S R S⁻¹‖₂ ≤ r δ²`` for ``|δ| ≤ h`` (unscaled ``T0, T1``)."""

    theta0: float
    h: float
    T0: np.ndarray
    T1: np.ndarray
    S: np.ndarray
    S_inv: np.ndarray
    r: float
    mu: float


def loop_expansion(family: MassFamily, controller: tuple[np.ndarray, ...], slope: tuple[np.ndarray, ...],
                   theta0: float, lo: float, hi: float) -> LoopExpansion:
    """The Taylor model of the closed loop at ``θ₀`` on the cell ``[lo, hi]`` (module doc).

    Parameters
    ----------
    family : MassFamily
    controller : tuple of numpy.ndarray
        ``A_k, B_k, C_k, D_k`` of the discrete controller at ``θ₀`` (``c = K y``).
    slope : tuple of numpy.ndarray
        Their derivatives on the cell (the controller is affine on it).
    theta0 : float
        ``lo`` or ``hi``.
    lo, hi : float

    Returns
    -------
    LoopExpansion

    Raises
    ------
    ParameterError
        A cell of zero width, ``θ₀`` not an end, a mass matrix not positive definite on the cell.
    """
    if not (hi > lo and theta0 in (lo, hi)):
        raise ParameterError(f"need lo < hi and theta0 at an end, got [{lo}, {hi}], theta0 = {theta0}")
    h = float(hi - lo)
    f = family
    # the normalized inverse Ñ(δ) = R N(θ₀ + δ) R = (I + δ Q)⁻¹, R = M(θ₀)^{1/2}, Q = R⁻¹ M₁ R⁻¹:
    # Ñ = I − δ Q + δ² Q (I + δ Q)⁻¹ Q exactly, ‖(I + δ Q)⁻¹‖ = 1 / λ_min(R⁻¹ M(θ) R⁻¹) <= 1 / λ
    ev, U = np.linalg.eigh(f.mass(theta0))
    if not ev[0] > 0:
        raise ParameterError(f"the mass matrix must be positive definite at theta = {theta0} (smallest eigenvalue {ev[0]:.3g})")
    Ri = (U / np.sqrt(ev)) @ U.T
    lam = min(float(np.linalg.eigvalsh(Ri @ f.mass(t) @ Ri)[0]) for t in (lo, hi))
    if not lam > 0:
        raise ParameterError(f"the mass matrix must be positive definite on [{lo}, {hi}]")
    Q = Ri @ np.asarray(f.M1, float) @ Ri

    def inverse_term(left: np.ndarray, right: np.ndarray) -> TaylorModel:
        """``left Ñ(δ) right``; its remainder ``δ² (left Q)(I + δQ)⁻¹(Q right)`` is bounded by the
        sandwich, which vanishes exactly where ``left`` or ``right`` does not see the mass change."""
        lQ, Qr = left @ Q, Q @ right
        return TaylorModel(left @ right, -lQ @ right, _n2(lQ) * _n2(Qr) / lam, h)

    W = f.scaling(theta0)
    Wi = np.linalg.inv(W)
    J, H, g, L = (np.asarray(x, float) for x in (f.J, f.H, f.g, f.L))
    A = TaylorModel.const(W @ f.A_c @ Wi, h) + inverse_term(W @ J @ Ri, Ri @ H @ Wi)
    b = TaylorModel.const(W @ f.b_c, h) + inverse_term(W @ J @ Ri, Ri @ g)
    Cy = TaylorModel.const(f.C_c @ Wi, h) + inverse_term(L @ Ri, Ri @ H @ Wi)
    dy = TaylorModel.const(f.d_c, h) + inverse_term(L @ Ri, Ri @ g)

    # Φ = e^{ÃTs} and G = ∫₀^Ts e^{Ãs} ds: values and exact derivatives from the augmented exponential
    n, Ts = f.n, f.Ts
    Z = np.zeros((2 * n, 2 * n))
    Z[:n, :n], Z[:n, n:] = A.X0 * Ts, np.eye(n) * Ts
    E = np.zeros_like(Z)
    E[:n, :n] = A.X1 * Ts
    eZ, dZ = sla.expm_frechet(Z, E)
    mu = float(np.linalg.eigvalsh(0.5 * (A.X0 + A.X0.T))[-1])
    mp = max(mu, 0.0)
    a2 = A.r
    zeta = _n2(A.X1) + h * a2
    grow, e_mu = _exp((mp + h * zeta) * Ts), _exp(mp * Ts)
    Phi = TaylorModel(eZ[:n, :n], dZ[:n, :n], Ts * e_mu * a2 + 0.5 * (Ts * zeta) ** 2 * grow, h)
    G = TaylorModel(eZ[:n, n:], dZ[:n, n:], 0.5 * Ts ** 2 * e_mu * a2 + Ts ** 3 * zeta ** 2 * grow / 6.0, h)
    Gam = G @ b

    # the discrete plant of synth.lti.sampled._plant_matrices, in Taylor models
    nu, ny, d = f.nu, f.ny, int(f.delay_samples)
    Ak, Bk, Ck, Dk = (TaylorModel.linear(x0, x1, h) for x0, x1 in zip(controller, slope))
    nc = Ak.shape[0]
    nb = nu * (d + 1)
    if d == 0:
        Ap = _block([[Phi, (n, nb)], [(nb, n), (nb, nb)]], h)
        Bc = _block([[Gam], [TaylorModel.const(np.eye(nu), h)]], h)
        Cp = _block([[Cy, dy]], h)
    else:
        shift = np.zeros((nb, nb))
        for j in range(1, d + 1):
            shift[nu * j: nu * (j + 1), nu * (j - 1): nu * j] = np.eye(nu)
        top = [Phi] + ([(n, nu * (d - 1))] if d > 1 else []) + [Gam, (n, nu)]
        Ap = _block([top, [(nb, n), TaylorModel.const(shift, h)]], h)
        Bc = TaylorModel.const(np.vstack([np.zeros((n, nu)), np.eye(nu), np.zeros((nu * d, nu))]), h)
        Cp = _block([[Cy, (ny, nu * d), dy]], h)
    T = _block([[Ap + Bc @ Dk @ Cp, Bc @ Ck], [Bk @ Cp, Ak]], h)
    S = sla.block_diag(W, np.eye(nb + nc))
    Si = sla.block_diag(Wi, np.eye(nb + nc))
    r = T.r if math.isfinite(T.r) else math.inf  # a cell too wide for the bound: no reach from it
    return LoopExpansion(theta0=float(theta0), h=h, T0=Si @ T.X0 @ S, T1=Si @ T.X1 @ S, S=S, S_inv=Si, r=r, mu=mu)
