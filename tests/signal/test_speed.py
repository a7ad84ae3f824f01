"""Shaft speed without a tacho: multi-order phase demodulation of the mesh lines."""

from __future__ import annotations

import numpy as np
import pytest

from epicycle.signal import frame_speeds, speed_variation, track_speed


def _gear_like(rng, *, wander=None, lattice=False):
    """A drawn record of a shaft whose speed wanders: input 8–30 rev/s, mesh order 20–60
    with up to three harmonics, each with planet-pass sidebands ±1, ±2 carrier orders
    (0.25–0.5) of random sizes, speed wander 1–3 % peak (two sines 0.05–0.5 Hz), SNR of the
    whole −5…10 dB, 3–6 s at 5120, 10 240 or 20 480 Hz. Returns the record, fs, the mean
    speed, the candidate orders and the true speed at every sample."""
    fs = float(rng.choice([5120.0, 10240.0, 20480.0]))
    f0, mesh, carrier = rng.uniform(8, 30), rng.uniform(20, 60), rng.uniform(0.25, 0.5)
    if lattice:  # a planetary mesh: a whole number of carrier orders (z_r teeth on the ring)
        mesh = carrier * round(mesh / carrier)
    t = np.arange(int(rng.uniform(3, 6) * fs)) / fs
    peak = rng.uniform(0.01, 0.03) if wander is None else wander
    wobble = sum(np.sin(2 * np.pi * rng.uniform(0.05, 0.5) * t + rng.uniform(0, 7)) for _ in "ab")
    wobble -= wobble.mean()
    speed = f0 * (1 + peak * wobble / np.max(np.abs(wobble)))
    angle = np.cumsum(speed) / fs
    x, orders = np.zeros_like(t), []
    for k in (1, 2, 3):
        if k * mesh * f0 * 1.05 > 0.4 * fs:
            break
        for m in (-2, -1, 0, 1, 2):
            order = k * mesh + m * carrier
            x += (
                rng.uniform(0.2, 1.0)
                * 0.7**k
                * np.cos(2 * np.pi * order * angle + rng.uniform(0, 7))
            )
            orders.append(order)
    x += rng.normal(0, np.sqrt(np.mean(x**2) / 10 ** (rng.uniform(-5, 10) / 10)), x.size)
    return x, fs, float(np.mean(speed)), orders, speed


def test_the_tracked_speed_follows_a_drawn_speed_profile():
    # measured over 20 such draws: rms error 0.01–0.7 % of the speed (median 0.2 %), from
    # a wander of 1–3 % peak; the first half second at either end is left out (the
    # demodulating filters' edges)
    rng = np.random.default_rng(7)
    errors = []
    while len(errors) < 6:
        x, fs, mean_hz, orders, speed = _gear_like(rng)
        try:
            track = track_speed(x, fs, speed_hz=mean_hz, orders=orders)
        except ValueError:  # no order clear of its sidebands at this speed: no claim made
            continue
        inner = slice(int(0.5 * fs), -int(0.5 * fs))
        tracked = track.speed_at(np.arange(speed.size) / fs)
        errors.append(np.sqrt(np.mean((tracked[inner] - speed[inner]) ** 2)) / mean_hz)
        # the wander itself is 1-3 %: tracking takes out most of it
        assert errors[-1] < 0.01
    assert np.median(errors) < 0.005


def test_a_constant_speed_is_tracked_as_constant():
    x, fs, mean_hz, orders, _ = _gear_like(np.random.default_rng(3), wander=0.0)
    track = track_speed(x, fs, speed_hz=mean_hz, orders=orders)
    assert track.variation < 0.005
    assert track.mean_speed_hz == pytest.approx(mean_hz, rel=1e-3)


def test_frame_speeds_see_a_speed_that_moves():
    x, fs, mean_hz, orders, speed = _gear_like(np.random.default_rng(5), wander=0.03)
    times, speeds = frame_speeds(x, fs, speed_hz=mean_hz, orders=orders)
    truth = np.interp(times, np.arange(speed.size) / fs, speed)
    # frames of 0.5 s average the speed over each: the range they show is the frames'
    assert np.ptp(speeds) > 0.5 * np.ptp(truth) > 0.01 * mean_hz
    assert np.sqrt(np.mean((speeds - truth) ** 2)) / mean_hz < 0.01


def test_frames_on_a_planetary_lattice_do_not_lock_a_sideband_off():
    # at a speed 1/z_r higher every k·f_m + m·f_c lands on k·f_m + (m + k)·f_c: the
    # shifted lattice fits the lines as well as the true one, and only the stated mean
    # speed tells them apart
    rng = np.random.default_rng(11)
    for _ in range(6):
        x, fs, mean_hz, orders, speed = _gear_like(rng, lattice=True)
        times, speeds = frame_speeds(x, fs, speed_hz=mean_hz, orders=orders)
        truth = np.interp(times, np.arange(speed.size) / fs, speed)
        # a sideband off would be 1/z_r = 0.42–2.5 % all along (measured over 10 draws:
        # 0.03–0.33 % rms, against wanders of 2.7–5.3 % peak to peak)
        assert np.sqrt(np.mean((speeds - truth) ** 2)) / mean_hz < 0.004


def test_the_speed_is_seen_to_move_only_when_it_moves():
    # drawn records, half at a constant speed and half wandering by 1-3 % peak: a moving
    # speed's seen frames range over more than 0.4 %, a constant one's under it
    rng = np.random.default_rng(21)
    for k in range(12):
        wander = 0.0 if k % 2 else None
        x, fs, mean_hz, orders, _ = _gear_like(rng, wander=wander)
        try:
            moves = speed_variation(x, fs, speed_hz=mean_hz, orders=orders)
        except ValueError:  # no order clear of its sidebands at this speed
            continue
        if wander == 0.0:
            assert moves.spread < 0.004
        elif np.sum(moves.seen) >= 3:
            assert moves.spread > 0.004


def test_frames_of_noise_alone_are_not_seen():
    x = np.random.default_rng(4).normal(size=int(40 * 5120.0))
    moves = speed_variation(x, 5120.0, speed_hz=11.7, orders=[14.4, 28.8, 43.2, 57.6, 15.6])
    assert not np.any(moves.seen)
    assert moves.spread == 0.0


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"speed_hz": -1.0, "orders": [31]}, "speed_hz"),
        ({"speed_hz": 10.0, "orders": []}, "orders"),
        ({"speed_hz": 10.0, "orders": [31], "max_deviation": 0.7}, "max_deviation"),
        ({"speed_hz": 10.0, "orders": [400]}, "0.45 fs"),
    ],
)
def test_bad_requests(kwargs, says):
    x = np.random.default_rng(0).normal(size=5120)
    with pytest.raises(ValueError, match=says):
        track_speed(x, 1024.0, **kwargs)
