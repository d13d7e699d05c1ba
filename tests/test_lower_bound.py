"""The only lower bound, synth.benchmark.limit.full_information_h2, recomputed by an independent path.

``full_information_h2`` solves an SDP (state feedback in the Gramian) and returns only its value; its
solver may report "optimal_inaccurate".  Here the same full-information H2 problem is rebuilt with
python-control from the truck model, the rational road, the Padé delays and the Table 4 weight, and
solved by Lagrangian duality with Riccati equations (no SDP):

* for any multipliers λ >= 0, ``g(λ) = min_K E[z² + Σ λ_i y_i²] − Σ λ_i b_i²`` is a lower bound of the
  constrained optimum (weak duality); each inner minimum is an LQ problem, ``trace(B_eᵀ S B_e)`` with
  ``S`` the stabilizing ARE solution;
* the LQ gain at the maximizing λ is a state feedback whose closed loop (Lyapunov) gives an upper
  estimate that must meet the bounds.

The SDP value must lie between them; they agree to 1e-7 here, so a tolerance of 1e-5 is a real test.
"""

from __future__ import annotations

import math
import warnings

import control
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.optimize as so

from synth.benchmark.comfort import vertical_weight
from synth.benchmark.limit import LimitProblem, full_information_h2
from synth.benchmark.road import axle_delays, pade_delay, road_variance
from synth.benchmark.truck import truck_model

BOUNDS = (("force_actuator", 26e3), ("defl_tire_rear", 0.004), ("defl_susp_rear", 0.02))


def _rational_road() -> control.StateSpace:
    # the road of tests/test_limit.py::test_youla_limit_not_below_full_information_h2: a 2nd-order
    # low-pass of white noise scaled to the exact minor-road variance at 25 m/s
    a, b = 2.5, 150.0
    F0 = control.ss(control.tf([a * b], [1.0, a + b, a * b]))
    return F0 * math.sqrt(road_variance("minor", 25.0) / (a * b / (2 * (a + b))))


def _gain(g: float) -> control.StateSpace:
    return control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[g]])


@pytest.fixture(scope="module")
def problem() -> LimitProblem:
    return LimitProblem(road_filter=_rational_road(), pade_order=2, pulses=(), k_sigma=None, rms_bounds=BOUNDS,
                        omega_min=0.05, noise_force_rms=None)


@pytest.fixture(scope="module")
def augmented(problem):
    """(A, B_e, B_u, C, D_u) of [white road e, force u] -> [weighted cabin acc, rear tire, rear suspension]."""
    p = problem.params()
    G = truck_model(p, active=True)
    tau_r, tau_t = (float(x) for x in axle_delays(p, problem.v))
    fan = control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((3, 0)), np.ones((3, 1)))
    road = control.append(_gain(1.0), pade_delay(tau_r, 2), pade_delay(tau_t, 2)) * fan * problem.road_filter
    outs = list(G.output_labels)
    rows = [outs.index(n) for n in ("acc_cabin", "defl_tire_rear", "defl_susp_rear")]
    truck = control.ss(G.A, G.B, np.asarray(G.C)[rows], np.asarray(G.D)[rows])
    assert list(G.input_labels) == ["w_front", "w_rear", "w_trailer", "u"]
    P = control.append(control.ss(vertical_weight()), _gain(1.0), _gain(1.0)) * truck * control.append(road, _gain(1.0))
    A, B, C, D = (np.asarray(m, dtype=float) for m in (P.A, P.B, P.C, P.D))
    assert np.all(D[:, 0] == 0)  # strictly proper road path: finite variances
    return A, B[:, :1], B[:, 1:2], C, D[:, 1:2]


def _lq(aug, lam):
    """LQ optimum of E[z² + λ1 tire² + λ2 susp² + λf u²] and its gain (u = −K x)."""
    A, Be, Bu, C, Du = aug
    mu = np.array([1.0, lam[0], lam[1]])
    Q, N = (C.T * mu) @ C, (C.T * mu) @ Du
    R = np.array([[float(np.sum(mu * Du[:, 0] ** 2)) + lam[2]]])
    S = sla.solve_continuous_are(A, Bu, Q, R, s=N)
    K = np.linalg.solve(R, Bu.T @ S + N.T)
    return float(np.trace(Be.T @ S @ Be)), K


def _closed_loop_variances(aug, K):
    A, Be, Bu, C, Du = aug
    Acl = A - Bu @ K
    assert np.max(np.linalg.eigvals(Acl).real) < 0
    X = sla.solve_continuous_lyapunov(Acl, -Be @ Be.T)
    Ccl = C - Du @ K
    return np.diag(Ccl @ X @ Ccl.T), float((K @ X @ K.T)[0, 0])


@pytest.fixture(scope="module")
def dual(augmented):
    b2 = np.array([0.004, 0.02, 26e3]) ** 2

    def neg_g(theta):
        lam = np.exp(theta)
        J, K = _lq(augmented, lam)
        var, fvar = _closed_loop_variances(augmented, K)
        y2 = np.array([var[1], var[2], fvar])
        # envelope theorem: dg/dλ_i = E[y_i²] − b_i² at the inner optimum
        return -(J - lam @ b2), -(lam * (y2 - b2))

    theta0 = np.log([1e4, 1e2, 1e-11])
    res = so.minimize(neg_g, theta0, jac=True, method="L-BFGS-B", options=dict(ftol=1e-15, gtol=1e-12, maxiter=500))
    lam = np.exp(res.x)
    return -res.fun, lam, _lq(augmented, lam)[1]


def test_full_information_bound_equals_its_riccati_dual(problem, augmented, dual):
    with warnings.catch_warnings():
        # Clarabel may stop at "optimal_inaccurate" on this SDP; the value is checked below regardless
        warnings.simplefilter("ignore", UserWarning)
        fi = full_information_h2(problem)
    d_star, lam, K = dual
    lower = math.sqrt(d_star)  # weak duality: no state feedback meeting the bounds does better
    var, fvar = _closed_loop_variances(augmented, K)
    upper = math.sqrt(var[0])
    # the Riccati feedback meets every bound (to the dual's convergence) ...
    assert math.sqrt(var[1]) <= 0.004 * (1 + 1e-5) and math.sqrt(var[2]) <= 0.02 * (1 + 1e-5)
    assert math.sqrt(fvar) <= 26e3 * (1 + 1e-5)
    # ... and sandwiches the SDP's value: lower <= fi <= upper, all within 1e-5
    # (the feedback meets the bounds to ~5e-8 relative, so upper may sit that much below lower)
    assert lower <= upper * (1 + 1e-7)
    assert fi == pytest.approx(lower, rel=1e-5) and fi == pytest.approx(upper, rel=1e-5)
    # measured: lower 1.01664829, SDP 1.01664834 (relative gap 4e-8). All three bounds bind at the
    # optimum (complementary slackness: rear tire and suspension at their bounds, force at 26 kN)
    for got, bound in ((math.sqrt(var[1]), 0.004), (math.sqrt(var[2]), 0.02), (math.sqrt(fvar), 26e3)):
        assert got == pytest.approx(bound, rel=1e-5)
