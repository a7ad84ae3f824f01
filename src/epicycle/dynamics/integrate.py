"""Simulating the vibration of a gear set: the fast default integrator and solve_ivp.

:func:`simulate` runs a compiled fixed-step Newmark scheme of
:mod:`epicycle.dynamics.kernel` with the step below the stability limit at peak mesh
stiffness, starting from static equilibrium under load: ``method="fox-goodwin"`` (the
default, β = 1/12) or ``"explicit"`` (central differences, β = 0, the previous default).
``method="BDF"``, ``"Radau"`` or ``"LSODA"`` runs the same model with
:func:`scipy.integrate.solve_ivp` (analytic Jacobian), as a reference.

The parts live beside it: :mod:`~epicycle.dynamics.static` (the rigid-body mode and the
static state), :mod:`~epicycle.dynamics.stepping` (the step and the output filter, and
why Fox–Goodwin), :mod:`~epicycle.dynamics.newmark` (the compiled run, and why a fixed
step) and :mod:`~epicycle.dynamics.reference` (the solve_ivp run). :func:`simulate`
checks every argument, and estimates the steps and the memory of the run, before it does
any work. It returns the whole :class:`Response` in memory (li2017 at 5120 Hz: 5.4 MB a
second of record); :func:`simulate_to_file` runs the same and writes it to its HDF5 file
as it goes, in memory that does not grow with the record. Both run, step choice included,
on one BLAS thread (see :mod:`epicycle.dynamics.threads`) and give the caller its thread
settings back.
"""

from __future__ import annotations

import inspect
import math
import os
import time
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationArgumentError, SimulationError, require_number
from epicycle.dynamics.newmark import PRECISIONS, run_newmark, window_rows
from epicycle.dynamics.reference import REFINEMENT, SOLVE_IVP_METHODS, run_solve_ivp
from epicycle.dynamics.response import Response
from epicycle.dynamics.stability import divergence_limit
from epicycle.dynamics.static import rigid_body_mode, static_state
from epicycle.dynamics.stepping import (
    COMPILED_METHODS,
    SCHEME_NAMES,
    StepChoice,
    choose_step,
    output_filter,
)
from epicycle.dynamics.threads import one_blas_thread
from epicycle.gearset.faults import BearingDefect, Fault
from epicycle.gearset.model import GearSet
from epicycle.stiffness.tvms import resolve_time_origin

__all__ = [
    "MAX_STEPS", "MAX_SUBSTEPS", "RecordSummary", "RunEstimate", "estimate_run", "simulate",
    "simulate_to_file",
]  # fmt: skip

#: Internal steps per output sample above which a run is refused. li2017 takes 11 at
#: 5120 Hz; a thousand means a mode near 100 times higher than any gear set's (a mass or an
#: inertia in the wrong unit), and an output filter of 16 000 taps.
MAX_SUBSTEPS = 1000
#: Internal steps of one run above which it is refused: at li2017's ~1e6 steps per second
#: of computing, about three hours.
MAX_STEPS = 10**10


