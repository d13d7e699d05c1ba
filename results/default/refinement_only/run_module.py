import json, sys, time
from synth.realize.export import controller_from_dict, controller_to_dict
from synth.benchmark.config import load_config
from synth.benchmark.refine import refine_realized, refine_problem
ctrl = sys.argv[1]; iters = int(sys.argv[2]); out = sys.argv[3]
d = json.load(open(ctrl)); K = controller_from_dict(d["discrete"] if "discrete" in d else d)
cfg = load_config("problems/default.yaml")
t = time.time()
r = refine_realized(K, refine_problem(cfg, float(K.dt), max_sensitivity=2.5), iterations=iters, progress=lambda m: print(m, f"[{time.time()-t:.0f}s]", flush=True))
print("final", r.final, "seconds", r.seconds)
json.dump(controller_to_dict(r.controller), open(out, "w"))
