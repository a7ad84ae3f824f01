"""The reference run: the same model with :func:`scipy.integrate.solve_ivp`.

:func:`run_solve_ivp` integrates the model as a first-order system with an analytic
Jacobian (BDF, Radau; LSODA estimates its own). Its accelerations are what a sampled,
anti-alias-filtered accelerometer sees, the quantity the compiled schemes output: the
mean acceleration over each interval of an internal grid, (v(t + H/2) − v(t − H/2))/H from
the solver's dense output, through the same output filter, sampled at ``fs``.

Why the step average and not M⁻¹(F − K q − C v) at the grid instants: that point value
carries the 15–19 kHz mesh modes (li2017) at their full ω² q amplitude and the jumps where
tooth pairs enter and leave contact, and sampling it at the internal rate folds both into
the band; the rotational acceleration of the ring came out 4.9 % off a converged
reference whose rotation it matched to 1e-6 of its value. The interval mean is the change
of the velocity, exact however the acceleration jumps, and its sinc response has its
zeros at the multiples of the grid rate, around which lies what would fold into the band.
The grid is :data:`REFINEMENT` times finer than the default scheme's step: at the step
itself the sinc's droop and what it lets fold in leave li2017's ring 1.2 % off, at an
eighth 0.02 %, a tenth of the default scheme's own difference (docs/dynamics.md,
"Agreement with solve_ivp"). It is slow, and there to check the compiled schemes against.
"""

from __future__ import annotations

import numpy as np
import scipy.signal

from epicycle.dynamics.errors import SimulationError
from epicycle.dynamics.threads import one_blas_thread

__all__ = ["REFINEMENT", "SOLVE_IVP_METHODS", "run_solve_ivp"]

SOLVE_IVP_METHODS = ("BDF", "Radau", "LSODA")
#: Intervals of the reference's averaging grid per step of the default compiled scheme.
REFINEMENT = 8


def run_solve_ivp(model, t0, n_out, fs_hz, q0, v0, method, rtol, atol, progress, substeps,
                   fir):  # fmt: skip
    """Displacements, velocities, accelerations and mesh forces at ``n_out`` samples of
    ``1/fs_hz`` from ``t0``; the accelerations are the means over ``substeps`` intervals
    per sample, through ``fir`` (at that internal rate), or with ``fir`` of one tap
    (no filter) point samples of M⁻¹(F − K(t) q − C v)."""
    from scipy.integrate import solve_ivp

    n = model.n_dof
    m_inv = 1.0 / np.diag(model.mass_matrix())
    c = model.damping_matrix()
    f = model.force_vector()
    g = model.mesh_gradients
    k_b = model.support_stiffness
    minv_c = m_inv[:, None] * c
    delay = (fir.size - 1) // 2
    interval = 1.0 / (fs_hz * substeps)
    n_fine = (n_out - 1) * substeps + delay + 1
    # The solution at every grid point and every midpoint between (the interval
    # averages need the velocities half an interval either side of a grid point).
    halves = 2 * n_fine if fir.size > 1 else 2 * n_fine - 1
    t_eval = t0 + np.arange(halves) * (0.5 * interval)
    t_end = t_eval[-1]

    def stiffness(t):
        return k_b + (g.T * model.mesh_stiffness(t)) @ g

    def rhs(t, y):
        if progress is not None:
            progress(min(1.0, (t - t0) / (t_end - t0)))
        q, v = y[:n], y[n:]
        return np.concatenate([v, m_inv * (f - stiffness(t) @ q) - minv_c @ v])

    def jac(t, _y):
        out = np.zeros((2 * n, 2 * n))
        out[:n, n:] = np.eye(n)
        out[n:, :n] = -m_inv[:, None] * stiffness(t)
        out[n:, n:] = -minv_c
        return out

    # absolute tolerances at rtol of the static deflection, and of that times a mesh
    # frequency (~2e4 rad/s) for the velocities
    scale = max(np.abs(q0).max(), 1e-12)
    atol_v = np.concatenate([np.full(n, rtol * scale), np.full(n, rtol * scale * 2e4)])
    # its LU factorisations of 78 × 78 are too small for a BLAS thread pool to pay off
    with one_blas_thread():
        sol = solve_ivp(rhs, (t0, t_end), np.concatenate([q0, v0]), method=method,
                        t_eval=t_eval, jac=None if method == "LSODA" else jac, rtol=rtol,
                        atol=atol if atol is not None else atol_v)  # fmt: skip
    if not sol.success:
        raise SimulationError(f"solve_ivp({method}) failed: {sol.message}")
    y = sol.y.T
    samples = np.arange(n_out) * 2 * substeps
    q, v = y[samples, :n], y[samples, n:]
    # as in the kernel, a mesh force takes the stiffness averaged over one step
    k_samples = model.plan.evaluate(t_eval[samples], step_s=interval).T
    forces = (q @ g.T) * k_samples + (v @ g.T) * model.mesh_damping
    if fir.size == 1:
        elastic = ((q @ g.T) * model.plan.evaluate(t_eval[samples]).T) @ g
        return q, v, (f - q @ k_b.T - elastic) * m_inv - v @ minv_c.T, forces
    v_mid = y[1::2, n:]
    # the first interval starts at t0: its mean is over the half interval after it
    mean = np.vstack([(v_mid[:1] - v0) / (0.5 * interval), np.diff(v_mid, axis=0) / interval])
    # the same causal FIR as the kernel, started from the first mean acceleration
    padded = np.vstack([np.repeat(mean[:1], fir.size - 1, axis=0), mean])
    filtered = scipy.signal.lfilter(fir, [1.0], padded, axis=0)[fir.size - 1 :]
    return q, v, filtered[samples // 2 + delay], forces
