"""Where each input of a diagnosis came from: the file, channel, baseline, gear set (name
and a hash of its description), speed and fs, and where each came from, with the epicycle
version. ``epicycle diagnose`` prints it, puts it in its JSON and in its HTML report; the
demo's reports carry it too.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from epicycle.units import displayed

if TYPE_CHECKING:
    from epicycle.gearset import GearSet
    from epicycle.io import Record

__all__ = ["DIGEST_HEX_DIGITS", "Provenance", "description_digest"]

DIGEST_HEX_DIGITS = 12
# what a description says of the operating point; reported on its own, so left out of the
# digest: the same gear set at another speed keeps its digest
_OPERATING_POINT = ("input_speed", "load_torque")


def description_digest(gearset: GearSet) -> str:
    """A short fingerprint of the gear set's description: the first 12 hex digits of the
    SHA-256 of its canonical JSON (SI values, sorted keys), without the operating point.

    >>> from epicycle.gearset import load_preset
    >>> li2017 = load_preset("li2017")
    >>> digest = description_digest(li2017)
    >>> len(digest), digest == description_digest(li2017.with_operating(input_speed_rpm=900))
    (12, True)
    """
    data = gearset.spec.model_dump(mode="json")
    for key in _OPERATING_POINT:
        data["operating"].pop(key, None)
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:DIGEST_HEX_DIGITS]


def _as_option(source: str, option: str) -> str:
    """The reader's account of a value, with "given" (an argument) said as its option."""
    return option + source.removeprefix("given") if source.startswith("given") else source


def _record_part(record: Record, channel_source: str) -> dict[str, Any]:
    return {
        # absolute: a report or JSON read later, elsewhere, still names the file
        "file": str(record.path.absolute()),
        "channel": record.channel,
        "channel_source": channel_source,
        "fs_hz": record.fs_hz,
        "fs_source": _as_option(record.fs_source, "--fs"),
        "duration_s": displayed(record.duration_s),
    }


@dataclass(frozen=True)
class Provenance:
    """Where each input of a diagnosis came from.

    :meth:`to_dict` is the ``provenance`` object of ``diagnose --json``; :meth:`rows`
    the same as lines of text, for the console and the HTML report.
    """

    record: dict[str, Any]
    baseline: dict[str, Any] | None
    gearset: dict[str, Any]
    speed_rpm: float
    speed_source: str
    tacho: dict[str, Any] | None
    epicycle_version: str

    @classmethod
    def of(
        cls,
        *,
        record: Record,
        channel: str | None,
        baseline: Record | None,
        gearset: GearSet,
        gearset_origin: str,
        speed_rpm: float,
        speed_source: str,
        tacho: str | None = None,
        pulses_per_rev: int = 1,
        baseline_channel: str | None = None,
        tacho_edges: Mapping[str, float | None] | None = None,
    ) -> Provenance:
        """The provenance of a diagnosis of ``record`` (read with ``--channel channel``,
        ``None`` if the channel was not asked for) against ``baseline`` (read with
        ``--baseline-channel baseline_channel``, or ``None``: the record's channel), the
        tacho's edge (``tacho_edges``: its ``threshold`` and ``hysteresis``, those given
        kept), with
        ``gearset_origin`` and ``speed_source`` saying where the gear set and the speed came
        from."""
        from epicycle._version import __version__

        # the baseline is read with the record's channel when none was asked for
        if baseline_channel is not None:
            baseline_channel = "--baseline-channel"
        else:
            baseline_channel = "--channel" if channel is not None else "the record's channel"
        return cls(
            record=_record_part(record, _as_option(record.channel_source, "--channel")),
            baseline=None if baseline is None else _record_part(baseline, baseline_channel),
            gearset={
                "name": gearset.name,
                "sha256": description_digest(gearset),
                "source": gearset.source,
                "origin": gearset_origin,
            },
            speed_rpm=speed_rpm,
            speed_source=speed_source,
            tacho=None
            if tacho is None
            else {
                "channel": tacho,
                "pulses_per_rev": pulses_per_rev,
                **{k: v for k, v in (tacho_edges or {}).items() if v is not None},
            },
            epicycle_version=__version__,
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "record": self.record,
            "baseline": self.baseline,
            "gearset": self.gearset,
            "speed_rpm": displayed(self.speed_rpm),
            "speed_source": self.speed_source,
            "tacho": self.tacho,
            "epicycle_version": self.epicycle_version,
        }

    def rows(self) -> dict[str, str]:
        """Label → text, e.g. ``"gear set": "li2017 (sha256 …), preset:li2017, stored in
        the file"``."""
        gs = self.gearset
        rows = {
            "record": _record_text(self.record),
            "baseline": "none" if self.baseline is None else _record_text(self.baseline),
            "gear set": f"{gs['name']} (sha256 {gs['sha256']}), from {gs['source']}; "
            f"{gs['origin']}",
            "input speed": f"{self.speed_rpm:g} r/min ({self.speed_source})",
        }
        if self.tacho is not None:
            shown = [f"{key} {self.tacho[key]:g}" for key in ("threshold", "hysteresis")
                     if key in self.tacho]  # fmt: skip
            rows["tacho"] = ", ".join([
                f"channel {self.tacho['channel']}",
                f"{self.tacho['pulses_per_rev']} pulse(s) per revolution", *shown,
            ])  # fmt: skip
        rows["epicycle"] = self.epicycle_version
        return rows


def _record_text(part: dict[str, Any]) -> str:
    return (
        f"{part['file']}, channel {part['channel']} ({part['channel_source']}), "
        f"{part['fs_hz']:.10g} Hz ({part['fs_source']}), {part['duration_s']:.3f} s"
    )
