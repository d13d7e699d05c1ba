"""Writing results: the only module besides the CLI that touches files.

Every file is written atomically (a temporary file in the same folder, then
:func:`os.replace`), so an interrupted run never leaves a half-written file and
nothing already computed is lost.  A result *folder* is written as a whole
(:func:`folder_writer`): into a temporary sibling, which then replaces the old
folder in one rename, so an interrupted rewrite leaves either the old complete
folder or the new one, never a mix.  Files are created with mode 0644 (0666
less the umask), folders 0755.

Output locations are checked before any computation (:func:`check_output_dir`),
and result names are single path components (:func:`check_name`), so nothing is
written outside the chosen results folder.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import dataclasses
import json
import math
import os
import platform
import re
import shutil
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from synth.exceptions import ParameterError

__all__ = [
    "atomic_write", "write_json", "read_json", "read_limit_records", "to_jsonable", "versions", "system_to_dict",
    "check_output_dir", "check_name", "folder_writer", "replace_folder", "folder_lock", "FolderBusyError",
    "FILE_MODE", "DIR_MODE",
]


def _umask() -> int:
    """The process umask (read without changing it where the system tells it: Linux /proc)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)  # elsewhere: set and restore at once
    os.umask(mask)
    return mask


#: permission bits of written files and folders (before the umask): rw-r--r-- / rwxr-xr-x
FILE_MODE = 0o644
DIR_MODE = 0o755

#: a result name: one path component of letters, digits, ``.``, ``_``, ``-``, not starting with ``.``
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9._-]*")


def check_name(name: str, *, field: str = "name") -> str:
    """Check that ``name`` is a safe single folder name (nothing written outside the results folder).

    Parameters
    ----------
    name : str
        A result name (``name:`` of a problem file).
    field : str
        The name of the field, for the message.

    Returns
    -------
    str
        ``name`` unchanged.

    Raises
    ------
    ParameterError
        ``name`` contains a path separator, starts with ``.`` (``..``, hidden) or a character
        other than letters, digits, ``.``, ``_``, ``-``.
    """
    if not isinstance(name, str) or not _NAME.fullmatch(name) or len(name) > 200:
        raise ParameterError(
            f"{field} {name!r} is not a valid result name: it must be one folder name of letters, digits, "
            "'.', '_' and '-', not starting with '.' and without '/' (results are written to <results>/<name>/)"
        )
    return name


def check_output_dir(path: str | Path, *, option: str = "--out") -> Path:
    """Check, before anything is computed, that ``path`` can be created or rewritten as a folder.

    Nothing is created: the nearest existing ancestor is probed by creating and removing a
    temporary folder in it (this also catches read-only mounts and pseudo file systems such as
    ``/sys``, where permission bits do not tell).

    Parameters
    ----------
    path : path
        The output folder.
    option : str
        How the user gave it (``--out``, ``name``), for the message.

    Returns
    -------
    Path
        The absolute path.

    Raises
    ------
    ParameterError
        ``path`` is an existing file, lies under a file, or its folder is not writable.
    """
    p = Path(os.path.abspath(os.path.expanduser(str(path))))
    if p.exists() and not p.is_dir():
        raise ParameterError(f"{option} {str(path)!r} is an existing file; it must be a folder (or not exist yet)")
    anc = p
    while not anc.exists():
        if anc.parent == anc:
            break
        anc = anc.parent
    if not anc.is_dir():
        raise ParameterError(f"{option} {str(path)!r} lies under {str(anc)!r}, which is a file, not a folder")
    # the folder is replaced as a whole: its parent must take a new sibling
    # a rewrite also needs the old folder itself writable (its subfolders are moved over)
    for where in ([p.parent, p] if p.exists() else [anc]):
        try:
            os.rmdir(tempfile.mkdtemp(dir=where, prefix=f".{p.name}.probe-"))
        except OSError as exc:
            raise ParameterError(
                f"{option} {str(path)!r}: cannot write in {str(where)!r} ({exc.strerror or exc}); "
                "the output folder must be writable"
            ) from None
    return p


def _chmod(path: str | Path, mode: int) -> None:
    os.chmod(path, mode & ~_umask())


_RENAME_EXCHANGE = 2


