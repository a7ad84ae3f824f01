"""A bad gear-set description gives a clear error naming the field and line, never numbers."""

from __future__ import annotations

import copy
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import epicycle
from epicycle.gearset import GearSetError, from_dict, loads, preset_text

from builders import simple_set

LI2017 = preset_text("li2017")


def _line_of(text: str, fragment: str) -> int:
    for number, line in enumerate(text.splitlines(), start=1):
        if fragment in line:
            return number
    raise AssertionError(f"{fragment!r} not in text")


def _fails(text: str) -> GearSetError:
    with pytest.raises(GearSetError) as info:
        loads(text, "bad.toml")
    return info.value


def _edited(old: str, new: str, count: int = 1) -> str:
    assert old in LI2017
    return LI2017.replace(old, new, count)


def test_the_preset_itself_is_valid():
    assert loads(LI2017).name == "li2017"


def test_typo_in_a_key_is_named_with_its_line_and_a_suggestion():
    text = _edited('mass = "2.11 kg"', 'masss = "2.11 kg"')
    err = _fails(text)
    message = str(err)
    assert f"bad.toml:{_line_of(text, 'masss')}: members.s1.masss" in message
    assert "unknown key 'masss'" in message and "did you mean 'mass'" in message
    # the mass itself is optional until a simulation needs it (test_requirements.py)
    assert [p.path for p in err.problems] == [("members", "s1", "masss")]


def test_a_key_of_another_table_is_named_as_misplaced_not_as_a_typo_of_itself():
    text = _edited('name = "p2r"', 'name = "p2r"\ninput = "s2"')
    message = str(_fails(text))
    assert "unknown key 'input' here (a key of another table" in message
    assert "did you mean" not in message


def test_missing_field_points_at_its_table():
    text = _edited('face_width = "38.5 mm"\n', "")
    with pytest.raises(GearSetError) as info:
        loads(text, "bad.toml").require("stiffness")
    err = info.value
    assert [p.path for p in err.problems] == [("stages", "1", "planet", "face_width")]
    problem = next(p for p in err.problems if p.path[-1] == "face_width")
    assert problem.line == _line_of(text, "[stages.1.planet]")


@pytest.mark.parametrize(
    ("old", "new", "field", "says"),
    [
        ('mass = "0.92 kg"', 'mass = "-0.92 kg"', "mass", "must be positive"),
        ('face_width = "40.5 mm"', 'face_width = "40.5 kg"', "face_width", "is not a length"),
        ('pressure_angle = "20 deg"', "pressure_angle = 20", "pressure_angle", "e.g. '20 deg'"),
        ('input_speed = "700 rpm"', 'input_speed = "700 blorps"', "input_speed", "cannot read"),
        ("poisson_ratio = 0.30", "poisson_ratio = 0.7", "poisson_ratio", "less than 0.5"),
        ("teeth = 21", "teeth = 21.5", "teeth", "integer"),
    ],
)
def test_bad_values_name_their_field_and_line(old, new, field, says):
    text = _edited(old, new)
    err = _fails(text)
    problem = next(p for p in err.problems if p.path[-1] == field)
    assert says in problem.message
    assert problem.line == _line_of(text, new)


def test_toml_syntax_error_gives_the_line():
    text = _edited('name = "li2017"', 'name = "li2017')
    err = _fails(text)
    assert "not valid TOML" in str(err)
    assert err.problems[0].line == _line_of(text, 'name = "li2017')


def test_unknown_member_in_a_stage_lists_the_members():
    err = _fails(_edited('sun = "s1"', 'sun = "s9"'))
    assert "no member named 's9'" in str(err) and "s1 (sun)" in str(err)


def test_unknown_material_is_named():
    err = _fails(_edited('material = "42CrMo"', 'material = "unobtainium"'))
    assert "no material named 'unobtainium'" in str(err)


def test_ring_that_does_not_close_the_centre_distances():
    err = _fails(_edited("teeth = 72", "teeth = 74"))
    assert "centre distances do not close" in str(err)
    assert "74 vs 30 + 2·21 = 72" in str(err)


def test_meshed_planet_triangle_that_cannot_exist():
    text = _edited("teeth = 78", "teeth = 200").replace(
        'addendum_diameter = "266.677 mm", root_diameter = "281.75 mm", ', ""
    )
    err = _fails(text)
    assert "meshed-planet triangle cannot exist" in str(err)


def test_assembly_condition_for_equally_spaced_planets():
    description = simple_set(sun=24, planet=21, planets=4)  # (24 + 66)/4 = 22.5
    with pytest.raises(GearSetError, match=r"\(z_sun \+ z_ring\)/N = 90/4 = 22.500"):
        from_dict(description)


def test_colliding_planets():
    # (20 + 100)/5 = 24 assembles, but 2 a sin(π/5) = 141 mm < 2 r_a = 168 mm
    description = simple_set(sun=20, planet=40, planets=5)
    with pytest.raises(GearSetError, match="collide"):
        from_dict(description)


