"""Stochastic (spectral) evaluation on the Table 1 roads with the exact axle delays.

At each frequency the loop is closed by direct solves on the truck frequency response; variances are
integrals of the closed-loop spectra (docs/evaluation.md).  For a digital controller the harmonics of
the held force (alias factors) and the road band above the grid are added.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate.constants import (
    MEASUREMENTS,
    _OMEGA_MAX,
    _ROAD_DELAY_POINTS_PER_PERIOD,
    _STOCHASTIC_SIGNALS,
)
from synth.benchmark.evaluate.controller import _Controller
from synth.benchmark.evaluate.models import (
    _CROSS_PAIRS,
    _alias_factors,
    _alias_gramians,
    _controller_fr,
    _delays,
    _refinement,
    _road_psd,
    _sampled_map,
    _truck,
    _truck_fr,
    _weights,
)
from synth.benchmark.evaluate.stats import gaussian_power
from synth.exceptions import ParameterError
from synth.lti.aliasing import alias_sum, zoh_factor
from synth.lti.response import frequency_response, integrate


def _weighted_signals(names: Sequence[str], omega: np.ndarray) -> list[tuple[str, int, Any]]:
    """``(name, output column in names, weight)`` of every stochastic signal, the weight being the Table 4
    comfort filter's response on `omega` (``(n,)`` complex) or ``1.0`` for an unweighted signal."""
    Wv, Wh = _weights()
    resp = {"v": frequency_response(Wv, 1j * omega)[:, 0, 0], "h": frequency_response(Wh, 1j * omega)[:, 0, 0]}
    return [(name, list(names).index(out), 1.0 if wgt is None else resp[wgt]) for name, out, wgt in _STOCHASTIC_SIGNALS]


@dataclass(frozen=True)
class _Spectral:
    """Closed-loop responses on a grid (internal): road transfer and noise transfer per signal."""

    omega: np.ndarray
    omega_road: float  # lower end of the road band, 0.1 v
    road: dict[str, np.ndarray]  # name -> (N,)
    noise: dict[str, np.ndarray]  # name -> (N, 4)
    #: digital form: harmonics of the held force, ``|β|² γ_ab`` per pair (a, b): road (N,), noise (N, 4)
    alias_road: dict[tuple[str, str], np.ndarray] = dataclasses.field(default_factory=dict)
    alias_noise: dict[tuple[str, str], np.ndarray] = dataclasses.field(default_factory=dict)
    #: digital form: the road band above the grid (:func:`_high_band`)
    high: Any = None


def _spectral(params: Any, v: float, ctrl: _Controller, poles: np.ndarray, harmonics: bool = True) -> _Spectral:
    """Closed-loop responses on the grid; a digital form with ``harmonics`` (default) also gets the held
    force's harmonics and the road band above the grid (``harmonics=False``: the fundamental-only
    model, kept for comparison and the benchmark)."""
    active = ctrl.K is not None
    omega, G = _truck_fr(params, active, v)
    if active and ctrl.Ts is not None:  # the sampled loop's poles repeat at every ω + m ω_s
        extra = _refinement(_pole_images(poles, ctrl.Ts, 0.0, _OMEGA_MAX), omega)
    else:
        extra = _refinement(poles, omega)
    if extra.size:
        Ge = frequency_response(_truck(params, active), 1j * extra)
        omega, idx = np.unique(np.concatenate([omega, extra]), return_index=True)
        G = np.concatenate([G, Ge])[idx]
    tau_r, tau_t = _delays(params, v)
    r = np.stack([np.ones_like(omega), np.exp(-1j * omega * tau_r), np.exp(-1j * omega * tau_t)], axis=1)
    names = list(_truck(params, active).output_labels)
    Gwr = np.einsum("npk,nk->np", G[:, :, :3], r)
    Gu = G[:, :, 3]
    N = omega.size
    alias_road: dict[tuple[str, str], np.ndarray] = {}
    alias_noise: dict[tuple[str, str], np.ndarray] = {}
    if active:
        iy = [names.index(m) for m in MEASUREMENTS]
        if ctrl.Ts is not None and harmonics:  # the held force's harmonics, exact (synth.lti.aliasing)
            Ms = _sampled_map(ctrl, omega, params)  # applied samples per sampled measurement
            b_r = np.abs(np.einsum("nk,nk->n", Ms, Gwr[:, iy])) ** 2
            b_n = np.abs(Ms) ** 2
            for pair, gam in _alias_factors(params, ctrl.Ts, omega).items():
                alias_road[pair] = b_r * gam.real
                alias_noise[pair] = b_n * gam.real[:, None]
            pairs = [(name, name) for name, _, _ in _STOCHASTIC_SIGNALS] + [("force_actuator",) * 2, *_CROSS_PAIRS]
            high = _high_band(params, v, ctrl, iy, poles, pairs)
        Ke = _controller_fr(ctrl, omega, params, Gu[:, iy])
        S = 1.0 / (1.0 - np.einsum("nk,nk->n", Ke, Gu[:, iy]))
        u_r = S * np.einsum("nk,nk->n", Ke, Gwr[:, iy])
        Zr = Gwr + Gu * u_r[:, None]
        u_n = S[:, None] * Ke
        Zn = Gu[:, :, None] * u_n[:, None, :]
        force_r, force_n = u_r, u_n
    else:
        Zr = Gwr
        Zn = np.zeros((N, len(names), 4), dtype=complex)
        ir = names.index("rate_susp_rear")
        force_r, force_n = -params.b_sr * Zr[:, ir], np.zeros((N, 4), dtype=complex)
    road: dict[str, np.ndarray] = {}
    noise: dict[str, np.ndarray] = {}
    for name, i, f in _weighted_signals(names, omega):
        road[name] = Zr[:, i] * f
        noise[name] = Zn[:, i, :] * (f if isinstance(f, float) else f[:, None])
    road["force_actuator"], noise["force_actuator"] = force_r, force_n
    if active and ctrl.Ts is not None and harmonics:
        return _Spectral(omega, 0.1 * v, road, noise, alias_road, alias_noise, high)
    return _Spectral(omega, 0.1 * v, road, noise, alias_road, alias_noise)


