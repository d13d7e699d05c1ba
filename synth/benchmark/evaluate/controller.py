"""The controller forms the evaluation accepts (continuous, discrete with delay and quantizers,
passive), validated into one internal :class:`_Controller`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from synth.benchmark.evaluate.constants import MEASUREMENTS
from synth.benchmark.evaluate.sampled import _sample_time
from synth.exceptions import DimensionError, ParameterError, SignalError
from synth.lti.aliasing import AntiAliasFilter


@dataclass(frozen=True)
class _Controller:
    """A validated controller form (internal)."""

    K: control.StateSpace | None  # inputs in MEASUREMENTS order
    Ts: float | None  # None: continuous
    delay_samples: int
    quantizers: tuple[Callable[[Any], Any], ...] | None
    noise: np.ndarray  # two-sided white intensities per measurement (continuous band)
    noise_band: float  # rad/s

    @property
    def form(self) -> str:
        if self.K is None:
            return "passive"
        return "continuous" if self.Ts is None else "discrete"


def _as_controller(
    controller: Any,
    *,
    noise: Mapping[str, float] | Sequence[float] | None,
    quantizers: Mapping[str, Callable[[Any], Any]] | Sequence[Callable[[Any], Any]] | None,
    delay_samples: int,
    noise_band: float,
) -> _Controller:
    if isinstance(delay_samples, bool) or not isinstance(delay_samples, (int, np.integer)) or delay_samples < 0:
        raise ParameterError(f"delay_samples must be an integer >= 0, got {delay_samples!r}")
    if not (math.isfinite(noise_band) and noise_band > 0):
        raise ParameterError(f"noise_band must be a positive frequency in rad/s, got {noise_band}")
    nvec = _per_measurement(noise, "noise", float)
    nvec = np.zeros(4) if nvec is None else np.asarray(nvec, dtype=float)
    if not np.all(np.isfinite(nvec)) or np.any(nvec < 0):
        raise ParameterError(f"noise intensities must be finite and >= 0, got {list(nvec)}")
    qs = _per_measurement(quantizers, "quantizers", None)
    if qs is not None and not all(callable(q) for q in qs):
        raise ParameterError("quantizers must be callables (e.g. synth.realize.quantize.Quantizer), one per measurement")
    if controller is None:
        return _Controller(None, None, int(delay_samples), None, np.zeros(4), noise_band)
    if isinstance(controller, control.TransferFunction):
        controller = control.ss(controller)
    if not isinstance(controller, control.StateSpace):
        raise ParameterError(
            f"controller must be a control.StateSpace, a TransferFunction or None, got {type(controller).__name__}"
        )
    if controller.ninputs != 4 or controller.noutputs != 1:
        raise DimensionError(
            f"controller must map the 4 measurements {list(MEASUREMENTS)} to the force u "
            f"(4 inputs, 1 output), got {controller.ninputs} inputs and {controller.noutputs} outputs"
        )
    K = controller
    labels = list(K.input_labels)
    if sorted(labels) == sorted(MEASUREMENTS) and labels != list(MEASUREMENTS):
        perm = [labels.index(m) for m in MEASUREMENTS]
        K = control.ss(K.A, np.asarray(K.B)[:, perm], K.C, np.asarray(K.D)[:, perm], K.dt)
    Ts = None
    if K.isdtime(strict=True):
        Ts = _sample_time(K)
    elif not K.isctime(strict=True):
        raise ParameterError(f"controller must be continuous (dt=0) or discrete with dt=Ts>0, got dt={K.dt!r}")
    return _Controller(
        K, Ts, int(delay_samples), None if qs is None else tuple(qs), nvec, noise_band
    )


def _as_filter(value: Any) -> Any:
    if isinstance(value, AntiAliasFilter):
        return value
    if isinstance(value, Mapping):
        try:
            return AntiAliasFilter(order=value["order"], corner_hz=value["corner_hz"])
        except KeyError as exc:
            raise ParameterError(f"anti_alias needs 'order' and 'corner_hz', missing {exc}") from None
    raise ParameterError(f"anti_alias must be an AntiAliasFilter or a mapping with order and corner_hz, got {value!r}")


def _per_measurement(value: Any, what: str, conv: Callable[[Any], Any] | None) -> list[Any] | None:
    if value is None:
        return None
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - set(MEASUREMENTS))
        if unknown:
            raise SignalError(f"{what} names unknown measurement(s) {unknown}; measurements are {list(MEASUREMENTS)}")
        if what == "quantizers" and set(value) != set(MEASUREMENTS):
            raise SignalError(f"quantizers must give all of {list(MEASUREMENTS)}, got {sorted(value)}")
        out = [value.get(m, 0.0) for m in MEASUREMENTS]
    else:
        out = list(value)
        if len(out) != 4:
            raise DimensionError(f"{what} must have one entry per measurement (4), got {len(out)}")
    return [conv(v) for v in out] if conv is not None else out
