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
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import firwin

from epicycle.signal.checks import check_fs

__all__ = ["Kurtogram", "fast_kurtogram", "kurtogram_band_signal", "spectral_kurtosis_value"]

KurtosisKind = Literal["classical", "robust"]

_LOG2_3 = float(np.log2(3.0))
_MIN_SAMPLES_EXPONENT = 7  # Antoni: nlevel <= log2(N) - 7, i.e. N >= 2**(nlevel + 7)


def _design_filters() -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
    """Antoni's quasi-analytic generating filters h, g (binary) and h1, h2, h3 (ternary)."""
    order = 16
    cutoff = 0.4  # relative to Nyquist, as MATLAB fir1
    n = np.arange(order + 1)
    h = firwin(order + 1, cutoff) * np.exp(2j * np.pi * n * 0.125)
    k = np.arange(order)
    g = h[order - 1 - k] * (-1.0) ** (k + 1)
    order3 = (3 * order) // 2
    n3 = np.arange(order3 + 1)
    h1 = firwin(order3 + 1, 2.0 / 3.0 * cutoff) * np.exp(2j * np.pi * n3 * 0.25 / 3.0)
    h2 = h1 * np.exp(2j * np.pi * n3 / 6.0)
    h3 = h1 * np.exp(2j * np.pi * n3 / 3.0)
    return h, g, h1, h2, h3


_H, _G, _H1, _H2, _H3 = _design_filters()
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
    m1, m2, m4 = _central_abs_moments(np.asarray(c, dtype=np.complex128).ravel())
    if kurtosis == "classical":
        if m2 < np.finfo(float).eps:
            return 0.0
        return m4 / m2**2 - (2.0 if is_complex else 3.0)
    if m1 < np.finfo(float).eps:
        return 0.0
    return m2 / m1**2 - (1.27 if is_complex else 1.57)


@numba.njit(cache=True, nogil=True)
def _central_abs_moments(c):  # pragma: no cover - compiled
    """E|c-m|, E|c-m|², E|c-m|⁴ with m the mean, in two passes without temporaries."""
    mean = c.mean()
    s1 = s2 = s4 = 0.0
    for v in c:
        d = v - mean
        p = d.real * d.real + d.imag * d.imag
        s1 += np.sqrt(p)
        s2 += p
        s4 += p * p
    n = c.size
    return s1 / n, s2 / n, s4 / n


@numba.njit(cache=True, nogil=True)
def _filter_decimate_kernel(taps, x, factor):  # pragma: no cover - compiled
    n_out = x.size // factor
    out = np.empty(n_out, dtype=np.complex128)
    n_taps = taps.size
    for m in range(n_out):
        i = factor * m + factor - 1
        acc = 0j
        for k in range(min(n_taps, i + 1)):
            acc += taps[k] * x[i - k]
        out[m] = acc
    return out


def _filter_decimate(taps: NDArray, x: NDArray, factor: int) -> NDArray:
    """Samples ``factor-1, 2·factor-1, …`` of the causal filtering of ``x`` by ``taps``.

    The same samples as ``lfilter(taps, 1, x)[factor-1::factor]`` (Antoni's decimation
    phase), computed without the samples the decimation drops.
    """
    return _filter_decimate_kernel(taps, np.asarray(x, dtype=np.complex128), factor)


def _binary_split(x: NDArray) -> tuple[NDArray, NDArray]:
    """Two-band quasi-analytic filter bank with decimation by 2 (Antoni's ``DBFB``)."""
    a = _filter_decimate(_H, x, 2)
    d = _filter_decimate(_G, x, 2)
    d = d * (-1.0) ** (np.arange(d.size) + 1)  # back to [0, fs'/2], natural order
    return a, d


def _ternary_split(x: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Three-band quasi-analytic filter bank with decimation by 3 (Antoni's ``TBFB``)."""
    return tuple(_filter_decimate(f, x, 3) for f in (_H1, _H2, _H3))  # type: ignore[return-value]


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
    return arr - arr.mean()


def _kurtogram_grid(x: NDArray, nlevel: int, kurtosis: KurtosisKind) -> NDArray:
    ncols = 3 * 2**nlevel
    grid = np.zeros((2 * nlevel, ncols))
    grid[0, :] = spectral_kurtosis_value(x, kurtosis)
    nodes: list[NDArray] = [x]  # nodes of the current binary level, in frequency order
    for k in range(nlevel):
        # ternary split of the level-k nodes -> level k + log2(3) (row 2k+2), k <= nlevel-2
        if k <= nlevel - 2:
            values = []
            for node in nodes:
                for band in _ternary_split(node):
                    values.append(spectral_kurtosis_value(band[_LH - 1 :], kurtosis))
            grid[2 * k + 2, :] = np.repeat(values, ncols // len(values))
        # binary split -> level k+1 (row 2k+1)
        children: list[NDArray] = []
        values = []
        for node in nodes:
            a, d = _binary_split(node)
            children.extend((a, d))
            values.append(spectral_kurtosis_value(a[_LH - 1 :], kurtosis))
            values.append(spectral_kurtosis_value(d[_LG - 1 :], kurtosis))
        grid[2 * k + 1, :] = np.repeat(values, ncols // len(values))
        nodes = children
    return np.where(grid > 0, grid, 0.0)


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

    @property
    def row(self) -> int:
        """Row of the grid holding the maximum."""
        return _level_to_row(self.level, self.nlevel)

    @property
    def band_fs_hz(self) -> float:
        """Sampling rate of :meth:`band_signal` (``fs·2**-level = 2·bw``)."""
        return 2.0 * self.bw_hz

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
    grid = _kurtogram_grid(arr, nlevel, kurtosis)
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
    )
