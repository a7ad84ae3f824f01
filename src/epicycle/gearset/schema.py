"""The gear-set description: pydantic models of the TOML file, in SI after validation.

A description has five parts:

``[gear_defaults]``
    module and pressure angle shared by every gear that does not give its own.
``[materials.<name>]``
    Young's modulus and Poisson's ratio.
``[members.<name>]``
    the central bodies: suns (a sun is one gear: body and teeth), rings (a body; its
    teeth are given per stage, so one ring part may carry several toothed sections)
    and carriers.
    Fixed-axis gears of parallel stages are members too (``type = "gear"``): tooth
    count first, geometry, mass and supports only where the analysis needs them.
``[stages.<id>]``
    one stage. A planetary stage: ``kind = "simple"`` (sun, ring, one planet group) or
    ``kind = "meshed_planet"`` (sun, sun-side planets meshing ring-side planets,
    ring), which sun, ring and carrier it uses, the number of planets, the ring's
    toothing in this stage, the planet groups, the mesh damping constants and, where a
    published model fixes it, the mesh stiffness. A fixed-axis stage: ``kind =
    "parallel"`` and the ``gears`` of its train in mesh order (a pair, or a pair with
    idlers between).
``[shafts.<name>]`` (optional)
    the members fixed on one shaft (a sun and the parallel gear it drives, a pinion and
    a wheel), turning together; the torsional stiffness between neighbours is optional.
``[bearings.<name>]`` (optional)
    rolling-element bearings: what they sit on (a shaft, a member or a planet group),
    the number of rolling elements, their and the pitch diameter, the contact angle.
``[operating]``
    the fixed member, the driven member and its speed, the member the load torque
    acts on and the torque.

Quantities are plain SI numbers or strings with units (``"3.5 mm"``); after validation
every field holds an SI float. Unknown keys are errors, so a typo never passes silently.

Only tooth counts, the layout and the operating point are required. Every other field
is optional and says which use needs it (:mod:`epicycle.gearset.requirements`): module
and pressure angle the involute geometry, face widths and materials the mesh stiffness,
masses, inertias, bearings and mesh damping the dynamic model. A field left out is never
replaced by a guess: what needs it is unavailable, and the command that needs it lists
every such field (:meth:`epicycle.gearset.GearSet.require`).
"""

import math
import re
from typing import Annotated, Any, Literal, Self

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationInfo,
    WithJsonSchema,
    model_validator,
)
from pydantic_core import PydanticCustomError

from epicycle.gearset.errors import GeometryUnavailableError, Problem
from epicycle.gearset.geometry import GearGeometry
from epicycle.gearset.plausibility import implausible
from epicycle.gearset.requirements import needed_for
from epicycle.units import DIMENSIONS, UnitError, to_si

__all__ = [
    "BearingSupport",
    "CarrierMember",
    "FixedMeshStiffness",
    "GearDefaults",
    "GearMember",
    "GearSetSpec",
    "Material",
    "MeshDamping",
    "MeshStiffnessTable",
    "MeshedPlanetStage",
    "OperatingCondition",
    "ParallelStage",
    "PlanetGroupSpec",
    "RingMember",
    "RollingBearingSpec",
    "ShaftSpec",
    "SimpleStage",
    "SunMember",
    "Toothing",
    "TorsionalSupport",
]

_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9]*$")


