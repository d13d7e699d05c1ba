"""Frequency maps and cones of the limit problem: the road vector with exact axle delays, the road
PSD, quadrature weights, the frequency grids, the closed-loop maps affine in the Youla parameter,
the alias factors of a digital loop and the cone of each RMS.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import control
import numpy as np
import scipy.linalg

from synth.benchmark.comfort import vertical_weight
from synth.benchmark.evaluate import evaluate, MEASUREMENTS
from synth.benchmark.evaluate.stochastic import _HIGH_BAND_FACTOR
from synth.benchmark.limit.data import FrequencyMaps
from synth.exceptions import ParameterError
from synth.benchmark.limit.problem import LimitProblem, _OMEGA_NOISE_LOW
from synth.benchmark.road import axle_delays, pade_delay, temporal_psd
from synth.lti.aliasing import alias_factor, hold_gramians
from synth.lti.discretize import hold_response
from synth.lti.plant import ssdata
from synth.lti.response import frequency_grid, frequency_response, quadrature_weights


def _road_vector(problem: LimitProblem, params: Any, omega: np.ndarray) -> np.ndarray:
    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    s = 1j * omega
    if problem.pade_order is None:
        dr, dt = np.exp(-s * tau_r), np.exp(-s * tau_t)
    else:

        dr = frequency_response(pade_delay(tau_r, problem.pade_order), s)[:, 0, 0]
        dt = frequency_response(pade_delay(tau_t, problem.pade_order), s)[:, 0, 0]
    return np.stack([np.ones_like(s), dr, dt], axis=1)


def _road_psd(problem: LimitProblem, omega: np.ndarray) -> np.ndarray:
    """One-sided PSD of the front road height (variance = ∫₀^∞ Φ dω)."""
    if problem.road_filter is None:

        return np.asarray(temporal_psd(omega, problem.road, problem.v), dtype=float)

    F = frequency_response(problem.road_filter, 1j * omega)[:, 0, 0]
    return np.abs(F) ** 2 / math.pi


def _noise_weights(omega: np.ndarray) -> np.ndarray:
    """Quadrature weights (:func:`synth.lti.response.quadrature_weights`) plus the rectangle ``[0, ω_0]``
    (white noise, flat response at the bottom)."""
    w = quadrature_weights(omega)
    w[0] += omega[0]
    return w


#: how :func:`_compress` factors a cone: ``"qr"`` (Householder QR of the stacked rows, the limit's
#: default) or ``"gram"`` (the eigendecomposition of ``MᵀM``: 20-50 × faster on the tall blocks of a
#: digital problem, and rank-revealing, which a parameter basis with dependent directions needs)
COMPRESS = ("qr", "gram")

#: ``"gram"``: eigenvalues of ``MᵀM`` below this × the largest are dropped (directions in which
#: ``‖M x‖ ≤ 1e-7 σ_max ‖x‖``, i.e. below the Gram matrix's own rounding, ``eps σ_max²``, by a factor 1e2)
_GRAM_RANK_TOL = 1e-14


def _compress(M: np.ndarray, m: np.ndarray, ncols: int, method: str = "qr") -> tuple[np.ndarray, np.ndarray, float]:
    """``||M x + m||² = ||R x + r||² + rest²`` with R of `ncols` columns.

    ``"qr"``: R square upper triangular (Householder QR of ``[M m]``, Q never formed), exact to
    rounding.  ``"gram"``: ``MᵀM = V Λ Vᵀ``, ``R = Λ_k^{1/2} V_kᵀ`` on the eigenvalues above
    :data:`_GRAM_RANK_TOL` × the largest (fewer rows when ``M`` is rank-deficient), ``r = Λ_k^{-1/2}
    V_kᵀ Mᵀ m``, ``rest² = ‖m‖² - ‖r‖²``; the value at ``x = 0`` is exact, and for any `x` the error is
    at most ``1e-7 σ_max(M) ‖x‖`` from the dropped directions plus the Gram matrix's rounding
    (``eps σ_max² ‖x‖²`` in the square).
    """
    if method == "gram":
        G = M.T @ M
        lam, Vg = np.linalg.eigh(0.5 * (G + G.T))
        lmax = float(lam[-1]) if lam.size else 0.0
        keep = lam > _GRAM_RANK_TOL * lmax if lmax > 0 else np.zeros(lam.size, dtype=bool)
        s = np.sqrt(lam[keep])
        R = (Vg[:, keep] * s[None, :]).T
        r = (Vg[:, keep].T @ (M.T @ m)) / s if keep.any() else np.zeros(0)
        return R, r, math.sqrt(max(float(m @ m - r @ r), 0.0))
    if method != "qr":
        raise ParameterError(f"compress must be one of {list(COMPRESS)}, got {method!r}")
    Ra = scipy.linalg.qr(np.column_stack([M, m]), mode="r", check_finite=False)[0]
    k = min(ncols, Ra.shape[0])
    R, r = Ra[:k, :ncols], Ra[:k, ncols]
    rest = float(abs(Ra[ncols, ncols])) if Ra.shape[0] > ncols else 0.0
    return R, r, rest


def _passive_reference(problem: LimitProblem) -> Any:
    roads = () if problem.road_filter is not None else (problem.road,)
    return evaluate(
        None, loads=(float(problem.load),), v=problem.v, roads=roads, pulses=problem.pulses,
        params_factors=dict(problem.factors) or None,
    )


def _grid(problem: LimitProblem, params: Any, points_per_decade: int, points_per_period: int,
          aliasing: bool = True) -> np.ndarray:
    tau_t = float(axle_delays(params, problem.v)[1])
    hi = max(problem.noise_band, 2.0 * math.pi * 250.0)
    if problem.omega_min is not None:
        return frequency_grid(problem.omega_min, hi, delay=tau_t, points_per_decade=points_per_decade,
                              points_per_period=points_per_period)
    # the road starts at 0.1 v (eq. 2 (docs/benchmark.md)); the measurement noise is white down to 0, and a
    # controller with low-frequency gain on an accelerometer turns it into deflection drift (seen: a
    # verified rear-suspension σ 22 % above the design's when the grid started at 0.1 v).  Below the
    # road band a coarser log grid down to 1e-3 rad/s, as the evaluation integrates the noise, and a
    # point just below 0.1 v so that no trapezoid straddles the PSD's jump.
    lo = 0.1 * problem.v
    road = frequency_grid(lo, hi, delay=tau_t, points_per_decade=points_per_decade,
                          points_per_period=points_per_period)
    low = frequency_grid(_OMEGA_NOISE_LOW, lo, points_per_decade=max(10, points_per_decade // 4))[:-1]
    grid = np.concatenate([low, [lo * (1.0 - 1e-9)], road])
    if problem.sample_time is not None and aliasing:
        grid = np.concatenate([grid, _high_band_grid(problem, hi, tau_t, points_per_period)[1:]])
    return grid


def _high_band_grid(problem: LimitProblem, lo: float, tau_t: float, points_per_period: int) -> np.ndarray:
    """Road band of a digital problem above the grid: whole sampling periods from `lo` up to at least
    ``synth.benchmark.evaluate._HIGH_BAND_FACTOR · lo`` (its samples fold the road at every frequency), linear,
    the step of the delay ripple or ``ω_s/64``."""

    ws = 2.0 * math.pi / float(problem.sample_time)
    P = max(1, int(math.ceil((_HIGH_BAND_FACTOR - 1.0) * lo / ws)))
    step = min(2.0 * math.pi / (tau_t * points_per_period), ws / 64.0)
    return np.linspace(lo, lo + P * ws, int(math.ceil(P * ws / step)) + 1)


class ResponseCache:
    """The controller-independent frequency data of one problem, kept across rebuilds of its model.

    A stage that rebuilds the model around a sequence of controllers (:mod:`synth.benchmark.refine`)
    sees the same base grid every time, plus a few points refined at each controller's own loop poles.
    The plant's responses there (truck, sampled truck, hold, comfort weight, alias factors) do not
    depend on the controller: this cache stores them per grid point (bitwise-equal frequencies) and
    computes only the points it has not seen.  It belongs to one problem (:meth:`check` refuses
    another) and is owned by the caller; nothing is global.
    """

    def __init__(self) -> None:
        self._key: Any = None
        self._store: dict[str, tuple[np.ndarray, np.ndarray]] = {}

    def check(self, key: Any) -> None:
        """Bind the cache to `key` (the problem and settings) on first use; refuse any other key."""
        if self._key is None:
            self._key = key
        elif self._key != key:
            raise ParameterError("a ResponseCache holds one problem's responses: pass a new cache for another "
                                 "problem or other grid settings")

    def get(self, name: str, omega: np.ndarray, fn: Any) -> np.ndarray:
        """``fn(omega)`` (first axis along `omega`), from the stored points where seen, else computed."""
        if name not in self._store:
            vals = np.asarray(fn(omega))
            order = np.argsort(omega, kind="stable")
            self._store[name] = (omega[order], vals[order])
            return vals
        w0, v0 = self._store[name]
        pos = np.clip(np.searchsorted(w0, omega), 0, w0.size - 1)
        have = w0[pos] == omega
        if not have.all():
            wn = np.unique(omega[~have])
            vn = np.asarray(fn(wn))
            w1 = np.concatenate([w0, wn])
            order = np.argsort(w1, kind="stable")
            w0, v0 = w1[order], np.concatenate([v0, vn])[order]
            self._store[name] = (w0, v0)
            pos = np.searchsorted(w0, omega)
        return v0[pos]


def _frequency_maps(G: control.StateSpace, K0: control.StateSpace, r: np.ndarray,
                    omega: np.ndarray, *, Gd: control.StateSpace | None = None,
                    delay_samples: int = 1, aliasing: bool = True,
                    cache: ResponseCache | None = None) -> FrequencyMaps:
    """Nominal closed-loop maps on the grid by direct solves (scalar loop).

    For a digital design (`K0` discrete, `Gd` the sampled truck) the model is the evaluation's
    (:func:`synth.benchmark.evaluate.evaluate`): the command ``c = S_d (K0 (y_s + n) + v)`` closes the exact
    sampled loop, ``S_d = 1/(1 - K0 G_d)``, the measurements seen by Q are
    ``e = y_w + n + G_d c`` (exact at the samples for a road component at any ω) and the force is
    ``h c`` with ``h`` the hold and delay (:func:`synth.lti.sampled.hold_response`).  Then
    ``H_yv = G_d S_d`` is the rational map the realized ``K(Q)`` holds, and the maps are exactly
    affine in Q for that model.  The measurements at the samples are exact for a road component at
    any ω (``y_w(jω) e^{jωkTs}``, folded by the periodic maps); the held force's harmonics at
    ``ω + m ω_s`` (all m ≠ 0) add ``|c|² γ_a`` per signal, ``γ_a`` the exact alias factor
    (:mod:`synth.lti.aliasing`), stored as ``gamma`` with the command maps ``c_w, c_n, Sd`` (one more
    cone row per signal and frequency, affine in Q).  ``aliasing=False`` keeps the fundamental only
    (the former model, for comparison).  `cache`: the controller-independent responses from a
    :class:`ResponseCache` of the same problem (computed and stored where not seen).
    """

    def plant(name: str, fn: Any) -> np.ndarray:
        return fn(omega) if cache is None else cache.get(name, omega, fn)

    s = 1j * omega
    Gj = plant("G", lambda w: frequency_response(G, 1j * w))  # (n, p, 4)
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    Gw = np.einsum("npk,nk->np", Gj[:, :, :3], r)  # road response of every output
    Gu = Gj[:, :, 3]
    Wv = plant("Wv", lambda w: frequency_response(control.ss(vertical_weight()), 1j * w)[:, 0, 0])
    if Gd is None:
        K0j = frequency_response(K0, s)[:, 0, :]  # (n, 4)
        S = 1.0 / (1.0 - np.einsum("nk,nk->n", K0j, Gu[:, iy]))
        u_w = S * np.einsum("nk,nk->n", K0j, Gw[:, iy])
        u_n = S[:, None] * K0j  # (n, 4)
        u_v = S
        Z_w = Gw + Gu * u_w[:, None]  # (n, p)
        Z_n = Gu[:, :, None] * u_n[:, None, :]  # (n, p, 4)
        Z_v = Gu * u_v[:, None]  # (n, p)
        E_w = Z_w[:, iy]  # (n, 4)
        E_n = Z_n[:, iy, :] + np.eye(4)[None]  # (n, 4 (e_i), 4 (n_j))
    else:

        Ts = float(Gd.dt)
        z = np.exp(s * Ts)
        d = int(delay_samples)
        K0j = frequency_response(K0, z)[:, 0, :]
        Gdy = plant("Gd", lambda w: frequency_response(Gd, np.exp(1j * w * Ts))[:, iy, 3])  # exact sampled truck
        h = plant("hold", lambda w: hold_response(w, Ts, d))
        Sd = 1.0 / (1.0 - np.einsum("nk,nk->n", K0j, Gdy))
        c_w = Sd * np.einsum("nk,nk->n", K0j, Gw[:, iy])  # command per road / noise / v
        c_n = Sd[:, None] * K0j
        u_w, u_n, u_v = h * c_w, h[:, None] * c_n, h * Sd  # applied force
        Z_w = Gw + Gu * u_w[:, None]
        Z_n = Gu[:, :, None] * u_n[:, None, :]
        Z_v = Gu * u_v[:, None]
        E_w = Gw[:, iy] + Gdy * c_w[:, None]
        E_n = np.eye(4)[None] + Gdy[:, :, None] * c_n[:, None, :]
        if aliasing:
            gnames = _alias_names(G)
            gam = plant("alias", lambda w: _alias_factors(G, Ts, w)[0])
    fm = FrequencyMaps(omega=omega, names=tuple(names), Z_w=Z_w, Z_n=Z_n, Z_v=Z_v, E_w=E_w, E_n=E_n,
                       u_w=u_w, u_n=u_n, u_v=u_v, Wv=Wv, Gw=Gw, Gu=Gu)
    if Gd is not None:  # the sampled truck's measurements per command, and the hold
        fm = dataclasses.replace(fm, Gdy=Gdy, hold=h, c_w=c_w, c_n=c_n, Sd=Sd)
        if aliasing:  # harmonics of the held force: alias factors per signal (synth.lti.aliasing)
            fm = dataclasses.replace(fm, gamma=gam, gamma_names=tuple(gnames))
    return fm


def _alias_factors(G: control.StateSpace, Ts: float, omega: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """``γ_a(ω)`` (:func:`synth.lti.aliasing.alias_factor`) of every truck output, the weighted cabin
    acceleration (the vertical weight in series: its harmonics are weighted at ω + m ω_s) and the held
    force itself; shape ``(nω, p + 2)``, names in that order."""

    names = list(G.output_labels)
    A, B, C, D = ssdata(G)
    bu, du = B[:, 3], D[:, 3]
    W = control.ss(vertical_weight())
    Aw, Bw, Cw, Dw = ssdata(W)
    n, k, i = A.shape[0], Aw.shape[0], names.index("acc_cabin")
    Abig = np.block([[A, np.zeros((n, k))], [np.outer(Bw[:, 0], C[i]), Aw]])
    Bbig = np.concatenate([bu, Bw[:, 0] * du[i]])
    Cbig = np.vstack([np.hstack([C, np.zeros((C.shape[0], k))]),
                      np.concatenate([Dw[0, 0] * C[i], Cw[0]])[None], np.zeros((1, n + k))])
    Dbig = np.concatenate([du, [Dw[0, 0] * du[i], 1.0]])
    g = hold_gramians(control.ss(Abig, Bbig[:, None], Cbig, Dbig[:, None]), Ts)
    return np.real(alias_factor(g, omega)), _alias_names(G)


def _alias_names(G: control.StateSpace) -> list[str]:
    """Names of the columns of :func:`_alias_factors`."""
    return [*G.output_labels, "acc_cabin_w", "force_actuator"]


def _signal_maps(fm: FrequencyMaps, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(road, noise (n,4), v-map) of one signal; ``"acc_cabin_w"`` is the weighted cabin acceleration."""
    if name == "force_actuator":
        return fm.u_w, fm.u_n, fm.u_v
    weighted = name.endswith("_w")
    base = name[:-2] if weighted else name
    i = fm.index(base)
    f = fm.Wv if weighted else 1.0
    return fm.Z_w[:, i] * f, fm.Z_n[:, i, :] * (f[:, None] if weighted else 1.0), fm.Z_v[:, i] * f