def simulate(
    gearset: GearSet,
    duration_s: float,
    *,
    fs_hz: float = 5120.0,
    faults: Sequence[Fault] = (),
    settle_s: float = 0.05,
    time_origin: str | float = "gearset",
    method: str = "fox-goodwin",
    step_s: float | None = None,
    rtol: float = 1e-6,
    atol: float | None = None,
    model: GearSetModel | None = None,
    progress: Callable[[float], None] | None = None,
    chunk_s: float = 0.25,
    anti_alias: bool = True,
    initial_state: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
    noise_snr_db: float | None = None,
    seed: int = 0,
    speed_ripple: tuple[float, float] | None = None,
    precision: str = "mixed",
    fillet_foundation: bool = False,
) -> Response:
    """Simulate the gear set's vibration.

    Parameters
    ----------
    gearset
        The gear set at its operating point.
    duration_s
        Length of the record (s), after ``settle_s``.
    fs_hz
        Output sampling frequency (Hz); the paper uses 5120 Hz.
    faults
        Faults (:class:`~epicycle.gearset.faults.Fault`: a tooth fault such as
        ``MissingTooth(...)`` or a bearing defect, or read by
        :func:`~epicycle.gearset.faults.parse_fault`).
    settle_s
        Simulated time run before the record starts and dropped, so that the small
        transient of starting from static equilibrium has died away.
    time_origin
        Gear-set time of the record's t = 0: ``"gearset"`` (0), ``"fault"`` (the first
        fault's first contact) or a number of seconds.
    method
        A compiled fixed-step scheme, ``"fox-goodwin"`` (the default: Newmark β = 1/12)
        or ``"explicit"`` (central differences, β = 0), or a
        :func:`scipy.integrate.solve_ivp` method: ``"BDF"``, ``"Radau"``, ``"LSODA"``.
    step_s
        Internal step of the compiled schemes; default: chosen from the stability limit.
    rtol, atol
        Tolerances for solve_ivp.
    model
        A prebuilt :class:`GearSetModel` of ``gearset`` and ``faults``.
    progress
        Called with the fraction done (0–1) as the simulation advances.
    chunk_s
        Simulated time between progress reports.
    anti_alias
        Low-pass filter the accelerations before sampling, like a data-acquisition
        system (the compiled schemes their accelerations at every step, solve_ivp their
        means over a grid finer than that step); with ``False`` they are point samples
        (solve_ivp: M⁻¹(F − K(t) q − C v) at the sample instants).
    initial_state
        Displacements and velocities at the start (default: static equilibrium under
        load, at rest).
    noise_snr_db, seed
        Measurement noise on the sensor channels (white Gaussian, SNR in dB), seeded and
        reproducible (see :meth:`Response.with_noise`).
    speed_ripple
        ``(ε, f)``: a slow fluctuation of the running speed, ω(t) = ω₀ (1 + ε sin 2π f t),
        as in the paper's experiment (compiled schemes only). It moves the tooth-pair
        timing of every mesh (frequency modulation of the mesh and fault frequencies); the
        small inertia torques of the speed change are left out. ε below 0.2, f below a
        tenth of the lowest mesh frequency.
    precision
        Of the compiled schemes' one dense product per step and of the output filter:
        ``"mixed"`` (the default) runs both in single precision, ``"double"`` in double.
        The state, its update and the mesh forces are double either way, and so is the
        stability of the step. On a CPU that reads the product's matrix from its
        first-level cache at every step, the halved matrix makes a step about a quarter
        cheaper; the signals differ from ``"double"`` by ~1e-5 of their RMS or less
        (li2017: 2–7e-6), a floor near −100 dB, far below any modelling error (it is a
        floor: a signal that starts near zero, with no settling time, shows it more).
    fillet_foundation
        Include the gear bodies' fillet-foundation compliance in the mesh stiffness
        (see :class:`GearSetModel`); with ``model`` given, build the model with it.

    Raises
    ------
    SimulationArgumentError
        For an argument that is not valid (a :class:`SimulationError` and a
        ``ValueError``), checked before any work; an unstable ``step_s`` too.
    SimulationError
        For a run that cannot be done (more than :data:`MAX_SUBSTEPS` steps per sample,
        :data:`MAX_STEPS` steps, or more memory than the machine has: see
        :func:`estimate_run`), refused before anything is allocated, or a response that
        diverges.
    """
    with one_blas_thread():
        run = _prepare(
            gearset, duration_s, fs_hz, faults, settle_s, time_origin, method, step_s, rtol,
            atol, model, progress, chunk_s, anti_alias, initial_state, noise_snr_db, seed,
            speed_ripple, precision, fillet_foundation, streaming=False,
        )  # fmt: skip
        out, info = _integrate(run)
        return run.response(*(x[run.n_settle :] for x in out), 0, info)


@dataclass(frozen=True)
class RecordSummary:
    """What :func:`simulate_to_file` wrote.

    Attributes
    ----------
    path
        The file.
    samples, fs_hz
        Samples of the record and their rate (Hz).
    solver
        How the response was computed, as :attr:`Response.solver`.
    channels
        Each channel written to its RMS and its peak (largest absolute value), noise
        included.
    """

    path: Path
    samples: int
    fs_hz: float
    solver: dict[str, Any]
    channels: dict[str, tuple[float, float]]


