"""Pulse data of the limit problem: the Table 2 pulse responses of the nominal loop and the basis
(continuous, and on the sampled-data kernel for a digital limit), the effective peak limits and the
pulse peak ratios of a controller.
"""

from __future__ import annotations

import math
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate import MEASUREMENTS, simulate_sampled_data
from synth.benchmark.limit.data import LimitData, PulseSpec, _PulseData
from synth.benchmark.limit.problem import DESIGN_MARGIN, LimitProblem, PEAK_MARGIN, PEAK_SIGNALS
from synth.benchmark.limit.youla import _mats, _nominal_loop
from synth.benchmark.road import axle_delays, pulse_inputs, PULSES
from synth.benchmark.truck import truck_model
from synth.lti.plant import close_loop
from synth.lti.response import foh_matrices, simulate_lti
from synth.lti.sampled import sampled_loop, simulate
from synth.youla.basis import OrthonormalBasis


# ------------------------------------------------------------------------------ time domain
def _lsim_states(A: np.ndarray, B: np.ndarray, dt: float, U: np.ndarray,
                 keep: np.ndarray) -> np.ndarray:
    """States at the indices `keep` of ``x' = A x + B u`` from rest, batched.

    ``U`` has shape ``(T, m, nb)``: ``nb`` independent runs.  Returns ``(len(keep), n, nb)``.
    """
    Phi, G1, G2 = foh_matrices(A, B, dt)
    T, m, nb = U.shape
    n = A.shape[0]
    V = np.einsum("ij,tjb->tib", G1 - G2, U[:-1]) + np.einsum("ij,tjb->tib", G2, U[1:])
    out = np.empty((keep.size, n, nb))
    x = np.zeros((n, nb))
    j = 0
    for k in range(T):
        if j < keep.size and keep[j] == k:
            out[j] = x
            j += 1
            if j == keep.size:
                break
        if k < T - 1:
            x = Phi @ x + V[k]
    return out


def pulse_spec(problem: LimitProblem, params: Any, passive: Any, pulse: str, *, horizon: float,
               dt_max: float, decay_window: float) -> PulseSpec:
    """The fine grid, road inputs and effective limits of one pulse (no controller, no basis).

    Continuous problems: step ``min(dt_max, l_d/v / 50)`` over `horizon`; digital ones: whole samples
    of ``M = ceil(Ts / min(dt_max, l_d/v / 20))`` steps over ``ceil(horizon/Ts) + 1`` samples.  The
    limits are :func:`_peak_limits` with the passive truck's own peaks on this grid.
    """
    q_max, ld = float(PULSES[pulse].q_max), float(PULSES[pulse].ld_over_v)
    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    if problem.sample_time is None:
        # l_d/v / 50: the continuous limit controller's force follows the tiny pulse (11.6 ms) with
        # transients of a few samples at l_d/v / 20 (verified 1.011-1.015 x 100 kN with the 2.5 % margin)
        M = 1
        dt = min(dt_max, ld / 50.0)
        T = int(math.ceil(horizon / dt)) + 1
    else:
        Ts = float(problem.sample_time)
        M = max(1, int(math.ceil(Ts / min(dt_max, ld / 20.0))))
        dt = Ts / M
        T = (int(math.ceil(horizon / Ts)) + 1) * M
    t = np.arange(T) * dt
    t_decay = horizon - decay_window if problem.sample_time is None else float(t[-1]) - decay_window
    w = pulse_inputs(t, q_max, ld, (tau_r, tau_t))
    lim = _peak_limits(problem, passive, pulse, _passive_peaks_on_grid(params, t, w))
    return PulseSpec(pulse, t, w, dt, M, t_decay, lim["upper"], lim["lower"], lim["margin_upper"],
                     lim["margin_lower"], lim["passive_upper"], lim["passive_lower"])


