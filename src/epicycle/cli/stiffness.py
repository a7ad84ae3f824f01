"""``epicycle stiffness``: the time-varying mesh stiffness."""

import math
from pathlib import Path
from typing import Annotated

import typer

from epicycle.cli.common import (
    GearsetCommand,
    GearsetOption,
    LoadOption,
    PresetOption,
    SpeedOption,
    app,
    check_output,
    console,
    fail,
    resolve_gearset,
    writing,
)


@app.command(cls=GearsetCommand)
def stiffness(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    fault: Annotated[
        list[str] | None,
        typer.Option(
            "--fault",
            "-f",
            help="Tooth fault, e.g. missing_tooth:p1_1 (repeatable; see 'epicycle faults').",
        ),
    ] = None,
    duration: Annotated[float, typer.Option(help="Length of the record (s).")] = 0.26,
    fs: Annotated[float, typer.Option("--fs", help="Sampling frequency (Hz).")] = 51200.0,
    speed: SpeedOption = None,
    load: LoadOption = None,
    mesh: Annotated[
        list[str] | None, typer.Option("--mesh", "-m", help="Mesh types to show (repeatable).")
    ] = None,
    time_origin: Annotated[
        str,
        typer.Option(
            help="'gearset' (each stage's clock) or 'fault' (t = 0 when the "
            "first fault's tooth comes into contact)."
        ),
    ] = "gearset",
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write .png, .csv or .h5.", dir_okay=False)
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite --out if it exists.")] = False,
) -> None:
    """Time-varying mesh stiffness, healthy or with tooth faults.

    Every mesh of every planet, as a table, a plot or a file.
    """
    import numpy as np

    from epicycle.gearset.faults import FaultSpecError, parse_fault
    from epicycle.io.files import atomic_write
    from epicycle.io.stiffness_file import SUFFIXES
    from epicycle.stiffness.phasing import mesh_instances, phase_in_mesh_periods
    from epicycle.stiffness.tvms import mesh_stiffness

    gs = resolve_gearset(
        gearset, preset, speed, load, needs="stiffness", command="epicycle stiffness"
    )
    try:
        faults = [parse_fault(spec, gs) for spec in fault or []]
    except FaultSpecError as exc:
        raise fail(str(exc)) from None
    if not (math.isfinite(duration) and duration > 0):
        raise fail(f"--duration must be a positive number of seconds, got {duration}")
    highest = max(s.mesh_frequency_hz for s in gs.kinematics.stages.values())
    if not (math.isfinite(fs) and fs > 4 * highest):
        raise fail(
            f"--fs must exceed 4 × the highest mesh frequency ({4 * highest:.1f} Hz) to "
            f"show the tooth-pair changes, got {fs}"
        )
    if time_origin not in ("gearset", "fault"):
        raise fail(f"--time-origin must be 'gearset' or 'fault', got {time_origin!r}")
    if time_origin == "fault" and not faults:
        raise fail("--time-origin fault needs a --fault")
    unknown = [m for m in mesh or [] if m not in gs.meshes]
    if unknown:
        raise fail(f"no mesh {unknown[0]!r}; meshes: {', '.join(gs.meshes)}")
    if out is not None:
        if out.suffix.lower() not in SUFFIXES:
            raise fail(f"--out must end in {', '.join(SUFFIXES)}, got {out.name}")
        check_output(out, overwrite=force, option="--out")
    n = round(duration * fs)
    try:
        result = mesh_stiffness(gs, np.arange(n) / fs, faults=faults, time_origin=time_origin)
    except ValueError as exc:  # damage that does not fit the tooth, e.g. a crack too deep
        raise fail(f"{', '.join(f.spec for f in faults)}: {exc}") from None
    if out is not None:
        with writing(out):
            if out.suffix.lower() == ".png":
                with atomic_write(out) as partial:
                    result.plot(meshes=mesh, path=partial)
            else:
                result.save(out, overwrite=force)
        typer.echo(f"wrote {out}")
        return
    from rich.table import Table

    table = Table(title=f"Mesh stiffness, {duration:g} s at {fs:g} Hz")
    for col in (
        "mesh",
        "planet",
        "phase (T_m)",
        "min (N/m)",
        "max (N/m)",
        "mean (N/m)",
        "damping (N·s/m)",
    ):
        table.add_column(col, justify="left" if col == "mesh" else "right")
    instances = mesh_instances(gs)
    for name in result.names:
        inst = instances[name]
        if mesh and inst.mesh not in mesh:
            continue
        reference = next(i for i in instances.values() if i.stage == inst.stage)
        t_mesh = inst.mesh_period_s
        k = result[name]
        table.add_row(
            inst.mesh,
            str(inst.planet + 1),
            f"{phase_in_mesh_periods(inst.pitch_time_s - reference.pitch_time_s, t_mesh):+.3f}",
            f"{k.min():.4g}",
            f"{k.max():.4g}",
            f"{result.mean_stiffness[inst.mesh]:.4g}",
            f"{result.damping[inst.mesh]:.4g}" if inst.mesh in result.damping else "–",
        )
    console().print(table)
