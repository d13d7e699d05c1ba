"""Tests of synth.lti.analysis: known closed-form answers and cross-checks with other code paths."""

from __future__ import annotations

import math

import control
import cvxpy as cp
import numpy as np
import pytest
import scipy.linalg as sla
from scipy.integrate import quad

import synth
from synth.exceptions import DimensionError, ParameterError
from synth.lti.analysis import l1norm, spectral_abscissa, starnorm_fixed_lam


def second_order(zeta: float, wn: float = 1.0) -> control.StateSpace:
    return control.ss(control.tf([wn**2], [1, 2 * zeta * wn, wn**2]))


def test_first_order_known_answers():
    # G = 1/(s + a): H2 = 1/sqrt(2a), H∞ = 1/a, generalized H2 = H2 (SISO), L1 = *-norm = 1/a
    a = 2.0
    G = control.ss([[-a]], [[1.0]], [[1.0]], [[0.0]])
    assert synth.h2norm(G) == pytest.approx(1 / math.sqrt(2 * a), rel=1e-12)
    assert synth.hinfnorm(G) == pytest.approx(1 / a, rel=1e-7)
    assert synth.genh2norm(G) == pytest.approx(1 / math.sqrt(2 * a), rel=1e-12)
    assert l1norm(G) == pytest.approx(1 / a, rel=2e-4)
    val, lam = synth.starnorm(G)
    assert val == pytest.approx(1 / a, rel=1e-5)  # first-order systems: *-norm is exact (ANP 1996)
    assert 0 < lam < 2 * a


def test_second_order_hinf_and_h2_closed_forms():
    # |G|peak = 1/(2ζ sqrt(1-ζ²)) for ζ < 1/√2; H2² = wn/(4ζ) for wn²/(s²+2ζwn s+wn²)
    zeta, wn = 0.1, 3.0
    G = second_order(zeta, wn)
    assert synth.hinfnorm(G) == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=1e-6)
    assert synth.h2norm(G) == pytest.approx(math.sqrt(wn / (4 * zeta)), rel=1e-10)
    assert synth.h2norm(G) == pytest.approx(control.norm(G, 2), rel=1e-8)  # python-control's path


def test_l1norm_against_adaptive_quadrature_and_feedthrough():
    G = second_order(0.2, 1.0)
    A, B, C = (np.asarray(M) for M in (G.A, G.B, G.C))
    w, V = np.linalg.eig(A)
    Vi = np.linalg.inv(V)
    h = lambda t: float(np.real(C @ V @ np.diag(np.exp(w * t)) @ Vi @ B)[0, 0])  # noqa: E731
    ref = sum(quad(lambda t: abs(h(t)), k * 2.0, (k + 1) * 2.0, limit=200)[0] for k in range(60))
    assert l1norm(G, rtol=1e-5) == pytest.approx(ref, rel=1e-3)
    H = control.ss(G.A, G.B, G.C, [[1.5]])
    assert l1norm(H, rtol=1e-5) == pytest.approx(ref + 1.5, rel=1e-3)
    # invariants: ‖G‖∞ ≤ ‖g‖₁ ≤ *-norm
    assert synth.hinfnorm(G) <= l1norm(G) <= synth.starnorm(G)[0] * (1 + 1e-6)


def test_l1_max_row_sum_for_mimo():
    # diagonal system: rows 1/(s+1) and 2/(s+1) + 3/(s+2) -> L1 = max(1, 2 + 1.5)
    A = np.diag([-1.0, -1.0, -2.0])
    B = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
    C = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 3.0]])
    G = control.ss(A, B, C, np.zeros((2, 2)))
    assert l1norm(G, rtol=1e-5) == pytest.approx(3.5, rel=1e-3)


def test_genh2_per_output_below_full():
    rng = np.random.default_rng(3)
    A = rng.standard_normal((4, 4)) - 4 * np.eye(4)
    G = control.ss(A, rng.standard_normal((4, 2)), rng.standard_normal((3, 4)), np.zeros((3, 2)))
    full, per = synth.genh2norm(G), synth.genh2norm(G, per_output=True)
    assert per <= full * (1 + 1e-12)
    assert per >= full / math.sqrt(3)  # trace bound: λmax ≤ 3 max diag
    assert full <= synth.h2norm(G) * (1 + 1e-12)  # λmax(CWcCᵀ) ≤ trace


