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
    :func:`full_information_h2`, the full-information H2 lower bound.

The bases of the Youla parameter (continuous and discrete) are the toolkit's, :mod:`synth.youla.basis`
(re-exported here).

Digital limit
-------------
The continuous limit is the best any LTI controller can do; the controller the
benchmark accepts is digital: run at ``Ts`` behind a zero-order hold with one sample of computation
delay (docs/benchmark.md §5).  A continuous ``K(Q)`` holds a copy of the plant and cancels its modes, and
such a controller does not survive Tustin's frequency warping and the hold (seen: a stable designed
loop whose Tustin realization with the delay is unstable).  So the digital limit parametrizes the
*sampled* loop exactly:

* ``Gd``: the truck discretized with a ZOH at ``Ts`` (exact at the samples), with the computation
  delay as a buffer of past commands (:func:`synth.lti.sampled.sampled_plant`); the measurement at
  ``t_k`` is taken just before the hold switches (its feedthrough sees the previous force): the one
  convention of the sampled-data kernel :mod:`synth.lti.sampled`;
* ``K0d``: Tustin of the emulated damper at the gain with the most stable sampled loop (or any
  given stabilizing discrete controller);
* ``Q(z)``: a discrete Takenaka–Malmquist basis (:class:`DiscreteBasis`), orthonormal in H2 of the
  disc, with the continuous basis poles mapped by ``a = e^{-p Ts}``;
* ``K(Q)`` (:func:`synth.benchmark.limit.youla_controller` on ``Gd``) is a discrete controller and the
  sampled loop is stable for every stable ``Q``.

The pulse constraints are exact: the responses are computed by the kernel's sampled-data simulation
(:func:`synth.lti.sampled.simulate`: exact ZOH response of the continuous truck, reconstructed on a
fine grid between the samples), linear in the coefficients because the lifted loop is LTI in the
sample index.  The RMS cones use the
evaluation's exact sampled-data model of a digital loop (:func:`synth.benchmark.evaluate.evaluate`): the exact
sampled loop (a road component at any ω enters the samples as ``y_w(jω) e^{jωkTs}``, folded by the
periodic maps), the fundamental of the held force ``e^{-jωTs d} ZOH(jω) c`` and all its harmonics at
``ω + m ω_s`` in closed form (:mod:`synth.lti.aliasing`: ``|c|² γ`` per signal, one more cone row per
signal and frequency), the road band continued above the grid by whole sampling periods; in it
``K(Q)`` is exactly affine, so the digital limit stays one convex program.  Its one approximation
is the frequency grid (and the road tail beyond it, ≈ 0.1 % of the variance).  The result is the
best design found in the finite basis: an upper bound on the best attainable cost (its convergence
in the number of poles is reported), not a certificate of the optimum.  The realized controller is
verified by the sampled-data evaluation, an independent path (evaluation code, its own grid,
pole-image refinement and tail).  The input-sensitivity bound uses the exact discrete loop.
"""

from __future__ import annotations

from synth.benchmark.limit.bounds import full_information_h2
from synth.benchmark.limit.closed_loop import closed_loop_rms, force_map, input_sensitivity_norm, input_sensitivity_peak
from synth.benchmark.limit.data import FrequencyMaps, LimitData, PulseSpec, SensitivityData, SpecBound, SpecModel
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
from synth.youla.basis import DiscreteBasis, OrthonormalBasis, discrete_basis, laguerre, takenaka_malmquist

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
    "input_sensitivity_norm",
    "input_sensitivity_peak",
    "pulse_peak_ratios",
    "sensitivity_grid",
    "DiscreteBasis",
    "discrete_basis",
]
