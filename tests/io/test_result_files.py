"""Response and MeshStiffness files: one layout, save → load round trips, no half files."""

from __future__ import annotations

import errno
from pathlib import Path

import h5py
import numpy as np
import pytest

from epicycle.dynamics.response import Response
from epicycle.gearset.faults import parse_fault
from epicycle.io import hdf5_layout as layout
from epicycle.io import response_file
from epicycle.io.files import OutputFileError, ResultFileError
from epicycle.io.records import read_signal
from epicycle.stiffness.tvms import MeshStiffness, mesh_stiffness


@pytest.fixture(scope="module")
def faulty(li2017):
    from epicycle.dynamics.integrate import simulate

    fault = parse_fault("missing_tooth:p1_1", li2017)
    return simulate(li2017, 0.02, faults=[fault]).with_noise(20.0, seed=3)


@pytest.fixture(scope="module")
def stiffness(li2017):
    fault = parse_fault("missing_tooth:p1_1", li2017)
    return mesh_stiffness(li2017, np.arange(200) / 51200.0, faults=[fault])


def _same_response(a: Response, b: Response) -> None:
    for name in ("time_s", "displacement", "velocity", "acceleration", "mesh_force"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert (a.dof_labels, a.mesh_names) == (b.dof_labels, b.mesh_names)
    assert a.metadata == b.metadata
    assert a.gearset.spec == b.gearset.spec and a.faults == b.faults


@pytest.mark.parametrize("suffix", [".h5", ".hdf5"])
def test_a_response_loads_back_as_it_was_saved(tmp_path, faulty, suffix):
    path = faulty.save(tmp_path / f"r{suffix}", ["rot_acc:r", "mesh_force:s1-p1_1"])
    loaded = Response.load(path)
    _same_response(faulty, loaded)
    # the noise is a property of the response, so the channels come out the same
    assert np.array_equal(loaded.channel("rot_acc:r"), faulty.channel("rot_acc:r"))
    stored = response_file.read_response(path)
    assert sorted(stored["channels"]) == ["mesh_force:s1-p1_1", "rot_acc:r"]  # HDF5's order
    assert np.array_equal(stored["channels"]["mesh_force:s1-p1_1"],
                          faulty.channel("mesh_force:s1-p1_1"))  # fmt: skip
    assert stored["default_channel"] == "rot_acc:r"


def test_a_response_loads_with_its_own_gear_set_and_refuses_another(tmp_path, li2017, faulty):
    path = faulty.save(tmp_path / "r.h5")
    assert Response.load(path, gearset=li2017).gearset is li2017
    faster = li2017.with_operating(input_speed_rpm=900.0)
    with pytest.raises(ResultFileError, match=r"made with gear set 'li2017' .* differs"):
        Response.load(path, gearset=faster)


def test_files_that_hold_channels_only_are_refused_by_load_with_the_way_out(tmp_path, faulty):
    for path in (faulty.save(tmp_path / "c.csv"), faulty.save(tmp_path / "c.h5", states=False)):
        with pytest.raises(ResultFileError, match="read_signal"):
            Response.load(path)
        # … and read_signal reads them
        assert read_signal(path).x == pytest.approx(faulty.channel("rot_acc:r"), rel=1e-8,
                                                    abs=1e-9)  # fmt: skip
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.create_dataset("x", data=np.zeros(3))
    with pytest.raises(ResultFileError, match="not a response written by epicycle"):
        Response.load(other)


def test_the_writer_and_the_reader_share_one_layout(tmp_path, faulty):
    path = faulty.save(tmp_path / "r.h5", ["rot_acc:r"])
    with h5py.File(path) as f:
        assert f.attrs[layout.FORMAT] == layout.RESPONSE
        assert f.attrs[layout.FORMAT_VERSION_ATTRIBUTE] == layout.FORMAT_VERSION
        assert set(f) >= {layout.TIME, layout.CHANNELS, *response_file.STATES}
        for key in response_file.STATES:
            assert f[key].attrs[layout.UNITS] == layout.STATE_UNITS[key]
    record = read_signal(path)
    assert record.channel == "rot_acc:r" and record.fs_hz == faulty.fs_hz
    assert record.metadata[layout.GEARSET_DESCRIPTION] == faulty.gearset.spec.model_dump(
        mode="json"
    )


def test_a_file_written_before_the_format_had_a_name_is_still_read(tmp_path, faulty):
    path = faulty.save(tmp_path / "old.h5")
    with h5py.File(path, "r+") as f:
        for key in (layout.FORMAT, layout.FORMAT_VERSION_ATTRIBUTE, layout.GEARSET_DESCRIPTION):
            del f.attrs[key]
    assert read_signal(path).channel == "rot_acc:r"
    with pytest.raises(ResultFileError, match="does not hold the description of its gear set"):
        Response.load(path)
    _same_response(faulty, Response.load(path, gearset=faulty.gearset))


@pytest.mark.parametrize("suffix", [".h5", ".csv"])
def test_a_crash_while_writing_a_response_leaves_nothing(tmp_path, faulty, monkeypatch, suffix):
    def failing_dataset(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    def failing_savetxt(path, *args, **kwargs):
        Path(path).write_text("time_s,rot_acc:r\n0.0,")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(h5py.Group, "create_dataset", failing_dataset)
    monkeypatch.setattr(np, "savetxt", failing_savetxt)
    with pytest.raises(OutputFileError, match=f"cannot write .*r{suffix}: no space left"):
        faulty.save(tmp_path / f"r{suffix}")
    assert list(tmp_path.iterdir()) == []


def test_a_response_cannot_be_saved_into_a_missing_directory(tmp_path, faulty):
    with pytest.raises(OutputFileError, match="does not exist"):
        faulty.save(tmp_path / "missing" / "r.h5")
    with pytest.raises(OutputFileError, match=r"use one of \.h5, \.hdf5, \.csv"):
        faulty.save(tmp_path / "r.txt")


def test_a_mesh_stiffness_loads_back_as_it_was_saved(tmp_path, li2017, stiffness):
    path = stiffness.save(tmp_path / "k.h5")
    loaded = MeshStiffness.load(path, gearset=li2017)
    assert np.array_equal(loaded.time_s, stiffness.time_s)
    assert np.array_equal(loaded.stiffness, stiffness.stiffness)
    for name in ("names", "mean_stiffness", "damping", "mesh_of", "faults", "time_origin_s",
                 "gearset_name", "mesh_periods_s"):  # fmt: skip
        assert getattr(loaded, name) == getattr(stiffness, name), name


def test_a_mesh_stiffness_with_faults_needs_its_gear_set_and_csv_is_not_loaded(
    tmp_path, li2017, stiffness
):
    path = stiffness.save(tmp_path / "k.h5")
    with h5py.File(path, "a") as f:  # a file of an older version: no description in it
        del f.attrs[layout.GEARSET_DESCRIPTION]
    with pytest.raises(ResultFileError, match=r"holds faults \(missing_tooth:p1_1\) of gear set"):
        MeshStiffness.load(path)
    assert MeshStiffness.load(path, gearset=li2017).faults == stiffness.faults
    healthy = mesh_stiffness(li2017, np.arange(50) / 51200.0)
    assert MeshStiffness.load(healthy.save(tmp_path / "h.h5")).faults == ()
    with pytest.raises(ResultFileError, match="only HDF5 mesh stiffnesses"):
        MeshStiffness.load(stiffness.save(tmp_path / "k.csv"))
    with pytest.raises(ResultFileError, match="not a mesh stiffness written by epicycle"):
        MeshStiffness.load(_not_a_stiffness(tmp_path))


def _not_a_stiffness(tmp_path):
    path = tmp_path / "not_k.h5"
    with h5py.File(path, "w") as f:
        f.create_dataset(layout.TIME, data=np.zeros(3))
    return path


@pytest.mark.parametrize("suffix", [".h5", ".csv", ".png"])
def test_a_crash_while_writing_a_mesh_stiffness_leaves_nothing(tmp_path, stiffness, monkeypatch,
                                                               suffix):  # fmt: skip
    import matplotlib.figure

    def crash(*args, **kwargs):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(h5py.Group, "create_dataset", crash)
    monkeypatch.setattr(np, "savetxt", crash)
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", crash)
    with pytest.raises(OutputFileError, match="the file system is read-only"):
        stiffness.save(tmp_path / f"k{suffix}")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("suffix", [".h5", ".csv"])
def test_a_saved_result_never_replaces_a_file_unless_told_to(tmp_path, faulty, stiffness, suffix):
    for name, result in (("response", faulty), ("stiffness", stiffness)):
        mine = tmp_path / f"{name}{suffix}"
        mine.write_bytes(b"my own file")
        with pytest.raises(OutputFileError, match=rf"{name}{suffix} exists; pass overwrite=True"):
            result.save(mine)
        assert mine.read_bytes() == b"my own file"
        assert result.save(mine, overwrite=True) == mine
        assert mine.read_bytes() != b"my own file"


def test_a_streamed_record_never_replaces_a_file_unless_told_to(tmp_path, li2017, monkeypatch):
    from epicycle.dynamics import integrate

    mine = tmp_path / "record.h5"
    mine.write_bytes(b"my own file")
    monkeypatch.setattr(integrate, "run_newmark", pytest.fail)  # refused before any stepping
    with pytest.raises(OutputFileError, match=r"record\.h5 exists; pass overwrite=True"):
        integrate.simulate_to_file(mine, li2017, 0.02)
    assert mine.read_bytes() == b"my own file"


def test_a_mesh_stiffness_loads_with_the_gear_set_its_file_describes(tmp_path, li2017, stiffness):
    # as Response.load: the description in the file rebuilds the gear set, which places
    # the faults; a gear set given must be that one
    path = stiffness.save(tmp_path / "k.h5")
    loaded = MeshStiffness.load(path)
    assert loaded.gearset.spec == li2017.spec and loaded.faults == stiffness.faults
    assert MeshStiffness.load(path, gearset=li2017).faults == stiffness.faults
    faster = li2017.with_operating(input_speed_rpm=1400.0)
    with pytest.raises(ResultFileError, match="differs from the given 'li2017'"):
        MeshStiffness.load(path, gearset=faster)
