"""Tests of synth.benchmark.refine: sequential convex refinement of a realized controller.

* the direction basis is the exact first-order change of the controller in its modal parameters
  (finite differences of K(z), an identity of the construction that a wrong map V breaks);
* the Gram factorization of a cone equals the QR one, and is rank-revealing where the parameter
  directions are dependent (fewer rows, the same values);
* the acceptance rule: by merit while a bound is violated, then only candidates that hold every bound;
  raised pulse margins survive a rebuild of the data; a failed independent check raises the margins and
  starts another round, a passed one ends the stage;
* on a small case (two pulses, a 2-state controller) the stage never returns a worse merit than its
  start, keeps the order and sample time, and its controller runs stable with the delay in the
  independent evaluation, whose comfort agrees with the stage's model;
* bad settings and a bad configuration give clear errors.
"""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import control
import numpy as np
import pytest

from synth.benchmark.config import load_config
from synth.benchmark.evaluate import MEASUREMENTS, evaluate
from synth.benchmark.evaluate import simulate_sampled_data
from synth.benchmark.limit import PEAK_SIGNALS, LimitProblem, nominal_controller, prepare
from synth.benchmark.road import PULSES, axle_delays, pulse_inputs
from synth.benchmark.limit.frequency import ResponseCache, _compress
import synth.benchmark.refine as refine_mod
from synth.benchmark.limit.results import LimitVerification
from synth.benchmark.refine import LoopFigures, _accept, _directions, _with_margins, refine_problem, refine_realized
from synth.benchmark.spec import sample_time
from synth.benchmark.tune import ModalController
from synth.exceptions import ConfigError, ParameterError, UnstableError
from synth.lti.discretize import tustin
from synth.lti.response import frequency_response

TS = sample_time(10)  # 6 ms


def _two_state(load: float = 1.0) -> control.StateSpace:
    """The tuner tests' 2-state controller: a partial damper plus a slow path on the rear accelerometer."""
    p = LimitProblem(load=load).params()
    K = tustin(nominal_controller(p, omega_f=100.0, gain=0.4), TS)
    extra = tustin(control.ss([[-5.0]], [[0.0, 0.0, 0.0, 1.0]], [[-30.0]], [[0.0, 0.0, 0.0, 0.0]]), TS)
    S = control.parallel(K, extra)
    return control.ss(S.A, S.B, S.C, S.D, TS, inputs=list(MEASUREMENTS), outputs=["u"])


def _modal_example() -> control.StateSpace:
    rng = np.random.default_rng(7)
    A = np.block([[np.diag([0.9, -0.3]), np.zeros((2, 2))], [np.zeros((2, 2)), np.array([[0.8, 0.3], [-0.3, 0.8]])]])
    T = rng.normal(size=(4, 4))
    return control.ss(T @ A @ np.linalg.inv(T), rng.normal(size=(4, 4)), rng.normal(size=(1, 4)),
                      rng.normal(size=(1, 4)), TS, inputs=list(MEASUREMENTS), outputs=["u"])


# ------------------------------------------------------------------------------ direction basis
def test_directions_are_the_first_order_change_of_the_controller():
    mc, x = ModalController.from_ss(_modal_example())
    basis, V = _directions(mc, x)
    n = mc.n
    assert basis.size == 2 * n + 1 and V.shape == (4, 2 * n + 1, 5 * n + 4)
    z = np.exp(1j * np.array([0.5, 7.0, 90.0, 400.0]) * TS)
    phi = basis.response(z)  # (nz, 2n + 1)
    rng = np.random.default_rng(1)
    y = rng.normal(size=5 * n + 4)  # (ΔB, Δa, ΔD)
    dK_model = np.einsum("zk,jky,y->zj", phi, V, y)
    h = 1e-6
    xp = x.copy()
    xp[:n] += h * y[4 * n:5 * n]
    xp[n:5 * n] += h * y[:4 * n]
    xp[5 * n:] += h * y[5 * n:]
    K0 = frequency_response(mc.to_ss(x), z)[:, 0, :]
    K1 = frequency_response(mc.to_ss(xp), z)[:, 0, :]
    dK_fd = (K1 - K0) / h
    assert np.allclose(dK_model, dK_fd, rtol=1e-4, atol=1e-6 * np.max(np.abs(dK_fd)))
    # the pole directions alone matter (a wrong V for the modal blocks fails here)
    y_pole = np.zeros(5 * n + 4)
    y_pole[4 * n:5 * n] = 1.0
    assert np.max(np.abs(np.einsum("zk,jky,y->zj", phi, V, y_pole))) > 1e-3


def test_pulse_data_carry_every_direction_including_the_feedthrough():
    """The stored pulse responses of the direction basis predict the simulated change of the pulse
    response under a small change of D (the basis' feedthrough), of B and of a pole, to first order."""
    problem = LimitProblem(load=1.0, pulses=("medium",)).digital(TS, max_sensitivity=2.5)
    mc, x = ModalController.from_ss(_two_state())
    n = mc.n
    basis, V = _directions(mc, x)
    data = prepare(problem, basis, nominal=mc.to_ss(x), compress="gram")
    pd = data.pulses[0]
    M = (V / data.scale[:, None, None]).reshape(4 * basis.size, -1)
    names = list(data.G.output_labels)
    iz = [names.index(sig) for sig in PEAK_SIGNALS]
    tau = tuple(float(v) for v in axle_delays(problem.params(), problem.v))
    t = np.arange(pd.n_fine) * pd.dt
    w = pulse_inputs(t, float(PULSES["medium"].q_max), float(PULSES["medium"].ld_over_v), tau)
    idx = np.rint(pd.t / pd.dt).astype(int)
    for j in (5 * n + 1, 5 * n + 3, n + 4 * 0 + 1, 4 * n):  # ΔD (2 channels), a ΔB, a pole
        y = np.zeros(5 * n + 4)
        h = 1e-3 * max(abs(x[j]), 1.0) if j >= 5 * n else 1e-4
        y[j] = h
        xp = x.copy()
        xp[:n] += y[4 * n:5 * n]
        xp[n:5 * n] += y[:4 * n]
        xp[5 * n:] += y[5 * n:]
        z0 = simulate_sampled_data(data.G, mc.to_ss(x), w, pd.substeps, delay_samples=1).y[idx][:, iz].T
        z1 = simulate_sampled_data(data.G, mc.to_ss(xp), w, pd.substeps, delay_samples=1).y[idx][:, iz].T
        assert np.allclose(z0, pd.z0, rtol=1e-6, atol=1e-9 * np.abs(pd.z0).max())
        dz_model = pd.Z @ (M @ y)
        dz = z1 - z0
        assert np.abs(dz).max() > 0
        assert np.abs(dz_model - dz).max() <= 0.02 * np.abs(dz).max()


