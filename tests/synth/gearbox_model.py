"""An independent phenomenological model of a planetary gearbox's vibration record.

This is the judge of issue #12: a test set that epicycle's own simulator
(``epicycle.dynamics``) did not make. Nothing here comes from ``dynamics/`` or
``stiffness/``; the model takes only the gear set's kinematics (speeds, mesh
frequencies, planet positions and tooth counts) and the damaged tooth's timing
(``epicycle.gearset.timing``: when the tooth meets its two mates) from the geometry, and
builds the signal a fixed housing accelerometer sees from the literature's
phenomenological descriptions:

- **Gear mesh vibration and planet pass** (McFadden & Smith 1985, *Proc. IMechE C* 199;
  Inalpolat & Kahraman 2009, *J. Sound Vib.* 323). Each planet's ring mesh vibrates at the
  stage's mesh harmonics k·f_m with the planet's mesh phase k·z_r·ψ_n (its angle ψ_n on the
  carrier), and reaches the fixed sensor through a *window* of the planet's angle relative
  to the sensor: strong while the planet passes it, weaker elsewhere. The windows and the
  sequential mesh phasing together produce the sidebands at the carrier's planet-pass
  orders (and cancel some mesh harmonics). The path delay that varies as the planet moves
  adds a phase modulation. The sun and planet–planet meshes reach the sensor through the
  shafts and bearings, without a window, weaker, with the phase k·z_s·ψ_n. Unequal load
  sharing scales each planet's mesh separately, which adds sidebands at carrier orders that
  are not multiples of the planet count.
- **A localized planet tooth fault** (McFadden & Smith 1985; Feng & Zuo 2012, *J. Sound
  Vib.* 331): the damaged tooth meets each of its two mates once per planet revolution
  relative to the carrier; each contact is an impulse that rings a damped structural
  resonance (the housing's, as in bearing-fault models: McFadden & Smith 1984; Antoni &
  Randall 2003), seen through the same planet-pass window. The second contact follows the
  first by the group's ``impulse_interval_s`` (``epicycle.gearset.timing``). Impulses have
  a random timing scatter (load sharing, tolerances), a random amplitude, and optionally a
  slip: a random walk of the revolution phase, as in the cyclostationary bearing models
  (Antoni & Randall 2003); for a gear it stands for torsional wind-up and backlash changes.
- **Operating condition and interference**: a slow speed wander (no tacho is given to the
  diagnosis), narrow-band tones, mains hum with harmonics, random impacts ringing another
  resonance, shaft runout (amplitude modulation of the mesh and shaft-order lines), and
  additive white Gaussian noise.

Signal to noise ratio, both ways
--------------------------------
``snr_total_db`` = 10 log10(P(x − noise) / P(noise)): relative to the whole noise-free
signal (mesh, impulses and interference together); the noise is set by this one.
``snr_impulse_db`` = 10 log10(P(impulses) / P(noise)): relative to the impulse train alone
(``None`` for a healthy record). P is the mean square over the record.

Parameters (:class:`RecordParameters`, :class:`FaultParameters`)
----------------------------------------------------------------
speed_rpm
    Mean input speed over the record (the speed the diagnosis is told).
fs_hz, duration_s
    Sampling frequency and record length.
sensor_angle_rad, carrier_phase_rad
    Angle of the sensor on the housing, and of the carrier at t = 0.
window_concentration, window_floor
    The planet-pass window w(Δ) = floor + (1 − floor)·exp(κ (cos Δ − 1)), Δ the planet's
    angle from the sensor: κ how narrow, floor what the sensor sees of a planet opposite.
mesh_amplitudes, mesh_phases_rad
    Per stage: amplitude and phase of each mesh harmonic k = 1…K (K up to 8, below
    0.4 fs). The strongest stage's first harmonic is 1 (arbitrary units).
inner_path_gain
    Gain of the sun and planet–planet meshes' unwindowed path relative to the ring meshes'.
load_share
    Per mesh, one factor (1 + ε) per planet.
phase_modulation_rad
    Peak phase modulation β of the ring meshes by the moving path: k·β·sin Δ.
runout_depth, runout_level_db
    Amplitude modulation depth of the mesh at the input shaft's speed, and the power of
    the input shaft's 1× and 2× lines relative to the mesh's (``None``: no runout).
wander_fraction, wander_hz, wander_phase_rad
    Speed wander s(t) = 1 + (sum of slow sines at ``wander_hz``) scaled to a peak of
    ``wander_fraction`` (then its record mean removed), every member's angle ∝ ∫ s dt.
tones
    (frequency Hz, power relative to the mesh in dB, phase) of each narrow-band tone.
hum
    (mains Hz, power relative to the mesh in dB, number of harmonics) or ``None``.
impacts
    (rate per s, resonance Hz, damping ratio, power relative to the mesh in dB) or ``None``:
    Poisson-timed impacts of random (log-normal) size.
resonances
    (frequency Hz, damping ratio, power relative to the mesh in dB) of each structural
    resonance rung by broadband random forcing (the healthy housing's own response to the
    meshes' and bearings' random excitation): Gaussian, narrow-band, not impulsive.
snr_total_db
    The noise level (above).
fault
    ``None`` (healthy) or :class:`FaultParameters`: ``group``, ``planet_index`` (which
    planet of the group), ``resonance_hz`` f_r, ``damping_ratio`` ζ of the resonance,
    ``impulse_to_mesh_db`` (power of the impulse train relative to the mesh's),
    ``second_mate_ratio`` (size of the second contact's impulse relative to the first's),
    ``scatter_fraction`` (standard deviation of each impulse's time, as a fraction of the
    planet period), ``slip_fraction`` (standard deviation of each revolution's step of the
    random walk, same unit), ``amplitude_spread`` (relative standard deviation of each
    impulse's size), ``tooth_angle_rad`` (the tooth's angle at t = 0).
seed
    Seed of the random timing, impact and noise sequences of this record.

:func:`draw_parameters` draws them for a class of records (:data:`CLASSES`, and for healthy
records only :data:`VARIED`, the calibration draws of the false-alarm rate) over the ranges
in :data:`RANGES`; :func:`synthesize` makes the record; :func:`outcome` scores a diagnosis.

>>> import numpy as np, epicycle
>>> gs = epicycle.load_preset("li2017")
>>> params = draw_parameters(np.random.default_rng(1), gs, "benign", fault_group="p2r")
>>> record = synthesize(params, gs)
>>> record.x.shape == (round(params.duration_s * params.fs_hz),)
True
>>> abs(record.snr_total_db - params.snr_total_db) < 0.2
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.signal

from epicycle.diagnosis import DiagnosisError, diagnose, required_duration_s
from epicycle.gearset.timing import planet_fault_timing

__all__ = [
    "CLASSES",
    "RANGES",
    "VARIED",
    "FaultParameters",
    "RecordParameters",
    "SyntheticRecord",
    "Trial",
    "draw_parameters",
    "outcome",
    "synthesize",
    "trial",
]

_TWO_PI = 2.0 * math.pi
MAX_HARMONICS = 8
# Decay of a ringing impulse is followed down to exp(-9) (1e-4) of its peak.
_RING_DECAY_NEPERS = 9.0

#: The classes of issue #12 and a reference: which ranges of :data:`RANGES` each draws from.
#: "benign": impulse-dominated, light damping, exact timing, constant speed, a mild
#: planet-pass window, no interference;
#: each other class moves one factor to its hard range ("planet_pass": a narrow window, the
#: sensor sees a planet mainly while it passes); "wide" draws everything widely.
CLASSES = (
    "benign", "mesh_dominated", "damped_weak", "scatter", "wander", "planet_pass",
    "interference", "wide",
)  # fmt: skip

#: Healthy records of varied conditions, for the false-alarm rate (issue #12, item 5): every
#: factor over its "wide" range (speed, SNR, mesh, window, wander), unequal load sharing
#: twice as wide (light and uneven loads), each interference (tones, mains hum, random
#: impacts, shaft runout) with chance ½, and 0–3 structural resonances rung by random
#: forcing (ζ 0.01–0.15). Healthy only: there is no fault to draw.
VARIED = "varied"

#: Ranges (low, high) by parameter and class. A one-factor class not listed for a parameter
#: takes its "benign" range, and "benign" not listed takes "wide". Levels in dB, fractions
#: as fractions (0.01 = 1 %).
RANGES: dict[str, dict[str, tuple[float, float]]] = {
    "speed_factor": {"wide": (0.6, 2.0)},  # of the gear set's own input speed
    "snr_total_db": {"wide": (-10.0, 20.0)},
    "resonance_hz": {"wide": (1000.0, 20000.0)},  # log-uniform, capped at 0.4 fs
    "damping_ratio": {"wide": (0.01, 0.15), "benign": (0.01, 0.05), "damped_weak": (0.06, 0.15)},
    "impulse_to_mesh_db": {
        "wide": (-20.0, 10.0),
        "benign": (0.0, 10.0),
        "mesh_dominated": (-20.0, -10.0),
        "damped_weak": (-10.0, 0.0),
    },
    "scatter_fraction": {"wide": (0.0, 0.01), "benign": (0.0, 0.0), "scatter": (0.002, 0.01)},
    "slip_fraction": {"wide": (0.0, 0.002), "benign": (0.0, 0.0)},
    "amplitude_spread": {"wide": (0.0, 0.3), "benign": (0.0, 0.1)},
    "wander_fraction": {"wide": (0.0, 0.03), "benign": (0.0, 0.0), "wander": (0.01, 0.03)},
    "wander_hz": {"wide": (0.05, 0.5)},
    "second_mate_ratio": {"wide": (0.3, 1.0)},
    "window_concentration": {"wide": (0.5, 6.0), "benign": (0.5, 2.0), "planet_pass": (2.0, 6.0)},
    "window_floor": {"wide": (0.05, 0.5), "benign": (0.3, 0.5), "planet_pass": (0.05, 0.3)},
    "mesh_decay": {"wide": (0.3, 0.9)},  # harmonic k+1 over harmonic k, before a ±30 % jitter
    "second_stage_db": {"wide": (-10.0, 0.0)},
    "inner_path_gain": {"wide": (0.1, 0.6)},
    "load_share_error": {"wide": (-0.15, 0.15), VARIED: (-0.3, 0.3)},
    "resonance_db": {"wide": (-20.0, 0.0)},
    "resonance_damping": {"wide": (0.01, 0.15)},
    "phase_modulation_rad": {"wide": (0.0, 0.5)},
    "tone_db": {"wide": (-20.0, 0.0)},
    "hum_db": {"wide": (-25.0, -5.0)},
    "impact_rate_per_s": {"wide": (0.2, 2.0)},
    "impact_db": {"wide": (-25.0, -5.0)},
    "impact_damping": {"wide": (0.02, 0.1)},
    "runout_depth": {"wide": (0.0, 0.2)},
    "runout_db": {"wide": (-25.0, -5.0)},
}
FS_CHOICES_HZ = (10240.0, 20480.0, 51200.0)
# Chance that each interference (tones, hum, impacts, runout) is present in a "wide" draw;
# "interference" draws all four, "benign" and the other one-factor classes none.
INTERFERENCE_CHANCE = 0.5


@dataclass(frozen=True)
class FaultParameters:
    """A damaged planet tooth (see the module docstring for each field)."""

    group: str
    planet_index: int
    resonance_hz: float
    damping_ratio: float
    impulse_to_mesh_db: float
    second_mate_ratio: float
    scatter_fraction: float
    slip_fraction: float
    amplitude_spread: float
    tooth_angle_rad: float


@dataclass(frozen=True)
class RecordParameters:
    """Everything that defines one record (see the module docstring for each field)."""

    record_class: str
    speed_rpm: float
    fs_hz: float
    duration_s: float
    sensor_angle_rad: float
    carrier_phase_rad: float
    window_concentration: float
    window_floor: float
    mesh_amplitudes: dict[str, tuple[float, ...]]
    mesh_phases_rad: dict[str, tuple[float, ...]]
    inner_path_gain: float
    load_share: dict[str, tuple[float, ...]]
    phase_modulation_rad: float
    wander_fraction: float
    wander_hz: tuple[float, ...]
    wander_phase_rad: tuple[float, ...]
    snr_total_db: float
    seed: int
    fault: FaultParameters | None = None
    runout_depth: float = 0.0
    runout_level_db: float | None = None
    tones: tuple[tuple[float, float, float], ...] = ()
    hum: tuple[float, float, int] | None = None
    impacts: tuple[float, float, float, float] | None = None
    resonances: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True)
class SyntheticRecord:
    """A record and what is true about it.

    ``parts`` holds the components (``mesh``, ``impulses``, ``interference``, ``noise``)
    that add up to ``x``; ``impulse_times_s`` the true contact times of the damaged tooth.
    """

    x: np.ndarray = field(repr=False)
    fs_hz: float
    gearset: object = field(repr=False)
    params: RecordParameters = field(repr=False)
    parts: dict[str, np.ndarray] = field(repr=False)
    snr_total_db: float
    snr_impulse_db: float | None
    impulse_times_s: np.ndarray = field(repr=False)

    @property
    def fault_group(self) -> str | None:
        return None if self.params.fault is None else self.params.fault.group

    @property
    def fault_stage(self) -> str | None:
        group = self.fault_group
        return None if group is None else self.gearset.planet_groups[group].stage


def _uniform(rng, name: str, record_class: str) -> float:
    ranges = RANGES[name]
    # a one-factor class keeps the benign range of every factor it does not move
    wide = record_class in ("wide", VARIED)
    fallback = ranges["wide"] if wide else ranges.get("benign", ranges["wide"])
    low, high = ranges.get(record_class, fallback)
    return float(rng.uniform(low, high))


def _log_uniform(rng, low: float, high: float) -> float:
    return float(math.exp(rng.uniform(math.log(low), math.log(high))))


def _level(rng, name: str) -> float:
    return _uniform(rng, name, "wide")


def draw_parameters(
    rng: np.random.Generator,
    gearset,
    record_class: str,
    *,
    fault_group: str | None,
) -> RecordParameters:
    """Draw one record's parameters for ``record_class`` (one of :data:`CLASSES`).

    ``fault_group`` names the damaged planet group, or ``None`` for a healthy record
    (whose fault-related classes then only set the operating condition and interference).
    """
    if record_class not in CLASSES and not (record_class == VARIED and fault_group is None):
        raise ValueError(
            f"record_class must be one of {CLASSES} (or {VARIED!r} for a healthy record), "
            f"got {record_class!r}"
        )
    if fault_group is not None and fault_group not in gearset.planet_groups:
        raise ValueError(
            f"fault_group must be one of the planet groups {sorted(gearset.planet_groups)}, "
            f"got {fault_group!r}"
        )
    nominal_rpm = gearset.spec.operating.input_speed * 60.0 / _TWO_PI
    speed_rpm = nominal_rpm * _uniform(rng, "speed_factor", record_class)
    at_speed = gearset.with_operating(input_speed_rpm=speed_rpm)
    fs = float(rng.choice(FS_CHOICES_HZ))
    duration = max(3.0, math.ceil(required_duration_s(at_speed)[0]) + 1.0)

    amplitudes, phases = {}, {}
    strongest = rng.choice(sorted(at_speed.stages))
    for stage_id in sorted(at_speed.stages):
        f_mesh = at_speed.kinematics.mesh_frequency_hz(stage_id)
        count = max(1, min(MAX_HARMONICS, int(0.4 * fs / f_mesh)))
        decay = _level(rng, "mesh_decay") * rng.uniform(0.7, 1.3, count)
        gain = 1.0 if stage_id == strongest else 10 ** (_level(rng, "second_stage_db") / 20)
        amplitudes[stage_id] = tuple(gain * np.cumprod(np.r_[1.0, decay[1:]]))
        phases[stage_id] = tuple(rng.uniform(0, _TWO_PI, count))
    share_error = RANGES["load_share_error"].get(record_class, RANGES["load_share_error"]["wide"])
    load_share = {
        name: tuple(1.0 + rng.uniform(*share_error, mesh_planets))
        for name, mesh_planets in _mesh_planet_counts(at_speed).items()
    }
    wander = _uniform(rng, "wander_fraction", record_class)
    wander_hz = tuple(_uniform(rng, "wander_hz", record_class) for _ in range(2))

    def present() -> bool:
        if record_class in ("wide", VARIED):
            return bool(rng.random() < INTERFERENCE_CHANCE)
        return record_class == "interference"

    tones = ()
    if present():
        tones = tuple(
            (_log_uniform(rng, 30.0, 0.45 * fs), _level(rng, "tone_db"), rng.uniform(0, _TWO_PI))
            for _ in range(int(rng.integers(1, 4)))
        )
    hum = (float(rng.choice((50.0, 60.0))), _level(rng, "hum_db"), int(rng.integers(3, 11)))
    hum = hum if present() else None
    impacts = (
        _level(rng, "impact_rate_per_s"),
        _log_uniform(rng, 1000.0, min(20000.0, 0.4 * fs)),
        _level(rng, "impact_damping"),
        _level(rng, "impact_db"),
    )
    impacts = impacts if present() else None
    runout = present()

    fault = None
    if fault_group is not None:
        fault = FaultParameters(
            group=fault_group,
            planet_index=int(rng.integers(at_speed.planet_groups[fault_group].count)),
            resonance_hz=_log_uniform(rng, 1000.0, min(20000.0, 0.4 * fs)),
            damping_ratio=_uniform(rng, "damping_ratio", record_class),
            impulse_to_mesh_db=_uniform(rng, "impulse_to_mesh_db", record_class),
            second_mate_ratio=_uniform(rng, "second_mate_ratio", record_class),
            scatter_fraction=_uniform(rng, "scatter_fraction", record_class),
            slip_fraction=_uniform(rng, "slip_fraction", record_class),
            amplitude_spread=_uniform(rng, "amplitude_spread", record_class),
            tooth_angle_rad=float(rng.uniform(0, _TWO_PI)),
        )
    resonances = ()
    if record_class == VARIED:  # drawn last, so that the other classes' draws are unchanged
        resonances = tuple(
            (_log_uniform(rng, 500.0, min(20000.0, 0.4 * fs)), _level(rng, "resonance_damping"),
             _level(rng, "resonance_db"))
            for _ in range(int(rng.integers(0, 4)))
        )  # fmt: skip
    return RecordParameters(
        record_class=record_class,
        speed_rpm=speed_rpm,
        fs_hz=fs,
        duration_s=duration,
        sensor_angle_rad=float(rng.uniform(0, _TWO_PI)),
        carrier_phase_rad=float(rng.uniform(0, _TWO_PI)),
        window_concentration=_uniform(rng, "window_concentration", record_class),
        window_floor=_uniform(rng, "window_floor", record_class),
        mesh_amplitudes=amplitudes,
        mesh_phases_rad=phases,
        inner_path_gain=_level(rng, "inner_path_gain"),
        load_share=load_share,
        phase_modulation_rad=_level(rng, "phase_modulation_rad"),
        wander_fraction=wander,
        wander_hz=wander_hz,
        wander_phase_rad=tuple(rng.uniform(0, _TWO_PI, 2)),
        snr_total_db=_uniform(rng, "snr_total_db", record_class),
        seed=int(rng.integers(2**31)),
        fault=fault,
        runout_depth=_level(rng, "runout_depth") if runout else 0.0,
        runout_level_db=_level(rng, "runout_db") if runout else None,
        tones=tones,
        hum=hum,
        impacts=impacts,
        resonances=resonances,
    )


def _mesh_planet_counts(gearset) -> dict[str, int]:
    out = {}
    for stage in gearset.stages.values():
        counts = {g.name: g.count for g in stage.planet_groups}
        for mesh in stage.meshes:
            out[mesh.name] = counts.get(mesh.member_b, counts.get(mesh.member_a))
    return out


def _speed_profile(params: RecordParameters, t: np.ndarray) -> np.ndarray:
    """Φ(t) = ∫ s dt: the time a constant-speed machine would need for the same angle."""
    if params.wander_fraction == 0.0:
        return t.copy()
    wobble = sum(
        np.sin(_TWO_PI * f * t + p)
        for f, p in zip(params.wander_hz, params.wander_phase_rad, strict=True)
    )
    wobble = wobble - wobble.mean()
    s = 1.0 + params.wander_fraction * wobble / np.max(np.abs(wobble))
    dt = t[1] - t[0]
    return np.concatenate(([0.0], np.cumsum(0.5 * (s[1:] + s[:-1])) * dt))


def _window(params: RecordParameters, angle: np.ndarray) -> np.ndarray:
    """What the sensor sees of a planet at ``angle`` (housing frame)."""
    floor = params.window_floor
    cos = np.cos(angle - params.sensor_angle_rad)
    return floor + (1.0 - floor) * np.exp(params.window_concentration * (cos - 1.0))


def _mesh_vibration(params, gearset, phi, carrier_angle) -> np.ndarray:
    kin = gearset.kinematics
    out = np.zeros_like(phi)
    for stage_id, stage in gearset.stages.items():
        f_mesh = kin.mesh_frequency_hz(stage_id)
        mesh_angle = _TWO_PI * f_mesh * phi
        coefficients = np.asarray(params.mesh_amplitudes[stage_id]) * np.exp(
            1j * np.asarray(params.mesh_phases_rad[stage_id])
        )
        groups = {g.name: g for g in stage.planet_groups}
        for mesh in stage.meshes:
            planet = groups.get(mesh.member_b) or groups[mesh.member_a]
            if mesh.kind == "planet_planet":  # the sun-side planet's positions
                planet = groups[mesh.member_a]
            ring_mesh = mesh.kind == "ring_planet"
            teeth = stage.ring_gear.teeth if ring_mesh else stage.sun_gear.teeth
            for n, psi in enumerate(planet.angles_rad):
                where = carrier_angle + psi
                gain = params.load_share[mesh.name][n]
                if ring_mesh:
                    gain = gain * _window(params, where)
                    delay = params.phase_modulation_rad * np.sin(where - params.sensor_angle_rad)
                else:
                    gain = gain * params.inner_path_gain
                    delay = 0.0
                out += gain * _harmonic_sum(mesh_angle + teeth * psi + delay, coefficients)
    return out


def _harmonic_sum(angle: np.ndarray, coefficients: np.ndarray) -> np.ndarray:
    """Σ_k |c_k| cos(k·angle + arg c_k), k = 1…K, by Horner's rule on exp(i·angle)."""
    z = np.exp(1j * angle)
    acc = np.full(angle.shape, coefficients[-1], dtype=complex)
    for c in coefficients[-2::-1]:
        acc = acc * z + c
    return (acc * z).real


