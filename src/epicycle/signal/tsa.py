"""Order tracking and time-synchronous averaging from a tachometer or a known speed.

Gear vibration is periodic in shaft *angle*, not in time: when the speed drifts, the mesh
harmonics smear over a band of frequencies. Resampling the signal at uniform angle (order
tracking) turns them back into sharp lines at fixed orders (cycles per revolution), and
averaging the resampled revolutions (time-synchronous averaging, TSA) keeps what repeats
every revolution while noise and components of other shafts average out, noise by ``√N``
over ``N`` revolutions.

The shaft angle comes from tachometer pulse times (a cubic spline of time against
revolutions through the pulses, which follows a slowly varying speed smoothly), from a speed
signal (integrated) or from a constant speed. The signal is then evaluated at the times of
uniform angle by cubic-spline interpolation.

A long record is resampled block by block: each block's spline is built over its own span
of the record and ``_SPLINE_MARGIN`` samples either side. An interpolating cubic spline's
dependence on a sample falls by ``2 − √3 ≈ 0.27`` per knot, so samples that far away weigh
``0.27**32 ≈ 6e-19`` in it: the blocks give the whole-record spline to rounding, and
memory beyond the output does not grow with the record.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from epicycle.signal.checks import check_duration, check_fs
from epicycle.signal.spectrum import Window, _largest_bin, _one_sided_amplitude

__all__ = [
    "OrderSpectrum",
    "OrderTracked",
    "SynchronousAverage",
    "order_track",
    "tacho_pulse_times",
    "time_synchronous_average",
]

_DEFAULT_HYSTERESIS_FRACTION = 0.1
#: Samples (of the output, or of the record for the tacho) handled at a time.
_BLOCK_SAMPLES = 1 << 18
#: Knots a block's spline reaches past its ends (see the module docstring).
_SPLINE_MARGIN = 32
_MIN_TSA_REVOLUTIONS = 2
_WHOLE_TOLERANCE = 1e-9  # samples per revolution counted as whole despite rounding


def _as_record(x: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = np.asarray(x)
    if np.iscomplexobj(arr):
        raise ValueError(f"{name} must be a real signal")
    arr = np.asarray(arr, dtype=float)
    if arr.ndim != 1 or arr.size < 4:
        raise ValueError(f"{name} must be a 1-D signal of at least 4 samples, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def _check_pulses_per_rev(pulses_per_rev: int) -> int:
    if isinstance(pulses_per_rev, bool) or not isinstance(pulses_per_rev, int | np.integer):
        raise ValueError(f"pulses_per_rev must be a positive integer, got {pulses_per_rev!r}")
    if pulses_per_rev < 1:
        raise ValueError(f"pulses_per_rev must be a positive integer, got {pulses_per_rev!r}")
    return int(pulses_per_rev)


def tacho_pulse_times(
    tacho: ArrayLike,
    fs: float,
    *,
    threshold: float | None = None,
    pulses_per_rev: int = 1,
    hysteresis: float | None = None,
) -> NDArray[np.float64]:
    """Times of the rising edges of a tachometer signal, to a fraction of a sample.

    Each time is where the straight line between the two samples around an upward crossing
    of ``threshold`` reaches it. An edge only counts after the signal has fallen below
    ``threshold - hysteresis`` since the previous one, so noise on a slow edge does not
    make extra pulses.

    Parameters
    ----------
    tacho : array_like
        1-D tachometer signal, sampled like the vibration signal.
    fs : float
        Sampling frequency (Hz).
    threshold : float, optional
        Crossing level; default the middle of the signal's range.
    pulses_per_rev : int, default 1
        Pulses per shaft revolution; at least one whole revolution (``pulses_per_rev + 1``
        pulses, and never fewer than 2) is required.
    hysteresis : float, optional
        Re-arming depth below ``threshold``; default a tenth of the signal's range.

    Returns
    -------
    ndarray
        Pulse times (s) from the first sample, increasing: every pulse, not one per
        revolution (pass the same ``pulses_per_rev`` to :func:`order_track`).

    Raises
    ------
    ValueError
        If the signal is constant, the threshold lies outside its range, or fewer pulses than
        one revolution are found.
    """
    fs = check_fs(fs)
    ppr = _check_pulses_per_rev(pulses_per_rev)
    arr = _as_record(tacho, "tacho")
    low, high = float(arr.min()), float(arr.max())
    if high == low:
        raise ValueError("tacho is constant: it has no pulses")
    level = (low + high) / 2.0 if threshold is None else float(threshold)
    if not low < level < high:
        raise ValueError(f"threshold={threshold!r} is outside the tacho range {low:g}…{high:g}")
    depth = _DEFAULT_HYSTERESIS_FRACTION * (high - low) if hysteresis is None else hysteresis
    if not math.isfinite(depth) or depth < 0:
        raise ValueError(f"hysteresis must be a non-negative number, got {hysteresis!r}")
    edges, armed = _upward_crossings(arr, level, level - depth)
    keep = np.ones(edges.size, dtype=bool)
    keep[1:] = armed[1:] > armed[:-1]
    edges = edges[keep]
    needed = max(2, ppr + 1)
    if edges.size < needed:
        raise ValueError(
            f"found {edges.size} tacho pulse(s) at threshold {level:g}; need at least {needed} "
            f"(one revolution at {ppr} pulse(s) per revolution)"
        )
    fraction = (level - arr[edges]) / (arr[edges + 1] - arr[edges])
    return (edges + fraction) / fs


def _upward_crossings(
    arr: NDArray[np.float64], level: float, rearm: float
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """The samples ``i`` after which ``arr`` crosses ``level`` upwards (``arr[i] < level <=
    arr[i + 1]``), and at each the count of samples up to ``i`` below ``rearm``; block by
    block, so that no whole-record mask or count is held."""
    edges, armed = [], []
    below = 0  # samples below ``rearm`` before the block
    for start in range(0, arr.size - 1, _BLOCK_SAMPLES):
        block = arr[start : start + _BLOCK_SAMPLES + 1]  # one sample into the next block
        found = np.flatnonzero((block[:-1] < level) & (block[1:] >= level))
        count = np.cumsum(block[:-1] < rearm)
        edges.append(start + found)
        armed.append(below + count[found])
        below += int(count[-1])
    return np.concatenate(edges), np.concatenate(armed)


@dataclass(frozen=True)
class _ShaftAngle:
    """Time as a function of shaft revolutions since the reference (revolution 0)."""

    # of increasing revolutions, a block at a time
    time_at: Callable[[NDArray[np.float64]], NDArray[np.float64]]
    revolutions: float  # revolutions from the reference to the end of the usable record
    min_speed_hz: float


def _angle_from_pulses(
    pulse_times: ArrayLike, pulses_per_rev: int, duration_s: float
) -> _ShaftAngle:
    times = np.asarray(pulse_times, dtype=float)
    needed = max(2, pulses_per_rev + 1)
    if times.ndim != 1 or times.size < needed:
        raise ValueError(
            f"need at least {needed} pulse times (one revolution at {pulses_per_rev} pulse(s) "
            f"per revolution), got shape {times.shape}"
        )
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise ValueError("pulse_times must be finite and strictly increasing")
    if times[0] < 0 or times[-1] > duration_s:
        raise ValueError(
            f"pulse_times span {times[0]:g}…{times[-1]:g} s, outside the record 0…{duration_s:g} s"
        )
    revolutions = np.arange(times.size) / pulses_per_rev
    spline = CubicSpline(revolutions, times)
    return _ShaftAngle(
        time_at=spline,
        revolutions=float(revolutions[-1]),
        min_speed_hz=1.0 / (pulses_per_rev * float(np.max(np.diff(times)))),
    )


def _angle_from_speed(speed_hz: ArrayLike, n_samples: int, fs: float) -> _ShaftAngle:
    speed = np.asarray(speed_hz, dtype=float)
    duration_s = (n_samples - 1) / fs
    if not np.all(np.isfinite(speed)) or np.any(speed <= 0):
        raise ValueError("speed_hz must be positive and finite")
    if speed.ndim == 0:
        constant = float(speed)
        return _ShaftAngle(
            time_at=lambda revs: revs / constant,
            revolutions=constant * duration_s,
            min_speed_hz=constant,
        )
    if speed.shape != (n_samples,):
        raise ValueError(
            f"speed_hz must be a number or one value per sample ({n_samples}), got shape "
            f"{speed.shape}"
        )
    # the trapezoidal rule block by block: its running total carried from block to block
    revolutions = np.empty(n_samples)
    revolutions[0] = 0.0
    for start in range(0, n_samples - 1, _BLOCK_SAMPLES):
        block = speed[start : start + _BLOCK_SAMPLES + 1]
        np.cumsum(
            (block[1:] + block[:-1]) * (0.5 / fs), out=revolutions[start + 1 : start + block.size]
        )
        revolutions[start + 1 : start + block.size] += revolutions[start]

    def time_at(revs: NDArray[np.float64]) -> NDArray[np.float64]:
        # time against angle through the samples, splined over the block's span only
        low, high = _span(np.searchsorted(revolutions, revs[[0, -1]]), n_samples)
        return CubicSpline(revolutions[low:high], np.arange(low, high) / fs)(revs)

    return _ShaftAngle(
        time_at=time_at,
        revolutions=float(revolutions[-1]),
        min_speed_hz=float(speed.min()),
    )


def _span(ends: NDArray[np.int64], n_knots: int) -> tuple[int, int]:
    """The knots a block's spline is built on: from the knot below the block's first point to
    the one above its last, ``_SPLINE_MARGIN`` more either side, within ``0…n_knots``."""
    return max(0, int(ends[0]) - 1 - _SPLINE_MARGIN), min(
        n_knots, int(ends[1]) + 1 + _SPLINE_MARGIN
    )


def _spline_at(y: NDArray[np.floating], position: NDArray[np.float64]) -> NDArray[np.float64]:
    """``y`` (one value per whole sample position) at the increasing fractional sample
    ``position``s of one block, by the cubic spline through ``y`` (not-a-knot ends), built
    over the block's span only (see the module docstring)."""
    low, high = _span(np.floor(position[[0, -1]]).astype(np.int64), y.size)
    return CubicSpline(np.arange(low, high, dtype=float), y[low:high])(position)


