"""Every shipped problem designs end to end (slow: each is a multi-minute LMI on the 10-DOF plant).

The default suite runs problems/fast.yaml end to end (tests/test_pipeline.py) and validates every
problem file (tests/test_config.py); `make test-all` runs these.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from synth.benchmark.config import load_config
from synth.exceptions import UnstableError
from synth.benchmark.pipeline import run_design

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ["default", "h2", "hinf", "mixed"]


@pytest.mark.slow
@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_problem_designs_and_verifies(name):
    """Every shipped problem verifies and its realized loop (n_c ≤ 14, Tustin at Ts(n_c), one-sample delay)
    is stable: hinf.yaml and mixed.yaml were unstable with the delay until their designs modelled it
    (design.delay, issue 13; tests/test_delay_design.py shows the blind design failing)."""
    res = run_design(load_config(ROOT / "problems" / f"{name}.yaml"), evaluate=False)
    assert res.verified
    for o in res.synthesis.objectives:
        if o.kind != "poleregion":
            assert o.verified <= o.bound * (1 + 2e-2)  # bound ≥ verified (solver.verify_rtol)
    assert res.reduction.controller.nstates <= 14
    assert res.delay.stable


@pytest.mark.slow
def test_delay_blind_hinf_is_caught_by_the_delay_check():
    """problems/hinf.yaml designed delay-blind: the continuous design verifies, the realized loop with the
    one-sample delay does not; the pipeline must say so, not report a design."""
    cfg = load_config(ROOT / "problems" / "hinf.yaml")
    blind = cfg.model_copy(update={"design": cfg.design.model_copy(update={
        "delay": cfg.design.delay.model_copy(update={"model": "none"})})})
    with pytest.raises(UnstableError, match="one-sample delay"):
        run_design(blind, evaluate=False)


def test_front_points_realize_stable_with_the_delay():
    """problems/front.yaml is solved exactly and delay-aware: its most comfort-weighted point (the
    hardest for the delay: the delay-blind LMI front lost its second point to it) realizes n_c ≤ 14 at
    Ts(n_c), stable with the one-sample delay, its verified objectives at the exact optimum (bound =
    verified to the verification's tolerance: no LMI back-off on the exact path)."""
    from synth.benchmark.sweep import expand_sweep

    pts = expand_sweep(load_config(ROOT / "problems" / "front.yaml"))
    first = min(pts, key=lambda p: p.params["working_space.weight"])
    res = run_design(first.config, evaluate=False)
    assert res.verified and res.delay.stable
    assert res.reduction.controller.nstates <= 14
    assert res.synthesis.diagnostics.method.startswith(("riccati", "exact")), res.synthesis.diagnostics.method
    for o in res.synthesis.objectives:
        assert o.verified <= o.bound * (1 + 1e-6)
