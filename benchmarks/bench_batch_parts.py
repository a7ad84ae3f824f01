"""Benchmark: where a step's time goes, one case (``simulate``'s kernel) against a tiled
batch of eight (``simulate_batch``'s), on one core.

The kernel (``epicycle.dynamics.kernel``) is run whole, then with one part taken out at a
time (a copy of its source with that part removed, compiled apart): the dense product,
the stiffness lookups (each mesh held at its reference stiffness instead), the mesh
deflections of the step, the output filter, the output samples (every ``substeps``
steps). A part's cost is the whole step's less the step without it. The cases: li2017 at
500, 700, 900 and 1100 r/min × {healthy, missing tooth on p1_1}, 200 N·m, 1024 output
samples at 5120 Hz. Figures: CPU µs per case and step, best of ``--repeats`` rounds, one
case and the batch interleaved. Each variant compiles first (~1 min).

    NUMBA_NUM_THREADS=1 python benchmarks/bench_batch_parts.py
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import epicycle
import epicycle.dynamics.kernel as kernel
from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.newmark import run_newmark_batch
from epicycle.dynamics.stability import divergence_limit
from epicycle.dynamics.static import rigid_body_mode, static_state
from epicycle.dynamics.stepping import choose_step, output_filter
from epicycle.gearset.faults import parse_fault

from machine import describe

#: (part, [(text of kernel.py, its replacement), ...])
PARTS = {
    "dense product": [
        (
            "            accumulate(operator_flat, i * columns, 1, columns, work_flat, c, cases, "
            "0, columns,\n                       product_flat, i * cases + c, cases, False)  "
            "# fmt: skip",
            "            pass",
        ),
        (
            "            _product(wb, a_case[b], s_force[b], operator)",
            "            pass",
        ),
    ],
    "stiffness lookups": [
        (
            "            _mesh_stiffness(t0, h, block_first,",
            "            if False: _mesh_stiffness(t0, h, block_first,",
        ),
        (
            "    k_block = np.empty((real * n_g, STIFFNESS_BLOCK))\n",
            "    k_block = np.empty((real * n_g, STIFFNESS_BLOCK))\n    for b in range(real):\n"
            "        for g in range(n_g):\n            k_block[b * n_g + g, :] = k_ref[g]\n",
        ),
    ],
    "mesh deflections": [
        (
            "        _deflections(q, g_idx, g_val, delta, g_dense)\n        if tiled:",
            "        if tiled:",
        )
    ],
    "output filter": [
        (
            "        if (filter_phase == 0 and 0 <= filter_sample < n_out",
            "        if (False and filter_phase == 0 and 0 <= filter_sample < n_out",
        )
    ],
    "output samples": [
        (
            "        if phase == 0:\n            if rigid.shape[0]:",
            "        if phase == 0 and step == 0:\n            if rigid.shape[0]:",
        )
    ],
}


def variant_run(part: str, directory: Path):
    """kernel.run with ``part`` taken out."""
    source = Path(kernel.__file__).read_text()
    for old, new in PARTS[part]:
        if source.count(old) != 1:
            sys.exit(f"bench_batch_parts: the kernel changed; update PARTS[{part!r}]")
        source = source.replace(old, new)
    path = directory / f"kernel_without_{part.replace(' ', '_')}.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.run


def cases() -> list[GearSetModel]:
    base = epicycle.load_preset("li2017")
    models = []
    for rpm in (500.0, 700.0, 900.0, 1100.0):
        gs = base.with_operating(input_speed_rpm=rpm, load_torque_nm=200.0)
        for fault in (None, "missing_tooth:p1_1"):
            models.append(GearSetModel(gs, [] if fault is None else [parse_fault(fault, gs)]))
    return models


def stepping_cpu_s(models, choice, fir, n_out: int, tiled: bool) -> float:
    rigid = [rigid_body_mode(m) for m in models]
    q0 = [static_state(m, -0.05, r) for m, r in zip(models, rigid, strict=True)]
    limits = [divergence_limit(q, q) for q in q0]
    v0 = [np.zeros(m.n_dof) for m in models]
    clock = time.process_time()
    run_newmark_batch(models, -0.05, n_out, choice, q0, v0, rigid, None, 0.25, 5120.0, fir,
                      limits, tiled=tiled)  # fmt: skip
    return time.process_time() - clock


def per_step_us(models, choice, fir, repeats: int, n_out: int = 1024) -> tuple[float, float]:
    """(one case at a time, a tiled batch of all): CPU µs per case and step, best of
    ``repeats`` interleaved rounds."""
    stepping_cpu_s(models[:1], choice, fir, 4, False)  # compile or load
    stepping_cpu_s(models, choice, fir, 4, True)
    one = batch = np.inf
    for _ in range(repeats):
        one = min(one, sum(stepping_cpu_s([m], choice, fir, n_out, False) for m in models))
        batch = min(batch, stepping_cpu_s(models, choice, fir, n_out, True))
    steps = len(models) * n_out * choice.substeps
    return one / steps * 1e6, batch / steps * 1e6


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    models = cases()
    choice = choose_step(models[0], 5120.0, None, "fox-goodwin")
    fir = output_filter(choice.substeps)
    print(describe())
    print(f"li2017, 8 cases, CPU us per case and step, best of {args.repeats} rounds")
    print(f"{'part':20s} {'one case':>9s} {'batch of 8':>11s}")
    whole = per_step_us(models, choice, fir, args.repeats)
    print(
        f"{'whole step':20s} {whole[0]:9.3f} {whole[1]:11.3f}   (ratio {whole[0] / whole[1]:.2f})"
    )
    run = kernel.run
    with tempfile.TemporaryDirectory() as directory:
        try:
            for part in PARTS:
                kernel.run = variant_run(part, Path(directory))
                without = per_step_us(models, choice, fir, args.repeats)
                print(f"{part:20s} {whole[0] - without[0]:9.3f} {whole[1] - without[1]:11.3f}")
        finally:
            kernel.run = run


if __name__ == "__main__":
    main()
