"""The simulated response: labelled signals of every DOF, mesh forces and sensor channels."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from epicycle.dynamics.sensors import HousingSensor
    from epicycle.gearset.faults import Fault
    from epicycle.gearset.model import GearSet

__all__ = ["Response"]


@dataclass(frozen=True, eq=False)
class Response:
    """Signals of a simulation, sampled at ``fs_hz``.

    Attributes
    ----------
    time_s
        Sample times from the start of the record (s); the record starts at
        ``time_origin_s`` on the gear set's clock.
    dof_labels
        ``"<body>.x"``, ``"<body>.y"``, ``"<body>.theta"`` (m, m, rad).
    displacement, velocity, acceleration
        Arrays (samples, DOF). Accelerations are low-pass filtered before sampling (as
        by a data-acquisition system); displacements and velocities are point samples.
    mesh_names, mesh_force
        Mesh instances and their dynamic mesh forces k_g δ + c_g δ̇ (N), (samples, meshes).
    solver
        How the response was computed (method, step, wall time).
    noise_snr_db, noise_seed
        Measurement noise added to every sensor channel: white Gaussian noise at this
        signal-to-noise ratio (dB, relative to the channel's RMS), drawn from a generator
        seeded with ``noise_seed`` and the channel's name, so the same channel of the same
        run always carries the same noise. ``None``: no noise.
    """

    time_s: NDArray[np.float64]
    fs_hz: float
    dof_labels: tuple[str, ...]
    displacement: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    mesh_names: tuple[str, ...]
    mesh_force: NDArray[np.float64]
    gearset: GearSet
    faults: tuple[Fault, ...] = ()
    time_origin_s: float = 0.0
    settle_s: float = 0.0
    solver: dict[str, Any] = field(default_factory=dict)
    noise_snr_db: float | None = None
    noise_seed: int = 0

    def __repr__(self) -> str:
        faults = ", ".join(f.spec for f in self.faults) or "healthy"
        noise = "" if self.noise_snr_db is None else f", {self.noise_snr_db:g} dB SNR"
        return (
            f"Response({self.gearset.name!r}, {faults}, {self.time_s.size} samples at "
            f"{self.fs_hz:g} Hz ({self.time_s.size / self.fs_hz:g} s), "
            f"{len(self.dof_labels)} DOF, {len(self.mesh_names)} meshes{noise})"
        )

    def dof(self, label: str) -> int:
        try:
            return self.dof_labels.index(label)
        except ValueError:
            raise KeyError(
                f"no DOF {label!r}; DOFs are <body>.x|y|theta for bodies "
                f"{', '.join(dict.fromkeys(lbl.rsplit('.', 1)[0] for lbl in self.dof_labels))}"
            ) from None

    def channel(self, name: str) -> NDArray[np.float64]:
        """A named sensor channel (see :mod:`epicycle.dynamics.sensors`), with the
        measurement noise of :attr:`noise_snr_db` when set."""
        from epicycle.dynamics.sensors import channel, with_noise

        signal = channel(self, name)
        if self.noise_snr_db is None:
            return signal
        return with_noise(signal, self.noise_snr_db, (self.noise_seed, name))

    def housing_acceleration(self, sensor: HousingSensor | None = None) -> NDArray[np.float64]:
        """Radial acceleration of a housing accelerometer (m/s²; default: the
        :class:`~epicycle.dynamics.sensors.HousingSensor` defaults), with the measurement
        noise of :attr:`noise_snr_db` keyed by the sensor's channel name."""
        from epicycle.dynamics.sensors import HousingSensor, housing_acceleration, with_noise

        sensor = sensor or HousingSensor()
        signal = housing_acceleration(self, sensor)
        if self.noise_snr_db is None:
            return signal
        return with_noise(signal, self.noise_snr_db, (self.noise_seed, sensor.channel_name))

    def with_noise(self, snr_db: float | None, seed: int = 0) -> Response:
        """The same response with measurement noise on its sensor channels."""
        from dataclasses import replace

        if snr_db is not None and not np.isfinite(snr_db):
            raise ValueError(f"snr_db must be a finite number of decibels, got {snr_db!r}")
        return replace(self, noise_snr_db=snr_db, noise_seed=int(seed))

    def plot(
        self,
        channel: str | None = None,
        *,
        path: str | Path | None = None,
        overwrite: bool = False,
        **kwargs,
    ):
        """Waveform and spectrum of a channel (default: the default sensor channel),
        written to ``path`` when given (an existing file only with ``overwrite``)."""
        from epicycle.dynamics.sensors import default_channel
        from epicycle.io.files import check_output_path
        from epicycle.plot import plot_response

        if path is not None:
            check_output_path(path, overwrite=overwrite)
        return plot_response(self, channel or default_channel(self.gearset), path=path, **kwargs)

    def save(
        self,
        path: str | Path,
        channels: list[str] | None = None,
        *,
        states: bool = True,
        overwrite: bool = False,
    ) -> Path:
        """Write to HDF5 (``.h5``: the channels, every DOF's signals and mesh force unless
        ``states`` is false, the metadata and the gear set's description) or CSV (``.csv``:
        ``time_s`` then one column per channel), whole or not at all (see
        :mod:`epicycle.io.response_file`); default channel: the gear set's default. A file
        already at ``path`` is replaced only with ``overwrite`` (else an
        :class:`~epicycle.io.files.OutputFileError`, before anything is computed)."""
        from epicycle.dynamics.sensors import default_channel
        from epicycle.io import hdf5_layout as layout
        from epicycle.io.files import check_output_path
        from epicycle.io.response_file import SUFFIXES, save_response

        check_output_path(path, overwrite=overwrite, suffixes=SUFFIXES)

        preferred = default_channel(self.gearset)
        data = {name: self.channel(name) for name in channels or [preferred]}
        kept = None
        if states:
            kept = {
                layout.DISPLACEMENT: self.displacement,
                layout.VELOCITY: self.velocity,
                layout.ACCELERATION: self.acceleration,
                layout.MESH_FORCE: self.mesh_force,
                layout.DOF_LABELS: self.dof_labels,
                layout.MESH_NAMES: self.mesh_names,
            }
        return save_response(path, self.time_s, data, default_channel=preferred,
                             metadata=self.file_metadata(), states=kept,
                             overwrite=overwrite)  # fmt: skip

    @classmethod
    def load(cls, path: str | Path, *, gearset: GearSet | None = None) -> Response:
        """The response :meth:`save` wrote to an HDF5 file with its states.

        The gear set is rebuilt from the description in the file; a ``gearset`` given must
        be the same one (it is needed for files that hold no description).

        Raises
        ------
        ResultFileError
            For a CSV file or one saved without its states (they hold channels only: read
            those with :func:`epicycle.io.read_signal`), a file epicycle did not write, or a
            ``gearset`` that is not the file's.
        """
        from epicycle.io.files import ResultFileError
        from epicycle.io.response_file import read_response
        from epicycle.io.result_gearset import stored_faults, stored_gearset

        path = Path(path)
        data = read_response(path)
        states, meta = data["states"], data["metadata"]
        if states is None:
            raise ResultFileError(
                f"{path} was saved without its states (states=False): it holds channels only; "
                "read them with epicycle.io.read_signal"
            )
        gs = stored_gearset(path, meta, gearset)
        return cls(
            time_s=data["time_s"], fs_hz=float(meta["fs_hz"]), dof_labels=states["dof_labels"],
            displacement=states["displacement"], velocity=states["velocity"],
            acceleration=states["acceleration"], mesh_names=states["mesh_names"],
            mesh_force=states["mesh_force"], gearset=gs,
            faults=stored_faults(path, meta["faults"], gs, gs.name),
            time_origin_s=meta["time_origin_s"],
            settle_s=meta["settle_s"], solver=meta["solver"], noise_snr_db=meta["noise_snr_db"],
            noise_seed=meta["noise_seed"],
        )  # fmt: skip

    def file_metadata(self) -> dict[str, Any]:
        """:attr:`metadata` and the gear set's description, as a saved file holds them."""
        from epicycle.io import hdf5_layout as layout

        description = self.gearset.spec.model_dump(mode="json")
        return {**self.metadata, layout.GEARSET_DESCRIPTION: description}

    @property
    def metadata(self) -> dict[str, Any]:
        """Gear set, faults, operating point, solver and package version."""
        from epicycle._version import __version__

        op = self.gearset.spec.operating
        return {
            "gearset": self.gearset.name,
            "gearset_source": self.gearset.source,
            "faults": [f.spec for f in self.faults],
            "input_member": op.input_members[0],
            "input_speed_rpm": op.input_speed * 60.0 / (2.0 * np.pi),
            "load_torque_nm": op.load_torque,
            "fs_hz": self.fs_hz,
            "time_origin_s": self.time_origin_s,
            "settle_s": self.settle_s,
            "solver": self.solver,
            "noise_snr_db": self.noise_snr_db,
            "noise_seed": self.noise_seed,
            "epicycle_version": __version__,
        }
