"""``synth run config.yaml``: one design end to end."""

from __future__ import annotations

import sys
import time
from pathlib import Path

import typer
from rich.console import Console

from . import app

#: exit codes of ``synth run``
EXIT_OK = 0              # verified and every limit held
EXIT_ERROR = 1           # bad input or a failed stage (config, solver, infeasible, realization)
EXIT_UNVERIFIED = 3      # a verified value exceeds its bound, or the realized loop is unstable
EXIT_MISSES_SPEC = 4     # verified, but at least one benchmark limit is missed

console = Console(stderr=True)


def _progress():
    start = time.perf_counter()

    def say(msg: str) -> None:
        console.print(f"[dim]{time.perf_counter() - start:6.1f} s[/dim]  {msg}")

    return say


@app.command("run")
def run(
    config: Path = typer.Argument(..., help="YAML design problem, e.g. problems/default.yaml"),
    out: Path = typer.Option(None, "--out", help="output folder (default: results/runs/<name>)"),
    no_eval: bool = typer.Option(False, "--no-eval", help="skip the evaluation against the benchmark limits"),
) -> None:
    """Design, verify, realize and evaluate one controller; write results, controller files and a report.

    Exit code 0: verified and every limit held; 4: verified but a limit is missed;
    3: verification failed (a bound exceeded or an unstable loop); 1: bad input or a failed stage.
    """
    from ..config import load_config
    from ..exceptions import SynthError, VerificationError
    from ..pipeline import run_design
    from ..results import write_design

    try:
        cfg = load_config(config)
    except SynthError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(EXIT_ERROR) from None
    outdir = Path(out or cfg.output or Path("results") / "runs" / cfg.name)
    try:
        result = run_design(cfg, evaluate=not no_eval, progress=_progress())
    except VerificationError as exc:
        typer.echo(f"verification failed: {exc}", err=True)
        raise typer.Exit(EXIT_UNVERIFIED) from None
    except SynthError as exc:
        typer.echo(f"error: {type(exc).__name__}: {exc}", err=True)
        raise typer.Exit(EXIT_ERROR) from None
    files = write_design(result, outdir, source=str(config))
    from ..report import summary_text

    typer.echo(summary_text(result))
    console.print(f"wrote {len(files)} files to {outdir}/")
    if not result.verified:
        raise typer.Exit(EXIT_UNVERIFIED)
    if result.meets_spec is False:
        raise typer.Exit(EXIT_MISSES_SPEC)
    raise typer.Exit(EXIT_OK)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
