"""Simulated datasets: the grid, the labelled records and the manifest of a sweep."""

from __future__ import annotations

import csv

import numpy as np
import pytest
from typer.testing import CliRunner

from epicycle.cli import app
from epicycle.dynamics.batch import BatchCase, simulate_batch
from epicycle.dynamics.integrate import simulate
from epicycle.gearset.faults import parse_fault
from epicycle.io.records import read_signal
from epicycle.workflows import cluster
from epicycle.workflows.cluster import ClusterError
from epicycle.workflows.sweep import (
    BATCH,
    BATCH_RECORD_BYTES,
    BATCH_RESPONSE_BYTES,
    MANIFEST,
    SweepError,
    SweepSpec,
    batch_size,
    check_sweep,
    fault_groups,
    fault_labels,
    run_sweep,
    sweep_batches,
    sweep_cases,
)

#: Short records: the sweep's bookkeeping is under test, not the dynamics.
SHORT = {"duration_s": 0.1, "settle_s": 0.02}


def _manifest(directory):
    with (directory / MANIFEST).open() as handle:
        return list(csv.DictReader(handle))


def test_each_fault_and_operating_point_is_one_simulation_with_its_noise_variants():
    spec = SweepSpec.checked(faults=["healthy", "missing_tooth:p1_1"], speeds_rpm=[400, 700],
                             loads_nm=[200], snr_db=[None, 10], repeats=2, **SHORT)  # fmt: skip
    cases = sweep_cases(spec)
    assert [(c.fault, c.speed_rpm) for c in cases] == [
        (None, 400), (None, 700), ("missing_tooth:p1_1", 400), ("missing_tooth:p1_1", 700),
    ]  # fmt: skip
    # noise-free once, then two seeds of 10 dB
    assert cases[0].noise == ((None, 0), (10, 0), (10, 1))
    names = [n for c in cases for n in c.record_names]
    assert len(names) == len(set(names)) == 12
    assert names[3] == "0001_healthy_700rpm_200Nm_clean_s0.h5"
    assert names[-1] == "0003_missing_tooth-p1_1_700rpm_200Nm_snr10_s1.h5"


def test_a_tasks_records_and_responses_stay_under_their_bounds_in_bytes(li2017):
    from epicycle.dynamics.assembly import GearSetModel

    channels = ["rot_acc:r"]
    # 20 s at 5120 Hz: 102400 samples, a time and a channel of 8 bytes each, per record
    record = 102400 * 8 * 2
    short = SweepSpec.checked(speeds_rpm=[700], loads_nm=[200], snr_db=[None, 0], duration_s=20)
    assert batch_size(li2017, short, channels) == BATCH
    # 1 + 4 × 4 noisy records a case: the records are the bound
    noisy = short.model_copy(update={"snr_db": [None, 0, 5, 10, 20], "repeats": 4})
    size = batch_size(li2017, noisy, channels)
    assert size * 17 * record <= BATCH_RECORD_BYTES < (size + 1) * 17 * record
    # 60 s: the responses are (displacement, velocity and acceleration of every DOF and
    # each mesh's force, 8 bytes each, per sample of the settling and the record)
    model = GearSetModel(li2017)
    long = short.model_copy(update={"duration_s": 60})
    size = batch_size(li2017, long, channels)
    states = round(60.05 * 5120) * 8 * (3 * model.n_dof + model.mesh_gradients.shape[0])
    assert size * states <= BATCH_RESPONSE_BYTES < (size + 1) * states
    # a case alone over either bound
    assert batch_size(li2017, short.model_copy(update={"duration_s": 600}), channels) == 1


def test_each_batch_holds_cases_that_step_together(li2017):
    # a missing tooth on p2r_1 lowers its mesh's peak stiffness, and so the scheme's K̂: a
    # batch mixing it with the others would be stepped as two, each padded to eight cases
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.dynamics.newmark import lockstep_key
    from epicycle.dynamics.stepping import choose_step

    spec = SweepSpec.checked(faults=["healthy", "missing_tooth:p1_1", "missing_tooth:p2r_1"],
                             speeds_rpm=[500, 700], loads_nm=[200], **SHORT)  # fmt: skip

    def key(case):
        at = li2017.with_operating(input_speed_rpm=case.speed_rpm, load_torque_nm=case.load_nm)
        model = GearSetModel(at, [] if case.fault is None else [parse_fault(case.fault, at)])
        return lockstep_key(model, choose_step(model, spec.fs_hz, None, "fox-goodwin"))

    batches = sweep_batches(sweep_cases(spec), BATCH, fault_groups(li2017, spec))
    assert sorted(len(batch) for batch in batches) == [2, 4]
    assert all(len({key(case) for case in batch}) == 1 for batch in batches)


