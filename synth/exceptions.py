"""Exception hierarchy of synth.

Every exception derives from :class:`SynthError` and, where the failure is a
kind of a builtin one, from that builtin too (as python-control's
``ControlDimension(ValueError)``), so callers can catch either.
"""

from __future__ import annotations

__all__ = [
    "SynthError",
    "ParameterError",
    "DimensionError",
    "SignalError",
    "ConfigError",
    "InfeasibleError",
    "SolverError",
    "VerificationError",
    "UnstableError",
    "RealizationError",
]


class SynthError(Exception):
    """Base class of every error synth raises on purpose."""


class ParameterError(SynthError, ValueError):
    """A physical or numerical parameter is unknown or out of its range."""


class DimensionError(SynthError, ValueError):
    """Matrix or signal dimensions are inconsistent."""


class SignalError(SynthError, KeyError):
    """A signal name does not exist or a channel selection is ill-posed."""

    def __str__(self) -> str:  # KeyError quotes its message; keep it readable
        return str(self.args[0]) if self.args else ""


class ConfigError(SynthError, ValueError):
    """A configuration file is missing, malformed or has invalid values.

    Parameters
    ----------
    problems : list of (location, message)
        Every problem found, each with its place in the file.
    """

    def __init__(self, message: str, problems: list[tuple[str, str]] | None = None):
        super().__init__(message)
        self.problems = list(problems or [])


class InfeasibleError(SynthError, ValueError):
    """The requested bounds cannot all be met (the LMI problem is infeasible)."""

    def __init__(self, message: str, objectives: list[str] | None = None):
        super().__init__(message)
        self.objectives = list(objectives or [])


class SolverError(SynthError, RuntimeError):
    """The conic solver failed or returned an inaccurate status."""

    def __init__(self, message: str, status: str | None = None):
        super().__init__(message)
        self.status = status


class VerificationError(SynthError, RuntimeError):
    """A verified value exceeds its claimed bound beyond tolerance."""


class UnstableError(VerificationError):
    """A closed loop that must be stable is not."""


class RealizationError(SynthError, RuntimeError):
    """Reduction, discretization or the delay check failed its requirement."""
