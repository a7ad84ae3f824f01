"""A record simulated straight into its file: the same numbers as in memory, in memory that
does not grow with the record, and nothing under the file's name unless it is whole."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from threadpoolctl import ThreadpoolController, threadpool_limits

import epicycle.dynamics.integrate as integrate
from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationArgumentError
from epicycle.dynamics.integrate import estimate_run, simulate, simulate_to_file
from epicycle.dynamics.response import Response
from epicycle.dynamics.sensors import median_of_blocks
from epicycle.gearset.faults import parse_fault
from epicycle.io.files import OutputFileError
from epicycle.io.records import read_signal
from epicycle.optional import load_h5py

# one channel of each kind: a DOF's acceleration, the housing (a sum over bodies and the
# carrier's angle), a bearing force (displacement and velocity), a mesh force, a
# displacement
CHANNELS = ["rot_acc:r", "housing_acc", "bearing_force:r.x", "mesh_force:s1-p1_1", "disp:c.theta"]


@pytest.fixture(scope="module")
def faulty(li2017):
    return GearSetModel(li2017, [parse_fault("missing_tooth:p1_1", li2017)])


def _datasets(path):
    h5py = load_h5py("tests")
    found = {}

    def keep(name, item):
        if isinstance(item, h5py.Dataset):
            found[name] = item[()]

    with h5py.File(path, "r") as f:
        f.visititems(keep)
        attrs = {key: str(value) for key, value in f.attrs.items()}
    return found, attrs


@pytest.mark.parametrize("noise_snr_db", [None, 5.0])
def test_a_streamed_file_holds_the_numbers_of_the_record_saved_from_memory(
    li2017, faulty, tmp_path, noise_snr_db
):
    # Chunks of 13 ms (66 samples, not a divisor of the 20 ms settling time) against the
    # whole record saved at once: every dataset equal bit for bit, the noise included
    # (scaled from the channel's power over the whole record, then added in a second pass).
    kw = {"model": faulty, "settle_s": 0.02, "chunk_s": 0.013, "noise_snr_db": noise_snr_db,
          "seed": 3}  # fmt: skip
    saved = simulate(li2017, 0.2, **kw).save(tmp_path / "memory.h5", CHANNELS)
    summary = simulate_to_file(tmp_path / "streamed.h5", li2017, 0.2, channels=CHANNELS, **kw)
    memory, memory_attrs = _datasets(saved)
    streamed, streamed_attrs = _datasets(summary.path)
    assert sorted(memory) == sorted(streamed)
    assert len(memory) == 7 + len(CHANNELS)  # time, four states, two label lists
    for name, values in memory.items():
        assert np.array_equal(values, streamed[name]), name
    # the same attributes, but for the solver's timings
    assert {k for k, v in memory_attrs.items() if streamed_attrs.get(k) != v} == {"solver"}
    assert summary.samples == 1024 and summary.solver["substeps"] == 11
    x = memory["channels/rot_acc:r"]
    assert summary.channels["rot_acc:r"] == pytest.approx((np.sqrt(np.mean(x**2)), abs(x).max()))


def test_a_streamed_file_is_read_back_by_the_readers_of_saved_responses(li2017, faulty, tmp_path):
    path = tmp_path / "record.h5"
    simulate_to_file(path, li2017, 0.05, model=faulty, channels=["rot_acc:r", "housing_acc"])
    loaded = Response.load(path)
    again = simulate(li2017, 0.05, model=faulty)
    assert loaded.faults == faulty.faults and loaded.fs_hz == 5120.0
    assert np.array_equal(loaded.acceleration, again.acceleration)
    assert np.array_equal(loaded.channel("housing_acc"), again.channel("housing_acc"))
    record = read_signal(path)  # the default channel
    assert record.fs_hz == 5120.0 and np.array_equal(record.x, again.channel("rot_acc:r"))


def test_without_states_the_file_holds_the_channels_only(li2017, faulty, tmp_path):
    path = tmp_path / "channels.h5"
    simulate_to_file(path, li2017, 0.05, model=faulty, states=False)
    found, _ = _datasets(path)
    assert sorted(found) == ["channels/rot_acc:r", "time_s"]
    with pytest.raises(ValueError, match="saved without its states"):
        Response.load(path)


def test_the_memory_of_a_streamed_run_does_not_grow_with_its_length(li2017, faulty, tmp_path):
    # The estimate: a window of one chunk whatever the record's length, where the run in
    # memory keeps 3 × 39 + 15 doubles a sample (an hour at 5120 Hz: 19 GB).
    hour = 3600 * 5120
    window = estimate_run(faulty, hour, 11, "fox-goodwin", True, streaming=True)
    assert window.memory_bytes == estimate_run(faulty, 10**5, 11, "fox-goodwin", True,
                                               streaming=True).memory_bytes  # fmt: skip
    assert window.memory_bytes < 2e6 < 19e9 < estimate_run(faulty, hour, 11, "fox-goodwin",
                                                           True).memory_bytes  # fmt: skip
    # Measured: the peak of what NumPy allocates during a run of 0.2 s and one of 0.8 s
    # (4096 samples: 4.3 MB of states in memory) differs by less than one chunk's states.
    simulate_to_file(tmp_path / "warm.h5", li2017, 0.05, model=faulty)  # compiled, cached
    peaks = []
    for duration in (0.2, 0.8):
        tracemalloc.start()
        simulate_to_file(tmp_path / f"{duration}.h5", li2017, duration, model=faulty)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert abs(peaks[1] - peaks[0]) < 1280 * (3 * 39 + 15) * 8


def test_an_interrupted_run_leaves_no_file_and_the_previous_one_untouched(li2017, faulty, tmp_path):
    path = tmp_path / "record.h5"
    path.write_bytes(b"the previous record")

    def interrupt(done):
        if done > 0.5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        simulate_to_file(path, li2017, 0.2, model=faulty, chunk_s=0.02, progress=interrupt,
                         overwrite=True)  # fmt: skip
    assert [p.name for p in tmp_path.iterdir()] == ["record.h5"]
    assert path.read_bytes() == b"the previous record"


def test_too_little_free_space_is_refused_before_stepping_with_the_bytes_needed(
    li2017, faulty, tmp_path, monkeypatch
):
    import epicycle.io.files as files

    monkeypatch.setattr(files.shutil, "disk_usage", lambda _: type("U", (), {"free": 10**6})())
    monkeypatch.setattr(integrate, "run_newmark", pytest.fail)
    path = tmp_path / "record.h5"
    # 10 minutes: 3 072 256 samples of time, one channel and 132 state columns: 3.3 GB
    with pytest.raises(OutputFileError, match=rf"cannot write {path}: it needs about 33\d\d MB"):
        simulate_to_file(path, li2017, 600.0, model=faulty)
    assert list(tmp_path.iterdir()) == []


def test_an_unknown_channel_is_refused_before_any_work(li2017, faulty, tmp_path, monkeypatch):
    monkeypatch.setattr(integrate, "run_newmark", pytest.fail)
    with pytest.raises(SimulationArgumentError, match="unknown channel 'rot_acc:nowhere'"):
        simulate_to_file(
            tmp_path / "r.h5", li2017, 0.05, model=faulty, channels=["rot_acc:nowhere"]
        )
    assert list(tmp_path.iterdir()) == []


@pytest.mark.filterwarnings("ignore::epicycle.dynamics.sensors.AliasingWarning")
def test_a_planet_pass_channel_is_finished_from_the_medians_of_the_whole_record(
    li2017, faulty, tmp_path
):
    # The planet-pass path subtracts each ring mesh force's median over the record: the
    # stream keeps those forces beside the file and finishes the channel after the run,
    # to the same numbers as in memory, noise included; the scratch files are gone.
    channels = ["housing_acc:75:pass", "rot_acc:r"]
    kw = {"model": faulty, "chunk_s": 0.013, "noise_snr_db": 10.0}
    saved = simulate(li2017, 0.1, **kw).save(tmp_path / "memory.h5", channels, states=False)
    streamed = simulate_to_file(tmp_path / "streamed.h5", li2017, 0.1, channels=channels,
                                states=False, **kw).path  # fmt: skip
    memory, _ = _datasets(saved)
    for name, values in _datasets(streamed)[0].items():
        assert np.array_equal(values, memory[name]), name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["memory.h5", "streamed.h5"]


# block by block in Python: slow next to NumPy, with no bound a loaded machine respects
@settings(deadline=None)
@given(
    values=arrays(
        np.float64, st.integers(1, 300), elements=st.sampled_from([-2.0, 0.0, 0.5, 1.0, 3.0])
    ),
    block=st.integers(1, 50),
)
def test_the_median_read_block_by_block_is_numpys_median(values, block):
    # few distinct values, many repeated, and a selection limit of 8 values: the bisection
    # on the value runs to its ends (neighbouring values, a run of equal ones)
    import epicycle.dynamics.sensors as sensors

    limit = sensors.SELECTION_LIMIT
    sensors.SELECTION_LIMIT = 8
    try:
        found = median_of_blocks(
            lambda: (values[i : i + block] for i in range(0, values.size, block))
        )
    finally:
        sensors.SELECTION_LIMIT = limit
    assert found == np.median(values)


@pytest.mark.parametrize("streamed", [False, True])
def test_a_run_steps_on_one_blas_thread_whatever_the_caller_set(li2017, faulty, tmp_path,
                                                                streamed):  # fmt: skip
    # The caller asks for two BLAS threads; the run (seen from its progress reports) has
    # one, and the caller has its two back afterwards.
    blas = ThreadpoolController().select(user_api="blas")
    seen = []

    def report(_done):
        seen.append({lib["num_threads"] for lib in blas.info()})

    with threadpool_limits(limits=2, user_api="blas"):
        if streamed:
            simulate_to_file(tmp_path / "r.h5", li2017, 0.05, model=faulty, progress=report)
        else:
            simulate(li2017, 0.05, model=faulty, progress=report)
        after = {lib["num_threads"] for lib in blas.info()}
    assert seen and all(threads == {1} for threads in seen)
    assert after == {2}
