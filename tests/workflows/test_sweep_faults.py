"""A sweep under faults: a worker killed, Ctrl-C, a resume. Each ends with every record
present, whole and identical bit for bit to those of an uninterrupted run in one process,
and the Zarr store and Parquet manifest complete."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pyarrow.parquet as pq
import pytest
import xarray as xr
from distributed import Client
from distributed.diagnostics.plugin import WorkerPlugin

from epicycle.io.records import read_signal
from epicycle.workflows import sweep
from epicycle.workflows.cluster import completed, local_cluster
from epicycle.workflows.dataset import MANIFEST_PARQUET, PARTIAL_STORE, STORE
from epicycle.workflows.sweep import (
    MANIFEST,
    SweepError,
    SweepInterruptedError,
    SweepSpec,
    batch_size,
    check_sweep,
    run_sweep,
)

#: Short records: the sweep's bookkeeping is under test, not the dynamics.
SHORT = {"duration_s": 0.1, "settle_s": 0.02}
#: 2 simulations, 4 records: the cheap tests' sweep.
SMALL = {"faults": ["healthy", "missing_tooth:p1_1"], "speeds_rpm": [700], "loads_nm": [200],
         "snr_db": [None, 10]}  # fmt: skip
#: 8 simulations, 16 records: enough that an interrupt after the first leaves work to do.
GRID = {"faults": ["healthy", "missing_tooth:p1_1"], "speeds_rpm": [500, 700, 900, 1100],
        "loads_nm": [200], "snr_db": [None, 10]}  # fmt: skip
CLI_GRID = ["--fault", "healthy", "--fault", "missing_tooth:p1_1", "--speed", "500",
            "--speed", "700", "--speed", "900", "--speed", "1100", "--load", "200",
            "--snr", "none", "--snr", "10", "--duration", "0.1", "--settle", "0.02"]  # fmt: skip
#: Seconds a sweep may take to stop after Ctrl-C, process exit included (measured: 2.2 s
#: at a load average of 11 on 2 cores without --zarr, 6.2 s with it at 16).
STOP_S = 15.0


def _manifest(directory: Path) -> list[dict]:
    with (directory / MANIFEST).open() as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def references(li2017, tmp_path_factory):
    """The directory of a sweep run in this process without a fault, with its store,
    made once per grid."""
    made: dict[str, Path] = {}

    def reference(grid: dict) -> Path:
        key = repr(grid)
        if key not in made:
            made[key] = tmp_path_factory.mktemp("reference")
            run_sweep(li2017, SweepSpec.checked(**grid, **SHORT), made[key], zarr=True)
        return made[key]

    return reference


@pytest.fixture
def reference(references) -> Path:
    return references(GRID)


def _assert_complete_dataset(directory: Path, reference: Path, assert_same_records) -> None:
    assert_same_records(directory, reference)
    assert _manifest(directory) == _manifest(reference)
    assert pq.read_table(directory / MANIFEST_PARQUET).equals(
        pq.read_table(reference / MANIFEST_PARQUET)
    )
    assert not (directory / PARTIAL_STORE).exists()
    store, expected = xr.open_zarr(directory / STORE), xr.open_zarr(reference / STORE)
    assert store.attrs["complete"] is True
    assert store.identical(expected)
    assert not list(directory.glob(".*partial*"))


def _command(*args: str) -> tuple[list[str], dict[str, str]]:
    """The ``epicycle`` command line, and an environment that runs this checkout's code."""
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2] / "src")}
    return [sys.executable, "-m", "epicycle", *args], env


def _epicycle(*args: str) -> subprocess.Popen:
    """``epicycle`` in its own process group, as a terminal runs it: a Ctrl-C there
    reaches the group, workers included."""
    command, env = _command(*args)
    return subprocess.Popen(command, env=env, text=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, start_new_session=True)  # fmt: skip


