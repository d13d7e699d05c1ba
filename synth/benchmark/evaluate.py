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

Stochastic roads (docs/benchmark.md §4, eq. 2) are evaluated **exactly** in the frequency domain: at each
frequency the loop is closed by direct linear solves on the truck frequency response with the road
vector ``[1, e^{-jωτ_r}, e^{-jωτ_t}]`` (true axle delays), and the variances are integrals of the
closed-loop spectra over ``ω ≥ 0.1 v`` on a fine grid.  Rounded pulses (Table 2) are simulated in
time with exact delays (for the discrete controller: a sampled-data simulation with the plant on a
fine grid).  See ``docs/evaluation.md`` for the formulas, the approximations and the pass rules.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
import numpy.typing as npt
import scipy.integrate
import scipy.linalg
import scipy.stats

from synth.benchmark.spec import NYQUIST_BAND, PEAK_FORCE
from synth.exceptions import DimensionError, ParameterError, SignalError, UnstableError
from synth.lti.response import frequency_grid, frequency_response, integrate, peak, simulate_lti
from synth.lti.sampled import loop_matrix, sampled_loop, simulate
from synth.lti.plant import ssdata

__all__ = [
    "close_loop",
    "MEASUREMENTS",
    "DEFLECTIONS",
    "Scenario",
    "Figure",
    "Evaluation",
    "GaussianPower",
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

#: The controller inputs, in order (docs/benchmark.md §3, "Measurements").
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
#: ``2 (1 - Φ(3))`` = 0.0027, i.e. a symmetric limit at 3σ (the criterion of docs/benchmark.md §7).
DEFAULT_MAX_EXCEEDANCE: float = float(2.0 * scipy.stats.norm.sf(3.0))

#: Peak actuator force limit [N] (Table 7, docs/benchmark.md §5; from the data file).
DEFAULT_FORCE_LIMIT: float = PEAK_FORCE

_ROAD_DELAY_POINTS_PER_PERIOD = 16
_POINTS_PER_DECADE = 200
_OMEGA_LOW = 1e-3  # rad/s, lower end of the measurement-noise integration
_OMEGA_MAX = NYQUIST_BAND  # = π / 0.002 s, the Nyquist band of the fastest eq. 4 sampling (synth.benchmark.spec)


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
        The limit as printed in the spec where it differs from `limit` (effective-limit rule of
        docs/benchmark.md §4), else None.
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
        # a limit holds or it does not: no pass tolerance (a design carries its margin instead)
        passed = bool(margin >= 0.0)
    if printed_limit is not None and limit is not None and math.isclose(printed_limit, limit):
        printed_limit = None
    improvement = None
    if passive_value is not None:
        passive_value = float(passive_value)
        # a passive value that is zero up to round-off (supplied power of a damper) has no ratio
        tiny = abs(passive_value) <= 1e-9 * max(abs(value), abs(passive_value))
        if not tiny and math.isfinite(passive_value) and math.isfinite(value):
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
    def passed_limits(self) -> bool:
        """True when every figure with a limit passes it, the Table 7 power references apart.

        docs/benchmark.md §5.5: the power figures come from another study and are order-of-magnitude
        references, not limits of this model (the passive damper supplies no power; any active
        design does), so they are reported beside the limits of Tables 5-7 rather than mixed in.
        """
        return all(f.passed for f in self.figures if f.passed is not None and f.kind != "power")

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
    supplied, dissipated = 0.5 * (mean_abs + mean), 0.5 * (mean_abs - mean)
    # at ρ = ±1 one of them is zero in exact arithmetic: remove the cancellation residue
    eps = 1e-12 * mean_abs
    supplied = 0.0 if supplied < eps else supplied
    dissipated = 0.0 if dissipated < eps else dissipated
    return GaussianPower(mean=mean, mean_abs=mean_abs, supplied=supplied, dissipated=dissipated)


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


# the generic LTI layer lives in the toolkit (synth.lti.response)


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
    held force, which is computed at the samples and reconstructed in between.  A single-run view
    of the kernel :func:`synth.lti.sampled.simulate` (the one sampled-data simulator of synth).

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
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise ParameterError(f"substeps must be an integer >= 1, got {substeps!r}")
    names = tuple(plant.output_labels)
    missing = [m for m in measurements if m not in names]
    if missing:
        raise SignalError(f"measurements {list(measurements)} not all among plant outputs {list(names)}")
    if controller.ninputs != len(measurements) or controller.noutputs != 1:
        raise DimensionError(
            f"controller must map {len(measurements)} measurements to 1 force, got "
            f"{controller.ninputs} inputs and {controller.noutputs} outputs"
        )
    w = np.asarray(w, dtype=float)
    nw = plant.ninputs - 1
    w = w.reshape(w.shape[0], nw)
    if w.shape[0] % substeps:
        raise DimensionError(f"w must have a multiple of substeps={substeps} rows, got {w.shape[0]}")
    loop = sampled_loop(plant, Ts, y=list(measurements), delay_samples=delay_samples)
    if y_road is None:
        r = simulate(loop, controller, substeps, w=w, quantizers=quantizers)
    else:
        r = simulate(loop, controller, substeps, road=y_road, quantizers=quantizers)
    return SampledDataResponse(
        t=r.t, y=r.y[:, :, 0], names=names, u=r.u_fine[:, 0, 0], y_sampled=r.y_sampled[:, :, 0],
        n_clipped=r.n_clipped,
    )


def _sample_time(K: control.StateSpace) -> float:
    dt = K.dt
    if dt is None or dt is True or isinstance(dt, bool) or not float(dt) > 0.0:
        raise ParameterError(f"controller must be discrete with a numeric sample time Ts > 0, got dt={dt!r}")
    return float(dt)


# =============================================================================================
# the benchmark evaluation
# =============================================================================================
_PULSE_NAMES: tuple[str, ...] = ("tiny", "small", "medium", "large", "huge")
_ROAD_NAMES: tuple[str, ...] = ("minor", "motorway")

# stochastic signals: (name, truck output, weight "v"/"h"/None)
_STOCHASTIC_SIGNALS: tuple[tuple[str, str, str | None], ...] = (
    ("acc_cabin_w", "acc_cabin", "v"),
    ("acc_driver_w", "acc_driver", "v"),
    ("acc_cabin", "acc_cabin", None),
    ("acc_cabin_pitch", "acc_cabin_pitch", None),
    ("acc_trailer_w", "acc_trailer", "v"),
    ("acc_trailer_x_w", "acc_trailer_x", "h"),
    ("acc_trailer_pitch", "acc_trailer_pitch", None),
    *((d, d, None) for d in DEFLECTIONS),
    ("rate_susp_rear", "rate_susp_rear", None),
    ("force_tire_rear", "force_tire_rear", None),
)
_UNITS = {
    "acc_cabin_pitch": "rad/s²",
    "acc_trailer_pitch": "rad/s²",
    "rate_susp_rear": "m/s",
    "force_tire_rear": "N",
    "force_actuator": "N",
}


def _unit(name: str) -> str:
    if name in _UNITS:
        return _UNITS[name]
    if name.startswith("acc"):
        return "m/s²"
    return "m"


@dataclass(frozen=True)
class _Controller:
    """A validated controller form (internal)."""

    K: control.StateSpace | None  # inputs in MEASUREMENTS order
    Ts: float | None  # None: continuous
    delay_samples: int
    quantizers: tuple[Callable[[Any], Any], ...] | None
    noise: np.ndarray  # two-sided white intensities per measurement (continuous band)
    noise_band: float  # rad/s

    @property
    def form(self) -> str:
        if self.K is None:
            return "passive"
        return "continuous" if self.Ts is None else "discrete"


def _as_controller(
    controller: Any,
    *,
    noise: Mapping[str, float] | Sequence[float] | None,
    quantizers: Mapping[str, Callable[[Any], Any]] | Sequence[Callable[[Any], Any]] | None,
    delay_samples: int,
    noise_band: float,
) -> _Controller:
    if isinstance(delay_samples, bool) or not isinstance(delay_samples, (int, np.integer)) or delay_samples < 0:
        raise ParameterError(f"delay_samples must be an integer >= 0, got {delay_samples!r}")
    if not (math.isfinite(noise_band) and noise_band > 0):
        raise ParameterError(f"noise_band must be a positive frequency in rad/s, got {noise_band}")
    nvec = _per_measurement(noise, "noise", float)
    nvec = np.zeros(4) if nvec is None else np.asarray(nvec, dtype=float)
    if not np.all(np.isfinite(nvec)) or np.any(nvec < 0):
        raise ParameterError(f"noise intensities must be finite and >= 0, got {list(nvec)}")
    qs = _per_measurement(quantizers, "quantizers", None)
    if qs is not None and not all(callable(q) for q in qs):
        raise ParameterError("quantizers must be callables (e.g. synth.realize.quantize.Quantizer), one per measurement")
    if controller is None:
        return _Controller(None, None, int(delay_samples), None, np.zeros(4), noise_band)
    if isinstance(controller, control.TransferFunction):
        controller = control.ss(controller)
    if not isinstance(controller, control.StateSpace):
        raise ParameterError(
            f"controller must be a control.StateSpace, a TransferFunction or None, got {type(controller).__name__}"
        )
    if controller.ninputs != 4 or controller.noutputs != 1:
        raise DimensionError(
            f"controller must map the 4 measurements {list(MEASUREMENTS)} to the force u "
            f"(4 inputs, 1 output), got {controller.ninputs} inputs and {controller.noutputs} outputs"
        )
    K = controller
    labels = list(K.input_labels)
    if sorted(labels) == sorted(MEASUREMENTS) and labels != list(MEASUREMENTS):
        perm = [labels.index(m) for m in MEASUREMENTS]
        K = control.ss(K.A, np.asarray(K.B)[:, perm], K.C, np.asarray(K.D)[:, perm], K.dt)
    Ts = None
    if K.isdtime(strict=True):
        Ts = _sample_time(K)
    elif not K.isctime(strict=True):
        raise ParameterError(f"controller must be continuous (dt=0) or discrete with dt=Ts>0, got dt={K.dt!r}")
    return _Controller(
        K, Ts, int(delay_samples), None if qs is None else tuple(qs), nvec, noise_band
    )


def _as_filter(value: Any) -> Any:
    from synth.lti.aliasing import AntiAliasFilter

    if isinstance(value, AntiAliasFilter):
        return value
    if isinstance(value, Mapping):
        try:
            return AntiAliasFilter(order=value["order"], corner_hz=value["corner_hz"])
        except KeyError as exc:
            raise ParameterError(f"anti_alias needs 'order' and 'corner_hz', missing {exc}") from None
    raise ParameterError(f"anti_alias must be an AntiAliasFilter or a mapping with order and corner_hz, got {value!r}")


def _per_measurement(value: Any, what: str, conv: Callable[[Any], Any] | None) -> list[Any] | None:
    if value is None:
        return None
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - set(MEASUREMENTS))
        if unknown:
            raise SignalError(f"{what} names unknown measurement(s) {unknown}; measurements are {list(MEASUREMENTS)}")
        if what == "quantizers" and set(value) != set(MEASUREMENTS):
            raise SignalError(f"quantizers must give all of {list(MEASUREMENTS)}, got {sorted(value)}")
        out = [value.get(m, 0.0) for m in MEASUREMENTS]
    else:
        out = list(value)
        if len(out) != 4:
            raise DimensionError(f"{what} must have one entry per measurement (4), got {len(out)}")
    return [conv(v) for v in out] if conv is not None else out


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
        from synth.lti.aliasing import filter_outputs

        return filter_outputs(_truck(params.base, active), params.filt, MEASUREMENTS)
    from synth.benchmark.truck import truck_model

    return truck_model(params, active=active, dof=10)


