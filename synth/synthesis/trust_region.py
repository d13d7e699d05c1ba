"""A two-phase trust-region SQP for smooth constrained problems with finite-difference derivatives.

The fixed-order tuners of the benchmark (:mod:`synth.benchmark.tune`, :mod:`synth.benchmark.schedule`)
minimize a comfort objective over controller parameters subject to hundreds of inequality
constraints ``c(y) ≥ 0`` (pulse peaks, σ bounds, robustness), most of them violated at the start.
Plain SLSQP from such a start takes full quasi-Newton steps into regions where the loop is unstable
(measured: violations of 1e5 … 1e18 within 20 iterations) and its line search on an exact-penalty
merit does not bring it back.  This module replaces the line search by a trust region and splits
the work in two phases:

1. **feasibility**: minimize the largest constraint violation ``v(y) = max(0, maxᵢ −cᵢ(y))``, the
   objective only as a tie-breaker (weight ``tie_break``): each step solves the linear program
   ``min t + μ ∇f·d  s.t.  c + J d + t ≥ τ, t ≥ 0, |dᵢ| ≤ Δ sᵢ`` (``τ`` a small target inside the
   feasible set), and is accepted when the actual decrease of the merit ``μ f + v_τ`` is at least
   ``η`` of the predicted one;
2. **optimality**, from the first point with ``v ≤ slack``: an Sℓ∞QP step
   ``min ∇f·d + ½ dᵀBd + M t  s.t.  c + J d + t ≥ 0, t ≥ 0, |dᵢ| ≤ Δ sᵢ`` with ``B`` a damped
   (Powell) BFGS approximation of the Lagrangian's Hessian, accepted on the merit ``f + M v``; the
   penalty ``M`` is raised when the step gives up feasibility the linearization could keep, and a
   trial point more than ``tube`` infeasible (and worse than the current point) is rejected, so
   phase 2 stays near the feasible set whatever the penalty.

In both phases the radius doubles after a good step on the boundary (ratio ≥ 0.75) and shrinks to a
quarter of the step after a poor one (ratio < 0.25); a rejected trial point costs one evaluation.
The best point is tracked over *every* evaluated point, the start included: the feasible one
(``v ≤ slack``) with the least objective if one was seen, else the least violation.  So the result is
never worse than the start and never infeasible once a feasible point was evaluated.

The quadratic programs are solved by Clarabel (an interior-point conic solver) with explicit
tolerances; a subproblem it does not solve shrinks the radius like a rejected step.  A local method:
no global optimality claim.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from synth.exceptions import ParameterError

__all__ = ["TrustRegionResult", "trust_region_sqp", "violation"]

#: Clarabel tolerances of the step subproblems (a step is accepted on the true functions, so a
#: subproblem solved to 1e-9 is ample).
_QP_TOL = 1e-9


def violation(c: np.ndarray, target: float = 0.0) -> float:
    """``max(0, maxᵢ (target − cᵢ))``: the largest violation of ``c ≥ target`` (0 when all hold)."""
    c = np.asarray(c, float)
    return float(max(0.0, np.max(target - c))) if c.size else 0.0


@dataclass(frozen=True)
class TrustRegionResult:
    """Outcome of :func:`trust_region_sqp`.

    Attributes
    ----------
    x : numpy.ndarray
        The best evaluated point (see the module doc).
    f : float
        Its objective.
    violation : float
        Its largest constraint violation ``max(0, maxᵢ −cᵢ)``.
    feasible : bool
        ``violation <= slack``.
    nit : int
        Iterations, one trial evaluation each (the start is one more evaluation).
    accepted : int
        Accepted steps.
    phase1_iterations : int or None
        Iterations until the first feasible point (0: the start is feasible; None: none found).
    message : str
        Why it stopped.
    radius : float
        The final trust radius.
    history : tuple of float
        Objective of the current iterate after every iteration.
    violations : tuple of float
        Its violation after every iteration.
    """

    x: np.ndarray
    f: float
    violation: float
    feasible: bool
    nit: int
    accepted: int
    phase1_iterations: int | None
    message: str
    radius: float
    history: tuple[float, ...] = field(default=())
    violations: tuple[float, ...] = field(default=())


def _solve_step(g: np.ndarray, B: np.ndarray | None, J: np.ndarray, rhs: np.ndarray, box: np.ndarray,
                penalty: float) -> tuple[np.ndarray, float, np.ndarray] | None:
    """:func:`_solve_qp` on the rows that can bind in the box: a row with ``−rhsᵢ ≥ Σⱼ |Jᵢⱼ| boxⱼ``
    holds for every ``d`` in the box with ``t = 0``, so dropping it changes nothing (its multiplier
    is 0)."""
    keep = -rhs < np.abs(J) @ box
    if not np.any(keep):
        keep[int(np.argmax(rhs))] = True
    out = _solve_qp(g, B, J[keep], rhs[keep], box, penalty)
    if out is None:
        return None
    lam = np.zeros(rhs.size)
    lam[keep] = out[2]
    return out[0], out[1], lam


def _solve_qp(g: np.ndarray, B: np.ndarray | None, J: np.ndarray, rhs: np.ndarray, box: np.ndarray,
              penalty: float) -> tuple[np.ndarray, float, np.ndarray] | None:
    """One step subproblem, solved by Clarabel:
    ``min g·d + ½ dᵀBd + penalty·t  s.t.  J d + t ≥ rhs, t ≥ 0, |d| ≤ box`` (one elastic slack ``t``:
    the ℓ∞ form).

    Returns ``(d, t, λ)`` with ``λ ≥ 0`` the multipliers of the rows ``J d + slack ≥ rhs``,
    or None when the solver does not report a solution.
    """
    import clarabel
    import scipy.sparse as sp

    n, m = g.size, J.shape[0]
    k = 1  # the elastic slack
    PB = sp.csc_matrix((n, n)) if B is None else sp.csc_matrix(0.5 * (B + B.T))
    P = sp.block_diag([PB, sp.csc_matrix((k, k))], format="csc")
    q = np.concatenate([g, [penalty]])
    Sr = sp.csc_matrix(-np.ones((m, 1)))
    # A z + s = b, s ≥ 0:  −J d − t ≤ −rhs;  −t ≤ 0;  d ≤ box;  −d ≤ box
    A = sp.vstack([
        sp.hstack([sp.csc_matrix(-J), Sr]),
        sp.hstack([sp.csc_matrix((k, n)), -sp.identity(k)]),
        sp.hstack([sp.identity(n), sp.csc_matrix((n, k))]),
        sp.hstack([-sp.identity(n), sp.csc_matrix((n, k))]),
    ], format="csc")
    b = np.concatenate([-rhs, np.zeros(k), box, box])
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = _QP_TOL
    settings.max_iter = 200
    sol = clarabel.DefaultSolver(sp.triu(P, format="csc"), q, A, b, [clarabel.NonnegativeConeT(A.shape[0])],
                                 settings).solve()
    if str(sol.status) not in ("Solved", "AlmostSolved"):
        return None
    z = np.asarray(sol.x)
    if not np.all(np.isfinite(z)):
        return None
    d = np.clip(z[:n], -box, box)
    return d, max(0.0, float(np.max(z[n:]))), np.maximum(np.asarray(sol.z)[:m], 0.0)


def _bfgs(B: np.ndarray | None, s: np.ndarray, yv: np.ndarray) -> np.ndarray | None:
    """Powell-damped BFGS update of `B` with step `s` and gradient change `yv` (None: no usable pair)."""
    ss = float(s @ s)
    if ss <= 0.0 or not np.all(np.isfinite(yv)):
        return B
    if B is None:  # first pair: a scaled identity (Shanno–Phua)
        sy, yy = float(s @ yv), float(yv @ yv)
        beta = yy / sy if sy > 1e-12 * np.sqrt(ss * yy) else np.sqrt(yy / ss)
        if not (np.isfinite(beta) and beta > 0.0):
            return None
        B = beta * np.eye(s.size)
    Bs = B @ s
    sBs = float(s @ Bs)
    if sBs <= 0.0:
        return B
    sy = float(s @ yv)
    th = 1.0 if sy >= 0.2 * sBs else 0.8 * sBs / (sBs - sy)
    r = th * yv + (1.0 - th) * Bs
    return B + np.outer(r, r) / float(s @ r) - np.outer(Bs, Bs) / sBs


def trust_region_sqp(
    at: Callable[[np.ndarray], tuple[float, np.ndarray, np.ndarray, np.ndarray]],
    y0: np.ndarray,
    *,
    max_iter: int,
    radius: float = 0.05,
    max_radius: float = 1.0,
    min_radius: float = 1e-6,
    step_scale: np.ndarray | None = None,
    target: float = 1e-3,
    tie_break: float = 1e-3,
    penalty: float = 10.0,
    max_penalty: float = 1e5,
    slack: float = 1e-4,
    tube: float = 1e-3,
    accept: float = 0.1,
    unusable: float = 1e2,
    max_seconds: float | None = None,
    row_names: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> TrustRegionResult:
    """Minimize ``f`` subject to ``c ≥ 0`` from `y0` (see the module doc).

    Parameters
    ----------
    at : callable
        ``at(y) -> (f, c, ∇f, ∂c/∂y)``: objective, constraint vector (``c ≥ 0`` feasible), gradient
        ``(n,)`` and Jacobian ``(m, n)``.  A point it cannot evaluate (e.g. an unstable loop) should
        give large finite violations; points with a violation above `unusable` are rejected and do
        not update the Hessian approximation.
    y0 : numpy.ndarray
        Start, shape ``(n,)``; need not be feasible.
    max_iter : int
        Iterations (one evaluation of `at` each).
    radius, max_radius, min_radius : float
        Initial, largest and smallest trust radius (∞-norm, in units of `step_scale`).
    step_scale : numpy.ndarray, optional
        Per-coordinate scale of the box ``|dᵢ| ≤ Δ sᵢ`` (default ones).
    target : float
        Phase 1 aims at ``c ≥ target`` (a little inside the feasible set); it ends at ``v ≤ slack``.
    tie_break : float
        Weight of the objective in phase 1.
    penalty, max_penalty : float
        Initial and largest ℓ∞ penalty of phase 2.
    slack : float
        A point with violation ≤ `slack` counts as feasible.
    tube : float
        Phase 2 rejects a trial point whose violation exceeds ``max(tube, v)`` (``v`` the current
        point's): it moves near the feasible set, whatever the penalty.
    accept : float
        Smallest ratio of actual to predicted merit decrease for an accepted step.
    unusable : float
        See `at`.
    max_seconds : float, optional
        Wall-clock budget: no new iteration starts after it (the start's evaluation included).
    row_names : sequence of str, optional
        Names of the constraint rows: the progress lines name the worst row and, after a rejected
        step, the row whose linear model erred most.
    progress : callable, optional
        Called with one line per iteration (``"iteration k: ..."``).

    Returns
    -------
    TrustRegionResult

    Raises
    ------
    ParameterError
        Bad settings, or a start `at` cannot evaluate (non-finite values or shapes that disagree).
    """
    t_start = time.monotonic()
    y = np.asarray(y0, float).copy()
    n = y.size
    if max_iter < 1:
        raise ParameterError(f"max_iter must be >= 1, got {max_iter}")
    if not (0.0 < min_radius <= radius <= max_radius):
        raise ParameterError(f"need 0 < min_radius <= radius <= max_radius, got {min_radius}, {radius}, {max_radius}")
    if not (0.0 < accept < 0.25):
        raise ParameterError(f"accept must be in (0, 0.25), got {accept}")
    if max_seconds is not None and not max_seconds > 0.0:
        raise ParameterError(f"max_seconds must be > 0, got {max_seconds}")
    if not (0.0 < penalty <= max_penalty):
        raise ParameterError(f"need 0 < penalty <= max_penalty, got {penalty}, {max_penalty}")
    sscale = np.ones(n) if step_scale is None else np.asarray(step_scale, float)
    if sscale.shape != (n,) or not np.all(sscale > 0.0):
        raise ParameterError(f"step_scale must be {n} positive numbers")

    f, c, g, J = at(y)
    c, g, J = np.asarray(c, float), np.asarray(g, float), np.asarray(J, float)
    if not (np.isfinite(f) and np.all(np.isfinite(c)) and np.all(np.isfinite(g)) and np.all(np.isfinite(J))):
        raise ParameterError("the start cannot be evaluated (non-finite objective, constraints or derivatives)")
    if g.shape != (n,) or J.shape != (c.size, n):
        raise ParameterError(f"at(y) shapes disagree: y {n}, grad {g.shape}, c {c.size}, jac {J.shape}")

    best = {"x": y.copy(), "f": float(f), "v": violation(c)}

    def consider(x: np.ndarray, fx: float, vx: float) -> None:
        feas, bfeas = vx <= slack, best["v"] <= slack
        if (feas and (not bfeas or fx < best["f"])) or (not feas and not bfeas and vx < best["v"]):
            best.update(x=x.copy(), f=float(fx), v=float(vx))

    delta, M = float(radius), float(penalty)
    B: np.ndarray | None = None
    phase_of_B = 1
    history: list[float] = []
    viols: list[float] = []
    phase1 = 0 if violation(c) <= slack else None
    accepted, message, nit = 0, "iteration limit reached", 0
    for it in range(1, max_iter + 1):
        nit = it
        v = violation(c)
        phase = 2 if phase1 is not None else 1  # phase 2 from the first feasible point on (sticky)
        box = delta * sscale
        if phase == 1:
            wf, Mk, tau = tie_break, 1.0, target
            step = _solve_step(wf * g, B, J, tau - c, box, Mk)
        else:
            if phase_of_B == 1:  # a fresh curvature model for the comfort Lagrangian
                B, phase_of_B = None, 2
            wf, tau = 1.0, 0.0
            step = _solve_step(g, B, J, -c, box, M)
            # steering: the step gives up feasibility the linearization keeps at a larger penalty
            while step is not None and step[1] > max(slack, 0.0) and M < max_penalty:
                M = min(10.0 * M, max_penalty)
                step = _solve_step(g, B, J, -c, box, M)
            Mk = M
        if step is None:
            delta *= 0.25
            history.append(float(f))
            viols.append(v)
            if progress:
                progress(f"iteration {it}: subproblem not solved, radius {delta:.2e}")
            if delta < min_radius:
                message = "trust radius below min_radius (subproblem not solved)"
                break
            continue
        d, _, lam_qp = step
        quad = 0.0 if B is None else 0.5 * float(d @ B @ d)
        phi = wf * f + Mk * violation(c, tau)
        model = wf * (f + float(g @ d)) + quad + Mk * violation(c + J @ d, tau)
        pred = phi - model
        if pred <= 1e-12 * (1.0 + abs(phi)):
            if phase == 2:
                message = "converged (no predicted decrease in the trust region)"
            else:
                message = "stationary point of the violation (locally infeasible)"
            history.append(float(f))
            viols.append(v)
            break
        y_t = y + d
        f_t, c_t, g_t, J_t = at(y_t)
        c_t, g_t, J_t = np.asarray(c_t, float), np.asarray(g_t, float), np.asarray(J_t, float)
        usable = bool(np.isfinite(f_t) and np.all(np.isfinite(c_t)) and violation(c_t) <= unusable
                      and np.all(np.isfinite(g_t)) and np.all(np.isfinite(J_t)))
        if usable:
            consider(y_t, float(f_t), violation(c_t))
            ared = phi - (wf * f_t + Mk * violation(c_t, tau))
            ratio = ared / pred
        else:
            ratio = -np.inf
        dn = float(np.max(np.abs(d) / sscale))
        if usable:  # the curvature of this phase's Lagrangian wf·f − λᵀc along d, multipliers of this step
            B = _bfgs(B, d, (wf * g_t - J_t.T @ lam_qp) - (wf * g - J.T @ lam_qp))
        c_prev, J_prev = c, J
        ok = ratio >= accept
        if phase == 2 and usable and violation(c_t) > max(tube, v):  # phase 2 stays near the feasible set
            ok, ratio = False, min(ratio, 0.0)
        if ok:
            y, f, c, g, J = y_t, float(f_t), c_t, g_t, J_t
            accepted += 1
            if phase1 is None and violation(c) <= slack:
                phase1 = it
        if ratio >= 0.75 and dn >= 0.9 * delta:
            delta = min(2.0 * delta, max_radius)
        elif ratio < 0.25:
            delta = 0.25 * dn
        history.append(float(f))
        viols.append(violation(c))
        if progress:
            line = (f"iteration {it}: phase {phase}, objective {f:.4f}, worst constraint {-violation(c):+.5f}, "
                    f"{'accepted' if ok else 'rejected'} (ratio {ratio:.2f}), radius {delta:.2e}")
            if row_names is not None and len(row_names) == c.size:
                line += f"; worst row {row_names[int(np.argmin(c))]}"
                if not ok and usable:
                    # the linear model's error (optimistic > 0) on the rows the trial point violates
                    err = np.where(c_t < 0.0, (c_prev + J_prev @ d) - c_t, -np.inf)
                    if np.any(np.isfinite(err)):
                        line += f"; model error {float(np.max(err)):.2e} at {row_names[int(np.argmax(err))]}"
            progress(line)
        if delta < min_radius:
            message = "trust radius below min_radius"
            break
        if max_seconds is not None and time.monotonic() - t_start > max_seconds:
            message = f"time limit reached ({max_seconds:.0f} s)"
            break
    return TrustRegionResult(
        x=best["x"], f=best["f"], violation=best["v"], feasible=best["v"] <= slack, nit=nit, accepted=accepted,
        phase1_iterations=phase1, message=message, radius=delta, history=tuple(history), violations=tuple(viols),
    )
