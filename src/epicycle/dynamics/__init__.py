"""Lumped-parameter vibration of planetary gear sets (:mod:`epicycle.dynamics`).

The model
=========

   GearSetModel        M, C, K(t) and F of a gear set with tooth faults, labelled DOFs
   rigid_body_mode     The drive train's rigid-body rotation, or None if it is held
   static_state        Static deflection under load at an instant

Natural frequencies and modes
=============================

   modes               Natural frequencies, mode shapes and mode types (Lin & Parker)
   ModalResult         What :func:`modes` returns
   floquet_multipliers Growth over a period of the time-varying stiffness (parametric
                       instability: a modulus above 1)

Simulation
==========

   simulate            The vibration of a gear set: compiled Newmark schemes or solve_ivp
   simulate_to_file    The same run written to its HDF5 file as it goes (bounded memory)
   RecordSummary       What :func:`simulate_to_file` returns
   simulate_batch      Many cases of one gear set stepped in lock-step (vectorised over them)
   BatchCase           One case of :func:`simulate_batch`
   estimate_run        Steps and memory of a run, known before it starts
   RunEstimate         What :func:`estimate_run` returns
   choose_step         The internal step of a compiled scheme for a sampling frequency
   StepChoice          What :func:`choose_step` returns
   output_filter       The FIR through which accelerations are sampled

Results and sensors
===================

   Response            The simulated signals; ``.channel``, ``.save``, ``.load``, ``.plot``
   channel_names       The sensor channels a response offers
   default_channel     The default channel of a gear set (``rot_acc:r`` for li2017)
   check_channels      Channel names checked against a model before a run
   HousingSensor       A radial accelerometer on the housing
   housing_acceleration  Its signal, for any sensor setting
   AliasingWarning     A channel of point samples that carries content above Nyquist

Errors
======

   SimulationError          A run that cannot be done or that diverged
   SimulationArgumentError  An argument of :func:`simulate` that is not valid

Importing this package loads no compiled code: the Numba kernels of
:mod:`epicycle.dynamics.kernel` are imported, and compiled or loaded from Numba's cache,
by the first run that needs them.

>>> import epicycle
>>> from epicycle.dynamics import GearSetModel, modes
>>> result = modes(GearSetModel(epicycle.load_preset("li2017"), mesh_stiffness="mean"))
>>> result.types[0]
'rigid'
"""

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.batch import BatchCase, simulate_batch
from epicycle.dynamics.errors import SimulationArgumentError, SimulationError
from epicycle.dynamics.integrate import (
    RecordSummary,
    RunEstimate,
    estimate_run,
    simulate,
    simulate_to_file,
)
from epicycle.dynamics.modal import ModalResult, modes
from epicycle.dynamics.response import Response
from epicycle.dynamics.sensors import (
    AliasingWarning,
    HousingSensor,
    channel_names,
    check_channels,
    default_channel,
    housing_acceleration,
)
from epicycle.dynamics.stability import floquet_multipliers
from epicycle.dynamics.static import rigid_body_mode, static_state
from epicycle.dynamics.stepping import StepChoice, choose_step, output_filter

__all__ = [
    "AliasingWarning",
    "BatchCase",
    "GearSetModel",
    "HousingSensor",
    "ModalResult",
    "RecordSummary",
    "Response",
    "RunEstimate",
    "SimulationArgumentError",
    "SimulationError",
    "StepChoice",
    "channel_names",
    "check_channels",
    "choose_step",
    "default_channel",
    "estimate_run",
    "floquet_multipliers",
    "housing_acceleration",
    "modes",
    "output_filter",
    "rigid_body_mode",
    "simulate",
    "simulate_batch",
    "simulate_to_file",
    "static_state",
]
