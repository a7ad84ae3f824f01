"""``epicycle simulate`` and ``epicycle modes``: the dynamic model."""

import contextlib
import math
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any

import typer

from epicycle.cli.common import (
    GearsetCommand,
    GearsetOption,
    LoadOption,
    PresetOption,
    SpeedOption,
    app,
    check_output,
    check_positive,
    console,
    fail,
    parse_faults,
    progress_bar,
    resolve_gearset,
    writing,
)

DurationOption = Annotated[
    float | None,
    typer.Option(
        help="Length of the record (s); default: long enough for 'epicycle diagnose' at the "
        "gear set's speed, with a margin (li2017 at 700 r/min: 4 s).",
    ),
]


@app.command(cls=GearsetCommand)
def simulate(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    fault: Annotated[
        list[str] | None,
        typer.Option("--fault", "-f", help="Tooth fault (repeatable; see 'epicycle faults')."),
    ] = None,
    speed: SpeedOption = None,
    load: LoadOption = None,
    duration: DurationOption = None,
    fs: Annotated[float, typer.Option("--fs", help="Sampling frequency (Hz).")] = 5120.0,
    channel: Annotated[
        list[str] | None,
        typer.Option(
            "--channel",
            "-c",
            help="Sensor channel(s) to write (default rot_acc:r): rot_acc:<member>, "
            "acc|vel|disp:<body>.<x|y|theta>, mesh_force:<mesh>, bearing_force:<member>.<x|y>, "
            "housing_acc[:<angle_deg>[:pass]].",
        ),
    ] = None,
    settle: Annotated[
        float, typer.Option(help="Settling time dropped before the record (s).")
    ] = 0.05,
    method: Annotated[
        str,
        typer.Option(
            help="'fox-goodwin' (default), 'explicit' (central differences) or a "
            "solve_ivp method: BDF, Radau, LSODA."
        ),
    ] = "fox-goodwin",
    precision: Annotated[
        str,
        typer.Option(
            help="Compiled schemes: 'mixed' (default: the one dense product per step and the "
            "output filter in single precision, ≲1e-5 of the signal) or 'double'."
        ),
    ] = "mixed",
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write .h5 or .csv.", dir_okay=False)
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write a waveform/spectrum .png.", dir_okay=False)
    ] = None,
    snr: Annotated[
        float | None, typer.Option("--snr", help="Measurement noise: SNR in dB (default none).")
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the measurement noise.", min=0)] = 0,
    speed_ripple: Annotated[
        tuple[float, float] | None,
        typer.Option(
            help="Slow speed fluctuation: relative amplitude and frequency (Hz), "
            "e.g. --speed-ripple 0.01 1."
        ),
    ] = None,
    states: Annotated[
        bool,
        typer.Option(help="HDF5: also write every DOF's signals and the mesh forces."),
    ] = True,
    force: Annotated[bool, typer.Option("--force", help="Overwrite existing files.")] = False,
) -> None:
    """Simulate the vibration, healthy or with tooth faults.

    The lumped-parameter model from static equilibrium, sampled as sensor channels.
    """
    from epicycle.dynamics.errors import SimulationError
    from epicycle.dynamics.integrate import simulate as run_simulation
    from epicycle.dynamics.integrate import simulate_to_file
    from epicycle.dynamics.sensors import default_channel
    from epicycle.io.files import atomic_write
    from epicycle.io.response_file import HDF5_SUFFIXES, SUFFIXES
    from epicycle.workflows.demo import diagnosable_duration_s

    check_positive(duration, "--duration", "seconds")
    check_positive(fs, "--fs", "Hz")
    if snr is not None and not math.isfinite(snr):
        raise fail(f"--snr must be a finite number of dB, got {snr}")
    gs = resolve_gearset(
        gearset, preset, speed, load, needs="dynamics", command="epicycle simulate"
    )
    faults = parse_faults(gs, fault)
    for target, option, suffixes in ((out, "--out", SUFFIXES), (plot, "--plot", (".png",))):
        if target is not None:
            check_output(target, overwrite=force, option=option, suffixes=suffixes)
    if duration is None:
        duration = diagnosable_duration_s(gs)
    channels = channel or [default_channel(gs)]
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.dynamics.sensors import check_channels

    model = GearSetModel(gs, faults)
    try:
        check_channels(channels, gs, model.dof_labels, model.mesh_names)
    except KeyError as exc:
        raise fail(str(exc.args[0])) from None
    # An HDF5 record goes to its file as it is simulated, in memory that does not grow
    # with --duration; a CSV table is computed whole in memory first.
    streamed = out is not None and out.suffix.lower() in HDF5_SUFFIXES
    options = {"fs_hz": fs, "faults": faults, "settle_s": settle, "method": method,
               "noise_snr_db": snr, "seed": seed, "model": model, "speed_ripple": speed_ripple,
               "precision": precision}  # fmt: skip
    simulated = False
    try:
        with _ctrl_c_between_chunks() as interrupted, progress_bar() as bar:
            task = bar.add_task("simulating", total=1.0)

            def report(done: float) -> None:
                if interrupted:
                    raise KeyboardInterrupt
                bar.update(task, completed=done)

            options["progress"] = report
            if streamed:
                with writing(out):
                    record = simulate_to_file(out, gs, duration, channels=channels,
                                              states=states, overwrite=force,
                                              **options)  # fmt: skip
                info, stats = record.solver, record.channels
            else:
                response = run_simulation(gs, duration, **options)
                info = response.solver
                stats = {name: _rms_and_peak(response.channel(name)) for name in channels}
            simulated = True
    except (SimulationError, ValueError) as exc:
        raise fail(str(exc)) from None
    except KeyboardInterrupt:
        if simulated and streamed:
            written = f" after the record was complete: wrote {out}"
        else:
            written = f"; nothing was written under {out}" if out is not None else ""
        raise fail(f"interrupted (Ctrl-C){written}", code=130) from None
    if out is not None and not streamed:
        with writing(out):
            response.save(out, channels, states=states, overwrite=force)
    if out is not None:
        typer.echo(f"wrote {out}")
    if plot is not None:
        shown = response if not streamed else _WrittenChannel(out, channels[0], gs, faults)
        with writing(plot), atomic_write(plot) as partial:
            shown.plot(channels[0], path=partial)
        typer.echo(f"wrote {plot}")
    from rich.table import Table

    table = Table(title=f"{gs.name}: {duration:g} s at {fs:g} Hz", show_header=False)
    table.add_row("faults", ", ".join(f.spec for f in faults) or "none")
    table.add_row("solver", str(info["method"]))
    if "step_s" in info:
        table.add_row(
            "step",
            f"{info['step_s'] * 1e6:.2f} µs ({info['substeps']} per sample), "
            f"highest mode {info['highest_frequency_hz']:.0f} Hz, {info['precision']} precision",
        )
    wall = f"{info['wall_time_s']:.2f} s ({duration / info['wall_time_s']:.1f}× real time)"
    if "stepping_s" in info:
        # the rest is set-up: the stiffness tables, the step, loading the compiled kernel
        wall += (f"; time stepping {info['stepping_s']:.2f} s "
                 f"({(duration + settle) / info['stepping_s']:.1f}×)")  # fmt: skip
    table.add_row("wall time", wall)
    for name in channels:
        rms, peak = stats[name]
        table.add_row(name, f"RMS {rms:.4g}, peak {peak:.4g}")
    table.add_row("long enough to diagnose", _diagnosable(gs, duration))
    console().print(table)


