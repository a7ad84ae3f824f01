"""The diagnosis names the damaged planet group of li2017 from its simulated vibration.

Li et al. 2017: a missing tooth on a p1 (stage 1), p2s or p2r planet (stage 2), at
700 r/min and 200 N·m, sampled at 5120 Hz; the ring's rotational acceleration (the default
channel). The stage follows from the fault frequency in the envelope (8 Hz for stage 1,
8.667 Hz for stage 2), the planet of stage 2 from the impulse-pair interval (21.3 ms for
p2s, 35.8 ms for p2r).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from epicycle.diagnosis import DiagnosisError, diagnose, required_duration_s

from li2017_cases import CASES, OPERATING_POINTS

STAGE = {"p1": "1", "p2s": "2", "p2r": "2"}
# The SNR is the record's RMS over the noise RMS. Below about -10 dB the envelope combs of
# the weakest case (p2r) sink into the noise; see docs/diagnosis.md for the sweep.
SNR_LIMIT_DB = -10.0


def _diagnose(records, gearsets, point, case, snr_db=None, seed=0, baseline=None):
    response = records[point, case]
    if snr_db is not None:
        response = response.with_noise(snr_db, seed)
    base = None if baseline is None else records[point, baseline].with_noise(snr_db, seed + 1)
    return diagnose(
        response.channel("rot_acc:r"),
        response.fs_hz,
        gearsets[point],
        baseline=None if base is None else base.channel("rot_acc:r"),
    )


@pytest.mark.parametrize("snr_db", [None, 10.0, 0.0, SNR_LIMIT_DB])
@pytest.mark.parametrize("point", list(OPERATING_POINTS))
@pytest.mark.parametrize("case", list(CASES))
def test_the_diagnosis_names_the_damaged_planet_group(records, gearsets, point, case, snr_db):
    result = _diagnose(records, gearsets, point, case, snr_db)
    if case == "healthy":
        assert (result.verdict, result.stage, result.member) == ("healthy", None, None)
    else:
        assert (result.verdict, result.stage, result.member) == ("damaged", STAGE[case], case)
    assert 0.0 <= result.confidence <= 1.0


@pytest.mark.parametrize("case", ["p1", "p2s", "p2r"])
def test_the_measured_impulse_interval_is_the_damaged_tooth_interval(records, gearsets, case):
    # Table 1 (computed from the geometry) gives the pitch-point interval (within 1.5 ms);
    # the impulses are where the tooth would come into contact, impulse_interval_s apart
    # (to a tenth of a mesh period).
    result = _diagnose(records, gearsets, "paper", case, snr_db=0.0)
    timing = gearsets["paper"].planet_fault_timing[case]
    assert result.pairs.interval_s == pytest.approx(timing.interval_s, abs=1.5e-3)
    assert result.pairs.interval_s == pytest.approx(
        timing.impulse_interval_s, abs=0.1 * timing.mesh_period_s
    )
    assert result.pairs.period_s == pytest.approx(timing.period_s, rel=2e-3)
    fault_hz = gearsets["paper"].fault_frequencies_hz[case]
    assert result.envelope_peaks_hz[0] == pytest.approx(fault_hz, abs=0.3)


@pytest.mark.parametrize("case", ["p1", "p2s", "p2r"])
def test_a_weaker_fault_is_missed_rather_than_misplaced(records, gearsets, case):
    # Far below the limit the evidence fades; the diagnosis must then not name a wrong gear.
    result = _diagnose(records, gearsets, "paper", case, snr_db=SNR_LIMIT_DB - 10.0)
    assert result.member in (None, case)


@pytest.mark.parametrize("case", list(CASES))
def test_relative_to_a_healthy_baseline(records, gearsets, case):
    # The paper decides against the healthy machine; a healthy record against another
    # healthy record (other noise) stays healthy.
    result = _diagnose(records, gearsets, "paper", case, snr_db=0.0, baseline="healthy")
    assert result.member == (None if case == "healthy" else case)
    assert result.baseline is not None


def test_the_json_summary_has_the_documented_keys(records, gearsets):
    result = _diagnose(records, gearsets, "paper", "p2r", snr_db=10.0)
    summary = json.loads(json.dumps(result.to_dict()))
    assert {"verdict", "stage", "member", "confidence", "impulse_period_s",
            "impulse_interval_s", "kurtogram", "envelope_peaks_hz"} <= set(summary)  # fmt: skip
    assert set(summary["kurtogram"]) >= {"level", "fc_hz", "bw_hz", "kmax"}
    assert (summary["verdict"], summary["stage"], summary["member"]) == ("damaged", "2", "p2r")


def test_each_step_of_the_reasoning_is_kept_as_evidence(records, gearsets):
    result = _diagnose(records, gearsets, "paper", "p2s", snr_db=0.0)
    steps = [f.step for f in result.findings]
    # at 0 dB the ring's mesh lines sit under the noise: said first, a caveat the comb's
    # verdict stands against
    assert steps == ["mesh lines", "separation", "band", "damage", "stage", "sidebands", "member"]
    assert result.findings[0].supports is None
    assert "linear predictor" in result.findings[1].statement
    assert "21.3 ms" in result.findings[-1].statement


@pytest.mark.parametrize(
    ("signal", "fs", "says"),
    [
        (np.zeros(30000), 5120.0, "constant"),
        (np.r_[np.ones(5), np.nan, np.ones(30000)], 5120.0, "1 of 30006 samples are NaN"),
        (np.random.default_rng(0).normal(size=5120), 5120.0, "at least 3 s is needed to tell"),
        (np.random.default_rng(0).normal(size=4000), 1000.0, "below twice the highest mesh"),
        (np.random.default_rng(0).normal(size=(2, 30000)), 5120.0, "1-D"),
    ],
)
def test_records_that_cannot_be_diagnosed_say_why(li2017, signal, fs, says):
    with pytest.raises(DiagnosisError, match=says):
        diagnose(signal, fs, li2017)


@pytest.mark.parametrize("case", ["p1", "p2r"])
def test_a_record_of_just_the_required_length_keeps_the_stages_apart(records, gearsets, case):
    # 3 s puts li2017's 8 Hz and 8.667 Hz two frequency bins apart: still two stages.
    gs = gearsets["paper"]
    need, _ = required_duration_s(gs)
    response = records["paper", case]
    x = response.channel("rot_acc:r")[: round(need * response.fs_hz) + 1]
    result = diagnose(x, response.fs_hz, gs)
    assert (result.stage, result.member) == (STAGE[case], case)
    other_stage = {"p1": "p2", "p2r": "p1"}[case]
    assert other_stage not in result.findings[2].statement


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("case", ["p2s", "p2r"])
def test_near_the_limit_an_unmatched_interval_leaves_the_planet_open(records, gearsets, case, seed):
    # 3 s at -13 dB: the impulse pairs are barely there; a planet group is named only if
    # its damaged-tooth interval matches what was measured.
    gs = gearsets["paper"]
    response = records["paper", case].with_noise(-13.0, seed)
    x = response.channel("rot_acc:r")[: 3 * 5120 + 1]
    result = diagnose(x, response.fs_hz, gs)
    assert result.member in (None, case)
    assert result.stage in (None, STAGE[case])


@pytest.mark.parametrize("channel", ["housing_acc", "housing_acc:90:pass", "rot_acc:c"])
@pytest.mark.parametrize("case", list(CASES))
def test_other_sensors_give_the_same_diagnosis(records, gearsets, channel, case):
    # a housing accelerometer (bearing path, with and without the planet-pass path) and
    # the carrier's rotation, at 0 dB SNR
    import warnings

    response = records["paper", case].with_noise(0.0, 4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the planet-pass path's aliasing warning
        x = response.channel(channel)
    result = diagnose(x, response.fs_hz, gearsets["paper"])
    expected = ("healthy", None, None) if case == "healthy" else ("damaged", STAGE[case], case)
    assert (result.verdict, result.stage, result.member) == expected


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"nlevel": 0}, "nlevel must be a whole number"),
        ({"nlevel": 2.5}, "nlevel must be a whole number"),
        ({"tacho": np.zeros(30000), "pulses_per_rev": 0}, "pulses_per_rev must be a positive"),
        ({"baseline": np.zeros(10)}, "baseline: a signal needs at least 16 samples"),
    ],
)
def test_bad_options_are_refused_with_the_reason(li2017, kwargs, says):
    x = np.random.default_rng(0).normal(size=30000)
    with pytest.raises(DiagnosisError, match=says):
        diagnose(x, 5120.0, li2017, **kwargs)


def test_a_record_of_exactly_the_required_length_is_diagnosed_and_one_sample_less_is_not():
    from epicycle.gearset import load_preset

    gs = load_preset("li2017").with_operating(input_speed_rpm=617.0)  # need·fs not whole
    fs = 5120.0
    need, _ = required_duration_s(gs)
    exact = np.random.default_rng(3).standard_normal(round(need * fs))
    assert exact.size / fs < need  # the rounding lost a fraction of a sample
    diagnose(exact, fs, gs)
    with pytest.raises(DiagnosisError, match="at least"):
        diagnose(exact[:-1], fs, gs)


class _FeaturesReachedError(Exception):
    """Raised by the spy in place of extract_features: the test's question is answered."""


