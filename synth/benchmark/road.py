"""Road disturbances: Table 1 PSDs, shaping filters, realizations, rounded pulses, delays.

Conventions (``docs/architecture.md``): one-sided temporal PSD ``Φ(ω)`` with
variance ``∫₀^∞ Φ dω``; white noise of unit two-sided intensity, so a shaping
filter satisfies ``|G(jω)|² = π Φ(ω)`` and the H2 norm of a map from that noise
is the RMS of its output.

Also here, because the evaluation engineer reuses them on closed loops:
:func:`simulate_pulse` (time response to a rounded pulse with exact axle
delays) and :func:`spectral_rms` (stochastic RMS with exact delays
``e^{-jωτ}`` by frequency-domain integration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping, Sequence

import control
import numpy as np
import scipy.optimize

from synth.exceptions import DimensionError, ParameterError, SignalError
from synth.benchmark.params import TruckParameters, _load_yaml

__all__ = [
    "OMEGA_SPATIAL_MIN",
    "RoadClass",
    "ROAD_CLASSES",
    "temporal_psd",
    "road_variance",
    "ShapingFilter",
    "shaping_filter",
    "road_realization",
    "Pulse",
    "PULSES",
    "rounded_pulse",
    "axle_delays",
    "pade_delay",
    "pade_error",
    "delayed_road",
    "PulseResponse",
    "simulate_pulse",
    "spectral_rms",
]

_ROADS = _load_yaml()["roads"]
OMEGA_SPATIAL_MIN: float = float(_ROADS["omega_spatial_min"]["value"])
"""Lowest spatial frequency of the road irregularities, rad/m (docs/benchmark.md §4)."""

_ROAD_INPUTS = ("w_front", "w_rear", "w_trailer")
_HP_MIN = 0.5  # high-pass corner and lowest pole of a shaping filter >= _HP_MIN * v * Omega_min


# --------------------------------------------------------------------------- PSD
@dataclass(frozen=True)
class RoadClass:
    """A road of Table 1: spatial PSD ``Φ(Ω) = phi0 Ω^(-k)`` for ``Ω ≥ omega_spatial_min``.

    Attributes
    ----------
    name : str
    phi0 : float
        ``Φ(1 rad/m)``, m³/rad.
    k : float
        Slope exponent (2.5 for both Table 1 roads).
    omega_spatial_min : float
        Lowest spatial frequency, rad/m (longer waves are the nominal road).
    provenance : str
    """

    name: str
    phi0: float
    k: float
    omega_spatial_min: float = OMEGA_SPATIAL_MIN
    provenance: str = ""

    def __post_init__(self) -> None:
        if not (self.phi0 > 0 and math.isfinite(self.phi0)):
            raise ParameterError(f"RoadClass phi0 must be finite and > 0, got {self.phi0}")
        if not (1.0 < self.k < 6.0):
            raise ParameterError(f"RoadClass k must be in (1, 6) for a finite variance, got {self.k}")
        if not self.omega_spatial_min > 0:
            raise ParameterError(
                f"RoadClass omega_spatial_min must be > 0, got {self.omega_spatial_min}")


ROAD_CLASSES: Mapping[str, RoadClass] = MappingProxyType({
    key: RoadClass(name=str(d["name"]), phi0=float(d["phi0"]), k=float(d["k"]),
                   omega_spatial_min=OMEGA_SPATIAL_MIN, provenance=str(d["provenance"]))
    for key, d in _ROADS["classes"].items()
})
"""Table 1 roads, keys ``"minor"`` and ``"motorway"``."""


def _road(road: RoadClass | str) -> RoadClass:
    if isinstance(road, RoadClass):
        return road
    try:
        return ROAD_CLASSES[road]
    except (KeyError, TypeError):
        raise ParameterError(
            f"road must be a RoadClass or one of {sorted(ROAD_CLASSES)}, got {road!r}") from None


def _speed(v: float) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ParameterError(f"speed v must be a number > 0 (m/s), got {v!r}") from None
    if not (x > 0 and math.isfinite(x)):
        raise ParameterError(f"speed v must be finite and > 0 (m/s), got {v}")
    return x


def temporal_psd(omega: np.ndarray | float, road: RoadClass | str, v: float) -> np.ndarray:
    """One-sided temporal road PSD of eq. 2, docs/benchmark.md §4, ``Φ0 v^(k-1) ω^(-k)`` (m² s/rad).

    Parameters
    ----------
    omega : array_like
        Angular frequencies, rad/s (non-negative).
    road : RoadClass or {"minor", "motorway"}
    v : float
        Forward speed, m/s.

    Returns
    -------
    ndarray
        ``Φ(ω)``; zero below ``v Ω_min``.
    """
    rd, vv = _road(road), _speed(v)
    w = np.asarray(omega, dtype=float)
    if np.any(w < 0) or not np.all(np.isfinite(w)):
        raise ParameterError("omega must be finite and >= 0 (rad/s)")
    out = np.zeros_like(w)
    mask = w >= vv * rd.omega_spatial_min
    out[mask] = rd.phi0 * vv ** (rd.k - 1) * w[mask] ** (-rd.k)
    return out


def road_variance(road: RoadClass | str, v: float, omega_min: float | None = None) -> float:
    """Exact road height variance ``∫ Φ dω`` over ``ω ≥ max(v Ω_min, omega_min)`` (m²)."""
    rd, vv = _road(road), _speed(v)
    lo = vv * rd.omega_spatial_min if omega_min is None else max(omega_min, vv * rd.omega_spatial_min)
    return rd.phi0 * vv ** (rd.k - 1) * lo ** (1 - rd.k) / (rd.k - 1)


# --------------------------------------------------------------------------- shaping filter
@dataclass(frozen=True)
class ShapingFilter:
    """Rational road filter, unit-intensity white noise ``n_road`` → road height ``w_front``.

    Attributes
    ----------
    sys : control.StateSpace
        The filter (input ``n_road``, output ``w_front`` in m).
    fit_error : float
        Maximum relative error ``|(|G|²/π) / Φ − 1|`` over `band` (dimensionless;
        0.05 = 5 %, ≈ 0.2 dB).
    band : tuple of float
        Frequency band of the fit, rad/s.
    variance_ratio : float
        Filter output variance over ``ω ≥ vΩ_min`` divided by the exact road
        variance ``∫_{vΩ_min}^∞ Φ dω`` (a constraint of the fit, ≈ 1).
    total_variance_ratio : float
        The filter's whole variance (H2 norm squared, including the part below
        ``vΩ_min`` that the high-pass lets through) over the exact variance;
        above 1. That part is the nominal road of docs/benchmark.md §4, which the
        truck follows quasi-statically, so it barely changes output RMS values.
    road : RoadClass
    v : float
    """

    sys: control.StateSpace
    fit_error: float
    band: tuple[float, float]
    variance_ratio: float
    total_variance_ratio: float
    road: RoadClass
    v: float

    def psd(self, omega: np.ndarray) -> np.ndarray:
        """One-sided PSD of the filter output, ``|G(jω)|² / π``."""
        resp = self.sys(1j * np.asarray(omega, dtype=float))
        return np.abs(np.asarray(resp).reshape(-1)) ** 2 / np.pi


def _filter_response(theta: np.ndarray, n_int: int, m: int, s: np.ndarray) -> np.ndarray:
    g, wc = np.exp(theta[0]), np.exp(theta[1])
    p0 = np.exp(theta[2])
    poles = np.exp(theta[3:3 + m])
    zeros = np.exp(theta[3 + m:3 + 2 * m])
    H = g * (s / (s + wc)) ** n_int / (s + p0) ** n_int
    for p, z in zip(poles, zeros):
        H = H * (s + z) / (s + p)
    return H


def shaping_filter(
    road: RoadClass | str,
    v: float,
    *,
    order: int = 5,
    band: tuple[float, float] | None = None,
) -> ShapingFilter:
    """Fit a rational shaping filter ``|G(jω)|² ≈ π Φ(ω)`` (eq. 2, docs/benchmark.md §4).

    Structure (``n = floor(k/2)``, 1 for k = 2.5): ``G(s) = g (s/(s+ω_c))^n
    (1/(s+p₀))^n Π_{i=1}^{m} (s+z_i)/(s+p_i)``. The ``m`` interlaced pole-zero
    pairs approximate the fractional slope ``ω^-(k/2 - n)`` over `band`
    (Oustaloup placement as the start); the high-pass ``(s/(s+ω_c))^n``
    replaces the hard cut-off at ``v Ω_min``. All of ``g, ω_c, p₀, p_i, z_i``
    are refined by nonlinear least squares on ``log(|G|²/(πΦ))`` over `band`
    together with the condition that the filter's variance over
    ``ω ≥ v Ω_min`` equal the exact road variance (docs/benchmark.md §7 integrates
    over ``ω ≥ 2.5 rad/s`` at 25 m/s).

    Parameters
    ----------
    road : RoadClass or {"minor", "motorway"}
    v : float
        Forward speed, m/s.
    order : int, default 5
        Filter order ``2n + m`` (poles); at least ``2n + 1``. Minor road at
        25 m/s over the default band: order 3 fits within 39 %, 4 within 8 %,
        5 within 2.1 % (``fit_error``; the worst point is at the low band
        edge, next to the cut-off). Higher orders may not improve: the
        optimizer is local.
    band : (float, float), optional
        Fit band in rad/s; default ``(v Ω_min, 2π·30 Hz)`` (the truck's
        dynamics and the comfort weights live there). The high-pass corner and
        the lowest pole are kept in ``[0.5 v Ω_min, v Ω_min]``.

    Returns
    -------
    ShapingFilter

    Raises
    ------
    ParameterError
        For a bad `order` or `band`.
    """
    rd, vv = _road(road), _speed(v)
    w_min = vv * rd.omega_spatial_min
    n_int = int(math.floor(rd.k / 2))
    alpha = rd.k / 2 - n_int
    if n_int < 1:
        raise ParameterError(f"shaping_filter needs road k >= 2, got {rd.k}")
    if not isinstance(order, (int, np.integer)) or order < 2 * n_int + (1 if alpha > 0 else 0):
        raise ParameterError(
            f"order must be an integer >= {2 * n_int + (1 if alpha > 0 else 0)} for k = {rd.k}, got {order!r}")
    m = int(order) - 2 * n_int
    if band is None:
        band = (w_min, 2 * np.pi * 30.0)
    lo, hi = (float(band[0]), float(band[1]))
    if not (w_min <= lo < hi and math.isfinite(hi)):
        raise ParameterError(
            f"band must satisfy v*Omega_min = {w_min:g} <= low < high rad/s, got {band!r}")

    w_fit = np.geomspace(lo, hi, 200)
    target = np.log(np.pi * temporal_psd(w_fit, rd, vv))
    w_var = np.geomspace(w_min, 1e3 * hi, 3000)  # in-band variance, omega >= v*Omega_min
    var_exact = road_variance(rd, vv)

    # Oustaloup-type start: pole/zero pairs spread evenly in log frequency over the band
    eta = (hi / lo) ** (1.0 / max(m, 1))
    poles0 = np.array([lo * eta ** (i + 0.5 - alpha / 2) for i in range(m)])
    zeros0 = np.array([lo * eta ** (i + 0.5 + alpha / 2) for i in range(m)])
    theta0 = np.concatenate([[0.0, math.log(0.5 * w_min), math.log(lo)],
                             np.log(poles0), np.log(zeros0)])

    def fit_res(th: np.ndarray) -> np.ndarray:
        H = _filter_response(th, n_int, m, 1j * w_fit)
        return np.log(np.abs(H) ** 2) - target

    def band_variance(th: np.ndarray) -> float:
        H = _filter_response(th, n_int, m, 1j * w_var)
        return float(np.trapezoid(np.abs(H) ** 2, w_var) / np.pi)

    theta0[0] = -0.5 * float(np.mean(fit_res(theta0)))

    def residuals(th: np.ndarray) -> np.ndarray:
        return np.concatenate([fit_res(th), [10.0 * math.log(band_variance(th) / var_exact)]])

    lower = np.full(theta0.size, -np.inf)
    upper = np.full(theta0.size, np.inf)
    lower[1], upper[1] = math.log(_HP_MIN * w_min), math.log(w_min)  # high-pass corner below v*Omega_min
    lower[2], upper[2] = math.log(_HP_MIN * w_min), math.log(hi)
    lower[3:], upper[3:] = math.log(_HP_MIN * w_min), math.log(1e3 * hi)
    theta0 = np.clip(theta0, lower + 1e-9, upper - 1e-9)
    sol = scipy.optimize.least_squares(residuals, theta0, bounds=(lower, upper), max_nfev=2000)
    th = sol.x
    g, wc, p0 = np.exp(th[0]), np.exp(th[1]), np.exp(th[2])
    poles, zeros = np.exp(th[3:3 + m]), np.exp(th[3 + m:3 + 2 * m])
    num = g * np.poly(np.concatenate([np.zeros(n_int), -zeros]))
    den = np.poly(np.concatenate([np.full(n_int, -wc), np.full(n_int, -p0), -poles]))
    sys = control.ss(control.tf(num, den), inputs=["n_road"], outputs=["w_front"],
                     name=f"road_{rd.name.replace(' ', '_')}")
    err = float(np.max(np.abs(np.exp(fit_res(th)) - 1.0)))
    var_ratio = band_variance(th) / var_exact
    total_ratio = float(control.norm(sys, p=2) ** 2 / var_exact)
    return ShapingFilter(sys=sys, fit_error=err, band=(lo, hi), variance_ratio=var_ratio,
                         total_variance_ratio=total_ratio, road=rd, v=vv)


# --------------------------------------------------------------------------- realization
def road_realization(
    road: RoadClass | str,
    v: float,
    t: np.ndarray,
    *,
    rng: np.random.Generator | int | None,
) -> np.ndarray:
    """A Gaussian road height realization with the PSD of eq. 2, docs/benchmark.md §4.

    Random-phase sum of cosines on the FFT grid of `t` (computed by an inverse
    real FFT): component ``ω_j = jΔω`` has amplitude ``sqrt(2 Φ(ω_j) Δω)``,
    ``Δω = 2π/(N dt)``, so the sample variance equals ``Σ Φ(ω_j) Δω`` (the
    exact variance up to the grid and the Nyquist limit ``π/dt``). Gaussian
    amplitudes: each component also gets a Rayleigh-distributed magnitude
    factor (complex Gaussian coefficients), so the process is Gaussian for
    any N.

    Parameters
    ----------
    road : RoadClass or str
    v : float
        Speed, m/s.
    t : ndarray
        Uniformly spaced times, s (at least 2).
    rng : numpy.random.Generator, int or None
        Source of randomness (seed or generator).

    Returns
    -------
    ndarray
        Road height under the front tire, m, same shape as `t`.
    """
    rd, vv = _road(road), _speed(v)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise DimensionError(f"t must be a 1-D array of at least 2 times, got shape {t.shape}")
    dt = np.diff(t)
    if not (np.all(dt > 0) and np.allclose(dt, dt[0], rtol=1e-6, atol=0)):
        raise ParameterError("t must be uniformly spaced and increasing")
    gen = np.random.default_rng(rng)
    N, h = t.size, float(dt[0])
    dw = 2 * np.pi / (N * h)
    omega = np.arange(N // 2 + 1) * dw
    amp = np.sqrt(2 * temporal_psd(omega, rd, vv) * dw)
    if N % 2 == 0:
        amp[-1] = 0.0  # the Nyquist bin has no quadrature partner
    coef = (gen.normal(size=omega.size) + 1j * gen.normal(size=omega.size)) / math.sqrt(2)
    X = (N / 2) * amp * coef * np.exp(1j * omega * t[0])
    return np.fft.irfft(X, n=N)


# --------------------------------------------------------------------------- pulses
@dataclass(frozen=True)
class Pulse:
    """A rounded pulse of Table 2.

    Attributes
    ----------
    name : str
    q_max : float
        Critical amplitude, m.
    ld_over_v : float
        ``l_d / v``, s (the profile in time depends on this only).
    provenance : str
    binding : str
        Deflection that reaches its limit first on the passive loaded truck at
        25 m/s (docs/benchmark.md §4).
    side : {"lower", "upper"}
        Which limit binds (compression = lower).
    """

    name: str
    q_max: float
    ld_over_v: float
    provenance: str = ""
    binding: str = ""
    side: str = ""

    def __post_init__(self) -> None:
        if not (self.ld_over_v > 0 and math.isfinite(self.ld_over_v)):
            raise ParameterError(f"Pulse ld_over_v must be finite and > 0, got {self.ld_over_v}")
        if not math.isfinite(self.q_max):
            raise ParameterError(f"Pulse q_max must be finite, got {self.q_max}")

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Road height of this pulse at times `t` (s)."""
        return rounded_pulse(t, self.q_max, self.ld_over_v)

    @property
    def duration(self) -> float:
        """Time after which the pulse is below 1e-6 of its peak (``4.2 l_d/v``), s."""
        return 4.2 * self.ld_over_v


