"""The gear set a record is diagnosed with (its provenance, reported by ``epicycle
diagnose``, is :mod:`epicycle.report.provenance`).

The gear set is never a guess: a record that carries its gear set (epicycle's own HDF5
files store the whole description) is diagnosed with it, a ``--preset`` or ``--gearset``
that contradicts it is refused, and a record that carries none needs one of them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from epicycle.cli.common import fail, resolve_gearset

if TYPE_CHECKING:
    from epicycle.gearset import GearSet
    from epicycle.io import Record

__all__ = [
    "RecordedGearSet",
    "check_same_gearset",
    "diagnosis_gearset",
    "diagnosis_speed_rpm",
    "recorded_gearset",
    "recorded_speed_rpm",
]


@dataclass(frozen=True)
class RecordedGearSet:
    """The gear set a record names: its name, where it came from, and the gear set itself
    if the record holds enough to rebuild it (``None`` otherwise)."""

    name: str
    source: str | None
    gearset: GearSet | None


def recorded_gearset(record: Record) -> RecordedGearSet | None:
    """The gear set ``record`` was made with, as its file says; ``None`` if it says none.

    epicycle's HDF5 files hold the whole description
    (:data:`~epicycle.io.hdf5_layout.GEARSET_DESCRIPTION`); older ones only its name and
    source, which rebuild it when the source is a preset.
    """
    from epicycle.gearset import GearSetError, from_dict, list_presets, load_preset
    from epicycle.io import hdf5_layout as layout

    meta = record.metadata
    name = meta.get(layout.GEARSET)
    if not isinstance(name, str):
        return None
    source = meta.get("gearset_source")
    source = source if isinstance(source, str) else None
    description = meta.get(layout.GEARSET_DESCRIPTION)
    try:
        if isinstance(description, dict):
            return RecordedGearSet(name, source, from_dict(description, source))
        if source is not None and source.startswith("preset:"):
            preset = source.removeprefix("preset:")
            if preset in list_presets():
                return RecordedGearSet(name, source, load_preset(preset))
    except GearSetError as exc:
        raise fail(f"{record.path}: the gear set stored in the file is not valid: {exc}") from None
    return RecordedGearSet(name, source, None)


def recorded_speed_rpm(record: Record) -> float | None:
    """The input speed (r/min) the record's file states, if it states one."""
    speed = record.metadata.get("input_speed_rpm")
    valid = isinstance(speed, int | float) and not isinstance(speed, bool) and math.isfinite(speed)
    return float(speed) if valid else None


def diagnosis_speed_rpm(
    record: Record, baseline: Record | None, speed_rpm: float | None
) -> tuple[float, str]:
    """The input speed (r/min) to diagnose ``record`` at, and where it came from.

    ``--speed`` (``speed_rpm``) or the speed the record's file states; where both are there
    they must agree, as must the speed a baseline's file states: a record diagnosed at a
    speed it was not taken at is read against the wrong fault frequencies.
    """
    recorded = recorded_speed_rpm(record)
    if speed_rpm is None:
        if recorded is None:
            raise fail(f"{record.path} does not say the input speed: give --speed RPM")
        speed_rpm, source = recorded, "file attribute input_speed_rpm"
    else:
        source = "--speed"
        if recorded is not None and not _same_speed(recorded, speed_rpm):
            raise fail(
                f"{record.path} was recorded at {recorded:g} r/min (its attribute "
                f"input_speed_rpm), not the {speed_rpm:g} r/min of --speed: leave --speed out "
                "or give the file's"
            )
    base = None if baseline is None else recorded_speed_rpm(baseline)
    if base is not None and not _same_speed(base, speed_rpm):
        raise fail(
            f"baseline {baseline.path} was recorded at {base:g} r/min (its attribute "
            f"input_speed_rpm), the record is diagnosed at {speed_rpm:g} r/min ({source}): "
            "the baseline must be of the same speed"
        )
    return speed_rpm, source


def _same_speed(a_rpm: float, b_rpm: float) -> bool:
    return math.isclose(a_rpm, b_rpm, rel_tol=1e-6)


def _option_text(gearset: Path | None, preset: str | None) -> str:
    return f"--gearset {gearset}" if gearset is not None else f"--preset {preset}"


def diagnosis_gearset(
    record: Record, gearset: Path | None, preset: str | None
) -> tuple[GearSet, str]:
    """The gear set to diagnose ``record`` with, and where it came from.

    The record's own gear set if it carries one; ``--gearset``/``--preset`` must then
    agree with it (same :func:`description_digest`). A record that carries none needs
    one of the options.
    """
    from epicycle.gearset import list_presets
    from epicycle.report.provenance import description_digest

    recorded = recorded_gearset(record)
    given = None if gearset is None and preset is None else resolve_gearset(gearset, preset)
    if recorded is None:
        if given is None:
            raise fail(
                f"{record.path} does not say which gear set it was recorded on: give "
                f"--preset NAME (built in: {', '.join(list_presets())}) or --gearset FILE"
            )
        return given, _option_text(gearset, preset)
    option = _option_text(gearset, preset)
    if recorded.gearset is None:
        if given is None:
            raise fail(
                f"{record.path} was made with the gear set {recorded.name!r} "
                f"({recorded.source}) but does not hold its description: give it with "
                "--gearset FILE or --preset NAME"
            )
        if given.name != recorded.name:
            raise fail(
                f"{record.path} was made with the gear set {recorded.name!r} but {option} "
                f"is {given.name!r}; give the record's gear set"
            )
        return given, f"{option} (the file names {recorded.name!r})"
    if given is None:
        return recorded.gearset, "stored in the file"
    stored, asked = description_digest(recorded.gearset), description_digest(given)
    if stored != asked:
        raise fail(
            f"{record.path} was made with the gear set {recorded.name!r} (sha256 {stored}, "
            f"stored in the file) but {option} is {given.name!r} (sha256 {asked}); leave "
            f"{option.split()[0]} out to diagnose with the file's gear set"
        )
    return recorded.gearset, f"stored in the file (the same as {option})"


def check_same_gearset(baseline: Record, gearset: GearSet) -> None:
    """Refuse a baseline record made with another gear set than the one diagnosed."""
    from epicycle.report.provenance import description_digest

    recorded = recorded_gearset(baseline)
    if recorded is None:
        return
    if recorded.gearset is None:
        same = recorded.name == gearset.name
    else:
        same = description_digest(recorded.gearset) == description_digest(gearset)
    if not same:
        raise fail(
            f"the baseline {baseline.path} was made with the gear set {recorded.name!r}, "
            f"not with {gearset.name!r} (sha256 {description_digest(gearset)}) that the "
            "record is diagnosed with"
        )
