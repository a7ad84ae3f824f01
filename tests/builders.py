"""Builders of gear-set descriptions for tests (plain dicts, as a TOML file would give)."""

from __future__ import annotations

import copy
import math
import random
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from hypothesis import strategies as st

from epicycle.diagnosis.candidates import candidates
from epicycle.gearset import GearSet, GearSetSpec, build_gearset
from epicycle.gearset.plausibility import STEEL_DENSITY


def _body(mass: float = 1.0, inertia: float = 1e-3) -> dict[str, Any]:
    return {"mass": mass, "inertia": inertia, "bearing": {"stiffness": 1e8, "damping": 1e5}}


def _gear(teeth: int, **extra: Any) -> dict[str, Any]:
    return {"teeth": teeth, "face_width": "20 mm", "material": "steel", **extra}


def simple_set(
    sun: int = 24,
    planet: int = 21,
    ring: int | None = None,
    planets: int = 3,
    *,
    fixed: str = "r",
    driven: str = "s",
    output: str = "c",
    speed_rpm: float = 1500.0,
    load_nm: float = 100.0,
    module: str = "2 mm",
) -> dict[str, Any]:
    """A simple planetary set as a description dict (members s, r, c; planets p)."""
    ring = sun + 2 * planet if ring is None else ring
    return {
        "name": "simple",
        "gear_defaults": {"module": module, "pressure_angle": "20 deg"},
        "materials": {"steel": {"youngs_modulus": "206 GPa", "poisson_ratio": 0.3}},
        "members": {
            "s": {"type": "sun", **_gear(sun), **_body()},
            "r": {"type": "ring", **_body(5.0, 0.1)},
            "c": {"type": "carrier", **_body(5.0, 0.05)},
        },
        "stages": {
            "1": {
                "kind": "simple",
                "sun": "s",
                "ring": "r",
                "carrier": "c",
                "planet_count": planets,
                "ring_gear": _gear(ring),
                "mesh_damping": {"sun_planet": 1e-6, "ring_planet": 1e-6},
                "planet": {"name": "p", **_gear(planet), **_body(0.5, 2e-4)},
            }
        },
        "operating": {
            "fixed": fixed,
            "input": driven,
            "input_speed": f"{speed_rpm} rpm",
            "output": output,
            "load_torque": load_nm,
        },
    }


def build(description: dict[str, Any]) -> GearSet:
    """Validate and build a description dict (no file involved)."""
    return build_gearset(GearSetSpec.model_validate(copy.deepcopy(description)))


#: The keys a description needs at the least: tooth counts, the layout, the operating point.
_LAYOUT_KEYS = ("name", "type", "teeth", "kind", "sun", "ring", "carrier", "planet_count")
_GEAR_KEYS = ("ring_gear", "planet", "sun_planet", "ring_planet")


def teeth_only(description: dict[str, Any]) -> dict[str, Any]:
    """``description`` with tooth counts, layout and operating point only: no geometry,
    materials, masses, supports or damping (what a user reading a drawing may have)."""

    def keep(table: dict[str, Any]) -> dict[str, Any]:
        out = {k: v for k, v in table.items() if k in _LAYOUT_KEYS}
        out.update({k: keep(table[k]) for k in _GEAR_KEYS if k in table})
        return out

    return {
        "name": description["name"],
        "members": {name: keep(m) for name, m in description["members"].items()},
        "stages": {sid: keep(s) for sid, s in description["stages"].items()},
        "operating": copy.deepcopy(description["operating"]),
    }


