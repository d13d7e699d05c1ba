"""Sweep throughput (points per minute, 1 and 2 workers) and compiled-problem reuse vs rebuilding.

Usage::

    .venv/bin/python bench/bench_sweep.py                       # small LMI problem (tests/sweep_toy.py)
    .venv/bin/python bench/bench_sweep.py --problem problems/sweep_default.yaml \\
        --runner synth.benchmark.sweep:design_point --points 4 --no-eval  # the truck (minutes per point)

Writes ``results/bench_sweep.json`` (or ``--out``). Three measurements on the problem's sweep,
its first axis resampled to ``--points`` values (geometric between its smallest and largest):

1. ``reuse``: every point solved in this process by the runner with ``reuse=True`` (one compiled
   :class:`synth.synthesis.lmi.SynthesisProblem`, re-solved with new Parameter values) and with
   ``reuse=False`` (problem rebuilt per point); per-point wall time of each, and the ratio.
2. ``throughput``: :func:`synth.benchmark.sweep.run_sweep` from an empty folder with 1 and with 2 worker
   processes (process start-up included, as a user sees it), points per minute.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _label(path: str) -> str:
    """`path` relative to the repository when inside it (results must not name the machine's folders)."""
    p = Path(path).resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(path)
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]  # the default runner lives in tests/sweep_toy.py

import numpy as np  # noqa: E402

from synth.benchmark.config import load_config  # noqa: E402
from synth.results import versions, write_json  # noqa: E402
from synth.benchmark.sweep import _resolve_runner, expand_sweep, run_sweep  # noqa: E402


def resampled(cfg, n: int):
    """``cfg`` with the first sweep axis replaced by ``n`` geometric values over its range."""
    ax = cfg.sweep.axes[0]
    lo, hi = min(ax.values), max(ax.values)
    vals = [float(v) for v in np.geomspace(lo, hi, n)] if lo > 0 else [float(v) for v in np.linspace(lo, hi, n)]
    new_ax = ax.model_copy(update={"values": vals})
    sweep = cfg.sweep.model_copy(update={"axes": [new_ax, *cfg.sweep.axes[1:]]})
    return cfg.model_copy(update={"sweep": sweep})


def bench_reuse(cfg, runner: str, evaluate: bool) -> dict:
    fn = _resolve_runner(runner)
    pts = expand_sweep(cfg)
    cache: dict = {}
    fn(pts[0].config, outdir=None, evaluate=evaluate, cache=cache, reuse=True)  # compile (and warm imports)
    t_reuse, t_build = [], []
    for p in pts:
        t = time.perf_counter()
        fn(p.config, outdir=None, evaluate=evaluate, cache=cache, reuse=True)
        t_reuse.append(time.perf_counter() - t)
        t = time.perf_counter()
        fn(p.config, outdir=None, evaluate=evaluate, cache={}, reuse=False)
        t_build.append(time.perf_counter() - t)
    return {
        "points": len(pts),
        "reuse_s_per_point": statistics.median(t_reuse),
        "rebuild_s_per_point": statistics.median(t_build),
        "speedup": statistics.median(t_build) / statistics.median(t_reuse),
        "reuse_s": t_reuse,
        "rebuild_s": t_build,
    }


def bench_throughput(cfg, runner: str, evaluate: bool, workers: int) -> dict:
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        res = run_sweep(cfg, d, workers=workers, runner=runner, evaluate=evaluate)
        wall = time.perf_counter() - t
    ok = sum(r.status == "ok" for r in res.records)
    return {
        "workers": workers, "points": len(res.points), "ok": ok, "wall_s": wall,
        "points_per_minute": 60.0 * len(res.points) / wall,
        "reused_points": sum(r.reused for r in res.records),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=str(ROOT / "tests" / "data" / "toy_sweep.yaml"))
    ap.add_argument("--runner", default="sweep_toy:toy_point")
    ap.add_argument("--points", type=int, default=24)
    ap.add_argument("--no-eval", action="store_true")
    ap.add_argument("--out", default=str(ROOT / "results" / "bench_sweep.json"))
    args = ap.parse_args(argv)
    os.environ.setdefault("PYTHONPATH", os.pathsep.join([str(ROOT), str(ROOT / "tests")]))
    cfg = resampled(load_config(args.problem), args.points)
    evaluate = not args.no_eval
    out = {
        "problem": _label(args.problem), "runner": args.runner, "evaluate": evaluate, "cores": os.cpu_count(),
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "versions": versions(),
        "note": "2-core machine shared with other jobs: absolute times are indicative",
    }
    out["reuse"] = bench_reuse(cfg, args.runner, evaluate)
    print(f"reuse: {out['reuse']['reuse_s_per_point'] * 1e3:.1f} ms/point re-solved vs "
          f"{out['reuse']['rebuild_s_per_point'] * 1e3:.1f} ms/point rebuilt (x{out['reuse']['speedup']:.2f})")
    out["throughput"] = []
    for w in (1, 2):
        r = bench_throughput(cfg, args.runner, evaluate, w)
        out["throughput"].append(r)
        print(f"{w} worker(s): {r['points']} points in {r['wall_s']:.1f} s = {r['points_per_minute']:.1f} points/min")
    write_json(args.out, out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
