"""Conservatism of the energy-to-peak pulse bounds (issue 13, docs/synthesis.md).

Usage: ``.venv/bin/python bench/bench_pulse_bounds.py [--problem problems/default_mixed.yaml]``.
Designs the problem (``synth.benchmark.pipeline.run_design``, no evaluation), closes its reduced
controller on the 10-DOF design-model plant of its chosen design pass (the lag model it was designed
with) built with ``pulse_model.form: energy`` and each split ``k = 1, 2``, and writes ``results/bench_pulse_bounds.json``: per pulse and output the energy-to-peak
bound ``‖T_{z, w_pulse}‖₂`` (synth.benchmark.pulse_bounds), the exact peak of the pulse response of the
same loop and their ratio (≥ 1), plus the wall time of the table.
"""

from __future__ import annotations

import argparse
import time

from synth.benchmark.config import load_config
from synth.benchmark.pipeline import run_design
from synth.benchmark.plant import build_plant
from synth.benchmark.pulse_bounds import pulse_bound_table
from synth.results import versions, write_json

OUTPUTS = ("defl_tire_rear", "defl_susp_rear", "defl_cabin_front", "force")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--problem", default="problems/default_mixed.yaml")
    ap.add_argument("--out", default="results/bench_pulse_bounds.json")
    args = ap.parse_args()
    cfg = load_config(args.problem)
    t0 = time.perf_counter()
    res = run_design(cfg, evaluate=False)
    t_design = time.perf_counter() - t0
    K = res.reduction.controller
    chosen = next((p for p in res.design_passes if p.chosen), None)
    delay = cfg.design.delay if chosen is None else cfg.design.delay.model_copy(update={"Ts": chosen.Ts_design})
    rows = []
    t0 = time.perf_counter()
    for split in (1, 2):
        c = cfg.model_copy(update={
            "truck": cfg.truck.model_copy(update={"design_dof": 10}),
            "design": cfg.design.model_copy(update={"delay": delay}),  # the chosen pass's lag model
            "pulse_model": cfg.pulse_model.model_copy(update={"form": "energy", "split": split})})
        cl = build_plant(c).plant.lft(K)
        weights = {p: c.pulse_model.input_weight(p) for p in c.pulse_model.pulses}
        for b in pulse_bound_table(cl, c.pulse_model.pulses, OUTPUTS, split=split, weights=weights):
            rows.append({"pulse": b.pulse, "output": b.output, "split": b.split, "bound": b.bound,
                         "peak": b.peak, "ratio": b.ratio})
    t_table = time.perf_counter() - t0
    write_json(args.out, {
        "problem": args.problem, "n_c": int(K.nstates), "Ts": float(res.Ts),
        "units": "deflections per unit of their smaller limit, force per weights.force_scale",
        "rows": rows, "seconds": {"design": t_design, "table": t_table}, "versions": versions(),
    })
    for r in rows:
        print(f"k={r['split']} {r['pulse']:6s} {r['output']:16s} bound {r['bound']:.4g} peak {r['peak']:.4g} "
              f"ratio {r['ratio']:.2f}")


if __name__ == "__main__":
    main()
