"""The truck generalized plant: truck + road + pulse model + noise + weights.

Built from named blocks and connected by signal name with
:func:`control.interconnect`, so every signal keeps its name through to the
results::

    n_road ─► G_road ─┐
    w_pulse ─► F_p ───┴─► w_front ─► truck ─► acc_cabin ─► W_v ─► comfort
                 │                    ▲  │  (… deflections / limit, force / F_max …)
                 ├─► D_r (Padé) ─► w_rear │
                 └─► D_t (Padé) ─► w_trailer   y_truck + σ·n_y ─► y (to the controller)
                                       u ◄─────────────────────────┘

Exogenous inputs ``w``: ``n_road`` (unit white noise; ``n_road_rear`` and
``n_road_trailer`` with independent axle roads), ``w_pulse`` (bounded unit
input of the peak channels; with ``pulse_model.form: energy`` one unit-energy
input ``w_pulse_<name>`` per Table 2 pulse, synth.benchmark.pulse_bounds),
``n_y_*`` (unit white measurement noise, one per measurement, scaled to the
12-bit quantization of its range), ``w_actuator`` (force disturbance).
Control input ``u`` (N); with ``design.delay.model: pade`` it reaches the truck
through a Padé model of the realized controller's computation delay + hold
(``lag_samples`` × Ts, :func:`actuator_lag`), the delay-aware design. Measurements ``y`` in physical units
(``y_defl_front``, ``y_defl_rear``, ``y_acc_front``, ``y_acc_rear``).
Performance outputs ``z``: :data:`synth.benchmark.config.Z_SIGNALS`.

The input groups of the config (``road``, ``pulse``, ``noise``) expand to
these names through :func:`expand_inputs`.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from synth.benchmark.config import MEASUREMENTS, DesignConfig
from synth.exceptions import ConfigError

__all__ = ["TruckPlant", "build_plant", "design_sample_time", "actuator_lag", "expand_inputs", "noise_sigmas", "NYQUIST_TS"]

#: fastest sample time of eq. 4 (n_c = 0); measurement noise is flat up to its Nyquist rate
NYQUIST_TS = 0.002


@dataclass(frozen=True)
class TruckPlant:
    """The generalized plant of a truck design problem and the blocks it came from.

    Attributes
    ----------
    plant : synth.lti.plant.GeneralizedPlant
        w, u, z, y partition by signal names.
    params : synth.benchmark.params.TruckParameters
        Parameters at the configured load and factors.
    truck : control.StateSpace
        The truck model used for design (``design_dof``).
    road_fit_error : float
        Reported fit error of the road shaping filter.
    z_scales : dict
        Divisor applied to each physical performance signal (deflection limits, force scale).
    noise_sigma : dict
        Standard-deviation scale of each measurement-noise input.
    groups : dict
        Input group name → tuple of signal names.
    """

    plant: object
    params: object
    truck: control.StateSpace
    road_fit_error: float
    z_scales: dict
    noise_sigma: dict
    groups: dict


def noise_sigmas(cfg: DesignConfig, *, design: bool = True) -> dict[str, float]:
    """Scale σ of each unit-intensity measurement-noise input.

    Quantization with ``bits`` inside ±range has LSB = 2·range / 2^bits and
    variance LSB²/12, taken flat up to the Nyquist rate π/Ts of the fastest
    allowed sample time (eq. 4 with n_c = 0). A unit-intensity white noise
    scaled by σ has one-sided PSD σ²/π (docs/architecture.md), hence
    σ = LSB·sqrt(Ts/12). With ``design=True`` σ is multiplied by ``noise.scale``
    (the design plant's regularization); ``design=False`` gives the true noise.
    """
    out = {}
    for name in MEASUREMENTS:
        half = cfg.noise.ranges[name]
        lsb = 2.0 * half / 2 ** cfg.noise.bits
        out[name] = (cfg.noise.scale if design else 1.0) * lsb * np.sqrt(NYQUIST_TS / 12.0)
    return out


def _ss(sys, inputs, outputs, name):
    sys = control.ss(sys)
    return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=inputs, outputs=outputs, name=name)


def _gain(k, inp, out, name):
    return control.ss([], [], [], [[k]], inputs=[inp], outputs=[out], name=name)


def design_sample_time(cfg: DesignConfig) -> float:
    """Sample time the design guards against, s.

    ``design.delay.Ts`` (the pass of the design iteration, synth.benchmark.pipeline), else the
    configured ``discretization.Ts``, else eq. 4 at the largest order ``reduction.max_order``.
    """
    from synth.benchmark.spec import sample_time

    if cfg.design.delay.Ts is not None:
        return float(cfg.design.delay.Ts)
    if cfg.discretization.Ts is not None:
        return float(cfg.discretization.Ts)
    return sample_time(cfg.reduction.max_order)


def actuator_lag(cfg: DesignConfig) -> float:
    """The lag the design plant models in series with the actuator command, s (0: delay-blind).

    ``design.delay.lag_samples`` × :func:`design_sample_time` with ``design.delay.model: pade``.
    """
    if cfg.design.delay.model == "none":
        return 0.0
    return float(cfg.design.delay.lag_samples) * design_sample_time(cfg)


def build_plant(cfg: DesignConfig) -> TruckPlant:
    """Assemble the truck generalized plant of a design problem.

    Parameters
    ----------
    cfg : DesignConfig
        The validated configuration.

    Returns
    -------
    TruckPlant
    """
    from synth.benchmark import comfort
    from synth.benchmark import limits
    from synth.benchmark import road
    from synth.benchmark import truck
    from synth.benchmark.params import TruckParameters
    from synth.lti.plant import GeneralizedPlant

    used_z, used_w = _used_signals(cfg)
    params = TruckParameters.at_load(cfg.truck.nominal_load)
    if cfg.truck.factors:
        params = params.perturbed(**cfg.truck.factors)
    kw = {} if cfg.truck.driver_x is None else {"driver_x": cfg.truck.driver_x}
    T = truck.truck_model(params, active=True, dof=cfg.truck.design_dof, **kw)
    T = _ss(T, list(T.input_labels), list(T.output_labels), "truck")
    outs = set(T.output_labels)

    blocks = [T]
    v = cfg.speed
    # --- road: shaping filter, pulse model, delays ---------------------------------
    sf = road.shaping_filter(cfg.road.road_class, v, order=cfg.road.filter_order, band=cfg.road.band)
    blocks.append(_ss(sf.sys, ["n_road"], ["road_front"], "road"))
    p = cfg.pulse_model
    pulse_used = "pulse" in used_w or any(n.startswith("w_pulse") for n in used_w)
    if p.form == "energy" and pulse_used:
        # one unit-energy input per Table 2 pulse through ‖v‖₂/(s + a)^split (synth.benchmark.pulse_bounds),
        # times the design multiplier pulse_model.input_weight(pulse)
        from synth.benchmark.pulse_bounds import pulse_generator

        pulse_w = [f"w_pulse_{n}" for n in p.pulses]
        for n in p.pulses:
            g = pulse_generator(n, p.split)
            blocks.append(_ss(p.input_weight(n) * g.shaping(), [f"w_pulse_{n}"], [f"pulse_{n}"], f"pulse_{n}"))
        blocks.append(control.summing_junction(inputs=[f"pulse_{n}" for n in p.pulses], output="pulse_front",
                                               name="sum_pulse"))
    else:
        pulse_w = ["w_pulse"]
        F_p = control.tf([cfg.pulse_model.amplitude], [p.tau**2, 2 * p.tau, 1.0])
        if not pulse_used:  # keep the input (zero gain) so the partition is the same for every problem
            F_p = control.tf([0.0], [1.0])
        blocks.append(_ss(F_p, ["w_pulse"], ["pulse_front"], "pulse"))
    blocks.append(control.summing_junction(inputs=["road_front", "pulse_front"], output="w_front", name="sum_front"))
    tau_r, tau_t = road.axle_delays(params, v)
    w_inputs = ["n_road"]
    treatment = cfg.road.delays.treatment
    if treatment == "pade":
        blocks.append(_ss(road.pade_delay(tau_r, cfg.road.delays.order), ["w_front"], ["w_rear"], "delay_rear"))
        blocks.append(_ss(road.pade_delay(tau_t, cfg.road.delays.order), ["w_front"], ["w_trailer"], "delay_trailer"))
    elif treatment == "none":
        blocks.append(_gain(1.0, "w_front", "w_rear", "delay_rear"))
        blocks.append(_gain(1.0, "w_front", "w_trailer", "delay_trailer"))
    else:  # independent roads at the rear axles (pulse still delayed by Padé)
        for axle, tau in (("rear", tau_r), ("trailer", tau_t)):
            blocks.append(_ss(sf.sys, [f"n_road_{axle}"], [f"road_{axle}"], f"road_{axle}"))
            blocks.append(_ss(road.pade_delay(tau, cfg.road.delays.order), ["pulse_front"], [f"pulse_{axle}"],
                              f"delay_{axle}"))
            blocks.append(control.summing_junction(inputs=[f"road_{axle}", f"pulse_{axle}"], output=f"w_{axle}",
                                                   name=f"sum_{axle}"))
            w_inputs.append(f"n_road_{axle}")
    w_inputs.extend(pulse_w)

    # --- measurement noise -----------------------------------------------------------
    sig = noise_sigmas(cfg)
    filt = cfg.discretization.anti_alias_filter()
    aa = None if filt is None else filt.system()
    y_names = []
    for name in MEASUREMENTS:
        if name not in outs:
            raise ConfigError(f"truck.design_dof={cfg.truck.design_dof}: the model has no measurement {name!r}")
        src = f"{name}_truck"
        if aa is not None:  # analog anti-alias filter before the converter (its noise is added after)
            blocks.append(_ss(aa, [src], [f"{name}_aa"], f"anti_alias_{name}"))
            src = f"{name}_aa"
        blocks.append(control.summing_junction(inputs=[src, f"nz_{name}"], output=name, name=f"sum_{name}"))
        blocks.append(_gain(sig[name], f"n_{name}", f"nz_{name}", f"noise_{name}"))
        w_inputs.append(f"n_{name}")
        y_names.append(name)

    # --- weights and normalizations ---------------------------------------------------
    Wv = comfort.vertical_weight() if cfg.weights.comfort_filter == "table4" else comfort.wk_weight()
    blocks.append(_ss(Wv, ["acc_cabin"], ["comfort"], "W_comfort"))
    z_names = ["comfort"]
    z_scales = {"comfort": 1.0}
    if "acc_driver" in outs and "comfort_driver" in used_z:
        blocks.append(_ss(Wv, ["acc_driver"], ["comfort_driver"], "W_driver"))
        z_names.append("comfort_driver")
        z_scales["comfort_driver"] = 1.0
    for zname, src, w in (("pitch", "acc_cabin_pitch", cfg.weights.pitch),
                          ("trailer", "acc_trailer", cfg.weights.trailer)):
        if src in outs:
            blocks.append(_gain(w if w > 0 else 1.0, src, zname, f"W_{zname}"))
            z_names.append(zname)
            z_scales[zname] = 1.0 / (w if w > 0 else 1.0)
    Fs = cfg.weights.force_scale
    blocks.append(_gain(1.0 / Fs, "u", "force", "W_force"))
    z_names.append("force")
    z_scales["force"] = Fs
    # robustness to the one-sample computation delay (small gain at the plant input):
    # e^{-sTs} = 1 + Δ(s) with |Δ(jω)| = 2|sin(ωTs/2)| ≤ |W_Δ(jω)|, W_Δ = 1.2 Ts s / (1 + Ts s / 2)
    # (the Tustin delay model's deviation from 1, inflated 20 % to cover the true delay at every ω).
    # Channel actuator → delay is W_Δ T_i; an H∞ bound < 1 guarantees stability with the delay.
    Ts = design_sample_time(cfg)
    if "delay" in used_z:
        W_delay = control.tf([1.2 * Ts / Fs, 0.0], [Ts / 2.0, 1.0])
        blocks.append(_ss(W_delay, ["u"], ["delay"], "W_delay"))
        z_names.append("delay")
        z_scales["delay"] = Fs
    blocks.append(_gain(Fs, "w_actuator", "u_dist", "actuator_dist"))
    # computation delay + hold of the realized controller (design.delay): u reaches the truck through a
    # Padé model of e^{-s lag}; the force output above stays the commanded force (same RMS and peak bound
    # up to the all-pass model)
    # (the force disturbance w_actuator enters before the model, so the model's states are excited by an
    # exogenous input: the LQG balancing of the design plant keeps them instead of truncating them as
    # states the estimator knows exactly)
    lag = actuator_lag(cfg)
    if lag > 0:
        blocks.append(control.summing_junction(inputs=["u", "u_dist"], output="u_cmd", name="sum_u"))
        blocks.append(_ss(road.pade_delay(lag, cfg.design.delay.order), ["u_cmd"], ["u_truck"], "delay_actuator"))
    else:
        blocks.append(control.summing_junction(inputs=["u", "u_dist"], output="u_truck", name="sum_u"))
    lim = limits.deflection_limits(params)
    for name in ("defl_susp_front", "defl_susp_rear", "defl_susp_trailer",
                 "defl_tire_front", "defl_tire_rear", "defl_tire_trailer",
                 "defl_cabin_front", "defl_cabin_rear"):
        if name not in outs:
            continue
        lo, hi = lim[name]
        scale = min(abs(lo), abs(hi)) if cfg.weights.deflection_normalization == "limits" else 1.0
        # z signal carries the public name; the truck output is renamed <name>_phys
        blocks.append(_gain(1.0 / scale, f"{name}_phys", name, f"W_{name}"))
        z_names.append(name)
        z_scales[name] = scale

    # extra gains on named performance outputs (weights.z_gains): rename the signal, scale it back
    for zname, gain in cfg.weights.z_gains.items():
        if zname not in z_names:
            continue
        for i, b in enumerate(blocks):
            if i > 0 and zname in b.output_labels:  # not the truck block: its outputs are renamed below
                labels = [f"{zname}_pre" if o == zname else o for o in b.output_labels]
                blocks[i] = _ss(b, list(b.input_labels), labels, b.name)
                break
        blocks.append(_gain(gain, f"{zname}_pre", zname, f"G_{zname}"))
        z_scales[zname] = z_scales[zname] / gain if gain > 0 else float("inf")
    w_inputs.append("w_actuator")
    # the truck block, renamed once: its measurements feed the noise sums (<y>_truck), its deflections
    # the normalizations (<z>_phys), and it is driven by the disturbed force u_truck
    T_out = [f"{o}_truck" if o in MEASUREMENTS else f"{o}_phys" if o in z_scales else o
             for o in T.output_labels]
    T_in = ["u_truck" if i == "u" else i for i in T.input_labels]
    blocks[0] = _ss(T, T_in, T_out, "truck")
    sys = control.interconnect(
        blocks, inplist=w_inputs + ["u"], inputs=w_inputs + ["u"],
        outlist=z_names + y_names, outputs=z_names + y_names, name="P_truck",
        check_unused=False,
    )
    sys = control.ss(sys.A, sys.B, sys.C, sys.D, inputs=w_inputs + ["u"], outputs=z_names + y_names,
                     states=sys.nstates, name="P_truck")
    P = GeneralizedPlant.from_system(sys, w=w_inputs, u=["u"], z=z_names, y=y_names)
    groups = {
        "road": tuple(n for n in w_inputs if n.startswith("n_road")),
        "pulse": tuple(pulse_w),
        "actuator": ("w_actuator",),
        "noise": tuple(f"n_{m}" for m in MEASUREMENTS),
    }
    return TruckPlant(plant=P, params=params, truck=T, road_fit_error=float(sf.fit_error),
                      z_scales=z_scales, noise_sigma=sig, groups=groups)


def _used_signals(cfg: DesignConfig) -> tuple[set[str], set[str]]:
    """Performance outputs and input groups that some objective uses.

    Dynamic blocks only the unused signals need (the driver-position weight, the
    delay weight, the pulse filter) are left out, so the LMI stays small; the
    static outputs are always present.
    """
    from synth.benchmark.config import W_GROUPS, Z_SIGNALS

    z: set[str] = set()
    w: set[str] = set()
    for o in cfg.objectives:
        if o.kind == "poles":
            continue
        z |= set(o.z or Z_SIGNALS)
        w |= set(o.w or W_GROUPS)
    return z, w


def expand_inputs(names: list[str] | None, groups: dict) -> list[str] | None:
    """Expand input-group names (``road``, ``pulse``, ``noise``) into signal names."""
    if names is None:
        return None
    out: list[str] = []
    for n in names:
        out.extend(groups.get(n, (n,)))
    return out
