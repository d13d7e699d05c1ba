"""Limits of performance of the truck benchmark by a convex Youla (Q) design.

Every stabilizing LTI controller of the active truck is reached from one stabilizing nominal
controller ``K0`` (a filtered derivative of the rear suspension deflection, i.e. an emulated passive
damper) by a stable Youla parameter ``Q``:

``u = K0 y_m + v``,  ``v = Q e``,  ``e = y_m - H_yv v``,

with ``y_m = y + n`` the (noisy) measurements and ``H_yv`` the nominal closed-loop map from ``v`` to
``y_m``.  Then ``e = T_ew w + T_en n`` does not depend on ``Q`` and every closed-loop map is affine in
``Q``: ``z = (T_zw + T_zv Q T_ew) w + (T_zn + T_zv Q T_en) n``.  ``Q`` (1×4) is a finite
combination of an orthonormal Takenaka–Malmquist basis (real poles spread geometrically over
``0.3-1000`` rad/s), so the design is a second-order cone program in the coefficients:

* objective: RMS of the Table-4-weighted cabin acceleration on the stochastic road with the exact
  axle delays (``e^{-jωτ}`` on a frequency grid) plus the 12-bit measurement noise;
* k·σ of each suspension and tire deflection within its limit, and the noise-driven force RMS
  bounded (second-order cones);
* every Table 2 pulse, exact delays: the peak of every suspension, tire and cabin-mount deflection
  within its effective limit and the peak force within 100 kN (linear constraints on a time grid,
  added by cutting planes), and a decay constraint at the end of the horizon.

The attaining controller ``K(Q)`` is realized in state space (order ``n_K0 + n_H + n_Q``; the loop
holds the nominal poles twice) and verified independently by :func:`synth.benchmark.evaluate.evaluate`
(direct frequency-response solves, time simulation with exact delays over a longer horizon).
See ``docs/limit.md`` for the formulas and the evidence.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np
import scipy.linalg

from synth.exceptions import (
    DimensionError,
    InfeasibleError,
    ParameterError,
    SignalError,
    SolverError,
    UnstableError,
)

__all__ = [
    "PEAK_SIGNALS",
    "STOCHASTIC_SIGNALS",
    "LimitProblem",
    "OrthonormalBasis",
    "takenaka_malmquist",
    "laguerre",
    "nominal_controller",
    "youla_controller",
    "LimitData",
    "prepare",
    "ActiveConstraint",
    "LimitStep",
    "LimitVerification",
    "LimitRealization",
    "LimitResult",
    "solve_limit",
    "limit",
    "realize_limit",
    "full_information_h2",
]

from synth.benchmark.evaluate import DEFLECTIONS, MEASUREMENTS
from synth.benchmark.spec import NYQUIST_BAND, PEAK_FORCE
from synth.lti.plant import ssdata
from synth.lti.response import foh_matrices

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
    from synth.benchmark.spec import benchmark_spec, measurement_quantizers
    from synth.realize.quantize import measurement_noise_intensities

    inten = measurement_noise_intensities(measurement_quantizers(), benchmark_spec().sample_time.ts_base)
    return tuple(float(inten[m]) for m in MEASUREMENTS)


def _default_ranges() -> tuple[float, ...]:
    from synth.benchmark.spec import benchmark_spec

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
        is then one of the sampled loop (:mod:`synth.benchmark.limit_digital`): ZOH at ``Ts``,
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
        from synth.benchmark.road import ROAD_CLASSES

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
            from synth.benchmark.spec import sample_time as _ts_min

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
        from synth.benchmark.plant import noise_sigmas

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
        import dataclasses

        band = math.pi / float(Ts)
        noise = tuple(float(x) * self.noise_band / band for x in self.noise)
        return dataclasses.replace(self, sample_time=float(Ts), delay_samples=int(delay_samples),
                                   noise=noise, noise_band=band, max_sensitivity=max_sensitivity)

    def params(self) -> Any:
        """The truck parameters at this load (with the factors)."""
        from synth.benchmark.params import TruckParameters

        p = TruckParameters.at_load(float(self.load))
        return p.perturbed(**dict(self.factors)) if self.factors else p


# =============================================================================================
# orthonormal basis
# =============================================================================================
@dataclass(frozen=True)
class OrthonormalBasis:
    """Takenaka–Malmquist basis of real poles ``p_1..p_N`` (orthonormal in H2).

    ``φ_k(s) = √(2 p_k)/(s + p_k) · Π_{j<k} (p_j - s)/(s + p_j)``.  Repeated poles are allowed (one
    pole repeated N times is the Laguerre basis).

    Attributes
    ----------
    poles : tuple of float
        Positive real poles (the basis functions have poles at ``-p_k``), rad/s.
    """

    poles: tuple[float, ...]

    def __post_init__(self) -> None:
        p = tuple(float(x) for x in self.poles)
        if not p:
            raise ParameterError("a basis needs at least one pole, got none")
        if not all(math.isfinite(x) and x > 0 for x in p):
            raise ParameterError(f"basis poles must be positive real numbers (rad/s), got {list(p)}")
        object.__setattr__(self, "poles", p)

    @property
    def size(self) -> int:
        """Number of basis functions N."""
        return len(self.poles)

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C)`` with ``C (sI - A)^{-1} B = [φ_1 ... φ_N]ᵀ`` (all-pass cascade).

        Stage k: ``x_k' = -p_k x_k + a_k``, ``φ_k = √(2p_k) x_k``, ``a_{k+1} = -a_k + 2 p_k x_k``,
        ``a_1 = e`` (the input).  Orthonormality in H2 means ``C P Cᵀ = I`` for the
        controllability Gramian ``A P + P Aᵀ + B Bᵀ = 0``.
        """
        p = np.asarray(self.poles)
        n = p.size
        A = np.zeros((n, n))
        B = np.zeros((n, 1))
        for k in range(n):
            A[k, k] = -p[k]
            B[k, 0] = (-1.0) ** k
            for j in range(k):
                A[k, j] = (-1.0) ** (k - j - 1) * 2.0 * p[j]
        C = np.diag(np.sqrt(2.0 * p))
        return A, B, C

    def response(self, s: np.ndarray) -> np.ndarray:
        """``φ_k(s)`` at the points `s`, shape ``(len(s), N)`` (product formula)."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        p = np.asarray(self.poles)
        allpass = (p[None, :] - s[:, None]) / (s[:, None] + p[None, :])
        prefix = np.concatenate([np.ones((s.size, 1)), np.cumprod(allpass[:, :-1], axis=1)], axis=1)
        return np.sqrt(2.0 * p)[None, :] / (s[:, None] + p[None, :]) * prefix


def takenaka_malmquist(n: int, lo: float = 0.3, hi: float = 1000.0) -> OrthonormalBasis:
    """Basis of `n` real poles spread geometrically over ``[lo, hi]`` rad/s.

    Raises
    ------
    ParameterError
        For ``n < 1`` or not ``0 < lo <= hi``.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParameterError(f"basis size n must be an integer >= 1, got {n!r}")
    if not (0 < lo <= hi and math.isfinite(hi)):
        raise ParameterError(f"pole range must satisfy 0 < lo <= hi, got lo={lo}, hi={hi}")
    return OrthonormalBasis(tuple(np.geomspace(lo, hi, int(n)).tolist()) if n > 1 else (math.sqrt(lo * hi),))


