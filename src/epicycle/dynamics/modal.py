"""Natural frequencies and mode shapes of the mean-stiffness model, with their mode types.

For planetary gears with equally spaced planets, Lin & Parker (1999) showed that every
mode is of one of three types, and Kiracofe & Parker (2007) found the same structure in
compound sets:

* **rotational** — central members only rotate, every planet moves alike (multiplicity 1);
* **translational** — central members only translate (degenerate pairs, multiplicity 2);
* **planet** — central members stay still, only the planets move (multiplicity N − 3 for
  a simple set).

:func:`modes` solves K̄ φ = ω² M φ and labels each mode by where its kinetic energy sits.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from epicycle.dynamics.assembly import GearSetModel
from epicycle.dynamics.errors import SimulationArgumentError

__all__ = ["ModalResult", "modes"]

#: Energy fraction below which a part of the system counts as not moving in a mode.
STILL = 1e-6


@dataclass(frozen=True)
class ModalResult:
    """Natural frequencies (Hz, ascending), mode shapes (columns, M-normalised) and types."""

    frequencies_hz: NDArray[np.float64]
    shapes: NDArray[np.float64]
    types: tuple[str, ...]
    dof_labels: tuple[str, ...]

    def __repr__(self) -> str:
        elastic = self.frequencies_hz[self.frequencies_hz > 0]
        span = f", {elastic.min():.1f}–{elastic.max():.1f} Hz" if elastic.size else ""
        return f"ModalResult({self.frequencies_hz.size} modes{span})"

    def of_type(self, kind: str) -> NDArray[np.float64]:
        """Frequencies of the modes of one type."""
        return self.frequencies_hz[[t == kind for t in self.types]]

    def table(self) -> list[tuple[int, float, str]]:
        """(mode number, frequency Hz, type) rows."""
        pairs = zip(self.frequencies_hz, self.types, strict=True)
        return [(i + 1, float(f), t) for i, (f, t) in enumerate(pairs)]

    def save(self, path: str | Path, *, overwrite: bool = False) -> Path:
        """Write the frequencies and types as CSV, whole or not at all; a file already at
        ``path`` is replaced only with ``overwrite``."""
        from epicycle.io.files import atomic_write, check_output_path

        path = check_output_path(path, overwrite=overwrite)
        lines = ["mode,frequency_hz,type"] + [f"{n},{f:.6f},{t}" for n, f, t in self.table()]
        with atomic_write(path) as partial:
            partial.write_text("\n".join(lines) + "\n", encoding="utf-8")
        return path


def _classify(model: GearSetModel, shape: NDArray[np.float64], m_diag) -> str:
    energy = m_diag * shape**2
    total = energy.sum()
    # central members, and the rotations rigid shafts share
    central = set(model.gearset.spec.members) | set(model.gearset.shafts)
    trans = rot = 0.0
    for j, label in enumerate(model.dof_labels):
        body, coordinate = label.rsplit(".", 1)
        if body in central:
            if coordinate == "theta":
                rot += energy[j]
            else:
                trans += energy[j]
    trans, rot = trans / total, rot / total
    if trans < STILL and rot < STILL:
        return "planet"
    if trans < STILL:
        return "rotational"
    if rot < STILL:
        return "translational"
    return "mixed"


def modes(model: GearSetModel) -> ModalResult:
    """Modes of ``model`` at its mean (or constant) mesh stiffness, undamped.

    A drive train that can turn as a whole (one member held only) has a 0 Hz rigid-body
    mode, reported as such (type ``"rigid"``).

    Raises
    ------
    SimulationArgumentError
        If ``model`` is not a :class:`GearSetModel` (a gear set is given as
        ``GearSetModel(gearset)``).
    """
    if not isinstance(model, GearSetModel):
        raise SimulationArgumentError(
            f"modes needs a GearSetModel, such as epicycle.GearSetModel(gearset); "
            f"got {type(model).__name__}"
        )
    k = model.stiffness_matrix()
    m = model.mass_matrix()
    values, vectors = scipy.linalg.eigh(k, m)
    values = np.clip(values, 0.0, None)
    frequencies = np.sqrt(values) / (2.0 * np.pi)
    m_diag = np.diag(m)
    scale = frequencies.max()
    types = tuple(
        "rigid" if f < 1e-6 * scale else _classify(model, vectors[:, i], m_diag)
        for i, f in enumerate(frequencies)
    )
    return ModalResult(frequencies, vectors, types, model.dof_labels)