def test_gram_compression_equals_qr_and_is_rank_revealing():
    rng = np.random.default_rng(0)
    M = rng.normal(size=(500, 12))
    m = rng.normal(size=500)
    x = rng.normal(size=12)
    for method in ("qr", "gram"):
        R, r, rest = _compress(M, m, 12, method)
        assert R.shape == (12, 12)
        assert math.isclose(np.linalg.norm(R @ x + r) ** 2 + rest**2, np.linalg.norm(M @ x + m) ** 2, rel_tol=1e-10)
    R, _r, _rest = _compress(M, m, 12, "qr")
    assert np.allclose(R, np.triu(R))  # Householder: upper triangular
    # two dependent pairs of columns (two real controller poles at the same radius make two pairs of
    # direction functions equal): the Gram factor drops those directions and keeps every value
    M[:, 3] = M[:, 2]
    M[:, 7] = -2.0 * M[:, 5]
    R, r, rest = _compress(M, m, 12, "gram")
    assert R.shape == (10, 12)
    for xx in (x, np.zeros(12), 1e3 * rng.normal(size=12)):
        assert math.isclose(np.linalg.norm(R @ xx + r) ** 2 + rest**2, np.linalg.norm(M @ xx + m) ** 2, rel_tol=1e-9)
    Rq, rq, restq = _compress(M, m, 12, "qr")  # QR keeps 12 rows (two of them ~0 in R) and the same values
    assert math.isclose(np.linalg.norm(Rq @ x + rq) ** 2 + restq**2, np.linalg.norm(M @ x + m) ** 2, rel_tol=1e-9)
    with pytest.raises(ParameterError, match="compress must be one of"):
        _compress(M, m, 12, "svd")


def test_response_cache_gives_the_same_data_and_belongs_to_one_problem():
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    cache = ResponseCache()
    for xx in (x, x * (1.0 + 1e-2)):  # a second controller: a grid refined at other loop poles
        basis, _V = _directions(mc, xx)
        Kx = mc.to_ss(xx)
        plain = prepare(problem, basis, nominal=Kx, compress="gram")
        cached = prepare(problem, basis, nominal=Kx, compress="gram", cache=cache, passive=plain.model.passive)
        assert np.array_equal(plain.omega, cached.omega)
        for a, b in zip(plain.cones, cached.cones):
            assert np.array_equal(a.R, b.R) and np.array_equal(a.r, b.r) and a.rest == b.rest
    with pytest.raises(ParameterError, match="one problem"):
        prepare(LimitProblem(load=0.0, pulses=("small",)).digital(TS, max_sensitivity=2.5), basis,
                nominal=Kx, compress="gram", cache=cache)


def _figs(comfort: float, violation: float) -> LoopFigures:
    return LoopFigures(comfort, 1.0, {"pulse_medium": violation, "sensitivity": -0.5})


def test_acceptance_keeps_a_feasible_iterate_feasible():
    pen = 30.0
    infeasible, feasible = _figs(0.85, 0.2), _figs(0.84, -1e-4)
    assert _accept(infeasible, _figs(0.90, 0.1), pen)  # merit 0.9 + 3 < 0.85 + 6
    assert not _accept(infeasible, _figs(0.80, 0.25), pen)  # more comfort, a worse merit: 0.8 + 7.5 > 0.85 + 6
    assert not _accept(infeasible, None, pen)  # an unstable candidate
    # once every bound holds: a slightly infeasible candidate is refused however much comfort it buys
    # (the merit would take it: 0.80 + 30 * 1e-4 < 0.84), a feasible one only with less comfort RMS
    assert _figs(0.80, 1e-4).merit(pen) < feasible.merit(pen)
    assert not _accept(feasible, _figs(0.80, 1e-4), pen)
    assert _accept(feasible, _figs(0.83, -1e-6), pen)
    assert _accept(feasible, _figs(0.83, 0.0), pen)
    assert not _accept(feasible, _figs(0.845, -0.1), pen)


def test_raised_pulse_margins_survive_a_rebuild():
    problem = LimitProblem(load=1.0, pulses=("small", "medium")).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    basis, _V = _directions(mc, x)
    data = prepare(problem, basis, nominal=K, compress="gram")
    pd = data.pulses[1]
    raised = (np.full(pd.upper.size, 0.01), np.zeros(pd.upper.size))
    out = _with_margins(data, {"medium": raised})
    mu, ml = out.pulses[1].margin_upper, out.pulses[1].margin_lower
    assert np.all(mu >= 0.01) and np.array_equal(ml, pd.margin_lower)  # the larger of the two, per side
    assert out.pulses[0] is data.pulses[0]  # the other pulse untouched
    assert _with_margins(data, {}) is data


def test_a_failed_check_raises_margins_and_refines_again(monkeypatch):
    """The stage's control flow around the independent check (its figures and the check mocked: the
    truck's own check is exercised by the slow mixed-default test)."""
    problem = LimitProblem(load=1.0, pulses=("small", "medium")).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    seen = []
    monkeypatch.setattr(refine_mod, "_figures", lambda data, mc, x, r, robust=(): _figs(0.9 - 0.01 * len(seen), -0.01))

    def fake_verify(data, Kc, value, tol, quantizers=None):
        seen.append(max(float(np.max(pd.margin_upper)) for pd in data.pulses))
        ok = len(seen) > 1
        ev = SimpleNamespace(passed_limits=ok, figures=[])  # the evaluation's verdict is what the stage reads
        return LimitVerification(True, -1.0, value, 0.0, 0.999 if ok else 1.004, "peak_defl_tire_rear_ext on medium",
                                 0.5, ok, tol, ev)

    def fake_tightened(data, ev):
        pd = data.pulses[1]
        new = dataclasses.replace(pd, margin_upper=np.full(pd.upper.size, 0.05))
        return dataclasses.replace(data, pulses=(data.pulses[0], new)), ["peak_defl_tire_rear_ext@medium: ..."]

    monkeypatch.setattr(refine_mod, "_verify", fake_verify)
    monkeypatch.setattr(refine_mod, "tightened", fake_tightened)
    res = refine_realized(K, problem, iterations=1, round_iterations=1, verify_rounds=2)
    assert [v.passed for v in res.verifications] == [False, True]
    assert res.verifications[0].tightened and not res.verifications[1].tightened
    assert res.verified is True
    assert len(res.steps) == 2  # one step per round
    assert seen[0] < 0.05 and seen[1] >= 0.05  # the second check saw data rebuilt with the raised margin
    res = refine_realized(K, problem, iterations=1, verify=False)
    assert res.verifications == () and res.verified is None


