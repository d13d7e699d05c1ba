"""Tests of synth.benchmark.truck: docs/benchmark.md §3 matrix checks, statics, modes, state space."""

from __future__ import annotations

import numpy as np
import pytest

from synth.exceptions import ParameterError
from synth.benchmark.params import GRAVITY, TruckParameters
from synth.benchmark.truck import (
    DOF_NAMES,
    INPUT_NAMES,
    OUTPUT_NAMES,
    kingpin_mass,
    modal_analysis,
    rear_sprung_mass,
    second_order_model,
    static_deflections,
    static_tire_compression,
    truck_model,
)

P = TruckParameters.loaded()


def idx(name):
    return DOF_NAMES.index(name)


@pytest.fixture(scope="module")
def model():
    return second_order_model(P, active=False)


def test_stiffness_entries_printed_in_the_paper(model):
    # docs/benchmark.md §3, "checks that the paper states or prints"
    K, p = model.K, P
    assert K[idx("z_ch"), idx("z_ch")] == pytest.approx(
        p.k_sf + p.k_sr + p.k_st + p.k_cf + p.k_cr + p.k_mf + p.k_mr)
    assert K[idx("z_ch"), idx("th_ch")] == pytest.approx(
        -p.a * p.k_sf + p.b * p.k_sr + p.c * p.k_st - p.h * p.k_cf - p.i * p.k_cr - p.j * p.k_mf
        - p.k * p.k_mr)
    assert K[idx("th_ch"), idx("th_ch")] == pytest.approx(
        p.a**2 * p.k_sf + p.b**2 * p.k_sr + p.c**2 * p.k_st + p.h**2 * p.k_cf + p.i**2 * p.k_cr
        + p.j**2 * p.k_mf + p.k**2 * p.k_mr)
    assert K[idx("th_ch"), idx("z_cb")] == pytest.approx(p.h * p.k_cf + p.i * p.k_cr)
    assert K[idx("th_ch"), idx("th_cb")] == pytest.approx(-p.h * p.l * p.k_cf + p.i * p.m * p.k_cr)
    assert K[idx("th_ch"), idx("z_m")] == pytest.approx(p.j * p.k_mf + p.k * p.k_mr)
    assert K[idx("th_ch"), idx("th_m")] == pytest.approx(-p.j * p.n * p.k_mf + p.k * p.o * p.k_mr)
    row = K[idx("z_at")]
    assert row[idx("z_ch")] == pytest.approx(-p.k_st)
    assert row[idx("th_ch")] == pytest.approx(-p.c * p.k_st)
    assert row[idx("th_t")] == pytest.approx(-p.e * p.k_st)
    # axle diagonals: tire + suspension (paper: K1 = diag(k_tf + k_sf, ...))
    assert np.diag(K)[:3] == pytest.approx([p.k_tf + p.k_sf, p.k_tr + p.k_sr, p.k_tt + p.k_st])
    # B has the structure of K (paper appendix)
    assert model.B[idx("z_ch"), idx("z_ch")] == pytest.approx(
        p.b_sf + p.b_sr + p.b_st + p.b_cf + p.b_cr + p.b_mf + p.b_mr)


def test_mass_matrix_block(model):
    # docs/benchmark.md §3: (q4, q5, q6) block, diagonal elsewhere
    p, M = P, model.M
    blk = M[3:6, 3:6]
    expected = [[p.M_ch + p.M_t, p.M_t * p.c, p.M_t * p.d],
                [p.M_t * p.c, p.J_ch + p.M_t * (p.c**2 + p.g**2), p.M_t * (p.c * p.d + p.g * p.f)],
                [p.M_t * p.d, p.M_t * (p.c * p.d + p.g * p.f), p.J_t + p.M_t * (p.d**2 + p.f**2)]]
    assert blk == pytest.approx(np.array(expected))
    off = M.copy()
    off[3:6, 3:6] = 0
    assert np.count_nonzero(off - np.diag(np.diag(off))) == 0
    assert np.diag(M)[[0, 1, 2, 6, 7, 8, 9]] == pytest.approx(
        [p.m_af, p.m_ar, p.m_at, p.M_cb, p.J_cb, p.M_m, p.J_m])


