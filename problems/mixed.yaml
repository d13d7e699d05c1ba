# A mixed multiobjective design (the paper's section 6 formulation) on the 4-DOF design model:
#   - minimize the H2 norm from road and 12-bit noise to weighted comfort and force (comfort),
#   - subject to a *-norm (peak-to-peak) bound on the normalized rear suspension deflection for the
#     bounded pulse input (rounded pulses as a low-pass-filtered bounded signal), λ searched.
# An H-infinity bound on the one-sample-delay channel (w: [actuator], z: [delay]) can be added; with it
# Clarabel currently fails on this plant (open problem). The order is capped at 8 so that Ts = 4.56 ms.
# STATUS: `synth run problems/mixed.yaml` synthesizes and verifies the continuous design (~2 min), then
# stops with exit 3: the realized loop with the one-sample delay is unstable (spectral radius 1.91).
# The *-norm bound makes the controller too aggressive for the delay; the delay-robustness bound that
# should prevent this is the open problem above. Kept as the reference case for that work.
# All objectives share one Lyapunov matrix (Scherer, Gahinet, Chilali 1997): the bounds hold, the
# combination is conservative (compare the LMI bound with the verified value in the summary).
# Verified and evaluated on the 10-DOF truck with exact delays.
name: mixed
description: mixed H2 / *-norm / H-infinity design on the 4-DOF model, verified on 10 DOF
truck: {load: 1.0, design_dof: 4}
speed: 25.0
road: {class: minor, filter_order: 3, delays: {treatment: pade, order: 1}}
pulse_model: {amplitude: 0.09, tau: 0.08}
noise: {bits: 12, scale: 30.0}
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort, force], weight: 1.0}
  - {name: rear_susp_peak, kind: star, w: [pulse], z: [defl_susp_rear], bound: 4.0}

solver: {truncate: 1.0e-6}
evaluation: {loads: [1.0, 0.0], roads: [minor], forms: [reduced, discrete]}
reduction: {max_order: 8, tol: 0.05}
