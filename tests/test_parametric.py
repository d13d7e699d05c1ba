"""The affine-mass plant family and its proven Taylor model (synth.lti.parametric), and the proven
stability certificate of a scheduled controller built on it (synth.synthesis.scheduled)."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from synth.exceptions import DimensionError, ParameterError
from synth.lti.parametric import MassFamily, loop_expansion
from synth.lti.sampled import loop_matrix, sampled_loop
from synth.synthesis.scheduled import ScheduledController, certify_stability


def _oscillator(m0: float, m1: float, Ts: float, k: float = 1.0, c: float = 0.02) -> MassFamily:
    """``(m0 + θ m1) ẍ + c ẋ + k x = u``, the position measured, one sample of delay."""
    return MassFamily(A_c=np.array([[0.0, 1.0], [0.0, 0.0]]), J=np.array([[0.0], [1.0]]), H=np.array([[-k, -c]]),
                      b_c=np.zeros((2, 1)), g=np.ones((1, 1)), C_c=np.array([[1.0, 0.0]]), L=np.zeros((1, 1)),
                      d_c=np.zeros((1, 1)), M0=np.array([[m0]]), M1=np.array([[m1]]), Ts=Ts, delay_samples=1,
                      stiffness=np.array([[k]]))


def _family_loops(f: MassFamily):
    """θ ↦ the kernel's sampled loop of the same plant, built from its matrices (independent path)."""
    def loop(theta: float):
        A, b, C, d = f.plant(theta)
        return sampled_loop(control.ss(A, b, C, d), f.Ts, delay_samples=f.delay_samples)
    return loop


def _constant(K: control.StateSpace, Ts: float) -> ScheduledController:
    return ScheduledController.from_vertices((1,), [0.0, 1.0], [K, K])


def _truck_case():
    from synth.benchmark.schedule import truck_family, truck_mass_family
    from synth.realize.export import scheduled_controller_from_dict

    with open("results/schedule/scheduled_continued/controller_scheduled.json", encoding="utf-8") as fh:
        Ks = scheduled_controller_from_dict(json.load(fh))
    return Ks, truck_family(Ks.Ts), truck_mass_family(Ks.Ts)


def test_truck_taylor_model_value_derivative_and_remainder_bound():
    """On the committed scheduled truck controller (n_c = 10, 6 ms, delay): the model's value is the
    kernel's loop matrix, its derivative the central finite difference, and the true remainder lies
    under the proven bound on both sides of both ends of a cell (the bound is within 2x of it)."""
    Ks, fam, mf = _truck_case()
    a, b = 0.3, 0.4
    Ka, Kb = Ks.matrices(a), Ks.matrices(b)
    slope = tuple((y - x) / (b - a) for x, y in zip(Ka, Kb))

    def T(t):
        return loop_matrix(fam(t), Ks.batch([t]))[0]

    for t0, sign in ((a, 1.0), (b, -1.0)):
        ex = loop_expansion(mf, Ks.matrices(t0), slope, t0, a, b)
        assert np.linalg.norm(ex.T0 - T(t0), 2) <= 1e-12 * np.linalg.norm(T(t0), 2)
        e = 1e-5
        fd = (T(t0 + e) - T(t0 - e)) / (2 * e)
        assert np.linalg.norm(fd - ex.T1, 2) <= 1e-5 * np.linalg.norm(ex.T1, 2)
        ratios = []
        for dlt in (1e-3, 1e-2, 0.05, 0.1):
            R = T(t0 + sign * dlt) - ex.T0 - sign * dlt * ex.T1
            actual = np.linalg.norm(ex.S @ R @ ex.S_inv, 2)
            assert actual <= ex.r * dlt ** 2
            ratios.append(ex.r * dlt ** 2 / actual)
        assert min(ratios) < 2.0  # tight, not merely true


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_remainder_bound_holds_on_random_oscillator_cells(seed):
    """Random oscillator families and first-order controllers: the proven remainder bound is never
    below the true remainder (both sides, the cell's whole width)."""
    rng = np.random.default_rng(seed)
    f = _oscillator(rng.uniform(0.2, 2.0), rng.uniform(-0.15, 5.0), rng.uniform(0.05, 1.0))
    Kk = [np.array([[rng.uniform(-0.9, 0.9)]]), rng.normal(size=(1, 1)), np.ones((1, 1)), 0.3 * rng.normal(size=(1, 1))]
    slope = [np.array([[0.1 * rng.normal()]]), rng.normal(size=(1, 1)), np.zeros((1, 1)), 0.1 * rng.normal(size=(1, 1))]
    loops = _family_loops(f)
    a, b = 0.2, 0.6

    def T(t):
        K = control.ss(*(x0 + (t - a) * x1 for x0, x1 in zip(Kk, slope)), f.Ts)
        return loop_matrix(loops(t), K)

    ex = loop_expansion(f, tuple(Kk), tuple(slope), a, a, b)
    for dlt in np.linspace(0.01, b - a, 12):
        R = T(a + dlt) - ex.T0 - dlt * ex.T1
        assert np.linalg.norm(ex.S @ R @ ex.S_inv, 2) <= ex.r * dlt ** 2 * (1 + 1e-9)


