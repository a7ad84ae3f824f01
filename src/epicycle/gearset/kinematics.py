"""Speeds, torques, mesh frequencies and fault frequencies of a gear set.

Relative to the carrier c of its stage, every mesh a–b obeys the Willis relation
z_a ω'_a = −σ z_b ω'_b with ω' = ω − ω_c and σ = +1 for an external mesh, −1 for an
internal one. With the fixed member at rest and the input member at its speed, the
speeds of all central members and planet groups follow from one linear system,
solved here for any arrangement (not for one layout). Its coefficients are tooth counts,
so it is solved exactly, in rational arithmetic: a held member turns at exactly 0, a set
left free or locked is told by its exact rank and consistency, never by a tolerance.

Torques follow from equilibrium of each stage: for a stage with Willis ratio
i₀ = ω'_sun / ω'_ring the external torques on sun, ring and carrier are
(T, −i₀ T, (i₀ − 1) T), since Σ T ω' = 0 (no power is lost in the carrier frame)
and Σ T = 0. Members shared between stages (a common ring or carrier) add their
stages' torques; a free member takes none; the output member takes the load.

Fault characteristic frequencies are those of a local tooth fault (McFadden & Smith
1985; Feng & Zuo 2012; Li et al. 2017, Table 2): f_m / z_p for a planet, and
N f_m / z for a sun or ring section meshing N planets.

Fixed-axis stages add one row per mesh, z_a ω_a + z_b ω_b = 0 (two external gears on
fixed axes turn opposite ways), and shafts one row per member after the first,
ω_m = ω_first. A fixed-axis gear's tooth fault meets a mate once per revolution for each
gear it meshes: its fault frequency is its shaft rate (twice that for an idler). A
fixed-axis train of n meshes takes (1, 0, …, 0, −(−1)ⁿ z_n/z_0) T from its gears (idlers
carry no net torque; Σ T ω = 0); the members of one shaft balance together.

Every mesh also has its hunting-tooth and assembly-phase frequencies (Randall,
*Vibration-based Condition Monitoring*, 2011, §2.2.1): with N_A = gcd(z_a, z_b) assembly
phases, a tooth meets the same N_A / z_b-th of its mate's teeth, each phase recurring at
f_m / N_A, and a given tooth pair meets again at the hunting-tooth frequency
f_m N_A / (z_a z_b) = f_m / lcm(z_a, z_b). For a planetary mesh f_m is the stage's mesh
frequency (in the carrier frame).

Bearing frequencies follow from the speeds of the bodies each race is fixed to
(:mod:`epicycle.gearset.bearings`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

from epicycle.gearset.bearings import HOUSING, BearingFrequencies, bearing_frequencies
from epicycle.gearset.errors import GearSetError, Problem

__all__ = [
    "Kinematics",
    "MemberMotion",
    "MeshFrequencies",
    "ParallelStageKinematics",
    "ShaftMotion",
    "StageKinematics",
    "solve_kinematics",
]

_TWO_PI = 2.0 * math.pi

#: An exact number: the systems of speeds and torques hold tooth counts and their ratios.
_Exact = int | Fraction


@dataclass(frozen=True)
class MemberMotion:
    """Speed and external torque of a member or planet group.

    Attributes
    ----------
    speed_rad_s
        Absolute angular speed (counter-clockwise positive).
    speed_rel_carrier_rad_s
        Speed relative to the carrier of its stage (0 for a carrier).
    torque_nm
        External torque on the member at steady state (drive, reaction or load);
        0 for planets and free members.
    """

    speed_rad_s: float
    speed_rel_carrier_rad_s: float
    torque_nm: float

    @property
    def speed_hz(self) -> float:
        return self.speed_rad_s / _TWO_PI

    @property
    def speed_rel_carrier_hz(self) -> float:
        return self.speed_rel_carrier_rad_s / _TWO_PI

    @property
    def speed_rpm(self) -> float:
        return self.speed_rad_s * 60.0 / _TWO_PI


@dataclass(frozen=True)
class StageKinematics:
    """Mesh frequency, Willis ratio and power flow of one stage.

    Attributes
    ----------
    mesh_frequency_hz
        Tooth-mesh frequency f_m = z |ω'| / 2π, the same at every mesh of the stage.
    willis_ratio
        i₀ = ω'_sun / ω'_ring (−z_r/z_s for a simple stage, +z_r/z_s for meshed planets).
    sun_torque_nm
        External torque the stage takes from its sun.
    relative_power_w
        Power the sun passes into the planets in the carrier frame.
    sun_drives_in_carrier_frame
        True when, seen from the carrier, the sun drives the planets and the ring is
        driven; this decides which tooth flanks carry the load (known at zero load too).
    """

    mesh_frequency_hz: float
    willis_ratio: float
    sun_torque_nm: float
    relative_power_w: float
    sun_drives_in_carrier_frame: bool

    @property
    def mesh_period_s(self) -> float:
        return 1.0 / self.mesh_frequency_hz


@dataclass(frozen=True)
class MeshFrequencies:
    """Tooth-mesh, assembly-phase and hunting-tooth frequencies of one mesh (Hz).

    Attributes
    ----------
    stage
        The stage of the mesh.
    teeth
        Tooth counts (z_a, z_b) of its two gears.
    mesh_hz
        Tooth-mesh frequency (for a planetary mesh, in the carrier frame).
    assembly_phases
        N_A = gcd(z_a, z_b): the number of distinct ways the teeth of the pair meet.
    assembly_phase_hz
        f_m / N_A: how often the same assembly phase recurs.
    hunting_tooth_hz
        f_m / lcm(z_a, z_b): how often a given pair of teeth meets again.
    """

    stage: str
    teeth: tuple[int, int]
    mesh_hz: float
    assembly_phases: int
    assembly_phase_hz: float
    hunting_tooth_hz: float


@dataclass(frozen=True)
class ParallelStageKinematics:
    """Mesh frequency, speed ratio and torque of one fixed-axis stage.

    Attributes
    ----------
    mesh_frequency_hz
        f_m = z |f|, the same at every mesh of the train.
    ratio
        Speed of the first gear over the speed of the last (signed).
    first_gear_torque_nm
        External torque the stage takes from its first gear.
    """

    mesh_frequency_hz: float
    ratio: float
    first_gear_torque_nm: float

    @property
    def mesh_period_s(self) -> float:
        return 1.0 / self.mesh_frequency_hz


@dataclass(frozen=True)
class ShaftMotion:
    """Speed of a shaft, the external torque on it and the torque it transmits.

    Attributes
    ----------
    speed_rad_s
        The shaft's speed (rad/s, signed as the members' speeds).
    torque_nm
        External torque on the shaft (N·m): its drive, reaction or load, signed as the
        members' torques (a load opposes the rotation); 0 for a shaft between two stages.
    transmitted_torque_nm
        The torque the shaft carries between its members and its external drive or load
        (N·m, a magnitude, ≥ 0): what the members that take power from their stages pass
        on to those that give it to theirs, or to the load (the power it carries over its
        speed).
    """

    speed_rad_s: float
    torque_nm: float
    transmitted_torque_nm: float = 0.0

    @property
    def speed_hz(self) -> float:
        return self.speed_rad_s / _TWO_PI

    @property
    def speed_rpm(self) -> float:
        return self.speed_rad_s * 60.0 / _TWO_PI


@dataclass(frozen=True)
class Kinematics:
    """Speeds, torques and characteristic frequencies of a gear set at one operating point.

    ``stages`` holds the planetary stages, ``parallel_stages`` the fixed-axis ones;
    ``meshes`` every mesh of both, ``shafts`` every shaft, ``bearings`` every bearing.
    """

    members: dict[str, MemberMotion]
    stages: dict[str, StageKinematics]
    fault_frequencies_hz: dict[str, float]
    ratio: float
    parallel_stages: dict[str, ParallelStageKinematics] = field(default_factory=dict)
    meshes: dict[str, MeshFrequencies] = field(default_factory=dict)
    shafts: dict[str, ShaftMotion] = field(default_factory=dict)
    bearings: dict[str, BearingFrequencies] = field(default_factory=dict)

    @property
    def all_stages(self) -> dict[str, StageKinematics | ParallelStageKinematics]:
        """Every stage's kinematics, planetary then fixed-axis (each has its
        ``mesh_frequency_hz``)."""
        return {**self.stages, **self.parallel_stages}

    def mesh_frequency_hz(self, stage: str) -> float:
        if stage in self.parallel_stages:
            return self.parallel_stages[stage].mesh_frequency_hz
        return self.stages[stage].mesh_frequency_hz


def _stage_ratio(stage) -> Fraction:
    """Willis ratio ω'_sun/ω'_ring, exactly, from the tooth counts along the sun-to-ring
    chain."""
    ratio = Fraction(1)
    for mesh in stage.meshes:
        # Walk from the sun outwards: ω'_next / ω'_prev = −σ z_prev / z_next, σ = ±1.
        z_a, z_b = mesh.teeth
        if mesh.kind == "ring_planet":
            prev, nxt, sigma = z_b, z_a, -1
        else:
            prev, nxt, sigma = z_a, z_b, 1
        ratio *= Fraction(-sigma * prev, nxt)
    return 1 / ratio


def _row_reduce(
    rows: list[list[_Exact]], rhs: list[_Exact]
) -> tuple[list[list[_Exact]], list[_Exact], bool]:
    """Gauss–Jordan elimination of ``rows · x = rhs`` in exact arithmetic.

    Returns the nonzero rows of the reduced row echelon form (as many as the rank), their
    right-hand sides, and whether the equations are consistent (no row reduced to
    0 = nonzero). Entries may be ints or fractions; a row of a gear set holds two or three
    nonzero ones, and only those are worked on.
    """
    table = [[*row, b] for row, b in zip(rows, rhs, strict=True)]
    n = len(table[0]) - 1
    rank = 0
    for col in range(n):
        pivot = next((i for i in range(rank, len(table)) if table[i][col]), None)
        if pivot is None:
            continue
        table[rank], table[pivot] = table[pivot], table[rank]
        lead_row = table[rank]
        lead = Fraction(lead_row[col])
        nonzero = [j for j, v in enumerate(lead_row) if v]
        for j in nonzero:
            lead_row[j] /= lead
        for i, row in enumerate(table):
            if i != rank and row[col]:
                factor = row[col]
                for j in nonzero:
                    row[j] -= factor * lead_row[j]
        rank += 1
    consistent = not any(row[-1] for row in table[rank:])
    return [row[:-1] for row in table[:rank]], [row[-1] for row in table[:rank]], consistent


def _solve_exactly(
    rows: list[list[_Exact]], rhs: list[_Exact]
) -> tuple[int, list[Fraction] | None]:
    """The rank of ``rows`` and the least-norm solution x of ``rows · x = rhs``, exactly;
    ``None`` for x if the equations contradict each other.

    Examples
    --------
    >>> _solve_exactly([[1, 1]], [2])
    (1, [Fraction(1, 1), Fraction(1, 1)])
    >>> _solve_exactly([[1], [2]], [1, 1])
    (1, None)
    >>> _solve_exactly([[2, 0], [1, 3], [0, 3]], [2, 4, 3])
    (2, [Fraction(1, 1), Fraction(1, 1)])
    """
    reduced, values, consistent = _row_reduce(rows, rhs)
    rank, n = len(reduced), len(rows[0])
    if not consistent:
        return rank, None
    if rank == n:  # the reduced rows are the identity: the one solution
        return rank, [Fraction(v) for v in values]
    # x = Rᵀ y with (R Rᵀ) y = d: the solution in the row space of R, the least-norm one.
    gram = [[sum(a * b for a, b in zip(r, s, strict=True)) for s in reduced] for r in reduced]
    _, y, _ = _row_reduce(gram, values)
    return rank, [sum((r[j] * yi for r, yi in zip(reduced, y, strict=True)), Fraction(0))
                  for j in range(n)]  # fmt: skip


def solve_kinematics(gearset) -> Kinematics:
    """Solve speeds and torques of ``gearset`` at its operating condition.

    Raises
    ------
    GearSetError
        If the operating condition leaves the set free to move (too few constraints),
        locks it, or the output does not turn.
    """
    op = gearset.spec.operating
    centrals = list(gearset.spec.members)
    groups = list(gearset.planet_groups)
    unknowns = centrals + groups
    index = {name: i for i, name in enumerate(unknowns)}
    n = len(unknowns)
    fixed_members = [gearset.member_of(name) for name in op.fixed_members]
    input_member = gearset.member_of(op.input_members[0])
    output_member = gearset.member_of(op.output)

    # Solved for a unit input speed, scaled at the end: the solution is a ratio of integers.
    rows: list[list[_Exact]] = []
    rhs: list[_Exact] = []
    zero, one = 0, 1

    def new_row() -> list[_Exact]:
        return [zero] * n

    for stage in gearset.stages.values():
        c = index[stage.carrier]
        for mesh in stage.meshes:
            sigma = -1 if mesh.internal else 1
            row = new_row()
            ia, ib = index[mesh.member_a], index[mesh.member_b]
            z_a, z_b = mesh.teeth
            row[ia] += z_a
            row[ib] += sigma * z_b
            row[c] -= z_a + sigma * z_b
            rows.append(row)
            rhs.append(zero)
    for pstage in gearset.parallel_stages.values():
        for pmesh in pstage.meshes:
            row = new_row()
            row[index[pmesh.gear_a]] += pmesh.teeth_a
            row[index[pmesh.gear_b]] += pmesh.teeth_b
            rows.append(row)
            rhs.append(zero)
    for shaft in gearset.shafts.values():
        for member in shaft.members[1:]:
            row = new_row()
            row[index[member]] = one
            row[index[shaft.members[0]]] = -one
            rows.append(row)
            rhs.append(zero)
    for name in fixed_members:
        row = new_row()
        row[index[name]] = one
        rows.append(row)
        rhs.append(zero)
    row = new_row()
    row[index[input_member]] = one
    rows.append(row)
    rhs.append(one)

    rank, ratios = _solve_exactly(rows, rhs)
    if rank < n:
        free = n - rank
        raise GearSetError(
            [
                Problem(
                    ("operating", "fixed"),
                    f"with {', '.join(op.fixed_members) or 'nothing'} fixed and "
                    f"{op.input_members[0]} driven the gear set still has {free} free "
                    "degree(s) of freedom; fix or couple another member",
                )
            ],
            gearset.source,
        )
    if ratios is None:
        raise GearSetError(
            [
                Problem(
                    ("operating", "fixed"),
                    f"holding {', '.join(op.fixed_members)} locks the gear set: "
                    f"{op.input_members[0]} cannot turn",
                )
            ],
            gearset.source,
        )
    # Each speed is the exact one rounded once: a held member reads exactly 0, the
    # input member exactly its speed.
    input_speed = Fraction(op.input_speed)
    speed = {name: float(ratios[index[name]] * input_speed) for name in unknowns}
    carrier_of: dict[str, str] = {}
    for stage in gearset.stages.values():
        for name in (stage.sun, stage.ring, *(g.name for g in stage.planet_groups)):
            carrier_of.setdefault(name, stage.carrier)
        carrier_of[stage.carrier] = stage.carrier

    omega_out = speed[output_member]
    if abs(omega_out) < 1e-12 * abs(op.input_speed):
        raise GearSetError(
            [Problem(("operating", "output"), f"the output member {op.output!r} does not turn")],
            gearset.source,
        )

    torques, sun_torques, sun_drives = _solve_torques(gearset, omega_out)

    members = {
        name: MemberMotion(
            speed[name],
            # a member in no planetary stage (a fixed-axis gear) has no carrier: its speed
            # relative to the housing is its speed
            speed[name] - (speed[carrier_of[name]] if name in carrier_of else 0.0),
            torques.get(name, 0.0),
        )
        for name in unknowns
    }
    stages: dict[str, StageKinematics] = {}
    faults: dict[str, float] = {}
    ring_faults: dict[str, list[tuple[str, float]]] = {}
    for sid, stage in gearset.stages.items():
        rel_sun = members[stage.sun].speed_rel_carrier_rad_s
        f_mesh = stage.sun_teeth * abs(rel_sun) / _TWO_PI
        stages[sid] = StageKinematics(
            mesh_frequency_hz=f_mesh,
            willis_ratio=float(_stage_ratio(stage)),
            sun_torque_nm=sun_torques[sid],
            relative_power_w=sun_torques[sid] * rel_sun,
            sun_drives_in_carrier_frame=sun_drives[sid] * rel_sun > 0,
        )
        n_planets = stage.planet_count
        faults[stage.sun] = n_planets * f_mesh / stage.sun_teeth
        ring_faults.setdefault(stage.ring, []).append((sid, n_planets * f_mesh / stage.ring_teeth))
        for group in stage.planet_groups:
            faults[group.name] = f_mesh / group.teeth
    for ring, values in ring_faults.items():
        if all(math.isclose(v, values[0][1], rel_tol=1e-9) for _, v in values):
            faults[ring] = values[0][1]
        else:
            for sid, v in values:
                faults[f"{ring}.{sid}"] = v
    meshes = {
        mesh.name: _mesh_frequencies(sid, *mesh.teeth, stages[sid])
        for sid, stage in gearset.stages.items()
        for mesh in stage.meshes
    }
    parallel: dict[str, ParallelStageKinematics] = {}
    mates: dict[str, int] = {}
    for sid, pstage in gearset.parallel_stages.items():
        first, last = pstage.train[0], pstage.train[-1]
        f_mesh = pstage.gears[first] * abs(speed[first]) / _TWO_PI
        parallel[sid] = ParallelStageKinematics(
            mesh_frequency_hz=f_mesh,
            ratio=speed[first] / speed[last],
            first_gear_torque_nm=sun_torques[sid],
        )
        for pmesh in pstage.meshes:
            meshes[pmesh.name] = _mesh_frequencies(sid, pmesh.teeth_a, pmesh.teeth_b, parallel[sid])
            for gear in (pmesh.gear_a, pmesh.gear_b):
                mates[gear] = mates.get(gear, 0) + 1
    for gear, count in mates.items():
        faults[gear] = count * abs(speed[gear]) / _TWO_PI
    held = {gearset.body_of(n) for n in (*op.fixed_members, *op.input_members, op.output)}
    shafts = {
        name: ShaftMotion(
            speed[shaft.members[0]],
            sum(torques.get(m, 0.0) for m in shaft.members) if name in held else 0.0,
            _transmitted_nm([torques.get(m, 0.0) for m in shaft.members]),
        )
        for name, shaft in gearset.shafts.items()
    }
    ratio = op.input_speed / omega_out
    bearings = _bearing_frequencies(gearset, speed, shafts)
    return Kinematics(members, stages, faults, ratio, parallel, meshes, shafts, bearings)


def _mesh_frequencies(
    stage: str, z_a: int, z_b: int, kin: StageKinematics | ParallelStageKinematics
) -> MeshFrequencies:
    f_mesh = kin.mesh_frequency_hz
    phases = math.gcd(z_a, z_b)
    return MeshFrequencies(
        stage=stage,
        teeth=(z_a, z_b),
        mesh_hz=f_mesh,
        assembly_phases=phases,
        assembly_phase_hz=f_mesh / phases,
        hunting_tooth_hz=f_mesh / math.lcm(z_a, z_b),
    )


def _bearing_frequencies(
    gearset, speed: dict[str, float], shafts: dict[str, ShaftMotion]
) -> dict[str, BearingFrequencies]:
    """Each bearing's frequencies from the speeds (Hz) of what its races are fixed to."""

    def hz(body: str) -> float:
        if body == HOUSING:
            return 0.0
        if body in shafts:
            return shafts[body].speed_hz
        return speed[body] / _TWO_PI

    return {
        name: bearing_frequencies(
            b,
            inner_hz=hz(b.inner),
            outer_hz=hz(b.outer),
            load_frame_hz=hz(b.load_frame),
            carrier_hz=0.0 if b.planet_carrier is None else hz(b.planet_carrier),
        )
        for name, b in gearset.bearings.items()
    }


