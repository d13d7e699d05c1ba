"""Orthonormal bases of stable rational functions for the Youla parameter: Takenaka–Malmquist
(real poles spread geometrically) and Laguerre (one repeated pole).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from synth.exceptions import ParameterError


# =============================================================================================
# orthonormal basis
# =============================================================================================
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
