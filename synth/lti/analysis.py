"""System norms of stable continuous-time systems, by paths independent of the synthesis.

- :func:`h2norm` — observability Gramian (scipy Bartels–Stewart Lyapunov solver).
- :func:`hinfnorm` — python-control ``norm(sys, inf)`` (slycot AB13DD, Bruinsma–Steinbuch).
- :func:`genh2norm` — controllability Gramian, energy-to-peak gain.
- :func:`starnorm` — Abedor–Nagpal–Poolla *-norm (peak-to-peak bound) with a λ search; for fixed λ
  the analysis LMI is solved exactly by a Lyapunov equation and a scalar search (see the docstring).
- :func:`l1norm` — exact peak-to-peak gain from the impulse response with a guaranteed tail bound.

Norms of unstable systems are ``inf``; H2 and generalized H2 norms with nonzero feedthrough are ``inf``.
"""

from __future__ import annotations

import math
import warnings

import control
import numpy as np
import scipy.linalg as sla
from scipy.optimize import minimize_scalar

from synth.exceptions import DimensionError, ParameterError

__all__ = [
    "spectral_abscissa",
    "h2norm",
    "hinfnorm",
    "genh2norm",
    "starnorm",
    "starnorm_fixed_lam",
    "l1norm",
]


def _mats(sys: control.StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    if not isinstance(sys, control.StateSpace):
        raise DimensionError(f"sys must be a control.StateSpace, got {type(sys).__name__}")
    if sys.isdtime(strict=True):
        raise DimensionError(f"sys must be continuous-time, got dt={sys.dt}")
    return tuple(np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))  # type: ignore[return-value]


def spectral_abscissa(sys: control.StateSpace | np.ndarray) -> float:
    """Largest real part of the eigenvalues (``-inf`` for a static system).

    Parameters
    ----------
    sys : control.StateSpace or ndarray
        A system or its state matrix.

    Returns
    -------
    float
    """
    A = np.asarray(sys.A if isinstance(sys, control.StateSpace) else sys, dtype=float)
    if A.size == 0:
        return -math.inf
    return float(np.max(np.linalg.eigvals(A).real))


def _stable(A: np.ndarray) -> bool:
    return A.size == 0 or spectral_abscissa(A) < 0


def h2norm(sys: control.StateSpace) -> float:
    """H2 norm ``sqrt(trace(Bᵀ Wo B))`` with the observability Gramian ``Wo``.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system.

    Returns
    -------
    float
        ``inf`` if unstable or if ``D != 0``.
    """
    A, B, C, D = _mats(sys)
    if np.any(D != 0):
        return math.inf
    if A.size == 0:
        return 0.0
    if not _stable(A):
        return math.inf
    Wo = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    val = float(np.trace(B.T @ Wo @ B))
    return math.sqrt(max(val, 0.0))


def hinfnorm(sys: control.StateSpace, tol: float = 1e-8) -> float:
    """H∞ norm by python-control / slycot (AB13DD).

    Parameters
    ----------
    sys : control.StateSpace
    tol : float
        Relative accuracy passed to ``control.norm``.

    Returns
    -------
    float
        ``inf`` if unstable.
    """
    A, B, C, D = _mats(sys)
    if A.size == 0:
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    if not _stable(A):
        return math.inf
    return float(control.norm(sys, "inf", tol=tol, print_warning=False))


def genh2norm(sys: control.StateSpace, per_output: bool = False) -> float:
    """Generalized H2 (energy-to-peak) norm.

    ``sqrt(λmax(C Wc Cᵀ))`` (Euclidean norm of z(t)), or with ``per_output`` the peak of
    the worst single output ``sqrt(max_i (C Wc Cᵀ)_ii)``; ``Wc`` is the controllability Gramian.

    Parameters
    ----------
    sys : control.StateSpace
    per_output : bool

    Returns
    -------
    float
        ``inf`` if unstable or ``D != 0``.
    """
    A, B, C, D = _mats(sys)
    if np.any(D != 0):
        return math.inf
    if A.size == 0:
        return 0.0
    if not _stable(A):
        return math.inf
    Wc = sla.solve_continuous_lyapunov(A, -B @ B.T)
    M = C @ Wc @ C.T
    M = 0.5 * (M + M.T)
    val = float(np.max(np.diag(M))) if per_output else float(np.linalg.eigvalsh(M)[-1])
    return math.sqrt(max(val, 0.0))


