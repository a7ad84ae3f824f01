"""Separating the impulsive part of a record from the deterministic gear-mesh vibration.

Without a tacho the time-synchronous average (:mod:`epicycle.signal.tsa`) cannot remove
the mesh vibration. Cepstral pre-whitening (Sawalhi & Randall 2011, *Vibration-based
Condition Monitoring*, ch. 3; Borghesani, Pennacchi, Randall, Sawalhi & Ricci 2013, *Mech.
Syst. Signal Process.* 36) needs no speed at all: setting the real cepstrum to zero at all
quefrencies but zero is dividing the spectrum by its own magnitude, which flattens the
spectrum. Discrete lines (mesh harmonics and their sidebands, tones) and resonances lose
their height, and what the phase carries, the impulses' timing, stays: every impulse of a
train becomes a short burst of the same, flat, spectrum.

Linear-prediction filtering (Sawalhi, Randall & Endo 2007, *Mech. Syst. Signal Process.*
21) keeps what a short autoregressive model cannot predict from the samples just before:
the mesh harmonics are predictable, an impulse's onset is not. Its memory is short against
the time between impulses, so unlike pre-whitening it leaves a train of impulses in place
even when the train repeats exactly (a gear fault locked to the shafts' angles).

With a tacho, the record is order tracked first and the deterministic part is what repeats
exactly: :func:`synchronous_residual` removes the synchronous average at each period in
turn (the time-synchronous-average residual; Randall 2011, *Vibration-based Condition
Monitoring*, ch. 3), which keeps everything whose period is not one of them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.fft import next_fast_len
from scipy.linalg import solve_toeplitz
from scipy.signal import CZT, correlate, oaconvolve

from epicycle.signal.checks import check_band, check_fs, check_signal, optional_fs

__all__ = ["cepstral_prewhitening", "linear_prediction_residual", "synchronous_residual"]

# The fewest whole periods a synchronous average is taken over: fewer leave too much noise
# in the average for its subtraction to help.
MIN_SYNCHRONOUS_PERIODS = 4

# The shortest transform the synchronous residual works in: its blocks' chirp transforms
# are of this length or a few times the harmonics of a period, whichever is longer.
_SYNCHRONOUS_FFT_SIZE = 1 << 15

# Bins whose magnitude is below this fraction of the largest are set to zero rather than
# divided by (numerical zeros, e.g. of a band-limited or zero-padded record).
_FLOOR_RELATIVE = 1e-12


def cepstral_prewhitening(
    x: ArrayLike,
    fs: float | None = None,
    *,
    band: tuple[float, float] | None = None,
    axis: int = -1,
) -> NDArray:
    """Cepstral pre-whitening: the record with its spectrum flattened to unit magnitude.

    ``irfft(X / |X|)``, X the record's spectrum (Borghesani et al. 2013, eq. 4): the same
    as zeroing the real cepstrum everywhere but at zero quefrency. The result has the
    record's phase, unit magnitude at every frequency bin, and no mean.

    Parameters
    ----------
    x : array_like
        Real signal(s); time along ``axis``.
    fs : float, optional
        Sampling frequency in Hz; required when ``band`` is given.
    band : (float, float), optional
        Keep only ``low_hz <= f <= high_hz`` (``0 <= low < high <= fs/2``) of the whitened
        spectrum, e.g. to leave out the band below the lowest structural resonance.
    axis : int, default -1
        Time axis.

    Returns
    -------
    ndarray
        The whitened signal, same shape as ``x``; scaled so that its mean square is 1 for a
        record whose bins are all kept.

    Raises
    ------
    ValueError
        On complex, non-finite or too short ``x``, a non-positive ``fs``, ``band`` without
        ``fs`` or an invalid ``band``.

    Examples
    --------
    Two mesh harmonics over a train of impulses a tenth of a second apart, give or take
    5 ms: whitened, the impulses stand out (the kurtosis grows from 2 to above 100).

    >>> import numpy as np
    >>> from scipy.stats import kurtosis
    >>> fs = 10_000.0
    >>> t = np.arange(20_000) / fs
    >>> rng = np.random.default_rng(0)
    >>> mesh = np.cos(2 * np.pi * 300 * t) + 0.5 * np.cos(2 * np.pi * 600 * t + 1)
    >>> impulses = np.zeros_like(t)
    >>> impulses[np.arange(20) * 1000 + rng.integers(0, 50, 20)] = 0.3
    >>> x = mesh + impulses + 0.01 * rng.normal(size=t.size)
    >>> round(float(kurtosis(x, fisher=False)), 1)
    2.0
    >>> float(kurtosis(cepstral_prewhitening(x, fs), fisher=False)) > 100
    True
    """
    arr = check_signal(x, axis)
    fs_ = optional_fs(fs, required=band is not None)
    n = arr.shape[axis]
    spectrum = np.fft.rfft(arr, axis=axis)
    magnitude = np.abs(spectrum)
    floor = _FLOOR_RELATIVE * magnitude.max(axis=axis, keepdims=True)
    keep = magnitude > floor
    if band is not None:
        assert fs_ is not None
        low, high = check_band(band, fs_)
        frequencies = np.fft.rfftfreq(n, 1.0 / fs_)
        shape = [1] * arr.ndim
        shape[axis] = frequencies.size
        keep = keep & ((frequencies >= low) & (frequencies <= high)).reshape(shape)
    # the mean carries no information on impulses: it goes, as a whitened record has none
    index = [slice(None)] * arr.ndim
    index[axis] = 0
    keep[tuple(index)] = False
    whitened = np.where(keep, spectrum / np.where(keep, magnitude, 1.0), 0.0)
    # n unit-magnitude bins over the two-sided spectrum give a mean square of 1 / n
    return np.fft.irfft(whitened, n=n, axis=axis) * np.sqrt(n)


def linear_prediction_residual(x: ArrayLike, fs: float, *, memory_s: float = 0.01) -> NDArray:
    """What a linear predictor of ``memory_s`` seconds cannot predict (Sawalhi et al. 2007).

    An autoregressive model of order p = round(memory_s · fs) is fitted to the whole record
    (Yule–Walker equations, from the biased autocorrelation), and the record is filtered by
    its prediction-error filter: e[n] = x[n] − Σ a_k x[n − k]. Discrete lines (mesh
    harmonics) are predicted and removed; impulses, whose onset the preceding p samples do
    not foretell, stay. The memory sets the resolution, 1 / memory_s Hz, of the lines
    removed, and must stay shorter than the gaps between the impulses to be kept.

    Parameters
    ----------
    x : array_like
        A real 1-D record.
    fs : float
        Sampling frequency in Hz.
    memory_s : float, default 0.01
        The predictor's memory in seconds; at least 2 samples and less than a tenth of the
        record.

    Returns
    -------
    ndarray
        The prediction error, same length as ``x``; its first p samples, which have no
        past to be predicted from, are 0.

    Raises
    ------
    ValueError
        On a complex, non-finite, constant or too short ``x``, a non-positive ``fs``, or a
        memory outside the range above.

    Examples
    --------
    A mesh tone 30 dB over impulses a tenth of a second apart: the residual keeps the
    impulses, at their times, and loses the tone.

    >>> import numpy as np
    >>> fs = 10_000.0
    >>> t = np.arange(20_000) / fs
    >>> impulses = np.zeros_like(t)
    >>> impulses[500::1000] = 1.0
    >>> x = 30 * np.cos(2 * np.pi * 310 * t) + impulses
    >>> x = x + 1e-3 * np.random.default_rng(0).normal(size=t.size)
    >>> e = linear_prediction_residual(x, fs, memory_s=0.002)
    >>> largest = np.argsort(np.abs(e))[-40:]      # all at an impulse or the sample after
    >>> sorted({int(i) for i in largest % 1000})
    [500, 501]
    """
    arr = check_signal(x, -1)
    if arr.ndim != 1:
        raise ValueError(f"x must be a 1-D record, got an array of shape {arr.shape}")
    fs_ = check_fs(fs)
    order = round(float(memory_s) * fs_) if np.isfinite(memory_s) else -1
    if not 2 <= order < arr.size / 10:
        raise ValueError(
            f"memory_s must give at least 2 samples and less than a tenth of the record "
            f"({2 / fs_:g} s to {arr.size / 10 / fs_:g} s at fs = {fs_:g} Hz), got {memory_s!r}"
        )
    centred = arr - arr.mean()
    autocorrelation = _autocorrelation(centred, order)
    if autocorrelation[0] <= 0.0:
        raise ValueError("x is constant: there is nothing to predict")
    coefficients = solve_toeplitz(autocorrelation[:-1], autocorrelation[1:])
    residual = _fir_filtered(centred, np.concatenate(([1.0], -coefficients)))
    residual[:order] = 0.0  # no past to predict these from: their error is not a residual
    return residual


def _block_samples(order: int) -> int:
    """Samples a block of the predictor's sums spans: long against the order, so that the
    overlap each block carries is small, and bounded, so that its transforms' scratch is."""
    return max(1 << 16, 8 * order)


