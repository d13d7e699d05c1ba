"""``synth sweep config.yaml``: a Pareto sweep over objective weights and bounds."""

from __future__ import annotations

import sys
from pathlib import Path

import typer
from rich.console import Console

from synth.cli import app

#: exit codes of ``synth sweep``
EXIT_OK = 0            # every point computed and ok
EXIT_ERROR = 1         # bad input (config, sweep section, runner, scheduler)
EXIT_SOME_FAILED = 2   # the sweep finished but some points failed (recorded with their reason)

console = Console(stderr=True, soft_wrap=True)


@app.command("sweep")
def sweep(
    config: Path = typer.Argument(..., help="YAML problem with a 'sweep:' section, e.g. problems/sweep_default.yaml"),
    out: Path = typer.Option(None, "--out", help="sweep folder (default: results/sweeps/<name>)"),
    workers: int = typer.Option(0, "--workers", "-j", help="worker processes (0: every core; 1: in this process)"),
    scheduler: str = typer.Option(None, "--scheduler", help="Dask distributed scheduler address, tcp://host:port"),
    runner: str = typer.Option("synth.benchmark.sweep:design_point", "--runner",
                               help="point runner 'module:function' (default: the truck pipeline)"),
    no_eval: bool = typer.Option(False, "--no-eval", help="skip the benchmark evaluation of each point"),
    retry_failed: bool = typer.Option(False, "--retry-failed", help="recompute points recorded as failed"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress bar"),
    limit: list[Path] = typer.Option(
        None, "--limit",
        help="limit.json of `synth limit`, or a folder searched for them (repeatable; default: results/limit/); "
        "the limits of the problem are drawn beside the benchmark front (spec_front.png)",
    ),
) -> None:
    """Run (or resume) a sweep: one design per point, in parallel; write front.csv, front.json, pareto.png
    and, for an evaluated sweep, spec_front.png (realized comfort against the worst pulse working-space /
    tire ratio, beside the passive truck and the limits of performance).

    Finished points are kept in <out>/points/<key>.json and skipped on a rerun. Exit code 0: every
    point ok; 2: some points failed (infeasible, unverified, solver error; see front.csv);
    1: bad input (or the folder is in use by another sweep); 130: interrupted (SIGINT / SIGTERM),
    every finished point recorded.
    """
    import os
    import signal

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from synth.benchmark.config import load_config
    from synth.exceptions import SynthError
    from synth.benchmark.sweep import SweepInterrupted, run_sweep
    from synth.cli.common import EXIT_INTERRUPTED, fail, limit_records, output_dir

    try:
        cfg = load_config(config)
    except SynthError as exc:
        console.print(f"[red]error:[/red] {exc}")
        raise typer.Exit(EXIT_ERROR) from None
    if cfg.sweep is None:
        console.print(f"[red]error:[/red] {config}: no 'sweep:' section (expected sweep: {{axes: [...]}})")
        raise typer.Exit(EXIT_ERROR)
    if workers < 0:
        console.print(f"[red]error:[/red] --workers must be >= 0, got {workers}")
        raise typer.Exit(EXIT_ERROR)
    records_of_limits = limit_records(limit, console)
    outdir = output_dir(out or (Path(cfg.output) if cfg.output else Path("results") / "sweeps" / cfg.name),
                        option="--out" if out else ("output" if cfg.output else "name"))
    bar = Progress(
        TextColumn("[bold]sweep[/bold] {task.description}"), BarColumn(), MofNCompleteColumn(),
        TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), console=console,
        disable=quiet or not console.is_terminal and os.environ.get("SYNTH_PROGRESS") != "1",
    )
    task = {}

    def start(done: int, total: int) -> None:
        task["id"] = bar.add_task(cfg.name, total=total, completed=done)
        if done:
            console.print(f"resuming: {done} of {total} points already recorded in {outdir}/points/")

    def progress(rec, done: int, total: int) -> None:
        bar.update(task["id"], completed=done)
        if rec.status != "ok":
            reason = (rec.reason or "").splitlines()[0][:160]
            bar.console.print(f"[yellow]point {rec.index} {rec.params}: {rec.status}[/yellow] {reason}")
        elif bar.disable and not quiet:  # no live bar (not a terminal): one line per point
            console.print(f"point {rec.index} {rec.params}: ok, {rec.seconds:.1f} s ({done}/{total})")

    def terminate(signum, frame):  # SIGTERM: the same orderly stop as SIGINT
        raise KeyboardInterrupt

    old_term = signal.signal(signal.SIGTERM, terminate)
    # a sweep started in the background by a non-interactive shell inherits SIGINT ignored
    old_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with bar:
            res = run_sweep(
                cfg, outdir, workers=workers or None, scheduler=scheduler, runner=runner, evaluate=not no_eval,
                retry_failed=retry_failed, progress=progress, start=start, limit_records=records_of_limits,
            )
    except SweepInterrupted as exc:
        console.print(f"[yellow]interrupted:[/yellow] {exc}")
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except KeyboardInterrupt:  # before the folder was set up
        console.print("[yellow]interrupted:[/yellow] stopped before any point was computed")
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except SynthError as exc:
        fail(f"{type(exc).__name__}: {exc}")
    finally:
        signal.signal(signal.SIGTERM, old_term)
        signal.signal(signal.SIGINT, old_int)
    n_nd = sum(res.nondominated)
    typer.echo(
        f"{cfg.name}: {len(res.points)} points ({res.computed} computed, {res.skipped} already recorded), "
        f"{len(res.failed)} failed, {n_nd} nondominated on ({', '.join(res.front)}); {res.seconds:.1f} s"
    )
    written = [f for f in ("pareto.png", "spec_front.png") if (outdir / f).exists()]
    console.print(f"wrote {outdir}/front.csv, front.json" + "".join(f", {f}" for f in written))
    raise typer.Exit(EXIT_SOME_FAILED if res.failed else EXIT_OK)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
