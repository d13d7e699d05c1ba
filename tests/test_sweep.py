"""Tests of synth.benchmark.sweep and ``synth sweep``: expansion, monotone fronts, failures, resume, Dask.

The sweeps run on the small problem of :mod:`sweep_toy` (SGC 1997 Example 7, H2 optimum
7.748, H∞ optimum 9.51, renamed to truck signal names) through its runner
``sweep_toy:toy_point``, so each point takes a few tens of milliseconds.
"""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import yaml

from synth.benchmark.config import config_hash, load_config, parse_config
from synth.exceptions import ConfigError, ParameterError
from synth.synthesis.objectives import H2, Hinf
from synth.study.pareto import dominates
from synth.benchmark.sweep import (
    PointRecord,
    execute_point,
    expand_sweep,
    front_names,
    load_records,
    point_config,
    run_sweep,
    structure_key,
)

import sweep_toy

ROOT = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent
TOY = TESTS / "data" / "toy_sweep.yaml"
RUNNER = "sweep_toy:toy_point"
SYNTH = [sys.executable, "-m", "synth"]  # the CLI of this tree (PYTHONPATH), whatever venv runs the tests


def toy_data(**sweep) -> dict:
    data = yaml.safe_load(TOY.read_text())
    if sweep:
        data["sweep"] = {**data["sweep"], **sweep}
    return data


def toy_cfg(**sweep):
    return parse_config(toy_data(**sweep))


@contextmanager
def time_limit(seconds: int):
    """Bound a test in time (SIGALRM; the tests run on Unix)."""
    def boom(signum, frame):
        raise TimeoutError(f"test exceeded {seconds} s")

    old = signal.signal(signal.SIGALRM, boom)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


# ------------------------------------------------------------------------------ expansion
def test_grid_and_zip_expansion():
    data = toy_data()
    data["sweep"] = {"axes": [{"target": "hinf.bound", "values": [12, 20, 30]},
                              {"target": "h2.weight", "values": [1.0, 2.0]}]}
    pts = expand_sweep(parse_config(data))
    assert len(pts) == 6
    assert [p.params for p in pts[:2]] == [{"hinf.bound": 12.0, "h2.weight": 1.0},
                                          {"hinf.bound": 12.0, "h2.weight": 2.0}]  # last axis fastest
    assert len({p.key for p in pts}) == 6
    p = pts[3]
    assert p.config.sweep is None
    assert p.config.objectives[1].bound == 20.0 and p.config.objectives[0].weight == 2.0
    assert p.key == config_hash(p.config)
    data["sweep"]["mode"] = "zip"
    data["sweep"]["axes"][1]["values"] = [1.0, 2.0, 3.0]
    zp = expand_sweep(parse_config(data))
    assert [q.params for q in zp] == [{"hinf.bound": b, "h2.weight": w} for b, w in ((12, 1), (20, 2), (30, 3))]


def test_point_key_is_the_hash_of_the_resolved_single_design(tmp_path):
    # the point's key equals the hash of the same design written as an ordinary problem file
    pts = expand_sweep(toy_cfg())
    single = toy_data()
    del single["sweep"]
    single["objectives"][1]["bound"] = 15.0
    f = tmp_path / "single.yaml"
    f.write_text(yaml.safe_dump(single))
    assert pts[1].params == {"hinf.bound": 15.0}
    assert pts[1].key == config_hash(load_config(f))
    # a duplicated value resolves to the same point, kept once
    assert len(expand_sweep(toy_cfg(axes=[{"target": "hinf.bound", "values": [15, 15.0, 20]}]))) == 2


def test_structure_key_ignores_swept_values_only():
    pts = expand_sweep(toy_cfg())
    assert len({structure_key(p.config) for p in pts}) == 1
    other = toy_data()
    other["objectives"][1]["z"] = ["defl_susp_rear"]
    assert structure_key(parse_config(other)) != structure_key(pts[0].config)
    nobound = toy_data()
    del nobound["objectives"][1]["bound"]
    nobound["objectives"][1]["weight"] = 0.1
    assert structure_key(parse_config(nobound)) != structure_key(pts[0].config)  # a bound appears/disappears


def test_front_names_default_and_explicit():
    assert front_names(toy_cfg()) == ("h2", "hinf")
    assert front_names(toy_cfg(front=[])) == ("hinf", "h2")  # swept objectives, then the weighted ones