# ------------------------------------------------------------------------------ the stage
def test_refinement_never_worsens_its_merit_and_runs_stable_with_the_delay():
    problem = LimitProblem(load=1.0, pulses=("small", "medium")).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    res = refine_realized(K, problem, iterations=3, trust=0.3)
    assert res.final.merit(res.penalty) <= res.start.merit(res.penalty)
    assert any(s.accepted for s in res.steps) == res.improved
    Kr = res.controller
    assert Kr.nstates == K.nstates and Kr.dt == K.dt
    assert list(Kr.input_labels) == list(K.input_labels)
    # the independent path: the sampled-data loop with the one-sample delay is stable, and its comfort
    # agrees with the stage's exact model (the tuner's agreement, 0.3 %)
    noise = dict(zip(MEASUREMENTS, problem.noise))
    ev = evaluate(Kr, loads=(1.0,), v=problem.v, roads=(problem.road,), pulses=(), noise=noise,
                  noise_band=problem.noise_band, delay_samples=problem.delay_samples)
    comfort = ev.figure("rms_acc_cabin_w", load=1.0, road=problem.road).value
    assert comfort == pytest.approx(res.final.comfort, rel=3e-3)


def test_bad_settings_give_clear_errors():
    K = _two_state()
    digital = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    with pytest.raises(ParameterError, match="digital problem with a sensitivity bound"):
        refine_realized(K, LimitProblem(load=1.0))
    with pytest.raises(ParameterError, match="digital problem with a sensitivity bound"):
        refine_realized(K, LimitProblem(load=1.0).digital(TS, max_sensitivity=None))
    with pytest.raises(ParameterError, match="discrete at the problem's Ts"):
        refine_realized(tustin(control.ss([[-1.0]], [[0, 1.0, 0, 0]], [[1.0]], [[0, 0, 0, 0]]), 2 * TS), digital)
    with pytest.raises(ParameterError, match="iterations"):
        refine_realized(K, digital, iterations=-1)
    with pytest.raises(ParameterError, match="trust"):
        refine_realized(K, digital, trust=0.0)
    with pytest.raises(ParameterError, match="pole_radius"):
        refine_realized(K, digital, pole_radius=1.0)


def test_refine_config_and_problem():
    cfg = load_config("problems/default.yaml")
    assert cfg.design.refine.iterations > 0 and cfg.design.refine.max_sensitivity == 2.5
    assert cfg.evaluation.forms == ["discrete"]
    p = refine_problem(cfg, TS, max_sensitivity=2.5)
    assert p.sample_time == TS and p.max_sensitivity == 2.5 and p.load == 1.0 and p.delay_samples == 1
    assert load_config("problems/h2_default.yaml").design.refine.iterations == 0  # off unless configured
    # the default refines the LMI start (session 8: from the exact Riccati start with pull_poles and restore,
    # -20.6 % against -21.4 %); both options are off unless configured, and take booleans
    assert cfg.solver.method == "lmi" and not cfg.design.refine.pull_poles and not cfg.design.refine.restore
    on = load_config("problems/default.yaml", overrides={"solver": {"method": "auto"},
                                                         "design": {"refine": {"pull_poles": True, "restore": True}}})
    assert on.design.refine.pull_poles and on.design.refine.restore
    for bad, match in (({"iterations": -1}, "iterations"), ({"max_sensitivity": 1.0}, "max_sensitivity"),
                       ({"pole_radius": 1.0}, "pole_radius"), ({"bogus": 1}, "bogus"),
                       ({"pull_poles": "sometimes"}, "pull_poles"), ({"restore": [1]}, "restore")):
        with pytest.raises(ConfigError, match=match):
            load_config("problems/default.yaml", overrides={"design": {"refine": bad}})


