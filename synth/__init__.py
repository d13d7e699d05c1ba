"""synth: convex multiobjective controller synthesis with verified norms.

The public API is imported lazily so that ``import synth`` stays fast and
``synth --help`` does not pay for cvxpy.
"""

from __future__ import annotations

import importlib

from .exceptions import *  # noqa: F401,F403
from .exceptions import __all__ as _exc_all

__version__ = "0.1.0"

# public name -> module that defines it
_LAZY = {
    # generalized plant and synthesis (issue: LMI engine)
    "GeneralizedPlant": "synth.plant",
    "H2": "synth.objectives",
    "Hinf": "synth.objectives",
    "GenH2": "synth.objectives",
    "StarNorm": "synth.objectives",
    "PoleRegion": "synth.objectives",
    "synthesize": "synth.lmi",
    "SynthesisResult": "synth.lmi",
    "h2norm": "synth.analysis",
    "hinfnorm": "synth.analysis",
    "genh2norm": "synth.analysis",
    "starnorm": "synth.analysis",
    "l1norm": "synth.analysis",
    # benchmark models
    "TruckParameters": "synth.params",
    "truck_model": "synth.truck",
    # realization
    "reduce_controller": "synth.reduction",
    "sample_time": "synth.discretize",
    "tustin": "synth.discretize",
    # limits of performance
    "limit": "synth.limit",
}

__all__ = ["__version__", *_exc_all, *_LAZY]


def __getattr__(name: str):
    try:
        module = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'synth' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
