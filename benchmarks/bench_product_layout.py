"""Benchmark: the step's dense product per case, one case at a time against a batch laid
out with the case innermost (``work[j, case]``), on one core.

The product is li2017's: 40 rows (39 DOF padded to a multiple of 8) × 96 columns, single
precision. Variants:

- ``one case (kernel)``: the compiled kernel's product (``kernel._product``: eight rows at
  a time, each dot product vectorised over j with reassociation);
- ``one case, rows vectorised``: each sum in the order of j, the loop over the rows
  innermost (an axpy per column, no reassociation needed);
- ``case innermost, B cases``: each sum in the order of j, the loop over the cases
  innermost (no reduction across the vector lanes, so no reassociation: every case's sums
  are those of the row-vectorised single case, bit for bit, whatever B), four rows at a
  time;
- ``tiled, B cases``: the batched kernel's product (:func:`epicycle.dynamics.tile.accumulate`:
  eight rows × eight cases at a time, accumulators in registers, each sum in the order of
  j with one fused multiply–add per term);
- ``BLAS sgemm, B cases``: ``numpy.dot`` of the operator and a (columns × B) block, which
  Numba hands to the BLAS NumPy was built with (OpenBLAS here), and whether each case's
  column comes out the same bit for bit as that case alone (B = 1) and as in a batch of
  32: the library sums a column in an order that depends on where the column falls in
  its panels, so a case's product would depend on the batch.

Each figure is the best CPU time per case of ``--repeats`` rounds (the machine may be
shared).

    NUMBA_NUM_THREADS=1 python benchmarks/bench_product_layout.py
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np
from numba import njit

from epicycle.dynamics.kernel import _product
from epicycle.dynamics.tile import TILE, accumulate

from machine import describe

ROWS, COLUMNS = 40, 96
#: no reassociation: each sum is taken in the order of j
STRICT = {"contract", "nsz", "arcp"}


@njit(nogil=True)
def one_case_kernel(reps, work, out, s_force, operator):
    for _ in range(reps):
        work[0] += np.float32(1e-9)  # a new input each time
        _product(work, out, s_force, operator)
    return out[0]


@njit(nogil=True, fastmath=STRICT)
def one_case_rows(reps, work, out, operator_t):
    for _ in range(reps):
        work[0] += np.float32(1e-9)
        out[:] = 0.0
        for j in range(operator_t.shape[0]):
            x = work[j]
            for i in range(operator_t.shape[1]):
                out[i] += operator_t[j, i] * x
    return out[0]


@njit(nogil=True, fastmath=STRICT)
def cases_innermost(reps, work, out, operator):
    cases = work.shape[1]
    acc = np.empty((4, cases), np.float32)
    for _ in range(reps):
        work[0, 0] += np.float32(1e-9)
        for i in range(0, operator.shape[0], 4):
            acc[:] = 0.0
            for j in range(operator.shape[1]):
                w0, w1, w2, w3 = (
                    operator[i, j],
                    operator[i + 1, j],
                    operator[i + 2, j],
                    operator[i + 3, j],
                )
                for c in range(cases):
                    x = work[j, c]
                    acc[0, c] += w0 * x
                    acc[1, c] += w1 * x
                    acc[2, c] += w2 * x
                    acc[3, c] += w3 * x
            out[i : i + 4] = acc
    return out[0, 0]


@njit(nogil=True)
def tiled_cases(reps, work, out, operator):
    rows, columns = operator.shape
    cases = work.shape[1]
    weights, x, result = (
        operator.reshape(operator.size),
        work.reshape(work.size),
        out.reshape(out.size),
    )
    for _ in range(reps):
        work[0, 0] += np.float32(1e-9)
        for i in range(0, rows, TILE):
            for c in range(0, cases, TILE):
                accumulate(weights, i * columns, 1, columns, x, c, cases, 0, columns, result,
                           i * cases + c, cases, False)  # fmt: skip
    return out[0, 0]


@njit(nogil=True)
def blas_cases(reps, work, out, operator):
    for _ in range(reps):
        work[0, 0] += np.float32(1e-9)
        np.dot(operator, work, out)
    return out[0, 0]


def blas_columns_as_alone(operator, block) -> tuple[bool, bool]:
    """(each column of operator · block equals that column's product alone, … equals it
    in a batch of 32 columns)."""
    together = operator @ block
    alone = all(np.array_equal(together[:, c], (operator @ block[:, c : c + 1])[:, 0])
                for c in range(block.shape[1]))  # fmt: skip
    wide = np.concatenate([block, np.ones((block.shape[0], 32 - block.shape[1]), np.float32)],
                          axis=1) if block.shape[1] < 32 else block  # fmt: skip
    in_32 = np.array_equal(together, (operator @ wide)[:, : block.shape[1]])
    return alone, in_32


def best_per_call(run, args, reps: int, repeats: int) -> float:
    run(2, *args)  # compile
    best = np.inf
    for _ in range(repeats):
        clock = time.thread_time()
        run(reps, *args)
        best = min(best, time.thread_time() - clock)
    return best / reps


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    operator = rng.standard_normal((ROWS, COLUMNS)).astype(np.float32)
    work = rng.standard_normal(COLUMNS).astype(np.float32)
    print(describe())
    print(f"dense product {ROWS} x {COLUMNS}, float32, best CPU time of {args.repeats} rounds")
    kernel = best_per_call(one_case_kernel, (work.copy(), np.empty(ROWS), np.zeros(ROWS),
                                             operator), 4000, args.repeats)  # fmt: skip
    print(f"{'one case (kernel)':28s} {kernel * 1e6:7.3f} us per case")
    transposed = np.ascontiguousarray(operator.T)
    rows = best_per_call(one_case_rows, (work.copy(), np.empty(ROWS, np.float32), transposed),
                         1000, args.repeats)  # fmt: skip
    print(f"{'one case, rows vectorised':28s} {rows * 1e6:7.3f} us per case")
    for cases in (1, 4, 8, 16, 32):
        batch = rng.standard_normal((COLUMNS, cases)).astype(np.float32)
        out = np.empty((ROWS, cases), np.float32)
        per_call = best_per_call(cases_innermost, (batch, out, operator),
                                 max(50, 1000 // cases), args.repeats)  # fmt: skip
        label = f"case innermost, {cases} cases"
        print(f"{label:28s} {per_call / cases * 1e6:7.3f} us per case")
    for cases in (8, 16, 32):
        batch = rng.standard_normal((COLUMNS, cases)).astype(np.float32)
        out = np.empty((ROWS, cases), np.float32)
        per_call = best_per_call(tiled_cases, (batch, out, operator), max(50, 4000 // cases),
                                 args.repeats)  # fmt: skip
        label = f"tiled, {cases} cases"
        print(f"{label:28s} {per_call / cases * 1e6:7.3f} us per case")
    for cases in (1, 4, 8, 16, 32):
        batch = rng.standard_normal((COLUMNS, cases)).astype(np.float32)
        out = np.empty((ROWS, cases), np.float32)
        per_call = best_per_call(blas_cases, (batch.copy(), out, operator),
                                 max(200, 4000 // cases), args.repeats)  # fmt: skip
        alone, in_32 = blas_columns_as_alone(operator, batch)
        label = f"BLAS sgemm, {cases} cases"
        print(f"{label:28s} {per_call / cases * 1e6:7.3f} us per case; each case as alone: "
              f"{alone}, as in a batch of 32: {in_32}")  # fmt: skip


if __name__ == "__main__":
    main()