def test_robust_loads_bound_the_other_loads_sensitivity_and_refuse_an_unstable_start():
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    res = refine_realized(_two_state(), problem, iterations=1, robust_loads=(0.0,), verify=False)
    v0 = res.start.violations["sensitivity_load0"]
    # its value is the exact sampled loop's input sensitivity at load 0, by the evaluation's model
    p0 = LimitProblem(load=0.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    basis, _V = _directions(mc, x)
    d0 = prepare(p0, basis, nominal=K, compress="gram", sensitivity_at_poles=True)
    # (the larger of the pole-refined grid and the certified L∞ norm of the loop)
    from synth.benchmark.limit import input_sensitivity_norm as _sensitivity_peak

    grid = float(np.max(np.abs(d0.sensitivity.s0)))
    assert v0 == pytest.approx(max(grid, _sensitivity_peak(K, d0.Gd)) / 2.5 - 1.0, rel=1e-9)
    assert (1.0 + v0) * 2.5 >= grid
    if res.steps and res.steps[0].figures is not None:
        assert "sensitivity_load0" in res.steps[0].figures.violations
    with pytest.raises(ParameterError, match="robust_loads"):
        refine_realized(_two_state(), problem, iterations=0, robust_loads=(1.5,))
    # the committed refined vertex schedule's knot at θ = 1 (designed at the loaded truck alone) is unstable
    # unloaded: refused as a start there
    import json
    from pathlib import Path

    from synth.realize.export import scheduled_controller_from_dict

    Kd = scheduled_controller_from_dict(json.loads((Path(__file__).resolve().parents[1] / "results" / "schedule" /
                                                    "vertices_refined" / "controller_scheduled.json").read_text())).at(1.0)
    pd = LimitProblem(load=1.0, pulses=("small",)).digital(float(Kd.dt), max_sensitivity=2.5)
    with pytest.raises(UnstableError, match="load 0"):
        refine_realized(Kd, pd, iterations=0, robust_loads=(0.0,))


def test_an_exceeded_stochastic_limit_lowers_its_sigma_bound():
    """A σ bound that is the passive truck's own carries no margin; when the evaluation finds its limit
    exceeded, the stage lowers that cone's bound by twice the verified excess plus 3e-4."""
    from synth.benchmark.refine import _sigma_tightened

    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    basis, _V = _directions(mc, x)
    data = prepare(problem, basis, nominal=K, compress="gram")
    cone = next(c for c in data.cones if c.name == "sigma_defl_tire_rear")
    scen = SimpleNamespace(road=problem.road, load=1.0)
    figs = [SimpleNamespace(name="prob_defl_tire_rear", passed=False, scenario=scen),
            SimpleNamespace(name="prob_defl_susp_rear", passed=True, scenario=scen)]
    ev = SimpleNamespace(figures=figs, figure=lambda name, **kw: SimpleNamespace(value=1.0001 * cone.bound))
    factors, changed = _sigma_tightened(data, ev, {})
    assert set(factors) == {"sigma_defl_tire_rear"} and len(changed) == 1
    assert factors["sigma_defl_tire_rear"] == pytest.approx(1.0 - (2e-4 + 3e-4), rel=1e-9)
    out = _with_margins(data, {}, factors)
    new = next(c for c in out.cones if c.name == "sigma_defl_tire_rear")
    assert new.bound == pytest.approx(cone.bound * factors["sigma_defl_tire_rear"], rel=1e-12)
    assert all(a.bound == b.bound for a, b in zip(data.cones, out.cones) if a.name != "sigma_defl_tire_rear")
    # compounding: a second excess multiplies the factor again
    again, _ = _sigma_tightened(data, ev, factors)
    assert again["sigma_defl_tire_rear"] == pytest.approx(factors["sigma_defl_tire_rear"] ** 2, rel=1e-9)


def test_pulse_shift_is_the_second_order_error_of_the_linear_model():
    """The correction is the candidate's true stored response less the linear prediction: O(|Δx|²) for a
    step in every parameter (poles, B, D), so doubling the step quadruples it (a wrong map from the
    step back to the basis coefficients would leave an O(|Δx|) error: a ratio near 2)."""
    from synth.benchmark.refine import _pulse_shift

    problem = LimitProblem(load=1.0, pulses=("medium",)).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    basis, V = _directions(mc, x)
    data = prepare(problem, basis, nominal=K, compress="gram")
    rng = np.random.default_rng(3)
    d = rng.normal(size=x.size) * np.maximum(np.abs(x), 1e-3) * 1e-3

    def size(h):
        xn = x + h * d
        bn, _ = _directions(mc, xn)
        new = prepare(problem, bn, nominal=mc.to_ss(xn), compress="gram", passive=data.model.passive)
        (up, down), = _pulse_shift(data, V, mc, x, xn, new)
        return float(np.max(up + down))

    s1, s2 = size(1.0), size(2.0)
    assert s1 > 0
    assert 3.0 < s2 / s1 < 5.0


def test_a_robust_point_is_the_interpolated_controller_and_its_linear_map_is_first_order_exact():
    """An interior load of a vertex schedule: the controller there is ``offset + weight · x``. Its figure
    is that controller's input-sensitivity peak at that load (checked against slycot's L∞ norm of the
    loop built here), and the map of :func:`_point_sensitivity` is the exact first-order change of its
    sensitivity in the refined controller's step: the residual of the linear prediction shrinks as the
    step squared (a map missing the weight, or built on the refined controller's directions instead of
    the point's, leaves an O(|Δx|) error: a ratio near 2)."""
    from synth.benchmark.limit.prepare import truck_plants
    from synth.benchmark.limit import input_sensitivity_norm as _sensitivity_peak
    from synth.benchmark.refine import RobustPoint, _apply_step, _point_sensitivity

    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    x_other = x * np.where(np.arange(x.size) < mc.n, 0.97, 1.3)  # a second knot: other poles and gains
    t = 0.6
    pt = RobustPoint(0.4, weight=t, offset=(1.0 - t) * x_other)
    res = refine_realized(K, problem, iterations=0, robust_points=[pt], verify=False)
    v = res.start.violations["sensitivity_load0.4"]
    pL = dataclasses.replace(problem, load=0.4)
    Gd = truck_plants(pL)[1]
    Kp = mc.to_ss(t * x + (1.0 - t) * x_other)
    peak = _sensitivity_peak(Kp, Gd)
    assert (1.0 + v) * 2.5 == pytest.approx(peak, rel=1e-3)
    assert (1.0 + v) * 2.5 >= peak * (1 - 1e-12)  # the larger of the refined grid and the L∞ norm
    # first-order exactness of the point's map in the step y = (ΔB, Δa, ΔD)
    basis, _V = _directions(mc, x)
    data = prepare(problem, basis, nominal=K, compress="gram", sensitivity_at_poles=True)
    sd, Mp = _point_sensitivity(pt, pL, Gd, mc, x, data)
    assert Mp is not None
    pts = np.exp(1j * sd.omega * TS)
    names = list(Gd.output_labels)
    Gyu = frequency_response(Gd, pts)[:, [names.index(m) for m in MEASUREMENTS], 3]
    rng = np.random.default_rng(5)
    y = rng.normal(size=Mp.shape[1]) * 1e-3
    y[4 * mc.n:5 * mc.n] *= 1e-1  # the pole parameters: a smaller step keeps them inside the circle

    def residual(h):
        xn = _apply_step(x, h * y, mc.n)
        Kz = mc.response(pt.params(xn)[None], pts)[0]
        s_true = 1.0 / (1.0 - np.einsum("zk,zk->z", Kz, Gyu))
        return float(np.max(np.abs(s_true - (sd.s0 + sd.M @ (Mp @ (h * y))))))

    r1, r2 = residual(1.0), residual(2.0)
    assert r1 > 0
    assert 3.0 < r2 / r1 < 5.0
    # bad points get clear errors
    with pytest.raises(ParameterError, match="weight"):
        RobustPoint(0.5, weight=0.0)
    with pytest.raises(ParameterError, match="load"):
        RobustPoint(1.2)
    with pytest.raises(ParameterError, match="offset has"):
        refine_realized(K, problem, iterations=0, robust_points=[RobustPoint(0.5, 0.5, np.zeros(3))])
    with pytest.raises(ParameterError, match="distinct"):
        refine_realized(K, problem, iterations=0, robust_loads=(0.5,), robust_points=[RobustPoint(0.5, 0.5, x)])


def test_the_cone_correction_is_second_order_in_the_step():
    """:func:`_cone_shift` is the true k·σ / noise-force value of the candidate less its linear prediction:
    O(|Δx|²), so doubling the step quadruples the largest one (a wrong map from the step to the basis
    coefficients would leave an O(|Δx|) error, a ratio near 2), and it is never negative."""
    from synth.benchmark.refine import _cone_shift

    problem = LimitProblem(load=1.0, pulses=()).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    basis, V = _directions(mc, x)
    data = prepare(problem, basis, nominal=K, compress="gram")
    rng = np.random.default_rng(4)
    d = rng.normal(size=x.size) * np.maximum(np.abs(x), 1e-3) * 1e-3

    def exact_error(h):
        xn = x + h * d
        bn, _ = _directions(mc, xn)
        new = prepare(problem, bn, nominal=mc.to_ss(xn), compress="gram", passive=data.model.passive)
        sh = _cone_shift(data, V, mc, x, xn, new)
        assert set(sh) == {c.name for c in data.cones[1:]} and min(sh.values()) >= 0.0
        N = data.basis.size
        xq = (V / data.scale[:, None, None]).reshape(4 * N, -1) @ refine_mod._step_of(x, xn, mc.n)
        x0 = np.zeros(4 * new.basis.size)
        return max(abs(cn.value(x0) - c.value(xq)) / c.bound for c, cn in zip(data.cones[1:], new.cones[1:]))

    e1, e2 = exact_error(1.0), exact_error(2.0)
    assert e1 > 0
    assert 3.0 < e2 / e1 < 5.0


def test_the_second_order_correction_restores_feasibility_from_an_infeasible_iterate(monkeypatch):
    """While restoring feasibility (the current iterate violates a bound), a step that lands just beyond a bound
    (+1e-5) is accepted by merit, but the corrected re-solve that holds every bound is taken instead when its
    merit is lower (the stage's control flow; the steps and figures mocked, the data real; the sensitivity
    bound above this controller's 2.79, which the stage also checks by the loop's norm)."""
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=4.0)
    K = _two_state()
    mc, x0 = ModalController.from_ss(K)
    calls = []

    def fake_step(data, V, mc_, x, rho, *, elastic=True, pulse_shift=None, cone_shift=None, **kw):
        calls.append(cone_shift is not None)
        return x + (2e-4 if cone_shift is not None else 1e-4) * np.abs(x0), 0.85, 0.0

    def fake_figures(data, mc_, x, r, robust=()):
        d = float(np.max(np.abs(x - x0) / np.maximum(np.abs(x0), 1e-300)))
        return _figs(0.9, 0.01) if d < 5e-5 else _figs(0.85, 1e-5) if d < 1.5e-4 else _figs(0.851, -1e-6)

    monkeypatch.setattr(refine_mod, "_step", fake_step)
    monkeypatch.setattr(refine_mod, "_figures", fake_figures)
    res = refine_realized(K, problem, iterations=1, verify=False)
    assert calls == [False, True]  # the step, then its correction with the cones (and pulses) moved
    st = res.steps[0]
    assert st.accepted and st.note == "second-order correction" and st.figures.violation <= 0.0
    assert res.final.violation <= 0.0 and res.final.comfort == pytest.approx(0.851)
    # with the correction off, the +1e-5 candidate is what the merit takes
    calls.clear()
    res = refine_realized(K, problem, iterations=1, verify=False, second_order=False)
    assert calls == [False] and res.final.violation == pytest.approx(1e-5)


