"""Pulse evaluation: time simulation of the Table 2 rounded pulses with exact axle delays.

Continuous controllers by exact FOH simulation of the closed loop, digital ones by the sampled-data
kernel; peaks refined between the grid points and the decay of the response checked.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate.constants import DEFLECTIONS, MEASUREMENTS
from synth.benchmark.evaluate.controller import _Controller
from synth.benchmark.evaluate.models import _delays, _pulse_table, _truck, _weights
from synth.benchmark.evaluate.sampled import simulate_sampled_data
from synth.benchmark.road import pulse_inputs
from synth.lti.plant import close_loop, ssdata
from synth.lti.response import peak, simulate_lti


# ------------------------------------------------------------------------------ time domain
_PULSE_SIGNALS: tuple[str, ...] = (
    *DEFLECTIONS,
    "acc_cabin",
    "acc_driver",
    "acc_cabin_pitch",
    "acc_trailer",
    "rate_susp_rear",
    "force_actuator",
    *MEASUREMENTS,
)
_DT_MAX = 5e-4  # fine-grid step, s (≤ ld/v / 100 for the short pulses)
_SETTLE_DECADES = 3.0  # simulate until the slowest mode has decayed by 10^3 ...
_SETTLE_MIN, _SETTLE_MAX = 2.0, 30.0  # ... but at least / at most this long after the last axle
_DECAY_TOL = 0.01  # last 10 % of the horizon must stay within 1 % of each peak


def _with_weights(P: control.StateSpace, outs: Sequence[str], W: control.StateSpace) -> control.StateSpace:
    """`P` with outputs restricted to the pulse signals and `W`-weighted copies of `outs` appended."""
    names = list(P.output_labels)
    A, B, C, D = ssdata(P)
    Aw, Bw, Cw, Dw = ssdata(W)
    keep = [names.index(s) for s in _PULSE_SIGNALS]
    n, nw, k = A.shape[0], Aw.shape[0], len(outs)
    At = np.zeros((n + nw * k, n + nw * k))
    At[:n, :n] = A
    Bt = np.vstack([B, np.zeros((nw * k, B.shape[1]))])
    Ct = np.zeros((len(keep) + k, n + nw * k))
    Ct[: len(keep), :n] = C[keep]
    Dt = np.vstack([D[keep], np.zeros((k, D.shape[1]))])
    for j, o in enumerate(outs):
        i = names.index(o)
        s = slice(n + j * nw, n + (j + 1) * nw)
        At[s, :n] = Bw @ C[i : i + 1]
        At[s, s] = Aw
        Bt[s] = Bw @ D[i : i + 1]
        Ct[len(keep) + j, :n] = (Dw @ C[i : i + 1])[0]
        Ct[len(keep) + j, s] = Cw[0]
        Dt[len(keep) + j] = (Dw @ D[i : i + 1])[0]
    return control.ss(
        At, Bt, Ct, Dt,
        inputs=list(P.input_labels), outputs=[*_PULSE_SIGNALS, *(o + "_w" for o in outs)],
    )


def _pulse_grid(ld_over_v: float, tau_t: float, poles: np.ndarray, Ts: float | None, extend: int) -> tuple[float, int, int]:
    """Fine step, number of fine steps, substeps per sample (1 for continuous)."""
    dt = min(_DT_MAX, ld_over_v / 100.0)
    sub = 1
    if Ts is not None:
        sub = max(1, int(math.ceil(Ts / dt - 1e-9)))
        dt = Ts / sub
    sigma = float(np.min(-poles.real)) if poles.size else 1.0
    settle = min(max(_SETTLE_DECADES * math.log(10.0) / max(sigma, 1e-12), _SETTLE_MIN), _SETTLE_MAX)
    horizon = (tau_t + 3.0 * ld_over_v + settle) * (2**extend)
    n = int(math.ceil(horizon / dt))
    n += (-n) % sub
    return dt, n, sub


def _road_inputs(t: np.ndarray, q_max: float, ld_over_v: float, tau_r: float, tau_t: float) -> np.ndarray:
    return pulse_inputs(t, q_max, ld_over_v, (tau_r, tau_t))


def _decayed(y: np.ndarray) -> bool:
    tail = y[int(0.9 * y.shape[0]) :]
    pk = np.max(np.abs(y), axis=0)
    return bool(np.all(np.max(np.abs(tail), axis=0) <= _DECAY_TOL * pk + 1e-15))


@functools.lru_cache(maxsize=64)
def _open_loop_road_response(params: Any, v: float, pulse: str, dt: float, n: int) -> np.ndarray:
    """Active truck (with weights) response to the pulse with u = 0 on the fine grid (cached)."""
    P = _with_weights(_truck(params, True), ("acc_cabin", "acc_driver"), _weights()[0])
    q_max, ld = _pulse_table()[pulse]
    tau_r, tau_t = _delays(params, v)
    t = np.arange(n) * dt
    w = _road_inputs(t, q_max, ld, tau_r, tau_t)
    Pw = control.ss(P.A, np.asarray(P.B)[:, :3], P.C, np.asarray(P.D)[:, :3])
    return simulate_lti(Pw, t, w)


def _simulate_pulse(
    params: Any, v: float, pulse: str, ctrl: _Controller, poles: np.ndarray
) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Time series of the pulse response and info (decay, clipping)."""
    q_max, ld = _pulse_table()[pulse]
    tau_r, tau_t = _delays(params, v)
    Wv = _weights()[0]
    info: dict[str, Any] = {"clipped": None, "decayed": True}
    for extend in range(3):
        dt, n, sub = _pulse_grid(ld, tau_t, poles, ctrl.Ts, extend)
        t = np.arange(n) * dt
        if ctrl.K is None:
            P = _with_weights(_truck(params, False), ("acc_cabin", "acc_driver"), Wv)
            Pw = control.ss(P.A, np.asarray(P.B)[:, :3], P.C, np.asarray(P.D)[:, :3])
            y = simulate_lti(Pw, t, _road_inputs(t, q_max, ld, tau_r, tau_t))
            names = list(P.output_labels)
            force = -params.b_sr * y[:, names.index("rate_susp_rear")]
        elif ctrl.Ts is None:
            P = _with_weights(_truck(params, True), ("acc_cabin", "acc_driver"), Wv)
            names = list(P.output_labels)
            cl = close_loop(P, ctrl.K, MEASUREMENTS)
            y = simulate_lti(cl, t, _road_inputs(t, q_max, ld, tau_r, tau_t))
            force = y[:, names.index("force_actuator")]
        else:
            P = _with_weights(_truck(params, True), ("acc_cabin", "acc_driver"), Wv)
            names = list(P.output_labels)
            yr = _open_loop_road_response(params, v, pulse, dt, n)
            res = simulate_sampled_data(
                P, ctrl.K, np.zeros((n, 3)), sub, delay_samples=ctrl.delay_samples,
                quantizers=ctrl.quantizers, y_road=yr,
            )
            y = res.y
            force = res.u
            info["clipped"] = res.n_clipped
            info["n_samples"] = res.y_sampled.shape[0]
        if _decayed(y[:, : len(DEFLECTIONS)]):
            break
    else:
        info["decayed"] = False
    series = {name: y[:, names.index(name)] for name in names}
    series["force_actuator"] = force
    series["t"] = t
    return series, info


