"""Data of the convex limit problem: the second-order cones, the pulse data and :class:`LimitData`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from synth.benchmark.limit.problem import LimitProblem
from synth.exceptions import SignalError
from synth.youla.basis import OrthonormalBasis


# =============================================================================================
# data of the convex problem
# =============================================================================================
@dataclass(frozen=True)
class FrequencyMaps:
    """Nominal closed-loop maps of the limit problem on its frequency grid (:func:`prepare`).

    Every closed-loop map is affine in the Youla parameter ``Q`` (docs/limit.md): for an output ``z``,
    ``z = (Z_w + Z_v Q E_w) w + (Z_n + Z_v Q E_n) n`` per frequency.  Shapes: ``n`` frequencies,
    ``p`` truck outputs (:attr:`names`), 4 measurements.  Forces in N, deflections in m, accelerations
    in m/s², per unit road height (m) or per unit measurement noise.

    Attributes
    ----------
    omega : numpy.ndarray
        Frequency grid, rad/s, ``(n,)``.
    names : tuple of str
        Truck output names, the columns of the ``(n, p)`` maps.
    Z_w, Z_v : numpy.ndarray
        Nominal output per road (``(n, p)``) and per Youla output ``v`` (``(n, p)``).
    Z_n : numpy.ndarray
        Nominal output per measurement noise, ``(n, p, 4)``.
    E_w, E_n : numpy.ndarray
        Youla input ``e`` per road ``(n, 4)`` and per noise ``(n, 4, 4)``.
    u_w, u_n, u_v : numpy.ndarray
        Applied force per road ``(n,)``, noise ``(n, 4)`` and ``v`` ``(n,)``.
    Wv : numpy.ndarray
        Table 4 vertical comfort weight, ``(n,)``.
    Gw, Gu : numpy.ndarray
        Open-loop truck outputs per road (with the axle delays) and per force, ``(n, p)``.
    Gdy, hold, c_w, c_n, Sd : numpy.ndarray or None
        Digital design only: the sampled truck's measurements per command ``(n, 4)``, the hold and
        delay ``(n,)``, the command per road ``(n,)`` and per noise ``(n, 4)``, the sampled
        sensitivity ``(n,)``.
    gamma : numpy.ndarray or None
        Digital design with aliasing: alias factors of the held force per signal, ``(n, len(gamma_names))``.
    gamma_names : tuple of str
        Signals of the columns of `gamma` (empty without aliasing).
    phi : numpy.ndarray or None
        Basis responses on the grid, ``(n, N)`` (set by :func:`prepare`).
    psd : numpy.ndarray or None
        Road PSD on the grid, m²/(rad/s) (set by :func:`prepare`).
    r : numpy.ndarray or None
        Road vector ``[1, e^{-jωτ_r}, e^{-jωτ_t}]`` (or the rational road's), ``(n, 3)`` (set by :func:`prepare`).
    """

    omega: np.ndarray
    names: tuple[str, ...]
    Z_w: np.ndarray
    Z_n: np.ndarray
    Z_v: np.ndarray
    E_w: np.ndarray
    E_n: np.ndarray
    u_w: np.ndarray
    u_n: np.ndarray
    u_v: np.ndarray
    Wv: np.ndarray
    Gw: np.ndarray
    Gu: np.ndarray
    Gdy: np.ndarray | None = None
    hold: np.ndarray | None = None
    c_w: np.ndarray | None = None
    c_n: np.ndarray | None = None
    Sd: np.ndarray | None = None
    gamma: np.ndarray | None = None
    gamma_names: tuple[str, ...] = ()
    phi: np.ndarray | None = None
    psd: np.ndarray | None = None
    r: np.ndarray | None = None

    def index(self, name: str) -> int:
        """Column of the truck output `name` in the ``(n, p)`` maps."""
        try:
            return self.names.index(name)
        except ValueError:
            raise SignalError(f"name {name!r} is not a truck output; outputs are {list(self.names)}") from None

    def indices(self, names: tuple[str, ...] | list[str]) -> list[int]:
        """Columns of several truck outputs, in the order given."""
        return [self.index(n) for n in names]

    def gamma_of(self, name: str) -> np.ndarray:
        """Alias factor column of the signal `name` (digital design with aliasing)."""
        if self.gamma is None or name not in self.gamma_names:
            raise SignalError(f"no alias factor for {name!r}; signals with one are {list(self.gamma_names)}")
        return self.gamma[:, self.gamma_names.index(name)]


@dataclass(frozen=True)
class SensitivityData:
    """Input sensitivity of the Youla loop on its grid: ``S(jω) = s0 + M @ θ̃`` (:func:`prepare`).

    Attributes
    ----------
    omega : numpy.ndarray
        Grid, rad/s (:func:`sensitivity_grid`).
    s0 : numpy.ndarray
        Nominal sensitivity, ``(n,)`` complex.
    M : numpy.ndarray
        Its affine part per scaled coefficient, ``(n, 4 N)`` complex.
    bound : float
        Upper bound on ``|S|`` (the problem's ``max_sensitivity``).
    """

    omega: np.ndarray
    s0: np.ndarray
    M: np.ndarray
    bound: float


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
class PulseSpec:
    """One Table 2 pulse of a limit problem, before any controller: the fine grid, the road inputs on
    it and the effective peak limits of :data:`PEAK_SIGNALS` with the design's tightening.

    Attributes
    ----------
    pulse : str
        Table 2 pulse name.
    t : numpy.ndarray
        Fine simulation grid from 0, s, ``(T,)`` (whole samples of ``substeps`` steps for a digital problem).
    w : numpy.ndarray
        Road heights under the front, rear and trailer axles on `t`, m, ``(T, 3)``.
    dt : float
        Fine step, s.
    substeps : int
        Fine steps per sample (1 for a continuous problem).
    t_decay : float
        Start of the decay window, s.
    upper, lower : numpy.ndarray
        Effective limits per signal (SI units; lower ones negative), ``(S,)``.
    margin_upper, margin_lower : numpy.ndarray
        The design's tightening of each limit (fractions), ``(S,)``.
    passive_upper, passive_lower : numpy.ndarray
        The passive truck's largest / smallest sample of each signal on `t` (0 for the force): no margin
        tightens a limit beyond it (docs/benchmark.md §4).
    """

    pulse: str
    t: np.ndarray
    w: np.ndarray
    dt: float
    substeps: int
    t_decay: float
    upper: np.ndarray
    lower: np.ndarray
    margin_upper: np.ndarray
    margin_lower: np.ndarray
    passive_upper: np.ndarray
    passive_lower: np.ndarray

    @property
    def n_fine(self) -> int:
        """Fine steps of the horizon."""
        return int(self.t.size)


@dataclass(frozen=True)
class SpecBound:
    """One RMS bound of a limit problem: ``name`` (e.g. ``"sigma_defl_susp_rear"``), the signal it
    bounds, its kind (``"sigma"``, ``"rms"``, ``"noise_force"``) and the bound (SI units)."""

    name: str
    signal: str
    kind: str
    bound: float


@dataclass(frozen=True)
class SpecModel:
    """The spec of one :class:`LimitProblem` as a controller sees it, independent of any Youla basis.

    Shared by the limit (:func:`prepare` adds a basis to it) and the tuner
    (:mod:`synth.benchmark.tune`): the truck model, the nominal controller and its loop maps on the
    frequency grid, the road, the RMS bounds, the pulses and the passive reference.

    Attributes
    ----------
    problem : LimitProblem
    G : control.StateSpace
        Active 10-DOF truck (with the anti-alias filter where the problem has one).
    Gd : control.StateSpace or None
        Digital problem: the sampled truck (ZOH, delay).
    K0 : control.StateSpace
        Nominal stabilizing controller (discrete for a digital problem).
    nominal_poles : numpy.ndarray
        Eigenvalues of the nominal loop (discrete: in z).
    frequency : FrequencyMaps
        Nominal loop maps on the grid, with the road PSD and road vector (no basis responses).
    bounds : tuple of SpecBound
        The RMS bounds, in the order of the cones.
    pulses : tuple of PulseSpec
    passive : Any
        The passive truck's :class:`synth.benchmark.evaluate.Evaluation` at this problem.
    passive_rms : float
        Passive weighted cabin RMS, m/s² (nan with a rational road filter).
    passive_sigma : mapping of str to float
        Passive σ of every k·σ-bounded deflection, m.
    """

    problem: LimitProblem
    G: control.StateSpace
    Gd: control.StateSpace | None
    K0: control.StateSpace
    nominal_poles: np.ndarray
    frequency: FrequencyMaps = field(repr=False)
    bounds: tuple[SpecBound, ...]
    pulses: tuple[PulseSpec, ...] = field(repr=False)
    passive: Any = field(repr=False)
    passive_rms: float
    passive_sigma: Mapping[str, float]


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
    K0 : control.StateSpace
        Nominal controller (discrete for a digital design).
    G : control.StateSpace
        Active truck model (continuous).
    passive_sigma : mapping of str to float
        Passive truck's σ of every k·σ-bounded deflection, m.
    frequency : FrequencyMaps
        Nominal closed-loop maps on the grid, with the basis responses, road PSD and road vector.
    decay_fraction : float
        Fraction of each peak a pulse response may keep at the end of the horizon.
    sensitivity : SensitivityData or None
        Input-sensitivity data (None without ``problem.max_sensitivity``).
    Gd : control.StateSpace or None
        Digital design: the sampled truck.
    model : SpecModel
        The basis-free spec model the data was built on.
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
    frequency: FrequencyMaps = field(repr=False)
    #: fraction of each peak the response may keep at the end of the horizon (decay constraint)
    decay_fraction: float = 0.05
    #: input sensitivity on its grid, ``S(jω) = s0 + M @ θ̃`` (None without max_sensitivity)
    sensitivity: SensitivityData | None = field(repr=False, default=None)
    #: digital design: the sampled truck (:func:`synth.lti.sampled.sampled_plant`); `K0` is then
    #: the discrete nominal controller and `basis` a :class:`synth.youla.basis.DiscreteBasis`
    Gd: control.StateSpace | None = None
    #: the basis-free spec model the data was built on (shared with the tuner)
    model: SpecModel | None = field(repr=False, default=None)
