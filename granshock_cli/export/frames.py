"""What an export writes, read from a packing or a run file: the grains, the box,
and the frames one at a time, with the piston and the far wall at each frame.

The walls are planes; exports carry each as one extra particle of its own type
(``piston``, ``wall``) at the plane's x, after the grains, so a viewer shows
where they are and a reader can select the grains by type.

A source is of disks (2D: (N, 2) positions, a box periodic in y) or of spheres
(3D: (N, 3) positions, the box periodic in y and z with the z period ``lz``);
the writers take the dimension from the source and check each frame's arrays
against it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from granshock_cli import storage
from granshock_cli.errors import InputError
from granshock_cli.md.system import Box

TYPES = ("grain", "piston", "wall")
WALL_DIAMETER = 0.1  # [d]: the walls' marker particles (a plane has no size)


@dataclass(frozen=True)
class Frame:
    """One configuration. pos, vel ((N, D) float64, D = 2 or 3): grains [d], [d/t], y in
    [0, ly) (and z in [0, lz)); piston_x [d] and piston_v [d/t]: the left wall; step,
    time [t]."""

    step: int
    time: float
    pos: np.ndarray
    vel: np.ndarray
    piston_x: float
    piston_v: float


@dataclass
class Source:
    """A packing (one frame, at rest) or a run (its stored frames) to export.

    radius, mass ((N,) float64) [d], [rho d^3]; steps, times: of every frame; lz: the z
    period [d] of spheres (None: disks, in the plane z = 0).
    """

    path: Path
    kind: str  # "packing" or "run"
    box: Box
    radius: np.ndarray
    mass: np.ndarray
    steps: np.ndarray
    times: np.ndarray
    config_hash: str
    _frames: Callable[[Sequence[int] | None], Iterator[Frame]]
    lz: float | None = None

    @property
    def dimension(self) -> int:
        """2 for disks, 3 for spheres (a box with a z period)."""
        return 2 if self.lz is None else 3

    @property
    def n_particles(self) -> int:
        return len(self.radius)

    @property
    def n_frames(self) -> int:
        return len(self.steps)

    def frames(self, indices: Sequence[int] | None = None) -> Iterator[Frame]:
        """Every frame, or those at ``indices`` (of :attr:`steps`), one at a time."""
        return self._frames(indices)

    def title(self) -> str:
        return (f"granshock {self.kind} {self.path.name} (N = {self.n_particles}, config "
                f"{self.config_hash})")


def wrapped_y(pos: np.ndarray, ly: float) -> np.ndarray:
    """Positions with y brought into [0, ly) (the run wraps y only at list builds)."""
    return wrapped(pos, Box(0.0, 0.0, ly))


def wrapped(pos: np.ndarray, box: Box) -> np.ndarray:
    """Positions with y in [0, ly) and, in a 3D box, z in [0, lz) [d] (the run wraps
    them only at list builds)."""
    out = np.array(pos, dtype=np.float64)
    for axis, period in ((1, box.ly), (2, box.lz)):
        if period is None or out.shape[1] <= axis:
            continue
        out[:, axis] = np.mod(out[:, axis], period)
        out[out[:, axis] >= period, axis] = 0.0  # mod can round up to the period itself
    return out


def _packing(path: Path) -> Source:
    p = storage.read_packing(path)

    def frames(indices=None):
        for _ in [0] if indices is None else indices:  # its one frame
            yield Frame(0, 0.0, wrapped(p.pos, p.box), np.zeros_like(p.pos), p.box.x_lo, 0.0)

    return Source(path, "packing", p.box, p.radius, p.mass, np.array([0]), np.array([0.0]),
                  p.config_hash, frames, lz=p.box.lz)


def _run(path: Path) -> Source:
    run = storage.read_run(path)
    series_step = run.series["step"]
    piston = run.series["piston_position"]
    u_p = float(run.summary["piston_speed"])
    box = run.box

    def piston_at(step: int) -> float:
        if step == 0:
            return box.x_lo
        i = int(np.searchsorted(series_step, step))
        if i >= len(series_step) or series_step[i] != step:
            raise InputError(f"{path}: corrupt run file (frame at step {step} has no record)")
        return float(piston[i])

    def frames(indices=None):
        for step, time, pos, vel in storage.iter_frames(path, indices):
            yield Frame(step, time, wrapped(pos, box), np.asarray(vel, np.float64),
                        piston_at(step), u_p if step > 0 else 0.0)

    return Source(path, "run", box, run.radius, run.mass, run.frames_step, run.frames_time,
                  _stored_hash(path), frames, lz=box.lz)


def _stored_hash(path: Path) -> str:
    with storage.h5_attrs(path, "parameters") as par:
        return str(par.get("config_hash", ""))


def open_source(path) -> Source:
    """The packing or run file at ``path``; InputError naming it if it is neither."""
    path = Path(path)
    kind = storage.file_kind(path)
    if kind == "packing":
        return _packing(path)
    if kind == "run":
        return _run(path)
    raise InputError(f"{path}: a granshock {kind} file; export takes a packing or a run file")


def with_walls(src: Source, frame: Frame) -> dict[str, np.ndarray]:
    """The particles of one frame, grains then the piston and the far wall: typeid,
    pos and vel ((N + 2, D)), diameter and mass ((N + 2,); the walls' mass is 0, they
    are not particles of the dynamics). The walls' markers sit at the box's centre in
    y (and z)."""
    d = src.dimension
    n = src.n_particles
    if frame.pos.shape != (n, d) or frame.vel.shape != (n, d):
        raise ValueError(f"frame at step {frame.step}: positions {frame.pos.shape} and "
                         f"velocities {frame.vel.shape} for {n} grains in {d}D")
    middle = [0.5 * src.box.ly] if d == 2 else [0.5 * src.box.ly, 0.5 * src.lz]
    wall_pos = np.array([[frame.piston_x, *middle], [src.box.x_hi, *middle]])
    wall_vel = np.zeros((2, d))
    wall_vel[0, 0] = frame.piston_v
    return {
        "typeid": np.concatenate([np.zeros(n, np.uint32), np.array([1, 2], np.uint32)]),
        "pos": np.vstack([frame.pos, wall_pos]),
        "vel": np.vstack([frame.vel, wall_vel]),
        "diameter": np.concatenate([2.0 * src.radius, [WALL_DIAMETER, WALL_DIAMETER]]),
        "mass": np.concatenate([src.mass, [0.0, 0.0]]),
    }