def _delays(params: Any, v: float) -> tuple[float, float]:
    """Delays of the rear and trailer axles behind the front one, s."""
    from synth.benchmark.road import axle_delays

    tau = np.atleast_1d(np.asarray(axle_delays(params, v), dtype=float))
    if tau.size == 3:  # (0, τ_r, τ_t)
        tau = tau[1:]
    return float(tau[0]), float(tau[1])


@functools.lru_cache(maxsize=4)
def _weights() -> tuple[control.StateSpace, control.StateSpace]:
    from synth.benchmark.comfort import horizontal_weight, vertical_weight

    return control.ss(vertical_weight()), control.ss(horizontal_weight())


def _limits(params: Any) -> dict[str, tuple[float, float]]:
    from synth.benchmark.limits import deflection_limits

    lim = deflection_limits(params)
    return {d: (float(lim[d][0]), float(lim[d][1])) for d in DEFLECTIONS}


def _table7() -> dict[str, dict[str, float]]:
    """Table 7 references in W / N (``synth.benchmark.limits.ACTUATOR``)."""
    from synth.benchmark.limits import ACTUATOR

    out = {
        key: {"dissipated": 1e3 * ref.power_dissipated_kw, "supplied": 1e3 * ref.power_supplied_kw}
        for key, ref in ACTUATOR.references.items()
    }
    out["force"] = {"peak": float(ACTUATOR.peak_force)}
    return out


