"""The passive truck's figures (cached) and the assembly of the stochastic and pulse figures of a
controller form beside them.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from typing import Any

import numpy as np

from synth.benchmark.comfort import fatigue_boundary
from synth.benchmark.evaluate.constants import DEFLECTIONS, MEASUREMENTS, _OMEGA_MAX, _unit
from synth.benchmark.evaluate.controller import _Controller
from synth.benchmark.evaluate.figures import Figure, Scenario, _make_figure
from synth.benchmark.evaluate.models import _closed_loop_poles, _table7
from synth.benchmark.evaluate.pulses import _pulse_values, _simulate_pulse
from synth.benchmark.evaluate.stats import exceedance_probability, iso_exposure_hours
from synth.benchmark.evaluate.stochastic import _spectral, _stochastic_values
from synth.benchmark.limits import effective_limits
from synth.exceptions import ParameterError


# ------------------------------------------------------------------------------ passive (cached)
_PASSIVE = _Controller(None, None, 0, None, np.zeros(4), _OMEGA_MAX)


@functools.lru_cache(maxsize=64)
def _passive_stochastic(params: Any, v: float, road: str) -> dict[str, Any]:
    poles = _closed_loop_poles(params, _PASSIVE)
    return _stochastic_values(params, v, road, _PASSIVE, _spectral(params, v, _PASSIVE, poles))


@functools.lru_cache(maxsize=64)
def _passive_pulse(params: Any, v: float, pulse: str, Ts: float | None = None) -> tuple[dict[str, float], bool]:
    """Peak figures of the passive truck on one pulse, simulated on the fine grid a form with sample
    time `Ts` is simulated on (``None``: the continuous forms' grid).

    The effective limit of a variable is the larger of its printed limit and the passive truck's own
    peak (docs/benchmark.md §4); a peak set before any controller can act (the front tire on the tiny
    pulse) is then compared like with like: the passive and the controlled responses share the road's
    interpolation on the fine grid, so the O(dt²) error of that interpolation (2e-6 of the tiny-pulse
    front-tire peak between the continuous and the sampled-data grids) cannot decide the verdict.
    """
    poles = _closed_loop_poles(params, _PASSIVE)
    series, info = _simulate_pulse(params, v, pulse, dataclasses.replace(_PASSIVE, Ts=Ts), poles)
    return _pulse_values(series), bool(info["decayed"])


def _iso_boundaries() -> dict[str, tuple[float, float]]:
    """(8 h, 1 h) FDP boundary in the band where the Table 4 weight is 1 (Table 3, synth.benchmark.comfort)."""

    return {
        axis: (float(fatigue_boundary(f, 8, axis)), float(fatigue_boundary(f, 1, axis)))
        for axis, f in (("vertical", 4.0), ("horizontal", 2.0))
    }


def _stochastic_figures(
    sc: Scenario, d: dict[str, Any], p: dict[str, Any], limits: dict[str, tuple[float, float]],
    max_exceedance: float, force_limit: float,
) -> list[Figure]:
    figs: list[Figure] = []
    for name in (
        "acc_cabin_w", "acc_driver_w", "acc_cabin", "acc_cabin_pitch", "acc_trailer_w",
        "acc_trailer_x_w", "acc_trailer_pitch",
    ):
        figs.append(_make_figure(f"rms_{name}", sc, d[name], _unit(name), "rms", passive_value=p[name]))
    iso = _iso_boundaries()
    for name in ("acc_cabin_w", "acc_driver_w"):
        figs.append(
            _make_figure(
                f"exposure_{name.removesuffix('_w')}", sc, iso_exposure_hours(d[name], *iso["vertical"]),
                "h", "exposure", passive_value=iso_exposure_hours(p[name], *iso["vertical"]),
                larger_is_better=True,
            )
        )
    for name in DEFLECTIONS:
        figs.append(_make_figure(f"rms_{name}", sc, d[name], "m", "rms", passive_value=p[name]))
        lo, hi = limits[name]
        pd, pp = exceedance_probability(d[name], lo, hi), exceedance_probability(p[name], lo, hi)
        figs.append(
            _make_figure(
                f"prob_{name}", sc, pd, "1", "probability", limit=max(max_exceedance, pp),
                printed_limit=max_exceedance, passive_value=pp,
            )
        )
    for name in ("rate_susp_rear", "force_tire_rear", "force_actuator"):
        figs.append(_make_figure(f"rms_{name}", sc, d[name], _unit(name), "rms", passive_value=p[name]))
    pf = exceedance_probability(d["force_actuator"], -force_limit, force_limit)
    pfp = exceedance_probability(p["force_actuator"], -force_limit, force_limit)
    figs.append(
        _make_figure(
            "prob_force_actuator", sc, pf, "1", "probability", limit=max(max_exceedance, pfp),
            printed_limit=max_exceedance, passive_value=pfp,
        )
    )
    t7 = _table7()
    ref = t7[sc.road] if sc.road in t7 else None
    for what in ("dissipated", "supplied"):
        lim = printed = None
        if ref is not None:
            printed = ref[what]
            # Table 7 prints "≈0" supplied power on the motorway; an exact 0 would fail any actuator
            # that ever does work, so the (larger) minor-road reference is used as the effective limit
            lim = printed if printed > 0 else t7["minor"][what]
        figs.append(
            _make_figure(
                f"power_{what}", sc, getattr(d["power"], what), "W", "power", limit=lim,
                printed_limit=printed, passive_value=getattr(p["power"], what),
            )
        )
    return figs


def _pulse_figures(
    sc: Scenario, d: dict[str, float], p: dict[str, float], limits: dict[str, tuple[float, float]],
    force_limit: float, info: dict[str, Any],
) -> list[Figure]:
    figs: list[Figure] = []
    eff = effective_limits(
        limits, {n: (p[f"peak_{n}_comp"], p[f"peak_{n}_ext"]) for n in DEFLECTIONS}
    )
    for name in DEFLECTIONS:
        lo, hi = limits[name]
        ext, comp = f"peak_{name}_ext", f"peak_{name}_comp"
        figs.append(
            _make_figure(ext, sc, d[ext], "m", "peak", limit=eff[name][1], printed_limit=hi, passive_value=p[ext])
        )
        figs.append(
            _make_figure(
                comp, sc, d[comp], "m", "peak", limit=eff[name][0], printed_limit=lo, bound="lower",
                passive_value=p[comp],
            )
        )
    figs.append(
        _make_figure(
            "peak_force_actuator", sc, d["peak_force_actuator"], "N", "peak", limit=force_limit,
            passive_value=p["peak_force_actuator"],
        )
    )
    t7 = _table7()["pulse"]
    for what in ("dissipated", "supplied"):
        key = f"peak_power_{what}"
        figs.append(_make_figure(key, sc, d[key], "W", "power", limit=t7[what], passive_value=p[key]))
    for s in ("acc_cabin", "acc_cabin_w", "acc_driver_w", "acc_cabin_pitch", "acc_trailer"):
        key = f"peak_{s}"
        figs.append(_make_figure(key, sc, d[key], _unit(s.removesuffix("_w")), "peak", passive_value=p[key]))
    figs.append(
        _make_figure("vdv_acc_cabin_w", sc, d["vdv_acc_cabin_w"], "m/s^1.75", "vdv", passive_value=p["vdv_acc_cabin_w"])
    )
    if info.get("clipped") is not None:
        for m, c in zip(MEASUREMENTS, info["clipped"]):
            if c is not None:
                figs.append(_make_figure(f"clipped_{m}", sc, c / info["n_samples"], "1", "clipping"))
    return figs


def _check_names(values: Sequence[str], known: Sequence[str], what: str) -> tuple[str, ...]:
    if isinstance(values, str):
        values = (values,)
    values = tuple(values)
    for x in values:
        if x not in known:
            raise ParameterError(f"unknown {what} {x!r}; {what}s are {list(known)}")
    return values