def _shaft_angle(
    x: NDArray[np.float64],
    fs: float,
    tacho: ArrayLike | None,
    pulse_times: ArrayLike | None,
    pulses_per_rev: int,
    speed_hz: ArrayLike | None,
) -> _ShaftAngle:
    given = [
        name
        for name, v in (("tacho", tacho), ("pulse_times", pulse_times), ("speed_hz", speed_hz))
        if v is not None
    ]
    if len(given) != 1:
        raise ValueError(
            f"give exactly one of tacho, pulse_times and speed_hz, got {given or 'none'}"
        )
    ppr = _check_pulses_per_rev(pulses_per_rev)
    duration_s = (x.size - 1) / fs
    if speed_hz is not None:
        return _angle_from_speed(speed_hz, x.size, fs)
    if tacho is not None:
        if np.shape(tacho) != x.shape:
            raise ValueError(
                f"tacho must be sampled like x: shape {np.shape(tacho)} differs from {x.shape}"
            )
        pulse_times = tacho_pulse_times(tacho, fs, pulses_per_rev=ppr)
    return _angle_from_pulses(pulse_times, ppr, duration_s)


def _default_samples_per_rev(fs: float, min_speed_hz: float) -> int:
    """Enough angle samples that the slowest revolution is sampled at about ``fs``."""
    return math.ceil(fs / min_speed_hz - _WHOLE_TOLERANCE)


