"""Tests of synth.benchmark.limit: the convex Youla limit of performance.

Default tests use small bases (3-8 poles per channel), coarse grids and a subset of the pulses; the
full-size case (30 poles, every pulse, loaded) is marked slow.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import scipy.linalg

from synth.benchmark.evaluate import MEASUREMENTS

from synth.lti.response import frequency_response
from synth.exceptions import DimensionError, ParameterError, SignalError
from synth.benchmark.limit import (
    LimitProblem,
    OrthonormalBasis,
    full_information_h2,
    laguerre,
    limit,
    nominal_controller,
    prepare,
    solve_limit,
    takenaka_malmquist,
    youla_controller,
)
from synth.benchmark.limit.frequency import _frequency_maps, _road_vector, _signal_maps
from synth.benchmark.params import TruckParameters
from synth.benchmark.truck import truck_model

COARSE = dict(points_per_decade=50, points_per_period=6, dt_max=1e-3)


def _solve(problem: LimitProblem, n: int = 4, verify: bool = False, **grid):
    data = prepare(problem, takenaka_malmquist(n), **{**COARSE, **grid})
    return solve_limit(data, verify=verify)


def _random_theta(rng: np.random.Generator, n: int, size: float = 0.3) -> np.ndarray:
    scale = np.array([1e5 / 0.15, 1e5 / 0.15, 400.0, 400.0])
    return rng.normal(size=(4, n)) * scale[:, None] * size


# ------------------------------------------------------------------------------ basis
@pytest.mark.parametrize("basis", [takenaka_malmquist(7), laguerre(5, 20.0), OrthonormalBasis((1.0, 1.0, 50.0))])
def test_basis_orthonormal_and_realized(basis):
    # H2 orthonormality: C P C^T = I for the controllability Gramian of the cascade
    A, B, C = basis.state_space()
    P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    assert np.allclose(C @ P @ C.T, np.eye(basis.size), atol=1e-10)
    w = np.array([0.1, 3.0, 60.0, 900.0])
    ss_resp = frequency_response(control.ss(A, B, C, 0), 1j * w)[:, :, 0]
    assert np.allclose(ss_resp, basis.response(1j * w), rtol=1e-10, atol=1e-12)
    # quadrature check of orthonormality from the product formula (independent of the state space)
    # (ω = c tan θ maps the whole axis onto (-π/2, π/2); the integrand stays bounded)
    c = math.sqrt(min(basis.poles) * max(basis.poles))
    th = np.linspace(-math.pi / 2, math.pi / 2, 400_001)[1:-1]
    om = c * np.tan(th)
    phi = basis.response(1j * om)
    dw = c / np.cos(th) ** 2 * (th[1] - th[0])
    gram = (phi.conj().T * dw) @ phi / (2 * math.pi)
    assert np.allclose(gram.real, np.eye(basis.size), atol=1e-3)


def test_basis_bad_input():
    with pytest.raises(ParameterError, match="basis size"):
        takenaka_malmquist(0)
    with pytest.raises(ParameterError, match="pole range"):
        takenaka_malmquist(4, 10.0, 1.0)
    with pytest.raises(ParameterError, match="positive real"):
        OrthonormalBasis((1.0, -2.0))


def test_problem_bad_input():
    with pytest.raises(ParameterError, match="load fraction"):
        LimitProblem(load=1.3)
    with pytest.raises(ParameterError, match="unknown pulse"):
        LimitProblem(pulses=("gigantic",))
    with pytest.raises(DimensionError, match="one intensity per measurement"):
        LimitProblem(noise=(1e-12, 1e-12))
    with pytest.raises(SignalError, match="rms_bounds"):
        LimitProblem(rms_bounds=(("acc_cabin", 1.0),))
    with pytest.raises(ParameterError, match="noise_force_rms"):
        LimitProblem(noise_force_rms=-1.0)
    with pytest.raises(ParameterError, match="basis must be"):
        limit(LimitProblem(pulses=()), basis="ten")
    with pytest.raises(ParameterError, match="problem must be"):
        limit({"load": 1.0})


def test_problem_from_config():
    from synth.benchmark.config import load_config

    cfg = load_config("problems/default.yaml")
    p = LimitProblem.from_config(cfg, load=0.0)
    assert p.load == 0.0 and p.v == cfg.speed and p.road == "minor"
    # 12-bit, ±0.15 m: σ² = LSB²/12 · 0.002 s (synth.realize.quantize.noise_intensity)
    lsb = 0.3 / 4096
    assert p.noise[0] == pytest.approx(lsb**2 / 12 * 0.002, rel=1e-9)
    assert LimitProblem().noise == pytest.approx(p.noise)


# ------------------------------------------------------------------------------ affine formula
def test_nominal_controller_stabilizes_and_emulates_damper():
    for params in (TruckParameters.loaded(), TruckParameters.unloaded()):
        K0 = nominal_controller(params)
        # at low frequency: -b_sr s on the rear deflection (the passive damper)
        k = frequency_response(K0, np.array([1j]))[0, 0]
        assert k[1] == pytest.approx(-params.b_sr * 200.0 * 1j / (1j + 200.0), rel=1e-12)
        assert abs(k[1] / (-params.b_sr * 1j) - 1) < 1e-2
        assert np.all(k[[0, 2, 3]] == 0)
        from synth.benchmark.limit.youla import _nominal_loop

        nl = _nominal_loop(truck_model(params), K0)
        assert np.max(np.linalg.eigvals(nl["A"]).real) < -0.1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_affine_formula_equals_realized_loop(seed):
    """z = T_zw + T_zv Q T_ew (and the noise maps) equal the closed loop of the realized K(Q)."""
    rng = np.random.default_rng(seed)
    params = TruckParameters.at_load([1.0, 0.0, 0.5][seed])
    G = truck_model(params)
    K0 = nominal_controller(params)
    basis = takenaka_malmquist(5)
    theta = _random_theta(rng, 5)
    K = youla_controller(G, K0, basis, theta)
    w = np.geomspace(2.5, 1500.0, 37)
    r = _road_vector(LimitProblem(), params, w)
    fm = _frequency_maps(G, K0, r, w)
    Q = np.einsum("ik,nk->ni", theta, basis.response(1j * w))
    # realized loop by plain direct solves, independent of the affine formula
    Kj = frequency_response(K, 1j * w)[:, 0, :]
    Gj = frequency_response(G, 1j * w)
    names = list(G.output_labels)
    iy = [names.index(m) for m in MEASUREMENTS]
    S = 1.0 / (1.0 - np.einsum("nk,nk->n", Kj, Gj[:, iy, 3]))
    Gw = np.einsum("npk,nk->np", Gj[:, :, :3], r)
    u_w = S * np.einsum("nk,nk->n", Kj, Gw[:, iy])
    for sig in ("acc_cabin_w", "defl_susp_rear", "defl_tire_trailer", "force_actuator"):
        zr, zn, zv = _signal_maps(fm, sig)
        aff_r = zr + zv * np.einsum("ni,ni->n", Q, fm.E_w)
        aff_n = zn + zv[:, None] * np.einsum("ni,nij->nj", Q, fm.E_n)
        if sig == "force_actuator":
            real_r, real_n = u_w, S[:, None] * Kj
        else:
            i = names.index(sig.removesuffix("_w"))
            f = fm.Wv if sig.endswith("_w") else 1.0
            real_r = (Gw[:, i] + Gj[:, i, 3] * u_w) * f
            real_n = Gj[:, i, 3][:, None] * S[:, None] * Kj * (f[:, None] if sig.endswith("_w") else 1.0)
        assert np.allclose(aff_r, real_r, rtol=1e-7, atol=1e-12 * np.abs(real_r).max())
        assert np.allclose(aff_n, real_n, rtol=1e-7, atol=1e-9 * np.abs(real_n).max())
    # the realized K(Q) stabilizes: the loop holds the nominal poles twice, all stable
    from synth.lti.plant import close_loop

    cl = close_loop(G, K, iy)
    assert np.max(np.linalg.eigvals(np.asarray(cl.A)).real) < 0


def test_youla_controller_bad_theta():
    p = TruckParameters.loaded()
    with pytest.raises(DimensionError, match="theta"):
        youla_controller(truck_model(p), nominal_controller(p), takenaka_malmquist(3), np.zeros((4, 4)))


# ------------------------------------------------------------------------------ the limit
@pytest.fixture(scope="module")
def small_limit():
    """Loaded truck, 4 poles per channel, three pulses, verified by synth.benchmark.evaluate."""
    prob = LimitProblem(pulses=("small", "medium", "huge"))
    return limit(prob, basis=(3, 4), grid=COARSE, verify=True, tighten_rounds=0)


def test_limit_beats_passive_and_is_verified(small_limit):
    r = small_limit
    # docs/benchmark.md §7: passive loaded weighted cabin RMS 1.012 m/s² (minor road, 25 m/s)
    assert r.passive == pytest.approx(1.012, abs=1e-3)
    # the passive damper (≈ the nominal Q = 0) is feasible: the limit is no worse
    assert r.value <= r.passive
    assert r.value <= r.nominal
    # a sanity band for 4 poles on a coarse grid (the converged figure is ~23 %, docs/benchmark.md §7 and
    # the slow test); 4.8 % since the measurement noise is integrated down to 1e-3 rad/s as in the
    # evaluation (before: from 0.1 v, blind to low-frequency accelerometer gain)
    assert 0.03 < r.improvement < 0.5
    v = r.verification
    assert v.stable and v.max_pole_real < 0
    assert v.comfort_mismatch < 0.01
    assert v.worst_peak_ratio <= 1.01
    assert v.worst_sigma_ratio <= 1.01
    # the verdict has no pass tolerance (a limit holds iff its margin is >= 0, as in the evaluation):
    # this coarse-grid design may miss a peak by up to the 1 % grid error above, and is then not passed
    assert v.passed == (v.worst_peak_ratio <= 1.0 and v.worst_sigma_ratio <= 1.0 and v.comfort_mismatch <= v.tol)
    assert len(r.history) == 2 and r.history[-1].n_poles == 4
    # nested pole sets (geomspace of 3 ⊂ of 5 would be nested; 3 and 4 are not): report only
    assert all(h.value > 0 for h in r.history)
    assert r.active, "some constraint must bind at a limit of performance"
    # binding at the bound the design used: the spec bound, tightened by DESIGN_MARGIN on the
    # stochastic and force bounds (so the independent verification holds on finer grids)
    from synth.benchmark.limit import DESIGN_MARGIN, PEAK_MARGIN

    assert all(a.ratio > 0.99 * (1 - max(DESIGN_MARGIN, PEAK_MARGIN)) for a in r.active)
    assert "binding constraints" in r.summary()


def test_affine_pulse_peaks_match_realized_simulation(small_limit):
    """Stored affine pulse responses (design grid) vs synth.benchmark.evaluate's simulation of K(Q)."""
    r = small_limit
    data, ev = r.data, r.verification.evaluation
    x = (r.coefficients / data.scale[:, None]).ravel()
    for pd in data.pulses:
        z = pd.z0 + pd.Z @ x
        for j, s in enumerate(("defl_susp_rear", "defl_tire_rear", "defl_tire_trailer")):
            from synth.benchmark.limit import PEAK_SIGNALS

            k = PEAK_SIGNALS.index(s)
            ext = ev.figure(f"peak_{s}_ext", load=1.0, pulse=pd.pulse).value
            comp = ev.figure(f"peak_{s}_comp", load=1.0, pulse=pd.pulse).value
            assert z[k].max() == pytest.approx(ext, rel=0.01, abs=2e-4)
            assert z[k].min() == pytest.approx(comp, rel=0.01, abs=2e-4)


