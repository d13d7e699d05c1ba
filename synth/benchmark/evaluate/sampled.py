"""Sampled-data time simulation of the truck with a discrete controller (one run).

:func:`simulate_sampled_data` is a single-run view of the toolkit's one sampled-data kernel
(:func:`synth.lti.sampled.simulate`: ZOH, computation delay, measurement just before the hold
switches) with the truck's measurement names as the default controller inputs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
import numpy.typing as npt

from synth.benchmark.evaluate.constants import MEASUREMENTS
from synth.exceptions import DimensionError, ParameterError, SignalError
from synth.lti.sampled import sampled_loop, simulate


@dataclass(frozen=True)
class SampledDataResponse:
    """Result of :func:`simulate_sampled_data`.

    Attributes
    ----------
    t : numpy.ndarray
        Fine time grid, s, shape ``(N,)`` (``N = n_samples · substeps``).
    y : numpy.ndarray
        Plant outputs on the fine grid, shape ``(N, p)``.
    names : tuple of str
        Output names.
    u : numpy.ndarray
        Held actuator force on the fine grid, shape ``(N,)``.
    y_sampled : numpy.ndarray
        Measurements at the sampling instants before quantization, shape ``(n_samples, 4)``.
    n_clipped : tuple of int or None
        Saturated samples per measurement (None where the quantizer cannot report it).
    """

    t: np.ndarray
    y: np.ndarray
    names: tuple[str, ...]
    u: np.ndarray
    y_sampled: np.ndarray
    n_clipped: tuple[int | None, ...]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.y[:, self.names.index(name)]
        except ValueError:
            raise SignalError(f"no output {name!r}; outputs are {list(self.names)}") from None


def simulate_sampled_data(
    plant: control.StateSpace,
    controller: control.StateSpace,
    w: npt.ArrayLike,
    substeps: int,
    *,
    measurements: Sequence[str] = MEASUREMENTS,
    delay_samples: int = 1,
    quantizers: Sequence[Callable[[Any], Any]] | None = None,
    y_road: np.ndarray | None = None,
) -> SampledDataResponse:
    """Sampled-data simulation: continuous plant on a fine grid, discrete controller, ZOH, delay.

    The plant's last input is the actuator force ``u``; the others are the road inputs, given on the
    fine grid ``t = k · Ts / substeps`` (linear between the fine samples).  At each sampling instant
    ``t_k = k Ts`` the measurements are taken just before the hold switches (so their direct
    feedthrough sees ``u_{k-1}``), quantized and clipped by `quantizers`, and fed to the controller;
    the command computed at ``t_k`` is applied on ``[t_{k+d}, t_{k+d+1})`` (``d = delay_samples``),
    held constant.  By superposition the plant response is the road response with ``u = 0`` (one
    fine-grid simulation, which the caller may pass as `y_road`) plus the exact ZOH response to the
    held force, which is computed at the samples and reconstructed in between.  A single-run view
    of the kernel :func:`synth.lti.sampled.simulate` (the one sampled-data simulator of synth).

    Parameters
    ----------
    plant : control.StateSpace
        Continuous plant, inputs ``[w..., u]``.
    controller : control.StateSpace
        Discrete controller (``dt = Ts``), inputs `measurements`, one output.
    w : array_like
        Road inputs on the fine grid, shape ``(n_samples · substeps, ninputs - 1)``.
    substeps : int
        Fine steps per sample (≥ 1).
    measurements : sequence of str
        Plant output names fed to the controller, in its input order.
    delay_samples : int
        Computation delay in samples (≥ 0).
    quantizers : sequence of callables, optional
        One per measurement, applied to each sample (identity when None).
    y_road : numpy.ndarray, optional
        Precomputed plant outputs for the road alone on the fine grid.

    Returns
    -------
    SampledDataResponse
    """
    Ts = _sample_time(controller)
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise ParameterError(f"substeps must be an integer >= 1, got {substeps!r}")
    names = tuple(plant.output_labels)
    missing = [m for m in measurements if m not in names]
    if missing:
        raise SignalError(f"measurements {list(measurements)} not all among plant outputs {list(names)}")
    if controller.ninputs != len(measurements) or controller.noutputs != 1:
        raise DimensionError(
            f"controller must map {len(measurements)} measurements to 1 force, got "
            f"{controller.ninputs} inputs and {controller.noutputs} outputs"
        )
    w = np.asarray(w, dtype=float)
    nw = plant.ninputs - 1
    w = w.reshape(w.shape[0], nw)
    if w.shape[0] % substeps:
        raise DimensionError(f"w must have a multiple of substeps={substeps} rows, got {w.shape[0]}")
    loop = sampled_loop(plant, Ts, y=list(measurements), delay_samples=delay_samples)
    if y_road is None:
        r = simulate(loop, controller, substeps, w=w, quantizers=quantizers)
    else:
        r = simulate(loop, controller, substeps, road=y_road, quantizers=quantizers)
    return SampledDataResponse(
        t=r.t, y=r.y[:, :, 0], names=names, u=r.u_fine[:, 0, 0], y_sampled=r.y_sampled[:, :, 0],
        n_clipped=r.n_clipped,
    )


def _sample_time(K: control.StateSpace) -> float:
    dt = K.dt
    if dt is None or dt is True or isinstance(dt, bool) or not float(dt) > 0.0:
        raise ParameterError(f"controller must be discrete with a numeric sample time Ts > 0, got dt={dt!r}")
    return float(dt)