def _ringing(t: np.ndarray, times, sizes, resonance_hz: float, damping: float) -> np.ndarray:
    """Impulses of ``sizes`` at ``times`` through a resonance (unit peak of the envelope)."""
    out = np.zeros_like(t)
    fs = 1.0 / (t[1] - t[0])
    omega = _TWO_PI * resonance_hz
    omega_d = omega * math.sqrt(1.0 - damping**2)
    length = int(_RING_DECAY_NEPERS / (damping * omega) * fs) + 1
    for when, size in zip(times, sizes, strict=True):
        start = math.ceil(when * fs)
        if start >= t.size:
            continue
        lag = t[start : start + length] - when
        out[start : start + length] += size * np.exp(-damping * omega * lag) * np.sin(omega_d * lag)
    return out


def _fault_impulses(params, gearset, t, phi, carrier_angle, rng):
    fault = params.fault
    timing = planet_fault_timing(gearset)[fault.group]
    group = gearset.planet_groups[fault.group]
    # The planet's angle relative to the carrier, in revolutions, from the tooth's first
    # contact: contacts at whole revolutions and at interval/period past them.
    revolutions = phi / timing.period_s - fault.tooth_angle_rad / _TWO_PI
    first = np.arange(math.ceil(revolutions[0]), math.floor(revolutions[-1]) + 1)
    second_offset = timing.impulse_interval_s / timing.period_s
    slip = np.cumsum(rng.normal(0.0, fault.slip_fraction, first.size))
    phases = np.concatenate([first + slip, first + slip + second_offset])
    ratio = np.concatenate(
        [np.ones(first.size), np.full(first.size, fault.second_mate_ratio)]
    )  # fmt: skip
    times = np.interp(phases, revolutions, t, left=np.nan, right=np.nan)
    times = times + rng.normal(0.0, fault.scatter_fraction * timing.period_s, times.size)
    keep = np.isfinite(times) & (times >= 0.0)
    times, ratio = times[keep], ratio[keep]
    order = np.argsort(times)
    times, ratio = times[order], ratio[order]
    psi = group.angles_rad[fault.planet_index]
    seen = _window(params, np.interp(times, t, carrier_angle) + psi)
    spread = np.maximum(0.0, 1.0 + fault.amplitude_spread * rng.standard_normal(times.size))
    signal = _ringing(t, times, seen * ratio * spread, fault.resonance_hz, fault.damping_ratio)
    return signal, times


