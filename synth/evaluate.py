"""Evaluation of a truck design against every limit of the benchmark.

A controller ``u = K y`` (positive feedback, as :func:`control.lft`) from the four measurements
``y_defl_front, y_defl_rear, y_acc_front, y_acc_rear`` (SI units) to the actuator force ``u`` [N] is
evaluated in three forms:

1. a continuous ``control.StateSpace`` (``dt = 0``), full or reduced order;
2. a discrete ``control.StateSpace`` (``dt = Ts > 0``), run with a computation delay of
   ``delay_samples`` samples, a zero-order hold on ``u`` and quantized, clipped measurements;
3. ``None``: the passive truck (``active=False``, rear damper ``b_sr`` present).

The passive truck of the same parameters is always computed beside the design (and cached), so every
figure carries the passive value and the improvement over it.

Stochastic roads (SPEC section 4, eq. 2) are evaluated **exactly** in the frequency domain: at each
frequency the loop is closed by direct linear solves on the truck frequency response with the road
vector ``[1, e^{-jωτ_r}, e^{-jωτ_t}]`` (true axle delays), and the variances are integrals of the
closed-loop spectra over ``ω ≥ 0.1 v`` on a fine grid.  Rounded pulses (Table 2) are simulated in
time with exact delays (for the discrete controller: a sampled-data simulation with the plant on a
fine grid).  See ``docs/evaluation.md`` for the formulas, the approximations and the pass rules.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np
import numpy.typing as npt
import scipy.integrate
import scipy.linalg
import scipy.stats

from .exceptions import DimensionError, ParameterError, SignalError, UnstableError

__all__ = [
    "MEASUREMENTS",
    "DEFLECTIONS",
    "Scenario",
    "Figure",
    "Evaluation",
    "GaussianPower",
    "TimeResponse",
    "gaussian_power",
    "exceedance_probability",
    "frequency_grid",
    "frequency_response",
    "iso_exposure_hours",
    "simulate_lti",
    "simulate_sampled_data",
    "peak",
    "evaluate",
]

#: The controller inputs, in order (SPEC section 3, "Measurements").
MEASUREMENTS: tuple[str, ...] = ("y_defl_front", "y_defl_rear", "y_acc_front", "y_acc_rear")

#: Deflections with limits (Tables 5 and 6), in truck output order.
DEFLECTIONS: tuple[str, ...] = (
    "defl_susp_front",
    "defl_susp_rear",
    "defl_susp_trailer",
    "defl_tire_front",
    "defl_tire_rear",
    "defl_tire_trailer",
    "defl_cabin_front",
    "defl_cabin_rear",
)

#: Allowed probability that a Gaussian deflection exceeds its limit on a stochastic road:
#: ``2 (1 - Φ(3))`` = 0.0027, i.e. a symmetric limit at 3σ (the criterion of SPEC section 7).
DEFAULT_MAX_EXCEEDANCE: float = float(2.0 * scipy.stats.norm.sf(3.0))

#: Peak actuator force limit [N] (Table 7, SPEC section 5).
DEFAULT_FORCE_LIMIT: float = 100e3

_ROAD_DELAY_POINTS_PER_PERIOD = 16
_POINTS_PER_DECADE = 200
_OMEGA_MAX = 2.0 * math.pi * 250.0  # = π / 0.002 s, the Nyquist band of the fastest eq. 4 sampling


# =============================================================================================
# results
# =============================================================================================
@dataclass(frozen=True)
class Scenario:
    """Where a figure was computed.

    Attributes
    ----------
    load : float
        Trailer load fraction (1 loaded, 0 unloaded).
    v : float
        Forward speed, m/s.
    road : str or None
        Stochastic road class (``"minor"``, ``"motorway"``) or None.
    pulse : str or None
        Rounded pulse of Table 2 (``"tiny"`` ... ``"huge"``) or None.
    """

    load: float
    v: float
    road: str | None = None
    pulse: str | None = None

    def label(self) -> str:
        """Short human label, e.g. ``"load 1.0, 25 m/s, minor"``."""
        what = self.road if self.road is not None else f"pulse {self.pulse}"
        return f"load {self.load:g}, {self.v:g} m/s, {what}"


@dataclass(frozen=True)
class Figure:
    """One evaluated figure of merit, with its limit and the passive truck's value.

    Attributes
    ----------
    name : str
        Figure name, e.g. ``"rms_acc_cabin_w"``, ``"peak_defl_susp_rear_comp"``.
    scenario : Scenario
    value : float
        The design's value, in `unit`.
    unit : str
    kind : str
        ``"rms"``, ``"peak"``, ``"probability"``, ``"power"``, ``"exposure"``, ``"vdv"``,
        ``"clipping"``.
    limit : float or None
        Effective limit the pass/fail test uses (None: informational figure, no limit).
    printed_limit : float or None
        The limit as printed in the spec where it differs from `limit` (effective-limit rule of SPEC
        section 4), else None.
    bound : str
        ``"upper"`` (value must be ≤ limit) or ``"lower"`` (value must be ≥ limit, compression peaks
        and allowed exposure times).
    passed : bool or None
        Whether the limit holds (None without a limit).
    margin : float or None
        Limit-relative margin, positive when passing: ``(limit - value)/|limit|`` for an upper bound,
        ``(value - limit)/|limit|`` for a lower one.
    passive_value : float or None
        The passive truck's value of the same figure and scenario.
    improvement : float or None
        Relative improvement over the passive truck, positive = better:
        ``(passive - value)/|passive|`` for figures to minimize, ``(value - passive)/|passive|`` for
        allowed exposure times.  None where not meaningful (passive value zero, clipping).
    """

    name: str
    scenario: Scenario
    value: float
    unit: str
    kind: str
    limit: float | None = None
    printed_limit: float | None = None
    bound: str = "upper"
    passed: bool | None = None
    margin: float | None = None
    passive_value: float | None = None
    improvement: float | None = None


def _make_figure(
    name: str,
    scenario: Scenario,
    value: float,
    unit: str,
    kind: str,
    *,
    limit: float | None = None,
    printed_limit: float | None = None,
    bound: str = "upper",
    passive_value: float | None = None,
    larger_is_better: bool = False,
) -> Figure:
    value = float(value)
    passed = margin = None
    if limit is not None:
        limit = float(limit)
        scale = abs(limit) if limit != 0.0 else 1.0
        margin = (limit - value) / scale if bound == "upper" else (value - limit) / scale
        # a hair of round-off must not fail a limit that the value equals by construction
        passed = bool(margin >= -1e-9)
    if printed_limit is not None and limit is not None and math.isclose(printed_limit, limit):
        printed_limit = None
    improvement = None
    if passive_value is not None:
        passive_value = float(passive_value)
        if passive_value != 0.0 and math.isfinite(passive_value) and math.isfinite(value):
            if larger_is_better:
                improvement = (value - passive_value) / abs(passive_value)
            elif bound == "lower":  # compression peaks: value closer to 0 is better
                improvement = (abs(passive_value) - abs(value)) / abs(passive_value)
            else:
                improvement = (passive_value - value) / abs(passive_value)
    return Figure(
        name=name,
        scenario=scenario,
        value=value,
        unit=unit,
        kind=kind,
        limit=limit,
        printed_limit=None if printed_limit is None else float(printed_limit),
        bound=bound,
        passed=passed,
        margin=margin,
        passive_value=passive_value,
        improvement=improvement,
    )


@dataclass(frozen=True)
class Evaluation:
    """All figures of one design (see :func:`evaluate`).

    Attributes
    ----------
    figures : tuple of Figure
    form : str
        ``"continuous"``, ``"discrete"`` or ``"passive"``.
    warnings : tuple of str
        Non-fatal findings (clipped measurements, a response that has not decayed, ...).
    """

    figures: tuple[Figure, ...]
    form: str
    warnings: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """True when every figure that has a limit passes it."""
        return all(f.passed for f in self.figures if f.passed is not None)

    @property
    def failures(self) -> tuple[Figure, ...]:
        """The figures that fail their limit."""
        return tuple(f for f in self.figures if f.passed is False)

    def by_name(self, name: str) -> tuple[Figure, ...]:
        """All figures called `name` (one per scenario).

        Raises
        ------
        SignalError
            If no figure has that name.
        """
        found = tuple(f for f in self.figures if f.name == name)
        if not found:
            names = sorted({f.name for f in self.figures})
            raise SignalError(f"no figure named {name!r}; figures are {names}")
        return found

    def figure(
        self, name: str, *, load: float, road: str | None = None, pulse: str | None = None
    ) -> Figure:
        """The figure `name` of one scenario (give `road` or `pulse`, or neither).

        Raises
        ------
        SignalError
            If the figure does not exist for that scenario.
        """
        for f in self.by_name(name):
            s = f.scenario
            if math.isclose(s.load, load) and s.road == road and s.pulse == pulse:
                return f
        raise SignalError(
            f"figure {name!r} not evaluated at load={load}, road={road!r}, pulse={pulse!r}"
        )

    def table(self, *, only_limits: bool = False) -> str:
        """A plain-text table: scenario, figure, value, limit, margin, passive, improvement."""
        header = (
            f"{'scenario':<28} {'figure':<32} {'value':>12} {'limit':>12} {'printed':>10} "
            f"{'margin':>8} {'passive':>12} {'impr.':>7}  ok"
        )
        rows = [header, "-" * len(header)]
        for f in self.figures:
            if only_limits and f.limit is None:
                continue
            lim = "" if f.limit is None else f"{f.limit:.4g}"
            pr = "" if f.printed_limit is None else f"{f.printed_limit:.4g}"
            mg = "" if f.margin is None else f"{100 * f.margin:+.1f}%"
            pv = "" if f.passive_value is None else f"{f.passive_value:.4g}"
            im = "" if f.improvement is None else f"{100 * f.improvement:+.1f}%"
            ok = {True: "yes", False: "NO", None: ""}[f.passed]
            rows.append(
                f"{f.scenario.label():<28} {f.name + ' [' + f.unit + ']':<32} {f.value:>12.4g} "
                f"{lim:>12} {pr:>10} {mg:>8} {pv:>12} {im:>7}  {ok}"
            )
        rows.append(f"overall: {'PASS' if self.passed else 'FAIL'} ({len(self.failures)} failing)")
        return "\n".join(rows)


# =============================================================================================
# Gaussian statistics
# =============================================================================================
@dataclass(frozen=True)
class GaussianPower:
    """Statistics of the power ``p = F δ̇`` of two zero-mean jointly Gaussian signals.

    Attributes
    ----------
    mean : float
        ``E[p] = ρ σ_F σ_δ̇`` (positive: net power supplied to the truck).
    mean_abs : float
        ``E|p| = (2 σ_F σ_δ̇ / π)(√(1-ρ²) + ρ arcsin ρ)``.
    supplied : float
        ``E[p⁺] = (E|p| + E[p]) / 2``.
    dissipated : float
        ``E[p⁻] = (E|p| - E[p]) / 2``.
    """

    mean: float
    mean_abs: float
    supplied: float
    dissipated: float


def gaussian_power(sigma_f: float, sigma_v: float, rho: float) -> GaussianPower:
    """Mean, mean absolute, supplied and dissipated power of ``p = F δ̇``.

    For zero-mean jointly Gaussian ``F`` and ``δ̇`` with standard deviations `sigma_f`, `sigma_v`
    and correlation `rho`, ``p = F δ̇`` is the product of two correlated normals: ``E[p] = ρσσ``
    and ``E|p| = (2σσ/π)(√(1-ρ²) + ρ arcsin ρ)`` (Craig's product distribution; the second moment
    of the absolute value follows from the arcsine law).  With ``u`` extending the suspension and
    ``δ̇`` its extension rate, ``p > 0`` is power the actuator supplies, ``p < 0`` power it absorbs.

    Parameters
    ----------
    sigma_f, sigma_v : float
        Standard deviations (≥ 0).
    rho : float
        Correlation coefficient in [-1, 1] (values within 1e-9 outside are clipped).

    Returns
    -------
    GaussianPower

    Raises
    ------
    ParameterError
        For a negative standard deviation or ``|rho| > 1``.
    """
    if not (sigma_f >= 0.0 and sigma_v >= 0.0):
        raise ParameterError(
            f"standard deviations must be >= 0, got sigma_f={sigma_f}, sigma_v={sigma_v}"
        )
    if not abs(rho) <= 1.0 + 1e-9:
        raise ParameterError(f"correlation rho must be in [-1, 1], got {rho}")
    rho = float(np.clip(rho, -1.0, 1.0))
    ss = float(sigma_f) * float(sigma_v)
    mean = rho * ss
    mean_abs = 2.0 * ss / math.pi * (math.sqrt(max(0.0, 1.0 - rho * rho)) + rho * math.asin(rho))
    mean_abs = max(mean_abs, abs(mean))  # E|p| ≥ |E p| (round-off at ρ = ±1)
    return GaussianPower(
        mean=mean,
        mean_abs=mean_abs,
        supplied=0.5 * (mean_abs + mean),
        dissipated=0.5 * (mean_abs - mean),
    )


def exceedance_probability(sigma: float, lower: float, upper: float) -> float:
    """Probability that a zero-mean Gaussian of standard deviation `sigma` leaves ``[lower, upper]``.

    ``P = Φ(lower/σ) + Φ(-upper/σ)``.

    Raises
    ------
    ParameterError
        For ``sigma < 0`` or ``lower >= upper``.
    """
    if not sigma >= 0.0:
        raise ParameterError(f"sigma must be >= 0, got {sigma}")
    if not lower < upper:
        raise ParameterError(f"limits must satisfy lower < upper, got lower={lower}, upper={upper}")
    if sigma == 0.0:
        return float(lower >= 0.0 or upper <= 0.0)
    return float(scipy.stats.norm.cdf(lower / sigma) + scipy.stats.norm.sf(upper / sigma))


def iso_exposure_hours(a_w: float, boundary_8h: float, boundary_1h: float) -> float:
    """Allowed ISO 2631 exposure time for a weighted RMS acceleration `a_w`.

    The Table 4 weights are 1 in the most sensitive band of the ISO 2631 boundaries (4-8 Hz
    vertical, 1-2 Hz horizontal), so a weighted RMS compares directly with the boundary value of that
    band.  Between (and beyond) the two exposure times of Table 3 the boundary is interpolated as a
    power law ``a(T) = a_8h (T / 8 h)^(-β)`` through the 8 h and 1 h values, so

    ``T = 8 h · (a_w / a_8h)^(-1/β)``, ``β = ln(a_1h / a_8h) / ln 8``.

    The same time applies to the exposure limit (2×) and reduced comfort (÷3.15) boundaries, which
    are the same curves scaled.

    Parameters
    ----------
    a_w : float
        Weighted RMS acceleration, m/s² (> 0).
    boundary_8h, boundary_1h : float
        Fatigue-decreased proficiency boundary in the sensitive band for 8 h and 1 h, m/s².

    Returns
    -------
    float
        Hours (``inf`` for ``a_w = 0``).
    """
    if not (0.0 < boundary_8h < boundary_1h):
        raise ParameterError(
            f"boundaries must satisfy 0 < boundary_8h < boundary_1h, got {boundary_8h}, {boundary_1h}"
        )
    if not a_w >= 0.0:
        raise ParameterError(f"a_w must be >= 0, got {a_w}")
    if a_w == 0.0:
        return math.inf
    beta = math.log(boundary_1h / boundary_8h) / math.log(8.0)
    return 8.0 * (a_w / boundary_8h) ** (-1.0 / beta)


# =============================================================================================
# frequency domain
# =============================================================================================
def frequency_grid(
    omega_min: float,
    omega_max: float = _OMEGA_MAX,
    *,
    delay: float = 0.0,
    points_per_decade: int = _POINTS_PER_DECADE,
    points_per_period: int = _ROAD_DELAY_POINTS_PER_PERIOD,
) -> np.ndarray:
    """Integration grid: logarithmic at low frequency, linear where delay ripple needs it.

    The step is ``min(ω (10^{1/ppd} - 1), 2π / (delay · points_per_period))``: a log grid of
    `points_per_decade` resolves the resonances, and the linear cap resolves the ripple
    ``e^{-jωτ}`` of the longest axle delay (period ``2π/τ`` in ω) with `points_per_period` points.

    Parameters
    ----------
    omega_min, omega_max : float
        Band, rad/s, ``0 < omega_min < omega_max``.
    delay : float
        Longest delay τ, s (0: pure log grid).

    Returns
    -------
    numpy.ndarray
        Increasing frequencies, first ``omega_min``, last ``omega_max``.
    """
    if not (0.0 < omega_min < omega_max and math.isfinite(omega_max)):
        raise ParameterError(
            f"band must satisfy 0 < omega_min < omega_max, got {omega_min}, {omega_max}"
        )
    if delay < 0.0:
        raise ParameterError(f"delay must be >= 0, got {delay}")
    ratio = 10.0 ** (1.0 / points_per_decade)
    if delay == 0.0:
        n = int(math.ceil(math.log(omega_max / omega_min) / math.log(ratio))) + 1
        return np.geomspace(omega_min, omega_max, n)
    dmax = 2.0 * math.pi / (delay * points_per_period)
    omega_c = dmax / (ratio - 1.0)  # the log step reaches the cap here
    if omega_c <= omega_min:
        n = int(math.ceil((omega_max - omega_min) / dmax)) + 1
        return np.linspace(omega_min, omega_max, n)
    if omega_c >= omega_max:
        n = int(math.ceil(math.log(omega_max / omega_min) / math.log(ratio))) + 1
        return np.geomspace(omega_min, omega_max, n)
    n1 = int(math.ceil(math.log(omega_c / omega_min) / math.log(ratio))) + 1
    low = np.geomspace(omega_min, omega_c, n1)
    n2 = int(math.ceil((omega_max - omega_c) / dmax)) + 1
    high = np.linspace(omega_c, omega_max, n2)
    return np.concatenate([low, high[1:]])


def frequency_response(sys: control.StateSpace, s: npt.ArrayLike) -> np.ndarray:
    """``C (sI - A)^{-1} B + D`` at the complex points `s`, vectorized (batched solves).

    Parameters
    ----------
    sys : control.StateSpace
    s : array_like of complex
        Evaluation points (``jω`` for continuous, ``e^{jωTs}`` for discrete systems).

    Returns
    -------
    numpy.ndarray
        Shape ``(len(s), noutputs, ninputs)``.
    """
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0]
    if n == 0:
        return np.broadcast_to(D.astype(complex), (s.size, *D.shape)).copy()
    # Hessenberg form makes every shifted solve cheap and keeps them well conditioned
    H, Q = scipy.linalg.hessenberg(A, calc_q=True)
    Bh, Ch = Q.T @ B, C @ Q
    M = s[:, None, None] * np.eye(n) - H[None, :, :]
    X = np.linalg.solve(M, np.broadcast_to(Bh.astype(complex), (s.size, *Bh.shape)))
    return np.einsum("pi,nim->npm", Ch, X) + D[None, :, :]


def _integrate(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Simpson integral along axis 0 on the (irregular) grid `x`."""
    return scipy.integrate.simpson(y, x=x, axis=0)


