# The robust baseline of the load-scheduled design (issue 14, docs/schedule.md): the H2 default problem
# (problems/h2_default.yaml) evaluated at the five schedule loads; `synth tune problems/robust_baseline.yaml --loads 0,0.25,0.5,0.75,1`
# tunes ONE fixed controller for all of them, to set beside the scheduled K(θ) of problems/scheduled.yaml.
#
# problems/h2_default.yaml:
#
# H2 (LQG-type) design on the 10-DOF truck, loaded, 25 m/s, minor road (Table 1), exact-delay
# evaluation. Two H2 objectives from the shaped road noise and the 12-bit measurement noise:
#   comfort:       the Table-4-weighted cabin vertical acceleration and the actuator force
#                  normalized by 100 kN (Table 7),
#   working_space: the rear suspension and rear tire deflections normalized by their Table 5/6
#                  limits (smaller side); these bind first (docs/benchmark.md §7), so this objective
#                  carries the trade-off between comfort and working space / tire load.
# H2 channels with the same inputs share one closed-loop Gramian, so the weighted sum is solved
# exactly (bounds tight to the verified values; see synth/lmi.py); problems/sweep_default.yaml
# sweeps the working-space weight for the Pareto front.
# Robustness to the one-sample computation delay and to the load is verified afterwards:
# the sampled-data loop with the delay, and the evaluation loaded AND unloaded.
name: robust_baseline
description: the robust (unscheduled) baseline of issue 14 - H2 default problem, one fixed controller evaluated at the five schedule loads (h2_default.yaml problem)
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
  backoff: 0.01
  truncate: 1.0e-6
reduction: {max_order: 14, tol: 0.05}
discretization: {delay_samples: 1}
evaluation:
  loads: [0.0, 0.25, 0.5, 0.75, 1.0]
  roads: [minor, motorway]