def _check_samples_per_rev(samples_per_rev: int) -> int:
    if isinstance(samples_per_rev, bool) or not isinstance(samples_per_rev, int | np.integer):
        raise ValueError(f"samples_per_rev must be an integer >= 4, got {samples_per_rev!r}")
    if samples_per_rev < 4:
        raise ValueError(f"samples_per_rev must be an integer >= 4, got {samples_per_rev!r}")
    return int(samples_per_rev)


@dataclass(frozen=True)
class OrderSpectrum:
    """Amplitude against order (cycles per revolution), see :meth:`OrderTracked.order_spectrum`.

    Attributes
    ----------
    orders : ndarray
        Bin orders, from 0 to ``samples_per_rev / 2``.
    amplitude : ndarray
        Coherent-gain-corrected one-sided amplitude: a component of amplitude ``A`` at an
        order on a bin shows ``A``.
    resolution : float
        Bin spacing in orders, ``1 / revolutions``.
    """

    orders: NDArray[np.float64] = field(repr=False)
    amplitude: NDArray[np.float64] = field(repr=False)
    resolution: float

    def line(self, order: float, tolerance: float) -> tuple[float, float]:
        """Order and amplitude of the largest bin within ``order ± tolerance``."""
        return _largest_bin(self.orders, self.amplitude, order, tolerance, "orders")


