"""``synth limit config.yaml``: the limit of performance of a problem (convex Youla design)."""

from __future__ import annotations

import time
from pathlib import Path

import typer
from rich.console import Console

from synth.cli import app

EXIT_OK = 0  # limit computed and its controller verified
EXIT_ERROR = 1  # bad input, infeasible or solver failure
EXIT_UNVERIFIED = 3  # the realized K(Q) fails its verification (unstable, mismatch, peaks)

console = Console(stderr=True)


def _sizes(text: str) -> tuple[int, ...]:
    try:
        sizes = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise typer.BadParameter(f"--basis must be comma-separated integers, got {text!r}") from None
    if not sizes or min(sizes) < 1:
        raise typer.BadParameter(f"--basis sizes must be >= 1, got {text!r}")
    return sizes


@app.command("limit")
def limit_cmd(
    config: Path = typer.Argument(..., help="YAML design problem, e.g. problems/default.yaml"),
    out: Path = typer.Option(None, "--out", help="output folder (default: results/limit/<name>)"),
    basis: str = typer.Option("10,20,30", "--basis", help="poles per measurement channel, one solve per size"),
    load: float = typer.Option(None, "--load", help="override truck.load of the config"),
    realize: bool = typer.Option(False, "--realize", help="also reduce, discretize and evaluate the controller"),
    order: int = typer.Option(None, "--order", min=0, max=14,
                              help="digital limit: controller run at Ts(order) of eq. 4 with the one-sample delay"),
    sample_time: float = typer.Option(None, "--sample-time", help="digital limit at this Ts [s] (instead of --order)"),
    max_sensitivity: float = typer.Option(2.0, "--max-sensitivity",
                                          help="digital limit: bound on the input sensitivity (disk margin 1/M)"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no stage lines or progress indicator"),
) -> None:
    """Minimal weighted-comfort RMS over all stabilizing LTI controllers subject to the spec.

    Writes limit.json (value, convergence history, binding constraints, verification) and the
    attaining controller (controller_limit.json).  Exit code 0: verified; 3: verification failed;
    1: bad input, infeasible or solver failure.
    """
    from synth.benchmark.config import load_config
    from synth.exceptions import SynthError
    from synth.realize.export import controller_to_dict
    from synth.benchmark.limit import LimitProblem, limit, realize_limit
    from synth.results import folder_writer, to_jsonable, versions, write_json
    from synth.cli.common import Stages, captured_warnings, fail_error, interruptible, output_dir

    sizes = _sizes(basis)
    if order is not None and sample_time is not None:
        raise typer.BadParameter("give --order or --sample-time, not both")
    start = time.perf_counter()
    try:
        cfg = load_config(config)
    except SynthError as exc:
        fail_error(exc)
    outdir = output_dir(out or Path("results") / "limit" / cfg.name, option="--out" if out else "name")
    with interruptible(outdir):  # SIGINT / SIGTERM: exit 130, the old folder kept
        say = Stages(quiet=quiet, console=console)
        realization, realization_error = None, None
        try:
            with say, captured_warnings() as diagnostics:
                problem = LimitProblem.from_config(cfg, load=load)
                if order is not None or sample_time is not None:
                    from synth.lti.discretize import sample_time as ts_of_order

                    Ts = ts_of_order(order) if order is not None else sample_time
                    problem = problem.digital(Ts, max_sensitivity=max_sensitivity)
                result = limit(problem, basis=sizes, progress=say)
                if realize:  # a failed realization is a finding about the limit controller, not a lost limit
                    say("realizing: reduction to n_c <= 14, Tustin, one-sample delay, 12-bit")
                    try:
                        realization = realize_limit(result)
                    except SynthError as exc:
                        realization_error = f"{type(exc).__name__}: {exc}"
                        console.print(f"[yellow]realization failed:[/yellow] {realization_error}")
        except SynthError as exc:  # InfeasibleError included: one line naming the bound(s)
            fail_error(exc)
        v = result.verification
        summary = {
            "source": str(config),
            "problem": {k: getattr(problem, k) for k in problem.__dataclass_fields__ if k != "road_filter"},
            "value": result.value,
            "passive": result.passive,
            "nominal": result.nominal,
            "improvement": result.improvement,
            "history": [h.__dict__ for h in result.history],
            "active": [a.__dict__ for a in result.active],
            "values": dict(result.values),
            "verification": None if v is None else {k: getattr(v, k) for k in v.__dataclass_fields__ if k != "evaluation"},
            "warnings": list(result.warnings) + [w for w in diagnostics if w not in result.warnings],
            "controller_order": result.controller.nstates,
            "seconds": time.perf_counter() - start,
            "versions": versions(),
        }
        if realization_error is not None:
            summary["realization"] = {"error": realization_error}
        if realization is not None:
            summary["realization"] = {
                k: getattr(realization, k)
                for k in ("order", "method", "Ts", "reduction_ok", "comfort_rms", "improvement", "worst_peak_ratio", "peak_force", "passed")
            }
            summary["realization"]["failed"] = {
                form: None if ev is None else sorted({f"{f.name}@{f.scenario.pulse or f.scenario.road}"
                                                       for f in ev.figures if f.passed is False})
                for form, ev in realization.evaluations.items()
            }
        written = ["limit.json", "controller_limit.json"]
        with folder_writer(outdir) as tmp:  # the folder as a whole: old or new, never a mix
            write_json(tmp / "limit.json", to_jsonable(summary))
            write_json(tmp / "controller_limit.json", controller_to_dict(result.controller))
            if realization is not None:
                write_json(tmp / "controller_realized.json", controller_to_dict(realization.discrete))
                written.append("controller_realized.json")
        if realization is not None:
            r = realization
            typer.echo(f"realized: n_c = {r.order} ({r.method}), Ts = {1e3 * r.Ts:.2f} ms, comfort "
                       f"{r.comfort_rms.get('discrete', float('nan')):.4g} m/s², worst pulse peak / limit "
                       f"{r.worst_peak_ratio.get('discrete', float('nan')):.3g}, every limit held: {r.passed.get('discrete')}")
        typer.echo(result.summary())
        console.print(f"wrote {outdir}/" + ", ".join(written))
        raise typer.Exit(EXIT_OK if (v is None or v.passed) else EXIT_UNVERIFIED)
