"""Refinement of a realized controller by sequential convex programming (``design.refine``).

The convex design (H2 by LMI) ignores the pulses and the input sensitivity, and a convex Youla
step around its realized controller gives a controller of unbounded order that no reduction to
``n_c ≤ 14`` keeps within the limits (docs/limit.md "What survives realization").  This stage
keeps the order: it moves the realized discrete controller itself, in real modal form
(:class:`synth.benchmark.tune.ModalController`: poles ``a`` and input matrix ``B`` free, output row
``C`` and feedthrough ``D`` fixed), by a sequence of convex programs on the exact sampled-data
loop (ZOH, computation delay).

One step, at the current controller ``K_k``:

* the limit data of :func:`synth.benchmark.limit.prepare` with ``nominal = K_k`` and a basis of
  the controller's own parameter directions (:class:`DirectionBasis`): the Youla loop around
  ``K_k`` is ``K(Q) = K_k + Q (I + H_yv Q)^{-1} = K_k + Q + O(Q²)``, so its affine closed-loop maps
  are the exact first-order change of the loop in ``ΔK = Q``.  The first-order change of ``K`` in
  ``ΔB`` is ``C R ΔB`` and in a modal pole parameter ``C R E R B`` (``R = (zI - A)^{-1}``): the
  ``2 n`` scalar functions ``[C R]_l`` and ``[C R²]_l`` carry both, with coefficients linear in
  ``(ΔB, Δa)``;
* the convex program (a second-order cone program) in ``(ΔB, Δa)``: minimize the linearized cabin
  RMS plus ``penalty`` times one elastic slack ``e ≥ 0`` by which every linearized constraint may
  be exceeded (relative): the k·σ and noise-force cones, every Table 2 pulse peak on the stored
  time grid (cutting planes), the input sensitivity ``|S| ≤ M`` on its grid, the controller pole
  radii ``≤ pole_radius``; all within a trust region ``‖x‖₂ ≤ ρ`` on the normalized coefficients.
  The design margins of the limit (:data:`synth.benchmark.limit.DESIGN_MARGIN`, the pulse margins)
  apply;
* the candidate ``K_{k+1} = (A(a + Δa), B + ΔB, C, D)`` has the order of ``K_k``; its exact figures
  are the ``Q = 0`` values of the next step's data (the data are built around it anyway; the input
  sensitivity also by slycot's L∞ norm of the sampled loop).  While a bound is violated, the step is
  accepted iff the merit ``comfort / passive + penalty · max(0, worst violation)`` decreases; once
  every bound holds, only a candidate that holds every bound and lowers the comfort RMS (the trust
  region then grows by 1.5, else shrinks by 0.4).  A rejected feasible-phase step that lands just
  beyond an active pulse bound is re-solved once with the pulse bounds moved by its true second-order
  error (:func:`_pulse_shift`, :func:`_cone_shift`: SQP's second-order correction).  Options for a start beyond the bounds
  (the exact Riccati H2 design: an unstable controller pole): ``pull_poles`` moves the start's poles
  beyond ``pole_radius`` radially onto it before the first step, ``restore`` tries the step that holds
  every bound first once the worst violation is below 2 %.

At the end of each round the candidate is checked by the evaluation with the 12-bit converters
(finer pulse grid, longer horizon); where a limit is exceeded its margin is raised and another round
starts.  ``robust_loads`` bound the stability and input sensitivity at other loads; ``limit_loads`` hold
every limit at other loads too (each load's own pulse rows, k·σ and noise-force cones and |S| bound, on
data built around the same controller with the same parameter directions; figures named ``…@load``; the
check of a round passes only if every load's passes, and a failed load raises its own margins), while the
objective stays the comfort RMS at the problem's own load; ``structure`` keeps a given modal structure (the
knots of a vertex-form schedule).  Every figure the pipeline
reports comes from the independent evaluation (:func:`synth.benchmark.evaluate.evaluate`) of the
returned controller.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import control
import cvxpy as cp
import numpy as np

from synth.benchmark.evaluate import MEASUREMENTS
from synth.benchmark.limit.closed_loop import input_sensitivity_norm
from synth.benchmark.limit.data import LimitData, SensitivityData
from synth.benchmark.limit.prepare import _sensitivity_data, prepare, truck_plants
from synth.benchmark.limit.youla import _nominal_loop
from synth.benchmark.limit.problem import DESIGN_MARGIN, LimitProblem
from synth.benchmark.limit.drivers import tightened
from synth.benchmark.limit.frequency import ResponseCache
from synth.benchmark.limit.solve import _margin, _pulse_margins, _soc, _verify, _violations
from synth.benchmark.tune import ModalController
from synth.exceptions import ParameterError, SolverError, UnstableError
from synth.lti.response import frequency_response
from synth.youla.basis import DiscreteBasis

__all__ = ["DirectionBasis", "LoopFigures", "RobustPoint", "RefineStep", "RefineVerification", "RefineResult",
           "refine_realized", "refine_problem"]

#: trust region grows by this factor after an accepted step, shrinks by the other after a rejected one
_GROW, _SHRINK = 1.5, 0.4
#: cutting-plane rounds of one step and the pulse rows added per round
_CUT_ROUNDS, _CUT_ROWS = 8, 2000
#: rows of the first round: the stored pulse samples within this relative distance of their limit
_CUT_NEAR = 0.3
#: a pulse row left out of a step's model joins the next cutting-plane round when the step exceeds it by
#: more than this (relative; the solver's own tolerance). It was 1e-4: measured, a knot's restoring steps
#: then converged to +3e-6 ... +5e-6 beyond four pulse bounds (rows the model never saw) and stayed there
_CUT_TOL = 1e-8
#: largest back-off of a step's bounds for the linearization error (relative)
_MAX_BACKOFF = 0.02
#: the pole-radius bound is imposed this much inside (the solver's feasibility tolerance)
_POLE_SLACK = 1e-6
#: re-solves of one step with the sensitivity backed off where its exact value exceeds the bound
_SENS_CORRECTIONS = 3
#: from a start that holds every bound, each bound is tightened by this much more (relative), not given
#: back: a step that ends on an active bound of its linear model lands a hair beyond it on the true loop
#: (measured: +1e-6 ... +5e-5 on the medium-pulse rear tire, every such step refused)
_HARD_BACKOFF = 1e-4
#: second-order correction: tried on a rejected step whose worst violation is below this
_SOC_MAX = 0.02
#: below this worst violation the elastic penalty grows as ``penalty · _RAMP_BELOW / violation`` (at most
#: ``_PENALTY_MAX``): the exact-penalty step then leaves no residual slack
_RAMP_BELOW, _PENALTY_MAX = 1e-2, 1e4
#: restoration (``restore=True``): from a start whose worst violation is below this, the step first holds
#: every bound (the feasible phase's step), the elastic one only where that is infeasible
_RESTORE_MAX = 0.02


@dataclass(frozen=True, eq=False)
class RobustPoint:
    """A load at which the refined controller's sampled loop with the delay must stay stable with
    ``|S| ≤ problem.max_sensitivity``, the controller there having the modal parameters
    ``offset + weight · x`` (``x`` the refined controller's).

    ``weight = 1``, no offset: the refined controller itself at another load (``robust_loads``).  An
    interior load ``θ = (1 - t) θ_a + t θ_b`` of a vertex-form schedule whose knot at ``θ_b`` is refined
    and whose knot ``X_a`` at ``θ_a`` is held: ``weight = t``, ``offset = (1 - t) X_a``
    (:func:`synth.benchmark.schedule.tune_vertices` with ``interior``).  The step moves the point's
    parameters by ``weight`` times the refined ones', so its linearized sensitivity is built around the
    point's own controller with its own parameter directions.
    """

    load: float
    weight: float = 1.0
    offset: np.ndarray | None = None

    def __post_init__(self) -> None:
        if isinstance(self.load, bool) or not isinstance(self.load, (int, float, np.floating)) \
                or not 0.0 <= float(self.load) <= 1.0:
            raise ParameterError(f"RobustPoint.load must be a load in [0, 1], got {self.load!r}")
        if isinstance(self.weight, bool) or not isinstance(self.weight, (int, float, np.floating)) \
                or not 0.0 < float(self.weight) <= 1.0:
            raise ParameterError(f"RobustPoint.weight must be in (0, 1], got {self.weight!r}")
        if self.offset is not None:
            off = np.asarray(self.offset, dtype=float)
            if off.ndim != 1 or not np.all(np.isfinite(off)):
                raise ParameterError(f"RobustPoint.offset must be a finite parameter vector, got shape {off.shape}")
            object.__setattr__(self, "offset", off)

    @property
    def shared(self) -> bool:
        """The point's controller is the refined one itself (its data reuse the problem's basis)."""
        return self.offset is None and float(self.weight) == 1.0

    @property
    def key(self) -> str:
        """Name of its sensitivity figure in :attr:`LoopFigures.violations`."""
        return f"sensitivity_load{float(self.load):g}"

    def params(self, x: np.ndarray) -> np.ndarray:
        """The point's modal parameters for the refined controller's `x`."""
        return float(self.weight) * x + (0.0 if self.offset is None else self.offset)


@dataclass(frozen=True, eq=False)
class DirectionBasis(DiscreteBasis):
    """A discrete basis of scalar functions ``φ(z) = C_b (zI - A_b)^{-1} B_b`` (one input, D = 0).

    Same interface as :class:`synth.youla.basis.DiscreteBasis` (what :func:`synth.benchmark.limit.prepare`
    uses: :meth:`state_space`, :meth:`response`, :attr:`size`), but neither orthonormal nor stable in
    general: the directions of a controller with an unstable pole carry that pole (the loop maps
    they multiply have a zero there, so every product stays stable).  :attr:`poles` is a placeholder
    of the parent class and is not used.
    """

    Ab: np.ndarray | None = None
    Bb: np.ndarray | None = None
    Cb: np.ndarray | None = None
    Db: np.ndarray | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.Ab is None or self.Bb is None or self.Cb is None:
            raise ParameterError("DirectionBasis needs its state-space matrices Ab, Bb, Cb")
        n = self.Ab.shape[0]
        if self.Ab.shape != (n, n) or self.Bb.shape != (n, 1) or self.Cb.shape[1] != n:
            raise ParameterError(f"DirectionBasis matrices do not fit: Ab {self.Ab.shape}, Bb {self.Bb.shape}, "
                                 f"Cb {self.Cb.shape}")
        if self.Db is not None and self.Db.shape != (self.Cb.shape[0], 1):
            raise ParameterError(f"DirectionBasis feedthrough must have shape ({self.Cb.shape[0]}, 1), got {self.Db.shape}")

    def feedthrough(self) -> np.ndarray:
        """``D_b`` (zeros when none): ``φ(z) = C_b (zI - A_b)^{-1} B_b + D_b``."""
        return np.zeros((self.size, 1)) if self.Db is None else self.Db

    @property
    def size(self) -> int:
        """Number of functions (rows of ``C_b``)."""
        return int(self.Cb.shape[0])

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A_b, B_b, C_b)``."""
        return self.Ab, self.Bb, self.Cb

    def response(self, z: np.ndarray) -> np.ndarray:
        """Values ``φ(z)`` at the points `z`, shape ``(len(z), size)``."""
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        n = self.Ab.shape[0]
        X = np.linalg.solve(z[:, None, None] * np.eye(n)[None] - self.Ab[None],
                            np.broadcast_to(self.Bb.astype(complex), (z.size, n, 1)))
        return (self.Cb @ X)[:, :, 0] + self.feedthrough()[:, 0][None, :]


