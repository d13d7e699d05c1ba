# Pareto sweep of problems/h2_default.yaml (a copy of it plus the sweep: section at the end; keep the
# two in step: tests/test_sweep.py checks that every point is the H2 default problem but for the swept
# weight). Run: synth sweep problems/sweep_default.yaml   (front under results/sweeps/sweep_default/)
#
# The two objectives are H2 norms from the same inputs, so each weighted sum is solved exactly and
# the points trace the true (convex) trade-off between comfort and rear working space / tire load.
name: sweep_default
description: Pareto front of the default design, comfort vs rear working space (weighted-sum sweep, exact for H2)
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
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort, force], weight: 1.0}
  - {name: working_space, kind: h2, w: [road, noise], z: [defl_susp_rear, defl_tire_rear], weight: 1.0}
solver:
  name: CLARABEL
  method: lmi                # as problems/default.yaml (the exact optimum destabilizes the unloaded truck)
  backoff: 0.01
  truncate: 1.0e-6
reduction: {max_order: 14, tol: 0.05}
discretization: {delay_samples: 1}
evaluation:
  loads: [1.0, 0.0]
  roads: [minor, motorway]
# 12 points, from comfort-first to working-space-first.
sweep:
  mode: grid
  axes:
    - target: working_space.weight
      values: [0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0]
  front: [comfort, working_space]
