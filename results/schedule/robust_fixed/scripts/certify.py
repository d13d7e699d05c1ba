import json, time
from synth.benchmark.schedule import certify, start_schedule
from synth.realize.export import controller_from_dict
K = controller_from_dict(json.load(open("results/schedule/robust_fixed/controller_tuned.json")))
Ks = start_schedule(K)[0]
t0 = time.time()
c = certify(Ks, grid_points=41, check_points=201, max_depth=16)
print(json.dumps({"certified": c.certified, "points": int(c.grid.size), "largest_contraction": float(c.contraction.max()),
                  "lipschitz_source": c.lipschitz_source, "failed_cells": [list(x) for x in c.failed],
                  "check_points": int(c.check_theta.size), "check_max_spectral_radius": c.max_radius, "seconds": time.time() - t0}))