def _quantity(
    kind: str,
    *,
    positive: bool = False,
    nonnegative: bool = False,
    below: float | None = None,
    above: float | None = None,
    plausible: str | None = None,
) -> Any:
    """An SI float field read from a number or a unit string, with its bounds.

    ``plausible`` names the field's row of :data:`~epicycle.gearset.plausibility.RANGES`.
    """
    unit, example = DIMENSIONS[kind]

    def out_of_range(value: object, text: str) -> PydanticCustomError:
        if isinstance(value, int | float):
            text += f"; a bare number is read in SI units ({unit}): write e.g. '{example}'"
        return PydanticCustomError("quantity", text)

    def bound(limit: float) -> str:
        if kind == "angle":
            return f"{math.degrees(limit):g}°"
        return f"{limit:.4g} {unit}"

    def convert(value: object, info: ValidationInfo) -> float:
        try:
            si = to_si(value, kind)
        except UnitError as exc:
            raise PydanticCustomError("quantity", str(exc)) from None
        if not math.isfinite(si):
            raise PydanticCustomError("quantity", f"must be finite, got {value!r}")
        if positive and si <= 0:
            raise PydanticCustomError("quantity", f"must be positive, got {value!r}")
        if nonnegative and si < 0:
            raise PydanticCustomError("quantity", f"must not be negative, got {value!r}")
        if below is not None and si >= below:
            raise out_of_range(value, f"must be below {bound(below)}, got {value!r}")
        if above is not None and si <= above:
            raise out_of_range(value, f"must be above {bound(above)}, got {value!r}")
        if plausible is not None:
            reason = implausible(plausible, info.field_name or kind, value, si)
            if reason:
                raise PydanticCustomError("implausible", reason)
        return si

    # The JSON Schema says what a TOML file may hold: a bare SI number, held to the bounds
    # above (an editor marks it as it is typed), or a unit string (checked on loading).
    number: dict[str, Any] = {"type": "number"}
    if positive:
        number["exclusiveMinimum"] = 0
    if nonnegative:
        number["minimum"] = 0
    if above is not None:
        number["exclusiveMinimum"] = above
    if below is not None:
        number["exclusiveMaximum"] = below
    accepted = {"anyOf": [number, {"type": "string"}], "unit": unit}
    return Annotated[float, BeforeValidator(convert), WithJsonSchema(accepted)]


Module = _quantity("length", positive=True, plausible="module")
FaceWidth = _quantity("length", positive=True, plausible="face_width")
Diameter = _quantity("length", positive=True, plausible="diameter")
BoreDiameter = _quantity("length", positive=True, plausible="bore_diameter")
# Masses and inertias are judged against the size of their own body, once every field is
# read (plausibility.implausible_bodies).
Mass = _quantity("mass", positive=True)
Inertia = _quantity("inertia", positive=True)
Modulus = _quantity("pressure", positive=True, plausible="youngs_modulus")
BearingStiffness = _quantity("stiffness", positive=True, plausible="bearing_stiffness")
BearingDamping = _quantity("damping", nonnegative=True, plausible="bearing_damping")
TorsionalStiffness = _quantity(
    "torsional_stiffness", nonnegative=True, plausible="torsional_stiffness"
)
TorsionalDamping = _quantity("torsional_damping", nonnegative=True, plausible="torsional_damping")
DampingScale = _quantity("time", nonnegative=True, plausible="mesh_damping")
MeshStiffnessValue = _quantity("stiffness", positive=True, plausible="mesh_stiffness")
Speed = _quantity("speed", plausible="input_speed")
Torque = _quantity("torque", nonnegative=True, plausible="load_torque")
# Pressure angles in use lie between about 14.5° and 30°; the bounds catch a bare
# number meant as degrees (20 would be 20 rad).
PressureAngle = _quantity("angle", above=math.radians(5.0), below=math.radians(45.0))
Angle = _quantity("angle")
# A contact angle of a radial or angular-contact bearing: 0 (cylindrical roller, deep
# groove ball) up to below 90° (a thrust bearing's 90° has no rolling over the races).
ContactAngle = _quantity("angle", nonnegative=True, below=math.radians(90.0))
BearingLength = _quantity("length", positive=True)


def _check_name(value: str, what: str) -> str:
    if not _NAME.match(value):
        raise PydanticCustomError(
            "name",
            f"{what} name {value!r} must start with a letter and hold only letters and digits "
            "(it becomes part of mesh names such as 's1-p1' and planet names such as 'p1_1')",
        )
    return value


