"""Extended XYZ: every frame as text, disks or spheres, which OVITO reads (and ASE, and
MDAnalysis's plain XYZ reader from the species and position columns).

Each frame is the particle count, a comment line with the cell and the
columns, and one line per particle (the grains, then the piston and the far
wall, see :mod:`.frames`)::

    Lattice="Lx 0 0 0 Ly 0 0 0 1" Origin="x_lo 0 -0.5" pbc="F T F"
    Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1:id:I:1 Time=t Step=s

The cell is granshock's box (walls in x, periodic in y: ``pbc``), for disks one
diameter thick in z about z = 0; for spheres it is periodic in z too, Lz thick from
z = 0 (``Lattice="Lx 0 0 0 Ly 0 0 0 Lz" Origin="x_lo 0 0" pbc="F T T"``).
Coordinates are granshock's own with y in [0, Ly) (and z in [0, Lz)), written as
the shortest decimal that reads back as the same float64 (Python's repr): values
round-trip exactly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from granshock_cli.export.frames import TYPES, Source, with_walls

PROPERTIES = "species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1:id:I:1"


def _f(x: float) -> str:
    return repr(float(x))


def comment(src: Source, step: int, time: float, lz: float | None = None) -> str:
    """The frame's comment line; ``lz``: the z period of spheres (None: disks)."""
    lx, ly = src.box.x_hi - src.box.x_lo, src.box.ly
    cell, z0, pbc = ("1.0", "-0.5", "F T F") if lz is None else (_f(lz), "0.0", "F T T")
    return (f'Lattice="{_f(lx)} 0.0 0.0 0.0 {_f(ly)} 0.0 0.0 0.0 {cell}" '
            f'Origin="{_f(src.box.x_lo)} 0.0 {z0}" pbc="{pbc}" Properties={PROPERTIES} '
            f"Time={_f(time)} Step={step}")


def _in_3d(a: np.ndarray) -> np.ndarray:
    """(N, 3) columns: disks' (N, 2) arrays in the plane z = 0."""
    return a if a.shape[1] == 3 else np.column_stack([a, np.zeros(len(a))])


def write(src: Source, path: Path) -> int:
    """Every frame of ``src`` into a new extended XYZ file; returns the frame count."""
    n = 0
    names = np.array(TYPES)
    with open(path, "w", encoding="ascii") as out:
        for frame in src.frames():
            parts = with_walls(src, frame)
            count = len(parts["typeid"])
            out.write(f"{count}\n{comment(src, frame.step, frame.time, src.lz)}\n")
            pos, vel = _in_3d(parts["pos"]), _in_3d(parts["vel"])
            cols = [*pos.T, *vel.T, 0.5 * parts["diameter"], parts["mass"]]
            rows = np.column_stack(cols).tolist()  # Python floats: repr is exact
            species = names[parts["typeid"]].tolist()
            out.writelines(f"{species[i]} {' '.join(map(repr, rows[i]))} {i}\n"
                           for i in range(count))
            n += 1
    return n
