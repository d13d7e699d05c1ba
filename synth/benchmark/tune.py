"""Fixed-order tuning of a realized digital controller against the benchmark spec, loaded and unloaded.

The convex stages of synth (LMI synthesis, the Youla limit) either ignore the pulses (H2) or give
controllers of unbounded order (the limit). A controller the benchmark accepts has ``n_c ≤ 14``,
runs at ``Ts ≥ Ts(n_c)`` with one sample of delay, and must hold every limit on every pulse for the
loaded *and* the unloaded truck. Over that set the problem is not convex; this module searches it
locally, in the way of structured H∞ tuning (``hinfstruct``/``systune``), starting from a realized
convex design:

* the controller keeps its order and sample time; it is parametrized in real modal form
  (``A`` block diagonal with 1×1 and 2×2 blocks ``[[α, β], [-β, α]]``, free ``B``, ``D``, fixed
  ``C``), with every pole radius bounded (a stable controller does not wind up when a 12-bit
  converter clips);
* objective: the weighted cabin RMS on the configured road, summed over the loads relative to each
  load's passive truck;
* constraints, per load, with the exact models of :mod:`synth.benchmark.limit` (sampled loop, hold and delay,
  12-bit noise): every Table 2 pulse peak within its effective limit tightened by
  :data:`TUNE_PEAK_MARGIN` (the sampled-data kernel :mod:`synth.lti.sampled` on a fine grid), 3σ
  of every suspension and tire deflection within its limit (same margin), noise-driven force
  RMS ≤ 1 kN, input-sensitivity peak ≤ ``max_sensitivity``, closed-loop spectral radius ≤ ``rho_max``;
* a two-phase trust-region SQP (:mod:`synth.synthesis.trust_region`: feasibility first, then comfort
  near the feasible set; or plain SLSQP, ``method="slsqp"``) with finite-difference gradients, all
  perturbed controllers simulated as one batch; a pulse constraint per (pulse, signal, side) (the max
  over time of one signal is smoother than the max over all); an unstable trial point gets large
  finite violations so the step is rejected; the best iterate (the best feasible one, else the least
  violation) is returned.

A local method: no optimality claim, and the result is only as good as it verifies.
:func:`tune` returns the tuned controller with the constraint values it reached;
``synth tune`` (:mod:`synth.cli.tune`) evaluates it with :func:`synth.benchmark.evaluate.evaluate`, the
independent path, and sets it beside the limits of performance.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate import MEASUREMENTS
from synth.benchmark.limit import PEAK_SIGNALS, PulseSpec, closed_loop_rms, sensitivity_grid, spec_model
from synth.exceptions import DimensionError, ParameterError, UnstableError
from synth.lti.plant import ssdata
from synth.lti.response import frequency_response, simulate_lti
from synth.lti.sampled import ControllerBatch, sampled_loop, simulate, spectral_radius
from synth.synthesis.scheduled import modal_matrix

__all__ = ["ModalController", "TuneResult", "tune", "TUNE_PEAK_MARGIN"]

#: Design margin of the tuner on every pulse limit: each effective limit (already tightened by the
#: limit's :data:`synth.benchmark.limit.PEAK_MARGIN` where it is a printed one) is tightened by this fraction
#: more.  It covers the difference between the design model (fine step <= ``dt_max``, 8 s horizon,
#: peaks at the fine samples) and the evaluation (finer step, longer horizon, refined peaks) and the
#: optimizer's 1e-4 constraint slack: the committed tuned designs passed only with the 0.1 % pass
#: tolerance the evaluation once had, five peaks 0.03-0.07 % over their effective limits.
TUNE_PEAK_MARGIN = 2e-3

#: The design's pulse constraints are the peaks per (pulse, signal, side) and time window: windows of
#: :data:`PEAK_WINDOW` s up to :data:`PEAK_WINDOWS_UNTIL` s, the rest of the horizon one more window.
#: A peak over the whole run is a max whose argmax jumps between the local maxima of the response
#: (a kink: its finite-difference gradient then predicts a trust-region step wrongly however short);
#: a window holds one or two local maxima, so its row is smooth where the whole-run peak is not.
PEAK_WINDOW = 0.1
PEAK_WINDOWS_UNTIL = 4.0


# =============================================================================================
# modal parametrization
# =============================================================================================
@dataclass(frozen=True)
class ModalController:
    """A discrete SIMO-transposed controller (4 inputs, 1 output) in real modal form.

    Attributes
    ----------
    blocks : tuple of int
        Block sizes (1 or 2) along the diagonal of ``A``.
    C : numpy.ndarray
        Fixed output row, shape ``(n,)``.
    Ts : float
        Sample time, s.
    inputs : tuple of str
    """

    blocks: tuple[int, ...]
    C: np.ndarray
    Ts: float
    inputs: tuple[str, ...]

    @property
    def n(self) -> int:
        return int(sum(self.blocks))

    @property
    def n_params(self) -> int:
        return self.n + self.n * 4 + 4  # block entries (α or α, β), B, D

    @classmethod
    def from_ss(cls, K: control.StateSpace) -> tuple[ModalController, np.ndarray]:
        """Modal form of a discrete controller and its parameter vector ``[a-params, B, D]``.

        Raises
        ------
        ParameterError
            For a continuous controller or one with a defective (non-diagonalizable) ``A``.
        """
        if not K.isdtime(strict=True):
            raise ParameterError("tune needs a discrete controller (dt = Ts > 0)")
        if K.ninputs != 4 or K.noutputs != 1:
            raise DimensionError(f"controller must map 4 measurements to 1 force, got {K.ninputs} -> {K.noutputs}")
        A, B, C, D = ssdata(K)
        lam, V = np.linalg.eig(A)
        if np.linalg.cond(V) > 1e10:
            raise ParameterError("controller A is (nearly) defective: no modal form")
        order = np.argsort(-np.abs(lam.imag) + 1e-9 * lam.real)  # complex pairs first
        T_cols, blocks, aparams = [], [], []
        used = np.zeros(lam.size, dtype=bool)
        for i in order:
            if used[i]:
                continue
            if abs(lam[i].imag) > 1e-10 * max(1.0, abs(lam[i])):
                j = int(np.argmin(np.abs(lam - np.conj(lam[i])) + used * 1e9 + (np.arange(lam.size) == i) * 1e9))
                used[i] = used[j] = True
                v = V[:, i] if lam[i].imag > 0 else V[:, j]
                lv = lam[i] if lam[i].imag > 0 else lam[j]
                T_cols += [v.real, v.imag]
                blocks.append(2)
                aparams += [lv.real, lv.imag]
            else:
                used[i] = True
                T_cols.append(V[:, i].real)
                blocks.append(1)
                aparams.append(lam[i].real)
        T = np.column_stack(T_cols)
        Bm = np.linalg.solve(T, B)
        Cm = C @ T
        # normalize: each block's C part to unit norm (the scale moves into B)
        k = 0
        for b in blocks:
            s = float(np.linalg.norm(Cm[0, k:k + b])) or 1.0
            Cm[0, k:k + b] /= s
            Bm[k:k + b] *= s
            k += b
        mc = cls(tuple(blocks), Cm[0].copy(), float(K.dt), tuple(K.input_labels))
        return mc, np.concatenate([np.asarray(aparams), Bm.ravel(), D.ravel()])

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(a-params (n,), B (n, 4), D (4,))`` of a parameter vector."""
        n = self.n
        return x[:n], x[n:n + 4 * n].reshape(n, 4), x[n + 4 * n:]

    def A(self, a: np.ndarray) -> np.ndarray:
        return modal_matrix(self.blocks, a)

    def radii(self, a: np.ndarray) -> np.ndarray:
        """Pole radius of each block."""
        out, k = [], 0
        for b in self.blocks:
            out.append(abs(a[k]) if b == 1 else math.hypot(a[k], a[k + 1]))
            k += b
        return np.asarray(out)

    def to_ss(self, x: np.ndarray) -> control.StateSpace:
        a, B, D = self.split(x)
        return control.ss(self.A(a), B, self.C[None, :], D[None, :], self.Ts, inputs=list(self.inputs),
                          outputs=["u"], name="K_tuned")

    def response(self, X: np.ndarray, z: np.ndarray) -> np.ndarray:
        """``K(z)`` for a batch of parameter vectors: ``X`` (nb, p) → (nb, len(z), 4)."""
        nb = X.shape[0]
        out = np.repeat(X[:, None, -4:], z.size, axis=1).astype(complex)
        k = 0
        n = self.n
        for b in self.blocks:
            Bb = X[:, n + 4 * k:n + 4 * (k + b)].reshape(nb, b, 4)
            if b == 1:
                a = X[:, k][:, None]
                out += (self.C[k] / (z[None, :] - a))[:, :, None] * Bb[:, None, 0, :]
            else:
                al, be = X[:, k][:, None], X[:, k + 1][:, None]
                w = z[None, :] - al
                den = w**2 + be**2
                c1, c2 = self.C[k], self.C[k + 1]
                # C (zI - M)^{-1} = [c1 w - c2 β, c1 β + c2 w] / den  for M = [[α, β], [-β, α]]
                r1 = (c1 * w - c2 * be) / den
                r2 = (c1 * be + c2 * w) / den
                out += r1[:, :, None] * Bb[:, None, 0, :] + r2[:, :, None] * Bb[:, None, 1, :]
            k += b
        return out


