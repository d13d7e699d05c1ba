"""The benchmark's realization and actuator numbers, read once from ``synth/benchmark/data/benchmark.yaml``.

The data file holds every number of the benchmark with its provenance (the paper's table or
equation, or "design choice of this project"); docs/benchmark.md states the benchmark in full.
This module turns the numbers that code elsewhere used to type by hand into frozen values:

* eq. 4, the sample-time rule ``Ts >= ts_base + ts_per_order2 n_c²`` with ``Ts <= ts_max``
  (docs/benchmark.md §5, "Realization"), and the largest admissible order it implies
  (:attr:`SampleTimeRule.nc_max`, 14 for the printed numbers);
* the converter resolution (12 bit) and the measurement range of each of the four measurements;
* the peak actuator force of Table 7 (100 kN).

Nothing here is a literal: change the YAML and every reader changes with it
(``tests/test_spec.py`` checks that on a copy of the file).  :func:`measurement_quantizers` builds the
four converters from the data file (``adc_bits`` inside each measurement range); the toolkit's
``synth.realize.quantize`` may not import this application module, so its own default ranges are
checked against these by ``tests/test_spec.py``.

Examples
--------
>>> from synth.benchmark.spec import benchmark_spec
>>> s = benchmark_spec()
>>> s.sample_time.nc_max
14
>>> round(s.sample_time.min_sample_time(14), 6)
0.00984
>>> s.measurement_range("y_defl_front").half_range
0.15
>>> s.peak_force.value
100000.0
"""

from __future__ import annotations

from collections.abc import Mapping

import functools
import math
import numbers
from dataclasses import dataclass
from importlib import resources
from os import PathLike
from pathlib import Path
from typing import Any

import yaml

from synth.exceptions import ParameterError, RealizationError, SignalError
from synth.realize.quantize import Quantizer
from synth.realize.quantize import measurement_quantizers as _quantizers

__all__ = [
    "PEAK_FORCE",
    "NYQUIST_BAND",
    "sample_time",
    "check_sample_time",
    "Quantity",
    "SampleTimeRule",
    "MeasurementRange",
    "BenchmarkSpec",
    "load_spec",
    "benchmark_spec",
    "measurement_quantizers",
]


@dataclass(frozen=True)
class Quantity:
    """A number of the benchmark with its unit and provenance.

    Attributes
    ----------
    value : float
        The number, in ``unit``.
    unit : str
        SI unit.
    provenance : str
        Where the number comes from (paper table / equation, or a design choice of this project).
    """

    value: float
    unit: str
    provenance: str


