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

__all__ = [
    "SHARPENING",
    "evaluate",
    "evaluate_window",
    "instance_stiffness",
    "window_stiffness",
]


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


#: The step average's weight (h² of it) on the second differences of the hat averages:
#: it makes the average's second moment h²/12, a plain mean's (see
#: :func:`window_stiffness`).
SHARPENING = 1.0 / 24.0
#: The step average's weight at −2, −1, 0, 1, 2 steps from its centre (times 1/h): the hat
#: less SHARPENING times its second difference.
_KNOTS = (0.0, -SHARPENING, 1.0 + 2.0 * SHARPENING, -SHARPENING, 0.0)


@njit(cache=True, nogil=True, inline="always")
def _linear_product(x0, x1, w0, w1, k0, k1):
    """∫ w·k over [x0, x1] for w and k both linear there (w0, k0 at x0; w1, k1 at x1)."""
    return (x1 - x0) / 6.0 * (2.0 * w0 * k0 + w0 * k1 + w1 * k0 + 2.0 * w1 * k1)


@njit(cache=True, nogil=True)
def window_stiffness(
    times, step, same, out, pitch, period, table_of, u_lo, du, npts, tables,
    dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table,
):  # fmt: skip
    """out[i, n] = k_g of instance i averaged over the steps around t = times[n] as the
    Newmark schemes take it: weighted by ψ(s) = hat(s) − c·[hat(s − h) − 2 hat(s) +
    hat(s + h)], hat(s) = (h − |s|)/h² on [−h, h], h = ``step``, c = :data:`SHARPENING`
    (ψ is zero beyond two steps).

    Why the hat: for the schemes with γ = ½ (central differences, Fox–Goodwin) the
    exact motion of a driven mass has q(t + h) − 2 q(t) + q(t − h) = h² ∫ hat · q̈, and
    the hat's copies one step apart sum to one and their first moments to the time, so
    a stiffness jump averaged with it (or with ψ, which has the same two properties)
    has its impulse and its first moment (when it acts) exactly, wherever within a step
    it falls. A plain mean over [t − h/2, t + h/2] gets the impulse but leaves a force
    doublet of up to h²/8 per unit jump that depends on the fraction φ of the step at
    which the jump falls; φ repeats whenever a whole number of mesh periods is a whole
    number of steps, so that error made spurious lines on that grid (docs/drivetrain.md:
    the rig's 5 Hz grid, 475 Hz against 46 080 Hz). The sharpening by c = 1/24 brings
    ψ's second moment back to the plain mean's h²/12 (the hat's is h²/6), a smoothing
    of the jump that does not depend on φ and at which li2017's filtered accelerations
    are as close to Radau's as with the plain mean (with the hat alone they were 1.5
    times further; docs/dynamics.md).

    Inside a pair's contact the table is linear between nodes and the average is the
    value at t (to O(h²)); only a window that reaches past the start or end of contact
    is integrated, over the part in contact, exactly for k linear between the window's
    knots. An instance with ``same[i] < i`` has the same k_g(t) as instance ``same[i]``
    and is copied from it.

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
        w = step * inv_period  # a step, in mesh periods
        reach = 2.0 * w
        h = table_of[i]
        lo = u_lo[h]
        table_step = du[h]
        inv_step = 1.0 / table_step
        last = npts[h] - 1
        hi = lo + table_step * last
        inv_w = 1.0 / w
        for n in range(times.size):
            u = (times[n] - pitch[i]) * inv_period
            passage = np.int64(math.ceil(u - reach - hi))
            total = 0.0
            while True:
                local = u - passage
                if local + reach < lo:
                    break
                tab = h
                for j in range(dmg_ptr[i], dmg_ptr[i + 1]):
                    if (passage - dmg_zero[j]) % dmg_teeth[j] == dmg_tooth[j]:
                        tab = dmg_table[j]
                if local - reach >= lo and local + reach <= hi:
                    total += _lookup(tables, tab, lo, inv_step, last, local)
                else:
                    # the four pieces between the knots, clipped to the contact; where
                    # a piece ends at a knot the next one starts, its lookup is reused
                    x0 = local - reach
                    k0 = -1.0  # no lookup at x0 yet
                    for piece in range(4):
                        x1 = x0 + w
                        a = max(x0, lo)
                        b = min(x1, hi)
                        if b > a:
                            # the weight is linear from the knot at x0 to the one at x1
                            w0, w1 = _KNOTS[piece] * inv_w, _KNOTS[piece + 1] * inv_w
                            wa = w0 + (w1 - w0) * (a - x0) * inv_w
                            wb = w0 + (w1 - w0) * (b - x0) * inv_w
                            ka = k0 if a == x0 and k0 >= 0.0 else _lookup(
                                tables, tab, lo, inv_step, last, a)  # fmt: skip
                            k0 = _lookup(tables, tab, lo, inv_step, last, b)
                            total += _linear_product(a, b, wa, wb, ka, k0)
                            if b < x1:
                                k0 = -1.0
                        x0 = x1
                passage += 1
            out[i, n] = total


@njit(cache=True, nogil=True)
def evaluate_window(
    t, step, pitch, period, table_of, u_lo, du, npts, tables,
    dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table,
):  # fmt: skip
    """k_g of every instance at every time averaged over a step of ``step`` as the
    compiled schemes take it (see :func:`window_stiffness`)."""
    out = np.empty((pitch.size, t.size))
    window_stiffness(t, step, np.arange(pitch.size), out, pitch, period, table_of, u_lo, du,
                     npts, tables, dmg_ptr, dmg_teeth, dmg_zero, dmg_tooth, dmg_table)  # fmt: skip
    return out
