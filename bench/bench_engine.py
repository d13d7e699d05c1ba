"""Benchmark of the synthesis engine against python-control and a plain SGC LMI.

Run ``.venv/bin/python bench/bench_engine.py [--orders 6 12 20 30] [--lmi-orders 6 12 20 30]
[--out results/bench_engine.json]``.

For every case (the public case library of ``tests/reference_problems.py`` and seeded random
plants of the given orders, half of them with ``D22 ≠ 0``) and every method it records the
claimed value, the verified value (recomputed here on ``P.lft(K)``: ``synth.hinfnorm`` /
``synth.h2norm``; ``inf`` when the loop is unstable), the ratio of the verified value to the best
verified value of the case, and the wall time (s).  Methods:

- ``synth`` — ``synth.synthesize`` with ``method="auto"`` (the exact path where it applies);
- ``synth-lmi`` — ``synth.synthesize`` with ``method="lmi"`` (orders in ``--lmi-orders``);
- ``plain-sgc`` — a plain Scherer–Gahinet–Chilali H∞ LMI with the same solver (Clarabel, same
  tolerances) and nothing else (no scaling, back-off, pole guard), reconstructed with ``N = I``
  (orders in ``--lmi-orders``);
- ``python-control`` — ``control.hinfsyn`` / ``control.h2syn`` (SLICOT), its claimed γ beside the
  verified value of its controller (``hinfsyn`` only up to :data:`PEER_HINF_MAX_ORDER`).

``solve_seconds`` is the conic solving and problem setup of a synth call (``Diagnostics``), i.e.
the wall time without the verification; the LMI overhead over the plain SGC LMI is given on both.
``synth-lmi`` and ``plain-sgc`` runs shorter than :data:`TIMING_REPEAT_BELOW` s are timed as the fastest
of :data:`TIMING_REPEATS` runs.
``mixed_sgc_ex7`` is the trade-off min H2 s.t. H∞ ≤ b of SGC 1997 Ex. 7 (:data:`MIXED_BOUNDS`): the
LMI alone (``refine=False``) and the default (convex Youla refinement), claims against values
recomputed here.
``mixed_truck`` is min H2 of the comfort channel s.t. H∞ of the working-space channel (road and sensor
noise → rear suspension and tire deflection) ≤ f × its value at the H2 optimum (:data:`TRUCK_FACTORS`)
on the design plants of ``problems/fast.yaml`` (16 states) and ``problems/default.yaml`` (29 states):
claims against values recomputed here, the H2 optimum beside, wall time and the process's peak
resident memory after the row (``ru_maxrss``; the truck rows run first, so it is theirs).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
import warnings
from pathlib import Path

import control
import cvxpy as cp
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))

import synth  # noqa: E402
from synth.lti.analysis import spectral_abscissa  # noqa: E402
from synth.synthesis.lmi import solver_settings  # noqa: E402
from reference_problems import (  # noqa: E402
    julia_dc_servo,
    julia_mit,
    julia_numerical_difficulties,
    random_plant,
    riccati_plant,
    sgc_example7,
    sp_ex2_11,
    sp_ex3_8,
)


#: python-control's hinfsyn (SLICOT SB10AD γ iteration) ran for more than 2 minutes on the seeded
#: order-20 random plant on this machine (26 s at order 12): it is skipped above this order
PEER_HINF_MAX_ORDER = 12


def _verified(P, K, kind: str) -> float:
    cl = P.lft(K)
    if spectral_abscissa(cl) >= 0:
        return math.inf
    return float(synth.hinfnorm(cl) if kind == "hinf" else synth.h2norm(cl))


def plain_sgc_hinf(P) -> tuple[float, control.StateSpace]:
    """The plain SGC H∞ LMI (one solve, Clarabel, no extras) and its N = I reconstruction."""
    n, nu, ny, nw, nz = P.nx, P.nu, P.ny, P.nw, P.nz
    A, B1, B2, C1, C2, D11, D12, D21 = P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, n), symmetric=True)
    Ah, Bh, Ch, Dh = cp.Variable((n, n)), cp.Variable((n, ny)), cp.Variable((nu, n)), cp.Variable((nu, ny))
    g = cp.Variable()
    AA = cp.bmat([[A @ X + B2 @ Ch, A + B2 @ Dh @ C2], [Ah, Y @ A + Bh @ C2]])
    BB = cp.vstack([B1 + B2 @ Dh @ D21, Y @ B1 + Bh @ D21])
    CC = cp.hstack([C1 @ X + D12 @ Ch, C1 + D12 @ Dh @ C2])
    DD = D11 + D12 @ Dh @ D21
    M = cp.bmat([[AA + AA.T, BB, CC.T], [BB.T, -g * np.eye(nw), DD.T], [CC, DD, -g * np.eye(nz)]])
    XX = cp.bmat([[X, np.eye(n)], [np.eye(n), Y]])
    eps = 1e-7
    cons = [0.5 * (M + M.T) << -eps * np.eye(2 * n + nw + nz), 0.5 * (XX + XX.T) >> eps * np.eye(2 * n)]
    prob = cp.Problem(cp.Minimize(g), cons)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prob.solve(solver="CLARABEL", **solver_settings("CLARABEL"))
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise RuntimeError(f"plain SGC: {prob.status}")
    Xv, Yv = X.value, Y.value
    Mm = np.eye(n) - Xv @ Yv  # N = I
    DK = Dh.value
    CK = np.linalg.solve(Mm, (Ch.value - DK @ C2 @ Xv).T).T
    BK = Bh.value - Yv @ B2 @ DK
    rhs = Ah.value - BK @ C2 @ Xv - Yv @ B2 @ CK @ Mm.T - Yv @ (A + B2 @ DK @ C2) @ Xv
    AK = np.linalg.solve(Mm, rhs.T).T
    K = control.ss(AK, BK, CK, DK)
    if np.any(P.D22 != 0):
        K = control.feedback(K, control.ss([], [], [], P.D22), sign=-1)
    return float(g.value), K


def python_control(P, kind: str) -> tuple[float, control.StateSpace]:
    G = riccati_plant(P)
    if kind == "hinf":
        K, _, gamma, _ = control.hinfsyn(G, P.ny, P.nu)
        return float(gamma), K
    K = control.h2syn(G, P.ny, P.nu)
    return math.nan, K


def _random(n: int, seed: int, d22: bool):
    P = random_plant(n, rng=seed)
    if d22:
        g = np.random.default_rng(seed + 1)
        P = synth.GeneralizedPlant.from_matrices(P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21,
                                                 0.5 * g.standard_normal((P.ny, P.nu)))
    return P


def cases(orders, seeds) -> list[tuple[str, object, str, int]]:
    out = [
        ("sgc97_ex7_hinf", sgc_example7().channel(z=["zi_x1", "zi_u"]), "hinf", 3),
        ("sgc97_ex7_h2", sgc_example7().channel(z=["z2_x2", "z2_x3", "z2_u"]), "h2", 3),
        ("sp_ex2_11_1", sp_ex2_11(1), "hinf", 4),
        ("sp_ex2_11_2", sp_ex2_11(2), "hinf", 5),
        ("sp_ex3_8_1", sp_ex3_8(1), "hinf", 6),
        ("sp_ex3_8_2", sp_ex3_8(2), "hinf", 6),
        ("sp_ex3_8_3", sp_ex3_8(3), "hinf", 6),
        ("julia_mit", julia_mit(), "hinf", 4),
        ("julia_dc_servo", julia_dc_servo(), "hinf", 3),
        ("julia_numdiff", julia_numerical_difficulties(), "hinf", 2),
    ]
    for n in orders:
        for s in seeds:
            for d22 in (False, True):
                P = _random(n, s, d22)
                for kind in ("h2", "hinf"):
                    out.append((f"random_n{n}_s{s}{'_d22' if d22 else ''}_{kind}", P, kind, n))
    return out


def run(orders, lmi_orders, seeds) -> list[dict]:
    rows = []
    for name, P, kind, n in cases(orders, seeds):
        obj = synth.Hinf() if kind == "hinf" else synth.H2()
        methods = [("synth", lambda: _synth(P, obj, "auto"))]
        if kind == "h2" or n <= PEER_HINF_MAX_ORDER:
            methods.append(("python-control", lambda: python_control(P, kind)))
        if n in lmi_orders or n <= 6:
            methods.append(("synth-lmi", lambda: _synth(P, obj, "lmi")))
            if kind == "hinf":
                methods.append(("plain-sgc", lambda: plain_sgc_hinf(P)))
        case_rows = []
        for mname, fn in methods:
            t0 = time.perf_counter()
            _LAST_SOLVE.clear()
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    claimed, K = fn()
                dt = time.perf_counter() - t0
                solve_dt = _LAST_SOLVE.get("seconds", dt)
                ver = _verified(P, K, kind)
                err = None
            except Exception as exc:  # a failure is a result of the benchmark
                dt, claimed, ver, err = time.perf_counter() - t0, math.nan, math.inf, f"{type(exc).__name__}: {exc}"[:300]
                solve_dt = dt
            if err is None and mname in TIMING_REPEATED and dt < TIMING_REPEAT_BELOW:
                # short runs on a shared machine: the fastest of TIMING_REPEATS (both LMI methods alike)
                for _ in range(TIMING_REPEATS - 1):
                    t1 = time.perf_counter()
                    _LAST_SOLVE.clear()
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        fn()
                    d1 = time.perf_counter() - t1
                    dt, solve_dt = min(dt, d1), min(solve_dt, _LAST_SOLVE.get("seconds", d1))
            case_rows.append({"case": name, "kind": kind, "order": n, "d22": bool(np.any(P.D22 != 0)),
                              "method": mname, "claimed": claimed, "verified": ver, "seconds": dt,
                              "solve_seconds": solve_dt, "error": err})
            print(f"{name:<28} {mname:<15} claimed {claimed:10.5g} verified {ver:10.5g} {dt:8.2f} s"
                  + (f"  {err[:80]}" if err else ""), flush=True)
        best = min(r["verified"] for r in case_rows)
        for r in case_rows:
            r["ratio_to_best"] = r["verified"] / best if math.isfinite(best) and best > 0 else math.nan
        rows.extend(case_rows)
    return rows


#: the LMI methods whose wall time is the fastest of TIMING_REPEATS runs when one run is shorter than
#: TIMING_REPEAT_BELOW seconds (single runs of 0.05-0.3 s moved by 2× under the load of other sessions; with
#: 3 runs the order-6 median moved from 1.10× to 1.52× between two runs of the same code path, S&P Ex. 3.8
#: 0.04-0.07 s plain against 0.06-0.12 s; 7 interleaved runs gave 1.06× for both)
TIMING_REPEATED = ("synth-lmi", "plain-sgc")
TIMING_REPEATS = 7
TIMING_REPEAT_BELOW = 2.0

#: conic-solve + setup seconds of the last synth call (the verification measured apart)
_LAST_SOLVE: dict[str, float] = {}


def _synth(P, obj, method):
    r = synth.synthesize(P, [obj], method=method, check=False)
    bound = r.objectives[0].bound
    _LAST_SOLVE["seconds"] = r.diagnostics.solve_time + r.diagnostics.setup_time
    return bound, r.controller


#: the mixed trade-off of SGC 1997 Ex. 7 (min H2 s.t. H∞ ≤ b), b from near the H∞ optimum to the
#: H∞ norm of the H2-optimal loop
MIXED_BOUNDS = tuple(float(b) for b in np.geomspace(9.6, 23.6, 8))


def run_mixed() -> list[dict]:
    """SGC Ex. 7 trade-off: the LMI alone (refine=False) against the default (Youla refinement)."""
    P = sgc_example7()
    zi, z2 = ["zi_x1", "zi_u"], ["z2_x2", "z2_x3", "z2_u"]
    rows = []
    for b in MIXED_BOUNDS:
        objs = [synth.H2(z=z2), synth.Hinf(z=zi, bound=b)]
        for mname, kw in (("synth-lmi-only", {"refine": False}), ("synth", {})):
            t0 = time.perf_counter()
            r = synth.synthesize(P, objs, check=False, **kw)
            dt = time.perf_counter() - t0
            cl = P.lft(r.controller)  # recomputed here
            stable = spectral_abscissa(cl) < 0
            sub2 = control.ss(cl.A, cl.B, np.asarray(cl.C)[2:], np.asarray(cl.D)[2:])
            subi = control.ss(cl.A, cl.B, np.asarray(cl.C)[:2], np.asarray(cl.D)[:2])
            h2 = float(synth.h2norm(sub2)) if stable else math.inf
            hinf = float(synth.hinfnorm(subi)) if stable else math.inf
            h2o, hio = r.objectives
            rows.append({"bound": b, "method": mname, "path": r.diagnostics.method,
                         "h2_claimed": h2o.bound, "h2_verified": h2, "hinf_claimed": hio.bound, "hinf_verified": hinf,
                         "h2_claim_ratio": h2o.bound / h2, "hinf_claim_ratio": hio.bound / hinf,
                         "hinf_within_bound": bool(hinf <= b), "controller_order": int(r.controller.nstates),
                         "seconds": dt})
            print(f"mixed b={b:7.3f} {mname:<15} {r.diagnostics.method:<11} H2 {h2o.bound:9.5g}/{h2:9.5g} "
                  f"H∞ {hio.bound:9.5g}/{hinf:9.5g} order {r.controller.nstates:3d} {dt:6.2f} s", flush=True)
    return rows


#: H∞ bounds of the truck rows, relative to the channel's H∞ norm at the H2 optimum
TRUCK_FACTORS = (0.9, 0.7)
TRUCK_PROBLEMS = ("problems/fast.yaml", "problems/default.yaml")


def run_truck_mixed() -> list[dict]:
    """The truck's mixed H2 / H∞ design (module docstring); the default engine path."""
    import resource

    from synth.benchmark import pipeline
    from synth.benchmark.config import load_config

    rows = []
    for prob_file in TRUCK_PROBLEMS:
        cfg = load_config(str(ROOT / prob_file))
        cfg = cfg.model_copy(update={"solver": cfg.solver.model_copy(update={"method": "auto"})})
        _tp, _tp10, objs, prob, _ = pipeline._prepare(cfg, None)
        P = prob.plant
        comfort, work = objs[0], objs[1]

        def values(K):  # recomputed here, on each channel's closed loop
            if spectral_abscissa(P.lft(K)) >= 0:
                return math.inf, math.inf
            return (float(synth.h2norm(P.channel(w=comfort.w, z=comfort.z).lft(K))),
                    float(synth.hinfnorm(P.channel(w=work.w, z=work.z).lft(K))))

        h2opt = synth.synthesize(P, [synth.H2(w=comfort.w, z=comfort.z)])
        h2_0, hinf_0 = values(h2opt.controller)
        for f in TRUCK_FACTORS:
            b = f * hinf_0
            t0 = time.perf_counter()
            r = synth.synthesize(P, [synth.H2(w=comfort.w, z=comfort.z), synth.Hinf(w=work.w, z=work.z, bound=b)],
                                 check=False)
            dt = time.perf_counter() - t0
            h2, hinf = values(r.controller)
            c2, ci = r.objectives
            rows.append({"problem": prob_file, "states": P.nx, "factor": f, "bound": b, "path": r.diagnostics.method,
                         "h2_optimum": h2_0, "h2_claimed": c2.bound, "h2_verified": h2, "hinf_claimed": ci.bound,
                         "hinf_verified": hinf, "h2_claim_ratio": c2.bound / h2, "hinf_claim_ratio": ci.bound / hinf,
                         "h2_over_optimum": h2 / h2_0 - 1, "hinf_within_bound": bool(hinf <= b),
                         "controller_order": int(r.controller.nstates), "seconds": dt,
                         "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024})
            print(f"truck {P.nx} states f={f}: {r.diagnostics.method} H2 {c2.bound:.6g}/{h2:.6g} (optimum {h2_0:.6g}) "
                  f"H∞ {ci.bound:.6g}/{hinf:.6g} ≤ {b:.6g} order {r.controller.nstates} {dt:.1f} s", flush=True)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orders", type=int, nargs="+", default=[6, 12, 20, 30])
    ap.add_argument("--lmi-orders", type=int, nargs="+", default=[6, 12, 20, 30])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--out", default="results/bench_engine.json")
    ap.add_argument("--no-mixed", action="store_true", help="skip the SGC Ex. 7 mixed trade-off")
    ap.add_argument("--no-truck", action="store_true", help="skip the truck's mixed H2 / H∞ rows")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    truck = run_truck_mixed() if not a.no_truck else []
    rows = run(a.orders, a.lmi_orders, a.seeds)
    summary = {}
    for m in sorted({r["method"] for r in rows}):
        rs = [r for r in rows if r["method"] == m]
        summary[m] = {
            "cases": len(rs),
            "failures": sum(1 for r in rs if not math.isfinite(r["verified"])),
            "within_1pct_of_best": sum(1 for r in rs if r["ratio_to_best"] <= 1.01),
            "median_seconds": float(np.median([r["seconds"] for r in rs])),
        }
    overhead, overhead_solve = {}, {}
    for n in sorted({r["order"] for r in rows}):
        pairs, pairs_solve = [], []
        for case in {r["case"] for r in rows if r["order"] == n and r["kind"] == "hinf"}:
            t = {r["method"]: r["seconds"] for r in rows if r["case"] == case and r["error"] is None}
            ts = {r["method"]: r["solve_seconds"] for r in rows if r["case"] == case and r["error"] is None}
            if "synth-lmi" in t and "plain-sgc" in t:
                pairs.append(t["synth-lmi"] / t["plain-sgc"])
                pairs_solve.append(ts["synth-lmi"] / ts["plain-sgc"])
        if pairs:
            overhead[str(n)] = float(np.median(pairs))
            overhead_solve[str(n)] = float(np.median(pairs_solve))
    mixed = run_mixed() if not a.no_mixed else []
    out = {
        "what": "synth engine vs python-control (SLICOT) and a plain SGC LMI: claimed, verified (recomputed), "
                "ratio to the best verified value per case, seconds",
        "machine": {"python": platform.python_version(), "platform": platform.platform(),
                    "cvxpy": cp.__version__, "control": control.__version__},
        "rows": rows,
        "summary": summary,
        "lmi_overhead_vs_plain_sgc_median_by_order": overhead,
        "lmi_overhead_solve_only_median_by_order": overhead_solve,
        "mixed_sgc_ex7": mixed,
        "mixed_truck": truck,
        "wall_seconds": time.perf_counter() - t0,
    }
    path = ROOT / a.out
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=1, default=float))
    print(json.dumps({"summary": summary, "overhead": overhead, "overhead_solve_only": overhead_solve}, indent=1))
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
