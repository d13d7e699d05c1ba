"""Scheduled controllers K(θ) (synth.synthesis.scheduled): interpolation, bad input, stability certificate."""

from __future__ import annotations

from types import SimpleNamespace

import control
import numpy as np
import pytest

from synth.exceptions import DimensionError, ParameterError, RealizationError
from synth.lti.sampled import sampled_loop, spectral_radius
from synth.synthesis.scheduled import ScheduledController, certify_stability, modal_matrix, modal_parameters

TS = 0.01


def _oscillator(k: float = 1.0) -> control.StateSpace:
    """A mass on a spring of stiffness `k` (1/s²), position and velocity measured, force and disturbance in."""
    return control.ss([[0, 1], [-k, -0.1]], [[0, 0], [1, 1]], np.eye(2), np.zeros((2, 2)),
                      inputs=["w", "u"], outputs=["p", "v"])


def _vertex(blocks, rng, ny=2):
    n = sum(blocks)
    a = []
    for b in blocks:
        a += [rng.uniform(-0.9, 0.9)] if b == 1 else [rng.uniform(0.3, 0.6), rng.uniform(0.1, 0.3)]
    A = modal_matrix(blocks, np.array(a))
    return control.ss(A, rng.normal(size=(n, ny)), np.ones((1, n)), rng.normal(size=(1, ny)), TS,
                      inputs=["p", "v"], outputs=["u"])


def test_vertices_are_the_vertex_designs_and_interpolation_is_linear():
    rng = np.random.default_rng(1)
    blocks = (2, 1)
    K0, K1 = _vertex(blocks, rng), _vertex(blocks, rng)
    Ks = ScheduledController.from_vertices(blocks, [0.0, 1.0], [K0, K1])
    for theta, Kv in ((0.0, K0), (1.0, K1)):
        Kt = Ks.at(theta)
        for m in "ABCD":
            np.testing.assert_array_equal(getattr(Kt, m), getattr(Kv, m))
        z = np.exp(1j * np.array([0.1, 1.0, 2.5]))
        np.testing.assert_allclose(Kt(z), Kv(z), rtol=1e-13)
    x0 = modal_parameters(blocks, K0.A, K0.B, K0.D)
    x1 = modal_parameters(blocks, K1.A, K1.B, K1.D)
    np.testing.assert_allclose(Ks.params(0.3), 0.7 * x0 + 0.3 * x1, rtol=1e-14)
    Ka = ScheduledController.affine(blocks, K0.C, x0, x1 - x0, TS, ["p", "v"], ["u"])
    np.testing.assert_allclose(Ka.at(0.3).A, Ks.at(0.3).A, rtol=1e-14)
    # a piecewise-linear schedule passes through every knot
    Km = ScheduledController.from_vertices(blocks, [0.0, 0.4, 1.0], [K0, K1, K0])
    np.testing.assert_array_equal(Km.at(0.4).B, K1.B)
    np.testing.assert_allclose(Km.params(0.7), 0.5 * x1 + 0.5 * x0, rtol=1e-14)
    assert Ks.batch([0.0, 1.0]).A.shape == (2, 3, 3)


