"""Benchmark: a simulated dataset of li2017 on one and two dask.distributed workers.

Healthy and a missing tooth on each planet group (4 faults) × 4 input speeds (400, 700,
1000, 1300 r/min) at 200 N·m, 20 s records at 5120 Hz, noise-free and at 0 dB: 16
simulations, 32 records (``--speeds 8``: 32 simulations, 64 records). Reported: the wall
time of the whole sweep (starting the local cluster, the simulations, writing the HDF5
records and the manifest) in this process and with ``workers=1`` and ``workers=2``
(``epicycle sweep --workers N``: one task per simulation, one thread and one BLAS thread
per worker), the time a local cluster takes to start, simulated seconds per wall second,
and the speed-up from one worker to two. The issue asks ≥ 1.7× on a 2-core machine. With
each wall time, the CPU time of this process (the scheduler, the nannies, writing the
records) and of the worker processes: on a loaded machine the wall times say little, and
the CPU times say what each part costs.

    python benchmarks/bench_sweep.py                      # the measurement
    python benchmarks/bench_sweep.py --duration 1         # a quick check that it runs
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time

import numpy as np

import epicycle
from epicycle.workflows.cluster import local_cluster
from epicycle.workflows.demo import demo_cases
from epicycle.workflows.sweep import SweepSpec, run_sweep

from machine import cpu_name


def cpu_s(who: int) -> float:
    """User + system CPU seconds of this process (``RUSAGE_SELF``, every thread) or of
    its ended children (``RUSAGE_CHILDREN``: a local cluster's workers, once stopped)."""
    usage = resource.getrusage(who)
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=20.0, help="record length (s)")
    parser.add_argument("--speeds", type=int, default=4, help="input speeds, 400-1300 r/min")
    args = parser.parse_args()
    gs = epicycle.load_preset("li2017")
    spec = SweepSpec.checked(
        faults=[fault for _, fault, _ in demo_cases(gs)],
        speeds_rpm=[float(s) for s in np.linspace(400, 1300, args.speeds)],
        loads_nm=[200], snr_db=[None, 0.0], duration_s=args.duration,
    )  # fmt: skip
    simulations = len(spec.faults) * len(spec.speeds_rpm)
    simulated = simulations * (spec.duration_s + spec.settle_s)
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.2f} before the run")  # fmt: skip
    print(f"{simulations} simulations, {2 * simulations} records of {spec.duration_s:g} s")
    with tempfile.TemporaryDirectory() as scratch:
        # the compiled kernels cached on disk by a worker, not loaded here: the workers,
        # forked from this process on Linux, load them at their first simulation as those
        # of `epicycle sweep --workers N` do (so the runs on workers come first)
        run_sweep(gs, spec.model_copy(update={"duration_s": 0.05}), f"{scratch}/warm", workers=1)
        start = time.perf_counter()
        with local_cluster(2):
            started = time.perf_counter() - start
        print(f"a local cluster of 2 workers starts and stops in {started:.1f} s")
        walls = {}
        for workers in (1, 2, None):
            start = time.perf_counter()
            own, theirs = cpu_s(resource.RUSAGE_SELF), cpu_s(resource.RUSAGE_CHILDREN)
            result = run_sweep(gs, spec, f"{scratch}/{workers}", workers=workers)
            walls[workers] = time.perf_counter() - start
            own, theirs = (
                cpu_s(resource.RUSAGE_SELF) - own,
                cpu_s(resource.RUSAGE_CHILDREN) - theirs,
            )
            where = "in this process" if workers is None else f"workers={workers}"
            print(f"{where}: {result.simulations} simulations, {len(result.rows)} records in "
                  f"{walls[workers]:.1f} s, {simulated / walls[workers]:.1f} simulated s per "
                  f"wall s; CPU {own:.1f} s here, {theirs:.1f} s in the workers; load average "
                  f"{os.getloadavg()[0]:.2f}")  # fmt: skip
    print(f"speed-up from one worker to two: {walls[1] / walls[2]:.2f}x "
          f"(from this process to two workers: {walls[None] / walls[2]:.2f}x)")  # fmt: skip


if __name__ == "__main__":
    main()
