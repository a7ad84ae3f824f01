"""Time-varying mesh stiffness (TVMS) of every mesh of a gear set, healthy or damaged.

A mesh passes one tooth pair through its pitch point every mesh period T_m; each pair
stays in contact for ε T_m (ε the contact ratio), so ⌈ε⌉ or ⌊ε⌋ pairs share the load
and their stiffnesses add (Li et al. 2017, eqs. 19–20). Along the path of contact a
pair moves one base pitch per mesh period, so a pair's stiffness is a function of
u = (t − t_pitch)/T_m alone. That function is computed once per mesh by the potential
energy method (:mod:`epicycle.stiffness.pair`), tabulated, and looked up for any
time vector; the pitch passage times come from :mod:`epicycle.stiffness.phasing`.

A fixed-axis (parallel) mesh is an external pair like a sun–planet mesh: the same pair
table, with the driving gear as the pinion of the potential-energy model.

A damaged tooth gets its own table (zero for a missing tooth), used only in the
passages that tooth takes part in, in the meshes whose flank it damages — so a fault
changes k_g exactly inside its contact windows and nowhere else.

A mesh whose stiffness the description fixes (``mesh_stiffness``: a constant, as in
Lin & Parker 1999, or a k(φ) table over one mesh period) takes it instead of the
potential energy method: :func:`periodic_pair_table` writes it as "pair" tables one mesh
period apart whose sum is that stiffness.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property, singledispatch
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epicycle.gearset.faults import Fault, MissingTooth, PlacedFault, ToothFault
from epicycle.gearset.geometry import GearGeometry
from epicycle.gearset.model import GearSet, Mesh, ParallelMesh
from epicycle.stiffness.contact import path_of_contact
from epicycle.stiffness.damage import damage_of
from epicycle.stiffness.pair import tooth_pair_stiffness
from epicycle.stiffness.phasing import MeshInstance, mesh_instances, parallel_driver
from epicycle.stiffness.tooth import ToothGeometry

__all__ = [
    "MeshStiffness",
    "PairTable",
    "StiffnessPlan",
    "any_mesh",
    "fault_time_origin",
    "member_of",
    "mesh_members",
    "mesh_period_s",
    "mesh_stiffness",
    "pair_table",
    "periodic_pair_table",
    "resolve_time_origin",
    "stiffness_plan",
    "tooth_geometry",
]

#: Points per tooth-pair table; the stiffness is smooth along the path, so linear
#: interpolation on 400 points is within 1e-5 of the exact curve (see tests).
TABLE_POINTS = 400


def tooth_geometry(gearset: GearSet, gear: GearGeometry, material: str) -> ToothGeometry:
    """The potential-energy-method description of a gear's tooth."""
    mat = gearset.spec.materials[material]
    return ToothGeometry(
        teeth=gear.teeth,
        module_m=gear.module_m,
        pressure_angle_rad=gear.pressure_angle_rad,
        face_width_m=gear.face_width_m,
        youngs_modulus_pa=mat.youngs_modulus,
        poisson_ratio=mat.poisson_ratio,
        internal=gear.internal,
        root_radius_m=gear.root_radius_m,
        addendum_radius_m=gear.addendum_radius_m,
        profile_shift=gear.profile_shift,
        bore_radius_m=gear.bore_radius_m,
    )


def any_mesh(gearset: GearSet, name: str) -> Mesh | ParallelMesh:
    """A planetary or a fixed-axis mesh by name."""
    return gearset.meshes[name] if name in gearset.meshes else gearset.parallel_meshes[name]


def mesh_members(mesh: Mesh | ParallelMesh) -> tuple[str, str]:
    """The two members (or planet groups) of a mesh, in the order of its name."""
    if isinstance(mesh, ParallelMesh):
        return mesh.gear_a, mesh.gear_b
    return mesh.member_a, mesh.member_b


def mesh_period_s(gearset: GearSet, mesh: str) -> float:
    """The mesh period of a planetary (carrier frame) or fixed-axis mesh."""
    return 1.0 / gearset.kinematics.mesh_frequency_hz(any_mesh(gearset, mesh).stage)