def starnorm_fixed_lam(sys: control.StateSpace, lam: float) -> float:
    """The *-norm bound for a fixed λ (exact solution of the analysis LMI).

    The analysis LMI (Abedor, Nagpal, Poolla 1996) asks for ``P ≻ 0``, ``μ ≥ 0`` with
    ``[[AᵀP + PA + λP, PB], [BᵀP, -μI]] ⪯ 0`` and
    ``[[λP, 0, Cᵀ], [0, (γ-μ)I, Dᵀ], [C, D, γI]] ⪰ 0``.  The first holds iff
    ``P⁻¹ ⪰ S_λ / μ`` with ``(A + λ/2)S_λ + S_λ(A + λ/2)ᵀ + BBᵀ = 0``; the second is
    monotone in ``P⁻¹``, so the optimum is ``P⁻¹ = S_λ/μ`` and it remains to find the least
    γ with ``γI ⪰ C S_λ Cᵀ/(λμ) + DDᵀ/(γ-μ)`` for some ``μ ∈ (0, γ)``.

    Parameters
    ----------
    sys : control.StateSpace
        Stable system.
    lam : float
        λ in (0, 2α), α the stability degree.

    Returns
    -------
    float
        The bound; ``inf`` when λ is out of range or the system is unstable.
    """
    A, B, C, D = _mats(sys)
    if not lam > 0:
        raise ParameterError(f"lam must be > 0, got {lam}")
    n = A.shape[0]
    if n == 0:
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    As = A + 0.5 * lam * np.eye(n)
    if spectral_abscissa(As) >= 0:
        return math.inf
    S = sla.solve_continuous_lyapunov(As, -B @ B.T)
    G = C @ S @ C.T / lam
    G = 0.5 * (G + G.T)
    DD = D @ D.T
    g_norm = max(float(np.linalg.eigvalsh(G)[-1]), 0.0)
    d_norm = max(float(np.linalg.eigvalsh(DD)[-1]), 0.0) if DD.size else 0.0
    if d_norm == 0.0:
        return math.sqrt(g_norm)
    if g_norm == 0.0:
        return math.sqrt(d_norm)

    def excess(gamma: float) -> float:
        # min over μ in (0, γ) of λmax(G/μ + DD/(γ-μ)) - γ  (convex in μ)
        f = lambda t: float(np.linalg.eigvalsh(G / (t * gamma) + DD / (gamma * (1 - t)))[-1])  # noqa: E731
        r = minimize_scalar(f, bounds=(1e-12, 1 - 1e-12), method="bounded", options={"xatol": 1e-10})
        return float(r.fun) - gamma

    # triangle-inequality bound sqrt(G) + sqrt(DD) is feasible; sqrt of max is a lower bound
    hi = math.sqrt(g_norm) + math.sqrt(d_norm)
    lo = math.sqrt(max(g_norm, d_norm))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if excess(mid) <= 0:
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-10 * hi:
            break
    return hi


def starnorm(sys: control.StateSpace, lam: float | None = None) -> tuple[float, float]:
    """*-norm (peak-to-peak bound) with the best λ.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system.
    lam : float, optional
        If given, evaluate only at this λ; otherwise search ``log λ`` over
        ``(0, 2α)`` (log grid, then bounded Brent around the best grid point).

    Returns
    -------
    (value, lam) : tuple of float
        ``(inf, nan)`` for an unstable system.
    """
    A, B, C, D = _mats(sys)
    if A.shape[0] == 0:
        return (float(np.linalg.norm(D, 2)) if D.size else 0.0), math.nan
    if not _stable(A):
        return math.inf, math.nan
    if lam is not None:
        return starnorm_fixed_lam(sys, lam), float(lam)
    alpha = -spectral_abscissa(A)
    hi = math.log(2 * alpha * (1 - 1e-9))
    lo = hi - math.log(1e8)
    grid = np.linspace(lo, hi, 33)
    vals = [starnorm_fixed_lam(sys, math.exp(g)) for g in grid]
    k = int(np.argmin(vals))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    r = minimize_scalar(
        lambda g: starnorm_fixed_lam(sys, math.exp(g)), bounds=(a, b), method="bounded", options={"xatol": 1e-6}
    )
    if r.fun <= vals[k]:
        return float(r.fun), float(math.exp(r.x))
    return float(vals[k]), float(math.exp(grid[k]))


