"""Tests of synth.synthesis.lmi: known optima (SGC 1997 Ex. 7, Riccati), invariants, bad input."""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import synth
from synth.lti.analysis import l1norm
from synth.exceptions import InfeasibleError, ParameterError, SignalError, VerificationError
from synth.synthesis.lmi import SynthesisProblem

from reference_problems import (
    SGC7_GENH2_OPT,
    SGC7_H2_OPT,
    SGC7_HINF_OF_H2_OPT,
    SGC7_HINF_OPT,
    SGC7_Z2,
    SGC7_ZINF,
    quarter_car,
    random_plant,
    riccati_plant,
    sgc_example7,
)


@pytest.fixture(scope="module")
def ex7():
    return sgc_example7()


# ---------------------------------------------------------------- SGC 1997 Example 7
def test_public_api_hinf_example7(ex7):
    res = synth.synthesize(ex7.channel(z=list(SGC7_ZINF)), [synth.Hinf()], method="lmi")
    assert res.diagnostics.method == "lmi"
    assert isinstance(res.controller, control.StateSpace) and res.controller.isctime()
    o = res.objectives[0]
    # SGC 1997 Ex. 7: H∞ optimum 9.51; the conditioning re-solve costs at most the 1 % back-off and
    # its actual relative cost is recorded
    d = res.diagnostics
    assert d.optimum == pytest.approx(SGC7_HINF_OPT, rel=2e-3)
    assert d.optimum * (1 - 1e-9) <= o.bound <= 1.01 * d.optimum * (1 + 1e-9)
    assert o.bound == pytest.approx(d.optimum * (1 + d.backoff), rel=1e-6)
    assert o.verified <= o.bound * (1 + 1e-6) and o.verified >= 0.99 * res.diagnostics.optimum
    assert o.ok and res.verified and res.status in ("optimal", "optimal_inaccurate")
    assert synth.hinfnorm(ex7.channel(z=list(SGC7_ZINF)).lft(res.controller)) == pytest.approx(o.verified, rel=1e-6)
    assert "hinf" in res.table()
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.status = "x"  # type: ignore[misc]


@pytest.mark.parametrize(
    "obj, known",
    [(synth.H2(z=SGC7_Z2), SGC7_H2_OPT), (synth.GenH2(z=SGC7_Z2), SGC7_GENH2_OPT)],
    ids=["h2", "genh2"],
)
def test_example7_h2_and_genh2_optima(ex7, obj, known):
    res = synth.synthesize(ex7, [obj])
    # a pure H2 problem minimizes the squared norm (the exact shared-Gramian form), GenH2 the norm
    opt = math.sqrt(res.diagnostics.optimum) if isinstance(obj, synth.H2) else res.diagnostics.optimum
    assert opt == pytest.approx(known, rel=2e-3)  # SGC 1997 Ex. 7
    o = res.objectives[0]
    assert o.ok and known * 0.999 <= o.verified <= o.bound * (1 + 1e-6)
    assert res.diagnostics.controller_fastest_pole < 20 * res.diagnostics.plant_fastest_pole


def test_example7_hinf_of_the_h2_optimal_loop(ex7):
    res = synth.synthesize(ex7, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, weight=0.0)], backoff=0.0)
    assert res.objectives[1].verified == pytest.approx(SGC7_HINF_OF_H2_OPT, rel=5e-3)  # SGC 1997 Ex. 7


def test_example7_mixed_tradeoff_is_monotone(ex7):
    # min H2 s.t. H∞ ≤ b: one problem built once, re-solved for several bounds (the Parameter API)
    prob = SynthesisProblem(ex7, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=30.0)], method="lmi")
    h2 = []
    for b in (11.0, 14.0, 20.0, 30.0):
        res = prob.solve(bounds=[None, b])
        assert res.objectives[1].verified <= b * (1 + 2e-3)
        assert res.objectives[1].required == b
        h2.append(res.diagnostics.optimum)
    assert all(x >= y - 1e-4 for x, y in zip(h2, h2[1:]))  # looser H∞ bound, better H2
    # between the H2 optimum and the H2 cost of the H∞-optimal end (common Lyapunov matrix: conservative)
    assert h2[-1] >= SGC7_H2_OPT * (1 - 1e-3) and h2[0] > h2[-1]


