"""What granshock exports, opened by the programs granular physicists use
(make validate): OVITO's Python module (the validate extra) reads the GSD and the
extended XYZ of a run with every frame, every particle and the grains' radii,
and LAMMPS (``.venv-ref``, installed by make bench) reads a packing's data file
with granshock's disk masses.

Tolerances: GSD stores float32, so a radius read back is granshock's diameter
rounded to float32 and halved (exact in binary); the XYZ text holds the
shortest repr of each float64, which OVITO's parser reads to within one ulp (not
always the nearest double), radii as its float32 Radius property. LAMMPS
multiplies the
density column by 4/3 pi r^3 in double precision: the mass is granshock's to
one ulp (export/lammps.py chooses the density so), for disks and for spheres
(``dimension 3``, from a source of spheres built in memory).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from granshock_cli import storage
from granshock_cli.export import gsd as gsd_export
from granshock_cli.export import lammps, xyz
from granshock_cli.export.frames import open_source, wrapped_y
from tests.unit.export.spheres import LZ, sphere_source

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
LMP = ROOT / ".venv-ref" / "bin" / "lmp"


@pytest.fixture(scope="module")
def ovito_io():
    return pytest.importorskip("ovito.io", reason="OVITO's Python module: pip install "
                               "-e '.[validate]' (make validate installs it)")


@pytest.fixture(scope="module")
def run(frames_run):
    return storage.read_run(frames_run[0], frames=True)


def test_ovito_opens_the_gsd_of_a_run(ovito_io, frames_run, run, tmp_path):
    src = open_source(frames_run[0])
    out = tmp_path / "run.gsd"
    gsd_export.write(src, out)
    n = src.n_particles
    pipeline = ovito_io.import_file(str(out))
    assert pipeline.source.num_frames == len(run.frames_step)
    origin = gsd_export.origin(src)
    for i in (0, len(run.frames_step) // 2, len(run.frames_step) - 1):
        data = pipeline.compute(i)
        assert data.particles.count == n + 2  # the grains, the piston and the far wall
        assert data.attributes["Timestep"] == run.frames_step[i]
        assert data.attributes["granshock/time"] == run.frames_time[i]
        assert data.cell.is2D
        types = data.particles["Particle Type"]
        assert [t.name for t in types.types] == ["grain", "piston", "wall"]
        assert np.array(types).tolist() == [0] * n + [1, 2]
        radius = np.asarray(data.particles["Radius"])[:n]
        np.testing.assert_array_equal(radius, (2 * run.radius).astype(np.float32) / 2)
        pos = np.asarray(data.particles["Position"])[:n, :2]
        want = (wrapped_y(run.positions[i], run.box.ly) - origin).astype(np.float32)
        np.testing.assert_array_equal(pos, want)


def test_ovito_opens_the_extended_xyz_of_a_run(ovito_io, frames_run, run, tmp_path):
    src = open_source(frames_run[0])
    out = tmp_path / "run.xyz"
    xyz.write(src, out)
    n = src.n_particles
    pipeline = ovito_io.import_file(str(out))
    assert pipeline.source.num_frames == len(run.frames_step)
    last = len(run.frames_step) - 1
    data = pipeline.compute(last)
    assert data.particles.count == n + 2
    # OVITO parses text to within one ulp, not always to the nearest value (measured:
    # a few % one ulp off), and holds radii as float32 whatever the file has
    radius = np.asarray(data.particles["Radius"])[:n]
    assert radius.dtype == np.float32
    off = [one_ulp(radius, run.radius.astype(np.float32)),
           one_ulp(np.asarray(data.particles["Mass"])[:n], run.mass),
           one_ulp(np.asarray(data.particles["Position"])[:n, :2],
                   wrapped_y(run.positions[last], run.box.ly))]
    print("OVITO's XYZ values one ulp off: radius {:.1%}, mass {:.1%}, position {:.1%}"
          .format(*off))
    assert data.attributes["Time"] == run.frames_time[last]
    np.testing.assert_allclose(np.diag(np.asarray(data.cell[:, :3])),
                               [run.box.lx, run.box.ly, 1.0], rtol=1e-15)


def one_ulp(got: np.ndarray, want: np.ndarray) -> float:
    """Assert ``got`` is ``want`` to one ulp of its type; the fraction not exact."""
    got = np.asarray(got, dtype=want.dtype)
    assert np.all(np.abs(got - want) <= np.spacing(np.abs(want)))
    return float(np.mean(got != want))


def test_ovito_cannot_read_the_run_file_itself(ovito_io, frames_run):
    """Why the export exists: OVITO has no reader for granshock's H5MD files."""
    with pytest.raises(RuntimeError, match=r"(?i)file format"):
        ovito_io.import_file(str(frames_run[0]))