class _Model(BaseModel):
    # defer_build: a model's validator is built when it is first used, not when the class
    # is defined. Only GearSetSpec validates (its validator holds every nested model), so
    # loading a description builds one validator, not one per model of the description
    # (23 of them: 75 ms of `epicycle info`'s start-up).
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True, defer_build=True)


class GearDefaults(_Model):
    """Tooth data shared by every gear that does not set its own."""

    module: Module | None = Field(
        None, description="Module m of every gear that gives none (m; e.g. '3.5 mm')"
    )
    pressure_angle: PressureAngle | None = Field(
        None, description="Generating pressure angle of every gear that gives none (rad; '20 deg')"
    )


class Material(_Model):
    """Elastic constants of a gear material."""

    youngs_modulus: Modulus = Field(description="Young's modulus E (Pa; e.g. '206 GPa')")
    poisson_ratio: Annotated[float, Field(gt=0.0, lt=0.5)] = Field(
        description="Poisson's ratio ν (dimensionless, between 0 and 0.5)"
    )


class BearingSupport(_Model):
    """Radial support of a body (isotropic in x and y)."""

    stiffness: BearingStiffness = Field(description="Radial stiffness (N/m; e.g. '1e8 N/m')")
    damping: BearingDamping = Field(0.0, description="Radial damping (N·s/m; '1e5 N*s/m')")


class TorsionalSupport(_Model):
    """Rotational support of a body to the housing (N·m/rad and N·m·s/rad)."""

    stiffness: TorsionalStiffness = Field(
        0.0, description="Torsional stiffness to the housing (N·m/rad)"
    )
    damping: TorsionalDamping = Field(0.0, description="Torsional damping (N·m·s/rad)")


class Toothing(_Model):
    """The teeth of one gear (a sun, a ring section or a planet).

    Only ``teeth`` is required: it gives speeds, mesh and fault frequencies. ``module``
    and ``pressure_angle`` (here or in ``[gear_defaults]``) give the involute geometry,
    ``face_width`` and ``material`` the mesh stiffness.

    ``addendum_diameter`` and ``root_diameter`` default to the standard full-depth
    values: ``m(z + 2 + 2x)`` and ``m(z - 2.5 + 2x)`` for external gears,
    ``m(z - 2)`` and ``m(z + 2.5)`` for internal gears.

    ``bore_diameter`` (optional, external gears only) is the bore of a solid gear body:
    the body between it and the root circle is what the fillet-foundation term of the
    mesh stiffness (Sainsot et al. 2004; ``fillet_foundation=True``) lets deflect. It
    must be below the root diameter. A ring's teeth sit on a rim, for which that formula
    does not hold: a ring section refuses it.
    """

    teeth: Annotated[int, Field(ge=3, le=1000, strict=True)] = Field(
        description="Number of teeth z"
    )
    module: Module | None = needed_for(
        "geometry", "Module m (m; e.g. '3.5 mm'); [gear_defaults] gives it to every gear"
    )
    pressure_angle: PressureAngle | None = needed_for(
        "geometry", "Generating pressure angle α (rad; e.g. '20 deg'); or in [gear_defaults]"
    )
    face_width: FaceWidth | None = needed_for("stiffness", "Face width b (m; e.g. '40 mm')")
    addendum_diameter: Diameter | None = Field(
        None, description="Tip diameter (m); the standard full-depth one when omitted"
    )
    root_diameter: Diameter | None = Field(
        None, description="Root diameter (m); the standard full-depth one when omitted"
    )
    profile_shift: Annotated[float, Field(ge=-1.0, le=1.5)] = Field(
        0.0, description="Profile shift coefficient x (dimensionless; external gears)"
    )
    bore_diameter: BoreDiameter | None = Field(
        None,
        description=(
            "Bore of a solid external gear body (m), for the fillet-foundation stiffness term"
        ),
    )
    material: str | None = needed_for("stiffness", "Name of a [materials] entry")

    @property
    def has_geometry(self) -> bool:
        """Whether module and pressure angle are given (the involute geometry exists)."""
        return self.module is not None and self.pressure_angle is not None

    @property
    def module_m(self) -> float:
        if self.module is None:
            raise _unavailable("module")
        return self.module

    @property
    def pressure_angle_rad(self) -> float:
        if self.pressure_angle is None:
            raise _unavailable("pressure_angle")
        return self.pressure_angle

    def tip_and_root_radii_m(self, internal: bool) -> tuple[float, float]:
        """Tip and root radius: the diameters given, or the standard full-depth ones."""
        tip, root = GearGeometry.standard_radii(
            self.teeth, self.module_m, self.profile_shift, internal
        )
        if self.addendum_diameter is not None:
            tip = self.addendum_diameter / 2.0
        if self.root_diameter is not None:
            root = self.root_diameter / 2.0
        return tip, root


