"""The lumped model of a whole drivetrain: fixed-axis pairs beside planetary stages, shafts."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal

from epicycle.dynamics import GearSetModel, modes, simulate
from epicycle.dynamics.static import rigid_body_mode
from epicycle.gearset.errors import IncompleteGearSetError
from epicycle.gearset.faults import parse_fault

from builders import build, grc750_estimated, rig_drivetrain


@pytest.fixture(scope="module")
def rig():
    return build(rig_drivetrain())


def test_a_gear_pairs_torsional_mode_is_the_two_inertia_formula():
    # Two gears on their bearings, free to turn, joined by a constant mesh spring k along
    # the line of action: their relative rotation is one mode with
    # ω² = k (r1²/I1 + r2²/I2), r the base radii (Kahraman & Singh 1990, J. Sound Vib.
    # 142(1), the pair's equivalent mass m_e = I1 I2 / (I1 r2² + I2 r1²)). Their bearings
    # (1e12 N/m) stand in series with the mesh along the line of action: k_e = 1/(1/k +
    # 2/k_b). The wheel's sun shaft is made nearly free (1e-6 N·m/rad) so that the pair
    # stands alone in rotation.
    gs = build(rig_drivetrain(sun_shaft_stiffness=1e-6, pair_bearing_stiffness=1e12))
    model = GearSetModel(gs, mesh_stiffness="mean", damping=False)
    k = model.mean_mesh_stiffness[model.mesh_names.index("m1-w1_1")]
    k_e = 1.0 / (1.0 / k + 2.0 / 1e12)
    geometry = gs.parallel_stages["0"].geometry
    r1, r2 = geometry["m1"].base_radius_m, geometry["w1"].base_radius_m
    expected = math.sqrt(k_e * (r1**2 / 2e-4 + r2**2 / 2e-3)) / (2.0 * math.pi)
    frequencies = modes(model).frequencies_hz
    nearest = frequencies[np.argmin(np.abs(frequencies - expected))]
    assert nearest == pytest.approx(expected, rel=1e-5)
    # the textbook formula without the bearings' compliance, to k/k_b
    bare = math.sqrt(k * (r1**2 / 2e-4 + r2**2 / 2e-3)) / (2.0 * math.pi)
    assert nearest == pytest.approx(bare, rel=2e-3)


def test_every_mesh_carries_the_torque_its_gear_passes_at_its_base_radius(rig):
    model = GearSetModel(rig, mesh_stiffness="mean")
    force = model.mesh_deflections(model.static_deflection()) * model.mean_mesh_stiffness
    kin = rig.kinematics
    pinion = rig.parallel_stages["0"].geometry["m1"]
    pair = force[model.mesh_names.index("m1-w1_1")]
    assert pair == pytest.approx(abs(kin.members["m1"].torque_nm) / pinion.base_radius_m, rel=1e-6)
    sun = rig.stages["1"].sun_gear
    for n in (1, 2, 3):
        sun_mesh = force[model.mesh_names.index(f"s-p_{n}")]
        assert sun_mesh == pytest.approx(abs(kin.members["s"].torque_nm) / 3 / sun.base_radius_m,
                                         rel=1e-6)  # fmt: skip
    assert np.all(force > 0)


def test_the_members_of_a_rigid_shaft_share_one_rotation_and_their_inertia(rig):
    model = GearSetModel(rig, mesh_stiffness="mean")
    assert model.dof("w1", "theta") == model.dof("s", "theta")
    assert model.dof_labels[model.dof("s", "theta")] == "sunshaft.theta"
    assert model.dof("w1", "x") != model.dof("s", "x")
    spec = rig.spec.members
    assert model.mass_matrix()[model.dof("s", "theta"), model.dof("s", "theta")] == (
        pytest.approx(spec["w1"].inertia + spec["s"].inertia)
    )


def test_a_compliant_shaft_is_a_torsional_spring_between_its_members():
    gs = build(rig_drivetrain(sun_shaft_stiffness=5e4))
    model = GearSetModel(gs, mesh_stiffness="mean")
    i, j = model.dof("w1", "theta"), model.dof("s", "theta")
    assert i != j
    k = model.support_stiffness
    assert (k[i, i], k[j, j], k[i, j]) == pytest.approx((5e4, 5e4, -5e4))


def test_the_drivetrain_still_turns_as_a_whole_at_its_kinematic_ratios(rig):
    model = GearSetModel(rig, mesh_stiffness="mean")
    phi = rigid_body_mode(model)
    assert phi is not None
    kin = rig.kinematics.members
    ratio = phi[model.dof("m1", "theta")] / phi[model.dof("s", "theta")]
    assert ratio == pytest.approx(kin["m1"].speed_rad_s / kin["s"].speed_rad_s, rel=1e-12)


def test_a_drivetrain_without_the_dynamics_fields_is_refused_with_the_list():
    description = rig_drivetrain()
    for field in ("mass", "bearing"):
        del description["members"]["w1"][field]
    del description["stages"]["0"]["mesh_damping"]
    with pytest.raises(IncompleteGearSetError) as info:
        GearSetModel(build(description))
    for field in ("members.w1.mass", "members.w1.bearing", "stages.0.mesh_damping"):
        assert field in str(info.value)


def test_the_grc_gearbox_with_estimated_bodies_has_real_modes_only():
    gs = grc750_estimated()
    result = modes(GearSetModel(gs, mesh_stiffness="mean"))
    assert result.types[0] == "rigid"
    assert np.all(result.frequencies_hz[1:] > 10.0)


@pytest.mark.slow
def test_the_simulated_spectrum_has_the_mesh_lines_of_both_stages_where_kinematics_puts_them(rig):
    fs, duration = 5120.0, 0.5
    response = simulate(rig, duration, fs_hz=fs)
    # the carrier's rotation: the planetary stage's output and, through the sun shaft, the
    # pair's (the housing sees the in-phase planets' lowest harmonics cancel)
    x = response.channel("rot_acc:c")
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size)))
    freqs = np.fft.rfftfreq(x.size, 1.0 / fs)
    floor = np.median(spectrum)
    resolution = 1.0 / duration
    for mesh in ("m1-w1", "s-p"):
        f_mesh = rig.kinematics.meshes[mesh].mesh_hz
        for f in [h * f_mesh for h in range(1, 5) if h * f_mesh < 0.4 * fs]:
            # the strongest line near each harmonic lies on it, far above the floor
            near = np.abs(freqs - f) < 5 * resolution
            assert abs(freqs[near][np.argmax(spectrum[near])] - f) <= resolution / 2, (mesh, f)
            assert spectrum[near].max() > 30 * floor, (mesh, f)


def test_a_tooth_fault_on_a_fixed_axis_gear_changes_its_mesh_once_per_revolution(rig):
    fault = parse_fault("missing_tooth:w1", rig)
    model = GearSetModel(rig, [fault])
    healthy = GearSetModel(rig)
    f_shaft = abs(rig.kinematics.members["w1"].speed_hz)
    t = np.linspace(0.0, 3.0 / f_shaft, 30000, endpoint=False)
    row = model.mesh_names.index("m1-w1_1")
    changed = model.plan.evaluate(t)[row] != healthy.plan.evaluate(t)[row]
    starts = t[1:][np.diff(changed.astype(int)) == 1]
    assert starts.size in (2, 3)
    assert np.diff(starts) == pytest.approx(1.0 / f_shaft, rel=1e-3)
    # the planetary meshes do not see it
    others = [i for i, n in enumerate(model.mesh_names) if n != "m1-w1_1"]
    assert np.array_equal(model.plan.evaluate(t)[others], healthy.plan.evaluate(t)[others])


def test_a_healthy_record_has_no_lines_on_the_grid_where_the_steps_meet_the_mesh(rig):
    # The rig's pair meshes at 475 Hz and the default step is 1/46 080 s, so a tooth pair
    # enters at the same fraction of a step every 95 mesh periods (0.2 s): an error that
    # depends on that fraction repeats at 5 Hz and makes lines on a 5 Hz grid
    # (docs/drivetrain.md). The step average of the mesh stiffness gives each entry its
    # impulse and instant wherever in the step it falls: the envelope's 25 and 45 Hz lines
    # (45 Hz is 0.5 % from planet p's 5th fault harmonic) stand 100 dB and more under the
    # meshes' 95 Hz beat (74 and 83 dB with a plain mean over the step), the 470 Hz line
    # 87 dB under the 475 Hz mesh (71 dB). (The grid's 5 Hz line itself stays, 52 dB under:
    # what the scheme does with the 15 kHz mesh modes at each entry, see docs/dynamics.md.)
    response = simulate(rig, 1.0)
    assert response.solver["step_s"] == pytest.approx(1.0 / 46080.0)
    x = response.channel("housing_acc")
    x = x - x.mean()
    window = np.hanning(x.size)
    freqs = np.fft.rfftfreq(x.size, 1.0 / response.fs_hz)
    spectrum = np.abs(np.fft.rfft(x * window)) ** 2
    envelope = np.abs(scipy.signal.hilbert(x)) ** 2
    envelope_spectrum = np.abs(np.fft.rfft((envelope - envelope.mean()) * window)) ** 2

    def db(power, f, reference_hz):
        return 10.0 * math.log10(
            power[np.argmin(abs(freqs - f))] / power[np.argmin(abs(freqs - reference_hz))]
        )

    beat = rig.kinematics.meshes["m1-w1"].mesh_hz - 2 * rig.kinematics.meshes["s-p"].mesh_hz
    assert beat == pytest.approx(95.0)
    for line in (25.0, 45.0):
        assert db(envelope_spectrum, line, beat) < -95.0, line
    assert db(spectrum, 470.0, rig.kinematics.meshes["m1-w1"].mesh_hz) < -80.0