def _autocorrelation(centred: NDArray, order: int) -> NDArray:
    """Lags 0…``order`` of the record's biased autocorrelation, block by block by FFT: the
    direct sums cost the record's length times the order (minutes for a 10 ms predictor at
    1 MHz), a transform of the whole record padded by the order a whole-record scratch."""
    n, block = centred.size, _block_samples(order)
    lags = np.zeros(order + 1)
    for start in range(0, n, block):
        head = centred[start : start + block]
        tail = centred[start : start + head.size + order]
        if tail.size < head.size + order:  # the record ends: the lags past it are zero
            tail = np.pad(tail, (0, head.size + order - tail.size))
        lags += correlate(tail, head, mode="valid", method="fft")
    return lags / n


def _fir_filtered(centred: NDArray, taps: NDArray) -> NDArray:
    """``centred`` through the FIR filter ``taps`` (zero before the record), block by block
    by overlap-add: a direct filter costs the length times the taps."""
    n, order = centred.size, taps.size - 1
    block = _block_samples(order)
    out = np.empty(n)
    for start in range(0, n, block):
        stop = min(start + block, n)
        segment = centred[max(start - order, 0) : stop]
        if start < order:
            segment = np.concatenate((np.zeros(order - start), segment))
        out[start:stop] = oaconvolve(segment, taps, mode="valid")
    return out