def test_unstable_or_feedthrough_gives_inf():
    U = control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]])
    assert synth.h2norm(U) == math.inf and synth.hinfnorm(U) == math.inf
    assert synth.l1norm(U) == math.inf and synth.starnorm(U)[0] == math.inf
    F = control.ss([[-1.0]], [[1.0]], [[1.0]], [[1.0]])
    assert synth.h2norm(F) == math.inf and synth.genh2norm(F) == math.inf
    assert spectral_abscissa(F) == pytest.approx(-1.0)


@pytest.mark.parametrize("with_d", [False, True])
def test_starnorm_fixed_lam_equals_the_analysis_lmi(with_d):
    # the closed form (Lyapunov + scalar search) against the ANP analysis LMI solved by cvxpy
    rng = np.random.default_rng(7)
    n, m, p = 4, 2, 2
    A = rng.standard_normal((n, n)) - 3 * np.eye(n)
    B, C = rng.standard_normal((n, m)), rng.standard_normal((p, n))
    D = 0.3 * rng.standard_normal((p, m)) if with_d else np.zeros((p, m))
    G = control.ss(A, B, C, D)
    lam = 0.8 * (-spectral_abscissa(A))
    P = cp.Variable((n, n), symmetric=True)
    mu, g = cp.Variable(nonneg=True), cp.Variable()
    cons = [
        cp.bmat([[A.T @ P + P @ A + lam * P, P @ B], [B.T @ P, -mu * np.eye(m)]]) << 0,
        cp.bmat([[lam * P, np.zeros((n, m)), C.T], [np.zeros((m, n)), (g - mu) * np.eye(m), D.T],
                 [C, D, g * np.eye(p)]]) >> 0,
        P >> 1e-9 * np.eye(n),
    ]
    cp.Problem(cp.Minimize(g), cons).solve(solver="CLARABEL")
    assert starnorm_fixed_lam(G, lam) == pytest.approx(g.value, rel=2e-4)


def _grid_peak(G, n=40000):
    """Dense-grid peak of a SISO discrete system on the unit circle (an independent lower bound)."""
    w = np.linspace(0.0, math.pi, n)
    Gz = control.frequency_response(G, w / G.dt if G.dt not in (True, None) else w).magnitude
    return float(np.max(np.asarray(Gz).ravel()))


def test_discrete_hinfnorm_by_the_bilinear_map_equals_the_dense_grid_peak():
    """A discrete norm is the continuous norm of its bilinear image: on seeded random stable systems (lightly
    damped poles near the circle, where a local peak can hide) it lies within [grid peak, grid peak + 1e-3],
    and on a first-order known answer ``‖b / (z − a)‖∞ = b / (1 − a)`` (peak at z = 1) it is exact."""
    from synth.lti.analysis import bilinear_continuous

    G = control.ss([[0.9]], [[1.0]], [[0.5]], [[0.0]], 0.01)
    assert synth.hinfnorm(G) == pytest.approx(0.5 / 0.1, rel=1e-7)
    rng = np.random.default_rng(11)
    for _ in range(12):
        n = int(rng.integers(2, 9))
        r = rng.uniform(0.5, 0.995, size=n // 2)
        th = rng.uniform(0.05, 3.0, size=n // 2)
        blocks = [r_ * np.array([[np.cos(t_), np.sin(t_)], [-np.sin(t_), np.cos(t_)]]) for r_, t_ in zip(r, th)]
        A = sla.block_diag(*blocks, *([[rng.uniform(-0.9, 0.9)]] if n % 2 else []))
        T = rng.normal(size=(n, n))
        G = control.ss(T @ A @ np.linalg.inv(T), T @ rng.normal(size=(n, 1)), rng.normal(size=(1, n)) @ np.linalg.inv(T),
                       rng.normal(size=(1, 1)), 0.006)
        g, peak = synth.hinfnorm(G, tol=1e-10), _grid_peak(G)
        assert peak * (1 - 1e-9) <= g <= peak * (1 + 1e-3)
        Gc = bilinear_continuous(G)
        assert not Gc.isdtime(strict=True) and spectral_abscissa(Gc) < 0
    assert synth.hinfnorm(control.ss([[1.01]], [[1.0]], [[1.0]], [[0.0]], 0.01)) == math.inf
    with pytest.raises(ParameterError, match="z = -1"):
        bilinear_continuous(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]], 0.01))
    with pytest.raises(DimensionError, match="discrete-time"):
        bilinear_continuous(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]))