def test_labels_name_the_damaged_member_and_its_stage(li2017):
    def labels(spec):
        return fault_labels(parse_fault(spec, li2017), li2017)

    assert labels("missing_tooth:p1_3") == ("p1", "1")
    assert labels("missing_tooth:p2r_2") == ("p2r", "2")
    assert labels("missing_tooth:s2") == ("s2", "2")
    assert labels("missing_tooth:r:stage=1") == ("r", "1")
    assert fault_labels(None, li2017) == ("none", "none")


@pytest.mark.slow
def test_a_sweep_writes_labelled_records_that_are_the_simulations(li2017, tmp_path):
    spec = SweepSpec.checked(faults=["healthy", "missing_tooth:p2r_1"], speeds_rpm=[700],
                             loads_nm=[150], snr_db=[None, 20], **SHORT)  # fmt: skip
    seen = []
    result = run_sweep(li2017, spec, tmp_path, progress=lambda done, total: seen.append(done))
    assert (result.simulations, len(result.rows), seen) == (2, 4, [1, 2])
    rows = _manifest(tmp_path)
    assert [(r["fault"], r["member"], r["stage"], r["snr_db"]) for r in rows] == [
        ("healthy", "none", "none", ""), ("healthy", "none", "none", "20.0"),
        ("missing_tooth:p2r_1", "p2r", "2", ""), ("missing_tooth:p2r_1", "p2r", "2", "20.0"),
    ]  # fmt: skip
    assert all(r["speed_rpm"] == "700.0" and r["load_nm"] == "150.0" for r in rows)
    # the noisy damaged record is that point simulated in a batch, with seed 0 (a case's
    # response is the same in any batch), which is the direct simulation to the batch's
    # tolerance (tests/dynamics/test_batch.py)
    at = li2017.with_operating(input_speed_rpm=700, load_torque_nm=150)
    faults = [parse_fault("missing_tooth:p2r_1", at)]
    [batched] = simulate_batch([BatchCase(at, faults)], 0.1, settle_s=0.02)
    expected = batched.with_noise(20.0, 0).channel("rot_acc:r")
    record = read_signal(tmp_path / rows[3]["record"])
    assert (record.fs_hz, record.channel) == (5120.0, "rot_acc:r")
    np.testing.assert_allclose(record.x, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
    direct = simulate(at, 0.1, settle_s=0.02, faults=faults).with_noise(20.0, 0)
    difference = record.x - direct.channel("rot_acc:r")
    assert np.sqrt(np.mean(difference**2)) <= 2e-5 * np.sqrt(np.mean(record.x**2))


@pytest.mark.slow
def test_a_resumed_sweep_runs_only_the_simulations_whose_records_are_missing(li2017, tmp_path):
    spec = SweepSpec.checked(faults=["healthy", "missing_tooth:p1_1"], speeds_rpm=[700],
                             loads_nm=[200], snr_db=[None, 10], **SHORT)  # fmt: skip
    first = run_sweep(li2017, spec, tmp_path)
    damaged = [tmp_path / r["record"] for r in first.rows if r["member"] == "p1"]
    kept = tmp_path / first.rows[0]["record"]
    written = kept.stat().st_mtime_ns
    damaged[1].unlink()  # as if the run had stopped while writing that case
    again = run_sweep(li2017, spec, tmp_path, resume=True)
    assert again.simulations == 1
    assert kept.stat().st_mtime_ns == written
    assert all(p.exists() for p in damaged)
    assert again.rows == first.rows
    assert [r["record"] for r in _manifest(tmp_path)] == [r["record"] for r in first.rows]
    assert not list(tmp_path.glob(".*partial*"))
    with pytest.raises(SweepError, match=r"either force \(overwrite\) or resume"):
        run_sweep(li2017, spec, tmp_path, force=True, resume=True)
    # records of other settings are not taken for this sweep's
    longer = spec.model_copy(update={"duration_s": 0.2})
    with pytest.raises(SweepError, match=r"set up otherwise \(duration_s: 0.1 then, 0.2 now\)"):
        run_sweep(li2017, longer, tmp_path, resume=True)
    faster = li2017.with_operating(input_speed_rpm=900)
    with pytest.raises(SweepError, match="another gear-set description"):
        run_sweep(faster, spec, tmp_path, resume=True)
    (tmp_path / "sweep.json").unlink()
    with pytest.raises(SweepError, match=r"sweep\.json is missing or unreadable"):
        run_sweep(li2017, spec, tmp_path, resume=True)


@pytest.mark.slow
def test_an_existing_dataset_is_kept_unless_overwriting_is_asked(li2017, tmp_path):
    spec = SweepSpec.checked(speeds_rpm=[700], loads_nm=[200], **SHORT)
    run_sweep(li2017, spec, tmp_path)
    written = (tmp_path / MANIFEST).stat().st_mtime_ns
    with pytest.raises(SweepError, match=r"already holds manifest\.csv, sweep\.json, 0000_healthy"):
        run_sweep(li2017, spec, tmp_path)
    assert (tmp_path / MANIFEST).stat().st_mtime_ns == written
    run_sweep(li2017, spec, tmp_path, force=True)
    assert len(_manifest(tmp_path)) == 1


def test_a_resume_with_a_narrower_grid_says_how_the_grid_differs(li2017, tmp_path):
    # the records left by a sweep over two speeds are this sweep's own, of a grid since
    # narrowed: the refusal says the grid differs, how, and what to do; a setting left to
    # its default is said so
    import json

    from epicycle.workflows.sweep import SPEC_FILE, _provenance

    wider = SweepSpec.checked(speeds_rpm=[700, 800], loads_nm=[200], **SHORT)
    for case in sweep_cases(wider):
        (tmp_path / case.record_names[0]).write_bytes(b"")
    (tmp_path / SPEC_FILE).write_text(json.dumps(_provenance(li2017, wider)))
    narrower = wider.model_copy(update={"speeds_rpm": [700.0], "channels": ["rot_acc:r"]})
    with pytest.raises(SweepError) as refused:
        check_sweep(li2017, narrower, tmp_path, resume=True)
    message = str(refused.value)
    assert "its records are of this gear set but of a sweep set up otherwise" in message
    assert "channels: the default then, ['rot_acc:r'] now" in message
    assert "speeds_rpm: [700.0, 800.0] then, [700.0] now" in message
    assert f"resume with the settings of its {SPEC_FILE}" in message
    assert "another sweep" not in message


@pytest.mark.parametrize("keep", [{}, {"force": True}])
def test_records_of_another_grid_are_refused_as_they_would_not_be_in_the_manifest(
    li2017, tmp_path, keep
):
    earlier = sweep_cases(SweepSpec.checked(speeds_rpm=[700], loads_nm=[200], **SHORT))
    (tmp_path / earlier[0].record_names[0]).write_bytes(b"")
    (tmp_path / "notes.h5").write_bytes(b"")  # not a sweep's record: none of its business
    spec = SweepSpec.checked(speeds_rpm=[800], loads_nm=[200], **SHORT)
    says = r"1 record\(s\) of another sweep .* \(0000_healthy_700rpm_200Nm_clean_s0\.h5\)"
    with pytest.raises(SweepError, match=says):
        check_sweep(li2017, spec, tmp_path, **keep)
    (tmp_path / earlier[0].record_names[0]).unlink()
    check_sweep(li2017, spec, tmp_path, **keep)


@pytest.mark.parametrize("keep", [{"resume": True}, {"force": True}])
def test_a_zarr_sweep_is_resumed_or_overwritten_only_with_its_store(li2017, tmp_path, keep):
    spec = SweepSpec.checked(speeds_rpm=[700], loads_nm=[200], **SHORT)
    (tmp_path / MANIFEST).write_text("record\n")
    (tmp_path / "manifest.parquet").write_bytes(b"")
    (tmp_path / "dataset.zarr.partial").mkdir()
    with pytest.raises(SweepError, match=r"holds dataset\.zarr\.partial, manifest\.parquet of a "
                       r"sweep run with zarr.*out of step"):  # fmt: skip
        check_sweep(li2017, spec, tmp_path, **keep)
    if "force" in keep:
        check_sweep(li2017, spec, tmp_path, zarr=True, **keep)


@pytest.mark.parametrize(
    ("fields", "says"),
    [
        ({"faults": ["missing_tooth:p9_1"]}, "faults: fault 'missing_tooth:p9_1': no gear"),
        ({"faults": ["healthy", None]}, "faults: faults has repeated entries"),
        ({"speeds_rpm": [700, 700]}, "speeds_rpm: speeds_rpm has repeated values"),
        ({"speeds_rpm": [0]}, "speeds_rpm: input speeds must be non-zero"),
        ({"loads_nm": [-1]}, "loads_nm: load torques must be 0 N·m or more"),
        ({"snr_db": [float("nan")]}, "snr_db: snr_db must be finite numbers"),
        ({"repeats": 3}, "repeats: more than one repetition needs measurement noise"),
        ({"duration_s": 0}, "duration_s: Input should be greater than 0"),
        ({"fs_hz": 300.0}, "cannot show the mesh frequency"),
        ({"channels": ["nope"]}, "channels: unknown channel 'nope'"),
        ({"colour": "red"}, "colour: Extra inputs are not permitted"),
    ],
)
def test_bad_sweeps_are_refused_before_anything_is_written(li2017, tmp_path, fields, says):
    out = tmp_path / "dataset"
    with pytest.raises(SweepError, match=says):
        spec = SweepSpec.checked(**{"speeds_rpm": [700], "loads_nm": [200], **SHORT, **fields})
        run_sweep(li2017, spec, out)
    assert not out.exists()


@pytest.mark.parametrize(
    ("where", "says"),
    [
        ({"workers": 0}, "workers must be a whole number of processes ≥ 1, got 0"),
        ({"workers": 2, "scheduler": "tcp://127.0.0.1:8786"}, "either workers .* or scheduler"),
        ({"scheduler": " "}, "scheduler must be a scheduler's address, got ' '"),
        ({"scheduler": "nonsense"}, r"scheduler: 'nonsense' is not a Dask .* \(missing port"),
        ({"scheduler": "http://127.0.0.1:8786"}, r"\(unknown address scheme 'http'"),
    ],
)
def test_a_bad_worker_count_or_scheduler_is_refused(li2017, tmp_path, where, says):
    spec = SweepSpec.checked(speeds_rpm=[700], loads_nm=[200], **SHORT)
    with pytest.raises(SweepError, match=says):
        run_sweep(li2017, spec, tmp_path / "d", **where)
    assert not (tmp_path / "d").exists()


runner = CliRunner()


@pytest.mark.slow
def test_the_sweep_command_writes_the_dataset_and_refuses_bad_input(tmp_path):
    out = tmp_path / "dataset"
    args = ["sweep", str(out), "--fault", "healthy", "--fault", "missing_tooth:p2s_1",
            "--speed", "500", "--snr", "none", "--snr", "5", "--duration", "0.1",
            "--settle", "0.02"]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "4 (2 simulations run)" in result.output
    assert [r["member"] for r in _manifest(out)] == ["none", "none", "p2s", "p2s"]
    again = runner.invoke(app, args)
    assert again.exit_code == 2
    assert "already holds manifest.csv" in again.output.replace("\n", "")
    bad = runner.invoke(app, ["sweep", str(tmp_path / "x"), "--snr", "loud"])
    assert bad.exit_code == 2
    assert "--snr must be a number of dB or 'none', got 'loud'" in bad.output


def test_a_scheduler_that_cannot_be_reached_is_named_before_anything_is_written(
    li2017, tmp_path, monkeypatch
):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 0.5)  # nothing listens on port 9
    spec = SweepSpec.checked(speeds_rpm=[700], loads_nm=[200], **SHORT)
    with pytest.raises(ClusterError, match=r"cannot reach the Dask scheduler at tcp://127"):
        run_sweep(li2017, spec, tmp_path / "d", scheduler="tcp://127.0.0.1:9")
    assert not (tmp_path / "d").exists()