def test_bad_input_is_refused_with_the_rule():
    rng = np.random.default_rng(2)
    K0 = _vertex((1,), rng)
    Ks = ScheduledController.from_vertices((1,), [0.0, 1.0], [K0, K0])
    with pytest.raises(ParameterError, match=r"range \[0.0, 1.0\], got 1.5"):
        Ks.at(1.5)
    with pytest.raises(ParameterError, match="got -0.1"):
        Ks.params(-0.1)
    x = modal_parameters((1,), K0.A, K0.B, K0.D)
    with pytest.raises(ParameterError, match="at least two knots"):
        ScheduledController((1,), K0.C, [0.5], x[None, :], TS, ("p", "v"), ("u",))
    with pytest.raises(ParameterError, match=r"strictly increasing in \[0, 1\]"):
        ScheduledController((1,), K0.C, [0.0, 1.2], np.vstack([x, x]), TS, ("p", "v"), ("u",))
    # the benchmark's realization rule (eq. 4) is the application's check, not the toolkit type's
    from synth.benchmark.schedule import check_realizable

    with pytest.raises(RealizationError, match="must be <= 14"):
        check_realizable(ScheduledController((1,) * 15, np.ones((1, 15)), [0, 1], np.zeros((2, 15 + 30 + 2)), 0.01,
                                             ("p", "v"), ("u",)))
    with pytest.raises(RealizationError, match="faster than eq. 4"):
        check_realizable(ScheduledController((2,) * 5, np.ones((1, 10)), [0, 1], np.zeros((2, 10 + 20 + 2)), 0.002,
                                             ("p", "v"), ("u",)))
    with pytest.raises(ParameterError, match="positive finite sample time"):
        ScheduledController((1,), K0.C, [0, 1], np.vstack([x, x]), -1.0, ("p", "v"), ("u",))
    with pytest.raises(DimensionError, match=r"X must have shape \(2, 5\)"):
        ScheduledController((1,), K0.C, [0, 1], np.zeros((2, 4)), TS, ("p", "v"), ("u",))
    with pytest.raises(ParameterError, match="blocks must be 1 or 2"):
        ScheduledController((3,), np.ones((1, 3)), [0, 1], np.zeros((2, 3 + 6 + 2)), TS, ("p", "v"), ("u",))
    with pytest.raises(ParameterError, match="not in the real modal form"):
        modal_parameters((2,), np.array([[0.5, 0.1], [0.2, 0.5]]), np.zeros((2, 2)), np.zeros((1, 2)))
    with pytest.raises(ParameterError, match="share the fixed C"):
        ScheduledController.from_vertices((1,), [0, 1], [K0, control.ss(K0.A, K0.B, 2 * K0.C, K0.D, TS,
                                                                         inputs=["p", "v"], outputs=["u"])])


def _stabilizing_family():
    """K(θ) with fixed gains on a plant whose stiffness grows with θ (stable at every θ by design)."""
    blocks = (1,)
    x = np.array([0.5, 0.0, 0.0, -2.0, -1.0])  # a decoupled state; u = -2 p - 1 v
    Ks = ScheduledController((1,), np.ones((1, 1)), [0, 1], np.vstack([x, x * [1, 1, 1, 1.5, 1.2]]), TS,
                             ("p", "v"), ("u",))
    return Ks, blocks


def test_certificate_holds_and_agrees_with_an_independent_fine_grid():
    Ks, _ = _stabilizing_family()
    family = lambda t: sampled_loop(_oscillator(1.0 + 3.0 * t), TS, y=["p", "v"], u=["u"])  # noqa: E731
    cert = certify_stability(family, Ks, check_points=101)
    assert cert.certified and not cert.failed
    assert cert.lipschitz_source == "chord x 2"
    assert np.all(cert.contraction < 1.0)
    assert cert.grid[0] == 0.0 and cert.grid[-1] == 1.0
    # independent: eigenvalues on a grid finer than the certificate's and offset from it
    theta = np.linspace(0.0, 1.0, 307)
    rho = [spectral_radius(family(float(t)), Ks.at(float(t))) for t in theta]
    assert max(rho) < 1.0
    assert cert.checked_stable and cert.max_radius == pytest.approx(max(rho), abs=1e-4)
    # a given (proven) Lipschitz bound is used as given: a huge one cannot be covered
    tight = certify_stability(family, Ks, lipschitz=1e6, max_depth=1, check_points=2)
    assert not tight.certified and tight.lipschitz_source == "given"


# two first-order controllers that each stabilize the oscillator; their interpolation does not
_UNSTABLE_X = np.array([[0.63572744, -3.14868474, -2.6582547, -6.12660533, 6.01781768],
                        [-0.75886657, 0.83339485, -1.95819102, -4.28098496, 0.85141962]])


def test_a_family_unstable_between_grid_points_is_caught():
    Ks = ScheduledController((1,), np.ones((1, 1)), [0, 1], _UNSTABLE_X * [1, 3, 3, 3, 3], TS, ("p", "v"), ("u",))
    loop = sampled_loop(_oscillator(), TS, y=["p", "v"], u=["u"])
    rho = [spectral_radius(loop, Ks.at(t)) for t in (0.0, 0.5, 1.0)]
    assert rho[0] < 1.0 and rho[2] < 1.0 and rho[1] > 1.0  # the premise: stable vertices, unstable middle
    cert = certify_stability(lambda t: loop, Ks, grid=[0.0, 1.0], max_depth=5)
    assert not cert.certified
    assert any(a <= 0.5 <= b for a, b in cert.failed)
    assert not cert.checked_stable and cert.max_radius > 1.0
    # every failed cell is where the independent check finds instability or near it; the certified
    # cells are stable on the check grid
    ok_cells = [(a, b) for a, b in zip(cert.grid[:-1], cert.grid[1:]) if not any(a >= f[0] and b <= f[1]
                                                                                 for f in cert.failed)]
    for a, b in ok_cells:
        sel = (cert.check_theta >= a) & (cert.check_theta <= b)
        assert np.all(cert.check_radius[sel] < 1.0)