# ------------------------------------------------------------------------------ a start beyond the pole bound
def test_pulled_poles_move_only_the_poles_beyond_the_radius_onto_it():
    A = np.block([[np.diag([1.0016, -0.3]), np.zeros((2, 2))], [np.zeros((2, 2)), np.array([[0.9, 0.6], [-0.6, 0.9]])]])
    rng = np.random.default_rng(3)
    K = control.ss(A, rng.normal(size=(4, 4)), rng.normal(size=(1, 4)), rng.normal(size=(1, 4)), TS,
                   inputs=list(MEASUREMENTS), outputs=["u"])
    mc, x = ModalController.from_ss(K)
    xp = refine_mod._pulled_poles(mc, x, 0.998)
    poles = np.linalg.eigvals(mc.to_ss(xp).A)
    # known answer: 1.0016 -> 0.998; 0.9 ± 0.6j (radius 1.0817) -> 0.998 at the same angle; -0.3 kept
    want = np.concatenate([[0.998, -0.3], 0.998 * np.exp(1j * np.array([1, -1]) * np.arctan2(0.6, 0.9))])
    assert np.allclose(np.sort_complex(poles), np.sort_complex(want), atol=1e-12)
    assert np.array_equal(xp[mc.n:], x[mc.n:])  # B and D (the residues) untouched
    assert np.array_equal(refine_mod._pulled_poles(mc, x, 1.2), x)  # nothing beyond: unchanged


def test_pull_poles_starts_from_the_pulled_controller_when_its_merit_is_lower():
    """The 2-state controller's slow pole (0.9704) against a bound of 0.95: pulled onto it before any step."""
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    r0 = float(np.max(np.abs(np.linalg.eigvals(K.A))))
    assert r0 > 0.95
    res = refine_realized(K, problem, iterations=0, verify=False, pole_radius=0.95, pull_poles=True)
    assert len(res.steps) == 1 and res.steps[0].note == "poles pulled in"
    s = res.steps[0]
    assert s.accepted == (s.figures.merit(res.penalty) < res.start.merit(res.penalty))
    assert s.accepted  # measured: the pole-radius excess (0.41 of 1 - 0.95) is most of the start's merit
    assert float(np.max(np.abs(np.linalg.eigvals(res.controller.A)))) == pytest.approx(0.95 - 1e-6, abs=1e-9)
    assert res.final.violations["pole_radius"] < 0.0 < res.start.violations["pole_radius"]
    assert res.final is s.figures
    off = refine_realized(K, problem, iterations=0, verify=False, pole_radius=0.95)
    assert off.steps == () and np.allclose(off.controller.A, K.A)  # default: the start as given


@pytest.mark.parametrize("restore, violation, hard_first", [(True, 0.01, True), (False, 0.01, False),
                                                             (True, 0.05, False), (True, -0.01, True)])