@dataclass(frozen=True)
class OrderTracked:
    """A signal resampled at uniform shaft angle (see :func:`order_track`).

    Attributes
    ----------
    x : ndarray
        The resampled signal: ``samples_per_rev`` samples per revolution over whole
        revolutions from the reference (the first tacho pulse, or the first sample).
    samples_per_rev : int
        Angular sampling rate.
    revolutions : ndarray
        Shaft angle of each sample in revolutions from the reference, ``j / samples_per_rev``
        (made when asked for).
    times_s : ndarray
        Time of each sample (s) from the record's first sample (made when asked for).
    """

    x: NDArray[np.float64] = field(repr=False)
    samples_per_rev: int
    _angle: _ShaftAngle = field(repr=False)

    @property
    def revolutions(self) -> NDArray[np.float64]:
        return np.arange(self.x.size) / self.samples_per_rev

    @cached_property
    def times_s(self) -> NDArray[np.float64]:
        times = np.empty(self.x.size)
        for start, revolutions in _angle_blocks(self.x.size, self.samples_per_rev):
            times[start : start + revolutions.size] = self._angle.time_at(revolutions)
        return times

    @property
    def n_revolutions(self) -> int:
        """Number of whole revolutions covered."""
        return self.x.size // self.samples_per_rev

    def order_spectrum(self, *, window: Window = "hann", detrend: bool = True) -> OrderSpectrum:
        """Amplitude spectrum against order; see :func:`~epicycle.signal.amplitude_spectrum`."""
        return OrderSpectrum(
            orders=np.fft.rfftfreq(self.x.size, 1.0 / self.samples_per_rev),
            amplitude=_one_sided_amplitude(self.x, window, detrend),
            resolution=1.0 / self.n_revolutions,
        )


def order_track(
    x: ArrayLike,
    fs: float,
    *,
    tacho: ArrayLike | None = None,
    pulse_times: ArrayLike | None = None,
    pulses_per_rev: int = 1,
    speed_hz: ArrayLike | None = None,
    samples_per_rev: int | None = None,
) -> OrderTracked:
    """Resample ``x`` at uniform shaft angle (computed order tracking).

    Give the shaft angle by exactly one of ``tacho``, ``pulse_times`` or ``speed_hz``.

    Parameters
    ----------
    x : array_like
        1-D real signal.
    fs : float
        Sampling frequency (Hz).
    tacho : array_like, optional
        Tachometer signal sampled like ``x``; its pulses come from :func:`tacho_pulse_times`
        with default threshold and hysteresis.
    pulse_times : array_like, optional
        Tacho pulse times (s from the first sample), ``pulses_per_rev`` per revolution,
        taken as equally spaced in angle.
        Revolution 0 is the first pulse; only the span between first and last pulse is
        used, since a spline extrapolated beyond it has no data to follow the speed.
    pulses_per_rev : int, default 1
        Pulses per revolution of ``tacho`` or ``pulse_times``.
    speed_hz : float or array_like, optional
        Shaft speed (rev/s), constant or one value per sample (integrated, trapezoidal);
        revolution 0 is the first sample.
    samples_per_rev : int, optional
        Angular sampling rate (>= 4). Default ``ceil(fs / slowest speed)`` (for pulses, the
        slowest revolution's mean speed), so no revolution is sampled much more coarsely
        than ``fs``; with fewer, content above ``samples_per_rev / 2`` orders aliases.

    Returns
    -------
    OrderTracked
        The resampled signal over the whole revolutions covered.

    Raises
    ------
    ValueError
        If not exactly one angle source is given, on invalid inputs, or if the record does
        not hold one whole revolution.
    """
    fs = check_fs(fs)
    arr = _as_record(x, "x")
    angle = _shaft_angle(arr, fs, tacho, pulse_times, pulses_per_rev, speed_hz)
    # a speed per sample (or a tacho) is not needed beyond the angle: not held beside the
    # resampled record when the caller handed it over
    del tacho, pulse_times, speed_hz
    spr = (
        _default_samples_per_rev(fs, angle.min_speed_hz)
        if samples_per_rev is None
        else _check_samples_per_rev(samples_per_rev)
    )
    # A revolution is covered when its last angle sample, 1/spr before its end, is; up to
    # half a sample past the last one is extrapolated rather than losing a revolution.
    half_sample_revs = angle.min_speed_hz / (2.0 * fs)
    n_revolutions = math.floor(angle.revolutions + 1.0 / spr + half_sample_revs)
    if n_revolutions < 1:
        raise ValueError(
            f"the record covers {angle.revolutions:.3g} revolutions; order tracking needs at "
            "least one whole revolution"
        )
    resampled = np.empty(n_revolutions * spr)
    previous = -np.inf  # the time of the previous block's last sample
    for start, revolutions in _angle_blocks(resampled.size, spr):
        times = angle.time_at(revolutions)
        if times[0] <= previous or np.any(np.diff(times) <= 0):
            raise ValueError("the shaft angle does not increase steadily: check the pulse times")
        previous = times[-1]
        resampled[start : start + times.size] = _spline_at(arr, times * fs)
    return OrderTracked(x=resampled, samples_per_rev=spr, _angle=angle)


