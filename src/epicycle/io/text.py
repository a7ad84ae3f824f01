"""Text tables: CSV, TSV and whitespace-separated text, plain or gzip-compressed.

The delimiter (``,`` ``;`` tab or runs of whitespace) and the decimal mark (``.`` or ``,``
as European spreadsheets write) are found from the rows, and may be forced with
``delimiter=`` and ``decimal=``; rows that read two ways are refused rather than guessed.
A first row that is not numbers is the header (a second such row its units, as DAQ
exports write them), and a ``#`` comment above the rows is the header where it names
every column (``numpy.savetxt`` writes it so). The time column is found by its name, or
without a header by increasing evenly (:mod:`epicycle.io.timebase`), and is never a
channel; a column that never turns (a counter or ramp) is never taken unasked.
"""

from __future__ import annotations

import codecs
import gzip
import itertools
import re
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from epicycle.io.base import _by_name_or_index, _Channel, _error, _listing, _reading
from epicycle.io.timebase import TIME_UNITS, TimeAxis, never_turns, time_unit_of

__all__ = ["SUFFIXES", "read_text", "text_channels"]

SUFFIXES = (".csv", ".tsv", ".txt", ".csv.gz", ".tsv.gz", ".txt.gz")
_DELIMITER_WORDS = {"tab": "\t", "\\t": "\t", "whitespace": None, " ": None}  # "\\t": as typed
_DECIMALS = (".", ",")
# the dialects tried, in the order one is preferred when several read the rows alike
_DIALECTS: tuple[tuple[str | None, str], ...] = (
    (",", "."), (";", "."), (";", ","), ("\t", "."), ("\t", ","), (None, "."), (None, ","),
)  # fmt: skip
_SNIFF_LINES = 20
_LEADING_ZERO = re.compile(r"[+-]?0\d")
_RESOLUTION_SAMPLE = 1000  # stamps from each end of a time column that show how it is printed
_ENCODING_PROBE_BYTES = 65536
_TEXT_BLOCK_CHARS = 1 << 22  # characters of a table read at a time


@dataclass(frozen=True)
class _Dialect:
    delimiter: str | None  # None: runs of whitespace
    decimal: str

    def split(self, line: str) -> list[str]:
        fields = [f.strip().strip('"').strip() for f in line.strip().split(self.delimiter)]
        if self.decimal == ",":
            fields = [f.replace(",", ".") for f in fields]
        return fields

    def numbers(self, line: str) -> tuple[float, ...] | None:
        """The row's numbers, or ``None`` if it is not a row of numbers in this dialect."""
        if self.decimal == "," and "." in line:
            return None
        fields = self.split(line)
        # nobody prints 0314287: such a field is the decimals of a number split at its comma
        if any(_LEADING_ZERO.match(f) for f in fields):
            return None
        try:
            return tuple(float(f) for f in fields)
        except ValueError:
            return None

    def __str__(self) -> str:
        by = {None: "whitespace", "\t": "tab"}.get(self.delimiter, repr(self.delimiter))
        return f"delimiter {by}, decimal {self.decimal!r}"


@dataclass(frozen=True)
class _Table:
    names: list[str]
    values: NDArray[np.float64]
    has_header: bool
    time: TimeAxis | None
    time_column: int | None
    never_turning: list[int]  # columns that never decrease or never increase


def text_channels(
    path: Path, delimiter: str | None = None, decimal: str | None = None
) -> list[str]:
    table = _load_table(path, delimiter, decimal)
    return [n for i, n in enumerate(table.names) if i != table.time_column]


def read_text(
    path: Path, channel: str | int | None, delimiter: str | None = None, decimal: str | None = None
) -> _Channel:
    table = _load_table(path, delimiter, decimal)
    index, chosen = _table_column(path, table, channel)
    if table.has_header:
        missing = (
            "the table has no time column (a header name such as time_s, t, time_ms, "
            "'Time [ms]', 't (s)')"
        )
    else:
        missing = "the table has no header row naming a time column and no evenly increasing one"
    return _Channel(
        table.values[:, index], table.names[index], None, missing, time=table.time, chosen=chosen
    )


