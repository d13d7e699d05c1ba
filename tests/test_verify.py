"""Tests of synth.synthesis.verify: independent recomputation of objectives on P.lft(K)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

import synth
from synth.synthesis.objectives import ObjectiveResult
from synth.synthesis.verify import is_stable, objective_values, verify

from reference_problems import SGC7_Z2, SGC7_ZINF, riccati_plant, sgc_example7


@pytest.fixture(scope="module")
def ex7_h2():
    P = sgc_example7()
    P2 = P.channel(z=list(SGC7_Z2))
    K = control.h2syn(riccati_plant(P2), 1, 1)  # python-control's Riccati H2 controller
    return P, K


def test_objective_values_of_the_riccati_h2_loop(ex7_h2):
    # SGC 1997 Example 7: H2 optimum 7.748, H∞ of the H2-optimal loop 23.59 (on z∞)
    P, K = ex7_h2
    h2, hinf = objective_values(P, K, [synth.H2(z=SGC7_Z2), synth.Hinf(z=SGC7_ZINF)])
    assert h2 == pytest.approx(7.748, rel=1e-3)
    assert hinf == pytest.approx(23.59, rel=2e-3)


def test_verify_flags_a_false_claim(ex7_h2):
    P, K = ex7_h2
    obj = synth.H2(z=SGC7_Z2)
    honest = ObjectiveResult(obj, "h2", ("w",), SGC7_Z2, 1.0, 7.75)
    false = ObjectiveResult(obj, "h2", ("w",), SGC7_Z2, 1.0, 7.0)
    v = verify(P, K, [honest, false])
    assert v.stable and v.ok == (True, False) and not v.all_ok
    assert "exceeds bound 7" in v.messages[0]


def test_unstable_loop_gives_inf_and_fails():
    P = sgc_example7()
    K = control.ss([], [], [], [[50.0]])  # positive feedback on x2: unstable
    assert not is_stable(P.lft(K))
    vals = objective_values(P, K, [synth.Hinf(z=SGC7_ZINF), synth.PoleRegion(alpha=0.0)])
    assert vals[0] == math.inf and vals[1] > 0
    v = verify(P, K, [ObjectiveResult(synth.Hinf(), "hinf", ("w",), SGC7_ZINF, 1.0, 1e9)])
    assert not v.stable and not v.all_ok


def test_is_stable_margin():
    A = np.diag([-1.0, -3.0])
    assert is_stable(A) and is_stable(A, margin=0.5) and not is_stable(A, margin=1.5)
    with pytest.raises(synth.ParameterError, match="margin"):
        is_stable(A, margin=-1)


def test_pole_region_violation():
    reg = synth.PoleRegion(alpha=1.0, radius=10.0, angle=math.pi / 4)
    assert reg.violation([-2 + 1j, -5.0]) < 0
    assert reg.violation([-0.5]) == pytest.approx(0.5)  # half plane
    assert reg.violation([-2 + 3j]) > 0  # outside the 45° sector
    assert reg.violation([-11.0]) == pytest.approx(1.0)  # outside the disk
