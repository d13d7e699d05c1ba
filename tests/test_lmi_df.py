"""The LMI path on disturbance-feedforward plants (``synth.synthesis.lmi._df_gain``).

On the mixed-sensitivity plants of the case library (``w = r`` enters only through ``y = r − g u``)
every state is reconstructible from ``y`` and ``u``: the filter Riccati solution is ``Y∞ = 0`` and the
SGC LMIs' ``Y`` runs to infinity at the optimum.  S&P Ex. 2.11 design 2 (double weight pole at
−1e-3) made the plain SGC path claim 1093 for a verified 298.8 (results/bench_engine.json before this
change) against the exact optimum 2.21.  The LMI path solves the full-information LMIs instead.
Known answers: the exact (Riccati) path of synth and python-control's ``hinfsyn`` (SLICOT), both
verified here on their own loops.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

import synth
from synth.lti.analysis import spectral_abscissa
from synth.synthesis.lmi import SynthesisProblem, _df_gain
from synth.synthesis.riccati import hinf_gamma_test

from reference_problems import (
    julia_dc_servo,
    julia_mit,
    julia_numerical_difficulties,
    random_plant,
    riccati_plant,
    sgc_example7,
    sp_ex2_11,
    sp_ex3_8,
)

DF_CASES = {
    "sp_ex2_11_1": lambda: sp_ex2_11(1),
    "sp_ex2_11_2": lambda: sp_ex2_11(2),
    "sp_ex3_8_1": lambda: sp_ex3_8(1),
    "sp_ex3_8_2": lambda: sp_ex3_8(2),
    "sp_ex3_8_3": lambda: sp_ex3_8(3),
    "julia_mit": julia_mit,
    "julia_dc_servo": julia_dc_servo,
    "julia_numdiff": julia_numerical_difficulties,
}


def _peer_verified(P) -> float:
    K, _, _, _ = control.hinfsyn(riccati_plant(P), P.ny, P.nu)
    cl = P.lft(K)
    return float(synth.hinfnorm(cl)) if spectral_abscissa(cl) < 0 else math.inf


@pytest.mark.parametrize("name", sorted(DF_CASES))
def test_df_structure_is_detected_on_the_mixed_sensitivity_cases(name):
    P = DF_CASES[name]()
    L0 = _df_gain(P)
    assert L0 is not None
    assert np.allclose(L0 @ P.D21, P.B1, atol=1e-12 * np.linalg.norm(P.B1))
    assert np.max(np.linalg.eigvals(P.A - L0 @ P.C2).real) < 0


def test_df_structure_is_not_claimed_where_w_drives_states_directly():
    # random plants: B1 has columns that D21 does not see; SGC Ex. 7: w drives x1, x3 and y alike but
    # not in the ratio D21 fixes
    assert _df_gain(random_plant(6, rng=0)) is None
    assert _df_gain(sgc_example7()) is None


@pytest.mark.parametrize("name", sorted(DF_CASES))
def test_lmi_path_within_one_percent_of_the_exact_path_and_the_peer(name):
    P = DF_CASES[name]()
    r = synth.synthesize(P, [synth.Hinf()], method="lmi")
    o = r.objectives[0]
    v = float(synth.hinfnorm(P.lft(r.controller)))  # recomputed on the loop
    assert r.verified and v == pytest.approx(o.verified, rel=1e-6) and v <= o.bound * (1 + 1e-6)
    assert any("disturbance feedforward" in e for e in r.diagnostics.events)
    exact = synth.synthesize(P, [synth.Hinf()]).objectives[0].verified  # method="auto": Riccati
    assert v <= 1.01 * exact
    peer = _peer_verified(P)
    if math.isfinite(peer):
        assert v <= 1.01 * peer


def test_sp_ex2_11_design2_lmi_is_tight_against_a_riccati_lower_bound():
    # before: claimed 1093, verified 298.8 (135x the best verified value 2.2115 of the exact path)
    P = sp_ex2_11(2)
    r = synth.synthesize(P, [synth.Hinf()], method="lmi")
    v = r.objectives[0].verified
    Pl = SynthesisProblem(P, [synth.Hinf()])._Ps_lmi
    # the Riccati γ-test proves γ* > 2.2 (no controller reaches it) and passes at 2.22
    assert hinf_gamma_test(Pl, range(Pl.nw), range(Pl.nz), 2.2).admissible is False
    assert hinf_gamma_test(Pl, range(Pl.nw), range(Pl.nz), 2.22).admissible is True
    assert 2.2 < v <= 2.2 * 1.01
    assert r.objectives[0].bound <= 1.01 * v


def test_df_controller_keeps_the_estimation_error_modes():
    # the observer error e' = (A − L0 C2) e is not driven by w: its modes are closed-loop poles
    P = sp_ex3_8(1)
    r = synth.synthesize(P, [synth.Hinf()], method="lmi")
    L0 = _df_gain(P)
    err = np.linalg.eigvals(P.A - L0 @ P.C2)
    cl = np.linalg.eigvals(np.asarray(r.closed_loop.A))
    for lam in err:
        assert np.min(np.abs(cl - lam)) <= 1e-6 * max(1.0, abs(lam))


def test_pole_regions_keep_the_output_feedback_lmis():
    # a pole region constrains every closed-loop pole, the DF error modes included: the SGC form stays
    P = sp_ex3_8(1)
    sp = SynthesisProblem(P, [synth.Hinf(), synth.PoleRegion(alpha=1e-6)], method="lmi")
    assert sp._df is None and "Y" in sp._vars
    sp2 = SynthesisProblem(P, [synth.Hinf()], method="lmi")
    assert sp2._df is not None and "Y" not in sp2._vars


# ---------------------------------------------------------------- high-gain random plants: a clear error
@pytest.mark.parametrize("n, seed", [(20, 2), (30, 1)])
def test_lmi_failure_on_high_gain_random_h2_plants_names_the_cause(n, seed):
    # bench_engine's generator (random_plant, no D22) at the seeds where Clarabel fails on the LMI path
    # (measured: n = 20 seed 2 after 2 s, n = 30 seed 1 after 6.5 s; n = 30 seed 2 likewise, 15 s):
    # a synth SolverError that names the exact optimum, the Riccati spread and method='auto'
    import cvxpy as cp

    from synth.exceptions import SolverError
    from synth.synthesis.riccati import h2_exact

    P = random_plant(n, rng=seed)
    opt = h2_exact(P, range(P.nw), [(range(P.nz), 1.0)]).claimed[0]
    with pytest.raises(SolverError) as info:
        synth.synthesize(P, [synth.H2()], method="lmi")
    assert not isinstance(info.value, cp.error.SolverError)
    msg = str(info.value)
    assert f"exact optimum of this objective alone {opt:.6g}" in msg
    assert "H2 Riccati solutions" in msg and "method='auto'" in msg
    # the exact path solves it, verified
    r = synth.synthesize(P, [synth.H2()])
    assert r.verified and r.objectives[0].verified == pytest.approx(opt, rel=1e-6)
