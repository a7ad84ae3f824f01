"""The HTML report: self-contained, every figure present, and clean in a real browser.

The browser check runs Debian's headless Chromium (installed by .ci/run): the page must
render, all its figures must decode, and the console must stay free of errors. A page with
a deliberate script error shows that the check can fail.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from epicycle.diagnosis import diagnose
from epicycle.plot.diagnosis import FIGURES
from epicycle.report import ReportExistsError, report_files, write_report


@pytest.fixture(scope="module")
def diagnosis(records, gearsets):
    response = records["paper", "p2r"].with_noise(0.0, 5)
    return diagnose(response.channel("rot_acc:r"), response.fs_hz, gearsets["paper"])


@pytest.fixture(scope="module")
def report(diagnosis, tmp_path_factory) -> Path:
    return write_report(diagnosis, tmp_path_factory.mktemp("report"))


def _chromium() -> str:
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        if os.environ.get("CI"):
            pytest.fail("CI must have Debian's chromium (installed by .ci/run)")
        pytest.skip("headless Chromium is not installed")
    return found


def _open_in_chromium(page: Path) -> tuple[str, list[str]]:
    """The page's DOM after its scripts ran, and the console messages logged as errors."""
    run = subprocess.run(
        [_chromium(), "--headless=new", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr",
         "--v=0", "--virtual-time-budget=10000", "--dump-dom", page.resolve().as_uri()],
        capture_output=True, text=True, timeout=120, check=True,
    )  # fmt: skip
    errors = [
        line
        for line in run.stderr.splitlines()
        if "CONSOLE" in line and re.search(r"error|uncaught", line, re.IGNORECASE)
    ]
    return run.stdout, errors


def _template_script() -> str:
    """The report page's own load-time script, to run on a page with a broken figure."""
    from importlib.resources import files

    page = files("epicycle.report").joinpath("template.html").read_text("utf-8")
    return re.findall(r"<script>(.*?)</script>", page, re.S)[-1]


def test_the_report_writes_the_page_and_every_figure(report):
    assert sorted(p.name for p in report.parent.iterdir()) == sorted(report_files())
    for name in FIGURES:
        png = (report.parent / f"{name}.png").read_bytes()
        assert png.startswith(b"\x89PNG") and len(png) > 10_000


def test_the_page_is_self_contained_and_carries_the_diagnosis(report, diagnosis):
    text = report.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)=["'](https?:|//|[^d#])""", text)
    assert text.count("data:image/png;base64,") == len(FIGURES)
    embedded = re.search(
        r'<script type="application/json" id="diagnosis">(.*?)</script>', text, re.S
    )
    summary = json.loads(embedded.group(1))
    assert (summary["verdict"], summary["stage"], summary["member"]) == ("damaged", "2", "p2r")
    assert summary == json.loads(json.dumps(diagnosis.to_dict()))


def test_a_report_never_overwrites_without_being_asked(diagnosis, tmp_path):
    mine = tmp_path / "notes.txt"
    mine.write_text("my notes")
    write_report(diagnosis, tmp_path)
    before = (tmp_path / "index.html").read_bytes()
    # the refusal names the remedy of whoever is calling: Python's keyword, a CLI's flag
    with pytest.raises(ReportExistsError, match=r"already holds a report.*pass overwrite=True"):
        write_report(diagnosis, tmp_path)
    with pytest.raises(ReportExistsError, match="pass --force to overwrite it"):
        write_report(diagnosis, tmp_path, overwrite_hint="--force")
    assert (tmp_path / "index.html").read_bytes() == before
    write_report(diagnosis, tmp_path, overwrite=True)
    assert mine.read_text() == "my notes"


def test_the_page_renders_in_chromium_with_every_figure_and_no_console_error(report):
    dom, errors = _open_in_chromium(report)
    assert errors == []
    assert 'data-figures-decoded="true"' in dom
    assert f'data-figures="{len(FIGURES)}"' in dom
    assert "Damaged: p2r (stage 2)." in dom


def test_the_browser_check_sees_a_broken_page(tmp_path):
    broken = tmp_path / "broken.html"
    broken.write_text(
        "<!DOCTYPE html><html><body><img src='data:image/png;base64,AAAA'><script>"
        + _template_script()
        + "</script><script>undefinedFunction();</script></body></html>"
    )
    dom, errors = _open_in_chromium(broken)
    assert errors
    assert 'data-figures-decoded="true"' not in dom


def test_a_screenshot_of_the_page_is_not_blank(report, tmp_path):
    from matplotlib.image import imread

    shot = tmp_path / "shot.png"
    subprocess.run(
        [_chromium(), "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
         "--window-size=1100,1600", f"--screenshot={shot}", report.resolve().as_uri()],
        capture_output=True, timeout=120, check=True,
    )  # fmt: skip
    pixels = imread(shot)
    assert pixels.shape[0] >= 1000
    assert np.std(pixels[..., :3]) > 0.05


def test_a_healthy_report_has_every_figure_too(records, gearsets, tmp_path):
    response = records["paper", "healthy"].with_noise(0.0, 5)
    result = diagnose(response.channel("rot_acc:r"), response.fs_hz, gearsets["paper"])
    page = write_report(result, tmp_path).read_text(encoding="utf-8")
    assert "Healthy." in page
    assert page.count("data:image/png;base64,") == len(FIGURES)


def test_the_provenance_is_shown_escaped_and_embedded(diagnosis, tmp_path):
    provenance = {"record": "run <1>.csv, channel acc [m/s^2]", "gear set": "li2017 (sha256 x)"}
    page = write_report(diagnosis, tmp_path, provenance=provenance).read_text(encoding="utf-8")
    table = re.search(r'<table id="provenance">(.*?)</table>', page, re.S).group(1)
    assert "<th>record</th><td>run &lt;1&gt;.csv, channel acc [m/s^2]</td>" in table
    assert "<th>gear set</th><td>li2017 (sha256 x)</td>" in table
    embedded = re.search(
        r'<script type="application/json" id="diagnosis">(.*?)</script>', page, re.S
    )
    assert json.loads(embedded.group(1))["provenance"] == provenance


def test_without_provenance_there_is_no_table(report):
    assert 'id="provenance"' not in report.read_text(encoding="utf-8")


def test_a_full_disk_leaves_no_report_page_nor_temporary_file(diagnosis, tmp_path, monkeypatch):
    import errno

    from epicycle.io.files import OutputFileError

    def no_space(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", no_space)
    with pytest.raises(OutputFileError, match=r"index\.html: no space left on the device"):
        write_report(diagnosis, tmp_path)
    # the figures written before the page are whole; the page is absent, not truncated
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(f"{n}.png" for n in FIGURES)


def test_the_rate_and_length_analysed_are_labelled_apart_from_the_files(report, diagnosis):
    """An order-tracked record is analysed at another rate and length than its file's (which
    the provenance table gives): the page's own figures say they are what was analysed."""
    page = report.read_text(encoding="utf-8")
    table = re.search(r'<table id="record">(.*?)</table>', page, re.S).group(1)
    features = diagnosis.features
    assert f"<th>analysed at</th><td>{features.fs_hz:g} Hz</td>" in table
    assert f"<th>length analysed</th><td>{features.duration_s:.3f} s</td>" in table