def _rung_by_noise(forcing: np.ndarray, fs: float, resonance_hz: float, damping: float):
    """``forcing`` through a resonance: the two-pole filter whose impulse response is
    :func:`_ringing`'s damped sine."""
    omega = _TWO_PI * resonance_hz
    radius = math.exp(-damping * omega / fs)
    angle = omega * math.sqrt(1.0 - damping**2) / fs
    poles = [1.0, -2.0 * radius * math.cos(angle), radius**2]
    return scipy.signal.lfilter([0.0, math.sin(angle)], poles, forcing)


def _interference(params, gearset, t, phi, mesh_power, rng) -> np.ndarray:
    fs = params.fs_hz
    parts = []
    for frequency, level_db, phase in params.tones:
        tone = np.cos(_TWO_PI * frequency * t + phase)
        parts.append((tone, level_db))
    if params.hum is not None:
        mains, level_db, count = params.hum
        harmonics = [h for h in range(1, count + 1) if h * mains < 0.45 * fs]
        # odd harmonics dominate in mains hum (transformer and rectifier loads)
        hum = sum(
            (1.0 if h % 2 else 0.3) / h * np.cos(_TWO_PI * h * mains * t + rng.uniform(0, _TWO_PI))
            for h in harmonics
        )
        parts.append((hum, level_db))
    if params.impacts is not None:
        rate, resonance, damping, level_db = params.impacts
        count = rng.poisson(rate * params.duration_s)
        times = np.sort(rng.uniform(0.0, params.duration_s, count))
        sizes = rng.lognormal(0.0, 0.7, count)
        if count:
            parts.append((_ringing(t, times, sizes, resonance, damping), level_db))
    if params.runout_level_db is not None:
        shaft_hz = abs(gearset.kinematics.members[gearset.spec.operating.input].speed_hz)
        lines = np.cos(_TWO_PI * shaft_hz * phi) + 0.5 * np.cos(2 * _TWO_PI * shaft_hz * phi + 1)
        parts.append((lines, params.runout_level_db))
    for frequency, damping, level_db in params.resonances:
        parts.append((_rung_by_noise(rng.standard_normal(t.size), fs, frequency, damping),
                      level_db))  # fmt: skip
    out = np.zeros_like(t)
    for part, level_db in parts:
        power = np.mean(part**2)
        if power > 0:
            out += part * math.sqrt(mesh_power * 10 ** (level_db / 10) / power)
    return out


