"""Result types of the truck evaluation: :class:`Scenario`, :class:`Figure`, :class:`Evaluation`.

A figure is one evaluated quantity (an RMS, a probability, a pulse peak, a power) of one controller
form at one load, speed and road or pulse, beside its limit and the passive truck's value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from synth.exceptions import SignalError


@dataclass(frozen=True)
class Scenario:
    """Where a figure was computed.

    Attributes
    ----------
    load : float
        Trailer load fraction (1 loaded, 0 unloaded).
    v : float
        Forward speed, m/s.
    road : str or None
        Stochastic road class (``"minor"``, ``"motorway"``) or None.
    pulse : str or None
        Rounded pulse of Table 2 (``"tiny"`` ... ``"huge"``) or None.
    """

    load: float
    v: float
    road: str | None = None
    pulse: str | None = None

    def label(self) -> str:
        """Short human label, e.g. ``"load 1.0, 25 m/s, minor"``."""
        what = self.road if self.road is not None else f"pulse {self.pulse}"
        return f"load {self.load:g}, {self.v:g} m/s, {what}"


@dataclass(frozen=True)
class Figure:
    """One evaluated figure of merit, with its limit and the passive truck's value.

    Attributes
    ----------
    name : str
        Figure name, e.g. ``"rms_acc_cabin_w"``, ``"peak_defl_susp_rear_comp"``.
    scenario : Scenario
    value : float
        The design's value, in `unit`.
    unit : str
    kind : str
        ``"rms"``, ``"peak"``, ``"probability"``, ``"power"``, ``"exposure"``, ``"vdv"``,
        ``"clipping"``.
    limit : float or None
        Effective limit the pass/fail test uses (None: informational figure, no limit).
    printed_limit : float or None
        The limit as printed in the spec where it differs from `limit` (effective-limit rule of
        docs/benchmark.md §4), else None.
    bound : str
        ``"upper"`` (value must be ≤ limit) or ``"lower"`` (value must be ≥ limit, compression peaks
        and allowed exposure times).
    passed : bool or None
        Whether the limit holds (None without a limit).
    margin : float or None
        Limit-relative margin, positive when passing: ``(limit - value)/|limit|`` for an upper bound,
        ``(value - limit)/|limit|`` for a lower one.
    passive_value : float or None
        The passive truck's value of the same figure and scenario.
    improvement : float or None
        Relative improvement over the passive truck, positive = better:
        ``(passive - value)/|passive|`` for figures to minimize, ``(value - passive)/|passive|`` for
        allowed exposure times.  None where not meaningful (passive value zero, clipping).
    """

    name: str
    scenario: Scenario
    value: float
    unit: str
    kind: str
    limit: float | None = None
    printed_limit: float | None = None
    bound: str = "upper"
    passed: bool | None = None
    margin: float | None = None
    passive_value: float | None = None
    improvement: float | None = None


def _make_figure(
    name: str,
    scenario: Scenario,
    value: float,
    unit: str,
    kind: str,
    *,
    limit: float | None = None,
    printed_limit: float | None = None,
    bound: str = "upper",
    passive_value: float | None = None,
    larger_is_better: bool = False,
) -> Figure:
    value = float(value)
    passed = margin = None
    if limit is not None:
        limit = float(limit)
        scale = abs(limit) if limit != 0.0 else 1.0
        margin = (limit - value) / scale if bound == "upper" else (value - limit) / scale
        # a limit holds or it does not: no pass tolerance (a design carries its margin instead)
        passed = bool(margin >= 0.0)
    if printed_limit is not None and limit is not None and math.isclose(printed_limit, limit):
        printed_limit = None
    improvement = None
    if passive_value is not None:
        passive_value = float(passive_value)
        # a passive value that is zero up to round-off (supplied power of a damper) has no ratio
        tiny = abs(passive_value) <= 1e-9 * max(abs(value), abs(passive_value))
        if not tiny and math.isfinite(passive_value) and math.isfinite(value):
            if larger_is_better:
                improvement = (value - passive_value) / abs(passive_value)
            elif bound == "lower":  # compression peaks: value closer to 0 is better
                improvement = (abs(passive_value) - abs(value)) / abs(passive_value)
            else:
                improvement = (passive_value - value) / abs(passive_value)
    return Figure(
        name=name,
        scenario=scenario,
        value=value,
        unit=unit,
        kind=kind,
        limit=limit,
        printed_limit=None if printed_limit is None else float(printed_limit),
        bound=bound,
        passed=passed,
        margin=margin,
        passive_value=passive_value,
        improvement=improvement,
    )


@dataclass(frozen=True)
class Evaluation:
    """All figures of one design (see :func:`evaluate`).

    Attributes
    ----------
    figures : tuple of Figure
    form : str
        ``"continuous"``, ``"discrete"`` or ``"passive"``.
    warnings : tuple of str
        Non-fatal findings (clipped measurements, a response that has not decayed, ...).
    """

    figures: tuple[Figure, ...]
    form: str
    warnings: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        """True when every figure that has a limit passes it."""
        return all(f.passed for f in self.figures if f.passed is not None)

    @property
    def passed_limits(self) -> bool:
        """True when every figure with a limit passes it, the Table 7 power references apart.

        docs/benchmark.md §5.5: the power figures come from another study and are order-of-magnitude
        references, not limits of this model (the passive damper supplies no power; any active
        design does), so they are reported beside the limits of Tables 5-7 rather than mixed in.
        """
        return all(f.passed for f in self.figures if f.passed is not None and f.kind != "power")

    @property
    def failures(self) -> tuple[Figure, ...]:
        """The figures that fail their limit."""
        return tuple(f for f in self.figures if f.passed is False)

    def by_name(self, name: str) -> tuple[Figure, ...]:
        """All figures called `name` (one per scenario).

        Raises
        ------
        SignalError
            If no figure has that name.
        """
        found = tuple(f for f in self.figures if f.name == name)
        if not found:
            names = sorted({f.name for f in self.figures})
            raise SignalError(f"no figure named {name!r}; figures are {names}")
        return found

    def figure(
        self, name: str, *, load: float, road: str | None = None, pulse: str | None = None
    ) -> Figure:
        """The figure `name` of one scenario (give `road` or `pulse`, or neither).

        Raises
        ------
        SignalError
            If the figure does not exist for that scenario.
        """
        for f in self.by_name(name):
            s = f.scenario
            if math.isclose(s.load, load) and s.road == road and s.pulse == pulse:
                return f
        raise SignalError(
            f"figure {name!r} not evaluated at load={load}, road={road!r}, pulse={pulse!r}"
        )

    def table(self, *, only_limits: bool = False) -> str:
        """A plain-text table: scenario, figure, value, limit, margin, passive, improvement."""
        header = (
            f"{'scenario':<28} {'figure':<32} {'value':>12} {'limit':>12} {'printed':>10} "
            f"{'margin':>8} {'passive':>12} {'impr.':>7}  ok"
        )
        rows = [header, "-" * len(header)]
        for f in self.figures:
            if only_limits and f.limit is None:
                continue
            lim = "" if f.limit is None else f"{f.limit:.4g}"
            pr = "" if f.printed_limit is None else f"{f.printed_limit:.4g}"
            mg = "" if f.margin is None else f"{100 * f.margin:+.1f}%"
            pv = "" if f.passive_value is None else f"{f.passive_value:.4g}"
            im = "" if f.improvement is None else f"{100 * f.improvement:+.1f}%"
            ok = {True: "yes", False: "NO", None: ""}[f.passed]
            rows.append(
                f"{f.scenario.label():<28} {f.name + ' [' + f.unit + ']':<32} {f.value:>12.4g} "
                f"{lim:>12} {pr:>10} {mg:>8} {pv:>12} {im:>7}  {ok}"
            )
        rows.append(f"overall: {'PASS' if self.passed else 'FAIL'} ({len(self.failures)} failing)")
        return "\n".join(rows)
