"""Reading recorded signals: every format round-trips, and every bad input says what is wrong."""

from __future__ import annotations

from dataclasses import FrozenInstanceError
from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.io
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from nptdms import ChannelObject, TdmsWriter
from scipy.io import wavfile

from epicycle.dynamics.sensors import channel as sensor_channel
from epicycle.io import SUPPORTED_SUFFIXES, list_channels
from epicycle.io import read_signal as read_signal_exported
from epicycle.io.records import MIN_SAMPLES, Record, read_signal
from epicycle.io.timebase import never_turns
from epicycle.signal import SignalInputError, check_samples

FS = 5120.0
VOIE1 = Path(__file__).resolve().parents[3] / "shared" / "data" / "VOIE1.mat"
MATLAB_HEADER = (
    b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Sun Dec 13 09:00:00 2026 HDF5 "
)


def _samples(n: int = 1000, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=n)


def _time(n: int = 1000, fs: float = FS) -> np.ndarray:
    return np.arange(n) / fs


@pytest.fixture(scope="module")
def response(li2017):
    """A tiny simulation (0.02 s, about 100 samples): enough for the writers, quick to run."""
    from epicycle.dynamics.integrate import simulate

    return simulate(li2017, 0.02)


def _write_mat73(path: Path, variables: dict[str, tuple[np.ndarray, str]]) -> Path:
    """A MATLAB v7.3 file as MATLAB writes it: a 512-byte header, then HDF5, arrays transposed."""
    with h5py.File(path, "w", userblock_size=512) as f:
        for name, (value, matlab_class) in variables.items():
            dataset = f.create_dataset(name, data=np.atleast_2d(value).T)
            dataset.attrs["MATLAB_class"] = np.bytes_(matlab_class)
    with path.open("r+b") as f:
        # 116 bytes of text, 8 of subsystem offset, version 0x0200 and the endian mark
        f.write(MATLAB_HEADER.ljust(116) + bytes(8) + b"\x00\x02IM")
    return path


def _write_tdms(path: Path, channels: dict[str, tuple[np.ndarray, dict]]) -> Path:
    with TdmsWriter(path) as writer:
        objects = []
        for name, (data, properties) in channels.items():
            group, channel = name.split("/")
            objects.append(ChannelObject(group, channel, data, properties=properties))
        writer.write_segment(objects)
    return path


def _write_each_format(directory: Path) -> dict[str, Path]:
    """One small valid file of each binary format."""
    x = _samples()
    paths = {suffix: directory / f"x{suffix}" for suffix in (".wav", ".mat", ".h5", ".npy")}
    wavfile.write(paths[".wav"], 8000, (x * 1000).astype(np.int16))
    scipy.io.savemat(paths[".mat"], {"acc": x})
    with h5py.File(paths[".h5"], "w") as f:
        f.create_dataset("acc", data=x)
    np.save(paths[".npy"], x)
    return paths


# --------------------------------------------------------------------------- check_samples


def test_checked_samples_come_back_as_1d_float64_with_fs_as_float():
    x, fs = check_samples(list(range(20)), 100)
    assert x.dtype == np.float64 and x.shape == (20,)
    assert fs == 100.0 and isinstance(fs, float)


@pytest.mark.parametrize(
    ("x", "message"),
    [
        ([], "the signal is empty"),
        (np.arange(5.0), f"at least {MIN_SAMPLES} samples, got 5"),
        (np.ones((20, 2)), r"must be 1-D, got an array of shape \(20, 2\)"),
        (np.arange(20) * (1 + 1j), "complex"),
        (np.array(["a"] * 20), "non-numeric"),
        (np.full(20, 3.5), "constant: every sample is 3.5"),
        (1e6 + 1e-9 * np.arange(20.0), "constant to rounding: peak-to-peak"),
    ],
)
def test_unusable_samples_are_rejected_with_the_reason(x, message):
    with pytest.raises(SignalInputError, match=message):
        check_samples(x, FS)


def test_non_finite_samples_are_counted_and_the_first_is_located():
    x = _samples(100)
    x[[7, 30]] = np.nan
    x[50] = np.inf
    with pytest.raises(
        SignalInputError, match=r"3 of 100 samples are NaN or infinite, the first at index 7"
    ):
        check_samples(x, FS)


@pytest.mark.parametrize("fs", [0, -1.0, float("nan"), float("inf"), "fast"])
def test_the_sampling_frequency_must_be_positive_and_finite(fs):
    with pytest.raises(SignalInputError, match=r"fs must be a positive finite number"):
        check_samples(_samples(), fs)


def test_signal_input_error_is_a_value_error():
    assert issubclass(SignalInputError, ValueError)


# ---------------------------------------------------------------------- files in general


def test_the_public_names_are_exported_from_epicycle_signal():
    assert read_signal_exported is read_signal
    assert ".tdms" in SUPPORTED_SUFFIXES and ".mat" in SUPPORTED_SUFFIXES


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(SignalInputError, match=r"nothere\.csv: no such file"):
        read_signal(tmp_path / "nothere.csv")


def test_a_directory_is_not_a_signal_file(tmp_path):
    with pytest.raises(SignalInputError, match=r"not a file"):
        read_signal(tmp_path)


def test_an_unknown_suffix_lists_the_supported_ones(tmp_path):
    path = tmp_path / "signal.xyz"
    path.write_text("1\n2\n")
    with pytest.raises(SignalInputError, match=r"unsupported file type '\.xyz'; supported: \.csv"):
        read_signal(path)
    with pytest.raises(SignalInputError, match=r"unsupported file type"):
        list_channels(path)


