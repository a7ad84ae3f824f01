"""Repeating pairs of close impulses: their period and the interval inside each pair.

A tooth damaged on both flanks strikes twice per planet revolution, a fixed interval
apart (Li et al. 2017): the envelope carries a train of impulse pairs. Measured signals
show pairs with one impulse missing, extra impulses from elsewhere, timing that scatters
by about a percent of the period (load sharing, slip, tolerances) and a speed that wanders
by a few percent. A slow ±2 % wander moves the impulses by several milliseconds over a
record, but the interval *inside* a pair by a fraction of one: the measurement therefore
compares the envelope only with itself a short lag later, never folds the whole record on
one period, and never thresholds single impulses before averaging:

1. the envelope is turned into an onset signal, the positive part of its smoothed time
   derivative (a ringing impulse rises within the band's inverse width and decays over
   its damping time; only the rise marks when it struck), mean removed;
2. the period is the one given (the fault line the envelope spectrum measured), or the
   fundamental whose first five harmonics carry the most power of the onset signal's
   spectrum within ``period_range_s``;
3. the record is cut into blocks of whole periods (at least two). In each block, the lag
   product o(t)·o(t + τ) for lags τ below half a period is projected on the period's first
   three harmonics, C_b(h, τ) = Σ_t o(t) o(t + τ) e^(−2πi h t/P): a pair struck every
   period makes a spike train at τ = interval, whose power the harmonics share, stationary
   parts (noise, mesh beats) cancel over whole periods, and the magnitudes |C_b| do not
   care where in its block (how far the wander moved it) the pair lies. The statistic is
   S(τ) = (Σ_b Σ_h |C_b(h, τ)|²)^½;
4. the same lags projected *between* the harmonics, at h + j/M for a block of M periods
   (where M strikes a period apart sum to zero), hold no pair but everything else (noise,
   a strong strike's products with the noise after it) as much as S does: they are the
   null, made from the record itself. The interval's peak must stand ``PEAK_SIGNIFICANCE``
   robust standard deviations of the null over its median, or no pair is reported;
5. each block's peak near the strongest lag of S is that block's interval; their
   spread is the measured scatter (timing scatter, wander and noise together). The
   interval is the peak of S smoothed by a Gaussian of that spread (the kernel is
   as wide as the timing scatter, never a fixed two samples), and its uncertainty is the
   spread over the square root of the block count, widened by Student's t for the few
   blocks (checked for coverage in ``tests/signal/test_impulses.py``).

Everything is done ``CHUNK_SAMPLES`` at a time: beyond the float32 onset signal, the
search's memory does not grow with the record (an hour at 5120 Hz fits in a few hundred MB).

A strike is not one instant: a missing tooth changes its mesh both when it would come
into contact and when it would leave it, a contact duration later, and the mesh rings at
its own period meanwhile. Lags shorter than ``min_interval_s`` (the caller's contact
duration) are parts of one strike and are never taken for the interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.ndimage
import scipy.signal
import scipy.stats
from numpy.lib.stride_tricks import sliding_window_view
from numpy.typing import ArrayLike, NDArray

from epicycle.signal.checks import check_duration, check_samples

__all__ = ["ImpulsePairs", "find_impulse_pairs", "impulse_times"]

#: Fault harmonics summed to find the period from the onset spectrum.
PERIOD_HARMONICS = 5
#: Periods of lag over which the period found in the spectrum is refined.
REFINE_CYCLES = 4
#: The refinement looks this fraction of a period either side of the spectrum's estimate.
REFINE_REACH = 0.03
#: Most blocks the record is cut into (more, shorter blocks only add noise to each).
MAX_BLOCKS = 8
#: Fewest blocks a spread can be measured from.
MIN_BLOCKS = 3
#: Fewest periods in a block: between the harmonics of one period there is no null.
MIN_PERIODS_PER_BLOCK = 2
#: Harmonics of the period on which the lag products are projected (a pair's products
#: repeat as sharply as its strikes; three keep their power under a 1 % timing scatter).
PROJECTION_HARMONICS = 3
#: Samples of the onset signal handled at once: the search's memory beyond its float32
#: onset signal does not grow with the record.
CHUNK_SAMPLES = 1 << 17
#: The lag products' transforms are a power of two at least this many times the lags
#: searched, and at least ``MIN_LAG_TRANSFORM`` samples (see ``_lag_projections``).
LAG_TRANSFORM_SPAN = 8
MIN_LAG_TRANSFORM = 1024
#: Longest segment whose spectrum finds the period; a longer record averages segments' spectra.
SPECTRUM_SEGMENT_SAMPLES = 1 << 20
#: Each block's interval is looked for within this fraction of the period of the
#: whole record's peak: three standard deviations of a 1 % timing scatter of both impulses.
BLOCK_SEARCH_FRACTION = 0.045
#: The interval's peak must stand this many robust standard deviations (1.4826 MAD) of the
#: null (the lags between the harmonics) over its median: on 400 envelopes of band-passed
#: noise the largest lag reached it in 1 (``benchmarks/bench_impulse_pairs.py false``).
PEAK_SIGNIFICANCE = 5.5
#: Smoothing of the envelope before its derivative is taken (s), at least two samples.
ONSET_SMOOTHING_S = 2e-4
#: The 1σ quantile of the normal distribution: a stated 1σ interval holds the truth this often.
_ONE_SIGMA = 0.5 + 0.5 * math.erf(1.0 / math.sqrt(2.0))


@dataclass(frozen=True)
class ImpulsePairs:
    """Period of the impulse pairs and the interval between the two impulses of a pair.

    Attributes
    ----------
    period_s, period_std_s
        Repetition period and its standard uncertainty.
    interval_s, interval_std_s
        Time from the first impulse of a pair to the second (the shorter of the two gaps
        in a period) and its standard uncertainty.
    first_phase_s
        Time of the first impulse of a pair within the period, from the record's start.
    scatter_s
        Spread (standard deviation) of the interval from block to block: timing scatter,
        speed wander and noise together; also the width of the smoothing kernel.
    blocks
        Number of blocks (of whole periods) the interval was measured in.
    significance
        Height of the interval's peak over the other lags of the search, in robust
        standard deviations.
    times_s, heights
        The envelope's most prominent peaks (:func:`impulse_times`), for display: the
        measurement does not use them.
    """

    period_s: float
    period_std_s: float
    interval_s: float
    interval_std_s: float
    first_phase_s: float
    scatter_s: float
    blocks: int
    significance: float
    times_s: NDArray[np.float64]
    heights: NDArray[np.float64]

    @property
    def complement_s(self) -> float:
        """The other gap: from the second impulse of a pair to the first of the next."""
        return self.period_s - self.interval_s


def impulse_times(
    envelope: ArrayLike, fs: float, *, threshold: float = 6.0, min_separation_s: float = 0.004
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Times (s) and heights of the impulses in an envelope.

    An impulse is a peak higher than median + ``threshold`` × MAD of the envelope (a
    robust floor that the impulses themselves hardly move), at least
    ``min_separation_s`` from a higher one.

    >>> import numpy as np
    >>> env = np.full(1000, 0.1) + 0.01 * np.random.default_rng(0).random(1000)
    >>> env[[200, 700]] = 5.0
    >>> impulse_times(env, 1000.0)[0]
    array([0.2, 0.7])
    """
    env, fs = check_samples(envelope, fs)
    work = env.astype(np.float32)  # scratch for the median and MAD, reordered in place
    median = _median_in_place(work)
    np.abs(np.subtract(work, np.float32(median), out=work), out=work)
    mad = _median_in_place(work) or float(np.std(env))
    del work
    distance = max(1, round(min_separation_s * fs))
    # a chunk at a time; the margin lets a higher peak just across a chunk's edge remove a
    # lower one within min_separation_s of it, as one pass over the record would
    margin = 4 * distance
    times, heights = [], []
    for c0, c1 in _chunks(0, env.size):
        a = max(0, c0 - margin)
        peaks, props = scipy.signal.find_peaks(
            env[a : min(env.size, c1 + margin)], height=median + threshold * mad, distance=distance
        )
        core = (peaks + a >= c0) & (peaks + a < c1)
        times.append(peaks[core] + a)
        heights.append(props["peak_heights"][core])
    return np.concatenate(times) / fs, np.concatenate(heights)


