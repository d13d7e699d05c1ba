"""Tests of synth.lti.plant.GeneralizedPlant."""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest

import synth
from synth.exceptions import DimensionError, SignalError

from reference_problems import quarter_car, sgc_example7


def test_from_matrices_blocks_and_default_names():
    P = synth.GeneralizedPlant.from_matrices(
        np.diag([-1.0, -2.0]), [[1.0], [0.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0, 1.0]], None, [[0.5]], [[0.1]]
    )
    assert (P.nx, P.nw, P.nu, P.nz, P.ny) == (2, 1, 1, 1, 1)
    assert P.w == ("w[0]",) and P.u == ("u[0]",) and P.z == ("z[0]",) and P.y == ("y[0]",)
    np.testing.assert_array_equal(P.D12, [[0.5]])
    np.testing.assert_array_equal(P.D21, [[0.1]])
    np.testing.assert_array_equal(P.D11, [[0.0]])
    np.testing.assert_array_equal(P.D22, [[0.0]])
    assert P.sys.input_labels == ["w[0]", "u[0]"]
    assert P.sys.output_labels == ["z[0]", "y[0]"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        P.w = ("x",)  # type: ignore[misc]


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(B1=np.ones((3, 1))), "B1"),
        (dict(C2=np.ones((1, 3))), "C2"),
        (dict(D12=np.ones((2, 1))), "D12"),
        (dict(D21=np.ones((1, 2))), "D21"),
    ],
)
def test_wrong_shapes_name_the_block(kwargs, name):
    args = dict(A=-np.eye(2), B1=np.ones((2, 1)), B2=np.ones((2, 1)), C1=np.ones((1, 2)), C2=np.ones((1, 2)))
    args.update(kwargs)
    with pytest.raises(DimensionError, match=name):
        synth.GeneralizedPlant.from_matrices(**args)


def test_wrong_name_count():
    with pytest.raises(DimensionError, match="w names"):
        synth.GeneralizedPlant.from_matrices(-np.eye(2), np.ones((2, 1)), np.ones((2, 1)), np.ones((1, 2)),
                                             np.ones((1, 2)), w=["a", "b"])


def test_from_system_selects_by_name_and_rejects_unknown():
    sys = control.ss(-np.eye(2), np.arange(6.0).reshape(2, 3), np.arange(6.0).reshape(3, 2), np.zeros((3, 3)),
                     inputs=["d", "n", "f"], outputs=["acc", "defl", "meas"])
    P = synth.GeneralizedPlant.from_system(sys, w=["n", "d"], u=["f"], z=["acc", "defl"], y=["meas", "defl"])
    np.testing.assert_array_equal(P.B1, np.asarray(sys.B)[:, [1, 0]])
    np.testing.assert_array_equal(P.C2, np.asarray(sys.C)[[2, 1], :])
    assert P.y == ("meas", "defl")
    with pytest.raises(SignalError, match="'wheel'"):
        synth.GeneralizedPlant.from_system(sys, w=["wheel"], u=["f"], z=["acc"], y=["meas"])
    with pytest.raises(SignalError, match="both as w and as u"):
        synth.GeneralizedPlant.from_system(sys, w=["f"], u=["f"], z=["acc"], y=["meas"])


def test_lft_matches_python_control_with_d22():
    # u = K y convention, as python-control's StateSpace.lft; quarter car has D22 != 0
    P = quarter_car()
    rng = np.random.default_rng(1)
    K = control.ss(-np.diag([3.0, 5.0]), rng.standard_normal((2, 2)), rng.standard_normal((1, 2)),
                   rng.standard_normal((1, 2)) * 1e3)
    cl = P.lft(K)
    ref = P.sys.lft(K, nu=1, ny=2)
    w = np.logspace(-1, 3, 40)
    np.testing.assert_allclose(cl(1j * w), ref(1j * w), rtol=1e-8, atol=1e-12)
    assert cl.input_labels == list(P.w) and cl.output_labels == list(P.z)


def test_lft_static_gain_known_answer():
    # x' = -x + w + u, z = x, y = x, u = k y  ->  z/w = 1/(s + 1 - k)
    P = synth.GeneralizedPlant.from_matrices([[-1.0]], [[1.0]], [[1.0]], [[1.0]], [[1.0]])
    cl = P.lft(np.array([[0.5]]))
    np.testing.assert_allclose(np.asarray(cl.A), [[-0.5]])
    with pytest.raises(DimensionError, match="ninputs"):
        P.lft(np.ones((1, 2)))


def test_lft_ill_posed_raises():
    P = synth.GeneralizedPlant.from_matrices([[-1.0]], [[1.0]], [[1.0]], [[1.0]], [[1.0]], D22=[[1.0]])
    with pytest.raises(DimensionError, match="well-posed"):
        P.lft(np.array([[1.0]]))


def test_channel_subselection_and_errors():
    P = sgc_example7()
    sub = P.channel(z=["zi_x1", "zi_u"])
    assert sub.z == ("zi_x1", "zi_u") and sub.w == P.w
    np.testing.assert_array_equal(sub.C1, P.C1[:2])
    assert P.channel(z=[4]).z == ("z2_u",)
    with pytest.raises(SignalError, match="'nope'"):
        P.channel(z=["nope"])
    with pytest.raises(SignalError, match="out of range"):
        P.channel(w=[3])
    with pytest.raises(SignalError, match="twice"):
        P.channel(z=["zi_x1", 0])


def test_ssdata_is_the_one_validated_matrix_reader():
    """synth.lti.plant.ssdata: float matrices of any control.StateSpace, a clear error for anything else."""
    import control

    from synth.exceptions import ParameterError
    from synth.lti.plant import ssdata

    G = control.ss([[-1, 2], [0, -3]], [[1], [0]], [[1, 1]], [[0]], 0.01)
    A, B, C, D = ssdata(G)
    assert all(m.dtype == float for m in (A, B, C, D))
    assert A.shape == (2, 2) and B.shape == (2, 1) and C.shape == (1, 2) and D.shape == (1, 1)
    np.testing.assert_array_equal(A, [[-1.0, 2.0], [0.0, -3.0]])
    with pytest.raises(ParameterError, match="control.StateSpace, got TransferFunction"):
        ssdata(control.tf([1], [1, 1]))


def test_close_loop_by_name_equals_by_index_and_rejects_unknown_names():
    """Named connections: the measured outputs of close_loop are given by name or index, same loop."""
    import control
    from synth.exceptions import SignalError
    from synth.lti.plant import close_loop

    rng = np.random.default_rng(3)
    P = control.ss(-np.eye(3) + 0.1 * rng.standard_normal((3, 3)), rng.standard_normal((3, 2)),
                   rng.standard_normal((3, 3)), np.zeros((3, 2)),
                   inputs=["w", "u"], outputs=["a", "b", "c"])
    K = control.ss([[-2.0]], [[1.0, 0.5]], [[0.3]], [[0.1, -0.2]])
    by_name, by_index = close_loop(P, K, ["c", "a"]), close_loop(P, K, [2, 0])
    for m1, m2 in zip((by_name.A, by_name.B, by_name.C, by_name.D), (by_index.A, by_index.B, by_index.C, by_index.D)):
        np.testing.assert_array_equal(m1, m2)
    with pytest.raises(SignalError, match="cc"):
        close_loop(P, K, ["a", "cc"])