def _pulse_table() -> dict[str, tuple[float, float]]:
    from synth.benchmark.road import PULSES

    out = {}
    for name, p in PULSES.items():
        q = getattr(p, "q_max", None)
        ld = getattr(p, "ld_over_v", None)
        if q is None and isinstance(p, Mapping):
            q, ld = p["q_max"], p["ld_over_v"]
        out[name] = (float(q), float(ld))
    return out


def _road_psd(omega: np.ndarray, road: str, v: float) -> np.ndarray:
    from synth.benchmark.road import temporal_psd

    return np.asarray(temporal_psd(omega, road, v), dtype=float)


def _road_names() -> tuple[str, ...]:
    from synth.benchmark.road import ROAD_CLASSES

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
    from synth.lti.discretize import sampled_plant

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
    from synth.lti.discretize import hold_response

    Ts = ctrl.Ts
    if params is None or Gyu is None:
        Kd = frequency_response(ctrl.K, np.exp(1j * omega * Ts))[:, 0, :]
        return Kd * hold_response(omega, Ts, ctrl.delay_samples)[:, None]
    from synth.lti.aliasing import zoh_factor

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
    from synth.lti.aliasing import hold_gramians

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
    from synth.lti.aliasing import alias_factor

    g, sig = _alias_gramians(params, float(Ts))
    gam = alias_factor(g, omega)
    return {(sig[a], sig[b]): gam[:, k] for k, (a, b) in enumerate(g.pairs)}


