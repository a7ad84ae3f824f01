"""``epicycle info``, ``presets``, ``export-preset`` and ``faults``: the gear set itself."""

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from epicycle.cli.common import (
    EpicycleCommand,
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
from epicycle.cli.tables import TextTable, terminal_width

if TYPE_CHECKING:
    from epicycle.gearset.model import GearSet


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.3f}"


def _tables(summary: dict[str, Any]) -> list[TextTable]:
    op = summary["operating"]
    head = TextTable(f"Gear set {summary['gearset']['name']}")
    head.add_row("source", str(summary["gearset"]["source"]))
    if summary["gearset"]["reference"]:
        head.add_row("reference", summary["gearset"]["reference"])
    head.add_row("fixed", ", ".join(op["fixed"]) or "none (the housing holds the axes)")
    head.add_row(
        "input",
        f"{op['input']} at {op['input_speed_rpm']:.6g} r/min ({op['input_speed_hz']:.6g} Hz)",
    )
    head.add_row("output", f"{op['output']}, load {op['load_torque_nm']:.6g} N·m")
    head.add_row("ratio", f"{op['ratio']:.4f}")
    if abs(op["ratio"]) < 1.0:  # a speed increaser: the overall ratio as it is quoted
        head.add_row("speed-up", f"output / input = {1.0 / op['ratio']:.4f}")
    for capability, paths in summary["missing"].items():
        if paths:
            head.add_row(
                f"no {capability}",
                f"{len(paths)} field{'s' if len(paths) != 1 else ''} missing: {_shortened(paths)}",
            )

    members = TextTable(
        "Members",
        ("member", "kind", "speed\n(Hz)", "speed\n(r/min)", "rel. carrier\n(Hz)", "torque\n(N·m)"),
        text=("member", "kind"),
    )
    for name, m in summary["members"].items():
        members.add_row(
            name,
            m["kind"],
            f"{m['speed_hz']:.4f}",
            f"{m['speed_rpm']:.2f}",
            f"{m['speed_rel_carrier_hz']:.4f}",
            f"{m['torque_nm']:.2f}",
        )

    stages = TextTable(
        "Stages",
        ("stage", "kind", "planets", "mesh\nfreq. (Hz)", "mesh\nperiod (s)", "Willis\nratio",
         "drive\n(carrier\nframe)"),
        text=("stage", "kind", "planets", "drive\n(carrier\nframe)"),
    )  # fmt: skip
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

    meshes = TextTable(
        "Meshes",
        ("mesh", "stage", "kind", "centre dist.\n(mm)", "α_w (°)", "contact\nratio"),
        text=("mesh", "kind"),
    )
    for name, m in summary["meshes"].items():
        geometric = m["center_distance_m"] is not None
        meshes.add_row(
            name,
            m["stage"],
            m["kind"],
            f"{m['center_distance_m'] * 1e3:.3f}" if geometric else "–",
            _deg(m["operating_pressure_angle_rad"]) if geometric else "–",
            f"{m['contact_ratio']:.3f}" if geometric else "–",
        )

    frequencies = TextTable(
        "Mesh, assembly-phase and hunting-tooth frequencies",
        ("mesh", "teeth", "mesh\nfreq. (Hz)", "assembly\nphases", "phase\nfreq. (Hz)",
         "hunting\ntooth (Hz)"),
        text=("mesh", "teeth"),
    )  # fmt: skip
    for name, m in summary["meshes"].items():
        frequencies.add_row(
            name,
            "/".join(str(z) for z in m["teeth"]),
            f"{m['mesh_frequency_hz']:.3f}",
            str(m["assembly_phases"]),
            f"{m['assembly_phase_hz']:.4f}",
            f"{m['hunting_tooth_hz']:.5f}",
        )

    faults = TextTable(
        "Fault characteristic frequencies", ("gear", "frequency (Hz)"), text=("gear",)
    )
    for name, f in summary["fault_frequencies_hz"].items():
        faults.add_row(name, f"{f:.4f}")

    timing = TextTable(
        "Damaged planet tooth: meshes, interval and period",
        ("planet", "first → second\nmesh", "interval\n(s)", "impulses\n(s)", "period\n(s)",
         "contact\n(mesh periods)"),
        text=("planet", "first → second\nmesh", "contact\n(mesh periods)"),
    )  # fmt: skip
    for name, t in summary["planet_fault_timing"].items():
        timing.add_row(
            name,
            " → ".join(t["meshes"]),
            f"{t['interval_s']:.4f}",
            f"{t['impulse_interval_s']:.4f}",
            f"{t['period_s']:.4f}",
            " / ".join(f"{c:.2f}" for c in t["contact_mesh_periods"]),
        )
    out = [head, members]
    if summary["stages"]:  # a gearbox of fixed-axis stages only has no planetary stage
        out.append(stages)
    if summary["parallel_stages"]:
        out.append(_parallel_tables(summary))
    out += [meshes, frequencies, faults]
    if summary["planet_fault_timing"]:  # it needs the involute geometry
        out.append(timing)
    if summary["bearings"]:
        out += _bearing_tables(summary["bearings"])

    for sid, s in summary["stages"].items():
        tri = s.get("meshed_planet_triangle")
        if tri:
            t = TextTable(f"Stage {sid}: meshed-planet triangle")
            t.add_row("angle at carrier centre (°)", _deg(tri["angle_at_centre_rad"]))
            t.add_row("angle at sun-side planet (°)", _deg(tri["angle_at_sun_planet_rad"]))
            t.add_row("angle at ring-side planet (°)", _deg(tri["angle_at_ring_planet_rad"]))
            t.add_row("planet–planet centre line (°)", _deg(tri["planet_planet_line_rad"]))
            out.append(t)
    return out