def test_certificate_refuses_bad_arguments():
    Ks, _ = _stabilizing_family()
    family = lambda t: sampled_loop(_oscillator(), TS, y=["p", "v"], u=["u"])  # noqa: E731
    with pytest.raises(ParameterError, match="grid point must be in the schedule's range"):
        certify_stability(family, Ks, grid=[0.0, 1.5])
    with pytest.raises(ParameterError, match="lipschitz_factor must be >= 1"):
        certify_stability(family, Ks, lipschitz_factor=0.5)
    with pytest.raises(ParameterError, match="substeps must be an integer >= 1"):
        certify_stability(family, Ks, substeps=0)
    with pytest.raises(ParameterError, match="Ts"):
        certify_stability(lambda t: sampled_loop(_oscillator(), 0.02, y=["p", "v"], u=["u"]), Ks)


# ---------------------------------------------------------------------------------------------
# C export of K(θ)
# ---------------------------------------------------------------------------------------------
_MAIN = r"""
#include <stdio.h>
#include "{name}.h"
int main(void)
{{
    {name}_state s;
    {name}_real in[{NY}], out[{NU}];
    double th;
    int N, k, i;
    if (scanf("%lf %d", &th, &N) != 2) return 2;
    if ({name}_init(&s, ({name}_real)th) != 0) {{ printf("range\n"); return 0; }}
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


@pytest.mark.skipif(__import__("shutil").which("cc") is None, reason="no system C compiler (cc)")
@pytest.mark.parametrize("precision", ["double", "float"])
def test_c_export_of_the_schedule_matches_python_at_several_theta(tmp_path, precision):
    import subprocess

    from synth.lti.discretize import delayed
    from synth.realize.export import scheduled_controller_to_c

    rng = np.random.default_rng(5)
    blocks = (2, 2, 1)
    Ks = ScheduledController.from_vertices(blocks, [0.0, 0.25, 1.0], [_vertex(blocks, rng) for _ in range(3)])
    name = "sched_ctrl"
    header, source = scheduled_controller_to_c(Ks, name=name, precision=precision)
    assert f"{name.upper()}_NX 6" in header and f"{name.upper()}_NK 3" in header
    (tmp_path / f"{name}.h").write_text(header)
    (tmp_path / f"{name}.c").write_text(source)
    (tmp_path / "main.c").write_text(_MAIN.format(name=name, NY=2, NU=1))
    exe = tmp_path / "run"
    subprocess.run(["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-o", str(exe),
                    str(tmp_path / "main.c"), str(tmp_path / f"{name}.c")], check=True, capture_output=True, text=True)
    N = 300
    U = np.array([0.01, 10.0])[:, None] * rng.normal(size=(2, N))
    Uc = U.astype(np.float32).astype(float) if precision == "float" else U
    for theta in (0.0, 0.1, 0.25, 0.6, 1.0):
        stdin = f"{theta!r} {N}\n" + "\n".join(" ".join(f"{v:.17g}" for v in U[:, k]) for k in range(N))
        out = subprocess.run([str(exe)], input=stdin, check=True, capture_output=True, text=True).stdout
        yc = np.array([float(v) for v in out.split()])
        yp = control.forced_response(delayed(Ks.at(theta)), T=np.arange(N) * TS, U=Uc).outputs.reshape(-1)
        assert yc[0] == 0.0  # one-sample delay
        tol = 1e-11 if precision == "double" else 2e-5
        np.testing.assert_allclose(yc, yp, rtol=0, atol=tol * np.max(np.abs(yp)))
    out = subprocess.run([str(exe)], input="1.5 1\n0 0\n", check=True, capture_output=True, text=True).stdout
    assert out.strip() == "range"  # theta outside the range is refused by the C code too
    with pytest.raises(ParameterError, match="must be a ScheduledController"):
        scheduled_controller_to_c(Ks.at(0.5))


def test_dict_round_trip_is_exact():
    from synth.realize.export import scheduled_controller_from_dict, scheduled_controller_to_dict

    rng = np.random.default_rng(7)
    blocks = (2, 1)
    Ks = ScheduledController.from_vertices(blocks, [0.0, 1.0], [_vertex(blocks, rng), _vertex(blocks, rng)])
    import json

    back = scheduled_controller_from_dict(json.loads(json.dumps(scheduled_controller_to_dict(Ks))))
    np.testing.assert_array_equal(back.X, Ks.X)
    np.testing.assert_array_equal(back.at(0.37).A, Ks.at(0.37).A)
    with pytest.raises(ParameterError, match="format must be"):
        scheduled_controller_from_dict({**scheduled_controller_to_dict(Ks), "format": "x"})


# ---------------------------------------------------------------------------------------------
# the truck's config
# ---------------------------------------------------------------------------------------------
def _cfg(**over):
    import yaml

    from synth.benchmark.config import deep_merge, parse_config

    base = yaml.safe_load(open("problems/scheduled.yaml", encoding="utf-8"))
    return parse_config(deep_merge(base, over))


def test_config_load_range_and_schedule():
    from synth.exceptions import ConfigError

    cfg = _cfg()
    assert cfg.truck.load_range == (0.0, 1.0) and cfg.truck.nominal_load == 1.0
    assert cfg.schedule.loads == [0.0, 0.25, 0.5, 0.75, 1.0]
    with pytest.raises(ConfigError, match="a schedule needs a load range"):
        _cfg(truck={"load": 1.0})
    with pytest.raises(ConfigError, match="it needs a schedule section"):
        import yaml

        from synth.benchmark.config import parse_config

        base = yaml.safe_load(open("problems/scheduled.yaml", encoding="utf-8"))
        base.pop("schedule")
        parse_config(base)
    with pytest.raises(ConfigError, match="lo < hi"):
        _cfg(truck={"load": [1.0, 0.0]})
    with pytest.raises(ConfigError, match="less than or equal to 1"):
        _cfg(truck={"load": [0.0, 1.5]})
    with pytest.raises(ConfigError, match="outside truck.load's range"):
        _cfg(truck={"load": [0.5, 1.0]})


# ---------------------------------------------------------------------------------------------
# the truck schedule (synth.benchmark.schedule)
# ---------------------------------------------------------------------------------------------
def _fixed_truck_controller():
    import json

    from synth.realize.export import controller_from_dict

    with open("results/h2_default/tuned/controller_tuned.json", encoding="utf-8") as f:
        return controller_from_dict(json.load(f))


def test_start_schedule_is_the_fixed_controller_at_every_theta():
    from synth.benchmark.schedule import start_schedule, tune_scheduled

    K = _fixed_truck_controller()
    Ks, mc = start_schedule(K)
    assert Ks.n == K.nstates == 10 and Ks.Ts == K.dt and Ks.blocks == mc.blocks
    z = np.exp(1j * np.array([0.01, 0.3, 2.0]))
    for theta in (0.0, 0.4, 1.0):
        np.testing.assert_allclose(Ks.at(theta)(z), K(z), rtol=1e-9)
    two = ScheduledController(Ks.blocks, Ks.C, [0.0, 0.5, 1.0], np.vstack([Ks.X[0]] * 3), Ks.Ts, Ks.inputs, Ks.outputs)
    with pytest.raises(ParameterError, match=r"affine in theta on \[0, 1\]"):
        tune_scheduled(two, [])
    with pytest.raises(ParameterError, match="at least one load"):
        tune_scheduled(Ks, [])


@pytest.mark.slow
def test_truck_certificate_of_the_fixed_controller_over_every_load():
    """The committed dual-load design, constant in θ: certified stable on [0, 1] by the proven Taylor
    model (the default of `certify`; a few minutes), and the independent eigenvalue check on 201 loads
    agrees with the evaluation's stability at 0 and 1."""
    from synth.benchmark.schedule import certify, start_schedule, truck_family
    from synth.lti.sampled import spectral_radius as rho_of

    K = _fixed_truck_controller()
    Ks, _ = start_schedule(K)
    cert = certify(Ks)
    assert cert.certified and cert.checked_stable
    assert cert.lipschitz_source == "proven (Taylor model)"
    assert cert.contraction.max() < 1.0
    fam = truck_family(Ks.Ts)
    for theta in (0.0, 0.123, 1.0):
        assert rho_of(fam(theta), K) < 1.0