def assembling_teeth(planets: int, planet_teeth: int, steps: int) -> tuple[int, int, int]:
    """(sun, planet, ring) teeth of ``planets`` equally spaced planets that assemble and
    clear each other: the ``steps``-th centre sum z_s + z_p above the least one.

    z_s + z_r = 2 (z_s + z_p) must divide by N; neighbours clear when
    (z_s + z_p) sin(π/N) > z_p + 2.5; suns of 17 teeth or more are not undercut.
    """
    step = planets // math.gcd(planets, 2)
    least = max(
        planet_teeth + 17, math.floor((planet_teeth + 2.5) / math.sin(math.pi / planets)) + 1
    )
    centre_sum = -(-least // step) * step + step * steps
    sun = centre_sum - planet_teeth
    return sun, planet_teeth, sun + 2 * planet_teeth


@st.composite
def simple_teeth(draw, max_planets: int = 6):
    """(planets, sun, planet, ring) tooth counts of a simple set that assembles and whose
    planets clear each other, drawn directly rather than filtered.

    Planets of 21 teeth or more keep a standard ring out of internal involute interference.
    """
    n = draw(st.integers(3, max_planets))
    teeth = assembling_teeth(n, draw(st.integers(21, 50)), draw(st.integers(0, 8)))
    return (n, *teeth)


def peer_set(*, speed_rpm: float = 800.0, load_nm: float = 100.0) -> dict[str, Any]:
    """The independent peer's simple planetary set (issue 15): 17/37/91 teeth, 3 planets,
    m = 5 mm, 20°, face width 6 mm (ring-mesh contact ratio 1.94); ring held, sun driven.

    Masses and inertias are those of steel discs of the pitch diameters and face width.
    """
    description = simple_set(17, 37, 91, 3, speed_rpm=speed_rpm, load_nm=load_nm, module="5 mm")
    members, stage = description["members"], description["stages"]["1"]
    for gear in (members["s"], stage["ring_gear"], stage["planet"]):
        gear["face_width"] = "6 mm"
    members["s"].update(mass=0.27, inertia=2.4e-4)
    stage["planet"].update(mass=1.27, inertia=5.4e-3)
    return description


LI2017_TOML = Path(__file__).resolve().parents[1] / "src/epicycle/gearset/presets/li2017.toml"


def li2017_description() -> dict[str, Any]:
    """li2017's description as a dict, as the preset's TOML file gives it."""
    return tomllib.loads(LI2017_TOML.read_text(encoding="utf-8"))


def li2017_with_bores(hub_ratio: float = 0.5) -> dict[str, Any]:
    """li2017's description with a bore on every sun and planet: ``hub_ratio`` times its
    root diameter (0.5: h_f = r_f / r_int = 2, as in the ISO 6336 check of test_pair)."""
    description = li2017_description()
    gears = [description["members"]["s1"], description["members"]["s2"]]
    gears += [description["stages"]["1"]["planet"]]
    gears += [description["stages"]["2"][k] for k in ("sun_planet", "ring_planet")]
    for gear in gears:
        root_mm = float(gear["root_diameter"].removesuffix(" mm"))
        gear["bore_diameter"] = f"{root_mm * hub_ratio:.4f} mm"
    return description


# A family of simple sets drawn over what the schema accepts (issue 15): teeth that
# assemble with clearance, 3–7 planets, modules 1–10 mm at 20°, faces of 5–15 modules,
# masses and inertias of steel discs of each body's envelope (the sizes the plausibility
# checks compare them with) and an operating point; benchmarks/bench_family.py sweeps it.

#: Every (fixed, input, output) arrangement of a simple stage's three central members.
ARRANGEMENTS = tuple((f, i, o) for f in "src" for i in "src" for o in "src" if len({f, i, o}) == 3)
PLANET_COUNTS = (3, 4, 5, 6, 7)
#: The sun-mesh contact ratio between the low and high classes of the sweep (the family
#: spans 1.58–1.80; its ring meshes 1.85–1.95).
HIGH_CONTACT_RATIO = 1.7


def _disc(tip_radius_m: float, face_m: float, scale: float = 1.0) -> dict[str, Any]:
    # a solid steel disc of the envelope: m = ρ π r² b, J = m r² / 2 (scaled as a lighter
    # or heavier body would be, within the plausibility windows)
    mass = scale * STEEL_DENSITY * math.pi * tip_radius_m**2 * face_m
    return {
        "mass": mass,
        "inertia": 0.5 * mass * tip_radius_m**2,
        "bearing": {"stiffness": 1e8, "damping": 1e5},
    }


def family_set(
    rng: random.Random,
    *,
    planets: int | None = None,
    arrangement: tuple[str, str, str] | None = None,
    mesh_frequency_hz: float | None = None,
) -> dict[str, Any]:
    """One simple planetary description (members s, r, c; planet group p).

    ``planets``, ``arrangement`` (fixed, input, output) and ``mesh_frequency_hz`` (which
    sets the input speed) are drawn when not given.
    """
    n = rng.choice(PLANET_COUNTS) if planets is None else planets
    zs, zp, zr = assembling_teeth(n, rng.randint(21, 50), rng.randint(0, 8))
    module_m = rng.uniform(1.0, 10.0) * 1e-3
    face_m = rng.uniform(5.0, 15.0) * module_m
    fixed, driven, output = rng.choice(ARRANGEMENTS) if arrangement is None else arrangement
    gear = {"face_width": face_m, "material": "steel"}
    ring_outer_m = module_m * (zr / 2.0 + 1.25)
    ring_inner_m = module_m * (zr / 2.0 - 1.0)
    description = {
        "name": f"family_{n}x{zs}-{zp}-{zr}",
        "gear_defaults": {"module": module_m, "pressure_angle": "20 deg"},
        "materials": {"steel": {"youngs_modulus": "206 GPa", "poisson_ratio": 0.3}},
        "members": {
            "s": {"type": "sun", "teeth": zs, **gear, **_disc(module_m * (zs / 2 + 1), face_m)},
            # an annulus of a tenth of the ring's outer disc, a carrier of half its disc
            "r": {"type": "ring", **_disc(ring_outer_m, face_m, 0.1)},
            "c": {"type": "carrier", **_disc(ring_inner_m, face_m, 0.5)},
        },
        "stages": {
            "1": {
                "kind": "simple",
                "sun": "s",
                "ring": "r",
                "carrier": "c",
                "planet_count": n,
                "ring_gear": {"teeth": zr, **gear},
                "mesh_damping": {"sun_planet": 2.7e-6, "ring_planet": 3.2e-6},
                "planet": {
                    "name": "p",
                    "teeth": zp,
                    **gear,
                    **_disc(module_m * (zp / 2 + 1), face_m),
                },
            }
        },
        "operating": {
            "fixed": fixed,
            "input": driven,
            "input_speed": "1000 rpm",
            "output": output,
            "load_torque": rng.uniform(0.2, 2.0) * _rated_torque_nm(module_m, face_m, zs),
        },
    }
    if mesh_frequency_hz is None:
        mesh_frequency_hz = rng.uniform(100.0, 800.0)
    description["operating"]["input_speed"] = (
        f"{_input_rpm(description, mesh_frequency_hz) * rng.choice((-1, 1)):.6g} rpm"
    )
    return description


def _rated_torque_nm(module_m: float, face_m: float, sun_teeth: int) -> float:
    # a line load of 100 N/mm at the sun's pitch circle, shared by the planets
    return 100e3 * face_m * module_m * sun_teeth / 2.0


def _input_rpm(description: dict[str, Any], mesh_frequency_hz: float) -> float:
    # f_m = z_r |ω_r − ω_c| / 2π; per unit input speed from the Willis relation
    op = description["operating"]
    zs = description["members"]["s"]["teeth"]
    zr = description["stages"]["1"]["ring_gear"]["teeth"]
    # ω_s − ω_c = −(z_r/z_s)(ω_r − ω_c): speeds relative to the carrier with the fixed one at 0
    relative = {"s": -zr / zs, "r": 1.0}  # ω − ω_c in units of (ω_r − ω_c)
    speed = {name: relative.get(name, 0.0) for name in "src"}
    # shift so the fixed member is at rest: ω = (ω − ω_c) + ω_c with ω_c = −(ω_fixed − ω_c)
    carrier = -speed[op["fixed"]]
    input_per_unit = speed[op["input"]] + carrier
    unit_hz = mesh_frequency_hz / zr  # |ω_r − ω_c| / 2π
    return abs(input_per_unit) * unit_hz * 60.0


#: The draw of :func:`family_set` as a hypothesis strategy.
family_sets = st.builds(family_set, st.randoms(use_true_random=False))


#: Where a missing planet tooth's diagnosis puts the fault: the planet group named, left
#: open with its stage, a wrong gear or stage, or no damage found.
OUTCOMES = ("named", "open", "wrong", "missed")


def missing_planet_tooth_record(description: dict[str, Any]):
    """(gear set, record) of planet p_1 of a one-stage ``description`` without a tooth,
    simulated for 4 s or what :func:`epicycle.diagnosis.required_duration_s` asks."""
    import epicycle
    from epicycle.diagnosis import required_duration_s

    gearset = epicycle.from_dict(description)
    needed_s, _ = required_duration_s(gearset)
    # a margin of a few samples: the record's length is a whole number of samples
    record = epicycle.simulate(
        gearset, max(4.0, needed_s) + 0.05, faults=[epicycle.MissingTooth("p_1")]
    )
    return gearset, record


def diagnose_channel(gearset: GearSet, record, channel: str, snr_db: float | None, seed: int):
    """Diagnose one channel of ``record`` (white noise at ``snr_db`` unless None) as a
    user would: the gear set alone, no baseline."""
    import epicycle

    noisy = record if snr_db is None else record.with_noise(snr_db, seed)
    return epicycle.diagnose(noisy.channel(channel), noisy.fs_hz, gearset)


def defect_response_rms(damaged, healthy, channel: str) -> tuple[float, float, float]:
    """(RMS of ``channel`` of the ``damaged`` record, of the ``healthy`` one, of their
    difference), noise-free. The difference is the defect's own response: the simulation is
    deterministic and the lumped model linear in its state, the defect a force added to it
    (``benchmarks/bench_bearing_table.py`` describes the check); refused unless both records
    share their time axis, settle and time origin."""
    import numpy as np

    same = (damaged.fs_hz == healthy.fs_hz and damaged.settle_s == healthy.settle_s
            and damaged.time_origin_s == healthy.time_origin_s
            and np.array_equal(damaged.time_s, healthy.time_s))  # fmt: skip
    if not same:
        raise ValueError("the damaged and healthy records differ in time axis, settle or origin")
    with_defect, without = damaged.channel(channel), healthy.channel(channel)
    return tuple(
        math.sqrt(float(np.mean(np.square(x))))
        for x in (with_defect, without, with_defect - without)
    )


def whole_signal_snr_db(damaged, healthy, channel: str, defect_snr_db: float) -> float:
    """The SNR against the whole noise-free signal of ``channel`` whose white noise stands
    ``defect_snr_db`` under the defect's own response (:func:`defect_response_rms`): the
    SNR to give :func:`diagnose_channel` for noise set relative to the defect."""
    whole, _, defect = defect_response_rms(damaged, healthy, channel)
    return defect_snr_db + 20.0 * math.log10(whole / defect)


def planet_fault_outcome(diagnosis) -> str:
    """One of :data:`OUTCOMES` for the diagnosis of a fault on planet group p of stage 1."""
    if diagnosis.verdict != "damaged":
        return "missed"
    if diagnosis.stage != "1" or diagnosis.member not in (None, "p"):
        return "wrong"
    return "open" if diagnosis.member is None else "named"


def contradictions(diagnosis) -> list[str]:
    """The deciding findings that speak against the diagnosis's verdict without saying so.

    The deciding steps are the damage decision and, for a damaged verdict, the stage and
    the member. One of them may speak against the verdict only when it says why the
    verdict stands (the gate decided, or a planet named from its fault frequency alone);
    the confidence is never above a deciding step's score. Other findings (healthy lines,
    sidebands) are caveats and may speak against it.
    """
    found = []
    deciding = {"damage", "stage", "member"} if diagnosis.verdict == "damaged" else {"damage"}
    for finding in diagnosis.findings:
        if finding.step not in deciding:
            continue
        said = "contradicts the verdict" in finding.statement or "alone" in finding.statement
        if finding.supports is False and not said:
            found.append(f"{finding.step}: {finding.statement}")
        if diagnosis.confidence > finding.score + 1e-9:
            found.append(
                f"confidence {diagnosis.confidence:.2f} above the {finding.step} step's "
                f"{finding.score:.2f}"
            )
    return found


def rig_drivetrain(
    pinion: int = 19,
    wheel: int = 44,
    *,
    speed_rpm: float = 1500.0,
    load_nm: float = 100.0,
    sun_shaft_stiffness: float | None = None,
    pair_bearing_stiffness: float = 1e8,
) -> dict[str, Any]:
    """A test rig with everything the dynamics needs: a motor pinion m1 (on shaft
    ``motor``) drives a wheel w1 on the sun shaft of a simple planetary stage (24/21/66,
    three planets, ring held) whose carrier is the output. ``sun_shaft_stiffness``
    (N·m/rad) makes the sun shaft compliant between w1 and the sun (rigid by default).
    A planet bearing ``pb`` (13 rollers of 6 mm on a 32 mm pitch circle) is in each planet.

    The tooth counts keep the fault frequencies apart at 1500 r/min: m1 25 Hz, w1 8.96 Hz,
    sun 19.7 Hz, planet 7.51 Hz, ring 7.17 Hz, planet bearing BPFO 39.7 Hz, BPFI 58.0 Hz,
    2 × BSF 38.6 Hz;
    the meshes at 475 Hz and 157.7 Hz."""
    description = simple_set(24, 21, 66, 3, fixed="r", driven="motor", output="c",
                             speed_rpm=speed_rpm, load_nm=load_nm)  # fmt: skip
    pair_body = {**_body(), "bearing": {"stiffness": pair_bearing_stiffness, "damping": 1e3}}
    description["members"].update(
        {
            "m1": {"type": "gear", **_gear(pinion), **pair_body, "inertia": 2e-4},
            "w1": {"type": "gear", **_gear(wheel), **pair_body, "mass": 1.5, "inertia": 2e-3},
        }
    )
    description["stages"] = {
        "0": {"kind": "parallel", "gears": ["m1", "w1"], "mesh_damping": 1e-6},
        **description["stages"],
    }
    sun_shaft: dict[str, Any] = {"members": ["w1", "s"]}
    if sun_shaft_stiffness is not None:
        sun_shaft["torsional_stiffness"] = [sun_shaft_stiffness]
    description["shafts"] = {"motor": {"members": ["m1"]}, "sunshaft": sun_shaft}
    description["bearings"] = {
        "pb": {"on": "p", "rolling_elements": 13, "element_diameter": "6 mm",
               "pitch_diameter": "32 mm"}
    }  # fmt: skip
    return description


#: ESTIMATED bodies of the GRC gearbox, which the sources do not give (the preset leaves
#: them out): masses of solid steel discs of pitch diameter and face width (7850 kg/m^3),
#: inertias m r²/2 at the pitch radius (ring and carrier: their part masses from the GRC
#: data inventory, m r² at the pitch and planet-centre radius), 1e9 N/m radial bearings of
#: the central members and shafts (:data:`GRC750_PLANET_BEARING_STIFFNESS` for the planets),
#: li2017's mesh damping scales, a typical steel.
#: ESTIMATED radial stiffness of a GRC planet's bearing, from Palmgren's line contact
#: (Harris & Kotzalas, *Rolling Bearing Analysis*, 5th ed., 2007, vol. 1, ch. 6: each roller
#: contact deflects δ = 3.84e-5 Q^0.9 / l^0.8, δ in mm, Q in N, l the roller's effective
#: length in mm). The model's planet bearing is one row of the preset's 15 rollers of 39 mm
#: carrying the planet's whole load (about 381 kN at the rated point), so its most loaded
#: roller carries Q_max = F_r / (z J) = 104 kN (J = 0.245, bearing_defect.py); with
#: l = 55 mm (about 0.7 of an NJ 2232's 80 mm width: estimated, like the roller geometry)
#: each of its two contacts deflects 0.051 mm, the bearing δ_r = 0.10 mm, and F_r / δ_r =
#: 3.7e9 N/m (the tangent stiffness, Q ∝ δ^(10/9), is 11 % higher). 1e9 N/m, used before,
#: let it deflect 0.38 mm. The real planet carries two such rows (PL-A, PL-B), each with
#: half the load: δ_r = 0.054 mm, 7.0e9 N/m for the pair; one row standing for both keeps
#: the defect's roller load and deflection those of one row carrying it all.
GRC750_PLANET_BEARING_STIFFNESS = "3.7e9 N/m"

GRC750_ESTIMATES: dict[str, str] = {
    "[members.s]": 'material = "steel"\nmass = "60.85 kg"\ninertia = "0.3413 kg*m^2"',
    "[members.r]": 'mass = "509 kg"\ninertia = "126.9 kg*m^2"',
    "[members.c]": 'mass = "691 kg"\ninertia = "63.27 kg*m^2"',
    "[stages.1]": 'mesh_damping = { sun_planet = "2.70e-6 s", ring_planet = "3.16e-6 s" }',
    "[stages.1.planet]": 'material = "steel"\nmass = "217.0 kg"\ninertia = "4.198 kg*m^2"',
    "[members.g1]": 'material = "steel"\nmass = "509.4 kg"\ninertia = "30.95 kg*m^2"',
    "[members.g2]": 'material = "steel"\nmass = "43.85 kg"\ninertia = "0.2096 kg*m^2"',
    "[members.g3]": 'material = "steel"\nmass = "139.5 kg"\ninertia = "3.585 kg*m^2"',
    "[members.g4]": 'material = "steel"\nmass = "9.508 kg"\ninertia = "0.01528 kg*m^2"',
    "[stages.2]": 'mesh_damping = "2.70e-6 s"',
    "[stages.3]": 'mesh_damping = "2.70e-6 s"',
}


def rig_with_motor_bearing(**options: Any) -> dict[str, Any]:
    """:func:`rig_drivetrain` (``options`` passed on) with a deep-groove ball bearing ``mb``
    on the motor shaft (9 balls of 7.94 mm on a 39.04 mm pitch circle, a 6205's size): at
    1500 r/min BPFO 89.6 Hz, BPFI 135.4 Hz, 2 × BSF 117.8 Hz."""
    description = rig_drivetrain(**options)
    description["bearings"]["mb"] = {
        "on": "motor", "rolling_elements": 9, "element_diameter": "7.94 mm",
        "pitch_diameter": "39.04 mm", "elements": "balls",
    }  # fmt: skip
    return description


def _damping(value: str | None) -> str:
    return "" if value is None else f', damping = "{value}"'


def grc750_estimated_toml(
    planet_bearing_stiffness: str = GRC750_PLANET_BEARING_STIFFNESS,
    planet_bearing_damping: str | None = None,
    support_damping: str | None = None,
) -> str:
    """The grc750 preset's text with :data:`GRC750_ESTIMATES` entered, so that the
    dynamics can run it (the planet bearings undamped unless ``planet_bearing_damping``, the
    other members' bearings unless ``support_damping``: no published damping of them was
    found, docs/drivetrain.md, section 6)."""
    from importlib.resources import files

    text = (files("epicycle.gearset") / "presets" / "grc750.toml").read_text(encoding="utf-8")
    lines = []
    for line in text.splitlines():
        if line.startswith("ring_gear = {"):
            line = line.replace(" }", ', material = "steel" }')
        lines.append(line)
        if line.strip() in GRC750_ESTIMATES:
            lines.append(GRC750_ESTIMATES[line.strip()])
            if line.strip().startswith("[members."):
                lines.append(f'bearing = {{ stiffness = "1e9 N/m"{_damping(support_damping)} }}')
            if line.strip() == "[stages.1.planet]":
                damping = _damping(planet_bearing_damping)
                lines.append(f'bearing = {{ stiffness = "{planet_bearing_stiffness}"{damping} }}')
    lines += ["", "[materials.steel]", 'youngs_modulus = "206 GPa"', "poisson_ratio = 0.3"]
    return "\n".join(lines) + "\n"


def grc750_estimated(**options: str | None) -> GearSet:
    """The GRC gearbox with the estimated bodies (:func:`grc750_estimated_toml`, ``options``
    passed on)."""
    from epicycle.gearset.loader import loads

    return loads(grc750_estimated_toml(**options), "grc750 with estimated bodies")


def struck_record(gearset: GearSet, member: str, duration_s: float, fs_hz: float):
    """A record made by hand at ``gearset``'s own speed: the first three harmonics of every
    mesh, a 2 kHz resonance rung once per fault period of the candidate ``member``, white
    noise (a quick record for what the diagnosis does with a comb at one fault frequency)."""
    t = np.arange(round(duration_s * fs_hz)) / fs_hz
    rng = np.random.default_rng(0)
    x = rng.normal(scale=0.5, size=t.size)
    for stage in gearset.kinematics.all_stages.values():
        for k in (1, 2, 3):
            x += np.cos(2 * np.pi * k * stage.mesh_frequency_hz * t + rng.uniform(0, 2 * np.pi)) / k
    fault_hz = next(c.fault_hz for c in candidates(gearset) if c.member == member)
    strikes = np.zeros(t.size)
    strikes[np.round(np.arange(0.0, duration_s, 1.0 / fault_hz) * fs_hz).astype(int)] = 1
    after = np.arange(64) / fs_hz
    ringing = np.exp(-600.0 * after) * np.sin(2 * np.pi * 2000.0 * after)
    return x + 3.0 * np.convolve(strikes, ringing)[: t.size]