def simulate_to_file(
    path: str | Path,
    gearset: GearSet,
    duration_s: float,
    *,
    channels: Sequence[str] | None = None,
    states: bool = True,
    overwrite: bool = False,
    **options: Any,
) -> RecordSummary:
    """Simulate the gear set's vibration straight into an HDF5 file, in memory that does
    not grow with ``duration_s``.

    The same run as :func:`simulate` (``options`` are its keyword arguments), written to
    ``path`` as it goes: every chunk of ``chunk_s`` of the compiled schemes, once final,
    becomes its channels (and states, with ``states``) in the file, which is that of
    :meth:`Response.save` (read it with :func:`epicycle.io.read_signal` or, with its
    states, :meth:`Response.load`) and holds the same numbers, bit for bit. The file is
    written under a temporary name beside ``path`` and renamed when complete (see
    :func:`epicycle.io.response_file.stream_response`): an error or an interrupt leaves
    nothing under ``path``. Measurement noise (``noise_snr_db``) is scaled to each
    channel's RMS over the whole record, as :meth:`Response.with_noise` does, so it is
    added once the run is done: a second pass over the file reads each channel, block by
    block, and writes it back with its noise. The solve_ivp methods hold their whole
    dense output in memory anyway; the file is still written the same way.

    Parameters
    ----------
    path
        The ``.h5`` or ``.hdf5`` file (an existing one is refused unless ``overwrite``).
    gearset, duration_s
        As for :func:`simulate`.
    channels
        Sensor channels to write (default: the gear set's default channel). A
        ``housing_acc:<angle>:pass`` channel subtracts the median of each ring mesh force
        over the whole record: the ring mesh forces are kept in temporary files beside
        ``path`` (8 bytes a sample each) until the run is done, their medians found from
        them exactly (:func:`~epicycle.dynamics.sensors.median_of_blocks`), and the channel
        finished in a second pass.
    states
        Also write every DOF's signals and the mesh forces (3 × 39 + 15 doubles a sample
        for li2017, gzip-compressed: 2.7 GB for 10 minutes at 5120 Hz).
    overwrite
        Replace a file already at ``path``.

    Raises
    ------
    SimulationArgumentError
        As :func:`simulate`, and for an unknown channel, before any work.
    OutputFileError
        For a path that cannot be written or exists (without ``overwrite``), or a
        directory with less free space than the file needs (its size and the space are in
        the message), before any stepping.
    """
    from epicycle.dynamics.sensors import default_channel, housing_sensor, ring_mesh_names
    from epicycle.io import hdf5_layout as layout
    from epicycle.io.files import scratch_table
    from epicycle.io.response_file import stream_response

    bound = inspect.signature(simulate).bind(gearset, duration_s, **options)
    bound.apply_defaults()
    with one_blas_thread():
        run = _prepare(**bound.arguments, streaming=True)
        names = list(channels or [default_channel(gearset)])
        _check_streamed_channels(names, run)
        passing = {name: housing_sensor(name) for name in names if _planet_pass(name)}
        ring = ring_mesh_names(gearset) if passing else ()
        labels = None
        if states:
            labels = {layout.DOF_LABELS: run.model.dof_labels,
                      layout.MESH_NAMES: run.model.mesh_names}  # fmt: skip
        with ExitStack() as stack:
            out = stack.enter_context(stream_response(
                path, samples=run.n_record, channels=names,
                default_channel=default_channel(gearset), states=labels,
                scratch_bytes=8 * run.n_record * len(ring), overwrite=overwrite,
            ))  # fmt: skip
            scratch = {mesh: stack.enter_context(scratch_table(f"{path}.{i}", 1))
                       for i, mesh in enumerate(ring)}  # fmt: skip
            sink = _RecordSink(run, out, names, bool(states), passing, scratch)
            _, info = _integrate(run, sink)
            empty = np.empty((0, run.model.n_dof))
            whole = run.response(empty, empty, empty, empty, 0, info)
            sink.add_planet_pass(whole)
            summary = {name: _finish_channel(out, name, run.options) for name in names}
            out.set_metadata(whole.file_metadata())
    return RecordSummary(Path(path), run.n_record, run.fs_hz, info, summary)


def _planet_pass(name: str) -> bool:
    from epicycle.dynamics.sensors import housing_sensor

    return name.partition(":")[0] == "housing_acc" and housing_sensor(name).planet_pass


