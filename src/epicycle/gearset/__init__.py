"""Gear-set descriptions and everything that follows from the description alone.

Loading
    load, loads, from_dict    -- a description from a TOML file, a TOML string, a dict
    load_preset, list_presets, preset_text, DEFAULT_PRESET -- the built-in descriptions
    GearSetSpec               -- the schema (pydantic; :mod:`~epicycle.gearset.schema`)
    build_gearset             -- lay out, check and build a GearSet from a GearSetSpec

The gear set
    GearSet                   -- stages, gears, meshes, kinematics, fault frequencies, timing
    StageLayout, PlanetGroup, Mesh -- one stage's layout (:mod:`~epicycle.gearset.layout`)

Tooth faults (:mod:`~epicycle.gearset.faults`)
    MissingTooth, RootCrack, SurfacePitting -- a damaged tooth, made by hand
    ToothFault                -- their base class; ``.place(gearset)`` checks it on a set
    parse_fault               -- a fault from the ``--fault`` syntax (``missing_tooth:p2r_1``)
    FAULT_KINDS               -- the registry: each kind's name -> its FaultKind (class, options)
    FaultSpecError            -- a fault that is not valid, naming the field and value

What follows from it (modules)
    :mod:`~epicycle.gearset.geometry`    -- involute gears and meshes, the meshed-planet triangle
    :mod:`~epicycle.gearset.kinematics`  -- speeds, torques, mesh and fault frequencies
    :mod:`~epicycle.gearset.timing`      -- when a damaged planet tooth meets each mate

Checks and errors
    :mod:`~epicycle.gearset.checks`       -- the design checks (assembly, closure, clearance, ...)
    :mod:`~epicycle.gearset.plausibility` -- plausible ranges of dimensional fields
    :mod:`~epicycle.gearset.requirements` -- what each use needs (GearSet.require)
    GearSetError, Problem     -- every problem found, each with its field path and file line
    IncompleteGearSetError    -- a use refused: every field its description leaves out
    GeometryUnavailableError  -- the geometry asked of a description with tooth counts only

>>> from epicycle.gearset import load_preset
>>> gs = load_preset("li2017")
>>> sorted(gs.planet_groups)
['p1', 'p2r', 'p2s']
"""

from typing import TYPE_CHECKING

import lazy_loader as _lazy

# Each name loads its module on first use, so a light one (the command line's option
# declarations need DEFAULT_PRESET) does not bring pydantic with it.
__getattr__, __dir__, __all__ = _lazy.attach(
    __name__,
    submod_attrs={
        "defaults": ["DEFAULT_PRESET"],
        "errors": ["GearSetError", "GeometryUnavailableError", "IncompleteGearSetError",
                   "Problem"],
        "faults": ["FAULT_KINDS", "FaultSpecError", "MissingTooth", "RootCrack",
                   "SurfacePitting", "ToothFault", "parse_fault"],
        "loader": ["from_dict", "list_presets", "load", "load_preset", "loads", "preset_text"],
        "model": ["GearSet", "Mesh", "PlanetGroup", "StageLayout", "build_gearset"],
        "schema": ["GearSetSpec"],
    },
)  # fmt: skip

if TYPE_CHECKING:  # the same names, for type checkers
    from epicycle.gearset.defaults import DEFAULT_PRESET as DEFAULT_PRESET
    from epicycle.gearset.errors import GearSetError as GearSetError
    from epicycle.gearset.errors import GeometryUnavailableError as GeometryUnavailableError
    from epicycle.gearset.errors import IncompleteGearSetError as IncompleteGearSetError
    from epicycle.gearset.errors import Problem as Problem
    from epicycle.gearset.faults import FAULT_KINDS as FAULT_KINDS
    from epicycle.gearset.faults import FaultSpecError as FaultSpecError
    from epicycle.gearset.faults import MissingTooth as MissingTooth
    from epicycle.gearset.faults import RootCrack as RootCrack
    from epicycle.gearset.faults import SurfacePitting as SurfacePitting
    from epicycle.gearset.faults import ToothFault as ToothFault
    from epicycle.gearset.faults import parse_fault as parse_fault
    from epicycle.gearset.loader import from_dict as from_dict
    from epicycle.gearset.loader import list_presets as list_presets
    from epicycle.gearset.loader import load as load
    from epicycle.gearset.loader import load_preset as load_preset
    from epicycle.gearset.loader import loads as loads
    from epicycle.gearset.loader import preset_text as preset_text
    from epicycle.gearset.model import GearSet as GearSet
    from epicycle.gearset.model import Mesh as Mesh
    from epicycle.gearset.model import PlanetGroup as PlanetGroup
    from epicycle.gearset.model import StageLayout as StageLayout
    from epicycle.gearset.model import build_gearset as build_gearset
    from epicycle.gearset.schema import GearSetSpec as GearSetSpec
