"""How much of the attainable comfort improvement a design reaches, judged against a computed limit.

A limit of performance (``synth limit``, :mod:`synth.benchmark.limit`) is the smallest weighted cabin RMS
acceleration any stabilizing LTI controller reaches under the specification.  Beside it a design's
comfort reads as the fraction of the attainable improvement

``(passive - design) / (passive - limit)``:

1 at the limit, 0 at the passive truck, negative when worse than passive.  It is reported only
against a limit of the same problem: the ``problem`` stored in the limit record (``limit.json``)
must equal :meth:`synth.benchmark.limit.LimitProblem.from_config` of the design's configuration, at the
record's load, in every field that defines the specification (:data:`SPEC_FIELDS`).  A record that
does not match, or is not a limit record at all, is set aside with the reason -- never an error.

Pure functions: :func:`synth.results.read_limit_records` reads the files, the CLI and
:mod:`synth.results` / :mod:`synth.benchmark.report` write what :func:`attainable` returns.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from synth.exceptions import ParameterError, SignalError, SynthError
from synth.benchmark.report import COMFORT_FIGURE

__all__ = [
    "SPEC_FIELDS",
    "FORMS",
    "attainable_fraction",
    "LimitMatch",
    "match_limit",
    "limit_verified",
    "AttainableEntry",
    "Attainable",
    "attainable",
]

#: fields of :class:`synth.benchmark.limit.LimitProblem` that define the specification a limit is computed for
SPEC_FIELDS = ("load", "v", "road", "pulses", "k_sigma", "force_limit", "factors", "noise", "ranges")
#: fields that change how (or under which extra conditions) the limit was computed; a difference is
#: reported beside the value, it does not reject the record
CONDITION_FIELDS = ("rms_bounds", "noise_force_rms", "pade_order", "omega_min", "sample_time", "max_sensitivity")
#: controller forms of a design, the realized one last
FORMS = ("full", "reduced", "discrete")
#: the realized (digital) form of a design
REALIZED = "discrete"
#: relative tolerance of the noise intensities (they are recomputed from bits and ranges)
NOISE_RTOL = 1e-6
#: relative tolerance of every other number (JSON keeps floats exactly)
RTOL = 1e-9
#: the limit's passive comfort must agree with the evaluation's this closely (same truck model)
PASSIVE_RTOL = 1e-3


def attainable_fraction(design: float, passive: float, limit: float) -> float:
    """Fraction of the attainable improvement a design reaches, ``(passive - design)/(passive - limit)``.

    Parameters
    ----------
    design : float
        The design's figure (e.g. weighted cabin RMS, m/s²), smaller is better.
    passive : float
        The passive truck's figure in the same scenario.
    limit : float
        The limit of performance: the best figure any admissible controller reaches.

    Returns
    -------
    float
        1 at the limit, 0 at the passive value, negative when the design is worse than passive,
        above 1 when it beats the limit (possible only outside the limit's constraints).

    Raises
    ------
    ParameterError
        A value is not finite, or ``limit >= passive`` (no improvement is attainable).
    """
    vals = {"design": design, "passive": passive, "limit": limit}
    for name, x in vals.items():
        if not (isinstance(x, (int, float)) and math.isfinite(x)):
            raise ParameterError(f"{name} must be a finite number, got {x!r}")
    gap = float(passive) - float(limit)
    if not gap > 0:
        raise ParameterError(f"no improvement is attainable: limit {limit!r} is not below passive {passive!r}")
    return (float(passive) - float(design)) / gap


# ----------------------------------------------------------------------------- problem matching
def _num(x: Any) -> float | None:
    """A JSON number (or ``"inf"``/``"-inf"``/``"nan"`` as :func:`synth.results.to_jsonable` writes it)."""
    if isinstance(x, bool):
        return None
    if isinstance(x, (int, float)):
        return float(x)
    if isinstance(x, str) and x in ("inf", "-inf", "nan"):
        return float(x)
    return None


def _same(a: Any, b: Any, rtol: float = RTOL) -> bool:
    """Equal up to `rtol` on numbers, elementwise on sequences and mappings."""
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, Mapping) or isinstance(b, Mapping):
        if not (isinstance(a, Mapping) and isinstance(b, Mapping)) or set(a) != set(b):
            return False
        return all(_same(a[k], b[k], rtol) for k in a)
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    if isinstance(a, Sequence) or isinstance(b, Sequence):
        if not (isinstance(a, Sequence) and isinstance(b, Sequence)) or len(a) != len(b):
            return False
        return all(_same(x, y, rtol) for x, y in zip(a, b))
    x, y = _num(a), _num(b)
    if x is None or y is None:
        return a == b
    return x == y or math.isclose(x, y, rel_tol=rtol, abs_tol=0.0)


def _pairs(x: Any) -> Any:
    """``[[name, value], ...]`` or a mapping as a dict (order-free); anything else unchanged."""
    if isinstance(x, Mapping):
        return dict(x)
    if isinstance(x, Sequence) and not isinstance(x, str) and all(
        isinstance(p, Sequence) and not isinstance(p, str) and len(p) == 2 for p in x
    ):
        return {str(k): v for k, v in x}
    return x


def _show(x: Any) -> str:
    if isinstance(x, float):
        return f"{x:.10g}"
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_show(v) for v in x) + "]"
    if isinstance(x, Mapping):
        return "{" + ", ".join(f"{k}: {_show(v)}" for k, v in x.items()) + "}"
    return repr(x)


def _record_error(record: Any) -> str | None:
    """Why `record` is not a limit record (None when it is one)."""
    if not isinstance(record, Mapping):
        return f"not a limit record (a JSON {type(record).__name__}, expected an object)"
    if not isinstance(record.get("problem"), Mapping):
        return "not a limit record (no 'problem' section)"
    for key in ("value", "passive"):
        x = _num(record.get(key))
        if x is None or not math.isfinite(x) or x <= 0:
            return f"not a limit record ('{key}' must be a positive number, got {record.get(key)!r})"
    if _num(record["problem"].get("load")) is None:
        return f"not a limit record (problem.load must be a number, got {record['problem'].get('load')!r})"
    return None


@dataclass(frozen=True)
class LimitMatch:
    """Whether a limit record was computed for a configuration's problem.

    Attributes
    ----------
    matched : bool
        Every field of :data:`SPEC_FIELDS` agrees.
    reasons : tuple of str
        Why not (one per differing field, or why the record is unusable); empty when matched.
    conditions : tuple of str
        Differences in :data:`CONDITION_FIELDS` (how the limit was computed: a digital controller,
        Padé delays, extra RMS bounds, ...), reported beside the value.
    """

    matched: bool
    reasons: tuple[str, ...] = ()
    conditions: tuple[str, ...] = ()


def match_limit(record: Any, cfg: Any, *, load: float | None = None) -> LimitMatch:
    """Compare a limit record with the limit problem of a configuration.

    Parameters
    ----------
    record : mapping
        The content of a ``limit.json`` written by ``synth limit``.
    cfg : synth.benchmark.config.DesignConfig
    load : float, optional
        Load fraction of the configuration's problem (default ``cfg.truck.load``), as
        :meth:`synth.benchmark.limit.LimitProblem.from_config`.

    Returns
    -------
    LimitMatch
        Never raises on a bad record: the reason is in :attr:`LimitMatch.reasons`.

    Notes
    -----
    The noise intensities agree within :data:`NOISE_RTOL` (with their band).  A digital limit
    (``sample_time`` set, :meth:`synth.benchmark.limit.LimitProblem.digital`) moves the same quantization noise
    to the Nyquist band of its ``Ts``; there the variances ``N · noise_band`` are compared.
    Pulses are compared as a set, factors as a mapping.  A spec field missing from the record is a
    mismatch.
    """
    from synth.benchmark.limit import LimitProblem

    err = _record_error(record)
    if err is not None:
        return LimitMatch(False, (err,))
    try:
        expected = LimitProblem.from_config(cfg, load=load)
    except SynthError as exc:
        return LimitMatch(False, (f"no limit problem for this configuration at load {load!r}: {exc}",))
    rec = record["problem"]
    reasons: list[str] = []
    for name in SPEC_FIELDS:
        if name not in rec:
            reasons.append(f"{name}: not in the limit record")
            continue
        got, want = rec[name], getattr(expected, name)
        if name == "noise":
            ok, got, want = _same_noise(rec, expected)
        elif name == "pulses":
            ok = isinstance(got, Sequence) and not isinstance(got, str) and _same(sorted(map(str, got)), sorted(want))
        elif name == "factors":
            got, want = _pairs(got), dict(want)
            ok = _same(got, want)
        else:
            ok = _same(got, want)
        if not ok:
            reasons.append(f"{name}: limit {_show(got)}, configuration {_show(want)}")
    conditions = []
    st = _num(rec.get("sample_time"))
    if st is not None:
        ds = rec.get("delay_samples", 1)
        conditions.append(f"digital controller at Ts = {st * 1e3:.3g} ms with {ds}-sample delay")
    for name in CONDITION_FIELDS:
        if name == "sample_time" or name not in rec:
            continue
        got, want = rec[name], getattr(expected, name, None)
        if name == "rms_bounds":
            got, want = _pairs(got), dict(want)
        if not _same(got, want):
            conditions.append(f"{name} = {_show(got)} (configuration: {_show(want)})")
    return LimitMatch(not reasons, tuple(reasons), tuple(conditions))


def _same_noise(rec: Mapping, expected: Any) -> tuple[bool, Any, Any]:
    """Compare the noise of a record with the expected problem's: (ok, shown record, shown expected)."""
    got = rec.get("noise")
    if not (isinstance(got, Sequence) and not isinstance(got, str) and len(got) == 4
            and all(_num(x) is not None for x in got)):
        return False, got, list(expected.noise)
    band = _num(rec.get("noise_band", expected.noise_band))
    if band is None:
        return False, {"noise_band": rec.get("noise_band")}, {"noise_band": expected.noise_band}
    if _num(rec.get("sample_time")) is not None:  # digital: same variance, moved to π/Ts
        var = [_num(x) * band for x in got]
        var0 = [x * expected.noise_band for x in expected.noise]
        return _same(var, var0, NOISE_RTOL), {"variance N·band": var}, {"variance N·band": var0}
    ok = _same([_num(x) for x in got], list(expected.noise), NOISE_RTOL) and _same(band, expected.noise_band)
    return ok, {"N": list(got), "band": band}, {"N": list(expected.noise), "band": expected.noise_band}


def limit_verified(record: Mapping) -> tuple[bool, str | None]:
    """Whether the limit's attaining controller passed its verification, and a note if not."""
    v = record.get("verification")
    if not isinstance(v, Mapping):
        return False, "no verification recorded for this limit"
    if v.get("passed") is True:
        return True, None
    detail = []
    if v.get("stable") is False:
        detail.append("unstable")
    for key in ("worst_peak_ratio", "worst_sigma_ratio", "comfort_mismatch"):
        x = _num(v.get(key))
        if x is not None:
            detail.append(f"{key} {x:.4g}")
    return False, "the limit failed its verification" + (f" ({', '.join(detail)})" if detail else "")


# ----------------------------------------------------------------------------- the section
@dataclass(frozen=True)
class AttainableEntry:
    """One limit beside the design, at one load.

    Attributes
    ----------
    file : str
        The limit record (``limit.json``).
    load, v : float
        Scenario of the comparison.
    road : str
        Road class of the comfort figure.
    limit : float
        Limit of the weighted cabin RMS, m/s².
    limit_passive : float
        The passive value the limit record holds.
    passive : float or None
        The evaluation's passive value (None: the design was not evaluated here).
    verified : bool
        The limit passed its verification; reported either way.
    design : dict of str to float or None
        The design's weighted cabin RMS per form (:data:`FORMS`; None where not evaluated).
    fraction : dict of str to float or None
        :func:`attainable_fraction` per form.
    conditions : tuple of str
        How the limit was computed, where it differs from the configuration's problem.
    unstable : tuple of str
        Forms whose closed loop is unstable at this load (not evaluated there).
    notes : tuple of str
        Anything else the reader needs (unverified limit, a form not evaluated, ...).
    """

    file: str
    load: float
    v: float
    road: str
    limit: float
    limit_passive: float
    passive: float | None
    verified: bool
    design: dict[str, float | None]
    fraction: dict[str, float | None]
    conditions: tuple[str, ...] = ()
    unstable: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    @property
    def realized(self) -> float | None:
        """Fraction reached by the realized (discrete) design."""
        return self.fraction.get(REALIZED)

    @property
    def limit_improvement(self) -> float:
        """The limit's improvement over passive, ``1 - limit/passive``."""
        return 1.0 - self.limit / (self.passive if self.passive is not None else self.limit_passive)

    def to_dict(self) -> dict[str, Any]:
        """The entry as written to ``summary.json``."""
        return {
            "file": self.file, "load": self.load, "v": self.v, "road": self.road, "figure": COMFORT_FIGURE,
            "limit": self.limit, "limit_passive": self.limit_passive, "passive": self.passive,
            "limit_improvement": self.limit_improvement, "verified": self.verified,
            "design": dict(self.design), "fraction": dict(self.fraction),
            "conditions": list(self.conditions), "unstable": list(self.unstable), "notes": list(self.notes),
        }

    def line(self) -> str:
        """One line for the terminal."""
        where = str(_folder(self.file))
        extra = "".join(f"; {c}" for c in self.conditions) + ("" if self.verified else "; limit UNVERIFIED")
        tail = f"(limit {self.limit:.4f} m/s², {where}{extra})"
        f = self.realized
        if f is not None:
            worse = " (worse than passive)" if f < 0 else ""
            return (f"load {self.load:g}: realized design reaches {100 * f:.0f} % of the attainable comfort "
                    f"improvement{worse} {tail}")
        if self.passive is not None and self.passive <= self.limit:
            return f"load {self.load:g}: no comfort improvement attainable {tail}"
        if REALIZED in self.unstable:
            return f"load {self.load:g}: realized design UNSTABLE at this load {tail}"
        return f"load {self.load:g}: realized design not evaluated at this load {tail}"


def _folder(file: str) -> Any:
    from pathlib import PurePath

    p = PurePath(file)
    return p.parent if p.name == "limit.json" else p


@dataclass(frozen=True)
class Attainable:
    """The limits of performance found for a design, and the records set aside.

    Attributes
    ----------
    entries : tuple of AttainableEntry
        One per matching limit record, in the order of ``evaluation.loads``, then by file.
    rejected : tuple of (file, reason)
        Records that are not limits of this problem (or not limit records).
    """

    entries: tuple[AttainableEntry, ...] = ()
    rejected: tuple[tuple[str, str], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The ``attainable`` section of ``summary.json``."""
        return {
            "figure": COMFORT_FIGURE,
            "entries": [e.to_dict() for e in self.entries],
            "rejected": [{"file": f, "reason": r} for f, r in self.rejected],
        }

    def lines(self) -> list[str]:
        """One line per entry for the terminal (:meth:`AttainableEntry.line`)."""
        return [e.line() for e in self.entries]


def attainable(cfg: Any, evaluation: Any, records: Iterable[tuple[str, Any]]) -> Attainable:
    """Set a design beside every limit record of its problem.

    Parameters
    ----------
    cfg : synth.benchmark.config.DesignConfig
        The design's configuration.
    evaluation : synth.benchmark.pipeline.DesignEvaluation or None
        The design's evaluation (None: not evaluated; the limits are still listed).
    records : iterable of (file, record)
        Limit records (``limit.json`` contents) with where they came from,
        as :func:`synth.results.read_limit_records` returns them.

    Returns
    -------
    Attainable
        A record is used when its load is one of ``cfg.evaluation.loads`` and
        :func:`match_limit` agrees at that load, and its passive comfort equals the evaluation's
        within :data:`PASSIVE_RTOL`; otherwise it is in :attr:`Attainable.rejected` with the reason.
    """
    loads = [float(x) for x in cfg.evaluation.loads]
    entries: list[tuple[int, str, AttainableEntry]] = []
    rejected: list[tuple[str, str]] = []
    for file, record in records:
        file = str(file)
        err = _record_error(record)
        if err is not None:
            rejected.append((file, err))
            continue
        load = float(_num(record["problem"]["load"]))
        idx = next((i for i, x in enumerate(loads) if math.isclose(x, load, abs_tol=1e-9)), None)
        if idx is None:
            rejected.append((file, f"load {load:g} is not evaluated by this configuration "
                                   f"(evaluation.loads {[float(x) for x in loads]})"))
            continue
        m = match_limit(record, cfg, load=load)
        if not m.matched:
            rejected.append((file, "not the same problem: " + "; ".join(m.reasons)))
            continue
        entry = _entry(file, record, m, cfg, evaluation, load)
        if isinstance(entry, str):
            rejected.append((file, entry))
            continue
        entries.append((idx, file, entry))
    entries.sort(key=lambda t: (t[0], t[1]))
    return Attainable(entries=tuple(e for _i, _f, e in entries), rejected=tuple(rejected))


def _entry(file: str, record: Mapping, match: LimitMatch, cfg: Any, evaluation: Any,
           load: float) -> AttainableEntry | str:
    """The entry of one matching record, or why it cannot be used."""
    road = str(record["problem"]["road"])
    value, limit_passive = float(_num(record["value"])), float(_num(record["passive"]))
    verified, vnote = limit_verified(record)
    notes: list[str] = [] if vnote is None else [vnote]
    unstable: list[str] = []
    design: dict[str, float | None] = dict.fromkeys(FORMS)
    passive = None
    if evaluation is None:
        notes.append("the design was not evaluated (--no-eval)")
    else:
        evaluated = {fo: e for fo, lo, e in evaluation.evaluations if math.isclose(lo, load, abs_tol=1e-9)}
        unstable = [fo for fo, lo, _m in evaluation.instabilities if math.isclose(lo, load, abs_tol=1e-9)]
        for form in FORMS:
            ev = evaluated.get(form)
            if ev is None:
                continue
            try:
                fig = ev.figure(COMFORT_FIGURE, load=load, road=road)
            except SignalError:
                notes.append(f"{COMFORT_FIGURE} on the {road} road not evaluated for the {form} form")
                continue
            design[form] = float(fig.value)
            if passive is None and fig.passive_value is not None:
                passive = float(fig.passive_value)
    if passive is not None and not math.isclose(passive, limit_passive, rel_tol=PASSIVE_RTOL):
        return (f"passive comfort differs: limit {limit_passive:.6g}, evaluation {passive:.6g} m/s² "
                f"(more than {100 * PASSIVE_RTOL:g} %): not computed on the same truck model")
    fraction: dict[str, float | None] = {}
    for form, x in design.items():
        fraction[form] = None
        if x is None or passive is None:
            continue
        try:
            fraction[form] = attainable_fraction(x, passive, value)
        except ParameterError:
            continue
        if fraction[form] > 1.0 + 1e-9:
            notes.append(f"the {form} form beats the limit: it cannot hold every constraint of the limit "
                         "(see the evaluation), or the limit is not converged")
    if unstable:
        notes.append(f"closed loop unstable at load {load:g} ({', '.join(unstable)}): not evaluated there")
    if passive is not None and passive <= value:
        notes.append("the limit is no better than passive: no improvement is attainable")
    return AttainableEntry(
        file=file, load=load, v=float(_num(record["problem"]["v"])), road=road, limit=value,
        limit_passive=limit_passive, passive=passive, verified=verified, design=design, fraction=fraction,
        conditions=match.conditions, unstable=tuple(unstable), notes=tuple(notes),
    )
