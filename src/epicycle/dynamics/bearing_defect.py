"""A localized rolling-bearing defect as a force on the bearing's body.

After the impulse-train model of McFadden & Smith (1984, J. Sound Vib. 96(1)) as Randall
& Antoni (2011, MSSP 25, §2.2) state it, entered in the lumped model as Sawalhi & Randall
(2008, MSSP 22) do, as a force on the bearing's body, so that the structure rings; the
force of each strike follows from the load the bearing carries and the defect's size, as
the element's support is lost over the defect (Sawalhi & Randall 2008, §2.2; Petersen et
al. 2015, MSSP 50–51):

* **Strikes.** The rolling elements meet the defect at its characteristic frequency f_d
  (BPFO, BPFI, 2 × BSF; :mod:`epicycle.gearset.bearings`), not exactly periodically: the
  elements slip, and each interval between strikes is 1/f_d (1 + σ ξ), ξ standard normal,
  σ = :attr:`~epicycle.gearset.faults.BearingDefect.SLIP` (1.5 %; Randall & Antoni: 1–2 %).
  The random draws are seeded by the fault's text, so a run repeats.
* **The load each element carries.** The bearing's static load F_r is the static
  deflection δ_r of the model's bearing (the planet relative to its pin, a shaft member on
  its support) times the bearing's stiffness. With no clearance it is shared by the
  elements of the loaded half as Q(ψ) = Q_max cos^n ψ, n = 10/9 for rollers (line
  contact), 3/2 for balls (point contact), and F_r = Σ Q(ψ_j) cos ψ_j gives
  Q_max = F_r / (z J), J = (1/2π) ∫ cos^(n+1) ψ dψ over ±90° = 0.245 for rollers, 0.229
  for balls (Stribeck's Q_max ≈ 4.08 and 4.37 F_r / z; Harris & Kotzalas, *Rolling Bearing
  Analysis*, 2007, ch. 7). The element at ψ is compressed by δ_r cos ψ; ψ is the defect's
  angle from the load direction.
* **The force lost over the defect.** An element crossing a defect of length w (along the
  rolling direction) and depth h drops into it by s(x) = min(h, u²/(2R)), u = min(x, w − x)
  its distance from the nearer edge, R the contact's equivalent radius (d/2)(1 ± γ) (+ at
  the outer race, − at the inner): it touches both edges at the middle. Its compression
  falls to δ_r cos ψ − s, and by the Hertzian contact (Q ∝ δ^n) the bearing loses
  ΔF = Q_max [cos^n ψ − max(0, cos ψ − s/δ_r)^n] of its support while it crosses: a force
  along the load direction lasting w / v, v = π · BSF · d the speed of the rolling surfaces
  relative to each other (the same at both races). An element's defect meets the outer and
  the inner race in turn.
* **The impact as it leaves the defect** (the exit "impulse" of Epps 1991, against the
  entry's "step"; Sawalhi & Randall 2008, Part II): the element's centre follows the path
  p(x) = min(s(x), δ_r cos ψ) (where it no longer touches the defective race it floats,
  held by the other). Entering, the path falls away from the element and nothing strikes;
  leaving, the trailing edge meets it where its centre is deepest, s₀ = min(h, (w/2)²/2R,
  δ_r cos ψ), at u_e = √(2 R s₀) from the edge, and turns its radial velocity at once from
  that of the path before (0, or v w/2R down for an element touching both edges) to
  v u_e/R up: Δv = v u_e/R, twice that when u_e = w/2. The edge gives the element that
  momentum, J = m_e Δv, in the Hertzian contact's time (microseconds, inside one step), a
  force pushing the races apart (against ΔF) at t_entry + (w − u_e)/v; the re-stressing
  that follows is ΔF's quasi-static climb back, over √(2 R δ_r cos ψ)/v. m_e is a steel
  element (7850 kg/m³): a ball π d³/6, a roller π d² L/4 with L = d (the description gives
  no roller length). The races' own masses are left out of the impact (the element, far
  lighter, takes it). The element is taken to stop where it floats; its inertia elsewhere
  (entering, it follows the path easily) and the corner's own compliance are not modelled.
* **Load zone.** The defect's part turns through the load zone at its speed relative to the
  load frame (the housing for a shaft bearing, the carrier for a planet bearing;
  :meth:`~epicycle.gearset.bearings.BearingFrequencies.modulation_hz`), starting at the
  centre at t = 0: an outer-race defect of a shaft bearing stays there, an inner-race
  defect passes once per shaft revolution, a planet bearing's outer race (the planet's
  bore) once per planet revolution relative to the carrier. Outside ±90° no element is
  loaded and a strike loses nothing.
* **Direction** is the bearing's static load: from the static deflection of the model,
  which is fixed in the carrier's frame for a planet bearing and in the housing's for a
  fixed-axis shaft. The force acts on the bearing's body and, opposite, on what its other
  race sits on (the carrier at the pin; nothing for the housing).
* **Transmission path.** A planet bearing's strikes reach a housing sensor through the
  planet's meshes and the carrier's bearing, as the planet turns past the sensor
  (``housing_acc:<angle>:pass`` weights the ring meshes by the planet's distance from the
  sensor): that is the carrier-rate modulation of the path, made by the model, not added.

A bearing on a central member of a planetary stage is not modelled (its load zone turns
in the carrier's frame, where that member's coordinates are); neither are speed ripple and
bearing defects together (the strikes keep the nominal speed).
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from epicycle.dynamics.errors import SimulationError
from epicycle.gearset.faults import BearingDefect, bearing_of

if TYPE_CHECKING:
    from epicycle.dynamics.assembly import GearSetModel
    from epicycle.gearset.bearings import BearingFrequencies, BearingLayout

__all__ = [
    "LOAD_ZONE_EXPONENT",
    "STEEL_DENSITY_KG_M3",
    "BearingForce",
    "bearing_forces",
    "element_mass_kg",
    "load_zone_integral",
    "load_zone_weight",
]

#: Exponent of the load–deflection relation of line contact (rollers), Harris & Kotzalas
#: (2007): Q ∝ δ^(10/9); balls take 3/2 (BearingLayout.contact_exponent).
LOAD_ZONE_EXPONENT = 10.0 / 9.0

#: Density of the rolling elements' bearing steel (kg/m³).
STEEL_DENSITY_KG_M3 = 7850.0

#: Points at which each strike's drop into the defect is sampled across the crossing.
_CROSSING_POINTS = 65


def load_zone_weight(
    angle_rad: NDArray[np.float64] | float, exponent: float = LOAD_ZONE_EXPONENT
) -> NDArray[np.float64]:
    """Q(ψ)/Q_max of a bearing with no clearance: cos^n ψ inside ±90° of the load
    direction, 0 outside (n = ``exponent``).

    >>> [round(float(w), 3) for w in load_zone_weight(np.radians([0.0, 60.0, 90.0, 180.0]))]
    [1.0, 0.463, 0.0, 0.0]
    """
    c = np.cos(np.asarray(angle_rad, dtype=float))
    return np.where(c > 0.0, np.abs(c) ** exponent, 0.0)


def load_zone_integral(exponent: float = LOAD_ZONE_EXPONENT) -> float:
    """J = (1/2π) ∫ cos^(n+1) ψ dψ over ±90°: F_r = z J Q_max for z elements with no
    clearance, the load integral J_r(ε = ½) of Harris & Kotzalas (2007, Table 7.1).

    >>> round(load_zone_integral(), 4), round(load_zone_integral(1.5), 4)  # rollers, balls
    (0.2448, 0.2288)
    """
    a = exponent + 1.0
    return math.sqrt(math.pi) * math.gamma((a + 1.0) / 2.0) / math.gamma(a / 2.0 + 1.0) / math.tau


@dataclass(frozen=True)
class BearingForce:
    """One bearing defect in the model: where its force acts, when it strikes and how much
    support each strike takes away.

    Attributes
    ----------
    fault
        The defect.
    pattern
        The generalized force of a unit force along the load direction (length n_dof).
    direction
        The load direction (unit vector, in the frame of the bearing's body).
    defect_hz, zone_hz
        How often it strikes, and how fast the defect turns through the load zone.
    exponent
        n of the elements' contact, Q ∝ δ^n (10/9 rollers, 3/2 balls).
    peak_element_load_n
        Q_max, the load of the element at the centre of the load zone (N).
    deflection_m
        δ_r, the bearing's static radial deflection under its load (m).
    crossing_s
        How long an element takes to cross the defect, w / v (s).
    element_mass_kg
        m_e, the mass of one rolling element (kg).
    radii_m
        R, the contact's equivalent radius at each race the strikes meet in turn (m).
    drops_m
        The element's drop into the defect s(x) at :data:`_CROSSING_POINTS` points across
        the crossing, one row per race the strikes meet in turn (two for an element's
        defect: the outer race, then the inner).
    """

    fault: BearingDefect
    pattern: NDArray[np.float64]
    direction: tuple[float, float]
    defect_hz: float
    zone_hz: float
    exponent: float
    peak_element_load_n: float
    deflection_m: float
    crossing_s: float
    drops_m: NDArray[np.float64]
    element_mass_kg: float
    radii_m: tuple[float, ...]

    def strike_times(self, start_s: float, end_s: float) -> NDArray[np.float64]:
        """Instants in [start_s, end_s) at which an element enters the defect, with the
        random slip (seeded by the fault's text)."""
        rng = np.random.default_rng([zlib.crc32(self.fault.spec.encode()), 7])
        period = 1.0 / self.defect_hz
        count = math.ceil((end_s - start_s) * self.defect_hz * 1.2) + 2
        intervals = period * (1.0 + self.fault.SLIP * rng.standard_normal(count))
        times = start_s + period * rng.uniform() + np.concatenate(([0.0], np.cumsum(intervals)))
        return times[times < end_s]

    def support_lost(self, cos_psi: float, strike: int = 0) -> NDArray[np.float64]:
        """ΔF (N) across one crossing, at the points of :attr:`drops_m`, for the defect at
        cos ψ from the load direction; ``strike`` counts the strikes (which race)."""
        if cos_psi <= 0.0:
            return np.zeros(_CROSSING_POINTS)
        n = self.exponent
        drop = self.drops_m[strike % len(self.drops_m)]
        left = np.maximum(0.0, cos_psi - drop / self.deflection_m)
        return self.peak_element_load_n * (cos_psi**n - left**n)

    def exit_impact(self, cos_psi: float, strike: int = 0) -> tuple[float, float]:
        """The impact as the element leaves the defect: (J, when) — the momentum m_e Δv the
        trailing edge gives it (N·s, pushing the races apart) and how long after the
        element's entry (s); (0, crossing) for an unloaded element."""
        if cos_psi <= 0.0:
            return 0.0, self.crossing_s
        fault, radius = self.fault, self.radii_m[strike % len(self.radii_m)]
        half = fault.width_m / 2.0
        deepest = min(fault.depth_m, half * half / (2.0 * radius), self.deflection_m * cos_psi)
        meets = math.sqrt(2.0 * radius * deepest)
        speed = fault.width_m / self.crossing_s
        # an element touching both edges was still going down the leading one
        turns = 2.0 if math.isclose(meets, half, rel_tol=1e-12) else 1.0
        impulse = self.element_mass_kg * turns * speed * meets / radius
        return impulse, (fault.width_m - meets) / speed

    @property
    def peak_force_n(self) -> float:
        """The largest ΔF of a strike, at the centre of the load zone (N)."""
        return max(float(self.support_lost(1.0, k).max()) for k in range(len(self.drops_m)))

    def history(self, t0: float, h: float, steps: int) -> NDArray[np.float64]:
        """The force along the load direction averaged over each step around
        t0 + s·h, s = 0 … steps − 1 (N): each strike's ΔF integrated over the step, so a
        strike delivers its impulse in full whatever the step; the exit impact, far shorter
        than a step, falls whole in the step of its instant."""
        out = np.zeros(steps)
        tau = self.crossing_s
        times = self.strike_times(t0 - tau - h, t0 + steps * h)
        cosines = np.cos(2.0 * math.pi * self.zone_hz * times)
        across = np.linspace(0.0, tau, _CROSSING_POINTS)
        for k, (t_k, c) in enumerate(zip(times, cosines, strict=True)):
            if c <= 0.0:
                continue
            lost = self.support_lost(float(c), k)
            # the impulse delivered from the element's entry, at the crossing's points
            impulse = np.concatenate(
                ([0.0], np.cumsum(0.5 * (lost[1:] + lost[:-1])) * np.diff(across))
            )
            first = max(0, math.floor((t_k - t0) / h - 0.5))
            last = min(steps, math.ceil((t_k + tau - t0) / h + 0.5) + 1)
            if last <= first:
                continue
            edges = t0 + h * (np.arange(first, last + 1) - 0.5) - t_k
            delivered = np.interp(edges, across, impulse, left=0.0, right=impulse[-1])
            out[first:last] += np.diff(delivered) / h
            impulse_exit, after = self.exit_impact(float(c), k)
            step = round((t_k + after - t0) / h)
            if 0 <= step < steps:
                out[step] -= impulse_exit / h
        return out


def _radii(layout: BearingLayout, fault: BearingDefect) -> tuple[float, ...]:
    """R of each race the defect meets in turn: (d/2)(1 ± γ)."""
    radius = layout.element_diameter_m / 2.0
    outer, inner = (radius * (1.0 + layout.gamma),), (radius * (1.0 - layout.gamma),)
    return {"outer": outer, "inner": inner, "element": outer + inner}[fault.location]


def _drops(radii: tuple[float, ...], fault: BearingDefect) -> NDArray[np.float64]:
    """s(x) of each race the defect meets (see the module's docstring)."""
    x = np.linspace(0.0, fault.width_m, _CROSSING_POINTS)
    edge = np.minimum(x, fault.width_m - x)
    return np.array([np.minimum(fault.depth_m, edge**2 / (2.0 * r)) for r in radii])


def element_mass_kg(diameter_m: float, elements: str = "rollers") -> float:
    """m_e of one steel element of ``diameter_m``: a ball π d³/6, a roller π d² L/4 with
    L = d (kg).

    >>> round(element_mass_kg(0.01, "balls") * 1e3, 2), round(element_mass_kg(0.01) * 1e3, 2)
    (4.11, 6.17)
    """
    volume = math.pi * diameter_m**3 / (6.0 if elements == "balls" else 4.0)
    return STEEL_DENSITY_KG_M3 * volume


def _direction(x: float, y: float) -> tuple[float, float]:
    norm = math.hypot(x, y)
    # a bearing that carries no load has no load zone: take the +x direction
    return (1.0, 0.0) if norm == 0.0 else (x / norm, y / norm)


def _placed(
    fault: BearingDefect,
    layout: BearingLayout,
    frequencies: BearingFrequencies,
    pattern: NDArray[np.float64],
    deflection: tuple[float, float],
    stiffness_n_m: float,
) -> BearingForce:
    delta = math.hypot(*deflection)
    if delta == 0.0:
        # an unloaded bearing: no element is pressed, a defect takes nothing away
        delta = math.inf
        load = 0.0
    else:
        share = load_zone_integral(layout.contact_exponent)
        load = stiffness_n_m * delta / (layout.rolling_elements * share)
    part = {"outer": frequencies.outer_hz, "inner": frequencies.inner_hz,
            "element": frequencies.cage_hz}[fault.location]  # fmt: skip
    surface_speed = math.pi * frequencies.bsf_hz * layout.element_diameter_m
    radii = _radii(layout, fault)
    return BearingForce(
        fault,
        pattern,
        _direction(*deflection),
        frequencies.defect_hz(fault.location),  # type: ignore[arg-type]
        abs(part - frequencies.load_frame_hz),
        exponent=layout.contact_exponent,
        peak_element_load_n=load,
        deflection_m=delta,
        crossing_s=fault.width_m / surface_speed,
        drops_m=_drops(radii, fault),
        element_mass_kg=element_mass_kg(layout.element_diameter_m, layout.elements),
        radii_m=radii,
    )


def bearing_forces(model: GearSetModel) -> tuple[BearingForce, ...]:
    """The bearing defects among ``model.faults``, placed in the model.

    Raises
    ------
    SimulationError
        For a defect of a bearing on a central member of a planetary stage (not modelled).
    """
    defects = [f for f in model.faults if isinstance(f, BearingDefect)]
    if not defects:
        return ()
    gs = model.gearset
    q = model.static_deflection()
    out = []
    for fault in defects:
        name, planet = bearing_of(gs, fault.bearing)
        layout = gs.bearings[name]
        pattern = np.zeros(model.n_dof)
        if planet is not None:
            group = gs.planet_groups[layout.on]
            body, carrier = group.planet_names[planet], layout.planet_carrier
            cx, cy = group.center(planet)
            theta = q[model.dof(carrier, "theta")]
            # the planet relative to its pin (as the bearing's stiffness sees it)
            deflection = (
                q[model.dof(body, "x")] - q[model.dof(carrier, "x")] + theta * cy,
                q[model.dof(body, "y")] - q[model.dof(carrier, "y")] - theta * cx,
            )
            d = _direction(*deflection)
            pattern[model.dof(body, "x")] += d[0]
            pattern[model.dof(body, "y")] += d[1]
            pattern[model.dof(carrier, "x")] -= d[0]
            pattern[model.dof(carrier, "y")] -= d[1]
            pattern[model.dof(carrier, "theta")] += d[0] * cy - d[1] * cx
            stiffness = group.spec.bearing.stiffness
        else:
            body = gs.member_of(layout.on)
            if body not in model.fixed_axis_bodies:
                raise SimulationError(
                    f"bearing {name!r} sits on {layout.on!r}, a member of a planetary stage: "
                    "a defect there is not modelled (see epicycle.dynamics.bearing_defect)"
                )
            other = layout.outer if layout.inner == layout.on else layout.inner
            mate = gs.member_of(other) if other in gs.spec.members or other in gs.shafts else None
            # the body relative to what its other race sits on (the housing stands still)
            deflection = tuple(
                q[model.dof(body, axis)] - (0.0 if mate is None else q[model.dof(mate, axis)])
                for axis in ("x", "y")
            )
            d = _direction(*deflection)
            pattern[model.dof(body, "x")] += d[0]
            pattern[model.dof(body, "y")] += d[1]
            if mate is not None:
                pattern[model.dof(mate, "x")] -= d[0]
                pattern[model.dof(mate, "y")] -= d[1]
            stiffness = gs.spec.members[body].bearing.stiffness
        out.append(
            _placed(fault, layout, gs.kinematics.bearings[name], pattern, deflection, stiffness)
        )
    return tuple(out)