def test_restore_tries_the_step_that_holds_every_bound_first(monkeypatch, restore, violation, hard_first):
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    monkeypatch.setattr(refine_mod, "_figures", lambda data, mc, x, r, robust=(): _figs(0.9, violation))
    monkeypatch.setattr(refine_mod, "input_sensitivity_norm", lambda K, G: 1.0)  # the mocked figures decide
    calls, step = [], refine_mod._step

    def spy(*args, elastic, **kw):
        calls.append(elastic)
        return step(*args, elastic=elastic, **kw)

    monkeypatch.setattr(refine_mod, "_step", spy)
    refine_realized(_two_state(), problem, iterations=1, verify=False, restore=restore)
    assert calls and calls[0] is (not hard_first)



def test_the_elastic_penalty_grows_near_feasibility(monkeypatch):
    """After an accepted step with worst violation v in (0, 1e-2), the next steps run with the penalty
    ``30 · 1e-2 / v`` (capped at 1e4; mocked steps). A start near feasibility ramps it before the first step."""
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=4.0)
    K = _two_state()
    mc, x0 = ModalController.from_ss(K)
    seen, viol, start_v = [], {1: 1e-4, 2: 5e-5, 3: 5e-5}, [0.01]

    def fake_step(data, V, mc_, x, rho, *, elastic=True, penalty=None, **kw):
        seen.append(penalty)
        return x + 1e-4 * len(seen) * np.abs(x0), 0.85, 0.0

    def fake_figures(data, mc_, x, r, robust=()):
        k = int(round(float(np.max(np.abs(x - x0) / np.maximum(np.abs(x0), 1e-300))) / 1e-4))
        return _figs(0.9 - 0.01 * k, viol.get(k, 0.01) if k else start_v[0])

    monkeypatch.setattr(refine_mod, "_step", fake_step)
    monkeypatch.setattr(refine_mod, "_figures", fake_figures)
    res = refine_realized(K, problem, iterations=3, verify=False, second_order=False, penalty=30.0)
    assert seen[0] == 30.0
    assert seen[1] == pytest.approx(30.0 * 1e-2 / 1e-4)  # after the step at 1e-4
    assert seen[2] == pytest.approx(30.0 * 1e-2 / 5e-5)  # 6000: raised again, below the cap of 1e4
    assert res.penalty == pytest.approx(6000.0)
    seen.clear()
    start_v[0] = 1e-3  # a start near feasibility: ramped before the first step
    refine_realized(K, problem, iterations=1, verify=False, second_order=False, penalty=30.0)
    assert seen == [pytest.approx(300.0)]


def _medium_data_with_margins():
    """The 2-state controller's data on the medium pulse, every pulse margin raised to 1 % (so that the
    margins matter on the decay window too, where the bound is the decay fraction of the limit)."""
    problem = LimitProblem(load=1.0, pulses=("medium",)).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    basis, V = _directions(mc, x)
    data = prepare(problem, basis, nominal=K, compress="gram")
    S = data.pulses[0].upper.size
    data = _with_margins(data, {"medium": (np.full(S, 0.01), np.full(S, 0.01))})
    return data, mc, x, V


def test_the_figures_judge_a_pulse_by_the_rows_of_the_step():
    """The stage's figures and its steps hold the pulses to one rule (limit.solve._design_bounds): the worst
    row residual ``max(R y - r)`` of a step's linear model equals the figures' pulse violation at the
    linearly predicted responses, on the decay window too. (The figures once added the full margin there,
    ``(1 - f) μ`` stricter than the rows: measured, every restoring step of the θ = 0.75 knot then landed
    2e-4 beyond the figures and was refused.)"""
    from synth.benchmark.refine import _figures, _pulse_rows

    data, mc, x, V = _medium_data_with_margins()
    pd = data.pulses[0]
    assert np.any(pd.t >= pd.t_decay) and data.decay_fraction < 1.0  # the decay window is in the test
    N = data.basis.size
    M = (V / data.scale[:, None, None]).reshape(4 * N, -1)
    R, r = _pulse_rows(data, M)
    assert float(np.max(-r)) == pytest.approx(_figures(data, mc, x, 0.998).violations["pulse_medium"], abs=1e-12)
    rng = np.random.default_rng(11)
    for _ in range(3):
        y = rng.normal(size=M.shape[1]) * 1e-2
        moved = dataclasses.replace(data, pulses=(dataclasses.replace(pd, z0=pd.z0 + pd.Z @ (M @ y)),))
        fig = _figures(moved, mc, x, 0.998).violations["pulse_medium"]
        assert float(np.max(R @ y - r)) == pytest.approx(fig, abs=1e-12)
    # every sample on its upper design bound but one on the decay window, 1e-5 of its limit beyond it: the
    # worst violation is that sample's (the old rule: 1e-5 + (1 - f) μ = 9.5e-3)
    from synth.benchmark.limit.solve import _design_bounds

    hi, _lo = _design_bounds(pd, data.decay_fraction)
    z = hi.copy()
    k = int(np.flatnonzero(pd.t >= pd.t_decay)[0])
    z[0, k] += 1e-5 * abs(pd.upper[0])
    moved = dataclasses.replace(data, pulses=(dataclasses.replace(pd, z0=z),))
    assert _figures(moved, mc, x, 0.998).violations["pulse_medium"] == pytest.approx(1e-5, rel=1e-6)
    assert float(np.max(-_pulse_rows(moved, M)[1])) == pytest.approx(1e-5, rel=1e-6)


def test_a_step_holds_every_row_of_its_linear_model_not_only_the_cut_ones():
    """The cutting planes stop only when no stored pulse sample left out of the step's model exceeds its
    row by more than ``_CUT_TOL`` (it was 1e-4, and a knot's restoring steps converged to +3e-6 ... +5e-6
    beyond four pulse bounds that the model never saw). An invariant: every row holds to 1e-5 (the rows
    in the model to the solver's accuracy on this badly scaled step, measured 1.4e-6); this small case does
    not reproduce the 1e-4 defect itself (its steps never leave a row out by more than 1e-8)."""
    from synth.benchmark.refine import _pulse_rows, _step, _step_of

    data, mc, x, V = _medium_data_with_margins()
    N = data.basis.size
    M = (V / data.scale[:, None, None]).reshape(4 * N, -1)
    R, r = _pulse_rows(data, M)
    for trust in (0.05, 0.3):
        xn, _pred, slack = _step(data, V, mc, x, trust, penalty=1e4, pole_radius=0.998, solver_tol=1e-9)
        y = _step_of(x, xn, mc.n)
        assert float(np.max(R @ y - r)) <= slack + 1e-5


