"""synth: convex multiobjective controller synthesis with verified norms.

The public API is imported lazily so that ``import synth`` stays fast and
``synth --help`` does not pay for cvxpy.
"""

from __future__ import annotations

import importlib

from synth.exceptions import *  # noqa: F401,F403
from synth.exceptions import __all__ as _exc_all

__version__ = "0.1.0"

# public name -> module that defines it
_LAZY = {
    # generalized plant and synthesis (issue: LMI engine)
    "GeneralizedPlant": "synth.lti.plant",
    "H2": "synth.synthesis.objectives",
    "Hinf": "synth.synthesis.objectives",
    "GenH2": "synth.synthesis.objectives",
    "StarNorm": "synth.synthesis.objectives",
    "PoleRegion": "synth.synthesis.objectives",
    "synthesize": "synth.synthesis.lmi",
    "SynthesisResult": "synth.synthesis.lmi",
    "h2norm": "synth.lti.analysis",
    "hinfnorm": "synth.lti.analysis",
    "genh2norm": "synth.lti.analysis",
    "starnorm": "synth.lti.analysis",
    "l1norm": "synth.lti.analysis",
    # benchmark models
    "TruckParameters": "synth.benchmark.params",
    "truck_model": "synth.benchmark.truck",
    # realization
    "reduce_controller": "synth.realize.reduction",
    "sample_time": "synth.lti.discretize",
    "tustin": "synth.lti.discretize",
    # limits of performance
    "limit": "synth.benchmark.limit",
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
