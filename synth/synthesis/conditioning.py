"""LQG balancing of a generalized plant: coordinates in which the LMIs are well conditioned.

The Scherer–Gahinet–Chilali variables ``X`` and ``Y`` approach, at the H2
optimum, the inverse filter covariance and the control Riccati solution of the
plant. On a physical plant (the truck: states in m and m/s, a barely damped
axle mode, a road filter, 12-bit noise) their eigenvalues spread over 15 and
more decades, and an interior-point solver stalls long before the optimum
(Clarabel: ``NumericalError`` at a 3 % gap on the 33-state truck plant).

In LQG-balanced coordinates (Jonckheere & Silverman, IEEE TAC 28(9), 1983) the
control and filter Riccati solutions are equal and diagonal, ``Σ = diag(μ_i)``
(the LQG characteristic values), which is where the SDP is best posed. States
whose ``μ_i`` is negligible hardly affect any closed-loop H2 map and may be
truncated (LQG balanced truncation), which also shrinks the LMI.

The transformation changes no input-output map: a controller designed on the
balanced plant is a controller for the original one.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from synth.exceptions import DimensionError, SynthError
from synth.lti.plant import GeneralizedPlant

__all__ = ["Balanced", "lqg_balance"]


@dataclass(frozen=True)
class Balanced:
    """An LQG-balanced (and possibly truncated) generalized plant.

    Attributes
    ----------
    plant : GeneralizedPlant
        The balanced plant (same signals as the original).
    mu : ndarray
        LQG characteristic values of the original plant, descending.
    kept : int
        Number of states kept.
    cond_T : float
        Condition number of the state transformation.
    """

    plant: GeneralizedPlant
    mu: np.ndarray
    kept: int
    cond_T: float


def _sqrt_psd(M: np.ndarray, floor: float) -> np.ndarray:
    w, V = np.linalg.eigh(0.5 * (M + M.T))
    w = np.maximum(w, floor * max(w.max(), 1e-300))
    return V * np.sqrt(w)


def lqg_balance(P: GeneralizedPlant, *, w=None, z=None, truncate: float | None = 1e-9,
                regularization: float = 1e-9) -> Balanced:
    """LQG-balance a generalized plant on the channel ``w → z``.

    Parameters
    ----------
    P : GeneralizedPlant
    w, z : signal selections, optional
        Channel whose H2 Riccati equations define the balancing (default all).
        It needs ``D12`` of full column rank and ``D21`` of full row rank
        (a control-effort output and measurement noise); a small
        ``regularization`` is added where they are not.
    truncate : float or None
        Drop the states with ``μ_i < truncate · μ_1`` (None keeps all).
    regularization : float
        Relative regularization of ``D12ᵀD12`` and ``D21 D21ᵀ`` and floor of the
        Riccati solutions' eigenvalues.

    Returns
    -------
    Balanced

    Raises
    ------
    SynthError
        When a Riccati equation has no stabilizing solution (the plant is not
        stabilizable / detectable from ``u`` / ``y``).
    """
    if P.nx == 0:
        raise DimensionError("lqg_balance needs a plant with states, got nx = 0")
    Pc = P.channel(w=w, z=z)
    A, B1, B2, C1, C2 = Pc.A, Pc.B1, Pc.B2, Pc.C1, Pc.C2
    D12, D21 = Pc.D12, Pc.D21
    R = D12.T @ D12
    R = R + regularization * max(np.trace(R), 1.0) * np.eye(R.shape[0])
    V = D21 @ D21.T
    V = V + regularization * max(np.trace(V), 1e-30) * np.eye(V.shape[0])
    try:
        Xc = sla.solve_continuous_are(A, B2, C1.T @ C1, R, s=C1.T @ D12)
        Yf = sla.solve_continuous_are(A.T, C2.T, B1 @ B1.T, V, s=B1 @ D21.T)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise SynthError(f"LQG balancing failed: a Riccati equation has no stabilizing solution ({exc})") from exc
    Lc = _sqrt_psd(Yf, 1e-14)
    Lo = _sqrt_psd(Xc, 1e-14)
    U, mu, Vt = np.linalg.svd(Lo.T @ Lc)
    mu = np.maximum(mu, mu[0] * 1e-300)
    s = mu ** -0.5
    T = Lc @ Vt.T * s[None, :]
    Ti = s[:, None] * (U.T @ Lo.T)
    keep = len(mu) if truncate is None else int(np.sum(mu >= truncate * mu[0]))
    keep = max(keep, 1)
    sys = P.sys
    A_t = (Ti @ sys.A @ T)[:keep, :keep]
    B_t = (Ti @ sys.B)[:keep]
    C_t = (sys.C @ T)[:, :keep]
    bal = control.ss(A_t, B_t, C_t, sys.D, inputs=list(sys.input_labels), outputs=list(sys.output_labels),
                     states=[f"xb{i}" for i in range(keep)], name=f"{sys.name}_lqgbal")
    Pb = GeneralizedPlant.from_system(bal, w=list(P.w), u=list(P.u), z=list(P.z), y=list(P.y))
    return Balanced(plant=Pb, mu=mu, kept=keep, cond_T=float(np.linalg.cond(T)))
