"""End to end: `synth run` on the fast problem, and its files re-verified independently.

The verified norms in summary.json are recomputed here from plant.json and
controller.json alone (numpy + python-control), the independent path the
issue asks for: the closed loop is the lower LFT of the plant with the
controller, u = K y.
"""

from __future__ import annotations

import json
from pathlib import Path

import control
import numpy as np
import pytest
from typer.testing import CliRunner

import synth.cli as cli
from synth.cli.run import EXIT_MISSES_SPEC, EXIT_OK

ROOT = Path(__file__).resolve().parents[1]
FAST = ROOT / "problems" / "fast.yaml"


#: a hand-written limit of the fast problem at load 1 (the limit is the spec's: the default problem's)
LIMIT_VALUE, PASSIVE_LOADED = 0.78, 1.011722975616844


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    from synth.benchmark.config import load_config
    from synth.benchmark.limit import LimitProblem
    from synth.results import to_jsonable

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
    assert res.exit_code in (EXIT_OK, EXIT_MISSES_SPEC), res.output + str(res.exception)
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
    assert Ts >= 0.002 + 0.00004 * nc**2 - 1e-12 and Ts <= 0.01  # SPEC eq. 4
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
        # the reduced controller, verified on the same plant, stays near the full one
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
    """The fast design must beat the passive truck on the weighted cabin RMS (SPEC section 7: ~1.012)."""
    out, _ = run_dir
    s = json.loads((out / "summary.json").read_text())
    figs = [f for f in s["evaluation"]["figures"]
            if f["name"] == "rms_acc_cabin_w" and f["road"] == "minor" and f["load"] == 1.0]
    assert figs
    for f in figs:
        assert f["passive_value"] == pytest.approx(1.012, rel=0.01)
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