def test_the_sensitivity_grid_starts_at_dc_where_the_refined_default_peaks():
    """Provenance: the tuned default of session 8 (then results/default/tuned, kept as
    tests/data/tuned_default_session8_controller.json) has its certified
    input-sensitivity peak, 2.4586, at ω = 0 for both loads; the grid of the steps' sensitivity rows began
    at 0.1 rad/s, where |S| is 2.383, and saw at most 2.42, so every step that moved the DC peak past 2.5
    was refused by the certified norm with the model blind to it. The grid now starts at DC and its peak
    is the certified one."""
    import json
    from pathlib import Path

    from synth.benchmark.limit import input_sensitivity_norm, input_sensitivity_peak, sensitivity_grid
    from synth.benchmark.limit.prepare import truck_plants
    from synth.realize.export import controller_from_dict

    root = Path(__file__).resolve().parents[1]
    K = controller_from_dict(json.loads((root / "tests/data/tuned_default_session8_controller.json").read_text()))
    prob = LimitProblem(load=1.0).digital(float(K.dt), max_sensitivity=2.5)
    grid = sensitivity_grid(prob)
    assert grid[0] == 0.0 and np.all(np.diff(grid) > 0) and grid[-1] == pytest.approx(math.pi / float(K.dt))
    data = SimpleNamespace(problem=prob, Gd=truck_plants(prob)[1], G=None)
    peak, cert = input_sensitivity_peak(data, K), input_sensitivity_norm(K, data.Gd)
    assert cert <= 2.5
    assert peak == pytest.approx(cert, rel=1e-6)


# ------------------------------------------------------------------------------ limit_loads: every limit at further loads
def test_limit_loads_add_each_loads_own_figures_under_its_suffix():
    """With ``limit_loads=(0.0,)`` the figures hold the problem's own load's figures unchanged plus every figure of
    load 0 (but the pole radius, a property of the controller) named ``…@0``, each equal to what a one-load
    refinement at load 0 computes for the same controller and to ``_figures`` of load 0's own data (built here
    by an independent call of ``prepare``); the worst violation is over both loads, the comfort the own load's."""
    from synth.benchmark.limit import input_sensitivity_norm
    from synth.benchmark.refine import _figures

    problem = LimitProblem(load=1.0, pulses=("medium",)).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    both = refine_realized(K, problem, iterations=0, limit_loads=(0.0,), verify=False).start
    own = refine_realized(K, problem, iterations=0, verify=False).start
    p0 = dataclasses.replace(problem, load=0.0)
    at0 = refine_realized(K, p0, iterations=0, verify=False).start
    assert both.comfort == own.comfort and both.passive == own.passive
    assert {k: both.violations[k] for k in own.violations} == dict(own.violations)
    extra = {k for k in both.violations if k not in own.violations}
    assert extra == {f"{k}@0" for k in at0.violations if k != "pole_radius"}
    assert {"pulse_medium@0", "sensitivity@0", "sigma_defl_tire_rear@0", "noise_force_rms@0"} <= extra
    for k in at0.violations:
        if k != "pole_radius":
            assert both.violations[f"{k}@0"] == pytest.approx(at0.violations[k], rel=1e-12, abs=1e-15)
    assert both.violation == pytest.approx(max(own.violation, max(at0.violations.values())), abs=1e-15)
    # the independent path: load 0's own data around the same controller, with the same directions
    mc, x = ModalController.from_ss(K)
    basis, _V = _directions(mc, x)
    d0 = prepare(p0, basis, nominal=mc.to_ss(x), compress="gram", sensitivity_at_poles=True)
    f0 = _figures(d0, mc, x, 0.998).violations
    for k, val in f0.items():
        if k == "sensitivity":  # the larger of the grid's and the certified L∞ norm of the loop
            val = max(val, input_sensitivity_norm(mc.to_ss(x), d0.Gd) / 2.5 - 1.0)
        if k != "pole_radius":
            assert both.violations[f"{k}@0"] == pytest.approx(val, rel=1e-9, abs=1e-12)
    assert both.violations["pulse_medium@0"] != both.violations["pulse_medium"]  # two loads, two figures


def test_a_step_holds_the_rows_of_every_held_load():
    """The step's SOCP bounds the pulse rows of a held load's data as the problem's own: with load 0's medium-pulse
    margins raised to 10 % (so its rows bind), every row of load 0 holds at the step to the slack (the same
    invariant as the own load's rows above), and without ``limits`` the same step exceeds them (the test can fail)."""
    from synth.benchmark.refine import _pulse_rows, _step, _step_of

    problem = LimitProblem(load=1.0, pulses=("medium",)).digital(TS, max_sensitivity=4.0)
    K = _two_state()
    mc, x = ModalController.from_ss(K)
    basis, V = _directions(mc, x)
    d1 = prepare(problem, basis, nominal=K, compress="gram", sensitivity_at_poles=True)
    d0 = prepare(dataclasses.replace(problem, load=0.0), basis, nominal=K, compress="gram", sensitivity_at_poles=True)
    S = d0.pulses[0].upper.size
    d0 = _with_margins(d0, {"medium": (np.full(S, 0.1), np.full(S, 0.1))})
    M = (V / d1.scale[:, None, None]).reshape(4 * d1.basis.size, -1)
    R0, r0 = _pulse_rows(d0, M)
    assert float(np.max(-r0)) > 0.0  # load 0 starts beyond its raised design bounds
    kw = dict(penalty=1e4, pole_radius=0.998, solver_tol=1e-9)
    xn, _p, slack = _step(d1, V, mc, x, 0.3, limits=((d0, None, None),), **kw)
    assert float(np.max(R0 @ _step_of(x, xn, mc.n) - r0)) <= slack + 1e-5
    xa, _p, slack_a = _step(d1, V, mc, x, 0.3, **kw)
    assert float(np.max(R0 @ _step_of(x, xa, mc.n) - r0)) > slack_a + 1e-3


