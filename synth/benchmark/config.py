"""Typed schema of a design problem (the YAML files under ``problems/``).

A problem file is validated in full before anything is computed: unknown keys
are errors, and every problem found is reported at once with its place in the
file (``objectives[2].bound``) and what was expected.

Examples
--------
>>> from synth.benchmark.config import load_config
>>> cfg = load_config("problems/default.yaml")        # doctest: +SKIP
>>> cfg.truck.load, cfg.speed
(1.0, 25.0)
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from synth.benchmark.spec import benchmark_spec
from synth.exceptions import ConfigError

__all__ = [
    "TruckConfig",
    "RoadConfig",
    "DelayConfig",
    "DesignDelayConfig",
    "DesignSection",
    "PulseModelConfig",
    "NoiseConfig",
    "WeightsConfig",
    "ObjectiveConfig",
    "SolverConfig",
    "ReductionConfig",
    "AntiAliasConfig",
    "DiscretizationConfig",
    "EvaluationConfig",
    "ScheduleConfig",
    "SweepAxis",
    "SweepConfig",
    "DesignConfig",
    "load_config",
    "parse_config",
    "config_hash",
]

#: exogenous input groups of the truck generalized plant (see synth.benchmark.plant)
W_GROUPS = ("road", "pulse", "noise", "actuator")
#: performance output names of the truck generalized plant (see synth.benchmark.plant)
Z_SIGNALS = (
    "comfort",          # Table-4-weighted cabin vertical acceleration (COM)
    "comfort_driver",   # Table-4-weighted vertical acceleration at the driver position
    "pitch",            # cabin pitch acceleration (weighted by weights.pitch)
    "trailer",          # trailer COM vertical acceleration (weighted by weights.trailer)
    "force",            # actuator force / weights.force_scale
    "delay",            # W_delay(s) x force / force_scale: robustness channel of the one-sample delay
    "defl_susp_front", "defl_susp_rear", "defl_susp_trailer",
    "defl_tire_front", "defl_tire_rear", "defl_tire_trailer",
    "defl_cabin_front", "defl_cabin_rear",
)
PARAMETER_NAMES = (
    "k_tf k_tr k_tt k_sf k_sr k_st k_cf k_cr k_mf k_mr b_sf b_sr b_st b_cf b_cr b_mf b_mr "
    "m_af m_ar m_at M_ch M_t M_cb M_m J_ch J_t J_cb J_m a b c d e f g h i j k l m n o"
).split()
MEASUREMENTS = ("y_defl_front", "y_defl_rear", "y_acc_front", "y_acc_rear")


class _Strict(BaseModel):
    # allow_inf_nan=False: `.inf` / `.nan` are rejected in every float field (force_scale: .inf used to
    # reach the plant as an algebraic loop)
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)


def _no_duplicates(v, what: str):
    """Validator helper: a list of names must not repeat one."""
    if v is not None:
        dup = sorted({s for s in v if v.count(s) > 1})
        if dup:
            raise ValueError(f"{what} must not repeat a name, repeated: {dup}")
    return v


PositiveFloat = Annotated[float, Field(gt=0)]


class TruckConfig(_Strict):
    """The vehicle: load, parameter factors and the model used for design."""

    load: Any = Field(
        1.0, description="trailer load fraction: 1 loaded, 0 unloaded; or a range [lo, hi] for a load-scheduled "
        "design (needs a schedule section)")
    design_dof: Literal[10, 6, 4, 2] = Field(10, description="model used for synthesis; 10 DOF always verifies")
    factors: dict[str, PositiveFloat] = Field(default_factory=dict, description="relative parameter factors")
    driver_x: float | None = Field(None, description="driver position relative to the cabin COM, m (rearward +)")

    @field_validator("load", mode="before")
    @classmethod
    def _load_or_range(cls, v: Any) -> float | list[float]:
        def fraction(x: Any) -> float:
            if isinstance(x, bool) or not isinstance(x, (int, float)):
                raise ValueError(f"Input should be a load fraction (a number in [0, 1]) or a range [lo, hi], got {x!r}")
            if not 0.0 <= float(x) <= 1.0:
                side = "greater than or equal to 0" if float(x) < 0.0 else "less than or equal to 1"
                raise ValueError(f"Input should be {side} (a load fraction in [0, 1]), got {x!r}")
            return float(x)

        if isinstance(v, (list, tuple)):
            vals = [fraction(x) for x in v]
            if not (len(vals) == 2 and vals[0] < vals[1]):
                raise ValueError(f"a load range must be [lo, hi] with lo < hi, got {list(v)}")
            return vals
        return fraction(v)

    @property
    def load_range(self) -> tuple[float, float] | None:
        """``(lo, hi)`` of a load-scheduled design, None for one load."""
        return (float(self.load[0]), float(self.load[1])) if isinstance(self.load, list) else None

    @property
    def nominal_load(self) -> float:
        """The one load of the design plant: ``load``, or the upper end of a range (the loaded truck)."""
        return float(self.load[1]) if isinstance(self.load, list) else float(self.load)

    @field_validator("factors")
    @classmethod
    def _known_parameters(cls, v: dict[str, float]) -> dict[str, float]:
        unknown = sorted(set(v) - set(PARAMETER_NAMES))
        if unknown:
            raise ValueError(
                f"unknown truck parameter(s) {unknown}; expected Table 9 symbols such as M_t, J_t, k_tr"
            )
        return v


class DelayConfig(_Strict):
    """How the axle delays enter the design plant (evaluation always uses exact delays)."""

    treatment: Literal["pade", "independent", "none"] = Field(
        "pade", description="pade: rear/trailer roads are Padé-delayed copies of the front one; "
        "independent: separate shaped noises; none: no delay (same road at all axles)"
    )
    order: int = Field(2, ge=1, le=8, description="Padé order per delay")


class RoadConfig(_Strict):
    """Stochastic road used for the H2 design (Table 1 class)."""

    road_class: Literal["minor", "motorway"] = Field("minor", alias="class")
    filter_order: int = Field(5, ge=3, le=8, description="order of the rational road filter (k = 2.5 needs >= 3; 5 fits eq. 2 within about 2 %)")
    band: tuple[PositiveFloat, PositiveFloat] | None = Field(
        None, description="fit band of the shaping filter in rad/s (default from the speed)"
    )
    delays: DelayConfig = DelayConfig()

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, allow_inf_nan=False)

    @field_validator("band")
    @classmethod
    def _band_order(cls, v):
        if v is not None and not v[0] < v[1]:
            raise ValueError(f"band must be [low, high] with low < high in rad/s, got {list(v)}")
        return v


class PulseModelConfig(_Strict):
    """Model of the rounded pulses for the peak channels of the design plant.

    ``form: lowpass`` (default): a unit-peak input ``w_pulse`` reaches the front road height through
    a second-order low-pass with time constant ``tau`` scaled by ``amplitude`` (for *-norm
    objectives). ``form: energy`` (synth.benchmark.pulse_bounds): one input ``w_pulse_<name>`` per
    Table 2 pulse in ``pulses``; the rounded pulse is exactly ``v * 1/(s + a)^split`` with ``a = 2π v/l_d``
    and a finite-energy generator ``v``, so ``w_pulse_<name>`` enters through ``‖v‖₂ /(s + a)^split``
    and the H2 (= energy-to-peak, for one output) norm of a single-output channel from it bounds that
    output's peak on the pulse (Cauchy–Schwarz). ``weight`` multiplies the pulse inputs in the design
    (the multiplier of the peak bounds in a weighted sum); bounds are reported without it.
    """

    form: Literal["lowpass", "energy"] = "lowpass"
    amplitude: PositiveFloat = Field(0.09, description="lowpass: pulse height scale, m (Table 2 medium: 0.0909)")
    tau: PositiveFloat = Field(0.08, description="lowpass: low-pass time constant, s")
    pulses: list[Literal["tiny", "small", "medium", "large", "huge"]] = Field(
        default_factory=lambda: ["tiny", "small", "medium", "large", "huge"], min_length=1,
        description="energy: the Table 2 pulses that get an input each")
    split: Literal[1, 2] = Field(
        1, description="energy: poles of the pulse's 1/(s + a)^3 on the plant side (1 or 2; 0 would need "
        "strictly proper channels, which the tire deflections are not)")
    weight: PositiveFloat = Field(1.0, description="energy: design multiplier on every pulse input")
    pulse_weights: dict[str, PositiveFloat] = Field(
        default_factory=dict, description="energy: extra multiplier per pulse, e.g. {medium: 2.0} (default 1)")

    @field_validator("pulse_weights")
    @classmethod
    def _known_pulse_weights(cls, v):
        bad = sorted(set(v) - {"tiny", "small", "medium", "large", "huge"})
        if bad:
            raise ValueError(f"unknown pulse(s) {bad}; expected some of ['tiny', 'small', 'medium', 'large', 'huge']")
        return v

    def input_weight(self, pulse: str) -> float:
        """Design multiplier of pulse ``pulse``'s input: ``weight × pulse_weights.get(pulse, 1)``."""
        return float(self.weight) * float(self.pulse_weights.get(pulse, 1.0))

    @field_validator("pulses")
    @classmethod
    def _unique_pulses(cls, v):
        return _no_duplicates(v, "pulses")


