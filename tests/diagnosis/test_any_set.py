"""Decisions that mean what they say beyond li2017 (issue 15): the peer's simple set.

17/37/91 teeth, 3 planets, m = 5 mm, ring-mesh contact ratio 1.94
(:func:`builders.peer_set`). Its planet p is the only gear with its fault frequency,
so the frequency names it; the impulse pairs can only confirm it.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import epicycle
from epicycle.diagnosis.decision import (
    FREQUENCY_ONLY_SCORE,
    KURTOSIS_SIGNIFICANCE,
    NOT_IMPULSIVE_DAMAGE_SCORE,
    calibrated,
    decide,
)
from epicycle.diagnosis.features import extract_features, shortest_pair_interval_s
from epicycle.signal.impulses import ImpulsePairs

from builders import build, peer_set


@pytest.fixture(scope="module")
def peer_600():
    return build(peer_set(speed_rpm=600.0))


@pytest.fixture(scope="module")
def carrier_record(peer_600):
    """The carrier's rotational acceleration, p_1 missing a tooth, −5 dB: its strongest
    impulse cluster has a neighbour 4.3 ms away (one strike's contact start and the
    ringing after it), which the first pair search took for the second strike."""
    r = epicycle.simulate(peer_600, 4.0, faults=[epicycle.MissingTooth("p_1")])
    r = r.with_noise(-5.0, 3)
    return r.channel("rot_acc:c"), r.fs_hz


@pytest.fixture(scope="module")
def carrier_features(peer_600, carrier_record):
    x, fs = carrier_record
    return extract_features(x - x.mean(), fs, peer_600)


def _member_finding(diagnosis):
    return next(f for f in diagnosis.findings if f.step == "member")


@pytest.mark.xfail(
    strict=True,
    reason="issue #12 item 3: this record's weak second strike (z 4.6 in the whole record's "
    "synchronous average, the strong one 71) reaches 2.3 of the null between the harmonics, "
    "under its 5.5 (the planet is still named)",
)
def test_no_pair_interval_is_shorter_than_a_strike(peer_600, carrier_record):
    x, fs = carrier_record
    d = epicycle.diagnose(x, fs, peer_600)
    candidate = d.features.candidates["p"]
    strike = shortest_pair_interval_s([candidate])
    # the contact lasts 1.94 ring-mesh periods: 13.5 ms + the tolerance at 600 r/min
    assert strike == pytest.approx((1.94 + 0.15) * 6.98e-3, rel=0.01)
    assert d.pairs is not None and strike < d.pairs.interval_s < d.pairs.period_s - strike
    assert (d.verdict, d.stage, d.member) == ("damaged", "1", "p")
    assert d.confidence >= 0.5


def _with_pairs(features, pairs, note=""):
    return dataclasses.replace(features, pair_searches={"p": (pairs, note)})


def _pairs(features, interval_s):
    period = features.candidates["p"].period_s
    return ImpulsePairs(
        period_s=period, period_std_s=1e-5, interval_s=interval_s, interval_std_s=1e-5,
        first_phase_s=0.01, scatter_s=1e-5, blocks=8, significance=10.0, times_s=(), heights=(),
    )  # fmt: skip


def test_a_lone_planet_is_named_from_its_frequency_whatever_the_pairs_say(
    peer_600, carrier_features
):
    expected = carrier_features.candidates["p"].impulse_interval_s
    none = decide(_with_pairs(carrier_features, None, "no pairs"), peer_600)
    wrong = decide(
        _with_pairs(carrier_features, _pairs(carrier_features, 0.6 * expected)), peer_600
    )
    right = decide(_with_pairs(carrier_features, _pairs(carrier_features, expected)), peer_600)
    assert none.member == wrong.member == right.member == "p"
    assert none.stage == wrong.stage == right.stage == "1"
    # a mismatching interval costs what no interval costs, a matching one confirms: the
    # evidence is the frequency alone for both, the frequency and the interval (raw
    # statistic 1) for the match; each score is the calibrated probability of its evidence
    frequency_only = ("frequency", FREQUENCY_ONLY_SCORE)
    assert _member_finding(none).evidence == _member_finding(wrong).evidence == frequency_only
    assert _member_finding(none).score == calibrated("member", *frequency_only)
    assert wrong.confidence == pytest.approx(none.confidence)
    kind, statistic = _member_finding(right).evidence
    assert (kind, statistic) == ("frequency and interval", pytest.approx(1.0))
    assert _member_finding(right).score == calibrated("member", kind, statistic)
    assert "named from it alone" in _member_finding(wrong).statement
    assert _member_finding(wrong).supports is False and _member_finding(right).supports is True


def test_a_strike_length_expected_interval_is_not_measured(peer_600, carrier_features):
    # a planet whose two contact starts fell within one strike could not be confirmed by
    # pairs at all: a pair found at that interval is not used
    p = carrier_features.candidates["p"]
    short = dataclasses.replace(p, impulse_interval_s=0.5 * p.contact_s)
    features = dataclasses.replace(
        carrier_features, candidates={**carrier_features.candidates, "p": short}
    )
    d = decide(_with_pairs(features, _pairs(features, short.impulse_interval_s)), peer_600)
    finding = _member_finding(d)
    assert d.member == "p" and finding.evidence == ("frequency", FREQUENCY_ONLY_SCORE)
    assert "within one strike" in finding.statement


def _no_comb_counts(features):
    """``features`` with every comb's harmonics taken as absent."""
    return dataclasses.replace(
        features,
        combs={
            m: dataclasses.replace(c, present=np.zeros_like(c.present), fraction=0.0)
            for m, c in features.combs.items()
        },
    )


