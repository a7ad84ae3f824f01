"""The paper in one run: simulate a gear set healthy and with each planet group damaged,
diagnose every record against the healthy one, and write the reports.

For li2017 these are Li et al. 2017's four cases (healthy; a missing tooth on a p1, a p2s
and a p2r planet) at the preset's operating point, 700 r/min and 200 N·m, sampled at
5120 Hz.
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from epicycle.diagnosis import (
    Diagnosis,
    DiagnosisError,
    diagnose,
    required_duration_s,
    shortest_duration_s,
)
from epicycle.dynamics.sensors import default_channel
from epicycle.io.files import atomic_write
from epicycle.io.records import Record
from epicycle.report import Provenance, ReportExistsError, report_files, write_report

__all__ = ["DemoCase", "demo_cases", "diagnosable_duration_s", "run_demo"]

SUMMARY_PAGE = "index.html"
SUMMARY_JSON = "summary.json"
DURATION_MARGIN = 1.25


@dataclass(frozen=True)
class DemoCase:
    """One simulated case and its diagnosis."""

    name: str
    fault: str | None
    expected_member: str | None
    diagnosis: Diagnosis
    record_path: Path
    report_path: Path
    expected_interval_s: float | None = None

    @property
    def interval_text(self) -> str:
        """Measured impulse interval and the expected one (ms), e.g. "34.6 (34.6)"."""
        pairs = self.diagnosis.pairs
        if pairs is None or self.expected_interval_s is None:
            return "—"
        return f"{1e3 * pairs.interval_s:.1f} ({1e3 * self.expected_interval_s:.1f})"

    @property
    def correct(self) -> bool:
        """The diagnosis names the damaged planet group (or "healthy" for the healthy set)."""
        if self.expected_member is None:
            return self.diagnosis.verdict == "healthy"
        return self.diagnosis.member == self.expected_member


def demo_cases(gearset) -> list[tuple[str, str | None, str | None]]:
    """(name, fault spec, planet group) of each case: healthy, then tooth 1 of planet 1 of
    each planet group missing (the case is named after the group)."""
    cases: list[tuple[str, str | None, str | None]] = [("healthy", None, None)]
    for group in gearset.planet_groups:
        cases.append((group, f"missing_tooth:{group}_1", group))
    return cases


def diagnosable_duration_s(gearset) -> float:
    """A record length the diagnosis accepts with a margin: a quarter more than the shortest
    (:func:`~epicycle.diagnosis.required_duration_s`), rounded up to a whole second
    (li2017 at 700 r/min: 3 s → 4 s). The default length of what ``demo``, ``simulate``
    and ``sweep`` write."""
    need, _ = required_duration_s(gearset)
    return float(math.ceil(DURATION_MARGIN * need))


def _outputs(directory: Path, cases) -> list[Path]:
    paths = [directory / SUMMARY_PAGE, directory / SUMMARY_JSON]
    for name, _, _ in cases:
        paths.append(directory / f"{name}.h5")
        paths.extend(directory / name / f for f in report_files())
    return paths


def run_demo(
    gearset,
    directory: str | Path,
    *,
    duration_s: float | None = None,
    fs_hz: float = 5120.0,
    snr_db: float | None = 6.0,
    seed: int = 0,
    overwrite: bool = False,
    progress: Callable[[str, float], None] | None = None,
    overwrite_hint: str = "overwrite=True",
) -> list[DemoCase]:
    """Simulate, diagnose and report every case of :func:`demo_cases` into ``directory``.

    ``duration_s`` defaults to :func:`diagnosable_duration_s` (li2017: 4 s).
    ``progress(message, fraction_done)`` is called as the work goes. Nothing is
    overwritten unless ``overwrite`` is true (the refusal names ``overwrite_hint``, how the
    caller's user allows it: a CLI passes ``"--force"``); a ``duration_s`` too short to diagnose
    raises :class:`~epicycle.diagnosis.DiagnosisError` before anything is simulated.
    """
    from epicycle.dynamics.integrate import simulate
    from epicycle.gearset.faults import parse_fault

    out = Path(directory)
    cases = demo_cases(gearset)
    clashes = [p for p in _outputs(out, cases) if p.exists()]
    if clashes and not overwrite:
        raise ReportExistsError(
            f"{out} already holds demo output ({clashes[0].name}, …); choose another "
            f"directory or pass {overwrite_hint} to overwrite it"
        )
    need, why = shortest_duration_s(gearset)
    if duration_s is None:
        duration_s = diagnosable_duration_s(gearset)
    elif duration_s < need:
        raise DiagnosisError(
            f"--duration {duration_s:g} s is too short to diagnose: at least {need:.3g} s is "
            f"needed {why}"
        )
    out.mkdir(parents=True, exist_ok=True)
    steps = 2 * len(cases)
    done = 0

    def tell(message: str) -> None:
        if progress is not None:
            progress(message, done / steps)

    channel = default_channel(gearset)
    records: dict[str, Record] = {}
    for index, (name, spec, _) in enumerate(cases):
        tell(f"simulating {name}")
        faults = [parse_fault(spec, gearset)] if spec else []
        response = simulate(
            gearset, duration_s, fs_hz=fs_hz, faults=faults, noise_snr_db=snr_db,
            seed=seed + index,  # each record its own noise, the baseline's included
        )  # fmt: skip
        path = response.save(out / f"{name}.h5", states=False, overwrite=overwrite)
        records[name] = Record(
            x=response.channel(channel), fs_hz=fs_hz, channel=channel, path=path,
            fs_source="the simulation's sampling frequency",
            channel_source="the gear set's default sensor channel",
        )  # fmt: skip
        done += 1
    healthy = records["healthy"]
    results = []
    for name, spec, group in cases:
        tell(f"diagnosing {name}")
        record = records[name]
        baseline = None if spec is None else healthy
        result = diagnose(
            record.x, fs_hz, gearset, baseline=None if baseline is None else baseline.x
        )
        provenance = Provenance.of(
            record=record, channel=None, baseline=baseline, gearset=gearset,
            gearset_origin="the demo's gear set", speed_rpm=result.speed_rpm,
            speed_source="the gear set's operating point",
        )  # fmt: skip
        page = write_report(result, out / name, overwrite=overwrite, provenance=provenance.rows(),
                            overwrite_hint=overwrite_hint)  # fmt: skip
        expected = gearset.planet_fault_timing[group].impulse_interval_s if group else None
        results.append(DemoCase(name, spec, group, result, record.path, page, expected))
        done += 1
    tell("done")
    _write_summary(out, results, gearset, duration_s, snr_db)
    return results


def _write_summary(out: Path, results: list[DemoCase], gearset, duration_s, snr_db) -> None:
    summary = {
        "gearset": gearset.name,
        "duration_s": duration_s,
        "snr_db": snr_db,
        "cases": {
            c.name: {
                "fault": c.fault,
                "expected": c.expected_member,
                "correct": c.correct,
                **c.diagnosis.to_dict(),
            }
            for c in results
        },
    }
    with atomic_write(out / SUMMARY_JSON) as partial:
        partial.write_text(json.dumps(summary, indent=1), encoding="utf-8")
    rows = []
    for c in results:
        d = c.diagnosis
        rows.append(
            f'<tr><td><a href="{c.name}/index.html">{html.escape(c.name)}</a></td>'
            f"<td>{html.escape(c.fault or 'none')}</td><td>{d.verdict}</td>"
            f"<td>{d.stage or '—'}</td><td>{d.member or '—'}</td><td>{d.confidence:.2f}</td>"
            f"<td>{c.interval_text}</td><td>{'✔' if c.correct else '✘'}</td></tr>"
        )
    noise = "no noise" if snr_db is None else f"SNR {snr_db:g} dB"
    title = f"epicycle demo — {html.escape(gearset.name)}"
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:system-ui,sans-serif;margin:2em auto;max-width:900px}}
table{{border-collapse:collapse;width:100%}}td,th{{border:1px solid #ccc;padding:.3em .5em}}
th{{background:#f3f3f3}}</style></head><body>
<h1>{title}</h1>
<p>Simulated {duration_s:g} s records ({noise}), each diagnosed against the healthy one.</p>
<table id="cases"><tr><th>case</th><th>fault</th><th>verdict</th><th>stage</th><th>gear</th>
<th>confidence</th><th>impulse interval, ms (expected)</th><th>right?</th></tr>
{chr(10).join(rows)}
</table></body></html>
"""
    with atomic_write(out / SUMMARY_PAGE) as partial:
        partial.write_text(page, encoding="utf-8")
