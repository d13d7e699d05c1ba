"""Physical parameters of the DAF tractor-semitrailer (Table 9 of the benchmark).

The numbers live in ``synth/benchmark/data/benchmark.yaml`` with their provenance; this
module reads them into the frozen :class:`TruckParameters`, whose field names
are exactly the symbols of docs/benchmark.md §2.

Examples
--------
>>> from synth.benchmark.params import TruckParameters
>>> p = TruckParameters.loaded()
>>> p.M_t
30000.0
>>> TruckParameters.at_load(0.5).M_t
15800.0
>>> p.perturbed(M_t=1.1).M_t
33000.0
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, fields
from importlib import resources
from typing import Any

import yaml

from synth.exceptions import ParameterError

__all__ = [
    "GRAVITY",
    "TruckParameters",
    "benchmark_data",
    "PARAMETER_NAMES",
    "LENGTH_NAMES",
    "LOAD_DEPENDENT",
]


@functools.cache
def _load_yaml() -> dict[str, Any]:
    text = resources.files("synth.benchmark").joinpath("data", "benchmark.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)


def benchmark_data() -> dict[str, Any]:
    """Return the parsed ``benchmark.yaml`` (a fresh deep copy).

    Returns
    -------
    dict
        Every number of the benchmark with its provenance string, as stored in
        ``synth/benchmark/data/benchmark.yaml``.
    """
    import copy

    return copy.deepcopy(_load_yaml())


GRAVITY: float = float(_load_yaml()["gravity"]["value"])
"""Gravitational acceleration, m/s² (docs/benchmark.md §3)."""


@dataclass(frozen=True)
class TruckParameters:
    """Table 9 parameters of the 10-DOF tractor-semitrailer model (SI units).

    Field names are the symbols of docs/benchmark.md §2: stiffnesses ``k_*`` [N/m],
    dampings ``b_*`` [N s/m], masses ``m_*``/``M_*`` [kg], pitch inertias
    ``J_*`` [kg m²] and the lengths ``a`` ... ``o`` [m].

    Validation rules (violations raise :class:`~synth.exceptions.ParameterError`):
    every value must be finite; stiffnesses, masses, inertias and dampings must
    be positive, except ``b_sr`` which may be zero (the active plant replaces
    the rear damper by the actuator); lengths must be positive, except the two
    heights ``f`` and ``g`` which may be zero. Tires have no damping in this
    model, so there is no tire-damping field.

    Use :meth:`loaded`, :meth:`unloaded` or :meth:`at_load` to build the
    benchmark truck, :meth:`perturbed` for relative and :meth:`replace` for
    absolute changes.
    """

    k_tf: float
    k_tr: float
    k_tt: float
    k_sf: float
    k_sr: float
    k_st: float
    k_cf: float
    k_cr: float
    k_mf: float
    k_mr: float
    b_sf: float
    b_sr: float
    b_st: float
    b_cf: float
    b_cr: float
    b_mf: float
    b_mr: float
    m_af: float
    m_ar: float
    m_at: float
    M_ch: float
    M_t: float
    M_cb: float
    M_m: float
    J_ch: float
    J_t: float
    J_cb: float
    J_m: float
    a: float
    b: float
    c: float
    d: float
    e: float
    f: float
    g: float
    h: float
    i: float
    j: float
    k: float
    l: float  # noqa: E741  (Table 9 symbol)
    m: float
    n: float
    o: float

    def __post_init__(self) -> None:
        for fld in fields(self):
            raw = getattr(self, fld.name)
            try:
                value = float(raw)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"parameter {fld.name} must be a real number, got {raw!r}"
                ) from None
            if not math.isfinite(value):
                raise ParameterError(f"parameter {fld.name} must be finite, got {value}")
            if fld.name in _MAY_BE_ZERO:
                if value < 0.0:
                    raise ParameterError(
                        f"parameter {fld.name} must be >= 0, got {value}"
                    )
            elif value <= 0.0:
                raise ParameterError(f"parameter {fld.name} must be > 0, got {value}")
            object.__setattr__(self, fld.name, value)

    # ------------------------------------------------------------------ builders
    @classmethod
    def loaded(cls) -> TruckParameters:
        """Fully loaded trailer (Table 9, first column)."""
        return cls.at_load(1.0)

    @classmethod
    def unloaded(cls) -> TruckParameters:
        """Unloaded trailer (Table 9, second column)."""
        return cls.at_load(0.0)

    @classmethod
    def at_load(cls, fraction: float) -> TruckParameters:
        """Parameters at a trailer load fraction, linear between the two columns.

        Parameters
        ----------
        fraction : float
            1 = loaded, 0 = unloaded. Only ``M_t`` and ``J_t`` depend on it
            (docs/benchmark.md §2: linear interpolation).

        Returns
        -------
        TruckParameters

        Raises
        ------
        ParameterError
            If `fraction` is not a finite number in [0, 1].
        """
        try:
            x = float(fraction)
        except (TypeError, ValueError):
            raise ParameterError(
                f"load fraction must be a number in [0, 1], got {fraction!r}"
            ) from None
        if not (0.0 <= x <= 1.0):  # also rejects NaN
            raise ParameterError(f"load fraction must be in [0, 1], got {fraction}")
        table = _load_yaml()["parameters"]
        values: dict[str, float] = {}
        for name in PARAMETER_NAMES:
            entry = table[name]
            if "value" in entry:
                values[name] = float(entry["value"])
            else:
                lo, hi = float(entry["unloaded"]), float(entry["loaded"])
                values[name] = lo + x * (hi - lo)
        return cls(**values)

    # ------------------------------------------------------------ modifications
    def perturbed(self, **factors: float) -> TruckParameters:
        """Return a copy with parameters multiplied by relative factors.

        Parameters
        ----------
        **factors : float
            ``name=factor``, e.g. ``perturbed(M_t=1.1, k_tr=0.9)``. Factors must
            be finite and positive.

        Raises
        ------
        ParameterError
            For an unknown name or a non-positive / non-finite factor.
        """
        self._check_names(factors, "perturbed")
        new: dict[str, float] = {}
        for name, factor in factors.items():
            try:
                fac = float(factor)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"factor for {name} must be a positive number, got {factor!r}"
                ) from None
            if not (math.isfinite(fac) and fac > 0.0):
                raise ParameterError(
                    f"factor for {name} must be finite and > 0, got {factor}"
                )
            new[name] = getattr(self, name) * fac
        return dataclasses.replace(self, **new)

    def replace(self, **values: float) -> TruckParameters:
        """Return a copy with some parameters set to absolute values.

        Raises
        ------
        ParameterError
            For an unknown name or a value that breaks the validation rules.
        """
        self._check_names(values, "replace")
        return dataclasses.replace(self, **values)

    def as_dict(self) -> dict[str, float]:
        """All parameters as ``{symbol: value}`` in Table 9 order."""
        return {name: getattr(self, name) for name in PARAMETER_NAMES}

    def load_fraction(self) -> float:
        """Trailer load fraction implied by ``M_t`` (0 unloaded, 1 loaded; may lie outside)."""
        table = _load_yaml()["parameters"]["M_t"]
        lo, hi = float(table["unloaded"]), float(table["loaded"])
        return (self.M_t - lo) / (hi - lo)

    @staticmethod
    def _check_names(mapping: dict[str, Any], method: str) -> None:
        unknown = sorted(set(mapping) - set(PARAMETER_NAMES))
        if unknown:
            raise ParameterError(
                f"{method}: unknown parameter name(s) {unknown}; valid names are the "
                f"Table 9 symbols {list(PARAMETER_NAMES)}"
            )


PARAMETER_NAMES: tuple[str, ...] = tuple(f.name for f in fields(TruckParameters))
"""Table 9 symbols in field order."""

LENGTH_NAMES: tuple[str, ...] = tuple("abcdefghijklmno")
"""The geometric parameters (m)."""

LOAD_DEPENDENT: tuple[str, ...] = tuple(
    name for name, entry in _load_yaml()["parameters"].items()
    if isinstance(entry, dict) and "loaded" in entry
)
"""Parameters that differ between the loaded and unloaded truck (``M_t``, ``J_t``)."""

_MAY_BE_ZERO = frozenset({"b_sr", "f", "g"})

# the YAML and the dataclass must name the same parameters
_yaml_names = {k for k in _load_yaml()["parameters"] if k != "provenance"}
if _yaml_names != set(PARAMETER_NAMES):  # pragma: no cover - data integrity guard
    raise ParameterError(
        f"benchmark.yaml parameters {sorted(_yaml_names ^ set(PARAMETER_NAMES))} "
        "do not match the TruckParameters fields"
    )
