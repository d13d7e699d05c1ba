"""From a limit to a realizable design: reduction of the attaining controller, Tustin at eq. 4 and the
evaluation of every form.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from synth.benchmark.evaluate import evaluate, MEASUREMENTS
from synth.benchmark.limit.closed_loop import _realization_metrics
from synth.benchmark.limit.results import LimitRealization, LimitResult
from synth.benchmark.limit.solve import _worst_peak
from synth.benchmark.spec import check_sample_time, measurement_quantizers, sample_time
from synth.exceptions import ParameterError, UnstableError
from synth.lti.discretize import from_tustin, tustin
from synth.realize.reduction import reduce_controller


def realize_limit(
    result: LimitResult,
    *,
    max_order: int = 14,
    tol: float = 0.05,
    methods: Sequence[str] = ("stability", "weighted", "balanced", "coprime"),
    bits: int = 12,
    delay_samples: int = 1,
) -> LimitRealization:
    """Feed the attaining controller through the realization chain and evaluate what survives.

    Closed-loop-aware reduction to ``n_c ≤ max_order`` (:func:`synth.realize.reduction.reduce_controller`
    with the comfort, σ and noise-force metrics of the limit problem, ``tol`` relative growth),
    Tustin at ``Ts(n_c)`` (eq. 4), one sample of computation delay, `bits`-bit quantized
    measurements; each form evaluated with :func:`synth.benchmark.evaluate.evaluate` on the problem's road and
    pulses.

    Returns
    -------
    LimitRealization

    Raises
    ------
    RealizationError
        No reduced controller of order ≤ `max_order` passes (from the reduction).
    """

    data = result.data
    if data is None:
        raise ParameterError("result has no problem data (result.data is None); compute it with synth.benchmark.limit")
    p = result.problem
    if p.sample_time is not None:  # the orders eq. 4 allows at the design's Ts
        max_order = min(max_order, max(n for n in range(15) if sample_time(n) <= p.sample_time * (1 + 1e-12)))
    names = list(data.G.output_labels)
    rows = [names.index("acc_cabin"), *[names.index(m) for m in MEASUREMENTS]]
    if p.sample_time is None:
        plant, K_full = data.G[rows, :], result.controller
        metrics = lambda K: _realization_metrics(data, K)  # noqa: E731
    else:
        # a digital K(Q) is reduced in the Tustin w-plane, where the sampled loop is a continuous
        # loop with the same stability (the bilinear map takes the unit disc onto the left half-plane)

        plant, K_full = from_tustin(data.Gd[rows, :]), from_tustin(result.controller)
        metrics = lambda K: _realization_metrics(data, tustin(K, p.sample_time))  # noqa: E731
    ref = metrics(K_full)
    red = reduce_controller(K_full, metrics=metrics, reference=ref, max_order=max_order, tol=tol,
                            methods=tuple(methods), plant=plant, direction="upper", strict=False)
    Kr = red.controller
    # a digital limit was designed for its own Ts (any order up to the one eq. 4 allows there)
    Ts = check_sample_time(Kr.nstates, p.sample_time) if p.sample_time is not None else sample_time(Kr.nstates)
    Kd = tustin(Kr, Ts)
    L = float(p.load)
    noise = dict(zip(MEASUREMENTS, p.noise))
    kw = dict(loads=(L,), v=p.v, roads=(p.road,), pulses=p.pulses, noise_band=p.noise_band,
              params_factors=dict(p.factors) or None, anti_alias=p.anti_alias)
    evs: dict[str, Any] = {}
    evs["limit"] = result.verification.evaluation if (result.verification and result.verification.evaluation) else \
        evaluate(result.controller, noise=noise, delay_samples=p.delay_samples, **kw)
    for name, K in (("reduced", Kr),):
        if p.sample_time is not None:  # the reduced digital controller is the discrete one
            continue
        try:
            evs[name] = evaluate(K, noise=noise, **kw)
        except UnstableError:
            evs[name] = None
    qs = measurement_quantizers(dict(zip(MEASUREMENTS, p.ranges)), bits=bits)
    try:
        evs["discrete"] = evaluate(Kd, quantizers=[qs[m] for m in MEASUREMENTS], delay_samples=delay_samples, **kw)
    except UnstableError:
        evs["discrete"] = None
    comfort, imp, worst, force, passed = {}, {}, {}, {}, {}
    for name, ev in evs.items():
        if ev is None:
            comfort[name], imp[name], worst[name], force[name], passed[name] = (
                float("inf"), float("-inf"), float("inf"), float("inf"), False)
            continue
        f = ev.figure("rms_acc_cabin_w", load=L, road=p.road)
        comfort[name], imp[name] = f.value, 1.0 - f.value / f.passive_value
        worst[name] = _worst_peak(ev, L, p.pulses, p.force_limit)[0]
        force[name] = max((ev.figure("peak_force_actuator", load=L, pulse=q).value for q in p.pulses), default=0.0)
        passed[name] = ev.passed
    comfort["passive"] = result.passive
    return LimitRealization(
        order=int(Kr.nstates), method=red.method, Ts=float(Ts), reduced=Kr, discrete=Kd, comfort_rms=comfort,
        improvement=imp, worst_peak_ratio=worst, peak_force=force, passed=passed, reduction_ok=bool(red.ok),
        evaluations=evs,
    )