def laguerre(n: int, pole: float) -> OrthonormalBasis:
    """Laguerre basis: `n` functions on one real pole ``-pole`` (rad/s)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParameterError(f"basis size n must be an integer >= 1, got {n!r}")
    return OrthonormalBasis((float(pole),) * int(n))


# =============================================================================================
# nominal controller and the Youla realization
# =============================================================================================
def nominal_controller(params: Any, *, omega_f: float = 200.0, filter_order: int = 1,
                       gain: float = 1.0) -> control.StateSpace:
    """Emulated passive damper: a filtered derivative of the rear suspension deflection.

    ``filter_order=1``: ``u = -b_sr · s ω_f/(s + ω_f) · y_defl_rear`` (feedthrough ``-b_sr ω_f``);
    ``filter_order=2``: ``u = -b_sr · s ω_f²/(s² + √2 ω_f s + ω_f²) · y_defl_rear``, strictly proper.

    Parameters
    ----------
    params : TruckParameters
        Provides the passive damping ``b_sr``.
    omega_f : float
        Corner of the derivative filter, rad/s.
    filter_order : int
        1 or 2.
    gain : float
        Fraction of the passive damping ``b_sr`` emulated (a digital loop with its delay needs less).

    Returns
    -------
    control.StateSpace
        `filter_order` states, inputs :data:`synth.benchmark.evaluate.MEASUREMENTS`, output ``u``.
    """
    if not (math.isfinite(omega_f) and omega_f > 0):
        raise ParameterError(f"omega_f must be a positive frequency in rad/s, got {omega_f}")
    if filter_order not in (1, 2):
        raise ParameterError(f"filter_order must be 1 or 2, got {filter_order!r}")
    if not (math.isfinite(gain) and gain > 0):
        raise ParameterError(f"gain must be a positive fraction of b_sr, got {gain!r}")
    b = float(params.b_sr) * float(gain)
    if filter_order == 1:
        # -b ωf s/(s+ωf) = -b ωf + b ωf²/(s+ωf)
        A = np.array([[-omega_f]])
        B = np.zeros((1, 4))
        B[0, 1] = 1.0
        C = np.array([[b * omega_f**2]])
        D = np.zeros((1, 4))
        D[0, 1] = -b * omega_f
    else:
        # controllable form of -b ωf² s/(s² + √2 ωf s + ωf²)
        A = np.array([[0.0, 1.0], [-(omega_f**2), -math.sqrt(2.0) * omega_f]])
        B = np.zeros((2, 4))
        B[1, 1] = 1.0
        C = np.array([[0.0, -b * omega_f**2]])
        D = np.zeros((1, 4))
    return control.ss(A, B, C, D, inputs=list(MEASUREMENTS), outputs=["u"], name="K0")


def _mats(sys: control.StateSpace) -> tuple[np.ndarray, ...]:
    return ssdata(sys)


def _nominal_loop(G: control.StateSpace, K0: control.StateSpace) -> dict[str, np.ndarray]:
    """State space of the truck with ``u = K0 y_m + v``, ``y_m = y + n``.

    Inputs ``[w (3), n (4), v]``, outputs ``[truck outputs..., y_m (4)]``, state ``[x, x0]``.
    """
    A, B, C, D = _mats(G)
    A0, B0, C0, D0 = _mats(K0)
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    n, n0 = A.shape[0], A0.shape[0]
    Bw, bu = B[:, :3], B[:, 3:4]
    Cy, Dyw, dyu = C[iy], D[iy, :3], D[iy, 3:4]
    L = np.linalg.inv(np.eye(4) - dyu @ D0)
    # y_m = L [Cy x + dyu C0 x0 + Dyw w + n + dyu v]
    Ym_x = np.hstack([L @ Cy, L @ dyu @ C0])
    Ym_u = np.hstack([L @ Dyw, L, L @ dyu])  # [w, n, v]
    # u = C0 x0 + D0 y_m + v
    U_x = np.hstack([np.zeros((1, n)), C0]) + D0 @ Ym_x
    U_u = D0 @ Ym_u + np.hstack([np.zeros((1, 7)), np.ones((1, 1))])
    Acl = np.zeros((n + n0, n + n0))
    Acl[:n, :n] = A
    Acl[n:, n:] = A0
    Acl += np.vstack([bu @ U_x, B0 @ Ym_x])
    Bcl = np.vstack([np.hstack([Bw, np.zeros((n, 5))]) + bu @ U_u, B0 @ Ym_u])
    Ccl = np.vstack([np.hstack([C, np.zeros((C.shape[0], n0))]) + D[:, 3:4] @ U_x, Ym_x])
    Dcl = np.vstack([np.hstack([D[:, :3], np.zeros((C.shape[0], 5))]) + D[:, 3:4] @ U_u, Ym_u])
    return {"A": Acl, "B": Bcl, "C": Ccl, "D": Dcl, "outputs": names + [m + "_m" for m in MEASUREMENTS]}


def youla_controller(
    G: control.StateSpace, K0: control.StateSpace, basis: OrthonormalBasis, theta: np.ndarray
) -> control.StateSpace:
    """State-space realization of ``K(Q)``: ``u = K0 y + v``, ``v = Q (y - H_yv v)``.

    ``Q = Σ_k θ_k φ_k`` (``θ_k`` ∈ R^{1×4}) is realized with N states as the transpose of
    ``Θ C (sI - A)^{-1} B``; ``H_yv`` is the nominal closed loop from ``v`` to ``y`` (truck and
    ``K0``).  Order: ``n_K0 + (n_truck + n_K0) + N``.

    Parameters
    ----------
    G : control.StateSpace
        Active truck (:func:`synth.benchmark.truck.truck_model`).
    K0 : control.StateSpace
        Nominal stabilizing controller.
    basis : OrthonormalBasis
    theta : numpy.ndarray
        Coefficients in SI units (N per measurement unit), shape ``(4, N)``.

    Returns
    -------
    control.StateSpace
        Inputs :data:`synth.benchmark.evaluate.MEASUREMENTS`, output ``u``.
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (4, basis.size):
        raise DimensionError(f"theta must have shape (4, {basis.size}), got {theta.shape}")
    Ab, Bb, Cb = basis.state_space()
    Aq, Bq, Cq = Ab.T, Cb.T @ theta.T, Bb.T  # (N,N), (N,4), (1,N)
    nl = _nominal_loop(G, K0)
    Ah, Bh = nl["A"], nl["B"][:, 7:8]
    Ch, Dh = nl["C"][-4:], nl["D"][-4:, 7:8]
    A0, B0, C0, D0 = _mats(K0)
    n0, nh, nq = A0.shape[0], Ah.shape[0], Aq.shape[0]
    N = n0 + nh + nq
    A = np.zeros((N, N))
    s0, sh, sq = slice(0, n0), slice(n0, n0 + nh), slice(n0 + nh, N)
    A[s0, s0] = A0
    A[sh, sh] = Ah
    A[sh, sq] = Bh @ Cq
    A[sq, sq] = Aq - Bq @ Dh @ Cq
    A[sq, sh] = -Bq @ Ch
    B = np.vstack([B0, np.zeros((nh, 4)), Bq])
    C = np.zeros((1, N))
    C[:, s0] = C0
    C[:, sq] = Cq
    # diagonal similarity balancing: the coupling -B_q C_h is as large as the coefficients
    # (1e8 N/m and more), and Hessenberg-based frequency responses of the unbalanced realization
    # lose every digit (observed: 100 % error at 1e9 N/m gains); balancing restores ~1e-12
    _, (sc, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A = A * (1.0 / sc)[:, None] * sc[None, :]
    B = B / sc[:, None]
    C = C * sc[None, :]
    return control.ss(A, B, C, D0.copy(), G.dt, inputs=list(MEASUREMENTS), outputs=["u"], name="K_youla")


# =============================================================================================
# data of the convex problem
# =============================================================================================
@dataclass(frozen=True)
class _Cone:
    """``||R θ + r||² + rest²`` = variance (compressed least-squares form), bound ``bound``."""

    name: str
    R: np.ndarray
    r: np.ndarray
    rest: float
    bound: float | None  # RMS bound (None: objective)
    kind: str  # "objective", "sigma", "rms", "noise_force"

    def value(self, x: np.ndarray) -> float:
        return float(math.sqrt(float(np.sum((self.R @ x + self.r) ** 2)) + self.rest**2))


@dataclass(frozen=True)
class _PulseData:
    """Stored pulse responses: ``z_s(t) = z0[s] + Z[s] @ θ̃`` on the stored grid ``t``."""

    pulse: str
    t: np.ndarray
    z0: np.ndarray  # (S, T)
    Z: np.ndarray  # (S, T, 4N)
    upper: np.ndarray  # (S,) effective upper limit
    lower: np.ndarray  # (S,) effective lower limit (negative)
    t_decay: float
    dt: float = 0.0  # fine simulation step, s
    n_fine: int = 0  # fine steps of the horizon
    substeps: int = 1  # fine steps per sample (digital designs)
    margin_upper: np.ndarray | None = None  # (S,) design tightening of the upper / lower limits
    margin_lower: np.ndarray | None = None
    #: (S,) the passive truck's own largest / smallest sample of each signal on this grid (0 for the
    #: force): no design margin may tighten a limit beyond it (docs/benchmark.md §4)
    passive_upper: np.ndarray | None = None
    passive_lower: np.ndarray | None = None


@dataclass(frozen=True)
class LimitData:
    """Everything the SOCP of one basis needs (see :func:`prepare`).

    Attributes
    ----------
    problem : LimitProblem
    basis : OrthonormalBasis
    scale : numpy.ndarray
        Coefficient scaling per measurement: ``θ = scale[:, None] · θ̃`` (N per unit).
    omega : numpy.ndarray
        Frequency grid, rad/s.
    cones : tuple
        Objective and RMS constraints in compressed form.
    pulses : tuple
        Stored pulse responses and effective limits.
    passive_rms : float
        Passive truck's weighted cabin RMS (same grid, :func:`synth.benchmark.evaluate.evaluate`).
    nominal_rms : float
        Weighted cabin RMS of the nominal loop (``Q = 0``), noise included.
    """

    problem: LimitProblem
    basis: OrthonormalBasis
    scale: np.ndarray
    omega: np.ndarray
    cones: tuple[_Cone, ...]
    pulses: tuple[_PulseData, ...]
    passive_rms: float
    nominal_rms: float
    K0: control.StateSpace
    G: control.StateSpace
    passive_sigma: Mapping[str, float]
    frequency: Mapping[str, np.ndarray] = field(repr=False, default_factory=dict)
    #: input sensitivity on its grid, ``S(jω) = s0 + Ms @ θ̃`` (None without max_sensitivity)
    sensitivity: Mapping[str, np.ndarray] | None = field(repr=False, default=None)
    #: digital design: the sampled truck (:func:`synth.benchmark.limit_digital.sampled_plant`); `K0` is then
    #: the discrete nominal controller and `basis` a :class:`synth.benchmark.limit_digital.DiscreteBasis`
    Gd: control.StateSpace | None = None


def _road_vector(problem: LimitProblem, params: Any, omega: np.ndarray) -> np.ndarray:
    from synth.benchmark.road import axle_delays

    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    s = 1j * omega
    if problem.pade_order is None:
        dr, dt = np.exp(-s * tau_r), np.exp(-s * tau_t)
    else:
        from synth.benchmark.road import pade_delay
        from synth.lti.response import frequency_response

        dr = frequency_response(pade_delay(tau_r, problem.pade_order), s)[:, 0, 0]
        dt = frequency_response(pade_delay(tau_t, problem.pade_order), s)[:, 0, 0]
    return np.stack([np.ones_like(s), dr, dt], axis=1)


def _road_psd(problem: LimitProblem, omega: np.ndarray) -> np.ndarray:
    """One-sided PSD of the front road height (variance = ∫₀^∞ Φ dω)."""
    if problem.road_filter is None:
        from synth.benchmark.road import temporal_psd

        return np.asarray(temporal_psd(omega, problem.road, problem.v), dtype=float)
    from synth.lti.response import frequency_response

    F = frequency_response(problem.road_filter, 1j * omega)[:, 0, 0]
    return np.abs(F) ** 2 / math.pi


def _trapezoid_weights(x: np.ndarray) -> np.ndarray:
    w = np.zeros_like(x)
    d = np.diff(x)
    w[:-1] += d / 2
    w[1:] += d / 2
    return w


def _noise_weights(omega: np.ndarray) -> np.ndarray:
    """Trapezoid weights plus the rectangle ``[0, ω_0]`` (white noise, flat response at the bottom)."""
    w = _trapezoid_weights(omega)
    w[0] += omega[0]
    return w


def _compress(M: np.ndarray, m: np.ndarray, ncols: int) -> tuple[np.ndarray, np.ndarray, float]:
    """``||M x + m||² = ||R x + r||² + rest²`` with R square upper triangular (QR)."""
    Qm, R = np.linalg.qr(M, mode="reduced")
    r = Qm.T @ m
    rest2 = float(m @ m - r @ r)
    return R, r, math.sqrt(max(rest2, 0.0))


def _passive_reference(problem: LimitProblem) -> Any:
    from synth.benchmark.evaluate import evaluate

    roads = () if problem.road_filter is not None else (problem.road,)
    return evaluate(
        None, loads=(float(problem.load),), v=problem.v, roads=roads, pulses=problem.pulses,
        params_factors=dict(problem.factors) or None,
    )


def _grid(problem: LimitProblem, params: Any, points_per_decade: int, points_per_period: int,
          aliasing: bool = True) -> np.ndarray:
    from synth.lti.response import frequency_grid
    from synth.benchmark.road import axle_delays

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
    from synth.benchmark.evaluate import _HIGH_BAND_FACTOR

    ws = 2.0 * math.pi / float(problem.sample_time)
    P = max(1, int(math.ceil((_HIGH_BAND_FACTOR - 1.0) * lo / ws)))
    step = min(2.0 * math.pi / (tau_t * points_per_period), ws / 64.0)
    return np.linspace(lo, lo + P * ws, int(math.ceil(P * ws / step)) + 1)


def _frequency_maps(G: control.StateSpace, K0: control.StateSpace, r: np.ndarray,
                    omega: np.ndarray, *, Gd: control.StateSpace | None = None,
                    delay_samples: int = 1, aliasing: bool = True) -> dict[str, np.ndarray]:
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
    (the former model, for comparison).
    """
    from synth.benchmark.comfort import vertical_weight
    from synth.lti.response import frequency_response

    s = 1j * omega
    Gj = frequency_response(G, s)  # (n, p, 4)
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    Gw = np.einsum("npk,nk->np", Gj[:, :, :3], r)  # road response of every output
    Gu = Gj[:, :, 3]
    Wv = frequency_response(control.ss(vertical_weight()), s)[:, 0, 0]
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
        from synth.lti.discretize import hold_response

        Ts = float(Gd.dt)
        z = np.exp(s * Ts)
        d = int(delay_samples)
        K0j = frequency_response(K0, z)[:, 0, :]
        Gdy = frequency_response(Gd, z)[:, iy, 3]  # exact sampled truck, (n, 4)
        h = hold_response(omega, Ts, d)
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
            gam, gnames = _alias_factors(G, Ts, omega)
    out = {"omega": omega, "Z_w": Z_w, "Z_n": Z_n, "Z_v": Z_v, "E_w": E_w, "E_n": E_n,
           "u_w": u_w, "u_n": u_n, "u_v": u_v, "Wv": Wv, "names": np.array(names), "Gw": Gw, "Gu": Gu}
    if Gd is not None:  # the sampled truck's measurements per command, and the hold
        out.update(Gdy=Gdy, hold=h, c_w=c_w, c_n=c_n, Sd=Sd)
        if aliasing:  # harmonics of the held force: alias factors per signal (synth.lti.aliasing)
            out.update(gamma=gam, gamma_names=np.array(gnames))
    return out


def _alias_factors(G: control.StateSpace, Ts: float, omega: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """``γ_a(ω)`` (:func:`synth.lti.aliasing.alias_factor`) of every truck output, the weighted cabin
    acceleration (the vertical weight in series: its harmonics are weighted at ω + m ω_s) and the held
    force itself; shape ``(nω, p + 2)``, names in that order."""
    from synth.benchmark.comfort import vertical_weight
    from synth.lti.aliasing import alias_factor, hold_gramians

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
    return np.real(alias_factor(g, omega)), [*names, "acc_cabin_w", "force_actuator"]


def _signal_maps(fm: Mapping[str, np.ndarray], name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(road, noise (n,4), v-map) of one signal; ``"acc_cabin_w"`` is the weighted cabin acceleration."""
    names = list(fm["names"])
    if name == "force_actuator":
        return fm["u_w"], fm["u_n"], fm["u_v"]
    weighted = name.endswith("_w")
    base = name[:-2] if weighted else name
    i = names.index(base)
    f = fm["Wv"] if weighted else 1.0
    return fm["Z_w"][:, i] * f, fm["Z_n"][:, i, :] * (f[:, None] if weighted else 1.0), fm["Z_v"][:, i] * f


def _cone(fm: Mapping[str, np.ndarray], phi: np.ndarray, scale: np.ndarray, psd: np.ndarray,
          wq: np.ndarray, problem: LimitProblem, name: str, *, road: bool = True,
          noise: bool = True) -> tuple[np.ndarray, np.ndarray, float]:
    """Compressed variance of one signal: road part (one-sided PSD) + noise (two-sided, /π)."""
    zr, zn, zv = _signal_maps(fm, name)
    N = phi.shape[1]
    blocks_M, blocks_m = [], []
    # column (i, k): zv φ_k E_i scale_i
    if road:
        cw = np.sqrt(wq * psd)
        Mc = (zv[:, None, None] * fm["E_w"][:, :, None] * phi[:, None, :] * scale[None, :, None]).reshape(-1, 4 * N)
        Mc = Mc * cw[:, None]
        mc = zr * cw
        blocks_M += [Mc.real, Mc.imag]
        blocks_m += [mc.real, mc.imag]
    inten = np.asarray(problem.noise)
    if noise and np.any(inten > 0):
        band = fm["omega"] <= problem.noise_band
        om_n = fm["omega"][band]
        wn = _noise_weights(om_n)
        for j in range(4):
            if inten[j] == 0:
                continue
            cw = np.sqrt(wn * inten[j] / math.pi)
            Mc = (zv[band, None, None] * fm["E_n"][band, :, j][:, :, None] * phi[band, None, :]
                  * scale[None, :, None]).reshape(-1, 4 * N) * cw[:, None]
            mc = zn[band, j] * cw
            blocks_M += [Mc.real, Mc.imag]
            blocks_m += [mc.real, mc.imag]
    if "gamma" in fm:  # the held force's harmonics: |c|² γ per frequency, c = c_0 + S_d Q E (exact sum)
        gi = list(fm["gamma_names"]).index(name)
        sg = np.sqrt(np.maximum(fm["gamma"][:, gi], 0.0))
        Sd = fm["Sd"]
        if road:
            cw = np.sqrt(wq * psd) * sg
            Mc = (Sd[:, None, None] * fm["E_w"][:, :, None] * phi[:, None, :] * scale[None, :, None]).reshape(-1, 4 * N)
            Mc = Mc * cw[:, None]
            mc = fm["c_w"] * cw
            blocks_M += [Mc.real, Mc.imag]
            blocks_m += [mc.real, mc.imag]
        if noise and np.any(inten > 0):
            band = fm["omega"] <= problem.noise_band
            wn = _noise_weights(fm["omega"][band])
            for j in range(4):
                if inten[j] == 0:
                    continue
                cw = np.sqrt(wn * inten[j] / math.pi) * sg[band]
                Mc = (Sd[band, None, None] * fm["E_n"][band, :, j][:, :, None] * phi[band, None, :]
                      * scale[None, :, None]).reshape(-1, 4 * N) * cw[:, None]
                mc = fm["c_n"][band, j] * cw
                blocks_M += [Mc.real, Mc.imag]
                blocks_m += [mc.real, mc.imag]
    if not blocks_M:
        return np.zeros((1, 4 * N)), np.zeros(1), 0.0
    R, r, rest = _compress(np.vstack(blocks_M), np.concatenate(blocks_m), 4 * N)
    if road:  # the road beyond the grid (as the evaluation: PSD ~ ω^-k, response at its last value)
        rest = math.sqrt(rest**2 + float(_road_tail(fm["omega"], psd, zr)))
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


def _pulse_data(problem: LimitProblem, params: Any, G: control.StateSpace, K0: control.StateSpace,
                basis: OrthonormalBasis, scale: np.ndarray, passive: Any, pulse: str, *,
                horizon: float, dt_max: float, dt_store_slow: float, decay_fraction: float,
                decay_window: float) -> _PulseData:
    from synth.benchmark.road import PULSES, axle_delays, pulse_inputs

    if problem.sample_time is not None:
        return _pulse_data_sampled(problem, params, G, K0, basis, scale, passive, pulse, horizon=horizon,
                                   dt_max=dt_max, dt_store_slow=dt_store_slow, decay_window=decay_window)
    q_max, ld = float(PULSES[pulse].q_max), float(PULSES[pulse].ld_over_v)
    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    # l_d/v / 50: the continuous limit controller's force follows the tiny pulse (11.6 ms) with
    # transients of a few samples at l_d/v / 20 (verified 1.011-1.015 x 100 kN with the 2.5 % margin)
    dt = min(dt_max, ld / 50.0)
    T = int(math.ceil(horizon / dt)) + 1
    t = np.arange(T) * dt
    t_fast = tau_t + 3.0 * ld + 1.0
    stride = max(1, int(round(dt_store_slow / dt)))
    idx = np.arange(T)
    keep = idx[(t <= t_fast) | (idx % stride == 0)]
    nl = _nominal_loop(G, K0)
    A, B, C, D = nl["A"], nl["B"], nl["C"], nl["D"]
    outs = nl["outputs"]
    iz = [outs.index(s) for s in PEAK_SIGNALS]
    ie = [outs.index(m + "_m") for m in MEASUREMENTS]
    w = pulse_inputs(t, q_max, ld, (tau_r, tau_t))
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
    lim = _peak_limits(problem, passive, pulse, _passive_peaks_on_grid(params, t, w))
    return _PulseData(pulse, t[keep], np.ascontiguousarray(z0[keep].T), Z, lim["upper"], lim["lower"],
                      t_decay=horizon - decay_window, margin_upper=lim["margin_upper"],
                      passive_upper=lim["passive_upper"], passive_lower=lim["passive_lower"],
                      margin_lower=lim["margin_lower"])


def _passive_peaks_on_grid(params: Any, t: np.ndarray, w: np.ndarray) -> dict[str, tuple[float, float]]:
    """(smallest, largest) sample of every deflection of :data:`PEAK_SIGNALS` of the passive truck on the
    design's own fine grid `t` with the road inputs `w` (linear between the samples, as the design's).

    Where an effective limit is the passive truck's own peak (a peak no controller can move, such as the
    front tire on the tiny pulse), the design model compares its response with this one: computed on the
    same grid with the same interpolation of the road, so the grid's O(dt²) error is common to both and
    cannot make the constraint unsatisfiable (it did by 2e-6 of the tiny-pulse front-tire peak).
    """
    from synth.benchmark.truck import truck_model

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
                        basis: Any, scale: np.ndarray, passive: Any, pulse: str, *, horizon: float,
                        dt_max: float, dt_store_slow: float, decay_window: float) -> _PulseData:
    """Exact sampled-data pulse responses of the digital Youla loop (see :mod:`synth.benchmark.limit_digital`).

    The lifted loop (one sample → the fine grid in between) is LTI in the sample index, so the
    response to ``v = φ_k(z) e_i`` is ``φ_k`` applied along the samples to the response to
    ``v = e_i``.
    """
    from synth.lti.sampled import sampled_loop, simulate
    from synth.benchmark.road import PULSES, axle_delays, pulse_inputs

    Ts, d = float(problem.sample_time), int(problem.delay_samples)
    q_max, ld = float(PULSES[pulse].q_max), float(PULSES[pulse].ld_over_v)
    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    M = max(1, int(math.ceil(Ts / min(dt_max, ld / 20.0))))
    dt = Ts / M
    n_s = int(math.ceil(horizon / Ts)) + 1
    T = n_s * M
    t = np.arange(T) * dt
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    iz = [names.index(s) for s in PEAK_SIGNALS]
    A, B, C, D = _mats(G)
    w = pulse_inputs(t, q_max, ld, (tau_r, tau_t))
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
    gk = g.reshape(n_s, -1)
    xb = np.zeros((Nb, gk.shape[1]))
    zeta = np.empty((n_s, Nb, gk.shape[1]))
    for k in range(n_s):
        zeta[k] = Cb @ xb
        xb = Ab @ xb + Bb @ gk[k][None, :]
    zeta = zeta.reshape(n_s, Nb, M, S, 4)
    zeta = np.transpose(zeta, (0, 2, 3, 4, 1)).reshape(T, S, 4 * Nb)  # fine time, signal, column i*N + k
    t_fast = tau_t + 3.0 * ld + 1.0
    stride = max(1, int(round(dt_store_slow / dt)))
    idx = np.arange(T)
    keep = idx[(t <= t_fast) | (idx % stride == 0)]
    Z = np.ascontiguousarray(np.transpose(zeta[keep], (1, 0, 2))) * np.repeat(scale, Nb)[None, None, :]
    lim = _peak_limits(problem, passive, pulse, _passive_peaks_on_grid(params, t, w))
    return _PulseData(pulse, t[keep], np.ascontiguousarray(z0[keep].T), Z, lim["upper"], lim["lower"],
                      t_decay=t[-1] - decay_window, dt=dt, n_fine=T, substeps=M,
                      margin_upper=lim["margin_upper"], margin_lower=lim["margin_lower"],
                      passive_upper=lim["passive_upper"], passive_lower=lim["passive_lower"])


