"""Diagonal scaling of a generalized plant for well-conditioned LMIs.

States are balanced (Osborne/LAPACK ``gebal`` without permutation on ``A``), then control
inputs and measurements are scaled so that the columns of ``B2`` and rows of ``[C2 D21]`` have
the size of the balanced ``A``.  ``w`` and ``z`` are left alone: scaling them would change the
norms being designed.  A controller ``K̃`` designed for the scaled plant maps back as
``K = Su K̃ Sy⁻¹``.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from .plant import GeneralizedPlant

__all__ = ["Scaling", "compute_scaling", "identity_scaling"]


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


def compute_scaling(P: GeneralizedPlant) -> Scaling:
    """Balance the states and normalize u and y.

    Parameters
    ----------
    P : GeneralizedPlant

    Returns
    -------
    Scaling
        Powers of two.
    """
    n = P.nx
    if n == 0:
        return identity_scaling(P)
    _, (tx, _perm) = sla.matrix_balance(P.A, permute=False, separate=True)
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
