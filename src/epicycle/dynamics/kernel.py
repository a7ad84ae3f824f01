"""The compiled time-stepping kernel (Numba): Newmark steps with explicit mesh stiffness.

The scheme is Newmark's method (γ = ½) in predictor form, with the damping force taken
at the end-of-step velocity and each mesh stiffness averaged over the steps either side
of the instant it is applied, with the scheme's own weight (the hat of
:func:`~epicycle.stiffness.kernel.window_stiffness`: so that a tooth pair entering or
leaving contact mid-step delivers the right impulse at the right instant, wherever in
the step it falls, and the scheme stays second-order accurate through the jumps):

    q̃ = q + h v + h²/2 a,   v½ = v + h/2 a
    (M + h/2 C + β h² K̂) a⁺ = F − K(t⁺) q̃ − C v½ + β h² K̂ a
    q⁺ = q̃ + β h² (a⁺ − a),   v⁺ = v½ + h/2 a⁺

K̂ is a constant stiffness matrix (the one with every mesh at its peak stiffness), so the
matrix on the left is inverted once. With K(t) = K̂ this is exactly Newmark's method with
parameter β; otherwise the implicit increment β h² (a⁺ − a) is taken at K̂ instead of
K(t⁺), which perturbs each step by (K̂ − K(t⁺)) β h² (a⁺ − a) = O(h³), keeping the scheme
second order. β = 0 gives explicit central differences, β = 1/12 the Fox–Goodwin
scheme, whose period error is of fourth order and whose undamped stability limit is
√6/ω_max instead of 2/ω_max (see :mod:`epicycle.dynamics.stepping`).

Taking the damping implicitly keeps the stability limit of the undamped scheme however
heavily the bearings are damped (li2017's 1e5 N·s/m bearings are overdamped; an explicit
damping force would need a step ten times smaller). A step costs the fifteen mesh
deflections (six coordinates each), one dense product of the inverted matrix folded with
K̂, C and the mesh gradients (see :func:`run`), and its share of the table lookups, which
depend on time only and are done for :data:`STIFFNESS_BLOCK` steps at a time.

Outputs are taken every ``substeps`` steps. Accelerations pass a linear-phase FIR
low-pass filter before they are sampled, as in a data-acquisition system, so that the
mesh modes above the output Nyquist frequency do not fold into the band; displacements,
velocities and mesh forces are point samples.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from epicycle.dynamics.tile import TILE, accumulate
from epicycle.stiffness.kernel import window_stiffness

__all__ = ["BLOCK", "LANES", "STIFFNESS_BLOCK", "run", "start"]

# Numba's cache does not notice edits to the functions inlined from
# epicycle.stiffness.kernel: after changing that file, delete the *.nbi/*.nbc files.

# Reassociation lets LLVM vectorise the dense product's dot products; NaN and infinity
# semantics are kept so that a diverging run is still caught.
_FAST = {"reassoc", "contract", "nsz", "arcp"}
# Everything else in a step runs with the case innermost and without reassociation: each
# case's sums are taken in one order whatever the batch's width, so that its results do
# not depend on the other cases, while LLVM vectorises across the cases.
_STRICT = {"contract", "nsz", "arcp"}

#: Rows of the dense solve handled together; its matrix is padded to a multiple of this.
BLOCK = 8
#: Doubles per AVX2 vector register; the dense matrix's columns are padded to a multiple
#: of this, which spares the product a scalar remainder loop (~20 % of its time). li2017's
#: 93 columns become 96, also a whole number of single-precision vectors (eight floats).
LANES = 4
#: Steps whose mesh stiffnesses are looked up together (it depends on time only).
STIFFNESS_BLOCK = 64


@njit(cache=True, nogil=True, fastmath=_FAST)
def _mesh_stiffness(
    t0, h, first, times, k_block, pitch, period, table_of, u_lo, du, npts, tables,
    dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same, ripple,
):  # fmt: skip
    """k_block[g, s] = k_g averaged as the scheme takes it around step first + s (at
    t0 + (first + s)·h: weighted by the hat over the steps either side), for
    s < times.size and every mesh (``times`` is filled)."""
    for s in range(times.size):
        t = t0 + (first + s) * h
        # A slow speed ripple ε sin(2π f t) advances the gears' angles, and so the mesh
        # timing, by ε/(2π f)·(1 − cos 2π f t) seconds of nominal running.
        if ripple[0] != 0.0:
            t = t + ripple[0] / ripple[1] * (1.0 - math.cos(ripple[1] * t))
        times[s] = t
    # planets meshing in phase share one lookup
    window_stiffness(times, h, same, k_block, pitch, period, table_of, u_lo, du, npts, tables,
                     dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table)  # fmt: skip


@njit(cache=True, nogil=True, fastmath=_FAST)
def _product(work, out, s_force, operator):
    """out = s_force − operator · work (see :func:`run`).

    The rows are taken eight at a time with one accumulator each so that they stream
    through the vector units while ``work`` is read once per block. The product runs in
    the precision of ``operator`` and ``work`` (single or double, see :func:`run`).
    """
    zero = operator.dtype.type(0)
    for i in range(0, out.size, BLOCK):
        a0 = zero
        a1 = zero
        a2 = zero
        a3 = zero
        a4 = zero
        a5 = zero
        a6 = zero
        a7 = zero
        for j in range(work.size):
            x = work[j]
            a0 += operator[i, j] * x
            a1 += operator[i + 1, j] * x
            a2 += operator[i + 2, j] * x
            a3 += operator[i + 3, j] * x
            a4 += operator[i + 4, j] * x
            a5 += operator[i + 5, j] * x
            a6 += operator[i + 6, j] * x
            a7 += operator[i + 7, j] * x
        out[i] = s_force[i] - a0
        out[i + 1] = s_force[i + 1] - a1
        out[i + 2] = s_force[i + 2] - a2
        out[i + 3] = s_force[i + 3] - a3
        out[i + 4] = s_force[i + 4] - a4
        out[i + 5] = s_force[i + 5] - a5
        out[i + 6] = s_force[i + 6] - a6
        out[i + 7] = s_force[i + 7] - a7


@njit(cache=True, nogil=True, fastmath=_STRICT)
def _deflections(x, g_idx, g_val, out, g_dense):
    """out[g, c] = (G x)[g] of case c, x with one column per case (summed in the order of
    the gradient's entries, vectorised over the cases). With a whole number of tiles of
    cases, G is taken dense (``g_dense``, rows padded to a multiple of TILE, and ``out``
    likewise) by :func:`~epicycle.dynamics.tile.accumulate`: its zeros add nothing, so the
    sums are the same, in the same order (the entries are in the order of the
    coordinates)."""
    cases = x.shape[1]
    if cases % TILE == 0:
        columns = x.shape[0]
        x_flat = x.reshape(x.size)
        out_flat = out.reshape(out.size)
        weights = g_dense.reshape(g_dense.size)
        for i in range(0, g_dense.shape[0], TILE):
            for c in range(0, cases, TILE):
                accumulate(weights, i * columns, 1, columns, x_flat, c, cases, 0, columns,
                           out_flat, i * cases + c, cases, False)  # fmt: skip
        return
    if cases == 1:
        # the same sums, without a loop over one case around each term
        for g in range(g_idx.shape[0]):
            total = 0.0
            for p in range(g_idx.shape[1]):
                total += g_val[g, p] * x[g_idx[g, p], 0]
            out[g, 0] = total
        return
    for g in range(g_idx.shape[0]):
        for c in range(cases):
            out[g, c] = 0.0
        for p in range(g_idx.shape[1]):
            weight = g_val[g, p]
            row = g_idx[g, p]
            for c in range(cases):
                out[g, c] += weight * x[row, c]


@njit(cache=True, nogil=True, fastmath=_STRICT)
def _tiled_product(z_flat, v_half_flat, k_block, column, k_now, k_ref, delta, work_t, work_flat,
                   operator_flat, product, product_flat, s_force_flat, a_new, a_new_flat,
                   ext_cols, ext_force, step):  # fmt: skip
    """a_new = s_force − operator · work of every case of a tiled batch (see :func:`run`),
    the bearing defects' forces added: the product's input laid out a column per case,
    the product TILE rows × TILE cases at a time."""
    columns, cases = work_t.shape
    rows = product.shape[0]
    width = z_flat.size
    n = width // cases
    n_g = k_ref.size
    real = k_now.shape[0]
    # rows 0 … n − 1 of work_t are z, rows n … 2n − 1 are v½, in the layout of the state
    for k in range(width):
        work_flat[k] = z_flat[k]
        work_flat[width + k] = v_half_flat[k]
    for g in range(n_g):
        for b in range(real):
            k = k_block[b * n_g + g, column]
            k_now[b, g] = k
            work_t[2 * n + g, b] = (k - k_ref[g]) * delta[g, b]
    for i in range(0, rows, TILE):
        for c in range(0, cases, TILE):
            accumulate(operator_flat, i * columns, 1, columns, work_flat, c, cases, 0, columns,
                       product_flat, i * cases + c, cases, False)  # fmt: skip
    for k in range(a_new_flat.size):
        a_new_flat[k] = s_force_flat[k] - product_flat[k]
    # the defects' forces as in run's one-case loop, written out here: a helper taking
    # a_new[:, b] (a strided column) made the tiled batch 10-14 % slower (bench_batch)
    for b in range(ext_cols.shape[0]):
        for k in range(ext_cols.shape[1]):
            push = ext_force[b, step + 1, k]
            if push != 0.0:
                pattern = ext_cols[b, k]
                for j in range(pattern.size):
                    a_new[j, b] += push * pattern[j]


@njit(cache=True, nogil=True, fastmath=_FAST)
def start(t0, h, q, v, a, ring, k_now, g_idx, g_val, k_ref, s_force, operator, offset, plan):
    """Acceleration and mesh stiffness at the initial state, with ``s_force``, ``operator``
    and ``offset`` those of :func:`run` for the inverse of M in place of
    (M + h/2 C + β h² K̂)⁻¹; the filter history is filled as if that state had held before
    ``t0``."""
    (pitch, period, table_of, u_lo, du, npts, tables,
     dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same, ripple) = plan  # fmt: skip
    out = np.empty(s_force.size)
    k_block = np.empty((k_now.size, 1))
    _mesh_stiffness(t0, h, 0, np.empty(1), k_block, pitch, period, table_of, u_lo, du,
                    npts, tables, dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same,
                    ripple)  # fmt: skip
    k_now[:] = k_block[:, 0]
    work = np.zeros(operator.shape[1], operator.dtype)
    work[: q.size] = q - offset
    work[q.size : 2 * q.size] = v
    delta = np.empty((k_now.size, 1))
    _deflections(q.reshape(q.size, 1), g_idx, g_val, delta, np.empty((0, q.size)))
    for g in range(k_now.size):
        work[2 * q.size + g] = (k_now[g] - k_ref[g]) * delta[g, 0]
    _product(work, out, s_force, operator)
    a[:] = out[: q.size]
    for s in range(ring.shape[0]):
        ring[s, :] = out


@njit(cache=True, nogil=True, fastmath=_STRICT)
def run(
    t0, h, beta, first_step, last_step, substeps, n_out, out_first, q, v, a, ring, k_now,
    g_idx, g_val, c_mesh, k_ref, s_force, operator, offset, plan,
    fir, rigid, rigid_m, out_q, out_v, out_a, out_mesh_force, limit, ext_cols, ext_force,
    tiled,
):  # fmt: skip
    """Step the states of a batch of cases (q, v, a: one column per case; the filter
    history ``ring``: (step, row, case)) from step ``first_step`` to ``last_step`` (step
    s is at t0 + s·h) and fill the output rows that fall in between. ``last_step`` is a
    multiple of ``substeps`` or the run's last step. The cases share the step, the time
    grid and ``operator``; one case is a batch of one.

    With S = (M + h/2 C + β h² K̂)⁻¹ and K̂ = K_b + Gᵀ diag(k_ref) G (every mesh at its
    peak stiffness), the scheme's right-hand side is F − K̂ z − C v½ − Gᵀ[(k − k_ref) ∘ G q̃]
    with z = q̃ − β h² a. With q̂ (``offset``, one column per case) the static deflection
    at K̂ (F = K̂ q̂), that is a⁺ = S (F − K̂ q̂) − [S K̂ | S C | S Gᵀ] · [z − q̂, v½,
    (k − k_ref) ∘ G q̃]: ``s_force`` = S (F − K̂ q̂) (one row per case) and ``operator``
    that matrix, rows zero-padded to a multiple of BLOCK and its columns to a multiple of
    LANES. ``ring`` holds the last len(fir) accelerations (a at step s in ring[s mod
    len(fir)]), rows padded like ``s_force``. Sample k is taken at step k·substeps; its
    filtered acceleration Σ fir[p] a[s − p] at step s = k·substeps + D, D = (len(fir) −
    1)/2 the filter's delay. The product and the filter run in the precision of
    ``operator`` and ``ring``; with single precision, only they are rounded (the state
    and its update stay double). Taking z from q̂ rather than from 0 keeps the static
    load out of that product: it would otherwise be a large term cancelled by S F, and
    its rounding would be 100 times larger. ``rigid`` (``rigid_m`` = M·rigid, one column
    per case) is a rigid-body mode removed at every output step (no rows when there is
    none): it has no force, so only round-off puts it there. Row r of each case's
    outputs holds sample ``out_first`` + r (a window of the record, so that a long run can
    be written out chunk by chunk); samples outside the window are not written.

    ``plan`` holds the mesh instances of every case, case after case (k_g of instance g
    of case b is row b·n_g + g of one lookup, so that instances with the same k_g(t) in
    different cases share it). Untiled, the dense product is made case by case, the same
    code for every case; everything else with the case innermost (vectorised over the
    cases) and without reassociation. Each case's arithmetic is therefore that of a batch
    of one, in the same order: its results do not depend on the other cases. Returns (−1, −1) when
    all went well, else the output step at which |q| of a case exceeded its ``limit`` or
    became NaN, and that case.

    ``ext_force[b, s, k]`` is an external force history at step s (a bearing defect's
    strikes, :mod:`epicycle.dynamics.bearing_defect`) acting through the pattern whose
    S-image is ``ext_cols[b, k]`` (rows padded like ``s_force``): it adds
    ext_force · ext_cols to a⁺. No columns: no external history.

    ``tiled`` (a batch, :func:`~epicycle.dynamics.batch.simulate_batch`): the product, the
    filter and the mesh deflections are vectorised over the cases instead, with
    :func:`~epicycle.dynamics.tile.accumulate` (each sum in the order of its index, one
    fused multiply–add per term, the same operations in every lane). The state's columns
    are then a multiple of TILE, the columns past the outputs' cases (``out_q.shape[0]``)
    padding that stays zero (zero state, ``s_force``, ``offset``, ``rigid``; ``limit``
    infinite; no stiffness lookups). A case's results then depend on nothing but its own
    inputs, whatever the batch's width and its column in it; they differ from the
    untiled product's (reassociated over j) by its rounding.
    """
    (pitch, period, table_of, u_lo, du, npts, tables,
     dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same, ripple) = plan  # fmt: skip
    n, cases = q.shape
    real = out_q.shape[0]  # the cases past these are a tiled batch's padding
    n_g = g_idx.shape[0]
    rows = s_force.shape[1]
    columns = operator.shape[1]
    taps = fir.size
    delay = (taps - 1) // 2
    # the filter read forwards from the oldest step: fir_rev[p] multiplies a[s − taps + 1 + p]
    fir_rev = fir[::-1].astype(ring.dtype)
    # the state, the scheme's intermediate vectors and the filter history are flat
    # (row, case) arrays, so that their updates are single loops over every case at once
    width = n * cases
    q_flat = q.reshape(width)
    v_flat = v.reshape(width)
    a_flat = a.reshape(width)
    offset_flat = offset.reshape(width)
    history = ring.reshape(ring.shape[0], rows * cases)
    z = np.empty((n, cases))
    v_half = np.empty((n, cases))
    z_flat = z.reshape(width)
    v_half_flat = v_half.reshape(width)
    a_case = np.zeros((cases, rows))  # the product's result, case by case
    a_new = np.zeros((rows, cases))
    a_new_flat = a_new.reshape(rows * cases)
    filtered = np.empty(rows * cases, ring.dtype)
    # G dense for a tiled batch (see _deflections), and the deflections' rows padded like it
    g_dense = np.zeros((-(-n_g // TILE) * TILE if tiled else 0, n))
    for g in range(n_g if tiled else 0):
        for p in range(g_idx.shape[1]):
            g_dense[g, g_idx[g, p]] += g_val[g, p]
    delta = np.empty((max(n_g, g_dense.shape[0]), cases))
    rate = np.empty((max(n_g, g_dense.shape[0]), cases))
    proj_q = np.empty(cases)
    proj_v = np.empty(cases)
    big = np.empty(cases)
    # [z − q̂, v½, mesh excess, padding] of each case, the product's input: a row per case,
    # or tiled, a column per case (``work_t``) and the product's result (``product``)
    work = np.zeros((0 if tiled else cases, columns), operator.dtype)
    work_t = np.zeros((columns, cases if tiled else 0), operator.dtype)
    work_flat = work_t.reshape(work_t.size)
    product = np.zeros((rows, cases if tiled else 0), operator.dtype)
    product_flat = product.reshape(product.size)
    operator_flat = operator.reshape(operator.size)
    s_force_t = np.zeros((rows, cases if tiled else 0))
    for b in range(real if tiled else 0):
        s_force_t[:, b] = s_force[b]
    s_force_flat = s_force_t.reshape(s_force_t.size)
    bh2 = beta * h * h
    times = np.empty(STIFFNESS_BLOCK)
    k_block = np.empty((real * n_g, STIFFNESS_BLOCK))
    block_first = 0
    block_end = 0
    # Integer division is slow next to a step, so the positions in the output grid, the
    # filter history and the stiffness block are counted rather than divided out.
    phase = first_step % substeps  # steps since the last output sample
    sample = first_step // substeps  # that sample
    filter_phase = (first_step - delay) % substeps  # steps since the last filtered sample
    filter_sample = (first_step - delay) // substeps
    slot = first_step % taps  # where a at this step sits in ``ring``
    for step in range(first_step, last_step + 1):
        if (filter_phase == 0 and 0 <= filter_sample < n_out
                and 0 <= filter_sample - out_first < out_a.shape[1]):  # fmt: skip
            # the last taps steps, oldest first: rows slot + 1 … taps − 1, then 0 … slot
            older = taps - 1 - slot
            if tiled:
                window = history.reshape(history.size)
                stride = filtered.size
                for k in range(0, stride, TILE * TILE):
                    accumulate(fir_rev, 0, 1, 0, window, (slot + 1) * stride + k, stride, TILE,
                               older, filtered, k, TILE, False)  # fmt: skip
                    accumulate(fir_rev, older, 1, 0, window, k, stride, TILE, slot + 1,
                               filtered, k, TILE, True)  # fmt: skip
            else:
                for k in range(filtered.size):
                    filtered[k] = 0.0
                for p in range(older):
                    w = fir_rev[p]
                    past = history[slot + 1 + p]
                    for k in range(filtered.size):
                        filtered[k] += w * past[k]
                for p in range(older, taps):
                    w = fir_rev[p]
                    past = history[p - older]
                    for k in range(filtered.size):
                        filtered[k] += w * past[k]
            for b in range(real):
                for j in range(n):
                    out_a[b, filter_sample - out_first, j] = filtered[j * cases + b]
        if phase == 0:
            if rigid.shape[0]:
                proj_q[:] = 0.0
                proj_v[:] = 0.0
                for j in range(n):
                    for b in range(cases):
                        proj_q[b] += rigid_m[j, b] * q[j, b]
                        proj_v[b] += rigid_m[j, b] * v[j, b]
                for j in range(n):
                    for b in range(cases):
                        q[j, b] -= proj_q[b] * rigid[j, b]
                        v[j, b] -= proj_v[b] * rigid[j, b]
            big[:] = 0.0
            for j in range(n):
                for b in range(cases):
                    if not abs(q[j, b]) <= big[b]:  # a NaN is kept
                        big[b] = abs(q[j, b])
            for b in range(cases):
                if not big[b] < limit[b]:  # also catches NaN
                    return step, b
            row = sample - out_first
            if sample < n_out and 0 <= row < out_q.shape[1]:
                _deflections(q, g_idx, g_val, delta, g_dense)
                _deflections(v, g_idx, g_val, rate, g_dense)
                for b in range(real):
                    for j in range(n):
                        out_q[b, row, j] = q[j, b]
                        out_v[b, row, j] = v[j, b]
                    for g in range(n_g):
                        out_mesh_force[b, row, g] = (k_now[b, g] * delta[g, b]
                                                        + c_mesh[b, g] * rate[g, b])  # fmt: skip
        if step == last_step:
            break
        # one Newmark step: predictor, the implicit part through S, corrector
        for k in range(width):
            q_flat[k] += h * v_flat[k] + 0.5 * h * h * a_flat[k]
            z_flat[k] = q_flat[k] - bh2 * a_flat[k] - offset_flat[k]
            v_half_flat[k] = v_flat[k] + 0.5 * h * a_flat[k]
        if step + 1 >= block_end:
            block_first = step + 1
            block_end = min(block_first + STIFFNESS_BLOCK, last_step + 1)
            _mesh_stiffness(t0, h, block_first, times[: block_end - block_first], k_block,
                            pitch, period, table_of, u_lo, du, npts, tables, dmg_ptr,
                            dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same, ripple)  # fmt: skip
        column = step + 1 - block_first
        _deflections(q, g_idx, g_val, delta, g_dense)
        if tiled:
            _tiled_product(z_flat, v_half_flat, k_block, column, k_now, k_ref, delta,
                           work_t, work_flat, operator_flat, product, product_flat,
                           s_force_flat, a_new, a_new_flat, ext_cols, ext_force, step)  # fmt: skip
        for b in range(0 if tiled else cases):
            wb = work[b]
            for j in range(n):
                wb[j] = z[j, b]
                wb[n + j] = v_half[j, b]
            for g in range(n_g):
                k = k_block[b * n_g + g, column]
                k_now[b, g] = k
                wb[2 * n + g] = (k - k_ref[g]) * delta[g, b]
            _product(wb, a_case[b], s_force[b], operator)
            for k in range(ext_cols.shape[1]):
                push = ext_force[b, step + 1, k]
                if push != 0.0:
                    pattern = ext_cols[b, k]
                    for j in range(pattern.size):
                        a_case[b, j] += push * pattern[j]
            for j in range(rows):
                a_new[j, b] = a_case[b, j]
        slot += 1
        if slot == taps:
            slot = 0
        for k in range(width):
            # from a, not from v½ in ``work``, which may be single precision
            v_flat[k] += 0.5 * h * (a_flat[k] + a_new_flat[k])
            q_flat[k] += bh2 * (a_new_flat[k] - a_flat[k])
            a_flat[k] = a_new_flat[k]
        now = history[slot]
        for k in range(now.size):
            now[k] = a_new_flat[k]
        phase += 1
        if phase == substeps:
            phase = 0
            sample += 1
        filter_phase += 1
        if filter_phase == substeps:
            filter_phase = 0
            filter_sample += 1
    return -1, -1
