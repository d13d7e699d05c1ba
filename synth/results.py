"""Writing results: the only module besides the CLI that touches files.

Every file is written atomically (a temporary file in the same folder, then
:func:`os.replace`), so an interrupted run never leaves a half-written file and
nothing already computed is lost.
"""

from __future__ import annotations

import json
import math
import os
import platform
import tempfile
from collections.abc import Iterable, Mapping
from dataclasses import fields, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write", "write_json", "read_json", "read_limit_records", "to_jsonable", "versions", "system_to_dict"]


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` atomically; create parent folders as needed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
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
            files.extend(sorted(f for f in p.rglob("limit.json") if f.is_file()))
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


def design_summary(result, *, source: str | None = None, attainable=None) -> dict:
    """The content of ``summary.json`` (layout documented in README.md, "Results layout").

    `attainable` (:class:`synth.benchmark.attainable.Attainable`, optional) fills the ``attainable`` section:
    the design beside the limits of performance of its problem (None: no limit was looked for).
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
                   "diagnostics": syn.diagnostics},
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
        },
        "evaluation": None,
        "attainable": None if attainable is None else attainable.to_dict(),
        "timings": dict(result.timings),
    }
    if result.evaluation is not None:
        summary["evaluation"] = evaluation_dict(result.evaluation)
    return to_jsonable(summary)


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


def write_design(result, outdir: str | Path, *, source: str | None = None, attainable=None) -> list[Path]:
    """Write every output of one design into ``outdir`` (atomically, file by file).

    Files: ``summary.json``, ``plant.json``, ``controller.json`` (full, reduced,
    discrete), ``controller.mat``, ``controller.h`` / ``controller.c``
    (discrete controller with the one-sample delay form), ``report.md`` and
    its PNG plots.  `attainable` (:class:`synth.benchmark.attainable.Attainable`) adds the limit of performance
    to ``summary.json`` and ``report.md``.
    """
    from synth.realize.export import controller_to_c, controller_to_dict, controller_to_mat_bytes
    from synth.benchmark.report import make_plots, report_markdown

    out = Path(outdir)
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
    written.append(write_json(out / "summary.json", design_summary(result, source=source, attainable=attainable)))
    return written
