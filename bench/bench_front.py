"""Benchmark of the truck's Pareto front and of the realized designs beside it (issue 13).

Run ``.venv/bin/python bench/bench_front.py [--problem problems/front.yaml] [--workers 2]
[--out results/bench_front.json]``.

1. ``front``: :func:`synth.benchmark.sweep.run_sweep` of the problem from an empty folder with
   ``--workers`` processes (process start-up included, as a user sees it): wall time, peak resident
   memory of this process and of its workers (``ru_maxrss``), points ok / realized / holding every
   limit, and the best realized comfort with its worst pulse ratio (the benchmark front,
   :func:`synth.benchmark.sweep.spec_front`). The goal set in the issue is the whole front in ≤ 10 min
   on 2 cores (recorded beside it; nothing here asserts it).
2. ``designs``: the realized loaded comfort of the committed designs (``results/default/``, ``results/h2_default/``, the tuned
   folders, the limits in ``results/limit/``) beside the front's best point, read from their files.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _designs() -> list[dict]:
    rows = []
    for folder, what in (("default", "default (H2 LMI + refinement of the realized controller)"),
                         ("h2_default", "H2 default (LMI H2, the default until session 7)")):
        summ = ROOT / "results" / folder / "summary.json"
        if summ.is_file():
            s = json.loads(summ.read_text())
            for e in s.get("attainable", {}).get("entries", []):
                if e["load"] == 1.0:
                    rows.append({"design": f"{what}, results/{folder}", "comfort": e["design"].get("discrete"),
                                 "passive": e["passive"],
                                 "holds_every_limit_but_power_references": s.get("meets_limits_except_power_references")})
                    break
        for name in ("tuned_loaded", "tuned"):
            f = ROOT / "results" / folder / name / "tune.json"
            if f.is_file():
                row = json.loads(f.read_text())["evaluation"].get("1.0", {}).get("tuned")
                if row:
                    rows.append({"design": f"synth tune from it (results/{folder}/{name})", "comfort": row["comfort"],
                                 "passive": row["passive"],
                                 "holds_every_limit_but_power_references": row["holds_limits_except_power_references"]})
    for f in sorted((ROOT / "results" / "limit").rglob("limit.json")):
        r = json.loads(f.read_text())
        if float(r["problem"]["load"]) == 1.0:
            kind = "digital" if r["problem"].get("sample_time") else "continuous"
            rows.append({"design": f"limit of performance, {kind} ({f.parent.name})", "comfort": r["value"],
                         "passive": r["passive"]})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default=str(ROOT / "problems" / "front.yaml"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench_front.json")
    args = ap.parse_args(argv)
    from synth.benchmark.config import load_config
    from synth.benchmark.sweep import run_sweep, spec_front
    from synth.results import read_limit_records, versions, write_json

    cfg = load_config(args.problem)
    limit_records, _ = read_limit_records([ROOT / "results" / "limit"])
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_sweep(cfg, Path(tmp) / "front", workers=args.workers, limit_records=limit_records)
        wall = time.perf_counter() - t0
    load, road = float(cfg.evaluation.loads[0]), str(cfg.road.road_class)
    sp = spec_front(res.records, load=load, road=road)
    held = [p for p in sp if p.held]
    best = min(sp, key=lambda p: p.comfort) if sp else None
    best_held = min(held, key=lambda p: p.comfort) if held else None
    front = {
        "problem": str(Path(args.problem).resolve().relative_to(ROOT)) if Path(args.problem).resolve().is_relative_to(ROOT)
        else args.problem,
        "points": len(res.points), "ok": sum(r.status == "ok" for r in res.records), "realized": len(sp),
        "hold_every_limit": len(held), "workers": args.workers, "wall_s": wall, "goal_s": 600.0,
        "meets_goal": wall <= 600.0,
        "peak_rss_mb_self": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "peak_rss_mb_workers": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024,
        "best_comfort": None if best is None else best.to_dict(),
        "best_comfort_holding_every_limit": None if best_held is None else best_held.to_dict(),
    }
    out = {"benchmark": "truck Pareto front and realized designs", "machine": platform.platform(),
           "versions": versions(), "front": front, "designs": _designs()}
    write_json(args.out, out)
    print(json.dumps(out, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())
