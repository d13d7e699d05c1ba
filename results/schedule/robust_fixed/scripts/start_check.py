"""Cheap check of the two candidate starts: the refinement stage's design-model figures (_figures of each
load's own LimitData, margins at default) at the five loads of problems/robust_baseline.yaml
(run from the repository root: PYTHONPATH=. python results/schedule/robust_fixed/scripts/start_check.py [out.json])."""
import json, sys, time
from synth.benchmark.config import load_config
from synth.benchmark.limit import LimitProblem, prepare
from synth.benchmark.limit.closed_loop import input_sensitivity_norm
from synth.benchmark.refine import _directions, _figures
from synth.benchmark.tune import ModalController
from synth.realize.export import controller_from_dict

cfg = load_config("problems/robust_baseline.yaml")
starts = {"schedule_fixed": "results/schedule/fixed/controller_tuned.json",
          "h2_default_tuned": "results/h2_default/tuned/controller_tuned.json"}
out = {}
for name, path in starts.items():
    K = controller_from_dict(json.loads(open(path).read()))
    Ts = float(K.dt)
    mc, x = ModalController.from_ss(K)
    basis, V = _directions(mc, x)
    Kx = mc.to_ss(x)
    out[name] = {}
    for L in (1.0, 0.75, 0.5, 0.25, 0.0):
        t0 = time.perf_counter()
        p = LimitProblem.from_config(cfg, load=L).digital(Ts, max_sensitivity=2.5)
        d = prepare(p, basis, nominal=Kx, compress="gram", sensitivity_at_poles=True)
        f = _figures(d, mc, x, 0.998)
        v = dict(f.violations)
        v["sensitivity"] = max(v["sensitivity"], input_sensitivity_norm(Kx, d.Gd) / 2.5 - 1.0)
        worst = sorted(v.items(), key=lambda kv: -kv[1])[:6]
        out[name][L] = {"comfort": f.comfort, "passive": f.passive, "improvement": f.improvement,
                        "worst": max(v.values()), "top": worst}
        print(name, L, f"comfort {f.comfort:.4f} ({f.improvement:+.2%}) worst {max(v.values()):+.4f}",
              [(k, round(val, 4)) for k, val in worst if val > 0], f"{time.perf_counter() - t0:.0f}s", flush=True)
if len(sys.argv) > 1:  # optional: where to write the figures as JSON
    json.dump(out, open(sys.argv[1], "w"), indent=1, default=float)