def pulse_peak_ratios(data: LimitData, K: control.StateSpace) -> dict[str, float]:
    """Largest peak / effective limit over :data:`PEAK_SIGNALS` per pulse, by simulation of `K`.

    A discrete `K` runs in the sampled-data loop (:func:`synth.benchmark.evaluate.simulate_sampled_data`,
    hold, ``delay_samples``) on the design's fine grid and horizon; a continuous one in the
    continuous loop.  A fast check for the reduction (the evaluation verifies on longer horizons).
    """
    from synth.benchmark.evaluate import close_loop, simulate_sampled_data
    from synth.lti.response import simulate_lti
    from synth.benchmark.road import PULSES, axle_delays, pulse_inputs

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
            z = simulate_lti(close_loop(G, K, [names.index(m) for m in MEASUREMENTS]), t, w)[:, iz]
        if not np.all(np.isfinite(z)):
            out[pd.pulse] = float("inf")
            continue
        ratio = np.maximum(z / pd.upper[None, :], z / pd.lower[None, :])
        out[pd.pulse] = float(np.max(ratio))
    return out


def prepare(
    problem: LimitProblem,
    basis: OrthonormalBasis,
    *,
    points_per_decade: int = 200,
    points_per_period: int = 16,
    horizon: float = 10.0,
    dt_max: float = 1e-3,
    dt_store_slow: float = 0.01,
    decay_fraction: float = 0.05,
    decay_window: float = 2.0,
    omega_f: float | None = None,
    filter_order: int = 1,
    nominal_gain: float | None = None,
    nominal: control.StateSpace | None = None,
    aliasing: bool = True,
    _passive: Any = None,
) -> LimitData:
    """Build the data of the SOCP: frequency-domain cones and stored pulse responses.

    Parameters
    ----------
    problem : LimitProblem
    basis : OrthonormalBasis
    points_per_decade, points_per_period : int
        Frequency grid (:func:`synth.benchmark.evaluate.frequency_grid`): log density and points per period
        of the trailer-axle delay ripple.
    horizon : float
        Design horizon of the pulse responses, s (must outlast the responses: see `decay_fraction`).
    dt_max : float
        Largest simulation step, s (also ≤ l_d/v / 50 per pulse, continuous problems; digital ones ≤ l_d/v / 20 in whole substeps of Ts); samples are kept at every step
        until ``τ_t + 3 l_d/v + 1 s`` and every `dt_store_slow` after.
    decay_fraction, decay_window : float
        On the last `decay_window` seconds of the horizon every bounded signal must stay within
        `decay_fraction` of its limit (no slow tails parked beyond the horizon).
    omega_f : float, optional
        Filter corner of the nominal controller, rad/s (default 200, digital problems 100).
    filter_order : int
        Of the nominal controller (:func:`nominal_controller`).
    nominal_gain : float, optional
        Fraction of the passive damping the nominal controller emulates (default 1; for digital
        problems the value in [0.02, 1] with the most stable sampled nominal loop: the hold and
        the delay make the full damper unstable at Ts ≥ 6 ms).
    nominal : control.StateSpace, optional
        Any stabilizing controller to parametrize around instead of the emulated damper
        (continuous, or discrete at ``problem.sample_time`` for a digital problem), e.g. a
        realized LMI design: ``Q = 0`` is then that design, and a small ``Q`` a correction of it.
    aliasing : bool
        Digital problems: the exact sampled-data model (default; the held force's harmonics and the
        road band above the grid, :func:`_frequency_maps`).  ``False``: the fundamental-only model,
        kept only to show what it misses (tests/test_aliasing.py).

    Returns
    -------
    LimitData
    """
    from synth.benchmark.truck import truck_model

    if not (horizon > decay_window > 0):
        raise ParameterError(f"horizon must exceed decay_window > 0, got horizon={horizon}, decay_window={decay_window}")
    if not 0 < decay_fraction <= 1:
        raise ParameterError(f"decay_fraction must be in (0, 1], got {decay_fraction}")
    params = problem.params()
    G = truck_model(params, active=True)
    if problem.anti_alias is not None:  # the analog filter in front of every converter
        from synth.lti.aliasing import filter_outputs

        G = filter_outputs(G, problem.anti_alias, MEASUREMENTS)
    Gd = K0d = None
    if problem.sample_time is None:
        omega_f = 200.0 if omega_f is None else omega_f
        K0 = nominal if nominal is not None else nominal_controller(
            params, omega_f=omega_f, filter_order=filter_order, gain=1.0 if nominal_gain is None else nominal_gain)
        nl = _nominal_loop(G, K0)
        unstable = np.max(np.linalg.eigvals(nl["A"]).real) >= 0
    else:
        from synth.lti.discretize import sampled_plant, tustin
        from synth.benchmark.limit_digital import discrete_basis

        Ts = problem.sample_time
        omega_f = 100.0 if omega_f is None else omega_f
        basis = discrete_basis(basis, Ts)
        Gd = sampled_plant(G, Ts, problem.delay_samples)

        def radius(g: float) -> tuple[float, control.StateSpace, control.StateSpace]:
            k0 = nominal_controller(params, omega_f=omega_f, filter_order=filter_order, gain=g)
            k0d = tustin(k0, Ts)
            return float(np.max(np.abs(np.linalg.eigvals(_nominal_loop(Gd, k0d)["A"])))), k0, k0d

        if nominal is not None:
            if not (nominal.isdtime(strict=True) and abs(float(nominal.dt) - Ts) <= 1e-9 * Ts):
                raise ParameterError(f"nominal must be a discrete controller at Ts = {Ts} s for this problem")
            K0 = K0d = nominal
            rho = float(np.max(np.abs(np.linalg.eigvals(_nominal_loop(Gd, K0d)["A"]))))
        else:
            gains = [nominal_gain] if nominal_gain is not None else list(np.geomspace(0.02, 1.0, 15))
            rho, K0, K0d = min((radius(float(g)) for g in gains), key=lambda x: x[0])
        nl = _nominal_loop(Gd, K0d)
        unstable = rho >= 1.0
    if unstable:
        raise UnstableError(f"nominal controller (omega_f={omega_f}) does not stabilize the truck at load {problem.load}")
    passive = _passive_reference(problem) if _passive is None else _passive
    omega = _grid(problem, params, points_per_decade, points_per_period, aliasing)
    # the nominal loop's poles are poles of every closed-loop map: resolve the lightly damped ones
    # (the digital nominal loop has one at ~ -0.2 1/s) as the evaluation does
    from synth.benchmark.evaluate import _refinement

    ev_nom = np.linalg.eigvals(nl["A"]).astype(complex)
    if Gd is not None:  # a sampled loop's pole peaks at every image ω + m ω_s
        from synth.benchmark.evaluate import _pole_images

        ev_nom = _pole_images(np.log(ev_nom[np.abs(ev_nom) > 1e-12]) / Ts, Ts, 0.0, float(omega[-1]))
    extra = _refinement(ev_nom, omega)
    if extra.size:
        omega = np.unique(np.concatenate([omega, extra]))
    r = _road_vector(problem, params, omega)
    if Gd is None:
        fm = _frequency_maps(G, K0, r, omega)
        phi = basis.response(1j * omega)
    else:
        fm = _frequency_maps(G, K0d, r, omega, Gd=Gd, delay_samples=problem.delay_samples, aliasing=aliasing)
        phi = basis.response(np.exp(1j * omega * Ts))
    psd = _road_psd(problem, omega)
    wq = _trapezoid_weights(omega)
    scale = 1e5 / np.asarray(problem.ranges)
    cones: list[_Cone] = []
    R, rr, rest = _cone(fm, phi, scale, psd, wq, problem, "acc_cabin_w")
    cones.append(_Cone("rms_acc_cabin_w", R, rr, rest, None, "objective"))
    passive_sigma: dict[str, float] = {}
    explicit = dict(problem.rms_bounds)
    if problem.road_filter is None:
        from synth.benchmark.limits import deflection_limits

        lim = deflection_limits(params)
        for sname in STOCHASTIC_SIGNALS:
            passive_sigma[sname] = float(passive.figure(f"rms_{sname}", load=float(problem.load), road=problem.road).value)
            if problem.k_sigma is None or sname in explicit:
                continue
            lo, hi = (float(x) for x in lim[sname])
            bound = max(min(hi, -lo) / problem.k_sigma, passive_sigma[sname])
            R, rr, rest = _cone(fm, phi, scale, psd, wq, problem, sname)
            cones.append(_Cone(f"sigma_{sname}", R, rr, rest, bound, "sigma"))
    elif problem.k_sigma is not None and not set(STOCHASTIC_SIGNALS) <= set(explicit):
        raise ParameterError("with a road_filter the k-sigma rule needs no Table 1 road: give k_sigma=None and rms_bounds")
    for sname, b in explicit.items():
        R, rr, rest = _cone(fm, phi, scale, psd, wq, problem, sname)
        cones.append(_Cone(f"rms_{sname}", R, rr, rest, b, "rms"))
    if problem.noise_force_rms is not None and any(x > 0 for x in problem.noise):
        R, rr, rest = _cone(fm, phi, scale, psd, wq, problem, "force_actuator", road=False)
        cones.append(_Cone("noise_force_rms", R, rr, rest, float(problem.noise_force_rms), "noise_force"))
    pulses = tuple(
        _pulse_data(problem, params, G, K0 if K0d is None else K0d, basis, scale, passive, p, horizon=horizon,
                    dt_max=dt_max, dt_store_slow=dt_store_slow, decay_fraction=decay_fraction,
                    decay_window=decay_window)
        for p in problem.pulses
    )
    sens = None
    if problem.max_sensitivity is not None:
        sens = _sensitivity_data(problem, G if Gd is None else Gd, K0 if K0d is None else K0d, basis, scale)
    x0 = np.zeros(4 * basis.size)
    pas = float("nan")
    if problem.road_filter is None:
        pas = float(passive.figure("rms_acc_cabin_w", load=float(problem.load), road=problem.road).value)
    return LimitData(
        problem=problem, basis=basis, scale=scale, omega=omega, cones=tuple(cones), pulses=pulses,
        passive_rms=pas, nominal_rms=cones[0].value(x0), K0=K0 if K0d is None else K0d, G=G,
        passive_sigma=passive_sigma, Gd=Gd,
        frequency={**fm, "phi": phi, "psd": psd, "r": r, "decay_fraction": np.array(decay_fraction)},
        sensitivity=sens,
    )