@pytest.mark.parametrize(
    ("sweep", "match"),
    [
        ({"axes": [{"target": "nosuch.bound", "values": [1.0]}]}, "names no objective"),
        ({"axes": [{"target": "hinf.gain", "values": [1.0]}]}, "'<objective name>.weight' or"),
        ({"axes": [{"target": "hinf.bound", "values": []}]}, r"sweep\.axes\[0\]\.values"),
        ({"axes": []}, r"sweep\.axes"),
        ({"axes": [{"target": "hinf.bound", "values": [-1.0]}]}, "a bound must be > 0"),
        ({"axes": [{"target": "h2.weight", "values": [-0.5]}]}, "a weight must be >= 0"),
        ({"axes": [{"target": "hinf.bound", "values": [1.0]}, {"target": "hinf.bound", "values": [2.0]}]},
         "repeated"),
        ({"axes": [{"target": "hinf.bound", "values": [10, 20]}, {"target": "h2.weight", "values": [1.0]}],
          "mode": "zip"}, "equal length"),
        ({"axes": [{"target": "hinf.bound", "values": [10]}], "front": ["h2", "nope"]}, "unknown objective"),
    ],
)
def test_bad_sweep_sections_are_clear_errors(sweep, match):
    data = toy_data()
    data["sweep"] = sweep
    with pytest.raises(ConfigError, match=match):
        expand_sweep(parse_config(data))


def test_point_config_rejects_pole_targets_and_bad_values():
    data = toy_data()
    data["objectives"].append({"name": "fast", "kind": "poles", "radius": 100.0})
    cfg = parse_config(data)
    with pytest.raises(ConfigError, match="pole region"):
        point_config(cfg, {"fast.bound": 1.0})
    with pytest.raises(ConfigError, match="must be finite"):
        point_config(cfg, {"hinf.bound": math.inf})
    with pytest.raises(ConfigError, match="names no objective"):
        point_config(cfg, {"other.weight": 1.0})


def test_cli_bad_input_exit_code_and_message(tmp_path):
    bad = toy_data()
    bad["sweep"]["axes"][0]["target"] = "hinfx.bound"
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(bad))
    p = subprocess.run([*SYNTH, "sweep", str(f), "--out", str(tmp_path / "o"), "--runner", RUNNER, "-j", "1"],
                       capture_output=True, text=True, cwd=ROOT, env=_env(), timeout=120)
    assert p.returncode == 1
    err = " ".join(p.stderr.split())
    assert "hinfx.bound" in err and "names no objective" in err
    nosweep = toy_data()
    del nosweep["sweep"]
    f.write_text(yaml.safe_dump(nosweep))
    p = subprocess.run([*SYNTH, "sweep", str(f), "--runner", RUNNER], capture_output=True, text=True, cwd=ROOT,
                       env=_env(), timeout=120)
    assert p.returncode == 1 and "no 'sweep:' section" in " ".join(p.stderr.split())


# ------------------------------------------------------------------------------ theory on a small LMI problem
def test_tighter_bound_never_improves_the_cost_and_reuse_matches_rebuild():
    """ε-constraint on SGC Example 7: min H2 s.t. H∞ ≤ b. The LMI optimum is nonincreasing in b
    (a looser bound enlarges the feasible set), bounded below by the unconstrained H2 LMI optimum,
    and a re-solved compiled problem gives the optimum of a freshly built one."""
    from synth.synthesis.lmi import SynthesisProblem

    P = sweep_toy.toy_plant()
    z2, zi = ["comfort", "pitch", "trailer"], ["defl_susp_rear", "force"]
    prob = SynthesisProblem(P, [H2(z=z2, weight=1.0), Hinf(z=zi, bound=100.0)])
    bounds = [10.0, 11.0, 13.0, 16.0, 25.0, 60.0]
    opt = [prob.solve(bounds=[None, b], backoff=0.0).diagnostics.optimum for b in bounds]
    assert all(a >= b - 1e-6 * abs(b) for a, b in zip(opt, opt[1:])), opt
    assert opt[0] > opt[-1] * 1.2  # the bound really binds at the tight end
    # a pure H2 problem's cost is the squared norm (exact shared-Gramian form): compare norms
    free = SynthesisProblem(P, [H2(z=z2, weight=1.0)]).solve(backoff=0.0).objectives[0].bound
    assert free <= opt[-1] * (1 + 1e-6)
    fresh = SynthesisProblem(P, [H2(z=z2, weight=1.0), Hinf(z=zi, bound=13.0)]).solve(backoff=0.0)
    assert fresh.diagnostics.optimum == pytest.approx(opt[2], rel=1e-5)
    # the verified norms respect the (swept) bound
    r = prob.solve(bounds=[None, 13.0], backoff=0.0)
    assert r.objectives[1].verified <= 13.0 * (1 + 2e-3)


