"""Benchmark: eight li2017 cases one at a time (``simulate``) against one batch
(``simulate_batch``), on one core.

The cases, 5120 Hz, the default integrator: ``--grid speeds`` (the default) four speeds
(500, 700, 900, 1100 r/min) × {healthy, missing tooth on p1_1} at 200 N·m, no two cases
at one speed but a healthy/faulty pair; ``--grid sweep`` a sweep's grid, two speeds
(700, 1000 r/min) × two loads (100, 200 N·m) × {healthy, missing tooth}, whose cases at
one speed share the healthy meshes' stiffness lookups. Their models are built and warmed first (the
step choice and the operators are made once per model in both variants), so what is
timed is the simulation proper. The two variants run interleaved, ``--repeats`` rounds,
each figure the best over the rounds (the machine may be shared). Reported: simulated
seconds per wall second per core (and per CPU second of this process, which a loaded
machine disturbs less), and the ratio. Checked: each batched response agrees with its
one-at-a-time one to the batch's tolerance (the RMS of each signal's difference at most
2e-5 of the signal's RMS; the largest found is printed), and a batch run again gives the
same bits.

    NUMBA_NUM_THREADS=1 python benchmarks/bench_batch.py              # 2 s records, 5 rounds
    NUMBA_NUM_THREADS=1 python benchmarks/bench_batch.py --quick      # 0.5 s, 2 rounds

``benchmarks/bench_product_layout.py`` measures the dense product alone, one case against a
batch with the case innermost (docs/dynamics.md, "Simulating a batch of cases");
``benchmarks/bench_batch_parts.py`` the kernel's step, part by part.
"""

from __future__ import annotations

import argparse
import itertools
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np

import epicycle
from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.batch import BatchCase, simulate_batch
from epicycle.dynamics.integrate import simulate
from epicycle.gearset.faults import parse_fault

from machine import describe

FAULTS = (None, "missing_tooth:p1_1")
SIGNALS = ("displacement", "velocity", "acceleration", "mesh_force")
#: the batch's tolerance against simulate (tests/dynamics/test_batch.py)
TOLERANCE = 2e-5
#: (speeds r/min, loads N·m) of each grid
GRIDS = {"speeds": ((500.0, 700.0, 900.0, 1100.0), (200.0,)),
         "sweep": ((700.0, 1000.0), (100.0, 200.0))}  # fmt: skip


def make_cases(grid: str) -> list[BatchCase]:
    base = epicycle.load_preset("li2017")
    speeds, loads = GRIDS[grid]
    cases = []
    for rpm, load, fault in itertools.product(speeds, loads, FAULTS):
        gs = base.with_operating(input_speed_rpm=rpm, load_torque_nm=load)
        faults = [] if fault is None else [parse_fault(fault, gs)]
        cases.append(BatchCase(gs, faults, model=GearSetModel(gs, faults)))
    return cases


def one_at_a_time(cases, duration_s):
    return [simulate(c.gearset, duration_s, faults=c.faults, model=c.model) for c in cases]


def rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def timed(run):
    wall, cpu = time.perf_counter(), time.process_time()
    result = run()
    return time.perf_counter() - wall, time.process_time() - cpu, result


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--repeats", type=int, default=None)
    parser.add_argument("--grid", choices=sorted(GRIDS), default="speeds")
    args = parser.parse_args()
    duration = 0.5 if args.quick else 2.0
    repeats = args.repeats or (2 if args.quick else 5)
    cases = make_cases(args.grid)
    one_at_a_time(cases, 0.01)  # compile, warm the models
    simulate_batch(cases, 0.01)
    print(describe())
    simulated = len(cases) * (duration + 0.05)  # settling time included: it is stepped
    best = {"one at a time": [np.inf, np.inf], "batch": [np.inf, np.inf]}
    for _ in range(repeats):
        wall, cpu, singles = timed(lambda: one_at_a_time(cases, duration))
        best["one at a time"] = [min(wall, best["one at a time"][0]),
                                 min(cpu, best["one at a time"][1])]  # fmt: skip
        wall, cpu, batch = timed(lambda: simulate_batch(cases, duration))
        best["batch"] = [min(wall, best["batch"][0]), min(cpu, best["batch"][1])]
    again = simulate_batch(cases, duration)
    repeated = all(np.array_equal(getattr(a, k), getattr(b, k)) for a, b in
                   zip(batch, again, strict=True) for k in SIGNALS)  # fmt: skip
    worst = max(rms(getattr(b, k) - getattr(s, k)) / rms(getattr(s, k))
                for s, b in zip(singles, batch, strict=True) for k in SIGNALS)  # fmt: skip
    print(f"grid {args.grid!r}: {len(cases)} li2017 cases of {duration:g} s (+0.05 s "
          f"settling), 5120 Hz, best of {repeats} interleaved rounds; batch against one at "
          f"a time: largest RMS difference {worst:.1e} of the signal's RMS (tolerance "
          f"{TOLERANCE:g}: {worst <= TOLERANCE}); a batch run again gives the same bits: "
          f"{repeated}")  # fmt: skip
    print(f"{'':16s} {'wall s':>8s} {'CPU s':>8s} {'sim s/wall s':>13s} {'sim s/CPU s':>12s}")
    for label, (wall, cpu) in best.items():
        print(
            f"{label:16s} {wall:8.3f} {cpu:8.3f} {simulated / wall:13.1f} {simulated / cpu:12.1f}"
        )
    one, batch_t = best["one at a time"], best["batch"]
    print(
        f"ratio (batch / one at a time): {one[0] / batch_t[0]:.2f}x wall, "
        f"{one[1] / batch_t[1]:.2f}x CPU"
    )


if __name__ == "__main__":
    main()
