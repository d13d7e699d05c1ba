"""Gaussian statistics of the stochastic evaluation: actuator power of two correlated Gaussian
signals, exceedance probabilities of a symmetric or asymmetric limit, ISO 2631 exposure times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.integrate
import scipy.linalg
import scipy.stats

from synth.exceptions import ParameterError


@dataclass(frozen=True)
class GaussianPower:
    """Statistics of the power ``p = F δ̇`` of two zero-mean jointly Gaussian signals.

    Attributes
    ----------
    mean : float
        ``E[p] = ρ σ_F σ_δ̇`` (positive: net power supplied to the truck).
    mean_abs : float
        ``E|p| = (2 σ_F σ_δ̇ / π)(√(1-ρ²) + ρ arcsin ρ)``.
    supplied : float
        ``E[p⁺] = (E|p| + E[p]) / 2``.
    dissipated : float
        ``E[p⁻] = (E|p| - E[p]) / 2``.
    """

    mean: float
    mean_abs: float
    supplied: float
    dissipated: float


def gaussian_power(sigma_f: float, sigma_v: float, rho: float) -> GaussianPower:
    """Mean, mean absolute, supplied and dissipated power of ``p = F δ̇``.

    For zero-mean jointly Gaussian ``F`` and ``δ̇`` with standard deviations `sigma_f`, `sigma_v`
    and correlation `rho`, ``p = F δ̇`` is the product of two correlated normals: ``E[p] = ρσσ``
    and ``E|p| = (2σσ/π)(√(1-ρ²) + ρ arcsin ρ)`` (Craig's product distribution; the second moment
    of the absolute value follows from the arcsine law).  With ``u`` extending the suspension and
    ``δ̇`` its extension rate, ``p > 0`` is power the actuator supplies, ``p < 0`` power it absorbs.

    Parameters
    ----------
    sigma_f, sigma_v : float
        Standard deviations (≥ 0).
    rho : float
        Correlation coefficient in [-1, 1] (values within 1e-9 outside are clipped).

    Returns
    -------
    GaussianPower

    Raises
    ------
    ParameterError
        For a negative standard deviation or ``|rho| > 1``.
    """
    if not (sigma_f >= 0.0 and sigma_v >= 0.0):
        raise ParameterError(
            f"standard deviations must be >= 0, got sigma_f={sigma_f}, sigma_v={sigma_v}"
        )
    if not abs(rho) <= 1.0 + 1e-9:
        raise ParameterError(f"correlation rho must be in [-1, 1], got {rho}")
    rho = float(np.clip(rho, -1.0, 1.0))
    ss = float(sigma_f) * float(sigma_v)
    mean = rho * ss
    mean_abs = 2.0 * ss / math.pi * (math.sqrt(max(0.0, 1.0 - rho * rho)) + rho * math.asin(rho))
    mean_abs = max(mean_abs, abs(mean))  # E|p| ≥ |E p| (round-off at ρ = ±1)
    supplied, dissipated = 0.5 * (mean_abs + mean), 0.5 * (mean_abs - mean)
    # at ρ = ±1 one of them is zero in exact arithmetic: remove the cancellation residue
    eps = 1e-12 * mean_abs
    supplied = 0.0 if supplied < eps else supplied
    dissipated = 0.0 if dissipated < eps else dissipated
    return GaussianPower(mean=mean, mean_abs=mean_abs, supplied=supplied, dissipated=dissipated)


def exceedance_probability(sigma: float, lower: float, upper: float) -> float:
    """Probability that a zero-mean Gaussian of standard deviation `sigma` leaves ``[lower, upper]``.

    ``P = Φ(lower/σ) + Φ(-upper/σ)``.

    Raises
    ------
    ParameterError
        For ``sigma < 0`` or ``lower >= upper``.
    """
    if not sigma >= 0.0:
        raise ParameterError(f"sigma must be >= 0, got {sigma}")
    if not lower < upper:
        raise ParameterError(f"limits must satisfy lower < upper, got lower={lower}, upper={upper}")
    if sigma == 0.0:
        return float(lower >= 0.0 or upper <= 0.0)
    return float(scipy.stats.norm.cdf(lower / sigma) + scipy.stats.norm.sf(upper / sigma))


def iso_exposure_hours(a_w: float, boundary_8h: float, boundary_1h: float) -> float:
    """Allowed ISO 2631 exposure time for a weighted RMS acceleration `a_w`.

    The Table 4 weights are 1 in the most sensitive band of the ISO 2631 boundaries (4-8 Hz
    vertical, 1-2 Hz horizontal), so a weighted RMS compares directly with the boundary value of that
    band.  Between (and beyond) the two exposure times of Table 3 the boundary is interpolated as a
    power law ``a(T) = a_8h (T / 8 h)^(-β)`` through the 8 h and 1 h values, so

    ``T = 8 h · (a_w / a_8h)^(-1/β)``, ``β = ln(a_1h / a_8h) / ln 8``.

    The same time applies to the exposure limit (2×) and reduced comfort (÷3.15) boundaries, which
    are the same curves scaled.

    Parameters
    ----------
    a_w : float
        Weighted RMS acceleration, m/s² (> 0).
    boundary_8h, boundary_1h : float
        Fatigue-decreased proficiency boundary in the sensitive band for 8 h and 1 h, m/s².

    Returns
    -------
    float
        Hours (``inf`` for ``a_w = 0``).
    """
    if not (0.0 < boundary_8h < boundary_1h):
        raise ParameterError(
            f"boundaries must satisfy 0 < boundary_8h < boundary_1h, got {boundary_8h}, {boundary_1h}"
        )
    if not a_w >= 0.0:
        raise ParameterError(f"a_w must be >= 0, got {a_w}")
    if a_w == 0.0:
        return math.inf
    beta = math.log(boundary_1h / boundary_8h) / math.log(8.0)
    return 8.0 * (a_w / boundary_8h) ** (-1.0 / beta)
