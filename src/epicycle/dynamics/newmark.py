"""The compiled run: the fixed-step Newmark schemes of :mod:`epicycle.dynamics.kernel`.

:func:`run_newmark` lays out the model's constant arrays and operators once per model,
then calls the kernel chunk by chunk (reporting progress between chunks) and stops with a
:class:`~epicycle.dynamics.errors.SimulationError` if the response diverges. The kernel
module is imported inside the function, so that importing :mod:`epicycle.dynamics` loads
no compiled code.

Why a fixed step with the mesh stiffness taken explicitly: the model is linear, its
stiffness jumps every time a tooth pair enters or leaves contact, and its highest modes
(~19 kHz for li2017) lie far above the band of interest. Adaptive implicit solvers shrink
their steps at every jump and refactor their matrices; a fixed step of ~16 µs with one
constant matrix costs a few thousand multiply–adds, needs no factorisation, and resolves
the jumps as they come.

The one dense product per step and the output filter run in single precision by default
(``precision="mixed"``), from the static deflection at peak stiffness so that the static
load stays out of the rounding; see :func:`~epicycle.dynamics.integrate.simulate` and
:mod:`epicycle.dynamics.kernel`.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationArgumentError, SimulationError
from epicycle.dynamics.stability import growth_error
from epicycle.dynamics.static import rigid_body_mode, static_deflection
from epicycle.dynamics.stepping import StepChoice, mesh_stiffness_range
from epicycle.dynamics.threads import one_blas_thread

__all__ = ["PRECISIONS", "lockstep_key", "run_newmark", "run_newmark_batch"]

#: Precision of the compiled schemes' dense product and output filter (the state, its
#: update and the mesh forces are double either way; see :func:`simulate`).
PRECISIONS = {"mixed": np.float32, "double": np.float64}


def _shared_lookups(model: GearSetModel) -> NDArray[np.int64]:
    """For each mesh instance, the first instance with the same k_g(t) (itself if none):
    same table, same pitch passages, no damaged tooth."""
    plan = model.plan
    same = np.arange(len(plan.pitch_time_s), dtype=np.int64)
    healthy = np.diff(plan.dmg_ptr) == 0
    for i in range(same.size):
        for j in range(i):
            if (healthy[i] and healthy[j] and plan.table_of[i] == plan.table_of[j]
                    and abs(plan.pitch_time_s[i] - plan.pitch_time_s[j])
                    <= 1e-12 * plan.mesh_period_s[i]):  # fmt: skip
                same[i] = same[j]
                break
    return same


def _mesh_rows(model: GearSetModel) -> tuple[NDArray[np.uint64], NDArray[np.float64]]:
    g = model.mesh_gradients
    width = max(int(np.count_nonzero(row)) for row in g)
    # unsigned, so that the compiled gathers need no test for negative indices
    idx = np.zeros((g.shape[0], width), dtype=np.uint64)
    val = np.zeros((g.shape[0], width))
    for i, row in enumerate(g):
        nz = np.flatnonzero(row)
        idx[i, : nz.size] = nz
        val[i, : nz.size] = row[nz]
    return idx, val


@dataclass(frozen=True)
class _KernelArrays:
    """The constant arrays the compiled kernel works with, laid out once per model; the
    operators of each (step, β) are kept in ``operators``."""

    m_diag: NDArray[np.float64]
    g_idx: NDArray[np.uint64]
    g_val: NDArray[np.float64]
    k_ref: NDArray[np.float64]
    tables: tuple
    operators: dict


def _reference_stiffness(model: GearSetModel) -> NDArray[np.float64]:
    """k_ref of the kernel: each instance's peak stiffness to nine significant digits.

    K̂ need only be near the peak (see :mod:`epicycle.dynamics.kernel`). The peak is found
    on a time grid that scales with the speed, so at two speeds it differs by round-off;
    rounded, it is the same at every speed and load, and so is the kernel's operator,
    which lets cases of one gear set at different speeds step in one batch."""
    return np.array([float(f"{k:.8e}") for k in mesh_stiffness_range(model)[1]])


def _kernel_arrays(model: GearSetModel) -> _KernelArrays:
    if "_kernel_arrays" not in model.__dict__:
        g_idx, g_val = _mesh_rows(model)
        tables = (*model.plan.kernel_arrays, _shared_lookups(model))
        model.__dict__["_kernel_arrays"] = _KernelArrays(
            np.diag(model.mass_matrix()).copy(), g_idx, g_val, _reference_stiffness(model),
            tuple(np.ascontiguousarray(x) for x in tables), {},
        )  # fmt: skip
    return model.__dict__["_kernel_arrays"]


def _operators(
    model: GearSetModel, arrays: _KernelArrays, h: float | None, beta: float,
    dtype: type = np.float64,
) -> tuple[NDArray[np.float64], NDArray, NDArray[np.float64]]:  # fmt: skip
    """S (F − K̂ q̂), [S K̂ | S C | S Gᵀ] and q̂ of the kernel (see
    :func:`~epicycle.dynamics.kernel.run`), S = (M + h/2 C + β h² K̂)⁻¹ or, with ``h=None``,
    M⁻¹, and q̂ the static deflection at K̂; zero-padded to a multiple of the kernel's
    BLOCK rows and LANES columns. The matrix is rounded to ``dtype``. Built once per
    (step, β, precision), on one BLAS thread."""
    from epicycle.dynamics.kernel import BLOCK, LANES

    key = (h, beta, dtype)
    if key not in arrays.operators:
        with one_blas_thread():
            g = model.mesh_gradients
            k_hat = model.support_stiffness + (g.T * arrays.k_ref) @ g
            c = model.damping_matrix()
            offset = static_deflection(model, k_hat, rigid_body_mode(model))
            if h is None:
                solve = np.diag(1.0 / arrays.m_diag)
            else:
                solve = np.linalg.inv(np.diag(arrays.m_diag) + 0.5 * h * c + beta * h * h * k_hat)
            rows = -(-model.n_dof // BLOCK) * BLOCK
            s_force = np.zeros(rows)
            s_force[: model.n_dof] = solve @ (model.force_vector() - k_hat @ offset)
            columns = 2 * model.n_dof + g.shape[0]
            operator = np.zeros((rows, -(-columns // LANES) * LANES))
            operator[: model.n_dof, :columns] = solve @ np.hstack([k_hat, c, g.T])
        arrays.operators[key] = s_force, operator.astype(dtype), offset
    return arrays.operators[key]


def _external_forces(models, t0: float, choice: StepChoice, steps: int, rows: int):
    """The bearing defects' forces of each case (:mod:`epicycle.dynamics.bearing_defect`)
    as the kernel takes them: S b for each pattern b, S = (M + h/2 C + β h² K̂)⁻¹, padded
    to ``rows``, and their histories over the steps; none when no case has a defect."""
    from epicycle.dynamics.bearing_defect import bearing_forces

    forces = [bearing_forces(model) for model in models]
    width = max(len(f) for f in forces)
    columns = np.zeros((len(models), width, rows))
    history = np.zeros((len(models), steps if width else 1, width))
    h, beta = choice.step_s, choice.beta
    for b, (model, case) in enumerate(zip(models, forces, strict=True)):
        if not case:
            continue
        arrays = _kernel_arrays(model)
        with one_blas_thread():
            g = model.mesh_gradients
            k_hat = model.support_stiffness + (g.T * arrays.k_ref) @ g
            system = (
                np.diag(arrays.m_diag) + 0.5 * h * model.damping_matrix() + beta * h * h * k_hat
            )
            solved = np.linalg.solve(system, np.array([f.pattern for f in case]).T)
        columns[b, : len(case), : model.n_dof] = solved.T
        for k, force in enumerate(case):
            history[b, :, k] = force.history(t0, h, steps)
    return columns, history


def lockstep_key(model: GearSetModel, choice: StepChoice, precision: str = "mixed") -> bytes:
    """What cases stepped in one batch of :func:`run_newmark_batch` must share: the step,
    β, the kernel's operator [S K̂ | S C | S Gᵀ] in its precision, the mesh gradients and
    the reference stiffnesses (a digest of their bytes). Cases of one gear set at any
    speed, load and tooth faults share it; another gear set, support or damping does
    not."""
    arrays = _kernel_arrays(model)
    operator = _operators(model, arrays, choice.step_s, choice.beta, PRECISIONS[precision])[1]
    digest = hashlib.sha256(repr((choice.step_s, choice.beta, choice.substeps)).encode())
    for part in (operator, arrays.g_idx, arrays.g_val, arrays.k_ref):
        digest.update(repr(part.shape).encode())
        digest.update(np.ascontiguousarray(part).tobytes())
    return digest.digest()


def _batch_plan(models: Sequence[GearSetModel], ripple: NDArray[np.float64]) -> tuple:
    """The stiffness plans of ``models`` as one plan, instances case after case, in which
    an instance whose k_g(t) is computed from the same inputs as an earlier one's (same
    table, pitch passage and period, no damaged tooth), in any case, shares its lookup:
    each instance then gets the value its own case's plan would give, bit for bit."""
    tables = [model.plan for model in models]
    width = max(plan.tables.shape[1] for plan in tables)
    table_start = np.cumsum([0] + [plan.tables.shape[0] for plan in tables])
    damage_start = np.cumsum([0] + [plan.dmg_teeth.size for plan in tables])
    merged_tables = np.zeros((table_start[-1], width))
    for plan, first in zip(tables, table_start, strict=False):
        merged_tables[first : first + plan.tables.shape[0], : plan.tables.shape[1]] = plan.tables
    same = []
    roots: dict[bytes, int] = {}
    for b, model in enumerate(models):
        plan = model.plan
        own = _kernel_arrays(model).tables[-1]
        healthy = np.diff(plan.dmg_ptr) == 0
        for i in range(own.size):
            root = int(own[i])
            h = plan.table_of[root]
            index = b * own.size + i
            if not healthy[root]:  # a damaged instance has a lookup of its own
                same.append(index)
                continue
            key = b"".join(np.asarray(x).tobytes() for x in (
                plan.pitch_time_s[root], plan.mesh_period_s[root], plan.u_lo[h], plan.du[h],
                plan.npts[h], plan.tables[h]))  # fmt: skip
            same.append(roots.setdefault(key, index))
    cat = np.concatenate
    merged = (
        cat([p.pitch_time_s for p in tables]), cat([p.mesh_period_s for p in tables]),
        cat([p.table_of + first for p, first in zip(tables, table_start, strict=False)]),
        cat([p.u_lo for p in tables]), cat([p.du for p in tables]),
        cat([p.npts for p in tables]), merged_tables,
        cat([[0]] + [p.dmg_ptr[1:] + first for p, first in zip(tables, damage_start,
                                                                strict=False)]),
        cat([p.dmg_teeth for p in tables]), cat([p.dmg_zero for p in tables]),
        cat([p.dmg_tooth for p in tables]),
        cat([p.dmg_table + first for p, first in zip(tables, table_start, strict=False)]),
        np.array(same, dtype=np.int64),
    )  # fmt: skip
    kinds = _kernel_arrays(models[0]).tables
    return (
        *(np.ascontiguousarray(x, dtype=k.dtype) for x, k in zip(merged, kinds, strict=True)),
        ripple,
    )


