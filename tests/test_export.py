"""Tests of synth.realize.export: dict / .mat round trips and the generated C code against Python."""

from __future__ import annotations

import json
import shutil
import subprocess

import control
import numpy as np
import pytest

from synth.lti.discretize import delayed, tustin
from synth.exceptions import DimensionError, ParameterError
from synth.realize.export import (
    controller_from_dict,
    controller_from_mat_bytes,
    controller_to_c,
    controller_to_dict,
    controller_to_mat_bytes,
)
from synth.realize.reduction import balanced_truncation

NAMES_Y = ["y_defl_front", "y_defl_rear", "y_acc_front", "y_acc_rear"]


def _controller(seed: int = 0, n: int = 6, Ts: float = 0.00344) -> control.StateSpace:
    """A stable 4-input 1-output controller, balanced (well scaled for float), Tustin at Ts."""
    rng = np.random.default_rng(seed)
    poles = -np.exp(rng.uniform(np.log(1.0), np.log(200.0), n))
    A = np.diag(poles)
    A[0, 1], A[1, 0] = 40.0, -40.0
    K = control.ss(A, rng.normal(size=(n, 4)), rng.normal(size=(1, n)), rng.normal(size=(1, 4)))
    K = control.StateSpace(K.A, K.B, K.C, K.D, inputs=NAMES_Y, outputs=["u"], name="K")
    Kb = balanced_truncation(K, n).controller  # balanced realization of the same system
    return tustin(Kb, Ts)


def test_dict_roundtrip_json():
    Kd = _controller()
    d = controller_to_dict(Kd, scaling={"output_scale": [1e3]})
    text = json.dumps(d)
    K2 = controller_from_dict(json.loads(text))
    for M in ("A", "B", "C", "D"):
        np.testing.assert_array_equal(getattr(K2, M), getattr(Kd, M))
    assert K2.dt == Kd.dt and K2.input_labels == NAMES_Y and K2.output_labels == ["u"]
    assert d["scaling"] == {"input_scale": [1.0] * 4, "output_scale": [1000.0]}
    assert d["convention"] == "u = K y"
    # a continuous static gain too
    G = control.ss([], [], [], [[2.0, 3.0]], inputs=["a", "b"], outputs=["u"])
    G2 = controller_from_dict(controller_to_dict(G))
    assert G2.nstates == 0 and G2.dt == 0 and np.all(G2.D == [[2.0, 3.0]])


def test_dict_bad_inputs():
    d = controller_to_dict(_controller())
    with pytest.raises(ParameterError, match="format"):
        controller_from_dict({**d, "format": "other"})
    with pytest.raises(ParameterError, match="lacks keys"):
        controller_from_dict({k: v for k, v in d.items() if k != "B"})
    with pytest.raises(DimensionError, match="do not fit"):
        controller_from_dict({**d, "inputs": ["a", "b"]})
    with pytest.raises(ParameterError, match="scaling"):
        controller_to_dict(_controller(), scaling={"input_scale": [1.0]})


def test_mat_roundtrip():
    Kd = _controller(1)
    K2 = controller_from_mat_bytes(controller_to_mat_bytes(Kd))
    np.testing.assert_array_equal(K2.A, Kd.A)
    np.testing.assert_array_equal(K2.D, Kd.D)
    assert K2.dt == pytest.approx(Kd.dt) and K2.input_labels == NAMES_Y


def test_c_bad_inputs():
    K = _controller()
    with pytest.raises(ParameterError, match="C identifier"):
        controller_to_c(K, name="1bad")
    with pytest.raises(ParameterError, match="precision"):
        controller_to_c(K, precision="half")
    with pytest.raises(ParameterError, match="discrete-time"):
        controller_to_c(control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]]))


_MAIN = r"""
#include <stdio.h>
#include "{name}.h"
int main(void)
{{
    {name}_state s;
    {name}_real in[{NY}], out[{NU}];
    int k, i, N;
    if (scanf("%d", &N) != 1) return 1;
    {name}_init(&s);
    for (k = 0; k < N; ++k) {{
        for (i = 0; i < {NY}; ++i) {{
            double v;
            if (scanf("%lf", &v) != 1) return 2;
            in[i] = ({name}_real)v;
        }}
        {name}_step(&s, in, out);
        for (i = 0; i < {NU}; ++i) printf("%.17g\n", (double)out[i]);
    }}
    return 0;
}}
"""


@pytest.mark.skipif(shutil.which("cc") is None, reason="no system C compiler (cc)")
@pytest.mark.parametrize("precision, delay", [("double", True), ("float", True), ("double", False)])
def test_c_code_matches_python_simulation(tmp_path, precision, delay):
    Kd = _controller(2)
    name = "truck_ctrl"
    header, source = controller_to_c(Kd, name=name, precision=precision, delay=delay)
    assert f"{name.upper()}_NX {Kd.nstates + (1 if delay else 0)}" in header
    (tmp_path / f"{name}.h").write_text(header)
    (tmp_path / f"{name}.c").write_text(source)
    (tmp_path / "main.c").write_text(_MAIN.format(name=name, NY=4, NU=1))
    exe = tmp_path / "run"
    subprocess.run(
        ["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic",
         "-o", str(exe), str(tmp_path / "main.c"), str(tmp_path / f"{name}.c")],
        check=True, capture_output=True, text=True,
    )
    N = 2000
    rng = np.random.default_rng(42)
    # measurement-like inputs: deflections ~cm, accelerations ~10 m/s²
    scale = np.array([0.01, 0.01, 10.0, 10.0])[:, None]
    U = scale * rng.normal(size=(4, N))
    stdin = f"{N}\n" + "\n".join(" ".join(f"{v:.17g}" for v in U[:, k]) for k in range(N))
    out = subprocess.run([str(exe)], input=stdin, check=True, capture_output=True, text=True).stdout
    yc = np.array([float(v) for v in out.split()])
    ref_sys = delayed(Kd) if delay else Kd
    t = np.arange(N) * Kd.dt
    if precision == "float":
        U = U.astype(np.float32).astype(float)  # the C program sees float inputs
    yp = control.forced_response(ref_sys, T=t, U=U).outputs.reshape(-1)
    assert yc.shape == yp.shape == (N,)
    if delay:
        assert yc[0] == 0.0  # one-sample delay: nothing computed yet
    scale_y = np.max(np.abs(yp))
    assert scale_y > 0
    tol = 1e-11 if precision == "double" else 2e-5
    np.testing.assert_allclose(yc, yp, rtol=0, atol=tol * scale_y)
