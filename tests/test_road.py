"""Tests of synth.benchmark.road: Table 1 PSDs, shaping filters, pulses (Table 2), delays, spectral RMS."""

from __future__ import annotations

import control
import numpy as np
import pytest

from synth.exceptions import DimensionError, ParameterError, SignalError
from synth.benchmark.params import TruckParameters
from synth.benchmark.road import (
    PULSES,
    ROAD_CLASSES,
    axle_delays,
    delayed_road,
    pade_delay,
    pade_error,
    road_realization,
    road_variance,
    rounded_pulse,
    shaping_filter,
    simulate_pulse,
    spectral_rms,
    temporal_psd,
)
from synth.benchmark.truck import truck_model

P = TruckParameters.loaded()
V = 25.0

# Tables 5 and 6 as printed (docs/benchmark.md §4 and §5): (lower, upper), m
PRINTED_LIMITS = {
    "defl_susp_front": (-0.09, 0.14), "defl_susp_rear": (-0.09, 0.14),
    "defl_susp_trailer": (-0.09, 0.14),
    "defl_tire_front": (-0.069, 0.034), "defl_tire_rear": (-0.079, 0.024),
    "defl_tire_trailer": (-0.083, 0.020),
}


@pytest.fixture(scope="module")
def passive():
    return truck_model(P, active=False)


# ----------------------------------------------------------------------------- PSD
def test_table1_roads():
    # Table 1 / docs/benchmark.md §4
    assert ROAD_CLASSES["minor"].phi0 == 18.8e-6 and ROAD_CLASSES["minor"].k == 2.5
    assert ROAD_CLASSES["motorway"].phi0 == 4.6e-7 and ROAD_CLASSES["motorway"].k == 2.5
    assert all(r.omega_spatial_min == 0.1 and r.provenance for r in ROAD_CLASSES.values())


def test_temporal_psd_formula_and_cutoff():
    w = np.array([1.0, 2.49, 2.5, 10.0])
    S = temporal_psd(w, "minor", V)
    # eq. 2, docs/benchmark.md §4: Phi0 v^(k-1) w^-k, zero below v*0.1 = 2.5 rad/s
    assert S[:2] == pytest.approx([0, 0])
    assert S[2] == pytest.approx(18.8e-6 * 25**1.5 * 2.5**-2.5)
    assert S[3] == pytest.approx(18.8e-6 * 25**1.5 * 10**-2.5)
    # the spatial -> temporal change of variables keeps the variance: independent of how it is
    # integrated, ∫ Phi(w) dw = ∫ Phi(Omega) dOmega
    w = np.geomspace(2.5, 1e6, 200001)
    assert np.trapezoid(temporal_psd(w, "minor", V), w) == pytest.approx(road_variance("minor", V), rel=1e-3)
    assert road_variance("minor", V) == pytest.approx(18.8e-6 * 0.1**-1.5 / 1.5)


def test_bad_road_and_speed():
    with pytest.raises(ParameterError, match="road must be"):
        temporal_psd(1.0, "gravel", V)
    with pytest.raises(ParameterError, match="speed v must be finite and > 0"):
        temporal_psd(1.0, "minor", -3.0)


# ----------------------------------------------------------------------------- shaping filter
@pytest.mark.parametrize("road", ["minor", "motorway"])
@pytest.mark.parametrize("v", [15.0, 25.0])
def test_shaping_filter_within_its_reported_error(road, v):
    sf = shaping_filter(road, v)
    w = np.geomspace(*sf.band, 777)  # a grid other than the fit's
    ratio = sf.psd(w) / temporal_psd(w, road, v)
    assert np.max(np.abs(ratio - 1)) <= sf.fit_error * 1.05 + 1e-6
    assert sf.fit_error < 0.03  # default order 5
    assert sf.variance_ratio == pytest.approx(1.0, abs=0.01)
    assert sf.total_variance_ratio > 1
    assert list(sf.sys.input_labels) == ["n_road"] and list(sf.sys.output_labels) == ["w_front"]
    assert np.all(sf.sys.poles().real < 0)


