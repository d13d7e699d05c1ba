"""Per load and form of a tune.json: comfort vs passive and every failed limit (power references apart) with
its value over its limit."""
import json, sys
d = json.load(open(sys.argv[1]))
figs = d["evaluation_figures"]["figures"]
POWER = ("power_supplied", "peak_power_supplied", "peak_power_dissipated", "power_dissipated")
for form in ("start", "tuned"):
    for L in sorted({f["load"] for f in figs}, reverse=True):
        c = next(f for f in figs if f["form"] == form and f["load"] == L and f["name"] == "rms_acc_cabin_w" and f["road"] == "minor")
        bad = [f for f in figs if f["form"] == form and f["load"] == L and f["passed"] is False
               and not f["name"].startswith(POWER)]
        print(f"{form:5s} load {L:4g}: comfort {c['value']:.4f} (passive {c['passive_value']:.4f}, "
              f"{c['value'] / c['passive_value'] - 1:+.2%}); {len(bad)} limits missed"
              + "".join(f"\n      {f['name']}@{f['pulse'] or f['road']}: {f['value']:.6g} vs limit {f['limit']:.6g} "
                        f"(x{f['value'] / f['limit']:.5f})" for f in bad))
m = d["method"]
print("steps", m.get("iterations"), "feasible_on_design_model", m.get("feasible_on_design_model"), m.get("message"),
      f"seconds {d['seconds']:.0f}")
