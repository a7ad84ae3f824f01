"""Regenerate the figures under docs/figures/: ``python docs/make_figures.py``.

Li et al. (2017), Figs. 4–6: mesh stiffness of the li2017 set with one tooth missing on
planet p1_1, p2s_1 and p2r_1, the damaged tooth coming into contact at t = 0. Figs. 7–10:
the simulated signal (ring rotational acceleration, 700 r/min, 200 N·m, 5120 Hz) and its
spectrum, healthy and for the three missing-tooth cases. ``housing_sensor.png``: the ring's
rotational acceleration against the housing accelerometer, bearings only and with the
planet-pass path, for a missing tooth on p2r_1. ``diagnosis_p2r_*.png``: what the
diagnosis of a 4 s record of that case at 10 dB SNR shows (the paper's Figs. 14–16 on a
simulated signal): the kurtogram, the envelope spectrum, the impulse pairs and the zoomed
spectrum.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.signal

import epicycle
from epicycle.dynamics.integrate import simulate
from epicycle.dynamics.sensors import HousingSensor, carrier_angle
from epicycle.gearset.faults import parse_fault
from epicycle.stiffness.tvms import mesh_stiffness

FIGURES = Path(__file__).resolve().parent / "figures"

CASES = {
    "fig4_tvms_missing_tooth_p1.png": ("missing_tooth:p1_1", ["s1-p1", "r-p1"]),
    "fig5_tvms_missing_tooth_p2s.png": ("missing_tooth:p2s_1", ["s2-p2s", "p2s-p2r", "r-p2r"]),
    "fig6_tvms_missing_tooth_p2r.png": ("missing_tooth:p2r_1", ["s2-p2s", "p2s-p2r", "r-p2r"]),
}


SIGNALS = {
    "fig7_signal_healthy.png": (None, (0.0, 2560.0), 1.0),
    "fig8_signal_missing_tooth_p1.png": ("missing_tooth:p1_1", (950.0, 1150.0), 1.0),
    "fig9_signal_missing_tooth_p2s.png": ("missing_tooth:p2s_1", (640.0, 780.0), 9 * 21 / 182),
    "fig10_signal_missing_tooth_p2r.png": ("missing_tooth:p2r_1", (640.0, 780.0), 9 * 21 / 182),
}


def signal_figures(gearset) -> None:
    f1 = gearset.kinematics.stages["1"].mesh_frequency_hz
    f2 = gearset.kinematics.stages["2"].mesh_frequency_hz
    harmonics = [k * f for f in (f1, f2) for k in range(1, 15)]
    for name, (spec, zoom, duration) in SIGNALS.items():
        faults = [parse_fault(spec, gearset)] if spec else []
        response = simulate(gearset, duration, faults=faults)
        response.plot(
            path=FIGURES / name, overwrite=True, zoom_hz=zoom, mark=harmonics, window_s=0.5
        )
        print(f"wrote {FIGURES / name}")


def housing_figure(gearset) -> None:
    """Two carrier turns at 8 × 5120 Hz (the planet-pass path needs the mesh forces
    sampled above twice the highest mode), decimated to 5120 Hz."""
    import matplotlib.pyplot as plt

    decimate = 8
    carrier_hz = gearset.kinematics.members["c"].speed_hz
    fault = parse_fault("missing_tooth:p2r_1", gearset)
    response = simulate(gearset, 2.0 / carrier_hz, fs_hz=decimate * 5120.0, faults=[fault])
    time = response.time_s[::decimate]
    turned = np.degrees(carrier_angle(response)[::decimate]) % 120.0
    signals = {
        "rot_acc:r": response.channel("rot_acc:r"),
        "housing_acc:90\n(bearings)": response.housing_acceleration(HousingSensor()),
        "housing_acc:90:pass\n(+ planet pass)": response.housing_acceleration(
            HousingSensor(planet_pass=True)
        ),
    }
    fig, axes = plt.subplots(3, 3, figsize=(14, 8), gridspec_kw={"width_ratios": [2.2, 1, 1]})
    bins = (turned // 5.0).astype(int)
    for row, (name, signal) in zip(axes, signals.items(), strict=True):
        x = scipy.signal.decimate(signal, decimate, ftype="fir")
        x = x - x.mean()
        row[0].plot(time, x, lw=0.4, color="0.2")
        row[0].set_ylabel(f"{name} (m/s²)", fontsize=8)
        # the level between the impulses, where the planet-pass bursts show
        quiet = np.percentile(np.abs(x), 60)
        row[1].plot(time, x, lw=0.4, color="0.2")
        row[1].set_ylim(-8 * quiet, 8 * quiet)
        row[1].set_title("between the impulses (y zoomed)", fontsize=8)
        median = [np.median(np.abs(x[bins == k])) for k in range(24)]
        row[2].step(5.0 * np.arange(24) + 2.5, median, where="mid", color="C3")
        row[2].set_ylim(0, None)
        row[2].set_title("median |a| against the carrier angle mod 120°", fontsize=8)
    axes[2, 0].set_xlabel("time (s)")
    axes[2, 1].set_xlabel("time (s)")
    axes[2, 2].set_xlabel("carrier angle mod 120° (°)")
    fig.suptitle(
        "li2017, missing tooth on p2r_1 (700 r/min, 200 N·m), two carrier turns; housing "
        "sensor at 90°, default mass and window",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(FIGURES / "housing_sensor.png", dpi=100)
    plt.close(fig)
    print(f"wrote {FIGURES / 'housing_sensor.png'}")


def diagnosis_figures(gearset) -> None:
    from epicycle.diagnosis import diagnose
    from epicycle.plot import load_pyplot
    from epicycle.plot.diagnosis import FIGURES as DIAGNOSIS_FIGURES

    response = simulate(gearset, 4.0, faults=[parse_fault("missing_tooth:p2r_1", gearset)])
    noisy = response.with_noise(10.0, seed=0)
    result = diagnose(noisy.channel("rot_acc:r"), noisy.fs_hz, gearset)
    for name in ("kurtogram", "envelope_spectrum", "impulse_pairs", "zoom_spectrum"):
        fig = DIAGNOSIS_FIGURES[name][1](result)
        path = FIGURES / f"diagnosis_p2r_{name}.png"
        fig.savefig(path, dpi=110)
        load_pyplot().close(fig)
        print(f"wrote {path}")


def main() -> None:
    FIGURES.mkdir(exist_ok=True)
    gearset = epicycle.load_preset("li2017")
    signal_figures(gearset)
    housing_figure(gearset)
    diagnosis_figures(gearset)
    time = np.arange(0.0, 0.26, 1.0 / 51200.0)
    for name, (spec, meshes) in CASES.items():
        fault = parse_fault(spec, gearset)
        result = mesh_stiffness(gearset, time, faults=[fault], time_origin="fault")
        result.plot(meshes=meshes, path=FIGURES / name, overwrite=True)
        print(f"wrote {FIGURES / name}")


if __name__ == "__main__":
    main()
