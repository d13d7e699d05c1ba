# One controller for every load (issue 14), the vertex form with refined knots designed by continuation in
# the load: as problems/scheduled_refine.yaml (each knot refined at its own load by the default problem's
# refinement stage, in one modal structure; three interior loads per segment held stable with |S| <= 2.5),
# but the knots are designed from the loaded end down (`order: descending`) and each knot's refinement starts
# from the knot designed just before it (`continuation: true`), so that, started from the refined loaded
# default, every knot starts from a design for a nearby load:
# `synth tune problems/scheduled_continuation.yaml --controller results/default/controller.json`
# (docs/schedule.md "Session 8").
name: scheduled_continuation
description: load-scheduled K(θ), θ ∈ [0, 1], knots refined from the loaded end down by continuation in the load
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
  form: vertices
  knots: refine
  interior: 3
  order: descending
  continuation: true
  max_iter: 25
  max_sensitivity: 2.5
  certify_grid: 41
  certify_depth: 16
  check_points: 201
