"""Faults: typed tooth faults and bearing defects, where they sit (gear, tooth, flank; a
bearing), and how they are written on a command line.

A fault is an object of one of the fault types, made directly in Python:

>>> from epicycle.gearset.faults import MissingTooth, RootCrack
>>> MissingTooth("p2r_1")
MissingTooth(gear='p2r_1', tooth=0, flank='both', stage=None)
>>> crack = RootCrack("p2s_1", depth_m=2e-3, flank="s2-p2s")
>>> crack.spec
'crack:p2s_1:depth=2mm:flank=s2-p2s'

or read from the text ``KIND:GEAR[:key=value]...`` by :func:`parse_fault`, for example::

    missing_tooth:p1_1             tooth 0 of planet 1 of group p1 is missing
    missing_tooth:p2r_2:tooth=5    tooth 5 of planet 2 of group p2r
    crack:p2s_1:depth=2mm          a 2 mm root crack on tooth 0 of planet p2s_1
    crack:s1:tooth=3:depth=1.5mm:angle=45deg:flank=s1-p1
    pitting:p1_1:radius=38mm:extent=2mm:width=5mm:depth=0.2mm

``GEAR`` is a sun (``s1``), a ring (``r``; add ``:stage=1`` when it has several toothed
sections), a planet ``<group>_<number>`` or a fixed-axis gear (``g1``, whose tooth 0 is
at the pitch point of its first mesh at t = 0). Teeth are numbered from 0: a planet's tooth 0
is the one at the first pitch passage (t ≥ 0) of its sun-side mesh, a sun's tooth 0 the
one at planet 1 at t = 0, a ring's tooth 0 the one at planet 1's first passage (see
:mod:`epicycle.stiffness.phasing`). ``flank`` names the mesh whose loaded flank is damaged,
or ``both`` (the default; a missing tooth always has both).

A bearing defect is written ``KIND:BEARING[:key=value]...`` (``bearing_outer``,
``bearing_inner``, ``bearing_element``): ``BEARING`` is a shaft's bearing (``issa``) or
``<bearing>_<n>`` for planet n's (``pl_1``), its options ``width`` and ``depth`` of the
spall; it has no tooth, flank or stage. Both kinds are a :class:`Fault`, with their own
bases :class:`ToothFault` and :class:`BearingDefect`.

A fault object checks its own values when it is made (:class:`FaultSpecError`, naming
the field, the value and what is valid); whether its gear, tooth and flank exist in a
gear set is checked by :meth:`Fault.place`, which every user of a fault calls
before any work (:func:`parse_fault` does it at once).

The registry
------------
:data:`FAULT_KINDS` maps each kind's name to its :class:`FaultKind`: the class, its
parameters (:class:`FaultParameter`: option name, field, quantity and unit, meaning;
the default is the class field's) and its help text. :func:`parse_fault`,
:attr:`Fault.spec` (the text a fault is written as), the ``epicycle faults``
listing and the tests are all derived from it. The mesh stiffness dispatches on the
fault's type (:func:`epicycle.stiffness.damage.damage_of`).

Adding a fault kind is one class, one registry entry and its tests:

1. a frozen dataclass subclass of :class:`ToothFault` (or :class:`BearingDefect`) here,
   its parameters as fields in
   SI units (with defaults for the optional ones), decorated with
   :func:`register_fault` — the registry entry: its name on the command line, its
   :class:`FaultParameter` list, its help text and an example;
2. its tests in ``tests/gearset/test_faults.py`` (the registry's round trip runs for
   every kind by itself; add what is particular to the new one);
3. if it changes the tooth model's stiffness, its ``@damage_of.register`` function in
   :mod:`epicycle.stiffness.damage` (a fault type nothing handles is refused there with
   a :class:`TypeError` naming it).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import KW_ONLY, MISSING, dataclass, field, fields
from typing import ClassVar, TypeVar

from epicycle.errors import EpicycleError
from epicycle.gearset.model import GearSet
from epicycle.units import DIMENSIONS, UnitError, to_si

__all__ = [
    "DEFAULT_CRACK_ANGLE_RAD",
    "FAULT_KINDS",
    "BearingDefect",
    "Fault",
    "FaultKind",
    "FaultParameter",
    "FaultSpecError",
    "InnerRaceDefect",
    "MissingTooth",
    "OuterRaceDefect",
    "PlacedFault",
    "RollingElementDefect",
    "RootCrack",
    "SurfacePitting",
    "ToothFault",
    "bearing_of",
    "bearing_targets",
    "parse_fault",
    "register_fault",
]

#: Crack angle to the tooth centre line used by Tian (2004), Wu et al. (2008) and
#: Liang et al. (2014): 45 degrees.
DEFAULT_CRACK_ANGLE_RAD = math.radians(45.0)


class FaultSpecError(EpicycleError, ValueError):
    """A fault specification that cannot be used; the message says what is valid."""


@dataclass(frozen=True)
class FaultParameter:
    """One parameter of a fault kind.

    Attributes
    ----------
    option
        Its name on the command line (``depth``).
    attribute
        The field of the fault class holding it, in SI units (``depth_m``).
    quantity
        Its kind of quantity, a key of :data:`epicycle.units.DIMENSIONS` (``"length"``).
    unit
        The unit it is written in by :attr:`Fault.spec` (``"mm"``).
    meaning
        What it is, for the help.
    low, high
        Its valid range in SI units; ``low_open`` excludes ``low`` itself.
    """

    option: str
    attribute: str
    quantity: str
    unit: str
    meaning: str
    low: float = 0.0
    high: float = math.inf
    low_open: bool = False

    def check(self, owner: str, value: object) -> float:
        """``value`` as a float, or :class:`FaultSpecError` naming it and the valid range."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise FaultSpecError(f"{owner}.{self.attribute} must be a number; got {value!r}")
        number = float(value)
        too_low = number <= self.low if self.low_open else number < self.low
        if not math.isfinite(number) or too_low or number > self.high:
            bracket = "(" if self.low_open else "["
            high = "inf)" if math.isinf(self.high) else f"{self.high!r}]"
            hint = " (was it given in degrees?)" if self.quantity == "angle" else ""
            raise FaultSpecError(
                f"{owner}.{self.attribute} ({self.meaning}) must lie in "
                f"{bracket}{self.low!r}, {high} {DIMENSIONS[self.quantity][0]}; got {value!r}"
                + hint
            )
        return number

    def format(self, value: float) -> str:
        """``option=value`` in :attr:`unit`, as :func:`parse_fault` reads it back."""
        return f"{self.option}={value / to_si(f'1 {self.unit}', self.quantity):.12g}{self.unit}"


