"""Planet-bearing defect lines in the raw spectrum of grc750 at 0 dB: how far they stand
from the noise and the gears (docs/drivetrain.md, section 5, "Lines in the raw spectrum").

    PYTHONPATH=src python benchmarks/bench_bearing_lines.py
        [--specs bearing_inner:pl_1:width=3mm,...] [--separation raw|lp|tsa] [--harmonics 12]
        [--snr 0] [--seed 1] [--planet-bearing-damping '3.6e4 N*s/m']

A bearing's strikes, a quasi-static unloading repeating at f_d (BPFO, BPFI, 2 x BSF), put
their power at low frequency into lines k f_d with the modulation rates' sidebands
(k f_d + sum_i m_i r_i, |m_i| <= 1, r_i the candidate's ``modulation_hz``). The strike times
are a random walk (each interval 1/f_d (1 + sigma xi), sigma = ``BearingDefect.SLIP``), so
harmonic k's phase diffuses by (2 pi k sigma)^2 a strike and its line is a Lorentzian of
full width 2 pi k^2 sigma^2 f_d (Hz). Every frequency comes from the geometry
(``candidates``), the slip from the fault model, the natural frequencies from ``modes``.

For each defect and channel of the grc750 record the diagnosis asks for (87.4 s at 6144 Hz,
the estimated bodies), harmonic by harmonic k = 1 ... ``--harmonics``, in the bins within
max(1.5 bins, that width) of the family's lines:

* ``defect/noise``: the defect's own response (damaged minus healthy record, noise-free)
  over white noise at ``--snr`` dB against the damaged record's RMS, summed over the bins;
* ``gear``: the healthy record's strongest bin there over the noise in one bin;
* ``dam``/``heal``: the line test as a diagnosis would make it, the bins' mean power over
  the median of their neighbours (0.5 Hz beyond twice the window), for the damaged record
  and for the healthy one, each with the same noise draw (scaled to its own RMS), after the
  ``--separation`` (none; the diagnosis's 10 ms linear predictor; the carrier-synchronous
  residual, stage 1's lines being the carrier's harmonics: ring teeth x f_c is its mesh);
* ``carrier gap``: how far k f_d lies from the nearest harmonic of the carrier (Hz).

Then the bound that no line width or gear line changes: the defect's whole power in
2-50 and 50-100 Hz over the noise in one bin (if it all fell into a single bin); and the
defect's strongest bins over the noise, with the model's nearest natural frequency.
"""

from __future__ import annotations

import argparse
import itertools
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import epicycle
from epicycle.diagnosis import required_duration_s
from epicycle.diagnosis.candidates import candidates
from epicycle.dynamics.sensors import noise_source
from epicycle.gearset.faults import BearingDefect, parse_fault
from epicycle.signal.separation import linear_prediction_residual, synchronous_residual

from builders import grc750_estimated

CHANNELS = ("rot_acc:r", "housing_acc")
FS_HZ = 6144.0
SPECS = "bearing_inner:pl_1:width=3mm,bearing_outer:pl_1:width=3mm,bearing_element:pl_1:width=3mm"


def density(x: np.ndarray, fs: float) -> np.ndarray:
    """One-sided power spectral density (units²/Hz) with a Hann window."""
    window = np.hanning(x.size)
    spectrum = np.fft.rfft((x - x.mean()) * window)
    return 2.0 * np.abs(spectrum) ** 2 / (fs * np.sum(window**2))