def test_the_suffix_is_matched_without_regard_to_case(tmp_path):
    path = tmp_path / "SIGNAL.NPY"
    np.save(tmp_path / "signal.npy", _samples())
    (tmp_path / "signal.npy").rename(path)
    assert read_signal(path, fs=FS).x.size == 1000


def test_a_record_knows_its_duration_and_where_fs_came_from(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, _samples(2560))
    record = read_signal(str(path), fs=FS)
    assert isinstance(record, Record)
    assert record.duration_s == 0.5
    assert record.fs_source == "given"
    assert record.path == path
    assert record.metadata == {}
    with pytest.raises(FrozenInstanceError):
        record.fs_hz = 1.0  # type: ignore[misc]
    # The repr names the record, not its samples or metadata.
    assert repr(record) == "Record('0' of 'x.npy', 2560 samples at 5120 Hz (0.5 s))"


def test_an_fs_argument_contradicting_the_file_names_both_values(tmp_path):
    path = tmp_path / "x.csv"
    np.savetxt(path, np.column_stack([_time(), _samples()]), delimiter=",", header="time_s,acc",
               comments="")  # fmt: skip
    with pytest.raises(SignalInputError, match=r"is 5120 Hz but fs = 5000 Hz was given"):
        read_signal(path, fs=5000.0)


def test_an_fs_argument_agreeing_with_the_file_to_1e_6_is_accepted(tmp_path):
    path = tmp_path / "x.wav"
    wavfile.write(path, 5120, (_samples() * 1000).astype(np.int16))
    record = read_signal(path, fs=5120.001)
    assert record.fs_hz == 5120.0
    assert record.fs_source == "file attribute (WAV sample rate)"


def test_an_invalid_fs_argument_is_rejected_with_the_file_named(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, _samples())
    with pytest.raises(SignalInputError, match=r"x\.npy: fs= must be a positive finite number"):
        read_signal(path, fs=-5.0)


def test_bad_samples_in_a_file_name_the_file_and_the_channel(tmp_path):
    path = tmp_path / "x.npy"
    x = _samples()
    x[12] = np.nan
    np.save(path, x)
    with pytest.raises(SignalInputError, match=r"x\.npy, channel '0': 1 of 1000 .* index 12"):
        read_signal(path, fs=FS)


@pytest.mark.parametrize("suffix", [".wav", ".mat", ".h5", ".npy"])
@pytest.mark.parametrize("damage", ["truncated", "overwritten"])
def test_a_damaged_binary_file_is_reported_as_unreadable(tmp_path, suffix, damage):
    path = _write_each_format(tmp_path)[suffix]
    data = bytearray(path.read_bytes())
    if damage == "truncated":
        data = data[:20]
    else:
        data[8:160] = bytes(range(152))  # past the 128-byte text header of a .mat file
    path.write_bytes(bytes(data))
    with pytest.raises(SignalInputError, match=rf"x\{suffix}: cannot read it as"):
        read_signal(path, fs=8000.0)


# ----------------------------------------------------------------------------- CSV / text


def test_epicycle_csv_gives_its_channels_and_fs_from_the_time_column(tmp_path, response):
    path = response.save(tmp_path / "run.csv", channels=["rot_acc:r", "acc:s1.x"])
    assert list_channels(path) == ["rot_acc:r", "acc:s1.x"]
    # two signal columns and no channel asked for: refused, not the first taken
    with pytest.raises(
        SignalInputError, match=r"holds 2 signal columns; choose one with channel= \('rot_acc:r'"
    ):
        read_signal(path)
    record = read_signal(path, channel="rot_acc:r")
    assert record.channel == "rot_acc:r" and record.channel_source == "given"
    assert record.fs_source == "time column 'time_s' (least-squares fit)"
    assert record.fs_hz == pytest.approx(response.fs_hz, rel=1e-9)
    # the writer keeps 10 significant digits
    np.testing.assert_allclose(record.x, sensor_channel(response, "rot_acc:r"), rtol=1e-9)
    second = read_signal(path, channel="acc:s1.x")
    np.testing.assert_allclose(second.x, sensor_channel(response, "acc:s1.x"), rtol=1e-9)


@pytest.mark.parametrize(
    ("suffix", "delimiter"), [(".csv", ","), (".tsv", "\t"), (".csv", ";"), (".txt", " ")]
)
def test_the_delimiter_is_sniffed(tmp_path, suffix, delimiter):
    path = tmp_path / f"x{suffix}"
    x = _samples()
    np.savetxt(path, np.column_stack([_time(), x, -x]), delimiter=delimiter, fmt="%.17g",
               header=delimiter.join(["time_s", "a", "b"]), comments="")  # fmt: skip
    assert list_channels(path) == ["a", "b"]
    record = read_signal(path, channel="b")
    np.testing.assert_array_equal(record.x, -x)
    assert record.fs_hz == pytest.approx(FS, rel=1e-12)


@pytest.mark.parametrize("name", ["time_s", "TIME", "t", "Time [s]", "time (s)", "T_s"])
def test_time_columns_are_recognised_by_name_without_regard_to_case(tmp_path, name):
    path = tmp_path / "x.csv"
    np.savetxt(path, np.column_stack([_time(fs=2000.0), _samples()]), delimiter=",",
               header=f"{name},acc", comments="", fmt="%.17g")  # fmt: skip
    record = read_signal(path)
    assert record.channel == "acc"
    assert record.fs_hz == pytest.approx(2000.0, rel=1e-12)


