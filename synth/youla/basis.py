"""Orthonormal bases of stable rational functions, for Youla parameters ``Q`` (general toolkit).

* :class:`OrthonormalBasis` — continuous Takenaka–Malmquist basis of real poles (orthonormal in H2),
  :func:`takenaka_malmquist` (poles spread geometrically), :func:`laguerre` (one repeated pole);
* :class:`DiscreteBasis` — its discrete counterpart, orthonormal in H2 of the disc, the poles mapped
  by ``a = e^{-p Ts}`` (:func:`discrete_basis`).

A ``Q`` is a finite combination of the basis functions, so every closed-loop map affine in ``Q`` is
affine in the coefficients (a convex design).  Used by the truck's limit of performance
(:mod:`synth.benchmark.limit`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from synth.exceptions import ParameterError

__all__ = ["OrthonormalBasis", "takenaka_malmquist", "laguerre", "DiscreteBasis", "discrete_basis"]


@dataclass(frozen=True)
class OrthonormalBasis:
    """Takenaka–Malmquist basis of real poles ``p_1..p_N`` (orthonormal in H2).

    ``φ_k(s) = √(2 p_k)/(s + p_k) · Π_{j<k} (p_j - s)/(s + p_j)``.  Repeated poles are allowed (one
    pole repeated N times is the Laguerre basis).

    Attributes
    ----------
    poles : tuple of float
        Positive real poles (the basis functions have poles at ``-p_k``), rad/s.
    """

    poles: tuple[float, ...]

    def __post_init__(self) -> None:
        p = tuple(float(x) for x in self.poles)
        if not p:
            raise ParameterError("a basis needs at least one pole, got none")
        if not all(math.isfinite(x) and x > 0 for x in p):
            raise ParameterError(f"basis poles must be positive real numbers (rad/s), got {list(p)}")
        object.__setattr__(self, "poles", p)

    @property
    def size(self) -> int:
        """Number of basis functions N."""
        return len(self.poles)

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C)`` with ``C (sI - A)^{-1} B = [φ_1 ... φ_N]ᵀ`` (all-pass cascade).

        Stage k: ``x_k' = -p_k x_k + a_k``, ``φ_k = √(2p_k) x_k``, ``a_{k+1} = -a_k + 2 p_k x_k``,
        ``a_1 = e`` (the input).  Orthonormality in H2 means ``C P Cᵀ = I`` for the
        controllability Gramian ``A P + P Aᵀ + B Bᵀ = 0``.
        """
        p = np.asarray(self.poles)
        n = p.size
        A = np.zeros((n, n))
        B = np.zeros((n, 1))
        for k in range(n):
            A[k, k] = -p[k]
            B[k, 0] = (-1.0) ** k
            for j in range(k):
                A[k, j] = (-1.0) ** (k - j - 1) * 2.0 * p[j]
        C = np.diag(np.sqrt(2.0 * p))
        return A, B, C

    def response(self, s: np.ndarray) -> np.ndarray:
        """``φ_k(s)`` at the points `s`, shape ``(len(s), N)`` (product formula)."""
        s = np.atleast_1d(np.asarray(s, dtype=complex))
        p = np.asarray(self.poles)
        allpass = (p[None, :] - s[:, None]) / (s[:, None] + p[None, :])
        prefix = np.concatenate([np.ones((s.size, 1)), np.cumprod(allpass[:, :-1], axis=1)], axis=1)
        return np.sqrt(2.0 * p)[None, :] / (s[:, None] + p[None, :]) * prefix


def takenaka_malmquist(n: int, lo: float = 0.3, hi: float = 1000.0) -> OrthonormalBasis:
    """Basis of `n` real poles spread geometrically over ``[lo, hi]`` rad/s.

    Raises
    ------
    ParameterError
        For ``n < 1`` or not ``0 < lo <= hi``.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParameterError(f"basis size n must be an integer >= 1, got {n!r}")
    if not (0 < lo <= hi and math.isfinite(hi)):
        raise ParameterError(f"pole range must satisfy 0 < lo <= hi, got lo={lo}, hi={hi}")
    return OrthonormalBasis(tuple(np.geomspace(lo, hi, int(n)).tolist()) if n > 1 else (math.sqrt(lo * hi),))


def laguerre(n: int, pole: float) -> OrthonormalBasis:
    """Laguerre basis: `n` functions on one real pole ``-pole`` (rad/s)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParameterError(f"basis size n must be an integer >= 1, got {n!r}")
    return OrthonormalBasis((float(pole),) * int(n))


@dataclass(frozen=True)
class DiscreteBasis:
    """Discrete Takenaka–Malmquist basis of real poles ``a_k = e^{-p_k Ts}`` (orthonormal in H2).

    ``φ_k(z) = √(1 - a_k²)/(z - a_k) · Π_{j<k} (1 - a_j z)/(z - a_j)``.

    Attributes
    ----------
    poles : tuple of float
        Continuous-equivalent poles ``p_k > 0``, rad/s.
    Ts : float
        Sample time, s.
    """

    poles: tuple[float, ...]
    Ts: float

    def __post_init__(self) -> None:
        p = tuple(float(x) for x in self.poles)
        if not p or not all(math.isfinite(x) and x > 0 for x in p):
            raise ParameterError(f"basis poles must be positive finite rad/s values, got {list(self.poles)}")
        if not (math.isfinite(self.Ts) and self.Ts > 0):
            raise ParameterError(f"Ts must be a positive sample time in s, got {self.Ts}")
        object.__setattr__(self, "poles", p)

    @property
    def size(self) -> int:
        """Number of basis functions."""
        return len(self.poles)

    @property
    def a(self) -> np.ndarray:
        """Discrete poles ``e^{-p Ts}``."""
        return np.exp(-np.asarray(self.poles) * self.Ts)

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C)`` of the chain: ``φ(z) = C (zI - A)^{-1} B`` (all N functions, D = 0).

        Section k holds ``s_k = in_k/(z - a_k)``; its all-pass output
        ``in_{k+1} = (1 - a_k²) s_k - a_k in_k`` drives the next section.
        """
        a = self.a
        N = a.size
        A = np.zeros((N, N))
        B = np.zeros((N, 1))
        c, d = np.zeros(N), 1.0  # in_k = c @ s + d u
        for k in range(N):
            A[k] = c
            A[k, k] += a[k]
            B[k, 0] = d
            c = -a[k] * c
            c[k] += 1.0 - a[k] ** 2
            d = -a[k] * d
        C = np.diag(np.sqrt(1.0 - a**2))
        return A, B, C

    def response(self, z: np.ndarray) -> np.ndarray:
        """Values ``φ_k(z)`` at the points `z` (``e^{jωTs}``), shape ``(len(z), N)``."""
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        a = self.a
        out = np.empty((z.size, a.size), dtype=complex)
        allpass = np.ones_like(z)
        for k, ak in enumerate(a):
            out[:, k] = math.sqrt(1.0 - ak**2) / (z - ak) * allpass
            allpass = allpass * (1.0 - ak * z) / (z - ak)
        return out


def discrete_basis(basis: Any, Ts: float) -> DiscreteBasis:
    """The discrete counterpart of a continuous :class:`OrthonormalBasis` (same poles)."""
    if isinstance(basis, DiscreteBasis):
        if abs(basis.Ts - Ts) > 1e-12 * Ts:
            raise ParameterError(f"basis has Ts = {basis.Ts} s, the problem {Ts} s")
        return basis
    return DiscreteBasis(tuple(basis.poles), float(Ts))
