"""Compiled evaluation of mesh stiffness from tooth-pair tables (Numba).

One scalar function, :func:`instance_stiffness`, gives k_g(t) of one mesh instance; the
integrator calls it inside its time loop and :func:`evaluate` calls it over a time
vector, so the lookup exists once. The tables and the bookkeeping of damaged teeth are
laid out as flat arrays by :class:`epicycle.stiffness.tvms.StiffnessPlan`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["evaluate", "evaluate_window", "instance_stiffness", "window_stiffness"]


@njit(cache=True, nogil=True, inline="always")
def instance_stiffness(
    t, i, pitch, period, table_of, u_lo, du, npts, tables,
    dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table,
):  # fmt: skip
    """k_g of mesh instance ``i`` at time ``t``: the sum over the tooth pairs in contact."""
    u = (t - pitch[i]) / period[i]
    h = table_of[i]
    lo = u_lo[h]
    step = du[h]
    last = npts[h] - 1
    passage = np.int64(math.ceil(u - (lo + step * last)))
    total = 0.0
    while True:
        local = u - passage
        if local < lo:
            break
        tab = h
        for j in range(dmg_ptr[i], dmg_ptr[i + 1]):
            if (passage - dmg_zero[j]) % dmg_teeth[j] == dmg_tooth[j]:
                tab = dmg_table[j]
        x = (local - lo) / step
        k0 = int(x)
        if k0 >= last:
            k0 = last - 1
        frac = x - k0
        total += tables[tab, k0] * (1.0 - frac) + tables[tab, k0 + 1] * frac
        passage += 1
    return total


@njit(cache=True, nogil=True)
def evaluate(
    t, pitch, period, table_of, u_lo, du, npts, tables,
    dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table,
):  # fmt: skip
    """k_g of every instance at every time: an array (instances, len(t))."""
    out = np.empty((pitch.size, t.size))
    for i in range(pitch.size):
        for n in range(t.size):
            out[i, n] = instance_stiffness(
                t[n], i, pitch, period, table_of, u_lo, du, npts, tables,
                dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table,
            )  # fmt: skip
    return out


@njit(cache=True, nogil=True, inline="always")
def _lookup(tables, tab, lo, inv_step, last, local):
    """Linear interpolation of pair table ``tab`` at ``local`` (inside the contact)."""
    x = (local - lo) * inv_step
    k0 = int(x)
    if k0 >= last:
        k0 = last - 1
    frac = x - k0
    return tables[tab, k0] * (1.0 - frac) + tables[tab, k0 + 1] * frac


@njit(cache=True, nogil=True)
def window_stiffness(
    times, width, same, out, pitch, period, table_of, u_lo, du, npts, tables,
    dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table,
):  # fmt: skip
    """out[i, n] = mean of k_g of instance i over [t − width/2, t + width/2], t = times[n].

    A time-stepping scheme that applies the stiffness at t for a step of that width
    then delivers the right impulse even when a tooth pair enters or leaves contact
    within the step, which keeps it second-order accurate through the jumps. Inside a
    pair's contact the table is linear between nodes and the window mean is the value at
    t (to O(width²)); only a window that reaches past the start or end of contact is
    integrated, over the part in contact. An instance with ``same[i] < i`` has the same
    k_g(t) as instance ``same[i]`` and is copied from it.

    The integrator asks for a block of steps at a time: with the instances in the outer
    loop, the inner loop over the times is short and independent from one time to the
    next, which runs several times faster than one instant at a time.
    """
    for i in range(out.shape[0]):
        if same[i] != i:
            out[i, : times.size] = out[same[i], : times.size]
            continue
        # divisions are the slow part of this loop: three per instance
        inv_period = 1.0 / period[i]
        w = width * inv_period
        half = 0.5 * w
        h = table_of[i]
        lo = u_lo[h]
        step = du[h]
        inv_step = 1.0 / step
        last = npts[h] - 1
        hi = lo + step * last
        inv_w = 1.0 / w
        for n in range(times.size):
            u = (times[n] - pitch[i]) * inv_period
            passage = np.int64(math.ceil(u - half - hi))
            total = 0.0
            while True:
                local = u - passage
                if local + half < lo:
                    break
                tab = h
                for j in range(dmg_ptr[i], dmg_ptr[i + 1]):
                    if (passage - dmg_zero[j]) % dmg_teeth[j] == dmg_tooth[j]:
                        tab = dmg_table[j]
                a = local - half
                b = local + half
                if a >= lo and b <= hi:
                    total += _lookup(tables, tab, lo, inv_step, last, local)
                else:
                    a = max(a, lo)
                    b = min(b, hi)
                    if b > a:
                        ka = _lookup(tables, tab, lo, inv_step, last, a)
                        kb = _lookup(tables, tab, lo, inv_step, last, b)
                        total += (b - a) * 0.5 * (ka + kb) * inv_w
                passage += 1
            out[i, n] = total


@njit(cache=True, nogil=True)
def evaluate_window(
    t, width, pitch, period, table_of, u_lo, du, npts, tables,
    dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table,
):  # fmt: skip
    """Window means of k_g (width ``width``) of every instance at every time."""
    out = np.empty((pitch.size, t.size))
    window_stiffness(t, width, np.arange(pitch.size), out, pitch, period, table_of, u_lo, du,
                     npts, tables, dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table)  # fmt: skip
    return out
