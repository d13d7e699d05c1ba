"""Running many independent tasks of a study: a local process pool or a Dask cluster.

General toolkit (no truck names, no benchmark numbers).  The application builds the tasks (argument
tuples of one picklable, module-level function) in the order it wants them run, and records each
result as it arrives (:mod:`synth.benchmark.sweep` writes one record per point, so an interrupted
study resumes).  On an interrupt (SIGINT, or SIGTERM turned into one) or any error, the results that
finished meanwhile are still recorded, then the workers are stopped at once and the exception goes on.
Pool workers ignore SIGINT (the parent records what finished, then stops them) and die with the parent.
"""

from __future__ import annotations

import importlib
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

from synth.exceptions import ParameterError

__all__ = ["import_callable", "worker_init", "run_pool", "connect", "run_dask"]


def import_callable(path: str, what: str, error: type[Exception] = ParameterError) -> Callable[..., Any]:
    """The callable named ``"module:function"`` (a sweep's point runner, a baseline's metric function).

    Parameters
    ----------
    path : str
        ``"module:function"``.
    what : str
        What it is, for the messages (``"runner"``, ``"baseline runner"``).
    error : exception class
        Raised on a bad `path` (the caller's vocabulary: ParameterError for an argument, ConfigError
        for a file).

    Raises
    ------
    error
        Not of the form ``"module:function"``, not importable, or not callable.
    """
    if not isinstance(path, str) or ":" not in path:
        raise error(f"{what} must be 'module:function', got {path!r}")
    mod, _, fn = path.partition(":")
    try:
        obj = getattr(importlib.import_module(mod), fn)
    except (ImportError, AttributeError) as exc:
        raise error(f"{what} {path!r} cannot be imported: {exc}") from None
    if not callable(obj):
        raise error(f"{what} {path!r} is not callable")
    return obj


def worker_init(parent: int) -> None:
    """Initializer of pool workers: leave SIGINT to the parent, die with the parent."""
    import signal
    import threading

    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent records what finished, then stops us
    try:  # Linux: the kernel kills this process when the parent dies (SIGKILL included)
        import ctypes
        import ctypes.util

        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - not Linux: the watch below does it
        pass
    if os.getppid() != parent:  # the parent died before prctl
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="synth-parent-watch", daemon=True).start()


def run_pool(tasks: Sequence[tuple[Any, ...]], fn: Callable[..., Any], n: int,
             record: Callable[[Any], None]) -> None:
    """Run ``fn(*task)`` for every task in `n` spawned worker processes, calling ``record(result)`` as each
    finishes (in the parent).

    Parameters
    ----------
    tasks : sequence of tuple
        Argument tuples, submitted in this order.
    fn : callable
        A module-level (picklable) function.
    n : int
        Worker processes (≥ 1).
    record : callable
        Called with each result; on an exception the results finished meanwhile are recorded first.
    """
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    ctx = mp.get_context("spawn")  # no fork of a process holding solver threads / a progress thread
    ex = ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=worker_init, initargs=(os.getpid(),))
    pending = set()
    try:
        pending = {ex.submit(fn, *task) for task in tasks}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                record(fut.result())
    except BaseException:
        # record what finished meanwhile, then stop the workers at once (not after their points)
        for fut in pending:
            fut.cancel()
        for fut in list(pending):
            if fut.done() and not fut.cancelled() and fut.exception() is None:
                record(fut.result())
        procs = list((getattr(ex, "_processes", None) or {}).values())
        ex.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            if proc.is_alive():
                proc.kill()
        for proc in procs:
            proc.join(timeout=5)
        raise
    ex.shutdown(wait=True)


def connect(scheduler: str, timeout: float) -> Any:
    """A Dask client of ``scheduler``; ParameterError (before anything is created) when it fails."""
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - dask is in the test and cluster extras
        raise ParameterError(
            "scheduler given but dask.distributed is not installed (pip install 'synth[cluster]')"
        ) from None
    try:
        return Client(scheduler, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ParameterError(f"scheduler {scheduler!r}: cannot connect within {timeout} s ({exc})") from None


def run_dask(tasks: Sequence[tuple[Any, ...]], fn: Callable[..., Any], client: Any, record: Callable[[Any], None],
             *, keys: Sequence[str]) -> None:
    """Run ``fn(*task)`` for every task on a Dask cluster (`client`, :func:`connect`), calling
    ``record(result)`` as each finishes; `keys` name the tasks (one per task, unique)."""
    from distributed import as_completed

    futures = [client.submit(fn, *task, key=key, pure=False) for task, key in zip(tasks, keys, strict=True)]
    try:
        for fut in as_completed(futures, loop=client.loop):
            record(fut.result())
    except BaseException:
        for fut in futures:  # record what finished meanwhile, then cancel the rest
            if fut.status == "finished":
                record(fut.result())
        client.cancel(futures)
        raise
