"""The ``epicycle`` command line."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from epicycle.gearset import (
    DEFAULT_PRESET,
    GearSet,
    GearSetError,
    list_presets,
    load_preset,
    preset_text,
)
from epicycle.gearset import load as load_file
from epicycle.summary import gearset_summary

app = typer.Typer(
    name="epicycle",
    help="Planetary and compound planetary gear sets: geometry, kinematics, fault timing.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)

GearsetOption = Annotated[
    Path | None,
    typer.Option("--gearset", "-g", help="Gear-set description (TOML file).", dir_okay=False),
]
PresetOption = Annotated[
    str | None,
    typer.Option("--preset", "-p", help=f"Built-in gear set (default: {DEFAULT_PRESET})."),
]
SpeedOption = Annotated[
    float | None,
    typer.Option("--speed", help="Input speed in r/min (overrides the description)."),
]
LoadOption = Annotated[
    float | None,
    typer.Option("--load", help="Load torque in N·m (overrides the description)."),
]


def _fail(message: str, code: int = 2) -> typer.Exit:
    Console(stderr=True).print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    return typer.Exit(code)


def resolve_gearset(
    gearset: Path | None, preset: str | None, speed: float | None = None, load: float | None = None
) -> GearSet:
    """The gear set named on the command line, at the operating point asked for."""
    if gearset is not None and preset is not None:
        raise _fail("give either --gearset FILE or --preset NAME, not both")
    if speed is not None and (not math.isfinite(speed) or speed == 0):
        raise _fail(f"--speed must be a non-zero number of r/min, got {speed}")
    if load is not None and (not math.isfinite(load) or load < 0):
        raise _fail(f"--load must be a torque of 0 N·m or more, got {load}")
    try:
        gs = load_file(gearset) if gearset is not None else load_preset(preset or DEFAULT_PRESET)
        if speed is not None or load is not None:
            gs = gs.with_operating(input_speed_rpm=speed, load_torque_nm=load)
    except GearSetError as exc:
        raise _fail(str(exc)) from None
    return gs


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.3f}"


def _tables(summary: dict[str, Any]) -> list[Table]:
    op = summary["operating"]
    head = Table(title=f"Gear set {summary['gearset']['name']}", show_header=False)
    head.add_row("source", str(summary["gearset"]["source"]))
    if summary["gearset"]["reference"]:
        head.add_row("reference", summary["gearset"]["reference"])
    head.add_row("fixed", ", ".join(op["fixed"]))
    head.add_row(
        "input",
        f"{op['input']} at {op['input_speed_rpm']:.6g} r/min ({op['input_speed_hz']:.6g} Hz)",
    )
    head.add_row("output", f"{op['output']}, load {op['load_torque_nm']:.6g} N·m")
    head.add_row("ratio", f"{op['ratio']:.4f}")

    members = Table(title="Members")
    for col in (
        "member",
        "kind",
        "speed (Hz)",
        "speed (r/min)",
        "rel. carrier (Hz)",
        "torque (N·m)",
    ):
        members.add_column(col, justify="left" if col in ("member", "kind") else "right")
    for name, m in summary["members"].items():
        members.add_row(
            name,
            m["kind"],
            f"{m['speed_hz']:.4f}",
            f"{m['speed_rpm']:.2f}",
            f"{m['speed_rel_carrier_hz']:.4f}",
            f"{m['torque_nm']:.2f}",
        )

    stages = Table(title="Stages")
    for col in (
        "stage",
        "kind",
        "planets",
        "mesh freq. (Hz)",
        "mesh period (s)",
        "Willis ratio",
        "carrier-frame drive",
    ):
        stages.add_column(col, justify="left" if col in ("stage", "kind") else "right")
    for sid, s in summary["stages"].items():
        stages.add_row(
            sid,
            s["kind"],
            f"{s['planet_count']} × {'+'.join(s['planet_groups'])}",
            f"{s['mesh_frequency_hz']:.3f}",
            f"{s['mesh_period_s']:.5f}",
            f"{s['willis_ratio']:.4f}",
            "sun → ring" if s["sun_drives_in_carrier_frame"] else "ring → sun",
        )

    meshes = Table(title="Meshes")
    for col in ("mesh", "stage", "kind", "centre dist. (mm)", "α_w (°)", "contact ratio"):
        meshes.add_column(col, justify="left" if col in ("mesh", "kind") else "right")
    for name, m in summary["meshes"].items():
        meshes.add_row(
            name,
            m["stage"],
            m["kind"],
            f"{m['center_distance_m'] * 1e3:.3f}",
            _deg(m["operating_pressure_angle_rad"]),
            f"{m['contact_ratio']:.3f}",
        )

    faults = Table(title="Fault characteristic frequencies")
    faults.add_column("gear")
    faults.add_column("frequency (Hz)", justify="right")
    for name, f in summary["fault_frequencies_hz"].items():
        faults.add_row(name, f"{f:.4f}")

    timing = Table(title="Damaged planet tooth: meshes, interval and period")
    for col in (
        "planet",
        "first → second mesh",
        "interval (s)",
        "period (s)",
        "contact (mesh periods)",
    ):
        timing.add_column(
            col, justify="left" if col in ("planet", "first → second mesh") else "right"
        )
    for name, t in summary["planet_fault_timing"].items():
        timing.add_row(
            name,
            " → ".join(t["meshes"]),
            f"{t['interval_s']:.4f}",
            f"{t['period_s']:.4f}",
            " / ".join(f"{c:.2f}" for c in t["contact_mesh_periods"]),
        )
    out = [head, members, stages, meshes, faults, timing]

    for sid, s in summary["stages"].items():
        tri = s.get("meshed_planet_triangle")
        if tri:
            t = Table(title=f"Stage {sid}: meshed-planet triangle", show_header=False)
            t.add_row("angle at carrier centre (°)", _deg(tri["angle_at_centre_rad"]))
            t.add_row("angle at sun-side planet (°)", _deg(tri["angle_at_sun_planet_rad"]))
            t.add_row("angle at ring-side planet (°)", _deg(tri["angle_at_ring_planet_rad"]))
            t.add_row("planet–planet centre line (°)", _deg(tri["planet_planet_line_rad"]))
            out.append(t)
    return out


@app.command()
def info(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    speed: SpeedOption = None,
    load: LoadOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object (SI).")] = False,
) -> None:
    """Geometry, speeds, mesh and fault frequencies, and damaged-planet-tooth timing."""
    gs = resolve_gearset(gearset, preset, speed, load)
    summary = gearset_summary(gs)
    if as_json:
        typer.echo(json.dumps(summary, indent=2))
        return
    console = Console()
    for table in _tables(summary):
        console.print(table)


@app.command()
def presets() -> None:
    """List the built-in gear sets."""
    for name in list_presets():
        gs = load_preset(name)
        typer.echo(f"{name}\t{gs.spec.description}")


@app.command("export-preset")
def export_preset(
    name: Annotated[str, typer.Argument(help="Preset name.")],
    out: Annotated[Path, typer.Argument(help="TOML file to write.", dir_okay=False)],
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing file.")] = False,
) -> None:
    """Write a preset's TOML description to a file, as a start for your own gear set."""
    try:
        text = preset_text(name)
    except GearSetError as exc:
        raise _fail(str(exc)) from None
    if out.exists() and not force:
        raise _fail(f"{out} exists; pass --force to overwrite it")
    out.write_text(text, encoding="utf-8")
    typer.echo(f"wrote {out}")