def _exchange(a: Path, b: Path) -> bool:
    """Swap two existing paths atomically (Linux renameat2 RENAME_EXCHANGE); False when unsupported."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    AT_FDCWD = -100
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    r = fn(AT_FDCWD, os.fsencode(str(a)), AT_FDCWD, os.fsencode(str(b)), _RENAME_EXCHANGE)
    return r == 0


def replace_folder(new: str | Path, target: str | Path) -> Path:
    """Put the complete folder ``new`` at ``target``, replacing an old ``target`` as a whole.

    With an existing ``target`` the two are exchanged in one atomic rename where the system
    supports it (Linux ``renameat2``), else the old folder is renamed aside first (an interrupt
    between the two renames leaves the old folder complete at ``.<name>.old-*`` beside it).
    Subfolders of the old folder that the new one does not have (results of other commands
    nested in it, e.g. ``results/default/tuned/``) are moved into the new folder; the old
    folder's files are then removed.
    """
    new, target = Path(new), Path(target)
    if not target.exists():
        os.rename(new, target)
        return target
    if _exchange(new, target):
        old = new  # after the exchange ``new`` holds the old folder
    else:
        old = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.old-"))
        os.rmdir(old)
        os.rename(target, old)
        os.rename(new, target)
    for sub in sorted(old.iterdir()):
        if sub.is_dir() and not sub.is_symlink() and not (target / sub.name).exists():
            os.rename(sub, target / sub.name)
    shutil.rmtree(old, ignore_errors=True)
    return target


@contextlib.contextmanager
def folder_writer(target: str | Path):
    """Write a result folder as a whole.

    Yields a temporary sibling folder to write into; on a normal exit it replaces ``target``
    (:func:`replace_folder`); on any exception (an interrupt included) it is removed and
    ``target`` is left as it was.

    Examples
    --------
    >>> with folder_writer(outdir) as tmp:          # doctest: +SKIP
    ...     write_json(tmp / "summary.json", doc)
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.new-"))
    try:
        _chmod(tmp, DIR_MODE)
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    replace_folder(tmp, target)


class FolderBusyError(ParameterError):
    """Another process holds the lock of a results folder (:func:`folder_lock`)."""


@contextlib.contextmanager
def folder_lock(folder: str | Path, *, what: str = "sweep"):
    """Hold an exclusive lock on ``folder`` (``<folder>/.lock``, ``flock``) for the block.

    The lock dies with its process (even on SIGKILL), so it is never stale.  The lock file records
    the holder (pid, host, start time) for the message a second process gets.

    Raises
    ------
    FolderBusyError
        (a :class:`~synth.exceptions.ParameterError`) another process holds the lock: the
        message names the folder and the holder.
    """
    import datetime as _dt
    import fcntl
    import socket

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / ".lock"
    fh = open(path, "a+")  # noqa: SIM115 - held for the block
    try:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip() or "another process"
            raise FolderBusyError(
                f"{what} folder {str(folder)!r} is in use by another {what} ({holder}); two {what}s in one "
                f"folder would compute the same points twice: wait for it to finish (then rerun to resume) "
                f"or give another --out"
            ) from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"pid {os.getpid()} on {socket.gethostname()}, since "
                 f"{_dt.datetime.now().isoformat(timespec='seconds')}\n")
        fh.flush()
        _chmod(path, FILE_MODE)
        yield path
    finally:
        fh.close()  # releases the lock


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically (mode 0644 less the umask); create parent folders as needed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        _chmod(tmp, FILE_MODE)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    return path


def to_jsonable(obj: Any) -> Any:
    """Convert numpy arrays / scalars, dataclasses, tuples and non-finite floats for JSON.

    Non-finite floats become the strings ``"inf"``, ``"-inf"``, ``"nan"`` so the
    files stay strict JSON.
    """
    if is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in fields(obj) if f.repr or True}
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        if np.iscomplexobj(obj):
            return {"real": to_jsonable(obj.real), "imag": to_jsonable(obj.imag)}
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        f = float(obj)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return f
    if isinstance(obj, complex):
        return {"real": obj.real, "imag": obj.imag}
    return obj


def write_json(path: str | Path, obj: Any) -> Path:
    """Atomically write ``obj`` as indented, strict JSON."""
    return atomic_write(path, json.dumps(to_jsonable(obj), indent=2, allow_nan=False) + "\n")


def read_json(path: str | Path) -> Any:
    """Read a JSON file written by :func:`write_json`."""
    return json.loads(Path(path).read_text())


def read_limit_records(sources: Iterable[str | Path]) -> tuple[list[tuple[str, Any]], list[str]]:
    """Read the limit records (``limit.json`` of ``synth limit``) a design is set beside.

    Parameters
    ----------
    sources : iterable of path
        ``limit.json`` files, or folders searched recursively for files of that name.  A source
        that does not exist gives nothing (the default ``results/limit/`` may be absent).

    Returns
    -------
    records : list of (file, content)
        Parsed JSON, each file once, in the order found (sorted within a folder).  Whether a
        record is a limit of the design's problem is for :func:`synth.benchmark.attainable.attainable`.
    warnings : list of str
        One line per file that could not be read or is not valid JSON (that file is skipped).
    """
    files: list[Path] = []
    for src in sources:
        p = Path(src)
        if p.is_dir():
            # hidden folders are temporary (a folder being written, or left by a killed run)
            files.extend(sorted(f for f in p.rglob("limit.json")
                                if f.is_file() and not any(part.startswith(".") for part in f.relative_to(p).parts)))
        elif p.is_file():
            files.append(p)
    records: list[tuple[str, Any]] = []
    warnings: list[str] = []
    seen: set[Path] = set()
    for f in files:
        key = f.resolve()
        if key in seen:
            continue
        seen.add(key)
        try:
            records.append((str(f), json.loads(f.read_text(encoding="utf-8"))))
        except json.JSONDecodeError as exc:
            warnings.append(f"{f}: not valid JSON ({exc}); limit ignored")
        except (OSError, UnicodeDecodeError) as exc:
            warnings.append(f"{f}: cannot be read ({exc}); limit ignored")
    return records, warnings