def test_infeasible_bound_names_the_objective(ex7):
    with pytest.raises(InfeasibleError, match="hinf") as info:
        synth.synthesize(ex7, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF, bound=5.0)])  # optimum is 9.51
    assert any("bound=5" in s for s in info.value.objectives)


def test_pole_region_is_met(ex7):
    res = synth.synthesize(ex7, [synth.Hinf(z=SGC7_ZINF), synth.PoleRegion(alpha=2.0)])
    poles = np.linalg.eigvals(np.asarray(res.closed_loop.A))
    assert np.max(poles.real) < -2.0
    assert res.objectives[1].ok
    assert res.objectives[0].bound >= SGC7_HINF_OPT * 0.999  # a constraint can only cost


def test_starnorm_bounds_the_exact_peak_to_peak_gain(ex7):
    res = synth.synthesize(ex7, [synth.StarNorm(z=SGC7_ZINF)])
    o = res.objectives[0]
    cl = res.closed_loop
    sub = control.ss(cl.A, cl.B, np.asarray(cl.C)[:2], np.asarray(cl.D)[:2])
    l1 = l1norm(sub, rtol=1e-4)
    assert o.ok and o.lam is not None and o.lam > 0
    # single w, z max-norm ≤ Euclidean: exact L1 ≤ *-norm ≤ LMI bound; and L1 ≥ H∞-like lower bound
    assert l1 <= o.verified * (1 + 1e-3) <= o.bound * (1 + 3e-3)
    assert l1 >= synth.hinfnorm(control.ss(cl.A, cl.B, np.asarray(cl.C)[:1], np.asarray(cl.D)[:1]))
    # the *-norm objective is not worse than the L1 of the H∞-optimal loop's own *-norm
    hres = synth.synthesize(ex7, [synth.Hinf(z=SGC7_ZINF)])
    hsub = control.ss(hres.closed_loop.A, hres.closed_loop.B, np.asarray(hres.closed_loop.C)[:2],
                      np.asarray(hres.closed_loop.D)[:2])
    assert o.verified <= synth.starnorm(hsub)[0] * 1.02


def test_genh2_checked_by_impulse_simulation(ex7):
    # single w: ‖T‖g² = λmax(∫ g gᵀ dt), g the impulse response of z, integrated from a simulation
    res = synth.synthesize(ex7, [synth.GenH2(z=SGC7_Z2)])
    cl = res.closed_loop
    sub = control.ss(cl.A, cl.B, np.asarray(cl.C)[2:], np.asarray(cl.D)[2:])
    t = np.linspace(0, 40, 80001)
    g = np.asarray(control.impulse_response(sub, T=t).outputs).reshape(3, -1)
    M = np.trapezoid(g[:, None, :] * g[None, :, :], t, axis=2)
    assert math.sqrt(np.linalg.eigvalsh(M)[-1]) == pytest.approx(res.objectives[0].verified, rel=2e-3)


# ---------------------------------------------------------------- Riccati comparisons
@settings(max_examples=3, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), nx=st.integers(2, 4))
def test_random_plants_match_riccati(seed, nx):
    P = random_plant(nx, rng=seed)
    G = riccati_plant(P)
    # H2: verified LMI value vs verified h2syn value (python-control / slycot Riccati)
    h2_ric = synth.h2norm(P.lft(control.h2syn(G, 1, 1)))
    r2 = synth.synthesize(P, [synth.H2()], method="lmi")
    assert math.sqrt(r2.diagnostics.optimum) == pytest.approx(h2_ric, rel=5e-3)  # cost = squared H2
    assert h2_ric * (1 - 1e-4) <= r2.objectives[0].verified <= r2.objectives[0].bound * (1 + 1e-6)
    # H∞: the LMI optimum is a global optimum, so it is at most what hinfsyn's controller verifiably
    # achieves; where hinfsyn's claimed γ is verified by its own controller, they agree within 0.5 %
    Kr, _, gamma, _ = control.hinfsyn(G, 1, 1)
    hinf_ric = synth.hinfnorm(P.lft(Kr))
    rinf = synth.synthesize(P, [synth.Hinf()], method="lmi")
    assert rinf.verified
    assert rinf.diagnostics.optimum <= hinf_ric * (1 + 5e-3)
    if hinf_ric <= gamma * (1 + 5e-3):
        assert rinf.diagnostics.optimum == pytest.approx(gamma, rel=5e-3)


