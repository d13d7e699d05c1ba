# Pareto sweep of problems/default.yaml (a copy of it plus the sweep: section at the end; keep the two in step).
# Run: synth sweep problems/sweep_default.yaml  (front under results/sweeps/sweep_default/)
#
# The default mixed design of the DAF tractor-semitrailer active rear suspension benchmark.
#
# Minimize the Table-4-weighted cabin vertical acceleration on the minor road (H2 from the
# shaped road noise and the 12-bit measurement noise), subject to
#   - H2 bounds on the rear suspension and tire deflections on the same road, each normalized by its
#     Table 5/6 limit (smaller side), so a bound b keeps the RMS below b x limit (3-sigma rule: 1/3),
#   - a *-norm (peak-to-peak) bound on the normalized rear suspension deflection for the bounded
#     pulse input (rounded pulses modelled as a low-pass-filtered bounded signal), and on the force
#     (normalized by 100 kN, Table 7),
#   - an H2 bound on the force driven by the measurement noise alone (<= 1 kN RMS, 0.01 x 100 kN),
#   - an H-infinity bound on the input complementary sensitivity weighted by the one-sample-delay
#     uncertainty W_delay (small gain: the loop stays stable with the computation delay),
#   - a pole disk that keeps the closed loop realizable at the sample times of eq. 4.
name: sweep_default
description: Pareto front of the default design, comfort vs peak rear suspension deflection (epsilon-constraint on the *-norm bound)
truck:
  load: 1.0
  design_dof: 10
speed: 25.0
road:
  class: minor
  filter_order: 5
  delays: {treatment: pade, order: 2}
pulse_model: {amplitude: 0.09, tau: 0.08}
noise: {bits: 12}
weights:
  force_scale: 100000.0
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort], weight: 1.0}
  - {name: effort, kind: h2, w: [road, noise], z: [force], weight: 0.05}
  - {name: rear_susp_rms, kind: h2, w: [road], z: [defl_susp_rear], bound: 0.30}
  - {name: rear_tire_rms, kind: h2, w: [road], z: [defl_tire_rear], bound: 0.30}
  - {name: rear_susp_peak, kind: star, w: [pulse], z: [defl_susp_rear], bound: 3.0}
  - {name: noise_force_rms, kind: h2, w: [noise], z: [force], bound: 0.01}
  - {name: delay_robustness, kind: hinf, w: [actuator], z: [delay], bound: 0.9}
solver:
  name: CLARABEL
  backoff: 0.01
reduction: {max_order: 14, tol: 0.05}
discretization: {delay_samples: 1}
evaluation:
  loads: [1.0, 0.0]
  roads: [minor, motorway]
# The front: minimize comfort (with the small effort weight) while the *-norm bound on the
# normalized rear suspension deflection for the bounded pulse input is swept (epsilon-constraint);
# every other bound of the default design stays. 12 points, tight to loose.
sweep:
  mode: grid
  axes:
    - target: rear_susp_peak.bound
      values: [1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0]
  front: [comfort, rear_susp_peak]
