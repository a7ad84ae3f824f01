"""The compiled time-stepping kernel (Numba): Newmark steps with explicit mesh stiffness.

The scheme is Newmark's method (γ = ½) in predictor form, with the damping force taken
at the end-of-step velocity and each mesh stiffness averaged over the step around the
instant it is applied (so that a tooth pair entering or leaving contact mid-step
delivers the right impulse and the scheme stays second-order accurate through the
jumps):

    q̃ = q + h v + h²/2 a,   v½ = v + h/2 a
    (M + h/2 C + β h² K̂) a⁺ = F − K(t⁺) q̃ − C v½ + β h² K̂ a
    q⁺ = q̃ + β h² (a⁺ − a),   v⁺ = v½ + h/2 a⁺

K̂ is a constant stiffness matrix (the one with every mesh at its peak stiffness), so the
matrix on the left is inverted once. With K(t) = K̂ this is exactly Newmark's method with
parameter β; otherwise the implicit increment β h² (a⁺ − a) is taken at K̂ instead of
K(t⁺), which perturbs each step by (K̂ − K(t⁺)) β h² (a⁺ − a) = O(h³), keeping the scheme
second order. β = 0 gives explicit central differences, β = 1/12 the Fox–Goodwin
scheme, whose period error is of fourth order and whose undamped stability limit is
√6/ω_max instead of 2/ω_max (see :mod:`epicycle.dynamics.integrate`).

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

from epicycle.stiffness.kernel import window_stiffness

__all__ = ["BLOCK", "STIFFNESS_BLOCK", "run", "start"]

# Numba's cache does not notice edits to the functions inlined from
# epicycle.stiffness.kernel: after changing that file, delete the *.nbi/*.nbc files.

# Reassociation lets LLVM vectorise the dot products; NaN and infinity semantics are kept
# so that a diverging run is still caught.
_FAST = {"reassoc", "contract", "nsz", "arcp"}

#: Rows of the dense solve handled together; its matrix is padded to a multiple of this.
BLOCK = 8
#: Steps whose mesh stiffnesses are looked up together (it depends on time only).
STIFFNESS_BLOCK = 64


@njit(cache=True, nogil=True, fastmath=_FAST)
def _mesh_stiffness(
    t0, h, first, times, k_block, pitch, period, table_of, u_lo, du, npts, tables,
    dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same, ripple,
):  # fmt: skip
    """k_block[g, s] = k_g averaged over the step of width h around step first + s (at
    t0 + (first + s)·h), for s < times.size and every mesh (``times`` is filled)."""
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
def _acceleration(q, work, out, g_idx, g_val, k_now, k_ref, s_force, operator):
    """out = s_force − operator · work, work = [z, v, (k_now − k_ref) ∘ G q] (see
    :func:`run`; z and v are in place, the last part is formed here).

    The meshes enter as their excess over k_ref, so only the mesh deflections G q are
    formed per step (six coordinates each); everything constant sits in ``operator``,
    whose rows are taken eight at a time with one accumulator each so that they stream
    through the vector units while ``work`` is read once per block.
    """
    n = q.size
    for g in range(g_idx.shape[0]):
        delta = 0.0
        for p in range(g_idx.shape[1]):
            delta += g_val[g, p] * q[g_idx[g, p]]
        work[2 * n + g] = (k_now[g] - k_ref[g]) * delta
    for i in range(0, out.size, BLOCK):
        a0 = s_force[i]
        a1 = s_force[i + 1]
        a2 = s_force[i + 2]
        a3 = s_force[i + 3]
        a4 = s_force[i + 4]
        a5 = s_force[i + 5]
        a6 = s_force[i + 6]
        a7 = s_force[i + 7]
        for j in range(work.size):
            x = work[j]
            a0 -= operator[i, j] * x
            a1 -= operator[i + 1, j] * x
            a2 -= operator[i + 2, j] * x
            a3 -= operator[i + 3, j] * x
            a4 -= operator[i + 4, j] * x
            a5 -= operator[i + 5, j] * x
            a6 -= operator[i + 6, j] * x
            a7 -= operator[i + 7, j] * x
        out[i] = a0
        out[i + 1] = a1
        out[i + 2] = a2
        out[i + 3] = a3
        out[i + 4] = a4
        out[i + 5] = a5
        out[i + 6] = a6
        out[i + 7] = a7


@njit(cache=True, nogil=True, fastmath=_FAST)
def start(t0, h, q, v, a, ring, k_now, g_idx, g_val, k_ref, s_force, operator, plan):
    """Acceleration and mesh stiffness at the initial state, with ``s_force`` and
    ``operator`` those of :func:`run` for the inverse of M in place of (M + h/2 C + β h² K̂)⁻¹;
    the filter history is filled as if that state had held before ``t0``."""
    (pitch, period, table_of, u_lo, du, npts, tables,
     dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same, ripple) = plan  # fmt: skip
    out = np.empty(s_force.size)
    k_block = np.empty((k_now.size, 1))
    _mesh_stiffness(t0, h, 0, np.empty(1), k_block, pitch, period, table_of, u_lo, du,
                    npts, tables, dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same,
                    ripple)  # fmt: skip
    k_now[:] = k_block[:, 0]
    work = np.empty(operator.shape[1])
    work[: q.size] = q
    work[q.size : 2 * q.size] = v
    _acceleration(q, work, out, g_idx, g_val, k_now, k_ref, s_force, operator)
    a[:] = out[: q.size]
    for s in range(ring.shape[0]):
        ring[s, :] = out


@njit(cache=True, nogil=True, fastmath=_FAST)
def run(
    t0, h, beta, first_step, last_step, substeps, n_out, q, v, a, ring, k_now,
    g_idx, g_val, c_mesh, k_ref, s_force, operator, plan,
    fir, rigid, rigid_m, out_q, out_v, out_a, out_mesh_force, limit,
):  # fmt: skip
    """Step the state (q, v, a, the filter history ``ring``) from step ``first_step`` to
    ``last_step`` (step s is at t0 + s·h) and fill the output rows that fall in between.
    ``last_step`` is a multiple of ``substeps`` or the run's last step.

    With S = (M + h/2 C + β h² K̂)⁻¹ and K̂ = K_b + Gᵀ diag(k_ref) G (every mesh at its
    peak stiffness), the scheme's right-hand side is F − K̂ z − C v½ − Gᵀ[(k − k_ref) ∘ G q̃]
    with z = q̃ − β h² a, so a⁺ = S F − [S K̂ | S C | S Gᵀ] · [z, v½, (k − k_ref) ∘ G q̃]:
    ``s_force`` = S F and ``operator`` that matrix, their rows zero-padded to a multiple
    of BLOCK; ``ring`` has rows of that length. Sample k is taken at step k·substeps; its
    filtered acceleration Σ fir[p] a[s − p] at step s = k·substeps + D, D = (len(fir) −
    1)/2 the filter's delay. ``rigid`` (``rigid_m`` = M·rigid) is a rigid-body mode removed
    at every output step (empty when there is none): it has no force, so only round-off
    puts it there. Returns −1 when all went well, else the output step at which |q|
    exceeded ``limit`` or became NaN.
    """
    (pitch, period, table_of, u_lo, du, npts, tables,
     dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same, ripple) = plan  # fmt: skip
    n = q.size
    n_g = g_idx.shape[0]
    taps = fir.size
    delay = (taps - 1) // 2
    # the filter read backwards in time: fir_rev[p] multiplies a[s - taps + 1 + p]
    fir_rev = fir[::-1].copy()
    a_new = np.zeros(s_force.size)
    filtered = np.empty(s_force.size)
    # [z, v½, mesh excess]: the predictor writes z = q̃ − β h² a and v½ in place
    work = np.empty(operator.shape[1])
    bh2 = beta * h * h
    times = np.empty(STIFFNESS_BLOCK)
    k_block = np.empty((n_g, STIFFNESS_BLOCK))
    block_first = 0
    block_end = 0
    for step in range(first_step, last_step + 1):
        if step >= delay and (step - delay) % substeps == 0 and (step - delay) // substeps < n_out:
            # ring[i] holds a at the step ≡ i (mod taps); the oldest is at head. Its rows
            # are padded like a_new, so that the sum runs in whole vectors.
            head = (step + 1) % taps
            filtered[:] = 0.0
            for p in range(taps):
                w = fir_rev[p]
                past = (head + p) % taps
                for j in range(filtered.size):
                    filtered[j] += w * ring[past, j]
            out_a[(step - delay) // substeps] = filtered[:n]
        if step % substeps == 0:
            if rigid.size:
                proj_q = 0.0
                proj_v = 0.0
                for j in range(n):
                    proj_q += rigid_m[j] * q[j]
                    proj_v += rigid_m[j] * v[j]
                for j in range(n):
                    q[j] -= proj_q * rigid[j]
                    v[j] -= proj_v * rigid[j]
            big = 0.0
            for j in range(n):
                if not abs(q[j]) <= big:  # a NaN is kept
                    big = abs(q[j])
            if not big < limit:  # also catches NaN
                return step
        if step % substeps == 0 and step // substeps < n_out:
            k = step // substeps
            for j in range(n):
                out_q[k, j] = q[j]
                out_v[k, j] = v[j]
            for g in range(n_g):
                delta = 0.0
                rate = 0.0
                for p in range(g_idx.shape[1]):
                    delta += g_val[g, p] * q[g_idx[g, p]]
                    rate += g_val[g, p] * v[g_idx[g, p]]
                out_mesh_force[k, g] = k_now[g] * delta + c_mesh[g] * rate
        if step == last_step:
            break
        # one Newmark step: predictor, the implicit part through `solve`, corrector
        for j in range(n):
            q[j] += h * v[j] + 0.5 * h * h * a[j]
            work[j] = q[j] - bh2 * a[j]
            work[n + j] = v[j] + 0.5 * h * a[j]
        if step + 1 >= block_end:
            block_first = step + 1
            block_end = min(block_first + STIFFNESS_BLOCK, last_step + 1)
            _mesh_stiffness(t0, h, block_first, times[: block_end - block_first], k_block,
                            pitch, period, table_of, u_lo, du, npts, tables, dmg_ptr,
                            dmg_teeth, dmg_zero, dmg_tooth, dmg_table, same, ripple)  # fmt: skip
        for g in range(n_g):
            k_now[g] = k_block[g, step + 1 - block_first]
        _acceleration(q, work, a_new, g_idx, g_val, k_now, k_ref, s_force, operator)
        for j in range(n):
            v[j] = work[n + j] + 0.5 * h * a_new[j]
            q[j] += bh2 * (a_new[j] - a[j])
            a[j] = a_new[j]
        ring[(step + 1) % taps, :] = a_new
    return -1