@dataclass(frozen=True)
class FaultKind:
    """A registered fault kind.

    Attributes
    ----------
    name
        Its name on the command line (``"crack"``).
    cls
        Its class (:class:`RootCrack`).
    parameters
        Its parameters besides the class's ``placement_options`` (tooth, flank, stage).
    example
        A fault of this kind as :attr:`Fault.spec` writes it, for the help.
    """

    name: str
    cls: type[Fault]
    parameters: tuple[FaultParameter, ...]
    example: str

    @property
    def help(self) -> str:
        """What the kind is: the first line of its class's docstring."""
        return (self.cls.__doc__ or "").strip().splitlines()[0]

    def default(self, parameter: FaultParameter) -> float | None:
        """The parameter's default (its class field's), ``None`` if it is required."""
        default = {f.name: f.default for f in fields(self.cls)}[parameter.attribute]
        return None if default is MISSING else default


#: Fault kinds by their name on the command line, in registration order.
FAULT_KINDS: dict[str, FaultKind] = {}

_Fault = TypeVar("_Fault", bound="type[Fault]")


def register_fault(
    name: str, *, parameters: tuple[FaultParameter, ...] = (), example: str
) -> Callable[[_Fault], _Fault]:
    """Class decorator: enter a :class:`Fault` subclass in :data:`FAULT_KINDS` as
    ``name`` (see :class:`FaultKind`; its help text is the class's docstring)."""

    def register(cls: _Fault) -> _Fault:
        if name in FAULT_KINDS:
            raise ValueError(f"fault kind {name!r} is registered already")
        cls.kind = name
        FAULT_KINDS[name] = FaultKind(name, cls, parameters, example)
        return cls

    return register