def _stored(ps: PulseSpec, tau_t: float, dt_store_slow: float) -> np.ndarray:
    """Indices of the fine grid the design keeps: every step until ``τ_t + 3 l_d/v + 1 s``, then every
    `dt_store_slow`."""
    ld = float(PULSES[ps.pulse].ld_over_v)
    t_fast = tau_t + 3.0 * ld + 1.0
    stride = max(1, int(round(dt_store_slow / ps.dt)))
    idx = np.arange(ps.n_fine)
    return idx[(ps.t <= t_fast) | (idx % stride == 0)]


def _pulse_data(problem: LimitProblem, params: Any, G: control.StateSpace, K0: control.StateSpace,
                basis: OrthonormalBasis, scale: np.ndarray, ps: PulseSpec, *,
                dt_store_slow: float) -> _PulseData:
    if problem.sample_time is not None:
        return _pulse_data_sampled(problem, params, G, K0, basis, scale, ps, dt_store_slow=dt_store_slow)
    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    t, w, dt, T = ps.t, ps.w, ps.dt, ps.n_fine
    idx = np.arange(T)
    keep = _stored(ps, tau_t, dt_store_slow)
    nl = _nominal_loop(G, K0)
    A, B, C, D = nl["A"], nl["B"], nl["C"], nl["D"]
    outs = nl["outputs"]
    iz = [outs.index(s) for s in PEAK_SIGNALS]
    ie = [outs.index(m + "_m") for m in MEASUREMENTS]
    # nominal response (v = 0, n = 0) on the full fine grid
    X = _lsim_states(A, B[:, :3], dt, w[:, :, None], idx)[:, :, 0]
    Y = X @ C.T + w @ D[:, :3].T
    z0 = Y[:, iz]  # (T, S)
    e = Y[:, ie]  # (T, 4)
    # v = e_i: 4 runs of the v-input, outputs the peak signals
    Xv = _lsim_states(A, B[:, 7:8], dt, e[:, None, :], idx)  # (T, n, 4)
    g = np.einsum("pn,tnb->tpb", C[iz], Xv) + D[iz, 7][None, :, None] * e[:, None, :]  # (T, S, 4)
    S = len(iz)
    Ab, Bb, Cb = basis.state_space()
    Xb = _lsim_states(Ab, Bb, dt, g.reshape(T, 1, S * 4), keep)  # (Tk, N, S*4)
    Nb = basis.size
    zeta = np.einsum("kn,tnb->tkb", Cb, Xb).reshape(keep.size, Nb, S, 4)  # (Tk, N, S, 4)
    Z = np.transpose(zeta, (2, 0, 3, 1)).reshape(S, keep.size, 4 * Nb)  # column i*N + k
    Z = Z * np.repeat(scale, Nb)[None, None, :]
    return _PulseData(ps.pulse, t[keep], np.ascontiguousarray(z0[keep].T), Z, ps.upper, ps.lower,
                      t_decay=ps.t_decay, margin_upper=ps.margin_upper,
                      passive_upper=ps.passive_upper, passive_lower=ps.passive_lower,
                      margin_lower=ps.margin_lower)


def _passive_peaks_on_grid(params: Any, t: np.ndarray, w: np.ndarray) -> dict[str, tuple[float, float]]:
    """(smallest, largest) sample of every deflection of :data:`PEAK_SIGNALS` of the passive truck on the
    design's own fine grid `t` with the road inputs `w` (linear between the samples, as the design's).

    Where an effective limit is the passive truck's own peak (a peak no controller can move, such as the
    front tire on the tiny pulse), the design model compares its response with this one: computed on the
    same grid with the same interpolation of the road, so the grid's O(dt²) error is common to both and
    cannot make the constraint unsatisfiable (it did by 2e-6 of the tiny-pulse front-tire peak).
    """

    P = truck_model(params, active=False, dof=10)
    names = list(P.output_labels)
    A, B, C, D = _mats(P)
    X = _lsim_states(A, B[:, :3], float(t[1] - t[0]), w[:, :, None], np.arange(t.size))[:, :, 0]
    out = {}
    for s in PEAK_SIGNALS:
        if s == "force_actuator":
            continue
        i = names.index(s)
        y = X @ C[i] + w @ D[i, :3]
        out[s] = (float(np.min(y)), float(np.max(y)))
    return out


