"""Human-readable output of a design: the summary table, report.md and its plots.

Pure functions: plots come back as PNG bytes and the report as text; the
results writer (:mod:`synth.results`) puts them on disk.
"""

from __future__ import annotations

import io
import math

import control
import numpy as np

from synth.benchmark.spec import benchmark_spec

__all__ = ["relative_change", "format_change", "evaluation_table", "summary_text", "objective_rows", "make_plots", "report_markdown", "attainable_markdown", "comfort_response"]

_FORMS = ("passive", "full", "reduced", "discrete")
#: name of the evaluation figure that measures comfort (weighted cabin vertical RMS)
COMFORT_FIGURE = "rms_acc_cabin_w"


def _fmt(x, digits=4) -> str:
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if not math.isfinite(x):
        return str(x)
    return f"{x:.{digits}g}"


#: a relative change against the passive truck is printed only while the design's magnitude is at
#: most this many times the passive one (beyond, the passive value is ~0 for that figure, e.g. the
#: supplied power of a damper, and a percentage such as −1242357.5 % says nothing: the ratio is
#: printed instead, "×1.2e+04 passive")
MAX_RATIO = 10.0


def relative_change(value: float | None, passive: float | None) -> float | None:
    """Relative change of a figure's magnitude against the passive truck: ``|value|/|passive| − 1``.

    Negative means smaller than passive (a comfort RMS 17.5 % below passive is −0.175).
    None when either is missing or not finite, when the passive value is zero, or when
    ``|value| > MAX_RATIO·|passive|`` (a passive value of ~0: see :data:`MAX_RATIO`).
    """
    if value is None or passive is None:
        return None
    v, p = abs(float(value)), abs(float(passive))
    if not (math.isfinite(v) and math.isfinite(p)) or p == 0.0 or v > MAX_RATIO * p:
        return None
    return v / p - 1.0


def format_change(value: float | None, passive: float | None, digits: int = 1) -> str:
    """:func:`relative_change` as text: ``"−17.5 %"`` (true minus sign), ``"+3.0 %"``, ``"0.0 %"``.

    Beyond :data:`MAX_RATIO` the ratio is given (``"×1.2e+04 passive"``); ``"passive = 0"`` or
    ``"-"`` when there is no ratio.
    """
    if value is None or passive is None or not (math.isfinite(value) and math.isfinite(passive)):
        return "-"
    c = relative_change(value, passive)
    if c is None:
        return "passive = 0" if passive == 0 else f"×{abs(value) / abs(passive):.2g} passive"
    pct = round(100.0 * c, digits)
    if pct == 0:
        return f"{0:.{digits}f} %"
    return ("−" if pct < 0 else "+") + f"{abs(pct):.{digits}f} %"


def evaluation_table(ev, *, only_limits: bool = False) -> str:
    """Plain-text table of a :class:`synth.benchmark.pipeline.DesignEvaluation` for the report.

    Columns: form, scenario, figure, value, limit, printed limit, margin, passive value and the
    change against passive (:func:`format_change`).
    """
    header = (f"{'form':<9} {'scenario':<28} {'figure':<32} {'value':>11} {'limit':>11} {'printed':>9} "
              f"{'margin':>8} {'passive':>11} {'vs passive':>16}  ok")
    rows = [header, "-" * len(header)]
    for form, f in ev.figures:
        if only_limits and f.limit is None:
            continue
        mg = "" if f.margin is None else ("−" if f.margin < 0 else "+") + f"{abs(100 * f.margin):.1f} %"
        rows.append(
            f"{form:<9} {f.scenario.label():<28} {f.name + ' [' + f.unit + ']':<32} {_fmt(f.value):>11} "
            f"{_fmt(f.limit) if f.limit is not None else '':>11} "
            f"{_fmt(f.printed_limit) if f.printed_limit is not None else '':>9} {mg:>8} "
            f"{_fmt(f.passive_value) if f.passive_value is not None else '':>11} "
            f"{format_change(f.value, f.passive_value) if f.passive_value is not None else '':>16}  "
            f"{ {True: 'yes', False: 'NO', None: ''}[f.passed]}")
    rows.append(f"overall: {'PASS' if ev.passed else 'FAIL'} ({len(ev.failures)} failing)")
    return "\n".join(rows)