@dataclass(frozen=True)
class Fault:
    """A fault of a gear set: the base of :class:`ToothFault` (a damaged tooth) and
    :class:`BearingDefect` (a defect of a rolling bearing); it is not made itself.

    Parameters
    ----------
    spec
        The text the fault is written as; made from the fields when not given
        (:func:`parse_fault` keeps the text it read).

    Raises
    ------
    FaultSpecError
        For a field of the wrong type or a parameter outside its range, naming it.
    """

    #: Its name in :data:`FAULT_KINDS` (set by :func:`register_fault`).
    kind: ClassVar[str] = ""
    #: The options of :func:`parse_fault` that say where the fault sits, besides its
    #: target (the gear or bearing after the kind), with their meanings.
    placement_options: ClassVar[dict[str, str]] = {}

    _: KW_ONLY
    spec: str = field(default="", compare=False, repr=False)

    def __post_init__(self) -> None:
        name = type(self).__name__
        entry = FAULT_KINDS.get(type(self).kind)
        if entry is None or entry.cls is not type(self):
            raise TypeError(f"{name} is not a registered fault kind; kinds: {_kinds()}")
        self._check_placement(name)
        for parameter in entry.parameters:
            value = parameter.check(name, getattr(self, parameter.attribute))
            object.__setattr__(self, parameter.attribute, value)
        if not self.spec:
            object.__setattr__(self, "spec", self.format())

    def _check_placement(self, name: str) -> None:
        """Refuse (:class:`FaultSpecError`, naming ``name``'s field) a placement field of
        the wrong type."""
        raise NotImplementedError

    @property
    def target(self) -> str:
        """What the fault sits on, as written after its kind (a gear, a bearing)."""
        raise NotImplementedError

    @property
    def registered(self) -> FaultKind:
        """This fault's entry in :data:`FAULT_KINDS`."""
        return FAULT_KINDS[type(self).kind]

    @property
    def parameters(self) -> dict[str, float]:
        """The kind's parameters by option name, in SI units."""
        return {p.option: getattr(self, p.attribute) for p in self.registered.parameters}

    def _parameter_parts(self) -> list[str]:
        """The parameters as ``option=value``, defaults left out."""
        entry = self.registered
        return [p.format(getattr(self, p.attribute)) for p in entry.parameters
                if getattr(self, p.attribute) != entry.default(p)]  # fmt: skip

    def format(self) -> str:
        """The fault written as :func:`parse_fault` reads it (defaults left out)."""
        return ":".join([self.kind, self.target, *self._parameter_parts()])

    def place(self, gearset: GearSet) -> PlacedFault:
        """The fault on ``gearset``: its key and the meshes whose flank it damages (none
        for a bearing defect).

        Raises
        ------
        FaultSpecError
            If where the fault sits is not in ``gearset``; the message lists what is.
        """
        raise NotImplementedError

    @classmethod
    def parse_placement(cls, gearset: GearSet, target: str, options: dict[str, str]) -> dict:
        """The fields besides the target and the parameters of a fault read by
        :func:`parse_fault` (``options``: its :attr:`placement_options` as written), checked
        on ``gearset`` before anything else; or :class:`FaultSpecError`."""
        raise NotImplementedError


