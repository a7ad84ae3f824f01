"""The lumped-parameter model of a (compound) planetary gear set (Li et al. 2017, eqs. 1–11).

Coordinates
-----------
Every body — each central member (suns, rings, carriers) and each planet — has three
degrees of freedom in a frame that turns with the carrier: translations ``x``, ``y``
of its centre (m) and a rotation ``theta`` (rad, counter-clockwise), all measured from
the nominal rigid-body motion at the operating speed. For li2017 that is 13 bodies and
39 DOF. The paper writes the rotations as u = r·θ with base radii; θ is used here so
that a ring with two toothed sections of different radii has one coordinate (multiply
by a base radius to compare with the paper's u). As in Lin & Parker (1999), Coriolis and
centripetal terms of the rotating frame are left out (the carrier turns at a few hertz,
far below the mesh modes).

Meshes
------
Each mesh is a spring–damper along its line of action (eq. 1). The line of action is the
one of the loaded flanks, chosen from the torque flow: the force the mate exerts on a
planet turns it forwards when the mate drives and backwards when it is driven. With f the
unit vector of that force and P the pitch point, the mesh compression is

    δ = (x_m, y_m)·f + θ_m [(P − c_m) × f] − (x_p, y_p)·f − θ_p [(P − c_p) × f]

(m the mate, p the planet), positive under load; its gradient g gives the mesh's part of
K(t) = K_b + Σ k_g(t) g gᵀ and C = C_b + Σ c_g g gᵀ, with c_g = μ_g · mean k_g (eq. 18).
The line-of-action angles of the paper (φ_p ∓ α, the p2r planets at +45°, the planet–planet
line at +105°) are not entered: they follow from the planet positions and f.

Supports
--------
Central members sit on radial bearings to the housing (k_b, c_b in x and y) and, where
the description gives one, on a torsional support (k_u, c_u). Planets sit on bearings
in the carrier at their pin positions (eqs. 9–10). The fixed member needs a torsional
support; when the description gives none, 1e9 N/m at the base radius (Lin & Parker 1999)
is used. Holding one member does not always hold the drive train: with no torsional
support on the moving members (li2017), the set can still turn as a whole at the
kinematic ratios, which strains nothing, so K is singular (li2017: condition number
1e16–1e17). That rigid-body mode (:func:`epicycle.dynamics.static.rigid_body_mode`) carries
no load; the static deflection and the simulation keep it out of the response.

External forces
---------------
The input torque on the driven member and the load torque on the output member, from the
steady-state torque solution (:mod:`epicycle.gearset.kinematics`), eq. 11's T.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from epicycle.dynamics import static
from epicycle.gearset.faults import Fault
from epicycle.gearset.model import GearSet
from epicycle.stiffness.tvms import (
    PairTable,
    StiffnessPlan,
    any_mesh,
    constant_stiffness_plan,
    stiffness_plan,
)

__all__ = ["DEFAULT_FIXED_TORSIONAL_STIFFNESS_N_PER_M", "GearSetModel", "MeshGeometryTerms"]

#: Torsional stiffness of a held member at its base radius when the description gives
#: none: the ring support of Lin & Parker (1999), Table 1.
DEFAULT_FIXED_TORSIONAL_STIFFNESS_N_PER_M = 1e9


@dataclass(frozen=True)
class MeshGeometryTerms:
    """Where and along which line one mesh instance acts (carrier frame).

    Attributes
    ----------
    name
        Mesh instance name (``"s1-p1_1"``).
    mate, planet
        Body names of the two gears (the mate is a sun, a ring or the inner planet).
    force_direction
        Unit vector f of the force on the planet.
    pitch_point_m
        The pitch point P.
    gradient
        ∂δ/∂q, a row of length n_dof.
    """

    name: str
    mate: str
    planet: str
    force_direction: tuple[float, float]
    pitch_point_m: tuple[float, float]
    gradient: NDArray[np.float64]


def _cross(a: tuple[float, float], b: tuple[float, float]) -> float:
    return a[0] * b[1] - a[1] * b[0]


def _dof_layout(
    gearset: GearSet, bodies: Sequence[str]
) -> tuple[tuple[str, ...], dict[tuple[str, str], int]]:
    """Labels and the (body, coordinate) → index map. The members of a shaft with no
    torsional stiffness are one rigid body in rotation: they share ``"<shaft>.theta"``
    (their translations stay their own, each on its bearing)."""
    rigid = {
        m: shaft.name
        for shaft in gearset.shafts.values()
        if shaft.torsional_stiffness_nm_rad is None and len(shaft.members) > 1
        for m in shaft.members
    }
    labels: list[str] = []
    index: dict[tuple[str, str], int] = {}
    for body in bodies:
        for coordinate in ("x", "y", "theta"):
            label = f"{body}.{coordinate}"
            if coordinate == "theta" and body in rigid:
                label = f"{rigid[body]}.theta"
            if label not in labels:
                labels.append(label)
            index[(body, coordinate)] = labels.index(label)
    return tuple(labels), index


def _fixed_axis_centres(gearset: GearSet) -> dict[str, tuple[float, float]]:
    """Centres of the fixed-axis gears in the housing's frame: each train laid out along
    +x from its first gear, which sits on the axis of a gear already placed on its shaft
    (or at the origin). Only the relative position of meshing gears enters the model."""
    centres: dict[str, tuple[float, float]] = {}
    for sid in gearset.stage_order:
        if sid not in gearset.parallel_stages:
            continue
        stage = gearset.parallel_stages[sid]
        first = stage.train[0]
        mates = [m for m in gearset.shaft_members(first) if m in centres]
        x, y = centres[mates[0]] if mates else (0.0, 0.0)
        centres[first] = (x, y)
        for mesh in stage.meshes:
            x += mesh.geometry.center_distance_m
            centres[mesh.gear_b] = (x, y)
    return centres


class GearSetModel:
    """M, C, K(t) and F(t) of a gear set, with labelled degrees of freedom.

    Parameters
    ----------
    gearset
        The gear set at its operating point.
    faults
        Faults (:class:`~epicycle.gearset.faults.Fault`: a tooth fault such as
        ``MissingTooth(...)`` or a bearing defect, or read by
        :func:`~epicycle.gearset.faults.parse_fault`).
    table_points
        Points per tooth-pair stiffness table.
    mesh_stiffness
        ``"tvms"`` (the default: time-varying, from the potential energy method),
        ``"mean"`` (each mesh at its constant mean stiffness) or a mapping of mesh name to
        a constant stiffness in N/m (e.g. to reproduce a published model).
    damping
        With ``False`` the model has no damping at all (for free-vibration checks).
    fillet_foundation
        Include the gear bodies' fillet-foundation compliance in the mesh stiffness
        (:func:`~epicycle.stiffness.tvms.mesh_stiffness`; every sun and planet needs its
        ``bore_diameter``). Off by default, as in Li et al. (2017).

    Raises
    ------
    IncompleteGearSetError
        If the description lacks what the model needs (masses, inertias, bearings, mesh
        damping, the geometry and stiffness data), listing every missing field at once.

    Notes
    -----
    ``mass_matrix()``, ``stiffness_matrix(t)``, ``damping_matrix(t)`` and
    ``force_vector(t)`` are plain NumPy arrays in the order of :attr:`dof_labels`, so the
    model can be checked or handed to any solver.
    """

    def __init__(
        self,
        gearset: GearSet,
        faults: Sequence[Fault] = (),
        *,
        table_points: int = 400,
        mesh_stiffness: str | Mapping[str, float] = "tvms",
        damping: bool = True,
        fillet_foundation: bool = False,
    ):
        gearset.require("dynamics")
        self.gearset = gearset
        self.faults = tuple(faults)
        self.damped = damping
        self.fillet_foundation = fillet_foundation
        plan = stiffness_plan(
            gearset, faults, points=table_points, fillet_foundation=fillet_foundation
        )
        if mesh_stiffness != "tvms":
            if faults:
                raise ValueError("tooth faults need the time-varying mesh stiffness ('tvms')")
            plan = constant_stiffness_plan(plan, mesh_stiffness)
        self.plan: StiffnessPlan = plan
        self.bodies: tuple[str, ...] = tuple(gearset.spec.members) + tuple(
            name for g in gearset.planet_groups.values() for name in g.planet_names
        )
        self._labels, self._dofs = _dof_layout(gearset, self.bodies)
        self._fixed_axis_centres = _fixed_axis_centres(gearset)
        self.meshes = tuple(self._mesh_terms())

    # ------------------------------------------------------------------ layout
    @property
    def n_dof(self) -> int:
        return len(self._labels)

    @cached_property
    def dof_labels(self) -> tuple[str, ...]:
        """``"<body>.x"``, ``"<body>.y"``, ``"<body>.theta"`` for every body; members of a
        rigid shaft share one rotation, ``"<shaft>.theta"``."""
        return self._labels

    def dof(self, body: str, coordinate: str) -> int:
        """Index of ``coordinate`` (``"x"``, ``"y"`` or ``"theta"``) of ``body``."""
        return self._dofs[(body, coordinate)]

    @property
    def fixed_axis_bodies(self) -> tuple[str, ...]:
        """The gears of fixed-axis stages: their x, y are in the housing's frame."""
        return tuple(self._fixed_axis_centres)

    def position(self, body: str) -> tuple[float, float]:
        """Nominal centre of a body in the carrier frame (a fixed-axis gear: in the
        housing's frame, see :func:`_fixed_axis_centres`)."""
        if body in self._fixed_axis_centres:
            return self._fixed_axis_centres[body]
        if body in self.gearset.spec.members:
            return 0.0, 0.0
        group, number = body.rsplit("_", 1)
        return self.gearset.planet_groups[group].center(int(number) - 1)

    def _gradient(self, driver: str, driven: str, f, pitch) -> NDArray[np.float64]:
        """∂δ/∂q of a mesh whose force on ``driven`` is along f, acting at ``pitch``."""
        g = np.zeros(self.n_dof)
        for body, sign in ((driver, 1.0), (driven, -1.0)):
            c = self.position(body)
            arm = (pitch[0] - c[0], pitch[1] - c[1])
            for coordinate, value in zip(("x", "y", "theta"), (f[0], f[1], _cross(arm, f)),
                                         strict=True):  # fmt: skip
                g[self.dof(body, coordinate)] += sign * value
        return g

    def _fixed_axis_terms(self, inst) -> MeshGeometryTerms:
        """A fixed-axis mesh: the force on the driven gear along the line of action,
        e sin α − sgn(ω_driven) t cos α (e from the driver's centre to the driven's, t = e
        turned by +90°), so that it turns the driven gear forwards and the driver back."""
        mesh = self.gearset.parallel_meshes[inst.mesh]
        driver = inst.driver
        driven = mesh.gear_b if driver == mesh.gear_a else mesh.gear_a
        c_d, c_n = self.position(driver), self.position(driven)
        e = (c_n[0] - c_d[0], c_n[1] - c_d[1])
        norm = math.hypot(*e)
        e = (e[0] / norm, e[1] / norm)
        t = (-e[1], e[0])
        alpha = mesh.geometry.operating_pressure_angle_rad
        gear_d = mesh.geometry.gear_a if driver == mesh.gear_a else mesh.geometry.gear_b
        r_w = gear_d.base_radius_m / math.cos(alpha)
        pitch = (c_d[0] + r_w * e[0], c_d[1] + r_w * e[1])
        s = -math.copysign(1.0, self.gearset.kinematics.members[driven].speed_rad_s)
        f = (e[0] * math.sin(alpha) + s * t[0] * math.cos(alpha),
             e[1] * math.sin(alpha) + s * t[1] * math.cos(alpha))  # fmt: skip
        return MeshGeometryTerms(
            inst.name, driver, driven, f, pitch, self._gradient(driver, driven, f, pitch)
        )

    def _mesh_terms(self):
        gs = self.gearset
        kin = gs.kinematics
        for inst in self.plan.instances.values():
            if inst.mesh in gs.parallel_meshes:
                yield self._fixed_axis_terms(inst)
                continue
            mesh = gs.meshes[inst.mesh]
            planet = inst.gears[1]
            mate = inst.gears[0].split(".")[0]  # a ring section belongs to the ring body
            group = mesh.member_b
            c_p, c_m = self.position(planet), self.position(mate)
            if mesh.kind == "ring_planet":
                e = (c_p[0] - c_m[0], c_p[1] - c_m[1])  # pitch point lies beyond the planet
            else:
                e = (c_m[0] - c_p[0], c_m[1] - c_p[1])
            norm = math.hypot(*e)
            e = (e[0] / norm, e[1] / norm)
            t = (-e[1], e[0])
            alpha = mesh.geometry.operating_pressure_angle_rad
            planet_gear = mesh.geometry.gear_b
            r_w = planet_gear.base_radius_m / math.cos(alpha)
            pitch = (c_p[0] + r_w * e[0], c_p[1] + r_w * e[1])
            rho = math.copysign(1.0, kin.members[group].speed_rel_carrier_rad_s)
            mate_drives = inst.driver == inst.gears[0]
            s = rho if mate_drives else -rho
            f = (-e[0] * math.sin(alpha) + s * t[0] * math.cos(alpha),
                 -e[1] * math.sin(alpha) + s * t[1] * math.cos(alpha))  # fmt: skip
            yield MeshGeometryTerms(
                inst.name, mate, planet, f, pitch, self._gradient(mate, planet, f, pitch)
            )

    # ------------------------------------------------------------------ matrices
    @cached_property
    def mesh_gradients(self) -> NDArray[np.float64]:
        """G: one row ∂δ_g/∂q per mesh instance (in the order of ``plan.instances``)."""
        return np.vstack([m.gradient for m in self.meshes])

    @cached_property
    def mesh_damping(self) -> NDArray[np.float64]:
        """c_g of every mesh instance (N·s/m)."""
        if not self.damped:
            return np.zeros(len(self.plan.instances))
        gs = self.gearset
        tables = self.plan.healthy_tables
        return np.array(
            [
                any_mesh(gs, i.mesh).damping_scale_s * tables[i.mesh].mean_mesh_stiffness
                for i in self.plan.instances.values()
            ]
        )

    @cached_property
    def mean_mesh_stiffness(self) -> NDArray[np.float64]:
        """Mean healthy k_g of every mesh instance over a mesh period (N/m)."""
        tables: dict[str, PairTable] = self.plan.healthy_tables
        return np.array([tables[i.mesh].mean_mesh_stiffness for i in self.plan.instances.values()])

    def mesh_stiffness(self, t: float) -> NDArray[np.float64]:
        """k_g(t) of every mesh instance (N/m)."""
        return self.plan.evaluate(np.array([float(t)]))[:, 0]

    def mass_matrix(self) -> NDArray[np.float64]:
        """Diagonal mass matrix: m, m, I for every body (a rigid shaft's rotation: the sum
        of its members' inertias)."""
        spec = self.gearset.spec
        diag = np.zeros(self.n_dof)
        for body in self.bodies:
            if body in spec.members:
                member = spec.members[body]
            else:
                member = self.gearset.planet_groups[body.rsplit("_", 1)[0]].spec
            for coordinate, value in zip(("x", "y", "theta"),
                                         (member.mass, member.mass, member.inertia),
                                         strict=True):  # fmt: skip
                diag[self.dof(body, coordinate)] += value
        return np.diag(diag)

    def _support_matrices(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        n = self.n_dof
        k, c = np.zeros((n, n)), np.zeros((n, n))
        spec = self.gearset.spec
        for body, member in spec.members.items():
            for j in (self.dof(body, "x"), self.dof(body, "y")):
                k[j, j] += member.bearing.stiffness
                c[j, j] += member.bearing.damping
            ku, cu = self.torsional_support(body)
            j = self.dof(body, "theta")
            k[j, j] += ku
            c[j, j] += cu
        for shaft in self.gearset.shafts.values():
            # a compliant shaft: a torsional spring (and damper) per section
            for n_section, stiffness in enumerate(shaft.torsional_stiffness_nm_rad or ()):
                damping = shaft.torsional_damping_nm_s_rad or (0.0,) * (n_section + 1)
                g = np.zeros(n)
                g[self.dof(shaft.members[n_section], "theta")] += 1.0
                g[self.dof(shaft.members[n_section + 1], "theta")] -= 1.0
                k += stiffness * np.outer(g, g)
                c += damping[n_section] * np.outer(g, g)
        for group in self.gearset.planet_groups.values():
            carrier = self.gearset.stages[group.stage].carrier
            ic = {a: self.dof(carrier, a) for a in ("x", "y", "theta")}
            bearing = group.spec.bearing
            for n_planet, name in enumerate(group.planet_names):
                cx, cy = group.center(n_planet)
                # planet centre minus the carrier's pin point: x_p − x_c + θ_c·c_y, ...
                for row in (
                    {self.dof(name, "x"): 1.0, ic["x"]: -1.0, ic["theta"]: cy},
                    {self.dof(name, "y"): 1.0, ic["y"]: -1.0, ic["theta"]: -cx},
                ):
                    g = np.zeros(n)
                    for j, v in row.items():
                        g[j] += v
                    k += bearing.stiffness * np.outer(g, g)
                    c += bearing.damping * np.outer(g, g)
        return k, c

    def torsional_support(self, body: str) -> tuple[float, float]:
        """Torsional stiffness (N·m/rad) and damping (N·m·s/rad) of a central member."""
        spec = self.gearset.spec
        member = spec.members[body]
        if member.torsional_support is not None:
            return member.torsional_support.stiffness, member.torsional_support.damping
        if body in spec.operating.fixed_members:
            radius = self.gearset.reference_radius(body)
            return DEFAULT_FIXED_TORSIONAL_STIFFNESS_N_PER_M * radius**2, 0.0
        return 0.0, 0.0

    @cached_property
    def _supports(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        return self._support_matrices()

    @cached_property
    def support_stiffness(self) -> NDArray[np.float64]:
        """K_b: bearings and torsional supports (constant)."""
        return self._supports[0]

    @cached_property
    def support_damping(self) -> NDArray[np.float64]:
        """C_b: bearing and torsional-support damping (constant)."""
        return self._supports[1] if self.damped else np.zeros_like(self._supports[1])

    def stiffness_matrix(self, t: float | None = None) -> NDArray[np.float64]:
        """K(t) = K_b + Σ k_g(t) g gᵀ; with ``t=None`` the mean-stiffness matrix."""
        k_g = self.mean_mesh_stiffness if t is None else self.mesh_stiffness(t)
        g = self.mesh_gradients
        return self.support_stiffness + (g.T * k_g) @ g

    def damping_matrix(self, t: float | None = None) -> NDArray[np.float64]:
        """C = C_b + Σ c_g g gᵀ (constant in time; ``t`` is accepted for symmetry)."""
        del t
        g = self.mesh_gradients
        return self.support_damping + (g.T * self.mesh_damping) @ g

    def force_vector(self, t: float | None = None) -> NDArray[np.float64]:
        """External torques: the drive on the input member, the load on the output."""
        del t
        f = np.zeros(self.n_dof)
        gs = self.gearset
        op = gs.spec.operating
        for name in (op.input_members[0], op.output):
            # the external torque on a held body is the sum of what its members pass on;
            # on a compliant shaft it enters at the shaft's first member
            torque = sum(gs.kinematics.members[m].torque_nm for m in gs.shaft_members(name))
            f[self.dof(gs.member_of(name), "theta")] += torque
        return f

    # ------------------------------------------------------------------ statics
    def static_deflection(self, t: float | None = None) -> NDArray[np.float64]:
        """Static equilibrium K q = F (mean stiffness, or the stiffness at ``t``), with no
        rigid-body rotation of the drive train (φᵀ M q = 0, see the module's Supports).

        K is singular when the drive train can turn as a whole; the deflection is then the
        unique solution without that rotation, as :func:`~epicycle.dynamics.integrate.simulate`
        starts from (:func:`epicycle.dynamics.static.static_deflection`).
        """
        return static.static_deflection(
            self, self.stiffness_matrix(t), static.rigid_body_mode(self)
        )

    def mesh_deflections(self, q: ArrayLike) -> NDArray[np.float64]:
        """δ_g = g·q of every mesh instance for displacements ``q``."""
        return self.mesh_gradients @ np.asarray(q, dtype=float)

    @property
    def mesh_names(self) -> tuple[str, ...]:
        return tuple(self.plan.instances)
