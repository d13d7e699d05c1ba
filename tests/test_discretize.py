"""Tests of synth.lti.discretize: eq. 4, Tustin, ZOH, the one-sample delay check (docs/benchmark.md §5)."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.lti.discretize import (
    check_sample_time,
    delay_check,
    delay_model,
    delayed,
    from_tustin,
    noise_covariance,
    sample_time,
    sampling_check,
    tustin,
    zoh,
)
from synth.exceptions import ParameterError, RealizationError, SignalError


def _random_stable(rng: np.random.Generator, n: int, m: int, p: int) -> control.StateSpace:
    """Random stable system: eigenvalues with real parts in [-50, -0.01], random basis."""
    re = -np.exp(rng.uniform(np.log(0.01), np.log(50), n))
    A = np.diag(re)
    for i in range(0, n - 1, 2):  # make some complex pairs
        if rng.random() < 0.5:
            w = rng.uniform(0.1, 100)
            A[i, i + 1], A[i + 1, i] = w, -w
            A[i + 1, i + 1] = A[i, i]
    T = rng.normal(size=(n, n)) + 3 * np.eye(n)
    A = T @ A @ np.linalg.inv(T)
    return control.ss(A, rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m)))


# --- eq. 4 --------------------------------------------------------------------------------


@pytest.mark.parametrize("n_c", range(15))
def test_sample_time_eq4(n_c):
    # eq. 4, docs/benchmark.md §5: Ts = 0.002 + 0.00004 n_c², and Ts <= 0.01 s for n_c <= 14
    Ts = sample_time(n_c)
    assert Ts == pytest.approx(0.002 + 0.00004 * n_c**2, rel=1e-14)
    assert Ts <= 0.01
    assert check_sample_time(n_c, Ts) == Ts
    assert check_sample_time(n_c, 0.01) == 0.01
    with pytest.raises(RealizationError, match="faster than eq. 4"):
        check_sample_time(n_c, Ts * 0.99)


def test_sample_time_limits():
    assert sample_time(14) == pytest.approx(0.00984)
    with pytest.raises(RealizationError, match="n_c = 15"):
        sample_time(15)
    with pytest.raises(RealizationError):
        check_sample_time(15, 0.01)
    with pytest.raises(RealizationError, match="ceiling"):
        check_sample_time(2, 0.0101)
    with pytest.raises(ParameterError, match="n_c must be >= 0"):
        sample_time(-1)
    with pytest.raises(ParameterError, match="integer"):
        sample_time(2.0)


# --- Tustin -------------------------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 8), Ts=st.sampled_from([0.002, 0.005, 0.00984]))
def test_tustin_maps_stable_to_stable(seed, n, Ts):
    G = _random_stable(np.random.default_rng(seed), n, 2, 1)
    assert np.max(np.linalg.eigvals(G.A).real) < 0
    Gd = tustin(G, Ts)
    assert Gd.dt == Ts
    assert np.max(np.abs(np.linalg.eigvals(Gd.A))) < 1
    # and the inverse transform recovers the system
    Gc = from_tustin(Gd)
    w = np.array([0.3, 7.0, 80.0])
    np.testing.assert_allclose(Gc(1j * w), G(1j * w),
                               rtol=1e-7, atol=1e-9)


def test_tustin_names_and_dc_gain():
    K = control.ss([[-3.0]], [[2.0, 1.0]], [[1.0]], [[0.5, 0.0]],
                   inputs=["y_defl_rear", "y_acc_rear"], outputs=["u"], name="K")
    Kd = tustin(K, 0.004)
    assert Kd.input_labels == ["y_defl_rear", "y_acc_rear"]
    assert Kd.output_labels == ["u"]
    # Tustin maps s = 0 to z = 1: DC gains equal
    np.testing.assert_allclose(Kd.dcgain(), K.dcgain(), rtol=1e-12)


@pytest.mark.parametrize("w0", [10.0, 60.6, 250.0, 315.0])
def test_prewarped_gain_exact(w0):
    # lightly damped resonance at 60.6 rad/s (the rear-axle hop of docs/benchmark.md §7) and a lag
    G = control.ss(control.tf([1, 0, 60.6**2], [1, 2, 60.6**2]) * control.tf([200], [1, 200]))
    Ts = 0.00984
    Gd = tustin(G, Ts, prewarp=w0)
    gd = Gd(np.exp(1j * w0 * Ts))
    assert gd == pytest.approx(G(1j * w0), rel=1e-9)
    # without prewarping the gain at w0 differs (frequency warping)
    if w0 > 50:
        assert abs(tustin(G, Ts)(np.exp(1j * w0 * Ts)) - G(1j * w0)) > 1e-4 * abs(G(1j * w0))
    with pytest.raises(ParameterError, match="prewarp"):
        tustin(G, Ts, prewarp=np.pi / Ts)


# --- ZOH and noise ------------------------------------------------------------------------


def test_zoh_reproduces_step_response_at_samples():
    rng = np.random.default_rng(3)
    G = _random_stable(rng, 5, 1, 2)
    Ts = 0.005
    Gd = zoh(G, Ts)
    N = 400
    t = np.arange(N) * Ts
    yc = control.step_response(G, T=t).outputs[:, 0, :]
    yd = control.step_response(Gd, T=t).outputs[:, 0, :]
    # a step is piecewise constant: ZOH is exact at the samples (scipy expm vs scipy lsim)
    np.testing.assert_allclose(yd, yc, rtol=1e-6, atol=1e-8 * np.max(np.abs(yc)))


def test_noise_covariance_scalar_known_answer():
    # dx = -a x dt + dW:  Qd = (1 - exp(-2 a T)) / (2 a)
    a, T = 3.0, 0.01
    Ad, Qd = noise_covariance(np.array([[-a]]), np.array([[1.0]]), T)
    assert Ad[0, 0] == pytest.approx(np.exp(-a * T), rel=1e-14)
    assert Qd[0, 0] == pytest.approx((1 - np.exp(-2 * a * T)) / (2 * a), rel=1e-12)


# --- delay --------------------------------------------------------------------------------


def test_delayed_is_one_sample_shift():
    Kd = tustin(_random_stable(np.random.default_rng(5), 3, 2, 1), 0.004)
    Kdel = delayed(Kd)
    assert Kdel.nstates == Kd.nstates + 1
    assert np.all(Kdel.D == 0)
    u = np.random.default_rng(6).normal(size=(2, 60))
    t = np.arange(60) * 0.004
    y0 = control.forced_response(Kd, T=t, U=u).outputs.reshape(-1)
    y1 = control.forced_response(Kdel, T=t, U=u).outputs.reshape(-1)
    assert y0.shape == (60,) and np.max(np.abs(y0)) > 0.1
    np.testing.assert_allclose(y1[1:], y0[:-1], rtol=1e-12, atol=1e-14)
    assert y1[0] == 0.0


def _first_order_loop():
    # x' = -x + w + u,  z = y = x.  Inputs [w, u], outputs [z, y]
    return control.ss([[-1.0]], [[1.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [0.0, 0.0]],
                      inputs=["w", "u"], outputs=["z", "y"])


def _gain(k: float, dt=0):
    return control.ss([], [], [], [[-k]], dt, inputs=["y"], outputs=["u"])


def test_delay_destabilizes_fast_loop():
    # u = -k y on 1/(s+1): continuous pole -1-k, stable for every k > 0.
    # ZOH, Ts = 0.01, a = e^-Ts, b = 1 - a: no delay pole a - k b (stable for k < (1+a)/b ~ 200);
    # with delay z² - a z + k b = 0, stable iff k b < 1 (k < ~100.5).  k = 150 sits between.
    G, Ts, k = _first_order_loop(), 0.01, 150.0
    a = np.exp(-Ts)
    b = 1 - a
    res = delay_check(G, _gain(k, Ts), K=_gain(k))
    assert not res.stable
    assert res.spectral_radius == pytest.approx(np.sqrt(k * b), rel=1e-10)  # complex pair
    assert res.spectral_radius_no_delay == pytest.approx(abs(a - k * b), rel=1e-10)
    assert res.spectral_radius_no_delay < 1
    assert any("unstable" in m for m in res.messages)
    assert res.norms["h2"]["discrete"] == float("inf")
    assert res.norms["h2"]["continuous"] == pytest.approx(1 / np.sqrt(2 * (1 + k)))
    # the speed check sees it coming: |k/(jω+1)| = 1 at ω = sqrt(k² - 1)
    assert res.wb_Ts == pytest.approx(np.sqrt(k**2 - 1) * Ts, rel=1e-6)
    # same loop, lower gain: stable with the delay
    assert delay_check(G, _gain(50.0, Ts), K=_gain(50.0)).stable


def test_delay_check_norms_known_answers():
    G, Ts = _first_order_loop(), 0.002
    # open loop (K = 0): the sampled stationary process has the continuous variance exactly
    res0 = delay_check(G, _gain(0.0, Ts), K=_gain(0.0))
    assert res0.norms["h2"]["continuous"] == pytest.approx(1 / np.sqrt(2), rel=1e-12)
    assert res0.norms["h2"]["discrete"] == pytest.approx(1 / np.sqrt(2), rel=1e-10)
    assert res0.norms["hinf"]["continuous"] == pytest.approx(1.0, rel=1e-6)
    assert res0.norms["hinf"]["discrete"] == pytest.approx(1.0, rel=1e-6)
    # k = 4: continuous H2 = 1/sqrt(2(1+k)), H∞ = 1/(1+k); sampled with delay slightly worse
    k = 4.0
    res = delay_check(G, _gain(k, Ts), K=_gain(k))
    h2c, h2d = res.norms["h2"]["continuous"], res.norms["h2"]["discrete"]
    assert h2c == pytest.approx(1 / np.sqrt(2 * (1 + k)), rel=1e-12)
    assert h2c < h2d < 1.02 * h2c
    hc, hd = res.norms["hinf"]["continuous"], res.norms["hinf"]["discrete"]
    assert hc == pytest.approx(1 / (1 + k), rel=1e-6)
    assert hd == pytest.approx(hc, rel=0.02)
    assert res.stable and res.n_c == 0 and res.Ts_min == 0.002 and res.meets_eq4


def test_delay_check_feedthrough_noise_channel():
    # measurement noise v with direct feedthrough to y: y = x + v (intensity 1), u = -k y.
    # Discrete: v sampled behind an ideal anti-alias filter -> variance 1/Ts per sample.
    G = control.ss([[-1.0]], [[0.0, 1.0]], [[1.0], [1.0]], [[0.0, 0.0], [1.0, 0.0]],
                   inputs=["v", "u"], outputs=["z", "y"])
    Ts, k = 0.002, 0.5
    res = delay_check(G, _gain(k, Ts), K=_gain(k))
    a = np.exp(-Ts)
    b = 1 - a
    # u_k = -k y_{k-1}; state [x_k, y_{k-1}] with y_{k-1} = x_{k-1} + v_{k-1}:
    # x_{k+1} = a x_k - k b y_{k-1},  y_k = x_k + v_k
    Acl = np.array([[a, -k * b], [1.0, 0.0]])
    Bcl = np.array([[0.0], [1.0]])
    S = sla.solve_discrete_lyapunov(Acl, Bcl @ Bcl.T / Ts)
    assert res.norms["h2"]["discrete"] == pytest.approx(np.sqrt(S[0, 0]), rel=1e-9)
    # continuous: z = x, x' = -(1+k) x - k v: H2 = k / sqrt(2 (1 + k))
    assert res.norms["h2"]["continuous"] == pytest.approx(k / np.sqrt(2 * (1 + k)), rel=1e-10)


def test_delay_check_bad_signals():
    G = _first_order_loop()
    K = control.ss([], [], [], [[-1.0]], 0.002, inputs=["y_missing"], outputs=["u"])
    with pytest.raises(SignalError, match="y_missing"):
        delay_check(G, K)
    with pytest.raises(ParameterError, match="discrete-time"):
        delay_check(G, _gain(1.0))


@pytest.mark.parametrize("method", ["tustin", "pade"])
def test_delay_model_allpass_and_phase(method):
    Ts = 0.004
    D = delay_model(Ts, method=method, order=4)
    assert D.input_labels == ["u_cmd"] and D.output_labels == ["u"]
    w = np.array([1.0, 30.0, 100.0])
    h = D(1j * w)
    np.testing.assert_allclose(np.abs(h), 1.0, rtol=1e-12)
    if method == "tustin":
        # exact phase of (1 - sT/2)/(1 + sT/2): -2 atan(ωT/2)
        np.testing.assert_allclose(np.angle(h), -2 * np.arctan(w * Ts / 2), rtol=1e-12)
    else:
        # order-4 Padé tracks exp(-jωT) closely below 1/T
        np.testing.assert_allclose(h, np.exp(-1j * w * Ts), atol=1e-8)
    D3 = delay_model(Ts, n=3, samples=1.5)
    assert D3.ninputs == 3 and D3.nstates == 3
    with pytest.raises(ParameterError, match="method"):
        delay_model(Ts, method="exact")


def test_sampling_check_flags_fast_pole():
    K = control.ss(control.tf([1e4], [1, 1e3]))
    sc = sampling_check(K, 0.004)
    assert sc.max_pole_Ts == pytest.approx(4.0)
    assert not sc.ok and "too fast" in sc.messages[0]
    assert sampling_check(K, 0.0005).ok


# --- the truck ----------------------------------------------------------------------------

@pytest.mark.parametrize("n_c", [1, 14])
def test_truck_passive_emulation_sampled_with_delay(n_c):
    from synth.benchmark.params import TruckParameters
    from synth.benchmark.truck import truck_model

    p = TruckParameters.loaded()
    G = truck_model(p, active=True)
    b_sr = 50e3  # Table 9, the passive rear damper the actuator replaces
    wf = 250.0
    # u = -b_sr s/(1 + s/wf) y_defl_rear: a filtered derivative emulating the damper
    Kc = control.ss(control.tf([-b_sr, 0.0], [1 / wf, 1.0]))
    Kc = control.StateSpace(Kc.A, Kc.B, Kc.C, Kc.D, inputs=["y_defl_rear"], outputs=["u"])
    Ts = sample_time(n_c)
    res = delay_check(G, tustin(Kc, Ts), K=Kc, w=["w_front", "w_rear", "w_trailer"],
                      z=["acc_cabin", "defl_susp_rear"])
    assert res.stable, res.messages
    assert res.spectral_radius < 1
    assert res.max_pole_Ts == pytest.approx(wf * Ts)  # the filter pole -wf
    h2c, h2d = res.norms["h2"]["continuous"], res.norms["h2"]["discrete"]
    if n_c == 1:  # Ts = 2.04 ms: sampling and delay cost little
        assert abs(h2d / h2c - 1) < 0.02
        assert res.meets_eq4
    else:  # Ts = 9.84 ms: the filter pole and the loop are too fast, and it shows
        assert not sampling_check(Kc, Ts).ok
        assert res.wb_Ts > 0.2
        assert h2d > 1.2 * h2c