DUMP = """units lj
dimension {dimension}
atom_style sphere
boundary f p p
read_data {data}
write_dump all custom {dump} id mass radius {xyz} modify sort id format float %.17g
"""


def lammps_reads(data: Path, tmp_path: Path, dimension: int = 2) -> np.ndarray:
    """(id, mass, radius, x, y) per atom (and z in 3D) as LAMMPS holds them after
    read_data."""
    deck, dump = tmp_path / "in.check", tmp_path / "atoms.dump"
    deck.write_text(DUMP.format(data=data, dump=dump, dimension=dimension,
                                xyz="x y" if dimension == 2 else "x y z"))
    subprocess.run([str(LMP), "-in", str(deck), "-log", "none", "-screen", "none"],
                   check=True, cwd=tmp_path, timeout=120)
    lines = dump.read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")) + 1
    return np.array([ln.split() for ln in lines[start:]], float)


@pytest.mark.skipif(not LMP.exists(), reason="LAMMPS is installed into .venv-ref by make bench")
def test_lammps_reads_the_disk_masses(jammed_path, jammed, tmp_path):
    data = tmp_path / "packing.data"
    lammps.write(open_source(jammed_path), data)
    atoms = lammps_reads(data, tmp_path)
    assert atoms.shape == (jammed.n, 5)
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, jammed.n + 1))
    np.testing.assert_array_equal(atoms[:, 2], jammed.radius)
    np.testing.assert_array_equal(atoms[:, 3:5], jammed.pos)
    ulps = np.abs(atoms[:, 1] - jammed.mass) / np.spacing(jammed.mass)
    assert ulps.max() <= 1.0


@pytest.mark.skipif(not LMP.exists(), reason="LAMMPS is installed into .venv-ref by make bench")
def test_lammps_check_sees_a_plain_density(jammed_path, jammed, tmp_path):
    """The same file with density 1 gives LAMMPS spheres' masses, 4/3 pi r^3: the
    check above would fail (by a factor 4 r / 3, 0.53-0.80 here)."""
    text = lammps.text(open_source(jammed_path)).splitlines()
    start = text.index("Atoms # sphere") + 2
    for i in range(start, len(text)):
        cols = text[i].split()
        cols[3] = "1.0"
        text[i] = " ".join(cols)
    data = tmp_path / "plain.data"
    data.write_text("\n".join(text) + "\n")
    atoms = lammps_reads(data, tmp_path)
    np.testing.assert_allclose(atoms[:, 1], 4.0 / 3.0 * np.pi * jammed.radius**3, rtol=1e-15)
    ratio = atoms[:, 1] / jammed.mass
    np.testing.assert_allclose(ratio, 4.0 * jammed.radius / 3.0, rtol=1e-15)
    assert ratio.max() < 0.99


@pytest.mark.skipif(not LMP.exists(), reason="LAMMPS is installed into .venv-ref by make bench")
def test_lammps_reads_the_sphere_masses(tmp_path):
    """``dimension 3``: LAMMPS reads the spheres' z and its mass density x 4/3 pi r^3
    is granshock's sphere mass to one ulp; the box's z is periodic from 0 to Lz."""
    src = sphere_source(n=500, n_frames=1, kind="packing")
    data = tmp_path / "spheres.data"
    lammps.write(src, data)
    atoms = lammps_reads(data, tmp_path, dimension=3)
    pos = next(src.frames()).pos
    assert atoms.shape == (src.n_particles, 6)
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, src.n_particles + 1))
    np.testing.assert_array_equal(atoms[:, 2], src.radius)
    np.testing.assert_array_equal(atoms[:, 3:6], pos)
    ulps = np.abs(atoms[:, 1] - src.mass) / np.spacing(src.mass)
    assert ulps.max() <= 1.0
    print(f"LAMMPS's sphere masses equal granshock's: {np.mean(ulps == 0):.1%}")
    bounds = (tmp_path / "atoms.dump").read_text().split("ITEM: BOX BOUNDS")[1].splitlines()
    assert bounds[0].split() == ["ff", "pp", "pp"]
    assert [float(v) for v in bounds[3].split()] == [0.0, LZ]
