"""Tacho pulses, order tracking and time-synchronous averaging: the physics each one checks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import CubicSpline

import epicycle.signal.tsa as tsa_module
from epicycle.signal import (
    amplitude_spectrum,
    order_track,
    tacho_pulse_times,
    time_synchronous_average,
)

FS = 5120.0
SECONDS = 10.0
ORDER = 21
START_HZ, RAMP_HZ_PER_S = 10.0, 0.5  # shaft speed 10 → 15 Hz over 10 s


def times(seconds: float = SECONDS) -> np.ndarray:
    return np.arange(round(FS * seconds)) / FS


def ramp_revolutions(t: np.ndarray) -> np.ndarray:
    """Shaft angle (revolutions) of a speed ramp ``f(t) = f0 + a·t``: ``f0·t + a·t²/2``."""
    return START_HZ * t + RAMP_HZ_PER_S * t**2 / 2


def ramp_pulse_times(n: int) -> np.ndarray:
    """Times of revolutions 0…n−1 of the ramp: roots of ``f0·t + a·t²/2 = k``."""
    k = np.arange(n)
    return (-START_HZ + np.sqrt(START_HZ**2 + 2 * RAMP_HZ_PER_S * k)) / RAMP_HZ_PER_S


def test_pulse_times_of_a_sine_tacho_to_a_fraction_of_a_sample():
    """Rising zero crossings of sin(2π·f·t + φ) are at (k − φ/2π)/f; linear interpolation
    across a sine's inflection point is exact to third order."""
    t = times(1.0)
    f, phase = 13.7, 0.4
    pulses = tacho_pulse_times(np.sin(2 * np.pi * f * t + phase), FS)
    expected = (np.arange(1, pulses.size + 1) - phase / (2 * np.pi)) / f
    np.testing.assert_allclose(pulses, expected, atol=1e-3 / FS)  # a thousandth of a sample
    assert pulses.size == 13


def test_pulse_times_ignore_noise_on_the_edges():
    """Noise of 0.05 on a slow 5 Hz sine edge (0.006 per sample) crosses the threshold many
    times per edge; the hysteresis (a tenth of the range) keeps one pulse per revolution,
    timed to within noise / slope ≈ 1.6 ms."""
    t = times(1.0)
    noise = 0.05 * np.random.default_rng(0).standard_normal(t.size)
    tacho = np.sin(2 * np.pi * 5.0 * t - 0.5) + noise
    pulses = tacho_pulse_times(tacho, FS)
    np.testing.assert_allclose(pulses, (np.arange(5) + 0.5 / (2 * np.pi)) / 5.0, atol=5e-3)
    assert tacho_pulse_times(tacho, FS, hysteresis=0.0).size > 10


def test_pulses_per_rev_needs_one_revolution_of_pulses():
    t = times(0.5)
    tacho = np.sin(2 * np.pi * 6.0 * t - 0.3)  # 3 pulses
    assert tacho_pulse_times(tacho, FS, pulses_per_rev=2).size == 3
    with pytest.raises(ValueError, match="need at least 5"):
        tacho_pulse_times(tacho, FS, pulses_per_rev=4)
    with pytest.raises(ValueError, match="found 0 tacho pulse"):
        tacho_pulse_times(np.cos(2 * np.pi * 0.5 * t), FS)
    with pytest.raises(ValueError, match="constant"):
        tacho_pulse_times(np.ones(100), FS)
    with pytest.raises(ValueError, match="outside the tacho range"):
        tacho_pulse_times(tacho, FS, threshold=3.0)


