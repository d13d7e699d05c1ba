"""Regression on achieved norms: rerun the baseline problems and compare invariant metrics.

A baseline is one JSON file per problem under ``results/baselines/``::

    {"problem": "problems/h2.yaml", "fast": true, "runner": "synth.benchmark.regress:design_metrics",
     "config_hash": "…", "date": "2025-…", "versions": {…},
     "metrics": {"verified.comfort": {"value": 1.23, "rtol": 0.02, "atol": 1e-09}, …}}

Only realization-invariant quantities are stored — verified norms, closed-loop pole
summaries (spectral abscissa, slowest / fastest pole magnitudes, smallest damping), the
controller order, Hankel singular values, sample time, delay-loop spectral radius and the
evaluation figures — never controller matrices (a realization is unique only up to a state
transform, so matrices would fail for no reason and pass nothing of value).

Each metric carries its own tolerance: a check passes when
``|current − baseline| ≤ atol + rtol·|baseline|``. A metric in the baseline that the rerun
does not produce fails; new metrics are reported and ignored until ``--update``.
"""

from __future__ import annotations

import datetime as _dt
import importlib
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from synth.exceptions import ConfigError, ParameterError

__all__ = [
    "Tolerance",
    "MetricCheck",
    "ProblemReport",
    "DEFAULT_TOLERANCES",
    "DEFAULT_RUNNER",
    "tolerance_for",
    "pole_metrics",
    "synthesis_metrics",
    "design_metrics",
    "compare_metrics",
    "make_baseline",
    "load_baselines",
    "run_regression",
]

#: metric function of the truck problems
DEFAULT_RUNNER = "synth.benchmark.regress:design_metrics"
#: number of slowest / fastest closed-loop poles and of Hankel singular values recorded
N_POLES = 3
N_HSV = 6


