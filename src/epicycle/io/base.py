"""What every record reader shares: the found channel, errors naming the file, name lookup."""

from __future__ import annotations

import math
import re
import struct
import tokenize
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epicycle.signal.checks import SignalInputError

if TYPE_CHECKING:
    from epicycle.io.timebase import TimeAxis

# what scipy, h5py, numpy, npTDMS, soundfile and pyuff raise on damaged or truncated files
# (found by feeding them such files); a SignalInputError is raised in their place
_DAMAGED_FILE_ERRORS = (ValueError, OSError, EOFError, KeyError, IndexError, TypeError,
                        ZeroDivisionError, RuntimeError, UnboundLocalError, SyntaxError,
                        struct.error, tokenize.TokenError)  # fmt: skip
_FS_AGREEMENT = 1e-6  # relative difference between two stated fs values still the same


@dataclass(frozen=True)
class _Channel:
    """What a format reader found: the raw samples and what the file says of their rate.

    ``fs_hz`` is a rate the file states exactly (an attribute, a header field), ``time`` a
    time axis printed or stored beside the samples; at most one of them is set.
    ``fs_origin`` says where ``fs_hz`` came from, ``chosen`` why this channel was taken
    when none was asked for (``None``: the reader has nothing to add), ``assumption`` what
    the reader assumed to find it (a 2-D dataset's longer axis taken as time), said in the
    record's channel source. ``fs_tolerance``
    is how far (relative) a given rate may differ from ``fs_hz`` and still agree: more
    than float rounding where the file prints the rate to a few digits.
    """

    x: ArrayLike
    name: str
    fs_hz: float | None
    fs_missing: str = "the file holds no sampling frequency"
    metadata: dict[str, Any] = field(default_factory=dict)
    fs_origin: str = "the file"
    time: TimeAxis | None = None
    chosen: str | None = None
    fs_tolerance: float = _FS_AGREEMENT
    assumption: str | None = None


def _error(path: Path, message: str) -> SignalInputError:
    return SignalInputError(f"{path}: {message}")


@contextmanager
def _reading(path: Path, kind: str, errors: tuple[type[BaseException], ...]) -> Iterator[None]:
    """Turn a library's failure to parse ``path`` into a SignalInputError naming the file."""
    try:
        yield
    except SignalInputError:
        raise
    except errors as exc:
        raise _error(path, f"cannot read it as {kind}: {exc}") from exc


def _file_fs(path: Path, value: object, where: str) -> float:
    """A sampling frequency stored in the file, checked to be a positive finite number."""
    try:
        number = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        number = np.array([])
    if number.size != 1 or not math.isfinite(number.item()) or number.item() <= 0:
        raise _error(path, f"{where} must be a positive finite number, got {value!r}")
    return float(number.item())


def _by_name(path: Path, names: list[str], channel: str | int | None, noun: str) -> str:
    """``channel`` if it is one of ``names``; ``None`` takes the only one."""
    if channel is None:
        if len(names) == 1:
            return names[0]
        if not names:
            raise _error(path, f"the file holds no {noun}")
        raise _error(
            path,
            f"the file holds {len(names)} {noun}s; choose one with channel= ({_listing(names)})",
        )
    if channel not in names:
        raise _error(path, f"no {noun} {channel!r}; {noun}s: {_listing(names)}")
    return str(channel)


def _by_name_or_index(path: Path, names: list[str], channel: str | int, noun: str) -> int:
    """Index of ``channel``, given as one of ``names`` or as a 0-based index (int or digits)."""
    if isinstance(channel, str) and channel in names:
        return names.index(channel)
    index = _as_index(channel)
    if index is None:
        raise _error(
            path, f"no {noun} {channel!r}; {noun}s: {_listing(names)} (or a 0-based index)"
        )
    if not 0 <= index < len(names):
        raise _error(
            path,
            f"{noun} index {index} is out of range: the file has {len(names)} {noun}s "
            f"(0 to {len(names) - 1})",
        )
    return index


def _numbered_column(path: Path, columns: NDArray, channel: str | int | None, noun: str) -> int:
    """Index of the column ``channel`` names (``"0"``, ``"1"``, … or an int); ``None`` takes
    the only one."""
    width = columns.shape[1]
    if channel is None:
        if width > 1:
            raise _error(
                path,
                f"the file holds {width} {noun}s ({columns.shape[0]} samples each); choose one "
                f"with channel= (0 to {width - 1})",
            )
        return 0
    return _by_name_or_index(path, [str(i) for i in range(width)], channel, noun)


def _as_index(channel: str | int) -> int | None:
    if isinstance(channel, bool):
        return None
    if isinstance(channel, int | np.integer):
        return int(channel)
    text = str(channel).strip()
    return int(text) if re.fullmatch(r"-?\d+", text) else None


def _listing(names: list[str], most: int = 12) -> str:
    if not names:
        return "none"
    shown = ", ".join(repr(n) for n in names[:most])
    return shown + (f", … ({len(names)} in all)" if len(names) > most else "")


def _as_columns(arr: NDArray) -> NDArray:
    """A vector or 2-D array as samples × columns, the samples along its long axis."""
    if arr.ndim == 1:
        return arr[:, np.newaxis]
    return arr.T if arr.shape[1] > arr.shape[0] else arr


def _is_vector(shape: tuple[int, ...]) -> bool:
    return len(shape) >= 1 and sum(n > 1 for n in shape) == 1
