"""Simulated datasets at scale: every combination of faults and operating points, run here
or on a dask.distributed cluster (one task per batch of simulations,
:mod:`~epicycle.workflows.cluster`), one labelled HDF5 record per case and a manifest (and,
asked for, one Zarr store and a Parquet manifest: :mod:`~epicycle.workflows.dataset`).

A sweep is the Cartesian product of its faults (``None`` is the healthy set), input
speeds, load torques, SNRs and noise repetitions. Each (fault, speed, load) is simulated
once; its SNR and seed variants are that response with different measurement noise
(:meth:`~epicycle.dynamics.response.Response.with_noise`), so they cost a file each, not a
simulation. The simulations step in batches of up to :data:`BATCH` cases, fewer when their
records or responses would pass a bound in bytes (:func:`batch_size`, :func:`sweep_batches`,
:func:`~epicycle.dynamics.batch.simulate_batch`), the faults that cannot share a batch apart
(:func:`fault_groups`), each case's response the same bit for bit
in any batch: the records do not depend on the batches, the worker count or the order the
tasks run in. ``manifest.csv`` has one row per record with the labels a classifier or a
diagnosis study needs: the fault, the damaged member (a planet's group, ``"p1"``) and its
stage(s), and the operating point.

The workers send each simulation's records back and this process alone writes them, each
whole or not at all: a record on disk is always whole, the workers need no shared file
system, and a task run twice (its worker lost) cannot race itself. A Ctrl-C is held back
while a simulation's records are written, then stops the sweep; the manifest lists what
finished, and ``resume`` runs the rest.

>>> import tempfile, epicycle
>>> spec = SweepSpec(faults=[None, "missing_tooth:p1_1"], speeds_rpm=[700],
...                  loads_nm=[200], snr_db=[None, 0], duration_s=0.2)
>>> with tempfile.TemporaryDirectory() as directory:
...     result = run_sweep(epicycle.load_preset("li2017"), spec, directory)
>>> result.simulations, len(result.rows)  # two simulations, each with and without noise
(2, 4)
>>> [row["member"] for row in result.rows]
['none', 'none', 'p1', 'p1']
"""

from __future__ import annotations

import contextlib
import csv
import functools
import itertools
import json
import math
import re
import signal
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from epicycle.errors import EpicycleError
from epicycle.gearset.faults import (
    BearingDefect,
    Fault,
    FaultSpecError,
    bearing_of,
    parse_fault,
)
from epicycle.gearset.model import GearSet
from epicycle.io.files import atomic_write
from epicycle.workflows.cluster import ClusterError, check_address, completed, connected
from epicycle.workflows.dataset import (
    MANIFEST_PARQUET,
    PARTIAL_STORE,
    STORE,
    RecordStore,
    write_manifest_parquet,
)

__all__ = [
    "BATCH", "BATCH_RECORD_BYTES", "BATCH_RESPONSE_BYTES", "SweepCase", "SweepError",
    "SweepInterruptedError", "SweepResult", "SweepSpec", "batch_size", "check_sweep",
    "fault_groups", "fault_labels", "run_sweep", "sweep_batches", "sweep_cases",
    "undiagnosable_speeds",
]  # fmt: skip

#: Simulations of one task at most, stepped together (the batched kernel's tile of cases).
BATCH = 8
#: Bytes of records one task sends back at most (their samples, times included): one
#: message from its worker, held whole by the worker and by this process until written.
#: 20 s records at 5120 Hz take 1.6 MB each: 8 cases of 2 records, 26 MB.
BATCH_RECORD_BYTES = 64 * 2**20
#: Bytes of responses one task's worker holds at once at most (every state of every
#: sample, :func:`~epicycle.dynamics.integrate.estimate_run`): li2017 takes 108 MB for
#: 20 s, so 8 cases of up to 24 s, fewer of longer records (a case alone when its own are
#: more), well under a worker's share of a machine's memory.
BATCH_RESPONSE_BYTES = 2**30

MANIFEST = "manifest.csv"
#: The gear set and the sweep spec a directory's records were made with (for ``resume``).
SPEC_FILE = "sweep.json"
#: What :meth:`SweepCase.record_name` makes: a record of some sweep, in any directory.
RECORD_NAME = re.compile(r"\d{4}_.+_s\d+\.h5")
#: The damaged member and stage of a healthy record, in every table of a sweep.
NO_FAULT = "none"
MANIFEST_COLUMNS = (
    "record", "fault", "member", "stage", "speed_rpm", "load_nm", "snr_db", "seed",
    "duration_s", "fs_hz", "channels",
)  # fmt: skip


