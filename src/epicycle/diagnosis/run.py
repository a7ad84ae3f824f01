"""The diagnosis of one record: checks, features, decision."""

from __future__ import annotations

import dataclasses
import itertools
import math
import numbers
from pathlib import Path

import numpy as np
import scipy.fft
import scipy.ndimage
from numpy.typing import ArrayLike

from epicycle.diagnosis.candidates import (
    candidates,
    harmonic_gaps_hz,
    healthy_envelope_lines_hz,
    resolving_duration_s,
)
from epicycle.diagnosis.decision import decide
from epicycle.diagnosis.features import (
    AMBIGUITY_BINS,
    COMB_HARMONICS,
    DETECTION_HARMONIC_SHARE,
    SIDEBAND_HARMONICS,
    SIDEBAND_ORDERS,
    SPEED_TOLERANCE,
    extract_features,
)
from epicycle.diagnosis.result import Diagnosis, Finding
from epicycle.errors import EpicycleError
from epicycle.signal._long_fft import RealSpectrum
from epicycle.signal.checks import SignalInputError, check_samples
from epicycle.signal.spectrum import amplitude_spectrum
from epicycle.signal.speed import speed_variation, track_speed
from epicycle.signal.tsa import order_track, tacho_pulse_times

__all__ = ["DiagnosisError", "diagnose", "required_duration_s", "shortest_duration_s"]

PAIR_PERIODS = 8
# The lowest fault frequency's line must stand clear of the envelope's mean at 0 Hz: its
# ±2-bin window lobe and the RESOLVING_BINS beyond it.
MIN_FAULT_PERIODS = 4
# Tacho-less speed tracking (signal/speed.py): the mesh harmonics and planet-pass sidebands
# demodulated; whether the speed moves at all, from consecutive frames of the record's
# middle (the speeds of those whose lines stand out of the noise must range, 5th-95th
# percentile over the mean, over more than the comb's search tolerance before the lines
# can be smeared past it); and how much more the mesh band's power must
# gather into lines once resampled at the tracked angle for the tracked record to be used
# (the smearing shown, not assumed: a wrong speed smears the lines further).
TRACKED_MESH_HARMONICS = 4
TRACKED_SIDEBANDS = 2
SMEAR_SPEED_RANGE = SPEED_TOLERANCE
SMEAR_LINE_GAIN = 1.5
SPEED_BLOCK_SAMPLES = 1 << 18
# The mesh-line checks (_check_stated_speed, _mesh_lines_absent): a line stands out when
# the spectrum's largest bin within one of it is this many times the median of the bins
# within MESH_FLOOR_BINS of it (a noise bin passes 4x with probability 2^-16:
# noise_exceedance); the speed stated is checked against the mesh harmonics within
# ±MESH_SPEED_SEARCH of it, and the lines are looked for within the tracker's reach.
MESH_LINE_SIGNIFICANCE = 4.0
MESH_FLOOR_BINS = 50
MESH_SPEED_SEARCH = 0.10
MESH_SPEED_REACH = 0.05
# A record longer than this is checked on the mean power spectrum of its segments of this
# length (Welch's, without overlap): 0.017 Hz bins, far finer than the speed tolerance at
# any mesh harmonic, and memory that does not grow with the record (one spectrum of an
# hour at 5120 Hz with the lattice's speed factors took 0.7 GB). The average only steadies
# the floor: a noise bin passes the line test less often than in one spectrum.
MESH_CHECK_SEGMENT_S = 60.0
# A healthy verdict on a record without the gear set's mesh lines: as likely as not.
MESH_ABSENT_HEALTHY_CONFIDENCE = 0.5


class DiagnosisError(EpicycleError, ValueError):
    """A record that cannot be diagnosed as asked; the message says why and what is needed."""