def _peak_limits(problem: LimitProblem, passive: Any, pulse: str,
                 own: dict[str, tuple[float, float]] | None = None) -> dict[str, np.ndarray]:
    """Effective limits of :data:`PEAK_SIGNALS` on one pulse and the design's tightening of each.

    The force bound is tightened by :data:`DESIGN_MARGIN`, a deflection limit by up to
    :data:`PEAK_MARGIN` where it is the printed limit (never below the passive truck's own peak),
    and not at all where it is the passive truck's own peak (the effective-limit rule of
    docs/benchmark.md §4: no controller can lower that peak).
    """
    S = len(PEAK_SIGNALS)
    upper, lower, mu, ml = np.empty(S), np.empty(S), np.zeros(S), np.zeros(S)
    pu, pl = np.zeros(S), np.zeros(S)
    for j, sname in enumerate(PEAK_SIGNALS):
        if sname == "force_actuator":
            upper[j], lower[j] = problem.force_limit, -problem.force_limit
            mu[j] = ml[j] = DESIGN_MARGIN
            continue
        fu = passive.figure(f"peak_{sname}_ext", load=float(problem.load), pulse=pulse)
        fl = passive.figure(f"peak_{sname}_comp", load=float(problem.load), pulse=pulse)
        upper[j], lower[j] = fu.limit, fl.limit
        pu[j] = own[sname][1] if own is not None else float(fu.passive_value)
        pl[j] = own[sname][0] if own is not None else float(fl.passive_value)
        if own is not None:  # a limit that is the passive truck's own peak: that peak on the design's grid
            if fu.printed_limit is not None:
                upper[j] = max(float(fu.printed_limit), own[sname][1])
            if fl.printed_limit is not None:
                lower[j] = min(float(fl.printed_limit), own[sname][0])
        # never tighten below the passive truck's own peak: a peak set before the rear actuator can
        # act (the tiny pulse) is the passive one, and a margin there costs the whole design (a
        # 0.3 % margin on a limit 0.1 % above such a peak took the loaded limit from 0.780 to 0.938)
        mu[j] = _margin_to_passive(fu) if fu.printed_limit is None else 0.0
        ml[j] = _margin_to_passive(fl) if fl.printed_limit is None else 0.0
    return {"upper": upper, "lower": lower, "margin_upper": mu, "margin_lower": ml,
            "passive_upper": pu, "passive_lower": pl}


def _margin_to_passive(f: Any) -> float:
    """:data:`PEAK_MARGIN`, reduced so that the tightened limit stays beyond the passive truck's peak."""
    room = 1.0 - float(f.passive_value) / float(f.limit) if f.passive_value is not None and f.limit else 1.0
    return float(min(PEAK_MARGIN, max(room, 0.0)))


