"""grc750's planet-bearing defect through the model's modes at 0 dB: their damping, and
whether the squared envelope of a band around them carries the defect's comb
(docs/drivetrain.md, section 5, "The modes the defect rings carry no comb").

    PYTHONPATH=src python benchmarks/bench_bearing_modes.py
        [--planet-bearing-damping '3.6e4 N*s/m'] [--support-damping '3.6e4 N*s/m']
        [--specs bearing_inner:pl_1:width=3mm,...] [--seeds 3] [--snr 0]
        [--bands 150-200,140-220,...] [--separation raw|lp] [--diagnose]

First the modes of 140-700 Hz: modal damping ζ = φᵀCφ / 2ω (φ mass-normalised, C the
model's mean damping matrix), the ring-down time 1/(ζω) against the strike period, and the
share of the mode's strain energy in the planet bearings (d(ω²)/ω² over dk/k of a 1 % change
of their stiffness): planet-bearing damping reaches a mode only by that share.

Then, for each defect and channel of the grc750 record the diagnosis asks for (87.4 s at
6144 Hz, the estimated bodies of tests/builders.py), band by band:

* ``defect/noise``, ``defect/gears``: the defect's own response (damaged minus healthy
  record) over the noise (white, ``--snr`` dB under the damaged record's RMS) and over the
  healthy record, band power;
* ``comb``: noise-free, the share of the defect's squared envelope's power (0.2-50 Hz, mean
  removed) within 0.6 Hz of each of the fault frequency's harmonics 1-5 (a steady tone
  gives 0, a train of ring-downs shorter than the fault period most of it);
* for each noise seed, the candidate's comb read with the diagnosis's own rules
  (``features._comb``: each harmonic's peak over its local median against
  ``comb_significance`` of the bands the diagnosis tries, the kinematic lines left out, the
  detection rule ``comb_detected``) in the squared envelope of the damaged record with
  noise (``dam``), of the healthy record with the same noise draw at its own RMS
  (``heal``), and of the defect's response alone with the damaged record's noise
  (``alone``: the gears removed perfectly); ``*`` marks a counted harmonic.

``--diagnose`` also diagnoses every record and its healthy twin with the noise (the
verdict, the band kept, the kurtogram's and the narrower bands tried).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import epicycle
from epicycle.diagnosis import features, required_duration_s
from epicycle.diagnosis.candidates import (
    candidates,
    healthy_envelope_lines_hz,
    shaft_order_lines_hz,
)
from epicycle.dynamics.sensors import noise_source
from epicycle.gearset.faults import parse_fault
from epicycle.signal.envelope import envelope, squared_envelope_spectrum_of
from epicycle.signal.separation import linear_prediction_residual

from builders import GRC750_PLANET_BEARING_STIFFNESS, grc750_estimated

CHANNELS = ("rot_acc:r", "housing_acc")
FS_HZ = 6144.0
SPECS = "bearing_inner:pl_1:width=3mm,bearing_outer:pl_1:width=3mm,bearing_element:pl_1:width=3mm"
BANDS = "150-200,140-220,130-230,250-300,240-320,560-650,100-256"


def db(ratio: float) -> float:
    return 10.0 * math.log10(max(ratio, 1e-300))


def print_modes(options: dict[str, str | None]) -> None:
    model = epicycle.GearSetModel(grc750_estimated(**options))
    result = epicycle.modes(model)
    stiffness = float(GRC750_PLANET_BEARING_STIFFNESS.split()[0])
    stiffer = grc750_estimated(**options, planet_bearing_stiffness=f"{1.01 * stiffness:.6g} N/m")
    shifted = epicycle.modes(epicycle.GearSetModel(stiffer)).frequencies_hz
    damping = model.damping_matrix()
    print("   f Hz  type           zeta    1/(zeta w) ms  planet bearings' strain energy")
    for i, f in enumerate(result.frequencies_hz):
        if 140.0 <= f <= 700.0:
            phi, omega = result.shapes[:, i], 2.0 * math.pi * f
            zeta = float(phi @ damping @ phi) / (2.0 * omega)
            ring = f"{1e3 / (zeta * omega):13.0f}" if zeta > 1e-12 else "    undamped"
            share = (shifted[i] ** 2 - f**2) / f**2 / 0.01
            print(f"  {f:7.2f} {result.types[i]:13s} {zeta:8.1e} {ring}  {share:6.3f}")


def comb_share(defect: np.ndarray, band: tuple[float, float], fault_hz: float) -> list[float]:
    """The share of the squared envelope's power (0.2-50 Hz) within 0.6 Hz of k·fault_hz."""
    squared = envelope(defect, FS_HZ, band=band) ** 2
    power = np.abs(np.fft.rfft((squared - squared.mean()) * np.hanning(squared.size))) ** 2
    freqs = np.fft.rfftfreq(squared.size, 1.0 / FS_HZ)
    total = power[(freqs > 0.2) & (freqs < 50.0)].sum()
    return [power[np.abs(freqs - k * fault_hz) < 0.6].sum() / total for k in range(1, 6)]