def db(ratio: float) -> float:
    return 10.0 * math.log10(max(ratio, 1e-300))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--specs", default=SPECS, help="bearing faults, comma-separated")
    parser.add_argument("--separation", choices=("raw", "lp", "tsa"), default="raw")
    parser.add_argument("--harmonics", type=int, default=12)
    parser.add_argument("--snr", type=float, default=0.0, help="dB against the whole signal")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--planet-bearing-damping",
        help="e.g. '3.6e4 N*s/m' (default: the estimated bodies' undamped planet bearings)",
    )
    args = parser.parse_args()
    gs = grc750_estimated(planet_bearing_damping=args.planet_bearing_damping)
    carrier_hz = abs(gs.kinematics.members[gs.stages["1"].carrier].speed_hz)
    natural_hz = np.asarray(epicycle.modes(epicycle.GearSetModel(gs)).frequencies_hz)
    by_member = {c.member: c for c in candidates(gs)}
    seconds = required_duration_s(gs)[0] + 0.05
    healthy = epicycle.simulate(gs, seconds, fs_hz=FS_HZ)

    def separated(x: np.ndarray) -> np.ndarray:
        if args.separation == "lp":
            return linear_prediction_residual(x, FS_HZ)
        if args.separation == "tsa":
            return synchronous_residual(x, FS_HZ, periods_s=(1.0 / carrier_hz,))
        return x

    for spec in args.specs.split(","):
        fault = parse_fault(spec, gs)
        damaged = epicycle.simulate(gs, seconds, fs_hz=FS_HZ, faults=[fault])
        member = f"{spec.split(':')[1].split('_')[0]}.{spec.split(':')[0].split('_')[1]}"
        cand = by_member[member]
        f_d, rates = cand.fault_hz, cand.modulation_hz
        modulation = ", ".join(f"{r:.4f}" for r in rates)
        print(f"## {spec}: {member}, f_d {f_d:.4f} Hz, modulation {modulation} Hz, "
              f"slip {BearingDefect.SLIP:g}, {args.snr:g} dB, {args.separation}")  # fmt: skip
        for channel in CHANNELS:
            with_defect, gears = damaged.channel(channel), healthy.channel(channel)
            n = gears.size
            freqs = np.fft.rfftfreq(n, 1.0 / FS_HZ)
            bin_hz = freqs[1]
            rng, sigma = noise_source(
                (args.seed, channel), float(np.mean(with_defect**2)), args.snr
            )
            noise = rng.normal(0.0, sigma, n)
            scale = math.sqrt(float(np.mean(gears**2)) / float(np.mean(with_defect**2)))
            noise_density = 2.0 * sigma**2 / FS_HZ
            defect = density(with_defect - gears, FS_HZ) / noise_density
            gear = density(gears, FS_HZ) / noise_density
            tested = {"dam": density(separated(with_defect + noise), FS_HZ),
                      "heal": density(separated(gears + scale * noise), FS_HZ)}  # fmt: skip
            print(f"# {channel} (bins of {bin_hz:.4f} Hz)")
            print(
                "   k   f_k Hz  FWHM Hz bins | defect/noise  gear dB |  dam  heal | carrier gap Hz"
            )
            for k in range(1, args.harmonics + 1):
                width = 2.0 * math.pi * k * k * BearingDefect.SLIP**2 * f_d
                half = max(1.5 * bin_hz, width)
                centres = [k * f_d + sum(m * r for m, r in zip(ms, rates, strict=True))
                           for ms in itertools.product((-1, 0, 1), repeat=len(rates))]  # fmt: skip
                offset = np.min(np.abs(freqs[:, None] - np.asarray(centres)[None, :]), axis=1)
                inside = offset <= half
                around = (offset > 2.0 * half) & (offset <= 2.0 * half + 0.5)
                line = {name: p[inside].mean() / np.median(p[around]) for name, p in tested.items()}
                gap = abs(k * f_d / carrier_hz - round(k * f_d / carrier_hz)) * carrier_hz
                alone = db(defect[inside].sum() / inside.sum())
                print(f"  {k:2d} {k * f_d:8.3f} {width:7.3f} {inside.sum():4d} | {alone:12.1f} "
                      f"{db(gear[inside].max()):8.1f} | {line['dam']:4.2f} {line['heal']:5.2f} | "
                      f"{gap:.3f}")  # fmt: skip
            bands = []
            for lo, hi in ((2.0, 50.0), (50.0, 100.0)):
                band = (freqs >= lo) & (freqs < hi)
                bands.append(f"{lo:g}-{hi:g} Hz {db(defect[band].sum()):.1f} dB")
            print(
                "  the defect's whole power, in one bin, over one bin of noise: " + ", ".join(bands)
            )
            strongest = np.argsort(defect)[::-1][:400]
            peaks: dict[float, tuple[float, float]] = {}
            for i in strongest:
                mode = float(natural_hz[np.argmin(np.abs(natural_hz - freqs[i]))])
                peaks.setdefault(round(mode, 2), (float(freqs[i]), float(defect[i])))
            print("  the defect's strongest bins over the noise (nearest natural frequency): "
                  + ", ".join(f"{f:.2f} Hz ({m:g}) {db(p):.1f} dB"
                              for m, (f, p) in list(peaks.items())[:5]), flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