def test_a_record_and_tacho_handed_over_are_let_go_once_order_tracked(li2017, monkeypatch):
    # epicycle diagnose hands the samples it read over (it keeps no reference): the record
    # as given and its tacho are not held beside the order-tracked copy the features read
    import weakref

    import epicycle.diagnosis.run as run

    fs = 5120.0
    n = round(1.2 * required_duration_s(li2017)[0] * fs)
    revolutions = np.arange(n) / fs * 700.0 / 60.0
    samples = [np.random.default_rng(0).standard_normal(n), (revolutions % 1.0 < 0.5) * 1.0]
    held = [weakref.ref(a) for a in samples]

    def spy(*args, **kwargs):
        raise _FeaturesReachedError([ref() is not None for ref in held])

    monkeypatch.setattr(run, "extract_features", spy)
    with pytest.raises(_FeaturesReachedError) as reached:
        diagnose(samples.pop(0), fs, li2017, tacho=samples.pop(0), overwrite_x=True)
    assert reached.value.args[0] == [False, False]


def test_the_gear_set_is_taken_as_a_preset_name_or_a_description_path(
    records, gearsets, li2017, tmp_path
):
    # a record of the "faster" point (1050 r/min): the speed given replaces the
    # description's 700 r/min, and the result says which speed it used and whence
    x = records["faster", "p2r"].with_noise(10.0, 0).channel("rot_acc:r")
    expected = diagnose(x, 5120.0, gearsets["faster"])
    assert expected.speed_source == "the description's operating speed"
    description = tmp_path / "mine.toml"
    description.write_text(li2017.text, encoding="utf-8")
    for gearset in ("li2017", description, str(description)):
        result = diagnose(x, 5120.0, gearset, speed_rpm=1050.0)
        assert (result.verdict, result.stage, result.member) == ("damaged", "2", "p2r")
        summary = result.to_dict()
        assert (summary["speed_rpm"], summary["speed_source"]) == (1050.0, "given (speed_rpm=)")
        assert result.confidence == expected.confidence
    # without a speed, the description's, and said so (a 1050 r/min record read at 700)
    slower = diagnose(x, 5120.0, "li2017").to_dict()
    assert (slower["speed_rpm"], slower["speed_source"]) == (700.0, expected.speed_source)