def close_loop(P: control.StateSpace, K: control.StateSpace, iy: Sequence[int]) -> control.StateSpace:
    """Continuous closed loop of ``P`` (inputs ``[w..., u]``) with ``u = K y``, ``y = P[iy]``.

    Positive feedback, as :meth:`control.StateSpace.lft`; written out because the loop is scalar and
    python-control's rank test of the well-posedness matrix fails for the large gains of physical
    units (N per m).  Outputs: all outputs of ``P``; inputs: the road inputs.
    """
    A, B, C, D = ssdata(P)
    Ak, Bk, Ck, Dk = ssdata(K)
    nw = B.shape[1] - 1
    Bw, bu = B[:, :nw], B[:, nw:]
    Cy, Dyw, dyu = C[iy], D[iy, :nw], D[iy, nw:]
    den = 1.0 - float((Dk @ dyu)[0, 0])
    if abs(den) < 1e-9:
        raise ParameterError(f"closed loop is not well posed: 1 - D_K D_yu = {den:.3g} (must be nonzero)")
    # u = Fx x + Fc xc + Fw w
    Fx, Fc, Fw = Dk @ Cy / den, Ck / den, Dk @ Dyw / den
    # y = Cy x + Dyw w + dyu u
    Yx, Yc, Yw = Cy + dyu @ Fx, dyu @ Fc, Dyw + dyu @ Fw
    Acl = np.block([[A + bu @ Fx, bu @ Fc], [Bk @ Yx, Ak + Bk @ Yc]])
    Bcl = np.vstack([Bw + bu @ Fw, Bk @ Yw])
    Du = D[:, nw:]
    Ccl = np.hstack([C + Du @ Fx, Du @ Fc])
    Dcl = D[:, :nw] + Du @ Fw
    return control.ss(Acl, Bcl, Ccl, Dcl, inputs=list(P.input_labels)[:nw], outputs=list(P.output_labels))