def _directions(mc: ModalController, x: np.ndarray) -> tuple[DirectionBasis, np.ndarray]:
    """The direction basis at the modal parameters `x` and the map ``V`` from
    ``y = (ΔB (n·4), Δa (n), ΔD (4))`` to the basis coefficients, shape ``(4, 2n+1, 5n+4)`` (channel,
    function, parameter).

    Functions ``k < n``: ``[C R]_k``; ``n ≤ k < 2n``: ``[C R²]_{k-n}``; ``k = 2n``: the constant 1 (the
    feedthrough), each normalized to unit RMS on the unit circle (the normalization is in ``C_b``;
    ``V`` maps to the coefficients of the normalized functions).
    """
    n = mc.n
    a, B, _D = mc.split(x)
    A = mc.A(a)
    c = mc.C[:, None]
    Ab = np.block([[A.T, np.zeros((n, n))], [np.eye(n), A.T]])  # x2 = R^T x1: functions [C R^2]
    Bb = np.vstack([c, np.zeros((n, 1))])
    Cb = np.vstack([np.eye(2 * n), np.zeros((1, 2 * n))])
    Db = np.zeros((2 * n + 1, 1))
    Db[-1, 0] = 1.0
    raw = DirectionBasis((1.0,), mc.Ts, Ab=Ab, Bb=Bb, Cb=Cb, Db=Db)
    w = np.linspace(1e-3, math.pi / mc.Ts, 2000)
    rms = np.sqrt(np.mean(np.abs(raw.response(np.exp(1j * w * mc.Ts))) ** 2, axis=0))
    if not np.all(np.isfinite(rms)) or np.any(rms <= 0):
        raise ParameterError("the controller's parameter directions are degenerate (a pole on the unit circle?)")
    basis = DirectionBasis((1.0,), mc.Ts, Ab=Ab, Bb=Bb, Cb=Cb / rms[:, None], Db=Db / rms[:, None])
    V = np.zeros((4, 2 * n + 1, 5 * n + 4))
    for j in range(4):
        V[j, 2 * n, 5 * n + j] = 1.0  # ΔD[j]: the constant on channel j
    for l in range(n):
        for j in range(4):
            V[j, l, 4 * l + j] = 1.0  # ΔB[l, j]: function [C R]_l on channel j
    J = np.array([[0.0, 1.0], [-1.0, 0.0]])
    k = 0
    for b in mc.blocks:
        if b == 1:  # ∂K/∂a_k = C_k B_k / (z - a_k)^2
            V[:, n + k, 4 * n + k] = B[k]
        else:  # block α I + β J: ∂/∂α = C R² B, ∂/∂β = C R² J B (R commutes with J)
            V[:, n + k:n + k + 2, 4 * n + k] = B[k:k + 2].T
            V[:, n + k:n + k + 2, 4 * n + k + 1] = (J @ B[k:k + 2]).T
        k += b
    V = V * rms[None, :, None]  # coefficient of a normalized function = raw coefficient × its RMS
    return basis, V


# =============================================================================================
# figures of one controller (Q = 0 of its own data)
# =============================================================================================
@dataclass(frozen=True)
class LoopFigures:
    """The spec figures of one controller on the exact sampled-data model of the limit.

    Attributes
    ----------
    comfort : float
        Weighted cabin RMS on the problem's road with the measurement noise, m/s².
    passive : float
        The passive truck's, m/s².
    violations : mapping of str to float
        Per bound, the relative excess over its limit: ``value / limit - 1`` (≤ 0: held) for every k·σ and
        noise-force bound, the worst pulse peak per pulse (``pulse_<name>``, the stored time grid, against
        the limit less the pulse design margin of the limit, 0.2 %, none on a passive-owned peak), the
        input sensitivity peak (``sensitivity``) and the controller pole radius (``pole_radius``, in units
        of ``1 - pole_radius``). With ``limit_loads`` (:func:`refine_realized`) every further load's own
        figures follow, named with the suffix ``@<load>`` (e.g. ``pulse_huge@0.25``, ``sensitivity@0.25``);
        `comfort` and `passive` stay the problem's own load's.
    """

    comfort: float
    passive: float
    violations: Mapping[str, float]

    @property
    def violation(self) -> float:
        """The worst relative excess (≤ 0: every bound held)."""
        return float(max(self.violations.values()))

    @property
    def improvement(self) -> float:
        """``comfort / passive - 1``."""
        return float(self.comfort / self.passive - 1.0)

    def merit(self, penalty: float) -> float:
        """``comfort / passive + penalty · max(0, violation)``: the stage's acceptance test."""
        return float(self.comfort / self.passive + penalty * max(0.0, self.violation))


