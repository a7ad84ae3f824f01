"""Text tables as DAQ systems, LabVIEW and spreadsheets write them: each shape is read right
or refused with a one-line message."""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest

from epicycle.io import list_channels, read_signal
from epicycle.signal import SignalInputError

FS = 5120.0
N = 4000


def _x(seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=N)


def _write(path: Path, header: str | None, columns: list[list[str]], delimiter: str = ",") -> Path:
    lines = [delimiter.join(row) for row in zip(*columns, strict=True)]
    path.write_text("\n".join(([header] if header is not None else []) + lines) + "\n")
    return path


def _cells(values: np.ndarray, fmt: str = "%.6f") -> list[str]:
    return [fmt % v for v in values]


def _time(scale: float = 1.0, fmt: str = "%.6f") -> list[str]:
    return _cells(np.arange(N) / FS / scale, fmt)


def _refused(path: Path, match: str, **kwargs) -> str:
    with pytest.raises(SignalInputError, match=match) as caught:
        read_signal(path, **kwargs)
    assert "\n" not in str(caught.value)
    return str(caught.value)


# ------------------------------------------------------------------------ the time column


def test_a_headerless_time_column_is_never_the_signal(tmp_path):
    # the case: a damaged record came out "healthy" from its time column
    x = _x()
    path = _write(tmp_path / "x.csv", None, [_time(), _cells(x)])
    assert list_channels(path) == ["1"]
    message = _refused(path, r"column 0 \(evenly increasing, no header\) increases evenly")
    assert "5120 Hz if in s" in message and "fs= is required" in message
    record = read_signal(path, fs=FS)
    assert record.channel == "1"
    np.testing.assert_allclose(record.x, x, atol=5e-7)
    assert (
        record.fs_source == "given (agrees with column 0 (evenly increasing, no header) read in s)"
    )
    assert record.channel_source.startswith("the table's only signal column besides column 0")
    _refused(path, r"column '0' is the time column; signal columns: '1'", channel=0, fs=FS)


def test_a_headerless_time_column_in_ms_agrees_with_fs_in_ms(tmp_path):
    path = _write(tmp_path / "x.csv", None, [_time(1e-3, "%.4f"), _cells(_x())])
    assert read_signal(path, fs=FS).fs_source.endswith("read in ms)")


def test_a_given_fs_that_no_unit_of_a_headerless_time_column_fits_is_refused(tmp_path):
    path = _write(tmp_path / "x.csv", None, [_time(), _cells(_x())])
    _refused(path, r"fs = 5000 Hz was given but column 0 .* \(5120 Hz if in s", fs=5000.0)


@pytest.mark.parametrize(
    ("name", "scale"),
    [("time_ms", 1e-3), ("Time [ms]", 1e-3), ("t (s)", 1.0), ("Zeit [s]", 1.0),
     ("time/s", 1.0), ("Time [us]", 1e-6), ("t [µs]", 1e-6), ("time_ns", 1e-9),
     ("Temps (ms)", 1e-3), ("time in s", 1.0)],
)  # fmt: skip
def test_time_columns_are_known_by_name_and_unit(tmp_path, name, scale):
    path = _write(tmp_path / "x.csv", f"{name},acc", [_time(scale, "%.12g"), _cells(_x())])
    record = read_signal(path)
    assert record.channel == "acc"
    assert record.fs_hz == pytest.approx(FS, rel=1e-9)
    assert record.fs_source == f"time column {name!r} (least-squares fit)"
    assert list_channels(path) == ["acc"]


def test_a_time_column_in_a_unit_that_is_not_a_time_unit_is_refused(tmp_path):
    path = _write(tmp_path / "x.csv", "time [min],acc", [_time(60.0), _cells(_x())])
    _refused(path, r"column 'time \[min\]' is named as time but its unit 'min' is not one of s")


def test_a_table_with_two_time_columns_is_refused(tmp_path):
    path = _write(tmp_path / "x.csv", "time_s,time_ms,acc", [_time(), _time(1e-3), _cells(_x())])
    _refused(path, r"columns 'time_s', 'time_ms' are all named as time")


def test_an_fs_contradicting_a_millisecond_time_column_names_both(tmp_path):
    path = _write(tmp_path / "x.csv", "Time [ms],acc", [_time(1e-3), _cells(_x())])
    _refused(path, r"'Time \[ms\]' is 5120 Hz but fs = 5000 Hz was given", fs=5000.0)


def test_stamps_too_coarse_for_the_rate_are_refused_unless_a_given_fs_fits_them(tmp_path):
    # 3 decimals at 5120 Hz: neighbours share a stamp; over 4000 samples fs is known to ±0.13 %
    path = _write(tmp_path / "x.csv", "time_s,acc", [_time(fmt="%.3f"), _cells(_x())])
    _refused(path, r"printed to 0\.001 s, too coarse .* fixes fs only to ±0\.13%")
    assert read_signal(path, fs=FS).fs_hz == FS
    _refused(path, r"fs = 5200 Hz was given", fs=5200.0)