def _table_column(path: Path, table: _Table, channel: str | int | None) -> tuple[int, str | None]:
    """The column to read and, when none was asked for, why it is the one."""
    signals = [i for i in range(len(table.names)) if i != table.time_column]
    if not signals:
        raise _error(path, "the table holds only a time column, no signal")
    if channel is not None:
        same = [i for i, name in enumerate(table.names) if name == channel]
        if len(same) > 1:
            raise _error(
                path,
                f"{len(same)} columns are named {channel!r}: choose one with channel= by its "
                f"index, counted from 0 ({_listing([str(i) for i in same])})",
            )
        index = _by_name_or_index(path, table.names, channel, "column")
        if index == table.time_column:
            others = [table.names[i] for i in signals]
            raise _error(
                path,
                f"column {table.names[index]!r} is the time column; signal columns: "
                f"{_listing(others)}",
            )
        return index, None
    candidates = [i for i in signals if i not in table.never_turning]
    ramps = [table.names[i] for i in signals if i in table.never_turning]
    ramp_note = (
        f"; left out as never turning (constant, a counter or a ramp): {_listing(ramps)}"
        if ramps
        else ""
    )
    if not candidates:
        raise _error(path, f"the table holds no signal column{ramp_note}")
    if len(candidates) > 1:
        names = [table.names[i] for i in candidates]
        # a name two columns share cannot choose one: those are listed by their index
        listed = [str(i) if names.count(table.names[i]) > 1 else table.names[i] for i in candidates]
        shared = ", ".join(repr(n) for n in dict.fromkeys(n for n in names if names.count(n) > 1))
        why = f"; {shared} names several columns, listed by index (from 0)" if shared else ""
        raise _error(
            path,
            f"the table holds {len(candidates)} signal columns; choose one with channel= "
            f"({_listing(listed)}){why}",
        )
    besides = "" if table.time is None else f" besides {table.time.where}"
    return candidates[0], f"the table's only signal column{besides}{ramp_note}"


def _load_table(path: Path, delimiter: str | None, decimal: str | None) -> _Table:
    dialects = _dialects(path, delimiter, decimal)
    rows = _scan_rows(path)
    lines = rows.first
    header: list[str] | None = None
    if lines and not _is_numeric_row(lines[0]):
        header, lines = [lines[0]], lines[1:]
        if lines and not _is_numeric_row(lines[0]):
            header, lines = [*header, lines[0]], lines[1:]  # a row of units under the names
    skip = 0 if header is None else len(header)
    if rows.count == skip:
        raise _error(path, "the table holds no rows of numbers")
    dialect = _sniff(path, lines, dialects, None if header is None else header[0])
    n_columns = len(dialect.split(lines[0]))
    if header is None and rows.comment is not None and not _is_numeric_row(rows.comment):
        # numpy.savetxt writes its header as a comment line above the data
        if len(_split_header(rows.comment, dialect, n_columns)) == n_columns:
            header = [rows.comment]
    names = (
        [str(i) for i in range(n_columns)]
        if header is None
        else _names(path, header, dialect, n_columns)
    )
    comma = dialect.decimal == ","
    data = (line.replace(",", ".") if comma else line for line in _rows(path, skip))
    try:
        # numpy parses an iterable of rows in chunks: the table's text is never held whole
        values = np.loadtxt(data, delimiter=dialect.delimiter, ndmin=2, quotechar='"')
    except ValueError as exc:
        raise _error(path, _unreadable_row(path, str(exc), skip, names)) from None
    sample = lines[:_RESOLUTION_SAMPLE] + rows.last_data(skip)
    time_column, time = _time_column(path, names, header is not None, values, sample, dialect)
    never_turning = [i for i in range(n_columns) if i != time_column and never_turns(values[:, i])]
    return _Table(names, values, header is not None, time, time_column, never_turning)


def _names(path: Path, header: list[str], dialect: _Dialect, n_columns: int) -> list[str]:
    rows = [_split_header(row, dialect, n_columns) for row in header]
    names = rows[0]
    if len(names) != n_columns:
        raise _error(
            path,
            f"the header names {len(names)} columns ({_listing(names)}) but the rows hold "
            f"{n_columns}",
        )
    if len(rows) == 2:
        if len(rows[1]) != n_columns:
            raise _error(
                path,
                f"the row under the header ({header[1]!r}) is neither numbers nor a unit for "
                f"each of the {n_columns} columns",
            )
        names = [f"{n} [{u}]" if u and not re.search(r"[\[(]", n) else n
                 for n, u in zip(names, rows[1], strict=True)]  # fmt: skip
    return names


def _split_header(row: str, dialect: _Dialect, n_columns: int) -> list[str]:
    """The names in a header row; whitespace-separated names may hold single spaces
    (``Time [s]``) where tabs or wider gaps separate them."""
    names = [n.strip().strip("\"'").strip() for n in row.strip().split(dialect.delimiter)]
    if dialect.delimiter is None and len(names) != n_columns:
        names = [n.strip("\"'") for n in re.split(r"\t|\s{2,}", row.strip())]
    return names


