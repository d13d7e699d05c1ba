"""The strip-first LMI solve: one strip-guarded solve certified against an exact lower bound.

Known answers come from independent paths: the H∞ optimum bracketed by SLICOT SB10FD controllers
whose loops are verified (``hinf_exact``), the H2 optimum from the Riccati equations.
"""

import math

import numpy as np
import pytest

import synth
from synth.synthesis.lmi import SynthesisProblem
from synth.synthesis.riccati import hinf_exact, hinf_gamma_test

from reference_problems import julia_dc_servo, julia_mit, random_plant, sgc_example7, sp_ex2_11, sp_ex3_8

BACKOFF = 0.01  # synthesize's default


def _accepted(res):
    return any(e.startswith("strip-first accepted") for e in res.diagnostics.events)


@pytest.mark.parametrize("seed, nx", [(3, 4), (11, 5)])
def test_gamma_test_brackets_the_verified_hinf_optimum(seed, nx):
    # the Riccati γ-test is decided from the plant alone; SB10FD's bisection on verified loops gives
    # the smallest achieved γ: the test must fail 1 % below it and pass 1 % above it
    P = random_plant(nx, rng=seed)
    Ps = SynthesisProblem(P, [synth.Hinf()])._Ps
    w, z = range(P.nw), range(P.nz)
    g_hi = hinf_exact(Ps, w, z).optimum
    assert hinf_gamma_test(Ps, w, z, 0.99 * g_hi).admissible is False
    assert hinf_gamma_test(Ps, w, z, 1.01 * g_hi).admissible is True


FIXED_MODE_PLANTS = {
    # stable fixed modes (weights unobservable from y) close to the imaginary axis
    "sp_ex3_8_1": lambda: sp_ex3_8(1),  # −2.5e-5 (double)
    "sp_ex3_8_2": lambda: sp_ex3_8(2),  # −2.5e-5, −2.5e-3
    "sp_ex3_8_3": lambda: sp_ex3_8(3),
    "sp_ex2_11_2": lambda: sp_ex2_11(2),  # −1e-3, nearly defective (double)
    "julia_mit": julia_mit,  # −1e-3
    "julia_dc_servo": julia_dc_servo,  # −2e-7
}


@pytest.mark.parametrize("name", sorted(FIXED_MODE_PLANTS))
def test_gamma_test_on_fixed_mode_plants_brackets_the_verified_optimum(name):
    # on the LMI plant (the one the strip-first solve tests): never a failure at a γ some verified
    # loop achieves (SB10FD bisected on verified loops: hinf_exact), a pass 1 % above it, a failure
    # 5 % below it (before the symplectic balancing every one of these tests was inconclusive).  The DC servo was a
    # strict xfail until session 10: its scaled-coordinate loops are unresolved in double precision below 1e-6
    # rad/s, and hinfnorm took σ_max(G(0)) unchecked (5.958 for a true 4.730, tests/test_analysis.py), failing
    # loops that meet their γ: the bisection ended at 5.395; with every value resolved it ends at 4.549
    P = FIXED_MODE_PLANTS[name]()
    sp = SynthesisProblem(P, [synth.Hinf()])
    Pt = sp._Ps_lmi
    w, z = range(P.nw), range(P.nz)
    g_hi = hinf_exact(sp._Ps, w, z).optimum
    for f in (1.0, 1.0001, 1.001, 1.1, 1.5, 3.0, 10.0):
        assert hinf_gamma_test(Pt, w, z, f * g_hi).admissible is not False, f
    assert hinf_gamma_test(Pt, w, z, 1.01 * g_hi).admissible is True
    assert hinf_gamma_test(Pt, w, z, 0.95 * g_hi).admissible is False


@pytest.mark.parametrize("design", [1, 2, 3])
def test_strip_first_is_accepted_on_sp_ex3_8(design):
    # fixed modes at −2.5e-5 / −2.5e-3: the γ-test is conclusive on the LMI plant, so one solve
    P = sp_ex3_8(design)
    r = synth.synthesize(P, [synth.Hinf()], method="lmi")
    d, o = r.diagnostics, r.objectives[0]
    assert _accepted(r) and d.solves == 1
    assert r.verified and o.verified <= o.bound * (1 + 1e-6)
    g_hi = synth.synthesize(P, [synth.Hinf()]).diagnostics.optimum
    assert d.optimum <= g_hi * (1 + 1e-9) and o.bound <= (1 + BACKOFF) * d.optimum * (1 + 1e-9)


