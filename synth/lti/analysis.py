"""System norms of stable continuous-time systems, by paths independent of the synthesis.

- :func:`h2norm` — observability Gramian (scipy Bartels–Stewart Lyapunov solver).
- :func:`hinfnorm` — slycot AB13DD checked by a level-set test on resolved values (double precision with a
  rounding bound, refinement or mpmath where it does not resolve them); discrete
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
    if np.any(np.isclose(np.linalg.eigvals(A).real, 0.0)):
        return math.inf  # python-control's norm() rule: a pole within 1e-8 of the axis
    g0, f0 = control.linfnorm(sys, tol)
    return _certified_peak(A, B, C, D, float(g0), tol, f0=float(f0))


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
                    max_iter: int = 60, f0: float | None = None) -> float:
    """The H∞ norm of a stable continuous system from AB13DD's value `g0` (at frequency `f0`), checked and if need
    be raised by the level-set iteration of Bruinsma and Steinbuch (1990): while the Hamiltonian of
    ``γ = g (1 + 2 tol)`` has imaginary-axis eigenvalues (frequencies where ``σ_max(G) ≥ γ``, in the given or the
    balanced realization), ``g`` becomes the largest ``σ_max`` at their interval midpoints; ``ω = 0``, `f0`, the
    poles' magnitudes and a 400-point log grid over the poles' range are evaluated too.  Every value is
    *resolved* (:func:`_resolved_max`): taken from double precision only where a first-order rounding bound is
    within ``tol`` of it, else, where it could raise the figure, by iterative refinement with twice-working
    precision residuals, else in mpmath — never dropped, never taken unchecked (docs/synthesis.md: the DC servo's
    loops, whose double-precision response is off by up to 130 % below 1e-6 rad/s).  AB13DD's `g0` is kept only
    where its frequency reproduces it to ``tol``.  (AB13DD alone was measured to return a local peak: 5.98 for a
    norm of 6.79, tests/test_analysis.py.)"""
    Ab, Tb = sla.matrix_balance(A, permute=False)
    Bb, Cb = np.linalg.solve(Tb, B), C @ Tb
    g = float(np.linalg.norm(D, 2)) if D.size else 0.0
    pts = [0.0]
    if f0 is not None and math.isfinite(f0) and f0 > 0:
        pts.append(float(f0))
    mags = np.abs(np.linalg.eigvals(A))
    mags = mags[mags > 0]
    grid = np.geomspace(mags.min() / 100.0, mags.max() * 100.0, 400) if mags.size else np.zeros(0)
    first = np.concatenate([pts, mags, grid])
    if f0 is not None and math.isfinite(g0):
        v0 = _resolved_max(A, B, C, D, Ab, Bb, Cb, np.array(pts[-1:]), g, tol)
        if abs(v0 - g0) <= tol * max(abs(g0), 1e-300):
            g = max(g, g0)  # AB13DD reproduced at its frequency
    elif not math.isfinite(g0):
        return math.inf  # a loop on the edge of stability (AB13DD's own answer)
    g = max(g, _resolved_max(A, B, C, D, Ab, Bb, Cb, first, g, tol))
    if not math.isfinite(g):
        return math.inf  # G(0) not finite
    for _ in range(max_iter):
        gam = g * (1.0 + 2.0 * tol)
        w = np.unique(np.concatenate([_crossings(A, B, C, D, gam), _crossings(Ab, Bb, Cb, D, gam)]))
        if w.size == 0:
            return g
        cand = np.concatenate([w, 0.5 * (w[:-1] + w[1:]), [0.5 * w[0]]])
        new = _resolved_max(A, B, C, D, Ab, Bb, Cb, cand, g, tol)
        if new <= g * (1.0 + tol):  # the crossings are rounding: nothing above g by more than tol
            return g
        g = new
    raise SolverError(f"the H∞ norm's level-set iteration did not settle in {max_iter} steps (last {g:.6g})")


def _resolved_max(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, Ab: np.ndarray, Bb: np.ndarray,
                  Cb: np.ndarray, omega: np.ndarray, g: float, tol: float) -> float:
    """The largest ``σ_max(G(jω))`` over `omega`, each value that could exceed ``g (1 + tol)`` resolved to ``tol``.

    Values come from the balanced realization ``(Ab, Bb, Cb, D)`` with :func:`_sigma_max_bounded`; those whose bound
    exceeds ``tol`` of them and that could raise the figure are recomputed by :func:`_sigma_max_refined`, and
    those that refinement does not settle (``cond(jωI − A) u ≳ 1``) in mpmath on the given data at a precision
    chosen from the double bound and confirmed at 20 more digits (``n ≤ MP_MAX_STATES``; above it a
    ``SolverError`` names the unresolved band).  Values that cannot raise the figure are not refined."""
    if omega.size == 0:
        return -math.inf
    s, e = _sigma_max_bounded(Ab, Bb, Cb, D, omega)
    ok = e <= tol * s
    best = max(g, float(np.max(s[ok])) if ok.any() else -math.inf)
    todo = np.flatnonzero(~ok & (s + e > best * (1.0 + tol)))
    if todo.size == 0:
        return float(np.max(s[ok])) if ok.any() else -math.inf
    # the largest candidates first: once they are resolved, the rest can raise the figure only if their double
    # value plus its bound exceeds it (the bound is pessimistic, 1e4-1e5× on a 62-state |S| loop at tol 1e-10:
    # refining every candidate at once took 300 of 463 frequencies there)
    todo = todo[np.argsort(-s[todo])]
    vals = list(s[ok])
    bad = []
    for part in (todo[:_REFINE_FIRST], todo[_REFINE_FIRST:]):
        if part.size and vals:
            part = part[s[part] + e[part] > max(best, max(vals)) * (1.0 + tol)]
        if part.size == 0:
            continue
        r, est = _sigma_max_refined(Ab, Bb, Cb, D, omega[part], tol=tol)
        for i, v, q in zip(part, r, est):
            (vals.append(float(v)) if q <= tol * v else bad.append(i))
    if bad and A.shape[0] > MP_MAX_STATES:
        band = omega[bad]
        raise SolverError(
            f"the H∞ norm is unresolved: σ_max(G(jω)) at {band.size} frequencies in [{band.min():.3g}, "
            f"{band.max():.3g}] rad/s is not resolved to {tol:g} in double precision nor by iterative refinement "
            f"(rounding bound up to {float(np.max(e[bad] / s[bad])):.3g} of the value), and {A.shape[0]} "
            f"states > MP_MAX_STATES = {MP_MAX_STATES} for the extended-precision evaluation")
    for i in bad:
        digits = 20 + int(math.ceil(math.log10(max(e[i] / max(s[i], 1e-300), 1.0) / _U)))
        v1 = _sigma_max_mp(A, B, C, D, float(omega[i]), digits)
        v2 = _sigma_max_mp(A, B, C, D, float(omega[i]), digits + 20)
        if abs(v1 - v2) > tol * abs(v2):
            raise SolverError(f"the H∞ norm is unresolved at ω = {omega[i]:.6g} rad/s even at {digits} digits "
                              f"(σ_max {v1:.10g} vs {v2:.10g} at {digits + 20})")
        vals.append(v2)
    return max(vals) if vals else -math.inf


_U = np.finfo(float).eps / 2  # unit roundoff
_SPLIT = 134217729.0  # 2**27 + 1, Dekker's splitting constant
#: most states for which an evaluation that iterative refinement does not settle is redone in mpmath
MP_MAX_STATES = 40
#: candidates of :func:`_resolved_max` refined first, the largest double values
_REFINE_FIRST = 8


def _sigma_max_bounded(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                       omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``σ_max(G(jω))`` in double precision with a bound of its rounding error, vectorized over `omega`.

    ``x̂`` solves ``M x = B`` (``M = jωI − A``, LAPACK's batched LU); whatever its accuracy, ``x − x̂ = M⁻¹ r`` for the
    exact residual ``r = B − M x̂``, whose computed value has an error ≤ ``γ (|M||x̂| + |B|)``, so
    ``|x − x̂| ≤ |M⁻¹| (|r̂| + γ (|M||x̂| + |B|))`` (the forward error bound of LAPACK's ``xGERFS``, Higham,
    *Accuracy and Stability of Numerical Algorithms*, 2nd ed., §7.2 and §12.1) and
    ``|σ̂ − σ| ≤ ‖Ĝ − G‖₂ ≤ ‖|C| |x − x̂| + γ (|C||x̂| + |D|)‖_F + γ σ̂``, ``γ = 8 (n + 2) u`` (the factor 8 for
    complex arithmetic), to first order in the error of the computed ``M⁻¹``.  It needs ``M⁻¹`` but not the LU
    factors, so every frequency of a chunk is one batched LAPACK call (the per-frequency LU form of this bound,
    ``|M⁻¹| P|L||U| |x̂|``, cost a Python loop: 11 s against 6 s of the session-8 check for |S| on 201 loads)."""
    n, m = B.shape
    k = 8.0 * (n + 2) * _U
    aB, aC, aD = np.abs(B), np.abs(C), np.abs(D)
    aA = np.abs(A)
    s, e = np.empty(len(omega)), np.empty(len(omega))
    step = max(1, _CHUNK // max(n * n, 1))
    for k0 in range(0, len(omega), step):
        w = np.asarray(omega[k0:k0 + step], dtype=float)
        M = 1j * w[:, None, None] * np.eye(n)[None] - A[None]
        X = np.linalg.solve(M, np.broadcast_to(B.astype(complex), (len(w), n, m)))
        Mi = np.linalg.inv(M)
        aX = np.abs(X)
        R = np.abs(B[None] - M @ X)
        aM_aX = aA[None] @ aX + np.abs(w)[:, None, None] * aX  # |M| |x̂| (|jωI − A| ≤ |ω| I + |A|)
        Ex = np.abs(Mi) @ (R + k * (aM_aX + aB[None]))
        G = C[None] @ X + D[None]
        sv = np.linalg.norm(G, 2, axis=(1, 2))
        EG = aC[None] @ Ex + k * (aC[None] @ aX + aD[None])
        s[k0:k0 + step] = sv
        e[k0:k0 + step] = np.linalg.norm(EG, axis=(1, 2)) + k * sv
    return s, e


def _two_sum(a, b):
    s = a + b
    z = s - a
    return s, (a - (s - z)) + (b - z)


def _two_prod(a, b):
    p = a * b
    ah = _SPLIT * a
    ah = ah - (ah - a)
    bh = _SPLIT * b
    bh = bh - (bh - b)
    al, bl = a - ah, b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _dot2(terms) -> np.ndarray:
    """``Σ`` of the terms (arrays, or ``(M, X)`` pairs standing for ``M @ X[k]`` over a stack ``X``) in twice the
    working precision, then rounded (Ogita, Rump and Oishi 2005, Dot2: error-free products and sums; the
    products of a pair are summed pairwise, :func:`_pairwise_dot2`)."""
    s = c = None
    for t in terms:
        p, q = _pairwise_dot2(*t) if isinstance(t, tuple) else (t, 0.0)
        if s is None:
            s, c = p + 0.0, q + np.zeros_like(p)
        else:
            s, err = _two_sum(s, p)
            c = c + (err + q)
    return s + c


#: elements of one chunk of the batched tensors of :func:`_pairwise_dot2` and :func:`_sigma_max_bounded`
_CHUNK = 2_000_000


def _pairwise_dot2(M: np.ndarray, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``M @ X[k]`` for a stack ``X`` of shape ``(K, n, m)`` as an unevaluated sum ``high + low`` in twice the
    working precision: the ``n`` products of each entry by :func:`_two_prod` (error-free), summed by a pairwise
    tree of :func:`_two_sum` (error-free) with the rounding errors accumulated in working precision — the
    accuracy of Dot2 (the low part's own error is of second order, ``⌈log₂ n⌉ u`` of the errors), in
    ``⌈log₂ n⌉`` vectorized levels instead of ``n`` sequential steps (measured: 9× faster on a 62-state
    loop's refinement)."""
    K, n, m = X.shape
    p = M.shape[0]
    hi, lo = np.empty((K, p, m)), np.empty((K, p, m))
    step = max(1, _CHUNK // max(p * n * m, 1))
    Ms = M[None, :, :, None]
    for k0 in range(0, K, step):
        P, Q = _two_prod(Ms, X[k0:k0 + step, None, :, :])  # (k, p, n, m): the products and their errors
        c = Q.sum(axis=2)
        while P.shape[2] > 1:
            if P.shape[2] % 2:
                P = np.concatenate([P, np.zeros(P.shape[:2] + (1,) + P.shape[3:])], axis=2)
            P, e = _two_sum(P[:, :, 0::2], P[:, :, 1::2])
            c = c + e.sum(axis=2)
        hi[k0:k0 + step], lo[k0:k0 + step] = P[:, :, 0], c
    return hi, lo


def _sigma_max_refined(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, omega: np.ndarray,
                       steps: int = 10, tol: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """``σ_max(G(jω))`` by iterative refinement with residuals in twice the working precision.

    ``x`` is kept as an unevaluated sum ``x_h + x_l``; each step computes ``r = B − (jωI − A) x`` and ``G = C x + D``
    by :func:`_dot2` and corrects ``x`` by the double LU solve of ``r`` (mixed-precision refinement, Higham 2002
    §12.1, LAPACK's extra-precise ``xGERFSX``): it converges to twice-working accuracy while ``cond(M) u < 1``.
    A frequency leaves the iteration once a contracting step changed its value by at most ``tol / 100`` of it
    (or ``4u`` with ``tol = 0``): its error estimate is then that change, far below the ``tol`` the caller asks.
    Returns the values and the change of ``‖G‖`` in the last step (``inf`` where the steps did not contract),
    an estimate of the remaining error."""
    K, (n, m) = len(omega), B.shape
    s = np.zeros(K)
    est = np.full(K, math.inf)
    last = np.full(K, math.inf)
    act = np.arange(K)
    xrh, xrl, xih, xil = (np.zeros((K, n, m)) for _ in range(4))
    for _ in range(steps):
        w = omega[act]
        k = len(act)
        M = 1j * w[:, None, None] * np.eye(n)[None] - A[None]
        wv = w[:, None, None]
        Xrh, Xrl, Xih, Xil = xrh[act], xrl[act], xih[act], xil[act]
        # ω x as error-free products too (a plain ω x rounds by u |ω x|, which stalled the refinement at 1e-10 of
        # the value on a 60-state high-gain loop)
        wxi = [*_two_prod(wv, Xih), *_two_prod(wv, Xil)]
        wxr = [-t for t in (*_two_prod(wv, Xrh), *_two_prod(wv, Xrl))]
        rr = _dot2([np.broadcast_to(B, (k, n, m)), (A, Xrh), (A, Xrl), *wxi])
        ri = _dot2([(A, Xih), (A, Xil), *wxr])
        d = np.linalg.solve(M, rr + 1j * ri)
        for h, lo, dd in ((Xrh, Xrl, d.real), (Xih, Xil, d.imag)):
            t, err = _two_sum(h, dd)
            h[...], lo[...] = _two_sum(t, lo + err)
        xrh[act], xrl[act], xih[act], xil[act] = Xrh, Xrl, Xih, Xil
        G = _dot2([np.broadcast_to(D, (k,) + D.shape), (C, Xrh), (C, Xrl)]) + 1j * _dot2([(C, Xih), (C, Xil)])
        new = np.linalg.norm(G, 2, axis=(1, 2))
        change = np.abs(new - s[act]) + np.linalg.norm(C @ d, axis=(1, 2)) * _U  # the correction's own rounding
        la, ea = last[act], est[act]
        est[act] = np.where(change <= 0.5 * la, change, np.where(np.isfinite(la), np.maximum(ea, change), change))
        last[act], s[act] = change, new
        done = (change <= np.maximum(0.01 * tol, 4 * _U) * np.maximum(new, 1e-300)) & (change <= 0.5 * la)
        act = act[~done]
        if act.size == 0:
            break
    return s, est


def _sigma_max_mp(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, w: float, digits: int) -> float:
    """``σ_max(G(jw))`` of the given (exact binary) data in mpmath at `digits` decimal digits."""
    import mpmath

    with mpmath.workdps(digits):
        n = A.shape[0]
        Am, Bm, Cm, Dm = (mpmath.matrix(np.asarray(X, dtype=float).tolist()) for X in (A, B, C, D))
        Mm = mpmath.mpc(0, w) * mpmath.eye(n) - Am
        X = mpmath.matrix(n, Bm.cols)
        for j in range(Bm.cols):
            xj = mpmath.lu_solve(Mm, Bm.column(j))
            for i in range(n):
                X[i, j] = xj[i]
        G = Cm * X + Dm
        if G.rows == 1 or G.cols == 1:
            return float(mpmath.sqrt(sum(abs(G[i, j]) ** 2 for i in range(G.rows) for j in range(G.cols))))
        return float(max(mpmath.svd_c(G, compute_uv=False)))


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