@dataclass(frozen=True)
class Tolerance:
    """Per-metric tolerance: pass when ``|current − baseline| ≤ atol + rtol·|baseline|``.

    Attributes
    ----------
    rtol : float
        Relative tolerance (≥ 0).
    atol : float
        Absolute tolerance (≥ 0).
    """

    rtol: float
    atol: float

    def __post_init__(self) -> None:
        for name in ("rtol", "atol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ParameterError(f"tolerance {name} must be finite and >= 0, got {v!r}")


#: default tolerance by metric-name prefix (the longest matching prefix wins)
DEFAULT_TOLERANCES: dict[str, Tolerance] = {
    "verified.": Tolerance(0.02, 1e-9),    # the solver's path may move a verified norm by ~1 %
    "lmi.": Tolerance(0.02, 1e-9),
    "reduced.": Tolerance(0.03, 1e-9),
    "poles.": Tolerance(0.05, 1e-6),
    "n_c": Tolerance(0.0, 0.0),            # an order change is a regression
    "n_full": Tolerance(0.0, 0.0),
    "hsv.": Tolerance(0.05, 1e-9),
    "Ts": Tolerance(1e-9, 0.0),
    "delay.": Tolerance(0.01, 1e-6),
    "eval.": Tolerance(0.03, 1e-9),
    "meets_spec": Tolerance(0.0, 0.0),
    "verified_all": Tolerance(0.0, 0.0),
}


def tolerance_for(name: str) -> Tolerance:
    """Default :class:`Tolerance` of a metric (longest matching prefix of :data:`DEFAULT_TOLERANCES`).

    Parameters
    ----------
    name : str

    Returns
    -------
    Tolerance
    """
    best = ""
    for prefix in DEFAULT_TOLERANCES:
        if name.startswith(prefix) and len(prefix) > len(best):
            best = prefix
    return DEFAULT_TOLERANCES[best] if best else Tolerance(0.02, 1e-9)


# ---------------------------------------------------------------------------------------- metrics
def pole_metrics(poles: Sequence[complex] | np.ndarray, *, n: int = N_POLES) -> dict[str, float]:
    """Invariant summary of closed-loop poles.

    Parameters
    ----------
    poles : array_like of complex
    n : int
        How many slowest / fastest pole magnitudes.

    Returns
    -------
    dict
        ``poles.spectral_abscissa`` (largest real part), ``poles.min_damping`` (smallest
        ``−Re p / |p|``), ``poles.slowest_<k>`` and ``poles.fastest_<k>`` (|p|, rad/s, k = 1…n).
    """
    p = np.asarray(poles, complex).ravel()
    if p.size == 0:
        return {}
    mag = np.sort(np.abs(p))
    nz = np.abs(p) > 1e-12
    out = {
        "poles.spectral_abscissa": float(np.max(p.real)),
        "poles.min_damping": float(np.min(-p.real[nz] / np.abs(p[nz]))) if np.any(nz) else math.nan,
    }
    for k in range(min(n, p.size)):
        out[f"poles.slowest_{k + 1}"] = float(mag[k])
        out[f"poles.fastest_{k + 1}"] = float(mag[-1 - k])
    return out


def synthesis_metrics(syn: Any, *, names: Sequence[str] | None = None) -> dict[str, float]:
    """Metrics of a :class:`synth.synthesis.lmi.SynthesisResult`.

    Parameters
    ----------
    syn : SynthesisResult
    names : sequence of str, optional
        Names of the channel objectives in order (default ``<kind><index>``).

    Returns
    -------
    dict
        ``verified.<name>`` and ``lmi.<name>`` per channel objective, ``verified_all`` (0/1),
        ``n_full`` and the :func:`pole_metrics` of the closed loop.
    """
    ch = [r for r in syn.objectives if r.kind != "poleregion"]
    names = list(names) if names is not None else [f"{r.kind}{i}" for i, r in enumerate(ch)]
    if len(names) != len(ch):
        raise ParameterError(f"names must have one entry per channel objective ({len(ch)}), got {len(names)}")
    out: dict[str, float] = {}
    for n, r in zip(names, ch):
        out[f"verified.{n}"] = float(r.verified)
        out[f"lmi.{n}"] = float(r.bound)
    out["verified_all"] = float(bool(syn.verified))
    out["n_full"] = float(syn.controller.nstates)
    out.update(pole_metrics(np.linalg.eigvals(np.asarray(syn.closed_loop.A))))
    return out


def design_metrics(cfg: Any) -> dict[str, float]:
    """Metrics of one truck design: :func:`synth.benchmark.pipeline.run_design` with evaluation.

    Parameters
    ----------
    cfg : DesignConfig

    Returns
    -------
    dict
        :func:`synthesis_metrics` plus ``reduced.<name>``, ``n_c``, ``hsv.<k>`` (k = 1…6),
        ``Ts``, ``delay.spectral_radius``, ``meets_spec`` and ``eval.<form>/<name>/<scenario>``
        for every evaluated figure of the discrete controller (the one that would run).
    """
    from synth.synthesis.objectives import PoleRegion
    from synth.benchmark.pipeline import run_design

    res = run_design(cfg, evaluate=True)
    names = [n for n, o in zip(res.objective_names, res.objectives) if not isinstance(o, PoleRegion)]
    out = synthesis_metrics(res.synthesis, names=names)
    for n, v in zip(names, res.reduced_values):
        out[f"reduced.{n}"] = float(v)
    out["n_c"] = float(res.reduction.controller.nstates)
    hsv = getattr(res.reduction, "hsv", None)
    if hsv is not None:
        for k, s in enumerate(np.asarray(hsv, float).ravel()[:N_HSV]):
            out[f"hsv.{k + 1}"] = float(s)
    out["Ts"] = float(res.Ts)
    out["delay.spectral_radius"] = float(res.delay.spectral_radius)
    if res.evaluation is not None:
        from synth.benchmark.sweep import _figure_key

        out["meets_spec"] = float(bool(res.evaluation.passed))
        for form, f in res.evaluation.figures:
            if form == "discrete" or "discrete" not in cfg.evaluation.forms:
                out[f"eval.{_figure_key(f, form)}"] = float(f.value)
    return out


# ---------------------------------------------------------------------------------------- comparison
@dataclass(frozen=True)
class MetricCheck:
    """One metric compared with its baseline.

    Attributes
    ----------
    name : str
    baseline, current : float
        ``current`` is NaN when the rerun did not produce the metric.
    tolerance : Tolerance
    passed : bool
    note : str
        Why it failed (or ``""``).
    """

    name: str
    baseline: float
    current: float
    tolerance: Tolerance
    passed: bool
    note: str = ""

    @property
    def deviation(self) -> float:
        """Relative deviation ``|current − baseline| / |baseline|`` (inf for a zero baseline)."""
        d = abs(self.current - self.baseline)
        return d / abs(self.baseline) if self.baseline else (0.0 if d == 0 else math.inf)


def _num(x: Any) -> float:
    if isinstance(x, str) and x in ("nan", "inf", "-inf"):
        return float(x)
    return float(x)


def compare_metrics(baseline: Mapping[str, Mapping[str, Any]], current: Mapping[str, float]) -> tuple[MetricCheck, ...]:
    """Compare rerun metrics with a baseline's ``metrics`` section.

    Parameters
    ----------
    baseline : mapping name → {"value", "rtol", "atol"}
        Missing ``rtol`` / ``atol`` default to :func:`tolerance_for`.
    current : mapping name → float

    Returns
    -------
    tuple of MetricCheck
        One per baseline metric, in the baseline's order.
    """
    checks = []
    for name, spec in baseline.items():
        if not isinstance(spec, Mapping) or "value" not in spec:
            raise ConfigError(f"baseline metric {name!r} must be a mapping with a 'value', got {spec!r}")
        d = tolerance_for(name)
        tol = Tolerance(float(spec.get("rtol", d.rtol)), float(spec.get("atol", d.atol)))
        b = _num(spec["value"])
        if name not in current:
            checks.append(MetricCheck(name, b, math.nan, tol, False, "not produced by the rerun"))
            continue
        c = float(current[name])
        if math.isnan(b) or math.isnan(c):
            ok = math.isnan(b) and math.isnan(c)
        elif math.isinf(b) or math.isinf(c):
            ok = b == c
        else:
            ok = abs(c - b) <= tol.atol + tol.rtol * abs(b)
        note = "" if ok else f"|{c:.6g} − {b:.6g}| > {tol.atol:g} + {tol.rtol:g}·|{b:.6g}|"
        checks.append(MetricCheck(name, b, c, tol, ok, note))
    return tuple(checks)


@dataclass(frozen=True)
class ProblemReport:
    """The regression result of one baseline.

    Attributes
    ----------
    baseline : Path
        The baseline file.
    problem : str
        Problem path as stored.
    checks : tuple of MetricCheck
    new_metrics : tuple of str
        Metrics the rerun produced that the baseline lacks.
    error : str or None
        The rerun failed (message); then ``checks`` is empty.
    config_changed : bool
        The problem file no longer resolves to the baseline's config hash.
    updated : bool
        The baseline was rewritten (``update=True``).
    seconds : float
    """

    baseline: Path
    problem: str
    checks: tuple[MetricCheck, ...]
    new_metrics: tuple[str, ...]
    error: str | None
    config_changed: bool
    updated: bool
    seconds: float

    @property
    def passed(self) -> bool:
        """No error and every check passed."""
        return self.error is None and all(c.passed for c in self.checks)

    @property
    def failures(self) -> tuple[MetricCheck, ...]:
        """The failed checks."""
        return tuple(c for c in self.checks if not c.passed)


# ---------------------------------------------------------------------------------------- baselines
def _resolve_metric_fn(path: str) -> Callable[[Any], Mapping[str, float]]:
    if not isinstance(path, str) or ":" not in path:
        raise ConfigError(f"baseline runner must be 'module:function', got {path!r}")
    mod, _, fn = path.partition(":")
    try:
        f = getattr(importlib.import_module(mod), fn)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"baseline runner {path!r} cannot be imported: {exc}") from None
    return f


