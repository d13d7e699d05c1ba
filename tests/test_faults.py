"""Faults and bad input (issue 16): fail fast and clearly, never lose or mix results, never write outside.

Every output location is checked before anything is computed (the tests make the computation itself
raise, so an error that came late would show as that failure, not as a clock reading); a result
folder is written as a whole (an interrupt midway is simulated by a writer that raises); sweeps on the
toy problem of :mod:`sweep_toy` are interrupted (SIGINT, SIGTERM), killed (SIGKILL: no orphan
workers) and run twice at once (the second is refused); each bad input gives one clear line, exit 1.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
import warnings
from pathlib import Path
from types import SimpleNamespace

import control
import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

import synth
from synth.cli import _register, app
from synth.benchmark.config import load_config, parse_config
from synth.exceptions import ConfigError, InfeasibleError, ParameterError
from synth.realize.export import controller_to_dict
from synth.benchmark.regress import run_regression
from synth.results import (
    FolderBusyError,
    atomic_write,
    check_name,
    check_output_dir,
    folder_lock,
    folder_writer,
    write_design,
    write_json,
)
from synth.benchmark.sweep import PointRecord, run_sweep

from reference_problems import sgc_example7

ROOT = Path(__file__).resolve().parents[1]
TESTS = Path(__file__).resolve().parent
TOY = TESTS / "data" / "toy_sweep.yaml"
FAST = ROOT / "problems" / "fast.yaml"
RUNNER = "sweep_toy:toy_point"
SYNTH = [sys.executable, "-m", "synth"]

_register()
cli = CliRunner()


def _env(**extra) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(TESTS), str(ROOT), env.get("PYTHONPATH", "")])
    env.update(extra)
    return env


def _invoke(*args):
    res = cli.invoke(app, [str(a) for a in args])
    return res.exit_code, res.stdout + (res.stderr if res.stderr_bytes is not None else "")


@pytest.fixture
def no_computation(monkeypatch):
    """Make every computation raise: a check that comes after it shows as this error."""
    def boom(*a, **k):
        raise AssertionError("computation started before the output/input check")

    import synth.benchmark.limit
    import synth.benchmark.pipeline
    import synth.benchmark.sweep
    import synth.benchmark.tune

    monkeypatch.setattr(synth.benchmark.pipeline, "run_design", boom)
    monkeypatch.setattr(synth.benchmark.limit, "limit", boom)
    monkeypatch.setattr(synth.benchmark.limit.LimitProblem, "from_config", boom)
    monkeypatch.setattr(synth.benchmark.tune, "tune", boom)
    monkeypatch.setattr(synth.benchmark.sweep, "execute_point", boom)


def _problem(tmp_path: Path, **changes) -> Path:
    data = yaml.safe_load(FAST.read_text())
    for key, val in changes.items():
        data[key] = val
    f = tmp_path / "problem.yaml"
    f.write_text(yaml.safe_dump(data))
    return f


def _bad_outs(tmp_path: Path) -> list[tuple[Path, str]]:
    afile = tmp_path / "afile"
    afile.write_text("x")
    return [(afile, "is an existing file"), (afile / "sub", "which is a file"), (Path("/sys/synth_out"), "cannot write")]


# --------------------------------------------------------------------------------------- 1. output checks
@pytest.mark.parametrize("command", ["run", "limit", "tune", "sweep"])
def test_bad_output_folders_fail_before_any_computation(tmp_path, command, no_computation):
    ctrl = tmp_path / "ctrl.json"
    write_json(ctrl, controller_to_dict(control.ss(-1.0, np.ones((1, 4)), 1.0, np.zeros((1, 4)), 0.005,
                                                           inputs=4, outputs=1)))
    cfg = TOY if command == "sweep" else FAST
    extra = {"tune": ["--controller", ctrl], "sweep": ["--runner", RUNNER, "-j", "1"]}.get(command, [])
    for out, msg in _bad_outs(tmp_path):
        code, text = _invoke(command, cfg, "--out", out, *extra)
        assert code == 1, text
        assert msg in text and "--out" in text and "Traceback" not in text
        assert len(text.strip().splitlines()) == 1, text


def test_read_only_folder_is_found_before_computing(tmp_path, monkeypatch, no_computation):
    """A read-only mount (EROFS) is simulated: permission bits do not tell for root."""
    import errno
    import tempfile

    def erofs(*a, **k):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(tempfile, "mkdtemp", erofs)
    code, text = _invoke("run", FAST, "--out", tmp_path / "ro" / "x")
    assert code == 1 and "Read-only file system" in text and "--out" in text
    assert not (tmp_path / "ro").exists()


def test_check_output_dir_creates_nothing(tmp_path):
    target = tmp_path / "a" / "b"
    assert check_output_dir(target) == target
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------------------- 2. path escape
@pytest.mark.parametrize("name", ["../../../../x", "a/b", "..", ".hidden", "/abs", ""])
def test_escaping_names_are_rejected_with_the_field(tmp_path, name, no_computation):
    with pytest.raises(ConfigError) as err:
        load_config(_problem(tmp_path, name=name))
    locs = [loc for loc, _ in err.value.problems]
    assert locs == ["name"], err.value
    if name:
        code, text = _invoke("run", tmp_path / "problem.yaml")
        assert code == 1 and "name" in text and repr(name) in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["problem.yaml"]
    with pytest.raises(ParameterError, match="not a valid result name"):
        check_name(name)


def test_shipped_problem_names_are_valid():
    for f in sorted((ROOT / "problems").glob("*.yaml")):
        load_config(f)


# --------------------------------------------------------------------------------------- 3. folder as a whole
def test_interrupted_rewrite_keeps_the_old_complete_folder(tmp_path):
    out = tmp_path / "run"
    with folder_writer(out) as d:
        write_json(d / "summary.json", {"n_c": 8})
        write_json(d / "controller.json", {"n_c": 8})
        (d / "tuned").mkdir()
        write_json(d / "tuned" / "tune.json", {"kept": True})
    with pytest.raises(KeyboardInterrupt):
        with folder_writer(out) as d:
            write_json(d / "controller.json", {"n_c": 5})  # the new controller is written ...
            raise KeyboardInterrupt                          # ... and the run is interrupted
    assert json.loads((out / "controller.json").read_text()) == {"n_c": 8}
    assert json.loads((out / "summary.json").read_text()) == {"n_c": 8}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no temporary folder left
    with folder_writer(out) as d:  # a complete rewrite replaces every file, keeps nested results
        write_json(d / "controller.json", {"n_c": 5})
    assert sorted(p.name for p in out.iterdir()) == ["controller.json", "tuned"]
    assert json.loads((out / "tuned" / "tune.json").read_text()) == {"kept": True}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def _fake_design():
    """What write_design reads of a DesignResult, on a small plant (the writer is what is tested)."""
    P = sgc_example7()
    K = control.ss(-1.0, 1.0, 1.0, 0.0, inputs=["y"], outputs=["u"])
    Kd = control.ss(0.5, 1.0, 1.0, 0.0, 0.005, inputs=["y"], outputs=["u"])
    cfg = SimpleNamespace(discretization=SimpleNamespace(delay_samples=1))
    return SimpleNamespace(plant=SimpleNamespace(plant=P), synthesis=SimpleNamespace(controller=K),
                           reduction=SimpleNamespace(controller=K), discrete=Kd, config=cfg)


def test_write_design_interrupted_midway_leaves_the_old_folder(tmp_path, monkeypatch):
    out = tmp_path / "run"
    with folder_writer(out) as d:
        for f in ("summary.json", "controller.json", "report.md", "comfort_load1.png"):
            atomic_write(d / f, "old\n")

    def interrupted_plots(result):  # controller files are written by now; then the interrupt
        raise KeyboardInterrupt

    import synth.benchmark.report

    monkeypatch.setattr(synth.benchmark.report, "make_plots", interrupted_plots)
    with pytest.raises(KeyboardInterrupt):
        write_design(_fake_design(), out)
    assert sorted(p.name for p in out.iterdir()) == ["comfort_load1.png", "controller.json", "report.md",
                                                     "summary.json"]
    assert all(p.read_text() == "old\n" for p in out.iterdir())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_files_are_0644(tmp_path):
    old = os.umask(0o022)
    try:
        f = atomic_write(tmp_path / "x.json", "{}")
        with folder_writer(tmp_path / "d") as d:
            atomic_write(d / "y", b"1")
    finally:
        os.umask(old)
    assert stat.S_IMODE(f.stat().st_mode) == 0o644
    assert stat.S_IMODE((tmp_path / "d" / "y").stat().st_mode) == 0o644
    assert stat.S_IMODE((tmp_path / "d").stat().st_mode) == 0o755


# --------------------------------------------------------------------------------------- 4. sweeps
def _sweep_cmd(out: Path, jobs: int) -> list[str]:
    return [*SYNTH, "sweep", str(TOY), "--out", str(out), "--runner", RUNNER, "-j", str(jobs), "--quiet"]


def _wait_for(cond, proc, what: str, limit: float = 120.0) -> None:
    t0 = time.monotonic()
    while not cond():
        if proc.poll() is not None:
            raise AssertionError(f"sweep ended before {what}: {proc.stderr.read().decode()}")
        if time.monotonic() - t0 > limit:
            raise AssertionError(f"no {what} within {limit} s")
        time.sleep(0.05)


def _records(out: Path) -> list[Path]:
    return sorted((out / "points").glob("*.json")) if (out / "points").is_dir() else []


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_sweep_interrupt_records_finished_points_and_says_so(tmp_path, sig):
    out = tmp_path / "sweep"
    proc = subprocess.Popen(_sweep_cmd(out, 1), cwd=ROOT, env=_env(SYNTH_TOY_DELAY="1.5"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        _wait_for(lambda: len(_records(out)) >= 1, proc, "point")
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    kept = _records(out)
    assert proc.returncode == 130, err.decode()
    assert f"kept {len(kept)} of 4 points" in err.decode() and "resume" in err.decode()
    assert 1 <= len(kept) < 4
    for f in kept:
        assert PointRecord.from_dict(json.loads(f.read_text())).status == "ok"
    assert not (out / "front.csv").exists()


def test_sweep_interrupt_in_a_pool_records_points_finished_meanwhile(tmp_path, monkeypatch):
    """In-process: the interrupt arrives while the pool computes; finished points are all recorded."""
    from synth.benchmark import sweep as sw

    cfg = parse_config(yaml.safe_load(TOY.read_text()))
    seen = []

    def progress(rec, done, total):
        seen.append(rec.key)
        if len(seen) == 1:
            raise KeyboardInterrupt  # as SIGINT in the parent right after the first record

    monkeypatch.setenv("PYTHONPATH", _env()["PYTHONPATH"])
    with pytest.raises(sw.SweepInterrupted) as err:
        run_sweep(cfg, tmp_path, workers=2, runner=RUNNER, progress=progress)
    assert err.value.recorded == len(_records(tmp_path)) >= 1
    assert f"kept {err.value.recorded} of 4 points" in str(err.value)


def _children(pid: int) -> set[int]:
    out = set()
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.add(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to find the worker processes")
def test_no_orphan_workers_after_the_parent_is_killed(tmp_path):
    out = tmp_path / "sweep"
    proc = subprocess.Popen(_sweep_cmd(out, 2), cwd=ROOT, env=_env(SYNTH_TOY_DELAY="3.0"),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        _wait_for(lambda: len(_children(proc.pid)) >= 2, proc, "worker processes")
        time.sleep(1.0)  # the workers are in their first point
        workers = _children(proc.pid)
        proc.kill()
        proc.wait(timeout=30)
    finally:
        proc.kill()
    t0 = time.monotonic()
    while any(_alive(p) for p in workers) and time.monotonic() - t0 < 30:
        time.sleep(0.1)
    assert not [p for p in workers if _alive(p)], "worker processes outlived the killed sweep"
    n = len(_records(out))
    time.sleep(4.0)  # longer than a point: an orphan would have recorded or written one by now
    assert len(_records(out)) == n
    assert not list((out / "points").glob("*/summary.json")) or n > 0


def test_concurrent_sweeps_do_not_duplicate_points(tmp_path):
    out = tmp_path / "sweep"
    # 4 points of 2 s each: the first sweep is still running while the second starts, even on a busy machine
    first = subprocess.Popen(_sweep_cmd(out, 1), cwd=ROOT, env=_env(SYNTH_TOY_DELAY="2.0"),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        _wait_for(lambda: (out / ".lock").exists() and (out / ".lock").read_text().strip(), first, "lock")
        second = subprocess.run(_sweep_cmd(out, 1), cwd=ROOT, env=_env(), capture_output=True, text=True,
                                timeout=120)
        assert second.returncode == 1, second.stderr
        assert "in use by another sweep" in second.stderr and f"pid {first.pid}" in second.stderr
        _, err = first.communicate(timeout=120)
        assert first.returncode == 0, err.decode()
    finally:
        first.kill()
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["computed"] == 4 and len(_records(out)) == 4
    again = subprocess.run(_sweep_cmd(out, 1), cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=120)
    assert again.returncode == 0 and "4 already recorded" in again.stdout  # the lock died with its holder


def test_folder_lock_in_process(tmp_path):
    cfg = parse_config(yaml.safe_load(TOY.read_text()))
    with folder_lock(tmp_path):
        with pytest.raises(FolderBusyError, match="in use by another sweep"):
            run_sweep(cfg, tmp_path, workers=1, runner=RUNNER)
    assert not _records(tmp_path)


def test_failed_scheduler_creates_nothing(tmp_path):
    pytest.importorskip("distributed")
    cfg = parse_config(yaml.safe_load(TOY.read_text()))
    with pytest.raises(ParameterError, match="cannot connect"):
        run_sweep(cfg, tmp_path / "x", scheduler="tcp://127.0.0.1:9", runner=RUNNER, connect_timeout=1)
    assert not (tmp_path / "x").exists()


# --------------------------------------------------------------------------------------- 5. bad input
@pytest.mark.parametrize("section, key", [("weights", "force_scale"), ("noise", "scale")])
def test_infinite_values_are_rejected(tmp_path, section, key, no_computation):
    data = yaml.safe_load(FAST.read_text())
    data.setdefault(section, {})[key] = float("inf")
    f = tmp_path / "problem.yaml"
    f.write_text(yaml.safe_dump(data))
    assert ".inf" in f.read_text()
    with pytest.raises(ConfigError) as err:
        load_config(f)
    assert err.value.problems == [(f"{section}.{key}", "Input should be a finite number (got inf)")]
    code, text = _invoke("run", f)
    assert code == 1 and f"{section}.{key}" in text and "finite" in text and "Traceback" not in text


def test_duplicate_yaml_keys_are_rejected(tmp_path):
    f = tmp_path / "dup.yaml"
    f.write_text(FAST.read_text() + "speed: 20.0\n")
    with pytest.raises(ConfigError, match=r"dup.yaml:\d+: duplicate key 'speed' \(first given at line \d+\)"):
        load_config(f)
    code, text = _invoke("run", f)
    assert code == 1 and "duplicate key 'speed'" in text


@pytest.mark.parametrize("field", ["w", "z"])
def test_duplicate_signal_names_are_rejected(tmp_path, field):
    data = yaml.safe_load(FAST.read_text())
    data["objectives"][0][field] = data["objectives"][0][field][:1] * 2
    with pytest.raises(ConfigError) as err:
        parse_config(data)
    (loc, msg), = err.value.problems
    assert loc == f"objectives[0].{field}" and "repeated" in msg


@pytest.mark.parametrize("content, msg", [
    ('{"format": "synth', "not valid JSON (line 1"),
    ("not json at all", "not valid JSON"),
    ("[1, 2]", "expected a JSON object"),
    (None, "controller matrix A must be finite, got nan"),
])
def test_tune_controller_file_errors(tmp_path, content, msg, no_computation):
    f = tmp_path / "controller.json"
    if content is None:
        d = controller_to_dict(control.ss(-0.5, np.ones((1, 4)), 1.0, np.zeros((1, 4)), 0.005))
        d["A"][0][0] = "nan"
        write_json(f, {"discrete": d})
    else:
        f.write_text(content)
    code, text = _invoke("tune", FAST, "--controller", f, "--out", tmp_path / "out")
    assert code == 1 and msg in text and "--controller" in text and "Traceback" not in text, text
    assert not (tmp_path / "out").exists()


def test_bad_baseline_value_is_found_before_the_rerun(tmp_path, monkeypatch):
    import synth.benchmark.regress

    def must_not_run(path):
        raise AssertionError("the problem was rerun before the baseline was checked")

    monkeypatch.setattr(synth.benchmark.regress, "_resolve_metric_fn", must_not_run)
    d = tmp_path / "baselines"
    write_json(d / "a.json", {"problem": str(TOY), "metrics": {"lmi.h2": {"value": 7.7, "rtol": 0.02}}})
    write_json(d / "b.json", {"problem": str(TOY), "metrics": {"lmi.h2": {"value": "abc"}}})
    with pytest.raises(ConfigError, match=r"b.json: metrics.lmi.h2.value must be a number .* got 'abc'"):
        run_regression(d)
    code, text = _invoke("regress", "--baselines", d)
    assert code == 1 and "metrics.lmi.h2.value" in text and "'abc'" in text


def test_empty_baselines_fail(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(ConfigError, match="holds no baseline"):
        run_regression(tmp_path / "empty")
    code, text = _invoke("regress", "--baselines", tmp_path / "empty")
    assert code == 1 and "nothing would be checked" in text
    ci = (ROOT / ".ci" / "run").read_text()
    assert "make regress" in ci and "if [ -d results/baselines" not in ci


def test_infeasible_is_one_clear_line(tmp_path, monkeypatch):
    import synth.benchmark.pipeline

    def infeasible(cfg, **kw):
        raise InfeasibleError("the bound 0.01 of objective 'rear' cannot be met\n(the problem, not the relaxation)",
                              ["rear"])

    monkeypatch.setattr(synth.benchmark.pipeline, "run_design", infeasible)
    code, text = _invoke("run", FAST, "--out", tmp_path / "out", "--quiet")
    assert code == 1
    assert text.strip() == ("error: InfeasibleError: the bound 0.01 of objective 'rear' cannot be met "
                            "(the problem, not the relaxation)")
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------------------- 7. details
def test_version():
    code, text = _invoke("--version")
    assert code == 0 and text.strip() == f"synth {synth.__version__}"


def test_stage_lines_and_quiet():
    from rich.console import Console

    from synth.cli.common import Stages

    buf = Console(file=__import__("io").StringIO(), width=100)
    with Stages(console=buf) as say:
        say("synthesizing (LMI)")
        say("reducing the controller")
    lines = buf.file.getvalue().splitlines()
    assert [ln.split(" s  ", 1)[1] for ln in lines] == ["synthesizing (LMI)", "reducing the controller"]
    assert all(float(ln.split(" s  ", 1)[0]) >= 0 for ln in lines)
    quiet = Console(file=__import__("io").StringIO())
    with Stages(console=quiet, quiet=True) as say:
        say("synthesizing (LMI)")
    assert quiet.file.getvalue() == ""


def test_solver_warnings_become_diagnostics(tmp_path, monkeypatch):
    import synth.benchmark.pipeline
    import synth.results

    class Stop(Exception):
        pass

    def warns(cfg, **kw):
        warnings.warn("Solution may be inaccurate. Try another solver", UserWarning)
        raise Stop

    from synth.cli.common import captured_warnings

    with captured_warnings() as got:
        with pytest.raises(Stop):
            warns(None)
    assert got == ["UserWarning: Solution may be inaccurate. Try another solver"]
    captured = {}

    def fake_run(cfg, **kw):
        warnings.warn("Solution may be inaccurate. Try another solver", UserWarning)
        return SimpleNamespace(evaluation=None, verified=True, meets_spec=None)

    def fake_write(result, outdir, **kw):
        captured.update(kw)
        return []

    monkeypatch.setattr(synth.benchmark.pipeline, "run_design", fake_run)
    monkeypatch.setattr(synth.results, "write_design", fake_write)
    monkeypatch.setattr("synth.benchmark.report.summary_text", lambda r: "summary")
    code, text = _invoke("run", FAST, "--out", tmp_path / "o", "--quiet")
    assert code == 0, text
    assert "Solution may be inaccurate" not in text
    assert captured["warnings"] == ["UserWarning: Solution may be inaccurate. Try another solver"]


@pytest.mark.parametrize("value, passive, text", [
    (0.8344, 1.0117, "−17.5 %"),      # the README's loaded comfort: printed with a true minus
    (1.1, 1.0, "+10.0 %"),
    (-0.05, -0.1, "−50.0 %"),          # compression peaks: magnitudes
    (1.0, 1.0, "0.0 %"),
    (12424.0, 1.0, "×1.2e+04 passive"),  # a passive value of ~0: no −1242357.5 %
    (5.0, 0.0, "passive = 0"),
])
def test_change_against_passive_is_readable(value, passive, text):
    from synth.benchmark.report import format_change, relative_change

    assert format_change(value, passive) == text
    c = relative_change(value, passive)
    assert c is None or abs(c) <= 9.0


def test_pulse_plots_include_the_realized_trace():
    """The discrete controller's trace is the evaluation's sampled-data one (same peak)."""
    from synth.benchmark.evaluate import evaluate
    from synth.benchmark.spec import measurement_quantizers
    from synth.benchmark.report import pulse_traces

    from synth.realize.export import controller_from_dict

    cfg = load_config(FAST)
    K = controller_from_dict(json.loads((ROOT / "results" / "h2_default" / "controller.json").read_text())["discrete"])
    tr = pulse_traces(cfg, {"passive": None, "discrete": K}, 1.0, "medium")
    y = tr["signals"]["defl_tire_rear"]["discrete"]
    assert np.isfinite(y).any()
    ev = evaluate(K, loads=(1.0,), v=cfg.speed, roads=(), pulses=("medium",),
                  quantizers=measurement_quantizers(dict(cfg.noise.ranges)), delay_samples=1)
    peak = ev.figure("peak_defl_tire_rear_ext", load=1.0, pulse="medium").value
    assert np.nanmax(y) == pytest.approx(peak, rel=2e-3)  # the plot's grid may miss the sample of the peak


def warning_runner(cfg, *, outdir=None, evaluate=True, cache=None):
    """A sweep runner whose solver warns (used by dotted path ``test_faults:warning_runner``)."""
    import sweep_toy

    warnings.warn("Solution may be inaccurate. Try another solver", UserWarning)
    return sweep_toy.toy_point(cfg, outdir=outdir, evaluate=evaluate, cache=cache)


def test_sweep_point_warnings_are_recorded_not_printed(tmp_path, recwarn):
    from synth.benchmark.sweep import execute_point, expand_sweep

    point = expand_sweep(parse_config(yaml.safe_load(TOY.read_text())))[-1]
    rec = PointRecord.from_dict(execute_point(point, "test_faults:warning_runner", str(tmp_path)))
    assert rec.status == "ok"
    assert "UserWarning: Solution may be inaccurate. Try another solver" in rec.warnings
    assert not [w for w in recwarn if "inaccurate" in str(w.message)]


def test_interrupted_run_exits_130_and_keeps_the_old_folder(tmp_path, monkeypatch):
    import synth.benchmark.pipeline

    out = tmp_path / "run"
    with folder_writer(out) as d:
        write_json(d / "summary.json", {"old": True})

    def interrupted(cfg, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(synth.benchmark.pipeline, "run_design", interrupted)
    code, text = _invoke("run", FAST, "--out", out, "--quiet")
    assert code == 130 and "interrupted" in text and "never a mix" in text
    assert json.loads((out / "summary.json").read_text()) == {"old": True}


def test_sigterm_is_an_orderly_interrupt():
    import typer

    from synth.cli.common import interruptible

    with pytest.raises(typer.Exit) as err:
        with interruptible("somewhere"):
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)  # the handler raises before this ends
    assert err.value.exit_code == 130
    assert signal.getsignal(signal.SIGTERM) is not None  # restored


@pytest.mark.parametrize("target, msg", [("afile/x.json", "is an existing file"), ("adir", "is a folder")])
def test_model_json_target_checked_first(tmp_path, target, msg):
    (tmp_path / "afile").write_text("x")
    (tmp_path / "adir").mkdir()
    code, text = _invoke("model", "--json", tmp_path / target)
    assert code == 1 and msg in text and "--json" in text


def test_regress_add_checks_the_baselines_folder_first(tmp_path, no_computation, monkeypatch):
    import synth.benchmark.regress

    monkeypatch.setattr(synth.benchmark.regress, "make_baseline", lambda *a, **k: pytest.fail("ran before the check"))
    (tmp_path / "afile").write_text("x")
    code, text = _invoke("regress", "--baselines", tmp_path / "afile", "--add", TOY)
    assert code == 1 and "--baselines" in text and "is an existing file" in text
