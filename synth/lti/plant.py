"""Generalized plant: a state-space system partitioned into w, u, z, y by signal names.

The partition is the one of the standard problem of robust control::

    ẋ = A x + B1 w + B2 u
    z = C1 x + D11 w + D12 u
    y = C2 x + D21 w + D22 u

with exogenous inputs ``w``, control inputs ``u``, performance outputs ``z`` and
measurements ``y``.  The feedback convention is ``u = K y`` (as python-control's
``StateSpace.lft``, no sign flip).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from synth.exceptions import DimensionError, ParameterError, SignalError

__all__ = [
    "ssdata", "GeneralizedPlant", "resolve_signals", "close_loop"]

Selection = str | int | Sequence[str | int] | None


def ssdata(sys: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The matrices ``(A, B, C, D)`` of a state-space system as float arrays (the one way synth reads them).

    Parameters
    ----------
    sys : control.StateSpace
        Any state-space system (continuous or discrete; the sample time is not returned).

    Returns
    -------
    tuple of numpy.ndarray
        ``A (n, n)``, ``B (n, m)``, ``C (p, n)``, ``D (p, m)``, dtype float (views where possible: do not
        modify them in place).

    Raises
    ------
    ParameterError
        If `sys` is not a ``control.StateSpace``.
    """
    if not isinstance(sys, control.StateSpace):
        raise ParameterError(f"sys must be a control.StateSpace, got {type(sys).__name__}")
    return tuple(np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))  # type: ignore[return-value]


def close_loop(P: control.StateSpace, K: control.StateSpace, y: Selection) -> control.StateSpace:
    """Continuous closed loop of ``P`` (inputs ``[w..., u]``, one control input last) with ``u = K y``, ``y = P[y]``.

    Positive feedback, as :meth:`control.StateSpace.lft`; written out because the loop is scalar and
    python-control's rank test of the well-posedness matrix fails for the large gains of physical
    units (N per m).  Outputs: all outputs of ``P``; inputs: the inputs ``w`` (all but the last).

    Parameters
    ----------
    P : control.StateSpace
        Continuous plant, inputs ``[w..., u]`` with a scalar ``u`` last.
    K : control.StateSpace
        Continuous controller from the outputs ``iy`` of ``P`` (in that order) to ``u``.
    y : str, int or sequence of str/int
        The measured outputs of ``P``, by name (``P.output_labels``) or index, in the controller's input order.

    Returns
    -------
    control.StateSpace
        The closed loop from ``w`` to every output of ``P``, named as ``P``'s signals.

    Raises
    ------
    ParameterError
        If the loop is not well posed (``1 - D_K D_yu`` is zero).
    SignalError
        If a measured output is not an output of ``P``.
    """
    iy = list(resolve_signals(y, list(P.output_labels), "y"))
    A, B, C, D = ssdata(P)
    Ak, Bk, Ck, Dk = ssdata(K)
    nw = B.shape[1] - 1
    Bw, bu = B[:, :nw], B[:, nw:]
    Cy, Dyw, dyu = C[iy], D[iy, :nw], D[iy, nw:]
    den = 1.0 - float((Dk @ dyu)[0, 0])
    if abs(den) < 1e-9:
        raise ParameterError(f"closed loop is not well posed: 1 - D_K D_yu = {den:.3g} (must be nonzero)")
    # u = Fx x + Fc xc + Fw w
    Fx, Fc, Fw = Dk @ Cy / den, Ck / den, Dk @ Dyw / den
    # y = Cy x + Dyw w + dyu u
    Yx, Yc, Yw = Cy + dyu @ Fx, dyu @ Fc, Dyw + dyu @ Fw
    Acl = np.block([[A + bu @ Fx, bu @ Fc], [Bk @ Yx, Ak + Bk @ Yc]])
    Bcl = np.vstack([Bw + bu @ Fw, Bk @ Yw])
    Du = D[:, nw:]
    Ccl = np.hstack([C + Du @ Fx, Du @ Fc])
    Dcl = D[:, :nw] + Du @ Fw
    return control.ss(Acl, Bcl, Ccl, Dcl, inputs=list(P.input_labels)[:nw], outputs=list(P.output_labels))


