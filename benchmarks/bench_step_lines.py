"""The healthy rig's lines on a 5 Hz grid (45 Hz among them, 0.5 % from planet p's 5th fault
harmonic) come from the integrator's fixed step, not from the gear set: a tooth pair's entry
or exit falls at a fraction of a step that repeats when a whole number of mesh periods is a
whole number of steps, at gcd(f_mesh, 1/h) (475 Hz and 46 080 Hz: every 0.2 s, 5 Hz), and any
error of the scheme that depends on that fraction repeats with it. A plain mean of the mesh
stiffness over each step made such an error (a force doublet); the scheme's own weight, now
used, does not, and the lines at 10–85 Hz fall 5–37 dB; the 5 Hz fundamental stays
(docs/drivetrain.md, section 5; docs/dynamics.md, "The step average").

    PYTHONPATH=src python benchmarks/bench_step_lines.py [--seconds 10] [--factors 1,0.5,0.25]

Prints, for each step (the default times each factor), the squared-envelope lines at 5, 25
and 45 Hz against the 95 Hz beat of the two stages' meshes (475 − 2 × 190 Hz), and the
spectrum's 470 Hz line against stage 0's mesh at 475 Hz, in dB, on both channels.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.signal import hilbert

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import epicycle

from builders import build, rig_drivetrain

CHANNELS = ("housing_acc", "rot_acc:r")


def power_db(spectrum: np.ndarray, freqs: np.ndarray, hz: float, reference_hz: float) -> float:
    def at(f: float) -> float:
        return float(spectrum[np.argmin(abs(freqs - f))])

    return 10.0 * np.log10(at(hz) / at(reference_hz))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--factors", default="1,0.5,0.25", help="multiples of the default step")
    args = parser.parse_args()
    gearset = build(rig_drivetrain())
    default_step_s = epicycle.simulate(gearset, 0.1).solver["step_s"]
    for factor in (float(f) for f in args.factors.split(",")):
        record = epicycle.simulate(gearset, args.seconds, step_s=default_step_s * factor)
        freqs = np.fft.rfftfreq(record.time_s.size, 1.0 / record.fs_hz)
        window = np.hanning(record.time_s.size)
        cells = []
        for channel in CHANNELS:
            x = record.channel(channel) - record.channel(channel).mean()
            envelope = np.abs(hilbert(x)) ** 2
            env = np.abs(np.fft.rfft((envelope - envelope.mean()) * window)) ** 2
            spec = np.abs(np.fft.rfft(x * window)) ** 2
            lines = ", ".join(f"{hz} Hz {power_db(env, freqs, hz, 95.0):.0f}" for hz in (5, 25, 45))
            cells.append(f"{channel}: envelope vs 95 Hz {lines} dB; spectrum 470 vs 475 Hz "
                         f"{power_db(spec, freqs, 470.0, 475.0):.0f} dB")  # fmt: skip
        print(f"step {record.solver['step_s'] * 1e6:.2f} us: " + " | ".join(cells), flush=True)


if __name__ == "__main__":
    main()