def test_discrete_hinfnorm_finds_the_truck_sensitivity_peak_that_ab13dds_discrete_path_missed():
    """Known answer by an independent path: the input sensitivity of an interpolated 2-state controller on the
    sampled 10-DOF truck at load 0.4 (6 ms, one-sample delay) peaks at 2.9916 at 68.86 rad/s on a 40 000-point
    grid; slycot's discrete AB13DD (``control.linfnorm`` of the discrete loop) returned a local peak, 2.763 at
    67.7 rad/s (measured with slycot 0.7.1)."""
    import dataclasses

    from synth.benchmark.evaluate import MEASUREMENTS
    from synth.benchmark.limit import LimitProblem, nominal_controller
    from synth.benchmark.limit.prepare import truck_plants
    from synth.benchmark.spec import sample_time
    from synth.benchmark.tune import ModalController
    from synth.lti.discretize import tustin

    Ts = sample_time(10)
    p = LimitProblem(load=1.0).params()
    K = control.parallel(tustin(nominal_controller(p, omega_f=100.0, gain=0.4), Ts),
                         tustin(control.ss([[-5.0]], [[0.0, 0.0, 0.0, 1.0]], [[-30.0]], [[0.0] * 4]), Ts))
    K = control.ss(K.A, K.B, K.C, K.D, Ts, inputs=list(MEASUREMENTS), outputs=["u"])
    mc, x = ModalController.from_ss(K)
    xp = 0.6 * x + 0.4 * x * np.where(np.arange(x.size) < mc.n, 0.97, 1.3)
    Kp = mc.to_ss(xp)
    pr = dataclasses.replace(LimitProblem(load=1.0).digital(Ts, max_sensitivity=2.5), load=0.4)
    Gd = truck_plants(pr)[1]
    names = list(Gd.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    G = control.ss(Gd.A, Gd.B[:, [list(Gd.input_labels).index("u")]], Gd.C[iy], Gd.D[iy][:, [3]], Ts)
    S = control.feedback(control.ss([], [], [], [[1.0]], Ts), control.ss(Kp.A, Kp.B, Kp.C, Kp.D, Ts) * G, sign=1)
    g, peak = synth.hinfnorm(S, tol=1e-10), _grid_peak(S)
    assert peak == pytest.approx(2.9916, abs=2e-4)
    assert peak * (1 - 1e-9) <= g <= peak * (1 + 1e-4)


# ---------------------------------------------------------------- values double precision cannot resolve
def _dc_servo_scaled_loop(gamma):
    """The DC servo's loop in the exact path's scaled coordinates (``SynthesisProblem._Ps``: the weight state
    with its pole at −2e-7 scaled by 2^35, ``B1`` 2.9e-10, ``C1`` 6.9e10), closed by SB10FD's central
    controller at `gamma` — the loops of ``hinf_exact``'s bisection (tests/test_strip_first.py)."""
    from reference_problems import julia_dc_servo
    from synth.synthesis.lmi import SynthesisProblem
    from synth.synthesis.riccati import _sb10fd

    P = julia_dc_servo()
    Ps = SynthesisProblem(P, [synth.Hinf()])._Ps
    K = _sb10fd(Ps, list(range(P.nw)), list(range(P.nz)), gamma)
    return Ps.lft(control.ss(K.A, K.B, K.C, K.D, inputs=list(Ps.y), outputs=list(Ps.u)))


def _mp_sigma(cl, w, dps=50):
    from synth.lti.analysis import _sigma_max_mp

    return _sigma_max_mp(*(np.asarray(M, dtype=float) for M in (cl.A, cl.B, cl.C, cl.D)), float(w), dps)


def _mp_crosses(cl, gamma, dps=50):
    """Whether the Hamiltonian of `gamma` has an eigenvalue on the imaginary axis, i.e. σ_max(G(jω)) = γ at some ω
    (Boyd–Balakrishnan–Kabamba), decided in mpmath at `dps` digits on the given (exact binary) data: an eigenvalue
    counts as imaginary when ``|Re λ| ≤ 10^(15 − dps) ‖H‖₁`` (‖H‖₁ ≈ 2e22 here: 2e-13 at 50 digits, far above the
    rounding and far below the smallest true |Re λ|, the fixed mode's 2e-7)."""
    import mpmath as mp

    A, B, C, D = (np.asarray(M, dtype=float) for M in (cl.A, cl.B, cl.C, cl.D))
    with mp.workdps(dps):
        Am, Bm, Cm, Dm = (mp.matrix(M.tolist()) for M in (A, B, C, D))
        g = mp.mpf(gamma)
        Ri = (Dm.T * Dm - g**2 * mp.eye(Dm.cols)) ** -1
        Si = (Dm * Dm.T - g**2 * mp.eye(Dm.rows)) ** -1
        blocks = [[Am - Bm * Ri * Dm.T * Cm, -g * Bm * Ri * Bm.T], [g * Cm.T * Si * Cm, -Am.T + Cm.T * Dm * Ri * Bm.T]]
        n = A.shape[0]
        H = mp.zeros(2 * n)
        for bi in range(2):
            for bj in range(2):
                for i in range(n):
                    for j in range(n):
                        H[bi * n + i, bj * n + j] = blocks[bi][bj][i, j]
        ev = mp.eig(H, left=False, right=False)
        tiny = mp.mpf(10) ** (15 - dps) * mp.mnorm(H, 1)
        return any(abs(mp.re(e)) <= tiny for e in ev)


@pytest.mark.parametrize("gamma", [4.75, 5.65])
def test_hinfnorm_on_the_dc_servo_scaled_loop_equals_the_extended_precision_norm(gamma):
    """Ground truth by an evaluation that shares no double rounding: the H∞ norm of the given double realization,
    bracketed by the 50-digit level-set test (no crossing at ``h (1 + 1e-7)``, a crossing at ``h (1 − 1e-7)``;
    1e-7 is 10× hinfnorm's ``tol``-level slack 2e-8 and far below the 25 % error double precision makes here).
    The double response of this realization is off by 10-130 % below 1e-6 rad/s (a near-cancellation of the
    weight's near-integrator with the controller that holds only to rounding in these coordinates): session 8's
    hinfnorm took σ_max(G(0)) unchecked (5.958 for a true 4.730 on the bisection's loop at γ = 4.7568) and
    failed loops that meet their γ."""
    from synth.lti.analysis import _sigma_max

    cl = _dc_servo_scaled_loop(gamma)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (cl.A, cl.B, cl.C, cl.D))
    lo = np.array([0.0, 1e-9, 1e-8, 1e-7])
    dbl, ext = _sigma_max(A, B, C, D, lo), np.array([_mp_sigma(cl, w) for w in lo])
    assert np.max(np.abs(dbl - ext) / ext) > 0.1  # the hazard is real: double precision does not resolve it
    h = synth.hinfnorm(cl)
    assert 4.5 < h < 1.1 * gamma  # near its γ (SB10FD's central controller; not monotone in γ here)
    assert not _mp_crosses(cl, h * (1 + 1e-7)) and _mp_crosses(cl, h * (1 - 1e-7))
    assert h >= max(ext) * (1 - 1e-9)  # never below the extended-precision values at low frequency