class SweepError(EpicycleError, ValueError):
    """A sweep that cannot be run as asked; the message names the field or the file."""


def _finite(values: Sequence[float], name: str, *, positive: bool = False) -> list[float]:
    for v in values:
        if not math.isfinite(v) or (positive and v <= 0):
            what = "positive finite numbers" if positive else "finite numbers"
            raise ValueError(f"{name} must be {what}, got {v!r}")
    if len(set(values)) != len(values):
        raise ValueError(f"{name} has repeated values: {list(values)}")
    return list(values)


class SweepSpec(BaseModel):
    """What to simulate: the grid and the record settings.

    Attributes
    ----------
    faults
        Fault specs (:func:`epicycle.gearset.faults.parse_fault`); ``None`` or ``"healthy"`` is the
        healthy set. One fault per case.
    speeds_rpm, loads_nm
        Input speeds (r/min, non-zero) and load torques (N·m) of the grid.
    snr_db
        Measurement-noise SNRs (dB) of the records; ``None`` is noise-free.
    repeats
        Noise realisations per SNR (seeds 0 … repeats − 1); more than one needs noise.
    duration_s, fs_hz, settle_s
        Record length after the settling time, and sampling frequency.
    channels
        Sensor channels written (default: the gear set's default channel).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    faults: Annotated[list[str | None], Field(min_length=1)] = [None]
    speeds_rpm: Annotated[list[float], Field(min_length=1)]
    loads_nm: Annotated[list[float], Field(min_length=1)]
    snr_db: Annotated[list[float | None], Field(min_length=1)] = [None]
    repeats: Annotated[int, Field(ge=1)] = 1
    duration_s: Annotated[float, Field(gt=0, allow_inf_nan=False)]
    fs_hz: Annotated[float, Field(gt=0, allow_inf_nan=False)] = 5120.0
    settle_s: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.05
    channels: list[str] | None = None

    @field_validator("faults")
    @classmethod
    def _faults(cls, faults: list[str | None]) -> list[str | None]:
        out = [None if f is None or f.strip().lower() == "healthy" else f.strip() for f in faults]
        if len(set(out)) != len(out):
            raise ValueError(f"faults has repeated entries: {faults}")
        return out

    @field_validator("speeds_rpm")
    @classmethod
    def _speeds(cls, speeds: list[float]) -> list[float]:
        if any(s == 0 for s in speeds):
            raise ValueError("input speeds must be non-zero")
        return _finite(speeds, "speeds_rpm")

    @field_validator("loads_nm")
    @classmethod
    def _loads(cls, loads: list[float]) -> list[float]:
        if any(t < 0 for t in loads):
            raise ValueError("load torques must be 0 N·m or more")
        return _finite(loads, "loads_nm")

    @field_validator("snr_db")
    @classmethod
    def _snrs(cls, snrs: list[float | None]) -> list[float | None]:
        _finite([s for s in snrs if s is not None], "snr_db")
        if snrs.count(None) > 1:
            raise ValueError("snr_db lists 'no noise' (None) twice")
        return snrs

    @classmethod
    def checked(cls, **fields) -> SweepSpec:
        """The spec, or a :class:`SweepError` that names the bad field and value."""
        try:
            spec = cls(**fields)
        except ValidationError as exc:
            problems = "; ".join(
                f"{'.'.join(str(p) for p in e['loc']) or 'sweep'}: "
                f"{e['msg'].removeprefix('Value error, ')}"
                for e in exc.errors()
            )
            raise SweepError(f"sweep: {problems}") from None
        if spec.repeats > 1 and spec.snr_db == [None]:
            raise SweepError(
                "sweep: repeats: more than one repetition needs measurement noise (snr_db); "
                "a noise-free simulation is the same every time"
            )
        return spec


@dataclass(frozen=True)
class SweepCase:
    """One simulation of the sweep: a fault at an operating point, and its records (one
    per SNR and seed)."""

    index: int
    fault: str | None
    speed_rpm: float
    load_nm: float
    noise: tuple[tuple[float | None, int], ...]

    def record_name(self, snr_db: float | None, seed: int) -> str:
        """File name of one record, e.g. ``0003_missing_tooth-p1_1_700rpm_200Nm_snr10_s0.h5``."""
        text = "healthy" if self.fault is None else self.fault.replace(":", "-")
        fault = re.sub(r"[^A-Za-z0-9_.-]", "", text)  # a file name on any system
        snr = "clean" if snr_db is None else f"snr{snr_db:g}"
        return f"{self.index:04d}_{fault}_{self.speed_rpm:g}rpm_{self.load_nm:g}Nm_{snr}_s{seed}.h5"

    @property
    def record_names(self) -> list[str]:
        return [self.record_name(snr, seed) for snr, seed in self.noise]


def sweep_cases(spec: SweepSpec) -> list[SweepCase]:
    """The simulations of ``spec``, faults outermost, then speeds and loads."""
    noise = tuple(
        (snr, seed) for snr in spec.snr_db for seed in range(spec.repeats if snr is not None else 1)
    )
    grid = itertools.product(spec.faults, spec.speeds_rpm, spec.loads_nm)
    return [SweepCase(i, f, s, t, noise) for i, (f, s, t) in enumerate(grid)]


def batch_size(gearset: GearSet, spec: SweepSpec, channels: Sequence[str]) -> int:
    """Simulations per task: :data:`BATCH`, or as many fewer (one at least) as keep a
    task's records under :data:`BATCH_RECORD_BYTES` and its responses under
    :data:`BATCH_RESPONSE_BYTES`. Every case of a sweep takes the same bytes (one gear
    set, record length, channel list and list of noise variants), so this is fixed by the
    spec.

    >>> import epicycle
    >>> li2017 = epicycle.load_preset("li2017")
    >>> spec = SweepSpec(speeds_rpm=[700], loads_nm=[200], snr_db=[None, 0], duration_s=20)
    >>> batch_size(li2017, spec, ["rot_acc:r"]), batch_size(li2017, spec.model_copy(
    ...     update={"duration_s": 60}), ["rot_acc:r"])
    (8, 3)
    """
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.dynamics.integrate import estimate_run
    from epicycle.dynamics.stepping import choose_step

    n_record = round(spec.duration_s * spec.fs_hz)
    n_out = round(spec.settle_s * spec.fs_hz) + n_record
    records = len(sweep_cases(spec)[0].noise) * 8 * n_record * (1 + len(channels))
    model = GearSetModel(gearset)  # the states of any fault's model: same DOFs and meshes
    choice = choose_step(model, spec.fs_hz, None, "fox-goodwin")  # simulate_batch's defaults
    responses = estimate_run(model, n_out, choice.substeps, "fox-goodwin", True).memory_bytes
    return max(1, min(BATCH, BATCH_RECORD_BYTES // records, BATCH_RESPONSE_BYTES // responses))


def sweep_batches(
    cases: Sequence[SweepCase], size: int = BATCH, groups: dict[str | None, int] | None = None
) -> list[tuple[SweepCase, ...]]:
    """``cases`` in batches of at most ``size`` (:func:`batch_size`), a task each: the
    cases of each group of faults (``groups``: a fault's group, :func:`fault_groups`;
    default, one group) apart, each group sorted by speed (cases at one speed share their
    healthy meshes' stiffness lookups), then load and index, and cut in runs of ``size``.
    Fixed by the cases, the size and the groups.

    >>> spec = SweepSpec(faults=[None, "missing_tooth:p1_1"], speeds_rpm=[700, 500],
    ...                  loads_nm=[200], duration_s=0.2)
    >>> [[c.index for c in batch] for batch in sweep_batches(sweep_cases(spec))]
    [[1, 3, 0, 2]]
    >>> [[c.index for c in batch] for batch in sweep_batches(sweep_cases(spec), 3)]
    [[1, 3, 0], [2]]
    >>> groups = {None: 0, "missing_tooth:p1_1": 1}
    >>> [[c.index for c in batch] for batch in sweep_batches(sweep_cases(spec), 8, groups)]
    [[1, 0], [3, 2]]
    """
    group_of = groups or {}
    batches = []
    for group in sorted({group_of.get(c.fault, 0) for c in cases}):
        ordered = sorted((c for c in cases if group_of.get(c.fault, 0) == group),
                         key=lambda c: (c.speed_rpm, c.load_nm, c.index))  # fmt: skip
        batches += [tuple(ordered[i : i + size]) for i in range(0, len(ordered), size)]
    return batches


def fault_groups(gearset: GearSet, spec: SweepSpec) -> dict[str | None, int]:
    """The faults of ``spec`` in groups that can step in one batch: a fault that changes
    the kernel's operator (a missing tooth that lowers its mesh's peak stiffness, which
    the constant stiffness K̂ of the scheme is made of:
    :func:`~epicycle.dynamics.newmark.lockstep_key`) cannot share a batch with the other
    faults, and a batch of them would be stepped as several, each padded to the tile's
    eight cases. Found at the spec's first speed and load.

    >>> import epicycle
    >>> li2017 = epicycle.load_preset("li2017")
    >>> spec = SweepSpec(faults=[None, "missing_tooth:p1_1", "missing_tooth:p2r_1"],
    ...                  speeds_rpm=[700], loads_nm=[200], duration_s=1)
    >>> fault_groups(li2017, spec)
    {None: 0, 'missing_tooth:p1_1': 0, 'missing_tooth:p2r_1': 1}
    """
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.dynamics.newmark import lockstep_key
    from epicycle.dynamics.stepping import choose_step

    at = gearset.with_operating(input_speed_rpm=spec.speeds_rpm[0], load_torque_nm=spec.loads_nm[0])
    keys: dict[bytes, int] = {}
    groups = {}
    for fault in spec.faults:
        model = GearSetModel(at, [] if fault is None else [parse_fault(fault, at)])
        key = lockstep_key(model, choose_step(model, spec.fs_hz, None, "fox-goodwin"))
        groups[fault] = keys.setdefault(key, len(keys))
    return groups


def fault_labels(fault: Fault | None, gearset: GearSet) -> tuple[str, str]:
    """(damaged member, stage) of a fault: a planet's group (``"p1"``) or the central
    member (``"s2"``, ``"r"``), and the stage(s) it meshes in (``"1"``, ``"1+2"``); a
    fixed-axis gear and its stage; a bearing defect as its diagnosis candidate
    (``"pl.outer"``) and the stages of the gears its body carries; ``("none", "none")``
    for the healthy set (one word for "no fault" in every label, so that the manifest,
    its Parquet table and the Zarr coordinates say it alike, none of them empty or NaN)."""
    if fault is None:
        return NO_FAULT, NO_FAULT
    if isinstance(fault, BearingDefect):
        name, _ = bearing_of(gearset, fault.bearing)
        layout = gearset.bearings[name]
        if layout.planet_carrier is not None:
            return f"{name}.{fault.location}", gearset.planet_groups[layout.on].stage
        members = set(gearset.shaft_members(layout.on))
        stages = [s.id for s in gearset.stages.values()
                  if members & {s.sun, s.ring, s.carrier}]  # fmt: skip
        stages += [sid for sid, p in gearset.parallel_stages.items() if members & set(p.gears)]
        return f"{name}.{fault.location}", "+".join(stages)
    gear = fault.place(gearset).gear
    for sid, pstage in gearset.parallel_stages.items():
        if gear in pstage.gears:
            return gear, sid
    group = gearset.planet_groups.get(gear.rsplit("_", 1)[0])
    if group is not None and gear in group.planet_names:
        return group.name, group.stage
    member, _, section = gear.partition(".")
    if section:
        return member, section
    stages = [s.id for s in gearset.stages.values() if member in (s.sun, s.ring)]
    return member, "+".join(stages)


@dataclass(frozen=True)
class SweepResult:
    """What a sweep wrote: the manifest rows (one per record), where, and how many
    simulations it ran (fewer than the grid's when it resumed)."""

    directory: Path
    rows: list[dict]
    simulations: int
    wall_time_s: float

    @property
    def manifest_path(self) -> Path:
        return self.directory / MANIFEST


def _case_rows(case: SweepCase, gearset: GearSet, spec: SweepSpec,
               channels: list[str]) -> list[dict]:  # fmt: skip
    """The manifest rows of a case's records."""
    faults = [] if case.fault is None else [parse_fault(case.fault, gearset)]
    member, stage = fault_labels(faults[0] if faults else None, gearset)
    return [
        {
            "record": name, "fault": case.fault or "healthy", "member": member,
            "stage": stage, "speed_rpm": case.speed_rpm, "load_nm": case.load_nm,
            "snr_db": "" if snr is None else snr, "seed": seed,
            "duration_s": spec.duration_s, "fs_hz": spec.fs_hz, "channels": ";".join(channels),
        }
        for (snr, seed), name in zip(case.noise, case.record_names, strict=True)
    ]  # fmt: skip


def _responses(batch: tuple[SweepCase, ...], gearset: GearSet, spec: SweepSpec) -> list:
    """The responses of a batch of simulations, stepped together."""
    from epicycle.dynamics.batch import BatchCase, simulate_batch

    cases = []
    for case in batch:
        gs = gearset.with_operating(input_speed_rpm=case.speed_rpm, load_torque_nm=case.load_nm)
        cases.append(BatchCase(gs, [] if case.fault is None else [parse_fault(case.fault, gs)]))
    return simulate_batch(cases, spec.duration_s, fs_hz=spec.fs_hz, settle_s=spec.settle_s,
                          max_batch=len(cases))  # fmt: skip


def _simulate_cases(batch: tuple[SweepCase, ...], gearset: GearSet, spec: SweepSpec,
                    channels: list[str]) -> list[list[tuple[str, bytes]] | Exception]:  # fmt: skip
    """Run a batch of simulations (on a worker) and give each case's records back as (file
    name, HDF5 bytes), or the error that stopped it: the sweep's own process writes them,
    so the workers need no access to its directory and a worker that dies leaves nothing
    behind. If the batch fails, its cases are run one by one (a case's response is the same
    in any batch), so that one failing case does not take the others with it."""
    import tempfile

    try:
        responses: list = _responses(batch, gearset, spec)
    except Exception:
        if len(batch) == 1:
            raise
        responses = []
        for case in batch:
            try:
                responses += _responses((case,), gearset, spec)
            except Exception as error:  # reported for this case alone
                responses.append(error)
    records: list[list[tuple[str, bytes]] | Exception] = []
    with tempfile.TemporaryDirectory(prefix="epicycle-sweep-") as scratch:
        for case, response in zip(batch, responses, strict=True):
            if isinstance(response, Exception):
                records.append(response)
                continue
            records.append([])
            for (snr, seed), name in zip(case.noise, case.record_names, strict=True):
                path = response.with_noise(snr, seed).save(Path(scratch) / name, channels,
                                                           states=False)  # fmt: skip
                records[-1].append((name, path.read_bytes()))
    return records


def _check(gearset: GearSet, spec: SweepSpec) -> list[str]:
    """Every fault and channel of ``spec`` is valid for ``gearset``; the channels to write."""
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.dynamics.sensors import check_channels, default_channel

    faults = []
    for text in spec.faults:
        if text is None:
            continue
        try:
            faults.append(parse_fault(text, gearset))
        except FaultSpecError as exc:
            raise SweepError(f"sweep: faults: {exc}") from None
    channels = spec.channels or [default_channel(gearset)]
    model = GearSetModel(gearset, faults[:1])
    try:
        check_channels(channels, gearset, model.dof_labels, model.mesh_names)
    except KeyError as exc:
        raise SweepError(f"sweep: channels: {exc.args[0]}") from None
    top = max(s.mesh_frequency_hz for s in gearset.with_operating(
        input_speed_rpm=max(spec.speeds_rpm, key=abs)).kinematics.stages.values())  # fmt: skip
    if spec.fs_hz <= 2.0 * top:
        raise SweepError(
            f"sweep: fs_hz = {spec.fs_hz:g} Hz cannot show the mesh frequency {top:.1f} Hz at "
            f"the fastest speed of the sweep: it must exceed {2 * top:.1f} Hz"
        )
    return channels


def check_sweep(
    gearset: GearSet, spec: SweepSpec, directory: str | Path, *, workers: int | None = None,
    scheduler: str | None = None, force: bool = False, resume: bool = False, zarr: bool = False,
) -> tuple[list[str], list[SweepCase], Path]:  # fmt: skip
    """Check a sweep before it runs (see :func:`run_sweep`): the channels it writes, its
    simulations and its directory, or a :class:`SweepError`."""
    if force and resume:
        raise SweepError("sweep: give either force (overwrite) or resume (keep), not both")
    if workers is not None and scheduler is not None:
        raise SweepError("sweep: give either workers (a local cluster) or scheduler (an "
                         "existing one), not both")  # fmt: skip
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):  # fmt: skip
        raise SweepError(f"sweep: workers must be a whole number of processes ≥ 1, got {workers!r}")
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler.strip()):
        raise SweepError(f"sweep: scheduler must be a scheduler's address, got {scheduler!r}")
    if scheduler is not None:
        try:
            check_address(scheduler)
        except ClusterError as exc:
            raise SweepError(f"sweep: scheduler: {exc}") from None
    channels = _check(gearset, spec)
    cases = sweep_cases(spec)
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise SweepError(f"sweep: {out} exists and is not a directory")
    dataset = [STORE, PARTIAL_STORE, MANIFEST_PARQUET] if zarr else []
    names = [MANIFEST, SPEC_FILE, *dataset, *(n for c in cases for n in c.record_names)]
    clashes = [n for n in names if (out / n).exists()]
    if clashes and not (force or resume):
        raise SweepError(
            f"sweep: {out} already holds {_first_few(clashes)}; choose another directory, allow "
            "overwriting (force=True) or keep what is there and run the rest (resume=True)"
        )
    stale = [n for n in (STORE, PARTIAL_STORE, MANIFEST_PARQUET) if not zarr and (out / n).exists()]
    if stale and (force or resume):
        raise SweepError(
            f"sweep: {out} holds {', '.join(stale)} of a sweep run with zarr, which this one "
            "would leave out of step with its records and manifest.csv; run it with zarr "
            "(zarr=True) too, or remove them"
        )
    foreign = sorted(
        p.name for p in out.glob("*.h5") if RECORD_NAME.fullmatch(p.name) and p.name not in names
    ) if out.is_dir() else []  # fmt: skip
    if resume and (clashes or foreign):
        # records this sweep would not write may be its own, of a grid since changed:
        # the sweep file says which, and how it changed
        _check_resumable(out, gearset, spec)
    if foreign:
        raise SweepError(
            f"sweep: {out} holds {len(foreign)} record(s) of another sweep that this one would "
            f"not rewrite ({_first_few(foreign)}): its manifest would not list them; remove "
            "them or choose another directory"
        )
    return channels, cases, out


