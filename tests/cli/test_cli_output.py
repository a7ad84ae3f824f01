"""What every command prints and writes: user text as written, output paths checked before
the work, write failures as one line, flags shown as flags, tables that fit 80 columns, and
no traceback for any bad argument."""

from __future__ import annotations

import errno
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from epicycle.cli import app

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
COMMANDS = ["info", "presets", "export-preset", "faults", "schema", "stiffness", "simulate",
            "modes", "diagnose", "demo", "sweep"]  # fmt: skip
runner = CliRunner()


def _refused(result) -> str:
    """A command refused as it should be: exit 2, no traceback; its output on one line."""
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit), result.exception
    assert "Traceback" not in result.output
    return " ".join(result.output.split())


# ----------------------------------------------------------------- user text as written


def test_an_error_quoting_a_file_name_keeps_its_brackets():
    said = _refused(runner.invoke(app, ["diagnose", "Time [s].csv", "--preset", "li2017"]))
    assert "error: Time [s].csv: no such file" in said


def test_a_path_with_a_closing_tag_is_printed_not_parsed():
    said = _refused(runner.invoke(app, ["info", "--gearset", "a[/x].toml"]))
    assert "a[/x].toml" in said


def test_an_emoji_code_and_bracketed_columns_are_listed_as_written(tmp_path):
    path = tmp_path / "run.csv"
    np.savetxt(path, np.random.default_rng(0).normal(size=(64, 3)), delimiter=",",
               header="time_s,acc [m/s^2],:100:", comments="")  # fmt: skip
    said = _refused(
        runner.invoke(app, ["diagnose", str(path), "--channel", "[bold]x", "--preset", "li2017"])
    )
    assert "'[bold]x'" in said and "'acc [m/s^2]'" in said and "':100:'" in said
    assert "💯" not in said


def test_a_fault_spec_is_quoted_as_written():
    said = _refused(runner.invoke(app, ["simulate", "--fault", "missing_tooth:[/x]:100:"]))
    assert "[/x]" in said and "💯" not in said


def test_table_cells_print_as_written(tmp_path):
    text = (EXAMPLES / "simple_planetary.toml").read_text()
    mine = tmp_path / "mine.toml"
    mine.write_text(text.replace('name = "simple_planetary"', 'name = "rig :100: [s]"', 1)
                    + '\n', encoding="utf-8")  # fmt: skip
    assert 'name = "rig :100: [s]"' in mine.read_text()
    result = runner.invoke(app, ["info", "--gearset", str(mine)])
    assert result.exit_code == 0, result.output
    assert "Gear set rig :100: [s]" in result.stdout and "💯" not in result.stdout


# ------------------------------------------------------------------------- CLI habits


@pytest.mark.parametrize("command", COMMANDS)
def test_help_shows_flags_as_flags(command):
    result = runner.invoke(app, [command, "--help"])
    assert result.exit_code == 0, result.output
    assert "<bool>" not in result.stdout
    assert "--help  " in result.stdout or "--help\n" in result.stdout


def test_help_shows_the_pairs_of_flags():
    result = runner.invoke(app, ["simulate", "--help"])
    assert "--states / --no-states" in result.stdout
    assert "--force  " in result.stdout


def test_the_top_level_help_describes_every_command_whole():
    result = runner.invoke(app, ["--help"], env={"COLUMNS": "80"}, terminal_width=80)
    assert result.exit_code == 0
    assert "from the description to the diagnosis" in " ".join(result.stdout.split())
    listed = result.stdout.split("Commands:")[1]
    for command in COMMANDS:
        assert f"  {command} " in listed
    assert "..." not in listed  # no summary cut short


def test_version():
    from epicycle._version import __version__

    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0 and result.stdout.strip() == f"epicycle {__version__}"


def test_info_fits_80_columns_with_every_cell_whole():
    result = runner.invoke(app, ["info"], env={"COLUMNS": "80"}, terminal_width=80)
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "…" not in result.stdout
    for cell in ("meshed_planet", "3 × p2s+p2r", "sun → ring", "p2s-p2r → r-p2r",
                 "planet_planet", "-5.6000", "1.57 / 1.78", "105.100"):  # fmt: skip
        assert any(cell in line for line in lines), cell


# --------------------------------------------------------- output paths before the work


def _never(*args, **kwargs):
    raise AssertionError("the work started before the output path was checked")


