"""`make bench`: every benchmark, each writing its own results file under results/.

- bench_run.py   — `synth run` wall time per stage (fast and default problems)
- bench_lmi.py   — LMI solve times / iterations, random plants of order 10, 20 (40 is slow), LMI vs Riccati
- bench_engine.py — synth (exact path / LMI) vs python-control vs a plain SGC LMI: case library, random plants 6-30
- bench_sweep.py — sweep throughput with 1 and 2 workers, compiled-problem reuse vs rebuild
- bench_front.py — the truck's Pareto front (problems/front.yaml, 2 workers): time, memory, the benchmark
  front's best points, beside the committed designs and limits
- bench_limit.py — time, memory and value of the Youla limit per basis size (continuous and digital)
- bench_sampled.py — the sampled-data kernel: the default design's pulse set (loaded + unloaded) and a
  batch of 50 controllers (the tuner's use)
- bench_alias.py — one exact sampled-data evaluation of the default design beside the fundamental-only one
- bench_certify.py — the scheduled truck controllers' stability certificate, proven vs chord estimate
- bench_schedule.py — the load-scheduled design: five-load evaluation, |S| on 201 loads, certificate, one knot

``--out`` names an index file listing what ran and where each result went.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BENCHES = [
    ("bench_run.py", ["--out", "results/bench_run.json"]),
    ("bench_lmi.py", ["--orders", "10", "20", "--out", "results/bench_lmi.json"]),
    ("bench_engine.py", ["--out", "results/bench_engine.json"]),
    ("bench_sweep.py", ["--out", "results/bench_sweep.json"]),
    ("bench_front.py", ["--out", "results/bench_front.json"]),
    ("bench_limit.py", ["--sizes", "10,20", "--loads", "1,0", "--digital-orders", "14",
                        "--out", "results/bench_limit.json"]),
    ("bench_sampled.py", ["--out", "results/bench_sampled.json"]),
    ("bench_alias.py", ["--out", "results/bench_alias.json"]),
    ("bench_certify.py", ["--out", "results/bench_certify.json"]),
    ("bench_schedule.py", ["--out", "results/bench_schedule.json"]),
]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/bench.json")
    ap.add_argument("--only", nargs="*", default=None, help="run only these scripts")
    args = ap.parse_args()
    index = []
    for script, extra in BENCHES:
        if args.only and script not in args.only:
            continue
        t0 = time.perf_counter()
        rc = subprocess.call([sys.executable, str(ROOT / "bench" / script), *extra], cwd=ROOT)
        index.append({"script": script, "args": extra, "exit_code": rc, "wall_s": time.perf_counter() - t0,
                      "result": extra[extra.index("--out") + 1]})
        print(f"{script}: exit {rc} in {index[-1]['wall_s']:.0f} s", flush=True)
    Path(ROOT / args.out).write_text(json.dumps({"benchmarks": index}, indent=2) + "\n")
    return 0 if all(r["exit_code"] == 0 for r in index) else 1


if __name__ == "__main__":
    sys.exit(main())
