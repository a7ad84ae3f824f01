"""The GRC gearbox (grc750 with the estimated bodies of tests/builders.py) with a spalled
planet bearing, diagnosed at 0 dB: what the diagnosis can and cannot say today.

A 3 mm spall on planet 1's bearing (an NJ 2232 of estimated internal geometry, carrying
381 kN) takes 15-21 kN of the 104 kN its most loaded roller carries. Its comb is in the
envelope (the inner race's 4-5 of 5 harmonics, noise-free) but holds 5-7 % of the
envelope's line power against the 30 % the decision asks: the planet-pass (1.105 Hz) and
mesh-beat lines of the healthy GRC fill the rest (docs/drivetrain.md, section 5). The
diagnosis must then say healthy, or name the bearing right; never another part."""

from __future__ import annotations

import pytest

import epicycle
from epicycle.diagnosis import required_duration_s
from epicycle.gearset.faults import parse_fault

from builders import diagnose_channel, grc750_estimated

#: Above twice the highest mesh harmonic the diagnosis reads (3 x 660 Hz and sidebands).
FS_HZ = 6144.0


@pytest.fixture(scope="module")
def grc():
    return grc750_estimated()


@pytest.mark.slow
@pytest.mark.parametrize("location", ["inner", "outer", "element"])
def test_a_planet_bearing_spall_of_the_grc_is_never_named_as_another_part_at_0_db(grc, location):
    needed_s, _ = required_duration_s(grc)
    fault = parse_fault(f"bearing_{location}:pl_1:width=3mm", grc)
    record = epicycle.simulate(grc, needed_s + 0.05, fs_hz=FS_HZ, faults=[fault])
    diagnosis = diagnose_channel(grc, record, "rot_acc:r", 0.0, seed=1)
    named_right = (diagnosis.stage, diagnosis.member) == ("1", f"pl.{location}")
    assert diagnosis.verdict == "healthy" or named_right
