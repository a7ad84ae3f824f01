"""The default integrator against eigenfrequencies, itself, central differences and
solve_ivp."""

from __future__ import annotations

import numpy as np
import pytest

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationArgumentError, SimulationError
from epicycle.dynamics.integrate import simulate
from epicycle.dynamics.modal import modes
from epicycle.dynamics.static import rigid_body_mode, static_state
from epicycle.gearset.faults import parse_fault


def _rms_rel(reference, other):
    ref = reference - reference.mean()
    return float(np.sqrt(np.mean((reference - other) ** 2)) / np.sqrt(np.mean(ref**2)))


@pytest.fixture(scope="module")
def model(li2017):
    return GearSetModel(li2017)


def test_free_vibration_of_the_undamped_constant_model_is_at_its_eigenfrequency(li2017):
    # Start in one mode (on top of the static deflection); the motion stays in it and
    # oscillates at its natural frequency.
    model = GearSetModel(li2017, mesh_stiffness="mean", damping=False)
    result = modes(model)
    m = model.mass_matrix()
    q_static = static_state(model, 0.0, rigid_body_mode(model))
    for index in (3, 10, 20):
        shape = result.shapes[:, index]
        f_n = result.frequencies_hz[index]
        amplitude = 1e-7 / np.abs(shape).max()
        response = simulate(
            li2017,
            0.2,
            fs_hz=20480.0,
            model=model,
            settle_s=0.0,
            initial_state=(q_static + amplitude * shape, np.zeros(model.n_dof)),
        )
        modal = (response.displacement - q_static) @ m @ shape / amplitude
        spectrum = np.abs(np.fft.rfft(modal * np.hanning(modal.size), 16 * modal.size))
        freqs = np.fft.rfftfreq(16 * modal.size, 1 / 20480.0)
        assert freqs[np.argmax(spectrum)] == pytest.approx(f_n, rel=2e-3)


def test_halving_the_step_changes_the_acceleration_by_under_half_a_percent(li2017, model):
    coarse = simulate(li2017, 0.05, model=model, settle_s=0.02)
    fine = simulate(li2017, 0.05, model=model, settle_s=0.02, step_s=coarse.solver["step_s"] / 2)
    for channel in ("rot_acc:r", "rot_acc:c", "rot_acc:s1"):
        assert _rms_rel(fine.channel(channel), coarse.channel(channel)) < 0.005


def test_central_differences_stay_selectable_and_agree_with_the_default(li2017, model):
    # The previous default (β = 0, a shorter step) and Fox–Goodwin (β = 1/12) approximate
    # the same motion; their filtered accelerations differ by less than halving the step
    # is allowed to change them.
    default = simulate(li2017, 0.05, model=model, settle_s=0.02)
    central = simulate(li2017, 0.05, model=model, settle_s=0.02, method="explicit")
    assert central.solver["step_s"] < default.solver["step_s"]
    for channel in ("rot_acc:r", "rot_acc:c", "rot_acc:s1"):
        assert _rms_rel(central.channel(channel), default.channel(channel)) < 0.005


@pytest.mark.slow
def test_the_single_precision_product_rounds_far_below_the_discretisation_error(li2017, model):
    # The default ("mixed") rounds the dense product and the output filter to single
    # precision. A healthy set vibrates least against its static load, so it shows the
    # rounding most: it stays under 1e-4 of the signal, a twentieth of what halving the
    # step changes (~0.2 %).
    mixed = simulate(li2017, 0.05, model=model, settle_s=0.02)
    double = simulate(li2017, 0.05, model=model, settle_s=0.02, precision="double")
    halved = simulate(li2017, 0.05, model=model, settle_s=0.02, precision="double",
                      step_s=double.solver["step_s"] / 2)  # fmt: skip
    assert (mixed.solver["precision"], double.solver["precision"]) == ("mixed", "double")
    for channel in ("rot_acc:r", "rot_acc:s1", "disp:c.theta"):
        rounding = _rms_rel(double.channel(channel), mixed.channel(channel))
        assert rounding < 1e-4
        assert rounding < _rms_rel(halved.channel(channel), double.channel(channel)) / 20


