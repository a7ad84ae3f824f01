"""The demo: the paper in one run, into a directory it never overwrites unasked."""

from __future__ import annotations

import pytest

from epicycle.report import ReportExistsError
from epicycle.workflows import demo


def test_earlier_demo_output_is_refused_before_any_simulation_naming_the_callers_remedy(
    li2017, tmp_path, monkeypatch
):
    mine = tmp_path / "healthy.h5"
    mine.write_bytes(b"an earlier record")
    monkeypatch.setattr("epicycle.dynamics.integrate.simulate", pytest.fail)
    with pytest.raises(ReportExistsError, match=r"healthy\.h5, …\); .*pass overwrite=True"):
        demo.run_demo(li2017, tmp_path)
    with pytest.raises(ReportExistsError, match="pass --force to overwrite it"):
        demo.run_demo(li2017, tmp_path, overwrite_hint="--force")
    assert mine.read_bytes() == b"an earlier record"