def _pulse_values(series: dict[str, np.ndarray], *, held_force: bool = False) -> dict[str, float]:
    """Peak figures of one pulse response.

    `held_force`: the force is a zero-order-hold staircase (digital controller); its peak is then
    its largest sample, and so is the power's: the parabolic refinement of :func:`peak` assumes a
    smooth extremum and overshoots a jump (by 1/8 of the jump: 109.7 kN for a 97.5 kN staircase).
    """
    out: dict[str, float] = {}
    for d in DEFLECTIONS:
        out[f"peak_{d}_ext"] = peak(series[d], upper=True)
        out[f"peak_{d}_comp"] = peak(series[d], upper=False)
    F = series["force_actuator"]
    p = F * series["rate_susp_rear"]
    if held_force:
        out["peak_force_actuator"] = float(np.max(np.abs(F)))
        out["peak_power_supplied"] = max(0.0, float(np.max(p)))
        out["peak_power_dissipated"] = max(0.0, -float(np.min(p)))
    else:
        out["peak_force_actuator"] = max(peak(F), -peak(F, upper=False))
        out["peak_power_supplied"] = max(0.0, peak(p))
        out["peak_power_dissipated"] = max(0.0, -peak(p, upper=False))
    for s in ("acc_cabin", "acc_cabin_w", "acc_driver_w", "acc_cabin_pitch", "acc_trailer"):
        x = series[s]
        out[f"peak_{s}"] = max(peak(x), -peak(x, upper=False))
    dt = float(series["t"][1] - series["t"][0])
    out["vdv_acc_cabin_w"] = float((np.sum(series["acc_cabin_w"] ** 4) * dt) ** 0.25)
    return out