def _material(gearset: GearSet, mesh: Mesh | ParallelMesh, member: str) -> str:
    spec = gearset.spec
    if isinstance(mesh, ParallelMesh):
        return spec.members[member].material  # type: ignore[return-value]
    stage = spec.stages[mesh.stage]
    if member == stage.ring:
        return stage.ring_gear.material
    if member in spec.members:
        return spec.members[member].material  # type: ignore[union-attr]
    return next(g for g in stage.planet_groups if g.name == member).material


@dataclass(frozen=True)
class PairTable:
    """Stiffness of one tooth pair over its contact, against u = (t − t_pitch)/T_m.

    Attributes
    ----------
    mesh
        Mesh name.
    u
        Uniform grid from the start (``u[0] < 0``) to the end of contact; its span is
        the contact ratio.
    stiffness
        Pair stiffness at ``u`` (N/m).
    """

    mesh: str
    u: NDArray[np.float64]
    stiffness: NDArray[np.float64]

    @property
    def contact_ratio(self) -> float:
        return float(self.u[-1] - self.u[0])

    @property
    def mean_mesh_stiffness(self) -> float:
        """Mean of the healthy mesh stiffness over a mesh period, ∫ k_pair du."""
        return float(np.trapezoid(self.stiffness, self.u))

    def scaled(self, factor: float | NDArray[np.float64]) -> PairTable:
        """The same table with the stiffness multiplied by ``factor``."""
        return PairTable(self.mesh, self.u, self.stiffness * factor)

    def __call__(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Pair stiffness at ``u`` (0 outside the contact), by linear interpolation."""
        return np.interp(u, self.u, self.stiffness, left=0.0, right=0.0)


def periodic_pair_table(
    mesh_name: str,
    phase: Sequence[float],
    stiffness: Sequence[float],
    *,
    points: int = TABLE_POINTS,
) -> PairTable:
    """A mesh stiffness k(φ), periodic in the mesh period, as a tooth-pair table.

    The table is k(u)·h(u) with h the hat two periods wide on [−0.5, 1.5]: copies one
    period apart (the pairs of the lookup) sum to 1, so the mesh stiffness is k(φ) at the
    table's points and linear between them. A constant (one point) takes the three
    points of the hat; a table is sampled ``points // 2`` times per period, with k
    interpolated linearly around the period.

    >>> table = periodic_pair_table("s-p", [0.0], [5e8])
    >>> table.u.tolist(), table.stiffness.tolist(), table.mean_mesh_stiffness
    ([-0.5, 0.5, 1.5], [0.0, 500000000.0, 0.0], 500000000.0)
    """
    per_period = 1 if len(phase) == 1 else max(2, points // 2)
    u = np.linspace(-0.5, 1.5, 2 * per_period + 1)
    hat = 1.0 - np.abs(u - 0.5)
    k = np.interp(u % 1.0, np.asarray(phase, float), np.asarray(stiffness, float), period=1.0)
    return PairTable(mesh_name, u, k * hat)


def _mesh_driver(gearset: GearSet, mesh: Mesh | ParallelMesh) -> str:
    """The member that drives ``mesh`` in the carrier frame (a fixed-axis mesh: on the
    housing)."""
    if isinstance(mesh, ParallelMesh):
        return parallel_driver(gearset, mesh)
    sun_drives = gearset.kinematics.stages[mesh.stage].sun_drives_in_carrier_frame
    sun_side, ring_side = (
        (mesh.member_b, mesh.member_a)
        if mesh.kind == "ring_planet"
        else (mesh.member_a, mesh.member_b)
    )
    return sun_side if sun_drives else ring_side


def member_of(gear: str) -> str:
    """The member or planet group a gear key belongs to (``"r.1"`` → ``"r"``,
    ``"p1_2"`` → ``"p1"``)."""
    if "." in gear:
        return gear.split(".", 1)[0]
    head, _, tail = gear.rpartition("_")
    return head if head and tail.isdigit() else gear


def _require_bores(mesh: Mesh | ParallelMesh) -> None:
    """Refuse the foundation term for a mesh whose external gears lack a bore."""
    for gear in (mesh.geometry.gear_a, mesh.geometry.gear_b):
        if not gear.internal and gear.bore_radius_m is None:
            raise ValueError(
                f"fillet_foundation=True needs the bore of {gear.name} (mesh {mesh.name}): "
                f"give bore_diameter with the teeth of {gear.name} in the description "
                "(Sainsot et al. 2004 use h_f = root radius / bore radius)"
            )


def pair_table(
    gearset: GearSet,
    mesh_name: str,
    *,
    points: int = TABLE_POINTS,
    fillet_foundation: bool = False,
    damage: object | None = None,
    damaged_member: str | None = None,
) -> PairTable:
    """Tabulate the stiffness of one tooth pair of ``mesh_name`` over its contact.

    The pinion of the potential-energy model is the driving gear of the mesh (for a
    ring mesh always the planet), so that the contact runs from the pinion's root to
    its tip as u grows; when the ring drives a planet the table is reversed.
    ``damage`` (a :mod:`epicycle.stiffness.damage` object) is applied to the tooth of
    ``damaged_member``.

    ``fillet_foundation`` adds the fillet-foundation compliance of Sainsot et al. (2004)
    of every external tooth of the mesh (suns, planets), which then needs the gear's
    ``bore_diameter`` in the description; a ring's tooth keeps a rigid rim, since the
    formula is for a solid gear body around a bore, not for a ring rim (use
    :func:`~epicycle.stiffness.pair.tooth_pair_stiffness` directly for other choices).
    """
    mesh = any_mesh(gearset, mesh_name)
    if mesh.geometry is None:
        raise ValueError(
            f"mesh {mesh_name} has no involute geometry: give module, pressure_angle and "
            f"face_width of {' and '.join(mesh_members(mesh))} in the description"
        )
    member_a, member_b = mesh_members(mesh)
    ga, gb = mesh.geometry.gear_a, mesh.geometry.gear_b
    if fillet_foundation:
        _require_bores(mesh)
    tooth_a = tooth_geometry(gearset, ga, _material(gearset, mesh, member_a))
    tooth_b = tooth_geometry(gearset, gb, _material(gearset, mesh, member_b))
    driver = _mesh_driver(gearset, mesh)
    forward = True
    if mesh.internal:
        pinion_member, forward = member_b, driver == member_b
    else:
        pinion_member = driver
    pinion, gear = (tooth_a, tooth_b) if pinion_member == member_a else (tooth_b, tooth_a)
    path = path_of_contact(pinion, gear, center_distance_m=mesh.geometry.center_distance_m)
    s = np.linspace(path.start_m, path.end_m, points)
    extra = {}
    if damage is not None:
        if damaged_member not in (member_a, member_b):
            raise ValueError(f"{damaged_member!r} does not take part in mesh {mesh_name}")
        extra["pinion_damage" if damaged_member == pinion_member else "gear_damage"] = damage
    k = tooth_pair_stiffness(
        pinion,
        gear,
        s,
        center_distance_m=mesh.geometry.center_distance_m,
        fillet_foundation="external" if fillet_foundation else False,
        **extra,
    ).total
    u = s / path.base_pitch_m
    if not forward:
        u, k = -u[::-1], k[::-1]
    return PairTable(mesh_name, u, k)


def fault_time_origin(gearset: GearSet, fault: ToothFault) -> float:
    """The time at which the damaged tooth first comes into contact (first mesh, t ≥ 0).

    For a planet the first mesh is the first of its fault timing
    (:attr:`epicycle.gearset.timing.PlanetFaultTiming.meshes`); for a sun or ring it is the
    mesh at planet 1.
    """
    placed = fault.place(gearset)
    instances = mesh_instances(gearset)
    if "_" in placed.gear and "." not in placed.gear:
        group = placed.gear.rsplit("_", 1)[0]
        first_mesh = gearset.planet_fault_timing[group].meshes[0]
        planet = int(placed.gear.rsplit("_", 1)[1]) - 1
    else:
        first_mesh = next(m for m in placed.flanks)
        planet = 0
    inst = instances[f"{first_mesh}_{planet + 1}"]
    table = pair_table(gearset, first_mesh, points=3)
    k = inst.gears.index(placed.gear)
    passage = inst.tooth_zero_passage[k] + placed.tooth
    start = inst.pitch_time_s + (passage + table.u[0]) * inst.mesh_period_s
    period = inst.gear_teeth[k] * inst.mesh_period_s
    return start % period


def resolve_time_origin(
    gearset: GearSet, faults: Sequence[Fault], time_origin: str | float
) -> float:
    """Gear-set time of t = 0 for ``"gearset"`` (0), ``"fault"`` (the first fault's
    first contact) or a number of seconds."""
    if time_origin == "gearset":
        return 0.0
    if time_origin == "fault":
        if not faults:
            raise ValueError("time_origin='fault' needs at least one fault")
        return fault_time_origin(gearset, faults[0])
    if isinstance(time_origin, int | float) and math.isfinite(time_origin):
        return float(time_origin)
    raise ValueError(
        f"time_origin must be 'gearset', 'fault' or a number of seconds, got {time_origin!r}"
    )


@dataclass(frozen=True)
class MeshStiffness:
    """Mesh stiffness of every mesh instance over time.

    Attributes
    ----------
    time_s
        Sample times (s), measured from ``time_origin_s`` of the gear set's clock.
    names
        Mesh instance names (``"s1-p1_1"``, …), one per row of ``stiffness``.
    stiffness
        Array (len(names), len(time_s)) of k_g(t) in N/m.
    mean_stiffness
        Mean healthy stiffness of each mesh type over a mesh period (N/m).
    damping
        Mesh damping c_g = μ_g · mean k_g of each mesh type (N·s/m, Li et al. eq. 18); only
        the meshes whose damping constant the description gives.
    faults
        The faults applied, placed on the gear set.
    time_origin_s
        Gear-set time of ``time_s = 0``.
    gearset
        The gear set it was computed for (saved with it, so that :meth:`load` rebuilds it;
        ``None`` for a file saved without its description).
    """

    time_s: NDArray[np.float64]
    names: tuple[str, ...]
    stiffness: NDArray[np.float64]
    mean_stiffness: dict[str, float]
    damping: dict[str, float]
    mesh_of: dict[str, str]
    faults: tuple[PlacedFault, ...] = ()
    time_origin_s: float = 0.0
    gearset_name: str = ""
    mesh_periods_s: dict[str, float] = field(default_factory=dict)
    gearset: GearSet | None = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        faults = ", ".join(f.spec for f in self.faults) or "healthy"
        return (
            f"MeshStiffness({self.gearset_name!r}, {faults}, {len(self.names)} mesh "
            f"instances × {self.time_s.size} times)"
        )

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        if name not in self.names:
            raise KeyError(f"no mesh instance {name!r}; instances: {', '.join(self.names)}")
        return self.stiffness[self.names.index(name)]

    @cached_property
    def meshes(self) -> tuple[str, ...]:
        """Mesh types in order of appearance."""
        return tuple(dict.fromkeys(self.mesh_of[n] for n in self.names))

    def plot(
        self,
        meshes: Sequence[str] | None = None,
        *,
        path: str | Path | None = None,
        overwrite: bool = False,
    ):
        """Plot k_g(t) of each mesh type in its own panel, planets overlaid.

        Returns the matplotlib figure; writes it to ``path`` when given (an existing file
        only with ``overwrite``).
        """
        from epicycle.io.files import check_output_path
        from epicycle.plot import plot_mesh_stiffness

        if path is not None:
            check_output_path(path, overwrite=overwrite)
        return plot_mesh_stiffness(self, meshes=meshes, path=path)

    def save(self, path: str | Path, *, overwrite: bool = False) -> Path:
        """Write to ``.csv`` (``time_s`` then one column per mesh instance), ``.h5`` or
        ``.png``; a file already at ``path`` is replaced only with ``overwrite``."""
        from epicycle.io.stiffness_file import save_mesh_stiffness

        return save_mesh_stiffness(self, Path(path), overwrite=overwrite)

    @classmethod
    def load(cls, path: str | Path, *, gearset: GearSet | None = None) -> MeshStiffness:
        """The result :meth:`save` wrote to ``.h5``, with the gear set rebuilt from the
        description in the file, as :meth:`Response.load <epicycle.dynamics.Response.load>`
        does; a ``gearset`` given must be the same one (it is needed, to place the faults,
        only for a file that holds no description and has faults)."""
        from epicycle.io import hdf5_layout as layout
        from epicycle.io.result_gearset import stored_faults, stored_gearset
        from epicycle.io.stiffness_file import read_mesh_stiffness

        path = Path(path)
        data = read_mesh_stiffness(path)
        specs, stored = data.pop("fault_specs"), data.pop("gearset_metadata")
        described = stored.get(layout.GEARSET_DESCRIPTION) is not None
        if described or gearset is not None:
            gearset = stored_gearset(path, stored, gearset)
        faults = stored_faults(path, specs, gearset, data["gearset_name"])
        return cls(**data, faults=tuple(fault.place(gearset) for fault in faults),
                   gearset=gearset)  # fmt: skip


@singledispatch
def _damaged_table(
    fault: ToothFault,
    gearset: GearSet,
    mesh: str,
    gear: str,
    healthy: PairTable,
    fillet_foundation: bool,
) -> PairTable:
    """The pair table of a damaged tooth of ``gear`` in ``mesh``, by the fault's type:
    the tooth model with the fault's damage (:func:`damage_of`)."""
    return pair_table(
        gearset,
        mesh,
        damage=damage_of(fault),
        damaged_member=member_of(gear),
        fillet_foundation=fillet_foundation,
    )


@_damaged_table.register
def _missing_tooth_table(
    fault: MissingTooth,
    gearset: GearSet,
    mesh: str,
    gear: str,
    healthy: PairTable,
    fillet_foundation: bool,
) -> PairTable:
    return healthy.scaled(0.0)


@dataclass(frozen=True)
class StiffnessPlan:
    """Everything needed to evaluate k_g(t) of every mesh instance, as flat arrays.

    Built once per gear set and fault list by :func:`stiffness_plan`; evaluated by the
    compiled kernel (:mod:`epicycle.stiffness.kernel`) over a time vector or, inside the
    integrator, one instant at a time.
    """

    instances: dict[str, MeshInstance]
    healthy_tables: dict[str, PairTable]
    pitch_time_s: NDArray[np.float64]
    mesh_period_s: NDArray[np.float64]
    table_of: NDArray[np.int64]
    u_lo: NDArray[np.float64]
    du: NDArray[np.float64]
    npts: NDArray[np.int64]
    tables: NDArray[np.float64]
    dmg_ptr: NDArray[np.int64]
    dmg_teeth: NDArray[np.int64]
    dmg_zero: NDArray[np.int64]
    dmg_tooth: NDArray[np.int64]
    dmg_table: NDArray[np.int64]

    @property
    def kernel_arrays(self) -> tuple:
        """The arrays in the order :func:`~epicycle.stiffness.kernel.instance_stiffness`
        takes them after ``(t, i)``."""
        return (
            self.pitch_time_s, self.mesh_period_s, self.table_of, self.u_lo, self.du,
            self.npts, self.tables, self.dmg_ptr, self.dmg_teeth, self.dmg_zero,
            self.dmg_tooth, self.dmg_table,
        )  # fmt: skip

    def evaluate(
        self, time_s: NDArray[np.float64], step_s: float | None = None
    ) -> NDArray[np.float64]:
        """k_g(t) of every instance (rows in the order of :attr:`instances`); with
        ``step_s`` (h) its average over the step as the compiled schemes take it, weighted
        by the hat (h − |s|)/h² over [t − h, t + h]
        (:func:`~epicycle.stiffness.kernel.window_stiffness`)."""
        from epicycle.stiffness.kernel import evaluate, evaluate_window

        t = np.ascontiguousarray(time_s, dtype=float)
        if step_s is None:
            return evaluate(t, *self.kernel_arrays)
        return evaluate_window(t, float(step_s), *self.kernel_arrays)


def stiffness_plan(
    gearset: GearSet,
    faults: Sequence[Fault] = (),
    *,
    points: int = TABLE_POINTS,
    fillet_foundation: bool = False,
) -> StiffnessPlan:
    """Tables and damaged-tooth bookkeeping of every mesh instance of ``gearset``
    (``fillet_foundation``: see :func:`pair_table`).

    Raises
    ------
    IncompleteGearSetError
        If the description lacks what the mesh stiffness needs (face widths, materials...).
    """
    gearset.require("stiffness")
    placed = [fault.place(gearset) for fault in faults]
    # placing a fault refuses one on a mesh of fixed stiffness (ToothFault.place)
    fixed = {name: m.fixed_stiffness for name, m in gearset.meshes.items() if m.fixed_stiffness}
    instances = mesh_instances(gearset)
    meshes = [*gearset.meshes, *gearset.parallel_meshes]
    healthy = {
        m: periodic_pair_table(m, *fixed[m], points=points)
        if m in fixed
        else pair_table(gearset, m, points=points, fillet_foundation=fillet_foundation)
        for m in meshes
    }
    tables = [healthy[m] for m in meshes]
    damaged_index: dict[tuple[str, str], int] = {}
    for fault in placed:
        for mesh in fault.flanks:
            damaged_index[(fault.spec, mesh)] = len(tables)
            tables.append(
                _damaged_table(
                    fault.fault, gearset, mesh, fault.gear, healthy[mesh], fillet_foundation
                )
            )
    ptr, teeth, zero, tooth, which = [0], [], [], [], []
    for inst in instances.values():
        for fault in placed:
            for k, gear in enumerate(inst.gears):
                if fault.affects(inst.mesh, gear):
                    teeth.append(inst.gear_teeth[k])
                    zero.append(inst.tooth_zero_passage[k])
                    tooth.append(fault.tooth)
                    which.append(damaged_index[(fault.spec, inst.mesh)])
        ptr.append(len(teeth))
    ints = lambda values: np.asarray(values, dtype=np.int64)  # noqa: E731
    return StiffnessPlan(
        instances=instances,
        healthy_tables=healthy,
        pitch_time_s=np.array([i.pitch_time_s for i in instances.values()]),
        mesh_period_s=np.array([i.mesh_period_s for i in instances.values()]),
        table_of=ints([meshes.index(i.mesh) for i in instances.values()]),
        u_lo=np.array([tab.u[0] for tab in tables]),
        du=np.array([tab.u[1] - tab.u[0] for tab in tables]),
        npts=ints([tab.u.size for tab in tables]),
        tables=_stacked([tab.stiffness for tab in tables]),
        dmg_ptr=ints(ptr),
        dmg_teeth=ints(teeth),
        dmg_zero=ints(zero),
        dmg_tooth=ints(tooth),
        dmg_table=ints(which),
    )


def _stacked(rows: Sequence[NDArray[np.float64]]) -> NDArray[np.float64]:
    """The tables as rows of one array, zero-padded to the longest (the lookup reads
    ``npts`` of each)."""
    out = np.zeros((len(rows), max(r.size for r in rows)))
    for i, row in enumerate(rows):
        out[i, : row.size] = row
    return out


def constant_stiffness_plan(
    plan: StiffnessPlan, stiffness: str | Mapping[str, float]
) -> StiffnessPlan:
    """The plan with every mesh at a constant stiffness: its mean (``"mean"``) or the
    value given per mesh name (N/m). Meshes not named keep their mean."""
    if stiffness == "mean":
        values = {m: tab.mean_mesh_stiffness for m, tab in plan.healthy_tables.items()}
    elif isinstance(stiffness, Mapping):
        unknown = [m for m in stiffness if m not in plan.healthy_tables]
        if unknown:
            raise ValueError(f"no mesh {unknown[0]!r}; meshes: {', '.join(plan.healthy_tables)}")
        values = {m: float(stiffness.get(m, tab.mean_mesh_stiffness))
                  for m, tab in plan.healthy_tables.items()}  # fmt: skip
    else:
        raise ValueError(
            f"mesh stiffness must be 'tvms', 'mean' or a mapping of mesh name to N/m, "
            f"got {stiffness!r}"
        )
    meshes = list(plan.healthy_tables)
    flat = {m: periodic_pair_table(m, [0.0], [values[m]]) for m in meshes}
    return replace(
        plan,
        healthy_tables={m: flat[m] for m in meshes},
        u_lo=np.full(len(meshes), -0.5),
        du=np.ones(len(meshes)),
        npts=np.full(len(meshes), 3, dtype=np.int64),
        tables=np.vstack([flat[m].stiffness for m in meshes]),
        dmg_ptr=np.zeros(len(plan.instances) + 1, dtype=np.int64),
        dmg_teeth=np.zeros(0, dtype=np.int64),
        dmg_zero=np.zeros(0, dtype=np.int64),
        dmg_tooth=np.zeros(0, dtype=np.int64),
        dmg_table=np.zeros(0, dtype=np.int64),
    )


def mesh_stiffness(
    gearset: GearSet,
    time_s: ArrayLike,
    *,
    faults: Sequence[Fault] = (),
    time_origin: str | float = "gearset",
    instances: Sequence[str] | None = None,
    points: int = TABLE_POINTS,
    fillet_foundation: bool = False,
) -> MeshStiffness:
    """k_g(t) of every mesh instance of ``gearset`` at the times ``time_s``.

    Parameters
    ----------
    gearset
        The gear set at its operating point.
    time_s
        Sample times (s).
    faults
        Damaged teeth: fault objects of :mod:`epicycle.gearset.faults` (``RootCrack(...)``,
        or read by :func:`~epicycle.gearset.faults.parse_fault`).
    time_origin
        ``"gearset"``: ``time_s`` is the gear set's clock (t = 0 when each stage's sun
        tooth 0 is at planet 1's pitch point); ``"fault"``: t = 0 when the first fault's
        tooth first comes into contact (as in Li et al. 2017, Figs. 4–6); or a number
        of seconds on the gear set's clock.
    instances
        Restrict to these mesh instances (default: all).
    points
        Points per tooth-pair table.
    fillet_foundation
        Add the fillet-foundation compliance of Sainsot et al. (2004) of every sun and
        planet tooth: a flexible gear body around a bore, which each of them must then
        give (``bore_diameter``). Ring teeth keep a rigid rim: the formula is for solid
        bodies, not for ring rims. Off by default, as in Li et al. (2017).

    Raises
    ------
    IncompleteGearSetError
        Listing every field the description leaves out that the stiffness needs.
    ValueError
        For unknown instances, or ``fillet_foundation`` without the bores it needs.
    """
    gearset.require("stiffness")
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"time_s must be one-dimensional, got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        # The compiled lookup counts tooth passages up to t: it would never end at NaN or inf.
        bad = t[~np.isfinite(t)][0]
        raise ValueError(
            f"time_s must be finite, got {bad} at index {int(np.argmin(np.isfinite(t)))}"
        )
    origin = resolve_time_origin(gearset, faults, time_origin)
    plan = stiffness_plan(gearset, faults, points=points, fillet_foundation=fillet_foundation)
    all_instances = plan.instances
    chosen = list(all_instances) if instances is None else list(instances)
    unknown = [n for n in chosen if n not in all_instances]
    if unknown:
        raise ValueError(f"no mesh instance {unknown[0]!r}; instances: {', '.join(all_instances)}")
    rows = [list(all_instances).index(n) for n in chosen]
    values = plan.evaluate(t + origin)[rows]
    healthy = plan.healthy_tables
    mean = {m: tab.mean_mesh_stiffness for m, tab in healthy.items()}
    return MeshStiffness(
        time_s=t,
        names=tuple(chosen),
        stiffness=values,
        mean_stiffness=mean,
        damping={
            m: scale * mean[m]
            for m in mean
            if (scale := any_mesh(gearset, m).damping_scale_s) is not None
        },
        mesh_of={n: all_instances[n].mesh for n in chosen},
        faults=tuple(fault.place(gearset) for fault in faults),
        time_origin_s=origin,
        gearset_name=gearset.name,
        mesh_periods_s={m: mesh_period_s(gearset, m) for m in mean},
        gearset=gearset,
    )
