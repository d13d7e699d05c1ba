"""Time of one exact sampled-data evaluation of the default design beside the fundamental-only one.

Usage: ``.venv/bin/python bench/bench_alias.py [--controller results/default/controller.json]``.
Writes ``results/bench_alias.json``: per load (loaded, unloaded) the wall time of the stochastic part
(frequency responses and every road figure, minor + motorway) with the exact model (the held force's
harmonics, :mod:`synth.lti.aliasing`, and the road band above the grid) and with the fundamental-only
model, the comfort RMS of each, and the wall time of the whole exact evaluation (both loads, both
roads, all five pulses; goal: under 30 s on 2 cores).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

from synth.benchmark import evaluate as E
from synth.benchmark.evaluate import constants as E_constants
from synth.benchmark.evaluate import controller as E_controller
from synth.benchmark.evaluate import models as E_models
from synth.benchmark.evaluate import stochastic as E_stochastic
from synth.realize.export import controller_from_dict
from synth.benchmark.params import TruckParameters
from synth.results import versions, write_json


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--controller", default="results/default/controller.json")
    ap.add_argument("--form", default="discrete")
    ap.add_argument("--out", default="results/bench_alias.json")
    args = ap.parse_args()
    d = json.loads(Path(args.controller).read_text())
    K = controller_from_dict(d[args.form] if args.form in d else d)
    rows = []
    for load in (1.0, 0.0):
        p = TruckParameters.at_load(load)
        ctrl = E_controller._as_controller(K, noise=None, quantizers=None, delay_samples=1, noise_band=E_constants._OMEGA_MAX)
        poles = E_models._check_stable(p, ctrl, load)
        row = {"load": load}
        for name, harmonics in (("exact", True), ("fundamental_only", False)):
            t0 = time.perf_counter()
            sp = E_stochastic._spectral(p, 25.0, ctrl, poles, harmonics=harmonics)
            vals = {road: E_stochastic._stochastic_values(p, 25.0, road, ctrl, sp, harmonics) for road in ("minor", "motorway")}
            row[f"{name}_s"] = time.perf_counter() - t0
            row[f"{name}_rms_acc_cabin_w_minor"] = vals["minor"]["acc_cabin_w"]
            row[f"{name}_rms_defl_susp_rear_minor"] = vals["minor"]["defl_susp_rear"]
        rows.append(row)
        print(row, flush=True)
    t0 = time.perf_counter()
    ev = E.evaluate(K, loads=(1.0, 0.0))
    full = time.perf_counter() - t0
    out = {
        "controller": args.controller, "form": args.form, "rows": rows,
        "full_exact_evaluation_s": full, "full_exact_evaluation_goal_s": 30.0,
        "figures": len(ev.figures), "cpus": os.cpu_count(), "versions": versions(),
    }
    print(f"full exact evaluation (2 loads, 2 roads, 5 pulses): {full:.1f} s", flush=True)
    write_json(Path(args.out), out)


if __name__ == "__main__":
    main()