_PULSES = _load_yaml()["pulses"]
PULSES: Mapping[str, Pulse] = MappingProxyType({
    key: Pulse(name=key, q_max=float(d["q_max"]), ld_over_v=float(d["ld_over_v"]),
               provenance=str(_PULSES["provenance"]), binding=str(d["binding"]), side=str(d["side"]))
    for key, d in _PULSES["items"].items()
})
"""Table 2 pulses, keys ``tiny, small, medium, large, huge``."""


def rounded_pulse(t: np.ndarray | float, q_max: float, ld_over_v: float) -> np.ndarray:
    """Rounded pulse of eq. 3, docs/benchmark.md §4 in time: ``q_max (π t/T)² exp(2 − 2π t/T)``, ``T = l_d/v``.

    Zero for ``t < 0``; peak ``q_max`` at ``t = T/π``.
    """
    if not (ld_over_v > 0 and math.isfinite(ld_over_v)):
        raise ParameterError(f"ld_over_v must be finite and > 0 (s), got {ld_over_v}")
    t = np.asarray(t, dtype=float)
    x = np.pi * np.clip(t, 0.0, None) / ld_over_v
    return np.where(t >= 0, q_max * x**2 * np.exp(2.0 - 2.0 * x), 0.0)


def pulse_inputs(t: np.ndarray, q_max: float, ld_over_v: float, delays: tuple[float, float]) -> np.ndarray:
    """The three road inputs (front, rear, trailer) of one rounded pulse on the time grid `t`.

    The front tire meets the pulse at ``t = 0``; the rear and trailer tires ``delays = (τ_r, τ_t)`` later
    (:func:`axle_delays`).  The one builder of the pulse input of every simulator in synth.

    Parameters
    ----------
    t : numpy.ndarray
        Times, s, shape ``(N,)``.
    q_max, ld_over_v : float
        Amplitude, m, and ``l_d/v``, s, of eq. 3 (Table 2).
    delays : (float, float)
        ``(τ_r, τ_t)``, s.

    Returns
    -------
    numpy.ndarray
        Road heights, m, shape ``(N, 3)``.
    """
    tau_r, tau_t = (float(x) for x in delays)
    t = np.asarray(t, dtype=float)
    return np.stack([rounded_pulse(t - tau, q_max, ld_over_v) for tau in (0.0, tau_r, tau_t)], axis=1)


