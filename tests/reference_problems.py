"""Reference generalized plants with known answers, each with its provenance.

- :func:`sgc_example7` — Scherer, Gahinet, Chilali, "Multiobjective output-feedback control via LMI
  optimization", IEEE TAC 42(7), 1997, Example 7; matrices as in python-control's
  ``examples/scherer_etal_ex7_H2_h2syn.py`` and ``..._Hinf_hinfsyn.py``.  The H∞ channel has
  ``z∞ = (x1, u)``, the H2 channel ``z2 = (x2, x3, u)``, both driven by the single ``w``.
- :func:`quarter_car` — a badly scaled physical plant (forces ~1e4 N, stiffness 5e6 N/m, states
  mixing m and m/s) with the active suspension's undamped structure (no passive damper), built from
  the Table 9 rear-axle numbers.
- :func:`random_plant` — seeded random plants, regular for the Riccati solvers (D12 full column
  rank, D21 full row rank, D11 = D22 = 0).
"""

from __future__ import annotations

import numpy as np

import synth

#: Known answers of :func:`sgc_example7` (SGC 1997, Example 7 and its table of results).
SGC7_HINF_OPT = 9.51  # paper: 9.51 (our LMI optimum 9.5081, python-control hinfsyn γ agrees)
SGC7_H2_OPT = 7.748  # paper: 7.748
SGC7_GENH2_OPT = 7.213  # paper: generalized H2 optimum 7.21
SGC7_HINF_OF_H2_OPT = 23.59  # paper: H∞ norm of the H2-optimal loop ≈ 23.6

SGC7_ZINF = ("zi_x1", "zi_u")
SGC7_Z2 = ("z2_x2", "z2_x3", "z2_u")


def sgc_example7() -> synth.GeneralizedPlant:
    """SGC 1997 Example 7 with both performance channels stacked in z."""
    A = np.array([[0, 10, 2], [-1, 1, 0], [0, 2, -5]], float)
    B1 = np.array([[1], [0], [1]], float)
    B2 = np.array([[0], [1], [0]], float)
    C2 = np.array([[0, 1, 0]], float)
    D21 = np.array([[2]], float)
    C1 = np.array([[1, 0, 0], [0, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]], float)
    D12 = np.array([[0], [1], [0], [0], [1]], float)
    return synth.GeneralizedPlant.from_matrices(
        A, B1, B2, C1, C2, None, D12, D21, None, w=["w"], u=["u"], z=[*SGC7_ZINF, *SGC7_Z2], y=["y"]
    )


def quarter_car(noise: float = 1e-3, force_weight: float = 1e-4, road_corner: float = 2.5) -> synth.GeneralizedPlant:
    """Active quarter car of the truck's rear axle, in SI units (badly scaled on purpose).

    States ``[z_s, z_u, v_s, v_u, z_r]`` (m, m, m/s, m/s, m): sprung mass 4000 kg on a 5e5 N/m
    spring (no damper: the actuator force ``u`` [N] replaces it), unsprung 1500 kg on a 5e6 N/m
    tire (Table 9 rear axle); road height ``z_r = w_road / (s + road_corner)`` (first-order
    road filter, docs/benchmark.md §4 cut-off 0.1 rad/m at 25 m/s = 2.5 rad/s).  ``z = (acc_s [m/s²], defl_susp [m]·100, defl_tire [m]·1000, force [N]·force_weight)``;
    ``y = (defl_susp [m], acc_s [m/s²])`` with noises ``w_n1, w_n2`` of size ``noise``.
    """
    ms, mu, ks, kt = 4000.0, 1500.0, 5e5, 5e6
    A = np.zeros((5, 5))
    A[0, 2] = A[1, 3] = 1.0
    A[2, 0], A[2, 1] = -ks / ms, ks / ms
    A[3, 0], A[3, 1], A[3, 4] = ks / mu, -(ks + kt) / mu, kt / mu
    A[4, 4] = -road_corner
    B1 = np.zeros((5, 3))
    B1[4, 0] = 1.0
    B2 = np.array([[0.0], [0.0], [1 / ms], [-1 / mu], [0.0]])
    acc = np.array([-ks / ms, ks / ms, 0, 0, 0])
    C1 = np.vstack([acc, 100 * np.array([1, -1, 0, 0, 0.0]), 1000 * np.array([0, 1, 0, 0, -1.0]), np.zeros(5)])
    D12 = np.array([[1 / ms], [0.0], [0.0], [force_weight]])
    C2 = np.vstack([np.array([1, -1, 0, 0, 0.0]), acc])
    D21 = np.array([[0, noise, 0], [0, 0, noise * 1e3]])
    D22 = np.array([[0.0], [1 / ms]])
    return synth.GeneralizedPlant.from_matrices(
        A, B1, B2, C1, C2, None, D12, D21, D22,
        w=["w_road", "w_n1", "w_n2"], u=["force"], z=["acc_s", "defl_susp", "defl_tire", "force_w"],
        y=["y_defl", "y_acc"], states=["z_s", "z_u", "v_s", "v_u", "z_r"],
    )


def random_plant(
    nx: int, nw: int = 2, nu: int = 1, nz: int = 2, ny: int = 1, rng=0, shift: float = 0.5
) -> synth.GeneralizedPlant:
    """A seeded random plant, regular for Riccati synthesis (D11 = D22 = 0).

    ``D12 = [0; I]`` on the last ``nu`` z rows with ``C1`` zero there, ``D21 = [0, I]`` on the
    last ``ny`` w columns with ``B1`` zero there (so ``D12ᵀC1 = 0``, ``B1D21ᵀ = 0``), and
    ``A = randn/sqrt(nx) - shift I`` (eigenvalues in a disk of radius ~1 around ``-shift``; some may be
    unstable).
    """
    g = np.random.default_rng(rng)
    nz_tot, nw_tot = nz + nu, nw + ny
    A = g.standard_normal((nx, nx)) / np.sqrt(nx) - shift * np.eye(nx)
    B1 = np.hstack([g.standard_normal((nx, nw)), np.zeros((nx, ny))])
    B2 = g.standard_normal((nx, nu))
    C1 = np.vstack([g.standard_normal((nz, nx)), np.zeros((nu, nx))])
    D12 = np.vstack([np.zeros((nz, nu)), np.eye(nu)])
    C2 = g.standard_normal((ny, nx))
    D21 = np.hstack([np.zeros((ny, nw)), np.eye(ny)])
    return synth.GeneralizedPlant.from_matrices(A, B1, B2, C1, C2, None, D12, D21, None)


def riccati_plant(P: synth.GeneralizedPlant):
    """The packed ``control.ss`` that python-control's ``h2syn`` / ``hinfsyn`` expect."""
    import control

    return control.ss(P.A, np.hstack([P.B1, P.B2]), np.vstack([P.C1, P.C2]),
                      np.block([[P.D11, P.D12], [P.D21, P.D22]]))