def test_order_tracking_turns_a_smeared_ramp_into_a_sharp_order_line():
    """Order 21 of a shaft ramping 10 → 15 Hz sweeps 210 → 315 Hz: in time its energy spreads
    over ~1000 bins; at uniform angle it is one line of its full amplitude."""
    t = times()
    theta = ramp_revolutions(t)
    x = np.cos(2 * np.pi * ORDER * theta)
    raw_peak = amplitude_spectrum(x, FS).amplitude.max()
    tracked = order_track(x, FS, tacho=np.sin(2 * np.pi * theta))
    order, amplitude = tracked.order_spectrum().line(ORDER, 0.1)
    assert order == ORDER
    assert amplitude == pytest.approx(1.0, rel=1e-3)
    assert amplitude > 10 * raw_peak
    assert tracked.n_revolutions == int(theta[-1])
    np.testing.assert_allclose(ramp_revolutions(tracked.times_s), tracked.revolutions, atol=1e-6)


def test_order_tracking_from_speed_and_from_pulses_agree():
    t = times()
    theta = ramp_revolutions(t)
    x = np.cos(2 * np.pi * ORDER * theta) + 0.3 * np.sin(2 * np.pi * 2 * ORDER * theta)
    from_speed = order_track(x, FS, speed_hz=START_HZ + RAMP_HZ_PER_S * t, samples_per_rev=512)
    pulses = ramp_pulse_times(int(theta[-1]) + 1)
    from_pulses = order_track(x, FS, pulse_times=pulses, samples_per_rev=512)
    n = min(from_speed.x.size, from_pulses.x.size)
    np.testing.assert_allclose(from_speed.x[:n], from_pulses.x[:n], atol=1e-4)
    _, second = from_speed.order_spectrum().line(2 * ORDER, 0.1)
    assert second == pytest.approx(0.3, rel=1e-3)


def test_order_tracking_with_several_pulses_per_revolution():
    t = times(4.0)
    theta = ramp_revolutions(t)
    x = np.cos(2 * np.pi * ORDER * theta)
    tracked = order_track(x, FS, tacho=np.sin(2 * np.pi * 4 * theta), pulses_per_rev=4)
    _, amplitude = tracked.order_spectrum().line(ORDER, 0.1)
    assert amplitude == pytest.approx(1.0, rel=1e-3)


# Blocks of 1000 samples make the 10 s ramp (51 200 samples) about fifty blocks: every
# block edge, and the spline margins at the record's ends, are exercised cheaply.
SMALL_BLOCK = 1000


def noisy_ramp_record() -> tuple[np.ndarray, np.ndarray]:
    """The ramp's order-21 line in white noise (content up to fs/2, which the spline
    follows least closely), and the time of each sample."""
    t = times()
    x = np.cos(2 * np.pi * ORDER * ramp_revolutions(t))
    return x + np.random.default_rng(3).standard_normal(t.size), t


def test_tacho_pulses_found_block_by_block_are_those_of_the_whole_record(monkeypatch):
    """Edges and re-arming counted per block, carried across block edges: the same pulses,
    exactly, as in one block, with noise making re-arming decisions at many edges."""
    t = times()
    revolutions = ramp_revolutions(t)
    tacho = np.sin(2 * np.pi * (revolutions - 0.5))  # an edge half-way through each turn
    tacho += 0.05 * np.random.default_rng(1).standard_normal(t.size)
    whole = tacho_pulse_times(tacho, FS)
    monkeypatch.setattr(tsa_module, "_BLOCK_SAMPLES", SMALL_BLOCK)
    np.testing.assert_array_equal(tacho_pulse_times(tacho, FS), whole)
    assert whole.size == round(revolutions[-1])


def test_order_tracking_from_pulses_block_by_block_is_the_whole_record_spline(monkeypatch):
    """Each block's spline built over its span and 32 samples either side gives the spline
    of the whole record (and of the pulses) to rounding: a sample's weight in a cubic
    spline falls by 0.27 per knot, to 6e-19 at 32 knots."""
    x, t = noisy_ramp_record()
    pulses = ramp_pulse_times(int(ramp_revolutions(t[-1])) + 1)
    monkeypatch.setattr(tsa_module, "_BLOCK_SAMPLES", SMALL_BLOCK)
    tracked = order_track(x, FS, pulse_times=pulses)
    times_s = CubicSpline(np.arange(pulses.size), pulses)(tracked.revolutions)
    np.testing.assert_allclose(tracked.times_s, times_s, rtol=0, atol=1e-12)
    whole = CubicSpline(t, x)(times_s)
    np.testing.assert_allclose(tracked.x, whole, rtol=0, atol=1e-10)
    assert tracked.x.size > 40 * SMALL_BLOCK


