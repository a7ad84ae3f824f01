"""What every ``epicycle`` command shares: the app, the gear-set options, the console,
errors, and the checks of output paths.

The command modules import only Typer and the standard library at module level and the
rest of epicycle, and Rich, inside each command, so ``epicycle --help`` loads neither
pint, NumPy, SciPy nor pydantic (tests/cli/test_cli_startup.py), and ``epicycle info``,
which prints plain text tables (:mod:`epicycle.cli.tables`), no Rich. They are written without
``from __future__ import annotations``: Typer reads the annotations of every command on
every run, and annotations kept as strings would be compiled and evaluated each time
(12 ms of each start-up); names imported for type checking only are quoted.

Everything else printed goes through :func:`console`, which prints text as written: a file
name, key, column or value a user wrote is never read as Rich markup or emoji codes
(``"Time [s]"``, ``"[/x]"`` and ``":100:"`` print as they are). Styles are given as
:class:`rich.text.Text` styles, never as markup.
"""

import math
import os
import re
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from typer.core import TyperCommand

from epicycle.cli.startup import release
from epicycle.gearset.defaults import DEFAULT_PRESET

if TYPE_CHECKING:
    from rich.console import Console
    from rich.progress import Progress

    from epicycle.gearset import GearSet
    from epicycle.gearset.requirements import Capability

app = typer.Typer(
    name="epicycle",
    help=(
        "Planetary and compound planetary gear sets, from the description to the diagnosis: "
        "geometry, kinematics and fault timing (info), time-varying mesh stiffness with tooth "
        "damage (stiffness), vibration simulation and natural frequencies (simulate, modes), "
        "diagnosis of simulated or measured records with an HTML report (diagnose), "
        "simulated datasets (sweep) and the paper in one run (demo)."
    ),
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    # click's plain help: flags shown as flags (typer's Rich panels show them as <bool>),
    # and help texts such as "housing_acc[:<angle_deg>[:pass]]" never read as markup
    rich_markup_mode=None,
)


def _print_version(value: bool) -> None:
    if value:
        from epicycle._version import __version__

        typer.echo(f"epicycle {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool,
        typer.Option(
            "--version",
            help="Print the version and exit.",
            callback=_print_version,
            is_eager=True,
        ),
    ] = False,
) -> None:
    """Options that come before the command."""


class EpicycleCommand(TyperCommand):
    """Every ``epicycle`` command: it ends the start-up (:func:`epicycle.cli.startup.release`)
    as it starts, its options parsed, and shows the warnings raised while it runs as one
    line each (``warning: …``), not as Python's source file, line and code."""

    def invoke(self, ctx):
        import warnings

        release()
        with warnings.catch_warnings():
            warnings.showwarning = show_warning
            return super().invoke(ctx)


