"""Comfort weights (Table 4), ISO 2631 boundaries (Table 3) and the ISO 2631-1 W_k filter.

The weighting filters are continuous-time ``control.StateSpace`` objects from
acceleration (m/s²) to weighted acceleration (m/s²), meant to be put in series
with ``acc_cabin`` / ``acc_driver`` / ``acc_trailer_x`` of the truck model.
"""

from __future__ import annotations

import math
from types import MappingProxyType
from typing import Mapping

import control
import numpy as np

from synth.exceptions import ParameterError
from synth.benchmark.params import _load_yaml

__all__ = [
    "SENSITIVITY_CONTOURS",
    "ISO2631_BOUNDARIES",
    "vertical_weight",
    "horizontal_weight",
    "wk_weight",
    "sensitivity_asymptote",
    "fatigue_boundary",
]

_C = _load_yaml()["comfort"]
_HP_HZ = float(_C["sensitivity_contours"]["highpass_hz"])

SENSITIVITY_CONTOURS: Mapping[str, tuple[tuple[float, float], ...]] = MappingProxyType({
    axis: tuple((float(f), float(a)) for f, a in _C["sensitivity_contours"][axis])
    for axis in ("vertical", "horizontal")
})
"""Table 4 corner points ``(f_hz, weight)`` of the asymptotic sensitivity contours."""

ISO2631_BOUNDARIES: Mapping[str, Mapping[int, tuple[tuple[float, float], ...]]] = MappingProxyType({
    axis: MappingProxyType({
        int(h): tuple((float(f), float(a)) for f, a in pts)
        for h, pts in _C["iso2631_fdp"][axis].items()
    })
    for axis in ("vertical", "horizontal")
})
"""Table 3: ISO 2631 fatigue-decreased proficiency boundary, ``axis -> hours -> ((f_hz, rms m/s²), ...)``."""

_KIND_FACTOR = {
    "fdp": 1.0,
    "exposure": float(_C["iso2631_fdp"]["exposure_factor"]),
    "comfort": 1.0 / float(_C["iso2631_fdp"]["comfort_divisor"]),
}
_LOWEST_HZ = float(_C["iso2631_fdp"]["lowest_hz"])


def _named(sys: control.StateSpace, input: str, output: str, name: str) -> control.StateSpace:
    s = control.ss(sys)
    return control.ss(s.A, s.B, s.C, s.D, inputs=[input], outputs=[output], name=name)


def _butter_hp(f_hz: float) -> control.TransferFunction:
    w = 2 * np.pi * f_hz
    return control.tf([1.0, 0.0, 0.0], [1.0, math.sqrt(2) * w, w**2])


def vertical_weight(*, input: str = "acc", output: str = "acc_weighted") -> control.StateSpace:
    """Table 4 vertical sensitivity asymptotes as a filter (docs/benchmark.md §7 form).

    ``W(s) = 0.4 (1 + s/(2π·2)) / ((1 + s/(2π·5)) (1 + s/(2π·16)))`` times a
    2nd-order Butterworth high-pass at 0.5 Hz: 0.4 for 0.5-2 Hz, rising ∝ f to
    1.0 at 5 Hz, 1.0 to 16 Hz, falling ∝ 1/f to 0.16 at 100 Hz (the BS 6841
    W_b shape). Order 4.
    """
    s = control.tf("s")
    w2, w5, w16 = (2 * np.pi * f for f in (2.0, 5.0, 16.0))
    W = 0.4 * (1 + s / w2) / ((1 + s / w5) * (1 + s / w16)) * _butter_hp(_HP_HZ)
    return _named(W, input, output, "vertical_weight")


def horizontal_weight(*, input: str = "acc", output: str = "acc_weighted") -> control.StateSpace:
    """Table 4 horizontal sensitivity asymptotes as a filter.

    ``W(s) = 1 / (1 + s/(2π·2))`` times the 2nd-order Butterworth high-pass at
    0.5 Hz: 1.0 for 0.5-2 Hz then ∝ 1/f (0.02 at 100 Hz; the W_d shape). Order 3.
    """
    s = control.tf("s")
    W = 1 / (1 + s / (2 * np.pi * 2.0)) * _butter_hp(_HP_HZ)
    return _named(W, input, output, "horizontal_weight")


