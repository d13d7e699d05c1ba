"""Tests of synth.realize.reduction: balanced / weighted / coprime truncation and the order selection."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg as sla

from synth.exceptions import ParameterError, RealizationError, VerificationError
from synth.realize.reduction import (
    balanced_truncation,
    closed_loop_weights,
    coprime_factors,
    coprime_truncation,
    hankel_singular_values,
    reduce_controller,
    stable_unstable_split,
    weighted_truncation,
)


def _hinf(sys: control.StateSpace) -> float:
    """H∞ norm by SLICOT AB13DD through python-control (sys must be stable)."""
    assert sys.nstates == 0 or np.max(np.linalg.eigvals(sys.A).real) < 0
    return float(control.norm(sys, "inf", tol=1e-10))


def _linf_grid(G: control.StateSpace, w: np.ndarray) -> float:
    F = np.asarray(G(1j * w, squeeze=False))
    return max(np.linalg.norm(F[:, :, i], 2) for i in range(w.size))


def _h2(sys: control.StateSpace) -> float:
    if np.max(np.linalg.eigvals(sys.A).real) >= 0:
        return np.inf
    P = sla.solve_continuous_lyapunov(sys.A, -sys.B @ sys.B.T)
    return float(np.sqrt(np.trace(sys.C @ P @ sys.C.T)))


def poles_len(blocks) -> int:
    return sum(b.shape[0] for b in blocks)


def _random_K(seed: int, n: int = 10, m: int = 3, p: int = 2) -> control.StateSpace:
    rng = np.random.default_rng(seed)
    poles, k = [], 0
    while k < n:
        k += 2 if (n - k >= 2 and rng.random() < 0.6) else 1
        if poles_len(poles) + 2 == k:
            wn, z = rng.uniform(0.5, 100), rng.uniform(0.02, 0.7)
            poles.append(np.array([[-z * wn, wn * np.sqrt(1 - z * z)], [-wn * np.sqrt(1 - z * z), -z * wn]]))
        else:
            poles.append(np.array([[-rng.uniform(0.1, 200)]]))
    A = sla.block_diag(*poles)
    T = rng.normal(size=(n, n)) + 2 * np.eye(n)
    A = T @ A @ np.linalg.inv(T)
    return control.StateSpace(A, rng.normal(size=(n, m)), rng.normal(size=(p, n)), rng.normal(size=(p, m)),
                              inputs=[f"y{i}" for i in range(m)], outputs=[f"u{i}" for i in range(p)])


def h2_problem(seed: int, n: int = 10) -> control.StateSpace:
    """Generalized plant with lightly damped modes; inputs [w1, w2, v, u], outputs [z1, z2, zu, y].

    ``z = [C1 x; 0.1 u]``, ``y = C2 x + 0.1 v``: D12, D21 full rank so that python-control's
    ``h2syn`` (SLICOT SB10HD) gives the H2-optimal full-order controller.
    """
    rng = np.random.default_rng(seed)
    blocks = []
    for _ in range(n // 2):
        w, z = rng.uniform(1, 30), rng.uniform(0.01, 0.2)
        blocks.append(np.array([[0.0, 1.0], [-w * w, -2 * z * w]]))
    A = sla.block_diag(*blocks)
    B = np.hstack([rng.normal(size=(n, 2)), np.zeros((n, 1)), rng.normal(size=(n, 1))])
    C = np.vstack([rng.normal(size=(2, n)), np.zeros((1, n)), rng.normal(size=(1, n))])
    D = np.zeros((4, 4))
    D[2, 3] = D[3, 2] = 0.1
    return control.ss(A, B, C, D, inputs=["w1", "w2", "v", "u"], outputs=["z1", "z2", "zu", "y"])


@pytest.fixture(scope="module")
def h2_loop():
    P = h2_problem(0)
    Kh = control.h2syn(P, 1, 1)
    K = control.StateSpace(Kh.A, Kh.B, Kh.C, Kh.D, inputs=["y"], outputs=["u"], name="K_h2")
    assert np.max(P.lft(K, 1, 1).poles().real) < 0

    def metrics(Kc):
        cl = P.lft(Kc, 1, 1)
        if np.max(cl.poles().real) >= 0:
            return {"h2": np.inf, "hinf": np.inf}
        return {"h2": _h2(cl), "hinf": _hinf(cl)}

    return P, K, metrics


# --- split and balanced truncation ---------------------------------------------------------


def test_split_is_exact_and_keeps_barely_damped_mode():
    K0 = _random_K(1, n=8)
    # add the truck's rear-axle hop mode -0.0035 ± 60.6j (docs/benchmark.md §7, ζ ≈ 6e-5)
    hop = np.array([[-0.0035, 60.6], [-60.6, -0.0035]])
    rng = np.random.default_rng(2)
    A = sla.block_diag(K0.A, hop)
    K = control.ss(A, np.vstack([K0.B, rng.normal(size=(2, 3))]),
                   np.hstack([K0.C, rng.normal(size=(2, 2))]), K0.D)
    Ks, Ku = stable_unstable_split(K, margin=1e-3)
    assert Ku.nstates == 2
    np.testing.assert_allclose(np.sort_complex(Ku.poles()), [-0.0035 - 60.6j, -0.0035 + 60.6j], rtol=1e-10)
    assert np.all(Ku.D == 0)
    w = np.array([0.1, 10.0, 60.0, 61.0, 500.0])
    np.testing.assert_allclose(np.asarray(Ks(1j * w)) + np.asarray(Ku(1j * w)), np.asarray(K(1j * w)),
                               rtol=1e-9, atol=1e-9)
    # with no margin the barely damped mode counts as stable
    assert stable_unstable_split(K, margin=0.0)[1].nstates == 0
    with pytest.raises(ParameterError, match="margin"):
        stable_unstable_split(K, margin=1.5)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_balanced_truncation_error_within_a_priori_bound(seed):
    K = _random_K(seed, n=10)
    hsv = hankel_singular_values(K)
    assert np.all(np.diff(hsv) <= 1e-12 * hsv[0])
    bounds = []
    for r in range(10):
        red = balanced_truncation(K, r)
        assert red.order == r and red.n_kept == 0
        assert red.controller.input_labels == K.input_labels
        np.testing.assert_array_equal(red.controller.D, K.D)
        assert np.max(np.linalg.eigvals(red.controller.A).real, initial=-1) < 0  # BT keeps stability
        err = _hinf(control.StateSpace(K.A, K.B, K.C, K.D) - red.controller)
        # Glover/Enns: σ_{r+1} <= ||K - K_r||∞ <= 2 Σ_{i>r} σ_i
        assert red.error_bound == pytest.approx(2 * hsv[r:].sum(), rel=1e-12)
        assert hsv[r] * (1 - 1e-6) <= err <= red.error_bound * (1 + 1e-6)
        bounds.append(red.error_bound)
    assert np.all(np.diff(bounds) < 0)  # the a-priori bound decreases with the order
    # truncating one state: the bound 2 σ_n is attained (known equality)
    assert _hinf(control.StateSpace(K.A, K.B, K.C, K.D) - balanced_truncation(K, 9).controller) == \
        pytest.approx(2 * hsv[-1], rel=1e-5)


def test_balanced_truncation_unstable_controller():
    K0 = _random_K(4, n=9)
    A = K0.A.copy()
    rng = np.random.default_rng(5)
    A = sla.block_diag(A, np.array([[0.8]]), np.array([[0.2, 3.0], [-3.0, 0.2]]))
    K = control.StateSpace(A, np.vstack([K0.B, rng.normal(size=(3, 3))]),
                           np.hstack([K0.C, rng.normal(size=(2, 3))]), K0.D)
    for r in range(3, 12):
        red = balanced_truncation(K, r)
        assert red.n_kept == 3
        p = red.controller.poles()
        unstable = np.sort_complex(p[p.real > 0])
        np.testing.assert_allclose(unstable, np.sort_complex([0.8, 0.2 + 3j, 0.2 - 3j]), rtol=1e-9)
        # L∞ error on the imaginary axis (no poles there) within the bound
        w = np.logspace(-2, 3, 2000)
        err = _linf_grid(K - red.controller, w)
        assert err <= red.error_bound * (1 + 1e-6)
    with pytest.raises(RealizationError, match="below the 3 kept"):
        balanced_truncation(K, 2)
    with pytest.raises(ParameterError, match="order must be in"):
        balanced_truncation(K, 13)


# --- coprime factors ------------------------------------------------------------------------


def test_normalized_coprime_factors_and_truncation_unstable():
    K0 = _random_K(6, n=8, m=2, p=1)
    rng = np.random.default_rng(7)
    A = sla.block_diag(K0.A, np.array([[1.5]]))
    K = control.StateSpace(A, np.vstack([K0.B, rng.normal(size=(1, 2))]),
                           np.hstack([K0.C, rng.normal(size=(1, 1))]), K0.D)
    NM, _ = coprime_factors(K)
    assert np.max(NM.poles().real) < 0
    w = np.logspace(-2, 3, 40)
    F = np.asarray(NM(1j * w, squeeze=False))
    for i in range(w.size):  # normalized: Ñ Ñ* + M̃ M̃* = I
        np.testing.assert_allclose(F[:, :, i] @ F[:, :, i].conj().T, np.eye(1), atol=1e-9)
        # and M̃^{-1} Ñ = K
        Ni, Mi = F[:, :2, i], F[:, 2:, i]
        np.testing.assert_allclose(np.linalg.solve(Mi, Ni), np.asarray(K(1j * w[i])).reshape(1, 2),
                                   rtol=1e-8, atol=1e-10)
    for r in range(0, 9):
        red = coprime_truncation(K, r)
        assert red.order == r and np.all(red.hsv < 1)
        # factor error within 2 Σ tail: rebuild the reduced factors from K_r (also normalized? no:
        # compare the truncated factors directly)
        assert red.error_bound == pytest.approx(2 * red.hsv[r:].sum())
    full = coprime_truncation(K, 9).controller
    np.testing.assert_allclose(np.asarray(full(1j * w)), np.asarray(K(1j * w)), rtol=1e-7, atol=1e-9)


# --- weighted truncation --------------------------------------------------------------------


def test_closed_loop_weights_match_formulas(h2_loop):
    P, K, _ = h2_loop
    Wt = closed_loop_weights(P, K)
    G = control.StateSpace(P.A, P.B[:, 3:], P.C[3:], P.D[3:, 3:])
    s = 1j * 7.3
    g, k = np.asarray(G(s)).reshape(1, 1), np.asarray(K(s)).reshape(1, 1)
    # T_yd = G (I - K G)^{-1}
    np.testing.assert_allclose(np.asarray(Wt["T_yd"](s)).reshape(1, 1), g @ np.linalg.inv(1 - k @ g), rtol=1e-9)
    # T_zw equals the lft
    np.testing.assert_allclose(np.asarray(Wt["T_zw"](s)), np.asarray(P.lft(K, 1, 1)(s)), rtol=1e-9)
    with pytest.raises(VerificationError, match="stabilize"):
        closed_loop_weights(P, control.ss([], [], [], [[0.0]]) * 0 + control.ss([], [], [], [[1e6]]))


def test_wsl_weighted_truncation_keeps_stability(h2_loop):
    # Wang-Sreeram-Liu: the modified weighted Gramians are Gramians of a genuine stable
    # realization, so every truncation of the stable part is stable (Automatica 35, 1999)
    P, K, _ = h2_loop
    for weighting in ("performance", "stability"):
        for r in range(1, K.nstates):
            red = weighted_truncation(K, r, plant=P, weighting=weighting, variant="wsl")
            assert red.order == r
            assert np.max(red.controller.poles().real) < 0
    # a u/y-only plant has no performance channels
    G = control.StateSpace(P.A, P.B[:, 3:], P.C[3:], P.D[3:, 3:])
    with pytest.raises(ParameterError, match="weighting='stability'"):
        weighted_truncation(K, 4, plant=G)
    assert weighted_truncation(K, 4, plant=G, weighting="stability").order == 4


# --- order selection ------------------------------------------------------------------------


def test_reduce_controller_selects_smallest_passing_order(h2_loop):
    P, K, metrics = h2_loop
    tol = 0.02
    res = reduce_controller(K, metrics=metrics, plant=P, tol=tol)
    assert res.ok and res.order < K.nstates
    ref = metrics(K)
    assert res.reference == pytest.approx(ref)
    # the selected controller really passes (recomputed independently)
    cl = P.lft(res.controller, 1, 1)
    assert np.max(cl.poles().real) < 0
    for key, value in metrics(res.controller).items():
        assert abs(value - ref[key]) <= tol * ref[key]
    assert res.controller.input_labels == ["y"] and res.controller.output_labels == ["u"]
    # nothing smaller passed, and every row is what it claims
    for row in res.table:
        if row.order < res.order:
            assert not row.ok
        stable = np.max(P.lft(_rebuild(K, P, row), 1, 1).poles().real) < 0
        assert stable == row.stable
    # balanced-truncation rows: the a-priori bound decreases with the order (theory)
    bt = [row.error_bound for row in res.table if row.method == "balanced"]
    assert np.all(np.diff(bt) <= 1e-12)
    assert {row.method for row in res.table} == {"balanced", "weighted", "stability", "coprime"}


def _rebuild(K, P, row):
    if row.method == "balanced":
        return balanced_truncation(K, row.order).controller
    if row.method == "coprime":
        return coprime_truncation(K, row.order).controller
    return weighted_truncation(K, row.order, plant=P,
                               weighting="performance" if row.method == "weighted" else "stability").controller


def test_reduce_controller_without_plant_and_tight_tol(h2_loop):
    P, K, metrics = h2_loop
    # stability judged from finite metrics; weighted methods need a plant and are skipped
    res = reduce_controller(K, metrics=metrics, tol=0.02, methods=("balanced", "coprime", "weighted"))
    assert {row.method for row in res.table} == {"balanced", "coprime"}
    assert res.ok
    # an impossible tolerance: the full controller (order 10 <= max_order) is returned ...
    res_full = reduce_controller(K, metrics=metrics, plant=P, tol=1e-12, methods=("balanced",))
    assert res_full.method == "full" and res_full.controller is K
    # ... or, with max_order below it, an error naming the rule
    with pytest.raises(RealizationError, match="max_order = 3"):
        reduce_controller(K, metrics=metrics, plant=P, tol=1e-12, max_order=3, methods=("balanced",))
    soft = reduce_controller(K, metrics=metrics, plant=P, tol=1e-12, max_order=3,
                             methods=("balanced",), strict=False)
    assert not soft.ok and soft.order <= 3


def test_reduce_controller_bad_inputs(h2_loop):
    P, K, metrics = h2_loop
    with pytest.raises(ParameterError, match="tol"):
        reduce_controller(K, metrics=metrics, tol=0.0)
    with pytest.raises(ParameterError, match="methods"):
        reduce_controller(K, metrics=metrics, methods=("hankel",))
    with pytest.raises(ParameterError, match="metrics must be a callable"):
        reduce_controller(K, metrics={"h2": 1.0})
    with pytest.raises(ParameterError, match="max_order"):
        reduce_controller(K, metrics=metrics, max_order=-1)
    with pytest.raises(VerificationError, match="does not stabilize"):
        reduce_controller(control.StateSpace(K.A, K.B, K.C, K.D * 0 + 1e6), metrics=metrics, plant=P)


def test_objective_metrics_adapter(h2_loop):
    from synth.synthesis.objectives import H2, Hinf
    from synth.lti.plant import GeneralizedPlant
    from synth.realize.reduction import objective_metrics

    P, K, metrics = h2_loop
    GP = GeneralizedPlant.from_system(P, w=["w1", "w2", "v"], u=["u"], z=["z1", "z2", "zu"], y=["y"])
    m = objective_metrics(GP, [H2(), Hinf()], names=["h2", "hinf"])
    got, ref = m(K), metrics(K)
    assert got["h2"] == pytest.approx(ref["h2"], rel=1e-6)
    assert got["hinf"] == pytest.approx(ref["hinf"], rel=1e-4)
    res = reduce_controller(K, metrics=m, plant=GP, tol=0.02)
    assert res.ok and res.order < K.nstates
