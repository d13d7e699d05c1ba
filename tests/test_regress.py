"""Tests of synth.benchmark.regress and ``synth regress``: baselines of invariant metrics, tolerances, update.

The problem is the small LMI design of :mod:`sweep_toy` (SGC 1997 Example 7), whose metric
function ``sweep_toy:toy_metrics`` is given in the baseline, exactly as the truck baselines
name ``synth.benchmark.regress:design_metrics``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from synth.exceptions import ConfigError, ParameterError
from synth.benchmark.regress import (
    Tolerance,
    compare_metrics,
    make_baseline,
    pole_metrics,
    run_regression,
    tolerance_for,
)
from synth.results import write_json

ROOT = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent
SYNTH = [sys.executable, "-m", "synth"]  # the CLI of this tree (PYTHONPATH), whatever venv runs the tests
METRICS = "sweep_toy:toy_metrics"


@pytest.fixture
def toy_problem(tmp_path):
    data = yaml.safe_load((TESTS / "data" / "toy_sweep.yaml").read_text())
    del data["sweep"]
    data["objectives"][1]["bound"] = 15.0
    f = tmp_path / "toy.yaml"
    f.write_text(yaml.safe_dump(data))
    return f


@pytest.fixture
def baseline_dir(tmp_path, toy_problem):
    d = tmp_path / "baselines"
    doc = make_baseline(str(toy_problem), fast=True, runner=METRICS)
    write_json(d / "toy.json", doc)
    return d


def test_pole_metrics_known_poles():
    p = [-1 + 2j, -1 - 2j, -10, -0.5]
    m = pole_metrics(p, n=2)
    assert m["poles.spectral_abscissa"] == -0.5
    assert m["poles.slowest_1"] == 0.5 and m["poles.fastest_1"] == 10.0
    assert m["poles.slowest_2"] == pytest.approx(math.sqrt(5))
    assert m["poles.min_damping"] == pytest.approx(1 / math.sqrt(5))  # ζ of -1 ± 2j


def test_baseline_holds_invariants_not_matrices(baseline_dir):
    doc = json.loads((baseline_dir / "toy.json").read_text())
    assert doc["fast"] is True and doc["runner"] == METRICS and doc["versions"]["numpy"]
    names = set(doc["metrics"])
    assert {"verified.h2", "verified.hinf", "lmi.h2", "n_full", "poles.spectral_abscissa",
            "poles.slowest_1", "poles.fastest_1"} <= names
    assert not any(k.split(".")[-1] in ("A", "B", "C", "D") for k in names)
    # SGC 1997 Ex. 7 with H∞ ≤ 15: the verified H2 norm lies between the H2 optimum 7.748 and 15's front value
    assert 7.748 < doc["metrics"]["verified.h2"]["value"] < 11.0
    assert doc["metrics"]["verified.hinf"]["value"] <= 15.0 * 1.002
    for spec in doc["metrics"].values():
        assert spec["rtol"] >= 0 and spec["atol"] >= 0


def test_unperturbed_baseline_passes(baseline_dir):
    (rep,) = run_regression(baseline_dir)
    assert rep.passed and rep.error is None and not rep.config_changed
    assert len(rep.checks) >= 8


def test_perturbed_baseline_is_detected(baseline_dir):
    f = baseline_dir / "toy.json"
    doc = json.loads(f.read_text())
    doc["metrics"]["verified.h2"]["value"] *= 1.05      # beyond its 2 % tolerance
    doc["metrics"]["n_full"]["value"] += 1              # an order change (exact metric)
    doc["metrics"]["poles.fastest_1"]["value"] *= 1.01  # within its 5 % tolerance
    f.write_text(json.dumps(doc))
    (rep,) = run_regression(baseline_dir)
    assert not rep.passed
    assert {c.name for c in rep.failures} == {"verified.h2", "n_full"}
    # a looser per-metric tolerance makes the same deviation acceptable
    doc["metrics"]["verified.h2"]["rtol"] = 0.1
    doc["metrics"]["n_full"]["value"] -= 1
    f.write_text(json.dumps(doc))
    (rep,) = run_regression(baseline_dir)
    assert rep.passed


def test_missing_metric_fails_and_update_rewrites(baseline_dir):
    f = baseline_dir / "toy.json"
    doc = json.loads(f.read_text())
    doc["metrics"]["verified.gone"] = {"value": 1.0, "rtol": 0.01, "atol": 0.0}
    doc["metrics"]["verified.h2"]["value"] *= 2
    doc["metrics"]["verified.h2"]["rtol"] = 0.001
    f.write_text(json.dumps(doc))
    (rep,) = run_regression(baseline_dir, update=True)
    assert {c.name for c in rep.failures} == {"verified.h2", "verified.gone"} and rep.updated
    new = json.loads(f.read_text())
    assert "verified.gone" not in new["metrics"]
    assert new["metrics"]["verified.h2"]["rtol"] == 0.001  # the per-metric tolerance is kept
    (rep,) = run_regression(baseline_dir)
    assert rep.passed


def test_fast_only_and_config_change(baseline_dir, toy_problem):
    slow = json.loads((baseline_dir / "toy.json").read_text())
    slow["fast"] = False
    write_json(baseline_dir / "toy_slow.json", slow)
    assert [r.baseline.name for r in run_regression(baseline_dir, fast=True)] == ["toy.json"]
    assert len(run_regression(baseline_dir)) == 2
    assert [r.baseline.name for r in run_regression(baseline_dir, only=["toy_slow"])] == ["toy_slow.json"]
    data = yaml.safe_load(toy_problem.read_text())
    data["objectives"][1]["bound"] = 30.0  # the problem moved: reported, and its norms regress
    toy_problem.write_text(yaml.safe_dump(data))
    rep = run_regression(baseline_dir, only=["toy"])[0]
    assert rep.config_changed and not rep.passed


def test_compare_and_tolerance_rules():
    base = {"a": {"value": 1.0, "rtol": 0.1, "atol": 0.0}, "n_c": {"value": 4.0}, "x": {"value": "nan"}}
    checks = compare_metrics(base, {"a": 1.09, "n_c": 4.0, "x": float("nan")})
    assert all(c.passed for c in checks)
    checks = compare_metrics(base, {"a": 1.11, "n_c": 5.0})
    assert [c.passed for c in checks] == [False, False, False]
    assert "not produced" in checks[2].note
    assert tolerance_for("n_c") == Tolerance(0.0, 0.0)
    assert tolerance_for("verified.comfort").rtol == 0.02
    with pytest.raises(ParameterError, match="rtol must be finite and >= 0"):
        Tolerance(-1.0, 0.0)
    with pytest.raises(ConfigError, match="must be a mapping with a 'value'"):
        compare_metrics({"a": 3.0}, {"a": 3.0})


def test_bad_baselines(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        run_regression(tmp_path / "nope")
    (tmp_path / "b.json").write_text("{not json")
    with pytest.raises(ConfigError, match="not valid JSON"):
        run_regression(tmp_path)
    (tmp_path / "b.json").write_text('{"metrics": {}}')
    with pytest.raises(ConfigError, match="'problem' and 'metrics'"):
        run_regression(tmp_path)
    (tmp_path / "b.json").write_text(json.dumps({"problem": str(tmp_path / "missing.yaml"), "metrics": {}}))
    (rep,) = run_regression(tmp_path)
    assert rep.error and "does not exist" in rep.error and not rep.passed


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(TESTS), str(ROOT), env.get("PYTHONPATH", "")])
    return env


def test_cli_exit_codes(baseline_dir, toy_problem, tmp_path):
    run = lambda *a: subprocess.run([*SYNTH, "regress", "--baselines", str(baseline_dir), *a], cwd=ROOT,  # noqa: E731
                                    env=_env(), capture_output=True, text=True, timeout=120)
    p = run("--fast")
    assert p.returncode == 0 and "PASS toy.json" in p.stdout, p.stderr
    f = baseline_dir / "toy.json"
    doc = json.loads(f.read_text())
    doc["metrics"]["lmi.h2"]["value"] *= 0.9
    f.write_text(json.dumps(doc))
    p = run()
    assert p.returncode == 5 and "FAIL toy.json" in p.stdout and "lmi.h2" in p.stdout
    assert run("--update").returncode == 0
    assert run().returncode == 0
    p = subprocess.run([*SYNTH, "regress", "--baselines", str(tmp_path / "new"), "--add", str(toy_problem),
                        "--mark-fast", "--runner", METRICS], cwd=ROOT, env=_env(), capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads((tmp_path / "new" / "toy_sweep.json").read_text())["fast"] is True