# --------------------------------------------------------------------------- delays
def axle_delays(params: TruckParameters, v: float) -> tuple[float, float]:
    """Delays of the rear and trailer road inputs behind the front one, s.

    ``((a + b)/v, (a + c + e)/v)`` (docs/benchmark.md §3): 3.5 m and 10.4 m behind
    the front axle.
    """
    vv = _speed(v)
    return ((params.a + params.b) / vv, (params.a + params.c + params.e) / vv)


def pade_delay(tau: float, order: int, *, input: str = "w_in", output: str = "w_out") -> control.StateSpace:
    """Padé approximation of ``e^{-sτ}`` as a state space (via ``control.pade``).

    Parameters
    ----------
    tau : float
        Delay, s (>= 0; 0 gives a unit gain).
    order : int
        Numerator and denominator degree, 1..10 (higher orders are numerically
        ill-conditioned in the transfer-function form ``control.pade`` uses).
    input, output : str
        Signal names of the result.
    """
    if not (tau >= 0 and math.isfinite(tau)):
        raise ParameterError(f"tau must be finite and >= 0 (s), got {tau}")
    if not isinstance(order, (int, np.integer)) or not (1 <= order <= 10):
        raise ParameterError(f"Pade order must be an integer in [1, 10], got {order!r}")
    if tau == 0:
        return control.ss([], [], [], [[1.0]], inputs=[input], outputs=[output])
    num, den = control.pade(tau, int(order))
    return control.ss(control.tf(num, den), inputs=[input], outputs=[output])


