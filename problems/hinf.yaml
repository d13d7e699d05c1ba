# Pure H-infinity design: the worst-case energy gain from road (shaped road noise) and measurement
# noise to weighted comfort, normalized rear deflections and force. A robust baseline; compare its
# comfort with the H2 designs.
# Delay-aware (issue 13): the computation delay + hold of the realized controller (1.5 Ts, Ts from
# eq. 4 at the order the reduction reaches) is a 2nd-order Padé model in series with the actuator
# command of the design plant (design.delay). Designed delay-blind, the realized loop (n_c = 13,
# Ts = 8.76 ms) was unstable with the one-sample delay (spectral radius 1.028, exit 3). Delay-aware,
# the pipeline designs at Ts(14) = 9.84 ms (n_c = 13), redesigns at Ts(13) = 8.76 ms (n_c = 9,
# Ts = 5.24 ms: stable, spectral radius 0.99952, kept: its design lag covers the realized one) and at
# 5.24 ms (n_c = 14, Ts = 9.84 ms, not kept: designed for less lag than it realizes).
name: hinf
description: pure H-infinity design over comfort, rear deflections and force, delay-aware, loaded truck, 25 m/s
truck: {load: 1.0}
speed: 25.0
road: {class: minor, filter_order: 5, delays: {treatment: pade, order: 2}}
design:
  delay: {model: pade, order: 2, lag_samples: 1.5}
objectives:
  - {name: hinf, kind: hinf, w: [road, noise], z: [comfort, defl_susp_rear, defl_tire_rear, force], weight: 1.0}
