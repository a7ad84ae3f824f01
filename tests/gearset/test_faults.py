"""Typed tooth faults, their registry and the command-line syntax (epicycle.gearset.faults)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import epicycle
from epicycle.gearset.faults import (
    DEFAULT_CRACK_ANGLE_RAD,
    FAULT_KINDS,
    BearingDefect,
    Fault,
    FaultSpecError,
    MissingTooth,
    OuterRaceDefect,
    PlacedFault,
    RootCrack,
    SurfacePitting,
    ToothFault,
    parse_fault,
)

LI2017 = epicycle.load_preset("li2017")
#: Bearing defects need bearings: their examples are on the GRC drivetrain.
GRC750 = epicycle.load_preset("grc750")


def _reference(entry):
    """The gear set a kind's example is written for."""
    return GRC750 if issubclass(entry.cls, BearingDefect) else LI2017


def test_typed_constructors_hold_their_fields_in_si_units():
    missing = MissingTooth("p2r_1")
    assert (missing.gear, missing.tooth, missing.flank, missing.stage) == ("p2r_1", 0, "both", None)
    assert missing.kind == "missing_tooth" and missing.parameters == {}
    crack = RootCrack("p2s_1", depth_m=2e-3, flank="s2-p2s")
    assert crack.depth_m == 2e-3 and crack.angle_rad == DEFAULT_CRACK_ANGLE_RAD
    assert crack.parameters == {"depth": 2e-3, "angle": DEFAULT_CRACK_ANGLE_RAD}
    assert crack.spec == "crack:p2s_1:depth=2mm:flank=s2-p2s"
    pits = SurfacePitting("r", 0.1, 2e-3, 5e-3, 2e-4, stage=2, tooth=7)
    assert pits.stage == "2" and pits.width_lost_m == 5e-3
    assert pits.spec == "pitting:r:stage=2:tooth=7:radius=100mm:extent=2mm:width=5mm:depth=0.2mm"
    assert isinstance(pits, ToothFault) and not isinstance(pits, RootCrack)


def test_a_fault_made_in_python_equals_the_parsed_one():
    assert parse_fault("missing_tooth:p2r_1", LI2017) == MissingTooth("p2r_1")
    parsed = parse_fault("crack:s1:tooth=3:depth=1.5mm:angle=30deg:flank=s1-p1", LI2017)
    made = RootCrack("s1", 1.5e-3, math.radians(30), tooth=3, flank="s1-p1")
    assert type(parsed) is RootCrack
    assert parsed.depth_m == pytest.approx(made.depth_m, rel=1e-15)
    assert parsed.angle_rad == pytest.approx(made.angle_rad, rel=1e-15)
    # The parsed fault keeps the text it was read from (for titles and file metadata).
    spaced = parse_fault(" missing_tooth : p1_1 : tooth = 2 ", LI2017)
    assert spaced == MissingTooth("p1_1", tooth=2)
    assert spaced.spec == " missing_tooth : p1_1 : tooth = 2 "


@pytest.mark.parametrize("kind", list(FAULT_KINDS))
def test_registry_round_trip_of_every_kind(kind):
    entry = FAULT_KINDS[kind]
    fault = parse_fault(entry.example, _reference(entry))
    assert type(fault) is entry.cls and fault.kind == kind == entry.name
    assert fault.spec == entry.example
    assert fault.format() == entry.example
    again = parse_fault(fault.format(), _reference(entry))
    assert again == fault
    assert set(fault.parameters) == {p.option for p in entry.parameters}
    assert entry.help and entry.help == entry.cls.__doc__.strip().splitlines()[0]
    # Made from its fields, it writes the same text.
    fields = {p.attribute: getattr(fault, p.attribute) for p in entry.parameters}
    placement = {option: getattr(fault, option) for option in entry.cls.placement_options}
    made = entry.cls(fault.target, **placement, **fields)
    assert made == fault and made.spec == entry.example


