"""Tustin discretization, ZOH, delay models and the computation-delay check of a sampled-data loop.

General toolkit: an application's sample-time rule (the benchmark's eq. 4 lives in
:mod:`synth.benchmark.spec`) is passed to :func:`delay_check` as an argument.

Conventions
-----------
Controllers are ``control.StateSpace`` objects mapping the measurements ``y`` to the force ``u``
with **u = K y** (positive feedback, as ``StateSpace.lft``), in SI units with named signals.

**One-sample computation delay.** At the sampling instant ``t_k = k Ts`` the converter reads
``y[k]``; the processor computes ``v[k] = Cc xc[k] + Dc y[k]`` and ``xc[k+1] = Ac xc[k] + Bc y[k]``;
``v[k]`` reaches the actuator at ``t_{k+1}`` and is held (zero-order hold) over
``[t_{k+1}, t_{k+2})``.  So the applied force sequence is ``u[k] = v[k-1]``, i.e. ``u = z^{-1} Kd y``.
:func:`delayed` realizes ``z^{-1} Kd`` with the ``nu`` extra states ``v[k-1]`` and zero
feedthrough: its output depends on the current state only ("output, then update"), which is the
form the exported C code runs (:func:`synth.realize.export.controller_to_c`).

The sampled-data loop is the one of the kernel :mod:`synth.lti.sampled` (the evaluation, the
digital limit and the tuner use the same): the measurement ``y[k]`` is taken just *before* the hold
switches, so its direct feedthrough ``D_yu`` sees the force held on ``[t_{k-1}, t_k)``.  Its
stability is decided by the spectral radius of the closed-loop matrix (for a non-pathological
sampling this is the stability of the sampled-data system).  ``hold_substeps``, ``sampled_plant``
and ``hold_response`` live in the kernel and are re-exported here.
"""

from __future__ import annotations

import math

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

import control
import numpy as np
import scipy.linalg as sla

from synth.exceptions import DimensionError, ParameterError, RealizationError, SignalError
from synth.lti.sampled import _indices, closed_loop, hold_response, hold_substeps, sampled_loop, sampled_plant, spectral_radius
from synth.lti.plant import ssdata

__all__ = [
    "tustin",
    "from_tustin",
    "zoh",
    "delayed",
    "hold_substeps",
    "sampled_plant",
    "hold_response",
    "delay_model",
    "noise_covariance",
    "SamplingCheck",
    "sampling_check",
    "DelayCheck",
    "delay_check",
]

Signals = Sequence[str | int] | None


def _check_cont(sys: control.StateSpace, name: str) -> None:
    if not isinstance(sys, control.StateSpace):
        raise ParameterError(f"{name} must be a control.StateSpace, got {type(sys).__name__}")
    if not sys.isctime(strict=True):
        raise ParameterError(f"{name} must be continuous-time (dt = 0), got dt = {sys.dt}")


def _check_ts(Ts: float) -> float:
    Ts = float(Ts)
    if not np.isfinite(Ts) or Ts <= 0:
        raise ParameterError(f"Ts must be a positive finite time, got {Ts}")
    return Ts


def _named(A, B, C, D, dt, like: control.StateSpace, name: str | None = None) -> control.StateSpace:
    return control.StateSpace(
        A, B, C, D, dt,
        inputs=list(like.input_labels),
        outputs=list(like.output_labels),
        name=name if name is not None else like.name,
    )