def test_start_schedule_of_the_committed_tuned_design_is_realizable_and_stable_at_the_five_loads():
    """The constant schedule of results/h2_default/tuned/controller_tuned.json (the committed dual-load design,
    read back): realizable (n_c = 10 at Ts = 6 ms, eq. 4) and stable on the kernel's sampled truck loop at
    the five loads of the schedule (the start of a scheduled tuning)."""
    import json

    from synth.benchmark.schedule import SCHEDULE_LOADS, start_schedule, truck_family
    from synth.lti.sampled import spectral_radius as rho_of
    from synth.realize.export import controller_from_dict

    with open("results/h2_default/tuned/controller_tuned.json", encoding="utf-8") as f:
        K = controller_from_dict(json.load(f))
    Ks, _ = start_schedule(K)
    assert Ks.n == 10 and Ks.Ts == pytest.approx(0.006) and Ks.range == (0.0, 1.0)
    fam = truck_family(Ks.Ts)
    for theta in SCHEDULE_LOADS:
        assert rho_of(fam(theta), Ks.at(theta)) < 1.0


def _committed_schedule():
    import json

    from synth.realize.export import scheduled_controller_from_dict

    with open("results/schedule/scheduled_continued/controller_scheduled.json", encoding="utf-8") as f:
        return scheduled_controller_from_dict(json.load(f))


