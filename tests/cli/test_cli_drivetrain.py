"""``epicycle info`` of a drivetrain: shafts, every mesh, gear and bearing frequency."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.io import wavfile
from typer.testing import CliRunner

from epicycle.cli import app

from builders import grc750_estimated_toml

runner = CliRunner()


@pytest.fixture(scope="module")
def grc_json() -> dict:
    result = runner.invoke(app, ["info", "--json", "--preset", "grc750"])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_info_json_lists_shafts_parallel_stages_meshes_and_bearings(grc_json):
    data = grc_json
    assert data["stage_order"] == ["1", "2", "3"]
    assert set(data["shafts"]) == {"sunshaft", "ims", "hss"}
    assert data["shafts"]["hss"]["speed_rpm"] == pytest.approx(22.1 * 13120 / 161, rel=1e-9)
    assert data["parallel_stages"]["3"]["gears"] == {"g3": 88, "g4": 22}
    assert set(data["meshes"]) == {"s-p", "r-p", "g1-g2", "g3-g4"}
    ht = data["meshes"]["g3-g4"]
    assert (ht["assembly_phases"], ht["teeth"]) == (22, [88, 22])
    assert ht["hunting_tooth_hz"] == pytest.approx(ht["mesh_frequency_hz"] / 88, rel=1e-12)
    pl = data["bearings"]["pl"]
    assert (pl["inner_race_on"], pl["outer_race_on"], pl["load_zone_fixed_to"]) == ("c", "p", "c")
    assert pl["element_defect_hz"] == pytest.approx(2 * pl["bsf_hz"], rel=1e-15)
    assert pl["modulation_hz"]["inner"] == pytest.approx([22.1 / 60], rel=1e-9)
    assert data["operating"]["ratio"] == pytest.approx(161 / 13120, rel=1e-9)
    # the high-speed shaft takes the load (external, opposing its rotation) and carries it
    hss = data["shafts"]["hss"]
    assert (hss["external_torque_nm"], hss["transmitted_torque_nm"]) == (-4242.0, 4242.0)
    ims = data["shafts"]["ims"]
    assert ims["external_torque_nm"] == 0.0
    assert ims["transmitted_torque_nm"] == pytest.approx(abs(data["members"]["g2"]["torque_nm"]))


def test_info_prints_the_drivetrain_tables():
    result = runner.invoke(app, ["info", "--preset", "grc750"])
    assert result.exit_code == 0, result.output
    for text in (
        "Fixed-axis stages and shafts",
        "shaft ims",
        "g3 (88) – g4 (22)",
        "hunting",
        "Rolling bearings",
        "2 × BSF",
        "81.4907",
        "660.346",
        "5.7970",
        "transmitted",
        "(N·m, ≥ 0)",
        "4242.00",
    ):
        assert text in result.stdout, text  # fmt: skip


def test_a_planetary_set_prints_no_drivetrain_tables():
    result = runner.invoke(app, ["info", "--preset", "li2017"])
    assert result.exit_code == 0
    assert "Rolling bearings" not in result.stdout
    assert "Fixed-axis stages" not in result.stdout


def test_modes_and_simulate_run_a_whole_drivetrain(tmp_path):
    description = tmp_path / "grc750_estimated.toml"
    description.write_text(grc750_estimated_toml(), encoding="utf-8")
    result = runner.invoke(app, ["modes", "--gearset", str(description)])
    assert result.exit_code == 0, result.output
    assert "rigid" in result.output
    out = tmp_path / "r.h5"
    args = ["simulate", "--gearset", str(description), "--duration", "0.05"]
    result = runner.invoke(app, [*args, "--fault", "missing_tooth:g4", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.exists()


@pytest.mark.parametrize(
    "command", [["simulate", "--duration", "0.1"], ["modes"], ["sweep", "--duration", "0.1"]]
)
def test_dynamics_refuse_the_sources_only_preset_with_the_list(command, tmp_path):
    # grc750 gives what the sources give: no masses, inertias, bearings or mesh damping
    args = [*command, "--preset", "grc750"]
    if command[0] == "simulate":
        args += ["--out", str(tmp_path / "r.h5")]
    if command[0] == "sweep":
        args.insert(1, str(tmp_path / "set"))
    result = runner.invoke(app, args)
    assert result.exit_code != 0
    output = " ".join(result.output.split())
    for field in ("members.g1.mass", "members.g4.bearing", "stages.2.mesh_damping"):
        assert field in output
    assert "Traceback" not in result.output
    assert not (tmp_path / "set").exists()  # refused before any work


PARALLEL_GEARBOX = """
name = "test gearbox"
[members.pinion]
type = "gear"
teeth = 17
[members.wheel]
type = "gear"
teeth = 51
[stages.1]
kind = "parallel"
gears = ["pinion", "wheel"]
[operating]
input = "pinion"
input_speed = "1200 rpm"
output = "wheel"
"""


def test_info_of_a_parallel_gearbox_from_its_tooth_counts(tmp_path):
    path = tmp_path / "gearbox.toml"
    path.write_text(PARALLEL_GEARBOX)
    result = runner.invoke(app, ["info", "--gearset", str(path)])
    assert result.exit_code == 0, result.output
    assert "the housing holds the axes" in result.stdout
    assert "Willis" not in result.stdout  # no empty planetary table
    assert "340.000" in result.stdout  # mesh frequency 17 × 20 Hz
    data = json.loads(runner.invoke(app, ["info", "--json", "--gearset", str(path)]).stdout)
    assert data["operating"]["fixed"] == []
    assert data["fault_frequencies_hz"]["wheel"] == pytest.approx(20 * 17 / 51, rel=1e-12)


# a motor pinion drives the sun of a planetary stage; its ring, held, sits in a bearing
# (races on the ring and in the housing) that does not turn
HELD_BEARING_RIG = """
name = "rig"
[members.pinion]
type = "gear"
teeth = 17
[members.wheel]
type = "gear"
teeth = 51
[members.s]
type = "sun"
teeth = 20
[members.r]
type = "ring"
[members.c]
type = "carrier"
[stages.1]
kind = "parallel"
gears = ["pinion", "wheel"]
[stages.2]
kind = "simple"
sun = "s"
ring = "r"
carrier = "c"
planet_count = 3
ring_gear = { teeth = 70 }
[stages.2.planet]
name = "p"
teeth = 25
[shafts.sunshaft]
members = ["wheel", "s"]
[bearings.still]
on = "r"
rolling_elements = 20
element_diameter = "10 mm"
pitch_diameter = "200 mm"
[operating]
fixed = "r"
input = "pinion"
input_speed = "1200 rpm"
output = "c"
"""


def test_diagnose_with_a_bearing_that_does_not_turn_is_no_traceback(tmp_path):
    path = tmp_path / "rig.toml"
    path.write_text(HELD_BEARING_RIG)
    fs = 8000
    t = np.arange(0, 8.0, 1 / fs)
    record = np.sin(2 * np.pi * 340.0 * t) + 0.1 * np.random.default_rng(0).standard_normal(t.size)
    wavfile.write(tmp_path / "r.wav", fs, record.astype(np.float32))
    args = ["diagnose", str(tmp_path / "r.wav"), "--gearset", str(path), "--speed", "1200"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "Traceback" not in result.output
