# Pure H2 design: weighted cabin comfort plus a force penalty, on the minor road with 12-bit
# measurement noise. The simplest LQG-like baseline; nothing bounds peaks, so the evaluation shows
# what comfort alone costs in working space and tire load.
name: h2
description: pure H2 comfort + effort design, loaded truck, 25 m/s
truck: {load: 1.0}
speed: 25.0
road: {class: minor, filter_order: 5, delays: {treatment: pade, order: 2}}
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort], weight: 1.0}
  - {name: effort, kind: h2, w: [road, noise], z: [force], weight: 0.2}
  - {name: rear_susp, kind: h2, w: [road, noise], z: [defl_susp_rear, defl_tire_rear], weight: 0.5}