class NoiseConfig(_Strict):
    """Measurement noise from quantization (12 bit inside each measurement range)."""

    bits: int = Field(default_factory=lambda: benchmark_spec().adc_bits, ge=4, le=24,
                      description="converter resolution, bits (default: the data file's adc_bits, 12)")
    ranges: dict[str, PositiveFloat] = Field(
        default_factory=lambda: {r.name: r.half_range for r in benchmark_spec().measurement_ranges},
        description="half-range per measurement (±), in its unit (default: the data file's measurement_ranges)",
    )
    scale: float = Field(
        30.0, ge=0.0,
        description="multiplier on the quantization noise in the DESIGN plant (regularizes the estimator so the "
        "controller has no absurdly fast poles; 0 = no noise). Evaluation always uses the true 12-bit noise.",
    )

    @field_validator("ranges")
    @classmethod
    def _known_measurements(cls, v: dict[str, float]) -> dict[str, float]:
        unknown = sorted(set(v) - set(MEASUREMENTS))
        if unknown:
            raise ValueError(f"unknown measurement(s) {unknown}; expected {list(MEASUREMENTS)}")
        missing = sorted(set(MEASUREMENTS) - set(v))
        if missing:
            raise ValueError(f"missing range for measurement(s) {missing}")
        return v


class WeightsConfig(_Strict):
    """Scalings of the performance outputs of the generalized plant."""

    @field_validator("z_gains")
    @classmethod
    def _known_z(cls, v: dict[str, float]) -> dict[str, float]:
        bad = sorted(set(v) - set(Z_SIGNALS))
        if bad:
            raise ValueError(f"unknown performance output(s) {bad}; expected some of {list(Z_SIGNALS)}")
        return v

    comfort_filter: Literal["table4", "wk"] = "table4"
    pitch: float = Field(0.0, ge=0.0, description="weight on cabin pitch acceleration (rad/s² → m/s² equiv.)")
    trailer: float = Field(0.0, ge=0.0, description="weight on the trailer vertical acceleration")
    force_scale: PositiveFloat = Field(
        default_factory=lambda: benchmark_spec().peak_force.value,
        description="force normalization, N (default: the Table 7 peak force of the data file, 100 kN)",
    )
    z_gains: dict[str, Annotated[float, Field(ge=0.0)]] = Field(
        default_factory=dict,
        description="extra gain on named performance outputs (after normalization), e.g. {defl_susp_rear: 2}",
    )
    deflection_normalization: Literal["limits", "none"] = Field(
        "limits", description="limits: deflections divided by their Table 5/6 limits (smaller side)"
    )