#: A digital loop folds the road above the grid into its samples (the axle accelerometers see the road
#: at every frequency): the road band is continued above ``_OMEGA_MAX`` by whole sampling periods up to
#: at least this multiple of ``_OMEGA_MAX``; beyond it a tail (:func:`_high_band_covariance`).
_HIGH_BAND_FACTOR = 8.0


def _pole_images(poles: np.ndarray, Ts: float, lo: float, hi: float) -> np.ndarray:
    """The images ``p + j m ω_s`` of the sampled loop's poles ``p = ln(z)/Ts`` with imaginary part in
    ``[lo, hi]``: the loop's responses are periodic in ω, so a lightly damped pole peaks at each."""
    ws = 2.0 * math.pi / Ts
    m = np.arange(int(math.floor(lo / ws)) - 1, int(math.ceil(hi / ws)) + 2)
    img = np.concatenate([poles, np.conj(poles)])[:, None] + 1j * ws * m[None, :]
    img = img.ravel()
    return img[(img.imag >= lo) & (img.imag <= hi)]


@dataclass(frozen=True)
class _HighBand:
    """Road responses of a digital loop above the grid, folded on one sampling period (internal).

    ``ω = θ + m ω_s`` for ``θ`` on a fine grid of ``[Ω, Ω + ω_s]`` (``Ω = _OMEGA_MAX``) and
    ``m = 0..P-1``; ``resp[(a, b)]`` (P, Nθ) is ``Re(F0_a F0_b^*) + |β|² Re γ_ab`` at those ω (the exact
    integrand of the road part, coherent axles, all harmonics of the held force), per unit road PSD.
    """

    theta: np.ndarray  # (Nθ,)
    period: float  # ω_s, rad/s
    resp: dict[tuple[str, str], np.ndarray]

    @property
    def omega(self) -> np.ndarray:
        P = next(iter(self.resp.values())).shape[0]
        return self.theta[None, :] + self.period * np.arange(P)[:, None]


