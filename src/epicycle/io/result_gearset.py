"""The gear set and the faults a result file was made with, rebuilt from its metadata.

A response file holds the validated description of its gear set
(:data:`~epicycle.io.hdf5_layout.GEARSET_DESCRIPTION`), so it is loaded with that gear set
and never with a guess; a gear set given by the caller must be the same one. Faults are
stored as their specs and placed again on the gear set.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from epicycle.gearset.errors import GearSetError
from epicycle.gearset.faults import Fault, FaultSpecError, parse_fault
from epicycle.gearset.loader import from_dict
from epicycle.gearset.model import GearSet
from epicycle.io import hdf5_layout as layout
from epicycle.io.files import ResultFileError

__all__ = ["stored_faults", "stored_gearset"]


def stored_gearset(path: Path, metadata: Mapping[str, Any], given: GearSet | None) -> GearSet:
    """The gear set of a result file: the one it describes, which ``given`` (if any) must
    equal; for a file without a description, ``given``, which must carry its name."""
    name = metadata.get(layout.GEARSET)
    description = metadata.get(layout.GEARSET_DESCRIPTION)
    if description is None:
        if given is None:
            raise ResultFileError(
                f"{path}: the file does not hold the description of its gear set {name!r}; "
                "give that gear set (gearset=...)"
            )
        if given.name != name:
            raise ResultFileError(
                f"{path} was made with gear set {name!r}, not the given {given.name!r}"
            )
        return given
    try:
        stored = from_dict(description, source=metadata.get(layout.GEARSET_SOURCE))
    except GearSetError as exc:
        raise ResultFileError(f"{path}: its gear-set description is not valid: {exc}") from None
    if given is not None and given.spec != stored.spec:
        raise ResultFileError(
            f"{path} was made with gear set {stored.name!r} (as described in the file), which "
            f"differs from the given {given.name!r}; leave gearset out to use the file's"
        )
    return given or stored


def stored_faults(
    path: Path, specs: Sequence[str], gearset: GearSet | None, name: str
) -> tuple[Fault, ...]:
    """The faults of a result file made with gear set ``name``, placed on ``gearset`` (which
    is needed only if there are faults, and must carry that name)."""
    if not specs:
        return ()
    if gearset is None or gearset.name != name:
        given = "" if gearset is None else f", not {gearset.name!r}"
        raise ResultFileError(
            f"{path} holds faults ({', '.join(specs)}) of gear set {name!r}: give that gear "
            f"set (gearset=...) to place them{given}"
        )
    try:
        return tuple(parse_fault(spec, gearset) for spec in specs)
    except FaultSpecError as exc:
        raise ResultFileError(
            f"{path}: a stored fault does not fit {gearset.name!r}: {exc}"
        ) from None
