"""Reading recorded vibration signals: text tables (CSV, TSV, TXT, also gzip-compressed),
WAV, FLAC, OGG, AIFF, MATLAB, HDF5, NumPy, TDMS and Universal File Format 58 files.

:func:`read_signal` picks the reader by the file's suffix and gives one channel as a
:class:`Record` with its sampling frequency, taken from the file where the format holds
one and from the ``fs`` argument otherwise; where both are there they must agree. The
record says where the rate and the channel came from. :func:`list_channels` tells what
``channel`` may be for a file. Every problem with the input raises
:class:`SignalInputError`, whose message names the file, the column, variable or value at
fault and what would be valid. ``docs/records.md`` has the whole story with a table of
file shapes and what comes of them.

Channels by format
------------------
CSV, TSV, TXT (plain or ``.gz``)
    A column name from the header row, or a 0-based column index (the time column
    counts). Without a header the columns are named ``"0"``, ``"1"``, …
WAV, FLAC, OGG, AIFF, NumPy ``.npy``
    A 0-based channel (column) index, as an int or a string such as ``"1"``.
MATLAB ``.mat`` (v5 and v7.3)
    A variable name, a struct field by dotted name (``data.acc1``), or ``name:col`` for
    one column of a 2-D variable.
HDF5
    For epicycle's own files a saved channel name such as ``rot_acc:r``; otherwise a
    dataset path such as ``run1/acc``, or one channel of a 2-D dataset: ``run1/data:1``
    (or ``1``, or a name its ``channel_names``/``columns``/… attribute gives, when it is
    the file's only dataset). Its time axis is the one its channel names do not count,
    else its longer one if clearly so (the record's ``channel_source`` says it was
    assumed); when neither is clearly time the channel says which: ``run1/data[:, 1]``
    (samples down axis 0) or ``run1/data[1, :]``.
TDMS
    ``group/channel``.
Universal File Format 58 (``.uff``, ``.unv``)
    A record's description (its ID line 1) or its 0-based index among the file's
    type-58 records.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from epicycle.io import audio, uff
from epicycle.io import hdf5_layout as layout
from epicycle.io.base import (
    _DAMAGED_FILE_ERRORS,
    _FS_AGREEMENT,
    _as_columns,
    _as_index,
    _by_name,
    _by_name_or_index,
    _Channel,
    _error,
    _file_fs,
    _is_vector,
    _listing,
    _numbered_column,
    _reading,
)
from epicycle.io.text import SUFFIXES as _TEXT_SUFFIXES
from epicycle.io.text import read_text, text_channels
from epicycle.io.timebase import TimeAxis, never_turns
from epicycle.optional import load_h5py
from epicycle.signal.checks import MIN_SAMPLES, SignalInputError, check_fs, check_samples

__all__ = [
    "MIN_SAMPLES",
    "SUPPORTED_SUFFIXES",
    "Record",
    "SignalInputError",
    "check_samples",
    "list_channels",
    "read_signal",
]

_TIME_DATASETS = ("time_s", "time")
_FS_VARIABLES = ("fs", "fs_hz", "sr", "sampling_rate", "sample_rate")
_FS_ATTRIBUTES = ("fs_hz", "fs", "sampling_rate", "sample_rate")
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_MATLAB_USERBLOCK = 512  # v7.3 files put the MATLAB header text before the HDF5 data
_MATLAB_NUMERIC = {"double", "single", "int8", "int16", "int32", "int64", "uint8", "uint16",
                   "uint32", "uint64"}  # fmt: skip


@dataclass(frozen=True)
class Record:
    """One channel of a recorded signal, with where its channel and rate came from.

    Attributes
    ----------
    x
        The samples, 1-D float64, in the file's units.
    fs_hz
        Sampling frequency (Hz).
    channel
        The channel's resolved name (see the module docstring for each format's names).
    path
        The file read.
    fs_source
        Where ``fs_hz`` came from: ``"given"`` (the ``fs`` argument, nothing in the file
        to check it against), ``"given (agrees with time column 'time_s' to its printed
        resolution)"``, ``"time column 'Time [ms]' (least-squares fit)"``, ``"file
        attribute 'wf_increment' of channel 'rig/acc'"``, ``"file variable 'Fs'"``, …
    channel_source
        Why this channel: ``"given"`` (the ``channel`` argument), else the reason it was
        taken unasked (``"the table's only signal column besides the time column
        'time_s'"``, ``"the file's only channel"``, …).
    metadata
        For epicycle's own HDF5 files the stored simulation metadata (gear set, faults,
        operating point, solver, …) with JSON text decoded; empty for other files.
    """

    x: NDArray[np.float64]
    fs_hz: float
    channel: str
    path: Path
    fs_source: str
    channel_source: str
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        """Length of the record (s): the number of samples times the sampling interval."""
        return self.x.size / self.fs_hz

    def __repr__(self) -> str:
        # The samples and the metadata (a simulator file's whole gear set) stay out: a repr
        # that fills a screen hides what it describes.
        return (
            f"Record({self.channel!r} of {self.path.name!r}, {self.x.size} samples at "
            f"{self.fs_hz:g} Hz ({self.duration_s:g} s))"
        )


@dataclass(frozen=True)
class _Format:
    channels: Callable[..., list[str]]
    read: Callable[..., _Channel]
    text: bool = False  # takes the delimiter and decimal options


# --------------------------------------------------------------------------- public API


def read_signal(
    path: str | Path,
    *,
    channel: str | int | None = None,
    fs: float | None = None,
    delimiter: str | None = None,
    decimal: str | None = None,
) -> Record:
    """Read one channel of a recorded signal file.

    Parameters
    ----------
    path
        The file; its suffix chooses the reader (see :data:`SUPPORTED_SUFFIXES`).
    channel
        Which channel (see the module docstring for each format). ``None`` takes the
        file's only signal (a text table's only column besides its time column, a file's
        only channel or array) or the default an epicycle HDF5 file names
        (``rot_acc:r`` for li2017); where there are several, the error lists them.
    fs
        Sampling frequency (Hz). Required where the file holds none (``.npy``, most
        ``.mat`` files, text tables without a named time column); where the file states
        one it must agree with it to 1e-6 relative, and a time column must lie within its
        printed resolution of a uniform grid at ``fs``.
    delimiter, decimal
        For text tables only: the column delimiter (``","``, ``";"``, ``"\\t"`` or
        ``"tab"``, ``"whitespace"``) and decimal mark (``"."`` or ``","``) when the
        rows cannot tell them.

    Returns
    -------
    Record
        The checked samples (see :func:`check_samples`) with their sampling frequency.

    Raises
    ------
    SignalInputError
        If the file is missing, of an unsupported type or unreadable, the channel is not
        in it, is its time axis or never turns (a counter or ramp), the sampling
        frequency is missing or contradicts the file, or the samples are unusable.
    """
    path = Path(path)
    reader = _format_of(path)
    found = reader.read(path, channel, **_text_options(path, reader, delimiter, decimal))
    fs_hz, fs_source = _resolve_fs(path, found, fs)
    try:
        x, _ = check_samples(found.x, fs_hz)
    except SignalInputError as exc:
        raise SignalInputError(f"{path}, channel {found.name!r}: {exc}") from None
    x = _own_samples(x)
    if never_turns(x):
        raise _error(
            path,
            f"channel {found.name!r} never turns over its {x.size} samples (a time axis, "
            "sample counter or ramp), not a vibration signal; choose another with channel=",
        )
    source = _channel_source(path, found, channel)
    if found.assumption:
        source += f" ({found.assumption})"
    return Record(x, fs_hz, found.name, path, fs_source, source, found.metadata)


def _own_samples(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """``x`` if it is a writeable array of its own memory, else a copy: a column viewed in
    a whole table (or a file's memory map) would keep all of it for as long as the record."""
    owner = x.base
    if owner is None or (
        isinstance(owner, np.ndarray)
        and owner.nbytes == x.nbytes
        and x.flags.c_contiguous
        and x.flags.writeable
    ):
        return x
    return x.copy()


def list_channels(
    path: str | Path, *, delimiter: str | None = None, decimal: str | None = None
) -> list[str]:
    """The channel names :func:`read_signal` accepts for ``path``, in file order (a text
    table's time column left out).

    Raises
    ------
    SignalInputError
        If the file is missing, of an unsupported type or unreadable.
    """
    path = Path(path)
    reader = _format_of(path)
    return reader.channels(path, **_text_options(path, reader, delimiter, decimal))


# ------------------------------------------------------------------- shared resolution


def _suffix(path: Path) -> str:
    """The suffix a reader is chosen by: ``.csv.gz`` for compressed text, else the last."""
    suffixes = [s.lower() for s in path.suffixes]
    if suffixes[-1:] == [".gz"] and len(suffixes) > 1:
        return "".join(suffixes[-2:])
    return path.suffix.lower()


def _format_of(path: Path) -> _Format:
    if not path.exists():
        raise _error(path, "no such file")
    if not path.is_file():
        raise _error(path, "not a file")
    suffix = _suffix(path)
    if suffix not in _FORMATS:
        raise _error(
            path,
            f"unsupported file type {suffix or '(no suffix)'!r}; supported: "
            f"{', '.join(SUPPORTED_SUFFIXES)}",
        )
    return _FORMATS[suffix]


def _text_options(
    path: Path, reader: _Format, delimiter: str | None, decimal: str | None
) -> dict[str, str | None]:
    if reader.text:
        return {"delimiter": delimiter, "decimal": decimal}
    if delimiter is not None or decimal is not None:
        raise _error(
            path,
            f"delimiter= and decimal= apply to text tables ({', '.join(_TEXT_SUFFIXES)}), "
            f"not to {_suffix(path)} files",
        )
    return {}


def _resolve_fs(path: Path, found: _Channel, given: float | None) -> tuple[float, str]:
    """The sampling frequency to use and where it came from (see ``Record.fs_source``)."""
    if given is not None:
        try:
            given = check_fs(given)
        except ValueError:
            raise _error(
                path, f"fs= must be a positive finite number (Hz), got {given!r}"
            ) from None
    if found.time is not None:
        return found.time.resolve(path, given)
    if found.fs_hz is None:
        if given is None:
            raise _error(path, f"{found.fs_missing}: fs= is required for this format")
        return given, "given"
    if given is None:
        return found.fs_hz, found.fs_origin
    if abs(given - found.fs_hz) > found.fs_tolerance * found.fs_hz:
        raise _error(
            path,
            f"the file's sampling frequency is {found.fs_hz:.10g} Hz ({found.fs_origin}) but "
            f"fs = {given:.10g} Hz was given; leave fs= out or give the file's value",
        )
    if found.fs_tolerance > _FS_AGREEMENT:  # the file's rate is rounded, the given one not
        return given, f"given (agrees with the {found.fs_origin} to its printed resolution)"
    return found.fs_hz, found.fs_origin


def _channel_source(path: Path, found: _Channel, asked: str | int | None) -> str:
    """Why ``found`` is the channel read (see ``Record.channel_source``)."""
    if asked is not None:
        return "given"
    if found.chosen is not None:
        return found.chosen
    # the readers that do not say take a file's only channel or the default it names
    only = len(_format_of(path).channels(path)) == 1
    return "the file's only channel" if only else "the default channel the file names"


def _fs_from_time(path: Path, t: NDArray, where: str) -> float:
    """fs from a stored time axis (seconds): the least-squares fit, checked for uniformity
    to the axis's storage precision."""
    return TimeAxis.stored(t, where).fit(path)


# ------------------------------------------------------------------------------- WAV


def _wav_channels(path: Path) -> list[str]:
    _, data = _load_wav(path)
    return [str(i) for i in range(1 if data.ndim == 1 else data.shape[1])]


def _read_wav(path: Path, channel: str | int | None) -> _Channel:
    rate, data = _load_wav(path)
    columns = data[:, np.newaxis] if data.ndim == 1 else data
    index = _numbered_column(path, columns, channel, "channel")
    x = _pcm_to_unit(columns[:, index])
    fs_hz = _file_fs(path, rate, "the WAV sample rate")
    return _Channel(x, str(index), fs_hz, fs_origin="file attribute (WAV sample rate)")


def _load_wav(path: Path) -> tuple[int, NDArray]:
    from scipy.io import wavfile

    with _reading(path, "WAV", _DAMAGED_FILE_ERRORS):
        return wavfile.read(path)


def _pcm_to_unit(x: NDArray) -> NDArray[np.float64]:
    """Integer PCM scaled to ±1 (8-bit PCM is unsigned around 128); floats as stored."""
    unit = x.astype(np.float64)  # scaled in place: one float64 copy of a long record
    if x.dtype.kind == "u":
        half = 2.0 ** (8 * x.dtype.itemsize - 1)
        unit -= half
        unit /= half
    elif x.dtype.kind == "i":
        # scipy gives 24-bit PCM left-justified in int32, so full scale is the dtype's
        unit /= 2.0 ** (8 * x.dtype.itemsize - 1)
    return unit


# ------------------------------------------------------------------------------ MATLAB


@dataclass(frozen=True)
class _MatContents:
    numeric: dict[str, NDArray]
    """Real numeric variables, samples × columns for vectors and 2-D arrays."""
    other: dict[str, str]
    """Every other variable, with what it is (char, struct, complex, 3-D, …)."""


def _mat_channels(path: Path) -> list[str]:
    names: list[str] = []
    for name, columns in _load_mat(path).numeric.items():
        if columns.size < 2:
            continue
        width = columns.shape[1]
        names += [name] if width == 1 else [f"{name}:{c}" for c in range(width)]
    return names


def _read_mat(path: Path, channel: str | int | None) -> _Channel:
    contents = _load_mat(path)
    name, column = _mat_variable(path, contents, channel)
    columns = contents.numeric[name]
    if column is None:
        if columns.shape[1] > 1:
            raise _error(
                path,
                f"variable {name!r} holds {columns.shape[1]} columns; choose one as "
                f"'{name}:<column>' (0 to {columns.shape[1] - 1})",
            )
        column, label = 0, name
    else:
        if not 0 <= column < columns.shape[1]:
            raise _error(
                path,
                f"variable {name!r} has {columns.shape[1]} column(s) (0 to "
                f"{columns.shape[1] - 1}), not {column}",
            )
        label = f"{name}:{column}"
    missing = f"the file has no sampling-frequency variable ({', '.join(_FS_VARIABLES)})"
    fs_hz, origin = _mat_fs(path, contents, name)
    return _Channel(columns[:, column], label, fs_hz, missing, fs_origin=origin)


def _mat_variable(
    path: Path, contents: _MatContents, channel: str | int | None
) -> tuple[str, int | None]:
    """The variable and column (``None`` for a plain name) ``channel`` selects."""
    arrays = [n for n, a in contents.numeric.items() if a.size > 1]
    if channel is None:
        if not arrays:
            held = [f"{n!r} ({'empty' if a.size == 0 else 'a scalar'})"
                    for n, a in contents.numeric.items()]  # fmt: skip
            held += [f"{n!r} ({what})" for n, what in contents.other.items()]
            raise _error(
                path,
                "the file holds no numeric array to read as a signal; its variables: "
                f"{', '.join(held) if held else 'none'}",
            )
        if len(arrays) > 1:
            raise _error(
                path,
                f"the file holds {len(arrays)} numeric arrays; choose a variable with channel= "
                f"(candidates: {_listing(arrays)})",
            )
        return arrays[0], None
    name, colon, column = str(channel).partition(":")
    if name in contents.other:
        raise _error(path, f"variable {name!r} is {contents.other[name]}, not a real numeric array")
    if name in contents.numeric and name not in arrays:
        what = "empty" if contents.numeric[name].size == 0 else "a scalar"
        raise _error(path, f"variable {name!r} is {what}, not a signal")
    fields = [n for n in arrays if n.startswith(f"{name}.")]
    if name not in arrays and fields:
        raise _error(
            path,
            f"{name!r} is a struct; choose one of its fields with channel= ({_listing(fields)})",
        )
    if name not in arrays:
        raise _error(path, f"no numeric array variable {name!r}; candidates: {_listing(arrays)}")
    if not colon:
        return name, None
    index = _as_index(column)
    if index is None:
        raise _error(path, f"{channel!r}: the column after ':' must be a 0-based integer")
    return name, index


def _mat_fs(path: Path, contents: _MatContents, channel: str) -> tuple[float | None, str]:
    """A sampling-frequency variable beside ``channel`` in its struct, or in a struct
    holding that one, up to the file's top level; and where it is."""
    parents = channel.split(".")[:-1]
    for depth in range(len(parents), -1, -1):
        scope = ".".join(parents[:depth])
        for name, value in contents.numeric.items():
            parent, _, leaf = name.rpartition(".")
            if parent == scope and leaf.lower() in _FS_VARIABLES and value.size == 1:
                return _file_fs(path, value.item(), f"variable {name!r}"), f"file variable {name!r}"
    return None, "the file"


def _load_mat(path: Path) -> _MatContents:
    if _is_hdf5(path):
        return _load_mat73(path)
    from scipy.io import loadmat
    from scipy.io.matlab import MatReadError

    errors = (*_DAMAGED_FILE_ERRORS, MatReadError, NotImplementedError)
    with _reading(path, "a MATLAB file", errors):
        variables = loadmat(path)
    contents = _MatContents({}, {})
    for name, value in variables.items():
        if not name.startswith("__"):
            _add_mat_variable(contents, name, value)
    return contents


def _add_mat_variable(contents: _MatContents, name: str, value: object) -> None:
    """``value`` as a numeric array or something else; a struct's fields as ``name.field``."""
    if isinstance(value, np.ndarray) and value.dtype.names:
        if value.size != 1:
            contents.other[name] = f"a struct array of shape {value.shape}"
            return
        record = value.reshape(-1)[0]
        for field_name in value.dtype.names:
            _add_mat_variable(contents, f"{name}.{field_name}", record[field_name])
    elif isinstance(value, np.ndarray) and value.dtype.kind in "iuf" and value.ndim <= 2:
        contents.numeric[name] = _as_columns(value)
    else:
        contents.other[name] = _describe(value)


def _describe(value: object) -> str:
    if not isinstance(value, np.ndarray):
        return f"a {type(value).__name__}"
    if value.dtype.kind in "iufc":
        kind = "complex" if value.dtype.kind == "c" else "numeric"
        return f"a {kind} array of shape {value.shape}"
    return f"a {value.dtype} array"


def _is_hdf5(path: Path) -> bool:
    with path.open("rb") as f:
        head = f.read(_MATLAB_USERBLOCK + len(_HDF5_SIGNATURE))
    return _HDF5_SIGNATURE in (head[: len(_HDF5_SIGNATURE)], head[_MATLAB_USERBLOCK:])


def _load_mat73(path: Path) -> _MatContents:
    """A MATLAB v7.3 file: HDF5 with each variable a root dataset, stored transposed, and
    each struct a group of its fields.

    A dataset or group without MATLAB's ``MATLAB_class`` attribute (a file written by
    h5py, not MATLAB) is read as what HDF5 says it is: a real numeric dataset of at most
    two dimensions is a numeric variable, a group a struct of its members.
    """
    h5py = _import_h5py()
    contents = _MatContents({}, {})

    def add(group, prefix: str) -> None:
        for name, item in group.items():
            if name.startswith("#"):  # MATLAB's internal references and subsystem
                continue
            label = f"{prefix}{name}"
            if item is None:
                contents.other[label] = "a broken link"
                continue
            matlab_class = layout.text(item.attrs.get("MATLAB_class", b"")) or None
            if isinstance(item, h5py.Group) and matlab_class in ("struct", None):
                add(item, f"{label}.")
            elif not isinstance(item, h5py.Dataset):
                contents.other[label] = f"a MATLAB {matlab_class}"
            elif (
                matlab_class in (*_MATLAB_NUMERIC, None)
                and "MATLAB_empty" not in item.attrs
                and item.dtype.kind in "iuf"
                and item.ndim <= 2
            ):
                contents.numeric[label] = _as_columns(np.asarray(item[()]).T)
            elif matlab_class is None:
                contents.other[label] = (
                    f"a dataset of shape {item.shape} and dtype {item.dtype} without a "
                    "MATLAB_class attribute"
                )
            else:
                contents.other[label] = f"a MATLAB {matlab_class}"

    with _reading(path, "a MATLAB v7.3 file", _DAMAGED_FILE_ERRORS):
        with h5py.File(path, "r") as f:
            add(f, "")
    return contents


# -------------------------------------------------------------------------------- HDF5


def _import_h5py():
    return load_h5py("HDF5 and MATLAB v7.3 recordings")


def _hdf5_channels(path: Path) -> list[str]:
    h5py = _import_h5py()
    with _reading(path, "HDF5", _DAMAGED_FILE_ERRORS):
        with h5py.File(path, "r") as f:
            if _is_epicycle_file(f):
                return list(f[layout.CHANNELS])
            tables = [_Table.of(name, d) for name, d in _table_datasets(f).items()]
            return [*_vector_datasets(f), *(c for t in tables for c in t.channel_names())]


def _read_hdf5(path: Path, channel: str | int | None) -> _Channel:
    h5py = _import_h5py()
    with _reading(path, "HDF5", _DAMAGED_FILE_ERRORS):
        with h5py.File(path, "r") as f:
            if _is_epicycle_file(f):
                return _read_epicycle_hdf5(path, f, channel)
            return _read_generic_hdf5(path, f, channel)


def _is_epicycle_file(f) -> bool:
    """A response written by :func:`epicycle.io.response_file.save_response`."""
    return layout.is_response(f.attrs, isinstance(f.get(layout.CHANNELS), _import_h5py().Group))


def _read_epicycle_hdf5(path: Path, f, channel: str | int | None) -> _Channel:
    names = list(f[layout.CHANNELS])
    default = f.attrs.get(layout.DEFAULT_CHANNEL)
    if channel is None and default in names:
        name = str(default)
    else:
        wanted = None if channel is None else layout.channel_key(str(channel))
        name = _by_name(path, names, wanted, "channel")
    fs_hz = _file_fs(path, f.attrs[layout.FS], f"attribute {layout.FS!r}")
    metadata = layout.decode_attributes(f.attrs)
    return _Channel(f[layout.CHANNELS][name][()], name, fs_hz, metadata=metadata)


def _numeric_datasets(f, shaped: Callable[[tuple[int, ...]], bool]) -> dict[str, Any]:
    """Every real numeric dataset of a shape ``shaped`` accepts that is not a time axis."""
    h5py = _import_h5py()
    found = {}

    def visit(name: str, item) -> None:
        if (
            isinstance(item, h5py.Dataset)
            and item.dtype.kind in "iuf"
            and shaped(item.shape)
            and name.rpartition("/")[2] not in _TIME_DATASETS
        ):
            found[name] = item

    f.visititems(visit)
    return found


def _vector_datasets(f) -> dict[str, Any]:
    """Every 1-D (or vector-shaped) real numeric dataset that is not a time axis, by path."""
    return _numeric_datasets(f, _is_vector)


def _table_datasets(f) -> dict[str, Any]:
    """Every 2-D real numeric dataset of several channels (neither axis of length 1)."""
    return _numeric_datasets(f, lambda shape: len(shape) == 2 and min(shape) > 1)


#: Attributes that name a 2-D dataset's channels, one name for each along its channel axis.
_NAME_ATTRIBUTES = ("channel_names", "channels", "column_names", "columns", "names", "labels")
#: A 2-D dataset's longer axis is taken as time when the shorter holds at most this many
#: channels and the longer is at least ``_TIME_AXIS_RATIO`` times as long; else neither
#: axis is clearly time, and the channel must say which (``data[:, 1]``, ``data[1, :]``).
_MAX_TABLE_CHANNELS = 64
_TIME_AXIS_RATIO = 16
#: ``data[:, 1]`` (samples down axis 0, column 1) or ``data[1, :]`` / ``data[1]`` (row 1).
_EXPLICIT_CHANNEL = re.compile(
    r"(?P<name>.+?)\[\s*(?::\s*,\s*(?P<column>\d+)|(?P<row>\d+)\s*(?:,\s*:\s*)?)\]"
)


@dataclass(frozen=True)
class _Table:
    """A 2-D dataset of channels and how it is oriented: ``time_axis`` 0 (samples down
    its columns) or 1, or ``None`` when neither axis is clearly time; ``assumed`` when
    the orientation is the length rule's, not the channel names'."""

    name: str
    dataset: Any
    names: list[str] | None
    time_axis: int | None
    assumed: bool

    @classmethod
    def of(cls, name: str, dataset) -> _Table:
        shape = dataset.shape
        names = None
        for key in _NAME_ATTRIBUTES:
            if key in dataset.attrs:
                labels = np.atleast_1d(dataset.attrs[key])
                names = [layout.text(label) for label in labels]
                break
        if names is not None and len(names) in shape and shape[0] != shape[1]:
            return cls(name, dataset, names, 1 - shape.index(len(names)), assumed=False)
        names = None  # names that fit neither axis name nothing
        short, long = sorted(shape)
        if short <= _MAX_TABLE_CHANNELS and long >= _TIME_AXIS_RATIO * short:
            return cls(name, dataset, None, int(np.argmax(shape)), assumed=True)
        return cls(name, dataset, None, None, assumed=False)

    @property
    def shape_words(self) -> str:
        return f"{self.name!r} is 2-D, shape {self.dataset.shape}"

    @property
    def width(self) -> int:
        assert self.time_axis is not None
        return self.dataset.shape[1 - self.time_axis]

    def channel_names(self) -> list[str]:
        """The channels as :func:`read_signal` names them (none when not oriented)."""
        if self.time_axis is None:
            return []
        return [f"{self.name}:{c}" for c in (self.names or range(self.width))]

    def refusal(self) -> str:
        """Why its channels cannot be read unasked, and what to pass."""
        if self.time_axis is None:
            rows, columns = self.dataset.shape
            return (
                f"{self.shape_words}: neither axis is clearly time (a time axis is at least "
                f"{_TIME_AXIS_RATIO} times as long as the other, which holds at most "
                f"{_MAX_TABLE_CHANNELS} channels); say which with channel= "
                f"'{self.name}[:, k]' (samples down axis 0, k from 0 to {columns - 1}) or "
                f"'{self.name}[k, :]' (samples along axis 1, k from 0 to {rows - 1})"
            )
        named = f", or a name: {_listing(self.names)}" if self.names else ""
        return (
            f"{self.shape_words}, {self.width} channels of {self.dataset.shape[self.time_axis]} "
            f"samples ({self._orientation_words()}); choose one with channel= "
            f"('{self.name}:k', k from 0 to {self.width - 1}{named})"
        )

    def _orientation_words(self) -> str:
        along = "down its columns" if self.time_axis == 0 else "along its rows"
        if self.assumed:
            return f"assumed: its longer axis is time, samples {along}"
        return f"samples {along}, as its channel names say"

    def read(self, path: Path, which: str | int) -> tuple[NDArray, str, str | None]:
        """Channel ``which`` (an index or a name), its name and the assumption made."""
        if self.time_axis is None:
            raise _error(path, self.refusal())
        labels = self.names or [str(i) for i in range(self.width)]
        index = _by_name_or_index(path, labels, which, "channel")
        label = f"{self.name}:{self.names[index] if self.names else index}"
        x = self.dataset[:, index] if self.time_axis == 0 else self.dataset[index, :]
        note = f"{self.shape_words}: {self._orientation_words()}" if self.assumed else None
        return np.asarray(x), label, note

    def read_explicit(self, path: Path, match: re.Match) -> tuple[NDArray, str]:
        """The column or row ``data[:, k]`` or ``data[k, :]`` names, as asked."""
        axis, index = (1, int(match["column"])) if match["column"] else (0, int(match["row"]))
        if index >= self.dataset.shape[axis]:
            raise _error(
                path,
                f"{self.shape_words}: its axis {axis} has {self.dataset.shape[axis]} entries "
                f"(0 to {self.dataset.shape[axis] - 1}), not {index}",
            )
        x = self.dataset[:, index] if axis == 1 else self.dataset[index, :]
        label = f"{self.name}[:, {index}]" if axis == 1 else f"{self.name}[{index}, :]"
        return np.asarray(x), label


def _read_generic_hdf5(path: Path, f, channel: str | int | None) -> _Channel:
    datasets = _vector_datasets(f)
    tables = {name: _Table.of(name, d) for name, d in _table_datasets(f).items()}
    wanted = None if channel is None else str(channel).strip("/")
    if tables and wanted not in datasets:
        found = _table_channel(path, f, tables, wanted, datasets)
        if found is not None:
            fs_hz, origin = _hdf5_fs(path, f, found[3], found[0].size)
            return _Channel(*found[:2], fs_hz, _hdf5_fs_missing(found[1]), fs_origin=origin,
                            assumption=found[2])  # fmt: skip
    if wanted is not None and wanted not in datasets and wanted in f:
        item = f[wanted]
        if isinstance(item, _import_h5py().Dataset):
            what = f"has shape {item.shape} and dtype {item.dtype}"
        else:
            what = "is a group"
        raise _error(
            path,
            f"{wanted!r} {what}; a channel is a 1-D numeric dataset; the file's: "
            f"{_listing(list(datasets))}",
        )
    name = _by_name(path, list(datasets), wanted, "1-D numeric dataset")
    dataset = datasets[name]
    x = np.asarray(dataset[()]).ravel()
    fs_hz, origin = _hdf5_fs(path, f, dataset, x.size)
    return _Channel(x, name, fs_hz, _hdf5_fs_missing(name), fs_origin=origin)


def _hdf5_fs_missing(name: str) -> str:
    return (
        f"no {'/'.join(_FS_ATTRIBUTES)} attribute on {name!r}, its groups or the file, no "
        f"scalar {'/'.join(_FS_VARIABLES)} dataset in them and no "
        f"{'/'.join(_TIME_DATASETS)} dataset beside it"
    )


def _table_channel(
    path: Path, f, tables: dict[str, _Table], wanted: str | None, vectors: dict[str, Any]
) -> tuple[NDArray, str, str | None, Any] | None:
    """The channel ``wanted`` names in one of the 2-D datasets ``tables`` (samples, name,
    the assumption made, the dataset), or ``None`` if it names none of them (the 1-D
    datasets ``vectors`` are then read by their own rules); refused when it cannot be read
    as asked or, unasked, when a 1-D dataset is not the file's only channel."""
    if wanted is None:
        if not vectors:
            raise _error(path, "; ".join(t.refusal() for t in tables.values()))
        listed = [*vectors, *(c for t in tables.values() for c in t.channel_names())]
        if len(listed) == len(vectors):
            return None
        _by_name(path, listed, None, "channel")  # several: refused, listing them
    explicit = _EXPLICIT_CHANNEL.fullmatch(wanted)
    if explicit and explicit["name"].strip("/") in tables:
        table = tables[explicit["name"].strip("/")]
        x, label = table.read_explicit(path, explicit)
        return x, label, None, table.dataset
    name, colon, which = wanted.rpartition(":")
    if wanted in tables:
        raise _error(path, tables[wanted].refusal())
    if colon and name.strip("/") in tables:
        table = tables[name.strip("/")]
    elif len(tables) == 1 and not vectors:  # a bare index or name: the one table's
        table, which = next(iter(tables.values())), wanted
    elif wanted in f:  # a group or a dataset of no channels: the caller says what it is
        return None
    else:
        listed = [*vectors, *(c for t in tables.values() for c in t.channel_names())]
        raise _error(path, f"no channel {wanted!r}; channels: {_listing(listed)}")
    x, label, note = table.read(path, which)
    return x, label, note, table.dataset


def _hdf5_fs(path: Path, f, dataset, n_samples: int) -> tuple[float | None, str]:
    """fs and where it is: an attribute of the dataset, else an attribute or a scalar
    dataset of a group holding it (the nearest first, as the structs of a MAT file are
    searched, up to the file's root), else a time dataset beside it."""
    h5py = _import_h5py()
    for key in _FS_ATTRIBUTES:
        if key in dataset.attrs:
            where = f"attribute {key!r} of dataset {dataset.name!r}"
            return _file_fs(path, dataset.attrs[key], where), where
    group = dataset.parent
    while True:
        owner = "the file" if group.name == "/" else f"group {group.name!r}"
        for key in _FS_ATTRIBUTES:
            if key in group.attrs:
                where = f"attribute {key!r} of {owner}"
                return _file_fs(path, group.attrs[key], where), where
        for key, item in group.items():
            if (key.lower() in _FS_VARIABLES and isinstance(item, h5py.Dataset)
                    and item.size == 1 and item.dtype.kind in "iuf"):  # fmt: skip
                where = f"dataset {item.name!r}"
                return _file_fs(path, item[()], where), where
        if group.name == "/":
            break
        group = group.parent
    for key in _TIME_DATASETS:
        time = dataset.parent.get(key)
        if isinstance(time, _import_h5py().Dataset):
            t = np.asarray(time[()]).ravel()
            if t.size != n_samples:
                raise _error(
                    path,
                    f"time dataset {time.name!r} has {t.size} values but {dataset.name!r} has "
                    f"{n_samples} samples",
                )
            where = f"time dataset {time.name!r}"
            return _fs_from_time(path, t, where), f"{where} (least-squares fit)"
    return None, "the file"


# ------------------------------------------------------------------------------- NumPy


def _npy_channels(path: Path) -> list[str]:
    return [str(i) for i in range(_load_npy(path).shape[1])]


def _read_npy(path: Path, channel: str | int | None) -> _Channel:
    columns = _load_npy(path)
    index = _numbered_column(path, columns, channel, "column")
    return _Channel(columns[:, index], str(index), None, "a .npy file holds no sampling frequency")


def _load_npy(path: Path) -> NDArray:
    """The array as samples × columns."""
    with _reading(path, "a NumPy .npy file", _DAMAGED_FILE_ERRORS):
        arr = np.load(path, allow_pickle=False)
    if not isinstance(arr, np.ndarray) or arr.ndim not in (1, 2):
        shape = getattr(arr, "shape", None)
        raise _error(path, f"the array must be 1-D or 2-D (samples × channels), got shape {shape}")
    return _as_columns(arr)


# -------------------------------------------------------------------------------- TDMS


@contextmanager
def _tdms_channels_of(path: Path, *, with_data: bool) -> Iterator[dict[str, Any]]:
    """The file's channels by ``group/channel``, open for reading their data one at a time
    if ``with_data`` (npTDMS's streaming mode: only the channel read is loaded)."""
    try:
        from nptdms import TdmsFile
    except ImportError:  # pragma: no cover - depends on the installation
        raise ImportError("reading TDMS needs npTDMS: pip install 'epicycle[io]'") from None
    read = TdmsFile.open if with_data else TdmsFile.read_metadata
    # the file opened here, not by npTDMS, which leaves it open when the file is no TDMS
    with _reading(path, "TDMS", _DAMAGED_FILE_ERRORS), path.open("rb") as file:
        tdms = read(file)
        yield {f"{g.name}/{c.name}": c for g in tdms.groups() for c in g.channels()}


def _tdms_channels(path: Path) -> list[str]:
    with _tdms_channels_of(path, with_data=False) as channels:
        return list(channels)


def _read_tdms(path: Path, channel: str | int | None) -> _Channel:
    with _tdms_channels_of(path, with_data=True) as channels:
        name = _by_name(path, list(channels), channel, "channel")
        found = channels[name]
        increment = found.properties.get("wf_increment")
        x = found[:]
    fs_hz = None
    if increment is not None:
        step = _file_fs(path, increment, f"wf_increment of channel {name!r}")
        fs_hz = 1.0 / step
    missing = f"channel {name!r} has no wf_increment property"
    origin = f"file attribute 'wf_increment' of channel {name!r}"
    return _Channel(x, name, fs_hz, missing, fs_origin=origin)


_FORMATS: dict[str, _Format] = {
    **{suffix: _Format(text_channels, read_text, text=True) for suffix in _TEXT_SUFFIXES},
    ".wav": _Format(_wav_channels, _read_wav),
    **{suffix: _Format(audio.channels, audio.read) for suffix in audio.SUFFIXES},
    ".mat": _Format(_mat_channels, _read_mat),
    ".h5": _Format(_hdf5_channels, _read_hdf5),
    ".hdf5": _Format(_hdf5_channels, _read_hdf5),
    ".npy": _Format(_npy_channels, _read_npy),
    ".tdms": _Format(_tdms_channels, _read_tdms),
    **{suffix: _Format(uff.channels, uff.read) for suffix in uff.SUFFIXES},
}

SUPPORTED_SUFFIXES = tuple(_FORMATS)
"""File suffixes :func:`read_signal` reads (matched case-insensitively)."""