# =============================================================================================
# batched evaluation of the spec for one load
# =============================================================================================
def _ratio_row(r: np.ndarray) -> np.ndarray:
    """Constraint row of a peak ratio ``r`` (peak / limit; ``r ≤ 1`` holds): ``1/r − 1`` for
    ``r ≥ ½``, continued by its tangent ``3 − 4r`` below (C¹, decreasing, 0 at ``r = 1``).

    Against ``1 − r``: the same first order at ``r = 1``, but bounded below by −1 (a diverging pulse
    is −1, not −1e18) and nearly linear where ``r`` grows like 1/damping (a resonant sensitivity
    peak, a pulse near instability), so a trust-region model of it holds over longer steps."""
    r = np.asarray(r, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(r >= 0.5, 1.0 / np.where(r >= 0.5, r, 1.0) - 1.0, 3.0 - 4.0 * r)


@dataclass(frozen=True)
class _WindowedRatioMax:
    """The :class:`synth.lti.sampled.RatioMax` reduction per time window of whole samples: result
    ``(batch, n_out, 2, n_windows)``, the last window open-ended; ``inf`` for a diverged member."""

    upper: np.ndarray
    lower: np.ndarray
    samples_per_window: int
    n_windows: int

    def start(self, batch: int, n_out: int) -> dict[str, Any]:
        return {"k": 0, "acc": np.full((batch, n_out, 2, self.n_windows), -np.inf)}

    def step(self, acc: dict[str, Any], z: np.ndarray) -> dict[str, Any]:
        w = min(acc["k"] // self.samples_per_window, self.n_windows - 1)
        a = acc["acc"]
        a[:, :, 0, w] = np.maximum(a[:, :, 0, w], (z / np.asarray(self.upper)[None, :, None]).max(axis=0).T)
        a[:, :, 1, w] = np.maximum(a[:, :, 1, w], (z / np.asarray(self.lower)[None, :, None]).max(axis=0).T)
        acc["k"] += 1
        return acc

    def finish(self, acc: dict[str, Any], diverged: np.ndarray) -> np.ndarray:
        a = acc["acc"]
        a[diverged] = np.inf
        return a
@dataclass(frozen=True)
class _PulseModel:
    """One pulse of one load for the tuner: the road-only truck response and its peak limits.

    Attributes
    ----------
    pulse : str
        Table 2 pulse name.
    substeps : int
        Fine steps per sample of the sampled-data simulation.
    road : numpy.ndarray
        Road-only response of the truck outputs on the fine grid, ``(n_fine, p)``.
    upper_spec, lower_spec : numpy.ndarray
        The spec's effective limits per peak signal (SI units; lower ones negative).
    upper, lower : numpy.ndarray
        The design's limits: tightened by the limit's margins and :data:`TUNE_PEAK_MARGIN`, never
        beyond the passive truck's own peaks.
    """

    pulse: str
    substeps: int
    road: np.ndarray
    upper_spec: np.ndarray
    lower_spec: np.ndarray
    upper: np.ndarray
    lower: np.ndarray


class _LoadModel:
    """Everything one load needs to evaluate a batch of controllers fast (see :func:`tune`)."""

    def __init__(self, problem: Any, horizon: float, dt_max: float, passive_margin: bool = False,
                 rows: str = "peak") -> None:
        if rows not in ROWS:
            raise ParameterError(f"rows must be one of {ROWS}, got {rows!r}")
        self.problem = problem
        self.passive_margin = bool(passive_margin)
        self.rows = rows
        # the spec as a controller sees it (the limit's basis-free model): grids, truck maps, bounds, pulses
        model = spec_model(problem, horizon=horizon, dt_max=dt_max)
        self.model = model
        Ts = problem.sample_time
        self.z = np.exp(1j * model.frequency.omega * Ts)
        G, Gd = model.G, model.Gd
        fm = model.frequency
        iy = fm.indices(MEASUREMENTS)
        self.cones = [(b.name, b.bound) for b in model.bounds]
        self.passive = model.passive_rms
        # sensitivity grid (exact sampled loop)
        self.z_s = np.exp(1j * sensitivity_grid(problem) * Ts)
        self.Gd_s = frequency_response(Gd, self.z_s)[:, iy, 3]
        # sampled-data pulses and the loop matrix: the kernel (synth.lti.sampled), one loop per load
        self.iy, self.iz = iy, fm.indices(PEAK_SIGNALS)
        self.loop = sampled_loop(G, Ts, y=iy, delay_samples=problem.delay_samples)
        self.pulses = [self._pulse_road(ps) for ps in model.pulses]

    def _pulse_road(self, pd: PulseSpec) -> _PulseModel:
        """Road-only truck response of one pulse on the fine grid and its limits (spec and design)."""
        loop = self.loop
        Pw = control.ss(loop.A, loop.B[:, list(loop.iw)], loop.C, loop.D[:, list(loop.iw)])
        keep = 1.0 - TUNE_PEAK_MARGIN
        upper = pd.upper * (1.0 - pd.margin_upper) * keep
        lower = pd.lower * (1.0 - pd.margin_lower) * keep
        # where the passive truck's own peak exceeds the tightened limit, the design limit is that peak:
        # - passive_margin=False (the fixed tuner's default): the peak itself, as before session 5 — a
        #   margin below it made the loaded tuning stall (measured: −10 % in session 3; −14.9 % against
        #   −18.7 % from the same start with this session's rows and SLSQP);
        # - passive_margin=True (the scheduled tuner's default): the peak tightened by the same margin: a
        #   peak set before the first command acts is bit-identical under every perturbation and gets its
        #   margin back (`values`, `fixed`), one the controller moves keeps it (without it, K(θ)'s peaks at
        #   their passive value missed by 0.03-0.08 % in the evaluation's finer grid)
        cap = keep if self.passive_margin else 1.0
        upper = np.maximum(upper, pd.passive_upper * cap)
        lower = np.minimum(lower, pd.passive_lower * cap)
        return _PulseModel(
            pulse=pd.pulse, substeps=int(pd.substeps), road=simulate_lti(Pw, pd.t, pd.w),
            upper_spec=np.asarray(pd.upper, float), lower_spec=np.asarray(pd.lower, float),
            upper=upper, lower=lower,
        )

    # ------------------------------------------------------------------ frequency domain
    def stochastic(self, Kz: np.ndarray, Kz_s: np.ndarray) -> dict[str, np.ndarray]:
        """Comfort, σ's, noise force, ``|S|`` on the sensitivity grid and its peak for controller
        responses ``(nb, nω, 4)``."""
        fm = self.model.frequency
        # the force map of synth.benchmark.limit.force_map, for the whole batch
        A = fm.hold[None, :, None] * Kz / (1.0 - np.einsum("bnk,nk->bn", Kz, fm.Gdy))[:, :, None]
        out = closed_loop_rms(self.model, A)
        S = 1.0 / (1.0 - np.einsum("bnk,nk->bn", Kz_s, self.Gd_s))
        out["sensitivity"] = np.abs(S)  # (nb, n_grid)
        out["max_sensitivity"] = np.max(out["sensitivity"], axis=1)
        return out

    def values(self, mc: ModalController, Xs: np.ndarray, fixed: np.ndarray, *, max_sensitivity: float,
               rho_max: float) -> tuple[np.ndarray, np.ndarray]:
        """Objective share (comfort / passive, ``(nb,)``) and constraint rows (``(nb, m)``, ≥ 0 feasible)
        of parameter rows `Xs` (unscaled): pulse peaks per (pulse, signal, side) against the design's
        limits (no margin on the `fixed` peaks no controller moves), every RMS/σ bound tightened by
        :data:`TUNE_PEAK_MARGIN`, the sensitivity bound at every frequency of the grid (each row smooth,
        where the peak is a max with kinks) and the spectral radius.  A peak ratio ``r`` (pulse peak /
        limit per time window, ``|S(e^{jωTs})|`` / bound) enters as :func:`_ratio_row`."""
        st = self.stochastic(mc.response(Xs, self.z), mc.response(Xs, self.z_s))
        f = st["rms_acc_cabin_w"] / self.passive
        smooth = self.rows == "smooth"
        pr = self.pulse_ratios(mc, Xs, windows=smooth, per_signal=True)
        pr[:, fixed] *= 1.0 - TUNE_PEAK_MARGIN  # peaks no controller moves: no margin
        cones = np.stack([1.0 - st[nm] / (b * (1.0 - TUNE_PEAK_MARGIN)) for nm, b in self.cones], axis=1)
        if smooth:  # per time window and per frequency (one smooth row each, not a max with kinks)
            rows = [_ratio_row(pr), cones, _ratio_row(st["sensitivity"] / max_sensitivity)]
        else:  # session 4's rows: one whole-run peak per (pulse, signal, side), the sensitivity peak
            rows = [1.0 - pr, cones, (1.0 - st["max_sensitivity"] / max_sensitivity)[:, None]]
        rho = self.spectral_radius([mc.to_ss(x) for x in Xs])
        rows.append((rho_max - rho)[:, None] * 100.0)
        return f, np.hstack(rows)

    def row_names(self) -> list[str]:
        """Names of the constraint rows of :meth:`values`, in their order (for progress lines)."""
        sides = ("upper", "lower")
        if self.rows == "peak":
            names = [f"{pm.pulse}:{s}:{side}" for pm in self.pulses for s in PEAK_SIGNALS for side in sides]
            return names + [nm for nm, _ in self.cones] + ["sensitivity_peak", "spectral_radius"]
        W = self.n_windows
        names = [f"{pm.pulse}:{s}:{side}:t{w * PEAK_WINDOW:.1f}{'+' if w == W - 1 else ''}"
                 for pm in self.pulses for s in PEAK_SIGNALS for side in sides for w in range(W)]
        names += [nm for nm, _ in self.cones]
        names += [f"sensitivity@{w:.3g}rad/s" for w in np.angle(self.z_s) / self.problem.sample_time]
        return names + ["spectral_radius"]

    def fixed_peaks(self, mc: ModalController, X: np.ndarray) -> np.ndarray:
        """Peaks (per pulse, signal, side, window) bit-identical over the perturbed rows `X` (the first one the
        point, the others its perturbations): set before the first command acts, no controller moves
        them, so they get no design margin (it could not be met, and SLSQP's linearized subproblem
        fails on a violated constraint with a zero gradient)."""
        R0 = self.pulse_ratios(mc, X, windows=self.rows == "smooth", per_signal=True)
        return np.all(R0[1:] == R0[0][None, :], axis=0)

    def holds(self, mc: ModalController, X: np.ndarray, st: dict[str, np.ndarray], rho: float, *,
              max_sensitivity: float, rho_max: float) -> tuple[bool, np.ndarray]:
        """Whether the tuned parameters (row ``X[1]``; `st` the stochastic values of `X`, `rho` its
        spectral radius) hold this load's spec: every pulse peak within the spec's effective limit and
        every RMS/σ bound, with no tolerance; the design-side bounds (sensitivity peak, spectral radius)
        to the optimizer's slack :data:`_SLACK`.  Returns the verdict and the pulse ratios on the spec."""
        spec = self.pulse_ratios(mc, X[1:], spec=True)
        ok = bool(np.all(spec <= 1.0))
        ok &= all(float(st[nm][1]) <= float(b) for nm, b in self.cones)
        ok &= float(st["max_sensitivity"][1]) <= max_sensitivity * (1.0 + _SLACK)
        ok &= float(rho) <= rho_max + 1e-6
        return ok, spec

    # ------------------------------------------------------------------ loop and pulses
    def spectral_radius(self, Ks: list[control.StateSpace]) -> np.ndarray:
        """Closed-loop spectral radius per controller (:func:`synth.lti.sampled.spectral_radius`)."""
        return np.asarray(spectral_radius(self.loop, Ks))

    @property
    def n_windows(self) -> int:
        """Time windows of the windowed pulse rows (:data:`PEAK_WINDOW`)."""
        return int(round(PEAK_WINDOWS_UNTIL / PEAK_WINDOW)) + 1

    def pulse_ratios(self, mc: ModalController, X: np.ndarray, *, per_signal: bool = False,
                     spec: bool = False, windows: bool = False) -> np.ndarray:
        """Worst peak / (tightened) effective limit per pulse, shape (nb, n_pulses), or with
        `per_signal` per (pulse, signal, side), shape (nb, n_pulses · S · 2) (smoother constraints),
        or with `windows` (implies `per_signal`) per (pulse, signal, side, time window), shape
        (nb, n_pulses · S · 2 · n_windows): the design's rows (:data:`PEAK_WINDOW`).

        `spec`: against the spec's effective limits themselves (no design margin).  A diverging
        member gets ``inf``.
        """
        nb = X.shape[0]
        a, Bs, Ds = [], [], []
        for x in X:
            ai, Bi, Di = mc.split(x)
            a.append(mc.A(ai))
            Bs.append(Bi)
            Ds.append(Di)
        Kb = ControllerBatch(np.stack(a), np.stack(Bs), np.repeat(mc.C[None, None, :], nb, axis=0),
                             np.stack(Ds)[:, None, :], mc.Ts)
        S, W = len(self.iz), self.n_windows
        spw = max(1, int(round(PEAK_WINDOW / mc.Ts)))
        out = np.empty((nb, len(self.pulses), S, 2, W))
        for ip, pm in enumerate(self.pulses):
            up, lo = (pm.upper_spec, pm.lower_spec) if spec else (pm.upper, pm.lower)
            r = simulate(self.loop, Kb, pm.substeps, road=pm.road, outputs=self.iz,
                         reducer=_WindowedRatioMax(up, lo, spw, W), on_divergence="mark")
            out[:, ip] = r.reduced
        if windows:
            return out.reshape(nb, -1)
        out = out.max(axis=4)
        return out.reshape(nb, -1) if per_signal else out.max(axis=(2, 3))


# =============================================================================================
# result and driver
# =============================================================================================
@dataclass(frozen=True)
class TuneResult:
    """Outcome of :func:`tune`.

    Attributes
    ----------
    controller : control.StateSpace
        The tuned discrete controller (same order and sample time as the start).
    start : control.StateSpace
        The starting controller.
    loads : tuple of float
    comfort : dict
        ``{load: (start, tuned)}`` weighted cabin RMS (design model).
    passive : dict
        ``{load: passive weighted cabin RMS}``.
    constraints : dict
        ``{load: {name: (start value, tuned value, bound)}}`` on the design model.
    feasible : bool
        On the design model, with no tolerance: every pulse peak of the tuned controller within the
        spec's effective limit and every RMS/σ bound held; the design-side bounds (sensitivity peak,
        spectral radius, pole radii) held to the optimizer's 1e-4 slack.  The design itself runs
        on limits tightened by :data:`TUNE_PEAK_MARGIN` (and the margins of
        :func:`synth.benchmark.limit._peak_limits`), which covers that slack and the grid.
    iterations : int
    seconds : float
    message : str
        The optimizer's message.
    history : tuple of float
        Objective per iteration.
    optimizer : dict
        Which optimizer ran and its facts (phase-1 iterations, accepted steps, …).
    """

    controller: control.StateSpace
    start: control.StateSpace
    loads: tuple[float, ...]
    comfort: dict[float, tuple[float, float]]
    passive: dict[float, float]
    constraints: dict[float, dict[str, tuple[float, float, float]]]
    feasible: bool
    iterations: int
    seconds: float
    message: str
    history: tuple[float, ...] = field(default=())
    optimizer: dict = field(default_factory=dict)


#: the optimizer's slack on a constraint row (a smaller violation counts as met while tuning) and on
#: the sensitivity bound in the final verdict
_SLACK = 1e-4


def _slsqp(at: Callable[[np.ndarray], tuple[float, np.ndarray, np.ndarray, np.ndarray]], y0: np.ndarray, *,
           max_iter: int, progress: Callable[[str], None] | None) -> tuple[np.ndarray, Any, list[float]]:
    """SLSQP on ``at(y) = (f, c, ∇f, ∂c/∂y)`` (constraints ``c ≥ 0``) from `y0`, the one driver of
    :func:`tune` and :func:`synth.benchmark.schedule.tune_scheduled`.

    Keeps the best iterate (least violation first, then the objective; SLSQP's last iterate can be a
    worse trial point when it stops on the iteration limit), never worse than the start.

    Returns
    -------
    y : numpy.ndarray
        The best iterate.
    res : scipy.optimize.OptimizeResult
    history : list of float
        Objective per iteration.
    """
    import scipy.optimize

    f_start, c_start, _, _ = at(y0)
    best = {"y": y0, "f": f_start, "viol": float(-min(np.min(c_start), 0.0))}  # never worse than the start
    history: list[float] = []

    def keep(y: np.ndarray) -> None:
        fv, cv, _, _ = at(y)
        viol = float(-min(np.min(cv), 0.0))
        if (viol < _SLACK and (best["viol"] >= _SLACK or fv < best["f"])) or (best["viol"] >= _SLACK and viol < best["viol"]):
            best.update(y=y.copy(), f=fv, viol=viol)
        history.append(fv)
        if progress:
            progress(f"iteration {len(history)}: objective {fv:.4f}, worst constraint {-viol:+.5f}")

    res = scipy.optimize.minimize(
        lambda y: at(y)[0], y0, jac=lambda y: at(y)[2], method="SLSQP",
        constraints=[{"type": "ineq", "fun": lambda y: at(y)[1], "jac": lambda y: at(y)[3]}],
        options={"maxiter": int(max_iter), "ftol": 1e-7}, callback=keep,
    )
    keep(res.x)
    return best["y"], res, history


#: the optimizers of :func:`tune` and :func:`synth.benchmark.schedule.tune_scheduled`
OPTIMIZERS = ("trust-region", "slsqp")
#: constraint-row formulations of the tuners: ``"peak"`` (one whole-run peak per pulse, signal and
#: side, ``1 − r``, the sensitivity peak: the fixed tuner's default, with which SLSQP holds every
#: loaded limit at −18.7 %) and ``"smooth"`` (per 0.1 s window, ``1/r − 1``, the sensitivity per
#: frequency: what the trust region needs, the scheduled tuner's default)
ROWS = ("peak", "smooth")


def _step_scale(mc: ModalController, x: np.ndarray) -> np.ndarray:
    """Trust-box scale per parameter of the tuners' scaled coordinates: 1 for ``B`` and ``D`` (relative
    to their start), and for a block's pole parameters (absolute) its distance to the unit circle
    ``1 − r`` (clipped to [1e-3, 0.1]): a step moves a slow pole by a fraction of its distance to
    instability, not by a fixed amount (a pole at 0.995 moved by 0.007 changes its time constant
    2.4-fold: the linear models of the pulse peaks failed at such steps)."""
    out = np.ones(mc.n_params)
    k = 0
    for b, r in zip(mc.blocks, mc.radii(mc.split(x)[0])):
        out[k:k + b] = float(np.clip(1.0 - r, 1e-3, 0.1))
        k += b
    return out


def _optimize(at: Callable[[np.ndarray], tuple[float, np.ndarray, np.ndarray, np.ndarray]], y0: np.ndarray,
              step_scale: np.ndarray, *, method: str, max_iter: int, max_seconds: float | None,
              progress: Callable[[str], None] | None,
              row_names: Sequence[str] | None = None) -> tuple[np.ndarray, str, int, list[float], dict]:
    """Run the chosen optimizer on scaled parameters `y0` (``step_scale``: the trust box per
    coordinate, :func:`_step_scale`; ``max_seconds``: the trust-region method's wall-clock budget,
    SLSQP has none; ``row_names``: the
    constraint rows' names for its progress lines).

    Returns the best iterate, the optimizer's message, its iteration count, the objective per
    iteration and a dict of optimizer facts for the summary."""
    if method == "slsqp":
        y, res, history = _slsqp(at, y0, max_iter=max_iter, progress=progress)
        return y, str(res.message), int(res.nit), history, {"optimizer": "SLSQP (scipy), finite differences"}
    if method != "trust-region":
        raise ParameterError(f"method must be one of {OPTIMIZERS}, got {method!r}")
    from synth.synthesis.trust_region import trust_region_sqp

    r = trust_region_sqp(at, y0, max_iter=max_iter, step_scale=step_scale, slack=_SLACK, max_seconds=max_seconds,
                         progress=progress, row_names=row_names)
    facts = {"optimizer": "two-phase trust-region SQP (synth.synthesis.trust_region), finite differences",
             "phase1_iterations": r.phase1_iterations, "accepted_steps": r.accepted, "final_radius": r.radius,
             "best_violation": r.violation, "violations": list(r.violations)}
    return r.x, r.message, r.nit, list(r.history), facts


def _check_problems(problems: Sequence[Any], Ts: float, what: str, max_sensitivity: float, rho_max: float,
                    pole_radius_max: float, method: str = "trust-region") -> None:
    """The checks of :func:`tune` and :func:`synth.benchmark.schedule.tune_scheduled` on their inputs."""
    if method not in OPTIMIZERS:
        raise ParameterError(f"method must be one of {OPTIMIZERS}, got {method!r}")
    if not problems:
        raise ParameterError("problems must name at least one load (a digital LimitProblem each)")
    for p in problems:
        if p.sample_time is None or abs(p.sample_time - Ts) > 1e-9 * Ts:
            raise ParameterError(f"every problem must be digital at the {what}'s Ts = {Ts} s, got {p.sample_time}")
    _check("max_sensitivity", max_sensitivity, 1.0, 1e6)
    _check("rho_max", rho_max, 0.0, 1.0)
    _check("pole_radius_max", pole_radius_max, 0.0, 1.0)


def _structure_params(mc: ModalController, K: control.StateSpace) -> np.ndarray:
    """Parameters of `K` in the modal structure `mc` (its ``A``, ``C``, ``Ts`` and inputs must be those of `mc`)."""
    from synth.synthesis.scheduled import modal_parameters

    A, B, C, D = ssdata(K)
    if not (K.isdtime(strict=True) and abs(float(K.dt) - mc.Ts) <= 1e-12 * mc.Ts):
        raise ParameterError(f"controller must be discrete at the structure's Ts = {mc.Ts} s, got dt = {K.dt}")
    if tuple(K.input_labels) != tuple(mc.inputs) or C.shape != (1, mc.n):
        raise DimensionError(f"controller must map {list(mc.inputs)} to one force with {mc.n} states")
    if np.max(np.abs(C[0] - mc.C)) > 1e-12 * max(1.0, float(np.max(np.abs(mc.C)))):
        raise ParameterError("controller C is not the structure's fixed C")
    return modal_parameters(mc.blocks, A, B, D)


def _check(name: str, value: float, lo: float, hi: float) -> float:
    if not (math.isfinite(value) and lo < value < hi):
        raise ParameterError(f"{name} must be in ({lo}, {hi}), got {value!r}")
    return float(value)


def tune(
    controller: control.StateSpace,
    problems: Sequence[Any],
    *,
    max_sensitivity: float = 2.5,
    rho_max: float = 0.9995,
    pole_radius_max: float = 0.998,
    max_iter: int = 80,
    horizon: float = 8.0,
    dt_max: float = 1.5e-3,
    fd_step: float = 1e-4,
    method: str = "slsqp",
    passive_margin: bool = False,
    rows: str = "peak",
    max_seconds: float | None = None,
    progress: Callable[[str], None] | None = None,
    structure: ModalController | None = None,
) -> TuneResult:
    """Tune a realized discrete controller against the spec of one or more loads (see module doc).

    Parameters
    ----------
    controller : control.StateSpace
        Discrete controller (``dt = Ts``), inputs :data:`synth.benchmark.evaluate.MEASUREMENTS`, ``u = K y``.
    problems : sequence of synth.benchmark.limit.LimitProblem
        One per load, digital at the controller's ``Ts`` (:meth:`LimitProblem.digital`): the spec.
    max_sensitivity : float
        Bound on the input-sensitivity peak of the sampled loop (robustness).
    rho_max : float
        Bound on the closed-loop spectral radius.
    pole_radius_max : float
        Bound on every controller pole radius (a stable controller).
    max_iter : int
        SLSQP iterations.
    horizon, dt_max : float
        Pulse simulation horizon and largest fine step, s.
    fd_step : float
        Relative finite-difference step.
    method : {"slsqp", "trust-region"}
        The optimizer: plain SLSQP (scipy; default: from the realized default design, loaded, it holds
        every limit at −18.7 % where the trust region stopped at −6.6 % in 80 iterations) or the two-phase
        trust-region SQP of :mod:`synth.synthesis.trust_region` (feasibility first: it reaches feasibility
        from starts where SLSQP stalls; the scheduled tuner's default).
    passive_margin : bool
        Tighten a limit that is the passive truck's own peak by the design margin too (see
        ``_LoadModel``; default False: it made the loaded tuning stall).
    rows : {"peak", "smooth"}
        Constraint-row formulation (:data:`ROWS`; default ``"peak"``: measured from the realized
        default design, loaded, SLSQP, 80 iterations: ``"peak"`` holds every limit at −18.7 %,
        ``"smooth"`` ends at −17.9 % missing one).
    max_seconds : float, optional
        Wall-clock budget of the trust-region optimizer (no new iteration after it).
    progress : callable, optional
        Called with a message per iteration.
    structure : ModalController, optional
        Tune in this modal structure (blocks, fixed ``C``) instead of the controller's own modal form:
        `controller` must already be in it (its ``A`` block diagonal of those blocks, its ``C`` that
        ``C``), and the result stays in it -- the vertices of a schedule tuned one load at a time
        (:func:`synth.benchmark.schedule.tune_vertices`) then share one structure.

    Returns
    -------
    TuneResult

    Raises
    ------
    ParameterError
        Bad input (continuous controller, a problem at another Ts or not digital).
    UnstableError
        The starting controller does not stabilize the sampled loop of some load.
    """
    t0 = time.perf_counter()
    if structure is None:
        mc, x0 = ModalController.from_ss(controller)
    else:
        mc, x0 = structure, _structure_params(structure, controller)
    _check_problems(problems, mc.Ts, "controller", max_sensitivity, rho_max, pole_radius_max, method)
    models = [_LoadModel(p, horizon, dt_max, passive_margin, rows) for p in problems]
    for m, p in zip(models, problems):
        rho = m.spectral_radius([controller])[0]
        if rho >= 1.0:
            raise UnstableError(f"the starting controller does not stabilize the sampled loop at load {p.load} "
                                f"(spectral radius {rho:.6f})")
    scale = np.maximum(np.abs(x0), 1e-6 * max(1.0, float(np.max(np.abs(x0)))))
    scale[: mc.n] = 1.0  # pole parameters: absolute (they live in (-1, 1))
    cache: dict[bytes, tuple[float, np.ndarray]] = {}
    box = _step_scale(mc, x0)  # the trust box per coordinate; the finite-difference steps scale with it
    # on the session-4 rows the session-4 finite differences (relative steps; the SLSQP result they give
    # is the committed one)
    fd_box = box if rows == "smooth" else np.ones_like(box)

    # peaks the controller cannot move get no design margin (_LoadModel.fixed_peaks)
    y0s = x0 / scale
    X0 = np.vstack([y0s, y0s[None, :] + np.diag(fd_step * np.maximum(1.0, np.abs(y0s)))]) * scale[None, :]
    fixed = [m.fixed_peaks(mc, X0) for m in models]

    def evaluate_batch(Xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Objective (nb,) and constraint vectors (nb, m) for parameter rows (unscaled)."""
        f = np.zeros(Xs.shape[0])
        cons = []
        for m, fx in zip(models, fixed):
            fl, cl = m.values(mc, Xs, fx, max_sensitivity=max_sensitivity, rho_max=rho_max)
            f += fl
            cons.append(cl)
        radii = np.stack([mc.radii(mc.split(x)[0]) for x in Xs])
        cons.append((pole_radius_max - radii) * 100.0)
        return f, np.hstack(cons)

    def at(y: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """Objective, constraints and their finite-difference gradients at scaled parameters `y`."""
        key = y.tobytes()
        if key not in cache:
            steps = fd_step * np.maximum(1.0, np.abs(y)) * fd_box  # smooth rows: a pole's step a fraction of its box
            Y = np.vstack([y, y[None, :] + np.diag(steps)])
            f, c = evaluate_batch(Y * scale[None, :])
            # a diverged trial point (unstable loop) is "far off", with a finite value
            f = np.where(np.isfinite(f), f, 1e3)
            c = np.where(np.isfinite(c), c, -1e3)
            gf = (f[1:] - f[0]) / steps
            gc = ((c[1:] - c[0][None, :]) / steps[:, None]).T
            cache.clear()
            cache[key] = (float(f[0]), c[0], gf, gc)
        return cache[key]

    names = [f"load {p.load}: {nm}" for m, p in zip(models, problems) for nm in m.row_names()]
    names += [f"pole radius {i}" for i in range(len(mc.blocks))]
    y_best, message, nit, history, facts = _optimize(at, x0 / scale, box, method=method, max_iter=max_iter,
                                                     max_seconds=max_seconds, progress=progress, row_names=names)
    K = mc.to_ss(y_best * scale)
    # report per load on the design model
    comfort, passive, constraints = {}, {}, {}
    feasible = bool(np.all(mc.radii(mc.split(y_best * scale)[0]) <= pole_radius_max + 1e-6))
    Xs = np.vstack([x0, y_best * scale])
    for m, p in zip(models, problems):
        st = m.stochastic(mc.response(Xs, m.z), mc.response(Xs, m.z_s))
        pr = m.pulse_ratios(mc, Xs)
        rho = m.spectral_radius([controller, K])
        L = float(p.load)
        comfort[L] = (float(st["rms_acc_cabin_w"][0]), float(st["rms_acc_cabin_w"][1]))
        passive[L] = float(m.passive)
        cs: dict[str, tuple[float, float, float]] = {}
        for j, pm in enumerate(m.pulses):
            cs[f"pulse_{pm.pulse}"] = (float(pr[0, j]), float(pr[1, j]), 1.0)
        for name, bound in m.cones:
            cs[name] = (float(st[name][0]), float(st[name][1]), float(bound))
        cs["max_sensitivity"] = (float(st["max_sensitivity"][0]), float(st["max_sensitivity"][1]), max_sensitivity)
        cs["spectral_radius"] = (float(rho[0]), float(rho[1]), rho_max)
        constraints[L] = cs
        # strict on the spec's limits (no tolerance), the optimizer's slack on the design-side bounds
        feasible &= m.holds(mc, Xs, st, float(rho[1]), max_sensitivity=max_sensitivity, rho_max=rho_max)[0]
    return TuneResult(
        controller=K, start=controller, loads=tuple(float(p.load) for p in problems), comfort=comfort,
        passive=passive, constraints=constraints, feasible=feasible,
        iterations=nit, seconds=time.perf_counter() - t0, message=message, history=tuple(history),
        optimizer=facts,
    )
