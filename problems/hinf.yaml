# Pure H-infinity design: the worst-case energy gain from road (pulse-shaped bounded input and
# shaped road noise) and measurement noise to weighted comfort, normalized rear deflections and
# force. A robust baseline; compare its comfort with the H2 designs.
# STATUS: the continuous H-infinity design synthesizes and verifies (~70 s), then `synth run` stops
# with exit 3: reduced to n_c = 13 and sampled at Ts = 8.76 ms, the loop with the one-sample delay is
# unstable (spectral radius 1.028); capping n_c at 8 leaves no stable reduced controller. The H-inf
# optimum is high-bandwidth; a delay-aware weight (the delay channel, or delay_model in the plant)
# is the open fix.
name: hinf
description: pure H-infinity design over comfort, rear deflections and force, loaded truck, 25 m/s
truck: {load: 1.0}
speed: 25.0
road: {class: minor, filter_order: 5, delays: {treatment: pade, order: 2}}
objectives:
  - {name: hinf, kind: hinf, w: [road, noise], z: [comfort, defl_susp_rear, defl_tire_rear, force], weight: 1.0}