@app.command()
def faults(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
) -> None:
    """How to write a tooth fault for --fault, and the gears it can sit on."""
    from epicycle.faults import COMMON_OPTIONS, FAULT_KINDS

    gs = resolve_gearset(gearset, preset)
    table = Table(title="--fault KIND:GEAR[:key=value]...")
    table.add_column("kind")
    table.add_column("options (value with unit, e.g. depth=2mm, angle=45deg)")
    for kind, params in FAULT_KINDS.items():
        options = [
            f"{k}=… ({meaning}{'' if required else ', optional'})"
            for k, (_, required, meaning) in params.items()
        ]
        options += [f"{k}=… ({meaning})" for k, meaning in COMMON_OPTIONS.items()]
        table.add_row(kind, "\n".join(options))
    console = Console()
    console.print(table)
    gears = [s.sun for s in gs.stages.values()] + sorted({s.ring for s in gs.stages.values()})
    gears += [n for g in gs.planet_groups.values() for n in g.planet_names]
    console.print(f"gears of {gs.name}: {', '.join(gears)}")
    console.print(
        "examples: missing_tooth:p1_1   crack:p2s_1:depth=2mm:flank=s2-p2s   "
        "pitting:s1:tooth=4:radius=52mm:extent=2mm:width=5mm:depth=0.2mm"
    )


