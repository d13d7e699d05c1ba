"""Tests of synth.synthesis.trust_region: the two-phase trust-region SQP of the fixed-order tuners.

Small analytic problems, no truck: a known answer (a convex QP), the tuner's failure mode in
miniature (peaks that blow up near a stability boundary, an unevaluable region beyond it, a start that
violates the limits, where plain SLSQP stalls at the start), and the invariants of the result (the best
feasible point evaluated, never worse than the start)."""

from __future__ import annotations

import numpy as np
import pytest

from synth.benchmark.tune import _slsqp
from synth.exceptions import ParameterError
from synth.synthesis.trust_region import trust_region_sqp, violation


def _with_fd(raw, h=1e-8):
    """``at(y)`` of a function ``raw(y) -> (f, c)`` with forward differences (as the tuners)."""

    def at(y):
        f, c = raw(y)
        F, C = [], []
        for i in range(y.size):
            e = np.zeros(y.size)
            e[i] = h
            fi, ci = raw(y + e)
            F.append((fi - f) / h)
            C.append((ci - c) / h)
        return f, c, np.asarray(F), np.asarray(C).T

    return at


def _recording(at):
    """`at` that also records every evaluated point with its objective and violation."""
    seen = []

    def rec(y):
        out = at(y)
        seen.append((y.copy(), float(out[0]), violation(out[1])))
        return out

    return rec, seen


