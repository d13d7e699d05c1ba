"""Cached truck models, roads, weights and limits seen by the evaluation, and the closed loop.

The truck (with an optional anti-alias filter on the measurements), its frequency response on the
base grid, the sampled map of a digital controller and its alias factors, the closed-loop poles and
the stability check.  Cached values are read-only by convention.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from synth.benchmark.comfort import horizontal_weight, vertical_weight
from synth.benchmark.evaluate.constants import (
    DEFLECTIONS,
    MEASUREMENTS,
    _OMEGA_LOW,
    _OMEGA_MAX,
    _STOCHASTIC_SIGNALS,
)
from synth.benchmark.evaluate.controller import _Controller
from synth.benchmark.limits import ACTUATOR, deflection_limits
from synth.benchmark.road import axle_delays, PULSES, ROAD_CLASSES, temporal_psd
from synth.benchmark.truck import truck_model
from synth.exceptions import UnstableError
from synth.lti.aliasing import alias_factor, filter_outputs, hold_gramians, zoh_factor
from synth.lti.discretize import hold_response, sampled_plant
from synth.lti.plant import close_loop, ssdata
from synth.lti.response import frequency_grid, frequency_response
from synth.lti.sampled import loop_matrix, sampled_loop


# ------------------------------------------------------------------------------ models (cached)
@dataclass(frozen=True)
class _AntiAliased:
    """Truck parameters plus an analog anti-alias filter on every measurement (internal).

    Every attribute not its own is the truck parameters' (so the limits, delays and the passive
    damper read through); :func:`_truck` puts the filter in series with the measurements."""

    base: Any
    filt: Any  # synth.lti.aliasing.AntiAliasFilter

    def __getattr__(self, name: str) -> Any:
        if name in ("base", "filt"):
            raise AttributeError(name)
        return getattr(self.base, name)


@functools.lru_cache(maxsize=16)
def _truck(params: Any, active: bool) -> control.StateSpace:
    if isinstance(params, _AntiAliased):

        return filter_outputs(_truck(params.base, active), params.filt, MEASUREMENTS)

    return truck_model(params, active=active, dof=10)


def _delays(params: Any, v: float) -> tuple[float, float]:
    """Delays of the rear and trailer axles behind the front one, s."""

    tau = np.atleast_1d(np.asarray(axle_delays(params, v), dtype=float))
    if tau.size == 3:  # (0, τ_r, τ_t)
        tau = tau[1:]
    return float(tau[0]), float(tau[1])


@functools.lru_cache(maxsize=4)
def _weights() -> tuple[control.StateSpace, control.StateSpace]:
    return control.ss(vertical_weight()), control.ss(horizontal_weight())


def _limits(params: Any) -> dict[str, tuple[float, float]]:
    lim = deflection_limits(params)
    return {d: (float(lim[d][0]), float(lim[d][1])) for d in DEFLECTIONS}


def _table7() -> dict[str, dict[str, float]]:
    """Table 7 references in W / N (``synth.benchmark.limits.ACTUATOR``)."""

    out = {
        key: {"dissipated": 1e3 * ref.power_dissipated_kw, "supplied": 1e3 * ref.power_supplied_kw}
        for key, ref in ACTUATOR.references.items()
    }
    out["force"] = {"peak": float(ACTUATOR.peak_force)}
    return out


def _pulse_table() -> dict[str, tuple[float, float]]:
    out = {}
    for name, p in PULSES.items():
        q = getattr(p, "q_max", None)
        ld = getattr(p, "ld_over_v", None)
        if q is None and isinstance(p, Mapping):
            q, ld = p["q_max"], p["ld_over_v"]
        out[name] = (float(q), float(ld))
    return out


def _road_psd(omega: np.ndarray, road: str, v: float) -> np.ndarray:
    return np.asarray(temporal_psd(omega, road, v), dtype=float)


def _road_names() -> tuple[str, ...]:
    return tuple(ROAD_CLASSES)


# ------------------------------------------------------------------------------ frequency domain
@functools.lru_cache(maxsize=16)
def _base_grid(v: float, tau_t: float) -> np.ndarray:
    """Road band ``[0.1 v, π/0.002]`` plus a log grid below it down to ``_OMEGA_LOW`` for the
    measurement noise, which is white down to 0 (the road PSD is zero there)."""
    road = frequency_grid(0.1 * v, _OMEGA_MAX, delay=tau_t)
    low = frequency_grid(_OMEGA_LOW, 0.1 * v)
    return np.concatenate([low[:-1], road])


@functools.lru_cache(maxsize=32)
def _truck_fr(params: Any, active: bool, v: float) -> tuple[np.ndarray, np.ndarray]:
    _, tau_t = _delays(params, v)
    omega = _base_grid(v, tau_t)
    return omega, frequency_response(_truck(params, active), 1j * omega)


def _sampled_map(ctrl: _Controller, omega: np.ndarray, params: Any) -> np.ndarray:
    """``M(e^{jωTs})`` (N, 4): the applied (held) sample sequence per unit sampled measurement.

    ``M = e^{-jωTs d} K_d/(1 - K_d G_d)`` with ``G_d`` the truck with hold and delay at the samples
    (:func:`synth.lti.discretize.sampled_plant`; the measurement before the switch sees the previous
    force): the exact closed sampled loop, periodic in ω.  A road component at any ω (above the
    Nyquist frequency too) enters the samples as ``y_w(jω) e^{jω k Ts}``, so ``M(e^{jωTs}) y_w(jω)``
    is its exact folding into the samples.
    """

    Ts = ctrl.Ts
    z = np.exp(1j * omega * Ts)
    Kd = frequency_response(ctrl.K, z)[:, 0, :]
    G = _truck(params, True)
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    Gd = frequency_response(sampled_plant(G, Ts, ctrl.delay_samples), z)[:, iy, 3]
    delay = np.exp(-1j * omega * Ts * ctrl.delay_samples)
    return delay[:, None] * Kd / (1.0 - np.einsum("nk,nk->n", Kd, Gd))[:, None]


def _controller_fr(ctrl: _Controller, omega: np.ndarray, params: Any = None,
                   Gyu: np.ndarray | None = None) -> np.ndarray:
    """Effective continuous-time controller response (N, 4) of the force's fundamental harmonic.

    A discrete controller acts through the hold: the fundamental of the held force is
    ``u(jω) = h(jω) β``, ``h = (1 - e^{-jωTs})/(jωTs)``, with ``β = M (y_w + n)`` the applied sample
    sequence (:func:`_sampled_map`, the exact sampled loop).  Returned is the continuous ``K_e`` that
    gives the same ``u = A (y_w + n)``, ``A = h M``, through the continuous loop formulas:
    ``K_e = A/(1 + A G_yu)`` (`Gyu`: continuous truck, (N, 4)).  The harmonics of the held force at
    ``ω + m ω_s`` are added by the alias factors (:func:`_alias_factors`).  Without `params` and `Gyu`
    the open fundamental-harmonic map ``h e^{-jωTs d} K_d`` is returned.
    """
    if ctrl.Ts is None:
        return frequency_response(ctrl.K, 1j * omega)[:, 0, :]

    Ts = ctrl.Ts
    if params is None or Gyu is None:
        Kd = frequency_response(ctrl.K, np.exp(1j * omega * Ts))[:, 0, :]
        return Kd * hold_response(omega, Ts, ctrl.delay_samples)[:, None]

    A = zoh_factor(omega, Ts)[:, None] * _sampled_map(ctrl, omega, params)
    return A / (1.0 + np.einsum("nk,nk->n", A, Gyu))[:, None]


#: Signal pairs whose harmonics of the held force are priced (the diagonal of every stochastic
#: signal and the force x deflection-rate cross term of the power).
_CROSS_PAIRS: tuple[tuple[str, str], ...] = (("force_actuator", "rate_susp_rear"),)


@functools.lru_cache(maxsize=16)
def _alias_gramians(params: Any, Ts: float) -> Any:
    """Intersample Gramians (:func:`synth.lti.aliasing.hold_gramians`) of the active truck from the
    held force to every stochastic signal, the weighting filters in series (their harmonics are
    weighted at ω + m ω_s), and the force itself (``C = 0, D = 1``)."""

    G = _truck(params, True)
    names = list(G.output_labels)
    A, B, C, D = ssdata(G)
    bu, du = B[:, 3], D[:, 3]
    Wv, Wh = _weights()
    blocks_A, blocks_B = [A], [bu]
    n = A.shape[0]
    offset = n
    Crows: list[tuple[np.ndarray, list[tuple[int, np.ndarray]], float]] = []
    sig = [name for name, _, _ in _STOCHASTIC_SIGNALS]
    for name, out, wgt in _STOCHASTIC_SIGNALS:
        i = names.index(out)
        if wgt is None:
            Crows.append((C[i], [], float(du[i])))
            continue
        W = Wv if wgt == "v" else Wh
        Aw, Bw, Cw, Dw = ssdata(W)
        # x_w' = Aw x_w + Bw (C_i x + d_i u); z = Cw x_w + Dw (C_i x + d_i u)
        blocks_A.append((Aw, Bw[:, 0], C[i], float(du[i]), offset))
        Crows.append((float(Dw[0, 0]) * C[i], [(offset, Cw[0])], float(Dw[0, 0] * du[i])))
        offset += Aw.shape[0]
    N = offset
    Abig = np.zeros((N, N))
    Bbig = np.zeros(N)
    Abig[:n, :n], Bbig[:n] = A, bu
    for Aw, bw, ci, di, off in blocks_A[1:]:
        k = Aw.shape[0]
        Abig[off : off + k, off : off + k] = Aw
        Abig[off : off + k, :n] = np.outer(bw, ci)
        Bbig[off : off + k] = bw * di
    Cbig = np.zeros((len(Crows) + 1, N))
    Dbig = np.zeros(len(Crows) + 1)
    for r, (cx, extra, d) in enumerate(Crows):
        Cbig[r, :n] = cx
        for off, cw in extra:
            Cbig[r, off : off + cw.size] = cw
        Dbig[r] = d
    Dbig[-1] = 1.0  # the held force itself
    sig.append("force_actuator")
    pairs = [(k, k) for k in range(len(sig))] + [(sig.index(a), sig.index(b)) for a, b in _CROSS_PAIRS]
    sys = control.ss(Abig, Bbig[:, None], Cbig, Dbig[:, None])
    return hold_gramians(sys, Ts, pairs), tuple(sig)


def _alias_factors(params: Any, Ts: float, omega: np.ndarray) -> dict[tuple[str, str], np.ndarray]:
    """``γ_ab(ω)`` (:func:`synth.lti.aliasing.alias_factor`) per signal pair: the power of the held
    force's harmonics ``ω + m ω_s`` (m ≠ 0) per unit applied sample amplitude squared (exact sum)."""

    g, sig = _alias_gramians(params, float(Ts))
    gam = alias_factor(g, omega)
    return {(sig[a], sig[b]): gam[:, k] for k, (a, b) in enumerate(g.pairs)}


