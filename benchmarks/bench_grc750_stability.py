"""Why grc750 with a missing tooth on g2 (22.1 r/min) or g1 (18 r/min) cannot be simulated:
the linear model is parametrically unstable there, not the integrator.

Printed, for each reported point: the largest Floquet multipliers of the model over one
revolution of the damaged gear (``epicycle.dynamics.stability.floquet_multipliers``,
matrix exponentials, independent of the compiled scheme; the meshes of another period held
at their mean), healthy and damaged; then the compiled run's own account of the growth at
the default step, half of it and in double precision.

    python benchmarks/bench_grc750_stability.py            # ~1-2 min
"""

from __future__ import annotations

import math
import os
import re
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import epicycle
from epicycle.dynamics import GearSetModel
from epicycle.dynamics.errors import SimulationError
from epicycle.dynamics.stability import floquet_multipliers
from epicycle.gearset.faults import parse_fault

from machine import describe

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from builders import grc750_estimated  # noqa: E402

#: (rotor r/min, load N*m, the damaged gear, the meshes left varying in the Floquet check)
POINTS = ((22.1, 4242.0, "g2", ("g1-g2_1", "g3-g4_1")), (18.0, 2121.0, "g1", ("g1-g2_1",)))
FS_HZ = 6400.0


def main() -> None:
    print(describe())
    for speed_rpm, load_nm, gear, varying in POINTS:
        gearset = grc750_estimated().with_operating(
            input_speed_rpm=speed_rpm, load_torque_nm=load_nm
        )
        fault = parse_fault(f"missing_tooth:{gear}", gearset)
        period = 1.0 / abs(gearset.kinematics.members[gear].speed_hz)
        print(f"\n{speed_rpm} r/min, {load_nm} N*m, missing tooth on {gear} "
              f"(period {period:.4f} s; varying: {', '.join(varying)})")  # fmt: skip
        for label, faults in (("healthy", []), (f"missing tooth {gear}", [fault])):
            start = time.perf_counter()
            mu = floquet_multipliers(GearSetModel(gearset, faults), period,
                                     steps=round(period / 20e-6), varying=varying)  # fmt: skip
            rate = math.log(abs(mu[0])) / period
            print(f"  Floquet {label:18s}: |mu| {abs(mu[0]):.4f} {abs(mu[1]):.4f} "
                  f"-> growth {rate:+.3f} 1/s  ({time.perf_counter() - start:.0f} s)")  # fmt: skip
        for options in ({}, {"step_s": 15.625e-6}, {"precision": "double"}):
            try:
                epicycle.simulate(gearset, 20.0, faults=[fault], fs_hz=FS_HZ, **options)
                print(f"  simulate {options or 'default'}: bounded over 20 s")
            except SimulationError as exc:
                text = str(exc)
                trip = re.search(r"t = ([0-9.]+) s", text).group(1)
                every = re.search(r"×e every ([0-9.e+-]+) s", text)
                freq = re.search(r"at about ([0-9.]+) Hz", text)
                growth = f"{1.0 / float(every.group(1)):.3f} 1/s" if every else "?"
                print(f"  simulate {options or 'default'}: stopped at {trip} s, growth {growth} "
                      f"at {freq.group(1) if freq else '?'} Hz")  # fmt: skip


if __name__ == "__main__":
    main()
