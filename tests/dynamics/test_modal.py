"""Natural frequencies and mode types (Lin & Parker 1999)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationArgumentError
from epicycle.dynamics.modal import modes

from builders import build, simple_set

# Lin & Parker (1999), J Vib Acoust 121:316, Table 2 (with their Table 1 parameters), as
# copied in the open-source gfsReboucas/Drivetrain (Lin_Parker_99.m, test_01) and
# reproduced independently; 0.1 Hz printed. N = 3 and N = 5 planets.
LIN_PARKER_ROTATIONAL_HZ = {
    3: [1475.7, 1930.3, 2658.3, 7462.8, 11775.3],
    5: [1567.4, 2006.1, 2614.8, 8065.4, 14253.1],
}
LIN_PARKER_TRANSLATIONAL_HZ = {
    3: [743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9],
    5: [710.0, 1072.0, 1888.1, 2425.3, 7382.4, 11172.3],
}
LIN_PARKER_PLANET_HZ = [1808.2, 5963.8, 6981.7]


def lin_parker_model(planets: int) -> GearSetModel:
    """Lin & Parker's example: k_sp = k_rp = 5e8 N/m, α = 24.6°, every bearing 1e8 N/m,
    the ring held by k_ru = 1e9 N/m, sun and carrier free; masses and I/r² of their
    Table 1 (sun 0.4 kg, 0.39 kg; ring 2.35, 3.00; carrier 5.43, 6.29; planet 0.66, 0.61).
    Their frequencies depend on the radii only through I/r², so any tooth counts that
    assemble do; 30/30/90 teeth assemble with 3 and 5 planets."""
    description = simple_set(sun=30, planet=30, ring=90, planets=planets, load_nm=0.0)
    description["gear_defaults"]["pressure_angle"] = "24.6 deg"
    gs = build(description)
    r_sun = gs.gears["s"].base_radius_m
    r_ring = gs.gears["r.1"].base_radius_m
    r_planet = gs.gears["p"].base_radius_m
    r_carrier = gs.planet_groups["p"].radius_m
    members = description["members"]
    for name, mass, i_over_r2, radius in (
        ("s", 0.4, 0.39, r_sun),
        ("r", 2.35, 3.00, r_ring),
        ("c", 5.43, 6.29, r_carrier),
    ):
        members[name]["mass"] = mass
        members[name]["inertia"] = i_over_r2 * radius**2
        members[name]["bearing"] = {"stiffness": 1e8}
    members["r"]["torsional_support"] = {"stiffness": 1e9 * r_ring**2}
    planet = description["stages"]["1"]["planet"]
    planet.update(mass=0.66, inertia=0.61 * r_planet**2, bearing={"stiffness": 1e8})
    gs = build(description)
    return GearSetModel(gs, mesh_stiffness={"s-p": 5e8, "r-p": 5e8}, damping=False)


@pytest.mark.parametrize("planets", [3, 5])
def test_lin_parker_natural_frequencies(planets):
    result = modes(lin_parker_model(planets))
    assert result.types.count("rigid") == 1  # sun and carrier free: the set can turn
    rotational = result.of_type("rotational")
    translational = result.of_type("translational")
    assert rotational == pytest.approx(LIN_PARKER_ROTATIONAL_HZ[planets], abs=0.06)
    # translational modes come in degenerate pairs
    assert translational[::2] == pytest.approx(LIN_PARKER_TRANSLATIONAL_HZ[planets], abs=0.06)
    assert translational[1::2] == pytest.approx(translational[::2], rel=1e-9)
    planet_modes = result.of_type("planet")
    assert len(planet_modes) == 3 * (planets - 3)
    if planets > 3:
        # planet modes have multiplicity N − 3 and do not depend on N
        assert np.unique(planet_modes.round(1)) == pytest.approx(LIN_PARKER_PLANET_HZ, abs=0.06)
    assert "mixed" not in result.types


def test_lin_parker_from_its_toml_file_is_the_python_model(request):
    # examples/lin_parker_1999.toml fixes k_sp = k_rp = 5e8 N/m in the description
    # (mesh_stiffness) instead of GearSetModel(..., mesh_stiffness=...): the same model.
    import epicycle

    gs = epicycle.load(request.config.rootpath / "examples" / "lin_parker_1999.toml")
    from_file = modes(GearSetModel(gs, mesh_stiffness="mean", damping=False))
    from_python = modes(lin_parker_model(3))
    # (the rigid-body mode is 0 Hz to rounding in both)
    assert from_file.frequencies_hz == pytest.approx(from_python.frequencies_hz, rel=1e-9, abs=1e-6)
    assert from_file.types == from_python.types
    assert from_file.of_type("rotational") == pytest.approx(
        LIN_PARKER_ROTATIONAL_HZ[3], abs=0.06
    )  # Lin & Parker (1999), Table 2, printed to 0.1 Hz
    translational = from_file.of_type("translational")
    assert translational[::2] == pytest.approx(LIN_PARKER_TRANSLATIONAL_HZ[3], abs=0.06)


def test_li2017_modes_are_of_the_three_types(li2017):
    # Kiracofe & Parker (2007): compound sets with equally spaced planets keep the
    # rotational / translational / planet structure.
    result = modes(GearSetModel(li2017, mesh_stiffness="mean"))
    assert len(result.frequencies_hz) == 39
    assert result.types.count("rigid") == 1
    assert set(result.types) <= {"rigid", "rotational", "translational", "planet"}
    translational = result.of_type("translational")
    assert len(translational) % 2 == 0
    assert translational[1::2] == pytest.approx(translational[::2], rel=1e-7)
    assert math.isclose(result.frequencies_hz[0], 0.0, abs_tol=1e-3)


def test_a_gear_set_is_not_a_model(li2017):
    with pytest.raises(SimulationArgumentError, match=r"modes needs a GearSetModel.*got GearSet"):
        modes(li2017)


def test_the_mode_table_never_replaces_a_file_unless_told_to(tmp_path):
    from epicycle.io.files import OutputFileError

    result = modes(lin_parker_model(3))
    mine = tmp_path / "modes.csv"
    mine.write_text("my own table")
    with pytest.raises(OutputFileError, match=r"modes\.csv exists; pass overwrite=True"):
        result.save(mine)
    assert mine.read_text() == "my own table"
    result.save(mine, overwrite=True)
    assert mine.read_text().startswith("mode,frequency_hz,type\n1,")
