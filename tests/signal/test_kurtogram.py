"""Fast kurtogram (Antoni 2007): reference data VOIE1, synthetic faults, noise, layout, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from memory import peak_allocated_bytes
from scipy.io import loadmat
from scipy.signal import firwin, lfilter

from epicycle.signal import Kurtogram, fast_kurtogram, kurtogram_band_signal
from epicycle.signal import kurtogram as kmod
from epicycle.signal.envelope import sporadic_kept
from epicycle.signal.kurtogram import spectral_kurtosis_value

VOIE1 = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "VOIE1.mat"


def burst_train(fs: float, n: int, f_res: float, rate_hz: float, noise: float, seed: int):
    """Periodic decaying resonance bursts (a localised bearing fault) in white noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / fs
    x = np.zeros(n)
    for start in np.round(np.arange(0.0, n / fs, 1.0 / rate_hz) * fs).astype(int):
        tt = t[start:] - t[start]
        x[start:] += np.exp(-300.0 * tt) * np.sin(2 * np.pi * f_res * tt)
    return x + noise * rng.standard_normal(n)


def reference_filters() -> tuple[np.ndarray, ...]:
    """Antoni's h, g, h1, h2, h3, written as in his MATLAB code (fir1 = firwin here)."""
    n = np.arange(17)
    h = firwin(17, 0.4) * np.exp(2j * np.pi * n * 0.125)
    k = np.arange(16)
    g = h[15 - k] * (-1.0) ** (k + 1)
    n3 = np.arange(25)
    h1 = firwin(25, 0.4 * 2 / 3) * np.exp(2j * np.pi * n3 * 0.25 / 3)
    return h, g, h1, h1 * np.exp(2j * np.pi * n3 / 6), h1 * np.exp(2j * np.pi * n3 / 3)