def _unavailable(field: str) -> GeometryUnavailableError:
    """A geometric quantity asked of a gear whose description leaves ``field`` out."""
    return GeometryUnavailableError(
        [
            Problem(
                (field,),
                "not given (here or in [gear_defaults]): the gear's involute geometry is "
                "unavailable",
            )
        ]
    )


class _Body(_Model):
    mass: Mass | None = needed_for("dynamics", "Mass (kg; e.g. '2.11 kg')")
    inertia: Inertia | None = needed_for(
        "dynamics", "Polar moment of inertia about the axis (kg·m²; e.g. '0.36e4 kg*mm^2')"
    )
    bearing: BearingSupport | None = needed_for("dynamics", "Radial bearing support")
    torsional_support: TorsionalSupport | None = Field(
        None, description="Torsional support to the housing (a held member needs one)"
    )


class SunMember(_Body, Toothing):
    """A sun gear: a body with one set of external teeth."""

    type: Literal["sun"] = Field(description="The member's kind: a sun")


class RingMember(_Body):
    """A ring gear body; its internal teeth are given per stage (``ring_gear``)."""

    type: Literal["ring"] = Field(description="The member's kind: a ring")


class CarrierMember(_Body):
    """A planet carrier."""

    type: Literal["carrier"] = Field(description="The member's kind: a carrier")


class GearMember(_Body, Toothing):
    """A gear on a fixed axis (a parallel stage's wheel, pinion or idler): a body with one
    set of external teeth, like a sun. Only ``teeth`` is needed for kinematics and
    diagnosis; the rest as for any gear (see :class:`Toothing`)."""

    type: Literal["gear"] = Field(description="The member's kind: a gear on a fixed axis")


Member = Annotated[SunMember | RingMember | CarrierMember | GearMember, Field(discriminator="type")]


class PlanetGroupSpec(_Body, Toothing):
    """A group of identical planets, one per carrier position of the stage."""

    name: str = Field(description="Group name; its planets are named <name>_1, <name>_2, …")

    @model_validator(mode="after")
    def _name_ok(self) -> Self:
        _check_name(self.name, "planet group")
        return self


class MeshDamping(_Model):
    """Mesh damping scale constants μ_g (s) of c_g = μ_g · mean(k_g) (Li et al. 2017, eq. 18)."""

    sun_planet: DampingScale = Field(description="μ of the sun–planet meshes (s; '2.7e-6 s')")
    ring_planet: DampingScale = Field(description="μ of the ring–planet meshes (s)")
    planet_planet: DampingScale | None = Field(
        None, description="μ of the planet–planet meshes (s); meshed-planet stages need it"
    )