class ObjectiveConfig(_Strict):
    """One design objective on a channel of the generalized plant."""

    kind: Literal["h2", "hinf", "genh2", "star", "poles"]
    name: str | None = None
    w: list[str] | None = Field(None, description=f"input groups or signals: {list(W_GROUPS)}")
    z: list[str] | None = Field(None, description=f"performance outputs: {list(Z_SIGNALS)}")
    weight: float | None = Field(None, ge=0.0)
    bound: PositiveFloat | None = None
    per_output: bool = False
    lam: PositiveFloat | None = Field(None, description="*-norm λ (searched when omitted)")
    alpha: float | None = Field(None, ge=0.0, description="poles: Re s < -alpha")
    radius: PositiveFloat | None = Field(None, description="poles: |s| < radius, rad/s")
    angle: float | None = Field(None, gt=0.0, lt=90.0, description="poles: sector half-angle, degrees")

    @field_validator("w")
    @classmethod
    def _known_w(cls, v):
        if v is None:
            return v
        _no_duplicates(v, "w")
        bad = [s for s in v if s not in W_GROUPS and not s.startswith(("n_", "w_"))]
        if bad:
            raise ValueError(f"unknown input(s) {bad}; expected groups {list(W_GROUPS)} or signal names")
        return v

    @field_validator("z")
    @classmethod
    def _known_z(cls, v):
        if v is None:
            return v
        _no_duplicates(v, "z")
        bad = [s for s in v if s not in Z_SIGNALS]
        if bad:
            raise ValueError(f"unknown performance output(s) {bad}; expected some of {list(Z_SIGNALS)}")
        return v

    @model_validator(mode="after")
    def _weight_or_bound(self):
        if self.kind == "poles":
            if self.alpha is None and self.radius is None and self.angle is None:
                raise ValueError("a 'poles' objective needs at least one of alpha, radius, angle")
            return self
        if self.weight is None and self.bound is None:
            raise ValueError(f"objective of kind {self.kind!r} needs a 'weight' (minimize) or a 'bound'")
        return self


