"""The cutting-plane SOCP in the basis coefficients and the independent verification of its
attaining controller by :func:`synth.benchmark.evaluate.evaluate`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import control
import cvxpy as cp
import numpy as np

from synth.benchmark.evaluate import DEFLECTIONS, evaluate, MEASUREMENTS
from synth.benchmark.evaluate.controller import _as_controller
from synth.benchmark.evaluate.models import _closed_loop_poles
from synth.benchmark.limit.data import LimitData, _Cone, _PulseData
from synth.benchmark.limit.problem import COEF_NORM_MAX, DESIGN_MARGIN, PEAK_SIGNALS, STOCHASTIC_SIGNALS
from synth.benchmark.limit.results import LimitVerification
from synth.benchmark.limits import deflection_limits
from synth.exceptions import InfeasibleError, SolverError, UnstableError


# =============================================================================================
# the SOCP with cutting planes
# =============================================================================================
@dataclass(frozen=True)
class _Solution:
    x: np.ndarray
    value: float
    cuts: int
    iterations: int
    duals: Mapping[str, float]
    max_violation: float


def _local_maxima(v: np.ndarray, count: int) -> np.ndarray:
    """Indices of up to `count` largest positive local maxima of `v`."""
    if v.size < 3:
        c = np.flatnonzero(v > 0)
    else:
        inner = (v[1:-1] >= v[:-2]) & (v[1:-1] >= v[2:]) & (v[1:-1] > 0)
        c = np.flatnonzero(inner) + 1
        if v[0] > 0 and v[0] >= v[1]:
            c = np.append(c, 0)
        if v[-1] > 0 and v[-1] >= v[-2]:
            c = np.append(c, v.size - 1)
    if c.size > count:
        c = c[np.argsort(v[c])[-count:]]
    return c


def _pulse_margins(pd: _PulseData) -> tuple[np.ndarray, np.ndarray]:
    S = pd.upper.size
    if pd.margin_upper is None or pd.margin_lower is None:  # force only (data built without margins)
        m = np.zeros(S)
        m[PEAK_SIGNALS.index("force_actuator")] = DESIGN_MARGIN
        return m, m
    return pd.margin_upper, pd.margin_lower


def _bounds_in_time(pd: _PulseData, decay_fraction: float) -> tuple[np.ndarray, np.ndarray]:
    """Upper/lower bound per (signal, stored time): the limit, shrunk on the decay window."""
    f = np.where(pd.t >= pd.t_decay, decay_fraction, 1.0)
    return pd.upper[:, None] * f[None, :], pd.lower[:, None] * f[None, :]


def _design_bounds(pd: _PulseData, decay_fraction: float) -> tuple[np.ndarray, np.ndarray]:
    """The bounds a design holds per (signal, stored time): :func:`_bounds_in_time` tightened by the pulse
    design margins (none where the effective limit is the passive truck's own peak, which no controller can
    lower: docs/benchmark.md §4), ``hi · (1 - μ)`` and ``lo · (1 - μ)``. One rule for the limit's SOCP, the
    refinement's steps and its figures (the figures once added the full margin ``μ·|lim|`` on the decay
    window too, ``(1 - f) μ`` stricter than the steps: measured, every restoring step of a knot then landed
    2e-4 beyond the figures there and was refused)."""
    hi, lo = _bounds_in_time(pd, decay_fraction)
    mu, ml = _pulse_margins(pd)
    return hi * (1.0 - mu)[:, None], lo * (1.0 - ml)[:, None]


def _violations(pd: _PulseData, x: np.ndarray | None, decay_fraction: float, *,
                design: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Normalized violations ``(z - hi)/|lim|`` and ``(lo - z)/|lim|``, shape (S, T), of the responses at the
    basis coefficients `x` (None: the stored nominal ``z0``); `design`: of the design bounds
    (:func:`_design_bounds`), else of the limits in time (:func:`_bounds_in_time`)."""
    z = pd.z0 if x is None else pd.z0 + pd.Z @ x
    hi, lo = (_design_bounds if design else _bounds_in_time)(pd, decay_fraction)
    return (z - hi) / np.abs(pd.upper)[:, None], (lo - z) / np.abs(pd.lower)[:, None]


def _soc(lhs: Any, c: _Cone, s: float, x: Any) -> Any:
    """The cone ``‖(R x + r, rest)‖ / s ≤ lhs`` of a compressed variance (:class:`_Cone`), scaled by `s`."""
    return cp.SOC(lhs, cp.hstack([(c.R @ x + c.r) / s, np.array([c.rest / s])]))


