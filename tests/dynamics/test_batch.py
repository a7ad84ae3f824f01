"""Cases stepped in lock-step: each case's response is the same bit for bit in any batch
(whatever its width, the case's place and the other cases), and agrees with what
``simulate`` gives it on its own to far below the scheme's error."""

from __future__ import annotations

import numpy as np
import pytest

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.batch import BatchCase, simulate_batch
from epicycle.dynamics.errors import SimulationArgumentError, SimulationError
from epicycle.dynamics.integrate import simulate
from epicycle.dynamics.newmark import lockstep_key
from epicycle.dynamics.stepping import choose_step
from epicycle.gearset.faults import parse_fault

from builders import build, rig_with_motor_bearing, simple_set

RECORD_S = 0.04
SETTLE_S = 0.01
SIGNALS = ("displacement", "velocity", "acceleration", "mesh_force")
#: Largest RMS of a signal's difference from ``simulate``'s, as a fraction of its RMS, in
#: mixed precision: the batch sums its single-precision product in another order, a
#: difference of the size of that product's rounding (simulate's own mixed-precision run
#: differs from its double-precision run by ~1e-5 of the RMS, li2017, missing tooth,
#: 0.2 s), against the scheme's 0.22 %.
MIXED_RMS = 2e-5
#: The same in double precision, where only the order of the sums differs.
DOUBLE_RMS = 1e-10
#: (input speed r/min, load N·m, fault): two share a speed (their healthy meshes share
#: the stiffness lookups), one is damaged by a crack, one by a missing tooth
POINTS = (
    (700.0, 200.0, None),
    (700.0, 80.0, "missing_tooth:p1_1"),
    (520.0, 200.0, "crack:p1_1:depth=2mm"),
    (910.0, 150.0, None),
)


@pytest.fixture(scope="module")
def cases(li2017):
    out = []
    for seed, (speed, load, fault) in enumerate(POINTS):
        gs = li2017.with_operating(input_speed_rpm=speed, load_torque_nm=load)
        faults = [parse_fault(fault, gs)] if fault else []
        out.append(BatchCase(gs, faults, noise_snr_db=20.0, seed=seed,
                             model=GearSetModel(gs, faults)))  # fmt: skip
    return out


@pytest.fixture(scope="module")
def alone(cases):
    """Each case simulated on its own."""
    return [simulate(c.gearset, RECORD_S, faults=c.faults, model=c.model, settle_s=SETTLE_S,
                     noise_snr_db=c.noise_snr_db, seed=c.seed) for c in cases]  # fmt: skip


def _identical(one, other) -> bool:
    return all(np.array_equal(getattr(one, k), getattr(other, k)) for k in SIGNALS)


def _rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def _assert_close(alone, batched, tolerance=MIXED_RMS) -> None:
    """Each signal of ``batched`` is ``alone``'s to ``tolerance`` of its RMS (over the
    record and every coordinate)."""
    for k in SIGNALS:
        expected, got = getattr(alone, k), getattr(batched, k)
        assert got.shape == expected.shape
        assert _rms(got - expected) <= tolerance * _rms(expected), k


@pytest.fixture(scope="module")
def together(cases):
    """The four cases in one batch."""
    return simulate_batch(cases, RECORD_S, settle_s=SETTLE_S)


def test_cases_of_one_gear_set_at_any_speed_load_and_fault_share_a_batch(cases):
    keys = {lockstep_key(c.model, choose_step(c.model, 5120.0)) for c in cases}
    assert len(keys) == 1


def test_a_batch_gives_each_case_its_own_simulation_to_far_below_the_scheme_error(alone, together):
    for one, batched in zip(alone, together, strict=True):
        _assert_close(one, batched)
        assert not _identical(one, batched)  # the batch's own sums, not simulate's
        assert batched.faults == one.faults and batched.time_origin_s == one.time_origin_s
        # the noise of the sensor channels follows the case's own seed (20 dB: a noise of
        # 10 % of the RMS, which another seed would leave in the difference)
        noisy, expected = batched.channel("rot_acc:r"), one.channel("rot_acc:r")
        assert _rms(noisy - expected) <= 1e-4 * _rms(expected)


def test_a_batch_run_again_gives_the_same_bits(cases, together):
    again = simulate_batch(cases, RECORD_S, settle_s=SETTLE_S)
    assert all(_identical(a, b) for a, b in zip(together, again, strict=True))


@pytest.mark.parametrize("members", [(3, 1), (2,), (1, 0, 3, 2)])
def test_a_case_does_not_depend_on_which_cases_share_its_batch(cases, together, members):
    batch = simulate_batch([cases[i] for i in members], RECORD_S, settle_s=SETTLE_S)
    for index, response in zip(members, batch, strict=True):
        assert _identical(together[index], response)