def _check_streamed_channels(names: list[str], run: _Run) -> None:
    from epicycle.dynamics.sensors import check_channels

    try:
        check_channels(names, run.gearset, run.model.dof_labels, run.model.mesh_names)
    except KeyError as exc:
        raise SimulationArgumentError(str(exc.args[0])) from None


class _RecordSink:
    """Where a streamed run's final outputs go: their channels, and states, to the file.

    A planet-pass channel subtracts the median of each ring mesh force over the whole
    record, known only at its end: the run writes its bearing path and keeps the ring mesh
    forces in scratch files, from which :meth:`add_planet_pass` finishes it."""

    def __init__(self, run: _Run, out, names, states: bool, passing, scratch) -> None:
        self.run, self.out, self.names, self.states = run, out, names, states
        self.passing, self.scratch = passing, scratch
        self.hint = {} if run.choice is None else {
            "highest_frequency_hz": run.choice.highest_frequency_hz}  # fmt: skip

    def __call__(self, first: int, q, v, a, forces) -> None:
        from epicycle.dynamics.sensors import channel, support_force
        from epicycle.io import hdf5_layout as layout

        run = self.run
        skip = max(0, run.n_settle - first)  # the settling samples are dropped
        if skip >= q.shape[0]:
            return
        start = first + skip - run.n_settle
        piece = run.response(q[skip:], v[skip:], a[skip:], forces[skip:], start, self.hint)
        kept = None
        if self.states:
            kept = {layout.DISPLACEMENT: piece.displacement, layout.VELOCITY: piece.velocity,
                    layout.ACCELERATION: piece.acceleration,
                    layout.MESH_FORCE: piece.mesh_force}  # fmt: skip
        data = {name: support_force(piece, self.passing[name]) if name in self.passing
                else channel(piece, name) for name in self.names}  # fmt: skip
        for mesh, table in self.scratch.items():
            table.append(piece.mesh_force[:, piece.mesh_names.index(mesh)])
        self.out.write(start, piece.time_s, data, kept)

    def add_planet_pass(self, whole: Response) -> None:
        """Finish the planet-pass channels: their ring mesh forces less the medians."""
        from epicycle.dynamics.sensors import (
            POWER_BLOCK,
            add_planet_pass,
            housing_signal,
            median_of_blocks,
            warn_if_aliased,
        )

        if not self.passing:
            return
        warn_if_aliased(whole)

        def column(table):
            for start in range(0, table.rows, POWER_BLOCK):
                yield table.read(start, start + POWER_BLOCK)[:, 0]

        medians = {mesh: median_of_blocks(lambda t=table: column(t))
                   for mesh, table in self.scratch.items()}  # fmt: skip
        gs, fs = self.run.gearset, self.run.fs_hz
        for name, sensor in self.passing.items():
            for start, force in self.out.blocks(name):
                stop = start + force.size
                ring = {mesh: table.read(start, stop)[:, 0] for mesh, table in self.scratch.items()}
                force = add_planet_pass(force, gs, np.arange(start, stop) / fs,
                                        self.run.origin, sensor, ring, medians)  # fmt: skip
                self.out.rewrite(name, start, housing_signal(force, gs, sensor))


def _finish_channel(out, name: str, options: dict[str, Any]) -> tuple[float, float]:
    """Add the measurement noise to a written channel (scaled to its RMS over the whole
    record, as :func:`~epicycle.dynamics.sensors.with_noise` does); its RMS and peak."""
    from epicycle.dynamics.sensors import POWER_BLOCK, mean_square, noise_source

    power = mean_square(x for _, x in out.blocks(name, POWER_BLOCK))
    if options["noise_snr_db"] is not None:
        rng, sigma = noise_source((options["seed"], name), power, options["noise_snr_db"])
        for start, x in out.blocks(name, POWER_BLOCK):
            out.rewrite(name, start, x + rng.normal(0.0, sigma, x.shape))
        power = mean_square(x for _, x in out.blocks(name, POWER_BLOCK))
    peak = max(float(np.abs(x).max()) for _, x in out.blocks(name))
    return math.sqrt(power), peak


