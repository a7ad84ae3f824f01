"""The compiled mesh-stiffness lookups: the step average the time-stepping schemes take."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from epicycle.stiffness.kernel import evaluate, evaluate_window

#: One tooth pair of a mesh whose period (1 s) is far longer than the records below: in
#: contact from 0.2 to 0.5 s, its stiffness rising linearly from 1e8 to 3e8 N/m.
LO, HI, K_START, K_END = 0.2, 0.5, 1e8, 3e8
POINTS = 301
EMPTY = np.zeros(0, dtype=np.int64)
PAIR = (
    np.zeros(1), np.ones(1), np.zeros(1, dtype=np.int64), np.array([LO]),
    np.array([(HI - LO) / (POINTS - 1)]), np.array([POINTS]),
    np.linspace(K_START, K_END, POINTS)[None, :], np.zeros(2, dtype=np.int64), EMPTY, EMPTY,
    EMPTY, EMPTY,
)  # fmt: skip


@settings(max_examples=25, deadline=None)
@given(fraction=st.floats(0.0, 1.0, exclude_max=True), step=st.sampled_from([1e-3, 2.17e-3]))
def test_the_step_average_gives_a_contact_its_impulse_and_its_instant_wherever_it_starts(
    fraction, step
):
    # Steps at t_n = (n + fraction)·h: the pair's entry at 0.2 s and exit at 0.5 s fall at
    # any fraction of a step. The schemes take k_g(t_n) for the step around t_n, so the
    # impulse a unit deflection gets is Σ k(t_n)·h and its first moment Σ t_n k(t_n)·h:
    # both are those of the pair's contact exactly (a plain mean over [t − h/2, t + h/2]
    # has the impulse but misses the first moment by up to h²/8 of the jump).
    times = (np.arange(round(0.1 / step), round(0.6 / step)) + fraction) * step
    k = evaluate_window(times, step, *PAIR)[0]
    slope = (K_END - K_START) / (HI - LO)
    impulse = 0.5 * (K_START + K_END) * (HI - LO)
    moment = K_START * (HI**2 - LO**2) / 2 + slope * (
        (HI**3 - LO**3) / 3 - LO * (HI**2 - LO**2) / 2
    )
    assert np.sum(k) * step == pytest.approx(impulse, rel=1e-12)
    assert np.sum(times * k) * step == pytest.approx(moment, rel=1e-12)


def test_inside_the_contact_the_step_average_is_the_stiffness_at_the_instant():
    times = np.linspace(0.21, 0.49, 57)
    assert np.allclose(evaluate_window(times, 1e-3, *PAIR), evaluate(times, *PAIR), rtol=1e-12)
    assert np.all(evaluate_window(np.array([0.1, 0.6]), 1e-3, *PAIR) == 0.0)
