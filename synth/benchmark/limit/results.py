"""Result types of the limit: active constraints, the verification, convergence steps, the
realization and :class:`LimitResult`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from synth.benchmark.limit.problem import LimitProblem
from synth.youla.basis import OrthonormalBasis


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
        Stable, every verified pulse peak and k·σ within its limit (ratio ≤ 1, no tolerance, as the
        evaluation judges a limit) and the comfort mismatch ≤ tol.
    tol : float
        Tolerance of the comfort mismatch (the affine design model against the verification).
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
