"""The compiled run: divergence is caught, the step's told from the model's
(tests/dynamics/test_stability.py)."""

from __future__ import annotations

import pytest

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationError
from epicycle.dynamics.integrate import simulate


@pytest.fixture(scope="module")
def model(li2017):
    return GearSetModel(li2017)


def test_a_diverging_run_stops_with_an_error(li2017, model, monkeypatch):
    # Force a step twice the stability limit past the guard: the kernel notices the growth,
    # stops and says when, instead of returning NaN.
    import epicycle.dynamics.integrate as integrate
    from epicycle.dynamics import stepping

    honest = stepping.choose_step(model, 5120.0)
    unstable = stepping.StepChoice(2.5 * honest.stability_limit_s, 1, 0.0, 0.0)
    monkeypatch.setattr(integrate, "choose_step", lambda *args, **kwargs: unstable)
    with pytest.raises(SimulationError, match=r"diverged at t = ") as caught:
        simulate(li2017, 0.05, model=model, fs_hz=1.0 / unstable.step_s)
    # the scheme's own growth (many times a step) is not taken for the model's
    assert "Check the supports and the step" in str(caught.value)
    assert "parametrically" not in str(caught.value)
