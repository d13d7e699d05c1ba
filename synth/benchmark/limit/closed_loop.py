"""Closed-loop helpers on the limit data shared with the tuner (:mod:`synth.benchmark.tune`): the
force map of a controller, the closed-loop RMS figures, fast metrics, the input-sensitivity peak.
"""

from __future__ import annotations

import math

import control
import numpy as np

from synth.benchmark.evaluate import MEASUREMENTS
from synth.benchmark.limit.data import LimitData, SpecModel
from synth.benchmark.limit.frequency import _noise_weights, _road_tail
from synth.benchmark.limit.prepare import sensitivity_grid
from synth.benchmark.limit.pulses import pulse_peak_ratios
from synth.exceptions import ParameterError
from synth.lti.response import frequency_response, quadrature_weights


# =============================================================================================
# from limit to realizable design
# =============================================================================================
def force_map(data: SpecModel | LimitData, K: control.StateSpace) -> np.ndarray:
    """``A(jω)`` with ``u = A (y_w + n)``: the applied force per (road-driven measurement + noise).

    Continuous `K`: ``A = K/(1 - K G_yu)``; discrete `K` (a digital problem): the evaluation's
    model, ``A = h K_d/(1 - K_d G_d)`` with the exact sampled truck ``G_d`` and the hold ``h``.
    Shape ``(nω, 4)`` on the problem's grid.
    """

    fm = data.frequency
    omega = fm.omega
    if K.isdtime(strict=True):
        if fm.Gdy is None:
            raise ParameterError("a discrete controller needs a digital limit problem (sample_time)")
        Kd = frequency_response(K, np.exp(1j * omega * float(K.dt)))[:, 0, :]
        return fm.hold[:, None] * Kd / (1.0 - np.einsum("nk,nk->n", Kd, fm.Gdy))[:, None]
    Gyu = fm.Gu[:, fm.indices(MEASUREMENTS)]
    Kj = frequency_response(K, 1j * omega)[:, 0, :]
    return Kj / (1.0 - np.einsum("nk,nk->n", Kj, Gyu))[:, None]


def closed_loop_rms(model: SpecModel, A: np.ndarray) -> dict[str, np.ndarray]:
    """Comfort RMS and the RMS of every bounded signal of the problem (``model.bounds``) for force maps ``A``.

    ``A`` (:func:`force_map`) has shape ``(nb, nω, 4)``: a batch of controllers at once (the
    tuner's finite differences); the values have shape ``(nb,)``.  Road (one-sided PSD, its tail
    beyond the grid) plus measurement noise (two-sided, over the noise band), as the cones.
    """
    fm = model.frequency
    omega, psd, Wv = fm.omega, fm.psd, fm.Wv
    Gw, Gu = fm.Gw, fm.Gu
    wq = quadrature_weights(omega)
    band = omega <= model.problem.noise_band
    wn = _noise_weights(omega[band])
    inten = np.asarray(model.problem.noise)
    u_w = np.einsum("bnk,nk->bn", A, Gw[:, fm.indices(MEASUREMENTS)])  # force per road
    u_n = A  # force per noise

    alias = fm.gamma is not None
    if alias:  # applied samples c = A/h (A = h c): the harmonics of the held force add |c|² γ
        h = fm.hold
        hs = np.where(np.abs(h) > 1e-300, h, 1.0)
        c_w2 = np.abs(u_w / hs) ** 2
        c_n2 = np.abs(u_n / hs[None, :, None]) ** 2

    def rms(zr: np.ndarray, zn: np.ndarray, name: str, road: bool = True) -> np.ndarray:
        var = np.sum(wq * psd * np.abs(zr) ** 2, axis=1) + _road_tail(omega, psd, zr) if road else 0.0
        var = var + np.sum(wn[None, :, None] * np.abs(zn[:, band]) ** 2 * inten, axis=(1, 2)) / math.pi
        if alias:
            g = fm.gamma_of(name)
            if road:
                var = var + np.sum(wq * psd * g * c_w2, axis=1)
            var = var + np.sum((wn * g[band])[None, :, None] * c_n2[:, band] * inten, axis=(1, 2)) / math.pi
        return np.sqrt(var)

    i = fm.index("acc_cabin")
    out = {"rms_acc_cabin_w": rms((Gw[:, i] + Gu[:, i] * u_w) * Wv, Gu[None, :, i, None] * u_n * Wv[None, :, None],
                                  "acc_cabin_w")}
    for b in model.bounds:
        if b.kind == "noise_force":
            out[b.name] = rms(u_w, u_n, "force_actuator", road=False)
        elif b.signal == "force_actuator":
            out[b.name] = rms(u_w, u_n, b.signal)
        else:
            j = fm.index(b.signal)
            out[b.name] = rms(Gw[:, j] + Gu[:, j] * u_w, Gu[None, :, j, None] * u_n, b.signal)
    return out


