"""Energy-to-peak bounds of the Table 2 rounded pulses (issue 13).

The rounded pulse of eq. 3, ``q(t) = q_max (π t/T)² exp(2 − 2π t/T)`` (``T = l_d/v``), is
``c t² e^{−a t}`` with ``a = 2π/T`` and ``c = q_max e² (π/T)²``: exactly the impulse response of
``2c/(s + a)³``. Split it as ``q = G_k v`` with ``G_k = 1/(s + a)^k`` (``k`` = ``split``, 1 or 2)
and the generator ``v = 2c t^{2−k} e^{−a t}/(2−k)!``, whose energy is known in closed form:

    ‖v‖₂² = (2c/(2−k)!)² (2(2−k))! / (2a)^{2(2−k)+1}.

For any stable single-output map ``H`` from the (delayed) road to a deflection or the force,
Cauchy–Schwarz gives the peak of the pulse response

    max_t |(H q)(t)| = max_t |(H G_k v)(t)| ≤ ‖H G_k‖₂ ‖v‖₂,

the generalized-H2 (energy-to-peak) norm of ``H G_k``, which for one output is its H2 norm. The
design plant (synth.benchmark.plant, ``pulse_model.form: energy``) drives ``w_pulse_<name>``
through ``‖v‖₂ G_k``, so the H2 norm of a single-output channel from ``w_pulse_<name>`` is that
bound, and a weighted sum of their squares joins the comfort H2 problem as one LQG problem
(the Lagrangian of the bounded problem). :func:`pulse_bound_table` measures how conservative the
bound is: the ratio of the bound to the pulse's exact peak on the same closed loop (≥ 1 by
the inequality; the peak is taken on a time grid, a lower estimate, so the ratio stays ≥ 1).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import control
import numpy as np

from synth.exceptions import ParameterError

__all__ = ["PulseGenerator", "pulse_generator", "PulseBound", "pulse_bound_table"]


@dataclass(frozen=True)
class PulseGenerator:
    """The split ``q = G_k v`` of one rounded pulse.

    Attributes
    ----------
    name : str
        Table 2 pulse.
    a : float
        Pole of the pulse, ``2π v/l_d``, rad/s.
    c : float
        ``q_max e² (π v/l_d)²``, m/s².
    split : int
        ``k``: poles of ``1/(s + a)³`` in ``G_k``.
    energy : float
        ``‖v‖₂`` of the generator, m·s^{1/2}·s^{-k} (its square is the energy).
    """

    name: str
    a: float
    c: float
    split: int
    energy: float

    def shaping(self) -> control.TransferFunction:
        """``‖v‖₂ / (s + a)^k``: unit-energy input → road height of the pulse's worst case."""
        den = np.poly(np.full(self.split, -self.a))
        return control.tf([self.energy], den)

    def exact(self) -> control.TransferFunction:
        """``2c/(s + a)³``: its impulse response is the rounded pulse itself."""
        return control.tf([2.0 * self.c], np.poly(np.full(3, -self.a)))

    def generator(self) -> control.TransferFunction:
        """``2c/(s + a)^{3−k}``: its impulse response is ``v``, of energy ``energy²``."""
        return control.tf([2.0 * self.c], np.poly(np.full(3 - self.split, -self.a)))


def pulse_generator(name: str, split: int = 1) -> PulseGenerator:
    """The generator of Table 2 pulse ``name`` for ``split`` poles on the plant side.

    Parameters
    ----------
    name : {"tiny", "small", "medium", "large", "huge"}
    split : {1, 2}

    Returns
    -------
    PulseGenerator
    """
    from synth.benchmark.road import PULSES

    if name not in PULSES:
        raise ParameterError(f"pulse must be one of {sorted(PULSES)}, got {name!r}")
    if split not in (1, 2):
        raise ParameterError(f"split must be 1 or 2 (poles of 1/(s+a)^3 on the plant side), got {split!r}")
    p = PULSES[name]
    T = p.ld_over_v
    a = 2.0 * math.pi / T
    c = p.q_max * math.e**2 * (math.pi / T) ** 2
    m = 2 - split  # v = 2c t^m e^{-at} / m!
    energy2 = (2.0 * c / math.factorial(m)) ** 2 * math.factorial(2 * m) / (2.0 * a) ** (2 * m + 1)
    return PulseGenerator(name=name, a=a, c=c, split=int(split), energy=math.sqrt(energy2))


