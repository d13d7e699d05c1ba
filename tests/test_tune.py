"""Tests of synth.benchmark.tune: fixed-order tuning of a realized controller against the spec.

The fast batched models of the tuner are checked against the independent paths they replace
(synth.benchmark.evaluate: frequency-domain RMS, sampled-data simulation, the sampled loop's poles); the
optimizer on a small case (one pulse, a 2-state controller) must improve a feasible start without
breaking a constraint, and its result must verify in the evaluation.
"""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest

from synth.benchmark.spec import sample_time
from synth.lti.discretize import tustin
from synth.benchmark.evaluate import MEASUREMENTS, evaluate, simulate_sampled_data
from synth.lti.response import frequency_response
from synth.exceptions import ParameterError, UnstableError
from synth.benchmark.limit import PEAK_SIGNALS, LimitProblem, nominal_controller
from synth.benchmark.tune import ModalController, _LoadModel, tune

TS = sample_time(10)  # 6 ms


def _damper(load: float = 1.0, gain: float = 0.4, omega_f: float = 100.0) -> control.StateSpace:
    p = LimitProblem(load=load).params()
    return tustin(nominal_controller(p, omega_f=omega_f, gain=gain), TS)


def _two_state(load: float = 1.0) -> control.StateSpace:
    """A 2-state stabilizing controller: the damper plus a slow filtered path on the rear accelerometer."""
    K = _damper(load)
    extra = tustin(control.ss([[-5.0]], [[0.0, 0.0, 0.0, 1.0]], [[-30.0]], [[0.0, 0.0, 0.0, 0.0]]), TS)
    S = control.parallel(K, extra)
    return control.ss(S.A, S.B, S.C, S.D, TS, inputs=list(MEASUREMENTS), outputs=["u"])


@pytest.fixture(scope="module")
def model():
    return _LoadModel(LimitProblem(load=1.0, pulses=("small", "medium")).digital(TS, max_sensitivity=None), 8.0, 1.5e-3)


# ------------------------------------------------------------------------------ modal form
def test_modal_form_reproduces_the_controller():
    rng = np.random.default_rng(3)
    A = np.diag([0.9, 0.5]) + 0.0
    A = np.block([[A, np.zeros((2, 2))], [np.zeros((2, 2)), np.array([[0.8, 0.3], [-0.3, 0.8]])]])
    T = rng.normal(size=(4, 4))
    K = control.ss(T @ A @ np.linalg.inv(T), rng.normal(size=(4, 4)), rng.normal(size=(1, 4)), rng.normal(size=(1, 4)),
                   TS, inputs=list(MEASUREMENTS), outputs=["u"])
    mc, x0 = ModalController.from_ss(K)
    assert sorted(mc.blocks) == [1, 1, 2] and mc.n_params == x0.size
    z = np.exp(1j * np.array([0.3, 10.0, 200.0, math.pi / TS]) * TS)
    ref = frequency_response(K, z)[:, 0, :]
    assert np.allclose(frequency_response(mc.to_ss(x0), z)[:, 0, :], ref, rtol=1e-10, atol=1e-12)
    assert np.allclose(mc.response(x0[None], z)[0], ref, rtol=1e-10, atol=1e-12)  # the closed form
    assert np.allclose(np.sort(mc.radii(mc.split(x0)[0])), np.sort([0.5, 0.9, math.hypot(0.8, 0.3)]))


def test_modal_form_bad_input():
    with pytest.raises(ParameterError, match="discrete"):
        ModalController.from_ss(control.ss([[-1.0]], [[1.0, 0, 0, 0]], [[1.0]], [[0.0, 0, 0, 0]]))
    with pytest.raises(ParameterError, match="defective"):
        ModalController.from_ss(control.ss([[0.5, 1.0], [0.0, 0.5]], np.ones((2, 4)), [[1.0, 0.0]], np.zeros((1, 4)), TS))


# ------------------------------------------------------------------------------ fast models = independent paths
def test_batched_stochastic_model_matches_the_evaluation(model):
    K = _two_state()
    mc, x0 = ModalController.from_ss(K)
    st = model.stochastic(mc.response(x0[None], model.z), mc.response(x0[None], model.z_s))
    p = model.problem
    ev = evaluate(K, loads=(1.0,), roads=("minor",), pulses=(), delay_samples=1,
                  noise=dict(zip(MEASUREMENTS, p.noise)), noise_band=p.noise_band)
    assert st["rms_acc_cabin_w"][0] == pytest.approx(ev.figure("rms_acc_cabin_w", load=1.0, road="minor").value, rel=3e-3)
    assert st["sigma_defl_susp_rear"][0] == pytest.approx(ev.figure("rms_defl_susp_rear", load=1.0, road="minor").value,
                                                          rel=3e-3)


