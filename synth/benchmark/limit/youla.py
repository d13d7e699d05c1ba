"""The nominal stabilizing controller ``K0`` (an emulated passive damper) and the Youla
parametrization: the nominal loop maps and the state-space realization of ``K(Q)``.
"""

from __future__ import annotations

import math
from typing import Any

import control
import numpy as np
import scipy.linalg

from synth.benchmark.evaluate import MEASUREMENTS
from synth.exceptions import DimensionError, ParameterError
from synth.lti.plant import ssdata
from synth.youla.basis import OrthonormalBasis


# =============================================================================================
# nominal controller and the Youla realization
# =============================================================================================
def nominal_controller(params: Any, *, omega_f: float = 200.0, filter_order: int = 1,
                       gain: float = 1.0) -> control.StateSpace:
    """Emulated passive damper: a filtered derivative of the rear suspension deflection.

    ``filter_order=1``: ``u = -b_sr · s ω_f/(s + ω_f) · y_defl_rear`` (feedthrough ``-b_sr ω_f``);
    ``filter_order=2``: ``u = -b_sr · s ω_f²/(s² + √2 ω_f s + ω_f²) · y_defl_rear``, strictly proper.

    Parameters
    ----------
    params : TruckParameters
        Provides the passive damping ``b_sr``.
    omega_f : float
        Corner of the derivative filter, rad/s.
    filter_order : int
        1 or 2.
    gain : float
        Fraction of the passive damping ``b_sr`` emulated (a digital loop with its delay needs less).

    Returns
    -------
    control.StateSpace
        `filter_order` states, inputs :data:`synth.benchmark.evaluate.MEASUREMENTS`, output ``u``.
    """
    if not (math.isfinite(omega_f) and omega_f > 0):
        raise ParameterError(f"omega_f must be a positive frequency in rad/s, got {omega_f}")
    if filter_order not in (1, 2):
        raise ParameterError(f"filter_order must be 1 or 2, got {filter_order!r}")
    if not (math.isfinite(gain) and gain > 0):
        raise ParameterError(f"gain must be a positive fraction of b_sr, got {gain!r}")
    b = float(params.b_sr) * float(gain)
    if filter_order == 1:
        # -b ωf s/(s+ωf) = -b ωf + b ωf²/(s+ωf)
        A = np.array([[-omega_f]])
        B = np.zeros((1, 4))
        B[0, 1] = 1.0
        C = np.array([[b * omega_f**2]])
        D = np.zeros((1, 4))
        D[0, 1] = -b * omega_f
    else:
        # controllable form of -b ωf² s/(s² + √2 ωf s + ωf²)
        A = np.array([[0.0, 1.0], [-(omega_f**2), -math.sqrt(2.0) * omega_f]])
        B = np.zeros((2, 4))
        B[1, 1] = 1.0
        C = np.array([[0.0, -b * omega_f**2]])
        D = np.zeros((1, 4))
    return control.ss(A, B, C, D, inputs=list(MEASUREMENTS), outputs=["u"], name="K0")


def _mats(sys: control.StateSpace) -> tuple[np.ndarray, ...]:
    return ssdata(sys)