def _closed_loop_poles(params: Any, ctrl: _Controller) -> np.ndarray:
    """Continuous-time closed-loop poles (for the discrete form: ln(z)/Ts of the sampled loop)."""
    G = _truck(params, ctrl.K is not None)
    if ctrl.K is None:
        return np.linalg.eigvals(np.asarray(G.A, dtype=float))
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    if ctrl.Ts is None:
        cl = close_loop(G, ctrl.K, iy)
        return np.linalg.eigvals(np.asarray(cl.A, dtype=float))
    T = loop_matrix(sampled_loop(G, ctrl.Ts, y=iy, delay_samples=ctrl.delay_samples), ctrl.K)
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
    # drop points that (nearly) coincide with the grid: Simpson needs strictly increasing abscissae
    j = np.clip(np.searchsorted(omega, pts), 1, omega.size - 1)
    gap = np.minimum(np.abs(pts - omega[j - 1]), np.abs(omega[j] - pts))
    return pts[gap > 1e-6 * pts]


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
    Wv, Wh = _weights()
    wv = frequency_response(Wv, 1j * omega)[:, 0, 0]
    wh = frequency_response(Wh, 1j * omega)[:, 0, 0]
    road: dict[str, np.ndarray] = {}
    noise: dict[str, np.ndarray] = {}
    for name, out, wgt in _STOCHASTIC_SIGNALS:
        i = names.index(out)
        f = 1.0 if wgt is None else (wv if wgt == "v" else wh)
        road[name] = Zr[:, i] * f
        noise[name] = Zn[:, i, :] * (f if wgt is None else f[:, None])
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
    integral ``∫ Φ I dω = ∫ Σ_m (Φ I)(θ + m ω_s) dθ`` is the same Simpson quadrature as below
    ``Ω``, with the sharp features resolved.
    """
    from synth.lti.aliasing import alias_sum, zoh_factor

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
    Wv, Wh = _weights()
    wv = frequency_response(Wv, 1j * nu)[:, 0, 0]
    wh = frequency_response(Wh, 1j * nu)[:, 0, 0]
    F0: dict[str, np.ndarray] = {}
    Gh: dict[str, np.ndarray] = {}
    for name, out, wgt in _STOCHASTIC_SIGNALS:
        i = names.index(out)
        f = 1.0 if wgt is None else (wv if wgt == "v" else wh)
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
    # road: only over its band ω ≥ 0.1 v (the PSD jumps there; Simpson must not straddle it)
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


# ------------------------------------------------------------------------------ time domain
_PULSE_SIGNALS: tuple[str, ...] = (
    *DEFLECTIONS,
    "acc_cabin",
    "acc_driver",
    "acc_cabin_pitch",
    "acc_trailer",
    "rate_susp_rear",
    "force_actuator",
    *MEASUREMENTS,
)
_DT_MAX = 5e-4  # fine-grid step, s (≤ ld/v / 100 for the short pulses)
_SETTLE_DECADES = 3.0  # simulate until the slowest mode has decayed by 10^3 ...
_SETTLE_MIN, _SETTLE_MAX = 2.0, 30.0  # ... but at least / at most this long after the last axle
_DECAY_TOL = 0.01  # last 10 % of the horizon must stay within 1 % of each peak


def _with_weights(P: control.StateSpace, outs: Sequence[str], W: control.StateSpace) -> control.StateSpace:
    """`P` with outputs restricted to the pulse signals and `W`-weighted copies of `outs` appended."""
    names = list(P.output_labels)
    A, B, C, D = ssdata(P)
    Aw, Bw, Cw, Dw = ssdata(W)
    keep = [names.index(s) for s in _PULSE_SIGNALS]
    n, nw, k = A.shape[0], Aw.shape[0], len(outs)
    At = np.zeros((n + nw * k, n + nw * k))
    At[:n, :n] = A
    Bt = np.vstack([B, np.zeros((nw * k, B.shape[1]))])
    Ct = np.zeros((len(keep) + k, n + nw * k))
    Ct[: len(keep), :n] = C[keep]
    Dt = np.vstack([D[keep], np.zeros((k, D.shape[1]))])
    for j, o in enumerate(outs):
        i = names.index(o)
        s = slice(n + j * nw, n + (j + 1) * nw)
        At[s, :n] = Bw @ C[i : i + 1]
        At[s, s] = Aw
        Bt[s] = Bw @ D[i : i + 1]
        Ct[len(keep) + j, :n] = (Dw @ C[i : i + 1])[0]
        Ct[len(keep) + j, s] = Cw[0]
        Dt[len(keep) + j] = (Dw @ D[i : i + 1])[0]
    return control.ss(
        At, Bt, Ct, Dt,
        inputs=list(P.input_labels), outputs=[*_PULSE_SIGNALS, *(o + "_w" for o in outs)],
    )


def _pulse_grid(ld_over_v: float, tau_t: float, poles: np.ndarray, Ts: float | None, extend: int) -> tuple[float, int, int]:
    """Fine step, number of fine steps, substeps per sample (1 for continuous)."""
    dt = min(_DT_MAX, ld_over_v / 100.0)
    sub = 1
    if Ts is not None:
        sub = max(1, int(math.ceil(Ts / dt - 1e-9)))
        dt = Ts / sub
    sigma = float(np.min(-poles.real)) if poles.size else 1.0
    settle = min(max(_SETTLE_DECADES * math.log(10.0) / max(sigma, 1e-12), _SETTLE_MIN), _SETTLE_MAX)
    horizon = (tau_t + 3.0 * ld_over_v + settle) * (2**extend)
    n = int(math.ceil(horizon / dt))
    n += (-n) % sub
    return dt, n, sub


def _road_inputs(t: np.ndarray, q_max: float, ld_over_v: float, tau_r: float, tau_t: float) -> np.ndarray:
    from synth.benchmark.road import pulse_inputs

    return pulse_inputs(t, q_max, ld_over_v, (tau_r, tau_t))


def _decayed(y: np.ndarray) -> bool:
    tail = y[int(0.9 * y.shape[0]) :]
    pk = np.max(np.abs(y), axis=0)
    return bool(np.all(np.max(np.abs(tail), axis=0) <= _DECAY_TOL * pk + 1e-15))


@functools.lru_cache(maxsize=64)
def _open_loop_road_response(params: Any, v: float, pulse: str, dt: float, n: int) -> np.ndarray:
    """Active truck (with weights) response to the pulse with u = 0 on the fine grid (cached)."""
    P = _with_weights(_truck(params, True), ("acc_cabin", "acc_driver"), _weights()[0])
    q_max, ld = _pulse_table()[pulse]
    tau_r, tau_t = _delays(params, v)
    t = np.arange(n) * dt
    w = _road_inputs(t, q_max, ld, tau_r, tau_t)
    Pw = control.ss(P.A, np.asarray(P.B)[:, :3], P.C, np.asarray(P.D)[:, :3])
    return simulate_lti(Pw, t, w)


def _simulate_pulse(
    params: Any, v: float, pulse: str, ctrl: _Controller, poles: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Time series of the pulse response and info (decay, clipping)."""
    q_max, ld = _pulse_table()[pulse]
    tau_r, tau_t = _delays(params, v)
    Wv = _weights()[0]
    info: dict[str, Any] = {"clipped": None, "decayed": True}
    for extend in range(3):
        dt, n, sub = _pulse_grid(ld, tau_t, poles, ctrl.Ts, extend)
        t = np.arange(n) * dt
        if ctrl.K is None:
            P = _with_weights(_truck(params, False), ("acc_cabin", "acc_driver"), Wv)
            Pw = control.ss(P.A, np.asarray(P.B)[:, :3], P.C, np.asarray(P.D)[:, :3])
            y = simulate_lti(Pw, t, _road_inputs(t, q_max, ld, tau_r, tau_t))
            names = list(P.output_labels)
            force = -params.b_sr * y[:, names.index("rate_susp_rear")]
        elif ctrl.Ts is None:
            P = _with_weights(_truck(params, True), ("acc_cabin", "acc_driver"), Wv)
            names = list(P.output_labels)
            cl = close_loop(P, ctrl.K, [names.index(m) for m in MEASUREMENTS])
            y = simulate_lti(cl, t, _road_inputs(t, q_max, ld, tau_r, tau_t))
            force = y[:, names.index("force_actuator")]
        else:
            P = _with_weights(_truck(params, True), ("acc_cabin", "acc_driver"), Wv)
            names = list(P.output_labels)
            yr = _open_loop_road_response(params, v, pulse, dt, n)
            res = simulate_sampled_data(
                P, ctrl.K, np.zeros((n, 3)), sub, delay_samples=ctrl.delay_samples,
                quantizers=ctrl.quantizers, y_road=yr,
            )
            y = res.y
            force = res.u
            info["clipped"] = res.n_clipped
            info["n_samples"] = res.y_sampled.shape[0]
        if _decayed(y[:, : len(DEFLECTIONS)]):
            break
    else:
        info["decayed"] = False
    series = {name: y[:, names.index(name)] for name in names}
    series["force_actuator"] = force
    series["t"] = t
    return series, info


