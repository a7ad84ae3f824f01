"""Drivetrains: fixed-axis stages in series with planetary ones, on shafts.

The GRC 750 kW preset is checked against the hand derivation of docs/drivetrain.md, done
here again in exact fractions of the carrier speed from the tooth counts alone (not by the
linear solve the package uses), and against the source's own overall ratio.
"""

from __future__ import annotations

import copy
import math
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epicycle.gearset import GearSetError, from_dict, load_preset

from builders import build, simple_set

REL = 1e-9  # the solve is exact up to round-off

# Tooth counts of the GRC gearbox (Oyague 2011, NREL/TP-5000-47773, Tables 8-10).
Z_SUN, Z_PLANET, Z_RING, PLANETS = 21, 39, 99, 3
Z_G1, Z_G2, Z_G3, Z_G4 = 82, 23, 88, 22
F_CARRIER = Fraction(221, 600)  # 22.1 r/min in Hz


@pytest.fixture(scope="module")
def grc():
    return load_preset("grc750")


def hand_speeds() -> dict[str, Fraction]:
    """docs/drivetrain.md §2: every speed as an exact fraction (Hz), ring held."""
    sun = (1 + Fraction(Z_RING, Z_SUN)) * F_CARRIER
    planet_rel = -Fraction(Z_SUN, Z_PLANET) * (sun - F_CARRIER)
    ims = -Fraction(Z_G1, Z_G2) * sun
    hss = -Fraction(Z_G3, Z_G4) * ims
    return {
        "c": F_CARRIER,
        "r": Fraction(0),
        "s": sun,
        "g1": sun,
        "p": F_CARRIER + planet_rel,
        "g2": ims,
        "g3": ims,
        "g4": hss,
    }


@pytest.mark.parametrize("member", list(hand_speeds()))
def test_grc_speeds_match_the_hand_derivation(grc, member):
    expected = float(hand_speeds()[member])
    assert grc.kinematics.members[member].speed_hz == pytest.approx(expected, rel=REL, abs=1e-12)


def test_grc_shafts_turn_with_their_members(grc):
    speeds = hand_speeds()
    for shaft, member in (("sunshaft", "s"), ("ims", "g2"), ("hss", "g4")):
        assert grc.kinematics.shafts[shaft].speed_hz == pytest.approx(float(speeds[member]), REL)


def test_grc_overall_ratio_is_the_sources_81_491(grc):
    # Oyague 2011 gives 1 : 81.491 (three decimals); exactly 13120/161.
    speed_up = 1.0 / grc.kinematics.ratio
    assert speed_up == pytest.approx(13120 / 161, rel=REL)
    assert round(speed_up, 3) == 81.491


@pytest.mark.parametrize(
    ("fast", "slow", "source_ratio"),
    [("s", "c", 5.714), ("g2", "g1", 3.565), ("g4", "g3", 4.00)],
)
def test_grc_stage_ratios_are_the_sources(grc, fast, slow, source_ratio):
    # the per-stage ratios of Oyague 2011 (NREL/TP-5000-47773) Tables 8-10 as tabulated in
    # saxenam06/fastcad docs/grc/data-inventory.md ("Gears"), to the digits given
    members = grc.kinematics.members
    ratio = abs(members[fast].speed_hz / members[slow].speed_hz)
    digits = len(str(source_ratio).split(".")[1])
    assert round(ratio, digits) == source_ratio


def test_grc_generator_turns_near_its_rated_1800_rpm(grc):
    # Oyague 2011: rotor 22.1 r/min, generator 1800 r/min (nominal, 0.05 % apart)
    assert grc.kinematics.shafts["hss"].speed_rpm == pytest.approx(1800.0, rel=1e-3)


def test_grc_mesh_frequencies_match_the_hand_derivation(grc):
    speeds = hand_speeds()
    expected = {
        "1": Z_RING * F_CARRIER,  # the ring is held: f_m = z_r f_c
        "2": Z_G1 * speeds["s"],
        "3": Z_G3 * abs(speeds["g3"]),
    }
    for sid, f_mesh in expected.items():
        assert grc.kinematics.mesh_frequency_hz(sid) == pytest.approx(float(f_mesh), rel=REL)
    # the same tooth-passing rate at both gears of a pair
    assert float(Z_G2 * abs(speeds["g2"])) == pytest.approx(float(expected["2"]))
    assert float(Z_G4 * speeds["g4"]) == pytest.approx(float(expected["3"]))


