"""System norms of stable continuous-time systems, by paths independent of the synthesis.

- :func:`h2norm` — observability Gramian (scipy Bartels–Stewart Lyapunov solver).
- :func:`hinfnorm` — python-control ``norm(sys, inf)`` (slycot AB13DD, Bruinsma–Steinbuch); discrete
  systems through the norm-preserving bilinear map :func:`bilinear_continuous`.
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

from synth.exceptions import DimensionError, ParameterError, SolverError

__all__ = [
    "spectral_abscissa",
    "h2norm",
    "hinfnorm",
    "bilinear_continuous",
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


def bilinear_continuous(sys: control.StateSpace) -> control.StateSpace:
    """The continuous system ``G_c(s) = G((1 + s) / (1 - s))`` of a discrete `sys`.

    The map takes the unit circle onto the imaginary axis (``e^{jθ} ↔ j tan(θ/2)``) and the open unit disc
    onto the open left half-plane, so stability and every frequency-response peak are kept exactly:
    ``‖G_c‖∞ = ‖G‖∞``, a peak of ``G_c`` at ``ω_c`` is one of ``G`` at ``θ = 2 arctan(ω_c)`` rad/sample.
    ``A_c = (A + I)⁻¹ (A − I)``, ``B_c = √2 (A + I)⁻¹ B``, ``C_c = √2 C (A + I)⁻¹``,
    ``D_c = D − C (A + I)⁻¹ B``.

    Raises
    ------
    DimensionError
        `sys` is not a discrete-time state-space system.
    ParameterError
        `sys` has a pole at ``z = −1`` (the map is undefined there).
    """
    if not isinstance(sys, control.StateSpace) or not sys.isdtime(strict=True):
        raise DimensionError(f"sys must be a discrete-time control.StateSpace, got {sys!r}")
    A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    if n == 0:
        return control.ss([], [], [], D)
    Ap = A + np.eye(n)
    if float(np.min(np.abs(np.linalg.eigvals(A) + 1.0))) < 1e-9:
        raise ParameterError("sys has a pole at z = -1 (the bilinear map to continuous time is undefined there)")
    F_B = np.linalg.solve(Ap, B)
    C_F = np.linalg.solve(Ap.T, C.T).T
    return control.ss(np.linalg.solve(Ap, A - np.eye(n)), math.sqrt(2.0) * F_B, math.sqrt(2.0) * C_F, D - C @ F_B)


def hinfnorm(sys: control.StateSpace, tol: float = 1e-8) -> float:
    """H∞ norm by python-control / slycot (AB13DD, Bruinsma–Steinbuch; relative accuracy `tol`).

    A discrete system is first mapped to continuous time by :func:`bilinear_continuous`, which keeps the
    norm exactly: AB13DD's own discrete-time path was measured to return a local peak on the truck's
    sampled loops (an input sensitivity of 2.763 whose peak, on a 40 000-point grid and by this path, is
    2.9916; tests/test_analysis.py).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous or discrete time.
    tol : float
        Relative accuracy passed to ``control.norm``.

    Returns
    -------
    float
        ``inf`` if unstable.
    """
    if isinstance(sys, control.StateSpace) and sys.isdtime(strict=True):
        Ad = np.asarray(sys.A, dtype=float)
        if Ad.size and float(np.max(np.abs(np.linalg.eigvals(Ad)))) >= 1.0:
            return math.inf
        sys = bilinear_continuous(sys)
    A, B, C, D = _mats(sys)
    if A.size == 0:
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    if not _stable(A):
        return math.inf
    g0 = float(control.norm(sys, "inf", tol=tol, print_warning=False))
    return _certified_peak(A, B, C, D, g0, tol)


def _sigma_max(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Largest singular value of ``C (jωI − A)⁻¹ B + D`` at each `omega`."""
    n = A.shape[0]
    out = np.empty(len(omega))
    for i, w in enumerate(omega):
        out[i] = np.linalg.norm(C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D, 2)
    return out


