"""GSD trajectories (HOOMD-blue's format, or granshock's own export) read frame by frame.

GSD has no atom ids: a particle is its row, the same in every frame (HOOMD
keeps the order; granshock's export writes the grains, then the piston and the
far wall). Boxes are centred on the origin and periodic in every direction; a
frame's ``log/granshock/origin`` (granshock's export: (x, y) in 2D, (x, y, z) in
3D) shifts positions back to granshock's coordinates and ``log/granshock/time``
gives the time. Velocities are required (HOOMD writes them only with
``dynamic=['property', 'momentum']``). Radii are half of ``particles/diameter``;
without a diameter chunk in the file the ``radius`` given is used. Errors name
the file and the frame.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import gsd.hoomd
import numpy as np

from granshock_cli.errors import InputError
from granshock_cli.ingest.frames import Frame


def frames(path, radius: np.ndarray | None = None) -> Iterator[Frame]:
    """The frames of the GSD file at ``path``, one at a time."""
    path = Path(path)
    try:
        traj = gsd.hoomd.open(str(path), "r")
    except (OSError, RuntimeError) as exc:  # gsd raises RuntimeError for "Not a GSD file"
        raise InputError(f"{path}: not a readable GSD file ({exc})") from None
    with traj:
        if len(traj) == 0:
            raise InputError(f"{path}: a GSD file with no frames")
        # gsd stores a chunk only where it differs from the default (zero velocities,
        # unit diameters): a frame without one has the default; a file without any has
        # not recorded the quantity at all
        stored = {name: any(traj.file.chunk_exists(frame=k, name=f"particles/{name}")
                            for k in range(len(traj))) for name in ("velocity", "diameter")}
        if not stored["velocity"]:
            raise InputError(f"{path}: no frame has particles/velocity: the analysis needs "
                             "the velocities (HOOMD: write them with dynamic=['property', "
                             "'momentum'])")
        n0 = None
        for k in range(len(traj)):
            frame = _frame(traj, k, path, "stored" if stored["diameter"] else radius, n0)
            n0 = frame.n if n0 is None else n0
            yield frame


def _frame(traj, k: int, path: Path, radius, n0) -> Frame:
    snap = traj[k]
    step = int(snap.configuration.step)
    where = f"{path}: frame {k} (step {step})"
    n = int(snap.particles.N)
    if n0 is not None and n != n0:
        raise InputError(f"{where}: {n} particles, but the first frame has {n0}")
    dim = int(snap.configuration.dimensions)
    if dim not in (2, 3):
        raise InputError(f"{where}: configuration/dimensions is {dim}")
    box = np.asarray(snap.configuration.box[:3], dtype=np.float64)
    if np.any(np.asarray(snap.configuration.box[3:]) != 0.0):
        raise InputError(f"{where}: a tilted box: granshock's boxes are orthogonal")
    log = snap.log or {}
    origin = np.zeros(dim)
    if "granshock/origin" in log:  # (x, y) of disks, (x, y, z) of spheres
        stored = np.asarray(log["granshock/origin"], dtype=np.float64).ravel()[:dim]
        origin[:len(stored)] = stored
    pos = np.asarray(snap.particles.position, dtype=np.float64)[:, :dim] + origin
    vel = np.asarray(snap.particles.velocity, dtype=np.float64)[:, :dim]
    time = float(np.asarray(log["granshock/time"]).ravel()[0]) if "granshock/time" in log \
        else None
    rad = _radius(snap, radius, n, where)
    half = 0.5 * box[:dim]
    return Frame(index=k, step=step, time=time, ids=np.arange(n, dtype=np.int64),
                 types=np.asarray(snap.particles.typeid, dtype=np.int64), pos=pos, vel=vel,
                 radius=rad, box_lo=origin - half, box_hi=origin + half,
                 periodic=np.ones(dim, dtype=bool))


def _radius(snap, radius, n: int, where: str):
    """Half the diameters when the file stores them (``radius == "stored"``), else the
    ``radius`` given, else None."""
    if isinstance(radius, str):
        return 0.5 * np.asarray(snap.particles.diameter, dtype=np.float64)
    if radius is None:
        return None
    radius = np.asarray(radius, dtype=np.float64)
    if radius.shape != (n,):
        raise InputError(f"{where}: {len(radius)} radii given for {n} particles")
    return radius