def test_the_example_values_are_read_in_their_units():
    crack = parse_fault(FAULT_KINDS["crack"].example, LI2017)
    assert crack.depth_m == pytest.approx(2e-3) and crack.flank == "s2-p2s"
    pits = parse_fault(FAULT_KINDS["pitting"].example, LI2017)
    assert (pits.gear, pits.tooth) == ("s1", 4)
    assert pits.parameters == pytest.approx(
        {"radius": 0.052, "extent": 2e-3, "width": 5e-3, "depth": 2e-4}
    )


def _planets():
    return [(n, g.stage) for g in LI2017.planet_groups.values() for n in g.planet_names]


@st.composite
def faults(draw):
    """A valid fault of any registered kind on li2017."""
    gears = [(s.sun, None) for s in LI2017.stages.values()]
    gears += [("r", s.id) for s in LI2017.stages.values()] + _planets()
    gear, stage = draw(st.sampled_from(gears))
    key, flanks = _key_and_meshes(gear, stage)
    tooth = draw(st.integers(0, LI2017.gear(key).teeth - 1))
    tooth_kinds = [k for k in FAULT_KINDS.values() if not issubclass(k.cls, BearingDefect)]
    entry = draw(st.sampled_from(tooth_kinds))
    flank = "both"
    if entry.cls.chooses_flank:
        flank = draw(st.sampled_from(["both", *flanks]))
    values = {}
    for p in entry.parameters:
        high = min(p.high, 0.5)
        value = draw(st.floats(p.low, high, exclude_min=p.low_open, allow_nan=False))
        values[p.attribute] = value
    return entry.cls(gear, tooth=tooth, flank=flank, stage=stage, **values)


def _key_and_meshes(gear, stage):
    placed = MissingTooth(gear, stage=stage).place(LI2017)
    return placed.gear, placed.flanks


@settings(max_examples=150, deadline=None)
@given(faults())
def test_any_fault_is_written_as_parse_fault_reads_it(fault):
    parsed = parse_fault(fault.spec, LI2017)
    assert type(parsed) is type(fault)
    assert (parsed.gear, parsed.tooth, parsed.flank) == (fault.gear, fault.tooth, fault.flank)
    for option, value in fault.parameters.items():
        assert parsed.parameters[option] == pytest.approx(value, rel=1e-11, abs=1e-300)
    assert parsed.place(LI2017) == PlacedFault(parsed, *_placed(fault))


def _placed(fault):
    placed = fault.place(LI2017)
    return placed.gear, placed.flanks


@settings(max_examples=30, deadline=None)
@given(
    st.sampled_from([k for k in FAULT_KINDS.values() if issubclass(k.cls, BearingDefect)]),
    st.sampled_from(["issa", "hssa", "pl_1", "pl_2", "pl_3"]),
    st.floats(1e-6, 0.1, allow_nan=False),
    st.floats(1e-7, 0.1, allow_nan=False),
)
def test_any_bearing_defect_is_written_as_parse_fault_reads_it(entry, target, width, depth):
    fault = entry.cls(target, width_m=width, depth_m=depth)
    parsed = parse_fault(fault.spec, GRC750)
    assert type(parsed) is entry.cls and parsed.bearing == target
    assert parsed.width_m == pytest.approx(width, rel=1e-11)
    assert parsed.depth_m == pytest.approx(depth, rel=1e-11)
    # a bearing defect damages no tooth
    assert parsed.place(GRC750).flanks == ()