@pytest.mark.parametrize("case", ["random4", "sgc_ex7"])
def test_strip_first_hinf_is_one_solve_within_the_backoff_of_the_exact_optimum(case):
    P = random_plant(4, rng=3) if case == "random4" else sgc_example7().channel(z=["zi_x1", "zi_u"])
    r = synth.synthesize(P, [synth.Hinf()], method="lmi")
    d, o = r.diagnostics, r.objectives[0]
    assert _accepted(r) and d.solves == 1 and d.pole_guard is not None
    assert r.verified and o.verified <= o.bound * (1 + 1e-6)  # the claim bounds the verified value
    # L = Diagnostics.optimum is a lower bound: below the smallest γ SLICOT's verified loops achieve
    g_hi = synth.synthesize(P, [synth.Hinf()]).diagnostics.optimum
    assert d.optimum <= g_hi * (1 + 1e-9)
    assert o.bound <= (1 + BACKOFF) * d.optimum * (1 + 1e-9)
    assert o.bound <= (1 + BACKOFF) * g_hi
    assert d.backoff == pytest.approx(o.bound / d.optimum - 1, abs=1e-9)
    poles = np.linalg.eigvals(np.asarray(P.lft(r.controller).A))
    assert np.max(poles.real) < 0 and np.max(np.abs(poles)) <= d.pole_guard * (1 + 1e-9)


def test_strip_first_h2_is_one_solve_within_the_backoff_of_the_riccati_optimum():
    P = random_plant(4, rng=5)
    r = synth.synthesize(P, [synth.H2()], method="lmi")
    d, o = r.diagnostics, r.objectives[0]
    exact = synth.synthesize(P, [synth.H2()]).objectives[0].verified  # Riccati optimum, verified
    assert _accepted(r) and d.solves == 1
    assert r.verified and o.verified <= o.bound * (1 + 1e-6)
    assert d.optimum <= exact**2  # the lower bound of the LMI cost ν = ‖T‖₂²
    assert exact * (1 - 1e-6) <= o.verified and o.bound**2 <= (1 + BACKOFF) * exact**2


def _without_strip_first(monkeypatch, P, objs, **kw):
    with monkeypatch.context() as m:
        m.setattr(SynthesisProblem, "_strip_first", lambda self, stats, backoff, rtol: None)
        return synth.synthesize(P, objs, **kw)


def test_mixed_problem_takes_the_unchanged_path(monkeypatch):
    # no exact lower bound for min H2 s.t. H∞ ≤ b: the path of before, to the last digit
    P = sgc_example7()
    objs = [synth.H2(z=["z2_x2", "z2_x3", "z2_u"]), synth.Hinf(z=["zi_x1", "zi_u"], bound=15.0)]
    r = synth.synthesize(P, objs, method="lmi", refine=False)
    r0 = _without_strip_first(monkeypatch, P, objs, method="lmi", refine=False)
    assert any(e.startswith("strip-first not taken") for e in r.diagnostics.events)
    assert r.diagnostics.solves == r0.diagnostics.solves
    assert [o.bound for o in r.objectives] == [o.bound for o in r0.objectives]
    assert np.array_equal(np.asarray(r.controller.A), np.asarray(r0.controller.A))
    assert r.verified


def test_no_pole_guard_takes_the_unchanged_path(monkeypatch):
    P = random_plant(4, rng=3)
    r = synth.synthesize(P, [synth.Hinf()], method="lmi", pole_guard=None)
    r0 = _without_strip_first(monkeypatch, P, [synth.Hinf()], method="lmi", pole_guard=None)
    assert any("strip-first not taken: no pole guard" in e for e in r.diagnostics.events)
    assert r.objectives[0].bound == r0.objectives[0].bound and math.isclose(r.cost, r0.cost, rel_tol=0)


def test_h2_strip_first_is_skipped_on_large_plants():
    # n = 20 (seed 1 of bench_engine's generator): the capped strip-first solve was refused (+10.6 %
    # over the Riccati bound after 30 iterations, 9.0 s in all); the unguarded solve alone (35
    # iterations) is well conditioned and kept: 0.88 % over the Riccati optimum
    from synth.synthesis.lmi import STRIP_FIRST_H2_MAX_STATES
    from synth.synthesis.riccati import h2_exact

    P = random_plant(20, rng=1)
    assert P.nx > STRIP_FIRST_H2_MAX_STATES
    exact = h2_exact(P, range(P.nw), [(range(P.nz), 1.0)]).claimed[0]
    r = synth.synthesize(P, [synth.H2()], method="lmi")
    d, o = r.diagnostics, r.objectives[0]
    assert any(e.startswith("strip-first not taken: H2 on 20 >") for e in d.events)
    assert any(e.startswith("first solution kept") for e in d.events) and d.solves == 1
    assert r.verified and o.bound >= o.verified * (1 - 1e-9)
    assert exact * (1 - 1e-6) <= o.verified <= 1.01 * exact
