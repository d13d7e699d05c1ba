"""One design end to end: the stages of ``synth run`` chained as pure functions.

::

    config ─► build_plant ─► objectives ─► synthesize (LMI, verified)
           ─► reduce (n_c ≤ 14, verified on the 10-DOF plant) ─► Tustin at Ts(n_c)
           ─► one-sample delay check ─► evaluation (full / reduced / discrete vs passive)

Each stage returns an immutable value; :func:`run_design` returns them all in a
:class:`DesignResult`. Nothing here touches files (see :mod:`synth.results`).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import control

from synth.synthesis import objectives as obj
from synth.benchmark.plant import TruckPlant, build_plant, expand_inputs
from synth.benchmark.config import DesignConfig, config_hash
from synth.exceptions import UnstableError

__all__ = ["DesignResult", "DesignPass", "DesignEvaluation", "structure_key", "make_objectives", "run_design", "realize", "Progress"]

Progress = Callable[[str], None]


@dataclass(frozen=True)
class DesignResult:
    """Everything one design produced, stage by stage.

    Attributes
    ----------
    config, config_hash
        The resolved configuration and its hash.
    plant : TruckPlant
        The generalized plant used for design (and its blocks).
    verify_plant : TruckPlant
        The 10-DOF generalized plant the reduced controllers are verified on.
    synthesis : synth.synthesis.lmi.SynthesisResult
        Full-order controller, LMI bounds and verified values.
    reduction : synth.realize.reduction.ReductionResult
        Reduced controller, order table.
    objective_names : tuple of str
    reduced_values : tuple of float
        Verified objective values of the reduced controller on ``verify_plant``.
    Ts : float
        Sample time (eq. 4 at n_c, or the configured slower one).
    discrete : control.StateSpace
        Tustin discretization of the reduced controller.
    delay : synth.lti.discretize.DelayCheck
        Sampled-data loop with the one-sample delay.
    evaluation : synth.benchmark.evaluate.Evaluation or None
        Figures against every limit, beside the passive truck.
    timings : dict
        Wall time per stage, s (summed over the design passes).
    design_passes : tuple of DesignPass
        The passes of the delay-aware design iteration (``design.delay``; one for a delay-blind design).
    refinement : synth.benchmark.refine.RefineResult or None
        The refinement of the realized controller (``design.refine``); ``discrete`` is then its
        controller and ``delay`` its sampled loop.
    """

    config: DesignConfig
    config_hash: str
    plant: TruckPlant
    verify_plant: TruckPlant
    synthesis: object
    objective_names: tuple[str, ...]
    objectives: tuple
    reduction: object
    reduced_values: tuple[float, ...]
    Ts: float
    discrete: control.StateSpace
    delay: object
    evaluation: object
    timings: dict = field(default_factory=dict)
    design_passes: tuple = ()
    refinement: object = None

    @property
    def verified(self) -> bool:
        """Every objective verified within its bound on the full-order loop, stable realized loop."""
        return bool(
            all(o.ok for o in self.synthesis.objectives)
            and self.delay.stable
        )

    @property
    def meets_spec(self) -> bool | None:
        """Every evaluated limit held (None when not evaluated)."""
        return None if self.evaluation is None else bool(self.evaluation.passed)

    @property
    def meets_limits(self) -> bool | None:
        """Every evaluated limit held but the Table 7 power references (None when not evaluated)."""
        return None if self.evaluation is None else bool(self.evaluation.passed_limits)


def make_objectives(cfg: DesignConfig, tp: TruckPlant) -> list[obj.Objective]:
    """Translate the config's objectives into synth objectives on the plant's signal names."""
    out: list[obj.Objective] = []
    for oc in cfg.objectives:
        if oc.kind == "poles":
            out.append(obj.PoleRegion(
                alpha=oc.alpha, radius=oc.radius,
                angle=None if oc.angle is None else math.radians(oc.angle),
            ))
            continue
        w = expand_inputs(oc.w, tp.groups)
        kw = dict(w=w, z=oc.z, weight=oc.weight, bound=oc.bound)
        if oc.kind == "h2":
            out.append(obj.H2(**kw))
        elif oc.kind == "hinf":
            out.append(obj.Hinf(**kw))
        elif oc.kind == "genh2":
            out.append(obj.GenH2(per_output=oc.per_output, **kw))
        elif oc.kind == "star":
            out.append(obj.StarNorm(lam=oc.lam, **kw))
    if cfg.solver.max_pole is not None and not any(isinstance(o, obj.PoleRegion) for o in out):
        out.append(obj.PoleRegion(radius=cfg.solver.max_pole))
    return out


def _channel_objectives(objectives, names):
    pairs = [(n, o) for n, o in zip(names, objectives) if not isinstance(o, obj.PoleRegion)]
    return [p[0] for p in pairs], [p[1] for p in pairs]


def realize(cfg: DesignConfig, K_full: control.StateSpace, P_verify, objectives, names,
            full_values, *, progress: Progress | None = None, P_check=None):
    """Reduce, discretize and delay-check a full-order controller.

    ``P_verify`` (the 10-DOF plant of the design, with its delay model if any) judges the
    reduction; ``P_check`` (default ``P_verify``) is the plant of the sampled-data delay check: it
    must not model the computation delay, which the check adds exactly.

    Returns
    -------
    (reduction, reduced_values, Ts, discrete, delay_check)
    """
    from synth.benchmark.spec import check_sample_time, sample_time
    from synth.lti.discretize import tustin
    from synth.realize.reduction import reduce_controller
    from synth.synthesis.verify import objective_values

    ch_names, ch_obj = _channel_objectives(objectives, names)

    def metrics(K):
        vals = objective_values(P_verify, K, ch_obj)
        return dict(zip(ch_names, vals))

    reference = dict(zip(ch_names, full_values))
    if progress:
        progress("reducing the controller")
    red = reduce_controller(
        K_full, metrics=metrics, reference=reference, max_order=cfg.reduction.max_order,
        tol=cfg.reduction.tol, methods=tuple(cfg.reduction.methods), plant=P_verify,
        strict=cfg.reduction.strict,
    )
    Kr = red.controller
    nc = Kr.nstates
    reduced_values = tuple(objective_values(P_verify, Kr, ch_obj))
    if cfg.discretization.Ts is not None:
        Ts = check_sample_time(nc, cfg.discretization.Ts)
    else:
        Ts = sample_time(nc)
    if progress:
        progress(f"discretizing (Tustin, n_c = {nc}, Ts = {Ts * 1e3:.2f} ms) and checking the delay")
    Kd = tustin(Kr, Ts, prewarp=cfg.discretization.prewarp)
    dc = check_delay(cfg, P_verify if P_check is None else P_check, Kd, ch_obj, K=Kr)
    return red, reduced_values, Ts, Kd, dc


def check_delay(cfg: DesignConfig, P_check, Kd: control.StateSpace, channel_objectives, *, K=None):
    """The sampled-data loop of `Kd` with the configured computation delay on ``P_check`` (a plant
    without a model of that delay), its norms on the first objective's channels
    (:func:`synth.lti.discretize.delay_check`); `K` the continuous controller of the "continuous"
    norms (default ``from_tustin(Kd)``)."""
    from synth.benchmark.spec import benchmark_spec, sample_time
    from synth.lti.discretize import delay_check

    first = channel_objectives[0]
    w_sel = list(first.w) if first.w is not None else list(P_check.w)
    z_sel = list(first.z) if first.z is not None else list(P_check.z)
    return delay_check(P_check.sys, Kd, K=K, u=list(P_check.u), y=list(P_check.y), w=w_sel, z=z_sel,
                       delay=cfg.discretization.delay_samples == 1, min_sample_time=sample_time,
                       max_sample_time=benchmark_spec().sample_time.ts_max)


def structure_key(cfg: DesignConfig) -> str:
    """Hash of everything that shapes the compiled LMI problem, the swept values excluded.

    Two points with equal keys differ only in objective weight and bound *values* (each
    weight and bound present in both or absent in both), so one compiled
    :class:`~synth.synthesis.lmi.SynthesisProblem` serves both through its Parameters.

    Parameters
    ----------
    cfg : DesignConfig

    Returns
    -------
    str
        16 hex digits.
    """
    import hashlib

    data = cfg.model_dump(mode="json", by_alias=True)
    for o in data["objectives"]:
        o["weight"] = o["weight"] is not None
        o["bound"] = o["bound"] is not None
    for k in ("name", "description", "sweep", "output", "evaluation", "reduction", "discretization"):
        data.pop(k, None)
    payload = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


def _prepare(cfg: DesignConfig, cache: dict | None):
    """Plants, objectives and the compiled LMI problem of ``cfg`` (from ``cache`` when it has them).

    The cache is keyed by :func:`structure_key`: everything that shapes the
    compiled problem, the weight and bound values excluded (they are cvxpy Parameters).

    Returns
    -------
    (tp, tp10, objectives, problem, reused)
    """
    from synth.synthesis.lmi import SynthesisProblem

    key = None
    if cache is not None:
        key = structure_key(cfg)
        if key in cache:
            tp, tp10, problem = cache[key]
            return tp, tp10, make_objectives(cfg, tp), problem, True
    tp = build_plant(cfg)
    if cfg.truck.design_dof != 10:
        tp10 = build_plant(cfg.model_copy(update={"truck": cfg.truck.model_copy(update={"design_dof": 10})}))
    else:
        tp10 = tp
    objectives = make_objectives(cfg, tp)
    design_plant, _bal = conditioned_plant(cfg, tp)
    problem = SynthesisProblem(design_plant, objectives, solver=cfg.solver.name,
                               solver_options=_solver_options(cfg), pole_guard=None, method=cfg.solver.method)
    if cache is not None:
        cache[key] = (tp, tp10, problem)
    return tp, tp10, objectives, problem, False


def run_design(cfg: DesignConfig, *, evaluate: bool = True, progress: Progress | None = None,
               cache: dict | None = None) -> DesignResult:
    """Run one design end to end.

    Parameters
    ----------
    cfg : DesignConfig
    evaluate : bool
        Evaluate against the benchmark limits (the slowest stage after synthesis).
    progress : callable, optional
        Called with a short message at the start of each stage.

    Returns
    -------
    DesignResult

    cache : dict, optional
        Compiled LMI problems by structure (sweeps pass one per worker): a problem of the same
        structure is re-solved with new weight and bound Parameters instead of rebuilt.

    Raises
    ------
    VerificationError
        A verified value exceeds its LMI bound beyond ``solver.verify_rtol``.
    UnstableError
        The sampled-data loop with the one-sample delay is unstable.
    """
    from synth.benchmark.plant import actuator_lag, design_sample_time

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    say = progress or (lambda msg: None)
    dl = cfg.design.delay
    tp_check = None
    if dl.model != "none":  # the delay check adds the exact delay: its plant must not model it too
        blind = cfg.model_copy(update={
            "truck": cfg.truck.model_copy(update={"design_dof": 10}),
            "design": cfg.design.model_copy(update={"delay": dl.model_copy(update={"model": "none"})})})
        tp_check = build_plant(blind)
    passes = []
    Ts_design = design_sample_time(cfg)
    for k in range(1 + (dl.iterate if dl.model != "none" else 0)):
        pcfg = cfg if k == 0 else cfg.model_copy(update={
            "design": cfg.design.model_copy(update={"delay": dl.model_copy(update={"Ts": Ts_design})})})
        if dl.model != "none":
            say(f"design pass {k + 1}: actuator lag {actuator_lag(pcfg) * 1e3:.2f} ms "
                f"({dl.lag_samples:g} x Ts = {Ts_design * 1e3:.2f} ms, Pade order {dl.order})")
        p = _design_pass(pcfg, cache, say, timings, tp_check)
        p["Ts_design"] = Ts_design
        passes.append(p)
        if abs(p["Ts"] - Ts_design) <= 0.05 * Ts_design:
            break  # the pass designed for the sample time it realized (always so for a fixed discretization.Ts)
        Ts_design = p["Ts"]  # redesign for the order the reduction reached
    # the last stable pass that designed for at least the lag it realized, else the last stable one, else the last
    stable = [p for p in passes if p["dc"].stable]
    covered = [p for p in stable if p["Ts_design"] >= 0.95 * p["Ts"]]
    chosen = covered[-1] if covered else stable[-1] if stable else passes[-1]
    tp, tp10, syn, names, objectives = chosen["tp"], chosen["tp10"], chosen["syn"], chosen["names"], chosen["objectives"]
    red, reduced_values, Ts, Kd, dc = chosen["red"], chosen["reduced_values"], chosen["Ts"], chosen["Kd"], chosen["dc"]
    design_passes = tuple(
        DesignPass(Ts_design=q["Ts_design"], lag=q["lag"], n_c=q["red"].controller.nstates, Ts=q["Ts"],
                   spectral_radius=float(q["dc"].spectral_radius), chosen=q is chosen)
        for q in passes)
    if not dc.stable:
        raise UnstableError(
            f"the sampled-data loop with the one-sample delay is unstable (spectral radius "
            f"{dc.spectral_radius:.6f} ≥ 1) at n_c = {red.controller.nstates}, Ts = {Ts:.4f} s"
            + (f" (design passes at Ts = {', '.join(f'{q.Ts_design * 1e3:.2f}' for q in design_passes)} ms)"
               if dl.model != "none" else "")
        )

    refinement = None
    rc = cfg.design.refine
    if rc.iterations > 0:
        from synth.benchmark.refine import refine_problem, refine_realized
        from synth.benchmark.spec import measurement_quantizers

        say(f"refining the realized controller (n_c = {Kd.nstates}, Ts = {Ts * 1e3:.2f} ms; up to "
            f"{rc.iterations} convex steps on the sampled loop, |S| <= {rc.max_sensitivity:g})")
        t = time.perf_counter()
        refinement = refine_realized(
            Kd, refine_problem(cfg, Ts, max_sensitivity=rc.max_sensitivity), iterations=rc.iterations,
            trust=rc.trust, penalty=rc.penalty, pole_radius=rc.pole_radius, verify=rc.verify,
            verify_rounds=rc.verify_rounds, quantizers=measurement_quantizers(dict(cfg.noise.ranges)),
            robust_loads=tuple(rc.robust_loads), pull_poles=rc.pull_poles, restore=rc.restore,
            max_seconds=None if rc.max_minutes is None else 60.0 * rc.max_minutes, progress=say)
        Kd = refinement.controller
        P_check = chosen["tp10"].plant if tp_check is None else tp_check.plant
        dc = check_delay(cfg, P_check, Kd, _channel_objectives(objectives, names)[1])
        timings["refinement"] = time.perf_counter() - t
        if not dc.stable:  # the stage accepts only loops its exact model finds stable: a disagreement
            raise UnstableError(
                f"the refined controller's sampled-data loop with the delay is unstable in the delay check "
                f"(spectral radius {dc.spectral_radius:.6f})")

    ev = None
    if evaluate:
        say("evaluating against every limit of the benchmark (exact delays, loaded and unloaded)")
        t = time.perf_counter()
        ev = evaluate_design(cfg, syn.controller, red.controller, Kd, progress=progress)
        timings["evaluation"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    return DesignResult(
        config=cfg, config_hash=config_hash(cfg), plant=tp, verify_plant=tp10, synthesis=syn,
        objective_names=names, objectives=tuple(objectives), reduction=red,
        reduced_values=reduced_values, Ts=Ts, discrete=Kd, delay=dc, evaluation=ev, timings=timings,
        design_passes=design_passes, refinement=refinement,
    )


def _design_pass(cfg: DesignConfig, cache: dict | None, say: Progress, timings: dict, tp_check) -> dict:
    """One synthesis + realization of ``cfg`` (a pass of the delay-design iteration of :func:`run_design`)."""
    from synth.benchmark.plant import actuator_lag
    from synth.synthesis.verify import objective_values

    t0 = time.perf_counter()
    say("building the generalized plant and the LMI problem")
    tp, tp10, objectives, problem, reused = _prepare(cfg, cache)
    timings["plant"] = timings.get("plant", 0.0) + time.perf_counter() - t0
    names = tuple(cfg.objective_names())
    if len(objectives) > len(names):
        names = names + ("realizable",)
    say(f"synthesizing ({cfg.solver.method}, {problem.plant.nx} design-plant states, {len(objectives)} objectives"
        + (", compiled problem reused)" if reused else ")"))
    t = time.perf_counter()
    channel = [o for o in objectives if not isinstance(o, obj.PoleRegion)]
    syn = problem.solve(
        weights=[o.effective_weight for o in channel],
        bounds=[o.bound if o.bound is not None else None for o in channel],
        backoff=cfg.solver.backoff, check=True, rtol=cfg.solver.verify_rtol, recovery=cfg.solver.backoff,
        recovery_pole=RECOVERY_POLE_FACTOR * _fastest_pole(problem.plant),
        refine=cfg.solver.refine,
    )
    timings["synthesis"] = timings.get("synthesis", 0.0) + time.perf_counter() - t
    ch_names, ch_obj = _channel_objectives(objectives, names)
    full_values = tuple(objective_values(tp10.plant, syn.controller, ch_obj))
    t = time.perf_counter()
    red, reduced_values, Ts, Kd, dc = realize(cfg, syn.controller, tp10.plant, objectives, names, full_values,
                                              progress=say, P_check=None if tp_check is None else tp_check.plant)
    timings["realization"] = timings.get("realization", 0.0) + time.perf_counter() - t
    return dict(tp=tp, tp10=tp10, syn=syn, names=names, objectives=objectives, red=red,
                reduced_values=reduced_values, Ts=Ts, Kd=Kd, dc=dc, lag=actuator_lag(cfg))


@dataclass(frozen=True)
class DesignPass:
    """One pass of the delay-aware design iteration (``design.delay``, :func:`run_design`).

    Attributes
    ----------
    Ts_design : float
        Sample time the pass's design plant modelled, s.
    lag : float
        Actuator lag modelled (``lag_samples × Ts_design``; 0 for a delay-blind design), s.
    n_c : int
        Order the reduction reached.
    Ts : float
        Sample time of that order (eq. 4, or the configured one), s.
    spectral_radius : float
        Of the sampled-data loop with the one-sample delay (< 1: stable).
    chosen : bool
        The pass the result reports: the last stable pass whose design Ts covers its realized Ts (within
        5 %), else the last stable one.
    """

    Ts_design: float
    lag: float
    n_c: int
    Ts: float
    spectral_radius: float
    chosen: bool


#: On the exact H2 path the back-off budget (solver.backoff) buys robustness (synth.synthesis.lmi
#: SynthesisProblem.solve, ``recovery``): input sensitivity peak ≤ 2 and controller poles no faster
#: than this factor times the plant's fastest pole.  Measured on problems/h2_default.yaml (plant
#: 100.5 rad/s): the H2 optimum (2819 rad/s, input peak 204) is unstable unloaded; with the input
#: recovery alone (2870 rad/s) the exact-delay discrete loop is unstable loaded and unloaded, at
#: 1429 rad/s (×2 measurement noise) too; at 704 rad/s (×4, +0.31 % cost) every form is stable.
RECOVERY_POLE_FACTOR = 10.0


def _fastest_pole(P) -> float:
    import numpy as np

    return float(np.max(np.abs(np.linalg.eigvals(P.A)))) if P.nx else 1.0


def conditioned_plant(cfg: DesignConfig, tp: TruckPlant):
    """The plant the LMIs see: LQG-balanced and truncated per ``solver.balance`` / ``solver.truncate``.

    Returns
    -------
    (GeneralizedPlant, Balanced or None)
    """
    if cfg.solver.balance == "none":
        return tp.plant, None
    from synth.synthesis.conditioning import lqg_balance

    used_z = sorted({z for o in cfg.objectives if o.kind != "poles" for z in (o.z or tp.plant.z)})
    if "force" not in used_z:
        used_z.append("force")
    bal = lqg_balance(tp.plant, w=None, z=used_z, truncate=cfg.solver.truncate)
    return bal.plant, bal


@dataclass(frozen=True)
class DesignEvaluation:
    """The evaluation of every controller form of a design, per load.

    Attributes
    ----------
    evaluations : tuple of (form, load, synth.benchmark.evaluate.Evaluation)
        One entry per controller form (``full``, ``reduced``, ``discrete``) and load
        where the closed loop is stable.
    instabilities : tuple of (form, load, message)
        Form and load where the closed loop is unstable: nothing else is evaluated
        there, and the design fails the spec.
    """

    evaluations: tuple
    instabilities: tuple

    @property
    def figures(self) -> tuple:
        """Every figure as ``(form, Figure)``."""
        return tuple((form, f) for form, _load, ev in self.evaluations for f in ev.figures)

    @property
    def failures(self) -> tuple:
        """Failing figures as ``(form, Figure)``."""
        return tuple((form, f) for form, f in self.figures if f.passed is False)

    @property
    def passed(self) -> bool:
        """Every form stable at every load and every limit held."""
        return not self.instabilities and all(ev.passed for _f, _l, ev in self.evaluations)

    @property
    def passed_limits(self) -> bool:
        """As :attr:`passed`, the Table 7 power references apart (:attr:`Evaluation.passed_limits`)."""
        return not self.instabilities and all(ev.passed_limits for _f, _l, ev in self.evaluations)

    @property
    def warnings(self) -> tuple:
        return tuple(f"{form}, load {load:g}: {w}" for form, load, ev in self.evaluations for w in ev.warnings)

    def table(self, *, only_limits: bool = False) -> str:
        """Plain-text tables per form and load."""
        parts = []
        for form, load, message in self.instabilities:
            parts.append(f"== {form}, load {load:g}: UNSTABLE ({message})")
        for form, load, ev in self.evaluations:
            parts.append(f"== {form} controller, load {load:g}")
            parts.append(ev.table(only_limits=only_limits))
        return "\n".join(parts)


def evaluate_design(cfg: DesignConfig, K_full, K_red, K_disc, *, progress: Progress | None = None) -> DesignEvaluation:
    """Evaluate the configured controller forms against every limit, beside the passive truck.

    `progress` (optional) is called before each (form, load), as :func:`evaluate_controllers`.
    """
    forms = {"full": K_full, "reduced": K_red, "discrete": K_disc}
    return evaluate_controllers(cfg, {f: forms[f] for f in cfg.evaluation.forms}, progress=progress)


def evaluate_controllers(cfg: DesignConfig, forms: dict, *, progress: Progress | None = None) -> DesignEvaluation:
    """Evaluate named controllers against every limit of the config's evaluation section.

    Each controller at every configured load (an unstable loop is recorded, not raised), with the
    true 12-bit noise and, for discrete ones, the configured converters and computation delay.
    `progress` (optional) is called with ``"evaluating <form> at load <L> (k/n)"`` before each.
    """
    from synth.benchmark.plant import noise_sigmas
    from synth.benchmark.evaluate import evaluate
    from synth.benchmark.spec import measurement_quantizers

    sig = noise_sigmas(cfg, design=False)  # the true 12-bit noise, whatever the design assumed
    noise = {name: s**2 for name, s in sig.items()}  # unit-intensity white noise scaled by σ
    quant = measurement_quantizers(dict(cfg.noise.ranges))
    evaluations, unstable = [], []
    n, k = len(forms) * len(cfg.evaluation.loads), 0
    for form in forms:
        for load in cfg.evaluation.loads:
            k += 1
            if progress is not None:
                progress(f"evaluating {form} at load {load:g} ({k}/{n})")
            try:
                ev = evaluate(
                    forms[form], loads=(load,), v=cfg.speed, roads=tuple(cfg.evaluation.roads),
                    pulses=tuple(cfg.evaluation.pulses), noise=noise, quantizers=quant,
                    delay_samples=cfg.discretization.delay_samples,
                    params_factors=dict(cfg.truck.factors) or None,
                    anti_alias=cfg.discretization.anti_alias_filter(),
                )
            except UnstableError as exc:
                unstable.append((form, float(load), str(exc)))
                continue
            evaluations.append((form, float(load), ev))
    return DesignEvaluation(evaluations=tuple(evaluations), instabilities=tuple(unstable))


def _solver_options(cfg: DesignConfig) -> dict:
    from synth.synthesis.lmi import solver_settings

    return solver_settings(cfg.solver.name, cfg.solver.tol, cfg.solver.max_iter)