def pade_error(tau: float, order: int, omega: np.ndarray) -> np.ndarray:
    """Absolute error ``|P(jω) − e^{−jωτ}|`` of the Padé delay, in [0, 2].

    The approximant is all-pass, so this equals ``2 |sin(Δφ/2)|`` with Δφ the
    phase error. It stays below 0.01 up to ``ωτ`` = 1.5, 4.3, 7.3, 10.6, 14.0
    for orders 2, 4, 6, 8, 10 (about ``1.7 order − 3``).
    """
    w = np.asarray(omega, dtype=float)
    P = pade_delay(tau, order)
    resp = np.asarray(P(1j * w)).reshape(w.shape)
    return np.abs(resp - np.exp(-1j * w * tau))


def delayed_road(
    shaping: ShapingFilter,
    params: TruckParameters,
    *,
    pade_order: int = 6,
) -> control.StateSpace:
    """Road model with three outputs: shaping filter then Padé axle delays.

    Input ``n_road`` (unit-intensity white noise), outputs ``w_front``,
    ``w_rear``, ``w_trailer`` (m), at the filter's speed.
    """
    tau_r, tau_t = axle_delays(params, shaping.v)
    G = shaping.sys
    d_r = pade_delay(tau_r, pade_order, input="w_front", output="w_rear")
    d_t = pade_delay(tau_t, pade_order, input="w_front", output="w_trailer")
    split = control.ss([], [], [], [[1.0]], inputs=["w_front"], outputs=["w_front"])
    parts = control.append(split, d_r, d_t)
    # feed the single filter output into all three channels
    fan = control.ss([], [], [], np.ones((3, 1)))
    road = control.series(G, fan, parts)
    return control.ss(road.A, road.B, road.C, road.D, inputs=["n_road"],
                      outputs=list(_ROAD_INPUTS), name="road")


