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


# ---------------------------------------------------------------- public H∞ case library
def mixsyn_plant(g, w1, w2=None, w3=None) -> synth.GeneralizedPlant:
    """The S / KS / T mixed-sensitivity plant of python-control's ``augw`` as a GeneralizedPlant.

    ``w = r`` (reference, size of g's outputs), ``z = (W1 e, W2 u, W3 y_g)``, ``y = e = r − g u``.
    """
    import control

    import warnings

    with warnings.catch_warnings():  # augw uses python-control's deprecated connect() internally
        warnings.simplefilter("ignore", FutureWarning)
        P = control.augw(g, w1, w2, w3)
    ny, nu = g.noutputs, g.ninputs
    nz = P.noutputs - ny
    A, B, C, D = (np.asarray(M, dtype=float) for M in (P.A, P.B, P.C, P.D))
    return synth.GeneralizedPlant.from_matrices(
        A, B[:, :ny], B[:, ny:], C[:nz], C[nz:], D[:nz, :ny], D[:nz, ny:], D[nz:, :ny], D[nz:, ny:],
        w=[f"r{i}" for i in range(ny)], u=[f"u{i}" for i in range(nu)], z=[f"z{i}" for i in range(nz)],
        y=[f"e{i}" for i in range(ny)],
    )


def _s_weight(M: float, wb: float, a: float):
    """Sensitivity weight ``(s/M + wb)/(s + wb·a)`` (S&P eq. 2.72): pole at ``−wb·a``."""
    import control

    return control.tf([1 / M, wb], [1, wb * a])


def sp_ex2_11(design: int = 1) -> synth.GeneralizedPlant:
    """Skogestad & Postlethwaite, *Multivariable Feedback Control* (1st ed.), Example 2.11.

    ``g = 200/((10s+1)(0.05s+1)²)``, ``w_P = (s/M + wb)/(s + wb·A)`` with M = 1.5, wb = 10, A = 1e-4
    (a near-integrator: pole at −1e-3), ``w_u = 1``; design 2 squares the weight with √M (double
    pole at −1e-3), as python-control's ``examples/robust_siso.py``.
    """
    import control

    s = control.tf([1, 0], [1])
    g = 200 / (10 * s + 1) / (0.05 * s + 1) ** 2
    M, wb, A = 1.5, 10.0, 1e-4
    ws = _s_weight(M, wb, A) if design == 1 else (s / M**0.5 + wb) ** 2 / (s + wb * A) ** 2
    return mixsyn_plant(control.ss(g), control.ss(ws), control.ss([], [], [], [[1.0]]))


#: RobustAndOptimalControl.jl ``examples/hinf_example_MIT.jl``: "we get a controller at 0.93"
JULIA_MIT_GAMMA = 0.93


def julia_mit() -> synth.GeneralizedPlant:
    """RobustAndOptimalControl.jl ``examples/hinf_example_MIT.jl`` (MIT 16.323 lecture 15).

    ``G = 200/(0.025s³ + 1.0025s² + 10.1s + 1)`` (the S&P Ex. 2.11 plant), ``WS`` with M = 1.5,
    wB = 10, A = 1e-4 (pole −1e-3), ``WU = 0.1``; the package reports γ ≈ 0.93.
    """
    import control

    G = control.tf([200.0], [0.025, 1.0025, 10.1, 1.0])
    return mixsyn_plant(control.ss(G), control.ss(_s_weight(1.5, 10.0, 1e-4)), control.ss([], [], [], [[0.1]]))


def julia_dc_servo(epsilon: float | None = 1e-5) -> synth.GeneralizedPlant:
    """RobustAndOptimalControl.jl ``examples/hinf_example_DC.jl``: the Lund DC servo.

    ``G = 11.2/(s (s + 0.12))`` with ``WS`` of M = 1.5, wB = 20, A = 1e-8 (pole at −2e-7) and
    ``WU = 1``.  With the pole at the origin (``epsilon=None``) the example's ``hinfassumptions``
    fails; the example then moves it to ``−epsilon`` (1e-5).
    """
    import control

    den = [1.0, 0.12 + (epsilon or 0.0), 0.12 * (epsilon or 0.0)]
    G = control.tf([11.2], den)
    return mixsyn_plant(control.ss(G), control.ss(_s_weight(1.5, 20.0, 1e-8)), control.ss([], [], [], [[1.0]]))


#: S&P Example 3.8 (the γ values python-control's ``examples/robust_mimo.py`` prints as "Skogestad")
SP38_GAMMA = {1: 2.80, 2: 2.92, 3: 6.73}


def sp_ex3_8(design: int = 1) -> synth.GeneralizedPlant:
    """Skogestad & Postlethwaite Example 3.8: a 2×2 plant with a RHP zero at s = 0.5.

    ``G = [[1, 1], [1 + 2s, 2]]/(0.2s² + 1.2s + 1)``, ``W_P = diag(w_P1, w_P2)`` with M = 1.5,
    A = 1e-4 and (wb1, wb2) = (0.25, 0.25), (0.25, 25), (25, 0.25) for designs 1, 2, 3;
    ``W_u = I``.  Book: γ = 2.80, 2.92, 6.73.
    """
    import control

    den = [0.2, 1.2, 1.0]
    g = control.ss(control.tf([[[1.0], [1.0]], [[2.0, 1.0], [2.0]]], [[den, den], [den, den]]))
    wb1, wb2 = {1: (0.25, 0.25), 2: (0.25, 25.0), 3: (25.0, 0.25)}[design]
    wp = control.append(control.ss(_s_weight(1.5, wb1, 1e-4)), control.ss(_s_weight(1.5, wb2, 1e-4)))
    return mixsyn_plant(g, wp, control.ss([], [], [], np.eye(2)))


def julia_numerical_difficulties() -> synth.GeneralizedPlant:
    """RobustAndOptimalControl.jl ``test/test_hinf_design.jl`` "Numerical difficulties 1".

    From "A robust numerical method for the γ-iteration in H∞ control" (Benner, Byers, Mehrmann,
    Xu): ``A = −I₂``, ``B1 = diag(0, 1)``, ``B2 = [1; 1]``, ``C1 = I₂``, ``C2 = [1 1]``,
    ``D11 = diag(0.5, 0.5)``, ``D12 = [0; 1]``, ``D21 = [0 1]``: a D11 ≠ 0 plant on which Riccati γ
    iterations claim a γ "way off (too low)" (the package's test comment).
    """
    return synth.GeneralizedPlant.from_matrices(
        -np.eye(2), np.diag([0.0, 1.0]), np.ones((2, 1)), np.eye(2), np.ones((1, 2)), np.diag([0.5, 0.5]),
        np.array([[0.0], [1.0]]), np.array([[0.0, 1.0]]), None,
    )