def sensitivity_grid(problem: LimitProblem, n: int = 400) -> np.ndarray:
    """Log grid of the sensitivity bound: 0.1 rad/s to the Nyquist frequency (digital) or 2000 rad/s."""
    hi = math.pi / problem.sample_time if problem.sample_time is not None else 2000.0
    return np.logspace(-1.0, math.log10(hi), int(n))


def _sensitivity_data(problem: LimitProblem, G: control.StateSpace, K0: control.StateSpace,
                      basis: Any, scale: np.ndarray) -> dict[str, np.ndarray]:
    """``S_Q = S_0 (1 + Q H_yv)`` with ``H_yv`` the nominal map from v to the measurements.

    Continuous problems at ``jω``; digital ones on the exact sampled loop (`G` the sampled truck,
    `K0` discrete) at ``e^{jωTs}``.
    """
    from synth.lti.response import frequency_response

    omega = sensitivity_grid(problem)
    pts = 1j * omega if problem.sample_time is None else np.exp(1j * omega * problem.sample_time)
    Gj = frequency_response(G, pts)
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    K0j = frequency_response(K0, pts)[:, 0, :]
    Gyu = Gj[:, iy, 3]
    S0 = 1.0 / (1.0 - np.einsum("nk,nk->n", K0j, Gyu))
    Hyv = Gyu * S0[:, None]  # (n, 4)
    phi = basis.response(pts)  # (n, N)
    M = (S0[:, None, None] * Hyv[:, :, None] * phi[:, None, :] * scale[None, :, None]).reshape(omega.size, -1)
    return {"omega": omega, "s0": S0, "M": M, "bound": np.array(float(problem.max_sensitivity))}


