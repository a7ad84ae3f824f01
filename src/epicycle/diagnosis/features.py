"""The fault features of one record, for every candidate gear (Li et al. 2017, Section 5).

The chain is the paper's: the fast kurtogram picks the band where the signal is most
impulsive; the envelope of that band shows the fault characteristic frequency of the
damaged gear as a comb of harmonics; the impulse pairs in that envelope give the planet
period and the interval between the damaged tooth's two contacts; and the spectrum shows
the fault frequency as sidebands of the mesh harmonics of the stage that carries it.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from functools import lru_cache
from typing import Literal

import numpy as np
import scipy.signal
from numpy.typing import NDArray

from epicycle.diagnosis.candidates import (
    Candidate,
    candidates,
    harmonic_gaps_hz,
    healthy_envelope_lines_hz,
    shaft_order_lines_hz,
)
from epicycle.signal._long_fft import RealSpectrum
from epicycle.signal.envelope import (
    band_squared_envelope_spectra,
    band_squared_envelope_spectrum,
    envelope,
    find_peaks_at,
    noise_exceedance,
    spectral_negentropy,
    sporadic_blanked,
    squared_envelope_spectrum_of,
)
from epicycle.signal.impulses import ImpulsePairs, find_impulse_pairs
from epicycle.signal.kurtogram import Kurtogram, fast_kurtogram
from epicycle.signal.separation import linear_prediction_residual, synchronous_residual
from epicycle.signal.sidebands import SidebandEnergy, sideband_energy
from epicycle.signal.spectrum import amplitude_spectrum

__all__ = [
    "BASELINE_GAIN",
    "DETECTION_FRACTION",
    "Features",
    "HarmonicComb",
    "comb_detected",
    "comb_extent_hz",
    "comb_significance",
    "extract_features",
    "false_comb_chance",
    "max_kurtogram_level",
    "pair_cancelled",
    "recurrence_period_s",
    "shortest_pair_interval_s",
    "usable_harmonics",
    "widest_useful_level",
]

COMB_HARMONICS = 5
# Half-width of the search for a fault harmonic, as a fraction of its frequency: the
# speed a user states is rarely known better than this.
SPEED_TOLERANCE = 0.004
# A fault harmonic's peak over the local median in one band: a bin of the (amplitude)
# envelope spectrum of noise passes 3x with probability 2^(-9), 1 in 512 (noise_exceedance).
PEAK_SIGNIFICANCE = 3.0
# The envelope's spectral lines (the share's denominator) are local maxima above this
# multiple of the median (noise makes one in ~500 bins such); the harmonics' own threshold
# is PEAK_SIGNIFICANCE corrected for the number of bands tried (comb_significance).
LINE_SIGNIFICANCE = 3.0
# A comb holding this share of the envelope's line power gets the full damage score.
FULL_SCORE_FRACTION = 0.6
# A comb is detected with at least this share of its usable harmonics present (and at
# least 2); the band correction below keeps its false-alarm chance per record.
DETECTION_HARMONIC_SHARE = 0.6
# A comb is detected when it holds at least this share of the envelope's line power (and,
# with a baseline record, more than BASELINE_GAIN times its power there).
DETECTION_FRACTION = 0.3
BASELINE_GAIN = 2.0
# The kurtogram's best bands, distinct, in which the combs are evaluated (of them the last
# DISJOINT_BANDS chosen clear of the others by their envelope spectrum's lines).
BAND_COUNT = 5
# A band overlapping one already taken by more than this share of the wider one's width is
# not distinct.
BAND_OVERLAP = 0.5
# Of the BAND_COUNT bands, how many must keep clear of the others, and among how many of
# the kurtogram's best they are chosen by their envelope spectrum's lines (_kurtogram_bands).
DISJOINT_BANDS = 2
INFOGRAM_SCAN = 64
# A bearing's comb is read, besides, in this many bands of the kurtogram's deeper levels,
# narrower than every candidate's comb needs but as wide as its own (_narrow_bands).
NARROW_BANDS = 2
# A planet's two strikes per period, an interval τ apart, add at harmonic k as
# 1 + e^(−2πi k τ/P): where equal strikes would give less than one strike alone,
# |2 cos(π k τ/P)| < 1, the harmonic is cancelled (see HarmonicComb.cancelled).
PAIR_CANCELLATION = 0.5
# Sidebands k·f_fault ± m·f_pass (m = 1…CARRIER_SIDEBAND_ORDERS) of a planet's harmonics.
CARRIER_SIDEBAND_ORDERS = 2
# Bins a harmonic's search range spans (±1.5 bins) for the false-peak chance in noise.
SEARCH_BINS = 3
# A fault harmonic is ambiguous when a line the healthy set makes lies within this many
# frequency bins of it (the harmonic's narrowest search, ±1.5 bins, and the bin the line
# may sit off its nominal frequency); a farther line only narrows the search, which stops
# LOBE_BINS (a Hann window's main lobe) short of it.
AMBIGUITY_BINS = 2.5
LOBE_BINS = 2.0
# The linear predictor's memory (Sawalhi, Randall & Endo 2007): 10 ms, short against the
# damaged-tooth intervals, long enough to resolve mesh lines 100 Hz apart.
PREDICTOR_MEMORY_S = 0.01
# Carrier revolutions a stage's mesh vibration may need to repeat (li2017's stage 2: 2).
MAX_SYNCHRONOUS_REVOLUTIONS = 8
# The share of a candidate's fault lines a synchronous average may take with it.
MAX_SYNCHRONOUS_LOSS = 0.25
BASELINE_RISE = 4.0
PAIR_PERIOD_MARGIN = 0.15
# The model tolerance of a damaged-tooth interval (see epicycle.diagnosis.decision).
INTERVAL_TOLERANCE_MESH_PERIODS = 0.15
SIDEBAND_HARMONICS = (1, 2, 3)
# A stretch of the squared envelope rising over this multiple of the level reached once in
# every recurrence period of a candidate does not recur: a sporadic transient (a random
# impact), blanked before the candidate's comb is read (band_squared_envelope_spectra).
SPORADIC_MULTIPLE = 4.0
SIDEBAND_ORDERS = (1, 2, 3)


@dataclass(frozen=True)
class HarmonicComb:
    """The harmonics k·f_fault (k = 1…5) of one candidate in the squared envelope spectrum.

    Attributes
    ----------
    member, fault_hz
        The candidate and its fault characteristic frequency.
    harmonics_hz
        The harmonics looked at.
    found_hz
        Frequency of the largest bin within the search range of each harmonic (the peak
        when it is present).
    present
        Whether each is a significant peak (a local maximum at least ``significance`` times
        the local floor).
    ambiguous
        Whether each falls on a line the healthy gear set makes by itself (mesh beats,
        planet pass; see :func:`~epicycle.diagnosis.candidates.healthy_envelope_lines_hz`)
        within the record's resolution (:func:`comb_search_hz`), or within the speed
        uncertainty on a shaft order of a body the gear is not on
        (:func:`~epicycle.diagnosis.candidates.shaft_order_lines_hz`):
        such a harmonic is not counted as evidence, unless a baseline record is given and
        the harmonic stands ``BASELINE_RISE`` times higher above its floor than there.
    ratio
        Peak over local floor, per harmonic.
    power
        Envelope power in the present, unambiguous harmonics (sum of their peak bins ±1)
        and in their carrier sidebands ``sidebands_hz``; present ambiguous harmonics are
        left out of ``fraction``'s denominator too.
    sidebands_hz
        For a planet or a bearing, the sidebands k·f_fault ± m·f_mod (m = 1, 2) of the
        counted harmonics that are significant peaks on no healthy line and no harmonic of
        the comb, f_mod each rate of :func:`modulation_rates_hz`: the planet's passing of
        the sensor (McFadden & Smith 1985; Feng & Zuo 2012), a bearing defect's turning
        through its load zone (Randall & Antoni 2011, §2.3) spread a fault line into them,
        so their power is the fault's.
    significance
        The threshold a harmonic's peak had to clear (``comb_significance`` of the number
        of bands tried).
    cancelled
        For a planet, the harmonics at which its damaged tooth's two strikes per period,
        ``impulse_interval_s`` apart, interfere destructively: the pair's line at k·f_fault
        is (1 + r e^(−2πi k τ/P)) times one strike's (r the second strike's share), below
        one strike alone when |cos(π k τ/P)| < ``PAIR_CANCELLATION`` for equal strikes.
        li2017's p1 and the simple set's planet, τ/P = 0.474, cancel their odd harmonics:
        absent there, a harmonic is no evidence against the planet (it is not usable);
        present, it counts.
    fraction
        ``power`` over the power of all spectral lines of the envelope between 0.5·f_fault
        and 5.5·f_fault (local maxima above 3× the median there): how much of the
        envelope's periodic content the comb explains. Lines, not the noise floor, so that
        the share does not fall as a longer record spreads the noise over more bins. For a
        bearing, lines the gear set's kinematics explain are left out of the denominator
        (its comb is no ratio of the teeth), and the lines inside a counted harmonic's
        search width count as that harmonic's (its strikes slip and smear it).
    """

    member: str
    fault_hz: float
    harmonics_hz: NDArray
    found_hz: NDArray
    present: NDArray
    ambiguous: NDArray
    ratio: NDArray
    power: float
    fraction: float
    sidebands_hz: NDArray = field(default_factory=lambda: np.empty(0))
    significance: float = PEAK_SIGNIFICANCE
    cancelled: NDArray | None = None

    @property
    def score(self) -> float:
        """The damage score: min(1, share / ``FULL_SCORE_FRACTION``) × counted / usable."""
        if self.n_usable == 0:
            return 0.0
        return min(1.0, self.fraction / FULL_SCORE_FRACTION) * self.n_counted / self.n_usable

    @property
    def counted(self) -> NDArray:
        """Harmonics that count as evidence: present and not a healthy line."""
        return self.present & ~self.ambiguous

    @property
    def n_counted(self) -> int:
        return int(np.count_nonzero(self.counted))

    @property
    def usable(self) -> NDArray:
        """Harmonics that could count: not on a healthy line, and not cancelled by the
        pair unless present."""
        usable = ~self.ambiguous
        if self.cancelled is not None:
            usable &= self.present | ~self.cancelled
        return usable

    @property
    def n_usable(self) -> int:
        """Harmonics that could count (not on a healthy line, not cancelled and absent)."""
        return int(np.count_nonzero(self.usable))


def comb_detected(comb: HarmonicComb, baseline: HarmonicComb | None = None) -> bool:
    """Whether a comb counts as damage: at least ``DETECTION_HARMONIC_SHARE`` of its
    usable harmonics (and 2) counted, holding ``DETECTION_FRACTION`` of the envelope's line
    power; with the ``baseline`` record's comb in the same band, also more than
    ``BASELINE_GAIN`` times its power."""
    if comb.n_usable == 0:
        return False
    enough = comb.n_counted >= max(2, math.ceil(DETECTION_HARMONIC_SHARE * comb.n_usable))
    strong = comb.fraction >= DETECTION_FRACTION
    if baseline is not None:
        strong = strong and comb.power > BASELINE_GAIN * baseline.power
    return enough and strong


@dataclass(frozen=True)
class Features:
    """Everything the diagnosis reads from one record.

    Attributes
    ----------
    fs_hz, duration_s
        Sampling frequency and record length.
    record
        The record itself (mean removed), which the sidebands read.
    kurtogram
        The fast kurtogram of the record with its deterministic part removed
        (``separation``), each band's sporadic transients left out at the longest
        candidate's recurrence period (:func:`recurrence_period_s`); the envelope and the
        impulse pairs read that residual too, which is not kept (it would be one more copy
        of a long record).
    separation
        What was removed before the kurtogram, and how (a sentence for the findings).
    bands_tried
        The kurtogram's best distinct bands the combs were evaluated in, with the damage
        score of the strongest comb in each, in the kurtogram's order.
    narrow_bands_tried
        The narrower bands of the kurtogram's deeper levels the bearings' combs were
        evaluated in besides (:func:`extract_features`), with the damage score of the
        strongest bearing comb in each.
    band_hz
        The band the envelope is taken in: of ``bands_tried``, the one whose strongest
        comb scores highest (the first on a tie); a band of ``narrow_bands_tried`` instead
        when a bearing's comb there counts as damage (:func:`comb_detected`) and scores
        higher still.
    envelope
        Envelope of the band-passed record, at ``fs_hz``.
    ses_hz, ses
        Squared envelope spectrum of that band.
    combs
        :class:`HarmonicComb` of every candidate, by member.
    pair_searches
        For each planet group, the impulse pairs found in the envelope within ±15 % of
        its period (groups with one period share one search), and why none were found
        (else an empty note); see :meth:`pairs_for`.
    sidebands
        Sidebands k·f_mesh ± m·f_fault (k, m = 1…3) of every candidate fault frequency
        around the mesh harmonics of every stage, by ``(stage, member)``: whether the fault
        frequency modulates that stage's meshes.
    candidates
        The candidates, by member.
    baseline_combs
        With a baseline record, its combs in the same band (else empty).
    timings_s
        Wall time of each stage of the analysis (s), in order.
    few_harmonics_significance
        The thresholds of the combs held higher than their bands alone would hold them
        because fewer of their harmonics can count (:func:`usable_harmonics`), by member.
    """

    fs_hz: float
    duration_s: float
    record: NDArray = field(repr=False)
    kurtogram: Kurtogram
    separation: str
    bands_tried: tuple[tuple[tuple[float, float], float], ...]
    band_hz: tuple[float, float]
    envelope: NDArray = field(repr=False)
    ses_hz: NDArray = field(repr=False)
    ses: NDArray = field(repr=False)
    combs: dict[str, HarmonicComb]
    pair_searches: dict[str, tuple[ImpulsePairs | None, str]]
    sidebands: dict[tuple[str, str], SidebandEnergy]
    candidates: dict[str, Candidate]
    baseline_combs: dict[str, HarmonicComb] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)
    narrow_bands_tried: tuple[tuple[tuple[float, float], float], ...] = ()
    few_harmonics_significance: dict[str, float] = field(default_factory=dict)

    def pairs_for(self, member: str) -> tuple[ImpulsePairs | None, str]:
        """The impulse pairs searched for around ``member``'s planet period, and why there
        are none when there are none."""
        if member not in self.pair_searches:
            return None, f"{member} is not a planet: it makes no impulse pairs"
        return self.pair_searches[member]

    @property
    def kurtosis_significance(self) -> float:
        """How far the kurtogram's most significant band stands above Gaussian noise: the
        largest of its bands' kurtoses less what Gaussian noise gives in that band, in
        standard deviations of the estimate for noise of the band's length
        (:meth:`~epicycle.signal.kurtogram.Kurtogram.significance`). The same for noise of
        any length: the kurtogram's raw maximum over 2/√n grows as √n on noise, its edge
        bands' kurtosis for noise being above 0 at any length.
        """
        return float(self.kurtogram.significance(self.record.size).max())


def max_kurtogram_level(n_samples: int, nlevel: int = 8) -> int:
    """The deepest kurtogram level (at most ``nlevel``) a record of this length allows."""
    return max(1, min(nlevel, int(math.log2(n_samples)) - 7))


def widest_useful_level(fs: float, found: dict[str, Candidate]) -> int:
    """The deepest kurtogram level whose bands still show what the diagnosis reads.

    A band of width B has an envelope with content up to B and resolves impulses about
    1/B apart, so it must hold twice the highest fault harmonic looked at
    (``COMB_HARMONICS + 0.5`` times the highest fault frequency) and four times the inverse
    of the shortest damaged-tooth interval. At level k the bands are fs/2^(k+1) wide.
    """
    need = 2.0 * (COMB_HARMONICS + 0.5) * max(c.fault_hz for c in found.values())
    intervals = [c.impulse_interval_s for c in found.values() if c.impulse_interval_s]
    if intervals:
        need = max(need, 4.0 / min(intervals))
    return max(1, math.floor(math.log2(fs / (2.0 * need))))


def _line_bins(ses_hz: NDArray, ses: NDArray, low_hz: float, high_hz: float) -> list[int]:
    """Bins of the spectral lines between ``low_hz`` and ``high_hz``: local maxima above
    ``LINE_SIGNIFICANCE`` times the median there."""
    lo, hi = np.searchsorted(ses_hz, [low_hz, high_hz])
    band = ses[lo:hi]
    if band.size < 3:
        return []
    peaks, _ = scipy.signal.find_peaks(band, height=LINE_SIGNIFICANCE * float(np.median(band)))
    return list(lo + peaks)


def _line_power(ses: NDArray, bins: list[int]) -> float:
    """Power of the lines at ``bins``: each peak bin and its neighbours (the window's main
    lobe), a bin shared by two lines counted once."""
    covered = {j for i in bins for j in range(max(i - 1, 0), min(i + 2, ses.size))}
    return float(np.sum(ses[sorted(covered)])) if covered else 0.0


def false_comb_chance(c: float, free: int = COMB_HARMONICS, conditional: int = 0) -> float:
    """The chance that a comb of noise alone is detected at the peak threshold ``c`` (× the
    local median), in one band.

    A bin of the (amplitude) squared envelope spectrum of noise exceeds c times the median
    with probability 2^(−c²) (:func:`~epicycle.signal.envelope.noise_exceedance`); the
    largest of a harmonic's ``SEARCH_BINS`` bins does with q(c) = 1 − (1 − 2^(−c²))^3, the
    bins taken as independent (the window correlates neighbours, which only lowers it). A
    comb is detected with at least ``DETECTION_HARMONIC_SHARE`` of its usable harmonics
    (and 2) present (:func:`comb_detected`): of ``free`` harmonics usable whether present or
    not and ``conditional`` ones usable only when present (a planet's harmonics its two
    strikes cancel: absent, they say nothing against it), the sum over how many of each
    are present of the binomial chances. The fewer the harmonics that can count, the fewer
    noise peaks make a comb: 2 of 3 is likelier than 3 of 5.

    >>> f"{false_comb_chance(PEAK_SIGNIFICANCE):.1e}"  # 3 of 5 above 3x: 2 in a million
    '2.0e-06'
    >>> f"{false_comb_chance(PEAK_SIGNIFICANCE, free=3, conditional=1):.1e}"  # 2 of 3 or 4
    '1.0e-04'
    """
    q = 1.0 - (1.0 - noise_exceedance(c)) ** SEARCH_BINS

    def binomial(n: int, j: int) -> float:
        return math.comb(n, j) * q**j * (1.0 - q) ** (n - j)

    chance = 0.0
    for extra in range(conditional + 1):  # conditional harmonics present, so usable
        need = max(2, math.ceil(DETECTION_HARMONIC_SHARE * (free + extra)))
        chance += binomial(conditional, extra) * sum(
            binomial(free, j) for j in range(max(0, need - extra), free + 1)
        )
    return chance


@lru_cache(maxsize=64)
def comb_significance(bands: int, free: int = COMB_HARMONICS, conditional: int = 0) -> float:
    """The peak threshold (× local median) of a harmonic when combs are tried in ``bands``
    bands, so that a comb's chance of detection in noise stays what it is in one band.

    Trying ``bands`` bands and keeping the best, the threshold c solves
    1 − (1 − P(c))^bands = P(``PEAK_SIGNIFICANCE``) (Šidák), P the chance of a false comb
    in one band (:func:`false_comb_chance`), so that the chance of a detection somewhere
    stays that of one band at ``PEAK_SIGNIFICANCE`` for a comb of ``COMB_HARMONICS``
    harmonics. A comb of which fewer can count (``free`` usable whether present or not,
    ``conditional`` only when present: :func:`usable_harmonics`) is held to the c at which
    its own chance is no more than that (a higher one), never to a lower one.

    >>> comb_significance(1) == PEAK_SIGNIFICANCE
    True
    >>> round(comb_significance(4), 2)
    3.11
    >>> round(comb_significance(3, free=3, conditional=1), 2)  # 2 of 3 (or 3 of 4) count
    3.56
    >>> comb_significance(3, free=4) == comb_significance(3)  # 3 of 4: rarer, not lower
    True
    """
    one_band = false_comb_chance(PEAK_SIGNIFICANCE)
    target = one_band if bands <= 1 else 1.0 - (1.0 - one_band) ** (1.0 / bands)
    whole = (free, conditional) == (COMB_HARMONICS, 0)
    low = PEAK_SIGNIFICANCE if whole else comb_significance(bands)
    if false_comb_chance(low, free, conditional) <= target:
        return low
    high = low + 10.0
    for _ in range(60):  # bisection: false_comb_chance falls as c grows
        mid = 0.5 * (low + high)
        low, high = (
            (mid, high) if false_comb_chance(mid, free, conditional) > target else (low, mid)
        )
    return 0.5 * (low + high)


def _near(lines: NDArray, f: float, tolerance: float) -> bool:
    return lines.size > 0 and float(np.min(np.abs(lines - f))) <= tolerance


def _on_shaft_order(f: float, shaft_lines: NDArray) -> bool:
    """Whether a line at ``f`` cannot be told from a shaft order: one lies within the speed
    uncertainty of it (a shaft order moves with the speed, so no record length separates
    them).

    >>> _on_shaft_order(100.3, np.array([50.0, 100.0])), _on_shaft_order(101.0, np.array([100.0]))
    (True, False)
    """
    return _near(shaft_lines, f, SPEED_TOLERANCE * f)


def _kinematic(
    f: float, healthy_lines: NDArray, shaft_lines: NDArray, resolution_hz: float
) -> bool:
    """Whether an envelope line at ``f`` is one the healthy set makes, by the rules that
    make a fault harmonic ambiguous (:func:`comb_search_hz`, :func:`_on_shaft_order`)."""
    return _near(healthy_lines, f, AMBIGUITY_BINS * resolution_hz) or _on_shaft_order(
        f, shaft_lines
    )


def modulation_rates_hz(candidate: Candidate) -> tuple[float, ...]:
    """The rates that amplitude-modulate a candidate's impulses as a fixed sensor sees
    them, which spread its fault lines into sidebands: a planet's passing of the sensor
    (its carrier's speed); a bearing defect's turning through its load zone and, in a
    planet, the carrier's (:attr:`~epicycle.diagnosis.candidates.Candidate.modulation_hz`);
    none for other gears.
    """
    if candidate.kind == "planet":
        return (candidate.passing_hz or 0.0,)
    if candidate.kind == "bearing":
        return candidate.modulation_hz
    return ()


def _carrier_sidebands(
    candidate: Candidate,
    counted_hz: NDArray,
    ses_hz: NDArray,
    ses: NDArray,
    excluded: NDArray,
    resolution_hz: float,
    significance: float,
) -> NDArray:
    """The significant sidebands k·f_fault ± m·f_mod of the counted harmonics, f_mod the
    rates that modulate the candidate's impulses (:func:`modulation_rates_hz`)."""
    rates = [r for r in modulation_rates_hz(candidate) if r > 2.0 * resolution_hz]
    targets = [
        h + sign * m * rate
        for h in counted_hz
        for rate in rates
        for m in range(1, CARRIER_SIDEBAND_ORDERS + 1)
        for sign in (-1.0, 1.0)
    ]
    top = (COMB_HARMONICS + 0.5) * candidate.fault_hz
    looked, tolerances = [], []
    for f in targets:
        tol = max(1.5 * resolution_hz, SPEED_TOLERANCE * f)
        # a sideband on a healthy line, a shaft order or a harmonic of the comb is not new
        if not 0.5 * candidate.fault_hz < f < top or _near(excluded, f, tol + resolution_hz):
            continue
        looked.append(f)
        tolerances.append(tol)
    if not looked:
        return np.empty(0)
    check = find_peaks_at(ses_hz, ses, looked, tolerance_hz=tolerances, significance=significance)
    return np.unique(check.frequencies_hz[check.present])


def pair_cancelled(candidate: Candidate, harmonics: int = COMB_HARMONICS) -> NDArray | None:
    """Which of a planet's fault harmonics k = 1…``harmonics`` its two strikes per period
    cancel (see :attr:`HarmonicComb.cancelled`); ``None`` when the interval is not known.

    >>> c = Candidate("p", "planet", ("1",), (300.0,), 10.0, period_s=0.1,
    ...               impulse_interval_s=0.0474)
    >>> pair_cancelled(c).tolist()
    [True, False, True, False, True]
    """
    tau, period = candidate.impulse_interval_s, candidate.period_s
    if candidate.kind != "planet" or not tau or not period:
        return None
    k = np.arange(1, harmonics + 1)
    return np.abs(np.cos(np.pi * k * tau / period)) < PAIR_CANCELLATION


def comb_search_hz(
    fault_hz: float, healthy_hz: NDArray, resolution_hz: float
) -> tuple[NDArray, NDArray]:
    """The half-width of each harmonic's peak search (Hz), and whether it falls on a line
    the healthy set makes by itself (``healthy_hz``).

    The search spans the speed uncertainty (``SPEED_TOLERANCE``), at least 1.5 bins, but
    stops ``LOBE_BINS`` short of the nearest healthy-set line; a harmonic with such a line
    within ``AMBIGUITY_BINS`` is ambiguous. The gap is the kinematics' (every line moves
    with the speed), so a long enough record separates lines however close: a narrowed
    search takes the stated speed as right to within the gap (docs/diagnosis.md).

    A 10 Hz comb in a 20 s record (bins of 0.05 Hz) beside healthy lines at 10.1 Hz (on
    the first harmonic) and 40.2 Hz (which narrows the fourth's search to 0.1 Hz):

    >>> width, ambiguous = comb_search_hz(10.0, np.array([10.1, 29.0, 40.2]), 0.05)
    >>> width.round(3).tolist()
    [0.075, 0.08, 0.12, 0.1, 0.2]
    >>> ambiguous.tolist()
    [True, False, False, False, False]
    """
    harmonics = fault_hz * np.arange(1, COMB_HARMONICS + 1)
    gaps = harmonic_gaps_hz(fault_hz, healthy_hz, COMB_HARMONICS)
    widest = np.maximum(1.5 * resolution_hz, SPEED_TOLERANCE * harmonics)
    width = np.clip(gaps - LOBE_BINS * resolution_hz, 1.5 * resolution_hz, widest)
    return width, gaps < AMBIGUITY_BINS * resolution_hz


def _comb_search(
    fault_hz: float, healthy_lines: NDArray, shaft_lines: NDArray, resolution_hz: float
) -> tuple[NDArray, NDArray]:
    """:func:`comb_search_hz`, with the harmonics within the speed uncertainty of a shaft
    order ambiguous too (:attr:`HarmonicComb.ambiguous`)."""
    tolerance, ambiguous = comb_search_hz(fault_hz, healthy_lines, resolution_hz)
    harmonics = fault_hz * np.arange(1, COMB_HARMONICS + 1)
    ambiguous |= np.array([_on_shaft_order(h, shaft_lines) for h in harmonics])
    return tolerance, ambiguous


def usable_harmonics(
    candidate: Candidate,
    healthy_lines: NDArray,
    shaft_lines: NDArray,
    resolution_hz: float,
    baseline: bool = False,
) -> tuple[int, int]:
    """How many of a candidate's harmonics can count, before the record is read: those
    usable whether present or not, and those usable only when present (cancelled by a
    planet's pair, :attr:`HarmonicComb.usable`; with a ``baseline``, the ones on healthy
    lines too, which count only when risen over it): the comb's threshold is set for them
    (:func:`comb_significance`).

    A planet of the simple set whose pair cancels its odd harmonics, none on a healthy line:

    >>> c = Candidate("p", "planet", ("1",), (300.0,), 10.0, period_s=0.1,
    ...               impulse_interval_s=0.0474)
    >>> usable_harmonics(c, np.array([]), np.array([]), 0.05)
    (2, 3)
    """
    _, ambiguous = _comb_search(candidate.fault_hz, healthy_lines, shaft_lines, resolution_hz)
    cancelled = pair_cancelled(candidate)
    conditional = ~ambiguous & (cancelled if cancelled is not None else False)
    if baseline:
        conditional |= ambiguous
    free = ~ambiguous & ~conditional
    return int(np.count_nonzero(free)), int(np.count_nonzero(conditional))


def _comb(
    candidate: Candidate,
    ses_hz: NDArray,
    ses: NDArray,
    healthy_lines: NDArray,
    shaft_lines: NDArray,
    resolution_hz: float,
    baseline: HarmonicComb | None,
    significance: float = PEAK_SIGNIFICANCE,
) -> HarmonicComb:
    fault_hz = candidate.fault_hz
    harmonics = fault_hz * np.arange(1, COMB_HARMONICS + 1)
    tolerance, ambiguous = _comb_search(fault_hz, healthy_lines, shaft_lines, resolution_hz)
    peaks = find_peaks_at(ses_hz, ses, harmonics, tolerance_hz=tolerance,
                          significance=significance)  # fmt: skip
    present, ratio, found = peaks.present, peaks.ratio, peaks.frequencies_hz
    if baseline is not None:
        # a healthy-set line that now stands far higher above its floor than in the
        # healthy machine's record is the fault's, not the healthy set's
        ambiguous &= ~(ratio >= BASELINE_RISE * baseline.ratio)
    counted_hz = found[present & ~ambiguous]
    sidebands = _carrier_sidebands(
        candidate, counted_hz, ses_hz, ses,
        np.concatenate([healthy_lines, shaft_lines, harmonics]), resolution_hz, significance,
    )  # fmt: skip
    counted = [int(np.argmin(np.abs(ses_hz - f))) for f in np.concatenate([counted_hz, sidebands])]
    lines = _line_bins(ses_hz, ses, 0.5 * fault_hz, (COMB_HARMONICS + 0.5) * fault_hz)
    # the comb's own harmonics on healthy-set lines are neither its evidence nor against it:
    # their lines are left out of the share's denominator as out of its numerator
    unattributed = {int(np.argmin(np.abs(ses_hz - f))) for f in found[present & ambiguous]}
    lines = [i for i in lines if all(abs(i - j) > 1 for j in unattributed)]
    if candidate.kind == "bearing":
        # a bearing's comb is not the gears' kinematics (its rate is no ratio of the teeth,
        # and it slips): a line the gear set explains (planet pass, mesh beats, other bodies'
        # shaft orders) is the gears', not an unexplained line it fails to account for. (A
        # gear's own lines are shaft orders, which the healthy meshes make too: there they
        # stay in the denominator, which keeps noise-free healthy records healthy.)
        lines = [i for i in lines if not _kinematic(ses_hz[i], healthy_lines, shaft_lines,
                                                    resolution_hz)]  # fmt: skip
        # its strikes slip, so its k-th harmonic is smeared over a width growing as k²
        # (Randall & Antoni 2011, §2.2: the envelope is cyclostationary, not periodic): the
        # lines inside a counted harmonic's search width are that harmonic's
        counted_k = np.flatnonzero(present & ~ambiguous)
        counted += [i for i in lines if any(abs(ses_hz[i] - harmonics[k]) <= tolerance[k]
                                            for k in counted_k)]  # fmt: skip
    power = _line_power(ses, counted)
    total = _line_power(ses, sorted(set(lines) | set(counted)))
    return HarmonicComb(
        member=candidate.member,
        fault_hz=fault_hz,
        harmonics_hz=harmonics,
        found_hz=found,
        present=present,
        ambiguous=ambiguous,
        ratio=ratio,
        power=power,
        fraction=power / total if total > 0 else 0.0,
        sidebands_hz=sidebands,
        significance=significance,
        cancelled=pair_cancelled(candidate),
    )


def _band_edges(fc_hz: float, bw_hz: float, fs: float) -> tuple[float, float]:
    nyquist = fs / 2.0
    low = max(fc_hz - bw_hz / 2.0, 0.0)
    high = min(fc_hz + bw_hz / 2.0, nyquist)
    # a band touching 0 Hz or Nyquist is taken open-ended there (no filter edge at the rim)
    return (0.0 if low <= 1e-9 * fs else low, nyquist if high >= nyquist * (1 - 1e-9) else high)


def _ranked_bands(kurtogram: Kurtogram, fs: float) -> list[tuple[float, float]]:
    """Every band of the kurtogram, best first (ties in the column-major order
    fast_kurtogram picks its maximum in)."""
    grid = kurtogram.grid
    ncols = grid.shape[1]
    out: list[tuple[float, float]] = []
    seen: set[tuple[int, int]] = set()
    for flat in np.argsort(-grid.ravel(order="F"), kind="stable"):
        row, col = int(flat % grid.shape[0]), int(flat // grid.shape[0])
        level = float(kurtogram.levels[row])
        n_bands = round(2.0**level)  # 1, 2, 3, 4, 6, 8, 12, … bands at levels 0, 1, 1.6, 2, …
        index = col // (ncols // n_bands)
        if (row, index) in seen:
            continue
        seen.add((row, index))
        bw = fs * 2.0 ** (-level - 1.0)
        out.append(_band_edges((index + 0.5) * bw, bw, fs))
    return out


def _overlap_hz(a: tuple[float, float], b: tuple[float, float]) -> float:
    return min(a[1], b[1]) - max(a[0], b[0])


def _widened(band: tuple[float, float]) -> tuple[float, float]:
    """``band`` with half its width added on either side: a resonance inside a band spills
    its skirts into the bands next to it."""
    half = 0.5 * (band[1] - band[0])
    return band[0] - half, band[1] + half


def _kurtogram_bands(
    kurtogram: Kurtogram, fs: float, count: int, line_content=None, above_hz: float = 0.0
) -> list[tuple[float, float]]:
    """The kurtogram's ``count`` best bands, best first, each overlapping none taken before
    it by more than ``BAND_OVERLAP`` of the wider one's width (a band half as wide inside
    one taken is distinct: a resonance inside a broad impulsive band); of them, the last
    ``DISJOINT_BANDS`` keep half a band's width clear of every band taken, when there are
    such: among the kurtogram's ``INFOGRAM_SCAN`` best, those whose ``line_content(band)``
    is highest (the spectral negentropy of their envelope spectrum) among those starting
    at ``above_hz`` or higher (the lowest mesh frequency: a band holding the mesh
    fundamentals and the shaft orders has an envelope full of their beats, lines that are
    no resonance's), else the most impulsive. When too few are clear, the most impulsive
    distinct bands fill the count, those starting at ``above_hz`` first.

    Random impacts ringing their own resonance are impulsive but aperiodic: they fill the
    kurtogram's best bands at every level around that resonance, and the fault's resonance
    elsewhere would otherwise never be tried. Their envelope spectrum is smooth (one
    event's), a damaged tooth's is lines."""
    ranked = _ranked_bands(kurtogram, fs)
    out: list[tuple[float, float]] = []

    def distinct(band: tuple[float, float]) -> bool:
        width = band[1] - band[0]
        return all(_overlap_hz(band, b) <= BAND_OVERLAP * max(width, b[1] - b[0]) for b in out)

    for band in ranked:
        if len(out) == max(1, count - DISJOINT_BANDS):
            break
        if distinct(band):
            out.append(band)

    def clear(band: tuple[float, float]) -> bool:
        return all(_overlap_hz(band, _widened(b)) <= 0.0 for b in out)

    # the envelope spectrum only of the bands that could be taken (each costs a transform)
    scanned = [b for b in ranked[:INFOGRAM_SCAN] if clear(b) and b[0] >= above_hz]
    scanned = scanned if line_content else []
    content = {b: line_content(b) for b in scanned}
    for band in sorted(scanned, key=lambda b: -content[b]) if scanned else ranked:
        if len(out) == count:
            break
        if clear(band):
            out.append(band)
    # too few clear bands: the distinct ones fill the count, those starting at ``above_hz``
    # first (in the clear ones' place, and a mesh band's beats are no resonance's for them
    # either: on a planet_pass draw a 0-2560 Hz band took the envelope from the one at the
    # resonance, and the pairs were lost in the mesh)
    for lowest_hz in (above_hz, 0.0):
        for band in ranked:
            if len(out) == count:
                break
            if band not in out and distinct(band) and band[0] >= lowest_hz:
                out.append(band)
    return out


def _deeper_kurtogram(
    residual: NDArray, fs: float, found: dict[str, Candidate], levels: int, nlevel: int
) -> Kurtogram | None:
    """The kurtogram of ``residual`` down to the levels whose bands are as narrow as the
    narrowest bearing comb of ``found`` (:func:`comb_extent_hz`), for :func:`_narrow_bands`;
    None when there is no bearing or no level deeper than ``levels``."""
    extents = [comb_extent_hz(c) for c in found.values() if c.kind == "bearing"]
    if not extents:
        return None
    deepest = min(max_kurtogram_level(residual.size, nlevel),
                  math.ceil(math.log2(fs / (2.0 * min(extents)))))  # fmt: skip
    return fast_kurtogram(residual, fs, nlevel=deepest) if deepest > levels else None


def _narrow_bands(
    deeper: Kurtogram | None,
    n: int,
    fs: float,
    spectrum: NDArray,
    found: dict[str, Candidate],
    levels: int,
    above_hz: float,
) -> dict[str, list[tuple[float, float]]]:
    """The narrower bands each bearing's comb is read in besides the kurtogram's
    (``levels`` deep): up to ``NARROW_BANDS`` of the ``deeper`` kurtogram's bands
    (:func:`_deeper_kurtogram`) of a record of ``n`` samples whose spectrum is ``spectrum``.

    The kurtogram is held to the levels whose bands hold every candidate's comb twice
    (:func:`widest_useful_level`), set by the highest fault frequency, often a bearing's;
    but a bearing's strikes are short and ring resonances higher and narrower than a
    tooth's, and the 0 dB record of the rig's motor bearing rings 800–1120 Hz, which no
    band of those levels isolates. A band must hold at least the bearing's comb once
    (:func:`comb_extent_hz`: an envelope has no content beyond its band's width, so a
    narrower band empties the comb's range, which any measure of lines there, negentropy
    or kurtosis alike, would take for lines) and start above ``above_hz`` (the lowest mesh
    frequency, as in :func:`_kurtogram_bands`). Of the deeper kurtogram's ``INFOGRAM_SCAN``
    best such bands, those whose envelope spectrum has the most line content over the
    bearing's comb (its spectral negentropy from half the defect frequency to the comb's
    extent) are taken.
    """
    if deeper is None:
        return {}
    bearings = {m: c for m, c in found.items() if c.kind == "bearing"}
    extent = {m: comb_extent_hz(c) for m, c in bearings.items()}
    narrowest = fs * 2.0 ** -(levels + 1)  # the kurtogram's narrowest bands
    ranked = [
        b
        for b in _ranked_bands(deeper, fs)
        if min(extent.values()) <= b[1] - b[0] < narrowest * (1.0 - 1e-9) and b[0] >= above_hz
    ][:INFOGRAM_SCAN]
    content: dict[str, dict[tuple[float, float], float]] = {m: {} for m in bearings}
    for band in ranked:
        fits = [m for m in bearings if extent[m] <= band[1] - band[0]]
        ses_hz, ses = band_squared_envelope_spectrum(
            spectrum, n, fs, band, max(extent[m] for m in fits)
        )
        for m in fits:
            over = (ses_hz >= 0.5 * bearings[m].fault_hz) & (ses_hz <= extent[m])
            content[m][band] = spectral_negentropy(ses[over])
    return {
        m: sorted(of, key=lambda b: -of[b])[:NARROW_BANDS]  # stable: the kurtogram's order
        for m, of in content.items()
        if of
    }


def shortest_pair_interval_s(planets: list[Candidate]) -> float:
    """The shortest interval between two impulses that can be one planet tooth's two
    strikes: the longest contact duration among ``planets``
    (:attr:`~epicycle.diagnosis.candidates.Candidate.contact_s`) plus the interval
    tolerance. Anything shorter is the start and end of one contact, or the mesh ringing
    one mesh period after the start. 0 when no contact duration is known."""
    strikes = [
        c.contact_s + INTERVAL_TOLERANCE_MESH_PERIODS / c.mesh_hz[0]
        for c in planets
        if c.contact_s is not None
    ]
    return max(strikes, default=0.0)


def _measured_period_s(comb: HarmonicComb, resolution_hz: float) -> tuple[float, float] | None:
    """The period the envelope spectrum measured: the inverse of the fault frequency fitted
    to the comb's significant harmonics (f = Σ k·f_k / Σ k²), and its uncertainty (each
    line located to a bin over √12). None when no harmonic is significant."""
    k = np.arange(1, comb.harmonics_hz.size + 1)[comb.present]
    if k.size == 0:
        return None
    fault = float(np.sum(k * comb.found_hz[comb.present]) / np.sum(k**2))
    fault_std = resolution_hz / math.sqrt(12.0 * float(np.sum(k**2)))
    return 1.0 / fault, fault_std / fault**2


def _pair_searches(
    env: NDArray,
    fs: float,
    planets: list[Candidate],
    combs: dict[str, HarmonicComb] | None = None,
    resolution_hz: float = 0.0,
) -> dict[str, tuple[ImpulsePairs | None, str]]:
    """One impulse-pair search per distinct planet period. The period is the one the
    group's fault line measured in the envelope spectrum; without a significant harmonic it
    is searched for within ±15 % of the planet period (one range spanning planets of very
    different periods would take in multiples of the shorter; so it is without ``combs``).
    Lags within
    :func:`shortest_pair_interval_s` are one strike, never the interval."""
    by_period: dict[float, list[Candidate]] = {}
    for c in planets:
        by_period.setdefault(round(c.period_s, 9), []).append(c)
    out = {}
    # one record-length buffer for every group's blanked envelope (a search keeps nothing
    # of the array it read): made when a group first has something to blank
    buffer = None
    for group in by_period.values():
        period = group[0].period_s
        search = ((1 - PAIR_PERIOD_MARGIN) * period, (1 + PAIR_PERIOD_MARGIN) * period)
        comb = None if combs is None else combs.get(group[0].member)
        measured = None if comb is None else _measured_period_s(comb, resolution_hz)
        # the envelope as the group's comb was read: its sporadic transients blanked (the
        # same stretches as in the squared envelope, at the square root of the multiple),
        # so that a few random impacts do not make the pairs of a band chosen by that comb
        blanked = sporadic_blanked(env, fs, recurrence_period_s(group[0]),
                                   math.sqrt(SPORADIC_MULTIPLE), out=buffer)  # fmt: skip
        buffer = blanked if blanked is not None else buffer
        try:
            found = (
                find_impulse_pairs(
                    env if blanked is None else blanked, fs, period_range_s=search,
                    period_s=None if measured is None else measured[0],
                    period_std_s=0.0 if measured is None else measured[1],
                    min_interval_s=shortest_pair_interval_s(group),
                ),
                "",
            )  # fmt: skip
        except ValueError as exc:
            found = (None, str(exc))
        out.update((c.member, found) for c in group)
    return out


def _sidebands(x: NDArray, fs: float, gearset, found) -> dict[tuple[str, str], SidebandEnergy]:
    """Sidebands of every (stage, candidate) pair whose lines all lie above 0 Hz."""
    spectrum = amplitude_spectrum(x, fs)
    out = {}
    for sid, stage in gearset.kinematics.all_stages.items():
        top = max(SIDEBAND_HARMONICS) * stage.mesh_frequency_hz
        for member, cand in found.items():
            if stage.mesh_frequency_hz <= max(SIDEBAND_ORDERS) * cand.fault_hz:
                continue  # lower sidebands below 0 Hz: no such pair to measure
            # the search allows the speed uncertainty of the highest line, within the
            # quarter fault frequency that keeps neighbouring sidebands apart
            tolerance = min(
                max(spectrum.resolution_hz, SPEED_TOLERANCE * top), 0.25 * cand.fault_hz
            )
            out[sid, member] = sideband_energy(
                spectrum, fs, mesh_hz=stage.mesh_frequency_hz, fault_hz=cand.fault_hz,
                harmonics=SIDEBAND_HARMONICS, orders=SIDEBAND_ORDERS,
                tolerance_hz=max(tolerance, 0.5 * spectrum.resolution_hz),
            )  # fmt: skip
    return out


Separation = Literal["linear_prediction", "synchronous", "none"]


def _synchronous_periods_s(
    gearset, found: dict[str, Candidate], uncountable_hz: NDArray | None
) -> tuple[list[float], list[str]]:
    """The period after which each stage's mesh vibration repeats at the sensor, when
    averaging over it keeps most of every candidate's fault signal; and why a stage has none.

    A stage's mesh vibration, planet pass included, repeats when the carrier has turned a
    whole number q of revolutions in which the mesh went through whole cycles: f_mesh/f_c =
    p/q (li2017's stage 2: 32.5 = 65/2, two revolutions); a held carrier's repeats with the
    mesh. Its average over P removes every line at a multiple of 1/P. A damaged tooth's
    impulses at f_fault, seen through the carriers' turning, make lines n·f_fault + m/P:
    with f_fault·P = a/b in lowest terms, those with n a multiple of b go, 1/b of them. A
    period is used when that share is at most ``MAX_SYNCHRONOUS_LOSS`` for every candidate
    that could count: not one whose harmonics all fall on lines the healthy set makes by
    itself (``uncountable_hz``; a fixed ring's or held sun's fault frequency is the planet
    pass N·f_c, wholly synchronous) unless a baseline is given (``uncountable_hz`` ``None``).
    li2017: the stage-1 period (one revolution) takes a quarter of s2's and the ring's lines
    and is used; the stage-2 period (two) would take half and is not.
    """
    periods, notes = [], []
    kin = gearset.kinematics
    for sid, stage in gearset.stages.items():
        mesh = kin.mesh_frequency_hz(sid)
        carrier = abs(kin.members[stage.carrier].speed_hz)
        if carrier == 0.0:
            period = 1.0 / mesh
        else:
            ratio = Fraction(mesh / carrier).limit_denominator(MAX_SYNCHRONOUS_REVOLUTIONS)
            if abs(float(ratio) - mesh / carrier) > 1e-6 * mesh / carrier:
                notes.append(f"stage {sid}'s mesh does not repeat within "
                             f"{MAX_SYNCHRONOUS_REVOLUTIONS} carrier revolutions")  # fmt: skip
                continue
            period = ratio.denominator / carrier
        lost = {}
        for c in found.values():
            harmonics = c.fault_hz * np.arange(1, COMB_HARMONICS + 1)
            if uncountable_hz is not None and all(
                _near(uncountable_hz, f, SPEED_TOLERANCE * f) for f in harmonics
            ):
                continue  # it cannot count without a baseline: nothing to keep
            share = c.fault_hz * period
            b = Fraction(share).limit_denominator(64)
            if abs(float(b) - share) < 1e-6 * share and 1.0 / b.denominator > MAX_SYNCHRONOUS_LOSS:
                lost[c.member] = b.denominator
        if lost:
            notes.append(f"averaging stage {sid}'s period ({1e3 * period:.1f} ms) would take "
                         + ", ".join(f"1/{n} of {m}'s fault lines" for m, n in sorted(lost.items()))
                         + " with it")  # fmt: skip
        elif all(abs(period - p) > 1e-9 for p in periods):
            periods.append(period)
    return periods, notes


def _separated(
    x: NDArray, fs: float, gearset, found, separation: Separation, uncountable_hz, scale=1.0
):
    """The record with its deterministic part removed, and a sentence on how.

    ``scale`` multiplies the synchronous periods: a baseline order tracked at another mean
    speed has its revolutions at fs_record/fs_baseline times the record's in seconds."""
    if separation == "none":
        return x, "no separation: the kurtogram and envelope read the record as it is"
    if separation == "synchronous":
        periods, notes = _synchronous_periods_s(gearset, found, uncountable_hz)
        periods = [scale * p for p in periods if scale * p * 4 <= x.size / fs]
        if periods:
            words = ", ".join(f"{1e3 * p:.1f} ms" for p in periods)
            return synchronous_residual(x, fs, periods_s=tuple(periods)), (
                f"the time-synchronous-average residual of the order-tracked record (the "
                f"synchronous averages at the stages' mesh periods {words} removed)"
                + (f"; {'; '.join(notes)}" if notes else "")
            )
        why = "; ".join(notes) or "the record is too short to average"
        lead = f"no synchronous average could be removed ({why}); "
    else:
        lead = ""
    return linear_prediction_residual(x, fs, memory_s=PREDICTOR_MEMORY_S), lead + (
        f"the residual of a {1e3 * PREDICTOR_MEMORY_S:g} ms linear predictor (Sawalhi, "
        "Randall & Endo 2007): the mesh lines predicted and removed before the band search"
    )


def comb_extent_hz(candidate: Candidate) -> float:
    """The highest envelope frequency a candidate's comb reads: its last harmonic's floor
    (half a harmonic beyond it) and the sidebands of its modulation
    (:func:`modulation_rates_hz`).

    >>> comb_extent_hz(Candidate("s", "sun", ("1",), (300.0,), 10.0))
    55.0
    """
    rates = modulation_rates_hz(candidate)
    return (COMB_HARMONICS + 0.5) * candidate.fault_hz + CARRIER_SIDEBAND_ORDERS * max(
        rates, default=0.0
    )


def _comb_reach_hz(found: dict[str, Candidate]) -> float:
    """How far up the envelope spectrum the combs read: twice their highest line (their
    floors reach a fifth of a harmonic beyond it)."""
    return 2.0 * max(comb_extent_hz(c) for c in found.values())


def _line_content(spectrum, n, fs, found, band) -> float:
    """The spectral negentropy of ``band``'s envelope spectrum over the range the combs
    read (from half the lowest fault frequency): how much of it is lines."""
    reach = _comb_reach_hz(found)
    ses_hz, ses = band_squared_envelope_spectrum(spectrum, n, fs, band, reach)
    return spectral_negentropy(ses[ses_hz >= 0.5 * min(c.fault_hz for c in found.values())])


def recurrence_period_s(candidate: Candidate) -> float:
    """The period over which a candidate's impulses recur as a fixed sensor sees them: the
    fault period, or the longest period of what modulates them (a planet's strikes seen
    through its passing of the sensor, once per carrier revolution; see
    :func:`modulation_rates_hz`).

    >>> c = Candidate("p", "planet", ("1",), (300.0,), 10.0, period_s=0.1, passing_hz=4.0)
    >>> recurrence_period_s(c)
    0.25
    """
    rates = [r for r in modulation_rates_hz(candidate) if r > 0.0]
    return max([1.0 / candidate.fault_hz] + [1.0 / r for r in rates])


def _band_combs(spectrum, n, fs, band, found, lines, shafts, significance, baseline_combs):
    """Every candidate's comb in ``band``, from the record's spectrum with the sporadic
    transients blanked at the candidate's recurrence period (see
    :func:`~epicycle.signal.envelope.band_squared_envelope_spectra`): a few large random
    impacts would otherwise put a floor into the envelope spectrum that hides the comb of
    many small periodic impulses. ``significance`` is each candidate's peak threshold."""
    period_of = {m: round(recurrence_period_s(c), 9) for m, c in found.items()}
    periods = sorted(set(period_of.values()))
    ses_hz, spectra = band_squared_envelope_spectra(
        spectrum, n, fs, band, _comb_reach_hz(found),
        recurrence_periods_s=periods, outlier_multiple=SPORADIC_MULTIPLE,
    )  # fmt: skip
    ses_of = dict(zip(periods, spectra[1:], strict=True))
    resolution = fs / n
    combs = {}
    for m, c in found.items():
        combs[m] = _comb(c, ses_hz, ses_of[period_of[m]], lines, shafts[m], resolution,
                         baseline_combs.get(m), significance[m])  # fmt: skip
    return combs


def _evaluated(band, among, *, record, base, lines, shafts, significance):
    """The combs of the candidates ``among`` in ``band`` of ``record`` (its spectrum,
    length and fs), and with a ``base`` record their combs there (else empty), in the same
    band in shaft orders (an order-tracked baseline has its own fs)."""
    base_combs = {}
    if base is not None:
        ratio = base[2] / record[2]
        base_band = (band[0] * ratio, min(band[1] * ratio, base[2] / 2.0))
        base_combs = _band_combs(*base, base_band, among, lines, shafts, significance, {})
    combs = _band_combs(*record, band, among, lines, shafts, significance, base_combs)
    return combs, base_combs


def extract_features(
    x: NDArray,
    fs: float,
    gearset,
    *,
    nlevel: int = 8,
    baseline: Features | None = None,
    separation: Separation = "linear_prediction",
) -> Features:
    """The fault features of record ``x`` (sampled at ``fs``) for every gear of ``gearset``.

    The deterministic part is removed first (``separation``: the linear-prediction
    residual, or for an order-tracked record the synchronous-average residual,
    ``"synchronous"``; the sidebands are read from the record itself). Its kurtogram
    leaves out each band's sporadic transients (random impacts ringing their own
    resonance, which would otherwise be the most impulsive bands and hide the fault's):
    those rising over ``SPORADIC_MULTIPLE`` times the level the band reaches once in every
    longest recurrence period of the candidates, which whatever recurs at any of their
    periods reaches. The combs are then evaluated in the kurtogram's ``BAND_COUNT`` best
    distinct bands, each harmonic against the threshold :func:`comb_significance`
    corrected for that number of bands, and the band whose strongest comb scores highest
    is kept.

    With the features of a ``baseline`` record of the healthy machine, fault harmonics on
    the healthy set's own lines count when they have risen well above the baseline (its
    combs are taken in the same band).

    ``x`` must already be checked (finite, long enough; see
    :func:`epicycle.diagnosis.diagnose`). ``gearset`` carries the operating speed the
    record was taken at.
    """
    found = {c.member: c for c in candidates(gearset)}
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    def lap(stage: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timings[stage] = now - clock
        clock = now

    top = (COMB_HARMONICS + 1) * max(c.fault_hz for c in found.values())
    lines = np.asarray(healthy_envelope_lines_hz(gearset, top))
    shafts = np.asarray(shaft_order_lines_hz(gearset, top))
    uncountable = None if baseline is not None else np.concatenate([lines, shafts])
    # a fixed-axis gear's own shaft orders are its fault lines, not another source's
    by_shaft = {b: np.asarray(shaft_order_lines_hz(gearset, top, besides=b))
                for b in {c.shaft for c in found.values()}}  # fmt: skip
    shaft_of = {m: by_shaft[c.shaft] for m, c in found.items()}
    # the raw record's spectrum first, so that it is gone before the residual is made: one
    # record-length copy besides the record (and a transform's work) at a time
    sidebands = _sidebands(x, fs, gearset, found)
    lap("sidebands")
    residual, separation_words = _separated(x, fs, gearset, found, separation, uncountable)
    lap("separation")
    levels = min(max_kurtogram_level(x.size, nlevel), widest_useful_level(fs, found))
    # the bands ranked with the sporadic transients left out, at the longest recurrence
    # period: whatever recurs at any candidate's period recurs at it too
    longest = max(recurrence_period_s(c) for c in found.values())
    kurtogram = fast_kurtogram(residual, fs, nlevel=levels, recurrence_period_s=longest,
                               outlier_multiple=SPORADIC_MULTIPLE)  # fmt: skip
    deep_kurtogram = _deeper_kurtogram(residual, fs, found, levels, nlevel)
    lap("kurtogram")
    # the residual's spectrum made in its own memory, and the residual let go through the
    # band search (its largest stage) and made again for the envelope after it: the same
    # numbers, with one record-length copy fewer held
    n, transform = residual.size, RealSpectrum.of(residual)
    del residual
    spectrum = transform.transform()
    line_content = functools.partial(_line_content, spectrum, n, fs, found)
    lowest_mesh = min(s.mesh_frequency_hz for s in gearset.kinematics.all_stages.values())
    bands = _kurtogram_bands(kurtogram, fs, BAND_COUNT, line_content, lowest_mesh)
    narrow = _narrow_bands(deep_kurtogram, n, fs, spectrum, found, levels, lowest_mesh)
    # Šidák over every band a comb is tried in: a bearing's narrower bands raise its
    # threshold in the kurtogram's bands too; so does a comb of which fewer harmonics can
    # count (2 of 3 present is a likelier noise comb than 3 of 5)
    tried_in = {m: len(bands) + len(narrow.get(m, ())) for m in found}
    significance = {
        m: comb_significance(
            tried_in[m],
            *usable_harmonics(c, lines, shaft_of[m], fs / n, baseline is not None),
        )
        for m, c in found.items()
    }
    few_harmonics = {m: c for m, c in significance.items() if c > comb_significance(tried_in[m])}
    base = None
    if baseline is not None:  # the baseline's residual made as the record's
        base_residual = _separated(baseline.record, baseline.fs_hz, gearset, found, separation,
                                   uncountable, fs / baseline.fs_hz)[0]  # fmt: skip
        base_n, transform = base_residual.size, RealSpectrum.of(base_residual)
        del base_residual
        base = (transform.transform(), base_n, baseline.fs_hz)
    evaluated = functools.partial(
        _evaluated, record=(spectrum, n, fs), base=base, lines=lines,
        shafts=shaft_of, significance=significance,
    )  # fmt: skip
    tried = []
    best = None
    for band in bands:
        combs, base_combs = evaluated(band, found)
        score = max(c.score for c in combs.values())
        tried.append((band, score))
        if best is None or score > best[0]:
            best = (score, band, combs, base_combs)
    assert best is not None
    narrow_tried = []
    for band in dict.fromkeys(b for chosen in narrow.values() for b in chosen):
        among = {m: found[m] for m, chosen in narrow.items() if band in chosen}
        combs, base_combs = evaluated(band, among)
        narrow_tried.append((band, max(c.score for c in combs.values())))
        # a narrower band takes the envelope's place only for a bearing's comb that counts
        # as damage there, over every comb of the kurtogram's bands: the other candidates,
        # not tried there, cannot gain a band by it
        counting = [c.score for m, c in combs.items() if comb_detected(c, base_combs.get(m))]
        if max(counting, default=0.0) > best[0]:
            others = {m: c for m, c in found.items() if m not in among}
            rest, base_rest = evaluated(band, others) if others else ({}, {})
            best = (max(counting), band, {m: {**combs, **rest}[m] for m in found},
                    {**base_combs, **base_rest})  # fmt: skip
    # not needed beyond the band search (line_content and evaluated hold the spectrum too)
    del spectrum, line_content, base, evaluated
    _, band, combs, base_combs = best
    residual = _separated(x, fs, gearset, found, separation, uncountable)[0]
    # the envelope in the residual's place (unless that is the record): all that is read
    # of the residual from here
    env = envelope(residual, fs, band=band, out=None if residual is x else residual)
    del residual
    lap("envelope and fault harmonics")
    planets = [c for c in found.values() if c.kind == "planet"]
    searches = _pair_searches(env, fs, planets, combs, fs / env.size)
    lap("impulse pairs")
    # the envelope's spectrum after the pair search, so that the two do not hold memory at once
    ses_hz, ses = squared_envelope_spectrum_of(env, fs)
    lap("envelope spectrum")
    return Features(
        fs_hz=fs,
        duration_s=x.size / fs,
        record=x,
        kurtogram=kurtogram,
        separation=separation_words,
        bands_tried=tuple(tried),
        narrow_bands_tried=tuple(narrow_tried),
        band_hz=band,
        envelope=env,
        ses_hz=ses_hz,
        ses=ses,
        combs=combs,
        pair_searches=searches,
        sidebands=sidebands,
        candidates=found,
        baseline_combs=base_combs,
        timings_s=timings,
        few_harmonics_significance=few_harmonics,
    )