def objective_rows(result) -> list[dict]:
    """One row per objective: name, kind, channel, weight, LMI bound, verified (full and reduced)."""
    rows = []
    reduced = dict(zip([n for n, o in zip(result.objective_names, result.objectives) if o.kind != "poleregion"],
                       result.reduced_values))
    for name, o in zip(result.objective_names, result.synthesis.objectives):
        rows.append({
            "name": name,
            "kind": o.kind,
            "w": list(o.w) if o.w is not None else None,
            "z": list(o.z) if o.z is not None else None,
            "weight": o.weight,
            "bound": o.bound,
            "requested_bound": getattr(o, "requested_bound", None),
            "verified": o.verified,
            "verified_reduced": reduced.get(name),
            "lam": getattr(o, "lam", None),
            "ok": bool(o.ok),
        })
    return rows


def summary_text(result) -> str:
    """A readable summary: objectives (bound vs verified), realization, and the evaluation verdict."""
    lines = [f"design {result.config.name!r}  (config {result.config_hash})", ""]
    hdr = f"{'objective':<18} {'kind':<10} {'LMI bound':>11} {'verified':>11} {'reduced':>11}  ok"
    lines += [hdr, "-" * len(hdr)]
    for r in objective_rows(result):
        lines.append(
            f"{r['name']:<18} {r['kind']:<10} {_fmt(r['bound']):>11} {_fmt(r['verified']):>11} "
            f"{_fmt(r['verified_reduced']):>11}  {'yes' if r['ok'] else 'NO'}"
        )
    red = result.reduction
    dc = result.delay
    lines += [
        "",
        f"controller: full order {result.synthesis.controller.nstates} → n_c = {red.controller.nstates} "
        f"({red.method}), Ts = {result.Ts * 1e3:.2f} ms (eq. 4 minimum {_fmt(dc.Ts_min and dc.Ts_min * 1e3)} ms)",
        f"one-sample delay: {'stable' if dc.stable else 'UNSTABLE'} (spectral radius {dc.spectral_radius:.5f}; "
        f"ω_b·Ts = {_fmt(dc.wb_Ts, 3)})",
    ]
    ev = result.evaluation
    if ev is not None:
        n_lim = sum(1 for _form, f in ev.figures if f.passed is not None)
        fails = ev.failures
        lines += ["", f"evaluation: {n_lim - len(fails)}/{n_lim} limit checks passed"
                  + (f"; UNSTABLE in {len(ev.instabilities)} case(s)" if ev.instabilities else "")]
        for form, load, msg in ev.instabilities:
            lines.append(f"  UNSTABLE {form:<9} load {load:g}: {msg}")
        for form, f in fails[:15]:
            lines.append(f"  FAIL {form:<9} {f.scenario.label():<24} {f.name:<28} {_fmt(f.value)} vs {_fmt(f.limit)}")
        if len(fails) > 15:
            lines.append(f"  … and {len(fails) - 15} more (see summary.json)")
        for form, load, e in ev.evaluations:
            cand = [f for f in e.figures if f.name == COMFORT_FIGURE and f.scenario.road == result.config.road.road_class]
            if cand and cand[0].passive_value is not None:
                lines.append(f"  comfort (weighted cabin RMS, {cand[0].scenario.road}) load {load:g}, {form}: "
                             f"{_fmt(cand[0].value)} vs passive {_fmt(cand[0].passive_value)} "
                             f"({format_change(cand[0].value, cand[0].passive_value)})")
    lines.append("")
    lines.append("verdict: " + ("VERIFIED" if result.verified else "NOT VERIFIED") + (
        "" if ev is None else (", meets every limit" if ev.passed else (
            ", holds every limit but misses Table 7 power references" if ev.passed_limits
            else ", misses at least one limit"))))
    return "\n".join(lines)


# ----------------------------------------------------------------------------- closed loops
_Y = ("y_defl_front", "y_defl_rear", "y_acc_front", "y_acc_rear")