def test_batched_pulse_model_matches_the_sampled_data_simulator(model):
    K = _two_state()
    mc, x0 = ModalController.from_ss(K)
    ratios = model.pulse_ratios(mc, np.vstack([x0, x0]), per_signal=True)
    assert np.allclose(ratios[0], ratios[1])  # the batch does not mix its members
    from synth.benchmark.road import PULSES, axle_delays, rounded_pulse

    p = model.problem
    tau_r, tau_t = axle_delays(p.params(), p.v)
    names = list(model.model.G.output_labels)
    iz = [names.index(s) for s in PEAK_SIGNALS]
    expect = []
    for pd, pm in zip(model.model.pulses, model.pulses):
        q = PULSES[pd.pulse]
        t = np.arange(pd.n_fine) * pd.dt
        w = np.stack([rounded_pulse(t - tau, q.q_max, q.ld_over_v) for tau in (0.0, tau_r, tau_t)], axis=1)
        z = simulate_sampled_data(model.model.G, K, w, pd.substeps, delay_samples=1).y[:, iz]
        expect.append(np.stack([(z / pm.upper).max(axis=0), (z / pm.lower).max(axis=0)], axis=1).ravel())
    assert np.allclose(ratios[0], np.concatenate(expect), rtol=1e-9, atol=1e-12)


