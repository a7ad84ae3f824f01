"""Impulse-pair detection: period and interval of repeating close impulse pairs."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from epicycle.signal import envelope, impulses
from epicycle.signal.impulses import find_impulse_pairs

FS = 5120.0


def _train(period, interval, duration, *, drop=0.0, extra=0.0, jitter=0.0, seed=0, ratio=0.6):
    """Envelope-like signal: decaying bursts at pair times, noise floor, dropouts, extras."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(duration * FS)) / FS
    env = 0.05 * np.abs(rng.normal(size=t.size))
    burst = np.exp(-np.arange(40) / 6.0)
    starts = [0.013 + k * period for k in range(int(duration / period) + 1)]
    events = [(s, 1.0) for s in starts] + [(s + interval, ratio) for s in starts]
    events = [(s + rng.normal(0, jitter), h) for s, h in events if rng.random() >= drop]
    events += [(rng.uniform(0, duration), rng.uniform(0.5, 1.0))
               for _ in range(int(extra * len(starts)))]  # fmt: skip
    for s, h in events:
        i = int(s * FS)
        if 0 <= i < t.size - burst.size:
            env[i : i + burst.size] += h * burst
    return env


def _ringing_pairs(rng):
    """A drawn record of ringing impulse pairs and its envelope: period 50–200 ms,
    interval 10–45 % of it, timing scatter 0–1 % of the period per impulse, a slow speed
    wander 0–3 % (0.05–0.5 Hz), ringing decay 0.5–10 ms at 0.8–1.9 kHz, second impulse
    0.3–1 of the first, 8–20 periods, impulse SNR −5…15 dB. Returns the envelope, the
    period and the interval at the mean speed."""
    period = rng.uniform(0.05, 0.2)
    interval = period * rng.uniform(0.1, 0.45)
    duration = rng.integers(8, 21) * period + 0.5
    jitter = rng.uniform(0, 0.01) * period
    wander, wander_hz = rng.uniform(0, 0.03), rng.uniform(0.05, 0.5)
    decay, resonance = rng.uniform(0.5e-3, 10e-3), rng.uniform(800, 1900)
    t = np.arange(int(duration * FS)) / FS
    speed = 1 + wander * np.sin(2 * np.pi * wander_hz * t + rng.uniform(0, 2 * np.pi))
    angle_time = np.cumsum(speed - speed.mean() + 1) / FS  # time a constant speed would take
    cycles = np.arange(int(angle_time[-1] / period) + 1) * period + 0.01
    x = np.zeros_like(t)
    ring = int(8 * decay * FS)
    for offset, size in ((0.0, 1.0), (interval, rng.uniform(0.3, 1.0))):
        times = np.interp(cycles + offset, angle_time, t)
        for when in times + rng.normal(0, jitter, times.size):
            i = int(np.ceil(when * FS))
            if i + ring < t.size:
                lag = t[i : i + ring] - when
                x[i : i + ring] += size * np.exp(-lag / decay) * np.sin(2 * np.pi * resonance * lag)
    x += rng.normal(0, np.sqrt(np.mean(x**2) / 10 ** (rng.uniform(-5, 15) / 10)), x.size)
    return envelope(x, FS, band=(resonance - 600, resonance + 600)), period, interval


def _noise_envelope(rng):
    """The envelope of band-passed white noise (1.2 kHz wide around 0.8–1.9 kHz) of 8–20
    periods, and the period (50–260 ms) to search for in it."""
    period = rng.uniform(0.05, 0.26)
    n = int((rng.integers(8, 21) + 0.5) * period * FS)
    centre = rng.uniform(800.0, 1900.0)
    return envelope(rng.normal(size=n), FS, band=(centre - 600, centre + 600)), period


@pytest.mark.parametrize(
    ("period", "interval"), [(0.125, 0.0595), (0.1154, 0.0213), (0.1154, 0.0358)]
)
def test_clean_pairs(period, interval):
    pairs = find_impulse_pairs(_train(period, interval, 2.0), FS, period_range_s=(0.08, 0.16))
    assert pairs.period_s == pytest.approx(period, abs=5e-4)
    assert pairs.interval_s == pytest.approx(interval, abs=4e-4)


def test_robust_to_missing_and_extra_impulses_and_jitter():
    # a third of the impulses missing, one stray impulse per period, 0.3 ms jitter
    env = _train(0.1154, 0.0358, 4.0, drop=0.33, extra=1.0, jitter=3e-4, seed=2)
    pairs = find_impulse_pairs(env, FS, period_range_s=(0.08, 0.16))
    assert pairs.period_s == pytest.approx(0.1154, abs=5e-4)
    assert pairs.interval_s == pytest.approx(0.0358, abs=1e-3)
    assert pairs.interval_std_s < 1e-3


