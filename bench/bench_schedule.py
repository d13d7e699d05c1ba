"""Benchmark of the load-scheduled truck design (issue 14): time of its stages on this machine.

Run ``.venv/bin/python bench/bench_schedule.py [--out results/bench_schedule.json] [--design-iterations 5]``.

On the committed schedule ``results/schedule/continuation/`` (``problems/scheduled_continuation.yaml``):

- ``evaluation``: the independent evaluation of K(θ) and its fixed start at the five schedule loads
  (:func:`synth.benchmark.schedule.evaluate_schedule`, 12-bit converters, delay), wall time and the
  comfort per load (which must equal the committed ``schedule.json``: the run fails otherwise);
- ``sensitivity_profile``: the certified |S| of K(θ) on 201 loads;
- ``certificate``: the proven stability certificate at the problem's ``certify_depth``;
- ``knot_design``: one knot redesigned (θ = 1, ``--design-iterations`` refinement steps, its interior loads
  held) by :func:`synth.benchmark.schedule.tune_vertices` with ``only=[1.0]``: seconds per step;
- ``recorded``: the committed runs' own wall times (``schedule.json`` ``seconds``, first run and the
  θ = 0.75 redesign), as recorded, not re-measured (a full design is about an hour on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
FOLDER = ROOT / "results" / "schedule" / "continuation"
CONFIG = ROOT / "problems" / "scheduled_continuation.yaml"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "bench_schedule.json"))
    ap.add_argument("--design-iterations", type=int, default=5)
    args = ap.parse_args(argv)
    import numpy as np

    from synth.benchmark.config import load_config
    from synth.benchmark.limit import LimitProblem
    from synth.benchmark.schedule import certify, evaluate_schedule, sensitivity_profile, tune_vertices
    from synth.benchmark.spec import measurement_quantizers
    from synth.realize.export import controller_from_dict, scheduled_controller_from_dict
    from synth.results import versions, write_json

    cfg = load_config(CONFIG)
    Ks = scheduled_controller_from_dict(json.loads((FOLDER / "controller_scheduled.json").read_text()))
    K0 = controller_from_dict(json.loads((FOLDER / "controller_fixed.json").read_text()))
    recorded = json.loads((FOLDER / "schedule.json").read_text())
    loads = [float(t) for t in cfg.schedule.loads]
    out: dict = {"what": __doc__.splitlines()[0], "schedule": str(FOLDER.relative_to(ROOT))}

    t0 = time.perf_counter()
    ev = evaluate_schedule(cfg, {"fixed": K0, "scheduled": Ks}, loads)
    road = cfg.evaluation.roads[0]
    comfort = {str(L): float(e.figure("rms_acc_cabin_w", load=L, road=road).value)
               for f, L, e in ev.evaluations if f == "scheduled"}
    want = {L: v["scheduled"]["comfort"] for L, v in recorded["evaluation"].items()}
    agree = all(abs(comfort[L] - want[L]) <= 1e-9 * want[L] for L in want)
    out["evaluation"] = {"seconds": time.perf_counter() - t0, "loads": loads, "forms": 2,
                         "scheduled_comfort": comfort, "equals_committed": agree}
    print(json.dumps(out["evaluation"]), flush=True)

    t0 = time.perf_counter()
    th = np.linspace(0.0, 1.0, 201)
    sens = sensitivity_profile(Ks, th)
    out["sensitivity_profile"] = {"seconds": time.perf_counter() - t0, "loads": int(th.size), "max": float(sens.max())}
    print(json.dumps(out["sensitivity_profile"]), flush=True)

    t0 = time.perf_counter()
    c = certify(Ks, grid_points=cfg.schedule.certify_grid, check_points=cfg.schedule.check_points,
                max_depth=cfg.schedule.certify_depth)
    out["certificate"] = {"seconds": time.perf_counter() - t0, "certified": c.certified, "points": int(c.grid.size),
                          "depth": cfg.schedule.certify_depth}
    print(json.dumps(out["certificate"]), flush=True)

    t0 = time.perf_counter()
    problems = [LimitProblem.from_config(cfg, load=L).digital(Ks.Ts, max_sensitivity=None) for L in loads]
    res = tune_vertices(Ks, problems, max_iter=int(args.design_iterations), max_sensitivity=cfg.schedule.max_sensitivity,
                        knots="refine", interior=cfg.schedule.interior, order=cfg.schedule.order,
                        continuation=cfg.schedule.continuation, only=[1.0],
                        quantizers=measurement_quantizers(dict(cfg.noise.ranges)))
    sec = time.perf_counter() - t0
    out["knot_design"] = {"seconds": sec, "knot": 1.0, "steps": int(res.iterations),
                          "seconds_per_step": sec / max(int(res.iterations), 1), "message": res.message}
    print(json.dumps(out["knot_design"]), flush=True)

    first = json.loads((FOLDER / "first_run_schedule.json").read_text())
    out["recorded"] = {"first_run_seconds": first.get("seconds"), "redesign_seconds": recorded.get("seconds"),
                       "redesigned_loads": recorded["method"].get("designed_loads")}
    out["machine"] = {"platform": platform.platform(), "cpus": os.cpu_count(), "loadavg": os.getloadavg()}
    out["versions"] = versions()
    write_json(Path(args.out), out)
    return 0 if agree and c.certified else 1


if __name__ == "__main__":
    raise SystemExit(main())
