"""The comparison tables of issue 7: the limits of performance beside the LMI design of the default problem.

Run after

* ``synth run problems/default.yaml --out results/default``,
* ``synth limit problems/default.yaml --load L --basis 10,20 --realize --out results/limit/default_loadL``,
* ``synth limit problems/default.yaml --load L --order 14 --basis 10,16 --realize --out results/limit/default_digital_loadL``
* ``make tune`` (``synth tune``: the realized default design tuned against the spec, loads 1 and 0) and
  ``synth tune problems/default.yaml --controller results/default/controller.json --loads 1 --max-iter 80
  --out results/default/tuned_loaded``

(L = 1, 0): ``.venv/bin/python bench/compare_limit.py`` writes ``results/limit/comparison.md``.
Every figure is read from the verified result files; nothing is recomputed or typed in.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
POWER = ("power_supplied", "power_dissipated", "peak_power_supplied", "peak_power_dissipated")


def _fig(summary: dict, form: str, load: float, name: str, road: str | None = None, pulse: str | None = None):
    for f in summary["evaluation"]["figures"]:
        if (f["form"], f["load"], f["name"], f["road"], f["pulse"]) == (form, load, name, road, pulse):
            return f
    return None


def _read(path: Path) -> dict | None:
    return json.loads(path.read_text()) if path.is_file() else None


def _pct(value: float, passive: float) -> str:
    return f"{value:.4f} ({100 * (value / passive - 1):+.1f} %)"


def _failed_text(other: list[str], power: list[str]) -> str:
    head = "none" if not other else f"{len(other)}: {', '.join(other[:8])}{' …' if len(other) > 8 else ''}"
    return f"{head}; power references: {len(power)}"


def _split(failed: list[str]) -> tuple[list[str], list[str]]:
    power = [f for f in failed if f.split("@")[0] in POWER]
    return [f for f in failed if f not in power], power


def _limit_cell(lim: dict | None) -> str:
    if lim is None:
        return "-"
    ok = "verified" if lim["verification"] and lim["verification"]["passed"] else "NOT verified"
    sizes = ", ".join(str(h["n_poles"]) for h in lim["history"])
    conv = " → ".join(f"{h['value']:.4f}" for h in lim["history"])
    return f"{lim['value']:.4f} ({-100 * lim['improvement']:+.1f} %, {ok}; poles/channel {sizes}: {conv})"


def main() -> int:
    run = _read(ROOT / "results" / "default" / "summary.json")
    if run is None:
        print("results/default/summary.json missing: run `synth run problems/default.yaml` first", file=sys.stderr)
        return 1
    lines = [
        "# Limits of performance vs the realized LMI design (default problem, minor road, 25 m/s)",
        "",
        "Weighted cabin RMS (Table 4 vertical weight), exact axle delays, 12-bit measurement noise. A limit is",
        "the best comfort a class of controllers can reach under the real spec (every Table 2 pulse within its",
        "effective limit, 3σ suspension and tire deflections, 100 kN, noise-driven force ≤ 1 kN), computed as one",
        "convex Youla program and verified on the closed loop by the independent evaluation:",
        "",
        "* **continuous**: any stabilizing LTI output feedback (no sampling, no delay);",
        "* **digital**: any LTI controller run at Ts = 9.84 ms (eq. 4 for n_c = 14) behind a ZOH with one",
        "  sample of computation delay, input-sensitivity peak ≤ 2 (exact sampled-data pulses); no order bound.",
        "",
        "The LMI rows are `synth run problems/default.yaml` (H2 comfort + rear working space); the tuned rows",
        "are that realized controller tuned against the exact spec by `synth tune` (same order and Ts,",
        "`docs/tuning.md`), for the loaded truck only or for both loads with one controller.",
        "",
        "| load | passive | continuous limit | digital limit (Ts = 9.84 ms) | LMI full order | LMI discrete (realized) |",
        "|---|---|---|---|---|---|",
    ]
    survive = [
        "",
        "## What survives realization (n_c ≤ 14, Ts ≥ Ts(n_c), one-sample delay, 12-bit measurements)",
        "",
        "Each controller reduced (closed-loop-aware, Tustin w-plane for the digital one), discretized and",
        "evaluated against every limit. The Table 7 power references are listed apart: peak and mean",
        "supplied power are bilinear in the controller (force × rate), outside any convex design here.",
        "",
        "| load | controller | full order | n_c, Ts | comfort | worst pulse peak / limit | limits failed (power references apart) |",
        "|---|---|---|---|---|---|---|",
    ]
    for load in (1.0, 0.0):
        lim = _read(ROOT / "results" / "limit" / f"default_load{load:g}" / "limit.json")
        dig = _read(ROOT / "results" / "limit" / f"default_digital_load{load:g}" / "limit.json")
        f_full = _fig(run, "full", load, "rms_acc_cabin_w", road="minor")
        f_dis = _fig(run, "discrete", load, "rms_acc_cabin_w", road="minor")
        passive = f_full["passive_value"]
        lmi_dis = "-" if f_dis is None else (
            _pct(f_dis["value"], passive) + f" [n_c = {run['controller']['n_c']}, Ts = {1e3 * run['controller']['Ts']:.2f} ms]")
        lines.append("| " + " | ".join([f"{load:g}", f"{passive:.4f}", _limit_cell(lim), _limit_cell(dig),
                                         _pct(f_full["value"], passive), lmi_dis]) + " |")
        for label, rec in (("continuous limit", lim), ("digital limit", dig)):
            real = None if rec is None else rec.get("realization")
            if real is None:
                continue
            if "error" in real:
                survive.append("| " + " | ".join([f"{load:g}", label, str(rec["controller_order"]), "-", "-", "-",
                                                 "no reduction ≤ 14 keeps the loop stable: " + real["error"][:90]]) + " |")
                continue
            failed = (real.get("failed") or {}).get("discrete")
            other, power = _split(failed or [])
            c = float(real["comfort_rms"].get("discrete", "inf"))  # JSON writes non-finite numbers as strings
            comfort = "unstable / diverged" if c == float("inf") else _pct(c, passive)
            worst = float(real["worst_peak_ratio"].get("discrete", "inf"))
            text = "loop unstable" if failed is None else _failed_text(other, power)
            survive.append("| " + " | ".join([
                f"{load:g}", label, str(rec["controller_order"]), f"{real['order']}, {1e3 * real['Ts']:.2f} ms", comfort,
                "-" if worst == float("inf") else f"{worst:.3g}", text]) + " |")
        for folder in ("tuned", "tuned_loaded"):
            tuned = _read(ROOT / "results" / "default" / folder / "tune.json")
            if tuned is None or str(load) not in tuned["evaluation"]:
                continue
            label = f"LMI default, tuned for loads {', '.join(f'{x:g}' for x in tuned['loads'])} (`synth tune`)"
            t = tuned["evaluation"][str(load)].get("tuned", {})
            if "unstable" in t:
                survive.append(f"| {load:g} | {label} | {tuned['order']} | {tuned['order']}, {1e3 * tuned['Ts']:.2f} ms "
                               "| loop unstable at this load | - | - |")
                continue
            figs = [f for f in tuned["evaluation_figures"]["figures"] if f["form"] == "tuned" and f["load"] == load]
            tw = max((abs(f["value"] / f["limit"]) for f in figs if f["pulse"] and f["limit"]
                      and f["name"].startswith(("peak_defl", "peak_force"))), default=float("nan"))
            other, power = _split(t["failed"])
            survive.append("| " + " | ".join([
                f"{load:g}", label, str(tuned["order"]), f"{tuned['order']}, {1e3 * tuned['Ts']:.2f} ms",
                _pct(t["comfort"], passive), f"{tw:.3f}",
                _failed_text(other, power)]) + " |")
        fails = [f for f in run["evaluation"]["figures"] if f["form"] == "discrete" and f["load"] == load
                 and f["passed"] is False]
        names = sorted({f"{f['name']}@{f['pulse'] or f['road']}" for f in fails})
        other, power = _split(names)
        worst = max((abs(f["value"] / f["limit"]) for f in run["evaluation"]["figures"]
                     if f["form"] == "discrete" and f["load"] == load and f["pulse"] and f["limit"]
                     and f["name"].startswith(("peak_defl", "peak_force"))), default=float("nan"))
        survive.append("| " + " | ".join([
            f"{load:g}", "LMI default", str(run["controller"].get("full_order", "-")),
            f"{run['controller']['n_c']}, {1e3 * run['controller']['Ts']:.2f} ms",
            "-" if f_dis is None else _pct(f_dis["value"], passive), f"{worst:.3f}",
            _failed_text(other, power)]) + " |")
    lines += survive
    lines += [
        "",
        "Binding constraints of each limit: `results/limit/*/limit.json` (`active`). The digital limit's",
        "controller (`controller_limit.json`, discrete) is itself realizable but for its order (it holds a copy of",
        "the sampled truck); its reduction to n_c ≤ 14 is where the guarantees are lost: the Hankel singular",
        "values of the scaled controller fall slowly (σ15/σ1 ≈ 1e-3 with large gains), and the pulse peaks",
        "the Youla design balances at the limits move by tens of per cent.",
        "",
    ]
    out = ROOT / "results" / "limit" / "comparison.md"
    out.write_text("\n".join(lines))
    print(out.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