class SolverConfig(_Strict):
    """Conic solver settings (recorded in every summary)."""

    name: Literal["CLARABEL", "SCS", "MOSEK", "COPT", "SDPA", "CVXOPT"] = Field(
        "CLARABEL", description="SDP solver of the LMIs (must be installed for cvxpy; CLARABEL is open source)"
    )
    method: Literal["auto", "lmi", "riccati"] = Field(
        "auto", description="auto: exact Riccati synthesis when the problem is one H2 or one H∞ problem, else LMIs"
    )
    refine: Literal["auto"] | bool = Field(
        "auto", description="mixed problems: convex Youla refinement of the LMI / exact-H2 controller "
        "(auto: where it applies; false/off: the SGC LMI controller, of the design plant's order; true/on: required)"
    )
    backoff: float = Field(0.01, ge=0.0, le=0.5, description="relative back-off from the optimum")
    tol: PositiveFloat = Field(1e-7, description="solver feasibility / gap tolerance")
    max_iter: int = Field(500, ge=10)
    verify_rtol: PositiveFloat = Field(0.02, description="tolerance of verified vs. bound")
    balance: Literal["lqg", "none"] = Field(
        "lqg", description="state coordinates of the design plant: LQG-balanced (well-conditioned LMIs) or as built"
    )
    truncate: float | None = Field(
        1e-9, gt=0.0, lt=1.0,
        description="drop design-plant states with LQG characteristic value below this fraction of the largest",
    )
    max_pole: PositiveFloat | None = Field(
        None, description="closed-loop pole disk radius in rad/s that keeps controller poles realizable"
    )


class ReductionConfig(_Strict):
    max_order: int = Field(
        benchmark_spec().sample_time.nc_max, ge=1, le=benchmark_spec().sample_time.nc_max,
        description="largest n_c (eq. 4: Ts ≤ 0.01 s → n_c ≤ 14; both from the data file)",
    )
    tol: float = Field(0.05, gt=0.0, le=1.0, description="relative degradation allowed per objective")
    methods: list[Literal["weighted", "stability", "balanced", "coprime"]] = Field(
        default_factory=lambda: ["weighted", "stability", "balanced", "coprime"]
    )
    strict: bool = Field(
        False, description="fail when no order <= max_order meets tol; otherwise take the best stable candidate "
        "and report the miss"
    )


