"""Simulated responses in files: HDF5 (MATLAB- and h5py-readable) and CSV.

The functions work on plain data (arrays, names, a metadata dict), so that this layer
needs nothing of the simulator; :meth:`epicycle.dynamics.response.Response.save` and
:meth:`~epicycle.dynamics.response.Response.load` turn a response into that data and
back. The HDF5 names are those of :mod:`epicycle.io.hdf5_layout`.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from epicycle.io import hdf5_layout as layout
from epicycle.io.files import (
    OutputFileError,
    ResultFileError,
    atomic_hdf5,
    atomic_write,
    check_output_path,
)
from epicycle.optional import load_h5py

__all__ = [
    "BLOCK_SAMPLES", "HDF5_SUFFIXES", "SUFFIXES", "ResponseWriter", "read_response",
    "save_response", "stream_response",
]  # fmt: skip

SUFFIXES = (".h5", ".hdf5", ".csv")
HDF5_SUFFIXES = (".h5", ".hdf5")
#: The datasets of a response's states (with :data:`~epicycle.io.hdf5_layout.DOF_LABELS`
#: and :data:`~epicycle.io.hdf5_layout.MESH_NAMES` labelling their columns).
STATES = (layout.DISPLACEMENT, layout.VELOCITY, layout.ACCELERATION, layout.MESH_FORCE)
#: Samples in one HDF5 chunk of a streamed file's time and channel datasets (512 kB), and
#: in one block of :meth:`ResponseWriter.blocks` by default.
BLOCK_SAMPLES = 65536
# The chunks of a streamed file's state datasets hold up to 1 MB (li2017: 3360 rows of its
# 39 DOF), and the chunk cache of each dataset two of them: the chunk being filled must stay
# in it, or HDF5 would compress and rewrite it at every write into it; a larger cache would
# only fill up with chunks already complete.
_STATE_CHUNK_BYTES = 2**20
_CHUNK_CACHE_BYTES = 2 * 2**20


def save_response(
    path: str | Path,
    time_s: NDArray[np.float64],
    channels: Mapping[str, NDArray[np.float64]],
    *,
    default_channel: str,
    metadata: Mapping[str, Any],
    states: Mapping[str, Any] | None = None,
    overwrite: bool = False,
) -> Path:
    """Write a response to ``path`` by its suffix, whole or not at all
    (:func:`~epicycle.io.files.atomic_write`).

    HDF5: ``time_s``, one dataset per channel under ``channels/``, the states when given
    (``states`` maps :data:`STATES`, ``dof_labels`` and ``mesh_names`` to their values;
    they take 40 values a sample for li2017: 2.7 GB for 10 minutes), and ``metadata`` as
    root attributes, with ``default_channel`` (or the first channel, if that one is not
    saved) as the channel a reader takes when not told. CSV: a header row, ``time_s`` then
    one column per channel.

    Raises
    ------
    OutputFileError
        If ``path`` has another suffix, exists and ``overwrite`` is false, or cannot be
        written (see :func:`~epicycle.io.files.check_output_path`); nothing is left under
        its name.
    """
    path = check_output_path(path, overwrite=overwrite, suffixes=SUFFIXES)
    names = list(channels)
    if path.suffix.lower() == ".csv":
        table = np.column_stack([time_s, *channels.values()])
        with atomic_write(path, expected_bytes=17 * table.size) as partial:
            np.savetxt(partial, table, delimiter=",", header=",".join([layout.TIME, *names]),
                       comments="", fmt="%.10g")  # fmt: skip
        return path
    size = np.asarray(time_s).nbytes + sum(np.asarray(x).nbytes for x in channels.values())
    size += sum(np.asarray(states[key]).nbytes for key in STATES) if states else 0
    with atomic_hdf5(path, expected_bytes=size) as f:
        f.attrs[layout.FORMAT] = layout.RESPONSE
        f.attrs[layout.FORMAT_VERSION_ATTRIBUTE] = layout.FORMAT_VERSION
        f.create_dataset(layout.TIME, data=time_s)
        if states is not None:
            _write_states(f, states)
        group = f.create_group(layout.CHANNELS)
        f.attrs[layout.DEFAULT_CHANNEL] = default_channel if default_channel in names else names[0]
        for name, values in channels.items():
            group.create_dataset(layout.channel_key(name), data=values)
        for key, value in metadata.items():
            f.attrs[key] = layout.encode_attribute(value)
    return path


def _write_states(f, states: Mapping[str, Any]) -> None:
    for key in STATES:
        f.create_dataset(key, data=states[key], compression="gzip")
        f[key].attrs[layout.UNITS] = layout.STATE_UNITS[key]
    for key in (layout.DOF_LABELS, layout.MESH_NAMES):
        f.create_dataset(key, data=np.array(states[key], dtype="S"))


@contextmanager
def stream_response(
    path: str | Path,
    *,
    samples: int,
    channels: Sequence[str],
    default_channel: str,
    states: Mapping[str, Sequence[str]] | None = None,
    scratch_bytes: int = 0,
    overwrite: bool = False,
) -> Iterator[ResponseWriter]:
    """A response file filled as a run goes, whole or not at all.

    The file is the one :func:`save_response` writes (the same datasets, attributes and
    readers), but its datasets are created at their final size, chunked, in a temporary
    file beside ``path`` (:func:`~epicycle.io.files.partial_name`) that the
    :class:`ResponseWriter` fills with :meth:`~ResponseWriter.write` as the samples come;
    it is renamed to ``path`` when the block ends without an error, with every sample
    written and the metadata set, and removed otherwise (a crash that kills the process
    leaves it under its hidden ``….partial.h5`` name, never under ``path``). Before
    anything is written, the free space of the directory is checked against the file's
    size (its uncompressed size: the states are gzip-compressed as :func:`save_response`
    does, so the file ends smaller).

    Parameters
    ----------
    samples
        Samples of the record.
    channels, default_channel
        The channels, and the one a reader takes when not told.
    states
        :data:`~epicycle.io.hdf5_layout.DOF_LABELS` and
        :data:`~epicycle.io.hdf5_layout.MESH_NAMES` to their labels, to write the states
        too (``None``: channels only).
    scratch_bytes
        What the run writes besides, in temporary files in the same directory, checked
        with the file's size.
    overwrite
        Replace a file already at ``path`` (else refused).

    Raises
    ------
    OutputFileError
        If ``path`` has another suffix than an HDF5 one, exists and ``overwrite`` is false,
        or cannot be written (see
        :func:`~epicycle.io.files.check_output_path`), or its directory has less free space
        than the file needs (the message names both).

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> target = Path(tempfile.mkdtemp()) / "record.h5"
    >>> with stream_response(target, samples=4, channels=["x"], default_channel="x") as out:
    ...     out.write(0, np.arange(2) / 10.0, {"x": np.array([1.0, 2.0])})
    ...     out.write(2, np.arange(2, 4) / 10.0, {"x": np.array([3.0, 4.0])})
    ...     out.set_metadata({"fs_hz": 10.0})
    >>> read_response(target)["channels"]["x"]
    array([1., 2., 3., 4.])
    """
    path = check_output_path(path, overwrite=overwrite, suffixes=HDF5_SUFFIXES)
    h5py = load_h5py("HDF5 output files")
    columns = 0
    if states is not None:
        dofs, meshes = len(states[layout.DOF_LABELS]), len(states[layout.MESH_NAMES])
        columns = 3 * dofs + meshes
    size = 8 * samples * (1 + len(channels) + columns)
    # the chunk indices, the attributes and the labels: ~1 % and a margin
    size += size // 100 + 2**20 + scratch_bytes
    with atomic_write(path, expected_bytes=size) as partial:
        with h5py.File(partial, "w", rdcc_nbytes=_CHUNK_CACHE_BYTES) as f:
            writer = ResponseWriter(f, samples, channels, default_channel, states)
            yield writer
            writer.finish(path)


class ResponseWriter:
    """The open file of :func:`stream_response`: its datasets filled in order of time."""

    def __init__(self, f, samples: int, channels: Sequence[str], default_channel: str,
                 states: Mapping[str, Sequence[str]] | None) -> None:  # fmt: skip
        self._file = f
        self.samples = samples
        self._written = 0
        self._metadata: Mapping[str, Any] | None = None
        names = list(channels)
        f.attrs[layout.FORMAT] = layout.RESPONSE
        f.attrs[layout.FORMAT_VERSION_ATTRIBUTE] = layout.FORMAT_VERSION
        chunk = (min(samples, BLOCK_SAMPLES),)
        self._time = f.create_dataset(layout.TIME, (samples,), float, chunks=chunk)
        group = f.create_group(layout.CHANNELS)
        f.attrs[layout.DEFAULT_CHANNEL] = default_channel if default_channel in names else names[0]
        self._channels = {
            name: group.create_dataset(layout.channel_key(name), (samples,), float, chunks=chunk)
            for name in names
        }
        self._states = {}
        if states is not None:
            widths = {layout.DISPLACEMENT: len(states[layout.DOF_LABELS]),
                      layout.MESH_FORCE: len(states[layout.MESH_NAMES])}  # fmt: skip
            for key in STATES:
                width = widths.get(key, widths[layout.DISPLACEMENT])
                rows = max(1, min(samples, _STATE_CHUNK_BYTES // (8 * width)))
                self._states[key] = f.create_dataset(
                    key, (samples, width), float, chunks=(rows, width), compression="gzip"
                )
                self._states[key].attrs[layout.UNITS] = layout.STATE_UNITS[key]
            for key in (layout.DOF_LABELS, layout.MESH_NAMES):
                f.create_dataset(key, data=np.array(states[key], dtype="S"))

    @property
    def channels(self) -> tuple[str, ...]:
        return tuple(self._channels)

    def write(self, start: int, time_s: NDArray[np.float64],
              channels: Mapping[str, NDArray[np.float64]],
              states: Mapping[str, NDArray[np.float64]] | None = None) -> None:  # fmt: skip
        """Samples ``start`` onwards: their times, every channel, and the states if the file
        has them (:data:`STATES` to arrays of samples × columns). Samples come in order,
        each once."""
        if start != self._written:
            raise ValueError(f"samples must come in order: got {start}, expected {self._written}")
        if set(channels) != set(self._channels) or (states is None) != (not self._states):
            raise ValueError("write: every channel, and the states if the file has them")
        stop = start + len(time_s)
        self._time[start:stop] = time_s
        for name, values in channels.items():
            self._channels[name][start:stop] = values
        for key, dataset in self._states.items():
            dataset[start:stop] = states[key]
        self._written = stop

    def blocks(self, name: str, size: int = BLOCK_SAMPLES) -> Iterator[tuple[int, NDArray]]:
        """A written channel in blocks of ``size`` samples: (first sample, values)."""
        dataset = self._channels[name]
        for start in range(0, self._written, size):
            yield start, dataset[start : min(self._written, start + size)]

    def rewrite(self, name: str, start: int, values: NDArray[np.float64]) -> None:
        """Replace samples ``start`` onwards of a written channel (noise added after the
        run, say)."""
        if start + len(values) > self._written:
            raise ValueError(f"rewrite: samples beyond the {self._written} written")
        self._channels[name][start : start + len(values)] = values

    def set_metadata(self, metadata: Mapping[str, Any]) -> None:
        """The root attributes (as :func:`save_response` takes them), written at the end."""
        self._metadata = dict(metadata)

    def finish(self, path: Path) -> None:
        if self._written != self.samples or self._metadata is None:
            raise OutputFileError(
                f"cannot write {path}: the run ended with {self._written} of {self.samples} "
                f"samples{'' if self._metadata is not None else ' and no metadata'}"
            )
        for key, value in self._metadata.items():
            self._file.attrs[key] = layout.encode_attribute(value)


def read_response(path: str | Path) -> dict[str, Any]:
    """What :func:`save_response` wrote to an HDF5 file, as plain data.

    Returns
    -------
    dict
        ``time_s``, ``channels`` (name to array, names as stored), ``default_channel``,
        ``metadata`` (the root attributes decoded) and ``states`` (``None`` for a file
        saved without them, else as :func:`save_response` takes them, labels as tuples of
        ``str``).

    Raises
    ------
    ResultFileError
        If ``path`` is not an HDF5 response written by epicycle (a CSV holds only channels:
        read those with :func:`epicycle.io.read_signal`).
    """
    path = Path(path)
    if path.suffix.lower() not in HDF5_SUFFIXES:
        raise ResultFileError(
            f"{path}: only HDF5 responses ({', '.join(HDF5_SUFFIXES)}) can be loaded; a "
            f"{path.suffix or '(no suffix)'!r} file holds only channels: read them with "
            "epicycle.io.read_signal"
        )
    h5py = load_h5py("HDF5 files")
    if not path.is_file():
        raise ResultFileError(f"{path}: no such file")
    with h5py.File(path, "r") as f:
        group = f.get(layout.CHANNELS)
        if not layout.is_response(f.attrs, isinstance(group, h5py.Group)):
            raise ResultFileError(f"{path}: not a response written by epicycle")
        data = {
            "time_s": f[layout.TIME][()],
            "channels": {name: group[name][()] for name in group},
            "default_channel": layout.text(f.attrs[layout.DEFAULT_CHANNEL]),
            "metadata": layout.decode_attributes(f.attrs),
            "states": None,
        }
        if all(key in f for key in STATES):
            states: dict[str, Any] = {key: f[key][()] for key in STATES}
            for key in (layout.DOF_LABELS, layout.MESH_NAMES):
                states[key] = tuple(layout.text(x) for x in f[key][()])
            data["states"] = states
    return data
