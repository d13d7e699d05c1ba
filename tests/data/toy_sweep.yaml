# Small sweep problem of tests/sweep_toy.py (SGC 1997 Example 7 under truck signal names):
# epsilon-constraint form, minimize the H2 norm of z2 = [comfort, pitch, trailer] while sweeping
# the H-infinity bound on z_inf = [defl_susp_rear, force] (H-inf optimum 9.51: tighter is infeasible).
name: toy_sweep
objectives:
  - {name: h2, kind: h2, w: [road], z: [comfort, pitch, trailer], weight: 1.0}
  - {name: hinf, kind: hinf, w: [road], z: [defl_susp_rear, force], bound: 30.0}
solver: {backoff: 0.0}
sweep:
  axes:
    - {target: hinf.bound, values: [12.0, 15.0, 20.0, 30.0]}
  front: [h2, hinf]