# ------------------------------------------------------------------------------ running sweeps
def _env(**extra) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(TESTS), str(ROOT), env.get("PYTHONPATH", "")])
    env.update(extra)
    return env


def _assert_front_is_nondominated(res):
    ok = [(i, r) for i, r in enumerate(res.records) if r.status == "ok"]
    vals = {i: [r.objectives[n] for n in res.front] for i, r in ok}
    for i, r in ok:
        dominated = any(dominates(vals[j], vals[i]) for j, _ in ok if j != i)
        assert res.nondominated[i] == (not dominated)
    for i, r in enumerate(res.records):
        if r.status != "ok":
            assert not res.nondominated[i]


def test_sweep_serial_with_an_infeasible_point(tmp_path):
    # 3.0 < H∞ optimum 9.51 (SGC 1997): infeasible, recorded, and the sweep goes on
    cfg = toy_cfg(axes=[{"target": "hinf.bound", "values": [3.0, 12.0, 15.0, 20.0, 30.0]}])
    res = run_sweep(cfg, tmp_path, workers=1, runner=RUNNER)
    st = [r.status for r in res.records]
    assert st == ["infeasible", "ok", "ok", "ok", "ok"]
    bad = res.records[0]
    assert "infeasible" in bad.reason.lower() and not bad.passed and bad.objectives == {}
    ok = res.records[1:]
    lmi = [r.bounds["h2"] for r in ok]
    assert all(a >= b - 1e-6 * b for a, b in zip(lmi, lmi[1:]))      # monotone in the bound
    assert all(r.objectives["hinf"] <= r.params["hinf.bound"] * 1.002 for r in ok)
    assert all(r.objectives["h2"] >= 7.748 * 0.999 for r in ok)       # above the H2 optimum (SGC 1997)
    assert sum(r.reused for r in ok) >= len(ok) - 1                   # one compile, then re-solves
    _assert_front_is_nondominated(res)
    assert res.nondominated == (False, True, True, True, True)
    # files: records, per-point folders, front.csv / front.json / pareto.png
    for p in res.points:
        assert (tmp_path / "points" / f"{p.key}.json").is_file()
    assert (tmp_path / "points" / res.points[1].key / "summary.json").is_file()
    rows = list(csv.DictReader((tmp_path / "front.csv").open()))
    assert [r["status"] for r in rows] == st
    assert [r["nondominated"] for r in rows] == ["False", "True", "True", "True", "True"]
    assert float(rows[2]["hinf.bound"]) == 15.0 and float(rows[2]["h2"]) == ok[1].objectives["h2"]
    doc = json.loads((tmp_path / "front.json").read_text())
    assert doc["front"] == ["h2", "hinf"] and doc["n_ok"] == 4 and doc["n_nondominated"] == 4
    assert doc["points"][0]["status"] == "infeasible" and doc["points"][2]["figures"]
    assert (tmp_path / "pareto.png").read_bytes()[:4] == b"\x89PNG"


def test_runner_exception_is_recorded_not_raised(tmp_path):
    pts = expand_sweep(toy_cfg())
    d = execute_point(pts[0], "sweep_toy:no_such_runner", None)
    assert d["status"] == "error" and "cannot be imported" in d["reason"]
    d = execute_point(pts[0], "json:dumps", None)  # a callable that is not a runner
    assert d["status"] == "error" and PointRecord.from_dict(d).passed is False
    with pytest.raises(ParameterError, match="runner"):
        run_sweep(toy_cfg(), tmp_path, runner="nomodule")
    with pytest.raises(ParameterError, match="workers"):
        run_sweep(toy_cfg(), tmp_path, workers=0, runner=RUNNER)