def test_grc_gear_fault_frequencies_are_shaft_rates(grc):
    speeds = hand_speeds()
    f_mesh = Z_RING * F_CARRIER
    expected = {
        "s": PLANETS * f_mesh / Z_SUN,
        "r": PLANETS * f_mesh / Z_RING,
        "p": f_mesh / Z_PLANET,
        "g1": speeds["g1"],
        "g2": abs(speeds["g2"]),
        "g3": abs(speeds["g3"]),
        "g4": speeds["g4"],
    }
    faults = grc.fault_frequencies_hz
    assert set(faults) == set(expected)
    for gear, f in expected.items():
        assert faults[gear] == pytest.approx(float(f), rel=REL)


@pytest.mark.parametrize(
    ("mesh", "stage", "z_a", "z_b", "phases"),
    [("s-p", "1", 21, 39, 3), ("r-p", "1", 99, 39, 3), ("g1-g2", "2", 82, 23, 1),
     ("g3-g4", "3", 88, 22, 22)],
)  # fmt: skip
def test_grc_hunting_tooth_and_assembly_phases(grc, mesh, stage, z_a, z_b, phases):
    f = grc.kinematics.meshes[mesh]
    f_mesh = grc.kinematics.mesh_frequency_hz(stage)
    assert f.teeth == (z_a, z_b)
    assert f.assembly_phases == phases
    assert f.assembly_phase_hz == pytest.approx(f_mesh / phases, rel=REL)
    # Randall 2011 §2.2.1: f_HT = f_m N_A / (z_a z_b)
    assert f.hunting_tooth_hz == pytest.approx(f_mesh * phases / (z_a * z_b), rel=REL)


def test_a_high_speed_pinion_of_a_quarter_of_the_wheels_teeth_meets_four_of_them(grc):
    # 88/22: every pinion tooth meets the same 4 wheel teeth; a given pair meets once per
    # wheel revolution, so the hunting-tooth frequency is the intermediate shaft's rate
    f = grc.kinematics.meshes["g3-g4"]
    assert f.hunting_tooth_hz == pytest.approx(abs(grc.kinematics.shafts["ims"].speed_hz))


def test_grc_torques_balance_power_through_the_train(grc):
    kin = grc.kinematics
    drive = kin.members["c"].torque_nm * kin.members["c"].speed_rad_s
    load = kin.shafts["hss"].torque_nm * kin.shafts["hss"].speed_rad_s
    assert drive == pytest.approx(-load, rel=1e-9)
    assert load == pytest.approx(-4242.0 * kin.shafts["hss"].speed_rad_s, rel=1e-9)
    assert kin.shafts["ims"].torque_nm == 0.0  # a free shaft takes no external torque


def test_each_grc_shaft_transmits_the_drives_power_at_its_own_speed(grc):
    # lossless: the sun shaft, the intermediate and the high-speed shaft carry the whole
    # power in series, so each transmits P / |ω|; the high-speed shaft the load, 4242 N·m
    kin = grc.kinematics
    power = abs(kin.members["c"].torque_nm * kin.members["c"].speed_rad_s)
    for name in ("sunshaft", "ims", "hss"):
        shaft = kin.shafts[name]
        assert shaft.transmitted_torque_nm * abs(shaft.speed_rad_s) == pytest.approx(
            power, rel=1e-9
        ), name
    assert kin.shafts["hss"].transmitted_torque_nm == pytest.approx(4242.0, rel=1e-12)
    assert kin.shafts["sunshaft"].transmitted_torque_nm == pytest.approx(
        abs(kin.members["s"].torque_nm), rel=1e-12
    )


def test_the_description_order_of_the_stages_is_kept(grc):
    assert grc.stage_order == ("1", "2", "3")
    assert list(grc.stages) == ["1"]
    assert list(grc.parallel_stages) == ["2", "3"]


# --- a test-rig arrangement: a parallel pair drives the planetary stage --------------


def rig(pinion: int = 20, wheel: int = 60, idler: int | None = None) -> dict:
    """A motor pinion m1 driving, through a wheel w1 on the sun shaft, a simple planetary
    stage (24/21/66, ring held) whose carrier is the output; an optional idler between."""
    description = simple_set(24, 21, 66, 3, fixed="r", driven="motor", output="c")
    train = ["m1", "w1"] if idler is None else ["m1", "i1", "w1"]
    description["members"].update(
        {
            "m1": {"type": "gear", "teeth": pinion},
            "w1": {"type": "gear", "teeth": wheel},
        }
    )
    if idler is not None:
        description["members"]["i1"] = {"type": "gear", "teeth": idler}
    description["stages"] = {"0": {"kind": "parallel", "gears": train}, **description["stages"]}
    description["shafts"] = {"motor": {"members": ["m1"]}, "sunshaft": {"members": ["w1", "s"]}}
    return description