# =============================================================================================
# time domain
# =============================================================================================
@dataclass(frozen=True)
class TimeResponse:
    """A simulated response on a uniform grid.

    Attributes
    ----------
    t : numpy.ndarray
        Times, s, shape ``(N,)``.
    y : numpy.ndarray
        Outputs, shape ``(N, p)``.
    names : tuple of str
        Output names (columns of `y`).
    """

    t: np.ndarray
    y: np.ndarray
    names: tuple[str, ...]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.y[:, self.names.index(name)]
        except ValueError:
            raise SignalError(f"no output {name!r}; outputs are {list(self.names)}") from None


def _foh_matrices(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact discretization for inputs linear between samples: ``x⁺ = Φx + Γ1 u_k + Γ2 (u_{k+1}-u_k)``."""
    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * dt
    M[:n, n : n + m] = B * dt
    M[n : n + m, n + m :] = np.eye(m)
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n : n + m], E[:n, n + m :]


def _recursion(Phi: np.ndarray, V: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray:
    """States of ``x_{k+1} = Φ x_k + V_k`` (rows), starting at `x0` (default 0)."""
    N, n = V.shape
    X = np.empty((N, n))
    x = np.zeros(n) if x0 is None else np.array(x0, dtype=float)
    PhiT = np.ascontiguousarray(Phi.T)
    for k in range(N):
        X[k] = x
        x = x @ PhiT + V[k]
    return X


def simulate_lti(sys: control.StateSpace, t: npt.ArrayLike, u: npt.ArrayLike) -> np.ndarray:
    """Response of a continuous system from rest to inputs linear between the samples (exact).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous system.
    t : array_like
        Uniform time grid, s, starting at 0.
    u : array_like
        Inputs, shape ``(len(t), ninputs)``.

    Returns
    -------
    numpy.ndarray
        Outputs, shape ``(len(t), noutputs)``.
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float).reshape(t.size, -1)
    if u.shape[1] != sys.ninputs:
        raise DimensionError(f"u must have {sys.ninputs} columns, got {u.shape[1]}")
    dt = float(t[1] - t[0])
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=1e-12):
        raise ParameterError("t must be a uniform grid")
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    if A.shape[0] == 0:
        return u @ D.T
    Phi, G1, G2 = _foh_matrices(A, B, dt)
    V = np.zeros((t.size, A.shape[0]))
    V[:-1] = u[:-1] @ (G1 - G2).T + u[1:] @ G2.T
    X = _recursion(Phi, V)
    return X @ C.T + u @ D.T


