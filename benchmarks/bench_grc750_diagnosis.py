"""Benchmark: simulated records of the grc750 drivetrain diagnosed at 0 dB (issue #13).

The GRC gearbox with the estimated bodies of ``tests/builders.py`` (``grc750_estimated``) is
simulated healthy and with a missing tooth on g1 (the intermediate stage's wheel, on the sun
shaft), g3 (the high-speed stage's wheel, on the intermediate shaft, which shares its rate
with g2), g4 (the high-speed pinion) and planet p_1, at each operating point (rotor speed,
load torque), for the length ``required_duration_s`` asks; white noise as strong as the
whole noise-free signal (0 dB) is added with several seeds, and each record is diagnosed as
a user would (the gear set alone, no tacho, no baseline) on the ring's rotational
acceleration ``rot_acc:r`` and the housing accelerometer ``housing_acc``. Printed: one line
per record, channel and seed, then the share named right per fault and channel.

    python benchmarks/bench_grc750_diagnosis.py                     # 3 seeds, 2 points, ~15 min
    python benchmarks/bench_grc750_diagnosis.py --seeds 1 --points 22.1:4242
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import epicycle
from epicycle.diagnosis import required_duration_s
from epicycle.dynamics.errors import SimulationError
from epicycle.gearset.faults import parse_fault

from machine import describe

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from builders import grc750_estimated  # noqa: E402

#: (fault, the stage and member a right diagnosis names); None: healthy.
FAULTS = {
    None: (None, None),
    "missing_tooth:g1": ("2", "g1"),
    "missing_tooth:g3": ("3", "g3"),
    "missing_tooth:g4": ("3", "g4"),
    "missing_tooth:p_1": ("1", "p"),
}
CHANNELS = ("rot_acc:r", "housing_acc")
#: (rotor speed r/min, HSS load torque N*m): rated, and a lower wind at half the torque
POINTS = ((22.1, 4242.0), (18.0, 2121.0))
# above twice the highest line the diagnosis examines (3 x the 660 Hz mesh and sidebands)
FS_HZ = 6400.0


def _point(text: str) -> tuple[float, float]:
    speed, load = text.split(":")
    return float(speed), float(load)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--points", nargs="+", type=_point, default=list(POINTS),
                        help="rotor speed (r/min) : HSS load torque (N*m)")  # fmt: skip
    args = parser.parse_args()
    print(describe())
    right: dict[tuple[str, str], list[bool]] = defaultdict(list)
    for speed_rpm, load_nm in args.points:
        gearset = grc750_estimated().with_operating(
            input_speed_rpm=speed_rpm, load_torque_nm=load_nm
        )
        need, why = required_duration_s(gearset)
        print(f"\n{speed_rpm} r/min, {load_nm} N*m: records of {need:.1f} s ({why})")
        for spec, expected in FAULTS.items():
            faults = [parse_fault(spec, gearset)] if spec else []
            start = time.perf_counter()
            try:
                record = epicycle.simulate(gearset, need + 0.05, faults=faults, fs_hz=FS_HZ)
            except SimulationError as exc:  # a dynamics failure, not a diagnosis result
                print(f"  {spec or 'healthy':18s} not simulated: {exc}", flush=True)
                continue
            took = time.perf_counter() - start
            for channel in CHANNELS:
                for seed in range(1, args.seeds + 1):
                    noisy = record.with_noise(0.0, seed)
                    d = epicycle.diagnose(noisy.channel(channel), noisy.fs_hz, gearset)
                    named = (d.stage, d.member) if d.verdict == "damaged" else (None, None)
                    ok = named == expected
                    # a damaged record said healthy is missed, not named wrong
                    # and one whose gear is left open is not named wrong either
                    word = ("right" if ok else "missed" if d.verdict == "healthy"
                            else "open" if d.member is None else "WRONG")  # fmt: skip
                    right[spec or "healthy", channel].append(ok)
                    print(f"  {spec or 'healthy':18s} {channel:12s} seed {seed}: {d.verdict:8s} "
                          f"stage {d.stage} {d.member} ({d.confidence:.2f}) {word}   "
                          f"[simulated in {took:.0f} s]", flush=True)  # fmt: skip
    print("\nnamed right (all points and seeds):")
    for (fault, channel), oks in right.items():
        print(f"  {fault:18s} {channel:12s} {sum(oks)}/{len(oks)}")


if __name__ == "__main__":
    main()