@dataclass(frozen=True)
class ToothFault(Fault):
    """A damaged tooth: the base of the tooth fault types (:class:`MissingTooth`,
    :class:`RootCrack`, :class:`SurfacePitting`; it is not made itself).

    Parameters
    ----------
    gear
        The gear as written on the command line: a sun (``"s1"``), a ring (``"r"``), a
        planet (``"p1_1"``) or a fixed-axis gear (``"g1"``).
    tooth
        Tooth number from 0 (see the module's docstring for where tooth 0 is).
    flank
        Name of the mesh whose loaded flank is damaged, or ``"both"``.
    stage
        The stage of a ring's toothed section; needed only for a ring with several.
    spec
        As :class:`Fault`'s.

    Raises
    ------
    FaultSpecError
        For a field of the wrong type or a parameter outside its range, naming it.
    """

    #: False for a kind that damages the whole tooth: ``flank`` must stay ``"both"``.
    chooses_flank: ClassVar[bool] = True
    placement_options: ClassVar[dict[str, str]] = {
        "tooth": "tooth number, from 0",
        "flank": "the mesh whose loaded flank is damaged, or 'both'",
        "stage": "the stage of the ring's toothed section (rings with several sections)",
    }

    gear: str
    _: KW_ONLY
    tooth: int = 0
    flank: str = "both"
    stage: str | None = None

    def _check_placement(self, name: str) -> None:
        if not isinstance(self.gear, str) or not self.gear:
            raise FaultSpecError(
                f"{name}.gear must be a gear name such as 'p1_1'; got {self.gear!r}"
            )
        if isinstance(self.tooth, bool) or not isinstance(self.tooth, int) or self.tooth < 0:
            raise FaultSpecError(f"{name}.tooth must be a whole number from 0; got {self.tooth!r}")
        if not isinstance(self.flank, str) or not self.flank:
            raise FaultSpecError(f"{name}.flank must be a mesh name or 'both'; got {self.flank!r}")
        if isinstance(self.stage, int) and not isinstance(self.stage, bool):
            object.__setattr__(self, "stage", str(self.stage))
        if self.stage is not None and (not isinstance(self.stage, str) or not self.stage):
            raise FaultSpecError(f"{name}.stage must be a stage id or None; got {self.stage!r}")

    @property
    def target(self) -> str:
        """The gear, as written."""
        return self.gear

    def format(self) -> str:
        """The fault written as :func:`parse_fault` reads it (defaults left out)."""
        parts = [self.kind, self.gear]
        if self.stage is not None:
            parts.append(f"stage={self.stage}")
        if self.tooth:
            parts.append(f"tooth={self.tooth}")
        parts += self._parameter_parts()
        if self.flank != "both":
            parts.append(f"flank={self.flank}")
        return ":".join(parts)

    def place(self, gearset: GearSet) -> PlacedFault:
        """The fault on ``gearset``: its gear key and the meshes whose flank it damages.

        Raises
        ------
        FaultSpecError
            If the gear, its stage, the tooth or the flank is not in ``gearset``; the
            message lists what is. Also if a mesh the fault damages has a stiffness the
            description fixes (``mesh_stiffness``): damage changes the tooth-pair
            stiffness of the potential energy method, which such a mesh does not use.
        """
        key, flanks = _placement(gearset, type(self), self.gear, self.stage, self.tooth,
                                 self.flank)  # fmt: skip
        return PlacedFault(self, key, flanks)

    @classmethod
    def parse_placement(cls, gearset: GearSet, target: str, options: dict[str, str]) -> dict:
        stage, flank = options.get("stage"), options.get("flank", "both")
        _gear_meshes(gearset, target, stage)  # the gear is checked before the tooth
        try:
            tooth = int(options.get("tooth", "0"))
        except ValueError:
            raise FaultSpecError("tooth must be a whole number") from None
        _placement(gearset, cls, target, stage, tooth, flank)
        return {"tooth": tooth, "flank": flank, "stage": stage}


