"""LAMMPS data files of packings: ``atom_style sphere``, disks (2D) or spheres (3D),
for ``read_data``.

Columns ``atom-ID atom-type diameter density x y z``. LAMMPS computes a
sphere's mass as density x 4/3 pi r^3, the volume of a 3D sphere, even with
``dimension 2`` (LAMMPS 2025.7.22, AtomVecSphere::data_atom_post), so the
density column is granshock's mass divided by that volume (the nearest double
whose product, rounded as LAMMPS rounds it, is nearest granshock's mass: exact
for ~94 % of disks and one ulp off for the rest, as
benchmarks/reference/lammps_ref.py measured and tests/validation checks with
LAMMPS itself). A density of 1 would give spheres' masses, 4/3 pi r^3 instead
of the disks' pi r^2. For spheres the rule is the same: LAMMPS's volume is then
the grain's own, so the column is the material density (1 in granshock's units,
to an ulp for the products' rounding) and LAMMPS's mass is granshock's.

The x bounds are the two wall planes (piston at x_lo; use ``boundary f p p``
and granular walls there), y is periodic; z spans -0.5 to 0.5 for disks (at
z = 0, for ``dimension 2``) and 0 to Lz, periodic, for spheres (``dimension 3``).
A packing is at rest, so there is no Velocities section. Runs are not written: a data file
holds one configuration and no walls' motion (export a run as gsd or xyz).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from granshock_cli.export.frames import Source

COLUMNS = "atom-ID atom-type diameter density x y z"


def sphere_volume(radius: np.ndarray) -> np.ndarray:
    """The volume LAMMPS multiplies the density by, in LAMMPS's order of operations
    (``4.0*MY_PI/3.0 * r*r*r``), so the product rounds as LAMMPS's does."""
    r = np.asarray(radius, dtype=np.float64)
    return 4.0 * math.pi / 3.0 * r * r * r


def density_for_mass(radius: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """The density column whose LAMMPS mass ``density * V`` is nearest ``mass``:
    m / V and the doubles up to three ulps either side, the best of each grain."""
    vol = sphere_volume(radius)
    mass = np.asarray(mass, dtype=np.float64)
    best = mass / vol
    best_err = np.abs(best * vol - mass)
    for direction in (np.inf, -np.inf):
        cand = mass / vol
        for _ in range(3):
            cand = np.nextafter(cand, direction)
            err = np.abs(cand * vol - mass)
            better = err < best_err
            best = np.where(better, cand, best)
            best_err = np.where(better, err, best_err)
    return best


def _f(x) -> str:
    return repr(float(x))  # the shortest decimal that reads back as the same double


def text(src: Source) -> str:
    """The data file of a packing ``src`` (its one frame)."""
    frame = next(src.frames())
    box = src.box
    dens = density_for_mass(src.radius, src.mass)
    disks = src.dimension == 2
    why = "the 3D sphere volume LAMMPS multiplies it by even in 2D" if disks else (
        "the spheres' volume LAMMPS multiplies it by")
    lines = [
        f"LAMMPS data file: {src.title()}, atom_style sphere, dimension {src.dimension}",
        f"# walls: the x bounds (boundary f p p); columns: {COLUMNS}; density = mass / "
        f"(4/3 pi r^3), {why}",
        "",
        f"{src.n_particles} atoms",
        "1 atom types",
        "",
        f"{_f(box.x_lo)} {_f(box.x_hi)} xlo xhi",
        f"0.0 {_f(box.ly)} ylo yhi",
        "-0.5 0.5 zlo zhi" if disks else f"0.0 {_f(src.lz)} zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    pos = frame.pos.tolist()
    if frame.pos.shape != (src.n_particles, src.dimension):
        raise ValueError(f"positions {frame.pos.shape} for {src.n_particles} grains in "
                         f"{src.dimension}D")
    z = ["0.0"] * src.n_particles if disks else [_f(p[2]) for p in pos]
    diam, rho = (2.0 * src.radius).tolist(), dens.tolist()
    lines += [f"{i + 1} 1 {_f(diam[i])} {_f(rho[i])} {_f(pos[i][0])} {_f(pos[i][1])} {z[i]}"
              for i in range(src.n_particles)]
    return "\n".join(lines) + "\n"


def write(src: Source, path: Path) -> int:
    """The data file of the packing ``src`` at ``path``; returns 1 (its one frame)."""
    Path(path).write_text(text(src), encoding="ascii")
    return 1
