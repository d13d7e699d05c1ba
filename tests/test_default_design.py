"""The committed default design (results/default/, ``make run``) re-checked from its written files.

No design is run: the realized controller is read back from ``controller.json`` and evaluated again by the
pipeline's own evaluation (:func:`synth.benchmark.pipeline.evaluate_controllers`: exact sampled-data loop,
one-sample delay, 12-bit converters, every Table 2 pulse, both roads), and its input sensitivity is
computed on the sampled loop by a path of its own (the ZOH truck with the delay, a dense grid). What the
summary claims must be what the files give:

* the summary belongs to problems/default.yaml (its config hash);
* every figure of the evaluation (loaded and unloaded) equals the summary's, with the same verdict per limit;
* every loaded limit holds with no tolerance, the Table 7 power references apart (issue 13 item 3:
  "holds every loaded limit of the spec by itself, before any tuning"), and the comfort gain is at least
  18 % against the passive truck; the unloaded loop is stable (``design.refine.robust_loads``);
* realizable: n_c ≤ 14, Ts = Ts(n_c) of eq. 4, controller poles inside the radius 0.998 the refinement
  bounds, the sampled loop with the delay stable, its input-sensitivity peak ≤ 2.5.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from synth.benchmark.config import config_hash, load_config
from synth.benchmark.evaluate import MEASUREMENTS
from synth.benchmark.pipeline import evaluate_controllers
from synth.benchmark.spec import sample_time
from synth.benchmark.truck import truck_model
from synth.benchmark.limit import LimitProblem
from synth.lti.discretize import sampled_plant
from synth.lti.response import frequency_response
from synth.realize.export import controller_from_dict

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "results" / "default"


@pytest.fixture(scope="module")
def committed():
    cfg = load_config(ROOT / "problems" / "default.yaml")
    summary = json.loads((OUT / "summary.json").read_text())
    K = controller_from_dict(json.loads((OUT / "controller.json").read_text())["discrete"])
    return cfg, summary, K


def test_summary_belongs_to_the_shipped_problem(committed):
    cfg, summary, _K = committed
    assert summary["config_hash"] == config_hash(cfg)
    assert summary["refinement"] is not None and summary["refinement"]["verified"] is True


def test_loaded_limits_recomputed_from_the_written_controller(committed):
    cfg, summary, K = committed
    assert list(cfg.evaluation.loads) == [1.0, 0.0]
    ev = evaluate_controllers(cfg, {"discrete": K})
    assert not ev.instabilities  # stable unloaded too
    stored = {(f["load"], f["name"], f["road"], f["pulse"]): f for f in summary["evaluation"]["figures"]
              if f["form"] == "discrete"}
    seen = 0
    for form, f in ev.figures:
        key = (f.scenario.load, f.name, f.scenario.road, f.scenario.pulse)
        assert key in stored, key
        s = stored[key]
        assert f.value == pytest.approx(s["value"], rel=1e-9, abs=1e-12), key
        assert f.passed == s["passed"], key
        seen += 1
    assert seen == len(stored)
    # every loaded limit held, no tolerance, the Table 7 power references apart
    missed = [(f.name, f.scenario.pulse or f.scenario.road, f.value, f.limit) for _form, f in ev.figures
              if f.scenario.load == 1.0 and f.passed is False and f.kind != "power"]
    assert missed == []
    loaded = [e for _form, load, e in ev.evaluations if load == 1.0]
    assert len(loaded) == 1 and loaded[0].passed_limits
    comfort = next(f for _form, f in ev.figures if f.name == "rms_acc_cabin_w" and f.scenario.road == "minor"
                   and f.scenario.load == 1.0)
    assert comfort.value / comfort.passive_value <= 0.82  # at least 18 % better than passive


def _delayed_loop(G, K, Ts: float, z: np.ndarray):
    """The sampled loop with the one-sample delay by a path of its own (scipy's ZOH of the truck, the
    delay written out): x+ = Ad x + Bd u[k-1], and the sample at t_k is taken before the command of
    t_{k-1} takes effect, y[k] = Cd x + Dd u[k-2] (synth.lti.sampled's convention, checked in the test).
    Returns the closed-loop state matrix (state x, u[k-1], u[k-2], controller) and G_yu at the points `z`."""
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    iu = list(G.input_labels).index("u")
    Ad, Bd, Cd, Dd, _ = scipy.signal.cont2discrete((G.A, G.B[:, [iu]], G.C[iy], G.D[iy][:, [iu]]), Ts, method="zoh")
    nx, nk = Ad.shape[0], K.nstates
    Ak, Bk, Ck, Dk = (np.asarray(M) for M in (K.A, K.B, K.C, K.D))
    Acl = np.zeros((nx + 2 + nk, nx + 2 + nk))
    Acl[:nx, :nx], Acl[:nx, nx:nx + 1] = Ad, Bd
    Acl[nx, :nx], Acl[nx, nx + 1], Acl[nx, nx + 2:] = (Dk @ Cd)[0], (Dk @ Dd)[0, 0], Ck[0]
    Acl[nx + 1, nx] = 1.0
    Acl[nx + 2:, :nx], Acl[nx + 2:, nx + 1:nx + 2], Acl[nx + 2:, nx + 2:] = Bk @ Cd, Bk @ Dd, Ak
    Gz = np.stack([(Cd @ np.linalg.solve(zz * np.eye(nx) - Ad, Bd))[:, 0] / zz + Dd[:, 0] / zz**2 for zz in z])
    return Acl, Gz


def _loop_figures(cfg, K, z: np.ndarray, load: float):
    """At `load`: the truck, G_yu at the points `z`, the spectral radius of the sampled loop with the delay and
    the largest |1/(1 - K G_yu)| at `z`, by the path of :func:`_delayed_loop`."""
    G = truck_model(LimitProblem.from_config(cfg, load=load).params(), active=True)
    Acl, Gz = _delayed_loop(G, K, float(K.dt), z)
    S = 1.0 / (1.0 - np.einsum("nk,nk->n", frequency_response(K, z)[:, 0, :], Gz))
    return G, Gz, float(np.max(np.abs(np.linalg.eigvals(Acl)))), float(np.max(np.abs(S)))


def test_realizable_and_robust_to_the_delay(committed):
    cfg, summary, K = committed
    n = K.nstates
    assert n <= 14
    assert math.isclose(float(K.dt), sample_time(n), rel_tol=1e-12)
    assert np.max(np.abs(np.linalg.eigvals(K.A))) <= cfg.design.refine.pole_radius
    assert cfg.discretization.delay_samples == 1
    assert cfg.design.refine.robust_loads == [0.0]
    Ts = float(K.dt)
    w = np.geomspace(1e-2, math.pi / Ts, 4000)
    z = np.exp(1j * w * Ts)
    # loaded, and unloaded (design.refine.robust_loads keeps that loop stable with |S| <= 2.5)
    for load in (1.0, 0.0):
        G, Gz, radius, peak = _loop_figures(cfg, K, z, load)
        assert radius < 1.0, load
        if load == 1.0:  # the design's path agrees with this one
            Gd = sampled_plant(G, Ts, 1)
            iu = list(G.input_labels).index("u")
            gd = frequency_response(Gd, z[::400])[:, [list(Gd.output_labels).index(m) for m in MEASUREMENTS], iu]
            assert np.abs(gd - Gz[::400]).max() <= 1e-9 * np.abs(Gz).max()
        assert peak <= cfg.design.refine.max_sensitivity, load
    assert summary["delay_check"]["stable"] is True


def test_tuned_default_within_one_point_of_the_limit_recomputed_from_its_files():
    """results/default/tuned (`make tune`: `synth tune --optimizer refine` from the committed default,
    session 9): issue 13's "`synth tune` started from it must end within 1 point of the loaded continuous
    limit". The tuned controller is evaluated again (the pipeline's evaluation, loaded truck): its comfort
    and verdict equal tune.json's, every loaded limit holds (the Table 7 power references apart), and its
    improvement is within 1 point of the committed 20-pole limit (results/limit/default_load1); realizable
    (n_c ≤ 14 at Ts(n_c), poles inside 0.998) with the sampled loop stable and |S| ≤ 2.5 at both loads by the
    path of its own above."""
    cfg = load_config(ROOT / "problems" / "default.yaml")
    tuned = json.loads((OUT / "tuned" / "tune.json").read_text())
    assert tuned["controller_source"] == "results/default/controller.json"
    K = controller_from_dict(json.loads((OUT / "tuned" / "controller_tuned.json").read_text()))
    assert K.nstates <= 14 and math.isclose(float(K.dt), sample_time(K.nstates), rel_tol=1e-12)
    assert np.max(np.abs(np.linalg.eigvals(K.A))) <= 0.998
    one = cfg.model_copy(update={"evaluation": cfg.evaluation.model_copy(update={"loads": [1.0]})})
    ev = evaluate_controllers(one, {"tuned": K})
    (_f, _L, e), = ev.evaluations
    assert e.passed_limits
    comfort = e.figure("rms_acc_cabin_w", load=1.0, road="minor")
    rec = tuned["evaluation"]["1.0"]["tuned"]
    assert comfort.value == pytest.approx(rec["comfort"], rel=1e-9)
    assert rec["holds_limits_except_power_references"] is True
    limit = json.loads((ROOT / "results" / "limit" / "default_load1" / "limit.json").read_text())
    assert comfort.passive_value == pytest.approx(limit["passive"], rel=1e-9)
    gain, best = 1.0 - comfort.value / comfort.passive_value, 1.0 - limit["value"] / limit["passive"]
    assert best - gain <= 0.01, (gain, best)
    Ts = float(K.dt)
    z = np.exp(1j * np.concatenate([[0.0], np.geomspace(1e-2, math.pi / Ts, 4000)]) * Ts)
    for load in (1.0, 0.0):
        _G, _Gz, radius, peak = _loop_figures(cfg, K, z, load)
        assert radius < 1.0, load
        assert peak <= 2.5, load
