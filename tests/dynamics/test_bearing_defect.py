"""A localized bearing defect: strikes at its defect frequency with random slip, each the
support an element loses as it crosses the defect (from the bearing's load, the defect's
size and where it is in the load zone) and the impact of the trailing edge as it leaves,
entered as a force on the bearing's body."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from epicycle.dynamics import GearSetModel, SimulationArgumentError, simulate
from epicycle.dynamics.bearing_defect import (
    LOAD_ZONE_EXPONENT,
    bearing_forces,
    load_zone_integral,
    load_zone_weight,
)
from epicycle.gearset.faults import BearingDefect, FaultSpecError, parse_fault

from builders import build, rig_drivetrain, rig_with_motor_bearing


@pytest.fixture(scope="module")
def rig():
    return build(rig_with_motor_bearing())


def _force(gearset, spec):
    return bearing_forces(GearSetModel(gearset, [parse_fault(spec, gearset)]))[0]


def test_strikes_come_at_the_defect_frequency_with_a_slip_of_one_to_two_percent(rig):
    force = _force(rig, "bearing_outer:mb:width=1mm")
    bpfo = rig.kinematics.bearings["mb"].bpfo_hz
    assert force.defect_hz == pytest.approx(bpfo)
    intervals = np.diff(force.strike_times(0.0, 2000.0 / bpfo))
    assert np.mean(intervals) * bpfo == pytest.approx(1.0, abs=3e-3)
    slip = np.std(intervals) * bpfo
    assert slip == pytest.approx(BearingDefect.SLIP, rel=0.1)
    assert 0.01 <= slip <= 0.02
    # seeded by the fault's text: the same run twice gives the same strikes
    assert np.array_equal(force.strike_times(0.0, 1.0), force.strike_times(0.0, 1.0))


def _crossing_impulse(force, cos_psi, radius_m):
    """∫ ΔF dt of one crossing, integrated here from the module's statement of the model:
    the element drops by min(h, u²/2R) and its Hertzian line contact unloads."""
    fault, n = force.fault, force.exponent
    speed = fault.width_m / force.crossing_s

    def lost(x):
        u = min(x, fault.width_m - x)
        drop = min(fault.depth_m, u * u / (2.0 * radius_m))
        left = max(0.0, cos_psi - drop / force.deflection_m)
        return force.peak_element_load_n * (cos_psi**n - left**n)

    return quad(lost, 0.0, fault.width_m, limit=200)[0] / speed


def test_each_strike_delivers_the_support_its_element_loses_whatever_the_step(rig):
    force = _force(rig, "bearing_outer:mb:width=0.5mm")
    layout = rig.bearings["mb"]
    # an outer-race defect of a shaft bearing stands at the centre of the load zone
    one = _crossing_impulse(force, 1.0, layout.element_diameter_m / 2 * (1 + layout.gamma))
    impact, _ = force.exit_impact(1.0)
    times = force.strike_times(-force.crossing_s - 1e-4, 0.05)
    for h in (1e-5, 3.3e-5, 1e-4):
        history = force.history(0.0, h, round(0.05 / h) + 1)
        assert history.sum() * h == pytest.approx(len(times) * (one - impact), rel=0.03)


def _exit_jump(force, cos_psi, radius_m, points=400_001):
    """(Δv, x_e) read off the element's centre path p(x) = min(s(x), δ cos ψ) on a fine
    grid: the largest sudden turn of its radial velocity v dp/dx from down to up."""
    fault = force.fault
    speed = fault.width_m / force.crossing_s
    x = np.linspace(0.0, fault.width_m, points)
    u = np.minimum(x, fault.width_m - x)
    path = np.minimum(
        np.minimum(fault.depth_m, u * u / (2 * radius_m)), force.deflection_m * cos_psi
    )
    slope = np.diff(path) / np.diff(x)
    # across a few grid intervals, so that a kink between two points is seen whole; only a
    # turn to going up (away from the defect) is the edge's doing, a stop going down is not
    turn = np.where(slope[4:] < 0.0, slope[:-4] - slope[4:], 0.0)
    k = int(np.argmax(turn))
    return speed * turn[k], x[k + 2]


@pytest.mark.parametrize(
    ("spec", "case"),
    [
        ("bearing_outer:pb_1:width=2mm", "floats in the spall, meets the edge"),
        ("bearing_outer:mb:width=0.2mm", "touches both edges at the middle"),
        ("bearing_outer:pb_1:width=2mm:depth=1um", "lands on the spall's floor"),
        ("bearing_inner:pb_1:width=1mm", "inner race, smaller radius"),
    ],
)
def test_the_trailing_edge_gives_the_leaving_element_its_momentum(rig, spec, case):
    force = _force(rig, spec)
    bearing = rig.bearings[spec.split(":")[1].split("_")[0]]
    d = bearing.element_diameter_m
    sign = 1 if spec.startswith("bearing_outer") else -1
    radius = d / 2 * (1 + sign * bearing.gamma)
    # a steel element: a 7.94 mm ball 2.05 g, a 6 mm roller as long as it is wide 1.33 g
    mass = 7850 * math.pi * d**3 / (6 if bearing.elements == "balls" else 4)
    assert force.element_mass_kg == pytest.approx(mass)
    assert mass == pytest.approx(2.05e-3 if bearing.elements == "balls" else 1.33e-3, rel=0.01)
    speed = force.fault.width_m / force.crossing_s
    for cos_psi in (1.0, 0.4):
        jump, where = _exit_jump(force, cos_psi, radius)
        impulse, after = force.exit_impact(cos_psi)
        assert impulse == pytest.approx(mass * jump, rel=1e-3), case
        assert after == pytest.approx(where / speed, rel=1e-3), case
    # an element outside the load zone is not pressed: nothing strikes
    assert force.exit_impact(-0.2)[0] == 0.0


def test_the_exit_impact_lands_whole_in_the_step_of_its_instant(rig):
    # an outer-race defect of a shaft bearing stands at the centre of the load zone
    force = _force(rig, "bearing_outer:mb:width=2mm")
    h, steps = 2e-6, 10_000
    # the strikes as the history draws them (from a crossing and a step before its start)
    times = force.strike_times(-force.crossing_s - h, steps * h)
    entry = times[times > 0.0][0]
    impulse, after = force.exit_impact(1.0)
    history = force.history(0.0, h, steps)
    # the same defect with a massless element: the support it loses, and no impact
    massless = dataclasses.replace(force, element_mass_kg=0.0).history(0.0, h, steps)
    impact = history - massless
    step = round((entry + after) / h)
    assert impact[step] * h == pytest.approx(-impulse)
    assert np.count_nonzero(impact[: step + round(1.0 / force.defect_hz / h / 2)]) == 1
    assert impulse > 0.0


def test_the_elements_share_the_load_as_stribeck_found():
    # J by a sum over the rollers' positions, averaged over the cage's angle: F_r = z J Q_max
    z, n = 15, LOAD_ZONE_EXPONENT
    cage = np.linspace(0.0, 2 * np.pi / z, 200, endpoint=False)
    psi = cage[:, None] + 2 * np.pi * np.arange(z) / z
    c = np.cos(psi)
    summed = np.mean(np.sum(np.where(c > 0, np.abs(c) ** (n + 1), 0.0), axis=1)) / z
    assert load_zone_integral() == pytest.approx(summed, rel=2e-3)
    # Q_max = 4.08 F_r / z for rollers, 4.37 F_r / z for balls (Harris & Kotzalas 2007, §7.2)
    assert 1 / load_zone_integral() == pytest.approx(4.08, abs=0.01)
    assert 1 / load_zone_integral(1.5) == pytest.approx(4.37, abs=0.01)


def test_a_defect_takes_the_load_its_element_carries(rig):
    force = _force(rig, "bearing_outer:pb_1:width=2mm")
    layout = rig.bearings["pb"]
    stiffness = rig.planet_groups["p"].spec.bearing.stiffness
    # the bearing's load is its stiffness times its static deflection, shared by the rollers
    radial_load = stiffness * force.deflection_m
    assert force.peak_element_load_n * layout.rolling_elements * load_zone_integral() == (
        pytest.approx(radial_load)
    )
    # a wide, deep spall (the roller drops further than it was compressed) unloads the
    # roller entirely at the centre of the load zone
    assert force.drops_m.max() > force.deflection_m
    assert force.peak_force_n == pytest.approx(force.peak_element_load_n)
    # a shallow one (depth h << deflection δ) takes ΔF ≈ n Q_max h / δ, by Hertz
    shallow = _force(rig, "bearing_outer:pb_1:width=2mm:depth=0.1um")
    assert shallow.peak_force_n == pytest.approx(
        LOAD_ZONE_EXPONENT * force.peak_element_load_n * 1e-7 / force.deflection_m, rel=0.01
    )


def test_balls_share_the_load_by_the_point_contact_exponent(rig):
    balls = _force(rig, "bearing_outer:mb:width=0.2mm:depth=0.1um")
    rollers = _force(rig, "bearing_outer:pb_1:width=0.2mm:depth=0.1um")
    assert (balls.exponent, rollers.exponent) == (1.5, LOAD_ZONE_EXPONENT)
    stiffness = rig.spec.members["m1"].bearing.stiffness
    assert balls.peak_element_load_n * 9 * load_zone_integral(1.5) == pytest.approx(
        stiffness * balls.deflection_m
    )
    # a shallow defect takes n Q_max h / δ: the exponent of the contact, 3/2 for a ball
    assert balls.peak_force_n == pytest.approx(
        1.5 * balls.peak_element_load_n * 1e-7 / balls.deflection_m, rel=0.01
    )


def test_the_strike_follows_the_load(rig):
    heavier = build(rig_drivetrain(load_nm=200.0))
    light = _force(rig, "bearing_inner:pb_1:width=1mm:depth=0.1um")
    heavy = _force(heavier, "bearing_inner:pb_1:width=1mm:depth=0.1um")
    # the model is linear: twice the torque, twice the deflection and the element load; a
    # shallow defect's share of it (h/δ) halves, so it takes the same force
    assert heavy.peak_element_load_n == pytest.approx(2 * light.peak_element_load_n, rel=1e-6)
    assert heavy.peak_force_n == pytest.approx(light.peak_force_n, rel=0.01)
    deep = _force(rig, "bearing_inner:pb_1:width=1mm")
    deep_heavy = _force(heavier, "bearing_inner:pb_1:width=1mm")
    assert deep_heavy.peak_force_n > 1.5 * deep.peak_force_n


def test_the_load_zone_weights_the_strikes_by_where_the_defect_is(rig):
    assert load_zone_weight(0.0) == pytest.approx(1.0)
    assert load_zone_weight(math.radians(60.0)) == pytest.approx(0.5 ** (10 / 9))
    assert load_zone_weight(math.radians(120.0)) == 0.0
    shaft_hz = abs(rig.kinematics.members["m1"].speed_hz)
    # a shaft bearing's outer race stands in the load zone; its inner race turns through it
    assert _force(rig, "bearing_outer:mb:width=1mm").zone_hz == 0.0
    assert _force(rig, "bearing_inner:mb:width=1mm").zone_hz == pytest.approx(shaft_hz)
    # a planet bearing's outer race (the planet's bore) turns through the carrier's load
    # zone at the planet's speed relative to the carrier; its pin's race stands in it
    planet_rel = abs(rig.kinematics.members["p"].speed_rel_carrier_hz)
    assert _force(rig, "bearing_outer:pb_1:width=1mm").zone_hz == pytest.approx(planet_rel)
    assert _force(rig, "bearing_inner:pb_2:width=1mm").zone_hz == pytest.approx(0.0, abs=1e-12)


def test_a_planet_bearing_force_acts_between_the_planet_and_its_pin_along_the_load(rig):
    model = GearSetModel(rig, [parse_fault("bearing_inner:pb_2:width=1mm", rig)])
    force = bearing_forces(model)[0]
    p = force.pattern
    # internal to planet and carrier: no net force
    for axis in ("x", "y"):
        assert p[model.dof("p_2", axis)] + p[model.dof("c", axis)] == pytest.approx(0.0)
    # the static load of a planet is its two mesh forces, tangential to its orbit
    cx, cy = rig.planet_groups["p"].center(1)
    assert abs(force.direction[0] * cx + force.direction[1] * cy) < 1e-3 * math.hypot(cx, cy)


def test_a_bearing_defect_target_is_a_bearing_or_one_planets_bearing(rig):
    assert parse_fault("bearing_element:pb_3:width=1mm", rig).place(rig).flanks == ()
    with pytest.raises(FaultSpecError, match=r"bearings: .*mb.*pb_1, pb_2, pb_3"):
        parse_fault("bearing_outer:pb:width=1mm", rig)
    with pytest.raises(FaultSpecError, match="needs width"):
        parse_fault("bearing_outer:mb", rig)


def test_solve_ivp_refuses_a_bearing_defect(rig):
    with pytest.raises(SimulationArgumentError, match="compiled schemes only"):
        simulate(rig, 0.01, faults=[parse_fault("bearing_outer:mb:width=1mm", rig)],
                 method="BDF")  # fmt: skip


def test_a_shaft_bearing_defect_rings_the_structure_at_its_bpfo(rig):
    fs = 5120.0
    fault = parse_fault("bearing_outer:mb:width=1mm", rig)
    damaged = simulate(rig, 1.0, fs_hz=fs, faults=[fault])
    healthy = simulate(rig, 1.0, fs_hz=fs)
    # the difference is the defect's response alone (the model is linear)
    x = damaged.channel("housing_acc") - healthy.channel("housing_acc")
    envelope = np.abs(np.fft.rfft(np.abs(x) - np.abs(x).mean()))
    freqs = np.fft.rfftfreq(x.size, 1.0 / fs)
    bpfo = rig.kinematics.bearings["mb"].bpfo_hz
    band = (freqs > 5.0) & (freqs < 1.5 * bpfo)
    assert abs(freqs[band][np.argmax(envelope[band])] - bpfo) <= 1.5