def _closed_loop_poles(params: Any, ctrl: _Controller) -> np.ndarray:
    """Continuous-time closed-loop poles (for the discrete form: ln(z)/Ts of the sampled loop)."""
    G = _truck(params, ctrl.K is not None)
    if ctrl.K is None:
        return np.linalg.eigvals(np.asarray(G.A, dtype=float))
    if ctrl.Ts is None:
        cl = close_loop(G, ctrl.K, MEASUREMENTS)
        return np.linalg.eigvals(np.asarray(cl.A, dtype=float))
    T = loop_matrix(sampled_loop(G, ctrl.Ts, y=MEASUREMENTS, delay_samples=ctrl.delay_samples), ctrl.K)
    z = np.linalg.eigvals(T)
    z = z[np.abs(z) > 1e-12]
    return np.log(z.astype(complex)) / ctrl.Ts


def _check_stable(params: Any, ctrl: _Controller, load: float) -> np.ndarray:
    poles = _closed_loop_poles(params, ctrl)
    worst = float(np.max(poles.real)) if poles.size else -np.inf
    if worst >= 0.0:
        raise UnstableError(
            f"closed loop of the {ctrl.form} controller is unstable at load={load}: "
            f"largest pole real part {worst:.4g} 1/s (must be < 0)"
        )
    return poles


def _refinement(poles: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Extra frequencies around lightly damped poles the base grid would not resolve."""
    extra = []
    lo, hi = omega[0], omega[-1]
    for p in poles:
        wp, sig = abs(p.imag), -p.real
        if not lo < wp < hi or sig <= 0:
            continue
        i = int(np.searchsorted(omega, wp))
        step = omega[min(i, omega.size - 1)] - omega[max(i - 1, 0)]
        if sig < 4.0 * step:
            pts = wp + sig * np.tan(np.linspace(-1.45, 1.45, 61))
            extra.append(pts[(pts > lo) & (pts < hi)])
    if not extra:
        return np.zeros(0)
    pts = np.unique(np.concatenate(extra))
    # drop points that (nearly) coincide with the grid: the quadrature needs strictly increasing abscissae
    j = np.clip(np.searchsorted(omega, pts), 1, omega.size - 1)
    gap = np.minimum(np.abs(pts - omega[j - 1]), np.abs(omega[j] - pts))
    return pts[gap > 1e-6 * pts]