def synthesize(params: RecordParameters, gearset) -> SyntheticRecord:
    """The record of ``params`` on ``gearset`` (at any speed: ``params.speed_rpm`` is used)."""
    at_speed = gearset.with_operating(input_speed_rpm=params.speed_rpm)
    rng = np.random.default_rng(params.seed)
    n = round(params.duration_s * params.fs_hz)
    t = np.arange(n) / params.fs_hz
    phi = _speed_profile(params, t)
    carrier = gearset.stages[sorted(gearset.stages)[0]].carrier
    carrier_hz = at_speed.kinematics.members[carrier].speed_hz
    carrier_angle = params.carrier_phase_rad + _TWO_PI * carrier_hz * phi

    mesh = _mesh_vibration(params, at_speed, phi, carrier_angle)
    if params.runout_depth:
        shaft_hz = at_speed.kinematics.members[at_speed.spec.operating.input].speed_hz
        mesh *= 1.0 + params.runout_depth * np.cos(_TWO_PI * shaft_hz * phi + 0.3)
    mesh_power = float(np.mean(mesh**2))

    impulses, times = np.zeros_like(t), np.empty(0)
    if params.fault is not None:
        impulses, times = _fault_impulses(params, at_speed, t, phi, carrier_angle, rng)
        impulses *= math.sqrt(
            mesh_power * 10 ** (params.fault.impulse_to_mesh_db / 10) / np.mean(impulses**2)
        )
    interference = _interference(params, at_speed, t, phi, mesh_power, rng)
    clean = mesh + impulses + interference
    noise_power = float(np.mean(clean**2)) / 10 ** (params.snr_total_db / 10)
    noise = rng.normal(0.0, math.sqrt(noise_power), n)
    measured_noise = float(np.mean(noise**2))
    snr_total = 10 * math.log10(np.mean(clean**2) / measured_noise)
    snr_impulse = None
    if params.fault is not None:
        snr_impulse = 10 * math.log10(np.mean(impulses**2) / measured_noise)
    return SyntheticRecord(
        x=clean + noise,
        fs_hz=params.fs_hz,
        gearset=at_speed,
        params=params,
        parts={"mesh": mesh, "impulses": impulses, "interference": interference, "noise": noise},
        snr_total_db=snr_total,
        snr_impulse_db=snr_impulse,
        impulse_times_s=times,
    )