def _crossings(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, gamma: float) -> np.ndarray:
    """Frequencies ``ω ≥ 0`` at which ``γ`` is a singular value of ``G(jω)``: the imaginary-axis eigenvalues of
    the Hamiltonian of ``γ`` (Boyd, Balakrishnan and Kabamba 1989; ``γ > σ_max(D)``)."""
    p, m = D.shape
    R = D.T @ D - gamma**2 * np.eye(m)
    Sg = D @ D.T - gamma**2 * np.eye(p)
    Ri = np.linalg.inv(R)
    H = np.block([[A - B @ Ri @ D.T @ C, -gamma * B @ Ri @ B.T],
                  [gamma * C.T @ np.linalg.inv(Sg) @ C, -A.T + C.T @ D @ Ri @ B.T]])
    lam = np.linalg.eigvals(H)
    scale = max(1.0, float(np.max(np.abs(lam))))
    w = np.abs(lam[np.abs(lam.real) <= 1e-9 * scale].imag)
    return np.unique(np.round(w, 12))


def _certified_peak(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, g0: float, tol: float,
                    max_iter: int = 60) -> float:
    """The H∞ norm of a stable continuous system from AB13DD's value `g0`, checked and if need be raised by the
    level-set iteration of Bruinsma and Steinbuch (1990): while the Hamiltonian of ``γ = g (1 + 2 tol)`` has
    imaginary-axis eigenvalues (frequencies where ``σ_max(G) ≥ γ``), ``g`` becomes the largest ``σ_max`` at
    their interval midpoints; a 400-point log grid over the poles' range is evaluated too, and every value is
    taken only where the given and a balanced realization agree to 1e-6.  On return no resolved frequency
    reaches ``g (1 + 2 tol)``; a pole within the test's tolerance of the axis leaves the figure unresolved
    (docs/synthesis.md).  (AB13DD alone was measured to return a local peak: 5.98 for a norm of 6.79,
    tests/test_analysis.py.)"""
    g = max(g0, float(np.linalg.norm(D, 2)) if D.size else 0.0, float(_sigma_max(A, B, C, D, np.zeros(1))[0]))
    if not math.isfinite(g):
        return math.inf  # a loop on the edge of stability (AB13DD's own answer, or G(0) not finite)
    Ab, Tb = sla.matrix_balance(A, permute=False)
    Bb, Cb = np.linalg.solve(Tb, B), C @ Tb

    def resolved_max(omega: np.ndarray) -> float:
        # each value twice, in the given and in a balanced realization: where the two disagree the frequency
        # response is not resolved in double precision and the point is not taken
        s1, s2 = _sigma_max(A, B, C, D, omega), _sigma_max(Ab, Bb, Cb, D, omega)
        ok = np.abs(s1 - s2) <= 1e-6 * np.maximum(np.abs(s1), 1e-300)
        return float(np.max(s1[ok])) if ok.any() else -math.inf

    # a log grid over the poles' range as well: the level-set test's imaginary-axis eigenvalues are ambiguous
    # where poles lie within its tolerance of the axis (measured: a weight pole at -2e-7, AB13DD 4.547 for a
    # loop whose gain is 62 at 1e-8 rad/s)
    mags = np.abs(np.linalg.eigvals(A))
    mags = mags[mags > 0]
    if mags.size:
        g = max(g, resolved_max(np.geomspace(mags.min() / 100.0, mags.max() * 100.0, 400)))
    for _ in range(max_iter):
        w = _crossings(A, B, C, D, g * (1.0 + 2.0 * tol))
        if w.size == 0:
            return g
        cand = np.concatenate([w, 0.5 * (w[:-1] + w[1:]), [0.5 * w[0]]])
        new = resolved_max(cand)
        if new <= g * (1.0 + tol):  # the crossings are rounding: nothing above g by more than tol
            return g
        g = new
    raise SolverError(f"the H∞ norm's level-set iteration did not settle in {max_iter} steps (last {g:.6g})")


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