def _fast_metrics(data: LimitData, K: control.StateSpace) -> dict[str, float]:
    """Comfort RMS, k·σ-bounded deflection σ's and noise force of a general controller on the grid."""
    out = {name: float(v[0]) for name, v in closed_loop_rms(data.model, force_map(data, K)[None]).items()}
    if data.sensitivity is not None:
        out["max_sensitivity"] = input_sensitivity_peak(data, K)
    return out


def _realization_metrics(data: LimitData, K: control.StateSpace) -> dict[str, float]:
    """:func:`_fast_metrics` plus the worst pulse peak ratio (for the reduction of a limit controller)."""
    out = _fast_metrics(data, K)
    if data.pulses:
        out["pulse_peak_ratio"] = max(pulse_peak_ratios(data, K).values())
    return out


def input_sensitivity_norm(K: control.StateSpace, G: control.StateSpace) -> float:
    """``‖1 / (1 − K G_yu)‖∞``: the input-sensitivity peak of `K` on the plant `G` (the truck, or for a discrete
    `K` its sampled model with the delay), by the certified H∞ norm (:func:`synth.lti.analysis.hinfnorm`:
    ``g ≤ ‖S‖∞ < g (1 + 2e-10)``); ``inf`` for an unstable loop."""
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    iu = list(G.input_labels).index("u")
    return sensitivity_norm(K, control.ss(G.A, G.B[:, [iu]], G.C[iy], G.D[iy][:, [iu]], G.dt))


def sensitivity_norm(K: control.StateSpace, Gyu: control.StateSpace) -> float:
    """``‖1 / (1 − K G_yu)‖∞`` for the map `Gyu` from the force to the measurements (in `K`'s input order), by
    the certified H∞ norm; ``inf`` for an unstable loop."""
    from synth.lti.analysis import hinfnorm

    Kc = control.ss(K.A, K.B, K.C, K.D, Gyu.dt)
    S = control.feedback(control.ss([], [], [], [[1.0]], Gyu.dt), Kc * Gyu, sign=1)
    return float(hinfnorm(S, tol=1e-10))


def input_sensitivity_peak(data: SpecModel | LimitData, K: control.StateSpace, *, exact: bool = False) -> float:
    """Peak of ``|1/(1 - K G_yu)|`` on the sensitivity grid (a discrete `K` with the sampled truck); with
    `exact`, the larger of it and :func:`input_sensitivity_norm` (the grid is a lower bound: a lightly damped
    loop peaks between its points)."""

    if exact:
        G = data.Gd if K.isdtime(strict=True) else data.G
        if G is None:
            raise ParameterError("a discrete controller needs a digital limit problem (sample_time)")
        return max(input_sensitivity_peak(data, K), input_sensitivity_norm(K, G))
    omega = sensitivity_grid(data.problem)
    if K.isdtime(strict=True):
        if data.Gd is None:
            raise ParameterError("a discrete controller needs a digital limit problem (sample_time)")
        P, pts = data.Gd, np.exp(1j * omega * float(K.dt))
    else:
        P, pts = data.G, 1j * omega
    names = list(P.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    Gyu = frequency_response(P, pts)[:, iy, 3]
    Kj = frequency_response(K, pts)[:, 0, :]
    return float(np.max(np.abs(1.0 / (1.0 - np.einsum("nk,nk->n", Kj, Gyu)))))