def _wait_for_a_record(process: subprocess.Popen, out: Path) -> None:
    deadline = time.monotonic() + 300
    while not list(out.glob("0*.h5")):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no record written"
        time.sleep(0.05)


class _DieOnFirstTask(WorkerPlugin):
    """Fault injection: the first worker to start a simulation exits at once (as if
    killed), once for the whole cluster (the marker file says it happened)."""

    def __init__(self, marker: str) -> None:
        self.marker = marker

    def transition(self, key, start, finish, **kwargs) -> None:
        if finish == "executing" and str(key).startswith("epicycle-sweep"):
            try:
                os.close(os.open(self.marker, os.O_CREAT | os.O_EXCL))
            except FileExistsError:
                return
            os._exit(1)


def test_a_worker_that_dies_has_its_simulation_run_on_another(li2017, tmp_path, references,
                                                              assert_same_records):  # fmt: skip
    spec = SweepSpec.checked(**SMALL, **SHORT)
    marker = tmp_path / "killed"
    with local_cluster(2) as cluster, Client(cluster, set_as_default=False) as client:
        client.register_plugin(_DieOnFirstTask(str(marker)))
        result = run_sweep(li2017, spec, tmp_path / "faulty", scheduler=cluster.scheduler_address)
    assert marker.exists(), "no worker died: the test tested nothing"
    assert (result.simulations, len(result.rows)) == (2, 4)
    assert_same_records(tmp_path / "faulty", references(SMALL))


def test_cases_whose_records_pass_a_tasks_bytes_go_in_smaller_batches_with_the_same_records(
    li2017, tmp_path, monkeypatch, references, assert_same_records
):
    spec = SweepSpec.checked(**SMALL, **SHORT)
    channels, cases, _ = check_sweep(li2017, spec, tmp_path)
    assert batch_size(li2017, spec, channels) >= len(cases)  # one task, unbounded
    monkeypatch.setattr(sweep, "BATCH_RECORD_BYTES", 1)  # less than one case's records
    tasks = []

    def recorded(function, batches, client, **settings):
        tasks.extend(len(batch) for batch in batches)
        return completed(function, batches, client, **settings)

    monkeypatch.setattr(sweep, "completed", recorded)
    result = run_sweep(li2017, spec, tmp_path, workers=2)
    assert tasks == [1, 1]
    assert result.simulations == 2
    assert_same_records(tmp_path, references(SMALL))


def test_an_interrupted_sweep_keeps_what_it_finished_and_its_resume_completes_it(
    li2017, tmp_path, references, assert_same_records
):
    spec = SweepSpec.checked(**SMALL, **SHORT)

    def interrupt_after_the_first(done: int, total: int) -> None:
        if done == 1:
            raise KeyboardInterrupt

    with pytest.raises(
        SweepInterruptedError, match=r"1 of 2 simulations finished; 2 records"
    ) as info:
        run_sweep(li2017, spec, tmp_path, zarr=True, progress=interrupt_after_the_first)
    assert [r["record"] for r in _manifest(tmp_path)] == [
        r["record"] for r in info.value.result.rows
    ]
    assert sorted(p.name for p in tmp_path.glob("*.h5")) == sorted(
        r["record"] for r in info.value.result.rows
    )
    # the store is there, marked incomplete, under a name that says so
    assert not (tmp_path / STORE).exists()
    partial = xr.open_zarr(tmp_path / PARTIAL_STORE, consolidated=False)
    assert partial.attrs["complete"] is False
    assert int(partial.written.sum()) == 2
    again = run_sweep(li2017, spec, tmp_path, zarr=True, resume=True)
    assert again.simulations == 1
    _assert_complete_dataset(tmp_path, references(SMALL), assert_same_records)