def test_hinfsyn_claim_is_not_trusted():
    # seeded case where python-control's hinfsyn claims γ = 8.91 but its controller gives 21.3;
    # the LMI optimum 13.81 is verified on its own closed loop (numbers from this test's run)
    P = random_plant(6, rng=0)
    res = synth.synthesize(P, [synth.Hinf()])
    o = res.objectives[0]
    assert o.ok and o.verified <= o.bound * (1 + 2e-3)


#: python-control versions whose hinfsyn behaviour the next test documents (checked with slycot 0.7.1)
_HINFSYN_DOCUMENTED = ("0.10.2",)


@pytest.mark.xfail(control.__version__ not in _HINFSYN_DOCUMENTED, strict=True,
                   reason="documents upstream behaviour of python-control 0.10.2; on another version it may be "
                   "fixed (xfail). If it still holds there (XPASS, strict), add that version to _HINFSYN_DOCUMENTED")
def test_upstream_hinfsyn_claims_an_unattainable_gamma():
    """Upstream behaviour, not synth's: python-control's hinfsyn claims a γ that no controller attains."""
    P = random_plant(6, rng=0)
    _, _, gamma, _ = control.hinfsyn(riccati_plant(P), 1, 1)
    res = synth.synthesize(P, [synth.Hinf()])
    assert res.diagnostics.optimum > 1.3 * gamma  # the claim is not attainable: LMI is exact for one objective


def test_badly_scaled_quarter_car_hinf_beats_riccati_claim():
    # python-control's hinfsyn claims γ ≈ 0.45 here but its controller gives ≈ 442 (see the report);
    # the LMI design must verify its own bound
    P = quarter_car()
    res = synth.synthesize(P, [synth.Hinf()])
    o = res.objectives[0]
    assert o.ok and o.verified <= o.bound * (1 + 2e-3)
    assert 20 < o.verified < 40
    assert res.diagnostics.controller_fastest_pole <= 1.01 * res.diagnostics.pole_guard


def test_quarter_car_h2_matches_h2syn_on_the_d22_free_plant():
    P = quarter_car()
    P0 = synth.GeneralizedPlant.from_matrices(P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21, None)
    h2_ric = synth.h2norm(P0.lft(control.h2syn(riccati_plant(P0), 2, 1)))
    r = synth.synthesize(P0, [synth.H2()], pole_guard=None)
    assert math.sqrt(r.diagnostics.optimum) == pytest.approx(h2_ric, rel=5e-3)  # cost = squared H2


def test_d22_nonzero_equals_the_d22_free_design():
    # loop shifting is exact: the optimum with D22 equals that of the D22 = 0 plant and
    # K = K0 (I + D22 K0)⁻¹ gives the same closed loop
    P = quarter_car()
    P0 = synth.GeneralizedPlant.from_matrices(P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21, None,
                                              w=P.w, u=P.u, z=P.z, y=P.y)
    r = synth.synthesize(P, [synth.Hinf()])
    r0 = synth.synthesize(P0, [synth.Hinf()])
    assert r.diagnostics.optimum == pytest.approx(r0.diagnostics.optimum, rel=1e-6)
    K0 = r0.controller
    K = control.feedback(K0, control.ss([], [], [], P.D22), sign=-1)
    w = np.logspace(-1, 3, 30)
    np.testing.assert_allclose(P.lft(K)(1j * w), P0.lft(K0)(1j * w), rtol=1e-6, atol=1e-9)
    assert r.objectives[0].verified == pytest.approx(synth.hinfnorm(P.lft(r.controller)), rel=1e-6)


