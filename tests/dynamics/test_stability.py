"""Parametric instability of the mesh stiffness: found from the model (Floquet multipliers)
and, when a run meets it, reported as what it is rather than as a blown-up record."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from epicycle.dynamics import GearSetModel, simulate, simulate_to_file
from epicycle.dynamics.errors import SimulationError
from epicycle.dynamics.stability import floquet_multipliers
from epicycle.gearset.faults import parse_fault

from builders import build, grc750_estimated, rig_drivetrain

#: The heavy pair's torsional mode (1196 Hz) sits at half its mesh frequency, 19 teeth of
#: the motor pinion at this speed: the principal parametric resonance.
UNSTABLE_RPM = 7555.0
FS_HZ = 6400.0


def heavy_pair_rig(speed_rpm: float):
    """The test rig with a heavy motor pinion and wheel (50 kg; 0.02 and 0.2 kg·m²), whose
    pair mode (1196 Hz, 98 % of its strain energy in the mesh) is slow enough for a 5120 Hz
    record to resolve twice it."""
    description = rig_drivetrain(speed_rpm=speed_rpm)
    description["members"]["m1"].update(mass=50.0, inertia=2e-2)
    description["members"]["w1"].update(mass=50.0, inertia=2e-1)
    return build(description)


def _pair_multipliers(speed_rpm: float):
    gearset = heavy_pair_rig(speed_rpm)
    period = 1.0 / gearset.kinematics.all_stages["0"].mesh_frequency_hz
    model = GearSetModel(gearset)
    return floquet_multipliers(model, period, steps=100, varying=["m1-w1_1"]), period


def test_a_mesh_varying_at_twice_a_natural_frequency_has_a_floquet_multiplier_above_one():
    mu, _ = _pair_multipliers(UNSTABLE_RPM)
    assert abs(mu[0]) > 1.1  # it grows by > 10 % every mesh period
    # principal resonance: the growing solution turns by half a cycle every mesh period
    assert mu[0].real < 0 and abs(mu[0].imag) < 1e-6 * abs(mu[0])
    for speed_rpm in (6000.0, 9000.0):  # either side of the tongue: nothing grows
        mu, _ = _pair_multipliers(speed_rpm)
        assert abs(mu[0]) < 1.0 + 1e-6


def _growth_rate(message: str) -> float:
    return 1.0 / float(re.search(r"×e every ([0-9.e+-]+) s", message).group(1))


def _frequency(message: str) -> float:
    return float(re.search(r"at about ([0-9.]+) Hz", message).group(1))


def test_a_parametrically_unstable_run_stops_naming_the_mesh_the_speed_and_the_cause():
    gearset = heavy_pair_rig(UNSTABLE_RPM)
    with pytest.raises(SimulationError) as caught:
        simulate(gearset, 0.1, fs_hz=FS_HZ)
    message = str(caught.value)
    assert "parametrically unstable" in message and "lose contact" in message
    assert "mesh m1-w1_1" in message and "7555 r/min of motor" in message
    assert "mesh_damping" in message and "Nothing was written" in message
    # the growth is the model's, not the scheme's: the Floquet rate, at any step
    mu, period = _pair_multipliers(UNSTABLE_RPM)
    floquet_rate = math.log(abs(mu[0])) / period
    assert _growth_rate(message) == pytest.approx(floquet_rate, rel=0.1)
    assert _frequency(message) == pytest.approx(0.5 / period, rel=0.01)
    with pytest.raises(SimulationError) as fine:
        simulate(gearset, 0.1, fs_hz=FS_HZ, step_s=1e-6)
    assert _growth_rate(str(fine.value)) == pytest.approx(_growth_rate(message), rel=0.02)


def test_a_streamed_run_reports_the_growth_as_a_run_in_memory_does_and_writes_nothing(tmp_path):
    gearset = heavy_pair_rig(UNSTABLE_RPM)
    with pytest.raises(SimulationError) as in_memory:
        simulate(gearset, 0.1, fs_hz=FS_HZ)
    target = tmp_path / "record.h5"
    # chunks of 10 ms: the growth is judged from the last chunk handed over and the
    # samples of the current one, a shorter history than the run in memory has
    with pytest.raises(SimulationError) as streamed:
        simulate_to_file(target, gearset, 0.1, fs_hz=FS_HZ, chunk_s=0.01)
    message, reference = str(streamed.value), str(in_memory.value)
    assert "parametrically unstable" in message and "mesh m1-w1_1" in message
    assert _growth_rate(message) == pytest.approx(_growth_rate(reference), rel=0.1)
    assert _frequency(message) == pytest.approx(_frequency(reference), rel=0.01)
    assert list(tmp_path.iterdir()) == []


def test_beside_the_unstable_speed_the_run_stays_near_its_static_deflection():
    for speed_rpm in (6000.0, 9000.0):
        response = simulate(heavy_pair_rig(speed_rpm), 0.1, fs_hz=FS_HZ)
        q = response.displacement
        assert np.abs(q - q[0]).max() < 0.1 * np.abs(q[0]).max()


def test_grc750_with_a_missing_tooth_on_g2_at_the_rated_point_is_reported_unstable():
    # The reported defect: at 22.1 r/min, 4242 N·m the healthy gearbox stays bounded and a
    # missing tooth on g2 grew ~3 /s until the run diverged at 2.67 s, or returned a record
    # grown a hundredfold for a shorter one; it now stops once the growth is plain. (That
    # was with 1e9 N/m planet bearings, kept here for a short run: with the 3.7e9 N/m of
    # Palmgren's line contact it grows too, more slowly, ×e every 1.08 s at 372 Hz, and
    # stops at 3.9 s.)
    gearset = grc750_estimated(planet_bearing_stiffness="1e9 N/m")
    fault = parse_fault("missing_tooth:g2", gearset)
    with pytest.raises(SimulationError, match=r"22\.1 r/min of c\).*parametrically unstable"):
        simulate(gearset, 1.5, faults=[fault], fs_hz=FS_HZ)
