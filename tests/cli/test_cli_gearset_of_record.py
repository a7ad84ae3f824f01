"""``epicycle diagnose``: the gear set is the record's own or the one asked for, never a
guess; the output says what the diagnosis was made from; what ``simulate`` and ``sweep``
write by default can be diagnosed."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from epicycle.cli import app
from epicycle.gearset import load, load_preset
from epicycle.report.provenance import description_digest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SIMPLE = EXAMPLES / "simple_planetary.toml"
runner = CliRunner()


def _one_line_error(result, *parts: str) -> str:
    """The error of a refused command: exit 2, one line, no traceback, saying ``parts``."""
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit)
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    for part in parts:
        assert part in lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def simple_record(tmp_path_factory) -> Path:
    """A simple planetary set with a missing planet tooth, simulated by the command line
    with its default length."""
    path = tmp_path_factory.mktemp("simple") / "simple.h5"
    result = runner.invoke(
        app, ["simulate", "--gearset", str(SIMPLE), "--fault", "missing_tooth:p_1",
              "--snr", "10", "--out", str(path)],
    )  # fmt: skip
    assert result.exit_code == 0, result.output
    return path


def test_a_record_is_diagnosed_with_the_gear_set_it_carries(simple_record):
    # no --gearset: the description stored in the file is used, not li2017
    result = runner.invoke(app, ["diagnose", str(simple_record), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert (data["verdict"], data["member"]) == ("damaged", "p")
    gearset = data["provenance"]["gearset"]
    assert gearset["name"] == "simple_planetary"
    assert gearset["sha256"] == description_digest(load(SIMPLE))
    assert gearset["origin"] == "stored in the file"


def test_the_same_gear_set_given_again_is_accepted(simple_record):
    result = runner.invoke(app, ["diagnose", str(simple_record), "--gearset", str(SIMPLE),
                                 "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    origin = json.loads(result.stdout)["provenance"]["gearset"]["origin"]
    assert origin == f"stored in the file (the same as --gearset {SIMPLE})"


def test_a_conflicting_preset_is_refused_naming_both(simple_record):
    result = runner.invoke(app, ["diagnose", str(simple_record), "--preset", "li2017"])
    _one_line_error(
        result, str(simple_record), "'simple_planetary'", description_digest(load(SIMPLE)),
        "--preset li2017", "'li2017'", description_digest(load_preset("li2017")),
    )  # fmt: skip


def test_a_record_without_a_gear_set_needs_one(saved):
    result = runner.invoke(app, ["diagnose", str(saved["p1.csv"]), "--speed", "700"])
    _one_line_error(result, str(saved["p1.csv"]), "--preset NAME", "li2017", "--gearset FILE")


def test_an_older_file_naming_its_preset_is_diagnosed_with_it(saved, tmp_path):
    import h5py

    old = tmp_path / "old.h5"
    shutil.copy(saved["p1"], old)
    with h5py.File(old, "a") as f:
        del f.attrs["gearset_description"]
    result = runner.invoke(app, ["diagnose", str(old), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["member"] == "p1" and data["provenance"]["gearset"]["name"] == "li2017"


def test_a_file_naming_a_gear_set_it_does_not_hold_needs_it_given(simple_record, tmp_path):
    import h5py

    old = tmp_path / "old.h5"
    shutil.copy(simple_record, old)
    with h5py.File(old, "a") as f:
        del f.attrs["gearset_description"]
    alone = runner.invoke(app, ["diagnose", str(old)])
    _one_line_error(alone, "'simple_planetary'", "does not hold its description", "--gearset")
    other = runner.invoke(app, ["diagnose", str(old), "--preset", "li2017"])
    _one_line_error(other, "'simple_planetary'", "--preset li2017 is 'li2017'")
    given = runner.invoke(app, ["diagnose", str(old), "--gearset", str(SIMPLE), "--json"])
    assert given.exit_code == 0, given.output
    assert json.loads(given.stdout)["member"] == "p"


def test_a_baseline_of_another_gear_set_is_refused(saved, tmp_path):
    import h5py

    other = tmp_path / "other.h5"
    shutil.copy(saved["healthy"], other)
    with h5py.File(other, "a") as f:  # the same channel, but made with another gear set
        f.attrs["gearset"] = "simple_planetary"
        f.attrs["gearset_description"] = json.dumps(load(SIMPLE).spec.model_dump(mode="json"))
    result = runner.invoke(app, ["diagnose", str(saved["p1"]), "--baseline", str(other)])
    _one_line_error(result, f"the baseline {other}", "'simple_planetary'", "'li2017'")


def test_a_speed_other_than_the_one_the_file_states_is_refused_naming_both(saved):
    result = runner.invoke(app, ["diagnose", str(saved["p1"]), "--speed", "1000"])
    _one_line_error(result, f"{saved['p1']} was recorded at 700 r/min", "1000 r/min of --speed")


def test_a_baseline_recorded_at_another_speed_is_refused_naming_both(saved, tmp_path):
    import h5py

    other = tmp_path / "healthy_1000rpm.h5"
    shutil.copy(saved["healthy"], other)
    with h5py.File(other, "a") as f:
        f.attrs["input_speed_rpm"] = 1000.0
    result = runner.invoke(app, ["diagnose", str(saved["p1"]), "--baseline", str(other)])
    _one_line_error(result, f"baseline {other} was recorded at 1000 r/min",
                    "diagnosed at 700 r/min (file attribute input_speed_rpm)")  # fmt: skip


def test_the_json_names_every_input_and_where_it_came_from(saved):
    from epicycle._version import __version__

    args = ["diagnose", str(saved["p1"]), "--baseline", str(saved["healthy"]), "--json"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    prov = json.loads(result.stdout)["provenance"]
    assert prov["record"] == {
        "file": str(saved["p1"]), "channel": "rot_acc:r",
        "channel_source": "the file's only channel", "fs_hz": 5120.0,
        "fs_source": "the file", "duration_s": pytest.approx(4.0),
    }  # fmt: skip
    assert prov["baseline"]["file"] == str(saved["healthy"])
    assert prov["gearset"] == {
        "name": "li2017", "sha256": description_digest(load_preset("li2017")),
        "source": "preset:li2017", "origin": "stored in the file",
    }  # fmt: skip
    assert re.fullmatch(r"[0-9a-f]{12}", prov["gearset"]["sha256"])
    assert prov["speed_rpm"] == pytest.approx(700.0)
    assert prov["speed_source"] == "file attribute input_speed_rpm"
    assert prov["tacho"] is None and prov["epicycle_version"] == __version__


def test_options_are_named_as_the_sources(saved):
    args = ["diagnose", str(saved["p1.csv"]), "--preset", "li2017", "--speed", "700",
            "--channel", "rot_acc:r", "--json"]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    prov = json.loads(result.stdout)["provenance"]
    assert prov["record"]["channel_source"] == "--channel"
    assert prov["gearset"]["origin"] == "--preset li2017"
    assert prov["speed_source"] == "--speed"


def test_the_console_and_the_report_say_what_was_diagnosed(saved, tmp_path):
    args = ["diagnose", str(saved["p1"]), "--baseline", str(saved["healthy"]),
            "--report", str(tmp_path / "r")]  # fmt: skip
    result = runner.invoke(app, args, env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    digest = description_digest(load_preset("li2017"))
    assert "diagnosed from" in result.stdout
    for text in (str(saved["p1"]), str(saved["healthy"]), f"li2017 (sha256 {digest})",
                 "700 r/min (file attribute input_speed_rpm)", "5120 Hz (the file)"):  # fmt: skip
        assert text in result.stdout
    page = (tmp_path / "r" / "index.html").read_text()
    table = re.search(r'<table id="provenance">(.*?)</table>', page, re.S).group(1)
    assert str(saved["p1"]) in table and f"sha256 {digest}" in table
    embedded = re.search(r'<script type="application/json" id="diagnosis">(.*?)</script>',
                         page, re.S).group(1)  # fmt: skip
    assert json.loads(embedded)["provenance"]["baseline"].startswith(str(saved["healthy"]))


def test_a_record_too_short_is_refused_naming_the_file_and_the_way_out(tmp_path):
    path = tmp_path / "short.npy"
    np.save(path, np.random.default_rng(1).normal(size=5120))  # 1 s
    args = ["diagnose", str(path), "--preset", "li2017", "--fs", "5120", "--speed", "700"]
    _one_line_error(runner.invoke(app, args), f"{path}: the record is 1 s long",
                    "needs at least 3 s", "--duration 4")  # fmt: skip


def test_a_baseline_too_short_is_refused_naming_it(saved, tmp_path):
    path = tmp_path / "short.csv"
    table = np.column_stack([np.arange(5120) / 5120, np.random.default_rng(2).normal(size=5120)])
    np.savetxt(path, table, delimiter=",", header="time_s,rot_acc:r", comments="")
    args = ["diagnose", str(saved["p1"]), "--baseline", str(path)]
    _one_line_error(runner.invoke(app, args), f"{path}: the record is 1 s long")


def test_what_simulate_and_sweep_write_by_default_can_be_diagnosed(simple_record, tmp_path):
    from epicycle.diagnosis import required_duration_s
    from epicycle.io import read_signal

    need, _ = required_duration_s(load(SIMPLE))
    assert read_signal(simple_record).duration_s >= need  # and it was diagnosed above
    result = runner.invoke(app, ["sweep", str(tmp_path / "set"), "--gearset", str(SIMPLE),
                                 "--speed", "1200", "--speed", "1800"])  # fmt: skip
    assert result.exit_code == 0, result.output
    slow = load(SIMPLE).with_operating(input_speed_rpm=1200)
    for record in sorted((tmp_path / "set").glob("*.h5")):
        assert read_signal(record).duration_s >= required_duration_s(slow)[0]
        diagnosed = runner.invoke(app, ["diagnose", str(record), "--json"])
        assert diagnosed.exit_code == 0, diagnosed.output


def test_simulate_says_when_its_record_is_too_short_to_diagnose():
    result = runner.invoke(app, ["simulate", "--duration", "0.02"], env={"COLUMNS": "300"})
    assert result.exit_code == 0, result.output
    assert "needs at least 3 s" in result.stdout and "--duration 4" in result.stdout


def test_a_diagnosis_error_names_the_file_not_record(tmp_path):
    path = tmp_path / "slow.npy"
    np.save(path, np.random.default_rng(3).normal(size=2000))  # 4 s at 500 Hz
    args = ["diagnose", str(path), "--preset", "li2017", "--fs", "500", "--speed", "700"]
    line = _one_line_error(runner.invoke(app, args), f"error: {path}: fs = 500 Hz is below")
    assert "record:" not in line


def test_a_baseline_that_names_its_channel_otherwise_is_read_with_baseline_channel(saved, tmp_path):
    # the same healthy record, its column named otherwise: not taken by the record's
    # channel name, refused naming --baseline-channel, and read with it
    renamed = tmp_path / "healthy_renamed.csv"
    lines = saved["healthy.csv"].read_text().splitlines(keepends=True)
    assert lines[0] == "time_s,rot_acc:r\n"
    renamed.write_text("time_s,ring_acc\n" + "".join(lines[1:]))
    args = ["diagnose", str(saved["p1"]), "--baseline", str(renamed)]
    _one_line_error(runner.invoke(app, args), f"baseline {renamed}: no column 'rot_acc:r'",
                    "(read with the record's channel 'rot_acc:r')",
                    "--baseline-channel")  # fmt: skip
    result = runner.invoke(app, [*args, "--baseline-channel", "ring_acc", "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["record"]["baseline"] and summary["member"] == "p1"
    baseline = summary["provenance"]["baseline"]
    assert (baseline["channel"], baseline["channel_source"]) == ("ring_acc", "--baseline-channel")
    alone = runner.invoke(app, ["diagnose", str(saved["p1"]), "--baseline-channel", "ring_acc"])
    _one_line_error(alone, "--baseline-channel needs a --baseline")