# command line for a target path; the function the work starts with (never to be reached)
FILE_OUTPUTS = {
    "simulate --out": (lambda p: ["simulate", "--duration", "0.05", "--out", str(p)], ".h5",
                       "epicycle.dynamics.integrate.simulate_to_file"),
    "simulate --plot": (lambda p: ["simulate", "--duration", "0.05", "--plot", str(p)], ".png",
                        "epicycle.dynamics.integrate.simulate"),
    "stiffness --out": (lambda p: ["stiffness", "--duration", "0.01", "--out", str(p)], ".csv",
                        "epicycle.stiffness.tvms.mesh_stiffness"),
    "modes --out": (lambda p: ["modes", "--out", str(p)], ".csv",
                    "epicycle.dynamics.modal.modes"),
    "export-preset": (lambda p: ["export-preset", "li2017", str(p)], ".toml", None),
}  # fmt: skip
DIRECTORY_OUTPUTS = {
    "sweep": (lambda p: ["sweep", str(p), "--duration", "0.05"],
              "epicycle.workflows.sweep.run_sweep"),
    "diagnose --report": (lambda p: ["diagnose", "missing.h5", "--report", str(p)], None),
    "demo --out": (lambda p: ["demo", "--out", str(p)], "epicycle.workflows.demo.run_demo"),
}  # fmt: skip


@pytest.fixture
def read_only_dir(tmp_path):
    """A directory no file can be created in: read-only for a user, a read-only bind mount
    for root (whom permissions do not stop)."""
    folder = tmp_path / "ro"
    folder.mkdir()
    if os.geteuid() != 0:
        folder.chmod(0o500)
        yield folder
        folder.chmod(0o700)
        return
    bound = subprocess.run(["mount", "--bind", "-o", "ro", folder, folder], capture_output=True)
    if bound.returncode != 0:
        pytest.skip("cannot make a read-only directory here (no bind mount)")
    try:
        yield folder
    finally:
        subprocess.run(["umount", folder], check=True)


def _blocked(monkeypatch, work: str | None) -> None:
    if work is not None:
        monkeypatch.setattr(work, _never)


@pytest.mark.parametrize("name", FILE_OUTPUTS)
def test_a_file_output_under_a_file_is_refused_before_the_work(name, tmp_path, monkeypatch):
    argv, suffix, work = FILE_OUTPUTS[name]
    _blocked(monkeypatch, work)
    blocker = tmp_path / "file.txt"
    blocker.write_text("a file")
    target = blocker / f"out{suffix}"
    said = _refused(runner.invoke(app, argv(target)))
    assert f"cannot write {target}: {blocker} is not a directory" in said


@pytest.mark.parametrize("name", FILE_OUTPUTS)
def test_a_file_output_in_a_missing_directory_is_refused(name, tmp_path, monkeypatch):
    argv, suffix, work = FILE_OUTPUTS[name]
    _blocked(monkeypatch, work)
    said = _refused(runner.invoke(app, argv(tmp_path / "missing" / f"out{suffix}")))
    assert f"the directory {tmp_path / 'missing'} does not exist" in said


@pytest.mark.parametrize("name", FILE_OUTPUTS)
def test_an_existing_file_needs_force(name, tmp_path, monkeypatch):
    argv, suffix, work = FILE_OUTPUTS[name]
    _blocked(monkeypatch, work)
    target = tmp_path / f"out{suffix}"
    target.write_text("mine")
    said = _refused(runner.invoke(app, argv(target)))
    assert f"{target} exists; pass --force to overwrite it" in said
    assert target.read_text() == "mine"


@pytest.mark.parametrize("name", FILE_OUTPUTS)
def test_a_file_output_in_a_read_only_directory_is_refused(name, read_only_dir, monkeypatch):
    argv, suffix, work = FILE_OUTPUTS[name]
    _blocked(monkeypatch, work)
    target = read_only_dir / f"out{suffix}"
    said = _refused(runner.invoke(app, argv(target)))
    assert f"cannot write {target}: no permission to write in {read_only_dir}" in said


@pytest.mark.parametrize("name", DIRECTORY_OUTPUTS)
def test_a_directory_output_under_a_file_is_refused_before_the_work(name, tmp_path, monkeypatch):
    argv, work = DIRECTORY_OUTPUTS[name]
    _blocked(monkeypatch, work)
    blocker = tmp_path / "file.txt"
    blocker.write_text("a file")
    said = _refused(runner.invoke(app, argv(blocker / "out")))
    assert f"{blocker} is not a directory" in said
    existing = _refused(runner.invoke(app, argv(blocker)))
    # said by epicycle, or by click for an argument declared a directory
    assert f"{blocker} exists and is not a directory" in existing or (
        f"'{blocker}' is a file" in existing
    )


