# One controller for every load (issue 14), the vertex form with REFINED knots: as
# problems/scheduled_vertices.yaml, but each knot is designed at its own load by the refinement stage of
# the default problem (synth/benchmark/refine.py: trust-region SOCPs on the exact sampled loop with the
# delay, every pulse, 3-sigma, noise-force, |S| <= 2.5 and pole-radius bound held, then comfort; checked
# with the 12-bit converters and refined again where a pulse limit is exceeded), in the schedule's one
# modal structure, so the knots interpolate; stability between the knots is proven by the certificate, and
# `interior: 3` holds the interpolated K(θ) stable with |S| <= 2.5 at three loads inside each segment
# (the knots refined in load order, the neighbours held).
# `synth tune problems/scheduled_refine.yaml --controller <fixed controller> --start-schedule
# <controller_scheduled.json>` (docs/schedule.md "Session 7").
name: scheduled_refine
description: load-scheduled K(θ), θ ∈ [0, 1], a knot per design load refined at its own load (h2_default.yaml problem)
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
  max_iter: 25
  max_sensitivity: 2.5
  certify_grid: 41
  check_points: 201
