"""Scheduled (parameter-dependent) discrete controllers ``K(θ)`` and their stability certificate.

A scheduled controller is meant for a measured parameter ``θ`` that is constant (or slowly varying)
during operation, normalized to ``θ ∈ [0, 1]``, e.g. a vehicle's load fraction.  The controller has
one order, one sample time and one real modal structure at every ``θ``:

* ``A(θ)`` block diagonal with 1×1 blocks ``[α]`` and 2×2 blocks ``[[α, β], [-β, α]]``,
* ``B(θ)`` and ``D(θ)`` free, ``C`` fixed,

and its parameter vector ``x(θ) = [a-params (n), B row-major (n·ny), D row-major (nu·ny)]`` is
piecewise linear in ``θ`` over knots ``θ_0 < … < θ_m`` (two knots at 0 and 1: ``x(θ) = x0 + θ x1``).
``A, B, D`` are linear in ``x``, so the controller's matrices are the same piecewise-linear
interpolation of the knot matrices: an embedded target evaluates ``K(θ)`` with one interpolation
(:func:`synth.realize.export.scheduled_controller_to_c`).  This is the tuner's parametrization
(:class:`synth.benchmark.tune.ModalController` uses the same layout for ``nu = 1``).

Stability over an interval (:func:`certify_stability`)
------------------------------------------------------
For a plant family given as a function ``θ ↦`` :class:`synth.lti.sampled.SampledLoop` (hold,
delay, the exact sampled loop of the kernel), the closed-loop transition matrix
``T(θ) = loop_matrix(loop(θ), K(θ))`` is certified Schur on ``[lo, hi]`` as follows.

1. At each grid point ``θ_i`` a norm ``‖X‖_i = ‖W_i X W_i⁻¹‖₂`` in which ``T_i`` contracts,
   of two candidates (per cell the one that reaches farther is used): the modal one,
   ``W_i = V_i⁻¹`` of the eigendecomposition ``T_i = V_i Λ_i V_i⁻¹`` (then ``‖T_i‖_i ≈ ρ(T_i)``;
   not where ``cond(V_i) ≥ 1e12``), and the Lyapunov one, ``W_i = R_i``,
   ``P_i = R_iᵀR_i`` solving ``(T_i/γ_i)ᵀ P_i (T_i/γ_i) − P_i = −I``, ``γ_i = (1 + ρ(T_i)) / 2``.
   The contraction ``c_i = ‖T_i‖_i`` is computed directly from ``W_i T_i W_i⁻¹``.  ``c_i < 1``
   proves ``ρ(T_i) < 1``; and for any ``T``, ``ρ(T) ≤ ‖T‖_i ≤ c_i + ‖T − T_i‖_i`` (an induced
   norm bounds the spectral radius), so every ``T`` within ``r_i = 1 − c_i`` of ``T_i`` in that
   norm is stable.
2. On a cell ``[θ_i, θ_{i+1}]`` of width ``h``, with ``L_i`` a Lipschitz bound of ``T`` in the
   norm ``‖·‖_i`` (and ``L_{i+1}`` in ``‖·‖_{i+1}``), every ``θ`` of the cell lies within
   ``r_i`` of ``T_i`` or within ``r_{i+1}`` of ``T_{i+1}`` when ``r_i / L_i + r_{i+1} / L_{i+1} > h``.
   A cell that fails is bisected (up to ``max_depth`` times).
3. ``L``: a bound the caller proves (argument ``lipschitz``, in the 2-norm, multiplied by
   ``‖W_i‖ ‖W_i⁻¹‖`` to move to the weighted norm), or the largest chord slope of ``T`` over ``substeps``
   sub-intervals of the cell times ``lipschitz_factor`` (default 2).  The chord slope is exact when
   ``T`` is affine on the cell (a plant that does not depend on ``θ``: the controller is linear on
   every cell); for a plant that depends on ``θ`` smoothly it is an **estimate** (the factor covers a
   derivative up to twice the largest sampled chord slope), and the certificate says which was used.
3'. ``proven``: for a plant of the affine-mass class (:mod:`synth.lti.parametric`) no Lipschitz
   constant is needed: ``T(θ_i + δ) = T_i + δ T'_i + R(δ)`` with the exact derivative and a proven
   ``‖S R S⁻¹‖ ≤ r δ²`` on the cell, so ``‖T(θ) − T_i‖_i ≤ |δ| ‖T'_i‖_i + κ_i r δ²``
   (``κ_i = ‖W_i S⁻¹‖ ‖S W_i⁻¹‖``) and the reach of an end is the root of
   ``c_i + |δ| ‖T'_i‖_i + κ_i r δ² = 1`` (capped at the cell's width, where the remainder bound
   holds).  The controller must be affine on each cell: the initial grid contains its knots.

Independently, :func:`certify_stability` evaluates the spectral radius (eigenvalues, another path)
on a uniform grid of ``check_points`` points.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla

from synth.exceptions import DimensionError, ParameterError
from synth.lti.parametric import MassFamily, loop_expansion
from synth.lti.sampled import ControllerBatch, SampledLoop, loop_matrix, spectral_radius

__all__ = [
    "ScheduledController",
    "modal_matrix",
    "modal_parameters",
    "StabilityCertificate",
    "certify_stability",
]


def _check_theta(theta: float, lo: float, hi: float, what: str = "theta") -> float:
    try:
        t = float(theta)
    except (TypeError, ValueError):
        raise ParameterError(f"{what} must be a number in [{lo}, {hi}], got {theta!r}") from None
    if not (math.isfinite(t) and lo <= t <= hi):
        raise ParameterError(f"{what} must be in the schedule's range [{lo}, {hi}], got {t}")
    return t


def _check_blocks(blocks: Sequence[int]) -> tuple[int, ...]:
    out = tuple(int(b) for b in blocks)
    if any(b not in (1, 2) for b in out):
        raise ParameterError(f"blocks must be 1 or 2 each (real modal form), got {list(blocks)}")
    return out


def modal_matrix(blocks: Sequence[int], a: np.ndarray) -> np.ndarray:
    """Block-diagonal ``A`` of the real modal form from its ``n`` block parameters.

    Parameters
    ----------
    blocks : sequence of int
        1 (``[α]``) or 2 (``[[α, β], [-β, α]]``) per block.
    a : numpy.ndarray
        ``(n,)``: ``α`` for a 1×1 block, ``α, β`` for a 2×2 block, in block order.

    Returns
    -------
    numpy.ndarray
        ``(n, n)``.
    """
    blocks = _check_blocks(blocks)
    n = sum(blocks)
    a = np.asarray(a, dtype=float)
    if a.shape != (n,):
        raise DimensionError(f"a must have shape ({n},) for blocks {list(blocks)}, got {a.shape}")
    A = np.zeros((n, n))
    k = 0
    for b in blocks:
        if b == 1:
            A[k, k] = a[k]
        else:
            A[k, k] = A[k + 1, k + 1] = a[k]
            A[k, k + 1], A[k + 1, k] = a[k + 1], -a[k + 1]
        k += b
    return A


def modal_parameters(blocks: Sequence[int], A: np.ndarray, B: np.ndarray, D: np.ndarray) -> np.ndarray:
    """Parameter vector ``[a, B.ravel(), D.ravel()]`` of matrices already in the modal form `blocks`.

    Raises
    ------
    ParameterError
        When ``A`` is not of that block structure (to 1e-12 relative).
    """
    blocks = _check_blocks(blocks)
    A = np.asarray(A, dtype=float)
    n = sum(blocks)
    if A.shape != (n, n):
        raise DimensionError(f"A must be {n}x{n} for blocks {list(blocks)}, got {A.shape}")
    a, k = [], 0
    for b in blocks:
        a += [A[k, k]] if b == 1 else [A[k, k], A[k, k + 1]]
        k += b
    a = np.asarray(a)
    err = float(np.max(np.abs(modal_matrix(blocks, a) - A), initial=0.0))
    if err > 1e-12 * max(1.0, float(np.max(np.abs(A), initial=0.0))):
        raise ParameterError(f"A is not in the real modal form of blocks {list(blocks)} (mismatch {err:.3g})")
    return np.concatenate([a, np.asarray(B, float).ravel(), np.asarray(D, float).ravel()])


@dataclass(frozen=True)
class ScheduledController:
    """A discrete controller ``K(θ)`` piecewise linear in its modal parameters (module doc).

    Attributes
    ----------
    blocks : tuple of int
        Modal block sizes (1 or 2); the order is ``n = sum(blocks)`` (an application checks its own
        realization rule, e.g. :func:`synth.benchmark.schedule.check_realizable` for eq. 4).
    C : numpy.ndarray
        Fixed output matrix ``(nu, n)``.
    knots : numpy.ndarray
        Strictly increasing ``θ`` knots in ``[0, 1]``, at least two (the schedule's range is
        ``[knots[0], knots[-1]]``).
    X : numpy.ndarray
        Parameter vectors at the knots, ``(len(knots), n + n·ny + nu·ny)``.
    Ts : float
        Sample time, s (``Ts ≥ Ts(n)`` of eq. 4, ``≤ 0.01`` s).
    inputs, outputs : tuple of str
        Measurement and command names (``u = K y``).
    name : str
    """

    blocks: tuple[int, ...]
    C: np.ndarray
    knots: np.ndarray
    X: np.ndarray
    Ts: float
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    name: str = "K_scheduled"

    def __post_init__(self) -> None:
        blocks = _check_blocks(self.blocks)
        n = int(sum(blocks))
        Ts = float(self.Ts)
        if not (math.isfinite(Ts) and Ts > 0):
            raise ParameterError(f"Ts must be a positive finite sample time, s, got {self.Ts!r}")
        inputs, outputs = tuple(str(s) for s in self.inputs), tuple(str(s) for s in self.outputs)
        ny, nu = len(inputs), len(outputs)
        C = np.array(self.C, dtype=float).reshape(nu, n) if np.size(self.C) == nu * n else None
        if C is None:
            raise DimensionError(f"C must have {nu}x{n} entries (outputs x order), got shape {np.shape(self.C)}")
        knots = np.array(self.knots, dtype=float).ravel()
        if knots.size < 2:
            raise ParameterError(f"knots must give a range of theta (at least two knots), got {knots.tolist()}")
        if not (np.all(np.isfinite(knots)) and knots[0] >= 0.0 and knots[-1] <= 1.0 and np.all(np.diff(knots) > 0)):
            raise ParameterError(f"knots must be strictly increasing in [0, 1], got {knots.tolist()}")
        p = n + n * ny + nu * ny
        X = np.array(self.X, dtype=float)
        if X.shape != (knots.size, p):
            raise DimensionError(f"X must have shape ({knots.size}, {p}) (knots x parameters), got {X.shape}")
        if not (np.all(np.isfinite(X)) and np.all(np.isfinite(C))):
            raise ParameterError("X and C must be finite")
        for a in (C, knots, X):
            a.setflags(write=False)
        for k, v in (("blocks", blocks), ("C", C), ("knots", knots), ("X", X), ("Ts", Ts),
                     ("inputs", inputs), ("outputs", outputs), ("name", str(self.name))):
            object.__setattr__(self, k, v)

    # ------------------------------------------------------------------ construction
    @classmethod
    def affine(cls, blocks: Sequence[int], C: np.ndarray, x0: np.ndarray, x1: np.ndarray, Ts: float,
               inputs: Sequence[str], outputs: Sequence[str], name: str = "K_scheduled") -> ScheduledController:
        """``x(θ) = x0 + θ x1`` on ``[0, 1]`` (knots 0 and 1)."""
        x0, x1 = np.asarray(x0, float), np.asarray(x1, float)
        return cls(tuple(blocks), C, np.array([0.0, 1.0]), np.vstack([x0, x0 + x1]), Ts, tuple(inputs),
                   tuple(outputs), name)

    @classmethod
    def from_vertices(cls, blocks: Sequence[int], knots: Sequence[float], vertices: Sequence[control.StateSpace],
                      name: str = "K_scheduled") -> ScheduledController:
        """Interpolate vertex designs that share one modal structure (same ``blocks``, same ``C``,
        same ``Ts`` and signals), e.g. tuned from one start at the ends of the range.

        Raises
        ------
        ParameterError
            Vertices of another structure, ``C``, ``Ts`` or signal names; a count that is not the
            number of knots.
        """
        Ks = list(vertices)
        if len(Ks) != len(knots):
            raise ParameterError(f"vertices must be one per knot ({len(knots)}), got {len(Ks)}")
        if not Ks:
            raise ParameterError("vertices must hold at least two controllers (a range of theta)")
        K0 = Ks[0]
        C0 = np.asarray(K0.C, float)
        X = []
        for i, K in enumerate(Ks):
            if not (K.isdtime(strict=True) and float(K.dt) == float(K0.dt)):
                raise ParameterError(f"vertex {i} must be discrete at Ts = {K0.dt} s, got dt = {K.dt}")
            if tuple(K.input_labels) != tuple(K0.input_labels) or tuple(K.output_labels) != tuple(K0.output_labels):
                raise ParameterError(f"vertex {i} must have the signals of vertex 0")
            if np.shape(K.C) != C0.shape or np.max(np.abs(np.asarray(K.C, float) - C0), initial=0.0) > 1e-12 * max(
                    1.0, float(np.max(np.abs(C0), initial=0.0))):
                raise ParameterError(f"vertex {i} must share the fixed C of vertex 0 (one modal structure)")
            X.append(modal_parameters(blocks, K.A, K.B, K.D))
        return cls(tuple(blocks), C0, np.asarray(knots, float), np.vstack(X), float(K0.dt),
                   tuple(K0.input_labels), tuple(K0.output_labels), name)

    # ------------------------------------------------------------------ sizes
    @property
    def n(self) -> int:
        """Controller order."""
        return int(sum(self.blocks))

    @property
    def ny(self) -> int:
        return len(self.inputs)

    @property
    def nu(self) -> int:
        return len(self.outputs)

    @property
    def range(self) -> tuple[float, float]:
        """``(θ_min, θ_max)``."""
        return float(self.knots[0]), float(self.knots[-1])

    # ------------------------------------------------------------------ evaluation
    def weights(self, theta: float) -> tuple[int, float]:
        """Segment ``k`` and weight ``w``: ``x(θ) = (1 − w) X[k] + w X[k + 1]``.

        Raises
        ------
        ParameterError
            ``θ`` outside the schedule's range.
        """
        lo, hi = self.range
        t = _check_theta(theta, lo, hi)
        k = int(min(np.searchsorted(self.knots, t, side="right") - 1, self.knots.size - 2))
        w = (t - self.knots[k]) / (self.knots[k + 1] - self.knots[k])
        return k, float(w)

    def params(self, theta: float) -> np.ndarray:
        """Parameter vector ``x(θ)``."""
        k, w = self.weights(theta)
        return (1.0 - w) * self.X[k] + w * self.X[k + 1]

    def matrices(self, theta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``A, B, C, D`` of ``K(θ)``."""
        x = self.params(theta)
        n, ny, nu = self.n, self.ny, self.nu
        A = modal_matrix(self.blocks, x[:n])
        return A, x[n:n + n * ny].reshape(n, ny), np.array(self.C), x[n + n * ny:].reshape(nu, ny)

    def at(self, theta: float) -> control.StateSpace:
        """``K(θ)`` as a discrete ``control.StateSpace`` (``dt = Ts``)."""
        A, B, C, D = self.matrices(theta)
        return control.ss(A, B, C, D, self.Ts, inputs=list(self.inputs), outputs=list(self.outputs),
                          name=f"{self.name}_theta_{round(1e6 * float(theta)):d}e-6")

    def batch(self, thetas: Sequence[float]) -> ControllerBatch:
        """``K(θ)`` at several ``θ`` as a :class:`synth.lti.sampled.ControllerBatch`."""
        mats = [self.matrices(t) for t in thetas]
        if not mats:
            raise ParameterError("thetas must hold at least one value")
        return ControllerBatch(*(np.stack([m[i] for m in mats]) for i in range(4)), self.Ts)

    def pole_radius(self, theta: float) -> float:
        """Largest controller pole radius at ``θ``."""
        n = self.n
        return float(np.max(np.abs(np.linalg.eigvals(modal_matrix(self.blocks, self.params(theta)[:n]))), initial=0.0))


