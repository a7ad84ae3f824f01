"""A sweep as one dataset to train on: a chunked, compressed Zarr store and a Parquet manifest.

The store ``dataset.zarr`` holds every record's channels as one array ``signal``
(record × channel × time, float64, the very values of the HDF5 records), one chunk per
record (and per 2¹⁸ samples), Blosc/zstd-compressed, with the manifest's labels as
coordinates along ``record``: ``fault``, ``member``, ``stage``, ``speed_rpm``, ``load_nm``,
``snr_db`` (NaN for a noise-free record) and ``seed``; ``xarray.open_zarr`` reads it.

A store is written under the name ``dataset.zarr.partial`` with the attribute
``complete = false`` and a ``written`` flag per record, set after that record's samples;
it is renamed to ``dataset.zarr`` (``complete = true``) only once every record is in. A
sweep that stopped leaves the partial store, and its resume fills the records not flagged.
Only the sweep's own process writes the store, so no two writers meet in a chunk.

>>> import tempfile, epicycle
>>> from epicycle.workflows.sweep import SweepSpec, run_sweep
>>> spec = SweepSpec.checked(faults=[None, "missing_tooth:p1_1"], speeds_rpm=[700],
...                          loads_nm=[200], duration_s=0.1)
>>> with tempfile.TemporaryDirectory() as directory:
...     _ = run_sweep(epicycle.load_preset("li2017"), spec, directory, zarr=True)
...     data = open_dataset(directory)
...     shape, members = data.signal.shape, list(data.member.values)
>>> shape, members  # 2 records × 1 channel × 0.1 s at 5120 Hz
((2, 1, 512), ['none', 'p1'])
"""

from __future__ import annotations

import math
import shutil
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from epicycle.io.files import atomic_write
from epicycle.io.hdf5_layout import channel_key
from epicycle.io.response_file import read_response
from epicycle.optional import load_h5py, load_optional

__all__ = [
    "LABELS", "MANIFEST_PARQUET", "PARTIAL_STORE", "STORE", "RecordStore", "open_dataset",
    "write_manifest_parquet",
]  # fmt: skip

STORE = "dataset.zarr"
PARTIAL_STORE = "dataset.zarr.partial"
MANIFEST_PARQUET = "manifest.parquet"
#: The manifest's labels that are coordinates of the store along ``record``.
LABELS = ("fault", "member", "stage", "speed_rpm", "load_nm", "snr_db", "seed")
#: Samples per chunk along time at most: a long record is several chunks, read in parts.
CHUNK_SAMPLES = 2**18
_TEXT_LABELS = ("fault", "member", "stage")


def _zarr():
    return load_optional("zarr", "Zarr datasets", extra="dataset")


def _pyarrow():
    load_optional("pyarrow.parquet", "Parquet manifests", extra="dataset")
    return load_optional("pyarrow", "Parquet manifests", extra="dataset")


def _label_values(rows: Sequence[dict], label: str) -> np.ndarray:
    """One label of every row as an array: text, whole numbers (seed) or floats (NaN
    for a noise-free record's SNR, which the CSV manifest leaves empty)."""
    values = [row[label] for row in rows]
    if label in _TEXT_LABELS:
        return np.array(values, dtype=str)
    if label == "seed":
        return np.array(values, dtype=np.int64)
    return np.array([math.nan if v == "" else v for v in values], dtype=np.float64)


