"""GSD (HOOMD-blue's format), written with the ``gsd`` package: every frame, 2D.

OVITO, MDAnalysis and freud read it. What each frame holds (HOOMD schema):

* ``configuration``: ``dimensions = 2``, ``step``, and the box
  ``[Lx + 2 PAD, Ly, 0, 0, 0, 0]``: GSD boxes are periodic in every direction and
  centred on the origin, so x is padded by :data:`PAD` beyond each wall (no
  grain is within 2 d of its image across x; the granshock box is walled in x);
* ``particles``: the grains, then the piston and the far wall (types
  ``grain``, ``piston``, ``wall``; see :mod:`.frames`), ``position`` and
  ``velocity`` (z = 0), ``diameter``, ``mass``, float32 as the schema has them
  (positions to ~1e-7 relative: for contact-level precision use xyz or HDF5);
* ``log``: ``granshock/time`` [t] (GSD has no time of its own) and
  ``granshock/origin``: the granshock coordinates of the box centre, so
  x_granshock = position + origin.
"""

from __future__ import annotations

from pathlib import Path

import gsd.hoomd
import numpy as np

from granshock_cli.export.frames import TYPES, Source, with_walls

PAD = 1.0  # [d] of empty box beyond each wall in x


def origin(src: Source) -> np.ndarray:
    """Where the GSD box's centre is in granshock's coordinates (x, y) [d]."""
    return np.array([0.5 * (src.box.x_lo + src.box.x_hi), 0.5 * src.box.ly])


def _xyz(a: np.ndarray, shift=(0.0, 0.0)) -> np.ndarray:
    out = np.zeros((len(a), 3), dtype=np.float32)
    out[:, :2] = a - np.asarray(shift)
    return out


def write(src: Source, path: Path) -> int:
    """Every frame of ``src`` into a new GSD file at ``path``; returns the frame count."""
    centre = origin(src)
    box = [src.box.x_hi - src.box.x_lo + 2.0 * PAD, src.box.ly, 0.0, 0.0, 0.0, 0.0]
    n = 0
    with gsd.hoomd.open(str(path), "w") as traj:
        for frame in src.frames():
            parts = with_walls(src, frame)
            snap = gsd.hoomd.Frame()
            snap.configuration.step = frame.step
            snap.configuration.dimensions = 2
            snap.configuration.box = box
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
