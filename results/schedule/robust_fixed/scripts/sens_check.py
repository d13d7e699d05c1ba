"""|S| of a fixed controller on 201 uniform loads by the schedule module's own sampled-loop path
(synth.benchmark.schedule.sensitivity_profile, the certificate's loop), its pole radii, and the spectral
radius of the sampled loop with the delay at the same loads (the evaluation's loop model)."""
import json, sys
import numpy as np
from synth.benchmark.schedule import start_schedule, sensitivity_profile
from synth.benchmark.limit.youla import _nominal_loop
from synth.benchmark.limit import LimitProblem
from synth.benchmark.limit.prepare import truck_plants
from synth.realize.export import controller_from_dict

K = controller_from_dict(json.loads(open(sys.argv[1]).read()))
Ks, _mc = start_schedule(K)
th = np.linspace(0.0, 1.0, 201)
S = sensitivity_profile(Ks, th)
i = int(np.argmax(S))
print(f"|S| on 201 loads: max {S.max():.5f} at load {th[i]:.3f}; at the five loads "
      + ", ".join(f"{L:g}: {S[int(round(L * 200))]:.5f}" for L in (0, 0.25, 0.5, 0.75, 1)))
print(f"controller pole radius max {np.max(np.abs(np.linalg.eigvals(K.A))):.6f}, order {K.nstates}, Ts {K.dt}")
rho = []
for L in th:
    Gd = truck_plants(LimitProblem(load=float(L)).digital(float(K.dt), max_sensitivity=2.5))[1]
    rho.append(float(np.max(np.abs(np.linalg.eigvals(_nominal_loop(Gd, K)["A"])))))
rho = np.array(rho)
print(f"sampled loop with the delay, spectral radius on 201 loads: max {rho.max():.6f} at load {th[int(np.argmax(rho))]:.3f}")
json.dump({"thetas": th.tolist(), "sensitivity": S.tolist(), "spectral_radius": rho.tolist()},
          open(sys.argv[2], "w"))
