"""The tractor-semitrailer model: M, B, K assembly and the named state space.

The 10-DOF model is docs/benchmark.md §3 (appendix of the benchmark paper): a
tractor chassis (heave + pitch) on three axles, a trailer pitching about the
kingpin, a cabin and an engine each on two mounts. Every spring/damper pair
acts on one deflection ``δ = r·q`` so ``K = Σ k r rᵀ`` and ``B = Σ b r rᵀ``.

Simplified models (derivations in ``docs/models.md``):

* ``dof=6``: cabin and engine rigidly attached to the chassis, obtained by
  the kinematic constraint ``q10 = T q6`` (``M6 = TᵀMT`` etc., exact for a
  rigid connection);
* ``dof=4``: the 6-DOF tractor with the trailer replaced by a point mass equal
  to its static kingpin load ``M_t (e − d)/e`` at the kingpin, the trailer
  axle and suspension removed;
* ``dof=2``: rear quarter car, rear axle plus the sprung mass that statically
  rests on the rear suspension.

Signal names follow ``docs/architecture.md``; reduced models keep the names of
the signals that still exist and omit the rest.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import control
import numpy as np

from synth.exceptions import ParameterError
from synth.benchmark.params import GRAVITY, TruckParameters

__all__ = [
    "DOF_NAMES",
    "INPUT_NAMES",
    "OUTPUT_NAMES",
    "SUPPORTED_DOF",
    "DEFAULT_DRIVER_X",
    "SecondOrderModel",
    "Mode",
    "second_order_model",
    "truck_model",
    "static_tire_compression",
    "static_deflections",
    "modal_analysis",
    "state_names",
]

DOF_NAMES: tuple[str, ...] = (
    "z_af", "z_ar", "z_at", "z_ch", "th_ch", "th_t", "z_cb", "th_cb", "z_m", "th_m",
)
"""Generalized coordinates of the 10-DOF model (Table 8 order)."""

INPUT_NAMES: tuple[str, ...] = ("w_front", "w_rear", "w_trailer", "u")
"""Inputs of :func:`truck_model` (10 DOF), in order."""

OUTPUT_NAMES: tuple[str, ...] = (
    # performance z1..z9 (Table 8)
    "acc_cabin", "acc_cabin_pitch", "acc_trailer_pitch",
    "defl_susp_front", "defl_susp_rear", "defl_susp_trailer",
    "defl_tire_front", "defl_tire_rear", "defl_tire_trailer",
    # measurements y1..y4
    "y_defl_front", "y_defl_rear", "y_acc_front", "y_acc_rear",
    # extras
    "rate_susp_rear", "defl_cabin_front", "defl_cabin_rear",
    "force_tire_front", "force_tire_rear", "force_tire_trailer",
    "acc_driver", "acc_trailer", "acc_trailer_x", "force_actuator",
)
"""Outputs of :func:`truck_model` (10 DOF), in order (``docs/architecture.md``)."""

SUPPORTED_DOF: tuple[int, ...] = (10, 6, 4, 2)

DEFAULT_DRIVER_X: float = -0.5
"""Driver position: 0.5 m ahead of the cabin COM (x rearward positive), m.