# =============================================================================================
# results
# =============================================================================================
@dataclass(frozen=True)
class ActiveConstraint:
    """A constraint that binds at the optimum.

    Attributes
    ----------
    name : str
        e.g. ``"peak_defl_tire_rear_ext"``, ``"sigma_defl_susp_rear"``, ``"noise_force_rms"``.
    scenario : str
        Pulse name, road name, or ``"noise"``.
    value, limit : float
        Value at the optimum and its (effective) limit, SI units.
    ratio : float
        ``value / limit`` (≥ 1 - tolerance for a binding constraint).
    dual : float or None
        Multiplier of the constraint (per unit of the normalized constraint), where available.
    """

    name: str
    scenario: str
    value: float
    limit: float
    ratio: float
    dual: float | None = None


@dataclass(frozen=True)
class LimitVerification:
    """Independent verification of the realized ``K(Q)`` (:func:`synth.benchmark.evaluate.evaluate`).

    Attributes
    ----------
    stable : bool
        Closed loop of the 10-DOF truck with ``K(Q)`` stable.
    max_pole_real : float
        Largest real part of the closed-loop poles, 1/s.
    comfort_rms : float
        Verified weighted cabin RMS (road + noise), m/s².
    comfort_mismatch : float
        ``|verified - affine| / affine``.
    worst_peak_ratio : float
        Largest pulse peak / effective limit over every bounded signal and pulse (longer horizon, finer
        grid than the design).
    worst_peak : str
        Which figure and pulse attains it.
    worst_sigma_ratio : float
        Largest k·σ / limit of the stochastic bounds (verified).
    noise_force_rms : float
        Verified noise-driven force RMS, N (affine formula on the verification grid).
    passed : bool
        Stable, every pulse ratio ≤ 1 + tol and comfort mismatch ≤ tol.
    tol : float
    evaluation : Any
        The full :class:`synth.benchmark.evaluate.Evaluation`.
    """

    stable: bool
    max_pole_real: float
    comfort_rms: float
    comfort_mismatch: float
    worst_peak_ratio: float
    worst_peak: str
    worst_sigma_ratio: float
    passed: bool
    tol: float
    evaluation: Any = field(repr=False, default=None)


@dataclass(frozen=True)
class LimitStep:
    """One basis size of the convergence history.

    Attributes
    ----------
    n_poles : int
        Basis functions per measurement channel.
    pole_range : tuple of float
    value : float
        Optimal weighted cabin RMS (affine formula), m/s².
    improvement : float
        ``1 - value / passive``.
    coef_norm : float
        2-norm of the scaled coefficients (large values flag an ill-posed problem).
    cuts : int
        Pulse constraints in the final SOCP.
    iterations : int
        Cutting-plane rounds.
    seconds : float
        Wall time of this basis size (data + solves).
    verified_value : float or None
        Verified comfort RMS of the realized ``K(Q)`` (when verified).
    """

    n_poles: int
    pole_range: tuple[float, float]
    value: float
    improvement: float
    coef_norm: float
    cuts: int
    iterations: int
    seconds: float
    verified_value: float | None = None


@dataclass(frozen=True)
class LimitRealization:
    """What survives of the limit through the realization chain (:func:`realize_limit`).

    Attributes
    ----------
    order : int
        Reduced controller order n_c (≤ 14).
    method : str
        Reduction method selected.
    Ts : float
        Sample time, eq. 4 at n_c, s.
    reduced : control.StateSpace
    discrete : control.StateSpace
        Tustin at Ts (run with one sample of delay and 12-bit measurements).
    comfort_rms : dict of str to float
        Weighted cabin RMS of ``"limit"``, ``"reduced"``, ``"discrete"`` (and ``"passive"``).
    improvement : dict of str to float
        ``1 - rms / passive`` of each form.
    worst_peak_ratio : dict of str to float
        Worst pulse peak / effective limit per form.
    peak_force : dict of str to float
        Largest pulse force per form, N.
    passed : dict of str to bool
        :attr:`synth.benchmark.evaluate.Evaluation.passed` per form (every figure with a limit, including
        Table 7 power references and cabin mounts).
    reduction_ok : bool
        Whether a reduced controller met the reduction rule (else the least-bad candidate).
    evaluations : dict
    """

    order: int
    method: str
    Ts: float
    reduced: control.StateSpace
    discrete: control.StateSpace
    comfort_rms: Mapping[str, float]
    improvement: Mapping[str, float]
    worst_peak_ratio: Mapping[str, float]
    peak_force: Mapping[str, float]
    passed: Mapping[str, bool]
    reduction_ok: bool = True
    evaluations: Mapping[str, Any] = field(repr=False, default_factory=dict)


@dataclass(frozen=True)
class LimitResult:
    """The limit of performance and the controller that attains it.

    Attributes
    ----------
    problem : LimitProblem
    basis : OrthonormalBasis
        Basis of the final (largest) size.
    value : float
        Minimal weighted cabin RMS (road + noise), m/s², affine formula on the design grid.
    passive : float
        Passive truck's weighted cabin RMS (same problem), m/s².
    nominal : float
        RMS of the nominal loop ``Q = 0``.
    improvement : float
        ``1 - value / passive``.
    coefficients : numpy.ndarray
        ``(4, N)`` coefficients of ``Q`` in SI units.
    controller : control.StateSpace
        The attaining controller ``K(Q)`` (high order).
    active : tuple of ActiveConstraint
        Constraints binding at the optimum.
    history : tuple of LimitStep
        Per basis size, smallest first (the convergence evidence).
    verification : LimitVerification or None
    values : dict of str to float
        Every cone's value at the optimum (RMS / σ, SI units).
    warnings : tuple of str
        Ill-conditioning and tolerance findings.
    """

    problem: LimitProblem
    basis: OrthonormalBasis
    value: float
    passive: float
    nominal: float
    improvement: float
    coefficients: np.ndarray
    controller: control.StateSpace
    active: tuple[ActiveConstraint, ...]
    history: tuple[LimitStep, ...]
    verification: LimitVerification | None
    values: Mapping[str, float]
    warnings: tuple[str, ...] = ()
    data: Any = field(repr=False, default=None)

    def summary(self) -> str:
        """Plain-text summary: value, convergence, binding constraints, verification."""
        p = self.problem
        lines = [
            f"limit of performance, load {p.load:g}, {p.v:g} m/s, road {p.road}, pulses {list(p.pulses)}",
            "  (the best design found in the largest basis: an upper bound on the best attainable cost,"
            " converging in N below; not a certificate of the optimum)",
            f"  weighted cabin RMS: {self.value:.4f} m/s^2 (passive {self.passive:.4f}, nominal {self.nominal:.4f}),"
            f" improvement {100 * self.improvement:.1f} %",
            "  convergence (poles per channel: value, improvement, |coef|, cuts, time):",
        ]
        for h in self.history:
            ver = "" if h.verified_value is None else f", verified {h.verified_value:.4f}"
            lines.append(
                f"    N={h.n_poles:3d}: {h.value:.4f} ({100 * h.improvement:.1f} %), |c|={h.coef_norm:.3g}, "
                f"{h.cuts} cuts / {h.iterations} rounds, {h.seconds:.1f} s{ver}"
            )
        lines.append("  binding constraints:")
        for a in self.active:
            lines.append(f"    {a.name:<32} {a.scenario:<8} {a.value:.5g} / {a.limit:.5g} = {a.ratio:.4f}")
        v = self.verification
        if v is not None:
            lines.append(
                f"  verification: stable={v.stable} (max Re {v.max_pole_real:.3g}), comfort {v.comfort_rms:.4f} "
                f"(mismatch {100 * v.comfort_mismatch:.2f} %), worst peak ratio {v.worst_peak_ratio:.4f} "
                f"({v.worst_peak}), worst k-sigma ratio {v.worst_sigma_ratio:.4f}, passed={v.passed}"
            )
        for w in self.warnings:
            lines.append(f"  warning: {w}")
        return "\n".join(lines)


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


