"""Benchmark: peak memory of ``epicycle simulate`` against the length of the record.

li2017 healthy at its operating point (700 r/min, 200 N·m), 5120 Hz, the default channel,
written to an HDF5 file without the states (``--no-states``), for records of 10 s, 60 s,
600 s and 3600 s:

- ``streamed``: ``epicycle simulate --preset li2017 --duration D -o record.h5 --no-states``,
  which writes the record to its file chunk by chunk
  (:func:`epicycle.dynamics.integrate.simulate_to_file`);
- ``in memory``: the path the command took before, ``simulate(...)`` then
  ``Response.save(..., states=False)``: every state of every sample in memory, and the
  file built in memory before it is written.

Each run is a fresh interpreter (a subprocess of this script), whose peak resident set
size (``resource.getrusage(RUSAGE_SELF).ru_maxrss``, which includes the ~200 MB of the
interpreter, NumPy, SciPy, Numba and h5py) it reports itself; the wall time is the
whole process's. The in-memory path keeps 3 × 39 + 15 doubles a sample (5.4 MB a second
of record at 5120 Hz), so by default it runs only up to ``--in-memory-max`` (60 s): an
hour would need ~20 GB.

    python benchmarks/bench_memory_simulate.py                       # 10 s, 60 s, 600 s, 3600 s
    python benchmarks/bench_memory_simulate.py --durations 10 60     # a quick look
    python benchmarks/bench_memory_simulate.py --in-memory-max 600   # the old path to 10 min
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import describe

DURATIONS = (10.0, 60.0, 600.0, 3600.0)
#: The issue's target for a one-hour record at 5120 Hz.
TARGET_BYTES = 10**9


def child(mode: str, duration_s: float, path: Path) -> None:
    """Run one simulation in this process and print its peak RSS in bytes."""
    import resource

    if mode == "streamed":
        from epicycle.cli import app

        args = ["simulate", "--preset", "li2017", "--duration", str(duration_s), "-o",
                str(path), "--no-states", "--force"]  # fmt: skip
        try:
            app(args, standalone_mode=False)
        except SystemExit as exc:  # Typer exits 0 after a command
            if exc.code:
                raise
    else:
        import epicycle
        from epicycle.dynamics.integrate import simulate

        response = simulate(epicycle.load_preset("li2017"), duration_s)
        response.save(path, states=False, overwrite=True)
    # Linux reports kilobytes
    print(f"PEAK {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}")


def measure(mode: str, duration_s: float, directory: Path) -> tuple[int, float]:
    """Peak RSS (bytes) and wall time (s) of one run in a fresh interpreter."""
    path = directory / f"{mode.replace(' ', '_')}-{duration_s:g}.h5"
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, __file__, "--child", mode, str(duration_s), str(path)],
        capture_output=True, text=True, env=env, check=False,
    )  # fmt: skip
    wall = time.perf_counter() - started
    path.unlink(missing_ok=True)
    peaks = [line for line in done.stdout.splitlines() if line.startswith("PEAK ")]
    if done.returncode != 0 or not peaks:
        raise RuntimeError(f"{mode} {duration_s:g} s failed:\n{done.stdout}\n{done.stderr}")
    return int(peaks[-1].split()[1]), wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--durations", type=float, nargs="+", default=DURATIONS)
    parser.add_argument("--in-memory-max", type=float, default=60.0,
                        help="longest record run on the in-memory path (s)")  # fmt: skip
    parser.add_argument("--child", nargs=3, metavar=("MODE", "DURATION", "PATH"),
                        help=argparse.SUPPRESS)  # fmt: skip
    args = parser.parse_args()
    if args.child:
        child(args.child[0], float(args.child[1]), Path(args.child[2]))
        return
    print(describe())
    print("li2017, 5120 Hz, rot_acc:r, --no-states; peak RSS of the whole process")
    print(f"{'record':>8}  {'path':<10} {'peak RSS':>10} {'wall':>9}")
    with tempfile.TemporaryDirectory() as scratch:
        for duration in args.durations:
            for mode in ("streamed", "in memory"):
                if mode == "in memory" and duration > args.in_memory_max:
                    continue
                peak, wall = measure(mode, duration, Path(scratch))
                mark = ""
                if mode == "streamed" and duration >= 3600:
                    mark = "  within 1 GB" if peak <= TARGET_BYTES else "  OVER 1 GB"
                print(f"{duration:>7g}s  {mode:<10} {peak / 1e6:>7.0f} MB {wall:>8.1f}s{mark}",
                      flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