def test_order_tracking_from_a_speed_block_by_block_is_the_whole_record_spline(monkeypatch):
    """The speed integrated per block (its running total carried) and the angle splined per
    block: the whole-record integral and splines, to rounding. The sums run in another
    order (times differ by ~1e-13 s), which the noise's slope (up to ~π·fs/s) turns into
    ~1e-9 of its RMS in the resampled record."""
    x, t = noisy_ramp_record()
    speed = START_HZ + RAMP_HZ_PER_S * t
    monkeypatch.setattr(tsa_module, "_BLOCK_SAMPLES", SMALL_BLOCK)
    tracked = order_track(x, FS, speed_hz=speed)
    revolutions = cumulative_trapezoid(speed, t, initial=0.0)
    times_s = CubicSpline(revolutions, t)(tracked.revolutions)
    np.testing.assert_allclose(tracked.times_s, times_s, rtol=0, atol=1e-12)
    np.testing.assert_allclose(tracked.x, CubicSpline(t, x)(times_s), rtol=0, atol=1e-8)
    assert tracked.x.size > 40 * SMALL_BLOCK


def test_constant_speed_order_spectrum_matches_the_time_spectrum():
    """At 12.5 Hz exactly, order q is frequency 12.5·q Hz: the same amplitudes, less the
    cubic-spline resampling loss, of order (f/fs)⁴ (≈ 1e-4 at 375 Hz, 5120 Hz)."""
    t = times(4.0)
    x = 0.7 * np.cos(2 * np.pi * 12.5 * 8 * t) + 0.2 * np.cos(2 * np.pi * 12.5 * 30 * t)
    spectrum = order_track(x, FS, speed_hz=12.5).order_spectrum()
    assert spectrum.resolution == pytest.approx(1 / 50)
    assert spectrum.line(8, 0.01)[1] == pytest.approx(0.7, rel=1e-4)
    assert spectrum.line(30, 0.01)[1] == pytest.approx(0.2, rel=1e-4)


def test_order_track_needs_one_angle_source():
    x = np.zeros(1000)
    with pytest.raises(ValueError, match="exactly one"):
        order_track(x, FS)
    with pytest.raises(ValueError, match="exactly one"):
        order_track(x, FS, speed_hz=10.0, pulse_times=[0.0, 0.1])
    with pytest.raises(ValueError, match="one value per sample"):
        order_track(x, FS, speed_hz=np.ones(10))
    with pytest.raises(ValueError, match="positive"):
        order_track(x, FS, speed_hz=0.0)
    with pytest.raises(ValueError, match="outside the record"):
        order_track(x, FS, pulse_times=[0.0, 1.0])
    with pytest.raises(ValueError, match="strictly increasing"):
        order_track(x, FS, pulse_times=[0.1, 0.05, 0.15])
    with pytest.raises(ValueError, match="sampled like x"):
        order_track(x, FS, tacho=np.zeros(10))
    with pytest.raises(ValueError, match="one whole revolution"):
        order_track(x, FS, speed_hz=1.0)