def _parallel_tables(summary: dict[str, Any]) -> TextTable:
    """Fixed-axis stages and the shafts their gears sit on, as one table per kind."""
    table = TextTable(
        "Fixed-axis stages and shafts",
        ("stage / shaft", "gears (teeth) / members", "mesh freq.\n(Hz)", "speed\n(r/min)",
         "ratio", "torque\ntransmitted\n(N·m, ≥ 0)"),
        text=("stage / shaft", "gears (teeth) / members"),
    )  # fmt: skip
    for sid, s in summary["parallel_stages"].items():
        table.add_row(
            f"stage {sid}",
            " – ".join(f"{g} ({z})" for g, z in s["gears"].items()),
            f"{s['mesh_frequency_hz']:.3f}",
            "",
            f"{s['ratio']:.4f}",
            "",
        )
    for name, shaft in summary["shafts"].items():
        table.add_row(
            f"shaft {name}",
            ", ".join(shaft["members"]),
            "",
            f"{shaft['speed_rpm']:.2f}",
            "",
            f"{shaft['transmitted_torque_nm']:.2f}",
        )
    return table


def _bearing_tables(bearings: dict[str, Any]) -> list[TextTable]:
    """The bearings: where each race turns, their characteristic frequencies, modulation."""
    where = TextTable(
        "Rolling bearings",
        ("bearing", "on", "inner race\non", "outer race\non", "load zone\nfixed to", "n",
         "d / D (mm)", "φ (°)"),
        text=("bearing", "on", "inner race\non", "outer race\non", "load zone\nfixed to"),
    )  # fmt: skip
    rates = TextTable(
        "Bearing frequencies (Hz); an element defect repeats at 2 × BSF",
        ("bearing", "Δ race\nspeed", "BPFO", "BPFI", "BSF", "2 × BSF", "FTF"),
        text=("bearing",),
    )
    modulation = TextTable(
        "Bearing defects: modulation rates (Hz) as a fixed sensor sees them",
        ("bearing", "outer race", "inner race", "element"),
        text=("bearing", "outer race", "inner race", "element"),
    )
    for name, b in bearings.items():
        where.add_row(
            name,
            b["on"],
            b["inner_race_on"],
            b["outer_race_on"],
            b["load_zone_fixed_to"],
            str(b["rolling_elements"]),
            f"{b['element_diameter_m'] * 1e3:.4g} / {b['pitch_diameter_m'] * 1e3:.4g}",
            _deg(b["contact_angle_rad"]),
        )
        rates.add_row(
            name,
            *(f"{b[k]:.4f}" for k in ("relative_speed_hz", "bpfo_hz", "bpfi_hz", "bsf_hz",
                                       "element_defect_hz", "ftf_hz")),
        )  # fmt: skip
        modulation.add_row(
            name,
            *(
                ", ".join(f"{r:.4f}" for r in b["modulation_hz"][loc]) or "none"
                for loc in ("outer", "inner", "element")
            ),
        )
    return [where, rates, modulation]


def _shortened(paths: list[str], shown: int = 4) -> str:
    """The first ``shown`` field paths, and how many more."""
    more = len(paths) - shown
    return ", ".join(paths[:shown]) + (f" and {more} more" if more > 0 else "")


@app.command(cls=GearsetCommand)
def info(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    speed: SpeedOption = None,
    load: LoadOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object (SI).")] = False,
) -> None:
    """Geometry, kinematics and fault frequencies of a gear set.

    Speeds, torques, mesh, assembly-phase, hunting-tooth and fault frequencies, the timing
    of a damaged planet tooth through its two meshes, and the bearings' frequencies. Tooth
    counts, the layout and the operating point are enough; what needs more (the geometry,
    the stiffness, the dynamics) is listed with the fields it lacks.
    """
    from epicycle.cli.summary import gearset_summary

    gs = resolve_gearset(gearset, preset, speed, load)
    summary = gearset_summary(gs)
    if as_json:
        import json

        typer.echo(json.dumps(summary, indent=2))
        return
    width = terminal_width()
    typer.echo("\n\n".join(table.render(width) for table in _tables(summary)))