def _pulse_values(series: dict[str, np.ndarray], *, held_force: bool = False) -> dict[str, float]:
    """Peak figures of one pulse response.

    `held_force`: the force is a zero-order-hold staircase (digital controller); its peak is then
    its largest sample, and so is the power's: the parabolic refinement of :func:`peak` assumes a
    smooth extremum and overshoots a jump (by 1/8 of the jump: 109.7 kN for a 97.5 kN staircase).
    """
    out: dict[str, float] = {}
    for d in DEFLECTIONS:
        out[f"peak_{d}_ext"] = peak(series[d], upper=True)
        out[f"peak_{d}_comp"] = peak(series[d], upper=False)
    F = series["force_actuator"]
    p = F * series["rate_susp_rear"]
    if held_force:
        out["peak_force_actuator"] = float(np.max(np.abs(F)))
        out["peak_power_supplied"] = max(0.0, float(np.max(p)))
        out["peak_power_dissipated"] = max(0.0, -float(np.min(p)))
    else:
        out["peak_force_actuator"] = max(peak(F), -peak(F, upper=False))
        out["peak_power_supplied"] = max(0.0, peak(p))
        out["peak_power_dissipated"] = max(0.0, -peak(p, upper=False))
    for s in ("acc_cabin", "acc_cabin_w", "acc_driver_w", "acc_cabin_pitch", "acc_trailer"):
        x = series[s]
        out[f"peak_{s}"] = max(peak(x), -peak(x, upper=False))
    dt = float(series["t"][1] - series["t"][0])
    out["vdv_acc_cabin_w"] = float((np.sum(series["acc_cabin_w"] ** 4) * dt) ** 0.25)
    return out


# ------------------------------------------------------------------------------ passive (cached)
_PASSIVE = _Controller(None, None, 0, None, np.zeros(4), _OMEGA_MAX)


@functools.lru_cache(maxsize=64)
def _passive_stochastic(params: Any, v: float, road: str) -> dict[str, Any]:
    poles = _closed_loop_poles(params, _PASSIVE)
    return _stochastic_values(params, v, road, _PASSIVE, _spectral(params, v, _PASSIVE, poles))


@functools.lru_cache(maxsize=64)
def _passive_pulse(params: Any, v: float, pulse: str, Ts: float | None = None) -> tuple[dict[str, float], bool]:
    """Peak figures of the passive truck on one pulse, simulated on the fine grid a form with sample
    time `Ts` is simulated on (``None``: the continuous forms' grid).

    The effective limit of a variable is the larger of its printed limit and the passive truck's own
    peak (docs/benchmark.md §4); a peak set before any controller can act (the front tire on the tiny
    pulse) is then compared like with like: the passive and the controlled responses share the road's
    interpolation on the fine grid, so the O(dt²) error of that interpolation (2e-6 of the tiny-pulse
    front-tire peak between the continuous and the sampled-data grids) cannot decide the verdict.
    """
    poles = _closed_loop_poles(params, _PASSIVE)
    series, info = _simulate_pulse(params, v, pulse, dataclasses.replace(_PASSIVE, Ts=Ts), poles)
    return _pulse_values(series), bool(info["decayed"])


def _iso_boundaries() -> dict[str, tuple[float, float]]:
    """(8 h, 1 h) FDP boundary in the band where the Table 4 weight is 1 (Table 3, synth.benchmark.comfort)."""
    from synth.benchmark.comfort import fatigue_boundary

    return {
        axis: (float(fatigue_boundary(f, 8, axis)), float(fatigue_boundary(f, 1, axis)))
        for axis, f in (("vertical", 4.0), ("horizontal", 2.0))
    }


def _stochastic_figures(
    sc: Scenario, d: dict[str, Any], p: dict[str, Any], limits: dict[str, tuple[float, float]],
    max_exceedance: float, force_limit: float,
) -> list[Figure]:
    figs: list[Figure] = []
    for name in (
        "acc_cabin_w", "acc_driver_w", "acc_cabin", "acc_cabin_pitch", "acc_trailer_w",
        "acc_trailer_x_w", "acc_trailer_pitch",
    ):
        figs.append(_make_figure(f"rms_{name}", sc, d[name], _unit(name), "rms", passive_value=p[name]))
    iso = _iso_boundaries()
    for name in ("acc_cabin_w", "acc_driver_w"):
        figs.append(
            _make_figure(
                f"exposure_{name.removesuffix('_w')}", sc, iso_exposure_hours(d[name], *iso["vertical"]),
                "h", "exposure", passive_value=iso_exposure_hours(p[name], *iso["vertical"]),
                larger_is_better=True,
            )
        )
    for name in DEFLECTIONS:
        figs.append(_make_figure(f"rms_{name}", sc, d[name], "m", "rms", passive_value=p[name]))
        lo, hi = limits[name]
        pd, pp = exceedance_probability(d[name], lo, hi), exceedance_probability(p[name], lo, hi)
        figs.append(
            _make_figure(
                f"prob_{name}", sc, pd, "1", "probability", limit=max(max_exceedance, pp),
                printed_limit=max_exceedance, passive_value=pp,
            )
        )
    for name in ("rate_susp_rear", "force_tire_rear", "force_actuator"):
        figs.append(_make_figure(f"rms_{name}", sc, d[name], _unit(name), "rms", passive_value=p[name]))
    pf = exceedance_probability(d["force_actuator"], -force_limit, force_limit)
    pfp = exceedance_probability(p["force_actuator"], -force_limit, force_limit)
    figs.append(
        _make_figure(
            "prob_force_actuator", sc, pf, "1", "probability", limit=max(max_exceedance, pfp),
            printed_limit=max_exceedance, passive_value=pfp,
        )
    )
    t7 = _table7()
    ref = t7[sc.road] if sc.road in t7 else None
    for what in ("dissipated", "supplied"):
        lim = printed = None
        if ref is not None:
            printed = ref[what]
            # Table 7 prints "≈0" supplied power on the motorway; an exact 0 would fail any actuator
            # that ever does work, so the (larger) minor-road reference is used as the effective limit
            lim = printed if printed > 0 else t7["minor"][what]
        figs.append(
            _make_figure(
                f"power_{what}", sc, getattr(d["power"], what), "W", "power", limit=lim,
                printed_limit=printed, passive_value=getattr(p["power"], what),
            )
        )
    return figs