# --------------------------------------------------------------------------- pulse simulation
@dataclass(frozen=True)
class PulseResponse:
    """Time response to a rounded pulse with exact axle delays.

    Attributes
    ----------
    t : ndarray
        Times, s (the front wheel meets the pulse at t = 0).
    outputs : Mapping[str, ndarray]
        Every output of the simulated system, by name.
    inputs : Mapping[str, ndarray]
        The road inputs applied (``w_front``, ``w_rear``, ``w_trailer`` present in the system).
    q_max : float
        Amplitude used, m.
    """

    t: np.ndarray
    outputs: Mapping[str, np.ndarray] = field(repr=False)
    inputs: Mapping[str, np.ndarray] = field(repr=False)
    q_max: float = 0.0

    def peak(self, name: str) -> tuple[float, float]:
        """(min, max) of an output over the simulation."""
        y = self.outputs[name]
        return float(np.min(y)), float(np.max(y))


def _labels(sys: control.StateSpace, kind: str) -> list[str]:
    return list(getattr(sys, f"{kind}_labels"))


def simulate_pulse(
    sys: control.StateSpace,
    pulse: Pulse | str,
    v: float,
    params: TruckParameters,
    *,
    t_end: float | None = None,
    dt: float | None = None,
    q_max: float | None = None,
) -> PulseResponse:
    """Simulate a rounded pulse with exact axle delays (linear system, zero initial state).

    The rear and trailer inputs are the front pulse shifted by the exact delays
    of :func:`axle_delays`, evaluated analytically on the grid; inputs other
    than ``w_front``, ``w_rear``, ``w_trailer`` are held at zero (e.g. ``u`` of
    the open-loop truck). Integration by ``control.forced_response`` (exact
    for piecewise-linear inputs).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system whose inputs include ``w_front`` (and, if it
        has them, ``w_rear``, ``w_trailer``), e.g. the truck or a closed loop.
    pulse : Pulse or str
        A :data:`PULSES` key or a Pulse.
    v : float
        Speed, m/s (sets the axle delays; the profile in time is fixed by
        ``ld_over_v``).
    params : TruckParameters
        For the axle distances.
    t_end : float, optional
        Default: trailer delay + pulse duration + 3 s.
    dt : float, optional
        Default ``min(l_d/v / 400, 1e-3)`` s.
    q_max : float, optional
        Amplitude; default the pulse's Table 2 value.

    Returns
    -------
    PulseResponse
    """
    pl = PULSES[pulse] if isinstance(pulse, str) and pulse in PULSES else pulse
    if not isinstance(pl, Pulse):
        raise ParameterError(f"pulse must be a Pulse or one of {sorted(PULSES)}, got {pulse!r}")
    if not isinstance(sys, control.StateSpace) or not sys.isctime():
        raise ParameterError("sys must be a continuous-time control.StateSpace")
    inputs = _labels(sys, "input")
    if "w_front" not in inputs:
        raise SignalError(f"sys must have an input 'w_front'; its inputs are {inputs}")
    tau = dict(zip(("w_rear", "w_trailer"), axle_delays(params, v)))
    tau["w_front"] = 0.0
    amp = pl.q_max if q_max is None else float(q_max)
    if dt is None:
        dt = min(pl.ld_over_v / 400.0, 1e-3)
    if t_end is None:
        t_end = tau["w_trailer"] + pl.duration + 3.0
    if not (dt > 0 and t_end > dt):
        raise ParameterError(f"need 0 < dt < t_end, got dt={dt}, t_end={t_end}")
    n = int(math.ceil(t_end / dt)) + 1
    t = np.arange(n) * dt
    U = np.zeros((sys.ninputs, n))
    applied: dict[str, np.ndarray] = {}
    for name in _ROAD_INPUTS:
        if name in inputs:
            U[inputs.index(name)] = rounded_pulse(t - tau[name], amp, pl.ld_over_v)
            applied[name] = U[inputs.index(name)]
    resp = control.forced_response(sys, T=t, U=U, X0=0.0)
    y = np.atleast_2d(resp.outputs)
    outs = {name: y[i] for i, name in enumerate(_labels(sys, "output"))}
    return PulseResponse(t=t, outputs=MappingProxyType(outs), inputs=MappingProxyType(applied),
                         q_max=amp)