@app.command(cls=EpicycleCommand)
def presets() -> None:
    """List the built-in gear sets."""
    from epicycle.gearset import list_presets, load_preset

    for name in list_presets():
        gs = load_preset(name)
        typer.echo(f"{name}\t{gs.spec.description}")


@app.command("export-preset", cls=EpicycleCommand)
def export_preset(
    name: Annotated[str, typer.Argument(help="Preset name.")],
    out: Annotated[Path, typer.Argument(help="TOML file to write.", dir_okay=False)],
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing file.")] = False,
) -> None:
    """Write a preset's TOML description to a file.

    A start for your own gear set.
    """
    from epicycle.gearset import GearSetError, preset_text
    from epicycle.io.files import atomic_write

    try:
        text = preset_text(name)
    except GearSetError as exc:
        raise fail(str(exc)) from None
    check_output(out, overwrite=force, option=None)
    with writing(out), atomic_write(out) as partial:
        partial.write_text(text, encoding="utf-8")
    typer.echo(f"wrote {out}")


@app.command(cls=GearsetCommand)
def faults(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
) -> None:
    """How to write --fault, and the gears a fault can sit on."""
    from rich.table import Table

    from epicycle.gearset.faults import FAULT_KINDS, bearing_targets

    gs = resolve_gearset(gearset, preset)
    table = Table(title="--fault KIND:GEAR[:key=value]...")
    table.add_column("kind")
    table.add_column("options (value with unit, e.g. depth=2mm, angle=45deg)")
    for kind in FAULT_KINDS.values():
        options = [
            f"{p.option}=… ({p.meaning}{'' if kind.default(p) is None else ', optional'})"
            for p in kind.parameters
        ]
        options += [f"{k}=… ({meaning})" for k, meaning in kind.cls.placement_options.items()]
        table.add_row(kind.name, "\n".join(options))
    out = console()
    out.print(table)
    gears = [s.sun for s in gs.stages.values()] + sorted({s.ring for s in gs.stages.values()})
    gears += [n for g in gs.planet_groups.values() for n in g.planet_names]
    gears += [g for s in gs.parallel_stages.values() for g in s.train]
    out.print(f"gears of {gs.name}: {', '.join(gears)}")
    if gs.bearings:
        out.print(f"bearings of {gs.name}: {', '.join(bearing_targets(gs))}")
    out.print(f"examples: {'   '.join(_examples(gs))}")


def _examples(gs: "GearSet") -> list[str]:
    """Each fault kind's example moved onto a gear of ``gs`` that plays the same part (a
    planet stays on a planet, a sun on a sun; li2017's examples are li2017's own), with a
    pitting band's radius scaled to the new gear's pitch radius, and kept only if it places."""
    from dataclasses import replace

    from epicycle.gearset.faults import (
        FAULT_KINDS,
        BearingDefect,
        FaultSpecError,
        SurfacePitting,
        bearing_targets,
        parse_fault,
    )
    from epicycle.gearset.loader import load_preset

    reference = load_preset("li2017")
    planets = [n for g in gs.planet_groups.values() for n in g.planet_names]
    suns = [s.sun for s in gs.stages.values()]
    examples = []
    for kind in FAULT_KINDS.values():
        if issubclass(kind.cls, BearingDefect):
            # a bearing defect's example moved onto the first bearing of gs, if it has one
            targets = bearing_targets(gs)
            if targets:
                kind_name, _, *options = kind.example.split(":")
                examples.append(":".join([kind_name, targets[0], *options]))
            continue
        fault = parse_fault(kind.example, reference)
        gear = fault.gear
        if gear not in planets and gear not in suns:
            gear = planets[0] if gear.startswith("p") or not suns else suns[0]
        changes: dict = {"gear": gear, "spec": ""}
        if fault.flank not in ("both", *gs.meshes) or gear != fault.gear:
            group = gear.rsplit("_", 1)[0]
            # a stage lists its meshes from the sun outwards: the first is the sun-side flank
            meshes = [m.name for m in gs.meshes.values() if group in (m.member_a, m.member_b)]
            changes["flank"] = meshes[0] if fault.flank != "both" and meshes else "both"
        if isinstance(fault, SurfacePitting) and gear != fault.gear:
            if not gs.has_geometry:
                continue  # a pitting band's radius is a place on the involute
            scale = gs.gear(gear).pitch_radius_m / reference.gear(fault.gear).pitch_radius_m
            changes["center_radius_m"] = round(fault.center_radius_m * scale, 3)
        moved = replace(fault, **changes)
        try:
            moved.place(gs)
        except FaultSpecError:
            continue
        examples.append(moved.format())
    return examples
