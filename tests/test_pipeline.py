"""End to end: `synth run` on the fast problem, and its files re-verified independently.

The verified norms in summary.json are recomputed here from plant.json and
controller.json alone (numpy + python-control), the independent path the
issue asks for: the closed loop is the lower LFT of the plant with the
controller, u = K y.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import control
import numpy as np
import pytest
from typer.testing import CliRunner

import synth.cli as cli
from synth.cli.run import EXIT_MISSES_SPEC

ROOT = Path(__file__).resolve().parents[1]
FAST = ROOT / "problems" / "fast.yaml"


#: a hand-written limit of the fast problem at load 1 (the limit is the spec's: the default problem's)
LIMIT_VALUE = 0.78


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from synth.benchmark.config import load_config
    from synth.benchmark.evaluate import evaluate
    from synth.benchmark.limit import LimitProblem
    from synth.results import to_jsonable

    # the passive loaded weighted cabin RMS, recomputed (docs/benchmark.md §7 prints 1.012)
    PASSIVE_LOADED = evaluate(None, loads=(1.0,), roads=("minor",), pulses=()).figure(
        "rms_acc_cabin_w", load=1.0, road="minor").value

    out = tmp_path_factory.mktemp("fast_run")
    limits = tmp_path_factory.mktemp("limits")
    problem = LimitProblem.from_config(load_config(FAST), load=1.0)
    record = {"problem": {k: getattr(problem, k) for k in problem.__dataclass_fields__ if k != "road_filter"},
              "value": LIMIT_VALUE, "passive": PASSIVE_LOADED, "verification": {"passed": True}}
    (limits / "fast_load1").mkdir()
    (limits / "fast_load1" / "limit.json").write_text(json.dumps(to_jsonable(record)))
    (limits / "broken").mkdir()
    (limits / "broken" / "limit.json").write_text("{not json")
    cli._register()
    res = CliRunner().invoke(cli.app, ["run", str(FAST), "--out", str(out), "--limit", str(limits)])
    # the fast design (4-DOF design model) is verified but misses pulse limits (rear tire lift-off,
    # force): exit 4, not 0; a change of that verdict must be a conscious change of this test
    assert res.exit_code == EXIT_MISSES_SPEC, res.output + str(res.exception)
    assert "verdict: VERIFIED, misses at least one limit" in res.output
    return out, res


def _ss(d):
    A = np.asarray(d["A"], float).reshape(-1, len(d["A"]) if d["A"] else 0) if d["A"] else np.zeros((0, 0))
    B = np.asarray(d["B"], float)
    C = np.asarray(d["C"], float)
    D = np.asarray(d["D"], float)
    n = A.shape[0]
    B = B.reshape(n, -1) if n else np.zeros((0, D.shape[1]))
    C = C.reshape(-1, n) if n else np.zeros((D.shape[0], 0))
    return A, B, C, D


def lower_lft(plant: dict, K: dict, w: list[str], z: list[str]):
    """Closed loop w → z of plant.json with controller.json, by matrix algebra (u = K y)."""
    A, B, C, D = _ss(plant)
    ins, outs = plant["inputs"], plant["outputs"]
    iw = [ins.index(s) for s in w]
    iu = [ins.index(s) for s in plant["u"]]
    iz = [outs.index(s) for s in z]
    iy = [outs.index(s) for s in plant["y"]]
    Ak, Bk, Ck, Dk = _ss(K)
    B1, B2 = B[:, iw], B[:, iu]
    C1, C2 = C[iz], C[iy]
    D11, D12, D21, D22 = D[np.ix_(iz, iw)], D[np.ix_(iz, iu)], D[np.ix_(iy, iw)], D[np.ix_(iy, iu)]
    E = np.linalg.inv(np.eye(len(iu)) - Dk @ D22)
    F = np.linalg.inv(np.eye(len(iy)) - D22 @ Dk)
    Acl = np.block([[A + B2 @ E @ Dk @ C2, B2 @ E @ Ck], [Bk @ F @ C2, Ak + Bk @ F @ D22 @ Ck]])
    Bcl = np.vstack([B1 + B2 @ E @ Dk @ D21, Bk @ F @ D21])
    Ccl = np.hstack([C1 + D12 @ E @ Dk @ C2, D12 @ E @ Ck])
    Dcl = D11 + D12 @ E @ Dk @ D21
    return control.ss(Acl, Bcl, Ccl, Dcl)


def test_run_writes_every_file(run_dir):
    out, res = run_dir
    for name in ("summary.json", "plant.json", "controller.json", "controller.mat", "report.md",
                 "synth_ctrl.h", "synth_ctrl.c", "order.png"):
        assert (out / name).is_file(), name
    assert list(out.glob("comfort_load*.png")) and list(out.glob("pulse_*.png"))
    assert "verdict" in res.output


def test_summary_records_reproducibility_data(run_dir):
    out, _ = run_dir
    s = json.loads((out / "summary.json").read_text())
    assert len(s["config_hash"]) == 16
    assert s["versions"]["cvxpy"] and s["versions"]["control"]
    assert s["solver"]["name"] == "CLARABEL" and s["solver"]["tol"] > 0
    assert s["controller"]["n_c"] <= 14
    Ts, nc = s["controller"]["Ts"], s["controller"]["n_c"]
    assert Ts >= 0.002 + 0.00004 * nc**2 - 1e-12 and Ts <= 0.01  # eq. 4 (docs/benchmark.md §5)
    assert s["delay_check"]["stable"] is True
    assert s["evaluation"]["figures"]


def test_verified_norms_recomputed_from_files(run_dir):
    """Bound ≥ verified, and verified = our own recomputation from the written files."""
    out, _ = run_dir
    s = json.loads((out / "summary.json").read_text())
    plant = json.loads((out / "plant.json").read_text())
    ctrl = json.loads((out / "controller.json").read_text())
    for obj in s["objectives"]:
        assert obj["kind"] == "h2"
        cl = lower_lft(plant, ctrl["full"], obj["w"], obj["z"])
        assert np.max(np.linalg.eigvals(cl.A).real) < 0
        h2 = float(control.norm(cl, 2))
        assert h2 == pytest.approx(obj["verified"], rel=1e-4)
        assert obj["bound"] >= obj["verified"] * (1 - 1e-6)
        # the reduced controller keeps the design-plant loop stable (its figures are the evaluation's)
        clr = lower_lft(plant, ctrl["reduced"], obj["w"], obj["z"])
        assert np.max(np.linalg.eigvals(clr.A).real) < 0


def test_discrete_controller_file_is_tustin_of_reduced(run_dir):
    out, _ = run_dir
    ctrl = json.loads((out / "controller.json").read_text())
    Kd, Kr = ctrl["discrete"], ctrl["reduced"]
    Ts = Kd["dt"]
    A, B, C, D = _ss(Kr)
    sys_d = control.c2d(control.ss(A, B, C, D), Ts, method="tustin")
    Ad, Bd, Cd, Dd = _ss(Kd)
    # compare frequency responses (a realization is unique only up to a state transform)
    for w in (1.0, 10.0, 60.0, 200.0):
        z = np.exp(1j * w * Ts)
        g1 = Cd @ np.linalg.solve(z * np.eye(Ad.shape[0]) - Ad, Bd) + Dd
        g2 = control.evalfr(sys_d, z)
        assert np.allclose(g1, np.asarray(g2).reshape(g1.shape), rtol=1e-6, atol=1e-9)


def test_comfort_improves_over_passive(run_dir):
    """The fast design must beat the passive truck on the weighted cabin RMS (docs/benchmark.md §7: 1.012)."""
    out, _ = run_dir
    s = json.loads((out / "summary.json").read_text())
    figs = [f for f in s["evaluation"]["figures"]
            if f["name"] == "rms_acc_cabin_w" and f["road"] == "minor" and f["load"] == 1.0]
    assert figs
    for f in figs:
        assert f["passive_value"] == pytest.approx(1.012, abs=5e-4)  # to the printed digits
        assert f["value"] < f["passive_value"]


def test_run_reports_share_of_attainable_improvement(run_dir):
    """`--limit`: summary.json, report.md and the terminal set the realized design beside the limit."""
    out, res = run_dir
    s = json.loads((out / "summary.json").read_text())
    (entry,) = s["attainable"]["entries"]
    assert entry["load"] == 1.0 and entry["limit"] == LIMIT_VALUE and entry["verified"] is True
    fig = next(f for f in s["evaluation"]["figures"] if f["form"] == "discrete" and f["name"] == "rms_acc_cabin_w"
               and f["road"] == "minor" and f["load"] == 1.0)
    share = (fig["passive_value"] - fig["value"]) / (fig["passive_value"] - LIMIT_VALUE)
    assert entry["fraction"]["discrete"] == pytest.approx(share, rel=1e-12)
    assert entry["design"]["full"] is None  # fast.yaml evaluates the reduced and discrete forms only
    assert f"load 1: realized design reaches {100 * share:.0f} % of the attainable comfort improvement" in res.output
    assert "fast_load1" in res.output
    assert "broken/limit.json: not valid JSON" in res.output  # one warning, the run went on
    report = (out / "report.md").read_text()
    assert "## Limit of performance" in report and f"({100 * share:.0f} %)" in report


def test_bad_config_gives_one_clear_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\ntruck: {lod: 1.0}\nobjectives: [{kind: h2, z: [comfort], weight: 1}]\n")
    cli._register()
    res = CliRunner().invoke(cli.app, ["run", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 1
    assert "truck.lod" in res.output and "unknown key" in res.output
    assert not (tmp_path / "o").exists()


def test_missing_file(tmp_path):
    cli._register()
    res = CliRunner().invoke(cli.app, ["run", str(tmp_path / "none.yaml")])
    assert res.exit_code == 1 and "does not exist" in res.output


def test_headline_comfort_figure_recomputed_independently(run_dir):
    """The fast run's headline figure (reduced controller, loaded, minor road: weighted cabin RMS) recomputed
    from controller.json alone on the 10-DOF truck, by a path that shares nothing with synth.benchmark.evaluate but the
    truck model and the Table 4 weight: python-control frequency responses, the eq. 2 PSD written out here,
    exact axle delays, a uniform grid (trapezoid) and the 12-bit noise of every measurement.

    Error bound of this recomputation: halving the grid step (0.05 -> 0.025 rad/s) changes it by 2e-7
    relative; the part above 2π·300 rad/s is 5e-13 of the variance (both measured).  The evaluation
    integrates its grid (200 points/decade, 16 per trailer-delay period) by the trapezoidal rule
    (synth.lti.response.quadrature_weights): 1.1e-5 relative on this figure, measured as its difference to
    Simpson's O(h⁴) rule on the same grid.  So rel 2e-5 (the sum, rounded up).
    """
    from synth.benchmark.comfort import vertical_weight
    from synth.benchmark.params import TruckParameters
    from synth.benchmark.truck import truck_model
    from synth.benchmark.spec import measurement_quantizers

    out, _ = run_dir
    s = json.loads((out / "summary.json").read_text())
    (fig,) = [f for f in s["evaluation"]["figures"] if f["name"] == "rms_acc_cabin_w" and f["form"] == "reduced"
              and f["road"] == "minor" and f["load"] == 1.0 and f["v"] == 25.0]
    K = json.loads((out / "controller.json").read_text())["reduced"]
    assert K["convention"] == "u = K y" and K["dt"] == 0.0
    Ksys = control.ss(*_ss(K))
    p, v = TruckParameters.loaded(), 25.0
    G = truck_model(p, active=True)
    ins, outs = list(G.input_labels), list(G.output_labels)
    iw = [ins.index(x) for x in ("w_front", "w_rear", "w_trailer")]
    iu, iz = ins.index("u"), outs.index("acc_cabin")
    iy = [outs.index(x) for x in K["inputs"]]
    tau_r, tau_t = (p.a + p.b) / v, (p.a + p.c + p.e) / v  # 3.5 m and 10.4 m behind the front axle
    W = control.ss(vertical_weight())

    def transfer(w):
        Gf = control.frequency_response(G, w).complex  # (outputs, inputs, ω)
        Kf = control.frequency_response(Ksys, w).complex[0]  # (measurements, ω)
        Wf = control.frequency_response(W, w).complex.reshape(-1)
        r = np.stack([np.ones_like(w), np.exp(-1j * w * tau_r), np.exp(-1j * w * tau_t)])
        Gzw, Gzu = np.sum(Gf[iz][iw] * r, axis=0), Gf[iz][iu]
        Gyw, Gyu = np.sum(Gf[iy][:, iw] * r[None], axis=1), Gf[iy][:, iu]
        S = 1.0 / (1.0 - np.sum(Kf * Gyu, axis=0))  # u = K (y + n)
        return (Gzw + Gzu * S * np.sum(Kf * Gyw, axis=0)) * Wf, (Gzu * S)[None] * Kf * Wf[None]

    phi0, k = 18.8e-6, 2.5  # Table 1, minor road
    w = np.append(np.arange(0.1 * v, 2 * np.pi * 300, 0.05), 2 * np.pi * 300)
    Tr, _ = transfer(w)
    road = np.trapezoid(np.abs(Tr) ** 2 * phi0 * v ** (k - 1) * w ** (-k), w)
    wt = np.geomspace(2 * np.pi * 300, 1e5, 2000)
    Trt, _ = transfer(wt)
    road += np.trapezoid(np.abs(Trt) ** 2 * phi0 * v ** (k - 1) * wt ** (-k), wt)
    # 12-bit noise: two-sided intensity lsb²/12 · 0.002 s, white in |ω| <= π/0.002 (variance N·band/π)
    qs = measurement_quantizers()
    wn = np.concatenate([np.geomspace(1e-3, 0.1 * v, 400)[:-1], np.arange(0.1 * v, np.pi / 0.002, 0.05)])
    _, Tn = transfer(wn)
    noise = sum(qs[m].noise_variance * 0.002 * np.trapezoid(np.abs(Tn[i]) ** 2, wn)
                for i, m in enumerate(K["inputs"])) / np.pi
    assert math.sqrt(road + noise) == pytest.approx(fig["value"], rel=2e-5)
    assert fig["value"] < 0.8 * fig["passive_value"]  # the fast design: about -24 % on the passive truck
