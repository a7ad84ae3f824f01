"""``epicycle diagnose`` and ``epicycle demo``: the diagnosis of records."""

import math
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from epicycle.cli.common import (
    GearsetCommand,
    GearsetOption,
    PresetOption,
    app,
    as_typed,
    at_operating,
    check_operating,
    check_output_directory,
    check_positive,
    console,
    fail,
    progress_bar,
    resolve_gearset,
    writing,
)

if TYPE_CHECKING:
    from rich.text import Text

    from epicycle.report import Provenance


def _mark(supports: bool | None) -> "Text":
    """A green tick for yes, a red cross for no, a dash for neither."""
    from rich.text import Text

    return {True: Text("✔", style="green"), False: Text("✘", style="red"), None: Text("–")}[
        supports
    ]


def _diagnosis_tables(result, provenance: "Provenance") -> list:
    from rich.table import Table
    from rich.text import Text

    verdict = result.summary.upper()
    head = Table(title=f"{result.gearset_name} at {result.speed_rpm:g} r/min", show_header=False)
    head.add_row("verdict", Text(verdict, style="bold"))
    head.add_row("confidence", f"{result.confidence:.2f}")
    k = result.features.kurtogram
    head.add_row("kurtogram", f"level {k.level:.1f}, fc {k.fc_hz:.0f} Hz, bw {k.bw_hz:.0f} Hz, "
                 f"K max {k.kmax:.2f}")  # fmt: skip
    pairs = result.pairs
    if pairs is not None:
        head.add_row("impulse pairs", f"period {pairs.period_s:.4f} s, interval "
                     f"{pairs.interval_s:.4f} ± {pairs.interval_std_s:.4f} s")  # fmt: skip
    steps = Table(title="evidence")
    for col in ("step", "finding", "✔", "score"):
        steps.add_column(col)
    for f in result.findings:
        steps.add_row(f.step, f.statement, _mark(f.supports), f"{f.score:.2f}")
    inputs = Table(title="diagnosed from", show_header=False)
    for label, text in provenance.rows().items():
        inputs.add_row(label, text)
    return [head, steps, inputs]


DiagnoseGearsetOption = Annotated[
    Path | None,
    typer.Option(
        "--gearset",
        "-g",
        help="Gear-set description (TOML file) the record was taken on; needed unless the "
        "file holds its gear set (epicycle's HDF5 files do).",
        dir_okay=False,
    ),
]
DiagnosePresetOption = Annotated[
    str | None,
    typer.Option(
        "--preset",
        "-p",
        help="Built-in gear set the record was taken on (see 'epicycle presets'); needed "
        "unless the file holds its gear set.",
    ),
]