class MeshStiffnessTable(_Model):
    """A mesh stiffness over one mesh period, k(φ), repeated every period.

    φ is the mesh phase in mesh periods after a tooth pair's pitch-point passage (the
    convention of ``mesh_phases``), 0 ≤ φ < 1; between the points k is interpolated
    linearly, around the period. Written out (``phase``, ``stiffness``) or read from a CSV
    file of those two columns (``file``; a header line is allowed), relative to the
    description's folder.
    """

    file: str | None = Field(
        None,
        description=(
            "CSV file with two columns: phase (mesh periods after the pitch passage, "
            "0 ≤ φ < 1) and stiffness (N/m); relative to the description's folder. Read "
            "when the table gives no points itself"
        ),
    )
    phase: list[Annotated[float, Field(ge=0.0, lt=1.0)]] | None = Field(
        None, description="Mesh phases φ of the points (mesh periods, increasing, 0 ≤ φ < 1)"
    )
    stiffness: list[MeshStiffnessValue] | None = Field(
        None, description="Mesh stiffness at each phase (N/m; e.g. '5e8 N/m')"
    )

    @model_validator(mode="after")
    def _points_ok(self) -> Self:
        if self.phase is None or self.stiffness is None:
            raise PydanticCustomError(
                "stiffness_table", "give the table's file, or its phase and stiffness lists"
            )
        if len(self.phase) != len(self.stiffness) or not self.phase:
            raise PydanticCustomError(
                "stiffness_table",
                f"phase and stiffness need the same number of points (at least one), got "
                f"{len(self.phase)} and {len(self.stiffness)}",
            )
        if any(b <= a for a, b in zip(self.phase, self.phase[1:], strict=False)):
            raise PydanticCustomError("stiffness_table", "the phases must increase")
        return self


def _stiffness_form(value: object) -> str:
    return "table" if isinstance(value, dict | MeshStiffnessTable) else "number"


# A table is written as a TOML table, a constant as a number or a string: the form
# chooses, so that a bad value is reported against the one form it was meant as.
FixedStiffness = Annotated[
    Annotated[MeshStiffnessValue, Tag("number")] | Annotated[MeshStiffnessTable, Tag("table")],
    Discriminator(_stiffness_form),
]


class FixedMeshStiffness(_Model):
    """Fixed mesh stiffness of a stage's meshes, in place of the potential-energy one.

    Published lumped models often take a constant mesh stiffness (Lin & Parker 1999:
    k_sp = k_rp = 5e8 N/m) or a measured or computed k(φ); with it a mesh needs neither
    face widths nor materials, and tooth faults on it are refused (damage changes the
    tooth-pair stiffness the potential energy method computes). Mesh kinds not given keep
    the potential-energy stiffness.
    """

    sun_planet: FixedStiffness | None = Field(
        None, description="Stiffness of the sun–planet meshes: N/m, or a k(φ) table"
    )
    ring_planet: FixedStiffness | None = Field(
        None, description="Stiffness of the ring–planet meshes: N/m, or a k(φ) table"
    )
    planet_planet: FixedStiffness | None = Field(
        None, description="Stiffness of the planet–planet meshes (meshed-planet stages)"
    )

    def of(self, kind: str) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        """The stiffness of mesh ``kind`` as (phases, N/m), or None for the TVMS."""
        value = getattr(self, kind)
        if value is None:
            return None
        if isinstance(value, MeshStiffnessTable):
            return tuple(value.phase or ()), tuple(value.stiffness or ())
        return (0.0,), (float(value),)


class _Stage(_Model):
    sun: str = Field(description="Name of the sun member")
    ring: str = Field(description="Name of the ring member")
    carrier: str = Field(description="Name of the carrier member")
    planet_count: Annotated[int, Field(ge=1, le=32, strict=True)] = Field(
        description="Number of planet positions on the carrier"
    )
    planet_angles: list[Angle] | None = Field(
        default=None,
        description=(
            "Positions of the planets on the carrier (rad; e.g. ['0 deg', '120 deg']); "
            "equally spaced when omitted"
        ),
    )
    ring_gear: Toothing = Field(description="The ring's internal teeth in this stage")
    mesh_damping: MeshDamping | None = needed_for("dynamics", "Mesh damping constants of the stage")
    mesh_stiffness: FixedMeshStiffness | None = Field(
        None,
        description=(
            "Fixed mesh stiffness per mesh kind (N/m or a k(φ) table), in place of the "
            "potential-energy one"
        ),
    )
    mesh_phases: dict[str, list[float]] | None = Field(
        default=None,
        description=(
            "Override of the computed mesh phases: mesh name → one phase per planet, in mesh "
            "periods, of a tooth pair's pitch passage after the stage's t = 0"
        ),
    )

    @model_validator(mode="after")
    def _angles_match_count(self) -> Self:
        if self.planet_angles is not None and len(self.planet_angles) != self.planet_count:
            raise PydanticCustomError(
                "planet_angles",
                f"planet_angles lists {len(self.planet_angles)} angles but planet_count is "
                f"{self.planet_count}",
            )
        return self