def _figures(data: LimitData, mc: ModalController, x: np.ndarray, pole_radius: float,
             robust: Sequence[tuple[str, SensitivityData]] = ()) -> LoopFigures:
    x0 = np.zeros(4 * data.basis.size)
    v: dict[str, float] = {}
    for c in data.cones[1:]:
        v[c.name] = float(c.value(x0) / c.bound - 1.0)
    for pd in data.pulses:
        # against the limits less the pulse design margins (none on a passive-owned peak): the stored
        # grid holds to them what the evaluation's finer, longer one holds to the limit (measured: a
        # design held on the stored grid with no margin verified at 1.0013 x the rear tire limit)
        vh, vl = _violations(pd, None, data.decay_fraction, design=True)  # the steps' own rows (_pulse_rows)
        v[f"pulse_{pd.pulse}"] = float(max(vh.max(), vl.max()))
    if data.sensitivity is not None:
        v["sensitivity"] = float(np.max(np.abs(data.sensitivity.s0)) / data.sensitivity.bound - 1.0)
    for key, sd in robust:
        v[key] = float(np.max(np.abs(sd.s0)) / sd.bound - 1.0)
    v["pole_radius"] = float((np.max(mc.radii(mc.split(x)[0])) - pole_radius) / (1.0 - pole_radius))
    return LoopFigures(float(data.nominal_rms), float(data.passive_rms), v)


def _pulled_poles(mc: ModalController, x: np.ndarray, radius: float) -> np.ndarray:
    """The modal parameters `x` with every pole beyond `radius` moved radially onto it (a real pole
    ``a → radius · sign(a)``, a complex pair ``(α, β) → (α, β) · radius / |α + jβ|``); ``B`` and ``D`` kept,
    so each mode keeps its residue and the controller changes only near the moved poles' frequencies."""
    n = mc.n
    a = mc.split(x)[0]
    xn = x.copy()
    k = 0
    for b in mc.blocks:
        r = float(np.hypot(a[k], a[k + 1])) if b == 2 else abs(float(a[k]))
        if r > radius:
            xn[k:k + b] = a[k:k + b] * (radius / r)
        k += b
    assert xn.shape == x.shape and np.array_equal(xn[n:], x[n:])
    return xn


# =============================================================================================
# one convex step
# =============================================================================================
def _apply_step(x: np.ndarray, y: np.ndarray, n: int) -> np.ndarray:
    """The modal parameters ``x`` (layout of :meth:`ModalController.split`: ``a`` (n), ``B`` (n·4), ``D``
    (4)) moved by a step ``y = (ΔB (n·4), Δa (n), ΔD (4))`` (the SOCP's variable layout)."""
    xn = x.copy()
    xn[:n] += y[4 * n:5 * n]
    xn[n:5 * n] += y[:4 * n]
    xn[5 * n:] += y[5 * n:]
    return xn


def _step_of(x: np.ndarray, xn: np.ndarray, n: int) -> np.ndarray:
    """The step ``y`` that :func:`_apply_step` turns ``x`` into ``xn``."""
    dx = xn - x
    return np.concatenate([dx[n:5 * n], dx[:n], dx[5 * n:]])


def _row_backoff(R: np.ndarray, Mpinv: np.ndarray, trust: float, backoff: float) -> np.ndarray:
    """Back-off per linear row ``R_i y ≤ r_i``: `backoff`, but at most half of what the trust region
    can move the row (``trust ‖R_i M⁺‖``), so that a sample no step can move (a peak set before the
    first command acts, a bound the actuator barely reaches) is not made infeasible by it."""
    reach = trust * np.linalg.norm(R @ Mpinv, axis=1)
    return np.minimum(backoff, 0.5 * reach)