@register_fault(
    "missing_tooth",
    example="missing_tooth:p1_1",
)
@dataclass(frozen=True)
class MissingTooth(ToothFault):
    """A missing (broken-off) tooth: its pairs carry no load.

    >>> MissingTooth("p1_1", tooth=3).spec
    'missing_tooth:p1_1:tooth=3'
    """

    chooses_flank: ClassVar[bool] = False


@register_fault(
    "crack",
    parameters=(
        FaultParameter("depth", "depth_m", "length", "mm", "crack depth from the root"),
        FaultParameter(
            "angle",
            "angle_rad",
            "angle",
            "deg",
            "crack angle to the tooth centre line (default 45°)",
            high=math.pi / 2,
            low_open=True,
        ),
    ),
    example="crack:p2s_1:depth=2mm:flank=s2-p2s",
)
@dataclass(frozen=True)
class RootCrack(ToothFault):
    """A straight crack from the root of the loaded flank, across the face width.

    ``depth_m``: its length from the root (m); ``angle_rad``: its angle to the tooth
    centre line, in (0, π/2] (rad).

    >>> RootCrack("p1_1", depth_m=1.5e-3, angle_rad=0.5).angle_rad
    0.5
    """

    depth_m: float
    angle_rad: float = DEFAULT_CRACK_ANGLE_RAD


@register_fault(
    "pitting",
    parameters=(
        FaultParameter(
            "radius",
            "center_radius_m",
            "length",
            "mm",
            "radius of the pitted band's centre on the flank",
            low_open=True,
        ),
        FaultParameter(
            "extent", "radial_extent_m", "length", "mm", "radial extent of the pitted band"
        ),
        FaultParameter(
            "width", "width_lost_m", "length", "mm", "face width lost to pits inside the band"
        ),
        FaultParameter("depth", "depth_m", "length", "mm", "pit depth"),
    ),
    example="pitting:s1:tooth=4:radius=52mm:extent=2mm:width=5mm:depth=0.2mm",
)
@dataclass(frozen=True)
class SurfacePitting(ToothFault):
    """A pitted band of the loaded flank (pits side by side).

    ``center_radius_m``: radius of the band's centre on the flank; ``radial_extent_m``:
    its radial extent; ``width_lost_m``: face width lost to pits inside it;
    ``depth_m``: pit depth (all in metres).

    >>> SurfacePitting("p1_1", 0.038, 2e-3, 5e-3, 2e-4).spec
    'pitting:p1_1:radius=38mm:extent=2mm:width=5mm:depth=0.2mm'
    """

    center_radius_m: float
    radial_extent_m: float
    width_lost_m: float
    depth_m: float


@dataclass(frozen=True)
class BearingDefect(Fault):
    """A localized defect of a rolling bearing: the base of the three locations
    (:class:`OuterRaceDefect`, :class:`InnerRaceDefect`, :class:`RollingElementDefect`;
    it is not made itself).

    ``bearing`` names the bearing, ``<bearing>_<n>`` for the bearing of planet n of a
    planet group (``pl_1``). The defect strikes at BPFO, BPFI or 2 × BSF
    (:mod:`epicycle.gearset.bearings`) with a random slip of the interval of
    :attr:`SLIP` (Randall & Antoni 2011: 1–2 %). It is a spall ``width_m`` long in the
    rolling direction and ``depth_m`` deep: each element crossing it drops in and the
    bearing loses the part of its support that element carried, which follows from the
    bearing's load, its geometry and where the defect is in the load zone
    (:mod:`epicycle.dynamics.bearing_defect`). It damages no tooth.
    """

    #: Where the defect is: ``"outer"``, ``"inner"`` or ``"element"``.
    location: ClassVar[str] = ""
    #: Standard deviation of each interval between strikes, as a fraction of its mean.
    SLIP: ClassVar[float] = 0.015

    bearing: str
    width_m: float
    #: A spall's depth; deeper than an element can drop into it (w²/8R, a few µm to tens
    #: of µm), the depth no longer matters.
    depth_m: float = 1e-4

    def _check_placement(self, name: str) -> None:
        if not isinstance(self.bearing, str) or not self.bearing:
            raise FaultSpecError(
                f"{name}.bearing must be a bearing's name, or <bearing>_<n> for planet n's "
                f"bearing, such as 'pl_1'; got {self.bearing!r}"
            )

    @property
    def target(self) -> str:
        """The bearing, as written."""
        return self.bearing

    def place(self, gearset: GearSet) -> PlacedFault:
        """The defect on ``gearset``: its bearing as written, damaging no mesh.

        Raises
        ------
        FaultSpecError
            If ``gearset`` has no such bearing; the message lists those it has.
        """
        bearing_of(gearset, self.bearing)
        return PlacedFault(self, self.bearing, ())

    @classmethod
    def parse_placement(cls, gearset: GearSet, target: str, options: dict[str, str]) -> dict:
        bearing_of(gearset, target)
        return {}


