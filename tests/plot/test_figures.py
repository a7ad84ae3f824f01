"""The plotting package: what each figure draws, the results objects' delegates, and that
importing it stays light (no matplotlib, nothing from the layers whose results it draws)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from epicycle.diagnosis import diagnose
from epicycle.dynamics.sensors import default_channel
from epicycle.gearset.faults import parse_fault
from epicycle.io.files import OutputFileError
from epicycle.plot import load_pyplot, plot_diagnosis, plot_response
from epicycle.plot.diagnosis import FIGURES
from epicycle.signal import amplitude_spectrum
from epicycle.stiffness.tvms import mesh_stiffness

from probes import modules_loaded

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def close_figures():
    yield
    load_pyplot().close("all")


def _hex(colour) -> str:
    from matplotlib.colors import to_hex

    return to_hex(colour)


def test_importing_plot_loads_neither_matplotlib_nor_the_layers_above_it():
    above = r"matplotlib|epicycle\.(stiffness|dynamics|diagnosis|report)(\..*)?"
    assert modules_loaded("import epicycle.plot", above) == []


def _toy_response(x: np.ndarray, fs_hz: float) -> SimpleNamespace:
    """What plot_response reads of a Response, and nothing else."""
    return SimpleNamespace(
        time_s=np.arange(x.size) / fs_hz,
        fs_hz=fs_hz,
        channel=lambda name: x,
        faults=(),
        gearset=SimpleNamespace(name="toy"),
    )


def test_plot_response_draws_the_amplitude_spectrum_of_the_whole_record():
    fs = 1000.0
    t = np.arange(2000) / fs
    x = 3.0 * np.cos(2 * np.pi * 50.0 * t) + 0.5 * np.cos(2 * np.pi * 120.0 * t) + 7.0
    fig = plot_response(_toy_response(x, fs), "acc", window_s=0.5)
    ax_t, ax_f = fig.axes
    assert ax_t.lines[0].get_ydata().size == 500
    freqs, amplitude = ax_f.lines[0].get_xdata(), ax_f.lines[0].get_ydata()
    expected = amplitude_spectrum(x, fs, window=None)
    np.testing.assert_array_equal(freqs, expected.freqs_hz)
    np.testing.assert_array_equal(amplitude, expected.amplitude)
    # on-bin cosines show their amplitudes, and the mean is removed
    assert amplitude[freqs == 50.0] == pytest.approx(3.0)
    assert amplitude[freqs == 120.0] == pytest.approx(0.5)
    assert amplitude[0] == pytest.approx(0.0, abs=1e-12)
    assert fig.texts[0].get_text() == "toy — healthy — acc"


def test_plot_response_zooms_and_marks_only_inside_the_band():
    fs = 1000.0
    t = np.arange(2000) / fs
    x = 3.0 * np.cos(2 * np.pi * 50.0 * t) + 0.5 * np.cos(2 * np.pi * 120.0 * t)
    fig = plot_response(_toy_response(x, fs), "acc", zoom_hz=(100.0, 140.0), mark=(50, 120, 130))
    ax_f = fig.axes[1]
    assert ax_f.get_xlim() == (100.0, 140.0)
    assert ax_f.get_ylim() == pytest.approx((0.0, 1.1 * 0.5))
    marked = [line.get_xdata()[0] for line in ax_f.lines[1:]]
    assert marked == [120, 130]


@pytest.fixture(scope="module")
def p2r_response(records):
    return records["paper", "p2r"]


def test_response_plot_delegates_with_the_default_channel(p2r_response, tmp_path):
    path = tmp_path / "response.png"
    fig = p2r_response.plot(path=path)
    channel = default_channel(p2r_response.gearset)
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_ydata(), p2r_response.channel(channel))
    assert fig.texts[0].get_text() == f"li2017 — missing_tooth:p2r_1 — {channel}"
    assert path.read_bytes().startswith(PNG_SIGNATURE)


def test_mesh_stiffness_plot_draws_each_instance_and_the_damaged_ones_red(li2017, tmp_path):
    time = np.arange(0.0, 0.02, 1.0 / 20000.0)
    result = mesh_stiffness(li2017, time, faults=[parse_fault("missing_tooth:p1_1", li2017)])
    path = tmp_path / "stiffness.png"
    fig = result.plot(path=path)
    # a panel per instance, grouped by mesh type, labelled "<mesh>\nplanet <n>"
    panels = {ax.get_ylabel().replace("\nplanet ", "_"): ax for ax in fig.axes}
    assert sorted(panels) == sorted(result.names)
    red = sorted(name for name, ax in panels.items() if _hex(ax.lines[0].get_color()) == _hex("C3"))
    assert red == ["r-p1_1", "s1-p1_1"]
    np.testing.assert_array_equal(panels["r-p1_1"].lines[0].get_ydata(), result["r-p1_1"] / 1e9)
    assert path.read_bytes().startswith(PNG_SIGNATURE)
    only = result.plot(meshes=["r-p2r"])
    assert len(only.axes) == sum(result.mesh_of[n] == "r-p2r" for n in result.names)
    # A mesh or instance that is not there is named, with those that are.
    with pytest.raises(ValueError, match=r"meshes: no mesh 'r-p9'; meshes: s1-p1, r-p1"):
        result.plot(meshes=["r-p9"])
    with pytest.raises(KeyError, match=r"no mesh instance 'r-p9_1'; instances: s1-p1_1"):
        result["r-p9_1"]


@pytest.fixture(scope="module")
def diagnosis(p2r_response, gearsets):
    noisy = p2r_response.with_noise(0.0, 5)
    return diagnose(noisy.channel("rot_acc:r"), noisy.fs_hz, gearsets["paper"])


@pytest.mark.parametrize("kind", list(FIGURES))
def test_diagnosis_plot_draws_the_report_figure_of_that_name(diagnosis, kind, tmp_path):
    path = tmp_path / f"{kind}.png"
    fig = diagnosis.plot(kind, path=path)
    report_figure = FIGURES[kind][1](diagnosis)
    assert [ax.get_title() for ax in fig.axes] == [ax.get_title() for ax in report_figure.axes]
    assert path.read_bytes().startswith(PNG_SIGNATURE)


def test_diagnosis_plot_passes_options_to_the_figure(diagnosis):
    """A row per stage shown, a column per mesh harmonic asked for (default 1, 2, 3)."""
    three = diagnosis.plot("zoom_spectrum")
    rows = len(three.axes) / 3
    two = diagnosis.plot("zoom_spectrum", harmonics=(1, 2))
    assert rows >= 1
    assert len(two.axes) == 2 * rows
    assert [ax.get_title()[:7] for ax in two.axes[:2]] == ["1·182 H", "2·182 H"]


def test_an_unknown_figure_is_refused_with_the_names_that_exist(diagnosis):
    with pytest.raises(ValueError, match=r"'signal', 'kurtogram', .* got 'spectrum'"):
        plot_diagnosis(diagnosis, "spectrum")


def test_a_figure_asked_for_at_an_existing_path_is_refused_unless_told_to(
    p2r_response, diagnosis, tmp_path
):
    stiffness = mesh_stiffness(p2r_response.gearset, np.arange(0.0, 0.005, 1.0 / 20000.0))
    for name, plot in (("response", p2r_response.plot), ("stiffness", stiffness.plot),
                       ("diagnosis", diagnosis.plot)):  # fmt: skip
        mine = tmp_path / f"{name}.png"
        mine.write_bytes(b"my own figure")
        with pytest.raises(OutputFileError, match=rf"{name}.png exists; pass overwrite=True"):
            plot(path=mine)
        assert mine.read_bytes() == b"my own figure"
        plot(path=mine, overwrite=True)
        assert mine.read_bytes().startswith(PNG_SIGNATURE)