def read_comb(x, band, cand, lines, shafts, significance, top) -> str:
    """The candidate's comb in the squared envelope of ``band`` of ``x``, by the diagnosis's
    rules: each harmonic's ratio to its local median (``*`` counted), counted/usable, the
    share of the envelope's line power, whether it counts as damage."""
    ses_hz, ses = squared_envelope_spectrum_of(envelope(x, FS_HZ, band=band), FS_HZ)
    keep = ses_hz <= 2.0 * top  # as far as the diagnosis's envelope reads (its combs' reach)
    comb = features._comb(cand, ses_hz[keep], ses[keep], lines, shafts, FS_HZ / x.size, None,
                          significance)  # fmt: skip
    counted = comb.present & ~comb.ambiguous
    ratios = ",".join(
        f"{r:.1f}" + ("*" if c else "") for r, c in zip(comb.ratio, counted, strict=True)
    )
    verdict = "detected" if features.comb_detected(comb) else "-"
    return f"[{ratios}] {comb.n_counted}/{comb.n_usable} {100 * comb.fraction:.0f}% {verdict}"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--planet-bearing-damping", help="e.g. '3.6e4 N*s/m' (default none)")
    parser.add_argument("--support-damping", help="the other members' bearings (default none)")
    parser.add_argument("--specs", default=SPECS, help="bearing faults, comma-separated")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--snr", type=float, default=0.0, help="dB against the whole signal")
    parser.add_argument("--bands", default=BANDS, help="lo-hi Hz, comma-separated")
    parser.add_argument("--separation", choices=("raw", "lp"), default="raw")
    parser.add_argument("--diagnose", action="store_true")
    args = parser.parse_args()
    options = {"planet_bearing_damping": args.planet_bearing_damping,
               "support_damping": args.support_damping}  # fmt: skip
    bands = [tuple(float(v) for v in b.split("-")) for b in args.bands.split(",")]
    print(f"# grc750, planet bearings {args.planet_bearing_damping or 'undamped'}, "
          f"other bearings {args.support_damping or 'undamped'}", flush=True)  # fmt: skip
    print_modes(options)
    gs = grc750_estimated(**options)
    found = {c.member: c for c in candidates(gs)}
    top = (features.COMB_HARMONICS + 1) * max(c.fault_hz for c in found.values())
    lines = np.asarray(healthy_envelope_lines_hz(gs, top))
    significance = features.comb_significance(features.BAND_COUNT + features.NARROW_BANDS)
    seconds = required_duration_s(gs)[0] + 0.05
    healthy = epicycle.simulate(gs, seconds, fs_hz=FS_HZ)

    def separated(x: np.ndarray) -> np.ndarray:
        if args.separation == "lp":
            return linear_prediction_residual(x, FS_HZ, memory_s=features.PREDICTOR_MEMORY_S)
        return x

    def noisy(x: np.ndarray, seed: int, channel: str) -> np.ndarray:
        rng, sigma = noise_source((seed, channel), float(np.mean(x**2)), args.snr)
        return x + rng.normal(0.0, sigma, x.size)

    for spec in args.specs.split(","):
        damaged = epicycle.simulate(gs, seconds, fs_hz=FS_HZ, faults=[parse_fault(spec, gs)])
        member = f"{spec.split(':')[1].split('_')[0]}.{spec.split(':')[0].split('_')[1]}"
        cand = found[member]
        shafts = np.asarray(shaft_order_lines_hz(gs, top, besides=cand.shaft))
        print(f"## {spec}: {member}, f_d {cand.fault_hz:.4f} Hz, {args.snr:g} dB, "
              f"{args.separation}, harmonics counted from {significance:.2f} x median")  # fmt: skip
        for channel in CHANNELS:
            x, gears = damaged.channel(channel), healthy.channel(channel)
            defect = x - gears
            sigma2 = float(np.mean(x**2)) / 10.0 ** (args.snr / 10.0)
            freqs = np.fft.rfftfreq(x.size, 1.0 / FS_HZ)
            d_power, g_power = (np.abs(np.fft.rfft(v)) ** 2 for v in (defect, gears))
            print(f"# {channel}")
            for band in bands:
                inside = (freqs >= band[0]) & (freqs < band[1])
                over_noise = d_power[inside].sum() / (x.size * sigma2 * inside.sum())
                share = ", ".join(f"{100 * s:.0f}" for s in comb_share(defect, band, cand.fault_hz))
                print(f"  {band[0]:g}-{band[1]:g} Hz: defect/noise {db(over_noise):+.1f} dB, "
                      f"defect/gears {db(d_power[inside].sum() / g_power[inside].sum()):+.1f} dB,"
                      f" comb {share} %", flush=True)  # fmt: skip
            for seed in range(1, args.seeds + 1):
                rng, sigma = noise_source((seed, channel), float(np.mean(x**2)), args.snr)
                noise = rng.normal(0.0, sigma, x.size)
                raw = {
                    "dam": x + noise,
                    "heal": noisy(gears, seed, channel),
                    "alone": defect + noise,
                }
                records = {k: separated(v) for k, v in raw.items()}
                for band in bands:
                    out = [f"{name} {read_comb(v, band, cand, lines, shafts, significance, top)}"
                           for name, v in records.items()]  # fmt: skip
                    print(f"  seed {seed} {band[0]:g}-{band[1]:g} Hz: " + " | ".join(out),
                          flush=True)  # fmt: skip
                if args.diagnose:
                    for name in ("dam", "heal"):
                        d = epicycle.diagnose(raw[name], FS_HZ, gs)
                        f = d.features
                        tried = ", ".join(f"{b[0]:.0f}-{b[1]:.0f}" for b, _ in f.bands_tried)
                        narrow = ", ".join(f"{b[0]:.0f}-{b[1]:.0f}"
                                           for b, _ in f.narrow_bands_tried)  # fmt: skip
                        print(f"  seed {seed} diagnose {name}: {d.verdict}/{d.stage}/{d.member}, "
                              f"band {f.band_hz[0]:.0f}-{f.band_hz[1]:.0f} Hz; kurtogram "
                              f"{tried}; narrower {narrow}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
