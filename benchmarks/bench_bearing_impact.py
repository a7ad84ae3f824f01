"""How much of a bearing defect's response is the exit impact: the same record simulated
with the impact and with a massless element (no impact), their difference's power against
the defect's own (defect minus healthy), whole and in bands (docs/dynamics.md).

    PYTHONPATH=src python benchmarks/bench_bearing_impact.py rig|rig-motor|grc750 [--seconds 1]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from unittest import mock

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import epicycle
from epicycle.dynamics import bearing_defect
from epicycle.gearset.faults import parse_fault

from builders import build, grc750_estimated, rig_drivetrain, rig_with_motor_bearing

CHANNELS = ("rot_acc:r", "housing_acc")
BANDS_HZ = ((0.0, 500.0), (500.0, 1000.0), (1000.0, 2000.0), (2000.0, math.inf))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("drivetrain", choices=("rig", "rig-motor", "grc750"))
    parser.add_argument("--seconds", type=float, default=1.0)
    args = parser.parse_args()
    gs, spec, options = {
        "rig": (build(rig_drivetrain()), "bearing_outer:pb_1:width=1mm", {}),
        "rig-motor": (build(rig_with_motor_bearing()), "bearing_outer:mb:width=1mm", {}),
        "grc750": (grc750_estimated(), "bearing_outer:pl_1:width=2mm", {"fs_hz": 6144.0}),
    }[args.drivetrain]
    fault = [parse_fault(spec, gs)]
    healthy = epicycle.simulate(gs, args.seconds, **options)
    impact = epicycle.simulate(gs, args.seconds, faults=fault, **options)
    with mock.patch.object(bearing_defect, "element_mass_kg", lambda *a: 0.0):
        massless = epicycle.simulate(gs, args.seconds, faults=fault, **options)
    for channel in CHANNELS:
        base, whole, smooth = (r.channel(channel) for r in (healthy, impact, massless))
        freq = np.fft.rfftfreq(len(base), 1.0 / impact.fs_hz)
        defect = np.abs(np.fft.rfft(whole - base)) ** 2
        exit_only = np.abs(np.fft.rfft(whole - smooth)) ** 2
        gear = np.abs(np.fft.rfft(base)) ** 2
        row = [f"{spec} {channel}"]
        for lo, hi in ((0.0, math.inf), *BANDS_HZ):
            band = (freq >= lo) & (freq < hi)
            share = 10 * math.log10(exit_only[band].sum() / defect[band].sum())
            strength = 10 * math.log10(defect[band].sum() / gear[band].sum())
            row.append(
                f"{lo:g}-{hi:g} Hz: impact/defect {share:.0f} dB, defect/gears {strength:.0f} dB"
            )
        print(" | ".join(row), flush=True)


if __name__ == "__main__":
    main()