def _stiff_peaks(seed: int = 0, n: int = 8, m: int = 12, stiff: float = 0.01):
    """The tuner's problem in miniature: "comfort" improves along a gain direction without bound;
    "pulse peaks" ``(0.05 + (a·y)²) / (1 − ρ)²`` blow up at the "stability boundary" ρ(y) = 1 (two
    stiff coordinates, like the controller poles, with 1 % of the range of the others); beyond it the
    point cannot be evaluated (the tuners' finite markers: f = 1e3, c = −1e3)."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(m, n)) / np.sqrt(n)
    w = rng.uniform(0.5, 1.5, size=n)
    r = np.ones(n)
    r[:2] = stiff

    def raw(y):
        rho = float(np.sqrt(np.sum((y / r) ** 2)))
        if rho >= 1.0:
            return 1e3, -1e3 * np.ones(m)
        return -20.0 * float(w @ y), 1.0 - (0.05 + (a @ y) ** 2) / (1.0 - rho) ** 2

    y0 = rng.normal(size=n) * r
    y0 *= 0.7 / np.sqrt(np.sum((y0 / r) ** 2))  # inside the stability region, limits violated
    return _with_fd(raw), raw, y0, r


def test_known_answer_of_a_convex_qp():
    """min (y1 − 2)² + (y2 − 1)² s.t. y1 + y2 ≤ 1: the projection of (2, 1) on the half-plane, (1, 0), f = 2."""

    def at(y):
        f = (y[0] - 2.0) ** 2 + (y[1] - 1.0) ** 2
        g = np.array([2 * (y[0] - 2.0), 2 * (y[1] - 1.0)])
        return f, np.array([1.0 - y[0] - y[1]]), g, np.array([[-1.0, -1.0]])

    r = trust_region_sqp(at, np.array([3.0, 3.0]), max_iter=60, radius=0.5)
    assert r.feasible and r.phase1_iterations is not None and r.phase1_iterations >= 1  # the start violates
    np.testing.assert_allclose(r.x, [1.0, 0.0], atol=1e-5)
    assert r.f == pytest.approx(2.0, abs=1e-5)


@pytest.mark.parametrize("seed", [0, 1, 4])
def test_phase_one_reaches_feasibility_where_slsqp_stalls(seed):
    """Measured (this problem, 30 iterations each): SLSQP stops at its start ("Positive directional
    derivative for linesearch", violation 2.58 / 1.75 / 2.10 for seeds 0 / 1 / 4), the trust-region
    method is feasible after 3 / 6 / 6 iterations and then improves the objective beyond the start."""
    at, raw, y0, r = _stiff_peaks(seed)
    f0, c0 = raw(y0)
    assert violation(c0) > 1.0  # a start far from the limits
    y_s, _, _ = _slsqp(at, y0, max_iter=30, progress=None)
    v_slsqp = violation(raw(y_s)[1])
    res = trust_region_sqp(at, y0, max_iter=30, step_scale=r)
    assert res.feasible and res.phase1_iterations is not None and res.phase1_iterations <= 10
    assert v_slsqp > 0.5  # plain SLSQP from the same start does not get there
    f, c = raw(res.x)
    assert violation(c) <= 1e-4 and f == pytest.approx(res.f) and f < f0


def test_phase_one_reaches_feasibility_from_every_start_of_the_family():
    """Seeds 0-7 (measured: feasible after 1-8 iterations; SLSQP stalls at 5 of these 8 starts, and
    where it does not stall its 30-iteration objective is better, -27 ... -33 against -16 ... -27:
    phase 2 is the slower part)."""
    for seed in range(8):
        at, raw, y0, r = _stiff_peaks(seed)
        res = trust_region_sqp(at, y0, max_iter=12, step_scale=r)
        assert res.feasible and res.phase1_iterations <= 10, seed


def test_result_is_the_best_feasible_point_evaluated():
    at, raw, y0, r = _stiff_peaks(1)
    rec, seen = _recording(at)
    res = trust_region_sqp(rec, y0, max_iter=40, step_scale=r)
    feasible = [(f, y) for y, f, v in seen if v <= 1e-4]
    assert feasible  # some evaluated point is feasible
    f_best = min(f for f, _ in feasible)
    assert res.feasible and res.f == f_best  # exactly the best feasible evaluated point
    assert any(np.array_equal(res.x, y) for f, y in feasible if f == f_best)
    assert res.f < seen[0][1] or seen[0][2] > 1e-4  # better than the start, or the start was infeasible
    # once feasible, phase 2 stays near the feasible set: the accepted iterates' violations are small
    k = res.phase1_iterations
    assert max(res.violations[k:]) <= 1e-3 + 1e-12


def test_never_worse_than_the_start_when_nothing_feasible_is_found():
    """Contradictory limits (y ≥ 1 and y ≤ −1): no feasible point; the result has the least violation
    seen, at most the start's, and says it is infeasible."""

    def at(y):
        return float(y @ y), np.array([y[0] - 1.0, -1.0 - y[0]]), 2 * y, np.array([[1.0, 0.0], [-1.0, 0.0]])

    y0 = np.array([5.0, 2.0])
    rec, seen = _recording(at)
    res = trust_region_sqp(rec, y0, max_iter=25)
    assert not res.feasible
    assert res.violation <= violation(at(y0)[1])
    assert res.violation == min(v for _, _, v in seen)
    assert res.violation == pytest.approx(1.0, abs=1e-6)  # the best compromise, y1 = 0


def test_feasible_start_is_kept_when_every_step_is_worse():
    """An `at` whose every other point is unevaluable (markers): the feasible start is returned."""

    def at(y):
        if np.any(y != 0.0):
            return 1e3, -1e3 * np.ones(1), np.zeros(2), np.zeros((1, 2))
        return 0.0, np.array([1.0]), np.array([1.0, 1.0]), np.zeros((1, 2))

    res = trust_region_sqp(at, np.zeros(2), max_iter=10)
    assert res.feasible and res.phase1_iterations == 0 and res.f == 0.0 and np.all(res.x == 0.0)
    assert res.accepted == 0


def test_bad_input_is_refused():
    def at(y):
        return 0.0, np.array([1.0]), np.zeros(2), np.zeros((1, 2))

    y0 = np.zeros(2)
    with pytest.raises(ParameterError, match="max_iter"):
        trust_region_sqp(at, y0, max_iter=0)
    with pytest.raises(ParameterError, match="radius"):
        trust_region_sqp(at, y0, max_iter=5, radius=2.0, max_radius=1.0)
    with pytest.raises(ParameterError, match="step_scale"):
        trust_region_sqp(at, y0, max_iter=5, step_scale=np.ones(3))
    with pytest.raises(ParameterError, match="max_seconds"):
        trust_region_sqp(at, y0, max_iter=5, max_seconds=0.0)
    with pytest.raises(ParameterError, match="cannot be evaluated"):
        trust_region_sqp(lambda y: (np.nan, np.array([1.0]), np.zeros(2), np.zeros((1, 2))), y0, max_iter=5)
    with pytest.raises(ParameterError, match="shapes"):
        trust_region_sqp(lambda y: (0.0, np.array([1.0]), np.zeros(3), np.zeros((1, 2))), y0, max_iter=5)