@contextlib.contextmanager
def _ctrl_c_between_chunks() -> Iterator[list[int]]:
    """Turn Ctrl-C into a flag that the progress report raises as KeyboardInterrupt between
    chunks: raised wherever the main thread happens to be, it can land in one of h5py's
    weak-reference callbacks, where Python prints it and carries on, and the run went on to
    the end. A Ctrl-C after the last chunk stops the command once the record is whole."""
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda number, frame: caught.append(number))
    try:
        yield caught
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def _rms_and_peak(x) -> tuple[float, float]:
    import numpy as np

    from epicycle.dynamics.sensors import mean_square, power_blocks

    return math.sqrt(mean_square(power_blocks(x))), float(np.abs(x).max())


class _WrittenChannel:
    """One channel read back from a record streamed to its file, drawn as
    :meth:`Response.plot <epicycle.dynamics.response.Response.plot>` draws it (the figure
    needs the whole channel, 8 bytes a sample, not the states). A plain class, not a
    dataclass: making a dataclass compiles its methods, 1.5 ms of every start-up."""

    def __init__(self, path: Path, name: str, gearset: Any, faults: Any) -> None:
        from epicycle.io.hdf5_layout import channel_key
        from epicycle.io.records import read_signal

        record = read_signal(path, channel=channel_key(name))
        self.name, self.values, self.fs_hz = name, record.x, record.fs_hz
        self.gearset, self.faults = gearset, tuple(faults)

    @property
    def time_s(self):
        import numpy as np

        return np.arange(self.values.size) / self.fs_hz

    def channel(self, name: str):
        return self.values

    def plot(self, channel: str, *, path: Path):
        from epicycle.plot import plot_response

        return plot_response(self, channel, path=path)


def _diagnosable(gs, duration_s: float) -> str:
    """Whether ``epicycle diagnose`` takes a record this long, and if not what it needs."""
    from epicycle.diagnosis import required_duration_s, shortest_duration_s
    from epicycle.workflows.demo import diagnosable_duration_s

    need, why = shortest_duration_s(gs)
    resolved, unresolved = required_duration_s(gs)
    if duration_s >= resolved:
        return "yes"
    if duration_s >= need:
        return (f"yes, but {resolved:.3g} s is needed {unresolved}: shorter, the diagnosis "
                f"names them as one group (--duration {diagnosable_duration_s(gs):g} resolves "
                "them)")  # fmt: skip
    return (f"no: 'epicycle diagnose' needs at least {need:.3g} s {why}; "
            f"--duration {diagnosable_duration_s(gs):g} makes such a record")  # fmt: skip


@app.command(cls=GearsetCommand)
def modes(
    gearset: GearsetOption = None,
    preset: PresetOption = None,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write the table as .csv.", dir_okay=False)
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite --out.")] = False,
) -> None:
    """Natural frequencies and mode types (mean mesh stiffness)."""
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.dynamics.modal import modes as modal_analysis

    gs = resolve_gearset(gearset, preset, needs="dynamics", command="epicycle modes")
    if out is not None:
        check_output(out, overwrite=force, option="--out")
    result = modal_analysis(GearSetModel(gs, mesh_stiffness="mean"))
    from rich.table import Table

    table = Table(title=f"Modes of {gs.name} (mean mesh stiffness)")
    for col in ("mode", "frequency (Hz)", "type"):
        table.add_column(col, justify="right" if col != "type" else "left")
    for number, frequency, kind in result.table():
        table.add_row(str(number), f"{frequency:.1f}", kind)
    console().print(table)
    if out is not None:
        with writing(out):
            result.save(out, overwrite=force)
        typer.echo(f"wrote {out}")