class AntiAliasConfig(_Strict):
    """Analog Butterworth anti-alias filter in front of every measurement (synth.lti.aliasing)."""

    order: int = Field(..., ge=1, le=8, description="Butterworth order")
    corner_hz: float = Field(..., gt=0.0, le=1e4, description="-3 dB corner, Hz")


class DiscretizationConfig(_Strict):
    Ts: float | None = Field(None, gt=0.0, le=benchmark_spec().sample_time.ts_max,
                             description="sample time, s (≤ ts_max = 0.01 s); default eq. 4 at n_c")
    prewarp: PositiveFloat | None = Field(None, description="Tustin prewarp frequency, rad/s")
    delay_samples: Literal[0, 1] = 1
    anti_alias: AntiAliasConfig | None = Field(
        None, description="analog anti-alias filter per measurement, modelled in design, evaluation and "
        "limit alike; default none (the benchmark as specified)"
    )

    def anti_alias_filter(self):
        """The configured filter as a :class:`synth.lti.aliasing.AntiAliasFilter` (None if none)."""
        if self.anti_alias is None:
            return None
        from synth.lti.aliasing import AntiAliasFilter

        return AntiAliasFilter(order=self.anti_alias.order, corner_hz=self.anti_alias.corner_hz)


class DesignDelayConfig(_Strict):
    """The computation delay and hold in the DESIGN plant (synth.benchmark.plant, docs/synthesis.md).

    The realized controller reads its measurements at the sampling instants, computes the output
    during one sample and holds it (ZOH): an effective lag of about ``lag_samples`` = 1.5 Ts
    (1 Ts of computation, ½ Ts of the hold's average delay). A delay-blind design does not see it
    and its realized loop can be unstable (problems/hinf.yaml, mixed.yaml before issue 13). With
    ``model: pade`` a Padé approximant of ``e^{-s·lag_samples·Ts}`` sits in series with the actuator
    command u in the design and verification plants (the delay check and the evaluation always use
    the exact sampled loop). Ts is eq. 4 at the order the reduction reaches; it is not known before
    synthesis, so the pipeline designs at ``Ts`` (default: ``discretization.Ts``, else eq. 4 at
    ``reduction.max_order``), reduces, and redesigns at Ts(n_c) up to ``iterate`` times.
    """

    model: Literal["none", "pade"] = Field(
        "none", description="none: delay-blind design (the delay is only checked afterwards); pade: a Padé "
        "model of the lag in series with the actuator command")
    order: int = Field(2, ge=1, le=8, description="Padé order of the lag model")
    lag_samples: float = Field(
        1.5, gt=0.0, le=4.0,
        description="modelled lag in samples (1 computation + 0.5 hold = 1.5 for the one-sample-delay loop)")
    Ts: float | None = Field(
        None, gt=0.0, le=benchmark_spec().sample_time.ts_max,
        description="sample time of the first design pass, s (default discretization.Ts, else eq. 4 at "
        "reduction.max_order)")
    iterate: int = Field(
        2, ge=0, le=4,
        description="redesign passes at Ts(n_c) of the reduced controller when it differs from the design Ts "
        "by more than 5 %")