def test_tsa_reduces_white_noise_by_root_n():
    """The average of N revolutions of σ-white noise has RMS σ/√N. Its sample RMS over 512
    points has a relative spread of 1/√(2·512) ≈ 3 %: 12 % is a 4-σ bound."""
    period, n_revs, sigma = 0.1, 100, 1.0
    t = times(period * n_revs)
    periodic = np.sin(2 * np.pi * 3 * t / period) + 0.5 * np.cos(2 * np.pi * 17 * t / period)
    noise = sigma * np.random.default_rng(7).standard_normal(t.size)
    tsa = time_synchronous_average(periodic + noise, FS, period_s=period)
    assert tsa.n_averages == n_revs
    assert tsa.samples_per_rev == 512
    left = np.std(tsa.average - periodic[:512])
    assert left == pytest.approx(sigma / np.sqrt(n_revs), rel=0.12)
    assert np.std(tsa.residual) == pytest.approx(sigma * np.sqrt(1 - 1 / n_revs), rel=0.02)
    np.testing.assert_allclose(tsa.angle_rad[:2], [0.0, 2 * np.pi / 512])


def test_tsa_suppresses_a_non_synchronous_tone():
    """A tone at order q = 10.37 keeps |sin(πNq)| / (N·|sin(πq)|) ≤ 1/(N·sin(0.37π)) of its
    amplitude; a synchronous tone (order 10) is kept whole."""
    period, n_revs = 0.1, 100
    t = times(period * n_revs)
    synchronous = np.cos(2 * np.pi * 10 * t / period)
    tsa = time_synchronous_average(
        synchronous + np.cos(2 * np.pi * 10.37 * t / period), FS, period_s=period
    )
    remnant = np.max(np.abs(tsa.average - synchronous[:512]))
    assert remnant <= 1 / (n_revs * np.sin(0.37 * np.pi)) * 1.01
    spectrum = amplitude_spectrum(tsa.average, FS, window=None)
    assert spectrum.line(10 / period, 1.0)[1] == pytest.approx(1.0, abs=0.02)


def test_tsa_from_a_tacho_follows_a_speed_ramp():
    """Noise averages out with a tacho too, and the order-21 component is kept whole."""
    t = times()
    theta = ramp_revolutions(t)
    x = np.cos(2 * np.pi * ORDER * theta) + np.random.default_rng(2).standard_normal(t.size)
    tsa = time_synchronous_average(x, FS, tacho=np.sin(2 * np.pi * theta), samples_per_rev=256)
    assert tsa.n_averages == int(theta[-1])
    expected = np.cos(ORDER * tsa.angle_rad)
    np.testing.assert_allclose(tsa.average, expected, atol=5 / np.sqrt(tsa.n_averages))
    assert tsa.residual.size == tsa.residual_times_s.size == tsa.n_averages * 256


def test_tsa_needs_two_revolutions():
    t = times(0.15)
    with pytest.raises(ValueError, match="holds 1 whole revolution"):
        time_synchronous_average(np.sin(2 * np.pi * 30 * t), FS, period_s=0.1)
    with pytest.raises(ValueError, match="exactly one of period_s"):
        time_synchronous_average(np.zeros(t.size), FS, period_s=0.1, pulse_times=[0.0, 0.1])
    with pytest.raises(ValueError, match="period_s"):
        time_synchronous_average(np.zeros(t.size), FS, period_s=-1.0)


@settings(max_examples=30, deadline=None)
@given(
    samples_per_rev=st.integers(min_value=8, max_value=200),
    n_revs=st.integers(min_value=2, max_value=12),
    seed=st.integers(min_value=0, max_value=2**32 - 1),
)
def test_tsa_of_an_exactly_periodic_signal_returns_it(samples_per_rev, n_revs, seed):
    """A signal repeating every ``samples_per_rev`` samples is its own synchronous average,
    with nothing left in the residual."""
    one_rev = np.random.default_rng(seed).standard_normal(samples_per_rev)
    x = np.tile(one_rev, n_revs)
    tsa = time_synchronous_average(x, FS, period_s=samples_per_rev / FS)
    assert tsa.n_averages == n_revs
    np.testing.assert_allclose(tsa.average, one_rev, atol=1e-9)
    np.testing.assert_allclose(tsa.residual, 0.0, atol=1e-9)
