"""Envelope analysis: Hilbert envelope, squared envelope spectrum and peak checks at fault orders.

Plain functions on arrays, SciPy style: the time axis is ``axis=-1`` and the sampling rate is
``fs`` in Hz.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import fft as sp_fft
from scipy.fft import next_fast_len
from scipy.signal import butter, sosfilt, sosfilt_zi

from epicycle.signal import _long_fft
from epicycle.signal.checks import (
    check_band,
    check_duration,
    check_outlier_multiple,
    check_signal,
    optional_fs,
)
from epicycle.signal.spectrum import _apply_window, _RealTransform

__all__ = [
    "PeakCheck",
    "band_squared_envelope_spectra",
    "band_squared_envelope_spectrum",
    "envelope",
    "find_peaks_at",
    "noise_exceedance",
    "recurrent_peak_level",
    "spectral_negentropy",
    "sporadic_blanked",
    "sporadic_kept",
    "squared_envelope_spectrum",
    "squared_envelope_spectrum_of",
]

_BUTTER_ORDER = 4
_BLOCK_SAMPLES = 1 << 16  # samples filtered at a time along the time axis
_BLOCK_BINS = 1 << 16  # spectral bins of a band formed at a time


def _band_pass_sos(fs: float, lo: float, hi: float) -> NDArray | None:
    """The Butterworth sections of the pass band ``lo``–``hi`` (``None``: the whole band)."""
    nyq = fs / 2.0
    if lo == 0.0 and hi == nyq:
        return None
    if lo == 0.0:
        return butter(_BUTTER_ORDER, hi, btype="lowpass", fs=fs, output="sos")
    if hi == nyq:
        return butter(_BUTTER_ORDER, lo, btype="highpass", fs=fs, output="sos")
    return butter(_BUTTER_ORDER, [lo, hi], btype="bandpass", fs=fs, output="sos")


def _band_pass(
    x: NDArray, fs: float, band: tuple[float, float], axis: int, out: NDArray | None = None
) -> NDArray:
    """``x`` band-passed (see :func:`envelope`), into ``out`` if given (``x``'s shape)."""
    lo, hi = check_band(band, fs)
    sos = _band_pass_sos(fs, lo, hi)
    if sos is None:
        if out is None:
            return x
        out[...] = x
        return out
    padlen = min(3 * 2 * sos.shape[0], x.shape[axis] - 1)
    if out is None:
        out = np.empty(x.shape)
    _zero_phase(sos, np.moveaxis(x, axis, -1), padlen, np.moveaxis(out, axis, -1))
    return out


def _power_gain(sos: NDArray, cycles_per_sample: NDArray) -> NDArray:
    """|H|² of the sections ``sos`` at each frequency (cycles per sample): the power gain
    of the forward-backward filter, ``np.abs(sosfreqz(sos, worN=f, fs=fs)[1]) ** 2`` to
    rounding, in real arithmetic (one cosine pair for all sections, where ``sosfreqz``
    takes a complex exponential and two complex polynomials per section). With
    z = e^(−iω), |b0 + b1 z + b2 z²|² = b0² + b1² + b2² + 2(b0 b1 + b1 b2) cos ω
    + 2 b0 b2 cos 2ω, and the same of the denominator.

    >>> import numpy as np
    >>> from scipy.signal import butter, sosfreqz
    >>> sos = butter(4, [0.2, 0.3], btype="bandpass", output="sos", fs=1.0)
    >>> f = np.linspace(0.0, 0.5, 101)
    >>> reference = np.abs(sosfreqz(sos, worN=f, fs=1.0)[1]) ** 2
    >>> bool(np.allclose(_power_gain(sos, f), reference, rtol=1e-12, atol=1e-15))
    True
    """
    omega = 2.0 * np.pi * np.asarray(cycles_per_sample, dtype=float)
    cos1, cos2 = np.cos(omega), np.cos(2.0 * omega)

    def squared_modulus(c0: float, c1: float, c2: float) -> NDArray:
        return (
            (c0 * c0 + c1 * c1 + c2 * c2) + 2.0 * (c0 * c1 + c1 * c2) * cos1 + 2.0 * c0 * c2 * cos2
        )

    gain = np.ones(omega.shape)
    for section in sos:
        gain *= squared_modulus(*section[:3])
        gain /= squared_modulus(*section[3:])
    return gain


def _zero_phase(sos: NDArray, x: NDArray, padlen: int, out: NDArray) -> None:
    """``out[...] = sosfiltfilt(sos, x, padlen=padlen)`` along the last axis, equal to it
    sample for sample, filtered block by block.

    ``sosfiltfilt`` holds the odd-extended signal, its forward pass and the reversed
    backward pass at once: three copies of ``x``. Here the forward pass runs over the left
    extension, ``x`` block by block and the right extension, carrying the filter state;
    the backward pass starts from the end of the forward one, as ``sosfiltfilt``'s does,
    and runs back over the right extension and the output blocks in place.
    """
    zi = sosfilt_zi(sos).reshape((sos.shape[0],) + (1,) * (x.ndim - 1) + (2,))
    left = 2 * x[..., :1] - x[..., padlen:0:-1]
    right = 2 * x[..., -1:] - x[..., -2 : -(padlen + 2) : -1]
    n = x.shape[-1]
    _, state = sosfilt(sos, left, zi=zi * left[..., :1])
    for start in range(0, n, _BLOCK_SAMPLES):
        block = slice(start, min(n, start + _BLOCK_SAMPLES))
        out[..., block], state = sosfilt(sos, x[..., block], zi=state)
    right, _ = sosfilt(sos, right, zi=state)
    _, state = sosfilt(sos, right[..., ::-1], zi=zi * right[..., -1:])
    for stop in range(n, 0, -_BLOCK_SAMPLES):
        block = slice(max(0, stop - _BLOCK_SAMPLES), stop)
        backward, state = sosfilt(sos, out[..., block][..., ::-1], zi=state)
        out[..., block] = backward[..., ::-1]


def _analytic_modulus(spectrum: NDArray, axis: int) -> NDArray:
    """The modulus of the analytic signal of a real signal from its ``fft`` along ``axis``:
    ``np.abs(scipy.signal.hilbert(x, axis=axis))`` for ``spectrum = fft(x, axis=axis)``,
    equal to it. The spectrum is overwritten: one complex copy of the signal is held where
    ``hilbert`` holds two."""
    n = spectrum.shape[axis]
    moved = np.moveaxis(spectrum, axis, -1)
    # the analytic signal's spectrum: positive frequencies doubled, negative ones removed
    moved[..., 1 : (n + 1) // 2] *= 2.0
    moved[..., n // 2 + 1 :] = 0.0
    return np.abs(sp_fft.ifft(spectrum, axis=axis, overwrite_x=True))


def envelope(
    x: ArrayLike,
    fs: float | None = None,
    *,
    band: tuple[float, float] | None = None,
    axis: int = -1,
    out: NDArray | None = None,
) -> NDArray:
    """Hilbert envelope ``|x + i·H{x}|``, optionally after a zero-phase band-pass.

    Parameters
    ----------
    x : array_like
        Real signal(s); time along ``axis``.
    fs : float, optional
        Sampling frequency in Hz; required when ``band`` is given.
    band : (float, float), optional
        Pass band ``(low_hz, high_hz)`` with ``0 <= low < high <= fs/2``: the signal is first
        filtered forward-backward (``sosfiltfilt``) by a 4th-order Butterworth band-pass
        (low-pass if ``low == 0``, high-pass if ``high == fs/2``), so the envelope is not
        delayed.
    axis : int, default -1
        Time axis.
    out : ndarray, optional
        A float64 array of ``x``'s shape to write the envelope into, ``x`` itself allowed
        (it is read whole before ``out`` is written): a long record's envelope then takes
        no memory of its own.

    Returns
    -------
    ndarray
        The envelope, same shape as ``x`` (``out`` when given).

    Raises
    ------
    ValueError
        On complex, non-finite or too short ``x``, a non-positive ``fs``, ``band`` without
        ``fs`` or an invalid ``band``.
    """
    arr = check_signal(x, axis)
    fs_ = optional_fs(fs, required=band is not None)
    pair = _long_fft.factor_pair(arr.size) if arr.ndim == 1 else None
    if pair is not None:  # a long record: band-passed into the transform's own array
        analytic = np.zeros(arr.size, dtype=complex)
        if band is None:
            analytic.real = arr
        else:
            assert fs_ is not None
            _band_pass(arr, fs_, band, axis, out=analytic.real)
        return _long_fft.analytic_modulus(analytic, pair, out=out)
    if band is not None:
        assert fs_ is not None
        arr = _band_pass(arr, fs_, band, axis)
    spectrum = sp_fft.fft(arr, axis=axis)
    del arr  # the band-passed signal is not needed beyond its spectrum
    modulus = _analytic_modulus(spectrum, axis)
    if out is None:
        return modulus
    out[...] = modulus
    return out


def squared_envelope_spectrum(
    x: ArrayLike,
    fs: float,
    *,
    band: tuple[float, float] | None = None,
    window: str | None = "hann",
    axis: int = -1,
) -> tuple[NDArray, NDArray]:
    """Amplitude spectrum of the squared envelope (SES).

    The squared envelope ``|x_a|²`` of the (optionally band-passed, see :func:`envelope`)
    analytic signal has its mean removed, is windowed and Fourier transformed; the one-sided
    amplitude is scaled so that a component ``A·cos(2πft)`` of the squared envelope shows as
    ``A`` at ``f`` (window coherent gain corrected).

    Parameters
    ----------
    x : array_like
        Real signal(s); time along ``axis``.
    fs : float
        Sampling frequency in Hz.
    band : (float, float), optional
        Demodulation band ``(low_hz, high_hz)``; see :func:`envelope`.
    window : str or None, default "hann"
        Window name for :func:`scipy.signal.get_window` (``None`` = rectangular).
    axis : int, default -1
        Time axis.

    Returns
    -------
    frequencies : ndarray
        ``rfftfreq(n, 1/fs)``, from 0 to fs/2.
    amplitude : ndarray
        One-sided amplitude spectrum, frequency along ``axis``.
    """
    fs_ = optional_fs(fs, required=True)
    assert fs_ is not None
    return squared_envelope_spectrum_of(
        envelope(x, fs_, band=band, axis=axis), fs_, window=window, axis=axis
    )


def squared_envelope_spectrum_of(
    env: ArrayLike, fs: float, *, window: str | None = "hann", axis: int = -1
) -> tuple[NDArray, NDArray]:
    """The squared envelope spectrum of an envelope already computed (by :func:`envelope`),
    scaled as :func:`squared_envelope_spectrum`, which is this applied to
    ``envelope(x, fs, band=band)``."""
    fs_ = optional_fs(fs, required=True)
    assert fs_ is not None
    # in place where the arrays are this function's own: a long record's envelope is large
    arr = np.asarray(env, dtype=float)
    squared = _RealTransform(arr.shape, axis)
    sq = np.square(arr, out=squared.samples)
    sq -= sq.mean(axis=axis, keepdims=True)
    n = sq.shape[axis]
    gain = _apply_window(sq, window, axis=axis)
    del sq
    spec = squared.magnitude()
    spec /= gain
    scale = np.full(spec.shape[axis], 2.0)
    scale[0] = 1.0
    if n % 2 == 0:
        scale[-1] = 1.0
    shape = [1] * spec.ndim
    shape[axis] = scale.size
    spec *= scale.reshape(shape)
    # rfftfreq's values, made in place: it holds an integer ramp beside the result
    frequencies = np.arange(n // 2 + 1, dtype=float)
    frequencies *= 1.0 / (n * (1.0 / fs_))
    return frequencies, spec


def band_squared_envelope_spectrum(
    spectrum: ArrayLike, n: int, fs: float, band: tuple[float, float], up_to_hz: float
) -> tuple[NDArray, NDArray]:
    """The squared envelope spectrum of one band up to ``up_to_hz``, from the record's
    spectrum, at the rate the band's envelope needs.

    The same quantity as ``squared_envelope_spectrum(x, fs, band=band)`` below
    ``up_to_hz``: the band's analytic signal is formed in the frequency domain (the
    forward-backward Butterworth filter's gain |H|², half a bandwidth either side of the band)
    and brought to baseband at a rate just above its support plus ``up_to_hz``, so that its
    squared magnitude does not alias below ``up_to_hz``; then Hann-windowed as there. Many
    bands of a long record then cost one FFT of the record (``spectrum``) and one short FFT
    each. The filter is circular here, so the two differ a little near the record's ends.

    Parameters
    ----------
    spectrum : array_like
        ``np.fft.rfft`` of the real record (mean removed), of ``n`` samples.
    n : int
        The record's length.
    fs : float
        Sampling frequency in Hz.
    band : (float, float)
        Pass band, as for :func:`envelope`.
    up_to_hz : float
        The highest envelope frequency wanted (> 0).

    Returns
    -------
    (ndarray, ndarray)
        Frequencies (the record's bins, k·fs/n, from 0 to ``up_to_hz``) and the spectrum.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> fs, n = 10_000.0, 50_000
    >>> x = rng.standard_normal(n)
    >>> x[::1250] += 40.0                          # impulses at 8 Hz
    >>> x -= x.mean()
    >>> f, fast = band_squared_envelope_spectrum(np.fft.rfft(x), n, fs, (2000.0, 4000.0), 50.0)
    >>> f_ref, ref = squared_envelope_spectrum(x, fs, band=(2000.0, 4000.0))
    >>> bool(np.allclose(f, f_ref[: f.size]))
    True
    >>> bool(np.max(np.abs(fast - ref[: f.size])) < 0.02 * ref[1:f.size].max())
    True
    """
    frequencies, spectra = band_squared_envelope_spectra(spectrum, n, fs, band, up_to_hz)
    return frequencies, spectra[0]


def recurrent_peak_level(x: ArrayLike, fs: float, period_s: float) -> float | None:
    """The median over the whole periods of ``x`` of each period's maximum: the height a
    signal reaches once in every period.

    An impulse that recurs every ``period_s`` reaches it in every period; a sporadic one
    (a random impact) in a few, which leaves the median where the rest are. ``None`` when
    ``x`` holds fewer than three whole periods.

    Examples
    --------
    >>> import numpy as np
    >>> fs = 1000.0
    >>> x = np.zeros(2000)
    >>> x[::100] = 1.0                             # an impulse every 0.1 s
    >>> x[[550, 1250]] = 50.0                      # two impacts
    >>> recurrent_peak_level(x, fs, 0.1)
    1.0
    """
    fs_ = optional_fs(fs, required=True)
    assert fs_ is not None
    values = np.asarray(x, dtype=float)
    check_duration(period_s, "period_s")
    length = max(1, round(period_s * fs_))
    periods = values.size // length
    if periods < 3:
        return None
    maxima = values[: periods * length].reshape(periods, length).max(axis=1)
    return float(np.median(maxima))


def band_squared_envelope_spectra(
    spectrum: ArrayLike,
    n: int,
    fs: float,
    band: tuple[float, float],
    up_to_hz: float,
    recurrence_periods_s: Sequence[float] = (),
    outlier_multiple: float = 4.0,
) -> tuple[NDArray, list[NDArray]]:
    """:func:`band_squared_envelope_spectrum`, and the same spectrum with the squared
    envelope's sporadic transients blanked, for each of ``recurrence_periods_s``.

    A few large sporadic transients (random impacts ringing a resonance) put a broadband
    floor into the squared envelope spectrum that hides the lines of many small periodic
    impulses. What recurs every period reaches the :func:`recurrent_peak_level` (the median
    over the periods of each period's maximum) in most periods; a transient rising over
    ``outlier_multiple`` times it does not recur. Each stretch of the squared envelope
    above the recurrent level that rises over that is set to the mean of the rest, so
    that a transient contributes no more than one recurring impulse, while a train
    recurring at that period keeps its lines. The blanks fall where the transients do,
    not at the period: they make no periodicity of their own.

    Returns
    -------
    (ndarray, list of ndarray)
        Frequencies, and the spectrum as it is followed by one per recurrence period (the
        first itself, not a copy, where nothing rises over the outlier level or the record
        holds fewer than three periods).

    Examples
    --------
    A train of small impulses at 8 Hz, and four large impacts at random times, ringing the
    same band:

    >>> import numpy as np
    >>> rng = np.random.default_rng(1)
    >>> fs, n = 10_000.0, 50_000
    >>> x = 0.3 * rng.standard_normal(n)
    >>> x[::1250] += 8.0
    >>> x[rng.choice(n, 4, replace=False)] += 400.0
    >>> x -= x.mean()
    >>> f, (plain, blanked) = band_squared_envelope_spectra(
    ...     np.fft.rfft(x), n, fs, (2000.0, 4000.0), 50.0, recurrence_periods_s=[0.125])
    >>> line = int(np.argmin(np.abs(f - 8.0)))
    >>> floor = lambda s: float(np.median(s[(f > 10.0) & (f < 14.0)]))
    >>> bool(plain[line] < 3 * floor(plain) and blanked[line] > 5 * floor(blanked))
    True
    """
    record_spectrum = np.asarray(spectrum)
    fs_ = optional_fs(fs, required=True)
    assert fs_ is not None
    lo, hi = check_band(band, fs_)
    if not np.isfinite(up_to_hz) or up_to_hz <= 0:
        raise ValueError(f"up_to_hz must be a positive frequency, got {up_to_hz!r}")
    check_outlier_multiple(outlier_multiple)
    df = fs_ / n
    width = hi - lo
    # half a bandwidth either side: the filter's power gain there is 30 dB down or more
    first = max(1, math.floor((lo - 0.5 * width) / df))
    last = min(record_spectrum.size - 1, math.ceil((hi + 0.5 * width) / df))
    count = last + 1 - first
    sos = _band_pass_sos(fs_, lo, hi)
    top = math.ceil(up_to_hz / df) + 2
    m = next_fast_len(count + top + 1)
    # a wide band of a long record spans a good part of its spectrum: the band is formed
    # block by block and every step below works in place, with the same arithmetic
    baseband = np.zeros(m, dtype=complex)
    for start in range(0, count, _BLOCK_BINS):
        stop = min(count, start + _BLOCK_BINS)
        block = baseband[start:stop]
        np.multiply(record_spectrum[first + start : first + stop], 2.0, out=block)
        if sos is not None:
            block *= _power_gain(sos, np.arange(first + start, first + stop) * (df / fs_))
    pair = _long_fft.factor_pair(m)
    raw = None
    if pair is None:
        analytic = np.fft.ifft(baseband)
        del baseband
        analytic *= m / n
        squared = np.abs(analytic)
        del analytic
        squared **= 2
        raw = squared.copy() if recurrence_periods_s else None
        ses = _windowed_magnitude(squared, squared)
    else:  # a long band, transformed in place: |ifft(X)|·m = |fft(conj X)|
        np.conjugate(baseband, out=baseband)
        magnitude = np.abs(_long_fft.forward(baseband, pair))
        del baseband
        windowed = _RealTransform((m,))
        squared = windowed.samples
        # the transform's layout back to time order, into the next transform's own array
        np.copyto(squared.reshape(pair[1], pair[0]), magnitude.T)
        del magnitude
        squared /= n
        squared **= 2
        raw = squared.copy() if recurrence_periods_s else None
        ses = _windowed_magnitude(squared, windowed)
        del squared
    # the bins up to up_to_hz only (and a copy of them, the rest freed)
    frequencies = np.arange(min(ses.size, top)) * df
    end = int(np.searchsorted(frequencies, up_to_hz, side="right"))
    plain = _one_sided(ses, m)[:end].copy()
    del ses
    out = [plain]
    for period in recurrence_periods_s:
        assert raw is not None
        # blanked into the transform's own array (a long even one's four-step FFT, packed:
        # no scratch or plan of its length): no copy of it beside its spectrum's work
        blanked = _long_fft.RealSpectrum(raw.size)
        # the squared envelope's rate is m samples over the record's duration
        if sporadic_blanked(raw, m / (n / fs_), period, outlier_multiple,
                            out=blanked.samples) is None:  # fmt: skip
            out.append(plain)
            continue
        out.append(_one_sided(_windowed_magnitude(blanked.samples, blanked), m)[:end].copy())
    return frequencies[:end], out


def sporadic_blanked(
    x: ArrayLike,
    fs: float,
    period_s: float,
    outlier_multiple: float = 4.0,
    out: NDArray | None = None,
) -> NDArray | None:
    """``x`` (a squared envelope, or an envelope) with its sporadic transients blanked at
    the recurrence period ``period_s``: each stretch above the :func:`recurrent_peak_level`
    that rises over ``outlier_multiple`` times it is set to the mean of the rest (see
    :func:`band_squared_envelope_spectra`), into ``out`` if given. ``None`` when nothing
    rises that far or ``x`` holds fewer than three periods (nothing to blank).

    The same stretches are blanked in an envelope at ``sqrt(outlier_multiple)`` as in its
    square at ``outlier_multiple`` (the recurrent level and the stretches are the same).

    >>> import numpy as np
    >>> x = np.ones(1000)
    >>> x[::100] = 3.0                  # a recurring impulse every 0.1 s
    >>> x[[250, 251]] = 40.0            # one impact
    >>> blanked = sporadic_blanked(x, 1000.0, 0.1)
    >>> round(float(blanked[250]), 2), float(blanked[300]), sporadic_blanked(blanked, 1000.0, 0.1)
    (1.02, 3.0, None)
    """
    values = np.asarray(x, dtype=float)
    found = _sporadic_levels(values, fs, period_s, outlier_multiple)
    if found is None:
        return None
    return _blanked(values, *found, out=out)


def sporadic_kept(
    x: ArrayLike, fs: float, period_s: float, outlier_multiple: float = 4.0
) -> NDArray | None:
    """Which samples of ``x`` (a squared envelope, or an envelope) :func:`sporadic_blanked`
    keeps: False over each stretch above the :func:`recurrent_peak_level` at
    ``period_s`` that rises over ``outlier_multiple`` times it (a transient's peak and the
    ringing tail that keeps it above the recurring level), True elsewhere. ``None`` when
    nothing rises that far or ``x`` holds fewer than three periods (nothing to blank).

    >>> import numpy as np
    >>> x = np.ones(1000)
    >>> x[::100] = 3.0                  # a recurring impulse every 0.1 s
    >>> x[248:253] = [2.0, 20.0, 40.0, 20.0, 0.5]    # one impact
    >>> np.flatnonzero(~sporadic_kept(x, 1000.0, 0.1)).tolist()
    [249, 250, 251]
    """
    values = np.asarray(x, dtype=float)
    found = _sporadic_levels(values, fs, period_s, outlier_multiple)
    if found is None:
        return None
    keep = np.ones(values.size, dtype=bool)
    for start, stop in _sporadic_stretches(values, *found):
        keep[start:stop] = False
    return keep


def _sporadic_levels(
    values: NDArray, fs: float, period_s: float, outlier_multiple: float
) -> tuple[float, float] | None:
    """The recurrent level of ``values`` and the outlier level over it, or None when
    nothing rises over the outlier level or there are fewer than three periods."""
    check_outlier_multiple(outlier_multiple)
    level = recurrent_peak_level(values, fs, period_s)
    if level is None or float(values.max()) <= outlier_multiple * level:
        return None
    return level, outlier_multiple * level


def _sporadic_stretches(x: NDArray, level: float, outlier: float) -> list[tuple[int, int]]:
    """(start, stop) of every stretch of ``x`` above ``level`` that rises over ``outlier``."""
    # one byte a sample (with a zero either end, so that every stretch starts and stops)
    above = np.zeros(x.size + 2, dtype=np.int8)
    np.greater(x, level, out=above[1:-1].view(bool))
    edges = np.flatnonzero(np.diff(above))
    del above
    starts, stops = edges[::2], edges[1::2]
    # between one stretch and the next nothing exceeds level, so each maximum is its stretch's
    peaks = np.maximum.reduceat(x, starts)
    return list(zip(starts[peaks > outlier], stops[peaks > outlier], strict=True))


def _blanked(x: NDArray, level: float, outlier: float, out: NDArray | None = None) -> NDArray:
    """A copy of ``x`` (into ``out`` if given) with every stretch above ``level`` that rises
    over ``outlier`` set to the mean of the rest: a transient's peak and the ringing tail
    that keeps it above the recurring level go, and what is left of it is no more than one
    recurring impulse."""
    stretches = _sporadic_stretches(x, level, outlier)
    # the rest's mean from the whole sum less the stretches': no copy of the rest is made
    blanked = sum(int(stop - start) for start, stop in stretches)
    fill = (float(np.sum(x)) - sum(float(np.sum(x[start:stop])) for start, stop in stretches)) / (
        x.size - blanked
    )
    if out is None:
        out = np.empty_like(x)
    out[...] = x
    for start, stop in stretches:
        out[start:stop] = fill
    return out


def _windowed_magnitude(squared: NDArray, transform) -> NDArray:
    """|rfft| of ``squared`` (mean removed, Hann-windowed, in place) over the window's sum;
    ``transform`` is ``squared`` itself or the :class:`_RealTransform` or
    :class:`~epicycle.signal._long_fft.RealSpectrum` holding it."""
    squared -= squared.mean()
    gain = _apply_window(squared, "hann")
    if isinstance(transform, _RealTransform):
        ses = transform.magnitude()
    elif isinstance(transform, _long_fft.RealSpectrum):
        del squared
        ses = np.abs(transform.transform())
    else:
        ses = np.abs(np.fft.rfft(squared))
    ses /= gain
    return ses


def _one_sided(ses: NDArray, m: int) -> NDArray:
    """``ses`` with its interior bins doubled (in place): the negative frequencies folded in."""
    ses[1:] *= 2.0
    if m % 2 == 0:
        ses[-1] /= 2.0
    return ses


def noise_exceedance(ratio: float) -> float:
    """The chance that one bin of an amplitude spectrum of noise exceeds ``ratio`` times
    the spectrum's median: ``2**(-ratio²)``.

    The spectra of this module (:func:`squared_envelope_spectrum`,
    :func:`band_squared_envelope_spectrum`, the spectrum :func:`find_peaks_at` reads) are
    *magnitudes* |X(f)|. For noise, a bin X(f) of a long record is a sum of many weakly
    dependent terms, so complex Gaussian (even when the squared envelope itself, as that
    of Gaussian noise, is far from Gaussian); its magnitude is then Rayleigh distributed,
    P(|X| > a) = exp(−a²/σ²), whose median is σ √(ln 2). So P(|X| > c·median) = 2^(−c²).
    (The bin's *power* |X|² is exponential: it exceeds c times its median with
    probability 2^(−c).)

    >>> noise_exceedance(1.0)
    0.5
    >>> round(noise_exceedance(3.0), 5)  # find_peaks_at's default threshold: 1 bin in 512
    0.00195
    """
    return float(2.0 ** -(ratio * ratio))


def spectral_negentropy(spectrum: ArrayLike) -> float:
    """How much of a (squared envelope) spectrum's power gathers into few lines: the
    negentropy Σ q ln(q·N) of its normalized power q = |S|² / Σ|S|² over its N bins (the
    infogram's statistic, Antoni 2016, *Mech. Syst. Signal Process.* 74).

    0 for a flat spectrum (the envelope of one isolated event, or of a few at random
    times), about 1 − γ = 0.42 for the exponentially distributed bins of noise, ln N for a
    single line: periodic impulses give lines, aperiodic ones a smooth spectrum.

    >>> import numpy as np
    >>> round(spectral_negentropy(np.ones(1000)), 6)
    0.0
    >>> line = np.ones(1000); line[100] = 100.0
    >>> spectral_negentropy(line) > 2.0
    True
    """
    s = np.asarray(spectrum, dtype=float)
    if s.ndim != 1 or s.size == 0 or not np.all(np.isfinite(s)):
        raise ValueError("spectrum must be a non-empty, finite 1-D array")
    power = s**2
    total = float(power.sum())
    if total <= 0.0:
        return 0.0
    q = power[power > 0] / total
    return float(np.sum(q * np.log(q * s.size)))


def _per_target(value: ArrayLike, count: int, name: str) -> NDArray:
    """``value`` (a positive number, or one per target) as one float per target."""
    values = np.asarray(value, dtype=float)
    if values.ndim > 1 or (values.ndim == 1 and values.size != count):
        raise ValueError(f"{name} must be a number or one per target ({count}), got {value!r}")
    if not np.all(np.isfinite(values)) or np.any(values <= 0):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return np.broadcast_to(values, (count,))


@dataclass(frozen=True)
class PeakCheck:
    """Result of :func:`find_peaks_at`, one entry per target frequency.

    Attributes
    ----------
    targets_hz : ndarray
        The requested frequencies.
    present : ndarray of bool
        Whether a significant local maximum was found within the tolerance.
    frequencies_hz : ndarray
        Frequency of the largest bin within ``target ± tolerance`` (NaN if none in range).
    amplitudes : ndarray
        Spectrum value there (NaN if none in range).
    floor : ndarray
        Local spectral floor: the median of the spectrum within ``target ± floor_window_hz``.
    ratio : ndarray
        ``amplitudes / floor`` (the significance that was compared with the threshold).
    """

    targets_hz: NDArray
    present: NDArray
    frequencies_hz: NDArray
    amplitudes: NDArray
    floor: NDArray = field(repr=False)
    ratio: NDArray

    @property
    def all_present(self) -> bool:
        """True if every target was found significant."""
        return bool(np.all(self.present))


def find_peaks_at(
    frequencies: ArrayLike,
    spectrum: ArrayLike,
    targets_hz: ArrayLike,
    *,
    tolerance_hz: ArrayLike,
    significance: float = 3.0,
    floor_window_hz: ArrayLike | None = None,
) -> PeakCheck:
    """Check for spectral peaks at given frequencies (e.g. harmonics ``k·f_fault``).

    For each target the largest bin within ``target ± tolerance_hz`` is taken; it is declared
    present if it is a local maximum of the spectrum (not the flank of a peak outside the
    search range) and exceeds ``significance`` times the local floor, the median of the
    spectrum within ``target ± floor_window_hz``.

    Parameters
    ----------
    frequencies : array_like
        1-D, increasing frequency axis (Hz).
    spectrum : array_like
        1-D amplitude spectrum (non-negative), same length as ``frequencies``.
    targets_hz : array_like
        Frequencies to check (Hz), scalar or 1-D.
    tolerance_hz : float or array_like
        Half-width of the search range (> 0), one for all targets or one per target; should
        cover at least one bin and the expected speed uncertainty times the harmonic order.
    significance : float, default 3.0
        Threshold on ``peak / floor`` (> 0). For an amplitude spectrum of noise (bins
        Rayleigh distributed) a single bin exceeds ``k`` times the median with probability
        ``2**(-k²)`` (:func:`noise_exceedance`): about 0.2 % for the default ``k = 3``.
    floor_window_hz : float or array_like, optional
        Half-width of the window for the median floor, one for all targets or one per
        target; default ``max(10·tolerance_hz, 20 bins)``.

    Returns
    -------
    PeakCheck
        Per-target presence, peak frequency, amplitude, floor and ratio. Targets whose search
        range holds no bin are reported absent with NaN amplitude.

    Raises
    ------
    ValueError
        On mismatched, empty, non-finite or non-increasing inputs, or non-positive
        ``tolerance_hz``, ``significance`` or ``floor_window_hz``.
    """
    f = np.asarray(frequencies, dtype=float)
    s = np.asarray(spectrum, dtype=float)
    t = np.atleast_1d(np.asarray(targets_hz, dtype=float))
    if f.ndim != 1 or s.ndim != 1 or t.ndim != 1:
        raise ValueError("frequencies, spectrum and targets_hz must be 1-D")
    if f.size == 0 or f.size != s.size:
        raise ValueError(
            f"frequencies and spectrum must be non-empty and of equal length, got {f.size} "
            f"and {s.size}"
        )
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(s)) and np.all(np.isfinite(t))):
        raise ValueError("frequencies, spectrum and targets_hz must be finite")
    steps = np.diff(f)
    if np.any(steps <= 0):
        raise ValueError("frequencies must be strictly increasing")
    tolerance = _per_target(tolerance_hz, t.size, "tolerance_hz")
    if not np.isfinite(significance) or significance <= 0:
        raise ValueError(f"significance must be a positive number, got {significance!r}")
    if floor_window_hz is None:
        df = float(np.median(steps)) if f.size > 1 else None
        window = np.maximum(10.0 * tolerance, 20.0 * (tolerance if df is None else df))
    else:
        window = _per_target(floor_window_hz, t.size, "floor_window_hz")

    nan = np.full(t.size, np.nan)
    present = np.zeros(t.size, dtype=bool)
    peak_f, amp, floor, ratio = nan.copy(), nan.copy(), nan.copy(), nan.copy()
    for j, target in enumerate(t):
        lo = int(np.searchsorted(f, target - tolerance[j], side="left"))
        hi = int(np.searchsorted(f, target + tolerance[j], side="right"))
        if hi <= lo:
            continue
        k = lo + int(np.argmax(s[lo:hi]))
        wlo = int(np.searchsorted(f, target - window[j], side="left"))
        whi = int(np.searchsorted(f, target + window[j], side="right"))
        fl = float(np.median(s[wlo:whi]))
        peak_f[j], amp[j], floor[j] = f[k], s[k], fl
        ratio[j] = s[k] / fl if fl > 0 else (np.inf if s[k] > 0 else 0.0)
        left_ok = k == 0 or s[k] >= s[k - 1]
        right_ok = k == s.size - 1 or s[k] >= s[k + 1]
        present[j] = bool(left_ok and right_ok and ratio[j] >= significance)
    return PeakCheck(
        targets_hz=t,
        present=present,
        frequencies_hz=peak_f,
        amplitudes=amp,
        floor=floor,
        ratio=ratio,
    )