@pytest.mark.parametrize("name", DIRECTORY_OUTPUTS)
def test_a_directory_output_in_a_read_only_directory_is_refused(name, read_only_dir, monkeypatch):
    argv, work = DIRECTORY_OUTPUTS[name]
    _blocked(monkeypatch, work)
    said = _refused(runner.invoke(app, argv(read_only_dir / "new")))
    assert f"cannot write {read_only_dir / 'new'}: {read_only_dir} takes no new files" in said


@pytest.mark.parametrize(
    ("code", "says"),
    [(errno.ENOSPC, "no space left on the device"), (errno.EROFS, "the file system is read-only"),
     (errno.EACCES, "permission denied")],
)  # fmt: skip
def test_a_failed_write_is_one_line(code, says, tmp_path, monkeypatch):
    def full(*args, **kwargs):
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(Path, "write_text", full)
    target = tmp_path / "mine.toml"
    said = _refused(runner.invoke(app, ["export-preset", "li2017", str(target)]))
    assert said == f"error: cannot write {target}: {says}"


# ------------------------------------------------------ a preset named where a file goes

GEARSET_COMMANDS = ["info", "faults", "stiffness", "simulate", "modes", "demo", "sweep"]


@pytest.mark.parametrize("command", GEARSET_COMMANDS)
def test_a_preset_given_as_a_file_is_refused_with_the_option_to_write(command, tmp_path):
    out = [str(tmp_path / "out")] if command == "sweep" else []
    said = _refused(runner.invoke(app, [command, *out, "--gearset", "li2017"]))
    assert "--gearset li2017: no such file" in said
    assert "use --preset li2017" in said


@pytest.mark.parametrize("command", [c for c in GEARSET_COMMANDS if c != "sweep"])
def test_a_preset_given_as_an_argument_is_refused_with_the_option_to_write(command):
    said = _refused(runner.invoke(app, [command, "li2017"]))
    assert "unexpected extra argument(s) (li2017)" in said
    assert "use --preset li2017" in said


def test_an_extra_argument_that_names_no_preset_is_refused_without_a_hint():
    said = _refused(runner.invoke(app, ["info", "nothing"]))
    assert "unexpected extra argument(s) (nothing)" in said
    assert "--preset" not in said.split("(nothing)")[1]


# ---------------------------------------------------------------- no traceback, ever

BAD_ARGUMENTS = [
    ["info", "--speed", "fast"],
    ["info", "--gearset", "missing.toml"],
    ["info", "--preset", "li2017", "--gearset", "x.toml"],
    ["presets", "extra"],
    ["export-preset", "nope", "out.toml"],
    ["faults", "--preset", "nope"],
    ["schema", "--out", "missing/schema.json"],
    ["schema", "--format", "yaml"],
    ["stiffness", "--duration", "-1"],
    ["stiffness", "--mesh", "x-y"],
    ["simulate", "--duration", "nan"],
    ["simulate", "--snr", "nan"],
    ["simulate", "--seed", "-1", "--snr", "0"],
    ["simulate", "--channel", "nope"],
    ["modes", "--preset", "nope"],
    ["diagnose", "missing.h5"],
    ["diagnose"],
    ["diagnose", "x.h5", "--pulses-per-rev", "0"],
    ["diagnose", "x.h5", "--speed", "nan"],
    ["demo", "--duration", "nan"],
    ["demo", "--seed", "-1"],
    ["sweep"],
    ["sweep", "out", "--repeats", "0"],
    ["sweep", "out", "--snr", "loud"],
]


@pytest.mark.parametrize("argv", BAD_ARGUMENTS, ids=" ".join)
def test_bad_arguments_exit_2_without_a_traceback(argv, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _refused(runner.invoke(app, argv))
    assert not (tmp_path / "out").exists() and not (tmp_path / "epicycle-demo").exists()


def test_every_command_is_tried_with_bad_arguments():
    assert {argv[0] for argv in BAD_ARGUMENTS} == set(COMMANDS)


@pytest.mark.filterwarnings("always::epicycle.dynamics.sensors.AliasingWarning")
def test_a_warning_is_shown_as_one_line_without_pythons_source_line(tmp_path):
    # the planet-pass path at 5120 Hz folds li2017's modes into the band: said, as a line
    args = ["simulate", "--duration", "0.02", "--channel", "housing_acc:90:pass",
            "--out", str(tmp_path / "p1.csv")]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    said = [line for line in result.stderr.splitlines() if "fold into the band" in line]
    assert said and all(line.startswith("warning: the planet-pass path uses") for line in said)
    assert "AliasingWarning" not in result.stderr and ".py:" not in result.stderr
    assert "return housing_acceleration" not in result.stderr