def _pulse_figures(
    sc: Scenario, d: dict[str, float], p: dict[str, float], limits: dict[str, tuple[float, float]],
    force_limit: float, info: dict[str, Any],
) -> list[Figure]:
    from synth.benchmark.limits import effective_limits

    figs: list[Figure] = []
    eff = effective_limits(
        limits, {n: (p[f"peak_{n}_comp"], p[f"peak_{n}_ext"]) for n in DEFLECTIONS}
    )
    for name in DEFLECTIONS:
        lo, hi = limits[name]
        ext, comp = f"peak_{name}_ext", f"peak_{name}_comp"
        figs.append(
            _make_figure(ext, sc, d[ext], "m", "peak", limit=eff[name][1], printed_limit=hi, passive_value=p[ext])
        )
        figs.append(
            _make_figure(
                comp, sc, d[comp], "m", "peak", limit=eff[name][0], printed_limit=lo, bound="lower",
                passive_value=p[comp],
            )
        )
    figs.append(
        _make_figure(
            "peak_force_actuator", sc, d["peak_force_actuator"], "N", "peak", limit=force_limit,
            passive_value=p["peak_force_actuator"],
        )
    )
    t7 = _table7()["pulse"]
    for what in ("dissipated", "supplied"):
        key = f"peak_power_{what}"
        figs.append(_make_figure(key, sc, d[key], "W", "power", limit=t7[what], passive_value=p[key]))
    for s in ("acc_cabin", "acc_cabin_w", "acc_driver_w", "acc_cabin_pitch", "acc_trailer"):
        key = f"peak_{s}"
        figs.append(_make_figure(key, sc, d[key], _unit(s.removesuffix("_w")), "peak", passive_value=p[key]))
    figs.append(
        _make_figure("vdv_acc_cabin_w", sc, d["vdv_acc_cabin_w"], "m/s^1.75", "vdv", passive_value=p["vdv_acc_cabin_w"])
    )
    if info.get("clipped") is not None:
        for m, c in zip(MEASUREMENTS, info["clipped"]):
            if c is not None:
                figs.append(_make_figure(f"clipped_{m}", sc, c / info["n_samples"], "1", "clipping"))
    return figs


def _check_names(values: Sequence[str], known: Sequence[str], what: str) -> tuple[str, ...]:
    if isinstance(values, str):
        values = (values,)
    values = tuple(values)
    for x in values:
        if x not in known:
            raise ParameterError(f"unknown {what} {x!r}; {what}s are {list(known)}")
    return values


