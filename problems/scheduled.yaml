# One controller for every load (issue 14): a load-scheduled K(θ) over the trailer load fraction
# θ ∈ [0, 1] (measured: load sensors or the air-spring pressure; constant during a trip).
#
# The design problem of problems/h2_default.yaml; the LMI stage (synth run) designs for the upper end of
# the range (the loaded truck). `synth tune problems/scheduled.yaml --controller <fixed controller>`
# starts the schedule from that fixed controller (x1 = 0), tunes x(θ) = x0 + θ x1 jointly at
# schedule.loads against the spec of each load, certifies closed-loop stability for every θ in the
# range and evaluates K(θ) at each load beside the fixed start (docs/schedule.md).
name: scheduled
description: load-scheduled K(θ), θ ∈ [0, 1], on the design problem of h2_default.yaml
truck:
  load: [0.0, 1.0]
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
  backoff: 0.01
  truncate: 1.0e-6
reduction: {max_order: 14, tol: 0.05}
discretization: {delay_samples: 1}
evaluation:
  loads: [1.0, 0.0]
  roads: [minor, motorway]
schedule:
  loads: [0.0, 0.25, 0.5, 0.75, 1.0]
  max_iter: 20
  max_sensitivity: 2.5
  certify_grid: 41
  check_points: 201
