"""H∞ in the convex Youla step: the frequency form with exact cuts (``youla_step(hinf="frequency")``).

Known answers: the KYP form of the same step (an exact certificate of the same convex problem on
SGC 1997 Ex. 7, where its realization is faithful), the peak of a second-order resonance
(``1/(2ζ√(1−ζ²))`` at ``ω_n√(1−2ζ²)``).  Invariants: the structural frequency response equals the
channel realization's; the relaxed optimum never exceeds the certified cost; every claimed H∞ value
is the certified norm of the returned loop (recomputed here on ``P.lft(K)``).
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

import synth
from synth.exceptions import ParameterError
from synth.lti.plant import resolve_signals
from synth.synthesis import youla as Y

from reference_problems import SGC7_Z2, SGC7_ZINF, random_plant, sgc_example7


def _loop_and_channel(P, K0, w, z, m=4):
    loop = Y._extended_loop(P, K0)
    eig = np.linalg.eigvals(loop[0])
    poles = Y.youla_basis_poles(eig, m, float(np.max(np.abs(np.linalg.eigvals(P.A)))))
    wi, zi = resolve_signals(w, P.w, "w"), resolve_signals(z, P.z, "z")
    return loop, eig, poles, wi, zi, Y._affine_channel(loop, P, wi, zi, poles)


@pytest.mark.parametrize("which", ["ex7", "random_2x2"])
def test_structural_frequency_response_equals_the_channel_realization(which):
    # nu = ny = 2 exercises the (i, j, k) order of the parameters against _affine_channel's
    if which == "ex7":
        P = sgc_example7()
        w, z = None, list(SGC7_ZINF)
    else:
        P = random_plant(5, nw=2, nu=2, nz=2, ny=2, rng=3)
        w, z = None, None
    K0 = synth.synthesize(P, [synth.H2()] if which != "ex7" else [synth.H2(z=SGC7_Z2)]).controller
    loop, _eig, poles, wi, zi, af = _loop_and_channel(P, K0, w, z)
    rng = np.random.default_rng(7)
    th = rng.normal(size=af.Cr.shape[0])
    om = np.array([0.0, 0.05, 0.7, 3.0, 40.0])
    T0, Tr = Y._channel_response(loop, P, wi, zi, poles, om)
    T = T0 + np.einsum("r,frzw->fzw", th, Tr)
    Cv, Dv = af.C0 + np.tensordot(th, af.Cr, axes=1), af.D0 + np.tensordot(th, af.Dr, axes=1)
    n = af.A.shape[0]
    # the short cascade realization of the claims and cuts (2 n_loop + n_Q states) is the same system
    Ac, Bc, Cc, Dc = Y._cascade(loop, P, wi, zi, Y._q_system(*Y._theta_split(th, P.nu, P.ny, len(poles)), poles))
    assert Ac.shape[0] == 2 * loop[0].shape[0] + P.ny * len(poles) < n
    for f, x in enumerate(om):
        ref = Cv @ np.linalg.solve(1j * x * np.eye(n) - af.A, af.B) + Dv
        assert np.max(np.abs(T[f] - ref)) <= 1e-9 * max(np.max(np.abs(ref)), 1.0)
        casc = Cc @ np.linalg.solve(1j * x * np.eye(Ac.shape[0]) - Ac, Bc) + Dc
        assert np.max(np.abs(casc - ref)) <= 1e-9 * max(np.max(np.abs(ref)), 1.0)


def test_peaks_above_finds_a_resonance_peak():
    zeta, wn = 0.05, 3.0
    G = control.ss(control.tf([wn**2], [1, 2 * zeta * wn, wn**2]))
    A, B, C, D = (np.asarray(M, float) for M in (G.A, G.B, G.C, G.D))
    peak = 1 / (2 * zeta * math.sqrt(1 - zeta**2))
    wr = wn * math.sqrt(1 - 2 * zeta**2)
    w = Y._peaks_above(A, B, C, D, 0.5 * peak)
    assert w.size >= 1 and np.min(np.abs(w - wr)) <= 1e-4 * wr
    assert Y._peaks_above(A, B, C, D, 1.001 * peak).size == 0  # nothing above the norm: no cut


_EX7_BOUNDS = (10.916, 14.115)


@pytest.mark.parametrize("b", _EX7_BOUNDS)
def test_frequency_form_equals_the_kyp_form_on_example7(b):
    P = sgc_example7()
    objs = [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=b)]
    K0 = synth.synthesize(P, objs, refine=False, check=False).controller  # the LMI controller: feasible
    bd = [None, b * (1 - Y.YOULA_BOUND_MARGIN)]
    kyp = Y.youla_step(P, objs, K0, bounds=bd, hinf="kyp")
    fr = Y.youla_step(P, objs, K0, bounds=bd, hinf="frequency")
    assert kyp.hinf_form == "kyp" and fr.hinf_form == "frequency" and fr.cut_rounds >= 1
    # the same convex problem: the same optimum (the KYP form's strictness margin and both tolerances)
    assert fr.cost == pytest.approx(kyp.cost, rel=1e-3)
    # the relaxation on the frequency set is a lower bound of the certified cost of its own optimum
    assert fr.relaxed_cost <= fr.cost * (1 + 1e-6)
    for st in (kyp, fr):
        assert st.claimed[1] <= bd[1] * (1 + Y.HINF_CUT_RTOL)  # the bound holds on the exact value
        # recomputed on the closed loop, not on the step's realization
        hv = synth.hinfnorm(P.channel(z=list(SGC7_ZINF)).lft(st.controller))
        assert hv == pytest.approx(st.claimed[1], rel=1e-5)


def test_auto_form_keeps_the_kyp_lmi_on_a_faithful_small_realization():
    P = sgc_example7()
    objs = [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=14.115)]
    K0 = synth.synthesize(P, objs, refine=False, check=False).controller
    st = Y.youla_step(P, objs, K0, bounds=[None, 14.1])
    assert st.hinf_form == "kyp" and st.frequencies == 0


def test_unfaithful_projection_is_detected():
    # a projection that drops a controllable direction: its frequency response is not the channel's
    P = sgc_example7()
    K0 = synth.synthesize(P, [synth.H2(z=SGC7_Z2)]).controller
    loop, eig, poles, wi, zi, af = _loop_and_channel(P, K0, None, list(SGC7_ZINF))
    Vc = Y._controllable_basis(af.A, af.B)
    om = Y._initial_frequencies(eig, poles)
    args = (af.D0, af.Dr, loop, P, wi, zi, poles, om)
    assert Y._faithful(Vc.T @ af.A @ Vc, Vc.T @ af.B, af.C0 @ Vc, af.Cr @ Vc, *args)
    V = Vc[:, :-1]
    assert not Y._faithful(V.T @ af.A @ V, V.T @ af.B, af.C0 @ V, af.Cr @ V, *args)


def test_bad_hinf_form_is_a_clear_error():
    P = sgc_example7()
    K0 = synth.synthesize(P, [synth.H2(z=SGC7_Z2)]).controller
    with pytest.raises(ParameterError, match=r"hinf must be 'auto', 'kyp' or 'frequency', got 'lmi'"):
        Y.youla_step(P, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=20.0)], K0, hinf="lmi")


@pytest.fixture(scope="module")
def truck_fast():
    from pathlib import Path

    from synth.benchmark import pipeline
    from synth.benchmark.config import load_config

    cfg = load_config(str(Path(__file__).resolve().parents[1] / "problems" / "fast.yaml"))
    cfg = cfg.model_copy(update={"solver": cfg.solver.model_copy(update={"method": "auto"})})
    _tp, _tp10, objs, prob, _ = pipeline._prepare(cfg, None)
    return prob.plant, objs[0], objs[1]


def _values(P, K, ch2, chinf):
    assert np.max(np.linalg.eigvals(np.asarray(P.lft(K).A)).real) < 0
    return (synth.h2norm(P.channel(w=ch2.w, z=ch2.z).lft(K)),
            synth.hinfnorm(P.channel(w=chinf.w, z=chinf.z).lft(K)))


def test_truck_mixed_h2_hinf_bounds_are_the_verified_values(truck_fast):
    # issue 12 item 3 on the truck, with an H∞ bound: min H2 comfort s.t. H∞ of the working-space
    # channel ≤ 0.7 × its value at the H2 optimum (16-state design plant of problems/fast.yaml).  Before
    # the frequency form every KYP step failed in Clarabel and the LMI controller was kept: H2 0.691
    # claimed / 0.650 verified, H∞ 1.512 claimed / 0.964 verified (measured, session 10)
    P, comfort, work = truck_fast
    h2opt = synth.synthesize(P, [synth.H2(w=comfort.w, z=comfort.z)])
    h2_0, hinf_0 = _values(P, h2opt.controller, comfort, work)
    b = 0.7 * hinf_0
    r = synth.synthesize(P, [synth.H2(w=comfort.w, z=comfort.z), synth.Hinf(w=work.w, z=work.z, bound=b)])
    h2, hinf = _values(P, r.controller, comfort, work)  # recomputed on P.lft(K)
    assert r.diagnostics.method.endswith("+youla") and r.verified
    assert hinf <= b  # the bound holds as it is
    c2, ci = r.objectives
    assert c2.bound == pytest.approx(h2, rel=1e-6) and ci.bound == pytest.approx(hinf, rel=1e-6)
    # the H2 optimum is a lower bound; the 30 % cut of the H∞ norm costs 0.47 % of H2 (measured 0.61153
    # against 0.60865): within 1 %
    assert h2_0 * (1 - 1e-9) <= h2 <= 1.01 * h2_0
    assert any("H∞ frequency form" in e for e in r.diagnostics.events)