@dataclass(frozen=True)
class _Run:
    """A checked run: the model, its step and its starting state, before any stepping."""

    gearset: GearSet
    model: GearSetModel
    fs_hz: float
    n_settle: int
    n_record: int
    origin: float
    t0: float
    method: str
    choice: StepChoice | None
    substeps: int
    q0: NDArray[np.float64]
    v0: NDArray[np.float64]
    q_static: NDArray[np.float64]
    rigid: NDArray[np.float64] | None
    fir: NDArray[np.float64]
    options: dict[str, Any]
    started: float

    @property
    def n_out(self) -> int:
        return self.n_settle + self.n_record

    def response(self, q, v, a, forces, first: int, info: dict[str, Any]) -> Response:
        """The :class:`Response` of record samples ``first`` onwards (after settling)."""
        return record_response(
            self.gearset, self.model, self.fs_hz, self.n_settle, self.origin, q, v, a, forces,
            first, info, self.options["noise_snr_db"], self.options["seed"],
        )  # fmt: skip


def record_response(
    gearset: GearSet, model: GearSetModel, fs_hz: float, n_settle: int, origin: float,
    q, v, a, forces, first: int, info: dict[str, Any], noise_snr_db, seed,
) -> Response:  # fmt: skip
    """The :class:`Response` of record samples ``first`` onwards (after ``n_settle``
    settling samples) of a run of ``model`` whose record starts at ``origin``: one
    definition for :func:`simulate`, its streamed output and the batch."""
    return Response(
        time_s=np.arange(first, first + q.shape[0]) / fs_hz,
        fs_hz=fs_hz,
        dof_labels=model.dof_labels,
        displacement=q,
        velocity=v,
        acceleration=a,
        mesh_names=model.mesh_names,
        mesh_force=forces,
        gearset=gearset,
        faults=model.faults,
        time_origin_s=origin,
        settle_s=n_settle / fs_hz,
        solver=info,
        noise_snr_db=noise_snr_db,
        noise_seed=int(seed),
    )


def _prepare(
    gearset, duration_s, fs_hz, faults, settle_s, time_origin, method, step_s, rtol, atol,
    model, progress, chunk_s, anti_alias, initial_state, noise_snr_db, seed, speed_ripple,
    precision, fillet_foundation, *, streaming: bool,
) -> _Run:  # fmt: skip
    """Check every argument, build the model, choose the step and refuse a run that cannot
    be done (see :func:`simulate`), before any stepping."""
    _check_arguments(
        gearset, duration_s, fs_hz, faults, settle_s, time_origin, method, step_s, rtol, atol,
        model, progress, chunk_s, anti_alias, noise_snr_db, seed, speed_ripple, precision,
    )  # fmt: skip
    ripple = (0.0, 1.0) if speed_ripple is None else tuple(float(x) for x in speed_ripple)
    if model is not None and fillet_foundation and not model.fillet_foundation:
        raise SimulationArgumentError(
            "fillet_foundation=True with a model built without it: build the model with "
            "GearSetModel(..., fillet_foundation=True)"
        )
    model = model or GearSetModel(gearset, faults, fillet_foundation=fillet_foundation)
    q0_given = _initial_state(initial_state, model.n_dof)
    try:
        origin = resolve_time_origin(gearset, model.faults, time_origin)
    except ValueError as exc:
        raise SimulationArgumentError(str(exc)) from None
    n_settle = round(settle_s * fs_hz)
    n_record = round(duration_s * fs_hz)
    t0 = origin - n_settle / fs_hz
    started = time.perf_counter()
    # solve_ivp's accelerations are averaged over a grid finer than the default scheme's
    # step and filtered the same way, so that they compare with the compiled schemes'
    # (see epicycle.dynamics.reference).
    choice = None
    if method not in COMPILED_METHODS and any(isinstance(f, BearingDefect) for f in model.faults):
        raise SimulationArgumentError(
            f"bearing defects are simulated by the compiled schemes only "
            f"({', '.join(COMPILED_METHODS)}), not method={method!r}"
        )
    if method in COMPILED_METHODS:
        choice = choose_step(model, fs_hz, step_s, method)
    elif anti_alias:
        choice = choose_step(model, fs_hz, step_s)
    estimate = estimate_run(model, n_settle + n_record, 1 if choice is None else choice.substeps,
                            method, anti_alias, precision, streaming=streaming,
                            chunk_samples=round(chunk_s * fs_hz))  # fmt: skip
    _refuse_impossible(estimate, choice, fs_hz, step_s)
    rigid = rigid_body_mode(model)
    q_static = static_state(model, t0, rigid)
    q0, v0 = (q_static, np.zeros(model.n_dof)) if q0_given is None else q0_given
    fir = output_filter(estimate.substeps) if anti_alias else np.ones(1)
    options = {"rtol": rtol, "atol": atol, "progress": progress, "chunk_s": chunk_s,
               "ripple": ripple, "precision": precision, "noise_snr_db": noise_snr_db,
               "seed": seed, "step_s": step_s}  # fmt: skip
    return _Run(gearset, model, float(fs_hz), n_settle, n_record, origin, t0, method, choice,
                estimate.substeps, q0, v0, q_static, rigid, fir, options, started)  # fmt: skip