def _nominal_loop(G: control.StateSpace, K0: control.StateSpace) -> dict[str, np.ndarray]:
    """State space of the truck with ``u = K0 y_m + v``, ``y_m = y + n``.

    Inputs ``[w (3), n (4), v]``, outputs ``[truck outputs..., y_m (4)]``, state ``[x, x0]``.
    """
    A, B, C, D = _mats(G)
    A0, B0, C0, D0 = _mats(K0)
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    n, n0 = A.shape[0], A0.shape[0]
    Bw, bu = B[:, :3], B[:, 3:4]
    Cy, Dyw, dyu = C[iy], D[iy, :3], D[iy, 3:4]
    L = np.linalg.inv(np.eye(4) - dyu @ D0)
    # y_m = L [Cy x + dyu C0 x0 + Dyw w + n + dyu v]
    Ym_x = np.hstack([L @ Cy, L @ dyu @ C0])
    Ym_u = np.hstack([L @ Dyw, L, L @ dyu])  # [w, n, v]
    # u = C0 x0 + D0 y_m + v
    U_x = np.hstack([np.zeros((1, n)), C0]) + D0 @ Ym_x
    U_u = D0 @ Ym_u + np.hstack([np.zeros((1, 7)), np.ones((1, 1))])
    Acl = np.zeros((n + n0, n + n0))
    Acl[:n, :n] = A
    Acl[n:, n:] = A0
    Acl += np.vstack([bu @ U_x, B0 @ Ym_x])
    Bcl = np.vstack([np.hstack([Bw, np.zeros((n, 5))]) + bu @ U_u, B0 @ Ym_u])
    Ccl = np.vstack([np.hstack([C, np.zeros((C.shape[0], n0))]) + D[:, 3:4] @ U_x, Ym_x])
    Dcl = np.vstack([np.hstack([D[:, :3], np.zeros((C.shape[0], 5))]) + D[:, 3:4] @ U_u, Ym_u])
    return {"A": Acl, "B": Bcl, "C": Ccl, "D": Dcl, "outputs": names + [m + "_m" for m in MEASUREMENTS]}


def youla_controller(
    G: control.StateSpace, K0: control.StateSpace, basis: OrthonormalBasis, theta: np.ndarray
) -> control.StateSpace:
    """State-space realization of ``K(Q)``: ``u = K0 y + v``, ``v = Q (y - H_yv v)``.

    ``Q = Σ_k θ_k φ_k`` (``θ_k`` ∈ R^{1×4}) is realized with N states as the transpose of
    ``Θ C (sI - A)^{-1} B``; ``H_yv`` is the nominal closed loop from ``v`` to ``y`` (truck and
    ``K0``).  Order: ``n_K0 + (n_truck + n_K0) + N``.

    Parameters
    ----------
    G : control.StateSpace
        Active truck (:func:`synth.benchmark.truck.truck_model`).
    K0 : control.StateSpace
        Nominal stabilizing controller.
    basis : OrthonormalBasis
    theta : numpy.ndarray
        Coefficients in SI units (N per measurement unit), shape ``(4, N)``.

    Returns
    -------
    control.StateSpace
        Inputs :data:`synth.benchmark.evaluate.MEASUREMENTS`, output ``u``.
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape != (4, basis.size):
        raise DimensionError(f"theta must have shape (4, {basis.size}), got {theta.shape}")
    Ab, Bb, Cb = basis.state_space()
    Aq, Bq, Cq = Ab.T, Cb.T @ theta.T, Bb.T  # (N,N), (N,4), (1,N)
    nl = _nominal_loop(G, K0)
    Ah, Bh = nl["A"], nl["B"][:, 7:8]
    Ch, Dh = nl["C"][-4:], nl["D"][-4:, 7:8]
    A0, B0, C0, D0 = _mats(K0)
    n0, nh, nq = A0.shape[0], Ah.shape[0], Aq.shape[0]
    N = n0 + nh + nq
    A = np.zeros((N, N))
    s0, sh, sq = slice(0, n0), slice(n0, n0 + nh), slice(n0 + nh, N)
    A[s0, s0] = A0
    A[sh, sh] = Ah
    A[sh, sq] = Bh @ Cq
    A[sq, sq] = Aq - Bq @ Dh @ Cq
    A[sq, sh] = -Bq @ Ch
    B = np.vstack([B0, np.zeros((nh, 4)), Bq])
    C = np.zeros((1, N))
    C[:, s0] = C0
    C[:, sq] = Cq
    # diagonal similarity balancing: the coupling -B_q C_h is as large as the coefficients
    # (1e8 N/m and more), and Hessenberg-based frequency responses of the unbalanced realization
    # lose every digit (observed: 100 % error at 1e9 N/m gains); balancing restores ~1e-12
    _, (sc, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A = A * (1.0 / sc)[:, None] * sc[None, :]
    B = B / sc[:, None]
    C = C * sc[None, :]
    return control.ss(A, B, C, D0.copy(), G.dt, inputs=list(MEASUREMENTS), outputs=["u"], name="K_youla")
