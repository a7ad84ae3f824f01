"""``epicycle sweep``: simulated datasets, every fault at every operating point."""

import math
import re
from pathlib import Path
from typing import Annotated

import typer

from epicycle.cli.common import (
    GearsetCommand,
    GearsetOption,
    PresetOption,
    app,
    check_output_directory,
    console,
    fail,
    progress_bar,
    resolve_gearset,
    warn,
    writing,
)

_SWEEP_PARAMETERS = re.compile(r"\b(force|resume|zarr)=True\b")


def _as_flags(message: str) -> str:
    """A sweep's message as the command line's user reads it: its options as flags.

    >>> _as_flags("allow overwriting (force=True) or run the rest (resume=True)")
    'allow overwriting (--force) or run the rest (--resume)'
    """
    return _SWEEP_PARAMETERS.sub(lambda m: f"--{m[1]}", message)


def _snrs(values: list[str] | None) -> list[float | None]:
    """``--snr`` values: numbers of dB, or ``none`` for a noise-free record."""
    out: list[float | None] = []
    for text in values or ["none"]:
        if text.strip().lower() == "none":
            out.append(None)
            continue
        try:
            out.append(float(text))
        except ValueError:
            raise fail(f"--snr must be a number of dB or 'none', got {text!r}") from None
    return out


def _warn_if_undiagnosable(gs, spec, short: dict[float, float]) -> None:
    """Say, before the sweep runs, which of its records ``epicycle diagnose`` would refuse
    as too short (``short``: speed → length needed), and the length that would do. A
    warning, not a refusal: short records have uses of their own (a classifier's data, a
    quick look at the dynamics)."""
    from epicycle.workflows.demo import diagnosable_duration_s

    if not short:
        return
    slowest = max(short, key=short.__getitem__)
    which = (
        "none of the records can be diagnosed"
        if len(short) == len(spec.speeds_rpm)
        else f"the records at {', '.join(f'{s:g}' for s in short)} r/min cannot be diagnosed"
    )
    enough = diagnosable_duration_s(gs.with_operating(input_speed_rpm=slowest))
    warn(
        f"{which}: they are {spec.duration_s:g} s long, and epicycle diagnose needs at least "
        f"{short[slowest]:.3g} s of {gs.name} at the slowest speed, {slowest:g} r/min; "
        f"--duration {enough:g} (the default without --duration) makes every record long enough"
    )