def _quiet(features):
    """``features`` with every band of its kurtogram half as far above Gaussian noise as
    the damage gate asks."""
    k = features.kurtogram
    quiet = dataclasses.replace(
        k, grid=k.grid * 0.5 * KURTOSIS_SIGNIFICANCE / features.kurtosis_significance
    )
    return dataclasses.replace(features, kurtogram=quiet)


def test_a_comb_counting_as_damage_under_the_gate_is_damage_at_lower_confidence(
    peer_600, carrier_features
):
    # the damaged record's combs, with a kurtogram under the gate: the combs decide, and the
    # gate's disagreement holds the confidence down (never "healthy" at confidence 0): the
    # damage step is scored as its own kind, calibrated apart from the impulsive records'
    features = _quiet(carrier_features)
    assert features.kurtosis_significance < KURTOSIS_SIGNIFICANCE
    d = decide(features, peer_600)
    assert d.verdict == "damaged" and d.member == "p"
    gate = next(f for f in d.findings if f.step == "impulsiveness")
    damage = next(f for f in d.findings if f.step == "damage")
    assert "contradicts the verdict" in gate.statement and gate.supports is False
    assert "gate calls quiet" in damage.statement and damage.supports is True
    assert damage.evidence == ("comb, not impulsive", NOT_IMPULSIVE_DAMAGE_SCORE)
    impulsive = decide(carrier_features, peer_600)
    impulsive_damage = next(f for f in impulsive.findings if f.step == "damage")
    assert d.confidence <= damage.score < impulsive_damage.score
    assert impulsive.confidence > d.confidence


def test_the_gate_says_it_decided_when_no_comb_counts(peer_600, carrier_features):
    features = _no_comb_counts(_quiet(carrier_features))
    d = decide(features, peer_600)
    assert d.verdict == "healthy"
    gate = next(f for f in d.findings if f.step == "impulsiveness")
    damage = next(f for f in d.findings if f.step == "damage")
    assert "gate decides" in gate.statement
    assert "gate decided" in damage.statement and "which agrees" in damage.statement
    assert damage.supports is True
    strongest = max(c.score for c in features.combs.values())
    assert damage.evidence == ("gate", pytest.approx(1.0 - strongest))
    assert d.confidence == pytest.approx(damage.score)
    assert f"confidence {d.confidence:.2f}" in damage.statement


def test_combs_deciding_healthy_say_so(peer_600, carrier_features):
    # the damaged record's kurtogram (past the gate) with no comb counting: the combs decide
    assert carrier_features.kurtosis_significance >= KURTOSIS_SIGNIFICANCE
    features = _no_comb_counts(carrier_features)
    d = decide(features, peer_600)
    assert d.verdict == "healthy"
    damage = next(f for f in d.findings if f.step == "damage")
    assert damage.supports is True
    assert "gate decided" not in damage.statement
    assert damage.statement.startswith("the record is impulsive, but no fault")
    assert d.confidence <= damage.score


@pytest.mark.parametrize(("rpm", "channel"), [(600.0, "rot_acc:s"), (1200.0, "rot_acc:r")])
def test_the_measured_interval_is_the_contact_start_interval(rpm, channel):
    # a strike's echoes a mesh period on once pulled these by +0.61 and −0.27 mesh periods
    peer = build(peer_set(speed_rpm=rpm))
    r = epicycle.simulate(peer, 4.0, faults=[epicycle.MissingTooth("p_1")])
    d = epicycle.diagnose(r.channel(channel), r.fs_hz, peer)
    timing = peer.planet_fault_timing["p"]
    assert d.pairs.interval_s == pytest.approx(
        timing.impulse_interval_s, abs=0.1 * timing.mesh_period_s
    )
    assert (d.member, d.confidence) == ("p", pytest.approx(1.0, abs=0.05))
