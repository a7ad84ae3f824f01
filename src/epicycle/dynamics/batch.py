"""Simulating many cases of one gear set together: :func:`simulate_batch`.

A dataset is many simulations of one gear set at different speeds, loads and tooth
faults. They share the compiled scheme's step and its constant operator (the inverted
matrix of the implicit increment folded with K̂, C and the mesh gradients, see
:mod:`epicycle.dynamics.kernel`), so :func:`simulate_batch` steps them in lock-step in
one compiled kernel: one call steps every case, the operator stays in the first-level
cache for all of them, and the mesh-stiffness lookups of instances with the same k_g(t)
(the healthy meshes of cases at the same speed) are made once for all.

The dense product and the output filter are vectorised over the cases (eight rows × eight
cases at a time, in registers: :mod:`epicycle.dynamics.tile`), every case in its own lane
with the same operations in the same order. So each case's response is the same bit for
bit in any batch, whatever its width, the case's place in it and the other cases (and so
whatever the worker count of a sweep, or how it groups its cases), and the same when run
again. It is not bit for bit ``simulate``'s, whose product sums in another order: the
RMS of each signal's difference is at most 2e-5 of the signal's RMS in the default mixed
precision (the size of the single-precision product's rounding; the scheme's own error is
0.22 %) and 1e-10 in double precision (tested). Cases that cannot share a batch (another
gear set, another record length or time origin) are grouped apart, automatically.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationArgumentError, SimulationError
from epicycle.dynamics.integrate import (
    _check_arguments,
    _refuse_impossible,
    estimate_run,
    machine_memory_bytes,
    record_response,
)
from epicycle.dynamics.newmark import lockstep_key, run_newmark_batch
from epicycle.dynamics.response import Response
from epicycle.dynamics.stability import divergence_limit
from epicycle.dynamics.static import rigid_body_mode, static_state
from epicycle.dynamics.stepping import COMPILED_METHODS, SCHEME_NAMES, choose_step, output_filter
from epicycle.gearset.faults import Fault
from epicycle.gearset.model import GearSet
from epicycle.stiffness.tvms import resolve_time_origin

__all__ = ["MAX_BATCH", "BatchCase", "simulate_batch"]

#: Cases stepped together at most; a longer list is stepped in batches of this size. Past
#: ~16 cases the states and filter histories of a batch outgrow the second-level cache. A
#: batch is padded to a multiple of the tile's eight cases.
MAX_BATCH = 16


@dataclass(frozen=True)
class BatchCase:
    """One simulation of :func:`simulate_batch`: a gear set at its operating point, its
    tooth faults, and the measurement noise of its sensor channels (as ``simulate``'s
    ``noise_snr_db`` and ``seed``). ``model``: a prebuilt :class:`GearSetModel` of
    ``gearset`` and ``faults``."""

    gearset: GearSet
    faults: Sequence[Fault] = ()
    noise_snr_db: float | None = None
    seed: int = 0
    model: GearSetModel | None = field(default=None, compare=False)


@dataclass
class _Prepared:
    """A case ready to step: its model, origin, initial state and divergence limit."""

    case: BatchCase
    model: GearSetModel
    origin: float
    q0: np.ndarray
    v0: np.ndarray
    rigid: np.ndarray | None
    limit: float
    memory_bytes: int


def simulate_batch(
    cases: Sequence[BatchCase],
    duration_s: float,
    *,
    fs_hz: float = 5120.0,
    settle_s: float = 0.05,
    time_origin: str | float = "gearset",
    method: str = "fox-goodwin",
    step_s: float | None = None,
    chunk_s: float = 0.25,
    anti_alias: bool = True,
    speed_ripple: tuple[float, float] | None = None,
    precision: str = "mixed",
    max_batch: int = MAX_BATCH,
    progress: Callable[[float], None] | None = None,
) -> list[Response]:
    """Simulate ``cases`` in lock-step, as many at a time as can share a batch.

    The arguments are those of :func:`~epicycle.dynamics.integrate.simulate`, for every
    case; ``method`` is one of the compiled schemes. Cases whose scheme, step and
    operator agree (:func:`~epicycle.dynamics.newmark.lockstep_key`: one gear set at any
    speeds, loads and faults) and whose records start at the same instant of the gear
    set's clock step together, at most ``max_batch`` at a time. ``progress`` is called
    with the fraction of the cases done.

    Returns
    -------
    list of Response
        One per case, in the order of ``cases``, each the same bit for bit in any batch,
        and ``simulate(case.gearset, duration_s, faults=case.faults, ...)``'s with the same
        arguments to 2e-5 of each signal's RMS (mixed precision; 1e-10 in double).
        ``solver["stepping_s"]`` and ``solver["wall_time_s"]`` are the case's share of its
        batch's.

    Raises
    ------
    SimulationArgumentError
        For an argument or case that is not valid (see ``simulate``), before any work.
    SimulationError
        For a run that cannot be done (as ``simulate`` refuses it, or cases whose
        results together need more memory than the machine has), before any work; or a
        case that diverges.

    Examples
    --------
    >>> import epicycle
    >>> from epicycle.dynamics.batch import BatchCase, simulate_batch
    >>> gs = epicycle.load_preset("li2017")
    >>> cases = [BatchCase(gs.with_operating(input_speed_rpm=rpm)) for rpm in (600, 700)]
    >>> batch = simulate_batch(cases, 0.01, settle_s=0.0)
    >>> again = simulate_batch(cases[::-1], 0.01, settle_s=0.0)  # another batch
    >>> bool((batch[1].acceleration == again[0].acceleration).all())
    True
    >>> alone = epicycle.simulate(cases[1].gearset, 0.01, settle_s=0.0)
    >>> rms = lambda x: float(np.sqrt(np.mean(x**2)))
    >>> rms(batch[1].acceleration - alone.acceleration) < 2e-5 * rms(alone.acceleration)
    True
    """
    cases = _checked_cases(cases, max_batch)
    if method not in COMPILED_METHODS:
        raise SimulationArgumentError(
            f"method must be one of the compiled schemes ({', '.join(COMPILED_METHODS)}) "
            f"to simulate a batch, got {method!r}"
        )
    for case in cases:
        _check_arguments(
            case.gearset, duration_s, fs_hz, case.faults, settle_s, time_origin, method,
            step_s, 1e-6, None, case.model, progress, chunk_s, anti_alias, case.noise_snr_db,
            case.seed, speed_ripple, precision,
        )  # fmt: skip
    ripple = (0.0, 1.0) if speed_ripple is None else tuple(float(x) for x in speed_ripple)
    n_settle, n_record = round(settle_s * fs_hz), round(duration_s * fs_hz)
    n_out = n_settle + n_record
    prepared = [_prepare(case, time_origin, n_settle / fs_hz, n_out, fs_hz, method, step_s,
                         anti_alias, precision) for case in cases]  # fmt: skip
    groups: dict[tuple, list[int]] = {}
    for index, p in enumerate(prepared):
        choice = choose_step(p.model, fs_hz, step_s, method)
        key = (lockstep_key(p.model, choice, precision), p.origin)
        groups.setdefault(key, []).append(index)
    batches = [members[i : i + max_batch] for members in groups.values()
               for i in range(0, len(members), max_batch)]  # fmt: skip
    # every response is returned, so all of them are held at once
    memory, needed = machine_memory_bytes(), sum(p.memory_bytes for p in prepared)
    if memory is not None and needed > memory:
        raise SimulationError(
            f"cannot simulate: the {len(cases)} cases need {needed / 1e9:.3g} GB of results, "
            f"more than this machine's {memory / 1e9:.3g} GB; simulate fewer cases at a time "
            "or shorten duration_s"
        )
    responses: list[Response | None] = [None] * len(cases)
    done = 0
    for members in batches:
        batch = [prepared[i] for i in members]
        choice = choose_step(batch[0].model, fs_hz, step_s, method)
        fir = output_filter(choice.substeps) if anti_alias else np.ones(1)
        t0 = batch[0].origin - n_settle / fs_hz
        clock = time.perf_counter()
        *out, stepping_s = run_newmark_batch(
            [p.model for p in batch], t0, n_out, choice, [p.q0 for p in batch],
            [p.v0 for p in batch], [p.rigid for p in batch], None, chunk_s, fs_hz, fir,
            [p.limit for p in batch], *ripple, precision, tiled=True,
        )  # fmt: skip
        share = 1.0 / len(batch)
        wall = (time.perf_counter() - clock) * share
        for b, (index, p) in enumerate(zip(members, batch, strict=True)):
            info = {"method": SCHEME_NAMES[method], "step_s": choice.step_s,
                    "substeps": choice.substeps, "precision": precision,
                    "highest_frequency_hz": choice.highest_frequency_hz,
                    "stepping_s": stepping_s * share, "wall_time_s": wall}  # fmt: skip
            q, v, a, forces = (x[b, n_settle:] for x in out)
            responses[index] = record_response(
                p.case.gearset, p.model, fs_hz, n_settle, p.origin, q, v, a, forces, 0, info,
                p.case.noise_snr_db, p.case.seed,
            )  # fmt: skip
        done += len(batch)
        if progress is not None:
            progress(done / len(cases))
    return responses


def _checked_cases(cases: object, max_batch: object) -> list[BatchCase]:
    if isinstance(max_batch, bool) or not isinstance(max_batch, int | np.integer) or max_batch < 1:
        raise SimulationArgumentError(f"max_batch must be a whole number ≥ 1, got {max_batch!r}")
    if not isinstance(cases, Sequence) or not cases:
        raise SimulationArgumentError(f"cases must be a non-empty list of BatchCase, got {cases!r}")
    for case in cases:
        if not isinstance(case, BatchCase):
            raise SimulationArgumentError(
                f"cases: {case!r} is not a BatchCase (BatchCase(gearset, faults, "
                "noise_snr_db, seed))"
            )
    return list(cases)


def _prepare(case: BatchCase, time_origin: str | float, settle_s: float, n_out: int,
             fs_hz: float, method: str, step_s: float | None, anti_alias: bool,
             precision: str) -> _Prepared:  # fmt: skip
    """The model, origin, static initial state and divergence limit of ``case``, the run
    refused as ``simulate`` refuses it (steps, memory)."""
    model = case.model or GearSetModel(case.gearset, case.faults)
    try:
        origin = resolve_time_origin(case.gearset, model.faults, time_origin)
    except ValueError as exc:
        raise SimulationArgumentError(str(exc)) from None
    choice = choose_step(model, fs_hz, step_s, method)
    estimate = estimate_run(model, n_out, choice.substeps, method, anti_alias, precision)
    _refuse_impossible(estimate, choice, fs_hz, step_s)
    rigid = rigid_body_mode(model)
    q_static = static_state(model, origin - settle_s, rigid)
    limit = divergence_limit(q_static, q_static)  # as in simulate
    return _Prepared(case, model, origin, q_static, np.zeros(model.n_dof), rigid, limit,
                     estimate.memory_bytes)  # fmt: skip