def _integrate(run: _Run, sink: Callable | None = None):
    """Step ``run``: the outputs of every sample (settling included) and the solver's
    account; with ``sink``, the outputs go to it as they are final (see
    :func:`~epicycle.dynamics.newmark.run_newmark`) and None is returned for them."""
    o = run.options
    if run.method in COMPILED_METHODS:
        limit = divergence_limit(run.q0, run.q_static)
        *out, stepping_s = run_newmark(
            run.model, run.t0, run.n_out, run.choice, run.q0, run.v0, run.rigid, o["progress"],
            o["chunk_s"], run.fs_hz, run.fir, limit, *o["ripple"], o["precision"], sink=sink,
        )  # fmt: skip
        info = {"method": SCHEME_NAMES[run.method], "step_s": run.choice.step_s,
                "substeps": run.choice.substeps, "precision": o["precision"],
                "highest_frequency_hz": run.choice.highest_frequency_hz,
                "stepping_s": stepping_s}  # fmt: skip
    else:
        out = run_solve_ivp(run.model, run.t0, run.n_out, run.fs_hz, run.q0, run.v0, run.method,
                            o["rtol"], o["atol"], o["progress"], run.substeps, run.fir)  # fmt: skip
        if sink is not None:  # solve_ivp keeps its dense output whole anyway
            sink(0, *out)
            out = [None] * 4
        info = {"method": f"scipy.integrate.solve_ivp({run.method})", "rtol": o["rtol"],
                "atol": o["atol"] if o["atol"] is not None else "auto"}  # fmt: skip
    info["wall_time_s"] = time.perf_counter() - run.started
    return out, info


