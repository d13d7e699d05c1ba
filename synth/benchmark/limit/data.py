"""Data of the convex limit problem: the second-order cones, the pulse data and :class:`LimitData`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import control
import numpy as np

from synth.benchmark.limit.basis import OrthonormalBasis
from synth.benchmark.limit.problem import LimitProblem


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
    #: digital design: the sampled truck (:func:`synth.benchmark.limit.digital.sampled_plant`); `K0` is then
    #: the discrete nominal controller and `basis` a :class:`synth.benchmark.limit.digital.DiscreteBasis`
    Gd: control.StateSpace | None = None
