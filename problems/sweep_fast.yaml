# Pareto sweep of problems/fast.yaml: the default objectives designed on the 4-DOF model (a point
# takes ~20 s, so the 12-point front runs in minutes on 2 cores; the 10-DOF front of
# problems/sweep_default.yaml takes ~4 min a point). Every point is verified and evaluated on the
# 10-DOF truck with exact delays. Run: synth sweep problems/sweep_fast.yaml
# Delay-aware (design.delay, issue 13; the one difference from problems/fast.yaml): designed delay-blind,
# the two most comfort-weighted points (working_space.weight 0.05, 0.1) realized unstable loops with the
# one-sample delay (spectral radius 1.000139, 1.000044); with the Padé lag in the design plant and the
# Ts(n_c) redesign both realize (n_c = 11, Ts = 6.84 ms, spectral radius 0.99860, 0.99843).
name: sweep_fast
description: Pareto front of the fast problem (4-DOF design, 10-DOF verification), comfort vs rear working space
truck: {load: 1.0, design_dof: 4}
speed: 25.0
road: {class: minor, filter_order: 3, delays: {treatment: pade, order: 1}}
noise: {bits: 12, scale: 30.0}
design:
  delay: {model: pade, order: 2, lag_samples: 1.5, iterate: 2}
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort, force], weight: 1.0}
  - {name: working_space, kind: h2, w: [road, noise], z: [defl_susp_rear, defl_tire_rear], weight: 1.0}
solver: {truncate: 1.0e-6}
evaluation: {loads: [1.0, 0.0], roads: [minor], forms: [reduced, discrete]}
sweep:
  mode: grid
  axes:
    - target: working_space.weight
      values: [0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0]
  front: [comfort, working_space]