def _time_column(
    path: Path,
    names: list[str],
    has_header: bool,
    values: NDArray,
    sample: list[str],
    dialect: _Dialect,
) -> tuple[int | None, TimeAxis | None]:
    def axis(i: int, unit: str | None, where: str) -> TimeAxis:
        tokens = [fields[i] for fields in map(dialect.split, sample)]
        return TimeAxis.printed(tokens, unit, where, values[:, i])

    if has_header:
        named = [(i, time_unit_of(n)) for i, n in enumerate(names)]
        named = [(i, unit) for i, unit in named if unit is not None]
        if len(named) > 1:
            raise _error(
                path,
                f"columns {_listing([names[i] for i, _ in named])} are all named as time; "
                "a table holds one time column",
            )
        if not named:
            return None, None
        ((i, unit),) = named
        if unit not in TIME_UNITS:
            raise _error(
                path,
                f"column {names[i]!r} is named as time but its unit {unit!r} is not one of "
                f"{', '.join(TIME_UNITS)} (or us)",
            )
        return i, axis(i, unit, f"time column {names[i]!r}")
    # a sample counter (0, 1, 2, …) is not told apart from time in whole ms or µs here:
    # a header naming it (``sample``) makes it a column that is never a signal
    times = [i for i in range(len(names)) if axis(i, None, "").increases_evenly()]
    if len(times) > 1:
        raise _error(
            path,
            f"columns {', '.join(map(str, times))} all increase evenly; a header naming the "
            "time column (time_s, 'Time [ms]', …) tells which is time",
        )
    if not times:
        return None, None
    return times[0], axis(times[0], None, f"column {times[0]} (evenly increasing, no header)")


def _dialects(path: Path, delimiter: str | None, decimal: str | None) -> list[_Dialect]:
    """The dialects the ``delimiter`` and ``decimal`` arguments leave to try."""
    allowed = list(_DIALECTS)
    if delimiter is not None:
        if not isinstance(delimiter, str) or not (
            delimiter in _DELIMITER_WORDS or (len(delimiter) == 1 and not delimiter.isalnum())
        ):
            raise _error(
                path,
                f"delimiter= must be one character such as ',' ';' or '\\t', or 'tab' or "
                f"'whitespace', got {delimiter!r}",
            )
        wanted = _DELIMITER_WORDS.get(delimiter, delimiter)
        allowed = [(wanted, d) for d in _DECIMALS if (wanted, d) != (",", ",")]
    if decimal is not None:
        if decimal not in _DECIMALS:
            raise _error(path, f"decimal= must be '.' or ',', got {decimal!r}")
        if delimiter is not None and _DELIMITER_WORDS.get(delimiter, delimiter) == decimal:
            raise _error(path, f"delimiter= and decimal= cannot both be {decimal!r}")
        allowed = [(by, d) for by, d in allowed if d == decimal]
    return [_Dialect(by, d) for by, d in allowed]


def _sniff(path: Path, lines: list[str], dialects: list[_Dialect], header: str | None) -> _Dialect:
    """The one way the first rows read as the same number of numbers each, and the header
    (if any) as as many names."""
    head = lines[:_SNIFF_LINES]
    readings: dict[tuple, _Dialect] = {}
    for dialect in dialects:
        rows = [dialect.numbers(line) for line in head]
        if all(r is not None for r in rows) and len({len(r) for r in rows}) == 1:
            readings.setdefault(tuple(rows), dialect)
    if not readings:
        tried = "; ".join(map(str, dialects))
        # quote the row at fault: a stray 'n/a,3' among numbers, not a good first row
        unread = [line for line in head if all(d.numbers(line) is None for d in dialects)]
        quoted = f"none reads {unread[0]!r}" if unread else f"the first: {head[0]!r}"
        raise _error(
            path,
            f"cannot read the rows as numbers ({quoted}) with {tried}; give "
            "delimiter= and decimal= if the file uses others",
        )
    if header is not None:
        named = {rows: d for rows, d in readings.items() if _names_fit(header, d, len(rows[0]))}
        if not named:  # _names says how the header and the rows differ
            return next(iter(readings.values()))
        readings = named
    if len(readings) > 1:
        ways = "; or ".join(f"{len(rows[0])} column(s) by {d}" for rows, d in readings.items())
        raise _error(
            path,
            f"the rows (the first: {head[0]!r}) read as {ways}; give delimiter= or decimal= "
            "to say which",
        )
    return next(iter(readings.values()))


def _names_fit(header: str, dialect: _Dialect, n_columns: int) -> bool:
    """Whether the header names ``n_columns`` columns in ``dialect``: one name for each,
    and a lone name holds no delimiter (it would be two names)."""
    if len(_split_header(header, dialect, n_columns)) != n_columns:
        return False
    return n_columns > 1 or not any(c in header for c in ",;\t")


def _is_numeric_row(text: str) -> bool:
    return any(_Dialect(by, d).numbers(text) is not None for by, d in _DIALECTS)


def _open(path: Path, encoding: str | None = None):
    """The file as text (``encoding``) or bytes, through gzip for ``.gz``."""
    if path.suffix.lower() == ".gz":
        return (
            gzip.open(path, "rb")
            if encoding is None
            else gzip.open(path, "rt", encoding=encoding, errors="replace")
        )
    return path.open("rb") if encoding is None else path.open(encoding=encoding, errors="replace")


