"""LAMMPS data files: the density column that makes LAMMPS's 3D-sphere mass equal
granshock's disk mass, and the file's header and atoms read back."""

from __future__ import annotations

import math

import numpy as np

from granshock_cli.export import lammps
from granshock_cli.export.frames import open_source


def test_density_gives_the_disk_mass_to_an_ulp():
    rng = np.random.default_rng(1)
    radius = 0.5 * rng.uniform(0.8, 1.2, 5000)
    mass = np.pi * radius**2
    dens = lammps.density_for_mass(radius, mass)
    # what LAMMPS computes from the column: density * 4.0*MY_PI/3.0 * r*r*r
    got = dens * (4.0 * math.pi / 3.0 * radius * radius * radius)
    ulps = np.abs(got - mass) / np.spacing(mass)
    assert ulps.max() <= 1.0
    assert np.mean(got == mass) > 0.9
    # never worse than the plain ratio
    plain = mass / lammps.sphere_volume(radius) * lammps.sphere_volume(radius)
    assert np.all(np.abs(got - mass) <= np.abs(plain - mass))
    np.testing.assert_allclose(dens, 3.0 / (4.0 * radius), rtol=1e-15)


def test_data_file_reads_back(jammed_path, jammed):
    text = lammps.text(open_source(jammed_path))
    lines = text.splitlines()
    assert lines[0].startswith("LAMMPS data file: granshock packing")
    assert f"{jammed.n} atoms" in lines and "1 atom types" in lines
    bounds = {ln.split()[-1]: [float(v) for v in ln.split()[:2]] for ln in lines
              if ln.endswith(("xhi", "yhi", "zhi"))}
    assert bounds == {"xhi": [jammed.box.x_lo, jammed.box.x_hi], "yhi": [0.0, jammed.box.ly],
                      "zhi": [-0.5, 0.5]}
    start = lines.index("Atoms # sphere") + 2
    atoms = np.array([ln.split() for ln in lines[start:]], float)
    assert atoms.shape == (jammed.n, 7)
    np.testing.assert_array_equal(atoms[:, 0], np.arange(1, jammed.n + 1))
    np.testing.assert_array_equal(atoms[:, 2], 2 * jammed.radius)
    np.testing.assert_array_equal(atoms[:, 4:6], jammed.pos)
    mass = atoms[:, 3] * lammps.sphere_volume(atoms[:, 2] / 2)
    assert np.max(np.abs(mass - jammed.mass) / np.spacing(jammed.mass)) <= 1.0