def wk_weight(*, input: str = "acc", output: str = "acc_weighted") -> control.StateSpace:
    """ISO 2631-1:1997 W_k (vertical, seated) frequency weighting.

    Product of the band limiting (2nd-order Butterworth high-pass at
    f1 = 0.4 Hz, low-pass at f2 = 100 Hz), the acceleration-velocity transition
    ``(1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²)`` (f3 = f4 = 12.5 Hz, Q4 = 0.63) and
    the upward step ``(ω5/ω6)² (1 + s/(Q5 ω5) + s²/ω5²)/(1 + s/(Q6 ω6) + s²/ω6²)``
    (gain 1/2 below, 1 above the step; f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91), gain 1 (ISO 2631-1:1997,
    Annex A, Table A.2). Order 8. Its magnitude matches the W_k column of
    ISO 2631-1 Table 3 (e.g. 0.482 at 1 Hz, 1.039 at 5 Hz, 0.768 at 16 Hz).
    """
    s = control.tf("s")
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * f for f in (0.4, 100.0, 12.5, 12.5, 2.37, 3.35))
    q4, q5, q6 = 0.63, 0.91, 0.91
    hh = s**2 / (s**2 + math.sqrt(2) * w1 * s + w1**2)
    hl = w2**2 / (s**2 + math.sqrt(2) * w2 * s + w2**2)
    ht = (1 + s / w3) / (1 + s / (q4 * w4) + s**2 / w4**2)
    hs = (1 + s / (q5 * w5) + s**2 / w5**2) / (1 + s / (q6 * w6) + s**2 / w6**2) * (w5 / w6) ** 2
    return _named(hh * hl * ht * hs, input, output, "wk_weight")


def _loglog(points: tuple[tuple[float, float], ...], f: np.ndarray) -> np.ndarray:
    fp = np.log([p[0] for p in points])
    ap = np.log([p[1] for p in points])
    return np.exp(np.interp(np.log(f), fp, ap))


def sensitivity_asymptote(f_hz: np.ndarray | float, axis: str = "vertical") -> np.ndarray:
    """Table 4 asymptotic sensitivity (straight lines on log-log axes), 0.5-100 Hz.

    Raises
    ------
    ParameterError
        For an unknown `axis` or a frequency outside [0.5, 100] Hz.
    """
    if axis not in SENSITIVITY_CONTOURS:
        raise ParameterError(f"axis must be one of {sorted(SENSITIVITY_CONTOURS)}, got {axis!r}")
    f = np.asarray(f_hz, dtype=float)
    pts = SENSITIVITY_CONTOURS[axis]
    if np.any(f < pts[0][0]) or np.any(f > pts[-1][0]):
        raise ParameterError(
            f"f_hz must be within the Table 4 range [{pts[0][0]}, {pts[-1][0]}] Hz, got {f_hz}")
    return _loglog(pts, f)


def fatigue_boundary(
    f_hz: np.ndarray | float,
    hours: int = 8,
    axis: str = "vertical",
    kind: str = "fdp",
) -> np.ndarray:
    """ISO 2631 boundary (RMS m/s²) from the Table 3 corner points.

    Straight lines on log-log axes between the corner points (the ISO curves
    are ∝ f^-1/2, constant, and ∝ f between them). Below 1 Hz the value at
    1 Hz is held down to 0.5 Hz (constant sensitivity 0.63-1 Hz tentatively
    assumed by ISO 2631, extended to 0.5 Hz by the paper's ref. [8]).

    Parameters
    ----------
    f_hz : float or array
        Frequency, Hz, in [0.5, 80].
    hours : {8, 1}
        Exposure time of Table 3.
    axis : {"vertical", "horizontal"}
    kind : {"fdp", "exposure", "comfort"}
        Fatigue-decreased proficiency (Table 3), exposure limit (×2),
        reduced comfort (/3.15).

    Raises
    ------
    ParameterError
        For an unknown `hours`, `axis`, `kind`, or a frequency outside [0.5, 80] Hz.
    """
    if axis not in ISO2631_BOUNDARIES:
        raise ParameterError(f"axis must be one of {sorted(ISO2631_BOUNDARIES)}, got {axis!r}")
    if hours not in ISO2631_BOUNDARIES[axis]:
        raise ParameterError(
            f"hours must be one of {sorted(ISO2631_BOUNDARIES[axis])} (Table 3), got {hours!r}")
    if kind not in _KIND_FACTOR:
        raise ParameterError(f"kind must be one of {sorted(_KIND_FACTOR)}, got {kind!r}")
    pts = ISO2631_BOUNDARIES[axis][hours]
    f = np.asarray(f_hz, dtype=float)
    if np.any(f < _LOWEST_HZ) or np.any(f > pts[-1][0]) or not np.all(np.isfinite(f)):
        raise ParameterError(
            f"f_hz must be within [{_LOWEST_HZ}, {pts[-1][0]}] Hz (ISO 2631 must not be "
            f"extrapolated), got {f_hz}")
    return _loglog(pts, np.maximum(f, pts[0][0])) * _KIND_FACTOR[kind]