def _duration_needs(gearset) -> list[tuple[float, str, bool]]:
    """What each of the gear set's fault signatures needs of a record's length: (seconds,
    why, whether a shorter record is still diagnosed, with the two frequencies as one
    group).

    Two fault frequencies f_a ≠ f_b are resolved by a record of ``2 / |f_a − f_b|`` seconds
    (two frequency bins). When every candidate at the two frequencies works in one stage, a
    shorter record leaves them one group, which the verdict names with its stage and leaves
    the part open between (:func:`~epicycle.diagnosis.decision.decide`); across stages the
    stage itself would be lost, and the record is refused. The impulse pairs of a planet
    need ``PAIR_PERIODS`` planet periods. A candidate's comb needs enough of its harmonics
    (``DETECTION_HARMONIC_SHARE`` of them) clear of the lines the healthy set makes by
    itself: harmonic k, a gap g_k from the nearest such line, is clear of it in a record of
    ``AMBIGUITY_BINS / g_k`` seconds (the gaps are the kinematics', fixed at any speed
    error). A candidate whose harmonics all sit on healthy lines (a fixed ring's fault
    frequency is the planet pass) is not waited for: no length separates it, and without a
    baseline it is reported as hidden.
    """
    found = candidates(gearset)
    needs = []
    freqs = sorted({round(c.fault_hz, 9) for c in found})
    for a, b in itertools.pairwise(freqs):
        near = [c for c in found if min(abs(c.fault_hz - a), abs(c.fault_hz - b)) < 1e-9]
        one_stage = bool(set.intersection(*(set(c.stages) for c in near)))
        needs.append((resolving_duration_s(a, b),
                      f"to tell the fault frequencies {a:.3f} Hz and {b:.3f} Hz apart",
                      one_stage))  # fmt: skip
    top = (COMB_HARMONICS + 1) * max(c.fault_hz for c in found)
    healthy = np.asarray(healthy_envelope_lines_hz(gearset, top))
    clear = math.ceil(DETECTION_HARMONIC_SHARE * COMB_HARMONICS)
    for c in found:
        gap = np.sort(harmonic_gaps_hz(c.fault_hz, healthy, COMB_HARMONICS))[::-1][clear - 1]
        if gap <= 1e-9 * c.fault_hz:
            continue  # on healthy lines at any length
        needs.append((AMBIGUITY_BINS / gap,
                      f"for {clear} harmonics of {c.member}'s fault frequency "
                      f"({c.fault_hz:.3f} Hz) to stand clear of the healthy set's lines",
                      False))  # fmt: skip
    periods = [c.period_s for c in found if c.period_s]
    if periods:
        needs.append((PAIR_PERIODS * max(periods),
                      f"for {PAIR_PERIODS} planet periods of {max(periods):.4f} s (impulse "
                      "pairs)", False))  # fmt: skip
    return needs


def _longest(needs) -> tuple[float, str]:
    """The longest of ``needs`` (the first on a tie), and why."""
    need, why = 0.0, ""
    for t, words, _ in needs:
        if t > need:
            need, why = t, words
    return need, why


def required_duration_s(gearset) -> tuple[float, str]:
    """Shortest record that resolves every one of the gear set's fault signatures, and why
    (:func:`_duration_needs`: two frequency bins between any two fault frequencies, the
    planet periods of the impulse pairs, combs clear of the healthy set's lines). What
    ``simulate``, ``sweep`` and ``demo`` make; :func:`shortest_duration_s` is what
    :func:`diagnose` accepts."""
    return _longest(_duration_needs(gearset))


def shortest_duration_s(gearset) -> tuple[float, str]:
    """Shortest record :func:`diagnose` accepts, and why: what
    :func:`required_duration_s` asks, except that fault frequencies of one stage closer
    than the record resolves are diagnosed as one group (the verdict leaves the part open
    between them, and a finding says what length would tell them apart), and at least
    ``MIN_FAULT_PERIODS`` periods of the lowest fault frequency (never more than
    :func:`required_duration_s`).
    """
    needs = _duration_needs(gearset)
    lowest = min(c.fault_hz for c in candidates(gearset))
    floor = (MIN_FAULT_PERIODS / lowest,
             f"for {MIN_FAULT_PERIODS} periods of the lowest fault frequency ({lowest:.3f} Hz)",
             False)  # fmt: skip
    return min(_longest([n for n in [*needs, floor] if not n[2]]), _longest(needs))


def _check_sampling(x: np.ndarray, fs: float, gearset, *, label: str) -> None:
    mesh = max(s.mesh_frequency_hz for s in gearset.kinematics.all_stages.values())
    fault = max(c.fault_hz for c in candidates(gearset))
    top = max(SIDEBAND_HARMONICS) * mesh + max(SIDEBAND_ORDERS) * fault
    if fs <= 2 * top:
        raise DiagnosisError(
            f"{label}: fs = {fs:g} Hz is below twice the highest mesh harmonic examined "
            f"({max(SIDEBAND_HARMONICS)} × {mesh:g} Hz with its sidebands up to {top:g} Hz): "
            f"sample above {2 * top:g} Hz"
        )
    need, why = shortest_duration_s(gearset)
    have = x.size / fs
    # a record of exactly ``need`` seconds has round(need·fs) samples (as simulate makes it),
    # which can fall a fraction of a sample short of ``need``
    if x.size < round(need * fs):
        raise DiagnosisError(
            f"{label}: the record is {have:.3g} s long; at least {need:.3g} s is needed {why}"
        )


def _as_record(x: ArrayLike, fs: float, label: str, overwrite: bool) -> tuple[np.ndarray, float]:
    """``x`` checked, float64, its mean removed: in place if ``overwrite``, else in a copy."""
    try:
        arr, fs_hz = check_samples(x, fs)
    except SignalInputError as exc:
        raise DiagnosisError(f"{label}: {exc}") from None
    return _without_mean(arr, in_place=overwrite), fs_hz