def test_tune_vertices_refuses_loads_that_do_not_make_a_schedule():
    from types import SimpleNamespace

    from synth.benchmark.schedule import tune_vertices

    Ks = _committed_schedule()
    with pytest.raises(ParameterError, match="at least one load"):
        tune_vertices(Ks, [])
    with pytest.raises(ParameterError, match="distinct"):
        tune_vertices(Ks, [SimpleNamespace(load=0.0), SimpleNamespace(load=0.0)])
    with pytest.raises(ParameterError, match=r"must include the ends of the schedule's range \[0.0, 1.0\]"):
        tune_vertices(Ks, [SimpleNamespace(load=0.0), SimpleNamespace(load=0.5)])


def test_tune_in_a_given_structure_refuses_a_controller_of_another_one():
    """`tune(..., structure=)` needs the controller in that modal structure (the fixed C), and says so."""
    from synth.benchmark.schedule import _modal
    from synth.benchmark.tune import tune

    Ks = _committed_schedule()
    K = _fixed_truck_controller()  # another modal form (its own C)
    with pytest.raises(ParameterError, match="not the structure's fixed C"):
        tune(K, [], structure=_modal(Ks))


def test_vertex_config_form():
    from synth.exceptions import ConfigError

    assert _cfg().schedule.form == "affine"
    import yaml

    from synth.benchmark.config import parse_config

    base = yaml.safe_load(open("problems/scheduled.yaml", encoding="utf-8"))
    base["schedule"]["form"] = "vertex"
    with pytest.raises(ConfigError, match="form"):
        parse_config(base)
    base["schedule"]["form"] = "vertices"
    assert parse_config(base).schedule.form == "vertices"


def test_refined_knots_need_the_vertex_form():
    from synth.benchmark.config import load_config
    from synth.exceptions import ConfigError

    cfg = load_config("problems/scheduled_refine.yaml")
    assert cfg.schedule.form == "vertices" and cfg.schedule.knots == "refine"
    with pytest.raises(ConfigError, match="knots"):
        load_config("problems/scheduled_refine.yaml", overrides={"schedule": {"form": "affine"}})
    with pytest.raises(ConfigError, match="knots"):
        load_config("problems/scheduled_refine.yaml", overrides={"schedule": {"knots": "slsqp"}})