def _pulse_data_sampled(problem: LimitProblem, params: Any, G: control.StateSpace, K0d: control.StateSpace,
                        basis: Any, scale: np.ndarray, ps: PulseSpec, *, dt_store_slow: float) -> _PulseData:
    """Exact sampled-data pulse responses of the digital Youla loop (see :mod:`synth.benchmark.limit` ("Digital limit")).

    The lifted loop (one sample → the fine grid in between) is LTI in the sample index, so the
    response to ``v = φ_k(z) e_i`` is ``φ_k`` applied along the samples to the response to
    ``v = e_i``.
    """

    Ts, d = float(problem.sample_time), int(problem.delay_samples)
    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    M, dt, T, w = ps.substeps, ps.dt, ps.n_fine, ps.w
    n_s = T // M
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    iz = [names.index(s) for s in PEAK_SIGNALS]
    A, B, C, D = _mats(G)
    X = _lsim_states(A, B[:, :3], dt, w[:, :, None], np.arange(T))[:, :, 0]
    Y = X @ C.T + w @ D[:, :3].T  # road-only truck response on the fine grid
    S = len(iz)
    # nominal loop (v = 0) and the responses to v = e_i (no road)
    loop = sampled_loop(G, Ts, y=iy, delay_samples=d)
    nominal = simulate(loop, K0d, M, road=Y, outputs=iz)
    e = nominal.y_sampled[:, :, 0]
    z0 = nominal.y[:, :, 0]
    # one run per measurement channel i: the command v = e_i along the samples, no road
    g = simulate(loop, K0d, M, command=e[:, None, :], outputs=iz).y.reshape(n_s, M, S, 4)
    # basis filters along the samples, every (substep, signal, channel) at once
    Ab, Bb, Cb = basis.state_space()
    Nb = basis.size
    # a basis with feedthrough (synth.benchmark.refine.DirectionBasis: the controller's D) adds Db e_k
    Db = basis.feedthrough() if hasattr(basis, "feedthrough") else None
    gk = g.reshape(n_s, -1)
    xb = np.zeros((Ab.shape[0], gk.shape[1]))
    zeta = np.empty((n_s, Nb, gk.shape[1]))
    for k in range(n_s):
        zeta[k] = Cb @ xb if Db is None else Cb @ xb + Db @ gk[k][None, :]
        xb = Ab @ xb + Bb @ gk[k][None, :]
    zeta = zeta.reshape(n_s, Nb, M, S, 4)
    zeta = np.transpose(zeta, (0, 2, 3, 4, 1)).reshape(T, S, 4 * Nb)  # fine time, signal, column i*N + k
    keep = _stored(ps, tau_t, dt_store_slow)
    Z = np.ascontiguousarray(np.transpose(zeta[keep], (1, 0, 2))) * np.repeat(scale, Nb)[None, None, :]
    return _PulseData(ps.pulse, ps.t[keep], np.ascontiguousarray(z0[keep].T), Z, ps.upper, ps.lower,
                      t_decay=ps.t_decay, dt=dt, n_fine=T, substeps=M,
                      margin_upper=ps.margin_upper, margin_lower=ps.margin_lower,
                      passive_upper=ps.passive_upper, passive_lower=ps.passive_lower)


def pulse_peak_ratios(data: LimitData, K: control.StateSpace) -> dict[str, float]:
    """Largest peak / effective limit over :data:`PEAK_SIGNALS` per pulse, by simulation of `K`.

    A discrete `K` runs in the sampled-data loop (:func:`synth.benchmark.evaluate.simulate_sampled_data`,
    hold, ``delay_samples``) on the design's fine grid and horizon; a continuous one in the
    continuous loop.  A fast check for the reduction (the evaluation verifies on longer horizons).
    """

    p = data.problem
    G = data.G
    names = list(G.output_labels)
    iz = [names.index(s) for s in PEAK_SIGNALS]
    tau_r, tau_t = (float(x) for x in axle_delays(p.params(), p.v))
    out: dict[str, float] = {}
    for pd in data.pulses:
        q = PULSES[pd.pulse]
        dt = pd.dt or float(pd.t[1] - pd.t[0])
        n = pd.n_fine or pd.t.size
        t = np.arange(n) * dt
        w = pulse_inputs(t, float(q.q_max), float(q.ld_over_v), (tau_r, tau_t))
        if K.isdtime(strict=True):
            z = simulate_sampled_data(G, K, w, pd.substeps, delay_samples=p.delay_samples).y[:, iz]
        else:
            z = simulate_lti(close_loop(G, K, MEASUREMENTS), t, w)[:, iz]
        if not np.all(np.isfinite(z)):
            out[pd.pulse] = float("inf")
            continue
        ratio = np.maximum(z / pd.upper[None, :], z / pd.lower[None, :])
        out[pd.pulse] = float(np.max(ratio))
    return out