@pytest.mark.parametrize(("precision", "tolerance"), [("double", 1e-12), ("mixed", 1e-5)])
def test_the_record_does_not_depend_on_how_the_run_is_chunked(li2017, precision, tolerance):
    # The kernel runs in chunks between progress reports and counts its place in the
    # output grid and the filter history across them. Chunks of 13 ms against one chunk:
    # the same record to the rounding of the precision (vectorised sums may group terms
    # differently from one buffer to the next).
    model = GearSetModel(li2017, [parse_fault("missing_tooth:p1_1", li2017)])
    one = simulate(li2017, 0.1, model=model, chunk_s=1.0, precision=precision)
    many = simulate(li2017, 0.1, model=model, chunk_s=0.013, precision=precision)
    for signal in ("acceleration", "displacement", "velocity", "mesh_force"):
        a, b = getattr(one, signal), getattr(many, signal)
        assert np.sqrt(np.mean((a - b) ** 2) / np.mean(a**2)) < tolerance
    # the time stepping is timed apart from the set-up, and is part of the wall time
    assert 0 < many.solver["stepping_s"] < many.solver["wall_time_s"]


def test_static_start_leaves_no_transient_after_settling(li2017, model):
    response = simulate(li2017, 0.1, model=model, settle_s=0.05)
    x = response.channel("rot_acc:r")
    first, second = x[: x.size // 2], x[x.size // 2 :]
    assert np.std(first) == pytest.approx(np.std(second), rel=0.1)


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"duration_s": -1.0}, "duration_s must be a positive number"),
        ({"fs_hz": 300.0}, "must exceed twice it"),
        ({"method": "Euler"}, "method must be 'fox-goodwin', 'explicit' or one of BDF, Radau"),
        ({"settle_s": -0.1}, "settle_s must be 0 or more"),
        ({"time_origin": "fault"}, "needs at least one fault"),
        ({"precision": "half"}, "precision must be one of 'mixed', 'double'"),
    ],
)
def test_bad_requests_are_refused(li2017, model, kwargs, says):
    args = {"duration_s": 0.01, **kwargs}
    duration = args.pop("duration_s")
    with pytest.raises(SimulationError, match=says):
        simulate(li2017, duration, model=model, **args)


def test_measurement_noise_has_the_asked_snr_and_is_reproducible(li2017, model):
    clean = simulate(li2017, 0.2, model=model)
    noisy = clean.with_noise(10.0, seed=3)
    x, y = clean.channel("rot_acc:r"), noisy.channel("rot_acc:r")
    snr = 10 * np.log10(np.mean(x**2) / np.mean((y - x) ** 2))
    assert snr == pytest.approx(10.0, abs=0.3)
    assert np.array_equal(y, clean.with_noise(10.0, seed=3).channel("rot_acc:r"))
    assert not np.array_equal(y, clean.with_noise(10.0, seed=4).channel("rot_acc:r"))
    # the noise of different channels is independent
    a = noisy.channel("rot_acc:c") - clean.channel("rot_acc:c")
    assert abs(np.corrcoef(a, y - x)[0, 1]) < 0.1


@pytest.mark.parametrize("suffix", [".h5", ".csv"])
def test_a_noisy_record_is_written_with_its_noise(li2017, model, tmp_path, suffix):
    from epicycle.io.records import read_signal

    noisy = simulate(li2017, 0.05, model=model).with_noise(0.0, seed=2)
    path = noisy.save(tmp_path / f"noisy{suffix}")
    written = read_signal(path, channel="rot_acc:r").x
    assert written == pytest.approx(noisy.channel("rot_acc:r"), rel=1e-8, abs=1e-9)


def test_speed_ripple_phase_modulates_the_mesh_harmonics(li2017, model):
    # ω(t) = ω0 (1 + ε sin 2π f t) advances the mesh phase by ε f_m/f (1 − cos 2π f t):
    # the line at f_m keeps J0(β) of its amplitude and sidebands of J1(β) appear at ±f,
    # β = ε f_m / f (1.68 for ε = 1 %, f = 1 Hz, f_m = 168 Hz).
    from scipy.special import j0, j1

    steady = simulate(li2017, 4.0, model=model)
    rippled = simulate(li2017, 4.0, model=model, speed_ripple=(0.01, 1.0))
    f_m = li2017.kinematics.stages["1"].mesh_frequency_hz
    beta = 0.01 * f_m / 1.0

    def line(response, frequency):
        x = response.channel("rot_acc:r")
        spectrum = np.abs(np.fft.rfft(x)) / x.size
        return spectrum[round(frequency * x.size / response.fs_hz)]

    carrier = line(steady, f_m)
    assert line(rippled, f_m) / carrier == pytest.approx(abs(j0(beta)), rel=0.02)
    for side in (-1.0, 1.0):
        assert line(rippled, f_m + side) / carrier == pytest.approx(abs(j1(beta)), rel=0.05)