def show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A warning as the command line shows it: ``warning: <message>`` on stderr."""
    typer.echo(f"warning: {message}", err=True)


class GearsetCommand(EpicycleCommand):
    """A command that takes ``--gearset``/``--preset``: a built-in gear set's name written
    as an argument (``epicycle info li2017``) is refused with the option to write."""

    def parse_args(self, ctx, args: list[str]) -> list[str]:
        ctx.allow_extra_args = True  # the arguments left over are looked at here
        rest = super().parse_args(ctx, args)
        if ctx.args and not ctx.resilient_parsing:
            extra = " ".join(ctx.args)
            hints = [preset_hint(arg) for arg in ctx.args]
            ctx.fail(f"Got unexpected extra argument(s) ({extra}){''.join(hints)}")
        return rest


def preset_hint(name: str) -> str:
    """``"; li2017 is a built-in gear set: use --preset li2017"`` if ``name`` is a preset's
    name, else ``""``: what to add to an error about a file or argument named ``name``."""
    from epicycle.gearset import list_presets

    if name not in list_presets():
        return ""
    return f"; {name} is a built-in gear set: use --preset {name}"


GearsetOption = Annotated[
    Path | None,
    typer.Option("--gearset", "-g", help="Gear-set description (TOML file).", dir_okay=False),
]
PresetOption = Annotated[
    str | None,
    typer.Option("--preset", "-p", help=f"Built-in gear set (default: {DEFAULT_PRESET})."),
]
SpeedOption = Annotated[
    float | None,
    typer.Option("--speed", help="Input speed in r/min (overrides the description)."),
]
LoadOption = Annotated[
    float | None,
    typer.Option("--load", help="Load torque in N·m (overrides the description)."),
]


def console(*, stderr: bool = False) -> "Console":
    """A console that prints strings as written: no markup, no emoji codes, no highlighting."""
    from rich.console import Console

    return Console(stderr=stderr, markup=False, emoji=False, highlight=False)


def progress_bar() -> "Progress":
    """Rich's default progress bar, its task descriptions (which may name gears and
    files) printed as written."""
    from rich.progress import (
        BarColumn,
        Progress,
        TaskProgressColumn,
        TextColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("{task.description}", markup=False), BarColumn(), TaskProgressColumn(),
        TimeRemainingColumn(), console=console(), transient=True,
    )  # fmt: skip


def fail(message: str, code: int = 2) -> typer.Exit:
    """Print ``message`` as one error line on stderr; the exit to raise."""
    from rich.text import Text

    line = Text.assemble(("error:", "bold red"), " ", message)
    console(stderr=True).print(line, soft_wrap=True)
    return typer.Exit(code)


def warn(message: str) -> None:
    """Print ``message`` as one warning line on stderr: the command goes on."""
    from rich.text import Text

    line = Text.assemble(("warning:", "bold yellow"), " ", message)
    console(stderr=True).print(line, soft_wrap=True)


#: The parameters of :func:`epicycle.io.read_signal` whose messages name them as
#: ``fs=``: said on the command line as the options a user types.
_READER_PARAMETERS = re.compile(r"(?<![\w./=-])(channel|fs|delimiter|decimal)=(?![\w=])")


def as_typed(message: str) -> str:
    """A record reader's message with each parameter it names (``fs=``, the Python API's
    word) said as the option typed on the command line (``--fs``).

    >>> as_typed("x.npy: the file holds no sampling frequency: fs= is required")
    'x.npy: the file holds no sampling frequency: --fs is required'
    >>> as_typed("fs=2/x.csv: holds 2 signal columns; choose one with channel= ('a', 'b')")
    "fs=2/x.csv: holds 2 signal columns; choose one with --channel ('a', 'b')"
    """
    return _READER_PARAMETERS.sub(lambda m: f"--{m[1]}", message)


def check_output(
    path: Path, *, overwrite: bool, option: str | None, suffixes: Sequence[str] | None = None
) -> None:
    """Refuse, before any work, a file that cannot be written to ``path`` (given as
    ``option``, named in the message; ``None`` for a positional argument, which the path
    itself names): see :func:`epicycle.io.check_output_path`."""
    from epicycle.io.files import OutputFileError, check_output_path

    try:
        check_output_path(path, overwrite=overwrite, suffixes=suffixes, overwrite_hint="--force")
    except OutputFileError as exc:
        raise fail(str(exc) if option is None else f"{option}: {exc}") from None


def check_output_directory(path: Path, *, option: str) -> None:
    """Refuse, before any work, a directory that cannot be made or written at ``path``.

    A missing directory is fine if its nearest existing parent takes new entries (it is
    created when the work writes). Files already in it are the command's own business.
    """
    if path.exists() and not path.is_dir():
        raise fail(f"{option}: {path} exists and is not a directory")
    existing = path
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise fail(f"{option}: cannot write {path}: {existing} is not a directory")
    _probe(existing, option, path)


def _probe(directory: Path, option: str, target: Path) -> None:
    """Create and remove a file in ``directory``: the one test of writability that also
    holds for root, read-only mounts and network file systems."""
    import tempfile

    try:
        handle, name = tempfile.mkstemp(dir=directory, prefix=".epicycle-probe-")
    except OSError as exc:
        raise fail(
            f"{option}: cannot write {target}: {directory} takes no new files "
            f"({exc.strerror or exc})"
        ) from None
    os.close(handle)
    os.unlink(name)


@contextmanager
def writing(target: Path) -> Iterator[None]:
    """Turn a failed write into a one-line error naming ``target`` (a full disk, a file
    system gone read-only, permissions changed since the check)."""
    from epicycle.io.files import OutputFileError

    try:
        yield
    except OutputFileError as exc:  # the writers' own one-line account
        raise fail(str(exc)) from None
    except OSError as exc:
        raise fail(f"cannot write {target}: {exc.strerror or exc}") from None


def resolve_gearset(
    gearset: Path | None,
    preset: str | None,
    speed: float | None = None,
    load: float | None = None,
    *,
    needs: "Capability | None" = None,
    command: str = "",
) -> "GearSet":
    """The gear set named on the command line (default: the default preset), at the
    operating point asked for; refused, with every field it lacks, if its description
    does not give what ``needs`` needs (:mod:`epicycle.gearset.requirements`) for
    ``command`` (``"epicycle simulate"``)."""
    from epicycle.gearset import GearSetError, load_preset
    from epicycle.gearset import load as load_file

    if gearset is not None and preset is not None:
        raise fail("give either --gearset FILE or --preset NAME, not both")
    check_operating(speed, load)
    if gearset is not None and not gearset.exists() and preset_hint(str(gearset)):
        raise fail(f"--gearset {gearset}: no such file{preset_hint(str(gearset))}")
    try:
        gs = load_file(gearset) if gearset is not None else load_preset(preset or DEFAULT_PRESET)
        if needs is not None:
            gs.require(needs, purpose=command or None)
    except GearSetError as exc:
        raise fail(str(exc)) from None
    return at_operating(gs, speed, load)


def check_positive(value: float | None, option: str, unit: str) -> None:
    """Refuse a ``value`` of ``option`` that is not a positive finite number of ``unit``."""
    if value is not None and not (math.isfinite(value) and value > 0):
        raise fail(f"{option} must be a positive number of {unit}, got {value}")


def check_operating(speed: float | None, load: float | None = None) -> None:
    """Refuse a ``--speed`` or ``--load`` no gear set can run at."""
    if speed is not None and (not math.isfinite(speed) or speed == 0):
        raise fail(f"--speed must be a non-zero number of r/min, got {speed}")
    if load is not None and (not math.isfinite(load) or load < 0):
        raise fail(f"--load must be a torque of 0 N·m or more, got {load}")


def at_operating(gs: "GearSet", speed: float | None, load: float | None = None) -> "GearSet":
    """``gs`` at the input speed (r/min) and load (N·m) given, each if not ``None``."""
    from epicycle.gearset import GearSetError

    check_operating(speed, load)
    if speed is None and load is None:
        return gs
    try:
        return gs.with_operating(input_speed_rpm=speed, load_torque_nm=load)
    except GearSetError as exc:
        raise fail(str(exc)) from None


def parse_faults(gs: "GearSet", specs: list[str] | None):
    from epicycle.gearset.faults import FaultSpecError, parse_fault

    try:
        return [parse_fault(spec, gs) for spec in specs or []]
    except FaultSpecError as exc:
        raise fail(str(exc)) from None