def _without_mean(x: np.ndarray, *, in_place: bool) -> np.ndarray:
    if not (in_place and x.flags.writeable):
        return x - x.mean()
    x -= x.mean()
    return x


def _input_rpm(gearset) -> float:
    """The description's input speed in r/min (signed, as the description states it)."""
    return gearset.spec.operating.input_speed * 60.0 / (2.0 * np.pi)


def _mesh_harmonics_hz(gearset, fs: float) -> np.ndarray:
    """The mesh harmonics (1…``TRACKED_MESH_HARMONICS``) of every stage below 0.45 fs, from
    the description at the speed stated."""
    kin = gearset.kinematics
    return np.unique([k * kin.mesh_frequency_hz(sid) for sid in gearset.stages
                      for k in range(1, TRACKED_MESH_HARMONICS + 1)
                      if k * kin.mesh_frequency_hz(sid) < 0.45 * fs])  # fmt: skip


def _standing_bins(x, fs: float, top_hz: float) -> tuple[np.ndarray, float]:
    """Which bins of the spectrum of ``x`` up to ``top_hz`` a line stands out at (the
    largest bin within one of it ``MESH_LINE_SIGNIFICANCE`` times over the median of the
    bins within ``MESH_FLOOR_BINS``), and the bin spacing; over ``MESH_CHECK_SEGMENT_S``,
    the root of the segments' summed power (the test is free of scale)."""
    segment = min(x.size, round(MESH_CHECK_SEGMENT_S * fs))
    power = None
    for start in range(0, x.size - segment + 1, segment):
        spectrum = amplitude_spectrum(x[start : start + segment], fs)
        step = spectrum.resolution_hz
        top = min(round(top_hz / step) + MESH_FLOOR_BINS + 2, spectrum.amplitude.size)
        part = np.square(spectrum.amplitude[:top])
        del spectrum
        power = part if power is None else np.add(power, part, out=power)
    amplitude = np.sqrt(power, out=power)
    floor = scipy.ndimage.median_filter(amplitude, size=2 * MESH_FLOOR_BINS + 1, mode="nearest")
    peak = scipy.ndimage.maximum_filter1d(amplitude, size=3, mode="nearest")
    return peak > MESH_LINE_SIGNIFICANCE * floor, step


def _standing_lines(standing, step, lines_hz, reach) -> tuple[np.ndarray, np.ndarray]:
    """Speed factors r within ±``reach`` of the speed stated (a quarter bin of the highest
    line apart) and how many of the lines ``r · lines_hz`` stand out at each
    (:func:`_standing_bins`)."""
    reach_log = math.log1p(reach)
    ratios = np.exp(np.arange(-reach_log, reach_log, 0.25 * step / lines_hz.max()))
    where = np.rint(np.outer(ratios, lines_hz) / step).astype(np.int64)
    inside = where < standing.size
    counts = np.sum(standing[np.minimum(where, standing.size - 1)] & inside, axis=1)
    return ratios, counts


def _most_near(ratios, counts, centre: float) -> int:
    """The most lines standing within the combs' speed tolerance of ``centre``."""
    return int(counts[np.abs(ratios - centre) <= SPEED_TOLERANCE * centre].max())


def _check_mesh_lines(x: np.ndarray, fs: float, gearset, label: str, *, constant: bool):
    """The mesh-line checks of a record: a ``DiagnosisError`` when the speed stated is
    contradicted (:func:`_check_stated_speed`, for a ``constant``-speed record), else the
    finding of :func:`_mesh_lines_absent` or None."""
    input_hz, orders = _mesh_line_orders(gearset, fs)
    harmonics = _mesh_harmonics_hz(gearset, fs)
    if harmonics.size == 0 or not orders:
        return None
    lattice = np.unique(np.asarray(orders) * input_hz)
    reach = max(MESH_SPEED_SEARCH, MESH_SPEED_REACH)
    standing, step = _standing_bins(x, fs, (1.0 + reach) * max(harmonics.max(), lattice.max()))
    if constant:
        _check_stated_speed(standing, step, harmonics, lattice, gearset, label)
    return _mesh_lines_absent(standing, step, harmonics, lattice, gearset, label)