def _cone(fm: FrequencyMaps, phi: np.ndarray, scale: np.ndarray, psd: np.ndarray,
          wq: np.ndarray, problem: LimitProblem, name: str, *, road: bool = True,
          noise: bool = True, compress: str = "qr") -> tuple[np.ndarray, np.ndarray, float]:
    """Compressed variance of one signal: road part (one-sided PSD) + noise (two-sided, /π);
    `compress` as :func:`_compress`."""
    zr, zn, zv = _signal_maps(fm, name)
    N = phi.shape[1]
    blocks_M, blocks_m = [], []

    def block(gain: np.ndarray, E: np.ndarray, ph: np.ndarray, cw: np.ndarray, m0: np.ndarray) -> None:
        """Rows ``cw (gain φ_k E_i scale_i θ̃ + m0)`` (column (i, k)), real and imaginary parts."""
        Mc = (gain[:, None, None] * E[:, :, None] * ph[:, None, :] * scale[None, :, None]).reshape(-1, 4 * N)
        Mc = Mc * cw[:, None]
        mc = m0 * cw
        blocks_M.extend([Mc.real, Mc.imag])
        blocks_m.extend([mc.real, mc.imag])

    inten = np.asarray(problem.noise)
    band = fm.omega <= problem.noise_band
    wn = _noise_weights(fm.omega[band])
    # the fundamental (gain zv, offsets zr / zn) and, for a digital loop, the held force's harmonics:
    # |c|² γ per frequency, c = c_0 + S_d Q E (exact sum), gain S_d, offsets c_w / c_n, weight √γ
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]] = [(zv, zr, zn, None)]
    if fm.gamma is not None:
        parts.append((fm.Sd, fm.c_w, fm.c_n, np.sqrt(np.maximum(fm.gamma_of(name), 0.0))))
    for gain, m_road, m_noise, sg in parts:
        if road:
            cw = np.sqrt(wq * psd) if sg is None else np.sqrt(wq * psd) * sg
            block(gain, fm.E_w, phi, cw, m_road)
        if noise and np.any(inten > 0):
            for j in range(4):
                if inten[j] == 0:
                    continue
                cw = np.sqrt(wn * inten[j] / math.pi) if sg is None else np.sqrt(wn * inten[j] / math.pi) * sg[band]
                block(gain[band], fm.E_n[band, :, j], phi[band], cw, m_noise[band, j])
    if not blocks_M:
        return np.zeros((1, 4 * N)), np.zeros(1), 0.0
    R, r, rest = _compress(np.vstack(blocks_M), np.concatenate(blocks_m), 4 * N, compress)
    if road:  # the road beyond the grid (as the evaluation: PSD ~ ω^-k, response at its last value)
        rest = math.sqrt(rest**2 + float(_road_tail(fm.omega, psd, zr)))
    return R, r, rest


def _road_tail(omega: np.ndarray, psd: np.ndarray, zr: np.ndarray) -> Any:
    """Variance of the road response beyond the grid for a PSD falling as ``ω^-k`` (k > 1).

    The response is taken at its mean over the last 5 % of the grid, where the controller no
    longer acts (so the tail does not depend on Q): tire deflections follow the road there.
    `zr` may carry leading batch axes (frequency last); the result has their shape.
    """
    if psd[-1] <= 0 or psd[-2] <= 0:
        return 0.0
    k = -math.log(psd[-1] / psd[-2]) / math.log(omega[-1] / omega[-2])
    if k <= 1.0:
        return 0.0
    m = omega >= 0.95 * omega[-1]
    return np.mean(np.abs(zr[..., m]) ** 2, axis=-1) * float(psd[-1]) * float(omega[-1]) / (k - 1.0)
