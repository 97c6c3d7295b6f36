"""GSD (HOOMD-blue's format), written with the ``gsd`` package: every frame, disks in
2D or spheres in 3D.

OVITO, MDAnalysis and freud read it. What each frame holds (HOOMD schema):

* ``configuration``: ``dimensions`` 2 or 3, ``step``, and the box
  ``[Lx + 2 PAD, Ly, 0, 0, 0, 0]`` (disks) or ``[Lx + 2 PAD, Ly, Lz, 0, 0, 0]``
  (spheres): GSD boxes are periodic in every direction and centred on the
  origin, so x is padded by :data:`PAD` beyond each wall (no grain is within
  2 d of its image across x; the granshock box is walled in x);
* ``particles``: the grains, then the piston and the far wall (types
  ``grain``, ``piston``, ``wall``; see :mod:`.frames`), ``position`` and
  ``velocity`` (disks: z = 0), ``diameter``, ``mass``, float32 as the schema has
  them (positions to ~1e-7 relative: for contact-level precision use xyz or HDF5);
* ``log``: ``granshock/time`` [t] (GSD has no time of its own) and
  ``granshock/origin``: the granshock coordinates of the box centre, (x, y) or
  (x, y, z), so x_granshock = position + origin.
"""

from __future__ import annotations

from pathlib import Path

import gsd.hoomd
import numpy as np

from granshock_cli.export.frames import TYPES, Source, with_walls

PAD = 1.0  # [d] of empty box beyond each wall in x


def origin(src: Source) -> np.ndarray:
    """Where the GSD box's centre is in granshock's coordinates, (x, y) for disks and
    (x, y, z) for spheres [d]."""
    centre = [0.5 * (src.box.x_lo + src.box.x_hi), 0.5 * src.box.ly]
    return np.array(centre if src.dimension == 2 else [*centre, 0.5 * src.lz])


def box(src: Source) -> list[float]:
    """The GSD box: x padded beyond the walls, and Lz = 0 for disks."""
    lz = 0.0 if src.dimension == 2 else src.lz
    return [src.box.x_hi - src.box.x_lo + 2.0 * PAD, src.box.ly, lz, 0.0, 0.0, 0.0]


def _xyz(a: np.ndarray, shift=None) -> np.ndarray:
    """(N, 3) float32 of (N, 2) or (N, 3) values less ``shift``; disks at z = 0."""
    out = np.zeros((len(a), 3), dtype=np.float32)
    out[:, :a.shape[1]] = a if shift is None else a - np.asarray(shift)
    return out


def write(src: Source, path: Path) -> int:
    """Every frame of ``src`` into a new GSD file at ``path``; returns the frame count."""
    centre = origin(src)
    cell = box(src)
    n = 0
    with gsd.hoomd.open(str(path), "w") as traj:
        for frame in src.frames():
            parts = with_walls(src, frame)
            snap = gsd.hoomd.Frame()
            snap.configuration.step = frame.step
            snap.configuration.dimensions = src.dimension
            snap.configuration.box = cell
            snap.particles.N = len(parts["typeid"])
            snap.particles.types = list(TYPES)
            snap.particles.typeid = parts["typeid"]
            snap.particles.position = _xyz(parts["pos"], centre)
            snap.particles.velocity = _xyz(parts["vel"])
            snap.particles.diameter = parts["diameter"].astype(np.float32)
            snap.particles.mass = parts["mass"].astype(np.float32)
            snap.log["granshock/time"] = np.array([frame.time])
            snap.log["granshock/origin"] = centre
            traj.append(snap)
            n += 1
    return n