def outcome(diagnosis, record: SyntheticRecord) -> str:
    """Score a diagnosis of ``record``.

    Damaged records: ``"correct"`` (damaged, right stage and planet group), ``"stage_only"``
    (right stage, gear left open), ``"unlocated"`` (damaged, neither stage nor gear named),
    ``"wrong_gear"`` (a stage or gear named that is not the damaged one), ``"missed"`` (said
    healthy). Healthy records: ``"healthy"`` or ``"false_alarm"``. A record the diagnosis
    refuses (``DiagnosisError``) is ``"no_verdict"`` (see :func:`trial`).
    """
    if record.fault_group is None:
        return "healthy" if diagnosis.verdict == "healthy" else "false_alarm"
    if diagnosis.verdict == "healthy":
        return "missed"
    wrong_stage = diagnosis.stage is not None and diagnosis.stage != record.fault_stage
    wrong_member = diagnosis.member is not None and diagnosis.member != record.fault_group
    if wrong_stage or wrong_member:
        return "wrong_gear"
    if diagnosis.member is None:
        return "stage_only" if diagnosis.stage is not None else "unlocated"
    return "correct"


@dataclass(frozen=True)
class Trial:
    """One drawn record diagnosed: what it was, both SNRs, and the outcome."""

    gearset_name: str
    record_class: str
    fault_group: str | None
    snr_total_db: float
    snr_impulse_db: float | None
    outcome: str
    named: tuple[str | None, str | None, float]  # the diagnosis' stage, gear, confidence
    params: RecordParameters = field(repr=False)
    facts: dict = field(default_factory=dict, repr=False)  # ``facts(diagnosis)`` if asked


