"""Benchmark of the sampled-data kernel (synth.lti.sampled), written to a results file.

Run ``.venv/bin/python bench/bench_sampled.py [--out results/bench_sampled.json] [--repeat 3]``.

* the evaluation's pulse set of the default design: the 5 pulses of Table 2, loaded and unloaded,
  on the evaluation's grids and horizons (``synth.benchmark.evaluate._simulate_pulse``): total wall time with
  the open-loop road responses (cache cleared) and the kernel part alone (road responses given);
* the tuner's use: one batch of 50 controllers (the default design, perturbed) through the loaded
  truck's 5 pulses with the running-max reducer (``_LoadModel.pulse_ratios``), and the spectral
  radius of the batch.

Times are the best of ``--repeat`` runs; nothing here asserts a goal.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench_sampled.json")
    ap.add_argument("--controller", type=Path, default=ROOT / "results" / "default" / "controller.json")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--batch", type=int, default=50)
    args = ap.parse_args(argv)
    import numpy as np

    from synth.benchmark import evaluate as ev
    from synth.benchmark.evaluate import constants as ev_constants
    from synth.benchmark.evaluate import controller as ev_controller
    from synth.benchmark.evaluate import models as ev_models
    from synth.benchmark.evaluate import pulses as ev_pulses
    from synth.realize.export import controller_from_dict
    from synth.benchmark.limit import LimitProblem
    from synth.lti.sampled import sampled_loop, simulate
    from synth.benchmark.params import TruckParameters
    from synth.results import versions, write_json
    from synth.benchmark.tune import ModalController, _LoadModel

    K = controller_from_dict(json.loads(args.controller.read_text())["discrete"])
    Ts = float(K.dt)
    ctrl = ev_controller._as_controller(K, noise=None, quantizers=None, delay_samples=1, noise_band=ev_constants._OMEGA_MAX)
    pulses = ev_constants._PULSE_NAMES
    v = 25.0
    rows: dict[str, object] = {}

    # 1. the evaluation's pulse set, loaded and unloaded
    cases = []
    for load in (1.0, 0.0):
        params = TruckParameters.at_load(load)
        poles = ev_models._closed_loop_poles(params, ctrl)
        cases.append((load, params, poles))

    def pulse_set() -> None:
        ev_pulses._open_loop_road_response.cache_clear()
        for _, params, poles in cases:
            for p in pulses:
                ev_pulses._simulate_pulse(params, v, p, ctrl, poles)

    rows["evaluation_pulse_set_s"] = _best(pulse_set, args.repeat)

    # the kernel part alone: road responses precomputed on the evaluation's grids
    kernel_runs = []
    n_fine = 0
    for load, params, poles in cases:
        P = ev_pulses._with_weights(ev_models._truck(params, True), ("acc_cabin", "acc_driver"), ev_models._weights()[0])
        loop = sampled_loop(P, Ts, y=list(ev.MEASUREMENTS), delay_samples=1)
        _, tau_t = ev_models._delays(params, v)
        for p in pulses:
            _, ld = ev_models._pulse_table()[p]
            dt, n, sub = ev_pulses._pulse_grid(ld, tau_t, poles, Ts, 0)
            road = ev_pulses._open_loop_road_response(params, v, p, dt, n)
            kernel_runs.append((loop, sub, road))
            n_fine += n

    def kernel_only() -> None:
        for loop, sub, road in kernel_runs:
            simulate(loop, K, sub, road=road)

    rows["kernel_pulse_set_s"] = _best(kernel_only, args.repeat)
    rows["pulse_set"] = {"pulses": list(pulses), "loads": [1.0, 0.0], "fine_steps_total": int(n_fine), "Ts": Ts}

    # 2. the tuner's batch
    t0 = time.perf_counter()
    model = _LoadModel(LimitProblem(load=1.0).digital(Ts, max_sensitivity=None), 8.0, 1.5e-3)
    rows["tuner_model_build_s"] = time.perf_counter() - t0
    mc, x0 = ModalController.from_ss(K)
    rng = np.random.default_rng(0)
    X = x0[None, :] * (1.0 + 1e-4 * rng.standard_normal((args.batch, x0.size)))
    X[:, : mc.n] = x0[None, : mc.n]  # keep the poles (stable members)
    rows["tuner_batch"] = {"controllers": args.batch, "pulses": [pm["pulse"] for pm in model.pulses],
                           "fine_steps_total": int(sum(pm["road"].shape[0] for pm in model.pulses))}
    rows["tuner_batch_pulse_ratios_s"] = _best(lambda: model.pulse_ratios(mc, X, per_signal=True), args.repeat)
    Ks = [mc.to_ss(x) for x in X]
    rows["tuner_batch_spectral_radius_s"] = _best(lambda: model.spectral_radius(Ks), args.repeat)
    print(json.dumps(rows, indent=1), flush=True)
    write_json(args.out, {"benchmark": "sampled-data kernel (synth.lti.sampled)", "machine": platform.platform(),
                          "versions": versions(), "controller": str(args.controller.relative_to(ROOT)),
                          "repeat": args.repeat, "results": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