class RefineConfig(_Strict):
    """Refinement of the realized controller by sequential convex programming (synth.benchmark.refine).

    After reduction and Tustin, the discrete controller (same order and Ts) is moved by trust-region
    convex steps on the exact sampled-data loop with the delay, at the nominal load: every Table 2
    pulse peak, the k-sigma and noise-force bounds, the input-sensitivity peak and the controller pole
    radii held (elastic, feasibility first), comfort minimized. While a bound is violated a step is
    accepted if the merit (comfort plus the worst violation times ``penalty``) improves; once every bound
    holds, only steps that keep every bound and lower the comfort RMS. With ``verify`` the result is checked
    independently and, where a pulse limit is exceeded, refined again with that margin raised.
    ``iterations: 0`` (default) is off.
    With it on, the ``discrete`` form is the refined controller; ``full`` and ``reduced`` stay the
    convex design before it (docs/synthesis.md "Refinement of the realized controller").
    """

    iterations: int = Field(0, ge=0, le=200, description="convex steps (0: no refinement)")
    max_sensitivity: float = Field(
        2.5, gt=1.0, le=100.0, description="bound on the input-sensitivity peak |1/(1 - K G_yu)| of the sampled loop")
    trust: float = Field(0.3, gt=0.0, le=10.0, description="initial trust radius on the normalized coefficients")
    penalty: float = Field(30.0, gt=0.0, le=1e6, description="weight of the worst relative violation in the merit")
    pole_radius: float = Field(0.998, gt=0.0, lt=1.0, description="bound on every controller pole radius")
    pull_poles: bool = Field(
        False, description="before the first step, move the start's poles beyond pole_radius radially onto it "
        "(residues kept) and start there if its loop is stable with a lower merit (e.g. an unstable H2 controller)")
    restore: bool = Field(
        False, description="while the worst violation is below 2 %, first try the step that holds every bound "
        "(the elastic step only where it is infeasible)")
    max_minutes: float | None = Field(None, gt=0.0, description="stop after the step that passes this wall time")
    verify: bool = Field(
        True, description="check the result independently (finer pulse grid, longer horizon) and, where a pulse "
        "limit is exceeded, raise its design margin and refine again")
    verify_rounds: int = Field(2, ge=0, le=10, description="further rounds after a failed check (at most)")
    robust_loads: list[Annotated[float, Field(ge=0.0, le=1.0)]] = Field(
        default_factory=list, description="further loads at which the refined loop must stay stable with the delay "
        "and keep its input-sensitivity peak within max_sensitivity (e.g. [0.0]: a loaded design that stays "
        "robust unloaded)")


class DesignSection(_Strict):
    """What the design plant models beyond the truck, road and noise, and the refinement stage."""

    delay: DesignDelayConfig = DesignDelayConfig()
    refine: RefineConfig = RefineConfig()


class EvaluationConfig(_Strict):
    loads: list[Annotated[float, Field(ge=0.0, le=1.0)]] = Field(default_factory=lambda: [1.0, 0.0])
    roads: list[Literal["minor", "motorway"]] = Field(default_factory=lambda: ["minor", "motorway"])
    pulses: list[Literal["tiny", "small", "medium", "large", "huge"]] = Field(
        default_factory=lambda: ["tiny", "small", "medium", "large", "huge"]
    )
    forms: list[Literal["full", "reduced", "discrete"]] = Field(
        default_factory=lambda: ["full", "reduced", "discrete"]
    )


class ScheduleConfig(_Strict):
    """A load-scheduled controller K(θ) over the ``truck.load`` range (synth.benchmark.schedule)."""

    loads: list[Annotated[float, Field(ge=0.0, le=1.0)]] = Field(
        default_factory=lambda: [0.0, 0.25, 0.5, 0.75, 1.0], min_length=1,
        description="design and evaluation loads of the schedule (within truck.load's range)")
    form: Literal["affine", "vertices"] = Field(
        "affine", description="affine: x(θ) = x0 + θ x1 tuned jointly at every load; vertices: a knot per "
        "design load (piecewise linear), each tuned at its own load (the loads must include the range's ends)")
    knots: Literal["tune", "refine"] = Field(
        "tune", description="vertices: how each knot is designed at its own load: tune (the fixed tuner) or refine "
        "(the refinement stage's trust-region SOCPs on the exact sampled loop, checked with the 12-bit converters)")
    interior: int = Field(0, ge=0, le=16, description="knots 'refine': loads per segment, equally spaced inside it, "
                          "at which each knot's refinement also holds the interpolated K(θ) stable with |S| <= "
                          "max_sensitivity (the neighbouring knots held; knots refined in load order)")
    order: Literal["ascending", "descending"] = Field(
        "ascending", description="vertices: the order in which the knots are designed, by load")
    continuation: bool = Field(False, description="knots 'refine': start each knot from the knot designed just before "
                               "it where that start is stable there (a continuation in the load)")
    max_iter: int = Field(20, ge=1, description="optimizer iterations of the joint tuning (vertices: per knot; "
                          "refine: steps of the first round)")
    max_sensitivity: PositiveFloat = Field(2.5, description="input-sensitivity peak bound at every load")
    certify_grid: int = Field(41, ge=2, description="initial points of the stability certificate")
    check_points: int = Field(201, ge=2, description="points of the certificate's independent check")
    certify_depth: int = Field(12, ge=0, le=24, description="bisections of a cell the certificate does not cover")

    @model_validator(mode="after")
    def _knots_need_vertices(self) -> "ScheduleConfig":
        if self.knots == "refine" and self.form != "vertices":
            raise ValueError(f"schedule.knots 'refine' designs the knots of the vertex form: it needs form 'vertices', "
                             f"got form {self.form!r}")
        if self.continuation and self.knots != "refine":
            raise ValueError(f"schedule.continuation starts each knot's refinement from its neighbour: it needs knots "
                             f"'refine', got knots {self.knots!r}")
        if self.interior and self.knots != "refine":
            raise ValueError(f"schedule.interior = {self.interior} holds interior loads in the refinement of the knots: "
                             f"it needs knots 'refine', got knots {self.knots!r}")
        return self


