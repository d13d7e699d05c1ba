"""Controller export for the embedded target: JSON-able dict, MATLAB .mat bytes, C source.

Nothing here writes files (only the CLI and :mod:`synth.results` do): the functions return
dicts, bytes and text.

The generated C runs the controller in the **one-sample-delay form** of
:func:`synth.lti.discretize.delayed`: at each sample, ``step`` first writes the output computed
from the current state only (the force computed at the previous sample), then updates the
state with the new measurements.  The output is therefore available immediately at the start
of the sample and the computation may take the whole sample time (docs/benchmark.md §5).
"""

from __future__ import annotations

import io
import re
from collections.abc import Mapping, Sequence
from typing import Any, Literal

import control
import numpy as np
import scipy.io

from synth.exceptions import DimensionError, ParameterError

__all__ = [
    "FORMAT",
    "controller_to_dict",
    "controller_from_dict",
    "controller_to_mat_bytes",
    "controller_from_mat_bytes",
    "controller_to_c",
    "scheduled_controller_to_c",
    "SCHEDULED_FORMAT",
    "scheduled_controller_to_dict",
    "scheduled_controller_from_dict",
]

#: Format tag of :func:`scheduled_controller_to_dict`.
SCHEDULED_FORMAT = "synth.scheduled_controller/1"

#: Format tag of :func:`controller_to_dict`.
FORMAT = "synth.controller/1"

_C_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]{0,62}$")


def _check_ss(K: Any) -> control.StateSpace:
    if not isinstance(K, control.StateSpace):
        raise ParameterError(f"K must be a control.StateSpace, got {type(K).__name__}")
    return K


def _dt_value(K: control.StateSpace) -> float:
    if K.dt is True:
        raise ParameterError("K.dt must be 0 (continuous) or a sample time in s, got True (unspecified)")
    return float(K.dt or 0.0)


def _scaling(K: control.StateSpace, scaling: Mapping[str, Sequence[float]] | None) -> dict[str, list[float]]:
    out = {"input_scale": [1.0] * K.ninputs, "output_scale": [1.0] * K.noutputs}
    for key, value in (scaling or {}).items():
        if key not in out:
            raise ParameterError(f"scaling key must be 'input_scale' or 'output_scale', got {key!r}")
        vals = [float(v) for v in value]
        if len(vals) != len(out[key]) or not all(np.isfinite(vals)) or any(v == 0 for v in vals):
            raise ParameterError(
                f"scaling[{key!r}] must be {len(out[key])} finite non-zero factors, got {list(value)}"
            )
        out[key] = vals
    return out


def controller_to_dict(
    K: control.StateSpace, *, scaling: Mapping[str, Sequence[float]] | None = None
) -> dict[str, Any]:
    """JSON-able description of a controller.

    Parameters
    ----------
    K : control.StateSpace
        Continuous (``dt = 0``) or discrete controller, ``u = K y`` in SI units.
    scaling : mapping, optional
        ``input_scale`` / ``output_scale``: per-signal factors from the target's raw units to
        SI (``y_SI = input_scale * y_raw``, ``u_raw = u_SI / output_scale``); default 1.  They
        are recorded, not applied: ``A, B, C, D`` stay in SI units.

    Returns
    -------
    dict
        ``format, name, dt, A, B, C, D`` (nested lists), ``inputs, outputs, states``,
        ``scaling``, ``convention`` (``"u = K y"``).
    """
    K = _check_ss(K)
    as_list = lambda M, r, c: np.asarray(M, float).reshape(r, c).tolist()  # noqa: E731
    n, m, p = K.nstates, K.ninputs, K.noutputs
    return {
        "format": FORMAT,
        "name": str(K.name),
        "convention": "u = K y",
        "dt": _dt_value(K),
        "A": as_list(K.A, n, n),
        "B": as_list(K.B, n, m),
        "C": as_list(K.C, p, n),
        "D": as_list(K.D, p, m),
        "inputs": list(K.input_labels),
        "outputs": list(K.output_labels),
        "states": list(K.state_labels),
        "scaling": _scaling(K, scaling),
    }