def test_a_savetxt_comment_header_is_taken_as_the_header(tmp_path):
    path = tmp_path / "x.csv"
    np.savetxt(path, np.column_stack([_time(), _samples()]), delimiter=",", header="time,acc")
    assert path.read_text().startswith("# time,acc")
    assert list_channels(path) == ["acc"]
    assert read_signal(path).fs_source == "time column 'time' (least-squares fit)"


def test_a_comment_that_is_not_a_header_is_skipped(tmp_path):
    path = tmp_path / "x.csv"
    x = _samples()
    np.savetxt(path, np.column_stack([x, 2 * x]), delimiter=",", header="recorded on rig 3")
    assert list_channels(path) == ["0", "1"]
    np.testing.assert_allclose(read_signal(path, channel=1, fs=FS).x, 2 * x)


@pytest.mark.parametrize("encoding", ["utf-8", "utf-8-sig", "latin-1"])
def test_headers_with_units_are_read_in_utf8_or_latin1(tmp_path, encoding):
    path = tmp_path / "x.csv"
    x = _samples()
    rows = "".join(f"{t:.17g};{v:.17g}\n" for t, v in zip(_time(), x, strict=True))
    path.write_bytes(f"time_s;displacement [µm]\n{rows}".encode(encoding))
    assert list_channels(path) == ["displacement [µm]"]
    np.testing.assert_array_equal(read_signal(path).x, x)


def test_headerless_columns_are_numbered_and_need_fs(tmp_path):
    path = tmp_path / "x.txt"
    x = _samples()
    np.savetxt(path, np.column_stack([x, 2 * x, 3 * x]), fmt="%.17g")
    assert list_channels(path) == ["0", "1", "2"]
    with pytest.raises(
        SignalInputError, match=r"no header row naming a time column .*: fs= is required"
    ):
        read_signal(path, channel=0)
    with pytest.raises(SignalInputError, match=r"holds 3 signal columns; .*'0', '1', '2'"):
        read_signal(path, fs=FS)
    record = read_signal(path, channel=0, fs=FS)
    assert record.channel == "0"
    np.testing.assert_array_equal(record.x, x)
    np.testing.assert_array_equal(read_signal(path, channel=2, fs=FS).x, 3 * x)
    np.testing.assert_array_equal(read_signal(path, channel="2", fs=FS).x, 3 * x)


def test_a_column_index_counts_the_time_column_and_digits_work_as_an_index(tmp_path):
    path = tmp_path / "x.csv"
    x = _samples()
    np.savetxt(path, np.column_stack([_time(), x, -x]), delimiter=",", header="time_s,a,b",
               comments="", fmt="%.17g")  # fmt: skip
    np.testing.assert_array_equal(read_signal(path, channel=2).x, -x)
    np.testing.assert_array_equal(read_signal(path, channel="1").x, x)


def test_a_column_named_like_a_number_wins_over_the_index(tmp_path):
    path = tmp_path / "x.csv"
    x = _samples()
    np.savetxt(path, np.column_stack([_time(), x, -x]), delimiter=",", header="time_s,2,1",
               comments="", fmt="%.17g")  # fmt: skip
    np.testing.assert_array_equal(read_signal(path, channel="1").x, -x)


def test_a_table_without_a_time_column_needs_fs(tmp_path):
    path = tmp_path / "x.csv"
    np.savetxt(path, _samples(), header="acc", comments="")
    with pytest.raises(SignalInputError, match=r"no time column .*: fs= is required"):
        read_signal(path)
    assert read_signal(path, fs=FS).channel == "acc"


def test_non_uniform_time_is_rejected_with_the_spread(tmp_path):
    path = tmp_path / "x.csv"
    t = _time()
    t[500:] += 0.5 / FS  # a late sample
    np.savetxt(path, np.column_stack([t, _samples()]), delimiter=",", header="time_s,acc",
               comments="", fmt="%.17g")  # fmt: skip
    with pytest.raises(
        SignalInputError,
        match=r"'time_s' is not uniformly sampled: steps range from 0\.00019531\d s to "
        r"0\.000292969 s around a median",
    ):
        read_signal(path)


def test_time_that_does_not_increase_is_rejected(tmp_path):
    path = tmp_path / "x.csv"
    t = _time()
    t[10] = t[9]
    np.savetxt(path, np.column_stack([t, _samples()]), delimiter=",", header="time_s,acc",
               comments="", fmt="%.17g")  # fmt: skip
    with pytest.raises(SignalInputError, match=r"'time_s' does not increase: .* at index 9"):
        read_signal(path)


def test_the_time_column_is_not_a_channel(tmp_path):
    path = tmp_path / "x.csv"
    np.savetxt(path, np.column_stack([_time(), _samples()]), delimiter=",", header="time_s,acc",
               comments="")  # fmt: skip
    with pytest.raises(
        SignalInputError, match=r"'time_s' is the time column; signal columns: 'acc'"
    ):
        read_signal(path, channel="time_s")
    with pytest.raises(SignalInputError, match=r"is the time column"):
        read_signal(path, channel=0)


def test_a_table_with_only_a_time_column_has_no_signal(tmp_path):
    path = tmp_path / "x.csv"
    np.savetxt(path, _time(), header="time_s", comments="")
    with pytest.raises(SignalInputError, match=r"only a time column"):
        read_signal(path)


def test_an_unknown_column_lists_the_columns(tmp_path):
    path = tmp_path / "x.csv"
    np.savetxt(path, np.column_stack([_time(), _samples()]), delimiter=",", header="time_s,acc",
               comments="")  # fmt: skip
    with pytest.raises(
        SignalInputError, match=r"x\.csv: no column 'vel'; columns: 'time_s', 'acc'"
    ):
        read_signal(path, channel="vel")


