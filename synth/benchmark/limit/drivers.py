"""Drivers of the limit: :func:`solve_limit` (one basis) and :func:`limit` (bases of growing size,
verified).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from synth.benchmark.config import DesignConfig
from synth.benchmark.limit.data import LimitData
from synth.benchmark.limit.frequency import _passive_reference
from synth.benchmark.limit.prepare import prepare
from synth.benchmark.limit.problem import COEF_NORM_MAX, LimitProblem, PEAK_SIGNALS
from synth.benchmark.limit.results import ActiveConstraint, LimitResult, LimitStep
from synth.benchmark.limit.solve import _Solution, _margin, _peak_ratios, _pulse_margins, _solve_socp, _verify
from synth.benchmark.limit.youla import youla_controller
from synth.exceptions import InfeasibleError, ParameterError
from synth.youla.basis import OrthonormalBasis, takenaka_malmquist


# =============================================================================================
# drivers
# =============================================================================================


def _active(data: LimitData, sol: _Solution, tol: float) -> tuple[ActiveConstraint, ...]:
    out: list[ActiveConstraint] = []
    x = sol.x
    # binding = at the bound the design used (tightened by DESIGN_MARGIN for cones and the force)
    for c in data.cones[1:]:
        v = c.value(x)
        if v >= (1 - tol) * c.bound * (1.0 - _margin(data, c)):
            scen = "noise" if c.kind == "noise_force" else data.problem.road
            out.append(ActiveConstraint(c.name, scen, v, c.bound, v / c.bound, sol.duals.get(c.name)))
    for pd in data.pulses:
        z = pd.z0 + pd.Z @ x
        body = pd.t < pd.t_decay
        mu, ml = _pulse_margins(pd)
        for j, s in enumerate(PEAK_SIGNALS):
            zmax, zmin = float(z[j, body].max()), float(z[j, body].min())
            if s == "force_actuator":
                m = max(zmax, -zmin)
                if m >= (1 - tol) * pd.upper[j] * (1.0 - mu[j]):
                    out.append(ActiveConstraint("peak_force_actuator", pd.pulse, m, pd.upper[j], m / pd.upper[j]))
                continue
            if zmax >= (1 - tol) * pd.upper[j] * (1.0 - mu[j]):
                out.append(ActiveConstraint(f"peak_{s}_ext", pd.pulse, zmax, pd.upper[j], zmax / pd.upper[j]))
            if zmin <= (1 - tol) * pd.lower[j] * (1.0 - ml[j]):
                out.append(ActiveConstraint(f"peak_{s}_comp", pd.pulse, zmin, pd.lower[j], zmin / pd.lower[j]))
    return tuple(out)


def _as_problem(problem: Any) -> LimitProblem:
    if isinstance(problem, LimitProblem):
        return problem

    if isinstance(problem, DesignConfig):
        return LimitProblem.from_config(problem)
    raise ParameterError(
        f"problem must be a LimitProblem or a synth.benchmark.config.DesignConfig, got {type(problem).__name__}"
    )


def _as_bases(basis: Any, lo: float, hi: float) -> list[OrthonormalBasis]:
    if isinstance(basis, OrthonormalBasis):
        return [basis]
    if isinstance(basis, (int, np.integer)) and not isinstance(basis, bool):
        return [takenaka_malmquist(int(basis), lo, hi)]
    if isinstance(basis, Sequence) and not isinstance(basis, str) and len(basis) > 0:
        out: list[OrthonormalBasis] = []
        for b in basis:
            out += _as_bases(b, lo, hi)
        return out
    raise ParameterError(
        f"basis must be a size, an OrthonormalBasis or a non-empty sequence of them, got {basis!r}"
    )


def solve_limit(
    data: LimitData,
    *,
    verify: bool = True,
    tol: float = 1e-8,
    max_rounds: int = 25,
    cut_tol: float = 1e-4,
    cuts_per_signal: int = 6,
    active_tol: float = 2e-3,
    verify_tol: float = 0.01,
    solver_options: Mapping[str, Any] | None = None,
) -> LimitResult:
    """Solve the SOCP of one basis (cutting planes on the pulses), realize and verify ``K(Q)``.

    Parameters
    ----------
    data : LimitData
        From :func:`prepare`.
    verify : bool
        Verify the realized controller with :func:`synth.benchmark.evaluate.evaluate`.
    tol : float
        Clarabel gap and feasibility tolerances.
    max_rounds : int
        Cutting-plane rounds at most.
    cut_tol : float
        A pulse sample is cut when it exceeds its bound by more than this fraction of the limit.
    cuts_per_signal : int
        Cuts added per signal, pulse and side in one round (the largest local maxima).
    active_tol : float
        Relative slack under which a constraint is reported as binding.
    verify_tol : float
        Tolerance of the comfort mismatch between the affine design model and the verification (a grid
        error).  The verified pulse peaks and k·σ have none: they pass iff within their limits.

    Returns
    -------
    LimitResult
        With a one-step history.
    """
    t0 = time.perf_counter()
    sol = _solve_socp(data, tol=tol, max_rounds=max_rounds, cut_tol=cut_tol, cuts_per_signal=cuts_per_signal,
                      solver_options=solver_options)
    theta = (sol.x.reshape(4, data.basis.size) * data.scale[:, None])
    K = youla_controller(data.G if data.Gd is None else data.Gd, data.K0, data.basis, theta)
    warnings: list[str] = []
    coef_norm = float(np.linalg.norm(sol.x))
    if coef_norm > 0.999 * COEF_NORM_MAX:
        warnings.append(
            f"scaled coefficient norm {coef_norm:.3g} reached its bound {COEF_NORM_MAX:.0e}: the problem is "
            "ill-conditioned (directions of Q the road does not excite; is the measurement noise modelled?)"
        )
    if sol.max_violation > data.decay_fraction and sol.iterations >= max_rounds:
        warnings.append(f"cutting planes stopped after {max_rounds} rounds with violation {sol.max_violation:.3g}")
    ver = _verify(data, K, sol.value, verify_tol) if verify else None
    if ver is not None and not ver.stable:
        warnings.append("the realized K(Q) does not stabilize the truck (numerically ill-conditioned realization)")
    elif ver is not None and ver.comfort_mismatch > verify_tol:
        warnings.append(
            f"affine comfort {sol.value:.4g} vs realized {ver.comfort_rms:.4g}: mismatch "
            f"{100 * ver.comfort_mismatch:.2f} % > {100 * verify_tol:g} % (ill-conditioned coefficients or grid)"
        )
    if ver is not None and ver.worst_peak_ratio > 1.0:
        warnings.append(f"verified peak ratio {ver.worst_peak_ratio:.6f} ({ver.worst_peak}) exceeds its limit (ratio > 1)")
    if ver is not None and ver.worst_sigma_ratio > 1.0:
        warnings.append(f"verified k-sigma ratio {ver.worst_sigma_ratio:.6f} exceeds its limit (ratio > 1)")
    pas = data.passive_rms
    imp = 1.0 - sol.value / pas if math.isfinite(pas) else float("nan")
    step = LimitStep(
        n_poles=data.basis.size, pole_range=(min(data.basis.poles), max(data.basis.poles)), value=sol.value,
        improvement=imp, coef_norm=coef_norm, cuts=sol.cuts, iterations=sol.iterations,
        seconds=time.perf_counter() - t0, verified_value=None if ver is None else ver.comfort_rms,
    )
    values = {c.name: c.value(sol.x) for c in data.cones}
    return LimitResult(
        problem=data.problem, basis=data.basis, value=sol.value, passive=pas, nominal=data.nominal_rms,
        improvement=imp, coefficients=theta, controller=K, active=_active(data, sol, active_tol),
        history=(step,), verification=ver, values=values, warnings=tuple(warnings), data=data,
    )


#: extra tightening added to a pulse limit's design margin beyond the excess the verification found
TIGHTEN_EXTRA = 3e-4


def tightened(data: LimitData, evaluation: Any, *, extra: float = TIGHTEN_EXTRA) -> tuple[LimitData, list[str]]:
    """The problem data with the design margin of every pulse limit the verification found exceeded
    raised by twice the excess (plus `extra`).

    The design holds the pulse limits on its stored grid; the verifying evaluation simulates on a finer
    grid and a longer horizon, where a peak may exceed the limit by a fraction of a percent. Each
    exceeded margin grows by twice the excess (plus `extra`): the stored grid can miss the verified
    peak's instant, so one excess' worth removes only part of it.

    Returns
    -------
    data : LimitData
        With new ``margin_upper`` / ``margin_lower`` of the affected pulses (the rest shared).
    changed : list of str
        ``"figure@pulse: margin a -> b"`` per raised margin (empty: nothing exceeded).
    """
    # every verified ratio, also against a limit that is the passive truck's own peak (effective-limit
    # rule): a design that exceeds it is worse than passive there; where no controller can lower that
    # peak the verification finds it equal, not above
    ratios = {(p, s, side): r for p, s, side, r in
              _peak_ratios(evaluation, float(data.problem.load), [pd.pulse for pd in data.pulses],
                           data.problem.force_limit)}
    out, changed = [], []
    for pd in data.pulses:
        mu, ml = (np.array(m, dtype=float) for m in _pulse_margins(pd))
        for j, sname in enumerate(PEAK_SIGNALS):
            if sname == "force_actuator":  # one magnitude against both margins
                r = ratios[(pd.pulse, sname, "both")]
                sides = (("peak_force_actuator (upper)", r, mu), ("peak_force_actuator (lower)", r, ml))
            else:
                sides = ((f"peak_{sname}_ext", ratios[(pd.pulse, sname, "ext")], mu),
                         (f"peak_{sname}_comp", ratios[(pd.pulse, sname, "comp")], ml))
            for name, r, m in sides:
                if r > 1.0:
                    # twice the excess: the stored design grid can sit off the verified peak's instant
                    # (measured: one excess' worth of margin removed a quarter of a 0.4 % excess)
                    new = float(min(m[j] + 2.0 * (r - 1.0) + extra, 0.5))
                    changed.append(f"{name}@{pd.pulse}: verified {r:.6f}, margin {m[j]:.4g} -> {new:.4g}")
                    m[j] = new
        out.append(dataclasses.replace(pd, margin_upper=mu, margin_lower=ml))
    return dataclasses.replace(data, pulses=tuple(out)), changed


def limit(
    problem: LimitProblem | Any,
    basis: int | OrthonormalBasis | Sequence[int | OrthonormalBasis] = (10, 20, 30),
    *,
    pole_range: tuple[float, float] = (0.3, 1000.0),
    verify: bool = True,
    verify_all: bool = False,
    grid: Mapping[str, Any] | None = None,
    progress: Any = None,
    tighten_rounds: int = 3,
    **solve_options: Any,
) -> LimitResult:
    """Limit of performance: minimal weighted comfort RMS over all stabilizing LTI controllers.

    Solves the Youla SOCP for every basis in `basis` (a size ``N``: Takenaka–Malmquist with N
    geometrically spaced real poles over `pole_range`, per measurement channel), smallest first,
    and returns the last one with the whole history as convergence evidence.

    Parameters
    ----------
    problem : LimitProblem or synth.benchmark.config.DesignConfig
    basis : int, OrthonormalBasis or sequence of them
    pole_range : (float, float)
        Range of the basis poles for integer sizes, rad/s.
    verify : bool
        Verify the final controller (:func:`synth.benchmark.evaluate.evaluate`).
    verify_all : bool
        Verify every basis size (slower).
    grid : mapping, optional
        Keyword arguments of :func:`prepare` (grid densities, horizon, steps).
    progress : callable, optional
        Called with a short message per basis size.
    tighten_rounds : int
        When the final design's verified pulse peaks exceed a limit (the design grid is coarser than
        the verification's), re-solve up to this many times with those limits' design margins raised
        (:func:`tightened`); each round is one more step in the history and a warning line. A round
        that is infeasible or does not verify stable ends the rounds and keeps the design before it.
        0: never.
    **solve_options
        Keyword arguments of :func:`solve_limit`.

    Returns
    -------
    LimitResult

    Raises
    ------
    InfeasibleError
        No Q of the basis meets the bounds.
    SolverError
        Clarabel fails.
    """
    prob = _as_problem(problem)
    bases = _as_bases(basis, *pole_range)
    passive = _passive_reference(prob)
    history: list[LimitStep] = []
    result: LimitResult | None = None
    for i, b in enumerate(bases):
        t0 = time.perf_counter()
        if progress:
            progress(f"basis of {b.size} poles per channel")
        data = prepare(prob, b, passive=passive, **dict(grid or {}))
        last = i == len(bases) - 1
        result = solve_limit(data, verify=verify and (last or verify_all), **solve_options)
        step = result.history[0]
        history.append(LimitStep(**{**step.__dict__, "seconds": time.perf_counter() - t0}))
    assert result is not None
    notes: list[str] = []
    for _round in range(int(tighten_rounds)):
        ver = result.verification
        if ver is None or not ver.stable or ver.evaluation is None or ver.worst_peak_ratio <= 1.0:
            break
        data, changed = tightened(result.data, ver.evaluation)
        if not changed:
            break
        if progress:
            progress(f"verified peak {ver.worst_peak_ratio:.6f} x its limit: re-solve with " + "; ".join(changed))
        t0 = time.perf_counter()
        try:
            tighter = solve_limit(data, verify=True, **solve_options)
        except InfeasibleError:
            notes.append("tightened pulse margins (" + "; ".join(changed) + ") are infeasible: the design above is kept")
            break
        if tighter.verification is None or not tighter.verification.stable:
            notes.append("the design with tightened pulse margins did not verify stable: the design above is kept")
            break
        result = tighter
        step = result.history[0]
        history.append(LimitStep(**{**step.__dict__, "seconds": time.perf_counter() - t0}))
        notes.append("re-solved with tightened pulse margins: " + "; ".join(changed))
    return LimitResult(**{**result.__dict__, "history": tuple(history),
                          "warnings": tuple(result.warnings) + tuple(notes)})
