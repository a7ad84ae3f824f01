"""Mesh-stiffness results in files: CSV, HDF5 and PNG, each written whole or not at all.

:func:`save_mesh_stiffness` reads what it writes from the result's attributes (duck
typing: this layer imports nothing of :mod:`epicycle.stiffness`), and
:func:`read_mesh_stiffness` gives an HDF5 file back as plain data, from which
:meth:`epicycle.stiffness.tvms.MeshStiffness.load` builds the result. The HDF5 names are
those of :mod:`epicycle.io.hdf5_layout`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from epicycle._version import __version__
from epicycle.io import hdf5_layout as layout
from epicycle.io.files import ResultFileError, atomic_hdf5, atomic_write, check_output_path
from epicycle.optional import load_h5py

if TYPE_CHECKING:
    from epicycle.stiffness.tvms import MeshStiffness

__all__ = ["HDF5_SUFFIXES", "SUFFIXES", "read_mesh_stiffness", "save_mesh_stiffness"]

SUFFIXES = (".csv", ".h5", ".hdf5", ".png")
HDF5_SUFFIXES = (".h5", ".hdf5")
_MEAN = "mean_stiffness_n_per_m"
_DAMPING = "mesh_damping_n_s_per_m"
_PERIODS = "mesh_period_s"
_TIME_ORIGIN = "time_origin_s"


def _metadata(result: MeshStiffness) -> dict:
    gearset = getattr(result, "gearset", None)
    described = {} if gearset is None else {
        layout.GEARSET_DESCRIPTION: gearset.spec.model_dump(mode="json"),
        layout.GEARSET_SOURCE: gearset.source,
    }  # fmt: skip
    return {
        **described,
        layout.GEARSET: result.gearset_name,
        layout.FAULTS: [f.spec for f in result.faults],
        _TIME_ORIGIN: result.time_origin_s,
        _MEAN: result.mean_stiffness,
        _DAMPING: result.damping,
        _PERIODS: result.mesh_periods_s,
        layout.MESH_OF: result.mesh_of,
        layout.PACKAGE_VERSION: __version__,
    }


def save_mesh_stiffness(
    result: MeshStiffness, path: str | Path, *, overwrite: bool = False
) -> Path:
    """Write ``result`` to ``path`` by its suffix: CSV (``time_s`` then one column per
    mesh instance, N/m), HDF5 (datasets ``time_s`` and ``stiffness`` with the instance
    names and the metadata as attributes) or a PNG figure; whole or not at all.

    Raises
    ------
    OutputFileError
        If ``path`` has another suffix, exists and ``overwrite`` is false, or cannot be
        written; nothing is left under its name.
    """
    path = check_output_path(path, overwrite=overwrite, suffixes=SUFFIXES)
    suffix = path.suffix.lower()
    if suffix == ".png":
        with atomic_write(path) as partial:
            result.plot(path=partial)
        return path
    if suffix == ".csv":
        header = ",".join([layout.TIME, *result.names])
        data = np.column_stack([result.time_s, result.stiffness.T])
        with atomic_write(path, expected_bytes=16 * data.size) as partial:
            np.savetxt(partial, data, delimiter=",", header=header, comments="", fmt="%.9g")
        return path
    size = result.time_s.nbytes + result.stiffness.nbytes
    with atomic_hdf5(path, expected_bytes=size) as f:
        f.attrs[layout.FORMAT] = layout.MESH_STIFFNESS
        f.attrs[layout.FORMAT_VERSION_ATTRIBUTE] = layout.FORMAT_VERSION
        f.create_dataset(layout.TIME, data=result.time_s)
        ds = f.create_dataset(layout.STIFFNESS, data=result.stiffness, compression="gzip")
        ds.attrs[layout.UNITS] = "N/m"
        ds.attrs[layout.STIFFNESS_NAMES] = np.array(result.names, dtype="S")
        for key, value in _metadata(result).items():
            f.attrs[key] = layout.encode_attribute(value)
    return path


def read_mesh_stiffness(path: str | Path) -> dict[str, Any]:
    """What :func:`save_mesh_stiffness` wrote to an HDF5 file, as plain data: ``time_s``,
    ``names``, ``stiffness``, ``mean_stiffness``, ``damping``, ``mesh_of``,
    ``fault_specs``, ``time_origin_s``, ``gearset_name``, ``mesh_periods_s`` (the fields
    of :class:`~epicycle.stiffness.tvms.MeshStiffness`, the faults as their specs) and
    ``gearset_metadata`` (the gear set's name, and its description and source when the
    file holds them, for :func:`~epicycle.io.result_gearset.stored_gearset`).

    Raises
    ------
    ResultFileError
        If ``path`` is not an HDF5 mesh stiffness written by epicycle (a CSV holds the
        curves without the means, damping and faults, and is not loaded).
    """
    path = Path(path)
    if path.suffix.lower() not in HDF5_SUFFIXES:
        raise ResultFileError(
            f"{path}: only HDF5 mesh stiffnesses ({', '.join(HDF5_SUFFIXES)}) can be loaded; "
            f"a {path.suffix or '(no suffix)'!r} file lacks the means, damping and faults"
        )
    if not path.is_file():
        raise ResultFileError(f"{path}: no such file")
    h5py = load_h5py("HDF5 files")
    with h5py.File(path, "r") as f:
        written = layout.text(f.attrs.get(layout.FORMAT, "")) == layout.MESH_STIFFNESS
        if not written or layout.STIFFNESS not in f:
            raise ResultFileError(f"{path}: not a mesh stiffness written by epicycle")
        meta = layout.decode_attributes(f.attrs)
        ds = f[layout.STIFFNESS]
        return {
            "time_s": f[layout.TIME][()],
            "names": tuple(layout.text(x) for x in ds.attrs[layout.STIFFNESS_NAMES]),
            "stiffness": ds[()],
            "mean_stiffness": meta[_MEAN],
            "damping": meta[_DAMPING],
            "mesh_of": meta[layout.MESH_OF],
            "fault_specs": tuple(meta[layout.FAULTS]),
            "time_origin_s": float(meta[_TIME_ORIGIN]),
            "gearset_name": meta[layout.GEARSET],
            "mesh_periods_s": meta[_PERIODS],
            "gearset_metadata": {
                key: meta[key]
                for key in (layout.GEARSET, layout.GEARSET_DESCRIPTION, layout.GEARSET_SOURCE)
                if key in meta
            },
        }