def test_a_column_that_never_turns_is_refused_as_a_channel_and_left_out_by_default(tmp_path):
    x = _x()
    counter = [str(i) for i in range(N)]
    path = _write(tmp_path / "x.csv", "sample,acc", [counter, _cells(x)])
    _refused(path, r"channel 'sample' never turns over its 4000 samples .*counter", fs=FS,
             channel="sample")  # fmt: skip
    record = read_signal(path, fs=FS)
    assert record.channel == "acc"
    assert record.channel_source == (
        "the table's only signal column; left out as never turning "
        "(constant, a counter or a ramp): 'sample'"
    )


def test_a_constant_column_is_left_out_by_default_and_said_to_be_constant(tmp_path):
    path = _write(tmp_path / "x.csv", "gain,acc", [["1"] * N, _cells(_x())])
    record = read_signal(path, fs=FS)
    assert record.channel == "acc"
    assert "left out as never turning (constant, a counter or a ramp): 'gain'" in (
        record.channel_source
    )


def test_a_headerless_sample_counter_is_not_guessed_to_be_one(tmp_path):
    path = _write(tmp_path / "x.txt", None, [[str(i) for i in range(N)], _cells(_x())], " ")
    _refused(path, r"fs = 5120 Hz was given but column 0 .* if the column is a sample counter",
             fs=FS)  # fmt: skip


def test_several_signal_columns_need_a_choice_and_the_choice_is_recorded(tmp_path):
    path = _write(tmp_path / "x.csv", "time_s,a,b", [_time(), _cells(_x()), _cells(_x(1))])
    _refused(path, r"holds 2 signal columns; choose one with channel= \('a', 'b'\)")
    assert read_signal(path, channel="b").channel_source == "given"


# ------------------------------------------------------------------- delimiters, decimals


def test_a_european_export_semicolons_and_decimal_commas_is_read(tmp_path):
    x = _x()
    rows = [f"{t};{v}".replace(".", ",") for t, v in zip(_time(), _cells(x), strict=True)]
    path = tmp_path / "x.csv"
    path.write_bytes(("Zeit [s];Beschleunigung [m/s²]\n" + "\n".join(rows)).encode("latin-1"))
    record = read_signal(path)
    assert record.channel == "Beschleunigung [m/s²]"
    assert record.fs_hz == pytest.approx(FS, rel=1e-6)
    np.testing.assert_allclose(record.x, x, atol=5e-7)


def test_a_units_row_under_the_names_is_joined_to_them(tmp_path):
    path = _write(tmp_path / "x.csv", "Time,Acc\ns,g", [_time(1e-3), _cells(_x())])
    assert list_channels(path) == ["Acc [g]"]
    # the unit row says the time column is in s, so the ms values give 5.12 Hz
    assert read_signal(path).fs_hz == pytest.approx(FS * 1e-3, rel=1e-6)


def test_a_stray_row_under_the_header_is_refused_not_dropped(tmp_path):
    path = _write(tmp_path / "x.csv", "time_s,acc\nno data", [_time(), _cells(_x())])
    _refused(path, r"the row under the header \('no data'\) is neither numbers nor a unit")


@pytest.mark.parametrize(
    ("delimiter", "header"), [("\t", "Time [s]\tacc [m/s^2]"), (" ", "Time [s]  acc [m/s^2]")]
)
def test_tab_and_whitespace_tables_keep_names_holding_spaces(tmp_path, delimiter, header):
    path = _write(tmp_path / "x.txt", header, [_time(), _cells(_x())], delimiter)
    assert list_channels(path) == ["acc [m/s^2]"]
    assert read_signal(path).fs_source == "time column 'Time [s]' (least-squares fit)"


def test_rows_that_read_two_ways_are_refused_until_told_which(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("".join(f"{i % 7},{(i * 3) % 10}\n" for i in range(50)))
    _refused(path, r"read as 2 column\(s\) by delimiter ',', decimal '\.'; or 1 column\(s\) by",
             fs=FS)  # fmt: skip
    one = read_signal(path, fs=FS, decimal=",")
    assert one.x[1] == pytest.approx(1.3)
    two = read_signal(path, fs=FS, delimiter=",", channel=1)
    assert two.x[1] == 3.0


@pytest.mark.parametrize("delimiter", ["\t", "tab", "\\t"])
def test_a_tab_delimiter_may_be_named_or_typed(tmp_path, delimiter):
    path = _write(tmp_path / "x.tsv", "time_s\tacc", [_time(), _cells(_x())], "\t")
    assert list_channels(path, delimiter=delimiter) == ["acc"]


def test_a_split_decimal_comma_is_not_taken_for_two_columns(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("".join(f"{v:.4f}\n".replace(".", ",") for v in _x()[:100]))
    assert list_channels(path) == ["0"]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"delimiter": "ab"}, r"delimiter= must be one character .* got 'ab'"),
     ({"decimal": ";"}, r"decimal= must be '\.' or ',', got ';'"),
     ({"delimiter": ",", "decimal": ","}, r"delimiter= and decimal= cannot both be ','"),
     ({"delimiter": ";"}, r"cannot read the rows as numbers .* delimiter ';'")],
)  # fmt: skip
def test_bad_delimiter_and_decimal_arguments_are_refused(tmp_path, kwargs, match):
    path = _write(tmp_path / "x.csv", "time_s,acc", [_time(), _cells(_x())])
    _refused(path, match, **kwargs)