def test_shaping_filter_error_decreases_with_order():
    errs = [shaping_filter("minor", V, order=n).fit_error for n in (3, 4, 5)]
    assert errs[0] > errs[1] > errs[2]
    # a narrower band away from the cut-off is fitted much better
    assert shaping_filter("minor", V, band=(10.0, 100.0)).fit_error < errs[2] / 2


def test_shaping_filter_convention_variance():
    # H2 norm^2 of the filter = (1/pi) ∫_0^inf |G|^2 dw (unit two-sided white noise, architecture)
    sf = shaping_filter("minor", V)
    w = np.geomspace(1e-4, 1e5, 40001)
    assert control.norm(sf.sys, p=2) ** 2 == pytest.approx(np.trapezoid(sf.psd(w), w), rel=1e-3)


def test_shaping_filter_bad_args():
    with pytest.raises(ParameterError, match="order must be an integer >= 3"):
        shaping_filter("minor", V, order=2)
    with pytest.raises(ParameterError, match="band must satisfy"):
        shaping_filter("minor", V, band=(1.0, 100.0))


@pytest.mark.slow
def test_filtered_road_rms_with_pade_delays_close_to_exact(passive):
    """Rational road filter + Padé delays vs exact delays and exact PSD (docs/benchmark.md §7: 'a few percent')."""
    outs = ["acc_cabin", "defl_susp_rear", "defl_tire_rear", "defl_tire_front", "defl_cabin_front",
            "rate_susp_rear"]
    exact = spectral_rms(passive, "minor", V, P, outs)
    road = delayed_road(shaping_filter("minor", V), P, pade_order=6)
    chain = control.series(road, passive[:, :3])
    labels = list(passive.output_labels)
    for o in outs:
        i = labels.index(o)
        h2 = control.norm(control.ss(chain.A, chain.B, chain.C[[i]], chain.D[[i]]), p=2)
        assert h2 == pytest.approx(exact[o], rel=0.02), o


# ----------------------------------------------------------------------------- realization
def test_road_realization_is_seeded_and_has_the_right_variance():
    t = np.arange(2**16) * 0.005
    a = road_realization("minor", V, t, rng=1)
    b = road_realization("minor", V, t, rng=np.random.default_rng(1))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, road_realization("minor", V, t, rng=2))
    # variance over the FFT grid (>= 2.5 rad/s, below Nyquist) within sampling error of the exact one
    target = road_variance("minor", V) - road_variance("minor", V, omega_min=np.pi / 0.005)
    vars_ = [np.var(road_realization("minor", V, t, rng=s)) for s in range(8)]
    assert np.mean(vars_) == pytest.approx(target, rel=0.15)
    # spectrum: Welch PSD at 10 rad/s vs eq. 2 (one-sided, per rad/s)
    from scipy.signal import welch
    f, Pxx = welch(a, fs=200.0, nperseg=4096)
    w = 2 * np.pi * f
    sel = (w > 8) & (w < 40)
    ratio = (Pxx[sel] / (2 * np.pi)) / temporal_psd(w[sel], "minor", V)
    assert np.median(ratio) == pytest.approx(1.0, rel=0.25)


def test_road_realization_bad_time():
    with pytest.raises(ParameterError, match="uniformly spaced"):
        road_realization("minor", V, np.array([0.0, 0.1, 0.3]), rng=0)
    with pytest.raises(DimensionError):
        road_realization("minor", V, np.array([0.0]), rng=0)


# ----------------------------------------------------------------------------- pulses, delays
def test_rounded_pulse_shape():
    T = 0.237
    t = np.array([-0.1, 0.0, T / np.pi, 2 * T])
    q = rounded_pulse(t, 0.0909, T)
    assert q[0] == 0 and q[1] == 0
    assert q[2] == pytest.approx(0.0909)  # peak q_max at r = l_d / pi (eq. 3, docs/benchmark.md §4)
    tt = np.linspace(0, 5 * T, 100001)
    assert tt[np.argmax(rounded_pulse(tt, 1.0, T))] == pytest.approx(T / np.pi, abs=1e-4)
    assert np.all(rounded_pulse(tt, 1.0, T) <= 1.0 + 1e-12)
    assert rounded_pulse(PULSES["tiny"].duration, 1.0, PULSES["tiny"].ld_over_v) < 1e-5