@app.command(cls=GearsetCommand)
def sweep(
    out: Annotated[
        Path, typer.Argument(help="Directory for the records and manifest.csv.", file_okay=False)
    ],
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    fault: Annotated[
        list[str] | None,
        typer.Option(
            "--fault",
            "-f",
            help="Tooth fault, or 'healthy' (repeatable; default: healthy and a missing tooth "
            "on the first planet of each group).",
        ),
    ] = None,
    speed: Annotated[
        list[float] | None,
        typer.Option("--speed", help="Input speed in r/min (repeatable; default: the set's)."),
    ] = None,
    load: Annotated[
        list[float] | None,
        typer.Option("--load", help="Load torque in N·m (repeatable; default: the set's)."),
    ] = None,
    snr: Annotated[
        list[str] | None,
        typer.Option(
            "--snr", help="Measurement-noise SNR in dB, or 'none' (repeatable; default: none)."
        ),
    ] = None,
    repeats: Annotated[int, typer.Option(help="Noise realisations per SNR.")] = 1,
    duration: Annotated[
        float | None,
        typer.Option(
            help="Length of each record (s); default: long enough for 'epicycle diagnose' at "
            "the slowest speed, with a margin (li2017 at 700 r/min: 4 s)."
        ),
    ] = None,
    fs: Annotated[float, typer.Option("--fs", help="Sampling frequency (Hz).")] = 5120.0,
    settle: Annotated[
        float, typer.Option(help="Settling time dropped before each record (s).")
    ] = 0.05,
    channel: Annotated[
        list[str] | None,
        typer.Option("--channel", "-c", help="Channel to write (repeatable; default: the set's)."),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            help="Start a local Dask cluster of N worker processes (one thread each); "
            "default: one simulation after another in this process."
        ),
    ] = None,
    scheduler: Annotated[
        str | None,
        typer.Option(
            metavar="ADDRESS",
            help="Run on an existing Dask cluster: its scheduler's address "
            "(tcp://host:8786); its workers need epicycle, not this directory.",
        ),
    ] = None,
    zarr: Annotated[
        bool,
        typer.Option(
            "--zarr",
            help="Also write dataset.zarr (records × channels × time, labels as "
            "coordinates) and manifest.parquet.",
        ),
    ] = False,
    force: Annotated[bool, typer.Option("--force", help="Overwrite existing records.")] = False,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume", help="Keep the records already written by this sweep; run the rest."
        ),
    ] = False,
) -> None:
    """Simulated datasets: every fault at every operating point.

    Labelled HDF5 records and a manifest (manifest.csv: file, fault, damaged member and
    stage, speed, load, SNR, seed). A worker that dies has its simulation run on another;
    Ctrl-C stops within seconds, writes the manifest of what finished and leaves the rest
    to --resume.
    """
    from epicycle.workflows.cluster import ClusterError
    from epicycle.workflows.dataset import MANIFEST_PARQUET, STORE
    from epicycle.workflows.demo import demo_cases, diagnosable_duration_s
    from epicycle.workflows.sweep import (
        SweepError,
        SweepInterruptedError,
        SweepSpec,
        check_sweep,
        run_sweep,
        undiagnosable_speeds,
    )

    gs = resolve_gearset(gearset, preset, needs="dynamics", command="epicycle sweep")
    operating = gs.spec.operating
    speeds = speed or [operating.input_speed * 60.0 / (2.0 * math.pi)]
    check_output_directory(out, option="OUT")
    if duration is None:
        # the slowest speed needs the longest record; a speed the set refuses is left
        # to the sweep's own checks
        duration = max(
            (diagnosable_duration_s(gs.with_operating(input_speed_rpm=s)) for s in speeds
             if math.isfinite(s) and s != 0),
            default=diagnosable_duration_s(gs),
        )  # fmt: skip
    try:
        spec = SweepSpec.checked(
            faults=fault or [spec for _, spec, _ in demo_cases(gs)],
            speeds_rpm=speeds,
            loads_nm=load or [operating.load_torque],
            snr_db=_snrs(snr), repeats=repeats, duration_s=duration, fs_hz=fs,
            settle_s=settle, channels=channel,
        )  # fmt: skip
        where = {"workers": workers, "scheduler": scheduler, "force": force, "resume": resume,
                 "zarr": zarr}  # fmt: skip
        check_sweep(gs, spec, out, **where)
        _warn_if_undiagnosable(gs, spec, undiagnosable_speeds(gs, spec))
        with writing(out), progress_bar() as bar:
            task = bar.add_task("simulating", total=None)
            result = run_sweep(
                gs, spec, out, **where,
                progress=lambda done, total: bar.update(task, completed=done, total=total),
            )  # fmt: skip
    except SweepInterruptedError as exc:
        raise fail(f"{exc}; run the same command with --resume to complete it", 130) from None
    except (SweepError, ClusterError) as exc:
        raise fail(_as_flags(str(exc))) from None
    from rich.table import Table

    table = Table(title=f"{gs.name}: sweep into {out}", show_header=False)
    table.add_row("records", f"{len(result.rows)} ({result.simulations} simulations run)")
    table.add_row("grid", f"{len(spec.faults)} faults × {len(spec.speeds_rpm)} speeds × "
                  f"{len(spec.loads_nm)} loads × {len(spec.snr_db)} SNRs")  # fmt: skip
    table.add_row(
        "each", f"{duration:g} s at {fs:g} Hz, {', '.join(result.rows[0]['channels'].split(';'))}"
    )
    ran = (f"on the cluster at {scheduler}" if scheduler else
           f"on {workers} worker process(es)" if workers else "in this process")  # fmt: skip
    table.add_row("wall time", f"{result.wall_time_s:.1f} s {ran}")
    table.add_row("manifest", str(result.manifest_path))
    if zarr:
        table.add_row("dataset", f"{out / STORE} (xarray.open_zarr), {out / MANIFEST_PARQUET}")
    console().print(table)