def test_interior_points_reproduce_the_interpolated_schedule_and_bad_settings_are_refused():
    """Each interior RobustPoint of knot l, applied to knot l's parameters, is exactly the schedule's
    parameters at its load (the neighbour held): the refinement bounds the controller that K(θ) is there."""
    from synth.benchmark.config import load_config
    from synth.benchmark.schedule import _interior_points, _modal, tune_vertices
    from synth.benchmark.tune import _structure_params
    from synth.exceptions import ConfigError

    Ks = _committed_schedule()
    thetas = [0.0, 0.25, 0.5, 0.75, 1.0]
    Kv = ScheduledController(Ks.blocks, Ks.C, thetas, np.vstack([Ks.params(t) for t in thetas]) *
                             (1.0 + 0.05 * np.arange(5)[:, None]), Ks.Ts, Ks.inputs, Ks.outputs)  # distinct knots
    mc = _modal(Kv)
    X = [_structure_params(mc, Kv.at(t)) for t in thetas]
    for l in range(5):
        pts = _interior_points(thetas, X, l, 3)
        assert len(pts) == (3 if l in (0, 4) else 6)
        for pt in pts:
            assert thetas[max(l - 1, 0)] < pt.load < thetas[min(l + 1, 4)]
            np.testing.assert_allclose(pt.params(X[l]), Kv.params(pt.load), rtol=1e-12, atol=1e-12)
    assert _interior_points(thetas, X, 2, 0) == []
    probs = [SimpleNamespace(load=t) for t in thetas]
    with pytest.raises(ParameterError, match="interior"):
        tune_vertices(Ks, probs, knots="tune", interior=2)
    with pytest.raises(ParameterError, match="interior"):
        tune_vertices(Ks, probs, knots="refine", interior=-1)
    assert load_config("problems/scheduled_refine.yaml").schedule.interior == 3
    with pytest.raises(ConfigError, match="interior"):
        load_config("problems/scheduled_refine.yaml", overrides={"schedule": {"knots": "tune"}})
    with pytest.raises(ConfigError, match="interior"):
        load_config("problems/scheduled_refine.yaml", overrides={"schedule": {"interior": 40}})
    with pytest.raises(ParameterError, match="order"):
        tune_vertices(Ks, probs, knots="refine", order="up")
    with pytest.raises(ParameterError, match=r"only must name design loads"):
        tune_vertices(Ks, probs, knots="refine", only=[0.3])
    with pytest.raises(ParameterError, match="only"):
        tune_vertices(Ks, probs, knots="tune", only=[0.25])
    with pytest.raises(ParameterError, match="continuation"):
        tune_vertices(Ks, probs, knots="tune", continuation=True)
    with pytest.raises(ConfigError, match="continuation"):
        load_config("problems/scheduled_refine.yaml", overrides={"schedule": {"knots": "tune", "interior": 0,
                                                                             "continuation": True}})
    with pytest.raises(ConfigError, match="order"):
        load_config("problems/scheduled_refine.yaml", overrides={"schedule": {"order": "up"}})


def test_sensitivity_profile_agrees_with_the_refinement_path_and_finds_the_interior_peak():
    """The schedule's |S| by its own path (the certificate's sampled loop) equals the refinement stage's
    (``sampled_plant`` and its slycot norm) at knots and between them; on the session-7 refined vertex
    schedule it finds the interior peak the knots do not show (14.6 at θ = 0.4, docs/schedule.md), while
    every knot is within 2.5."""
    import json

    from synth.benchmark.limit import LimitProblem
    from synth.benchmark.limit.prepare import truck_plants
    from synth.benchmark.limit import input_sensitivity_norm as _sensitivity_peak
    from synth.benchmark.schedule import sensitivity_profile
    from synth.realize.export import scheduled_controller_from_dict

    with open("results/schedule/vertices_refined/controller_scheduled.json", encoding="utf-8") as f:
        Ks = scheduled_controller_from_dict(json.load(f))
    th = [0.0, 0.4, 1.0]
    prof = sensitivity_profile(Ks, th)
    for t, v in zip(th, prof):
        Gd = truck_plants(LimitProblem(load=t).digital(Ks.Ts, max_sensitivity=2.5))[1]
        assert v == pytest.approx(_sensitivity_peak(Ks.at(t), Gd), rel=1e-6)
    assert prof[1] == pytest.approx(14.59, abs=0.01)
    assert np.all(sensitivity_profile(Ks, list(Ks.knots)) <= 2.5)


