"""Shared pieces of the subcommands: one-line errors, early output checks, stage progress, warnings.

- :func:`fail` / :func:`fail_error`: one line on stderr, exit 1, no traceback;
- :func:`output_dir`: an output folder checked for writability before any computation;
- :class:`Stages`: stage lines and a live indicator (rich) on stderr while a long stage runs;
- :func:`captured_warnings`: Python warnings (e.g. the solver's "Solution may be inaccurate")
  recorded for the results instead of leaking to the terminal.
"""

from __future__ import annotations

import contextlib
import os
import time
import warnings
from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape

__all__ = ["DEFAULT_LIMIT_DIR", "EXIT_ERROR", "EXIT_INTERRUPTED", "err_console", "fail", "fail_error", "limit_records", "output_dir",
           "Stages", "captured_warnings", "interruptible"]

EXIT_ERROR = 1
#: exit code after SIGINT / SIGTERM (128 + SIGINT, the shell's convention)
EXIT_INTERRUPTED = 130
#: where ``synth run`` and ``synth sweep`` look for limit records (``synth limit``'s default output) without ``--limit``
DEFAULT_LIMIT_DIR = Path("results") / "limit"

err_console = Console(stderr=True, soft_wrap=True, highlight=False)


def _one_line(text: str) -> str:
    return " ".join(part.strip() for part in str(text).splitlines() if part.strip())


def fail(message: str, code: int = EXIT_ERROR) -> None:
    """Print ``error: <message>`` on stderr and exit with ``code`` (no traceback)."""
    err_console.print(f"[red]error:[/red] {escape(message)}")
    raise typer.Exit(code)


def limit_records(sources: list[Path] | None, console: Console) -> list:
    """The limit records a command sets its designs beside: ``--limit`` files / folders (each must exist:
    :func:`fail` names the first that does not), else :data:`DEFAULT_LIMIT_DIR`; a file that cannot be
    read is a warning line on `console` and skipped (:func:`synth.results.read_limit_records`)."""
    from synth.results import read_limit_records

    for p in sources or ():
        if not p.exists():
            fail(f"--limit {p}: no such file or folder (expected a limit.json or a folder of them)")
    records, warnings = read_limit_records(sources or [DEFAULT_LIMIT_DIR])
    for w in warnings:
        console.print(f"[yellow]warning:[/yellow] {escape(w)}", highlight=False, soft_wrap=True)
    return records


def fail_error(exc: BaseException, code: int = EXIT_ERROR) -> None:
    """:func:`fail` with a :class:`~synth.exceptions.SynthError`: its type and message.

    A :class:`~synth.exceptions.ConfigError` keeps its list of problems (one line each); any
    other message is put on one line.
    """
    from synth.exceptions import ConfigError

    text = str(exc) if isinstance(exc, ConfigError) else f"{type(exc).__name__}: {_one_line(exc)}"
    fail(text, code)


def output_dir(path: str | Path, *, option: str = "--out") -> Path:
    """The output folder ``path``, checked (before any computation) that it can be written.

    Exits with one line (:func:`fail`) when ``path`` is a file, lies under a file or its folder is
    not writable (read-only mount, ``/sys``); see :func:`synth.results.check_output_dir`.
    """
    from synth.exceptions import SynthError
    from synth.results import check_output_dir

    try:
        check_output_dir(path, option=option)
    except SynthError as exc:
        fail(str(exc))
    return Path(path)


class Stages:
    """Stage lines and a live indicator on stderr: ``stages(msg)`` starts a stage.

    Each stage prints one line (elapsed time and the message); on a terminal a spinner with the
    stage's elapsed time runs under it until the next stage or the end.  ``quiet`` prints nothing;
    without a terminal only the stage lines are printed (no live indicator), unless
    ``SYNTH_PROGRESS=1``.

    Use as a context manager around the computation; pass the instance as ``progress=``.
    """

    def __init__(self, *, quiet: bool = False, console: Console | None = None):
        self.console = console or err_console
        self.quiet = quiet
        self.live = not quiet and (self.console.is_terminal or os.environ.get("SYNTH_PROGRESS") == "1")
        self.start = time.perf_counter()
        self._progress = None
        self._task = None

    def __enter__(self) -> Stages:
        if self.live:
            from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

            self._progress = Progress(SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn(),
                                      console=self.console, transient=True)
            self._progress.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None

    def __call__(self, msg: str) -> None:
        if self.quiet:
            return
        line = f"[dim]{time.perf_counter() - self.start:6.1f} s[/dim]  {escape(msg)}"
        if self._progress is not None:
            self._progress.console.print(line, soft_wrap=True, highlight=False)
            if self._task is not None:
                self._progress.remove_task(self._task)
            self._task = self._progress.add_task(escape(msg[:70]), total=None)
        else:
            self.console.print(line, soft_wrap=True, highlight=False)


@contextlib.contextmanager
def captured_warnings():
    """Collect the Python warnings raised inside the block as strings (instead of printing them).

    Yields a list that is filled with ``"<Category>: <message>"`` lines, each distinct line once.
    """
    out: list[str] = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            yield out
        finally:
            for w in caught:
                line = f"{w.category.__name__}: {_one_line(w.message)}"
                if line not in out:
                    out.append(line)


@contextlib.contextmanager
def interruptible(outdir: str | Path):
    """SIGINT and SIGTERM stop the block in order: exit 130 with one line on the state of ``outdir``.

    SIGTERM is turned into the same ``KeyboardInterrupt`` as SIGINT (by default it would end the
    process at once, leaving a half-written temporary folder), so a result folder being written
    (:func:`synth.results.folder_writer`) is discarded and the old one kept.
    """
    import signal

    def terminate(signum, frame):
        raise KeyboardInterrupt

    old_term = signal.signal(signal.SIGTERM, terminate)
    old_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    except KeyboardInterrupt:
        err_console.print(f"[yellow]interrupted:[/yellow] {escape(str(outdir))} holds the previous complete "
                          "results (if any) or the new complete ones, never a mix")
        raise typer.Exit(EXIT_INTERRUPTED) from None
    finally:
        signal.signal(signal.SIGTERM, old_term)
        signal.signal(signal.SIGINT, old_int)