def undiagnosable_speeds(gearset: GearSet, spec: SweepSpec) -> dict[float, float]:
    """The speeds (r/min) of ``spec`` at which its records are too short for
    :func:`~epicycle.diagnosis.diagnose` (and ``epicycle diagnose``), each with the length
    the diagnosis needs there (s, :func:`~epicycle.diagnosis.shortest_duration_s`); empty
    when every record can be diagnosed. The slower the speed, the longer the record needed.

    >>> import epicycle
    >>> li2017 = epicycle.load_preset("li2017")
    >>> spec = SweepSpec(faults=[None], speeds_rpm=[350, 700], loads_nm=[200], duration_s=4)
    >>> {rpm: round(need, 1) for rpm, need in undiagnosable_speeds(li2017, spec).items()}
    {350.0: 6.0}
    >>> undiagnosable_speeds(li2017, spec.model_copy(update={"duration_s": 7}))
    {}
    """
    from epicycle.diagnosis import shortest_duration_s

    short = {}
    for rpm in spec.speeds_rpm:
        need, _ = shortest_duration_s(gearset.with_operating(input_speed_rpm=rpm))
        # as the diagnosis counts: a record has round(duration·fs) samples
        if round(spec.duration_s * spec.fs_hz) < round(need * spec.fs_hz):
            short[rpm] = need
    return short


