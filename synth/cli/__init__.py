"""Command-line interface: ``synth <command>``.

Each subcommand lives in its own module of this package and registers itself
on :data:`app`. Only the CLI and :mod:`synth.results` touch files.
"""

from __future__ import annotations

import importlib

import typer

app = typer.Typer(
    name="synth",
    help="Convex multiobjective controller synthesis with verified norms "
    "(flagship: the DAF tractor-semitrailer active suspension benchmark).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

def _version(value: bool) -> None:
    if value:
        from synth import __version__

        typer.echo(f"synth {__version__}")
        raise typer.Exit(0)


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                 help="print the version of synth and exit"),
) -> None:
    """Convex multiobjective controller synthesis with verified norms."""


# subcommand modules; a missing one (work in progress) is skipped
_COMMANDS = ["model", "run", "sweep", "regress", "limit", "tune"]  # (common: shared helpers)


def _register() -> None:
    for name in _COMMANDS:
        try:
            importlib.import_module(f"synth.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"synth.cli.{name}":
                raise


def main() -> None:
    """Console entry point."""
    _register()
    app()