# =============================================================================================
# stability certificate
# =============================================================================================
@dataclass(frozen=True)
class StabilityCertificate:
    """Outcome of :func:`certify_stability`.

    Attributes
    ----------
    certified : bool
        Every cell of ``[lo, hi]`` covered (module doc, steps 1-2).
    grid : numpy.ndarray
        Certification points after refinement.
    contraction : numpy.ndarray
        ``c_i = ‖T_i‖_i`` per grid point, the smaller of the two norms (``inf`` where ``T_i`` is
        not Schur).
    lipschitz : numpy.ndarray
        Per cell, ``(left, right)``: the Lipschitz bound of ``T`` in the weighted norm of each end.
    failed : tuple of (float, float)
        Cells not covered at the finest refinement.
    lipschitz_source : str
        ``"given"`` (a bound of the caller) or ``"chord x <factor>"`` (an estimate, exact for a
        ``T`` affine on each cell).
    check_theta, check_radius : numpy.ndarray
        Independent check: spectral radius of ``T`` on a uniform grid (eigenvalues).
    """

    certified: bool
    grid: np.ndarray
    contraction: np.ndarray
    lipschitz: np.ndarray
    failed: tuple[tuple[float, float], ...]
    lipschitz_source: str
    check_theta: np.ndarray
    check_radius: np.ndarray

    @property
    def max_radius(self) -> float:
        """Largest spectral radius on the independent check grid."""
        return float(np.max(self.check_radius))

    @property
    def checked_stable(self) -> bool:
        """Independent check: spectral radius below 1 at every check point."""
        return bool(self.max_radius < 1.0)


