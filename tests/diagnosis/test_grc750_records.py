"""Simulated records of the grc750 drivetrain (the NREL GRC gearbox: a planetary stage, then
two parallel stages) diagnosed at 0 dB: a damaged gear of each parallel stage and a damaged
planet, each named with its stage, the healthy gearbox healthy (issue 13, "What it must
show"); and why its fault lines can be told apart at all (docs/drivetrain.md, section 5).

The bodies the sources do not give are the estimates of ``builders.grc750_estimated``. The
records are as long as :func:`epicycle.diagnosis.required_duration_s` asks (87 s: the sun's
fault frequency and the planet bearing's 2 × BSF lie 0.023 Hz apart), one simulation per
record for the session.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest

import epicycle
from epicycle.diagnosis import DiagnosisError, diagnose, required_duration_s, shortest_duration_s
from epicycle.diagnosis.candidates import candidates, healthy_envelope_lines_hz
from epicycle.diagnosis.features import COMB_HARMONICS, comb_search_hz
from epicycle.gearset.faults import parse_fault

from builders import diagnose_channel, grc750_estimated, struck_record

#: White noise as strong as the whole noise-free signal.
SNR_DB = 0.0
#: Above twice the highest line the diagnosis reads (3 × the 660 Hz mesh with its sidebands).
FS_HZ = 6400.0
#: The ring's rotational acceleration, beside the planets and the sun shaft's wheel g1, and
#: the housing accelerometer, which carries the support forces of every shaft (the
#: high-speed pinion's among them).
RING, HOUSING = "rot_acc:r", "housing_acc"


@cache
def _gearset():
    return grc750_estimated()


@cache
def _record(spec: str | None):
    gearset = _gearset()
    needed_s, _ = required_duration_s(gearset)
    faults = [parse_fault(spec, gearset)] if spec else []
    # a margin of a few samples: the record's length is a whole number of samples
    return epicycle.simulate(gearset, needed_s + 0.05, faults=faults, fs_hz=FS_HZ)


def test_the_high_speed_pinions_first_two_fault_harmonics_are_beats_of_the_parallel_meshes():
    """f_hss = 4 f_ims (88/22) and the meshes are 23 f_ims and 88 f_ims, so 4 f_m2 − f_m3 =
    4 f_ims and 8 f_m2 − 2 f_m3 = 8 f_ims are the pinion's first two fault harmonics exactly:
    a healthy gearbox's envelope has them at any record length. Its 3rd to 5th harmonics
    are clear of every healthy line in the record the kinematics ask for."""
    gearset = _gearset()
    g4 = next(c for c in candidates(gearset) if c.member == "g4")
    kin = gearset.kinematics
    f_ims = abs(kin.members["g2"].speed_hz)
    f_m2 = kin.parallel_stages["2"].mesh_frequency_hz
    f_m3 = kin.parallel_stages["3"].mesh_frequency_hz
    assert 4 * f_m2 - f_m3 == pytest.approx(g4.fault_hz, rel=1e-12)
    assert g4.fault_hz == pytest.approx(4 * f_ims, rel=1e-12)
    top = (COMB_HARMONICS + 1) * max(c.fault_hz for c in candidates(gearset))
    healthy = np.asarray(healthy_envelope_lines_hz(gearset, top))
    for length_s in (required_duration_s(gearset)[0], 1e4):
        _, ambiguous = comb_search_hz(g4.fault_hz, healthy, 1.0 / length_s)
        assert ambiguous.tolist() == [True, True, False, False, False]


def test_a_fixed_axis_gears_own_shaft_orders_are_not_taken_for_another_sources_lines():
    """g1 turns with the sun shaft, and its fault frequency is that shaft's rate: the
    shaft's 1×–3× orders are g1's own first three harmonics, not lines of something else."""
    gearset = _gearset()
    g1 = next(c for c in candidates(gearset) if c.member == "g1")
    others = epicycle.diagnosis.shaft_order_lines_hz(gearset, 10.0, besides=g1.shaft)
    every = epicycle.diagnosis.shaft_order_lines_hz(gearset, 10.0)
    own = [k * g1.fault_hz for k in (1, 2, 3)]
    assert all(np.min(np.abs(np.asarray(every) - f)) < 1e-9 for f in own)
    assert all(np.min(np.abs(np.asarray(others) - f)) > 0.1 for f in own)


def test_the_record_asked_for_is_what_separates_the_closest_fault_frequencies():
    need, why = required_duration_s(_gearset())
    sun = next(c for c in candidates(_gearset()) if c.member == "s")
    element = next(c for c in candidates(_gearset()) if c.member == "pl.element")
    # (the fault frequencies are compared rounded to 1e-9 Hz)
    assert need == pytest.approx(2.0 / abs(element.fault_hz - sun.fault_hz), rel=1e-6)
    assert "5.209 Hz and 5.232 Hz" in why


#: A short record of grc750 made by hand (builders.struck_record).
SHORT_FS_HZ, SHORT_S = 6400.0, 25.0


def _struck_record(member: str, duration_s: float) -> np.ndarray:
    return struck_record(_gearset(), member, duration_s, SHORT_FS_HZ)


def test_a_record_too_short_to_part_the_sun_from_the_planet_bearing_is_still_diagnosed():
    """The sun and the planet bearing's element (stage 1 both) need 87 s; what else the
    diagnosis needs (the high-speed pinion's comb clear of the healthy lines) is shorter."""
    gearset = _gearset()
    accepted, why = shortest_duration_s(gearset)
    assert accepted < SHORT_S < required_duration_s(gearset)[0]
    assert "g4" in why


def test_a_comb_at_two_unresolved_fault_frequencies_names_both_and_the_length_that_parts_them():
    diagnosis = diagnose(_struck_record("s", SHORT_S), SHORT_FS_HZ, _gearset())
    assert (diagnosis.verdict, diagnosis.stage, diagnosis.member) == ("damaged", "1", None)
    member = next(f for f in diagnosis.findings if f.step == "member")
    assert "s (5.209 Hz) or pl.element (5.232 Hz)" in member.statement
    assert "not told apart by a 25 s record; 87.4 s would" in member.statement
    assert member.supports is False


def test_a_comb_elsewhere_in_the_short_record_is_named_as_usual():
    diagnosis = diagnose(_struck_record("g4", SHORT_S), SHORT_FS_HZ, _gearset())
    assert (diagnosis.verdict, diagnosis.stage, diagnosis.member) == ("damaged", "3", "g4")


def test_a_record_shorter_than_the_other_signatures_need_is_refused():
    need, _ = shortest_duration_s(_gearset())
    with pytest.raises(DiagnosisError, match="g4's fault frequency"):
        diagnose(_struck_record("g4", 0.9 * need), SHORT_FS_HZ, _gearset())


@pytest.mark.slow
@pytest.mark.parametrize(
    ("spec", "channel", "stage", "member"),
    [
        ("missing_tooth:g1", RING, "2", "g1"),  # the intermediate stage's wheel (sun shaft)
        ("missing_tooth:g4", HOUSING, "3", "g4"),  # the high-speed stage's pinion
        ("missing_tooth:p_1", RING, "1", "p"),  # a planet
    ],
)
def test_a_damaged_grc750_gear_is_named_with_its_stage_at_0_db(spec, channel, stage, member):
    diagnosis = diagnose_channel(_gearset(), _record(spec), channel, SNR_DB, seed=1)
    assert diagnosis.verdict == "damaged"
    assert (diagnosis.stage, diagnosis.member) == (stage, member)


@pytest.mark.slow
@pytest.mark.parametrize("channel", [RING, HOUSING])
def test_the_healthy_grc750_is_healthy_at_0_db(channel):
    diagnosis = diagnose_channel(_gearset(), _record(None), channel, SNR_DB, seed=1)
    assert diagnosis.verdict == "healthy"
