"""A self-contained HTML report of a diagnosis, with the same figures as PNG files.

The page has no external resources: the figures are inlined as base64 PNG, the style is
in the page, and the diagnosis itself is embedded as JSON (``<script id="diagnosis">``) so
the page can be read by a person and by a program.
"""

from __future__ import annotations

import base64
import html
import io
import json
from collections.abc import Mapping
from datetime import UTC, datetime
from importlib.resources import files
from pathlib import Path
from string import Template

from epicycle.errors import EpicycleError
from epicycle.io.files import atomic_write
from epicycle.plot import load_pyplot
from epicycle.plot.diagnosis import FIGURES

__all__ = ["ReportExistsError", "report_files", "write_report"]

REPORT_PAGE = "index.html"


class ReportExistsError(EpicycleError, FileExistsError):
    """The report directory already holds report files; nothing was overwritten."""


def report_files() -> list[str]:
    """The names of the files a report writes."""
    return [REPORT_PAGE, *(f"{name}.png" for name in FIGURES)]


def _png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    load_pyplot().close(fig)
    return buffer.getvalue()


def _findings_rows(diagnosis) -> str:
    rows = []
    for f in diagnosis.findings:
        mark, style = {True: ("✔", "yes"), False: ("✘", "no"), None: ("–", "neutral")}[f.supports]
        rows.append(
            f"<tr><td>{html.escape(f.step)}</td><td>{html.escape(f.statement)}</td>"
            f'<td class="{style}">{mark}</td><td>{f.score:.2f}</td></tr>'
        )
    return "\n".join(rows)


def _candidate_rows(diagnosis) -> str:
    rows = []
    for member, comb in diagnosis.features.combs.items():
        c = diagnosis.features.candidates[member]
        interval = (
            "—"
            if c.interval_s is None
            else f"{1e3 * c.impulse_interval_s:.1f} ({1e3 * c.interval_s:.1f})"
        )
        chosen = ' class="chosen"' if member == diagnosis.member else ""
        rows.append(
            f"<tr{chosen}><td>{html.escape(member)}</td><td>{c.kind}</td>"
            f"<td>{', '.join(c.stages)}</td><td>{c.fault_hz:.3f}</td><td>{interval}</td>"
            f"<td>{comb.n_counted} / {comb.n_usable}</td><td>{100 * comb.fraction:.1f} %</td></tr>"
        )
    return "\n".join(rows)


def _summary(diagnosis) -> str:
    return diagnosis.summary[0].upper() + diagnosis.summary[1:] + "."


def _provenance_table(provenance: Mapping[str, str] | None) -> str:
    if not provenance:
        return ""
    rows = "\n".join(
        f"  <tr><th>{html.escape(label)}</th><td>{html.escape(text)}</td></tr>"
        for label, text in provenance.items()
    )
    return f'<h2>Diagnosed from</h2>\n<table id="provenance">\n{rows}\n</table>'


def write_report(
    diagnosis,
    directory: str | Path,
    *,
    overwrite: bool = False,
    provenance: Mapping[str, str] | None = None,
    overwrite_hint: str = "overwrite=True",
) -> Path:
    """Write ``index.html`` and one PNG per figure into ``directory``; return the page's path.

    ``provenance`` (label → text: the file, channel, baseline, gear set, speed and fs and
    where each came from, e.g. :meth:`Provenance.rows
    <epicycle.report.provenance.Provenance.rows>`) is shown as a table and embedded with
    the diagnosis's JSON. Each file is written whole or not at all
    (:func:`~epicycle.io.files.atomic_write`). ``overwrite_hint`` is how the caller's user
    allows overwriting, named in the refusal (a CLI passes ``"--force"``).

    Raises
    ------
    ReportExistsError
        If ``directory`` already holds any of the report's files and ``overwrite`` is false.
    OutputFileError
        If a file cannot be written (no space, a read-only file system, no permission).
    """
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise ReportExistsError(f"{out} exists and is not a directory")
    clashes = [name for name in report_files() if (out / name).exists()]
    if clashes and not overwrite:
        raise ReportExistsError(
            f"{out} already holds a report ({', '.join(clashes)}); choose another directory "
            f"or pass {overwrite_hint} to overwrite it"
        )
    out.mkdir(parents=True, exist_ok=True)
    sections = []
    for name, (caption, draw) in FIGURES.items():
        png = _png(draw(diagnosis))
        with atomic_write(out / f"{name}.png") as partial:
            partial.write_bytes(png)
        data = base64.b64encode(png).decode("ascii")
        sections.append(
            f'<figure id="fig-{name}"><img class="plot" alt="{html.escape(caption)}" '
            f'src="data:image/png;base64,{data}"><figcaption>{html.escape(caption)} '
            f"(<code>{name}.png</code>)</figcaption></figure>"
        )
    from epicycle._version import __version__

    record = diagnosis.features
    page = Template(files("epicycle.report").joinpath("template.html").read_text("utf-8"))
    text = page.substitute(
        title=html.escape(f"epicycle diagnosis — {diagnosis.gearset_name}"),
        summary=html.escape(_summary(diagnosis)),
        verdict=diagnosis.verdict,
        confidence=f"{diagnosis.confidence:.2f}",
        gearset=html.escape(diagnosis.gearset_name),
        speed=f"{diagnosis.speed_rpm:g}",
        fs=f"{record.fs_hz:g}",
        duration=f"{record.duration_s:.3f}",
        baseline="yes" if diagnosis.baseline is not None else "no",
        provenance=_provenance_table(provenance),
        findings=_findings_rows(diagnosis),
        candidates=_candidate_rows(diagnosis),
        figures="\n".join(sections),
        json=json.dumps(
            {**diagnosis.to_dict(), **({"provenance": dict(provenance)} if provenance else {})},
            indent=1,
        ).replace("</", "<\\/"),
        version=__version__,
        created=datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
    )
    page_path = out / REPORT_PAGE
    with atomic_write(page_path) as partial:
        partial.write_text(text, encoding="utf-8")
    return page_path
