"""Signal names and tables, default pass rules and grid settings of the truck evaluation.

The controller inputs (:data:`MEASUREMENTS`), the deflections with limits (:data:`DEFLECTIONS`), the
allowed exceedance probability and force limit, and the frequency-grid settings shared by the
stochastic evaluation (:mod:`synth.benchmark.evaluate.stochastic`) and the limit problem.
"""

from __future__ import annotations

import scipy.integrate
import scipy.linalg
import scipy.stats

from synth.benchmark.spec import NYQUIST_BAND, PEAK_FORCE


#: The controller inputs, in order (docs/benchmark.md §3, "Measurements").
MEASUREMENTS: tuple[str, ...] = ("y_defl_front", "y_defl_rear", "y_acc_front", "y_acc_rear")

#: Deflections with limits (Tables 5 and 6), in truck output order.
DEFLECTIONS: tuple[str, ...] = (
    "defl_susp_front",
    "defl_susp_rear",
    "defl_susp_trailer",
    "defl_tire_front",
    "defl_tire_rear",
    "defl_tire_trailer",
    "defl_cabin_front",
    "defl_cabin_rear",
)

#: Allowed probability that a Gaussian deflection exceeds its limit on a stochastic road:
#: ``2 (1 - Φ(3))`` = 0.0027, i.e. a symmetric limit at 3σ (the criterion of docs/benchmark.md §7).
DEFAULT_MAX_EXCEEDANCE: float = float(2.0 * scipy.stats.norm.sf(3.0))

#: Peak actuator force limit [N] (Table 7, docs/benchmark.md §5; from the data file).
DEFAULT_FORCE_LIMIT: float = PEAK_FORCE

_ROAD_DELAY_POINTS_PER_PERIOD = 16
_POINTS_PER_DECADE = 200
_OMEGA_LOW = 1e-3  # rad/s, lower end of the measurement-noise integration
_OMEGA_MAX = NYQUIST_BAND  # = π / 0.002 s, the Nyquist band of the fastest eq. 4 sampling (synth.benchmark.spec)




_PULSE_NAMES: tuple[str, ...] = ("tiny", "small", "medium", "large", "huge")
_ROAD_NAMES: tuple[str, ...] = ("minor", "motorway")

# stochastic signals: (name, truck output, weight "v"/"h"/None)
_STOCHASTIC_SIGNALS: tuple[tuple[str, str, str | None], ...] = (
    ("acc_cabin_w", "acc_cabin", "v"),
    ("acc_driver_w", "acc_driver", "v"),
    ("acc_cabin", "acc_cabin", None),
    ("acc_cabin_pitch", "acc_cabin_pitch", None),
    ("acc_trailer_w", "acc_trailer", "v"),
    ("acc_trailer_x_w", "acc_trailer_x", "h"),
    ("acc_trailer_pitch", "acc_trailer_pitch", None),
    *((d, d, None) for d in DEFLECTIONS),
    ("rate_susp_rear", "rate_susp_rear", None),
    ("force_tire_rear", "force_tire_rear", None),
)
_UNITS = {
    "acc_cabin_pitch": "rad/s²",
    "acc_trailer_pitch": "rad/s²",
    "rate_susp_rear": "m/s",
    "force_tire_rear": "N",
    "force_actuator": "N",
}


def _unit(name: str) -> str:
    if name in _UNITS:
        return _UNITS[name]
    if name.startswith("acc"):
        return "m/s²"
    return "m"