@pytest.mark.parametrize(
    ("gearset", "error", "says"),
    [
        ("li2071", TypeError, r"the name of a built-in preset \(.*li2017.*\) or the path"),
        (42, TypeError, "gearset must be a GearSet .* got 42"),
    ],
)
def test_a_gear_set_that_is_none_of_those_is_refused_saying_what_to_pass(gearset, error, says):
    with pytest.raises(error, match=says):
        diagnose(np.ones(30000), 5120.0, gearset)


@pytest.mark.parametrize("speed", [0.0, float("nan"), "700", True])
def test_a_speed_no_gear_set_runs_at_is_refused(li2017, speed):
    with pytest.raises(DiagnosisError, match="speed_rpm must be a"):
        diagnose(np.random.default_rng(0).normal(size=30000), 5120.0, li2017, speed_rpm=speed)


@pytest.mark.parametrize("description", ["li2017", "simple_planetary.toml"])
def test_a_set_whose_closest_fault_frequencies_span_stages_is_refused_short_of_resolving_them(
    description,
):
    # li2017's 8 Hz (p1, stage 1) and 8.667 Hz (p2s, p2r, stage 2): a record that cannot
    # part them could not name the stage, so the length that resolves them stays the least
    # the diagnosis takes (the simple set's planet periods decide both)
    from pathlib import Path

    from epicycle.diagnosis import shortest_duration_s
    from epicycle.gearset import load, load_preset

    examples = Path(__file__).parents[2] / "examples"
    gs = load(examples / description) if description.endswith(".toml") else load_preset(description)
    assert shortest_duration_s(gs) == required_duration_s(gs)