def test_the_sweep_command_warns_before_it_runs_when_its_records_are_too_short(tmp_path):
    # li2017 at 700 r/min needs about 3 s for epicycle diagnose (4 s with the margin)
    args = ["sweep", str(tmp_path / "d"), "--fault", "healthy", "--speed", "700",
            "--duration", "0.02", "--settle", "0.01"]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    said = " ".join(result.stderr.split())
    assert "warning: none of the records can be diagnosed: they are 0.02 s long" in said
    assert "at the slowest speed, 700 r/min; --duration 4" in said
    assert len(_manifest(tmp_path / "d")) == 1  # a warning: the sweep ran


def test_the_warning_names_the_speeds_too_slow_for_the_records_length(li2017, capsys):
    from epicycle.cli.sweep import _warn_if_undiagnosable
    from epicycle.workflows.sweep import undiagnosable_speeds

    spec = SweepSpec.checked(speeds_rpm=[350, 700], loads_nm=[200], duration_s=4.0)
    _warn_if_undiagnosable(li2017, spec, undiagnosable_speeds(li2017, spec))
    said = " ".join(capsys.readouterr().err.split())
    assert said.startswith("warning: the records at 350 r/min cannot be diagnosed: they are 4 s")
    assert "at the slowest speed, 350 r/min; --duration 8" in said
