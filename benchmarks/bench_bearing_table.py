"""Planet-bearing defects diagnosed at 0 dB: detection and false-alarm rates over noise
seeds, loads, slips and defect sizes (the table of docs/drivetrain.md, section 5).

    PYTHONPATH=src python benchmarks/bench_bearing_table.py rig|rig-motor|grc750 [--seeds 2]
        [--widths 1,3] [--snrs none,10,0]

``rig`` and ``grc750``: the bearing of planet 1 (``pb_1``, ``pl_1``); ``rig-motor``: a
deep-groove ball bearing ``mb`` on the rig's motor shaft (fixed axis, stage 0).

Prints one row per case and noise level (none, 10 dB, 0 dB, white noise against the whole
noise-free signal): the fault, load, slip, how many of the channels x seeds were diagnosed
right (healthy; or damaged, stage and bearing.location named) and each diagnosis as
verdict/stage/member.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import epicycle
from epicycle.diagnosis import required_duration_s
from epicycle.gearset.faults import BearingDefect, parse_fault

from builders import (
    build,
    diagnose_channel,
    grc750_estimated,
    rig_drivetrain,
    rig_with_motor_bearing,
)

CHANNELS = ("rot_acc:r", "housing_acc")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("drivetrain", choices=("rig", "rig-motor", "grc750"))
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--widths", default="1,3", help="spall widths (mm), comma-separated")
    parser.add_argument("--snrs", default="none,10,0", help="noise levels (dB or none)")
    parser.add_argument(
        "--no-variants",
        action="store_true",
        help="only the rated load and slip (no half load, no other slips)",
    )
    args = parser.parse_args()
    widths = [float(w) for w in args.widths.split(",")]
    snrs = [None if v == "none" else float(v) for v in args.snrs.split(",")]
    if args.drivetrain == "rig":
        bearing, stage, rated = "pb_1", "1", 100.0
        make = lambda load: build(rig_drivetrain(load_nm=load))  # noqa: E731
        fs = None
    elif args.drivetrain == "rig-motor":
        bearing, stage, rated = "mb", "0", 100.0
        make = lambda load: build(rig_with_motor_bearing(load_nm=load))  # noqa: E731
        fs = None
    else:
        bearing, stage, rated = "pl_1", "1", 4242.0
        base = grc750_estimated()
        make = lambda load: base.with_operating(load_torque_nm=load)  # noqa: E731
        fs = 6144.0
    cases = [(None, 1.0, BearingDefect.SLIP)]
    cases += [(f"bearing_{loc}:{bearing}:width={w:g}mm", 1.0, BearingDefect.SLIP)
              for loc in ("inner", "outer", "element") for w in widths]  # fmt: skip
    if not args.no_variants:
        cases += [(f"bearing_inner:{bearing}:width=1mm", 0.5, BearingDefect.SLIP),
                  (None, 0.5, BearingDefect.SLIP),
                  (f"bearing_inner:{bearing}:width=1mm", 1.0, 0.02),
                  (f"bearing_outer:{bearing}:width=1mm", 1.0, 0.01)]  # fmt: skip
    for spec, load, slip in cases:
        gs = make(rated * load)
        BearingDefect.SLIP = slip
        faults = [parse_fault(spec, gs)] if spec else []
        need, _ = required_duration_s(gs)
        options = {"fs_hz": fs} if fs else {}
        record = epicycle.simulate(gs, need + 0.05, faults=faults, **options)
        want = (
            ("healthy", None, None)
            if spec is None
            else ("damaged", stage, f"{bearing.split('_')[0]}.{spec.split(':')[0].split('_')[1]}")
        )
        for snr in snrs:
            outcomes, right = [], 0
            seeds = range(1, (1 if snr is None else args.seeds) + 1)
            for channel in CHANNELS:
                for seed in seeds:
                    d = diagnose_channel(gs, record, channel, snr, seed=seed)
                    got = (d.verdict, d.stage, d.member)
                    right += got == want
                    outcomes.append(f"{channel}/{seed}: {'/'.join(str(g) for g in got)}")
            n = len(CHANNELS) * len(seeds)
            print(f"{spec or 'healthy'} | load {load:g}x | slip {slip:g} | snr {snr} | "
                  f"{right}/{n} right | " + "; ".join(outcomes), flush=True)  # fmt: skip
    BearingDefect.SLIP = 0.015


if __name__ == "__main__":
    main()