def reference_kurtogram_grid(x: np.ndarray, nlevel: int, kurtosis: str) -> np.ndarray:
    """The grid of K_wpQ written the straightforward way: lfilter, decimate, kurtosis."""
    h, g, h1, h2, h3 = reference_filters()

    def kurt(c):
        d = c - c.mean()
        p = np.abs(d) ** 2
        if kurtosis == "classical":
            return np.mean(p**2) / np.mean(p) ** 2 - (2.0 if np.iscomplexobj(c) else 3.0)
        return np.mean(p) / np.mean(np.sqrt(p)) ** 2 - (1.27 if np.iscomplexobj(c) else 1.57)

    x = x - x.mean()
    ncols = 3 * 2**nlevel
    grid = np.zeros((2 * nlevel, ncols))
    grid[0] = kurt(x)
    nodes = [x]
    for level in range(nlevel):
        if level <= nlevel - 2:
            values = [kurt(lfilter(f, 1, c)[2::3][16:]) for c in nodes for f in (h1, h2, h3)]
            grid[2 * level + 2] = np.repeat(values, ncols // len(values))
        children = []
        for c in nodes:
            a = lfilter(h, 1, c)[1::2]
            d = lfilter(g, 1, c)[1::2]
            children += [a, d * (-1.0) ** (np.arange(d.size) + 1)]
        values = [kurt(c[16:] if j % 2 == 0 else c[15:]) for j, c in enumerate(children)]
        grid[2 * level + 1] = np.repeat(values, ncols // len(values))
        nodes = children
    return np.maximum(grid, 0.0)


@pytest.fixture(scope="module")
def voie1() -> np.ndarray:
    if not VOIE1.exists():
        pytest.fail(f"Antoni's test signal is expected at {VOIE1} (shared/ beside the repo)")
    return loadmat(VOIE1)["v1"]


def test_voie1_matches_antoni_reference(voie1):
    fs = 100.0
    assert voie1.shape == (109245, 1)
    kg = fast_kurtogram(voie1, fs, 8)
    assert isinstance(kg, Kurtogram)
    assert kg.grid.shape == (16, 768)
    half_column = fs / 2 / 768 / 2
    assert kg.level == 6
    assert abs(kg.fc_hz - 0.0195 * fs) <= half_column
    assert kg.bw_hz == pytest.approx(fs * 2.0**-7)
    assert kg.kmax == pytest.approx(kg.grid.max())
    assert kg.kmax == pytest.approx(4.523, abs=1e-3)  # regression value of this implementation
    # the complex envelope of the selected band has exactly that kurtosis (binary level)
    c = kg.band_signal(voie1)
    assert np.iscomplexobj(c)
    assert c.size == pytest.approx(voie1.size / 2**6, abs=20)
    assert spectral_kurtosis_value(c) == pytest.approx(kg.kmax, rel=1e-12)
    # robust variant ('kurt1') picks the same band on this signal
    kr = fast_kurtogram(voie1, fs, 8, kurtosis="robust")
    assert (kr.level, kr.band_index) == (kg.level, kg.band_index)
    assert 0 < kr.kmax < kg.kmax


def test_layout_levels_and_frequencies():
    rng = np.random.default_rng(3)
    nlevel = 4
    kg = fast_kurtogram(rng.standard_normal(2**12), 1000.0, nlevel)
    np.testing.assert_allclose(np.round(kg.levels, 1), [0, 1, 1.6, 2, 2.6, 3, 3.6, 4], atol=1e-12)
    assert kg.levels[2] == pytest.approx(np.log2(3))
    ncols = 3 * 2**nlevel
    assert kg.frequencies_hz.shape == (ncols,)
    np.testing.assert_allclose(np.diff(kg.frequencies_hz), 500.0 / ncols)
    assert kg.frequencies_hz[0] == pytest.approx(500.0 / ncols / 2)
    # every band of a level is a block of equal values of width ncols / 2**level
    for row, level in enumerate(kg.levels):
        nbands = round(2**level)
        blocks = kg.grid[row].reshape(nbands, ncols // nbands)
        np.testing.assert_array_equal(blocks, blocks[:, :1].repeat(blocks.shape[1], axis=1))
    assert np.all(kg.grid >= 0)


def test_filters_are_quasi_analytic():
    def gain(b, f):  # frequency response at normalised frequency f (cycles/sample)
        return abs(np.sum(b * np.exp(-2j * np.pi * f * np.arange(b.size))))

    # h keeps [0, 1/4] and g keeps [1/4, 1/2] (about -0.4 dB at the band edges, Antoni's
    # overlapping "quasi-analytic" design); 3/8 away from the centre both reject below 1 %,
    # in particular the negative frequencies for h.
    assert gain(kmod._H, 0.125) == pytest.approx(1.0, abs=0.01)
    assert gain(kmod._H, 0.0) == pytest.approx(gain(kmod._H, 0.25), abs=1e-9)
    assert gain(kmod._H, 0.0) > 0.9
    assert gain(kmod._H, -0.25) < 0.01
    assert gain(kmod._G, 0.375) == pytest.approx(1.0, abs=0.01)
    assert gain(kmod._G, 0.0) < 0.01
    for filt, centre in ((kmod._H1, 1 / 12), (kmod._H2, 3 / 12), (kmod._H3, 5 / 12)):
        assert gain(filt, centre) == pytest.approx(1.0, abs=0.01)
        assert gain(filt, centre - 1 / 12) > 0.9  # band edges
        assert gain(filt, centre + 1 / 3) < 0.01
    assert (kmod._H.size, kmod._G.size, kmod._H1.size) == (17, 16, 25)


@pytest.mark.parametrize("level", [1, 2, 3, 4, np.log2(3), 1 + np.log2(3), 2.6])
def test_tree_bands_are_in_frequency_order(level):
    """A tone at 0.3·fs has the most power in the band whose range contains it."""
    fs, f0, n = 1.0, 0.3, 2**13
    x = np.cos(2 * np.pi * f0 * np.arange(n))
    exact = np.floor(level) + np.log2(3) - 1 if level % 1 else level
    nbands = round(2**exact)
    power = [np.mean(np.abs(kurtogram_band_signal(x, level, i)) ** 2) for i in range(nbands)]
    bw = fs * 2.0 ** (-exact - 1)
    assert int(np.argmax(power)) == int(f0 // bw)


def test_burst_train_band_contains_resonance():
    fs, f_res = 20_000.0, 3_000.0
    x = burst_train(fs, 2**15, f_res, rate_hz=13.0, noise=0.3, seed=1)
    for kind in ("classical", "robust"):
        kg = fast_kurtogram(x, fs, 6, kurtosis=kind)
        assert kg.fc_hz - kg.bw_hz / 2 <= f_res <= kg.fc_hz + kg.bw_hz / 2, kind
        assert kg.level >= 2
    kg = fast_kurtogram(x, fs, 6)
    assert kg.kmax > 3.0
    env = np.abs(kg.band_signal(x))
    assert env.size == pytest.approx(x.size * kg.bw_hz * 2 / fs, rel=0.05)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_white_noise_has_small_kmax(seed):
    # For n complex Gaussian samples the classical estimate has mean ≈ 0 and standard deviation
    # ≈ 2/√n; the finest level has n = N/2**nlevel samples per band. With a few hundred bands in
    # the grid its maximum stays below 6 standard deviations (observed ≈ 3.5σ on average).
    n, nlevel = 2**16, 6
    x = np.random.default_rng(seed).standard_normal(n)
    sigma = 2.0 / np.sqrt(n / 2**nlevel)
    kg = fast_kurtogram(x, 1.0, nlevel)
    assert 0.0 <= kg.kmax < 6 * sigma
    assert fast_kurtogram(x, 1.0, nlevel, kurtosis="robust").kmax < 0.1


def test_spectral_kurtosis_values():
    rng = np.random.default_rng(5)
    z = rng.standard_normal(200_000) + 1j * rng.standard_normal(200_000)
    assert spectral_kurtosis_value(z) == pytest.approx(0.0, abs=0.05)
    assert spectral_kurtosis_value(z.real) == pytest.approx(0.0, abs=0.05)
    assert spectral_kurtosis_value(z, "robust") == pytest.approx(4 / np.pi - 1.27, abs=0.01)
    assert spectral_kurtosis_value(np.zeros(10)) == 0.0
    # a sparse impulsive complex signal is strongly kurtic
    spikes = np.zeros(1000, complex)
    spikes[::100] = 1.0
    assert spectral_kurtosis_value(spikes) > 50
    with pytest.raises(ValueError, match="kurtosis"):
        spectral_kurtosis_value(z, "other")  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("x", "fs", "nlevel", "match"),
    [
        (np.array([]), 1.0, 1, "empty"),
        (np.ones(4096), 1.0, 2, "constant"),
        (np.r_[np.nan, np.zeros(4095)], 1.0, 2, "NaN or infinite"),
        (np.r_[np.inf, np.zeros(4095)], 1.0, 2, "NaN or infinite"),
        (np.arange(4096.0), 0.0, 2, "fs must be a positive"),
        (np.arange(4096.0), -1.0, 2, "fs must be a positive"),
        (np.arange(4096.0), np.nan, 2, "fs must be a positive"),
        (np.arange(4096.0), 1.0, 6, r"needs at least 2\*\*\(nlevel\+7\) = 8192 samples"),
        (np.arange(4096.0), 1.0, 0, "nlevel must be an integer >= 1"),
        (np.arange(4096.0), 1.0, 2.5, "nlevel must be an integer"),
        (np.ones((64, 64)), 1.0, 2, "1-D"),
        (np.arange(4096.0) * 1j, 1.0, 2, "real"),
    ],
)
def test_bad_input(x, fs, nlevel, match):
    with pytest.raises(ValueError, match=match):
        fast_kurtogram(x, fs, nlevel)


def test_bad_kurtosis_and_band_args():
    x = np.random.default_rng(0).standard_normal(4096)
    with pytest.raises(ValueError, match="kurtosis"):
        fast_kurtogram(x, 1.0, 2, kurtosis="excess")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="level"):
        kurtogram_band_signal(x, 2.3, 0)
    with pytest.raises(ValueError, match="band_index"):
        kurtogram_band_signal(x, 2, 4)
    msg = fast_kurtogram.__doc__
    assert msg is not None and "2**(nlevel + 7)" in msg


@settings(max_examples=20, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    nlevel=st.integers(1, 5),
    extra=st.integers(0, 3000),
    kurtosis=st.sampled_from(["classical", "robust"]),
)
def test_grid_equals_the_straightforward_filter_bank(seed, nlevel, extra, kurtosis):
    # Any length (odd ones too: the decimations drop a last sample) and a kurtic signal, so the
    # grid holds both near-zero and large values. The kurtosis is a difference of O(1) terms,
    # so the comparison is to 1e-12 of max(1, |value|).
    rng = np.random.default_rng(seed)
    n = 2 ** (nlevel + 7) + extra
    x = rng.standard_normal(n) * (1.0 + 5.0 * (rng.random(n) < 0.01))
    grid = fast_kurtogram(x, 1.0, nlevel, kurtosis=kurtosis).grid
    np.testing.assert_allclose(
        grid, reference_kurtogram_grid(x, nlevel, kurtosis), rtol=1e-12, atol=1e-12
    )


@pytest.mark.parametrize("level", [1, 3, 4, 1 + np.log2(3), 3 + np.log2(3)])
def test_band_signal_equals_the_straightforward_filtering(level):
    h, g, h1, h2, h3 = reference_filters()
    x = np.random.default_rng(7).standard_normal(5001) + 2.0
    exact = np.floor(level) + np.log2(3) - 1 if level % 1 else level
    band_index = round(2**exact) - 2  # the highest band but one: a g, then h's down the tree
    ternary = level % 1 != 0
    depth = int(np.floor(exact)) - 1 if ternary else int(exact)
    binary_index = band_index // 3 if ternary else band_index
    c = x - x.mean()
    for bit in range(depth - 1, -1, -1):
        if (binary_index >> bit) & 1:
            c = lfilter(g, 1, c)[1::2]
            c, discard = c * (-1.0) ** (np.arange(c.size) + 1), 15
        else:
            c, discard = lfilter(h, 1, c)[1::2], 16
    if ternary:
        c, discard = lfilter((h1, h2, h3)[band_index % 3], 1, c)[2::3], 24
    band = kurtogram_band_signal(x, level, band_index)
    np.testing.assert_allclose(band, c[discard:], rtol=0, atol=1e-13 * np.abs(c).max())


def test_filters_are_antoni_filters_as_real_windows_modulated():
    # the kernel filters by demodulating the input and applying each filter's real window
    for taps, reference in zip(
        (kmod._H, kmod._G, kmod._H1, kmod._H2, kmod._H3), reference_filters(), strict=True
    ):
        np.testing.assert_allclose(taps, reference, rtol=0, atol=1e-14)  # rounding of exp
    for filt in kmod._FILTERS:
        assert np.isrealobj(filt.window)


def test_filter_bank_refuses_an_output_of_the_wrong_shape():
    x = np.ones(100)
    with pytest.raises(ValueError, match=r"shape \(2, 50\)"):
        kmod._BINARY_BANK(x, out=np.empty((2, 49), dtype=complex))


def test_the_tree_holds_four_thirds_of_a_complex_value_per_sample_and_no_copy_of_x():
    # one child per depth (N/2 + N/4 + … complex values) and the ternary band being measured
    # (N/3): 16·4/3 ≈ 21 bytes a sample; a copy of x (its mean removed) would add 8, both
    # children per depth 16 more, a complex copy of x for level 0 another 16
    x = np.random.default_rng(0).standard_normal(2**18) + 3.0
    grid = fast_kurtogram(x, 1.0, 6).grid
    peak = peak_allocated_bytes(lambda: fast_kurtogram(x, 1.0, 6))
    assert peak < 22.0 * x.size
    np.testing.assert_allclose(grid, reference_kurtogram_grid(x, 6, "classical"), rtol=1e-12,
                               atol=1e-12)  # fmt: skip


def _ringing_at(x: np.ndarray, fs: float, times_s, size: float, f_hz: float, zeta: float):
    """``x`` with a strike of ``size`` at each of ``times_s`` ringing a mode at ``f_hz``
    (damping ratio ``zeta``)."""
    lag = np.arange(round(5.0 / (zeta * 2 * np.pi * f_hz) * fs)) / fs
    strike = size * np.exp(-zeta * 2 * np.pi * f_hz * lag) * np.sin(2 * np.pi * f_hz * lag)
    for start in np.round(np.asarray(times_s) * fs).astype(int):
        stop = min(start + strike.size, x.size)
        x[start:stop] += strike[: stop - start]
    return x


def test_sporadic_impacts_left_out_leave_the_recurring_trains_band_the_most_impulsive():
    # four large impacts at random times ring 4 kHz, a train of weaker impulses every
    # 0.125 s rings 1.2 kHz: the impacts win the kurtogram; left out at the train's
    # period, the band holding the train's resonance is the most impulsive
    rng = np.random.default_rng(5)
    fs, n = 10_240.0, 2**16
    x = rng.standard_normal(n)
    _ringing_at(x, fs, rng.uniform(0, n / fs, 4), 60.0, 4000.0, 0.02)
    _ringing_at(x, fs, np.arange(0.05, n / fs, 0.125), 4.0, 1200.0, 0.02)
    as_is = fast_kurtogram(x, fs, nlevel=5)
    assert abs(as_is.fc_hz - 4000.0) < as_is.bw_hz / 2
    left_out = fast_kurtogram(x, fs, nlevel=5, recurrence_period_s=0.125)
    assert abs(left_out.fc_hz - 1200.0) < left_out.bw_hz / 2
    assert left_out.kmax > 3.0  # the train is still impulsive, the impacts' bands are not
    assert left_out.kmax < as_is.kmax


@pytest.mark.parametrize("kind", ["classical", "robust"])
def test_a_record_with_nothing_sporadic_keeps_its_kurtogram(kind):
    # a periodic train in noise: nothing rises far over what recurs every period, so the
    # grid is the same number for number
    fs = 20_000.0
    x = burst_train(fs, 2**15, 3_000.0, rate_hz=13.0, noise=0.3, seed=1)
    as_is = fast_kurtogram(x, fs, 5, kurtosis=kind)
    left_out = fast_kurtogram(x, fs, 5, kurtosis=kind, recurrence_period_s=1 / 13.0)
    np.testing.assert_array_equal(left_out.grid, as_is.grid)


@pytest.mark.parametrize("is_complex", [False, True])
def test_a_bands_kurtosis_without_its_sporadic_transients_is_that_of_the_samples_kept(
    is_complex,
):
    # read in place, the kurtosis is the one of the samples sporadic_kept keeps of the
    # band's squared modulus, stretches and all
    rng = np.random.default_rng(3)
    c = rng.standard_normal(20_000) + (1j * rng.standard_normal(20_000) if is_complex else 0.0)
    c[::500] += 6.0  # recurring every 500 samples
    c[[1234, 7777, 15_000]] += 60.0
    c[1235:1240] += 30.0  # an impact's ringing tail
    blanking = kmod._Blanking(period_samples=500.0, outlier_multiple=4.0, samples=c.size)
    keep = sporadic_kept(np.abs(c - 0.3) ** 2, 1.0, 500.0, 4.0)
    assert keep is not None and np.count_nonzero(~keep) == 8
    for kind in ("classical", "robust"):
        expected = spectral_kurtosis_value(c[keep] - 0.3, kind)
        got = kmod._recurrent_kurtosis(c, kind, blanking, offset=0.3)
        assert got == pytest.approx(expected, rel=1e-9)
        assert got < spectral_kurtosis_value(c, kind) / 10


@pytest.mark.parametrize(
    ("period", "multiple", "match"),
    [
        (0.0, 4.0, "recurrence_period_s"),
        (np.nan, 4.0, "recurrence_period_s"),
        (0.1, 0.5, "outlier_multiple"),
    ],
)
def test_bad_recurrence_arguments(period, multiple, match):
    x = np.random.default_rng(0).standard_normal(4096)
    with pytest.raises(ValueError, match=match):
        fast_kurtogram(x, 1000.0, 2, recurrence_period_s=period, outlier_multiple=multiple)


def test_gaussian_noise_significance_does_not_grow_with_the_record_length():
    """The edge bands' kurtosis for noise (about 0.18 at level 1, at any length) is taken
    off before dividing by the estimate's spread: the raw maximum over 2/√n grows as √n
    (past the 10 σ damage gate at 2^18 samples), the significance stays that of a maximum
    of noise (a few σ) at every length."""
    raw, significance = [], []
    for n in (2**14, 2**18):
        kg = fast_kurtogram(np.random.default_rng(3).standard_normal(n), 1.0, nlevel=6)
        raw.append(kg.kmax / (2.0 / np.sqrt(n / 2.0**kg.level)))
        significance.append(kg.significance(n).max())
    assert raw[1] > 10.0 and raw[1] > 2.5 * raw[0]
    assert max(significance) < 6.0


def test_an_impulsive_band_stands_out_in_significance():
    """Impulses ringing a resonance stand far above noise in significance, where they ring."""
    fs, n = 10240.0, 2**16
    rng = np.random.default_rng(4)
    x = rng.standard_normal(n)
    t = np.arange(200) / fs
    ring = 8.0 * np.exp(-300.0 * t) * np.sin(2 * np.pi * 2500.0 * t)
    for start in range(100, n - 200, 1024):
        x[start : start + 200] += ring
    kg = fast_kurtogram(x, fs, nlevel=6)
    z = kg.significance(n)
    row, col = np.unravel_index(np.argmax(z), z.shape)
    assert z.max() > 30.0
    assert abs(kg.frequencies_hz[col] - 2500.0) < fs / 2 ** (kg.levels[row] + 1)
