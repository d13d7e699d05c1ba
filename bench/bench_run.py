"""Benchmark of `synth run`: wall time per stage of one design, written to a results file.

Run ``.venv/bin/python bench/bench_run.py [--problem problems/default.yaml] [--out results/bench_run.json]``.
The goal set in the issue is under 60 s for the default problem on 2 cores; the file records the
measured figures beside that goal (nothing here asserts it).
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _label(path: str) -> str:
    """`path` relative to the repository when inside it (results must not name the machine's folders)."""
    p = Path(path).resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(path)


def _loaded(res):
    ev = res.evaluation
    return [] if ev is None else [e for form, load, e in ev.evaluations if form == "discrete" and load == 1.0]


def _loaded_comfort(res) -> float | None:
    """The realized (discrete) weighted cabin RMS on the minor road, loaded truck (None if not evaluated)."""
    for e in _loaded(res):
        return float(e.figure("rms_acc_cabin_w", load=1.0, road="minor").value)
    return None


def _loaded_limits(res) -> bool | None:
    for e in _loaded(res):
        return bool(e.passed_limits)
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", action="append", default=None)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench_run.json")
    args = ap.parse_args(argv)
    from synth.benchmark.config import load_config
    from synth.benchmark.pipeline import run_design
    from synth.results import versions, write_json

    rows = []
    for prob in args.problem or [str(ROOT / "problems" / p) for p in ("fast.yaml", "default.yaml", "h2_default.yaml")]:
        cfg = load_config(prob)
        tracemalloc.start()
        t0 = time.perf_counter()
        res = run_design(cfg, evaluate=True)
        wall = time.perf_counter() - t0
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        d = res.synthesis.diagnostics
        rows.append({
            "problem": _label(prob), "wall_s": wall, "stages_s": dict(res.timings), "python_heap_peak_mb": peak / 2**20,
            "design_plant_states": res.synthesis.controller.nstates, "n_c": res.reduction.controller.nstates,
            "lmi_solves": d.solves, "lmi_iterations": d.iterations, "lmi_solve_s": d.solve_time,
            "goal_s": 60.0, "meets_goal": wall < 60.0,
            "loaded_discrete_comfort": _loaded_comfort(res),
            "holds_every_loaded_limit_but_power_references": _loaded_limits(res),
        })
        print(json.dumps(rows[-1], indent=1), flush=True)
    write_json(args.out, {"benchmark": "synth run per stage", "machine": platform.platform(),
                          "versions": versions(), "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
