"""Responses of continuous LTI systems: frequency responses on grids and exact time simulation.

General toolkit (no truck names, no benchmark numbers):

* :func:`frequency_grid` — an integration grid, logarithmic at low frequency and linear where the
  ripple ``e^{-jωτ}`` of a delay needs it; :func:`quadrature_weights` / :func:`integrate` — the
  trapezoidal rule on it, the one quadrature of synth's RMS integrals;
* :func:`frequency_response` — ``C (sI - A)^{-1} B + D`` at many points at once (Hessenberg solves);
* :func:`simulate_lti` — the exact response from rest to inputs linear between the samples of a
  uniform grid (first-order hold, :func:`foh_matrices`), the same step as
  ``scipy.signal.lsim(..., interp=True)``, kept here for speed on long grids (one matrix exponential,
  a plain recursion); :func:`peak` — an extremum of sampled data refined by a parabola.
"""

from __future__ import annotations

import math

import control
import numpy as np
import numpy.typing as npt
import scipy.linalg

from synth.exceptions import DimensionError, ParameterError
from synth.lti.plant import ssdata

__all__ = ["frequency_grid", "frequency_response", "quadrature_weights", "integrate", "foh_matrices", "recursion", "simulate_lti", "peak"]


def frequency_grid(
    omega_min: float,
    omega_max: float,
    *,
    delay: float = 0.0,
    points_per_decade: int = 200,
    points_per_period: int = 16,
) -> np.ndarray:
    """Integration grid: logarithmic at low frequency, linear where delay ripple needs it.

    The step is ``min(ω (10^{1/ppd} - 1), 2π / (delay · points_per_period))``: a log grid of
    `points_per_decade` resolves the resonances, and the linear cap resolves the ripple
    ``e^{-jωτ}`` of the longest axle delay (period ``2π/τ`` in ω) with `points_per_period` points.

    Parameters
    ----------
    omega_min, omega_max : float
        Band, rad/s, ``0 < omega_min < omega_max``.
    delay : float
        Longest delay τ, s (0: pure log grid).
    points_per_decade : int
        Points per decade of the logarithmic part.
    points_per_period : int
        Points per period ``2π/τ`` of the delay ripple in the linear part.

    Returns
    -------
    numpy.ndarray
        Increasing frequencies, first ``omega_min``, last ``omega_max``.
    """
    if not (0.0 < omega_min < omega_max and math.isfinite(omega_max)):
        raise ParameterError(
            f"band must satisfy 0 < omega_min < omega_max, got {omega_min}, {omega_max}"
        )
    if delay < 0.0:
        raise ParameterError(f"delay must be >= 0, got {delay}")
    ratio = 10.0 ** (1.0 / points_per_decade)
    if delay == 0.0:
        n = int(math.ceil(math.log(omega_max / omega_min) / math.log(ratio))) + 1
        return np.geomspace(omega_min, omega_max, n)
    dmax = 2.0 * math.pi / (delay * points_per_period)
    omega_c = dmax / (ratio - 1.0)  # the log step reaches the cap here
    if omega_c <= omega_min:
        n = int(math.ceil((omega_max - omega_min) / dmax)) + 1
        return np.linspace(omega_min, omega_max, n)
    if omega_c >= omega_max:
        n = int(math.ceil(math.log(omega_max / omega_min) / math.log(ratio))) + 1
        return np.geomspace(omega_min, omega_max, n)
    n1 = int(math.ceil(math.log(omega_c / omega_min) / math.log(ratio))) + 1
    low = np.geomspace(omega_min, omega_c, n1)
    n2 = int(math.ceil((omega_max - omega_c) / dmax)) + 1
    high = np.linspace(omega_c, omega_max, n2)
    return np.concatenate([low, high[1:]])


def frequency_response(sys: control.StateSpace, s: npt.ArrayLike) -> np.ndarray:
    """``C (sI - A)^{-1} B + D`` at the complex points `s`, vectorized (batched solves).

    Parameters
    ----------
    sys : control.StateSpace
    s : array_like of complex
        Evaluation points (``jω`` for continuous, ``e^{jωTs}`` for discrete systems).

    Returns
    -------
    numpy.ndarray
        Shape ``(len(s), noutputs, ninputs)``.
    """
    s = np.atleast_1d(np.asarray(s, dtype=complex))
    A, B, C, D = ssdata(sys)
    n = A.shape[0]
    if n == 0:
        return np.broadcast_to(D.astype(complex), (s.size, *D.shape)).copy()
    # Hessenberg form makes every shifted solve cheap and keeps them well conditioned
    H, Q = scipy.linalg.hessenberg(A, calc_q=True)
    Bh, Ch = Q.T @ B, C @ Q
    M = s[:, None, None] * np.eye(n) - H[None, :, :]
    X = np.linalg.solve(M, np.broadcast_to(Bh.astype(complex), (s.size, *Bh.shape)))
    return np.einsum("pi,nim->npm", Ch, X) + D[None, :, :]