def test_a_batch_of_more_than_one_tile_changes_no_case(cases, together):
    # 17 cases: three tiles of eight cases, the last padded with cases at rest; each case
    # in every lane of a tile
    members = [i % len(cases) for i in range(17)]
    batch = simulate_batch([cases[i] for i in members], RECORD_S, settle_s=SETTLE_S,
                           max_batch=17)  # fmt: skip
    for index, response in zip(members, batch, strict=True):
        assert _identical(together[index], response)


def test_a_batch_longer_than_max_batch_is_stepped_in_parts_with_the_same_results(cases, together):
    batch = simulate_batch(cases, RECORD_S, settle_s=SETTLE_S, max_batch=3)
    assert all(_identical(a, b) for a, b in zip(together, batch, strict=True))


def test_cases_that_cannot_share_a_batch_are_stepped_apart(li2017):
    # another gear set (another operator) and another time origin (another time grid)
    simple = build(simple_set())
    fault = parse_fault("missing_tooth:p1_1", li2017)
    cases = [BatchCase(li2017, [fault]), BatchCase(simple), BatchCase(li2017)]
    batch = simulate_batch(cases, 0.02, settle_s=0.0, time_origin=0.013)
    for case, response in zip(cases, batch, strict=True):
        one = simulate(case.gearset, 0.02, faults=case.faults, settle_s=0.0, time_origin=0.013)
        _assert_close(one, response)
        assert response.dof_labels == GearSetModel(case.gearset).dof_labels
    # records that start at each case's first fault contact start at different instants
    faulted = [BatchCase(li2017, [parse_fault(spec, li2017)])
               for spec in ("missing_tooth:p1_1", "missing_tooth:p2s_1")]  # fmt: skip
    with_origin = simulate_batch(faulted, 0.02, settle_s=0.0, time_origin="fault")
    assert with_origin[0].time_origin_s != with_origin[1].time_origin_s
    for case, response in zip(faulted, with_origin, strict=True):
        one = simulate(li2017, 0.02, faults=case.faults, settle_s=0.0, time_origin="fault")
        _assert_close(one, response)


def test_a_speed_ripple_and_double_precision_are_applied_as_simulate_applies_them(cases):
    settings = {"settle_s": 0.0, "speed_ripple": (0.05, 3.0), "precision": "double"}
    batch = simulate_batch(cases[:2], 0.02, **settings)
    for case, response in zip(cases[:2], batch, strict=True):
        one = simulate(case.gearset, 0.02, faults=case.faults, model=case.model, **settings)
        _assert_close(one, response, DOUBLE_RMS)
        assert response.solver["precision"] == "double"


def test_a_bearing_defect_strikes_a_batched_case_as_it_strikes_it_alone():
    # the defect's force history enters the tiled product's result case by case; the
    # healthy case beside it must not feel it
    rig = build(rig_with_motor_bearing())
    defect = [parse_fault("bearing_outer:mb:width=1mm", rig)]
    batch = simulate_batch([BatchCase(rig, defect), BatchCase(rig)], 0.1, settle_s=0.0)
    for faults, response in zip((defect, []), batch, strict=True):
        _assert_close(simulate(rig, 0.1, faults=faults, settle_s=0.0), response)
    assert not np.allclose(batch[0].acceleration, batch[1].acceleration)


@pytest.mark.parametrize(
    ("arguments", "message"),
    [
        ({"cases": []}, "non-empty list of BatchCase"),
        ({"cases": ["li2017"]}, "is not a BatchCase"),
        ({"method": "BDF"}, "compiled schemes"),
        ({"max_batch": 0}, "max_batch"),
        ({"duration_s": -1.0}, "duration_s"),
    ],
)
def test_bad_arguments_are_refused_before_any_work(li2017, arguments, message):
    given = {"cases": [BatchCase(li2017)], "duration_s": 0.01} | arguments
    with pytest.raises(SimulationArgumentError, match=message):
        simulate_batch(given.pop("cases"), given.pop("duration_s"), **given)


def test_cases_whose_results_outgrow_the_memory_are_refused_before_any_work(li2017, monkeypatch):
    import epicycle.dynamics.batch as batch

    cases = [BatchCase(li2017), BatchCase(li2017)]
    one_case = 8 * 5120 * (3 * 39 + 15)  # a second of the four outputs, 39 DOF, 15 meshes
    monkeypatch.setattr(batch, "machine_memory_bytes", lambda: int(1.5 * one_case))
    with pytest.raises(SimulationError, match="the 2 cases need"):
        simulate_batch(cases, 1.0, settle_s=0.0)
