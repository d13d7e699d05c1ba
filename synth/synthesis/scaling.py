"""Diagonal scaling of a generalized plant for well-conditioned LMIs.

States are balanced (``balance="A"``: Osborne/LAPACK ``gebal`` without permutation on ``A``;
``balance="system"``: Osborne on the system matrix ``[[A, B], [C, 0]]``, like SLICOT TB01ID, so that
a weight state that ``w`` barely drives and ``z`` strongly reads is not scaled by 1e10), then control
inputs and measurements are scaled so that the columns of ``B2`` and rows of ``[C2 D21]`` have
the size of the balanced ``A``.  A controller ``K̃`` designed for the scaled plant maps back as
``K = Su K̃ Sy⁻¹``.  ``w`` and ``z`` are not scaled by :class:`Scaling` (per-signal factors would
change the norms being designed); :func:`normalize_performance` scales all of them by one factor
``s``, which multiplies every channel norm by ``s²`` and leaves the controller unchanged (the LMI
path undoes it in the claims).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from synth.exceptions import ParameterError
from synth.lti.plant import GeneralizedPlant

__all__ = ["AUTO_SPREAD_GAIN", "Scaling", "compute_scaling", "entry_spread", "identity_scaling", "normalize_performance",
           "performance_scale"]


def _pow2(v: np.ndarray) -> np.ndarray:
    # powers of two keep the scaling exact in floating point
    return np.exp2(np.round(np.log2(v)))


@dataclass(frozen=True, eq=False)
class Scaling:
    """Diagonal scalings ``x = Tx x̃``, ``u = Su ũ``, ``y = Sy ỹ`` (vectors of the diagonals)."""

    tx: np.ndarray
    su: np.ndarray
    sy: np.ndarray

    def apply(self, P: GeneralizedPlant, *, drop_d22: bool = False) -> GeneralizedPlant:
        """The scaled plant (optionally with ``D22`` set to zero).

        Parameters
        ----------
        P : GeneralizedPlant
        drop_d22 : bool
            Replace ``D22`` by zero (the loop-shifted design plant).

        Returns
        -------
        GeneralizedPlant
        """
        ti = 1.0 / self.tx
        A = ti[:, None] * P.A * self.tx[None, :]
        B1 = ti[:, None] * P.B1
        B2 = ti[:, None] * P.B2 * self.su[None, :]
        C1 = P.C1 * self.tx[None, :]
        C2 = (1.0 / self.sy)[:, None] * P.C2 * self.tx[None, :]
        D12 = P.D12 * self.su[None, :]
        D21 = (1.0 / self.sy)[:, None] * P.D21
        D22 = np.zeros_like(P.D22) if drop_d22 else (1.0 / self.sy)[:, None] * P.D22 * self.su[None, :]
        return GeneralizedPlant.from_matrices(
            A, B1, B2, C1, C2, P.D11, D12, D21, D22, w=P.w, u=P.u, z=P.z, y=P.y, states=P.states
        )

    def unscale_controller(self, K: control.StateSpace) -> control.StateSpace:
        """Controller for the original plant: ``K = Su K̃ Sy⁻¹``."""
        return control.ss(
            K.A,
            np.asarray(K.B) / self.sy[None, :],
            self.su[:, None] * np.asarray(K.C),
            self.su[:, None] * np.asarray(K.D) / self.sy[None, :],
        )


def identity_scaling(P: GeneralizedPlant) -> Scaling:
    """No scaling."""
    return Scaling(np.ones(P.nx), np.ones(P.nu), np.ones(P.ny))


#: decades of entry spread the system balance must save over the A balance to be chosen by "auto"
AUTO_SPREAD_GAIN = 3.0


def entry_spread(P: GeneralizedPlant) -> float:
    """Decades between the largest and the smallest nonzero entry of ``[[A, B1, B2], [C1, ·], [C2, ·]]``.

    Parameters
    ----------
    P : GeneralizedPlant

    Returns
    -------
    float
        ``log10(max |m| / min |m|)`` over the nonzero entries (0 for a plant without any).
    """
    a = np.abs(np.concatenate([M.ravel() for M in (P.A, P.B1, P.B2, P.C1, P.C2)]))
    a = a[a > 0]
    return float(np.log10(a.max() / a.min())) if a.size else 0.0


def _system_balance(A: np.ndarray, B: np.ndarray, C: np.ndarray, sweeps: int = 40) -> np.ndarray:
    """Osborne state scaling ``t`` of ``[[A, B], [C, 0]]``: each state's row ``[A_i·, B_i·]/t_i`` and
    column ``[A_·i; C_·i]·t_i`` get equal 2-norms (off-diagonal part of A), as SLICOT TB01ID does."""
    n = A.shape[0]
    t = np.ones(n)
    Ao = A - np.diag(np.diag(A))
    for _ in range(sweeps):
        changed = False
        for i in range(n):
            At = Ao * (t[None, :] / t[:, None])
            r = math.hypot(float(np.linalg.norm(At[i, :])), float(np.linalg.norm(B[i, :])) / t[i])
            c = math.hypot(float(np.linalg.norm(At[:, i])), float(np.linalg.norm(C[:, i])) * t[i])
            if r > 0 and c > 0:
                f = float(_pow2(np.array([math.sqrt(r / c)]))[0])
                if f != 1.0 and (r / f + c * f) < 0.95 * (r + c):
                    t[i] *= f
                    changed = True
        if not changed:
            break
    return t


def compute_scaling(P: GeneralizedPlant, balance: str = "A") -> Scaling:
    """Balance the states and normalize u and y.

    Parameters
    ----------
    P : GeneralizedPlant
    balance : {"A", "system", "auto"}
        ``"A"``: balance the state matrix alone (LAPACK gebal); ``"system"``: balance the system
        matrix ``[[A, B1, B2], [C1, 0, 0], [C2, 0, 0]]`` (Osborne, as SLICOT TB01ID); ``"auto"``:
        the system balance where it shrinks the :func:`entry_spread` of the scaled plant by more
        than :data:`AUTO_SPREAD_GAIN` decades, else the A balance.

    Returns
    -------
    Scaling
        Powers of two.

    Raises
    ------
    ParameterError
        For an unknown ``balance``.
    """
    if balance not in ("A", "system", "auto"):
        raise ParameterError(f"balance must be 'A', 'system' or 'auto', got {balance!r}")
    n = P.nx
    if n == 0:
        return identity_scaling(P)
    if balance == "auto":
        sa, ss = compute_scaling(P, "A"), compute_scaling(P, "system")
        return ss if entry_spread(ss.apply(P)) < entry_spread(sa.apply(P)) - AUTO_SPREAD_GAIN else sa
    if balance == "A":
        _, (tx, _perm) = sla.matrix_balance(P.A, permute=False, separate=True)
    else:
        tx = _system_balance(P.A, np.hstack([P.B1, P.B2]), np.vstack([P.C1, P.C2]))
    tx = _pow2(np.asarray(tx, dtype=float))
    ti = 1.0 / tx
    At = ti[:, None] * P.A * tx[None, :]
    ref = np.linalg.norm(At, 2)
    if not ref > 0:
        ref = 1.0
    B2t = ti[:, None] * P.B2
    cn = np.linalg.norm(B2t, axis=0)
    su = np.where(cn > 0, ref / np.where(cn > 0, cn, 1.0), 1.0)
    C2t = P.C2 * tx[None, :]
    rn = np.linalg.norm(np.hstack([C2t / ref, P.D21]), axis=1)
    sy = np.where(rn > 0, rn, 1.0)
    return Scaling(tx, _pow2(su), _pow2(sy))


def performance_scale(reference: float | None) -> float:
    """The factor ``s`` (a power of two) on ``w`` and on ``z`` that brings a norm of size ``reference`` to O(1).

    Every channel norm of the plant scaled by :func:`normalize_performance` is ``s²`` times the
    original one (``s = 2^round(−½ log2 reference)``, so ``reference·s²`` lies in ``[1/2, 2]``; ``s = 1``
    for a reference within a factor 2 of 1, or none).  Scaling ``w`` and ``z`` alike keeps the
    control and filter Riccati solutions in balance (each scales by ``s²``), where scaling ``z``
    alone unbalanced them (measured on the order-12 random H2 plant: bound 1.8 % above the
    verified value against 0.01 %).

    Parameters
    ----------
    reference : float or None
        A norm of the plant's performance channels at a good controller (e.g. the H2 optimum
        :func:`synth.synthesis.riccati.h2_reference`).

    Returns
    -------
    float
    """
    if reference is None or not (math.isfinite(reference) and reference > 0):
        return 1.0
    return float(np.exp2(np.round(-0.5 * np.log2(reference))))


def normalize_performance(P: GeneralizedPlant, s: float) -> GeneralizedPlant:
    """The plant with ``w`` and ``z`` scaled by ``s`` (``B1, D21, C1, D12`` by ``s``, ``D11`` by ``s²``).

    ``A, B2, C2, D22`` are unchanged, so a controller of the scaled plant is the same controller of
    the original one, and every closed-loop channel norm is multiplied by ``s²``.

    Parameters
    ----------
    P : GeneralizedPlant
    s : float
        Factor (> 0; a power of two keeps the scaling exact).

    Returns
    -------
    GeneralizedPlant
    """
    if s == 1.0:
        return P
    return GeneralizedPlant.from_matrices(P.A, s * P.B1, P.B2, s * P.C1, P.C2, (s * s) * P.D11, s * P.D12,
                                          s * P.D21, P.D22, w=P.w, u=P.u, z=P.z, y=P.y, states=P.states)