def test_table2_pulses():
    # Table 2 (docs/benchmark.md §4)
    assert {k: (p.q_max, p.ld_over_v) for k, p in PULSES.items()} == {
        "tiny": (0.0695, 0.0116), "small": (0.0315, 0.049), "medium": (0.0909, 0.237),
        "large": (0.1216, 0.500), "huge": (0.1886, 1.000)}


def test_axle_delays():
    # docs/benchmark.md §3: 3.5 m and 10.4 m behind the front axle
    assert axle_delays(P, 25.0) == pytest.approx((3.5 / 25, 10.4 / 25))


@pytest.fixture(scope="module")
def unit_responses(passive):
    return {name: simulate_pulse(passive, name, V, P, q_max=1.0) for name in PULSES}


@pytest.mark.parametrize("name", list(PULSES))
def test_table2_reproduced(unit_responses, name):
    """Critical amplitude = min over deflections and sign of limit / peak per unit amplitude.

    docs/benchmark.md §4: passive loaded truck, 25 m/s, exact delays, Tables 5/6 as printed; the binding
    variable is the one docs/benchmark.md §4 names (tiny: front tire compression, small: trailer tire lift-off,
    medium/large/huge: rear suspension compression).
    """
    resp = unit_responses[name]
    best = (np.inf, "", "")
    for var, (lo, hi) in PRINTED_LIMITS.items():
        mn, mx = resp.peak(var)
        for q, side in ((lo / mn if mn < 0 else np.inf, "lower"), (hi / mx if mx > 0 else np.inf, "upper")):
            if q < best[0]:
                best = (q, var, side)
    pulse = PULSES[name]
    # this simulator (python-control, its own grid) lands within 0.11 % of the printed amplitudes
    # (measured: tiny -0.073 %, small +0.106 %, medium/large/huge <= 0.01 %); the match to all printed
    # digits is asserted on the evaluation's simulator in tests/test_evaluate.py
    assert best[0] == pytest.approx(pulse.q_max, rel=1.1e-3)
    assert (best[1], best[2]) == (pulse.binding, pulse.side)
    assert pulse.binding == {"tiny": "defl_tire_front", "small": "defl_tire_trailer"}.get(name, "defl_susp_rear")


def test_table2_tiny_pulse_hair_over(passive):
    # docs/benchmark.md §4: at the rounded amplitude the front tire reaches -0.06907 m vs the -0.069 limit
    resp = simulate_pulse(passive, "tiny", V, P)
    assert resp.peak("defl_tire_front")[0] == pytest.approx(-0.06907, abs=2e-5)


def test_passive_cabin_mount_and_damper_force_peaks(passive):
    # docs/benchmark.md §4: front cabin mount 0.056 / 0.070 / 0.065 m on medium / large / huge;
    # docs/benchmark.md §5: rear damper force peak 95.9 kN on medium (its largest of the five)
    peaks = {}
    for name, ref in (("medium", 0.056), ("large", 0.070), ("huge", 0.065)):
        r = simulate_pulse(passive, name, V, P)
        assert max(np.abs(r.peak("defl_cabin_front"))) == pytest.approx(ref, abs=0.0006), name
    for name in PULSES:
        r = simulate_pulse(passive, name, V, P)
        peaks[name] = P.b_sr * max(np.abs(r.peak("rate_susp_rear")))
    assert peaks["medium"] == pytest.approx(95.9e3, rel=0.002)
    assert max(peaks, key=peaks.get) == "medium"


def test_simulate_pulse_delays_and_linearity(passive):
    r1 = simulate_pulse(passive, "small", V, P, q_max=1.0)
    r2 = simulate_pulse(passive, "small", V, P, q_max=0.5)
    assert r2.outputs["defl_susp_rear"] == pytest.approx(0.5 * r1.outputs["defl_susp_rear"])
    # rear input is the front input shifted by (a+b)/v
    t, wf, wr = r1.t, r1.inputs["w_front"], r1.inputs["w_rear"]
    peak_shift = t[np.argmax(wr)] - t[np.argmax(wf)]
    assert peak_shift == pytest.approx(3.5 / V, abs=2 * (t[1] - t[0]))
    # a system with only w_front works (e.g. a reduced or custom model)
    one = control.ss(-1.0, 1.0, 1.0, 0.0, inputs=["w_front"], outputs=["y"])
    assert simulate_pulse(one, "medium", V, P).peak("y")[1] > 0


