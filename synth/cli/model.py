"""``synth model``: modes, damping and static tire loads of the truck model."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.table import Table

from synth.cli import app

console = Console()
err_console = Console(stderr=True)


@app.command("model")
def model(
    load: float = typer.Option(1.0, "--load", help="trailer load fraction, 1 = loaded, 0 = unloaded"),
    active: bool = typer.Option(True, "--active/--passive",
                                help="active plant (b_sr = 0, the actuator replaces the rear damper) or passive truck"),
    dof: int = typer.Option(10, "--dof", help="model size: 10, 6, 4 or 2"),
    json_file: Path = typer.Option(None, "--json", help="write M, B, K, B_u, B_w and the state space to this JSON file"),
) -> None:
    """Print natural frequencies, damping ratios, dominant DOF and static tire compressions."""
    from synth.exceptions import SynthError
    from synth.benchmark.limits import TIRE
    from synth.benchmark.params import TruckParameters
    from synth.results import system_to_dict, write_json
    from synth.benchmark.truck import modal_analysis, second_order_model, static_deflections, truck_model

    if json_file is not None:  # before computing: --json must be a writable file path
        from synth.results import check_output_dir
        from synth.cli.common import fail

        if json_file.is_dir():
            fail(f"--json {str(json_file)!r} is a folder; it must be a file path")
        try:
            check_output_dir(json_file.parent, option="folder")
        except SynthError as exc:
            fail(f"--json {str(json_file)!r}: its folder cannot be written: {exc}")
    try:
        params = TruckParameters.at_load(load)
        so = second_order_model(params, active=active, dof=dof)
        modes = modal_analysis(params, active=active, dof=dof)
        sys = truck_model(params, active=active, dof=dof)
    except SynthError as exc:
        err_console.print(f"[red]error:[/red] {exc}")
        raise typer.Exit(1) from None

    kind = "active (b_sr = 0)" if active else "passive"
    table = Table(title=f"{dof}-DOF truck, load {load:g}, {kind}")
    for col in ("mode", "f [Hz]", "damping", "eigenvalue [rad/s]", "dominant DOF"):
        table.add_column(col, justify="right" if col != "dominant DOF" else "left")
    for k, md in enumerate(modes, 1):
        ev = md.eigenvalue
        table.add_row(str(k), f"{md.freq_hz:.3f}", f"{md.damping:.3g}",
                      f"{ev.real:.4g} {'+' if ev.imag >= 0 else '-'} {abs(ev.imag):.4g}j", md.dominant_dof)
    console.print(table)

    static = static_deflections(so)
    tires = Table(title="static tire compression [m] (Table 6 is for the loaded truck)")
    for col in ("tire", "model", "Table 6"):
        tires.add_column(col, justify="right" if col != "tire" else "left")
    for wheel in ("front", "rear", "trailer"):
        key = f"tire_{wheel}"
        if key in static:
            printed = TIRE.static_compression[f"defl_{key}"]
            tires.add_row(wheel, f"{-static[key]:.4f}", f"{printed:.3f}")
    console.print(tires)

    if json_file is not None:
        data = {
            "load": load, "active": active, "dof": dof,
            "dof_names": list(so.dof_names),
            "M": so.M, "B": so.B, "K": so.K, "B_u": so.B_u, "B_w": so.B_w,
            "B_w_inputs": ["w_front", "w_rear", "w_trailer"],
            "parameters": params.as_dict(),
            "state_space": system_to_dict(sys),
            "modes": [{"freq_hz": m.freq_hz, "damping": m.damping, "dominant_dof": m.dominant_dof,
                       "eigenvalue": m.eigenvalue} for m in modes],
            "static_tire_compression": {k: -v for k, v in static.items() if k.startswith("tire_")},
        }
        path = write_json(json_file, data)
        console.print(f"wrote {path}")
