"""The ``epicycle`` command line: tables, JSON for scripts, clear errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import epicycle
from epicycle.cli import app

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
runner = CliRunner()


def _json(*args: str) -> dict:
    result = runner.invoke(app, ["info", "--json", *args])
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_info_prints_the_papers_tables():
    result = runner.invoke(app, ["info", "--preset", "li2017"])
    assert result.exit_code == 0
    for text in ("168.000", "182.000", "0.0595", "0.0213", "0.0358", "45.349", "105.100"):
        assert text in result.stdout


def test_info_json_has_the_documented_keys():
    data = _json("--preset", "li2017")
    for member in ("s1", "s2", "r", "c", "p1", "p2s", "p2r"):
        assert {"speed_hz", "speed_rel_carrier_hz"} <= set(data["members"][member])
    for stage in ("1", "2"):
        assert {"mesh_frequency_hz", "mesh_period_s"} <= set(data["stages"][stage])
    for gear in ("s1", "s2", "r", "p1", "p2s", "p2r"):
        assert gear in data["fault_frequencies_hz"]
    for mesh in ("s1-p1", "r-p1", "s2-p2s", "p2s-p2r", "r-p2r"):
        assert data["meshes"][mesh]["contact_ratio"] > 1
    for group in ("p1", "p2s", "p2r"):
        timing = data["planet_fault_timing"][group]
        assert {"interval_s", "period_s", "meshes"} <= set(timing)
        assert len(timing["meshes"]) == 2
    assert round(data["members"]["c"]["speed_hz"], 1) == 5.6
    assert round(data["planet_fault_timing"]["p2r"]["interval_s"], 4) == 0.0358


def test_speed_option_scales_frequencies_and_times():
    base, double = _json(), _json("--speed", "1400")
    assert double["stages"]["1"]["mesh_frequency_hz"] == pytest.approx(
        2 * base["stages"]["1"]["mesh_frequency_hz"]
    )
    assert double["planet_fault_timing"]["p1"]["interval_s"] == pytest.approx(
        base["planet_fault_timing"]["p1"]["interval_s"] / 2
    )


def test_load_option_scales_torques():
    data = _json("--load", "400")
    assert data["members"]["c"]["torque_nm"] == pytest.approx(-400)


def test_simple_planetary_file_works_like_the_preset():
    data = _json("--gearset", str(EXAMPLES / "simple_planetary.toml"))
    # ring fixed, sun in: ratio 1 + z_r/z_s = 1 + 81/19
    assert data["operating"]["ratio"] == pytest.approx(1 + 81 / 19)
    assert data["planet_fault_timing"]["p"]["meshes"] == ["sun-p", "ring-p"]
    f_m = data["stages"]["1"]["mesh_frequency_hz"]
    assert data["fault_frequencies_hz"]["p"] == pytest.approx(f_m / 31)


def test_bad_file_gives_a_message_and_exit_code_not_a_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    text = (EXAMPLES / "simple_planetary.toml").read_text().replace("teeth = 81", "teeth = 83")
    bad.write_text(text)
    result = subprocess.run(
        [sys.executable, "-m", "epicycle", "info", "--gearset", str(bad)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert "centre distances do not close" in result.stderr
    assert f"{bad}:" in result.stderr.replace("\n", "")


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--preset", "li2017", "--gearset", "x.toml"], "not both"),
        (["--speed", "0"], "--speed must be a non-zero"),
        (["--load", "-5"], "--load must be a torque"),
        (["--preset", "nope"], "no preset named 'nope'"),
        (["--gearset", "missing.toml"], "no such file"),
    ],
)
def test_bad_options_are_refused(args, says):
    result = runner.invoke(app, ["info", *args])
    assert result.exit_code != 0
    assert says in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)


def test_export_preset_never_overwrites_without_force(tmp_path):
    out = tmp_path / "mine.toml"
    out.write_text("my own work")
    result = runner.invoke(app, ["export-preset", "li2017", str(out)])
    said = " ".join(result.output.split())
    assert result.exit_code != 0 and said == f"error: {out} exists; pass --force to overwrite it"
    assert out.read_text() == "my own work"
    assert runner.invoke(app, ["export-preset", "li2017", str(out), "--force"]).exit_code == 0
    assert 'name = "li2017"' in out.read_text()


def test_stiffness_table_shows_the_computed_phases():
    result = runner.invoke(app, ["stiffness", "--preset", "li2017", "--duration", "0.02"])
    assert result.exit_code == 0, result.output
    assert "-0.131" in result.stdout and "+0.384" in result.stdout


def test_stiffness_writes_csv_with_a_time_column_and_refuses_to_overwrite(tmp_path):
    out = tmp_path / "k.csv"
    args = ["stiffness", "--fault", "missing_tooth:p2s_1", "--duration", "0.01", "--out", str(out)]
    assert runner.invoke(app, args).exit_code == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time_s" and "p2s-p2r_1" in header and len(header) == 16
    again = runner.invoke(app, args)
    assert again.exit_code != 0 and "--force" in again.output


def test_stiffness_writes_hdf5(tmp_path):
    import h5py

    out = tmp_path / "k.h5"
    args = ["stiffness", "--fault", "crack:p1_1:depth=1mm", "--duration", "0.01", "--out", str(out)]
    assert runner.invoke(app, args).exit_code == 0
    with h5py.File(out) as f:
        assert f["stiffness"].shape == (15, 512)
        assert "crack:p1_1:depth=1mm" in f.attrs["faults"]


@pytest.mark.parametrize(
    ("fault", "says"),
    [
        ("missing_tooth", "write KIND:GEAR"),
        ("broken:p1_1", "unknown kind 'broken'; kinds: missing_tooth, crack, pitting"),
        ("missing_tooth:p7_1", "no gear 'p7_1'; gears: s1, s2, r, p1_1"),
        ("crack:p1_1", "crack needs depth="),
        ("crack:p1_1:depth=2mm:size=3", "cannot use 'size=3'; options:"),
        ("crack:p1_1:depth=9mm", "must lie in [0,"),
    ],
)
def test_malformed_fault_specs_are_explained(fault, says):
    result = runner.invoke(app, ["stiffness", "--fault", fault, "--duration", "0.01"])
    assert result.exit_code == 2
    assert says in result.output.replace("\n", "")


def test_simulate_writes_a_csv_with_the_asked_channels(tmp_path):
    out = tmp_path / "sig.csv"
    args = ["simulate", "--fault", "missing_tooth:p2s_1", "--duration", "0.05",
            "--channel", "rot_acc:r", "--channel", "rot_acc:c", "--channel", "housing_acc:90",
            "--out", str(out)]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    lines = out.read_text().splitlines()
    assert lines[0] == "time_s,rot_acc:r,rot_acc:c,housing_acc:90"
    assert len(lines) == 1 + 256


def test_simulate_hdf5_carries_the_metadata(tmp_path):
    import h5py

    out = tmp_path / "sig.h5"
    result = runner.invoke(app, ["simulate", "--duration", "0.02", "--out", str(out)])
    assert result.exit_code == 0, result.output
    with h5py.File(out) as f:
        assert f["acceleration"].shape == (102, 39)
        assert f.attrs["gearset"] == "li2017" and f.attrs["fs_hz"] == 5120.0
        assert "epicycle_version" in f.attrs


def test_simulate_without_states_writes_only_the_channels(tmp_path):
    import h5py

    out = tmp_path / "sig.h5"
    result = runner.invoke(
        app, ["simulate", "--duration", "0.02", "--no-states", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    with h5py.File(out) as f:
        assert set(f) == {"time_s", "channels"}
        assert f["channels"]["rot_acc:r"].shape == (102,)


@pytest.mark.filterwarnings("ignore::epicycle.dynamics.sensors.AliasingWarning")
def test_simulate_streams_an_hdf5_record_to_the_numbers_of_the_record_in_memory(tmp_path):
    # --out .h5 writes the record as it is simulated (memory independent of --duration):
    # the same channels, noise and planet-pass path included, as simulate() then save(),
    # the summary's RMS that of the file, and no temporary file left beside it
    import numpy as np

    from epicycle.dynamics.integrate import simulate
    from epicycle.io.records import read_signal

    out = tmp_path / "sig.h5"
    channels = ["rot_acc:r", "housing_acc:75:pass"]
    args = ["simulate", "--duration", "0.05", "--snr", "10", "--seed", "2", "--no-states",
            "--out", str(out), *(x for name in channels for x in ("--channel", name))]  # fmt: skip
    result = runner.invoke(app, args, env={"COLUMNS": "200"}, terminal_width=200)
    assert result.exit_code == 0, result.output
    assert [p.name for p in tmp_path.iterdir()] == ["sig.h5"]
    expected = simulate(epicycle.load_preset("li2017"), 0.05, noise_snr_db=10.0, seed=2)
    for name in channels:
        written = read_signal(out, channel=name).x
        assert np.array_equal(written, expected.channel(name))
    rms = np.sqrt(np.mean(read_signal(out, channel="rot_acc:r").x ** 2))
    assert f"RMS {rms:.4g}" in result.output


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--channel", "nope"], "unknown channel 'nope'"),
        (["--channel", "housing_acc:top"], "must be a number of degrees, got 'top'"),
        (["--fs", "200"], "must exceed twice it"),
        (["--fault", "missing_tooth:p9_1"], "no gear 'p9_1'"),
        (["--method", "Euler"], "method must be 'fox-goodwin', 'explicit'"),
        (["--precision", "half"], "precision must be one of 'mixed', 'double'"),
        (["--out", "x.txt"], "use one of .h5, .hdf5, .csv"),
    ],
)
def test_simulate_refuses_bad_requests(args, says):
    result = runner.invoke(app, ["simulate", "--duration", "0.02", *args])
    assert result.exit_code == 2
    assert says in result.output.replace("\n", "")


def test_faults_of_another_gear_set_names_its_gears_and_examples_that_parse_on_it():
    from epicycle.gearset.faults import parse_fault

    path = EXAMPLES / "simple_planetary.toml"
    result = runner.invoke(app, ["faults", "--gearset", str(path)], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    examples = result.output.split("examples:")[1].split()
    assert len(examples) == 3
    gs = epicycle.load(path)
    for example in examples:
        parse_fault(example, gs).place(gs)
    assert "p1_1" not in result.output and "p2s" not in result.output
    assert "gears of simple_planetary: sun, ring, p_1" in result.output