def _check_arguments(
    gearset, duration_s, fs_hz, faults, settle_s, time_origin, method, step_s, rtol, atol,
    model, progress, chunk_s, anti_alias, noise_snr_db, seed, speed_ripple, precision,
) -> None:  # fmt: skip
    """Every argument of :func:`simulate` that can be checked without the model."""
    if not isinstance(gearset, GearSet):
        raise SimulationArgumentError(
            f"gearset must be a GearSet (from epicycle.load or load_preset), got "
            f"{type(gearset).__name__}"
        )
    require_number("duration_s", duration_s, "seconds")
    require_number("fs_hz", fs_hz, "Hz")
    require_number("settle_s", settle_s, "seconds", positive=False)
    if round(duration_s * fs_hz) < 2:
        raise SimulationArgumentError(
            f"duration_s = {duration_s} s gives fewer than 2 samples at {fs_hz} Hz"
        )
    top = max(s.mesh_frequency_hz for s in gearset.kinematics.all_stages.values())
    if fs_hz <= 2.0 * top:
        raise SimulationArgumentError(
            f"fs_hz = {fs_hz:g} Hz cannot show the mesh frequency {top:.1f} Hz: it must exceed "
            f"twice it ({2 * top:.1f} Hz); the paper uses 5120 Hz"
        )
    if isinstance(faults, str | Fault) or not isinstance(faults, Sequence):
        raise SimulationArgumentError(
            f"faults must be a list of faults (such as [epicycle.MissingTooth('p1_1')]), "
            f"got {faults!r}"
        )
    for fault in faults:
        if not isinstance(fault, Fault):
            raise SimulationArgumentError(
                f"faults: {fault!r} is not a fault; make one by hand "
                "(epicycle.MissingTooth, RootCrack, SurfacePitting, a bearing defect of "
                "epicycle.gearset.faults) or from the --fault "
                "syntax with epicycle.parse_fault(text, gearset)"
            )
    if time_origin not in ("gearset", "fault"):
        valid = isinstance(time_origin, int | float) and not isinstance(time_origin, bool)
        if not (valid and math.isfinite(time_origin)):
            raise SimulationArgumentError(
                f"time_origin must be 'gearset', 'fault' or a number of seconds, "
                f"got {time_origin!r}"
            )
    if method not in COMPILED_METHODS and method not in SOLVE_IVP_METHODS:
        compiled = ", ".join(f"'{name}'" for name in COMPILED_METHODS)
        raise SimulationArgumentError(
            f"method must be {compiled} or one of {', '.join(SOLVE_IVP_METHODS)}, got {method!r}"
        )
    if step_s is not None:
        require_number("step_s", step_s, "seconds")
    require_number("rtol", rtol, "(relative tolerance)")
    if atol is not None:
        require_number("atol", atol, "(absolute tolerance)")
    if model is not None:
        if not isinstance(model, GearSetModel):
            raise SimulationArgumentError(
                f"model must be a GearSetModel, got {type(model).__name__}"
            )
        if model.gearset is not gearset and model.gearset.spec != gearset.spec:
            raise SimulationArgumentError(
                f"model was built for another gear set ({model.gearset.name!r} at another "
                f"description or operating point) than gearset ({gearset.name!r})"
            )
        if faults and tuple(faults) != model.faults:
            raise SimulationArgumentError(
                f"faults ({', '.join(f.spec for f in faults)}) differ from the model's "
                f"({', '.join(f.spec for f in model.faults) or 'none'}); give one or the other"
            )
    if progress is not None and not callable(progress):
        raise SimulationArgumentError(f"progress must be a function or None, got {progress!r}")
    require_number("chunk_s", chunk_s, "seconds")
    if not isinstance(anti_alias, bool | np.bool_):
        raise SimulationArgumentError(f"anti_alias must be True or False, got {anti_alias!r}")
    if noise_snr_db is not None:
        valid = isinstance(noise_snr_db, int | float) and not isinstance(noise_snr_db, bool)
        if not (valid and math.isfinite(noise_snr_db)):
            raise SimulationArgumentError(
                f"noise_snr_db must be a finite number of dB or None (no noise), "
                f"got {noise_snr_db!r}"
            )
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise SimulationArgumentError(f"seed must be a whole number ≥ 0, got {seed!r}")
    if speed_ripple is not None:
        _check_ripple(gearset, speed_ripple, method)
    if precision not in PRECISIONS:
        raise SimulationArgumentError(
            f"precision must be one of {', '.join(map(repr, PRECISIONS))}, got {precision!r}"
        )


def _check_ripple(gearset: GearSet, speed_ripple: object, method: str) -> None:
    low = min(s.mesh_frequency_hz for s in gearset.kinematics.all_stages.values())
    try:
        ripple = tuple(float(x) for x in speed_ripple)
    except (TypeError, ValueError):
        ripple = ()
    if len(ripple) != 2 or not (0.0 <= ripple[0] < 0.2) or not (0.0 < ripple[1] < low / 10):
        raise SimulationArgumentError(
            f"speed_ripple must be (ε, f) with 0 ≤ ε < 0.2 and 0 < f < {low / 10:.1f} Hz "
            f"(a tenth of the lowest mesh frequency), got {speed_ripple!r}"
        )
    if method not in COMPILED_METHODS:
        raise SimulationArgumentError(
            f"speed_ripple is available with the compiled schemes only "
            f"({', '.join(COMPILED_METHODS)}), not method={method!r}"
        )


def _initial_state(initial_state: object, n_dof: int):
    """The displacements and velocities of ``initial_state`` as arrays, or None."""
    if initial_state is None:
        return None
    try:
        q0, v0 = (np.array(x, dtype=float) for x in initial_state)
    except (TypeError, ValueError):
        q0 = v0 = np.empty(0)
    if q0.shape != (n_dof,) or v0.shape != (n_dof,):
        raise SimulationArgumentError(
            f"initial_state needs two arrays of {n_dof} values (displacements, velocities)"
        )
    if not (np.isfinite(q0).all() and np.isfinite(v0).all()):
        raise SimulationArgumentError("initial_state has NaN or infinite values")
    return q0, v0