def test_text_options_are_refused_for_other_formats(tmp_path):
    path = tmp_path / "x.npy"
    np.save(path, _x())
    _refused(path, r"delimiter= and decimal= apply to text tables \(.csv", fs=FS, decimal=",")


# ------------------------------------------------------------------------------ gzip


@pytest.mark.parametrize("suffix", [".csv.gz", ".tsv.gz", ".txt.gz", ".CSV.GZ"])
def test_compressed_text_is_read(tmp_path, suffix):
    x = _x()
    text = "time_s\tacc\n" + "".join(f"{t}\t{v}\n" for t, v in zip(_time(), _cells(x), strict=True))
    path = tmp_path / f"x{suffix}"
    with gzip.open(path, "wt") as f:
        f.write(text)
    assert list_channels(path) == ["acc"]
    record = read_signal(path)
    np.testing.assert_allclose(record.x, x, atol=5e-7)
    assert record.fs_hz == pytest.approx(FS, rel=1e-6)


def test_a_damaged_gzip_file_is_reported(tmp_path):
    path = tmp_path / "x.csv.gz"
    path.write_bytes(gzip.compress(b"time_s,acc\n0,1\n" * 100)[:40])
    _refused(path, r"x\.csv\.gz: cannot read it as gzip-compressed text")


def test_an_unknown_compressed_suffix_is_unsupported(tmp_path):
    path = tmp_path / "x.wav.gz"
    path.write_bytes(gzip.compress(b"data"))
    _refused(path, r"unsupported file type '\.wav\.gz'; supported: .*\.csv\.gz")


def test_a_row_no_dialect_reads_is_the_one_quoted(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("Time [s],acc [m/s^2]\n0,1\n0.1,2\nn/a,3\n0.3,4\n")
    _refused(path, r"cannot read the rows as numbers \(none reads 'n/a,3'\) with delimiter ','")


@pytest.mark.parametrize("line_end", ["\n", "\r\n", "\r"])
def test_a_table_read_block_by_block_is_the_table_read_whole(tmp_path, monkeypatch, line_end):
    # blocks of 7 characters cut every row, and some line breaks (\r | \n), in two
    from epicycle.io import text

    t = np.arange(300) / FS
    x = np.sin(2 * np.pi * 50.0 * t) + 0.01 * np.arange(300) % 0.07
    rows = [f"{a:.6f};{b:.9g}".replace(".", ",") for a, b in zip(t, x, strict=True)]
    body = line_end.join(["# logger 3", "Zeit [s];acc [g]", *rows[:150], "", *rows[150:]])
    path = tmp_path / "run.csv"
    path.write_bytes(body.encode("latin-1"))
    whole = read_signal(path)
    monkeypatch.setattr(text, "_TEXT_BLOCK_CHARS", 7)
    blocks = read_signal(path)
    np.testing.assert_array_equal(blocks.x, whole.x)
    assert (blocks.fs_hz, blocks.fs_source, blocks.channel) == (
        whole.fs_hz, whole.fs_source, whole.channel,
    )  # fmt: skip
    np.testing.assert_allclose(whole.x, x, atol=1e-8)


def test_a_long_table_is_read_without_holding_its_text(tmp_path, monkeypatch):
    # the rows are parsed a block at a time into the table of numbers (16 bytes a row
    # here); the time axis's resolution and fit, and the channel's own copy, take about as
    # much again: reading the text whole and splitting it into lines took 230 bytes a row.
    # Blocks of 64 k characters (the default's 4 M would hold this whole table).
    from memory import peak_allocated_bytes

    from epicycle.io import text

    monkeypatch.setattr(text, "_TEXT_BLOCK_CHARS", 1 << 16)
    n = 200_000
    t = np.arange(n) / FS
    path = tmp_path / "long.csv"
    np.savetxt(path, np.column_stack([t, np.sin(t)]), delimiter=",", header="time_s,acc",
               comments="", fmt="%.10g")  # fmt: skip
    assert peak_allocated_bytes(lambda: read_signal(path)) < 60 * n


def test_a_name_two_columns_share_chooses_neither_and_their_indices_are_named(tmp_path):
    path = tmp_path / "dup.csv"
    rows = "".join(f"{i / 5120},{x:.6f},{-x:.6f}\n" for i, x in enumerate(_x()[:600]))
    path.write_text("time,acc,acc\n" + rows)
    with pytest.raises(SignalInputError, match=r"2 columns are named 'acc': .*\('1', '2'\)"):
        read_signal(path, channel="acc")
    with pytest.raises(SignalInputError, match=r"\('1', '2'\); 'acc' names several columns"):
        read_signal(path)
    second = read_signal(path, channel=2)  # by index, each column is there to take
    assert second.x[1] == pytest.approx(-read_signal(path, channel=1).x[1])