def test_verified_excess_is_removed_by_tightened_margins(small_limit):
    """The coarse design grid lets a verified pulse peak exceed its limit; re-solving with that limit's
    margin raised by the excess (limit(..., tighten_rounds)) removes it at a comfort cost, never a gain."""
    from synth.benchmark.limit.drivers import tightened

    r0 = small_limit
    ver0 = r0.verification
    data, changed = tightened(r0.data, ver0.evaluation)
    if ver0.worst_peak_ratio <= 1.0:
        assert changed == []
        pytest.skip("the coarse design already verifies strictly")
    assert changed and all("margin" in c for c in changed)
    # only the exceeded limits move, and only up
    moved = 0
    for pd0, pd1 in zip(r0.data.pulses, data.pulses):
        assert np.all(pd1.margin_upper >= pd0.margin_upper) and np.all(pd1.margin_lower >= pd0.margin_lower)
        moved += int(np.sum(pd1.margin_upper > pd0.margin_upper) + np.sum(pd1.margin_lower > pd0.margin_lower))
    assert moved == len(changed)
    r1 = solve_limit(data, verify=True)
    assert r1.value >= r0.value * (1 - 1e-6)  # a tighter problem never improves the optimum
    assert r1.verification.worst_peak_ratio < ver0.worst_peak_ratio


