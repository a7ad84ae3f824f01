"""MATLAB struct fields, soundfile's formats (FLAC, OGG, AIFF) and UFF 58 records: read
right, or refused naming what is there."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest
import scipy.io
import soundfile
from test_records import _write_mat73

from epicycle.io import list_channels, read_signal
from epicycle.signal import SignalInputError

FS = 5120.0


def _x(n: int = 1000, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=n)


# ------------------------------------------------------------------- MATLAB struct fields


@pytest.fixture
def struct_mat(tmp_path) -> Path:
    path = tmp_path / "x.mat"
    x = _x()
    scipy.io.savemat(path, {
        "data": {"acc1": x, "acc2": -x, "fs": FS, "inner": {"v": 2 * x}},
        "label": "rig 3",
    })  # fmt: skip
    return path


def test_mat_struct_fields_are_channels_by_dotted_name(struct_mat):
    assert list_channels(struct_mat) == ["data.acc1", "data.acc2", "data.inner.v"]
    record = read_signal(struct_mat, channel="data.acc2")
    np.testing.assert_array_equal(record.x, -_x())
    assert record.fs_hz == FS and record.fs_source == "file variable 'data.fs'"
    # a nested struct takes the rate of the struct holding it
    assert read_signal(struct_mat, channel="data.inner.v").fs_source == "file variable 'data.fs'"


@pytest.mark.parametrize(
    ("channel", "match"),
    [(None, r"3 numeric arrays; .*candidates: 'data\.acc1', 'data\.acc2', 'data\.inner\.v'"),
     ("data", r"'data' is a struct; choose one of its fields with channel= \('data\.acc1'"),
     ("data.nope", r"no numeric array variable 'data\.nope'; candidates: 'data\.acc1'"),
     ("label", r"'label' is a .*not a real numeric array")],
)  # fmt: skip
def test_a_missing_or_wrong_mat_channel_lists_the_struct_fields(struct_mat, channel, match):
    with pytest.raises(SignalInputError, match=match):
        read_signal(struct_mat, channel=channel)


def test_a_mat_struct_array_is_named_not_read(tmp_path):
    path = tmp_path / "x.mat"
    runs = np.array([(_x(),), (_x(seed=1),)], dtype=[("acc", object)])
    scipy.io.savemat(path, {"runs": runs, "acc": _x()})
    with pytest.raises(SignalInputError, match=r"'runs' is a struct array of shape"):
        read_signal(path, channel="runs", fs=FS)
    assert read_signal(path, fs=FS).channel == "acc"


def test_mat73_struct_fields_are_channels_by_dotted_name(tmp_path):
    x = _x()
    path = _write_mat73(tmp_path / "x.mat", {"Fs": (np.array([[FS]]), "double")})
    with h5py.File(path, "r+") as f:
        group = f.create_group("data")
        group.attrs["MATLAB_class"] = np.bytes_("struct")
        group.create_dataset("acc1", data=x[np.newaxis, :]).attrs["MATLAB_class"] = np.bytes_(
            "double"
        )
    assert list_channels(path) == ["data.acc1"]
    record = read_signal(path, channel="data.acc1")
    np.testing.assert_array_equal(record.x, x)
    assert record.fs_source == "file variable 'Fs'"
    assert read_signal(path).channel_source == "the file's only channel"


# ------------------------------------------------------------------- FLAC, OGG, AIFF


@pytest.mark.parametrize(("suffix", "subtype"), [(".flac", "PCM_16"), (".aiff", "PCM_24")])
def test_lossless_sound_files_are_read_at_unit_full_scale(tmp_path, suffix, subtype):
    path = tmp_path / f"x{suffix}"
    pcm = np.column_stack([_x(), _x(seed=1)]) * 0.1
    soundfile.write(path, pcm, 8000, subtype=subtype)
    assert list_channels(path) == ["0", "1"]
    record = read_signal(path, channel=1)
    np.testing.assert_allclose(record.x, pcm[:, 1], atol=2.0**-15)
    assert record.fs_hz == 8000.0
    assert record.fs_source.startswith("file attribute (") and "sample rate" in record.fs_source
    with pytest.raises(SignalInputError, match=r"holds 2 channels .* choose one with channel= \(0"):
        read_signal(path)
    with pytest.raises(SignalInputError, match=r"is 8000 Hz \(file attribute"):
        read_signal(path, channel=0, fs=FS)


def test_an_ogg_vorbis_file_is_read_with_its_rate(tmp_path):
    path = tmp_path / "x.ogg"
    x = 0.1 * np.sin(2 * np.pi * 440 * np.arange(8000) / 8000)
    soundfile.write(path, x, 8000)
    record = read_signal(path)
    assert record.fs_hz == 8000.0 and record.fs_source == "file attribute (OGG sample rate)"
    assert record.channel_source == "the file's only channel"
    assert np.corrcoef(record.x, x)[0, 1] > 0.99  # lossy: the shape, not the samples


@pytest.mark.parametrize("suffix", [".flac", ".ogg"])
def test_a_damaged_sound_file_is_reported(tmp_path, suffix):
    path = tmp_path / f"x{suffix}"
    path.write_bytes(b"not a sound file" * 20)
    with pytest.raises(SignalInputError, match=rf"x\{suffix}: cannot read it as a sound file"):
        read_signal(path)
    with pytest.raises(SignalInputError, match=r"cannot read it as a sound file"):
        list_channels(path)


# ------------------------------------------------------------------------------ UFF 58


def _uff_record(name: str, x: np.ndarray, *, function: int = 1, fs: float = FS) -> dict:
    import pyuff

    record = pyuff.prepare_58(
        binary=0, id1=name, func_type=function, rsp_node=1, rsp_dir=3, ref_node=0, ref_dir=0,
        ord_data_type=4, num_pts=x.size, abscissa_spacing=1, abscissa_min=0.0,
        abscissa_inc=1 / fs, abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
        ordinate_spec_data_type=12, ordinate_axis_units_lab="m/s^2", orddenom_spec_data_type=0,
        z_axis_spec_data_type=0, data=x, x=np.arange(x.size) / fs,
    )  # fmt: skip
    return {key: value for key, value in record.items() if value is not None}


def _write_uff(path: Path, records: list[dict]) -> Path:
    import pyuff

    pyuff.UFF(str(path)).write_sets(records, mode="overwrite")
    return path


def test_uff58_time_records_are_channels_by_name_with_fs_from_the_increment(tmp_path):
    x = _x()
    path = _write_uff(tmp_path / "x.uff", [_uff_record("acc1", x), _uff_record("acc2", -x)])
    assert list_channels(path) == ["acc1", "acc2"]
    record = read_signal(path, channel="acc2")
    np.testing.assert_allclose(record.x, -x, rtol=1e-10)
    # the increment is printed to 6 digits: 1.95313e-04 s
    assert record.fs_hz == pytest.approx(FS, rel=5e-6)
    assert record.fs_source == "file attribute (abscissa increment of UFF record 'acc2')"
    agreed = read_signal(path, channel=1, fs=FS)
    assert agreed.fs_hz == FS and agreed.fs_source.startswith("given (agrees with the file")
    with pytest.raises(SignalInputError, match=r"but fs = 5130 Hz was given"):
        read_signal(path, channel="acc1", fs=5130.0)
    choose = r"2 function records; choose one with channel= \('acc1', 'acc2'\)"
    with pytest.raises(SignalInputError, match=choose):
        read_signal(path)


def test_a_uff58_record_that_is_not_a_time_record_is_refused(tmp_path):
    path = _write_uff(tmp_path / "x.unv", [_uff_record("h11", _x(), function=4)])
    with pytest.raises(
        SignalInputError, match=r"record 'h11' is a frequency response function .*not a time"
    ):
        read_signal(path)


def test_a_file_without_uff58_records_is_refused(tmp_path):
    path = tmp_path / "x.uff"
    path.write_text("    -1\n   151\nheader only\n    -1\n")
    with pytest.raises(SignalInputError, match=r"holds no data set 58 \(function\) records"):
        read_signal(path)
    assert list_channels(path) == []


# ------------------------------------------------------------------- stored time axes


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_a_stored_time_axis_is_uniform_to_its_storage_precision(tmp_path, dtype):
    path = tmp_path / "x.h5"
    n = 51200  # 10 s: float32 stamps are rounded to 1e-6 s there
    with h5py.File(path, "w") as f:
        f.create_dataset("acc", data=_x(n))
        f.create_dataset("time", data=(np.arange(n) / FS).astype(dtype))
    assert read_signal(path).fs_hz == pytest.approx(FS, rel=1e-9)


def test_a_stored_time_axis_with_a_late_sample_is_refused(tmp_path):
    path = tmp_path / "x.h5"
    t = np.arange(1000) / FS
    t[400:] += 1e-6  # a millionth of a second: far beyond float64 rounding
    with h5py.File(path, "w") as f:
        f.create_dataset("acc", data=_x())
        f.create_dataset("time_s", data=t)
    with pytest.raises(SignalInputError, match=r"time dataset '/time_s' is not uniformly sampled"):
        read_signal(path)