class SweepAxis(_Strict):
    """One swept quantity: ``objectives[<name>].weight`` or ``.bound``, over values."""

    target: str = Field(..., description="'<objective name>.weight' or '<objective name>.bound'")
    values: list[float] = Field(..., min_length=1)

    @field_validator("target")
    @classmethod
    def _target_form(cls, v: str) -> str:
        if v.count(".") != 1 or v.split(".")[1] not in ("weight", "bound"):
            raise ValueError(f"target must be '<objective name>.weight' or '<objective name>.bound', got {v!r}")
        return v


class SweepConfig(_Strict):
    axes: list[SweepAxis] = Field(..., min_length=1)
    mode: Literal["grid", "zip"] = "grid"
    front: list[str] = Field(
        default_factory=list, description="objective names spanning the Pareto front (minimized)"
    )


class DesignConfig(_Strict):
    """A complete design problem."""

    name: str = Field(..., min_length=1, description="result name: one folder name (letters, digits, . _ -)")
    description: str = ""
    truck: TruckConfig = TruckConfig()
    speed: float = Field(25.0, gt=0.0, le=60.0, description="forward speed, m/s")
    road: RoadConfig = RoadConfig()
    pulse_model: PulseModelConfig = PulseModelConfig()
    noise: NoiseConfig = NoiseConfig()
    weights: WeightsConfig = WeightsConfig()
    design: DesignSection = DesignSection()
    objectives: list[ObjectiveConfig] = Field(..., min_length=1)
    solver: SolverConfig = SolverConfig()
    reduction: ReductionConfig = ReductionConfig()
    discretization: DiscretizationConfig = DiscretizationConfig()
    evaluation: EvaluationConfig = EvaluationConfig()
    sweep: SweepConfig | None = None
    schedule: ScheduleConfig | None = None
    output: str | None = Field(None, description="output folder (default results/runs/<name>)")
    rng: int = Field(0, ge=0, description="seed of every random draw")

    @field_validator("name")
    @classmethod
    def _safe_name(cls, v: str) -> str:
        from synth.results import check_name

        try:
            return check_name(v)
        except ValueError as exc:  # ParameterError → the field's error with its location
            raise ValueError(str(exc).replace(f"name {v!r} is ", "", 1)) from None

    @model_validator(mode="after")
    def _objective_names(self):
        names = [o.name for o in self.objectives if o.name is not None]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"objective names must be unique, repeated: {dup}")
        if not any(o.weight for o in self.objectives if o.kind != "poles"):
            raise ValueError("at least one objective needs a positive 'weight' (something to minimize)")
        dl = self.design.delay
        if dl.model != "none" and self.discretization.delay_samples == 0 and dl.lag_samples > 1.0:
            raise ValueError(
                f"design.delay.lag_samples {dl.lag_samples:g} models a one-sample computation delay that "
                "discretization.delay_samples = 0 says is absent (rule: lag_samples <= 1 without it; 0.5 is the hold)")
        rng = self.truck.load_range
        if self.schedule is not None and rng is None:
            raise ValueError(f"a schedule needs a load range: truck.load must be [lo, hi], got {self.truck.load}")
        if rng is not None and self.schedule is None:
            raise ValueError(f"truck.load {self.truck.load} is a range: it needs a schedule section")
        if self.schedule is not None:
            out = [x for x in self.schedule.loads if not rng[0] <= x <= rng[1]]
            if out:
                raise ValueError(f"schedule.loads {out} lie outside truck.load's range {list(rng)}")
        if self.sweep is not None:
            known = set(names)
            for ax in self.sweep.axes:
                if ax.target.split(".")[0] not in known:
                    raise ValueError(
                        f"sweep target {ax.target!r} names no objective; objective names are {sorted(known)}"
                    )
        return self

    def objective_names(self) -> list[str]:
        """Name of each objective (given, or ``<kind><index>``)."""
        return [o.name or f"{o.kind}{i}" for i, o in enumerate(self.objectives)]


