# Pure H-infinity design: the worst-case energy gain from road (pulse-shaped bounded input and
# shaped road noise) and measurement noise to weighted comfort, normalized rear deflections and
# force. A robust baseline; compare its comfort with the H2 designs.
name: hinf
description: pure H-infinity design over comfort, rear deflections and force, loaded truck, 25 m/s
truck: {load: 1.0}
speed: 25.0
road: {class: minor, filter_order: 5, delays: {treatment: pade, order: 2}}
objectives:
  - {name: hinf, kind: hinf, w: [road, noise], z: [comfort, defl_susp_rear, defl_tire_rear, force], weight: 1.0}
