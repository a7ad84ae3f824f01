"""Input checks shared by the signal functions, with messages that name the bad value."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epicycle.errors import EpicycleError

__all__ = [
    "MIN_SAMPLES",
    "SignalInputError",
    "check_band",
    "check_fs",
    "check_samples",
    "check_signal",
    "optional_fs",
]

MIN_SAMPLES = 16
"""Fewest samples a signal may have: below this no spectrum or kurtogram means anything."""

_FLAT_RELATIVE = 1e-12  # peak-to-peak below this fraction of the magnitude is rounding noise


class SignalInputError(EpicycleError, ValueError):
    """A signal file or array that cannot be used, with a message saying why and what is valid."""


def _positive(value: object, requirement: str) -> float:
    """``value`` as a float, or ValueError saying ``requirement`` if it is not a positive
    finite number."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"{requirement}, got {value!r}") from None
    if not math.isfinite(number) or number <= 0:
        raise ValueError(f"{requirement}, got {value!r}")
    return number


def check_fs(fs: object) -> float:
    """``fs`` as a float, or ValueError if it is not a positive finite number of hertz."""
    return _positive(fs, "fs must be a positive finite number")


def check_duration(value: object, name: str) -> float:
    """``value`` as a float of seconds, or ValueError naming ``name`` if it is not a
    positive finite duration."""
    return _positive(value, f"{name} must be a positive duration in s")


def check_outlier_multiple(value: float) -> float:
    """``value`` as a float, or ValueError if it is not a finite multiple of at least 1 (an
    outlier rises over the recurrent level, never under it)."""
    if not math.isfinite(value) or value < 1.0:
        raise ValueError(f"outlier_multiple must be at least 1, got {value!r}")
    return float(value)


def optional_fs(fs: float | None, *, required: bool) -> float | None:
    """``fs`` checked as :func:`check_fs`, or None where it may be left out."""
    if fs is None:
        if required:
            raise ValueError("fs is required")
        return None
    return check_fs(fs)


def check_band(band: object, fs: float) -> tuple[float, float]:
    """``band`` as ``(low_hz, high_hz)`` with ``0 <= low < high <= fs/2``, or ValueError."""
    try:
        low, high = (float(b) for b in band)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        raise ValueError(f"band must be a pair (low_hz, high_hz), got {band!r}") from None
    nyquist = fs / 2.0
    if not (math.isfinite(low) and math.isfinite(high)) or not 0.0 <= low < high <= nyquist:
        raise ValueError(
            f"band must satisfy 0 <= low < high <= fs/2 = {nyquist:g} Hz, got {band!r}"
        )
    return low, high


def check_signal(x: ArrayLike, axis: int) -> NDArray:
    """``x`` as a real float array with at least 2 finite samples along ``axis``."""
    arr = np.asarray(x)
    if np.iscomplexobj(arr):
        raise ValueError("x must be a real signal")
    arr = np.asarray(arr, dtype=float)
    if arr.ndim == 0:
        raise ValueError("x must be an array with a time axis, got a scalar")
    if arr.shape[axis] < 2:
        raise ValueError(f"x needs at least 2 samples along axis {axis}, got {arr.shape[axis]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("x contains NaN or infinite values")
    return arr


def check_samples(x: ArrayLike, fs: float) -> tuple[NDArray[np.float64], float]:
    """``x`` as a 1-D float64 array and ``fs`` as a float, if both are usable.

    Parameters
    ----------
    x
        The samples: 1-D, real, at least :data:`MIN_SAMPLES` of them, all finite and not
        constant.
    fs
        Sampling frequency (Hz): finite and positive.

    Raises
    ------
    SignalInputError
        Naming the problem: wrong shape or type, too few samples, how many samples are
        NaN or infinite and the first one's index, a constant signal, or a bad ``fs``.
    """
    try:
        fs_hz = check_fs(fs)
    except ValueError as exc:
        raise SignalInputError(str(exc)) from None
    arr = np.asarray(x)
    if arr.ndim != 1:
        raise SignalInputError(f"a signal must be 1-D, got an array of shape {arr.shape}")
    if arr.dtype.kind not in "iuf":
        kind = "complex" if arr.dtype.kind == "c" else "non-numeric"
        raise SignalInputError(f"a signal must be real numbers, got {kind} values ({arr.dtype})")
    if arr.size < MIN_SAMPLES:
        raise SignalInputError(
            f"a signal needs at least {MIN_SAMPLES} samples, got {arr.size}"
            if arr.size
            else "the signal is empty"
        )
    samples = np.asarray(arr, dtype=np.float64)
    _check_finite(samples)
    _check_varies(samples)
    return samples, fs_hz


def _check_finite(x: NDArray[np.float64]) -> None:
    finite = np.isfinite(x)
    if finite.all():
        return
    bad = np.flatnonzero(~finite)
    raise SignalInputError(
        f"{bad.size} of {x.size} samples are NaN or infinite, the first at index {bad[0]}"
    )


def _check_varies(x: NDArray[np.float64]) -> None:
    # from the extremes: no temporary the size of a long record
    high, low = float(x.max()), float(x.min())
    span = high - low
    magnitude = max(abs(high), abs(low))
    if span == 0.0:
        raise SignalInputError(f"the signal is constant: every sample is {x[0]:g}")
    if span <= _FLAT_RELATIVE * magnitude:
        raise SignalInputError(
            f"the signal is constant to rounding: peak-to-peak {span:g} is below "
            f"{_FLAT_RELATIVE:g} of its magnitude {magnitude:g}"
        )
