"""Separation: cepstral pre-whitening, linear-prediction and synchronous residuals."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, resample, sosfiltfilt
from scipy.stats import kurtosis

from epicycle.signal import (
    cepstral_prewhitening,
    envelope,
    linear_prediction_residual,
    synchronous_residual,
)

FS = 10_000.0


def mesh_and_impulses(seed: int = 0, n: int = 30_000):
    """Three mesh harmonics 30 dB over ringing impulses 0.1 s apart (±2 ms), and noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / FS
    mesh = sum(a * np.cos(2 * np.pi * k * 310.0 * t + k) for k, a in ((1, 1.0), (2, 0.6), (3, 0.3)))
    starts = np.arange(0.05, n / FS - 0.06, 0.1)
    starts = starts + rng.uniform(-0.002, 0.002, starts.size)
    impulses = np.zeros(n)
    for start in starts:
        index = np.searchsorted(t, start)
        lag = t[index : index + 400] - start
        impulses[index : index + 400] += np.exp(-600 * lag) * np.sin(2 * np.pi * 3000 * lag)
    impulses *= 0.03 * np.sqrt(np.mean(mesh**2) / np.mean(impulses**2))
    return mesh + impulses + 1e-3 * rng.standard_normal(n), starts


def test_the_spectrum_is_flat_and_keeps_the_records_phase():
    x, _ = mesh_and_impulses()
    y = cepstral_prewhitening(x, FS)
    X, Y = np.fft.rfft(x), np.fft.rfft(y)
    assert abs(Y[0]) < 1e-9 * abs(Y[1:]).max()
    np.testing.assert_allclose(np.abs(Y[1:]), np.sqrt(x.size), rtol=1e-9)
    np.testing.assert_allclose(
        np.exp(1j * np.angle(Y[1:])), np.exp(1j * np.angle(X[1:])), atol=1e-9
    )
    assert np.mean(y**2) == pytest.approx(1.0, rel=1e-3)


def test_the_impulses_under_the_mesh_come_out():
    x, starts = mesh_and_impulses()
    assert kurtosis(x, fisher=False) < 3.0  # the mesh hides the impulses: below Gaussian
    y = cepstral_prewhitening(x, FS)
    assert kurtosis(y, fisher=False) > 10.0
    env = envelope(y)
    for start in starts:  # the envelope peaks within 1 ms of every impulse
        window = slice(int((start - 0.02) * FS), int((start + 0.02) * FS))
        peak = (np.argmax(env[window]) + window.start) / FS
        assert abs(peak - start) < 1e-3


def test_a_band_keeps_only_its_bins_and_axes_are_independent():
    x = np.random.default_rng(1).normal(size=(3, 4096))
    y = cepstral_prewhitening(x, FS, band=(1000.0, 2000.0), axis=1)
    freqs = np.fft.rfftfreq(4096, 1 / FS)
    spectrum = np.abs(np.fft.rfft(y, axis=1))
    outside = (freqs < 1000.0) | (freqs > 2000.0)
    assert spectrum[:, outside].max() < 1e-9 * spectrum.max()
    for row in range(3):
        np.testing.assert_allclose(y[row], cepstral_prewhitening(x[row], FS, band=(1000.0, 2000.0)))
    np.testing.assert_allclose(cepstral_prewhitening(x.T, axis=0), cepstral_prewhitening(x).T)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"band": (10.0, 100.0)}, "fs is required"),
        ({"fs": FS, "band": (100.0, 10.0)}, "band must satisfy"),
        ({"fs": FS, "band": (0.0, 6000.0)}, "band must satisfy"),
        ({"fs": FS, "band": "wide"}, "band must be a pair"),
        ({"fs": -1.0}, "fs must be a positive"),
    ],
)
def test_bad_arguments_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cepstral_prewhitening(np.ones(64) + np.arange(64), **kwargs)


@pytest.mark.parametrize("block", [1000, 4096, None])
def test_the_predictor_summed_block_by_block_is_the_one_of_its_definition(monkeypatch, block):
    """The autocorrelation and the prediction-error filter are taken block by block (direct
    sums would cost the record's length times the order: minutes at 1 MHz); whatever the
    blocks, the residual is that of the biased autocorrelation's lags summed directly, the
    Yule-Walker predictor and the filter applied sample by sample, to rounding."""
    import importlib

    from scipy.linalg import solve_toeplitz
    from scipy.signal import lfilter

    separation = importlib.import_module("epicycle.signal.separation")
    if block is not None:  # several blocks of a short record, as a long one has
        monkeypatch.setattr(separation, "_block_samples", lambda order: block)
    x, _ = mesh_and_impulses()
    order = round(0.005 * FS)
    centred = x - x.mean()
    lags = np.array([np.dot(centred[: x.size - k], centred[k:]) for k in range(order + 1)])
    predictor = solve_toeplitz(lags[:-1], lags[1:])
    expected = lfilter(np.concatenate(([1.0], -predictor)), [1.0], centred)
    expected[:order] = 0.0
    residual = linear_prediction_residual(x, FS, memory_s=0.005)
    np.testing.assert_allclose(residual, expected, rtol=0, atol=1e-9 * np.max(np.abs(x)))


def test_a_complex_record_is_refused():
    with pytest.raises(ValueError, match="real signal"):
        cepstral_prewhitening(np.ones(64, dtype=complex))