def _problem_path(problem: str, baseline_file: Path | None) -> Path:
    p = Path(problem)
    if p.is_absolute() or p.exists() or baseline_file is None:
        return p
    root = baseline_file.resolve().parent.parent.parent  # results/baselines/x.json → repo root
    return root / p if (root / p).exists() else p


def _metrics_section(values: Mapping[str, float], old: Mapping[str, Mapping[str, Any]] | None = None) -> dict:
    out = {}
    for name in sorted(values):
        prev = (old or {}).get(name)
        tol = tolerance_for(name)
        if isinstance(prev, Mapping):
            tol = Tolerance(float(prev.get("rtol", tol.rtol)), float(prev.get("atol", tol.atol)))
        out[name] = {"value": float(values[name]), "rtol": tol.rtol, "atol": tol.atol}
    return out


def make_baseline(problem: str | Path, *, fast: bool = False, runner: str = DEFAULT_RUNNER,
                  metrics: Mapping[str, float] | None = None,
                  old: Mapping[str, Mapping[str, Any]] | None = None, config: Any = None) -> dict[str, Any]:
    """A baseline document for a problem (runs it unless ``metrics`` are given).

    Parameters
    ----------
    problem : path
        Problem file, stored as given (relative paths are relative to the repository root).
    fast : bool
        Part of ``synth regress --fast`` (CI).
    runner : str
        ``"module:function"`` mapping a :class:`~synth.benchmark.config.DesignConfig` to metrics.
    metrics : mapping, optional
        Precomputed metrics.
    old : mapping, optional
        Previous ``metrics`` section whose tolerances are kept.
    config : DesignConfig, optional
        The loaded problem (default: read ``problem``).

    Returns
    -------
    dict
        JSON-ready baseline (write it with :func:`synth.results.write_json`).
    """
    from synth.benchmark.config import config_hash, load_config
    from synth.results import versions

    cfg = config if config is not None else load_config(problem)
    values = dict(metrics) if metrics is not None else dict(_resolve_metric_fn(runner)(cfg))
    return {
        "problem": str(problem),
        "name": cfg.name,
        "fast": bool(fast),
        "runner": runner,
        "config_hash": config_hash(cfg),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "versions": versions(),
        "metrics": _metrics_section(values, old),
    }


