"""The limit problem: :class:`LimitProblem` (load, speed, road, pulses, k·σ, force limit, converter
ranges and noise, optional digital sample time) and the signal sets and design margins of the limit.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate import DEFLECTIONS, MEASUREMENTS
from synth.benchmark.params import TruckParameters
from synth.benchmark.plant import noise_sigmas
from synth.benchmark.road import ROAD_CLASSES
from synth.benchmark.spec import (
    benchmark_spec,
    measurement_quantizers,
    NYQUIST_BAND,
    PEAK_FORCE,
    sample_time as _ts_min,
)
from synth.exceptions import DimensionError, ParameterError, SignalError
from synth.realize.quantize import measurement_noise_intensities


#: Signals whose peak is bounded on every pulse (8 deflections and the actuator force).
PEAK_SIGNALS: tuple[str, ...] = (*DEFLECTIONS, "force_actuator")

#: Signals with a k·σ bound on the stochastic road (docs/benchmark.md §7: suspensions and tires).
STOCHASTIC_SIGNALS: tuple[str, ...] = tuple(s for s in DEFLECTIONS if not s.startswith("defl_cabin"))

_PULSES: tuple[str, ...] = ("tiny", "small", "medium", "large", "huge")
#: largest scaled coefficient norm ‖θ̃‖₂ the limit may use (a constraint of the SOCP; reaching it is reported)
COEF_NORM_MAX = 1e5
#: the design tightens the stochastic bounds and the pulse force bound by this fraction, so that the independent verification on finer
#: time and frequency grids (tolerance 1 %) holds: without it the 20-pole design verified at 1.021
#: (force on the tiny pulse) and 1.028 (a k-sigma bound)
DESIGN_MARGIN = 0.025
#: the design tightens a printed deflection limit on the pulses by this fraction: the cutting planes
#: hold the stored grid to 1e-4 of the limit, and the evaluation's finer grid and longer horizon
#: found 1.0012 x the limit (the evaluation has no pass tolerance)
PEAK_MARGIN = 0.002
_OMEGA_NOISE = NYQUIST_BAND  # Nyquist band of the fastest eq. 4 sampling, rad/s (synth.benchmark.spec)
_OMEGA_NOISE_LOW = 1e-3  # rad/s: the noise is integrated from here (plus the flat rectangle below), as in synth.benchmark.evaluate


def _default_noise() -> tuple[float, ...]:
    inten = measurement_noise_intensities(measurement_quantizers(), benchmark_spec().sample_time.ts_base)
    return tuple(float(inten[m]) for m in MEASUREMENTS)


def _default_ranges() -> tuple[float, ...]:
    half = {r.name: r.half_range for r in benchmark_spec().measurement_ranges}
    return tuple(float(half[m]) for m in MEASUREMENTS)


# =============================================================================================
# problem
# =============================================================================================
@dataclass(frozen=True)
class LimitProblem:
    """The specification a limit of performance is computed for.

    Attributes
    ----------
    load : float
        Trailer load fraction in [0, 1].
    v : float
        Forward speed, m/s.
    road : str
        Table 1 road class of the objective and the stochastic bounds (``"minor"``, ``"motorway"``).
    pulses : tuple of str
        Table 2 pulses (at their amplitudes) whose peaks are bounded; ``()`` for none.
    noise : tuple of float
        Two-sided white measurement-noise intensities ``N_i`` [unit² s] of y1..y4, white over
        ``|ω| ≤ noise_band`` (default: 12-bit quantization of ±0.15 m, ±250 m/s², variance LSB²/12
        spread to π/0.002 s, :func:`synth.realize.quantize.noise_intensity`).
    noise_band : float
        Band of the measurement noise, rad/s.
    k_sigma : float or None
        ``k σ ≤ min(upper, -lower)`` for each of :data:`STOCHASTIC_SIGNALS` (None: no such bound).
        Where the passive truck itself exceeds the bound, its own σ is the effective bound (the
        effective-limit rule of docs/benchmark.md §4, as in :func:`synth.benchmark.evaluate.evaluate`).
    rms_bounds : mapping of str to float
        Explicit RMS bounds (road + noise) on truck outputs, e.g. ``{"force_actuator": 26e3}``;
        they replace the k·σ rule for the signals they name.
    force_limit : float
        Peak actuator force on the pulses, N (Table 7: 100 kN).
    noise_force_rms : float or None
        Bound on the RMS of the force driven by the measurement noise alone, N (None: no bound).
    factors : tuple of (str, float)
        Relative parameter factors, :meth:`synth.benchmark.params.TruckParameters.perturbed`.
    ranges : tuple of float
        Half-ranges of y1..y4 (only scale the coefficients; the noise is given by `noise`).
    road_filter : control.StateSpace or None
        Replace the Table 1 PSD by a rational shaping filter ``F`` (white → front road height,
        ``|F|² = π Φ``); then the grid starts at `omega_min` instead of 0.1 v (used for the
        comparison with the full-information H2 bound).
    pade_order : int or None
        Replace the exact delays by Padé approximations of this order (None: exact ``e^{-jωτ}``).
    omega_min : float or None
        Lower end of the frequency grid, rad/s (default 0.1 v, eq. 2 (docs/benchmark.md) for Table 1 roads).
    sample_time : float or None
        Digital implementation (None: the limit over continuous controllers).  The Youla design
        is then one of the sampled loop (:mod:`synth.benchmark.limit` ("Digital limit")): ZOH at ``Ts``,
        `delay_samples` of computation delay, a discrete ``Q(z)``; the attaining ``K(Q)`` is a
        discrete controller, verified by the sampled-data evaluation.  Use :meth:`digital` to also
        move the noise to the Nyquist band of ``Ts`` and bound the sensitivity.
    delay_samples : int
        Computation delay of the digital controller, samples (docs/benchmark.md §5: one).
    max_sensitivity : float or None
        Bound ``M`` on the input sensitivity ``|1/(1 - K(jω) G_yu(jω))|`` of the loop broken at the
        actuator, on a log grid up to the Nyquist frequency (digital) or 2000 rad/s: a disk margin
        ``1/M`` (M = 2: gain margin [0.67, 2], phase margin 29°).  The Youla design is nominal and
        otherwise free to be arbitrarily fragile; this keeps the attaining controller realizable
        (the Padé delay, Tustin warping and reduction are all perturbations of the loop).  The
        constraint is affine in Q: ``S_Q = S_0 (1 + Q H_yv)``.  None: no bound.
    anti_alias : synth.lti.aliasing.AntiAliasFilter or None
        Analog anti-alias filter in front of every measurement, in series with the truck's
        measurement outputs in the design model and in the verifying evaluation (default none).
    """

    load: float = 1.0
    v: float = 25.0
    road: str = "minor"
    pulses: tuple[str, ...] = _PULSES
    noise: tuple[float, ...] = field(default_factory=_default_noise)
    noise_band: float = _OMEGA_NOISE
    k_sigma: float | None = 3.0
    rms_bounds: tuple[tuple[str, float], ...] = ()
    force_limit: float = PEAK_FORCE
    noise_force_rms: float | None = 1e3
    factors: tuple[tuple[str, float], ...] = ()
    ranges: tuple[float, ...] = field(default_factory=_default_ranges)
    road_filter: Any = None
    pade_order: int | None = None
    omega_min: float | None = None
    sample_time: float | None = None
    delay_samples: int = 1
    max_sensitivity: float | None = None
    anti_alias: Any = None

    def __post_init__(self) -> None:
        if not (isinstance(self.load, (int, float)) and 0.0 <= float(self.load) <= 1.0):
            raise ParameterError(f"load fraction must be in [0, 1], got {self.load!r}")
        if not (isinstance(self.v, (int, float)) and math.isfinite(self.v) and self.v > 0):
            raise ParameterError(f"speed v must be a positive finite number in m/s, got {self.v!r}")
        if self.road_filter is None and self.road not in ROAD_CLASSES:
            raise ParameterError(f"unknown road {self.road!r}; roads are {list(ROAD_CLASSES)}")
        object.__setattr__(self, "pulses", tuple(self.pulses))
        for p in self.pulses:
            if p not in _PULSES:
                raise ParameterError(f"unknown pulse {p!r}; pulses are {list(_PULSES)}")
        noise = tuple(float(x) for x in self.noise)
        if len(noise) != 4:
            raise DimensionError(f"noise must give one intensity per measurement (4), got {len(noise)}")
        if not all(math.isfinite(x) and x >= 0 for x in noise):
            raise ParameterError(f"noise intensities must be finite and >= 0, got {list(noise)}")
        object.__setattr__(self, "noise", noise)
        if not (math.isfinite(self.noise_band) and self.noise_band > 0):
            raise ParameterError(f"noise_band must be a positive frequency in rad/s, got {self.noise_band}")
        if self.k_sigma is not None and not (math.isfinite(self.k_sigma) and self.k_sigma > 0):
            raise ParameterError(f"k_sigma must be positive or None, got {self.k_sigma}")
        rb = tuple(dict(self.rms_bounds).items()) if isinstance(self.rms_bounds, Mapping) else tuple(
            (str(a), float(b)) for a, b in self.rms_bounds
        )
        for name, b in rb:
            if name not in (*DEFLECTIONS, "force_actuator", "rate_susp_rear"):
                raise SignalError(
                    f"rms_bounds names {name!r}; bounded signals are {[*DEFLECTIONS, 'force_actuator', 'rate_susp_rear']}"
                )
            if not (math.isfinite(b) and b > 0):
                raise ParameterError(f"rms bound of {name!r} must be positive, got {b}")
        object.__setattr__(self, "rms_bounds", tuple((a, float(b)) for a, b in rb))
        if not (math.isfinite(self.force_limit) and self.force_limit > 0):
            raise ParameterError(f"force_limit must be a positive force in N, got {self.force_limit}")
        if self.noise_force_rms is not None and not (
            math.isfinite(self.noise_force_rms) and self.noise_force_rms > 0
        ):
            raise ParameterError(f"noise_force_rms must be a positive force in N or None, got {self.noise_force_rms}")
        fac = dict(self.factors) if isinstance(self.factors, Mapping) else dict(tuple(x) for x in self.factors)
        object.__setattr__(self, "factors", tuple(sorted((str(k), float(x)) for k, x in fac.items())))
        rng = tuple(float(x) for x in self.ranges)
        if len(rng) != 4 or not all(x > 0 for x in rng):
            raise ParameterError(f"ranges must be 4 positive half-ranges, got {self.ranges!r}")
        object.__setattr__(self, "ranges", rng)
        if self.pade_order is not None and not (isinstance(self.pade_order, int) and 1 <= self.pade_order <= 10):
            raise ParameterError(f"pade_order must be an integer in [1, 10] or None, got {self.pade_order!r}")
        if self.omega_min is not None and not (math.isfinite(self.omega_min) and self.omega_min > 0):
            raise ParameterError(f"omega_min must be a positive frequency in rad/s, got {self.omega_min}")
        if self.sample_time is not None:

            if not (isinstance(self.sample_time, (int, float)) and math.isfinite(self.sample_time)
                    and _ts_min(0) <= self.sample_time <= 0.01):
                raise ParameterError(
                    f"sample_time must be in [{_ts_min(0)}, 0.01] s (eq. 4 (docs/benchmark.md) and its ceiling), got {self.sample_time!r}"
                )
            object.__setattr__(self, "sample_time", float(self.sample_time))
        if not (isinstance(self.delay_samples, (int, np.integer)) and 0 <= self.delay_samples <= 3):
            raise ParameterError(f"delay_samples must be an integer in [0, 3], got {self.delay_samples!r}")
        if self.max_sensitivity is not None and not (
            isinstance(self.max_sensitivity, (int, float)) and math.isfinite(self.max_sensitivity)
            and self.max_sensitivity > 1.0
        ):
            raise ParameterError(f"max_sensitivity must be a number > 1 or None, got {self.max_sensitivity!r}")
        if self.road_filter is not None:
            F = control.ss(self.road_filter)
            if F.ninputs != 1 or F.noutputs != 1 or not F.isctime(strict=True):
                raise DimensionError("road_filter must be a continuous SISO system (white noise -> front road)")
            if F.nstates and np.max(np.linalg.eigvals(np.asarray(F.A)).real) >= 0:
                raise ParameterError("road_filter must be stable")
            object.__setattr__(self, "road_filter", F)

    @classmethod
    def from_config(cls, cfg: Any, *, load: float | None = None, **overrides: Any) -> LimitProblem:
        """The limit problem of a :class:`synth.benchmark.config.DesignConfig`.

        Truck load and factors, speed, road class, pulses (``evaluation.pulses``), noise
        (``noise.bits``, ``noise.ranges``) are taken from `cfg`; `load` overrides
        ``truck.load``; other keyword arguments override fields. The noise is the true
        12-bit quantization noise: ``noise.scale`` regularizes the LMI design plant only.
        """

        sig = noise_sigmas(cfg, design=False)
        kw: dict[str, Any] = dict(
            load=float(cfg.truck.nominal_load if load is None else load),
            v=float(cfg.speed),
            road=str(cfg.road.road_class),
            pulses=tuple(cfg.evaluation.pulses),
            noise=tuple(float(sig[m]) ** 2 for m in MEASUREMENTS),
            factors=tuple(sorted(dict(cfg.truck.factors).items())),
            ranges=tuple(float(cfg.noise.ranges[m]) for m in MEASUREMENTS),
            anti_alias=cfg.discretization.anti_alias_filter(),
        )
        kw.update(overrides)
        return cls(**kw)

    def digital(self, Ts: float, *, delay_samples: int = 1, max_sensitivity: float | None = 2.0) -> LimitProblem:
        """This problem for a controller run at ``Ts`` with `delay_samples` of computation delay.

        Sets :attr:`sample_time` and :attr:`max_sensitivity`, and moves the white measurement
        noise to the Nyquist band ``π/Ts`` with the same variance per sample
        (``N' = N · noise_band · Ts / π``): a sampled quantizer's noise is white at the sampling rate.
        """
        band = math.pi / float(Ts)
        noise = tuple(float(x) * self.noise_band / band for x in self.noise)
        return dataclasses.replace(self, sample_time=float(Ts), delay_samples=int(delay_samples),
                                   noise=noise, noise_band=band, max_sensitivity=max_sensitivity)

    def params(self) -> Any:
        """The truck parameters at this load (with the factors)."""

        p = TruckParameters.at_load(float(self.load))
        return p.perturbed(**dict(self.factors)) if self.factors else p