The paper gives no seat position; 0.5 m ahead of the cabin COM puts the seat
between the cabin COM and the front cabin mount (0.7 m ahead), which is where
a day-cabin driver sits above the front axle region.
"""

_WHEELS = ("front", "rear", "trailer")
_SUSPENSION_ELEMENTS = {
    "susp_front": ("k_sf", "b_sf"),
    "susp_rear": ("k_sr", "b_sr"),
    "susp_trailer": ("k_st", "b_st"),
    "cabin_front": ("k_cf", "b_cf"),
    "cabin_rear": ("k_cr", "b_cr"),
    "engine_front": ("k_mf", "b_mf"),
    "engine_rear": ("k_mr", "b_mr"),
}
_TIRE_STIFFNESS = {"tire_front": "k_tf", "tire_rear": "k_tr", "tire_trailer": "k_tt"}
_TIRE_AXLE = {"tire_front": "z_af", "tire_rear": "z_ar", "tire_trailer": "z_at"}


def state_names(dof_names: tuple[str, ...]) -> list[str]:
    """State names ``q_<dof>`` then ``qd_<dof>`` for ``x = [q; q']``."""
    return [f"q_{n}" for n in dof_names] + [f"qd_{n}" for n in dof_names]


def _frozen(mapping: Mapping[str, object]) -> Mapping[str, object]:
    return MappingProxyType(dict(mapping))


@dataclass(frozen=True)
class SecondOrderModel:
    """``M q'' + B q' + K q = B_u u + B_w w`` with named DOFs and elements.

    Attributes
    ----------
    M, B, K : ndarray, shape (n, n)
        Mass, damping and stiffness matrices (symmetric).
    B_u : ndarray, shape (n, 1)
        Actuator distribution (the rear suspension deflection vector).
    B_w : ndarray, shape (n, 3)
        Road distribution for ``w = (w_front, w_rear, w_trailer)``; columns of
        wheels a reduced model does not have are zero.
    dof_names : tuple of str
        Names of the generalized coordinates.
    deflections : Mapping[str, ndarray]
        Deflection vector ``r`` (shape (n,)) of every element, keyed
        ``susp_front``, ``susp_rear``, ``susp_trailer``, ``cabin_front``,
        ``cabin_rear``, ``engine_front``, ``engine_rear``, ``tire_front``,
        ``tire_rear``, ``tire_trailer`` (those that exist). Element deflection
        is ``r·q``; a tire's is ``r·q − w_wheel``. Positive = extension.
    elements : Mapping[str, tuple[float, float]]
        ``(stiffness, damping)`` of each element (tires: damping 0).
    kinematics : Mapping[str, ndarray]
        Row vectors ``c`` (shape (n,)) of the motions whose accelerations are
        outputs, ``c·q''``: ``cabin``, ``cabin_pitch``, ``trailer_pitch``,
        ``axle_front``, ``axle_rear``, ``driver``, ``trailer``, ``trailer_x``.
    road_inputs : tuple of str
        The road inputs that act on this model (subset of ``w_front``,
        ``w_rear``, ``w_trailer``).
    active : bool
        True if the rear damper is removed (``b_sr = 0``, actuator plant).
    """

    M: np.ndarray
    B: np.ndarray
    K: np.ndarray
    B_u: np.ndarray
    B_w: np.ndarray
    dof_names: tuple[str, ...]
    deflections: Mapping[str, np.ndarray] = field(repr=False)
    elements: Mapping[str, tuple[float, float]] = field(repr=False)
    kinematics: Mapping[str, np.ndarray] = field(repr=False)
    road_inputs: tuple[str, ...] = ("w_front", "w_rear", "w_trailer")
    active: bool = True

    def __post_init__(self) -> None:
        for name in ("M", "B", "K", "B_u", "B_w"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        for attr in ("deflections", "kinematics"):
            vecs = {}
            for key, vec in getattr(self, attr).items():
                arr = np.array(vec, dtype=float)
                arr.setflags(write=False)
                vecs[key] = arr
            object.__setattr__(self, attr, _frozen(vecs))
        object.__setattr__(self, "elements", _frozen(self.elements))

    @property
    def n(self) -> int:
        """Number of degrees of freedom."""
        return len(self.dof_names)

    @property
    def heave(self) -> np.ndarray:
        """Rigid unit heave: 1 on every ``z_*`` coordinate, 0 on rotations."""
        return np.array([1.0 if d.startswith("z_") else 0.0 for d in self.dof_names])

    def total_mass(self) -> float:
        """Translational mass ``hᵀ M h`` for the rigid heave ``h`` (kg)."""
        h = self.heave
        return float(h @ self.M @ h)

    def index(self, dof: str) -> int:
        """Position of a DOF name."""
        return self.dof_names.index(dof)


@dataclass(frozen=True)
class Mode:
    """One mode of the truck (eigenvalue of the state matrix).

    Attributes
    ----------
    freq_hz : float
        Undamped natural frequency ``|λ| / 2π`` (Hz).
    damping : float
        Damping ratio ``−Re λ / |λ|`` (1 for a real, overdamped pole).
    dominant_dof : str
        DOF with the largest share of the mode's kinetic energy.
    eigenvalue : complex
        The eigenvalue (the one with non-negative imaginary part of a pair).
    energy_share : tuple of float
        Kinetic-energy share of every DOF (sums to 1), in ``dof_names`` order.
    """

    freq_hz: float
    damping: float
    dominant_dof: str
    eigenvalue: complex
    energy_share: tuple[float, ...]


# --------------------------------------------------------------------------- 10 DOF
def _index(name: str) -> int:
    return DOF_NAMES.index(name)


def _unit(*terms: tuple[str, float]) -> np.ndarray:
    v = np.zeros(len(DOF_NAMES))
    for name, coef in terms:
        v[_index(name)] += coef
    return v


def _mass_matrix_10(p: TruckParameters, *, M_t: float, J_t: float, d: float, f: float) -> np.ndarray:
    """docs/benchmark.md §3 mass matrix, trailer data passed explicitly (used for 4 DOF)."""
    M = np.diag([p.m_af, p.m_ar, p.m_at, 0.0, 0.0, 0.0, p.M_cb, p.J_cb, p.M_m, p.J_m])
    c, g = p.c, p.g
    block = np.array([
        [p.M_ch + M_t, M_t * c, M_t * d],
        [M_t * c, p.J_ch + M_t * (c**2 + g**2), M_t * (c * d + g * f)],
        [M_t * d, M_t * (c * d + g * f), J_t + M_t * (d**2 + f**2)],
    ])
    M[3:6, 3:6] = block
    return M


def _deflections_10(p: TruckParameters) -> dict[str, np.ndarray]:
    a, b, c, e, h, i, j, k, l, m, n, o = (p.a, p.b, p.c, p.e, p.h, p.i, p.j, p.k, p.l, p.m, p.n, p.o)
    return {
        "susp_front": _unit(("z_ch", 1), ("th_ch", -a), ("z_af", -1)),
        "susp_rear": _unit(("z_ch", 1), ("th_ch", b), ("z_ar", -1)),
        "susp_trailer": _unit(("z_ch", 1), ("th_ch", c), ("th_t", e), ("z_at", -1)),
        "cabin_front": _unit(("z_cb", 1), ("th_cb", -l), ("z_ch", -1), ("th_ch", h)),
        "cabin_rear": _unit(("z_cb", 1), ("th_cb", m), ("z_ch", -1), ("th_ch", i)),
        "engine_front": _unit(("z_m", 1), ("th_m", -n), ("z_ch", -1), ("th_ch", j)),
        "engine_rear": _unit(("z_m", 1), ("th_m", o), ("z_ch", -1), ("th_ch", k)),
        "tire_front": _unit(("z_af", 1)),
        "tire_rear": _unit(("z_ar", 1)),
        "tire_trailer": _unit(("z_at", 1)),
    }


def _kinematics_10(p: TruckParameters, driver_x: float) -> dict[str, np.ndarray]:
    return {
        "cabin": _unit(("z_cb", 1)),
        "cabin_pitch": _unit(("th_cb", 1)),
        "trailer_pitch": _unit(("th_t", 1)),
        "axle_front": _unit(("z_af", 1)),
        "axle_rear": _unit(("z_ar", 1)),
        "driver": _unit(("z_cb", 1), ("th_cb", driver_x)),
        # trailer COM: vertical z_ch + c th_ch + d th_t, horizontal -(g th_ch + f th_t)
        "trailer": _unit(("z_ch", 1), ("th_ch", p.c), ("th_t", p.d)),
        "trailer_x": _unit(("th_ch", -p.g), ("th_t", -p.f)),
    }


def _elements(p: TruckParameters, active: bool) -> dict[str, tuple[float, float]]:
    out: dict[str, tuple[float, float]] = {}
    for name, (ks, bs) in _SUSPENSION_ELEMENTS.items():
        damping = getattr(p, bs)
        if active and name == "susp_rear":
            damping = 0.0
        out[name] = (getattr(p, ks), damping)
    for name, ks in _TIRE_STIFFNESS.items():
        out[name] = (getattr(p, ks), 0.0)
    return out


def _assemble(
    M: np.ndarray,
    deflections: dict[str, np.ndarray],
    elements: dict[str, tuple[float, float]],
    kinematics: dict[str, np.ndarray],
    dof_names: tuple[str, ...],
    road_inputs: tuple[str, ...],
    active: bool,
) -> SecondOrderModel:
    n = len(dof_names)
    K = np.zeros((n, n))
    B = np.zeros((n, n))
    for name, r in deflections.items():
        k, b = elements[name]
        K += k * np.outer(r, r)
        B += b * np.outer(r, r)
    B_u = deflections["susp_rear"].reshape(n, 1).copy()
    B_w = np.zeros((n, 3))
    for col, wheel in enumerate(_WHEELS):
        tire = f"tire_{wheel}"
        if tire in deflections:
            # tire force k_t (w - r.q): generalized force k_t r w
            B_w[:, col] = elements[tire][0] * deflections[tire]
    return SecondOrderModel(
        M=M, B=B, K=K, B_u=B_u, B_w=B_w, dof_names=dof_names,
        deflections=deflections, elements=elements, kinematics=kinematics,
        road_inputs=road_inputs, active=active,
    )


def _project(
    T: np.ndarray,
    M_full: np.ndarray,
    deflections: dict[str, np.ndarray],
    kinematics: dict[str, np.ndarray],
    keep_elements: set[str],
    keep_kinematics: set[str],
) -> tuple[np.ndarray, dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Kinematic constraint ``q_full = T q_red`` applied to mass, elements, outputs."""
    M = T.T @ M_full @ T
    defl = {name: r @ T for name, r in deflections.items() if name in keep_elements}
    kin = {name: c @ T for name, c in kinematics.items() if name in keep_kinematics}
    return 0.5 * (M + M.T), defl, kin


def _rigid_cabin_engine(p: TruckParameters, red_dofs: tuple[str, ...]) -> np.ndarray:
    """``T`` mapping ``red_dofs`` (a subset of the 10) to the 10 DOFs with rigid cabin/engine.

    Cabin COM ``h − l`` and engine COM ``j − n`` ahead of COM_ch (docs/benchmark.md §2);
    DOFs of the 10 not in ``red_dofs`` (and not cabin/engine) are held at zero.
    """
    T = np.zeros((len(DOF_NAMES), len(red_dofs)))
    for col, name in enumerate(red_dofs):
        T[_index(name), col] = 1.0
    zc, tc = red_dofs.index("z_ch"), red_dofs.index("th_ch")
    x_cb, x_m = p.h - p.l, p.j - p.n  # ahead of COM_ch -> offset -x
    T[_index("z_cb"), zc], T[_index("z_cb"), tc] = 1.0, -x_cb
    T[_index("th_cb"), tc] = 1.0
    T[_index("z_m"), zc], T[_index("z_m"), tc] = 1.0, -x_m
    T[_index("th_m"), tc] = 1.0
    return T


def kingpin_mass(params: TruckParameters) -> float:
    """Static trailer load on the kingpin as a mass, ``M_t (e − d) / e`` (kg).

    Moment balance of the trailer about its axle (the trailer suspension acts
    ``e`` behind the kingpin, the trailer COM is ``d`` behind it).
    """
    return params.M_t * (params.e - params.d) / params.e


def rear_sprung_mass(params: TruckParameters) -> float:
    """Mass statically carried by the rear suspension (kg), for the 2-DOF model.

    Static rear suspension force of the 4-DOF (equal to the 10-DOF one: the
    tractor on two axles is statically determinate) divided by g.
    """
    model4 = second_order_model(params, active=False, dof=4)
    static = static_deflections(model4)
    return float(-model4.elements["susp_rear"][0] * static["susp_rear"] / GRAVITY)


def second_order_model(params: TruckParameters, *, active: bool = True, dof: int = 10) -> SecondOrderModel:
    """Assemble ``M q'' + B q' + K q = B_u u + B_w w``.

    Parameters
    ----------
    params : TruckParameters
        Table 9 parameters.
    active : bool, default True
        True: the actuator replaces the rear damper (``b_sr = 0``). False: the
        passive truck with ``b_sr`` from `params`; ``B_u`` is kept so a force
        can still be added.
    dof : {10, 6, 4, 2}
        Model size (see the module docstring and ``docs/models.md``).

    Returns
    -------
    SecondOrderModel

    Raises
    ------
    ParameterError
        If `dof` is not one of 10, 6, 4, 2 or `params` is not a TruckParameters.
    """
    if not isinstance(params, TruckParameters):
        raise ParameterError(f"params must be a TruckParameters, got {type(params).__name__}")
    if dof not in SUPPORTED_DOF:
        raise ParameterError(f"dof must be one of {SUPPORTED_DOF}, got {dof!r}")
    return _second_order_model(params, bool(active), int(dof), DEFAULT_DRIVER_X)


def _second_order_model(p: TruckParameters, active: bool, dof: int, driver_x: float) -> SecondOrderModel:
    elements = _elements(p, active)
    defl10 = _deflections_10(p)
    kin10 = _kinematics_10(p, driver_x)
    if dof == 10:
        M = _mass_matrix_10(p, M_t=p.M_t, J_t=p.J_t, d=p.d, f=p.f)
        return _assemble(M, defl10, elements, kin10, DOF_NAMES, ("w_front", "w_rear", "w_trailer"), active)
    if dof == 6:
        red = DOF_NAMES[:6]
        T = _rigid_cabin_engine(p, red)
        M10 = _mass_matrix_10(p, M_t=p.M_t, J_t=p.J_t, d=p.d, f=p.f)
        keep = {"susp_front", "susp_rear", "susp_trailer", "tire_front", "tire_rear", "tire_trailer"}
        M, defl, kin = _project(T, M10, defl10, kin10, keep, set(kin10))
        return _assemble(M, defl, {k: elements[k] for k in defl}, kin, red,
                         ("w_front", "w_rear", "w_trailer"), active)
    if dof == 4:
        red = ("z_af", "z_ar", "z_ch", "th_ch")
        T = _rigid_cabin_engine(p, red)
        # trailer -> point mass at the kingpin (c behind, g above COM_ch); J_t
        # does not enter because th_t is held at zero by T
        M10 = _mass_matrix_10(p, M_t=kingpin_mass(p), J_t=0.0, d=0.0, f=0.0)
        keep = {"susp_front", "susp_rear", "tire_front", "tire_rear"}
        keep_kin = {"cabin", "cabin_pitch", "axle_front", "axle_rear", "driver"}
        M, defl, kin = _project(T, M10, defl10, kin10, keep, keep_kin)
        return _assemble(M, defl, {k: elements[k] for k in defl}, kin, red, ("w_front", "w_rear"), active)
    # dof == 2: rear quarter car, coordinates (z_ar, z_s)
    red = ("z_ar", "z_s")
    m_s = rear_sprung_mass(p)
    M = np.diag([p.m_ar, m_s])
    defl = {"susp_rear": np.array([-1.0, 1.0]), "tire_rear": np.array([1.0, 0.0])}
    kin = {"axle_rear": np.array([1.0, 0.0])}
    return _assemble(M, defl, {k: elements[k] for k in defl}, kin, red, ("w_rear",), active)


# --------------------------------------------------------------------------- state space
def _output_rows(model: SecondOrderModel) -> list[tuple[str, str, object]]:
    """(output name, kind, data) for the outputs that exist, in OUTPUT_NAMES order."""
    d, kin = model.deflections, model.kinematics
    spec: dict[str, tuple[str, object]] = {
        "acc_cabin": ("acc", "cabin"),
        "acc_cabin_pitch": ("acc", "cabin_pitch"),
        "acc_trailer_pitch": ("acc", "trailer_pitch"),
        "defl_susp_front": ("defl", "susp_front"),
        "defl_susp_rear": ("defl", "susp_rear"),
        "defl_susp_trailer": ("defl", "susp_trailer"),
        "defl_tire_front": ("tire", "front"),
        "defl_tire_rear": ("tire", "rear"),
        "defl_tire_trailer": ("tire", "trailer"),
        "y_defl_front": ("defl", "susp_front"),
        "y_defl_rear": ("defl", "susp_rear"),
        "y_acc_front": ("acc", "axle_front"),
        "y_acc_rear": ("acc", "axle_rear"),
        "rate_susp_rear": ("rate", "susp_rear"),
        "defl_cabin_front": ("defl", "cabin_front"),
        "defl_cabin_rear": ("defl", "cabin_rear"),
        "force_tire_front": ("force", "front"),
        "force_tire_rear": ("force", "rear"),
        "force_tire_trailer": ("force", "trailer"),
        "acc_driver": ("acc", "driver"),
        "acc_trailer": ("acc", "trailer"),
        "acc_trailer_x": ("acc", "trailer_x"),
        "force_actuator": ("u", None),
    }
    rows = []
    for name in OUTPUT_NAMES:
        kind, key = spec[name]
        if kind == "acc" and key not in kin:
            continue
        if kind in ("defl", "rate") and key not in d:
            continue
        if kind in ("tire", "force") and f"tire_{key}" not in d:
            continue
        rows.append((name, kind, key))
    return rows


def truck_model(
    params: TruckParameters,
    *,
    active: bool = True,
    dof: int = 10,
    driver_x: float = DEFAULT_DRIVER_X,
) -> control.StateSpace:
    """The truck as a ``control.StateSpace`` with named signals.

    ``x = [q; q']``, ``x' = A x + B [w; u]``, outputs as in
    ``docs/architecture.md``. Accelerations come from
    ``q'' = M⁻¹(B_u u + B_w w − K q − B q')`` and therefore have direct
    feedthrough from ``u`` and ``w``.

    Parameters
    ----------
    params : TruckParameters
        Table 9 parameters.
    active : bool, default True
        True: ``b_sr = 0`` (the actuator replaces the rear damper). False: the
        passive truck with ``b_sr`` from `params`, ``u`` still an input.
    dof : {10, 6, 4, 2}
        Model size. Signals that exist keep their names, the others are absent
        (e.g. the 4-DOF has no ``w_trailer`` and no trailer outputs).
    driver_x : float, default -0.5
        Driver seat position relative to the cabin COM, rearward positive (m);
        the output ``acc_driver`` is ``z_cb'' + driver_x th_cb''``. In the 6/4-DOF
        models the cabin is rigid on the chassis and the point moves with it.

    Returns
    -------
    control.StateSpace
        Inputs ``w_front, w_rear, w_trailer, u`` (those that exist), outputs
        :data:`OUTPUT_NAMES` (those that exist), states ``q_<dof>, qd_<dof>``.

    Raises
    ------
    ParameterError
        For an unsupported `dof` or a non-finite `driver_x`.
    """
    if not np.isfinite(driver_x):
        raise ParameterError(f"driver_x must be finite, got {driver_x}")
    if not isinstance(params, TruckParameters):
        raise ParameterError(f"params must be a TruckParameters, got {type(params).__name__}")
    if dof not in SUPPORTED_DOF:
        raise ParameterError(f"dof must be one of {SUPPORTED_DOF}, got {dof!r}")
    model = _second_order_model(params, bool(active), int(dof), float(driver_x))
    return state_space(model)


def state_space(model: SecondOrderModel) -> control.StateSpace:
    """Named state space of a :class:`SecondOrderModel` (see :func:`truck_model`)."""
    n = model.n
    Minv = np.linalg.inv(model.M)
    A21, A22 = -Minv @ model.K, -Minv @ model.B
    A = np.block([[np.zeros((n, n)), np.eye(n)], [A21, A22]])
    wcols = [_WHEELS.index(w.removeprefix("w_")) for w in model.road_inputs]
    Bin = np.hstack([model.B_w[:, wcols], model.B_u])  # (n, nw+1)
    Bss = np.vstack([np.zeros((n, Bin.shape[1])), Minv @ Bin])
    inputs = [*model.road_inputs, "u"]
    nw = len(wcols)

    C_rows, D_rows, names = [], [], []
    for name, kind, key in _output_rows(model):
        c = np.zeros(2 * n)
        dd = np.zeros(nw + 1)
        if kind == "acc":
            row = model.kinematics[key]
            c = np.concatenate([row @ A21, row @ A22])
            dd = row @ Minv @ Bin
        elif kind == "defl":
            c[:n] = model.deflections[key]
        elif kind == "rate":
            c[n:] = model.deflections[key]
        elif kind in ("tire", "force"):
            c[:n] = model.deflections[f"tire_{key}"]
            dd[inputs.index(f"w_{key}")] = -1.0
            if kind == "force":  # dynamic tire force, compression positive
                kt = model.elements[f"tire_{key}"][0]
                c, dd = -kt * c, -kt * dd
        elif kind == "u":
            dd[-1] = 1.0
        C_rows.append(c)
        D_rows.append(dd)
        names.append(name)
    return control.ss(
        A, Bss, np.array(C_rows), np.array(D_rows),
        inputs=inputs, outputs=names, states=state_names(model.dof_names),
        name=f"truck{model.n}{'_active' if model.active else '_passive'}",
    )


# --------------------------------------------------------------------------- statics, modes
def static_deflections(model: SecondOrderModel) -> dict[str, float]:
    """Static element deflections under gravity (m, extension positive).

    Solves ``K q_s = −g M h`` (h: rigid unit heave; the generalized gravity
    force of each body is its weight times the Jacobian of its COM height,
    which is exactly ``M h``) and returns ``r·q_s`` for every element; tire
    values are negative (compressed).
    """
    q_s = np.linalg.solve(model.K, -GRAVITY * (model.M @ model.heave))
    return {name: float(r @ q_s) for name, r in model.deflections.items()}


def static_tire_compression(params: TruckParameters) -> np.ndarray:
    """Static compression of the front, rear and trailer tires (m, positive).

    From the 10-DOF model under gravity (docs/benchmark.md §3): loaded truck
    0.0353 / 0.0229 / 0.0204 m (Table 6 prints the rounded 0.034 / 0.024 / 0.020).
    """
    static = static_deflections(second_order_model(params, active=False, dof=10))
    return -np.array([static[f"tire_{w}"] for w in _WHEELS])


def modal_analysis(params: TruckParameters, *, active: bool = True, dof: int = 10) -> list[Mode]:
    """Natural frequencies, damping ratios and dominant DOF of every mode.

    Parameters
    ----------
    params : TruckParameters
    active : bool, default True
        ``b_sr = 0`` (True) or the passive truck (False).
    dof : {10, 6, 4, 2}

    Returns
    -------
    list of Mode
        One entry per complex pair (the eigenvalue with positive imaginary
        part) and per real eigenvalue, sorted by ``freq_hz``. The dominant DOF
        has the largest share of the modal kinetic energy
        ``Re(conj(φ_i) (M φ)_i)``, φ the displacement part of the eigenvector.
    """
    model = second_order_model(params, active=active, dof=dof)
    sys = state_space(model)
    lam, vec = np.linalg.eig(sys.A)
    n = model.n
    modes: list[Mode] = []
    for idx in np.argsort(np.abs(lam)):
        ev = lam[idx]
        if ev.imag < 0:
            continue
        phi = vec[:n, idx]
        share = np.real(np.conj(phi) * (model.M @ phi))
        share = np.clip(share, 0.0, None)
        share = share / share.sum() if share.sum() > 0 else np.full(n, 1.0 / n)
        mag = abs(ev)
        modes.append(Mode(
            freq_hz=float(mag / (2 * np.pi)),
            damping=float(-ev.real / mag) if mag > 0 else 1.0,
            dominant_dof=model.dof_names[int(np.argmax(share))],
            eigenvalue=complex(ev),
            energy_share=tuple(float(s) for s in share),
        ))
    modes.sort(key=lambda md: md.freq_hz)
    return modes