def _violations(pd: _PulseData, x: np.ndarray, decay_fraction: float) -> tuple[np.ndarray, np.ndarray]:
    """Normalized violations ``(z - hi)/|lim|`` and ``(lo - z)/|lim|``, shape (S, T)."""
    z = pd.z0 + pd.Z @ x
    hi, lo = _bounds_in_time(pd, decay_fraction)
    return (z - hi) / np.abs(pd.upper)[:, None], (lo - z) / np.abs(pd.lower)[:, None]


def _solve_socp(data: LimitData, *, tol: float, max_rounds: int, cut_tol: float, cuts_per_signal: int,
                solver_options: Mapping[str, Any] | None) -> _Solution:
    import cvxpy as cp

    n = 4 * data.basis.size
    dec = float(data.frequency["decay_fraction"])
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
        cons.append(cp.SOC(t, cp.hstack([(obj.R @ x + obj.r) / oscale, np.array([obj.rest / oscale])])))
        cone_cons = []
        for c in data.cones[1:]:
            cb = c.bound * (1.0 - _margin(data, c))
            cc = cp.SOC(cp.Constant(1.0), cp.hstack([(c.R @ x + c.r) / cb, np.array([c.rest / cb])]))
            cone_cons.append((c, cc))
            cons.append(cc)
        if data.sensitivity is not None:
            sd = data.sensitivity
            Sm = float(sd["bound"]) * (1.0 - DESIGN_MARGIN)
            re = sd["M"].real @ x + sd["s0"].real
            im = sd["M"].imag @ x + sd["s0"].imag
            cons.append(cp.norm(cp.vstack([re, im]), 2, axis=0) <= Sm)
        lin_rows, lin_rhs = [], []
        for pd, cset in zip(data.pulses, cuts):
            hi, lo = _bounds_in_time(pd, dec)
            # tightened by the design margins of _peak_limits (none where the effective limit is the
            # passive truck's own peak, which no controller can lower: docs/benchmark.md §4)
            mu, ml = _pulse_margins(pd)
            hi, lo = hi * (1.0 - mu)[:, None], lo * (1.0 - ml)[:, None]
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
def _verify(data: LimitData, K: control.StateSpace, value: float, tol: float) -> LimitVerification:
    from synth.benchmark.evaluate import evaluate

    p = data.problem
    L = float(p.load)
    noise = dict(zip(MEASUREMENTS, p.noise))
    d = p.delay_samples if p.sample_time is not None else 0
    try:
        ev = evaluate(K, loads=(L,), v=p.v, roads=(p.road,), pulses=p.pulses, noise=noise, anti_alias=p.anti_alias,
                      noise_band=p.noise_band, params_factors=dict(p.factors) or None, delay_samples=d)
    except UnstableError as exc:
        return LimitVerification(False, float("nan"), float("nan"), float("nan"), float("inf"), str(exc),
                                 float("inf"), False, tol, None)
    from synth.benchmark.evaluate import _closed_loop_poles, _as_controller  # same loop the evaluation used

    ctrl = _as_controller(K, noise=None, quantizers=None, delay_samples=d, noise_band=p.noise_band)
    poles = _closed_loop_poles(p.params(), ctrl)
    comfort = ev.figure("rms_acc_cabin_w", load=L, road=p.road).value
    worst, where = _worst_peak(ev, L, p.pulses, p.force_limit)
    lim = None
    from synth.benchmark.limits import deflection_limits

    lim = deflection_limits(p.params())
    ws = 0.0
    if p.k_sigma is not None:
        for s in STOCHASTIC_SIGNALS:
            lo, hi = lim[s]
            bound = max(min(hi, -lo) / p.k_sigma, data.passive_sigma.get(s, 0.0))
            ws = max(ws, ev.figure(f"rms_{s}", load=L, road=p.road).value / bound)
    mism = abs(comfort - value) / value
    passed = bool(worst <= 1.0 + tol and mism <= tol and ws <= 1.0 + tol)
    return LimitVerification(True, float(np.max(poles.real)), float(comfort), float(mism), float(worst), where,
                             float(ws), passed, tol, ev)


def _worst_peak(ev: Any, load: float, pulses: Sequence[str], force_limit: float) -> tuple[float, str]:
    worst, where = 0.0, ""
    for pulse in pulses:
        for s in DEFLECTIONS:
            for side in ("ext", "comp"):
                f = ev.figure(f"peak_{s}_{side}", load=load, pulse=pulse)
                r = f.value / f.limit
                if r > worst:
                    worst, where = r, f"{f.name} on {pulse}"
        f = ev.figure("peak_force_actuator", load=load, pulse=pulse)
        r = f.value / force_limit
        if r > worst:
            worst, where = r, f"{f.name} on {pulse}"
    return float(worst), where


# =============================================================================================
# drivers
# =============================================================================================
def _margin(data: LimitData, c: Any) -> float:
    """Design margin of a cone: none where the bound is the passive truck's own σ (which the rear
    actuator may be unable to lower, e.g. the unloaded trailer tire), DESIGN_MARGIN elsewhere."""
    if c.kind == "sigma":
        sname = c.name[len("sigma_"):]
        if c.bound <= data.passive_sigma.get(sname, 0.0) * (1 + 1e-9):
            return 0.0
    return DESIGN_MARGIN


def _active(data: LimitData, sol: _Solution, tol: float) -> tuple[ActiveConstraint, ...]:
    out: list[ActiveConstraint] = []
    x = sol.x
    # binding = at the bound the design used (tightened by DESIGN_MARGIN for cones and the force)
    for c in data.cones[1:]:
        v = c.value(x)
        if v >= (1 - tol) * c.bound * (1.0 - _margin(data, c)):
            scen = "noise" if c.kind == "noise_force" else data.problem.road
            out.append(ActiveConstraint(c.name, scen, v, c.bound, v / c.bound, sol.duals.get(c.name)))
    for pd in data.pulses:
        z = pd.z0 + pd.Z @ x
        body = pd.t < pd.t_decay
        mu, ml = _pulse_margins(pd)
        for j, s in enumerate(PEAK_SIGNALS):
            zmax, zmin = float(z[j, body].max()), float(z[j, body].min())
            if s == "force_actuator":
                m = max(zmax, -zmin)
                if m >= (1 - tol) * pd.upper[j] * (1.0 - mu[j]):
                    out.append(ActiveConstraint("peak_force_actuator", pd.pulse, m, pd.upper[j], m / pd.upper[j]))
                continue
            if zmax >= (1 - tol) * pd.upper[j] * (1.0 - mu[j]):
                out.append(ActiveConstraint(f"peak_{s}_ext", pd.pulse, zmax, pd.upper[j], zmax / pd.upper[j]))
            if zmin <= (1 - tol) * pd.lower[j] * (1.0 - ml[j]):
                out.append(ActiveConstraint(f"peak_{s}_comp", pd.pulse, zmin, pd.lower[j], zmin / pd.lower[j]))
    return tuple(out)


def _as_problem(problem: Any) -> LimitProblem:
    if isinstance(problem, LimitProblem):
        return problem
    from synth.benchmark.config import DesignConfig

    if isinstance(problem, DesignConfig):
        return LimitProblem.from_config(problem)
    raise ParameterError(
        f"problem must be a LimitProblem or a synth.benchmark.config.DesignConfig, got {type(problem).__name__}"
    )


def _as_bases(basis: Any, lo: float, hi: float) -> list[OrthonormalBasis]:
    if isinstance(basis, OrthonormalBasis):
        return [basis]
    if isinstance(basis, (int, np.integer)) and not isinstance(basis, bool):
        return [takenaka_malmquist(int(basis), lo, hi)]
    if isinstance(basis, Sequence) and not isinstance(basis, str) and len(basis) > 0:
        out: list[OrthonormalBasis] = []
        for b in basis:
            out += _as_bases(b, lo, hi)
        return out
    raise ParameterError(
        f"basis must be a size, an OrthonormalBasis or a non-empty sequence of them, got {basis!r}"
    )


def solve_limit(
    data: LimitData,
    *,
    verify: bool = True,
    tol: float = 1e-8,
    max_rounds: int = 25,
    cut_tol: float = 1e-4,
    cuts_per_signal: int = 6,
    active_tol: float = 2e-3,
    verify_tol: float = 0.01,
    solver_options: Mapping[str, Any] | None = None,
) -> LimitResult:
    """Solve the SOCP of one basis (cutting planes on the pulses), realize and verify ``K(Q)``.

    Parameters
    ----------
    data : LimitData
        From :func:`prepare`.
    verify : bool
        Verify the realized controller with :func:`synth.benchmark.evaluate.evaluate`.
    tol : float
        Clarabel gap and feasibility tolerances.
    max_rounds : int
        Cutting-plane rounds at most.
    cut_tol : float
        A pulse sample is cut when it exceeds its bound by more than this fraction of the limit.
    cuts_per_signal : int
        Cuts added per signal, pulse and side in one round (the largest local maxima).
    active_tol : float
        Relative slack under which a constraint is reported as binding.
    verify_tol : float
        Tolerance of the verified pulse ratios and comfort mismatch (grid tolerance).

    Returns
    -------
    LimitResult
        With a one-step history.
    """
    t0 = time.perf_counter()
    sol = _solve_socp(data, tol=tol, max_rounds=max_rounds, cut_tol=cut_tol, cuts_per_signal=cuts_per_signal,
                      solver_options=solver_options)
    theta = (sol.x.reshape(4, data.basis.size) * data.scale[:, None])
    K = youla_controller(data.G if data.Gd is None else data.Gd, data.K0, data.basis, theta)
    warnings: list[str] = []
    coef_norm = float(np.linalg.norm(sol.x))
    if coef_norm > 0.999 * COEF_NORM_MAX:
        warnings.append(
            f"scaled coefficient norm {coef_norm:.3g} reached its bound {COEF_NORM_MAX:.0e}: the problem is "
            "ill-conditioned (directions of Q the road does not excite; is the measurement noise modelled?)"
        )
    if sol.max_violation > data.frequency["decay_fraction"] and sol.iterations >= max_rounds:
        warnings.append(f"cutting planes stopped after {max_rounds} rounds with violation {sol.max_violation:.3g}")
    ver = _verify(data, K, sol.value, verify_tol) if verify else None
    if ver is not None and not ver.stable:
        warnings.append("the realized K(Q) does not stabilize the truck (numerically ill-conditioned realization)")
    elif ver is not None and ver.comfort_mismatch > verify_tol:
        warnings.append(
            f"affine comfort {sol.value:.4g} vs realized {ver.comfort_rms:.4g}: mismatch "
            f"{100 * ver.comfort_mismatch:.2f} % > {100 * verify_tol:g} % (ill-conditioned coefficients or grid)"
        )
    if ver is not None and ver.worst_peak_ratio > 1 + verify_tol:
        warnings.append(f"verified peak ratio {ver.worst_peak_ratio:.4f} ({ver.worst_peak}) exceeds 1 + {verify_tol:g}")
    pas = data.passive_rms
    imp = 1.0 - sol.value / pas if math.isfinite(pas) else float("nan")
    step = LimitStep(
        n_poles=data.basis.size, pole_range=(min(data.basis.poles), max(data.basis.poles)), value=sol.value,
        improvement=imp, coef_norm=coef_norm, cuts=sol.cuts, iterations=sol.iterations,
        seconds=time.perf_counter() - t0, verified_value=None if ver is None else ver.comfort_rms,
    )
    values = {c.name: c.value(sol.x) for c in data.cones}
    return LimitResult(
        problem=data.problem, basis=data.basis, value=sol.value, passive=pas, nominal=data.nominal_rms,
        improvement=imp, coefficients=theta, controller=K, active=_active(data, sol, active_tol),
        history=(step,), verification=ver, values=values, warnings=tuple(warnings), data=data,
    )