def _median_in_place(values: NDArray) -> float:
    """The median of ``values``, which it reorders (no copy of a long record is made)."""
    middle = values.size // 2
    if values.size % 2:
        values.partition(middle)
        return float(values[middle])
    values.partition((middle - 1, middle))
    return 0.5 * (float(values[middle - 1]) + float(values[middle]))


def _onsets(env: NDArray, fs: float) -> NDArray[np.float32]:
    """The positive part of the smoothed envelope's derivative, mean removed, as float32,
    computed ``CHUNK_SAMPLES`` at a time (each chunk with the smoothing kernel's reach of
    its neighbours: the same values as one pass over the record)."""
    sigma = max(2.0, ONSET_SMOOTHING_S * fs)
    reach = int(4.0 * sigma + 0.5)  # gaussian_filter1d's own truncation at 4σ
    onset = np.empty(env.size, dtype=np.float32)
    for c0 in range(0, env.size, CHUNK_SAMPLES):
        c1 = min(env.size, c0 + CHUNK_SAMPLES)
        a, b = max(0, c0 - reach), min(env.size, c1 + reach)
        rise = scipy.ndimage.gaussian_filter1d(env[a:b], sigma, order=1)
        onset[c0:c1] = np.maximum(rise[c0 - a : c1 - a], 0.0)
    onset -= np.float32(np.mean(onset, dtype=np.float64))
    return onset