def _high_band(params: Any, v: float, ctrl: _Controller, iy: Sequence[int], poles: np.ndarray,
               pairs: Sequence[tuple[str, str]]) -> _HighBand:
    """The road band ``[Ω, Ω + P ω_s]`` of a digital loop, ``P = ceil((_HIGH_BAND_FACTOR - 1) Ω/ω_s)``.

    The loop quantities that vary sharply are periodic in ω: the closed sampled loop ``M(e^{jωTs})``
    (lightly damped poles of the loop peak at every image) and the alias sum ``Σ_m |G h|²`` of
    :mod:`synth.lti.aliasing`.  They are computed once on a fine grid ``θ`` of one period (the
    delay-ripple step of the main grid, plus the refinement around the loop poles' images there) and
    reused at every ``θ + m ω_s``, where only the truck's (smooth) response is evaluated.  So the
    integral ``∫ Φ I dω = ∫ Σ_m (Φ I)(θ + m ω_s) dθ`` is the same (trapezoid) quadrature as below
    ``Ω``, with the sharp features resolved.
    """

    Ts = ctrl.Ts
    ws = 2.0 * math.pi / Ts
    Om = _OMEGA_MAX
    P = max(1, int(math.ceil((_HIGH_BAND_FACTOR - 1.0) * Om / ws)))
    tau_r, tau_t = _delays(params, v)
    step = min(2.0 * math.pi / (tau_t * _ROAD_DELAY_POINTS_PER_PERIOD), ws / 64.0)
    theta = np.linspace(Om, Om + ws, int(math.ceil(ws / step)) + 1)
    extra = _refinement(_pole_images(poles, Ts, Om, Om + ws), theta)
    if extra.size:
        theta = np.unique(np.concatenate([theta, extra]))
    nu = (theta[None, :] + ws * np.arange(P)[:, None]).ravel()
    G = _truck(params, True)
    keep = sorted({list(G.output_labels).index(o) for o in (*(out for _, out, _ in _STOCHASTIC_SIGNALS),
                                                           *MEASUREMENTS)})
    names = [list(G.output_labels)[i] for i in keep]
    iy = [names.index(m) for m in MEASUREMENTS]
    Gj = frequency_response(control.ss(G.A, G.B, np.asarray(G.C)[keep], np.asarray(G.D)[keep]), 1j * nu)
    r = np.stack([np.ones_like(nu), np.exp(-1j * nu * tau_r), np.exp(-1j * nu * tau_t)], axis=1)
    Gwr = np.einsum("npk,nk->np", Gj[:, :, :3], r)
    Gu = Gj[:, :, 3]
    Ms = np.tile(_sampled_map(ctrl, theta, params), (P, 1))  # periodic
    beta = np.einsum("nk,nk->n", Ms, Gwr[:, iy])
    h = zoh_factor(nu, Ts)
    F0: dict[str, np.ndarray] = {}
    Gh: dict[str, np.ndarray] = {}
    for name, i, f in _weighted_signals(names, nu):
        Gh[name] = Gu[:, i] * h * f
        F0[name] = Gwr[:, i] * f + Gh[name] * beta
    Gh["force_actuator"], F0["force_actuator"] = h, h * beta
    g, sig = _alias_gramians(params, float(Ts))
    S = np.tile(alias_sum(g, theta), (P, 1))  # (P·Nθ, npairs), periodic
    col = {(sig[a], sig[b]): k for k, (a, b) in enumerate(g.pairs)}
    b2 = np.abs(beta) ** 2
    resp: dict[tuple[str, str], np.ndarray] = {}
    for a, b in pairs:
        k = col[(a, b)] if (a, b) in col else col[(b, a)]
        gam = np.real(S[:, k]) - np.real(Gh[a] * np.conj(Gh[b]))
        if a == b:
            gam = np.maximum(gam, 0.0)
        resp[(a, b)] = (np.real(F0[a] * np.conj(F0[b])) + b2 * gam).reshape(P, theta.size)
    return _HighBand(theta=theta, period=ws, resp=resp)