def test_proven_certificate_refuses_an_interior_instability_and_certifies_a_stable_family():
    """Soundness: a constant controller stable at both ends of the range but unstable on part of it
    (found by search: the sampled oscillator's mode crosses the delay's phase) is not certified; the
    same controller on a family that stays stable is certified, with the proven source named."""
    f = _oscillator(0.2, 18.62105464386664, 2.913400712796545)
    K = control.ss(np.array([[-0.87352865]]), np.array([[1.57440828]]), np.ones((1, 1)), np.array([[-0.82853404]]),
                   f.Ts)
    Ks = _constant(K, f.Ts)
    cert = certify_stability(_family_loops(f), Ks, grid=[0.0, 1.0], max_depth=6, check_points=101, proven=f)
    assert not cert.certified and not cert.checked_stable
    assert cert.contraction[0] < 1.0 and cert.contraction[-1] < 1.0  # the ends are stable
    f_ok = _oscillator(0.2, 0.3, 0.2, c=0.5)
    K_ok = control.ss(np.array([[0.5]]), np.array([[0.1]]), np.ones((1, 1)), np.array([[-0.2]]), f_ok.Ts)
    cert_ok = certify_stability(_family_loops(f_ok), _constant(K_ok, f_ok.Ts), max_depth=8, check_points=51,
                                proven=f_ok)
    assert cert_ok.certified and cert_ok.checked_stable
    assert cert_ok.lipschitz_source == "proven (Taylor model)"


def test_proven_family_that_is_not_the_loop_is_refused():
    """A proven family of another plant than `family` (a different mass) is refused, not used."""
    f = _oscillator(1.0, 0.5, 0.2, c=0.5)
    other = _oscillator(1.1, 0.5, 0.2, c=0.5)
    K = control.ss(np.array([[0.5]]), np.array([[0.1]]), np.ones((1, 1)), np.array([[-0.2]]), f.Ts)
    with pytest.raises(ParameterError, match="does not reproduce the loop"):
        certify_stability(_family_loops(f), _constant(K, f.Ts), check_points=3, proven=other)
    with pytest.raises(ParameterError, match="Ts"):
        certify_stability(_family_loops(f), _constant(K, f.Ts), check_points=3, proven=_oscillator(1.0, 0.5, 0.3))
    with pytest.raises(ParameterError, match="MassFamily"):
        certify_stability(_family_loops(f), _constant(K, f.Ts), check_points=3, proven="truck")


def test_mass_family_validation_names_the_field():
    f = _oscillator(1.0, 0.5, 0.2)
    with pytest.raises(DimensionError, match="H must have shape"):
        MassFamily(**{**f.__dict__, "H": np.zeros((2, 2))})
    with pytest.raises(ParameterError, match="Ts must be"):
        MassFamily(**{**f.__dict__, "Ts": -1.0})
    with pytest.raises(ParameterError, match="positive definite"):
        loop_expansion(_oscillator(1.0, -2.0, 0.2), (np.eye(1),) * 4, (np.zeros((1, 1)),) * 4, 0.0, 0.0, 1.0)


def test_truck_mass_family_reproduces_the_truck_loop_at_every_load():
    """The truck in the affine-mass form equals truck_family's sampled loop (another path: the
    truck's state space and the kernel's ZOH) at loads 0, 0.37 and 1."""
    from synth.benchmark.schedule import truck_family, truck_mass_family
    from synth.lti.sampled import ControllerBatch

    fam, mf = truck_family(0.006), truck_mass_family(0.006)
    rng = np.random.default_rng(3)
    Kb = ControllerBatch(0.5 * np.eye(2)[None], rng.normal(size=(1, 2, 4)), rng.normal(size=(1, 1, 2)),
                         rng.normal(size=(1, 1, 4)), 0.006)
    K = tuple(x[0] for x in (Kb.A, Kb.B, Kb.C, Kb.D))
    zero = tuple(np.zeros_like(x) for x in K)
    for theta in (0.0, 0.37, 1.0):
        lo, hi = (theta, theta + 0.01) if theta < 1 else (theta - 0.01, theta)
        ex = loop_expansion(mf, K, zero, theta, lo, hi)
        T = loop_matrix(fam(theta), Kb)[0]
        assert np.linalg.norm(ex.T0 - T, 2) <= 1e-12 * np.linalg.norm(T, 2)


def test_truck_proven_certificate_on_a_sub_range_of_the_committed_schedule():
    """K(θ) of results/schedule/scheduled_continued restricted to [0.45, 0.5] (the same controller: it
    is affine in θ): certified by the proven Taylor model, the independent check agrees."""
    from synth.synthesis.scheduled import certify_stability

    Ks, fam, mf = _truck_case()
    sub = ScheduledController(Ks.blocks, Ks.C, [0.45, 0.5], np.vstack([Ks.params(0.45), Ks.params(0.5)]), Ks.Ts,
                              Ks.inputs, Ks.outputs)
    cert = certify_stability(fam, sub, grid=np.linspace(0.45, 0.5, 3), max_depth=10, check_points=11, proven=mf)
    assert cert.certified and cert.checked_stable
    assert cert.lipschitz_source == "proven (Taylor model)"
    assert cert.grid[0] == 0.45 and cert.grid[-1] == 0.5


def test_certification_grid_always_holds_the_knots():
    """The proven model needs K(θ) affine on every cell: a schedule's interior knot joins any grid."""
    f = _oscillator(1.0, 0.5, 0.2, c=0.5)
    K0 = control.ss(np.array([[0.5]]), np.array([[0.1]]), np.ones((1, 1)), np.array([[-0.2]]), f.Ts)
    K1 = control.ss(np.array([[0.4]]), np.array([[0.12]]), np.ones((1, 1)), np.array([[-0.25]]), f.Ts)
    Ks = ScheduledController.from_vertices((1,), [0.0, 0.5, 1.0], [K0, K1, K0])
    cert = certify_stability(_family_loops(f), Ks, grid=[0.0, 1.0], check_points=11, proven=f)
    assert cert.certified and 0.5 in cert.grid
