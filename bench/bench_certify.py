"""Benchmark of the scheduled controller's stability certificate on the truck (issue 14).

Run ``.venv/bin/python bench/bench_certify.py [--out results/bench_certify.json]``.

For each committed scheduled truck controller (``results/schedule/*/controller_scheduled.json``):
:func:`synth.benchmark.schedule.certify` with the proven Taylor model (the default) and with the
chord estimate of a Lipschitz bound (``proven=False``): certified or not, certification points after
refinement, largest contraction, the independent check's largest spectral radius, wall time.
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


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "results" / "bench_certify.json"))
    args = ap.parse_args(argv)
    from synth.benchmark.schedule import certify
    from synth.realize.export import scheduled_controller_from_dict
    from synth.results import versions, write_json

    rows = []
    for f in sorted((ROOT / "results" / "schedule").glob("*/controller_scheduled.json")):
        Ks = scheduled_controller_from_dict(json.loads(f.read_text()))
        for proven in (True, False):
            t0 = time.perf_counter()
            c = certify(Ks, proven=proven)
            rows.append({"controller": str(f.relative_to(ROOT)), "method": c.lipschitz_source,
                         "certified": c.certified, "points": int(c.grid.size),
                         "largest_contraction": float(c.contraction.max()),
                         "check_max_spectral_radius": c.max_radius, "seconds": time.perf_counter() - t0})
            print(json.dumps(rows[-1]))
    write_json(Path(args.out), {"what": __doc__.splitlines()[0], "rows": rows,
                                "machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                                            "loadavg": os.getloadavg()},
                                "versions": versions()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
