"""The load-scheduled truck controller: one ``K(θ)`` for every trailer load fraction ``θ ∈ [0, 1]``.

The static axle loads are measured (load sensors or the air-spring pressure) and constant during a
trip, so the controller may be scheduled on ``θ`` (SPEC: the trailer mass and inertia interpolate
linearly in ``θ``).  The route (docs/schedule.md says why):

* the tuner's real modal parametrization (:class:`synth.benchmark.tune.ModalController`) with the
  parameters affine in ``θ``, ``x(θ) = x0 + θ x1``
  (:class:`synth.synthesis.scheduled.ScheduledController`): one order ``n_c ≤ 14``, one ``Ts``, and
  an embedded evaluation that is one interpolation
  (:func:`synth.realize.export.scheduled_controller_to_c`);
* start: a fixed controller that holds every limit at every design load (``x1 = 0``), e.g. the
  dual-load tuned design; :func:`tune_scheduled` then tunes ``x0, x1`` jointly against the spec at
  every design load (default 0, 0.25, 0.5, 0.75, 1), with the constraints of
  :func:`synth.benchmark.tune.tune` per load (``_LoadModel``: the same exact models and margins);
  the best iterate is never worse than the start;
* the gradient needs one perturbed batch per load, not two: ``∂f_l/∂x1 = θ_l ∂f_l/∂x0``;
* the controller poles: a 2×2 block's radius is the norm of an affine function of ``θ`` and a 1×1
  block's the absolute value of one, both convex in ``θ``, so the pole-radius bound at ``θ = 0`` and
  ``θ = 1`` holds on all of ``[0, 1]``;
* closed-loop stability for every ``θ``: :func:`certify` (the certificate of
  :func:`synth.synthesis.scheduled.certify_stability` on the truck's sampled loop, with its
  independent eigenvalue check on a finer grid).

The evaluation (:func:`evaluate_schedule`) is :func:`synth.benchmark.evaluate.evaluate` of the
realized ``K(θ_l)`` at each load, with the 12-bit converters and the computation delay.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate import MEASUREMENTS
from synth.benchmark.params import TruckParameters
from synth.benchmark.spec import check_sample_time
from synth.benchmark.truck import _output_rows, second_order_model, truck_model
from synth.benchmark.tune import ModalController, _check_problems, _LoadModel, _optimize, _step_scale
from synth.exceptions import ParameterError, UnstableError
from synth.lti.parametric import MassFamily
from synth.lti.sampled import SampledLoop, sampled_loop
from synth.synthesis.scheduled import ScheduledController, StabilityCertificate, certify_stability

__all__ = ["SCHEDULE_LOADS", "ScheduledTuneResult", "start_schedule", "tune_scheduled", "tune_vertices", "truck_family",
           "truck_mass_family", "certify", "sensitivity_profile", "evaluate_schedule"]

#: Design and evaluation loads of the scheduled controller (issue 14).
SCHEDULE_LOADS = (0.0, 0.25, 0.5, 0.75, 1.0)


def check_realizable(Ks: ScheduledController) -> ScheduledController:
    """`Ks` if the benchmark can realize it: order ``n_c <= 14`` and ``Ts`` by eq. 4 (docs/benchmark.md §5).

    Raises
    ------
    RealizationError
        Naming the order or the sample time that eq. 4 does not admit.
    """

    check_sample_time(int(sum(Ks.blocks)), Ks.Ts)
    return Ks


def start_schedule(K: control.StateSpace) -> tuple[ScheduledController, Any]:
    """The constant schedule ``K(θ) = K`` in the tuner's modal form, and that form.

    Returns
    -------
    (ScheduledController, synth.benchmark.tune.ModalController)
    """

    mc, x = ModalController.from_ss(K)
    Ks = ScheduledController.affine(mc.blocks, mc.C[None, :], x, np.zeros_like(x), mc.Ts, mc.inputs, ("u",),
                                    name="K_scheduled")
    return check_realizable(Ks), mc


def _modal(Ks: ScheduledController) -> Any:

    if Ks.nu != 1 or Ks.ny != 4:
        raise ParameterError(f"the truck controller must map 4 measurements to 1 force, got {Ks.ny} -> {Ks.nu}")
    return ModalController(Ks.blocks, np.asarray(Ks.C)[0].copy(), Ks.Ts, Ks.inputs)


@dataclass(frozen=True)
class ScheduledTuneResult:
    """Outcome of :func:`tune_scheduled`.

    Attributes
    ----------
    controller, start : ScheduledController
    loads : tuple of float
        Design loads.
    comfort : dict
        ``{load: (start, tuned)}`` weighted cabin RMS on the design model, m/s².
    passive : dict
        ``{load: passive weighted cabin RMS}``.
    feasible : bool
        On the design model at every design load, as :attr:`synth.benchmark.tune.TuneResult.feasible`.
    worst : dict
        ``{load: (name, value / bound)}``: the constraint closest to (or over) its bound per load.
    iterations : int
    seconds : float
    message : str
    history : tuple of float
    optimizer : dict
        Which optimizer ran and its facts.
    """

    controller: ScheduledController
    start: ScheduledController
    loads: tuple[float, ...]
    comfort: dict[float, tuple[float, float]]
    passive: dict[float, float]
    feasible: bool
    worst: dict[float, tuple[str, float]]
    iterations: int
    seconds: float
    message: str
    history: tuple[float, ...] = field(default=())
    optimizer: dict = field(default_factory=dict)


def tune_scheduled(
    start: ScheduledController,
    problems: Sequence[Any],
    *,
    max_sensitivity: float = 2.5,
    rho_max: float = 0.9995,
    pole_radius_max: float = 0.998,
    max_iter: int = 20,
    horizon: float = 8.0,
    dt_max: float = 1.5e-3,
    fd_step: float = 1e-4,
    method: str = "trust-region",
    passive_margin: bool = True,
    rows: str = "smooth",
    max_seconds: float | None = None,
    progress: Callable[[str], None] | None = None,
) -> ScheduledTuneResult:
    """Tune an affine schedule ``x(θ) = x0 + θ x1`` against the spec at every design load.

    Parameters
    ----------
    start : ScheduledController
        Affine (knots 0 and 1), 4 measurements to 1 force; e.g. :func:`start_schedule` of a fixed
        controller that holds every limit at every load.
    problems : sequence of synth.benchmark.limit.LimitProblem
        One per design load, digital at ``start.Ts``.
    max_sensitivity, rho_max, pole_radius_max, max_iter, horizon, dt_max, fd_step, method, max_seconds, progress
        As for :func:`synth.benchmark.tune.tune`; here the trust region is the default optimizer (the
        schedule starts infeasible at some load, where SLSQP stalls).
    passive_margin : bool
        As for :func:`synth.benchmark.tune.tune`, default True here (K(θ) missed limits that are the
        passive truck's own peak by 0.03-0.08 % without it).
    rows : {"peak", "smooth"}
        As for :func:`synth.benchmark.tune.tune`, default ``"smooth"`` here (the trust region's rows).

    Returns
    -------
    ScheduledTuneResult

    Raises
    ------
    ParameterError
        A schedule that is not affine on [0, 1]; a problem at another Ts.
    UnstableError
        The start does not stabilize some design load.
    """
    t0 = time.perf_counter()
    if not isinstance(start, ScheduledController):
        raise ParameterError(f"start must be a ScheduledController, got {type(start).__name__}")
    check_realizable(start)
    if start.knots.tolist() != [0.0, 1.0]:
        raise ParameterError(f"start must be affine in theta on [0, 1] (knots [0, 1]), got knots {start.knots.tolist()}")
    mc = _modal(start)
    _check_problems(problems, mc.Ts, "schedule", max_sensitivity, rho_max, pole_radius_max, method)
    thetas = [float(p.load) for p in problems]
    models = [_LoadModel(p, horizon, dt_max, passive_margin, rows) for p in problems]
    p_ = mc.n_params
    x0s, x1s = start.X[0].copy(), start.X[1] - start.X[0]
    for m, th in zip(models, thetas):
        rho = m.spectral_radius([mc.to_ss(x0s + th * x1s)])[0]
        if rho >= 1.0:
            raise UnstableError(f"the start schedule does not stabilize the sampled loop at load {th} "
                                f"(spectral radius {rho:.6f})")
    sc = np.maximum(np.abs(x0s), 1e-6 * max(1.0, float(np.max(np.abs(x0s)))))
    sc[: mc.n] = 1.0
    scale = np.concatenate([sc, sc])

    # peaks no controller moves (bit-identical under every perturbation): no design margin (as tune)
    fixed = []
    for m, th in zip(models, thetas):
        xl = x0s + th * x1s
        X = np.vstack([xl, xl[None, :] + np.diag(fd_step * np.maximum(1.0, np.abs(xl)))])
        fixed.append(m.fixed_peaks(mc, X))

    cache: dict[bytes, tuple[float, np.ndarray, np.ndarray, np.ndarray]] = {}
    # the trust box: the fixed tuner's per pole, from the poles at the worse end of the range (x1 alike);
    # the finite-difference steps scale with it
    ss = np.minimum(_step_scale(mc, x0s), _step_scale(mc, x0s + x1s))

    def at(y: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        key = y.tobytes()
        if key in cache:
            return cache[key]
        x = y * scale
        x0, x1 = x[:p_], x[p_:]
        f_tot, gf = 0.0, np.zeros(2 * p_)
        cs, gcs = [], []
        for m, th, fx in zip(models, thetas, fixed):
            xl = x0 + th * x1
            steps = fd_step * np.maximum(1.0, np.abs(xl / sc)) * ss  # scaled x0 coordinates, poles by their box
            X = np.vstack([xl, xl[None, :] + np.diag(steps * sc)])
            f, c = m.values(mc, X, fx, max_sensitivity=max_sensitivity, rho_max=rho_max)
            f = np.where(np.isfinite(f), f, 1e3)
            c = np.where(np.isfinite(c), c, -1e3)
            g = (f[1:] - f[0]) / steps  # d f_l / d y0 (scaled x0)
            G = ((c[1:] - c[0][None, :]) / steps[:, None]).T
            f_tot += float(f[0])
            gf += np.concatenate([g, th * g])
            cs.append(c[0])
            gcs.append(np.hstack([G, th * G]))
        # controller pole radii at θ = 0 and 1 (convex in θ: all of [0, 1]); exact gradients by FD
        for th in (0.0, 1.0):
            xa = x0 + th * x1
            r0 = mc.radii(xa[: mc.n])
            cs.append((pole_radius_max - r0) * 100.0)
            J = np.zeros((r0.size, 2 * p_))
            for j in range(mc.n):
                e = np.zeros(mc.n)
                h = fd_step * max(1.0, abs(xa[j]))
                e[j] = h
                d = (mc.radii(xa[: mc.n] + e) - r0) / h * -100.0
                J[:, j] = d
                J[:, p_ + j] = th * d
            gcs.append(J)
        out = (f_tot, np.concatenate(cs), gf, np.vstack(gcs))
        cache.clear()
        cache[key] = out
        return out

    names = [f"load {th}: {nm}" for m, th in zip(models, thetas) for nm in m.row_names()]
    names += [f"theta {th}: pole radius {i}" for th in (0.0, 1.0) for i in range(len(mc.blocks))]
    y_best, message, nit, history, facts = _optimize(at, np.concatenate([x0s, x1s]) / scale, np.tile(ss, 2),
                                                     method=method,
                                                     max_iter=max_iter, max_seconds=max_seconds, progress=progress,
                                                     row_names=names)
    x = y_best * scale
    Ks = ScheduledController.affine(start.blocks, start.C, x[:p_], x[p_:], start.Ts, start.inputs, start.outputs,
                                    name=start.name)
    comfort, passive, worst = {}, {}, {}
    feasible = all(float(np.max(mc.radii(Ks.params(t)[: mc.n]), initial=0.0)) <= pole_radius_max + 1e-6
                   for t in (0.0, 1.0))
    for m, th, fx in zip(models, thetas, fixed):
        Xs = np.vstack([start.params(th), Ks.params(th)])
        st = m.stochastic(mc.response(Xs, m.z), mc.response(Xs, m.z_s))
        comfort[th] = (float(st["rms_acc_cabin_w"][0]), float(st["rms_acc_cabin_w"][1]))
        passive[th] = float(m.passive)
        rho = float(m.spectral_radius([mc.to_ss(Xs[1])])[0])
        ok, spec = m.holds(mc, Xs, st, rho, max_sensitivity=max_sensitivity, rho_max=rho_max)
        feasible &= ok
        ratios = {"pulses (spec)": float(np.max(spec)), "max_sensitivity": float(st["max_sensitivity"][1]) / max_sensitivity,
                  "spectral_radius": rho / rho_max, **{nm: float(st[nm][1]) / float(b) for nm, b in m.cones}}
        k = max(ratios, key=ratios.get)
        worst[th] = (k, ratios[k])
    return ScheduledTuneResult(controller=Ks, start=start, loads=tuple(thetas), comfort=comfort, passive=passive,
                               feasible=bool(feasible), worst=worst, iterations=nit,
                               seconds=time.perf_counter() - t0, message=message, history=tuple(history),
                               optimizer=facts)


def tune_vertices(
    start: ScheduledController,
    problems: Sequence[Any],
    *,
    max_sensitivity: float = 2.5,
    max_iter: int = 80,
    method: str = "slsqp",
    max_seconds: float | None = None,
    knots: str = "tune",
    quantizers: Any = None,
    interior: int = 0,
    order: str = "ascending",
    continuation: bool = False,
    only: Sequence[float] | None = None,
    progress: Callable[[str], None] | None = None,
) -> ScheduledTuneResult:
    """A piecewise-linear ``K(θ)`` with a knot at every design load, each knot tuned at its own load.

    The schedule is re-knotted at the design loads (``X_l = x_start(θ_l)``: the same controller as
    `start` at those loads); the parameters of knot ``l`` are then tuned by the fixed tuner
    (:func:`synth.benchmark.tune.tune`, its defaults: SLSQP on the session-4 rows) against the spec of
    load ``θ_l`` alone, in the schedule's one modal structure (``structure=``), so every knot stays a
    vertex of one interpolable ``K(θ)`` and ``K(θ_l)`` is exactly the design tuned for ``θ_l``.  Between
    the knots nothing is designed: stability there is what :func:`certify` proves (or refuses), and
    the controller-pole bound holds on each segment (a block's radius is convex along an affine
    segment).  Each knot's tune starts from its own load's ``K(θ_l)``, so a start that holds the
    limits everywhere (a tuned schedule) gives vertices that hold them too.

    Parameters
    ----------
    start : ScheduledController
    problems : sequence of synth.benchmark.limit.LimitProblem
        One per design load (digital at ``start.Ts``); the loads must include the range's ends.
    max_sensitivity, max_iter, method, max_seconds, progress
        As :func:`synth.benchmark.tune.tune`, per knot (``max_seconds`` per knot).
    knots : {"tune", "refine"}
        How each knot is designed: ``"tune"`` the fixed tuner (`method`); ``"refine"`` the refinement
        stage (:func:`synth.benchmark.refine.refine_realized`: trust-region SOCPs on the exact sampled
        loop of that load, ``max_iter`` steps in the first round, checked independently with
        `quantizers` and refined again where a pulse limit is exceeded), in the same modal structure.
    quantizers : mapping, optional
        ``knots="refine"``: the converters of the independent check
        (:func:`synth.benchmark.spec.measurement_quantizers`).
    interior : int
        ``knots="refine"``: loads per segment, equally spaced inside it, at which the refinement of a knot
        also holds the sampled loop of the interpolated ``K(θ)`` stable with ``|S| ≤ max_sensitivity``
        (:class:`synth.benchmark.refine.RobustPoint`, the neighbouring knots held).  The knots are refined
        in load order, each one against the interior loads of both its segments, so every segment's
        interior loads are held by the refinement of its upper knot, the last one to move it; each start
        must be stable there (a fixed start, or a certified schedule, is).  0: only the knots' own loads.
    order : {"ascending", "descending"}
        The order in which the knots are designed (by load).
    continuation : bool
        ``knots="refine"``: start each knot after the first from the knot designed just before it (its
        neighbour in `order`), a continuation in the load, where that start's loop is stable at the knot's
        load and interior loads; else (and for the first knot) from the start schedule's own ``K(θ_l)``.
        With a fixed start designed for one end of the range (e.g. the refined loaded default and
        ``order="descending"``), every knot starts from a design for a nearby load.
    only : sequence of float, optional
        ``knots="refine"``: design only the knots at these loads (the others are kept as the start
        schedule has them, their figures recomputed), e.g. to finish one knot of a schedule; each starts
        from its own value in the start schedule (continuation only from a knot designed in the same run).

    Returns
    -------
    ScheduledTuneResult
        ``iterations`` summed over the knots, ``history`` the concatenated per-knot histories.

    Raises
    ------
    ParameterError
        No design load, loads that do not cover the schedule's range, a repeated load.
    """
    from synth.benchmark.tune import _structure_params, tune

    if knots not in ("tune", "refine"):
        raise ParameterError(f"knots must be 'tune' or 'refine', got {knots!r}")
    if isinstance(interior, bool) or not isinstance(interior, (int, np.integer)) or not 0 <= interior <= 16:
        raise ParameterError(f"interior must be an integer in [0, 16] (loads per segment), got {interior!r}")
    if order not in ("ascending", "descending"):
        raise ParameterError(f"order must be 'ascending' or 'descending', got {order!r}")
    if continuation and knots != "refine":
        raise ParameterError(f"continuation starts each knot's refinement from its neighbour: it needs knots "
                             f"'refine', got knots {knots!r}")
    if only is not None:
        if knots != "refine":
            raise ParameterError(f"only designs a subset of refined knots: it needs knots 'refine', got {knots!r}")
        bad = [float(L) for L in only if float(L) not in [float(p.load) for p in problems]]
        if bad or not len(only):
            raise ParameterError(f"only must name design loads among {[float(p.load) for p in problems]}, got "
                                 f"{list(only)!r}")
    if interior and knots != "refine":
        raise ParameterError(f"interior loads are held by the refinement of the knots: they need knots 'refine', "
                             f"got knots {knots!r}")
    t0 = time.perf_counter()
    thetas = [float(p.load) for p in problems]
    lo, hi = start.range
    if not thetas:
        raise ParameterError("tune_vertices needs at least one load (one LimitProblem per design load)")
    if len(set(thetas)) != len(thetas):
        raise ParameterError(f"design loads must be distinct, got {thetas}")
    by_load = np.argsort(thetas)
    thetas = [thetas[i] for i in by_load]
    problems = [problems[i] for i in by_load]
    if thetas[0] != lo or thetas[-1] != hi:
        raise ParameterError(f"the design loads {thetas} must include the ends of the schedule's range [{lo}, {hi}]")
    re_knotted = ScheduledController(start.blocks, start.C, thetas, np.vstack([start.params(t) for t in thetas]),
                                     start.Ts, start.inputs, start.outputs, name=start.name)
    mc = _modal(re_knotted)
    comfort, passive, worst, history, nit, msgs, feasible = {}, {}, {}, [], 0, [], True
    current = [_structure_params(mc, re_knotted.at(t)) for t in thetas]  # knots as designed so far
    sequence = list(range(len(thetas)))[::(1 if order == "ascending" else -1)]
    for i_seq, l in enumerate(sequence):
        th, prob = thetas[l], problems[l]
        if progress is not None:
            progress(f"vertex theta = {th}: {'tuning' if knots == 'tune' else 'refining'} the knot at its own load")
        if knots == "refine":
            from synth.benchmark.refine import refine_realized

            rp = dataclasses.replace(prob, max_sensitivity=float(max_sensitivity))
            say = None if progress is None else (lambda m, th=th: progress(f"theta {th}: {m.strip()}"))
            design = only is None or th in [float(L) for L in only]
            starts = [("its start", re_knotted.at(th))]
            prev = sequence[i_seq - 1] if i_seq > 0 else None
            if continuation and design and prev is not None and (only is None or thetas[prev] in [float(L) for L in only]):
                # (a knot kept from the start schedule is no continuation start: the knot's own value is newer)
                starts.insert(0, (f"the knot at theta {thetas[prev]}", mc.to_ss(current[prev])))
            for j, (label, K_start) in enumerate(starts):
                try:
                    ref = refine_realized(K_start, rp, iterations=max_iter if design else 0, structure=mc,
                                          quantizers=quantizers, max_seconds=max_seconds, verify=design,
                                          robust_points=_interior_points(thetas, current, l, interior), progress=say)
                except UnstableError as exc:
                    if j + 1 == len(starts):
                        raise
                    if progress is not None:
                        progress(f"theta {th}: not started from {label} ({exc}); from {starts[j + 1][0]}")
                    continue
                if progress is not None and len(starts) > 1:
                    progress(f"theta {th}: started from {label}")
                break
            current[l] = _structure_params(mc, ref.controller)
            comfort[th], passive[th] = (ref.start.comfort, ref.final.comfort), ref.final.passive
            k = max(ref.final.violations, key=ref.final.violations.get)
            worst[th] = (k, 1.0 + ref.final.violations[k])
            feasible &= bool(ref.final.violation <= 0.0 and ref.verified is not False)
            nit += len(ref.steps)
            msgs.append(f"theta {th}: {'refined' if design else 'kept'}, {len(ref.steps)} steps, worst {k} "
                        f"{ref.final.violation:+.2e}, "
                        f"check {'passed' if ref.verified else 'not passed' if ref.verified is False else 'not run'}")
            continue
        res = tune(re_knotted.at(th), [prob], max_sensitivity=max_sensitivity, max_iter=max_iter, method=method,
                   max_seconds=max_seconds, structure=mc,
                   progress=None if progress is None else (lambda m, th=th: progress(f"theta {th}: {m}")))
        current[l] = _structure_params(mc, res.controller)
        comfort[th] = res.comfort[th]
        passive[th] = res.passive[th]
        ratios = {k: (v[1] / v[2] if v[2] else float(v[1])) for k, v in res.constraints[th].items()}
        k = max(ratios, key=ratios.get)
        worst[th] = (k, ratios[k])
        feasible &= res.feasible
        nit += res.iterations
        history += list(res.history)
        msgs.append(f"theta {th}: {res.message}")
    Ks = ScheduledController(start.blocks, start.C, thetas, np.vstack(current), start.Ts, start.inputs, start.outputs,
                             name=start.name)
    return ScheduledTuneResult(controller=Ks, start=re_knotted, loads=tuple(thetas), comfort=comfort, passive=passive,
                               feasible=bool(feasible), worst=worst, iterations=nit,
                               seconds=time.perf_counter() - t0, message="; ".join(msgs), history=tuple(history),
                               optimizer={"optimizer": method if knots == "tune" else "refine (trust-region SOCP)",
                                          "form": "vertices (one knot per design load, each "
                                                  + ("tuned" if knots == "tune" else "refined") + " at its own load)",
                                          "order": order, "continuation": bool(continuation),
                                          "interior_loads_per_segment": int(interior),
                                          "designed_loads": None if only is None else [float(L) for L in only]})


def _interior_points(thetas: Sequence[float], knots: Sequence[np.ndarray], l: int, per_segment: int) -> list:
    """The :class:`synth.benchmark.refine.RobustPoint` of knot `l`'s two segments: at
    ``θ = θ_a + t (θ_b − θ_a)``, ``t = j / (per_segment + 1)``, the interpolated parameters
    ``(1 − t) X_a + t X_b`` with the other knot held."""
    from synth.benchmark.refine import RobustPoint

    out = []
    for j in range(1, per_segment + 1):
        t = j / (per_segment + 1)
        if l > 0:  # segment (l-1, l): the refined knot is its upper end, weight t
            out.append(RobustPoint(thetas[l - 1] + t * (thetas[l] - thetas[l - 1]), t, (1.0 - t) * knots[l - 1]))
        if l + 1 < len(thetas):  # segment (l, l+1): the refined knot is its lower end, weight 1 - t
            out.append(RobustPoint(thetas[l] + t * (thetas[l + 1] - thetas[l]), 1.0 - t, t * knots[l + 1]))
    return out


def truck_family(Ts: float, *, delay_samples: int = 1,
                 factors: dict[str, float] | None = None) -> Callable[[float], SampledLoop]:
    """``θ ↦`` the sampled loop of the 10-DOF truck at load ``θ`` (hold at ``Ts``, delay, the
    measurements of :data:`synth.benchmark.evaluate.MEASUREMENTS`), the loop the evaluation uses."""

    def family(theta: float) -> SampledLoop:
        p = TruckParameters.at_load(float(theta))
        if factors:
            p = p.perturbed(**dict(factors))
        G = truck_model(p, active=True, dof=10)
        return sampled_loop(G, Ts, y=MEASUREMENTS, delay_samples=delay_samples)

    return family


def truck_mass_family(Ts: float, *, delay_samples: int = 1,
                      factors: dict[str, float] | None = None) -> MassFamily:
    """The sampled loop of :func:`truck_family` in the affine-mass form of :mod:`synth.lti.parametric`.

    Only the trailer's mass and pitch inertia depend on ``θ`` (docs/benchmark.md §2), and linearly,
    so ``M(θ) = M(0) + θ (M(1) − M(0))``; the damping, stiffness, actuator and kinematic data are
    the same at every load.  Both facts are checked here on the model (at ``θ = 0, ½, 1``), so a
    model in which another parameter moved with the load is refused rather than certified wrongly.

    Raises
    ------
    ParameterError
        The truck model is not of the affine-mass class in ``θ``.
    """
    def model(theta: float):
        p = TruckParameters.at_load(theta)
        if factors:
            p = p.perturbed(**dict(factors))
        return second_order_model(p, active=True, dof=10)

    m0, mh, m1 = model(0.0), model(0.5), model(1.0)
    scale = float(np.max(np.abs(m1.M)))
    if np.max(np.abs(mh.M - 0.5 * (m0.M + m1.M))) > 1e-12 * scale:
        raise ParameterError("the truck's mass matrix is not affine in the load fraction")
    for name in ("K", "B", "B_u"):
        a, b = np.asarray(getattr(m0, name)), np.asarray(getattr(m1, name))
        if np.max(np.abs(a - b)) > 1e-12 * max(1.0, float(np.max(np.abs(a)))):
            raise ParameterError(f"the truck's {name} depends on the load fraction: not of the affine-mass class")
    n = m0.n
    outputs = {name: (kind, key) for name, kind, key in _output_rows(m0)}  # the truck's own output table
    rows, lrows = [], []
    for name in MEASUREMENTS:
        kind, key = outputs[name]
        if kind not in ("defl", "acc"):
            raise ParameterError(f"measurement {name} is a {kind} output: not of the affine-mass form here")
        if kind == "defl":
            rows.append(np.concatenate([m0.deflections[key], np.zeros(n)]))
            lrows.append(np.zeros(n))
        else:
            if np.max(np.abs(m0.kinematics[key] - m1.kinematics[key])) > 0:
                raise ParameterError(f"the kinematics of {key} depend on the load fraction")
            rows.append(np.zeros(2 * n))
            lrows.append(np.asarray(m0.kinematics[key], float))
    Z = np.zeros((n, n))
    return MassFamily(
        A_c=np.block([[Z, np.eye(n)], [Z, Z]]), J=np.vstack([Z, np.eye(n)]), H=np.hstack([-m0.K, -m0.B]),
        b_c=np.zeros((2 * n, 1)), g=np.asarray(m0.B_u, float).reshape(n, 1), C_c=np.array(rows),
        L=np.array(lrows), d_c=np.zeros((len(MEASUREMENTS), 1)), M0=np.asarray(m0.M, float),
        M1=np.asarray(m1.M - m0.M, float), Ts=float(Ts), delay_samples=int(delay_samples),
        stiffness=np.asarray(m0.K, float))


def certify(Ks: ScheduledController, *, delay_samples: int = 1, factors: dict[str, float] | None = None,
            grid_points: int = 41, check_points: int = 201, max_depth: int = 12,
            substeps: int = 2, proven: bool = True) -> StabilityCertificate:
    """:func:`synth.synthesis.scheduled.certify_stability` of ``K(θ)`` on the truck family.

    With ``proven`` (default) the cells are covered by the proven Taylor model of the truck's
    affine-mass loop (:func:`truck_mass_family`, ``lipschitz_source = "proven (Taylor model)"``);
    otherwise by the chord estimate of a Lipschitz bound (not a proof).  Either way the spectral
    radius is also checked independently on ``check_points`` uniform points.
    """
    lo, hi = Ks.range
    mass = truck_mass_family(Ks.Ts, delay_samples=delay_samples, factors=factors) if proven else None
    return certify_stability(truck_family(Ks.Ts, delay_samples=delay_samples, factors=factors), Ks,
                             grid=np.linspace(lo, hi, grid_points), max_depth=max_depth, substeps=substeps,
                             check_points=check_points, proven=mass)


def sensitivity_profile(Ks: ScheduledController, thetas: Sequence[float], *, delay_samples: int = 1,
                        factors: dict[str, float] | None = None) -> np.ndarray:
    """``‖1 / (1 − K(θ) G_yu(θ))‖∞`` at each load of `thetas`: the input-sensitivity peak of the realized
    ``K(θ)`` on the sampled truck with the delay, by a path of its own (the certificate's
    :func:`truck_family` loop, the converter sampling just before the hold switches:
    ``G_yu(z) = z^{−d} (C (zI − Φ)⁻¹ Γ_u + D z^{−1})``, closed by
    :func:`synth.benchmark.limit.closed_loop.sensitivity_norm`); ``inf`` where the loop is unstable."""
    from synth.benchmark.limit.closed_loop import sensitivity_norm

    family = truck_family(Ks.Ts, delay_samples=delay_samples, factors=factors)
    out = np.empty(len(thetas))
    for i, th in enumerate(thetas):
        lp = family(float(th))
        iy, iu = list(lp.iy), list(lp.iu)
        unit = control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]], lp.Ts)  # z^{-1}
        G = control.ss(lp.Phi, lp.Gam_u, lp.C[iy], np.zeros((len(iy), len(iu))), lp.Ts) \
            + control.ss([], [], [], lp.D[np.ix_(iy, iu)], lp.Ts) * unit
        for _ in range(lp.delay_samples):
            G = G * unit
        out[i] = sensitivity_norm(Ks.at(float(th)), G)
    return out


def evaluate_schedule(cfg: Any, controllers: dict[str, ScheduledController | control.StateSpace],
                      loads: Sequence[float], *, progress: Callable[[str], None] | None = None) -> Any:
    """:func:`synth.benchmark.pipeline.evaluate_controllers` of each controller at each load, a
    schedule realized at that load (``K(θ_l)``), a fixed controller as it is.

    Returns
    -------
    synth.benchmark.pipeline.DesignEvaluation
        Forms named as the keys of `controllers`.
    """
    from synth.benchmark.pipeline import DesignEvaluation, evaluate_controllers

    evs, unst = [], []
    for L in loads:
        c = cfg.model_copy(update={"evaluation": cfg.evaluation.model_copy(update={"loads": [float(L)]})})
        forms = {name: (K.at(float(L)) if isinstance(K, ScheduledController) else K) for name, K in controllers.items()}
        ev = evaluate_controllers(c, forms, progress=progress)
        evs += list(ev.evaluations)
        unst += list(ev.instabilities)
    return DesignEvaluation(evaluations=tuple(evs), instabilities=tuple(unst))