def bearing_of(gearset: GearSet, target: str) -> tuple[str, int | None]:
    """(bearing name, 0-based planet or None) of a bearing defect's target, or
    :class:`FaultSpecError` listing the bearings."""
    bearings = gearset.bearings
    name, _, number = target.rpartition("_")
    if target in bearings and bearings[target].planet_carrier is None:
        return target, None
    if name in bearings and bearings[name].planet_carrier is not None and number.isdigit():
        group = gearset.planet_groups[bearings[name].on]
        if 1 <= int(number) <= group.count:
            return name, int(number) - 1
    listed = ", ".join(bearing_targets(gearset)) or f"none (gear set {gearset.name!r} has none)"
    raise FaultSpecError(
        f"no bearing {target!r}: a bearing defect names a shaft's bearing, or "
        f"<bearing>_<n> for planet n's; bearings: {listed}"
    )


def bearing_targets(gearset: GearSet) -> list[str]:
    """What a bearing defect may name: each shaft bearing, each planet's bearing."""
    bearings = gearset.bearings
    listed = [b for b, layout in bearings.items() if layout.planet_carrier is None]
    listed += [f"{b}_{n}" for b, layout in bearings.items() if layout.planet_carrier is not None
               for n in range(1, gearset.planet_groups[layout.on].count + 1)]  # fmt: skip
    return listed


_BEARING_PARAMETERS = (
    FaultParameter(
        "width", "width_m", "length", "mm", "length of the defect along the rolling direction",
        low_open=True, high=0.1,
    ),
    FaultParameter(
        "depth", "depth_m", "length", "mm", "depth of the defect", low_open=True, high=0.1
    ),
)  # fmt: skip


@register_fault("bearing_outer", parameters=_BEARING_PARAMETERS,
                example="bearing_outer:pl_1:width=2mm")  # fmt: skip
@dataclass(frozen=True)
class OuterRaceDefect(BearingDefect):
    """A localized defect on a bearing's outer race: strikes at BPFO.

    >>> OuterRaceDefect("issa", width_m=2e-3).spec
    'bearing_outer:issa:width=2mm'
    >>> OuterRaceDefect("issa", width_m=1e-3, depth_m=2e-5).spec
    'bearing_outer:issa:width=1mm:depth=0.02mm'
    """

    location: ClassVar[str] = "outer"


@register_fault("bearing_inner", parameters=_BEARING_PARAMETERS,
                example="bearing_inner:issa:width=1mm")  # fmt: skip
@dataclass(frozen=True)
class InnerRaceDefect(BearingDefect):
    """A localized defect on a bearing's inner race: strikes at BPFI."""

    location: ClassVar[str] = "inner"


@register_fault("bearing_element", parameters=_BEARING_PARAMETERS,
                example="bearing_element:hssa:width=1mm")  # fmt: skip
@dataclass(frozen=True)
class RollingElementDefect(BearingDefect):
    """A localized defect on a rolling element: strikes at 2 × BSF."""

    location: ClassVar[str] = "element"