def l1norm(
    sys: control.StateSpace,
    *,
    t_end: float | None = None,
    rtol: float = 1e-3,
    max_steps: int = 2_000_000,
) -> float:
    """Exact peak-to-peak (L1) gain ``max_i Σ_j (∫₀^∞ |h_ij(t)| dt + |D_ij|)``.

    This is the induced norm from ``L∞`` to ``L∞`` with the max-norm on the signal vectors.
    The impulse response ``h = C e^{At} B`` is propagated exactly (matrix exponential steps)
    on a grid with ``ω_max dt = 0.02`` and integrated by the trapezoidal rule.  Unless
    ``t_end`` is given, integration stops when a rigorous bound of the tail,
    ``∫_T^∞ |c e^{At} x| dt ≤ sqrt(xᵀ Q_β x / (2β))`` (``Q_β`` the observability Gramian
    of ``(A + βI, c)``, ``β = α/2``), is below ``rtol`` times the row sum; the tail bound is
    then *not* added, so the result is a lower bound accurate to ``rtol`` plus the quadrature error.

    Parameters
    ----------
    sys : control.StateSpace
        Stable continuous-time system.
    t_end : float, optional
        Fixed integration horizon (s).
    rtol : float
        Relative accuracy of the tail truncation.
    max_steps : int
        Cap on time steps; beyond it the step grows (a warning says so).

    Returns
    -------
    float
        ``inf`` if unstable.
    """
    A, B, C, D = _mats(sys)
    if not rtol > 0:
        raise ParameterError(f"rtol must be > 0, got {rtol}")
    n = A.shape[0]
    absD = np.abs(D)
    if n == 0:
        return float(np.max(absD.sum(axis=1))) if D.size else 0.0
    if not _stable(A):
        return math.inf
    eig = np.linalg.eigvals(A)
    alpha = -float(np.max(eig.real))
    wmax = float(np.max(np.abs(eig)))
    beta = 0.5 * alpha
    nz = C.shape[0]
    Qs = None
    if t_end is None:
        Ab = A + beta * np.eye(n)
        Qs = [sla.solve_continuous_lyapunov(Ab.T, -np.outer(C[i], C[i])) for i in range(nz)]
        horizon = 60.0 / alpha  # hard stop; the tail test ends earlier
    else:
        if not t_end > 0:
            raise ParameterError(f"t_end must be > 0, got {t_end}")
        horizon = float(t_end)
    dt = 0.02 / wmax
    if horizon / dt > max_steps:
        dt = horizon / max_steps
        warnings.warn(
            f"l1norm: step increased to {dt:.3g} s (omega_max dt = {wmax * dt:.3g}) to keep {max_steps} steps; "
            "quadrature accuracy is reduced",
            stacklevel=2,
        )
    m = 256  # steps per block
    Phi = sla.expm(A * dt)
    # E stacks C e^{A j dt}, j = 0..m-1
    E = np.empty((m, nz, n))
    P = np.eye(n)
    for j in range(m):
        E[j] = C @ P
        P = Phi @ P
    Phim = P
    X = B.copy()
    integral = np.zeros((nz, B.shape[1]))
    first = True
    t = 0.0
    while True:
        H = np.abs(np.einsum("jzn,nw->jzw", E, X))  # |h| at t + j dt, j = 0..m-1
        integral += dt * H.sum(axis=0)
        if first:
            integral -= 0.5 * dt * H[0]  # trapezoid: half weight at t = 0
            first = False
        X = Phim @ X
        t += m * dt
        if t >= horizon:
            break
        if Qs is not None:
            tail = np.array(
                [[math.sqrt(max(float(X[:, j] @ Qs[i] @ X[:, j]), 0.0) / (2 * beta)) for j in range(X.shape[1])]
                 for i in range(nz)]
            )
            rows = (integral + absD).sum(axis=1)
            if np.all(tail.sum(axis=1) <= rtol * np.maximum(rows, 1e-300)):
                break
    integral += 0.5 * dt * np.abs(C @ X)  # half weight at the end point
    return float(np.max((integral + absD).sum(axis=1)))