def _check_number(f: Path, name: str, key: str, x: Any, *, tolerance: bool) -> None:
    ok = not isinstance(x, bool) and (isinstance(x, (int, float)) or (not tolerance and x in ("nan", "inf", "-inf")))
    if ok and tolerance:
        ok = math.isfinite(x) and x >= 0
    if not ok:
        rule = ("a finite number >= 0" if tolerance
                else 'a number (or "nan", "inf", "-inf" as written for non-finite values)')
        raise ConfigError(f"baseline {f}: metrics.{name}.{key} must be {rule}, got {x!r}")


def check_baseline(doc: Any, f: str | Path) -> dict[str, Any]:
    """Check the layout of one baseline document before anything is rerun.

    Parameters
    ----------
    doc : object
        The parsed JSON of ``f``.
    f : path
        The file (for the message).

    Returns
    -------
    dict
        ``doc``.

    Raises
    ------
    ConfigError
        Not an object with ``problem`` (str) and ``metrics``; a metric that is not a mapping with a
        numeric ``value``; an ``rtol`` / ``atol`` that is not a finite number >= 0.  The message
        names the file, the field and the value.
    """
    f = Path(f)
    if not isinstance(doc, dict) or "problem" not in doc or not isinstance(doc.get("metrics"), dict):
        raise ConfigError(f"baseline {f}: expected an object with 'problem' and 'metrics' keys")
    if not isinstance(doc["problem"], str):
        raise ConfigError(f"baseline {f}: problem must be a path string, got {doc['problem']!r}")
    for name, spec in doc["metrics"].items():
        if not isinstance(spec, dict) or "value" not in spec:
            raise ConfigError(f"baseline {f}: metrics.{name} must be a mapping with a 'value', got {spec!r}")
        _check_number(f, name, "value", spec["value"], tolerance=False)
        for key in ("rtol", "atol"):
            if key in spec:
                _check_number(f, name, key, spec[key], tolerance=True)
    return doc