def test_windowed_pulse_rows_are_the_peaks_of_each_time_window(model):
    """The design's pulse rows (per pulse, signal, side and PEAK_WINDOW window, the last one
    open-ended) against the sampled-data simulator's trajectory cut into the same windows; their max
    over the windows is the per-signal peak."""
    from synth.benchmark.road import PULSES, axle_delays, rounded_pulse
    from synth.benchmark.tune import PEAK_WINDOW

    K = _two_state()
    mc, x0 = ModalController.from_ss(K)
    W = model.n_windows
    rows = model.pulse_ratios(mc, x0[None], windows=True)[0].reshape(len(model.pulses), -1, 2, W)
    np.testing.assert_array_equal(rows.max(axis=3).ravel(), model.pulse_ratios(mc, x0[None], per_signal=True)[0])
    p = model.problem
    tau_r, tau_t = axle_delays(p.params(), p.v)
    names = list(model.model.G.output_labels)
    iz = [names.index(s) for s in PEAK_SIGNALS]
    spw = int(round(PEAK_WINDOW / TS))
    for pd, pm, r in zip(model.model.pulses, model.pulses, rows):
        q = PULSES[pd.pulse]
        t = np.arange(pd.n_fine) * pd.dt
        w = np.stack([rounded_pulse(t - tau, q.q_max, q.ld_over_v) for tau in (0.0, tau_r, tau_t)], axis=1)
        z = simulate_sampled_data(model.model.G, K, w, pd.substeps, delay_samples=1).y[:, iz]
        n = spw * pd.substeps  # fine steps per window
        for k in (0, 3, W - 1):
            seg = z[k * n:(k + 1) * n] if k < W - 1 else z[k * n:]
            np.testing.assert_allclose(r[:, 0, k], (seg / pm.upper).max(axis=0), rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(r[:, 1, k], (seg / pm.lower).max(axis=0), rtol=1e-9, atol=1e-12)


def test_spectral_radius_matches_the_evaluation_poles(model):
    from synth.benchmark.evaluate.controller import _as_controller
    from synth.benchmark.evaluate.models import _closed_loop_poles

    K = _two_state()
    rho = model.spectral_radius([K])[0]
    ctrl = _as_controller(K, noise=None, quantizers=None, delay_samples=1, noise_band=1.0)
    poles = _closed_loop_poles(model.problem.params(), ctrl)
    assert rho == pytest.approx(float(np.exp(np.max(poles.real) * TS)), rel=1e-9)


def test_tuner_designs_with_its_margin_and_judges_on_the_spec(model):
    """The design constraints are the spec's effective limits tightened by the limit's margins and
    TUNE_PEAK_MARGIN (larger than the optimizer's 1e-4 slack), but never beyond the passive truck's own
    peak on the design grid tightened by the same margin (a peak set before the first command acts is
    bit-identical under perturbation and gets its margin back in `values`; tightening past the passive
    peak made the loaded tuning infeasible on the tiny pulse); `spec=True` judges on the limits."""
    from synth.benchmark.tune import TUNE_PEAK_MARGIN

    assert TUNE_PEAK_MARGIN > 1e-4
    mc, x0 = ModalController.from_ss(_two_state())
    shape = (len(model.pulses), -1, 2)
    tight = model.pulse_ratios(mc, x0[None], per_signal=True)[0].reshape(shape)
    spec = model.pulse_ratios(mc, x0[None], per_signal=True, spec=True)[0].reshape(shape)
    for pd, t, s in zip(model.model.pulses, tight, spec):
        mu = np.zeros(t.shape[0]) if pd.margin_upper is None else np.asarray(pd.margin_upper)
        ml = np.zeros(t.shape[0]) if pd.margin_lower is None else np.asarray(pd.margin_lower)
        # the fixed tuner's default (passive_margin=False): the passive peak itself where it exceeds the
        # tightened limit
        assert not model.passive_margin
        up = np.maximum(pd.upper * (1 - mu) * (1 - TUNE_PEAK_MARGIN), pd.passive_upper)
        lo = np.minimum(pd.lower * (1 - ml) * (1 - TUNE_PEAK_MARGIN), pd.passive_lower)
        assert np.all(up <= pd.upper) and np.all(lo >= pd.lower)  # never looser than the spec
        np.testing.assert_allclose(t[:, 0], s[:, 0] * pd.upper / up, rtol=1e-12)
        np.testing.assert_allclose(t[:, 1], s[:, 1] * pd.lower / lo, rtol=1e-12)
    # the scheduled tuner's rule (passive_margin=True): the passive peak tightened by the same margin,
    # so a design limit is never the passive peak itself
    import copy

    m2 = copy.copy(model)
    m2.passive_margin = True
    for pd in model.model.pulses:
        pm = m2._pulse_road(pd)
        assert np.all(pm.upper <= pd.upper) and np.all(pm.lower >= pd.lower)
        assert np.all(pm.upper < np.maximum(pd.upper, pd.passive_upper))
        assert np.all(pm.lower > np.minimum(pd.lower, pd.passive_lower))


# ------------------------------------------------------------------------------ the tuner
@pytest.fixture(scope="module")
def tuned():
    problem = LimitProblem(load=1.0, pulses=("small",)).digital(TS, max_sensitivity=None)
    return tune(_two_state(), [problem], max_iter=30, max_sensitivity=4.0)


def _violation(cons: dict, which: int) -> float:
    worst = 0.0
    for name, vals in cons.items():
        v, bound = vals[which], vals[2]
        worst = max(worst, v / bound - 1.0)
    return worst


def test_tuning_never_returns_worse_than_its_start(tuned):
    """The start (a low-gain damper) violates the small pulse (1.26 x) and two 3σ bounds; the
    tuner returns its best iterate: the best feasible one, else the least violation, so never worse
    than the start (measured: the trust-region tuner is feasible after 24 of the 30 iterations)."""
    (L,) = tuned.loads
    cons = tuned.constraints[L]
    before, after = _violation(cons, 0), _violation(cons, 1)
    assert before > 0.2  # an infeasible start
    assert after <= before
    assert after < 0.5 * before  # and 30 iterations do reduce it
    assert tuned.controller.nstates == 2 and float(tuned.controller.dt) == pytest.approx(TS)
    assert len(tuned.history) >= 1 and tuned.seconds > 0


def test_tuned_controller_verifies_in_the_evaluation(tuned):
    (L,) = tuned.loads
    ev = evaluate(tuned.controller, loads=(L,), roads=("minor",), pulses=("small",), delay_samples=1,
                  noise=dict(zip(MEASUREMENTS, LimitProblem().digital(TS).noise)), noise_band=math.pi / TS)
    c = ev.figure("rms_acc_cabin_w", load=L, road="minor").value
    assert c == pytest.approx(tuned.comfort[L][1], rel=3e-3)
    for side in ("ext", "comp"):
        for s in ("defl_susp_rear", "defl_tire_rear", "defl_tire_trailer"):
            f = ev.figure(f"peak_{s}_{side}", load=L, pulse="small")
            assert f.margin >= -1e-3, f.name


def test_tune_bad_input():
    K = _two_state()
    with pytest.raises(ParameterError, match="at least one"):
        tune(K, [])
    with pytest.raises(ParameterError, match="digital"):
        tune(K, [LimitProblem(pulses=("small",))])
    with pytest.raises(ParameterError, match="max_sensitivity"):
        tune(K, [LimitProblem(pulses=("small",)).digital(TS)], max_sensitivity=0.5)
    D = _damper()
    unstable = control.ss(D.A, D.B, -np.asarray(D.C), -np.asarray(D.D), TS)  # negative damping
    with pytest.raises(UnstableError, match="does not stabilize"):
        tune(unstable, [LimitProblem(pulses=("small",)).digital(TS)])


def test_cli_tune_end_to_end(tmp_path):
    from typer.testing import CliRunner

    from synth.cli import _register, app
    from synth.realize.export import controller_to_dict

    _register()
    ctrl = tmp_path / "controller.json"
    ctrl.write_text(json.dumps({"discrete": controller_to_dict(_two_state())}))
    r = CliRunner().invoke(app, ["tune", "problems/fast.yaml", "--controller", str(ctrl), "--loads", "1",
                                 "--max-iter", "2", "--out", str(tmp_path / "out")])
    assert r.exit_code in (0, 4), r.output
    out = json.loads((tmp_path / "out" / "tune.json").read_text())
    assert out["order"] == 2 and out["loads"] == [1.0] and "1.0" in out["evaluation"]
    assert (tmp_path / "out" / "controller_tuned.json").exists() and (tmp_path / "out" / "synth_ctrl.c").exists()
    bad = CliRunner().invoke(app, ["tune", "problems/fast.yaml", "--controller", str(tmp_path / "none.json")])
    text = "".join(ch for ch in bad.output if ch.isalnum())  # rich boxes wrap long paths
    assert bad.exit_code == 1 and "nosuchfile" in text and "none" in text


def test_cli_summary_per_load_layout():
    """The tune summary's per-load table (one helper for the fixed and the scheduled tune): passive
    comfort in every form's entry, or once per load; instabilities recorded by form."""
    from types import SimpleNamespace as N

    from synth.cli.tune import _per_load

    fig = N(value=0.8, passive_value=1.0, improvement=-0.2)
    e = N(figure=lambda *a, **k: fig, passed_limits=True, passed=False,
          failures=[N(name="peak_x", scenario=N(pulse="tiny", road=None))])
    ev = N(evaluations=[("discrete", 1.0, e)], instabilities=[("discrete", 0.0, "diverged")])
    fixed = _per_load(ev, "minor", passive_per_load=False)
    assert fixed["1.0"]["discrete"] == {"comfort": 0.8, "passive": 1.0, "improvement": -0.2,
                                        "holds_limits_except_power_references": True,
                                        "holds_every_limit": False, "failed": ["peak_x@tiny"]}
    sched = _per_load(ev, "minor", passive_per_load=True)
    assert sched["1.0"]["passive"] == 1.0 and "passive" not in sched["1.0"]["discrete"]
    assert fixed["0.0"] == sched["0.0"] == {"discrete": {"unstable": "diverged"}}


def test_cli_start_schedule_needs_a_schedule_and_a_readable_file(tmp_path):
    """--start-schedule on a config without a schedule: section is a usage error (exit 2) before any
    work; an unreadable schedule file is one clear error line (exit 1)."""
    from typer.testing import CliRunner

    from synth.cli import _register, app
    from synth.realize.export import controller_to_dict

    _register()
    runner = CliRunner()
    bad = tmp_path / "sched.json"
    bad.write_text("{}")
    r = runner.invoke(app, ["tune", "problems/default.yaml", "--controller", str(tmp_path / "none.json"),
                            "--start-schedule", str(bad)])
    assert r.exit_code == 2 and "schedule" in r.output
    K = tmp_path / "K.json"
    K.write_text(json.dumps(controller_to_dict(_two_state())))
    r = runner.invoke(app, ["tune", "problems/scheduled.yaml", "--controller", str(K), "--start-schedule", str(bad),
                            "--out", str(tmp_path / "out")])
    assert r.exit_code == 1 and "--start-schedule" in r.output


def test_progress_filter_passes_every_tenth_iteration_and_every_other_line():
    from synth.cli.tune import _every_tenth

    seen = []
    f = _every_tenth(seen.append)
    for m in ["iteration 9: objective 1", "iteration 10: objective 1", "iteration 11: objective 1",
              "vertex theta = 0.5: tuning the knot at its own load", "theta 0.5: iteration 20: objective 1",
              "theta 0.5: iteration 21: objective 1", "theta 0.5: step 3: trust 0.1"]:
        f(m)
    assert seen == ["iteration 10: objective 1", "vertex theta = 0.5: tuning the knot at its own load",
                    "theta 0.5: iteration 20: objective 1", "theta 0.5: step 3: trust 0.1"]


def test_hold_limits_passes_the_other_loads_as_limit_loads(monkeypatch):
    """``--hold-limits``: the loads after the first go to ``refine_realized`` as ``limit_loads`` (not
    ``robust_loads``), and the summary's method records it with the round checks per load (the stage mocked)."""
    from types import SimpleNamespace

    import synth.benchmark.refine as refine_mod
    from synth.benchmark.config import load_config
    from synth.benchmark.refine import LoopFigures, RefineVerification
    from synth.cli.tune import _refine_fixed

    cfg = load_config("problems/fast.yaml")
    problems = [LimitProblem.from_config(cfg, load=L).digital(TS, max_sensitivity=None) for L in (1.0, 0.5, 0.0)]
    seen = {}
    figs = LoopFigures(0.9, 1.0, {"pulse_medium": -0.1, "pulse_medium@0.5": -0.2, "pulse_medium@0": -0.3})
    checks = (RefineVerification(3, 0.99, "x", 0.5, True, load=None,
                                 loads=(RefineVerification(3, 0.99, "x", 0.5, True, load=1.0),)),)

    def fake(K, problem, **kw):
        seen.update(kw, load=problem.load, max_sensitivity=problem.max_sensitivity)
        return SimpleNamespace(controller=K, start=figs, final=figs, steps=(), verified=True, seconds=1.0,
                               verifications=checks)

    monkeypatch.setattr(refine_mod, "refine_realized", fake)
    K = _two_state()
    for hold in (True, False):
        res = _refine_fixed(K, problems, cfg, max_iter=2, max_sensitivity=2.5, max_seconds=None, progress=None,
                            hold_limits=hold)
        assert seen["load"] == 1.0 and seen["max_sensitivity"] == 2.5
        assert (seen["limit_loads"], seen["robust_loads"]) == (((0.5, 0.0), ()) if hold else ((), (0.5, 0.0)))
        assert res.optimizer["hold_limits"] is hold
        assert res.optimizer["limit_loads"] == ([0.5, 0.0] if hold else [])
        assert res.optimizer["robust_loads"] == ([] if hold else [0.5, 0.0])
        assert res.optimizer["checks"][0]["loads"][0]["load"] == 1.0
        assert set(res.constraints[1.0]) == set(figs.violations)  # every load's figures, by their suffixes


def test_cli_tune_bad_loads_and_hold_limits_give_clear_errors(tmp_path):
    from typer.testing import CliRunner

    from synth.cli import _register, app
    from synth.realize.export import controller_to_dict

    _register()
    ctrl = tmp_path / "controller.json"
    ctrl.write_text(json.dumps({"discrete": controller_to_dict(_two_state())}))
    base = ["tune", "problems/fast.yaml", "--controller", str(ctrl), "--out", str(tmp_path / "out")]
    for extra, words in ((["--loads", "1,0.5,1", "--optimizer", "refine", "--hold-limits"], ["--loads", "each load once", "1"]),
                         (["--loads", "1,1.5", "--optimizer", "refine", "--hold-limits"], ["--loads", "[0, 1]", "1.5"]),
                         (["--loads", "1,0", "--hold-limits"], ["--hold-limits", "--optimizer refine", "slsqp"])):
        r = CliRunner().invoke(app, base + extra)
        assert r.exit_code == 2, r.output
        out = " ".join(r.output.split())
        for w in words:
            assert w in out, (w, r.output)
    assert not (tmp_path / "out").exists()


def test_cli_tune_with_the_refinement_stage(tmp_path):
    """``--optimizer refine``: one fixed controller refined at the first load with the others as robust loads;
    the summary records it, its design-model comfort is never worse than the start's, and the evaluation runs.
    On a schedule it is a usage error, and a bad optimizer name lists refine."""
    from typer.testing import CliRunner

    from synth.cli import _register, app
    from synth.realize.export import controller_to_dict

    _register()
    ctrl = tmp_path / "controller.json"
    ctrl.write_text(json.dumps({"discrete": controller_to_dict(_two_state())}))
    r = CliRunner().invoke(app, ["tune", "problems/fast.yaml", "--controller", str(ctrl), "--loads", "1,0",
                                 "--optimizer", "refine", "--max-iter", "1", "--out", str(tmp_path / "out")])
    assert r.exit_code in (0, 3, 4), r.output
    out = json.loads((tmp_path / "out" / "tune.json").read_text())
    assert out["method"]["optimizer"].startswith("refine") and out["method"]["robust_loads"] == [0.0]
    c0, c1 = out["design_model"]["1.0"]["comfort"]
    assert c1 <= c0
    r = CliRunner().invoke(app, ["tune", "problems/scheduled_refine.yaml", "--controller", str(ctrl),
                                 "--optimizer", "refine"])
    assert r.exit_code == 2 and "schedule" in r.output
    r = CliRunner().invoke(app, ["tune", "problems/fast.yaml", "--controller", str(ctrl), "--optimizer", "bogus"])
    assert r.exit_code == 2 and "refine" in r.output
