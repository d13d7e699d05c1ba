# The default design (problems/default.yaml: H2 comfort + rear working space by LMI, reduced to
# n_c <= 14, Tustin at Ts(n_c), one-sample delay) followed by the refinement of its REALIZED
# controller (design.refine, synth/benchmark/refine.py, docs/synthesis.md "Refinement of the
# realized controller"): trust-region convex steps on the exact sampled-data loop with the delay,
# same order and Ts, every Table 2 pulse peak, k-sigma and noise-force bound, the input-sensitivity
# peak <= 2.5 and the controller pole radii <= 0.998 held (elastic, feasibility first), comfort
# minimized; a step is kept only if the merit improves.
#
# Evaluated: the refined discrete controller (the one the benchmark runs), loaded truck (the
# refinement's design load). The full-order and reduced forms are the convex design before the
# refinement (problems/default.yaml evaluates them).
name: mixed_default
description: H2 LMI design + sequential convex refinement of the realized controller (pulses, |S| <= 2.5), loaded truck
truck:
  load: 1.0
  design_dof: 10
speed: 25.0
road:
  class: minor
  filter_order: 3
  delays: {treatment: pade, order: 1}
noise: {bits: 12, scale: 30.0}
weights:
  force_scale: 100000.0
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort, force], weight: 1.0}
  - {name: working_space, kind: h2, w: [road, noise], z: [defl_susp_rear, defl_tire_rear], weight: 1.0}
solver:
  name: CLARABEL
  method: lmi
  backoff: 0.01
  truncate: 1.0e-6
reduction: {max_order: 14, tol: 0.05}
discretization: {delay_samples: 1}
design:
  refine: {iterations: 25, max_sensitivity: 2.5, trust: 0.3, penalty: 30.0, pole_radius: 0.998}
evaluation:
  loads: [1.0]
  roads: [minor, motorway]
  forms: [discrete]