def test_tightening_a_bound_never_helps():
    base = LimitProblem(pulses=("medium",))
    r0 = _solve(base)
    r1 = _solve(LimitProblem(pulses=("medium",), force_limit=80e3))
    r2 = _solve(LimitProblem(pulses=("medium",), k_sigma=3.5))
    assert r1.value >= r0.value * (1 - 1e-6)
    assert r2.value >= r0.value * (1 - 1e-6)
    # the force bound binds when tightened
    assert any(a.name == "peak_force_actuator" for a in r1.active)


def test_noise_force_bound_binds_when_it_should():
    loose = _solve(LimitProblem(pulses=(), noise_force_rms=1e6))
    tight = _solve(LimitProblem(pulses=(), noise_force_rms=400.0))
    assert loose.values["noise_force_rms"] > 400.0  # the loose design uses more noise force ...
    assert not any(a.name == "noise_force_rms" for a in loose.active)
    assert any(a.name == "noise_force_rms" for a in tight.active)  # ... so the bound must bind
    assert tight.values["noise_force_rms"] <= 400.0 * (1 + 1e-6)
    assert tight.value >= loose.value * (1 - 1e-6)


def test_nested_bases_monotone():
    # geomspace(0.3, 1000, 4) ⊂ geomspace(0.3, 1000, 7): the larger span can only do better
    prob = LimitProblem(pulses=())
    v4 = _solve(prob, 4).value
    v7 = _solve(prob, 7).value
    assert v7 <= v4 * (1 + 1e-6)


