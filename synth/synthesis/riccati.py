"""Exact H2 and H∞ output-feedback synthesis by Riccati equations, and the standard assumptions.

Where one Riccati problem is the whole design, the LMIs of :mod:`synth.synthesis.lmi` are a slow and
less accurate way to the same answer:

- **H2** (:func:`h2_exact`): one H2 objective, or a weighted sum of squared H2 norms of channels
  that share their inputs ``w`` (``Σ wᵢ ‖T_{zᵢ w}‖₂²`` is the squared H2 norm of the single
  channel ``w → [√w₁ z₁; √w₂ z₂; …]``, so it is ONE LQG problem).  The optimum is the observer
  based controller of the control and filter Riccati equations (Doyle, Glover, Khargonekar,
  Francis 1989; Zhou, Doyle, Glover 1996, ch. 14), solved by scipy's ``solve_continuous_are``
  (with its Hamiltonian balancing) for general cross terms ``D12ᵀC1`` and ``B1D21ᵀ``.
- **H∞** (:func:`hinf_exact`): the γ-suboptimal central controller of SLICOT SB10FD (Glover and
  Doyle 1988 formulas) for a fixed γ.  SLICOT's own γ iteration (SB10AD, python-control's
  ``hinfsyn``) sometimes claims a γ its controller does not achieve, so γ is bisected here on
  the **verified** closed loop: a γ passes when SB10FD returns a controller whose closed loop is
  stable with an H∞ norm (slycot AB13DD) ≤ γ.  The design γ sits slightly above the smallest
  passing γ (like ``γrel`` of RobustAndOptimalControl.jl): the smallest of ``γmin·(1 + rel)``,
  ``rel`` in :data:`GAMMA_REL`, whose controller has no pole faster than the guard radius (else
  the smallest: mixed-sensitivity weights often need fast controller poles at any margin).

Both work on the design plant of :class:`synth.synthesis.lmi.SynthesisProblem` (scaled, ``D22 = 0``).
:func:`check_assumptions` diagnoses a plant that cannot be solved (PBH stabilizability and
detectability naming the mode, ranks of ``D12`` and ``D21``, invariant zeros on the imaginary axis,
fixed modes that no controller moves), like RobustAndOptimalControl.jl's ``hinfassumptions``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from synth.lti import analysis
from synth.exceptions import SynthError
from synth.lti.plant import GeneralizedPlant

#: design margins above the smallest verified γ tried in turn by :func:`hinf_exact`
GAMMA_REL = (1e-3, 1e-2)

#: relative margin by which a necessary condition of :func:`hinf_gamma_test` must fail to count
GAMMA_TEST_MARGIN = 1e-6

#: relative rounding level of a computed Riccati residual (floor of the forward-error estimate of
#: :func:`_indefinite_care`; double precision times a modest growth factor)
RICCATI_ROUNDING = 1e-14

__all__ = ["GAMMA_REL", "GAMMA_TEST_MARGIN", "Assumptions", "check_assumptions", "ExactSolution", "GammaTest",
           "h2_exact", "h2_reference", "hinf_exact", "hinf_gamma_test", "NotExact"]


class NotExact(SynthError, ValueError):
    """The Riccati path does not apply to this plant or channel (the caller falls back to the LMIs)."""


@dataclass(frozen=True)
class Assumptions:
    """The standard assumptions of Riccati H2 / H∞ synthesis on one channel ``w → z``.

    Attributes
    ----------
    stabilizable, detectable : bool
        ``(A, B2)`` stabilizable and ``(C2, A)`` detectable (PBH test on every eigenvalue with
        ``Re λ ≥ 0``).
    d12_full_column_rank, d21_full_row_rank : bool
        Regularity of the channel's ``D12`` and ``D21``.
    no_control_zeros_on_axis, no_filter_zeros_on_axis : bool
        ``[[A − jωI, B2], [C1, D12]]`` has full column rank and ``[[A − jωI, B1], [C2, D21]]`` full
        row rank for all ω (checked on the eigenvalues of A and on the invariant zeros).
    fixed_modes : tuple of complex
        Eigenvalues of A uncontrollable from ``u`` or unobservable from ``y``: closed-loop poles
        for every controller.
    messages : tuple of str
        One line per violated assumption, naming the mode.
    """

    stabilizable: bool
    detectable: bool
    d12_full_column_rank: bool
    d21_full_row_rank: bool
    no_control_zeros_on_axis: bool
    no_filter_zeros_on_axis: bool
    fixed_modes: tuple[complex, ...]
    messages: tuple[str, ...]

    @property
    def solvable(self) -> bool:
        """Whether some controller stabilizes the loop (stabilizable and detectable)."""
        return self.stabilizable and self.detectable

    @property
    def regular(self) -> bool:
        """All assumptions of the Riccati solution hold."""
        return not self.messages


def _rank(M: np.ndarray, rtol: float = 1e-9) -> int:
    if M.size == 0:
        return 0
    s = np.linalg.svd(M, compute_uv=False)
    return int(np.sum(s > rtol * max(s[0], 1e-300)))


def _fmt(lam: complex) -> str:
    lam = complex(lam)
    return f"{lam.real:.4g}{lam.imag:+.4g}j" if abs(lam.imag) > 0 else f"{lam.real:.4g}"


def _axis_zeros(A, B, C, D, scale: float) -> list[complex]:
    """Invariant zeros of ``[[A − sI, B], [C, D]]`` (D of full column rank) within ``1e-7·scale`` of the axis.

    With D of full column rank they are the unobservable modes of ``((I − DD⁺) C, A − B D⁺ C)``.
    """
    n = A.shape[0]
    Dp = np.linalg.pinv(D)
    At = A - B @ Dp @ C
    Ct = (np.eye(D.shape[0]) - D @ Dp) @ C
    out = []
    for z in np.linalg.eigvals(At):
        if abs(z.real) <= 1e-7 * scale and _rank(np.vstack([At - z * np.eye(n), Ct]), 1e-9) < n:
            out.append(complex(z))
    return out


def check_assumptions(P: GeneralizedPlant, wi: Sequence[int] | None = None, zi: Sequence[int] | None = None) -> Assumptions:
    """Check the standard assumptions of H2 / H∞ synthesis on the channel ``w[wi] → z[zi]``.

    Parameters
    ----------
    P : GeneralizedPlant
    wi, zi : sequences of int, optional
        Channel (default all inputs / outputs).

    Returns
    -------
    Assumptions
    """
    wi = list(range(P.nw)) if wi is None else list(wi)
    zi = list(range(P.nz)) if zi is None else list(zi)
    A, B1, B2 = P.A, P.B1[:, wi], P.B2
    C1, C2 = P.C1[zi, :], P.C2
    D12, D21 = P.D12[zi, :], P.D21[:, wi]
    n = P.nx
    msgs: list[str] = []
    ev = np.linalg.eigvals(A) if n else np.zeros(0)
    rho = max(float(np.max(np.abs(ev))) if n else 1.0, 1e-12)
    stab = det = True
    fixed: list[complex] = []
    for lam in ev:
        ctrb = _rank(np.hstack([A - lam * np.eye(n), B2]), 1e-10) == n
        obsv = _rank(np.vstack([A - lam * np.eye(n), C2]), 1e-10) == n
        if not (ctrb and obsv):
            fixed.append(complex(lam))
        if lam.real >= 0 and not ctrb:
            stab = False
            msgs.append(f"(A, B2) is not stabilizable: the mode {_fmt(lam)} (Re >= 0) is uncontrollable from u")
        if lam.real >= 0 and not obsv:
            det = False
            msgs.append(f"(C2, A) is not detectable: the mode {_fmt(lam)} (Re >= 0) is unobservable from y")
    r12 = _rank(D12) == P.nu
    r21 = _rank(D21) == P.ny
    if not r12:
        msgs.append(f"D12 on the channel has rank {_rank(D12)} < nu = {P.nu} (rule: full column rank; "
                    "penalize every control input in z)")
    if not r21:
        msgs.append(f"D21 on the channel has rank {_rank(D21)} < ny = {P.ny} (rule: full row rank; "
                    "every measurement needs its own noise in w)")
    zc = _axis_zeros(A, B2, C1, D12, rho) if r12 and n else []
    zf = _axis_zeros(A.T, C2.T, B1.T, D21.T, rho) if r21 and n else []
    for z in zc:
        msgs.append(f"[[A - sI, B2], [C1, D12]] loses column rank at s = {_fmt(z)} (an invariant zero on the "
                    "imaginary axis: a mode of z that u cannot act on)")
    for z in zf:
        msgs.append(f"[[A - sI, B1], [C2, D21]] loses row rank at s = {_fmt(z)} (an invariant zero on the "
                    "imaginary axis: a disturbance mode that y does not see)")
    return Assumptions(stab, det, r12, r21, not zc, not zf, tuple(fixed), tuple(msgs))


@dataclass(frozen=True)
class ExactSolution:
    """A controller of the Riccati path, in the coordinates of the plant it was computed on.

    Attributes
    ----------
    controller : control.StateSpace
        ``u = K y``.
    claimed : tuple of float
        Per channel: the norm the Riccati solution claims (H2: from the Riccati and observer
        Gramians; H∞: the design γ).
    optimum : float
        H2: the optimal cost ``Σ wᵢ ‖·‖₂²`` of the Riccati formula; H∞: the smallest verified γ
        of the bisection.
    gamma_rel : float
        H∞ only: the design γ relative to ``optimum`` minus 1 (0 for H2).
    evaluations : int
        H∞ only: SB10FD calls of the bisection (1 for H2).
    """

    controller: control.StateSpace
    claimed: tuple[float, ...]
    optimum: float
    gamma_rel: float = 0.0
    evaluations: int = 1


def _care(A, B, Q, R, S):
    try:
        X = sla.solve_continuous_are(A, B, Q, R, s=S)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise NotExact(f"the Riccati equation has no stabilizing solution ({exc})") from exc
    if not np.all(np.isfinite(X)):
        raise NotExact("the Riccati solution is not finite")
    return 0.5 * (X + X.T)


def h2_exact(P: GeneralizedPlant, wi: Sequence[int], channels: Sequence[tuple[Sequence[int], float]],
             input_noise: float = 0.0, noise_scale: float = 1.0) -> ExactSolution:
    """Exact minimizer of ``Σ weight_i ‖T_{z_i w}‖₂²`` over channels sharing the inputs ``w[wi]``.

    With ``input_noise = q > 0`` the filter Riccati equation gets the fictitious process noise
    ``q² B2 B2ᵀ`` at the plant input (robustness recovery at the input, Doyle and Stein 1979/1981):
    a suboptimal controller that gives up some H2 cost for robustness to plant changes at the input.
    ``noise_scale = k > 1`` inflates the measurement noise seen by the filter (``k D21``): a slower
    estimator, i.e. slower controller poles.  With either knob the claims are the channel norms of
    the true loop (closed-loop Gramian on ``P``).

    Parameters
    ----------
    P : GeneralizedPlant
        Design plant (``D22`` is ignored: design for ``D22 = 0`` and loop-shift afterwards).
    wi : sequence of int
        The common inputs.
    channels : sequence of (zi, weight)
        Output indices and weight (>= 0) of each H2 channel; the claimed value of each is its
        (unsquared) H2 norm.
    input_noise : float
        Intensity ``q`` (in the units of ``u``) of the fictitious input noise (0: the optimum).
    noise_scale : float
        Factor ``k ≥ 1`` on ``D21`` in the filter Riccati equation (1: the optimum).

    Returns
    -------
    ExactSolution

    Raises
    ------
    NotExact
        Feedthrough ``D11 ≠ 0`` on a weighted channel, ``D12`` / ``D21`` not of full rank, or no
        stabilizing Riccati solution.
    """
    wl = list(wi)
    rows, gains = [], []
    for zi, wt in channels:
        if wt > 0:
            rows.extend(zi)
            gains.extend([math.sqrt(wt)] * len(zi))
    if not rows:
        raise NotExact("no H2 channel has a positive weight")
    g = np.asarray(gains)[:, None]
    A, B1, B2 = P.A, P.B1[:, wl], P.B2
    C1, D12 = g * P.C1[rows, :], g * P.D12[rows, :]
    C2, D21 = P.C2, P.D21[:, wl]
    for zi, _wt in channels:
        if np.any(P.D11[np.ix_(list(zi), wl)] != 0):
            raise NotExact("an H2 channel has feedthrough D11 != 0 (the LMI path cancels it with D_K)")
    R = D12.T @ D12
    V = D21 @ D21.T
    for M, name in ((R, "D12ᵀD12"), (V, "D21D21ᵀ")):
        if M.size and np.linalg.cond(M) > 1e12:
            raise NotExact(f"{name} is singular (condition number {np.linalg.cond(M):.3g})")
    X = _care(A, B2, C1.T @ C1, R, C1.T @ D12)
    kf = float(noise_scale)
    Vf = kf**2 * V
    Yf = _care(A.T, C2.T, B1 @ B1.T + input_noise**2 * (B2 @ B2.T), Vf, kf * B1 @ D21.T)
    F = -np.linalg.solve(R, B2.T @ X + D12.T @ C1)
    L = -np.linalg.solve(Vf, (Yf @ C2.T + kf * B1 @ D21.T).T).T
    AK = A + B2 @ F + L @ C2
    K = control.ss(AK, -L, F, np.zeros((P.nu, P.ny)))
    # claims from the Riccati solutions: x = x̂ + e, e has covariance Yf, x̂ covariance Z with
    # (A + B2 F) Z + Z (A + B2 F)ᵀ + L V Lᵀ = 0, and the two are uncorrelated (orthogonality)
    claimed = []
    if input_noise == 0.0 and kf == 1.0:
        Z = sla.solve_continuous_lyapunov(A + B2 @ F, -(L @ V @ L.T))
        for zi, _wt in channels:
            c1, d12 = P.C1[list(zi), :], P.D12[list(zi), :]
            ce = c1 + d12 @ F
            v = float(np.trace(c1 @ Yf @ c1.T) + np.trace(ce @ Z @ ce.T))
            claimed.append(math.sqrt(max(v, 0.0)))
        J = float(np.trace(B1.T @ X @ B1) + np.trace(F @ Yf @ F.T @ R))
    else:  # the true loop's Gramian in (x, x̂) coordinates
        n = P.nx
        Acl = np.block([[A, B2 @ F], [-L @ C2, AK]])
        Bcl = np.vstack([B1, -L @ D21])
        W = sla.solve_continuous_lyapunov(Acl, -(Bcl @ Bcl.T))
        J = 0.0
        for zi, wt in channels:
            Ccl = np.hstack([P.C1[list(zi), :], P.D12[list(zi), :] @ F])
            v = max(float(np.trace(Ccl @ W @ Ccl.T)), 0.0)
            claimed.append(math.sqrt(v))
            J += wt * v
        del n
    return ExactSolution(K, tuple(claimed), J)


def _sb10fd(P: GeneralizedPlant, wl, zl, gamma: float) -> control.StateSpace | None:
    from slycot import sb10fd
    from slycot.exceptions import SlycotError

    B = np.hstack([P.B1[:, wl], P.B2])
    C = np.vstack([P.C1[zl, :], P.C2])
    D = np.block([[P.D11[np.ix_(zl, wl)], P.D12[zl, :]], [P.D21[:, wl], np.zeros((P.ny, P.nu))]])
    try:
        AK, BK, CK, DK, _rc = sb10fd(P.nx, B.shape[1], C.shape[0], P.nu, P.ny, gamma, P.A, B, C, D)
    except (SlycotError, ValueError, ArithmeticError):
        return None
    if not all(np.all(np.isfinite(M)) for M in (AK, BK, CK, DK)):
        return None
    return control.ss(AK, BK, CK, DK)


def _hinf_of(P: GeneralizedPlant, wl, zl, K: control.StateSpace) -> float:
    sub = P.channel(w=[P.w[i] for i in wl], z=[P.z[i] for i in zl])
    cl = sub.lft(control.ss(K.A, K.B, K.C, K.D, inputs=list(P.y), outputs=list(P.u)))
    if analysis.spectral_abscissa(cl) >= 0:
        return math.inf
    return float(analysis.hinfnorm(cl))


def hinf_exact(P: GeneralizedPlant, wi: Sequence[int], zi: Sequence[int], *, guard_radius: float | None = None,
               rtol: float = 1e-3, max_evals: int = 80) -> ExactSolution:
    """H∞ synthesis on ``w[wi] → z[zi]``: SB10FD at a γ bisected on the verified closed loop.

    Parameters
    ----------
    P : GeneralizedPlant
        Design plant (``D22`` ignored, as in :func:`h2_exact`).
    wi, zi : sequences of int
        The channel.
    guard_radius : float, optional
        Largest acceptable ``|s|`` of a controller pole (rad/s) for choosing the design γ.
    rtol : float
        Relative width of the final γ bracket.
    max_evals : int
        Limit on SB10FD calls.

    Returns
    -------
    ExactSolution
        ``claimed`` = (design γ,), ``optimum`` = smallest verified γ found.

    Raises
    ------
    NotExact
        When no γ up to 1e12 passes (the assumptions fail or SLICOT fails).
    """
    wl, zl = list(wi), list(zi)
    evals = 0

    def passes(gam: float):
        nonlocal evals
        evals += 1
        K = _sb10fd(P, wl, zl, gam)
        if K is None:
            return None, math.inf
        v = _hinf_of(P, wl, zl, K)
        return (K if v <= gam * (1 + 1e-9) else None), v

    # start from the open-loop feedthrough scale, grow until a γ passes
    d11 = P.D11[np.ix_(zl, wl)]
    gam = max(float(np.linalg.norm(d11, 2)) * 1.01 if d11.size else 0.0, 1.0)
    K_hi, v = passes(gam)
    lo = 0.0
    while K_hi is None:
        lo = gam
        gam = max(gam * 4.0, v * 1.01 if math.isfinite(v) else 0.0)
        if gam > 1e12 or evals >= max_evals:
            raise NotExact(f"SLICOT SB10FD found no verified γ-suboptimal controller up to γ = {gam:.3g}")
        K_hi, v = passes(gam)
    hi = min(gam, v) if v > 0 else gam
    hi = gam
    if lo == 0.0:
        # shrink towards the optimum
        g2 = hi
        while evals < max_evals:
            g2 = g2 / 2.0
            K2, v2 = passes(g2)
            if K2 is None:
                lo = g2
                break
            hi, K_hi = g2, K2
            if g2 < 1e-12:
                lo = 0.0
                break
    while evals < max_evals and lo > 0 and hi / lo - 1 > rtol:
        mid = math.sqrt(hi * lo)
        Km, _vm = passes(mid)
        if Km is None:
            lo = mid
        else:
            hi, K_hi = mid, Km
    gmin = hi
    # design γ: the smallest margin whose controller has no pole beyond the guard radius; when none
    # has, the smallest margin (the guard cannot be met near the optimum: the plant's weights need
    # the fast poles, and a larger margin would cost H∞ performance for nothing)
    candidates = []
    for rel in GAMMA_REL:
        Kc, _ = passes(gmin * (1 + rel))
        if Kc is None:
            continue
        fast = float(np.max(np.abs(np.linalg.eigvals(Kc.A)))) if Kc.nstates else 0.0
        candidates.append((rel, Kc, fast))
        if guard_radius is None or fast <= guard_radius:
            break
    if not candidates:
        chosen, chosen_rel = K_hi, 0.0
    else:
        ok = [c for c in candidates if guard_radius is None or c[2] <= guard_radius]
        chosen_rel, chosen, _ = ok[0] if ok else candidates[0]
    return ExactSolution(chosen, (gmin * (1 + chosen_rel),), gmin, chosen_rel, evals)


@dataclass(frozen=True)
class GammaTest:
    """Outcome of :func:`hinf_gamma_test`.

    Attributes
    ----------
    gamma : float
        The level tested.
    admissible : bool or None
        False: a necessary condition for a stabilizing controller with ``‖T_zw‖∞ < γ`` fails
        clearly, so ``γ ≤ γ*`` (a lower bound on the optimal H∞ norm); True: all conditions hold
        (a γ-suboptimal controller exists); None: inconclusive (assumptions fail, a Riccati
        equation has no stabilizing solution or a condition is within the margin).
    reason : str
        The condition that decided (or why the test is inconclusive).
    """

    gamma: float
    admissible: bool | None
    reason: str


def _symplectic_balance(H: np.ndarray) -> np.ndarray:
    """The diagonal ``d`` (powers of two) of a state scaling ``x = diag(d) x̃`` that balances a Hamiltonian.

    Osborne balancing (LAPACK gebal) of ``|H|`` without its diagonal, made symplectic as in scipy's
    ``solve_continuous_are`` (Benner 1999): ``T = diag(d, 1/d)`` with ``d`` from the mean of the
    logarithms of the two halves, so that ``T⁻¹HT`` is again Hamiltonian (the plant in the
    coordinates ``x̃``).
    """
    n = H.shape[0] // 2
    M = np.abs(H)
    np.fill_diagonal(M, 0.0)
    if not np.any(M):
        return np.ones(n)
    _, (sca, _p) = sla.matrix_balance(M, permute=False, separate=True)
    ls = np.log2(np.asarray(sca, dtype=float))
    return np.exp2(-np.round((ls[n:] - ls[:n]) / 2))


def _indefinite_care(A, B, Q, R, S, *, with_scaling: bool = False):
    """Stabilizing solution of ``AᵀX + XA − (XB + S) R⁻¹ (BᵀX + Sᵀ) + Q = 0`` (R indefinite), or None.

    Schur method on the Hamiltonian ``[[F, −B R⁻¹ Bᵀ], [−(Q − S R⁻¹ Sᵀ), −Fᵀ]]``, ``F = A − B R⁻¹ Sᵀ``
    (Laub 1979), after a symplectic diagonal balancing (:func:`_symplectic_balance`: the state
    scaling ``x = diag(d) x̃``): its ordered real Schur form gives the stable invariant subspace
    ``[U1; U2]`` and ``X̃ = U2 U1⁻¹`` in the balanced coordinates, ``X = X̃ / (d dᵀ)``.  None when the
    balanced Hamiltonian has eigenvalues within ``1e-9·‖H̃‖`` of the imaginary axis, ``U1`` is
    singular, the solution is not finite or not symmetric, its residual is not small (balanced
    coordinates) or the closed-loop matrix ``A − B R⁻¹ (BᵀX + Sᵀ)`` is not Hurwitz.  (scipy's
    ``solve_continuous_are`` gives the same solution; on this machine its triangular solves take
    milliseconds on 6 × 6 systems, which the strip-first solve of the LMIs pays four times.)
    Without the balancing the test failed on every mixed-sensitivity plant of the library: their
    near-integrator weights (poles −2.5e-5 … −2e-7) put ``‖H‖`` at 1e9 … 5e21 (A-balanced plant),
    and the criteria relative to it rejected well-separated eigenvalues (±0.017 on S&P Ex. 3.8).

    With ``with_scaling`` the triple ``(X, d, (Ã_c, r))`` (``X̃ = d X d`` is the balanced solution, ``Ã_c``
    its closed-loop matrix and ``r = max(‖residual‖, RICCATI_ROUNDING·scale)``, the inputs of
    :func:`_forward_error`), else ``X``.
    """
    n = A.shape[0]
    if n == 0:
        return (np.zeros((0, 0)), np.ones(0), (np.zeros((0, 0)), 0.0)) if with_scaling else np.zeros((0, 0))
    try:
        RiBt = np.linalg.solve(R, B.T)
        RiSt = np.linalg.solve(R, S.T)
    except np.linalg.LinAlgError:
        return None
    F = A - B @ RiSt
    H = np.block([[F, -B @ RiBt], [-(Q - S @ RiSt), -F.T]])
    if not np.all(np.isfinite(H)):
        return None
    d = _symplectic_balance(H)
    t = np.concatenate([d, 1.0 / d])
    Hb = H * (t[None, :] / t[:, None])  # T⁻¹ H T, T = diag(d, 1/d)
    hn = max(float(np.linalg.norm(Hb, 1)), 1e-300)
    try:
        T, U, sdim = sla.schur(Hb, output="real", sort="lhp")
    except (np.linalg.LinAlgError, ValueError):
        return None
    ev = np.linalg.eigvals(T) if T.size else np.zeros(0)
    if sdim != n or np.min(np.abs(ev.real)) <= 1e-9 * hn:
        return None
    U1, U2 = U[:n, :n], U[n:, :n]
    if np.linalg.cond(U1) > 1e12:
        return None
    Xb = np.linalg.solve(U1.T, U2.T).T
    if not np.all(np.isfinite(Xb)):
        return None
    # the balanced plant: A → A/d·d, B → B/d, Q → dQd, S → dS
    Ab = A * (d[None, :] / d[:, None])
    Bb, Qb, Sb = B / d[:, None], Q * (d[:, None] * d[None, :]), S * d[:, None]
    # symmetry relative to ‖X̃‖ or, for a (nearly) zero solution, ‖Q̃‖/‖Ã‖ (S&P Ex. 3.8: Y∞ = 0, the
    # computed one 1e-17 with an asymmetry of its own size, was rejected)
    xs = max(float(np.linalg.norm(Xb, 1)), float(np.linalg.norm(Qb, 1)) / max(float(np.linalg.norm(Ab, 1)), 1e-300),
             1e-300)
    if np.linalg.norm(Xb - Xb.T, 1) > 1e-8 * xs:
        return None
    Xb = 0.5 * (Xb + Xb.T)
    Gb = RiBt / d[None, :] @ Xb + RiSt * d[None, :]  # R⁻¹(BbᵀXb + Sbᵀ)
    res = Ab.T @ Xb + Xb @ Ab - (Xb @ Bb + Sb) @ Gb + Qb
    scale = max(np.linalg.norm(Ab.T @ Xb, 1), np.linalg.norm(Qb, 1), np.linalg.norm((Xb @ Bb + Sb) @ Gb, 1), 1e-300)
    rn = float(np.linalg.norm(res, 1))
    if not rn <= 1e-8 * scale:
        return None
    Ac = Ab - Bb @ Gb
    if np.max(np.linalg.eigvals(Ac).real) >= 0:
        return None
    X = Xb / (d[:, None] * d[None, :])
    return (X, d, (Ac, max(rn, RICCATI_ROUNDING * scale))) if with_scaling else X


def _forward_error(Ac: np.ndarray, residual: float) -> float:
    """First-order forward error of a Riccati solution: ``‖L⁻¹‖·residual``.

    ``L(Δ) = AcᵀΔ + ΔAc`` is the Lyapunov operator of the closed loop ``Ac``; ``‖L⁻¹‖ ≥ ‖Z‖`` with
    ``AcᵀZ + ZAc = −I`` (used as the estimate).  Slow or nearly defective closed-loop modes (fixed
    modes near the axis) make it large.
    """
    try:
        Z = sla.solve_continuous_lyapunov(Ac.T, -np.eye(Ac.shape[0]))
    except (np.linalg.LinAlgError, ValueError):
        return math.inf
    z = float(np.linalg.norm(Z, 2))
    return z * residual if math.isfinite(z) else math.inf


def h2_reference(P: GeneralizedPlant, wi: Sequence[int], zi: Sequence[int]) -> float | None:
    """The optimal H2 norm of the strictly proper part of ``w[wi] → z[zi]``: a scale, not a claim.

    The control and filter Riccati equations (general cross terms) by the Schur method of
    :func:`_indefinite_care` (a few milliseconds at n = 6, where scipy's ``solve_continuous_are``
    took 16 ms per equation on the loaded machine), ``D11`` ignored.  The LMI path normalizes its
    performance channels by it (:func:`synth.synthesis.scaling.performance_scale`): on the bench's
    high-gain random plants (H2 optima 257, 8.7e4, 2.6e3) the unnormalized LMI cost ``ν = ‖T‖₂²``
    reached 7.6e9 and Clarabel failed.

    Parameters
    ----------
    P : GeneralizedPlant
        Design plant (``D22`` ignored).
    wi, zi : sequences of int
        The channel.

    Returns
    -------
    float or None
        The norm, or None where it is not defined (``D12`` / ``D21`` rank deficient on the
        channel, no stabilizing Riccati solution, a non-finite or non-positive value).
    """
    wl, zl = list(wi), list(zi)
    if P.nx == 0 or not wl or not zl:
        return None
    A, B1, B2 = P.A, P.B1[:, wl], P.B2
    C1, C2, D12, D21 = P.C1[zl, :], P.C2, P.D12[zl, :], P.D21[:, wl]
    R, V = D12.T @ D12, D21 @ D21.T
    for M in (R, V):
        if M.size == 0 or np.linalg.cond(M) > 1e12:
            return None
    X = _indefinite_care(A, B2, C1.T @ C1, R, C1.T @ D12)
    Y = _indefinite_care(A.T, C2.T, B1 @ B1.T, V, B1 @ D21.T) if X is not None else None
    if X is None or Y is None:
        return None
    F = -np.linalg.solve(R, B2.T @ X + D12.T @ C1)
    J = float(np.trace(B1.T @ X @ B1) + np.trace(F @ Y @ F.T @ R))
    return math.sqrt(J) if math.isfinite(J) and J > 0 else None


def hinf_gamma_test(P: GeneralizedPlant, wi: Sequence[int], zi: Sequence[int], gamma: float, *,
                    margin: float = GAMMA_TEST_MARGIN, check: bool = True) -> GammaTest:
    """Whether a stabilizing controller with ``‖T_zw‖∞ < γ`` can exist, by the Riccati conditions.

    The conditions of Glover and Doyle (1988) in the general form of Green and Limebeer (1995,
    Thm. 8.3.2; Zhou, Doyle, Glover 1996, sec. 17.3), which need no normalization of ``D12`` and
    ``D21``: with ``D1• = [D11 D12]``, ``D•1 = [D11; D21]`` on the channel,

    1. ``σ̄((I − D12 D12⁺) D11) < γ`` and ``σ̄(D11 (I − D21⁺ D21)) < γ`` (the feedthrough no
       controller can cancel);
    2. the full-information Riccati equation with ``R = D1•ᵀD1• − diag(γ²I, 0)``, ``S = C1ᵀD1•``
       on ``(A, [B1 B2], C1ᵀC1)`` has a stabilizing solution ``X∞ ⪰ 0``;
    3. the dual (filter) equation on ``(Aᵀ, [C1; C2]ᵀ, B1B1ᵀ)`` with ``R̃ = D•1D•1ᵀ − diag(γ²I, 0)``,
       ``S̃ = B1D•1ᵀ`` has a stabilizing solution ``Y∞ ⪰ 0``;
    4. ``ρ(X∞ Y∞) < γ²``.

    Under the standard assumptions (:func:`check_assumptions` regular) they are necessary and
    sufficient.  A condition counts as failed only when it fails by the relative ``margin``
    (1, 4: ``σ̄ ≥ γ(1 + margin)``, ``ρ ≥ γ²(1 + margin)``; 2, 3: an eigenvalue of ``X∞`` / ``Y∞``
    below ``−margin`` times the larger of its norm and ``‖C1ᵀC1‖/‖A‖`` / ``‖B1B1ᵀ‖/‖A‖``); a Riccati equation without a verified stabilizing solution makes the
    test inconclusive rather than failed.  Unlike SLICOT SB10FD (which returns a controller for
    any γ, so that only verifying its loop decides) this decides ``γ < γ*`` from the plant alone:
    ``admissible is False`` makes ``γ`` a lower bound on the optimal H∞ norm.

    Parameters
    ----------
    P : GeneralizedPlant
        Design plant (``D22`` ignored, as in :func:`h2_exact`).
    wi, zi : sequences of int
        The channel.
    gamma : float
        Level to test (> 0).
    margin : float
        Relative margin of a failure.
    check : bool
        Check the standard assumptions first (False: the caller has, for a series of tests).

    Returns
    -------
    GammaTest
    """
    wl, zl = list(wi), list(zi)
    g = float(gamma)
    if not (math.isfinite(g) and g > 0):
        return GammaTest(g, None, f"gamma must be finite and > 0, got {gamma}")
    asm = check_assumptions(P, wl, zl) if check else None
    if asm is not None and not asm.regular:
        return GammaTest(g, None, "the standard assumptions fail: " + "; ".join(asm.messages))
    A, B1, B2 = P.A, P.B1[:, wl], P.B2
    C1, C2 = P.C1[zl, :], P.C2
    D11, D12, D21 = P.D11[np.ix_(zl, wl)], P.D12[zl, :], P.D21[:, wl]
    nw, nz = len(wl), len(zl)
    # 1. feedthrough that no controller can cancel
    s12 = float(np.linalg.norm(D11 - D12 @ np.linalg.pinv(D12) @ D11, 2)) if D11.size else 0.0
    s21 = float(np.linalg.norm(D11 - D11 @ np.linalg.pinv(D21) @ D21, 2)) if D11.size else 0.0
    if max(s12, s21) >= g * (1 + margin):
        return GammaTest(g, False, f"uncancellable feedthrough σ̄ = {max(s12, s21):.6g} >= γ")
    if max(s12, s21) >= g * (1 - margin):
        return GammaTest(g, None, f"uncancellable feedthrough σ̄ = {max(s12, s21):.6g} within the margin of γ")
    D1 = np.hstack([D11, D12])
    R = D1.T @ D1
    R[:nw, :nw] -= g * g * np.eye(nw)
    sx = _indefinite_care(A, np.hstack([B1, B2]), C1.T @ C1, R, C1.T @ D1, with_scaling=True)
    if sx is None:
        return GammaTest(g, None, "the full-information Riccati equation has no verified stabilizing solution")
    Dd = np.vstack([D11, D21])
    Rt = Dd @ Dd.T
    Rt[:nz, :nz] -= g * g * np.eye(nz)
    sy = _indefinite_care(A.T, np.vstack([C1, C2]).T, B1 @ B1.T, Rt, B1 @ Dd.T, with_scaling=True)
    if sy is None:
        return GammaTest(g, None, "the filter Riccati equation has no verified stabilizing solution")
    X, Y = sx[0], sy[0]
    # semidefiniteness in the balanced coordinates of each equation (the inertia does not depend on
    # them), against the larger of: margin × the solution's scale (‖X̃‖ or, when X̃ is (nearly) zero,
    # ‖Q̃‖/‖Ã‖: an eigenvalue −1e-16 of a zero Y∞ is round-off) and the forward-error estimate of X̃
    # (S&P Ex. 2.11 design 2, a nearly defective fixed mode at −1e-3: Y∞ had an eigenvalue −3e-6 at
    # 1.01·γ*, within its error estimate; counted as a failure it claimed an achievable γ infeasible)
    for (M, d, fe), (At, Qm), name in ((sx, (A, C1.T @ C1), "X∞"), (sy, (A.T, B1 @ B1.T), "Y∞")):
        Mb = M * (d[:, None] * d[None, :])
        ev = np.linalg.eigvalsh(Mb) if Mb.size else np.zeros(1)
        ab = max(float(np.linalg.norm(At * (d[None, :] / d[:, None]), 2)) if At.size else 0.0, 1e-300)
        qb = float(np.linalg.norm(Qm * (d[:, None] * d[None, :]), 2)) if Qm.size else 0.0
        scale = max(abs(ev[-1]), abs(ev[0]), qb / ab)
        if not ev[0] < -margin * scale:
            continue
        err = _forward_error(*fe)  # only where it decides (a Lyapunov solve)
        tol = max(margin * scale, err)
        if ev[0] < -tol:
            return GammaTest(g, False, f"{name} is not positive semidefinite (eigenvalue {ev[0]:.3g} of the "
                                       f"balanced solution, beyond its error estimate {tol:.3g})")
        return GammaTest(g, None, f"{name} has an eigenvalue {ev[0]:.3g} (balanced) within its error "
                                  f"estimate {err:.3g}: semidefiniteness undecided")
    rho = float(np.max(np.abs(np.linalg.eigvals(X @ Y)))) if X.size else 0.0
    if rho >= g * g * (1 + margin):
        return GammaTest(g, False, f"ρ(X∞Y∞) = {rho:.6g} >= γ² = {g * g:.6g}")
    if rho >= g * g * (1 - margin):
        return GammaTest(g, None, f"ρ(X∞Y∞) = {rho:.6g} within the margin of γ² = {g * g:.6g}")
    return GammaTest(g, True, f"X∞, Y∞ ⪰ 0 and ρ(X∞Y∞) = {rho:.6g} < γ² = {g * g:.6g}")
