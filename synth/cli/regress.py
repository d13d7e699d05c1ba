"""``synth regress``: rerun the baseline problems and compare their achieved norms."""

from __future__ import annotations

import sys
from pathlib import Path

import typer
from rich.console import Console

from synth.cli import app

#: exit codes of ``synth regress``
EXIT_OK = 0          # every check passed (or baselines updated)
EXIT_ERROR = 1       # bad input, or a problem failed to run
EXIT_REGRESSION = 5  # a metric moved beyond its tolerance

console = Console(stderr=True, soft_wrap=True)


@app.command("regress")
def regress(
    baselines: Path = typer.Option(Path("results/baselines"), "--baselines", help="folder of baseline JSON files"),
    fast: bool = typer.Option(False, "--fast", help="only the problems marked fast (CI)"),
    update: bool = typer.Option(False, "--update", help="rewrite the baselines with the rerun values"),
    only: list[str] = typer.Option(None, "--only", help="only these baselines (file stem or problem name)"),
    add: Path = typer.Option(None, "--add", help="create a baseline for this problem file (runs it)"),
    mark_fast: bool = typer.Option(False, "--mark-fast", help="with --add: mark the new baseline fast"),
    runner: str = typer.Option("synth.benchmark.regress:design_metrics", "--runner", help="with --add: metric function"),
) -> None:
    """Rerun every problem of results/baselines/ and compare verified norms, poles, n_c, HSVs, figures.

    Exit code 0: all within tolerance; 5: a regression (the failing metrics are listed);
    1: bad input or a problem that failed to run.
    """
    from synth.benchmark.config import load_config
    from synth.exceptions import SynthError
    from synth.benchmark.regress import make_baseline, run_regression
    from synth.results import write_json

    if add is not None:
        from synth.cli.common import output_dir

        output_dir(baselines, option="--baselines")  # before the problem is run
        try:
            cfg = load_config(add)
            doc = make_baseline(str(add), fast=mark_fast, runner=runner, config=cfg)
        except SynthError as exc:
            console.print(f"[red]error:[/red] {type(exc).__name__}: {exc}")
            raise typer.Exit(EXIT_ERROR) from None
        path = write_json(baselines / f"{cfg.name}.json", doc)  # cfg.name is a checked folder name
        console.print(f"wrote {path} ({len(doc['metrics'])} metrics)")
        raise typer.Exit(EXIT_OK)
    try:
        reports = run_regression(baselines, fast=fast, update=update, only=only or None,
                                 progress=lambda m: console.print(f"[dim]running[/dim] {m}"))
    except SynthError as exc:
        console.print(f"[red]error:[/red] {exc}")
        raise typer.Exit(EXIT_ERROR) from None
    if not reports:  # run_regression refuses an empty selection; never pass with no checks
        console.print(f"[red]error:[/red] no baselines to run in {baselines}/" + (" marked fast" if fast else ""))
        raise typer.Exit(EXIT_ERROR)
    worst = EXIT_OK
    for r in reports:
        head = f"{r.baseline.name} ({r.problem}, {r.seconds:.1f} s)"
        if r.config_changed:
            console.print(f"[yellow]note:[/yellow] {r.problem} changed since its baseline (config hash differs)")
        if r.error is not None:
            console.print(f"[red]ERROR[/red] {head}: {r.error}")
            worst = EXIT_ERROR
            continue
        n = len(r.checks)
        if r.passed:
            typer.echo(f"PASS {head}: {n} metrics within tolerance" + (", baseline updated" if r.updated else ""))
        else:
            typer.echo(f"FAIL {head}: {len(r.failures)} of {n} metrics out of tolerance"
                       + (", baseline updated" if r.updated else ""))
            for c in r.failures:
                typer.echo(f"  {c.name}: baseline {c.baseline:.6g}, current {c.current:.6g} ({c.note})")
            if not update and worst == EXIT_OK:
                worst = EXIT_REGRESSION
        if r.new_metrics:
            console.print(f"[dim]{len(r.new_metrics)} new metric(s) not in the baseline (use --update)[/dim]")
    raise typer.Exit(worst)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