def load_baselines(directory: str | Path) -> list[tuple[Path, dict[str, Any]]]:
    """Every ``*.json`` baseline of a folder, sorted by file name, each checked (:func:`check_baseline`).

    Raises
    ------
    ConfigError
        A file that is not valid JSON or not a valid baseline (checked before any rerun).
    """
    out = []
    for f in sorted(Path(directory).glob("*.json")):
        try:
            doc = json.loads(f.read_text())
        except json.JSONDecodeError as exc:
            raise ConfigError(f"baseline {f}: not valid JSON: {exc}") from None
        out.append((f, check_baseline(doc, f)))
    return out


def run_regression(
    directory: str | Path,
    *,
    fast: bool = False,
    update: bool = False,
    only: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[ProblemReport, ...]:
    """Rerun every baseline problem of ``directory`` and compare (or, with ``update``, rewrite).

    Parameters
    ----------
    directory : path
        Folder of baseline JSON files (``results/baselines``).
    fast : bool
        Only the baselines marked ``"fast": true``.
    update : bool
        Rewrite each rerun baseline with the new values (tolerances kept), after comparing.
    only : sequence of str, optional
        Only baselines whose file stem or problem name is listed.
    progress : callable, optional
        Called with a message before each problem.

    Returns
    -------
    tuple of ProblemReport

    Raises
    ------
    ConfigError
        Missing folder, a folder without baselines, a selection (``fast``, ``only``) that leaves
        none (a regression that checks nothing must not pass), or a malformed baseline (every
        file is checked before any problem is rerun).
    """
    import time

    from synth.benchmark.config import config_hash, load_config
    from synth.exceptions import SynthError
    from synth.results import write_json

    d = Path(directory)
    if not d.is_dir():
        raise ConfigError(f"baselines folder {str(d)!r} does not exist (expected e.g. results/baselines)")
    baselines = load_baselines(d)
    if not baselines:
        raise ConfigError(f"baselines folder {str(d)!r} holds no baseline (*.json): nothing would be checked; "
                          "add one with `synth regress --add <problem.yaml>`")
    selected = [(f, doc) for f, doc in baselines
                if (not fast or doc.get("fast", False)) and (not only or f.stem in only or doc.get("name") in only)]
    if not selected:
        raise ConfigError(
            f"no baseline of {str(d)!r} is selected" + (" (none is marked fast)" if fast else "")
            + (f" (--only {list(only)} matches none of {[f.stem for f, _ in baselines]})" if only else "")
            + ": nothing would be checked")
    reports = []
    for f, doc in selected:
        t0 = time.perf_counter()
        if progress:
            progress(f"{f.name}: {doc['problem']}")
        runner = doc.get("runner", DEFAULT_RUNNER)
        changed = False
        try:
            cfg = load_config(_problem_path(doc["problem"], f))
            changed = doc.get("config_hash") not in (None, config_hash(cfg))
            current = dict(_resolve_metric_fn(runner)(cfg))
        except (SynthError, ArithmeticError, ValueError, RuntimeError) as exc:
            reports.append(ProblemReport(f, doc["problem"], (), (), f"{type(exc).__name__}: {exc}", changed, False,
                                         time.perf_counter() - t0))
            continue
        checks = compare_metrics(doc["metrics"], current)
        new = tuple(sorted(set(current) - set(doc["metrics"])))
        if update:
            new_doc = make_baseline(doc["problem"], fast=bool(doc.get("fast", False)), runner=runner,
                                    metrics=current, old=doc["metrics"], config=cfg)
            write_json(f, new_doc)
        reports.append(ProblemReport(f, doc["problem"], checks, new, None, changed, update, time.perf_counter() - t0))
    return tuple(reports)