def test_a_parallel_stage_before_a_planetary_one_solves_through_the_shaft():
    gs = build(rig())
    f_motor = 1500.0 / 60.0
    f_sun = -f_motor * 20 / 60
    assert gs.kinematics.members["s"].speed_hz == pytest.approx(f_sun, rel=REL)
    assert gs.kinematics.members["c"].speed_hz == pytest.approx(f_sun * 24 / (24 + 66), rel=REL)
    assert gs.kinematics.ratio == pytest.approx(-(60 / 20) * (1 + 66 / 24), rel=REL)


def test_an_idler_keeps_the_ratio_reverses_the_direction_and_meets_two_gears():
    plain, idled = build(rig()), build(rig(idler=37))
    assert idled.kinematics.ratio == pytest.approx(-plain.kinematics.ratio, rel=REL)
    f_idler = abs(idled.kinematics.members["i1"].speed_hz)
    assert f_idler == pytest.approx(25.0 * 20 / 37, rel=REL)
    assert idled.fault_frequencies_hz["i1"] == pytest.approx(2 * f_idler, rel=REL)
    assert idled.parallel_stages["0"].idlers == ("i1",)
    # the idler carries no net torque; the power still balances
    kin = idled.kinematics
    assert kin.members["i1"].torque_nm == 0.0
    drive = kin.shafts["motor"].torque_nm * kin.shafts["motor"].speed_rad_s
    load = kin.members["c"].torque_nm * kin.members["c"].speed_rad_s
    assert drive == pytest.approx(-load, rel=1e-9)


@settings(max_examples=30, deadline=None)
@given(st.integers(17, 40), st.integers(17, 120), st.integers(17, 120))  # not undercut
def test_any_pair_of_pairs_in_series_multiplies_the_ratios(z1, z2, z3):
    description = simple_set(24, 21, 66, 3, fixed="r", driven="a", output="c")
    description["members"].update(
        {n: {"type": "gear", "teeth": z} for n, z in (("a", z1), ("b", z2), ("c2", z3),
                                                      ("d", z1))}
    )  # fmt: skip
    description["stages"] = {
        "p1": {"kind": "parallel", "gears": ["a", "b"]},
        "p2": {"kind": "parallel", "gears": ["c2", "d"]},
        **description["stages"],
    }
    description["shafts"] = {"x": {"members": ["b", "c2"]}, "y": {"members": ["d", "s"]}}
    gs = build(description)
    expected = (z2 / z1) * (z1 / z3) * (1 + 66 / 24)
    assert gs.kinematics.ratio == pytest.approx(expected, rel=REL)


# --- descriptions that are refused, with the field named ---------------------------


def test_a_gear_on_two_shafts_is_refused():
    description = rig()
    description["shafts"]["motor"]["members"] = ["m1", "w1"]
    with pytest.raises(GearSetError, match=r"shafts\.sunshaft\.members\.0.*already on shaft"):
        build(description)


def test_a_parallel_train_naming_a_sun_is_refused():
    description = rig()
    description["stages"]["0"]["gears"] = ["m1", "s"]
    with pytest.raises(GearSetError, match=r"stages\.0\.gears\.1.*is a sun, not a gear"):
        build(description)


def test_a_shaft_section_count_mismatch_is_refused():
    description = rig()
    description["shafts"]["sunshaft"]["torsional_stiffness"] = ["1e6 N*m/rad"] * 2
    with pytest.raises(GearSetError, match="torsional_stiffness lists 2 values but the shaft"):
        from_dict(description)


def test_the_input_may_name_a_shaft():
    description = rig()
    gs = build(description)
    assert gs.kinematics.shafts["motor"].speed_rpm == pytest.approx(1500.0, rel=REL)


def test_input_and_output_on_one_shaft_are_refused():
    description = rig()
    description["operating"]["output"] = "w1"
    description["shafts"]["motor"]["members"] = ["m1"]
    description["shafts"]["sunshaft"]["members"] = ["w1", "s"]
    description["operating"]["input"] = "s"
    with pytest.raises(GearSetError, match="on different shafts"):
        build(description)