def _first_few(names: list[str]) -> str:
    return ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")


def _provenance(gearset: GearSet, spec: SweepSpec) -> dict:
    return {"gearset": gearset.spec.model_dump(mode="json"), "sweep": spec.model_dump(mode="json")}


def _check_resumable(out: Path, gearset: GearSet, spec: SweepSpec) -> None:
    """The records in ``out`` were made by this very sweep of this gear set."""
    try:
        made = json.loads((out / SPEC_FILE).read_text())
    except (OSError, ValueError):
        raise SweepError(
            f"sweep: cannot resume in {out}: its {SPEC_FILE} is missing or unreadable, so "
            "nothing says how the records there were made"
        ) from None
    now = _provenance(gearset, spec)
    if made.get("gearset") != now["gearset"]:
        raise SweepError(f"sweep: cannot resume in {out}: its records are of another gear-set "
                         "description")  # fmt: skip
    before = made.get("sweep", {})
    changed = sorted(k for k in now["sweep"] if before.get(k) != now["sweep"][k])
    if changed:
        shown = "; ".join(
            f"{k}: {_setting(before.get(k))} then, {_setting(now['sweep'][k])} now" for k in changed
        )
        raise SweepError(
            f"sweep: cannot resume in {out}: its records are of this gear set but of a sweep "
            f"set up otherwise ({shown}); resume with the settings of its {SPEC_FILE}, or run "
            "these in another directory (or overwrite the records there: force=True)"
        )