@pytest.mark.slow
def test_ctrl_c_stops_a_sweep_on_workers_within_seconds_and_resume_completes_it(
    tmp_path, reference, assert_same_records
):
    out = tmp_path / "dataset"
    sweep = _epicycle("sweep", str(out), *CLI_GRID, "--workers", "2", "--zarr")
    _wait_for_a_record(sweep, out)
    workers = psutil.Process(sweep.pid).children(recursive=True)
    os.killpg(sweep.pid, signal.SIGINT)  # as Ctrl-C in a terminal
    interrupted = time.monotonic()
    stdout, stderr = sweep.communicate(timeout=60)
    assert time.monotonic() - interrupted < STOP_S
    assert sweep.returncode == 130
    assert "sweep interrupted:" in stderr and "--resume to complete it" in stderr
    assert "Traceback" not in stderr + stdout
    _, alive = psutil.wait_procs(workers, timeout=STOP_S)
    assert not alive, "worker processes outlived the sweep"
    listed = [r["record"] for r in _manifest(out)]
    assert listed and sorted(listed) == sorted(p.name for p in out.glob("*.h5"))
    command, env = _command("sweep", str(out), *CLI_GRID, "--workers", "2", "--zarr", "--resume")
    resumed = subprocess.run(command, env=env, text=True, capture_output=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    _assert_complete_dataset(out, reference, assert_same_records)


@pytest.mark.slow
def test_a_worker_killed_during_a_cli_sweep_leaves_it_complete(tmp_path, reference,
                                                                assert_same_records):  # fmt: skip
    out = tmp_path / "dataset"
    sweep = _epicycle("sweep", str(out), *CLI_GRID, "--workers", "2", "--zarr")
    _wait_for_a_record(sweep, out)
    # the worker processes, forked or spawned (not multiprocessing's resource tracker)
    workers = [p for p in psutil.Process(sweep.pid).children(recursive=True)
               if "resource_tracker" not in " ".join(p.cmdline())]  # fmt: skip
    assert len(workers) == 2
    workers[0].kill()  # SIGKILL, as the kernel's out-of-memory killer does
    stdout, stderr = sweep.communicate(timeout=300)
    assert sweep.returncode == 0, stderr
    assert "Traceback" not in stderr + stdout
    _assert_complete_dataset(out, reference, assert_same_records)


@pytest.mark.slow
def test_records_are_the_same_bit_for_bit_on_any_number_of_workers(
    li2017, tmp_path, reference, assert_same_records
):
    result = run_sweep(li2017, SweepSpec.checked(**GRID, **SHORT), tmp_path, workers=2, zarr=True)
    assert result.simulations == 8
    _assert_complete_dataset(tmp_path, reference, assert_same_records)
    # and the store holds the records' very samples
    store = xr.open_zarr(tmp_path / STORE)
    for row in _manifest(tmp_path)[:3]:
        record = read_signal(tmp_path / row["record"])
        assert np.array_equal(store.signal.sel(record=row["record"]).values[0], record.x)


def test_a_simulation_that_fails_leaves_the_others_written_and_named(
    li2017, tmp_path, monkeypatch, references, assert_same_records
):
    spec = SweepSpec.checked(**SMALL, **SHORT)
    responses = sweep._responses

    def failing(batch, *settings):  # case 1 fails, alone or in a batch
        if any(case.index == 1 for case in batch):
            raise FloatingPointError("the step diverged")
        return responses(batch, *settings)

    monkeypatch.setattr(sweep, "_responses", failing)
    with pytest.raises(
        SweepError,
        match=r"1 of 2 simulations failed: case 0001 \(missing_tooth"
        r":p1_1, 700 r/min, 200 N·m\): FloatingPointError: the step diverged",
    ):
        run_sweep(li2017, spec, tmp_path)
    assert [r["record"][:4] for r in _manifest(tmp_path)] == ["0000", "0000"]
    monkeypatch.setattr(sweep, "_responses", responses)
    assert run_sweep(li2017, spec, tmp_path, resume=True).simulations == 1
    assert_same_records(tmp_path, references(SMALL))