def resolve_signals(selection: Selection, names: Sequence[str], kind: str) -> tuple[int, ...]:
    """Turn a selection of signals (names or indices) into a tuple of indices.

    Parameters
    ----------
    selection : str, int, sequence of str/int, or None
        Signal names or indices into ``names``; ``None`` selects all.
    names : sequence of str
        The available signal names, in order.
    kind : str
        Group name used in error messages (``"w"``, ``"z"``, ...).

    Returns
    -------
    tuple of int
        Indices, in the order given, without duplicates.

    Raises
    ------
    SignalError
        For an unknown name, an index out of range, a duplicate or an empty selection.
    """
    names = tuple(names)
    if selection is None:
        return tuple(range(len(names)))
    if isinstance(selection, (str, int, np.integer)):
        selection = [selection]
    out: list[int] = []
    for item in selection:
        if isinstance(item, (int, np.integer)) and not isinstance(item, bool):
            if not 0 <= int(item) < len(names):
                raise SignalError(
                    f"{kind} index {int(item)} is out of range: {kind} has {len(names)} signals {list(names)}"
                )
            idx = int(item)
        elif isinstance(item, str):
            if item not in names:
                raise SignalError(f"unknown {kind} signal {item!r}; available {kind} signals: {list(names)}")
            idx = names.index(item)
        else:
            raise SignalError(f"{kind} selection entries must be names or indices, got {item!r}")
        if idx in out:
            raise SignalError(f"{kind} signal {names[idx]!r} is selected twice")
        out.append(idx)
    if not out:
        raise SignalError(f"the {kind} selection is empty; select at least one {kind} signal or pass None for all")
    return tuple(out)