def system_to_dict(sys) -> dict:
    """State-space matrices with signal names (``A, B, C, D, dt, inputs, outputs, states``)."""
    return {
        "A": np.asarray(sys.A, float),
        "B": np.asarray(sys.B, float),
        "C": np.asarray(sys.C, float),
        "D": np.asarray(sys.D, float),
        "dt": 0.0 if sys.dt in (0, None) else float(sys.dt) if sys.dt is not True else True,
        "inputs": list(sys.input_labels),
        "outputs": list(sys.output_labels),
        "states": list(sys.state_labels),
    }


def versions() -> dict[str, str]:
    """Versions of Python, synth and the numerical libraries, for reproducibility."""
    import importlib.metadata as md

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for pkg in ("synth", "numpy", "scipy", "cvxpy", "clarabel", "control", "slycot", "pydantic", "matplotlib"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def design_summary(result, *, source: str | None = None, attainable=None,
                   warnings: Iterable[str] = ()) -> dict:
    """The content of ``summary.json`` (layout documented in README.md, "Results layout").

    `attainable` (:class:`synth.benchmark.attainable.Attainable`, optional) fills the ``attainable`` section:
    the design beside the limits of performance of its problem (None: no limit was looked for).
    `warnings` (str) are recorded as ``solver.warnings`` (e.g. the solver's "Solution may be
    inaccurate", caught by the CLI instead of being printed).
    """
    from synth.benchmark.report import objective_rows

    cfg = result.config
    syn = result.synthesis
    dc = result.delay
    red = result.reduction
    summary = {
        "name": cfg.name,
        "source": source,
        "config_hash": result.config_hash,
        "config": cfg.model_dump(mode="json", by_alias=True),
        "versions": versions(),
        "solver": {"name": cfg.solver.name, "backoff": cfg.solver.backoff, "tol": cfg.solver.tol,
                   "max_iter": cfg.solver.max_iter, "status": syn.status,
                   "diagnostics": syn.diagnostics, "warnings": list(warnings)},
        "rng": cfg.rng,
        "plant": {"states": result.plant.plant.nx, "design_dof": cfg.truck.design_dof,
                  "road_fit_error": result.plant.road_fit_error,
                  "noise_sigma": result.plant.noise_sigma, "z_scales": result.plant.z_scales},
        "objectives": objective_rows(result),
        "verified": result.verified,
        "meets_spec": result.meets_spec,
        "meets_limits_except_power_references": result.meets_limits,
        "controller": {
            "full_order": syn.controller.nstates,
            "n_c": red.controller.nstates,
            "reduction_method": red.method,
            "reduction_error_bound": getattr(red, "error_bound", None),
            "hankel_singular_values": getattr(red, "hsv", None),
            "order_table": [to_jsonable(row) for row in (red.table or ())],
            "Ts": result.Ts,
            "closed_loop_poles_full": np.linalg.eigvals(syn.closed_loop.A) if syn.closed_loop is not None else None,
        },
        "delay_check": {
            "stable": dc.stable, "spectral_radius": dc.spectral_radius,
            "spectral_radius_no_delay": dc.spectral_radius_no_delay, "Ts": dc.Ts, "Ts_min": dc.Ts_min,
            "meets_eq4": dc.meets_eq4, "wb_Ts": dc.wb_Ts, "max_pole_Ts": dc.max_pole_Ts,
            "norms": {k: dict(v) for k, v in dc.norms.items()}, "messages": list(dc.messages),
            # the delay-aware design iteration (design.delay; one pass for a delay-blind design)
            "design_passes": [dataclasses.asdict(p) for p in getattr(result, "design_passes", ())],
        },
        "refinement": _refinement_dict(getattr(result, "refinement", None)),
        "evaluation": None,
        "attainable": None if attainable is None else attainable.to_dict(),
        "timings": dict(result.timings),
    }
    if result.evaluation is not None:
        summary["evaluation"] = evaluation_dict(result.evaluation)
    return to_jsonable(summary)


def _refinement_dict(ref) -> dict | None:
    """The refinement stage (``design.refine``) on its own exact sampled-data model: start and final
    figures and one row per convex step (the evaluation verifies the result independently)."""
    if ref is None:
        return None

    def figs(f):
        return None if f is None else {"comfort": f.comfort, "improvement": f.improvement,
                                       "violation": f.violation, "violations": dict(f.violations)}

    return {
        "start": figs(ref.start), "final": figs(ref.final), "penalty": ref.penalty,
        "merit_start": ref.start.merit(ref.penalty), "merit_final": ref.final.merit(ref.penalty),
        "seconds": ref.seconds, "verified": ref.verified,
        "verifications": [{"after_step": v.after_step, "worst_peak_ratio": v.worst_peak_ratio,
                           "worst_peak": v.worst_peak, "worst_sigma_ratio": v.worst_sigma_ratio,
                           "passed": v.passed, "tightened": list(v.tightened)} for v in ref.verifications],
        "steps": [{"iteration": s.iteration, "trust": s.trust, "predicted_comfort": s.predicted,
                   "slack": s.slack, "accepted": s.accepted, "seconds": s.seconds, "note": s.note,
                   "figures": figs(s.figures)} for s in ref.steps],
    }


def evaluation_dict(ev) -> dict:
    """JSON layout of a :class:`synth.benchmark.pipeline.DesignEvaluation` (the ``evaluation`` of summary.json)."""
    return {
        "passed": ev.passed,
        "passed_limits_except_power_references": ev.passed_limits,
        "instabilities": [{"form": fo, "load": lo, "message": m} for fo, lo, m in ev.instabilities],
        "warnings": list(ev.warnings),
        "figures": [
            {"form": form, "name": f.name, "kind": f.kind, "load": f.scenario.load, "v": f.scenario.v,
             "road": f.scenario.road, "pulse": f.scenario.pulse, "value": f.value, "unit": f.unit,
             "limit": f.limit, "printed_limit": f.printed_limit, "passed": f.passed, "margin": f.margin,
             "passive_value": f.passive_value, "improvement": f.improvement}
            for form, f in ev.figures
        ],
    }


def write_design(result, outdir: str | Path, *, source: str | None = None, attainable=None,
                 warnings: Iterable[str] = ()) -> list[Path]:
    """Write every output of one design into ``outdir``, as a whole (:func:`folder_writer`).

    Files: ``summary.json``, ``plant.json``, ``controller.json`` (full, reduced,
    discrete), ``controller.mat``, ``controller.h`` / ``controller.c``
    (discrete controller with the one-sample delay form), ``report.md`` and
    its PNG plots.  `attainable` (:class:`synth.benchmark.attainable.Attainable`) adds the limit of performance
    to ``summary.json`` and ``report.md``; `warnings` go to ``summary.json`` (``solver.warnings``).
    An interrupted call leaves the old ``outdir`` (if any) complete and untouched; subfolders of
    the old one (nested results of other commands) are kept (:func:`replace_folder`).

    Returns
    -------
    list of Path
        The files, at their final place in ``outdir``.
    """
    final = Path(outdir)
    with folder_writer(final) as out:
        names = _write_design_files(result, out, source=source, attainable=attainable, warnings=warnings)
    return [final / n for n in names]


def _write_design_files(result, out: Path, *, source, attainable, warnings) -> list[str]:
    from synth.realize.export import controller_to_c, controller_to_dict, controller_to_mat_bytes
    from synth.benchmark.report import make_plots, report_markdown

    written: list[Path] = []
    P = result.plant.plant
    plant_doc = system_to_dict(P.sys)
    plant_doc.update({"w": list(P.w), "u": list(P.u), "z": list(P.z), "y": list(P.y)})
    written.append(write_json(out / "plant.json", plant_doc))
    ctrl = {
        "convention": "u = K y; closed loop = lower LFT of plant.json with the controller (python-control lft)",
        "full": controller_to_dict(result.synthesis.controller),
        "reduced": controller_to_dict(result.reduction.controller),
        "discrete": controller_to_dict(result.discrete),
        "delay_samples": result.config.discretization.delay_samples,
    }
    written.append(write_json(out / "controller.json", ctrl))
    written.append(atomic_write(out / "controller.mat", controller_to_mat_bytes(result.discrete)))
    header, source_c = controller_to_c(result.discrete, name="synth_ctrl")
    written.append(atomic_write(out / "synth_ctrl.h", header))
    written.append(atomic_write(out / "synth_ctrl.c", source_c))
    plots = make_plots(result)
    for name, png in plots.items():
        written.append(atomic_write(out / name, png))
    written.append(atomic_write(out / "report.md", report_markdown(result, list(plots), attainable=attainable)))
    # the summary last: its presence marks a complete run (sweeps rely on it)
    written.append(write_json(out / "summary.json", design_summary(result, source=source, attainable=attainable,
                                                                   warnings=warnings)))
    return [p.name for p in written]