@settings(max_examples=300, deadline=None)
@given(
    st.lists(
        st.one_of(
            st.sampled_from(["missing_tooth", "crack", "pitting", "p1_1", "r", "s1", "p2r_3"]),
            st.sampled_from(["tooth=1", "tooth=-2", "stage=2", "flank=both", "flank=r-p1"]),
            st.sampled_from(["depth=1mm", "angle=30deg", "radius=40mm", "extent=1mm"]),
            st.sampled_from(["width=2mm", "depth=-1mm", "depth=2kg", "angle=0deg", "x=1"]),
            st.text(max_size=6),
        ),
        max_size=7,
    )
)
def test_any_text_is_read_or_refused_with_a_fault_spec_error(parts):
    spec = ":".join(parts)
    try:
        fault = parse_fault(spec, LI2017)
    except FaultSpecError as exc:
        assert str(exc).startswith(f"fault {spec!r}: ")
    else:
        assert isinstance(fault, ToothFault) and fault.spec == spec
        assert isinstance(fault.place(LI2017), PlacedFault)


@pytest.mark.parametrize(
    ("make", "says"),
    [
        (lambda: RootCrack("p1_1", depth_m=-1e-3), r"RootCrack\.depth_m .* got -0\.001"),
        (lambda: RootCrack("p1_1", 1e-3, angle_rad=2.0), r"angle_rad .*\(0\.0, 1\.57.*got 2\.0"),
        (lambda: RootCrack("p1_1", 1e-3, angle_rad=0.0), r"angle_rad .* got 0\.0"),
        (lambda: RootCrack("p1_1", depth_m="2mm"), r"depth_m must be a number; got '2mm'"),
        (lambda: RootCrack("p1_1", depth_m=math.nan), r"depth_m .* got nan"),
        (lambda: SurfacePitting("s1", 0.0, 1e-3, 1e-3, 1e-4), r"center_radius_m .* got 0\.0"),
        (lambda: SurfacePitting("s1", 0.05, 1e-3, -1e-3, 1e-4), r"width_lost_m .* got -0\.001"),
        (lambda: MissingTooth("p1_1", tooth=-1), r"MissingTooth\.tooth .* got -1"),
        (lambda: MissingTooth("p1_1", tooth=True), r"tooth .* got True"),
        (lambda: MissingTooth(""), r"gear must be a gear name .* got ''"),
        (lambda: MissingTooth("p1_1", flank=""), r"flank must be .* got ''"),
        (lambda: OuterRaceDefect("pl", width_m=-1e-3), r"OuterRaceDefect\.width_m .* got -0\.001"),
        (lambda: OuterRaceDefect("pl", width_m=1e-3, depth_m=0.0), r"depth_m .* got 0\.0"),
        (lambda: OuterRaceDefect("pl", width_m=math.nan), r"width_m .* got nan"),
    ],
)
def test_bad_values_are_refused_naming_the_field_and_value(make, says):
    with pytest.raises(FaultSpecError, match=says):
        make()


@pytest.mark.parametrize(
    ("fault", "says"),
    [
        (MissingTooth("p7_1"), "no gear 'p7_1'; gears: s1, s2, r, p1_1"),
        (MissingTooth("r"), "ring 'r' has toothed sections in stages 1, 2; add :stage=N"),
        (MissingTooth("r", stage="9"), "ring .r. has toothed sections in stages 1, 2"),
        (MissingTooth("p1_1", tooth=21), "p1_1 has 21 teeth, numbered 0 to 20"),
        (MissingTooth("p1_1", flank="s1-p1"), "a missing tooth has no flank to choose"),
        (RootCrack("p1_1", 1e-3, flank="s2-p2s"), "flank must be 'both' or one of s1-p1, r-p1"),
    ],
)
def test_placing_checks_the_gear_set(fault, says):
    with pytest.raises(FaultSpecError, match=f"^{says}"):
        fault.place(LI2017)


def test_placing_gives_the_gear_key_and_damaged_flanks():
    ring = MissingTooth("r", stage="2", tooth=5).place(LI2017)
    assert ring.gear == "r.2" and ring.tooth == 5 and ring.spec == "missing_tooth:r:stage=2:tooth=5"
    assert all(mesh.startswith("r-") for mesh in ring.flanks)
    one = RootCrack("p1_1", 1e-3, flank="s1-p1").place(LI2017)
    assert one.flanks == ("s1-p1",)
    assert one.affects("s1-p1", "p1_1") and not one.affects("r-p1", "p1_1")
    assert not one.affects("s1-p1", "p1_2")