def peak(y: np.ndarray, *, upper: bool = True) -> float:
    """Largest (``upper``) or smallest sample of `y`, refined by a parabola through its neighbours.

    The refinement removes the sampling error of a smooth extremum (``O(dt²)`` to ``O(dt⁴)``).
    """
    y = np.asarray(y, dtype=float)
    sgn = 1.0 if upper else -1.0
    z = sgn * y
    i = int(np.argmax(z))
    best = z[i]
    if 0 < i < z.size - 1:
        a, b, c = z[i - 1], z[i], z[i + 1]
        den = a - 2.0 * b + c
        if den < 0.0:
            best = b - (c - a) ** 2 / (8.0 * den)
    return float(sgn * best)


def _fast_quantizer(quantizers: Sequence[Callable[[Any], Any]]) -> Callable[[np.ndarray], np.ndarray] | None:
    """A vectorized equivalent of a list of :class:`synth.quantize.Quantizer` (same rounding rule)."""
    try:
        from .quantize import Quantizer
    except ImportError:  # pragma: no cover - quantize ships with synth
        return None
    if not all(type(q) is Quantizer for q in quantizers):
        return None
    lo = np.array([q.lo for q in quantizers])
    lsb = np.array([q.lsb for q in quantizers])
    top = np.array([q.n_levels - 1 for q in quantizers], dtype=float)

    def apply(y: np.ndarray) -> np.ndarray:
        if np.isnan(y).any():
            raise ParameterError("x must not contain NaN (a converter has no code for it)")
        k = np.clip(np.floor((y - lo) / lsb + 0.5), 0.0, top)
        return lo + k * lsb

    return apply