def test_the_prediction_residual_loses_the_mesh_and_keeps_the_impulses():
    x, starts = mesh_and_impulses()
    e = linear_prediction_residual(x, FS, memory_s=0.005)
    freqs = np.fft.rfftfreq(x.size, 1 / FS)
    mesh_bins = [np.argmin(np.abs(freqs - k * 310.0)) for k in (1, 2, 3)]
    before = np.abs(np.fft.rfft(x))[mesh_bins] / np.std(x)
    after = np.abs(np.fft.rfft(e))[mesh_bins] / np.std(e)
    assert np.all(after < 0.03 * before)  # the mesh lines lose 30 dB against the rest
    assert kurtosis(e, fisher=False) > 10.0
    env = envelope(e)
    for start in starts:  # the envelope peaks within 1 ms of every impulse, as before
        window = slice(int((start - 0.02) * FS), int((start + 0.02) * FS))
        peak = (np.argmax(env[window]) + window.start) / FS
        assert abs(peak - start) < 1e-3


def test_an_exactly_periodic_train_survives_prediction_but_not_prewhitening():
    # a gear fault is locked to the shafts: its impulses repeat exactly, a set of lines
    # that pre-whitening flattens with the mesh's; a short predictor cannot foretell them
    n = 30_000
    t = np.arange(n) / FS
    mesh = sum(a * np.cos(2 * np.pi * k * 310.0 * t + k) for k, a in ((1, 1.0), (2, 0.6), (3, 0.3)))
    impulses = np.zeros(n)
    impulses[500::1000] = 0.3
    x = mesh + impulses + 0.01 * np.random.default_rng(0).normal(size=n)
    assert kurtosis(cepstral_prewhitening(x, FS), fisher=False) < 6.0
    assert kurtosis(linear_prediction_residual(x, FS, memory_s=0.005), fisher=False) > 50.0


@pytest.mark.parametrize(
    ("fs", "memory_s", "match"),
    [
        (FS, 0.0001, "memory_s must give at least 2 samples"),
        (FS, 1.0, "less than a tenth of the record"),
        (FS, float("nan"), "memory_s must give"),
        (0.0, 0.01, "fs must be a positive"),
    ],
)
def test_bad_prediction_arguments_are_named(fs, memory_s, match):
    with pytest.raises(ValueError, match=match):
        linear_prediction_residual(np.random.default_rng(0).normal(size=4000), fs,
                                   memory_s=memory_s)  # fmt: skip


def test_prediction_needs_a_one_dimensional_varying_record():
    with pytest.raises(ValueError, match="1-D record"):
        linear_prediction_residual(np.ones((2, 4000)), FS)
    with pytest.raises(ValueError, match="constant"):
        linear_prediction_residual(np.ones(4000), FS)


def test_the_synchronous_residual_removes_what_repeats_at_each_period_and_keeps_the_rest():
    # two "stages" repeating every 31.7 ms and 45.3 ms (non-whole samples per period) with
    # sharp harmonics up to 0.4 fs, over the impulse train of mesh_and_impulses (0.1 s ± 2 ms)
    x, _ = mesh_and_impulses(seed=3)
    t = np.arange(x.size) / FS
    periodic = sum(
        np.cos(2 * np.pi * k * t / period + k) / k
        for period in (0.0317, 0.0453)
        for k in range(1, int(0.4 * FS * period))
    )
    e = synchronous_residual(x + periodic, FS, periods_s=(0.0317, 0.0453))
    kept = synchronous_residual(x, FS, periods_s=(0.0317, 0.0453))
    # one sweep: each period's average also held a little of the other's (-32 dB here)
    assert np.mean((e - kept) ** 2) < 1e-3 * np.mean(periodic**2)
    # what does not repeat stays (the impulses lose only their own average over the periods)
    assert np.mean((kept - x) ** 2) < 0.05 * np.mean(x**2)


def resampled_synchronous_residual(x: np.ndarray, fs: float, periods_s: tuple[float, ...]):
    """The synchronous residual by its definition through resampling: for each period P the
    record resampled (band-limited, by FFT) to S = ceil(P·fs) samples a period, its whole
    periods averaged, the average repeated and subtracted, and the result resampled back."""
    out = x - x.mean()
    for period in periods_s:
        per_period = int(np.ceil(period * fs))
        y = resample(out, round(x.size * per_period / (period * fs)))
        whole = (y.size // per_period) * per_period
        y -= np.resize(y[:whole].reshape(-1, per_period).mean(axis=0), y.size)
        out = resample(y, x.size)
    return out


@pytest.mark.parametrize("top", [0.3, 0.45])
def test_the_synchronous_residual_is_the_residual_of_the_resampled_records_average(top):
    # on a band-limited record (periodic parts and noise below top·fs), where resampling is
    # exact, the block-wise Fourier series and the whole-record resampling agree to 1e-7 of
    # the periodic part at every sample, the ends too (2e-9 measured)
    rng = np.random.default_rng(5)
    t = np.arange(30_000) / FS
    periodic = sum(
        np.cos(2 * np.pi * k * t / period + k) / k
        for period in (0.0317, 0.0453)
        for k in range(1, int(top * FS * period))
    )
    noise = sosfiltfilt(butter(8, 2 * top, output="sos"), rng.standard_normal(t.size))
    x = periodic + 0.3 * noise
    e = synchronous_residual(x, FS, periods_s=(0.0317, 0.0453))
    reference = resampled_synchronous_residual(x, FS, (0.0317, 0.0453))
    assert np.max(np.abs(e - reference)) < 1e-7 * np.sqrt(np.mean(periodic**2))


def test_a_period_the_record_cannot_average_is_refused():
    x, _ = mesh_and_impulses()
    with pytest.raises(ValueError, match="periods_s"):
        synchronous_residual(x, FS, periods_s=(1.0,))  # 3 s record: 3 periods, 4 needed
    with pytest.raises(ValueError, match="periods_s"):
        synchronous_residual(x, FS, periods_s=(-0.1,))