class SimpleStage(_Stage):
    """A simple planetary stage: sun, one planet group, ring."""

    kind: Literal["simple"] = Field(description="The stage's kind: a simple planetary stage")
    planet: PlanetGroupSpec = Field(description="The planet group")

    @property
    def planet_groups(self) -> tuple[PlanetGroupSpec, ...]:
        return (self.planet,)


class MeshedPlanetStage(_Stage):
    """A meshed-planet (double-planet) stage: sun – sun-side planet – ring-side planet – ring.

    ``ring_planet_side`` says on which side of its sun-side planet each ring-side planet
    sits, seen from the carrier centre: ``"ccw"`` (counter-clockwise, the layout of
    Li et al. 2017 Fig. 1(b)) or ``"cw"``.
    """

    kind: Literal["meshed_planet"] = Field(
        description="The stage's kind: a meshed-planet (double-planet) stage"
    )
    sun_planet: PlanetGroupSpec = Field(description="The planets meshing the sun")
    ring_planet: PlanetGroupSpec = Field(description="The planets meshing the ring")
    ring_planet_side: Literal["ccw", "cw"] = Field(
        "ccw", description="Side of its sun-side planet a ring-side planet sits on"
    )

    @property
    def planet_groups(self) -> tuple[PlanetGroupSpec, ...]:
        return (self.sun_planet, self.ring_planet)


class ParallelStage(_Model):
    """A fixed-axis stage: a train of external gears on fixed axes, in mesh order.

    ``gears`` names ``"gear"`` members: each meshes the next, so two gears are a pair and
    any gear between the first and the last is an idler. Gears on one shaft with a gear
    of another stage (the sun of a planetary stage, the wheel of the next pair) are
    joined by a ``[shafts.<name>]`` entry.
    """

    kind: Literal["parallel"] = Field(description="The stage's kind: gears on fixed axes")
    gears: Annotated[list[str], Field(min_length=2, max_length=16)] = Field(
        description="The gear members of the train in mesh order (idlers between the ends)"
    )
    mesh_damping: DampingScale | None = needed_for(
        "dynamics", "Mesh damping scale μ (s; '2.7e-6 s') of every mesh of the train"
    )

    @property
    def meshes(self) -> tuple[tuple[str, str], ...]:
        """The (driving-side, driven-side) gear names of each mesh, in train order."""
        return tuple(zip(self.gears[:-1], self.gears[1:], strict=True))


PlanetaryStage = SimpleStage | MeshedPlanetStage
Stage = Annotated[SimpleStage | MeshedPlanetStage | ParallelStage, Field(discriminator="kind")]


class ShaftSpec(_Model):
    """Members fixed on one shaft, listed along it; they turn at one speed.

    ``torsional_stiffness`` (and ``torsional_damping``) give the shaft's twist between
    each pair of neighbours in ``members`` (one value fewer than members); a shaft
    without them is rigid. Kinematics needs neither.
    """

    members: Annotated[list[str], Field(min_length=1, max_length=16)] = Field(
        description="Members fixed on the shaft, in order along it"
    )
    torsional_stiffness: list[TorsionalStiffness] | None = Field(
        None,
        description="Torsional stiffness of each section between neighbours (N·m/rad); rigid "
        "when omitted",
    )
    torsional_damping: list[TorsionalDamping] | None = Field(
        None, description="Torsional damping of each section between neighbours (N·m·s/rad)"
    )

    @model_validator(mode="after")
    def _one_value_per_section(self) -> Self:
        sections = len(self.members) - 1
        for field in ("torsional_stiffness", "torsional_damping"):
            values = getattr(self, field)
            if values is not None and len(values) != sections:
                raise PydanticCustomError(
                    "shaft_sections",
                    f"{field} lists {len(values)} values but the shaft has {sections} "
                    f"section(s) between its {len(self.members)} members",
                )
        return self