@dataclass(frozen=True)
class SampledDataResponse:
    """Result of :func:`simulate_sampled_data`.

    Attributes
    ----------
    t : numpy.ndarray
        Fine time grid, s, shape ``(N,)`` (``N = n_samples · substeps``).
    y : numpy.ndarray
        Plant outputs on the fine grid, shape ``(N, p)``.
    names : tuple of str
        Output names.
    u : numpy.ndarray
        Held actuator force on the fine grid, shape ``(N,)``.
    y_sampled : numpy.ndarray
        Measurements at the sampling instants before quantization, shape ``(n_samples, 4)``.
    n_clipped : tuple of int or None
        Saturated samples per measurement (None where the quantizer cannot report it).
    """

    t: np.ndarray
    y: np.ndarray
    names: tuple[str, ...]
    u: np.ndarray
    y_sampled: np.ndarray
    n_clipped: tuple[int | None, ...]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.y[:, self.names.index(name)]
        except ValueError:
            raise SignalError(f"no output {name!r}; outputs are {list(self.names)}") from None


def _sampled_loop_matrix(
    Phi: np.ndarray,
    Gam: np.ndarray,
    Cy: np.ndarray,
    Dyu: np.ndarray,
    K: control.StateSpace,
    delay_samples: int,
) -> np.ndarray:
    """Transition matrix of the linear sampled-data loop (state ``[x, x_c, c_{k-1..k-d}, u_{k-1}]``).

    One step ``k`` (the same as :func:`simulate_sampled_data` without quantization):
    ``y_k = C_y x + D_yu u_{k-1}`` (sampled just before the hold switches),
    ``c_k = C_c x_c + D_c y_k``, ``u_k = c_{k-d}``, ``x⁺ = Φ x + Γ u_k``, ``x_c⁺ = A_c x_c + B_c y_k``.
    """
    n, nc, d = Phi.shape[0], K.nstates, delay_samples
    Ak, Bk, Ck, Dk = (np.asarray(m, dtype=float) for m in (K.A, K.B, K.C, K.D))
    gam = np.asarray(Gam, dtype=float).reshape(n)
    N = n + nc + d + 1
    T = np.zeros((N, N))
    for i in range(N):
        s = np.zeros(N)
        s[i] = 1.0
        x, xc, buf, up = s[:n], s[n : n + nc], s[n + nc : n + nc + d], s[-1]
        y = Cy @ x + Dyu * up
        c = float((Ck @ xc + Dk @ y)[0])
        u = buf[-1] if d else c
        T[:n, i] = Phi @ x + gam * u
        T[n : n + nc, i] = Ak @ xc + Bk @ y
        if d:
            T[n + nc, i] = c
            T[n + nc + 1 : n + nc + d, i] = buf[:-1]
        T[-1, i] = u
    return T