class RecordStore:
    """The Zarr store of a sweep's records, filled one record at a time.

    Parameters
    ----------
    directory
        The sweep's directory.
    rows
        The manifest rows of every record of the sweep, in order.
    channels
        The channels of each record, in order.
    fresh
        Start a new store even if one is there (a sweep run with ``force``).
    """

    def __init__(self, directory: Path, rows: Sequence[dict], channels: Sequence[str], *,
                 fresh: bool = False) -> None:  # fmt: skip
        self.directory = Path(directory)
        self.rows = list(rows)
        self.channels = list(channels)
        self.index = {row["record"]: i for i, row in enumerate(self.rows)}
        self.partial = self.directory / PARTIAL_STORE
        self.final = self.directory / STORE
        self._group: Any = None
        self._written = np.zeros(len(self.rows), dtype=bool)
        # imported now, not at the first record or at the end: after a Ctrl-C the sweep
        # must stop within seconds, and a first import on a busy machine can take more
        # (pyarrow imports pandas when it makes its first array: 1.5 s, 6 s under load)
        _zarr(), load_h5py("HDF5 records"), _pyarrow().array([0.0])
        if fresh:
            shutil.rmtree(self.partial, ignore_errors=True)
        elif self.partial.exists():  # newer than a complete store beside it (force)
            self._reopen()
        if not fresh and self._group is None and self._of_this_sweep(self.final, "r"):
            self._written[:] = True  # renamed only when whole

    def _of_this_sweep(self, path: Path, mode: str) -> Any:
        """The store at ``path`` opened if it holds this sweep's records and channels at
        its sampling, else None (another sweep's, or a store this code did not finish)."""
        if not path.exists():
            return None
        zarr = _zarr()
        try:
            group = zarr.open_group(path, mode=mode)
            same = (
                list(group["record"][:]) == list(self.index)
                and list(group["channel"][:]) == self.channels
                and group.attrs["fs_hz"] == float(self.rows[0]["fs_hz"])
                and group.attrs["duration_s"] == float(self.rows[0]["duration_s"])
            )
        except Exception:
            return None
        return group if same else None

    def _reopen(self) -> None:
        """Carry on with a partial store of this very sweep; start again if it is of
        another one (or unreadable)."""
        group = self._of_this_sweep(self.partial, "r+")
        if group is None:
            shutil.rmtree(self.partial)
            return
        self._group, self._written = group, np.asarray(group["written"][:], dtype=bool)

    @property
    def missing(self) -> list[str]:
        """The records not in the store yet."""
        return [row["record"] for row, done in zip(self.rows, self._written, strict=True)
                if not done]  # fmt: skip

    def _create(self, time_s: np.ndarray) -> None:
        zarr = _zarr()
        group = zarr.open_group(self.partial, mode="w", zarr_format=3)
        shape = (len(self.rows), len(self.channels), time_s.size)
        signal = group.create_array(
            "signal", shape=shape, dtype="f8", fill_value=np.nan,
            chunks=(1, len(self.channels), min(time_s.size, CHUNK_SAMPLES)),
            compressors=zarr.codecs.BloscCodec(cname="zstd", clevel=5, shuffle="shuffle"),
            dimension_names=("record", "channel", "time"),
        )  # fmt: skip
        signal.attrs["coordinates"] = " ".join((*LABELS, "written"))
        signal.attrs["description"] = "the channels of each record, as its HDF5 file holds them"

        def axis(name: str, values: np.ndarray, dim: str = "record") -> None:
            dtype = str if values.dtype.kind == "U" else values.dtype
            group.create_array(name, shape=values.shape, dtype=dtype,
                               dimension_names=(dim,))[:] = values  # fmt: skip

        axis("record", np.array(list(self.index), dtype=str))
        axis("channel", np.array(self.channels, dtype=str), "channel")
        axis("time", np.asarray(time_s, dtype=np.float64), "time")
        group["time"].attrs["units"] = "s"
        for label in LABELS:
            axis(label, _label_values(self.rows, label))
        group.create_array("written", shape=(len(self.rows),), dtype="bool", fill_value=False,
                           chunks=(1,), dimension_names=("record",))  # fmt: skip
        group.attrs.update({"complete": False, "fs_hz": float(self.rows[0]["fs_hz"]),
                            "duration_s": float(self.rows[0]["duration_s"])})  # fmt: skip
        # the partial store opens as the complete one does (xarray reads the consolidated
        # metadata); what changes as records come is data, the written flags included
        _consolidate(self.partial)
        self._group = group

    def add(self, path: Path) -> None:
        """Put the record file ``path`` (one of the sweep's) into the store."""
        data = read_response(path)
        if self._group is None:
            self._create(data["time_s"])
        i = self.index[path.name]
        samples = np.stack([data["channels"][channel_key(c)] for c in self.channels])
        self._group["signal"][i] = samples
        self._group["written"][i] = True  # after the samples: a flag means they are whole
        self._written[i] = True

    def finish(self) -> Path | None:
        """Mark the store complete and give it its final name, if every record is in;
        its path, or None while records are missing."""
        if self.missing:
            return None
        if self._group is not None:  # else it was complete already
            self._group.attrs["complete"] = True
            _consolidate(self.partial)
            shutil.rmtree(self.final, ignore_errors=True)
            self.partial.rename(self.final)
            self._group = None
        return self.final


def _consolidate(store: Path) -> None:
    """Write the consolidated metadata of ``store``: one read opens it."""
    zarr = _zarr()
    with warnings.catch_warnings():
        # consolidated metadata is an extension of Zarr 3 that zarr-python warns about;
        # xarray reads it, and warns when a store lacks it
        warnings.simplefilter("ignore", zarr.errors.ZarrUserWarning)
        zarr.consolidate_metadata(store)


def open_dataset(directory: str | Path) -> Any:
    """The complete Zarr store of the sweep in ``directory`` as an ``xarray.Dataset``
    (the labels as coordinates along ``record``), read lazily."""
    xarray = load_optional("xarray", "Zarr datasets", extra="dataset")
    return xarray.open_zarr(Path(directory) / STORE)


def write_manifest_parquet(path: Path, rows: Sequence[dict], columns: Sequence[str]) -> None:
    """The manifest as Parquet, written whole or not at all: the CSV's columns, the numbers
    typed, a noise-free record's ``snr_db`` null."""
    pa = _pyarrow()
    types = {"speed_rpm": pa.float64(), "load_nm": pa.float64(), "snr_db": pa.float64(),
             "seed": pa.int64(), "duration_s": pa.float64(), "fs_hz": pa.float64()}  # fmt: skip
    table = pa.table({
        c: pa.array([None if r[c] == "" else r[c] for r in rows], type=types.get(c, pa.string()))
        for c in columns
    })  # fmt: skip
    with atomic_write(path) as partial:
        pa.parquet.write_table(table, partial)
