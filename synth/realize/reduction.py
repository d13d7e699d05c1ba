"""Controller order reduction: balanced, closed-loop frequency-weighted and coprime-factor truncation.

Controllers map the measurements ``y`` to the force ``u`` with **u = K y** (positive feedback, as
``StateSpace.lft``).  Every reduced controller keeps the signal names and the feedthrough ``D`` of
the original.

Methods
-------
``"balanced"``
    Stable/unstable split with a damping margin (poles with ``Re p >= -margin |p|`` -- unstable,
    marginal or barely damped like the truck's rear-axle hop at ``-0.0035 ± 60.6j`` -- are *kept*
    exactly), square-root balanced truncation of the stable part by SLICOT ``AB09AD``.  A-priori
    bound ``||K - K_r||_∞ <= 2 Σ_{i>r_s} σ_i`` (Enns 1984; Glover 1984).
``"weighted"``
    Frequency-weighted balanced truncation (Enns 1984) of the stable part with the closed-loop
    **performance** weights: to first order the closed loop changes by
    ``T_zd Δ T_yw`` where ``Δ = K_r - K``, ``T_yw`` is the closed-loop map from ``w`` to ``y`` and
    ``T_zd`` the map from a disturbance ``d`` added to ``u`` to ``z`` (Anderson & Liu 1989,
    "Controller reduction: concepts and approaches", IEEE TAC 34(8)).  Needs a plant with ``w, z``.
``"stability"``
    Frequency-weighted truncation with the one-sided **stability** weight ``T_yd = G (I - K G)^{-1}``
    on the input of ``Δ``: ``K_r`` stabilizes the plant if ``Δ`` is stable (the unstable part is
    kept) and ``||Δ T_yd||_∞ < 1`` (small gain on ``I - K_r G = (I - Δ T_yd)(I - K G)``; Zhou, Doyle &
    Glover 1996, ch. 19).
``"coprime"``
    Balanced truncation of the normalized left coprime factors ``K = M̃^{-1} Ñ``
    (Zhou, Doyle & Glover 1996, sec. 13.8; Meyer 1990); no split is needed, so it also handles
    unstable controllers.  A-priori bound on the factor error
    ``||[Ñ - Ñ_r, M̃ - M̃_r]||_∞ <= 2 Σ_{i>r} σ_i`` (all ``σ_i < 1``).

SLICOT's frequency-weighted routine ``AB09ID`` is not exposed by slycot 0.7.1, so the weighted
Gramians are computed here from the augmented Lyapunov equations (scipy) and balanced by the
square-root method.  Enns' method does not guarantee a stable reduced stable part; the
``variant="wsl"`` option (Wang, Sreeram & Liu 1999, Automatica 35) replaces the indefinite
"input" terms of the weighted Lyapunov equations by their absolute values, which guarantees it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import control
import numpy as np
import scipy.linalg as sla
import slycot

from synth.lti.plant import ssdata
from synth.exceptions import (
    DimensionError,
    ParameterError,
    RealizationError,
    SynthError,
    VerificationError,
)

__all__ = [
    "Reduced",
    "ReductionRow",
    "ReductionResult",
    "stable_unstable_split",
    "hankel_singular_values",
    "balanced_truncation",
    "weighted_truncation",
    "coprime_factors",
    "coprime_truncation",
    "closed_loop_weights",
    "reduce_controller",
    "objective_metrics",
    "METHODS",
]

#: Reduction methods known to :func:`reduce_controller`.
METHODS = ("balanced", "weighted", "stability", "coprime")

Metrics = Callable[[control.StateSpace], Mapping[str, float]]


# ---------------------------------------------------------------------------------------------
# helpers


def _check_K(K: Any, name: str = "K") -> control.StateSpace:
    if not isinstance(K, control.StateSpace):
        raise ParameterError(f"{name} must be a control.StateSpace, got {type(K).__name__}")
    if not K.isctime(strict=True):
        raise ParameterError(f"{name} must be continuous-time (dt = 0), got dt = {K.dt}")
    return K


def _check_margin(margin: float) -> float:
    margin = float(margin)
    if not (0 <= margin < 1):
        raise ParameterError(f"margin (a damping ratio) must be in [0, 1), got {margin}")
    return margin


def _ss(A, B, C, D, like: control.StateSpace, name: str | None = None) -> control.StateSpace:
    """StateSpace with the names of ``like`` (zero-state systems allowed)."""
    n = int(np.shape(A)[0]) if np.size(A) else 0
    return control.StateSpace(
        np.asarray(A, float).reshape(n, n),
        np.asarray(B, float).reshape(n, like.ninputs),
        np.asarray(C, float).reshape(like.noutputs, n),
        np.asarray(D, float).reshape(like.noutputs, like.ninputs),
        0,
        inputs=list(like.input_labels),
        outputs=list(like.output_labels),
        name=name or like.name,
    )


def _is_kept(p: complex, margin: float, abs_tol: float) -> bool:
    """A pole goes to the kept ("unstable") part if it is not damped by at least ``margin``."""
    return p.real >= -margin * abs(p) - abs_tol


def _psd_factor(P: np.ndarray) -> np.ndarray:
    """``R`` with ``R Rᵀ = P`` for a symmetric positive semidefinite ``P`` (negative eigenvalues from
    rounding are set to zero)."""
    lam, U = np.linalg.eigh((P + P.T) / 2)
    return U * np.sqrt(np.clip(lam, 0.0, None))


def _abs_sym(X: np.ndarray) -> np.ndarray:
    lam, U = np.linalg.eigh((X + X.T) / 2)
    return (U * np.abs(lam)) @ U.T


def _sqrt_balance(A, B, C, P, Q, order: int, rtol: float = 1e-13):
    """Square-root balanced truncation with Gramians ``P``, ``Q``.

    Returns ``(Ar, Br, Cr, sigma, order_used)``; the order is lowered when the (weighted) Hankel
    singular values below ``rtol σ_1`` make the realization numerically non-minimal.
    """
    R = _psd_factor(P)
    L = _psd_factor(Q)
    U, s, Vt = np.linalg.svd(L.T @ R)
    if s.size == 0 or s[0] == 0:
        order_used = 0
    else:
        order_used = int(min(order, np.sum(s > rtol * s[0])))
    r = order_used
    if r == 0:
        return np.zeros((0, 0)), np.zeros((0, B.shape[1])), np.zeros((C.shape[0], 0)), s, 0
    si = 1.0 / np.sqrt(s[:r])
    Tl = (si[:, None] * U[:, :r].T) @ L.T
    Tr = R @ (Vt[:r].T * si[None, :])
    return Tl @ A @ Tr, Tl @ B, C @ Tr, s, r


def _slycot_bt(A, B, C, order: int):
    """SLICOT AB09AD square-root balanced truncation of a stable (A, B, C).

    Returns ``(Ar, Br, Cr, hsv, order_used)``.
    """
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if n == 0:
        return A, B, C, np.zeros(0), 0
    try:
        # AB09AD returns early (without the Hankel singular values) for nr = 0: ask for one
        # state and drop it then
        nr, Ar, Br, Cr, hsv = slycot.ab09ad("C", "B", "N", n, m, p, A.copy(), B.copy(), C.copy(),
                                            nr=max(order, 1), tol=0.0)
    except slycot.exceptions.SlycotError as exc:  # pragma: no cover - stable input is checked
        raise RealizationError(f"SLICOT AB09AD failed on the stable part: {exc}") from exc
    if order == 0:
        return A[:0, :0], B[:0], C[:, :0], np.asarray(hsv), 0
    return Ar[:nr, :nr], Br[:nr], Cr[:, :nr], np.asarray(hsv), int(nr)


@dataclass(frozen=True)
class Reduced:
    """One reduced controller.

    Attributes
    ----------
    controller : control.StateSpace
        ``K_r`` (``u = K_r y``), names and ``D`` of ``K``.
    order : int
        Its number of states.
    method : str
        ``"balanced"``, ``"weighted"``, ``"stability"`` or ``"coprime"``.
    n_kept : int
        States kept exactly (the unstable / barely damped part; 0 for ``"coprime"``).
    hsv : numpy.ndarray
        The (weighted, or coprime-factor) Hankel singular values of the part that was truncated,
        descending.
    error_bound : float
        A-priori bound: ``2 Σ`` of the discarded ``hsv`` (for ``"coprime"`` it bounds the factor
        error; for the weighted methods it is the Enns error indicator, not a guaranteed bound).
    """

    controller: control.StateSpace
    order: int
    method: str
    n_kept: int
    hsv: np.ndarray
    error_bound: float


# ---------------------------------------------------------------------------------------------
# stable / unstable split and plain balanced truncation


def stable_unstable_split(
    K: control.StateSpace, *, margin: float = 1e-3
) -> tuple[control.StateSpace, control.StateSpace]:
    """Additive decomposition ``K = K_s + K_u`` with ``K_s`` well damped and ``K_u`` the rest.

    A pole ``p`` goes to ``K_u`` when ``Re p >= -margin |p|`` (damping ratio below ``margin``)
    -- so unstable, marginal and barely damped modes such as the truck's rear-axle hop
    (``ζ ≈ 6e-5``, docs/benchmark.md §7) are never balanced, where their near-singular Gramians would
    make the truncation unreliable.  Method: ordered real Schur form (LAPACK via scipy), then the
    Sylvester equation ``A11 X - X A22 = -A12`` decouples the blocks.

    Parameters
    ----------
    K : control.StateSpace
        Continuous controller.
    margin : float
        Damping ratio that separates the parts, in ``[0, 1)``.

    Returns
    -------
    K_s, K_u : control.StateSpace
        ``K_s`` carries ``D``; ``K_u`` is strictly proper.  Both keep the names of ``K``.

    Raises
    ------
    RealizationError
        If the two spectra are too close to decouple reliably.
    """
    _check_K(K)
    margin = _check_margin(margin)
    A, B, C, D = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    n = A.shape[0]
    if n == 0:
        return _ss(A, B, C, D, K), _ss(A, B, C, np.zeros_like(D), K)
    scale = max(1.0, float(np.max(np.abs(np.linalg.eigvals(A)))))
    abs_tol = 1e-12 * scale

    def stable_first(x: float, y: float) -> bool:
        return not _is_kept(complex(x, y), margin, abs_tol)

    T, Z, ns = sla.schur(A, output="real", sort=stable_first)
    At, Bt, Ct = T, Z.T @ B, C @ Z
    A11, A12, A22 = At[:ns, :ns], At[:ns, ns:], At[ns:, ns:]
    if 0 < ns < n:
        X = sla.solve_sylvester(A11, -A22, -A12)
        if not np.all(np.isfinite(X)) or np.linalg.norm(X) > 1e10 * (1 + np.linalg.norm(A12)):
            raise RealizationError(
                "stable_unstable_split: the kept and stable spectra are too close to decouple "
                f"(|X| = {np.linalg.norm(X):.3g}); change margin = {margin}"
            )
        B1 = Bt[:ns] - X @ Bt[ns:]
        C2 = Ct[:, :ns] @ X + Ct[:, ns:]
    else:
        B1, C2 = Bt[:ns], Ct[:, ns:]
    Ks = _ss(A11, B1, Ct[:, :ns], D, K)
    Ku = _ss(A22, Bt[ns:], C2, np.zeros_like(D), K)
    return Ks, Ku


def _add_parallel(Ks: control.StateSpace, Ku: control.StateSpace, like: control.StateSpace,
                  unstable_first: bool = True) -> control.StateSpace:
    """``Ks + Ku`` as one realization (kept states first), with the names of ``like``."""
    parts = (Ku, Ks) if unstable_first else (Ks, Ku)
    A = sla.block_diag(*(np.asarray(p.A, float) for p in parts)) if Ks.nstates + Ku.nstates else np.zeros((0, 0))
    B = np.vstack([np.asarray(p.B, float).reshape(p.nstates, like.ninputs) for p in parts])
    C = np.hstack([np.asarray(p.C, float).reshape(like.noutputs, p.nstates) for p in parts])
    return _ss(A, B, C, np.asarray(Ks.D) + np.asarray(Ku.D), like)


def hankel_singular_values(K: control.StateSpace, *, margin: float = 1e-3) -> np.ndarray:
    """Hankel singular values of the stable part ``K_s`` (see :func:`stable_unstable_split`),
    descending, from SLICOT ``AB09AD``."""
    Ks, _ = stable_unstable_split(K, margin=margin)
    _, _, _, hsv, _ = _slycot_bt(np.asarray(Ks.A, float), np.asarray(Ks.B, float),
                                 np.asarray(Ks.C, float), Ks.nstates)
    return hsv


def _check_order(order: int, K: control.StateSpace) -> int:
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)):
        raise ParameterError(f"order must be an integer, got {order!r}")
    if not 0 <= order <= K.nstates:
        raise ParameterError(f"order must be in [0, {K.nstates}] (the order of K), got {order}")
    return int(order)


def balanced_truncation(K: control.StateSpace, order: int, *, margin: float = 1e-3) -> Reduced:
    """Balanced truncation of a possibly unstable controller.

    The kept part (unstable or damped less than ``margin``) is retained exactly; the stable part
    is reduced to ``order - n_kept`` states by SLICOT ``AB09AD`` (square-root method).

    Parameters
    ----------
    K : control.StateSpace
    order : int
        Desired number of states, ``n_kept <= order <= K.nstates``.
    margin : float
        Damping-ratio margin of the split.

    Returns
    -------
    Reduced
        ``error_bound = 2 Σ_{i > order - n_kept} σ_i`` bounds ``||K - K_r||_∞`` (the kept parts
        cancel exactly).  The realized order can be lower than asked when ``K_s`` is not minimal.

    Raises
    ------
    RealizationError
        If ``order < n_kept``.
    """
    _check_K(K)
    order = _check_order(order, K)
    Ks, Ku = stable_unstable_split(K, margin=margin)
    nu = Ku.nstates
    if order < nu:
        raise RealizationError(
            f"order = {order} is below the {nu} kept (unstable or damped < {margin}) states of K"
        )
    Ar, Br, Cr, hsv, nr = _slycot_bt(np.asarray(Ks.A, float), np.asarray(Ks.B, float),
                                     np.asarray(Ks.C, float), order - nu)
    Ksr = _ss(Ar, Br, Cr, Ks.D, K)
    Kr = _add_parallel(Ksr, Ku, K)
    return Reduced(Kr, Kr.nstates, "balanced", nu, hsv, float(2 * np.sum(hsv[nr:])))


# ---------------------------------------------------------------------------------------------
# closed-loop weights and frequency-weighted truncation


def _plant_parts(plant: Any, K: control.StateSpace) -> tuple[control.StateSpace, int, int]:
    """``(P, nw, nz)`` with ``P`` inputs ``[w, u]`` and outputs ``[z, y]``.

    ``plant`` is a :class:`synth.lti.plant.GeneralizedPlant` (anything with ``sys``, ``nu``, ``ny``), or a
    continuous StateSpace whose last ``K.noutputs`` inputs are ``u`` and last ``K.ninputs`` outputs
    are ``y`` (python-control's ``lft`` partition); a plant with exactly those is ``G_yu``.
    """
    nu, ny = K.noutputs, K.ninputs
    if hasattr(plant, "sys") and hasattr(plant, "nu") and hasattr(plant, "ny"):
        P = plant.sys
        if (plant.nu, plant.ny) != (nu, ny):
            raise DimensionError(
                f"plant has nu={plant.nu}, ny={plant.ny} but K maps {ny} measurements to {nu} inputs"
            )
    elif isinstance(plant, control.StateSpace):
        P = plant
    else:
        raise ParameterError(
            f"plant must be a GeneralizedPlant or a control.StateSpace, got {type(plant).__name__}"
        )
    if not P.isctime(strict=True):
        raise ParameterError(f"plant must be continuous-time, got dt = {P.dt}")
    if P.ninputs < nu or P.noutputs < ny:
        raise DimensionError(
            f"plant has {P.ninputs} inputs and {P.noutputs} outputs, fewer than K's {nu} u and {ny} y"
        )
    return P, P.ninputs - nu, P.noutputs - ny


def _closed_loop(P: control.StateSpace, K: control.StateSpace, nu: int, ny: int) -> control.StateSpace:
    """``P`` closed by ``u = K y`` (last `nu` inputs, last `ny` outputs), through
    :meth:`synth.lti.plant.GeneralizedPlant.lft`: python-control's ``lft`` rank test rejects the loops
    of physical units (feedthroughs of 1e7 N/m, e.g. a Tustin w-plane controller) as ill-posed."""
    from synth.lti.plant import GeneralizedPlant

    A, B, C, D = ssdata(P)
    nw, nz = B.shape[1] - nu, C.shape[0] - ny
    gp = GeneralizedPlant.from_matrices(A, B[:, :nw], B[:, nw:], C[:nz], C[nz:], D[:nz, :nw], D[:nz, nw:],
                                        D[nz:, :nw], D[nz:, nw:])
    return gp.lft(K)


def closed_loop_weights(
    plant: Any, K: control.StateSpace
) -> dict[str, control.StateSpace]:
    """Closed-loop maps used as reduction weights, for the loop ``u = K y + d`` on ``plant``.

    Returns
    -------
    dict
        ``"T_yw"`` (w to y), ``"T_zd"`` (d to z), ``"T_yd"`` (d to y, equal to ``G (I - K G)^{-1}``),
        and ``"T_zw"`` (the closed loop).  Maps with an empty ``w`` or ``z`` are omitted.

    Raises
    ------
    VerificationError
        If ``K`` does not stabilize the plant (the weights would be unstable).
    """
    P, nw, nz = _plant_parts(plant, K)
    nu, ny = K.noutputs, K.ninputs
    A, B, C, D = (np.asarray(M, float) for M in (P.A, P.B, P.C, P.D))
    B1, B2 = B[:, :nw], B[:, nw:]
    C1, C2 = C[:nz], C[nz:]
    D11, D12, D21, D22 = D[:nz, :nw], D[:nz, nw:], D[nz:, :nw], D[nz:, nw:]
    # augmented plant: inputs [w, d, u] (d adds to u), outputs [z, y_out, y]
    Pa = control.StateSpace(
        A, np.hstack([B1, B2, B2]), np.vstack([C1, C2, C2]),
        np.block([[D11, D12, D12], [D21, D22, D22], [D21, D22, D22]]), 0,
    )
    cl = _closed_loop(Pa, K, nu, ny)
    if cl.nstates and np.max(np.linalg.eigvals(cl.A).real) >= 0:
        raise VerificationError(
            "closed_loop_weights: K does not stabilize the plant (rule: weights must be stable)"
        )

    def sub(rows: slice, cols: slice) -> control.StateSpace:
        return control.StateSpace(cl.A, cl.B[:, cols], cl.C[rows], cl.D[rows, cols], 0)

    out = {"T_yd": sub(slice(nz, nz + ny), slice(nw, nw + nu))}
    if nw:
        out["T_yw"] = sub(slice(nz, nz + ny), slice(0, nw))
    if nz:
        out["T_zd"] = sub(slice(0, nz), slice(nw, nw + nu))
    if nw and nz:
        out["T_zw"] = sub(slice(0, nz), slice(0, nw))
    return out


def _weighted_gramians(Ks: control.StateSpace, V: control.StateSpace | None,
                       W: control.StateSpace | None, variant: str) -> tuple[np.ndarray, np.ndarray]:
    A, B, C = (np.asarray(M, float) for M in (Ks.A, Ks.B, Ks.C))
    n = A.shape[0]
    if V is None:
        P = sla.solve_continuous_lyapunov(A, -B @ B.T)
    else:
        Av, Bv, Cv, Dv = (np.asarray(M, float) for M in (V.A, V.B, V.C, V.D))
        nv = Av.shape[0]
        Aa = np.block([[A, B @ Cv], [np.zeros((nv, n)), Av]])
        Ba = np.vstack([B @ Dv, Bv])
        P = sla.solve_continuous_lyapunov(Aa, -Ba @ Ba.T)[:n, :n]
        if variant == "wsl":
            P = sla.solve_continuous_lyapunov(A, -_abs_sym(-(A @ P + P @ A.T)))
    if W is None:
        Q = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    else:
        Aw, Bw, Cw, Dw = (np.asarray(M, float) for M in (W.A, W.B, W.C, W.D))
        nwk = Aw.shape[0]
        Aa = np.block([[A, np.zeros((n, nwk))], [Bw @ C, Aw]])
        Ca = np.hstack([Dw @ C, Cw])
        Q = sla.solve_continuous_lyapunov(Aa.T, -Ca.T @ Ca)[:n, :n]
        if variant == "wsl":
            Q = sla.solve_continuous_lyapunov(A.T, -_abs_sym(-(A.T @ Q + Q @ A)))
    return (P + P.T) / 2, (Q + Q.T) / 2


def weighted_truncation(
    K: control.StateSpace,
    order: int,
    *,
    plant: Any,
    weighting: Literal["performance", "stability"] = "performance",
    variant: Literal["enns", "wsl"] = "enns",
    margin: float = 1e-3,
) -> Reduced:
    """Frequency-weighted balanced truncation with closed-loop weights.

    ``weighting="performance"`` uses the two-sided weights ``T_zd`` (output of ``Δ``) and ``T_yw``
    (input of ``Δ``) of :func:`closed_loop_weights` (the plant needs ``w`` and ``z``);
    ``"stability"`` the one-sided input weight ``T_yd``.  The kept part of ``K`` (see
    :func:`stable_unstable_split`) is retained exactly and the weighted Gramians of the stable
    part come from the augmented Lyapunov equations.

    Parameters
    ----------
    K : control.StateSpace
        A controller that stabilizes ``plant``.
    order : int
        Desired number of states.
    plant : GeneralizedPlant or control.StateSpace
        See :func:`closed_loop_weights`.
    weighting : {"performance", "stability"}
    variant : {"enns", "wsl"}
        Enns' weighted Gramians, or Wang-Sreeram-Liu's modification (stable reduced part
        guaranteed).
    margin : float
        Damping-ratio margin of the split.

    Returns
    -------
    Reduced
        ``hsv`` are the weighted Hankel singular values; ``error_bound`` is ``2 Σ`` of the
        discarded ones (an error indicator: Enns' method has no guaranteed bound).
    """
    _check_K(K)
    order = _check_order(order, K)
    if weighting not in ("performance", "stability"):
        raise ParameterError(f"weighting must be 'performance' or 'stability', got {weighting!r}")
    if variant not in ("enns", "wsl"):
        raise ParameterError(f"variant must be 'enns' or 'wsl', got {variant!r}")
    weights = closed_loop_weights(plant, K)
    if weighting == "performance":
        if "T_zd" not in weights or "T_yw" not in weights:
            raise ParameterError(
                "weighting='performance' needs a plant with disturbance inputs w and performance "
                "outputs z; got a plant with only u and y (use weighting='stability')"
            )
        V, W = weights["T_yw"], weights["T_zd"]
    else:
        V, W = weights["T_yd"], None
    Ks, Ku = stable_unstable_split(K, margin=margin)
    nk = Ku.nstates
    if order < nk:
        raise RealizationError(
            f"order = {order} is below the {nk} kept (unstable or damped < {margin}) states of K"
        )
    if Ks.nstates == 0:
        return Reduced(K, K.nstates, weighting_name(weighting), nk, np.zeros(0), 0.0)
    P, Q = _weighted_gramians(Ks, V, W, variant)
    A, B, C = (np.asarray(M, float) for M in (Ks.A, Ks.B, Ks.C))
    Ar, Br, Cr, s, r = _sqrt_balance(A, B, C, P, Q, order - nk)
    Kr = _add_parallel(_ss(Ar, Br, Cr, Ks.D, K), Ku, K)
    return Reduced(Kr, Kr.nstates, weighting_name(weighting), nk, s, float(2 * np.sum(s[r:])))


def weighting_name(weighting: str) -> str:
    """Method name of a weighting (``"performance"`` → ``"weighted"``)."""
    return "weighted" if weighting == "performance" else "stability"


# ---------------------------------------------------------------------------------------------
# coprime factors


def coprime_factors(K: control.StateSpace) -> tuple[control.StateSpace, np.ndarray]:
    """Normalized left coprime factorization ``K = M̃^{-1} Ñ``.

    With ``R = I + D Dᵀ`` and ``Y`` the stabilizing solution of the filter Riccati equation
    ``A Y + Y Aᵀ - (Y Cᵀ + B Dᵀ) R^{-1} (C Y + D Bᵀ) + B Bᵀ = 0`` (scipy ``solve_continuous_are``),
    ``L = -(B Dᵀ + Y Cᵀ) R^{-1}`` and
    ``[Ñ  M̃] = R^{-1/2} (A + L C, [B + L D, L], C, [D, I])``, which satisfies
    ``Ñ Ñ* + M̃ M̃* = I`` on the imaginary axis (Zhou, Doyle & Glover 1996, sec. 13.8).

    Returns
    -------
    NM : control.StateSpace
        ``[Ñ  M̃]`` with ``ny + nu`` inputs and ``nu`` outputs (stable).
    Y : numpy.ndarray
        The Riccati solution.

    Raises
    ------
    RealizationError
        If ``K`` has undetectable modes on or right of the imaginary axis (no normalized
        coprime factorization).
    """
    _check_K(K)
    A, B, C, D = (np.asarray(M, float) for M in (K.A, K.B, K.C, K.D))
    n, p = A.shape[0], C.shape[0]
    R = np.eye(p) + D @ D.T
    if n == 0:
        Y = np.zeros((0, 0))
        L = np.zeros((0, p))
    else:
        try:
            Y = sla.solve_continuous_are(A.T, C.T, B @ B.T, R, s=B @ D.T)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise RealizationError(f"coprime_factors: the filter Riccati equation failed: {exc}") from exc
        L = -(B @ D.T + Y @ C.T) @ np.linalg.inv(R)
    lam, U = np.linalg.eigh(R)
    Rm = (U / np.sqrt(lam)) @ U.T  # R^{-1/2}
    NM = control.StateSpace(A + L @ C, np.hstack([B + L @ D, L]), Rm @ C,
                            np.hstack([Rm @ D, Rm]), 0)
    if n and np.max(np.linalg.eigvals(NM.A).real) >= 0:
        raise RealizationError("coprime_factors: A + L C is not stable (K not detectable)")
    return NM, Y


def coprime_truncation(K: control.StateSpace, order: int) -> Reduced:
    """Balanced truncation of the normalized left coprime factors of ``K``.

    ``[Ñ M̃]`` is reduced by SLICOT ``AB09AD`` to ``[Ñ_r M̃_r]`` and ``K_r = M̃_r^{-1} Ñ_r``
    (realization ``(A_r - B_m D_m^{-1} C_r, B_n - B_m D_m^{-1} D_n, D_m^{-1} C_r, D_m^{-1} D_n)``;
    ``D`` is preserved).  No stable/unstable split is needed.

    Returns
    -------
    Reduced
        ``hsv`` of ``[Ñ M̃]`` (all < 1), ``error_bound = 2 Σ_{i>r} σ_i`` on
        ``||[Ñ - Ñ_r, M̃ - M̃_r]||_∞``.  ``K_r`` stabilizes every plant whose normalized coprime
        stability margin ``b(P, K)`` exceeds that error (McFarlane & Glover 1990).
    """
    _check_K(K)
    order = _check_order(order, K)
    NM, _ = coprime_factors(K)
    ny = K.ninputs
    Ar, Br, Cr, hsv, nr = _slycot_bt(np.asarray(NM.A, float), np.asarray(NM.B, float),
                                     np.asarray(NM.C, float), order)
    Dn, Dm = np.asarray(NM.D)[:, :ny], np.asarray(NM.D)[:, ny:]
    Bn, Bm = Br[:, :ny], Br[:, ny:]
    Dmi = np.linalg.inv(Dm)
    Kr = _ss(Ar - Bm @ Dmi @ Cr, Bn - Bm @ Dmi @ Dn, Dmi @ Cr, Dmi @ Dn, K)
    return Reduced(Kr, Kr.nstates, "coprime", 0, hsv, float(2 * np.sum(hsv[nr:])))


# ---------------------------------------------------------------------------------------------
# order selection


@dataclass(frozen=True)
class ReductionRow:
    """One candidate of the order table.

    Attributes
    ----------
    order : int
        States of the candidate.
    method : str
    stable : bool
        Closed loop stable (from the plant if given, else: the metrics are finite).
    metrics : mapping of str to float
        Verified metric values (``inf`` where unstable).
    ok : bool
        Stable and every metric within ``tol`` of its reference.
    max_rel_change : float
        Largest relative change of a metric against the reference (``inf`` if unstable).
    error_bound : float
        The method's a-priori bound / indicator (see :class:`Reduced`).
    """

    order: int
    method: str
    stable: bool
    metrics: Mapping[str, float]
    ok: bool
    max_rel_change: float
    error_bound: float


@dataclass(frozen=True)
class ReductionResult:
    """Result of :func:`reduce_controller`.

    Attributes
    ----------
    controller : control.StateSpace
        The selected controller (``K`` itself, method ``"full"``, when no smaller one passes and
        ``K`` fits ``max_order``).
    order : int
    method : str
    hsv : numpy.ndarray
        Hankel singular values of the stable part of ``K`` (descending).
    error_bound : float
        The a-priori bound of the selected candidate (0 for ``"full"``).
    n_kept : int
        States of the kept (unstable or barely damped) part of ``K``.
    reference : mapping of str to float
        Full-order metric values.
    table : tuple of ReductionRow
        Every candidate evaluated, by order then method.
    ok : bool
        Whether the selection met the rule (False only with ``strict=False``).
    """

    controller: control.StateSpace
    order: int
    method: str
    hsv: np.ndarray
    error_bound: float
    n_kept: int
    reference: Mapping[str, float]
    table: tuple[ReductionRow, ...] = field(default=())
    ok: bool = True


def _rel_change(value: float, ref: float, direction: str) -> float:
    if not math.isfinite(value):
        return math.inf
    scale = abs(ref) if abs(ref) > 1e-300 else 1.0
    d = (value - ref) / scale
    return max(d, 0.0) if direction == "upper" else abs(d)


def _cl_stable(P: control.StateSpace, K: control.StateSpace) -> bool:
    cl = _closed_loop(P, K, K.noutputs, K.ninputs)
    return bool(cl.nstates == 0 or np.max(np.linalg.eigvals(cl.A).real) < 0)


def reduce_controller(
    K: control.StateSpace,
    *,
    metrics: Metrics,
    reference: Mapping[str, float] | None = None,
    max_order: int | None = None,
    tol: float = 0.05,
    methods: Sequence[str] = METHODS,
    plant: Any = None,
    margin: float = 1e-3,
    direction: Literal["both", "upper"] = "both",
    weighted_variant: Literal["enns", "wsl"] = "enns",
    strict: bool = True,
) -> ReductionResult:
    """Smallest controller order that keeps the closed loop stable and every metric within ``tol``.

    Every order from the smallest feasible one up to ``min(max_order, K.nstates - 1)`` is tried
    with every method in ``methods``; the selection is the smallest order with a passing
    candidate (among passing candidates of that order, the one with the smallest largest relative
    change).  The full table is returned for the report.

    Parameters
    ----------
    K : control.StateSpace
        Full-order continuous controller, ``u = K y``.
    metrics : callable
        ``metrics(K) -> {name: value}``, the verified closed-loop values (e.g.
        :func:`objective_metrics`).  It may raise :class:`synth.exceptions.VerificationError`
        (including ``UnstableError``) or return ``inf``/``nan`` for an unstable loop.
    reference : mapping, optional
        Full-order values; default ``metrics(K)``.
    max_order : int, optional
        Largest admissible order (an application's rule: 14 by the benchmark's eq. 4, which the
        pipeline passes); default ``K.nstates`` (no rule: the full controller is admissible).
    tol : float
        Relative tolerance on every metric, ``> 0``.
    methods : sequence of str
        Subset of :data:`METHODS`; ``"weighted"`` / ``"stability"`` need ``plant`` and are skipped
        without one (``"weighted"`` also when the plant has no ``w``/``z``).
    plant : GeneralizedPlant or control.StateSpace, optional
        For the closed-loop stability test and the weights (see :func:`closed_loop_weights`).
        Without it stability is judged by finite metrics.
    margin : float
        Damping-ratio margin of the stable/unstable split.
    direction : {"both", "upper"}
        ``"both"``: ``|m - m_ref| <= tol |m_ref|``; ``"upper"``: only increases count (for metrics
        that are costs or bounds).
    weighted_variant : {"enns", "wsl"}
        Gramians of the weighted methods.
    strict : bool
        Raise if nothing passes; with ``False`` return the least-bad stable candidate, ``ok=False``.

    Returns
    -------
    ReductionResult

    Raises
    ------
    RealizationError
        If no candidate of order ``<= max_order`` passes (and ``strict``).
    """
    _check_K(K)
    if max_order is None:
        max_order = K.nstates  # no order rule: the full controller is admissible
    if isinstance(max_order, bool) or not isinstance(max_order, (int, np.integer)) or max_order < 0:
        raise ParameterError(f"max_order must be a non-negative integer, got {max_order!r}")
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise ParameterError(f"tol must be a positive finite relative tolerance, got {tol!r}")
    if direction not in ("both", "upper"):
        raise ParameterError(f"direction must be 'both' or 'upper', got {direction!r}")
    if not callable(metrics):
        raise ParameterError(f"metrics must be a callable K -> dict, got {type(metrics).__name__}")
    methods = tuple(methods)
    bad = [m for m in methods if m not in METHODS]
    if bad or not methods:
        raise ParameterError(f"methods must be a non-empty subset of {METHODS}, got {methods}")
    P = None
    has_wz = False
    if plant is not None:
        P, nw, nz = _plant_parts(plant, K)
        has_wz = nw > 0 and nz > 0
        if not _cl_stable(P, K):
            raise VerificationError("reduce_controller: the full-order K does not stabilize the plant")

    def evaluate(Kc: control.StateSpace) -> tuple[bool, dict[str, float]]:
        stable = True if P is None else _cl_stable(P, Kc)
        if not stable:
            return False, {}
        try:
            vals = {str(k): float(v) for k, v in metrics(Kc).items()}
        except VerificationError:
            return False, {}
        if P is None and not all(math.isfinite(v) for v in vals.values()):
            return False, vals
        return True, vals

    ref = dict(reference) if reference is not None else evaluate(K)[1]
    if not ref:
        raise ParameterError("metrics(K) returned no values for the full-order controller")
    if not all(math.isfinite(v) for v in ref.values()):
        raise VerificationError(f"reference metrics of the full-order K are not finite: {ref}")

    Ks, Ku = stable_unstable_split(K, margin=margin)
    n_kept = Ku.nstates
    hsv = hankel_singular_values(K, margin=margin)
    top = min(int(max_order), K.nstates - 1)
    rows: list[ReductionRow] = []
    cands: list[tuple[ReductionRow, Reduced]] = []
    for r in range(0, top + 1):
        for m in methods:
            if m in ("balanced", "weighted", "stability") and r < n_kept:
                continue
            if m in ("weighted", "stability") and P is None:
                continue
            if m == "weighted" and not has_wz:
                continue
            try:
                if m == "balanced":
                    red = balanced_truncation(K, r, margin=margin)
                elif m == "coprime":
                    red = coprime_truncation(K, r)
                else:
                    red = weighted_truncation(
                        K, r, plant=plant, margin=margin, variant=weighted_variant,
                        weighting="performance" if m == "weighted" else "stability",
                    )
            except (SynthError, np.linalg.LinAlgError):
                # a failed construction (e.g. an ill-conditioned split) is a failed candidate
                rows.append(ReductionRow(r, m, False, MappingProxyType({k: math.inf for k in ref}),
                                         False, math.inf, math.nan))
                continue
            if red.order != r:  # non-minimal part: this order is realized by a smaller one
                continue
            stable, vals = evaluate(red.controller)
            if stable and set(ref) - set(vals):
                raise ParameterError(
                    f"metrics returned keys {sorted(vals)} for a reduced controller, "
                    f"reference has {sorted(ref)}"
                )
            changes = [_rel_change(vals.get(k, math.inf), ref[k], direction) for k in ref]
            worst = max(changes) if stable else math.inf
            row = ReductionRow(
                order=r, method=m, stable=stable,
                metrics=MappingProxyType({k: vals.get(k, math.inf) for k in ref}),
                ok=bool(stable and worst <= tol), max_rel_change=worst, error_bound=red.error_bound,
            )
            rows.append(row)
            cands.append((row, red))

    passing = [c for c in cands if c[0].ok]
    if passing:
        best_order = min(c[0].order for c in passing)
        row, red = min((c for c in passing if c[0].order == best_order),
                       key=lambda c: c[0].max_rel_change)
        return ReductionResult(red.controller, red.order, red.method, hsv, red.error_bound, n_kept,
                               MappingProxyType(ref), tuple(rows), True)
    if K.nstates <= max_order:
        return ReductionResult(K, K.nstates, "full", hsv, 0.0, n_kept, MappingProxyType(ref),
                               tuple(rows), True)
    stable_c = [c for c in cands if c[0].stable]
    if strict or not stable_c:
        summary = ", ".join(f"{r.order}/{r.method}: {r.max_rel_change:.3g}" for r in rows[-8:])
        raise RealizationError(
            f"no controller of order <= max_order = {max_order} keeps the loop stable with every "
            f"metric within tol = {tol} (last candidates order/method: worst relative change: "
            f"{summary})"
        )
    row, red = min(stable_c, key=lambda c: c[0].max_rel_change)
    return ReductionResult(red.controller, red.order, red.method, hsv, red.error_bound, n_kept,
                           MappingProxyType(ref), tuple(rows), False)


def objective_metrics(P: Any, objectives: Sequence[Any],
                      names: Sequence[str] | None = None) -> Metrics:
    """Adapter: ``metrics(K)`` from :func:`synth.synthesis.verify.objective_values` on ``P.lft(K)``.

    Parameters
    ----------
    P : synth.lti.plant.GeneralizedPlant
    objectives : sequence of synth.synthesis.objectives.Objective
    names : sequence of str, optional
        Metric names; default ``"<i>:<kind>"`` (e.g. ``"0:h2"``).

    Returns
    -------
    callable
        ``K -> {name: value}``.
    """
    from synth.synthesis.verify import objective_values

    objs = tuple(objectives)
    keys = (tuple(names) if names is not None
            else tuple(f"{i}:{getattr(o, 'kind', type(o).__name__.lower())}" for i, o in enumerate(objs)))
    if len(keys) != len(objs) or len(set(keys)) != len(keys):
        raise ParameterError(f"names must be {len(objs)} distinct strings, got {names}")

    def metrics(K: control.StateSpace) -> dict[str, float]:
        return dict(zip(keys, objective_values(P, K, objs)))

    return metrics