@pytest.mark.parametrize("load", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("active", [False, True])
def test_symmetry_definiteness_and_damping_rank(load, active):
    m = second_order_model(TruckParameters.at_load(load), active=active)
    for A in (m.M, m.B, m.K):
        assert np.allclose(A, A.T, rtol=0, atol=1e-9 * np.abs(A).max())
    assert np.linalg.eigvalsh(m.M).min() > 0
    assert np.linalg.eigvalsh(m.K).min() > 0
    eb = np.linalg.eigvalsh(m.B)
    tol = 1e-9 * eb.max()
    assert eb.min() > -tol
    # docs/benchmark.md §3: exactly three zero eigenvalues (no tire damping) for the passive truck; the
    # active plant also loses the rear damper, whose deflection vector is independent of the others
    nzero = int(np.sum(np.abs(eb) < tol))
    assert nzero == (4 if active else 3)


def test_input_distributions(model):
    p = P
    # docs/benchmark.md §3: B_u = r_sr, B_w = diag(k_tf, k_tr, k_tt) on rows q1-q3
    assert model.B_u[:, 0] == pytest.approx(model.deflections["susp_rear"])
    assert model.B_u[idx("z_ar"), 0] == -1.0 and model.B_u[idx("th_ch"), 0] == pytest.approx(p.b)
    assert model.B_w[:3] == pytest.approx(np.diag([p.k_tf, p.k_tr, p.k_tt]))
    assert np.all(model.B_w[3:] == 0)


def test_static_tire_compression_loaded_and_unloaded():
    # docs/benchmark.md §3 / §5: model 0.0353/0.0229/0.0204 (loaded), 0.0282/0.0057/0.0029 (unloaded)
    assert static_tire_compression(P) == pytest.approx([0.0353, 0.0229, 0.0204], abs=5e-5)
    assert static_tire_compression(TruckParameters.unloaded()) == pytest.approx(
        [0.0282, 0.0057, 0.0029], abs=5e-5)
    # Table 6 printed 0.034 / 0.024 / 0.020 within 5 %
    assert static_tire_compression(P) == pytest.approx([0.034, 0.024, 0.020], rel=0.05)


def test_static_equilibrium_carries_the_whole_weight():
    # sum of static tire forces = total weight (invariant, any load)
    for load in (0.0, 0.3, 1.0):
        p = TruckParameters.at_load(load)
        forces = static_tire_compression(p) * np.array([p.k_tf, p.k_tr, p.k_tt])
        total = p.m_af + p.m_ar + p.m_at + p.M_ch + p.M_t + p.M_cb + p.M_m
        assert forces.sum() == pytest.approx(total * GRAVITY, rel=1e-10)


def test_active_rear_axle_mode_barely_damped():
    # docs/benchmark.md §7: -0.0035 ± 60.6j loaded, -0.0098 ± 60.9j unloaded (9.6 Hz, zeta ~ 6e-5)
    for params, pole in ((P, -0.0035 + 60.6j), (TruckParameters.unloaded(), -0.0098 + 60.9j)):
        modes = modal_analysis(params, active=True)
        weakest = min(modes, key=lambda md: md.damping)
        assert weakest.dominant_dof == "z_ar"
        assert weakest.eigenvalue.real == pytest.approx(pole.real, abs=5e-5)
        assert weakest.eigenvalue.imag == pytest.approx(pole.imag, abs=0.05)
        assert weakest.freq_hz == pytest.approx(abs(pole) / (2 * np.pi), rel=1e-3)
        assert weakest.damping == pytest.approx(-pole.real / abs(pole), rel=0.02)
    assert min(modal_analysis(P), key=lambda md: md.damping).freq_hz == pytest.approx(9.6, abs=0.05)
    # passive truck: the same mode is well damped
    passive = [md for md in modal_analysis(P, active=False) if md.dominant_dof == "z_ar"]
    assert min(md.damping for md in passive) > 0.1


def test_modes_are_consistent_with_the_state_matrix():
    sys = truck_model(P, active=False)
    lam = np.linalg.eigvals(sys.A)
    modes = modal_analysis(P, active=False)
    n_eig = sum(1 if abs(md.eigenvalue.imag) > 0 else 1 for md in modes)
    assert n_eig == np.sum(lam.imag >= 0)
    for md in modes:
        assert np.min(np.abs(lam - md.eigenvalue)) < 1e-8 * abs(md.eigenvalue)
        assert sum(md.energy_share) == pytest.approx(1.0)
        assert 0 < md.damping <= 1
    assert all(np.real(lam) < 0)


def test_state_space_names_and_shapes():
    sys = truck_model(P)
    assert list(sys.input_labels) == list(INPUT_NAMES)
    assert list(sys.output_labels) == list(OUTPUT_NAMES)
    assert list(sys.state_labels) == [f"q_{d}" for d in DOF_NAMES] + [f"qd_{d}" for d in DOF_NAMES]
    assert sys.nstates == 20


@pytest.mark.parametrize("active", [True, False])
def test_accelerations_consistent_with_second_order_form(active):
    """q'' rows of the state space = M^-1(B_u u + B_w w - K q - B q') for random x, w, u."""
    m = second_order_model(P, active=active)
    sys = truck_model(P, active=active)
    rng = np.random.default_rng(0)
    x = rng.normal(size=20)
    inp = rng.normal(size=4) * np.array([0.01, 0.01, 0.01, 1e4])
    q, qd = x[:10], x[10:]
    qdd = np.linalg.solve(m.M, m.B_w @ inp[:3] + m.B_u[:, 0] * inp[3] - m.K @ q - m.B @ qd)
    xdot = sys.A @ x + sys.B @ inp
    assert xdot[:10] == pytest.approx(qd)
    assert xdot[10:] == pytest.approx(qdd, rel=1e-10, abs=1e-12)
    y = dict(zip(sys.output_labels, sys.C @ x + sys.D @ inp))
    p = P
    assert y["acc_cabin"] == pytest.approx(qdd[idx("z_cb")])
    assert y["acc_cabin_pitch"] == pytest.approx(qdd[idx("th_cb")])
    assert y["acc_trailer_pitch"] == pytest.approx(qdd[idx("th_t")])
    assert y["y_acc_front"] == pytest.approx(qdd[idx("z_af")])
    assert y["y_acc_rear"] == pytest.approx(qdd[idx("z_ar")])
    assert y["acc_driver"] == pytest.approx(qdd[idx("z_cb")] - 0.5 * qdd[idx("th_cb")])
    assert y["acc_trailer"] == pytest.approx(qdd[idx("z_ch")] + p.c * qdd[idx("th_ch")] + p.d * qdd[idx("th_t")])
    assert y["acc_trailer_x"] == pytest.approx(-(p.g * qdd[idx("th_ch")] + p.f * qdd[idx("th_t")]))
    # deflections (docs/benchmark.md §3 table), extension positive
    assert y["defl_susp_front"] == pytest.approx(q[idx("z_ch")] - p.a * q[idx("th_ch")] - q[idx("z_af")])
    assert y["defl_susp_rear"] == y["y_defl_rear"] == pytest.approx(q[idx("z_ch")] + p.b * q[idx("th_ch")] - q[idx("z_ar")])
    assert y["defl_susp_trailer"] == pytest.approx(
        q[idx("z_ch")] + p.c * q[idx("th_ch")] + p.e * q[idx("th_t")] - q[idx("z_at")])
    assert y["defl_cabin_front"] == pytest.approx(
        q[idx("z_cb")] - p.l * q[idx("th_cb")] - (q[idx("z_ch")] - p.h * q[idx("th_ch")]))
    assert y["defl_cabin_rear"] == pytest.approx(
        q[idx("z_cb")] + p.m * q[idx("th_cb")] - (q[idx("z_ch")] - p.i * q[idx("th_ch")]))
    assert y["defl_tire_rear"] == pytest.approx(q[idx("z_ar")] - inp[1])
    assert y["force_tire_trailer"] == pytest.approx(-p.k_tt * (q[idx("z_at")] - inp[2]))
    assert y["rate_susp_rear"] == pytest.approx(qd[idx("z_ch")] + p.b * qd[idx("th_ch")] - qd[idx("z_ar")])
    assert y["force_actuator"] == pytest.approx(inp[3])


def test_axle_accelerations_have_feedthrough():
    sys = truck_model(P)
    D = dict(zip(sys.output_labels, sys.D))
    assert D["y_acc_rear"][3] == pytest.approx(-1 / P.m_ar)  # u pushes the rear axle down
    assert D["y_acc_front"][0] == pytest.approx(P.k_tf / P.m_af)
    assert D["defl_susp_rear"] == pytest.approx(np.zeros(4))


def test_active_flag_only_changes_rear_damper():
    act, pas = second_order_model(P, active=True), second_order_model(P, active=False)
    r = pas.deflections["susp_rear"]
    assert pas.B - act.B == pytest.approx(P.b_sr * np.outer(r, r))
    assert act.K == pytest.approx(pas.K)


# ----------------------------------------------------------------- simplified models
@pytest.mark.parametrize("dof", [6, 4, 2])
def test_reduced_models_are_valid(dof):
    m = second_order_model(P, active=False, dof=dof)
    assert m.M.shape == (dof, dof)
    assert np.linalg.eigvalsh(m.M).min() > 0 and np.linalg.eigvalsh(m.K).min() > 0
    sys = truck_model(P, active=False, dof=dof)
    assert sys.nstates == 2 * dof
    assert set(sys.output_labels) <= set(OUTPUT_NAMES)
    assert set(sys.input_labels) <= set(INPUT_NAMES)
    assert np.all(np.linalg.eigvals(sys.A).real < 0)


def test_mass_conservation_of_reduced_models():
    p = P
    total = p.m_af + p.m_ar + p.m_at + p.M_ch + p.M_t + p.M_cb + p.M_m
    assert second_order_model(p, dof=10).total_mass() == pytest.approx(total)
    assert second_order_model(p, dof=6).total_mass() == pytest.approx(total)
    # 4 DOF: trailer axle removed, the trailer's static share on its axle (M_t d/e) removed
    assert kingpin_mass(p) == pytest.approx(p.M_t * 2.8 / 7.5)
    assert second_order_model(p, dof=4).total_mass() == pytest.approx(total - p.m_at - p.M_t * p.d / p.e)
    # 2 DOF: rear axle + its sprung share
    m2 = second_order_model(p, dof=2)
    assert m2.total_mass() == pytest.approx(p.m_ar + rear_sprung_mass(p))


def test_reduced_models_keep_the_statics():
    # the tractor on two axles is statically determinate: rigid mounts and the kingpin-load
    # reduction leave the static tire compressions unchanged
    ref = static_tire_compression(P)
    for dof, wheels in ((6, ("front", "rear", "trailer")), (4, ("front", "rear")), (2, ("rear",))):
        st = static_deflections(second_order_model(P, dof=dof))
        for w in wheels:
            assert -st[f"tire_{w}"] == pytest.approx(ref[("front", "rear", "trailer").index(w)], rel=1e-9)


def test_six_dof_low_modes_near_ten_dof():
    """Rigid cabin/engine: the chassis/trailer/axle modes move little; cabin and engine modes vanish."""
    ten = modal_analysis(P, active=False, dof=10)
    six = modal_analysis(P, active=False, dof=6)
    assert len(six) <= 6 + 6
    assert all(md.dominant_dof in DOF_NAMES[:6] for md in six)
    # the lowest 10-DOF mode (chassis pitch, ~1.1 Hz) has a 6-DOF counterpart within 25 %
    low10 = [md for md in ten if md.dominant_dof in ("th_ch", "th_t", "z_ch") and md.freq_hz < 2]
    for md in low10:
        assert min(abs(m6.freq_hz / md.freq_hz - 1) for m6 in six) < 0.25
    # rear and trailer axle hop barely move (< 1 %); the front axle hop (7.8 Hz) couples with the
    # engine bounce (7.9 Hz) in the 10-DOF, which the rigid engine removes: it moves by < 8 %
    for dof, tol in (("z_af", 0.08), ("z_ar", 0.01), ("z_at", 0.01)):
        f10 = [md.freq_hz for md in ten if md.dominant_dof == dof]
        f6 = [md.freq_hz for md in six if md.dominant_dof == dof]
        assert f10 and f6
        assert min(abs(a / b - 1) for a in f10 for b in f6) < tol


def test_rear_quarter_car_hop_frequency():
    # 2 DOF: rear axle hop ~ sqrt((k_tr + k_sr)/m_ar) / 2pi = 9.6 Hz like the 10-DOF (docs/benchmark.md §7)
    modes = modal_analysis(P, active=True, dof=2)
    hop = max(modes, key=lambda md: md.freq_hz)
    assert hop.freq_hz == pytest.approx(np.sqrt((P.k_tr + P.k_sr) / P.m_ar) / (2 * np.pi), rel=0.02)
    assert hop.freq_hz == pytest.approx(9.6, abs=0.2)


def test_bad_arguments():
    with pytest.raises(ParameterError, match="dof must be one of"):
        truck_model(P, dof=7)
    with pytest.raises(ParameterError, match="params must be a TruckParameters"):
        second_order_model({"M_t": 1.0})  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match="driver_x"):
        truck_model(P, driver_x=float("nan"))