def test_simulate_pulse_bad_args(passive):
    with pytest.raises(SignalError, match="w_front"):
        simulate_pulse(control.ss(-1.0, 1.0, 1.0, 0.0), "tiny", V, P)
    with pytest.raises(ParameterError, match="pulse must be"):
        simulate_pulse(passive, "enormous", V, P)


def test_pade_delay_and_error():
    tau = 0.14
    P6 = pade_delay(tau, 6)
    w = np.geomspace(0.1, 1e3, 400)
    mag = np.abs(np.asarray(P6(1j * w)).reshape(-1))
    assert mag == pytest.approx(np.ones_like(w), rel=1e-8)  # all-pass
    err = pade_error(tau, 6, w)
    assert np.all(err[w * tau < 4] < 1e-3)  # small at low frequency
    assert np.max(err[w * tau > 20]) > 1.0  # large far beyond the order
    # error decreases with order at a fixed frequency inside the band
    e = [pade_error(tau, n, np.array([30.0]))[0] for n in (2, 4, 6, 8)]
    assert e == sorted(e, reverse=True)
    assert pade_delay(0.0, 3).dcgain() == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="Pade order"):
        pade_delay(tau, 0)
    with pytest.raises(ParameterError, match="tau must be"):
        pade_delay(-1.0, 3)


# ----------------------------------------------------------------------------- spectral RMS
def test_spectral_rms_reference_figures(passive):
    """docs/benchmark.md §7 reference RMS values (passive loaded, minor road, 25 m/s, exact delays)."""
    from synth.benchmark.comfort import vertical_weight

    r = spectral_rms(passive, "minor", V, P)
    ref = {"acc_cabin": 1.757, "defl_susp_front": 12.07e-3, "defl_susp_rear": 19.35e-3,
           "defl_susp_trailer": 15.49e-3, "defl_tire_front": 5.25e-3, "defl_tire_rear": 4.73e-3,
           "defl_tire_trailer": 4.16e-3, "defl_cabin_front": 10.77e-3, "defl_cabin_rear": 5.76e-3,
           "rate_susp_rear": 0.263}
    for name, value in ref.items():  # measured: all within 0.07 % (to the printed digits)
        assert r[name] == pytest.approx(value, rel=1e-3), name
    assert P.b_sr * r["rate_susp_rear"] ** 2 == pytest.approx(3.46e3, abs=5.0)  # 3456.1 W, printed 3.46 kW
    weighted = control.series(passive[list(passive.output_labels).index("acc_cabin"), :], vertical_weight())
    weighted = control.ss(weighted.A, weighted.B, weighted.C, weighted.D,
                          inputs=list(passive.input_labels), outputs=["acc_cabin_w"])
    assert spectral_rms(weighted, "minor", V, P)["acc_cabin_w"] == pytest.approx(1.012, abs=5e-4)  # 1.01172


def test_spectral_rms_against_brute_force_grid(passive):
    # a very fine uniform grid (no refinement, no tail) agrees with the default adaptive one
    outs = ["defl_susp_rear", "acc_cabin"]
    w = np.linspace(2.5, 2 * np.pi * 300, 150001)
    fine = spectral_rms(passive, "minor", V, P, outs, omega=w)
    default = spectral_rms(passive, "minor", V, P, outs)
    for o in outs:
        assert default[o] == pytest.approx(fine[o], rel=2e-3)


def test_spectral_rms_bad_args(passive):
    with pytest.raises(SignalError, match="not outputs"):
        spectral_rms(passive, "minor", V, P, ["nope"])
    with pytest.raises(ParameterError, match="stable"):
        spectral_rms(control.ss(1.0, 1.0, 1.0, 0.0, inputs=["w_front"]), "minor", V, P)