def evaluate(
    controller: control.StateSpace | control.TransferFunction | None,
    *,
    loads: Sequence[float] = (1.0, 0.0),
    v: float = 25.0,
    roads: Sequence[str] = _ROAD_NAMES,
    pulses: Sequence[str] = _PULSE_NAMES,
    noise: Mapping[str, float] | Sequence[float] | None = None,
    quantizers: Mapping[str, Callable[[Any], Any]] | Sequence[Callable[[Any], Any]] | None = None,
    delay_samples: int = 1,
    params_factors: Mapping[str, float] | None = None,
    noise_band: float = _OMEGA_MAX,
    max_exceedance: float = DEFAULT_MAX_EXCEEDANCE,
    anti_alias: Any = None,
) -> Evaluation:
    """Evaluate a controller (or the passive truck) against every limit of the benchmark.

    Parameters
    ----------
    controller : control.StateSpace, control.TransferFunction or None
        ``u = K y`` from :data:`MEASUREMENTS` (4 inputs, in that order or labelled with those names)
        to the force ``u`` [N].  Continuous (``dt = 0``), discrete (``dt = Ts``: run with a ZOH,
        `delay_samples` of computation delay and `quantizers`), or None for the passive truck.
    loads : sequence of float
        Trailer load fractions in [0, 1].
    v : float
        Forward speed, m/s (> 0).
    roads : sequence of str
        Stochastic road classes (``"minor"``, ``"motorway"``).
    pulses : sequence of str
        Rounded pulses of Table 2, at their Table 2 amplitudes.
    noise : mapping or sequence of float, optional
        Two-sided white measurement-noise intensities ``N_i`` [unit² s] per measurement, white over
        ``|ω| ≤ noise_band`` (variance ``N_i · noise_band / π``).  Enter the RMS figures only.  For a
        discrete controller the sampler folds the band into its Nyquist band; when `noise` is None
        and the `quantizers` have a ``noise_variance``, that variance is used per sample.
    quantizers : mapping or sequence of callables, optional
        Measurement converters (e.g. :class:`synth.realize.quantize.Quantizer`) used by the sampled-data
        pulse simulation of a discrete controller.
    delay_samples : int
        Computation delay of a discrete controller, samples.
    params_factors : mapping, optional
        Relative parameter changes, :meth:`TruckParameters.perturbed` (applied to the design and
        to its passive reference alike).
    anti_alias : synth.lti.aliasing.AntiAliasFilter, optional
        Analog anti-alias filter in front of every measurement (in series with the truck's
        measurement outputs, phase lag included) for the controlled truck, any form; the passive
        reference has no controller and is unchanged.  Default: none (the benchmark as specified).
    noise_band : float
        Band of the white measurement noise, rad/s (default π/0.002 s, as
        :func:`synth.realize.quantize.noise_intensity`).
    max_exceedance : float
        Allowed probability of a stochastic deflection (or the force) exceeding its limit
        (default ``2(1 - Φ(3))`` = 0.0027, a 3σ limit).
    Returns
    -------
    Evaluation

    Raises
    ------
    ParameterError
        Unknown road or pulse, load outside [0, 1], non-positive speed, bad noise or delay.
    DimensionError
        A controller that does not map 4 measurements to 1 force.
    UnstableError
        The closed loop is unstable at one of the loads.
    """
    from synth.benchmark.params import TruckParameters

    if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0):
        raise ParameterError(f"speed v must be a positive finite number in m/s, got {v!r}")
    v = float(v)
    roads = _check_names(roads, _road_names(), "road")
    pulses = _check_names(pulses, tuple(_pulse_table()), "pulse")
    loads_t = tuple(loads) if not isinstance(loads, (int, float)) else (loads,)
    for L in loads_t:
        if not (isinstance(L, (int, float, np.floating)) and 0.0 <= float(L) <= 1.0):
            raise ParameterError(f"load fraction must be in [0, 1], got {L!r}")
    if not 0.0 < max_exceedance < 1.0:
        raise ParameterError(f"max_exceedance must be a probability in (0, 1), got {max_exceedance}")
    ctrl = _as_controller(
        controller, noise=noise, quantizers=quantizers, delay_samples=delay_samples, noise_band=noise_band
    )
    if ctrl.Ts is not None and noise is None and ctrl.quantizers is not None:
        var = [getattr(q, "noise_variance", 0.0) for q in ctrl.quantizers]
        ctrl = dataclasses.replace(ctrl, noise=np.asarray(var, dtype=float) * math.pi / ctrl.noise_band)
    force_limit = _table7()["force"]["peak"]
    figures: list[Figure] = []
    warnings: list[str] = []
    for L in loads_t:
        L = float(L)
        params = TruckParameters.at_load(L)
        if params_factors:
            params = params.perturbed(**dict(params_factors))
        limits = _limits(params)
        pa = params if anti_alias is None else _AntiAliased(params, _as_filter(anti_alias))
        poles = _check_stable(pa, ctrl, L) if ctrl.K is not None else None
        sp = _spectral(pa, v, ctrl, poles) if ctrl.K is not None else None
        for road in roads:
            sc = Scenario(L, v, road=road)
            p = _passive_stochastic(params, v, road)
            d = p if sp is None else _stochastic_values(pa, v, road, ctrl, sp)
            figures += _stochastic_figures(sc, d, p, limits, max_exceedance, force_limit)
        for pulse in pulses:
            sc = Scenario(L, v, pulse=pulse)
            p, p_decayed = _passive_pulse(params, v, pulse, ctrl.Ts if ctrl.K is not None else None)
            if not p_decayed:
                warnings.append(f"{sc.label()}: passive response has not decayed at the end of the horizon")
            info: dict[str, Any] = {}
            if ctrl.K is None:
                d = p
            else:
                series, info = _simulate_pulse(pa, v, pulse, ctrl, poles)
                d = _pulse_values(series, held_force=ctrl.Ts is not None)
                if not info["decayed"]:
                    warnings.append(f"{sc.label()}: response has not decayed at the end of the horizon")
                if info.get("clipped"):
                    for m, c in zip(MEASUREMENTS, info["clipped"]):
                        if c:
                            warnings.append(f"{sc.label()}: measurement {m} clipped in {c} samples")
            figures += _pulse_figures(sc, d, p, limits, force_limit, info)
    return Evaluation(figures=tuple(figures), form=ctrl.form, warnings=tuple(warnings))


def evaluate_forms(
    forms: Mapping[str, control.StateSpace | None], **kwargs: Any
) -> dict[str, Evaluation]:
    """:func:`evaluate` for several controller forms (e.g. full, reduced, discrete) at once.

    The passive reference is computed once and shared (it is cached).  Keyword arguments are those
    of :func:`evaluate`; `quantizers` and `delay_samples` only act on discrete forms.

    Returns
    -------
    dict of str to Evaluation
        In the order of `forms`.
    """
    return {name: evaluate(K, **kwargs) for name, K in forms.items()}