def tustin(K: control.StateSpace, Ts: float, *, prewarp: float | None = None) -> control.StateSpace:
    """Bilinear (Tustin) discretization, optionally prewarped, keeping the signal names.

    ``s = c (z - 1)/(z + 1)`` with ``c = 2/Ts``, or ``c = ω0 / tan(ω0 Ts / 2)`` when prewarping at
    ``ω0`` so that ``Kd(exp(j ω0 Ts)) = K(j ω0)`` exactly.  Tustin maps the open left half-plane
    onto the open unit disc, so a stable ``K`` gives a stable ``Kd``.

    Parameters
    ----------
    K : control.StateSpace
        Continuous-time system.
    Ts : float
        Sample time, s.
    prewarp : float, optional
        Prewarping frequency, rad/s, ``0 < prewarp < π/Ts``.

    Returns
    -------
    control.StateSpace
        Discrete-time system with ``dt = Ts`` and the names of ``K``.
    """
    _check_cont(K, "K")
    Ts = _check_ts(Ts)
    if prewarp is not None:
        prewarp = float(prewarp)
        if not 0 < prewarp < np.pi / Ts:
            raise ParameterError(
                f"prewarp must be in (0, π/Ts) = (0, {np.pi / Ts:.6g}) rad/s, got {prewarp}"
            )
    Kd = control.sample_system(K, Ts, method="bilinear", prewarp_frequency=prewarp)
    return _named(Kd.A, Kd.B, Kd.C, Kd.D, Ts, K)


def from_tustin(Kd: control.StateSpace, *, prewarp: float | None = None) -> control.StateSpace:
    """Continuous system whose Tustin transform (same ``prewarp``) is ``Kd``: the inverse of :func:`tustin`.

    With ``T = Ts`` (or the prewarped ``2 tan(ω0 Ts/2) / ω0``) and ``E = Ad + I``:
    ``A = (2/T)(Ad - I) E^{-1}``, ``B = (2/T) E^{-1} Bd``, ``C = 2 Cd E^{-1}``,
    ``D = Dd - Cd E^{-1} Bd`` (solve scipy's generalized-bilinear formulas for the continuous data).

    Raises
    ------
    RealizationError
        If ``Kd`` has a pole at ``z = -1`` (no continuous counterpart).
    """
    if not isinstance(Kd, control.StateSpace) or not Kd.isdtime(strict=True) or Kd.dt is True:
        raise ParameterError("Kd must be a discrete-time control.StateSpace with a numeric dt")
    Ts = float(Kd.dt)
    T = Ts if prewarp is None else 2 * np.tan(float(prewarp) * Ts / 2) / float(prewarp)
    n = Kd.nstates
    Ad, Bd, Cd, Dd = (np.asarray(M, float) for M in (Kd.A, Kd.B, Kd.C, Kd.D))
    Ep = Ad + np.eye(n)
    if n and np.linalg.cond(Ep) > 1e12:
        raise RealizationError("Kd has a pole at z = -1: it has no continuous Tustin pre-image")
    Epi_B = np.linalg.solve(Ep, Bd) if n else Bd[:0]
    Cd_Epi = np.linalg.solve(Ep.T, Cd.T).T if n else Cd[:, :0]
    A = (2 / T) * (Ad - np.eye(n)) @ np.linalg.inv(Ep) if n else Ad
    B = (2 / T) * Epi_B
    C = 2 * Cd_Epi
    D = Dd - Cd_Epi @ Bd
    return _named(A, B, C, D, 0, Kd)


def zoh(G: control.StateSpace, Ts: float) -> control.StateSpace:
    """Exact zero-order-hold discretization of a continuous system, names kept.

    ``Ad = exp(A Ts)``, ``Bd = ∫_0^Ts exp(A τ) dτ B``: with piecewise-constant inputs the samples of
    the outputs are exact.
    """
    _check_cont(G, "G")
    Ts = _check_ts(Ts)
    Gd = control.sample_system(G, Ts, method="zoh")
    return _named(Gd.A, Gd.B, Gd.C, Gd.D, Ts, G)


