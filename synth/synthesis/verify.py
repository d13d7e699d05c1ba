"""Independent verification of a closed loop against the bounds the LMI solver claims.

Nothing here uses the synthesis variables: the closed loop ``P.lft(K)`` is formed by
python-control, and every norm is recomputed by :mod:`synth.lti.analysis` (slycot H∞,
Gramians from scipy's Lyapunov solver, the *-norm analysis LMI solved exactly per λ).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np

from synth.lti import analysis
from synth.exceptions import DimensionError, ParameterError
from synth.synthesis.objectives import GenH2, H2, Hinf, Objective, ObjectiveResult, PoleRegion, StarNorm
from synth.lti.plant import GeneralizedPlant, resolve_signals

__all__ = ["Verification", "is_stable", "objective_values", "objective_value", "verify"]


@dataclass(frozen=True)
class Verification:
    """Outcome of :func:`verify`.

    Attributes
    ----------
    stable : bool
        Closed loop internally stable.
    spectral_abscissa : float
        Largest real part of the closed-loop poles.
    values : tuple of float
        Verified value of each objective (``inf`` when unstable).
    ok : tuple of bool
        Each value within ``(1 + rtol) * bound + atol`` (and of the required bound).
    rtol, atol : float
        Tolerances used.
    messages : tuple of str
        One line per violated objective.
    """

    stable: bool
    spectral_abscissa: float
    values: tuple[float, ...]
    ok: tuple[bool, ...]
    rtol: float
    atol: float
    messages: tuple[str, ...]

    @property
    def all_ok(self) -> bool:
        """Stable and every objective within tolerance."""
        return self.stable and all(self.ok)


def is_stable(sys: control.StateSpace | np.ndarray, margin: float = 0.0) -> bool:
    """Whether every pole satisfies ``Re s < -margin``.

    Parameters
    ----------
    sys : control.StateSpace or ndarray
        System or state matrix.
    margin : float
        Required stability degree (>= 0).

    Returns
    -------
    bool
    """
    if margin < 0:
        raise ParameterError(f"margin must be >= 0, got {margin}")
    return analysis.spectral_abscissa(sys) < -margin


def _subsystem(cl: control.StateSpace, wi: Sequence[int], zi: Sequence[int]) -> control.StateSpace:
    wi, zi = list(wi), list(zi)
    return control.ss(cl.A, np.asarray(cl.B)[:, wi], np.asarray(cl.C)[zi, :], np.asarray(cl.D)[np.ix_(zi, wi)])


def objective_value(
    P: GeneralizedPlant, closed_loop: control.StateSpace, objective: Objective, lam: float | None = None
) -> float:
    """Value of one objective on a closed loop already formed as ``P.lft(K)``.

    Parameters
    ----------
    P : GeneralizedPlant
        Gives the signal names of the channel selection.
    closed_loop : control.StateSpace
        ``P.lft(K)`` (inputs ``P.w``, outputs ``P.z``).
    objective : Objective
    lam : float, optional
        For a *-norm, a λ to include in the search (the one the synthesis used).

    Returns
    -------
    float
        The norm (``inf`` if unstable); for a :class:`PoleRegion` the largest violation.
    """
    if isinstance(objective, PoleRegion):
        poles = np.linalg.eigvals(np.asarray(closed_loop.A)) if closed_loop.nstates else []
        return objective.violation(poles)
    wi = resolve_signals(objective.w, P.w, "w")
    zi = resolve_signals(objective.z, P.z, "z")
    sub = _subsystem(closed_loop, wi, zi)
    if isinstance(objective, Hinf):
        return analysis.hinfnorm(sub)
    if isinstance(objective, H2):
        return analysis.h2norm(sub)
    if isinstance(objective, GenH2):
        return analysis.genh2norm(sub, per_output=objective.per_output)
    if isinstance(objective, StarNorm):
        value, _ = analysis.starnorm(sub, lam=objective.lam)
        if lam is not None and objective.lam is None and math.isfinite(value):
            value = min(value, analysis.starnorm_fixed_lam(sub, lam))
        return value
    raise ParameterError(f"objective must be one of Hinf, H2, GenH2, StarNorm, PoleRegion, got {objective!r}")


def objective_values(P: GeneralizedPlant, K: control.StateSpace, objectives: Sequence[Objective]) -> tuple[float, ...]:
    """Verified value of each objective on ``P.lft(K)`` (``inf`` when the loop is unstable).

    Parameters
    ----------
    P : GeneralizedPlant
    K : control.StateSpace
        Controller, ``u = K y``.
    objectives : sequence of Objective

    Returns
    -------
    tuple of float
    """
    cl = P.lft(K)
    stable = is_stable(cl)
    out = []
    for obj in objectives:
        if not stable and not isinstance(obj, PoleRegion):
            out.append(math.inf)
        else:
            out.append(float(objective_value(P, cl, obj)))
    return tuple(out)


def verify(
    P: GeneralizedPlant,
    K: control.StateSpace,
    objective_results: Sequence[ObjectiveResult],
    *,
    rtol: float = 2e-3,
    atol: float = 1e-9,
) -> Verification:
    """Recompute every objective on ``P.lft(K)`` and compare with the claimed bounds.

    Parameters
    ----------
    P : GeneralizedPlant
    K : control.StateSpace
    objective_results : sequence of ObjectiveResult
        Claimed ``bound`` (and optional ``required``) per objective.
    rtol, atol : float
        A value passes if ``value <= (1 + rtol) * bound + atol`` (same for ``required``).

    Returns
    -------
    Verification
    """
    if not (rtol >= 0 and atol >= 0):
        raise ParameterError(f"rtol and atol must be >= 0, got rtol={rtol}, atol={atol}")
    if isinstance(K, GeneralizedPlant):
        raise DimensionError("K must be a controller (control.StateSpace), got a GeneralizedPlant")
    cl = P.lft(K)
    sa = analysis.spectral_abscissa(cl)
    stable = sa < 0
    values, oks, msgs = [], [], []
    for r in objective_results:
        if not stable and not isinstance(r.objective, PoleRegion):
            v = math.inf
        else:
            v = float(objective_value(P, cl, r.objective, lam=r.lam))
        limits = [r.bound] + ([r.required] if r.required is not None else [])
        ok = all(v <= (1 + rtol) * b + atol for b in limits if b is not None and math.isfinite(b))
        if isinstance(r.objective, PoleRegion):
            ok = v <= atol + rtol * max(abs(x) for x in (r.objective.alpha or 0, r.objective.radius or 0, 1.0))
        ok = ok and stable
        if not ok:
            msgs.append(
                f"{r.kind} w={list(r.w)} z={list(r.z)}: verified {v:.6g} exceeds bound {r.bound:.6g}"
                + (f" / required {r.required:.6g}" if r.required is not None else "")
                + ("" if stable else " (closed loop unstable)")
            )
        values.append(v)
        oks.append(bool(ok))
    return Verification(bool(stable), float(sa), tuple(values), tuple(oks), float(rtol), float(atol), tuple(msgs))