def test_bad_speed_ripple_is_refused(li2017, model):
    with pytest.raises(SimulationError, match="speed_ripple must be"):
        simulate(li2017, 0.01, model=model, speed_ripple=(0.5, 1.0))


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"duration_s": 0.0}, "duration_s must be a positive number of seconds, got 0.0"),
        ({"duration_s": NAN}, "duration_s must be a positive number of seconds, got nan"),
        ({"duration_s": INF}, "duration_s must be a positive number of seconds, got inf"),
        ({"duration_s": "1"}, "duration_s must be a positive number of seconds, got '1'"),
        ({"duration_s": True}, "duration_s must be a positive number of seconds, got True"),
        ({"duration_s": 1e-5}, "duration_s = 1e-05 s gives fewer than 2 samples"),
        ({"fs_hz": NAN}, "fs_hz must be a positive number of Hz, got nan"),
        ({"fs_hz": 300.0}, "fs_hz = 300 Hz cannot show the mesh frequency"),
        ({"faults": "missing_tooth:p1_1"}, "faults must be a list of faults"),
        ({"faults": ["missing_tooth:p1_1"]}, "faults: 'missing_tooth:p1_1' is not a fault"),
        ({"settle_s": NAN}, "settle_s must be 0 or more seconds, got nan"),
        ({"time_origin": "later"}, "time_origin must be 'gearset', 'fault' or a number"),
        ({"time_origin": INF}, "time_origin must be .* got inf"),
        ({"method": "Euler"}, "method must be 'fox-goodwin', 'explicit' or one of BDF"),
        ({"step_s": -1e-6}, "step_s must be a positive number of seconds, got -1e-06"),
        ({"rtol": 0.0}, "rtol must be a positive number .* got 0.0"),
        ({"atol": NAN}, "atol must be a positive number .* got nan"),
        ({"progress": 3}, "progress must be a function or None, got 3"),
        ({"chunk_s": 0}, "chunk_s must be a positive number of seconds, got 0"),
        ({"anti_alias": "yes"}, "anti_alias must be True or False, got 'yes'"),
        ({"noise_snr_db": NAN}, "noise_snr_db must be a finite number of dB .* got nan"),
        ({"noise_snr_db": -INF}, "noise_snr_db must be a finite number of dB .* got -inf"),
        ({"noise_snr_db": "10"}, "noise_snr_db must be a finite number of dB .* got '10'"),
        ({"seed": -1}, "seed must be a whole number ≥ 0, got -1"),
        ({"seed": 1.5}, "seed must be a whole number ≥ 0, got 1.5"),
        ({"speed_ripple": (0.01,)}, r"speed_ripple must be \(ε, f\) .* got \(0.01,\)"),
        ({"speed_ripple": "fast"}, "speed_ripple must be .* got 'fast'"),
        ({"speed_ripple": (NAN, 1.0)}, "speed_ripple must be .* got \\(nan, 1.0\\)"),
        ({"speed_ripple": (0.01, 1.0), "method": "Radau"}, "compiled schemes only"),
        ({"precision": "half"}, "precision must be one of 'mixed', 'double', got 'half'"),
        ({"model": "li2017"}, "model must be a GearSetModel, got str"),
    ],
)
def test_every_argument_is_checked_before_any_work(li2017, monkeypatch, kwargs, says):
    # No model is built and nothing is run: the argument is refused first, by name.
    import epicycle.dynamics.integrate as integrate

    def no_work(*args, **kwargs):
        raise AssertionError("simulate started work before checking its arguments")

    monkeypatch.setattr(GearSetModel, "__init__", no_work)
    for name in ("choose_step", "run_newmark", "run_solve_ivp"):
        monkeypatch.setattr(integrate, name, no_work)
    args = {"duration_s": 0.01, **kwargs}
    with pytest.raises(SimulationArgumentError, match=says):
        simulate(li2017, args.pop("duration_s"), **args)


def test_argument_errors_are_value_errors_and_simulation_errors(li2017):
    with pytest.raises(ValueError, match="noise_snr_db"):
        simulate(li2017, 0.01, noise_snr_db=float("nan"))
    from epicycle.errors import EpicycleError

    assert issubclass(SimulationArgumentError, SimulationError)
    assert issubclass(SimulationError, EpicycleError) and issubclass(SimulationError, RuntimeError)


