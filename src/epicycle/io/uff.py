"""Universal File Format (UFF, UNV) data set 58: function records, through ``pyuff``.

Only time records are signals: function type 1 (time response), or 0 (general) over a
time abscissa. The sample interval is the record's abscissa increment, which the format
prints to six significant digits, so a given ``fs`` agrees with it to that resolution.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from epicycle.io.base import _by_name_or_index, _Channel, _error, _listing, _reading
from epicycle.io.timebase import TIME_UNITS, TimeAxis, time_unit_of
from epicycle.optional import load_optional

__all__ = ["SUFFIXES", "channels", "read"]

SUFFIXES = (".uff", ".unv")
_TIME_FUNCTION, _GENERAL_FUNCTION = 1, 0
_TIME_ABSCISSA = 17  # the data-characteristic code of time
_FUNCTION_TYPES = {
    2: "an auto spectrum", 3: "a cross spectrum", 4: "a frequency response function",
    5: "a transmissibility", 6: "a coherence", 7: "an auto correlation",
    8: "a cross correlation", 9: "a power spectral density", 10: "an energy spectral density",
    11: "a probability density function", 12: "a spectrum", 18: "a mode indicator function",
    24: "a shock response spectrum", 27: "an order function",
}  # fmt: skip
_INCREMENT_DIGITS = 6  # the abscissa increment is printed as E13.5


def channels(path: Path) -> list[str]:
    return _names(_records(path))


def read(path: Path, channel: str | int | None) -> _Channel:
    records = _records(path)
    names = _names(records)
    if not names:
        raise _error(path, "the file holds no data set 58 (function) records")
    if channel is None:
        if len(names) > 1:
            raise _error(
                path,
                f"the file holds {len(names)} function records; choose one with channel= "
                f"({_listing(names)})",
            )
        index = 0
    else:
        index = _by_name_or_index(path, names, channel, "record")
    record, name = records[index], names[index]
    _check_time_record(path, record, name)
    x = np.asarray(record["data"])
    if np.iscomplexobj(x):
        raise _error(path, f"record {name!r} holds complex values, not a time signal")
    unit = _abscissa_unit(path, record, name)
    if record.get("abscissa_spacing") != 1:  # uneven: the abscissa of every sample is stored
        axis = TimeAxis.stored(np.asarray(record["x"]) * TIME_UNITS[unit], f"abscissa of {name!r}")
        return _Channel(x, name, None, time=axis)
    increment = float(record["abscissa_inc"]) * TIME_UNITS[unit]
    if not (math.isfinite(increment) and increment > 0):
        raise _error(
            path, f"record {name!r}: the abscissa increment must be positive, got {increment!r}"
        )
    digit = 10.0 ** (math.floor(math.log10(increment)) + 1 - _INCREMENT_DIGITS)
    return _Channel(
        x, name, 1.0 / increment,
        fs_origin=f"file attribute (abscissa increment of UFF record {name!r})",
        fs_tolerance=0.501 * digit / increment,  # half a digit, and a tie's rounding
    )  # fmt: skip


def _records(path: Path) -> list[dict[str, Any]]:
    pyuff = load_optional("pyuff", "Universal File Format recordings")
    # pyuff raises bare Exceptions on damaged files
    with _reading(path, "a Universal File (UFF)", (Exception,)):
        uff = pyuff.UFF(str(path))
        return [
            uff.read_sets(int(i)) for i in np.flatnonzero(np.asarray(uff.get_set_types()) == 58)
        ]


def _names(records: list[dict[str, Any]]) -> list[str]:
    """Each record's ID line 1 where those tell them apart, else its index."""
    labels = [str(r.get("id1", "")).strip() for r in records]
    if all(labels) and len(set(labels)) == len(labels) and not any(n == "NONE" for n in labels):
        return labels
    return [str(i) for i in range(len(records))]


def _check_time_record(path: Path, record: dict[str, Any], name: str) -> None:
    function = record.get("func_type")
    abscissa = record.get("abscissa_spec_data_type")
    if function == _TIME_FUNCTION or (function == _GENERAL_FUNCTION and abscissa == _TIME_ABSCISSA):
        return
    what = _FUNCTION_TYPES.get(function, f"function type {function}")
    raise _error(
        path,
        f"record {name!r} is {what} over abscissa type {abscissa}, not a time record "
        "(function type 1, or 0 over a time abscissa)",
    )


def _abscissa_unit(path: Path, record: dict[str, Any], name: str) -> str:
    label = str(record.get("abscissa_axis_units_lab", "")).strip()
    if label in ("", "NONE"):
        return "s"
    unit = time_unit_of(f"t [{label}]")
    if unit not in TIME_UNITS:
        raise _error(path, f"record {name!r}: abscissa unit {label!r} is not a time unit")
    return unit
