# The Pareto front of the 10-DOF loaded truck (issue 13 item 5): comfort against the rear working
# space / tire load, every point designed delay-aware and solved exactly, then realized and evaluated.
#
# The objectives of problems/h2_default.yaml (H2 comfort + force, H2 rear working space / tire
# deflection) with the working-space weight swept over 12 values. What differs from h2_default.yaml:
#   solver.method auto  — each weighted sum of H2 norms with shared inputs is ONE H2 problem, solved
#                         exactly by the Riccati path (seconds, not minutes of LMI solving);
#   design.delay        — the computation delay + hold of the realized controller (1.5 Ts, Ts from
#                         eq. 4 at the order the reduction reaches) as a 2nd-order Padé model in series
#                         with the actuator command, iterated on Ts(n_c): every point realizes stable
#                         with the one-sample delay (the delay-blind LMI front lost one point to it);
#   evaluation.loads    — the loaded truck only: the front is a loaded-truck trade-off. The exact
#                         designs of small working-space weights do not stabilize the UNLOADED truck
#                         (measured); the load-robust designs are issue 14's subject.
# Run: synth sweep problems/front.yaml -j 2   (front under results/sweeps/front/). Besides the front
# of the two verified H2 norms (pareto.png) the sweep writes spec_front.png: realized comfort against
# the worst pulse working-space / tire-load ratio, with the passive truck and the limits of performance
# (results/limit/) beside the points.
name: front
description: Pareto front of the loaded truck, delay-aware exact H2 designs, comfort vs rear working space / tire load
truck:
  load: 1.0
  design_dof: 10
speed: 25.0
road:
  class: minor
  filter_order: 3            # design only (evaluation uses the exact PSD of eq. 2)
  delays: {treatment: pade, order: 1}
noise: {bits: 12, scale: 30.0}
weights:
  force_scale: 100000.0
design:
  delay: {model: pade, order: 2, lag_samples: 1.5, iterate: 2}
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort, force], weight: 1.0}
  - {name: working_space, kind: h2, w: [road, noise], z: [defl_susp_rear, defl_tire_rear], weight: 1.0}
solver:
  name: CLARABEL
  method: auto
  backoff: 0.01
  truncate: 1.0e-6
reduction: {max_order: 14, tol: 0.05}
discretization: {delay_samples: 1}
evaluation:
  loads: [1.0]
  roads: [minor, motorway]
# 12 points, from comfort-first to working-space-first.
sweep:
  mode: grid
  axes:
    - target: working_space.weight
      values: [0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0]
  front: [comfort, working_space]
