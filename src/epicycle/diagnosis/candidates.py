"""What a damaged gear of a gear set would show: the candidates a diagnosis weighs.

Every gear is a candidate: each sun, each ring, each planet group, each fixed-axis gear;
and every defect location of every rolling bearing. A signature comes from the gear set's
kinematics and geometry, never from a table:

* the fault characteristic frequency with which the damaged tooth meets its mating gears
  (the envelope shows its harmonics, the spectrum shows it as sidebands of the mesh
  harmonics of the stage the gear works in);
* for a planet, the two impulses a damaged tooth makes per planet revolution, one in each
  mesh, a fixed interval apart (Li et al. 2017, eqs. 12–17): the interval is what tells
  planet groups of one stage apart when they share a fault frequency;
* for a fixed-axis gear, its shaft: the fault comb sits at the shaft rate (times the
  number of gears it meshes, for an idler), the sidebands around its stage's mesh, and
  a time-synchronous average over its shaft's revolutions (at ``shaft_hz`` of a record
  order-tracked on the input shaft) shows the damaged tooth once per revolution;
* for a bearing, the defect frequency (BPFO, BPFI or 2 × BSF; see
  :mod:`epicycle.gearset.bearings`) and the rates that modulate it: the defect's speed
  through the load zone and, for a planet bearing, the carrier rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "Candidate",
    "candidates",
    "harmonic_gaps_hz",
    "healthy_envelope_lines_hz",
    "resolving_duration_s",
    "shaft_order_lines_hz",
    "told_apart",
]

CandidateKind = Literal["sun", "ring", "planet", "gear", "bearing"]
_DEFECTS = ("outer", "inner", "element")
# Frequency bins needed between two fault frequencies for the envelope to tell them apart
# (a Hann-windowed line spreads over ±2 bins; its peak is resolved from a neighbour 2 bins
# away). Fault frequencies closer than SAME_FREQUENCY_HZ are one frequency at any length.
RESOLVING_BINS = 2.0
SAME_FREQUENCY_HZ = 1e-9


@dataclass(frozen=True)
class Candidate:
    """A gear that may be damaged, and what its damage would look like.

    Attributes
    ----------
    member
        Member or planet-group name (``"s1"``, ``"r"``, ``"p2r"``, ``"g2"``);
        ``"<ring>.<stage>"`` for one toothed section of a ring whose sections differ in
        fault frequency; ``"<bearing>.<defect>"`` for a bearing (``"pl.outer"``).
    kind
        ``"sun"``, ``"ring"``, ``"planet"``, ``"gear"`` (fixed axis) or ``"bearing"``.
    stages
        Stages whose meshes the gear works in (a ring shared by two stages is in both);
        for a bearing, the stages of the gears it carries.
    mesh_hz
        Mesh frequency of each of those stages: the carriers of the gear's sidebands.
    fault_hz
        Fault characteristic frequency (Hz): how often one damaged tooth meets a mating
        gear (planet: once per revolution relative to the carrier, in each of its meshes).
    interval_s, period_s
        For a planet: the time between the damaged tooth's pitch-point contacts in its
        two meshes (the shorter gap; the paper's t_sr, t_sp, t_rp) and the planet period
        relative to the carrier. ``None`` for suns and rings; the interval (and
        ``impulse_interval_s``, ``meshes``, ``contact_s``) also for a planet of a
        description without the involute geometry (tooth counts only).
    impulse_interval_s
        For a planet: the time between the starts of those contacts, where a missing
        tooth's two impulses sit
        (:attr:`epicycle.gearset.timing.PlanetFaultTiming.impulse_interval_s`).
    meshes
        For a planet, the two meshes in the order the tooth meets them across the
        shorter gap.
    contact_s
        For a planet: the longer of the damaged tooth's two contact durations (contact
        ratio times mesh period). A strike lasts that long (the tooth's contact start and
        end both disturb the mesh), so two impulses closer than that are one strike, never
        a pair.
    shaft, shaft_hz, shaft_order
        For a fixed-axis gear: the shaft (or member) it turns with, its speed |f| (Hz) and
        its speed over the input member's (signed): a record order-tracked on the input
        shaft is averaged over the gear's shaft with a period of 1 / ``shaft_hz``.
    defect
        For a bearing: ``"outer"``, ``"inner"`` (race) or ``"element"``.
    modulation_hz
        For a bearing: the rates that amplitude-modulate the defect's impulses as a fixed
        sensor sees them (:meth:`epicycle.gearset.bearings.BearingFrequencies.modulation_hz`);
        the envelope shows them as sidebands of the defect frequency.
    passing_hz
        For a planet: how often it passes a sensor fixed to the housing (its carrier's
        speed; 0 for a held carrier). The sensor sees the damaged tooth's impulses through
        that passing, so the envelope carries the fault lines with sidebands
        k·f_fault ± m·passing_hz (McFadden & Smith 1985; Feng & Zuo 2012). ``None`` for
        suns and rings.
    """

    member: str
    kind: CandidateKind
    stages: tuple[str, ...]
    mesh_hz: tuple[float, ...]
    fault_hz: float
    interval_s: float | None = None
    period_s: float | None = None
    impulse_interval_s: float | None = None
    meshes: tuple[str, ...] = ()
    contact_s: float | None = None
    shaft: str | None = None
    shaft_hz: float | None = None
    shaft_order: float | None = None
    defect: Literal["outer", "inner", "element"] | None = None
    modulation_hz: tuple[float, ...] = ()
    passing_hz: float | None = None


def candidates(gearset) -> tuple[Candidate, ...]:
    """Every gear of ``gearset`` that a diagnosis can name, with its fault signature."""
    frequencies = gearset.fault_frequencies_hz
    mesh_hz = {sid: s.mesh_frequency_hz for sid, s in gearset.kinematics.stages.items()}
    # The damaged tooth's timing needs the involute geometry; with tooth counts only a
    # planet is known by its fault frequency and period alone.
    timing = gearset.planet_fault_timing if gearset.has_geometry else {}
    out: list[Candidate] = []
    central: dict[str, list[str]] = {}
    for sid, stage in gearset.stages.items():
        central.setdefault(stage.sun, []).append(sid)
        central.setdefault(stage.ring, []).append(sid)
        for group in stage.planet_groups:
            t = timing.get(group.name)
            signature = (
                {
                    "interval_s": t.interval_s,
                    "period_s": t.period_s,
                    "impulse_interval_s": t.impulse_interval_s,
                    "meshes": t.meshes,
                    "contact_s": max(t.contact_mesh_periods) * t.mesh_period_s,
                }
                if t is not None
                else {"period_s": 1.0 / frequencies[group.name]}
            )
            out.append(
                Candidate(
                    member=group.name,
                    kind="planet",
                    stages=(sid,),
                    mesh_hz=(mesh_hz[sid],),
                    fault_hz=frequencies[group.name],
                    passing_hz=abs(gearset.kinematics.members[stage.carrier].speed_hz),
                    **signature,
                )
            )
    rings = {stage.ring for stage in gearset.stages.values()}
    for member, sids in central.items():
        kind = "ring" if member in rings else "sun"
        if member in frequencies:
            shared = [(member, tuple(sids))]
        else:
            # a gear whose toothed sections have different fault frequencies (a ring
            # shared by stages with different planet counts) is one candidate per section
            shared = [(f"{member}.{sid}", (sid,)) for sid in sids]
        for name, where in shared:
            out.append(
                Candidate(
                    member=name,
                    kind=kind,
                    stages=where,
                    mesh_hz=tuple(mesh_hz[s] for s in where),
                    fault_hz=frequencies[name],
                )
            )
    out += _fixed_axis_gears(gearset, frequencies)
    out += _bearings(gearset)
    return tuple(out)


def _fixed_axis_gears(gearset, frequencies: dict[str, float]) -> list[Candidate]:
    kin = gearset.kinematics
    input_speed = gearset.spec.operating.input_speed
    out = []
    for sid, stage in gearset.parallel_stages.items():
        mesh = kin.parallel_stages[sid].mesh_frequency_hz
        for gear in stage.train:
            speed = kin.members[gear].speed_rad_s
            out.append(
                Candidate(
                    member=gear,
                    kind="gear",
                    stages=(sid,),
                    mesh_hz=(mesh,),
                    fault_hz=frequencies[gear],
                    shaft=gearset.body_of(gear),
                    shaft_hz=abs(kin.members[gear].speed_hz),
                    shaft_order=speed / input_speed,
                )
            )
    return out


def _carried_stages(gearset, host: str) -> tuple[str, ...]:
    """The stages of the gears a bearing on ``host`` carries (a body, or a planet group)."""
    if host in gearset.planet_groups:
        return (gearset.planet_groups[host].stage,)
    members = set(gearset.shaft_members(host))
    stages = [sid for sid, s in gearset.stages.items() if members & {s.sun, s.ring, s.carrier}]
    stages += [sid for sid, s in gearset.parallel_stages.items() if members & set(s.gears)]
    return tuple(stages)


def _bearings(gearset) -> list[Candidate]:
    kin = gearset.kinematics
    still_hz = 1e-9 * abs(gearset.spec.operating.input_speed) / math.tau  # round-off of 0
    out = []
    for name, bearing in gearset.bearings.items():
        f = kin.bearings[name]
        if f.relative_hz <= still_hz:
            # its races stand still relative to each other at this operating point (a
            # bearing of the held member): a defect on it makes no impulses to look for
            continue
        stages = _carried_stages(gearset, bearing.on)
        mesh_hz = tuple(kin.mesh_frequency_hz(sid) for sid in stages)
        for defect in _DEFECTS:
            out.append(
                Candidate(
                    member=f"{name}.{defect}",
                    kind="bearing",
                    stages=stages,
                    mesh_hz=mesh_hz,
                    fault_hz=f.defect_hz(defect),
                    defect=defect,
                    modulation_hz=f.modulation_hz(defect),
                )
            )
    return out


def healthy_envelope_lines_hz(gearset, up_to_hz: float, *, harmonics: int = 10) -> list[float]:
    """Envelope lines a healthy gear set makes by itself, up to ``up_to_hz``.

    The envelope of a healthy compound set beats at the differences of the stages' mesh
    harmonics, |a·f_i − b·f_j| (li2017: multiples of 182 − 168 = 14 Hz), and at multiples
    of each mesh frequency; a sensor that planets pass also sees the planet-pass
    frequency N·f_carrier of each stage and its harmonics. A fault harmonic that falls on
    one of these lines is no evidence of damage by itself.
    """
    kin = gearset.kinematics
    meshes = [s.mesh_frequency_hz for s in kin.all_stages.values()]
    lines: set[float] = set()
    for i, fi in enumerate(meshes):
        lines.update(k * fi for k in range(1, harmonics + 1))
        for fj in meshes[i + 1 :]:
            lines.update(
                abs(a * fi - b * fj)
                for a in range(1, harmonics + 1)
                for b in range(1, harmonics + 1)
            )
    for stage in gearset.stages.values():
        carrier_hz = abs(kin.members[stage.carrier].speed_hz)
        passing = stage.planet_count * carrier_hz
        if passing > 0:
            lines.update(k * passing for k in range(1, int(up_to_hz / passing) + 1))
    return sorted(f for f in lines if 0.0 < f <= up_to_hz)


def shaft_order_lines_hz(
    gearset, up_to_hz: float, *, orders: int = 3, besides: str | None = None
) -> list[float]:
    """The first ``orders`` harmonics of every rotating member's speed, up to ``up_to_hz``.

    Measured envelopes often carry the low shaft orders (unbalance, misalignment, runout:
    1×, 2×, 3×); higher orders of a slow shaft are too dense to single out. They are
    listed apart from :func:`healthy_envelope_lines_hz` because a fault harmonic is taken
    for one only when the two coincide within the speed uncertainty, not within the
    frequency resolution: li2017's p1 fault frequency, 8 Hz, is 0.8 % from the ring's speed,
    7.93 Hz, and must stay a fault frequency. ``besides`` names a body (shaft or member)
    whose orders are left out: those of the shaft a gear is on are its own fault lines.
    """
    lines: set[float] = set()
    own = () if besides is None else gearset.shaft_members(besides)
    for name, member in gearset.kinematics.members.items():
        if name in own:
            continue
        speed = abs(member.speed_hz)
        if speed > 0:
            lines.update(k * speed for k in range(1, orders + 1) if k * speed <= up_to_hz)
    return sorted(lines)


def harmonic_gaps_hz(fault_hz: float, neighbours_hz: NDArray, harmonics: int) -> NDArray:
    """How far each harmonic k·``fault_hz`` (k = 1…``harmonics``) lies from the nearest of
    ``neighbours_hz`` (Hz; infinite with none), e.g. the lines of
    :func:`healthy_envelope_lines_hz`. The gap is kinematic: a speed other than the one
    stated moves every line by the same factor, so a record of length T shows the two
    lines apart when the gap spans a few bins of 1/T, however close they are.

    >>> harmonic_gaps_hz(10.0, np.array([10.5, 29.0]), 3).round(2).tolist()
    [0.5, 9.0, 1.0]
    """
    lines = fault_hz * np.arange(1, harmonics + 1)
    neighbours = np.sort(np.asarray(neighbours_hz, dtype=float))
    if neighbours.size == 0:
        return np.full(harmonics, np.inf)
    # the nearest neighbour of each line is one of the two it falls between
    at = np.searchsorted(neighbours, lines)
    below = np.abs(lines - neighbours[np.clip(at - 1, 0, neighbours.size - 1)])
    above = np.abs(neighbours[np.clip(at, 0, neighbours.size - 1)] - lines)
    return np.minimum(below, above)


def resolving_duration_s(a_hz: float, b_hz: float) -> float:
    """Shortest record (s) whose envelope tells the fault frequencies ``a_hz`` and ``b_hz``
    apart: ``RESOLVING_BINS`` frequency bins of 1/T between them; infinite for one
    frequency (closer than ``SAME_FREQUENCY_HZ``).

    >>> round(resolving_duration_s(8.0, 8.0 + 2.0 / 3.0), 9), resolving_duration_s(7.5, 7.5)
    (3.0, inf)
    """
    gap = abs(a_hz - b_hz)
    return math.inf if gap < SAME_FREQUENCY_HZ else RESOLVING_BINS / gap


def told_apart(a_hz: float, b_hz: float, n_samples: int, fs: float) -> bool:
    """Whether a record of ``n_samples`` at ``fs`` tells two fault frequencies apart: it has
    the samples :func:`resolving_duration_s` asks for, rounded (a record simulated of
    exactly that length has ``round(T·fs)`` samples, which can fall a fraction of a sample
    short of T).

    >>> told_apart(8.0, 8.0 + 2.0 / 3.0, 3 * 5120, 5120.0)
    True
    >>> told_apart(8.0, 8.0 + 2.0 / 3.0, 2 * 5120, 5120.0), told_apart(7.5, 7.5, 10**9, 5120.0)
    (False, False)
    """
    need = resolving_duration_s(a_hz, b_hz)
    return math.isfinite(need) and n_samples >= round(need * fs)