def test_gears_with_a_module_get_a_mesh_geometry_and_gears_without_do_not():
    with_geo = rig()
    bare = copy.deepcopy(with_geo)
    del bare["gear_defaults"]  # no module anywhere: tooth counts only
    bare_set, full = build(bare), build(with_geo)
    assert bare_set.parallel_meshes["m1-w1"].geometry is None
    assert bare_set.kinematics.ratio == pytest.approx(full.kinematics.ratio, rel=1e-12)
    geo = full.parallel_meshes["m1-w1"].geometry
    assert geo is not None
    # module 2 mm from [gear_defaults], no profile shift: a = m (z1 + z2) / 2
    assert geo.center_distance_m == pytest.approx(2e-3 * (20 + 60) / 2, rel=1e-12)
    assert math.isfinite(geo.contact_ratio) and geo.contact_ratio > 1


# --- a gearbox of fixed-axis stages only: the housing holds the axes ----------------


def parallel_gearbox(**operating) -> dict:
    """A two-stage test gearbox from its tooth counts alone: 20 → idler 33 → 40 on the
    first stage, 18/54 on the second; nothing is held but the housing."""
    gears = {"a": 20, "i": 33, "b": 40, "c2": 18, "d": 54}
    return {
        "name": "parallel",
        "members": {n: {"type": "gear", "teeth": z} for n, z in gears.items()},
        "stages": {
            "1": {"kind": "parallel", "gears": ["a", "i", "b"]},
            "2": {"kind": "parallel", "gears": ["c2", "d"]},
        },
        "shafts": {"in": {"members": ["a"]}, "mid": {"members": ["b", "c2"]}},
        "operating": {"input": "in", "input_speed": "1000 rpm", "output": "d", **operating},
    }


def test_a_gearbox_of_fixed_axis_stages_needs_no_fixed_member():
    gs = from_dict(parallel_gearbox(load_torque="10 N*m"))
    f_in = 1000.0 / 60.0
    # the idler reverses the direction and keeps the ratio 40/20; then 54/18
    assert gs.kinematics.shafts["mid"].speed_hz == pytest.approx(f_in * 20 / 40, rel=REL)
    assert gs.kinematics.members["d"].speed_hz == pytest.approx(-f_in * 20 / 40 * 18 / 54, REL)
    assert gs.kinematics.ratio == pytest.approx(-6.0, rel=REL)
    assert gs.kinematics.parallel_stages["2"].mesh_frequency_hz == pytest.approx(
        18 * f_in / 2, rel=REL
    )
    # power in = power out (the housing takes the difference of the torques)
    kin = gs.kinematics
    drive = kin.shafts["in"].torque_nm * kin.shafts["in"].speed_rad_s
    load = kin.members["d"].torque_nm * kin.members["d"].speed_rad_s
    assert drive == pytest.approx(-load, rel=1e-9)


def test_a_fixed_gear_in_a_gearbox_of_fixed_axis_stages_is_refused():
    with pytest.raises(GearSetError, match=r"operating\.fixed.*housing"):
        from_dict(parallel_gearbox(fixed="b"))


def test_a_planetary_stage_still_needs_its_fixed_member():
    description = rig()
    del description["operating"]["fixed"]
    with pytest.raises(GearSetError, match=r"operating\.fixed.*exactly one fixed member"):
        from_dict(description)


def test_the_same_pair_meshing_in_two_stages_is_refused():
    description = parallel_gearbox()
    description["stages"]["3"] = {"kind": "parallel", "gears": ["d", "c2"]}
    with pytest.raises(GearSetError, match=r"stages\.3\.gears.*already mesh in stage 2"):
        from_dict(description)


def test_a_train_that_does_not_join_the_input_to_the_output_names_what_is_cut_off():
    description = parallel_gearbox()
    del description["shafts"]["mid"]  # b and c2 on no common shaft: stage 2 is cut off
    with pytest.raises(GearSetError, match=r"operating\.output.*not joined to the input.*c2, d"):
        from_dict(description)


def test_a_stage_joined_to_nothing_is_named():
    description = rig()
    description["members"]["x1"] = {"type": "gear", "teeth": 30}
    description["members"]["x2"] = {"type": "gear", "teeth": 40}
    description["stages"]["9"] = {"kind": "parallel", "gears": ["x1", "x2"]}
    with pytest.raises(GearSetError, match=r"operating\.input.*x1, x2 turn free"):
        from_dict(description)