@dataclass(frozen=True)
class RunEstimate:
    """The size of a run, known before it starts.

    Attributes
    ----------
    samples
        Output samples, settling time included.
    substeps
        Internal steps (compiled schemes) or intervals of the grid over which solve_ivp's
        accelerations are averaged, per sample.
    steps
        Internal steps in all (compiled schemes), or the points of that grid.
    memory_bytes
        What the run allocates for its results (and, for solve_ivp, its dense output).
    """

    samples: int
    substeps: int
    steps: int
    memory_bytes: int


def estimate_run(model: GearSetModel, n_out: int, substeps: int, method: str,
                 anti_alias: bool, precision: str = "mixed", *, streaming: bool = False,
                 chunk_samples: int = 1280) -> RunEstimate:  # fmt: skip
    """The steps and the memory of a run of ``n_out`` samples, ``substeps`` steps of the
    compiled scheme each (solve_ivp: :data:`~epicycle.dynamics.reference.REFINEMENT` times
    as many points, with ``anti_alias``). ``streaming``: a run written to its file as it
    goes (:func:`simulate_to_file`), whose compiled schemes keep a window of
    ``chunk_samples`` samples (and the filter's delay) instead of every sample."""
    if method in SOLVE_IVP_METHODS and anti_alias:
        substeps *= REFINEMENT
    n, meshes = model.n_dof, model.mesh_gradients.shape[0]
    taps = 16 * substeps + 1 if anti_alias and substeps > 1 else 1
    delay = (taps - 1) // 2
    steps = (n_out - 1) * substeps + delay + 1
    if method in COMPILED_METHODS:
        # displacement, velocity, acceleration and mesh force of every sample (of the
        # window), and the filter's history of accelerations
        itemsize = np.dtype(PRECISIONS[precision]).itemsize
        rows = min(n_out, window_rows(chunk_samples * substeps, delay, substeps)) if streaming \
            else n_out  # fmt: skip
        memory = 8 * rows * (3 * n + meshes) + itemsize * taps * n
    else:
        # solve_ivp's states at every point and midpoint, then the mean accelerations,
        # padded and filtered
        memory = 8 * steps * 7 * n
    return RunEstimate(n_out, substeps, steps, memory)


def machine_memory_bytes() -> int | None:
    """The machine's physical memory, or None where the system does not tell."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        return None


def _refuse_impossible(estimate: RunEstimate, choice: StepChoice | None, fs_hz: float,
                       step_s: float | None) -> None:  # fmt: skip
    """A :class:`SimulationError` with the figures if the run cannot be done."""
    size = (f"{estimate.samples} samples × {estimate.substeps} steps = {estimate.steps:.3g} "
            f"steps, {_bytes(estimate.memory_bytes)} of results")  # fmt: skip
    if choice is not None and choice.substeps > MAX_SUBSTEPS:
        why = (f"step_s = {step_s:g} s asks for" if step_s is not None else
               f"the stability limit of this gear set ({choice.stability_limit_s:.3g} s: its "
               f"highest mode at peak mesh stiffness is {choice.highest_frequency_hz:.4g} Hz) "
               "asks for")  # fmt: skip
        raise SimulationError(
            f"cannot simulate: {why} {choice.substeps} steps per sample at "
            f"fs_hz = {fs_hz:g} Hz ({size}); more than {MAX_SUBSTEPS} means a mode far above "
            "any gear set's: check the masses, inertias and stiffnesses of the description "
            "(a value in the wrong unit)"
        )
    if estimate.steps > MAX_STEPS:
        raise SimulationError(
            f"cannot simulate: the run needs {size}, more than the {MAX_STEPS:.0e} steps "
            "simulate runs at once; shorten duration_s or simulate it in parts"
        )
    memory = machine_memory_bytes()
    if memory is not None and estimate.memory_bytes > memory:
        raise SimulationError(
            f"cannot simulate: the run needs {size}, more than this machine's "
            f"{_bytes(memory)} of memory; shorten duration_s or lower fs_hz"
        )


def _bytes(count: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if count < 1000 or unit == "PB":
            return f"{count:.3g} {unit}"
        count /= 1000
    raise AssertionError("unreachable")