def _high_band_covariance(hb: _HighBand, a: str, b: str,
                          psd_fn: Callable[[np.ndarray], np.ndarray]) -> tuple[float, float, float]:
    """Road part of ``E[a b]`` on the high band of a digital loop, its tail beyond, and the tail's error.

    Beyond ``ω_hi = Ω + P ω_s`` the truck has its high-frequency asymptote (the axle accelerometers'
    road feedthrough ``k_t/m_u``): the integrand per unit PSD is periodic in ω except for the
    cross-axle terms ``e^{-jω(τ_i - τ_j)}``, which rotate from period to period and average out.  Its
    period means ``R_j`` over the upper half of the band are averaged and held beyond ``ω_hi``: tail
    ``= mean(R_j) ∫_{ω_hi}^∞ Φ``, ``∫ Φ = Φ(ω_hi) ω_hi/(k - 1)``; the error estimate is half the
    spread ``max R_j - min R_j`` times the same integral.  Returns ``(band, tail, tail_error)``.
    """
    resp = hb.resp[(a, b)] if (a, b) in hb.resp else hb.resp[(b, a)]
    om = hb.omega
    P = om.shape[0]
    psd = psd_fn(om.ravel()).reshape(om.shape)
    band = float(integrate(np.sum(resp * psd, axis=0), hb.theta))
    hi = float(om[-1, -1])
    p1, p2 = psd_fn(np.array([hi / 1.01, hi]))
    k_loc = -math.log(p2 / p1) / math.log(1.01)
    if k_loc <= 1.0:
        raise ParameterError(f"the road PSD must fall faster than 1/ω above {hi:.4g} rad/s, got ω^-{k_loc:.3g}")
    means = integrate(resp[P // 2 :].T, hb.theta) / hb.period  # per-period means R_j, upper half
    weight = p2 * hi / (k_loc - 1.0)
    return band, float(np.mean(means)) * weight, 0.5 * float(np.ptp(means)) * weight


def _alias_pair(store: dict[tuple[str, str], np.ndarray], a: str, b: str) -> np.ndarray | None:
    if (a, b) in store:
        return store[(a, b)]
    if (b, a) in store:  # real part only is used: symmetric
        return store[(b, a)]
    return None


def _covariance(sp: _Spectral, a: str, b: str, psd: np.ndarray, ctrl: _Controller,
                harmonics: bool = True, psd_fn: Callable[[np.ndarray], np.ndarray] | None = None) -> float:
    """``E[a b]`` from the one-sided road PSD and the two-sided white measurement noise.

    A digital form adds the harmonics of the held force (``sp.alias_*``, exact sum over ω + m ω_s)
    unless ``harmonics=False`` (the fundamental-only model, kept for comparison, with the old tail).
    A digital form continues the road band above the grid (:func:`_high_band`); `psd_fn` gives the
    one-sided road PSD there.
    """
    # road: only over its band ω ≥ 0.1 v (the PSD jumps there; no quadrature interval may straddle it)
    r0 = int(np.searchsorted(sp.omega, sp.omega_road, side="left"))
    om = sp.omega[r0:]
    ra, rb, psd = sp.road[a][r0:], sp.road[b][r0:], psd[r0:]
    resp = np.real(ra * np.conj(rb))
    ar = _alias_pair(sp.alias_road, a, b) if harmonics else None
    if ar is not None:
        resp = resp + ar[r0:]
    integrand = resp * psd
    total = float(integrate(integrand, om))
    # tail beyond the grid: the PSD falls as ω^-k; the response is taken at its mean over the
    # last 5 % of the grid (where it is flat or falling: a slight overestimate).  A digital loop
    # continues the road band instead (its samples fold the road at every frequency)
    k_loc = -math.log(psd[-1] / psd[-2]) / math.log(om[-1] / om[-2])
    if sp.high is not None and harmonics:
        if psd_fn is None:
            raise ParameterError("psd_fn is needed for a digital loop (the road above the grid)")
        band, tail, _ = _high_band_covariance(sp.high, a, b, psd_fn)
        total += band + tail
    elif k_loc > 1.0:
        m = om >= 0.95 * om[-1]
        total += float(np.mean(resp[m])) * psd[-1] * om[-1] / (k_loc - 1.0)
    if np.any(ctrl.noise > 0):
        omn = sp.omega
        band = min(ctrl.noise_band if ctrl.Ts is None else math.pi / ctrl.Ts, omn[-1])
        m = omn <= band
        na, nb = sp.noise[a][m], sp.noise[b][m]
        inten = _noise_intensities(ctrl)
        resp_n = np.real(na * np.conj(nb))
        an = _alias_pair(sp.alias_noise, a, b) if harmonics else None
        if an is not None:
            resp_n = resp_n + an[m]
        spec = resp_n @ inten
        # [0, ω_low]: the spectrum is flat there (rectangle)
        total += (float(integrate(spec, omn[m])) + spec[0] * omn[0]) / math.pi
    return total


def _noise_intensities(ctrl: _Controller) -> np.ndarray:
    """Intensities seen by the loop: as given (continuous), or per-sample variance · Ts (discrete)."""
    if ctrl.Ts is None:
        return ctrl.noise
    # white noise over |ω| <= noise_band has variance N·band/π at the samples; sampled white noise of
    # that variance has intensity variance·Ts over the Nyquist band |ω| <= π/Ts
    return ctrl.noise * ctrl.noise_band / math.pi * ctrl.Ts


def _stochastic_values(params: Any, v: float, road: str, ctrl: _Controller, sp: _Spectral,
                       harmonics: bool = True) -> dict[str, Any]:
    psd = _road_psd(sp.omega, road, v)

    def psd_fn(w: np.ndarray) -> np.ndarray:
        return _road_psd(w, road, v)

    out: dict[str, Any] = {}
    for name in sp.road:
        out[name] = math.sqrt(max(0.0, _covariance(sp, name, name, psd, ctrl, harmonics, psd_fn)))
    cov = _covariance(sp, "force_actuator", "rate_susp_rear", psd, ctrl, harmonics, psd_fn)
    sf, sv = out["force_actuator"], out["rate_susp_rear"]
    rho = cov / (sf * sv) if sf > 0 and sv > 0 else 0.0
    out["power"] = gaussian_power(sf, sv, float(np.clip(rho, -1.0, 1.0)))
    out["cov_force_rate"] = cov
    return out