def _chunks(start: int, stop: int):
    """``(c0, c1)`` pieces of at most ``CHUNK_SAMPLES`` covering ``start…stop``."""
    for c0 in range(start, stop, CHUNK_SAMPLES):
        yield c0, min(stop, c0 + CHUNK_SAMPLES)


def _tail(onset: NDArray, c0: int, c1: int, max_lag: int) -> NDArray[np.float64]:
    """``onset[c0 : c1 + max_lag]`` as float64, zero past the record's end."""
    tail = np.zeros(c1 - c0 + max_lag)
    piece = onset[c0 : min(onset.size, c1 + max_lag)]
    tail[: piece.size] = piece
    return tail


def _autocorrelation(onset: NDArray, max_lag: int) -> NDArray[np.float64]:
    """Σ_t o(t) o(t + τ) for τ = 0…``max_lag``, summed chunk by chunk."""
    sums: dict[int, NDArray[np.complex128]] = {}  # cross spectra per length, as below
    for c0, c1 in _chunks(0, onset.size):
        tail = _tail(onset, c0, c1, max_lag)
        size = scipy.fft.next_fast_len(tail.size, real=True)
        total = sums.setdefault(size, np.zeros(size // 2 + 1, dtype=complex))
        total += scipy.fft.rfft(tail, size) * scipy.fft.rfft(onset[c0:c1], size).conj()
    out = np.zeros(max_lag + 1)
    for size, total in sums.items():
        out += scipy.fft.irfft(total, size)[: max_lag + 1]
    return out


def _lag_transform_samples(max_lag: int) -> int:
    """Length of the short transforms the lag products are summed by: a power of two at
    least ``LAG_TRANSFORM_SPAN`` times the lags (so that the overlap each carries is at most
    1/``LAG_TRANSFORM_SPAN`` of it), and at least ``MIN_LAG_TRANSFORM``."""
    return max(MIN_LAG_TRANSFORM, 1 << math.ceil(math.log2(LAG_TRANSFORM_SPAN * (max_lag + 1))))


def _lag_projections(
    onset: NDArray, start: int, stop: int, max_lag: int, cycles_per_sample: NDArray
) -> NDArray[np.complex128]:
    """C(f, τ) = Σ_t o(t) o(t + τ) e^(−2πi f t) over ``start ≤ t < stop`` for every
    frequency f (cycles per sample; t counted from the record's start) and
    τ = 0…``max_lag``.

    The products are summed by short transforms of ``size`` samples (overlap-save), each
    of ``step = size − max_lag`` samples t and of the ``size`` samples o(t…) after them,
    those of ``CHUNK_SAMPLES`` samples at a time as the rows of one 2-D transform: short
    transforms cost fewer operations per sample than long ones and stay in cache. Their
    cross spectra are summed before the one inverse transform per frequency (the inverse
    transform is linear)."""
    size = _lag_transform_samples(max_lag)
    step = size - max_lag
    # e^(2πi f t) in a transform is e^(2πi f t0) times the same ramp for every transform
    ramps = np.exp(2j * np.pi * ((cycles_per_sample[:, None] * np.arange(step)) % 1.0))
    totals = np.zeros((cycles_per_sample.size, size), dtype=complex)
    group = max(1, CHUNK_SAMPLES // step) * step
    for g0 in range(start, stop, group):
        g1 = min(stop, g0 + group)
        firsts = np.arange(g0, g1, step)
        rows = firsts.size
        # the samples the group's transforms read, zero past the record's end
        span = np.zeros(rows * step + max_lag)
        piece = onset[g0 : min(onset.size, g0 + span.size)]
        span[: piece.size] = piece
        tails = np.zeros((rows, size))
        tails[:, : step + max_lag] = sliding_window_view(span, step + max_lag)[::step]
        spectra = scipy.fft.fft(tails, axis=1)
        span[g1 - g0 :] = 0.0  # the samples t stop at the block's end
        heads = span[: rows * step].reshape(rows, step)
        turned = np.zeros((rows, size), dtype=complex)
        for j, f in enumerate(cycles_per_sample):
            # Σ_t w(t) x(t + τ) = IFFT(X · conj(FFT(conj w))), w = o e^(−2πi f t); no wrap
            # into τ ≤ max_lag: w spans step samples, x step + max_lag of size
            np.multiply(heads, ramps[j], out=turned[:, :step])
            turned[:, step:] = 0.0
            turned = scipy.fft.fft(turned, axis=1, overwrite_x=True)
            np.conjugate(turned, out=turned)
            turned *= spectra
            # each transform's e^(2πi f t0), conjugated as its spectrum is (a product and a
            # sum, not a matrix product: BLAS threads would fight over a loaded machine)
            turned *= np.exp(-2j * np.pi * ((f * firsts) % 1.0))[:, None]
            totals[j] += turned.sum(axis=0)
    return scipy.fft.ifft(totals, axis=1, overwrite_x=True)[:, : max_lag + 1]


def _spectrum_power(onset: NDArray) -> tuple[NDArray[np.float64], int]:
    """The onset's power spectrum (Hann window, zero-padded 4×), averaged over segments of
    at most ``SPECTRUM_SEGMENT_SAMPLES``, and the padded length."""
    length = min(onset.size, SPECTRUM_SEGMENT_SAMPLES)
    count = onset.size // length
    window = np.hanning(length)
    power = np.zeros(2 * length + 1)
    for k in range(count):
        segment = onset[k * length : (k + 1) * length] * window
        power += np.abs(scipy.fft.rfft(segment, 4 * length)) ** 2
    return power / count, 4 * length


def _period_from_onsets(onset: NDArray, fs: float, low: float, high: float) -> tuple[float, float]:
    """The period in ``low…high``: first the fundamental whose harmonics hold the most onset
    power, then refined on the onsets' autocorrelation at one to ``REFINE_CYCLES`` periods
    (its peak near k periods, over k), and the spread of those estimates as its uncertainty
    (at least half a sample over the longest lag)."""
    n = onset.size
    power, pad = _spectrum_power(onset)
    step = fs / pad
    fundamentals = np.arange(1.0 / high, 1.0 / low, step)
    k = np.arange(1, PERIOD_HARMONICS + 1)
    index = np.minimum(np.rint(np.outer(fundamentals, k) / step).astype(np.int64), power.size - 1)
    period = 1.0 / float(fundamentals[np.argmax(power[index].sum(axis=1))])
    cycles = np.arange(1, max(1, min(REFINE_CYCLES, int(n / (period * fs)) - 2)) + 1)
    reach = max(2, int(REFINE_REACH * period * fs))
    correlation = _autocorrelation(onset, min(n - 1, round(cycles[-1] * period * fs) + reach + 1))
    estimates = []
    for c in cycles:
        centre = round(c * period * fs)
        lo, hi = max(1, centre - reach), min(correlation.size - 2, centre + reach)
        i = lo + int(np.argmax(correlation[lo : hi + 1]))
        estimates.append(_peak_position(correlation, i) / fs / c)
    refined = float(np.average(estimates, weights=cycles**2))
    spread = float(np.std(estimates, ddof=1) / math.sqrt(cycles.size)) if cycles.size > 1 else 0.0
    return refined, max(spread, 0.5 / fs / float(cycles[-1]))


def _block_projections(onset: NDArray, fs: float, period: float, max_lag: int):
    """In each block of whole periods (at least ``MIN_PERIODS_PER_BLOCK``), the power of the
    lag products' projections on the period's first ``PROJECTION_HARMONICS`` harmonics,
    Σ_h |C_b(h/P, τ)|², the same on as many frequencies between the harmonics, where a
    train at the period has no power (the null), and the complex C_b(1/P, τ) (for the
    phase of the first strike)."""
    samples = period * fs
    cycles = max(0, int((onset.size - max_lag - 1) // samples))
    per_block = max(MIN_PERIODS_PER_BLOCK, math.ceil(cycles / MAX_BLOCKS))
    count = cycles // per_block
    # between harmonics: the offset at which the block's per_block strikes sum to zero
    offset = (per_block // 2) / per_block
    harmonics = np.arange(1, PROJECTION_HARMONICS + 1, dtype=float)
    frequencies = np.concatenate([harmonics, harmonics + offset]) / samples
    power = np.empty((count, max_lag + 1))
    null = np.empty((count, max_lag + 1))
    first = np.empty((count, max_lag + 1), dtype=complex)
    for b in range(count):
        start = round(b * per_block * samples)
        stop = round((b + 1) * per_block * samples)
        c = _lag_projections(onset, start, stop, max_lag, frequencies)
        magnitude = np.abs(c) ** 2
        power[b] = magnitude[: harmonics.size].sum(axis=0)
        null[b] = magnitude[harmonics.size :].sum(axis=0)
        first[b] = c[0]
    return power, null, first


def _peak_position(values: NDArray, i: int) -> float:
    """Sub-sample position of the peak at index ``i`` (parabola through three points)."""
    if 0 < i < values.size - 1:
        a, b, c = values[i - 1], values[i], values[i + 1]
        denominator = a - 2.0 * b + c
        if denominator < 0:
            return i + 0.5 * (a - c) / denominator
    return float(i)


def find_impulse_pairs(
    envelope: ArrayLike,
    fs: float,
    *,
    period_range_s: tuple[float, float] | None = None,
    period_s: float | None = None,
    period_std_s: float = 0.0,
    min_interval_s: float | None = None,
) -> ImpulsePairs:
    """Find the repeating impulse pairs in an envelope (see the module docstring).

    Parameters
    ----------
    envelope
        Envelope of the (band-passed) signal, e.g. :func:`epicycle.signal.envelope`.
    fs
        Sampling frequency (Hz).
    period_range_s
        Range in which to look for the repetition period (s), e.g. around the planet
        periods of the gear set. Not needed when ``period_s`` is given.
    period_s, period_std_s
        The period, when the envelope spectrum has already measured it (the inverse of the
        fault line), and its standard uncertainty.
    min_interval_s
        Shortest interval that two distinct strikes can have (s): lags up to this are one
        strike. Lags within the onset signal's own (zero-lag) lobe are one strike in any
        case (the default).

    Raises
    ------
    ValueError
        For bad input, a record shorter than three periods or of fewer than three blocks,
        or no interval standing out of the lags between ``min_interval_s`` and half the
        period.

    Examples
    --------
    Decaying bursts in pairs 35 ms apart every 125 ms, each burst 1 % of the period late
    or early at random:

    >>> import numpy as np
    >>> fs, rng = 5120.0, np.random.default_rng(1)
    >>> env = 0.05 * np.abs(rng.normal(size=int(4 * fs)))
    >>> for start in np.arange(0.01, 3.9, 0.125):
    ...     for when in (start, start + 0.035):
    ...         i = int((when + rng.normal(0, 0.00125)) * fs)
    ...         env[i : i + 40] += np.exp(-np.arange(40) / 6.0)
    >>> pairs = find_impulse_pairs(env, fs, period_range_s=(0.1, 0.15))
    >>> round(pairs.period_s, 3), bool(abs(pairs.interval_s - 0.035) < 3 * pairs.interval_std_s)
    (0.125, True)
    """
    env, fs = check_samples(envelope, fs)
    duration = env.size / fs
    if period_s is None:
        if period_range_s is None:
            raise ValueError("give period_range_s (where to look) or period_s (the period)")
        low, high = (float(v) for v in period_range_s)
        if not (0 < low < high):
            raise ValueError(
                f"period_range_s must be (low, high) with 0 < low < high, got {period_range_s}"
            )
    else:
        low = high = check_duration(period_s, "period_s")
    if min_interval_s is not None and not (0 <= float(min_interval_s) < low / 2):
        raise ValueError(
            f"min_interval_s must be >= 0 and below half the shortest period ({low / 2:.4g} s),"
            f" got {min_interval_s!r}"
        )
    if duration < 3 * high:
        raise ValueError(
            f"a record of {duration:.3f} s is too short to find a period up to {high:.4f} s: "
            f"it needs at least {3 * high:.3f} s (three periods)"
        )
    onset = _onsets(env, fs)
    if not onset.any():
        raise ValueError("the envelope never rises: no impulses to measure")
    if period_s is None:
        period, period_std = _period_from_onsets(onset, fs, low, high)
    else:
        period, period_std = float(period_s), float(period_std_s)

    max_lag = int(period * fs / 2)
    power, null, projections = _block_projections(onset, fs, period, max_lag)
    del onset  # impulse_times (below) needs a scratch copy of its own
    count = power.shape[0]
    if count < MIN_BLOCKS:
        raise ValueError(
            f"the record holds {count} block(s) of {MIN_PERIODS_PER_BLOCK} or more whole "
            f"periods of {1e3 * period:.2f} ms before the last half period; the interval's "
            f"spread needs {MIN_BLOCKS}"
        )
    magnitudes = np.sqrt(power)
    summed = np.sqrt(power.sum(axis=0))
    # the zero-lag lobe: one strike's own onset, as long as the lags stay above half its top
    lobe = int(np.argmax(summed < 0.5 * summed[0])) if np.any(summed < 0.5 * summed[0]) else 0
    # a lag inside that lobe is never a second strike, whatever the caller's shortest
    given = 0 if min_interval_s is None else math.ceil(float(min_interval_s) * fs)
    shortest = max(given, 2 * lobe, 1)
    if shortest >= max_lag - 2:
        raise ValueError(
            f"no lags between one strike ({1e3 * shortest / fs:.2f} ms) and half the period "
            f"({1e3 * max_lag / fs:.2f} ms): no pair is visible"
        )
    searched = summed[shortest:]
    first_peak = shortest + int(np.argmax(searched))

    # each block's interval near the record's peak; their spread sizes the kernel
    reach = max(3, int(BLOCK_SEARCH_FRACTION * period * fs))
    lo, hi = max(shortest, first_peak - reach), min(max_lag, first_peak + reach)
    per_block = np.array(
        [lo + _peak_position(m[lo : hi + 1], int(np.argmax(m[lo : hi + 1]))) for m in magnitudes]
    )
    spread = float(np.std(per_block, ddof=1))
    kernel = max(spread, 1.0)
    smooth = scipy.ndimage.gaussian_filter1d(summed, kernel)
    window = smooth[lo : hi + 1]
    peak = lo + int(np.argmax(window))
    at = _peak_position(smooth, peak)

    # the null: the same lags projected between the harmonics, where pairs at the period
    # leave nothing and the rest (noise, a strike's products with noise) as much as on them
    rest = np.sqrt(null.sum(axis=0))[shortest:]
    floor = float(np.median(rest))
    mad = 1.4826 * float(np.median(np.abs(rest - floor))) or float(np.std(rest)) or 1.0
    significance = (float(summed[first_peak]) - floor) / mad
    if significance < PEAK_SIGNIFICANCE:
        raise ValueError(
            f"no interval stands out: the strongest lag ({1e3 * first_peak / fs:.2f} ms) is "
            f"{significance:.1f} robust σ over the same lags between the period's harmonics, "
            f"under {PEAK_SIGNIFICANCE:g}; "
            "no pair is visible"
        )
    widen = float(scipy.stats.t.ppf(_ONE_SIGMA, count - 1))
    interval_std = widen * max(spread, 0.5) / fs / math.sqrt(count)
    # the first strike's phase in the cycle: the argument of C(τ) summed over blocks
    phase = float(-np.angle(projections[:, peak].sum()) / (2 * np.pi) * period) % period
    times, heights = impulse_times(env, fs)
    return ImpulsePairs(
        period_s=period,
        period_std_s=period_std,
        interval_s=at / fs,
        interval_std_s=interval_std,
        first_phase_s=phase,
        scatter_s=spread / fs,
        blocks=count,
        significance=significance,
        times_s=times,
        heights=heights,
    )