@pytest.mark.parametrize("seed", range(6))
def test_a_one_percent_scatter_of_every_impulse_keeps_the_interval(seed):
    # issue #12: with 1 % of the period of scatter (1.15 ms) the interval was 0.5–2 ms off
    # while stated to ±0.01 ms; now it is within its stated 3σ, and that σ is honest
    env = _train(0.1154, 0.0358, 4.0, jitter=0.01 * 0.1154, seed=seed)
    pairs = find_impulse_pairs(env, FS, period_range_s=(0.1, 0.13))
    assert pairs.period_s == pytest.approx(0.1154, abs=1e-3)
    assert abs(pairs.interval_s - 0.0358) < 3 * pairs.interval_std_s
    # the spread measured is the lag's: √2 × the scatter of each impulse, within the noise
    # of a spread measured from eight blocks
    assert 0.4 < pairs.scatter_s / (np.sqrt(2) * 0.01 * 0.1154) < 2.0


def test_the_stated_uncertainty_covers_the_true_interval():
    # drawn over wide ranges (see _ringing_pairs): the stated 1σ holds the true interval in
    # about 68 % of the draws, 2σ in about 95 % (binomial 1σ of 80 draws: ±5 %)
    rng = np.random.default_rng(12)
    z = []
    while len(z) < 80:
        env, period, interval = _ringing_pairs(rng)
        try:
            pairs = find_impulse_pairs(env, FS, period_range_s=(0.85 * period, 1.15 * period))
        except ValueError:  # nothing stands out of the noise: no claim made
            continue
        z.append((pairs.interval_s - interval) / pairs.interval_std_s)
    z = np.abs(np.array(z))
    assert 0.58 <= np.mean(z < 1) <= 0.85
    assert np.mean(z < 2) >= 0.88


def test_a_slow_speed_wander_moves_the_impulses_but_not_the_interval():
    # ±2 % at 0.2 Hz moves the impulses by ±16 ms from a constant-speed grid over the
    # record; the interval inside a pair changes by 2 % of 35.8 ms, 0.7 ms at most
    period, interval = 0.1154, 0.0358
    t = np.arange(int(6.0 * FS)) / FS
    angle_time = t - 0.02 / (2 * np.pi * 0.2) * np.cos(2 * np.pi * 0.2 * t)
    rng = np.random.default_rng(3)
    env = 0.05 * np.abs(rng.normal(size=t.size))
    burst = np.exp(-np.arange(40) / 6.0)
    cycles = np.arange(int(angle_time[-1] / period)) * period + 0.02
    for offset, size in ((0.0, 1.0), (interval, 0.6)):
        for when in np.interp(cycles + offset, angle_time, t):
            i = int(when * FS)
            env[i : i + burst.size] += size * burst[: t.size - i]
    pairs = find_impulse_pairs(env, FS, period_range_s=(0.1, 0.13))
    assert pairs.interval_s == pytest.approx(interval, abs=max(3 * pairs.interval_std_s, 4e-4))


def test_a_given_period_is_used_as_it_is():
    env = _train(0.125, 0.0595, 2.0)
    pairs = find_impulse_pairs(env, FS, period_s=0.1251, period_std_s=1e-4)
    assert (pairs.period_s, pairs.period_std_s) == (0.1251, 1e-4)
    assert pairs.interval_s == pytest.approx(0.0595, abs=4e-4)


def test_the_first_impulse_is_the_one_before_the_short_gap():
    pairs = find_impulse_pairs(_train(0.125, 0.0595, 2.0), FS, period_range_s=(0.08, 0.16))
    # the onset of the first burst, within the onset smoothing
    assert pairs.first_phase_s == pytest.approx(0.013, abs=1e-3)
    assert pairs.complement_s == pytest.approx(0.125 - 0.0595, abs=5e-4)


@pytest.mark.slow
def test_simulated_li2017_missing_tooth_on_p2r(li2017):
    from epicycle.dynamics.integrate import simulate
    from epicycle.gearset.faults import parse_fault

    response = simulate(li2017, 1.2, faults=[parse_fault("missing_tooth:p2r_1", li2017)],
                        noise_snr_db=0.0, seed=1)  # fmt: skip
    env = envelope(response.channel("rot_acc:r"), response.fs_hz, band=(1000.0, 2400.0))
    pairs = find_impulse_pairs(env, response.fs_hz, period_range_s=(0.09, 0.14))
    timing = li2017.planet_fault_timing["p2r"]
    assert pairs.period_s == pytest.approx(timing.period_s, abs=5e-4)
    assert pairs.interval_s == pytest.approx(timing.interval_s, abs=1.5e-3)


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"period_range_s": (0.2, 0.1)}, "0 < low < high"),
        ({"period_range_s": (0.5, 0.9)}, "too short"),
        ({}, "period_range_s .* or period_s"),
        ({"period_s": -0.1}, "positive duration"),
    ],
)
def test_bad_requests(kwargs, says):
    with pytest.raises(ValueError, match=says):
        find_impulse_pairs(_train(0.125, 0.05, 1.0), FS, **kwargs)