def simulate_sampled_data(
    plant: control.StateSpace,
    controller: control.StateSpace,
    w: npt.ArrayLike,
    substeps: int,
    *,
    measurements: Sequence[str] = MEASUREMENTS,
    delay_samples: int = 1,
    quantizers: Sequence[Callable[[Any], Any]] | None = None,
    y_road: np.ndarray | None = None,
) -> SampledDataResponse:
    """Sampled-data simulation: continuous plant on a fine grid, discrete controller, ZOH, delay.

    The plant's last input is the actuator force ``u``; the others are the road inputs, given on the
    fine grid ``t = k · Ts / substeps`` (linear between the fine samples).  At each sampling instant
    ``t_k = k Ts`` the measurements are taken just before the hold switches (so their direct
    feedthrough sees ``u_{k-1}``), quantized and clipped by `quantizers`, and fed to the controller;
    the command computed at ``t_k`` is applied on ``[t_{k+d}, t_{k+d+1})`` (``d = delay_samples``),
    held constant.  By superposition the plant response is the road response with ``u = 0`` (one
    fine-grid simulation, which the caller may pass as `y_road`) plus the exact ZOH response to the
    held force, which is computed at the samples and reconstructed in between.

    Parameters
    ----------
    plant : control.StateSpace
        Continuous plant, inputs ``[w..., u]``.
    controller : control.StateSpace
        Discrete controller (``dt = Ts``), inputs `measurements`, one output.
    w : array_like
        Road inputs on the fine grid, shape ``(n_samples · substeps, ninputs - 1)``.
    substeps : int
        Fine steps per sample (≥ 1).
    measurements : sequence of str
        Plant output names fed to the controller, in its input order.
    delay_samples : int
        Computation delay in samples (≥ 0).
    quantizers : sequence of callables, optional
        One per measurement, applied to each sample (identity when None).
    y_road : numpy.ndarray, optional
        Precomputed plant outputs for the road alone on the fine grid.

    Returns
    -------
    SampledDataResponse
    """
    Ts = _sample_time(controller)
    if substeps < 1:
        raise ParameterError(f"substeps must be >= 1, got {substeps}")
    if delay_samples < 0:
        raise ParameterError(f"delay_samples must be >= 0, got {delay_samples}")
    names = tuple(plant.output_labels)
    try:
        iy = [names.index(m) for m in measurements]
    except ValueError:
        raise SignalError(f"measurements {list(measurements)} not all among plant outputs {list(names)}") from None
    if controller.ninputs != len(iy) or controller.noutputs != 1:
        raise DimensionError(
            f"controller must map {len(iy)} measurements to 1 force, got "
            f"{controller.ninputs} inputs and {controller.noutputs} outputs"
        )
    w = np.asarray(w, dtype=float)
    nw = plant.ninputs - 1
    w = w.reshape(w.shape[0], nw)
    N = w.shape[0]
    if N % substeps:
        raise DimensionError(f"w must have a multiple of substeps={substeps} rows, got {N}")
    n_s = N // substeps
    dt = Ts / substeps
    t = np.arange(N) * dt
    A, B, C, D = (np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C, plant.D))
    n = A.shape[0]
    Bw, Bu = B[:, :nw], B[:, nw:]
    if y_road is None:
        y_road = simulate_lti(control.ss(A, Bw, C, D[:, :nw]), t, w)
    # ZOH matrices for one fine step, then powers over a sample
    Phi1, G1, _ = _foh_matrices(A, Bu, dt)
    Phis = np.empty((substeps + 1, n, n))
    Gams = np.empty((substeps + 1, n, 1))
    Phis[0], Gams[0] = np.eye(n), np.zeros((n, 1))
    for j in range(substeps):
        Phis[j + 1] = Phi1 @ Phis[j]
        Gams[j + 1] = Phi1 @ Gams[j] + G1
    PhiS, GamS = Phis[-1], Gams[-1][:, 0]
    Cy, Dyu = C[iy], D[iy, nw]
    Ak, Bk, Ck, Dk = (np.asarray(m, dtype=float) for m in (controller.A, controller.B, controller.C, controller.D))
    qs = list(quantizers) if quantizers is not None else None
    if qs is not None and len(qs) != len(iy):
        raise DimensionError(f"quantizers must have {len(iy)} entries, got {len(qs)}")
    fast = _fast_quantizer(qs) if qs is not None else None

    xu = np.zeros(n)
    xc = np.zeros(Ak.shape[0])
    buf = [0.0] * delay_samples
    up = 0.0
    XU = np.empty((n_s, n))
    U = np.empty(n_s)
    YS = np.empty((n_s, len(iy)))
    yr = y_road[::substeps, iy]
    for k in range(n_s):
        y = yr[k] + Cy @ xu + Dyu * up
        YS[k] = y
        if qs is None:
            yq = y
        elif fast is not None:
            yq = fast(y)
        else:
            yq = np.array([float(np.asarray(q(float(v)))) for q, v in zip(qs, y)])
        c = float((Ck @ xc + Dk @ yq)[0])
        xc = Ak @ xc + Bk @ yq
        if delay_samples:
            u = buf.pop()
            buf.insert(0, c)
        else:
            u = c
        XU[k], U[k] = xu, u
        xu = PhiS @ xu + GamS * u
        up = u
    # reconstruction between samples: x(t_k + j dt) = Φ_j x_k + Γ_j u_k
    CPhi = np.einsum("pi,jik->jpk", C, Phis[:substeps])  # (substeps, p, n)
    CGam = np.einsum("pi,ji->jp", C, Gams[:substeps, :, 0]) + D[None, :, nw]
    yu = np.einsum("jpk,sk->sjp", CPhi, XU) + U[:, None, None] * CGam[None, :, :]
    y_all = y_road + yu.reshape(N, -1)
    clipped: list[int | None] = []
    for i in range(len(iy)):
        q = qs[i] if qs is not None else None
        if q is not None and hasattr(q, "report"):
            clipped.append(int(q.report(YS[:, i]).n_clipped))
        else:
            clipped.append(None if q is not None else 0)
    return SampledDataResponse(
        t=t, y=y_all, names=names, u=np.repeat(U, substeps), y_sampled=YS, n_clipped=tuple(clipped)
    )


def _sample_time(K: control.StateSpace) -> float:
    dt = K.dt
    if dt is None or dt is True or isinstance(dt, bool) or not float(dt) > 0.0:
        raise ParameterError(f"controller must be discrete with a numeric sample time Ts > 0, got dt={dt!r}")
    return float(dt)