@pytest.mark.parametrize("gamma", [4.75, 8.0, 16.0])
def test_hinfnorm_is_never_below_extended_precision_at_the_frequencies_it_checks(gamma):
    """Invariant: on near-cancellation loops (the DC servo's scaled loops: their double response is unresolved
    below 1e-6 rad/s) hinfnorm is at least the 50-digit σ_max at ω = 0, at the poles' magnitudes and on every
    10th point of its 400-point grid over the poles' range (the frequencies it evaluates)."""
    cl = _dc_servo_scaled_loop(gamma)
    h = synth.hinfnorm(cl)
    mags = np.abs(np.linalg.eigvals(np.asarray(cl.A)))
    grid = np.geomspace(mags.min() / 100.0, mags.max() * 100.0, 400)[::10]
    ext = [_mp_sigma(cl, w, 40) for w in np.concatenate([[0.0], mags, grid])]
    assert h >= max(ext) * (1 - 1e-9)
    assert h <= max(ext) * 1.05  # and not the rounding: these loops are flat within 5 % below their peak


@pytest.mark.parametrize("gamma", [4.75, 16.0])
def test_rounding_bound_covers_the_true_error_of_the_double_value(gamma):
    """Invariant of ``_sigma_max_bounded``: its bound is at least the true error of the double value, the truth
    by 50-digit mpmath on the same (exact binary) data — where double precision is off by 10-130 % (the DC
    servo's scaled loop below 1e-6 rad/s) and where it is accurate (above 1e-2 rad/s)."""
    from synth.lti.analysis import _sigma_max_bounded

    cl = _dc_servo_scaled_loop(gamma)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (cl.A, cl.B, cl.C, cl.D))
    w = np.array([0.0, 1e-9, 1e-7, 1e-5, 1e-2, 1.0, 5.0, 100.0])
    s, e = _sigma_max_bounded(A, B, C, D, w)
    truth = np.array([_mp_sigma(cl, x) for x in w])
    err = np.abs(s - truth)
    assert np.all(e >= err), (e, err)
    assert np.max(err[:2] / truth[:2]) > 0.1  # the hazard is present at these frequencies
    assert np.all(e[4:] <= 1e-6 * s[4:])  # and the bound is not vacuous where double precision resolves it