def synchronous_residual(x: ArrayLike, fs: float, *, periods_s: tuple[float, ...]) -> NDArray:
    """The record less its synchronous average at each of ``periods_s`` in turn.

    For each period P the average over the record's M whole periods is taken as the
    band-limited periodic signal it is, the Fourier series at P's harmonics k/P below fs/2
    (its coefficients the record's transform at those frequencies over the M periods), and
    subtracted at the record's own sample times: P·fs need not be a whole number of samples.
    It is what resampling the record (band-limited) to a whole number of samples per
    period, averaging, subtracting and resampling back gives, without a resampled copy: the
    transforms run block by block (chirp z-transforms), so the scratch is a few blocks
    however long the record. What repeats exactly with period P (a stage's mesh vibration
    with its planet-pass modulation, on an order-tracked record) goes; what does not
    (impulses at another period, noise) stays, less 1/M of its power for M periods
    averaged. With several periods, one sweep leaves what each average took of the other
    periods' signals (about −30 dB for two periods over 3 s).

    Parameters
    ----------
    x : array_like
        A real 1-D record at constant speed (order tracked).
    fs : float
        Sampling frequency in Hz.
    periods_s : tuple of float
        The periods to remove, each positive and at most a quarter of the record
        (``MIN_SYNCHRONOUS_PERIODS`` whole periods).

    Returns
    -------
    ndarray
        The residual, same length as ``x``.

    Raises
    ------
    ValueError
        On a complex, non-finite or too short ``x``, a non-positive ``fs``, or a period
        outside the range above.

    Examples
    --------
    A signal repeating every 0.1037 s (207.4 samples) over impulses every 0.137 s: the
    residual loses the periodic part (its power falls by more than 30 dB) and keeps the
    impulses, at their samples.

    >>> import numpy as np
    >>> fs = 2_000.0
    >>> t = np.arange(8_000) / fs
    >>> phase = 2 * np.pi * t / 0.1037
    >>> periodic = np.cos(phase) + 0.5 * np.sin(3 * phase + 1) + 0.3 * np.cos(40 * phase)
    >>> at = (np.arange(29) * 0.137 * fs).astype(int)
    >>> impulses = np.zeros_like(t)
    >>> impulses[at] = 1.0
    >>> e = synchronous_residual(periodic + impulses, fs, periods_s=(0.1037,))
    >>> bool(np.mean((e - impulses) ** 2) < 1e-3 * np.mean(periodic**2))
    True
    >>> bool(np.array_equal(np.sort(np.argsort(np.abs(e))[-29:]), at))
    True
    """
    arr = check_signal(x, -1)
    if arr.ndim != 1:
        raise ValueError(f"x must be a 1-D record, got an array of shape {arr.shape}")
    fs_ = check_fs(fs)
    duration = arr.size / fs_
    samples_per_period = []
    for period in periods_s:
        p = float(period)
        if not (np.isfinite(p) and 0.0 < p <= duration / MIN_SYNCHRONOUS_PERIODS):
            raise ValueError(
                f"periods_s must be positive and at most a {MIN_SYNCHRONOUS_PERIODS}th of the "
                f"record ({duration / MIN_SYNCHRONOUS_PERIODS:g} s), got {period!r}"
            )
        samples_per_period.append(p * fs_)
    out = arr - arr.mean()
    for per_period in samples_per_period:
        _subtract_synchronous_average(out, per_period)
    return out


