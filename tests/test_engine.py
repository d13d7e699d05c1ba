"""The synthesis engine on public cases: exact (Riccati) path, the case library, failure classes.

Known answers come with their source (book tables, the examples of python-control and
RobustAndOptimalControl.jl); the peer's controller (python-control ``hinfsyn``, SLICOT) is
verified here on its own closed loop before it is compared with, since its claimed γ is not
always what it achieves.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import synth
from synth.lti.analysis import spectral_abscissa
from synth.exceptions import InfeasibleError, ParameterError, VerificationError
from synth.synthesis.lmi import SynthesisProblem, solver_status
from synth.synthesis.riccati import check_assumptions

from reference_problems import (
    JULIA_MIT_GAMMA,
    SGC7_H2_OPT,
    SGC7_HINF_OF_H2_OPT,
    SGC7_HINF_OPT,
    SGC7_Z2,
    SGC7_ZINF,
    SP38_GAMMA,
    julia_dc_servo,
    julia_mit,
    julia_numerical_difficulties,
    random_plant,
    riccati_plant,
    sgc_example7,
    sp_ex2_11,
    sp_ex3_8,
)


def _peer(P):
    """python-control hinfsyn: (claimed γ, verified H∞ of its loop or inf when unstable)."""
    K, _, gamma, _ = control.hinfsyn(riccati_plant(P), P.ny, P.nu)
    cl = P.lft(K)
    return float(gamma), (synth.hinfnorm(cl) if spectral_abscissa(cl) < 0 else math.inf)


# ---------------------------------------------------------------- the case library
# (name, plant, known answer or None, its source, tolerance on it)
CASES = [
    ("sgc97_ex7_hinf", lambda: sgc_example7().channel(z=list(SGC7_ZINF)), SGC7_HINF_OPT,
     "Scherer, Gahinet, Chilali 1997, Ex. 7: 9.51", 2e-3),
    ("sp_ex3_8_design1", lambda: sp_ex3_8(1), SP38_GAMMA[1], "Skogestad & Postlethwaite Ex. 3.8: 2.80", 0.005 / 2.80),
    ("sp_ex3_8_design2", lambda: sp_ex3_8(2), SP38_GAMMA[2], "Skogestad & Postlethwaite Ex. 3.8: 2.92", 0.005 / 2.92),
    ("sp_ex3_8_design3", lambda: sp_ex3_8(3), SP38_GAMMA[3], "Skogestad & Postlethwaite Ex. 3.8: 6.73", 0.005 / 6.73),
    ("julia_mit", julia_mit, JULIA_MIT_GAMMA, "RobustAndOptimalControl.jl hinf_example_MIT.jl: 0.93", 0.01),
    ("sp_ex2_11_design1", lambda: sp_ex2_11(1), None, "python-control examples/robust_siso.py", None),
    ("sp_ex2_11_design2", lambda: sp_ex2_11(2), None, "python-control examples/robust_siso.py", None),
    ("julia_dc_servo", julia_dc_servo, None, "RobustAndOptimalControl.jl hinf_example_DC.jl (ε = 1e-5)", None),
    ("julia_numerical_difficulties", julia_numerical_difficulties, None,
     "RobustAndOptimalControl.jl test_hinf_design.jl", None),
]


@pytest.mark.parametrize("name, make, known, source, tol", CASES, ids=[c[0] for c in CASES])
def test_case_library_hinf(name, make, known, source, tol):
    P = make()
    res = synth.synthesize(P, [synth.Hinf()])
    o = res.objectives[0]
    assert res.verified and o.ok and res.diagnostics.method == "riccati-hinf"
    # the claim is the design γ, the verified value is recomputed on P.lft(K) (AB13DD)
    assert o.verified <= o.bound * (1 + 1e-6)
    assert o.verified == pytest.approx(synth.hinfnorm(P.lft(res.controller)), rel=1e-6)
    # the design γ is at most 1 % (the largest γrel) above the smallest verified γ of the bisection
    assert o.bound <= res.diagnostics.optimum * (1 + 1e-2) * (1 + 1e-9)
    if known is not None:
        assert o.verified == pytest.approx(known, rel=tol), source
    claimed, achieved = _peer(P)
    if math.isfinite(achieved):
        # never worse than what the peer's controller verifiably achieves (by more than 1 %)
        assert o.verified <= 1.01 * achieved
    else:
        # the peer's controller does not even stabilize; its claim is at most 3 % below ours
        assert o.verified <= 1.03 * claimed


def test_near_integrator_weights_are_fixed_modes_reported():
    # S&P Ex. 3.8: the weight poles at −wb·A = −2.5e-5 are unobservable from y (fixed modes)
    P = sp_ex3_8(1)
    asm = check_assumptions(P)
    assert asm.regular and asm.solvable
    assert any(abs(m.real + 2.5e-5) < 1e-9 for m in asm.fixed_modes)


def test_assumption_failure_is_named():
    # the DC servo with its pole at the origin: the example's hinfassumptions fails
    P = julia_dc_servo(None)
    msgs = check_assumptions(P).messages
    assert any("s = 0" in m and "D21" in m for m in msgs)
    # the LMI either is infeasible or returns a loop with a pole on the axis; either way the error names it
    with pytest.raises((InfeasibleError, VerificationError), match=r"loses row rank at s = 0"):
        synth.synthesize(P, [synth.Hinf()])


def test_unstabilizable_mode_is_named():
    # an unstable mode (+1) that u cannot reach
    A = np.diag([1.0, -1.0])
    P = synth.GeneralizedPlant.from_matrices(A, [[1.0], [1.0]], [[0.0], [1.0]], [[1.0, 1.0], [0.0, 0.0]],
                                             [[1.0, 1.0]], None, [[0.0], [1.0]], [[1.0]], None)
    assert not check_assumptions(P).stabilizable
    with pytest.raises(InfeasibleError, match=r"mode 1 .*uncontrollable from u"):
        synth.synthesize(P, [synth.H2()])


# ---------------------------------------------------------------- exact H2 and inactive bounds
def test_exact_h2_example7_and_the_inactive_hinf_bound():
    P = sgc_example7()
    res = synth.synthesize(P, [synth.H2(z=SGC7_Z2)])
    assert res.diagnostics.method == "riccati-h2"
    assert res.objectives[0].verified == pytest.approx(SGC7_H2_OPT, rel=1e-3)  # SGC 1997: 7.748
    # the claim (Riccati and observer Gramians) equals the verified value (full closed-loop Gramian)
    assert res.objectives[0].bound == pytest.approx(res.objectives[0].verified, rel=1e-8)
    # min H2 s.t. H∞ ≤ b with b ≥ 23.6 (the H∞ norm of the H2-optimal loop): the bound is inactive
    for b in (23.6, 30.0):
        r = synth.synthesize(P, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=b)])
        h2, hinf = r.objectives
        assert h2.verified <= SGC7_H2_OPT * 1.01 and hinf.verified <= b
        assert hinf.verified == pytest.approx(SGC7_HINF_OF_H2_OPT, rel=5e-3)
        assert r.diagnostics.method == "riccati-h2"
    # an active bound goes to the LMIs, and says so
    r = synth.synthesize(P, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=15.0)])
    # (refined by convex Youla steps from the exact H2 controller and from the LMI one: the better is kept)
    assert r.diagnostics.method in ("lmi", "lmi+youla", "riccati-h2+youla") and r.objectives[1].verified <= 15.0
    assert any("bound(s) active" in e for e in r.diagnostics.events)


def test_weighted_sum_of_h2_is_one_riccati_problem():
    P = sgc_example7()
    z = list(SGC7_Z2)
    res = synth.synthesize(P, [synth.H2(z=z[:1], weight=1.0), synth.H2(z=z[1:], weight=4.0)])
    assert res.diagnostics.method == "riccati-h2"
    lmi = synth.synthesize(P, [synth.H2(z=z[:1], weight=1.0), synth.H2(z=z[1:], weight=4.0)], method="lmi")
    # the exact optimum is a lower bound of every controller's cost, the LMI optimum within 0.5 %
    exact_cost = sum(r.weight * r.verified**2 for r in res.objectives)
    lmi_cost = sum(r.weight * r.verified**2 for r in lmi.objectives)
    assert exact_cost <= lmi_cost * (1 + 1e-6)
    assert lmi.diagnostics.optimum == pytest.approx(exact_cost, rel=5e-3)
    for r in res.objectives:
        assert r.bound == pytest.approx(r.verified, rel=1e-8)


@settings(max_examples=4, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), nx=st.integers(2, 5), d22=st.booleans())
def test_exact_path_equals_the_lmi_on_random_plants(seed, nx, d22):
    P = random_plant(nx, rng=seed)
    if d22:
        g = np.random.default_rng(seed + 1)
        P = synth.GeneralizedPlant.from_matrices(P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21,
                                                 0.5 * g.standard_normal((P.ny, P.nu)))
    e2 = synth.synthesize(P, [synth.H2()])
    l2 = synth.synthesize(P, [synth.H2()], method="lmi")
    assert e2.diagnostics.method == "riccati-h2"
    # H2: the exact value is the optimum; the LMI optimum (squared) agrees within its tolerance
    assert e2.objectives[0].verified <= l2.objectives[0].verified * (1 + 1e-6)
    assert math.sqrt(l2.diagnostics.optimum) == pytest.approx(e2.objectives[0].verified, rel=5e-3)
    assert l2.objectives[0].bound == pytest.approx(e2.objectives[0].verified, rel=5e-3)
    ei = synth.synthesize(P, [synth.Hinf()])
    li = synth.synthesize(P, [synth.Hinf()], method="lmi")
    assert ei.diagnostics.method == "riccati-hinf" and ei.verified and li.verified
    # H∞: both within 1 % (bisection width 1e-3 plus the design margin ≤ 1e-2) of the LMI optimum,
    # which lies between Diagnostics.optimum (a lower bound where the strip-first solve was kept,
    # else the optimum) and the LMI bound; the lower bound is below what SLICOT's loop achieves
    assert ei.objectives[0].verified <= li.objectives[0].bound * 1.011
    assert ei.diagnostics.optimum >= li.diagnostics.optimum * (1 - 5e-3)
    assert li.diagnostics.optimum <= ei.diagnostics.optimum * (1 + 1e-9)


# ---------------------------------------------------------------- failure classes
def test_infeasible_bound_is_the_problem_not_the_relaxation():
    P = sgc_example7()
    with pytest.raises(InfeasibleError, match="no controller exists") as info:
        synth.synthesize(P, [synth.Hinf(z=SGC7_ZINF, bound=5.0)])  # optimum 9.51
    assert any("bound=5" in s for s in info.value.objectives)
    with pytest.raises(InfeasibleError, match="exact optimum of this objective alone 9.5"):
        synth.synthesize(P, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=5.0)], method="lmi")


def test_method_riccati_refuses_what_it_cannot_solve():
    P = sgc_example7()
    with pytest.raises(ParameterError, match="method='riccati' does not apply: pole regions"):
        synth.synthesize(P, [synth.Hinf(z=SGC7_ZINF), synth.PoleRegion(alpha=1.0)], method="riccati")
    with pytest.raises(ParameterError, match="method must be one of"):
        synth.synthesize(P, [synth.Hinf()], method="exact")
    # GenH2 is not a Riccati problem: auto takes the LMIs and records why
    r = synth.synthesize(P, [synth.GenH2(z=SGC7_Z2)])
    assert r.diagnostics.method == "lmi" and any("exact path not taken" in e for e in r.diagnostics.events)


def test_singular_d12_falls_back_to_the_lmi():
    # no control penalty in z: D12 = 0, the Riccati solution does not exist; the LMI handles it
    P = sgc_example7().channel(z=["z2_x2", "z2_x3"])
    r = synth.synthesize(P, [synth.H2()], check=False)
    assert r.diagnostics.method == "lmi"
    assert any("D12" in e for e in r.diagnostics.events)


def test_exact_claims_are_verified_independently(monkeypatch):
    import synth.synthesis.riccati as R

    orig = R.h2_exact

    def corrupt(*args, **kwargs):
        s = orig(*args, **kwargs)
        return R.ExactSolution(s.controller, tuple(0.5 * c for c in s.claimed), s.optimum)

    monkeypatch.setattr(R, "h2_exact", corrupt)
    with pytest.raises(VerificationError, match="exceeds bound"):
        synth.synthesize(sgc_example7(), [synth.H2(z=SGC7_Z2)], method="riccati")


def test_solver_status_vocabulary():
    assert solver_status("optimal") == "optimal"
    assert solver_status("optimal_inaccurate") == "optimal_inaccurate"
    assert solver_status("user_limit") == "optimal_inaccurate"
    assert solver_status("infeasible_inaccurate") == "infeasible"
    assert solver_status("unbounded") == "unbounded"
    assert solver_status("solver_error") == "error"


def test_lazy_problem_is_built_once_for_the_lmi():
    P = sgc_example7()
    prob = SynthesisProblem(P, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=30.0)])
    assert not prob._built
    r1 = prob.solve()  # inactive: exact, nothing built
    assert r1.diagnostics.method == "riccati-h2" and not prob._built
    r2 = prob.solve(bounds=[None, 14.0])  # active: the LMIs
    assert r2.diagnostics.method in ("lmi+youla", "riccati-h2+youla") and prob._built  # the LMI start was solved
    assert r2.objectives[1].verified <= 14.0 * (1 + 2e-3)
    r3 = prob.solve(bounds=[None, 30.0])
    assert r3.diagnostics.method == "riccati-h2"


def test_solver_settings_are_explicit_per_solver():
    from synth.benchmark.config import SolverConfig
    from synth.synthesis.lmi import SDP_SOLVERS, solver_settings

    for name in SDP_SOLVERS:
        opts = solver_settings(name, 1e-6, 100)
        assert opts, name
        flat = str(opts)
        # every solver gets the tolerance and the iteration limit (SCS: 400 first-order iterations per IP one)
        assert "1e-06" in flat and ("40000" if name == "SCS" else "100") in flat, name
    with pytest.raises(ParameterError, match="tol must be"):
        solver_settings("CLARABEL", 0.0)
    with pytest.raises(ParameterError, match="cannot solve SDPs"):
        synth.synthesize(sgc_example7(), [synth.GenH2(z=SGC7_Z2)], solver="OSQP")
    assert SolverConfig(name="COPT", method="lmi").method == "lmi"
    assert SolverConfig().method == "auto" and SolverConfig().name == "CLARABEL"


# ---------------------------------------------------------------- the truck
@pytest.fixture(scope="module")
def truck_default():
    from synth.benchmark import pipeline
    from synth.benchmark.plant import build_plant
    from synth.benchmark.config import load_config

    cfg = load_config(str(__import__("pathlib").Path(__file__).resolve().parents[1] / "problems" / "h2_default.yaml"))
    # the shipped file pins the LMI path for the robustness this test documents; here: the exact path
    cfg = cfg.model_copy(update={"solver": cfg.solver.model_copy(update={"method": "auto"})})
    tp, tp10, objs, prob, _ = pipeline._prepare(cfg, None)
    tp0 = build_plant(cfg.model_copy(update={"truck": cfg.truck.model_copy(update={"load": 0.0})}))
    return cfg, tp10, tp0, objs, prob


def test_truck_default_is_exact_and_recovered_within_the_budget(truck_default):
    from synth.benchmark import pipeline

    cfg, tp10, tp0, objs, prob = truck_default
    opt = prob.solve()  # the H2 optimum: LQG without margins, unstable on the unloaded truck
    assert opt.diagnostics.method == "riccati-h2"
    assert spectral_abscissa(tp10.plant.lft(opt.controller)) < 0
    assert spectral_abscissa(tp0.plant.lft(opt.controller)) > 0
    assert _input_peak(prob.plant, opt.controller) > 100
    pole = pipeline.RECOVERY_POLE_FACTOR * pipeline._fastest_pole(prob.plant)
    rec = prob.solve(recovery=cfg.solver.backoff, recovery_pole=pole, rtol=cfg.solver.verify_rtol)
    assert rec.verified and rec.diagnostics.method == "riccati-h2"
    cost = sum(r.verified**2 for r in rec.objectives)
    assert opt.diagnostics.optimum <= cost <= (1 + cfg.solver.backoff) * opt.diagnostics.optimum
    for r in rec.objectives:  # claims on the true loop (design coordinates) = verified values
        assert r.bound == pytest.approx(r.verified, rel=1e-6)
    # the input sensitivity peak comes down from ~200 (the 1 % budget does not reach M_S = 2 here)
    assert _input_peak(prob.plant, rec.controller) < 0.05 * _input_peak(prob.plant, opt.controller)
    assert rec.diagnostics.controller_fastest_pole < opt.diagnostics.controller_fastest_pole
    assert any("robustness recovery" in e for e in rec.diagnostics.events)
    assert spectral_abscissa(tp0.plant.lft(rec.controller)) < 0  # the unloaded truck is stable again
    # the LMI optimum is above the exact one (issue 12: +0.27 %)
    assert opt.diagnostics.optimum <= 0.9314 * (1 + 1e-3)


def _input_peak(P, K):
    """‖(I − K G)⁻¹‖∞ at the plant input, G the u → y map of P including D22 (independent of synth.synthesis.lmi)."""
    G = control.ss(P.A, P.B2, P.C2, P.D22)
    Si = control.feedback(control.ss([], [], [], np.eye(P.nu)), K * G, sign=+1)
    return synth.hinfnorm(Si)


def test_truck_hinf_bound_below_the_optimum_is_infeasible(truck_default):
    _cfg, _tp10, _tp0, _objs, prob = truck_default
    P = prob.plant
    z = ["comfort", "force"]
    with pytest.raises(InfeasibleError, match=r"no controller exists.*hinf.*bound=0.01"):
        synth.synthesize(P, [synth.Hinf(w=["road", "noise"] if "road" in P.w else None, z=z, bound=0.01)])



# ---------------------------------------------------------------- mixed objectives: the Youla refinement
#: the Ex. 7 trade-off: H∞ bounds from near the H∞ optimum (9.51) to the H∞ norm of the H2 optimum (23.6)
EX7_TRADEOFF = tuple(float(b) for b in np.geomspace(9.6, 23.6, 8))


def _check_ex7_tradeoff(bounds):
    P = sgc_example7()
    h2s = []
    for b in bounds:
        objs = [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=b)]
        r = synth.synthesize(P, objs)
        lmi = synth.synthesize(P, objs, refine=False)
        h2, hinf = r.objectives
        assert r.verified and hinf.verified <= b  # the limit holds as it is (no tolerance)
        for o in r.objectives:  # every claimed bound within 10 % of its independently verified value
            assert o.verified <= o.bound * (1 + 2e-3) and o.bound <= 1.1 * o.verified
        # never worse than the shared-Lyapunov LMI controller (verified cost), with its back-off and
        # without (the plain SGC LMI optimum: no back-off, no pole guard, no refinement)
        plain = synth.synthesize(P, objs, method="lmi", backoff=0.0, pole_guard=None, refine=False, check=False)
        assert h2.verified <= lmi.objectives[0].verified * (1 + 1e-9)
        if plain.verification.all_ok:
            assert h2.verified <= plain.objectives[0].verified * (1 + 1e-9)
        assert r.diagnostics.controller_order == r.controller.nstates
        if r.diagnostics.method.endswith("+youla"):
            assert any("Youla refinement of the" in e and "kept" in e for e in r.diagnostics.events)
        h2s.append(h2.verified)
    # a looser bound never costs: the trade-off is monotone
    assert all(a >= c * (1 - 1e-3) for a, c in zip(h2s, h2s[1:]))
    return h2s


def test_mixed_example7_tradeoff_bounds_are_tight_and_never_worse_than_the_lmi():
    # three points of the trade-off (the whole of it: the slow test below)
    h2s = _check_ex7_tradeoff((EX7_TRADEOFF[0], EX7_TRADEOFF[3], EX7_TRADEOFF[6]))
    assert h2s[0] > 2 * SGC7_H2_OPT  # near the H∞ optimum the H2 norm is far from its own optimum


@pytest.mark.slow
def test_mixed_example7_whole_tradeoff():
    h2s = _check_ex7_tradeoff(EX7_TRADEOFF)
    # ends at the H2 optimum (b = 23.6: the bound is inactive)
    assert h2s[-1] == pytest.approx(SGC7_H2_OPT, rel=1e-2)
    assert h2s[0] > 2 * SGC7_H2_OPT


def test_mixed_inactive_bound_costs_nothing_on_the_lmi_path_too():
    # forced onto the LMIs (no exact shortcut), b = 30 > 23.6: the refined design is the H2 optimum within 1 %
    P = sgc_example7()
    r = synth.synthesize(P, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=30.0)], method="lmi")
    assert r.diagnostics.method == "lmi+youla"
    assert SGC7_H2_OPT * (1 - 1e-6) <= r.objectives[0].verified <= SGC7_H2_OPT * 1.01
    assert r.objectives[0].bound == pytest.approx(r.objectives[0].verified, rel=1e-6)


def test_youla_parameter_zero_is_the_start_controller():
    from synth.synthesis.youla import youla_controller

    P = sgc_example7()
    K0 = synth.synthesize(P, [synth.H2(z=SGC7_Z2)]).controller
    poles = (1.0, 3.0, 9.0)
    K = youla_controller(P, K0, np.zeros((1, 1)), np.zeros((3, 1, 1)), poles)
    assert K.nstates == 2 * K0.nstates + P.nx + P.ny * len(poles)
    w = np.logspace(-2, 3, 40)
    np.testing.assert_allclose(P.lft(K)(1j * w), P.lft(K0)(1j * w), rtol=1e-8, atol=1e-12)


def test_youla_step_refuses_an_unstable_start_and_unsupported_objectives():
    from synth.synthesis.youla import youla_step

    P = sgc_example7()
    zero = control.ss([], [], [], [[0.0]])  # open loop: A has eigenvalues with Re > 0
    assert spectral_abscissa(P.lft(zero)) > 0
    with pytest.raises(ParameterError, match="K0 must stabilize"):
        youla_step(P, [synth.H2(z=SGC7_Z2)], zero)
    K0 = synth.synthesize(P, [synth.H2(z=SGC7_Z2)]).controller
    with pytest.raises(ParameterError, match="must be H2, GenH2 or Hinf"):
        youla_step(P, [synth.StarNorm(z=SGC7_ZINF)], K0)
    with pytest.raises(ParameterError, match="refine=True needs"):
        synth.synthesize(P, [synth.H2(z=SGC7_Z2), synth.StarNorm(z=SGC7_ZINF, bound=50.0)], refine=True)
    with pytest.raises(ParameterError, match="refine must be"):
        synth.synthesize(P, [synth.H2(z=SGC7_Z2)], refine="yes")


# ---------------------------------------------------------------- near-integrator weights on the LMI path
@pytest.mark.parametrize("make", [lambda: sp_ex3_8(1), lambda: sp_ex3_8(2), lambda: sp_ex3_8(3), julia_dc_servo],
                         ids=["sp_ex3_8_1", "sp_ex3_8_2", "sp_ex3_8_3", "julia_dc_servo"])
def test_lmi_path_solves_near_integrator_weights_within_1pct_of_the_exact_path(make):
    # weight poles at −2.5e-5 (S&P) and −2e-7 (DC servo): balanced on A alone, Clarabel failed here
    P = make()
    lmi = synth.synthesize(P, [synth.Hinf()], method="lmi")
    exact = synth.synthesize(P, [synth.Hinf()])
    assert lmi.verified and lmi.diagnostics.method == "lmi" and exact.diagnostics.method == "riccati-hinf"
    assert lmi.objectives[0].verified <= 1.01 * exact.objectives[0].verified


def test_auto_balance_takes_the_system_matrix_only_where_it_helps():
    from synth.synthesis.scaling import AUTO_SPREAD_GAIN, compute_scaling, entry_spread

    P = sp_ex3_8(1)
    sa, ss, su = (compute_scaling(P, b) for b in ("A", "system", "auto"))
    assert np.max(sa.tx) / np.min(sa.tx) > 1e4  # the near-integrator weight state blown up by gebal
    assert entry_spread(ss.apply(P)) < entry_spread(sa.apply(P)) - AUTO_SPREAD_GAIN
    np.testing.assert_array_equal(su.tx, ss.tx)
    Pr = random_plant(6, rng=0)  # a well-scaled plant keeps the A balance
    np.testing.assert_array_equal(compute_scaling(Pr, "auto").tx, compute_scaling(Pr, "A").tx)
    with pytest.raises(ParameterError, match="balance must be"):
        compute_scaling(P, "rows")


# ---------------------------------------------------------------- the strip-guarded re-solve (speed)
def test_strip_guarded_resolve_is_one_solve_within_the_backoff_and_the_pole_guard(monkeypatch):
    # a singular H∞ optimum (closed-loop poles far beyond the guard): one strip-guarded min-cost
    # re-solve after the optimum, kept because it costs less than the back-off, with every pole in
    # the guard disk.  The MIT plant: its (capped) strip-first solve is refused for a pole beyond the
    # guard, so the optimum and the re-solve follow (S&P Ex. 3.8 design 1, used here before, is now
    # accepted by the strip-first solve: tests/test_strip_first.py).  On the SGC output-feedback LMIs:
    # the MIT plant is disturbance feedforward, whose full-information LMIs are accepted strip-first
    # (tests/test_lmi_df.py)
    from synth.synthesis import lmi

    monkeypatch.setattr(lmi, "DISTURBANCE_FEEDFORWARD", False)
    P = julia_mit()
    r = synth.synthesize(P, [synth.Hinf()], method="lmi")
    d, o = r.diagnostics, r.objectives[0]
    assert any(e.startswith("strip-first refused") for e in d.events)
    assert d.solves == 3 and any("strip-guarded re-solve" in e and "kept" in e for e in d.events)
    assert 0 <= d.backoff <= 0.01 and d.pole_guard is not None
    assert d.optimum * (1 - 1e-9) <= o.bound <= 1.01 * d.optimum * (1 + 1e-9)
    assert o.ok and o.verified <= o.bound * (1 + 1e-6)  # the claim bounds the verified value
    cl_poles = np.linalg.eigvals(np.asarray(P.lft(r.controller).A))
    assert np.max(cl_poles.real) < 0 and np.max(np.abs(cl_poles)) <= d.pole_guard * (1 + 1e-9)
    # within 1 % of the exact path (SLICOT at a bisected, verified γ)
    assert o.verified <= 1.01 * synth.synthesize(P, [synth.Hinf()]).objectives[0].verified


def test_strip_guard_costlier_than_the_backoff_falls_back_to_the_conditioning_resolves():
    # DC servo: the strip Re s > −20 ρ(A) doubles γ (9.27 vs 4.46), so it is refused and the
    # back-off re-solves of the optimum run instead; the result keeps the 1 % budget
    P = julia_dc_servo()
    r = synth.synthesize(P, [synth.Hinf()], method="lmi")
    d = r.diagnostics
    assert any("the guard costs more than the back-off" in e for e in d.events)
    assert r.verified and r.objectives[0].bound <= 1.01 * d.optimum * (1 + 1e-9)


# ---------------------------------------------------------------- high-gain plants: normalized performance channels
@pytest.mark.parametrize("d22", [False, True])
def test_high_gain_random_h2_plant_solves_on_the_lmi_path_within_1pct_of_the_exact_optimum(d22):
    # seeded order-12 random H2 plant (bench_engine's random_n12_s0[_d22]_h2, the same generator):
    # regular, but its H2 optimum 257.6 is an LMI cost ν = 6.6e4 on which Clarabel failed
    # (NumericalError) before w and z were normalized by the Riccati reference (s = 2^-4)
    from synth.synthesis.riccati import h2_exact

    P = random_plant(12, rng=0)
    if d22:
        g = np.random.default_rng(1)
        P = synth.GeneralizedPlant.from_matrices(P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21,
                                                 0.5 * g.standard_normal((P.ny, P.nu)))
    exact = h2_exact(P, range(P.nw), [(range(P.nz), 1.0)]).claimed[0]
    assert exact == pytest.approx(257.57, rel=1e-4)
    r = synth.synthesize(P, [synth.H2()], method="lmi")
    o, d = r.objectives[0], r.diagnostics
    assert d.method == "lmi" and d.performance_scale == 2.0**-4
    assert r.verified and o.bound >= o.verified * (1 - 1e-9)  # the claim bounds the verified value
    assert exact * (1 - 1e-6) <= o.verified <= 1.01 * exact
    assert o.verified == pytest.approx(float(synth.h2norm(P.lft(r.controller))), rel=1e-9)


def test_lmi_solver_failure_on_a_regular_plant_names_the_exact_optimum(monkeypatch):
    # the same plant with the normalization switched off: Clarabel stops with NumericalError, and
    # the error names the exact optimum and the exact path
    from synth.exceptions import SolverError
    from synth.synthesis.riccati import h2_exact

    P = random_plant(12, rng=0)
    assert check_assumptions(P).messages == ()
    exact = h2_exact(P, range(P.nw), [(range(P.nz), 1.0)]).claimed[0]
    monkeypatch.setattr(SynthesisProblem, "_performance_scale", lambda self: 1.0)
    with pytest.raises(SolverError, match=r"exact optimum of this objective alone 257\.") as info:
        synth.synthesize(P, [synth.H2()], method="lmi")
    assert f"{exact:.6g}" in str(info.value) and "method='auto'" in str(info.value)


def test_ill_posed_plant_fails_fast_with_the_cause_on_the_lmi_path():
    # an unstable mode (+1) that u cannot reach, forced onto the LMIs: InfeasibleError naming the mode
    A = np.diag([1.0, -1.0])
    P = synth.GeneralizedPlant.from_matrices(A, [[1.0], [1.0]], [[0.0], [1.0]], [[1.0, 1.0], [0.0, 0.0]],
                                             [[1.0, 1.0]], [[0.0], [0.0]], [[0.0], [1.0]], [[1.0]], None)
    for obj in (synth.Hinf(), synth.H2()):
        with pytest.raises(InfeasibleError, match=r"no controller stabilizes the loop.*mode 1 .*uncontrollable from u"):
            synth.synthesize(P, [obj], method="lmi")


def test_inaccurate_lmi_on_slow_fixed_modes_says_why(monkeypatch):
    # S&P Ex. 2.11 design 2: double weight pole at −1e-3, unobservable from y (fixed): the SGC
    # output-feedback LMIs end optimal_inaccurate far above the exact optimum 2.21 and the events say
    # which modes are to blame (by default the plant is solved by its full-information LMIs instead,
    # within 1 %: tests/test_lmi_df.py)
    from synth.synthesis import lmi

    monkeypatch.setattr(lmi, "DISTURBANCE_FEEDFORWARD", False)
    P = sp_ex2_11(2)
    r = synth.synthesize(P, [synth.Hinf()], method="lmi", check=False)
    assert r.status == "optimal_inaccurate"
    assert any("fixed mode(s) -0.001" in e and "nearly singular" in e for e in r.diagnostics.events)
    assert r.objectives[0].verified > 10 * synth.synthesize(P, [synth.Hinf()]).objectives[0].verified


# ---------------------------------------------------------------- order 20: the exact path by default, honest LMI claims
def test_order_20_single_objectives_take_the_exact_path_by_default():
    # bench_engine's random_n20_s0 plant (Gramian condition ~1e17: the LMI path is +4 … +30 % above
    # the optimum there, docs/synthesis.md "Why n = 20 stays inaccurate"); method="auto" must not use it
    from synth.synthesis.riccati import h2_exact, hinf_gamma_test

    P = random_plant(20, rng=0)
    exact = h2_exact(P, range(P.nw), [(range(P.nz), 1.0)]).claimed[0]
    assert exact == pytest.approx(87288.8, rel=1e-5)  # python-control h2syn's loop: 87288.8 (results/bench_engine.json)
    r2 = synth.synthesize(P, [synth.H2()])
    assert r2.diagnostics.method == "riccati-h2" and r2.verified
    assert r2.objectives[0].verified == pytest.approx(exact, rel=1e-6)
    ri = synth.synthesize(P, [synth.Hinf()])
    o = ri.objectives[0]
    assert ri.diagnostics.method == "riccati-hinf" and ri.verified and o.verified <= o.bound * (1 + 1e-9)
    # within 1 % of the optimum: no controller reaches 0.99 × the verified norm (Riccati γ-test on the LMI plant)
    Pt = SynthesisProblem(P, [synth.Hinf()])._Ps_lmi
    assert hinf_gamma_test(Pt, range(P.nw), range(P.nz), 0.99 * o.verified).admissible is False


def test_first_solution_kept_says_so_in_the_events():
    # seeded order-12 plant whose capped strip-first solve costs +8 % over the Riccati bound
    # (refused); the unguarded solution is well conditioned and kept: two solves, no back-off
    from synth.synthesis.riccati import h2_exact

    P = random_plant(12, rng=1)
    exact = h2_exact(P, range(P.nw), [(range(P.nz), 1.0)]).claimed[0]
    r = synth.synthesize(P, [synth.H2()], method="lmi")
    d, o = r.diagnostics, r.objectives[0]
    assert any(e.startswith("strip-first refused") for e in d.events)
    assert any(e.startswith("first solution kept") for e in d.events)
    assert d.solves == 2 and d.backoff == 0.0
    assert r.verified and o.bound >= o.verified * (1 - 1e-9)
    assert exact * (1 - 1e-6) <= o.verified <= 1.01 * exact


def test_order_20_lmi_path_claims_bound_the_verified_value():
    # the LMI path on the order-20 plant is inaccurate (+4.4 % … +5 % verified over the optimum) but
    # honest: its claim is an upper bound of the verified H2 norm (one unguarded solve, ~2 s)
    from synth.synthesis.riccati import h2_exact

    P = random_plant(20, rng=0)
    exact = h2_exact(P, range(P.nw), [(range(P.nz), 1.0)]).claimed[0]
    r = synth.synthesize(P, [synth.H2()], method="lmi", check=False)
    o = r.objectives[0]
    assert r.diagnostics.method == "lmi"
    assert o.verified >= exact * (1 - 1e-6) and o.bound >= o.verified * (1 - 1e-9)
    assert o.verified == pytest.approx(float(synth.h2norm(P.lft(r.controller))), rel=1e-9)


def test_redundant_coupling_block_is_left_out_where_an_h2_lmi_holds_it(monkeypatch):
    # [[𝒳, 𝒞ᵀ], [𝒞, Q]] ⪰ εI has 𝒳 ⪰ εI as its principal block: with H2 / GenH2 channels only and the
    # pole guard on, the separate coupling constraint is left out; the optimum is the same (same feasible set)
    import cvxpy as cp

    from synth.synthesis import lmi

    def psd_blocks(sp):
        return sorted(c.args[0].shape[0] for c in sp._prob.constraints if isinstance(c, cp.constraints.PSD))

    def optimum(sp):
        sp._prob.solve(solver="CLARABEL", **lmi.solver_settings("CLARABEL"))
        return sp._prob.value

    P = random_plant(6, rng=0)
    for objs in ([synth.H2()], [synth.H2(), synth.GenH2(bound=30.0)], [synth.GenH2()]):
        sp = SynthesisProblem(P, objs, method="lmi")
        with monkeypatch.context() as m:
            m.setattr(lmi, "DROP_REDUNDANT_COUPLING", False)
            sp0 = SynthesisProblem(P, objs, method="lmi")
        b, b0 = psd_blocks(sp), psd_blocks(sp0)
        assert len(b) == len(b0) - 1 and b0.count(2 * P.nx) == b.count(2 * P.nx) + 1
        # the optimum lies on the singular boundary (an infimum): on the H2 problem both solves end
        # 5e-5 / 6e-5 above the Riccati value ν* = 0.253672 (measured), so equal to 1e-4
        assert optimum(sp) == pytest.approx(optimum(sp0), rel=1e-4)
    # H∞ alone (no block holds 𝒳), mixed problems (their LMI start of the Youla step unchanged) and the
    # pipeline's pole_guard=None keep it
    for objs, kw in (([synth.Hinf()], {}), ([synth.H2(), synth.Hinf(bound=30.0)], {}), ([synth.H2()], {"pole_guard": None})):
        assert 2 * P.nx in psd_blocks(SynthesisProblem(P, objs, method="lmi", **kw))
