""":func:`prepare`: everything the SOCP needs for one :class:`LimitProblem` and basis (frequency
maps, cones, pulse data, the input-sensitivity grid).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate import MEASUREMENTS
from synth.benchmark.evaluate.models import _refinement
from synth.benchmark.evaluate.stochastic import _pole_images
from synth.benchmark.limit.data import LimitData, SensitivityData, SpecBound, SpecModel, _Cone
from synth.benchmark.limit.frequency import (
    ResponseCache,
    _cone,
    _frequency_maps,
    _grid,
    _passive_reference,
    _road_psd,
    _road_vector,
)
from synth.benchmark.limit.problem import LimitProblem, STOCHASTIC_SIGNALS
from synth.benchmark.limit.pulses import _pulse_data, pulse_spec
from synth.benchmark.limit.youla import _nominal_loop, nominal_controller
from synth.benchmark.limits import deflection_limits
from synth.benchmark.truck import truck_model
from synth.exceptions import ParameterError, UnstableError
from synth.lti.aliasing import filter_outputs
from synth.lti.discretize import sampled_plant, tustin
from synth.lti.response import frequency_response, quadrature_weights
from synth.youla.basis import OrthonormalBasis, discrete_basis


def truck_plants(problem: LimitProblem) -> tuple[control.StateSpace, control.StateSpace | None]:
    """The active truck at the problem's load (with the analog anti-alias filter in front of every
    converter, if any) and, for a digital problem, its exact sampled model with the computation delay
    (None for a continuous one)."""
    G = truck_model(problem.params(), active=True)
    if problem.anti_alias is not None:  # the analog filter in front of every converter
        G = filter_outputs(G, problem.anti_alias, MEASUREMENTS)
    if problem.sample_time is None:
        return G, None
    return G, sampled_plant(G, problem.sample_time, problem.delay_samples)


def spec_model(
    problem: LimitProblem,
    *,
    points_per_decade: int = 200,
    points_per_period: int = 16,
    horizon: float = 10.0,
    dt_max: float = 1e-3,
    decay_window: float = 2.0,
    omega_f: float | None = None,
    filter_order: int = 1,
    nominal_gain: float | None = None,
    nominal: control.StateSpace | None = None,
    aliasing: bool = True,
    passive: Any = None,
    cache: ResponseCache | None = None,
) -> SpecModel:
    """The spec of `problem` as a controller sees it, independent of any Youla basis.

    The truck (and the sampled truck of a digital problem), a stabilizing nominal controller and its
    loop maps on the frequency grid (refined at the nominal loop's lightly damped poles), the road,
    the RMS bounds (k·σ rule, explicit bounds, noise force), the pulses' grids and effective limits,
    and the passive reference.  :func:`prepare` adds a basis to it; the tuner
    (:mod:`synth.benchmark.tune`) evaluates its controllers on it.  The parameters are those of
    :func:`prepare`; `passive` is a precomputed passive :class:`synth.benchmark.evaluate.Evaluation`
    of the problem (computed when None), `cache` a :class:`synth.benchmark.limit.frequency.ResponseCache`
    of the same problem and grid settings (the plant's responses kept across rebuilds).

    Returns
    -------
    SpecModel
    """
    if not (horizon > decay_window > 0):
        raise ParameterError(f"horizon must exceed decay_window > 0, got horizon={horizon}, decay_window={decay_window}")
    params = problem.params()
    G, Gd = truck_plants(problem)
    if problem.sample_time is None:
        omega_f = 200.0 if omega_f is None else omega_f
        K0 = nominal if nominal is not None else nominal_controller(
            params, omega_f=omega_f, filter_order=filter_order, gain=1.0 if nominal_gain is None else nominal_gain)
        nl = _nominal_loop(G, K0)
        unstable = np.max(np.linalg.eigvals(nl["A"]).real) >= 0
    else:
        Ts = problem.sample_time
        omega_f = 100.0 if omega_f is None else omega_f

        def radius(g: float) -> tuple[float, control.StateSpace]:
            k0d = tustin(nominal_controller(params, omega_f=omega_f, filter_order=filter_order, gain=g), Ts)
            return float(np.max(np.abs(np.linalg.eigvals(_nominal_loop(Gd, k0d)["A"])))), k0d

        if nominal is not None:
            if not (nominal.isdtime(strict=True) and abs(float(nominal.dt) - Ts) <= 1e-9 * Ts):
                raise ParameterError(f"nominal must be a discrete controller at Ts = {Ts} s for this problem")
            K0 = nominal
            rho = float(np.max(np.abs(np.linalg.eigvals(_nominal_loop(Gd, K0)["A"]))))
        else:
            gains = [nominal_gain] if nominal_gain is not None else list(np.geomspace(0.02, 1.0, 15))
            rho, K0 = min((radius(float(g)) for g in gains), key=lambda x: x[0])
        nl = _nominal_loop(Gd, K0)
        unstable = rho >= 1.0
    if unstable:
        if nominal is not None:
            where = ("the truck's sampled loop with the delay" if problem.sample_time is not None else "the truck")
            raise UnstableError(f"the given nominal controller does not stabilize {where} at load {problem.load}")
        raise UnstableError(f"nominal controller (omega_f={omega_f}) does not stabilize the truck at load {problem.load}")
    passive = _passive_reference(problem) if passive is None else passive
    omega = _grid(problem, params, points_per_decade, points_per_period, aliasing)
    # the nominal loop's poles are poles of every closed-loop map: resolve the lightly damped ones
    # (the digital nominal loop has one at ~ -0.2 1/s) as the evaluation does
    nominal_poles = np.linalg.eigvals(nl["A"]).astype(complex)
    ev_nom = nominal_poles
    if Gd is not None:  # a sampled loop's pole peaks at every image ω + m ω_s
        ev_nom = _pole_images(np.log(ev_nom[np.abs(ev_nom) > 1e-12]) / Ts, Ts, 0.0, float(omega[-1]))
    extra = _refinement(ev_nom, omega)
    if extra.size:
        omega = np.unique(np.concatenate([omega, extra]))
    r = _road_vector(problem, params, omega)
    if Gd is None:
        fm = _frequency_maps(G, K0, r, omega)
    else:
        if cache is not None:
            cache.check((problem, points_per_decade, points_per_period, aliasing))
        fm = _frequency_maps(G, K0, r, omega, Gd=Gd, delay_samples=problem.delay_samples, aliasing=aliasing,
                             cache=cache)
    fm = dataclasses.replace(fm, psd=_road_psd(problem, omega), r=r)
    bounds: list[SpecBound] = []
    passive_sigma: dict[str, float] = {}
    explicit = dict(problem.rms_bounds)
    if problem.road_filter is None:
        lim = deflection_limits(params)
        for sname in STOCHASTIC_SIGNALS:
            passive_sigma[sname] = float(passive.figure(f"rms_{sname}", load=float(problem.load), road=problem.road).value)
            if problem.k_sigma is None or sname in explicit:
                continue
            lo, hi = (float(x) for x in lim[sname])
            bound = max(min(hi, -lo) / problem.k_sigma, passive_sigma[sname])
            bounds.append(SpecBound(f"sigma_{sname}", sname, "sigma", bound))
    elif problem.k_sigma is not None and not set(STOCHASTIC_SIGNALS) <= set(explicit):
        raise ParameterError("with a road_filter the k-sigma rule needs no Table 1 road: give k_sigma=None and rms_bounds")
    for sname, b in explicit.items():
        bounds.append(SpecBound(f"rms_{sname}", sname, "rms", b))
    if problem.noise_force_rms is not None and any(x > 0 for x in problem.noise):
        bounds.append(SpecBound("noise_force_rms", "force_actuator", "noise_force", float(problem.noise_force_rms)))
    pulses = tuple(pulse_spec(problem, params, passive, p, horizon=horizon, dt_max=dt_max, decay_window=decay_window)
                   for p in problem.pulses)
    pas = float("nan")
    if problem.road_filter is None:
        pas = float(passive.figure("rms_acc_cabin_w", load=float(problem.load), road=problem.road).value)
    return SpecModel(problem=problem, G=G, Gd=Gd, K0=K0, nominal_poles=nominal_poles, frequency=fm,
                     bounds=tuple(bounds), pulses=pulses, passive=passive, passive_rms=pas,
                     passive_sigma=passive_sigma)


def prepare(
    problem: LimitProblem,
    basis: OrthonormalBasis,
    *,
    points_per_decade: int = 200,
    points_per_period: int = 16,
    horizon: float = 10.0,
    dt_max: float = 1e-3,
    dt_store_slow: float = 0.01,
    decay_fraction: float = 0.05,
    decay_window: float = 2.0,
    omega_f: float | None = None,
    filter_order: int = 1,
    nominal_gain: float | None = None,
    nominal: control.StateSpace | None = None,
    aliasing: bool = True,
    passive: Any = None,
    compress: str = "qr",
    cache: ResponseCache | None = None,
    sensitivity_at_poles: bool = False,
) -> LimitData:
    """Build the data of the SOCP: the spec model (:func:`spec_model`) with the basis, i.e. the
    frequency-domain cones and the stored pulse responses.

    Parameters
    ----------
    problem : LimitProblem
    basis : OrthonormalBasis
    points_per_decade, points_per_period : int
        Frequency grid (:func:`synth.lti.response.frequency_grid`): log density and points per period
        of the trailer-axle delay ripple.
    horizon : float
        Design horizon of the pulse responses, s (must outlast the responses: see `decay_fraction`).
    dt_max : float
        Largest simulation step, s (also ≤ l_d/v / 50 per pulse, continuous problems; digital ones ≤ l_d/v / 20 in whole substeps of Ts).
    dt_store_slow : float
        Samples are kept at every step until ``τ_t + 3 l_d/v + 1 s`` and every `dt_store_slow` s after.
    decay_fraction, decay_window : float
        On the last `decay_window` seconds of the horizon every bounded signal must stay within
        `decay_fraction` of its limit (no slow tails parked beyond the horizon).
    omega_f : float, optional
        Filter corner of the nominal controller, rad/s (default 200, digital problems 100).
    filter_order : int
        Of the nominal controller (:func:`nominal_controller`).
    nominal_gain : float, optional
        Fraction of the passive damping the nominal controller emulates (default 1; for digital
        problems the value in [0.02, 1] with the most stable sampled nominal loop: the hold and
        the delay make the full damper unstable at Ts ≥ 6 ms).
    nominal : control.StateSpace, optional
        Any stabilizing controller to parametrize around instead of the emulated damper
        (continuous, or discrete at ``problem.sample_time`` for a digital problem), e.g. a
        realized LMI design: ``Q = 0`` is then that design, and a small ``Q`` a correction of it.
    aliasing : bool
        Digital problems: the exact sampled-data model (default; the held force's harmonics and the
        road band above the grid, :func:`_frequency_maps`).  ``False``: the fundamental-only model,
        kept only to show what it misses (tests/test_aliasing.py).
    passive : synth.benchmark.evaluate.Evaluation, optional
        The passive truck's evaluation at this problem, if already computed.
    compress : str
        How each cone is factored (:data:`synth.benchmark.limit.frequency.COMPRESS`): ``"qr"``
        (default) or ``"gram"`` (eigendecomposition of the Gram matrix: faster, and rank-revealing).
    cache : synth.benchmark.limit.frequency.ResponseCache, optional
        Digital problems: the plant's controller-independent responses, kept across rebuilds of the
        same problem (:func:`spec_model`).
    sensitivity_at_poles : bool
        The sensitivity grid also resolves the nominal loop's lightly damped poles
        (:func:`_sensitivity_data`).

    Returns
    -------
    LimitData
    """
    if not 0 < decay_fraction <= 1:
        raise ParameterError(f"decay_fraction must be in (0, 1], got {decay_fraction}")
    model = spec_model(problem, points_per_decade=points_per_decade, points_per_period=points_per_period,
                       horizon=horizon, dt_max=dt_max, decay_window=decay_window, omega_f=omega_f,
                       filter_order=filter_order, nominal_gain=nominal_gain, nominal=nominal,
                       aliasing=aliasing, passive=passive, cache=cache)
    params = problem.params()
    G, Gd, K0, fm = model.G, model.Gd, model.K0, model.frequency
    omega, psd = fm.omega, fm.psd
    if Gd is None:
        phi = basis.response(1j * omega)
    else:
        basis = discrete_basis(basis, problem.sample_time)
        phi = basis.response(np.exp(1j * omega * problem.sample_time))
    wq = quadrature_weights(omega)
    scale = 1e5 / np.asarray(problem.ranges)
    R, rr, rest = _cone(fm, phi, scale, psd, wq, problem, "acc_cabin_w", compress=compress)
    cones: list[_Cone] = [_Cone("rms_acc_cabin_w", R, rr, rest, None, "objective")]
    for b in model.bounds:
        R, rr, rest = _cone(fm, phi, scale, psd, wq, problem, b.signal, road=b.kind != "noise_force",
                            compress=compress)
        cones.append(_Cone(b.name, R, rr, rest, b.bound, b.kind))
    pulses = tuple(_pulse_data(problem, params, G, K0, basis, scale, ps, dt_store_slow=dt_store_slow)
                   for ps in model.pulses)
    sens = None
    if problem.max_sensitivity is not None:
        sens = _sensitivity_data(problem, G if Gd is None else Gd, K0, basis, scale, at_poles=sensitivity_at_poles)
    x0 = np.zeros(4 * basis.size)
    return LimitData(
        problem=problem, basis=basis, scale=scale, omega=omega, cones=tuple(cones), pulses=pulses,
        passive_rms=model.passive_rms, nominal_rms=cones[0].value(x0), K0=K0, G=G,
        passive_sigma=model.passive_sigma, Gd=Gd,
        frequency=dataclasses.replace(fm, phi=phi), decay_fraction=float(decay_fraction),
        sensitivity=sens, model=model,
    )


def sensitivity_grid(problem: LimitProblem, n: int = 400) -> np.ndarray:
    """Grid of the sensitivity bound, rad/s: ω = 0, 10 log points from 1e-3 to 0.1 rad/s, then `n` log
    points from 0.1 rad/s to the Nyquist frequency (digital) or 2000 rad/s (:func:`_sensitivity_data`
    adds points at the loop's lightly damped poles).

    The grid starts at DC: measured on the refined default (session 9), the certified peak 2.4586 of
    ``|1/(1 - K G)|`` was at ω = 0 for both loads, where a grid from 0.1 rad/s saw at most 2.42, so the
    refinement's steps could not move it and every step near the bound was refused by the certified norm.
    """
    hi = math.pi / problem.sample_time if problem.sample_time is not None else 2000.0
    return np.concatenate([[0.0], np.logspace(-3.0, -1.0, 10, endpoint=False), np.logspace(-1.0, math.log10(hi), int(n))])


def _sensitivity_data(problem: LimitProblem, G: control.StateSpace, K0: control.StateSpace,
                      basis: Any, scale: np.ndarray, *, at_poles: bool = False) -> SensitivityData:
    """``S_Q = S_0 (1 + Q H_yv)`` with ``H_yv`` the nominal map from v to the measurements.

    Continuous problems at ``jω``; digital ones on the exact sampled loop (`G` the sampled truck,
    `K0` discrete) at ``e^{jωTs}``.  `at_poles`: the grid also resolves the nominal loop's lightly damped
    poles (the refinement stage, whose nominal is the design itself; the limit's nominal is a damper).
    """

    omega = sensitivity_grid(problem)
    # the loop's lightly damped poles peak between the log points (measured: an unloaded mode at 42.9 rad/s,
    # |S| 2.513 where the 400-point grid saw at most 2.5): refine there, at every image of a sampled loop
    if at_poles:
        poles = np.linalg.eigvals(_nominal_loop(G, K0)["A"]).astype(complex)
        if problem.sample_time is not None:
            Ts = float(problem.sample_time)
            poles = _pole_images(np.log(poles[np.abs(poles) > 1e-12]) / Ts, Ts, float(omega[0]), float(omega[-1]))
        extra = _refinement(poles, omega)
        if extra.size:
            omega = np.unique(np.concatenate([omega, extra]))
    pts = 1j * omega if problem.sample_time is None else np.exp(1j * omega * problem.sample_time)
    Gj = frequency_response(G, pts)
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    K0j = frequency_response(K0, pts)[:, 0, :]
    Gyu = Gj[:, iy, 3]
    S0 = 1.0 / (1.0 - np.einsum("nk,nk->n", K0j, Gyu))
    Hyv = Gyu * S0[:, None]  # (n, 4)
    phi = basis.response(pts)  # (n, N)
    M = (S0[:, None, None] * Hyv[:, :, None] * phi[:, None, :] * scale[None, :, None]).reshape(omega.size, -1)
    return SensitivityData(omega=omega, s0=S0, M=M, bound=float(problem.max_sensitivity))