def comfort_response(params, K, v, omega, output="acc_cabin") -> np.ndarray:
    """|output / w_front|(jω) of the truck closed with ``u = K y``, exact axle delays.

    The loop is closed frequency by frequency (no state-space interconnection, so
    the direct feedthrough of the axle accelerometers poses no algebraic loop):
    ``H = G_ow + G_ou K (1 − G_yu K)⁻¹ G_yw``. A discrete ``K`` is evaluated at
    ``z = e^{jωTs}`` with its one-sample delay and the zero-order hold. ``K = None``
    is the passive truck.
    """
    from synth.lti.response import frequency_response
    from synth.benchmark.road import axle_delays
    from synth.benchmark.truck import truck_model

    tau_r, tau_t = axle_delays(params, v)
    road = np.stack([np.ones_like(omega), np.exp(-1j * omega * tau_r), np.exp(-1j * omega * tau_t)], axis=-1)
    T = truck_model(params, active=K is not None)
    outs, ins = list(T.output_labels), list(T.input_labels)
    G = np.asarray(frequency_response(T, 1j * omega))  # (n_omega, outputs, inputs)
    io = outs.index(output)
    iw = [ins.index(n) for n in ("w_front", "w_rear", "w_trailer")]
    Gow = np.einsum("fj,fj->f", G[:, io, iw], road)
    if K is None:
        return np.abs(Gow)
    iu = ins.index("u")
    iy = [outs.index(n) for n in _Y]
    Gyw = np.einsum("fij,fj->fi", G[:, iy][:, :, iw], road)  # (f, 4)
    Gyu = G[:, iy, iu]  # (f, 4)
    Gou = G[:, io, iu]
    if K.dt not in (0, None):
        Ts = float(K.dt)
        z = np.exp(1j * omega * Ts)
        Kf = np.asarray(frequency_response(K, z))[:, 0, :]
        zoh = np.where(omega * Ts > 1e-12, (1 - np.exp(-1j * omega * Ts)) / (1j * omega * Ts + 1e-300), 1.0)
        Kf = Kf * (np.exp(-1j * omega * Ts) * zoh)[:, None]
    else:
        Kf = np.asarray(frequency_response(K, 1j * omega))[:, 0, :]  # (f, 4)
    loop = 1.0 - np.einsum("fi,fi->f", Kf, Gyu)
    u = np.einsum("fi,fi->f", Kf, Gyw) / loop
    return np.abs(Gow + Gou * u)


def close_truck_loop(params, K: control.StateSpace | None) -> control.StateSpace:
    """The 10-DOF truck closed with a continuous ``u = K y`` (inputs w_front, w_rear, w_trailer).

    ``K = None`` gives the passive truck. The loop is closed by :func:`synth.benchmark.evaluate.close_loop`
    (the evaluation's own closure, exact with the accelerometers' force feedthrough).
    """
    from synth.lti.plant import close_loop
    from synth.benchmark.truck import truck_model

    T = truck_model(params, active=K is not None)
    outs = list(T.output_labels)
    if K is None:
        iw = [list(T.input_labels).index(n) for n in ("w_front", "w_rear", "w_trailer")]
        return control.ss(T.A, np.asarray(T.B)[:, iw], T.C, np.asarray(T.D)[:, iw],
                          inputs=["w_front", "w_rear", "w_trailer"], outputs=outs)
    return close_loop(T, K, _Y)


