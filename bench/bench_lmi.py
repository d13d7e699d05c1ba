"""Benchmark of the LMI synthesis: solve times and iterations, LMI next to Riccati.

Run ``.venv/bin/python bench/bench_lmi.py [--orders 10 20 40] [--out results/bench_lmi.json]``.
Each case is a named plant factory in :data:`CASES`; to add a plant (e.g. the truck), append
``CASES["truck"] = lambda: (plant, [objectives])``.  Random cases also run python-control's
``h2syn`` / ``hinfsyn`` and record the verified Riccati values (``hinfsyn``'s γ is its claim;
the verified norm of its controller is recorded beside it).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import control
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import synth  # noqa: E402
from reference_problems import quarter_car, random_plant, riccati_plant, sgc_example7  # noqa: E402

Case = Callable[[], tuple[synth.GeneralizedPlant, list]]
CASES: dict[str, Case] = {
    "sgc_ex7_hinf": lambda: (sgc_example7(), [synth.Hinf(z=["zi_x1", "zi_u"])]),
    "sgc_ex7_mixed": lambda: (sgc_example7(), [synth.H2(z=["z2_x2", "z2_x3", "z2_u"]),
                                               synth.Hinf(z=["zi_x1", "zi_u"], bound=15.0)]),
    "quarter_car_hinf": lambda: (quarter_car(), [synth.Hinf()]),
    "truck_fast_h2": lambda: _truck("fast.yaml"),
    "truck_default_h2": lambda: _truck("h2_default.yaml"),
}


def _truck(problem: str):
    """The truck design plant of a shipped problem (LQG-balanced, as `synth run` poses it)."""
    from synth.benchmark.plant import build_plant
    from synth.benchmark.config import load_config
    from synth.benchmark.pipeline import conditioned_plant, make_objectives

    cfg = load_config(ROOT / "problems" / problem)
    tp = build_plant(cfg)
    P, _ = conditioned_plant(cfg, tp)
    return P, make_objectives(cfg, tp)


def _f(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def run_case(name: str, plant: synth.GeneralizedPlant, objectives: list) -> dict:
    t0 = time.perf_counter()
    # the truck plants are posed as `synth run` poses them: no pole-guard disk (a 4n×4n cone)
    guard = None if name.startswith("truck") else 20.0
    try:
        res = synth.synthesize(plant, objectives, check=False, pole_guard=guard, method="lmi")  # the LMI path (bench_engine.py: auto)
    except synth.SynthError as exc:  # recorded, not fatal: a benchmark reports failures too
        return {"case": name, "nx": plant.nx, "objectives": [o.kind for o in objectives],
                "wall_s": time.perf_counter() - t0, "iterations": 0, "ok": False,
                "status": f"{type(exc).__name__}: {str(exc)[:200]}", "bounds": [], "verified": []}
    wall = time.perf_counter() - t0
    d = res.diagnostics
    return {
        "case": name, "nx": plant.nx, "objectives": [o.kind for o in res.objectives],
        "wall_s": wall, "solve_s": d.solve_time, "setup_s": d.setup_time, "solves": d.solves,
        "iterations": d.iterations, "optimum": d.optimum,
        "bounds": [o.bound for o in res.objectives], "verified": [_f(o.verified) for o in res.objectives],
        "note": "optimum is the cost: squared H2 norm for pure-H2 problems, norm otherwise; bounds are norms",
        "ok": res.verified, "status": res.status, "controller_fastest_pole": d.controller_fastest_pole,
        "plant_fastest_pole": d.plant_fastest_pole, "cond_I_XY": d.cond_I_XY, "t": _f(d.t),
    }


def run_random(nx: int, seed: int) -> list[dict]:
    P = random_plant(nx, nw=2, nu=1, nz=2, ny=2, rng=seed)
    G = riccati_plant(P)
    out = []
    for kind in ("h2", "hinf"):
        obj = synth.H2() if kind == "h2" else synth.Hinf()
        row = run_case(f"random_{kind}", P, [obj])
        t0 = time.perf_counter()
        if kind == "h2":
            K = control.h2syn(G, P.ny, P.nu)
            claim = math.nan
            ver = synth.h2norm(P.lft(K))
        else:
            K, _, claim, _ = control.hinfsyn(G, P.ny, P.nu)
            ver = synth.hinfnorm(P.lft(K))
        row.update(seed=seed, riccati_s=time.perf_counter() - t0, riccati_claim=_f(claim),
                   riccati_verified=_f(ver))
        out.append(row)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orders", type=int, nargs="*", default=[10, 20, 40])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "bench_lmi.json")
    args = ap.parse_args(argv)
    rows = []
    for name, make in CASES.items():
        P, objs = make()
        rows.append(run_case(name, P, objs))
        print(f"{name:>18} nx={rows[-1]['nx']:3d} {rows[-1]['wall_s']:7.2f} s  {rows[-1]['iterations']:4d} it")
    for nx in args.orders:
        for row in run_random(nx, args.seed):
            rows.append(row)
            print(f"{row['case']:>18} nx={nx:3d} {row['wall_s']:7.2f} s  {row['iterations']:4d} it  "
                  f"LMI {row.get('optimum', float('nan')):.6g} ({row['status']})  "
                  f"Riccati verified {row.get('riccati_verified')} ({row.get('riccati_s', float('nan')):.3f} s)")
    meta = {"python": platform.python_version(), "numpy": np.__version__, "control": control.__version__,
            "machine": platform.machine(), "date": time.strftime("%Y-%m-%dT%H:%M:%S")}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps({"meta": meta, "rows": rows}, indent=2))
    tmp.replace(args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