@app.command()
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
    """Time-varying mesh stiffness of every mesh, healthy or with tooth faults."""
    import numpy as np

    from epicycle.faults import FaultSpecError, parse_fault
    from epicycle.stiffness.output import SUFFIXES
    from epicycle.stiffness.phasing import mesh_instances, phase_in_mesh_periods
    from epicycle.stiffness.tvms import mesh_stiffness

    gs = resolve_gearset(gearset, preset, speed, load)
    try:
        faults = [parse_fault(spec, gs) for spec in fault or []]
    except FaultSpecError as exc:
        raise _fail(str(exc)) from None
    if not (math.isfinite(duration) and duration > 0):
        raise _fail(f"--duration must be a positive number of seconds, got {duration}")
    highest = max(s.mesh_frequency_hz for s in gs.kinematics.stages.values())
    if not (math.isfinite(fs) and fs > 4 * highest):
        raise _fail(
            f"--fs must exceed 4 × the highest mesh frequency ({4 * highest:.1f} Hz) to "
            f"show the tooth-pair changes, got {fs}"
        )
    if time_origin not in ("gearset", "fault"):
        raise _fail(f"--time-origin must be 'gearset' or 'fault', got {time_origin!r}")
    if time_origin == "fault" and not faults:
        raise _fail("--time-origin fault needs a --fault")
    unknown = [m for m in mesh or [] if m not in gs.meshes]
    if unknown:
        raise _fail(f"no mesh {unknown[0]!r}; meshes: {', '.join(gs.meshes)}")
    if out is not None:
        if out.suffix.lower() not in SUFFIXES:
            raise _fail(f"--out must end in {', '.join(SUFFIXES)}, got {out.name}")
        if out.exists() and not force:
            raise _fail(f"{out} exists; pass --force to overwrite it")
    n = round(duration * fs)
    try:
        result = mesh_stiffness(gs, np.arange(n) / fs, faults=faults, time_origin=time_origin)
    except ValueError as exc:  # damage that does not fit the tooth, e.g. a crack too deep
        raise _fail(f"{', '.join(f.spec for f in faults)}: {exc}") from None
    if out is not None:
        if out.suffix.lower() == ".png":
            result.plot(meshes=mesh, path=out)
        else:
            result.save(out)
        typer.echo(f"wrote {out}")
        return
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
            f"{result.damping[inst.mesh]:.4g}",
        )
    Console().print(table)


def _parse_faults(gs: GearSet, specs: list[str] | None):
    from epicycle.faults import FaultSpecError, parse_fault

    try:
        return [parse_fault(spec, gs) for spec in specs or []]
    except FaultSpecError as exc:
        raise _fail(str(exc)) from None