def test_a_failed_check_at_a_held_load_raises_that_loads_margins_only(monkeypatch):
    """The control flow around the independent checks with ``limit_loads`` (the figures and checks mocked, the
    data and steps real): the first round's check fails at load 0 only, so only load 0's pulse margin is raised
    (and survives the rebuild after the next, accepted step), the round does not pass, and the second round, where both
    loads pass, ends the stage; the round records keep one check per load."""
    problem = LimitProblem(load=1.0, pulses=("small", "medium")).digital(TS, max_sensitivity=2.5)
    K = _two_state()
    seen = []  # (load, largest pulse margin) per check
    calls = iter(range(1000))  # every candidate has less comfort than the last: every step is accepted
    monkeypatch.setattr(refine_mod, "_figures", lambda data, mc, x, r, robust=(): _figs(0.9 - 1e-3 * next(calls), -0.01))
    monkeypatch.setattr(refine_mod, "input_sensitivity_norm", lambda K, G: 1.0)  # the mocked figures decide

    def fake_verify(data, Kc, value, tol, quantizers=None):
        L = float(data.problem.load)
        seen.append((L, max(float(np.max(pd.margin_upper)) for pd in data.pulses)))
        ok = not (L == 0.0 and len(seen) <= 2)
        ev = SimpleNamespace(passed_limits=ok, figures=[])
        return LimitVerification(True, -1.0, value, 0.0, 0.999 if ok else 1.004, "peak_defl_tire_rear_ext on medium",
                                 0.5, ok, tol, ev)

    def fake_tightened(data, ev):
        pd = data.pulses[1]
        new = dataclasses.replace(pd, margin_upper=np.full(pd.upper.size, 0.05))
        return dataclasses.replace(data, pulses=(data.pulses[0], new)), ["peak_defl_tire_rear_ext@medium: ..."]

    monkeypatch.setattr(refine_mod, "_verify", fake_verify)
    monkeypatch.setattr(refine_mod, "tightened", fake_tightened)
    res = refine_realized(K, problem, iterations=1, round_iterations=1, verify_rounds=2, limit_loads=(0.0,))
    assert [L for L, _m in seen] == [1.0, 0.0, 1.0, 0.0]
    assert seen[0][1] < 0.05 and seen[1][1] < 0.05  # the default margins at both loads first
    assert seen[2][1] < 0.05 <= seen[3][1]  # then load 0's raised, load 1's not
    first, second = res.verifications
    assert not first.passed and second.passed and res.verified is True
    assert [c.load for c in first.loads] == [1.0, 0.0] and [c.passed for c in first.loads] == [True, False]
    assert first.loads[0].tightened == () and first.loads[1].tightened
    assert first.tightened == tuple(f"load 0: {c}" for c in first.loads[1].tightened)
    assert first.load is None and first.worst_peak_ratio == 1.004 and "load 0" in first.worst_peak
    assert not second.tightened and all(c.passed for c in second.loads)
    assert len(res.steps) == 2 and all(st.accepted for st in res.steps)  # the data were rebuilt after each step


def test_bad_limit_loads_give_clear_errors():
    K = _two_state()
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=2.5)
    for bad, match in (((1.5,), r"limit_loads\[0\] must be a load in \[0, 1\], got 1.5"),
                       ((0.5, float("nan")), r"limit_loads\[1\] must be a load in \[0, 1\], got nan"),
                       ((True,), r"limit_loads\[0\] must be a load"),
                       ((0.5, 0.5), r"limit_loads\[1\] = 0.5 is given twice"),
                       ((1.0,), r"limit_loads\[0\] = 1 is the problem's own load"),
                       (0.5, r"limit_loads must be a sequence")):
        with pytest.raises(ParameterError, match=match):
            refine_realized(K, problem, iterations=0, limit_loads=bad, verify=False)
    with pytest.raises(ParameterError, match=r"limit_loads\[0\] = 0 is also in robust_loads"):
        refine_realized(K, problem, iterations=0, limit_loads=(0.0,), robust_loads=(0.0,), verify=False)


def test_the_committed_robust_fixed_baseline_is_stable_within_the_sensitivity_bound_at_every_load():
    """Provenance: ``results/schedule/robust_fixed`` (session 9, docs/schedule.md "the robust fixed baseline"):
    ``synth tune problems/robust_baseline.yaml --optimizer refine --loads 1,0.75,0.5,0.25,0 --hold-limits``, twice
    from ``results/h2_default/tuned`` (70 steps), the evaluation of the second run holding every limit (power
    references apart) at the five loads. Recomputed here from the controller file, by the stage's own functions
    and not its figures: the sampled loop with the delay is stable, the certified |S| is within 2.5 (2.435 at
    θ = 0, 2.410 elsewhere, measured) and the pole radius within 0.998, at each load; and the record says what it
    claims (the five loads held by the stage's check, every limit held by the evaluation)."""
    import json
    from pathlib import Path

    from synth.benchmark.limit import input_sensitivity_norm
    from synth.benchmark.limit.prepare import truck_plants
    from synth.benchmark.limit.youla import _nominal_loop
    from synth.realize.export import controller_from_dict

    root = Path(__file__).resolve().parents[1] / "results" / "schedule" / "robust_fixed"
    K = controller_from_dict(json.loads((root / "controller_tuned.json").read_text()))
    assert K.nstates == 10 and float(K.dt) == pytest.approx(0.006)
    assert float(np.max(np.abs(np.linalg.eigvals(K.A)))) <= 0.998
    for L, want in ((1.0, 2.40997), (0.75, 2.40997), (0.5, 2.40997), (0.25, 2.40997), (0.0, 2.43499)):
        Gd = truck_plants(LimitProblem(load=L).digital(float(K.dt), max_sensitivity=2.5))[1]
        assert float(np.max(np.abs(np.linalg.eigvals(_nominal_loop(Gd, K)["A"])))) < 1.0
        s = input_sensitivity_norm(K, Gd)
        assert s <= 2.5 and s == pytest.approx(want, abs=1e-4)
    rec = json.loads((root / "tune.json").read_text())
    m = rec["method"]
    assert m["hold_limits"] is True and m["limit_loads"] == [0.75, 0.5, 0.25, 0.0] and m["design_load"] == 1.0
    assert m["checks"][-1]["passed"] and [c["load"] for c in m["checks"][-1]["loads"]] == [1.0, 0.75, 0.5, 0.25, 0.0]
    assert all(rec["evaluation"][L]["tuned"]["holds_limits_except_power_references"] for L in rec["evaluation"])
    assert sorted(float(L) for L in rec["evaluation"]) == [0.0, 0.25, 0.5, 0.75, 1.0]
