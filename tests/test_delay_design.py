"""The delay-aware design and the pulse energy-to-peak bounds of issue 13.

``design.delay`` puts a Padé model of the computation delay + hold in series with the actuator
command of the design plant (synth.benchmark.plant); ``pulse_model.form: energy`` drives the road by
one unit-energy input per Table 2 pulse through the exact split of the rounded pulse
(synth.benchmark.pulse_bounds), whose H2 norm per output bounds that output's pulse peak.
"""

from __future__ import annotations

import math
from pathlib import Path

import control
import numpy as np
import pytest

from synth.benchmark.config import load_config, parse_config
from synth.benchmark.plant import actuator_lag, build_plant, design_sample_time
from synth.benchmark.pulse_bounds import pulse_bound_table, pulse_generator
from synth.benchmark.road import PULSES, pade_delay, rounded_pulse
from synth.exceptions import ConfigError, ParameterError, UnstableError
from synth.lti.analysis import h2norm
from synth.lti.response import frequency_response

ROOT = Path(__file__).resolve().parents[1]


def _cfg(**over):
    data = {"name": "t", "truck": {"load": 1.0, "design_dof": 4},
            "road": {"class": "minor", "filter_order": 3, "delays": {"treatment": "pade", "order": 1}},
            "objectives": [{"name": "comfort", "kind": "h2", "w": ["road", "noise"], "z": ["comfort", "force"],
                            "weight": 1.0}]}
    data.update(over)
    return parse_config(data)


# ---------------------------------------------------------------- configuration
@pytest.mark.parametrize("over, loc, words", [
    ({"design": {"delay": {"model": "thiran"}}}, "design.delay.model", "pade"),
    ({"design": {"delay": {"model": "pade", "order": 0}}}, "design.delay.order", "greater than or equal to 1"),
    ({"design": {"delay": {"model": "pade", "lag_samples": -1.0}}}, "design.delay.lag_samples", "greater than 0"),
    ({"design": {"delay": {"model": "pade", "Ts": 0.02}}}, "design.delay.Ts", "less than or equal to 0.01"),
    ({"design": {"delay": {"model": "pade"}}, "discretization": {"delay_samples": 0}}, "<top level>",
     "lag_samples <= 1"),
    ({"pulse_model": {"form": "energy", "pulse_weights": {"giant": 1.0}}}, "pulse_model.pulse_weights", "giant"),
    ({"pulse_model": {"form": "energy", "split": 3}}, "pulse_model.split", "1 or 2"),
    ({"pulse_model": {"form": "energy", "pulses": ["tiny", "tiny"]}}, "pulse_model.pulses", "repeated"),
])
def test_bad_design_sections_are_named(over, loc, words):
    with pytest.raises(ConfigError) as exc:
        _cfg(**over)
    text = str(exc.value)
    assert loc in text and words in text, text


# ---------------------------------------------------------------- the plant
def test_padé_lag_sits_in_series_with_the_actuator_command():
    """u → y of the delay-aware plant = u → y of the delay-blind one times the Padé model of 1.5 Ts."""
    blind = _cfg()
    aware = _cfg(design={"delay": {"model": "pade", "order": 2, "lag_samples": 1.5}})
    Ts = design_sample_time(aware)
    assert Ts == pytest.approx(0.002 + 0.00004 * 14**2)  # eq. 4 at reduction.max_order = 14
    assert actuator_lag(aware) == pytest.approx(1.5 * Ts) and actuator_lag(blind) == 0.0
    P0, P1 = build_plant(blind).plant, build_plant(aware).plant
    assert P1.nx == P0.nx + 2
    w = np.array([1.0, 10.0, 60.0, 200.0])
    G0 = frequency_response(P0.sys, 1j * w)
    G1 = frequency_response(P1.sys, 1j * w)
    iu = list(P0.sys.input_labels).index("u")
    iy = [list(P0.sys.output_labels).index(m) for m in P0.y]
    D = frequency_response(pade_delay(1.5 * Ts, 2), 1j * w)[:, 0, 0]
    np.testing.assert_allclose(G1[:, iy, iu], G0[:, iy, iu] * D[:, None], rtol=1e-8, atol=1e-12)
    # the commanded force output is not delayed; the road → y channels are unchanged
    iz = list(P0.sys.output_labels).index("force")
    np.testing.assert_allclose(G1[:, iz, iu], G0[:, iz, iu], rtol=1e-12)
    ir = list(P0.sys.input_labels).index("n_road")
    np.testing.assert_allclose(G1[:, iy, ir], G0[:, iy, ir], rtol=1e-8)