def _angle_blocks(
    n_samples: int, samples_per_rev: int
) -> Iterator[tuple[int, NDArray[np.float64]]]:
    """The first index and the angles (revolutions) of each block of ``n_samples`` uniform
    angle samples."""
    for start in range(0, n_samples, _BLOCK_SAMPLES):
        yield start, np.arange(start, min(n_samples, start + _BLOCK_SAMPLES)) / samples_per_rev


@dataclass(frozen=True)
class SynchronousAverage:
    """Result of :func:`time_synchronous_average`.

    Attributes
    ----------
    average : ndarray, shape (samples_per_rev,)
        The averaged revolution: the part of the signal periodic with the shaft.
    angle_rad : ndarray, shape (samples_per_rev,)
        Shaft angle of each sample of :attr:`average`, ``2π j / samples_per_rev``.
    n_averages : int
        Number of whole revolutions averaged.
    residual : ndarray, shape (n_averages · samples_per_rev,)
        The angle-resampled signal minus the average repeated every revolution: what does not
        repeat with the shaft (noise, other shafts, a local fault's once-off impacts).
    residual_times_s : ndarray
        Time (s, from the record's first sample) of each residual sample.
    """

    average: NDArray[np.float64] = field(repr=False)
    angle_rad: NDArray[np.float64] = field(repr=False)
    n_averages: int
    residual: NDArray[np.float64] = field(repr=False)
    residual_times_s: NDArray[np.float64] = field(repr=False)

    @property
    def samples_per_rev(self) -> int:
        """Samples per revolution of :attr:`average`."""
        return self.average.size


def time_synchronous_average(
    x: ArrayLike,
    fs: float,
    *,
    period_s: float | None = None,
    tacho: ArrayLike | None = None,
    pulse_times: ArrayLike | None = None,
    pulses_per_rev: int = 1,
    samples_per_rev: int | None = None,
) -> SynchronousAverage:
    """Average ``x`` over whole shaft revolutions, at constant speed or from a tacho.

    The signal is order tracked (:func:`order_track`) and its revolutions averaged. Over
    ``N`` revolutions white noise of RMS ``σ`` leaves ``σ/√N`` in the average, and a tone at
    a non-integer order ``q`` is kept with gain ``|sin(πNq)| / (N·|sin(πq)|)``.

    Parameters
    ----------
    x : array_like
        1-D real signal.
    fs : float
        Sampling frequency (Hz).
    period_s : float, optional
        Revolution period at constant speed (s); revolution 0 starts at the first sample.
        When ``period_s·fs`` is a whole number, the default ``samples_per_rev`` equals it and
        no interpolation happens.
    tacho, pulse_times, pulses_per_rev
        Tacho signal or pulse times instead of ``period_s``; see :func:`order_track`.
    samples_per_rev : int, optional
        Samples of the averaged revolution; default as :func:`order_track`.

    Returns
    -------
    SynchronousAverage
        The averaged revolution, its angles, the number of revolutions and the residual.

    Raises
    ------
    ValueError
        If not exactly one of ``period_s``, ``tacho``, ``pulse_times`` is given, if the record
        holds fewer than 2 whole revolutions, or on invalid inputs.
    """
    given = [
        n
        for n, v in (("period_s", period_s), ("tacho", tacho), ("pulse_times", pulse_times))
        if v is not None
    ]
    if len(given) != 1:
        raise ValueError(
            f"give exactly one of period_s, tacho and pulse_times, got {given or 'none'}"
        )
    if period_s is not None:
        period = check_duration(period_s, "period_s")
        speed_hz: float | None = 1.0 / period
    else:
        speed_hz = None
    tracked = order_track(
        x,
        fs,
        tacho=tacho,
        pulse_times=pulse_times,
        pulses_per_rev=pulses_per_rev,
        speed_hz=speed_hz,
        samples_per_rev=samples_per_rev,
    )
    n = tracked.n_revolutions
    if n < _MIN_TSA_REVOLUTIONS:
        raise ValueError(
            f"the record holds {n} whole revolution(s); time-synchronous averaging needs at "
            f"least {_MIN_TSA_REVOLUTIONS}"
        )
    spr = tracked.samples_per_rev
    revolutions = tracked.x.reshape(n, spr)
    average = revolutions.mean(axis=0)
    return SynchronousAverage(
        average=average,
        angle_rad=2.0 * np.pi * np.arange(spr) / spr,
        n_averages=n,
        residual=(revolutions - average).ravel(),
        residual_times_s=tracked.times_s,
    )
