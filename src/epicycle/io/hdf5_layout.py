"""The layout of epicycle's HDF5 files: every group, dataset and attribute name, in one place.

The writers (:mod:`epicycle.io.response_file`, :mod:`epicycle.io.stiffness_file`) and the
reader (:mod:`epicycle.io.records`) take their names from here, so that a file written by
one version is read by the same rules.

Both kinds of file
------------------
Root attributes
    ``epicycle_format`` (:data:`RESPONSE` or :data:`MESH_STIFFNESS`),
    ``epicycle_format_version`` (:data:`FORMAT_VERSION`), ``epicycle_version`` (the
    package), ``gearset`` (its name), ``gearset_description`` (the validated description
    as JSON, SI units, from which the gear set is rebuilt), and the rest of the metadata.
    Numbers and strings are stored as they are, everything else (lists, dicts, ``None``,
    booleans) as JSON text: see :func:`encode_attribute` and :func:`decode_attribute`.
``time_s``
    Sample times (s).

A simulated response (:data:`RESPONSE`)
---------------------------------------
Root attributes
    ``fs_hz`` (sampling frequency, Hz), ``default_channel`` (the channel a reader takes
    when not told), and the response's metadata: faults, operating point, solver, noise.
``channels/<name>``
    One dataset per saved sensor channel; a ``/`` in a channel name is written as ``_``
    (:func:`channel_key`), since it would make a subgroup.
``displacement``, ``velocity``, ``acceleration``, ``mesh_force``
    Arrays (samples × DOF, samples × mesh instances), each with a ``units`` attribute;
    ``dof_labels`` and ``mesh_names`` label their columns. Left out when the response is
    saved without its states.

A mesh stiffness (:data:`MESH_STIFFNESS`)
-----------------------------------------
``stiffness``
    Array (mesh instances × samples) of k_g(t) in N/m, with attributes ``units`` and
    ``names`` (the instances).
Root attributes
    ``faults``, ``time_origin_s``, ``mean_stiffness_n_per_m``, ``mesh_damping_n_s_per_m``,
    ``mesh_period_s`` and ``mesh_of`` (the mesh type of each instance).

Files written before the format had a name (no ``epicycle_format``) are responses when
they hold ``fs_hz`` and ``epicycle_version`` and a ``channels`` group: see
:func:`is_response`.

>>> decode_attribute(encode_attribute({"substeps": 11}))
{'substeps': 11}
>>> channel_key("mesh_force:s1-p1_1/x")
'mesh_force:s1-p1_1_x'
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = [
    "ACCELERATION", "CHANNELS", "DEFAULT_CHANNEL", "DISPLACEMENT", "DOF_LABELS", "FAULTS",
    "FORMAT", "FORMAT_VERSION", "FORMAT_VERSION_ATTRIBUTE", "FS", "GEARSET",
    "GEARSET_DESCRIPTION", "MESH_FORCE", "MESH_NAMES", "MESH_OF", "MESH_STIFFNESS",
    "PACKAGE_VERSION", "RESPONSE", "STATE_UNITS", "STIFFNESS", "STIFFNESS_NAMES", "TIME",
    "UNITS", "VELOCITY", "channel_key", "decode_attribute", "decode_attributes",
    "encode_attribute", "is_response", "text",
]  # fmt: skip

#: Version of the layout below; raised when a name or a meaning changes.
FORMAT_VERSION = 1
FORMAT = "epicycle_format"
FORMAT_VERSION_ATTRIBUTE = "epicycle_format_version"
RESPONSE = "response"
MESH_STIFFNESS = "mesh_stiffness"

PACKAGE_VERSION = "epicycle_version"
GEARSET = "gearset"
GEARSET_DESCRIPTION = "gearset_description"
GEARSET_SOURCE = "gearset_source"
FAULTS = "faults"
TIME = "time_s"
UNITS = "units"

FS = "fs_hz"
DEFAULT_CHANNEL = "default_channel"
CHANNELS = "channels"
DISPLACEMENT = "displacement"
VELOCITY = "velocity"
ACCELERATION = "acceleration"
MESH_FORCE = "mesh_force"
DOF_LABELS = "dof_labels"
MESH_NAMES = "mesh_names"
#: The states of a response and their units.
STATE_UNITS = {
    DISPLACEMENT: "m (x, y), rad (theta)",
    VELOCITY: "m/s, rad/s",
    ACCELERATION: "m/s^2, rad/s^2",
    MESH_FORCE: "N",
}

STIFFNESS = "stiffness"
STIFFNESS_NAMES = "names"
MESH_OF = "mesh_of"


def channel_key(name: str) -> str:
    """The dataset name of channel ``name`` under :data:`CHANNELS`."""
    return name.replace("/", "_")


def encode_attribute(value: Any) -> Any:
    """``value`` as an HDF5 attribute: numbers and strings as they are, the rest as JSON."""
    plain = isinstance(value, int | float | str) and not isinstance(value, bool)
    return value if plain else json.dumps(value)


def decode_attribute(value: Any) -> Any:
    """An attribute as a Python value, with the JSON text :func:`encode_attribute` made of
    the rest."""
    if isinstance(value, bytes | str):
        return _from_json(text(value))
    if isinstance(value, np.generic | np.ndarray):
        return value.tolist()
    return value


def decode_attributes(attrs: Mapping[str, Any]) -> dict[str, Any]:
    """Every attribute of ``attrs`` decoded (see :func:`decode_attribute`)."""
    return {key: decode_attribute(value) for key, value in attrs.items()}


def _from_json(string: str) -> Any:
    # plain strings are stored as they are and everything else as JSON
    if string[:1] in ("[", "{") or string in ("true", "false", "null"):
        try:
            return json.loads(string)
        except json.JSONDecodeError:
            return string
    return string


def text(value: object) -> str:
    """A string attribute or one-element array as ``str`` (bytes decoded as UTF-8)."""
    if isinstance(value, np.ndarray) and value.size == 1:
        value = value.item()
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else str(value)


def is_response(attrs: Mapping[str, Any], has_channels_group: bool) -> bool:
    """Whether a file with root attributes ``attrs`` is a saved response."""
    if FORMAT in attrs:
        return text(attrs[FORMAT]) == RESPONSE and has_channels_group
    return FS in attrs and PACKAGE_VERSION in attrs and has_channels_group