def test_z_gains_scale_a_deflection_output():
    """weights.z_gains on a truck deflection multiplies that performance output (it was silently a no-op:
    the gain was wired to the truck block's own output, which is renamed afterwards)."""
    P0 = build_plant(_cfg()).plant
    P2 = build_plant(_cfg(weights={"z_gains": {"defl_tire_rear": 3.0}})).plant
    w = 1j * np.array([2.0, 20.0, 80.0])
    i0, i2 = list(P0.sys.output_labels).index("defl_tire_rear"), list(P2.sys.output_labels).index("defl_tire_rear")
    G0, G2 = frequency_response(P0.sys, w), frequency_response(P2.sys, w)
    np.testing.assert_allclose(G2[:, i2, :], 3.0 * G0[:, i0, :], rtol=1e-9, atol=1e-15)
    assert build_plant(_cfg(weights={"z_gains": {"defl_tire_rear": 3.0}})).z_scales["defl_tire_rear"] == \
        pytest.approx(build_plant(_cfg()).z_scales["defl_tire_rear"] / 3.0)


def test_design_sample_time_of_a_pass_overrides_the_configuration():
    cfg = _cfg(design={"delay": {"model": "pade", "Ts": 0.005}}, discretization={"Ts": 0.008})
    assert design_sample_time(cfg) == 0.005 and actuator_lag(cfg) == pytest.approx(0.0075)
    assert design_sample_time(_cfg(discretization={"Ts": 0.008})) == 0.008


# ---------------------------------------------------------------- the pulse generator
@pytest.mark.parametrize("name", sorted(PULSES))
@pytest.mark.parametrize("split", [1, 2])
def test_pulse_generator_is_the_exact_rounded_pulse(name, split):
    """2c/(s+a)³ has the rounded pulse of eq. 3 as impulse response (closed form against simulation), and
    the closed-form energy of v equals the Gramian H2 norm of its generator (an independent path)."""
    g = pulse_generator(name, split)
    p = PULSES[name]
    t = np.linspace(0.0, 3 * p.duration, 20001)
    r = np.squeeze(control.impulse_response(control.ss(g.exact()), T=t).outputs)
    np.testing.assert_allclose(r, rounded_pulse(t, p.q_max, p.ld_over_v), atol=1e-10 * p.q_max)
    assert h2norm(control.ss(g.generator())) == pytest.approx(g.energy, rel=1e-9)
    # G_k · generator = the exact pulse filter
    prod = control.minreal(control.tf([1.0], np.poly(np.full(split, -g.a))) * g.generator(), verbose=False)
    np.testing.assert_allclose(frequency_response(control.ss(prod), 1j * np.array([1.0, 30.0]))[:, 0, 0],
                               frequency_response(control.ss(g.exact()), 1j * np.array([1.0, 30.0]))[:, 0, 0],
                               rtol=1e-9)


def test_pulse_generator_rejects_bad_input():
    with pytest.raises(ParameterError, match="pulse must be one of"):
        pulse_generator("giant")
    with pytest.raises(ParameterError, match="split must be 1 or 2"):
        pulse_generator("tiny", 3)


@pytest.fixture(scope="module")
def energy_loop():
    """A delay-aware exact-H2 design on the 4-DOF model with the pulse inputs, closed on its 10-DOF plant."""
    from synth.benchmark.pipeline import run_design

    cfg = _cfg(design={"delay": {"model": "pade", "iterate": 0}},
               pulse_model={"form": "energy", "weight": 0.1, "pulse_weights": {"medium": 2.0}},
               objectives=[{"name": "comfort", "kind": "h2", "w": ["road", "noise", "pulse"],
                            "z": ["comfort", "force"], "weight": 1.0},
                           {"name": "ws", "kind": "h2", "w": ["road", "noise", "pulse"],
                            "z": ["defl_susp_rear", "defl_tire_rear"], "weight": 1.0}])
    res = run_design(cfg, evaluate=False)
    return cfg, res