def _solve_socp(data: LimitData, *, tol: float, max_rounds: int, cut_tol: float, cuts_per_signal: int,
                solver_options: Mapping[str, Any] | None) -> _Solution:
    n = 4 * data.basis.size
    dec = data.decay_fraction
    # initial cuts: the nominal loop's worst points, and a coarse uniform subsample
    cuts: list[set[tuple[int, int, int]]] = []  # per pulse: (signal, time index, side)
    for pd in data.pulses:
        vh, vl = _violations(pd, np.zeros(n), dec)
        cset: set[tuple[int, int, int]] = set()
        T = pd.t.size
        stride = max(1, T // 60)
        for s in range(vh.shape[0]):
            for side, v in ((0, vh[s]), (1, vl[s])):
                for k in _local_maxima(v + 1.0, 4):  # the 4 highest relative peaks
                    cset.add((s, int(k), side))
                for k in range(0, T, stride):
                    cset.add((s, k, side))
        cuts.append(cset)
    x = cp.Variable(n)
    t = cp.Variable()
    options = {"tol_gap_abs": tol, "tol_gap_rel": tol, "tol_feas": tol, "max_iter": 300}
    options.update(solver_options or {})
    history_violation = math.inf
    for rnd in range(1, max_rounds + 1):
        # a bound on the scaled coefficient norm keeps the problem well-posed: directions of Q the
        # road and noise barely excite are otherwise free, and the optimizer parks 1e7+ coefficients
        # there whose realized loop violates the stochastic bounds between grid points (seen at 20
        # poles: a verified k-sigma ratio of 742 for a design value of 1)
        cons = [cp.norm(x, 2) <= COEF_NORM_MAX]
        obj = data.cones[0]
        oscale = max(obj.value(np.zeros(n)), 1e-12)
        cons.append(_soc(t, obj, oscale, x))
        cone_cons = []
        for c in data.cones[1:]:
            cc = _soc(cp.Constant(1.0), c, c.bound * (1.0 - _margin(data, c)), x)
            cone_cons.append((c, cc))
            cons.append(cc)
        if data.sensitivity is not None:
            sd = data.sensitivity
            Sm = sd.bound * (1.0 - DESIGN_MARGIN)
            re = sd.M.real @ x + sd.s0.real
            im = sd.M.imag @ x + sd.s0.imag
            cons.append(cp.norm(cp.vstack([re, im]), 2, axis=0) <= Sm)
        lin_rows, lin_rhs = [], []
        for pd, cset in zip(data.pulses, cuts):
            hi, lo = _design_bounds(pd, dec)
            for s, k, side in sorted(cset):
                if side == 0:
                    lin_rows.append(pd.Z[s, k] / abs(pd.upper[s]))
                    lin_rhs.append((hi[s, k] - pd.z0[s, k]) / abs(pd.upper[s]))
                else:
                    lin_rows.append(-pd.Z[s, k] / abs(pd.lower[s]))
                    lin_rhs.append((pd.z0[s, k] - lo[s, k]) / abs(pd.lower[s]))
        lin = None
        if lin_rows:
            lin = np.asarray(lin_rows) @ x <= np.asarray(lin_rhs)
            cons.append(lin)
        prob = cp.Problem(cp.Minimize(t), cons)
        # Clarabel at the requested tolerance; on a numerical failure once more at 100x looser
        # tolerances (the result is then "optimal_inaccurate" at worst, and checked below)
        for attempt, opts in enumerate((options, {**options, "tol_gap_abs": 100 * tol, "tol_gap_rel": 100 * tol,
                                                  "tol_feas": 100 * tol, "max_iter": 600})):
            try:
                prob.solve(solver=cp.CLARABEL, **opts)
                break
            except cp.error.SolverError as exc:
                if attempt == 1:
                    raise SolverError(f"Clarabel failed on the limit SOCP (round {rnd}, tolerances {tol:g} and "
                                      f"{100 * tol:g}): {exc}", status="error") from exc
        status = prob.status
        if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            names = [c.name for c in data.cones[1:]] + [f"pulse {pd.pulse}" for pd in data.pulses]
            raise InfeasibleError(
                f"the limit problem is infeasible (status {status!r}, round {rnd}): no Q in the basis of "
                f"{data.basis.size} poles meets every bound", objectives=names,
            )
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or x.value is None:
            raise SolverError(f"Clarabel returned status {status!r} on the limit SOCP (round {rnd})", status=status)
        xv = np.asarray(x.value, dtype=float)
        worst = 0.0
        added = 0
        for pd, cset in zip(data.pulses, cuts):
            vh, vl = _violations(pd, xv, dec)
            for s in range(vh.shape[0]):
                for side, v in ((0, vh[s]), (1, vl[s])):
                    if v.max() > cut_tol:
                        worst = max(worst, float(v.max()))
                        for k in _local_maxima(v - cut_tol, cuts_per_signal):
                            key = (s, int(k), side)
                            if key not in cset:
                                cset.add(key)
                                added += 1
        history_violation = worst
        if added == 0:
            break
    duals = {c.name: float(np.atleast_1d(cc.dual_value[0])[0]) if cc.dual_value is not None else float("nan")
             for c, cc in cone_cons} if cone_cons else {}
    if lin is not None and lin.dual_value is not None:
        duals["pulses"] = float(np.sum(lin.dual_value))
    return _Solution(xv, obj.value(xv), sum(len(c) for c in cuts), rnd, duals, history_violation)


# =============================================================================================
# verification
# =============================================================================================
def _verify(data: LimitData, K: control.StateSpace, value: float, tol: float,
            quantizers: Any = None) -> LimitVerification:
    """The independent evaluation of `K` on the problem's load, road and pulses (`quantizers`: the
    converters in the loop, e.g. :func:`synth.benchmark.spec.measurement_quantizers`, as the design
    pipeline evaluates a discrete controller; None: linear measurements)."""
    p = data.problem
    L = float(p.load)
    noise = dict(zip(MEASUREMENTS, p.noise))
    d = p.delay_samples if p.sample_time is not None else 0
    try:
        ev = evaluate(K, loads=(L,), v=p.v, roads=(p.road,), pulses=p.pulses, noise=noise, anti_alias=p.anti_alias,
                      noise_band=p.noise_band, params_factors=dict(p.factors) or None, delay_samples=d,
                      quantizers=quantizers)
    except UnstableError as exc:
        return LimitVerification(False, float("nan"), float("nan"), float("nan"), float("inf"), str(exc),
                                 float("inf"), False, tol, None)

    ctrl = _as_controller(K, noise=None, quantizers=None, delay_samples=d, noise_band=p.noise_band)
    poles = _closed_loop_poles(p.params(), ctrl)
    comfort = ev.figure("rms_acc_cabin_w", load=L, road=p.road).value
    worst, where = _worst_peak(ev, L, p.pulses, p.force_limit)
    lim = None

    lim = deflection_limits(p.params())
    ws = 0.0
    if p.k_sigma is not None:
        for s in STOCHASTIC_SIGNALS:
            lo, hi = lim[s]
            bound = max(min(hi, -lo) / p.k_sigma, data.passive_sigma.get(s, 0.0))
            ws = max(ws, ev.figure(f"rms_{s}", load=L, road=p.road).value / bound)
    mism = abs(comfort - value) / value
    # a limit holds iff its margin is >= 0, as in the evaluation (no pass tolerance on the spec's limits);
    # `tol` bounds only the agreement of the affine design model with the verification (a grid error)
    passed = bool(worst <= 1.0 and ws <= 1.0 and mism <= tol)
    return LimitVerification(True, float(np.max(poles.real)), float(comfort), float(mism), float(worst), where,
                             float(ws), passed, tol, ev)


def _peak_ratios(ev: Any, load: float, pulses: Sequence[str], force_limit: float) -> list[tuple[str, str, str, float]]:
    """Every verified pulse peak over its limit: ``(pulse, signal, side, ratio)``, side ``"ext"`` /
    ``"comp"`` for a deflection (against its effective limit) and ``"both"`` for the actuator force
    (its peak magnitude against `force_limit`)."""
    out: list[tuple[str, str, str, float]] = []
    for pulse in pulses:
        for s in DEFLECTIONS:
            for side in ("ext", "comp"):
                f = ev.figure(f"peak_{s}_{side}", load=load, pulse=pulse)
                out.append((pulse, s, side, float(f.value / f.limit)))
        f = ev.figure("peak_force_actuator", load=load, pulse=pulse)
        out.append((pulse, "force_actuator", "both", float(f.value / force_limit)))
    return out


def _worst_peak(ev: Any, load: float, pulses: Sequence[str], force_limit: float) -> tuple[float, str]:
    worst, where = 0.0, ""
    for pulse, s, side, r in _peak_ratios(ev, load, pulses, force_limit):
        if r > worst:
            name = "peak_force_actuator" if side == "both" else f"peak_{s}_{side}"
            worst, where = r, f"{name} on {pulse}"
    return float(worst), where




def _margin(data: LimitData, c: Any) -> float:
    """Design margin of a cone: none where the bound is the passive truck's own σ (which the rear
    actuator may be unable to lower, e.g. the unloaded trailer tire), DESIGN_MARGIN elsewhere."""
    if c.kind == "sigma":
        sname = c.name[len("sigma_"):]
        if c.bound <= data.passive_sigma.get(sname, 0.0) * (1 + 1e-9):
            return 0.0
    return DESIGN_MARGIN