# --------------------------------------------------------------------------- spectral RMS
def _default_omega(sys: control.StateSpace, w_lo: float, taus: Sequence[float]) -> np.ndarray:
    w_hi = 2 * np.pi * 1000.0
    grids = [np.geomspace(w_lo, w_hi, 4000)]
    tau_max = max(taus) if taus else 0.0
    if tau_max > 0:  # resolve the e^{-jωτ} cross terms: ≥ 20 points per 2π/τ
        step = 2 * np.pi / (20 * tau_max)
        grids.append(np.arange(w_lo, min(w_hi, 2 * np.pi * 200.0), step))
    # refine around lightly damped poles
    for lam in np.linalg.eigvals(sys.A) if sys.nstates else []:
        wn = abs(lam)
        if lam.imag > 0 and wn > 0:
            zeta = -lam.real / wn
            if zeta < 0.2 and w_lo < lam.imag < w_hi:
                half = max(abs(lam.real), 1e-9)
                offs = np.concatenate([-np.geomspace(half * 1e-2, half * 50, 60)[::-1], [0.0],
                                       np.geomspace(half * 1e-2, half * 50, 60)])
                grids.append(np.clip(lam.imag + offs, w_lo, w_hi))
    return np.unique(np.concatenate(grids))


def spectral_rms(
    sys: control.StateSpace,
    road: RoadClass | str,
    v: float,
    params: TruckParameters,
    outputs: Sequence[str] | None = None,
    *,
    omega: np.ndarray | None = None,
) -> dict[str, float]:
    """Stochastic-road RMS of outputs with exact axle delays (frequency-domain integration).

    ``RMS² = ∫_{vΩ_min}^{∞} |H_f + H_r e^{−jωτ_r} + H_t e^{−jωτ_t}|² Φ(ω) dω`` with
    ``H_*`` the responses from ``w_front``, ``w_rear``, ``w_trailer`` (those the
    system has; other inputs are zero), Φ of eq. 2, docs/benchmark.md §4 and the delays of
    :func:`axle_delays`. Trapezoidal rule on `omega` plus the analytic tail
    ``Σ|D_i|² ∫_{ω_max}^∞ Φ dω`` of the direct feedthrough.

    Parameters
    ----------
    sys : control.StateSpace
        Stable continuous-time system with input ``w_front``.
    road : RoadClass or str
    v : float
        Speed, m/s.
    params : TruckParameters
        For the axle delays.
    outputs : sequence of str, optional
        Output names (default all).
    omega : ndarray, optional
        Integration grid, rad/s; default: log grid ``v Ω_min`` … 2π·1 kHz,
        a linear grid resolving the delay cross terms up to 200 Hz, and a
        refinement around every lightly damped pole.

    Returns
    -------
    dict
        ``{output name: RMS}`` in the output's unit.
    """
    rd, vv = _road(road), _speed(v)
    inputs = _labels(sys, "input")
    if "w_front" not in inputs:
        raise SignalError(f"sys must have an input 'w_front'; its inputs are {inputs}")
    out_names = _labels(sys, "output")
    sel = out_names if outputs is None else list(outputs)
    missing = [o for o in sel if o not in out_names]
    if missing:
        raise SignalError(f"outputs {missing} are not outputs of sys; outputs are {out_names}")
    if sys.nstates and np.max(np.linalg.eigvals(sys.A).real) >= 0:
        raise ParameterError("spectral_rms needs an asymptotically stable sys")
    tau_all = dict(zip(("w_rear", "w_trailer"), axle_delays(params, vv)))
    tau_all["w_front"] = 0.0
    present = [name for name in _ROAD_INPUTS if name in inputs]
    w_lo = vv * rd.omega_spatial_min
    if omega is None:
        w = _default_omega(sys, w_lo, [tau_all[n] for n in present])
    else:
        w = np.asarray(omega, dtype=float)
        if w.ndim != 1 or w.size < 2 or np.any(np.diff(w) <= 0):
            raise ParameterError("omega must be an increasing 1-D grid of at least 2 points")
        w = w[w >= w_lo]
    oidx = [out_names.index(o) for o in sel]
    iidx = [inputs.index(n) for n in present]
    sub = control.ss(sys.A, sys.B[:, iidx], sys.C[oidx, :], sys.D[np.ix_(oidx, iidx)])
    H = np.asarray(sub.frequency_response(w).complex).reshape(len(oidx), len(iidx), w.size)
    phase = np.exp(-1j * np.outer([tau_all[n] for n in present], w))  # (ni, nw)
    Heff = np.einsum("oiw,iw->ow", H, phase)
    S = temporal_psd(w, rd, vv)
    var = np.trapezoid(np.abs(Heff) ** 2 * S, w, axis=1)
    Dsub = np.asarray(sub.D)
    tail = np.sum(Dsub**2, axis=1) * road_variance(rd, vv, omega_min=float(w[-1]))
    return {name: float(np.sqrt(var[k] + tail[k])) for k, name in enumerate(sel)}