def test_bound_over_exact_peak_is_at_least_one_for_every_pulse_channel(energy_loop):
    """Cauchy–Schwarz: ‖T_{z,w_pulse}‖₂ ≥ the pulse's peak on the same loop; a ratio < 1 is a bug."""
    cfg, res = energy_loop
    cl = res.verify_plant.plant.lft(res.reduction.controller)
    outs = ["defl_tire_rear", "defl_susp_rear", "force", "defl_cabin_front", "defl_tire_front"]
    tab = pulse_bound_table(cl, cfg.pulse_model.pulses, outs, split=cfg.pulse_model.split,
                            weights={p: cfg.pulse_model.input_weight(p) for p in cfg.pulse_model.pulses})
    assert len(tab) == 25
    for b in tab:
        assert b.peak > 0 and math.isfinite(b.bound)
        assert b.ratio >= 1.0, b
    # the exact peak of the loop's pulse response matches an independent simulation of the same loop driven
    # by the rounded pulse itself (time-domain, the pulse sampled on the grid)
    b = next(x for x in tab if x.pulse == "medium" and x.output == "defl_tire_rear")
    g = pulse_generator("medium", cfg.pulse_model.split)
    wm = cfg.pulse_model.input_weight("medium")
    H = cl[list(cl.output_labels).index("defl_tire_rear"), list(cl.input_labels).index("w_pulse_medium")]
    # H = (front road → z) · wm ‖v‖₂ G_k, so H driven by v / (wm ‖v‖₂) is z on the rounded pulse q = G_k v
    t = np.linspace(0.0, PULSES["medium"].duration + 3.0, 30001)
    v = np.squeeze(control.impulse_response(control.ss(g.generator()), T=t).outputs)
    y = np.squeeze(control.forced_response(control.ss(H), T=t, U=v / (wm * g.energy)).outputs)
    assert np.max(np.abs(y)) == pytest.approx(b.peak, rel=2e-3)


def test_pulse_bound_table_rejects_bad_input(energy_loop):
    cfg, res = energy_loop
    cl = res.verify_plant.plant.lft(res.reduction.controller)
    with pytest.raises(ParameterError, match="not outputs"):
        pulse_bound_table(cl, ["tiny"], ["nope"])
    with pytest.raises(ParameterError, match="no input 'w_pulse_small'"):
        pulse_bound_table(cl[:, [0]], ["small"], ["force"])
    with pytest.raises(ParameterError, match="weight"):
        pulse_bound_table(cl, ["tiny"], ["force"], weights=0.0)


# ---------------------------------------------------------------- delay-aware vs delay-blind
def _hinf_4dof(delay: str):
    return parse_config({
        "name": "hinf4", "truck": {"load": 1.0, "design_dof": 4},
        "road": {"class": "minor", "filter_order": 3, "delays": {"treatment": "pade", "order": 1}},
        "noise": {"bits": 12, "scale": 30.0}, "solver": {"truncate": 1.0e-6},
        "design": {"delay": {"model": delay}},
        "objectives": [{"name": "hinf", "kind": "hinf", "w": ["road", "noise"],
                        "z": ["comfort", "defl_susp_rear", "defl_tire_rear", "force"], "weight": 1.0}]})


def test_delay_aware_design_survives_the_delay_the_blind_one_does_not():
    """The same H∞ problem: designed delay-blind, the realized loop with the one-sample delay is unstable;
    with the Padé lag in the design plant it is stable (the delay check on the exact sampled loop)."""
    from synth.benchmark.pipeline import run_design

    with pytest.raises(UnstableError, match="one-sample delay"):
        run_design(_hinf_4dof("none"), evaluate=False)
    res = run_design(_hinf_4dof("pade"), evaluate=False)
    assert res.delay.stable and res.delay.spectral_radius < 1
    assert res.reduction.controller.nstates <= 14
    chosen = [p for p in res.design_passes if p.chosen]
    assert len(chosen) == 1 and chosen[0].Ts == res.Ts and chosen[0].lag == pytest.approx(1.5 * chosen[0].Ts_design)
