# The default design of the DAF tractor-semitrailer active rear suspension benchmark (`make run`).
#
# 1. H2 by LMI on the 10-DOF loaded truck (the design of problems/h2_default.yaml): comfort (Table 4
#    weighted cabin acceleration + force / 100 kN) and rear working space (rear suspension and tire
#    deflection / their Table 5/6 limits), from the shaped minor road and the 12-bit noise; reduced to
#    n_c <= 14, Tustin at Ts(n_c) (eq. 4), one-sample computation delay.
# 2. design.refine: the REALIZED discrete controller (same order and Ts) moved by trust-region convex
#    steps on the exact sampled-data loop with the delay (synth/benchmark/refine.py, docs/synthesis.md
#    "Refinement of the realized controller"): every Table 2 pulse peak within its effective limit, the
#    3-sigma rule on the stochastic road, the noise-driven force, the input-sensitivity peak <= 2.5 (robustness
#    to the delay and the hold) and the controller pole radii <= 0.998, held first (elastic), then the
#    comfort RMS minimized holding them all; the result is checked by the independent evaluation with the
#    12-bit converters and refined again with raised margins where a pulse limit is exceeded.
#
# A loaded-truck design that stays robust unloaded: the refinement holds the unloaded truck's loop stable
# with |S| <= 2.5 (design.refine.robust_loads) but none of its limits; evaluated loaded and unloaded (the
# discrete controller the benchmark runs). problems/scheduled_*.yaml design one controller for every load
# (docs/schedule.md).
name: default
description: H2 LMI design + sequential convex refinement of the realized controller (pulses, 3 sigma, |S| <= 2.5), loaded truck, robust unloaded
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
  # robust_loads: the unloaded truck's sampled loop must stay stable with |S| <= 2.5 (measured before the
  # second-order correction: 1.2 points of loaded comfort; without it the refined controller destabilizes
  # the unloaded truck)
  # (session 8, the same code: from the exact Riccati H2 start, solver.method: auto with refine.pull_poles and
  # refine.restore, -20.6 % loaded in 500 s; from this LMI start -21.4 % in 762 s, both on a shared machine)
  refine: {iterations: 25, max_sensitivity: 2.5, trust: 0.3, penalty: 30.0, pole_radius: 0.998, robust_loads: [0.0]}
evaluation:
  loads: [1.0, 0.0]
  roads: [minor, motorway]
  forms: [discrete]