def test_bad_signals():
    with pytest.raises(ValueError, match="constant"):
        find_impulse_pairs(np.ones(5000), FS, period_range_s=(0.05, 0.1))
    with pytest.raises(ValueError, match="NaN"):
        find_impulse_pairs(np.full(5000, np.nan), FS, period_range_s=(0.05, 0.1))
    noise = np.abs(np.random.default_rng(0).normal(size=20000))
    with pytest.raises(ValueError, match="no interval stands out"):
        find_impulse_pairs(noise, FS, period_range_s=(0.05, 0.1))


def test_a_strike_s_own_echo_is_not_taken_for_the_second_strike():
    # each strike rings again 4.3 ms later (a contact start and the mesh after it); the
    # real second strike, 35 ms on, is weaker than that echo
    period, interval = 0.125, 0.035
    env = _train(period, 0.0043, 2.0, ratio=0.8) + _train(period, interval, 2.0, ratio=0.4)
    fooled = find_impulse_pairs(env, FS, period_range_s=(0.1, 0.15))
    assert fooled.interval_s == pytest.approx(0.0043, abs=4e-4)
    pairs = find_impulse_pairs(env, FS, period_range_s=(0.1, 0.15), min_interval_s=0.0135)
    assert pairs.interval_s == pytest.approx(interval, abs=1e-3)
    with pytest.raises(ValueError, match="min_interval_s"):
        find_impulse_pairs(env, FS, period_range_s=(0.1, 0.15), min_interval_s=0.06)


def test_a_second_strike_several_times_weaker_than_the_first_is_found():
    # epicycle's own records strike a second time 2-8x weaker than the first (issue #12):
    # drawn periods, intervals and ratios in a noise floor that hides most single weak
    # strikes; what is found is right, and most are found
    rng = np.random.default_rng(5)
    found = 0
    for seed in range(20):
        period, ratio = rng.uniform(0.06, 0.2), rng.uniform(1 / 8, 1 / 2)
        interval, duration = period * rng.uniform(0.15, 0.45), 12 * period + 0.5
        env = _train(period, interval, duration, ratio=ratio, jitter=0.002 * period, seed=seed)
        env += 0.3 * np.abs(rng.normal(size=env.size))
        try:
            pairs = find_impulse_pairs(env, FS, period_range_s=(0.85 * period, 1.15 * period))
        except ValueError:
            continue
        found += 1
        assert abs(pairs.interval_s - interval) < 3 * pairs.interval_std_s + 3e-4
    assert found >= 10


def test_band_passed_noise_seldom_shows_a_pair():
    # the null between the period's harmonics keeps false pairs at about 1 % (the benchmark
    # measures it on 400 draws); of 30 draws at most two (binomial, 1 %: P(3 or more) = 0.3 %)
    rng = np.random.default_rng(20)
    reported = 0
    for _ in range(30):
        env, period = _noise_envelope(rng)
        try:
            find_impulse_pairs(env, FS, period_range_s=(0.85 * period, 1.15 * period))
        except ValueError as exc:
            assert "no interval stands out" in str(exc)
            continue
        reported += 1
    assert reported <= 2


def _peak_bytes(env):
    tracemalloc.start()
    try:
        find_impulse_pairs(env, FS, period_s=0.0769, min_interval_s=0.005)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_the_search_s_memory_grows_only_by_a_float32_copy_of_the_envelope(monkeypatch):
    # a 1-hour record must fit in memory (issue #14): blocks handled in chunks, so that
    # beyond its float32 onset signal (4 bytes a sample) the search takes what a chunk
    # takes; chunks made small here so that short records show it
    monkeypatch.setattr(impulses, "CHUNK_SAMPLES", 1 << 12)
    monkeypatch.setattr(impulses, "SPECTRUM_SEGMENT_SAMPLES", 1 << 13)
    rng = np.random.default_rng(0)
    short, long = (np.abs(rng.normal(size=n)) for n in (1 << 16, 1 << 18))
    for env in (short, long):
        env[np.arange(100, env.size - 100, round(0.0769 * FS))] += 20.0
    growth = (_peak_bytes(long) - _peak_bytes(short)) / (long.size - short.size)
    assert growth < 6.0