@app.command()
def simulate(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    fault: Annotated[
        list[str] | None,
        typer.Option("--fault", "-f", help="Tooth fault (repeatable; see 'epicycle faults')."),
    ] = None,
    speed: SpeedOption = None,
    load: LoadOption = None,
    duration: Annotated[float, typer.Option(help="Length of the record (s).")] = 1.0,
    fs: Annotated[float, typer.Option("--fs", help="Sampling frequency (Hz).")] = 5120.0,
    channel: Annotated[
        list[str] | None,
        typer.Option(
            "--channel",
            "-c",
            help="Sensor channel(s) to write (default rot_acc:r): rot_acc:<member>, "
            "acc|vel|disp:<body>.<x|y|theta>, mesh_force:<mesh>, bearing_force:<member>.<x|y>, "
            "housing_acc[:<angle_deg>[:pass]].",
        ),
    ] = None,
    settle: Annotated[
        float, typer.Option(help="Settling time dropped before the record (s).")
    ] = 0.05,
    method: Annotated[
        str,
        typer.Option(
            help="'fox-goodwin' (default), 'explicit' (central differences) or a "
            "solve_ivp method: BDF, Radau, LSODA."
        ),
    ] = "fox-goodwin",
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write .h5 or .csv.", dir_okay=False)
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write a waveform/spectrum .png.", dir_okay=False)
    ] = None,
    snr: Annotated[
        float | None, typer.Option("--snr", help="Measurement noise: SNR in dB (default none).")
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the measurement noise.")] = 0,
    speed_ripple: Annotated[
        tuple[float, float] | None,
        typer.Option(
            help="Slow speed fluctuation: relative amplitude and frequency (Hz), "
            "e.g. --speed-ripple 0.01 1."
        ),
    ] = None,
    states: Annotated[
        bool,
        typer.Option(help="HDF5: also write every DOF's signals and the mesh forces."),
    ] = True,
    force: Annotated[bool, typer.Option("--force", help="Overwrite existing files.")] = False,
) -> None:
    """Simulate the vibration of the gear set (healthy or with tooth faults)."""
    from rich.progress import Progress

    from epicycle.dynamics.integrate import SimulationError
    from epicycle.dynamics.integrate import simulate as run_simulation
    from epicycle.dynamics.output import SUFFIXES
    from epicycle.dynamics.sensors import DEFAULT_CHANNEL

    gs = resolve_gearset(gearset, preset, speed, load)
    faults = _parse_faults(gs, fault)
    for target, suffixes in ((out, SUFFIXES), (plot, (".png",))):
        if target is None:
            continue
        if target.suffix.lower() not in suffixes:
            raise _fail(f"{target.name}: use one of {', '.join(suffixes)}")
        if target.exists() and not force:
            raise _fail(f"{target} exists; pass --force to overwrite it")
    channels = channel or [DEFAULT_CHANNEL]
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.dynamics.sensors import check_channels

    model = GearSetModel(gs, faults)
    try:
        check_channels(channels, gs, model.dof_labels, model.mesh_names)
    except KeyError as exc:
        raise _fail(str(exc.args[0])) from None
    try:
        with Progress(transient=True) as bar:
            task = bar.add_task("simulating", total=1.0)
            response = run_simulation(
                gs, duration, fs_hz=fs, faults=faults, settle_s=settle, method=method,
                noise_snr_db=snr, seed=seed, model=model, speed_ripple=speed_ripple,
                progress=lambda done: bar.update(task, completed=done),
            )  # fmt: skip
    except (SimulationError, ValueError) as exc:
        raise _fail(str(exc)) from None
    if out is not None:
        response.save(out, channels, states=states)
        typer.echo(f"wrote {out}")
    if plot is not None:
        response.plot(channels[0], path=plot)
        typer.echo(f"wrote {plot}")
    info = response.solver
    table = Table(title=f"{gs.name}: {duration:g} s at {fs:g} Hz", show_header=False)
    table.add_row("faults", ", ".join(f.spec for f in faults) or "none")
    table.add_row("solver", str(info["method"]))
    if "step_s" in info:
        table.add_row(
            "step",
            f"{info['step_s'] * 1e6:.2f} µs ({info['substeps']} per sample), "
            f"highest mode {info['highest_frequency_hz']:.0f} Hz",
        )
    table.add_row(
        "wall time",
        f"{info['wall_time_s']:.2f} s ({duration / info['wall_time_s']:.1f}× real time)",
    )
    for name in channels:
        x = response.channel(name)
        table.add_row(name, f"RMS {np.sqrt(np.mean(x**2)):.4g}, peak {np.abs(x).max():.4g}")
    Console().print(table)