def _as_2d(name: str, value: Any) -> np.ndarray:
    arr = np.atleast_2d(np.asarray(value, dtype=float))
    if arr.ndim != 2:
        raise DimensionError(f"{name} must be a 2-D matrix, got an array of shape {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise DimensionError(f"{name} must be finite, got non-finite entries")
    return arr


def _default_names(prefix: str, n: int) -> tuple[str, ...]:
    return tuple(f"{prefix}[{i}]" for i in range(n))


@dataclass(frozen=True, eq=False)
class GeneralizedPlant:
    """A continuous-time generalized plant with named w, u, z, y signals.

    Build it with :meth:`from_matrices` or :meth:`from_system`; the fields are the
    named state space ``sys`` whose inputs are ``w + u`` and outputs ``z + y``.

    Attributes
    ----------
    sys : control.StateSpace
        Inputs ordered ``(*w, *u)``, outputs ``(*z, *y)``, with those labels.
    w, u, z, y : tuple of str
        Signal names of each group.
    """

    sys: control.StateSpace
    w: tuple[str, ...]
    u: tuple[str, ...]
    z: tuple[str, ...]
    y: tuple[str, ...]

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_matrices(
        cls,
        A: Any,
        B1: Any,
        B2: Any,
        C1: Any,
        C2: Any,
        D11: Any = None,
        D12: Any = None,
        D21: Any = None,
        D22: Any = None,
        *,
        w: Sequence[str] | None = None,
        u: Sequence[str] | None = None,
        z: Sequence[str] | None = None,
        y: Sequence[str] | None = None,
        states: Sequence[str] | None = None,
    ) -> GeneralizedPlant:
        """Build a plant from its nine matrices (missing D blocks are zero).

        Parameters
        ----------
        A, B1, B2, C1, C2, D11, D12, D21, D22 : array_like
            The blocks of the standard partition; ``D..=None`` means zero.
        w, u, z, y : sequence of str, optional
            Signal names; defaults ``w[0], w[1], ...`` etc.
        states : sequence of str, optional
            State names.

        Returns
        -------
        GeneralizedPlant

        Raises
        ------
        DimensionError
            If the block shapes are inconsistent (the message names the block).
        """
        A = _as_2d("A", A)
        nx = A.shape[0]
        if A.shape != (nx, nx):
            raise DimensionError(f"A must be square, got shape {A.shape}")
        B1 = _as_2d("B1", B1) if np.size(B1) else np.zeros((nx, 0))
        B2 = _as_2d("B2", B2) if np.size(B2) else np.zeros((nx, 0))
        for name, M in (("B1", B1), ("B2", B2)):
            if M.shape[0] != nx:
                raise DimensionError(f"{name} must have {nx} rows (the number of states), got shape {M.shape}")
        nw, nu = B1.shape[1], B2.shape[1]
        C1 = _as_2d("C1", C1)
        C2 = _as_2d("C2", C2)
        for name, M in (("C1", C1), ("C2", C2)):
            if M.shape[1] != nx:
                raise DimensionError(f"{name} must have {nx} columns (the number of states), got shape {M.shape}")
        nz, ny = C1.shape[0], C2.shape[0]
        blocks = {}
        for name, val, shape in (
            ("D11", D11, (nz, nw)),
            ("D12", D12, (nz, nu)),
            ("D21", D21, (ny, nw)),
            ("D22", D22, (ny, nu)),
        ):
            M = np.zeros(shape) if val is None else _as_2d(name, val)
            if M.size == 0 and 0 in shape:
                M = np.zeros(shape)
            if M.shape != shape:
                raise DimensionError(f"{name} must have shape {shape} (from A, B1, B2, C1, C2), got {M.shape}")
            blocks[name] = M
        if nu == 0 or ny == 0:
            raise DimensionError(f"a generalized plant needs at least one u and one y, got nu={nu}, ny={ny}")
        names = {
            "w": tuple(w) if w is not None else _default_names("w", nw),
            "u": tuple(u) if u is not None else _default_names("u", nu),
            "z": tuple(z) if z is not None else _default_names("z", nz),
            "y": tuple(y) if y is not None else _default_names("y", ny),
        }
        for key, n in (("w", nw), ("u", nu), ("z", nz), ("y", ny)):
            if len(names[key]) != n:
                raise DimensionError(f"{key} names must number {n}, got {len(names[key])}: {list(names[key])}")
        B = np.hstack([B1, B2])
        C = np.vstack([C1, C2])
        D = np.block([[blocks["D11"], blocks["D12"]], [blocks["D21"], blocks["D22"]]])
        kw = {}
        if states is not None:
            if len(states) != nx:
                raise DimensionError(f"states names must number {nx}, got {len(states)}")
            kw["states"] = list(states)
        sys = control.ss(
            A, B, C, D, inputs=[*names["w"], *names["u"]], outputs=[*names["z"], *names["y"]], **kw
        )
        return cls(sys=sys, **names)

    @classmethod
    def from_system(
        cls,
        sys: control.StateSpace,
        *,
        w: Sequence[str],
        u: Sequence[str],
        z: Sequence[str],
        y: Sequence[str],
    ) -> GeneralizedPlant:
        """Wrap a named continuous-time state space, selecting w, u, z, y by name.

        Parameters
        ----------
        sys : control.StateSpace
            Continuous-time system with labelled inputs and outputs.
        w, u : sequence of str
            Input names of the exogenous and control inputs (disjoint).
        z, y : sequence of str
            Output names of the performance outputs and measurements.  An output
            may appear both in ``z`` and in ``y``.

        Returns
        -------
        GeneralizedPlant

        Raises
        ------
        SignalError
            For unknown names or an input used both as w and u.
        DimensionError
            For a discrete-time system.
        """
        if not isinstance(sys, control.StateSpace):
            raise DimensionError(f"sys must be a control.StateSpace, got {type(sys).__name__}")
        if sys.isdtime(strict=True):
            raise DimensionError(f"sys must be continuous-time, got dt={sys.dt}")
        inputs, outputs = list(sys.input_labels), list(sys.output_labels)
        wi = resolve_signals(list(w), inputs, "input (w)")
        ui = resolve_signals(list(u), inputs, "input (u)")
        both = set(wi) & set(ui)
        if both:
            raise SignalError(f"input {inputs[min(both)]!r} is selected both as w and as u")
        zi = resolve_signals(list(z), outputs, "output (z)")
        yi = resolve_signals(list(y), outputs, "output (y)")
        A, B, C, D = (np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))
        wi, ui, zi, yi = (list(v) for v in (wi, ui, zi, yi))
        return cls.from_matrices(
            A, B[:, wi], B[:, ui], C[zi, :], C[yi, :],
            D[np.ix_(zi, wi)], D[np.ix_(zi, ui)], D[np.ix_(yi, wi)], D[np.ix_(yi, ui)],
            w=[inputs[i] for i in wi], u=[inputs[i] for i in ui],
            z=[outputs[i] for i in zi], y=[outputs[i] for i in yi],
            states=list(sys.state_labels),
        )

    # ------------------------------------------------------------------ sizes and blocks
    @property
    def nx(self) -> int:
        """Number of states."""
        return int(self.sys.nstates)

    @property
    def nw(self) -> int:
        """Number of exogenous inputs."""
        return len(self.w)

    @property
    def nu(self) -> int:
        """Number of control inputs."""
        return len(self.u)

    @property
    def nz(self) -> int:
        """Number of performance outputs."""
        return len(self.z)

    @property
    def ny(self) -> int:
        """Number of measurements."""
        return len(self.y)

    @property
    def A(self) -> np.ndarray:
        """State matrix."""
        return np.asarray(self.sys.A)

    @property
    def B1(self) -> np.ndarray:
        """Input matrix of w."""
        return np.asarray(self.sys.B)[:, : self.nw]

    @property
    def B2(self) -> np.ndarray:
        """Input matrix of u."""
        return np.asarray(self.sys.B)[:, self.nw :]

    @property
    def C1(self) -> np.ndarray:
        """Output matrix of z."""
        return np.asarray(self.sys.C)[: self.nz, :]

    @property
    def C2(self) -> np.ndarray:
        """Output matrix of y."""
        return np.asarray(self.sys.C)[self.nz :, :]

    @property
    def D11(self) -> np.ndarray:
        """Feedthrough w → z."""
        return np.asarray(self.sys.D)[: self.nz, : self.nw]

    @property
    def D12(self) -> np.ndarray:
        """Feedthrough u → z."""
        return np.asarray(self.sys.D)[: self.nz, self.nw :]

    @property
    def D21(self) -> np.ndarray:
        """Feedthrough w → y."""
        return np.asarray(self.sys.D)[self.nz :, : self.nw]

    @property
    def D22(self) -> np.ndarray:
        """Feedthrough u → y."""
        return np.asarray(self.sys.D)[self.nz :, self.nw :]

    @property
    def states(self) -> tuple[str, ...]:
        """State names."""
        return tuple(self.sys.state_labels)

    # ------------------------------------------------------------------ operations
    def channel(self, w: Selection = None, z: Selection = None) -> GeneralizedPlant:
        """Sub-plant keeping only the selected w and z signals (u, y unchanged).

        Parameters
        ----------
        w, z : str, int, sequence of those, or None
            Names or indices; ``None`` keeps all.

        Returns
        -------
        GeneralizedPlant

        Raises
        ------
        SignalError
            For unknown names, indices out of range or an empty selection.
        """
        wi = list(resolve_signals(w, self.w, "w"))
        zi = list(resolve_signals(z, self.z, "z"))
        return GeneralizedPlant.from_matrices(
            self.A, self.B1[:, wi], self.B2, self.C1[zi, :], self.C2,
            self.D11[np.ix_(zi, wi)], self.D12[zi, :], self.D21[:, wi], self.D22,
            w=[self.w[i] for i in wi], u=self.u, z=[self.z[i] for i in zi], y=self.y,
            states=self.states,
        )

    def _check_controller(self, K: Any) -> control.StateSpace:
        if isinstance(K, control.StateSpace):
            Kss = K
        elif isinstance(K, control.TransferFunction):
            Kss = control.tf2ss(K)
        else:
            Kss = control.ss([], [], [], _as_2d("K", K))
        if Kss.isdtime(strict=True):
            raise DimensionError(f"K must be continuous-time, got dt={Kss.dt}")
        if Kss.ninputs != self.ny or Kss.noutputs != self.nu:
            raise DimensionError(
                f"K must map the {self.ny} measurements to the {self.nu} control inputs "
                f"(ninputs={self.ny}, noutputs={self.nu}), got ninputs={Kss.ninputs}, noutputs={Kss.noutputs}"
            )
        return Kss

    def well_posed(self, K: Any, tol: float = 1e-10) -> bool:
        """Whether ``I - D_K D22`` is invertible (to ``tol`` in reciprocal condition)."""
        Kss = self._check_controller(K)
        F = np.eye(self.nu) - np.asarray(Kss.D) @ self.D22
        return bool(1.0 / np.linalg.cond(F) > tol)

    def lft(self, K: Any) -> control.StateSpace:
        """Closed loop from w to z with ``u = K y`` (no sign flip).

        Parameters
        ----------
        K : control.StateSpace, TransferFunction or array_like (static gain)
            Controller from the ``ny`` measurements to the ``nu`` control inputs.

        Returns
        -------
        control.StateSpace
            Inputs named as ``w``, outputs as ``z``; plant states first, then
            controller states.

        Raises
        ------
        DimensionError
            For a controller of the wrong size or an ill-posed loop
            (``I - D_K D22`` singular).
        """
        Kss = self._check_controller(K)
        if not self.well_posed(Kss):
            raise DimensionError("the loop is not well-posed: I - D_K D22 is singular (rule: must be invertible)")
        Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in (Kss.A, Kss.B, Kss.C, Kss.D))
        nk = Ak.shape[0]
        Bk, Ck = Bk.reshape(nk, self.ny), Ck.reshape(self.nu, nk)
        # u = K y, y = C2 x + D21 w + D22 u  ⇒  u = F (Ck xk + Dk C2 x + Dk D21 w), F = (I − Dk D22)⁻¹
        F = np.linalg.inv(np.eye(self.nu) - Dk @ self.D22)
        Ux, Uk, Uw = F @ Dk @ self.C2, F @ Ck, F @ Dk @ self.D21
        Yx, Yk, Yw = self.C2 + self.D22 @ Ux, self.D22 @ Uk, self.D21 + self.D22 @ Uw
        Acl = np.block([[self.A + self.B2 @ Ux, self.B2 @ Uk], [Bk @ Yx, Ak + Bk @ Yk]])
        Bcl = np.vstack([self.B1 + self.B2 @ Uw, Bk @ Yw])
        Ccl = np.hstack([self.C1 + self.D12 @ Ux, self.D12 @ Uk])
        Dcl = self.D11 + self.D12 @ Uw
        cl = control.ss(Acl, Bcl, Ccl, Dcl)
        states = [*self.states, *(f"xK[{i}]" for i in range(nk))]
        return control.ss(cl.A, cl.B, cl.C, cl.D, inputs=list(self.w), outputs=list(self.z), states=states)

    def __repr__(self) -> str:
        return (
            f"GeneralizedPlant(nx={self.nx}, w={list(self.w)}, u={list(self.u)}, "
            f"z={list(self.z)}, y={list(self.y)})"
        )
