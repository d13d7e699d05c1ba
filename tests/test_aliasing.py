"""Tests of the exact average power of sampled-data loops (synth.lti.aliasing) and its use by the
evaluation (digital forms) and the digital limit.

Known answers and independent paths:

* the closed-form alias sum (intersample Gramian, Van Loan) against the brute-force truncated sum of
  the harmonics' frequency responses, converging in the number of harmonics;
* the exact power of a small sampled-data loop against a long seeded realization simulated in the
  time domain by :func:`synth.benchmark.evaluate.simulate_sampled_data` (exact ZOH, fine grid), within the
  Monte-Carlo error the test computes (batch means), while the fundamental-only model is outside it;
* the committed digital limit controller of the fundamental-only model
  (tests/data/digital_limit_fundamental_only_load1.json, results/limit/default_digital_load1 of
  commit 6407b7c): that model rates it 0.7825 m/s²; the independent sampled-data evaluation of
  issue 11 (written apart from synth, every alias term kept) finds 0.924 m/s² and a rear-suspension
  3σ of 153 mm;
* the digital limit's verification (slow): passes on the exact model, fails when the design model
  is the fundamental-only one.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import control
import numpy as np
import pytest

from synth.benchmark import evaluate as E
from synth.benchmark.evaluate import controller as E_controller
from synth.benchmark.evaluate import models as E_models
from synth.benchmark.evaluate import pulses as E_pulses
from synth.benchmark.evaluate import stochastic as E_stochastic
from synth.lti.sampled import sampled_plant
from synth.exceptions import DimensionError, ParameterError
from synth.realize.export import controller_from_dict
from synth.lti.aliasing import alias_factor, alias_sum, hold_gramians, truncated_alias_sum, zoh_factor
from synth.benchmark.params import TruckParameters

DATA = Path(__file__).parent / "data"


def _two_outputs() -> control.StateSpace:
    """A lightly damped resonance with a lag (strictly proper) and a band-pass with feedthrough."""
    G1 = control.ss(control.tf([1, 3], [1, 0.4, 25]) * control.tf([50], [1, 50]))
    G2 = control.ss(control.tf([2, 0.5, 30], [1, 2, 400]))
    s = control.append(G1, G2)
    return control.ss(s.A, s.B @ np.ones((2, 1)), s.C, s.D @ np.ones((2, 1)))


# ------------------------------------------------------------------------------ the closed form
def test_closed_form_alias_sum_equals_brute_force_sum():
    sys, Ts = _two_outputs(), 0.05
    w = np.array([0.3, 5.0, 30.0, 62.0, 100.0, 400.0])  # below and above Nyquist (62.8 rad/s)
    pairs = [(0, 0), (1, 1), (0, 1)]
    exact = alias_sum(hold_gramians(sys, Ts, pairs), w)
    errs = np.array([np.max(np.abs(truncated_alias_sum(sys, Ts, w, K, pairs) - exact) / np.abs(exact), axis=0)
                     for K in (10, 100, 1000, 10000)])  # (K, pair)
    # strictly proper output: terms ~ m^-4, the truncated sum reaches the closed form to rounding
    assert errs[-1, 0] < 1e-12
    # with feedthrough the terms fall as m^-2 and the truncation error as 1/K: converging to the closed form
    assert np.all(errs[1:, 1] < errs[:-1, 1] / 5.0) and errs[-1, 1] < 1e-4
    assert np.all(errs[1:, 2] < errs[:-1, 2]) and errs[-1, 2] < 1e-4
    # Hermitian: the (1, 0) pair is the conjugate of (0, 1)
    assert np.allclose(alias_sum(hold_gramians(sys, Ts, [(1, 0)]), w)[:, 0], np.conj(exact[:, 2]), rtol=1e-12)


def test_alias_factor_is_the_sum_without_the_fundamental_and_nonnegative():
    sys, Ts = _two_outputs(), 0.05
    w = np.linspace(0.1, 500.0, 301)
    g = hold_gramians(sys, Ts)
    gam = alias_factor(g, w)
    brute = truncated_alias_sum(sys, Ts, w, 3000)
    G = E.frequency_response(sys, 1j * w)[:, :, 0] * zoh_factor(w, Ts)[:, None]
    ref = brute - np.abs(G) ** 2
    assert np.allclose(gam[:, 0], ref[:, 0], rtol=1e-6, atol=1e-14)  # strictly proper: converged
    # with feedthrough D = 2 the truncated sum misses Σ_{|m|>3000} |D h|² ≈ |D|² 8 sin²(νTs/2)/(4π² 3000)
    bound = 4.0 * 8.0 * np.sin(w * Ts / 2) ** 2 / (4 * math.pi**2 * 3000) * 1.05
    assert np.all(np.abs(gam[:, 1] - ref[:, 1]) <= bound + 1e-14)
    assert np.all(gam[:, 1].real >= ref[:, 1].real - 1e-14)  # the truncated sum only misses power
    assert np.all(gam.real >= 0.0)
    # a held signal itself (C = 0, D = 1): Σ_m |h|² = 1 exactly (Parseval of the staircase)
    one = control.ss(np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), np.ones((1, 1)))
    assert np.allclose(alias_sum(hold_gramians(one, Ts), w).real, 1.0, rtol=1e-12)


def test_aliasing_bad_input():
    sys = _two_outputs()
    with pytest.raises(ParameterError, match="Ts"):
        hold_gramians(sys, 0.0)
    with pytest.raises(ParameterError, match="pairs"):
        hold_gramians(sys, 0.05, [(0, 2)])
    with pytest.raises(DimensionError, match="one"):
        hold_gramians(control.ss(np.eye(2) * -1, np.eye(2), np.eye(2), np.zeros((2, 2))), 0.05)
    with pytest.raises(ParameterError, match="continuous"):
        hold_gramians(control.ss(0.5, 1, 1, 0, 0.1), 0.05)
    with pytest.raises(ParameterError, match="harmonics"):
        truncated_alias_sum(sys, 0.05, np.array([1.0]), -1)


# ------------------------------------------------------------------------------ a sampled-data loop
def _quarter_car() -> control.StateSpace:
    """Mass on a spring-damper over a road height w; force u; outputs: deflection x - w, position x,
    and the acceleration (feedthrough from the road and the force), measured by the controller."""
    m, k, c = 1.0, 400.0, 4.0
    A = np.array([[0.0, 1.0], [-k / m, -c / m]])
    B = np.array([[0.0, 0.0], [k / m, 1.0 / m]])  # inputs [w, u]
    C = np.array([[1.0, 0.0], [1.0, 0.0], [-k / m, -c / m]])
    D = np.array([[-1.0, 0.0], [0.0, 0.0], [k / m, 1.0 / m]])
    return control.ss(A, B, C, D, inputs=["w", "u"], outputs=["defl", "pos", "acc"])


def _exact_and_fundamental(G: control.StateSpace, K: control.StateSpace, a: float, s2: float, d: int):
    """Variances of ``defl, pos`` for road = OU process (S(ν) = 2 a s2/(ν² + a²), two-sided), the
    controller on ``defl``: the formula of synth.lti.aliasing written out (fundamental + |β|² γ)."""
    Ts = float(K.dt)
    w = np.concatenate([np.linspace(0.0, 200.0, 40001)[:-1], np.geomspace(200.0, 2e5, 60001)])
    Gj = E.frequency_response(G, 1j * w)
    Gd = E.frequency_response(sampled_plant(G, Ts, d), np.exp(1j * w * Ts))[:, 0, 1]
    Kd = E.frequency_response(K, np.exp(1j * w * Ts))[:, 0, 0]
    M = np.exp(-1j * w * Ts * d) * Kd / (1.0 - Kd * Gd)
    beta = M * Gj[:, 0, 0]  # applied samples per road component
    h = zoh_factor(w, Ts)
    F0 = Gj[:, :2, 0] + Gj[:, :2, 1] * (h * beta)[:, None]
    plant_u = control.ss(G.A, G.B[:, 1:], G.C[:2], G.D[:2, 1:])
    gam = alias_factor(hold_gramians(plant_u, Ts), w).real
    S = 2.0 * a * s2 / (w**2 + a**2)
    fund = 2.0 * np.trapezoid(S[:, None] * np.abs(F0) ** 2, w, axis=0) / (2.0 * math.pi)
    alias = 2.0 * np.trapezoid(S[:, None] * np.abs(beta[:, None]) ** 2 * gam, w, axis=0) / (2.0 * math.pi)
    return fund + alias, fund


def test_exact_power_matches_a_long_sampled_data_simulation():
    """Road with much power above Nyquist, a controller with its gain at Nyquist: the harmonics of the
    held force carry ~29 % of the position variance (~11 % of the deflection's); exact power within
    the Monte-Carlo error of a seeded 1200 s realization, the fundamental-only model far outside it."""
    G = _quarter_car()
    Ts, d, substeps = 0.05, 1, 40
    # difference on the deflection: zero gain at DC, 300 N/m at Nyquist (z = -1); loop radius 0.916
    K = control.ss(control.tf([150.0, -150.0], [1.0, 0.0], Ts))
    a, s2 = 150.0, 1e-4  # OU road: corner 150 rad/s (Nyquist 62.8 rad/s), variance 1e-4 m²
    exact, fund = _exact_and_fundamental(G, K, a, s2, d)
    rng = np.random.default_rng(20261215)
    dt = Ts / substeps
    n = int(1200.0 / Ts) * substeps
    phi = math.exp(-a * dt)
    e = rng.standard_normal(n) * math.sqrt(s2 * (1.0 - phi**2))
    w = np.empty(n)
    w[0] = rng.standard_normal() * math.sqrt(s2)
    for i in range(1, n):  # exact AR(1) samples of the OU process
        w[i] = phi * w[i - 1] + e[i]
    res = E.simulate_sampled_data(G, K, w[:, None], substeps, measurements=("defl",), delay_samples=d)
    y = res.y[int(20.0 / dt):, :2]  # drop the start-up
    batches = np.array_split(y**2, 40)
    means = np.array([b.mean(axis=0) for b in batches])
    mc, se = means.mean(axis=0), means.std(axis=0, ddof=1) / math.sqrt(len(batches))
    assert np.all(np.abs(exact - mc) < 3.0 * se + 2e-3 * mc)  # the simulator's linear road interpolation
    assert np.all(np.abs(fund - mc) > 5.0 * se)  # the fundamental-only model misses the harmonics
    assert (exact - fund)[1] / exact[1] > 0.25


# ------------------------------------------------------------------------------ the benchmark truck
def test_fundamental_only_model_misrates_a_controller_with_gain_near_nyquist():
    """The digital limit of the fundamental-only model: 0.7825 there, 0.924 / 153 mm (issue 11's
    independent evaluation) exactly; a smooth design (the default LMI design, 0.8345) barely moves."""
    K = controller_from_dict(json.load(open(DATA / "digital_limit_fundamental_only_load1.json")))
    noise = (4.3988227844238284e-12, 4.3988227844238284e-12, 1.221895217895508e-05, 1.221895217895508e-05)
    band = math.pi / float(K.dt)  # the limit problem's noise: white on the Nyquist band
    ctrl = E_controller._as_controller(K, noise=noise, quantizers=None, delay_samples=1, noise_band=band)
    p = TruckParameters.at_load(1.0)
    sp = E_stochastic._spectral(p, 25.0, ctrl, E_models._check_stable(p, ctrl, 1.0))
    exact = E_stochastic._stochastic_values(p, 25.0, "minor", ctrl, sp, harmonics=True)
    fund = E_stochastic._stochastic_values(p, 25.0, "minor", ctrl, sp, harmonics=False)
    assert fund["acc_cabin_w"] == pytest.approx(0.7825, rel=5e-3)
    assert exact["acc_cabin_w"] == pytest.approx(0.924, rel=2e-3)
    assert 3.0 * exact["defl_susp_rear"] == pytest.approx(0.153, rel=5e-3)
    assert 3.0 * exact["defl_susp_rear"] > 0.09  # the 90 mm compression limit at 3σ is broken


def test_high_band_tail_is_within_its_error_estimate():
    """The road above the grid of a digital loop: the tail estimate beyond 8 π/0.002 agrees with the
    band continued to 16 π/0.002 within the stated error estimate (variance of the comfort and the
    rear-suspension deflection of the gain-near-Nyquist controller)."""
    K = controller_from_dict(json.load(open(DATA / "digital_limit_fundamental_only_load1.json")))
    ctrl = E_controller._as_controller(K, noise=None, quantizers=None, delay_samples=1, noise_band=300.0)
    p = TruckParameters.at_load(1.0)
    poles = E_models._check_stable(p, ctrl, 1.0)
    iy = list(range(4))
    names = list(E_models._truck(p, True).output_labels)
    iy = [names.index(m) for m in E.MEASUREMENTS]
    pairs = [("acc_cabin_w",) * 2, ("defl_susp_rear",) * 2]
    fn = lambda w: E_models._road_psd(w, "minor", 25.0)  # noqa: E731
    out = {}
    for f in (8.0, 16.0):
        old = E_stochastic._HIGH_BAND_FACTOR
        try:
            E_stochastic._HIGH_BAND_FACTOR = f
            out[f] = E_stochastic._high_band(p, 25.0, ctrl, iy, poles, pairs)
        finally:
            E_stochastic._HIGH_BAND_FACTOR = old
    for pair in pairs:
        b8, t8, e8 = E_stochastic._high_band_covariance(out[8.0], *pair, fn)
        b16, t16, e16 = E_stochastic._high_band_covariance(out[16.0], *pair, fn)
        assert t8 > 0 and e8 > 0
        assert abs((b8 + t8) - (b16 + t16)) <= e8 + e16
        assert b16 > b8  # the longer band carries more of it


@pytest.mark.slow
def test_digital_limit_verification_fails_on_the_fundamental_only_model():
    """The digital limit designed on the exact model verifies (sampled-data evaluation); designed on
    the fundamental-only model it does not (comfort mismatch, σ's over their bounds)."""
    from synth.benchmark.spec import sample_time
    from synth.benchmark.limit import LimitProblem, prepare, solve_limit, takenaka_malmquist

    problem = LimitProblem(load=1.0, pulses=("small", "medium")).digital(sample_time(14))
    res = {}
    for al in (True, False):
        data = prepare(problem, takenaka_malmquist(6), aliasing=al)
        res[al] = solve_limit(data, verify=True).verification
    assert res[True].passed and res[True].comfort_mismatch < 1e-3 and res[True].worst_sigma_ratio <= 1.0
    assert not res[False].passed
    assert res[False].comfort_mismatch > 0.05 and res[False].worst_sigma_ratio > 1.5


# ------------------------------------------------------------------------------ anti-alias filter
@pytest.mark.parametrize("order", [1, 2, 4])
def test_anti_alias_filter_dc_gain_and_phase_lag(order):
    """Butterworth: unit DC gain, |F| = 1/√2 and a phase lag of order·45° at the corner."""
    from synth.lti.aliasing import AntiAliasFilter

    F = AntiAliasFilter(order, 40.0).system()
    wc = 2 * math.pi * 40.0
    f = E.frequency_response(F, 1j * np.array([1e-6, wc, 10 * wc]))[:, 0, 0]
    assert float(np.real(F.dcgain())) == pytest.approx(1.0, abs=1e-12)
    assert abs(f[0] - 1.0) < 1e-7  # and a phase lag ~ ω · order-dependent group delay at low ω
    assert abs(f[1]) == pytest.approx(1 / math.sqrt(2), rel=1e-9)
    assert np.angle(f[1] * np.exp(1j * order * math.pi / 4)) == pytest.approx(0.0, abs=1e-9)
    assert abs(f[2]) == pytest.approx(10.0**-order, rel=0.01)  # -20·order dB/decade


def test_filtered_truck_measurements_are_the_filter_times_the_truck():
    from synth.lti.aliasing import AntiAliasFilter, filter_outputs

    G = E_models._truck(TruckParameters.at_load(1.0), True)
    filt = AntiAliasFilter(2, 40.0)
    Gf = filter_outputs(G, filt, E.MEASUREMENTS)
    assert Gf.nstates == G.nstates + 8 and list(Gf.output_labels) == list(G.output_labels)
    s = 1j * np.array([0.5, 10.0, 80.0, 250.0, 2000.0])
    a, b = E.frequency_response(G, s), E.frequency_response(Gf, s)
    f = E.frequency_response(filt.system(), s)[:, 0, 0]
    names = list(G.output_labels)
    for m in E.MEASUREMENTS:
        i = names.index(m)
        assert np.allclose(b[:, i, :], f[:, None] * a[:, i, :], rtol=1e-8, atol=1e-12 * np.abs(a[:, i, :]).max())
    other = [i for i, n in enumerate(names) if n not in E.MEASUREMENTS]
    assert np.allclose(b[:, other, :], a[:, other, :], rtol=1e-7, atol=1e-9 * np.abs(a).max())
    # the evaluation runs the loop on the filtered truck: same passive reference, different design figures
    ev0 = E.evaluate(None, loads=(1.0,), roads=("minor",), pulses=())
    ev1 = E.evaluate(None, loads=(1.0,), roads=("minor",), pulses=(), anti_alias=filt)
    assert ev0.figure("rms_acc_cabin_w", load=1.0, road="minor").value == ev1.figure(
        "rms_acc_cabin_w", load=1.0, road="minor").value


@pytest.mark.parametrize("field,value,words", [
    ("order", 0, "greater than or equal to 1"), ("order", 9, "less than or equal to 8"),
    ("corner_hz", 0.0, "greater than 0"), ("corner_hz", "fast", "number"),
])
def test_anti_alias_bad_config_named(field, value, words):
    from synth.benchmark.config import parse_config
    from synth.exceptions import ConfigError

    good = {"order": 2, "corner_hz": 40.0}
    data = {"name": "t", "objectives": [{"kind": "h2", "w": ["road"], "z": ["comfort"], "weight": 1.0}],
            "discretization": {"anti_alias": {**good, field: value}}}
    with pytest.raises(ConfigError) as info:
        parse_config(data)
    assert f"discretization.anti_alias.{field}" in str(info.value) and words in str(info.value)
    cfg = parse_config({**data, "discretization": {"anti_alias": good}})
    assert cfg.discretization.anti_alias_filter().corner_hz == 40.0
    assert parse_config({**data, "discretization": {}}).discretization.anti_alias_filter() is None


def test_anti_alias_filter_bad_input():
    from synth.lti.aliasing import AntiAliasFilter, filter_outputs

    with pytest.raises(ParameterError, match="anti_alias.order"):
        AntiAliasFilter(0, 40.0)
    with pytest.raises(ParameterError, match="anti_alias.corner_hz"):
        AntiAliasFilter(2, -1.0)
    with pytest.raises(ParameterError, match="y_nope"):
        filter_outputs(_quarter_car(), AntiAliasFilter(2, 40.0), ["y_nope"])
    with pytest.raises(ParameterError, match="anti_alias"):
        E.evaluate(None, loads=(1.0,), roads=("minor",), pulses=(), anti_alias=(2, 40.0))


@pytest.mark.slow
def test_exact_power_of_the_truck_matches_a_seeded_road_realization():
    """Full truck, the fundamental-only digital limit controller (gain near and above Nyquist on the
    axle accelerometers): a 300 s seeded minor-road realization with exact axle delays (sample
    shifts of a periodic realization) through simulate_sampled_data at Ts/40; the exact weighted cabin
    RMS and rear-suspension σ within the Monte-Carlo error, the fundamental-only ones outside it."""
    from synth.benchmark.road import road_realization

    K = controller_from_dict(json.load(open(DATA / "digital_limit_fundamental_only_load1.json")))
    Ts, substeps, v = float(K.dt), 40, 25.0
    p = TruckParameters.at_load(1.0)
    ctrl = E_controller._as_controller(K, noise=None, quantizers=None, delay_samples=1, noise_band=300.0)
    sp = E_stochastic._spectral(p, v, ctrl, E_models._check_stable(p, ctrl, 1.0))
    exact = E_stochastic._stochastic_values(p, v, "minor", ctrl, sp, harmonics=True)
    fund = E_stochastic._stochastic_values(p, v, "minor", ctrl, sp, harmonics=False)
    dt = Ts / substeps
    n = int(300.0 / Ts) * substeps
    t = np.arange(n) * dt
    w = road_realization("minor", v, t, rng=11)
    tau_r, tau_t = E_models._delays(p, v)
    W = np.stack([w, np.roll(w, round(tau_r / dt)), np.roll(w, round(tau_t / dt))], axis=1)
    G = E_models._truck(p, True)
    Wv = E_models._weights()[0]
    P = E_pulses._with_weights(G, ("acc_cabin",), Wv)
    res = E.simulate_sampled_data(P, K, W, substeps, delay_samples=1)
    start = int(20.0 / dt)
    for sig in ("acc_cabin_w", "defl_susp_rear"):
        y = res[sig][start:]
        means = np.array([np.mean(b**2) for b in np.array_split(y, 28)])
        mc, se = means.mean(), means.std(ddof=1) / math.sqrt(means.size)
        assert abs(exact[sig] ** 2 - mc) < 3.0 * se + 0.01 * mc, (sig, exact[sig] ** 2, mc, se)
        assert abs(fund[sig] ** 2 - mc) > 5.0 * se, (sig, fund[sig] ** 2, mc, se)