def test_resume_skips_recorded_points_and_gives_the_same_front(tmp_path):
    cfg = toy_cfg()
    first = run_sweep(cfg, tmp_path, workers=1, runner=RUNNER)
    assert first.computed == 4 and first.skipped == 0
    # lose one record (as if the sweep had died there) and corrupt another one
    (tmp_path / "points" / f"{first.points[2].key}.json").unlink()
    (tmp_path / "points" / f"{first.points[3].key}.json").write_text('{"version": 1, "key": "tru')
    again = run_sweep(cfg, tmp_path, workers=1, runner=RUNNER)
    assert again.computed == 2 and again.skipped == 2
    for a, b in zip(first.records, again.records):
        assert a.key == b.key and a.status == b.status
        for n in a.objectives:
            assert b.objectives[n] == pytest.approx(a.objectives[n], rel=1e-6)
    assert again.nondominated == first.nondominated
    third = run_sweep(cfg, tmp_path, workers=1, runner=RUNNER)
    assert third.computed == 0 and third.skipped == 4
    # a different evaluation setting is a different result: recomputed, not reused
    assert run_sweep(cfg, tmp_path, workers=1, runner=RUNNER, evaluate=False).computed == 4


def test_failed_points_kept_unless_retry(tmp_path):
    cfg = toy_cfg(axes=[{"target": "hinf.bound", "values": [3.0, 20.0]}])
    run_sweep(cfg, tmp_path, workers=1, runner=RUNNER)
    assert run_sweep(cfg, tmp_path, workers=1, runner=RUNNER).computed == 0
    res = run_sweep(cfg, tmp_path, workers=1, runner=RUNNER, retry_failed=True)
    assert res.computed == 1 and res.records[0].status == "infeasible"


def test_process_pool_two_workers(tmp_path):
    cfg = toy_cfg(axes=[{"target": "hinf.bound", "values": [11.0, 12.0, 14.0, 17.0, 22.0, 30.0]}])
    res = run_sweep(cfg, tmp_path, workers=2, runner=RUNNER)
    assert [r.status for r in res.records] == ["ok"] * 6
    assert sum(r.reused for r in res.records) >= 6 - 2  # at most one compile per worker process
    serial = run_sweep(cfg, tmp_path / "serial", workers=1, runner=RUNNER)
    for a, b in zip(res.records, serial.records):
        assert a.objectives["h2"] == pytest.approx(b.objectives["h2"], rel=1e-6)
    _assert_front_is_nondominated(res)