def controller_from_dict(d: Mapping[str, Any]) -> control.StateSpace:
    """Inverse of :func:`controller_to_dict`.

    Raises
    ------
    ParameterError
        For a missing key or an unknown format.
    DimensionError
        For inconsistent matrix or name dimensions.
    """
    if not isinstance(d, Mapping):
        raise ParameterError(f"d must be a mapping, got {type(d).__name__}")
    missing = [k for k in ("format", "dt", "A", "B", "C", "D", "inputs", "outputs") if k not in d]
    if missing:
        raise ParameterError(f"controller dict lacks keys {missing}")
    if d["format"] != FORMAT:
        raise ParameterError(f"controller dict format must be {FORMAT!r}, got {d['format']!r}")
    m, p = len(d["inputs"]), len(d["outputs"])
    n = len(d["A"])
    try:
        A = np.array(d["A"], float).reshape(n, n)
        B = np.array(d["B"], float).reshape(n, m)
        C = np.array(d["C"], float).reshape(p, n)
        D = np.array(d["D"], float).reshape(p, m)
    except ValueError as exc:
        raise DimensionError(
            f"controller dict matrices do not fit n={n} states, {m} inputs, {p} outputs: {exc}"
        ) from exc
    except TypeError as exc:
        raise ParameterError(f"controller dict matrices must hold numbers: {exc}") from None
    for key, M in (("A", A), ("B", B), ("C", C), ("D", D)):
        if not np.all(np.isfinite(M)):
            bad = np.argwhere(~np.isfinite(M))[0]
            raise ParameterError(
                f"controller matrix {key} must be finite, got {M[tuple(bad)]} at [{bad[0]}, {bad[1]}]"
            )
    try:
        dt = float(d["dt"])
    except (TypeError, ValueError):
        raise ParameterError(f"dt must be 0 or a positive sample time, got {d['dt']!r}") from None
    if dt < 0 or not np.isfinite(dt):
        raise ParameterError(f"dt must be 0 or a positive sample time, got {dt}")
    kwargs: dict[str, Any] = dict(inputs=list(d["inputs"]), outputs=list(d["outputs"]))
    if d.get("states") is not None and len(d["states"]) == n and n:
        kwargs["states"] = list(d["states"])
    if d.get("name"):
        kwargs["name"] = str(d["name"])
    return control.StateSpace(A, B, C, D, dt, **kwargs)


def controller_to_mat_bytes(K: control.StateSpace) -> bytes:
    """MATLAB v5 ``.mat`` content with ``A, B, C, D, dt, inputs, outputs`` (scipy ``savemat``).

    ``inputs``/``outputs`` are cell arrays of strings, so ``ss(A, B, C, D, dt, 'InputName',
    inputs, 'OutputName', outputs)`` rebuilds the controller in MATLAB.
    """
    K = _check_ss(K)
    n, m, p = K.nstates, K.ninputs, K.noutputs
    cell = lambda names: np.array([str(s) for s in names], dtype=object).reshape(-1, 1)  # noqa: E731
    buf = io.BytesIO()
    scipy.io.savemat(buf, {
        "A": np.asarray(K.A, float).reshape(n, n),
        "B": np.asarray(K.B, float).reshape(n, m),
        "C": np.asarray(K.C, float).reshape(p, n),
        "D": np.asarray(K.D, float).reshape(p, m),
        "dt": _dt_value(K),
        "inputs": cell(K.input_labels),
        "outputs": cell(K.output_labels),
        "convention": "u = K y",
    }, do_compression=False, oned_as="column")
    return buf.getvalue()


def controller_from_mat_bytes(data: bytes) -> control.StateSpace:
    """Inverse of :func:`controller_to_mat_bytes` (scipy ``loadmat``)."""
    mat = scipy.io.loadmat(io.BytesIO(data))
    names = lambda a: [str(np.asarray(x).ravel()[0]) for x in np.asarray(a).ravel()]  # noqa: E731
    inputs, outputs = names(mat["inputs"]), names(mat["outputs"])
    n = mat["A"].shape[0] if mat["A"].size else 0
    m, p = len(inputs), len(outputs)
    return control.StateSpace(
        np.asarray(mat["A"], float).reshape(n, n), np.asarray(mat["B"], float).reshape(n, m),
        np.asarray(mat["C"], float).reshape(p, n), np.asarray(mat["D"], float).reshape(p, m),
        float(np.asarray(mat["dt"]).ravel()[0]), inputs=inputs, outputs=outputs,
    )