def test_contact_ratio_below_one():
    description = simple_set()
    description["stages"]["1"]["planet"]["addendum_diameter"] = "45.2 mm"  # standard 46 mm
    description["members"]["s"]["addendum_diameter"] = "49 mm"  # standard 52 mm
    with pytest.raises(GearSetError, match=r"contact ratio 0\.\d+ is below 1"):
        from_dict(description)


def test_undercut_sun():
    description = simple_set(sun=12, planet=21, planets=3)  # (12 + 54)/3 = 22
    with pytest.raises(GearSetError, match=r"12 teeth .* undercut .* at least 17 teeth"):
        from_dict(description)


def test_ring_whose_tip_reaches_into_the_planet():
    description = simple_set(sun=24, planet=18, planets=3)
    with pytest.raises(GearSetError, match=r"involute interference .* at least .* mm"):
        from_dict(description)


@pytest.mark.parametrize(
    ("field", "value", "says"),
    [
        ("fixed", [], "exactly one fixed member is needed, got 0"),
        ("input", ["s", "c"], "exactly one input member is needed, got 2"),
        ("fixed", "x", "no member named 'x'"),
        ("output", "r", "the load cannot act on the fixed member"),
        ("input", "r", "the input member cannot also be the fixed one"),
    ],
)
def test_bad_operating_conditions(field, value, says):
    description = simple_set()
    description["operating"][field] = value
    with pytest.raises(GearSetError, match=says):
        from_dict(description)


def test_every_problem_is_reported_at_once():
    description = simple_set()
    description["members"]["s"]["mass"] = -1
    description["members"]["r"]["inertia"] = "0 kg*m^2"
    with pytest.raises(GearSetError) as info:
        from_dict(description)
    paths = {p.path for p in info.value.problems}
    assert paths >= {("members", "s", "mass"), ("members", "r", "inertia")}


def _breakers():
    """Ways to break a valid description, each of which must be refused."""

    def set_path(path, value):
        def apply(d):
            node = d
            for key in path[:-1]:
                node = node[key]
            node[path[-1]] = value

        return apply

    def delete(path):
        def apply(d):
            node = d
            for key in path[:-1]:
                node = node[key]
            del node[path[-1]]

        return apply

    values = st.one_of(
        st.floats(-1e6, 0.0),
        st.just("abc"),
        st.just("3 parsecs"),
        st.none(),
        st.just(math.nan),
        st.just(math.inf),
        st.booleans(),
        st.lists(st.integers()),
    )
    numeric_fields = [
        ("members", "s", "mass"),
        ("members", "c", "inertia"),
        ("members", "s", "face_width"),
        ("stages", "1", "planet", "mass"),
        ("stages", "1", "ring_gear", "face_width"),
        ("members", "r", "bearing", "stiffness"),
        ("materials", "steel", "youngs_modulus"),
    ]
    teeth_fields = [
        ("members", "s", "teeth"),
        ("stages", "1", "ring_gear", "teeth"),
        ("stages", "1", "planet", "teeth"),
        ("stages", "1", "planet_count"),
    ]
    required = [
        ("members", "s"),
        ("stages", "1", "planet"),
        ("operating", "input"),
        ("stages", "1", "ring_gear"),
        ("members", "s", "teeth"),
    ]
    return st.one_of(
        st.tuples(st.sampled_from(numeric_fields), values).map(lambda t: set_path(*t)),
        st.tuples(st.sampled_from(teeth_fields), st.integers(-5, 2)).map(lambda t: set_path(*t)),
        st.tuples(st.sampled_from(teeth_fields), st.integers(3, 200))
        .filter(lambda t: t[1] not in (24, 21, 66, 3))
        .map(lambda t: set_path(*t)),
        st.sampled_from(required).map(delete),
        st.tuples(
            st.sampled_from([("members", "s"), ("stages", "1"), ()]),
            st.sampled_from(["colour", "Mass", "teeth_"]),
        ).map(lambda t: set_path((*t[0], t[1]), 1)),
    )


@settings(max_examples=150, deadline=None)
@given(_breakers())
def test_random_broken_descriptions_are_refused_with_a_clear_error(breaker):
    description = copy.deepcopy(simple_set())
    breaker(description)
    try:
        result = from_dict(description)
    except GearSetError as exc:
        assert exc.problems and all(p.message for p in exc.problems)
        return
    # A change of tooth count can still leave a valid set; then it must be consistent.
    stage = result.kinematics.stages["1"]
    assert stage.mesh_frequency_hz > 0 and math.isfinite(stage.mesh_frequency_hz)
    zs = result.gears["s"].teeth
    zr = result.gears["r.1"].teeth
    zp = result.gears["p"].teeth
    n = result.stages["1"].planet_count
    assert zr == zs + 2 * zp and (zs + zr) % n == 0


def test_load_names_a_missing_file(tmp_path):
    with pytest.raises(GearSetError, match="no such file"):
        epicycle.load(tmp_path / "nope.toml")


def test_unknown_preset_lists_the_presets():
    with pytest.raises(GearSetError, match=r"the presets are: grc750, li2017$"):
        epicycle.load_preset("li2018")