def pulse_traces(cfg, forms: dict, load: float, pulse: str) -> dict:
    """Pulse responses (exact delays) of the passive truck and every controller form, with the limits.

    Continuous forms by :func:`synth.benchmark.road.simulate_pulse`; a discrete form (the realized controller)
    by the evaluation's own sampled-data simulation (ZOH, the configured computation delay and 12-bit
    converters, :func:`synth.benchmark.evaluate.simulate_sampled_data`), so its trace is the one whose peaks the
    evaluation reports.  A form whose loop is unstable at this load is left out.
    """
    from synth.benchmark.limits import deflection_limits
    from synth.benchmark.params import TruckParameters
    from synth.benchmark.road import PULSES, simulate_pulse

    params = TruckParameters.at_load(load)
    if cfg.truck.factors:
        params = params.perturbed(**cfg.truck.factors)
    signals = ("defl_susp_rear", "defl_tire_rear", "defl_tire_trailer", "defl_cabin_front", "force_actuator")
    series = {sig: {} for sig in signals}
    t_ref = None
    sampled = {}
    for name, K in forms.items():
        if K is not None and K.dt not in (0, None):
            sampled[name] = K  # after the continuous forms: on their time grid
            continue
        sys = close_truck_loop(params, K)
        if np.max(np.linalg.eigvals(sys.A).real) >= 0:
            continue
        r = simulate_pulse(sys, PULSES[pulse], cfg.speed, params, t_end=4.0)
        t_ref = r.t if t_ref is None else t_ref
        for sig in signals:
            y = r.outputs.get(sig)
            if sig == "force_actuator" and K is None:
                y = -params.b_sr * r.outputs["rate_susp_rear"]  # the passive damper's force
            if y is not None:
                series[sig][name] = np.interp(t_ref, r.t, y)
    for name, K in sampled.items():
        r = _sampled_pulse(cfg, params, K, pulse)
        if r is None:
            continue
        if t_ref is None:
            t_ref = r["t"][r["t"] <= 4.0]
        for sig in signals:
            if sig in r:  # NaN beyond the simulated span (not a held value)
                series[sig][name] = np.interp(t_ref, r["t"], r[sig], left=np.nan, right=np.nan)
    lim = dict(deflection_limits(params))
    f_max = benchmark_spec().peak_force.value  # Table 7, from the data file
    lim["force_actuator"] = (-f_max, f_max)
    return {"t": t_ref, "signals": series, "limits": lim}


def _sampled_pulse(cfg, params, K, pulse: str) -> dict | None:
    """The evaluation's sampled-data pulse response of a discrete controller (None: unstable loop)."""
    from synth.benchmark.evaluate.controller import _as_controller
    from synth.benchmark.evaluate.models import _closed_loop_poles
    from synth.benchmark.evaluate.pulses import _simulate_pulse
    from synth.benchmark.spec import measurement_quantizers

    ctrl = _as_controller(K, noise=None, quantizers=measurement_quantizers(dict(cfg.noise.ranges)),
                          delay_samples=cfg.discretization.delay_samples, noise_band=1.0)
    poles = _closed_loop_poles(params, ctrl)
    if np.any(poles.real >= 0):
        return None
    series, _info = _simulate_pulse(params, cfg.speed, pulse, ctrl, poles)
    return series


# ----------------------------------------------------------------------------- plots
def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return buf.getvalue()