def _c_literal(v: float, fmt: str, suffix: str) -> str:
    """A C floating literal (always with a '.' or an exponent, so that the 'f' suffix is valid)."""
    t = format(float(v), fmt)
    if not any(c in t for c in ".eE"):
        t += ".0"
    return t + suffix


def _c_array(name: str, M: np.ndarray, ctype: str, fmt: str, suffix: str) -> str:
    rows = [", ".join(_c_literal(v, fmt, suffix) for v in row) for row in M]
    body = ",\n    ".join("{" + r + "}" for r in rows)
    return f"static const {ctype} {name}[{M.shape[0]}][{M.shape[1]}] = {{\n    {body}\n}};\n"


def controller_to_c(
    K: control.StateSpace,
    name: str = "synth_ctrl",
    precision: Literal["double", "float"] = "double",
    *,
    delay: bool = True,
) -> tuple[str, str]:
    """C99 header and source text of a discrete controller.

    The generated API (``NAME`` = ``name.upper()``)::

        typedef double name_real;                 /* or float */
        typedef struct { name_real x[NAME_NX]; } name_state;
        void name_init(name_state *s);            /* zero state */
        void name_reset(name_state *s, const name_real x0[NAME_NX]);
        void name_step(name_state *s, const name_real in[NAME_NY], name_real out[NAME_NU]);

    With ``delay=True`` (default) the state is ``[xc; v]`` of :func:`synth.lti.discretize.delayed`
    and ``step`` writes ``out = v`` (the force computed at the previous sample) **before**
    updating ``xc <- Ac xc + Bc in``, ``v <- Cc xc + Dc in``: ``NAME_NX = n_c + nu`` and the output
    does not depend on ``in``.  With ``delay=False`` it computes ``out = Cc xc + Dc in`` and then
    updates (no computation delay).  ``in``/``out`` are in SI units, in the order of
    ``K.input_labels`` / ``K.output_labels`` (listed in the header).

    Parameters
    ----------
    K : control.StateSpace
        Discrete controller with a numeric ``dt`` (e.g. :func:`synth.lti.discretize.tustin`).
    name : str
        C identifier prefix.
    precision : {"double", "float"}
    delay : bool

    Returns
    -------
    header_text, source_text : str
    """
    K = _check_ss(K)
    if not K.isdtime(strict=True) or K.dt is True:
        raise ParameterError("K must be a discrete-time controller with a numeric dt (use tustin first)")
    if not isinstance(name, str) or not _C_IDENT.match(name):
        raise ParameterError(f"name must be a C identifier ([A-Za-z_][A-Za-z0-9_]*), got {name!r}")
    if precision not in ("double", "float"):
        raise ParameterError(f"precision must be 'double' or 'float', got {precision!r}")
    if delay:
        from synth.lti.discretize import delayed

        Kr = delayed(K)
    else:
        Kr = K
    A, B, C, D = (np.asarray(M, float) for M in (Kr.A, Kr.B, Kr.C, Kr.D))
    n, ny, nu = Kr.nstates, Kr.ninputs, Kr.noutputs
    A, B, C, D = A.reshape(n, n), B.reshape(n, ny), C.reshape(nu, n), D.reshape(nu, ny)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(C)) and np.all(np.isfinite(D))):
        raise DimensionError("K has non-finite matrix entries")
    U = name.upper()
    real = f"{name}_real"
    fmt, suffix = (".17g", "") if precision == "double" else (".9g", "f")
    io_doc = "\n".join(
        [f" *   in[{i}]  = {s}" for i, s in enumerate(K.input_labels)]
        + [f" *   out[{i}] = {s}" for i, s in enumerate(K.output_labels)]
    )
    header = f"""/* {name}.h -- generated by synth.realize.export.controller_to_c; do not edit.
 *
 * Discrete controller u = K y, sample time {float(K.dt):.9g} s, controller order {K.nstates},
 * {"one-sample computation delay: out is the value computed at the previous sample" if delay else "no computation delay: out = C x + D in"}.
 * Signals (SI units):
{io_doc}
 */
#ifndef {U}_H
#define {U}_H

#define {U}_NX {n}
#define {U}_NY {ny}
#define {U}_NU {nu}
#define {U}_TS {float(K.dt):.17g}

typedef {precision} {real};

typedef struct {{
    {real} x[{max(n, 1)}];
}} {name}_state;

void {name}_init({name}_state *s);
void {name}_reset({name}_state *s, const {real} x0[{max(n, 1)}]);
void {name}_step({name}_state *s, const {real} in[{max(ny, 1)}], {real} out[{max(nu, 1)}]);

#endif /* {U}_H */
"""
    parts = [f'/* {name}.c -- generated by synth.realize.export.controller_to_c; do not edit. */\n'
             f'#include "{name}.h"\n\n']
    if n:
        parts.append(_c_array(f"{name}_A", A, real, fmt, suffix))
        if ny:
            parts.append(_c_array(f"{name}_B", B, real, fmt, suffix))
        if nu:
            parts.append(_c_array(f"{name}_C", C, real, fmt, suffix))
    has_d = bool(nu and ny and np.any(D != 0))
    if has_d:
        parts.append(_c_array(f"{name}_D", D, real, fmt, suffix))
    parts.append(f"""
void {name}_init({name}_state *s)
{{
    int i;
    for (i = 0; i < {max(n, 1)}; ++i) s->x[i] = 0;
}}

void {name}_reset({name}_state *s, const {real} x0[{max(n, 1)}])
{{
    int i;
    for (i = 0; i < {max(n, 1)}; ++i) s->x[i] = {"x0[i]" if n else "0; (void)x0"};
}}

void {name}_step({name}_state *s, const {real} in[{max(ny, 1)}], {real} out[{max(nu, 1)}])
{{
""")
    body = []
    if n:
        body.append(f"    {real} xn[{n}];")
    body.append("    int i, j;")
    # output first (from the current state, plus D in when there is no delay)
    body.append(f"    for (i = 0; i < {nu}; ++i) {{")
    body.append(f"        {real} acc = 0;")
    if n:
        body.append(f"        for (j = 0; j < {n}; ++j) acc += {name}_C[i][j] * s->x[j];")
    if has_d:
        body.append(f"        for (j = 0; j < {ny}; ++j) acc += {name}_D[i][j] * in[j];")
    body.append("        out[i] = acc;")
    body.append("    }")
    if n:
        body.append(f"    for (i = 0; i < {n}; ++i) {{")
        body.append(f"        {real} acc = 0;")
        body.append(f"        for (j = 0; j < {n}; ++j) acc += {name}_A[i][j] * s->x[j];")
        if ny:
            body.append(f"        for (j = 0; j < {ny}; ++j) acc += {name}_B[i][j] * in[j];")
        body.append("        xn[i] = acc;")
        body.append("    }")
        body.append(f"    for (i = 0; i < {n}; ++i) s->x[i] = xn[i];")
    else:
        body.append("    (void)s; (void)j;")
    if not (has_d or (n and ny)):
        body.append("    (void)in;")
    if not nu:
        body.append("    (void)out;")
    parts.append("\n".join(body) + "\n}\n")
    return header, "".join(parts)


