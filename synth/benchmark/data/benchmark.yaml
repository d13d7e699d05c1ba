# Every number of the DAF tractor-semitrailer active suspension benchmark, with provenance.
# The benchmark is stated in docs/benchmark.md (a clean restatement of the benchmark paper; where the
# paper's text is garbled, it reconstructs it and says how it was confirmed). Section numbers (§N) below are its.
# SI units throughout (m, s, kg, N, rad), unless a key says otherwise (_hz, _kw).
# Owned by the models engineer; read it through synth.params / synth.road / synth.comfort / synth.limits.

gravity:
  value: 9.81
  unit: m/s^2
  provenance: "docs/benchmark.md §3 (static tire compression under gravity, g = 9.81)"

parameters:
  provenance: "Table 9 (docs/benchmark.md §2); loaded / unloaded trailer, linear interpolation in between"
  # a single `value` is load independent; `loaded` / `unloaded` pairs depend on the trailer load
  k_tf: {value: 2.5e6, unit: N/m, meaning: tire stiffness front}
  k_tr: {value: 5.0e6, unit: N/m, meaning: tire stiffness rear}
  k_tt: {value: 10.0e6, unit: N/m, meaning: tire stiffness trailer}
  k_sf: {value: 0.5e6, unit: N/m, meaning: suspension stiffness front}
  k_sr: {value: 0.5e6, unit: N/m, meaning: suspension stiffness rear}
  k_st: {value: 1.5e6, unit: N/m, meaning: suspension stiffness trailer}
  k_cf: {value: 0.05e6, unit: N/m, meaning: cabin mount stiffness front}
  k_cr: {value: 0.1e6, unit: N/m, meaning: cabin mount stiffness rear}
  k_mf: {value: 1.0e6, unit: N/m, meaning: engine mount stiffness front}
  k_mr: {value: 2.0e6, unit: N/m, meaning: engine mount stiffness rear}
  b_sf: {value: 50.0e3, unit: N s/m, meaning: suspension damping front}
  b_sr: {value: 50.0e3, unit: N s/m, meaning: suspension damping rear (replaced by the actuator in the active plant)}
  b_st: {value: 100.0e3, unit: N s/m, meaning: suspension damping trailer}
  b_cf: {value: 6.0e3, unit: N s/m, meaning: cabin damping front}
  b_cr: {value: 6.0e3, unit: N s/m, meaning: cabin damping rear}
  b_mf: {value: 2.0e3, unit: N s/m, meaning: engine damping front}
  b_mr: {value: 3.0e3, unit: N s/m, meaning: engine damping rear}
  m_af: {value: 1000.0, unit: kg, meaning: front axle mass}
  m_ar: {value: 1500.0, unit: kg, meaning: rear axle mass}
  m_at: {value: 2000.0, unit: kg, meaning: trailer axle mass}
  M_ch: {value: 4000.0, unit: kg, meaning: chassis mass}
  M_t: {loaded: 30000.0, unloaded: 1600.0, unit: kg, meaning: trailer mass}
  M_cb: {value: 1000.0, unit: kg, meaning: cabin mass}
  M_m: {value: 2000.0, unit: kg, meaning: engine mass}
  J_ch: {value: 7500.0, unit: kg m^2, meaning: chassis pitch inertia about COM_ch}
  J_t: {loaded: 300000.0, unloaded: 16000.0, unit: kg m^2, meaning: trailer pitch inertia about its own COM}
  J_cb: {value: 500.0, unit: kg m^2, meaning: cabin pitch inertia}
  J_m: {value: 700.0, unit: kg m^2, meaning: engine pitch inertia}
  a: {value: 0.9, unit: m, meaning: front axle ahead of COM_ch}
  b: {value: 2.6, unit: m, meaning: rear axle behind COM_ch}
  c: {value: 2.0, unit: m, meaning: kingpin behind COM_ch}
  d: {value: 4.7, unit: m, meaning: trailer COM behind the kingpin}
  e: {value: 7.5, unit: m, meaning: trailer axle behind the kingpin}
  f: {value: 2.3, unit: m, meaning: trailer COM height above the kingpin}
  g: {value: 0.1, unit: m, meaning: kingpin height above COM_ch}
  h: {value: 2.2, unit: m, meaning: front cabin mount ahead of COM_ch}
  i: {value: 0.8, unit: m, meaning: rear cabin mount ahead of COM_ch}
  j: {value: 1.5, unit: m, meaning: front engine mount ahead of COM_ch}
  k: {value: 0.3, unit: m, meaning: rear engine mount ahead of COM_ch}
  l: {value: 0.7, unit: m, meaning: front cabin mount ahead of the cabin COM}
  m: {value: 0.7, unit: m, meaning: rear cabin mount behind the cabin COM}
  n: {value: 0.7, unit: m, meaning: front engine mount ahead of the engine COM}
  o: {value: 0.5, unit: m, meaning: rear engine mount behind the engine COM}

roads:
  provenance: "Table 1 and eq. 2 (docs/benchmark.md §4): one-sided spatial PSD Phi(Omega) = phi0 Omega^-k, Omega >= 0.1 rad/m"
  omega_spatial_min: {value: 0.1, unit: rad/m, provenance: "docs/benchmark.md §4 (waves longer than 62.8 m are the nominal road)"}
  classes:
    minor:
      name: minor road
      phi0: 18.8e-6
      k: 2.5
      provenance: "Table 1, printed; exponent of 10 garbled, -6 confirmed by power and ISO 8608 class C (docs/benchmark.md §4)"
    motorway:
      name: fair motorway
      phi0: 4.6e-7
      k: 2.5
      provenance: "Table 1 row lost; reconstructed from Table 7's power ratio 0.22 / 8.98 at equal k (docs/benchmark.md §4)"

