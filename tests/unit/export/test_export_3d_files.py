"""Exports of 3D packing and run files (the fcc crystal with sphere masses, written by
storage): the source reads the z period from the file's box and wraps y and z; GSD,
extended XYZ and LAMMPS data carry the 3D box, read back by gsd, MDAnalysis and the
text itself. float32 (GSD, MDAnalysis) values are compared with granshock's rounded to
float32; text values exactly."""

from __future__ import annotations

import math
import warnings

import gsd.hoomd
import numpy as np
import pytest

from granshock_cli import storage
from granshock_cli.export import export
from granshock_cli.export import gsd as gsd_export
from granshock_cli.export.frames import open_source
from tests.unit.export.fcc_files import U_P, frame_motion, write_fcc_packing, write_fcc_run
from tests.unit.export.test_export_3d import data_atoms
from tests.unit.export.test_xyz import read_frames


def f32(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).astype(np.float32)


def naive_wrap(pos, ly, lz) -> np.ndarray:
    """y and z brought into the periods one sphere at a time (floor division)."""
    out = np.array(pos, dtype=np.float64)
    for row in out:
        row[1] -= ly * math.floor(row[1] / ly)
        row[2] -= lz * math.floor(row[2] / lz)
    return out


@pytest.fixture
def fcc_run(tmp_path):
    packing = write_fcc_packing(tmp_path / "fcc.h5")
    rec = write_fcc_run(tmp_path / "run.h5", packing)
    return tmp_path / "fcc.h5", tmp_path / "run.h5", packing, rec


def test_packing_source_is_3d(fcc_run):
    path, _, packing, _ = fcc_run
    src = open_source(path)
    assert (src.dimension, src.lz, src.kind) == (3, packing.box.lz, "packing")
    (frame,) = list(src.frames())
    np.testing.assert_array_equal(frame.pos, naive_wrap(packing.pos, packing.box.ly,
                                                        packing.box.lz))
    assert frame.pos.shape == (packing.n, 3) and not frame.vel.any()


def test_run_source_wraps_y_and_z(fcc_run):
    _, run_path, packing, rec = fcc_run
    src = open_source(run_path)
    frames = list(src.frames())
    box = packing.box
    assert src.dimension == 3 and len(frames) == len(rec["series/step"])
    moved_out = 0
    for k, frame in enumerate(frames):
        raw = packing.pos if k == 0 else frame_motion(packing, k)[0]
        moved_out += int(np.sum((raw[:, 2] < 0) | (raw[:, 2] >= box.lz)))
        np.testing.assert_array_equal(frame.pos, naive_wrap(raw, box.ly, box.lz))
        assert np.all((frame.pos[:, 1:] >= 0) & (frame.pos[:, 1:] < [box.ly, box.lz]))
        assert frame.piston_x == pytest.approx(U_P * rec["series/time"][k], abs=1e-15)
    assert moved_out > 10  # the wrapping was exercised in z, not only y


def test_gsd_of_a_3d_run_read_by_gsd_and_mdanalysis(fcc_run, tmp_path):
    _, run_path, packing, _ = fcc_run
    out = tmp_path / "run.gsd"
    summary = export(run_path, out)
    assert summary["frames"] == 5 and summary["n_particles"] == packing.n
    box = packing.box
    src = open_source(run_path)
    centre = np.array([box.x_hi / 2, box.ly / 2, box.lz / 2])
    np.testing.assert_array_equal(gsd_export.origin(src), centre)
    n = packing.n
    with gsd.hoomd.open(str(out), "r") as traj:
        for snap, frame in zip(traj, src.frames(), strict=True):
            assert snap.configuration.dimensions == 3
            np.testing.assert_array_equal(snap.configuration.box,
                                          f32([box.lx + 2 * gsd_export.PAD, box.ly, box.lz,
                                               0, 0, 0]))
            np.testing.assert_array_equal(snap.particles.position[:n], f32(frame.pos - centre))
            half = np.asarray(snap.configuration.box[:3]) / 2
            assert np.all(np.abs(snap.particles.position) <= half)  # centred, as GSD needs
            np.testing.assert_array_equal(snap.particles.diameter[:n], f32(2 * packing.radius))
            np.testing.assert_array_equal(snap.particles.mass[:n], f32(packing.mass))
    mda = pytest.importorskip("MDAnalysis")  # the test extra
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MDAnalysis guesses elements from the type names
        u = mda.Universe(str(out))
    grains = u.select_atoms("type grain")
    assert len(grains) == n and len(u.trajectory) == 5
    for ts, frame in zip(u.trajectory, src.frames(), strict=True):
        np.testing.assert_array_equal(ts.dimensions[:3], f32([box.lx + 2 * gsd_export.PAD,
                                                              box.ly, box.lz]))
        np.testing.assert_array_equal(grains.positions, f32(frame.pos - centre))