def scheduled_controller_to_c(
    K: Any,
    name: str = "synth_sched",
    precision: Literal["double", "float"] = "double",
) -> tuple[str, str]:
    """C99 header and source text of a scheduled controller ``K(θ)``, one-sample-delay form.

    The knot matrices ``A_k, B_k, D_k`` and the fixed ``C`` of a
    :class:`synth.synthesis.scheduled.ScheduledController` are tables; ``set_theta`` interpolates
    them linearly on the knot segment holding ``θ`` (the matrices are linear in the modal
    parameters, so this is exactly ``K(θ)``) and keeps the state.  The generated API
    (``NAME`` = ``name.upper()``)::

        typedef double name_real;                 /* or float */
        typedef struct { name_real x[NAME_NX]; name_real A[..][..], B[..][..], C[..][..], D[..][..]; } name_state;
        int  name_init(name_state *s, name_real theta);       /* zero state; 0, or -1 for θ outside the range */
        int  name_set_theta(name_state *s, name_real theta);  /* new θ, state kept; -1 (nothing changed) if outside */
        void name_step(name_state *s, const name_real in[NAME_NY], name_real out[NAME_NU]);

    ``step`` is the one of :func:`controller_to_c` with ``delay=True``: ``out = v`` (computed at the
    previous sample), then ``xc <- A xc + B in``, ``v <- C xc + D in``; ``NAME_NX = n_c + nu``.

    Parameters
    ----------
    K : synth.synthesis.scheduled.ScheduledController
    name : str
        C identifier prefix.
    precision : {"double", "float"}

    Returns
    -------
    header_text, source_text : str
    """
    from synth.synthesis.scheduled import ScheduledController, modal_matrix

    if not isinstance(K, ScheduledController):
        raise ParameterError(f"K must be a ScheduledController, got {type(K).__name__}")
    if not isinstance(name, str) or not _C_IDENT.match(name):
        raise ParameterError(f"name must be a C identifier ([A-Za-z_][A-Za-z0-9_]*), got {name!r}")
    if precision not in ("double", "float"):
        raise ParameterError(f"precision must be 'double' or 'float', got {precision!r}")
    n, ny, nu, nk = K.n, K.ny, K.nu, K.knots.size
    if n == 0:
        raise ParameterError("K must have order n_c >= 1 for the scheduled C export, got a static gain (n_c = 0)")
    mats = []
    for x in K.X:  # the knot parameters themselves (no interpolation rounding)
        mats.append((modal_matrix(K.blocks, x[:n]), x[n:n + n * ny].reshape(n, ny), np.asarray(K.C),
                     x[n + n * ny:].reshape(nu, ny)))
    U = name.upper()
    real = f"{name}_real"
    fmt, suffix = (".17g", "") if precision == "double" else (".9g", "f")
    lit = lambda v: _c_literal(v, fmt, suffix)  # noqa: E731
    nxs, nn = n + nu, n

    def table(tag: str, idx: int, r: int, c: int) -> str:
        if r == 0 or c == 0:
            return ""
        blocks = []
        for M in mats:
            A = np.asarray(M[idx], float).reshape(r, c)
            blocks.append("{" + ", ".join("{" + ", ".join(lit(v) for v in row) + "}" for row in A) + "}")
        return f"static const {real} {name}_{tag}[{nk}][{r}][{c}] = {{\n    " + ",\n    ".join(blocks) + "\n};\n"

    io_doc = "\n".join([f" *   in[{i}]  = {s}" for i, s in enumerate(K.inputs)]
                       + [f" *   out[{i}] = {s}" for i, s in enumerate(K.outputs)])
    lo, hi = K.range
    header = f"""/* {name}.h -- generated by synth.realize.export.scheduled_controller_to_c; do not edit.
 *
 * Scheduled discrete controller u = K(theta) y, theta in [{lo:.17g}, {hi:.17g}], {nk} knots (matrices
 * linear between them), sample time {K.Ts:.9g} s, controller order {n}, one-sample computation delay:
 * out is the value computed at the previous sample.
 * Signals (SI units):
{io_doc}
 */
#ifndef {U}_H
#define {U}_H

#define {U}_NX {nxs}
#define {U}_NC {n}
#define {U}_NY {ny}
#define {U}_NU {nu}
#define {U}_NK {nk}
#define {U}_TS {K.Ts:.17g}

typedef {precision} {real};

typedef struct {{
    {real} x[{nxs}];
    {real} A[{nn}][{nn}];
    {real} B[{nn}][{ny}];
    {real} C[{nu}][{nn}];
    {real} D[{nu}][{ny}];
    {real} theta;
}} {name}_state;

int {name}_init({name}_state *s, {real} theta);
int {name}_set_theta({name}_state *s, {real} theta);
void {name}_step({name}_state *s, const {real} in[{ny}], {real} out[{nu}]);

#endif /* {U}_H */
"""
    knots = "{" + ", ".join(lit(t) for t in K.knots) + "}"
    src = [f"/* {name}.c -- generated by synth.realize.export.scheduled_controller_to_c; do not edit. */\n"
           f'#include "{name}.h"\n\n',
           f"static const {real} {name}_knots[{nk}] = {knots};\n",
           table("A", 0, n, n), table("B", 1, n, ny), f"static const {real} {name}_Cf[{nu}][{n}] = {{"
           + ", ".join("{" + ", ".join(lit(v) for v in row) + "}" for row in np.asarray(K.C).reshape(nu, n))
           + "};\n", table("D", 3, nu, ny)]
    src.append(f"""
int {name}_set_theta({name}_state *s, {real} theta)
{{
    int i, j, k = 0;
    {real} w;
    if (!(theta >= {name}_knots[0] && theta <= {name}_knots[{nk - 1}])) return -1;
    while (k < {nk - 2} && theta >= {name}_knots[k + 1]) ++k;
    w = (theta - {name}_knots[k]) / ({name}_knots[k + 1] - {name}_knots[k]);
    for (i = 0; i < {n}; ++i) {{
        for (j = 0; j < {n}; ++j) s->A[i][j] = (1 - w) * {name}_A[k][i][j] + w * {name}_A[k + 1][i][j];
        for (j = 0; j < {ny}; ++j) s->B[i][j] = (1 - w) * {name}_B[k][i][j] + w * {name}_B[k + 1][i][j];
    }}
    for (i = 0; i < {nu}; ++i) {{
        for (j = 0; j < {n}; ++j) s->C[i][j] = {name}_Cf[i][j];
        for (j = 0; j < {ny}; ++j) s->D[i][j] = (1 - w) * {name}_D[k][i][j] + w * {name}_D[k + 1][i][j];
    }}
    s->theta = theta;
    return 0;
}}

int {name}_init({name}_state *s, {real} theta)
{{
    int i;
    for (i = 0; i < {nxs}; ++i) s->x[i] = 0;
    return {name}_set_theta(s, theta);
}}

void {name}_step({name}_state *s, const {real} in[{ny}], {real} out[{nu}])
{{
    {real} xn[{nn}], vn[{nu}];
    int i, j;
    for (i = 0; i < {nu}; ++i) out[i] = s->x[{n} + i];
    for (i = 0; i < {n}; ++i) {{
        {real} acc = 0;
        for (j = 0; j < {n}; ++j) acc += s->A[i][j] * s->x[j];
        for (j = 0; j < {ny}; ++j) acc += s->B[i][j] * in[j];
        xn[i] = acc;
    }}
    for (i = 0; i < {nu}; ++i) {{
        {real} acc = 0;
        for (j = 0; j < {n}; ++j) acc += s->C[i][j] * s->x[j];
        for (j = 0; j < {ny}; ++j) acc += s->D[i][j] * in[j];
        vn[i] = acc;
    }}
    for (i = 0; i < {n}; ++i) s->x[i] = xn[i];
    for (i = 0; i < {nu}; ++i) s->x[{n} + i] = vn[i];
}}
""")
    return header, "".join(src)


