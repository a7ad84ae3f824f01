"""Fast kurtogram (Antoni 2007) by a 1/3-binary tree of quasi-analytic filters.

This module follows J. Antoni, "Fast computation of the kurtogram for the detection of
transient faults", *Mechanical Systems and Signal Processing* 21 (2007) 108–124, and the
layout of his reference MATLAB routine ``Fast_Kurtogram`` (filter-bank variant):

* **Filters.** A 17-tap (order 16) Hamming-window FIR low-pass with cut-off 0.4 (relative to
  Nyquist, i.e. ``fir1(16, .4)``) is modulated by ``exp(2πi·n/8)`` into the quasi-analytic
  low-pass ``h`` that keeps the band [0, fs/4] of the *positive* frequencies. The
  quasi-analytic high-pass is ``g[k] = h[15 - k]·(-1)^(k+1)`` (k = 0…15), i.e. ``h``
  time-reversed and shifted by fs/2, keeping [fs/4, fs/2]. For the ternary splits a 25-tap
  low-pass ``fir1(24, 0.4·2/3)`` is modulated to the centres fs/12, 3fs/12 and 5fs/12
  (filters ``h1``, ``h2``, ``h3``), splitting [0, fs/2] into three bands.
* **Tree.** Each node is filtered by ``h`` and ``g`` and decimated by 2 (samples 1, 3, 5…,
  0-based); the high-pass output is multiplied by ``(-1)^(n+1)`` to bring its band back to
  [0, fs'/2] so the children stay in natural frequency order. Each node at level *k*
  (k = 0…nlevel-2) is in addition split by ``h1, h2, h3`` and decimated by 3 (samples 2, 5,
  8…), giving the level ``k + log2(3)`` (displayed "k+1.6").
* **Kurtosis.** At every node the kurtosis of the complex envelope is computed after
  discarding the filter transient (the first 16 samples of ``h``/ternary outputs and 15 of
  ``g`` outputs, as in ``K_wpQ``); level 0 is the kurtosis of the real, mean-removed signal.
  Negative values are clipped to zero (``Kwav.*(Kwav>0)``).

The grid has ``2·nlevel`` rows for the levels 0, 1, 1.585, 2, 2.585, …, nlevel and
``3·2^nlevel`` columns; each band of a level occupies the columns covering its frequency range,
exactly as in ``K_wpQ``.

Implementation: every filter is a real window modulated at a multiple of π/12 rad/sample, so one
kernel (:func:`_filter_bank_kernel`) demodulates the input, applies the real windows as a
vectorised, blocked polyphase FIR and remodulates; the tree is walked depth first into
preallocated buffers. The outputs equal the direct ``lfilter`` to rounding (grid within 1e-12
of a straightforward implementation, see the tests) at about a third of the cost of a direct
complex multiply-accumulate per output (benchmarks/bench_kurtogram.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import firwin

from epicycle.signal.checks import check_duration, check_fs, check_outlier_multiple
from epicycle.signal.kurtogram_null import EDGE_BAND_BIAS

__all__ = ["Kurtogram", "fast_kurtogram", "kurtogram_band_signal", "spectral_kurtosis_value"]

KurtosisKind = Literal["classical", "robust"]

_LOG2_3 = float(np.log2(3.0))
_MIN_SAMPLES_EXPONENT = 7  # Antoni: nlevel <= log2(N) - 7, i.e. N >= 2**(nlevel + 7)


# Every filter of the tree is a real window modulated by a complex exponential whose frequency
# is a multiple of π/12 rad/sample, so all its phasors repeat every 24 samples.
_PHASOR_PERIOD = 24


@dataclass(frozen=True)
class _ModulatedFilter:
    """Complex FIR filter ``taps[k] = phase·window[k]·exp(iπ·harmonic·k/12)``, ``window`` real.

    ``flip_output`` multiplies the decimated output ``m`` by ``(-1)^(m+1)`` (Antoni's shift of
    the high-pass band back to [0, fs'/2]).
    """

    window: NDArray
    harmonic: int
    phase: complex = 1.0
    flip_output: bool = False

    @property
    def taps(self) -> NDArray:
        n = np.arange(self.window.size)
        return self.phase * self.window * np.exp(1j * np.pi * self.harmonic * n / 12.0)

    def demodulation(self, n: NDArray) -> NDArray:
        """``exp(-iπ·harmonic·n/12)``: input sample ``n`` times it, the filter becomes real."""
        return np.exp(-1j * np.pi * self.harmonic * (n % _PHASOR_PERIOD) / 12.0)

    def remodulation(self, factor: int) -> NDArray:
        """Phasor of decimated output ``m`` (indexed ``m % 24``) after the real filtering.

        Output ``m`` is the filter's output at input instant ``i = factor·m + factor - 1``:
        ``Σ_k taps[k]·x[i-k] = phase·exp(iπ·harmonic·i/12)·Σ_k window[k]·u[i-k]``, with the
        demodulated input ``u[n] = exp(-iπ·harmonic·n/12)·x[n]``.
        """
        m = np.arange(_PHASOR_PERIOD)
        instant = factor * m + factor - 1
        table = self.phase * np.exp(1j * np.pi * self.harmonic * instant / 12.0)
        return table * (-1.0) ** (m + 1) if self.flip_output else table


def _design_filters() -> tuple[_ModulatedFilter, ...]:
    """Antoni's quasi-analytic generating filters h, g (binary) and h1, h2, h3 (ternary)."""
    order = 16
    cutoff = 0.4  # relative to Nyquist, as MATLAB fir1
    window = firwin(order + 1, cutoff)
    h = _ModulatedFilter(window, harmonic=3)  # exp(2πi·n/8)
    # g[k] = h[15-k]·(-1)^(k+1) = window[15-k]·exp(iπ(15-k)/4)·exp(iπ(k+1))
    #      = exp(3πi/4)·window[15-k]·exp(3πi·k/4)
    g = _ModulatedFilter(
        window[order - 1 :: -1], harmonic=9, phase=np.exp(0.75j * np.pi), flip_output=True
    )
    window3 = firwin(3 * order // 2 + 1, 2.0 / 3.0 * cutoff)
    h1 = _ModulatedFilter(window3, harmonic=2)  # centred on fs/12
    h2 = _ModulatedFilter(window3, harmonic=6)  # 3fs/12: h1·exp(2πi·n/6)
    h3 = _ModulatedFilter(window3, harmonic=10)  # 5fs/12: h1·exp(2πi·n/3)
    return h, g, h1, h2, h3


_FILTERS = _design_filters()
_H, _G, _H1, _H2, _H3 = (f.taps for f in _FILTERS)
_LH = _H.size  # 17: transient discarded (minus one) for h and ternary outputs in the grid
_LG = _G.size  # 16
_LH1 = _H1.size  # 25: transient used by Antoni's band-extraction routine for ternary outputs


def spectral_kurtosis_value(c: ArrayLike, kurtosis: KurtosisKind = "classical") -> float:
    """Kurtosis of one (complex) band signal, as Antoni's ``kurt``.

    Parameters
    ----------
    c : array_like
        1-D real or complex signal.
    kurtosis : {"classical", "robust"}
        ``"classical"`` (his ``'kurt2'``): ``E|c-m|⁴ / (E|c-m|²)² - 2`` for a complex signal
        (``- 3`` for a real one), zero for a Gaussian signal. ``"robust"`` (his ``'kurt1'``):
        ``E|c-m|² / (E|c-m|)² - 1.27`` for a complex signal (``- 1.57`` for a real one), the
        normalised variance of the envelope modulus, using only 2nd-order statistics of the
        envelope; the constants are his rounded values of 4/π and π/2. ``m`` is the mean.

    Returns
    -------
    float
        The kurtosis; 0 for an all-zero or (numerically) zero-power signal, as in his code.
    """
    c = np.asarray(c)
    if kurtosis not in ("classical", "robust"):
        raise ValueError(f"kurtosis must be 'classical' or 'robust', got {kurtosis!r}")
    if c.size == 0:
        return 0.0
    is_complex = np.iscomplexobj(c)
    c = np.ascontiguousarray(c, dtype=np.complex128 if is_complex else np.float64).ravel()
    return _kurtosis_of(c, kurtosis)


def _kurtosis_of(c: NDArray, kurtosis: KurtosisKind, offset: float = 0.0) -> float:
    """:func:`spectral_kurtosis_value` of ``c - offset``, ``c`` a contiguous 1-D float64 or
    complex128 array (read in place, never copied)."""
    return _kurtosis_from(*_central_abs_moments(c, offset), np.iscomplexobj(c), kurtosis)


def _kurtosis_from(
    m1: float, m2: float, m4: float, is_complex: bool, kurtosis: KurtosisKind
) -> float:
    """The kurtosis of a signal whose central absolute moments are ``m1``, ``m2``, ``m4``."""
    if kurtosis == "classical":
        if m2 < np.finfo(float).eps:
            return 0.0
        return m4 / m2**2 - (2.0 if is_complex else 3.0)
    if m1 < np.finfo(float).eps:
        return 0.0
    return m2 / m1**2 - (1.27 if is_complex else 1.57)


# reassociation lets LLVM split the sums over several SIMD lanes (4x faster); NaN and inf
# keep their meaning
@numba.njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _central_abs_moments(c, offset=0.0):  # pragma: no cover - compiled
    """E|c-m|, E|c-m|², E|c-m|⁴ of ``c - offset`` with m its mean, in two passes without
    temporaries. ``c`` is real or complex (a real one is not copied into a complex one)."""
    n = c.size
    sum_re = sum_im = 0.0
    for j in range(n):
        v = c[j] - offset
        sum_re += v.real
        sum_im += v.imag
    mean_re, mean_im = sum_re / n, sum_im / n
    s1 = s2 = s4 = 0.0
    for j in range(n):
        v = c[j] - offset
        d_re = v.real - mean_re
        d_im = v.imag - mean_im
        p = d_re * d_re + d_im * d_im
        s1 += np.sqrt(p)
        s2 += p
        s4 += p * p
    return s1 / n, s2 / n, s4 / n


# Outputs computed together (two 2.3 kB accumulators, in L1). factor·_OUTPUT_BLOCK is a multiple
# of 24 for factor 2 and 3, so every block starts at the same phase of the demodulation.
_OUTPUT_BLOCK = 288
_TAP_GROUP = 4  # taps added per pass over the accumulators (windows zero-padded to a multiple)


@numba.njit(cache=True, nogil=True, fastmath={"contract"})
def _filter_bank_kernel(
    x, offset, windows, demod_re, demod_im, remod, factor, out
):  # pragma: no cover
    """``out[j]``: the outputs ``factor-1, 2·factor-1, …`` of ``x - offset`` causally filtered
    by filter j (the offset is taken off as the samples are read: no copy of ``x``).

    Shaped for speed rather than as the textbook ``Σ_k taps[k]·x[i-k]`` per output, whose
    single complex accumulator is a chain of dependent additions (latency-bound, not
    vectorised), and with no temporary as large as ``x``. Block by block of outputs:

    1. the input the block needs is split into ``factor`` polyphase planes, real and imaginary
       parts apart, zero before the first sample (the causal start): ``input[p, c]`` is sample
       ``factor·(first - lead + c) + p``, so the samples that one tap needs for consecutive
       outputs are consecutive in memory;
    2. for each filter, the planes are demodulated (unit stride), which turns the complex
       filter into its real ``window``: 2 multiply-adds per tap instead of 8 flops;
    3. tap group by tap group, every output of the block takes its terms: the innermost loop
       is a unit-stride ``acc += w0·plane0 + … + w3·plane3`` that LLVM vectorises (grouping
       taps divides the loads and stores of the accumulators by 4);
    4. each output is remodulated (and flipped) by its 24-periodic phasor.

    The result equals the direct sum to rounding (about 1e-15 relative).
    """
    n_filters, n_taps = windows.shape
    n_out = x.size // factor
    lead = (n_taps - 2 + factor) // factor  # zero columns the first outputs need
    input_re = np.empty((factor, _OUTPUT_BLOCK + lead))
    input_im = np.empty((factor, _OUTPUT_BLOCK + lead))
    plane_re = np.empty((factor, _OUTPUT_BLOCK + lead))
    plane_im = np.empty((factor, _OUTPUT_BLOCK + lead))
    acc_re = np.empty(_OUTPUT_BLOCK)
    acc_im = np.empty(_OUTPUT_BLOCK)
    for first in range(0, n_out, _OUTPUT_BLOCK):
        count = min(_OUTPUT_BLOCK, n_out - first)
        origin = factor * (first - lead)
        for p in range(factor):  # the block's input, split into planar polyphase planes
            before = max(0, -((origin + p) // factor))  # columns before the first sample
            input_re[p, :before] = 0.0
            input_im[p, :before] = 0.0
            for c in range(before, count + lead):
                v = x[origin + factor * c + p] - offset
                input_re[p, c] = v.real
                input_im[p, c] = v.imag
        for f in range(n_filters):
            for p in range(factor):  # demodulated: unit stride, vectorised
                table_re, table_im = demod_re[f, p], demod_im[f, p]
                row_re, row_im = plane_re[p], plane_im[p]
                in_re, in_im = input_re[p], input_im[p]
                for c in range(count + lead):
                    row_re[c] = in_re[c] * table_re[c] - in_im[c] * table_im[c]
                    row_im[c] = in_re[c] * table_im[c] + in_im[c] * table_re[c]
            acc_re[:] = 0.0
            acc_im[:] = 0.0
            for k in range(0, n_taps, _TAP_GROUP):
                # tap k reads x[factor·m + factor-1 - k] = plane[(factor-1-k) % factor,
                # m - first + (factor-1-k) // factor + lead]
                d0, d1, d2, d3 = factor - 1 - k, factor - 2 - k, factor - 3 - k, factor - 4 - k
                p0, p1, p2, p3 = d0 % factor, d1 % factor, d2 % factor, d3 % factor
                s0, s1 = d0 // factor + lead, d1 // factor + lead
                s2, s3 = d2 // factor + lead, d3 // factor + lead
                w0, w1, w2, w3 = windows[f, k : k + 4]
                r0, r1, r2, r3 = (
                    plane_re[p0, s0:],
                    plane_re[p1, s1:],
                    plane_re[p2, s2:],
                    plane_re[p3, s3:],
                )
                i0, i1, i2, i3 = (
                    plane_im[p0, s0:],
                    plane_im[p1, s1:],
                    plane_im[p2, s2:],
                    plane_im[p3, s3:],
                )
                for t in range(count):
                    acc_re[t] += w0 * r0[t] + w1 * r1[t] + w2 * r2[t] + w3 * r3[t]
                    acc_im[t] += w0 * i0[t] + w1 * i1[t] + w2 * i2[t] + w3 * i3[t]
            phasors = remod[f]
            for t in range(count):
                out[f, first + t] = complex(acc_re[t], acc_im[t]) * phasors[t % 24]


@dataclass(frozen=True)
class _FilterBank:
    """Filters applied together to one node, each output decimated by ``factor``."""

    factor: int
    windows: NDArray  # (n_filters, n_taps), zero-padded to a multiple of _TAP_GROUP taps
    demod_re: NDArray  # (n_filters, factor, _OUTPUT_BLOCK + lead): phasors of input[p, c]
    demod_im: NDArray
    remodulation: NDArray  # (n_filters, 24)

    @classmethod
    def of(cls, filters: tuple[_ModulatedFilter, ...], factor: int) -> _FilterBank:
        n_taps = -(-max(f.window.size for f in filters) // _TAP_GROUP) * _TAP_GROUP
        lead = (n_taps - 2 + factor) // factor
        windows = np.zeros((len(filters), n_taps))
        # input sample of plane[p, c] relative to the block's first one, modulo 24 (the same
        # for every block since factor·_OUTPUT_BLOCK is a multiple of 24)
        sample = factor * (np.arange(_OUTPUT_BLOCK + lead) - lead) + np.arange(factor)[:, None]
        demodulation = np.empty((len(filters), *sample.shape), dtype=complex)
        for row, filt in enumerate(filters):
            windows[row, : filt.window.size] = filt.window
            demodulation[row] = filt.demodulation(sample)
        remodulation = np.array([filt.remodulation(factor) for filt in filters])
        return cls(
            factor, windows, demodulation.real.copy(), demodulation.imag.copy(), remodulation
        )

    def __call__(self, x: NDArray, out: NDArray | None = None, offset: float = 0.0) -> NDArray:
        """Samples ``factor-1, 2·factor-1, …`` of ``lfilter(taps, 1, x - offset)`` for each
        filter.

        Row ``j`` is Antoni's decimated output of filter ``j`` (times ``(-1)^(m+1)`` for a
        ``flip_output`` filter), computed without the samples the decimation drops. A real
        ``x`` is read as such (the first level of the tree). ``out``, if given, is a
        C-contiguous complex array of shape ``(n_filters, x.size // factor)`` to write into.
        """
        x = np.ascontiguousarray(x, dtype=complex if np.iscomplexobj(x) else float)
        shape = (self.windows.shape[0], x.size // self.factor)
        if out is None:
            out = np.empty(shape, dtype=complex)
        if out.shape != shape or out.dtype != complex or not out.flags.c_contiguous:
            raise ValueError(f"out must be a C-contiguous complex array of shape {shape}")
        _filter_bank_kernel(
            x,
            float(offset),
            self.windows,
            self.demod_re,
            self.demod_im,
            self.remodulation,
            self.factor,
            out,
        )
        return out


_BINARY_BANK = _FilterBank.of(_FILTERS[:2], 2)
_TERNARY_BANK = _FilterBank.of(_FILTERS[2:], 3)
# The grid's tree applies its filters one at a time, so that each band needs a buffer of its
# own size only (see _kurtogram_grid).
_H_BANK, _G_BANK = (_FilterBank.of((f,), 2) for f in _FILTERS[:2])
_TERNARY_BANKS = tuple(_FilterBank.of((f,), 3) for f in _FILTERS[2:])


def _binary_split(x: NDArray) -> tuple[NDArray, NDArray]:
    """Two-band quasi-analytic filter bank with decimation by 2 (Antoni's ``DBFB``).

    The high-pass output comes back multiplied by ``(-1)^(m+1)``: its band is [0, fs'/2], in
    natural frequency order.
    """
    a, d = _BINARY_BANK(x)
    return a, d


def _ternary_split(x: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Three-band quasi-analytic filter bank with decimation by 3 (Antoni's ``TBFB``)."""
    low, middle, high = _TERNARY_BANK(x)
    return low, middle, high


def _row_levels(nlevel: int) -> NDArray:
    levels = [0.0]
    for k in range(1, nlevel + 1):
        levels.append(float(k))
        if k < nlevel:
            levels.append(k + _LOG2_3 - 1.0)
    return np.asarray(levels)


def _validate(x: ArrayLike, fs: float, nlevel: int, kurtosis: str) -> NDArray:
    if kurtosis not in ("classical", "robust"):
        raise ValueError(f"kurtosis must be 'classical' or 'robust', got {kurtosis!r}")
    if isinstance(nlevel, bool) or not isinstance(nlevel, int | np.integer):
        raise ValueError(f"nlevel must be an integer >= 1, got {nlevel!r}")
    if nlevel < 1:
        raise ValueError(f"nlevel must be an integer >= 1, got {nlevel}")
    fs = check_fs(fs)
    arr = np.asarray(x)
    if np.iscomplexobj(arr):
        raise ValueError("x must be a real signal")
    arr = np.asarray(arr, dtype=float)
    if arr.ndim == 2 and 1 in arr.shape:
        arr = arr.ravel()
    if arr.ndim != 1:
        raise ValueError(f"x must be a 1-D signal, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError("x is empty")
    if not np.all(np.isfinite(arr)):
        raise ValueError("x contains NaN or infinite values")
    if np.ptp(arr) == 0.0:
        raise ValueError("x is constant: its kurtogram is undefined")
    needed = 2 ** (int(nlevel) + _MIN_SAMPLES_EXPONENT)
    if arr.size < needed:
        max_level = int(np.floor(np.log2(arr.size))) - _MIN_SAMPLES_EXPONENT
        hint = f"use nlevel <= {max_level}" if max_level >= 1 else "use a longer signal"
        raise ValueError(
            f"nlevel={nlevel} needs at least 2**(nlevel+7) = {needed} samples, x has "
            f"{arr.size} ({hint})"
        )
    return np.ascontiguousarray(arr)


@dataclass(frozen=True)
class _Blanking:
    """Leave each band's sporadic transients out of its kurtosis: the stretches of its
    squared modulus above the level it reaches once every ``period_samples`` (of the
    record, ``samples`` long) that rise over ``outlier_multiple`` times it."""

    period_samples: float
    outlier_multiple: float
    samples: int


def _recurrent_kurtosis(
    c: NDArray, kurtosis: KurtosisKind, blanking: _Blanking | None, offset: float = 0.0
) -> float:
    """:func:`_kurtosis_of` ``c - offset``; with ``blanking`` (``c`` one band of the record),
    over the samples that :func:`~epicycle.signal.envelope.sporadic_kept` keeps of its
    squared modulus, read in place (no squared copy, no mask: a band of a long record is
    itself long)."""
    if blanking is None:
        return _kurtosis_of(c, kurtosis, offset)
    # the band's rate is the record's times its share of the record's samples, and the
    # period's length rounded as recurrent_peak_level does
    length = max(1, round(blanking.period_samples * c.size / blanking.samples))
    periods = c.size // length
    if periods < 3:
        return _kurtosis_of(c, kurtosis, offset)
    maxima = np.empty(periods)
    top = _period_peaks(c, offset, length, maxima)
    level = float(np.median(maxima))
    outlier = blanking.outlier_multiple * level
    if top <= outlier:
        return _kurtosis_of(c, kurtosis, offset)
    moments = _kept_central_abs_moments(c, offset, level, outlier)
    return _kurtosis_from(*moments, np.iscomplexobj(c), kurtosis)


@numba.njit(cache=True, nogil=True)
def _period_peaks(c, offset, length, maxima):  # pragma: no cover - compiled
    """Into ``maxima``: the largest |c-offset|² of each whole period of ``length`` samples;
    returns the largest of all of ``c``."""
    top = 0.0
    for j in range(c.size):
        v = c[j] - offset
        p = v.real * v.real + v.imag * v.imag
        period = j // length
        if period < maxima.size:
            if j % length == 0 or p > maxima[period]:
                maxima[period] = p
        if p > top:
            top = p
    return top


@numba.njit(cache=True, nogil=True)
def _kept_stretch_sums(c, offset, level, outlier, mean_re, mean_im, central):  # pragma: no cover
    """Sums over the samples of ``c - offset`` outside each stretch of |c-offset|² above
    ``level`` that rises over ``outlier``: (count, Σre, Σim, 0) or, ``central``, (count,
    Σ|d|, Σ|d|², Σ|d|⁴) of d = c - offset - mean. A stretch's sums are held until it
    ends, then added unless it rose over ``outlier``."""
    kept = np.zeros(4)  # count and the three sums
    held = np.zeros(4)  # the same of the stretch above the level being read
    peak = 0.0
    for j in range(c.size):
        v = c[j] - offset
        p = v.real * v.real + v.imag * v.imag
        if central:
            d_re, d_im = v.real - mean_re, v.imag - mean_im
            q = d_re * d_re + d_im * d_im
            s1, s2, s3 = np.sqrt(q), q, q * q
        else:
            s1, s2, s3 = v.real, v.imag, 0.0
        if p <= level:
            if peak <= outlier:  # the stretch that ends here (if any) did not rise over it
                kept += held
            held[:] = 0.0
            peak = 0.0
            kept[0] += 1.0
            kept[1] += s1
            kept[2] += s2
            kept[3] += s3
        else:
            peak = max(peak, p)
            held[0] += 1.0
            held[1] += s1
            held[2] += s2
            held[3] += s3
    if peak <= outlier:
        kept += held
    return kept


def _kept_central_abs_moments(
    c: NDArray, offset: float, level: float, outlier: float
) -> tuple[float, float, float]:
    """:func:`_central_abs_moments` of the samples of ``c - offset`` that
    :func:`~epicycle.signal.envelope.sporadic_kept` keeps at ``level`` and ``outlier``."""
    count, sum_re, sum_im, _ = _kept_stretch_sums(c, offset, level, outlier, 0.0, 0.0, False)
    mean_re, mean_im = sum_re / count, sum_im / count
    count, s1, s2, s4 = _kept_stretch_sums(c, offset, level, outlier, mean_re, mean_im, True)
    return s1 / count, s2 / count, s4 / count


def _kurtogram_grid(
    x: NDArray, nlevel: int, kurtosis: KurtosisKind, blanking: _Blanking | None = None
) -> NDArray:
    """The grid of ``x - x.mean()``, without a copy of ``x``: the mean is taken off as the
    first filters and the level-0 kurtosis read the samples."""
    ncols = 3 * 2**nlevel
    grid = np.zeros((2 * nlevel, ncols))
    mean = float(x.mean())
    grid[0, :] = _recurrent_kurtosis(x, kurtosis, blanking, mean)
    # Depth first, one child at a time: below the first levels a node and its children stay
    # in cache, and the tree holds one buffer per depth (for the child being split, half its
    # parent) plus one for the ternary band being measured, about 1.33 complex values per
    # sample of x in all; a fresh array per node would cost more in page faults than the
    # filtering.
    tree = _Tree(
        grid,
        nlevel,
        kurtosis,
        [np.empty(x.size >> (k + 1), dtype=complex) for k in range(nlevel)],
        np.empty(x.size // 3, dtype=complex),
        blanking,
    )
    tree.split(x, 0, 0, mean)
    return np.where(grid > 0, grid, 0.0)


@dataclass(frozen=True)
class _Tree:
    """The 1/3-binary tree of one kurtogram: where its bands' kurtoses go, and its buffers."""

    grid: NDArray
    nlevel: int
    kurtosis: KurtosisKind
    children: list[NDArray]  # one per depth: the child of a node at that depth being split
    ternary: NDArray  # the ternary band being measured
    blanking: _Blanking | None = None

    def put(self, row: int, band: int, n_bands: int, band_signal: NDArray, transient: int) -> None:
        width = self.grid.shape[1] // n_bands
        self.grid[row, band * width : (band + 1) * width] = _recurrent_kurtosis(
            band_signal[transient - 1 :], self.kurtosis, self.blanking
        )

    def split(self, node: NDArray, k: int, index: int, offset: float = 0.0) -> None:
        """Bands of ``node - offset``, number ``index`` of binary level ``k``, and of its
        descendants."""
        if k <= self.nlevel - 2:  # ternary split -> level k + log2(3) (row 2k+2)
            length = node.size // 3
            band = self.ternary[:length]
            for j, bank in enumerate(_TERNARY_BANKS):
                bank(node, out=band.reshape(1, length), offset=offset)
                self.put(2 * k + 2, 3 * index + j, 3 * 2**k, band, _LH)
        half = node.size // 2  # binary split -> level k+1 (row 2k+1)
        child = self.children[k][:half]
        for j, (bank, transient) in enumerate(((_H_BANK, _LH), (_G_BANK, _LG))):
            bank(node, out=child.reshape(1, half), offset=offset)
            self.put(2 * k + 1, 2 * index + j, 2 ** (k + 1), child, transient)
            if k + 1 < self.nlevel:
                self.split(child, k + 1, 2 * index + j)


def _level_to_row(level: float, nlevel: int) -> int:
    """Row of the grid for ``level`` (exact or displayed, e.g. 2.6 for 2 + log2(3) - 1)."""
    levels = _row_levels(nlevel)
    row = int(np.argmin(np.abs(levels - level)))
    if abs(levels[row] - level) > 0.05:
        raise ValueError(f"level {level} is not one of the kurtogram levels {np.round(levels, 1)}")
    return row


def _level_bands(level: float) -> int:
    return round(2.0**level)


def kurtogram_band_signal(x: ArrayLike, level: float, band_index: int) -> NDArray:
    """Complex envelope of one band of the 1/3-binary tree (Antoni's ``K_wpQ_filt``).

    Parameters
    ----------
    x : array_like
        1-D real signal; its mean is removed first (as in ``Fast_Kurtogram``).
    level : float
        Tree level: an integer ``k >= 0`` or ``k + log2(3) - 1`` (``k >= 1``; ``k + 0.6``
        is accepted).
    band_index : int
        Band number ``i`` at that level, from 0 (lowest frequency) to ``2**level - 1``; the band
        is centred at ``(i + 1/2)·fs·2**-(level+1)``.

    Returns
    -------
    ndarray
        The decimated band signal, sampled at ``fs·2**-level``, with the filter transient
        removed. Level 0 returns the (real) mean-removed signal itself, as Antoni's code does.
        Only the modulus (envelope) is meaningful for a physical interpretation: the ternary
        middle band is left frequency-shifted by the decimation, as in the reference code.
    """
    arr = np.asarray(x, dtype=float).ravel()
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise ValueError("x must be a non-empty finite signal")
    arr = arr - arr.mean()
    whole = round(level)
    if abs(level - whole) < 1e-9:
        exact, ternary = float(whole), False
    elif abs(level - (np.floor(level) + _LOG2_3 - 1.0)) < 0.05 and level > 1:
        exact, ternary = np.floor(level) + _LOG2_3 - 1.0, True
    else:
        raise ValueError(f"level must be an integer or k + log2(3) - 1, got {level}")
    nbands = _level_bands(exact)
    if not 0 <= band_index < nbands:
        raise ValueError(f"band_index must be in [0, {nbands - 1}] at level {level}")
    depth = int(np.floor(exact)) - 1 if ternary else int(exact)
    binary_index = band_index // 3 if ternary else band_index
    node = arr
    discard = 0
    for bit in range(depth - 1, -1, -1):  # most significant bit first: top of the tree
        a, d = _binary_split(node)
        if (binary_index >> bit) & 1:
            node, discard = d, _LG - 1
        else:
            node, discard = a, _LH - 1
    if ternary:
        node = _ternary_split(node)[band_index % 3]
        discard = _LH1 - 1
    return node[discard:]


@dataclass(frozen=True)
class Kurtogram:
    """Result of :func:`fast_kurtogram`.

    Attributes
    ----------
    grid : ndarray, shape (2·nlevel, 3·2**nlevel)
        Kurtosis of each band, laid out as Antoni's ``Kwav`` (negative values set to 0).
    levels : ndarray, shape (2·nlevel,)
        Level of each row: 0, 1, 1+log2(3)-1 ≈ 1.585, 2, 2.585, …, nlevel (exact values;
        ``np.round(levels, 1)`` gives the displayed 0, 1, 1.6, 2, 2.6, …).
    frequencies_hz : ndarray, shape (3·2**nlevel,)
        Centre frequency of each column over [0, fs/2].
    fs : float
        Sampling frequency (Hz).
    nlevel : int
        Number of decomposition levels.
    kurtosis : str
        ``"classical"`` or ``"robust"``.
    level : float
        Level of the maximum (exact, e.g. 6.0 or 2.585).
    band_index : int
        Index of the selected band at that level (0 = lowest frequency).
    fc_hz, bw_hz : float
        Centre frequency and bandwidth of the selected band: ``bw = fs·2**-(level+1)``,
        ``fc = (band_index + 1/2)·bw``.
    kmax : float
        Maximum of the grid.
    recurrence_period_s : float or None
        The period each band's sporadic transients were left out at (``None``: none were;
        see :func:`fast_kurtogram`).
    """

    grid: NDArray = field(repr=False)
    levels: NDArray = field(repr=False)
    frequencies_hz: NDArray = field(repr=False)
    fs: float
    nlevel: int
    kurtosis: str
    level: float
    band_index: int
    fc_hz: float
    bw_hz: float
    kmax: float
    recurrence_period_s: float | None = None

    @property
    def row(self) -> int:
        """Row of the grid holding the maximum."""
        return _level_to_row(self.level, self.nlevel)

    @property
    def band_fs_hz(self) -> float:
        """Sampling rate of :meth:`band_signal` (``fs·2**-level = 2·bw``)."""
        return 2.0 * self.bw_hz

    def significance(self, n_samples: int) -> NDArray:
        """Each band's kurtosis less what Gaussian noise gives there, in standard deviations
        of its estimate for Gaussian noise (the grid's layout), for a record of
        ``n_samples``.

        A band at level k holds n = ``n_samples``/2^k samples of a complex signal, whose
        kurtosis for Gaussian noise has a standard deviation of 2/√n (Antoni 2006); level 0
        is the real record itself, √(24/N). A band clear of 0 Hz and fs/2 has a circular
        band signal, kurtosis 0 for Gaussian noise; the lowest and highest band of each
        level take in mirrored frequencies through their filter's skirt and have a positive
        kurtosis for it at any length (0.18 at level 1; ``kurtogram_null.EDGE_BAND_BIAS``,
        fitted on noise by ``benchmarks/fit_kurtogram_null.py``), which is taken off:
        without it, the maximum of a noise record's grid grows as √n in these units.

        >>> import numpy as np
        >>> for n in (2**15, 2**18):
        ...     kg = fast_kurtogram(np.random.default_rng(0).standard_normal(n), 1.0, nlevel=6)
        ...     print(n, bool(kg.kmax / (2 / np.sqrt(n / 2**kg.level)) > 10),
        ...           bool(kg.significance(n).max() < 6))
        32768 False True
        262144 True True
        """
        bias = np.zeros_like(self.grid)
        width = {row: self.grid.shape[1] // _level_bands(level)
                 for row, level in enumerate(self.levels)}  # fmt: skip
        for row, w in width.items():
            # rows deeper than the fit take the deepest fitted row of their kind (binary or
            # ternary): the bias changes little from level to level there
            fitted = row if row < len(EDGE_BAND_BIAS) else len(EDGE_BAND_BIAS) - 2 + row % 2
            low, high = EDGE_BAND_BIAS[fitted]
            bias[row, :w] = low
            bias[row, -w:] = high
        spread = 2.0 / np.sqrt(n_samples / 2.0**self.levels)
        spread[0] = np.sqrt(24.0 / n_samples)
        return (self.grid - bias) / spread[:, None]

    def band_signal(self, x: ArrayLike) -> NDArray:
        """Complex envelope of the selected band of ``x`` (the signal the kurtogram was built on).

        Returns the decimated complex band signal (sampled at :attr:`band_fs_hz`) of Antoni's
        ``Find_wav_kurt``/``K_wpQ_filt``; ``np.abs`` of it is the envelope. See
        :func:`kurtogram_band_signal`. For a binary level its kurtosis equals :attr:`kmax`;
        for a ternary level it differs slightly, because the band-extraction routine drops
        24 transient samples where the grid computation drops 16 (as in the reference).
        """
        return kurtogram_band_signal(x, self.level, self.band_index)


def fast_kurtogram(
    x: ArrayLike,
    fs: float,
    nlevel: int = 8,
    *,
    kurtosis: KurtosisKind = "classical",
    recurrence_period_s: float | None = None,
    outlier_multiple: float = 4.0,
) -> Kurtogram:
    """Fast kurtogram of a real signal (Antoni 2007, filter-bank version).

    Parameters
    ----------
    x : array_like
        1-D real signal (an ``(N, 1)`` or ``(1, N)`` column/row is accepted). Its mean is
        removed.
    fs : float
        Sampling frequency in Hz (> 0).
    nlevel : int, default 8
        Number of binary decomposition levels (>= 1). As in the reference code the signal must
        have at least ``2**(nlevel + 7)`` samples (``nlevel <= log2(N) - 7``).
    kurtosis : {"classical", "robust"}, default "classical"
        Kurtosis estimator of each band, see :func:`spectral_kurtosis_value`
        (``"classical"`` = Antoni's ``'kurt2'``, ``"robust"`` = ``'kurt1'``).
    recurrence_period_s : float, optional
        With it, each band's kurtosis is that of the band with its sporadic transients
        left out: the stretches of its squared envelope that rise over ``outlier_multiple``
        times the level reached once in every such period
        (:func:`~epicycle.signal.envelope.sporadic_kept`). A few large random impacts
        ringing their own resonance make its bands the most impulsive of a record whose
        fault's impulses, smaller but recurring, ring elsewhere; left out, they leave the
        bands as impulsive as what recurs makes them. A band with nothing that far above
        its recurrent level (none, in a stationary or periodic record) keeps its kurtosis.
    outlier_multiple : float, default 4.0
        How far over the recurrent level a transient is sporadic (at least 1).

    Returns
    -------
    Kurtogram
        The grid and the selected band (first maximum in column-major order, as MATLAB
        ``max_IJ``: lowest frequency column first, then the coarsest level).

    Raises
    ------
    ValueError
        If ``x`` is empty, not 1-D, constant or not finite, if ``fs`` is not positive and
        finite, if ``nlevel`` is not an integer >= 1 or needs more samples than ``x`` has, or
        if ``kurtosis`` is unknown.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> kg = fast_kurtogram(rng.standard_normal(2**13), fs=1000.0, nlevel=4)
    >>> kg.grid.shape
    (8, 48)
    """
    arr = _validate(x, fs, nlevel, kurtosis)
    fs = float(fs)
    nlevel = int(nlevel)
    blanking = None
    if recurrence_period_s is not None:
        period_s = check_duration(recurrence_period_s, "recurrence_period_s")
        blanking = _Blanking(period_s * fs, check_outlier_multiple(outlier_multiple), arr.size)
    grid = _kurtogram_grid(arr, nlevel, kurtosis, blanking)
    levels = _row_levels(nlevel)
    ncols = grid.shape[1]
    frequencies = fs * (np.arange(ncols) + 0.5) / (2 * ncols)
    flat = int(np.argmax(grid.ravel(order="F")))
    row, col = flat % grid.shape[0], flat // grid.shape[0]
    level = float(levels[row])
    nbands = _level_bands(level)
    band_index = col // (ncols // nbands)
    bw = fs * 2.0 ** (-level - 1.0)
    return Kurtogram(
        grid=grid,
        levels=levels,
        frequencies_hz=frequencies,
        fs=fs,
        nlevel=nlevel,
        kurtosis=kurtosis,
        level=level,
        band_index=band_index,
        fc_hz=(band_index + 0.5) * bw,
        bw_hz=bw,
        kmax=float(grid[row, col]),
        recurrence_period_s=recurrence_period_s,
    )
