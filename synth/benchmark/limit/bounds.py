"""The full-information H2 lower bound of the RMS-only problem (rational road, an LMI), the only lower
bound of the limit.
"""

from __future__ import annotations

import math
from typing import Any

import control
import cvxpy as cp
import numpy as np
import scipy.linalg

from synth.benchmark.comfort import vertical_weight
from synth.benchmark.limit.problem import LimitProblem
from synth.benchmark.limit.youla import _mats
from synth.benchmark.road import axle_delays, pade_delay
from synth.benchmark.truck import truck_model
from synth.exceptions import InfeasibleError, ParameterError, SolverError


# =============================================================================================
# full-information H2 bound (for the RMS-only problem)
# =============================================================================================
def full_information_h2(problem: LimitProblem, *, tol: float = 1e-9) -> float:
    """Full-information H2 optimum of the RMS-only problem: a lower bound of its Youla limit.

    The plant is the active truck driven by the rational road model (``problem.road_filter``, with
    Padé axle delays of ``problem.pade_order``), augmented with the Table 4 weight; the controller
    sees every state (truck, road filter, delays, weight) without noise.  For a strictly proper
    disturbance path the full-information optimum is attained by state feedback, an LMI in the
    Gramian ``X`` and ``Y = K X``:

    ``A X + X Aᵀ + B_u Y + Yᵀ B_uᵀ + B_w B_wᵀ ≼ 0``,  ``[[γ_s², C_s X + D_s Y], [·, X]] ≽ 0``,

    minimizing the weighted cabin variance subject to ``problem.rms_bounds``.  The measurement noise
    and the pulse constraints are not part of it (dropping them only lowers the bound).

    Returns
    -------
    float
        Optimal weighted cabin RMS, m/s².

    Raises
    ------
    ParameterError
        Without a road filter or Padé order (no finite-dimensional problem).
    """

    if problem.road_filter is None or problem.pade_order is None:
        raise ParameterError("full_information_h2 needs problem.road_filter and problem.pade_order (rational road)")
    params = problem.params()
    G = truck_model(params, active=True)
    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    F = problem.road_filter
    Dr, Dt = pade_delay(tau_r, problem.pade_order), pade_delay(tau_t, problem.pade_order)
    # road: white -> F -> w1; w2 = Dr w1; w3 = Dt w1
    Fa, Fb, Fc, Fd = _mats(F)
    if np.any(Fd != 0):
        raise ParameterError("road_filter must be strictly proper (a white road height has infinite variance)")
    Ra, Rb, Rc, Rd = _mats(Dr)
    Ta, Tb, Tc, Td = _mats(Dt)
    nf, nr, nt = Fa.shape[0], Ra.shape[0], Ta.shape[0]
    nrd = nf + nr + nt
    Aroad = np.zeros((nrd, nrd))
    Aroad[:nf, :nf] = Fa
    Aroad[nf:nf + nr, :nf] = Rb @ Fc
    Aroad[nf:nf + nr, nf:nf + nr] = Ra
    Aroad[nf + nr:, :nf] = Tb @ Fc
    Aroad[nf + nr:, nf + nr:] = Ta
    Broad = np.vstack([Fb, np.zeros((nr + nt, 1))])
    Croad = np.vstack([
        np.hstack([Fc, np.zeros((1, nr + nt))]),
        np.hstack([Rd @ Fc, Rc, np.zeros((1, nt))]),
        np.hstack([Td @ Fc, np.zeros((1, nr)), Tc]),
    ])
    A, B, C, D = _mats(G)
    names = list(G.output_labels)
    W = control.ss(vertical_weight())
    Wa, Wb, Wc, Wd = _mats(W)
    n, nw_ = A.shape[0], Wa.shape[0]
    ia = names.index("acc_cabin")
    N = n + nrd + nw_
    Aa = np.zeros((N, N))
    Aa[:n, :n] = A
    Aa[:n, n:n + nrd] = B[:, :3] @ Croad
    Aa[n:n + nrd, n:n + nrd] = Aroad
    Aa[n + nrd:, :n] = Wb @ C[ia:ia + 1]
    Aa[n + nrd:, n:n + nrd] = Wb @ D[ia:ia + 1, :3] @ Croad
    Aa[n + nrd:, n + nrd:] = Wa
    Bu = np.vstack([B[:, 3:4], np.zeros((nrd, 1)), Wb @ D[ia:ia + 1, 3:4]])
    Bw = np.vstack([np.zeros((n, 1)), Broad, np.zeros((nw_, 1))])

    def out_row(name: str) -> tuple[np.ndarray, np.ndarray]:
        if name == "acc_cabin_w":
            c = np.hstack([Wd @ C[ia:ia + 1], Wd @ D[ia:ia + 1, :3] @ Croad, Wc])
            return c, Wd @ D[ia:ia + 1, 3:4]
        j = names.index(name)
        return np.hstack([C[j:j + 1], D[j:j + 1, :3] @ Croad, np.zeros((1, nw_))]), D[j:j + 1, 3:4]

    # state scaling: unit variance under the passive damper (conditioning of the LMI only)
    Ts_ = np.diag(1.0 / np.maximum(np.sqrt(np.abs(np.diag(_lyap_scale(Aa, Bu, Bw, params, C, names, n)))), 1e-12))
    Ti = np.linalg.inv(Ts_)
    As, Bus, Bws = Ts_ @ Aa @ Ti, Ts_ @ Bu, Ts_ @ Bw
    X = cp.Variable((N, N), symmetric=True)
    Y = cp.Variable((1, N))
    fs = 1e-5  # force in 100 kN units
    Bus_f = Bus / fs
    cons = [X >> 0]
    cons.append(As @ X + X @ As.T + Bus_f @ Y + Y.T @ Bus_f.T + Bws @ Bws.T << 0)
    gam = cp.Variable()

    def var_block(c: np.ndarray, d: np.ndarray, bound2: Any) -> Any:
        M = c @ Ti @ X + (d / fs) @ Y
        return cp.bmat([[cp.reshape(bound2, (1, 1), order="C"), M], [M.T, X]]) >> 0

    c, d = out_row("acc_cabin_w")
    oscale = 1.0
    cons.append(var_block(c / oscale, d / oscale, gam))
    for name, b in problem.rms_bounds:
        if name == "force_actuator":
            M = Y  # u = K x in 100 kN units
            cons.append(cp.bmat([[np.array([[(b * fs) ** 2]]), M], [M.T, X]]) >> 0)
        else:
            c, d = out_row(name)
            cons.append(var_block(c / b, d / b, cp.Constant(1.0)))
    prob = cp.Problem(cp.Minimize(gam), cons)
    try:
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol, max_iter=500)
    except cp.error.SolverError as exc:
        raise SolverError(f"Clarabel failed on the full-information H2 LMI: {exc}", status="error") from exc
    if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        raise InfeasibleError(f"full-information H2 problem infeasible (status {prob.status!r})",
                              objectives=[n for n, _ in problem.rms_bounds])
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise SolverError(f"Clarabel returned status {prob.status!r} on the full-information H2 LMI", status=prob.status)
    return float(math.sqrt(max(gam.value, 0.0))) * oscale


def _lyap_scale(Aa: np.ndarray, Bu: np.ndarray, Bw: np.ndarray, params: Any, C: np.ndarray,
                names: list[str], n: int) -> np.ndarray:
    """Gramian of the augmented plant under a passive-damper feedback (for state scaling only)."""
    ir = names.index("rate_susp_rear")
    Kf = np.zeros((1, Aa.shape[0]))
    Kf[0, :n] = -float(params.b_sr) * C[ir, :n]
    Acl = Aa + Bu @ Kf
    P = scipy.linalg.solve_continuous_lyapunov(Acl, -Bw @ Bw.T)
    return P + 1e-12 * np.max(np.abs(np.diag(P))) * np.eye(P.shape[0])