# ----------------------------------------------------------------- CLI
def test_cli_model_table_and_json(tmp_path):
    import json

    from typer.testing import CliRunner

    import synth.cli
    from synth.cli import app

    synth.cli._register()
    runner = CliRunner()
    out = tmp_path / "model.json"
    res = runner.invoke(app, ["model", "--load", "1", "--active", "--json", str(out)])
    assert res.exit_code == 0, res.output
    assert "z_ar" in res.output and "0.0353" in res.output and "0.034" in res.output
    data = json.loads(out.read_text())
    assert data["dof_names"] == list(DOF_NAMES)
    assert np.array(data["K"]) == pytest.approx(second_order_model(P).K)
    assert data["state_space"]["inputs"] == list(INPUT_NAMES)
    assert data["state_space"]["outputs"] == list(OUTPUT_NAMES)
    assert np.array(data["state_space"]["A"]).shape == (20, 20)

    res = runner.invoke(app, ["model", "--load", "0", "--passive", "--dof", "4"])
    assert res.exit_code == 0, res.output
    assert "4-DOF" in res.output and "passive" in res.output
    assert "0.0282" in res.output  # unloaded front tire (paper 5.3, docs/benchmark.md §5)

    res = runner.invoke(app, ["model", "--load", "1.3"])
    assert res.exit_code == 1
    assert "load fraction must be in [0, 1], got 1.3" in res.output
    res = runner.invoke(app, ["model", "--dof", "5"])
    assert res.exit_code == 1 and "dof must be one of" in res.output
