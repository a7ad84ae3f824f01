"""Rolling-element bearings: where they sit, which race turns with what, and their frequencies.

A bearing has ``n`` rolling elements of diameter ``d`` on a pitch circle of diameter ``D``
at contact angle ``φ``; write γ = (d/D) cos φ. With the inner race turning at f_i and the
outer race at f_o (absolute, Hz), the rolling elements roll without slip and the cage
turns at the mean of the race speeds at the element centres (Harris & Kotzalas,
*Rolling Bearing Analysis*, 5th ed., 2007, ch. 7; Randall, *Vibration-based Condition
Monitoring*, 2011, §2.3.2):

    f_cage = f_i (1 − γ)/2 + f_o (1 + γ)/2

and with the relative speed Δ = |f_i − f_o|:

    BPFO = n |f_cage − f_o| = (n Δ / 2)(1 − γ)     elements passing a point of the outer race
    BPFI = n |f_i − f_cage| = (n Δ / 2)(1 + γ)     elements passing a point of the inner race
    BSF  = (D / 2d) Δ (1 − γ²)                     an element's spin about its own axis

A defect on a rolling element strikes the inner and the outer race once each per spin
revolution, so it repeats at **2 × BSF**; :attr:`BearingFrequencies.bsf_hz` is the spin
frequency itself, as the literature tabulates it, and
:attr:`BearingFrequencies.element_defect_hz` the 2 × BSF at which a defect repeats.

The load zone is fixed in the frame the load is fixed in: the housing for a bearing on a
fixed-axis shaft (gravity and the mesh forces do not turn), the carrier for a planet
bearing (its load comes from the planet's two mesh forces, fixed relative to the carrier).
A defect passes through the load zone, and its impulses are amplitude-modulated, at the
speed of the part that carries it relative to that frame:

* outer-race defect: |f_o − f_load|; inner-race defect: |f_i − f_load|; rolling-element
  defect: |f_cage − f_load| (the FTF relative to the loaded frame);
* a planet bearing also turns with the carrier past a sensor fixed to the housing: the
  transmission path and the load zone as the sensor sees them repeat once per carrier
  revolution, so every planet-bearing signature is modulated at the carrier rate f_c.

For a shaft bearing (inner race on the shaft at f_s, outer race in the housing) this gives
the textbook picture: an outer-race defect unmodulated, an inner-race defect modulated at
f_s, an element defect at the FTF. For a planet bearing whose outer race is the planet's
bore and inner race the carrier's pin, the pin's race is the stationary one relative to the
load: an inner-race defect stays in the load zone, an outer-race defect is modulated at the
planet's speed relative to the carrier, and Δ is that relative speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from epicycle.gearset.errors import Problem
from epicycle.gearset.schema import GearSetSpec, RollingBearingSpec

__all__ = [
    "HOUSING",
    "BearingFrequencies",
    "BearingLayout",
    "DefectLocation",
    "bearing_frequencies",
    "layout_bearings",
]

HOUSING = "housing"
DefectLocation = Literal["outer", "inner", "element"]


@dataclass(frozen=True)
class BearingLayout:
    """A bearing placed in the gear set: its geometry and the bodies its races turn with.

    Attributes
    ----------
    name
        The bearing's name in the description.
    on
        The shaft, member or planet group it sits on (``[bearings.NAME] on``).
    inner, outer
        What each race is fixed to: a member, a shaft, a planet group, or ``"housing"``.
    load_frame
        Where the load zone is fixed: ``"housing"``, or the carrier for a planet bearing.
    planet_carrier
        The carrier of the stage for a bearing on a planet group, None otherwise.
    rolling_elements, element_diameter_m, pitch_diameter_m, contact_angle_rad
        Internal geometry n, d, D, φ.
    designation
        Catalogue designation, if given.
    elements
        ``"rollers"`` or ``"balls"``.
    """

    name: str
    on: str
    inner: str
    outer: str
    load_frame: str
    planet_carrier: str | None
    rolling_elements: int
    element_diameter_m: float
    pitch_diameter_m: float
    contact_angle_rad: float
    designation: str = ""
    elements: str = "rollers"

    @property
    def gamma(self) -> float:
        """γ = (d/D) cos φ."""
        return self.element_diameter_m / self.pitch_diameter_m * math.cos(self.contact_angle_rad)

    @property
    def contact_exponent(self) -> float:
        """n of the Hertzian load–deflection relation Q ∝ δ^n of one element's contacts:
        10/9 for rollers (line contact), 3/2 for balls (point contact; Harris & Kotzalas,
        *Rolling Bearing Analysis*, 2007, ch. 6)."""
        return 1.5 if self.elements == "balls" else 10.0 / 9.0


@dataclass(frozen=True)
class BearingFrequencies:
    """Characteristic frequencies (Hz) of one bearing at one operating point.

    Attributes
    ----------
    inner_hz, outer_hz, cage_hz, load_frame_hz
        Absolute speeds of the inner race, outer race, cage and load zone.
    relative_hz
        Δ = |f_i − f_o|, the speed of one race relative to the other.
    bpfo_hz, bpfi_hz
        Ball (roller) pass frequencies of the outer and inner race.
    bsf_hz
        Ball (roller) spin frequency; a defect on an element repeats at 2 × BSF.
    ftf_hz
        Fundamental train frequency: the cage's speed relative to the race that is
        stationary in the load frame (the outer race of a shaft bearing, the pin's inner
        race of a planet bearing), |f_cage − f_load|.
    carrier_hz
        Speed of the carrier a planet bearing turns with (0 for a bearing on a fixed axis).
    """

    inner_hz: float
    outer_hz: float
    cage_hz: float
    load_frame_hz: float
    relative_hz: float
    bpfo_hz: float
    bpfi_hz: float
    bsf_hz: float
    ftf_hz: float
    carrier_hz: float

    @property
    def element_defect_hz(self) -> float:
        """2 × BSF: a defect on an element strikes both races once per spin revolution."""
        return 2.0 * self.bsf_hz

    def defect_hz(self, location: DefectLocation) -> float:
        """How often a defect at ``location`` strikes: BPFO, BPFI or 2 × BSF."""
        return {"outer": self.bpfo_hz, "inner": self.bpfi_hz, "element": self.element_defect_hz}[
            location
        ]

    def modulation_hz(self, location: DefectLocation) -> tuple[float, ...]:
        """The rates that modulate a defect at ``location``, as a fixed sensor sees them.

        The speed of the defect's part relative to the load zone (left out when 0), and
        the carrier rate for a planet bearing.
        """
        part = {"outer": self.outer_hz, "inner": self.inner_hz, "element": self.cage_hz}[location]
        rates = [abs(part - self.load_frame_hz)]
        rates.append(abs(self.carrier_hz))
        return tuple(r for r in rates if r > 1e-12 * max(self.relative_hz, 1e-300))


def bearing_frequencies(
    bearing: BearingLayout,
    inner_hz: float,
    outer_hz: float,
    load_frame_hz: float,
    carrier_hz: float = 0.0,
) -> BearingFrequencies:
    """The characteristic frequencies of ``bearing`` with its races at the given speeds (Hz).

    Examples
    --------
    A deep-groove ball bearing, 9 balls of 7.94 mm on a 39.04 mm pitch circle, inner race
    at 30 Hz, outer race held: BPFO = 4.5 · 30 · (1 − 0.2034) ≈ 107.5 Hz.

    >>> b = BearingLayout("b", "shaft", "shaft", "housing", "housing", None, 9,
    ...                   7.94e-3, 39.04e-3, 0.0)
    >>> f = bearing_frequencies(b, inner_hz=30.0, outer_hz=0.0, load_frame_hz=0.0)
    >>> round(f.bpfo_hz, 2), round(f.bpfi_hz, 2), round(f.ftf_hz, 3)
    (107.54, 162.46, 11.949)
    """
    gamma = bearing.gamma
    n = bearing.rolling_elements
    cage = inner_hz * (1.0 - gamma) / 2.0 + outer_hz * (1.0 + gamma) / 2.0
    relative = abs(inner_hz - outer_hz)
    ratio = bearing.pitch_diameter_m / bearing.element_diameter_m
    return BearingFrequencies(
        inner_hz=inner_hz,
        outer_hz=outer_hz,
        cage_hz=cage,
        load_frame_hz=load_frame_hz,
        relative_hz=relative,
        bpfo_hz=n * relative * (1.0 - gamma) / 2.0,
        bpfi_hz=n * relative * (1.0 + gamma) / 2.0,
        bsf_hz=ratio * relative * (1.0 - gamma**2) / 2.0,
        ftf_hz=abs(cage - load_frame_hz),
        carrier_hz=carrier_hz,
    )


def layout_bearings(
    spec: GearSetSpec,
    shafts: dict[str, object],
    planet_carriers: dict[str, str],
    problems: list[Problem],
) -> dict[str, BearingLayout]:
    """Place every ``[bearings.NAME]``: which body each race is fixed to, the load frame.

    ``planet_carriers`` maps each planet group to the carrier of its stage. A bearing
    whose ``on`` or ``other`` names nothing known is added to ``problems``.
    """
    out: dict[str, BearingLayout] = {}
    # every shaft of the description, also one refused for a mistake of its own (reported
    # there): a bearing on it is not a second mistake
    bodies = set(spec.members) | set(spec.shafts)
    shaft_of = {m: sname for sname, s in shafts.items() for m in getattr(s, "members", ())}
    for name, b in spec.bearings.items():
        path = ("bearings", name)
        placed = _place(name, b, bodies, planet_carriers, path, problems)
        if placed is None:
            continue
        if placed.inner != HOUSING and shaft_of.get(placed.inner, placed.inner) == shaft_of.get(
            placed.outer, placed.outer
        ):
            problems.append(
                Problem(
                    (*path, "other"),
                    f"both races of bearing {name!r} would be fixed to one body ({placed.inner!r} "
                    f"and {placed.outer!r} turn together): 'other' must be the housing or a "
                    "body that turns apart from 'on'",
                )
            )
            continue
        out[name] = placed
    return out


def _place(
    name: str,
    b: RollingBearingSpec,
    bodies: set[str],
    planet_carriers: dict[str, str],
    path: tuple[str, ...],
    problems: list[Problem],
) -> BearingLayout | None:
    known = ", ".join(sorted(bodies | set(planet_carriers))) or "none"
    if b.on in planet_carriers:
        carrier = planet_carriers[b.on]
        if b.other is not None and b.other != carrier:
            problems.append(
                Problem(
                    (*path, "other"),
                    f"a bearing in planet group {b.on!r} turns on the pin of its carrier "
                    f"{carrier!r}; 'other' may only name that carrier, got {b.other!r}",
                )
            )
            return None
        other, race, load, planet_carrier = carrier, b.race or "outer", carrier, carrier
    elif b.on in bodies:
        other = b.other or HOUSING
        if other != HOUSING and other not in bodies:
            problems.append(
                Problem((*path, "other"), f"no member or shaft named {other!r}; known: {known}")
            )
            return None
        race, load, planet_carrier = b.race or "inner", HOUSING, None
    else:
        problems.append(
            Problem(
                (*path, "on"),
                f"no shaft, member or planet group named {b.on!r}; known: {known}",
            )
        )
        return None
    inner, outer = (b.on, other) if race == "inner" else (other, b.on)
    return BearingLayout(
        name=name,
        on=b.on,
        inner=inner,
        outer=outer,
        load_frame=load,
        planet_carrier=planet_carrier,
        rolling_elements=b.rolling_elements,
        element_diameter_m=b.element_diameter,
        pitch_diameter_m=b.pitch_diameter,
        contact_angle_rad=b.contact_angle,
        designation=b.designation,
        elements=b.elements,
    )
