"""A source of spheres built in memory (no 3D run file exists): random positions in a
box walled in x and periodic in y and z, sphere masses, a few frames moving."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from granshock_cli.export.frames import Frame, Source
from granshock_cli.md.system import Box

BOX = Box(x_lo=0.0, x_hi=12.5, ly=5.25)
LZ = 4.75


def sphere_source(n: int = 60, n_frames: int = 3, seed: int = 1, kind: str = "run") -> Source:
    """``n`` spheres of radii 0.4-0.6 d and mass 4/3 pi r^3 (density 1); frame k has the
    piston at x = 0.1 k moving at 0.01 and the grains displaced by k x their velocity."""
    rng = np.random.default_rng(seed)
    radius = rng.uniform(0.4, 0.6, n)
    mass = 4.0 / 3.0 * np.pi * radius**3
    pos0 = np.column_stack([rng.uniform(0.6, BOX.x_hi - 0.6, n), rng.uniform(0, BOX.ly, n),
                            rng.uniform(0, LZ, n)])
    vel = rng.normal(scale=1e-2, size=(n, 3))
    steps = np.arange(n_frames) * 100
    times = steps * 0.01

    def frames(indices=None):
        for k in range(n_frames) if indices is None else indices:
            pos = pos0 + k * vel
            pos[:, 1:] = np.mod(pos[:, 1:], [BOX.ly, LZ])
            v = vel if k else np.zeros_like(vel)
            yield Frame(int(steps[k]), float(times[k]), pos, v, 0.1 * k, 0.01 if k else 0.0)

    return Source(Path("spheres"), kind, BOX, radius, mass, steps, times, "synthetic", frames,
                  lz=LZ)
