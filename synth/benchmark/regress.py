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

The comparison, the tolerances, the baseline documents and their checks are the toolkit's
(:mod:`synth.study.regress`, re-exported here); this module holds what is the truck's: the design
metrics, their default tolerances (:data:`DEFAULT_TOLERANCES`) and the driver that reruns a problem
file (:func:`run_regression`, :func:`make_baseline`).
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from synth.exceptions import ParameterError
from synth.study import regress as _study
from synth.study.regress import (
    MetricCheck,
    ProblemReport,
    Tolerance,
    check_baseline,
    load_baselines,
    metrics_section,
    resolve_runner,
    select_baselines,
)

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
    "check_baseline",
    "run_regression",
]

#: metric function of the truck problems
DEFAULT_RUNNER = "synth.benchmark.regress:design_metrics"
#: number of slowest / fastest closed-loop poles and of Hankel singular values recorded
N_POLES = 3
N_HSV = 6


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
    # figures that amplify the LMI's non-unique back-off point (measured across two machines, the same
    # packages: verified norms within 2 %, these moved by up to 14 % / 4.7 % / 3.8 %): an exceedance
    # probability 2Q(L/σ) moves by about (L/σ)² times the relative change of σ (10-20 × at 3-4 σ), a power is a
    # product of two signals, the tiny pulse's force peak is set in its first samples
    "eval.reduced/prob_": Tolerance(0.25, 1e-9),
    "eval.discrete/prob_": Tolerance(0.25, 1e-9),
    "eval.reduced/power_": Tolerance(0.10, 1e-9),
    "eval.discrete/power_": Tolerance(0.10, 1e-9),
    "eval.reduced/peak_power_": Tolerance(0.10, 1e-9),
    "eval.discrete/peak_power_": Tolerance(0.10, 1e-9),
    "eval.reduced/peak_force_actuator": Tolerance(0.06, 1e-9),
    "eval.discrete/peak_force_actuator": Tolerance(0.06, 1e-9),
    "meets_spec": Tolerance(0.0, 0.0),
    "verified_all": Tolerance(0.0, 0.0),
}


def tolerance_for(name: str) -> Tolerance:
    """Default :class:`Tolerance` of a design metric (longest matching prefix of :data:`DEFAULT_TOLERANCES`).

    Parameters
    ----------
    name : str

    Returns
    -------
    Tolerance
    """
    return _study.tolerance_for(name, DEFAULT_TOLERANCES)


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
def compare_metrics(baseline: Mapping[str, Mapping[str, Any]], current: Mapping[str, float]) -> tuple[MetricCheck, ...]:
    """Compare rerun metrics with a baseline's ``metrics`` section (:func:`synth.study.regress.compare_metrics`
    with the design metrics' default tolerances, :func:`tolerance_for`).

    Parameters
    ----------
    baseline : mapping name → {"value", "rtol", "atol"}
    current : mapping name → float

    Returns
    -------
    tuple of MetricCheck
    """
    return _study.compare_metrics(baseline, current, tolerance_for)


# ---------------------------------------------------------------------------------------- baselines
_resolve_metric_fn = resolve_runner  # module attribute: the driver looks it up at call time


def _problem_path(problem: str, baseline_file: Path | None) -> Path:
    p = Path(problem)
    if p.is_absolute() or p.exists() or baseline_file is None:
        return p
    root = baseline_file.resolve().parent.parent.parent  # results/baselines/x.json → repo root
    return root / p if (root / p).exists() else p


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
        "metrics": metrics_section(values, tolerance_for, old),
    }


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

    selected = select_baselines(directory, fast=fast, only=only)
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
