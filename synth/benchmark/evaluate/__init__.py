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

Modules (one concern each):

``constants``
    signal names and tables, default pass rules, grid settings;
``figures``
    the result types :class:`Scenario`, :class:`Figure`, :class:`Evaluation`;
``stats``
    Gaussian statistics (power, exceedance probability, ISO exposure);
``sampled``
    :func:`simulate_sampled_data`, one sampled-data run on the toolkit's kernel;
``controller``
    validation of the controller forms;
``models``
    cached truck models, roads, weights, limits; closed-loop poles and stability;
``stochastic``
    the spectral evaluation on the Table 1 roads;
``pulses``
    the Table 2 pulse simulations;
``passive``
    the passive truck's figures and the assembly of a form's figures;
``driver``
    :func:`evaluate` and :func:`evaluate_forms`.
"""

from __future__ import annotations

from synth.benchmark.evaluate.constants import (
    DEFAULT_FORCE_LIMIT,
    DEFAULT_MAX_EXCEEDANCE,
    DEFLECTIONS,
    MEASUREMENTS,
)
from synth.benchmark.evaluate.driver import evaluate, evaluate_forms
from synth.benchmark.evaluate.figures import Evaluation, Figure, Scenario
from synth.benchmark.evaluate.sampled import SampledDataResponse, simulate_sampled_data
from synth.benchmark.evaluate.stats import (
    GaussianPower,
    exceedance_probability,
    gaussian_power,
    iso_exposure_hours,
)
from synth.lti.plant import close_loop
from synth.lti.response import frequency_grid, frequency_response, peak, simulate_lti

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
    "evaluate_forms",
    "SampledDataResponse",
    "DEFAULT_FORCE_LIMIT",
    "DEFAULT_MAX_EXCEEDANCE",
]