@pytest.mark.slow
def test_refined_vertices_keep_one_structure_and_each_knot_is_its_refined_design():
    """knots="refine" (two knots, one step each): one ScheduledController in the start's structure, and
    K(θ_l) is exactly what the refinement stage returns from the start's K(θ_l) at that load."""
    from synth.benchmark.config import load_config
    from synth.benchmark.limit import LimitProblem
    from synth.benchmark.refine import refine_realized
    from synth.benchmark.schedule import _modal, tune_vertices

    Ks = _committed_schedule()
    cfg = load_config("problems/scheduled_refine.yaml")
    probs = [LimitProblem.from_config(cfg, load=L).digital(Ks.Ts, max_sensitivity=None) for L in (1.0, 0.0)]
    res = tune_vertices(Ks, probs, max_iter=1, knots="refine")
    out = res.controller
    assert out.blocks == Ks.blocks and np.array_equal(out.C, Ks.C) and list(out.knots) == [0.0, 1.0]
    assert "refine" in res.optimizer["optimizer"]
    th = 1.0
    ref = refine_realized(res.start.at(th), LimitProblem.from_config(cfg, load=th).digital(Ks.Ts, max_sensitivity=2.5),
                          iterations=1, structure=_modal(res.start))
    np.testing.assert_allclose(out.params(th), out.X[1], rtol=0, atol=0)
    Kr, Kv = ref.controller, out.at(th)
    np.testing.assert_allclose(Kv.A, Kr.A, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(Kv.B, Kr.B, rtol=1e-12, atol=1e-12)
    assert res.comfort[th] == (ref.start.comfort, ref.final.comfort)


@pytest.mark.slow
def test_continuation_falls_back_to_the_knots_own_start_where_the_neighbour_is_unstable():
    """Descending order with continuation on the session-7 refined knots (0 and 1): the θ = 1 knot, designed
    for the loaded truck, is unstable unloaded, so the θ = 0 knot is refined from its own start (its
    start comfort is its own start's), and the messages say so."""
    from synth.benchmark.config import load_config
    from synth.benchmark.limit import LimitProblem
    from synth.benchmark.schedule import tune_vertices
    import json

    from synth.realize.export import scheduled_controller_from_dict

    with open("results/schedule/vertices_refined/controller_scheduled.json", encoding="utf-8") as f:
        Ks = scheduled_controller_from_dict(json.load(f))
    Ks2 = ScheduledController(Ks.blocks, Ks.C, [0.0, 1.0], np.vstack([Ks.params(0.0), Ks.params(1.0)]), Ks.Ts,
                              Ks.inputs, Ks.outputs)
    cfg = load_config("problems/scheduled_refine.yaml")
    probs = [LimitProblem.from_config(cfg, load=L).digital(Ks.Ts, max_sensitivity=None) for L in (0.0, 1.0)]
    lines: list[str] = []
    res = tune_vertices(Ks2, probs, max_iter=1, knots="refine", order="descending", continuation=True,
                        progress=lines.append)
    assert res.optimizer["order"] == "descending" and res.optimizer["continuation"] is True
    assert any("not started from the knot at theta 1.0" in m for m in lines)
    own = tune_vertices(Ks2, probs[:1] + probs[1:], max_iter=0, knots="refine").comfort[0.0][0]
    assert res.comfort[0.0][0] == pytest.approx(own, rel=1e-9)


@pytest.mark.slow
def test_tune_vertices_keeps_one_structure_and_each_knot_is_its_load_design():
    """Two knots (0 and 1), two iterations each: the result is one ScheduledController with knots at
    the loads, the start re-knotted there is the committed K(θ), and K(½) is the interpolation of the
    knots' parameters."""
    from synth.benchmark.config import load_config
    from synth.benchmark.limit import LimitProblem
    from synth.benchmark.schedule import tune_vertices

    Ks = _committed_schedule()
    cfg = load_config("problems/default.yaml")
    probs = [LimitProblem.from_config(cfg, load=L).digital(Ks.Ts, max_sensitivity=None) for L in (1.0, 0.0)]
    res = tune_vertices(Ks, probs, max_iter=2)
    out = res.controller
    assert out.blocks == Ks.blocks and np.array_equal(out.C, Ks.C) and list(out.knots) == [0.0, 1.0]
    np.testing.assert_allclose(out.params(0.5), 0.5 * (out.X[0] + out.X[1]), rtol=0, atol=1e-12)
    for th in (0.0, 1.0):
        _, tuned = res.comfort[th]
        np.testing.assert_allclose(res.start.params(th), Ks.params(th), rtol=0, atol=1e-12)
        assert np.isfinite(tuned) and res.worst[th][1] > 0


def test_committed_continuation_schedule_is_realizable_robust_between_knots_and_as_recorded():
    """results/schedule/continuation (session 8; the θ = 0.75 knot redesigned in session 9): n_c <= 14 at Ts(n_c); the input-sensitivity peak of K(θ),
    recomputed by the certified norm at the knots and at interior loads, equals the recorded figures and is
    within 2.5 (session 7's vertex schedule reached 14.6 between its knots); the certificate's independent
    check: every loop stable on a grid of its own; the recorded verdicts: every limit held at all five loads."""
    import json

    from synth.benchmark.schedule import check_realizable, sensitivity_profile
    from synth.lti.sampled import loop_matrix
    from synth.benchmark.schedule import truck_family
    from synth.realize.export import scheduled_controller_from_dict

    root = "results/schedule/continuation/"
    with open(root + "controller_scheduled.json", encoding="utf-8") as f:
        Ks = scheduled_controller_from_dict(json.load(f))
    with open(root + "schedule.json", encoding="utf-8") as f:
        summary = json.load(f)
    check_realizable(Ks)
    rec = summary["sensitivity_check"]
    assert rec["held"] and rec["max"] <= 2.5 and rec["loads"] == 201
    knots = [float(t) for t in Ks.knots]
    np.testing.assert_allclose(sensitivity_profile(Ks, knots), [rec["at_design_loads"][str(t)] for t in knots],
                               rtol=1e-6)
    inner = np.linspace(0.01, 0.99, 15)
    assert np.all(sensitivity_profile(Ks, inner) <= 2.5)
    fam = truck_family(Ks.Ts)
    radii = [float(np.max(np.abs(np.linalg.eigvals(loop_matrix(fam(t), Ks.at(t)))))) for t in np.linspace(0, 1, 23)]
    assert max(radii) < 1.0
    assert summary["certificate"]["certified"]
    held = {L: v["scheduled"]["holds_limits_except_power_references"] for L, v in summary["evaluation"].items()}
    assert held == {"0.0": True, "0.25": True, "0.5": True, "0.75": True, "1.0": True}


@pytest.mark.slow
def test_synth_run_with_a_load_range_designs_the_scheduled_controller(tmp_path):
    """`synth run` of a config with a load range and a schedule: section designs the fixed start (at the
    range's upper end) and then one K(θ) from it, certified and evaluated at every schedule load, written to
    <out>/schedule/ (the same stage as `synth tune`); the schedule's fixed start is the run's own controller."""
    import json

    import yaml
    from typer.testing import CliRunner

    from synth.cli import _register, app
    from synth.lti.response import frequency_response
    from synth.realize.export import controller_from_dict, scheduled_controller_from_dict

    _register()

    cfg = yaml.safe_load(open("problems/scheduled.yaml", encoding="utf-8"))
    cfg["name"] = "scheduled_run_test"
    cfg["evaluation"] = {"loads": [1.0], "roads": ["minor"]}
    cfg["schedule"] = {"loads": [0.0, 1.0], "form": "vertices", "max_iter": 1, "max_sensitivity": 2.5,
                       "certify_grid": 11, "check_points": 11, "certify_depth": 14}
    path = tmp_path / "sched.yaml"
    path.write_text(yaml.safe_dump(cfg, allow_unicode=True), encoding="utf-8")
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["run", str(path), "--out", str(out), "-q"])
    assert r.exit_code in (0, 3, 4), r.output
    summary = json.loads((out / "schedule" / "schedule.json").read_text(encoding="utf-8"))
    assert summary["controller_source"] == str(out / "controller.json") and summary["loads"] == [0.0, 1.0]
    assert set(summary["evaluation"]) == {"0.0", "1.0"}
    K = controller_from_dict(json.loads((out / "controller.json").read_text(encoding="utf-8"))["discrete"])
    K0 = controller_from_dict(json.loads((out / "schedule" / "controller_fixed.json").read_text(encoding="utf-8")))
    z = np.exp(1j * np.array([0.3, 3.0, 30.0]) * float(K.dt))
    np.testing.assert_allclose(frequency_response(K0, z), frequency_response(K, z), rtol=1e-10)
    Ks = scheduled_controller_from_dict(json.loads((out / "schedule" / "controller_scheduled.json").read_text()))
    assert [float(t) for t in Ks.knots] == [0.0, 1.0] and Ks.Ts == pytest.approx(float(K.dt))
    assert r.exit_code == (0 if summary["certificate"]["certified"] and all(
        v.get("scheduled", {}).get("holds_limits_except_power_references") for v in summary["evaluation"].values())
        else 4 if summary["certificate"]["check_max_spectral_radius"] < 1 else 3)
