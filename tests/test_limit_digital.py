"""Tests of the digital (sampled-data) limit of performance: the discrete basis (synth.youla.basis) and its use in synth.benchmark.limit.

Small bases, coarse grids and two pulses keep the default tests fast; every check is against an
independent code path: the evaluation's sampled-data simulator (synth.benchmark.evaluate.simulate_sampled_data),
the exact discrete Lyapunov Gramian, or the invariants of the convex problem.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.linalg

from synth.benchmark.spec import sample_time
from synth.lti.discretize import tustin
from synth.benchmark.evaluate import MEASUREMENTS, simulate_sampled_data
from synth.lti.response import frequency_response
from synth.exceptions import ParameterError
from synth.benchmark.limit import (
    PEAK_SIGNALS,
    LimitProblem,
    input_sensitivity_peak,
    nominal_controller,
    prepare,
    pulse_peak_ratios,
    solve_limit,
    takenaka_malmquist,
    youla_controller,
)
from synth.lti.discretize import hold_response, sampled_plant
from synth.youla.basis import DiscreteBasis, discrete_basis
from synth.benchmark.params import TruckParameters
from synth.benchmark.road import PULSES, axle_delays, rounded_pulse
from synth.benchmark.truck import truck_model

TS = sample_time(14)  # 9.84 ms: the slowest sampling eq. 4 allows, any n_c <= 14 runs at it
COARSE = dict(points_per_decade=50, points_per_period=6, dt_max=1e-3)


@pytest.fixture(scope="module")
def truck():
    return truck_model(TruckParameters.at_load(1.0), active=True)


@pytest.fixture(scope="module")
def digital():
    """A small digital limit (6 poles per channel, small and medium pulses), solved once.

    (4 poles are too few: no Q of that basis holds the pulses at this Ts.)"""
    problem = LimitProblem(load=1.0, pulses=("small", "medium")).digital(TS)
    data = prepare(problem, takenaka_malmquist(6))  # default grids: the σ bounds need the resonances resolved
    return data, solve_limit(data, verify=True)


# ------------------------------------------------------------------------------ basis
@pytest.mark.parametrize("poles", [(0.3, 3.0, 30.0, 300.0), (5.0, 5.0, 80.0), (1000.0,)])
def test_discrete_basis_orthonormal_and_realized(poles):
    b = DiscreteBasis(poles, TS)
    A, B, C = b.state_space()
    # discrete H2 orthonormality: C P C^T = I with P the discrete controllability Gramian
    P = scipy.linalg.solve_discrete_lyapunov(A, B @ B.T)
    assert np.allclose(C @ P @ C.T, np.eye(b.size), atol=1e-10)
    # the chain realizes the product formula
    z = np.exp(1j * np.array([0.1, 5.0, 60.0, 300.0]) * TS)
    resp = frequency_response(control.ss(A, B, C, 0, TS), z)[:, :, 0]
    assert np.allclose(resp, b.response(z), rtol=1e-10, atol=1e-12)


def test_discrete_basis_bad_input():
    with pytest.raises(ParameterError, match="poles"):
        DiscreteBasis((1.0, -2.0), TS)
    with pytest.raises(ParameterError, match="Ts"):
        DiscreteBasis((1.0,), 0.0)
    with pytest.raises(ParameterError, match="Ts"):
        discrete_basis(DiscreteBasis((1.0,), 0.005), TS)


# ------------------------------------------------------------------------------ sampled plant
@pytest.mark.parametrize("delay", [0, 1, 2])
def test_sampled_plant_matches_the_zoh_recurrence(truck, delay):
    """Gd driven by a command sequence reproduces the hold-and-delay recurrence of the evaluation
    (measurement before the switch sees the previous force; command c_k applied on [t_{k+d}, t_{k+d+1}))."""
    Gd = sampled_plant(truck, TS, delay)
    assert Gd.isdtime(strict=True) and list(Gd.output_labels) == list(truck.output_labels)
    names = list(truck.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    n_s = 120
    c = np.random.default_rng(1).normal(size=n_s) * 1e4
    A, B, C, D = (np.asarray(m) for m in (Gd.A, Gd.B, Gd.C, Gd.D))
    assert np.all(D[:, 3] == 0)  # strictly proper from the command
    x = np.zeros(A.shape[0])
    y_d = np.empty((n_s, 4))
    for k in range(n_s):
        y_d[k] = C[iy] @ x
        x = A @ x + B[:, 3] * c[k]
    # independent recurrence: exact ZOH of the continuous truck, a buffer of past commands
    n = truck.nstates
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = np.asarray(truck.A) * TS, np.asarray(truck.B)[:, 3] * TS
    E = scipy.linalg.expm(M)
    Phi, Gam = E[:n, :n], E[:n, n]
    Cy, dyu = np.asarray(truck.C)[iy], np.asarray(truck.D)[iy, 3]
    xs, applied_prev = np.zeros(n), 0.0
    y_ref = np.empty((n_s, 4))
    for k in range(n_s):
        y_ref[k] = Cy @ xs + dyu * applied_prev
        applied = c[k - delay] if k >= delay else 0.0
        xs = Phi @ xs + Gam * applied
        applied_prev = applied
    assert np.allclose(y_d, y_ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(y_ref)))


def test_hold_response_limits():
    w = np.array([0.0, 1e-9, math.pi / TS])
    h = hold_response(w, TS, 1)
    assert h[0] == pytest.approx(1.0)
    assert abs(h[2]) == pytest.approx(2 / math.pi, rel=1e-12)  # |sinc| at Nyquist
    assert np.angle(hold_response(np.array([10.0]), TS, 1))[0] == pytest.approx(-1.5 * 10.0 * TS, rel=1e-9)


# ------------------------------------------------------------------------------ affine = realized
def test_digital_youla_affine_pulse_response_equals_sampled_data_loop(truck):
    """For random θ the stored affine pulse responses equal the simulated loop with K(Q) (exact)."""
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS)
    data = prepare(problem, takenaka_malmquist(5), **COARSE)
    assert data.Gd is not None and data.K0.isdtime(strict=True)
    rng = np.random.default_rng(7)
    x = rng.normal(size=4 * 5) * 50.0
    K = youla_controller(data.Gd, data.K0, data.basis, x.reshape(4, 5) * data.scale[:, None])
    assert K.isdtime(strict=True) and float(K.dt) == pytest.approx(TS)
    pd = data.pulses[0]
    z_aff = pd.z0 + pd.Z @ x
    names = list(truck.output_labels)
    iz = [names.index(s) for s in PEAK_SIGNALS]
    tau_r, tau_t = axle_delays(problem.params(), problem.v)
    q = PULSES["small"]
    t = np.arange(pd.n_fine) * pd.dt
    w = np.stack([rounded_pulse(t - tau, q.q_max, q.ld_over_v) for tau in (0.0, tau_r, tau_t)], axis=1)
    z_sim = simulate_sampled_data(truck, K, w, pd.substeps, delay_samples=1).y[:, iz]
    idx = np.searchsorted(t, pd.t)
    for j in range(len(iz)):
        assert np.max(np.abs(z_sim[idx, j] - z_aff[j])) <= 1e-8 * np.max(np.abs(z_aff[j]))


def test_digital_nominal_loop_needs_reduced_damping():
    """The full emulated damper with hold and delay destabilizes the sampled loop; prepare finds a
    gain that does not (the scan is part of the design, not a silent fallback)."""
    from synth.benchmark.limit.youla import _nominal_loop

    p = TruckParameters.at_load(1.0)
    Gd = sampled_plant(truck_model(p, active=True), TS, 1)
    rho = lambda g: np.max(np.abs(np.linalg.eigvals(  # noqa: E731
        _nominal_loop(Gd, tustin(nominal_controller(p, omega_f=100.0, gain=g), TS))["A"])))
    assert rho(1.0) > 1.0
    assert min(rho(g) for g in np.geomspace(0.02, 1.0, 15)) < 1.0
    with pytest.raises(ParameterError, match="gain"):
        nominal_controller(p, gain=0.0)


# ------------------------------------------------------------------------------ the digital limit
def test_digital_limit_verifies_in_the_sampled_data_evaluation(digital):
    data, res = digital
    v = res.verification
    assert res.controller.isdtime(strict=True)
    # the realized loop (hold, one-sample delay, exact discrete stability test) is stable for any
    # stable Q, and the pulse peaks are exact up to the grid
    assert v.stable and v.max_pole_real < 0
    assert v.worst_peak_ratio <= 1.01
    assert v.worst_sigma_ratio <= 1.01
    # comfort: the design uses the evaluation's exact sampled-data model of the digital loop (exact
    # sampled loop, hold and all its harmonics, the road above the grid), in which the maps are exactly
    # affine: agreement to the grid (tests/test_aliasing.py: fails on the fundamental-only model)
    assert v.comfort_mismatch < 0.01
    assert v.passed
    # no worse than the passive truck (the emulated damper is feasible... at the gain that is stable)
    assert res.value < res.passive
    assert v.comfort_rms < res.passive


def test_digital_limit_sensitivity_bound_holds_and_binds(digital):
    data, res = digital
    M = data.problem.max_sensitivity
    peak = input_sensitivity_peak(data, res.controller)
    assert peak <= M * (1 + 1e-6)
    # the exact figure (certified H∞ norm of the sampled loop) is never below the grid's
    from synth.benchmark.limit import input_sensitivity_norm

    exact = input_sensitivity_peak(data, res.controller, exact=True)
    assert exact == max(peak, input_sensitivity_norm(res.controller, data.Gd)) and exact >= peak
    # tightening the bound can only cost comfort (same basis, same grids)
    tight = LimitProblem(load=1.0, pulses=("small", "medium")).digital(TS, max_sensitivity=1.7)
    data_t = prepare(tight, takenaka_malmquist(6))
    res_t = solve_limit(data_t, verify=False)
    assert res_t.value > res.value * (1 + 1e-4)  # the bound of 2 binds: 1.7 costs comfort
    assert input_sensitivity_peak(data_t, res_t.controller) <= 1.7 * (1 + 1e-6)


def test_pulse_peak_ratios_agree_with_the_affine_design(digital):
    data, res = digital
    ratios = pulse_peak_ratios(data, res.controller)
    assert set(ratios) == {"small", "medium"}
    x = (res.coefficients / data.scale[:, None]).ravel()
    for pd in data.pulses:
        z = pd.z0 + pd.Z @ x
        affine = float(np.max(np.maximum(z / pd.upper[:, None], z / pd.lower[:, None])))
        assert ratios[pd.pulse] == pytest.approx(affine, rel=2e-3)  # fine grid vs stored grid


def test_digital_problem_bad_input():
    with pytest.raises(ParameterError, match="sample_time"):
        LimitProblem(sample_time=0.02)
    with pytest.raises(ParameterError, match="sample_time"):
        LimitProblem(sample_time=0.001)
    with pytest.raises(ParameterError, match="delay_samples"):
        LimitProblem(sample_time=TS, delay_samples=-1)
    with pytest.raises(ParameterError, match="max_sensitivity"):
        LimitProblem(max_sensitivity=0.5)
    # digital(): same noise variance per sample, moved to the Nyquist band
    p = LimitProblem()
    d = p.digital(TS)
    assert d.noise_band == pytest.approx(math.pi / TS)
    for a, b in zip(p.noise, d.noise):
        assert b * d.noise_band == pytest.approx(a * p.noise_band, rel=1e-12)


@pytest.mark.slow
def test_full_size_digital_limit_loaded():
    """16 poles per channel, every pulse, loaded: the digital limit at Ts(14) verifies to the grid
    and lies between the passive truck and the continuous limit's neighbourhood (docs/benchmark.md §7: ≈ 24 %)."""
    from synth.benchmark.limit import limit

    r = limit(LimitProblem(load=1.0).digital(TS), basis=(10, 16), verify=True)
    v = r.verification
    assert v.passed and v.comfort_mismatch < 0.01 and v.worst_peak_ratio <= 1.01
    assert 0.15 < r.improvement < 0.26
    assert all(h.value < r.passive for h in r.history)


def test_nominal_controller_option_is_q_zero():
    """prepare(nominal=K): Q = 0 is K itself, so the nominal comfort is K's evaluated comfort."""
    from synth.benchmark.evaluate import evaluate

    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS)
    K = tustin(nominal_controller(problem.params(), omega_f=100.0, gain=0.2), TS)
    data = prepare(problem, takenaka_malmquist(3), nominal=K)
    ev = evaluate(K, loads=(1.0,), roads=("minor",), pulses=(), delay_samples=1,
                  noise=dict(zip(MEASUREMENTS, problem.noise)), noise_band=problem.noise_band)
    assert data.nominal_rms == pytest.approx(ev.figure("rms_acc_cabin_w", load=1.0, road="minor").value, rel=3e-3)
    with pytest.raises(ParameterError, match="nominal"):
        prepare(problem, takenaka_malmquist(3), nominal=tustin(nominal_controller(problem.params(), gain=0.2), 0.005))
