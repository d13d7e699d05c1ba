"""Limits of the benchmark: suspension (Table 5), tires (Table 6), actuator (Table 7).

All deflection limits are ``(lower, upper)`` in m with extension positive, keyed
by the truck model's output names.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal, Mapping

import numpy as np

from synth.exceptions import ParameterError
from synth.benchmark.params import TruckParameters, _load_yaml

__all__ = [
    "SUSPENSION_LIMITS",
    "TIRE",
    "ACTUATOR",
    "TireLimits",
    "ActuatorReference",
    "ActuatorLimits",
    "deflection_limits",
    "effective_limits",
]

_L = _load_yaml()["limits"]

SUSPENSION_LIMITS: Mapping[str, tuple[float, float]] = MappingProxyType({
    name: (float(lo), float(hi)) for name, (lo, hi) in
    ((k, v) for k, v in _L["suspension"].items() if k != "provenance")
})
"""Table 5: working space ``(compression, extension)`` of the axle suspensions and cabin mounts, m."""


@dataclass(frozen=True)
class TireLimits:
    """Table 6 (loaded truck).

    Attributes
    ----------
    max_compression : float
        Largest total tire compression, m (half the 0.206 m rim-to-road distance).
    force_limit : float
        Minimum tire force, N (0: no lift-off).
    static_compression : Mapping[str, float]
        Printed static compressions (= extension limits), m.
    compression : Mapping[str, float]
        Printed compression limits (negative deflection), m.
    provenance : str
    """

    max_compression: float
    force_limit: float
    static_compression: Mapping[str, float]
    compression: Mapping[str, float]
    provenance: str


TIRE = TireLimits(
    max_compression=float(_L["tire"]["max_compression"]),
    force_limit=float(_L["tire"]["force_limit"]),
    static_compression=MappingProxyType({k: float(v) for k, v in _L["tire"]["static_compression_printed"].items()}),
    compression=MappingProxyType({k: float(v) for k, v in _L["tire"]["compression_printed"].items()}),
    provenance=str(_L["tire"]["provenance"]),
)
"""Table 6 data."""


@dataclass(frozen=True)
class ActuatorReference:
    """One Table 7 row: power dissipated / supplied (kW) and whether average or peak."""

    power_dissipated_kw: float
    power_supplied_kw: float
    kind: str


@dataclass(frozen=True)
class ActuatorLimits:
    """Table 7: reference powers per road type and the peak force (N)."""

    references: Mapping[str, ActuatorReference]
    peak_force: float
    provenance: str


ACTUATOR = ActuatorLimits(
    references=MappingProxyType({
        key: ActuatorReference(float(d["power_dissipated_kw"]), float(d["power_supplied_kw"]), str(d["kind"]))
        for key, d in _L["actuator"].items() if isinstance(d, dict)
    }),
    peak_force=float(_L["actuator"]["peak_force"]),
    provenance=str(_L["actuator"]["provenance"]),
)
"""Table 7 data (order-of-magnitude references, docs/benchmark.md §5)."""

_WHEELS = ("front", "rear", "trailer")


def deflection_limits(
    params: TruckParameters,
    *,
    tire: Literal["auto", "printed", "model"] = "auto",
) -> dict[str, tuple[float, float]]:
    """Deflection limits ``(lower, upper)`` (m) by output name.

    Suspension and cabin mounts: Table 5 (load independent: self-levelling air
    springs, paper 5.3, docs/benchmark.md §5). Tires: upper = static compression (no lift-off),
    lower = −(0.103 − static compression) (paper 5.3, docs/benchmark.md §5).

    Parameters
    ----------
    params : TruckParameters
    tire : {"auto", "printed", "model"}
        Where the static tire compressions come from. ``"printed"``: Table 6
        (rounded, valid for the loaded truck only). ``"model"``: the 10-DOF
        model under gravity (:func:`synth.benchmark.truck.static_tire_compression`).
        ``"auto"`` (default): printed if `params` is exactly the loaded
        benchmark truck (Table 2 was computed with the printed values), model
        otherwise (any other load or a perturbed truck).

    Returns
    -------
    dict
        Keys ``defl_susp_front/rear/trailer``, ``defl_cabin_front/rear``,
        ``defl_tire_front/rear/trailer``.
    """
    if tire not in ("auto", "printed", "model"):
        raise ParameterError(f"tire must be 'auto', 'printed' or 'model', got {tire!r}")
    out = dict(SUSPENSION_LIMITS)
    use_printed = tire == "printed" or (tire == "auto" and params == TruckParameters.loaded())
    if use_printed:
        for w in _WHEELS:
            key = f"defl_tire_{w}"
            out[key] = (TIRE.compression[key], TIRE.static_compression[key])
    else:
        from synth.benchmark.truck import static_tire_compression

        static = static_tire_compression(params)
        for w, s in zip(_WHEELS, static):
            out[f"defl_tire_{w}"] = (-(TIRE.max_compression - float(s)), float(s))
    return out


def effective_limits(
    limits: Mapping[str, tuple[float, float]],
    passive_peaks: Mapping[str, tuple[float, float]],
) -> dict[str, tuple[float, float]]:
    """Effective pulse limits ``(min(lower, passive min), max(upper, passive max))``.

    docs/benchmark.md §4: no controller can change the first few ms of the response
    to a pulse, so a design is judged against the printed limit or the
    passive truck's own peak, whichever is looser, per variable and pulse.

    Parameters
    ----------
    limits : mapping
        Printed limits by name (e.g. from :func:`deflection_limits`).
    passive_peaks : mapping
        ``(min, max)`` of the passive truck's response per name; names absent
        here keep their printed limit.
    """
    out = {}
    for name, (lo, hi) in limits.items():
        if name in passive_peaks:
            pmin, pmax = passive_peaks[name]
            if not (np.isfinite(pmin) and np.isfinite(pmax)):
                raise ParameterError(f"passive peaks of {name} must be finite, got {(pmin, pmax)}")
            out[name] = (min(lo, float(pmin)), max(hi, float(pmax)))
        else:
            out[name] = (lo, hi)
    return out
