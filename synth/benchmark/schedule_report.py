"""Comfort against the trailer load θ: passive, fixed, scheduled and the limit of performance (issue 14).

Takes the summaries ``synth tune`` writes (a scheduled run's ``schedule.json``, a fixed run's
``tune.json``, parsed) and the ``limit.json`` records of ``synth limit``, and draws the weighted cabin
RMS at each evaluated load, with the loads at which a controller misses a limit marked.  Nothing is
recomputed: every number is the independent evaluation the runs wrote.  ``synth schedule-plot``
(:mod:`synth.cli.tune`) reads the files and writes the PNG.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from synth.exceptions import ParameterError

__all__ = ["ComfortSeries", "comfort_series", "passive_series", "limit_series", "comfort_vs_load_png"]


@dataclass(frozen=True)
class ComfortSeries:
    """One curve of the plot.

    Attributes
    ----------
    label : str
    loads : tuple of float
    comfort : tuple of float
        Weighted cabin RMS, m/s².
    held : tuple of bool or None
        Per load: every limit held (Table 7 power references apart); None where not judged (passive,
        limit of performance).
    """

    label: str
    loads: tuple[float, ...]
    comfort: tuple[float, ...]
    held: tuple[bool | None, ...] = field(default=())


def _evaluation(summary: Any, what: str) -> dict[str, Any]:
    if not isinstance(summary, dict) or not isinstance(summary.get("evaluation"), dict):
        raise ParameterError(f"{what}: no 'evaluation' section (a schedule.json or tune.json of synth tune)")
    return summary["evaluation"]


def comfort_series(summary: dict[str, Any], form: str, label: str, *, what: str = "summary") -> ComfortSeries:
    """The evaluated comfort of controller `form` per load of a parsed ``schedule.json`` / ``tune.json``.

    Raises
    ------
    ParameterError
        Not such a summary (`what` names it in the message), or one without that form.
    """
    pts = []
    for L, entry in _evaluation(summary, what).items():
        r = entry.get(form)
        if r is None or "comfort" not in r:
            continue
        pts.append((float(L), float(r["comfort"]), bool(r["holds_limits_except_power_references"])))
    if not pts:
        raise ParameterError(f"{what}: no evaluated controller named {form!r}")
    pts.sort()
    return ComfortSeries(label, tuple(p[0] for p in pts), tuple(p[1] for p in pts), tuple(p[2] for p in pts))


def passive_series(summary: dict[str, Any], *, what: str = "summary") -> ComfortSeries:
    """The passive truck's comfort per load of a parsed ``schedule.json`` / ``tune.json``."""
    pts = []
    for L, entry in _evaluation(summary, what).items():
        p = entry.get("passive")
        if p is None:  # a fixed tune writes the passive value in every form's entry
            p = next((r["passive"] for r in entry.values() if isinstance(r, dict) and "passive" in r), None)
        if p is not None:
            pts.append((float(L), float(p)))
    pts.sort()
    return ComfortSeries("passive", tuple(p[0] for p in pts), tuple(p[1] for p in pts))


def limit_series(records: list[tuple[str, Any]], *, road: str = "minor", v: float = 25.0) -> ComfortSeries:
    """The continuous limits of performance (``sample_time`` None) among `records`
    (:func:`synth.results.read_limit_records`) on `road` at speed `v`, one per load (the lowest
    value where several exist: each is an upper bound on the best attainable cost)."""
    best: dict[float, float] = {}
    for _, rec in records:
        p = rec.get("problem", {}) if isinstance(rec, dict) else {}
        if p.get("sample_time") is not None or p.get("road") != road or abs(float(p.get("v", -1.0)) - v) > 1e-9:
            continue
        if p.get("factors"):
            continue
        L = float(p["load"])
        best[L] = min(best.get(L, float("inf")), float(rec["value"]))
    loads = tuple(sorted(best))
    return ComfortSeries("continuous limit of performance (any LTI)", loads, tuple(best[L] for L in loads))


def comfort_vs_load_png(series: list[ComfortSeries], *, title: str = "") -> bytes:
    """PNG of comfort against θ, one line per series; a load where a controller misses a limit is
    an open marker (a filled one: every limit held but the Table 7 power references)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from synth.benchmark.report import _png

    fig, ax = plt.subplots(figsize=(9.0, 4.2))
    styles = {"passive": dict(color="0.4", ls="--", marker="s")}
    markers = ["o", "D", "^", "v", "P"]
    k = 0
    for s in series:
        st = styles.get(s.label)
        if st is None and s.label.startswith("continuous"):
            st = dict(color="k", ls=":", marker="*", ms=10)
        if st is None:
            st = dict(marker=markers[k % len(markers)])
            k += 1
        (line,) = ax.plot(s.loads, s.comfort, label=s.label, lw=1.5, ls=st.get("ls", "-"),
                          color=st.get("color"), marker="none")
        col = line.get_color()
        held = s.held or (None,) * len(s.loads)
        for L, c, h in zip(s.loads, s.comfort, held):
            ax.plot([L], [c], marker=st["marker"], ms=st.get("ms", 7), color=col,
                    mfc=col if h in (True, None) else "white", mew=1.5)
    ax.plot([], [], "o", color="0.3", mfc="white", label="open marker: a limit missed")
    ax.set_xlabel("trailer load fraction θ")
    ax.set_ylabel("weighted cabin RMS, minor road (m/s²)")
    ax.set_xticks(sorted({L for s in series for L in s.loads}))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
    if title:
        ax.set_title(title, fontsize=9)
    return _png(fig)
