"""A response that grows: parametric instability of the mesh stiffness, or a step too long.

The lumped model is linear with a time-varying stiffness K(t). Where a mesh's stiffness
varies at a frequency near twice a natural frequency of the train (or near the sum of
two), the free vibration of that mode grows exponentially however small it starts: a
parametric instability (Lin & Parker 2002, "Planetary gear parametric instability caused
by mesh stiffness variation", J. Sound Vib. 249(1)). A damaged tooth makes the stiffness
of its mesh vary once per revolution of its gear, with every harmonic of that rate, so
some harmonic lies near twice almost any natural frequency, and its step in the stiffness
is larger than a healthy mesh's variation: a fault can make a point unstable that is stable
healthy. A real gearbox loses contact long before (the teeth separate once the dynamic
mesh deflection exceeds the static one), which the linear model does not describe.

:func:`floquet_multipliers` decides it from the model alone, for stiffness that repeats
with one period: the eigenvalues of the state's transition over the period, exact for the
stiffness held at its mean over each of ``steps`` intervals (matrix exponentials); a
multiplier of modulus above 1 is a growing solution. :func:`divergence_limit` is the bound
at which the compiled run stops, and :func:`growth_error` the error it then raises, saying
whether the growth was parametric (a mode of the train, resolved by the step) or the step's.

>>> import epicycle
>>> from epicycle.dynamics import GearSetModel
>>> model = GearSetModel(epicycle.load_preset("li2017"))
>>> period = 1.0 / model.gearset.kinematics.all_stages["1"].mesh_frequency_hz
>>> mu = floquet_multipliers(model, period, steps=200, varying=["s1-p1_1"])
>>> bool(abs(mu).max() < 1.0 + 1e-6)  # healthy li2017: nothing grows (the rigid mode is 1)
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationError
from epicycle.dynamics.static import rigid_body_mode, static_deflection

__all__ = ["DIVERGENCE_FACTOR", "divergence_limit", "floquet_multipliers", "growth_error"]

#: The compiled run stops once a displacement exceeds this multiple of the largest static
#: one: far past the loss of contact the linear model does not describe. Bounded responses
#: with a missing tooth reach 2.1 (li2017, p1_1) and 2.6–8.9 (grc750 at 18 and 22.1 r/min,
#: the most with g4 at 18 r/min: the pinion's rotation, steady over 100 s).
DIVERGENCE_FACTOR = 30.0
#: Growth faster than this per step is the scheme's own (the step above its stability
#: limit), not a mode of the train.
_NUMERICAL_GROWTH_PER_STEP = 0.05


def divergence_limit(q0: NDArray[np.float64], q_static: NDArray[np.float64]) -> float:
    """The largest |q| a compiled run accepts: :data:`DIVERGENCE_FACTOR` times the largest
    static (or initial) displacement, at least 1e-5 (an unloaded set)."""
    return max(DIVERGENCE_FACTOR * max(np.abs(q0).max(), np.abs(q_static).max()), 1e-5)


def floquet_multipliers(model: GearSetModel, period_s: float, *, steps: int = 4000,
                        varying: Sequence[str] | None = None,
                        start_s: float = 0.0) -> NDArray[np.complex128]:  # fmt: skip
    """Floquet multipliers of the linear model M q̈ + C q̇ + K(t) q = 0 over ``period_s``.

    Parameters
    ----------
    model
        The model (its damping, supports and mesh stiffness k_g(t)).
    period_s
        The period of the stiffness: a mesh period, or with a damaged tooth the revolution
        of its gear. The multipliers are exact only if every varying mesh repeats with it.
    steps
        Intervals of the period, over each of which the stiffness is held at its mean
        (eight points); the transition over each is a matrix exponential.
    varying
        Mesh instances whose stiffness varies (``None``: all); the others are held at their
        mean, so that meshes of another period can be left out.
    start_s
        Where the period starts on the gear set's clock.

    Returns
    -------
    numpy.ndarray
        The 2n multipliers, largest modulus first. Modulus above 1: a solution that grows by
        that factor every period (the rigid-body rotation, if any, gives 1).
    """
    from scipy.linalg import expm

    n = model.n_dof
    names = model.mesh_names
    if varying is not None:
        unknown = sorted(set(varying) - set(names))
        if unknown:
            raise ValueError(f"no mesh {unknown[0]!r}; meshes: {', '.join(names)}")
    h = period_s / steps
    points = 8
    t = start_s + (np.arange(steps * points) + 0.5) * (h / points)
    k_g = model.plan.evaluate(t).reshape(len(names), steps, points).mean(axis=2)
    for i, name in enumerate(names):
        if varying is not None and name not in varying:
            k_g[i] = model.mean_mesh_stiffness[i]
    m_inv = 1.0 / np.diag(model.mass_matrix())
    g = model.mesh_gradients
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, n:] = -m_inv[:, None] * model.damping_matrix()
    transition = np.eye(2 * n)
    for j in range(steps):
        a[n:, :n] = -m_inv[:, None] * (model.support_stiffness + (g.T * k_g[:, j]) @ g)
        transition = expm(a * h) @ transition
    mu = np.linalg.eigvals(transition)
    return mu[np.argsort(-np.abs(mu))]


def growth_error(model: GearSetModel, trip_s: float, fs_hz: float, step_s: float,
                 q: NDArray[np.float64]) -> SimulationError:  # fmt: skip
    """The error of a compiled run whose displacement passed :func:`divergence_limit` at
    ``trip_s``, from the displacement samples ``q`` (samples, DOF) before it at ``fs_hz``.

    The mesh named is the one whose dynamic deflection grew most against its static one;
    the growth rate and frequency come from its last samples. Growth that is slow per step
    and at a frequency the step resolves is a mode of the train pumped by the mesh
    stiffness (parametric), else the scheme's own."""
    speed = model.gearset.spec.operating
    rpm = speed.input_speed * 60.0 / (2.0 * math.pi)
    where = f"at t = {trip_s:.6f} s ({rpm:.4g} r/min of {', '.join(speed.input_members)})"
    numerical = (
        f"the simulation diverged {where} (the displacements grew without bound); nothing "
        "was written. Check the supports and the step"
    )
    if q.shape[0] < 32:
        return SimulationError(numerical)
    g = model.mesh_gradients
    q_static = static_deflection(model, model.stiffness_matrix(), rigid_body_mode(model))
    static = g @ q_static
    dynamic = (q - q_static) @ g.T
    tail = dynamic[-max(1, q.shape[0] // 10) :]
    ratio = np.abs(tail).max(axis=0) / np.maximum(np.abs(static), 1e-30)
    mesh = int(np.argmax(ratio))
    x = dynamic[:, mesh]
    # growth: a straight line through the logarithms of the largest |x| of 16 blocks of the
    # record's last half (the modes beat, so two blocks alone would scatter)
    half = x[-(q.shape[0] // 2) :]
    blocks = np.abs(half[: half.size // 16 * 16]).reshape(16, -1).max(axis=1)
    if blocks.min() > 0:
        centres = (np.arange(16) + 0.5) * (half.size // 16) / fs_hz
        rate = float(np.polyfit(centres, np.log(blocks), 1)[0])
    else:
        rate = math.inf
    # its frequency: the peak of the last half's spectrum, zero-padded to place it finely
    padded = 16 * half.size
    spectrum = np.abs(np.fft.rfft((half - half.mean()) * np.hanning(half.size), n=padded))
    f_hz = float(np.argmax(spectrum[16:]) + 16) * fs_hz / padded
    if not math.isfinite(rate) or rate <= 0 or rate * step_s > _NUMERICAL_GROWTH_PER_STEP:
        return SimulationError(numerical)
    name = model.mesh_names[mesh]
    return SimulationError(
        f"the simulation diverged {where}: the response grew exponentially (×e every "
        f"{1.0 / rate:.3g} s) at about {f_hz:.4g} Hz, most in mesh {name}, whose dynamic "
        f"deflection reached {ratio[mesh]:.3g} times its static one. The step resolves "
        f"this growth (it is not numerical): the linear model is parametrically unstable "
        f"at this operating point, the mesh stiffness varying near twice a natural "
        f"frequency ({2.0 * f_hz:.4g} Hz) or the sum of two (a damaged tooth makes its mesh "
        "vary with every harmonic of its gear's rate). The lumped model has no loss of "
        "contact: a real gearbox would lose contact there instead. Simulate another speed, "
        "or more mesh damping (the stage's mesh_damping); "
        "epicycle.dynamics.stability.floquet_multipliers checks a point beforehand. "
        "Nothing was written"
    )