@dataclass(frozen=True)
class PlacedFault:
    """A fault placed on a gear set (:meth:`Fault.place`).

    Attributes
    ----------
    fault
        The fault.
    gear
        The gear as a key of :attr:`GearSet.gears` extended to planets: a sun
        (``"s1"``), a ring section (``"r.1"``) or a planet (``"p1_1"``); for a bearing
        defect, its bearing as written.
    flanks
        Names of the meshes whose loaded flank is damaged (all the gear's meshes for
        ``both``; none for a bearing defect).
    """

    fault: Fault
    gear: str
    flanks: tuple[str, ...]

    @property
    def tooth(self) -> int:
        """Tooth number from 0 (of a :class:`ToothFault`)."""
        return self.fault.tooth

    @property
    def spec(self) -> str:
        """The text the fault is written as."""
        return self.fault.spec

    def affects(self, mesh: str, gear: str) -> bool:
        """True if this fault changes the teeth of ``gear`` in mesh type ``mesh``."""
        return gear == self.gear and mesh in self.flanks


def _kinds() -> str:
    return ", ".join(FAULT_KINDS)


def _gear_meshes(gearset: GearSet, gear: str, stage: str | None) -> tuple[str, list[str]]:
    """(gear key, names of its meshes) of a gear as written, or :class:`FaultSpecError`."""
    rings = {s.ring for s in gearset.stages.values()}
    if gear in rings:
        stages = [s.id for s in gearset.stages.values() if s.ring == gear]
        stage = stage if stage is not None else stages[0] if len(stages) == 1 else None
        if stage not in stages:
            raise FaultSpecError(
                f"ring {gear!r} has toothed sections in stages {', '.join(stages)}; add :stage=N"
            )
        return f"{gear}.{stage}", [
            m.name for m in gearset.stages[stage].meshes if m.member_a == gear
        ]
    for layout in gearset.stages.values():
        if gear == layout.sun:
            return gear, [m.name for m in layout.meshes if m.member_a == gear]
    for group in gearset.planet_groups.values():
        if gear in group.planet_names:
            meshes = gearset.stages[group.stage].meshes
            return gear, [m.name for m in meshes if group.name in (m.member_a, m.member_b)]
    for pstage in gearset.parallel_stages.values():
        if gear in pstage.gears:  # a fixed-axis gear: it meets its mate once per revolution
            return gear, [m.name for m in pstage.meshes if gear in (m.gear_a, m.gear_b)]
    raise FaultSpecError(f"no gear {gear!r}; gears: {_valid_gears(gearset)}")


def _valid_gears(gearset: GearSet) -> str:
    names = [s.sun for s in gearset.stages.values()]
    names += sorted({s.ring for s in gearset.stages.values()})
    names += [n for g in gearset.planet_groups.values() for n in g.planet_names]
    names += [g for s in gearset.parallel_stages.values() for g in s.train]
    return ", ".join(names)


def _teeth(gearset: GearSet, key: str) -> int:
    for pstage in gearset.parallel_stages.values():
        if key in pstage.gears:
            return pstage.gears[key]
    return gearset.gear(key).teeth


def _placement(
    gearset: GearSet, cls: type[ToothFault], gear: str, stage: str | None, tooth: int, flank: str
) -> tuple[str, tuple[str, ...]]:
    """(gear key, damaged flanks) of a fault on ``gearset``, or :class:`FaultSpecError`."""
    key, meshes = _gear_meshes(gearset, gear, stage)
    teeth = _teeth(gearset, key)
    if not 0 <= tooth < teeth:
        raise FaultSpecError(f"{gear} has {teeth} teeth, numbered 0 to {teeth - 1}")
    if not cls.chooses_flank and flank != "both":
        raise FaultSpecError(f"a {cls.kind.replace('_', ' ')} has no flank to choose")
    if flank != "both" and flank not in meshes:
        raise FaultSpecError(f"flank must be 'both' or one of {', '.join(meshes)}")
    flanks = tuple(meshes) if flank == "both" else (flank,)
    fixed = [
        m for m in flanks if m in gearset.meshes and gearset.meshes[m].fixed_stiffness is not None
    ]
    if fixed:
        raise FaultSpecError(
            f"mesh {fixed[0]} has a fixed stiffness in the description (mesh_stiffness); "
            "tooth damage needs the potential-energy mesh stiffness, so leave that mesh's "
            "stiffness out to simulate it"
        )
    return key, flanks