def scheduled_controller_to_dict(K: Any) -> dict[str, Any]:
    """JSON-able description of a :class:`synth.synthesis.scheduled.ScheduledController`.

    Returns
    -------
    dict
        ``format, name, Ts, blocks, C, knots, X, inputs, outputs, convention, layout``.
    """
    from synth.synthesis.scheduled import ScheduledController

    if not isinstance(K, ScheduledController):
        raise ParameterError(f"K must be a ScheduledController, got {type(K).__name__}")
    return {
        "format": SCHEDULED_FORMAT, "name": K.name, "convention": "u = K(theta) y",
        "layout": "X[k] = [a (n), B row-major (n*ny), D row-major (nu*ny)] at knots[k], linear between knots",
        "Ts": K.Ts, "blocks": list(K.blocks), "C": np.asarray(K.C).tolist(), "knots": K.knots.tolist(),
        "X": np.asarray(K.X).tolist(), "inputs": list(K.inputs), "outputs": list(K.outputs),
    }


def scheduled_controller_from_dict(d: Mapping[str, Any]) -> Any:
    """Inverse of :func:`scheduled_controller_to_dict`.

    Raises
    ------
    ParameterError
        A missing key or an unknown format (and the checks of ``ScheduledController``).
    """
    from synth.synthesis.scheduled import ScheduledController

    if not isinstance(d, Mapping):
        raise ParameterError(f"d must be a mapping, got {type(d).__name__}")
    missing = [k for k in ("format", "Ts", "blocks", "C", "knots", "X", "inputs", "outputs") if k not in d]
    if missing:
        raise ParameterError(f"scheduled controller dict lacks keys {missing}")
    if d["format"] != SCHEDULED_FORMAT:
        raise ParameterError(f"scheduled controller dict format must be {SCHEDULED_FORMAT!r}, got {d['format']!r}")
    return ScheduledController(tuple(d["blocks"]), np.asarray(d["C"], float), np.asarray(d["knots"], float),
                               np.asarray(d["X"], float), float(d["Ts"]), tuple(d["inputs"]), tuple(d["outputs"]),
                               str(d.get("name", "K_scheduled")))