# ---------------------------------------------------------------- bad input
def test_bad_inputs(ex7):
    with pytest.raises(SignalError, match="'z9'"):
        synth.synthesize(ex7, [synth.Hinf(z=["z9"])])
    with pytest.raises(ParameterError, match="at least one"):
        synth.synthesize(ex7, [])
    with pytest.raises(ParameterError, match="not installed"):
        synth.synthesize(ex7, [synth.Hinf()], solver="NOSUCH")
    with pytest.raises(ParameterError, match="bound"):
        synth.Hinf(bound=-1.0)
    with pytest.raises(ParameterError, match="angle"):
        synth.PoleRegion(angle=2.0)
    prob = SynthesisProblem(ex7, [synth.Hinf(z=SGC7_ZINF)])
    with pytest.raises(ParameterError, match="built without a bound"):
        prob.solve(bounds=[3.0])


def test_h2_with_uncancellable_feedthrough_is_a_signal_error():
    P = synth.GeneralizedPlant.from_matrices([[-1.0]], [[1.0]], [[1.0]], [[1.0]], [[1.0]], D11=[[1.0]],
                                             z=["z_direct"], w=["w_in"])
    with pytest.raises(SignalError, match="z_direct"):
        synth.synthesize(P, [synth.H2()])


def test_verification_error_when_check(ex7, monkeypatch):
    # a corrupted claim (bound halved after the solve) must be caught by the independent check
    import synth.synthesis.lmi as L

    orig = L.SynthesisProblem._finish

    def corrupt(self, *args, **kwargs):
        for ch in self._channels:
            ch.gamma.value = 0.5 * ch.gamma.value
        return orig(self, *args, **kwargs)

    monkeypatch.setattr(L.SynthesisProblem, "_finish", corrupt)
    with pytest.raises(VerificationError, match="exceeds bound"):
        synth.synthesize(ex7, [synth.Hinf(z=SGC7_ZINF)], method="lmi")
    res = synth.synthesize(ex7, [synth.Hinf(z=SGC7_ZINF)], check=False, method="lmi")
    assert not res.objectives[0].ok and not res.verified


def test_pure_h2_channels_sharing_inputs_are_exact(ex7):
    """Two H2 channels with the same inputs: a common Gramian is exact, so the LMI optimum of
    w1·‖T1‖² + w2·‖T2‖² equals the Riccati optimum of the stacked, weighted output (LQG)."""
    z = list(SGC7_Z2)
    z1, z2 = z[:1], z[1:]
    res = synth.synthesize(ex7, [synth.H2(z=z1, weight=1.0), synth.H2(z=z2, weight=4.0)])
    # the same cost as a single H2 objective on the stacked output with z2 scaled by 2
    n1, n2 = res.objectives[0].verified, res.objectives[1].verified
    assert res.objectives[0].bound >= n1 * (1 - 1e-6) and res.objectives[1].bound >= n2 * (1 - 1e-6)
    # bounds are tight: no shared-Lyapunov conservatism
    assert res.objectives[0].bound == pytest.approx(n1, rel=2e-2)
    assert res.objectives[1].bound == pytest.approx(n2, rel=2e-2)
    scale = np.diag([1.0] * len(z1) + [2.0] * len(z2))
    stacked = synth.GeneralizedPlant.from_matrices(
        ex7.A, ex7.B1, ex7.B2, scale @ ex7.channel(z=z).C1, ex7.C2, scale @ ex7.channel(z=z).D11,
        scale @ ex7.channel(z=z).D12, ex7.D21, ex7.D22)
    single = synth.synthesize(stacked, [synth.H2()])
    assert res.diagnostics.optimum == pytest.approx(single.diagnostics.optimum, rel=5e-3)