def parse_fault(spec: str, gearset: GearSet) -> Fault:
    """Read a fault written as ``KIND:TARGET[:key=value]...`` and check it on ``gearset``.

    ``TARGET`` is a gear for a tooth fault, a bearing for a bearing defect. The fault
    keeps ``spec`` as its :attr:`~Fault.spec`.

    >>> from epicycle.gearset import load_preset
    >>> fault = parse_fault("crack:p1_1:depth=2mm", load_preset("li2017"))
    >>> type(fault).__name__, fault.depth_m, fault.spec
    ('RootCrack', 0.002, 'crack:p1_1:depth=2mm')

    Raises
    ------
    FaultSpecError
        If the kind, the gear or bearing, the tooth, flank or stage or a parameter is not
        valid; the message lists what is.
    """
    parts = [p.strip() for p in spec.strip().split(":")]
    if len(parts) < 2 or not parts[0] or not parts[1]:
        raise FaultSpecError(
            f"fault {spec!r}: write KIND:GEAR[:key=value]..., e.g. 'missing_tooth:p1_1', or "
            f"KIND:BEARING[:key=value]..., e.g. 'bearing_outer:pl_1:width=2mm'; "
            f"kinds: {_kinds()}"
        )
    kind, target, options = parts[0], parts[1], parts[2:]
    if kind not in FAULT_KINDS:
        bearing_kinds = [k for k, e in FAULT_KINDS.items() if issubclass(e.cls, BearingDefect)]
        if kind.startswith("bearing_"):
            where = ", ".join(f"{k} ({FAULT_KINDS[k].cls.location})" for k in bearing_kinds)
            raise FaultSpecError(
                f"fault {spec!r}: unknown bearing defect {kind!r}; a bearing defect is on the "
                f"outer race, the inner race or an element: {where}"
            )
        raise FaultSpecError(f"fault {spec!r}: unknown kind {kind!r}; kinds: {_kinds()}")
    entry = FAULT_KINDS[kind]
    allowed = {**entry.cls.placement_options, **{p.option: p.meaning for p in entry.parameters}}
    values: dict[str, str] = {}
    for option in options:
        match = re.fullmatch(r"([a-z_]+)\s*=\s*(.+)", option)
        if not match or match.group(1) not in allowed:
            listed = "; ".join(f"{k} ({v})" for k, v in allowed.items())
            raise FaultSpecError(f"fault {spec!r}: cannot use {option!r}; options: {listed}")
        values[match.group(1)] = match.group(2).strip()
    try:
        placement = entry.cls.parse_placement(gearset, target, values)
    except FaultSpecError as exc:
        raise FaultSpecError(f"fault {spec!r}: {exc}") from None
    parameters: dict[str, float] = {}
    for parameter in entry.parameters:
        if parameter.option not in values:
            if entry.default(parameter) is None:
                raise FaultSpecError(
                    f"fault {spec!r}: {kind} needs {parameter.option}= ({parameter.meaning})"
                )
            continue
        try:
            parameters[parameter.attribute] = to_si(values[parameter.option], parameter.quantity)
        except UnitError as exc:
            raise FaultSpecError(f"fault {spec!r}: {parameter.option}: {exc}") from None
    try:
        return entry.cls(target, spec=spec, **placement, **parameters)
    except FaultSpecError as exc:
        raise FaultSpecError(f"fault {spec!r}: {exc}") from None