def limit(
    problem: LimitProblem | Any,
    basis: int | OrthonormalBasis | Sequence[int | OrthonormalBasis] = (10, 20, 30),
    *,
    pole_range: tuple[float, float] = (0.3, 1000.0),
    verify: bool = True,
    verify_all: bool = False,
    grid: Mapping[str, Any] | None = None,
    progress: Any = None,
    **solve_options: Any,
) -> LimitResult:
    """Limit of performance: minimal weighted comfort RMS over all stabilizing LTI controllers.

    Solves the Youla SOCP for every basis in `basis` (a size ``N``: Takenaka–Malmquist with N
    geometrically spaced real poles over `pole_range`, per measurement channel), smallest first,
    and returns the last one with the whole history as convergence evidence.

    Parameters
    ----------
    problem : LimitProblem or synth.benchmark.config.DesignConfig
    basis : int, OrthonormalBasis or sequence of them
    pole_range : (float, float)
        Range of the basis poles for integer sizes, rad/s.
    verify : bool
        Verify the final controller (:func:`synth.benchmark.evaluate.evaluate`).
    verify_all : bool
        Verify every basis size (slower).
    grid : mapping, optional
        Keyword arguments of :func:`prepare` (grid densities, horizon, steps).
    progress : callable, optional
        Called with a short message per basis size.
    **solve_options
        Keyword arguments of :func:`solve_limit`.

    Returns
    -------
    LimitResult

    Raises
    ------
    InfeasibleError
        No Q of the basis meets the bounds.
    SolverError
        Clarabel fails.
    """
    prob = _as_problem(problem)
    bases = _as_bases(basis, *pole_range)
    passive = _passive_reference(prob)
    history: list[LimitStep] = []
    result: LimitResult | None = None
    for i, b in enumerate(bases):
        t0 = time.perf_counter()
        if progress:
            progress(f"basis of {b.size} poles per channel")
        data = prepare(prob, b, _passive=passive, **dict(grid or {}))
        last = i == len(bases) - 1
        result = solve_limit(data, verify=verify and (last or verify_all), **solve_options)
        step = result.history[0]
        history.append(LimitStep(**{**step.__dict__, "seconds": time.perf_counter() - t0}))
    assert result is not None
    return LimitResult(**{**result.__dict__, "history": tuple(history)})


# =============================================================================================
# from limit to realizable design
# =============================================================================================
def force_map(data: LimitData, K: control.StateSpace) -> np.ndarray:
    """``A(jω)`` with ``u = A (y_w + n)``: the applied force per (road-driven measurement + noise).

    Continuous `K`: ``A = K/(1 - K G_yu)``; discrete `K` (a digital problem): the evaluation's
    model, ``A = h K_d/(1 - K_d G_d)`` with the exact sampled truck ``G_d`` and the hold ``h``.
    Shape ``(nω, 4)`` on the problem's grid.
    """
    from synth.lti.response import frequency_response

    fm = data.frequency
    omega = fm["omega"]
    if K.isdtime(strict=True):
        if "Gdy" not in fm:
            raise ParameterError("a discrete controller needs a digital limit problem (sample_time)")
        Kd = frequency_response(K, np.exp(1j * omega * float(K.dt)))[:, 0, :]
        return fm["hold"][:, None] * Kd / (1.0 - np.einsum("nk,nk->n", Kd, fm["Gdy"]))[:, None]
    names = list(fm["names"])
    Gyu = fm["Gu"][:, [names.index(m) for m in MEASUREMENTS]]
    Kj = frequency_response(K, 1j * omega)[:, 0, :]
    return Kj / (1.0 - np.einsum("nk,nk->n", Kj, Gyu))[:, None]


def closed_loop_rms(data: LimitData, A: np.ndarray) -> dict[str, np.ndarray]:
    """Comfort RMS and the RMS of every bounded signal of the problem for force maps ``A``.

    ``A`` (:func:`force_map`) has shape ``(nb, nω, 4)``: a batch of controllers at once (the
    tuner's finite differences); the values have shape ``(nb,)``.  Road (one-sided PSD, its tail
    beyond the grid) plus measurement noise (two-sided, over the noise band), as the cones.
    """
    fm = data.frequency
    omega, psd, Wv = fm["omega"], fm["psd"], fm["Wv"]
    names = list(fm["names"])
    Gw, Gu = fm["Gw"], fm["Gu"]
    wq = _trapezoid_weights(omega)
    band = omega <= data.problem.noise_band
    wn = _noise_weights(omega[band])
    inten = np.asarray(data.problem.noise)
    u_w = np.einsum("bnk,nk->bn", A, Gw[:, [names.index(m) for m in MEASUREMENTS]])  # force per road
    u_n = A  # force per noise

    alias = "gamma" in fm
    if alias:  # applied samples c = A/h (A = h c): the harmonics of the held force add |c|² γ
        h = fm["hold"]
        hs = np.where(np.abs(h) > 1e-300, h, 1.0)
        c_w2 = np.abs(u_w / hs) ** 2
        c_n2 = np.abs(u_n / hs[None, :, None]) ** 2
        gnames = list(fm["gamma_names"])

    def rms(zr: np.ndarray, zn: np.ndarray, name: str, road: bool = True) -> np.ndarray:
        var = np.sum(wq * psd * np.abs(zr) ** 2, axis=1) + _road_tail(omega, psd, zr) if road else 0.0
        var = var + np.sum(wn[None, :, None] * np.abs(zn[:, band]) ** 2 * inten, axis=(1, 2)) / math.pi
        if alias:
            g = fm["gamma"][:, gnames.index(name)]
            if road:
                var = var + np.sum(wq * psd * g * c_w2, axis=1)
            var = var + np.sum((wn * g[band])[None, :, None] * c_n2[:, band] * inten, axis=(1, 2)) / math.pi
        return np.sqrt(var)

    i = names.index("acc_cabin")
    out = {"rms_acc_cabin_w": rms((Gw[:, i] + Gu[:, i] * u_w) * Wv, Gu[None, :, i, None] * u_n * Wv[None, :, None],
                                  "acc_cabin_w")}
    for c in data.cones[1:]:
        if c.kind == "noise_force":
            out[c.name] = rms(u_w, u_n, "force_actuator", road=False)
        elif c.kind in ("sigma", "rms"):
            sname = c.name.split("_", 1)[1]
            if sname == "force_actuator":
                out[c.name] = rms(u_w, u_n, sname)
            else:
                j = names.index(sname)
                out[c.name] = rms(Gw[:, j] + Gu[:, j] * u_w, Gu[None, :, j, None] * u_n, sname)
    return out


def _fast_metrics(data: LimitData, K: control.StateSpace) -> dict[str, float]:
    """Comfort RMS, k·σ-bounded deflection σ's and noise force of a general controller on the grid."""
    out = {name: float(v[0]) for name, v in closed_loop_rms(data, force_map(data, K)[None]).items()}
    if data.sensitivity is not None:
        out["max_sensitivity"] = input_sensitivity_peak(data, K)
    return out


def _realization_metrics(data: LimitData, K: control.StateSpace) -> dict[str, float]:
    """:func:`_fast_metrics` plus the worst pulse peak ratio (for the reduction of a limit controller)."""
    out = _fast_metrics(data, K)
    if data.pulses:
        out["pulse_peak_ratio"] = max(pulse_peak_ratios(data, K).values())
    return out


def input_sensitivity_peak(data: LimitData, K: control.StateSpace) -> float:
    """Peak of ``|1/(1 - K G_yu)|`` on the sensitivity grid (a discrete `K` with the sampled truck)."""
    from synth.lti.response import frequency_response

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


