"""Sampled-data pieces of the limit of performance: the Youla design of a *digital* controller.

The continuous limit (:mod:`synth.benchmark.limit`) is the best any LTI controller can do; the controller the
benchmark accepts is digital: run at ``Ts`` behind a zero-order hold with one sample of computation
delay (docs/benchmark.md §5).  A continuous ``K(Q)`` holds a copy of the plant and cancels its modes, and
such a controller does not survive Tustin's frequency warping and the hold (seen: a stable designed
loop whose Tustin realization with the delay is unstable).  So the digital limit parametrizes the
*sampled* loop exactly:

* ``Gd``: the truck discretized with a ZOH at ``Ts`` (exact at the samples), with the computation
  delay as a buffer of past commands (:func:`synth.lti.sampled.sampled_plant`); the measurement at
  ``t_k`` is taken just before the hold switches (its feedthrough sees the previous force): the one
  convention of the sampled-data kernel :mod:`synth.lti.sampled`;
* ``K0d``: Tustin of the emulated damper at the gain with the most stable sampled loop (or any
  given stabilizing discrete controller);
* ``Q(z)``: a discrete Takenaka–Malmquist basis (:class:`DiscreteBasis`), orthonormal in H2 of the
  disc, with the continuous basis poles mapped by ``a = e^{-p Ts}``;
* ``K(Q)`` (:func:`synth.benchmark.limit.youla_controller` on ``Gd``) is a discrete controller and the
  sampled loop is stable for every stable ``Q``.

The pulse constraints are exact: the responses are computed by the kernel's sampled-data simulation
(:func:`synth.lti.sampled.simulate`: exact ZOH response of the continuous truck, reconstructed on a
fine grid between the samples), linear in the coefficients because the lifted loop is LTI in the
sample index.  The RMS cones use the
evaluation's exact sampled-data model of a digital loop (:func:`synth.benchmark.evaluate.evaluate`): the exact
sampled loop (a road component at any ω enters the samples as ``y_w(jω) e^{jωkTs}``, folded by the
periodic maps), the fundamental of the held force ``e^{-jωTs d} ZOH(jω) c`` and all its harmonics at
``ω + m ω_s`` in closed form (:mod:`synth.lti.aliasing`: ``|c|² γ`` per signal, one more cone row per
signal and frequency), the road band continued above the grid by whole sampling periods; in it
``K(Q)`` is exactly affine, so the digital limit stays one convex program.  Its one approximation
is the frequency grid (and the road tail beyond it, ≈ 0.1 % of the variance).  The result is the
best design found in the finite basis: an upper bound on the best attainable cost (its convergence
in the number of poles is reported), not a certificate of the optimum.  The realized controller is
verified by the sampled-data evaluation, an independent path (evaluation code, its own grid,
pole-image refinement and tail).  The input-sensitivity bound uses the exact discrete loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from synth.exceptions import ParameterError

__all__ = ["DiscreteBasis", "discrete_basis"]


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
    """The discrete counterpart of a continuous :class:`synth.benchmark.limit.OrthonormalBasis` (same poles)."""
    if isinstance(basis, DiscreteBasis):
        if abs(basis.Ts - Ts) > 1e-12 * Ts:
            raise ParameterError(f"basis has Ts = {basis.Ts} s, the problem {Ts} s")
        return basis
    return DiscreteBasis(tuple(basis.poles), float(Ts))