def test_killed_sweep_resumes_without_loss(tmp_path):
    """Start ``synth sweep`` as a subprocess, kill it after the first point is written, rerun."""
    out = tmp_path / "sweep"
    cmd = [*SYNTH, "sweep", str(TOY), "--out", str(out), "--runner", RUNNER, "-j", "1", "--quiet"]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=_env(SYNTH_TOY_DELAY="1.5"), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    pdir = out / "points"
    t0 = time.monotonic()
    try:
        while not (pdir.is_dir() and list(pdir.glob("*.json"))):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() - t0 < 90, "no point written within 90 s"
            time.sleep(0.05)
    finally:
        proc.kill()
        proc.wait(timeout=30)
    written = sorted(pdir.glob("*.json"))
    assert 1 <= len(written) < 4
    for f in written:  # atomic writes: every record file is complete
        assert PointRecord.from_dict(json.loads(f.read_text())).status == "ok"
    assert not (out / "front.csv").exists()
    assert not list(pdir.glob(".*.tmp"))  # no stray temporary files
    p = subprocess.run(cmd, cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stderr
    assert f"{len(written)} already recorded" in p.stdout
    resumed = list(csv.DictReader((out / "front.csv").open()))
    ref = run_sweep(toy_cfg(), tmp_path / "ref", workers=1, runner=RUNNER)
    assert [r["key"] for r in resumed] == [r.key for r in ref.records]
    for row, r in zip(resumed, ref.records):
        assert float(row["h2"]) == pytest.approx(r.objectives["h2"], rel=1e-6)
        assert row["nondominated"] == str(ref.nondominated[r.index])


def test_dask_local_cluster(tmp_path, monkeypatch):
    """The same points on a real Dask cluster on the loopback interface (2 worker processes)."""
    distributed = pytest.importorskip("distributed")
    monkeypatch.setenv("PYTHONPATH", _env()["PYTHONPATH"])  # worker processes import sweep_toy
    cfg = toy_cfg(axes=[{"target": "hinf.bound", "values": [3.0, 12.0, 15.0, 20.0, 30.0]}])
    with time_limit(150):
        with distributed.LocalCluster(host="127.0.0.1", n_workers=2, threads_per_worker=1, processes=True,
                                      dashboard_address=None, silence_logs=40) as cluster:
            res = run_sweep(cfg, tmp_path, scheduler=cluster.scheduler_address, runner=RUNNER)
    assert [r.status for r in res.records] == ["infeasible", "ok", "ok", "ok", "ok"]
    assert res.computed == 5
    recs = load_records(tmp_path, res.points)
    assert set(recs) == {p.key for p in res.points}
    serial = run_sweep(cfg, tmp_path / "serial", workers=1, runner=RUNNER)
    for a, b in zip(res.records[1:], serial.records[1:]):
        assert a.objectives["hinf"] == pytest.approx(b.objectives["hinf"], rel=1e-6)
    assert res.nondominated == serial.nondominated
    with pytest.raises(ParameterError, match="cannot connect"):
        run_sweep(cfg, tmp_path / "x", scheduler="tcp://127.0.0.1:9", runner=RUNNER, connect_timeout=2)


@pytest.mark.slow
def test_truck_sweep_two_points(tmp_path):
    """The truck runner (pipeline with compiled-problem reuse) on two points of a 4-DOF design."""
    data = {
        "name": "truck_small", "truck": {"design_dof": 4},
        "objectives": [
            {"name": "comfort", "kind": "h2", "w": ["road", "noise"], "z": ["comfort"], "weight": 1.0},
            {"name": "effort", "kind": "h2", "w": ["road", "noise"], "z": ["force"], "weight": 0.05},
            {"name": "rear_susp_rms", "kind": "h2", "w": ["road"], "z": ["defl_susp_rear"], "bound": 0.3},
        ],
        "evaluation": {"loads": [1.0], "roads": ["minor"], "pulses": ["medium"], "forms": ["discrete"]},
        "sweep": {"axes": [{"target": "rear_susp_rms.bound", "values": [0.25, 0.35]}]},
    }
    res = run_sweep(parse_config(data), tmp_path, workers=1)
    assert [r.status for r in res.records] == ["ok", "ok"], [r.reason for r in res.records]
    assert res.records[1].reused
    assert res.records[0].bounds["comfort"] >= res.records[1].bounds["comfort"] * (1 - 1e-3)
    assert (tmp_path / "points" / res.points[0].key / "summary.json").is_file()


def test_sweep_default_is_the_h2_default_problem_with_a_front_sweep():
    cfg = load_config(ROOT / "problems" / "sweep_default.yaml")
    base = load_config(ROOT / "problems" / "h2_default.yaml")
    pts = expand_sweep(cfg)
    assert len(pts) >= 12 and front_names(cfg) == ("comfort", "working_space")
    # every point is the H2 default problem with only the swept weight changed
    for p in pts:
        d = p.config.model_dump()
        b = base.model_dump()
        i = cfg.objective_names().index("working_space")
        assert d["objectives"][i]["weight"] == p.params["working_space.weight"]
        d["objectives"][i]["weight"] = b["objectives"][i]["weight"]
        d["name"], d["description"] = b["name"], b["description"]
        assert d == b


# ------------------------------------------------------------------------------ benchmark front
def _spec_record(index: int, comfort: float, peaks: dict, *, passed_power: bool = False, status: str = "ok",
                 load: float = 1.0) -> PointRecord:
    """A point record holding evaluated figures as the truck runner writes them."""
    figs = {f"discrete/rms_acc_cabin_w/load={load},road=minor":
            {"value": comfort, "limit": None, "passed": None, "kind": "comfort", "passive": 1.0117}}
    for (name, pulse), (value, limit) in peaks.items():
        figs[f"discrete/{name}/load={load},pulse={pulse}"] = {
            "value": value, "limit": limit, "passed": value / limit <= 1.0, "kind": "peak", "passive": None}
    # a Table 7 power reference missed: not a limit of the front's 'held'
    figs[f"discrete/peak_power_supplied/load={load},pulse=medium"] = {
        "value": 3e4, "limit": 8e3, "passed": passed_power, "kind": "power", "passive": None}
    # the continuous form's figures are not the realized controller's
    figs[f"full/rms_acc_cabin_w/load={load},road=minor"] = {"value": 0.1, "limit": None, "passed": None}
    return PointRecord(key=f"k{index}", index=index, params={"w": float(index)}, status=status, reason=None,
                       objectives={}, bounds={}, reduced={}, n_c=10, verified=True, meets_spec=False,
                       figures=figs, passed=False, seconds=1.0, runner="r", evaluate=True)


def test_spec_front_ratios_held_flags_and_power_references_apart():
    from synth.benchmark.sweep import spec_front

    recs = [
        # compression peaks are negative against a negative limit: the ratio is still value / limit
        _spec_record(0, 0.85, {("peak_defl_tire_rear_ext", "medium"): (0.030, 0.024),
                               ("peak_defl_susp_rear_comp", "huge"): (-0.08, -0.09),
                               ("peak_force_actuator", "medium"): (1.2e5, 1e5)}),
        _spec_record(1, 0.95, {("peak_defl_tire_rear_ext", "medium"): (0.020, 0.024),
                               ("peak_defl_susp_rear_comp", "huge"): (-0.0891, -0.09),
                               ("peak_force_actuator", "medium"): (0.9e5, 1e5)}),
        _spec_record(2, 0.90, {("peak_defl_tire_rear_ext", "medium"): (0.020, 0.024)}, status="infeasible"),
    ]
    sp = spec_front(recs, load=1.0, road="minor")
    assert [p.index for p in sp] == [0, 1]  # the failed point is left out
    a, b = sp
    assert a.comfort == 0.85 and a.passive == pytest.approx(1.0117)
    assert a.worst_ratio == pytest.approx(0.030 / 0.024) and a.worst == "peak_defl_tire_rear_ext@medium"
    assert a.force_ratio == pytest.approx(1.2) and not a.held
    assert b.worst_ratio == pytest.approx(0.0891 / 0.09) and b.worst == "peak_defl_susp_rear_comp@huge"
    assert b.held  # the missed power reference does not count
    assert spec_front(recs, load=0.0, road="minor") == ()  # nothing evaluated at that load


def test_write_front_draws_the_benchmark_front_beside_the_limit(tmp_path):
    from synth.benchmark.sweep import write_front

    cfg = load_config(ROOT / "problems" / "front.yaml")
    pts = expand_sweep(cfg)[:2]
    recs = [
        _spec_record(0, 0.85, {("peak_defl_tire_rear_ext", "medium"): (0.030, 0.024)}),
        _spec_record(1, 0.95, {("peak_defl_tire_rear_ext", "medium"): (0.020, 0.024)}),
    ]
    recs = [PointRecord(**{**r.__dict__, "key": p.key, "index": p.index, "params": p.params,
                           "objectives": {"comfort": 1.0 + i, "working_space": 1.0 - 0.5 * i}})
            for i, (r, p) in enumerate(zip(recs, pts))]
    limit_records = [(str(f), json.loads(f.read_text())) for f in sorted((ROOT / "results" / "limit").rglob("limit.json"))]
    files, _names, _mask = write_front(cfg, tmp_path, pts, recs, limit_records=limit_records)
    doc = json.loads((tmp_path / "front.json").read_text())
    sf = doc["spec_front"]
    assert (tmp_path / "spec_front.png").read_bytes()[:4] == b"\x89PNG"
    assert [p["index"] for p in sf["points"]] == [0, 1] and sf["best_holding_every_limit"] == 1
    assert sf["passive"] == pytest.approx(1.0117)
    # the loaded limits of the default problem (continuous and digital) are the problem's; unloaded ones are not
    assert len(sf["limits"]) == 2 and all(e["load"] == 1.0 for e in sf["limits"])
    assert all(e["limit"] < sf["passive"] for e in sf["limits"])


def test_front_problem_is_the_h2_default_objectives_delay_aware_and_exact():
    cfg = load_config(ROOT / "problems" / "front.yaml")
    base = load_config(ROOT / "problems" / "h2_default.yaml")
    assert [o.model_dump() for o in cfg.objectives] == [o.model_dump() for o in base.objectives]
    assert cfg.solver.method == "auto" and cfg.design.delay is not None
    assert len(expand_sweep(cfg)) >= 12 and list(cfg.evaluation.loads) == [1.0]


def test_cli_sweep_missing_limit_file_is_a_clear_error(tmp_path):
    r = subprocess.run([*SYNTH, "sweep", str(ROOT / "problems" / "front.yaml"),
                        "--out", str(tmp_path / "s"), "--limit", str(tmp_path / "nope.json")],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 1
    assert "--limit" in r.stdout + r.stderr and "nope.json" in r.stdout + r.stderr