def _pulse_rows(data: LimitData, M: np.ndarray,
                pulse_shift: Sequence[tuple[np.ndarray, np.ndarray]] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The linear model of every stored pulse sample as rows ``R y ≤ r`` in the step ``y`` (``M``: step to
    scaled basis coefficients), relative to each signal's limit: ``R y - r`` is the predicted relative
    violation of each bound of :func:`_design_bounds`, the rule of :func:`_figures` (so the largest entry at
    ``y = 0`` is the figures' worst pulse violation). `pulse_shift` moves the bounds (:func:`_step`)."""
    ny = M.shape[1]
    rows, rhs = [], []
    for k_p, pd in enumerate(data.pulses):
        vh, vl = _violations(pd, None, data.decay_fraction, design=True)  # the figures' own residuals
        zu, zl = np.abs(pd.upper)[:, None], np.abs(pd.lower)[:, None]
        if pulse_shift is not None:  # the upper bounds lowered, the lower raised
            vh, vl = vh + pulse_shift[k_p][0] / zu, vl + pulse_shift[k_p][1] / zl
        ZM = pd.Z @ M
        rows += [(ZM / zu[:, :, None]).reshape(-1, ny), (-ZM / zl[:, :, None]).reshape(-1, ny)]
        rhs += [(-vh).ravel(), (-vl).ravel()]
    R = np.vstack(rows) if rows else np.zeros((0, ny))
    r = np.concatenate(rhs) if rhs else np.zeros(0)
    return R, r


def _step(data: LimitData, V: np.ndarray, mc: ModalController, x: np.ndarray, trust: float, *,
          penalty: float, pole_radius: float, solver_tol: float, backoff: float = 0.0,
          elastic: bool = True,
          robust: Sequence[tuple[SensitivityData, control.StateSpace, np.ndarray | None, RobustPoint]] = (),
          pulse_shift: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
          cone_shift: Mapping[str, float] | None = None,
          limits: Sequence[tuple[LimitData, Sequence[tuple[np.ndarray, np.ndarray]] | None,
                                 Mapping[str, float] | None]] = (),
          ) -> tuple[np.ndarray, float, float]:
    """Solve the elastic trust-region SOCP at the controller `x`; returns ``(x_new, predicted comfort,
    predicted slack)``.  Every relative bound is tightened by `backoff` (the expected second-order
    error of the linearization over the step).  ``elastic=True``: one slack ``e ≥ 0`` relaxes every
    bound (relative; a start that violates some).  ``elastic=False`` (a start that holds every bound):
    the slack ``λ ∈ [0, 1]`` gives back only a share of each bound's back-off, never more than the
    bound itself (the spec's bounds are hard), and every bound that a step can move is tightened by
    :data:`_HARD_BACKOFF` more, which is not given back; the returned slack is ``λ · backoff``.
    `robust`: per further point (:class:`RobustPoint`), its input-sensitivity data, sampled truck and the map
    from the step to its scaled coefficients (None: the problem's own, a point that shares the controller),
    bounded as the problem's own.
    `pulse_shift`: per pulse, ``(up, down)`` arrays of the stored samples' shape by which the upper
    bounds are lowered and the lower bounds raised (a second-order correction, :func:`_pulse_shift`);
    `cone_shift`: per k·σ / noise-force cone, the amount by which its bound is lowered (:func:`_cone_shift`).
    `limits`: per further load whose every limit is held (``limit_loads`` of :func:`refine_realized`), its
    data (built around the same controller with the same basis, so the same map from the step to the
    coefficients) and its own `pulse_shift` and `cone_shift` (None: none): its k·σ and noise-force cones,
    pulse rows and input sensitivity are bounded as the problem's own; the objective stays `data`'s comfort.

    Raises
    ------
    SolverError
        Clarabel fails or returns a status other than optimal.
    """
    n, N = mc.n, data.basis.size
    M = (V / data.scale[:, None, None]).reshape(4 * N, -1)  # y -> scaled coefficients (layout i*N + k)
    ny = M.shape[1]
    Mpinv = np.linalg.pinv(M)
    y, t, e = cp.Variable(ny), cp.Variable(), cp.Variable(nonneg=True)
    xq = M @ y
    hard = 0.0 if elastic else _HARD_BACKOFF
    cons = [cp.norm(xq, 2) <= trust, _soc(t, data.cones[0], data.passive_rms, xq)]
    if not elastic:
        cons.append(e <= 1.0)  # e is λ: the share of the back-off given back
    held = [(data, pulse_shift, cone_shift)] + list(limits)  # every load whose every limit is held
    for dl, _ps, cs in held:
        if dl.basis.size != N or not np.array_equal(dl.scale, data.scale):
            raise ParameterError("the data of every held load must share the problem's basis and scaling")
        for c in dl.cones[1:]:
            m = _margin(dl, c)  # 0 where the bound is the passive truck's own σ: no back-off there either
            bc = backoff if m > 0 else 0.0
            lhs = 1.0 + e if elastic else 1.0 + e * (bc / (1.0 - bc))
            hc = hard if m > 0 else 0.0
            sub = 0.0 if cs is None else float(cs.get(c.name, 0.0))
            cons.append(_soc(lhs, c, max(c.bound * (1.0 - m) * (1.0 - bc) * (1.0 - hc) - sub, 1e-12 * c.bound), xq))
    # |S| <= M as |1 - K G| >= 1/M: the return difference d = 1 - K G is affine in K (exact in ΔB; the
    # Youla data give ΔS = S0 Q H_yv, i.e. Δd = -(M x) / S0²); the reverse-convex bound is replaced by
    # its tangent half-plane at the current d0 (an inner, i.e. safe, approximation). One set per load:
    # the problem's own, and those of `robust` (other loads at which the loop must stay robust)
    sets = [(dl.sensitivity, dl.Gd, None, RobustPoint(float(dl.problem.load)))
            for dl, _ps, _cs in held if dl.sensitivity is not None] + list(robust)
    sens = []
    for sd, Gd, Mset, point in sets:
        d0 = 1.0 / sd.s0
        u = d0 / np.abs(d0)
        Md = -(sd.M @ (M if Mset is None else Mset)) / (sd.s0**2)[:, None]
        proj = (np.conj(u)[:, None] * Md).real
        base = (np.conj(u) * d0).real  # = |d0|
        sm = sd.bound * (1.0 - DESIGN_MARGIN)
        bs = _row_backoff(proj * sm, Mpinv, trust, backoff) if backoff > 0 else np.zeros(sd.omega.size)
        bs = np.asarray(bs, dtype=float) * np.ones(sd.omega.size)
        hs = _row_backoff(proj * sm, Mpinv, trust, hard) if hard > 0 else np.zeros(sd.omega.size)
        corr = cp.Parameter(sd.omega.size, nonneg=True, value=np.zeros(sd.omega.size))  # the correction below
        if elastic:  # |S| <= sm (1 + e) / (1 + bs + corr)
            cons.append(proj @ y + base >= cp.multiply((1.0 + bs + corr) / sm, cp.inv_pos(1.0 + e)))
        else:  # |S| <= sm / (1 + bs (1 - λ) + hs + corr)
            cons.append(proj @ y + base >= (1.0 + bs + hs - e * bs + corr) / sm)
        pts = np.exp(1j * sd.omega * mc.Ts)
        names = list(Gd.output_labels)
        Gyu = frequency_response(Gd, pts)[:, [names.index(m_) for m_ in MEASUREMENTS], 3]
        sens.append((pts, Gyu, sm, bs, hs, corr, point))
    a = mc.split(x)[0]
    da = y[4 * n:5 * n]
    k = 0
    for b in mc.blocks:
        # exact in Δa: the back-off only keeps it level with the others
        # (less 1e-6: the radius is a design-side bound, held strictly despite the solver's tolerance)
        rmax = pole_radius - _POLE_SLACK + (1.0 - pole_radius) * ((e - backoff) if elastic
                                                                  else (e - 1.0) * backoff - hard)
        if b == 1:
            cons += [a[k] + da[k] <= rmax, a[k] + da[k] >= -rmax]
        else:
            cons.append(cp.norm(cp.hstack([a[k] + da[k], a[k + 1] + da[k + 1]])) <= rmax)
        k += b
    blocks = [_pulse_rows(dl, M, ps) for dl, ps, _cs in held]
    R, r = np.vstack([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks])
    brow = _row_backoff(R, Mpinv, trust, backoff) if (R.size and backoff > 0) else np.zeros(r.size)
    hrow = _row_backoff(R, Mpinv, trust, hard) if (R.size and hard > 0) else np.zeros(r.size)
    r = r - brow - hrow
    keep = np.zeros(r.size, dtype=bool)
    near = np.flatnonzero(-r > -_CUT_NEAR)
    keep[near[np.argsort(r[near])[:_CUT_ROWS]]] = True
    options = {"tol_gap_abs": solver_tol, "tol_gap_rel": solver_tol, "tol_feas": solver_tol, "max_iter": 400}

    def candidate(yv: np.ndarray) -> np.ndarray:
        return _apply_step(x, yv, n)

    yv = np.zeros(ny)
    for _correction in range(_SENS_CORRECTIONS + 1):
        for _round in range(_CUT_ROUNDS):
            give = e if elastic else e * brow[keep]
            extra = [R[keep] @ y <= r[keep] + give] if keep.any() else []
            # feasible start: giving back the whole back-off costs `backoff` in comfort ratio (a safety
            # preference, not a bound: at the penalty's price the step gave up 10 % comfort for it, measured)
            prob = cp.Problem(cp.Minimize(t + (penalty * e if elastic else backoff * e)), cons + extra)
            try:
                prob.solve(solver=cp.CLARABEL, **options)
            except cp.error.SolverError as exc:
                raise SolverError(f"Clarabel failed on the refinement step: {exc}", status="error") from exc
            if prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or y.value is None:
                raise SolverError(f"Clarabel returned status {prob.status!r} on the refinement step",
                                  status=prob.status)
            yv = np.asarray(y.value, dtype=float)
            excess = R @ yv - r - (float(e.value) if elastic else float(e.value) * brow)
            new = np.flatnonzero((excess > _CUT_TOL) & ~keep)
            if new.size == 0:
                break
            keep[new[np.argsort(-excess[new])[:_CUT_ROWS]]] = True
        if not sens:
            break
        # second-order correction of the sensitivity, the least linear bound: its exact value at the
        # candidate costs one frequency response; where it exceeds the bound the step is re-solved with
        # those points backed off by the excess
        ev, any_over = float(e.value), False
        for pts, Gyu, sm, bs, hs, corr, point in sens:
            Kz = mc.response(point.params(candidate(yv))[None], pts)[0]
            s_true = np.abs(1.0 / (1.0 - np.einsum("zk,zk->z", Kz, Gyu)))
            ratio = (s_true * (1.0 + bs + corr.value) / (sm * (1.0 + ev)) if elastic
                     else s_true * (1.0 + bs * (1.0 - ev) + hs + corr.value) / sm)
            over = ratio > 1.0 + 1e-3
            if over.any():
                any_over = True
                corr.value = np.where(over, corr.value + (ratio - 1.0) + 2e-3, corr.value)
        if not any_over:
            break
    return candidate(yv), float(t.value) * float(data.passive_rms), float(e.value) * (1.0 if elastic else backoff)


# =============================================================================================
# the stage
# =============================================================================================
@dataclass(frozen=True)
class RefineStep:
    """One step: trust radius, predicted (linearized) comfort and slack, the candidate's exact figures
    (None when its loop is unstable or the step failed) and whether it was accepted."""

    iteration: int
    trust: float
    predicted: float
    slack: float
    figures: LoopFigures | None
    accepted: bool
    seconds: float
    note: str = ""


@dataclass(frozen=True)
class RefineVerification:
    """The independent check of one returned candidate (:func:`synth.benchmark.evaluate.evaluate` on the
    problem's load, road and pulses: a finer grid and a longer horizon than the stage's stored one).

    Attributes
    ----------
    after_step : int
        Number of steps taken when it ran.
    worst_peak_ratio : float
        Largest pulse peak over its effective limit (≤ 1: every pulse limit held, no tolerance).
    worst_peak : str
        Which figure and pulse.
    worst_sigma_ratio : float
        Largest k·σ over its bound (the stage's k·σ rule, reported; where the bound is the passive
        truck's own σ a design may sit on it).
    passed : bool
        Every limit of the evaluation held, the Table 7 power references apart (no tolerance).
    tightened : tuple of str
        The pulse margins raised for the next round (empty when it passed).
    load : float or None
        The load it checked (None: a round's record over several loads, ``limit_loads``).
    loads : tuple of RefineVerification
        A round's record over several loads: one check per held load (the problem's first); its own
        figures are then the worst over them (`worst_peak` naming its load, ``"… (load 0.25)"``), `passed`
        that every one passed and `tightened` every raised margin, each prefixed ``"load 0.25: "``. Empty
        for one load (the record is then that load's check).
    """

    after_step: int
    worst_peak_ratio: float
    worst_peak: str
    worst_sigma_ratio: float
    passed: bool
    tightened: tuple[str, ...] = ()
    load: float | None = None
    loads: tuple[RefineVerification, ...] = ()


@dataclass(frozen=True)
class RefineResult:
    """Result of :func:`refine_realized`.

    Attributes
    ----------
    controller : control.StateSpace
        The refined discrete controller (same order and sample time as the start).
    start, final : LoopFigures
        Figures of the start and of the returned controller (against the last round's margins).
    steps : tuple of RefineStep
    penalty : float
        Of the merit.
    seconds : float
    verifications : tuple of RefineVerification
        The independent checks of the candidate at the end of each round (empty with ``verify=False``
        or when the stage ended infeasible on its own model).
    """

    controller: control.StateSpace
    start: LoopFigures
    final: LoopFigures
    steps: tuple[RefineStep, ...]
    penalty: float
    seconds: float
    verifications: tuple[RefineVerification, ...] = ()

    @property
    def improved(self) -> bool:
        """The returned controller's merit is below the start's."""
        return self.final.merit(self.penalty) < self.start.merit(self.penalty)

    @property
    def verified(self) -> bool | None:
        """The last independent check passed (None: none ran)."""
        return self.verifications[-1].passed if self.verifications else None


def _pulse_shift(data: LimitData, V: np.ndarray, mc: ModalController, x: np.ndarray, xn: np.ndarray,
                 new: LimitData) -> list[tuple[np.ndarray, np.ndarray]]:
    """Second-order correction of the pulse rows after a step ``x → xn``: per pulse, how far the
    candidate's true stored responses (``new``, its own data) lie beyond the linear prediction of the
    current data, ``(max(z - ẑ, 0), max(ẑ - z, 0))``. Re-solving with the bounds moved by them makes the
    linear model exact at the candidate (the second-order correction step of SQP)."""
    N = data.basis.size
    xq = (V / data.scale[:, None, None]).reshape(4 * N, -1) @ _step_of(x, xn, mc.n)
    out = []
    for pd, pn in zip(data.pulses, new.pulses):
        d = pn.z0 - (pd.z0 + pd.Z @ xq)
        out.append((np.maximum(d, 0.0), np.maximum(-d, 0.0)))
    return out


def _cone_shift(data: LimitData, V: np.ndarray, mc: ModalController, x: np.ndarray, xn: np.ndarray,
                new: LimitData) -> dict[str, float]:
    """Second-order correction of the k·σ and noise-force cones after a step ``x → xn``: per cone, how far the
    candidate's true value (``new``, its own data) lies above the linear prediction of the current data
    (a bound the passive truck owns has no margin to absorb it: the steps of the θ = 0 knot landed
    +1e-6 ... +5e-3 beyond the rear tire σ, every one refused)."""
    N = data.basis.size
    xq = (V / data.scale[:, None, None]).reshape(4 * N, -1) @ _step_of(x, xn, mc.n)
    x0 = np.zeros(4 * new.basis.size)
    return {c.name: max(cn.value(x0) - c.value(xq), 0.0) for c, cn in zip(data.cones[1:], new.cones[1:])}


def _point_sensitivity(point: RobustPoint, problem: LimitProblem, Gd: control.StateSpace, mc: ModalController,
                       x: np.ndarray, data: LimitData) -> tuple[SensitivityData, np.ndarray | None]:
    """The input-sensitivity data of a robust point for the refined controller's `x` (the problem's data
    `data` around it), and the map from the step ``y`` to the point's scaled coefficients: None for a
    point that shares the controller (the problem's own map), else ``weight`` times the point's own
    directions (:func:`_directions` at ``point.params(x)``), so that ``S ≈ s0 + M_S (M_p y)`` to first
    order at the point."""
    if point.shared:
        return _sensitivity_data(problem, Gd, mc.to_ss(x), data.basis, data.scale, at_poles=True), None
    xp = point.params(x)
    bp, Vp = _directions(mc, xp)
    Mp = float(point.weight) * (Vp / data.scale[:, None, None]).reshape(4 * bp.size, -1)
    return _sensitivity_data(problem, Gd, mc.to_ss(xp), bp, data.scale, at_poles=True), Mp


def _accept(cur: LoopFigures, fig: LoopFigures | None, penalty: float) -> bool:
    """Acceptance of a candidate: from a start that violates a bound, a lower merit; once every bound
    holds, only a candidate that holds every bound too, with less comfort RMS (a feasible iterate is
    never traded for a slightly infeasible one, whatever the comfort it buys)."""
    if fig is None:
        return False
    if cur.violation <= 0.0:
        return fig.violation <= 0.0 and fig.comfort < cur.comfort
    return fig.merit(penalty) < cur.merit(penalty)


def _sigma_tightened(data: LimitData, ev: Any, factors: Mapping[str, float]) -> tuple[dict[str, float], list[str]]:
    """New bound factors of the σ cones whose stochastic limit the evaluation `ev` found exceeded.

    A σ bound that is the passive truck's own σ carries no design margin (the rear actuator may be
    unable to lower it), so a design can sit on it; the evaluation then compares with the passive
    truck's figure by another path and finds it exceeded by rounding (measured: a vertex knot at load
    0.25, the rear tire at 1.0000 of the passive σ, exceedance probability above the passive one). The
    bound of such a cone is lowered by twice its verified excess plus 3e-4 (the pulses' rule).
    """
    L, road = float(data.problem.load), data.problem.road
    out, changed = dict(factors), []
    for c in data.cones[1:]:
        if c.kind != "sigma":
            continue
        sname = c.name[len("sigma_"):]
        failed = [f for f in ev.figures if f.passed is False and f.scenario.road == road
                  and f.name in (f"prob_{sname}", f"rms_{sname}")]
        if not failed:
            continue
        r = float(ev.figure(f"rms_{sname}", load=L, road=road).value) / float(c.bound)
        cut = min(2.0 * max(r - 1.0, 0.0) + 3e-4, 0.5)
        out[c.name] = float(out.get(c.name, 1.0) * (1.0 - cut))
        changed.append(f"{c.name}: verified {r:.6f} of its bound ({failed[0].name} exceeded), bound x {1.0 - cut:.6f}")
    return out, changed


def _with_margins(data: LimitData, margins: Mapping[str, tuple[np.ndarray, np.ndarray]],
                  sigma: Mapping[str, float] | None = None) -> LimitData:
    """`data` with the pulse design margins of `margins` (per pulse: upper, lower), the larger of the two
    per signal (a rebuilt model starts from the default margins), and the σ cones' bounds times the
    factors of `sigma` (:func:`_sigma_tightened`)."""
    if sigma:
        data = dataclasses.replace(data, cones=tuple(
            dataclasses.replace(c, bound=c.bound * sigma[c.name]) if c.name in sigma else c for c in data.cones))
    if not margins:
        return data
    out = []
    for pd in data.pulses:
        if pd.pulse in margins:
            mu, ml = _pulse_margins(pd)
            au, al = margins[pd.pulse]
            pd = dataclasses.replace(pd, margin_upper=np.maximum(mu, au), margin_lower=np.maximum(ml, al))
        out.append(pd)
    return dataclasses.replace(data, pulses=tuple(out))


@dataclass(frozen=True, eq=False)
class _HeldLoad:
    """A load at which :func:`refine_realized` holds every limit: the problem's own load (first) or one of its
    ``limit_loads``. Its problem, the plant's responses on its grid (kept across rebuilds), the pulse margins
    and σ-bound factors its independent checks raised (kept across rebuilds: :func:`_with_margins`, mutated
    by the check of this load only) and the suffix of its names in the figures (none for the problem's own
    load, ``@<load>`` for a further one)."""

    problem: LimitProblem
    suffix: str = ""
    cache: ResponseCache = dataclasses.field(default_factory=ResponseCache)
    margins: dict[str, tuple[np.ndarray, np.ndarray]] = dataclasses.field(default_factory=dict)
    sigma: dict[str, float] = dataclasses.field(default_factory=dict)


def _held_loads(problem: LimitProblem, limit_loads: Sequence[float],
                robust_loads: Sequence[float]) -> tuple[_HeldLoad, ...]:
    """The problem's own load, then one :class:`_HeldLoad` per entry of `limit_loads` (the problem at that
    load, everything else the same), checked: loads in [0, 1], distinct, none the problem's own load or one
    of `robust_loads` (whose |S| bound a held load has already)."""
    if isinstance(limit_loads, (str, bytes)) or not isinstance(limit_loads, (Sequence, np.ndarray)):
        raise ParameterError(f"limit_loads must be a sequence of loads in [0, 1], got {limit_loads!r}")
    out = [_HeldLoad(problem)]
    seen = {float(problem.load)}
    robust = set()
    for L in robust_loads:
        try:
            robust.add(float(L))
        except (TypeError, ValueError):
            pass  # reported by the robust_loads check
    for i, L in enumerate(limit_loads):
        if isinstance(L, bool) or not isinstance(L, (int, float, np.floating)) or not 0.0 <= float(L) <= 1.0:
            raise ParameterError(f"limit_loads[{i}] must be a load in [0, 1], got {L!r}")
        L = float(L)
        if L == float(problem.load):
            raise ParameterError(f"limit_loads[{i}] = {L:g} is the problem's own load (problem.load = "
                                 f"{float(problem.load):g}), whose limits are held anyway: give further loads only")
        if L in seen:
            raise ParameterError(f"limit_loads[{i}] = {L:g} is given twice: each load once")
        if L in robust:
            raise ParameterError(f"limit_loads[{i}] = {L:g} is also in robust_loads: a load whose limits are held "
                                 "is bounded in |S| already, give it in one of the two only")
        seen.add(L)
        out.append(_HeldLoad(dataclasses.replace(problem, load=L), suffix=f"@{L:g}"))
    return tuple(out)


def _round_record(records: Sequence[RefineVerification], held: Sequence[_HeldLoad]) -> RefineVerification:
    """One round's check over several held loads: the worst pulse peak and k·σ ratio over them (the pulse
    named with its load's suffix), passed iff every load passed, every raised margin (prefixed by its load)."""
    k = int(np.argmax([r.worst_peak_ratio for r in records]))
    return RefineVerification(
        records[0].after_step, records[k].worst_peak_ratio, records[k].worst_peak + f" (load {held[k].problem.load:g})",
        max(r.worst_sigma_ratio for r in records), all(r.passed for r in records),
        tuple(f"load {hl.problem.load:g}: {c}" for r, hl in zip(records, held) for c in r.tightened),
        load=None, loads=tuple(records))


def refine_problem(cfg: Any, Ts: float, *, max_sensitivity: float) -> LimitProblem:
    """The digital limit problem the stage works on: the config's nominal load, road, pulses and
    noise, run at `Ts` with the configured computation delay and the sensitivity bound."""

    base = LimitProblem.from_config(cfg)
    return base.digital(float(Ts), delay_samples=int(cfg.discretization.delay_samples),
                        max_sensitivity=float(max_sensitivity))


def refine_realized(
    K: control.StateSpace,
    problem: LimitProblem,
    *,
    iterations: int = 20,
    trust: float = 0.3,
    penalty: float = 30.0,
    pole_radius: float = 0.998,
    min_trust: float = 1e-3,
    max_seconds: float | None = None,
    solver_tol: float = 1e-8,
    verify: bool = True,
    verify_rounds: int = 2,
    round_iterations: int | None = None,
    quantizers: Any = None,
    structure: ModalController | None = None,
    robust_loads: Sequence[float] = (),
    robust_points: Sequence[RobustPoint] = (),
    limit_loads: Sequence[float] = (),
    second_order: bool = True,
    pull_poles: bool = False,
    restore: bool = False,
    progress: Callable[[str], None] | None = None,
) -> RefineResult:
    """Refine a realized discrete controller by trust-region sequential convex programming.

    Parameters
    ----------
    K : control.StateSpace
        Discrete controller ``u = K y`` at ``problem.sample_time`` (4 measurements, 1 force), e.g. the
        pipeline's Tustin realization; its sampled loop with the delay must be stable.
    problem : LimitProblem
        A digital problem (:meth:`LimitProblem.digital`) with ``max_sensitivity`` set.
    iterations : int
        Convex steps of the first round (each one SOCP and one build of the exact loop data).
    trust : float
        Initial trust radius on the normalized coefficients.
    penalty : float
        Weight of the worst relative violation in the merit and of the elastic slack in each step.
    pole_radius : float
        Bound on every controller pole radius (a stable controller does not wind up when a 12-bit
        converter clips; the start may violate it, the merit counts it).
    min_trust : float
        End a round when the trust radius falls below this.
    max_seconds : float, optional
        Stop after the step that passes this wall time (no further round either).
    solver_tol : float
        Clarabel's gap and feasibility tolerances.
    verify : bool
        At the end of a round that holds every bound of the stage's model, check the candidate
        independently (:func:`synth.benchmark.evaluate.evaluate`: the pulses on a finer grid and a
        longer horizon, the k·σ bounds). Where a pulse limit is exceeded, its design margin is raised
        (:func:`synth.benchmark.limit.drivers.tightened`) and another round starts from the candidate.
    verify_rounds : int
        Further rounds after a failed check (at most).
    round_iterations : int, optional
        Steps of each further round (default ``max(5, iterations // 3)``).
    quantizers : mapping, optional
        The converters the check puts in the loop (:func:`synth.benchmark.spec.measurement_quantizers`),
        as the pipeline's evaluation does: their rounding moves a pulse peak by up to about 1e-5 m, which
        a linear check does not see (measured: two loaded limits exceeded by 1e-5 m after a linear check
        passed). None: linear measurements.
    structure : synth.benchmark.tune.ModalController, optional
        Refine in this modal structure (its blocks and fixed output row ``C``; `K` must have that ``A``
        form and ``C``, as :func:`synth.benchmark.tune.tune`'s ``structure=``), e.g. a knot of a
        vertex-form schedule, so that the result still interpolates with the other knots. Default: the
        real modal form of `K` itself.
    robust_loads : sequence of float
        Further loads at which every candidate's sampled loop with the delay must be stable and its
        input-sensitivity peak within ``problem.max_sensitivity`` (bounded in every step as the problem's
        own; a candidate unstable there is rejected): a design for one load that stays robust at the
        others. The start must be stable there.
    robust_points : sequence of RobustPoint
        As `robust_loads`, at loads where the controller is an affine function of the refined one's
        parameters (the interior loads of a vertex-form schedule beside the refined knot); the start must
        be stable there too.
    limit_loads : sequence of float
        Further loads (in [0, 1], distinct, none equal to ``problem.load`` or in `robust_loads`) at which
        every candidate must hold every limit the problem's own load holds: each load's own pulse rows,
        k·σ and noise-force cones (its own :class:`LimitData`, built around the same controller with the
        same parameter directions, its own passive truck and bounds) and the input-sensitivity bound, in
        every step, in the figures (names with the suffix ``@load``, e.g. ``pulse_huge@0.25``, so the worst
        violation covers every load), in the second-order corrections and in the independent check at
        the end of a round, which passes only if every load's check passes (a failed load raises its
        own margins only). The objective stays the comfort RMS at ``problem.load``. The start must be
        stable at each of them.
    second_order : bool
        When a step from a feasible controller lands just beyond an active pulse bound (worst violation
        below 2 %) with less comfort RMS, re-solve it once with the pulse bounds moved by the candidate's
        true second-order error (:func:`_pulse_shift`), and the k·σ / noise-force bounds by theirs
        (:func:`_cone_shift`), and take that candidate if it is accepted.
    pull_poles : bool
        Before the first step, where a controller pole lies beyond `pole_radius`: move those poles radially
        onto the bound (:func:`_pulled_poles`, residues kept) and start from that controller if its loop is
        stable (at every robust load too) and its merit is lower (recorded as the first step, note
        ``"poles pulled in"``). The elastic steps move a pole near the unit circle badly (its direction
        ``C R² B`` is huge there, the trust region allows a tiny move): measured on the exact Riccati H2
        start of the default (radius 1.0016), the elastic steps end with the pole at 1.0001 (one slack for
        every bound: −30 % comfort with the pulse bounds at twice their limits; the pole bound with a slack
        of its own: the other bounds held, the pole stuck), pulled in they hold every bound in 10 steps.
    restore : bool
        While the worst violation is positive but below 2 %, try the step that holds every bound (the
        feasible phase's step) first, the elastic one only where that is infeasible: with one slack for
        every bound the elastic step may keep a small slack that buys more comfort than its penalty
        costs (measured: +0.0002 on the pulses for 14 steps).
    progress : callable, optional
        Called with one line per step.

    Returns
    -------
    RefineResult
        From a start that violates a bound, never a worse merit than the start; once a candidate holds
        every bound, only candidates that hold every bound (and lower the comfort RMS) are accepted.

    Raises
    ------
    ParameterError
        A continuous controller, a sample time other than the problem's, a continuous problem or one
        without a sensitivity bound, or settings out of range.
    UnstableError
        The start's sampled loop with the delay is unstable.
    """
    if problem.sample_time is None or problem.max_sensitivity is None:
        raise ParameterError("refine_realized needs a digital problem with a sensitivity bound "
                             "(LimitProblem.digital(Ts, max_sensitivity=M))")
    if not K.isdtime(strict=True) or abs(float(K.dt) - problem.sample_time) > 1e-9 * problem.sample_time:
        raise ParameterError(f"the controller must be discrete at the problem's Ts = {problem.sample_time} s, "
                             f"got dt = {K.dt!r}")
    for name, val in (("iterations", iterations), ("verify_rounds", verify_rounds)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or val < 0:
            raise ParameterError(f"{name} must be an integer >= 0, got {val!r}")
    if round_iterations is not None and (isinstance(round_iterations, bool) or not isinstance(
            round_iterations, (int, np.integer)) or round_iterations < 1):
        raise ParameterError(f"round_iterations must be an integer >= 1 or None, got {round_iterations!r}")
    for name, val, lo, hi in (("trust", trust, 0.0, math.inf), ("penalty", penalty, 0.0, math.inf),
                              ("pole_radius", pole_radius, 0.0, 1.0), ("min_trust", min_trust, 0.0, trust)):
        if not (isinstance(val, (int, float)) and math.isfinite(val) and lo < val and (val < hi or hi == math.inf)):
            raise ParameterError(f"{name} must be in ({lo}, {hi}), got {val!r}")
    say = progress or (lambda msg: None)
    t0 = time.perf_counter()
    if structure is None:
        mc, x = ModalController.from_ss(K)
    else:
        from synth.benchmark.tune import _structure_params

        mc, x = structure, _structure_params(structure, K)
    held = _held_loads(problem, limit_loads, robust_loads)  # the problem's own load first, then limit_loads

    for L in robust_loads:
        if isinstance(L, bool) or not isinstance(L, (int, float, np.floating)) or not 0.0 <= float(L) <= 1.0:
            raise ParameterError(f"robust_loads must be loads in [0, 1], got {L!r}")
    robust_models = []  # (point, problem, sampled truck with the delay) per robust point
    for pt in [RobustPoint(float(L)) for L in robust_loads] + list(robust_points):
        if not isinstance(pt, RobustPoint):
            raise ParameterError(f"robust_points must be RobustPoint values, got {pt!r}")
        if pt.offset is not None and pt.offset.shape != x.shape:
            raise ParameterError(f"RobustPoint at load {pt.load:g}: offset has {pt.offset.size} parameters, the "
                                 f"controller's modal structure {x.size}")
        pL = dataclasses.replace(problem, load=float(pt.load))
        robust_models.append((pt, pL, truck_plants(pL)[1]))
    if len({pt.key for pt, _p, _G in robust_models}) != len(robust_models):
        raise ParameterError(f"robust loads must be distinct, got {[pt.load for pt, _p, _G in robust_models]}")

    def build(xc: np.ndarray, passives: Sequence[Any]) -> tuple[tuple[LimitData, ...], np.ndarray, tuple]:
        basis, V = _directions(mc, xc)  # the directions depend on the controller only: one basis for every load
        Kx = mc.to_ss(xc)
        raw = [prepare(hl.problem, basis, nominal=Kx, passive=pas, compress="gram", cache=hl.cache,
                       sensitivity_at_poles=True) for hl, pas in zip(held, passives)]
        rob = []
        for pt, pL, GdL in robust_models:
            xp = pt.params(xc)
            Kp = Kx if pt.shared else mc.to_ss(xp)
            rho_L = float(np.max(np.abs(np.linalg.eigvals(_nominal_loop(GdL, Kp)["A"]))))
            if rho_L >= 1.0:
                raise UnstableError(f"the sampled loop with the delay is unstable at load {pt.load:g} "
                                    f"(spectral radius {rho_L:.6f})")
            sd, Mp = _point_sensitivity(pt, pL, GdL, mc, xc, raw[0])
            rob.append((pt, sd, GdL, Mp))
        return tuple(_with_margins(d, hl.margins, hl.sigma) for hl, d in zip(held, raw)), V, tuple(rob)

    def figs(ds: Sequence[LimitData], xc: np.ndarray, rob: tuple) -> LoopFigures:
        f = _figures(ds[0], mc, xc, pole_radius, robust=tuple((pt.key, sd) for pt, sd, _G, _M in rob))
        v = dict(f.violations)
        for hl, d in zip(held[1:], ds[1:]):  # every limit of a further held load, named with its suffix
            v.update({k + hl.suffix: val for k, val in _figures(d, mc, xc, pole_radius).violations.items()
                      if k != "pole_radius"})
        # the input-sensitivity peaks also by slycot's L∞ norm (ab13dd) of the sampled loop, the larger of
        # it and the refined grid's: the grid alone had missed an unloaded peak, 2.513 for 2.5
        Kx = mc.to_ss(xc)
        for key, G, sd, Kp in [("sensitivity" + hl.suffix, d.Gd, d.sensitivity, Kx)
                               for hl, d in zip(held, ds) if d.sensitivity is not None] + [
                (pt.key, G, sd, Kx if pt.shared else mc.to_ss(pt.params(xc))) for pt, sd, G, _M in rob]:
            v[key] = max(v[key], input_sensitivity_norm(Kp, G) / sd.bound - 1.0)
        return LoopFigures(f.comfort, f.passive, v)

    def out_of_time() -> bool:
        return max_seconds is not None and time.perf_counter() - t0 > max_seconds

    datas, V, rob = build(x, [None] * len(held))  # raises UnstableError for an unstable start loop
    passives = tuple(d.model.passive for d in datas)
    start = cur = figs(datas, x, rob)
    say(f"refining: start comfort {start.comfort:.4f} ({start.improvement:+.1%}), worst violation "
        f"{start.violation:+.3f}, merit {start.merit(penalty):.4f}"
        + (f"; every limit held at loads {[float(hl.problem.load) for hl in held]}" if len(held) > 1 else ""))
    steps: list[RefineStep] = []
    if pull_poles and start.violations["pole_radius"] > 0.0:
        ts = time.perf_counter()
        xp = _pulled_poles(mc, x, pole_radius - _POLE_SLACK)
        try:
            dp, Vp, robp = build(xp, passives)
            fp = figs(dp, xp, robp)
        except (UnstableError, ParameterError) as exc:
            fp, note = None, f"poles pulled in: {exc}"
        else:
            note = "poles pulled in"
        ok = fp is not None and fp.merit(penalty) < cur.merit(penalty)
        steps.append(RefineStep(0, 0.0, math.nan, math.nan, fp, ok, time.perf_counter() - ts, note))
        say(f"  poles beyond {pole_radius:g} pulled onto it: " + (
            note if fp is None else f"comfort {fp.comfort:.4f} ({fp.improvement:+.1%}), violation "
            f"{fp.violation:+.4f} ({max(fp.violations, key=fp.violations.get)}), merit {fp.merit(penalty):.4f}")
            + (" accepted" if ok else " rejected"))
        if ok:
            x, datas, V, cur, rob = xp, dp, Vp, fp, robp
    pen = float(penalty)  # the penalty in use: raised near feasibility (:data:`_RAMP_BELOW`), never lowered
    checks: list[RefineVerification] = []
    rho = float(trust)
    # second-order error of the linear model, relative violation per unit trust²: measured after
    # every step (actual worst violation minus the predicted one), used to back the next step off
    kappa = 0.0
    budget = int(iterations)
    more = max(5, int(iterations) // 3) if round_iterations is None else int(round_iterations)
    for rnd in range(int(verify_rounds) + 1):
        for _ in range(budget):
            it = len(steps)
            if rho < min_trust or out_of_time():
                break
            ts = time.perf_counter()
            if 0.0 < cur.violation < _RAMP_BELOW:
                # close to feasibility: raise the penalty (never lowered) so that the elastic step stops buying
                # comfort with a residual slack (measured: a knot's elastic steps kept +1e-5 on a pulse bound for
                # 20 steps at the penalty of 30 and ended infeasible; restarted there, every step kept it)
                pen = max(pen, min(_PENALTY_MAX, float(penalty) * _RAMP_BELOW / cur.violation))
            try:
                backoff = min(kappa * rho**2, _MAX_BACKOFF)
                kw = dict(penalty=pen, pole_radius=pole_radius, solver_tol=solver_tol, backoff=backoff,
                          robust=tuple((sd, G, Mp, pt) for pt, sd, G, Mp in rob))
                limits = tuple((d, None, None) for d in datas[1:])
                hold = cur.violation <= 0 or (restore and cur.violation < _RESTORE_MAX)
                try:
                    xn, pred, slack = _step(datas[0], V, mc, x, rho, elastic=not hold, limits=limits, **kw)
                except SolverError:
                    if not hold:
                        raise
                    # the back-off left no room (or, restoring, the bounds cannot all be held yet)
                    xn, pred, slack = _step(datas[0], V, mc, x, rho, elastic=True, limits=limits, **kw)
            except SolverError as exc:
                steps.append(RefineStep(it, rho, math.nan, math.nan, None, False, time.perf_counter() - ts, str(exc)))
                rho *= _SHRINK
                continue
            try:
                dn, Vn, robn = build(xn, passives)
                fig = figs(dn, xn, robn)
                note = ""
            except UnstableError as exc:
                dn = Vn = fig = robn = None
                note = str(exc)
            accepted = _accept(cur, fig, pen)
            if fig is not None:  # predicted worst violation about slack - backoff (the elastic bound)
                kappa = max(0.5 * kappa, (fig.violation - (slack - backoff)) / rho**2)
            # a step that lands just beyond an active bound: re-solve once with the pulse rows and the cones moved
            # by the candidate's true second-order error (and every bound held), and try that candidate instead:
            # from a feasible iterate when the step was refused; while restoring feasibility also when it was
            # accepted (measured: after a raised margin, the elastic steps of the θ = 0 knot converged to
            # +1e-5 beyond the passive-owned rear tire σ bound, where no back-off applies, and ended infeasible).
            # Every held load is corrected by its own error
            restoring = cur.violation > 0.0
            if (second_order and fig is not None and 0.0 < fig.violation < _SOC_MAX
                    and ((not accepted and not restoring and fig.comfort < cur.comfort) or restoring)):
                try:
                    shifts = [(_pulse_shift(d, V, mc, x, xn, d_new), _cone_shift(d, V, mc, x, xn, d_new))
                              for d, d_new in zip(datas, dn)]
                    xs, ps, ss = _step(datas[0], V, mc, x, rho, elastic=False, pulse_shift=shifts[0][0],
                                       cone_shift=shifts[0][1],
                                       limits=tuple((d, sp, sc) for d, (sp, sc) in zip(datas[1:], shifts[1:])), **kw)
                    ds, Vs, robs = build(xs, passives)
                    fs = figs(ds, xs, robs)
                    # while restoring: a corrected candidate that holds every bound beats one just beyond a bound
                    # (whose merit may be lower by the penalty's price of a 1e-5 violation)
                    if _accept(cur, fs, pen) and (not accepted or fs.violation <= 0.0 < fig.violation
                                                  or fs.merit(pen) < fig.merit(pen)):
                        xn, pred, slack, dn, Vn, robn, fig, accepted = xs, ps, ss, ds, Vs, robs, fs, True
                        note = "second-order correction"
                except (SolverError, UnstableError):
                    pass
            steps.append(RefineStep(it, rho, pred, slack, fig, accepted, time.perf_counter() - ts, note))
            say(f"  step {it + 1}: trust {rho:.3g}, predicted {pred:.4f} (slack {slack:.3g}); "
                + ("unstable" if fig is None else f"comfort {fig.comfort:.4f} ({fig.improvement:+.1%}), violation "
                   f"{fig.violation:+.4f} ({max(fig.violations, key=fig.violations.get)})")
                + (" accepted" if accepted else " rejected") + (f" ({note})" if accepted and note else ""))
            if accepted:
                x, datas, V, cur, rob = xn, dn, Vn, fig, robn
                rho *= _GROW
            else:
                rho *= _SHRINK
        if not verify or cur.violation > 0.0:
            break  # nothing to check: the stage's own model still sees a violated bound
        Kx = mc.to_ss(x)
        vers = [_verify(d, Kx, cur.comfort if i == 0 else float(d.nominal_rms), math.inf, quantizers=quantizers)
                for i, d in enumerate(datas)]
        # the spec judges: every limit of the evaluation held (the Table 7 power references apart), at every held
        # load; the k·σ ratio is the stage's own design rule (its bound may be the passive truck's own σ), reported
        oks = [bool(v.stable and v.evaluation is not None and v.evaluation.passed_limits) for v in vers]
        passed = all(oks)
        again = not passed and rnd < int(verify_rounds) and not out_of_time()
        records, new_datas, raised = [], list(datas), False
        for i, (hl, d, ver, ok) in enumerate(zip(held, datas, vers, oks)):
            changed: list[str] = []
            if not ok and ver.evaluation is not None and again:  # only a failed load's margins are raised
                tight, changed = tightened(d, ver.evaluation)
                for pd in tight.pulses:
                    hl.margins[pd.pulse] = tuple(np.array(m, dtype=float) for m in _pulse_margins(pd))
                new_sigma, sigma_changed = _sigma_tightened(d, ver.evaluation, hl.sigma)
                changed = list(changed) + sigma_changed
                new_datas[i] = _with_margins(tight, {}, {k: v / hl.sigma.get(k, 1.0) for k, v in new_sigma.items()})
                hl.sigma.update(new_sigma)
                raised = True
            records.append(RefineVerification(len(steps), float(ver.worst_peak_ratio), str(ver.worst_peak),
                                              float(ver.worst_sigma_ratio), ok, tuple(changed),
                                              load=float(hl.problem.load)))
        if raised:
            datas = tuple(new_datas)
            cur = figs(datas, x, rob)  # the same controller against the raised margins
            rho = max(rho, float(trust) / 3.0)
        check = records[0] if len(records) == 1 else _round_record(records, held)
        checks.append(check)
        for rec, hl in zip(records, held):
            at = f" at load {float(hl.problem.load):g}" if len(held) > 1 else ""
            say(f"  check after {len(steps)} steps{at}: worst pulse peak {rec.worst_peak_ratio:.5f} of its limit "
                f"({rec.worst_peak}), k-sigma {rec.worst_sigma_ratio:.4f}: " + ("held" if rec.passed else "exceeded")
                + (f"; margins raised: {'; '.join(rec.tightened)}" if rec.tightened else ""))
        if passed or not check.tightened:
            break
        budget = more
    Kr = mc.to_ss(x)
    Kr = control.ss(Kr.A, Kr.B, Kr.C, Kr.D, Kr.dt, inputs=list(K.input_labels), outputs=list(K.output_labels),
                    name="K_refined")
    return RefineResult(Kr, start, cur, tuple(steps), float(pen), time.perf_counter() - t0, tuple(checks))