def _check_stated_speed(standing, step, harmonics, lattice, gearset, label: str) -> None:
    """Refuse a constant-speed record whose mesh lines stand at a speed other than the one
    stated: within ±``MESH_SPEED_SEARCH`` of it, half of the mesh harmonics at least (two
    at least) stand at a speed off it by more than the fault combs' tolerance, two more
    than at the speed stated, and twice the lines of the lattice (harmonics and carrier
    sidebands) stand there (the combs would be looked for where the record has none)."""
    if harmonics.size < 2:
        return
    ratios, counts = _standing_lines(standing, step, harmonics, MESH_SPEED_SEARCH)
    offset = np.abs(np.log(ratios))
    at_stated = _most_near(ratios, counts, 1.0)
    # a speed a whole number of a stage's lattice steps off (its carrier's rate over its
    # mesh frequency) puts every harmonic k on the k-th carrier sideband of the true
    # lattice: where a planetary stage's sidebands outstand its harmonics it fits as well,
    # and says nothing against the speed stated
    alias = np.zeros(ratios.size, dtype=bool)
    for lattice_step in _lattice_steps(gearset, wider_than=0.0):
        whole = np.rint((ratios - 1.0) / lattice_step)
        alias |= (whole != 0) & (np.abs(ratios - 1.0 - whole * lattice_step) <= SPEED_TOLERANCE)
    # the most lines, the nearest to the speed stated among equals
    best = int(np.argmax(np.where(alias, -1, counts) - offset / (offset.max() + 1.0)))
    need = max(2, math.ceil(harmonics.size / 2))
    if counts[best] < max(need, at_stated + 2):
        return
    sidebands = _standing_lines(standing, step, lattice, MESH_SPEED_SEARCH)
    lattice_there, lattice_stated = (_most_near(*sidebands, r) for r in (ratios[best], 1.0))
    # the harmonics alone can mislead (a planetary stage's phasing suppresses most of them
    # at a housing sensor, and a line-rich record offers chance fits): the lattice must
    # show twice the lines there
    if lattice_there < 2 * max(1, lattice_stated):
        return
    rpm = abs(_input_rpm(gearset))
    shown = ", ".join(f"{f:.1f}" for f in harmonics[:4]) + (", …" if harmonics.size > 4 else "")
    raise DiagnosisError(
        f"{label}: the speed stated ({rpm:g} r/min) does not fit the record: "
        f"{at_stated} of the gear set's {harmonics.size} mesh harmonics ({shown} Hz) "
        f"stand out of its spectrum there (±{100 * SPEED_TOLERANCE:g} %), {counts[best]} at "
        f"{ratios[best] * rpm:.1f} r/min ({100 * (ratios[best] - 1):+.1f} %; with their "
        f"carrier sidebands {lattice_there} of {lattice.size} lines against "
        f"{lattice_stated}), where the mesh lines indicate the speed is; state that speed "
        "(--speed), or check --fs and the gear set; no verdict"
    )


def _mesh_lines_absent(standing, step, harmonics, lattice, gearset, label: str):
    """A finding saying that the record shows none of the gear set's mesh lines (at most
    one harmonic and one line of the lattice stand out within the tracker's reach of the
    speed stated); None when it shows them."""
    seen = [int(_standing_lines(standing, step, lines, MESH_SPEED_REACH)[1].max())
            for lines in (harmonics, lattice)]  # fmt: skip
    if max(seen) > 1:
        return None
    rpm = abs(_input_rpm(gearset))
    return Finding(
        "mesh lines",
        f"{label}: {seen[1]} of the gear set's {lattice.size} mesh lines (harmonics and "
        f"carrier sidebands, {lattice.min():.1f}–{lattice.max():.1f} Hz at {rpm:g} r/min, "
        f"±{100 * MESH_SPEED_REACH:g} %) stand out of its spectrum: the record does not "
        "show this gear set's mesh vibration (another gear set, another sensor, a wrong "
        "--fs, no gear signal, or one buried in noise)",
        supports=None,
        score=1.0,
    )


def _order_tracked(x, fs, tacho, pulses_per_rev, gearset, label, edges):
    """``x`` resampled at uniform input-shaft angle from its tacho, as a constant-speed
    record at the mean speed: the record, its equivalent fs, the gear set at that speed and
    what was done. ``edges``: the threshold and hysteresis of the tacho's edges."""
    try:
        pulses = tacho_pulse_times(np.asarray(tacho, dtype=float), fs,
                                   pulses_per_rev=pulses_per_rev, **edges)  # fmt: skip
        tracked = order_track(x, fs, pulse_times=pulses, pulses_per_rev=pulses_per_rev)
    except ValueError as exc:
        raise DiagnosisError(f"{label}: tacho: {exc}") from None
    revolution_s = np.diff(pulses[::pulses_per_rev])
    mean_hz = (pulses.size - 1) / pulses_per_rev / (pulses[-1] - pulses[0])
    fs_eq = tracked.samples_per_rev * mean_hz
    sign = 1.0 if gearset.spec.operating.input_speed >= 0 else -1.0
    tracked_set = gearset.with_operating(input_speed_rpm=sign * 60.0 * mean_hz)
    spread = 100.0 * (revolution_s.max() - revolution_s.min()) / revolution_s.mean()
    note = Finding(
        "order tracking",
        f"{label} resampled at {tracked.samples_per_rev} samples per input revolution from "
        f"{pulses.size} tacho pulses ({pulses_per_rev} per revolution): mean speed "
        f"{60.0 * mean_hz:.1f} r/min, revolution times spread {spread:.2f} %; analysed as "
        f"a constant-speed record at {fs_eq:.1f} Hz",
        supports=None,
        score=1.0,
    )
    return _without_mean(_transform_friendly(tracked.x), in_place=True), fs_eq, tracked_set, note