@dataclass(frozen=True)
class SampleTimeRule:
    """Eq. 4 of the benchmark: ``Ts >= ts_base + ts_per_order2 * n_c**2`` and ``Ts <= ts_max``.

    Attributes
    ----------
    ts_base : float
        Sample time of a static controller (``n_c = 0``), s.
    ts_per_order2 : float
        Growth of the sample time with the squared controller order, s.
    ts_max : float
        Largest allowed sample time, s.
    provenance : str
        Where eq. 4 and its coefficients come from.
    """

    ts_base: float
    ts_per_order2: float
    ts_max: float
    provenance: str

    def __post_init__(self) -> None:
        for name in ("ts_base", "ts_per_order2", "ts_max"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ParameterError(f"{name} must be a positive finite time in s, got {v!r}")
            object.__setattr__(self, name, float(v))
        if self.ts_base > self.ts_max:
            raise ParameterError(
                f"ts_base = {self.ts_base} s must not exceed ts_max = {self.ts_max} s "
                "(eq. 4 would admit no controller)"
            )

    def min_sample_time(self, n_c: int) -> float:
        """Fastest sample time eq. 4 allows for a controller of order ``n_c``, s.

        Parameters
        ----------
        n_c : int
            Controller order, ``>= 0``.

        Returns
        -------
        float
            ``ts_base + ts_per_order2 * n_c**2``, s (may exceed ``ts_max``: see :attr:`nc_max`).

        Raises
        ------
        ParameterError
            If ``n_c`` is not a non-negative integer.
        """
        if isinstance(n_c, bool) or not isinstance(n_c, numbers.Integral) or n_c < 0:
            raise ParameterError(f"n_c must be a non-negative integer controller order, got {n_c!r}")
        n = int(n_c)
        return self.ts_base + self.ts_per_order2 * n * n

    @property
    def nc_max(self) -> int:
        """Largest controller order whose eq. 4 sample time is within ``ts_max``."""
        n = int(math.floor(math.sqrt((self.ts_max - self.ts_base) / self.ts_per_order2)))
        # guard the floor against rounding of the square root, either way
        while self.min_sample_time(n + 1) <= self.ts_max * (1 + 1e-12):
            n += 1
        while n > 0 and self.min_sample_time(n) > self.ts_max * (1 + 1e-12):
            n -= 1
        return n


@dataclass(frozen=True)
class MeasurementRange:
    """The converter range ``[lo, hi]`` of one measurement.

    Attributes
    ----------
    name : str
        Measurement signal name (``y_defl_front``, ``y_defl_rear``, ``y_acc_front``, ``y_acc_rear``).
    lo, hi : float
        Range ends, in ``unit`` (symmetric: ``lo = -hi``).
    unit : str
        Unit of the signal.
    provenance : str
        Why this range.
    """

    name: str
    lo: float
    hi: float
    unit: str
    provenance: str

    @property
    def half_range(self) -> float:
        """``(hi - lo) / 2``, in ``unit``."""
        return (self.hi - self.lo) / 2.0


@dataclass(frozen=True)
class BenchmarkSpec:
    """The realization and actuator numbers of the benchmark.

    Attributes
    ----------
    sample_time : SampleTimeRule
        Eq. 4 and its ceiling.
    adc_bits : int
        Resolution of the measurement converters, bits.
    adc_bits_provenance : str
        Where the resolution comes from.
    measurement_ranges : tuple of MeasurementRange
        One per measurement, in the order of the data file (y1..y4).
    peak_force : Quantity
        Peak actuator force limit, N (Table 7).
    """

    sample_time: SampleTimeRule
    adc_bits: int
    adc_bits_provenance: str
    measurement_ranges: tuple[MeasurementRange, ...]
    peak_force: Quantity

    @property
    def measurement_names(self) -> tuple[str, ...]:
        """Names of the measurements, in order."""
        return tuple(r.name for r in self.measurement_ranges)

    def measurement_range(self, name: str) -> MeasurementRange:
        """The range of measurement ``name``.

        Raises
        ------
        SignalError
            If ``name`` is not a measurement of the data file.
        """
        for r in self.measurement_ranges:
            if r.name == name:
                return r
        raise SignalError(f"name {name!r} is not a measurement; known: {list(self.measurement_names)}")


def _number(block: dict[str, Any], key: str, where: str) -> float:
    try:
        v = block[key]
    except (KeyError, TypeError):
        raise ParameterError(f"{where}.{key} is missing from the benchmark data file") from None
    if isinstance(v, str):
        # YAML 1.1 (PyYAML) reads an exponent without a sign, e.g. 100.0e3, as a string
        try:
            v = float(v)
        except ValueError:
            raise ParameterError(f"{where}.{key} must be a finite number, got {v!r}") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ParameterError(f"{where}.{key} must be a finite number, got {v!r}")
    return float(v)


def _parse(data: dict[str, Any]) -> BenchmarkSpec:
    if not isinstance(data, dict):
        raise ParameterError(f"the benchmark data file must hold a mapping, got {type(data).__name__}")
    real = data.get("realization")
    if not isinstance(real, dict):
        raise ParameterError("realization block is missing from the benchmark data file")
    prov = str(real.get("provenance", ""))
    rule = SampleTimeRule(
        ts_base=_number(real, "ts_base", "realization"),
        ts_per_order2=_number(real, "ts_per_order2", "realization"),
        ts_max=_number(real, "ts_max", "realization"),
        provenance=prov,
    )
    bits = real.get("adc_bits")
    if isinstance(bits, bool) or not isinstance(bits, int) or not 1 <= bits <= 32:
        raise ParameterError(f"realization.adc_bits must be an integer in [1, 32], got {bits!r}")
    mr = real.get("measurement_ranges")
    if not isinstance(mr, dict):
        raise ParameterError("realization.measurement_ranges is missing from the benchmark data file")
    mr_prov = str(mr.get("provenance", ""))
    ranges = []
    for name, entry in mr.items():
        if name == "provenance":
            continue
        where = f"realization.measurement_ranges.{name}"
        half = _number(entry, "value", where)
        if half <= 0:
            raise ParameterError(f"{where}.value must be a positive half-range, got {half!r}")
        ranges.append(MeasurementRange(name, -half, half, str(entry.get("unit", "")), mr_prov))
    if not ranges:
        raise ParameterError("realization.measurement_ranges lists no measurement")
    act = (data.get("limits") or {}).get("actuator")
    if not isinstance(act, dict):
        raise ParameterError("limits.actuator block is missing from the benchmark data file")
    force = _number(act, "peak_force", "limits.actuator")
    if force <= 0:
        raise ParameterError(f"limits.actuator.peak_force must be a positive force in N, got {force!r}")
    return BenchmarkSpec(
        sample_time=rule,
        adc_bits=bits,
        adc_bits_provenance=str(real.get("adc_bits_provenance", prov)),
        measurement_ranges=tuple(ranges),
        peak_force=Quantity(force, "N", str(act.get("peak_force_provenance", act.get("provenance", "")))),
    )


def load_spec(path: str | PathLike[str] | None = None) -> BenchmarkSpec:
    """Read the benchmark numbers from a data file.

    Parameters
    ----------
    path : path-like, optional
        A benchmark data file; default the packaged ``synth/benchmark/data/benchmark.yaml``.

    Returns
    -------
    BenchmarkSpec

    Raises
    ------
    ParameterError
        If a number is missing or invalid (the message names its key).
    """
    if path is None:
        text = resources.files("synth.benchmark").joinpath("data", "benchmark.yaml").read_text(encoding="utf-8")
    else:
        text = Path(path).read_text(encoding="utf-8")
    return _parse(yaml.safe_load(text))


@functools.cache
def benchmark_spec() -> BenchmarkSpec:
    """The numbers of the packaged data file (read once; the value is immutable).

    Returns
    -------
    BenchmarkSpec
    """
    return load_spec()


def measurement_quantizers(
    ranges: Mapping[str, tuple[float, float] | float] | None = None, *, bits: int | None = None,
    spec: BenchmarkSpec | None = None,
) -> dict[str, Quantizer]:
    """The converters of the four measurements: ``adc_bits`` inside each measurement range.

    Parameters
    ----------
    ranges : mapping, optional
        Overrides of the data file's ranges by measurement name: a pair ``(lo, hi)`` or a positive
        half-range ``R`` meaning ``(-R, R)``.
    bits : int, optional
        Override of ``adc_bits`` (12).
    spec : BenchmarkSpec, optional
        Default :func:`benchmark_spec` (the packaged data file).

    Returns
    -------
    dict of str to Quantizer
        Keys ``y_defl_front, y_defl_rear, y_acc_front, y_acc_rear`` (the data file's order).

    Raises
    ------
    SignalError
        If `ranges` names an unknown measurement.
    ParameterError
        If a range is invalid.
    """
    s = benchmark_spec() if spec is None else spec
    merged: dict[str, tuple[float, float] | float] = {r.name: (r.lo, r.hi) for r in s.measurement_ranges}
    for name, r in (ranges or {}).items():
        if name not in merged:
            raise SignalError(f"ranges names unknown measurement {name!r}; known: {sorted(merged)}")
        merged[name] = r
    return _quantizers(merged, bits=s.adc_bits if bits is None else int(bits))


#: Peak actuator force limit, N (Table 7 of the paper; ``peak_force`` of the data file).
PEAK_FORCE: float = benchmark_spec().peak_force.value
#: ``π / ts_base``: the Nyquist band of the fastest sampling eq. 4 admits (n_c = 0), rad/s.
NYQUIST_BAND: float = math.pi / benchmark_spec().sample_time.ts_base


# ------------------------------------------------------------------ eq. 4 as functions of the order
def sample_time(n_c: int) -> float:
    """Fastest sample time a controller of order ``n_c`` may run at (eq. 4 of the benchmark).

    ``Ts = ts_base + ts_per_order2 n_c**2`` from the data file (0.002 + 0.00004 n_c² s, which reaches
    0.00984 s at ``n_c = 14``).

    Parameters
    ----------
    n_c : int
        Controller order, ``0 <= n_c <= nc_max`` (14).

    Returns
    -------
    float
        Sample time, s.

    Raises
    ------
    RealizationError
        If ``n_c > nc_max`` (eq. 4 would need ``Ts > ts_max``).
    ParameterError
        If ``n_c`` is negative or not an integer.
    """
    rule = benchmark_spec().sample_time
    Ts = rule.min_sample_time(n_c)
    if n_c > rule.nc_max:
        raise RealizationError(
            f"n_c = {n_c} needs Ts = {Ts:.5f} s by eq. 4, above the {rule.ts_max} s limit; "
            f"the order must be <= {rule.nc_max}"
        )
    return Ts


def check_sample_time(n_c: int, Ts: float) -> float:
    """Validate a configured sample time against eq. 4 and its ``ts_max`` ceiling.

    Parameters
    ----------
    n_c : int
        Controller order.
    Ts : float
        Configured sample time, s.

    Returns
    -------
    float
        ``Ts`` (as float) when valid.

    Raises
    ------
    RealizationError
        If ``Ts`` is faster than ``sample_time(n_c)`` or above ``ts_max``, or ``n_c > nc_max``.
    ParameterError
        If ``Ts`` is not a positive finite time.
    """
    Ts_min = sample_time(n_c)
    Ts = float(Ts)
    if not math.isfinite(Ts) or Ts <= 0:
        raise ParameterError(f"Ts must be a positive finite time, got {Ts}")
    if Ts < Ts_min * (1 - 1e-12):
        raise RealizationError(
            f"Ts = {Ts} s is faster than eq. 4 allows for n_c = {n_c}: Ts must be >= {Ts_min:.6g} s"
        )
    ts_max = benchmark_spec().sample_time.ts_max
    if Ts > ts_max * (1 + 1e-12):
        raise RealizationError(f"Ts = {Ts} s exceeds the {ts_max} s ceiling of eq. 4 (docs/benchmark.md §5)")
    return Ts
