"""The record's mesh lines checked against the gear set at the speed stated, before a verdict."""

from __future__ import annotations

import numpy as np
import pytest

import epicycle
from epicycle.diagnosis import DiagnosisError, diagnose
from epicycle.diagnosis.run import (
    MESH_ABSENT_HEALTHY_CONFIDENCE,
    MESH_CHECK_SEGMENT_S,
    MESH_FLOOR_BINS,
    _check_mesh_lines,
    _lattice_locked_words,
    _standing_bins,
)

FS = 5120.0


def _mesh_record(gearset, seconds: float = 4.0, seed: int = 0) -> np.ndarray:
    """Every stage's first four mesh harmonics (from the description) in white noise."""
    t = np.arange(round(seconds * FS)) / FS
    rng = np.random.default_rng(seed)
    x = rng.normal(0.0, 1.0, t.size)
    for sid in gearset.stages:
        mesh = gearset.kinematics.mesh_frequency_hz(sid)
        for k in range(1, 5):
            x += np.cos(2 * np.pi * k * mesh * t + rng.uniform(0, 2 * np.pi)) / k
    return x


@pytest.fixture(scope="module")
def li700():
    return epicycle.load_preset("li2017").with_operating(input_speed_rpm=700.0)


def test_a_wrong_speed_is_refused_with_the_speed_the_mesh_lines_indicate(li700):
    x = _mesh_record(li700)
    for stated in (760.0, 720.0):
        with pytest.raises(
            DiagnosisError, match=r"speed stated \((\d+) r/min\).*at 70\d\.\d r/min"
        ):
            diagnose(x, FS, li700.with_operating(input_speed_rpm=stated))
    # at the speed the lines are at, the record is diagnosed
    assert diagnose(x, FS, li700).verdict == "healthy"


def test_a_record_without_the_gear_sets_mesh_lines_is_not_confidently_healthy(li700):
    noise = np.random.default_rng(1).normal(size=round(4 * FS))
    hum = np.sin(2 * np.pi * 50.0 * np.arange(noise.size) / FS) + 0.01 * noise
    for x in (noise, hum):
        d = diagnose(x, FS, li700)
        lines = next(f for f in d.findings if f.step == "mesh lines")
        assert "does not show this gear set's mesh vibration" in lines.statement
        assert d.verdict == "healthy" and lines.supports is False
        assert d.confidence <= MESH_ABSENT_HEALTHY_CONFIDENCE
    # the gear set's own lines in the same noise: no such finding, and the usual confidence
    d = diagnose(_mesh_record(li700), FS, li700)
    assert all(f.step != "mesh lines" for f in d.findings)
    assert d.confidence > MESH_ABSENT_HEALTHY_CONFIDENCE


def test_frames_locked_a_lattice_step_apart_are_said_to_be_so():
    """grc750's first stage fits its lines as well at a speed one ring sideband (1/99) off:
    constant-speed frames locked onto neighbouring lattices alternate by it, and the note
    of a moving speed says so; a speed wandering smoothly gets no such words."""
    grc = epicycle.load_preset("grc750").with_operating(input_speed_rpm=22.1)
    hz = 22.1 / 60.0
    locked = hz * (1.0 + np.array([0.0104, -0.0099] * 8))
    wander = hz * (1.0 + 0.01 * np.sin(np.linspace(0.0, 6.0, 16)))
    assert "1.01 % apart" in _lattice_locked_words(locked, grc)
    assert _lattice_locked_words(wander, grc) == ""


def test_a_long_record_is_checked_segment_by_segment_with_the_same_verdict_on_its_speed(li700):
    # past MESH_CHECK_SEGMENT_S the spectrum is that of a segment (its memory does not grow
    # with the record), and the lines of the gear set still tell the speed stated wrong
    seconds = 2.2 * MESH_CHECK_SEGMENT_S
    x = _mesh_record(li700, seconds=seconds)
    standing, step = _standing_bins(x, FS, 1000.0)
    assert step == pytest.approx(1.0 / MESH_CHECK_SEGMENT_S)
    assert standing.size < 1000.0 / step + 2 * MESH_FLOOR_BINS + 3
    assert _check_mesh_lines(x, FS, li700, "record", constant=True) is None
    with pytest.raises(DiagnosisError, match=r"speed stated \(760 r/min\).*at 70\d\.\d r/min"):
        _check_mesh_lines(x, FS, li700.with_operating(input_speed_rpm=760.0), "record",
                          constant=True)  # fmt: skip