@dataclass(frozen=True)
class _Rows:
    """What a first pass over a table's rows (its non-blank, non-comment lines, stripped)
    keeps: the last comment line above the first row, the first rows (two header rows and
    enough to sniff and to show the time column's printing), the last ones and how many
    there are."""

    comment: str | None
    first: list[str]
    last: list[str]
    count: int

    def last_data(self, skip: int) -> list[str]:
        """The last ``_RESOLUTION_SAMPLE`` rows after the ``skip`` header rows."""
        if self.count <= len(self.first):
            return self.first[skip:][-_RESOLUTION_SAMPLE:]
        return self.last[-_RESOLUTION_SAMPLE:]


_HEADER_ROWS = 2
_FIRST_ROWS = _HEADER_ROWS + max(_SNIFF_LINES, _RESOLUTION_SAMPLE)


def _blocks(path: Path) -> Iterator[list[str]]:
    """The file's lines, stripped, split as ``str.splitlines`` splits them, a block of
    text at a time: a long table is never held whole."""
    kind = "gzip-compressed text" if path.suffix.lower() == ".gz" else "text"
    with _reading(path, kind, (OSError, EOFError)):
        with _open(path) as f:
            head = f.read(_ENCODING_PROBE_BYTES)
        with _open(path, _text_encoding(head)) as f:
            rest = ""
            while block := f.read(_TEXT_BLOCK_CHARS):
                pieces = (rest + block).splitlines(keepends=True)
                # the last piece runs on into the next block unless a line break ends it
                rest = pieces.pop() if pieces[-1].splitlines() == [pieces[-1]] else ""
                yield [piece.strip() for piece in pieces]
            yield [rest.strip()]


def _scan_rows(path: Path) -> _Rows:
    """One pass over the rows, holding only what :class:`_Rows` keeps."""
    comment = None
    first: list[str] = []
    last: deque[str] = deque(maxlen=_FIRST_ROWS)
    count = 0
    for block in _blocks(path):
        if not count:  # a comment counts only above the first row
            for line in block:
                if line.startswith("#") and not count:
                    comment = line.lstrip("#").strip()
                elif line and not line.startswith("#"):
                    count += 1
            rows = [line for line in block if line and not line.startswith("#")]
        else:
            rows = [line for line in block if line and not line.startswith("#")]
            count += len(rows)
        first.extend(rows[: _FIRST_ROWS - len(first)])
        last.extend(rows)
    return _Rows(comment, first, list(last), count)


# numpy.loadtxt's messages: the row of a cell (0-based) and its column (1-based); the row
# (1-based) whose number of values differs from those above
_BAD_CELL = re.compile(
    r"could not convert string (?P<cell>'.*') to \w+ at row (?P<row>\d+), column (?P<column>\d+)"
)
_RAGGED_ROW = re.compile(
    r"number of columns changed from (?P<had>\d+) to (?P<has>\d+) at row (?P<row>\d+)"
)


def _unreadable_row(path: Path, reason: str, skip: int, names: list[str]) -> str:
    """What numpy could not read, said by the file's line and the column's name."""
    if found := _BAD_CELL.search(reason):
        index = int(found["column"]) - 1
        named = names[index] if index < len(names) else str(index)
        cell = "an empty cell" if found["cell"] == "''" else found["cell"]
        line = _file_line(path, skip + int(found["row"]))
        return f"line {line}: {cell} in column {named!r} is not a number"
    if found := _RAGGED_ROW.search(reason):
        line = _file_line(path, skip + int(found["row"]) - 1)
        return f"line {line} holds {found['has']} values where the rows above hold {found['had']}"
    return f"cannot read it as a table of numbers: {reason}"


def _file_line(path: Path, row: int) -> int:
    """The line number (from 1) of the file's ``row``-th row (from 0: the rows
    :func:`_rows` counts, without blank and comment lines)."""
    kept = -1
    number = 0
    for block in _blocks(path):
        for line in block:
            number += 1
            kept += bool(line and not line.startswith("#"))
            if kept == row:
                return number
    return number


def _rows(path: Path, skip: int) -> Iterator[str]:
    """The rows after the first ``skip``, read again as a stream."""
    rows = ([s for s in block if s and not s.startswith("#")] for block in _blocks(path))
    return itertools.islice(itertools.chain.from_iterable(rows), skip, None)


def _text_encoding(head: bytes) -> str:
    """UTF-8 (with or without a byte-order mark), else Latin-1, which data loggers often
    write units such as µm or m/s² in."""
    try:
        codecs.getincrementaldecoder("utf-8-sig")().decode(head, final=False)
    except UnicodeDecodeError:
        return "latin-1"
    return "utf-8-sig"
