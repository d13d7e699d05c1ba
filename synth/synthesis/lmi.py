"""Multiobjective output-feedback synthesis by LMIs (Scherer, Gahinet, Chilali 1997).

One closed-loop Lyapunov matrix is shared by all objectives; with the change of variables

    X, Y,  Â = N A_K Mᵀ + N B_K C2 X + Y B2 C_K Mᵀ + Y (A + B2 D_K C2) X,
    B̂ = N B_K + Y B2 D_K,  Ĉ = C_K Mᵀ + D_K C2 X,  D̂ = D_K,   M Nᵀ = I − X Y,

every objective becomes an LMI in ``(X, Y, Â, B̂, Ĉ, D̂)`` and its bound ``γ``:

    𝒜 = [[A X + B2 Ĉ, A + B2 D̂ C2], [Â, Y A + B̂ C2]]         (= Π₁ᵀ P A_cl Π₁)
    ℬ = [[B1 + B2 D̂ D21], [Y B1 + B̂ D21]],   𝒞 = [C1 X + D12 Ĉ, C1 + D12 D̂ C2],
    𝒟 = D11 + D12 D̂ D21,   𝒳 = [[X, I], [I, Y]] ≻ 0.

- H∞ < γ:   [[𝒜+𝒜ᵀ, ℬ, 𝒞ᵀ], [ℬᵀ, −γI, 𝒟ᵀ], [𝒞, 𝒟, −γI]] ≺ 0
- H2 < γ:   [[𝒜+𝒜ᵀ, ℬ], [ℬᵀ, −γI]] ≺ 0, [[𝒳, 𝒞ᵀ], [𝒞, Q]] ≻ 0, tr Q < γ, 𝒟 = 0
- gen. H2 < γ: as H2 with Q replaced by γI (or diag(Q) < γ per output), 𝒟 = 0
- *-norm < γ (fixed λ): [[𝒜+𝒜ᵀ+λ𝒳, ℬ], [ℬᵀ, −μI]] ≺ 0, [[λ𝒳, 0, 𝒞ᵀ], [0, (γ−μ)I, 𝒟ᵀ], [𝒞, 𝒟, γI]] ≻ 0
- pole regions (Chilali–Gahinet): half plane 𝒜+𝒜ᵀ+2α𝒳 ≺ 0, disk [[−r𝒳, 𝒜ᵀ], [𝒜, −r𝒳]] ≺ 0, sector.

On disturbance-feedforward plants (``B1 = L0 D21``, ``A − L0 C2`` Hurwitz: every state reconstructible from
``y`` and ``u``, e.g. mixed sensitivity) the SGC ``Y`` tends to infinity at the optimum; there only the X rows
of these LMIs are kept (the full-information problem) and the controller is observer-based (:func:`_df_gain`).

Each γ is linear in the LMIs, so the cost is the weighted sum of the norms themselves.
The problem is built once with cvxpy Parameters (weights, bounds, λ) and is DPP.  Mixed
H2 / GenH2 / H∞ problems are refined by convex Youla steps (:mod:`synth.synthesis.youla`), from the
exact H2 controller of the minimized objective and (small plants) from the LMI controller, so that
every claimed bound is the objective's value on the returned loop.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import control
import cvxpy as cp
import numpy as np

from synth.lti import analysis
from synth.exceptions import InfeasibleError, ParameterError, SignalError, SolverError, VerificationError
from synth.synthesis.objectives import ChannelObjective, GenH2, H2, Hinf, Objective, ObjectiveResult, PoleRegion, StarNorm
from synth.lti.plant import GeneralizedPlant, resolve_signals
from synth.synthesis.scaling import Scaling, compute_scaling, identity_scaling, normalize_performance, performance_scale
from synth.synthesis.verify import Verification, verify

__all__ = ["SynthesisProblem", "SynthesisResult", "Diagnostics", "synthesize", "DEFAULT_SOLVER_OPTIONS", "SDP_SOLVERS",
           "gap_settings", "solver_settings", "solver_status"]

#: SDP solvers cvxpy can drive (those installed are listed by ``cvxpy.installed_solvers()``)
SDP_SOLVERS = ("CLARABEL", "SCS", "MOSEK", "COPT", "SDPA", "CVXOPT")


@functools.lru_cache(maxsize=1)
def _installed_solvers() -> tuple[str, ...]:
    """``cvxpy.installed_solvers()``, asked once per process (each call imports and probes every
    solver: 4 ms, 8 % of a 6-state LMI synthesis)."""
    return tuple(cp.installed_solvers())


def solver_settings(name: str, tol: float = 1e-7, max_iter: int = 300) -> dict[str, Any]:
    """Explicit gap / feasibility tolerances and iteration limit in each solver's own option names.

    Parameters
    ----------
    name : str
        One of :data:`SDP_SOLVERS`.
    tol : float
        Relative and absolute gap and feasibility tolerance (> 0).
    max_iter : int
        Interior-point iteration limit (SCS, a first-order method: ``400 · max_iter`` iterations).

    Returns
    -------
    dict
        Keyword arguments for ``cvxpy.Problem.solve``.

    Raises
    ------
    ParameterError
        For an unknown solver or a non-positive tolerance.
    """
    name = name.upper()
    if not (math.isfinite(tol) and tol > 0):
        raise ParameterError(f"tol must be finite and > 0, got {tol}")
    if name == "CLARABEL":
        return {"tol_gap_abs": tol, "tol_gap_rel": tol, "tol_feas": tol, "max_iter": int(max_iter)}
    if name == "SCS":
        return {"eps_abs": tol, "eps_rel": tol, "max_iters": 400 * int(max_iter)}
    if name == "MOSEK":
        return {"mosek_params": {"MSK_DPAR_INTPNT_CO_TOL_REL_GAP": tol, "MSK_DPAR_INTPNT_CO_TOL_PFEAS": tol,
                                 "MSK_DPAR_INTPNT_CO_TOL_DFEAS": tol, "MSK_IPAR_INTPNT_MAX_ITERATIONS": int(max_iter)}}
    if name == "COPT":
        return {"FeasTol": tol, "DualTol": tol, "RelGap": tol, "BarIterLimit": int(max_iter)}
    if name == "SDPA":
        return {"epsilonStar": tol, "epsilonDash": tol, "maxIteration": int(max_iter)}
    if name == "CVXOPT":
        return {"abstol": tol, "reltol": tol, "feastol": tol, "max_iters": int(max_iter)}
    raise ParameterError(f"solver must be one of {list(SDP_SOLVERS)} (SDP solvers cvxpy drives), got {name!r}")


#: Explicit tolerances per solver (merged with user options).
DEFAULT_SOLVER_OPTIONS: dict[str, dict[str, Any]] = {name: solver_settings(name) for name in SDP_SOLVERS}


def gap_settings(name: str, gap: float, scale: float = 1.0) -> dict[str, Any]:
    """Options that stop an interior-point solver at a relative duality gap ``gap`` (feasibility untouched).

    Parameters
    ----------
    name : str
        One of :data:`SDP_SOLVERS`.
    gap : float
        Relative gap (> 0).
    scale : float
        Magnitude of the expected optimal cost; the absolute gap is ``gap · scale``.

    Returns
    -------
    dict
        Keyword arguments for ``cvxpy.Problem.solve`` to merge over :func:`solver_settings`; empty for
        solvers without a separate gap tolerance (SCS, SDPA), which then run at their full tolerances.

    Raises
    ------
    ParameterError
        For a non-positive or non-finite ``gap`` or ``scale``.
    """
    if not (math.isfinite(gap) and gap > 0):
        raise ParameterError(f"gap must be finite and > 0, got {gap}")
    if not (math.isfinite(scale) and scale > 0):
        raise ParameterError(f"scale must be finite and > 0, got {scale}")
    name = name.upper()
    if name == "CLARABEL":
        return {"tol_gap_abs": gap * scale, "tol_gap_rel": gap}
    if name == "MOSEK":
        return {"mosek_params": {"MSK_DPAR_INTPNT_CO_TOL_REL_GAP": gap}}
    if name == "COPT":
        return {"RelGap": gap}
    if name == "CVXOPT":
        return {"abstol": gap * scale, "reltol": gap}
    return {}


def _iteration_limit(name: str, max_iter: int) -> dict[str, Any]:
    """The iteration-limit option of :func:`solver_settings` alone (empty for MOSEK, whose options
    are one nested dict that a merge would replace)."""
    full = solver_settings(name, max_iter=max_iter)
    keys = {"CLARABEL": "max_iter", "SCS": "max_iters", "COPT": "BarIterLimit", "SDPA": "maxIteration",
            "CVXOPT": "max_iters"}
    key = keys.get(name.upper())
    return {key: full[key]} if key else {}


_OK = {"optimal": "optimal", "optimal_inaccurate": "optimal_inaccurate"}
_INFEASIBLE = {"infeasible", "infeasible_inaccurate"}
#: input sensitivity peak the exact H2 path's robustness recovery aims at (S&P: M_S ≤ 2)
INPUT_SENSITIVITY_MAX = 2.0
#: the first LMI solution is kept (no back-off re-solve) when cond(I − XY) is at most this, its
#: closed-loop poles lie within DEFAULT_POLE_GUARD·ρ(A) (or pole_guard·ρ(A)) and it verifies
COND_I_XY_MAX = 1e14
DEFAULT_POLE_GUARD = 20.0
#: relative duality gap of the strip-guarded re-solve: an interior-point solver stopped there returns
#: a point off the singular boundary (well-conditioned I − XY, no poles at infinity) in 16-19 iterations
#: where a full solve takes 25 (n ≤ 12; 21 vs 23 at n = 30); its cost is then checked against
#: (1 + backoff)·J* of the first, full-accuracy solve
STRIP_RESOLVE_GAP = 1e-3
#: relative margin below the Riccati H2 optimum taken as the lower bound of the LMI optimum in the
#: strip-first solve (:meth:`SynthesisProblem._strip_first`; the Riccati value is accurate to ~1e-12)
H2_LOWER_BOUND_RTOL = 1e-6
#: interior-point iteration limit of the strip-first solve (SCS: 400× as in :func:`solver_settings`)
STRIP_FIRST_MAX_ITER = 30
#: the strip-first solve of a pure H2 problem is skipped on plants of more states than this (the unguarded
#: solve comes first).  Measured (H2, method="lmi", bench_engine's random plants, seeds 0-2, and SGC Ex. 7):
#: accepted in 6 of 7 cases of order ≤ 12 (Ex. 7; n = 6 seeds 0-2; n = 12 seeds 0, 2: 23-30 iterations; refused:
#: n = 12 seed 1); refused in all 3 solvable cases of order ≥ 20 (n = 20 seeds 0-1, n = 30 seed 0; the other
#: seeds fail on the LMI path either way), which need 35-56 iterations, beyond its 30-iteration cap, and whose
#: unguarded first solution was kept: there it cost 40-70 % of the time (n = 30: 28 of 50 s)
STRIP_FIRST_H2_MAX_STATES = 16
#: the H∞ γ-test is trusted on a plant when it passes at (1 + this)·(verified norm of the strip loop)
HINF_TEST_CHECK_REL = 1e-4
#: the γ-scaled LMIs (H∞, mixed) are normalized (:meth:`SynthesisProblem._performance_scale`) only when
#: the reference norm is above this or below its inverse (Clarabel's equilibration spans 1e-4..1e4)
GAMMA_FORM_NORMALIZE_ABOVE = 1e4
#: mixed problems on plants up to this order also refine the LMI controller (besides the exact H2
#: start); above it the LMI is solved only when the refinement of the exact start fails (measured:
#: the 16-state truck's mixed LMI takes ~110 s with Clarabel, the Youla steps ~2 s)
YOULA_LMI_START_MAX_STATES = 12
#: leave out 𝒳 ⪰ εI where H2 / GenH2 channel LMIs hold it as a principal block (pole guard on, every channel
#: objective H2 / GenH2; :meth:`SynthesisProblem._build`)
DROP_REDUNDANT_COUPLING = True
#: the ``method`` argument: "auto" takes the exact (Riccati) path when it applies, else the LMIs
_METHODS = ("auto", "lmi", "riccati")


#: the plant has the disturbance-feedforward structure (:func:`_df_gain`) when ``‖B1 − L0 D21‖`` is at
#: most this times ``‖B1‖`` (``L0 = B1 D21⁺``)
DF_RTOL = 1e-10
#: solve disturbance-feedforward plants by their full-information LMIs (:func:`_df_gain`; False: the
#: SGC output-feedback LMIs on every plant, as before)
DISTURBANCE_FEEDFORWARD = True


def _df_gain(P: GeneralizedPlant) -> np.ndarray | None:
    """``L0 = B1 D21⁺`` when the plant is a disturbance-feedforward problem, else None.

    Where ``B1 = L0 D21`` and ``A − L0 C2`` is Hurwitz (the "disturbance feedforward" special problem of
    Zhou, Doyle, Glover 1996, in its H2 and H∞ chapters;
    D21 need not be invertible here), the observer ``dx̂/dt = A x̂ + B2 u + L0 (y − C2 x̂)`` (``D22`` loop-shifted
    away) reconstructs the whole state exactly, its error ``ė = (A − L0 C2) e`` not driven by ``w``, and
    ``y − C2 x̂`` is ``D21 w``: the output-feedback problem is the full-information one with
    ``u = F x + G D21 w``, on every channel and objective alike.  The mixed-sensitivity plants of the
    case library (``w = r`` enters only through ``y = r − g u``) have this form: there the filter Riccati
    solution is ``Y∞ = 0``, and the SGC LMIs' ``Y`` (≈ ``γ Y∞⁻¹``) tends to infinity at the optimum.
    With a near-integrator weight the approach is slow (S&P Ex. 2.11 design 2, double pole at −1e-3:
    γ 1093 claimed / 299 verified against γ* = 2.21); the full-information LMIs are the X rows of the
    SGC LMIs, without ``Y``, ``Â``, ``B̂`` (:meth:`SynthesisProblem._build`).
    """
    if P.nx == 0 or P.ny == 0 or P.nw == 0:
        return None
    B1, D21 = P.B1, P.D21
    L0 = B1 @ np.linalg.pinv(D21)
    nb = float(np.linalg.norm(B1))
    if nb == 0 or float(np.linalg.norm(B1 - L0 @ D21)) > DF_RTOL * nb:
        return None
    ev = np.linalg.eigvals(P.A - L0 @ P.C2)
    if not np.all(np.isfinite(ev)) or float(np.max(ev.real)) >= 0:
        return None
    return L0


def solver_status(status: str) -> str:
    """Map a cvxpy status onto synth's vocabulary through cvxpy's status sets.

    Parameters
    ----------
    status : str
        ``cvxpy.Problem.status``.

    Returns
    -------
    str
        ``"optimal"``, ``"optimal_inaccurate"`` (a solution is present but inaccurate, including
        ``user_limit``), ``"infeasible"``, ``"unbounded"`` or ``"error"``.
    """
    from cvxpy import settings as cps

    if status == cps.OPTIMAL:
        return "optimal"
    if status in cps.SOLUTION_PRESENT:
        return "optimal_inaccurate"
    if status in (cps.INFEASIBLE, cps.INFEASIBLE_INACCURATE, cps.INFEASIBLE_OR_UNBOUNDED):
        return "infeasible"
    if status in cps.INF_OR_UNB:
        return "unbounded"
    return "error"


@dataclass(frozen=True)
class Diagnostics:
    """Numerical record of a synthesis.

    Attributes
    ----------
    solver : str
    settings : tuple of (str, value)
        Solver options used.
    solve_time : float
        Wall time of all conic solves (s), including the λ search and the re-solve.
    setup_time : float
        Time to build the cvxpy problem (s).
    iterations : int
        Interior-point iterations, summed over all solves.
    solves : int
        Number of conic solves.
    optimum : float
        Optimal cost of the first solve (before backing off).  When the strip-first solve was
        kept (event ``"strip-first accepted"``, :meth:`SynthesisProblem._strip_first`): the exact
        lower bound ``L`` of the LMI optimum it was certified against.  After a Youla refinement
        (``method`` ending in ``"+youla"``): the LMI optimum when the LMI was solved (the
        shared-Lyapunov relaxation), else the exact H2 optimum of the minimized objective alone.
    backoff : float
        Relative back-off from the optimum of the conditioning re-solve actually used
        (0: the first solution was kept; strip-first: ``cost/L − 1``, an upper bound on it).
    pole_guard : float or None
        Radius (rad/s) of the disk that held the closed-loop poles in the re-solve (None: no guard).
    t : float
        The conditioning margin ``t`` in ``[[X, tI], [tI, Y]] ⪰ 0`` of the returned solution.
    cond_X, cond_Y, cond_I_XY : float
        Condition numbers (2-norm) of X, Y and I − XY (scaled coordinates).
    controller_fastest_pole : float
        Largest ``|s|`` of the controller poles (rad/s).
    plant_fastest_pole : float
        Largest ``|s|`` of the plant poles (rad/s), for comparison.
    loop_spectral_abscissa : float
        Largest real part of the closed-loop poles.
    scaling : tuple of float
        Ratio max/min of the state, input and output scalings.
    method : str
        ``"lmi"``, ``"riccati-h2"`` (exact H2 by the control and filter Riccati equations) or
        ``"riccati-hinf"`` (SLICOT SB10FD at a bisected, verified γ; ``backoff`` is then the design
        γ's margin above the smallest verified γ, ``optimum`` that γ, ``solves`` the SB10FD calls).
    events : tuple of str
        What happened on the way, in order (e.g. why the exact path did not apply, solver
        statuses such as ``optimal_inaccurate`` and solver warnings), recorded instead of warned.
        ``method`` is ``"lmi+youla"`` when convex Youla steps (:mod:`synth.synthesis.youla`)
        refined the LMI controller of a mixed problem.
    controller_order : int or None
        Number of states of the returned controller.
    performance_scale : float
        Factor ``s`` on ``w`` and ``z`` of the LMI plant (:func:`synth.synthesis.scaling.performance_scale`;
        every channel norm of the LMIs is ``s²`` times the reported one, 1: not normalized).
    """

    solver: str
    settings: tuple[tuple[str, Any], ...]
    solve_time: float
    setup_time: float
    iterations: int
    solves: int
    optimum: float
    backoff: float
    pole_guard: float | None
    t: float
    cond_X: float
    cond_Y: float
    cond_I_XY: float
    controller_fastest_pole: float
    plant_fastest_pole: float
    loop_spectral_abscissa: float
    scaling: tuple[float, float, float]
    method: str = "lmi"
    events: tuple[str, ...] = ()
    controller_order: int | None = None
    performance_scale: float = 1.0


@dataclass(frozen=True)
class SynthesisResult:
    """Outcome of :func:`synthesize`.

    Attributes
    ----------
    controller : control.StateSpace
        Continuous-time controller, ``u = K y`` (inputs named by ``P.y``, outputs by ``P.u``).
    closed_loop : control.StateSpace
        ``P.lft(controller)``.
    objectives : tuple of ObjectiveResult
        Claimed bound and verified value of each objective.
    status : str
        ``"optimal"`` or ``"optimal_inaccurate"`` (failures raise).
    cost : float
        Weighted sum of the claimed bounds.
    diagnostics : Diagnostics
    verification : Verification
    """

    controller: control.StateSpace
    closed_loop: control.StateSpace
    objectives: tuple[ObjectiveResult, ...]
    status: str
    cost: float
    diagnostics: Diagnostics
    verification: Verification

    @property
    def verified(self) -> bool:
        """Whether the closed loop is stable and every objective verified."""
        return self.verification.all_ok

    def table(self) -> str:
        """Plain-text table of the objectives and the key diagnostics."""
        lines = [f"{'objective':<11} {'w':<18} {'z':<22} {'weight':>7} {'bound':>11} {'verified':>11} {'lam':>9} ok"]
        for r in self.objectives:
            w = ",".join(r.w) if r.w else "-"
            z = ",".join(r.z) if r.z else "-"
            lam = f"{r.lam:9.3g}" if r.lam is not None else f"{'-':>9}"
            lines.append(
                f"{r.kind:<11} {w[:18]:<18} {z[:22]:<22} {r.weight:7.3g} {r.bound:11.5g} {r.verified:11.5g} {lam} "
                f"{'yes' if r.ok else 'NO'}"
            )
        d = self.diagnostics
        lines.append(
            f"status {self.status}; cost {self.cost:.6g}; {d.solver} {d.solves} solves, {d.iterations} iterations, "
            f"{d.solve_time:.2f} s (+{d.setup_time:.2f} s setup)"
        )
        lines.append(
            f"cond X {d.cond_X:.3g}, Y {d.cond_Y:.3g}, I-XY {d.cond_I_XY:.3g}; t {d.t:.3g}; controller fastest pole "
            f"{d.controller_fastest_pole:.4g} rad/s (plant {d.plant_fastest_pole:.4g}); loop spectral abscissa "
            f"{d.loop_spectral_abscissa:.4g}"
        )
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


@dataclass
class _Channel:
    obj: ChannelObjective
    wi: tuple[int, ...]
    zi: tuple[int, ...]
    gamma: cp.Variable
    weight: cp.Parameter
    bound: cp.Parameter | None
    lam: cp.Parameter | None = None
    extra: list[Any] = field(default_factory=list)
    #: the variable is the squared norm (H2 in the unscaled form); bound parameter holds bound²
    squared: bool = False
    #: the LMI plant's norms are ``unit`` times the plant's (performance normalization, ``s²``)
    unit: float = 1.0

    def norm_value(self) -> float:
        """The LMI bound on the plant's norm (square root of the variable for squared channels)."""
        g = float(self.gamma.value)
        return (math.sqrt(max(g, 0.0)) if self.squared else g) / self.unit

    def cost_value(self) -> float:
        """The variable in the plant's units (the squared norm for squared channels)."""
        return float(self.gamma.value) / (self.unit**2 if self.squared else self.unit)

    def bound_value(self) -> float:
        """The bound parameter as a bound on the plant's norm."""
        assert self.bound is not None
        b = float(self.bound.value)
        return (math.sqrt(b) if self.squared else b) / self.unit

    def set_bound(self, b: float) -> None:
        assert self.bound is not None
        bu = b * self.unit
        self.bound.value = bu * bu if self.squared else bu


class SynthesisProblem:
    """The multiobjective LMI problem of a plant, built once and re-solvable.

    Parameters
    ----------
    plant : GeneralizedPlant
    objectives : sequence of Objective
        At least one; every channel objective has a weight and (if given) a bound
        parameter, each *-norm a λ parameter.
    solver : str
        Any installed SDP solver of :data:`SDP_SOLVERS` (default ``"CLARABEL"``, open source).
    solver_options : mapping, optional
        Overrides of :data:`DEFAULT_SOLVER_OPTIONS`.
    eps : float
        Strictness margin: ``≺ 0`` is imposed as ``⪯ −eps I`` (scaled coordinates).
    scale : bool
        Balance states and normalize u and y (:mod:`synth.synthesis.scaling`); on the LMI path also
        scale all of w and z by one power of two (:meth:`_performance_scale`, undone in the claims).
    strictly_proper : bool
        Force ``D_K = 0``.
    pole_guard : float or None
        In the conditioning re-solve, keep the closed-loop poles in the disk
        ``|s| < pole_guard · ρ(A)`` (ρ the spectral radius of the plant), so that the
        controller has no absurdly fast poles (singular problems otherwise drive them to
        infinity).  If the guarded re-solve is infeasible the back-off grows (×3, ×10), then the
        guard is dropped; ``Diagnostics.pole_guard`` records what was used.  None disables it.
        On the exact H∞ path the same radius chooses the design γ (:mod:`synth.synthesis.riccati`).
    method : {"auto", "lmi", "riccati"}
        ``"auto"`` (default) solves exactly by Riccati equations when the minimized objectives are
        one H2 problem (H2 channels with common inputs: a weighted sum of squared H2 norms is the
        squared H2 norm of the stacked outputs scaled by √weight) or one H∞ channel, and every
        bound holds at that optimum (an inactive bound costs nothing); otherwise the LMIs, whose
        cvxpy problem is then built on first use.  ``"riccati"`` insists on the exact path
        (ParameterError when it does not apply), ``"lmi"`` always uses the LMIs.

    Raises
    ------
    SignalError
        For an unknown signal or an H2 / generalized H2 channel whose feedthrough
        ``D11`` cannot be cancelled by ``D12 D_K D21``.
    ParameterError
        For no objectives or an unknown solver.
    """

    def __init__(
        self,
        plant: GeneralizedPlant,
        objectives: Sequence[Objective],
        *,
        solver: str = "CLARABEL",
        solver_options: Mapping[str, Any] | None = None,
        eps: float = 1e-7,
        scale: bool = True,
        strictly_proper: bool = False,
        pole_guard: float | None = 20.0,
        method: str = "auto",
    ) -> None:
        t0 = time.perf_counter()
        if method not in _METHODS:
            raise ParameterError(f"method must be one of {list(_METHODS)}, got {method!r}")
        self.method = method
        if pole_guard is not None and not (math.isfinite(pole_guard) and pole_guard > 1):
            raise ParameterError(f"pole_guard must be None or a finite factor > 1, got {pole_guard}")
        self.pole_guard = pole_guard
        if not isinstance(plant, GeneralizedPlant):
            raise ParameterError(f"plant must be a GeneralizedPlant, got {type(plant).__name__}")
        objectives = tuple(objectives)
        if not objectives:
            raise ParameterError("objectives must contain at least one objective, got none")
        for o in objectives:
            if not isinstance(o, Objective):
                raise ParameterError(f"objectives must be Objective instances, got {o!r}")
        if not any(isinstance(o, ChannelObjective) for o in objectives):
            raise ParameterError("objectives need at least one channel objective (Hinf, H2, GenH2, StarNorm)")
        solver = solver.upper()
        installed = _installed_solvers()
        if solver not in SDP_SOLVERS and solver in installed:
            raise ParameterError(f"solver {solver!r} cannot solve SDPs; use one of {list(SDP_SOLVERS)}")
        if solver not in installed:
            raise ParameterError(f"solver {solver!r} is not installed; installed: {list(installed)}")
        if not eps > 0:
            raise ParameterError(f"eps must be > 0, got {eps}")
        self.plant = plant
        self.objectives = objectives
        self.solver = solver
        self.solver_options = {**DEFAULT_SOLVER_OPTIONS.get(solver, {}), **dict(solver_options or {})}
        self._user_solver_options = dict(solver_options or {})  # the Youla step has its own defaults
        self.eps = float(eps)
        self._scale = bool(scale)
        # performance normalization of the LMI plant (w and z by s, every norm by s², set in _ensure_built)
        self._perf_s, self._cost_unit = 1.0, 1.0
        # the exact path balances A alone (its robustness recovery is tuned in those coordinates);
        # the LMIs balance the system matrix [[A, B], [C, 0]] where that shrinks the entry spread by
        # > 1e3 (synth.synthesis.scaling "auto"): on A alone, near-integrator weight states (fed by
        # w, read by z) are scaled by up to 3e10 and the conic solver fails
        self.scaling: Scaling = compute_scaling(plant) if scale else identity_scaling(plant)
        Ps = self.scaling.apply(plant, drop_d22=True)
        self._Ps = Ps
        self.lmi_scaling: Scaling = compute_scaling(plant, balance="auto") if scale else identity_scaling(plant)
        self._Ps_lmi = self.lmi_scaling.apply(plant, drop_d22=True)
        self._strictly_proper = bool(strictly_proper)
        self._chan_objs = tuple(o for o in objectives if isinstance(o, ChannelObjective))
        self._chan_idx = tuple(
            (resolve_signals(o.w, Ps.w, "w"), resolve_signals(o.z, Ps.z, "z")) for o in self._chan_objs
        )
        self._weights = [o.effective_weight for o in self._chan_objs]
        self._bounds: list[float | None] = [o.bound for o in self._chan_objs]
        self._built = False
        if method == "lmi":
            self._ensure_built()
        self.setup_time = time.perf_counter() - t0

    def _ensure_built(self) -> None:
        """Build the cvxpy problem (lazily: the exact path does not need it)."""
        if self._built:
            return
        t0 = time.perf_counter()
        self._perf_s = self._performance_scale() if self._scale else 1.0
        self._build(normalize_performance(self._Ps_lmi, self._perf_s), self._strictly_proper)
        self._built = True
        self._push_params()
        self.setup_time = getattr(self, "setup_time", 0.0) + time.perf_counter() - t0

    def _performance_scale(self) -> float:
        """The factor ``s`` on ``w`` and ``z`` of the LMI plant (:func:`synth.synthesis.scaling.performance_scale`).

        The reference is the optimal H2 norm (:func:`synth.synthesis.riccati.h2_reference`, ``D11``
        ignored) of the channel from the inputs to the outputs of the minimized objectives (all
        channel objectives when none is minimized).  The LMIs are homogeneous in the norms, the
        solver's absolute tolerances, regularization and strictness margin are not: on the bench's
        high-gain random plants (H2 optima 257, 8.7e4 and 2.6e3, an LMI cost ``ν = ‖T‖₂²`` up to
        7.6e9) Clarabel failed, normalized it solves them.  1 when no reference exists.

        Pure H2 problems (the squared form) are always normalized: scaling ``w`` and ``z`` by ``s``
        rescales ``X`` and ``Y`` oppositely there and so changes their balance.  The γ-scaled form
        (H∞, mixed) is homogeneous in the Lyapunov variables (``X``, ``Y`` do not change, only the
        γ blocks), so it is normalized only when the reference lies beyond
        :data:`GAMMA_FORM_NORMALIZE_ABOVE` (measured: normalized, the order-12 random H∞ plant
        (γ* = 177) ended at 177.06 with an unstable reconstruction where the plain form gave
        176.99; the order-20 one (γ* = 1.1e5) failed plainly and solved normalized).
        """
        from synth.synthesis.riccati import h2_reference

        idx = [i for i in range(len(self._chan_objs)) if self._weights[i] > 0] or list(range(len(self._chan_objs)))
        wi = sorted({k for i in idx for k in self._chan_idx[i][0]})
        zi = sorted({k for i in idx for k in self._chan_idx[i][1]})
        ref = h2_reference(self._Ps_lmi, wi, zi)
        pure_h2 = all(isinstance(o, H2) for o in self._chan_objs)
        if ref is None or not (pure_h2 or ref > GAMMA_FORM_NORMALIZE_ABOVE or ref < 1 / GAMMA_FORM_NORMALIZE_ABOVE):
            return 1.0
        return performance_scale(ref)

    def _cost_now(self) -> float:
        """The current value of the LMI cost in the plant's units (undoing the performance normalization)."""
        return float(self._cost.value) / self._cost_unit

    # ------------------------------------------------------------------ formulation
    def _build(self, Ps: GeneralizedPlant, strictly_proper: bool) -> None:
        n, nu, ny = Ps.nx, Ps.nu, Ps.ny
        A, B1, B2, C1, C2 = Ps.A, Ps.B1, Ps.B2, Ps.C1, Ps.C2
        D11, D12, D21 = Ps.D11, Ps.D12, Ps.D21
        eps = self.eps
        # disturbance feedforward (every state reconstructible from y and u): the full-information
        # LMIs, i.e. the X rows of the SGC LMIs (whose Y → ∞ at the optimum), see _df_gain
        self._df = (None if not DISTURBANCE_FEEDFORWARD or any(isinstance(o, PoleRegion) for o in self.objectives)
                    else _df_gain(Ps))
        df = self._df is not None
        m = n if df else 2 * n  # size of the Lyapunov block 𝒳
        X = cp.Variable((n, n), symmetric=True, name="X")
        Y = None if df else cp.Variable((n, n), symmetric=True, name="Y")
        Ah = None if df else cp.Variable((n, n), name="Ahat")
        Bh = None if df else cp.Variable((n, ny), name="Bhat")
        Ch = cp.Variable((nu, n), name="Chat")
        # feedthrough: H2-type channels need D11 + D12 Dh D21 = 0
        cons: list[cp.Constraint] = []
        eq_rows = []
        eq_rhs = []
        for o in self.objectives:
            if isinstance(o, (H2, GenH2)):
                wi = list(resolve_signals(o.w, Ps.w, "w"))
                zi = list(resolve_signals(o.z, Ps.z, "z"))
                d11 = D11[np.ix_(zi, wi)]
                Kr = np.kron(D21[:, wi].T, D12[zi, :])  # vec(D12 Dh D21) = Kr vec(Dh) (column-major)
                sol, *_ = np.linalg.lstsq(Kr, -d11.flatten(order="F"), rcond=None) if Kr.size else (None,)
                res = d11.flatten(order="F") + (Kr @ sol if Kr.size else 0)
                if np.linalg.norm(res) > 1e-9 * max(1.0, np.linalg.norm(d11)):
                    bad = np.argwhere(np.abs(d11) > 0)
                    zname, wname = Ps.z[zi[bad[0][0]]], Ps.w[wi[bad[0][1]]]
                    raise SignalError(
                        f"{o.kind} channel needs zero closed-loop feedthrough, but D11 from {wname!r} to {zname!r} "
                        f"is {d11[bad[0][0], bad[0][1]]:.3g} and D12 D_K D21 cannot cancel it (rule: "
                        f"D11 + D12 D_K D21 = 0 must be solvable on the channel)"
                    )
                if np.any(d11 != 0) or np.any(Kr != 0):
                    eq_rows.append(Kr)
                    eq_rhs.append(-d11.flatten(order="F"))
        if strictly_proper:
            Dh: cp.Expression | np.ndarray = np.zeros((nu, ny))
            for Kr, rhs in zip(eq_rows, eq_rhs):
                if np.linalg.norm(rhs) > 0:
                    raise SignalError("strictly_proper=True but an H2 channel needs a nonzero D_K to cancel D11")
        elif eq_rows:
            Kall = np.vstack(eq_rows)
            rall = np.concatenate(eq_rhs)
            rank = np.linalg.matrix_rank(Kall) if Kall.size else 0
            if rank == nu * ny and np.linalg.norm(rall) == 0:
                Dh = np.zeros((nu, ny))  # the constraints pin D_K = 0: fix it structurally
            else:
                Dv = cp.Variable((nu, ny), name="Dhat")
                Dh = Dv
                cons.append(Kall @ cp.vec(Dv, order="F") == rall)
        else:
            Dh = cp.Variable((nu, ny), name="Dhat")
        self._vars = {k: v for k, v in dict(X=X, Y=Y, Ah=Ah, Bh=Bh, Ch=Ch, Dh=Dh).items() if v is not None}
        unit = self._perf_s**2  # every norm of Ps is unit × the plant's
        In = np.eye(n)
        AX = A @ X + B2 @ Ch
        if df:
            XX, AA = X, AX
        else:
            XX = cp.bmat([[X, In], [In, Y]])
            AA = cp.bmat([[AX, A + B2 @ Dh @ C2], [Ah, Y @ A + Bh @ C2]])
        He = AA + AA.T
        # every matrix inequality below is built from blocks that make it symmetric, and cvxpy's PSD
        # constraint is on the symmetric part (X + Xᵀ)/2 anyway: no explicit symmetrization (the
        # same conic data, half the compile time)
        xx_con = XX >> eps * np.eye(m)
        # an H2 / generalized-H2 channel's LMI [[𝒳, 𝒞ᵀ], [𝒞, Q]] ⪰ εI holds 𝒳 ⪰ εI as its principal block:
        # the separate coupling constraint is then redundant and left out (one PSD block of 2n fewer:
        # the unguarded n = 30 H2 solve 56 iterations instead of 78).  Only with the pole guard on (the
        # pipeline's designs, pole_guard=None, keep their conic problem to the bit, and so the regression
        # baselines: with it the 16-state truck design moved, 71 of 202 metrics) and when every channel
        # objective is H2 / GenH2 (a mixed problem's LMI start moved the Youla-refined SGC Ex. 7 design at
        # b = 9.6 from 19.065 to 19.277)
        redundant = self.pole_guard is not None and all(isinstance(o, (H2, GenH2)) for o in self._chan_objs)
        if not (DROP_REDUNDANT_COUPLING and redundant):
            cons.append(xx_con)
        self._channels: list[_Channel] = []
        cost_terms = []
        # H2 channels with the same inputs share one closed-loop Gramian, so a common Lyapunov
        # matrix is exact for them: use the unscaled form with ONE LMI [[He, BB], [BB', -I]] < 0 per
        # input set, and per channel [[XX, CC'], [CC, Q]] > 0, trace Q <= ν (ν = squared H2 norm).
        # This is done when every channel objective is H2; mixed with other norms, every channel
        # keeps the γ-scaled form of Scherer et al. (1997), whose shared matrix couples them.
        h2_groups: dict[tuple[int, ...], bool] = {}
        pure_h2 = all(isinstance(o, H2) for o in self.objectives if not isinstance(o, PoleRegion))
        for o in self.objectives:
            if isinstance(o, PoleRegion):
                if o.alpha is not None:
                    cons.append(He + 2 * o.alpha * XX << -eps * np.eye(m))
                if o.radius is not None:
                    r = o.radius
                    cons.append(cp.bmat([[-r * XX, AA.T], [AA, -r * XX]]) << -eps * np.eye(2 * m))
                if o.angle is not None:
                    s_, c_ = math.sin(o.angle), math.cos(o.angle)
                    Sk = AA - AA.T
                    cons.append(cp.bmat([[s_ * He, c_ * Sk], [-c_ * Sk, s_ * He]]) << -eps * np.eye(2 * m))
                continue
            wi = resolve_signals(o.w, Ps.w, "w")
            zi = resolve_signals(o.z, Ps.z, "z")
            wl, zl = list(wi), list(zi)
            b1, d21 = B1[:, wl], D21[:, wl]
            c1, d12, d11 = C1[zl, :], D12[zl, :], D11[np.ix_(zl, wl)]
            mw, mz = len(wl), len(zl)
            if df:
                BB = b1 + B2 @ Dh @ d21
                CC = c1 @ X + d12 @ Ch
                BB = BB if isinstance(BB, cp.Expression) else cp.Constant(BB)
            else:
                BB = cp.vstack([b1 + B2 @ Dh @ d21, Y @ b1 + Bh @ d21])
                CC = cp.hstack([c1 @ X + d12 @ Ch, c1 + d12 @ Dh @ C2])
            DD = d11 + d12 @ Dh @ d21
            if not isinstance(DD, cp.Expression):
                DD = cp.Constant(DD)
            g = cp.Variable(name=f"gamma_{o.kind}_{len(self._channels)}")
            wpar = cp.Parameter(nonneg=True, value=o.effective_weight, name=f"weight_{len(self._channels)}")
            bpar = None
            if o.bound is not None:
                bpar = cp.Parameter(pos=True, value=o.bound * unit, name=f"bound_{len(self._channels)}")
                cons.append(g <= bpar)
            ch = _Channel(o, wi, zi, g, wpar, bpar, unit=unit)
            Iw, Iz = np.eye(mw), np.eye(mz)
            if isinstance(o, Hinf):
                M = cp.bmat([[He, BB, CC.T], [BB.T, -g * Iw, DD.T], [CC, DD, -g * Iz]])
                cons.append(M << -eps * np.eye(m + mw + mz))
            elif isinstance(o, H2) and pure_h2:
                ch.squared = True
                if bpar is not None:
                    bpar.value = (o.bound * unit) ** 2
                key = tuple(wi)
                if key not in h2_groups:
                    M1 = cp.bmat([[He, BB], [BB.T, -Iw]])
                    cons.append(M1 << -eps * np.eye(m + mw))
                    h2_groups[key] = True
                Q = cp.Variable((mz, mz), symmetric=True, name=f"Q_{len(self._channels)}")
                M2 = cp.bmat([[XX, CC.T], [CC, Q]])
                cons.append(M2 >> eps * np.eye(m + mz))
                cons.append(cp.trace(Q) <= g)
                ch.extra.append(Q)
            elif isinstance(o, (H2, GenH2)):
                M1 = cp.bmat([[He, BB], [BB.T, -g * Iw]])
                cons.append(M1 << -eps * np.eye(m + mw))
                if isinstance(o, H2) or o.per_output:
                    Q = cp.Variable((mz, mz), symmetric=True, name=f"Q_{len(self._channels)}")
                    M2 = cp.bmat([[XX, CC.T], [CC, Q]])
                    cons.append(M2 >> eps * np.eye(m + mz))
                    cons.append(cp.trace(Q) <= g if isinstance(o, H2) else cp.diag(Q) <= g)
                    ch.extra.append(Q)
                else:
                    M2 = cp.bmat([[XX, CC.T], [CC, g * Iz]])
                    cons.append(M2 >> eps * np.eye(m + mz))
            elif isinstance(o, StarNorm):
                lam0 = o.lam if o.lam is not None else 1.0
                lpar = cp.Parameter(pos=True, value=lam0, name=f"lam_{len(self._channels)}")
                ch.lam = lpar
                mu = cp.Variable(nonneg=True, name=f"mu_{len(self._channels)}")
                ch.extra.append(mu)
                M1 = cp.bmat([[He + lpar * XX, BB], [BB.T, -mu * Iw]])
                cons.append(M1 << -eps * np.eye(m + mw))
                M2 = cp.bmat(
                    [
                        [lpar * XX, np.zeros((m, mw)), CC.T],
                        [np.zeros((mw, m)), (g - mu) * Iw, DD.T],
                        [CC, DD, g * Iz],
                    ]
                )
                cons.append(M2 >> eps * np.eye(m + mw + mz))
            else:  # pragma: no cover - guarded in __init__
                raise ParameterError(f"unsupported objective {o!r}")
            cost_terms.append(wpar * g)
            self._channels.append(ch)
        self._cost = cp.sum(cp.hstack(cost_terms)) if cost_terms else cp.Constant(0.0)
        self._cost_unit = unit**2 if pure_h2 else unit
        self._cons = cons
        self._prob = cp.Problem(cp.Minimize(self._cost), cons)
        # the strip-guarded re-solve (built and compiled on first use, :meth:`_strip_resolve`): the
        # strip Re s > −r, He + 2r(𝒳 − εI) ⪰ 0, REPLACES 𝒳 ⪰ εI (implied by it and the top-left block
        # He ⪯ −εI of every H∞ / H2 / GenH2 LMI), so the problem keeps the size of the first one
        self._strip_parts = ([c for c in cons if c is not xx_con], He, XX, m)
        self._prob_strip_min: cp.Problem | None = None
        self._t = cp.Variable(name="t")
        self._jmax = cp.Parameter(name="cost_max", value=1.0)
        self._guard = cp.Parameter(pos=True, name="pole_guard_radius", value=self._guard_radius(Ps))
        # the conditioning re-solves are built on first use (:meth:`_build_conditioning`): most
        # solves never need them, and building their expressions costs setup time
        self._cond_parts = (cons, X, Y, In, XX, AA, He)
        self._prob2_free = self._prob2 = self._prob2_strip = None

    def _build_conditioning(self) -> None:
        """The back-off re-solves: cost within ``(1 + backoff)·J``, maximize ``t`` (with / without guard)."""
        if self._prob2_free is not None:
            return
        cons, X, Y, In, XX, AA, He = self._cond_parts
        # conditioning re-solve: stay within (1 + backoff) of the optimum, maximize t
        # (disturbance feedforward: X ⪰ tI, the reconstruction F = Ĉ X⁻¹ inverts X alone)
        cond = X - self._t * In >> 0 if Y is None else cp.bmat([[X, self._t * In], [self._t * In, Y]]) >> 0
        cons2 = list(cons) + [self._cost <= self._jmax, cond]
        # without the guard (last resort), and with it: closed-loop poles in |s| < guard radius
        self._prob2_free = cp.Problem(cp.Maximize(self._t), cons2)
        if self.pole_guard is not None:
            disk = cp.bmat([[-self._guard * XX, AA.T], [AA, -self._guard * XX]]) << 0
            self._prob2 = cp.Problem(cp.Maximize(self._t), [*cons2, disk])
            # the strip Re s > −radius: a 2n × 2n LMI (the disk's is 4n × 4n, ~10× the solve time);
            # singular designs push poles to −∞ along the real axis, which the strip stops
            strip = He + 2 * self._guard * XX >> 0
            self._prob2_strip = cp.Problem(cp.Maximize(self._t), [*cons2, strip])
        else:
            self._prob2 = self._prob2_free
            self._prob2_strip = self._prob2_free

    @staticmethod
    def _plant_radius(Ps: GeneralizedPlant) -> float:
        A_s = Ps.A
        rad = float(np.max(np.abs(np.linalg.eigvals(A_s)))) if A_s.size else 0.0
        if rad <= 0:
            rad = float(np.linalg.norm(A_s, 2)) if A_s.size else 1.0
        return max(rad, 1e-9)

    def _guard_radius(self, Ps: GeneralizedPlant) -> float:
        return (self.pole_guard or 1.0) * self._plant_radius(Ps)

    # ------------------------------------------------------------------ parameters
    def _set_params(
        self,
        weights: Sequence[float | None] | Mapping[int, float] | None,
        bounds: Sequence[float | None] | Mapping[int, float] | None,
        lams: Sequence[float | None] | Mapping[int, float] | None,
    ) -> None:
        nch = len(self._chan_objs)

        def items(arg: Any, name: str) -> list[tuple[int, float]]:
            if arg is None:
                return []
            if isinstance(arg, Mapping):
                pairs = list(arg.items())
            else:
                arg = list(arg)
                if len(arg) != nch:
                    raise ParameterError(f"{name} must have one entry per channel objective ({nch}), got {len(arg)}")
                pairs = [(i, v) for i, v in enumerate(arg) if v is not None]
            for i, _ in pairs:
                if not 0 <= i < nch:
                    raise ParameterError(f"{name} index {i} is out of range for {nch} channel objectives")
            return [(int(i), float(v)) for i, v in pairs]

        wts = [o.effective_weight for o in self._chan_objs]
        bds: list[float | None] = [o.bound for o in self._chan_objs]
        lms: dict[int, float] = {}
        for i, v in items(weights, "weights"):
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"weights[{i}] must be finite and >= 0, got {v}")
            wts[i] = v
        for i, v in items(bounds, "bounds"):
            o = self._chan_objs[i]
            if o.bound is None:
                raise ParameterError(
                    f"bounds[{i}]: objective {o.kind} was built without a bound; give it bound= at construction"
                )
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"bounds[{i}] must be finite and > 0, got {v}")
            bds[i] = v
        for i, v in items(lams, "lams"):
            o = self._chan_objs[i]
            if not isinstance(o, StarNorm):
                raise ParameterError(f"lams[{i}]: objective {o.kind} is not a StarNorm")
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"lams[{i}] must be finite and > 0, got {v}")
            lms[i] = v
        self._weights, self._bounds, self._lams = wts, bds, lms
        if self._built:
            self._push_params()

    def _push_params(self) -> None:
        for i, ch in enumerate(self._channels):
            ch.weight.value = self._weights[i]
            if ch.bound is not None:
                ch.set_bound(self._bounds[i])
            if ch.lam is not None and i in getattr(self, "_lams", {}):
                ch.lam.value = self._lams[i]

    @property
    def channel_objectives(self) -> tuple[ChannelObjective, ...]:
        """The channel objectives, in the order of the ``weights``/``bounds``/``lams`` arguments."""
        return self._chan_objs

    # ------------------------------------------------------------------ solving
    def _solve(self, prob: cp.Problem, stats: dict[str, Any], options: Mapping[str, Any] | None = None) -> str:
        import warnings

        t0 = time.perf_counter()
        events = stats.setdefault("events", [])
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                prob.solve(solver=self.solver, **(self.solver_options if options is None else options))
        except cp.error.SolverError as exc:
            stats["time"] += time.perf_counter() - t0
            events.append(f"{self.solver}: solver error ({str(exc).splitlines()[0] if str(exc) else 'no message'})")
            raise SolverError(f"solver {self.solver} failed: {exc}", status="solver_error") from exc
        stats["time"] += time.perf_counter() - t0
        stats["solves"] += 1
        it = getattr(prob.solver_stats, "num_iters", None)
        stats["iters"] += int(it or 0)
        for w in caught:
            events.append(f"{self.solver} warning: {w.message}")
        mapped = solver_status(str(prob.status))
        if mapped != "optimal":
            events.append(f"{self.solver}: status {prob.status} ({mapped})")
        return {"optimal": "optimal", "optimal_inaccurate": "optimal_inaccurate",
                "infeasible": "infeasible"}.get(mapped, str(prob.status))

    def _bounded_names(self) -> list[str]:
        return [
            f"{ch.obj.kind}(w={list(self._Ps.w[i] for i in ch.wi)}, z={list(self._Ps.z[i] for i in ch.zi)}, "
            f"bound={ch.obj.bound if ch.obj.bound is not None else float('nan'):.6g})"
            for ch in self._channels
            if ch.bound is not None
        ] + [repr(o) for o in self.objectives if isinstance(o, PoleRegion)]

    def _raise_status(self, status: str) -> None:
        if status in _INFEASIBLE:
            names = self._bounded_names()
            raise InfeasibleError(
                "the LMI problem is infeasible"
                + (f": no controller meets the bounds of {', '.join(names)}" if names else
                   " (is the plant stabilizable and detectable from u and y?)"),
                objectives=names,
            )
        raise SolverError(f"solver {self.solver} returned status {status!r}", status=status)

    def _search_lams(self, stats: dict[str, Any]) -> None:
        free = [ch for ch in self._channels if ch.lam is not None and ch.obj.lam is None]
        if not free:
            return
        Ap = self._Ps.A
        rho = max(float(np.max(np.abs(np.linalg.eigvals(Ap)))) if Ap.size else 1.0, 1e-6)
        lo, hi = math.log(1e-4 * rho), math.log(2.0 * rho)

        def crit() -> float:
            try:
                status = self._solve(self._prob, stats)
            except SolverError:
                return math.inf
            if status not in _OK:
                return math.inf
            J = float(self._prob.value)
            return J if J > 1e-12 else float(sum(c.norm_value() for c in free))

        for ch in free:  # one coordinate pass, each λ in turn
            def f(g: float) -> float:
                ch.lam.value = math.exp(g)
                return crit()

            grid = np.linspace(lo, hi, 7)
            vals = [f(g) for g in grid]
            k = int(np.argmin(vals))
            if not math.isfinite(vals[k]):
                ch.lam.value = math.exp(grid[len(grid) // 2])
                continue
            a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
            best_g, best_v = grid[k], vals[k]
            phi = (math.sqrt(5) - 1) / 2
            x1, x2 = b - phi * (b - a), a + phi * (b - a)
            f1, f2 = f(x1), f(x2)
            for _ in range(8):
                if f1 <= f2:
                    b, x2, f2 = x2, x1, f1
                    x1 = b - phi * (b - a)
                    f1 = f(x1)
                else:
                    a, x1, f1 = x1, x2, f2
                    x2 = a + phi * (b - a)
                    f2 = f(x2)
            for g, v in ((x1, f1), (x2, f2)):
                if v < best_v:
                    best_g, best_v = g, v
            ch.lam.value = math.exp(best_g)

    def solve(
        self,
        weights: Sequence[float | None] | Mapping[int, float] | None = None,
        bounds: Sequence[float | None] | Mapping[int, float] | None = None,
        lams: Sequence[float | None] | Mapping[int, float] | None = None,
        *,
        backoff: float = 0.01,
        check: bool = True,
        rtol: float = 2e-3,
        recovery: float = 0.0,
        recovery_pole: float | None = None,
        refine: bool | str = "auto",
        refine_max_order: int | None = None,
    ) -> SynthesisResult:
        """Solve with the given parameters, reconstruct, verify.

        Parameters
        ----------
        weights, bounds, lams : sequence (one entry per channel objective, None = keep) or mapping index→value
            Overrides of the objectives' weights, bounds and *-norm λ for this solve.
        backoff : float
            Relative back-off from the optimal cost in the conditioning re-solve of the LMIs and
            budget of the strip-first solve over its lower bound (:meth:`_strip_first`; 0 disables
            both).  The exact path needs no conditioning re-solve and ignores it.
        recovery : float
            Exact H2 path only: relative cost budget for robustness recovery at the plant input
            (fictitious input noise ``q² B2 B2ᵀ`` in the filter Riccati equation, Doyle–Stein): the
            smallest ``q`` of a geometric grid that brings the input sensitivity peak to ≤
            :data:`INPUT_SENSITIVITY_MAX`, with the cost within ``(1 + recovery)`` of the optimum
            (see :meth:`_recover`).  0 (default) returns the H2 optimum.
        recovery_pole : float, optional
            Exact H2 path with ``recovery > 0``: the controller's fastest pole (rad/s) the recovery
            also aims at, by inflating the measurement noise the filter sees (×2, 4, 8, 16), within
            the same cost budget.
        check : bool
            Raise :class:`VerificationError` if a verified value exceeds its bound.
        rtol : float
            Relative tolerance of the verification.
        refine : bool or "auto"
            Refine the LMI controller by convex Youla steps (:func:`synth.synthesis.youla.youla_refine`),
            in which every objective has its own certificate, so each claimed bound is its value on
            the loop (solver tolerance).  ``"auto"`` (default): for mixed problems (H2 / GenH2 / H∞
            channels that are not all H2; no *-norm, no pole region) that took the LMI path.  The
            refined controller is kept when it verifies and its verified cost is below the LMI
            controller's; its order is ``2 n + n + ny·YOULA_POLES`` per step (``Diagnostics.controller_order``).
        refine_max_order : int, optional
            No Youla step whose controller would exceed this order (None: at most two steps).

        Returns
        -------
        SynthesisResult

        Raises
        ------
        InfeasibleError, SolverError, VerificationError
        """
        if refine not in (True, False, "auto"):
            raise ParameterError(f"refine must be True, False or 'auto', got {refine!r}")
        want = self._refinable(refine)  # refine=True refuses unsupported objectives before any solve
        small = self.plant.nx <= YOULA_LMI_START_MAX_STATES
        self._exact_start = None
        kw = dict(backoff=backoff, check=check, rtol=rtol, recovery=recovery, recovery_pole=recovery_pole)
        res = self._solve_lmi_or_exact(weights, bounds, lams, skip_lmi=want and not small, **kw)
        if res is not None and (res.diagnostics.method != "lmi" or not want):
            return replace(res, diagnostics=replace(res.diagnostics, controller_order=int(res.controller.nstates)))
        # mixed problem: convex Youla steps from the exact H2 controller of the minimized objective
        # (its bounds active) and from the LMI controller; the better verified cost is kept
        cands = []
        if self._exact_start is not None:
            cands.append(self._refine(self._exact_start, check, rtol, refine_max_order))
        if res is None and not (cands and cands[0].diagnostics.method.endswith("+youla")):
            res = self._solve_lmi_or_exact(weights, bounds, lams, skip_lmi=False, **kw)
        if res is not None:
            cands.append(self._refine(res, check, rtol, refine_max_order))
        ok = [c for c in cands if c.verification.all_ok]
        best = min(ok or cands, key=lambda c: sum(r.weight * r.verified for r in self._channel_results(c)))
        if res is not None and best.diagnostics.optimum != res.diagnostics.optimum:
            best = replace(best, diagnostics=replace(best.diagnostics, optimum=res.diagnostics.optimum))
        if len(cands) > 1:
            costs = ", ".join(f"{c.diagnostics.method} {sum(r.weight * r.verified for r in self._channel_results(c)):.6g}"
                              + ("" if c.verification.all_ok else " (bounds not met)") for c in cands)
            best = replace(best, diagnostics=replace(best.diagnostics, events=best.diagnostics.events + (
                f"mixed problem: verified costs {costs}; kept {best.diagnostics.method}",)))
        if check and not best.verification.all_ok:
            raise VerificationError("verification failed: " + "; ".join(best.verification.messages or
                                                                        ("closed loop unstable",)) + "\n" + best.table())
        return best

    def _refinable(self, refine: bool | str) -> bool:
        if refine is False or self.method == "riccati":
            return False
        kinds = {type(o) for o in self.objectives}
        supported = kinds <= {H2, GenH2, Hinf}
        if refine is True:
            if not supported:
                raise ParameterError("refine=True needs H2, GenH2 and Hinf objectives only (rule: the Youla step "
                                     f"has no *-norm or pole-region certificate), got {sorted(k.__name__ for k in kinds)}")
            return True
        return supported and kinds != {H2} and len(self._chan_objs) > 1

    def _refine(self, res: SynthesisResult, check: bool, rtol: float, max_order: int | None) -> SynthesisResult:
        """Convex Youla steps around the verified LMI controller; kept when better (verified cost)."""
        from synth.synthesis.youla import YOULA_BOUND_MARGIN, youla_refine

        P = self.plant
        events = list(res.diagnostics.events)
        lmi_cost = sum(r.weight * r.verified for r in self._channel_results(res))
        start_ok = res.verification.all_ok  # the exact H2 start breaks a bound: any verified step is better
        bounds = [None if b is None else b * (1 - YOULA_BOUND_MARGIN) for b in self._bounds]
        yr = youla_refine(P, self._chan_objs, res.controller, weights=self._weights, bounds=bounds,
                          max_order=max_order, solver=self.solver, solver_options=self._user_solver_options)
        d0 = res.diagnostics
        events += [f"[{d0.method} start] {e}" for e in yr.events]
        keep_lmi = replace(res, diagnostics=replace(res.diagnostics, events=tuple(events),
                                                    controller_order=int(res.controller.nstates)))
        if not yr.accepted:
            return keep_lmi
        K = yr.controller
        results = []
        claims = iter(yr.claimed)
        chans = iter(range(len(self._chan_objs)))
        for o, r in zip(self.objectives, res.objectives):
            i = next(chans)
            results.append(replace(r, bound=float(next(claims)), verified=math.nan, ok=False,
                                   required=self._bounds[i]))
        ver = verify(P, K, results, rtol=rtol)
        results = [replace(r, verified=v, ok=ok) for r, v, ok in zip(results, ver.values, ver.ok)]
        cost = sum(r.weight * r.verified for r in results)
        if not ver.all_ok or (start_ok and not cost < lmi_cost):
            events.append(f"Youla refinement discarded: verified cost {cost:.6g} vs {lmi_cost:.6g} of the start "
                          f"controller" + ("" if ver.all_ok else "; " + "; ".join(ver.messages)))
            return replace(keep_lmi, diagnostics=replace(keep_lmi.diagnostics, events=tuple(events)))
        events.append(f"Youla refinement of the {d0.method} controller kept: verified cost {lmi_cost:.6g} -> {cost:.6g}, controller order "
                      f"{res.controller.nstates} -> {K.nstates}")
        d = res.diagnostics
        steps = yr.steps
        diag = replace(
            d, solve_time=d.solve_time + sum(st.solve_time for st in steps),
            setup_time=d.setup_time + sum(st.setup_time for st in steps), solves=d.solves + len(steps),
            controller_fastest_pole=self._fastest(K), loop_spectral_abscissa=ver.spectral_abscissa,
            cond_X=math.nan, cond_Y=math.nan, cond_I_XY=math.nan, t=math.nan,
            method=f"{d.method}+youla", events=tuple(events), controller_order=int(K.nstates))
        out = SynthesisResult(K, P.lft(K), tuple(results), res.status, float(sum(w * c for w, c in
                              zip(self._weights, yr.claimed))), diag, ver)
        return out

    def _solve_lmi_or_exact(self, weights, bounds, lams, *, backoff: float, check: bool, rtol: float,
                            recovery: float, recovery_pole: float | None,
                            skip_lmi: bool = False) -> SynthesisResult | None:
        """The exact path where it applies, else the LMIs (see :meth:`solve`).

        With ``skip_lmi``, None instead of the LMIs when the exact H2 controller of the minimized
        objective is available as a Youla start (``self._exact_start``).
        """
        if not (math.isfinite(backoff) and backoff >= 0):
            raise ParameterError(f"backoff must be finite and >= 0, got {backoff}")
        if not (math.isfinite(recovery) and 0 <= recovery < 1):
            raise ParameterError(f"recovery must be finite and in [0, 1), got {recovery}")
        self._recovery = float(recovery)
        if recovery_pole is not None and not (math.isfinite(recovery_pole) and recovery_pole > 0):
            raise ParameterError(f"recovery_pole must be None or finite and > 0 (rad/s), got {recovery_pole}")
        self._recovery_pole = recovery_pole
        self._set_params(weights, bounds, lams)
        stats: dict[str, Any] = {"time": 0.0, "solves": 0, "iters": 0, "events": []}
        if self.method != "lmi":
            res = self._solve_exact(stats, check, rtol)
            if res is not None:
                return res
            if skip_lmi and self._exact_start is not None:
                return None
        self._ensure_built()
        self._strip_cache = None
        if backoff > 0:
            # one strip-guarded solve, certified against a lower bound of the optimum, where the
            # problem is one H∞ channel or one H2 problem; else (or when it is refused) the path below
            res = self._strip_first(stats, backoff, rtol)
            if res is not None:
                return res
        self._search_lams(stats)
        try:
            status = self._solve(self._prob, stats)
        except SolverError as exc:
            self._diagnose(str(exc), stats)
            raise
        if status not in _OK:
            self._diagnose(status, stats)
            self._raise_status(status)
        J = float(self._prob.value) / self._cost_unit
        final_status = _OK[status]
        if final_status == "optimal_inaccurate":
            self._note_slow_fixed_modes(stats)
        stats["guard"] = False
        stats["backoff"] = backoff
        if backoff > 0:
            # the conditioning re-solve only where the first reconstruction needs it: I − XY ill
            # conditioned, closed-loop poles beyond the pole guard, or a loop that fails verification
            first = self._first_if_well_conditioned(J, final_status, stats, rtol)
            if first is not None:
                return first
            guarded = self._strip_resolve(J, final_status, stats, backoff, rtol)
            if guarded is not None:
                return guarded
            # conditioning re-solve: back off, keep the poles in the guard disk, maximize t; if that
            # is infeasible back off further, then drop the guard, then keep the first solution
            self._build_conditioning()
            attempts = [(backoff * f, self._prob2, self.pole_guard is not None) for f in (1, 3, 10)]
            attempts.append((backoff, self._prob2_free, False))
            if self.pole_guard is not None:
                # the guard disk (a 4n × 4n LMI) costs ~10 times the H∞ LMI in an interior-point
                # solver: first the re-solve with the cheap strip Re s > −radius, kept when its poles
                # are inside the disk (measured on a 12-state H∞ plant: 1.1 s against 9 s)
                attempts.insert(0, (backoff, self._prob2_strip, "check"))
            done = False
            for bo, prob, guarded in attempts:
                self._jmax.value = (J + bo * abs(J)) * self._cost_unit + 1e-9
                try:
                    status2 = self._solve(prob, stats)
                except SolverError:
                    status2 = "solver_error"
                if status2 in _OK and guarded == "check":
                    fastest = self._loop_fastest_pole()
                    if not fastest <= self._guard_radius(self._Ps_lmi):
                        stats["events"].append(f"strip-guarded re-solve: closed-loop pole at |s| = {fastest:.4g} beyond "
                                               f"the pole guard {self._guard_radius(self._Ps_lmi):.4g}; guarded re-solve")
                        continue
                    guarded = True
                if status2 in _OK:
                    final_status = _OK[status2] if status2 != "optimal" else final_status
                    stats["guard"], stats["backoff"] = guarded, bo
                    done = True
                    break
            if not done:
                self._t.value = None
                stats["backoff"] = 0.0
                status = self._solve(self._prob, stats)
                if status not in _OK:
                    self._raise_status(status)
                final_status = _OK[status]
        return self._finish(J, final_status, stats, check, rtol)

    def _note_slow_fixed_modes(self, stats: dict[str, Any]) -> None:
        """Record (event) the fixed modes within 1e-4·ρ(A) of the imaginary axis after an inaccurate solve.

        S&P Ex. 2.11 design 2 (double weight pole at −1e-3, unobservable from y): the Lyapunov
        certificate of a slow, nearly defective fixed mode needs entries ~1/|λ|^k apart, beyond the
        solver's accuracy; the LMI ends ``optimal_inaccurate`` at γ ≈ 900 (verified 633) where the
        exact optimum is 2.21.
        """
        from synth.synthesis.riccati import check_assumptions

        Ps = self._Ps
        rho = self._plant_radius(Ps)
        slow = [m for m in check_assumptions(Ps).fixed_modes if abs(m.real) < 1e-4 * rho]
        if slow:
            stats["events"].append(
                "inaccurate LMI solve on a plant with fixed mode(s) "
                + ", ".join(f"{m.real:.4g}{m.imag:+.4g}j" for m in slow)
                + f" within 1e-4·ρ(A) = {1e-4 * rho:.3g} of the imaginary axis (no controller moves them): their "
                "Lyapunov certificate is nearly singular, so the LMI optimum may lie far above the exact one "
                "(method='auto' takes the exact Riccati path for a single H2 / H∞ objective)")

    def _strip_resolve(self, J: float, status: str, stats: dict[str, Any], backoff: float,
                       rtol: float) -> SynthesisResult | None:
        """The strip-guarded re-solve (minimum cost, closed-loop poles in ``Re s > −r``), or None.

        The strip LMI ``He + 2r(𝒳 − εI) ⪰ 0`` (r the pole-guard radius) replaces ``𝒳 ⪰ εI``, which
        it implies with the channel LMIs, so the problem has the blocks of the first one; it
        minimizes the same cost and is stopped at the relative gap :data:`STRIP_RESOLVE_GAP`.  Kept when its cost is
        within ``(1 + backoff)·J`` of the first (unguarded, full-accuracy) optimum ``J``, its
        closed-loop poles lie in the guard disk ``|s| ≤ r``, ``I − XY`` is well conditioned and the
        loop verifies; ``Diagnostics.backoff`` is then its actual relative cost ``J_g/J − 1``.
        Applies when every channel objective is H∞, H2 or generalized H2 (their LMIs hold
        ``He ⪯ −εI``) and the pole guard is on.
        """
        if self.pole_guard is None or not all(isinstance(o, (Hinf, H2, GenH2)) for o in self._chan_objs):
            return None
        events = stats["events"]
        Ps = self._Ps_lmi
        r = self._guard_radius(Ps)
        prob = self._strip_problem()
        cache = getattr(self, "_strip_cache", None)
        if cache is not None:
            # the strip-first solve of this call (same parameters, refused against its lower bound)
            status2 = cache[0]
            for var, val in cache[1]:
                var.value = val
            events.append("strip-guarded re-solve: the strip-first solution reused (no second solve)")
        else:
            # a fresh solver (cvxpy would update the one of a capped strip-first solve in place; on the
            # MIT plant that moved the result across the back-off budget, +1.02 % instead of +0.99 %)
            opts = {**self.solver_options, **gap_settings(self.solver, STRIP_RESOLVE_GAP,
                                                          max(abs(J) * self._cost_unit, 1e-12)),
                    **self._user_solver_options, "warm_start": False}
            try:
                status2 = self._solve(prob, stats, options=opts)
            except SolverError:
                status2 = "solver_error"
        if status2 not in _OK:
            events.append(f"strip-guarded re-solve: status {status2}; conditioning re-solves")
            return None
        Jg = self._cost_now()
        budget = J + backoff * abs(J) + 1e-9
        if not Jg <= budget:
            events.append(f"strip-guarded re-solve: cost {Jg:.6g} beyond (1 + {backoff:g})·{J:.6g} (the guard "
                          "costs more than the back-off); conditioning re-solves")
            return None
        fastest = self._loop_fastest_pole()
        if not fastest <= r:
            events.append(f"strip-guarded re-solve: closed-loop pole at |s| = {fastest:.4g} beyond the pole guard "
                          f"{r:.4g}; conditioning re-solves")
            return None
        _, info = self._controller_scaled()
        if not info["cond_I_XY"] <= COND_I_XY_MAX:
            events.append(f"strip-guarded re-solve: cond(I - XY) = {info['cond_I_XY']:.3g}; conditioning re-solves")
            return None
        self._t.value = None
        stats["guard"], stats["backoff"] = True, max(Jg / J - 1.0, 0.0) if J > 0 else 0.0
        res = self._finish(J, _OK[status2] if status2 != "optimal" else status, stats, False, rtol)
        if not res.verification.all_ok:
            events.append("strip-guarded re-solve failed verification; conditioning re-solves")
            return None
        res = replace(res, diagnostics=replace(res.diagnostics, events=res.diagnostics.events + (
            f"strip-guarded re-solve (strip in place of X-Y coupling, gap {STRIP_RESOLVE_GAP:g}) kept: cost "
            f"{Jg / J - 1:+.3%} over the optimum (budget {backoff:g}), fastest closed-loop pole {fastest:.4g} "
            f"<= {r:.4g}, cond(I - XY) = {info['cond_I_XY']:.3g}",)))
        return res

    def _strip_problem(self) -> cp.Problem:
        """The strip-guarded problem (minimum cost, ``He + 2r(𝒳 − εI) ⪰ 0`` in place of ``𝒳 ⪰ εI``)."""
        self._guard.value = self._guard_radius(self._Ps_lmi)
        if self._prob_strip_min is None:
            others, He, XX, n = self._strip_parts  # n: the size of 𝒳
            strip = He + 2 * self._guard * (XX - self.eps * np.eye(n)) >> 0
            self._prob_strip_min = cp.Problem(cp.Minimize(self._cost), [*others, strip])
        return self._prob_strip_min

    def _lower_bound_kind(self) -> tuple[str | None, str]:
        """Which exact lower bound of the LMI optimum applies: ``("hinf" | "h2", "")`` or ``(None, why)``.

        ``"hinf"``: the only channel objective is one H∞ channel (its LMI is exact: optimum ``w·γ*``);
        ``"h2"``: every channel objective is H2 and the minimized ones share their inputs (the pure-H2
        LMI, one Gramian per input set, is exact: optimum ``Σ wᵢ‖Tᵢ‖₂²``, the Riccati H2 optimum).
        Bounds only raise the optimum, so the bound stays a lower bound with them.
        """
        if self.pole_guard is None:
            return None, "no pole guard"
        if any(isinstance(o, PoleRegion) for o in self.objectives):
            return None, "pole regions"
        objs, W = self._chan_objs, self._weights
        weighted = [i for i in range(len(objs)) if W[i] > 0]
        if not weighted:
            return None, "no objective is minimized"
        if len(objs) == 1 and isinstance(objs[0], Hinf):
            return "hinf", ""
        if all(isinstance(o, H2) for o in objs) and len({tuple(self._chan_idx[i][0]) for i in weighted}) == 1:
            return "h2", ""
        return None, "not one H∞ channel nor one H2 problem (no exact lower bound of the LMI optimum)"

    def _strip_first(self, stats: dict[str, Any], backoff: float, rtol: float) -> SynthesisResult | None:
        """One strip-guarded solve, accepted against a lower bound ``L`` of the LMI optimum, or None.

        Where the problem is one H∞ channel or one H2 problem (:meth:`_lower_bound_kind`), the
        strip-guarded problem of :meth:`_strip_resolve` is solved FIRST (H∞: relative gap
        :data:`STRIP_RESOLVE_GAP`; H2: full tolerances) and kept, with no other conic solve, when its cost
        ``J_g ≤ (1 + backoff)·L``, its closed-loop poles lie in the guard disk, ``cond(I − XY) ≤``
        :data:`COND_I_XY_MAX` and the loop verifies.  ``L`` needs no LMI solve:

        - H2 (plants of at most :data:`STRIP_FIRST_H2_MAX_STATES` states): the Riccati optimum
          ``Σ wᵢ‖Tᵢ‖₂²`` (:func:`synth.synthesis.riccati.h2_exact`) times
          ``1 −`` :data:`H2_LOWER_BOUND_RTOL`;
        - H∞ (standard assumptions regular): ``w·γ_t`` with ``γ_t = J_g / (w (1 + δ))``, ``δ = backoff``
          (or ``backoff/10`` when that fails too), where the Riccati γ-test
          (:func:`synth.synthesis.riccati.hinf_gamma_test`) fails, so ``γ_t ≤ γ*``; the test must
          also pass just above the verified norm of the strip loop (a level some controller
          achieves), else it is not trusted on this plant.

        ``Diagnostics.optimum`` is then ``L`` and ``backoff`` is ``J_g/L − 1`` (an upper bound on the
        actual back-off).  When refused, the solution is kept for :meth:`_strip_resolve` of the
        path that follows (no second strip solve); every refusal is recorded in the events.
        """
        from synth.synthesis.riccati import NotExact, check_assumptions, h2_exact, hinf_gamma_test

        events = stats["events"]
        kind, why = self._lower_bound_kind()
        if kind is None:
            events.append(f"strip-first not taken: {why}")
            return None
        Ps = self._Ps
        W = self._weights
        L = math.nan
        if kind == "h2" and Ps.nx > STRIP_FIRST_H2_MAX_STATES:
            events.append(f"strip-first not taken: H2 on {Ps.nx} > STRIP_FIRST_H2_MAX_STATES = "
                          f"{STRIP_FIRST_H2_MAX_STATES} states (its capped solve was refused on every such plant "
                          "measured; the unguarded solve comes first)")
            return None
        if kind == "h2":
            weighted = [i for i in range(len(self._chan_objs)) if W[i] > 0]
            try:
                sol = h2_exact(Ps, self._chan_idx[weighted[0]][0], [(self._chan_idx[i][1], W[i]) for i in weighted])
            except NotExact as exc:
                events.append(f"strip-first not taken: no exact H2 lower bound ({exc})")
                return None
            L = sol.optimum * (1 - H2_LOWER_BOUND_RTOL)
            if not (math.isfinite(L) and L > 0):
                events.append(f"strip-first not taken: exact H2 optimum {sol.optimum:.6g}")
                return None
        if kind == "hinf":
            # the γ-test needs the standard assumptions: decided before the solve, which is then not
            # spent on a plant where the strip solution could not be accepted
            asm = check_assumptions(Ps, *self._chan_idx[0])
            if not asm.regular:
                events.append("strip-first not taken: no H∞ lower bound, the standard assumptions fail ("
                              + "; ".join(asm.messages) + ")")
                return None
        prob = self._strip_problem()
        # H∞ at the relative gap of the strip re-solve (L is known only after the solve: the absolute
        # gap never stops it first); H2 at the full tolerances: stopped at the gap, the pure-H2 LMI's
        # bound undershot the verified norm (by 1e-6 to 7e-5 relative on seeded plants of order 2-6)
        # an iteration cap: the accepted solves took 13-24 iterations; on the high-gain random plants
        # (n = 20, 30) where Clarabel fails, a strip solve capped at 50 ran 17-70 s before the
        # failing unguarded one (2.7-28 s; a capped solve that stops early is still checked)
        cap = _iteration_limit(self.solver, STRIP_FIRST_MAX_ITER)
        opts = {**self.solver_options, **cap, **self._user_solver_options} if kind == "h2" else {
            **self.solver_options, **gap_settings(self.solver, STRIP_RESOLVE_GAP, 1e-12), **cap,
            **self._user_solver_options}
        try:
            status = self._solve(prob, stats, options=opts)
        except SolverError:
            events.append("strip-first: solver error; the unguarded solve follows")
            return None
        if status not in _OK:
            events.append(f"strip-first: status {status}; the unguarded solve follows")
            return None
        if status == "optimal":  # (a solve stopped at the iteration cap is not reused)
            self._strip_cache = (status, [(v, v.value) for v in prob.variables()])
        Jg = self._cost_now()
        r = self._guard_radius(self._Ps_lmi)

        def refuse(msg: str) -> None:
            events.append(f"strip-first refused: {msg}; the unguarded solve follows")

        if kind == "h2" and not Jg <= (1 + backoff) * L:
            return refuse(f"cost {Jg:.6g} > (1 + {backoff:g})·{L:.6g} (exact H2 lower bound)")
        fastest = self._loop_fastest_pole()
        if not fastest <= r:
            return refuse(f"closed-loop pole at |s| = {fastest:.4g} beyond the pole guard {r:.4g}")
        try:
            _, info = self._controller_scaled()
        except np.linalg.LinAlgError:
            return refuse("reconstruction singular")
        if not info["cond_I_XY"] <= COND_I_XY_MAX:
            return refuse(f"cond(I - XY) = {info['cond_I_XY']:.3g}")
        if kind == "hinf":
            w = W[0]
            wi, zi = self._chan_idx[0]
            # the test on the LMI plant (system-balanced where that shrinks the entry spread): on the
            # A-balanced one (weight states scaled by up to 1e10) it was inconclusive on S&P Ex. 3.8,
            # the MIT and DC-servo plants (Hamiltonian norms 1e9 … 5e21)
            Pt = self._Ps_lmi
            # the acceptance needs γ* ≥ J_g / (w (1 + backoff)); a second test at a tenth of the
            # back-off tightens the reported L
            test = hinf_gamma_test(Pt, wi, zi, Jg / (w * (1 + backoff)), check=False)
            if test.admissible is not False:
                return refuse(f"no H∞ lower bound within the back-off: the Riccati γ-test at γ = {test.gamma:.6g} "
                              f"gives {test.admissible} ({test.reason})")
            tight = hinf_gamma_test(Pt, wi, zi, Jg / (w * (1 + 0.1 * backoff)), check=False)
            test = tight if tight.admissible is False else test
            L = w * test.gamma
            why = f"Riccati γ-test fails at γ = {test.gamma:.6g}: {test.reason}"
        else:
            why = f"exact H2 optimum (Riccati) {sol.optimum:.6g}"
        self._t.value = None
        stats["guard"], stats["backoff"] = True, max(Jg / L - 1.0, 0.0)
        res = self._finish(L, _OK[status], stats, False, rtol)
        if not res.verification.all_ok:
            return refuse("verification failed: " + "; ".join(res.verification.messages or ("closed loop unstable",)))
        if kind == "hinf":
            v = float(res.verification.values[0])  # the only objective
            chk = hinf_gamma_test(Pt, wi, zi, v * (1 + HINF_TEST_CHECK_REL), check=False)
            if chk.admissible is not True:
                return refuse(f"the Riccati γ-test is not trusted on this plant: at γ = {chk.gamma:.6g}, above the "
                              f"verified norm {v:.6g} of the strip loop, it gives {chk.admissible} ({chk.reason})")
        res = replace(res, diagnostics=replace(res.diagnostics, events=res.diagnostics.events + (
            f"strip-first accepted (one strip-guarded solve, "
            f"{'full tolerances' if kind == 'h2' else f'gap {STRIP_RESOLVE_GAP:g}'}): cost {Jg:.6g} <= "
            f"(1 + {backoff:g})·L, L = {L:.6g} a lower bound of the LMI optimum ({why}); cost/L - 1 = "
            f"{Jg / L - 1:+.3%}, fastest closed-loop pole {fastest:.4g} <= {r:.4g}, cond(I - XY) = "
            f"{info['cond_I_XY']:.3g}",)))
        self._strip_cache = None
        return res

    def _loop_fastest_pole(self) -> float:
        """Largest |s| of the design loop's poles for the current solution (inf if unstable or singular)."""
        try:
            Ks, _ = self._controller_scaled()
        except np.linalg.LinAlgError:
            return math.inf
        Ps = self._Ps_lmi
        Kd = control.ss(Ks.A, Ks.B, Ks.C, Ks.D, inputs=list(Ps.y), outputs=list(Ps.u))
        poles = np.linalg.eigvals(np.asarray(Ps.lft(Kd).A)) if Ps.nx + Ks.nstates else np.zeros(1)
        if np.max(poles.real) >= 0 or not np.all(np.isfinite(poles)):
            return math.inf
        return float(np.max(np.abs(poles)))

    def _first_if_well_conditioned(self, J: float, status: str, stats: dict[str, Any],
                                   rtol: float) -> SynthesisResult | None:
        """The first (optimal) solution when its reconstruction needs no conditioning re-solve, else None.

        Kept when ``cond(I − XY) ≤`` :data:`COND_I_XY_MAX`, the closed-loop poles of the design
        plant lie in the pole-guard disk (if a guard is set) and the loop verifies (stable, every
        value within ``rtol`` of its bound); ``Diagnostics.backoff`` is then 0.
        """
        events = stats["events"]
        try:
            Ks, info = self._controller_scaled()
        except np.linalg.LinAlgError:
            events.append("first solution: reconstruction singular; conditioning re-solve")
            return None
        if not info["cond_I_XY"] <= COND_I_XY_MAX:
            events.append(f"first solution: cond(I - XY) = {info['cond_I_XY']:.3g} > {COND_I_XY_MAX:.0e}; "
                          "conditioning re-solve")
            return None
        Ps = self._Ps_lmi
        Kd = control.ss(Ks.A, Ks.B, Ks.C, Ks.D, inputs=list(Ps.y), outputs=list(Ps.u))
        poles = np.linalg.eigvals(np.asarray(Ps.lft(Kd).A)) if Ps.nx + Ks.nstates else np.zeros(0)
        if poles.size and np.max(poles.real) >= 0:
            events.append("first solution: reconstructed loop unstable; conditioning re-solve")
            return None
        radius = (self.pole_guard or DEFAULT_POLE_GUARD) * self._plant_radius(Ps)
        if poles.size and np.max(np.abs(poles)) > radius:
            events.append(f"first solution: closed-loop pole at |s| = {np.max(np.abs(poles)):.4g} beyond "
                          f"{self.pole_guard or DEFAULT_POLE_GUARD:g}·ρ(A) = {radius:.4g}; conditioning re-solve")
            return None
        stats["backoff"] = 0.0
        self._t.value = None
        res = self._finish(J, status, stats, False, rtol)
        if not res.verification.all_ok:
            events.append("first solution failed verification; conditioning re-solve")
            return None
        # (the result's events were copied in _finish: the reason goes into them too, not only into stats)
        kept = f"first solution kept (cond(I - XY) = {info['cond_I_XY']:.3g}): no back-off needed"
        events.append(kept)
        return replace(res, diagnostics=replace(res.diagnostics, events=res.diagnostics.events + (kept,)))

    # ------------------------------------------------------------------ exact path
    def _solve_exact(self, stats: dict[str, Any], check: bool, rtol: float) -> SynthesisResult | None:
        """The Riccati solution when the problem is one H2 or one H∞ problem (None: not applicable).

        The minimized objectives must be H2 channels with common inputs (one LQG problem on the
        stacked, weighted outputs) or a single H∞ channel; bounded objectives are then checked on
        the verified loop and must hold as they are (no tolerance): an inactive bound costs
        nothing, an active one sends the problem to the LMIs.
        """
        from synth.synthesis.riccati import NotExact, h2_exact

        objs, W, Bd = self._chan_objs, self._weights, self._bounds
        events = stats["events"]

        def skip(reason: str) -> None:
            if self.method == "riccati":
                raise ParameterError(f"method='riccati' does not apply: {reason} (rule: one H2 problem on "
                                     "channels with common inputs or one H∞ channel, bounds inactive)")
            events.append(f"exact path not taken: {reason}")
            return None

        if any(isinstance(o, PoleRegion) for o in self.objectives):
            return skip("pole regions need the LMIs")
        weighted = [i for i in range(len(objs)) if W[i] > 0]
        if not weighted:
            if len(objs) == 1 and isinstance(objs[0], (H2, Hinf)):
                weighted = [0]
            else:
                return skip("no objective is minimized (a pure feasibility problem of several bounds)")
        kinds = {type(objs[i]) for i in weighted}
        inputs = {tuple(self._chan_idx[i][0]) for i in weighted}
        pure_h2 = all(isinstance(o, H2) for o in objs)
        if kinds == {H2} and len(inputs) == 1 and (pure_h2 or len(weighted) == 1):
            # pure H2 problems minimize Σ wᵢ‖Tᵢ‖₂² (one LQG problem); mixed ones minimize Σ wᵢ‖Tᵢ‖,
            # which is one H2 problem only with a single minimized H2 channel
            kind = "h2"
        elif kinds == {Hinf} and len(weighted) == 1:
            kind = "hinf"
        else:
            return skip("the minimized objectives are not one H2 problem with common inputs nor one H∞ channel")
        Ps = self._Ps
        t0 = time.perf_counter()
        try:
            if kind == "h2":
                wi0 = self._chan_idx[weighted[0]][0]
                chans = [(self._chan_idx[i][1], W[i]) for i in weighted]
                sol = h2_exact(Ps, wi0, chans)
                if getattr(self, "_recovery", 0.0) > 0:
                    sol = self._recover(Ps, wi0, chans, sol, events)
            else:
                wi, zi = self._chan_idx[weighted[0]]
                sol = self._hinf_exact_both(Ps, wi, zi, events)
        except NotExact as exc:
            return skip(str(exc))
        stats["time"] += time.perf_counter() - t0
        stats["solves"] += sol.evaluations
        stats["iters"] += sol.evaluations
        # a bound on a minimized objective that its own optimum exceeds: the problem is infeasible
        if len(weighted) == 1:
            i = weighted[0]
            opt = sol.optimum if kind == "hinf" else sol.claimed[0]
            if Bd[i] is not None and opt > Bd[i]:
                name = self._objective_name(i)
                raise InfeasibleError(
                    f"the problem is infeasible (no controller exists, not only the LMI relaxation): "
                    f"{name}: the exact optimum of this objective is {opt:.6g} > bound {Bd[i]:.6g}",
                    objectives=[name],
                )
        res = self._finish_exact(sol, kind, weighted, stats, rtol)
        broken = [
            i for i, r in enumerate(self._channel_results(res))
            if Bd[i] is not None and not r.verified <= Bd[i]
        ]
        if broken:
            msg = "bound(s) active at the exact optimum: " + ", ".join(self._objective_name(i) for i in broken)
            if kind == "h2" and res.verification.stable and self.method != "riccati":
                # a start for the Youla refinement of the mixed problem
                self._exact_start = replace(res, diagnostics=replace(
                    res.diagnostics, events=res.diagnostics.events + (f"exact path not taken: {msg}",)))
            return skip(msg)
        if check and not res.verification.all_ok:
            if self.method == "riccati":
                raise VerificationError("verification failed: " + "; ".join(res.verification.messages) + "\n"
                                        + res.table())
            return skip("the exact controller failed verification: " + "; ".join(res.verification.messages))
        return res

    def _hinf_exact_both(self, Ps: GeneralizedPlant, wi: Any, zi: Any, events: list[str]) -> Any:
        """SB10FD bisection in the scaled and in the original coordinates; the smaller verified γ wins.

        SLICOT's γ-suboptimal test is not monotone in γ on near-singular plants, and which
        coordinates work differs by case (the DC servo of RobustAndOptimalControl.jl: 4.47 passes
        unscaled and fails scaled, 4.58 fails scaled); the better of the two costs one more bisection.
        """
        from synth.synthesis.riccati import NotExact, hinf_exact

        guard = self._guard_radius(Ps) if self.pole_guard else None
        sols, errors = [], []
        try:
            sols.append(("scaled", hinf_exact(Ps, wi, zi, guard_radius=guard)))
        except NotExact as exc:
            errors.append(str(exc))
        sc = self.scaling
        if not (np.all(sc.tx == 1) and np.all(sc.su == 1) and np.all(sc.sy == 1)):
            P = self.plant
            P0 = GeneralizedPlant.from_matrices(P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21, None,
                                                w=P.w, u=P.u, z=P.z, y=P.y)
            try:
                s0 = hinf_exact(P0, wi, zi, guard_radius=guard)
                K = s0.controller  # to the scaled coordinates: K̃ = Su⁻¹ K Sy
                Kt = control.ss(K.A, np.asarray(K.B) * sc.sy[None, :], np.asarray(K.C) / sc.su[:, None],
                                np.asarray(K.D) * sc.sy[None, :] / sc.su[:, None])
                sols.append(("original", replace(s0, controller=Kt)))
            except NotExact as exc:
                errors.append(str(exc))
        if not sols:
            raise NotExact("; ".join(errors))
        where, best = min(sols, key=lambda t: t[1].optimum)
        if len(sols) > 1:
            events.append(f"H∞ bisection: smallest verified γ {sols[0][1].optimum:.6g} scaled, "
                          f"{sols[1][1].optimum:.6g} in the original coordinates; kept the {where}")
        return replace(best, evaluations=sum(t[1].evaluations for t in sols))

    def _input_sensitivity_peak(self, Ks: control.StateSpace) -> float:
        """‖(I − K G)⁻¹‖∞ at the plant input: G the plant's u → y map with D22, K the final controller."""
        P = self.plant
        K = self._loop_back(Ks)
        G = control.ss(P.A, P.B2, P.C2, P.D22)
        Si = control.feedback(control.ss([], [], [], np.eye(P.nu)), K * G, sign=+1)
        if analysis.spectral_abscissa(Si) >= 0:
            return math.inf
        return float(analysis.hinfnorm(Si))

    def _recover(self, Ps: GeneralizedPlant, wi: Any, chans: list, opt: Any, events: list[str]) -> Any:
        """Robustness recovery of the exact H2 controller within the cost budget (``solve(recovery=)``).

        LQG controllers have no guaranteed margins (Doyle 1978): the H2 optimum of the default truck
        problem has an input sensitivity peak of ~200 and destabilizes the unloaded truck.  Two
        knobs, each on a short grid and never past the budget ``(1 + recovery)·J*``:

        1. with a ``recovery_pole`` target, the measurement noise the filter sees is inflated
           (×2, 4, 8, 16) until the fastest pole of the final controller (after the D22 loop shift,
           which moves them) is within the target (slower estimator);
        2. the fictitious input noise ``q`` (Doyle–Stein input recovery) runs up a ×10 grid from
           ``1e-3·‖B1‖/‖B2‖`` to the first ``q`` with ``‖S_i‖∞ ≤`` :data:`INPUT_SENSITIVITY_MAX`
           (Skogestad–Postlethwaite's M_S ≤ 2: gain margin ≥ 2, phase margin ≥ 29°), stopping
           before a ``q`` that pushes the fastest controller pole past the target; if none
           reaches the peak, the ``q`` with the smallest peak is kept.
        """
        from synth.synthesis.riccati import NotExact, h2_exact

        budget = (1 + self._recovery) * opt.optimum
        target = getattr(self, "_recovery_pole", None)
        peak0 = self._input_sensitivity_peak(opt.controller)
        fast0 = self._fastest(self._loop_back(opt.controller))
        best, kf, evals = opt, 1.0, 1
        fast = fast0
        if target is not None and fast > target:
            for k in (2.0, 4.0, 8.0, 16.0):
                evals += 1
                try:
                    sol = h2_exact(Ps, wi, chans, noise_scale=k)
                except NotExact:
                    break
                if not sol.optimum <= budget:
                    break
                best, kf, fast = sol, k, self._fastest(self._loop_back(sol.controller))
                if fast <= target:
                    break
        peak = peak0 if kf == 1.0 else self._input_sensitivity_peak(best.controller)
        best_q = 0.0
        b1 = float(np.linalg.norm(Ps.B1[:, list(wi)], 2))
        b2 = float(np.linalg.norm(Ps.B2, 2))
        if peak > INPUT_SENSITIVITY_MAX and b1 > 0 and b2 > 0:
            best_peak = peak
            for k in range(6):
                q = 1e-3 * b1 / b2 * 10.0**k
                evals += 1
                try:
                    sol = h2_exact(Ps, wi, chans, input_noise=q, noise_scale=kf)
                except NotExact:
                    break
                if not sol.optimum <= budget:
                    break
                if target is not None and self._fastest(self._loop_back(sol.controller)) > max(target, fast):
                    break  # the input noise speeds the controller up: keep the pole target
                p = self._input_sensitivity_peak(sol.controller)
                if p < best_peak:
                    best, best_q, best_peak = sol, q, p
                if p <= INPUT_SENSITIVITY_MAX:
                    break
            peak = best_peak
        if best is opt:
            events.append(f"H2 optimum kept: input sensitivity peak {peak0:.3g}, fastest controller pole "
                          f"{fast0:.4g} rad/s (no recovery within the budget {self._recovery:.3g} was needed or helped)")
            return opt
        events.append(
            f"robustness recovery: measurement noise x{kf:g} in the filter, input noise q = {best_q:.4g} (u units); "
            f"input sensitivity peak {peak0:.3g} -> {peak:.3g}, fastest controller pole {fast0:.4g} -> "
            f"{self._fastest(self._loop_back(best.controller)):.4g} rad/s"
            + (f" (target {target:.4g})" if target is not None else "")
            + f"; cost {best.optimum / opt.optimum - 1:+.3%} of the H2 optimum (budget {self._recovery:.3g})")
        return replace(best, optimum=opt.optimum, gamma_rel=best.optimum / opt.optimum - 1, evaluations=evals)

    @staticmethod
    def _fastest(K: control.StateSpace) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(np.asarray(K.A))))) if K.nstates else 0.0

    def _exact_optimum(self, sol: Any, kind: str, weighted: list[int], pure_h2: bool) -> float:
        """The optimum in the units of the LMI cost (pure H2: Σ wᵢ‖Tᵢ‖₂²; otherwise Σ wᵢ‖Tᵢ‖)."""
        if kind == "h2" and not pure_h2:
            w = self._weights[weighted[0]]
            return w * math.sqrt(max(sol.optimum / w, 0.0))
        if kind == "hinf":
            return self._weights[weighted[0]] * sol.optimum
        return sol.optimum

    def _channel_results(self, res: SynthesisResult) -> list[ObjectiveResult]:
        return [r for r in res.objectives if not isinstance(r.objective, PoleRegion)]

    def _objective_name(self, i: int) -> str:
        o = self._chan_objs[i]
        wi, zi = self._chan_idx[i]
        b = self._bounds[i]
        return (f"{o.kind}(w={[self._Ps.w[k] for k in wi]}, z={[self._Ps.z[k] for k in zi]}"
                + (f", bound={b:.6g})" if b is not None else ")"))

    def _loop_back(self, Ks: control.StateSpace, scaling: Scaling | None = None) -> control.StateSpace:
        """Controller of the scaled, D22-free design plant → named controller of the original plant.

        ``scaling`` defaults to the exact path's (:attr:`scaling`); the LMIs pass :attr:`lmi_scaling`.
        """
        P = self.plant
        K0 = (scaling or self.scaling).unscale_controller(Ks)
        if np.any(P.D22 != 0):
            # designed for D22 = 0: u = K0 (y − D22 u)  ⇒  K = K0 (I + D22 K0)⁻¹
            F = np.eye(P.nu) + np.asarray(K0.D) @ P.D22
            if 1.0 / np.linalg.cond(F) < 1e-12:
                raise VerificationError(
                    "the loop with D22 is not well-posed: I + D_K0 D22 is singular (rule: must be invertible)"
                )
            K0 = control.feedback(K0, control.ss([], [], [], P.D22), sign=-1)
        return control.ss(K0.A, K0.B, K0.C, K0.D, inputs=list(P.y), outputs=list(P.u), name="K")

    def _finish_exact(self, sol: Any, kind: str, weighted: list[int], stats: dict[str, Any],
                      rtol: float) -> SynthesisResult:
        from synth.synthesis.riccati import GAMMA_REL
        from synth.synthesis.verify import objective_value

        P, Ps = self.plant, self._Ps
        Ks = sol.controller
        K = self._loop_back(Ks)
        # objectives the Riccati solution makes no claim on are claimed on the design-coordinate loop
        # (scaled plant, D22 = 0, the unscaled controller); verification recomputes them on P.lft(K)
        Kd = control.ss(Ks.A, Ks.B, Ks.C, Ks.D, inputs=list(Ps.y), outputs=list(Ps.u))
        cl_design = Ps.lft(Kd)
        claims = dict(zip(weighted, sol.claimed))
        pure_h2 = all(isinstance(o, H2) for o in self._chan_objs)
        results, cost = [], 0.0
        chans = iter(range(len(self._chan_objs)))
        for o in self.objectives:
            if isinstance(o, PoleRegion):  # pragma: no cover - the exact path has no pole regions
                continue
            i = next(chans)
            wi, zi = self._chan_idx[i]
            claim = claims.get(i)
            if claim is None:
                claim = float(objective_value(Ps, cl_design, o))
            cost += self._weights[i] * (claim**2 if pure_h2 and isinstance(o, H2) else claim)
            results.append(ObjectiveResult(
                o, o.kind, tuple(P.w[k] for k in wi), tuple(P.z[k] for k in zi), float(self._weights[i]),
                float(claim), required=self._bounds[i],
            ))
        ver = verify(P, K, results, rtol=rtol)
        results = [replace(r, verified=v, ok=ok) for r, v, ok in zip(results, ver.values, ver.ok)]
        cl = P.lft(K)
        kpoles = np.linalg.eigvals(np.asarray(K.A)) if K.nstates else np.zeros(0)
        ppoles = np.linalg.eigvals(P.A) if P.nx else np.zeros(0)
        sc = self.scaling
        nan = math.nan
        diag = Diagnostics(
            solver="scipy CARE" if kind == "h2" else "SLICOT SB10FD",
            settings=(("gamma_rel_candidates", GAMMA_REL),) if kind == "hinf" else (),
            solve_time=stats["time"], setup_time=self.setup_time, iterations=stats["iters"], solves=stats["solves"],
            optimum=float(self._exact_optimum(sol, kind, weighted, pure_h2)),
            backoff=float(sol.gamma_rel),
            pole_guard=self._guard_radius(Ps) if kind == "hinf" and self.pole_guard is not None else None, t=nan,
            cond_X=nan, cond_Y=nan, cond_I_XY=nan,
            controller_fastest_pole=float(np.max(np.abs(kpoles))) if kpoles.size else 0.0,
            plant_fastest_pole=float(np.max(np.abs(ppoles))) if ppoles.size else 0.0,
            loop_spectral_abscissa=analysis.spectral_abscissa(cl),
            scaling=tuple(float(np.max(v) / np.min(v)) for v in (sc.tx, sc.su, sc.sy)),  # type: ignore[arg-type]
            method="riccati-h2" if kind == "h2" else "riccati-hinf",
            events=tuple(stats["events"]),
        )
        return SynthesisResult(K, cl, tuple(results), "optimal", cost, diag, ver)

    def _diagnose(self, what: str, stats: dict[str, Any]) -> None:
        """Say why the LMI solve failed: an unsolvable plant, an infeasible bound, or the relaxation.

        Raises InfeasibleError when the plant cannot be stabilized or a bound is below the exact
        optimum of its objective alone, or (for an infeasible status) when only the shared-Lyapunov
        relaxation is infeasible; SolverError with the plant's violated assumptions otherwise. Returns
        when nothing more specific is found.
        """
        from synth.synthesis.riccati import NotExact, check_assumptions, h2_exact, hinf_exact

        Ps = self._Ps
        asm = check_assumptions(Ps)
        if not asm.solvable:
            raise InfeasibleError("no controller stabilizes the loop: " + "; ".join(
                m for m in asm.messages if "stabilizable" in m or "detectable" in m))
        infeasible, achievable = [], []
        for i, o in enumerate(self._chan_objs):
            b = self._bounds[i]
            if b is None or not isinstance(o, (H2, Hinf)):
                continue
            wi, zi = self._chan_idx[i]
            try:
                if isinstance(o, H2):
                    opt = h2_exact(Ps, wi, [(zi, 1.0)]).claimed[0]
                else:
                    opt = hinf_exact(Ps, wi, zi).optimum
            except NotExact:
                continue
            (infeasible if opt > b else achievable).append(
                f"{self._objective_name(i)}: exact optimum of this objective alone {opt:.6g}")
        names = self._bounded_names()
        if infeasible:
            raise InfeasibleError(
                "the problem is infeasible (no controller exists, not only the LMI relaxation): "
                + "; ".join(infeasible), objectives=names)
        if what in _INFEASIBLE and achievable:
            raise InfeasibleError(
                "the LMI relaxation (one Lyapunov matrix shared by all objectives) is infeasible, but each "
                "bound alone is achievable: " + "; ".join(achievable), objectives=names)
        n = Ps.nx
        rho = max(float(np.max(np.abs(np.linalg.eigvals(Ps.A)))) if n else 1.0, 1e-12)
        slow_fixed = [m for m in asm.fixed_modes if abs(m.real) < 1e-4 * rho]
        notes = list(asm.messages) + [
            f"the mode {m.real:.4g}{m.imag:+.4g}j is fixed (uncontrollable from u or unobservable from y) and "
            f"within 1e-4·ρ(A) of the imaginary axis: no controller moves it and the strict LMIs are nearly "
            f"singular there" for m in slow_fixed]
        if notes and what not in _INFEASIBLE:
            raise SolverError(f"solver {self.solver} failed ({what}); the plant: " + "; ".join(notes),
                              status="solver_error")
        if asm.messages and what in _INFEASIBLE:
            raise InfeasibleError("the LMI problem is infeasible; the plant violates the standard assumptions: "
                                  + "; ".join(asm.messages), objectives=names)
        if what not in _INFEASIBLE:
            # a regular plant on which the conic solver stalls: say what the optimum is (measured on
            # the order-12 high-gain random H2 plant: H2 optimum 257.6, i.e. an LMI cost ν = 6.6e4 that
            # Clarabel approaches from below with a growing k/τ and ends in NumericalError)
            exact = []
            for i, o in enumerate(self._chan_objs):
                if self._weights[i] <= 0 or not isinstance(o, (H2, Hinf)):
                    continue
                wi, zi = self._chan_idx[i]
                try:
                    opt = h2_exact(Ps, wi, [(zi, 1.0)]).claimed[0] if isinstance(o, H2) else hinf_exact(Ps, wi, zi).optimum
                except NotExact:
                    continue
                exact.append(f"{self._objective_name(i)}: exact optimum of this objective alone {opt:.6g}"
                             + (f" (LMI cost ν = ‖·‖₂² = {opt**2:.3g})" if isinstance(o, H2) else ""))
            if exact:
                spread = self._riccati_spread()
                raise SolverError(
                    f"solver {self.solver} failed ({what}) on a plant that meets the standard assumptions; "
                    + "; ".join(exact) + ": the solver did not reach this optimum at its tolerances (large optimal "
                    "cost or high-gain optimal controller: the LMI variables span more decades than it resolves"
                    + (f"; {spread}" if spread else "") + "); "
                    "method='auto' solves a single H2 / H∞ objective exactly (Riccati)", status="solver_error")

    def _riccati_spread(self) -> str:
        """The condition numbers of the H2 control and filter Riccati solutions of the LMI plant, as text.

        The SGC variables ``X``, ``Y`` approach the inverse of the filter solution and the control solution
        (scaled); on the bench generator's high-gain random plants where Clarabel fails (n = 20 seed 2,
        n = 30 seeds 1-2) both span 1e13 … beyond 1e16 (measured), on those it solves (n ≤ 12) ≤ 1e8.
        Empty when a Riccati equation has no solution.
        """
        import scipy.linalg as sla

        P = self._Ps_lmi
        try:
            X2 = sla.solve_continuous_are(P.A, P.B2, P.C1.T @ P.C1, P.D12.T @ P.D12, s=P.C1.T @ P.D12)
            Y2 = sla.solve_continuous_are(P.A.T, P.C2.T, P.B1 @ P.B1.T, P.D21 @ P.D21.T, s=P.B1 @ P.D21.T)
        except (np.linalg.LinAlgError, ValueError):
            return ""

        def cond(M: np.ndarray) -> float:
            ev = np.linalg.eigvalsh(0.5 * (M + M.T))
            return float(ev[-1] / ev[0]) if ev[0] > 0 else math.inf

        return (f"the H2 Riccati solutions of the (scaled) plant have condition numbers {cond(X2):.3g} (control) "
                f"and {cond(Y2):.3g} (filter): nearly singular, their inverses enter the LMI optimum")

    # ------------------------------------------------------------------ reconstruction
    def _controller_scaled(self) -> tuple[control.StateSpace, dict[str, float]]:
        if getattr(self, "_df", None) is not None:
            return self._controller_df()
        Ps = self._Ps_lmi
        v = self._vars
        X = np.asarray(v["X"].value)
        Y = np.asarray(v["Y"].value)
        X, Y = 0.5 * (X + X.T), 0.5 * (Y + Y.T)
        Ah, Bh, Ch = (np.asarray(v[k].value) for k in ("Ah", "Bh", "Ch"))
        Dh = v["Dh"].value if isinstance(v["Dh"], cp.Expression) else v["Dh"]
        DK = np.asarray(Dh, dtype=float).reshape(Ps.nu, Ps.ny)
        n = Ps.nx
        A, B2, C2 = Ps.A, Ps.B2, Ps.C2
        IXY = np.eye(n) - X @ Y
        U, s, Vt = np.linalg.svd(IXY)
        sq = np.sqrt(s)
        M = U * sq[None, :]
        N = Vt.T * sq[None, :]
        # Ĉ = C_K Mᵀ + D_K C2 X  →  C_K = (Ĉ − D_K C2 X) M⁻ᵀ
        CK = np.linalg.solve(M, (Ch - DK @ C2 @ X).T).T
        # B̂ = N B_K + Y B2 D_K
        BK = np.linalg.solve(N, Bh - Y @ B2 @ DK)
        rhs = Ah - N @ BK @ C2 @ X - Y @ B2 @ CK @ M.T - Y @ (A + B2 @ DK @ C2) @ X
        AK = np.linalg.solve(M, np.linalg.solve(N, rhs).T).T
        info = {
            "cond_X": float(np.linalg.cond(X)),
            "cond_Y": float(np.linalg.cond(Y)),
            "cond_I_XY": float(s[0] / s[-1]) if s[-1] > 0 else math.inf,
            "t": float(self._t.value) if self._t.value is not None else math.nan,
        }
        return control.ss(AK, BK, CK, DK), info

    def _controller_df(self) -> tuple[control.StateSpace, dict[str, float]]:
        """The disturbance-feedforward controller of the full-information solution (see :func:`_df_gain`).

        ``F = Ĉ X⁻¹``, ``G = D̂``: ``u = F x̂ + G (y − C2 x̂)`` with the observer
        ``dx̂/dt = A x̂ + B2 u + L0 (y − C2 x̂)``, i.e. ``A_K = A + B2 F − (L0 + B2 G) C2``,
        ``B_K = L0 + B2 G``, ``C_K = F − G C2``, ``D_K = G``.  The estimation error obeys
        ``ė = (A − L0 C2) e`` and is not driven by ``w``, so ``T_zw`` is the full-information loop's.
        ``cond_I_XY`` reports ``cond(X)`` (the matrix the reconstruction inverts), ``cond_Y`` is nan.
        """
        Ps = self._Ps_lmi
        v = self._vars
        X = np.asarray(v["X"].value)
        X = 0.5 * (X + X.T)
        Ch = np.asarray(v["Ch"].value)
        Dh = v["Dh"].value if isinstance(v["Dh"], cp.Expression) else v["Dh"]
        G = np.asarray(Dh, dtype=float).reshape(Ps.nu, Ps.ny)
        A, B2, C2 = Ps.A, Ps.B2, Ps.C2
        F = np.linalg.solve(X, Ch.T).T
        Lg = self._df + B2 @ G
        cx = float(np.linalg.cond(X))
        info = {"cond_X": cx, "cond_Y": math.nan, "cond_I_XY": cx,
                "t": float(self._t.value) if self._t.value is not None else math.nan}
        return control.ss(A + B2 @ F - Lg @ C2, Lg, F - G @ C2, G), info

    def _finish(self, J: float, status: str, stats: dict[str, Any], check: bool, rtol: float) -> SynthesisResult:
        P = self.plant
        Ks, info = self._controller_scaled()
        K = self._loop_back(Ks, self.lmi_scaling)
        cl = P.lft(K)
        results = []
        cost = 0.0
        chans = iter(self._channels)
        for o in self.objectives:
            if isinstance(o, PoleRegion):
                results.append(ObjectiveResult(o, o.kind, (), (), 0.0, 0.0))
                continue
            ch = next(chans)
            gval = ch.norm_value()
            cost += float(ch.weight.value) * ch.cost_value()
            results.append(
                ObjectiveResult(
                    o,
                    o.kind,
                    tuple(P.w[i] for i in ch.wi),
                    tuple(P.z[i] for i in ch.zi),
                    float(ch.weight.value),
                    gval,
                    lam=(float(ch.lam.value) / self._time_unit() if ch.lam is not None else None),
                    required=ch.bound_value() if ch.bound is not None else None,
                )
            )
        ver = verify(P, K, results, rtol=rtol)
        results = [replace(r, verified=v, ok=ok) for r, v, ok in zip(results, ver.values, ver.ok)]
        kpoles = np.linalg.eigvals(np.asarray(K.A)) if K.nstates else np.zeros(0)
        ppoles = np.linalg.eigvals(P.A) if P.nx else np.zeros(0)
        sc = self.lmi_scaling
        diag = Diagnostics(
            solver=self.solver,
            settings=tuple(sorted(self.solver_options.items())) + (("eps", self.eps),),
            solve_time=stats["time"],
            setup_time=self.setup_time,
            iterations=stats["iters"],
            solves=stats["solves"],
            optimum=J,
            backoff=stats["backoff"],
            pole_guard=(self._guard.value if stats["guard"] else None),
            t=info["t"] if stats["backoff"] > 0 else math.nan,
            cond_X=info["cond_X"],
            cond_Y=info["cond_Y"],
            cond_I_XY=info["cond_I_XY"],
            controller_fastest_pole=float(np.max(np.abs(kpoles))) if kpoles.size else 0.0,
            plant_fastest_pole=float(np.max(np.abs(ppoles))) if ppoles.size else 0.0,
            loop_spectral_abscissa=analysis.spectral_abscissa(cl),
            scaling=tuple(float(np.max(s) / np.min(s)) for s in (sc.tx, sc.su, sc.sy)),  # type: ignore[arg-type]
            method="lmi",
            events=tuple(stats.get("events", ())) + ((
                "disturbance feedforward (B1 = L0 D21, A - L0 C2 Hurwitz: every state reconstructible from y "
                "and u): full-information LMIs in X alone, observer-based controller",) if self._df is not None else ()),
            performance_scale=self._perf_s,
        )
        res = SynthesisResult(K, cl, tuple(results), status, cost, diag, ver)
        if check and not ver.all_ok:
            from synth.synthesis.riccati import check_assumptions

            why = check_assumptions(self._Ps).messages
            raise VerificationError(
                "verification failed: " + "; ".join(ver.messages or ("closed loop unstable",))
                + ("; the plant violates the standard assumptions, so the LMI optimum is not attained by a "
                   "stabilizing controller: " + "; ".join(why) if why else "") + "\n" + res.table()
            )
        return res

    @staticmethod
    def _time_unit() -> float:
        # states are scaled by a similarity, time is not: λ is in 1/s already
        return 1.0


