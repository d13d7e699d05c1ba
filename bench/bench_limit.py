"""Time and memory of the Youla limit of performance; limit value per basis size.

Usage: ``.venv/bin/python bench/bench_limit.py [--sizes 10,20,30] [--loads 1,0] [--digital-orders 14]``.
Writes ``results/bench_limit.json``: per load and basis size the limit value, improvement over the
passive truck, verified value, coefficient norm, cutting-plane statistics, wall time and peak
memory (tracemalloc of the Python heap, and the process peak RSS).  Goal: the converged basis of
the loaded default under 60 s on 2 cores.
"""

from __future__ import annotations

import argparse
import resource
import time
import tracemalloc
from pathlib import Path

from synth.benchmark.limit import LimitProblem, limit
from synth.results import to_jsonable, versions, write_json


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="10,20,30")
    ap.add_argument("--loads", default="1,0")
    ap.add_argument("--out", default="results/bench_limit.json")
    ap.add_argument("--digital-orders", default="",
                    help="also the digital limit at Ts(n_c) of eq. 4 for these orders, e.g. 14 or 10,14")
    args = ap.parse_args()
    sizes = [int(x) for x in args.sizes.split(",")]
    loads = [float(x) for x in args.loads.split(",")]
    orders = [None] + [int(x) for x in args.digital_orders.split(",") if x.strip()]
    rows = []
    for load, order in ((ld, o) for o in orders for ld in loads):
        problem = LimitProblem(load=load)
        if order is not None:
            from synth.lti.discretize import sample_time

            problem = problem.digital(sample_time(order))
        for n in sizes:
            tracemalloc.start()
            t0 = time.perf_counter()
            r = limit(problem, basis=(n,), verify=True)
            seconds = time.perf_counter() - t0
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
            v = r.verification
            row = {
                "load": load, "kind": "continuous" if order is None else f"digital, Ts(n_c = {order})",
                "Ts": problem.sample_time, "n_poles": n, "value": r.value, "passive": r.passive,
                "improvement": r.improvement, "verified_value": None if v is None else v.comfort_rms,
                "verified": None if v is None else v.passed,
                "worst_peak_ratio": None if v is None else v.worst_peak_ratio,
                "coef_norm": r.history[-1].coef_norm, "cuts": r.history[-1].cuts,
                "rounds": r.history[-1].iterations, "seconds": seconds,
                "python_heap_peak_mb": peak / 2**20,
                "active": [f"{a.name}@{a.scenario}" for a in r.active],
                "warnings": list(r.warnings),
            }
            rows.append(row)
            print(f"{row['kind']}: load {load:g} N={n:3d}: {r.value:.4f} ({100 * r.improvement:.1f} %), "
                  f"verified {row['verified_value']:.4f}, {seconds:.1f} s, heap {row['python_heap_peak_mb']:.0f} MB",
                  flush=True)
            write_json(Path(args.out), to_jsonable({
                "rows": rows, "max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                "goal": "converged basis of the loaded default under 60 s on 2 cores", "versions": versions(),
            }))


if __name__ == "__main__":
    main()
