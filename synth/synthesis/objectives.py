"""Design objectives of the multiobjective LMI synthesis.

Each objective selects a closed-loop channel ``w → z`` (signal names or indices;
default all) and is either minimized (``weight``) or bounded (``bound``).  With a
bound and no explicit weight, the weight is 0 (a pure constraint); with neither,
the weight is 1.  :class:`PoleRegion` constrains the closed-loop poles and has no
channel.

All channel objectives share one closed-loop Lyapunov matrix (Scherer, Gahinet,
Chilali 1997, IEEE TAC 42(7)), so combined bounds are upper bounds; mixed H2 / GenH2 / H∞
problems are then refined by convex Youla steps (:mod:`synth.synthesis.youla`) in which each
objective has its own certificate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from synth.exceptions import ParameterError

__all__ = ["Objective", "H2", "Hinf", "GenH2", "StarNorm", "PoleRegion", "ChannelObjective", "ObjectiveResult"]

Channel = str | int | Sequence[str | int] | None


def _norm_channel(value: Channel) -> tuple[str | int, ...] | None:
    if value is None:
        return None
    if isinstance(value, (str, int)):
        return (value,)
    return tuple(value)


@dataclass(frozen=True)
class Objective:
    """Base class of every objective."""

    @property
    def kind(self) -> str:
        """Short name of the objective (``"hinf"``, ``"h2"``, ...)."""
        return type(self).__name__.lower()


@dataclass(frozen=True)
class ChannelObjective(Objective):
    """A norm of the closed-loop channel from ``w`` to ``z``.

    Parameters
    ----------
    w, z : name, index, sequence of those, or None
        Channel selection; ``None`` means all signals of the group.
    weight : float, optional
        Weight of this norm in the cost; default 1 if unbounded, 0 if bounded.
    bound : float, optional
        Upper bound that the norm must satisfy.
    """

    w: Channel = None
    z: Channel = None
    weight: float | None = None
    bound: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "w", _norm_channel(self.w))
        object.__setattr__(self, "z", _norm_channel(self.z))
        if self.weight is not None:
            if not (math.isfinite(self.weight) and self.weight >= 0):
                raise ParameterError(f"{self.kind} weight must be finite and >= 0, got {self.weight}")
            object.__setattr__(self, "weight", float(self.weight))
        if self.bound is not None:
            if not (math.isfinite(self.bound) and self.bound > 0):
                raise ParameterError(f"{self.kind} bound must be finite and > 0, got {self.bound}")
            object.__setattr__(self, "bound", float(self.bound))

    @property
    def effective_weight(self) -> float:
        """The weight used in the cost (1 or 0 by default, see the class doc)."""
        if self.weight is not None:
            return self.weight
        return 0.0 if self.bound is not None else 1.0


@dataclass(frozen=True)
class Hinf(ChannelObjective):
    """H∞ norm (L2-induced gain) of the channel."""


@dataclass(frozen=True)
class H2(ChannelObjective):
    """H2 norm of the channel (RMS output for unit-intensity white noise).

    Needs zero closed-loop feedthrough on the channel; the synthesis constrains
    ``D11 + D12 D_K D21 = 0`` there.
    """


@dataclass(frozen=True)
class GenH2(ChannelObjective):
    """Generalized H2 norm: the energy-to-peak gain ``sup ‖z‖_∞ / ‖w‖_2``.

    Parameters
    ----------
    per_output : bool
        False: Euclidean norm of ``z(t)`` (``sqrt(λmax(C Wc Cᵀ))``).
        True: peak of the largest single output (``sqrt(max_i (C Wc Cᵀ)_ii)``).
    """

    per_output: bool = False


@dataclass(frozen=True)
class StarNorm(ChannelObjective):
    """Peak-to-peak bound: the *-norm of Abedor, Nagpal and Poolla (1996).

    An upper bound of the L1 norm ``sup ‖z‖_∞ / ‖w‖_∞`` (Euclidean norms of the
    vectors at each time).

    Parameters
    ----------
    lam : float, optional
        The decay parameter λ > 0 of the invariant ellipsoid; searched when None.
    """

    lam: float | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.lam is not None and not (math.isfinite(self.lam) and self.lam > 0):
            raise ParameterError(f"starnorm lam must be finite and > 0, got {self.lam}")


@dataclass(frozen=True)
class PoleRegion(Objective):
    """LMI region for the closed-loop poles (Chilali and Gahinet 1996).

    The intersection of the given regions:

    Parameters
    ----------
    alpha : float, optional
        Half plane ``Re s < -alpha`` (alpha may be negative).
    radius : float, optional
        Disk ``|s| < radius`` centred at the origin.
    angle : float, optional
        Sector half-angle θ in (0, π/2) rad: ``|Im s| < tan(θ) (-Re s)``, i.e.
        damping ratio above ``cos θ``.
    """

    alpha: float | None = None
    radius: float | None = None
    angle: float | None = None

    def __post_init__(self) -> None:
        if self.alpha is None and self.radius is None and self.angle is None:
            raise ParameterError("PoleRegion needs at least one of alpha, radius, angle, got none")
        if self.alpha is not None and not math.isfinite(self.alpha):
            raise ParameterError(f"PoleRegion alpha must be finite, got {self.alpha}")
        if self.radius is not None and not (math.isfinite(self.radius) and self.radius > 0):
            raise ParameterError(f"PoleRegion radius must be finite and > 0, got {self.radius}")
        if self.angle is not None and not (0 < self.angle < math.pi / 2):
            raise ParameterError(f"PoleRegion angle must be in (0, pi/2) rad, got {self.angle}")
        if self.alpha is not None and self.radius is not None and self.radius <= self.alpha:
            raise ParameterError(
                f"PoleRegion radius must exceed alpha for a non-empty region, got radius={self.radius}, "
                f"alpha={self.alpha}"
            )

    @property
    def kind(self) -> str:
        """Short name ``"poleregion"``."""
        return "poleregion"

    def violation(self, poles: Sequence[complex]) -> float:
        """Largest violation of the region over the poles (<= 0 means all inside).

        Parameters
        ----------
        poles : sequence of complex

        Returns
        -------
        float
            Max over poles and region parts of ``Re s + alpha``, ``|s| - radius``
            and ``|Im s| cos θ + Re s sin θ`` (each <= 0 inside).
        """
        worst = -math.inf
        for p in poles:
            p = complex(p)
            if self.alpha is not None:
                worst = max(worst, p.real + self.alpha)
            if self.radius is not None:
                worst = max(worst, abs(p) - self.radius)
            if self.angle is not None:
                worst = max(worst, abs(p.imag) * math.cos(self.angle) + p.real * math.sin(self.angle))
        return worst


@dataclass(frozen=True)
class ObjectiveResult:
    """One objective after synthesis and verification.

    Attributes
    ----------
    objective : Objective
        The objective as given.
    kind : str
        ``"hinf"``, ``"h2"``, ``"genh2"``, ``"starnorm"`` or ``"poleregion"``.
    w, z : tuple of str
        Channel signal names (empty for a pole region).
    weight : float
        Weight in the cost.
    bound : float
        The LMI bound: the value of the norm the solver claims for the returned controller
        (for a pole region: 0, the largest allowed violation).
    verified : float
        The value recomputed on the closed loop by :mod:`synth.synthesis.verify` (``nan`` before
        verification; for a pole region the largest violation of the region by a pole).
    lam : float or None
        λ of a *-norm objective.
    ok : bool
        Whether ``verified`` is within tolerance of ``bound`` and of the required bound.
    required : float or None
        The bound the user asked for.
    """

    objective: Objective
    kind: str
    w: tuple[str, ...]
    z: tuple[str, ...]
    weight: float
    bound: float
    verified: float = math.nan
    lam: float | None = None
    ok: bool = False
    required: float | None = None