def synthesize(
    plant: GeneralizedPlant,
    objectives: Sequence[Objective],
    *,
    solver: str = "CLARABEL",
    solver_options: Mapping[str, Any] | None = None,
    backoff: float = 0.01,
    eps: float = 1e-7,
    scale: bool = True,
    strictly_proper: bool = False,
    pole_guard: float | None = 20.0,
    check: bool = True,
    rtol: float = 2e-3,
    method: str = "auto",
    refine: bool | str = "auto",
) -> SynthesisResult:
    """Multiobjective output-feedback synthesis with verified norms.

    Minimizes the weighted sum of the objectives' norms subject to their bounds, with one
    closed-loop Lyapunov matrix (Scherer, Gahinet, Chilali 1997), and verifies every norm on
    ``P.lft(K)`` by :mod:`synth.synthesis.verify`.  On the LMI path a single H∞ channel or one
    H2 problem is solved once with the closed-loop poles in the strip of the pole guard and kept
    when its cost is within ``backoff`` of an exact lower bound of the optimum (Riccati; see
    :meth:`SynthesisProblem._strip_first`); otherwise the optimum is solved first and, where its
    reconstruction needs it, re-solved within ``backoff`` of it for a well-conditioned, guarded
    controller (strip-guarded minimum, then maximizing ``t`` in ``[[X, tI], [tI, Y]] ⪰ 0``).

    Parameters
    ----------
    plant : GeneralizedPlant
    objectives : sequence of Objective
        E.g. ``[Hinf()]``, ``[H2(z=[...]), Hinf(z=[...], bound=10)]``.
    solver, solver_options, eps, scale, strictly_proper, pole_guard
        See :class:`SynthesisProblem`.
    backoff : float
        Relative back-off of the conditioning re-solve and of the strip-first solve (default 1 %;
        0 disables both).
    check : bool
        Raise :class:`VerificationError` when verification fails (default True).
    rtol : float
        Relative tolerance of the verification.
    method : {"auto", "lmi", "riccati"}
        See :class:`SynthesisProblem`.
    refine : bool or "auto"
        Convex Youla refinement of mixed problems (see :meth:`SynthesisProblem.solve`).

    Returns
    -------
    SynthesisResult

    Raises
    ------
    InfeasibleError
        Bounds that cannot be met; the message and ``.objectives`` name them.
    SolverError
        Solver failure, with the solver status.
    VerificationError
        A verified value exceeds its bound (unless ``check=False``).
    SignalError
        Unknown signals or an H2 channel with uncancellable feedthrough.
    """
    prob = SynthesisProblem(
        plant, objectives, solver=solver, solver_options=solver_options, eps=eps, scale=scale,
        strictly_proper=strictly_proper, pole_guard=pole_guard, method=method,
    )
    return prob.solve(backoff=backoff, check=check, rtol=rtol, refine=refine)
