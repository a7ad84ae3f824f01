"""The calibration table of the confidence (``diagnosis/confidence_table.py``) is what
``benchmarks/fit_confidence.py`` says it is: per step and kind of evidence, blocks of the
raw statistic whose probability rises with it, each the posterior mean (right + 1) /
(drawn + 2) of its draws."""

from __future__ import annotations

import math

import pytest

from epicycle.diagnosis.confidence_table import CONFIDENCE_TABLE
from epicycle.diagnosis.decision import calibrated

KINDS = {
    "healthy": {"gate", "combs", "combs, strongly impulsive"},
    "damage": {"comb", "comb, not impulsive"},
    "stage": {"sidebands back it", "no sidebands", "sidebands against"},
    "member": {"frequency", "frequency and interval", "interval", "open", "sidebands"},
}


@pytest.mark.parametrize("key", sorted(CONFIDENCE_TABLE))
def test_each_block_is_the_posterior_mean_of_its_draws_and_rises_with_the_statistic(key):
    step, kind = key
    assert kind in KINDS[step]
    blocks = CONFIDENCE_TABLE[key]
    lowers, uppers = [b[0] for b in blocks], [b[1] for b in blocks]
    probabilities = [b[2] for b in blocks]
    assert lowers[1:] == uppers[:-1] and math.isinf(uppers[-1])  # contiguous
    assert uppers == sorted(set(uppers)) and probabilities == sorted(set(probabilities))
    for *_, probability, right, drawn in blocks:
        assert 0 <= right <= drawn and drawn > 0
        assert probability == pytest.approx((right + 1) / (drawn + 2), abs=5e-5)


@pytest.mark.parametrize("key", sorted(CONFIDENCE_TABLE))
def test_a_statistic_gets_the_probability_of_its_block_and_no_more_below_the_draws(key):
    blocks = CONFIDENCE_TABLE[key]
    for lower, upper, probability, *_ in blocks:
        assert calibrated(*key, lower) == probability
        assert calibrated(*key, min(upper, lower + 1.0) - 1e-6) == probability
    lowest, _, first, *_ = blocks[0]
    if lowest > 0:
        below = lowest - 1e-3
        assert calibrated(*key, below) == min(below, first)
