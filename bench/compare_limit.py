"""The comparison table of issue 7: the Youla limit beside the LMI design of the default problem.

Run after `synth run problems/default.yaml --out results/default` and
`synth limit problems/default.yaml --load L --out results/limit/default_loadL` (L = 1, 0):
``.venv/bin/python bench/compare_limit.py`` writes ``results/limit/comparison.md``.
Every figure is read from the verified result files; nothing is recomputed or typed in.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _fig(summary: dict, form: str, load: float, name: str, road: str | None = None, pulse: str | None = None):
    for f in summary["evaluation"]["figures"]:
        if (f["form"], f["load"], f["name"], f["road"], f["pulse"]) == (form, load, name, road, pulse):
            return f
    return None


def main() -> int:
    run = json.loads((ROOT / "results" / "default" / "summary.json").read_text())
    lines = ["# Limit of performance vs the realized LMI design (default problem, minor road, 25 m/s)", "",
             "Weighted cabin RMS (Table 4 vertical weight), exact axle delays, 12-bit measurement noise. The limit is",
             "the best ANY stabilizing LTI output feedback can do under the real spec (every Table 2 pulse within its",
             "effective limit, 3σ deflections, 100 kN, noise force ≤ 1 kN), verified on the closed loop by an",
             "independent simulation; the LMI rows are `synth run problems/default.yaml` (H2 comfort + working space).",
             "",
             "| load | passive | limit (Youla, 20 poles/channel) | LMI full order | LMI reduced | LMI discrete (n_c, Ts, delay, 12-bit) | discrete limit checks failed |",
             "|---|---|---|---|---|---|---|"]
    for load in (1.0, 0.0):
        lim_path = ROOT / "results" / "limit" / f"default_load{load:g}" / "limit.json"
        lim = json.loads(lim_path.read_text()) if lim_path.is_file() else None
        row = [f"{load:g}"]
        f_full = _fig(run, "full", load, "rms_acc_cabin_w", road="minor")
        passive = f_full["passive_value"] if f_full else float("nan")
        row.append(f"{passive:.4f}")
        if lim:
            ok = "verified" if lim["verification"]["passed"] else "NOT verified"
            row.append(f"{lim['value']:.4f} ({-100 * lim['improvement']:+.1f} %, {ok})")
        else:
            row.append("-")
        for form in ("full", "reduced", "discrete"):
            f = _fig(run, form, load, "rms_acc_cabin_w", road="minor")
            row.append("-" if f is None else f"{f['value']:.4f} ({-100 * f['improvement']:+.1f} %)")
        fails = [f for f in run["evaluation"]["figures"] if f["form"] == "discrete" and f["load"] == load
                 and f["passed"] is False]
        row[-1] += f" [n_c = {run['controller']['n_c']}, Ts = {1e3 * run['controller']['Ts']:.2f} ms]"
        row.append(f"{len(fails)}: " + ", ".join(sorted({f['name'] for f in fails}))[:200])
        lines.append("| " + " | ".join(row) + " |")
    lines += ["", "Binding constraints of the limit: see `results/limit/default_load*/limit.json` (`active`).",
              "The gap between the limit and the LMI design is what a time-domain-aware design could still gain;",
              "the LMI design also misses limits the limit holds by construction (see the last column).", ""]
    out = ROOT / "results" / "limit" / "comparison.md"
    out.write_text("\n".join(lines))
    print(out.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
