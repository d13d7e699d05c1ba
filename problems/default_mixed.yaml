# A measured alternative (issue 13): H2 comfort + pulse energy-to-peak penalties + delay
# robustness, one exact LQG problem on the 10-DOF truck (designs in ~1 s).
#
#  - design.delay: the realized controller's computation delay + hold, 1.5 Ts (Ts from eq. 4 at the
#    order the reduction reaches), as a 2nd-order Padé model in series with the actuator command;
#    the pipeline designs at Ts(14), reduces, and redesigns at Ts(n_c) (docs/synthesis.md).
#  - pulse_model.form: energy: one unit-energy input per Table 2 pulse through the exact split of the
#    rounded pulse (synth/benchmark/pulse_bounds.py): the H2 norm of a single output from it bounds
#    that output's pulse peak (energy-to-peak = generalized H2 for one output). Every objective takes
#    the same inputs [road, noise, pulse], so the weighted sum of squared H2 norms is ONE LQG problem
#    (the exact Riccati path): a Lagrangian of the pulse-bounded problem, pulse_model.weight and
#    weights.z_gains the multipliers (chosen by a coarse search judged by the realized evaluation,
#    loaded truck, reduced form: docs/synthesis.md "Delay-aware and pulse-aware design").
#
# MEASURED: realized n_c = 9, Ts = 5.24 ms, stable with the delay (spectral
# radius 0.99863); loaded, discrete: -13.4 % comfort, the rear tire lifts off on the tiny, small and
# medium pulses and the medium pulse needs 165 kN (4 limits missed); unloaded +167 % (32 missed).
# The LMI H2 design (problems/h2_default.yaml) gains -17.5 % loaded (5 missed); problems/default.yaml
# refines its realized controller until every loaded limit holds (docs/synthesis.md).
name: default_mixed
description: H2 comfort + pulse energy-to-peak penalties + delay-aware design (exact LQG), loaded truck, 25 m/s
truck:
  load: 1.0
  design_dof: 10
speed: 25.0
road:
  class: minor
  filter_order: 3
  delays: {treatment: pade, order: 1}
pulse_model: {form: energy, split: 1, weight: 0.03}
noise: {bits: 12, scale: 30.0}
weights:
  force_scale: 100000.0
  z_gains: {defl_tire_rear: 2.0}
design:
  delay: {model: pade, order: 2, lag_samples: 1.5, iterate: 2}
objectives:
  - {name: comfort, kind: h2, w: [road, noise, pulse], z: [comfort, force], weight: 1.0}
  - {name: working_space, kind: h2, w: [road, noise, pulse], z: [defl_susp_rear, defl_tire_rear], weight: 1.0}
solver:
  name: CLARABEL
  method: auto
  backoff: 0.01
reduction: {max_order: 14, tol: 0.05}
discretization: {delay_samples: 1}
evaluation:
  loads: [1.0, 0.0]
  roads: [minor, motorway]
