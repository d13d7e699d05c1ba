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

Modules (one concern each):

``problem``
    :class:`LimitProblem`, the bounded signal sets and the design margins;
``basis``
    orthonormal bases of the Youla parameter (Takenaka–Malmquist, Laguerre);
``youla``
    the nominal controller ``K0`` and the realization of ``K(Q)``;
``data``
    :class:`LimitData`, the cones and the pulse data of the convex problem;
``frequency``
    road vector, PSD, quadrature, grids, frequency maps and cones;
``pulses``
    pulse responses (continuous and sampled-data), effective peak limits;
``prepare``
    :func:`prepare`: the data of one problem and basis;
``results``
    the result types;
``solve``
    the cutting-plane SOCP and the verification of its controller;
``drivers``
    :func:`solve_limit` and :func:`limit`;
``closed_loop``
    closed-loop RMS and force maps on the limit data (shared with the tuner);
``realize``
    :func:`realize_limit`: reduction, Tustin and evaluation of the attaining controller;
``bounds``
    :func:`full_information_h2`, the full-information H2 lower bound;
``digital``
    the discrete basis of a digital limit (sample time ``Ts`` with the one-sample delay).
"""

from __future__ import annotations

from synth.benchmark.limit.basis import laguerre, OrthonormalBasis, takenaka_malmquist
from synth.benchmark.limit.bounds import full_information_h2
from synth.benchmark.limit.closed_loop import closed_loop_rms, force_map, input_sensitivity_peak
from synth.benchmark.limit.data import FrequencyMaps, LimitData, PulseSpec, SensitivityData, SpecBound, SpecModel
from synth.benchmark.limit.digital import discrete_basis, DiscreteBasis
from synth.benchmark.limit.drivers import limit, solve_limit
from synth.benchmark.limit.prepare import prepare, sensitivity_grid, spec_model
from synth.benchmark.limit.problem import (
    COEF_NORM_MAX,
    DESIGN_MARGIN,
    LimitProblem,
    PEAK_MARGIN,
    PEAK_SIGNALS,
    STOCHASTIC_SIGNALS,
)
from synth.benchmark.limit.pulses import pulse_peak_ratios
from synth.benchmark.limit.realize import realize_limit
from synth.benchmark.limit.results import (
    ActiveConstraint,
    LimitRealization,
    LimitResult,
    LimitStep,
    LimitVerification,
)
from synth.benchmark.limit.youla import nominal_controller, youla_controller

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
    "FrequencyMaps",
    "SensitivityData",
    "SpecModel",
    "SpecBound",
    "PulseSpec",
    "spec_model",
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
    "DESIGN_MARGIN",
    "PEAK_MARGIN",
    "COEF_NORM_MAX",
    "force_map",
    "closed_loop_rms",
    "input_sensitivity_peak",
    "pulse_peak_ratios",
    "sensitivity_grid",
    "DiscreteBasis",
    "discrete_basis",
]