def trial(
    rng: np.random.Generator,
    gearset,
    record_class: str,
    *,
    fault_group: str | None,
    preprocess=None,
    facts=None,
) -> Trial:
    """Draw a record, diagnose it (``epicycle.diagnose`` with the gear set at the record's
    mean speed, no tacho, no baseline; after ``preprocess(x, fs)`` if given) and score it.

    ``facts``, a function of the diagnosis returning a dict, says what else of it to keep
    (the diagnosis itself holds the record: too much to keep for hundreds of draws)."""
    params = draw_parameters(rng, gearset, record_class, fault_group=fault_group)
    record = synthesize(params, gearset)
    x = record.x if preprocess is None else preprocess(record.x, record.fs_hz)
    try:
        result = diagnose(x, record.fs_hz, record.gearset)
    except DiagnosisError as exc:
        # refused (no mesh lines to stand on, a speed the lines contradict): no verdict
        return Trial(
            gearset.name, record_class, fault_group, record.snr_total_db, record.snr_impulse_db,
            "no_verdict", (None, None, 0.0), params, {"refused": str(exc)},
        )  # fmt: skip
    return Trial(
        gearset.name, record_class, fault_group, record.snr_total_db, record.snr_impulse_db,
        outcome(result, record), (result.stage, result.member, result.confidence), params,
        {} if facts is None else facts(result),
    )  # fmt: skip
