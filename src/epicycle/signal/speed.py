"""Shaft speed from the vibration itself, without a tacho (multi-order phase demodulation).

Gear-mesh lines are locked to the shaft angles: a line at order o of the reference shaft
is cos(2π o θ(t) + φ), θ the shaft angle in revolutions. Its phase, demodulated, gives
θ(t), hence the speed (Bonnardot, Randall & Guillet 2005, *MSSP* 19). One line is fragile
(noise, a neighbouring sideband); several orders, each weighted by how steady its phase is,
give one estimate that holds when some lines are weak (Leclère, André, Antoni & Fierro
2016, *MSSP* 81, "a multi-order probabilistic approach for IAS estimation"). The steps:

0. **The band the lines need.** The record is low-passed and decimated (float32) to a rate
   at which the highest candidate order, at the highest speed looked for, lies at 0.4 of
   it: nothing above the lines is carried through the rest.
1. **A first speed per frame, by continuity.** Short frames (default 0.5 s); in each, a
   score of every speed in ±``max_deviation`` of the nominal one: the candidate orders'
   powers (each over the frame's median level) summed with weights r/(1 + r), r the
   order's line-to-noise ratio along a first path (a matched detector: an order where no
   line stands adds nothing, a strong one counts most), as a z-score against noise alone.
   The path of speeds through the frames that maximizes the summed scores less a penalty
   on how fast the speed changes (a Viterbi search on a 0.1 % grid, refined in each frame
   on the fine grid) is the first estimate; a frame where the lines are lost follows its
   neighbours instead of the noise's highest peak. The path is re-centred on the nominal
   speed, the record's mean: a planetary stage's sideband lattice, shifted by one
   sideband, fits the lines as well as the true one (see :func:`frame_speeds`).
2. **Iterative phase demodulation in the angle domain.** The record is resampled at
   uniform θ (order tracking); in its order spectrum the strongest ``lines`` of the
   candidate orders (none closer than twice the demodulation band to another candidate)
   are each shifted to order 0 and low-passed to ±``bandwidth_hz`` (in orders: over the
   mean speed); the unwrapped phase of what remains, over 2π o, is the angle error of the
   current estimate, ε_o(θ). The errors are averaged with weights the inverse of each
   order's phase noise (what the phase does above a third of the band), and the angle is
   corrected, θ ← θ + ε. Each iteration starts from a sharper angle, so the lines it
   demodulates are narrower; one that does not sharpen the lines is undone. The record is
   demodulated in pieces of 30 s, each from the frames' angle, so that a phase slip in one
   does not drift the angle of the rest.

Whether the speed moves at all (:func:`speed_variation`) is judged on the frames that fix
their speed: those whose score at it stands above what frames of noise reach. Frames lost
in the noise scatter over the whole range searched, and are not taken for a moving speed.

The result is the angle and speed of the reference shaft through the record (sampled at the
decimated rate), and what each line contributed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.fft
import scipy.ndimage
import scipy.signal
import scipy.sparse
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from epicycle.signal.checks import check_samples
from epicycle.signal.tsa import _spline_at

__all__ = ["SpeedTrack", "SpeedVariation", "frame_speeds", "speed_variation", "track_speed"]

#: Speed uncertainty (fraction) assumed of the frame estimate, and how much each
#: demodulation pass divides it by: the highest order demodulated grows as it shrinks.
_FIRST_UNCERTAINTY = 0.003
_UNCERTAINTY_SHRINK = 3.0
#: Frames whose spectra are held in memory at once.
_FRAME_CHUNK = 32
#: Speeds tried per frame: the highest order's frequency steps by this fraction of a bin.
_GRID_FRACTION = 0.25
#: Phase noise is what the angle error does above this fraction of the demodulation band.
_NOISE_FRACTION = 1.0 / 3.0
#: The highest line lies at most at this fraction of the decimated sampling rate (the
#: decimating filter's pass band reaches past it).
_BAND_FRACTION = 0.4
#: The Viterbi search's grid (fraction of the speed), and the rms change of the speed per
#: second it expects (fraction): a 3 % wander at 0.1 Hz changes by up to 1.9 %/s.
_COARSE_STEP = 0.001
_RATE_PER_S = 0.02
#: A frame fixes its speed when its score there exceeds this (z against noise alone): on
#: three records of white noise (li2017's 34 clear orders at 700 r/min, 128 frames
#: each) the highest frame reached 5.4.
_SEEN_SCORE = 7.0
#: Noise power over its median, for exponentially distributed bin powers (1 / ln 2).
_NOISE_OVER_MEDIAN = 1.0 / math.log(2.0)
#: Samples resampled per block (the spline of the record is built block by block).
_RESAMPLE_BLOCK = 1 << 18
#: The demodulation's pieces (s) and what each reaches past its ends (s).
_PIECE_S = 30.0
_PIECE_MARGIN_S = 4.0


@dataclass(frozen=True)
class SpeedTrack:
    """The speed of the reference shaft through a record (see :func:`track_speed`).

    Attributes
    ----------
    speed_hz
        Speed (rev/s) at every sample of the decimated record, ``fs_hz`` apart: sample i
        at ``i / fs_hz`` s from the record's first sample.
    revolutions
        Shaft angle at the same samples, in revolutions from the first sample.
    orders, weights
        The orders demodulated and each one's share of the angle estimate.
    frame_speed_hz
        The first, per-frame estimate (rev/s) and ``frame_times_s`` their centres.
    fs_hz
        The rate of ``speed_hz`` and ``revolutions`` (the record's, decimated).
    """

    speed_hz: NDArray[np.float64]
    revolutions: NDArray[np.float64]
    orders: NDArray[np.float64]
    weights: NDArray[np.float64]
    frame_times_s: NDArray[np.float64]
    frame_speed_hz: NDArray[np.float64]

    fs_hz: float

    @property
    def mean_speed_hz(self) -> float:
        """Revolutions over the record's duration (rev/s)."""
        return float(self.revolutions[-1] * self.fs_hz / (self.revolutions.size - 1))

    @property
    def variation(self) -> float:
        """Peak-to-peak speed over the mean speed."""
        return float(np.ptp(self.speed_hz) / np.mean(self.speed_hz))

    def speed_at(self, times_s: ArrayLike) -> NDArray[np.float64]:
        """The speed (rev/s) at ``times_s`` (s from the record's first sample), linearly
        interpolated between the track's samples (held at either end)."""
        position = np.asarray(times_s, dtype=float) * self.fs_hz
        return _linear_at(self.speed_hz, position)


@dataclass(frozen=True)
class SpeedVariation:
    """Whether a record's speed moves (see :func:`speed_variation`).

    Attributes
    ----------
    frame_times_s, frame_speed_hz
        The consecutive frames examined (centres, s) and the path of speeds through them.
    frame_score
        Each frame's score at its speed, in robust standard deviations of its scores over
        all the speeds tried: how far the lines stand out there.
    seen
        The frames whose lines stand out of the noise (score above what frames of noise
        alone reach: they fix their speed).
    spread
        The 5th–95th percentile range of the seen frames' speeds over their mean (0 when
        fewer than three frames are seen).
    """

    frame_times_s: NDArray[np.float64]
    frame_speed_hz: NDArray[np.float64]
    frame_score: NDArray[np.float64]
    seen: NDArray[np.bool_]
    spread: float


def _linear_at(values, position):
    """``values`` (uniformly sampled) at fractional sample ``position``s."""
    position = np.clip(position, 0.0, values.size - 1.0)
    low = np.minimum(position.astype(np.int64), values.size - 2) if values.size > 1 else 0
    if values.size == 1:
        return np.full(position.shape, float(values[0]))
    share = position - low
    return values[low] * (1.0 - share) + values[low + 1] * share


def _decimated(x, fs, top_hz):
    """``x`` as float32, low-passed and decimated by the largest whole factor that keeps
    ``top_hz`` at most at ``_BAND_FRACTION`` of the new rate; and that rate."""
    factor = max(1, math.floor(_BAND_FRACTION * fs / top_hz))
    if factor == 1:
        return np.asarray(x, dtype=np.float32), fs
    return scipy.signal.resample_poly(np.asarray(x, dtype=np.float32), 1, factor), fs / factor


def _usable_orders(orders, fs, speed_hz, max_deviation, frame_s):
    """The ``orders`` below fs/2 at the highest speed looked for and clear of every other
    by two frame bins (closer ones would let a speed a few percent off line one order up
    with its neighbour)."""
    all_orders = np.unique(np.asarray(orders, dtype=float).ravel())
    apart = 2.0 / (frame_s * speed_hz)
    alone = np.array([np.sum(np.abs(all_orders - o) < apart) == 1 for o in all_orders])
    usable = all_orders[alone & (all_orders * speed_hz * (1 + max_deviation) < 0.5 * fs)]
    if usable.size == 0:
        raise ValueError(
            f"no order lies below fs/2 ({fs / 2:g} Hz) at {speed_hz:g} rev/s, clear of the "
            f"others by two frame bins ({2.0 / frame_s:g} Hz)"
        )
    return usable


def _frame_and_orders(orders, fs, speed_hz, max_deviation, frame_s, duration_s):
    """The frame length (s) and the usable orders at it: ``frame_s``, or longer (by steps of
    a quarter, to a third of the record) until some order stands clear of the others by two
    frame bins (at low speed the sidebands close in)."""
    while True:
        try:
            return frame_s, _usable_orders(orders, fs, speed_hz, max_deviation, frame_s)
        except ValueError:
            if 1.25 * frame_s > duration_s / 3:
                raise
            frame_s *= 1.25


class _FrameScores:
    """Each frame's score of every speed tried, for the frames starting at ``starts``
    (samples of ``y``, frames of ``frame`` samples)."""

    def __init__(self, y, fs, starts, frame, speed_hz, usable, max_deviation):
        self.y, self.starts, self.frame = y, starts, frame
        self.pad = 4 * frame
        step = fs / self.pad
        relative = _GRID_FRACTION * step / (usable.max() * speed_hz)
        # the fine grid, as fractions of the nominal speed, and the Viterbi's coarse cells
        self.fraction = np.arange(-max_deviation, max_deviation + relative / 2, relative)
        self.cell = np.floor((self.fraction + max_deviation) / _COARSE_STEP).astype(np.int64)
        self.cell_starts = np.flatnonzero(np.diff(self.cell, prepend=-1))
        where = np.outer(usable, speed_hz * (1 + self.fraction)) / step  # order × speed
        self.low = np.floor(where).astype(np.int64)
        self.share = where - self.low
        self.window = np.hanning(frame).astype(np.float32)

    def powers(self):
        """(frame slice, power spectra of those frames over each one's median level)."""
        for c in range(0, self.starts.size, _FRAME_CHUNK):
            chunk = self.y[self.starts[c : c + _FRAME_CHUNK, None] + np.arange(self.frame)]
            chunk = (chunk - chunk.mean(axis=1, keepdims=True)) * self.window
            power = np.abs(scipy.fft.rfft(chunk, self.pad, axis=1)) ** 2
            power /= np.median(power, axis=1, keepdims=True) + 1e-30
            yield slice(c, c + power.shape[0]), power[:, : self.low.max() + 2]

    def scores(self, weights):
        """Frames × speeds: the orders' levels (power at each order, interpolated between
        bins) weighted and summed, as a z-score against noise alone (a bin's power over
        the median is exponential, mean and deviation 1 / ln 2)."""
        orders, speeds = self.low.shape
        column = np.broadcast_to(np.arange(speeds), (orders, speeds))
        weight = weights[:, None]
        gather = scipy.sparse.csr_matrix(
            (
                np.concatenate(
                    [(weight * (1 - self.share)).ravel(), (weight * self.share).ravel()]
                ),
                (
                    np.concatenate([self.low.ravel(), self.low.ravel() + 1]),
                    np.concatenate([column.ravel(), column.ravel()]),
                ),
            ),
            shape=(self.low.max() + 2, speeds),
        )
        total = np.empty((self.starts.size, speeds))
        for part, power in self.powers():
            total[part] = (gather.T @ power.T).T
        total -= _NOISE_OVER_MEDIAN * weights.sum()
        return total / (_NOISE_OVER_MEDIAN * np.sqrt(np.sum(weights**2)))

    def line_to_noise(self, path):
        """Each order's mean line-to-noise power ratio along ``path`` (fine-grid indices)."""
        excess = np.zeros(self.low.shape[0])
        for part, power in self.powers():
            low, share = self.low[:, path[part]].T, self.share[:, path[part]].T
            rows = np.arange(power.shape[0])[:, None]
            excess += (power[rows, low] * (1 - share) + power[rows, low + 1] * share).sum(axis=0)
        mean = excess / max(1, self.starts.size)
        return np.maximum(mean / _NOISE_OVER_MEDIAN - 1.0, 0.0)

    def coarse(self, scores):
        """The scores max-pooled into the coarse cells."""
        return np.maximum.reduceat(scores, self.cell_starts, axis=1)

    def refined(self, scores, cells):
        """Fine-grid index in each frame: the best speed within its coarse cell ± one."""
        near = np.abs(self.cell[None, :] - cells[:, None]) <= 1
        return np.argmax(np.where(near, scores, -np.inf), axis=1)


def _viterbi(scores, sigma_cells):
    """The path of cells (one per frame) maximizing Σ scores − Σ (Δcell / σ)² / 2, and
    that maximum."""
    frames, cells = scores.shape
    d = np.arange(cells)
    penalty = (d[:, None] - d[None, :]) ** 2 / (2.0 * sigma_cells**2)  # to × from
    back = np.empty((frames, cells), dtype=np.int32)
    total = scores[0].copy()
    rows = np.arange(cells)
    for i in range(1, frames):
        candidates = total[None, :] - penalty
        back[i] = np.argmax(candidates, axis=1)
        total = candidates[rows, back[i]] + scores[i]
    path = np.empty(frames, dtype=np.int64)
    path[-1] = int(np.argmax(total))
    for i in range(frames - 1, 0, -1):
        path[i - 1] = back[i, path[i]]
    return path, float(total.max())


def _frame_path(y, fs, speed_hz, usable, max_deviation, frame_s):
    """``y`` cut into frames of ``frame_s``, their scores (weighted by each order's
    visibility) and the Viterbi path through them: (frame length, frame starts, scorer,
    fine-grid index of each frame's speed, its score there)."""
    frame, starts = _frames_of(y.size, fs, frame_s)
    if starts.size == 0:
        raise ValueError(f"the record is shorter than one frame ({frame_s:g} s)")
    scorer = _FrameScores(y, fs, starts, frame, speed_hz, usable, max_deviation)
    sigma = _RATE_PER_S * frame_s / _COARSE_STEP
    scores = scorer.scores(np.ones(usable.size))
    fine = scorer.refined(scores, _viterbi(scorer.coarse(scores), sigma)[0])
    # matched weights: an order counts by how far its line stands out of the noise along
    # the first path
    ratio = scorer.line_to_noise(fine)
    if np.any(ratio > 0):
        scores = scorer.scores(ratio / (1.0 + ratio))
        fine = scorer.refined(scores, _viterbi(scorer.coarse(scores), sigma)[0])
    return frame, starts, scorer, fine, scores[np.arange(fine.size), fine]


def _about_mean(speed_hz, fraction):
    """The frames' speeds (rev/s) from their departures ``fraction`` from ``speed_hz``,
    re-centred on it: ``speed_hz`` is the record's mean speed, and a path whose shape is
    right but whose level is a sideband off is put back (a planetary mesh is a whole number
    z_r of carrier orders, so at a speed 1/z_r higher every k·f_m + m·f_c lands on
    k·f_m + (m + k)·f_c: the shifted lattice scores as well as the true one)."""
    return speed_hz * (1 + fraction - fraction.mean())


def _frames_of(n, fs, frame_s):
    frame = max(16, round(frame_s * fs))
    return frame, np.arange(n // frame) * frame


def frame_speeds(
    x: ArrayLike,
    fs: float,
    *,
    speed_hz: float,
    orders: ArrayLike,
    max_deviation: float = 0.05,
    frame_s: float = 0.5,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Centre times (s) and speeds (rev/s) of the consecutive frames of ``x``: the path of
    speeds within ±``max_deviation`` of ``speed_hz`` that best fits the ``orders``' lines
    in every frame and changes smoothly from frame to frame (step 1 of the module
    docstring), re-centred on ``speed_hz``, the record's mean speed. Orders closer to
    another than two frame bins are left out.

    >>> import numpy as np
    >>> fs = 5120.0
    >>> t = np.arange(int(4 * fs)) / fs
    >>> speed = np.where(t < 2, 9.9, 10.1)  # a mean of 10 rev/s
    >>> angle = np.cumsum(speed) / fs
    >>> x = np.cos(2 * np.pi * 31 * angle) + np.cos(2 * np.pi * 62 * angle)
    >>> times, speeds = frame_speeds(x, fs, speed_hz=10.0, orders=[31, 62])
    >>> speeds.round(2).tolist()
    [9.9, 9.9, 9.9, 9.9, 10.1, 10.1, 10.1, 10.1]
    """
    arr, fs = check_samples(x, fs)
    frame_s, usable = _frame_and_orders(orders, fs, speed_hz, max_deviation, frame_s,
                                        arr.size / fs)  # fmt: skip
    y, fs_d = _decimated(arr, fs, usable.max() * speed_hz * (1 + max_deviation))
    frame, starts, scorer, fine, _ = _frame_path(y, fs_d, speed_hz, usable, max_deviation, frame_s)
    return (starts + 0.5 * frame) / fs_d, _about_mean(speed_hz, scorer.fraction[fine])


def speed_variation(
    x: ArrayLike,
    fs: float,
    *,
    speed_hz: float,
    orders: ArrayLike,
    max_deviation: float = 0.05,
    frame_s: float = 0.5,
    max_frames: int = 128,
) -> SpeedVariation:
    """Whether the speed of ``x`` moves: the frame path (:func:`frame_speeds`) through at
    most ``max_frames`` consecutive frames from the middle of the record, which of them fix
    their speed (their lines stand out of the noise), and how far those speeds range. A
    constant speed's frames agree; where the lines are lost in the noise no frame is seen,
    and nothing is claimed. Only those frames are decimated and scored: the test costs the
    same for a record of a minute and of an hour.

    >>> import numpy as np
    >>> fs = 5120.0
    >>> t = np.arange(int(30 * fs)) / fs
    >>> noise = np.random.default_rng(1).normal(0, 1, t.size)
    >>> steady = np.cos(2 * np.pi * 31 * 10 * t) + noise
    >>> angle = np.cumsum(10 * (1 + 0.02 * np.sin(2 * np.pi * 0.1 * t))) / fs
    >>> moving = np.cos(2 * np.pi * 31 * angle) + noise
    >>> [round(speed_variation(x, fs, speed_hz=10.0, orders=[31]).spread, 2)
    ...  for x in (steady, moving)]
    [0.0, 0.04]
    """
    arr, fs = check_samples(x, fs)
    frame_s, usable = _frame_and_orders(orders, fs, speed_hz, max_deviation, frame_s,
                                        arr.size / fs)  # fmt: skip
    top = usable.max() * speed_hz * (1 + max_deviation)
    factor = max(1, math.floor(_BAND_FRACTION * fs / top))
    span = max_frames * round(frame_s * fs / factor) * factor
    first = max(0, (arr.size - span) // 2)
    y, fs_d = _decimated(arr[first : first + span], fs, top)
    frame, starts, scorer, fine, score = _frame_path(
        y, fs_d, speed_hz, usable, max_deviation, frame_s
    )
    speeds = speed_hz * (1 + scorer.fraction[fine])
    seen = score > _SEEN_SCORE
    spread = 0.0
    if np.sum(seen) >= 3:
        spread = float(np.subtract(*np.percentile(speeds[seen], [95, 5])) / np.mean(speeds))
    return SpeedVariation(
        frame_times_s=(first + (starts + 0.5 * frame) * factor) / fs,
        frame_speed_hz=speeds,
        frame_score=score,
        seen=seen,
        spread=spread,
    )


def _resample(y, revolutions, samples_per_rev):
    """``y`` at uniform angle, ``samples_per_rev`` samples per revolution (float32),
    splined block by block so that no spline of the whole record is held."""
    count = math.floor(revolutions[-1] * samples_per_rev)
    out = np.empty(count, dtype=np.float32)
    for b in range(0, count, _RESAMPLE_BLOCK):
        angle = np.arange(b, min(count, b + _RESAMPLE_BLOCK)) / samples_per_rev
        # the fractional sample at which each angle is reached (the angle is linear
        # between samples at the track's rate)
        low = np.clip(np.searchsorted(revolutions, angle, side="right") - 1, 0,
                      revolutions.size - 2)  # fmt: skip
        position = low + (angle - revolutions[low]) / (revolutions[low + 1] - revolutions[low])
        out[b : b + angle.size] = _spline_at(y, position)
    return out


def _choose_lines(spectrum, resolution, reachable, orders, band, lines):
    """The strongest of the ``reachable`` orders with no other of ``orders`` within twice
    ``band``."""
    alone = [
        o
        for o in reachable
        if np.sum(np.abs(orders - o) < 2 * band) == 1 and o + band < resolution * spectrum.size
    ]
    height = [float(spectrum[round(o / resolution)]) for o in alone]
    order = np.argsort(height)[::-1][:lines]
    return np.asarray(alone)[order]


def _line_power(spectrum, resolution, orders):
    """Σ over ``orders`` of the highest power within two bins of each: how sharp the
    lines of an order spectrum are."""
    centre = np.round(orders / resolution).astype(np.int64)
    near = centre[:, None] + np.arange(-2, 3)
    near = near[np.all(near < spectrum.size, axis=1)]
    return float(np.sum(np.max(np.abs(spectrum[near]) ** 2, axis=1)))


def _angle_error(spectrum, resolution, order, band, revolutions):
    """ε_o(θ) on a coarse angle grid: the phase of the line at ``order``, band-limited to
    ±``band`` orders, over 2π·order; and its phase noise (variance above a third of the
    band)."""
    centre = round(order / resolution)
    half = max(2, math.ceil(band / resolution))
    size = 1 << math.ceil(math.log2(8 * half))
    baseband = np.zeros(size, dtype=complex)
    taper = np.hanning(2 * half + 3)[1:-1]
    baseband[: half + 1] = spectrum[centre : centre + half + 1] * taper[half:]
    baseband[-half:] = spectrum[centre - half : centre] * taper[:half]
    z = np.fft.ifft(baseband)
    coarse = np.arange(size) * revolutions / size
    # the bin centre is not the order: remove the known phase ramp between them
    phase = np.unwrap(np.angle(z)) - 2 * np.pi * (order - centre * resolution) * coarse
    error = (phase - phase.mean()) / (2 * np.pi * order)
    sigma = size / (2 * np.pi * _NOISE_FRACTION * 2 * half)
    smooth = scipy.ndimage.gaussian_filter1d(error, sigma, mode="nearest")
    noise = float(np.var(error - smooth)) + 1e-30
    return coarse, smooth, noise


def _demodulate(y, fs, revolutions, f0, candidates, max_deviation, bandwidth_hz, lines, iterations):
    """Step 2 of the module docstring on the record ``y`` from the angle ``revolutions``
    (at each sample): the corrected angle, the orders demodulated last and their weights."""
    samples_per_rev = math.ceil(fs / (f0 * (1 - max_deviation)))
    band = bandwidth_hz / f0
    chosen = np.empty(0)
    weights = np.empty(0)
    uncertainty = _FIRST_UNCERTAINTY
    accepted = None  # (line power, angle, orders, weights) of the last pass kept
    for step in range(iterations + 1):
        resampled = _resample(y, revolutions, samples_per_rev)
        # a length with small prime factors only (at most a few samples shorter): an FFT of
        # an arbitrary length of millions of samples costs seconds; only the positive
        # frequencies are read
        resampled = resampled[: scipy.fft.prev_fast_len(resampled.size, real=True)]
        spectrum = scipy.fft.rfft(resampled)
        resolution = samples_per_rev / resampled.size
        total = resampled.size / samples_per_rev
        del resampled
        # a pass must sharpen the lines: one that demodulated lines beyond its band (phase
        # slips) smears them, and is undone
        sharpness = _line_power(spectrum, resolution, candidates)
        if accepted is not None and sharpness < accepted[0]:
            _, revolutions, chosen, weights = accepted
            break
        if step == iterations:
            break
        accepted = (sharpness, revolutions.copy(), chosen, weights)
        # only lines whose frequency error, at the current speed uncertainty, stays within
        # the band can be demodulated: the low orders first, the higher ones as it shrinks
        reachable = candidates[candidates * f0 * uncertainty <= bandwidth_hz]
        if reachable.size == 0:
            reachable = candidates[:1]
        chosen = _choose_lines(np.abs(spectrum[:-1]), resolution,
                               reachable, candidates, band, lines)  # fmt: skip
        if chosen.size == 0:
            raise ValueError(
                "no candidate order lies clear of the others by twice the band "
                f"({bandwidth_hz:g} Hz): nothing to demodulate"
            )
        errors = [_angle_error(spectrum, resolution, o, band, total) for o in chosen]
        del spectrum
        inverse = np.array([1.0 / noise for _, _, noise in errors])
        weights = inverse / inverse.sum()
        coarse = errors[0][0]
        correction = sum(w * e for w, (_, e, _) in zip(weights, errors, strict=True))
        revolutions = revolutions + CubicSpline(coarse, correction)(revolutions)
        revolutions -= revolutions[0]
        uncertainty /= _UNCERTAINTY_SHRINK
    return revolutions, chosen, weights


def track_speed(
    x: ArrayLike,
    fs: float,
    *,
    speed_hz: float,
    orders: ArrayLike,
    max_deviation: float = 0.05,
    bandwidth_hz: float = 2.0,
    lines: int = 6,
    iterations: int = 4,
    frame_s: float = 0.5,
) -> SpeedTrack:
    """The reference shaft's speed through record ``x`` from its order lines (see the
    module docstring).

    Parameters
    ----------
    x, fs
        The record and its sampling frequency (Hz).
    speed_hz
        The nominal (mean) speed of the reference shaft (rev/s).
    orders
        Orders of the reference shaft at which lines may stand: mesh harmonics and their
        sidebands, from the gear set's kinematics.
    max_deviation
        Largest departure from ``speed_hz`` looked for, as a fraction.
    bandwidth_hz
        How fast the speed may change: each line is demodulated within ±this band (Hz at
        the nominal speed). Lines with another candidate order closer than twice the band
        are not demodulated; when no line stands so clear, the band is narrowed until one
        does.
    lines, iterations
        How many lines are demodulated, and how many times.
    frame_s
        Frame length of the first estimate (s).

    Returns
    -------
    SpeedTrack
        The speed and angle at the decimated rate (``SpeedTrack.speed_at`` gives the speed
        at any time).

    Raises
    ------
    ValueError
        On bad input, or when no candidate order lies clear of the others and below the
        Nyquist frequency.

    Examples
    --------
    Three mesh harmonics of a shaft whose speed wanders by ±2 % at 0.3 Hz:

    >>> import numpy as np
    >>> fs = 5120.0
    >>> t = np.arange(int(4 * fs)) / fs
    >>> speed = 10.0 * (1 + 0.02 * np.sin(2 * np.pi * 0.3 * t))
    >>> angle = np.cumsum(speed) / fs
    >>> x = sum(np.cos(2 * np.pi * k * 31 * angle) for k in (1, 2, 3))
    >>> x = x + np.random.default_rng(0).normal(0, 1, t.size)
    >>> track = track_speed(x, fs, speed_hz=10.0, orders=[31, 62, 93])
    >>> error = (track.speed_at(t) - speed)[5120:-5120]  # the ends' second left out
    >>> bool(np.sqrt(np.mean(error**2)) < 0.01)  # rev/s: 0.1 % of the speed
    True
    """
    arr, fs = check_samples(x, fs)
    f0 = float(speed_hz)
    if not (math.isfinite(f0) and f0 > 0):
        raise ValueError(f"speed_hz must be a positive speed in rev/s, got {speed_hz!r}")
    candidates = np.unique(np.asarray(orders, dtype=float).ravel())
    if candidates.size == 0 or np.any(candidates <= 0) or not np.all(np.isfinite(candidates)):
        raise ValueError(f"orders must be positive shaft orders, got {orders!r}")
    if not 0 < max_deviation < 0.5:
        raise ValueError(f"max_deviation must lie between 0 and 0.5, got {max_deviation!r}")
    if iterations < 1 or lines < 1:
        raise ValueError(f"lines and iterations must be >= 1, got {lines!r}, {iterations!r}")
    candidates = candidates[candidates * f0 * (1 + max_deviation) + bandwidth_hz < 0.45 * fs]
    if candidates.size == 0:
        raise ValueError(f"no order lies below 0.45 fs ({0.45 * fs:g} Hz) at {f0:g} rev/s")
    frame_s, usable = _frame_and_orders(candidates, fs, f0, max_deviation, frame_s, arr.size / fs)
    y, fs = _decimated(arr, fs, candidates.max() * f0 * (1 + max_deviation) + bandwidth_hz)
    frame, starts, scorer, fine, _ = _frame_path(y, fs, f0, usable, max_deviation, frame_s)
    frame_times = (starts + 0.5 * frame) / fs
    first = _about_mean(f0, scorer.fraction[fine])
    speed = np.interp(np.arange(y.size) / fs, frame_times, first)
    # at low speed the sidebands close in: the band is narrowed until the clearest line
    # stands alone in twice it (the speed is then followed more slowly)
    if candidates.size > 1:
        gaps = np.abs(candidates[:, None] - candidates[None, :]) + np.diag(
            np.full(candidates.size, np.inf)
        )
        bandwidth_hz = min(bandwidth_hz, 0.45 * float(np.max(np.min(gaps, axis=1))) * f0)
    # the demodulation runs on pieces of the record, each from the frames' angle, so that a
    # phase slip in one (a line lost in the noise for a moment) cannot drift the angle of
    # the rest; each piece's speed is kept away from its edges
    piece, margin = round(_PIECE_S * fs), round(_PIECE_MARGIN_S * fs)
    shares: dict[float, float] = {}
    pieces = range(0, y.size, piece) if y.size > piece + 2 * margin else range(1)
    for start in pieces:
        stop = y.size if len(pieces) == 1 else min(y.size, start + piece)
        low, high = max(0, start - margin), min(y.size, stop + margin)
        part = speed[low:high]
        revolutions = np.concatenate(([0.0], np.cumsum(0.5 * (part[1:] + part[:-1])) / fs))
        revolutions, chosen, weights = _demodulate(
            y[low:high], fs, revolutions, f0, candidates, max_deviation, bandwidth_hz, lines,
            iterations,
        )  # fmt: skip
        speed[start:stop] = np.gradient(revolutions, 1.0 / fs)[start - low : stop - low]
        for order, weight in zip(chosen, weights, strict=True):
            shares[float(order)] = shares.get(float(order), 0.0) + weight / len(pieces)
    revolutions = np.concatenate(([0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1])) / fs))
    orders_used = np.array(sorted(shares, key=shares.get, reverse=True))
    return SpeedTrack(
        speed_hz=speed,
        revolutions=revolutions,
        orders=orders_used,
        weights=np.array([shares[o] for o in orders_used]),
        frame_times_s=frame_times,
        frame_speed_hz=first,
        fs_hz=fs,
    )