pulses:
  provenance: "Table 2 (docs/benchmark.md §4): critical rounded pulses of eq. 3, passive loaded truck at 25 m/s"
  reference_speed: 25.0
  items:
    tiny:   {q_max: 0.0695, ld_over_v: 0.0116, binding: defl_tire_front, side: lower}
    small:  {q_max: 0.0315, ld_over_v: 0.049,  binding: defl_tire_trailer, side: upper}
    medium: {q_max: 0.0909, ld_over_v: 0.237,  binding: defl_susp_rear, side: lower}
    large:  {q_max: 0.1216, ld_over_v: 0.500,  binding: defl_susp_rear, side: lower}
    huge:   {q_max: 0.1886, ld_over_v: 1.000,  binding: defl_susp_rear, side: lower}

comfort:
  sensitivity_contours:
    provenance: "Table 4 (paper 5.2, docs/benchmark.md §5): asymptotic corner points, BS 6841 W_b / W_d shapes, valid 0.5-100 Hz"
    vertical:   [[0.5, 0.4], [2.0, 0.4], [5.0, 1.0], [16.0, 1.0], [100.0, 0.16]]
    horizontal: [[0.5, 1.0], [2.0, 1.0], [100.0, 0.02]]
    highpass_hz: 0.5
  iso2631_fdp:
    provenance: "Table 3 (paper 5.2, docs/benchmark.md §5): ISO 2631 fatigue-decreased proficiency boundary, RMS m/s^2 at corner frequencies [Hz]"
    vertical:
      8: [[1.0, 0.63], [4.0, 0.315], [8.0, 0.315], [80.0, 3.15]]
      1: [[1.0, 2.36], [4.0, 1.18], [8.0, 1.18], [80.0, 11.8]]
    horizontal:
      8: [[1.0, 0.224], [2.0, 0.224], [80.0, 9.0]]
      1: [[1.0, 0.85], [2.0, 0.85], [80.0, 33.5]]
    exposure_factor: 2.0
    comfort_divisor: 3.15
    lowest_hz: 0.5
    lowest_hz_provenance: "paper section 5.2: constant sensitivity 0.63-1 Hz tentatively assumed by ISO, extended to 0.5 Hz by [8]"

limits:
  suspension:
    provenance: "Table 5 (docs/benchmark.md §5): working space, extension (+) / compression (-), m"
    defl_susp_front: [-0.09, 0.14]
    defl_susp_rear: [-0.09, 0.14]
    defl_susp_trailer: [-0.09, 0.14]
    defl_cabin_front: [-0.05, 0.05]
    defl_cabin_rear: [-0.05, 0.05]
  tire:
    provenance: "Table 6 (docs/benchmark.md §5): loaded truck, tire force >= 0; extension = static compression, compression = 0.103 - static"
    max_compression: 0.103
    max_compression_provenance: "paper section 5.3: half the 0.206 m rim-to-road distance of the inflated tire"
    force_limit: 0.0
    static_compression_printed:
      defl_tire_front: 0.034
      defl_tire_rear: 0.024
      defl_tire_trailer: 0.020
    compression_printed:
      defl_tire_front: -0.069
      defl_tire_rear: -0.079
      defl_tire_trailer: -0.083
  actuator:
    provenance: "Table 7 (docs/benchmark.md §5): reference values from another study, order-of-magnitude limits"
    minor:    {power_dissipated_kw: 8.98, power_supplied_kw: 0.01, kind: average}
    motorway: {power_dissipated_kw: 0.22, power_supplied_kw: 0.0, kind: average}
    pulse:    {power_dissipated_kw: 235.0, power_supplied_kw: 8.0, kind: peak}
    peak_force: 100.0e3
    peak_force_provenance: "Table 7: upward-rounded passive rear damper force on the medium pulse (docs/benchmark.md §5: 95.9 kN)"

realization:
  provenance: "eq. 4 (docs/benchmark.md §5, Realization): Ts >= 0.002 + 0.00004 n_c^2, Ts <= 0.01 s, 12-bit measurements"
  ts_base: 0.002
  ts_base_provenance: "eq. 4, reconstructed: the only round coefficients consistent with 'Ts <= 0.01 s limits n_c to 14'"
  ts_per_order2: 0.00004
  ts_per_order2_provenance: "eq. 4, reconstructed (as ts_base)"
  ts_max: 0.01
  ts_max_provenance: "paper section 5.5 (Realization): the maximum allowable sample time Ts = 0.01 s"
  adc_bits: 12
  adc_bits_provenance: "paper section 5.5: measurement data with 12 bit accuracy inside the measurement range"
  measurement_ranges:
    provenance: >-
      design choice of this project, not a number of the paper (which asks for 12 bit 'inside the
      measurement range' and gives none): symmetric half-ranges in the unit of each signal; +-0.15 m
      covers the suspension working space of Table 5 (+0.14 / -0.09 m), +-250 m/s^2 is the chosen
      axle-accelerometer range (clipping outside it is counted by synth.quantize.Quantizer.report)
    y_defl_front: {value: 0.15, unit: m}
    y_defl_rear: {value: 0.15, unit: m}
    y_acc_front: {value: 250.0, unit: m/s^2}
    y_acc_rear: {value: 250.0, unit: m/s^2}
