"""A small, fast sweep problem for the sweep / regression tests (not the truck).

SGC 1997 Example 7 (:func:`reference_problems.sgc_example7`, 3 states, H2 optimum 7.748, H∞
optimum 9.51) with its signals renamed to names of the truck plant, so that ordinary problem files
(``tests/data/toy_sweep.yaml``) describe it: the single input ``w_road`` (group ``road``), the H∞
channel ``z∞ = (x1, u)`` as ``[defl_susp_rear, force]``, the H2 channel ``z2 = (x2, x3, u)`` as
``[comfort, pitch, trailer]``.  The runners below are used by dotted path
(``sweep_toy:toy_point``), exactly like the truck runner ``synth.benchmark.sweep:design_point``.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

import synth
from synth.lti import analysis
from synth.benchmark.pipeline import make_objectives
from synth.synthesis.objectives import PoleRegion
from synth.benchmark.sweep import PointOutcome, structure_key
from synth.results import write_json

from reference_problems import sgc_example7

GROUPS = {"road": ("w_road",)}
DATA = Path(__file__).parent / "data"


def toy_plant() -> synth.GeneralizedPlant:
    """SGC 1997 Example 7 with truck-like signal names."""
    P = sgc_example7()
    return synth.GeneralizedPlant.from_matrices(
        P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21, P.D22,
        w=["w_road"], u=["u"], z=["defl_susp_rear", "force", "comfort", "pitch", "trailer"], y=["y"],
    )


def _solve(cfg, cache, reuse=True):
    from synth.synthesis.lmi import SynthesisProblem

    objectives = make_objectives(cfg, SimpleNamespace(groups=GROUPS))
    names = list(cfg.objective_names())
    if len(objectives) > len(names):
        names.append("realizable")
    channel = [o for o in objectives if not isinstance(o, PoleRegion)]
    ch_names = [n for n, o in zip(names, objectives) if not isinstance(o, PoleRegion)]
    key = structure_key(cfg)
    reused = reuse and key in cache
    if reused:
        prob = cache[key]
    else:
        prob = SynthesisProblem(toy_plant(), objectives, solver=cfg.solver.name)
        if reuse:
            cache[key] = prob
    syn = prob.solve(weights=[o.effective_weight for o in channel], bounds=[o.bound for o in channel],
                     backoff=cfg.solver.backoff, rtol=cfg.solver.verify_rtol, check=True)
    return syn, ch_names, reused


def toy_point(cfg, *, outdir=None, evaluate=True, cache=None, reuse=True):
    """Runner: the quarter-car LMI design of ``cfg`` (no reduction; n_c = full order)."""
    delay = float(os.environ.get("SYNTH_TOY_DELAY", "0"))  # lets the kill test catch a sweep mid-way
    if delay:
        time.sleep(delay)
    cache = {} if cache is None else cache
    syn, ch_names, reused = _solve(cfg, cache, reuse)
    rs = [r for r in syn.objectives if r.kind not in ("poleregion",)]
    objs = {n: float(r.verified) for n, r in zip(ch_names, rs)}
    bounds = {n: float(r.bound) for n, r in zip(ch_names, rs)}
    figures = {}
    meets = None
    if evaluate:
        a = analysis.spectral_abscissa(syn.closed_loop)
        figures["full/spectral_abscissa/-"] = {"value": a, "limit": -0.5, "passed": bool(a < -0.5)}
        meets = all(f["passed"] for f in figures.values())
    if outdir is not None:
        write_json(Path(outdir) / "summary.json", {"objectives": objs, "bounds": bounds})
    return PointOutcome(objectives=objs, bounds=bounds, verified=syn.verified, n_c=syn.controller.nstates,
                        meets_spec=meets, figures=figures, reused=reused, solve_time=syn.diagnostics.solve_time)


def toy_metrics(cfg):
    """Regression runner: metrics of the quarter-car design of ``cfg``."""
    from synth.benchmark.regress import synthesis_metrics

    syn, ch_names, _ = _solve(cfg, {}, reuse=False)
    return synthesis_metrics(syn, names=ch_names)
