# A mixed multiobjective design (the paper's section 6 formulation) on the 10-DOF truck, delay-aware:
#   - minimize the H2 norm from road and 12-bit noise to weighted comfort and force (comfort),
#   - subject to a generalized-H2 (energy-to-peak) bound on the normalized rear tire deflection for
#     the medium Table 2 pulse (pulse_model.form: energy: the rounded pulse is exactly a known filter
#     driven by a finite-energy signal, so the bound × 1 bounds the pulse peak per unit of the
#     tire's smaller limit, 24 mm; synth/benchmark/pulse_bounds.py, docs/synthesis.md),
#   - with the computation delay + hold (1.5 Ts) as a Padé model in series with the actuator
#     command (design.delay), redesigned at Ts(n_c) of the reduced order.
# Different inputs per objective: the SGC LMIs (one shared Lyapunov matrix: the bound holds, the
# combination is conservative; compare the LMI bound with the verified value in the summary).
# Before issue 13 this problem was designed on the 4-DOF model with a *-norm bound and no delay
# model, and its realized loop was unstable with the one-sample delay (spectral radius 1.91, exit 3).
name: mixed
description: mixed H2 / generalized-H2 pulse bound design, delay-aware, 10-DOF, loaded truck, 25 m/s
truck: {load: 1.0, design_dof: 10}
speed: 25.0
road: {class: minor, filter_order: 3, delays: {treatment: pade, order: 1}}
pulse_model: {form: energy, pulses: [medium], split: 1}
noise: {bits: 12, scale: 30.0}
design:
  delay: {model: pade, order: 2, lag_samples: 1.5, iterate: 1}
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort, force], weight: 1.0}
  - {name: rear_tire_pulse, kind: genh2, w: [pulse], z: [defl_tire_rear], bound: 6.0}
# refine: off — the SGC LMI controller (31 states). With the Youla refinement (refine: auto) the design is
# tight (bounds = verified) and takes 19 s instead of ~450 s, but its 100+-state controller does not survive
# the reduction with the delay: n_c 13 at 8.76 ms and n_c 10 at 6 ms both realized unstable loops
# (spectral radius 1.000769, exit 3; measured after merging issue 12's refinement).
solver: {truncate: 1.0e-6, refine: false}
evaluation: {loads: [1.0, 0.0], roads: [minor], forms: [reduced, discrete]}
reduction: {max_order: 14, tol: 0.05}