@dataclass(frozen=True)
class PulseBound:
    """Energy-to-peak bound of one pulse-driven output beside its exact peak.

    Attributes
    ----------
    pulse, output : str
    split : int
    bound : float
        ``‖T_{z, w_pulse}‖₂`` (in the output's unit; normalized outputs are per unit of their limit).
    peak : float
        ``max_t |z(t)|`` of the pulse response of the same closed loop (time grid; a lower estimate
        of the true peak).
    """

    pulse: str
    output: str
    split: int
    bound: float
    peak: float

    @property
    def ratio(self) -> float:
        """``bound / peak`` (≥ 1; the conservatism of the bound)."""
        return self.bound / self.peak if self.peak > 0 else math.inf


def pulse_bound_table(closed_loop: control.StateSpace, pulses, outputs, *, split: int = 1,
                      weights: float | Mapping[str, float] = 1.0, n_t: int = 6000) -> tuple[PulseBound, ...]:
    """Bounds and exact peaks of ``outputs`` on each pulse of a closed loop of the energy-form plant.

    Parameters
    ----------
    closed_loop : control.StateSpace
        Stable continuous closed loop ``P.lft(K)`` of a plant built with ``pulse_model.form: energy``:
        inputs ``w_pulse_<name>`` (each through ``weight · ‖v‖₂ / (s + a)^split`` to the front road,
        the rear axles behind the plant's own delay model) and the named ``outputs``.
    pulses : sequence of str
        Table 2 pulse names (each an input ``w_pulse_<name>``).
    outputs : sequence of str
        Single outputs to bound (each separately).
    split : {1, 2}
        As the plant's ``pulse_model.split``.
    weights : float or mapping pulse → float
        The design multiplier of each pulse input (``pulse_model.input_weight``), divided out of the bound.
    n_t : int
        Time-grid points of the exact pulse response over the pulse duration + 3 s.

    Returns
    -------
    tuple of PulseBound
        The bound is ``‖T_{z, w_pulse_<name>}‖₂ / weight``; the exact response is the same channel
        times ``2c / (weight ‖v‖₂ (s + a)^{3−split})`` (the rounded pulse itself at the road).
    """
    from synth.lti.analysis import h2norm, spectral_abscissa
    from synth.benchmark.road import PULSES

    wt = {p: float(weights[p] if isinstance(weights, Mapping) else weights) for p in pulses}
    bad = {p: x for p, x in wt.items() if not (x > 0 and math.isfinite(x))}
    if bad:
        raise ParameterError(f"weights must be finite and > 0 for every pulse, got {bad}")
    ins, outs = list(closed_loop.input_labels), list(closed_loop.output_labels)
    missing = [o for o in outputs if o not in outs]
    if missing:
        raise ParameterError(f"outputs {missing} are not outputs of the closed loop (outputs {outs})")
    if spectral_abscissa(closed_loop) >= 0:
        raise ParameterError("closed_loop must be stable (a pulse bound of an unstable loop is infinite)")
    out = []
    for name in pulses:
        if f"w_pulse_{name}" not in ins:
            raise ParameterError(f"pulse {name!r}: the closed loop has no input 'w_pulse_{name}' (inputs {ins})")
        g = pulse_generator(name, split)
        weight = wt[name]
        j = ins.index(f"w_pulse_{name}")
        rest = control.tf([2.0 * g.c / (weight * g.energy)], np.poly(np.full(3 - split, -g.a)))
        t = np.linspace(0.0, PULSES[name].duration + 3.0, n_t)
        for o in outputs:
            H = closed_loop[outs.index(o), j]
            bound = float(h2norm(H)) / weight
            resp = control.impulse_response(control.ss(H * control.ss(rest)), T=t)
            peak = float(np.max(np.abs(np.squeeze(resp.outputs))))
            out.append(PulseBound(pulse=name, output=o, split=int(split), bound=bound, peak=peak))
    return tuple(out)