@app.command()
def modes(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write the table as .csv.", dir_okay=False)
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite --out.")] = False,
) -> None:
    """Natural frequencies and mode types of the mean-stiffness model."""
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.dynamics.modal import modes as modal_analysis

    gs = resolve_gearset(gearset, preset)
    if out is not None and out.exists() and not force:
        raise _fail(f"{out} exists; pass --force to overwrite it")
    result = modal_analysis(GearSetModel(gs, mesh_stiffness="mean"))
    table = Table(title=f"Modes of {gs.name} (mean mesh stiffness)")
    for col in ("mode", "frequency (Hz)", "type"):
        table.add_column(col, justify="right" if col != "type" else "left")
    for number, frequency, kind in result.table():
        table.add_row(str(number), f"{frequency:.1f}", kind)
    Console().print(table)
    if out is not None:
        result.save(out)
        typer.echo(f"wrote {out}")


def _diagnosis_tables(result) -> list[Table]:
    verdict = result.verdict.upper()
    if result.member:
        verdict += f": {result.member}" + (f" (stage {result.stage})" if result.stage else "")
    head = Table(title=f"{result.gearset_name} at {result.speed_rpm:g} r/min", show_header=False)
    head.add_row("verdict", f"[bold]{verdict}[/]")
    head.add_row("confidence", f"{result.confidence:.2f}")
    k = result.features.kurtogram
    head.add_row("kurtogram", f"level {k.level:.1f}, fc {k.fc_hz:.0f} Hz, bw {k.bw_hz:.0f} Hz, "
                 f"K max {k.kmax:.2f}")  # fmt: skip
    pairs = result.features.pairs
    if pairs is not None:
        head.add_row("impulse pairs", f"period {pairs.period_s:.4f} s, interval "
                     f"{pairs.interval_s:.4f} ± {pairs.interval_std_s:.4f} s")  # fmt: skip
    steps = Table(title="evidence")
    for col in ("step", "finding", "✔", "score"):
        steps.add_column(col)
    for f in result.findings:
        mark = {True: "[green]✔[/]", False: "[red]✘[/]", None: "–"}[f.supports]
        steps.add_row(f.step, f.statement, mark, f"{f.score:.2f}")
    return [head, steps]