@pytest.mark.parametrize(
    ("initial_state", "says"),
    [
        ((np.zeros(3), np.zeros(3)), "initial_state needs two arrays of"),
        (np.zeros(4), "initial_state needs two arrays of"),
        ("rest", "initial_state needs two arrays of"),
        ("nan", "initial_state has NaN or infinite values"),
    ],
)
def test_a_bad_initial_state_is_refused_before_stepping(li2017, model, monkeypatch,
                                                        initial_state, says):  # fmt: skip
    import epicycle.dynamics.integrate as integrate

    monkeypatch.setattr(integrate, "choose_step", None)  # stepping would fail otherwise
    if isinstance(initial_state, str) and initial_state == "nan":
        initial_state = (np.full(model.n_dof, np.nan), np.zeros(model.n_dof))
    with pytest.raises(SimulationArgumentError, match=says):
        simulate(li2017, 0.01, model=model, initial_state=initial_state)


def test_a_model_of_another_gear_set_or_other_faults_is_refused(li2017, model):
    faster = li2017.with_operating(input_speed_rpm=900.0)
    with pytest.raises(SimulationArgumentError, match="model was built for another gear set"):
        simulate(faster, 0.01, model=model)
    fault = parse_fault("missing_tooth:p1_1", li2017)
    with pytest.raises(SimulationArgumentError, match=r"faults \(missing_tooth:p1_1\) differ"):
        simulate(li2017, 0.01, model=model, faults=[fault])


def test_a_run_asking_for_thousands_of_steps_per_sample_is_refused_with_its_figures(
    li2017, model, monkeypatch
):
    # A planet inertia in the wrong unit puts the highest mode in the MHz: its stability
    # limit asks for 11 868 steps per sample. The run is refused before anything is
    # allocated, with the figures.
    import epicycle.dynamics.integrate as integrate
    from epicycle.dynamics.stepping import StepChoice

    tiny = 1.0 / (5120.0 * 11868)
    choice = StepChoice(tiny, 11868, 1.1e8, tiny / 0.9, 1.0 / 12.0)
    monkeypatch.setattr(integrate, "choose_step", lambda *args, **kwargs: choice)
    monkeypatch.setattr(integrate, "output_filter", None)  # designing it would fail
    with pytest.raises(SimulationError) as caught:
        simulate(li2017, 1.0, model=model)
    message = str(caught.value)
    assert "11868 steps per sample at fs_hz = 5120 Hz" in message
    assert "highest mode at peak mesh stiffness is 1.1e+08 Hz" in message
    assert "5376 samples × 11868 steps = 6.39e+07 steps" in message
    assert "masses, inertias and stiffnesses" in message


def test_a_tiny_step_s_is_refused_as_too_many_steps_per_sample(li2017, model):
    with pytest.raises(SimulationError, match=r"step_s = 1e-09 s asks for 195313 steps per"):
        simulate(li2017, 0.01, model=model, step_s=1e-9)


def test_a_run_longer_than_the_step_budget_is_refused(li2017, model):
    with pytest.raises(SimulationError, match=r"more than the 1e\+10 steps") as caught:
        simulate(li2017, 2e5, model=model)
    substeps = model.__dict__["_step_choices"][(5120.0, None, "fox-goodwin")].substeps
    assert f"1024000256 samples × {substeps} steps" in str(caught.value)


@pytest.mark.parametrize("method", ["fox-goodwin", "Radau"])
def test_a_run_needing_more_memory_than_the_machine_has_is_refused(li2017, model, monkeypatch,
                                                                   method):  # fmt: skip
    import epicycle.dynamics.integrate as integrate

    monkeypatch.setattr(integrate, "machine_memory_bytes", lambda: 8 * 10**9)
    # 100 000 s (compiled: 5e8 samples of 3 × DOF + meshes doubles) or 1 000 s (solve_ivp:
    # every internal point of its dense output)
    duration = 1e5 if method == "fox-goodwin" else 1e3
    with pytest.raises(SimulationError, match=r"more than this machine's 8 GB of memory") as caught:
        simulate(li2017, duration, model=model, method=method)
    estimate = integrate.estimate_run(model, round((duration + 0.05) * 5120.0),
                                      integrate.choose_step(model, 5120.0).substeps, method,
                                      anti_alias=True)  # fmt: skip
    assert estimate.memory_bytes > 8 * 10**9
    assert integrate._bytes(estimate.memory_bytes) in str(caught.value)


def test_the_estimate_counts_what_the_compiled_run_keeps(li2017, model):
    from epicycle.dynamics.integrate import estimate_run

    estimate = estimate_run(model, 1000, 11, "fox-goodwin", anti_alias=True, precision="double")
    meshes = len(model.mesh_names)
    assert estimate.steps == 999 * 11 + 88 + 1  # the filter's delay of 8 × 11 steps
    assert estimate.memory_bytes == 8 * 1000 * (3 * model.n_dof + meshes) + 8 * 177 * model.n_dof
