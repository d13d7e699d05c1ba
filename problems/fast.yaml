# A fast design for tests, CI regression and quick looks: the same H2 objective as the H2 default
# problem (problems/h2_default.yaml), designed on the 4-DOF tractor model (trailer reduced to its kingpin load, docs/models.md)
# with a 3rd-order road filter and 1st-order Pade delays (about 16 design-plant states).
# The controller is still verified and evaluated on the 10-DOF truck with exact delays.
name: fast
description: H2 comfort / effort / rear working-space design on the 4-DOF model, verified on 10 DOF
truck: {load: 1.0, design_dof: 4}
speed: 25.0
road: {class: minor, filter_order: 3, delays: {treatment: pade, order: 1}}
noise: {bits: 12, scale: 30.0}
objectives:
  - {name: comfort, kind: h2, w: [road, noise], z: [comfort, force], weight: 1.0}
  - {name: working_space, kind: h2, w: [road, noise], z: [defl_susp_rear, defl_tire_rear], weight: 1.0}
solver: {truncate: 1.0e-6, method: lmi}   # the regression baseline's design (the LMI path; see h2_default.yaml)
evaluation: {loads: [1.0, 0.0], roads: [minor], forms: [reduced, discrete]}