def _transmitted_nm(member_torques: list[float]) -> float:
    """The torque a shaft transmits, from the torques its members pass to their stages:
    those of one sign are fed by those of the other and by the external torque, which
    balances them, so the larger of the two sums is what passes through the shaft."""
    passed = sum(t for t in member_torques if t > 0)
    taken = -sum(t for t in member_torques if t < 0)
    return max(passed, taken) + 0.0


def _solve_torques(
    gearset, omega_out: float
) -> tuple[dict[str, float], dict[str, float], dict[str, float]]:
    """External member torques, each stage's sun torque, and the sun torque per unit load."""
    op = gearset.spec.operating
    stage_ids = [*gearset.stages, *gearset.parallel_stages]
    k = len(stage_ids)
    # Each stage contributes (T, −i₀T, (i₀−1)T) to its sun, ring and carrier; with i₀ a
    # ratio of tooth counts the balance is solved exactly, as the speeds are.
    contrib = {name: [0] * k for name in gearset.spec.members}
    for j, sid in enumerate(stage_ids):
        if sid in gearset.parallel_stages:
            train = gearset.parallel_stages[sid].gears
            names = list(train)
            n_meshes = len(names) - 1
            contrib[names[0]][j] += 1
            contrib[names[-1]][j] += Fraction(-((-1) ** n_meshes) * train[names[-1]],
                                              train[names[0]])  # fmt: skip
            continue
        stage = gearset.stages[sid]
        i0 = _stage_ratio(stage)
        contrib[stage.sun][j] += 1
        contrib[stage.ring][j] += -i0
        contrib[stage.carrier][j] += i0 - 1
    # The members of one shaft balance together: one body per shaft, one per other member.
    body_of = gearset.body_of
    body_contrib: dict[str, list[_Exact]] = {}
    for name in gearset.spec.members:
        body = body_of(name)
        summed = body_contrib.get(body, [0] * k)
        body_contrib[body] = [a + b for a, b in zip(summed, contrib[name], strict=True)]
    held = {body_of(n) for n in (*op.fixed_members, *op.input_members, op.output)}
    rows = [c for body, c in body_contrib.items() if body not in held]
    rhs = [0] * len(rows)
    # Solved for a unit load opposing the output's rotation, then scaled: even at zero
    # load the unit solution tells which way torque flows (which tooth flanks carry it).
    rows.append(body_contrib[body_of(op.output)])
    rhs.append(-1 if omega_out > 0 else 1)
    _, per_unit = _solve_exactly(rows, rhs)
    if per_unit is None:
        raise GearSetError(
            [
                Problem(
                    ("operating", "output"),
                    "the load torque cannot be balanced by the fixed and input members of this "
                    "arrangement",
                )
            ],
            gearset.source,
        )
    load = op.load_torque
    on_shaft = {m for shaft in gearset.shafts.values() for m in shaft.members}
    # a member on a shaft reports the torque it passes to its stage; one alone, the external
    # torque on it (0 unless it is held). "+ 0.0" turns the -0.0 of no load into 0.0.
    torques = {
        name: float(sum(a * b for a, b in zip(contrib[name], per_unit, strict=True))) * load + 0.0
        if body_of(name) in held or name in on_shaft
        else 0.0
        for name in gearset.spec.members
    }
    per_load = {sid: float(per_unit[j]) for j, sid in enumerate(stage_ids)}
    sun_torques = {sid: t * load + 0.0 for sid, t in per_load.items()}
    return torques, sun_torques, per_load