def _loc(err: dict) -> str:
    out = ""
    for part in err["loc"]:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "<top level>"


def _format_errors(exc: ValidationError, source: str) -> ConfigError:
    problems = []
    for err in exc.errors():
        loc = _loc(err)
        msg = err["msg"]
        if err["type"] == "extra_forbidden":
            msg = "unknown key (typo?)"
        elif err["type"] == "missing":
            msg = "required key is missing"
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, "):]
        given = err.get("input")
        if err["type"] not in ("missing",) and not isinstance(given, (dict, list)):
            msg += f" (got {given!r})"
        problems.append((loc, msg))
    lines = [f"{source}: {len(problems)} problem(s) in the configuration:"]
    lines += [f"  - {loc}: {msg}" for loc, msg in problems]
    return ConfigError("\n".join(lines), problems)


def parse_config(data: dict[str, Any], *, source: str = "<config>") -> DesignConfig:
    """Validate a mapping (as read from YAML) into a :class:`DesignConfig`.

    Raises
    ------
    ConfigError
        With every problem found, each naming its place in the file.
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: the top level must be a mapping of keys, got {type(data).__name__}")
    try:
        return DesignConfig.model_validate(data)
    except ValidationError as exc:
        raise _format_errors(exc, source) from None


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that rejects a key repeated in one mapping (YAML would keep the last silently)."""


class _DuplicateKey(Exception):
    def __init__(self, key, line: int, first: int):
        super().__init__(key, line, first)
        self.key, self.line, self.first = key, line, first


def _unique_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False):
    loader.flatten_mapping(node)
    seen: dict = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            continue  # the base constructor reports unhashable keys
        if key in seen:
            raise _DuplicateKey(key, key_node.start_mark.line + 1, seen[key] + 1)
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def load_config(path: str | Path, overrides: dict[str, Any] | None = None) -> DesignConfig:
    """Read and validate a YAML problem file.

    Parameters
    ----------
    path : str or Path
        The YAML file.
    overrides : dict, optional
        Deep-merged over the file's content before validation (used by sweeps).
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"config file {str(p)!r} does not exist (expected a YAML problem file, e.g. problems/default.yaml)")
    try:
        data = yaml.load(p.read_text(), Loader=_UniqueKeyLoader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: not valid YAML: {exc}") from None
    except _DuplicateKey as exc:
        raise ConfigError(
            f"{p}:{exc.line}: duplicate key {exc.key!r} (first given at line {exc.first}); each key may appear "
            "once in a mapping", [(f"line {exc.line}", f"duplicate key {exc.key!r}")]
        ) from None
    if overrides:
        data = deep_merge(data or {}, overrides)
    return parse_config(data or {}, source=str(p))


def deep_merge(base: dict, over: dict) -> dict:
    """Return ``base`` with ``over`` merged in recursively (``over`` wins)."""
    out = dict(base)
    for key, val in over.items():
        if isinstance(val, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], val)
        else:
            out[key] = val
    return out


def config_hash(cfg: DesignConfig) -> str:
    """SHA-256 (first 16 hex digits) of the resolved configuration.

    Computed on the canonical JSON of every field including defaults, so two
    files that resolve to the same problem have the same hash.
    """
    payload = json.dumps(cfg.model_dump(mode="json", by_alias=True), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(payload.encode()).hexdigest()[:16]
