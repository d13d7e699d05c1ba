"""LQG balancing of a generalized plant (synth.synthesis.conditioning): invariants."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import synth
from synth.synthesis.conditioning import lqg_balance
from reference_problems import random_plant


def _fr(sys, w):
    A, B, C, D = (np.asarray(m) for m in (sys.A, sys.B, sys.C, sys.D))
    return C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_balancing_keeps_every_input_output_map(seed):
    P = random_plant(5, nw=2, nu=1, nz=2, ny=2, rng=seed)
    b = lqg_balance(P, truncate=None)
    assert b.kept == P.nx
    for w in (0.1, 1.0, 10.0):
        assert np.allclose(_fr(b.plant.sys, w), _fr(P.sys, w), rtol=1e-7, atol=1e-9)


def test_riccati_solutions_are_equal_and_diagonal_in_balanced_coordinates():
    """Jonckheere–Silverman: control and filter Riccati solutions both become diag(μ)."""
    P = random_plant(4, nw=2, nu=1, nz=2, ny=2, rng=3)
    b = lqg_balance(P, truncate=None, regularization=0.0)
    Q = b.plant
    Xc = sla.solve_continuous_are(Q.A, Q.B2, Q.C1.T @ Q.C1, Q.D12.T @ Q.D12, s=Q.C1.T @ Q.D12)
    Yf = sla.solve_continuous_are(Q.A.T, Q.C2.T, Q.B1 @ Q.B1.T, Q.D21 @ Q.D21.T, s=Q.B1 @ Q.D21.T)
    assert np.allclose(Xc, np.diag(b.mu), atol=1e-6 * b.mu[0])
    assert np.allclose(Yf, np.diag(b.mu), atol=1e-6 * b.mu[0])
    assert np.all(np.diff(b.mu) <= 0)


def test_synthesis_on_the_balanced_plant_is_the_same_design():
    P = random_plant(4, nw=2, nu=1, nz=2, ny=2, rng=4)
    r0 = synth.synthesize(P, [synth.H2()], pole_guard=None)
    r1 = synth.synthesize(lqg_balance(P, truncate=None).plant, [synth.H2()], pole_guard=None)
    # the controller of the balanced design is a controller of the original plant, same H2 norm
    assert synth.h2norm(P.lft(r1.controller)) == pytest.approx(r0.objectives[0].verified, rel=5e-3)


def test_unknown_channel_signal_is_named():
    P = random_plant(3, nw=1, nu=1, nz=1, ny=1, rng=0)
    with pytest.raises(synth.SignalError, match="nope"):
        lqg_balance(P, z=["nope"])