@app.command(cls=GearsetCommand)
def diagnose(
    signal: Annotated[
        Path,
        typer.Argument(
            help="Record: .csv .tsv .txt (also .gz) .wav .flac .ogg .mat .h5 .npy .tdms .uff"
        ),
    ],
    gearset: DiagnoseGearsetOption = None,
    preset: DiagnosePresetOption = None,
    speed: Annotated[
        float | None,
        typer.Option(
            "--speed",
            help="Input speed in r/min when the record was taken; checked against the "
            "file's (and the baseline's), if it states one.",
        ),
    ] = None,
    fs: Annotated[
        float | None,
        typer.Option("--fs", help="Sampling frequency (Hz); checked against the file's, if any."),
    ] = None,
    channel: Annotated[
        str | None, typer.Option("--channel", "-c", help="Column, variable or channel to read.")
    ] = None,
    delimiter: Annotated[
        str | None,
        typer.Option(help="Text records: the column delimiter (',' ';' tab whitespace)."),
    ] = None,
    decimal: Annotated[
        str | None, typer.Option(help="Text records: the decimal mark ('.' or ',').")
    ] = None,
    baseline: Annotated[
        Path | None,
        typer.Option(help="Record of the healthy machine (same speed, channel and fs)."),
    ] = None,
    baseline_channel: Annotated[
        str | None,
        typer.Option(
            help="The baseline's column, variable or channel (default: the record's channel "
            "name, or --channel)."
        ),
    ] = None,
    tacho: Annotated[
        str | None,
        typer.Option(help="Tacho channel of the input member in the same file(s): order track."),
    ] = None,
    pulses_per_rev: Annotated[int, typer.Option(help="Tacho pulses per revolution.", min=1)] = 1,
    tacho_threshold: Annotated[
        float | None,
        typer.Option(
            help="Level a tacho pulse's rising edge crosses (default: the middle of its range)."
        ),
    ] = None,
    tacho_hysteresis: Annotated[
        float | None,
        typer.Option(
            help="How far below --tacho-threshold the tacho must fall before the next edge "
            "counts (default: a tenth of its range); raise it for a noisy tacho.",
            min=0.0,
        ),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    report: Annotated[
        Path | None,
        typer.Option(help="Write an HTML report and its figures (PNG) into this directory."),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite an existing report.")] = False,
) -> None:
    """Diagnose a record: healthy, or which gear is damaged.

    The gear set is the one the file holds (epicycle's HDF5 files hold theirs), else the
    one --preset or --gearset names. The output names the file, channel, baseline, gear
    set, speed and fs it used and where each came from.
    """
    from epicycle.cli.provenance import (
        check_same_gearset,
        diagnosis_gearset,
        diagnosis_speed_rpm,
    )
    from epicycle.diagnosis import DiagnosisError
    from epicycle.diagnosis import diagnose as run_diagnosis
    from epicycle.io.records import SignalInputError, read_signal
    from epicycle.report import Provenance, ReportExistsError, report_files, write_report

    check_operating(speed)
    if tacho is None and (tacho_threshold is not None or tacho_hysteresis is not None):
        raise fail("--tacho-threshold and --tacho-hysteresis need a --tacho")
    edges = {"threshold": tacho_threshold, "hysteresis": tacho_hysteresis}
    if report is not None:
        check_output_directory(report, option="--report")
        if not force:
            clashes = [n for n in report_files() if (report / n).exists()]
            if clashes:
                raise fail(f"{report} already holds a report ({', '.join(clashes)}); "
                           "pass --force to overwrite it")  # fmt: skip
    if baseline_channel is not None and baseline is None:
        raise fail("--baseline-channel needs a --baseline")
    text = {"delimiter": delimiter, "decimal": decimal}
    try:
        record = read_signal(signal, channel=channel, fs=fs, **text)
        reference = (
            _read_baseline(baseline, baseline_channel, record, channel, fs, text)
            if baseline is not None
            else None
        )
        pulses = None if tacho is None else read_signal(signal, channel=tacho, fs=fs, **text).x
        base_pulses = (
            read_signal(baseline, channel=tacho, fs=fs, **text).x
            if tacho is not None and baseline is not None
            else None
        )
    except SignalInputError as exc:
        raise fail(as_typed(str(exc))) from None
    gs, gs_origin = diagnosis_gearset(record, gearset, preset)
    if reference is not None:
        check_same_gearset(reference, gs)
    speed, speed_source = diagnosis_speed_rpm(record, reference, speed)
    for path, train, rec in ((signal, pulses, record), (baseline, base_pulses, reference)):
        if train is not None:
            _check_tacho_speed(path, tacho, train, rec.fs_hz, pulses_per_rev, speed, speed_source,
                               edges)  # fmt: skip
    gs = at_operating(gs, speed)
    if tacho is None:  # with a tacho the speed, and so the length needed, follow from it
        for rec in (record, reference):
            if rec is not None:
                _check_long_enough(rec, gs)
    # The provenance is taken now (its speed is the diagnosis's, below) and the samples are
    # handed over to the diagnosis, nothing here keeping them: an order-tracked record is a
    # copy made beside the record as read, which is then freed, and so is the tacho (an
    # hour of a channel is 147 MB). The pops run left to right as the arguments are made.
    provenance = Provenance.of(
        record=record, channel=channel, baseline=reference, baseline_channel=baseline_channel,
        tacho_edges=edges,
        gearset=gs,
        gearset_origin=gs_origin, speed_rpm=speed, speed_source=speed_source,
        tacho=tacho, pulses_per_rev=pulses_per_rev,
    )  # fmt: skip
    fs_hz, baseline_fs = record.fs_hz, None if reference is None else reference.fs_hz
    samples = [record.x, None if reference is None else reference.x, pulses, base_pulses]
    del record, reference, pulses, base_pulses
    try:
        result = run_diagnosis(
            samples.pop(0), fs_hz, gs, baseline=samples.pop(0), baseline_fs=baseline_fs,
            tacho=samples.pop(0), baseline_tacho=samples.pop(0), pulses_per_rev=pulses_per_rev,
            speed_source=speed_source, tacho_threshold=tacho_threshold,
            tacho_hysteresis=tacho_hysteresis,
            overwrite_x=True,  # the records are read for this: no second copy of them
        )  # fmt: skip
    except DiagnosisError as exc:
        raise fail(_naming_files(str(exc), signal, baseline)) from None
    if tacho is not None:
        speed_source = f"mean over tacho channel {tacho}; direction from {speed_source}"
    provenance = replace(provenance, speed_rpm=result.speed_rpm, speed_source=speed_source)
    if report is not None:
        with writing(report):
            try:
                page = write_report(result, report, overwrite=force, provenance=provenance.rows(),
                                    overwrite_hint="--force")  # fmt: skip
            except ReportExistsError as exc:
                raise fail(str(exc)) from None
    if as_json:
        import json

        typer.echo(json.dumps({**result.to_dict(), "provenance": provenance.to_dict()}))
    else:
        out = console()
        for table in _diagnosis_tables(result, provenance):
            out.print(table)
        if report is not None:
            out.print(f"wrote {page}")


#: How far (as a ratio) a tacho's mean speed may lie from the speed given or stated.
TACHO_SPEED_RATIO = 1.25


def _read_baseline(path: Path, own: str | None, record, channel: str | None, fs, text):
    """The baseline: its channel ``own`` (``--baseline-channel``) if given, else the one
    of the record's name (or ``--channel``); a baseline that has none of that name is
    refused, naming ``--baseline-channel``."""
    from epicycle.io.records import SignalInputError, read_signal

    if own is not None:
        return read_signal(path, channel=own, fs=fs, **text)
    name = record.channel if channel is None else channel
    try:
        return read_signal(path, channel=name, fs=fs, **text)
    except SignalInputError as exc:
        if not str(exc).startswith(f"{path}: no "):  # not a missing channel: said as it is
            raise
        whose = "--channel" if channel is not None else "the record's channel"
        raise SignalInputError(
            f"baseline {exc} (read with {whose} {name!r}): name the baseline's own channel "
            "with --baseline-channel"
        ) from None


def _check_tacho_speed(
    path: Path, channel: str, train, fs_hz: float, pulses_per_rev: int, speed_rpm: float,
    speed_source: str, edges: dict[str, float | None],
) -> None:  # fmt: skip
    """Refuse a tacho whose mean speed is far from the speed given or stated: a wrong
    --pulses-per-rev or channel, which would have the record diagnosed at a multiple of its
    speed (only the direction is taken from the speed given), or noise counted as pulses."""
    import numpy as np

    from epicycle.signal.tsa import tacho_pulse_times

    try:
        times = tacho_pulse_times(train, fs_hz, pulses_per_rev=pulses_per_rev, **edges)
    except ValueError:
        return  # the diagnosis names what is wrong with the tacho itself
    tacho_rpm = 60.0 * (times.size - 1) / pulses_per_rev / (times[-1] - times[0])
    ratio = tacho_rpm / abs(speed_rpm)
    low, high = float(np.min(train)), float(np.max(train))
    # more pulses than the speed makes: noise crossing the threshold, which a level and
    # hysteresis set for the tacho's pulses leave out
    noisy = (
        f"; a noisy tacho counts extra pulses: set the edge with --tacho-threshold (its range "
        f"is {low:.4g} to {high:.4g}) and --tacho-hysteresis"
        if ratio > TACHO_SPEED_RATIO
        else ""
    )
    if max(ratio, 1.0 / ratio) > TACHO_SPEED_RATIO:
        raise fail(
            f"{path}: tacho channel {channel!r} at {pulses_per_rev} pulse(s) per revolution "
            f"gives a mean speed of {tacho_rpm:.4g} r/min, but the speed is {abs(speed_rpm):g} "
            f"r/min ({speed_source}); check --pulses-per-rev, the tacho channel and the speed "
            f"(they must agree within a factor {TACHO_SPEED_RATIO:g}){noisy}"
        )


def _check_long_enough(record, gs) -> None:
    """Refuse, before the analysis, a record shorter than the diagnosis accepts
    (:func:`~epicycle.diagnosis.shortest_duration_s`), naming the file, the length needed
    and how to get it."""
    from epicycle.diagnosis import shortest_duration_s
    from epicycle.workflows.demo import diagnosable_duration_s

    need, why = shortest_duration_s(gs)
    if record.duration_s < need:
        speed = gs.spec.operating.input_speed * 60.0 / (2.0 * math.pi)
        raise fail(
            f"{record.path}: the record is {record.duration_s:.3g} s long; diagnosing "
            f"{gs.name} at {speed:g} r/min needs at least {need:.3g} s {why}; take a longer "
            f"record (epicycle simulate and sweep: --duration {diagnosable_duration_s(gs):g})"
        )


def _naming_files(message: str, record: Path, baseline: Path | None) -> str:
    """A diagnosis message with its "record:" or "baseline:" label replaced by the file."""
    for label, path in (("record: ", record), ("baseline: ", baseline)):
        if path is not None and message.startswith(label):
            return f"{path}: {message.removeprefix(label)}"
    return f"{record}: {message}"


@app.command(cls=GearsetCommand)
def demo(
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Directory for records and reports.")
    ] = Path("epicycle-demo"),
    preset: PresetOption = None,
    gearset: GearsetOption = None,
    duration: Annotated[
        float | None, typer.Option(help="Record length (s); default: what the diagnosis needs.")
    ] = None,
    snr: Annotated[float | None, typer.Option("--snr", help="Measurement noise, SNR in dB.")] = 6.0,
    seed: Annotated[int, typer.Option(help="Seed of the measurement noise.", min=0)] = 0,
    force: Annotated[bool, typer.Option("--force", help="Overwrite earlier demo output.")] = False,
) -> None:
    """The paper in one command: simulate, diagnose, report.

    Simulate the healthy set and a missing tooth on each planet group, diagnose each
    record against the healthy one, and write the reports.
    """
    from epicycle.diagnosis import DiagnosisError
    from epicycle.dynamics.errors import SimulationError
    from epicycle.report import ReportExistsError
    from epicycle.workflows.demo import run_demo

    check_positive(duration, "--duration", "seconds")
    gs = resolve_gearset(gearset, preset, needs="dynamics", command="epicycle demo")
    check_output_directory(out, option="--out")
    with writing(out):
        try:
            with progress_bar() as bar:
                task = bar.add_task("demo", total=1.0)
                cases = run_demo(
                    gs, out, duration_s=duration, snr_db=snr, seed=seed, overwrite=force,
                    overwrite_hint="--force",
                    progress=lambda message, done: bar.update(task, completed=done,
                                                              description=message),
                )  # fmt: skip
        except (ReportExistsError, DiagnosisError, SimulationError) as exc:
            raise fail(str(exc)) from None
    from rich.table import Table

    table = Table(title=f"{gs.name}: simulated records diagnosed ({out}/index.html)")
    for col in ("case", "fault", "verdict", "stage", "gear", "conf.", "interval ms", "right"):
        table.add_column(col)
    for case in cases:
        d = case.diagnosis
        table.add_row(
            case.name, case.fault or "none", d.verdict, d.stage or "—", d.member or "—",
            f"{d.confidence:.2f}", case.interval_text,
            _mark(case.correct),
        )  # fmt: skip
    table.caption = "interval: measured (expected from the geometry)"
    out_console = console()
    out_console.width = max(out_console.width, 100)  # the fault specs are long; wrap them less
    out_console.print(table)
