"""Independent evaluation (synth.benchmark.pipeline.evaluate_controllers -> synth.benchmark.evaluate) of a
refined controller, loaded, as default.yaml's (formerly mixed_default.yaml) evaluation section; |S| on a dense grid."""
import json, sys, numpy as np
from synth.realize.export import controller_from_dict
from synth.benchmark.config import load_config
from synth.benchmark.pipeline import evaluate_controllers
from synth.benchmark.limit import LimitProblem
from synth.benchmark.truck import truck_model
from synth.lti.discretize import sampled_plant
from synth.lti.response import frequency_response
from synth.benchmark.evaluate import MEASUREMENTS
d = json.load(open(sys.argv[1])); K = controller_from_dict(d["discrete"] if "discrete" in d else d)
cfg = load_config("problems/default.yaml")
ev = evaluate_controllers(cfg, {"discrete": K})
print("instabilities", ev.instabilities, "passed_limits (power refs apart)", ev.passed_limits)
for form, load, e in ev.evaluations:
    F = e.figures
    print("comfort", [(round(f.value, 4), round(f.passive_value, 4)) for f in F if f.name == "rms_acc_cabin_w"])
    pk = sorted([(f.value / f.limit, f.name, getattr(f, "pulse", None)) for f in F if f.name.startswith("peak_") and "power" not in f.name and f.limit], reverse=True)[:3]
    print("worst peaks", pk)
    print("fails", [(f.name, f.value) for f in F if f.passed is False])
Ts = float(K.dt)
Gd = sampled_plant(truck_model(LimitProblem(load=1.0).params(), active=True), Ts, 1)
w = np.logspace(-2, np.log10(np.pi / Ts), 4000); z = np.exp(1j * w * Ts)
names = list(Gd.output_labels)
Gyu = frequency_response(Gd, z)[:, [names.index(m) for m in MEASUREMENTS], 3]
S = np.abs(1 / (1 - np.einsum("zk,zk->z", frequency_response(K, z)[:, 0, :], Gyu)))
print("n_c", K.nstates, "Ts", Ts, "|S| peak", S.max(), "at", w[S.argmax()], "pole radius max", np.abs(np.linalg.eigvals(K.A)).max())
