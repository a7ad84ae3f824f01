"""A gear set's geometry, kinematics and fault timing as one JSON-ready dictionary (SI)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from epicycle.gearset.model import GearSet, Mesh, ParallelMesh

__all__ = ["gearset_summary"]

_TWO_PI = 2.0 * math.pi


def gearset_summary(gearset: GearSet) -> dict[str, Any]:
    """Everything ``epicycle info`` reports, in SI units (Hz, s, rad, m, N·m).

    Keys: ``gearset``, ``operating``, ``members``, ``stages`` (planetary),
    ``parallel_stages`` (fixed-axis), ``stage_order``, ``shafts``, ``meshes`` (every mesh,
    with its mesh, assembly-phase and hunting-tooth frequencies), ``gears``, ``planets``,
    ``fault_frequencies_hz``, ``planet_fault_timing``, ``bearings``, ``missing``.

    A description with tooth counts only has no involute geometry: the geometric values
    are ``None``, ``planet_fault_timing`` is empty, and ``missing`` lists, for each
    capability (:mod:`epicycle.gearset.requirements`), the fields it would need.
    """
    from epicycle.gearset.requirements import CAPABILITIES

    spec = gearset.spec
    kin = gearset.kinematics
    op = spec.operating
    kinds = {name: m.type for name, m in spec.members.items()}
    kinds.update({name: "planet" for name in gearset.planet_groups})

    stages: dict[str, Any] = {}
    for sid, stage in gearset.stages.items():
        sk = kin.stages[sid]
        entry: dict[str, Any] = {
            "kind": stage.kind,
            "sun": stage.sun,
            "ring": stage.ring,
            "carrier": stage.carrier,
            "planet_groups": [g.name for g in stage.planet_groups],
            "planet_count": stage.planet_count,
            "mesh_frequency_hz": sk.mesh_frequency_hz,
            "mesh_period_s": sk.mesh_period_s,
            "willis_ratio": sk.willis_ratio,
            "sun_torque_nm": sk.sun_torque_nm,
            "sun_drives_in_carrier_frame": sk.sun_drives_in_carrier_frame,
        }
        if stage.triangle_angles_rad is not None:
            at_centre, at_sun_planet, at_ring_planet = stage.triangle_angles_rad
            sun_group, ring_group = stage.planet_groups
            (x2, y2), (x3, y3) = sun_group.center(0), ring_group.center(0)
            entry["meshed_planet_triangle"] = {
                "angle_at_centre_rad": at_centre,
                "angle_at_sun_planet_rad": at_sun_planet,
                "angle_at_ring_planet_rad": at_ring_planet,
                "ring_planet_offset_rad": ring_group.angles_rad[0] - sun_group.angles_rad[0],
                "planet_planet_line_rad": math.atan2(y3 - y2, x3 - x2) % _TWO_PI,
            }
        stages[sid] = entry

    meshes = {
        name: _mesh(mesh) for name, mesh in {**gearset.meshes, **gearset.parallel_meshes}.items()
    }
    for name, f in kin.meshes.items():
        meshes[name].update(
            {
                "mesh_frequency_hz": f.mesh_hz,
                "assembly_phases": f.assembly_phases,
                "assembly_phase_hz": f.assembly_phase_hz,
                "hunting_tooth_hz": f.hunting_tooth_hz,
            }
        )

    return {
        "gearset": {
            "name": spec.name,
            "source": gearset.source,
            "description": spec.description,
            "reference": spec.reference,
        },
        "operating": {
            "fixed": list(op.fixed_members),
            "input": op.input_members[0],
            "input_speed_hz": op.input_speed / _TWO_PI,
            "input_speed_rpm": op.input_speed * 60.0 / _TWO_PI,
            "output": op.output,
            "load_torque_nm": op.load_torque,
            "ratio": kin.ratio,
        },
        "members": {
            name: {
                "kind": kinds[name],
                "speed_hz": m.speed_hz,
                "speed_rpm": m.speed_rpm,
                "speed_rel_carrier_hz": m.speed_rel_carrier_hz,
                "torque_nm": m.torque_nm,
            }
            for name, m in kin.members.items()
        },
        "stages": stages,
        "parallel_stages": {
            sid: {
                "kind": stage.kind,
                "gears": {name: teeth for name, teeth in stage.gears.items()},
                "idlers": list(stage.idlers),
                "mesh_frequency_hz": kin.parallel_stages[sid].mesh_frequency_hz,
                "mesh_period_s": kin.parallel_stages[sid].mesh_period_s,
                "ratio": kin.parallel_stages[sid].ratio,
                "first_gear_torque_nm": kin.parallel_stages[sid].first_gear_torque_nm,
            }
            for sid, stage in gearset.parallel_stages.items()
        },
        "stage_order": list(gearset.stage_order),
        "shafts": {
            name: {
                "members": list(shaft.members),
                "speed_hz": kin.shafts[name].speed_hz,
                "speed_rpm": kin.shafts[name].speed_rpm,
                "external_torque_nm": kin.shafts[name].torque_nm,
                "transmitted_torque_nm": kin.shafts[name].transmitted_torque_nm,
            }
            for name, shaft in gearset.shafts.items()
        },
        "meshes": meshes,
        "gears": _gears(gearset),
        "planets": {
            name: {
                "stage": g.stage,
                "count": g.count,
                "names": list(g.planet_names),
                "radius_m": g.known_radius_m,
                "angles_rad": None if g.known_angles_rad is None else list(g.known_angles_rad),
            }
            for name, g in gearset.planet_groups.items()
        },
        "fault_frequencies_hz": dict(kin.fault_frequencies_hz),
        "planet_fault_timing": {
            name: {
                "meshes": list(t.meshes),
                "interval_s": t.interval_s,
                "impulse_interval_s": t.impulse_interval_s,
                "period_s": t.period_s,
                "complement_s": t.complement_s,
                "rotation_angle_rad": t.rotation_angle_rad,
                "contact_mesh_periods": list(t.contact_mesh_periods),
            }
            for name, t in (gearset.planet_fault_timing if gearset.has_geometry else {}).items()
        },
        "bearings": {
            name: {
                "on": b.on,
                "designation": b.designation,
                "inner_race_on": b.inner,
                "outer_race_on": b.outer,
                "load_zone_fixed_to": b.load_frame,
                "rolling_elements": b.rolling_elements,
                "element_diameter_m": b.element_diameter_m,
                "pitch_diameter_m": b.pitch_diameter_m,
                "contact_angle_rad": b.contact_angle_rad,
                "relative_speed_hz": f.relative_hz,
                "bpfo_hz": f.bpfo_hz,
                "bpfi_hz": f.bpfi_hz,
                "bsf_hz": f.bsf_hz,
                "element_defect_hz": f.element_defect_hz,
                "ftf_hz": f.ftf_hz,
                "cage_speed_hz": f.cage_hz,
                "modulation_hz": {
                    loc: list(f.modulation_hz(loc)) for loc in ("outer", "inner", "element")
                },
            }
            for name, b in gearset.bearings.items()
            for f in (kin.bearings[name],)
        },
        "missing": {c: [".".join(p) for p in gearset.missing(c)] for c in CAPABILITIES},
    }


def _mesh(mesh: Mesh | ParallelMesh) -> dict[str, Any]:
    geo = mesh.known_geometry
    return {
        "stage": mesh.stage,
        "kind": mesh.kind,
        "gears": [mesh.member_a, mesh.member_b],
        "teeth": list(mesh.teeth),
        "internal": mesh.internal,
        "contact_ratio": None if geo is None else geo.contact_ratio,
        "center_distance_m": None if geo is None else geo.center_distance_m,
        "operating_pressure_angle_rad": None if geo is None else geo.operating_pressure_angle_rad,
        "contact_length_m": None if geo is None else geo.contact_length_m,
        "base_pitch_m": None if geo is None else geo.base_pitch_m,
        "damping_scale_s": mesh.damping_scale_s,
    }


def _gears(gearset: GearSet) -> dict[str, Any]:
    """Every toothed gear with its geometry (``None`` where the description has none)."""
    keys = ("module_m", "pressure_angle_rad", "pitch_radius_m", "base_radius_m",
            "addendum_radius_m", "root_radius_m", "base_tooth_thickness_m",
            "face_width_m")  # fmt: skip
    out: dict[str, Any] = {}
    for stage in gearset.stages.values():
        teeth = {
            stage.sun: (stage.sun_teeth, False),
            f"{stage.ring}.{stage.id}": (stage.ring_teeth, True),
        }
        teeth.update({g.name: (g.teeth, False) for g in stage.planet_groups})
        for name, (z, internal) in teeth.items():
            gear = gearset.gear(name) if stage.has_geometry else None
            out[name] = {
                "teeth": z,
                "internal": internal,
                **{k: None if gear is None else getattr(gear, k) for k in keys},
            }
    for pstage in gearset.parallel_stages.values():
        for name, z in pstage.gears.items():
            gear = pstage.geometry[name]
            out[name] = {
                "teeth": z,
                "internal": False,
                **{k: None if gear is None else getattr(gear, k) for k in keys},
            }
    return out
