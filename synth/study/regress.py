"""Regression of studies against committed baselines: metrics compared with per-metric tolerances.

General toolkit (no truck names, no benchmark numbers).  A baseline is one JSON document per problem::

    {"problem": "problems/x.yaml", "fast": true, "runner": "package.module:function", "config_hash": "…",
     "metrics": {"some.metric": {"value": 1.23, "rtol": 0.02, "atol": 1e-09}, …}}

Each metric carries its own tolerance: a check passes when ``|current − baseline| ≤ atol + rtol·|baseline|``
(non-finite values must match exactly).  A metric in the baseline that the rerun does not produce
fails; new metrics are reported and ignored until the baseline is rewritten.  What the metrics are,
how a problem is run and where the baselines live is the application's (e.g.
:mod:`synth.benchmark.regress`): it passes a metric function (``"module:function"``) and a default
tolerance per metric name.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from synth.exceptions import ConfigError, ParameterError
from synth.study.runner import import_callable

__all__ = [
    "Tolerance",
    "MetricCheck",
    "ProblemReport",
    "tolerance_for",
    "compare_metrics",
    "metrics_section",
    "resolve_runner",
    "check_baseline",
    "load_baselines",
    "select_baselines",
]

#: tolerance (rtol, atol) of a metric no prefix of a table names
FALLBACK_TOLERANCE_RTOL, FALLBACK_TOLERANCE_ATOL = 0.02, 1e-9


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



def tolerance_for(name: str, table: Mapping[str, Tolerance]) -> Tolerance:
    """Default :class:`Tolerance` of a metric: the longest prefix of `name` in `table`.

    Parameters
    ----------
    name : str
        Metric name.
    table : mapping of str to Tolerance
        Tolerances by metric-name prefix.

    Returns
    -------
    Tolerance
        ``Tolerance(0.02, 1e-9)`` when no prefix matches.
    """
    best = ""
    for prefix in table:
        if name.startswith(prefix) and len(prefix) > len(best):
            best = prefix
    return table[best] if best else Tolerance(FALLBACK_TOLERANCE_RTOL, FALLBACK_TOLERANCE_ATOL)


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



def compare_metrics(baseline: Mapping[str, Mapping[str, Any]], current: Mapping[str, float],
                    default: Callable[[str], Tolerance]) -> tuple[MetricCheck, ...]:
    """Compare rerun metrics with a baseline's ``metrics`` section.

    Parameters
    ----------
    baseline : mapping name → {"value", "rtol", "atol"}
        Missing ``rtol`` / ``atol`` default to ``default(name)``.
    current : mapping name → float
    default : callable
        Default tolerance of a metric name.

    Returns
    -------
    tuple of MetricCheck
        One per baseline metric, in the baseline's order.

    Raises
    ------
    ConfigError
        A baseline metric that is not a mapping with a ``value``.
    """
    checks = []
    for name, spec in baseline.items():
        if not isinstance(spec, Mapping) or "value" not in spec:
            raise ConfigError(f"baseline metric {name!r} must be a mapping with a 'value', got {spec!r}")
        d = default(name)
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


def metrics_section(values: Mapping[str, float], default: Callable[[str], Tolerance],
                    old: Mapping[str, Mapping[str, Any]] | None = None) -> dict[str, dict[str, float]]:
    """The ``metrics`` section of a baseline: each value with its tolerance (an `old` section's kept).

    Parameters
    ----------
    values : mapping name → float
    default : callable
        Default tolerance of a metric name.
    old : mapping, optional
        A previous ``metrics`` section whose tolerances are kept.

    Returns
    -------
    dict
        ``{name: {"value", "rtol", "atol"}}``, names sorted.
    """
    out = {}
    for name in sorted(values):
        prev = (old or {}).get(name)
        tol = default(name)
        if isinstance(prev, Mapping):
            tol = Tolerance(float(prev.get("rtol", tol.rtol)), float(prev.get("atol", tol.atol)))
        out[name] = {"value": float(values[name]), "rtol": tol.rtol, "atol": tol.atol}
    return out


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



def resolve_runner(path: str) -> Callable[[Any], Mapping[str, float]]:
    """The metric function named ``"module:function"``.

    Raises
    ------
    ConfigError
        Not of that form, not importable, or not callable.
    """
    return import_callable(path, "baseline runner", ConfigError)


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



def select_baselines(directory: str | Path, *, fast: bool = False,
                     only: Sequence[str] | None = None) -> list[tuple[Path, dict[str, Any]]]:
    """The baselines of `directory` a regression reruns, every one checked first.

    Parameters
    ----------
    directory : path
        Folder of baseline JSON files.
    fast : bool
        Only the baselines marked ``"fast": true``.
    only : sequence of str, optional
        Only baselines whose file stem or ``name`` is listed.

    Returns
    -------
    list of (Path, dict)

    Raises
    ------
    ConfigError
        Missing folder, a folder without baselines, a selection that leaves none (a regression that
        checks nothing must not pass), or a malformed baseline.
    """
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
    return selected
