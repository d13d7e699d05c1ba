"""Tests of synth.benchmark.evaluate: benchmark evaluation against every limit (docs/benchmark.md §4, §5, §7)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.stats

from synth.benchmark.evaluate import (
    DEFLECTIONS,
    MEASUREMENTS,
    Evaluation,
    evaluate,
    evaluate_forms,
    exceedance_probability,
    frequency_grid,
    frequency_response,
    gaussian_power,
    iso_exposure_hours,
    peak,
    simulate_lti,
    simulate_sampled_data,
)
from synth.exceptions import DimensionError, ParameterError, SignalError, UnstableError
from synth.benchmark.params import TruckParameters, benchmark_data

B_SR = 50e3  # Table 9 rear damper, N s/m


def _damper_controller(omega_f: float = 2 * math.pi * 2000.0) -> control.StateSpace:
    """``u = -b_sr s/(1 + s/ω_f) y_defl_rear``: the passive rear damper as a controller."""
    s = control.tf("s")
    k = control.ss(-B_SR * s / (1 + s / omega_f))
    B = np.hstack([np.zeros((k.nstates, 1)), k.B, np.zeros((k.nstates, 2))])
    D = np.hstack([[[0.0]], k.D, [[0.0, 0.0]]])
    return control.ss(k.A, B, k.C, D, inputs=list(MEASUREMENTS), outputs=["u"])


@pytest.fixture(scope="module")
def passive() -> Evaluation:
    return evaluate(None, loads=(1.0,))


@pytest.fixture(scope="module")
def damper() -> Evaluation:
    return evaluate(_damper_controller(), loads=(1.0,), roads=("minor",), pulses=("tiny", "medium"))


# ------------------------------------------------------------------------- Gaussian formulas
@pytest.mark.parametrize("rho", [-1.0, -0.6, 0.0, 0.3, 0.95])
def test_gaussian_power_matches_monte_carlo(rho):
    sf, sv = 2.0e4, 0.3
    rng = np.random.default_rng(1)
    z = rng.standard_normal((2, 400_000))
    F = sf * z[0]
    dv = sv * (rho * z[0] + math.sqrt(1 - rho**2) * z[1])
    p = F * dv
    g = gaussian_power(sf, sv, rho)
    scale = sf * sv
    # Monte Carlo standard error of E[p], E|p| is about sf*sv/sqrt(N) ~ 0.0016 sf*sv
    assert g.mean == pytest.approx(np.mean(p), abs=0.01 * scale)
    assert g.mean_abs == pytest.approx(np.mean(np.abs(p)), abs=0.01 * scale)
    assert g.supplied == pytest.approx(np.mean(np.maximum(p, 0)), abs=0.01 * scale)
    assert g.dissipated == pytest.approx(np.mean(np.maximum(-p, 0)), abs=0.01 * scale)
    # bookkeeping: dissipated - supplied = -E[F δ̇]
    assert g.dissipated - g.supplied == pytest.approx(-rho * scale, rel=1e-12, abs=1e-12 * scale)


def test_gaussian_power_passive_damper_supplies_nothing():
    # F = -b δ̇ (ρ = -1): E[p] = -b σ², supplied 0, dissipated b σ² (docs/benchmark.md §7: b_sr E[δ̇²])
    sv = 0.263
    g = gaussian_power(B_SR * sv, sv, -1.0)
    assert g.supplied == pytest.approx(0.0, abs=1e-9)
    assert g.dissipated == pytest.approx(B_SR * sv**2, rel=1e-12)


def test_gaussian_power_bad_input():
    with pytest.raises(ParameterError, match="rho"):
        gaussian_power(1.0, 1.0, 1.5)
    with pytest.raises(ParameterError, match="sigma_f"):
        gaussian_power(-1.0, 1.0, 0.0)


def test_exceedance_probability():
    # symmetric 3σ limit: 2(1 - Φ(3)) = 0.0026998 (normal table)
    assert exceedance_probability(1.0, -3.0, 3.0) == pytest.approx(0.0026998, rel=1e-4)
    # asymmetric limits add the two tails
    p = exceedance_probability(0.02, -0.09, 0.14)
    assert p == pytest.approx(scipy.stats.norm.cdf(-4.5) + scipy.stats.norm.sf(7.0), rel=1e-12)
    assert exceedance_probability(0.0, -1.0, 1.0) == 0.0
    with pytest.raises(ParameterError, match="lower < upper"):
        exceedance_probability(1.0, 1.0, -1.0)
    with pytest.raises(ParameterError, match="sigma"):
        exceedance_probability(-1.0, -1.0, 1.0)


def test_iso_exposure_hours_hits_table3_corners():
    # Table 3 vertical FDP in the 4-8 Hz band: 0.315 m/s² for 8 h, 1.18 m/s² for 1 h
    assert iso_exposure_hours(0.315, 0.315, 1.18) == pytest.approx(8.0)
    assert iso_exposure_hours(1.18, 0.315, 1.18) == pytest.approx(1.0)
    assert iso_exposure_hours(0.5, 0.315, 1.18) < 8.0
    with pytest.raises(ParameterError, match="boundary"):
        iso_exposure_hours(0.5, 1.18, 0.315)


# ------------------------------------------------------------------------- numerical core
def test_frequency_grid_resolves_delay_ripple():
    tau = 10.4 / 25.0  # trailer axle delay at 25 m/s (docs/benchmark.md §3)
    om = frequency_grid(2.5, 1571.0, delay=tau)
    assert om[0] == pytest.approx(2.5) and om[-1] == pytest.approx(1571.0)
    assert np.all(np.diff(om) > 0)
    assert np.max(np.diff(om)) <= 2 * math.pi / tau / 16 * (1 + 1e-9)
    with pytest.raises(ParameterError, match="omega_min"):
        frequency_grid(3.0, 2.0)


def test_frequency_response_matches_python_control():
    sys = control.rss(6, 3, 2, strictly_proper=False)
    om = np.array([0.1, 1.0, 7.0, 40.0])
    ours = frequency_response(sys, 1j * om)
    ref = np.moveaxis(sys(1j * om), -1, 0)
    np.testing.assert_allclose(ours, ref, rtol=1e-9, atol=1e-12)


def test_simulate_lti_matches_python_control():
    sys = control.ss(control.tf([1.0, 3.0], [1.0, 0.4, 25.0]))
    t = np.linspace(0, 4, 4001)
    u = np.sin(2 * t) + 0.3 * t
    ours = simulate_lti(sys, t, u[:, None])[:, 0]
    ref = control.forced_response(sys, t, u).outputs
    np.testing.assert_allclose(ours, ref, atol=1e-10 * np.max(np.abs(ref)))


def test_peak_refines_between_samples():
    t = np.linspace(0, 1, 11)
    y = 1 - (t - 0.43) ** 2  # maximum 1 at 0.43, between samples
    assert np.max(y) < 1.0 - 1e-4
    assert peak(y) == pytest.approx(1.0, abs=1e-12)
    assert peak(-y, upper=False) == pytest.approx(-1.0, abs=1e-12)


def _toy_plant() -> control.StateSpace:
    # quarter-car-like mass on a spring: inputs road w, force u; outputs deflection and acceleration
    k, b, m = 100.0, 2.0, 1.0
    A = np.array([[0, 1], [-k / m, -b / m]])
    B = np.array([[0, 0], [k / m, 1 / m]])
    C = np.array([[1, 0], [-k / m, -b / m]])
    D = np.array([[0, 0], [k / m, 1 / m]])
    return control.ss(A, B, C, D, inputs=["w", "u"], outputs=["y1", "acc"])


@pytest.mark.parametrize("delay", [0, 1])
def test_sampled_data_converges_to_continuous_loop(delay):
    P = _toy_plant()
    gain = -50.0
    Pc = control.ss(P.A, P.B, np.vstack([P.C, P.C[:1]]), np.vstack([P.D, P.D[:1]]))
    cl = Pc.lft(control.ss([], [], [], [[gain]]), nu=1, ny=1)
    errs = []
    for Ts in (4e-3, 1e-3):
        sub = 8
        n = int(round(2.0 / Ts)) * sub
        t = np.arange(n) * Ts / sub
        w = np.where(t > 0.1, 0.01 * np.minimum(1.0, (t - 0.1) / 0.02), 0.0)
        yc = simulate_lti(cl, t, w[:, None])[:, 0]
        sd = simulate_sampled_data(
            P, control.ss([], [], [], [[gain]], dt=Ts), w[:, None], sub, measurements=["y1"],
            delay_samples=delay,
        )
        errs.append(np.max(np.abs(sd["y1"] - yc)) / np.max(np.abs(yc)))
    # first-order convergence in Ts (ZOH, delay): quartering Ts cuts the error by ~4
    assert errs[1] < 0.4 * errs[0]
    assert errs[1] < 0.02


# ------------------------------------------------------------------------- passive truck, pulses
def _printed_limits() -> dict[str, tuple[float, float]]:
    """Tables 5 and 6 as printed (loaded truck), from the benchmark data."""
    lim = benchmark_data()["limits"]
    out = {k: tuple(v) for k, v in lim["suspension"].items() if k.startswith("defl")}
    for k, ext in lim["tire"]["static_compression_printed"].items():
        out[k] = (lim["tire"]["compression_printed"][k], ext)
    return out


@pytest.mark.parametrize("pulse", ["tiny", "small", "medium", "large", "huge"])
def test_passive_pulse_peaks_reproduce_table2_criticality(passive, pulse):
    # docs/benchmark.md §4 (validation, confirmed): the smallest q_max at which any suspension or tire
    # deflection of the passive loaded truck reaches its printed limit reproduces Table 2 to all
    # printed digits; binding variables: tiny front tire compression, small trailer tire lift-off,
    # medium/large/huge rear suspension compression.
    from synth.benchmark.road import PULSES

    lim = _printed_limits()
    crit = {}
    for d in DEFLECTIONS[:6]:  # suspension and tires (Table 2 ignores the cabin mounts)
        ext = passive.figure(f"peak_{d}_ext", load=1.0, pulse=pulse).value
        comp = passive.figure(f"peak_{d}_comp", load=1.0, pulse=pulse).value
        crit[(d, "upper")] = PULSES[pulse].q_max * lim[d][1] / ext
        crit[(d, "lower")] = PULSES[pulse].q_max * lim[d][0] / comp
    binding = min(crit, key=crit.get)
    expected = {"tiny": ("defl_tire_front", "lower"), "small": ("defl_tire_trailer", "upper")}
    assert binding == expected.get(pulse, ("defl_susp_rear", "lower"))
    q = crit[binding]
    digits = len(repr(PULSES[pulse].q_max).split(".")[1])  # decimals printed in Table 2
    assert round(q, digits) == pytest.approx(PULSES[pulse].q_max, abs=1e-12)


def test_passive_cabin_mount_and_damper_peaks(passive):
    # docs/benchmark.md §4: passive front cabin mount peaks 0.056 / 0.070 / 0.065 m on medium/large/huge
    for pulse, ref in (("medium", 0.056), ("large", 0.070), ("huge", 0.065)):
        f = passive.figure("peak_defl_cabin_front_ext", load=1.0, pulse=pulse)
        assert f.value == pytest.approx(ref, abs=0.0005)
        # the effective limit is the passive peak itself, the printed 0.05 m is reported beside it
        assert f.limit == pytest.approx(f.value) and f.printed_limit == pytest.approx(0.05)
    # docs/benchmark.md §5: passive rear damper force peaks at 95.9 kN on medium (largest of the five),
    # peak power 184 kW
    forces = {p: passive.figure("peak_force_actuator", load=1.0, pulse=p).value for p in
              ("tiny", "small", "medium", "large", "huge")}
    assert max(forces, key=forces.get) == "medium"
    assert forces["medium"] == pytest.approx(95.9e3, rel=2e-3)
    pw = passive.figure("peak_power_dissipated", load=1.0, pulse="medium").value
    assert pw == pytest.approx(184e3, rel=5e-3)
    assert passive.figure("peak_power_supplied", load=1.0, pulse="medium").value == 0.0


def test_passive_tiny_pulse_effective_limit(passive):
    # docs/benchmark.md §4: at the rounded Table 2 amplitude the passive truck is a hair over the printed
    # front tire compression limit (-0.06907 vs -0.069 m); the effective limit is its own peak
    f = passive.figure("peak_defl_tire_front_comp", load=1.0, pulse="tiny")
    assert f.value == pytest.approx(-0.06907, abs=5e-5)
    assert f.limit == pytest.approx(f.value) and f.passed
    assert passive.passed


# ------------------------------------------------------------------------- passive truck, roads
@pytest.mark.parametrize(
    "name, ref, half_unit",
    [
        # docs/benchmark.md §7 (loaded, 25 m/s, minor road, exact delays), as printed; half_unit is
        # half a unit of the last printed digit (1.757 m/s² -> 5e-4, 12.07 mm -> 5e-6 m, 3.46 kW -> 5 W)
        ("rms_acc_cabin", 1.757, 5e-4),
        ("rms_acc_cabin_w", 1.012, 5e-4),
        ("rms_defl_susp_front", 12.07e-3, 5e-6),
        ("rms_defl_susp_rear", 19.35e-3, 5e-6),
        ("rms_defl_susp_trailer", 15.49e-3, 5e-6),
        ("rms_defl_tire_front", 5.25e-3, 5e-6),
        ("rms_defl_tire_rear", 4.73e-3, 5e-6),
        ("rms_defl_tire_trailer", 4.16e-3, 5e-6),
        ("rms_defl_cabin_front", 10.77e-3, 5e-6),
        ("rms_defl_cabin_rear", 5.76e-3, 5e-6),
        ("rms_rate_susp_rear", 0.263, 5e-4),
        ("power_dissipated", 3.46e3, 5.0),
    ],
)
def test_passive_spec_section7_figures(passive, name, ref, half_unit):
    # every figure reproduces to all printed digits. Measured deviations: at most 0.07 %, except the
    # 3-digit damper power (3456.1 W vs 3.46 kW, -0.11 %, inside its printed half unit of 0.14 %)
    v = passive.figure(name, load=1.0, road="minor").value
    assert abs(v - ref) <= half_unit, (name, v, ref)
    assert v == pytest.approx(ref, rel=1.2e-3)


def test_passive_power_bookkeeping(passive):
    for road in ("minor", "motorway"):
        sup = passive.figure("power_supplied", load=1.0, road=road).value
        dis = passive.figure("power_dissipated", load=1.0, road=road).value
        rate = passive.figure("rms_rate_susp_rear", load=1.0, road=road).value
        assert sup == pytest.approx(0.0, abs=1e-9 * dis)
        # passive damper: dissipated = b_sr E[δ̇²] = -E[F δ̇] (docs/benchmark.md §7)
        assert dis == pytest.approx(B_SR * rate**2, rel=1e-9)


def test_spectral_rms_matches_simulated_road_realization():
    # a long seeded realization of the minor road through the passive truck with the exact delays
    from synth.benchmark.road import road_realization
    from synth.benchmark.truck import truck_model

    p = TruckParameters.loaded()
    v, dt, T = 25.0, 1e-3, 600.0
    t = np.arange(int(T / dt)) * dt
    w = road_realization("minor", v, t, rng=7)
    nr, nt = round((p.a + p.b) / v / dt), round((p.a + p.c + p.e) / v / dt)  # 140, 416 samples
    W = np.stack([w, np.roll(w, nr), np.roll(w, nt)], axis=1)  # realization is periodic in T
    G = truck_model(p, active=False)
    names = list(G.output_labels)
    keep = [names.index(s) for s in ("defl_susp_rear", "acc_cabin", "defl_cabin_front")]
    sys = control.ss(G.A, np.asarray(G.B)[:, :3], np.asarray(G.C)[keep], np.asarray(G.D)[keep][:, :3])
    y = simulate_lti(sys, t, W)[int(20 / dt):]  # drop the start-up transient
    ev = evaluate(None, loads=(1.0,), roads=("minor",), pulses=())
    for j, s in enumerate(("defl_susp_rear", "acc_cabin", "defl_cabin_front")):
        exact = ev.figure(f"rms_{s}", load=1.0, road="minor").value
        # ~580 s of a response with correlation times below 1 s: RMS scatter about 1-2 %
        assert np.sqrt(np.mean(y[:, j] ** 2)) == pytest.approx(exact, rel=0.05)


# ------------------------------------------------------------------------- controllers
def test_damper_controller_reproduces_passive(damper):
    assert damper.form == "continuous"
    for f in damper.figures:
        if f.kind in ("rms", "peak") and f.passive_value:
            assert f.value == pytest.approx(f.passive_value, rel=5e-3), (f.name, f.scenario)
    dis = damper.figure("power_dissipated", load=1.0, road="minor")
    sup = damper.figure("power_supplied", load=1.0, road="minor")
    assert dis.value == pytest.approx(dis.passive_value, rel=5e-3)
    assert sup.value < 1e-3 * dis.value


def test_tustin_discretized_damper_converges_to_continuous(damper):
    K = _damper_controller()
    kw = dict(loads=(1.0,), roads=("minor",), pulses=("tiny", "medium"), delay_samples=0)
    keys = [
        ("rms_acc_cabin_w", "minor", None),
        ("rms_defl_susp_rear", "minor", None),
        ("power_dissipated", "minor", None),
        ("peak_defl_susp_rear_comp", None, "medium"),
        ("peak_force_actuator", None, "medium"),
        ("peak_defl_cabin_front_ext", None, "medium"),
    ]
    errs = {}
    for Ts in (2e-3, 2.5e-4):
        ev = evaluate(control.sample_system(K, Ts, method="tustin"), **kw)
        assert ev.form == "discrete"
        errs[Ts] = max(
            abs(ev.figure(n, load=1.0, road=r, pulse=p).value
                / damper.figure(n, load=1.0, road=r, pulse=p).value - 1)
            for n, r, p in keys
        )
    assert errs[2.5e-4] < 2e-3  # sampled-data path agrees with the continuous one ...
    assert errs[2.5e-4] < 0.5 * errs[2e-3]  # ... and converges as Ts -> 0


def test_held_force_peak_is_its_largest_sample():
    """A digital controller's force is a ZOH staircase: its peak is the largest held value.

    The parabolic refinement of `peak` (right for smooth extrema) overshoots a jump by 1/8 of it;
    it once reported 109.7 kN for a force held at 97.5 kN.
    """
    from synth.benchmark.evaluate import simulate_sampled_data
    from synth.benchmark.evaluate.pulses import _pulse_values
    from synth.benchmark.truck import truck_model

    K = control.sample_system(_damper_controller(), 0.006, method="tustin")
    G = truck_model(TruckParameters.at_load(1.0), active=True)
    sub, n_s = 12, 300
    t = np.arange(n_s * sub) * (0.006 / sub)
    from synth.benchmark.road import axle_delays, rounded_pulse

    tau_r, tau_t = axle_delays(TruckParameters.at_load(1.0), 25.0)
    w = np.stack([rounded_pulse(t - tau, 0.0315, 0.049) for tau in (0.0, tau_r, tau_t)], axis=1)
    r = simulate_sampled_data(G, K, w, sub, delay_samples=1)
    names = list(G.output_labels)
    series = {n: r.y[:, i] for i, n in enumerate(names)}
    series["force_actuator"], series["t"] = r.u, t
    series["acc_cabin_w"] = series["acc_driver_w"] = series["acc_cabin"]  # not under test here
    held = _pulse_values(series, held_force=True)
    assert held["peak_force_actuator"] == pytest.approx(np.max(np.abs(r.u)), rel=1e-15)
    smooth = _pulse_values(series)  # the refinement treats the staircase as smooth: too high
    assert smooth["peak_force_actuator"] > held["peak_force_actuator"] * (1 + 1e-3)
    # the evaluation of a discrete controller uses the held value
    ev = evaluate(K, loads=(1.0,), roads=(), pulses=("small",), delay_samples=1)
    assert ev.figure("peak_force_actuator", load=1.0, pulse="small").value <= 1.0005 * held["peak_force_actuator"]


def test_discrete_with_quantizers_reports_clipping():
    from synth.benchmark.spec import measurement_quantizers

    K = control.sample_system(_damper_controller(2 * math.pi * 50), 2e-3, method="tustin")
    tight = measurement_quantizers({"y_defl_rear": 0.02})  # ±2 cm range: the medium pulse clips it
    ev = evaluate(K, loads=(1.0,), roads=("minor",), pulses=("medium",), quantizers=tight)
    clip = ev.figure("clipped_y_defl_rear", load=1.0, pulse="medium")
    assert clip.kind == "clipping" and 0.0 < clip.value < 1.0
    assert any("y_defl_rear clipped" in w for w in ev.warnings)
    assert ev.figure("clipped_y_defl_front", load=1.0, pulse="medium").value == 0.0


def test_evaluate_forms_and_unloaded():
    out = evaluate_forms({"passive": None}, loads=(0.0,), roads=("motorway",), pulses=("small",))
    ev = out["passive"]
    assert ev.form == "passive"
    # docs/benchmark.md §5: the unloaded trailer tire lifts off on every pulse even on the passive truck;
    # the effective-limit rule keeps the passive truck passing
    f = ev.figure("peak_defl_tire_trailer_ext", load=0.0, pulse="small")
    assert f.value > f.printed_limit and f.passed


def test_evaluation_lookup_and_table(passive):
    assert len(passive.by_name("rms_acc_cabin_w")) == 2  # minor and motorway
    with pytest.raises(SignalError, match="no figure named"):
        passive.by_name("nonsense")
    with pytest.raises(SignalError, match="not evaluated"):
        passive.figure("rms_acc_cabin_w", load=0.5, road="minor")
    text = passive.table(only_limits=True)
    assert "peak_force_actuator" in text and "overall: PASS" in text


# ------------------------------------------------------------------------- bad input
def test_bad_inputs():
    with pytest.raises(ParameterError, match="unknown road 'gravel'"):
        evaluate(None, roads=("gravel",))
    with pytest.raises(ParameterError, match="unknown pulse 'giant'"):
        evaluate(None, pulses=("giant",))
    with pytest.raises(ParameterError, match=r"load fraction must be in \[0, 1\], got 1.3"):
        evaluate(None, loads=(1.3,))
    with pytest.raises(ParameterError, match="speed v"):
        evaluate(None, v=-1.0)
    with pytest.raises(DimensionError, match="4 inputs, 1 output"):
        evaluate(control.ss([], [], [], [[1.0, 2.0, 3.0]]))
    with pytest.raises(SignalError, match="unknown measurement"):
        evaluate(_damper_controller(), noise={"y_acc_middle": 1.0})
    with pytest.raises(ParameterError, match="delay_samples"):
        evaluate(_damper_controller(), delay_samples=-1)


def test_unstable_loop_is_rejected():
    # negative damping: u = +b s/(1+s/ω_f) y_defl_rear destabilizes the rear axle
    K = -1.0 * _damper_controller()
    with pytest.raises(UnstableError, match="unstable at load=1.0"):
        evaluate(K, loads=(1.0,), roads=("minor",), pulses=())


def test_no_pass_tolerance_and_zero_passive_improvement(damper):
    # passive supplied power is zero (up to round-off): no relative improvement is defined
    assert damper.figure("power_supplied", load=1.0, road="minor").improvement is None
    # a limit holds or it does not: the verdict is the sign of the margin, no tolerance
    margins = [f for f in damper.figures if f.margin is not None]
    assert margins
    for f in margins:
        assert f.passed == (f.margin >= 0.0)
    with pytest.raises(TypeError, match="tolerance"):
        evaluate(None, tolerance=1e-3)  # the parameter is gone
    # a value a hair beyond its limit fails
    from synth.benchmark.evaluate import Scenario
    from synth.benchmark.evaluate.figures import _make_figure

    sc = Scenario(1.0, 25.0, pulse="tiny")
    assert _make_figure("x", sc, 1.0 + 1e-12, "m", "peak", limit=1.0).passed is False
    assert _make_figure("x", sc, 1.0, "m", "peak", limit=1.0).passed is True


def test_measurement_noise_contribution_matches_h2_norm():
    # u = k/(1 + s/ω) (y_defl_front + n), white n of intensity N: the force variance added by the
    # noise is N ||T||²_2 with T = K/(1 - K G_y1u) (positive feedback), the H2 norm from python-control;
    # the evaluation integrates to π/0.002 rad/s only, which misses (2/π)(ω/1571) ≈ 0.4 % of it
    from synth.benchmark.truck import truck_model

    k, om = 2e5, 2 * math.pi * 1.0
    K1 = control.ss(control.tf([k], [1 / om, 1]))
    K = control.ss(K1.A, np.hstack([K1.B, np.zeros((1, 3))]), K1.C, np.hstack([K1.D, np.zeros((1, 3))]))
    G = truck_model(TruckParameters.loaded(), active=True)
    g = G[list(G.output_labels).index("y_defl_front"), 3]
    T = control.feedback(K1, g, sign=1)
    N = 1e-9
    kw = dict(loads=(1.0,), roads=("minor",), pulses=())
    quiet = evaluate(K, **kw).figure("rms_force_actuator", load=1.0, road="minor").value
    noisy = evaluate(K, noise={"y_defl_front": N}, **kw).figure("rms_force_actuator", load=1.0, road="minor").value
    assert noisy**2 - quiet**2 == pytest.approx(N * control.norm(T, p=2) ** 2, rel=0.01)


def test_controller_inputs_are_matched_by_label():
    K = _damper_controller()
    perm = [2, 0, 3, 1]
    Kp = control.ss(K.A, np.asarray(K.B)[:, perm], K.C, np.asarray(K.D)[:, perm],
                    inputs=[MEASUREMENTS[i] for i in perm])
    kw = dict(loads=(1.0,), roads=("minor",), pulses=())
    a = evaluate(K, **kw).figure("rms_defl_susp_rear", load=1.0, road="minor").value
    b = evaluate(Kp, **kw).figure("rms_defl_susp_rear", load=1.0, road="minor").value
    assert a == pytest.approx(b, rel=1e-12)


def test_a_peak_no_controller_can_move_is_compared_on_the_same_grid():
    """The tiny pulse's front-tire compression peaks within ~4 ms, before the first command of a digital
    controller acts (Ts = 6 ms, one sample of delay): a controller that outputs nothing reaches exactly the
    passive truck's own peak there, which is the effective limit (docs/benchmark.md §4).  The verdict must
    not come from the road's interpolation on two different fine grids (the continuous grid put the
    passive peak 2e-6 below the sampled-data one, and the zero controller "missed" its limit)."""
    import control

    from synth.benchmark.evaluate import evaluate

    K0 = control.ss(np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((1, 0)), np.zeros((1, 4)), 0.006)
    ev = evaluate(K0, loads=(1.0,), roads=(), pulses=("tiny",), quantizers=None, noise=np.zeros(4))
    f = next(f for f in ev.figures if f.name == "peak_defl_tire_front_comp")
    assert f.limit == pytest.approx(f.passive_value, rel=0, abs=0) or f.limit == f.printed_limit
    assert f.passed, (f.value, f.limit, f.passive_value)
    assert abs(f.value - f.passive_value) <= 1e-8 * abs(f.passive_value)