class RollingBearingSpec(_Model):
    """A rolling-element bearing: where it sits and its internal geometry.

    ``on`` is the shaft, member or planet group the bearing carries; ``race`` says which
    of its races is fixed to ``on``: ``"inner"`` for a journal on a shaft (the default for
    shafts and members), ``"outer"`` for a bearing in a bore, as in a planet gear (the
    default for planet groups: the outer race turns with the planet, the inner race sits
    on the carrier's pin). ``other`` is the body the other race is fixed to: the
    housing (``"housing"``, the default) or a member or shaft; for a planet bearing it is
    the stage's carrier and need not be given. A bearing on a planet group stands for one
    such bearing in every planet of the group.

    The characteristic frequencies need ``rolling_elements``, ``element_diameter``,
    ``pitch_diameter`` and ``contact_angle`` (0 for cylindrical rollers).
    """

    on: str = Field(description="The shaft, member or planet group the bearing carries")
    rolling_elements: Annotated[int, Field(ge=3, le=200, strict=True)] = Field(
        description="Number of rolling elements n"
    )
    element_diameter: BearingLength = Field(
        description="Rolling-element diameter d (m; e.g. '24 mm')"
    )
    pitch_diameter: BearingLength = Field(
        description="Pitch diameter D of the element centres (m; e.g. '140 mm')"
    )
    contact_angle: ContactAngle = Field(
        0.0, description="Contact angle φ (rad; '15 deg'); 0 for cylindrical rollers"
    )
    race: Literal["inner", "outer"] | None = Field(
        None,
        description="The race fixed to 'on': inner (a journal; default for shafts and "
        "members) or outer (a bore; default for planets)",
    )
    other: str | None = Field(
        None,
        description="What the other race is fixed to: 'housing' (default), a member or "
        "shaft; a planet bearing's is its carrier",
    )
    elements: Literal["rollers", "balls"] = Field(
        "rollers",
        description="The rolling elements: rollers (line contact; load grows with deflection "
        "to the 10/9) or balls (point contact; to the 3/2)",
    )
    designation: str = Field("", description="Catalogue designation, for reports")

    @model_validator(mode="after")
    def _elements_fit(self) -> Self:
        if self.element_diameter >= self.pitch_diameter:
            raise PydanticCustomError(
                "bearing_geometry",
                f"element_diameter ({self.element_diameter * 1e3:g} mm) must be below the "
                f"pitch_diameter ({self.pitch_diameter * 1e3:g} mm)",
            )
        # the elements must fit side by side on the pitch circle
        if self.rolling_elements * self.element_diameter >= math.pi * self.pitch_diameter:
            raise PydanticCustomError(
                "bearing_geometry",
                f"{self.rolling_elements} elements of {self.element_diameter * 1e3:g} mm do "
                f"not fit on a pitch circle of {self.pitch_diameter * 1e3:g} mm "
                f"(at most {math.floor(math.pi * self.pitch_diameter / self.element_diameter)})",
            )
        return self