def test_a_column_index_out_of_range_says_how_many_there_are(tmp_path):
    path = tmp_path / "x.csv"
    np.savetxt(path, np.column_stack([_time(), _samples()]), delimiter=",", header="time_s,acc",
               comments="")  # fmt: skip
    with pytest.raises(
        SignalInputError, match=r"column index 5 is out of range: the file has 2 columns \(0 to 1\)"
    ):
        read_signal(path, channel=5)


def test_a_header_that_does_not_match_the_rows_is_rejected(tmp_path):
    path = tmp_path / "x.csv"
    np.savetxt(path, np.column_stack([_time(), _samples()]), delimiter=",",
               header="time_s,acc,vel", comments="")  # fmt: skip
    with pytest.raises(
        SignalInputError, match=r"the header names 3 columns .* but the rows hold 2"
    ):
        read_signal(path)


def test_a_non_numeric_cell_is_reported(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("time_s,acc\n" + "".join(f"{i / FS},{i}\n" for i in range(30)) + "0.1,oops\n")
    with pytest.raises(SignalInputError, match=r"line 32: 'oops' in column 'acc' is not a number"):
        read_signal(path)


def test_a_blank_cell_or_a_ragged_row_is_named_by_its_file_line_and_column_name(tmp_path):
    # line 1 the header, 2 a comment, then rows with a blank line among them: the line
    # numbers are the file's, as an editor shows them, and the column is named
    rows = [f"{i / FS},{i},{-i}" for i in range(40)]
    rows.insert(10, "")
    blank, ragged = rows.copy(), rows.copy()
    blank[30] = f"{29 / FS},,3"
    ragged[30] = f"{29 / FS},1,2,3"
    cases = ((blank, "line 33: an empty cell in column 'b' is not a number"),
             (ragged, "line 33 holds 4 values where the rows above hold 3"))  # fmt: skip
    for lines, says in cases:
        path = tmp_path / "x.csv"
        path.write_text("time_s,b,c\n# units: m/s2\n" + "\n".join(lines) + "\n")
        assert path.read_text().splitlines()[32] == lines[30]
        with pytest.raises(SignalInputError, match=rf"x\.csv: {says}"):
            read_signal(path, channel="c")


def test_an_empty_table_is_reported(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("time_s,acc\n")
    with pytest.raises(SignalInputError, match=r"holds no rows of numbers"):
        read_signal(path)


def test_nan_in_a_column_names_the_file_column_and_first_index(tmp_path):
    path = tmp_path / "x.csv"
    x = _samples()
    x[42] = np.nan
    np.savetxt(path, np.column_stack([_time(), x]), delimiter=",", header="time_s,acc",
               comments="")  # fmt: skip
    with pytest.raises(SignalInputError, match=r"x\.csv, channel 'acc': 1 of 1000 .* index 42"):
        read_signal(path)


@settings(max_examples=25, deadline=None)
@given(
    x=arrays(np.float64, st.integers(MIN_SAMPLES, 200),
             elements=st.floats(-1e6, 1e6, allow_nan=False)).filter(
        lambda a: np.ptp(a) > 1e-3 and not never_turns(a)  # a ramp is refused (tested below)
    ),
    fs=st.floats(1.0, 1e6),
)  # fmt: skip
def test_any_finite_signal_round_trips_through_csv(tmp_path_factory, x, fs):
    path = tmp_path_factory.mktemp("csv") / "x.csv"
    np.savetxt(path, np.column_stack([np.arange(x.size) / fs, x]), delimiter=",",
               header="time_s,x", comments="", fmt="%.17g")  # fmt: skip
    record = read_signal(path)
    np.testing.assert_array_equal(record.x, x)
    assert record.fs_hz == pytest.approx(fs, rel=1e-9)


# -------------------------------------------------------------------------------------- WAV


def test_integer_wav_is_scaled_to_unit_full_scale_with_fs_from_the_file(tmp_path):
    path = tmp_path / "x.wav"
    pcm = (_samples() * 5000).astype(np.int16)
    wavfile.write(path, 44100, pcm)
    record = read_signal(path)
    assert record.fs_hz == 44100.0 and record.fs_source == "file attribute (WAV sample rate)"
    np.testing.assert_array_equal(record.x, pcm / 32768.0)
    assert list_channels(path) == ["0"]


@pytest.mark.parametrize(("dtype", "full_scale", "offset"),
                         [(np.int32, 2.0**31, 0), (np.uint8, 128.0, 128)])  # fmt: skip
def test_other_pcm_widths_are_scaled_to_unit_full_scale(tmp_path, dtype, full_scale, offset):
    path = tmp_path / "x.wav"
    pcm = (_samples() * 50 + offset).astype(dtype)
    wavfile.write(path, 8000, pcm)
    np.testing.assert_array_equal(read_signal(path).x, (pcm.astype(float) - offset) / full_scale)


def test_float_wav_keeps_its_values(tmp_path):
    path = tmp_path / "x.wav"
    x = (_samples() * 0.1).astype(np.float32)
    wavfile.write(path, 8000, x)
    np.testing.assert_array_equal(read_signal(path).x, x.astype(np.float64))


def test_a_multichannel_wav_channel_is_chosen_by_index(tmp_path):
    path = tmp_path / "x.wav"
    pcm = (np.column_stack([_samples(), _samples(seed=1)]) * 5000).astype(np.int16)
    wavfile.write(path, 8000, pcm)
    assert list_channels(path) == ["0", "1"]
    record = read_signal(path, channel="1")
    assert record.channel == "1"
    np.testing.assert_array_equal(record.x, pcm[:, 1] / 32768.0)
    with pytest.raises(
        SignalInputError, match=r"holds 2 channels .* choose one with channel= \(0 to 1\)"
    ):
        read_signal(path)
    with pytest.raises(SignalInputError, match=r"channel index 2 is out of range"):
        read_signal(path, channel=2)


def test_a_file_that_is_not_wav_is_reported(tmp_path):
    path = tmp_path / "x.wav"
    path.write_bytes(b"not a wave file at all" * 10)
    with pytest.raises(SignalInputError, match=r"x\.wav: cannot read it as WAV"):
        read_signal(path)


# ----------------------------------------------------------------------------------- MATLAB


def test_the_voie1_recording_reads_its_only_variable_and_needs_fs():
    if not VOIE1.exists():
        pytest.fail(f"Antoni's test signal is expected at {VOIE1} (shared/ beside the repo)")
    assert list_channels(VOIE1) == ["v1"]
    with pytest.raises(SignalInputError, match=r"no sampling-frequency variable .*fs= is required"):
        read_signal(VOIE1)
    record = read_signal(VOIE1, fs=100.0)  # Antoni gives VOIE1 at 100 Hz
    assert record.channel == "v1"
    assert record.x.shape == (109245,) and record.x.dtype == np.float64
    assert record.fs_source == "given"
    np.testing.assert_array_equal(record.x, scipy.io.loadmat(VOIE1)["v1"].ravel())


@pytest.mark.parametrize("fs_name", ["fs", "Fs", "fs_hz", "sr", "sampling_rate", "sample_rate"])
def test_a_mat_fs_variable_gives_the_sampling_frequency(tmp_path, fs_name):
    path = tmp_path / "x.mat"
    x = _samples()
    scipy.io.savemat(path, {"acc": x, fs_name: 12800.0})
    record = read_signal(path)
    assert record.fs_hz == 12800.0 and record.fs_source == f"file variable {fs_name!r}"
    np.testing.assert_array_equal(record.x, x)


@pytest.mark.parametrize("transpose", [False, True])
def test_a_column_of_a_2d_mat_variable_is_taken_along_the_long_axis(tmp_path, transpose):
    path = tmp_path / "x.mat"
    table = np.column_stack([_samples(), 2 * _samples(), 3 * _samples()])
    scipy.io.savemat(path, {"m": table.T if transpose else table})
    assert list_channels(path) == ["m:0", "m:1", "m:2"]
    record = read_signal(path, channel="m:2", fs=FS)
    assert record.channel == "m:2"
    np.testing.assert_array_equal(record.x, table[:, 2])


def test_a_2d_mat_variable_needs_a_column(tmp_path):
    path = tmp_path / "x.mat"
    scipy.io.savemat(path, {"m": np.column_stack([_samples(), _samples(seed=1)])})
    with pytest.raises(
        SignalInputError, match=r"'m' holds 2 columns; choose one as 'm:<column>' \(0 to 1\)"
    ):
        read_signal(path, fs=FS)
    with pytest.raises(SignalInputError, match=r"'m' has 2 column"):
        read_signal(path, channel="m:5", fs=FS)
    with pytest.raises(SignalInputError, match=r"the column after ':' must be a 0-based integer"):
        read_signal(path, channel="m:x", fs=FS)


def test_several_mat_arrays_need_a_choice_and_the_candidates_are_listed(tmp_path):
    path = tmp_path / "x.mat"
    scipy.io.savemat(path, {"a": _samples(), "b": _samples(seed=1), "fs": FS})
    with pytest.raises(SignalInputError, match=r"holds 2 numeric arrays; .*'a', 'b'"):
        read_signal(path)
    with pytest.raises(
        SignalInputError, match=r"no numeric array variable 'c'; candidates: 'a', 'b'"
    ):
        read_signal(path, channel="c")
    with pytest.raises(SignalInputError, match=r"'fs' is a scalar, not a signal"):
        read_signal(path, channel="fs")


def test_a_mat_file_without_numeric_arrays_lists_what_it_holds(tmp_path):
    path = tmp_path / "x.mat"
    scipy.io.savemat(path, {"label": "bearing 2", "z": _samples() * 1j})
    with pytest.raises(
        SignalInputError,
        match=r"no numeric array to read as a signal; its variables: 'label' \(.*\), "
        r"'z' \(a complex array",
    ):
        read_signal(path, fs=FS)
    with pytest.raises(
        SignalInputError, match=r"'z' is a complex array .*not a real numeric array"
    ):
        read_signal(path, channel="z", fs=FS)


def test_an_empty_mat_variable_is_not_a_signal(tmp_path):
    path = tmp_path / "x.mat"
    scipy.io.savemat(path, {"acc": _samples(), "spare": np.zeros((0, 0))})
    assert list_channels(path) == ["acc"]
    with pytest.raises(SignalInputError, match=r"'spare' is empty, not a signal"):
        read_signal(path, channel="spare", fs=FS)


def test_a_corrupt_mat_file_is_reported(tmp_path):
    path = tmp_path / "x.mat"
    path.write_bytes(b"\x00\x01garbage" * 30)
    with pytest.raises(SignalInputError, match=r"x\.mat: cannot read it as a MATLAB file"):
        read_signal(path, fs=FS)


def test_a_matlab_v73_file_is_read_through_hdf5_untransposed(tmp_path):
    x = _samples()
    table = np.column_stack([x, -x])
    path = _write_mat73(tmp_path / "x.mat", {
        "acc": (x[:, np.newaxis], "double"),  # a MATLAB column vector
        "pair": (table, "double"),
        "Fs": (np.array([[2560.0]]), "double"),
        "note": (np.frombuffer(b"rig", dtype=np.uint8).astype(np.uint16), "char"),
    })  # fmt: skip
    assert list_channels(path) == ["acc", "pair:0", "pair:1"]
    record = read_signal(path, channel="acc")
    np.testing.assert_array_equal(record.x, x)
    assert record.fs_hz == 2560.0 and record.fs_source == "file variable 'Fs'"
    np.testing.assert_array_equal(read_signal(path, channel="pair:1").x, -x)
    with pytest.raises(
        SignalInputError, match=r"'note' is a MATLAB char, not a real numeric array"
    ):
        read_signal(path, channel="note")


def test_a_matlab_v73_file_with_one_array_needs_no_channel(tmp_path):
    x = _samples()
    path = _write_mat73(tmp_path / "x.mat", {"v1": (x, "double")})
    assert scipy.io.matlab.matfile_version(path)[0] == 2  # scipy's mark for v7.3 (HDF5)
    record = read_signal(path, fs=FS)
    assert record.channel == "v1"
    np.testing.assert_array_equal(record.x, x)


def test_a_v73_file_written_without_matlab_class_attributes_is_read(tmp_path):
    # h5py (not MATLAB) wrote it: its datasets say nothing of a MATLAB class, and a real
    # numeric dataset is read as the numeric variable it is
    x = _samples()
    path = tmp_path / "h5py.mat"
    with h5py.File(path, "w", userblock_size=512) as f:
        f["acc"] = x[np.newaxis, :]
        f["rig/fs"] = np.array([[2560.0]])
        f["rig/acc"] = -x
    assert list_channels(path) == ["acc", "rig.acc"]
    record = read_signal(path, channel="rig.acc")
    np.testing.assert_array_equal(record.x, -x)
    assert record.fs_hz == 2560.0 and record.fs_source == "file variable 'rig.fs'"
    np.testing.assert_array_equal(read_signal(path, channel="acc", fs=FS).x, x)


def test_a_v73_file_with_no_signal_says_so_once_naming_what_it_holds(tmp_path):
    path = tmp_path / "nothing.mat"
    with h5py.File(path, "w") as f:
        f["cube"] = np.ones((4, 4, 4))
        f["gain"] = np.array([[2.0]])
    with pytest.raises(SignalInputError) as refused:
        read_signal(path, fs=FS)
    message = str(refused.value)
    assert "holds no numeric array to read as a signal" in message
    assert (
        "'cube' (a dataset of shape (4, 4, 4) and dtype float64 without a MATLAB_class" in message
    )
    assert "'gain' (a scalar)" in message and "choose" not in message


# ------------------------------------------------------------------------------------- HDF5


def test_epicycle_hdf5_gives_rot_acc_r_by_default_with_fs_and_metadata(tmp_path, response):
    path = response.save(tmp_path / "run.h5", channels=["acc:s1.x", "rot_acc:r"])
    assert list_channels(path) == ["acc:s1.x", "rot_acc:r"]
    record = read_signal(path)
    assert record.channel == "rot_acc:r"
    assert record.fs_hz == response.fs_hz and record.fs_source == "the file"
    np.testing.assert_array_equal(record.x, sensor_channel(response, "rot_acc:r"))
    assert record.metadata["gearset"] == "li2017"
    assert record.metadata["faults"] == []
    assert record.metadata["noise_snr_db"] is None
    assert record.metadata["solver"]["substeps"] == response.metadata["solver"]["substeps"]
    assert record.metadata["fs_hz"] == response.fs_hz
    other = read_signal(path, channel="acc:s1.x")
    np.testing.assert_array_equal(other.x, sensor_channel(response, "acc:s1.x"))


def test_epicycle_hdf5_without_rot_acc_r_defaults_to_its_first_channel(tmp_path, response):
    path = response.save(tmp_path / "run.hdf5", channels=["rot_acc:c"])
    assert read_signal(path).channel == "rot_acc:c"


def test_an_unsaved_epicycle_channel_lists_the_saved_ones(tmp_path, response):
    path = response.save(tmp_path / "run.h5", channels=["rot_acc:r", "acc:s1.x"])
    with pytest.raises(
        SignalInputError, match=r"no channel 'rot_acc:c'; channels: 'acc:s1.x', 'rot_acc:r'"
    ):
        read_signal(path, channel="rot_acc:c")


def test_generic_hdf5_reads_the_only_1d_dataset_with_fs_from_its_attribute(tmp_path):
    path = tmp_path / "x.h5"
    x = _samples()
    with h5py.File(path, "w") as f:
        f.create_dataset("run1/acc", data=x).attrs["sampling_rate"] = 25600.0
        f.create_dataset("run1/map", data=np.ones((10, 10)))
    assert list_channels(path) == ["run1/acc"]
    record = read_signal(path)
    assert record.channel == "run1/acc"
    assert record.fs_hz == 25600.0
    assert record.fs_source == "attribute 'sampling_rate' of dataset '/run1/acc'"
    np.testing.assert_array_equal(record.x, x)


def test_generic_hdf5_fs_from_the_file_attribute(tmp_path):
    path = tmp_path / "x.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("acc", data=_samples())
        f.attrs["fs"] = 1000
    record = read_signal(path, channel="/acc")
    assert record.fs_hz == 1000.0 and record.fs_source == "attribute 'fs' of the file"


@pytest.mark.parametrize(
    ("store", "source"),
    [
        (lambda f: f["rig"].attrs.__setitem__("fs", 2048.0), "attribute 'fs' of group '/rig'"),
        (lambda f: f["rig"].create_dataset("fs", data=2048.0), "dataset '/rig/fs'"),
        (lambda f: f["rig"].create_dataset("Fs_Hz", data=[2048]), "dataset '/rig/Fs_Hz'"),
        (lambda f: f.create_dataset("sampling_rate", data=2048), "dataset '/sampling_rate'"),
    ],
)
def test_generic_hdf5_fs_from_an_enclosing_group_named_in_the_source(tmp_path, store, source):
    # as the structs of a MAT file: an fs attribute of a group holding the channel, or a
    # scalar fs dataset in one, the nearest first; the record says which
    path = tmp_path / "x.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("rig/run1/acc", data=_samples())
        f.attrs["fs"] = 1.0  # the file's own, farther out than any of the groups
        store(f)
        if source == "dataset '/sampling_rate'":
            del f.attrs["fs"]
    record = read_signal(path, channel="rig/run1/acc")
    assert (record.fs_hz, record.fs_source) == (2048.0, source)


def test_generic_hdf5_fs_from_a_time_dataset_beside_the_channel(tmp_path):
    path = tmp_path / "x.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("run/acc", data=_samples())
        f.create_dataset("run/time_s", data=_time(fs=4096.0))
    record = read_signal(path)
    assert record.fs_hz == 4096.0
    assert record.fs_source == "time dataset '/run/time_s' (least-squares fit)"


def test_a_time_dataset_of_another_length_is_rejected(tmp_path):
    path = tmp_path / "x.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("acc", data=_samples())
        f.create_dataset("time", data=_time(500))
    with pytest.raises(
        SignalInputError, match=r"time dataset '/time' has 500 values but '/acc' has 1000"
    ):
        read_signal(path)


def test_generic_hdf5_without_fs_needs_the_argument(tmp_path):
    path = tmp_path / "x.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("acc", data=_samples())
    with pytest.raises(
        SignalInputError,
        match=r"no fs_hz/fs/sampling_rate/sample_rate attribute .*fs= is required",
    ):
        read_signal(path)
    assert read_signal(path, fs=FS).fs_source == "given"


def test_generic_hdf5_with_several_datasets_needs_a_dataset_path(tmp_path):
    path = tmp_path / "x.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("a", data=_samples())
        f.create_dataset("g/b", data=_samples(seed=1))
        f.create_dataset("m", data=np.ones((10, 10)))
    choose = r"holds 2 1-D numeric datasets; choose one with channel= \('a', 'g/b'\)"
    with pytest.raises(SignalInputError, match=choose):
        read_signal(path, fs=FS)
    with pytest.raises(
        SignalInputError, match=r"'m' is 2-D, shape \(10, 10\): neither axis is clearly time"
    ):
        read_signal(path, channel="m", fs=FS)
    with pytest.raises(SignalInputError, match=r"'g' is a group"):
        read_signal(path, channel="g", fs=FS)
    with pytest.raises(SignalInputError, match=r"no channel 'c'; channels: 'a', 'g/b'$"):
        read_signal(path, channel="c", fs=FS)


def _write_table(path: Path, table: np.ndarray, **attrs) -> Path:
    with h5py.File(path, "w") as f:
        dataset = f.create_dataset("run/data", data=table)
        dataset.attrs["fs"] = FS
        dataset.attrs.update(attrs)
    return path


@pytest.mark.parametrize("samples_down_columns", [True, False], ids=["n×3", "3×n"])
def test_a_2d_dataset_is_read_by_channel_with_its_longer_axis_taken_as_time_and_said(
    tmp_path, samples_down_columns
):
    table = np.column_stack([_samples(seed=s) for s in range(3)])
    path = _write_table(tmp_path / "x.h5", table if samples_down_columns else table.T)
    assert list_channels(path) == ["run/data:0", "run/data:1", "run/data:2"]
    for channel in (1, "1", "run/data:1"):
        record = read_signal(path, channel=channel)
        np.testing.assert_array_equal(record.x, table[:, 1])
        assert record.channel == "run/data:1" and record.fs_hz == FS
        assert "assumed: its longer axis is time" in record.channel_source
    with pytest.raises(SignalInputError) as refused:  # unasked: which of three?
        read_signal(path)
    said = str(refused.value)
    assert f"'run/data' is 2-D, shape {(table if samples_down_columns else table.T).shape}" in said
    assert "choose one with channel= ('run/data:k', k from 0 to 2)" in said


def test_a_2d_dataset_s_channel_names_orient_it_and_name_its_channels(tmp_path):
    table = np.column_stack([_samples(seed=s) for s in range(3)])
    path = _write_table(tmp_path / "x.h5", table.T, channel_names=["ax", "ay", "az"])
    assert list_channels(path) == ["run/data:ax", "run/data:ay", "run/data:az"]
    record = read_signal(path, channel="ay")
    np.testing.assert_array_equal(record.x, table[:, 1])
    assert (record.channel, record.channel_source) == ("run/data:ay", "given")  # no assumption
    np.testing.assert_array_equal(read_signal(path, channel="run/data:2").x, table[:, 2])


def test_a_2d_dataset_with_neither_axis_clearly_time_is_refused_until_the_channel_says(tmp_path):
    table = np.random.default_rng(0).normal(size=(300, 200))
    path = _write_table(tmp_path / "x.h5", table)
    assert list_channels(path) == []
    for channel in (None, "1", "run/data:1"):
        with pytest.raises(SignalInputError) as refused:
            read_signal(path, channel=channel)
        said = str(refused.value)
        assert "'run/data' is 2-D, shape (300, 200): neither axis is clearly time" in said
        assert "'run/data[:, k]' (samples down axis 0, k from 0 to 199)" in said
        assert "'run/data[k, :]' (samples along axis 1, k from 0 to 299)" in said
    column = read_signal(path, channel="run/data[:, 5]")
    np.testing.assert_array_equal(column.x, table[:, 5])
    assert (column.channel, column.channel_source) == ("run/data[:, 5]", "given")
    np.testing.assert_array_equal(read_signal(path, channel="run/data[7, :]").x, table[7])
    with pytest.raises(SignalInputError, match=r"its axis 1 has 200 entries \(0 to 199\), not 200"):
        read_signal(path, channel="run/data[:, 200]")


def test_a_bad_fs_attribute_is_rejected(tmp_path):
    path = tmp_path / "x.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset("acc", data=_samples()).attrs["fs_hz"] = 0.0
    with pytest.raises(
        SignalInputError,
        match=r"attribute 'fs_hz' of dataset '/acc' must be a positive finite number",
    ):
        read_signal(path)


def test_a_file_that_is_not_hdf5_is_reported(tmp_path):
    path = tmp_path / "x.h5"
    path.write_text("hello")
    with pytest.raises(SignalInputError, match=r"x\.h5: cannot read it as HDF5"):
        read_signal(path)


# ------------------------------------------------------------------------------------ NumPy


def test_a_1d_npy_array_needs_fs(tmp_path):
    path = tmp_path / "x.npy"
    x = _samples()
    np.save(path, x)
    with pytest.raises(
        SignalInputError, match=r"\.npy file holds no sampling frequency: fs= is required"
    ):
        read_signal(path)
    record = read_signal(path, fs=FS)
    np.testing.assert_array_equal(record.x, x)
    assert record.channel == "0"


@pytest.mark.parametrize("transpose", [False, True])
def test_a_2d_npy_column_is_taken_along_the_long_axis(tmp_path, transpose):
    path = tmp_path / "x.npy"
    table = np.column_stack([_samples(), _samples(seed=1), _samples(seed=2)])
    np.save(path, table.T if transpose else table)
    assert list_channels(path) == ["0", "1", "2"]
    np.testing.assert_array_equal(read_signal(path, channel=1, fs=FS).x, table[:, 1])
    with pytest.raises(
        SignalInputError, match=r"holds 3 columns .*choose one with channel= \(0 to 2\)"
    ):
        read_signal(path, fs=FS)


def test_a_3d_npy_array_is_rejected(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, np.ones((4, 5, 6)))
    with pytest.raises(SignalInputError, match=r"must be 1-D or 2-D .*got shape \(4, 5, 6\)"):
        read_signal(path, fs=FS)


def test_a_pickled_npy_array_is_not_loaded(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, np.array([{"a": 1}] * 20, dtype=object), allow_pickle=True)
    with pytest.raises(SignalInputError, match=r"cannot read it as a NumPy .npy file"):
        read_signal(path, fs=FS)


# ------------------------------------------------------------------------------------- TDMS


def test_a_tdms_channel_wf_increment_gives_the_sampling_frequency(tmp_path):
    x = _samples()
    path = _write_tdms(tmp_path / "x.tdms", {"rig/acc": (x, {"wf_increment": 1 / FS})})
    assert list_channels(path) == ["rig/acc"]
    record = read_signal(path)
    assert record.channel == "rig/acc"
    assert (
        record.fs_hz == FS
        and record.fs_source == "file attribute 'wf_increment' of channel 'rig/acc'"
    )
    np.testing.assert_array_equal(record.x, x)


def test_a_tdms_file_with_several_channels_needs_group_slash_channel(tmp_path):
    x = _samples()
    path = _write_tdms(tmp_path / "x.tdms", {
        "rig/acc": (x, {"wf_increment": 1 / FS}),
        "rig/tacho": (-x, {"wf_increment": 1 / FS}),
    })  # fmt: skip
    choose = r"holds 2 channels; choose one with channel= \('rig/acc', 'rig/tacho'\)"
    with pytest.raises(SignalInputError, match=choose):
        read_signal(path)
    np.testing.assert_array_equal(read_signal(path, channel="rig/tacho").x, -x)
    with pytest.raises(SignalInputError, match=r"no channel 'acc'; channels: 'rig/acc'"):
        read_signal(path, channel="acc")


def test_a_tdms_channel_without_wf_increment_needs_fs(tmp_path):
    path = _write_tdms(tmp_path / "x.tdms", {"rig/acc": (_samples(), {})})
    with pytest.raises(
        SignalInputError, match=r"'rig/acc' has no wf_increment property: fs= is required"
    ):
        read_signal(path)
    assert read_signal(path, fs=FS).fs_hz == FS


def test_a_zero_wf_increment_is_rejected(tmp_path):
    path = _write_tdms(tmp_path / "x.tdms", {"rig/acc": (_samples(), {"wf_increment": 0.0})})
    with pytest.raises(
        SignalInputError,
        match=r"wf_increment of channel 'rig/acc' must be a positive finite number",
    ):
        read_signal(path)


def test_a_file_that_is_not_tdms_is_reported(tmp_path):
    path = tmp_path / "x.tdms"
    path.write_bytes(b"garbage!" * 64)
    with pytest.raises(SignalInputError, match=r"x\.tdms: cannot read it as TDMS"):
        read_signal(path)
    with pytest.raises(SignalInputError, match=r"x\.tdms: cannot read it as TDMS"):
        list_channels(path)