def _setting(value: Any) -> str:
    """A sweep setting as a resume refusal shows it (``None``: the default was used)."""
    return "the default" if value is None else repr(value)


class SweepInterruptedError(SweepError):
    """A sweep stopped by Ctrl-C (SIGINT): what it finished is written, manifest included
    (:attr:`result`), and a resume runs the rest."""

    def __init__(self, result: SweepResult, total: int) -> None:
        self.result = result
        super().__init__(
            f"sweep interrupted: {result.simulations} of {total} simulations finished; "
            f"{len(result.rows)} records and {MANIFEST} are in {result.directory}"
        )


@contextlib.contextmanager
def _uninterrupted():
    """Hold a Ctrl-C (SIGINT) back until the block has run, so a record and its place in
    the store are written whole (in the main thread; elsewhere signals cannot arrive)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda number, frame: caught.append(number))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def _write_manifests(out: Path, rows: list[dict], *, parquet: bool) -> None:
    with atomic_write(out / MANIFEST) as partial, partial.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=MANIFEST_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    if parquet:
        write_manifest_parquet(out / MANIFEST_PARQUET, rows, MANIFEST_COLUMNS)


def _run(gearset: GearSet, spec: SweepSpec, channels: list[str], cases: list[SweepCase],
         out: Path, client, *, resume: bool, force: bool, zarr: bool,
         progress: Callable[[int, int], None] | None):  # fmt: skip
    """Run a checked sweep (see :func:`run_sweep`): the manifest rows of what finished, the
    simulations to run and how many ran, the failed ones, and whether Ctrl-C stopped it."""
    out.mkdir(parents=True, exist_ok=True)
    with atomic_write(out / SPEC_FILE) as partial:
        partial.write_text(json.dumps(_provenance(gearset, spec), indent=1))
    rows_of = {
        case.index: _case_rows(case, gearset.with_operating(
            input_speed_rpm=case.speed_rpm, load_torque_nm=case.load_nm), spec, channels)
        for case in cases
    }  # fmt: skip
    finished = {
        c.index for c in cases if resume and all((out / n).exists() for n in c.record_names)
    }
    todo = [c for c in cases if c.index not in finished]
    kept = len(finished)
    store = RecordStore(out, [r for c in cases for r in rows_of[c.index]], channels,
                        fresh=force) if zarr else None  # fmt: skip
    failures: list[tuple[SweepCase, BaseException]] = []
    interrupted = False
    try:
        if store is not None:  # the records kept from before go in first
            before = {n for c in cases if c.index in finished for n in c.record_names}
            for name in store.missing:
                if name in before:
                    with _uninterrupted():
                        store.add(out / name)
        simulate_cases = functools.partial(_simulate_cases, gearset=gearset, spec=spec,
                                           channels=channels)  # fmt: skip
        # the batches of the whole sweep, less what is finished: fixed by the spec
        size, groups = batch_size(gearset, spec, channels), fault_groups(gearset, spec)
        batches = [b for b in (tuple(c for c in batch if c.index not in finished)
                               for batch in sweep_batches(cases, size, groups)) if b]  # fmt: skip
        results = completed(simulate_cases, batches, client, name="epicycle-sweep")
        with contextlib.closing(results):
            for batch, records_of, error in results:
                if error is not None:
                    failures.extend((case, error) for case in batch)
                    continue
                for case, records in zip(batch, records_of, strict=True):
                    if isinstance(records, Exception):
                        failures.append((case, records))
                        continue
                    with _uninterrupted():
                        for name, image in records:
                            with atomic_write(out / name) as partial:
                                partial.write_bytes(image)
                            if store is not None:
                                store.add(out / name)
                        finished.add(case.index)
                    if progress is not None:
                        progress(len(finished) - kept, len(todo))
    except KeyboardInterrupt:
        interrupted = True
    rows = [row for c in cases if c.index in finished for row in rows_of[c.index]]
    try:
        with _uninterrupted():
            _write_manifests(out, rows, parquet=zarr)
            if store is not None:
                store.finish()
    except KeyboardInterrupt:  # held back until the manifest was written
        interrupted = True
    return rows, todo, len(finished) - kept, failures, interrupted


def run_sweep(
    gearset: GearSet,
    spec: SweepSpec,
    directory: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    force: bool = False,
    resume: bool = False,
    zarr: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> SweepResult:
    """Simulate every case of ``spec`` and write its records and ``manifest.csv``.

    Parameters
    ----------
    gearset
        The gear set; the sweep sets its operating point.
    spec
        The grid and record settings.
    directory
        Where the records and the manifest go (created if missing).
    workers
        Start a local dask.distributed cluster of this many worker processes (one thread
        each) and run one task per batch of simulations (:func:`sweep_batches`) on it.
        Its workers are forked from this process on Linux (they start with the simulator
        imported here) and spawned elsewhere: a script calling this needs the
        ``if __name__ == "__main__":`` guard.
    scheduler
        Or run the tasks on an existing cluster: its scheduler's address. Without
        either, the simulations run here, one after another.
    force
        Overwrite records and a manifest that are already there; without it (or
        ``resume``), the sweep refuses to start and names them. Records of another sweep
        that this one would not rewrite (another grid) are refused with or without it: the
        directory would hold records its manifest does not list.
    resume
        Keep the simulations whose records are all there (from an interrupted run of the
        same sweep) and run the others; the manifest lists them all.
    zarr
        Also write the dataset as one Zarr store and the manifest as Parquet (see
        :mod:`epicycle.workflows.dataset`).
    progress
        Called with (simulations done, simulations to run) as they finish.

    Every simulation runs with one BLAS thread, and its records are the same bit for
    bit wherever it ran and whichever cases shared its batch (they agree with
    :func:`~epicycle.dynamics.integrate.simulate` to the batch's stated tolerance, see
    :func:`~epicycle.dynamics.batch.simulate_batch`). The records are written by this
    process alone, each whole or not at all. A task whose worker dies is run on another;
    one that fails for good leaves the others to finish.

    Raises
    ------
    SweepError
        For a bad fault, channel, sampling frequency, worker count or scheduler, or files
        in the way: checked before anything is simulated or written. After the run, if
        simulations failed (the message names them); the others' records and the
        manifest of what finished are written, and a resume runs the rest.
    SweepInterruptedError
        On Ctrl-C (SIGINT): the tasks are cancelled, the manifest of what finished
        written, within seconds.
    ClusterError
        If the scheduler cannot be reached.
    """
    channels, cases, out = check_sweep(gearset, spec, directory, workers=workers,
                                       scheduler=scheduler, force=force, resume=resume,
                                       zarr=zarr)  # fmt: skip
    started = time.perf_counter()
    if workers is not None:  # imported once here, not in each worker forked from here
        import epicycle.dynamics.integrate  # noqa: F401
    with connected(workers=workers, scheduler=scheduler) as client:  # before any file
        rows, todo, ran, failures, interrupted = _run(gearset, spec, channels, cases, out, client,
                                                resume=resume, force=force, zarr=zarr,
                                                progress=progress)  # fmt: skip
    result = SweepResult(out, rows, ran, time.perf_counter() - started)
    if interrupted:
        raise SweepInterruptedError(result, len(todo))
    if failures:
        shown = "; ".join(
            f"case {c.index:04d} ({c.fault or 'healthy'}, {c.speed_rpm:g} r/min, "
            f"{c.load_nm:g} N·m): {type(e).__name__}: {e}"
            for c, e in failures[:3]
        ) + (f"; and {len(failures) - 3} more" if len(failures) > 3 else "")
        raise SweepError(
            f"sweep: {len(failures)} of {len(todo)} simulations failed: {shown}; the other "
            f"records and {MANIFEST} are in {out}"
        ) from failures[0][1]
    return result