def realize_limit(
    result: LimitResult,
    *,
    max_order: int = 14,
    tol: float = 0.05,
    methods: Sequence[str] = ("stability", "weighted", "balanced", "coprime"),
    bits: int = 12,
    delay_samples: int = 1,
) -> LimitRealization:
    """Feed the attaining controller through the realization chain and evaluate what survives.

    Closed-loop-aware reduction to ``n_c ≤ max_order`` (:func:`synth.realize.reduction.reduce_controller`
    with the comfort, σ and noise-force metrics of the limit problem, ``tol`` relative growth),
    Tustin at ``Ts(n_c)`` (eq. 4), one sample of computation delay, `bits`-bit quantized
    measurements; each form evaluated with :func:`synth.benchmark.evaluate.evaluate` on the problem's road and
    pulses.

    Returns
    -------
    LimitRealization

    Raises
    ------
    RealizationError
        No reduced controller of order ≤ `max_order` passes (from the reduction).
    """
    from synth.benchmark.spec import check_sample_time, sample_time
    from synth.lti.discretize import tustin
    from synth.benchmark.evaluate import evaluate
    from synth.benchmark.spec import measurement_quantizers
    from synth.realize.reduction import reduce_controller

    data = result.data
    if data is None:
        raise ParameterError("result has no problem data (result.data is None); compute it with synth.benchmark.limit")
    p = result.problem
    if p.sample_time is not None:  # the orders eq. 4 allows at the design's Ts
        max_order = min(max_order, max(n for n in range(15) if sample_time(n) <= p.sample_time * (1 + 1e-12)))
    names = list(data.G.output_labels)
    rows = [names.index("acc_cabin"), *[names.index(m) for m in MEASUREMENTS]]
    if p.sample_time is None:
        plant, K_full = data.G[rows, :], result.controller
        metrics = lambda K: _realization_metrics(data, K)  # noqa: E731
    else:
        # a digital K(Q) is reduced in the Tustin w-plane, where the sampled loop is a continuous
        # loop with the same stability (the bilinear map takes the unit disc onto the left half-plane)
        from synth.lti.discretize import from_tustin

        plant, K_full = from_tustin(data.Gd[rows, :]), from_tustin(result.controller)
        metrics = lambda K: _realization_metrics(data, tustin(K, p.sample_time))  # noqa: E731
    ref = metrics(K_full)
    red = reduce_controller(K_full, metrics=metrics, reference=ref, max_order=max_order, tol=tol,
                            methods=tuple(methods), plant=plant, direction="upper", strict=False)
    Kr = red.controller
    # a digital limit was designed for its own Ts (any order up to the one eq. 4 allows there)
    Ts = check_sample_time(Kr.nstates, p.sample_time) if p.sample_time is not None else sample_time(Kr.nstates)
    Kd = tustin(Kr, Ts)
    L = float(p.load)
    noise = dict(zip(MEASUREMENTS, p.noise))
    kw = dict(loads=(L,), v=p.v, roads=(p.road,), pulses=p.pulses, noise_band=p.noise_band,
              params_factors=dict(p.factors) or None, anti_alias=p.anti_alias)
    evs: dict[str, Any] = {}
    evs["limit"] = result.verification.evaluation if (result.verification and result.verification.evaluation) else \
        evaluate(result.controller, noise=noise, delay_samples=p.delay_samples, **kw)
    for name, K in (("reduced", Kr),):
        if p.sample_time is not None:  # the reduced digital controller is the discrete one
            continue
        try:
            evs[name] = evaluate(K, noise=noise, **kw)
        except UnstableError:
            evs[name] = None
    qs = measurement_quantizers(dict(zip(MEASUREMENTS, p.ranges)), bits=bits)
    try:
        evs["discrete"] = evaluate(Kd, quantizers=[qs[m] for m in MEASUREMENTS], delay_samples=delay_samples, **kw)
    except UnstableError:
        evs["discrete"] = None
    comfort, imp, worst, force, passed = {}, {}, {}, {}, {}
    for name, ev in evs.items():
        if ev is None:
            comfort[name], imp[name], worst[name], force[name], passed[name] = (
                float("inf"), float("-inf"), float("inf"), float("inf"), False)
            continue
        f = ev.figure("rms_acc_cabin_w", load=L, road=p.road)
        comfort[name], imp[name] = f.value, 1.0 - f.value / f.passive_value
        worst[name] = _worst_peak(ev, L, p.pulses, p.force_limit)[0]
        force[name] = max((ev.figure("peak_force_actuator", load=L, pulse=q).value for q in p.pulses), default=0.0)
        passed[name] = ev.passed
    comfort["passive"] = result.passive
    return LimitRealization(
        order=int(Kr.nstates), method=red.method, Ts=float(Ts), reduced=Kr, discrete=Kd, comfort_rms=comfort,
        improvement=imp, worst_peak_ratio=worst, peak_force=force, passed=passed, reduction_ok=bool(red.ok),
        evaluations=evs,
    )


# =============================================================================================
# full-information H2 bound (for the RMS-only problem)
# =============================================================================================
def full_information_h2(problem: LimitProblem, *, tol: float = 1e-9) -> float:
    """Full-information H2 optimum of the RMS-only problem: a lower bound of its Youla limit.

    The plant is the active truck driven by the rational road model (``problem.road_filter``, with
    Padé axle delays of ``problem.pade_order``), augmented with the Table 4 weight; the controller
    sees every state (truck, road filter, delays, weight) without noise.  For a strictly proper
    disturbance path the full-information optimum is attained by state feedback, an LMI in the
    Gramian ``X`` and ``Y = K X``:

    ``A X + X Aᵀ + B_u Y + Yᵀ B_uᵀ + B_w B_wᵀ ≼ 0``,  ``[[γ_s², C_s X + D_s Y], [·, X]] ≽ 0``,

    minimizing the weighted cabin variance subject to ``problem.rms_bounds``.  The measurement noise
    and the pulse constraints are not part of it (dropping them only lowers the bound).

    Returns
    -------
    float
        Optimal weighted cabin RMS, m/s².

    Raises
    ------
    ParameterError
        Without a road filter or Padé order (no finite-dimensional problem).
    """
    import cvxpy as cp

    from synth.benchmark.comfort import vertical_weight
    from synth.benchmark.road import axle_delays, pade_delay
    from synth.benchmark.truck import truck_model

    if problem.road_filter is None or problem.pade_order is None:
        raise ParameterError("full_information_h2 needs problem.road_filter and problem.pade_order (rational road)")
    params = problem.params()
    G = truck_model(params, active=True)
    tau_r, tau_t = (float(x) for x in axle_delays(params, problem.v))
    F = problem.road_filter
    Dr, Dt = pade_delay(tau_r, problem.pade_order), pade_delay(tau_t, problem.pade_order)
    # road: white -> F -> w1; w2 = Dr w1; w3 = Dt w1
    Fa, Fb, Fc, Fd = _mats(F)
    if np.any(Fd != 0):
        raise ParameterError("road_filter must be strictly proper (a white road height has infinite variance)")
    Ra, Rb, Rc, Rd = _mats(Dr)
    Ta, Tb, Tc, Td = _mats(Dt)
    nf, nr, nt = Fa.shape[0], Ra.shape[0], Ta.shape[0]
    nrd = nf + nr + nt
    Aroad = np.zeros((nrd, nrd))
    Aroad[:nf, :nf] = Fa
    Aroad[nf:nf + nr, :nf] = Rb @ Fc
    Aroad[nf:nf + nr, nf:nf + nr] = Ra
    Aroad[nf + nr:, :nf] = Tb @ Fc
    Aroad[nf + nr:, nf + nr:] = Ta
    Broad = np.vstack([Fb, np.zeros((nr + nt, 1))])
    Croad = np.vstack([
        np.hstack([Fc, np.zeros((1, nr + nt))]),
        np.hstack([Rd @ Fc, Rc, np.zeros((1, nt))]),
        np.hstack([Td @ Fc, np.zeros((1, nr)), Tc]),
    ])
    A, B, C, D = _mats(G)
    names = list(G.output_labels)
    W = control.ss(vertical_weight())
    Wa, Wb, Wc, Wd = _mats(W)
    n, nw_ = A.shape[0], Wa.shape[0]
    ia = names.index("acc_cabin")
    N = n + nrd + nw_
    Aa = np.zeros((N, N))
    Aa[:n, :n] = A
    Aa[:n, n:n + nrd] = B[:, :3] @ Croad
    Aa[n:n + nrd, n:n + nrd] = Aroad
    Aa[n + nrd:, :n] = Wb @ C[ia:ia + 1]
    Aa[n + nrd:, n:n + nrd] = Wb @ D[ia:ia + 1, :3] @ Croad
    Aa[n + nrd:, n + nrd:] = Wa
    Bu = np.vstack([B[:, 3:4], np.zeros((nrd, 1)), Wb @ D[ia:ia + 1, 3:4]])
    Bw = np.vstack([np.zeros((n, 1)), Broad, np.zeros((nw_, 1))])

    def out_row(name: str) -> tuple[np.ndarray, np.ndarray]:
        if name == "acc_cabin_w":
            c = np.hstack([Wd @ C[ia:ia + 1], Wd @ D[ia:ia + 1, :3] @ Croad, Wc])
            return c, Wd @ D[ia:ia + 1, 3:4]
        j = names.index(name)
        return np.hstack([C[j:j + 1], D[j:j + 1, :3] @ Croad, np.zeros((1, nw_))]), D[j:j + 1, 3:4]

    # state scaling: unit variance under the passive damper (conditioning of the LMI only)
    Ts_ = np.diag(1.0 / np.maximum(np.sqrt(np.abs(np.diag(_lyap_scale(Aa, Bu, Bw, params, C, names, n)))), 1e-12))
    Ti = np.linalg.inv(Ts_)
    As, Bus, Bws = Ts_ @ Aa @ Ti, Ts_ @ Bu, Ts_ @ Bw
    X = cp.Variable((N, N), symmetric=True)
    Y = cp.Variable((1, N))
    fs = 1e-5  # force in 100 kN units
    Bus_f = Bus / fs
    cons = [X >> 0]
    cons.append(As @ X + X @ As.T + Bus_f @ Y + Y.T @ Bus_f.T + Bws @ Bws.T << 0)
    gam = cp.Variable()

    def var_block(c: np.ndarray, d: np.ndarray, bound2: Any) -> Any:
        M = c @ Ti @ X + (d / fs) @ Y
        return cp.bmat([[cp.reshape(bound2, (1, 1), order="C"), M], [M.T, X]]) >> 0

    c, d = out_row("acc_cabin_w")
    oscale = 1.0
    cons.append(var_block(c / oscale, d / oscale, gam))
    for name, b in problem.rms_bounds:
        if name == "force_actuator":
            M = Y  # u = K x in 100 kN units
            cons.append(cp.bmat([[np.array([[(b * fs) ** 2]]), M], [M.T, X]]) >> 0)
        else:
            c, d = out_row(name)
            cons.append(var_block(c / b, d / b, cp.Constant(1.0)))
    prob = cp.Problem(cp.Minimize(gam), cons)
    try:
        prob.solve(solver=cp.CLARABEL, tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol, max_iter=500)
    except cp.error.SolverError as exc:
        raise SolverError(f"Clarabel failed on the full-information H2 LMI: {exc}", status="error") from exc
    if prob.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        raise InfeasibleError(f"full-information H2 problem infeasible (status {prob.status!r})",
                              objectives=[n for n, _ in problem.rms_bounds])
    if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
        raise SolverError(f"Clarabel returned status {prob.status!r} on the full-information H2 LMI", status=prob.status)
    return float(math.sqrt(max(gam.value, 0.0))) * oscale


def _lyap_scale(Aa: np.ndarray, Bu: np.ndarray, Bw: np.ndarray, params: Any, C: np.ndarray,
                names: list[str], n: int) -> np.ndarray:
    """Gramian of the augmented plant under a passive-damper feedback (for state scaling only)."""
    ir = names.index("rate_susp_rear")
    Kf = np.zeros((1, Aa.shape[0]))
    Kf[0, :n] = -float(params.b_sr) * C[ir, :n]
    Acl = Aa + Bu @ Kf
    P = scipy.linalg.solve_continuous_lyapunov(Acl, -Bw @ Bw.T)
    return P + 1e-12 * np.max(np.abs(np.diag(P))) * np.eye(P.shape[0])