def quadrature_weights(x: npt.ArrayLike) -> np.ndarray:
    """Trapezoid weights on the (irregular, increasing) grid `x`: ``∫ f dx ≈ Σ_i w_i f(x_i)``.

    The one quadrature rule of synth's RMS integrals (the evaluation's spectra and the limit's cones).
    Chosen over Simpson's rule because its weights are nonnegative on any grid: a variance
    ``Σ w_i |z_i|²`` is then a sum of squares, the form a second-order cone needs (the limit of
    performance, :mod:`synth.benchmark.limit`); Simpson's weights on an irregular grid can be
    negative.  With one rule the limit and the evaluation integrate the same spectrum alike.

    Error: on an interval of width ``h`` the rule errs by ``h³ f''(ξ)/12``, so the total error is at
    most ``Σ h_i³ max|f''| / 12``, exactly ``Σ h_i³ / 6`` for ``f = x²`` (tests/test_response.py).

    Parameters
    ----------
    x : array_like
        Abscissae, shape ``(n,)``, strictly increasing, n ≥ 2.

    Returns
    -------
    numpy.ndarray
        Weights, shape ``(n,)``, nonnegative, summing to ``x[-1] - x[0]``.

    Raises
    ------
    DimensionError
        If `x` is not a 1-D grid of at least two points.
    ParameterError
        If `x` is not strictly increasing.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise DimensionError(f"x must be a 1-D grid of at least 2 points, got shape {x.shape}")
    d = np.diff(x)
    if not np.all(d > 0):
        raise ParameterError(f"x must be strictly increasing, got a step of {float(np.min(d)):.3g}")
    w = np.zeros_like(x)
    w[:-1] += d / 2
    w[1:] += d / 2
    return w


def integrate(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Trapezoid integral along axis 0 on the (irregular) grid `x` (:func:`quadrature_weights`)."""
    return np.tensordot(quadrature_weights(x), np.asarray(y), axes=(0, 0))


# =============================================================================================
# time domain
# =============================================================================================
def foh_matrices(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact discretization for inputs linear between samples: ``x⁺ = Φx + Γ1 u_k + Γ2 (u_{k+1}-u_k)``."""
    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * dt
    M[:n, n : n + m] = B * dt
    M[n : n + m, n + m :] = np.eye(m)
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n : n + m], E[:n, n + m :]


def recursion(Phi: np.ndarray, V: np.ndarray, x0: np.ndarray | None = None) -> np.ndarray:
    """States of ``x_{k+1} = Φ x_k + V_k`` (rows), starting at `x0` (default 0)."""
    N, n = V.shape
    X = np.empty((N, n))
    x = np.zeros(n) if x0 is None else np.array(x0, dtype=float)
    PhiT = np.ascontiguousarray(Phi.T)
    for k in range(N):
        X[k] = x
        x = x @ PhiT + V[k]
    return X


def simulate_lti(sys: control.StateSpace, t: npt.ArrayLike, u: npt.ArrayLike) -> np.ndarray:
    """Response of a continuous system from rest to inputs linear between the samples (exact).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous system.
    t : array_like
        Uniform time grid, s, starting at 0.
    u : array_like
        Inputs, shape ``(len(t), ninputs)``.

    Returns
    -------
    numpy.ndarray
        Outputs, shape ``(len(t), noutputs)``.
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float).reshape(t.size, -1)
    if u.shape[1] != sys.ninputs:
        raise DimensionError(f"u must have {sys.ninputs} columns, got {u.shape[1]}")
    dt = float(t[1] - t[0])
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=1e-12):
        raise ParameterError("t must be a uniform grid")
    A, B, C, D = ssdata(sys)
    if A.shape[0] == 0:
        return u @ D.T
    Phi, G1, G2 = foh_matrices(A, B, dt)
    V = np.zeros((t.size, A.shape[0]))
    V[:-1] = u[:-1] @ (G1 - G2).T + u[1:] @ G2.T
    X = recursion(Phi, V)
    return X @ C.T + u @ D.T


def peak(y: np.ndarray, *, upper: bool = True) -> float:
    """Largest (``upper``) or smallest sample of `y`, refined by a parabola through its neighbours.

    The refinement removes the sampling error of a smooth extremum (``O(dt²)`` to ``O(dt⁴)``).
    """
    y = np.asarray(y, dtype=float)
    sgn = 1.0 if upper else -1.0
    z = sgn * y
    i = int(np.argmax(z))
    best = z[i]
    if 0 < i < z.size - 1:
        a, b, c = z[i - 1], z[i], z[i + 1]
        den = a - 2.0 * b + c
        if den < 0.0:
            best = b - (c - a) ** 2 / (8.0 * den)
    return float(sgn * best)