def test_xyz_of_a_3d_packing_has_the_3d_lattice(fcc_run, tmp_path):
    path, _, packing, _ = fcc_run
    out = tmp_path / "fcc.xyz"
    export(path, out)
    ((fields, cols),) = read_frames(out)
    box = packing.box
    assert fields["pbc"] == "F T T"
    lattice = np.array(fields["Lattice"].split(), float).reshape(3, 3)
    np.testing.assert_array_equal(lattice, np.diag([box.lx, box.ly, box.lz]))
    np.testing.assert_array_equal(np.array(cols["pos"])[:packing.n],
                                  naive_wrap(packing.pos, box.ly, box.lz))


def test_lammps_data_of_a_3d_packing_gives_the_sphere_masses(fcc_run, tmp_path):
    """LAMMPS's atom_style sphere mass in 3D is density x 4/3 pi r^3 (its own order of
    operations); with the file's density column it is the packing's mass to an ulp."""
    path, _, packing, _ = fcc_run
    out = tmp_path / "fcc.data"
    export(path, out)
    text = out.read_text()
    lines = text.splitlines()
    box = packing.box
    assert lines[0].endswith("atom_style sphere, dimension 3")
    assert f"0.0 {box.lz!r} zlo zhi" in lines and f"0.0 {box.ly!r} ylo yhi" in lines
    atoms = data_atoms(text)
    r = atoms[:, 2] / 2
    lammps_mass = atoms[:, 3] * (4.0 * math.pi / 3.0 * r * r * r)
    back = storage.read_packing(path).mass
    assert np.max(np.abs(lammps_mass - back) / np.spacing(back)) <= 1.0
    # the disks' masses pi r^2 are what the same file would give in 2D: far off here
    assert np.min(np.abs(lammps_mass - math.pi * r * r)) > 0.25
    np.testing.assert_array_equal(atoms[:, 4:7], naive_wrap(packing.pos, box.ly, box.lz))


@pytest.mark.slow
def test_lammps_reads_a_3d_packing_files_sphere_masses(fcc_run, tmp_path):
    """LAMMPS itself (``.venv-ref``, make bench) reads the data file exported from the
    3D packing file: its masses (density x 4/3 pi r^3) are the file's to an ulp, its
    positions the file's (wrapped), its z periodic from 0 to Lz."""
    from tests.validation import test_export_readers as readers

    if not readers.LMP.exists():
        pytest.skip("LAMMPS is installed into .venv-ref by make bench")
    path, _, packing, _ = fcc_run
    data = tmp_path / "fcc.data"
    export(path, data)
    atoms = readers.lammps_reads(data, tmp_path, dimension=3)
    back = storage.read_packing(path)
    assert atoms.shape == (packing.n, 6)
    ulps = np.abs(atoms[:, 1] - back.mass) / np.spacing(back.mass)
    assert ulps.max() <= 1.0
    np.testing.assert_array_equal(atoms[:, 2], back.radius)
    np.testing.assert_array_equal(atoms[:, 3:6], naive_wrap(back.pos, back.box.ly,
                                                            back.box.lz))
    bounds = (tmp_path / "atoms.dump").read_text().split("ITEM: BOX BOUNDS")[1].splitlines()
    assert bounds[0].split() == ["ff", "pp", "pp"]
    assert [float(v) for v in bounds[3].split()] == [0.0, back.box.lz]
