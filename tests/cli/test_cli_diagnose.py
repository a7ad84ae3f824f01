"""``epicycle diagnose`` and ``epicycle demo``: the paper's method from the command line."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from typer.testing import CliRunner

from epicycle.cli import app

runner = CliRunner()


def test_diagnose_json_names_the_planet_and_its_evidence(saved):
    # the speed and fs come from the simulator's file
    result = runner.invoke(app, ["diagnose", str(saved["p1"]), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert (data["verdict"], data["stage"], data["member"]) == ("damaged", "1", "p1")
    assert data["impulse_interval_s"] == pytest.approx(0.0595, abs=1.5e-3)
    assert data["envelope_peaks_hz"][0] == pytest.approx(8.0, abs=0.3)
    assert {"level", "fc_hz", "bw_hz", "kmax"} <= set(data["kurtogram"])
    # li2017's 700 r/min, stored in rad/s and converted back, is shown as 700, not
    # 699.9999999999999
    assert data["speed_rpm"] == data["provenance"]["speed_rpm"] == 700.0


def test_diagnose_against_a_baseline_with_a_report(saved, tmp_path):
    args = ["diagnose", str(saved["p1.csv"]), "--preset", "li2017", "--speed", "700",
            "--channel", "rot_acc:r",
            "--baseline", str(saved["healthy.csv"]), "--report", str(tmp_path / "r")]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "DAMAGED: P1 (STAGE 1)" in result.stdout
    assert re.search(r"(dB above|absent from) the\s+│?\s*baseline", result.stdout)
    assert (tmp_path / "r" / "index.html").exists()
    again = runner.invoke(app, args)
    assert again.exit_code == 2 and "pass --force" in again.output


@pytest.mark.parametrize(
    ("record", "extra", "says"),
    [
        ("p1", ["--speed", "0"], "--speed must be a non-zero"),
        ("p1", ["--channel", "acc:nothing"], "acc:nothing"),
        # the CSV does not state its speed (the HDF5 file would refuse 100 for its 700)
        ("p1.csv", ["--preset", "li2017", "--speed", "100"], "needs at least 21 s"),
    ],
)
def test_diagnose_refuses_what_it_cannot_do(saved, record, extra, says):
    result = runner.invoke(app, ["diagnose", str(saved[record]), *extra])
    assert result.exit_code == 2
    assert says in result.output.replace("\n", " ")


def test_a_grc750_record_too_short_to_part_the_sun_from_a_planet_bearing_is_diagnosed(tmp_path):
    # 25 s: the sun's 5.209 Hz and the planet bearing's 2 x BSF, 5.232 Hz, need 87.4 s
    from epicycle.gearset import load_preset

    from builders import struck_record

    path = tmp_path / "grc750.npy"
    np.save(path, struck_record(load_preset("grc750"), "s", 25.0, 6400.0))
    args = ["diagnose", str(path), "--fs", "6400", "--preset", "grc750", "--speed", "22.1"]
    result = runner.invoke(app, [*args, "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert (data["verdict"], data["stage"], data["member"]) == ("damaged", "1", None)
    assert any("87.4 s would" in f["statement"] for f in data["findings"])


def test_a_plain_array_needs_fs_and_speed(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, np.random.default_rng(0).normal(size=40_000))
    li2017 = ["--preset", "li2017"]
    no_fs = runner.invoke(app, ["diagnose", str(path), *li2017, "--speed", "700"])
    assert no_fs.exit_code == 2 and "--fs" in no_fs.output
    no_speed = runner.invoke(app, ["diagnose", str(path), *li2017, "--fs", "5120"])
    assert no_speed.exit_code == 2 and "--speed" in no_speed.output
    noise = runner.invoke(
        app, ["diagnose", str(path), *li2017, "--fs", "5120", "--speed", "700", "--json"]
    )
    assert noise.exit_code == 0, noise.output
    assert json.loads(noise.stdout)["verdict"] == "healthy"


@pytest.mark.slow
def test_demo_simulates_and_diagnoses_the_papers_four_cases(tmp_path):
    result = runner.invoke(app, ["demo", "--out", str(tmp_path / "demo"), "--snr", "0"])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "demo" / "summary.json").read_text())
    assert set(summary["cases"]) == {"healthy", "p1", "p2s", "p2r"}
    assert all(case["correct"] for case in summary["cases"].values())
    for case in summary["cases"]:
        assert (tmp_path / "demo" / case / "index.html").exists()
    # each report names its record, the baseline and the gear set (issue 11, item 3)
    for case in ("p1", "p2s", "p2r"):
        page = (tmp_path / "demo" / case / "index.html").read_text(encoding="utf-8")
        table = re.search(r'<table id="provenance">(.*?)</table>', page, re.S).group(1)
        assert f"{tmp_path / 'demo' / case}.h5, channel rot_acc:r" in table
        assert f"{tmp_path / 'demo' / 'healthy'}.h5, channel rot_acc:r" in table
        assert "li2017 (sha256 " in table and "epicycle" in table
    healthy = (tmp_path / "demo" / "healthy" / "index.html").read_text(encoding="utf-8")
    assert "<th>baseline</th><td>none</td>" in healthy
    assert not list((tmp_path / "demo").rglob("*.partial*"))  # every file renamed whole
    again = runner.invoke(app, ["demo", "--out", str(tmp_path / "demo")])
    assert again.exit_code == 2 and "--force" in again.output


@pytest.mark.slow
def test_diagnose_order_tracks_with_a_tacho_column(li2017, tmp_path):
    # a p2r fault under a 3 % speed fluctuation, the input shaft's once-per-rev tacho
    # beside the signal in one CSV
    import math

    from epicycle.dynamics.integrate import simulate
    from epicycle.gearset.faults import parse_fault

    eps, f = 0.03, 0.5
    response = simulate(li2017, 4.0, faults=[parse_fault("missing_tooth:p2r_1", li2017)],
                        speed_ripple=(eps, f)).with_noise(0.0, 2)  # fmt: skip
    t = response.time_origin_s + response.time_s
    revs = li2017.kinematics.members["s2"].speed_hz * (
        t + eps / (2 * math.pi * f) * (1 - np.cos(2 * math.pi * f * t))
    )
    table = np.column_stack([response.time_s, response.channel("rot_acc:r"), np.mod(revs, 1) < 0.5])
    path = tmp_path / "run.csv"
    np.savetxt(path, table, delimiter=",", header="time_s,acc,tacho", comments="")
    args = ["diagnose", str(path), "--preset", "li2017", "--speed", "700", "--channel", "acc",
            "--json"]  # fmt: skip
    tracked = runner.invoke(app, [*args, "--tacho", "tacho"])
    assert tracked.exit_code == 0, tracked.output
    data = json.loads(tracked.stdout)
    assert (data["stage"], data["member"]) == ("2", "p2r")
    assert data["findings"][0]["step"] == "order tracking"


def test_a_tacho_far_from_the_speed_given_is_refused_naming_both_and_the_pulse_count(tmp_path):
    # a once-per-revolution tacho at 700 r/min read as two pulses a revolution gives 350
    # r/min: diagnosed at that, every fault frequency would be halved
    t = np.arange(4 * 5120) / 5120
    table = np.column_stack([t, np.random.default_rng(3).normal(size=t.size),
                             np.mod(t * 700 / 60, 1) < 0.5])  # fmt: skip
    path = tmp_path / "run.csv"
    np.savetxt(path, table, delimiter=",", header="time_s,acc,tacho", comments="")
    args = ["diagnose", str(path), "--preset", "li2017", "--speed", "700", "--channel", "acc",
            "--tacho", "tacho", "--pulses-per-rev", "2"]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    message = " ".join(result.output.split())
    assert "tacho channel 'tacho' at 2 pulse(s) per revolution gives a mean speed of 350" in (
        message
    )
    assert "the speed is 700 r/min (--speed); check --pulses-per-rev" in message
    assert "--tacho-threshold" not in message  # too few pulses: not noise


def test_a_noisy_tacho_is_refused_suggesting_its_edge_and_read_with_the_edge_set(tmp_path):
    # 5 V pulses at 700 r/min under noise of 1 V RMS: at the middle of the range (about
    # 2.5 V) with a tenth of it as hysteresis, the noise crosses several times a
    # revolution; an edge at 4 V re-armed at 0.5 V is crossed by the pulses only
    t = np.arange(4 * 5120) / 5120
    rng = np.random.default_rng(5)
    tacho = 5.0 * (np.mod(t * 700 / 60, 1) < 0.05) + rng.normal(size=t.size)
    table = np.column_stack([t, rng.normal(size=t.size), tacho])
    path = tmp_path / "run.csv"
    np.savetxt(path, table, delimiter=",", header="time_s,acc,tacho", comments="")
    args = ["diagnose", str(path), "--preset", "li2017", "--speed", "700", "--channel", "acc",
            "--tacho", "tacho"]  # fmt: skip
    refused = runner.invoke(app, args)
    assert refused.exit_code == 2, refused.output
    message = " ".join(refused.output.split())
    assert "a noisy tacho counts extra pulses: set the edge with --tacho-threshold" in message
    assert "and --tacho-hysteresis" in message
    edge = ["--tacho-threshold", "4", "--tacho-hysteresis", "3.5", "--json"]
    result = runner.invoke(app, [*args, *edge])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["speed_rpm"] == pytest.approx(700.0, rel=1e-3)
    assert summary["speed_source"].startswith("mean over the tacho")
    tacho = summary["provenance"]["tacho"]
    assert (tacho["threshold"], tacho["hysteresis"]) == (4.0, 3.5)


def test_demo_refuses_a_record_too_short_before_simulating(tmp_path):
    result = runner.invoke(app, ["demo", "--out", str(tmp_path / "d"), "--duration", "1"])
    assert result.exit_code == 2
    assert "too short to diagnose: at least 3 s" in result.output.replace("\n", " ")
    assert not (tmp_path / "d").exists()  # nothing simulated, nothing written


def test_an_unwritable_report_directory_is_an_error_not_a_traceback(saved, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    result = runner.invoke(app, ["diagnose", str(saved["p1"]), "--report", str(blocker / "r")])
    assert result.exit_code == 2
    assert f"--report: cannot write {blocker / 'r'}: {blocker} is not a directory" in result.output


def test_demo_refuses_a_bad_noise_level(tmp_path):
    result = runner.invoke(app, ["demo", "--out", str(tmp_path / "d"), "--snr", "nan"])
    assert result.exit_code == 2
    assert "noise_snr_db must be a finite number" in result.output