def _weightings(T: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """Norms ``‖X‖_W = ‖W X W⁻¹‖₂`` in which ``T`` contracts, as ``(W, W⁻¹, ‖T‖_W)``; empty when
    ``T`` is not Schur.

    The modal weighting ``W = V⁻¹`` (``T = V Λ V⁻¹``, ``‖T‖_W ≈ ρ(T)``) when ``cond(V) < 1e12``, and
    the Lyapunov weighting ``W = R``, ``P = RᵀR``, ``TᵀPT − γ²P = −γ²I``, ``γ = (1 + ρ(T)) / 2``
    (``‖T‖_W < γ``).  ``‖T‖_W`` is computed directly from ``W T W⁻¹``, so it does not rely on the
    decomposition being exact; a weighting with ``‖T‖_W ≥ 1`` is dropped.
    """
    lam, V = np.linalg.eig(T)
    rho = float(np.max(np.abs(lam), initial=0.0))
    if rho >= 1.0:
        return []
    out = []
    if np.linalg.cond(V) < 1e12:
        Vi = np.linalg.inv(V)
        out.append((Vi, V, float(np.linalg.norm(Vi @ T @ V, 2))))
    gamma = 0.5 * (1.0 + rho)
    P = sla.solve_discrete_lyapunov(T.T / gamma, np.eye(T.shape[0]))
    P = 0.5 * (P + P.T)
    try:
        R = np.linalg.cholesky(P).T
        Ri = sla.solve_triangular(R, np.eye(R.shape[0]))
        out.append((R, Ri, float(np.linalg.norm(R @ T @ Ri, 2))))
    except np.linalg.LinAlgError:
        pass
    return [w for w in out if w[2] < 1.0]


def certify_stability(
    family: Callable[[float], SampledLoop],
    controller: ScheduledController,
    *,
    grid: Sequence[float] | None = None,
    lipschitz: float | None = None,
    lipschitz_factor: float = 2.0,
    substeps: int = 4,
    max_depth: int = 8,
    check_points: int = 401,
    proven: MassFamily | None = None,
) -> StabilityCertificate:
    """Certify that ``K(θ)`` stabilizes the sampled loop of ``family(θ)`` for every ``θ`` of its range.

    Parameters
    ----------
    family : callable
        ``θ ↦`` :class:`synth.lti.sampled.SampledLoop` at the controller's ``Ts`` (the plant at ``θ``).
    controller : ScheduledController
    grid : sequence of float, optional
        Initial certification points (default: the knots and 21 uniform points); the range's ends
        are always included.
    lipschitz : float, optional
        A proven bound of ``‖dT/dθ‖₂`` on the range; default: estimated per cell (module doc).
    lipschitz_factor : float
        Factor (>= 1) on the largest chord slope when `lipschitz` is not given.
    substeps : int
        Chord sub-intervals per cell for the estimate (>= 1).
    max_depth : int
        Bisections of a cell that is not covered (>= 0).
    check_points : int
        Points of the independent uniform check (>= 2).
    proven : synth.lti.parametric.MassFamily, optional
        The same plant family in the affine-mass form: the reach of each end of a cell then comes
        from the proven Taylor model of :func:`synth.lti.parametric.loop_expansion` (exact first
        derivative, bounded remainder) instead of a Lipschitz bound (module doc, step 3'); its
        value at every certification point must equal ``loop_matrix(family(θ), K(θ))`` (to 1e-9
        relative) or the certificate is refused.

    Returns
    -------
    StabilityCertificate

    Raises
    ------
    ParameterError
        Bad argument, a grid point outside the range, a family at another ``Ts``.
    """
    if not isinstance(controller, ScheduledController):
        raise ParameterError(f"controller must be a ScheduledController, got {type(controller).__name__}")
    lo, hi = controller.range
    if grid is None:
        pts = np.union1d(controller.knots, np.linspace(lo, hi, 21))
    else:
        pts = np.array([_check_theta(t, lo, hi, "grid point") for t in grid])
    pts = np.union1d(pts, [lo, hi, *controller.knots])  # K(θ) is affine on every cell
    if lipschitz is not None and not (math.isfinite(lipschitz) and lipschitz >= 0):
        raise ParameterError(f"lipschitz must be a finite bound >= 0, got {lipschitz!r}")
    if proven is not None:
        if not isinstance(proven, MassFamily):
            raise ParameterError(f"proven must be a synth.lti.parametric.MassFamily, got {type(proven).__name__}")
        if abs(proven.Ts - controller.Ts) > 1e-12 * controller.Ts:
            raise ParameterError(f"proven family has Ts = {proven.Ts} s, the controller Ts = {controller.Ts} s")
    if not (math.isfinite(lipschitz_factor) and lipschitz_factor >= 1.0):
        raise ParameterError(f"lipschitz_factor must be >= 1, got {lipschitz_factor!r}")
    for nm, v, low in (("substeps", substeps, 1), ("max_depth", max_depth, 0), ("check_points", check_points, 2)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
            raise ParameterError(f"{nm} must be an integer >= {low}, got {v!r}")

    cache: dict[float, np.ndarray] = {}

    def T(t: float) -> np.ndarray:
        if t not in cache:
            loop = family(t)
            if not isinstance(loop, SampledLoop):
                raise ParameterError(f"family must return a SampledLoop, got {type(loop).__name__} at theta = {t}")
            cache[t] = loop_matrix(loop, controller.batch([t]))[0]
        return cache[t]

    facs: dict[float, list[tuple[np.ndarray, np.ndarray, float]]] = {}

    def fac(t: float) -> list[tuple[np.ndarray, np.ndarray, float]]:
        if t not in facs:
            facs[t] = _weightings(T(t))
        return facs[t]

    def reach(t: float, a: float, b: float) -> tuple[float, float, float]:
        """Best ``(r / L, c, L)`` over the weightings of the end ``t`` of the cell ``[a, b]``."""
        if proven is not None:
            return proven_reach(t, a, b)
        best = (0.0, math.inf, math.inf)
        for W, Wi, c in fac(t):
            L = slope(a, b, W, Wi)
            q = (1.0 - c) / L if L > 0 else math.inf
            if q > best[0]:
                best = (q, c, L)
        return best

    def proven_reach(t: float, a: float, b: float) -> tuple[float, float, float]:
        """Reach from the end ``t`` by the Taylor model: the largest ``q <= b - a`` with
        ``c + e0 + g q + κ r q² < 1`` (``g = ‖T1‖_W``, ``κ = ‖W S⁻¹‖ ‖S W⁻¹‖``, ``e0`` the distance of
        the model's value to ``T(t)``); returned as ``(q, c, L)`` with ``L`` the mean rate on the reach."""
        Ka, Kb = controller.matrices(a), controller.matrices(b)
        slope_k = tuple((xb - xa) / (b - a) for xa, xb in zip(Ka, Kb))
        ex = loop_expansion(proven, controller.matrices(t), slope_k, t, a, b)
        Tt = T(t)
        mismatch = float(np.linalg.norm(ex.T0 - Tt, 2))
        if mismatch > 1e-9 * max(1.0, float(np.linalg.norm(Tt, 2))):
            raise ParameterError(f"the proven family does not reproduce the loop of `family` at theta = {t} "
                                 f"(mismatch {mismatch:.3g})")
        best = (0.0, math.inf, math.inf)
        for W, Wi, c in fac(t):
            g = float(np.linalg.norm(W @ ex.T1 @ Wi, 2))
            kr = float(np.linalg.norm(W @ ex.S_inv, 2) * np.linalg.norm(ex.S @ Wi, 2)) * ex.r
            slack = 1.0 - c - float(np.linalg.norm(W @ (ex.T0 - Tt) @ Wi, 2))
            if slack <= 0:
                continue
            q = 2.0 * slack / (g + math.sqrt(g * g + 4.0 * kr * slack)) if math.isfinite(kr) else 0.0
            q = min(q, b - a)
            if q > best[0]:
                best = (q, c, slack / q if q > 0 else math.inf)
        return best

    def slope(a: float, b: float, W: np.ndarray, Wi: np.ndarray) -> float:
        if lipschitz is not None:
            return float(lipschitz * np.linalg.norm(W, 2) * np.linalg.norm(Wi, 2))
        s = np.linspace(a, b, substeps + 1)
        Ts_ = [T(float(x)) for x in s]
        return lipschitz_factor * max(float(np.linalg.norm(W @ (Ts_[j + 1] - Ts_[j]) @ Wi, 2)) / (s[j + 1] - s[j])
                                      for j in range(substeps))

    failed: list[tuple[float, float]] = []
    done: list[tuple[float, float, float, float]] = []
    stack = [(float(a), float(b), 0) for a, b in zip(pts[:-1], pts[1:])]
    while stack:
        a, b, depth = stack.pop()
        (qa, _, La), (qb, _, Lb) = reach(a, a, b), reach(b, a, b)
        ok = qa + qb > (b - a)
        if ok:
            done.append((a, b, La, Lb))
        elif depth < max_depth:
            m = 0.5 * (a + b)
            stack += [(a, m, depth + 1), (m, b, depth + 1)]
        else:
            failed.append((a, b))
            done.append((a, b, La, Lb))
    done.sort()
    g = np.array(sorted({x for c in done for x in c[:2]}))
    theta_c = np.linspace(lo, hi, check_points)
    loops = [family(float(t)) for t in theta_c]
    rho = np.array([float(spectral_radius(lp, controller.batch([float(t)]))[0]) for lp, t in zip(loops, theta_c)])
    return StabilityCertificate(
        certified=not failed, grid=g, contraction=np.array([min((w[2] for w in fac(float(t))), default=math.inf) for t in g]),
        lipschitz=np.array([[c[2], c[3]] for c in done]), failed=tuple(sorted(failed)),
        lipschitz_source=("proven (Taylor model)" if proven is not None else "given" if lipschitz is not None
                          else f"chord x {lipschitz_factor:g}"),
        check_theta=theta_c, check_radius=rho,
    )
