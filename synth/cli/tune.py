"""``synth tune config.yaml``: fixed-order tuning of a realized controller against the spec."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import typer
from rich.console import Console
from rich.markup import escape

from synth.cli import app
from synth.cli.common import DEFAULT_LIMIT_DIR

EXIT_OK = 0  # the tuned controller holds every limit at every load (Table 7 power references apart)
EXIT_ERROR = 1  # bad input or a failed stage
EXIT_UNSTABLE = 3  # the tuned loop is unstable at some evaluated load
EXIT_MISSES_SPEC = 4  # stable, but a limit is missed

console = Console(stderr=True)


def default_optimizer(cfg) -> str:
    """The tuner when none is named, measured (docs/tuning.md): SLSQP for a fixed controller (and a schedule's
    vertices, each a fixed tune at its load), the trust region for a jointly tuned affine K(θ)."""
    return "trust-region" if cfg.schedule is not None and cfg.schedule.form == "affine" else "slsqp"


def _loads(text: str, option: str = "--loads") -> tuple[float, ...]:
    try:
        loads = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise typer.BadParameter(f"{option} must be comma-separated load fractions, got {text!r}") from None
    if not loads or not all(0.0 <= x <= 1.0 for x in loads):
        bad = next((x for x in loads if not 0.0 <= x <= 1.0), None)
        raise typer.BadParameter(f"{option} must be fractions in [0, 1], got {text!r}"
                                 + ("" if bad is None else f" ({bad:g} is outside)"))
    twice = sorted({x for x in loads if loads.count(x) > 1})
    if twice:
        raise typer.BadParameter(f"{option} must give each load once, got {text!r} ({', '.join(f'{x:g}' for x in twice)} "
                                 "more than once)")
    return loads


def _read_controller(path: Path, form: str):
    """The discrete controller of ``--controller`` (a controller.json of `synth run` or a controller
    file), or one clear error line naming the option, the file and what is wrong."""
    import json

    from synth.exceptions import SynthError
    from synth.realize.export import controller_from_dict
    from synth.cli.common import fail

    if not path.is_file():
        fail(f"--controller {path}: no such file")
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        fail(f"--controller {path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg}); "
             "expected a controller.json of `synth run` or a controller file")
    except (OSError, UnicodeDecodeError) as exc:
        fail(f"--controller {path}: cannot be read ({exc})")
    if not isinstance(d, dict):
        fail(f"--controller {path}: expected a JSON object (a controller or controller.json), got {type(d).__name__}")
    if "A" not in d:
        forms = [k for k in d if isinstance(d[k], dict)]
        if form not in d or not isinstance(d[form], dict):
            fail(f"--form {form!r}: {path} has no such controller; its forms are {forms}")
        d = d[form]
    try:
        K0 = controller_from_dict(d)
    except SynthError as exc:
        fail(f"--controller {path} (form {form!r}): not a valid controller: {exc}")
    if not K0.isdtime(strict=True):
        fail(f"--form {form!r} of {path} is continuous (dt = 0): tune needs the discrete controller")
    return K0


def _read_schedule(path: Path, Ts: float):
    """The ScheduledController of ``--start-schedule`` (a controller_scheduled.json of a scheduled
    ``synth tune``) at the sample time `Ts` of ``--controller``, or one clear error line."""
    import json

    from synth.cli.common import fail
    from synth.exceptions import SynthError
    from synth.realize.export import scheduled_controller_from_dict

    try:
        Ks = scheduled_controller_from_dict(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, UnicodeDecodeError, ValueError, SynthError) as exc:
        fail(f"--start-schedule {path}: not a readable scheduled controller ({exc})")
    if abs(Ks.Ts - Ts) > 1e-12 * Ts:
        fail(f"--start-schedule {path}: Ts = {Ks.Ts} s, but --controller runs at {Ts} s")
    return Ks


def _refine_fixed(K0, problems, cfg, *, max_iter, max_sensitivity, max_seconds, progress, hold_limits=False):
    """``--optimizer refine``: :func:`synth.benchmark.refine.refine_realized` at the first load (every limit,
    checked with the 12-bit converters; its comfort is the objective), the other loads as ``robust_loads``
    (stable, |S| bound) or, with `hold_limits` (``--hold-limits``), as ``limit_loads`` (every limit of each
    load held and checked too), as a :class:`synth.benchmark.tune.TuneResult` (constraints as ratios to their
    bounds, bound 1; a held load's named with the suffix ``@load``)."""
    import dataclasses

    from synth.benchmark.refine import refine_realized
    from synth.benchmark.spec import measurement_quantizers
    from synth.benchmark.tune import TuneResult

    p0 = dataclasses.replace(problems[0], max_sensitivity=float(max_sensitivity))
    L0 = float(p0.load)
    others = tuple(float(p.load) for p in problems[1:])
    ref = refine_realized(K0, p0, iterations=max_iter, max_seconds=max_seconds,
                          robust_loads=() if hold_limits else others, limit_loads=others if hold_limits else (),
                          quantizers=measurement_quantizers(dict(cfg.noise.ranges)), progress=progress)
    cons = {k: (1.0 + ref.start.violations[k], 1.0 + ref.final.violations.get(k, float("nan")), 1.0)
            for k in ref.start.violations}
    return TuneResult(
        controller=ref.controller, start=K0, loads=(L0,), comfort={L0: (ref.start.comfort, ref.final.comfort)},
        passive={L0: ref.final.passive}, constraints={L0: cons},
        feasible=bool(ref.final.violation <= 0.0 and ref.verified is not False), iterations=len(ref.steps),
        seconds=ref.seconds, message=f"refined, {len(ref.steps)} steps, worst violation {ref.final.violation:+.2e}, "
        f"check {'passed' if ref.verified else 'not passed' if ref.verified is False else 'not run'}",
        history=tuple(st.figures.comfort for st in ref.steps if st.accepted and st.figures is not None),
        optimizer={"optimizer": "refine (trust-region SOCP on the exact sampled loop, synth.benchmark.refine)",
                   "design_load": L0, "hold_limits": bool(hold_limits),
                   "robust_loads": [] if hold_limits else list(others), "limit_loads": list(others) if hold_limits else [],
                   "checks": [_check_dict(v) for v in ref.verifications]})


def _check_dict(v) -> dict:
    """JSON layout of one :class:`synth.benchmark.refine.RefineVerification` (with its per-load checks)."""
    return {"after_step": v.after_step, "load": v.load, "worst_peak_ratio": v.worst_peak_ratio,
            "worst_peak": v.worst_peak, "worst_sigma_ratio": v.worst_sigma_ratio, "passed": v.passed,
            "tightened": list(v.tightened), "loads": [_check_dict(w) for w in v.loads]}


@app.command("tune")
def tune_cmd(
    config: Path = typer.Argument(..., help="YAML design problem whose spec the controller must meet"),
    controller: Path = typer.Option(..., "--controller", help="controller.json of `synth run` (or a controller file)"),
    form: str = typer.Option("discrete", "--form", help="which form of controller.json to start from"),
    loads: str = typer.Option("1,0", "--loads", help="trailer loads whose spec the tuning holds"),
    out: Path = typer.Option(None, "--out", help="output folder (default: results/tuned/<name>)"),
    max_iter: int = typer.Option(None, "--max-iter", min=1,
                                 help="SLSQP iterations (default 150; a schedule: schedule.max_iter)"),
    max_sensitivity: float = typer.Option(2.5, "--max-sensitivity", help="input-sensitivity peak bound"),
    optimizer: str = typer.Option(None, "--optimizer",
                                  help="slsqp (plain scipy SLSQP; default for one fixed controller), trust-region "
                                       "(feasibility first; default for a schedule) or refine (one fixed controller: "
                                       "the refinement stage of design.refine at the first of --loads, the others "
                                       "held stable with the sensitivity bound, or every limit with "
                                       "--hold-limits)"),
    hold_limits: bool = typer.Option(False, "--hold-limits",
                                     help="--optimizer refine: hold every limit at every load of --loads (each "
                                          "load's pulses, k-sigma and noise-force bounds and |S|, checked "
                                          "independently at each), not only stability and |S| beyond the first; "
                                          "the comfort objective stays the first load's"),
    max_minutes: float = typer.Option(None, "--max-minutes", min=0.01,
                                      help="wall-clock budget of the trust-region optimizer, minutes"),
    start_schedule: Path = typer.Option(None, "--start-schedule",
                                        help="a schedule: start from this controller_scheduled.json instead of "
                                             "the constant schedule of --controller (which stays the fixed "
                                             "comparison)"),
    only_loads: str = typer.Option(None, "--only-loads",
                                   help="a schedule with refined knots: design only the knots at these loads "
                                        "(comma separated), keeping the others of --start-schedule"),
    limit: list[Path] = typer.Option(None, "--limit", help="limit.json files or folders (default: results/limit/)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no stage lines or progress indicator"),
) -> None:
    """Tune a realized digital controller (same order, same Ts) to hold every limit at the given loads
    with the best comfort, then evaluate it independently beside the start and the limits.

    Exit code 0: every limit held at every evaluated load (Table 7 power references apart); 4: a limit
    missed; 3: an unstable loop; 1: bad input or a failed stage.
    """
    from synth.benchmark.attainable import attainable
    from synth.benchmark.config import load_config
    from synth.exceptions import SynthError
    from synth.realize.export import controller_to_c, controller_to_dict
    from synth.benchmark.limit import LimitProblem
    from synth.benchmark.pipeline import DesignEvaluation, evaluate_controllers
    from synth.benchmark.config import config_hash
    from synth.results import (
        atomic_write,
        evaluation_dict,
        folder_writer,
        read_limit_records,
        to_jsonable,
        versions,
        write_json,
    )
    from synth.benchmark.tune import tune
    from synth.cli.common import Stages, captured_warnings, fail_error, interruptible, output_dir

    start = time.perf_counter()
    load_list = _loads(loads)
    from synth.benchmark.tune import OPTIMIZERS

    if optimizer is not None and optimizer not in OPTIMIZERS + ("refine",):
        raise typer.BadParameter(f"--optimizer must be one of {list(OPTIMIZERS) + ['refine']}, got {optimizer!r}")
    max_seconds = None if max_minutes is None else 60.0 * max_minutes
    try:
        cfg = load_config(config)
    except SynthError as exc:
        fail_error(exc)
    if optimizer is None:
        optimizer = default_optimizer(cfg)
    if hold_limits and optimizer != "refine":
        raise typer.BadParameter(f"--hold-limits needs --optimizer refine (got --optimizer {optimizer})")
    if optimizer == "refine" and cfg.schedule is not None:
        raise typer.BadParameter("--optimizer refine tunes one fixed controller; a schedule's knots are refined with "
                                 "schedule.knots: refine in the config")
    if start_schedule is not None and cfg.schedule is None:
        raise typer.BadParameter(f"--start-schedule needs a config with a schedule: section ({config} has none)")
    if cfg.schedule is not None:  # truck.load is a range: one load-scheduled controller K(θ)
        K0 = _read_controller(controller, form)
        Ks_start = None if start_schedule is None else _read_schedule(start_schedule, float(K0.dt))
        outdir = output_dir(out or Path("results") / "scheduled" / cfg.name, option="--out" if out else "name")
        _tune_schedule(cfg, config, controller, form, K0, outdir, quiet=quiet, start=start,
                       max_iter=cfg.schedule.max_iter if max_iter is None else max_iter, method=optimizer,
                       max_seconds=max_seconds, Ks_start=Ks_start, start_source=start_schedule,
                       only=None if only_loads is None else _loads(only_loads, "--only-loads"))
        return
    outdir = output_dir(out or Path("results") / "tuned" / cfg.name, option="--out" if out else "name")
    K0 = _read_controller(controller, form)
    with interruptible(outdir):  # SIGINT / SIGTERM: exit 130, the old folder kept
        say = Stages(quiet=quiet, console=console)
        try:
            with say, captured_warnings() as diagnostics:
                Ts = float(K0.dt)
                problems = [LimitProblem.from_config(cfg, load=L).digital(Ts, max_sensitivity=None) for L in load_list]
                say(f"tuning a {K0.nstates}-state controller at Ts = {1e3 * Ts:.2f} ms for loads {list(load_list)}")
                if optimizer == "refine":
                    max_iter = 25 if max_iter is None else max_iter
                    res = _refine_fixed(K0, problems, cfg, max_iter=max_iter, max_sensitivity=max_sensitivity,
                                        max_seconds=max_seconds, progress=say, hold_limits=hold_limits)
                else:
                    max_iter = 150 if max_iter is None else max_iter
                    res = tune(K0, problems, max_iter=max_iter, max_sensitivity=max_sensitivity, method=optimizer,
                               max_seconds=max_seconds,
                               progress=_every_tenth(say))
                say("evaluating the start and the tuned controller against every limit (independent path)")
                ev = evaluate_controllers(cfg, {"start": K0, "tuned": res.controller}, progress=say)
        except SynthError as exc:
            fail_error(exc)
        records, warnings = read_limit_records(limit or [DEFAULT_LIMIT_DIR])
        for w in warnings:
            console.print(f"[yellow]warning:[/yellow] {escape(w)}", highlight=False)
        tuned_ev = DesignEvaluation(
            evaluations=tuple(("discrete", L, e) for f, L, e in ev.evaluations if f == "tuned"),
            instabilities=tuple(("discrete", L, m) for f, L, m in ev.instabilities if f == "tuned"),
        )
        att = attainable(cfg, tuned_ev, records)
        per_load = _per_load(ev, cfg.evaluation.roads[0], passive_per_load=False)
        summary = {
            "source": str(config), "config_hash": config_hash(cfg), "controller_source": str(controller),
            "form": form, "order": res.controller.nstates, "Ts": Ts, "loads": list(load_list),
            "method": {**res.optimizer, "max_iter": max_iter, "max_seconds": max_seconds,
                       "max_sensitivity": max_sensitivity, "iterations": res.iterations, "message": res.message,
                       "feasible_on_design_model": res.feasible, "seconds": res.seconds,
                       "history": list(res.history)},
            "design_model": {str(L): {"comfort": res.comfort[L], "passive": res.passive[L],
                                      "constraints": {k: {"start": a, "tuned": b, "bound": c}
                                                      for k, (a, b, c) in res.constraints[L].items()}}
                             for L in res.loads},
            "evaluation": per_load,
            "evaluation_figures": evaluation_dict(ev),
            "attainable": att.to_dict(),
            "warnings": list(diagnostics),
            "seconds": time.perf_counter() - start, "versions": versions(),
        }
        h, c = controller_to_c(res.controller, "synth_ctrl")
        with folder_writer(outdir) as tmp:  # the folder as a whole: old or new, never a mix
            write_json(tmp / "tune.json", to_jsonable(summary))
            write_json(tmp / "controller_tuned.json", controller_to_dict(res.controller))
            atomic_write(tmp / "synth_ctrl.h", h)
            atomic_write(tmp / "synth_ctrl.c", c)
        _echo_per_load(per_load, ("start", "tuned"), failed=True)
        for line in att.lines():
            typer.echo(line)
        console.print(f"wrote {outdir}/tune.json, controller_tuned.json, synth_ctrl.h, synth_ctrl.c")
        if tuned_ev.instabilities:
            raise typer.Exit(EXIT_UNSTABLE)
        raise typer.Exit(EXIT_OK if tuned_ev.passed_limits else EXIT_MISSES_SPEC)


def _every_tenth(say):
    """A progress callback that passes on every tenth optimizer iteration line (``"iteration 10: ..."``,
    also prefixed ``"theta θ: "`` for a vertex knot) and every other line (``"vertex ..."``) to `say`."""

    def progress(m: str) -> None:
        inner = m.split(": ", 1)[-1] if m.startswith("theta") else m
        head = inner.split(":")[0]
        if not head.startswith("iteration") or head.endswith("0"):
            say(m)

    return progress


def _tune_schedule(cfg, config: Path, controller: Path, form: str, K0, outdir: Path, *, quiet: bool, start: float,
                   max_iter: int, method: str = "trust-region", max_seconds: float | None = None,
                   Ks_start=None, start_source: Path | None = None, only=None) -> None:
    """`synth tune` of a config with a load range and a ``schedule:`` section (synth.benchmark.schedule):
    the affine schedule started from the fixed controller `K0`, tuned at ``schedule.loads``, certified
    stable on the range, and evaluated (independent path) at every schedule load beside `K0`."""
    from synth.benchmark.config import config_hash
    from synth.benchmark.limit import LimitProblem
    from synth.benchmark.schedule import (certify, evaluate_schedule, sensitivity_profile, start_schedule,
                                         tune_scheduled, tune_vertices)
    from synth.benchmark.spec import measurement_quantizers
    from synth.cli.common import Stages, captured_warnings, fail_error, interruptible
    from synth.exceptions import SynthError
    from synth.realize.export import controller_to_dict, scheduled_controller_to_c, scheduled_controller_to_dict
    from synth.results import atomic_write, evaluation_dict, folder_writer, to_jsonable, versions, write_json

    sch = cfg.schedule
    loads = [float(x) for x in sch.loads]
    with interruptible(outdir):
        say = Stages(quiet=quiet, console=console)
        try:
            with say, captured_warnings() as diagnostics:
                Ts = float(K0.dt)
                Ks0 = start_schedule(K0)[0] if Ks_start is None else Ks_start
                problems = [LimitProblem.from_config(cfg, load=L).digital(Ts, max_sensitivity=None) for L in loads]
                if sch.form == "vertices":
                    say(f"tuning a {K0.nstates}-state schedule with a knot per load at Ts = {1e3 * Ts:.2f} ms, "
                        f"loads {loads} (each knot at its own load)")
                    res = tune_vertices(Ks0, problems, max_iter=max_iter, max_sensitivity=sch.max_sensitivity,
                                        method=method, max_seconds=max_seconds, knots=sch.knots,
                                        interior=sch.interior, order=sch.order, continuation=sch.continuation,
                                        only=only,
                                        quantizers=measurement_quantizers(dict(cfg.noise.ranges)),
                                        progress=say if sch.knots == "refine" else _every_tenth(say))
                else:
                    say(f"tuning a {K0.nstates}-state schedule x0 + θ x1 at Ts = {1e3 * Ts:.2f} ms for loads {loads}")
                    res = tune_scheduled(Ks0, problems, max_iter=max_iter, max_sensitivity=sch.max_sensitivity,
                                         method=method, max_seconds=max_seconds, progress=say)
                say(f"certifying stability for every θ in {list(cfg.truck.load_range)}")
                cert = certify(res.controller, delay_samples=cfg.discretization.delay_samples,
                               factors=dict(cfg.truck.factors) or None, grid_points=sch.certify_grid,
                               check_points=sch.check_points, max_depth=sch.certify_depth)
                lo, hi = cfg.truck.load_range
                th_check = np.linspace(lo, hi, sch.check_points)
                say(f"input-sensitivity peak of K(θ) on {th_check.size} loads (certified H∞ norm, independent path)")
                sens, sens_design = (sensitivity_profile(res.controller, th, delay_samples=cfg.discretization.delay_samples,
                                                         factors=dict(cfg.truck.factors) or None)
                                     for th in (th_check, loads))
                say(f"  largest {np.max(sens):.4g} at θ = {th_check[int(np.argmax(sens))]:.4g} (bound "
                    f"{sch.max_sensitivity:g}: {'held' if np.max(sens) <= sch.max_sensitivity else 'EXCEEDED'})")
                say("evaluating the fixed start and K(θ) at every schedule load (independent path)")
                ev = evaluate_schedule(cfg, {"fixed": K0, "scheduled": res.controller}, loads, progress=say)
        except SynthError as exc:
            fail_error(exc)
        per_load = _per_load(ev, cfg.evaluation.roads[0], passive_per_load=True)
        summary = {
            "source": str(config), "config_hash": config_hash(cfg), "controller_source": str(controller),
            "form": form, "order": K0.nstates, "Ts": Ts, "load_range": list(cfg.truck.load_range), "loads": loads,
            "start_schedule_source": None if start_source is None else str(start_source),
            "method": {"parametrization": ("real modal form, x(theta) = x0 + theta x1 (synth.benchmark.schedule)"
                                           if sch.form == "affine" else "real modal form, piecewise linear in theta "
                                           "with a knot per design load, each designed at its own load "
                                           "(synth.benchmark.schedule.tune_vertices)"),
                       **res.optimizer, "max_iter": max_iter, "max_seconds": max_seconds,
                       "max_sensitivity": sch.max_sensitivity, "iterations": res.iterations, "message": res.message,
                       "feasible_on_design_model": res.feasible, "seconds": res.seconds,
                       "history": list(res.history)},
            "design_model": {str(L): {"comfort_start": res.comfort[L][0], "comfort": res.comfort[L][1],
                                      "passive": res.passive[L], "closest_constraint": list(res.worst[L])}
                             for L in res.loads},
            "certificate": {"certified": cert.certified, "grid_points": int(cert.grid.size),
                            "largest_contraction": float(cert.contraction.max()),
                            "lipschitz_source": cert.lipschitz_source, "failed_cells": [list(c) for c in cert.failed],
                            "check_points": int(cert.check_theta.size), "check_max_spectral_radius": cert.max_radius},
            "sensitivity_check": {"loads": int(th_check.size), "bound": float(sch.max_sensitivity),
                                  "max": float(np.max(sens)), "at_load": float(th_check[int(np.argmax(sens))]),
                                  "held": bool(np.max(sens) <= sch.max_sensitivity),
                                  "at_design_loads": {str(L): float(v) for L, v in zip(loads, sens_design)},
                                  "method": "certified H-infinity norm of the sampled loop with the delay "
                                            "(synth.benchmark.schedule.sensitivity_profile)"},
            "evaluation": per_load,
            "evaluation_figures": evaluation_dict(ev),
            "warnings": list(diagnostics),
            "seconds": time.perf_counter() - start, "versions": versions(),
        }
        h, c = scheduled_controller_to_c(res.controller, "synth_sched")
        with folder_writer(outdir) as tmp:
            write_json(tmp / "schedule.json", to_jsonable(summary))
            write_json(tmp / "controller_scheduled.json", scheduled_controller_to_dict(res.controller))
            write_json(tmp / "controller_fixed.json", controller_to_dict(K0))
            atomic_write(tmp / "synth_sched.h", h)
            atomic_write(tmp / "synth_sched.c", c)
        _echo_per_load(per_load, ("fixed", "scheduled"), failed=False)
        typer.echo(f"stability for every θ in {list(cfg.truck.load_range)}: "
                   f"{'certified' if cert.certified else 'NOT certified'} ({cert.grid.size} points, Lipschitz "
                   f"{cert.lipschitz_source}); independent check: largest spectral radius {cert.max_radius:.6f} "
                   f"on {cert.check_theta.size} points")
        console.print(f"wrote {outdir}/schedule.json, controller_scheduled.json, controller_fixed.json, "
                      "synth_sched.h, synth_sched.c")
        sched = [e for f, _, e in ev.evaluations if f == "scheduled"]
        if any(f == "scheduled" for f, _, _ in ev.instabilities) or not cert.checked_stable:
            raise typer.Exit(EXIT_UNSTABLE)
        ok = cert.certified and len(sched) == len(loads) and all(e.passed_limits for e in sched)
        raise typer.Exit(EXIT_OK if ok else EXIT_MISSES_SPEC)


def _per_load(ev, road: str, *, passive_per_load: bool) -> dict:
    """Comfort and limit verdicts per load and controller form of an evaluation, for the summary.

    The passive comfort is written once per load (``passive_per_load``: the scheduled tune, whose
    forms share the load's passive truck) or in every form's entry (the fixed tune)."""
    per_load: dict = {}
    for f, L, e in ev.evaluations:
        c = e.figure("rms_acc_cabin_w", load=L, road=road)
        per_load.setdefault(str(L), {"passive": c.passive_value} if passive_per_load else {})[f] = {
            "comfort": c.value, **({} if passive_per_load else {"passive": c.passive_value}),
            "improvement": c.improvement,
            "holds_limits_except_power_references": e.passed_limits, "holds_every_limit": e.passed,
            "failed": sorted(f"{x.name}@{x.scenario.pulse or x.scenario.road}" for x in e.failures),
        }
    for f, L, m in ev.instabilities:
        per_load.setdefault(str(L), {})[f] = {"unstable": m}
    return per_load


def _echo_per_load(per_load: dict, forms: tuple[str, ...], *, failed: bool) -> None:
    """One line per load and controller form: comfort against passive and the limits verdict (with the
    failed limits, power references apart, when `failed`)."""
    from synth.benchmark.report import format_change

    for L, entry in per_load.items():
        for f in forms:
            r = entry.get(f)
            if r is None:
                continue
            if "unstable" in r:
                typer.echo(f"load {L}, {f}: UNSTABLE ({r['unstable'][:80]})")
                continue
            held = r["holds_limits_except_power_references"]
            passive = r["passive"] if "passive" in r else entry["passive"]
            line = (f"load {L}, {f}: comfort {r['comfort']:.4f} m/s² ({format_change(r['comfort'], passive)} "
                    f"vs passive), every limit held but the power references: {'yes' if held else 'NO'}")
            if failed and not held:
                line += f" ({', '.join(x for x in r['failed'] if 'power' not in x)[:160]})"
            typer.echo(line)


@app.command("schedule-plot")
def schedule_plot_cmd(
    scheduled: Path = typer.Option(..., "--scheduled", help="schedule.json of a scheduled `synth tune`"),
    fixed: Path = typer.Option(None, "--fixed", help="tune.json of a fixed `synth tune` (the robust baseline)"),
    limit: list[Path] = typer.Option(None, "--limit", help="limit.json files or folders (default: results/limit/)"),
    out: Path = typer.Option(..., "--out", help="PNG to write"),
    start_label: str = typer.Option("fixed start", "--start-label",
                                    help="legend of the schedule's fixed start controller (e.g. what it was "
                                         "designed for: 'fixed start (loaded default)')"),
) -> None:
    """Comfort against the trailer load θ: passive, the fixed start, the robust fixed baseline, the
    scheduled K(θ) and the continuous limits of performance found (open markers: a limit missed)."""
    import json

    from synth.benchmark.schedule_report import comfort_series, comfort_vs_load_png, limit_series, passive_series
    from synth.cli.common import fail, fail_error
    from synth.exceptions import SynthError
    from synth.results import atomic_write, read_limit_records

    def read(path: Path, option: str) -> dict:
        try:
            return json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            fail(f"{option} {path}: cannot be read as JSON ({exc})")

    try:
        sch = read(scheduled, "--scheduled")
        series = [passive_series(sch, what=str(scheduled)),
                  comfort_series(sch, "fixed", start_label, what=str(scheduled))]
        if fixed is not None:
            series.append(comfort_series(read(fixed, "--fixed"), "tuned", "robust fixed baseline", what=str(fixed)))
        series.append(comfort_series(sch, "scheduled", "scheduled K(θ)", what=str(scheduled)))
        records, warnings = read_limit_records(limit or [DEFAULT_LIMIT_DIR])
        for w in warnings:
            console.print(f"[yellow]warning:[/yellow] {escape(w)}", highlight=False)
        lim = limit_series(records)
        if lim.loads:
            series.append(lim)
        png = comfort_vs_load_png(series, title="weighted cabin RMS against the trailer load "
                                                "(evaluation, 12-bit, delay)")
    except SynthError as exc:
        fail_error(exc)
    atomic_write(out, png)
    console.print(f"wrote {out} ({', '.join(s.label for s in series)})")
