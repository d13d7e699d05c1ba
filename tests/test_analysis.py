"""Tests of synth.lti.analysis: known closed-form answers and cross-checks with other code paths."""

from __future__ import annotations

import math

import control
import cvxpy as cp
import numpy as np
import pytest
from scipy.integrate import quad

import synth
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