class OperatingCondition(_Model):
    """Which member is held, which is driven at what speed, where the load torque acts.

    ``fixed`` and ``input`` take one member name (a list is accepted so that a
    description naming two members is reported as such, not misread). A gearbox of
    fixed-axis stages only holds no member: the housing holds its axes, and ``fixed``
    is left out.
    """

    # a lambda, not `list`: pydantic inspects the factory's signature, and a builtin's is
    # parsed from its text by `inspect` (a tokenizer regex compiled: 4 ms of each start-up)
    fixed: str | list[str] = Field(
        default_factory=lambda: [],
        description="The member held at rest (one if there is a planetary stage; none in a "
        "gearbox of fixed-axis stages only, whose housing holds the axes)",
    )
    input: str | list[str] = Field(description="The driven member")
    input_speed: Speed = Field(description="Speed of the input member (rad/s; '700 rpm')")
    output: str = Field(description="The member the load torque acts on")
    load_torque: Torque = Field(0.0, description="Load torque on the output (N·m; '200 N*m')")

    @property
    def fixed_members(self) -> tuple[str, ...]:
        return (self.fixed,) if isinstance(self.fixed, str) else tuple(self.fixed)

    @property
    def input_members(self) -> tuple[str, ...]:
        return (self.input,) if isinstance(self.input, str) else tuple(self.input)


def _fill_gear_defaults(data: Any) -> Any:
    """Copy ``[gear_defaults]`` into every toothing that leaves module or pressure angle out."""
    if not isinstance(data, dict):
        return data
    defaults = data.get("gear_defaults")
    if not isinstance(defaults, dict):
        return data
    shared = {k: v for k, v in defaults.items() if k in ("module", "pressure_angle")}

    def fill(toothing: Any) -> Any:
        if isinstance(toothing, dict):
            return {**shared, **toothing}
        return toothing

    out = dict(data)
    members = out.get("members")
    if isinstance(members, dict):
        out["members"] = {
            name: fill(m) if isinstance(m, dict) and m.get("type") in ("sun", "gear") else m
            for name, m in members.items()
        }
    stages = out.get("stages")
    if isinstance(stages, dict):
        new_stages = {}
        for sid, st in stages.items():
            if isinstance(st, dict) and st.get("kind") != "parallel":
                st = dict(st)
                for key in ("ring_gear", "planet", "sun_planet", "ring_planet"):
                    if key in st:
                        st[key] = fill(st[key])
            new_stages[sid] = st
        out["stages"] = new_stages
    return out


class GearSetSpec(_Model):
    """A whole gear-set description, validated field by field (SI floats inside)."""

    name: str = Field(description="Name of the gear set")
    description: str = Field("", description="One line on what it is")
    reference: str = Field("", description="Where its data come from")
    gear_defaults: GearDefaults = Field(
        default_factory=GearDefaults, description="Module and pressure angle shared by the gears"
    )
    materials: dict[str, Material] = Field(
        {}, description="Gear materials by name (the mesh stiffness needs them)"
    )
    members: dict[str, Member] = Field(
        description="Suns, rings, carriers and fixed-axis gears by name"
    )
    stages: dict[str, Stage] = Field(
        description="Planetary and fixed-axis stages by id, in the order of the train"
    )
    shafts: dict[str, ShaftSpec] = Field(
        {}, description="Members fixed on one shaft, turning together, by shaft name"
    )
    bearings: dict[str, RollingBearingSpec] = Field(
        {}, description="Rolling-element bearings by name (their characteristic frequencies)"
    )
    operating: OperatingCondition = Field(description="The operating point")

    @model_validator(mode="before")
    @classmethod
    def _defaults(cls, data: Any) -> Any:
        return _fill_gear_defaults(data)

    @model_validator(mode="after")
    def _names_ok(self) -> Self:
        for name in self.members:
            _check_name(name, "member")
        for name in self.shafts:
            _check_name(name, "shaft")
        if not self.stages:
            raise PydanticCustomError("stages", "a gear set needs at least one stage")
        return self

    @property
    def planetary_stages(self) -> dict[str, PlanetaryStage]:
        """The planetary stages (``simple`` and ``meshed_planet``), in file order."""
        return {sid: st for sid, st in self.stages.items() if not isinstance(st, ParallelStage)}

    @property
    def parallel_stages(self) -> dict[str, ParallelStage]:
        """The fixed-axis stages, in file order."""
        return {sid: st for sid, st in self.stages.items() if isinstance(st, ParallelStage)}
