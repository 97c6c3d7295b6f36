"""Exports of spheres (a source of (N, 3) arrays with a z period, built in memory: no
3D run file exists), read back by the formats' own readers: the gsd package and
MDAnalysis (GSD), the comment line and columns (extended XYZ), the header and atoms
(LAMMPS data, and MDAnalysis's DATA reader). float32 (GSD, MDAnalysis) values are
compared with granshock's rounded to float32; text values exactly."""

from __future__ import annotations

import math
import warnings

import gsd.hoomd
import numpy as np
import pytest

from granshock_cli.export import gsd as gsd_export
from granshock_cli.export import lammps, xyz
from granshock_cli.export.frames import Frame, with_walls
from tests.unit.export.spheres import BOX, LZ, sphere_source
from tests.unit.export.test_xyz import read_frames

mda = pytest.importorskip("MDAnalysis")  # the test extra


def f32(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).astype(np.float32)


def universe(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MDAnalysis guesses elements from the type names
        return mda.Universe(str(path), **kw)


def test_walls_of_spheres_are_at_the_box_centre_in_y_and_z():
    src = sphere_source(n=5)
    frame = list(src.frames())[2]
    parts = with_walls(src, frame)
    assert parts["pos"].shape == (7, 3) and parts["vel"].shape == (7, 3)
    np.testing.assert_array_equal(parts["pos"][5:], [[0.2, BOX.ly / 2, LZ / 2],
                                                     [BOX.x_hi, BOX.ly / 2, LZ / 2]])
    np.testing.assert_array_equal(parts["vel"][5:], [[0.01, 0, 0], [0, 0, 0]])
    flat = Frame(0, 0.0, frame.pos[:, :2], frame.vel[:, :2], 0.0, 0.0)
    with pytest.raises(ValueError, match="3D"):
        with_walls(src, flat)  # a disk's frame in a box of spheres


def test_gsd_of_spheres_read_by_gsd(tmp_path):
    src = sphere_source()
    out = tmp_path / "spheres.gsd"
    assert gsd_export.write(src, out) == 3
    centre = gsd_export.origin(src)
    np.testing.assert_array_equal(centre, [BOX.x_hi / 2, BOX.ly / 2, LZ / 2])
    n = src.n_particles
    with gsd.hoomd.open(str(out), "r") as traj:
        assert len(traj) == 3
        for snap, frame in zip(traj, src.frames(), strict=True):
            assert snap.configuration.dimensions == 3
            assert snap.configuration.step == frame.step
            np.testing.assert_array_equal(snap.configuration.box,
                                          f32([BOX.lx + 2 * gsd_export.PAD, BOX.ly, LZ, 0, 0, 0]))
            np.testing.assert_array_equal(snap.particles.position[:n], f32(frame.pos - centre))
            np.testing.assert_array_equal(snap.particles.velocity[:n], f32(frame.vel))
            np.testing.assert_array_equal(snap.particles.diameter[:n], f32(2 * src.radius))
            np.testing.assert_array_equal(snap.particles.mass[:n], f32(src.mass))
            np.testing.assert_array_equal(snap.log["granshock/origin"], centre)
            half = np.asarray(snap.configuration.box[:3]) / 2
            assert np.all(snap.particles.position >= -half)
            assert np.all(snap.particles.position < half)
        assert snap.particles.typeid.tolist() == [0] * n + [1, 2]


def test_gsd_of_spheres_read_by_mdanalysis(tmp_path):
    src = sphere_source()
    out = tmp_path / "spheres.gsd"
    gsd_export.write(src, out)
    u = universe(out)
    grains = u.select_atoms("type grain")
    assert len(u.trajectory) == 3 and len(grains) == src.n_particles
    np.testing.assert_array_equal(grains.radii, f32(2 * src.radius) / 2)
    centre = gsd_export.origin(src)
    for ts, frame in zip(u.trajectory, src.frames(), strict=True):
        np.testing.assert_array_equal(ts.dimensions,
                                      f32([BOX.lx + 2 * gsd_export.PAD, BOX.ly, LZ, 90, 90, 90]))
        np.testing.assert_array_equal(grains.positions, f32(frame.pos - centre))
        assert np.ptp(grains.positions[:, 2]) > 0.5 * LZ  # a real z, not the disks' plane


def test_xyz_of_spheres_round_trips_exactly(tmp_path):
    src = sphere_source()
    out = tmp_path / "spheres.xyz"
    assert xyz.write(src, out) == 3
    frames = read_frames(out)
    n = src.n_particles
    for (fields, cols), frame in zip(frames, src.frames(), strict=True):
        assert fields["pbc"] == "F T T"
        lattice = np.array(fields["Lattice"].split(), float).reshape(3, 3)
        np.testing.assert_array_equal(lattice, np.diag([BOX.lx, BOX.ly, LZ]))
        assert [float(v) for v in fields["Origin"].split()] == [BOX.x_lo, 0.0, 0.0]
        np.testing.assert_array_equal(np.array(cols["pos"])[:n], frame.pos)
        np.testing.assert_array_equal(np.array(cols["velo"])[:n], frame.vel)
        np.testing.assert_array_equal(np.array(cols["mass"])[:n, 0], src.mass)
    u = universe(out)
    assert u.atoms.n_atoms == n + 2 and len(u.trajectory) == 3
    u.trajectory[-1]
    np.testing.assert_array_equal(u.atoms.positions[:n], f32(frame.pos))


def data_atoms(text: str) -> np.ndarray:
    lines = text.splitlines()
    start = lines.index("Atoms # sphere") + 2
    return np.array([ln.split() for ln in lines[start:]], float)


def test_lammps_data_of_spheres(tmp_path):
    """Header ``dimension 3``, z bounds 0 to Lz, the z column, and a density column
    whose LAMMPS mass density x 4/3 pi r^3 is granshock's sphere mass to an ulp: the
    column is the material density 1 to the ulps its search spans (3)."""
    src = sphere_source(kind="packing", n=400, n_frames=1)
    text = lammps.text(src)
    lines = text.splitlines()
    assert lines[0].endswith("atom_style sphere, dimension 3")
    assert "0.0 4.75 zlo zhi" in lines and "0.0 5.25 ylo yhi" in lines
    atoms = data_atoms(text)
    frame = next(src.frames())
    np.testing.assert_array_equal(atoms[:, 4:7], frame.pos)
    np.testing.assert_array_equal(atoms[:, 2], 2 * src.radius)
    got = atoms[:, 3] * (4.0 * math.pi / 3.0 * src.radius * src.radius * src.radius)
    assert np.max(np.abs(got - src.mass) / np.spacing(src.mass)) <= 1.0
    assert np.max(np.abs(atoms[:, 3] - 1.0)) <= 4 * np.spacing(1.0)  # the search: 3 ulps
    path = tmp_path / "spheres.data"
    lammps.write(src, path)
    u = universe(path, format="DATA", atom_style="id type diameter density x y z")
    np.testing.assert_array_equal(u.dimensions[:3], f32([BOX.lx, BOX.ly, LZ]))
    np.testing.assert_array_equal(u.atoms.positions, f32(frame.pos))