def _transform_friendly(x: np.ndarray) -> np.ndarray:
    """An order-tracked record cut to the longest even length without a prime factor above
    5 (a view; under 0.1 % of a long record is left out). Its length is whole revolutions
    of a number of samples per revolution that is often prime, and a transform of a length
    with a large prime factor goes by Bluestein's algorithm: for 3 million samples 446 MB
    of scratch and 6 s instead of 71 MB and 0.6 s."""
    return x[: 2 * scipy.fft.prev_fast_len(x.size // 2, real=True)]


def _mesh_line_orders(gearset, fs: float) -> tuple[float, list[float]]:
    """The input member's speed (rev/s) and the input-shaft orders of every stage's mesh
    harmonics and their carrier sidebands below 0.45 fs (all locked to the input angle)."""
    kin = gearset.kinematics
    # the input may name a shaft: its first member turns as it does
    input_hz = abs(kin.members[gearset.member_of(gearset.spec.operating.input)].speed_hz)
    orders = []
    for sid, stage in gearset.stages.items():
        mesh = kin.mesh_frequency_hz(sid)
        carrier = abs(kin.members[stage.carrier].speed_hz)
        sidebands = range(-TRACKED_SIDEBANDS, TRACKED_SIDEBANDS + 1) if carrier > 0 else (0,)
        for k in range(1, TRACKED_MESH_HARMONICS + 1):
            orders += [
                (k * mesh + m * carrier) / input_hz
                for m in sidebands
                if 0 < k * mesh + m * carrier < 0.45 * fs
            ]
    return input_hz, orders


def _lattice_steps(gearset, wider_than: float = 2.0 * SMEAR_SPEED_RANGE) -> tuple[float, ...]:
    """The relative speed changes at which a stage's mesh lattice fits as well as at the
    true speed (its carrier's rate over its mesh frequency: every mesh harmonic then lands
    on a carrier sideband), of the stages where that is over ``wider_than`` (by default
    twice the speed range that counts as moving)."""
    kin = gearset.kinematics
    steps = {abs(kin.members[stage.carrier].speed_hz) / kin.mesh_frequency_hz(sid)
             for sid, stage in gearset.stages.items()}  # fmt: skip
    return tuple(sorted(step for step in steps if step > wider_than))


def _lattice_locked_words(speeds_hz: np.ndarray, gearset) -> str:
    """What to add to the speed-movement note when the frames' speeds lie a whole number
    of a stage's lattice steps apart (each within the speed range that counts as moving):
    frames of a constant speed locked onto neighbouring lattices, which fit the lines as
    well, look so (grc750 at 22.1 r/min: ±1.01 %, one ring sideband, read as 2.02 % of
    movement), and so may frames of a speed moving by about those steps. '' otherwise."""
    if speeds_hz.size < 3:
        return ""
    relative = speeds_hz / np.median(speeds_hz) - 1.0
    for step in _lattice_steps(gearset):
        whole = np.rint(relative / step)
        if np.any(whole != 0) and np.all(np.abs(relative - whole * step) <= SMEAR_SPEED_RANGE):
            return (
                f"; but they lie whole multiples of {100 * step:.2f} % apart, the step at "
                "which a stage's mesh lattice fits as well shifted by a carrier sideband: "
                "a constant speed whose frames locked onto neighbouring lattices looks so, "
                "and the movement may not be real"
            )
    return ""


def _concentration(x: np.ndarray, fs: float, band_hz: tuple[float, float]) -> float:
    """How much the power of ``x`` within ``band_hz`` gathers into few bins: Σp² / (Σp)² of
    its Hann-windowed power spectrum there, times the bin count (1 for flat noise, the bin
    count for one line). Smeared lines spread their power; sharp ones gather it."""
    step = fs / x.size
    low, high = (round(f / step) for f in band_hz)
    # the Hann window made in place, in the transform's own array (its ramp block by block),
    # and the band's bins kept alone: the record-length arrays held are the transform's (a
    # long even record's the four-step FFT's, packed: no scratch or plan of its length)
    transform = RealSpectrum(x.size)
    windowed = transform.samples
    for start in range(0, x.size, SPEED_BLOCK_SAMPLES):
        stop = min(x.size, start + SPEED_BLOCK_SAMPLES)
        windowed[start:stop] = np.arange(start, stop, dtype=float)
    windowed *= 2.0 * np.pi / (x.size - 1)
    np.cos(windowed, out=windowed)
    windowed *= -0.5
    windowed += 0.5
    windowed *= x
    del windowed
    part = np.abs(transform.transform()[low : high + 1]) ** 2
    return float(part.size * np.sum(part**2) / np.sum(part) ** 2) if part.sum() > 0 else 0.0


def _speed_tracked(x, fs, gearset, label):
    """Without a tacho: ``x`` order tracked at the speed its mesh lines give, when they are
    smeared (the speed moves by more than the comb's tolerance and resampling at the
    tracked angle sharpens the lines); else ``x`` as it is. Returns what
    :func:`_order_tracked` returns, the note None when the speed was not seen to move and
    a finding saying so when it moved but could not be tracked."""
    input_hz, orders = _mesh_line_orders(gearset, fs)
    if not orders:
        return x, fs, gearset, None
    try:
        moves = speed_variation(x, fs, speed_hz=input_hz, orders=orders)
    except ValueError:
        return x, fs, gearset, None
    if moves.spread <= SMEAR_SPEED_RANGE:
        return x, fs, gearset, None
    moved = (
        f"{label}: no tacho, and the mesh lines show the speed moving (over "
        f"{100 * moves.spread:.2f} % of its mean in the {np.sum(moves.seen)} of "
        f"{moves.seen.size} frames whose lines stand out of the noise"
        + _lattice_locked_words(moves.frame_speed_hz[moves.seen], gearset)
        + ")"
    )

    def untracked(why):
        note = Finding("order tracking", f"{moved}, but {why}: analysed as it is, and the "
                       "fault lines may be smeared past the comb's tolerance", supports=None,
                       score=0.0)  # fmt: skip
        return x, fs, gearset, note

    try:
        track = track_speed(x, fs, speed_hz=input_hz, orders=orders)
        tracked = order_track(x, fs, speed_hz=_speed_of_each_sample(track, x.size, fs))
        tracked_x, samples_per_rev = _transform_friendly(tracked.x), tracked.samples_per_rev
        del tracked  # its angle holds a float64 value per sample of the record
    except ValueError as exc:
        return untracked(f"it could not be tracked ({exc})")
    # the track's speed and angle (float64 at the decimated rate: about the record's size)
    # are not needed beyond the resampling; what the findings say of it is kept
    mean_hz, track_orders, variation = track.mean_speed_hz, track.orders, track.variation
    del track
    if abs(mean_hz / input_hz - 1.0) > SPEED_TOLERANCE:
        # the speed stated is the record's mean: a track that disagrees has locked onto a
        # neighbouring line's series (the sideband lattices line up with a shifted speed)
        return untracked(
            f"the tracked mean speed ({60.0 * mean_hz:.1f} r/min) disagrees with the one "
            f"stated ({60.0 * input_hz:.1f} r/min) by more than "
            f"{100 * SPEED_TOLERANCE:.1f} %: the track is not trusted"
        )
    fs_eq = samples_per_rev * mean_hz
    # the band of the mesh lines, in the record's frequencies and in the tracked record's
    band = (0.9 * min(orders) * input_hz, 1.1 * max(orders) * input_hz)
    before = _concentration(x, fs, band)
    after = _concentration(tracked_x, fs_eq, tuple(f * mean_hz / input_hz for f in band))
    gain = after / before if before > 0 else 0.0
    if gain < SMEAR_LINE_GAIN:
        return untracked(
            f"resampling at the tracked angle gathered the mesh band's power only "
            f"{gain:.2f}× more into lines (at least {SMEAR_LINE_GAIN:g}× is asked): the "
            "track is not trusted"
        )
    sign = 1.0 if gearset.spec.operating.input_speed >= 0 else -1.0
    tracked_set = gearset.with_operating(input_speed_rpm=sign * 60.0 * mean_hz)
    lines = (
        f"from {track_orders.size} mesh lines' phases (orders "
        f"{', '.join(f'{o:.2f}' for o in track_orders)})"
        if track_orders.size
        else "from the frames' mesh lines alone (no demodulation pass sharpened them)"
    )
    note = Finding(
        "order tracking",
        f"{moved}: speed tracked {lines}, mean {60.0 * mean_hz:.1f} r/min, "
        f"varying by {100 * variation:.2f} % peak to peak; resampled at "
        f"{samples_per_rev} samples per input revolution, the spectrum's power "
        f"gathered {gain:.1f}× more into its lines; analysed as a constant-speed record at "
        f"{fs_eq:.1f} Hz",
        supports=None,
        score=1.0,
    )
    return _without_mean(tracked_x, in_place=True), fs_eq, tracked_set, note


def _speed_of_each_sample(track, n_samples: int, fs: float) -> np.ndarray:
    """The tracked speed at each of the record's samples, made block by block: no
    whole-record times or interpolation indices beside it."""
    speed = np.empty(n_samples)
    for start in range(0, n_samples, SPEED_BLOCK_SAMPLES):
        stop = min(n_samples, start + SPEED_BLOCK_SAMPLES)
        speed[start:stop] = track.speed_at(np.arange(start, stop) / fs)
    return speed


def _separation(tacho) -> str:
    """How the deterministic part is removed: with a tacho (an order-tracked record) the
    synchronous-average residual, else the linear-prediction residual, which measured best
    of the separations without one on the independent records (docs/diagnosis.md)."""
    return "linear_prediction" if tacho is None else "synchronous"


def _prepared(x, fs, gearset, tacho, pulses_per_rev, label, overwrite, edges):
    arr, fs = _as_record(x, fs, label, overwrite)
    notes = []
    if tacho is not None:
        arr, fs, gearset, note = _order_tracked(
            arr, fs, tacho, pulses_per_rev, gearset, label, edges
        )
        notes.append(note)
    else:
        arr, fs, gearset, note = _speed_tracked(arr, fs, gearset, label)
        notes += [note] if note is not None else []
    _check_sampling(arr, fs, gearset, label=label)
    # a speed not seen to move is checked (a tracked one is the record's own, a moving one
    # smears the lines)
    absent = _check_mesh_lines(arr, fs, gearset, label, constant=not notes)
    return arr, fs, gearset, notes + ([absent] if absent else [])


#: Where the speed a record is diagnosed at comes from, as :attr:`Diagnosis.speed_source`
#: says it when the caller does not.
SPEED_GIVEN = "given (speed_rpm=)"
SPEED_OF_DESCRIPTION = "the description's operating speed"


def _gearset_of(gearset):
    """``gearset`` as a GearSet: a GearSet itself, a built-in preset's name or the path of a
    description (as the CLI's ``--preset`` and ``--gearset`` take them)."""
    from epicycle.gearset.loader import list_presets, load, load_preset
    from epicycle.gearset.model import GearSet

    if isinstance(gearset, GearSet):
        return gearset
    presets = list_presets()
    if isinstance(gearset, str) and gearset in presets:
        return load_preset(gearset)
    if isinstance(gearset, str | Path) and Path(gearset).suffix.lower() == ".toml":
        return load(gearset)
    raise TypeError(
        f"gearset must be a GearSet (epicycle.load(...), epicycle.load_preset(...)), the name "
        f"of a built-in preset ({', '.join(presets)}) or the path of a .toml description; "
        f"got {gearset!r}"
    )


def _at_speed(gearset, speed_rpm: float | None, source: str | None):
    """``gearset`` at ``speed_rpm`` (if given), and where the speed comes from."""
    if speed_rpm is None:
        return gearset, source or SPEED_OF_DESCRIPTION
    if isinstance(speed_rpm, bool) or not isinstance(speed_rpm, numbers.Real):
        raise DiagnosisError(f"speed_rpm must be a number of r/min, got {speed_rpm!r}")
    if not math.isfinite(speed_rpm) or speed_rpm == 0:
        raise DiagnosisError(
            f"speed_rpm must be a finite, non-zero number of r/min, got {speed_rpm!r}"
        )
    return gearset.with_operating(input_speed_rpm=float(speed_rpm)), source or SPEED_GIVEN


def diagnose(
    x: ArrayLike,
    fs: float,
    gearset,
    *,
    speed_rpm: float | None = None,
    speed_source: str | None = None,
    baseline: ArrayLike | None = None,
    baseline_fs: float | None = None,
    tacho: ArrayLike | None = None,
    baseline_tacho: ArrayLike | None = None,
    pulses_per_rev: int = 1,
    tacho_threshold: float | None = None,
    tacho_hysteresis: float | None = None,
    nlevel: int = 8,
    overwrite_x: bool = False,
) -> Diagnosis:
    """Diagnose a gear set from a vibration record (Li et al. 2017's method, automated).

    Parameters
    ----------
    x
        The record (any sensor channel; acceleration in any unit).
    fs
        Its sampling frequency (Hz).
    gearset
        The gear set: a :class:`~epicycle.gearset.GearSet`, a built-in preset's name
        (``"li2017"``) or the path of a ``.toml`` description.
    speed_rpm
        The input member's speed (r/min, signed) the record was taken at, as the CLI's
        ``--speed``; default: the description's operating speed. With a tacho, only its
        sign is used: the mean speed comes from the tacho. The result says which speed was
        used and where it came from (:attr:`Diagnosis.speed_source`).
    speed_source
        Where ``speed_rpm`` came from, as the result is to state it (default: "given
        (speed_rpm=)"; the CLI names ``--speed`` or the file's attribute).
    baseline, baseline_fs
        Optional record of the same machine in a healthy state, at the same speed (its
        ``fs`` defaults to ``fs``): damage is then judged relative to it.
    tacho, baseline_tacho
        Optional tachometer signal of the input member, sampled with the record: the record
        is then order tracked (resampled at uniform shaft angle), so that a speed that
        drifts or fluctuates during the record does not smear the fault frequencies.
    pulses_per_rev
        Tacho pulses per revolution of the input member.
    tacho_threshold, tacho_hysteresis
        The level a tacho pulse's rising edge crosses, and how far below it the signal must
        fall before the next edge counts (default: the middle of the tacho's range and a
        tenth of it; see :func:`~epicycle.signal.tsa.tacho_pulse_times`): for a noisy tacho
        whose noise would make extra pulses.
    nlevel
        Deepest kurtogram level (reduced for short records).
    overwrite_x
        Whether ``x`` and ``baseline``, when they are float64 arrays, may be overwritten
        (their mean removed in place) rather than copied: for a long record its caller no
        longer needs as it was (``epicycle diagnose`` does so). The diagnosis holds one
        float64 copy of each record in any case (``features.record``).

    Returns
    -------
    Diagnosis
        Verdict, stage, member, confidence and the evidence.

    Raises
    ------
    DiagnosisError
        For an empty, constant or non-finite record, a record shorter than
        :func:`shortest_duration_s` (the message gives the length needed; fault
        frequencies of one stage closer than a longer record resolves are diagnosed as one
        group, the part left open with the length that would part them), ``fs`` below
        twice the highest mesh harmonic examined, a tacho without enough pulses, or a
        ``speed_rpm`` that is not a finite, non-zero number; for a constant-speed record
        whose mesh harmonics stand at another speed than the one stated (the message
        names it). A record that shows none of the gear set's mesh lines (noise, hum,
        another machine) is diagnosed, but a healthy verdict then rests on nothing: a
        finding says so and its confidence is held at ``MESH_ABSENT_HEALTHY_CONFIDENCE``.
    TypeError
        For a ``gearset`` that is none of a GearSet, a preset's name or a description's path.
    """
    if isinstance(nlevel, bool) or not isinstance(nlevel, int) or nlevel < 1:
        raise DiagnosisError(
            f"nlevel must be a whole number of kurtogram levels >= 1, got {nlevel!r}"
        )
    gearset, speed_source = _at_speed(_gearset_of(gearset), speed_rpm, speed_source)
    separation, base_separation = _separation(tacho), _separation(baseline_tacho)
    edges = {"threshold": tacho_threshold, "hysteresis": tacho_hysteresis}
    arr, fs_rec, tracked_set, notes = _prepared(
        x, fs, gearset, tacho, pulses_per_rev, "record", overwrite_x, edges
    )
    # an order-tracked record is a copy: the record as given and its tacho are not needed
    # beyond it, and go here when the caller handed them over (epicycle diagnose does)
    tacho_given = tacho is not None
    del x, tacho
    base = None
    if baseline is not None:
        b, bfs, base_set, base_notes = _prepared(
            baseline, fs if baseline_fs is None else baseline_fs, gearset, baseline_tacho,
            pulses_per_rev, "baseline", overwrite_x, edges,
        )  # fmt: skip
        del baseline, baseline_tacho
        notes += base_notes
        base = extract_features(b, bfs, base_set, nlevel=nlevel, separation=base_separation)
    features = extract_features(arr, fs_rec, tracked_set, nlevel=nlevel, baseline=base,
                                separation=separation)  # fmt: skip
    used_rpm = _input_rpm(tracked_set)
    if tacho_given:
        speed_source = f"mean over the tacho; direction from {speed_source}"
    elif tracked_set is not gearset:
        speed_source = f"tracked in the record, about {speed_source}"
    result = decide(features, tracked_set, baseline=base, speed_rpm=float(used_rpm),
                    preliminaries=notes)  # fmt: skip
    if result.verdict == "healthy" and any(f.step == "mesh lines" for f in notes):
        # no fault evidence in a record without the gear set's vibration is no evidence of
        # health: the finding speaks against the verdict and holds its confidence (a
        # damaged verdict stands on its fault comb, with the finding as a caveat)
        findings = tuple(
            dataclasses.replace(f, supports=False, score=MESH_ABSENT_HEALTHY_CONFIDENCE,
                                statement=f.statement + ": the healthy verdict rests on "
                                "nothing, and its confidence is held at "
                                f"{MESH_ABSENT_HEALTHY_CONFIDENCE:g} at most")
            if f.step == "mesh lines" else f
            for f in result.findings
        )  # fmt: skip
        confidence = min(result.confidence, MESH_ABSENT_HEALTHY_CONFIDENCE)
        result = dataclasses.replace(result, findings=findings, confidence=confidence)
    return dataclasses.replace(result, speed_source=speed_source)
