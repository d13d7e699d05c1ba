"""12-bit measurement quantization with clipping (docs/benchmark.md §3, "Measurements").

The benchmark measures y1..y4 with 12-bit resolution inside a measurement range.  This module models
that converter as a uniform **mid-tread** quantizer with saturation and gives the equivalent
continuous white-noise intensity so the generalized plant can carry the quantization error as
measurement noise.

Converter model
---------------
A ``bits``-bit converter on the range ``[lo, hi]`` has ``2**bits`` codes ``k = 0 .. 2**bits - 1`` and
the levels ``lo + k * lsb`` with ``lsb = (hi - lo) / 2**bits`` (the two's-complement ADC convention:
for a symmetric range ``±R`` the levels are ``-R, ..., -lsb, 0, lsb, ..., R - lsb``, so zero is a
level -- *mid-tread* -- and a quiet sensor reads exactly 0).  A sample ``x`` is rounded to the
nearest level (ties away from the lower level, ``floor(t + 1/2)``) and saturated at the first and
the last code.

Inside the *unsaturated range* ``[lo - lsb/2, hi - lsb/2)`` the error ``q(x) - x`` is within half an
LSB.  Outside it the converter saturates ("clips"); :meth:`Quantizer.report` counts those samples.
Note that the top half-cell ``(hi - lsb/2, hi]`` already saturates at ``hi - lsb``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from synth.exceptions import ParameterError, SignalError

__all__ = [
    "Quantizer",
    "ClipReport",
    "MEASUREMENT_RANGES",
    "measurement_quantizers",
    "noise_intensity",
    "measurement_noise_intensities",
]

#: Default measurement ranges ``(lo, hi)`` of the four truck measurements (SI units):
#: ±0.15 m for the suspension deflections, ±250 m/s² for the axle accelerations.
MEASUREMENT_RANGES: dict[str, tuple[float, float]] = {
    "y_defl_front": (-0.15, 0.15),
    "y_defl_rear": (-0.15, 0.15),
    "y_acc_front": (-250.0, 250.0),
    "y_acc_rear": (-250.0, 250.0),
}


@dataclass(frozen=True)
class ClipReport:
    """Result of quantizing a signal: values, clipping count and the error inside the range.

    Attributes
    ----------
    values : numpy.ndarray
        Quantized samples (same shape as the input).
    n_samples : int
        Number of samples.
    n_clipped_low, n_clipped_high : int
        Samples below ``lo - lsb/2`` and at or above ``hi - lsb/2`` (saturated).
    max_abs_error_in_range : float
        Largest ``|q(x) - x|`` over the unsaturated samples (``<= lsb/2``); 0 if there are none.
    """

    values: np.ndarray
    n_samples: int
    n_clipped_low: int
    n_clipped_high: int
    max_abs_error_in_range: float

    @property
    def n_clipped(self) -> int:
        """Total number of saturated samples."""
        return self.n_clipped_low + self.n_clipped_high

    @property
    def clip_fraction(self) -> float:
        """Fraction of saturated samples (0 for an empty signal)."""
        return self.n_clipped / self.n_samples if self.n_samples else 0.0


@dataclass(frozen=True)
class Quantizer:
    """Uniform mid-tread ``bits``-bit quantizer with saturation on ``[lo, hi]``.

    Parameters
    ----------
    bits : int
        Resolution in bits, 1..32 (12 for the benchmark).
    lo, hi : float
        Measurement range, ``lo < hi``, in the unit of the signal.

    Examples
    --------
    >>> q = Quantizer(12, -0.15, 0.15)
    >>> float(q(0.0)), q.lsb == 0.3 / 4096
    (0.0, True)
    """

    bits: int = 12
    lo: float = -1.0
    hi: float = 1.0

    def __post_init__(self) -> None:
        if isinstance(self.bits, bool) or not isinstance(self.bits, (int, np.integer)):
            raise ParameterError(f"bits must be an integer, got {self.bits!r}")
        if not 1 <= int(self.bits) <= 32:
            raise ParameterError(f"bits must be in [1, 32], got {self.bits}")
        lo, hi = float(self.lo), float(self.hi)
        if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
            raise ParameterError(f"range must satisfy lo < hi (finite), got lo={self.lo}, hi={self.hi}")
        object.__setattr__(self, "bits", int(self.bits))
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    @property
    def n_levels(self) -> int:
        """Number of codes, ``2**bits``."""
        return 2**self.bits

    @property
    def lsb(self) -> float:
        """Step between levels, ``(hi - lo) / 2**bits``."""
        return (self.hi - self.lo) / self.n_levels

    @property
    def noise_variance(self) -> float:
        """Variance of the rounding error for a busy signal, ``lsb**2 / 12`` (uniform error)."""
        return self.lsb**2 / 12.0

    def encode(self, x: npt.ArrayLike) -> np.ndarray:
        """Integer codes ``0 .. 2**bits - 1`` of the samples ``x`` (rounded, saturated).

        Raises
        ------
        ParameterError
            If ``x`` contains NaN.
        """
        xa = np.asarray(x, dtype=float)
        if np.isnan(xa).any():
            raise ParameterError("x must not contain NaN (a converter has no code for it)")
        k = np.floor((xa - self.lo) / self.lsb + 0.5)
        return np.clip(k, 0, self.n_levels - 1).astype(np.int64)

    def decode(self, codes: npt.ArrayLike) -> np.ndarray:
        """Levels ``lo + code * lsb`` of integer codes.

        Raises
        ------
        ParameterError
            If a code is outside ``0 .. 2**bits - 1``.
        """
        k = np.asarray(codes)
        if k.size and (k.min() < 0 or k.max() > self.n_levels - 1):
            raise ParameterError(
                f"codes must be in [0, {self.n_levels - 1}], got range [{k.min()}, {k.max()}]"
            )
        return self.lo + k.astype(float) * self.lsb

    def __call__(self, x: npt.ArrayLike) -> np.ndarray:
        """Quantized samples (the level nearest to each sample, saturated at the end codes)."""
        return self.decode(self.encode(x))

    def report(self, x: npt.ArrayLike) -> ClipReport:
        """Quantize ``x`` and count the saturated samples.

        Parameters
        ----------
        x : array_like
            Samples in the unit of the signal.

        Returns
        -------
        ClipReport
        """
        xa = np.asarray(x, dtype=float)
        values = self(xa)
        low = xa < self.lo - self.lsb / 2
        high = xa >= self.hi - self.lsb / 2
        inside = ~(low | high)
        err = float(np.max(np.abs(values[inside] - xa[inside]))) if inside.any() else 0.0
        return ClipReport(
            values=values,
            n_samples=int(xa.size),
            n_clipped_low=int(low.sum()),
            n_clipped_high=int(high.sum()),
            max_abs_error_in_range=err,
        )


def measurement_quantizers(
    ranges: Mapping[str, tuple[float, float] | float] | None = None, *, bits: int = 12
) -> dict[str, Quantizer]:
    """Quantizers of the four truck measurements, in the order y1..y4.

    Parameters
    ----------
    ranges : mapping, optional
        Overrides of :data:`MEASUREMENT_RANGES` by signal name: a pair ``(lo, hi)`` or a positive
        half-range ``R`` meaning ``(-R, R)``.
    bits : int
        Converter resolution (12 in the benchmark).

    Returns
    -------
    dict of str to Quantizer
        Keys ``y_defl_front, y_defl_rear, y_acc_front, y_acc_rear``.

    Raises
    ------
    SignalError
        If ``ranges`` names an unknown measurement.
    ParameterError
        If a range is invalid.
    """
    merged: dict[str, tuple[float, float]] = dict(MEASUREMENT_RANGES)
    for name, r in (ranges or {}).items():
        if name not in MEASUREMENT_RANGES:
            raise SignalError(
                f"ranges names unknown measurement {name!r}; known: {sorted(MEASUREMENT_RANGES)}"
            )
        if np.isscalar(r):
            half = float(r)  # type: ignore[arg-type]
            if not half > 0:
                raise ParameterError(f"half-range of {name!r} must be positive, got {r}")
            merged[name] = (-half, half)
        else:
            lo, hi = r  # type: ignore[misc]
            merged[name] = (float(lo), float(hi))
    return {name: Quantizer(bits, lo, hi) for name, (lo, hi) in merged.items()}


def noise_intensity(quantizer: Quantizer, Ts_min: float = 0.002) -> float:
    """Equivalent continuous white-noise intensity of the quantization error.

    The rounding error is modelled as white with variance ``lsb**2 / 12`` spread flat over the band
    ``|ω| <= π / Ts_min`` (the Nyquist band of the fastest allowed sampling, eq. 4 with
    ``n_c = 0``: 0.002 s).  A continuous white noise of two-sided intensity ``N`` (the project's
    noise convention) has ``N * (π / Ts_min) / π = N / Ts_min`` of variance in that band, so

    ``N = lsb**2 / 12 * Ts_min``  [unit² s].

    Multiply a unit-intensity noise input of the generalized plant by ``sqrt(N)``.  Using the
    fastest ``Ts`` gives the smallest intensity for the given variance (the noise is the most
    spread out); a controller sampled more slowly sees the same variance at its samples.

    Parameters
    ----------
    quantizer : Quantizer
    Ts_min : float
        Fastest sample time allowed, s (> 0).

    Returns
    -------
    float
    """
    if not isinstance(quantizer, Quantizer):
        raise ParameterError(f"quantizer must be a Quantizer, got {type(quantizer).__name__}")
    if not (np.isfinite(Ts_min) and Ts_min > 0):
        raise ParameterError(f"Ts_min must be a positive finite time, got {Ts_min}")
    return quantizer.noise_variance * float(Ts_min)


def measurement_noise_intensities(
    quantizers: Mapping[str, Quantizer] | None = None, Ts_min: float = 0.002
) -> dict[str, float]:
    """:func:`noise_intensity` of each measurement (default: :func:`measurement_quantizers`)."""
    qs = measurement_quantizers() if quantizers is None else quantizers
    return {name: noise_intensity(q, Ts_min) for name, q in qs.items()}