def test_an_unregistered_fault_class_is_refused():
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Wear(ToothFault):
        pass

    with pytest.raises(TypeError, match="Wear is not a registered fault kind"):
        Wear("p1_1")

    @dataclass(frozen=True)
    class DeepCrack(RootCrack):
        pass

    with pytest.raises(TypeError, match="DeepCrack is not a registered fault kind"):
        DeepCrack("p1_1", 1e-3)


def test_a_bearing_defect_is_a_fault_of_its_own_kind_not_a_tooth_fault():
    defect = OuterRaceDefect("pl_1", width_m=1e-3)
    assert isinstance(defect, Fault) and not isinstance(defect, ToothFault)
    assert (
        defect.bearing == defect.target == "pl_1" and defect.spec == "bearing_outer:pl_1:width=1mm"
    )
    assert not hasattr(defect, "tooth") and "tooth" not in type(defect).placement_options


@pytest.mark.parametrize(
    ("spec", "says"),
    [
        # a location that is not one: the three there are
        ("bearing_middle:pl_1:width=1mm",
         r"unknown bearing defect 'bearing_middle'; .*outer race, the inner race or an element: "
         r"bearing_outer \(outer\), bearing_inner \(inner\), bearing_element \(element\)$"),
        # a bad width or depth: the field and its valid range
        ("bearing_outer:pl_1:width=-1mm",
         r"OuterRaceDefect\.width_m \(length of the defect along the rolling direction\) must "
         r"lie in \(0\.0, 0\.1\] m; got -0\.001$"),
        ("bearing_inner:issa:width=1mm:depth=0.2m",
         r"InnerRaceDefect\.depth_m \(depth of the defect\) must lie in \(0\.0, 0\.1\] m; "
         r"got 0\.2$"),
        ("bearing_element:hssa:width=2kg", r": width: "),
        ("bearing_outer:pl_1", r"bearing_outer needs width= \(length of the defect"),
        # an unknown bearing, a planet that is not there: the bearings there are
        ("bearing_outer:zz:width=1mm",
         r"no bearing 'zz': a bearing defect names .*; bearings: issa, hssa, pl_1, pl_2, pl_3$"),
        ("bearing_inner:pl_4:width=1mm", r"no bearing 'pl_4': .*bearings: issa, hssa, pl_1, pl_2"),
        # a tooth fault's option: a bearing defect's own options, and only those
        ("bearing_outer:pl_1:tooth=2:width=1mm",
         r"cannot use 'tooth=2'; options: width \(length of the defect along the "
         r"rolling direction\); depth \(depth of the defect\)$"),
    ],
)  # fmt: skip
def test_a_bad_bearing_defect_is_refused_naming_the_bearing_field_and_what_is_valid(spec, says):
    with pytest.raises(FaultSpecError, match=says) as refused:
        parse_fault(spec, GRC750)
    assert str(refused.value).startswith(f"fault {spec!r}: ")
    assert "flank" not in str(refused.value) and "stage" not in str(refused.value)


def test_a_bearing_defect_made_in_python_is_checked_for_its_bearing():
    with pytest.raises(FaultSpecError, match=r"OuterRaceDefect\.bearing must be a bearing's name"):
        OuterRaceDefect("", width_m=1e-3)
    with pytest.raises(FaultSpecError, match=r"^no bearing 'zz': .*bearings: issa, hssa, pl_1"):
        OuterRaceDefect("zz", width_m=1e-3).place(GRC750)
    with pytest.raises(FaultSpecError, match=r"^no bearing 'pl_1': .*bearings: none \(gear set"):
        OuterRaceDefect("pl_1", width_m=1e-3).place(LI2017)
