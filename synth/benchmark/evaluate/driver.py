"""The evaluation driver: :func:`evaluate` (one controller form at several loads, roads and pulses)
and :func:`evaluate_forms`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate.constants import (
    DEFAULT_MAX_EXCEEDANCE,
    MEASUREMENTS,
    _OMEGA_MAX,
    _PULSE_NAMES,
    _ROAD_NAMES,
)
from synth.benchmark.evaluate.controller import _as_controller, _as_filter
from synth.benchmark.evaluate.figures import Evaluation, Figure, Scenario
from synth.benchmark.evaluate.models import (
    _AntiAliased,
    _check_stable,
    _limits,
    _pulse_table,
    _road_names,
    _table7,
)
from synth.benchmark.evaluate.passive import (
    _check_names,
    _passive_pulse,
    _passive_stochastic,
    _pulse_figures,
    _stochastic_figures,
)
from synth.benchmark.evaluate.pulses import _pulse_values, _simulate_pulse
from synth.benchmark.evaluate.stochastic import _spectral, _stochastic_values
from synth.benchmark.params import TruckParameters
from synth.exceptions import ParameterError


def evaluate(
    controller: control.StateSpace | control.TransferFunction | None,
    *,
    loads: Sequence[float] = (1.0, 0.0),
    v: float = 25.0,
    roads: Sequence[str] = _ROAD_NAMES,
    pulses: Sequence[str] = _PULSE_NAMES,
    noise: Mapping[str, float] | Sequence[float] | None = None,
    quantizers: Mapping[str, Callable[[Any], Any]] | Sequence[Callable[[Any], Any]] | None = None,
    delay_samples: int = 1,
    params_factors: Mapping[str, float] | None = None,
    noise_band: float = _OMEGA_MAX,
    max_exceedance: float = DEFAULT_MAX_EXCEEDANCE,
    anti_alias: Any = None,
) -> Evaluation:
    """Evaluate a controller (or the passive truck) against every limit of the benchmark.

    Parameters
    ----------
    controller : control.StateSpace, control.TransferFunction or None
        ``u = K y`` from :data:`MEASUREMENTS` (4 inputs, in that order or labelled with those names)
        to the force ``u`` [N].  Continuous (``dt = 0``), discrete (``dt = Ts``: run with a ZOH,
        `delay_samples` of computation delay and `quantizers`), or None for the passive truck.
    loads : sequence of float
        Trailer load fractions in [0, 1].
    v : float
        Forward speed, m/s (> 0).
    roads : sequence of str
        Stochastic road classes (``"minor"``, ``"motorway"``).
    pulses : sequence of str
        Rounded pulses of Table 2, at their Table 2 amplitudes.
    noise : mapping or sequence of float, optional
        Two-sided white measurement-noise intensities ``N_i`` [unit² s] per measurement, white over
        ``|ω| ≤ noise_band`` (variance ``N_i · noise_band / π``).  Enter the RMS figures only.  For a
        discrete controller the sampler folds the band into its Nyquist band; when `noise` is None
        and the `quantizers` have a ``noise_variance``, that variance is used per sample.
    quantizers : mapping or sequence of callables, optional
        Measurement converters (e.g. :class:`synth.realize.quantize.Quantizer`) used by the sampled-data
        pulse simulation of a discrete controller.
    delay_samples : int
        Computation delay of a discrete controller, samples.
    params_factors : mapping, optional
        Relative parameter changes, :meth:`TruckParameters.perturbed` (applied to the design and
        to its passive reference alike).
    anti_alias : synth.lti.aliasing.AntiAliasFilter, optional
        Analog anti-alias filter in front of every measurement (in series with the truck's
        measurement outputs, phase lag included) for the controlled truck, any form; the passive
        reference has no controller and is unchanged.  Default: none (the benchmark as specified).
    noise_band : float
        Band of the white measurement noise, rad/s (default π/0.002 s, as
        :func:`synth.realize.quantize.noise_intensity`).
    max_exceedance : float
        Allowed probability of a stochastic deflection (or the force) exceeding its limit
        (default ``2(1 - Φ(3))`` = 0.0027, a 3σ limit).
    Returns
    -------
    Evaluation

    Raises
    ------
    ParameterError
        Unknown road or pulse, load outside [0, 1], non-positive speed, bad noise or delay.
    DimensionError
        A controller that does not map 4 measurements to 1 force.
    UnstableError
        The closed loop is unstable at one of the loads.
    """

    if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v > 0):
        raise ParameterError(f"speed v must be a positive finite number in m/s, got {v!r}")
    v = float(v)
    roads = _check_names(roads, _road_names(), "road")
    pulses = _check_names(pulses, tuple(_pulse_table()), "pulse")
    loads_t = tuple(loads) if not isinstance(loads, (int, float)) else (loads,)
    for L in loads_t:
        if not (isinstance(L, (int, float, np.floating)) and 0.0 <= float(L) <= 1.0):
            raise ParameterError(f"load fraction must be in [0, 1], got {L!r}")
    if not 0.0 < max_exceedance < 1.0:
        raise ParameterError(f"max_exceedance must be a probability in (0, 1), got {max_exceedance}")
    ctrl = _as_controller(
        controller, noise=noise, quantizers=quantizers, delay_samples=delay_samples, noise_band=noise_band
    )
    if ctrl.Ts is not None and noise is None and ctrl.quantizers is not None:
        var = [getattr(q, "noise_variance", 0.0) for q in ctrl.quantizers]
        ctrl = dataclasses.replace(ctrl, noise=np.asarray(var, dtype=float) * math.pi / ctrl.noise_band)
    force_limit = _table7()["force"]["peak"]
    figures: list[Figure] = []
    warnings: list[str] = []
    for L in loads_t:
        L = float(L)
        params = TruckParameters.at_load(L)
        if params_factors:
            params = params.perturbed(**dict(params_factors))
        limits = _limits(params)
        pa = params if anti_alias is None else _AntiAliased(params, _as_filter(anti_alias))
        poles = _check_stable(pa, ctrl, L) if ctrl.K is not None else None
        sp = _spectral(pa, v, ctrl, poles) if ctrl.K is not None else None
        for road in roads:
            sc = Scenario(L, v, road=road)
            p = _passive_stochastic(params, v, road)
            d = p if sp is None else _stochastic_values(pa, v, road, ctrl, sp)
            figures += _stochastic_figures(sc, d, p, limits, max_exceedance, force_limit)
        for pulse in pulses:
            sc = Scenario(L, v, pulse=pulse)
            p, p_decayed = _passive_pulse(params, v, pulse, ctrl.Ts if ctrl.K is not None else None)
            if not p_decayed:
                warnings.append(f"{sc.label()}: passive response has not decayed at the end of the horizon")
            info: dict[str, Any] = {}
            if ctrl.K is None:
                d = p
            else:
                series, info = _simulate_pulse(pa, v, pulse, ctrl, poles)
                d = _pulse_values(series, held_force=ctrl.Ts is not None)
                if not info["decayed"]:
                    warnings.append(f"{sc.label()}: response has not decayed at the end of the horizon")
                if info.get("clipped"):
                    for m, c in zip(MEASUREMENTS, info["clipped"]):
                        if c:
                            warnings.append(f"{sc.label()}: measurement {m} clipped in {c} samples")
            figures += _pulse_figures(sc, d, p, limits, force_limit, info)
    return Evaluation(figures=tuple(figures), form=ctrl.form, warnings=tuple(warnings))


def evaluate_forms(
    forms: Mapping[str, control.StateSpace | None], **kwargs: Any
) -> dict[str, Evaluation]:
    """:func:`evaluate` for several controller forms (e.g. full, reduced, discrete) at once.

    The passive reference is computed once and shared (it is cached).  Keyword arguments are those
    of :func:`evaluate`; `quantizers` and `delay_samples` only act on discrete forms.

    Returns
    -------
    dict of str to Evaluation
        In the order of `forms`.
    """
    return {name: evaluate(K, **kwargs) for name, K in forms.items()}
