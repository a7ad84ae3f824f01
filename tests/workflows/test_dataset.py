"""A sweep's Zarr store and Parquet manifest: complete only when every record is in, filled
by a resume, labels as coordinates, typed columns."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import xarray as xr

from epicycle.io.response_file import save_response
from epicycle.workflows.dataset import (
    PARTIAL_STORE,
    STORE,
    RecordStore,
    open_dataset,
    write_manifest_parquet,
)

CHANNELS = ["rot_acc:r"]
#: Two records' manifest rows, one noise-free and healthy, one noisy and damaged.
ROWS = [
    {"record": "a.h5", "fault": "healthy", "member": "none", "stage": "none", "speed_rpm": 700.0,
     "load_nm": 200.0, "snr_db": "", "seed": 0, "duration_s": 1.0, "fs_hz": 4.0,
     "channels": "rot_acc:r"},
    {"record": "b.h5", "fault": "missing_tooth:p1_1", "member": "p1", "stage": "1",
     "speed_rpm": 700.0, "load_nm": 200.0, "snr_db": 10.0, "seed": 1, "duration_s": 1.0,
     "fs_hz": 4.0, "channels": "rot_acc:r"},
]  # fmt: skip
SAMPLES = {"a.h5": np.array([0.1, -0.2, 0.3, -0.4]), "b.h5": np.array([1.5, 2.5, -3.5, 1e-9])}


def _record(directory, name):
    """A record file as the sweep writes one, with :data:`SAMPLES` as its channel."""
    path = directory / name
    save_response(path, np.arange(4) / 4.0, {CHANNELS[0]: SAMPLES[name]},
                  default_channel=CHANNELS[0], metadata={})  # fmt: skip
    return path


def test_a_store_is_complete_only_when_every_record_is_in_and_a_resume_fills_it(tmp_path):
    store = RecordStore(tmp_path, ROWS, CHANNELS)
    store.add(_record(tmp_path, "a.h5"))
    assert store.finish() is None  # b is missing
    assert not (tmp_path / STORE).exists()
    # opened as the complete one is: no warning of missing consolidated metadata (every
    # warning is an error here), the records written so far flagged
    partial = xr.open_zarr(tmp_path / PARTIAL_STORE)
    assert partial.attrs["complete"] is False
    assert list(partial.written.values) == [True, False]
    resumed = RecordStore(tmp_path, ROWS, CHANNELS)  # as the sweep's resume opens it
    assert resumed.missing == ["b.h5"]
    resumed.add(_record(tmp_path, "b.h5"))
    assert resumed.finish() == tmp_path / STORE
    assert not (tmp_path / PARTIAL_STORE).exists()
    data = open_dataset(tmp_path)
    assert data.attrs["complete"] is True
    assert data.signal.dims == ("record", "channel", "time")
    np.testing.assert_array_equal(data.signal.sel(channel="rot_acc:r").values,
                                  np.stack([SAMPLES["a.h5"], SAMPLES["b.h5"]]))  # fmt: skip
    np.testing.assert_array_equal(data.time.values, np.arange(4) / 4.0)
    assert list(data.member.values) == ["none", "p1"]
    assert list(data.stage.values) == ["none", "1"]  # "no fault" said alike in every label
    assert list(data.seed.values) == [0, 1]
    np.testing.assert_array_equal(data.snr_db.values, [np.nan, 10.0])
    assert set(data.coords) >= {"fault", "member", "stage", "speed_rpm", "load_nm", "snr_db"}
    # and a complete store is kept as it is
    assert RecordStore(tmp_path, ROWS, CHANNELS).missing == []


def test_a_partial_store_of_another_sweep_is_made_again(tmp_path):
    RecordStore(tmp_path, ROWS, CHANNELS).add(_record(tmp_path, "a.h5"))
    other = [{**row, "record": f"other_{row['record']}"} for row in ROWS]
    store = RecordStore(tmp_path, other, CHANNELS)
    assert store.missing == ["other_a.h5", "other_b.h5"]
    assert not (tmp_path / PARTIAL_STORE).exists()


def test_a_fresh_store_replaces_a_complete_one_only_when_it_is_complete(tmp_path):
    first = RecordStore(tmp_path, ROWS, CHANNELS)
    for name in SAMPLES:
        first.add(_record(tmp_path, name))
    first.finish()
    fresh = RecordStore(tmp_path, ROWS, CHANNELS, fresh=True)  # a sweep run with force
    assert fresh.missing == ["a.h5", "b.h5"]
    fresh.add(tmp_path / "a.h5")
    assert fresh.finish() is None
    assert (tmp_path / STORE).exists()  # the old one stays until the new one is whole


def test_a_resume_after_an_interrupted_overwrite_fills_the_new_store_not_the_old(tmp_path):
    first = RecordStore(tmp_path, ROWS, CHANNELS)
    for name in SAMPLES:
        first.add(_record(tmp_path, name))
    first.finish()
    other = [{**row, "record": f"other_{row['record']}"} for row in ROWS]
    for row in other:
        (tmp_path / row["record"]).write_bytes((tmp_path / row["record"][6:]).read_bytes())
    overwrite = RecordStore(tmp_path, other, CHANNELS, fresh=True)  # another sweep, force
    overwrite.add(tmp_path / "other_a.h5")  # then Ctrl-C
    resumed = RecordStore(tmp_path, other, CHANNELS)
    assert resumed.missing == ["other_b.h5"]
    resumed.add(tmp_path / "other_b.h5")
    resumed.finish()
    assert list(open_dataset(tmp_path).record.values) == ["other_a.h5", "other_b.h5"]


def test_a_complete_store_of_another_sweep_is_not_taken_for_this_one(tmp_path):
    first = RecordStore(tmp_path, ROWS, CHANNELS)
    for name in SAMPLES:
        first.add(_record(tmp_path, name))
    first.finish()
    longer = [{**row, "duration_s": 2.0} for row in ROWS]
    assert RecordStore(tmp_path, longer, CHANNELS).missing == ["a.h5", "b.h5"]


def test_the_parquet_manifest_has_the_columns_of_the_csv_typed(tmp_path):
    path = tmp_path / "manifest.parquet"
    write_manifest_parquet(path, ROWS, list(ROWS[0]))
    table = pq.read_table(path)
    assert table.column_names == list(ROWS[0])
    assert table.column("snr_db").to_pylist() == [None, 10.0]  # noise-free: null
    assert table.schema.field("seed").type == pa.int64()
    assert table.schema.field("speed_rpm").type == pa.float64()
    assert table.column("member").to_pylist() == ["none", "p1"]
    assert table.column("stage").to_pylist() == ["none", "1"]  # not a null
    assert not list(tmp_path.glob(".*partial*"))
