"""``synth run config.yaml``: one design end to end."""

from __future__ import annotations

import sys
from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape

from synth.cli import app

#: exit codes of ``synth run``
EXIT_OK = 0              # verified and every limit held
EXIT_ERROR = 1           # bad input or a failed stage (config, solver, infeasible, realization)
EXIT_UNVERIFIED = 3      # a verified value exceeds its bound, or the realized loop is unstable
EXIT_MISSES_SPEC = 4     # verified, but at least one benchmark limit is missed

console = Console(stderr=True)


@app.command("run")
def run(
    config: Path = typer.Argument(..., help="YAML design problem, e.g. problems/default.yaml"),
    out: Path = typer.Option(None, "--out", help="output folder (default: results/runs/<name>)"),
    no_eval: bool = typer.Option(False, "--no-eval", help="skip the evaluation against the benchmark limits"),
    limit: list[Path] = typer.Option(
        None, "--limit",
        help="limit.json of `synth limit`, or a folder searched for them (repeatable; default: results/limit/); "
        "the design is reported as a share of the attainable improvement of every limit of its problem",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no stage lines or progress indicator"),
) -> None:
    """Design, verify, realize and evaluate one controller; write results, controller files and a report.

    A config with a load range and a ``schedule:`` section then designs one load-scheduled K(θ) from that
    controller (as ``synth tune``), written to ``<out>/schedule/``; the exit code is then the schedule's.

    Exit code 0: verified and every limit held; 4: verified but a limit is missed;
    3: verification failed (a bound exceeded or an unstable loop); 1: bad input or a failed stage.
    The output folder is checked before anything is computed and written as a whole (an
    interrupted run leaves the old folder or the new one, never a mix).
    """
    from synth.benchmark.attainable import attainable
    from synth.benchmark.config import load_config
    from synth.exceptions import SynthError, VerificationError
    from synth.benchmark.pipeline import run_design
    from synth.results import write_design
    from synth.cli.common import Stages, captured_warnings, fail_error, interruptible, limit_records, output_dir

    try:
        cfg = load_config(config)
    except SynthError as exc:
        fail_error(exc)
    records = limit_records(limit, console)
    outdir = output_dir(out or cfg.output or Path("results") / "runs" / cfg.name,
                        option="--out" if out else ("output" if cfg.output else "name"))
    stages = Stages(quiet=quiet, console=console)
    with interruptible(outdir):
        try:
            with stages, captured_warnings() as diagnostics:
                result = run_design(cfg, evaluate=not no_eval, progress=stages)
        except VerificationError as exc:
            console.print(f"verification failed: {escape(' '.join(str(exc).split()))}", highlight=False)
            raise typer.Exit(EXIT_UNVERIFIED) from None
        except SynthError as exc:
            fail_error(exc)
        att = attainable(cfg, result.evaluation, records)
        stages("writing the results folder")
        files = write_design(result, outdir, source=str(config), attainable=att, warnings=diagnostics)
    from synth.benchmark.report import summary_text

    typer.echo(summary_text(result))
    for line in att.lines():
        typer.echo(line)
    for file, reason in att.rejected:
        console.print(f"[dim]limit {escape(file)} not used: {escape(reason)}[/dim]", highlight=False, soft_wrap=True)
    if diagnostics:
        console.print(f"[dim]{len(diagnostics)} solver/library warning(s) recorded in summary.json "
                      "(solver.warnings)[/dim]")
    console.print(f"wrote {len(files)} files to {outdir}/")
    if not result.verified:
        raise typer.Exit(EXIT_UNVERIFIED)
    if cfg.schedule is not None:
        # a load range: the design above (at the range's upper end) is the fixed start of one load-scheduled
        # K(θ), designed, certified and evaluated at every schedule load as `synth tune` does; its exit code is
        # the run's (the fixed start need not hold the limits at the other loads)
        _schedule_stage(cfg, config, outdir, quiet=quiet)
    if result.meets_spec is False:
        raise typer.Exit(EXIT_MISSES_SPEC)
    raise typer.Exit(EXIT_OK)


def _schedule_stage(cfg, config: Path, outdir: Path, *, quiet: bool) -> None:
    """The ``schedule:`` section of a run: K(θ) from the run's discrete controller, written to
    ``<out>/schedule/`` (:func:`synth.cli.tune._tune_schedule`, which ends the command with its exit code)."""
    import time

    from synth.cli.common import output_dir
    from synth.cli.tune import _read_controller, _tune_schedule, default_optimizer

    controller = outdir / "controller.json"
    K0 = _read_controller(controller, "discrete")
    sch = cfg.schedule
    console.print(f"designing the load-scheduled controller from {controller} (schedule loads {list(sch.loads)})",
                  highlight=False)
    _tune_schedule(cfg, config, controller, "discrete", K0, output_dir(outdir / "schedule", option="--out"),
                   quiet=quiet, start=time.perf_counter(), max_iter=sch.max_iter,
                   method=default_optimizer(cfg))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