def _subtract_synchronous_average(out: NDArray, per_period: float) -> None:
    """Subtract from ``out``, in place, its average over its whole periods of ``per_period``
    samples (any real number), as the Fourier series at the period's harmonics below fs/2.

    The series' coefficients are the record's transform at k / per_period cycles a sample
    over the first M whole periods, c_k = (1/W) Σ_{n<W} x[n] exp(-2πi k n / per_period),
    W = round(M · per_period); the average at the record's own samples is
    c_0 + 2 Re Σ_k c_k exp(2πi k n / per_period). Both sums run block by block as chirp
    z-transforms (Bluestein's algorithm at a fast length of the block's own choosing), so
    the work is the record's length times a logarithm, and the scratch a few blocks."""
    n = out.size
    averaged = round((n // per_period) * per_period)
    harmonics = int(np.ceil(per_period / 2.0))  # k / per_period < 1/2: below fs/2
    fft_size = next_fast_len(max(_SYNCHRONOUS_FFT_SIZE, 3 * harmonics))
    block = fft_size - harmonics + 1
    orders = np.arange(harmonics)
    turn = np.exp(-2j * np.pi / per_period)

    def phase_at(start: int) -> NDArray:
        # exp(-2πi k start / per_period), its turns reduced before they multiply k
        return np.exp(-2j * np.pi * orders * ((start / per_period) % 1.0))

    analysis = CZT(block, harmonics, w=turn)
    coefficients = np.zeros(harmonics, dtype=complex)
    for start in range(0, averaged, block):
        segment = out[start : min(start + block, averaged)]
        if segment.size < block:
            segment = np.pad(segment, (0, block - segment.size))
        coefficients += analysis(segment) * phase_at(start)
    coefficients *= np.where(orders == 0, 1.0, 2.0) / averaged
    synthesis = CZT(harmonics, block, w=np.conj(turn))
    for start in range(0, n, block):
        stop = min(start + block, n)
        out[start:stop] -= synthesis(coefficients * np.conj(phase_at(start)))[: stop - start].real