def make_plots(result) -> dict[str, bytes]:
    """Plots of the report as PNG bytes, by file name."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from synth.benchmark.comfort import vertical_weight
    from synth.benchmark.params import TruckParameters

    cfg = result.config
    out: dict[str, bytes] = {}
    omega = np.logspace(np.log10(2 * np.pi * 0.3), np.log10(2 * np.pi * 100), 600)
    forms = {"passive": None, "full": result.synthesis.controller, "reduced": result.reduction.controller,
             "discrete": result.discrete}
    for load in cfg.evaluation.loads:
        params = TruckParameters.at_load(load)
        if cfg.truck.factors:
            params = params.perturbed(**cfg.truck.factors)
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for name, K in forms.items():
            mag = comfort_response(params, K, cfg.speed, omega)
            ax.loglog(omega / (2 * np.pi), mag, label=name, lw=1.6 if name != "passive" else 2.2,
                      ls="--" if name == "discrete" else "-")
        Wv = vertical_weight()
        wm = np.abs(np.asarray(Wv(1j * omega)).ravel())
        ax2 = ax.twinx()
        ax2.semilogx(omega / (2 * np.pi), wm, color="gray", lw=1, ls=":", label="Table 4 weight")
        ax2.set_ylabel("comfort weight |W_v|")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("|cabin acceleration / front road height| [1/s²]")
        ax.set_title(f"Comfort channel, load {load:g}, {cfg.speed:g} m/s (exact axle delays)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)
        out[f"comfort_load{load:g}.png"] = _png(fig)

    # pulse responses against the limits
    traces = {}
    for load in cfg.evaluation.loads:
        for pulse in ("medium", "huge"):
            if pulse in cfg.evaluation.pulses:
                traces[f"{pulse}_load{load:g}"] = pulse_traces(cfg, forms, load, pulse)
    if traces:
        for key, tr in traces.items():
            if tr["t"] is None:
                continue
            fig, axes = plt.subplots(len(tr["signals"]), 1, figsize=(7, 2.0 * len(tr["signals"])), sharex=True)
            axes = np.atleast_1d(axes)
            for ax, (sig, series) in zip(axes, tr["signals"].items()):
                for form, y in series.items():
                    ax.plot(tr["t"], y, label=form, lw=1.2)
                lo, hi = tr["limits"].get(sig, (None, None))
                for lv in (lo, hi):
                    if lv is not None:
                        ax.axhline(lv, color="r", ls="--", lw=0.8)
                ax.set_ylabel(sig, fontsize=8)
                ax.grid(alpha=0.3)
            axes[0].legend(fontsize=7, ncol=4)
            axes[0].set_title(f"{key}: responses, printed Table 5/6/7 limits dashed")
            axes[-1].set_xlabel("time [s]")
            out[f"pulse_{key}.png"] = _png(fig)

    # order vs verified objectives
    table = result.reduction.table
    if table:
        fig, ax = plt.subplots(figsize=(7, 4))
        metric_names = sorted({k for row in table for k in (row.metrics or {})})
        methods = sorted({row.method for row in table})
        ref = result.reduction.reference or {}
        for m in methods:
            rows = sorted([r for r in table if r.method == m], key=lambda r: r.order)
            for k in metric_names:
                xs = [r.order for r in rows]
                ys = [(r.metrics.get(k, math.nan) / ref[k]) if ref.get(k) else math.nan for r in rows]
                ys = [y if math.isfinite(y) else math.nan for y in ys]
                ax.plot(xs, ys, marker="o", ms=3, label=f"{k} ({m})")
        ax.axhline(1 + cfg.reduction.tol, color="k", ls="--", lw=0.8)
        ax.axvline(result.reduction.controller.nstates, color="g", ls=":", lw=1)
        ax.set_yscale("log")
        ax.set_xlabel("controller order n_c")
        ax.set_ylabel("verified value / full-order value")
        ax.set_title("Reduction: order vs verified objectives (chosen order dotted)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6, ncol=2)
        out["order.png"] = _png(fig)
    return out


def attainable_markdown(attainable) -> list[str]:
    """The "Limit of performance" section of the report (empty when no limit record was found).

    Parameters
    ----------
    attainable : synth.benchmark.attainable.Attainable

    Returns
    -------
    list of str
        Markdown lines: the design's weighted cabin RMS per form beside the limit of its problem,
        with the share of the attainable improvement, then the notes and the records not used.
    """
    if attainable is None or not (attainable.entries or attainable.rejected):
        return []
    lines = ["## Limit of performance", ""]
    entries = attainable.entries
    if entries:
        forms = [f for f in ("full", "reduced", "discrete")  # the realized form always
                 if f == "discrete" or any(e.design.get(f) is not None for e in entries)]
        head = {"full": "full order", "reduced": "reduced", "discrete": "discrete (realized)"}
        lines += [
            f"Weighted cabin RMS ({COMFORT_FIGURE}, m/s²) beside the best any stabilizing LTI controller reaches "
            "under the same specification (`synth limit`); in parentheses the share of the attainable "
            "improvement, (passive − design)/(passive − limit).", "",
            "| load | road | passive | limit | limit verified | " + " | ".join(head[f] for f in forms)
            + " | limit file |",
            "|---|---|---|---|---|" + "---|" * len(forms) + "---|",
        ]
        for e in entries:
            cells = []
            for f in forms:
                x, fr = e.design.get(f), e.fraction.get(f)
                cells.append("-" if x is None else _fmt(x) + ("" if fr is None else f" ({100 * fr:.0f} %)"))
            lim = f"{_fmt(e.limit)} ({format_change(e.limit, e.passive)})"
            lines.append(f"| {e.load:g} | {e.road} | {_fmt(e.passive)} | {lim} | "
                         f"{'yes' if e.verified else '**no**'} | " + " | ".join(cells) + f" | `{e.file}` |")
        lines.append("")
        for e in entries:
            for c in e.conditions:
                lines.append(f"- load {e.load:g}, `{e.file}`: computed with {c}.")
            for n in e.notes:
                lines.append(f"- load {e.load:g}, `{e.file}`: {n}.")
    for f, reason in attainable.rejected:
        lines.append(f"- not used: `{f}`: {reason}.")
    lines.append("")
    return lines


def report_markdown(result, plots: list[str], attainable=None) -> str:
    """The report as Markdown, referencing the plot files by name.

    `attainable` (:class:`synth.benchmark.attainable.Attainable`, optional) adds the "Limit of performance"
    section after the evaluation (:func:`attainable_markdown`).
    """
    cfg = result.config
    lines = [f"# Design report: {cfg.name}", "", cfg.description or "", "",
             f"Config hash `{result.config_hash}`; plant: {result.plant.plant.nx} states "
             f"(design model {cfg.truck.design_dof} DOF, verified on 10 DOF); road filter fit error "
             f"{_fmt(result.plant.road_fit_error, 3)}.", "",
             "## Objectives: LMI bound vs verified value", "",
             "| objective | kind | w | z | weight | LMI bound | verified (full) | verified (reduced) | ok |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in objective_rows(result):
        lines.append(
            f"| {r['name']} | {r['kind']} | {', '.join(r['w'] or ['all'])} | {', '.join(r['z'] or ['all'])} | "
            f"{_fmt(r['weight'])} | {_fmt(r['bound'])} | {_fmt(r['verified'])} | {_fmt(r['verified_reduced'])} "
            f"| {'yes' if r['ok'] else '**no**'} |")
    dc = result.delay
    red = result.reduction
    lines += ["", "## Realization", "",
              f"- full order {result.synthesis.controller.nstates}, reduced to **n_c = {red.controller.nstates}** "
              f"by {red.method}; Ts = {result.Ts * 1e3:.3f} ms (eq. 4: Ts ≥ 0.002 + 0.00004 n_c²).",
              f"- one-sample computation delay: {'stable' if dc.stable else '**unstable**'}, spectral radius "
              f"{dc.spectral_radius:.5f} (without delay {dc.spectral_radius_no_delay:.5f}); ω_b·Ts = {_fmt(dc.wb_Ts, 3)}, "
              f"max |p|·Ts = {_fmt(dc.max_pole_Ts, 3)}.", ""]
    if dc.norms:
        lines += ["| norm | continuous | sampled-data with delay |", "|---|---|---|"]
        for k, v in dc.norms.items():
            lines.append(f"| {k} | {_fmt(v.get('continuous'))} | {_fmt(v.get('discrete'))} |")
        lines.append("")
    for m in dc.messages:
        lines.append(f"- {m}")
    if "order.png" in plots:
        lines += ["", "![order vs objectives](order.png)", ""]
    ev = result.evaluation
    if ev is not None:
        lines += ["## Evaluation against the benchmark limits", "",
                  "Exact axle delays; stochastic figures from spectra, pulses by time simulation; pulse limits "
                  "are the effective limits of docs/benchmark.md §4 (max of printed limit and passive peak).", "",
                  "Margin: distance to the limit relative to it (positive: held). \"vs passive\": change of "
                  "the figure's magnitude against the passive truck, |design|/|passive| − 1 (−17.5 %: 17.5 % "
                  f"below passive); where the design exceeds {MAX_RATIO:g}× a passive value of ~0 the ratio "
                  "is given instead.", "",
                  "```", evaluation_table(ev, only_limits=True), "```", ""]
    lines += attainable_markdown(attainable)
    for p in plots:
        if p.startswith(("comfort", "pulse")):
            lines += [f"![{p}]({p})", ""]
    lines += ["## Verdict", "", summary_text(result).splitlines()[-1], ""]
    return "\n".join(lines)