def run_newmark(model, t0, n_out, choice, q0, v0, rigid, progress, chunk_s, fs_hz, fir, limit,
                ripple_amplitude=0.0, ripple_hz=1.0, precision="mixed", sink=None):  # fmt: skip
    """One case: :func:`run_newmark_batch` of a batch of one (the outputs unbatched, and
    so are the rows handed to ``sink``)."""
    batch_sink = None if sink is None else (lambda first, *rows: sink(first, *(x[0] for x in rows)))
    *out, stepping_s = run_newmark_batch(
        [model], t0, n_out, choice, [q0], [v0], [rigid], progress, chunk_s, fs_hz, fir,
        [limit], ripple_amplitude, ripple_hz, precision, sink=batch_sink,
    )  # fmt: skip
    if sink is not None:
        return None, None, None, None, stepping_s
    return (*(x[0] for x in out), stepping_s)


def run_newmark_batch(models, t0, n_out, choice, q0s, v0s, rigids, progress, chunk_s, fs_hz,
                      fir, limits, ripple_amplitude=0.0, ripple_hz=1.0,
                      precision="mixed", sink=None, tiled=False):  # fmt: skip
    """Step the cases of ``models`` (one :func:`lockstep_key`; initial states ``q0s``,
    ``v0s``, rigid-body modes ``rigids``, divergence ``limits``) in lock-step in one
    compiled kernel; returns their displacements, velocities, accelerations and mesh
    forces, each an array (case, sample, ·), and the stepping's wall time.

    Untiled, each case's results are bit for bit those of a batch of one (``simulate``'s).
    ``tiled``: the product, the filter and the mesh deflections vectorised over the cases
    (:mod:`epicycle.dynamics.tile`; the state padded to a multiple of the tile's TILE
    cases, see :func:`~epicycle.dynamics.kernel.run`); each case's results are then bit
    for bit the same in any tiled batch, whatever its width, its place in it and the other
    cases, and differ from the untiled ones by the rounding of the product's sums.

    With ``sink``, the outputs are kept in a window of about one chunk (``chunk_s``) and
    handed over as they are final: ``sink(first_sample, q, v, a, mesh_force)`` with the
    rows (case, sample, ·) of samples ``first_sample`` onwards, in order, every sample
    once; the arrays are reused after the call returns, and the four outputs returned are
    None. The numbers are the same either way: the kernel computes them the same, only
    where it puts them differs."""
    from epicycle.dynamics.kernel import run, start
    from epicycle.dynamics.tile import TILE

    real = len(models)
    # the kernel's columns: a tiled batch is padded with cases that stay at rest
    cases = -(-real // TILE) * TILE if tiled else real
    keys = {lockstep_key(model, choice, precision) for model in models}
    if len(keys) != 1:
        raise SimulationArgumentError("the cases of one batch must share a lockstep_key")
    arrays = [_kernel_arrays(model) for model in models]
    n, n_g = models[0].n_dof, arrays[0].g_idx.shape[0]
    ripple = np.array([ripple_amplitude, 2.0 * math.pi * ripple_hz if ripple_amplitude else 1.0])
    plan = _batch_plan(models, ripple)
    # the kernel's state: one column per case (see kernel.run)
    width = max(0 if r is None else n for r in rigids)
    rigid_vec, rigid_m = np.zeros((width, cases)), np.zeros((width, cases))
    for b, rigid in enumerate(rigids):  # the padding's columns stay zero
        if rigid is not None:
            rigid_vec[:, b], rigid_m[:, b] = rigid, arrays[b].m_diag * rigid
    dtype = PRECISIONS[precision]
    operators = [_operators(m, x, choice.step_s, choice.beta, dtype)
                 for m, x in zip(models, arrays, strict=True)]  # fmt: skip
    operator = operators[0][1]
    s_force = np.stack([o[0] for o in operators])
    offset, q, v, a = (np.zeros((n, cases)) for _ in range(4))
    offset[:, :real] = np.stack([o[2] for o in operators], axis=1)
    q[:, :real] = np.array(q0s, dtype=float).T
    v[:, :real] = np.array(v0s, dtype=float).T
    # the filter history, rows padded like the operators', in the precision of the product
    ring = np.zeros((fir.size, s_force.shape[1], cases), dtype)
    k_now = np.empty((real, n_g))
    g_idx, g_val, k_ref = arrays[0].g_idx, arrays[0].g_val, arrays[0].k_ref
    for b in range(real):
        a_start, ring_start = np.empty(n), np.empty(ring.shape[:2], dtype)
        start(t0, choice.step_s, q[:, b].copy(), v[:, b].copy(), a_start, ring_start, k_now[b],
              g_idx, g_val, k_ref, *_operators(models[b], arrays[b], None, 0.0),
              (*arrays[b].tables, ripple))  # fmt: skip
        a[:, b], ring[:, :, b] = a_start, ring_start
    c_mesh = np.stack([model.mesh_damping for model in models])
    limit = np.full(cases, np.inf)
    limit[:real] = limits
    delay = (fir.size - 1) // 2
    total = (n_out - 1) * choice.substeps + delay
    chunk = max(1, round(chunk_s * fs_hz) * choice.substeps)
    rows = n_out if sink is None else min(n_out, window_rows(chunk, delay, choice.substeps))
    out = [np.empty((real, rows, n)), np.empty((real, rows, n)), np.empty((real, rows, n)),
           np.empty((real, rows, n_g))]  # fmt: skip
    base = 0  # the sample in the first row of ``out``

    ext_cols, ext_force = _external_forces(models, t0, choice, total + 1, s_force.shape[1])
    handed_over = np.empty((real, 0, n))  # a streamed run's last displacements handed over

    def advance(first: int, last: int) -> None:
        status, case = run(t0, choice.step_s, choice.beta, first, last, choice.substeps,
                           n_out, base, q, v, a, ring, k_now, g_idx, g_val, c_mesh, k_ref,
                           s_force, operator, offset, plan, fir, rigid_vec, rigid_m, *out,
                           limit, ext_cols, ext_force, tiled)  # fmt: skip
        if status >= 0:
            # the samples written before the trip (a streamed run: with the chunk handed
            # over last), for what grew and how fast
            written = out[0][case, : max(0, min(rows, status // choice.substeps - base))]
            written = np.concatenate([handed_over[case], written])
            error = growth_error(models[case], t0 + status * choice.step_s, fs_hz,
                                 choice.step_s, written)  # fmt: skip
            if real > 1:
                error = SimulationError(f"case {case} of the batch: {error}")
            raise error

    # Step 0 alone (it only writes the first output sample, which the run rewrites the
    # same) loads the compiled kernel from Numba's cache before the clock starts.
    advance(0, 0)
    clock = time.perf_counter()
    first = 0
    while first < total:
        last = min(total, first + chunk)
        advance(first, last)
        first = last
        if sink is not None:
            # A sample is final once the run has stepped past it: its point values are
            # written again at the step where a call ends (the next call starts there), its
            # filtered acceleration ``delay`` steps after it.
            done = n_out if last == total else (last - delay - 1) // choice.substeps + 1
            if done > base:
                sink(base, *(x[:, : done - base] for x in out))
                handed_over = out[0][:, : done - base].copy()
                for x in out:  # the rows already written for later samples move up
                    x[:, : rows - (done - base)] = x[:, done - base :]
                base = done
        if progress is not None:
            progress(min(1.0, first / total))
    if sink is not None:
        return None, None, None, None, time.perf_counter() - clock
    return *out, time.perf_counter() - clock


def window_rows(chunk_steps: int, delay: int, substeps: int) -> int:
    """Rows of the output window of a streamed run: the samples of one chunk of
    ``chunk_steps`` steps, those still waiting for their filtered acceleration (``delay``
    steps), and the two at the ends of the chunk."""
    return -(-(chunk_steps + delay) // substeps) + 3