@app.command()
def diagnose(
    signal: Annotated[Path, typer.Argument(help="Record: .csv .tsv .txt .wav .mat .h5 .npy .tdms")],
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    speed: Annotated[
        float | None,
        typer.Option("--speed", help="Input speed in r/min when the record was taken."),
    ] = None,
    fs: Annotated[
        float | None, typer.Option("--fs", help="Sampling frequency (Hz), if the file has none.")
    ] = None,
    channel: Annotated[
        str | None, typer.Option("--channel", "-c", help="Column, variable or channel to read.")
    ] = None,
    baseline: Annotated[
        Path | None,
        typer.Option(help="Record of the healthy machine (same speed, channel and fs)."),
    ] = None,
    tacho: Annotated[
        str | None,
        typer.Option(help="Tacho channel of the input member in the same file(s): order track."),
    ] = None,
    pulses_per_rev: Annotated[int, typer.Option(help="Tacho pulses per revolution.")] = 1,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    report: Annotated[
        Path | None,
        typer.Option(help="Write an HTML report and its figures (PNG) into this directory."),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing report.")] = False,
) -> None:
    """Diagnose a gear set from a vibration record: healthy or damaged, which stage, which gear."""
    from epicycle.diagnosis import DiagnosisError
    from epicycle.diagnosis import diagnose as run_diagnosis
    from epicycle.report import ReportExistsError, report_files, write_report
    from epicycle.signal.io import SignalInputError, read_signal

    try:
        record = read_signal(signal, channel=channel, fs=fs)
        reference = (
            read_signal(baseline, channel=record.channel if channel is None else channel, fs=fs)
            if baseline is not None
            else None
        )
        pulses = None if tacho is None else read_signal(signal, channel=tacho, fs=fs).x
        base_pulses = (
            read_signal(baseline, channel=tacho, fs=fs).x
            if tacho is not None and baseline is not None
            else None
        )
    except SignalInputError as exc:
        raise _fail(str(exc)) from None
    if speed is None:
        speed = _recorded_speed_rpm(record.metadata)
        if speed is None:
            raise _fail(f"{signal.name} does not say the input speed: give --speed RPM")
    gs = resolve_gearset(gearset, preset, speed)
    if report is not None and not force:
        clashes = [n for n in report_files() if (report / n).exists()]
        if clashes:
            raise _fail(f"{report} already holds a report ({', '.join(clashes)}); "
                        "pass --force to overwrite it")  # fmt: skip
    try:
        result = run_diagnosis(
            record.x, record.fs_hz, gs,
            baseline=None if reference is None else reference.x,
            baseline_fs=None if reference is None else reference.fs_hz,
            tacho=pulses, baseline_tacho=base_pulses, pulses_per_rev=pulses_per_rev,
        )  # fmt: skip
    except DiagnosisError as exc:
        raise _fail(str(exc)) from None
    if report is not None:
        try:
            page = write_report(result, report, overwrite=force)
        except ReportExistsError as exc:
            raise _fail(str(exc)) from None
    if as_json:
        typer.echo(json.dumps(result.to_dict()))
    else:
        console = Console()
        for table in _diagnosis_tables(result):
            console.print(table)
        if report is not None:
            console.print(f"wrote {page}")


def _recorded_speed_rpm(metadata: dict[str, Any]) -> float | None:
    """The input speed an epicycle simulation file was made at, if the file says."""
    speed = metadata.get("input_speed_rpm")
    return float(speed) if isinstance(speed, int | float) and math.isfinite(speed) else None


@app.command()
def demo(
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Directory for records and reports.")
    ] = Path("epicycle-demo"),
    preset: PresetOption = None,
    gearset: GearsetOption = None,
    duration: Annotated[
        float | None, typer.Option(help="Record length (s); default: what the diagnosis needs.")
    ] = None,
    snr: Annotated[float | None, typer.Option("--snr", help="Measurement noise, SNR in dB.")] = 6.0,
    seed: Annotated[int, typer.Option(help="Seed of the measurement noise.")] = 0,
    force: Annotated[bool, typer.Option("--force", help="Overwrite earlier demo output.")] = False,
) -> None:
    """The paper in one command: simulate the healthy set and a missing tooth on each planet
    group, diagnose each record against the healthy one, and write the reports."""
    from rich.progress import Progress

    from epicycle.demo import run_demo
    from epicycle.report import ReportExistsError

    gs = resolve_gearset(gearset, preset)
    try:
        with Progress(transient=True) as bar:
            task = bar.add_task("demo", total=1.0)
            cases = run_demo(
                gs, out, duration_s=duration, snr_db=snr, seed=seed, overwrite=force,
                progress=lambda message, done: bar.update(task, completed=done,
                                                          description=message),
            )  # fmt: skip
    except ReportExistsError as exc:
        raise _fail(str(exc)) from None
    table = Table(title=f"{gs.name}: simulated records diagnosed ({out}/index.html)")
    for col in ("case", "fault", "verdict", "stage", "gear", "conf.", "interval ms", "right"):
        table.add_column(col)
    timing = gs.planet_fault_timing
    for case in cases:
        d = case.diagnosis
        pairs = d.features.pairs
        interval = "—"
        if case.expected_member and pairs is not None:
            expected = timing[case.expected_member].interval_s
            interval = f"{1e3 * pairs.interval_s:.1f} ({1e3 * expected:.1f})"
        table.add_row(
            case.name, case.fault or "none", d.verdict, d.stage or "—", d.member or "—",
            f"{d.confidence:.2f}", interval, "[green]✔[/]" if case.correct else "[red]✘[/]",
        )  # fmt: skip
    table.caption = "interval: measured (expected from the geometry)"
    console = Console()
    console.width = max(console.width, 100)  # the fault specs are long; wrap them less
    console.print(table)


def main() -> None:
    """Console-script entry point."""
    app()