def _rational_road() -> control.StateSpace:
    from synth.benchmark.road import road_variance

    a, b = 2.5, 150.0
    F0 = control.ss(control.tf([a * b], [1.0, a + b, a * b]))
    v0 = a * b / (2 * (a + b))  # ∫|F0|²dω/π for F0 = ab/((s+a)(s+b)): ab / (2(a+b))
    return F0 * math.sqrt(road_variance("minor", 25.0) / v0)


def test_youla_limit_not_below_full_information_h2():
    """RMS-only problem on a rational road: output-feedback limit ≥ full-information H2 optimum."""
    bounds = (("force_actuator", 26e3), ("defl_tire_rear", 0.004), ("defl_susp_rear", 0.02))
    prob = LimitProblem(road_filter=_rational_road(), pade_order=2, pulses=(), k_sigma=None,
                        rms_bounds=bounds, omega_min=0.05, noise_force_rms=None)
    fi = full_information_h2(prob)
    r = _solve(prob, 8, points_per_period=8)
    # grid error of the Youla value ~1e-4 (tails of the ω^-4 road beyond the grid are negligible)
    assert r.value >= fi * (1 - 1e-3)
    assert r.value <= fi * 1.05  # and not far above it (output feedback with noise, 8 poles)
    for name, b in bounds:
        assert r.values[f"rms_{name}"] <= b * (1 + 1e-6)


def test_full_information_needs_rational_road():
    with pytest.raises(ParameterError, match="road_filter"):
        full_information_h2(LimitProblem())


# ------------------------------------------------------------------------------ full size
@pytest.mark.slow
def test_full_size_loaded_limit_and_realization():
    from synth.benchmark.limit import realize_limit

    r = limit(LimitProblem(), basis=(20, 30), verify=True)
    v = r.verification
    # the strict verdict: a record passes iff every verified peak and k-sigma ratio is <= 1.  The continuous
    # design model holds the pulses on its stored time grid; against the verification's finer grid and longer
    # horizon its peaks err by up to 0.6 % (measured: 1.0040 x the limit, rear tire on the medium pulse, at
    # 20/30 poles with the 0.2 % PEAK_MARGIN). The re-solves with tightened margins (limit(...,
    # tighten_rounds=3)) removed it on every committed 20-pole record, but not here at 30 poles (measured:
    # 1.0009 on the same peak, its next tightening infeasible, the design before it kept): the test holds
    # the model to its stated error and the verdict to the strict rule
    assert v.stable and v.comfort_mismatch < v.tol
    assert v.worst_peak_ratio <= 1.006
    assert v.passed == (v.worst_peak_ratio <= 1.0 and v.worst_sigma_ratio <= 1.0)
    assert len(r.history) <= 2 + 3
    # docs/benchmark.md §7 guide: ≈ 24 % loaded (independent computation, 30 real poles per channel)
    assert 0.18 < r.improvement < 0.30
    names = {a.name for a in r.active}
    assert "peak_force_actuator" in names
    # what survives is reported, not promised: the Youla controller does not reduce to 14 states with
    # its guarantees (docs/limit.md, "What survives realization"; the committed
    # results/limit/default_load*/limit.json record the same error), and that is said as such
    from synth.exceptions import RealizationError

    with pytest.raises(RealizationError, match=r"max_order = 14 keeps the loop stable"):
        realize_limit(r)


# ------------------------------------------------------------------------------ CLI
def _cli(args):
    from typer.testing import CliRunner

    from synth.cli import _register, app

    _register()
    return CliRunner().invoke(app, args)


def test_cli_bad_input():
    assert _cli(["limit", "does-not-exist.yaml"]).exit_code == 1
    r = _cli(["limit", "problems/default.yaml", "--basis", "a,b"])
    assert r.exit_code != 0 and "--basis" in r.output


@pytest.mark.slow
def test_cli_end_to_end(tmp_path):
    import json

    r = _cli(["limit", "problems/default.yaml", "--basis", "3", "--out", str(tmp_path)])
    assert r.exit_code in (0, 3), r.output
    out = json.loads((tmp_path / "limit.json").read_text())
    assert out["value"] < out["passive"]
    assert (tmp_path / "controller_limit.json").exists()