def delayed(Kd: control.StateSpace) -> control.StateSpace:
    """Realization of ``z^{-1} Kd`` (one-sample computation delay on the controller output).

    State ``[xc; v]`` with ``v[k] = u[k]`` the value computed at the previous sample::

        xc[k+1] = Ac xc[k] + Bc y[k]
        v[k+1]  = Cc xc[k] + Dc y[k]
        u[k]    = v[k]

    Parameters
    ----------
    Kd : control.StateSpace
        Discrete-time controller (``u = Kd y``).

    Returns
    -------
    control.StateSpace
        ``n_c + nu`` states, zero feedthrough, same ``dt`` and names.
    """
    if not isinstance(Kd, control.StateSpace) or not Kd.isdtime(strict=True):
        raise ParameterError("Kd must be a discrete-time control.StateSpace")
    n, nu, ny = Kd.nstates, Kd.noutputs, Kd.ninputs
    A = np.block([[Kd.A, np.zeros((n, nu))], [Kd.C, np.zeros((nu, nu))]])
    B = np.vstack([Kd.B, Kd.D])
    C = np.hstack([np.zeros((nu, n)), np.eye(nu)])
    D = np.zeros((nu, ny))
    return _named(A, B, C, D, Kd.dt, Kd)


def delay_model(
    Ts: float,
    *,
    method: Literal["tustin", "pade"] = "tustin",
    order: int = 3,
    samples: float = 1.0,
    n: int = 1,
    inputs: Sequence[str] | str | None = None,
    outputs: Sequence[str] | str | None = None,
) -> control.StateSpace:
    """Continuous model of a delay of ``samples * Ts`` s, to put in front of the plant input.

    ``method="tustin"`` is the Tustin back-transform of ``z^{-1}`` (the benchmark's model error of the computation delay, docs/benchmark.md §5),
    ``(1 - s T/2) / (1 + s T/2)`` with ``T = samples * Ts`` (equal to the first-order Padé
    approximant); ``method="pade"`` is the Padé approximant of ``exp(-s T)`` of degree ``order``
    (python-control ``pade``).  Both are all-pass with unit gain.  ``samples = 1.5`` models the
    computation delay plus the average ZOH delay.

    Parameters
    ----------
    Ts : float
        Sample time, s.
    method : {"tustin", "pade"}
    order : int
        Padé degree (only for ``method="pade"``), >= 1.
    samples : float
        Delay in sample times, > 0.
    n : int
        Number of channels (a diagonal copy per channel).
    inputs, outputs : str or list of str, optional
        Signal names (default ``u_cmd`` / ``u`` for one channel, indexed for several).

    Returns
    -------
    control.StateSpace
    """
    Ts = _check_ts(Ts)
    if not samples > 0:
        raise ParameterError(f"samples must be positive, got {samples}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ParameterError(f"n must be a positive integer, got {n!r}")
    T = float(samples) * Ts
    if method == "tustin":
        num, den = [-T / 2, 1.0], [T / 2, 1.0]
    elif method == "pade":
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
            raise ParameterError(f"order must be a positive integer, got {order!r}")
        num, den = control.pade(T, int(order))
    else:
        raise ParameterError(f"method must be 'tustin' or 'pade', got {method!r}")
    one = control.tf2ss(control.tf(num, den))
    A = np.kron(np.eye(n), one.A)
    B = np.kron(np.eye(n), one.B)
    C = np.kron(np.eye(n), one.C)
    D = np.kron(np.eye(n), one.D)
    if inputs is None:
        inputs = "u_cmd" if n == 1 else [f"u_cmd[{i}]" for i in range(n)]
    if outputs is None:
        outputs = "u" if n == 1 else [f"u[{i}]" for i in range(n)]
    return control.StateSpace(A, B, C, D, 0, inputs=inputs, outputs=outputs, name="delay")


def noise_covariance(A: np.ndarray, B: np.ndarray, Ts: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretization of ``dx = A x dt + B dW`` (unit-intensity white noise) over ``Ts``.

    Van Loan's method: ``Qd = ∫_0^Ts exp(A τ) B Bᵀ exp(Aᵀ τ) dτ``, from one matrix exponential.

    Returns
    -------
    Ad, Qd : numpy.ndarray
        ``exp(A Ts)`` and the covariance of the state increment noise.
    """
    A = np.atleast_2d(np.asarray(A, float))
    B = np.asarray(B, float).reshape(A.shape[0], -1)
    n = A.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -A
    M[:n, n:] = B @ B.T
    M[n:, n:] = A.T
    F = sla.expm(M * _check_ts(Ts))
    Ad = F[n:, n:].T
    Qd = Ad @ F[:n, n:]
    return Ad, (Qd + Qd.T) / 2


# --------------------------------------------------------------------------------------------
# sampling speed


def _loop_bandwidth(K: control.StateSpace, Gyu: control.StateSpace, w_max: float) -> float:
    """Highest frequency where σ_max(K(jω) Gyu(jω)) >= 1 (inf if still >= 1 at w_max; 0 if never)."""
    w = np.logspace(-3, np.log10(w_max), 1500)
    L = control.series(Gyu, K)
    fr = np.asarray(L(1j * w, squeeze=False))  # (nu, nu, nw)
    smax = np.array([np.linalg.norm(fr[:, :, i], 2) for i in range(w.size)])
    above = np.nonzero(smax >= 1.0)[0]
    if above.size == 0:
        return 0.0
    i = above[-1]
    if i == w.size - 1:
        return float("inf")
    # refine the crossing between w[i] and w[i+1] by bisection on log ω
    lo, hi = np.log(w[i]), np.log(w[i + 1])
    for _ in range(40):
        mid = (lo + hi) / 2
        fm = np.asarray(L(1j * np.exp(mid), squeeze=False))
        if np.linalg.norm(fm, 2) >= 1.0:
            lo = mid
        else:
            hi = mid
    return float(np.exp((lo + hi) / 2))


@dataclass(frozen=True)
class SamplingCheck:
    """Is a controller slow enough for its sample time?

    Attributes
    ----------
    Ts : float
        Sample time, s.
    max_pole_Ts : float
        ``max |p| Ts`` over the continuous controller poles (``0`` for a static gain).
    wb : float or None
        Loop bandwidth, rad/s: the highest frequency where ``σ_max(K G_yu (jω)) >= 1`` (the last
        gain crossover of the loop broken at the plant input); ``None`` without a plant.
    wb_Ts : float or None
        ``wb * Ts``; the benchmark (docs/benchmark.md §5) asks ``wb Ts << 1``.
    ok : bool
        ``max_pole_Ts <= pole_limit`` and (if known) ``wb_Ts <= wb_limit``.
    messages : tuple of str
        Why it is not ok.
    """

    Ts: float
    max_pole_Ts: float
    wb: float | None
    wb_Ts: float | None
    ok: bool
    messages: tuple[str, ...] = ()


def sampling_check(
    K: control.StateSpace,
    Ts: float,
    *,
    Gyu: control.StateSpace | None = None,
    pole_limit: float = 1.0,
    wb_limit: float = 0.2,
) -> SamplingCheck:
    """Flag a continuous controller whose poles or loop bandwidth are too fast for ``Ts``.

    Parameters
    ----------
    K : control.StateSpace
        Continuous controller, ``u = K y``.
    Ts : float
        Intended sample time, s.
    Gyu : control.StateSpace, optional
        Continuous plant from ``u`` to ``y`` (for the loop bandwidth).
    pole_limit : float
        Largest accepted ``max |p| Ts`` (1 by default: a pole at ``1/Ts`` is ~π times below the
        Nyquist frequency; Tustin warps it by ~8 %).
    wb_limit : float
        Largest accepted ``wb Ts`` (0.2 by default: ~11.5° of phase lost per sample of delay).

    Returns
    -------
    SamplingCheck
    """
    _check_cont(K, "K")
    Ts = _check_ts(Ts)
    poles = np.linalg.eigvals(K.A) if K.nstates else np.zeros(0)
    mp = float(np.max(np.abs(poles)) * Ts) if poles.size else 0.0
    wb = wbT = None
    msgs = []
    if mp > pole_limit:
        msgs.append(f"max |p| Ts = {mp:.3g} > {pole_limit} (controller poles too fast for Ts = {Ts:g} s)")
    if Gyu is not None:
        _check_cont(Gyu, "Gyu")
        if (Gyu.ninputs, Gyu.noutputs) != (K.noutputs, K.ninputs):
            raise DimensionError(
                f"Gyu must map the {K.noutputs} controller outputs to its {K.ninputs} inputs, "
                f"got {Gyu.ninputs} inputs and {Gyu.noutputs} outputs"
            )
        wb = _loop_bandwidth(K, Gyu, 1e3 * np.pi / Ts)
        wbT = wb * Ts
        if wbT > wb_limit:
            msgs.append(f"wb Ts = {wbT:.3g} > {wb_limit} (loop bandwidth {wb:.4g} rad/s too fast)")
    return SamplingCheck(Ts=Ts, max_pole_Ts=mp, wb=wb, wb_Ts=wbT, ok=not msgs, messages=tuple(msgs))


# --------------------------------------------------------------------------------------------
# the sampled-data loop with the computation delay




def _h2_cont(sys: control.StateSpace) -> float:
    if sys.nstates and np.max(np.linalg.eigvals(sys.A).real) >= 0:
        return float("inf")
    if np.any(np.abs(sys.D) > 0):
        return float("inf")
    if sys.nstates == 0:
        return 0.0
    P = sla.solve_continuous_lyapunov(sys.A, -sys.B @ sys.B.T)
    return float(np.sqrt(max(np.trace(sys.C @ P @ sys.C.T), 0.0)))


def _hinf(sys: control.StateSpace, stable: bool) -> float:
    if not stable:
        return float("inf")
    if sys.nstates == 0:
        return float(np.linalg.norm(sys.D, 2))
    return float(control.norm(sys, "inf", tol=1e-8))


@dataclass(frozen=True)
class DelayCheck:
    """The sampled-data loop with the one-sample computation delay.

    Attributes
    ----------
    stable : bool
        Spectral radius of the discrete closed loop below 1.
    spectral_radius : float
        Of the kernel's loop matrix (:func:`synth.lti.sampled.loop_matrix`): the ZOH plant, the
        measurement before the hold switches, one sample of delay (none when ``delay=False``).
    spectral_radius_no_delay : float
        Same loop with ``d = 0`` (the command applied at its own sample), for comparison.
    Ts : float
    n_c : int
        Controller order (without the ``nu`` delay states).
    Ts_min : float or None
        The sample-time rule's minimum for ``n_c`` (None without a rule, or for an order it does not admit).
    meets_eq4 : bool or None
        ``Ts_min <= Ts <= max_sample_time`` (None without a rule).
    wb_Ts, max_pole_Ts : float or None
        From :func:`sampling_check` on the continuous controller (``None`` without one).
    norms : mapping
        ``{"h2": {"continuous": ..., "discrete": ...}, "hinf": {...}}`` from ``w`` to ``z``.
        Continuous: the continuous loop with ``K``.  Discrete H2: RMS of ``z`` at the samples with
        ``w`` continuous unit white noise discretized exactly (Van Loan); channels of ``w`` with
        direct feedthrough to ``y`` are sampled behind an ideal anti-alias filter (discrete white
        noise of variance ``1/Ts``; their correlation with the state noise is neglected).
        Discrete H∞: of the loop with ``w`` held by a ZOH (a sampled approximation of the
        sampled-data L2 gain).  Unstable loops give ``inf``.
    messages : tuple of str
    """

    stable: bool
    spectral_radius: float
    spectral_radius_no_delay: float
    Ts: float
    n_c: int
    Ts_min: float | None
    meets_eq4: bool | None
    wb_Ts: float | None
    max_pole_Ts: float | None
    norms: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))
    messages: tuple[str, ...] = ()


def delay_check(
    G: control.StateSpace,
    Kd: control.StateSpace,
    *,
    K: control.StateSpace | None = None,
    u: Signals = None,
    y: Signals = None,
    w: Signals = None,
    z: Signals = None,
    delay: bool = True,
    min_sample_time: Callable[[int], float] | None = None,
    max_sample_time: float | None = None,
) -> DelayCheck:
    """Stability and norms of the sampled-data loop with the one-sample computation delay.

    Parameters
    ----------
    G : control.StateSpace
        Continuous plant with inputs ``w`` (disturbances, unit white noise for H2) and ``u``, and
        outputs ``z`` (performance) and ``y``.
    Kd : control.StateSpace
        Discrete controller ``u = Kd y`` with ``dt = Ts`` (e.g. ``tustin(K, Ts)``).
    K : control.StateSpace, optional
        Continuous controller for the "continuous" norms and the speed check; default:
        ``from_tustin(Kd)``.
    u, y : list of str or int, optional
        Plant inputs driven by the controller / plant outputs it reads (default: the output and
        input names of ``Kd``).
    w, z : list of str or int, optional
        Disturbance inputs / performance outputs (default: all other inputs / outputs of ``G``).
    delay : bool
        Include the one-sample delay (default).  ``False`` closes the loop with ``Kd`` directly.
    min_sample_time : callable, optional
        A sample-time rule ``n_c -> Ts_min`` of the application (the benchmark's eq. 4,
        :func:`synth.benchmark.spec.sample_time`); it may raise for an order it does not admit.
        Without it the rule is not checked (``Ts_min`` and ``meets_eq4`` are None).
    max_sample_time : float, optional
        The slowest admissible sample time of the same rule, s.

    Returns
    -------
    DelayCheck

    Raises
    ------
    SignalError
        If a signal is not found.
    DimensionError
        If ``Kd`` does not fit the selected ``u``, ``y``.
    """
    _check_cont(G, "G")
    if not isinstance(Kd, control.StateSpace) or not Kd.isdtime(strict=True) or Kd.dt is True:
        raise ParameterError("Kd must be a discrete-time control.StateSpace with a numeric dt")
    Ts = float(Kd.dt)
    gin, gout = list(G.input_labels), list(G.output_labels)
    iu = _indices(gin, u, "u", Kd.output_labels)
    iy = _indices(gout, y, "y", Kd.input_labels)
    iw = _indices(gin, w, "w", [s for i, s in enumerate(gin) if i not in iu])
    iz = _indices(gout, z, "z", [s for i, s in enumerate(gout) if i not in iy])
    if len(iu) != Kd.noutputs or len(iy) != Kd.ninputs:
        raise DimensionError(
            f"Kd has {Kd.ninputs} inputs and {Kd.noutputs} outputs, but {len(iy)} y and {len(iu)} u "
            "signals were selected"
        )
    if set(iu) & set(iw) or set(iy) & set(iz):
        raise SignalError("w and u (or z and y) selections overlap")
    A = np.asarray(G.A, float)
    B, C, D = np.asarray(G.B, float), np.asarray(G.C, float), np.asarray(G.D, float)
    Bw, Bu = B[:, iw], B[:, iu]
    Cz, Cy = C[iz], C[iy]
    Dzw, Dzu, Dyw, Dyu = D[np.ix_(iz, iw)], D[np.ix_(iz, iu)], D[np.ix_(iy, iw)], D[np.ix_(iy, iu)]
    n, nw, nu, ny, nz = A.shape[0], len(iw), len(iu), len(iy), len(iz)
    names_in = [gin[i] for i in iw] + [gin[i] for i in iu]
    names_out = [gout[i] for i in iz] + [gout[i] for i in iy]
    Gp = control.StateSpace(A, np.hstack([Bw, Bu]), np.vstack([Cz, Cy]),
                            np.block([[Dzw, Dzu], [Dyw, Dyu]]), 0,
                            inputs=names_in, outputs=names_out)

    # continuous reference
    Kc = from_tustin(Kd) if K is None else K
    _check_cont(Kc, "K")
    cl_c = Gp.lft(Kc, nu, ny)
    stable_c = bool(cl_c.nstates == 0 or np.max(np.linalg.eigvals(cl_c.A).real) < 0)
    sc = sampling_check(Kc, Ts, Gyu=control.StateSpace(A, Bu, Cy, Dyu))

    # the kernel's loop (synth.lti.sampled): measurements just before the hold switches
    d = 1 if delay else 0
    sel = dict(w=list(range(nw)), u=list(range(nw, nw + nu)), y=list(range(nz, nz + ny)))
    loop = sampled_loop(Gp, Ts, delay_samples=d, **sel)
    rho = float(spectral_radius(loop, Kd))
    rho_nd = rho if d == 0 else float(spectral_radius(sampled_loop(Gp, Ts, delay_samples=0, **sel), Kd))
    stable = rho < 1.0
    # closed loop at the samples; inputs [w (held), state increments, measurement errors], outputs [z; y]
    cl = closed_loop(loop, Kd)
    Acl, Bcl, Ccl, Dcl = ssdata(cl)
    cl_d = control.StateSpace(Acl, Bcl[:, :nw], Ccl[:nz], Dcl[:nz, :nw], Ts)

    # discrete H2: noise inputs [ξ (state increment, cov Qd); v (feedthrough samples, cov I/Ts)]
    h2_d = float("inf")
    if stable and not np.any(Dzw):
        _, Qd = noise_covariance(A, Bw, Ts)
        Bn = np.hstack([Bcl[:, nw:nw + n], Bcl[:, nw + n:] @ Dyw])
        Dn = np.hstack([Dcl[:nz, nw:nw + n], Dcl[:nz, nw + n:] @ Dyw])
        W = sla.block_diag(Qd, np.eye(nw) / Ts)
        S = sla.solve_discrete_lyapunov(Acl, Bn @ W @ Bn.T)
        Cz_cl = Ccl[:nz]
        h2_d = float(np.sqrt(max(np.trace(Cz_cl @ S @ Cz_cl.T + Dn @ W @ Dn.T), 0.0)))
    norms = MappingProxyType({
        "h2": MappingProxyType({"continuous": _h2_cont(cl_c) if stable_c else float("inf"),
                                "discrete": h2_d}),
        "hinf": MappingProxyType({"continuous": _hinf(cl_c, stable_c),
                                  "discrete": _hinf(cl_d, stable)}),
    })
    n_c = Kd.nstates
    Ts_min: float | None = None
    meets: bool | None = None
    if min_sample_time is not None:
        try:
            Ts_min = float(min_sample_time(n_c))
        except (ParameterError, RealizationError):  # an order the rule does not admit
            Ts_min = None
        hi = math.inf if max_sample_time is None else float(max_sample_time)
        meets = Ts_min is not None and Ts_min * (1 - 1e-12) <= Ts <= hi * (1 + 1e-12)
    msgs = list(sc.messages)
    if not stable:
        msgs.append(f"sampled-data loop unstable: spectral radius {rho:.6g} >= 1"
                    + (" (stable without the delay)" if delay and rho_nd < 1 else ""))
    if not stable_c:
        msgs.append("continuous closed loop with K is unstable")
    if meets is False:
        need = f"{Ts_min:g} s <= Ts" if Ts_min is not None else "an order the rule admits"
        msgs.append(f"Ts = {Ts:g} s violates the sample-time rule for n_c = {n_c} (needs {need}"
                    + (f" <= {max_sample_time:g} s)" if max_sample_time is not None else ")"))
    return DelayCheck(
        stable=stable, spectral_radius=rho, spectral_radius_no_delay=rho_nd, Ts=Ts, n_c=n_c,
        Ts_min=Ts_min, meets_eq4=meets, wb_Ts=sc.wb_Ts, max_pole_Ts=sc.max_pole_Ts,
        norms=norms, messages=tuple(msgs),
    )
