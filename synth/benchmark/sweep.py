"""Pareto sweeps over objective weights and bounds: expansion, resumable parallel execution, front.

A problem file's ``sweep:`` section (:class:`synth.benchmark.config.SweepConfig`) lists axes
``<objective>.weight`` / ``<objective>.bound`` with values, combined as a grid (Cartesian
product) or zipped. Sweeping bounds on some objectives while one objective carries the
weight is the epsilon-constraint form; sweeping weights is the weighted-sum form.

Each point is a complete :class:`~synth.benchmark.config.DesignConfig` (the base problem with the
point's values, ``sweep`` removed) keyed by :func:`~synth.benchmark.config.config_hash`, so a point
is identified by what it computes, not by its position in the sweep.

Execution (:func:`run_sweep`):

- points run in-process (``workers=1``), in a process pool (``workers=N``) or on a Dask
  distributed cluster (``scheduler="tcp://host:port"``);
- every worker process keeps a cache of compiled :class:`synth.synthesis.lmi.SynthesisProblem` s keyed
  by the *structure* of the problem (everything except the swept weight and bound values), and
  re-solves it with new cvxpy Parameter values instead of rebuilding it;
- each finished point is written atomically to ``points/<key>.json`` (a failed point too, with
  its status and reason); a rerun skips the points already recorded, so an interrupted sweep
  loses at most the points in flight;
- at the end ``front.json``, ``front.csv`` and ``pareto.png`` are (re)written from all records;
- faults: a Dask scheduler is connected before anything is created; the folder is locked
  (``<outdir>/.lock``, :func:`synth.results.folder_lock`) so two sweeps never compute the same
  points in one folder; an interrupt (``KeyboardInterrupt``; the CLI turns SIGTERM into one)
  records every point already finished, stops the workers and raises :class:`SweepInterrupted`
  saying what was kept; pool workers ignore SIGINT (the parent decides) and die with the parent
  (``PR_SET_PDEATHSIG`` on Linux, and a watch on the parent pid), so a killed sweep leaves no
  orphans writing into the folder.  Dask tasks of a client that is gone are cancelled by the
  scheduler; on an interrupt the client cancels them itself.

A *runner* computes one point. The default, :func:`design_point`, runs the truck pipeline
(:mod:`synth.benchmark.pipeline`) with the compiled-problem cache and writes the point's design folder
(``points/<key>/summary.json`` etc., :func:`synth.results.write_design`). Other problems can
plug in a runner by dotted path ``"module:function"`` with the signature of
:data:`Runner`.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from synth.benchmark.config import DesignConfig, SweepConfig, config_hash, parse_config
from synth.benchmark.pipeline import structure_key  # noqa: F401  (re-exported: sweeps key their cache by it)
from synth.exceptions import (
    ConfigError,
    InfeasibleError,
    ParameterError,
    SolverError,
    SynthError,
    VerificationError,
)
from synth.study.runner import connect, import_callable, run_dask, run_pool

__all__ = [
    "SweepPoint",
    "PointOutcome",
    "PointRecord",
    "SweepResult",
    "Runner",
    "DEFAULT_RUNNER",
    "STATUSES",
    "expand_sweep",
    "point_config",
    "front_names",
    "structure_key",
    "design_point",
    "execute_point",
    "load_records",
    "front_table",
    "run_sweep",
    "clear_cache",
    "SweepInterrupted",
]

#: default point runner: the truck pipeline with compiled-problem reuse
DEFAULT_RUNNER = "synth.benchmark.sweep:design_point"
#: status of a point record. ``ok``: synthesized and verified (pass/fail against the benchmark
#: limits is separate); the others are failures with a reason
STATUSES = ("ok", "unverified", "infeasible", "solver_error", "error")
#: record format version (bump when the record layout changes)
RECORD_VERSION = 1


# ---------------------------------------------------------------------------------------- points
@dataclass(frozen=True)
class SweepPoint:
    """One point of a sweep.

    Attributes
    ----------
    index : int
        Position in the sweep (grid order: last axis fastest).
    values : tuple of (target, value)
        The swept quantities of this point, e.g. ``(("rear_susp_rms.bound", 0.2),)``.
    config : DesignConfig
        The resolved design problem of the point (no ``sweep`` section).
    key : str
        :func:`~synth.benchmark.config.config_hash` of ``config``: names the point's files.
    """

    index: int
    values: tuple[tuple[str, float], ...]
    config: DesignConfig
    key: str

    @property
    def params(self) -> dict[str, float]:
        """The swept values as a mapping target → value."""
        return dict(self.values)

    @property
    def label(self) -> str:
        """Short human-readable label, e.g. ``rear_susp_rms.bound=0.2``."""
        return ", ".join(f"{t}={v:.4g}" for t, v in self.values)


def _objective_index(cfg: DesignConfig) -> dict[str, int]:
    return {n: i for i, n in enumerate(cfg.objective_names())}


def _check_value(target: str, value: float, where: str) -> float:
    field_ = target.split(".")[1]
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{where}: sweep values must be numbers, got {value!r}") from None
    if not math.isfinite(v):
        raise ConfigError(f"{where}: sweep value of {target!r} must be finite, got {value!r}")
    if field_ == "weight" and v < 0:
        raise ConfigError(f"{where}: a weight must be >= 0, got {v} for {target!r}")
    if field_ == "bound" and v <= 0:
        raise ConfigError(f"{where}: a bound must be > 0, got {v} for {target!r}")
    return v


def point_config(cfg: DesignConfig, assignments: Mapping[str, float]) -> DesignConfig:
    """The design problem of one sweep point: ``cfg`` with the assigned weights/bounds, no sweep.

    Parameters
    ----------
    cfg : DesignConfig
        The base problem.
    assignments : mapping target → value
        Targets ``"<objective name>.weight"`` or ``"<objective name>.bound"``.

    Returns
    -------
    DesignConfig

    Raises
    ------
    ConfigError
        Unknown target, a bound on a ``poles`` objective, or a resulting invalid problem.
    """
    index = _objective_index(cfg)
    data = cfg.model_dump(mode="json", by_alias=True)
    data["sweep"] = None
    for target, value in assignments.items():
        if not isinstance(target, str) or target.count(".") != 1 or target.split(".")[1] not in ("weight", "bound"):
            raise ConfigError(
                f"sweep target must be '<objective name>.weight' or '<objective name>.bound', got {target!r}"
            )
        name, field_ = target.split(".")
        if name not in index:
            raise ConfigError(f"sweep target {target!r} names no objective; objective names are {sorted(index)}")
        i = index[name]
        if cfg.objectives[i].kind == "poles":
            raise ConfigError(f"sweep target {target!r}: objective {name!r} is a pole region (no weight or bound)")
        data["objectives"][i][field_] = _check_value(target, value, "sweep")
    return parse_config(data, source=f"sweep point of {cfg.name!r}")


def expand_sweep(cfg: DesignConfig, sweep: SweepConfig | None = None) -> tuple[SweepPoint, ...]:
    """Expand a problem's sweep section into its points.

    Parameters
    ----------
    cfg : DesignConfig
        A problem with a ``sweep`` section (or give ``sweep``).
    sweep : SweepConfig, optional
        Overrides ``cfg.sweep``.

    Returns
    -------
    tuple of SweepPoint
        Grid mode: the Cartesian product of the axes (last axis fastest); zip mode: the
        i-th values of every axis together. Points that resolve to the same configuration
        are kept once (the first).

    Raises
    ------
    ConfigError
        No sweep section, an axis without values, a repeated target, zip axes of unequal
        length, an unknown target or front name, or an invalid value.
    """
    sw = sweep if sweep is not None else cfg.sweep
    if sw is None:
        raise ConfigError(f"problem {cfg.name!r} has no 'sweep' section (expected sweep: {{axes: [...]}})")
    if not sw.axes:
        raise ConfigError("sweep.axes must list at least one axis, got none")
    targets = [ax.target for ax in sw.axes]
    dup = sorted({t for t in targets if targets.count(t) > 1})
    if dup:
        raise ConfigError(f"sweep.axes: each target may appear once, repeated: {dup}")
    for k, ax in enumerate(sw.axes):
        if not ax.values:
            raise ConfigError(f"sweep.axes[{k}].values must not be empty (target {ax.target!r})")
        for v in ax.values:
            _check_value(ax.target, v, f"sweep.axes[{k}].values")
    names = cfg.objective_names()
    unknown = [n for n in sw.front if n not in names]
    if unknown:
        raise ConfigError(f"sweep.front names unknown objective(s) {unknown}; objective names are {names}")
    poles = [n for n, o in zip(names, cfg.objectives) if o.kind == "poles"]
    if any(n in poles for n in sw.front):
        raise ConfigError(f"sweep.front must name channel objectives, not pole regions {poles}")
    if sw.mode == "zip":
        lengths = {ax.target: len(ax.values) for ax in sw.axes}
        if len(set(lengths.values())) != 1:
            raise ConfigError(f"sweep.mode 'zip' needs axes of equal length, got {lengths}")
        combos = list(zip(*(ax.values for ax in sw.axes)))
    else:
        combos = list(itertools.product(*(ax.values for ax in sw.axes)))
    points: list[SweepPoint] = []
    seen: set[str] = set()
    for combo in combos:
        values = tuple((t, float(v)) for t, v in zip(targets, combo))
        pc = point_config(cfg, dict(values))
        key = config_hash(pc)
        if key in seen:
            continue
        seen.add(key)
        points.append(SweepPoint(len(points), values, pc, key))
    return tuple(points)


def front_names(cfg: DesignConfig) -> tuple[str, ...]:
    """Objective names spanning the front: ``sweep.front``, else the swept objectives plus the weighted ones.

    Parameters
    ----------
    cfg : DesignConfig

    Returns
    -------
    tuple of str
    """
    if cfg.sweep is not None and cfg.sweep.front:
        return tuple(cfg.sweep.front)
    names = cfg.objective_names()
    out: list[str] = []
    if cfg.sweep is not None:
        for ax in cfg.sweep.axes:
            n = ax.target.split(".")[0]
            if n not in out:
                out.append(n)
    for n, o in zip(names, cfg.objectives):
        if o.kind != "poles" and o.weight and n not in out:
            out.append(n)
    return tuple(out)


# ---------------------------------------------------------------------------------------- outcomes
@dataclass(frozen=True)
class PointOutcome:
    """What a runner returns for a successfully synthesized point.

    Attributes
    ----------
    objectives : dict name → float
        Verified value of each channel objective (full-order controller).
    bounds : dict name → float
        LMI bound (claimed value) of each channel objective.
    verified : bool
        Every objective verified within its bound and the realized loop stable.
    reduced : dict name → float
        Verified values of the reduced controller (empty when not reduced).
    n_c : int or None
        Order of the realized controller.
    meets_spec : bool or None
        Every evaluated benchmark limit held (None: not evaluated).
    figures : dict
        Evaluation figures, ``"<form>/<name>/<scenario>"`` → ``{"value", "limit", "passed"}``.
    reused : bool
        The compiled LMI problem was re-solved (True) rather than built for this point.
    solve_time : float
        Conic solve time of the point, s.
    """

    objectives: dict[str, float]
    bounds: dict[str, float]
    verified: bool
    reduced: dict[str, float] = field(default_factory=dict)
    n_c: int | None = None
    meets_spec: bool | None = None
    figures: dict[str, dict[str, Any]] = field(default_factory=dict)
    reused: bool = False
    solve_time: float = math.nan


@dataclass(frozen=True)
class PointRecord:
    """The stored result of one point (``points/<key>.json``), successful or not.

    Attributes
    ----------
    key, index, params
        The point (see :class:`SweepPoint`); ``params`` maps target → value.
    status : str
        One of :data:`STATUSES`.
    reason : str or None
        Why the point failed (the error message), None when ``ok``.
    objectives, bounds, reduced, n_c, verified, meets_spec, figures, reused, solve_time
        As in :class:`PointOutcome` (empty / None for a failed point).
    passed : bool
        ``ok`` and verified and no evaluated limit missed.
    seconds : float
        Wall time of the point, s.
    runner : str
        Dotted path of the runner that computed it.
    evaluate : bool
        Whether the benchmark evaluation was requested.
    warnings : tuple of str
        Python warnings raised while computing the point (e.g. the solver's "Solution may be
        inaccurate"), recorded instead of printed by the worker.
    """

    key: str
    index: int
    params: dict[str, float]
    status: str
    reason: str | None
    objectives: dict[str, float]
    bounds: dict[str, float]
    reduced: dict[str, float]
    n_c: int | None
    verified: bool
    meets_spec: bool | None
    figures: dict[str, dict[str, Any]]
    passed: bool
    seconds: float
    runner: str
    evaluate: bool
    reused: bool = False
    solve_time: float = math.nan
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping (with the record format version)."""
        from synth.results import to_jsonable

        return {"version": RECORD_VERSION, **to_jsonable(asdict(self))}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> PointRecord:
        """Inverse of :meth:`to_dict` (non-finite floats restored).

        Raises
        ------
        ParameterError
            For a record of another format version or with missing fields.
        """
        if data.get("version") != RECORD_VERSION:
            raise ParameterError(f"point record version must be {RECORD_VERSION}, got {data.get('version')!r}")

        def f(x: Any) -> Any:
            if isinstance(x, str) and x in ("nan", "inf", "-inf"):
                return float(x)
            if isinstance(x, dict):
                return {k: f(v) for k, v in x.items()}
            return x

        from dataclasses import MISSING, fields

        names = [fl.name for fl in fields(cls)]
        missing = [fl.name for fl in fields(cls) if fl.default is MISSING and fl.name not in data]
        if missing:
            raise ParameterError(f"point record lacks field(s) {missing}")
        kw = {k: f(data[k]) for k in names if k in data}
        return cls(**kw)


def _status_of(exc: BaseException) -> str:
    if isinstance(exc, InfeasibleError):
        return "infeasible"
    if isinstance(exc, SolverError):
        return "solver_error"
    if isinstance(exc, VerificationError):
        return "unverified"
    return "error"


# ---------------------------------------------------------------------------------------- runners
#: A point runner: ``runner(cfg, *, outdir, evaluate, cache) -> PointOutcome``. ``outdir`` is the
#: point's own folder (it may write files there) or None; ``cache`` is a per-process dict the
#: runner may keep compiled problems in. It raises a :class:`~synth.exceptions.SynthError` for a
#: failed point (infeasible, solver error, verification failure).
Runner = Callable[..., PointOutcome]

#: per-process cache of compiled problems (each worker process has its own)
_CACHE: dict[str, Any] = {}


def clear_cache() -> None:
    """Forget every compiled problem of this process."""
    _CACHE.clear()


def _resolve_runner(path: str | Runner) -> Runner:
    return path if callable(path) else import_callable(path, "runner")


def _figure_key(f: Any, form: str) -> str:
    sc = f.scenario
    parts = [f"load={getattr(sc, 'load', '')}"]
    for attr in ("road", "pulse"):
        v = getattr(sc, attr, None)
        if v:
            parts.append(f"{attr}={v}")
    return f"{form}/{f.name}/" + ",".join(parts)


def outcome_from_design(result: Any, *, reused: bool = False) -> PointOutcome:
    """The :class:`PointOutcome` of a :class:`synth.benchmark.pipeline.DesignResult`.

    Parameters
    ----------
    result : DesignResult
    reused : bool
        Whether its LMI problem was re-solved from the cache.

    Returns
    -------
    PointOutcome
    """
    names = list(result.objective_names)
    objs = {}
    bounds = {}
    for n, r in zip(names, result.synthesis.objectives):
        if r.kind in ("poleregion", "poles"):
            continue
        objs[n] = float(r.verified)
        bounds[n] = float(r.bound)
    ch_names = list(objs)
    reduced = {n: float(v) for n, v in zip(ch_names, result.reduced_values)}
    figures: dict[str, dict[str, Any]] = {}
    ev = result.evaluation
    if ev is not None:
        for form, f in ev.figures:
            figures[_figure_key(f, form)] = {
                "value": float(f.value), "limit": None if f.limit is None else float(f.limit),
                "passed": None if f.passed is None else bool(f.passed), "kind": str(f.kind),
                "passive": None if getattr(f, "passive_value", None) is None else float(f.passive_value),
            }
    return PointOutcome(
        objectives=objs, bounds=bounds, verified=bool(result.verified), reduced=reduced,
        n_c=int(result.reduction.controller.nstates), meets_spec=result.meets_spec, figures=figures,
        reused=reused, solve_time=float(result.synthesis.diagnostics.solve_time),
    )


def design_point(cfg: DesignConfig, *, outdir: str | Path | None = None, evaluate: bool = True,
                 cache: dict[str, Any] | None = None, reuse: bool = True) -> PointOutcome:
    """Runner of the truck problems: :func:`synth.benchmark.pipeline.run_design` with compiled-problem reuse.

    The plant and the compiled :class:`~synth.synthesis.lmi.SynthesisProblem` are taken from ``cache``
    when a point of the same structure (:func:`structure_key`) was solved before in this
    process; the solve then only sets the weight and bound Parameters. Reduction, Tustin,
    delay check and evaluation are the pipeline's (:func:`synth.benchmark.pipeline.realize`,
    :func:`synth.benchmark.pipeline.evaluate_design`).

    Parameters
    ----------
    cfg : DesignConfig
        The point's problem.
    outdir : path, optional
        Write the design folder (:func:`synth.results.write_design`) there.
    evaluate : bool
        Evaluate against the benchmark limits.
    cache : dict, optional
        Compiled problems (default: this process's cache).
    reuse : bool
        False: run :func:`synth.benchmark.pipeline.run_design` from scratch (the benchmark's baseline).

    Returns
    -------
    PointOutcome

    Raises
    ------
    InfeasibleError, SolverError, VerificationError, UnstableError
        As :func:`synth.benchmark.pipeline.run_design`.
    """
    from synth.benchmark.pipeline import run_design

    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if reuse:
            cache = _CACHE if cache is None else cache
            reused = structure_key(cfg) in cache  # the pipeline caches by the same key
            result = run_design(cfg, evaluate=evaluate, cache=cache)
        else:
            result = run_design(cfg, evaluate=evaluate)
            reused = False
    if outdir is not None:
        from synth.results import write_design

        write_design(result, outdir, source=f"sweep point {config_hash(cfg)}", warnings=_warning_lines(caught))
    for w in caught:  # on to the caller (execute_point records them in the point's record)
        warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return outcome_from_design(result, reused=reused)


def _warning_lines(caught) -> list[str]:
    out: list[str] = []
    for w in caught:
        line = f"{w.category.__name__}: {' '.join(str(w.message).split())}"
        if line not in out:
            out.append(line)
    return out


def execute_point(point: SweepPoint, runner: str = DEFAULT_RUNNER, outdir: str | None = None,
                  evaluate: bool = True) -> dict[str, Any]:
    """Compute one point with ``runner`` and return its record as a JSON-ready dict.

    Never raises for a failed point: infeasibility, solver errors, verification failures and
    any other exception become a record with a failure status and the reason. This is the
    function shipped to worker processes and Dask workers.

    Parameters
    ----------
    point : SweepPoint
    runner : str
        Dotted path ``"module:function"`` of a :data:`Runner`.
    outdir : str, optional
        The sweep folder; the runner gets ``<outdir>/points/<key>/``.
    evaluate : bool

    Returns
    -------
    dict
        :meth:`PointRecord.to_dict`.
    """
    import warnings

    t0 = time.perf_counter()
    base = dict(key=point.key, index=point.index, params=point.params, runner=str(runner), evaluate=evaluate)
    caught: list = []
    try:
        fn = _resolve_runner(runner)
        pdir = None if outdir is None else str(Path(outdir) / "points" / point.key)
        with warnings.catch_warnings(record=True) as caught:  # recorded, not printed by the worker
            warnings.simplefilter("always")
            out = fn(point.config, outdir=pdir, evaluate=evaluate, cache=_CACHE)
        if not isinstance(out, PointOutcome):
            raise ParameterError(f"runner {runner!r} must return a PointOutcome, got {type(out).__name__}")
        status = "ok" if out.verified else "unverified"
        rec = PointRecord(
            **base, status=status, reason=None if out.verified else "verification failed",
            objectives=dict(out.objectives), bounds=dict(out.bounds), reduced=dict(out.reduced), n_c=out.n_c,
            verified=out.verified, meets_spec=out.meets_spec, figures=dict(out.figures),
            passed=bool(out.verified and out.meets_spec is not False), seconds=time.perf_counter() - t0,
            reused=out.reused, solve_time=out.solve_time, warnings=tuple(_warning_lines(caught)),
        )
    except Exception as exc:  # a failed point is data, not a crash of the sweep
        reason = f"{type(exc).__name__}: {exc}"
        if not isinstance(exc, SynthError):
            reason += "\n" + "".join(traceback.format_exception(exc)[-3:])
        rec = PointRecord(
            **base, status=_status_of(exc), reason=reason, objectives={}, bounds={}, reduced={}, n_c=None,
            verified=False, meets_spec=None, figures={}, passed=False, seconds=time.perf_counter() - t0,
            warnings=tuple(_warning_lines(caught)),
        )
    return rec.to_dict()


# ---------------------------------------------------------------------------------------- records
def _record_path(outdir: Path, key: str) -> Path:
    return outdir / "points" / f"{key}.json"


def load_records(outdir: str | Path, points: Sequence[SweepPoint] | None = None) -> dict[str, PointRecord]:
    """Records already written in a sweep folder.

    Parameters
    ----------
    outdir : path
    points : sequence of SweepPoint, optional
        Only these points' records (default: every record file).

    Returns
    -------
    dict key → PointRecord
        Unreadable or foreign-format files are ignored (the point is recomputed).
    """
    out: dict[str, PointRecord] = {}
    pdir = Path(outdir) / "points"
    keys = [p.key for p in points] if points is not None else [f.stem for f in sorted(pdir.glob("*.json"))]
    for key in keys:
        f = pdir / f"{key}.json"
        if not f.is_file():
            continue
        try:
            rec = PointRecord.from_dict(json.loads(f.read_text()))
        except (ValueError, TypeError, SynthError):
            continue
        if rec.key == key:
            out[key] = rec
    return out


# ---------------------------------------------------------------------------------------- front
def front_table(records: Sequence[PointRecord], names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Front values and nondominated mask of records.

    Parameters
    ----------
    records : sequence of PointRecord
    names : sequence of str
        Objectives spanning the front (verified values, minimized).

    Returns
    -------
    values : ndarray (n, m)
        NaN rows for points that are not ``ok``.
    mask : ndarray of bool (n,)
        Nondominated among the ``ok`` points.
    """
    from synth.study.pareto import nondominated

    V = np.full((len(records), len(names)), np.nan)
    for i, r in enumerate(records):
        if r.status == "ok":
            V[i] = [r.objectives.get(n, math.nan) for n in names]
    mask = nondominated(V) if len(records) else np.zeros(0, bool)
    return V, mask


@dataclass(frozen=True)
class SweepResult:
    """The outcome of :func:`run_sweep`.

    Attributes
    ----------
    outdir : Path
    points : tuple of SweepPoint
    records : tuple of PointRecord
        In point order.
    front : tuple of str
        Objective names spanning the front.
    nondominated : tuple of bool
        Per record.
    computed, skipped : int
        Points computed by this call / already recorded.
    seconds : float
        Wall time of this call.
    files : tuple of Path
    """

    outdir: Path
    points: tuple[SweepPoint, ...]
    records: tuple[PointRecord, ...]
    front: tuple[str, ...]
    nondominated: tuple[bool, ...]
    computed: int
    skipped: int
    seconds: float
    files: tuple[Path, ...]

    @property
    def failed(self) -> tuple[PointRecord, ...]:
        """Records whose status is not ``ok``."""
        return tuple(r for r in self.records if r.status != "ok")


def _front_documents(cfg: DesignConfig, points: Sequence[SweepPoint], records: Sequence[PointRecord],
                     names: Sequence[str], mask: np.ndarray) -> tuple[dict[str, Any], str]:
    targets = [ax.target for ax in cfg.sweep.axes] if cfg.sweep is not None else []
    obj_names = [n for n, o in zip(cfg.objective_names(), cfg.objectives) if o.kind != "poles"]
    rows = []
    for p, r, nd in zip(points, records, mask):
        rows.append({**r.to_dict(), "label": p.label, "nondominated": bool(nd)})
    doc = {
        "name": cfg.name, "config_hash": config_hash(cfg), "mode": cfg.sweep.mode if cfg.sweep else None,
        "axes": targets, "front": list(names), "objectives": obj_names, "n_points": len(points),
        "n_ok": sum(r.status == "ok" for r in records), "n_nondominated": int(np.sum(mask)),
        "points": rows,
    }
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["index", "key", "status", *targets, *[f"{n}" for n in obj_names],
                *[f"{n}_lmi" for n in obj_names], *[f"{n}_reduced" for n in obj_names],
                "n_c", "verified", "meets_spec", "passed", "nondominated", "seconds", "reason"])
    for p, r, nd in zip(points, records, mask):
        def num(d: Mapping[str, float], n: str) -> str:
            v = d.get(n)
            return "" if v is None else repr(float(v))

        w.writerow([p.index, p.key, r.status, *[repr(float(r.params[t])) for t in targets],
                    *[num(r.objectives, n) for n in obj_names], *[num(r.bounds, n) for n in obj_names],
                    *[num(r.reduced, n) for n in obj_names], "" if r.n_c is None else r.n_c,
                    r.verified, "" if r.meets_spec is None else r.meets_spec, r.passed, bool(nd),
                    f"{r.seconds:.3f}", (r.reason or "").splitlines()[0] if r.reason else ""])
    return doc, buf.getvalue()


def write_front(cfg: DesignConfig, outdir: str | Path, points: Sequence[SweepPoint],
                records: Sequence[PointRecord], *,
                limit_records: Iterable[tuple[str, Any]] = ()) -> tuple[list[Path], tuple[str, ...], np.ndarray]:
    """Write ``front.json``, ``front.csv`` and ``pareto.png`` of the given records, and for evaluated
    sweeps the benchmark front ``spec_front.png`` (:func:`spec_front`) with the passive truck and the
    limits of performance among `limit_records` beside it (its data in ``front.json["spec_front"]``).

    Returns
    -------
    files, front names, nondominated mask
    """
    from synth.study.pareto import pareto_plot
    from synth.results import atomic_write, write_json

    out = Path(outdir)
    names = front_names(cfg)
    V, mask = front_table(records, names)
    doc, text = _front_documents(cfg, points, records, names, mask)
    load, road = float(cfg.evaluation.loads[0]), str(cfg.road.road_class)
    sp = spec_front(records, load=load, road=road)
    spec_png = None
    if sp:
        passive = next((p.passive for p in sp if p.passive is not None), None)
        refs, used = spec_references(cfg, limit_records, load=load, passive=passive)
        held = [p for p in sp if p.held]
        best = min(held, key=lambda p: p.comfort) if held else None
        doc["spec_front"] = {
            "form": SPEC_FORM, "load": load, "road": road, "comfort": SPEC_COMFORT,
            "abscissa": f"max {SPEC_PEAK_PREFIX}* pulse peak / effective limit", "passive": passive,
            "points": [p.to_dict() for p in sp], "limits": used,
            "best_holding_every_limit": None if best is None else best.index,
        }
        title = (f"{cfg.name}: {len(sp)} realized points, {len(held)} hold every limit"
                 + ("" if best is None else f" (best: point {best.index}, {best.comfort:.4f} m/s²)"))
        spec_png = spec_front_plot(sp, references=refs, title=title, load=load, road=road)
    files = [write_json(out / "front.json", doc), atomic_write(out / "front.csv", text)]
    if len(names) >= 2 and np.any(np.all(np.isfinite(V), axis=1)):
        failed = np.array([r.status != "ok" for r in records])
        png = pareto_plot(V, names, front=mask, failed=failed, labels=[str(p.index) for p in points],
                          title=f"{cfg.name}: {int(mask.sum())} nondominated of {len(points)} points")
        files.append(atomic_write(out / "pareto.png", png))
    if spec_png is not None:
        files.append(atomic_write(out / "spec_front.png", spec_png))
    return files, names, mask


# ------------------------------------------------------------------------------- benchmark front
#: the form whose evaluated figures span the benchmark front: the realized controller
SPEC_FORM = "discrete"
#: figures whose ratio to their (effective) limit is the front's abscissa: the pulse peaks of the
#: working space and tire deflections (Tables 5 and 6)
SPEC_PEAK_PREFIX = "peak_defl_"
#: the front's ordinate: the ISO-weighted cabin acceleration RMS (Table 4)
SPEC_COMFORT = "rms_acc_cabin_w"
#: largest pulse ratio drawn where it is; beyond (or a diverged response) at this abscissa, marked
SPEC_RATIO_SHOWN = 10.0


@dataclass(frozen=True)
class SpecPoint:
    """One sweep point as the benchmark sees it: the realized controller's evaluated figures.

    Attributes
    ----------
    index : int
        Point index (:attr:`SweepPoint.index`).
    comfort : float
        Realized weighted cabin RMS at the front's load and road, m/s².
    passive : float or None
        The passive truck's value of the same figure (None in records written before it was kept).
    worst_ratio : float
        Largest ratio peak / effective limit over the working-space and tire deflections of every
        evaluated pulse (≤ 1: every such limit held).
    worst : str
        The figure of that ratio (``name@pulse``).
    force_ratio : float
        Largest pulse peak actuator force over its limit (nan where not evaluated).
    held : bool
        Every limit of the realized form held at the front's load, the Table 7 power references apart.
    """

    index: int
    comfort: float
    passive: float | None
    worst_ratio: float
    worst: str
    force_ratio: float
    held: bool

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping."""
        return asdict(self)


def _scenario(key: str) -> tuple[str, str, dict[str, str]]:
    form, name, rest = key.split("/", 2)
    return form, name, dict(kv.split("=", 1) for kv in rest.split(",") if "=" in kv)


def spec_front(records: Sequence[PointRecord], *, load: float, road: str,
               form: str = SPEC_FORM) -> tuple[SpecPoint, ...]:
    """The benchmark front of a sweep: realized comfort against the worst pulse working-space / tire ratio.

    Parameters
    ----------
    records : sequence of PointRecord
        Evaluated points (points without the figures of `form` at `load` are left out).
    load : float
        Trailer load of the front.
    road : str
        Road class of the comfort figure.
    form : str
        Controller form (default the realized one, :data:`SPEC_FORM`).

    Returns
    -------
    tuple of SpecPoint
        One per ``ok`` record evaluated at `load`, in record order.
    """
    out: list[SpecPoint] = []
    for rec in records:
        if rec.status != "ok" or not rec.figures:
            continue
        comfort = passive = None
        worst, worst_name, force, held, seen = -math.inf, "", math.nan, True, False
        for key, fig in rec.figures.items():
            f_form, name, sc = _scenario(key)
            if f_form != form or not math.isclose(float(sc.get("load", "nan")), load, abs_tol=1e-9):
                continue
            seen = True
            if name == SPEC_COMFORT and sc.get("road") == road:
                comfort, passive = float(fig["value"]), fig.get("passive")
            is_power = fig.get("kind") == "power" or "power" in name
            if fig.get("passed") is False and not is_power:
                held = False
            lim = fig.get("limit")
            if "pulse" not in sc or lim is None or float(lim) == 0.0:
                continue
            r = float(fig["value"]) / float(lim)
            if name.startswith(SPEC_PEAK_PREFIX) and r > worst:
                worst, worst_name = r, f"{name}@{sc['pulse']}"
            elif name == "peak_force_actuator":
                force = r if math.isnan(force) else max(force, r)
        if not seen or comfort is None:
            continue
        out.append(SpecPoint(index=rec.index, comfort=comfort, passive=None if passive is None else float(passive),
                             worst_ratio=float(worst), worst=worst_name, force_ratio=float(force), held=held))
    return tuple(out)


def spec_front_plot(points: Sequence[SpecPoint], *, references: Sequence[tuple[str, float]] = (),
                    title: str | None = None, load: float = 1.0, road: str = "minor") -> bytes:
    """PNG of the benchmark front: realized comfort against the worst pulse working-space / tire ratio.

    Points that hold every limit (power references apart) are filled; the limit ratio 1 is a vertical
    line. Of `references` (``(label, value)``), a label starting with ``"limit"`` is a limit of
    performance (it holds every limit: a segment up to ratio 1, a star at its end), any other (the
    passive truck) a horizontal line.

    Returns
    -------
    bytes
        PNG image.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.6), dpi=110)
    ax = fig.add_subplot(1, 1, 1)
    pts = [p for p in points if math.isfinite(p.comfort)]
    # a pulse response that diverged (12-bit converters clipped, the loop opened) has no meaningful
    # ratio: such points are drawn at the right edge as crosses
    far = [p for p in pts if not (math.isfinite(p.worst_ratio) and p.worst_ratio <= SPEC_RATIO_SHOWN)]
    pts = sorted((p for p in pts if p not in far), key=lambda p: p.worst_ratio)
    if pts:
        ax.plot([p.worst_ratio for p in pts], [p.comfort for p in pts], "-", c="0.7", lw=1, zorder=1)
    for held, style in ((True, dict(c="tab:green", marker="o", label="realized, every limit held")),
                        (False, dict(facecolors="none", edgecolors="tab:blue", marker="o",
                                     label="realized, a limit missed"))):
        sel = [p for p in pts if p.held is held]
        if sel:
            ax.scatter([p.worst_ratio for p in sel], [p.comfort for p in sel], s=30, zorder=3, **style)
    if far:
        ax.scatter([SPEC_RATIO_SHOWN] * len(far), [p.comfort for p in far], s=36, marker="x", c="tab:red", zorder=3,
                   label=f"pulse ratio > {SPEC_RATIO_SHOWN:g} or diverged (drawn at {SPEC_RATIO_SHOWN:g})")
    for p in (*pts, *far):
        x = p.worst_ratio if p not in far else SPEC_RATIO_SHOWN
        ax.annotate(str(p.index), (x, p.comfort), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axvline(1.0, c="tab:red", lw=1, ls="--", label="pulse limit (ratio 1)")
    colors = ["tab:purple", "tab:orange", "tab:brown", "tab:olive"]
    k = 0
    for label, value in references:
        if label.startswith("limit"):
            # a limit of performance holds every limit: it lives left of ratio 1 (a star at the edge)
            c = colors[k % len(colors)]
            k += 1
            ax.plot([0.0, 1.0], [value, value], c=c, lw=1.5, ls="-" if k == 1 else ":")
            ax.scatter([1.0], [value], marker="*", s=90, c=c, zorder=4, label=f"{label}: {value:.4f}")
        else:
            ax.axhline(float(value), c="k", lw=1, ls="-.", label=f"{label}: {value:.4f}")
    ax.set_xlim(left=0.0)
    ax.set_xlabel("worst pulse peak / limit, working space and tire deflections (realized)")
    ax.set_ylabel(f"weighted cabin RMS, m/s² (realized, load {load:g}, {road} road)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


def spec_references(cfg: DesignConfig, limit_records: Iterable[tuple[str, Any]], *, load: float,
                    passive: float | None) -> tuple[list[tuple[str, float]], list[dict[str, Any]]]:
    """Horizontal references of the benchmark front: the passive truck and every limit of the problem.

    `limit_records` are ``(file, limit.json content)`` pairs (:func:`synth.results.read_limit_records`);
    a record is used where :func:`synth.benchmark.attainable.attainable` finds it a limit of `cfg`'s
    problem at `load`.

    Returns
    -------
    references : list of (label, value)
    limits : list of dict
        The used limit entries (``AttainableEntry.to_dict``), for ``front.json``.
    """
    from synth.benchmark.attainable import attainable

    refs: list[tuple[str, float]] = []
    if passive is not None:
        refs.append(("passive truck", float(passive)))
    found = attainable(cfg, None, limit_records)
    used: list[dict[str, Any]] = []
    for e in found.entries:
        if not math.isclose(e.load, load, abs_tol=1e-9):
            continue
        digital = any(c.startswith("digital") for c in e.conditions)
        label = "limit of performance, " + ("digital Ts(14), delay" if digital else "continuous")
        if not e.verified:
            label += " (unverified)"
        refs.append((label, float(e.limit)))
        used.append(e.to_dict())
    return refs, used


# ---------------------------------------------------------------------------------------- execution
Progress = Callable[[PointRecord, int, int], None]


def run_sweep(
    cfg: DesignConfig,
    outdir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    runner: str = DEFAULT_RUNNER,
    evaluate: bool = True,
    retry_failed: bool = False,
    progress: Progress | None = None,
    start: Callable[[int, int], None] | None = None,
    connect_timeout: float = 30.0,
    limit_records: Iterable[tuple[str, Any]] = (),
) -> SweepResult:
    """Run (or resume) a sweep and write its front.

    Parameters
    ----------
    cfg : DesignConfig
        A problem with a ``sweep`` section.
    outdir : path
        Sweep folder: ``points/<key>.json`` per point, ``points/<key>/`` design folders,
        ``front.json``, ``front.csv``, ``pareto.png``.
    workers : int, optional
        Worker processes (default: every core). 1 runs in this process.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``); overrides ``workers``.
        Records are written by this process; design folders by the workers (a shared
        filesystem is needed for them).
    runner : str
        Dotted path of the point runner (default :data:`DEFAULT_RUNNER`).
    evaluate : bool
        Evaluate each point against the benchmark limits.
    retry_failed : bool
        Recompute recorded points whose status is not ``ok`` (default: keep them).
    progress : callable, optional
        ``progress(record, done, total)`` after each finished point.
    start : callable, optional
        ``start(already_done, total)`` once before computing.
    connect_timeout : float
        Seconds to wait for the Dask scheduler.
    limit_records : iterable of (file, record)
        Limit records (:func:`synth.results.read_limit_records`) set beside the benchmark front.

    Returns
    -------
    SweepResult

    Raises
    ------
    ConfigError
        Bad sweep section (see :func:`expand_sweep`).
    ParameterError
        ``workers < 1`` or an unresolvable runner.
    """
    t0 = time.perf_counter()
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise ParameterError(f"workers must be an integer >= 1, got {workers!r}")
    _resolve_runner(runner)  # fail early on a bad runner
    points = expand_sweep(cfg)
    client = connect(scheduler, connect_timeout) if scheduler is not None else None  # before creating anything
    from synth.results import folder_lock, write_json

    out = Path(outdir)
    try:
        with folder_lock(out, what="sweep"):
            done = {
                k: r for k, r in load_records(out, points).items()
                if r.runner == str(runner) and r.evaluate == evaluate and (r.status == "ok" or not retry_failed)
            }
            todo = [p for p in points if p.key not in done]
            total = len(points)
            if start is not None:
                start(len(done), total)
            finished = dict(done)

            def record(d: dict[str, Any]) -> None:
                rec = PointRecord.from_dict(d)
                if rec.key in finished and rec.key not in done:
                    return  # already recorded by this run
                write_json(_record_path(out, rec.key), d)
                finished[rec.key] = rec
                if progress is not None:
                    progress(rec, len(finished), total)

            n_workers = workers or os.cpu_count() or 1
            try:
                if todo:
                    order = _ordered_for_reuse(todo)  # the toolkit's runners (synth.study.runner) keep this order
                    tasks = [(p, runner, str(out), evaluate) for p in order]
                    if client is not None:
                        run_dask(tasks, execute_point, client, record, keys=[f"synth-sweep-{p.key}" for p in order])
                    elif n_workers == 1 or len(todo) == 1:
                        for p in todo:
                            record(execute_point(p, runner, str(out), evaluate))
                    else:
                        run_pool(tasks, execute_point, min(n_workers, len(todo)), record)
            except KeyboardInterrupt:
                raise SweepInterrupted(out, recorded=len(finished), computed=len(finished) - len(done),
                                       total=total) from None
            records = tuple(finished[p.key] for p in points)
            files, names, mask = write_front(cfg, out, points, records, limit_records=list(limit_records))
            meta = {
                "name": cfg.name, "config_hash": config_hash(cfg), "points": total, "computed": len(todo),
                "skipped": len(done), "seconds": time.perf_counter() - t0,
                "workers": None if scheduler else n_workers,
                "scheduler": scheduler, "runner": str(runner), "evaluate": evaluate,
            }
            files.append(write_json(out / "sweep.json", meta))
    finally:
        if client is not None:
            client.close()
    return SweepResult(
        outdir=out, points=points, records=records, front=names, nondominated=tuple(bool(m) for m in mask),
        computed=len(todo), skipped=len(done), seconds=time.perf_counter() - t0, files=tuple(files),
    )


class SweepInterrupted(KeyboardInterrupt):
    """A sweep was interrupted (SIGINT, or SIGTERM turned into one); every finished point is recorded.

    Attributes
    ----------
    outdir : Path
    recorded : int
        Points recorded in ``outdir/points/`` (earlier runs included).
    computed : int
        Of them, computed by the interrupted run.
    total : int
        Points of the sweep.
    """

    def __init__(self, outdir: Path, *, recorded: int, computed: int, total: int):
        self.outdir, self.recorded, self.computed, self.total = Path(outdir), recorded, computed, total
        super().__init__(
            f"kept {recorded} of {total} points in {self.outdir}/points/ ({computed} computed "
            f"by this run), {total - recorded} not computed; the front was not written. Rerun the same "
            "command to resume"
        )

    def __str__(self) -> str:
        return str(self.args[0])


def _ordered_for_reuse(todo: Sequence[SweepPoint]) -> list[SweepPoint]:
    # points of one structure together, so each worker's cache hits
    return sorted(todo, key=lambda p: (structure_key(p.config), p.index))
